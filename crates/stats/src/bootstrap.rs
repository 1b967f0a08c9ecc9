//! The bootstrap over replicates: the uncertainty that the simulation's own sampling gives a
//! statistic computed from it.
//!
//! The data are cases (a bridge, load case, speed and road class), each with its replicates.
//! One resample draws, within every case, as many replicates as it has, uniformly with
//! replacement (the cases themselves are the design, never resampled). A statistic evaluated
//! on many resamples gives its bootstrap distribution; the interval is the percentile interval
//! (type-7 quantiles at (1 - level)/2 and (1 + level)/2). Resample k draws from its own random
//! stream, so the result does not depend on the number of threads.

use rand_core::Rng;

use statrs::function::erf::{erf, erf_inv};

use rng::uniform;

/// One resample: for each case (a list of row indices), as many indices drawn from it with
/// replacement, concatenated case by case in the given order.
pub fn resample(cases: &[Vec<usize>], rng: &mut impl Rng) -> Vec<usize> {
    let mut out = Vec::with_capacity(cases.iter().map(Vec::len).sum());
    for c in cases {
        for _ in 0..c.len() {
            let j = ((uniform(rng) * c.len() as f64) as usize).min(c.len() - 1);
            out.push(c[j]);
        }
    }
    out
}

/// The identity "resample": every row once, case by case.
pub fn identity(cases: &[Vec<usize>]) -> Vec<usize> {
    cases.iter().flatten().copied().collect()
}

/// Type-7 quantile of sorted finite-or-infinite values (linear between order statistics).
pub fn quantile(sorted: &[f64], p: f64) -> f64 {
    match sorted.len() {
        0 => f64::NAN,
        1 => sorted[0],
        n => {
            let h = (n - 1) as f64 * p.clamp(0.0, 1.0);
            let (i, f) = (h.floor() as usize, h - h.floor());
            if f == 0.0 || i + 1 >= n {
                sorted[i.min(n - 1)]
            } else if sorted[i] == sorted[i + 1] {
                sorted[i]
            } else {
                sorted[i] + f * (sorted[i + 1] - sorted[i])
            }
        }
    }
}

/// The central `level` percentile interval of the values; NaNs (resamples on which the
/// statistic is undefined) are left out. (NaN, NaN) when every value is NaN.
pub fn interval(values: &[f64], level: f64) -> (f64, f64) {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| !x.is_nan()).collect();
    v.sort_by(f64::total_cmp);
    let a = (1.0 - level) / 2.0;
    (quantile(&v, a), quantile(&v, 1.0 - a))
}

fn phi(z: f64) -> f64 {
    0.5 * (1.0 + erf(z / std::f64::consts::SQRT_2))
}

fn phi_inv(p: f64) -> f64 {
    std::f64::consts::SQRT_2 * erf_inv(2.0 * p - 1.0)
}

/// The bias-corrected percentile interval of the values around `estimate` (NaNs left out;
/// the share below is kept within [1/(2B), 1 - 1/(2B)] so z0 stays finite), widened to hold
/// the estimate itself.
pub fn interval_bc(values: &[f64], estimate: f64, level: f64) -> (f64, f64) {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| !x.is_nan()).collect();
    if v.is_empty() || estimate.is_nan() {
        return interval(&v, level);
    }
    v.sort_by(f64::total_cmp);
    let b = v.len() as f64;
    let z0 = phi_inv(share_below(&v, estimate).clamp(0.5 / b, 1.0 - 0.5 / b));
    let z = phi_inv((1.0 + level) / 2.0);
    let (lo, hi) = (quantile(&v, phi(2.0 * z0 - z)), quantile(&v, phi(2.0 * z0 + z)));
    // When (nearly) every resample lies on one side of the estimate, the correction puts both
    // ends at that side's extreme: the estimate, the one realisation we have, stays inside.
    (lo.min(estimate), hi.max(estimate))
}

/// The share of the values below `estimate`, ties counting half, NaNs left out (NaN when none
/// is left). Near 0.5 for an unbiased bootstrap; near 0 or 1 when (nearly) every resample lies
/// on one side of the estimate.
pub fn share_below(values: &[f64], estimate: f64) -> f64 {
    let v: Vec<f64> = values.iter().copied().filter(|x| !x.is_nan()).collect();
    if v.is_empty() || estimate.is_nan() {
        return f64::NAN;
    }
    let below = v.iter().filter(|x| **x < estimate).count() as f64 + 0.5 * v.iter().filter(|x| **x == estimate).count() as f64;
    below / v.len() as f64
}

/// Bias-corrected intervals of each of a vector of statistics: `draws[k][j]` is statistic j on
/// resample k, `estimate[j]` its value on the sample itself.
pub fn intervals(draws: &[Vec<f64>], estimate: &[f64], level: f64) -> Vec<(f64, f64)> {
    (0..estimate.len()).map(|j| interval_bc(&draws.iter().map(|d| d[j]).collect::<Vec<_>>(), estimate[j], level)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rng::stream;

    fn mean(x: &[f64]) -> f64 {
        x.iter().sum::<f64>() / x.len() as f64
    }

    #[test]
    fn a_constant_sample_gives_a_zero_width_interval() {
        let x = [0.25; 20];
        let cases = vec![(0..20).collect::<Vec<_>>()];
        let draws: Vec<Vec<f64>> = (0..200)
            .map(|k| {
                let idx = resample(&cases, &mut stream(1, "bootstrap", &k.to_string()));
                vec![mean(&idx.iter().map(|&i| x[i]).collect::<Vec<_>>())]
            })
            .collect();
        assert_eq!(intervals(&draws, &[0.25], 0.9), vec![(0.25, 0.25)]);
    }

    #[test]
    fn the_share_below_counts_ties_half_and_skips_nan() {
        assert_eq!(share_below(&[1.0, 2.0, 3.0, f64::NAN], 2.0), 0.5);
        assert_eq!(share_below(&[1.0, 1.0, 1.0, 5.0], 4.0), 0.75);
        assert!(share_below(&[f64::NAN], 1.0).is_nan());
    }

    #[test]
    fn resamples_stay_within_their_case_and_keep_its_size() {
        let cases = vec![vec![0, 1, 2], vec![3, 4], vec![5]];
        let mut r = stream(2, "bootstrap", "cases");
        for _ in 0..100 {
            let idx = resample(&cases, &mut r);
            assert_eq!(idx.len(), 6);
            assert!(idx[..3].iter().all(|i| *i < 3) && idx[3..5].iter().all(|i| (3..5).contains(i)) && idx[5] == 5, "{idx:?}");
        }
        assert_eq!(identity(&cases), vec![0, 1, 2, 3, 4, 5]);
    }

    #[test]
    fn quantiles_follow_the_type_7_definition() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile(&v, 0.0), 1.0);
        assert_eq!(quantile(&v, 1.0), 5.0);
        assert!((quantile(&v, 0.05) - 1.2).abs() < 1e-12);
        assert!((quantile(&v, 0.95) - 4.8).abs() < 1e-12);
        assert_eq!(interval(&[f64::NAN, 2.0, f64::INFINITY], 0.0), (f64::INFINITY, f64::INFINITY));
        assert!(interval(&[f64::NAN], 0.9).0.is_nan());
    }

    #[test]
    fn the_bias_correction_follows_the_share_of_resamples_below_the_estimate() {
        // Resamples 1..=99: an estimate at their median gives the plain percentile interval;
        // an estimate at 20 (19 of 99 below and one tie, counted half: z0 = Phi^-1(19.5/99) =
        // -0.8525) moves both ends down, to the quantiles at Phi(-3.3499) = 0.000404 and
        // Phi(-0.0601) = 0.4760 (values from Python's statistics.NormalDist).
        let v: Vec<f64> = (1..=99).map(f64::from).collect();
        // Every resample above the estimate: the interval reaches down to it.
        let (lo, hi) = interval_bc(&v, 0.5, 0.9);
        assert!(lo == 0.5 && (1.0..1.1).contains(&hi), "{lo} {hi}");
        let (lo, hi) = interval_bc(&v, 50.0, 0.9);
        assert!((lo - 5.9).abs() < 1e-9 && (hi - 94.1).abs() < 1e-9, "{lo} {hi}");
        let (lo, hi) = interval_bc(&v, 20.0, 0.9);
        assert!((lo - (1.0 + 98.0 * 0.000_404_2)).abs() < 0.01 && (hi - (1.0 + 98.0 * 0.476_04)).abs() < 0.01, "{lo} {hi}");
    }

    #[test]
    fn the_90_percent_interval_of_a_mean_covers_the_true_mean_about_90_percent_of_the_time() {
        // 400 synthetic studies, each 20 normal replicates of mean 1 (Box-Muller). With 20
        // values the percentile bootstrap of a mean under-covers by a known few points (its
        // spread is the n-denominator one, and z is used where t applies: about 0.87 expected;
        // an independent Python simulation of the same procedure gives 0.85 +- 0.015; on
        // exponential data 0.83 +- 0.008). The binomial sd of the rate over 400 studies is
        // 0.017: 0.81 to 0.93 is accepted, and a wrong resampler (e.g. one that draws across
        // cases, or an interval at the wrong quantiles) falls outside.
        let (studies, n, resamples) = (400, 20, 400);
        let cases = vec![(0..n).collect::<Vec<_>>()];
        let mut covered = 0;
        for s in 0..studies {
            let mut r = stream(3, "bootstrap-data", &s.to_string());
            let x: Vec<f64> = (0..n)
                .map(|_| {
                    let (u1, u2) = (uniform(&mut r).max(1e-300), uniform(&mut r));
                    1.0 + (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
                })
                .collect();
            let draws: Vec<Vec<f64>> = (0..resamples)
                .map(|k| {
                    let idx = resample(&cases, &mut stream(3, "bootstrap", &format!("{s}/{k}")));
                    vec![mean(&idx.iter().map(|&i| x[i]).collect::<Vec<_>>())]
                })
                .collect();
            let (lo, hi) = intervals(&draws, &[mean(&x)], 0.9)[0];
            covered += (lo <= 1.0 && 1.0 <= hi) as usize;
        }
        let rate = covered as f64 / studies as f64;
        assert!((0.81..=0.93).contains(&rate), "coverage {rate}");
    }
}
