//! Normal, log-normal and Extreme-I (Gumbel, maxima) distributions, fitted by the method of
//! moments or by maximum likelihood.
//!
//! Gumbel: F(x) = exp(-exp(-(x - u)/beta)); moments: beta = s sqrt(6)/pi, u = m - gamma beta;
//! MLE: beta solves beta = m - sum x e^{-x/beta} / sum e^{-x/beta}, u = -beta ln(mean e^{-x/beta}).
//! Log-normal by moments: sigma^2 = ln(1 + s^2/m^2), mu = ln m - sigma^2/2 (defined for m > 0
//! whatever the sign of single values); by MLE it needs every value positive.
//! s is the sample standard deviation with n - 1.

use serde::{Deserialize, Serialize};
use statrs::distribution::{Continuous, ContinuousCDF, Gumbel, LogNormal, Normal};
use thiserror::Error;

pub use super::method::FitMethod;

const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Family {
    Normal,
    LogNormal,
    ExtremeI,
}

impl Family {
    pub const ALL: [Family; 3] = [Family::Normal, Family::LogNormal, Family::ExtremeI];
    pub fn name(self) -> &'static str {
        match self {
            Family::Normal => "normal",
            Family::LogNormal => "log-normal",
            Family::ExtremeI => "extreme-i",
        }
    }
    /// Names of (param1, param2).
    pub fn params(self) -> (&'static str, &'static str) {
        match self {
            Family::Normal => ("mean", "sd"),
            Family::LogNormal => ("mu_log", "sigma_log"),
            Family::ExtremeI => ("u", "beta"),
        }
    }
}

/// A fitted distribution: family and its two parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dist {
    pub family: Family,
    pub a: f64,
    pub b: f64,
}

/// Why a distribution cannot be fitted to a sample, or evaluated with its parameters.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FitError {
    #[error("{0} values: at least 2 are needed")]
    TooFew(usize),
    #[error("all values are equal: no spread to fit")]
    NoSpread,
    #[error("mean {0} <= 0: log-normal moments undefined")]
    NonPositiveMean(f64),
    #[error("{0} values <= 0: log-normal likelihood undefined")]
    NonPositiveValues(usize),
    #[error("{family} parameters ({a}, {b}) are not valid: {why}")]
    Parameters { family: &'static str, a: f64, b: f64, why: String },
}

/// The statrs distribution behind a fitted `Dist`.
enum Law {
    Normal(Normal),
    LogNormal(LogNormal),
    Gumbel(Gumbel),
}

impl Dist {
    /// Checks the parameters (a positive scale, finite values).
    pub fn new(family: Family, a: f64, b: f64) -> Result<Dist, FitError> {
        let d = Dist { family, a, b };
        d.law()?;
        Ok(d)
    }

    fn law(&self) -> Result<Law, FitError> {
        let bad = |why: String| FitError::Parameters { family: self.family.name(), a: self.a, b: self.b, why };
        Ok(match self.family {
            Family::Normal => Law::Normal(Normal::new(self.a, self.b).map_err(|e| bad(e.to_string()))?),
            Family::LogNormal => Law::LogNormal(LogNormal::new(self.a, self.b).map_err(|e| bad(e.to_string()))?),
            Family::ExtremeI => Law::Gumbel(Gumbel::new(self.a, self.b).map_err(|e| bad(e.to_string()))?),
        })
    }

    /// F(x); NaN when the parameters are not valid (a `Dist` from [`fit`] always is).
    pub fn cdf(&self, x: f64) -> f64 {
        match self.law() {
            Ok(Law::Normal(d)) => d.cdf(x),
            Ok(Law::LogNormal(d)) => {
                if x <= 0.0 {
                    0.0
                } else {
                    d.cdf(x)
                }
            }
            Ok(Law::Gumbel(d)) => d.cdf(x),
            Err(_) => f64::NAN,
        }
    }

    /// F^-1(p) for p in [0, 1]; NaN outside, or when the parameters are not valid.
    pub fn quantile(&self, p: f64) -> f64 {
        if !(0.0..=1.0).contains(&p) {
            return f64::NAN;
        }
        match self.law() {
            Ok(Law::Normal(d)) => d.inverse_cdf(p),
            Ok(Law::LogNormal(d)) => d.inverse_cdf(p),
            Ok(Law::Gumbel(d)) => d.inverse_cdf(p),
            Err(_) => f64::NAN,
        }
    }

    pub fn pdf(&self, x: f64) -> f64 {
        match self.law() {
            Ok(Law::Normal(d)) => d.pdf(x),
            Ok(Law::LogNormal(d)) => {
                if x <= 0.0 {
                    0.0
                } else {
                    d.pdf(x)
                }
            }
            Ok(Law::Gumbel(d)) => d.pdf(x),
            Err(_) => f64::NAN,
        }
    }
}

/// Mean and sample standard deviation (n - 1), summed in order.
pub fn moments(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let v = x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (n - 1.0).max(1.0);
    (m, v.sqrt())
}

/// Fits a family to data; Err with the reason when it cannot be fitted.
pub fn fit(family: Family, method: FitMethod, x: &[f64]) -> Result<Dist, FitError> {
    if x.len() < 2 {
        return Err(FitError::TooFew(x.len()));
    }
    let (m, s) = moments(x);
    if !(s > 1e-12 * m.abs().max(1e-300)) {
        return Err(FitError::NoSpread);
    }
    let d = |a, b| Dist::new(family, a, b);
    match (family, method) {
        (Family::Normal, _) => {
            // The MLE uses the n-denominator variance.
            let n = x.len() as f64;
            let sd = if method == FitMethod::Moments { s } else { s * ((n - 1.0) / n).sqrt() };
            d(m, sd)
        }
        (Family::LogNormal, FitMethod::Moments) => {
            if m <= 0.0 {
                return Err(FitError::NonPositiveMean(m));
            }
            let s2 = (1.0 + s * s / (m * m)).ln();
            d(m.ln() - s2 / 2.0, s2.sqrt())
        }
        (Family::LogNormal, FitMethod::MaximumLikelihood) => {
            let bad = x.iter().filter(|v| **v <= 0.0).count();
            if bad > 0 {
                return Err(FitError::NonPositiveValues(bad));
            }
            let logs: Vec<f64> = x.iter().map(|v| v.ln()).collect();
            let n = logs.len() as f64;
            let (lm, ls) = moments(&logs);
            d(lm, ls * ((n - 1.0) / n).sqrt())
        }
        (Family::ExtremeI, FitMethod::Moments) => {
            let beta = s * 6f64.sqrt() / std::f64::consts::PI;
            d(m - EULER_GAMMA * beta, beta)
        }
        (Family::ExtremeI, FitMethod::MaximumLikelihood) => {
            // Newton on g(beta) = beta - m + S1/S0 with the weights shifted by the minimum.
            let x0 = x.iter().cloned().fold(f64::INFINITY, f64::min);
            let mut beta = s * 6f64.sqrt() / std::f64::consts::PI;
            for _ in 0..200 {
                let (mut s0, mut s1, mut s2) = (0.0, 0.0, 0.0);
                for v in x {
                    let w = (-(v - x0) / beta).exp();
                    s0 += w;
                    s1 += v * w;
                    s2 += v * v * w;
                }
                let g = beta - m + s1 / s0;
                let dg = 1.0 + (s2 * s0 - s1 * s1) / (s0 * s0 * beta * beta);
                let step = g / dg;
                beta -= step;
                if step.abs() < 1e-13 * beta.abs() {
                    break;
                }
            }
            let mean_w = x.iter().map(|v| (-(v - x0) / beta).exp()).sum::<f64>() / x.len() as f64;
            d(x0 - beta * mean_w.ln(), beta)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rng::{stream, uniform};

    fn gumbel_sample(u: f64, beta: f64, n: usize, case: &str) -> Vec<f64> {
        let mut r = stream(11, "stats", case);
        (0..n).map(|_| u - beta * (-uniform(&mut r).max(1e-300).ln()).ln()).collect()
    }

    #[test]
    fn gumbel_fits_recover_known_parameters() {
        let x = gumbel_sample(0.3, 0.12, 20_000, "g");
        for method in [FitMethod::Moments, FitMethod::MaximumLikelihood] {
            let d = fit(Family::ExtremeI, method, &x).unwrap();
            assert!((d.a - 0.3).abs() < 0.005 && (d.b / 0.12 - 1.0).abs() < 0.03, "{method:?}: {d:?}");
        }
    }

    #[test]
    fn cdfs_and_quantiles_are_inverse_and_match_closed_forms() {
        for d in [
            Dist { family: Family::Normal, a: 0.4, b: 0.2 },
            Dist { family: Family::LogNormal, a: -1.0, b: 0.5 },
            Dist { family: Family::ExtremeI, a: 0.3, b: 0.1 },
        ] {
            for p in [0.01, 0.25, 0.5, 0.9, 0.99] {
                assert!((d.cdf(d.quantile(p)) - p).abs() < 1e-9, "{d:?} {p}");
            }
        }
        let n = Dist { family: Family::Normal, a: 0.0, b: 1.0 };
        assert!((n.cdf(1.96) - 0.975_002_1).abs() < 1e-6);
        let g = Dist { family: Family::ExtremeI, a: 0.0, b: 1.0 };
        assert!((g.cdf(0.0) - (-1f64).exp()).abs() < 1e-15);
        // The density integrates to the CDF.
        let (a, b) = (-1.0, 2.0);
        let k = 4000;
        let integral: f64 = (0..k).map(|i| g.pdf(a + (i as f64 + 0.5) * (b - a) / k as f64) * (b - a) / k as f64).sum();
        assert!((integral - (g.cdf(b) - g.cdf(a))).abs() < 1e-6);
    }

    #[test]
    fn lognormal_refuses_what_it_cannot_fit() {
        assert!(fit(Family::LogNormal, FitMethod::MaximumLikelihood, &[0.1, -0.2, 0.3]).unwrap_err().to_string().contains("1 values <= 0"));
        assert!(fit(Family::ExtremeI, FitMethod::Moments, &[0.2, 0.2, 0.2]).is_err());
        assert!(fit(Family::Normal, FitMethod::Moments, &[0.2]).is_err());
    }
}
