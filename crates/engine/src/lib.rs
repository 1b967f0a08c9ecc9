//! The generic engine: a DAG of stages, a content-addressed cache, publishing. It knows
//! nothing about bridges; the application wires the study's stages into it.

pub mod fingerprint;
pub mod key;
pub mod publish;
pub mod runner;
pub mod shard;
pub mod stage;
pub mod store;
pub mod table;

pub use fingerprint::{Code, Fingerprints};
pub use key::{Dirty, Preimage};
pub use runner::{Mode, Pipeline, Report, State, Walk};
pub use shard::{CaseCount, Shard};
pub use stage::{batches_of, wire, Artifact, CaseSpec, Ctx, Handle, Node, Output, Stage, StageError, Wired};
pub use store::{Publish, Store};
pub use table::{Column, Table};
