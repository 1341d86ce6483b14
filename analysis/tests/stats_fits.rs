//! Fits recover known parameters and their standard errors cover the truth at the nominal rate.
//!
//! Samples are drawn with a seeded ChaCha8 generator: Weibull by inversion, x = λ(−ln U)^{1/m};
//! Gamma by Marsaglia–Tsang (shape ≥ 1). Tolerances: recovery within 4 standard errors (the
//! reported observed-information SE), and the SE within 10 % of the asymptotic value
//! (Weibull: SE(m) ≈ 0.780 m/√n, SE(λ) ≈ 1.053 λ/(m√n)). Coverage: 200 repeats of n = 500, the
//! number of 95 % intervals (±1.96 SE) containing the truth must lie in [179, 199], which a
//! correct 95 % interval misses with probability 5e-4 (binomial(200, 0.95) tails: P(X ≤ 178) =
//! 4.8e-4, P(X = 200) = 3.5e-5).

use quadron_analysis::statistics::binned::Histogram;
use quadron_analysis::statistics::fit::{fit_binned, fit_mle, Family, Fit};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn weibull(rng: &mut ChaCha8Rng, m: f64, l: f64, n: usize) -> Vec<f64> {
    (0..n).map(|_| l * (-(1.0 - rng.random::<f64>()).ln()).powf(1.0 / m)).collect()
}

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u: f64 = 1.0 - rng.random::<f64>();
    let v: f64 = rng.random();
    (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
}

fn gamma(rng: &mut ChaCha8Rng, k: f64, theta: f64, n: usize) -> Vec<f64> {
    assert!(k >= 1.0);
    let d = k - 1.0 / 3.0;
    let c = 1.0 / (9.0 * d).sqrt();
    (0..n)
        .map(|_| loop {
            let x = normal(rng);
            let v = (1.0 + c * x).powi(3);
            if v <= 0.0 {
                continue;
            }
            let u: f64 = 1.0 - rng.random::<f64>();
            if u.ln() < 0.5 * x * x + d - d * v + d * v.ln() {
                break d * v * theta;
            }
        })
        .collect()
}

fn within(f: &Fit, truth: [f64; 2], nse: f64) {
    let p = f.dist.params();
    for j in 0..2 {
        assert!((p[j] - truth[j]).abs() <= nse * f.se[j], "{:?} param {j}: {} vs {} (se {})", f.family, p[j], truth[j], f.se[j]);
    }
}

#[test]
fn weibull_mle_recovers_parameters_with_asymptotic_errors() {
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let (m, l, n) = (3.1, 0.949, 5000);
    let x = weibull(&mut rng, m, l, n);
    let f = fit_mle(Family::Weibull, &x).unwrap();
    within(&f, [m, l], 4.0);
    let sn = (n as f64).sqrt();
    let (se_m, se_l) = (0.7797 * m / sn, 1.0529 * l / (m * sn));
    assert!((f.se[0] / se_m - 1.0).abs() < 0.1, "{} vs {se_m}", f.se[0]);
    assert!((f.se[1] / se_l - 1.0).abs() < 0.1, "{} vs {se_l}", f.se[1]);
    // The Weibull beats the k-Gamma on Weibull data, and the KS distance is at the 1/√n level.
    let g = fit_mle(Family::KGamma, &x).unwrap();
    assert!(f.aic < g.aic, "AIC weibull {} gamma {}", f.aic, g.aic);
    assert!(f.ks * sn < 1.63, "√n D = {}", f.ks * sn);
    assert!((f.mean - l * 0.8943).abs() < 0.01, "mean {}", f.mean);
}

#[test]
fn gamma_mle_recovers_parameters() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let (k, t, n) = (4.0, 0.25, 5000);
    let x = gamma(&mut rng, k, t, n);
    let f = fit_mle(Family::KGamma, &x).unwrap();
    within(&f, [k, t], 4.0);
    // Asymptotic SE(k) = 1/√(n (ψ′(k) − 1/k)), ψ′(4) = π²/6 − 1 − 1/4 − 1/9.
    let tg = std::f64::consts::PI.powi(2) / 6.0 - 1.0 - 0.25 - 1.0 / 9.0;
    let se_k = 1.0 / (n as f64 * (tg - 1.0 / k)).sqrt();
    assert!((f.se[0] / se_k - 1.0).abs() < 0.1, "{} vs {se_k}", f.se[0]);
    let w = fit_mle(Family::Weibull, &x).unwrap();
    assert!(f.aic < w.aic);
    // Unit mean is reproduced exactly by the Gamma MLE (kθ = mean of the sample).
    let mean = x.iter().sum::<f64>() / n as f64;
    assert!((f.mean - mean).abs() < 1e-12 * mean);
}

#[test]
fn binned_least_squares_recovers_parameters() {
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    let x = weibull(&mut rng, 3.1, 0.949, 200_000);
    let mut s = x.clone();
    s.sort_unstable_by(f64::total_cmp);
    let h = Histogram::of(&x, 0.0, 3.0, 60);
    let f = fit_binned(Family::Weibull, &x, &s, &h).unwrap();
    within(&f, [3.1, 0.949], 4.0);
    let xg = gamma(&mut rng, 4.0, 0.25, 200_000);
    let mut sg = xg.clone();
    sg.sort_unstable_by(f64::total_cmp);
    let hg = Histogram::of(&xg, 0.0, 4.0, 60);
    let g = fit_binned(Family::KGamma, &xg, &sg, &hg).unwrap();
    within(&g, [4.0, 0.25], 4.0);
}

fn coverage(family: Family, truth: [f64; 2], draw: impl Fn(&mut ChaCha8Rng) -> Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(2024);
    let mut hits = [0u32; 2];
    for _ in 0..200 {
        let x = draw(&mut rng);
        let f = fit_mle(family, &x).unwrap();
        let p = f.dist.params();
        for j in 0..2 {
            if (p[j] - truth[j]).abs() <= 1.96 * f.se[j] {
                hits[j] += 1;
            }
        }
    }
    for (j, &h) in hits.iter().enumerate() {
        assert!((179..=199).contains(&h), "{family:?} param {j}: {h}/200 intervals cover the truth");
    }
}

#[test]
fn weibull_standard_errors_cover_at_nominal_rate() {
    coverage(Family::Weibull, [3.1, 0.949], |r| weibull(r, 3.1, 0.949, 500));
}

#[test]
fn gamma_standard_errors_cover_at_nominal_rate() {
    coverage(Family::KGamma, [4.0, 0.25], |r| gamma(r, 4.0, 0.25, 500));
}
