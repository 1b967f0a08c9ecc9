//! The bridge (paper Section 2): a 3D finite-element model of a simply supported
//! slab-on-girder bridge and its modal analysis (Eq. 6). Pure functions, no I/O.
//!
//! Rooms: element matrices ([`beam`], [`plate`], [`membrane`]); girder [`section`]s;
//! [`model`] (mesh, assembly, supports, loads); [`sparse`] storage and Cholesky (faer);
//! [`eigen`] (shift-invert Lanczos); [`modal`] (modes, their kinds, static influence fields).

pub mod beam;
pub mod calculix;
pub mod eigen;
pub mod field;
pub mod grid;
pub mod membrane;
pub mod modal;
pub mod model;
pub mod plan;
pub mod plate;
pub mod section;
pub mod sparse;

pub use model::{BridgeSpec, Material, Model, ModelError};

#[cfg(any(test, feature = "fixtures"))]
pub mod fixtures;
#[cfg(test)]
mod verify;
