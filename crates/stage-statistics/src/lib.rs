//! The statistics stages of the paper's DAG, and the data models they share.
//!
//! ```text
//! coupled, response -> impact -> distribution -> confidence -> reliability -> report
//! ```
//!
//! - Stages, one file each: [`impact`] (Eq. 8), [`distribution`] (Eq. 9, Tables 3-4),
//!   [`confidence`] (Eqs. 10-11, Tables 5-6), [`reliability`] (the paper's future work) and
//!   [`report`] (every published number beside ours).
//! - The data models: [`sample`] (the impact factors grouped into cases, and the typed key of a
//!   statistic), [`check`] (a check against the paper, its kind, verdict and basis, and the
//!   verdict rules), [`paper`] (the published numbers), [`catalogue`] (the run's figures).
//! - The statistics the checks compare, each computed on one (re)sample of the replicates:
//!   [`tables`] (Tables 3-6 and Section 6), [`means`], [`refit`] (Eq. 11 refitted) and
//!   [`trends`] (the paper's statements on speed, span and roughness); [`bootstrap`] resamples
//!   the replicates and runs them all on each resample.
//!
//! The arrows inside point one way: the models (`sample`, `check`, `paper`, `catalogue`) import
//! no stage; the statistics import the models; `bootstrap` imports the statistics; the report
//! imports them all (`tests/layers.rs` fails on a module cycle).
//!
//! What other crates may name is the stages, the models, the handles and columns of the tables,
//! and the few functions the commands share (`trends::statistics` for a sweep's metrics,
//! `reliability::design_im` for `repro rate`); the statistics' internals (`tables`, `means`,
//! `refit`, the report's sections) are private, so the compiler holds that boundary.
//!
//! This crate links no plotting, page or command-line code: an edit of those reruns none of
//! these stages (its code fingerprint is this package's closure).

pub mod bootstrap;
pub mod catalogue;
pub mod check;
pub mod confidence;
pub mod distribution;
pub mod impact;
mod means;
pub mod paper;
mod refit;
pub mod reliability;
mod reliability_report;
pub mod report;
pub mod sample;
mod tables;
pub mod trends;
