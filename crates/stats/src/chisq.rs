//! The chi-square goodness-of-fit test of Eq. (9): chi2 = sum (O_i - E_i)^2 / E_i.
//!
//! Intervals: `equal-width` splits [min, max] of the sample into n equal intervals;
//! `equal-probability` uses the fitted distribution's quantiles (E_i = N/n). Expected counts
//! come from the fitted CDF over each interval, the tails below the first and above the last
//! edge folded into the end intervals, so sum E_i = N. The threshold is the chi-square
//! quantile at the significance level with n - 1 - 2 degrees of freedom (two fitted
//! parameters): 18.475 for n = 10 at 0.99. With `min_expected` > 0, adjacent intervals are
//! merged (from the left; a short remainder joins the last group) until each expects at least
//! that many values, and the degrees of freedom follow the merged count; 0 is the paper's
//! method as written.

use statrs::distribution::{ChiSquared, ContinuousCDF};
use thiserror::Error;

use super::dist::Dist;

pub use super::method::Intervals;

#[derive(Debug, Clone, PartialEq)]
pub struct ChiSquare {
    pub chi2: f64,
    pub threshold: f64,
    pub observed: Vec<usize>,
    pub expected: Vec<f64>,
    pub edges: Vec<f64>,
    /// Intervals after merging (the degrees of freedom are this - 3).
    pub intervals: usize,
}

/// Why the test cannot be made.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ChiSquareError {
    #[error("{0} intervals: at least 4 are needed (3 degrees of freedom are used)")]
    TooFewIntervals(usize),
    #[error("{values} values are too few for {intervals} intervals")]
    TooFewValues { values: usize, intervals: usize },
    #[error("all values are equal")]
    NoSpread,
    #[error("only {left} intervals are left after merging those expecting fewer than {min_expected} values; lower statistics.min_expected")]
    MergedAway { left: usize, min_expected: f64 },
    #[error("level {0} must be in (0, 1)")]
    Level(f64),
}

/// chi2(p) with `dof` degrees of freedom; NaN for `dof` = 0 or p outside [0, 1].
pub fn threshold(level: f64, dof: usize) -> f64 {
    match ChiSquared::new(dof as f64) {
        Ok(c) if (0.0..=1.0).contains(&level) => c.inverse_cdf(level),
        _ => f64::NAN,
    }
}

pub fn chi_square(x: &[f64], d: &Dist, n: usize, scheme: Intervals, level: f64, min_expected: f64) -> Result<ChiSquare, ChiSquareError> {
    if n < 4 {
        return Err(ChiSquareError::TooFewIntervals(n));
    }
    if x.len() < n {
        return Err(ChiSquareError::TooFewValues { values: x.len(), intervals: n });
    }
    if !(level > 0.0 && level < 1.0) {
        return Err(ChiSquareError::Level(level));
    }
    let lo = x.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = x.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if !(hi > lo) {
        return Err(ChiSquareError::NoSpread);
    }
    let edges: Vec<f64> = match scheme {
        Intervals::EqualWidth => (0..=n).map(|i| lo + (hi - lo) * i as f64 / n as f64).collect(),
        Intervals::EqualProbability => (0..=n)
            .map(|i| match i {
                0 => f64::NEG_INFINITY,
                i if i == n => f64::INFINITY,
                i => d.quantile(i as f64 / n as f64),
            })
            .collect(),
    };
    let mut observed = vec![0usize; n];
    for v in x {
        // Interval i holds [e_i, e_i+1), the last one includes its upper edge.
        let i = edges[1..n].partition_point(|e| e <= v);
        observed[i] += 1;
    }
    let total = x.len() as f64;
    let cdf = |e: f64| {
        if e == f64::NEG_INFINITY {
            0.0
        } else if e == f64::INFINITY {
            1.0
        } else {
            d.cdf(e)
        }
    };
    let expected: Vec<f64> = (0..n)
        .map(|i| {
            let a = if i == 0 { 0.0 } else { cdf(edges[i]) };
            let b = if i == n - 1 { 1.0 } else { cdf(edges[i + 1]) };
            total * (b - a)
        })
        .collect();
    let (observed, expected, edges) = merge(observed, expected, edges, min_expected);
    let k = observed.len();
    if k < 4 {
        return Err(ChiSquareError::MergedAway { left: k, min_expected });
    }
    // Eq. (9).
    let chi2 = observed
        .iter()
        .zip(&expected)
        .map(|(o, e)| {
            if *e > 0.0 {
                (*o as f64 - e).powi(2) / e
            } else if *o > 0 {
                f64::INFINITY
            } else {
                0.0
            }
        })
        .sum();
    Ok(ChiSquare { chi2, threshold: threshold(level, k - 3), observed, expected, edges, intervals: k })
}

/// Merges adjacent intervals until each expects at least `min` values.
fn merge(o: Vec<usize>, e: Vec<f64>, edges: Vec<f64>, min: f64) -> (Vec<usize>, Vec<f64>, Vec<f64>) {
    if min <= 0.0 {
        return (o, e, edges);
    }
    let (mut mo, mut me, mut medges) = (Vec::new(), Vec::new(), vec![edges[0]]);
    let (mut acc_o, mut acc_e) = (0, 0.0);
    for i in 0..o.len() {
        acc_o += o[i];
        acc_e += e[i];
        if acc_e >= min {
            mo.push(acc_o);
            me.push(acc_e);
            medges.push(edges[i + 1]);
            (acc_o, acc_e) = (0, 0.0);
        }
    }
    if acc_e > 0.0 || acc_o > 0 {
        match (mo.last_mut(), me.last_mut()) {
            (Some(lo), Some(le)) => {
                *lo += acc_o;
                *le += acc_e;
                if let Some(top) = medges.last_mut() {
                    *top = edges[edges.len() - 1];
                }
            }
            _ => {
                mo.push(acc_o);
                me.push(acc_e);
                medges.push(edges[edges.len() - 1]);
            }
        }
    }
    (mo, me, medges)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dist::{fit, Family, FitMethod};
    use rng::{stream, uniform};

    #[test]
    fn the_papers_threshold_is_chi2_099_with_7_dof() {
        assert!((threshold(0.99, 7) - 18.475).abs() < 1e-3, "{}", threshold(0.99, 7));
    }

    #[test]
    fn gumbel_data_pass_the_gumbel_test_at_about_the_stated_rate() {
        // 700 values like a road class of the paper; with fitted parameters the test is a little
        // conservative, so the pass rate must be at least the nominal 99 % minus sampling error.
        let trials = 300;
        let mut passed = 0;
        let mut normal_passed = 0;
        for t in 0..trials {
            let mut r = stream(5, "chisq", &format!("t{t}"));
            let x: Vec<f64> = (0..700).map(|_| 0.2 - 0.08 * (-uniform(&mut r).max(1e-300).ln()).ln()).collect();
            let g = fit(Family::ExtremeI, FitMethod::Moments, &x).unwrap();
            let c = chi_square(&x, &g, 10, Intervals::EqualWidth, 0.99, 0.0).unwrap();
            assert_eq!(c.observed.iter().sum::<usize>(), 700);
            assert!((c.expected.iter().sum::<f64>() - 700.0).abs() < 1e-9);
            passed += (c.chi2 < c.threshold) as usize;
            let nd = fit(Family::Normal, FitMethod::Moments, &x).unwrap();
            normal_passed += (chi_square(&x, &nd, 10, Intervals::EqualWidth, 0.99, 0.0).unwrap().chi2 < c.threshold) as usize;
        }
        let rate = passed as f64 / trials as f64;
        assert!(rate > 0.95, "pass rate {rate}");
        assert!((normal_passed as f64 / trials as f64) < 0.2, "the normal fit should mostly fail on skewed data: {normal_passed}");
    }

    #[test]
    fn merging_keeps_the_totals_and_every_group_expects_enough() {
        // One value far in the left tail: alone it dominates chi2; merged it does not.
        let mut r = stream(8, "chisq", "merge");
        let mut x: Vec<f64> = (0..700).map(|_| 0.2 - 0.05 * (-uniform(&mut r).max(1e-300).ln()).ln()).collect();
        x.push(-0.3);
        let g = fit(Family::ExtremeI, FitMethod::Moments, &x).unwrap();
        let raw = chi_square(&x, &g, 10, Intervals::EqualWidth, 0.99, 0.0).unwrap();
        let merged = chi_square(&x, &g, 10, Intervals::EqualWidth, 0.99, 5.0).unwrap();
        assert!(raw.chi2 > 1e3, "{}", raw.chi2);
        assert!(merged.chi2 < raw.chi2 / 10.0, "{} vs {}", merged.chi2, raw.chi2);
        assert!(merged.expected.iter().all(|e| *e >= 5.0), "{:?}", merged.expected);
        assert_eq!(merged.observed.iter().sum::<usize>(), 701);
        assert!((merged.expected.iter().sum::<f64>() - 701.0).abs() < 1e-9);
        assert_eq!(merged.edges.len(), merged.intervals + 1);
        assert!(merged.threshold < raw.threshold, "fewer intervals, fewer degrees of freedom");
    }

    #[test]
    fn equal_probability_intervals_expect_equal_counts() {
        let mut r = stream(6, "chisq", "ep");
        let x: Vec<f64> = (0..500).map(|_| uniform(&mut r)).collect();
        let d = fit(Family::Normal, FitMethod::Moments, &x).unwrap();
        let c = chi_square(&x, &d, 10, Intervals::EqualProbability, 0.99, 0.0).unwrap();
        assert!(c.expected.iter().all(|e| (e - 50.0).abs() < 1e-6), "{:?}", c.expected);
        assert!(chi_square(&x[..5], &d, 10, Intervals::EqualWidth, 0.99, 0.0).unwrap_err().to_string().contains("too few"));
    }
}
