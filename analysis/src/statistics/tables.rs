//! The statistics as Polars DataFrames, Parquet files under `DIR/stats/`, and text.
//!
//! Files (one row per entry of the corresponding [`super::Stats`] field; angles in degrees,
//! τ/p in m/N, everything else dimensionless):
//! `pk.parquet` (sides, friction, k, p, sd, replicates), `pk_by_sides.parquet` (sides, k, p, sd,
//! se, frictions), `dp_de.parquet` (sides, friction, k, strain, p, dp_de), `vs_strain.parquet`
//! (sides, friction, k, strain, ratio, alpha, theta_c, cells), `steady.parquet` (sides,
//! friction, k, ratio, ratio_sd, alpha, alpha_sd, h, h_sd, theta_c, theta_c_order, cells,
//! replicates), `angle_pdf.parquet` (quantity, group, x, pdf), `heatmap.parquet` (dtheta,
//! tau_over_p, freq; bin centres), `h_hat_pdf.parquet` (scaling, sides, friction, x, pdf),
//! `fits.parquet` (scaling, sides, friction, family, method, param1, value1, se1, param2,
//! value2, se2, corr, mean, log_likelihood, aic, ks, sqrt_n_ks, n).

use std::fmt::Write as _;
use std::fs::File;
use std::path::{Path, PathBuf};

use polars::prelude::*;

use super::{Stats, StatsError};

macro_rules! frame {
    ($rows:expr; $($name:ident),+ $(,)?) => {{
        let rows = &$rows;
        DataFrame::new(rows.len(), vec![
            $( Column::new(stringify!($name).into(), rows.iter().map(|r| r.$name.clone()).collect::<Vec<_>>()) ),+
        ])
    }};
}

struct Fl {
    scaling: String,
    sides: u32,
    friction: f64,
    family: String,
    method: String,
    param1: String,
    value1: f64,
    se1: f64,
    param2: String,
    value2: f64,
    se2: f64,
    corr: f64,
    mean: f64,
    log_likelihood: f64,
    aic: f64,
    ks: f64,
    sqrt_n_ks: f64,
    n: u64,
}

struct Xy {
    a: String,
    b: u32,
    c: f64,
    x: f64,
    pdf: f64,
}

fn fit_rows(s: &Stats) -> Vec<Fl> {
    let mut out = Vec::new();
    for h in &s.h_hat {
        for f in &h.fits {
            let p = f.dist.params();
            let names = f.family.params();
            out.push(Fl {
                scaling: h.scaling.name().into(),
                sides: h.sides,
                friction: h.friction,
                family: f.family.name().into(),
                method: f.method.name().into(),
                param1: names[0].into(),
                value1: p[0],
                se1: f.se[0],
                param2: names[1].into(),
                value2: p[1],
                se2: f.se[1],
                corr: f.corr,
                mean: f.mean,
                log_likelihood: f.log_likelihood,
                aic: f.aic,
                ks: f.ks,
                sqrt_n_ks: f.ks * (f.n as f64).sqrt(),
                n: f.n as u64,
            });
        }
    }
    out
}

/// All tables as (file stem, DataFrame).
pub fn frames(s: &Stats) -> PolarsResult<Vec<(&'static str, DataFrame)>> {
    let mut v = vec![
        ("pk", frame!(s.pk; sides, friction, k, p, sd, replicates)?),
        ("pk_by_sides", frame!(s.pk_by_sides; sides, k, p, sd, se, frictions)?),
        ("dp_de", frame!(s.dp_de; sides, friction, k, strain, p, dp_de)?),
        ("vs_strain", frame!(s.vs_strain; sides, friction, k, strain, ratio, alpha, theta_c, cells)?),
        ("steady", frame!(s.steady; sides, friction, k, ratio, ratio_sd, alpha, alpha_sd, h, h_sd, theta_c, theta_c_order, cells, replicates)?),
    ];
    let mut ap = Vec::new();
    for a in &s.angle_pdfs {
        for (x, pdf) in a.hist.centres().into_iter().zip(a.hist.pdf()) {
            ap.push(Xy { a: a.quantity.clone(), b: a.group, c: f64::NAN, x, pdf });
        }
    }
    let mut df = frame!(ap; a, b, x, pdf)?;
    df.rename("a", "quantity".into())?;
    df.rename("b", "group".into())?;
    v.push(("angle_pdf", df));
    let mut hp = Vec::new();
    for h in &s.h_hat {
        for (x, pdf) in h.hist.centres().into_iter().zip(h.hist.pdf()) {
            hp.push(Xy { a: h.scaling.name().into(), b: h.sides, c: h.friction, x, pdf });
        }
    }
    let mut df = frame!(hp; a, b, c, x, pdf)?;
    df.rename("a", "scaling".into())?;
    df.rename("b", "sides".into())?;
    df.rename("c", "friction".into())?;
    v.push(("h_hat_pdf", df));
    let (mut hx, mut hy, mut hf) = (Vec::new(), Vec::new(), Vec::new());
    if let Some(m) = &s.heatmap {
        let (dx, dy) = ((m.x_range[1] - m.x_range[0]) / m.nx as f64, (m.y_range[1] - m.y_range[0]) / m.ny as f64);
        for iy in 0..m.ny {
            for ix in 0..m.nx {
                hx.push(m.x_range[0] + (ix as f64 + 0.5) * dx);
                hy.push(m.y_range[0] + (iy as f64 + 0.5) * dy);
                hf.push(m.freq[iy * m.nx + ix]);
            }
        }
    }
    v.push(("heatmap", DataFrame::new(hx.len(), vec![Column::new("dtheta".into(), hx), Column::new("tau_over_p".into(), hy), Column::new("freq".into(), hf)])?));
    let fl = fit_rows(s);
    v.push(("fits", frame!(fl; scaling, sides, friction, family, method, param1, value1, se1, param2, value2, se2, corr, mean, log_likelihood, aic, ks, sqrt_n_ks, n)?));
    Ok(v)
}

/// Write every table as `dir/NAME.parquet`; returns the paths.
pub fn write_parquet(s: &Stats, dir: &Path) -> Result<Vec<PathBuf>, StatsError> {
    std::fs::create_dir_all(dir).map_err(|e| StatsError::Io { path: dir.to_path_buf(), source: e })?;
    let tables = frames(s).map_err(|e| StatsError::Table { path: dir.to_path_buf(), message: e.to_string() })?;
    let mut out = Vec::new();
    for (name, mut df) in tables {
        let p = dir.join(format!("{name}.parquet"));
        let f = File::create(&p).map_err(|e| StatsError::Io { path: p.clone(), source: e })?;
        ParquetWriter::new(f).finish(&mut df).map_err(|e| StatsError::Table { path: p.clone(), message: e.to_string() })?;
        out.push(p);
    }
    Ok(out)
}

fn f(x: f64, d: usize) -> String {
    if x.is_finite() { format!("{x:.d$}") } else { "—".into() }
}

/// Human-readable summary: the fits, P(k | N), P(k | N, μ) and the steady-state means.
pub fn text(s: &Stats) -> String {
    let mut o = String::new();
    let c = &s.config;
    let _ = writeln!(o, "{} runs, {} frames, {} cells; steady state ε ∈ [{}, {}], k ≤ {}", s.runs, s.frames, s.cells, c.window.0, c.window.1, c.k_max);
    let _ = writeln!(o, "\nFits of P(ĥ) (MLE: observed-information s.e.; binned_lsq: least squares to the {}-bin PDF on [0, {}))", c.h_bins, c.h_max);
    let _ = writeln!(o, "{:<18} {:>4} {:>6} {:<8} {:<10} {:>18} {:>18} {:>7} {:>12} {:>7} {:>8}", "scaling", "N", "μ", "form", "method", "p1 ± se", "p2 ± se", "mean", "AIC", "KS", "n");
    for r in fit_rows(s) {
        let _ = writeln!(
            o,
            "{:<18} {:>4} {:>6} {:<8} {:<10} {:>18} {:>18} {:>7} {:>12} {:>7} {:>8}",
            r.scaling,
            r.sides,
            f(r.friction, 2),
            r.family,
            r.method,
            format!("{}={}±{}", r.param1, f(r.value1, 3), f(r.se1, 3)),
            format!("{}={}±{}", r.param2, f(r.value2, 3), f(r.se2, 4)),
            f(r.mean, 3),
            f(r.aic, 1),
            f(r.ks, 4),
            r.n
        );
    }
    for h in &s.h_hat {
        for e in &h.errors {
            let _ = writeln!(o, "  {} N={} μ={}: {e}", h.scaling.name(), h.sides, f(h.friction, 2));
        }
    }
    let _ = writeln!(o, "\nWeibull of ĥ = h/h̄_k against the paper (m = 3.1 ± 0.1, λ = 0.949 ± 0.002, whose mean λΓ(1+1/m) = {:.3} ≠ 1):", super::weibull::Weibull { m: 3.1, lambda: 0.949 }.mean());
    for h in s.h_hat.iter().filter(|h| h.scaling == super::scaled_h::Scaling::Pooled) {
        let get = |m: super::fit::Method| h.fits.iter().find(|f| f.family == super::fit::Family::Weibull && f.method == m);
        let show = |fit: Option<&super::fit::Fit>| match fit {
            Some(x) => format!("m = {} ± {}, λ = {} ± {} (mean {})", f(x.dist.params()[0], 3), f(x.se[0], 3), f(x.dist.params()[1], 3), f(x.se[1], 4), f(x.mean, 3)),
            None => "—".into(),
        };
        let _ = writeln!(o, "  N = {:<3} MLE: {}; binned LSQ: {}", h.sides, show(get(super::fit::Method::Mle)), show(get(super::fit::Method::BinnedLsq)));
    }
    let _ = writeln!(o, "\nP(k | N) (average over μ; sd = RMS replicate spread)");
    for r in &s.pk_by_sides {
        let _ = writeln!(o, "N={:<3} k={:<6} P={} sd={} se={}", r.sides, r.k, f(r.p, 4), f(r.sd, 4), f(r.se, 4));
    }
    let _ = writeln!(o, "\nP(k | N, μ) (mean ± sd over replicates)");
    for r in &s.pk {
        let _ = writeln!(o, "N={:<3} μ={:<6} k={:<6} P={} ± {} ({} replicates)", r.sides, r.friction, r.k, f(r.p, 4), f(r.sd, 4), r.replicates);
    }
    let _ = writeln!(o, "\nSteady-state means per k (mean ± sd over replicates)");
    for r in &s.steady {
        let _ = writeln!(
            o,
            "N={:<3} μ={:<6} k={} σ1/σ2={} ± {} α={} ± {} h={} θc={}° (R={}) cells={}",
            r.sides,
            r.friction,
            r.k,
            f(r.ratio, 3),
            f(r.ratio_sd, 3),
            f(r.alpha, 3),
            f(r.alpha_sd, 3),
            f(r.h, 3),
            f(r.theta_c, 1),
            f(r.theta_c_order, 2),
            r.cells
        );
    }
    o
}
