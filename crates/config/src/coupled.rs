//! `[coupled]`: the time integration of a crossing, the lanes, and the crossing whose whole
//! history is kept.

use serde::{Deserialize, Serialize};

use super::checker::{invalid, num, Invalid};
use super::design::Design;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCoupled {
    /// RK4 time step.
    pub dt_s: f64,
    /// Modal damping ratio eta of every mode.
    pub damping_ratio: f64,
    /// Free vibration after the last axle leaves, in periods of the bridge's first mode.
    pub free_vibration_periods: f64,
    /// Add the truncated modes' static response (mode-acceleration method).
    pub static_correction: bool,
    /// Lane centre lines across the deck: lane 1 (Load Case I), lane 2 (with lane 1: Load Case II).
    pub lane_centres_m: Vec<f64>,
    /// The crossing whose whole history is kept (results/crossing_sample.parquet), by case id.
    pub history_case: String,
    /// Tyre law: "unilateral" (default; a tyre cannot pull, the wheel lifts off) or "linear".
    #[serde(default)]
    pub contact: coupled::ContactLaw,
}

#[derive(Debug, Clone, Serialize)]
pub struct CoupledPlan {
    pub dt_s: f64,
    pub damping_ratio: f64,
    pub free_vibration_periods: f64,
    pub static_correction: bool,
    pub lane_centres_m: Vec<f64>,
    pub history_case: String,
    pub contact: coupled::ContactLaw,
}

/// Checks the table for the design's load cases (`load_cases`, from `[design]`): each needs
/// its lane. `history_case` is checked against the whole design by [`check_history_case`].
pub fn check(c: RawCoupled, load_cases: &[u8]) -> Result<CoupledPlan, Invalid> {
    let need = load_cases.iter().copied().max().unwrap_or(1) as usize;
    if c.lane_centres_m.len() < need {
        return Err(invalid(
            "coupled.lane_centres_m",
            format!("{:?}", c.lane_centres_m),
            &format!("needs {need} lane centre(s) for the load cases of design.load_cases"),
        ));
    }
    for (i, y) in c.lane_centres_m.iter().enumerate() {
        num(&format!("coupled.lane_centres_m[{i}]"), *y, -100.0, 100.0, false)?;
    }
    Ok(CoupledPlan {
        dt_s: num("coupled.dt_s", c.dt_s, 0.0, 1.0, true)?,
        damping_ratio: num("coupled.damping_ratio", c.damping_ratio, 0.0, 1.0, false)?,
        free_vibration_periods: num("coupled.free_vibration_periods", c.free_vibration_periods, 0.0, 100.0, false)?,
        static_correction: c.static_correction,
        lane_centres_m: c.lane_centres_m,
        history_case: c.history_case,
        contact: c.contact,
    })
}

/// The RK4 step against what the configuration alone fixes: the road band the fastest
/// crossing feeds in, v n2 (`n2_cycle_per_m` from `[road]`, the fastest of `speeds_kmh`), at
/// least 5 steps a period (the dt study in README.md: 2 ms, 5 steps at 120 km/h and n2 = 3,
/// within 0.005 of IM), the vehicle's highest frequency (`vehicle_hz`), 8 steps a period, and
/// its dampers' fastest decay (`vehicle_damping_per_s`), a step per decay time.
/// The bridge's modes are checked in the coupled stage, once they exist.
pub fn check_step(c: &CoupledPlan, n2_cycle_per_m: f64, speeds_kmh: &[f64], vehicle_hz: f64, vehicle_damping_per_s: f64) -> Result<(), Invalid> {
    let v_max = speeds_kmh.iter().copied().fold(0.0, f64::max) / 3.6;
    let road_hz = v_max * n2_cycle_per_m;
    let (limit, why) = if 1.0 / (5.0 * road_hz) < 1.0 / (8.0 * vehicle_hz) {
        (1.0 / (5.0 * road_hz), format!("5 steps a period of the road band v n2 = {road_hz:.1} Hz at the fastest speed (road.n2_cycle_per_m = {n2_cycle_per_m}, design.speeds_kmh up to {:.0})", v_max * 3.6))
    } else {
        (1.0 / (8.0 * vehicle_hz), format!("8 steps a period of the vehicle's highest frequency, {vehicle_hz:.1} Hz"))
    };
    if c.dt_s > limit * (1.0 + 1e-9) {
        return Err(invalid("coupled.dt_s", c.dt_s, &format!("must be at most {limit:.4e} s: {why}")));
    }
    // The dampers' fastest decay too: RK4 is stable for a real eigenvalue down to -2.78 / dt;
    // one step per decay time leaves a margin of almost 3.
    if vehicle_damping_per_s * c.dt_s > 1.0 {
        return Err(invalid(
            "coupled.dt_s",
            c.dt_s,
            &format!(
                "must be at most {:.4e} s: the vehicle's dampers make a decay rate of {vehicle_damping_per_s:.4e} 1/s (largest eigenvalue of M^-1 C), which an explicit step must resolve (are the [vehicle] damping values in N s/m?)",
                1.0 / vehicle_damping_per_s
            ),
        ));
    }
    Ok(())
}

/// `history_case` is the id of a crossing of the (checked) design.
pub fn check_history_case(c: &CoupledPlan, d: &Design) -> Result<(), Invalid> {
    let cells = d.cells();
    if !cells.iter().any(|cell| cell.id() == c.history_case) {
        let first = cells.first().map(|cell| cell.id()).unwrap_or_default();
        return Err(invalid(
            "coupled.history_case",
            format!("{:?}", c.history_case),
            &format!("must be the id of a crossing of the design, like {first:?} (b<bridge>-lc<load case>-v<speed>-<class>-r<replicate>)"),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use road::RoadClass;

    const OK: &str = "dt_s = 0.002\ndamping_ratio = 0.02\nfree_vibration_periods = 5.0\nstatic_correction = true\nlane_centres_m = [1.83, -1.83]\nhistory_case = \"b1-lc2-v60-poor-r2\"\n";

    fn coupled(text: &str, load_cases: &[u8]) -> Result<CoupledPlan, String> {
        let raw: RawCoupled = toml::from_str(text).map_err(|e| e.message().to_string())?;
        check(raw, load_cases).map_err(|e| e.to_string())
    }

    fn design() -> Design {
        Design {
            main_bridges: vec![1],
            validation_bridges: vec![],
            load_cases: vec![1, 2],
            speeds_kmh: vec![60.0],
            road_classes: vec![RoadClass::Poor],
            replicates: 2,
        }
    }

    #[test]
    fn coupled_settings_are_read_as_written() {
        let c = coupled(OK, &[1, 2]).unwrap();
        assert_eq!((c.dt_s, c.damping_ratio, c.static_correction), (0.002, 0.02, true));
        assert_eq!(c.lane_centres_m, [1.83, -1.83]);
        assert!(check_history_case(&c, &design()).is_ok());
        // One lane is enough for Load Case I alone.
        assert!(coupled(&OK.replace("[1.83, -1.83]", "[0.0]"), &[1]).is_ok());
    }

    #[test]
    fn bad_coupled_settings_name_the_key() {
        for (from, to, want) in [
            ("dt_s = 0.002", "dt_s = 0.0", "`coupled.dt_s` = 0: must be a finite number in (0, 1]"),
            ("damping_ratio = 0.02", "damping_ratio = 1.5", "`coupled.damping_ratio` = 1.5"),
            ("free_vibration_periods = 5.0", "free_vibration_periods = -1.0", "`coupled.free_vibration_periods` = -1"),
            ("[1.83, -1.83]", "[1.83]", "`coupled.lane_centres_m` = [1.83]: needs 2 lane centre(s)"),
            ("[1.83, -1.83]", "[1.83, 200.0]", "`coupled.lane_centres_m[1]` = 200"),
            ("static_correction = true", "static_correction = 1", "invalid type: integer `1`, expected a boolean"),
        ] {
            assert!(OK.contains(from), "{from}");
            let e = coupled(&OK.replacen(from, to, 1), &[1, 2]).unwrap_err();
            assert!(e.starts_with(want), "{to}: {e}");
        }
        let c = coupled(&OK.replace("r2", "r3"), &[1, 2]).unwrap();
        let e = check_history_case(&c, &design()).unwrap_err().to_string();
        assert!(
            e.starts_with("`coupled.history_case` = \"b1-lc2-v60-poor-r3\": must be the id of a crossing of the design, like \"b1-lc1-v60-poor-r1\""),
            "{e}"
        );
    }
}
