//! Statistics of the impact factors (paper Section 5): fitted distributions and the
//! chi-square goodness-of-fit test of Eq. (9).

pub mod bootstrap;
pub mod chisq;
pub mod dist;
pub mod method;
pub mod trend;

pub use chisq::{chi_square, ChiSquare, ChiSquareError};
pub use dist::{fit, Dist, Family, FitError};
pub use method::{FitMethod, Intervals};
