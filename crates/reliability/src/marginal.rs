//! One random variable's distribution and its map from a standard normal variable u:
//! x(u) = F^-1(Phi(u)), with dx/du = phi(u) / f(x).
//!
//! - normal (mean m, sd s): x = m + s u;
//! - log-normal (mean m, sd s): x = exp(mu + sigma u), sigma^2 = ln(1 + (s/m)^2),
//!   mu = ln m - sigma^2 / 2;
//! - Extreme-I of maxima (Gumbel: location u0, scale b): F = exp(-exp(-(x - u0)/b)),
//!   x = u0 - b ln(-ln Phi(u)), with -ln Phi(u) = -ln(1 - Phi(-u)) taken by ln_1p so that the
//!   upper tail keeps its digits; mean u0 + gamma b, sd pi b / sqrt(6).

use serde::Serialize;
use thiserror::Error;

use super::{density, phi};

const EULER_GAMMA: f64 = 0.577_215_664_901_532_9;

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "distribution", rename_all = "kebab-case")]
pub enum Marginal {
    Normal {
        mean: f64,
        sd: f64,
    },
    LogNormal {
        mean: f64,
        sd: f64,
    },
    /// Extreme-I of maxima: location `u` and scale `beta` (the distribution stage's fit).
    ExtremeI {
        u: f64,
        beta: f64,
    },
}

#[derive(Debug, Clone, PartialEq, Error)]
pub enum MarginalError {
    #[error("{what} = {value}: must be a finite number above 0")]
    NotPositive { what: &'static str, value: f64 },
    #[error("mean = {0}: must be finite")]
    NotFinite(f64),
}

impl Marginal {
    /// Checks the parameters.
    pub fn checked(self) -> Result<Marginal, MarginalError> {
        let pos = |what, value: f64| if value.is_finite() && value > 0.0 { Ok(()) } else { Err(MarginalError::NotPositive { what, value }) };
        match self {
            Marginal::Normal { mean, sd } => {
                if !mean.is_finite() {
                    return Err(MarginalError::NotFinite(mean));
                }
                // sd = 0 is a constant (a load whose nominal value is 0, e.g. no wearing surface).
                if sd != 0.0 {
                    pos("sd", sd)?
                }
            }
            Marginal::LogNormal { mean, sd } => {
                pos("mean", mean)?;
                pos("sd", sd)?
            }
            Marginal::ExtremeI { u, beta } => {
                if !u.is_finite() {
                    return Err(MarginalError::NotFinite(u));
                }
                pos("beta", beta)?
            }
        }
        Ok(self)
    }

    /// A variable of the given family with this mean and coefficient of variation.
    pub fn of_mean_cov(family: Family, mean: f64, cov: f64) -> Result<Marginal, MarginalError> {
        let sd = mean.abs() * cov;
        match family {
            Family::Normal => Marginal::Normal { mean, sd },
            Family::LogNormal => Marginal::LogNormal { mean, sd },
            Family::ExtremeI => {
                let beta = sd * 6f64.sqrt() / std::f64::consts::PI;
                Marginal::ExtremeI { u: mean - EULER_GAMMA * beta, beta }
            }
        }
        .checked()
    }

    pub fn family(&self) -> Family {
        match self {
            Marginal::Normal { .. } => Family::Normal,
            Marginal::LogNormal { .. } => Family::LogNormal,
            Marginal::ExtremeI { .. } => Family::ExtremeI,
        }
    }

    pub fn mean(&self) -> f64 {
        match *self {
            Marginal::Normal { mean, .. } | Marginal::LogNormal { mean, .. } => mean,
            Marginal::ExtremeI { u, beta } => u + EULER_GAMMA * beta,
        }
    }

    pub fn sd(&self) -> f64 {
        match *self {
            Marginal::Normal { sd, .. } | Marginal::LogNormal { sd, .. } => sd,
            Marginal::ExtremeI { beta, .. } => std::f64::consts::PI * beta / 6f64.sqrt(),
        }
    }

    /// The family's own two parameters, named: (mean, sd), (mu_log, sigma_log) or (u, beta).
    pub fn params(&self) -> [(&'static str, f64); 2] {
        match *self {
            Marginal::Normal { mean, sd } => [("mean", mean), ("sd", sd)],
            Marginal::LogNormal { .. } => {
                let (mu, s) = self.log_params();
                [("mu_log", mu), ("sigma_log", s)]
            }
            Marginal::ExtremeI { u, beta } => [("u", u), ("beta", beta)],
        }
    }

    pub(crate) fn log_params(&self) -> (f64, f64) {
        match *self {
            Marginal::LogNormal { mean, sd } => {
                let s2 = (1.0 + (sd / mean).powi(2)).ln();
                (mean.ln() - s2 / 2.0, s2.sqrt())
            }
            _ => (f64::NAN, f64::NAN),
        }
    }

    /// x(u) alone, as [`Marginal::from_standard`] gives it (the same bits), with what does not
    /// depend on u computed once: the sampler's transform.
    pub fn value_at(&self) -> impl Fn(f64) -> f64 {
        let (mu, s) = self.log_params();
        let m = *self;
        move |z| match m {
            Marginal::Normal { mean, sd } => mean + sd * z,
            Marginal::LogNormal { .. } => (mu + s * z).exp(),
            Marginal::ExtremeI { u, beta } => {
                let nlp = if z > 0.0 { -(-phi(-z)).ln_1p() } else { -phi(z).ln() };
                u - beta * nlp.ln()
            }
        }
    }

    /// x(u) and dx/du.
    pub fn from_standard(&self, z: f64) -> (f64, f64) {
        match *self {
            Marginal::Normal { mean, sd } => (mean + sd * z, sd),
            Marginal::LogNormal { .. } => {
                let (mu, s) = self.log_params();
                let x = (mu + s * z).exp();
                (x, s * x)
            }
            Marginal::ExtremeI { u, beta } => {
                // -ln Phi(z), accurate for large z where Phi(z) rounds to 1.
                let nlp = if z > 0.0 { -(-phi(-z)).ln_1p() } else { -phi(z).ln() };
                let x = u - beta * nlp.ln();
                // f(x) = F(x) e^{-(x-u)/b} / b with F = Phi(z), e^{-(x-u)/b} = nlp.
                let f = phi(z) * nlp / beta;
                (x, density(z) / f)
            }
        }
    }

    /// F(x), the CDF.
    pub fn cdf(&self, x: f64) -> f64 {
        match *self {
            Marginal::Normal { mean, sd } => phi((x - mean) / sd),
            Marginal::LogNormal { .. } => {
                let (mu, s) = self.log_params();
                if x <= 0.0 {
                    0.0
                } else {
                    phi((x.ln() - mu) / s)
                }
            }
            Marginal::ExtremeI { u, beta } => (-(-(x - u) / beta).exp()).exp(),
        }
    }

    /// 1 - F(x), the survival function, accurate where F is near 1.
    pub fn sf(&self, x: f64) -> f64 {
        match *self {
            Marginal::Normal { mean, sd } => phi(-(x - mean) / sd),
            Marginal::LogNormal { .. } => {
                let (mu, s) = self.log_params();
                if x <= 0.0 {
                    1.0
                } else {
                    phi(-(x.ln() - mu) / s)
                }
            }
            Marginal::ExtremeI { u, beta } => -(-(-(x - u) / beta).exp()).exp_m1(),
        }
    }
}

/// The families a configuration names: the statistics' own (one vocabulary, `stats::Family`).
pub use stats::Family;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_family_keeps_its_mean_and_sd_and_maps_u_through_its_cdf() {
        for fam in [Family::Normal, Family::LogNormal, Family::ExtremeI] {
            let m = Marginal::of_mean_cov(fam, 2.0, 0.3).unwrap();
            assert!((m.mean() - 2.0).abs() < 1e-12 && (m.sd() - 0.6).abs() < 1e-12, "{fam:?}");
            for z in [-4.0, -1.0, 0.0, 0.5, 3.0, 7.0] {
                let (x, dx) = m.from_standard(z);
                // F(x(z)) = Phi(z), in the tail through the complements.
                let (f, p) = (m.cdf(x), phi(z));
                assert!((f - p).abs() < 1e-12 || ((1.0 - f) / (1.0 - p) - 1.0).abs() < 1e-6, "{fam:?} {z}: {f} {p}");
                // 1 - F(x(z)) = Phi(-z) relatively, far in the upper tail too.
                let (q, pq) = (m.sf(x), phi(-z));
                assert!((q / pq - 1.0).abs() < 1e-6 && (f + q - 1.0).abs() < 1e-12, "{fam:?} {z}: {q} {pq}");
                // dx/du against a central difference.
                let h = 1e-5;
                let fd = (m.from_standard(z + h).0 - m.from_standard(z - h).0) / (2.0 * h);
                assert!((dx / fd - 1.0).abs() < 1e-6, "{fam:?} {z}: {dx} {fd}");
            }
        }
    }

    #[test]
    fn bad_parameters_are_refused() {
        assert!(Marginal::of_mean_cov(Family::Normal, 1.0, -0.1).is_err());
        // A normal of zero spread is a constant: x(u) = mean.
        assert_eq!(Marginal::of_mean_cov(Family::Normal, 0.0, 0.25).unwrap().from_standard(2.0), (0.0, 0.0));
        assert!(Marginal::of_mean_cov(Family::LogNormal, -1.0, 0.1).is_err());
        assert!(Marginal::ExtremeI { u: f64::NAN, beta: 1.0 }.checked().is_err());
        assert_eq!(Marginal::ExtremeI { u: 0.1, beta: -1.0 }.checked().unwrap_err().to_string(), "beta = -1: must be a finite number above 0");
    }
}
