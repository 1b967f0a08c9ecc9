//! The integration tests, one binary (the workspace links polars once for all of them): the real
//! `repro` in temporary directories, the engine on test stages, the fingerprints, the layers.
//! Each file of `tests/` is a module; `cargo test --release --test integration -- cli::` runs one.

mod common;

mod browser;
mod calculix;
mod cli;
mod config_props;
mod engine;
mod faults;
mod fingerprint;
mod gsa_study;
mod layers;
mod magnitudes;
mod outputs;
mod road_source;
mod shard;
mod studies;
