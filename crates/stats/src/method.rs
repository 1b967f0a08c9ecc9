//! The statistical choices a configuration makes: how a distribution is fitted and how the
//! chi-square intervals are laid out. Kept apart from the computations so that the
//! configuration (and every stage that reads it) does not depend on them.

use serde::{Deserialize, Serialize};

/// How a distribution's two parameters are estimated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FitMethod {
    Moments,
    MaximumLikelihood,
}

/// How the chi-square test's intervals are laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Intervals {
    /// n equal intervals between the sample's minimum and maximum (the paper's histograms).
    EqualWidth,
    /// The fitted distribution's quantiles: every interval expects N/n values.
    EqualProbability,
}
