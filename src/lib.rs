//! `repro`: regenerates Deng & Cai (2010), "Development of dynamic impact factor for
//! performance evaluation of existing multi-girder concrete bridges", Eng. Struct. 32:21-31,
//! from one configuration file.
//!
//! The application: the command line ([`cli`]), the page ([`site`]) and the wiring of the
//! whole DAG ([`stages`]). Every stage and every room is a crate of the workspace
//! (`crates/`); ARCHITECTURE.md maps them, their layers and their invariants.
//!
//! The rooms are re-exported under their names, so `repro::road::Psd` is the road crate's.

pub mod cli;
pub mod fingerprints;
pub mod site;
pub mod stages;

pub use ::bridge;
pub use ::codes;
pub use ::coupled;
pub use ::engine;
pub use ::gsa;
pub use ::plan;
pub use ::plot;
pub use ::rating;
pub use ::reliability;
pub use ::rng;
pub use ::road;
pub use ::stage_coupled;
pub use ::stage_figures;
pub use ::stage_modes;
pub use ::stage_profiles;
pub use ::stage_response;
pub use ::stage_statistics;
pub use ::stage_tails;
pub use ::stats;
pub use ::study;
pub use ::vehicle;
