//! The chi-square goodness-of-fit test of Eq. (9): chi2 = sum (O_i - E_i)^2 / E_i.
//!
//! Intervals: `equal-width` splits [min, max] of the sample into n equal intervals;
//! `equal-probability` uses the fitted distribution's quantiles (E_i = N/n). Expected counts
//! come from the fitted CDF over each interval, the tails below the first and above the last
//! edge folded into the end intervals, so sum E_i = N. The threshold is the chi-square
//! quantile at the significance level with n - 1 - 2 degrees of freedom (two fitted
//! parameters): 18.475 for n = 10 at 0.99.

use serde::{Deserialize, Serialize};
use statrs::distribution::{ChiSquared, ContinuousCDF};

use super::dist::Dist;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Intervals {
    EqualWidth,
    EqualProbability,
}

#[derive(Debug, Clone, PartialEq)]
pub struct ChiSquare {
    pub chi2: f64,
    pub threshold: f64,
    pub observed: Vec<usize>,
    pub expected: Vec<f64>,
    pub edges: Vec<f64>,
}

/// chi2(p) with `dof` degrees of freedom.
pub fn threshold(level: f64, dof: usize) -> f64 {
    ChiSquared::new(dof as f64).expect("dof > 0").inverse_cdf(level)
}

pub fn chi_square(x: &[f64], d: &Dist, n: usize, scheme: Intervals, level: f64) -> Result<ChiSquare, String> {
    if n < 4 {
        return Err(format!("{n} intervals: at least 4 are needed (3 degrees of freedom are used)"));
    }
    if x.len() < n {
        return Err(format!("{} values are too few for {n} intervals", x.len()));
    }
    let lo = x.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = x.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if !(hi > lo) {
        return Err("all values are equal".into());
    }
    let edges: Vec<f64> = match scheme {
        Intervals::EqualWidth => (0..=n).map(|i| lo + (hi - lo) * i as f64 / n as f64).collect(),
        Intervals::EqualProbability => (0..=n).map(|i| match i { 0 => f64::NEG_INFINITY, i if i == n => f64::INFINITY, i => d.quantile(i as f64 / n as f64) }).collect(),
    };
    let mut observed = vec![0usize; n];
    for v in x {
        // Interval i holds [e_i, e_i+1), the last one includes its upper edge.
        let i = edges[1..n].partition_point(|e| e <= v);
        observed[i] += 1;
    }
    let total = x.len() as f64;
    let cdf = |e: f64| if e == f64::NEG_INFINITY { 0.0 } else if e == f64::INFINITY { 1.0 } else { d.cdf(e) };
    let expected: Vec<f64> = (0..n)
        .map(|i| {
            let a = if i == 0 { 0.0 } else { cdf(edges[i]) };
            let b = if i == n - 1 { 1.0 } else { cdf(edges[i + 1]) };
            total * (b - a)
        })
        .collect();
    // Eq. (9).
    let chi2 = observed.iter().zip(&expected).map(|(o, e)| if *e > 0.0 { (*o as f64 - e).powi(2) / e } else if *o > 0 { f64::INFINITY } else { 0.0 }).sum();
    Ok(ChiSquare { chi2, threshold: threshold(level, n - 3), observed, expected, edges })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{stream, uniform};
    use crate::stats::dist::{fit, Family, FitMethod};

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
            let c = chi_square(&x, &g, 10, Intervals::EqualWidth, 0.99).unwrap();
            assert_eq!(c.observed.iter().sum::<usize>(), 700);
            assert!((c.expected.iter().sum::<f64>() - 700.0).abs() < 1e-9);
            passed += (c.chi2 < c.threshold) as usize;
            let nd = fit(Family::Normal, FitMethod::Moments, &x).unwrap();
            normal_passed += (chi_square(&x, &nd, 10, Intervals::EqualWidth, 0.99).unwrap().chi2 < c.threshold) as usize;
        }
        let rate = passed as f64 / trials as f64;
        assert!(rate > 0.95, "pass rate {rate}");
        assert!((normal_passed as f64 / trials as f64) < 0.2, "the normal fit should mostly fail on skewed data: {normal_passed}");
    }

    #[test]
    fn equal_probability_intervals_expect_equal_counts() {
        let mut r = stream(6, "chisq", "ep");
        let x: Vec<f64> = (0..500).map(|_| uniform(&mut r)).collect();
        let d = fit(Family::Normal, FitMethod::Moments, &x).unwrap();
        let c = chi_square(&x, &d, 10, Intervals::EqualProbability, 0.99).unwrap();
        assert!(c.expected.iter().all(|e| (e - 50.0).abs() < 1e-6), "{:?}", c.expected);
        assert!(chi_square(&x[..5], &d, 10, Intervals::EqualWidth, 0.99).unwrap_err().contains("too few"));
    }
}
