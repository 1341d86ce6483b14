//! The campaign statistics recover the known structure of a synthetic analysed campaign
//! (`statistics::synthetic`: P(k; ε) relaxing to P_ss(k | N, μ), h = h̄_k(μ)·X with X ~ Weibull
//! of shape 3.1 and unit mean). Tolerances are stated in standard errors of the sample sizes.

use quadron_analysis::statistics::fit::{Family, Method};
use quadron_analysis::statistics::scaled_h::Scaling;
use quadron_analysis::statistics::synthetic::{mean_h, p_steady, write, SyntheticSpec};
use quadron_analysis::statistics::{Campaign, Stats, StatsConfig};

fn spec() -> SyntheticSpec {
    SyntheticSpec { sides: vec![5, 64], friction: vec![0.1, 1.0], replicates: 3, frames: 81, cells: 1000, strain_max: 0.16, m: 3.1, seed: 11 }
}

/// The model's P(k) at strain ε (bins k = 3 … 11, 12+).
fn p_model(n: u32, mu: f64, e: f64) -> Vec<f64> {
    let ss = p_steady(n, mu);
    let w: f64 = 0.3;
    let z: f64 = (0..ss.len()).map(|b| w.powi(b as i32)).sum();
    (0..ss.len()).map(|b| ss[b] + (w.powi(b as i32) / z - ss[b]) * (-e / 0.02).exp()).collect()
}

#[test]
fn statistics_recover_the_synthetic_structure() {
    let dir = tempfile::tempdir().unwrap();
    let sp = spec();
    write(&sp, dir.path()).unwrap();
    let c = Campaign::load(dir.path()).unwrap();
    assert_eq!(c.runs.len(), sp.runs());
    let cfg = StatsConfig::default();
    let s = Stats::compute(&c, &cfg);
    let strains: Vec<f64> = (0..sp.frames).map(|i| sp.strain_max * i as f64 / (sp.frames - 1) as f64).collect();
    let in_window: Vec<f64> = strains.iter().copied().filter(|&e| e >= 0.08 && e <= 0.16).collect();
    // P(k | N, μ): the replicate mean against the model averaged over the window's frames,
    // within 4 standard errors of the pooled binomial count.
    for r in &s.pk {
        let b = r.k.trim_end_matches("plus").parse::<usize>().unwrap() - 3;
        let expect = in_window.iter().map(|&e| p_model(r.sides, r.friction, e)[b]).sum::<f64>() / in_window.len() as f64;
        let n = (in_window.len() * sp.cells * sp.replicates as usize) as f64 * 0.99;
        let se = (expect * (1.0 - expect) / n).sqrt().max(1e-4);
        assert!((r.p - expect).abs() < 4.0 * se, "{r:?}: expected {expect} ± {se}");
        assert_eq!(r.replicates, sp.replicates);
    }
    // P(k | N) is the average over μ.
    for r in &s.pk_by_sides {
        let mean = s.pk.iter().filter(|x| x.sides == r.sides && x.k == r.k).map(|x| x.p).sum::<f64>() / 2.0;
        assert!((r.p - mean).abs() < 1e-12);
    }
    // Steady-state mean h per k: h̄_k(μ) (E[X] = 1), within 4 s.e. (CV of X is 0.35).
    for r in &s.steady {
        let expect = mean_h(r.k, r.friction);
        let se = 0.35 * expect / (r.cells as f64).sqrt();
        assert!((r.h - expect).abs() < 4.0 * se, "{r:?}: expected h {expect} ± {se}");
        // σ1/σ2 = (1+h)/(1−h) per cell, so its mean exceeds (1+h̄)/(1−h̄).
        assert!(r.ratio > (1.0 + expect) / (1.0 - expect) * 0.99);
        if r.k >= 4 {
            // α = 1 + 0.1 k E, E ~ Exp(1): mean 1 + 0.1 k (s.d. 0.1 k).
            let se = 0.1 * r.k as f64 / (r.cells as f64).sqrt();
            assert!((r.alpha - (1.0 + 0.1 * r.k as f64)).abs() < 4.0 * se, "{r:?}");
            // θc = 90° + 25° Z wrapped: axial mean ±90°.
            assert!(r.theta_c.abs() > 85.0, "{r:?}");
        } else {
            assert!(r.alpha.is_nan());
        }
    }
    // ĥ = h/h̄_k(μ) is X: the Weibull MLE recovers m = 3.1, λ = 1/Γ(1 + 1/3.1), and beats the
    // k-Gamma on AIC.
    let lam = 1.0 / statrs::function::gamma::gamma(1.0 + 1.0 / 3.1);
    for h in s.h_hat.iter().filter(|h| h.scaling == Scaling::PerFriction) {
        let w = h.fits.iter().find(|f| f.family == Family::Weibull && f.method == Method::Mle).unwrap();
        let g = h.fits.iter().find(|f| f.family == Family::KGamma && f.method == Method::Mle).unwrap();
        let p = w.dist.params();
        assert!((p[0] - 3.1).abs() < 4.0 * w.se[0], "N={} μ={}: m = {} ± {}", h.sides, h.friction, p[0], w.se[0]);
        assert!((p[1] - lam).abs() < 4.0 * w.se[1], "N={} μ={}: λ = {} ± {}", h.sides, h.friction, p[1], w.se[1]);
        assert!(w.aic < g.aic);
        assert!((w.mean - 1.0).abs() < 0.01);
        assert!(h.fits.iter().any(|f| f.method == Method::BinnedLsq));
    }
    // dP(3 | N, μ)/dε against the same finite differences of the model at the bin strains,
    // within 5 binomial standard errors.
    let bin = cfg.strain_bin;
    for (n, mu) in [(5u32, 0.1), (64, 1.0)] {
        let rows: Vec<_> = s.dp_de.iter().filter(|r| r.sides == n && r.friction == mu && r.k == "3").collect();
        assert!(rows.len() >= 30, "{} bins", rows.len());
        let per_bin = |e: f64| {
            let fr: Vec<f64> = strains.iter().copied().filter(|&x| ((x / bin).floor() - (e / bin).floor()).abs() < 0.5).collect();
            let p = fr.iter().map(|&x| p_model(n, mu, x)[0]).sum::<f64>() / fr.len() as f64;
            let cnt = (fr.len() * sp.cells * sp.replicates as usize) as f64 * 0.99;
            (p, p * (1.0 - p) / cnt)
        };
        for i in 1..rows.len() - 1 {
            let (a, b) = (per_bin(rows[i - 1].strain), per_bin(rows[i + 1].strain));
            let de = rows[i + 1].strain - rows[i - 1].strain;
            let expect = (b.0 - a.0) / de;
            let se = (a.1 + b.1).sqrt() / de;
            assert!((rows[i].dp_de - expect).abs() < 5.0 * se, "N={n} μ={mu} ε={}: {} vs {expect} ± {se}", rows[i].strain, rows[i].dp_de);
        }
        // Early on the order-3 fraction falls steeply (P0(3) > P_ss(3)), later it is flat.
        assert!(rows[1].dp_de < -3.0, "{:?}", rows[1]);
    }
    // Orientation outputs exist for every k ≥ 4 and N, and the heatmap sums to 1.
    assert_eq!(s.angle_pdfs.iter().filter(|a| a.quantity == "dtheta").count(), 5);
    assert_eq!(s.angle_pdfs.iter().filter(|a| a.quantity == "theta_c").count(), 2);
    let hm = s.heatmap.as_ref().unwrap();
    assert!((hm.freq.iter().sum::<f64>() - 1.0).abs() < 1e-9);
}
