//! Configuration tables: each `pipeline.toml` table the crossings read, from its raw type as
//! written to its checked, resolved type (units converted once).
//!
//! One file per table (`design`, `road` and `road_source`, `modes`, `coupled`, `vehicle`,
//! `bridges`), each with its raw type, its plan type and its checks (a `TryFrom`, or a
//! `check` given the other checked tables it needs); `checker.rs` holds what they share,
//! `parse.rs` reads files and TOML, `compose.rs` lays a file over its base. The statistics
//! tables and the whole plan's assembly are the `repro-plan` crate's: the crossings' code links
//! this crate, never the statistics.

pub mod bridges;
pub mod cell;
pub mod checker;
pub mod compose;
pub mod coupled;
pub mod design;
mod error;
pub mod modes;
pub mod parse;
pub mod road;
pub mod road_source;
pub mod vehicle;

pub use bridges::Bridge;
pub use cell::Cell;
pub use coupled::CoupledPlan;
pub use design::Design;
pub use error::ConfigError;
pub use modes::ModesPlan;
pub use parse::{read_bounded, read_text, ReadError, MAX_FILE_BYTES, MAX_PROFILE_BYTES};
pub use road::{profile_points, profile_x0_m, RoadPlan};
pub use road_source::{FileFormat, MeasuredRoad, Source, Window};
pub use vehicle::VehiclePlan;
