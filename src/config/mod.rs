//! Configuration: `pipeline.toml` -> typed tables -> validated, resolved [`Plan`].

mod error;
mod plan;
mod raw;

pub use error::ConfigError;
pub use plan::{profile_points, profile_x0_m, Bridge, CoupledPlan, Design, ModesPlan, Plan, RoadPlan, VehiclePlan};
pub use raw::RawConfig;
