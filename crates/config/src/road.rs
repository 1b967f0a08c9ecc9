//! `[road]`: the PSD of Eq. (4) per class, the profile grid, and how far the profile reaches
//! before and after the bridge.

use std::collections::BTreeMap;

use serde::{Deserialize, Deserializer, Serialize};

use super::checker::{invalid, num, one_of, Invalid};
use super::road_source::{FileFormat, MeasuredRoad, RawSource, Source, Window};
use road::{Convention, RoadClass};

/// How `phi(n0)` is found per class: a convention of the road room, or `phi_n0_m3`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RawConvention {
    OmegaTable,
    Iso8608,
    Explicit,
}

impl RawConvention {
    /// The TOML spellings.
    pub const NAMES: [(&'static str, RawConvention); 3] =
        [("omega-table", RawConvention::OmegaTable), ("iso8608", RawConvention::Iso8608), ("explicit", RawConvention::Explicit)];

    /// The road room's convention; `None` for `explicit`.
    pub fn convention(self) -> Option<Convention> {
        match self {
            RawConvention::OmegaTable => Some(Convention::OmegaTable),
            RawConvention::Iso8608 => Some(Convention::Iso8608),
            RawConvention::Explicit => None,
        }
    }
}

impl<'de> Deserialize<'de> for RawConvention {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        one_of(d, &Self::NAMES)
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRoad {
    /// `omega-table`, `iso8608` or `explicit` (then `phi_n0_m3` gives every class).
    pub convention: RawConvention,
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
    /// `synthetic` (default), `file` or `matched`: see `road_source.rs`.
    #[serde(default)]
    pub source: Option<Source>,
    /// The measured profile of `file` and `matched`, relative to the configuration's folder.
    #[serde(default)]
    pub file: Option<String>,
    #[serde(default)]
    pub format: Option<FileFormat>,
    #[serde(default)]
    pub track: Option<i64>,
    #[serde(default)]
    pub window: Option<Window>,
    #[serde(default)]
    pub fit_n_lo_cycle_per_m: Option<f64>,
    #[serde(default)]
    pub fit_n_hi_cycle_per_m: Option<f64>,
    #[serde(default)]
    pub welch_segment_m: Option<f64>,
}

impl RawRoad {
    /// The keys of a measured road, taken out of the table.
    pub fn take_source(&mut self) -> RawSource {
        RawSource {
            source: self.source.take(),
            file: self.file.take(),
            format: self.format.take(),
            track: self.track.take(),
            window: self.window.take(),
            fit_n_lo_cycle_per_m: self.fit_n_lo_cycle_per_m.take(),
            fit_n_hi_cycle_per_m: self.fit_n_hi_cycle_per_m.take(),
            welch_segment_m: self.welch_segment_m.take(),
        }
    }

    /// The class ladder a measured road is placed on: the convention's classes, or the
    /// explicit `phi_n0_m3` table.
    pub fn ladder(&self) -> Vec<(RoadClass, f64)> {
        match self.convention.convention() {
            Some(c) => RoadClass::ROUGH.iter().map(|k| (*k, c.phi_n0(*k))).collect(),
            None => self.phi_n0_m3.iter().map(|(k, v)| (*k, *v)).collect(),
        }
    }

    /// The convention as written, for messages.
    pub fn convention_name(&self) -> &'static str {
        RawConvention::NAMES.iter().find(|(_, c)| *c == self.convention).map_or("", |(n, _)| n)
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
    /// A measured road (`road.source = "file"` or `"matched"`); absent (and not serialised,
    /// so synthetic studies keep their keys) for `synthetic`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub measured: Option<MeasuredRoad>,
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

/// Checks the road table for the design's road classes (`classes`, from `[design]`): the
/// classes that need a `phi(n0)`.
/// `measured` is the road of `road.file`, already read (`road_source::load`).
pub fn check(r: RawRoad, classes: &[RoadClass], measured: Option<MeasuredRoad>) -> Result<RoadPlan, Invalid> {
    let convention = r.convention.convention();
    let mut phi = BTreeMap::new();
    for c in classes {
        let v = match convention {
            Some(conv) => conv.phi_n0(*c),
            None if *c == RoadClass::Smooth => 0.0,
            None => *r.phi_n0_m3.get(c).ok_or_else(|| {
                invalid(
                    &format!("road.phi_n0_m3.{}", c.name()),
                    "(missing)",
                    "with convention = \"explicit\" every class of design.road_classes needs a value",
                )
            })?,
        };
        num(&format!("road.phi_n0_m3.{}", c.name()), v, 0.0, 1.0, false)?;
        phi.insert(*c, v);
    }
    if convention.is_some() && !r.phi_n0_m3.is_empty() {
        return Err(invalid("road.phi_n0_m3", "(given)", "is only read with convention = \"explicit\"; remove it or change the convention"));
    }
    let n1 = num("road.n1_cycle_per_m", r.n1_cycle_per_m, 0.0, 100.0, true)?;
    let n2 = num("road.n2_cycle_per_m", r.n2_cycle_per_m, 0.0, 100.0, true)?;
    if n1 >= n2 {
        return Err(invalid("road.n1_cycle_per_m", n1, &format!("must be below road.n2_cycle_per_m = {n2}")));
    }
    if !(1..=1_000_000).contains(&r.bands) {
        return Err(invalid("road.bands", r.bands, "must be an integer in [1, 1000000]"));
    }
    let dx = num("road.spacing_m", r.spacing_m, 0.0, 10.0, true)?;
    // Nyquist: the grid must resolve n2, with a margin for interpolation between points.
    if dx > 1.0 / (4.0 * n2) {
        return Err(invalid(
            "road.spacing_m",
            dx,
            &format!(
                "too coarse for road.n2_cycle_per_m = {n2}: must be at most 1/(4 n2) = {} m (4 points per shortest wavelength)",
                1.0 / (4.0 * n2)
            ),
        ));
    }
    let approach = num("road.approach_m", r.approach_m, 0.0, 10_000.0, false)?;
    let lead = num("road.lead_m", r.lead_m, 0.0, 10_000.0, false)?;
    let run_out = num("road.run_out_m", r.run_out_m, 0.0, 10_000.0, false)?;
    if !(0..=1000).contains(&r.sample_replicates) {
        return Err(invalid("road.sample_replicates", r.sample_replicates, "must be an integer in [0, 1000]"));
    }
    let pts = r.periodogram_points;
    if !pts.is_power_of_two() || !(64..=1 << 20).contains(&pts) {
        return Err(invalid("road.periodogram_points", pts, "must be a power of two in [64, 1048576]"));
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
        measured,
    })
}

/// The periodogram fits in the profile of every bridge of the design: `spans` holds their
/// (id, span in m), from `[[bridges]]` and `[design]`.
pub fn check_periodogram(road: &RoadPlan, spans: &[(u32, f64)]) -> Result<(), Invalid> {
    for (id, span_m) in spans {
        let points = profile_points(road, *span_m);
        if points < road.periodogram_points {
            return Err(invalid("road.periodogram_points", road.periodogram_points, &format!("must not exceed the {points} points of bridge {id}'s profile (road.approach_m + road.lead_m + span + road.run_out_m over road.spacing_m)")));
        }
    }
    Ok(())
}

/// The profile holds the whole vehicle, of `length_m` front to rear axle (from `[vehicle]`),
/// behind its start and beyond the bridge.
pub fn check_vehicle_length(road: &RoadPlan, length_m: f64) -> Result<(), Invalid> {
    if length_m > road.lead_m {
        return Err(invalid(
            "road.lead_m",
            road.lead_m,
            &format!("must be at least the vehicle's length, {length_m:.3} m (front to rear axle), so its rear axle starts on the profile"),
        ));
    }
    if length_m >= road.run_out_m {
        return Err(invalid(
            "road.run_out_m",
            road.run_out_m,
            &format!("must exceed the vehicle's length, {length_m:.3} m, plus the free-vibration distance"),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const OK: &str = "convention = \"omega-table\"\nn1_cycle_per_m = 0.01\nn2_cycle_per_m = 3.0\nbands = 200\nspacing_m = 0.05\napproach_m = 20.0\nlead_m = 15.0\nrun_out_m = 40.0\nsample_replicates = 2\nperiodogram_points = 256\n";
    const CLASSES: [RoadClass; 2] = [RoadClass::Good, RoadClass::Poor];

    fn road(text: &str) -> Result<RoadPlan, String> {
        let raw: RawRoad = toml::from_str(text).map_err(|e| e.message().to_string())?;
        check(raw, &CLASSES, None).map_err(|e| e.to_string())
    }

    #[test]
    fn the_conventions_are_spelled_as_in_the_toml() {
        let r = road(OK).unwrap();
        assert_eq!(r.convention, Some(Convention::OmegaTable));
        assert_eq!(r.phi_n0_m3[&RoadClass::Good], Convention::OmegaTable.phi_n0(RoadClass::Good));
        assert_eq!(road(&OK.replace("omega-table", "iso8608")).unwrap().convention, Some(Convention::Iso8608));
        let r = road(&OK.replace("\"omega-table\"", "\"explicit\"\nphi_n0_m3 = { good = 1e-6, poor = 2e-6 }")).unwrap();
        assert_eq!((r.convention, r.phi_n0_m3[&RoadClass::Poor]), (None, 2e-6));
        // The road room's own spellings are the config's.
        for (name, raw) in RawConvention::NAMES {
            if let Some(c) = raw.convention() {
                assert_eq!(serde_json::to_value(c).unwrap(), serde_json::Value::String(name.into()));
            }
        }
    }

    #[test]
    fn the_profile_grid_covers_approach_lead_span_and_run_out() {
        let r = road(OK).unwrap();
        assert_eq!(profile_x0_m(&r), -35.0);
        // (10 + 40 + 35) / 0.05 = 1700 intervals, 1701 points.
        assert_eq!(profile_points(&r, 10.0), 1701);
        assert!(check_periodogram(&r, &[(1, 10.0)]).is_ok());
        let small = RoadPlan { periodogram_points: 2048, ..r.clone() };
        assert!(check_periodogram(&small, &[(7, 10.0)]).unwrap_err().to_string().contains("the 1701 points of bridge 7's profile"));
        assert!(check_vehicle_length(&r, 15.0).is_ok());
        assert!(check_vehicle_length(&r, 15.1)
            .unwrap_err()
            .to_string()
            .starts_with("`road.lead_m` = 15: must be at least the vehicle's length, 15.100 m"));
        let short = RoadPlan { run_out_m: 10.0, ..r };
        assert!(check_vehicle_length(&short, 10.0).unwrap_err().to_string().starts_with("`road.run_out_m` = 10: must exceed"));
    }

    #[test]
    fn bad_roads_name_the_key() {
        for (from, to, want) in [
            ("\"omega-table\"", "\"iso\"", "invalid value: string \"iso\", expected one of \"omega-table\", \"iso8608\", \"explicit\""),
            ("\"omega-table\"", "3", "invalid type: integer `3`, expected a string"),
            ("\"omega-table\"", "\"explicit\"\nphi_n0_m3 = { good = 1e-6 }", "`road.phi_n0_m3.poor` = (missing)"),
            (
                "\"omega-table\"",
                "\"explicit\"\nphi_n0_m3 = { good = -1e-6, poor = 1e-6 }",
                "`road.phi_n0_m3.good` = -1e-6: must be a finite number in [0, 1]",
            ),
            (
                "\"omega-table\"",
                "\"iso8608\"\nphi_n0_m3 = { good = 1e-6 }",
                "`road.phi_n0_m3` = (given): is only read with convention = \"explicit\"",
            ),
            ("n1_cycle_per_m = 0.01", "n1_cycle_per_m = 5.0", "`road.n1_cycle_per_m` = 5: must be below road.n2_cycle_per_m = 3"),
            ("n2_cycle_per_m = 3.0", "n2_cycle_per_m = inf", "`road.n2_cycle_per_m` = inf"),
            ("bands = 200", "bands = 0", "`road.bands` = 0: must be an integer in [1, 1000000]"),
            ("spacing_m = 0.05", "spacing_m = 0.5", "`road.spacing_m` = 0.5: too coarse for road.n2_cycle_per_m = 3"),
            ("lead_m = 15.0", "lead_m = -1.0", "`road.lead_m` = -1"),
            ("sample_replicates = 2", "sample_replicates = 1001", "`road.sample_replicates` = 1001"),
            ("periodogram_points = 256", "periodogram_points = 300", "`road.periodogram_points` = 300: must be a power of two"),
            ("periodogram_points = 256", "periodogram_points = 32", "`road.periodogram_points` = 32: must be a power of two in [64, 1048576]"),
        ] {
            assert!(OK.contains(from), "{from}");
            let e = road(&OK.replacen(from, to, 1)).unwrap_err();
            assert!(e.starts_with(want), "{to}: {e}");
        }
    }
}
