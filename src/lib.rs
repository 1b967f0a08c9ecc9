//! `repro`: regenerates Deng & Cai (2010), "Development of dynamic impact factor for
//! performance evaluation of existing multi-girder concrete bridges", Eng. Struct. 32:21-31,
//! from one configuration file.
//!
//! The application: the command line ([`cli`]), the statistics stages and the wiring of the
//! whole DAG ([`stages`]), the pictures ([`plot`]). The rooms are the workspace's crates
//! (`crates/`), and the compiler holds their layers, arrows pointing down only:
//! 1. physics: `bridge`, `road`, `vehicle`, `coupled`, `stats`, `codes`, `rng`, `reliability`,
//!    `rating` (pure functions,
//!    no I/O, the random generator passed in);
//! 2. the study: `config` (the crossings' tables), `study` (a cell into a ready crossing), the
//!    stage crates `stage-modes`, `stage-profiles`, `stage-coupled`;
//! 3. `plan` (the whole configuration checked), `engine` (a generic DAG runner and cache),
//!    and this package.
//!
//! The rooms are re-exported under their names, so `repro::road::Psd` is the road crate's.

pub mod cli;
pub mod fingerprints;
pub mod plot;
pub mod site;
pub mod stages;

pub use ::bridge;
pub use ::codes;
pub use ::coupled;
pub use ::engine;
pub use ::plan;
pub use ::rating;
pub use ::reliability;
pub use ::rng;
pub use ::road;
pub use ::stage_coupled;
pub use ::stage_modes;
pub use ::stage_profiles;
pub use ::stage_response;
pub use ::stats;
pub use ::study;
pub use ::vehicle;
