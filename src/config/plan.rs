//! The validated, resolved plan every stage reads. Units are converted here, once.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::raw::{RawBridge, RawConfig, RawRoad};
use super::ConfigError;
use crate::road::{Convention, RoadClass};

#[derive(Debug, Clone, Serialize)]
pub struct Plan {
    pub seed: u64,
    pub design: Design,
    pub road: RoadPlan,
    pub bridges: Vec<Bridge>,
}

#[derive(Debug, Clone, Serialize)]
pub struct Design {
    pub main_bridges: Vec<u32>,
    pub validation_bridges: Vec<u32>,
    pub load_cases: Vec<u8>,
    pub speeds_kmh: Vec<f64>,
    pub road_classes: Vec<RoadClass>,
    pub replicates: u32,
}

impl Design {
    /// Every bridge of the design, main ones first, without repeats.
    pub fn bridges(&self) -> Vec<u32> {
        let mut out: Vec<u32> = Vec::new();
        for b in self.main_bridges.iter().chain(&self.validation_bridges) {
            if !out.contains(b) {
                out.push(*b);
            }
        }
        out
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct RoadPlan {
    pub convention: Option<Convention>,
    /// phi(n0) per class, m3/cycle, resolved from the convention or given explicitly.
    pub phi_n0_m3: BTreeMap<RoadClass, f64>,
    pub n1_cycle_per_m: f64,
    pub n2_cycle_per_m: f64,
    pub bands: usize,
    pub spacing_m: f64,
    pub approach_m: f64,
    pub lead_m: f64,
    pub run_out_m: f64,
    pub sample_replicates: u32,
    pub periodogram_points: usize,
}

#[derive(Debug, Clone, Serialize)]
pub struct Bridge {
    pub id: u32,
    pub span_m: f64,
}

impl Plan {
    /// Reads and validates a configuration file.
    pub fn load(path: &Path) -> Result<Plan, ConfigError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| ConfigError::Read { path: path.to_path_buf(), source })?;
        Self::parse(&text, path)
    }

    /// Parses and validates configuration text (`path` only names it in errors).
    pub fn parse(text: &str, path: &Path) -> Result<Plan, ConfigError> {
        let raw: RawConfig = toml::from_str(text)
            .map_err(|e| ConfigError::Parse { path: path.to_path_buf(), message: e.to_string() })?;
        Checker { path: path.to_path_buf() }.plan(raw)
    }

    pub fn bridge(&self, id: u32) -> Option<&Bridge> {
        self.bridges.iter().find(|b| b.id == id)
    }
}

/// First grid point of a case's profile: the front axle starts `approach_m` before the bridge
/// and `lead_m` more is kept for the axles behind it.
pub fn profile_x0_m(road: &RoadPlan) -> f64 {
    -(road.approach_m + road.lead_m)
}

/// Number of grid points of a profile covering [x0, span + run_out].
pub fn profile_points(road: &RoadPlan, span_m: f64) -> usize {
    ((span_m + road.run_out_m - profile_x0_m(road)) / road.spacing_m).ceil() as usize + 1
}

struct Checker {
    path: PathBuf,
}

impl Checker {
    fn err(&self, key: &str, value: impl std::fmt::Display, allowed: &str) -> ConfigError {
        ConfigError::Invalid {
            path: self.path.clone(),
            key: key.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }
    }

    /// A finite number inside (lo, hi) or [lo, hi].
    fn num(&self, key: &str, v: f64, lo: f64, hi: f64, lo_open: bool) -> Result<f64, ConfigError> {
        let ok = v.is_finite() && (if lo_open { v > lo } else { v >= lo }) && v <= hi;
        if ok {
            Ok(v)
        } else {
            let b = if lo_open { "(" } else { "[" };
            Err(self.err(key, v, &format!("must be a finite number in {b}{lo}, {hi}]")))
        }
    }

    fn plan(&self, raw: RawConfig) -> Result<Plan, ConfigError> {
        if raw.seed > i64::MAX as u64 {
            return Err(self.err("seed", raw.seed, "must be at most 9223372036854775807"));
        }
        let bridges = self.bridges(&raw.bridges)?;
        let d = &raw.design;
        let known = |id: &u32| bridges.iter().any(|b| b.id == *id);
        for (key, list) in [("design.main_bridges", &d.main_bridges), ("design.validation_bridges", &d.validation_bridges)] {
            if let Some(bad) = list.iter().find(|b| !known(b)) {
                let ids: Vec<String> = bridges.iter().map(|b| b.id.to_string()).collect();
                return Err(self.err(key, bad, &format!("each id must be one of the [[bridges]] ids: {}", ids.join(", "))));
            }
        }
        if d.main_bridges.is_empty() {
            return Err(self.err("design.main_bridges", "[]", "must name at least one bridge"));
        }
        if d.load_cases.is_empty() || d.load_cases.iter().any(|lc| !(1..=2).contains(lc)) {
            return Err(self.err("design.load_cases", format!("{:?}", d.load_cases), "must be a non-empty list of 1 (one truck) and/or 2 (two trucks)"));
        }
        if d.speeds_kmh.is_empty() {
            return Err(self.err("design.speeds_kmh", "[]", "must list at least one speed"));
        }
        for (i, v) in d.speeds_kmh.iter().enumerate() {
            self.num(&format!("design.speeds_kmh[{i}]"), *v, 0.0, 300.0, true)?;
        }
        if d.road_classes.is_empty() {
            return Err(self.err("design.road_classes", "[]", "must list at least one road class"));
        }
        if !(1..=10_000).contains(&d.replicates) {
            return Err(self.err("design.replicates", d.replicates, "must be an integer in [1, 10000]"));
        }
        let road = self.road(&raw.road, &d.road_classes)?;
        for b in bridges.iter().filter(|b| d.main_bridges.contains(&b.id) || d.validation_bridges.contains(&b.id)) {
            let points = profile_points(&road, b.span_m);
            if points < road.periodogram_points {
                return Err(self.err("road.periodogram_points", road.periodogram_points, &format!("must not exceed the {points} points of bridge {}'s profile (road.approach_m + road.lead_m + span + road.run_out_m over road.spacing_m)", b.id)));
            }
        }
        let design = Design {
            main_bridges: d.main_bridges.clone(),
            validation_bridges: d.validation_bridges.clone(),
            load_cases: d.load_cases.clone(),
            speeds_kmh: d.speeds_kmh.clone(),
            road_classes: d.road_classes.clone(),
            replicates: d.replicates,
        };
        Ok(Plan { seed: raw.seed, design, road, bridges })
    }

    fn bridges(&self, raw: &[RawBridge]) -> Result<Vec<Bridge>, ConfigError> {
        let mut out: Vec<Bridge> = Vec::new();
        for (i, b) in raw.iter().enumerate() {
            if out.iter().any(|o| o.id == b.id) {
                return Err(self.err(&format!("bridges[{i}].id"), b.id, "bridge ids must be unique"));
            }
            let span_m = self.num(&format!("bridges[{i}].span_m"), b.span_m, 0.0, 500.0, true)?;
            out.push(Bridge { id: b.id, span_m });
        }
        Ok(out)
    }

    fn road(&self, r: &RawRoad, classes: &[RoadClass]) -> Result<RoadPlan, ConfigError> {
        let convention = match r.convention.as_str() {
            "omega-table" => Some(Convention::OmegaTable),
            "iso8608" => Some(Convention::Iso8608),
            "explicit" => None,
            other => return Err(self.err("road.convention", format!("{other:?}"), "must be \"omega-table\", \"iso8608\" or \"explicit\"")),
        };
        let mut phi = BTreeMap::new();
        for c in classes {
            let v = match convention {
                Some(conv) => conv.phi_n0(*c),
                None if *c == RoadClass::Smooth => 0.0,
                None => *r.phi_n0_m3.get(c).ok_or_else(|| {
                    self.err(&format!("road.phi_n0_m3.{}", c.name()), "(missing)", "with convention = \"explicit\" every class of design.road_classes needs a value")
                })?,
            };
            self.num(&format!("road.phi_n0_m3.{}", c.name()), v, 0.0, 1.0, false)?;
            phi.insert(*c, v);
        }
        if convention.is_some() && !r.phi_n0_m3.is_empty() {
            return Err(self.err("road.phi_n0_m3", "(given)", "is only read with convention = \"explicit\"; remove it or change the convention"));
        }
        let n1 = self.num("road.n1_cycle_per_m", r.n1_cycle_per_m, 0.0, 100.0, true)?;
        let n2 = self.num("road.n2_cycle_per_m", r.n2_cycle_per_m, 0.0, 100.0, true)?;
        if n1 >= n2 {
            return Err(self.err("road.n1_cycle_per_m", n1, &format!("must be below road.n2_cycle_per_m = {n2}")));
        }
        if !(1..=1_000_000).contains(&r.bands) {
            return Err(self.err("road.bands", r.bands, "must be an integer in [1, 1000000]"));
        }
        let dx = self.num("road.spacing_m", r.spacing_m, 0.0, 10.0, true)?;
        // Nyquist: the grid must resolve n2, with a margin for interpolation between points.
        if dx > 1.0 / (4.0 * n2) {
            return Err(self.err("road.spacing_m", dx, &format!("too coarse for road.n2_cycle_per_m = {n2}: must be at most 1/(4 n2) = {} m (4 points per shortest wavelength)", 1.0 / (4.0 * n2))));
        }
        let approach = self.num("road.approach_m", r.approach_m, 0.0, 10_000.0, false)?;
        let lead = self.num("road.lead_m", r.lead_m, 0.0, 10_000.0, false)?;
        let run_out = self.num("road.run_out_m", r.run_out_m, 0.0, 10_000.0, false)?;
        if !(0..=1000).contains(&r.sample_replicates) {
            return Err(self.err("road.sample_replicates", r.sample_replicates, "must be an integer in [0, 1000]"));
        }
        let pts = r.periodogram_points;
        if !pts.is_power_of_two() || !(64..=1 << 20).contains(&pts) {
            return Err(self.err("road.periodogram_points", pts, "must be a power of two in [64, 1048576]"));
        }
        Ok(RoadPlan {
            convention,
            phi_n0_m3: phi,
            n1_cycle_per_m: n1,
            n2_cycle_per_m: n2,
            bands: r.bands as usize,
            spacing_m: dx,
            approach_m: approach,
            lead_m: lead,
            run_out_m: run_out,
            sample_replicates: r.sample_replicates,
            periodogram_points: pts as usize,
        })
    }
}
