//! `[limits]`: guards against runs that would take hours or exhaust memory, checked before any
//! work: the mesh, the profile's samples and the time steps of a crossing (its free vibration
//! included), estimated from the configuration alone, with the estimate in the message. The
//! steps are the run's own count ([`coupled::run::duration_s`], [`coupled::run::steps`]); the
//! only estimate is the first frequency of a bridge that the modes stage has not solved yet
//! ([`f1_bound_hz`]).

use serde::Deserialize;

use config::checker::{invalid, show, sig, Invalid};
use config::Bridge;
use config::Design;
use config::RoadPlan;

/// Cost model of the modal solve, from `repro bench modes` (README): 4.6 s at 26 814 DOFs,
/// growing as DOFs^1.34.
const MODES_S_AT: (f64, f64, f64) = (4.6, 26_814.0, 1.34);
/// Cost of one RK4 step of a crossing on one thread, from `repro bench coupled` (README).
const STEP_S: f64 = 4.6e-6;

/// Bounds on the cost of a run, estimated from the configuration alone.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RawLimits {
    /// Largest finite-element model of one bridge, in degrees of freedom.
    pub max_dofs: f64,
    /// Most RK4 steps of one crossing, its free vibration included.
    pub max_steps_per_crossing: f64,
    /// Most samples of one crossing's road profile (16 bytes each: elevation and slope).
    pub max_profile_points: f64,
}

impl Default for RawLimits {
    fn default() -> Self {
        Self { max_dofs: 200_000.0, max_steps_per_crossing: 1_000_000.0, max_profile_points: 10_000_000.0 }
    }
}

/// The checked bounds (not part of the plan: no stage reads them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    pub max_dofs: f64,
    pub max_steps_per_crossing: f64,
    pub max_profile_points: f64,
}

impl TryFrom<RawLimits> for Limits {
    type Error = Invalid;

    fn try_from(l: RawLimits) -> Result<Self, Invalid> {
        if !(l.max_dofs >= 1000.0 && l.max_dofs <= 1e8) {
            return Err(invalid("limits.max_dofs", show(l.max_dofs), "must be a number in [1000, 1e8]"));
        }
        if !(l.max_steps_per_crossing >= 1000.0 && l.max_steps_per_crossing <= 1e10) {
            return Err(invalid("limits.max_steps_per_crossing", show(l.max_steps_per_crossing), "must be a number in [1000, 1e10]"));
        }
        if !(l.max_profile_points >= 1000.0 && l.max_profile_points <= 1e9) {
            return Err(invalid("limits.max_profile_points", show(l.max_profile_points), "must be a number in [1000, 1e9]"));
        }
        Ok(Limits { max_dofs: l.max_dofs, max_steps_per_crossing: l.max_steps_per_crossing, max_profile_points: l.max_profile_points })
    }
}

impl Limits {
    /// The meshes of the bridges the modes stage solves (the design's, and those their
    /// calibration refers to), against `max_dofs`. Needs the checked `[[bridges]]` (in order:
    /// an error names `bridges[i]`) and `[design]`.
    pub fn check_meshes(&self, bridges: &[Bridge], d: &Design) -> Result<(), Invalid> {
        let used = |id: u32| d.main_bridges.contains(&id) || d.validation_bridges.contains(&id);
        let solved = |b: &Bridge| used(b.id) || bridges.iter().any(|o| used(o.id) && o.calibrate_like == Some(b.id));
        for (i, b) in bridges.iter().enumerate().filter(|(_, b)| solved(b)) {
            self.check_mesh(i, b)?;
        }
        Ok(())
    }

    /// The mesh's size from the configuration alone, against `max_dofs`, with the cost shown.
    fn check_mesh(&self, i: usize, b: &Bridge) -> Result<(), Invalid> {
        let layout = bridge::grid::Layout {
            span_m: b.span_m,
            element_length_m: b.element_length_m,
            intermediate_diaphragms: b.intermediate_diaphragms,
            deck_width_m: b.deck_width_m,
            element_width_m: b.element_width_m,
            girders: b.girders,
            girder_spacing_m: b.girder_spacing_m,
        };
        let (nx, ny) = layout.counts();
        let dofs = 6.0 * (nx + 1.0) * (ny + 1.0);
        let max_dofs = self.max_dofs;
        if dofs <= max_dofs {
            return Ok(());
        }
        let (s0, d0, p) = MODES_S_AT;
        let secs = s0 * (dofs / d0).powf(p);
        let key = if nx >= ny { ("element_length_m", b.element_length_m) } else { ("element_width_m", b.element_width_m) };
        Err(invalid(
            &format!("bridges[{i}].{}", key.0),
            key.1,
            &format!(
                "too fine: a mesh of {nx:.0} x {ny:.0} elements has {dofs:.3e} DOFs, more than limits.max_dofs = {max_dofs} (the modal solve alone would take about {}, from 4.6 s at 26 814 DOFs growing as DOFs^1.34)",
                duration(secs)
            ),
        ))
    }

    /// Each bridge's profile against `max_profile_points`: the samples from the start behind the
    /// approach to the end of the run-out, at `road.spacing_m`.
    pub fn check_profiles(&self, d: &Design, bridges: &[Bridge], road: &RoadPlan) -> Result<(), Invalid> {
        for b in bridges.iter().filter(|b| d.bridges().contains(&b.id)) {
            let points = (b.span_m + road.run_out_m + road.approach_m + road.lead_m) / road.spacing_m + 1.0;
            if points > self.max_profile_points {
                return Err(invalid(
                    "road.spacing_m",
                    show(road.spacing_m),
                    &format!(
                        "too fine: bridge {}'s profile would have {} samples ({} of memory a crossing), more than limits.max_profile_points = {}",
                        b.id,
                        sig(points, 4),
                        bytes(16.0 * points),
                        show(self.max_profile_points)
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The free vibration against the profile and the steps of every crossing against
    /// `max_steps_per_crossing`, with the design's total shown. The free vibration lasts
    /// `coupled.free_vibration_periods` periods of the first mode, which the modes stage has not
    /// solved yet: its frequency is bounded from below ([`f1_bound_hz`]), so the check errs on the
    /// long side. Needs the checked `[design]`, `[[bridges]]`, `[road]`, the vehicle's length
    /// (front to rear axle) and `coupled.dt_s` and `free_vibration_periods`.
    pub fn check_steps(
        &self,
        d: &Design,
        bridges: &[Bridge],
        road: &RoadPlan,
        vehicle_length_m: f64,
        dt_s: f64,
        periods: f64,
    ) -> Result<(), Invalid> {
        let max_steps = self.max_steps_per_crossing;
        let fastest = d.speeds_kmh.iter().copied().fold(0.0, f64::max) / 3.6;
        let mut worst: Option<(f64, f64, u32, f64, f64)> = None; // (steps, free_s, bridge, km/h, travel_s)
        for b in bridges.iter().filter(|b| d.bridges().contains(&b.id)) {
            let free_s = periods / f1_bound_hz(b, bridges);
            // The profile must hold the front axle until the free vibration ends (the run's check).
            let reach_m = vehicle_length_m + fastest * free_s;
            if reach_m > road.run_out_m {
                return Err(invalid(
                    "road.run_out_m",
                    show(road.run_out_m),
                    &format!(
                        "must exceed the vehicle's length ({} m) plus the free-vibration distance: at {} km/h, coupled.free_vibration_periods = {} periods of bridge {}'s first mode (at least {} Hz, estimated) take {} s, {} m (raise road.run_out_m or lower coupled.free_vibration_periods)",
                        sig(vehicle_length_m, 4),
                        sig(fastest * 3.6, 6),
                        show(periods),
                        b.id,
                        sig(f1_bound_hz(b, bridges), 3),
                        sig(free_s, 3),
                        sig(reach_m, 4)
                    ),
                ));
            }
            for &kmh in &d.speeds_kmh {
                let travel_s = coupled::run::duration_s(road.approach_m, b.span_m, vehicle_length_m, kmh / 3.6, 0.0);
                let s = coupled::run::steps(travel_s + free_s, dt_s);
                if worst.is_none_or(|w| s > w.0) {
                    worst = Some((s, free_s, b.id, kmh, travel_s));
                }
            }
        }
        let total = design_steps(d, bridges, road, vehicle_length_m, dt_s, periods);
        let Some((steps, free_s, id, kmh, travel_s)) = worst else { return Ok(()) };
        if steps <= max_steps {
            return Ok(());
        }
        let why = format!(
            "the slowest crossing (bridge {id}, {} km/h) takes {} RK4 steps ({} s on the road, {} s of free vibration), more than limits.max_steps_per_crossing = {}; the design {} steps, about {} of CPU at 4.6 us per step",
            sig(kmh, 6),
            sig(steps, 4),
            sig(travel_s, 4),
            sig(free_s, 4),
            show(max_steps),
            sig(total, 4),
            duration(total * STEP_S)
        );
        // The key that drives the cost: the free vibration when it is most of the time.
        if free_s > travel_s {
            Err(invalid("coupled.free_vibration_periods", show(periods), &format!("too long: {why}")))
        } else {
            Err(invalid("coupled.dt_s", show(dt_s), &format!("too fine: {why}")))
        }
    }
}

/// The RK4 steps of every crossing of the design, before the modes stage has run: the free
/// vibration from [`f1_bound_hz`], so an estimate on the long side (what `repro study` costs a
/// design point at).
pub fn design_steps(d: &Design, bridges: &[Bridge], road: &RoadPlan, vehicle_length_m: f64, dt_s: f64, periods: f64) -> f64 {
    let per_speed = (d.load_cases.len() * d.road_classes.len()) as f64 * d.replicates as f64;
    bridges
        .iter()
        .filter(|b| d.bridges().contains(&b.id))
        .map(|b| {
            let free_s = periods / f1_bound_hz(b, bridges);
            d.speeds_kmh
                .iter()
                .map(|&kmh| {
                    coupled::run::steps(coupled::run::duration_s(road.approach_m, b.span_m, vehicle_length_m, kmh / 3.6, 0.0) + free_s, dt_s)
                        * per_speed
                })
                .sum::<f64>()
        })
        .sum()
}

/// A low estimate of bridge `b`'s first vertical-bending frequency, Hz, before the modes stage
/// solves it, for the cost bounds only (no stage reads it). With `calibrate_f1_hz` it is that
/// target: the stage scales the stiffness to meet it exactly. Otherwise it is the simply
/// supported beam's f1 = (pi / 2 L^2) sqrt(EI / m) of the girders alone with every mass of the
/// cross-section: the deck, the diaphragms and the composite action only add stiffness to the
/// same mass, so the model's f1 is above it (Rayleigh; the model's uncalibrated f1 of the
/// paper's 7 bridges is 1.25-1.73 times it). For `calibrate_like` it is scaled by the
/// reference's target over the reference's beam value, never up. The run checks the profile
/// against the solved frequency too. (A margin of 2 on this bound refused the sensitivity
/// study's uncalibrated variant, whose run-out is long enough.)
pub fn f1_bound_hz(b: &Bridge, bridges: &[Bridge]) -> f64 {
    if let Some(f) = b.calibrate_f1_hz {
        return f;
    }
    let beam = |b: &Bridge| {
        let ei = b.girders as f64 * b.girder_e_pa * b.girder_inertia_m4;
        let m = b.density_kg_m3 * (b.girders as f64 * b.girder_area_m2 + b.deck_width_m * b.deck_thickness_m) + b.barrier_mass_kg_per_m;
        std::f64::consts::PI / (2.0 * b.span_m * b.span_m) * (ei / m).sqrt()
    };
    let own = beam(b);
    let scale = b.calibrate_like.and_then(|id| bridges.iter().find(|r| r.id == id)).and_then(|r| r.calibrate_f1_hz.map(|t| t / beam(r)));
    own * scale.unwrap_or(1.0).min(1.0)
}

fn bytes(b: f64) -> String {
    if b < 1e6 {
        format!("{} kB", sig(b / 1e3, 3))
    } else if b < 1e9 {
        format!("{} MB", sig(b / 1e6, 3))
    } else {
        format!("{} GB", sig(b / 1e9, 3))
    }
}

fn duration(secs: f64) -> String {
    if secs < 120.0 {
        format!("{secs:.0} s")
    } else if secs < 7200.0 {
        format!("{:.0} min", secs / 60.0)
    } else {
        format!("{:.1} h", secs / 3600.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use road::RoadClass;

    fn limits(text: &str) -> Result<Limits, String> {
        let raw: RawLimits = toml::from_str(text).map_err(|e| e.message().to_string())?;
        Limits::try_from(raw).map_err(|e| e.to_string())
    }

    fn bridge(id: u32, element_length_m: f64, calibrate_like: Option<u32>) -> Bridge {
        Bridge {
            id,
            span_m: 9.0,
            girders: 5,
            girder_spacing_m: 2.0,
            deck_width_m: 10.0,
            deck_thickness_m: 0.2,
            girder_type: "II".into(),
            girder_area_m2: 0.2,
            girder_inertia_m4: 0.02,
            girder_depth_m: 0.9,
            girder_yb_m: 0.4,
            girder_e_pa: 3e10,
            deck_e_pa: 2.5e10,
            density_kg_m3: 2400.0,
            poisson: 0.2,
            intermediate_diaphragms: 0,
            diaphragm_thickness_m: 0.25,
            diaphragm_clearance_m: 0.15,
            barrier_mass_kg_per_m: 0.0,
            element_length_m,
            element_width_m: 1.0,
            calibrate_f1_hz: None,
            calibrate_like,
            moment_capacity_knm: None,
        }
    }

    fn design(speeds_kmh: Vec<f64>) -> Design {
        Design {
            main_bridges: vec![1],
            validation_bridges: vec![],
            load_cases: vec![1, 2],
            speeds_kmh,
            road_classes: vec![RoadClass::Good],
            replicates: 10,
        }
    }

    #[test]
    fn the_paper_passes_and_a_long_free_vibration_names_its_key() {
        let text = include_str!("../../../pipeline.toml");
        let plan = crate::Plan::parse(text, std::path::Path::new("p.toml")).unwrap();
        for b in &plan.bridges {
            let f = f1_bound_hz(b, &plan.bridges);
            assert!(f > 0.5 && f < 20.0, "bridge {}: {f}", b.id);
        }
        let e =
            crate::Plan::parse(&text.replacen("free_vibration_periods = 1.0", "free_vibration_periods = 100.0", 1), std::path::Path::new("p.toml"))
                .unwrap_err()
                .to_string();
        assert!(e.contains("`road.run_out_m` = 40: must exceed the vehicle's length") && e.contains("coupled.free_vibration_periods = 100"), "{e}");
        let long =
            text.replacen("free_vibration_periods = 1.0", "free_vibration_periods = 100.0", 1).replacen("run_out_m = 40.0", "run_out_m = 9000.0", 1);
        let e = crate::Plan::parse(&long.replacen("dt_s = 0.002", "dt_s = 0.00002", 1), std::path::Path::new("p.toml")).unwrap_err().to_string();
        assert!(e.contains("`coupled.free_vibration_periods` = 100: too long") || e.contains("`coupled.dt_s` = 2e-5: too fine"), "{e}");
        let e =
            crate::Plan::parse(&text.replacen("spacing_m = 0.05", "spacing_m = 1e-9", 1), std::path::Path::new("p.toml")).unwrap_err().to_string();
        assert!(e.contains("`road.spacing_m` = 1e-9: too fine: bridge") && e.contains("limits.max_profile_points = 10000000"), "{e}");
    }

    #[test]
    fn limits_default_and_are_bounded() {
        assert_eq!(limits("").unwrap(), Limits { max_dofs: 200_000.0, max_steps_per_crossing: 1_000_000.0, max_profile_points: 10_000_000.0 });
        assert_eq!(limits("max_dofs = 1e4").unwrap().max_dofs, 1e4);
        assert_eq!(limits("max_dofs = 10").unwrap_err(), "`limits.max_dofs` = 10: must be a number in [1000, 1e8]");
        assert!(limits("max_steps_per_crossing = nan").unwrap_err().starts_with("`limits.max_steps_per_crossing` = NaN"));
        assert!(limits("max_step = 1").unwrap_err().starts_with("unknown field `max_step`"));
    }

    #[test]
    fn a_mesh_is_sized_from_its_layout_and_named_by_its_finer_direction() {
        let l = Limits { max_dofs: 1000.0, max_steps_per_crossing: 1e6, max_profile_points: 1e7 };
        // span 9 m at 1.5 m: 6 elements along x; across, 0.5 + 4 x 2 + 0.5 m at 1 m: 1 + 4 x 2 + 1 = 10.
        // 6 x 7 x 11 = 462 DOFs.
        assert!(l.check_meshes(&[bridge(1, 1.5, None)], &design(vec![60.0])).is_ok());
        // At 0.125 m: 72 x 10 elements, 6 x 73 x 11 = 4818 DOFs, named at element_length_m.
        let e = l.check_meshes(&[bridge(1, 0.125, None)], &design(vec![60.0])).unwrap_err().to_string();
        assert!(e.starts_with("`bridges[0].element_length_m` = 0.125: too fine: a mesh of 72 x 10 elements has 4.818e3 DOFs"), "{e}");
        // A bridge outside the design is sized when a design bridge is calibrated like it, not otherwise.
        assert!(l.check_meshes(&[bridge(1, 1.5, None), bridge(2, 0.125, None)], &design(vec![60.0])).is_ok());
        let e = l.check_meshes(&[bridge(1, 1.5, Some(2)), bridge(2, 0.125, None)], &design(vec![60.0])).unwrap_err().to_string();
        assert!(e.starts_with("`bridges[1].element_length_m`"), "{e}");
    }

    #[test]
    fn the_slowest_crossing_bounds_the_time_step() {
        // (20 + 9 + 6) m at 36 km/h = 10 m/s: 3.5 s, 3500 steps of 1 ms, within 3600 without
        // free vibration.
        let l = Limits { max_dofs: 1e5, max_steps_per_crossing: 3600.0, max_profile_points: 1e7 };
        let b = [bridge(1, 1.5, None)];
        let road = |approach_m: f64| RoadPlan {
            convention: None,
            phi_n0_m3: Default::default(),
            n1_cycle_per_m: 0.01,
            n2_cycle_per_m: 3.0,
            bands: 200,
            spacing_m: 0.05,
            approach_m,
            lead_m: 15.0,
            run_out_m: 40.0,
            sample_replicates: 1,
            periodogram_points: 256,
            measured: None,
        };
        assert!(l.check_steps(&design(vec![36.0, 72.0]), &b, &road(20.0), 6.0, 1e-3, 0.0).is_ok());
        let e = l.check_steps(&design(vec![72.0, 30.0]), &b, &road(20.0), 6.0, 1e-3, 0.0).unwrap_err().to_string();
        // 4200 steps at 30 km/h; the design: (4200 + 1750) x 2 load cases x 1 class x 10 replicates = 1.19e5.
        assert!(e.starts_with("`coupled.dt_s` = 0.001: too fine: the slowest crossing (bridge 1, 30 km/h) takes 4200 RK4 steps (4.2 s on the road, 0 s of free vibration)"), "{e}");
        assert!(e.contains("the design 119000 steps, about 1 s of CPU"), "{e}");
        // The free vibration counts: one period of this beam's low estimate is most of the time.
        // This beam's low estimate: pi / (2 L^2) sqrt(EI / m) = 12.52 Hz.
        let f = f1_bound_hz(&b[0], &b);
        assert!((f - 12.52).abs() < 0.01, "{f}");
        // 100 periods, 8 s, need 86 m of run-out at 36 km/h.
        let e = l.check_steps(&design(vec![36.0]), &b, &road(0.0), 6.0, 1e-3, 100.0).unwrap_err().to_string();
        assert!(e.starts_with("`road.run_out_m` = 40: must exceed the vehicle's length (6 m) plus the free-vibration distance: at 36 km/h"), "{e}");
        let far = RoadPlan { run_out_m: 200.0, ..road(0.0) };
        let e = l.check_steps(&design(vec![36.0]), &b, &far, 6.0, 1e-3, 100.0).unwrap_err().to_string();
        assert!(e.starts_with("`coupled.free_vibration_periods` = 100: too long: the slowest crossing (bridge 1, 36 km/h) takes 9489 RK4 steps (1.5 s on the road, 7.989 s of free vibration)"), "{e}");
    }
}
