//! The TOML file as written: one struct per table, unknown keys rejected. Nothing here is
//! trusted yet; `plan.rs` validates it into a [`super::Plan`].

use std::collections::BTreeMap;

use serde::Deserialize;

use crate::road::RoadClass;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawConfig {
    /// Master seed of every random stream.
    pub seed: u64,
    pub design: RawDesign,
    pub road: RawRoad,
    pub bridges: Vec<RawBridge>,
}

/// The experimental design: which crossings are run.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawDesign {
    /// Bridge ids (from `[[bridges]]`) of the main study: Tables 3-5.
    pub main_bridges: Vec<u32>,
    /// Bridge ids of the check of Section 6: Table 6.
    pub validation_bridges: Vec<u32>,
    pub load_cases: Vec<u8>,
    pub speeds_kmh: Vec<f64>,
    pub road_classes: Vec<RoadClass>,
    pub replicates: u32,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRoad {
    /// `omega-table`, `iso8608` or `explicit` (then `phi_n0_m3` gives every class).
    pub convention: String,
    #[serde(default)]
    pub phi_n0_m3: BTreeMap<RoadClass, f64>,
    pub n1_cycle_per_m: f64,
    pub n2_cycle_per_m: f64,
    pub bands: i64,
    pub spacing_m: f64,
    /// The truck's front axle starts this far before the bridge.
    pub approach_m: f64,
    /// Profile kept behind the start position, for the trailing axles.
    pub lead_m: f64,
    /// Profile beyond the bridge end, for the free-vibration phase.
    pub run_out_m: f64,
    /// Profiles per class written to `profiles_sample.parquet`.
    pub sample_replicates: u32,
    /// Points of the Hann-windowed periodogram in `profiles_stats.parquet` (a power of two).
    pub periodogram_points: u32,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBridge {
    pub id: u32,
    pub span_m: f64,
}
