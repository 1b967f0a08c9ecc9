//! Global sensitivity analysis of a model's scalar output over a box of uncertain factors:
//! Morris elementary effects for screening (Morris 1991; μ* of Campolongo, Cariboni & Saltelli
//! 2007) and first-order and total Sobol' indices on a Saltelli design (Saltelli et al. 2010,
//! Jansen 1999), each with bootstrap intervals.
//!
//! Pure computation: a design is a list of unit-cube points ([`Design::points`]), the caller
//! runs its model there and passes the outputs back in the same order. Every random choice
//! comes from a seeded ChaCha stream (`repro-rng`) or the scrambled Sobol' sequence's seed, so
//! a result depends on the seeds only, never on threads or run order.

pub mod bootstrap;
pub mod design;
pub mod factor;
pub mod morris;
pub mod sobol;

pub use bootstrap::{percentile_interval, quantile, Bootstrap, LevelError};
pub use design::{Design, GsaError};
pub use factor::{validate, Factor, FactorError, Scale};
pub use morris::{elementary_effects, morris_design, morris_design_with, mu_star_interval, MorrisDesign, MorrisStats, Step, Trajectory};
pub use sobol::{saltelli_design, sobol_indices, SaltelliDesign, SobolIndex, SobolResult, MAX_BASE_SAMPLES};
