//! The nonparametric bootstrap (Efron & Tibshirani 1993, ch. 6 and 13) behind the intervals
//! on μ* and on the Sobol' indices: draw n of the n units (elementary effects, or rows of the
//! Saltelli design) uniformly with replacement, recompute the statistic, repeat B times, and
//! report the percentile interval, the type-7 quantiles (Hyndman & Fan 1996) of the B values
//! at (1 − level)/2 and (1 + level)/2.
//!
//! Every draw comes from the `ChaCha20Rng` the caller passes (or one made by `rng::stream`
//! from a seed), one resample after another, so an interval depends only on the seed.

use rand_core::Rng;
use thiserror::Error;

/// How many resamples to draw, the interval's level, and the seed of the draws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bootstrap {
    /// B, the number of resamples (0: no intervals, they come out NaN).
    pub resamples: usize,
    /// The coverage of the percentile interval, in (0, 1), e.g. 0.95.
    pub level: f64,
    /// The master seed of the resampling streams.
    pub seed: u64,
}

impl Default for Bootstrap {
    /// 1000 resamples, 95 % intervals, seed 0.
    fn default() -> Self {
        Bootstrap { resamples: 1000, level: 0.95, seed: 0 }
    }
}

/// A bootstrap level outside (0, 1).
#[derive(Debug, Clone, PartialEq, Error)]
#[error("bootstrap level must lie in (0, 1), got {0}")]
pub struct LevelError(pub f64);

impl Bootstrap {
    /// Checks that the level lies in (0, 1).
    pub fn validate(&self) -> Result<(), LevelError> {
        if self.level > 0.0 && self.level < 1.0 {
            Ok(())
        } else {
            Err(LevelError(self.level))
        }
    }
}

/// One resample: n indices drawn uniformly with replacement from 0..n, each as
/// floor(u n) of a 53-bit uniform u (`rng::uniform`).
pub fn resample(n: usize, rng: &mut impl Rng) -> Vec<usize> {
    (0..n).map(|_| ((rng::uniform(rng) * n as f64) as usize).min(n.saturating_sub(1))).collect()
}

/// The type-7 quantile of sorted values: the statistics crate's, one definition for the
/// project's bootstraps.
pub use stats::bootstrap::quantile;

/// The central `level` percentile interval of the values, NaNs (resamples on which the
/// statistic is undefined) left out; (NaN, NaN) when none is left.
pub fn percentile_interval(values: &[f64], level: f64) -> (f64, f64) {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| !x.is_nan()).collect();
    v.sort_by(f64::total_cmp);
    let a = (1.0 - level) / 2.0;
    (quantile(&v, a), quantile(&v, 1.0 - a))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_follow_type_7() {
        let x = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile(&x, 0.0), 1.0);
        assert_eq!(quantile(&x, 1.0), 5.0);
        assert_eq!(quantile(&x, 0.5), 3.0);
        assert!((quantile(&x, 0.1) - 1.4).abs() < 1e-15);
        assert!(quantile(&[], 0.5).is_nan());
        assert_eq!(percentile_interval(&[f64::NAN, 3.0, 1.0, 2.0], 0.5), (1.5, 2.5));
    }

    #[test]
    fn resamples_are_seeded_and_in_range() {
        let a = resample(50, &mut rng::stream(3, "t", "r"));
        let b = resample(50, &mut rng::stream(3, "t", "r"));
        let c = resample(50, &mut rng::stream(4, "t", "r"));
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert!(a.iter().all(|&i| i < 50));
        // With replacement: 50 draws from 50 leave some out (all distinct has chance 50!/50^50).
        let mut s = a.clone();
        s.sort();
        s.dedup();
        assert!(s.len() < 50);
        assert!(Bootstrap { level: 1.0, ..Bootstrap::default() }.validate().is_err());
        assert!(Bootstrap::default().validate().is_ok());
    }
}
