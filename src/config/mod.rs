//! Configuration: `pipeline.toml` -> typed tables -> validated, resolved [`Plan`].
//!
//! One file per table (`design`, `road`, `modes`, `coupled`, `vehicle`, `statistics`,
//! `confidence`, `figures`, `bridges`, `limits`), each with its raw type as written, its plan
//! type and its checks (a `TryFrom`, or a `check` given the other checked tables it needs);
//! `plan.rs` assembles them, `parse.rs` reads the TOML, `checker.rs` holds what they share.

mod bridges;
mod checker;
pub mod compose;
mod confidence;
mod coupled;
mod design;
mod error;
mod figures;
mod limits;
mod modes;
mod parse;
mod plan;
mod road;
mod road_source;
mod statistics;
mod vehicle;

pub use bridges::Bridge;
pub use confidence::ConfidencePlan;
pub use coupled::CoupledPlan;
pub use design::Design;
pub use error::ConfigError;
pub use figures::FiguresPlan;
pub use modes::ModesPlan;
pub use parse::{read_bounded, read_text, ReadError, MAX_FILE_BYTES, MAX_PROFILE_BYTES};
pub use plan::{Plan, RawConfig};
pub use road::{profile_points, profile_x0_m, RoadPlan};
pub use road_source::{FileFormat, MeasuredRoad, Source, Window};
pub use statistics::StatisticsPlan;
pub use vehicle::VehiclePlan;
