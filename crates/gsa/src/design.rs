//! What a study driver needs of a design, and the errors of building and analysing one.
//!
//! The driver's loop, for either design: take [`Design::points`] (unit-cube points in
//! evaluation order) or [`Design::values`] (the same points mapped through
//! [`Factor::value`]), run the model at each, and hand the outputs back in the same order
//! (NaN for a run that failed) to `elementary_effects` or `sobol_indices`.

use thiserror::Error;

use crate::bootstrap::LevelError;
use crate::factor::{Factor, FactorError};

/// A design of model runs in the unit cube of its factors.
pub trait Design {
    /// The factors, in coordinate order.
    fn factors(&self) -> &[Factor];

    /// Every point of the design, each with one unit coordinate per factor, in the order
    /// the outputs are expected back.
    fn points(&self) -> Vec<Vec<f64>>;

    /// The number of model runs, `points().len()`.
    fn runs(&self) -> usize;

    /// The points mapped to factor values by [`Factor::value`], in the same order.
    fn values(&self) -> Vec<Vec<f64>> {
        let f = self.factors();
        self.points().into_iter().map(|p| p.iter().zip(f).map(|(&u, f)| f.value(u)).collect()).collect()
    }
}

/// Why a design cannot be built or its outputs analysed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GsaError {
    /// A factor is invalid (the error names it).
    #[error(transparent)]
    Factor(#[from] FactorError),
    /// The study has no factors.
    #[error("a design needs at least one factor")]
    NoFactors,
    /// Morris levels p odd or below 2.
    #[error("Morris: the number of grid levels p must be even and at least 2, got {0}")]
    MorrisLevels(usize),
    /// Zero Morris trajectories.
    #[error("Morris: at least one trajectory is needed")]
    NoTrajectories,
    /// A Saltelli base sample size outside what the Sobol' sequence provides.
    #[error("Saltelli: the base sample size N must lie in 1..=65536 (sobol_burley's sequence length), got {0}")]
    SampleSize(usize),
    /// More factors than the 256 Sobol' dimensions can carry (A and B need 2k).
    #[error("Saltelli: {0} factors need twice as many Sobol' dimensions, more than the 256 available")]
    TooManyFactors(usize),
    /// The outputs do not match the design's points one to one.
    #[error("the design has {expected} points but {got} outputs were given")]
    OutputLength { expected: usize, got: usize },
    /// Too few Saltelli rows left once the rows with a failed run are dropped.
    #[error("Saltelli: only {0} rows have every output finite; at least 2 are needed")]
    TooFewRows(usize),
    /// A bootstrap level outside (0, 1).
    #[error(transparent)]
    Level(#[from] LevelError),
}

/// Validates a list of factors for a design: non-empty, each valid, names distinct.
pub(crate) fn check_factors(factors: &[Factor]) -> Result<(), GsaError> {
    if factors.is_empty() {
        return Err(GsaError::NoFactors);
    }
    crate::factor::validate(factors)?;
    Ok(())
}
