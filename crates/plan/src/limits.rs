//! `[limits]`: guards against runs that would take hours, checked before any work: the cost of
//! the mesh and of the time step, estimated from the configuration alone, with the estimate in
//! the message.

use serde::Deserialize;

use config::checker::{invalid, Invalid};
use config::Bridge;
use config::Design;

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
    /// Most RK4 steps of one crossing (before its free vibration).
    pub max_steps_per_crossing: f64,
}

impl Default for RawLimits {
    fn default() -> Self {
        Self { max_dofs: 200_000.0, max_steps_per_crossing: 1_000_000.0 }
    }
}

/// The checked bounds (not part of the plan: no stage reads them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    pub max_dofs: f64,
    pub max_steps_per_crossing: f64,
}

impl TryFrom<RawLimits> for Limits {
    type Error = Invalid;

    fn try_from(l: RawLimits) -> Result<Self, Invalid> {
        if !(l.max_dofs >= 1000.0 && l.max_dofs <= 1e8) {
            return Err(invalid("limits.max_dofs", l.max_dofs, "must be a number in [1000, 1e8]"));
        }
        if !(l.max_steps_per_crossing >= 1000.0 && l.max_steps_per_crossing <= 1e10) {
            return Err(invalid("limits.max_steps_per_crossing", l.max_steps_per_crossing, "must be a number in [1000, 1e10]"));
        }
        Ok(Limits { max_dofs: l.max_dofs, max_steps_per_crossing: l.max_steps_per_crossing })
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

    /// The time step's cost: RK4 steps of the slowest crossing against
    /// `max_steps_per_crossing`, with the design's total shown. Needs the checked `[design]`,
    /// `[[bridges]]` (their spans), `road.approach_m`, the vehicle's length (front to rear
    /// axle) and `coupled.dt_s`.
    pub fn check_steps(&self, d: &Design, bridges: &[Bridge], approach_m: f64, vehicle_length_m: f64, dt_s: f64) -> Result<(), Invalid> {
        let max_steps = self.max_steps_per_crossing;
        let steps = |span_m: f64, kmh: f64| (approach_m + span_m + vehicle_length_m) / (kmh / 3.6) / dt_s;
        let slowest = d.speeds_kmh.iter().copied().fold(f64::INFINITY, f64::min);
        let mut worst = (0.0, 0);
        let mut total = 0.0;
        for id in d.bridges() {
            let Some(b) = bridges.iter().find(|b| b.id == id) else { continue };
            let s = steps(b.span_m, slowest);
            if s > worst.0 {
                worst = (s, id);
            }
            let per_class: f64 = d.speeds_kmh.iter().map(|v| steps(b.span_m, *v)).sum();
            total += per_class * (d.load_cases.len() * d.road_classes.len()) as f64 * d.replicates as f64;
        }
        if worst.0 <= max_steps {
            return Ok(());
        }
        Err(invalid(
            "coupled.dt_s",
            dt_s,
            &format!(
                "too fine: the slowest crossing (bridge {}, {slowest} km/h) takes {:.3e} RK4 steps (more than limits.max_steps_per_crossing = {max_steps}, not counting free vibration); the design {total:.3e} steps, about {} of CPU at 4.6 us per step",
                worst.1,
                worst.0,
                duration(total * STEP_S)
            ),
        ))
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
    fn limits_default_and_are_bounded() {
        assert_eq!(limits("").unwrap(), Limits { max_dofs: 200_000.0, max_steps_per_crossing: 1_000_000.0 });
        assert_eq!(limits("max_dofs = 1e4").unwrap().max_dofs, 1e4);
        assert_eq!(limits("max_dofs = 10").unwrap_err(), "`limits.max_dofs` = 10: must be a number in [1000, 1e8]");
        assert!(limits("max_steps_per_crossing = nan").unwrap_err().starts_with("`limits.max_steps_per_crossing` = NaN"));
        assert!(limits("max_step = 1").unwrap_err().starts_with("unknown field `max_step`"));
    }

    #[test]
    fn a_mesh_is_sized_from_its_layout_and_named_by_its_finer_direction() {
        let l = Limits { max_dofs: 1000.0, max_steps_per_crossing: 1e6 };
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
        // (20 + 9 + 6) m at 36 km/h = 10 m/s: 3.5 s, 3500 steps of 1 ms, within 3600.
        let l = Limits { max_dofs: 1e5, max_steps_per_crossing: 3600.0 };
        let b = [bridge(1, 1.5, None)];
        assert!(l.check_steps(&design(vec![36.0, 72.0]), &b, 20.0, 6.0, 1e-3).is_ok());
        let e = l.check_steps(&design(vec![72.0, 30.0]), &b, 20.0, 6.0, 1e-3).unwrap_err().to_string();
        // 4200 steps at 30 km/h; the design: (4200 + 1750) x 2 load cases x 1 class x 10 replicates = 1.19e5.
        assert!(e.starts_with("`coupled.dt_s` = 0.001: too fine: the slowest crossing (bridge 1, 30 km/h) takes 4.200e3 RK4 steps"), "{e}");
        assert!(e.contains("the design 1.190e5 steps, about 1 s of CPU"), "{e}");
    }
}
