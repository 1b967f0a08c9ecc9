//! Factors of a sensitivity study and their map from the unit cube.
//!
//! Both designs (Morris, Saltelli) are built in the unit cube [0, 1]^k; each coordinate u is
//! mapped to the value of its factor by [`Factor::value`]:
//!
//! * `Scale::Linear`: x = lo + u (hi − lo);
//! * `Scale::Log`: ln x = ln lo + u (ln hi − ln lo), i.e. x = lo (hi / lo)^u (needs lo > 0);
//! * `Scale::Levels(n)`: the level index i = floor(u n), held to n − 1 (so u = 1, a Morris
//!   grid point, is the last level), and the value lo + i (hi − lo) / (n − 1), the n levels
//!   spaced evenly from lo to hi. A driver that picks from a list of n items uses
//!   [`Factor::level`] for the index itself.

use thiserror::Error;

/// How a factor's unit coordinate is spread over its range.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scale {
    /// Evenly in the value: x = lo + u (hi − lo).
    Linear,
    /// Evenly in ln x between ln lo and ln hi (lo > 0).
    Log,
    /// A discrete factor of n ≥ 2 levels: index floor(u n), values evenly from lo to hi.
    Levels(u32),
}

/// One uncertain input of a sensitivity study: a name, a range [lo, hi] and a scale.
#[derive(Debug, Clone, PartialEq)]
pub struct Factor {
    /// The name errors and results report the factor by.
    pub name: String,
    /// The lower end of the range (the value at u = 0).
    pub lo: f64,
    /// The upper end of the range (the value at u = 1).
    pub hi: f64,
    /// How u in [0, 1] is spread over [lo, hi].
    pub scale: Scale,
}

/// Why a factor (or a list of factors) cannot span a design; each names the factor.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FactorError {
    /// A bound is NaN or infinite.
    #[error("factor `{name}`: the bounds must be finite, got [{lo}, {hi}]")]
    NonFinite { name: String, lo: f64, hi: f64 },
    /// lo ≥ hi: the range is empty (a point) or inverted.
    #[error("factor `{name}`: empty or inverted range [{lo}, {hi}] (lo < hi is needed)")]
    EmptyRange { name: String, lo: f64, hi: f64 },
    /// A log-scale factor whose lower bound is not positive.
    #[error("factor `{name}`: a log scale needs lo > 0, got lo = {lo}")]
    LogNonPositive { name: String, lo: f64 },
    /// A discrete factor of fewer than two levels (it could not vary).
    #[error("factor `{name}`: Levels({levels}) has fewer than 2 levels")]
    TooFewLevels { name: String, levels: u32 },
    /// Two factors of one study share a name (results are reported by name).
    #[error("factor `{name}` appears more than once")]
    DuplicateName { name: String },
}

impl Factor {
    /// A validated factor (see [`Factor::validate`]).
    pub fn new(name: impl Into<String>, lo: f64, hi: f64, scale: Scale) -> Result<Factor, FactorError> {
        let f = Factor { name: name.into(), lo, hi, scale };
        f.validate()?;
        Ok(f)
    }

    /// A validated linear-scale factor on [lo, hi].
    pub fn linear(name: impl Into<String>, lo: f64, hi: f64) -> Result<Factor, FactorError> {
        Factor::new(name, lo, hi, Scale::Linear)
    }

    /// Checks, in this order: finite bounds, lo < hi, lo > 0 on a log scale, n ≥ 2 levels.
    pub fn validate(&self) -> Result<(), FactorError> {
        let (name, lo, hi) = (self.name.clone(), self.lo, self.hi);
        if !lo.is_finite() || !hi.is_finite() {
            return Err(FactorError::NonFinite { name, lo, hi });
        }
        if !(lo < hi) {
            return Err(FactorError::EmptyRange { name, lo, hi });
        }
        match self.scale {
            Scale::Log if !(lo > 0.0) => Err(FactorError::LogNonPositive { name, lo }),
            Scale::Levels(levels) if levels < 2 => Err(FactorError::TooFewLevels { name, levels }),
            _ => Ok(()),
        }
    }

    /// The factor's value at unit coordinate u (u is held to [0, 1]); the maps are in the
    /// module documentation. Every value lies in [lo, hi], and u = 0 and u = 1 give lo and
    /// hi exactly.
    pub fn value(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        if u == 0.0 {
            return self.lo;
        }
        if u == 1.0 {
            return self.hi;
        }
        let x = match self.scale {
            Scale::Linear => self.lo + u * (self.hi - self.lo),
            Scale::Log => (self.lo.ln() + u * (self.hi.ln() - self.lo.ln())).exp(),
            Scale::Levels(n) => {
                let i = self.level(u).unwrap_or(0);
                self.lo + i as f64 * (self.hi - self.lo) / (n.max(2) - 1) as f64
            }
        };
        // Rounding in exp (or lo + u (hi − lo)) may step just past an end.
        x.clamp(self.lo, self.hi)
    }

    /// The level index floor(u n), held to 0..n − 1, of a `Levels(n)` factor; None for a
    /// continuous one.
    pub fn level(&self, u: f64) -> Option<usize> {
        match self.scale {
            Scale::Levels(n) => {
                let n = n.max(1) as usize;
                Some(((u.clamp(0.0, 1.0) * n as f64).floor() as usize).min(n - 1))
            }
            _ => None,
        }
    }
}

/// Validates every factor and that their names are distinct (the first fault is returned).
pub fn validate(factors: &[Factor]) -> Result<(), FactorError> {
    for (i, f) in factors.iter().enumerate() {
        f.validate()?;
        if factors[..i].iter().any(|g| g.name == f.name) {
            return Err(FactorError::DuplicateName { name: f.name.clone() });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn raw(name: &str, lo: f64, hi: f64, scale: Scale) -> Factor {
        Factor { name: name.into(), lo, hi, scale }
    }

    #[test]
    fn each_validation_error_names_the_factor() {
        let cases = [
            (raw("span", f64::NAN, 1.0, Scale::Linear), "finite"),
            (raw("span", 0.0, f64::INFINITY, Scale::Linear), "finite"),
            (raw("span", 2.0, 2.0, Scale::Linear), "empty or inverted"),
            (raw("span", 3.0, 2.0, Scale::Linear), "empty or inverted"),
            (raw("span", 0.0, 2.0, Scale::Log), "log scale"),
            (raw("span", -1.0, 2.0, Scale::Log), "log scale"),
            (raw("span", 0.0, 2.0, Scale::Levels(1)), "fewer than 2 levels"),
            (raw("span", 0.0, 2.0, Scale::Levels(0)), "fewer than 2 levels"),
        ];
        for (f, what) in cases {
            let e = f.validate().expect_err(what);
            let msg = e.to_string();
            assert!(msg.contains("`span`") && msg.contains(what), "{msg}");
            assert_eq!(Factor::new(f.name.clone(), f.lo, f.hi, f.scale).unwrap_err().to_string(), msg);
        }
        assert!(raw("ok", 0.5, 2.0, Scale::Log).validate().is_ok());
        assert!(raw("ok", 0.0, 2.0, Scale::Levels(2)).validate().is_ok());
        let dup = [raw("a", 0.0, 1.0, Scale::Linear), raw("b", 0.0, 1.0, Scale::Linear), raw("a", 1.0, 2.0, Scale::Log)];
        assert!(validate(&dup).unwrap_err().to_string().contains("`a`"));
        let bad_second = [raw("a", 0.0, 1.0, Scale::Linear), raw("damping", 1.0, 0.0, Scale::Linear)];
        assert!(validate(&bad_second).unwrap_err().to_string().contains("`damping`"));
    }

    #[test]
    fn the_maps_hit_their_ends_and_stay_in_range() {
        let lin = Factor::linear("l", -2.0, 6.0).unwrap();
        let log = Factor::new("g", 0.01, 100.0, Scale::Log).unwrap();
        let lev = Factor::new("d", 1.0, 4.0, Scale::Levels(4)).unwrap();
        assert_eq!((lin.value(0.0), lin.value(0.25), lin.value(1.0)), (-2.0, 0.0, 6.0));
        assert_eq!((log.value(0.0), log.value(1.0)), (0.01, 100.0));
        assert!((log.value(0.5) - 1.0).abs() < 1e-12, "geometric midpoint {}", log.value(0.5));
        assert!((log.value(0.25) - 0.1).abs() < 1e-12);
        // floor(u n): [0, 1/4) -> 0, [1/4, 1/2) -> 1, ..., and u = 1 -> the last level.
        let idx: Vec<_> = [0.0, 0.2499, 0.25, 0.5, 0.74, 0.99, 1.0].iter().map(|&u| lev.level(u).unwrap()).collect();
        assert_eq!(idx, [0, 0, 1, 2, 2, 3, 3]);
        assert_eq!([0.0, 0.3, 0.6, 1.0].map(|u| lev.value(u)), [1.0, 2.0, 3.0, 4.0]);
        assert_eq!(lin.level(0.5), None);
        for i in 0..=1000 {
            let u = i as f64 / 1000.0;
            for f in [&lin, &log, &lev] {
                let x = f.value(u);
                assert!((f.lo..=f.hi).contains(&x), "{} at {u}: {x}", f.name);
            }
        }
    }
}
