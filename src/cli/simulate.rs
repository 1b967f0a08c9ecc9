//! `repro simulate CASE.toml [--out DIR]`: one crossing, shown.
//!
//! The bridge is one of the pipeline's (its modes come from the cached `modes` stage of
//! `--config`) or a simply supported uniform `beam` (closed-form modes); the vehicle the
//! pipeline's truck, a `moving_force` or a `sprung_mass`. The crossing is built by the study
//! layer, as the coupled stage builds it: with a pipeline bridge and a road class the profile
//! is the pipeline's for that case, so the crossing reproduces its row of
//! results/coupled.parquet. A beam with a moving force or a sprung mass on a smooth road reads
//! nothing of `--config` and runs without one. Writes DIR/history.parquet and
//! DIR/deflection.png and prints one JSON line.
//!
//! Coordinates: x runs along the bridge from its entry support (x = 0) to the exit support
//! (x = span); at t = 0 the front axle is at x = -approach_m, at rest in static equilibrium on
//! the road there.

use std::path::Path;

use anyhow::Context;
use serde_json::json;

use super::case::{self, BridgeCase, CaseFile, RoadCase, VehicleCase};
use crate::coupled::{History, ModalBridge};
use crate::engine::{Mode, Store, Table, Walk};
use crate::plan::{Plan, RoadPlan};
use crate::plot::{self, Chart, Series, COLORS};
use crate::road::{Profile, ProfileSpec, Psd, RoadClass};
use crate::study::{self, Cell, RoadSpec, Settings, WindowSpec};
use crate::vehicle::{moving_forces, sprung_mass, VehicleModel};

fn bad(msg: String) -> anyhow::Error {
    anyhow::Error::new(super::exit::Exit(2)).context(msg)
}

/// Road behind the front axle's start kept for the trailing axles, when `--config` is not read.
const LEAD_M: f64 = 30.0;

/// Runs a case file. `plan` is `--config`, loaded only if the case needs it.
pub fn simulate(cfg: &Path, store: &Store, case_path: &Path, out: &Path) -> anyhow::Result<i32> {
    let case = case::load(case_path).map_err(|e| bad(e.to_string()))?;
    let plan = if case.needs_config() {
        Some(
            super::exit::load_plan(cfg)
                .with_context(|| format!("{} needs --config (a pipeline bridge, the hs20 truck or a rough road class)", case_path.display()))?,
        )
    } else {
        None
    };
    let plan = plan.as_ref();
    let r = &case.run;
    let (class, replicate) = match &r.road {
        RoadCase::Class { class, replicate } => (*class, *replicate),
        RoadCase::File { .. } => (RoadClass::Smooth, 1),
    };
    let gravity = r.gravity_m_s2.or(plan.map(|p| p.vehicle.truck.gravity_m_s2)).unwrap_or(9.81);
    let vehicle: VehicleModel = match case.vehicle {
        VehicleCase::Hs20 => plan.map(|p| p.vehicle.truck.model()).context("the hs20 truck is --config's")?,
        VehicleCase::MovingForce { force_n } => moving_forces(&[(0.0, force_n)]),
        VehicleCase::SprungMass { mass_kg, stiffness_n_per_m, damping_ns_per_m } => {
            sprung_mass(mass_kg, stiffness_n_per_m, damping_ns_per_m, gravity)
        }
    };
    // Settings: the pipeline's for a pipeline bridge, the case's own (with stated defaults) for a beam.
    let mut settings = match (&case.bridge, plan) {
        (BridgeCase::Pipeline { .. }, Some(p)) => crate::stages::settings(p),
        (BridgeCase::Beam { damping_ratio, .. }, _) => Settings {
            dt_s: 0.0,
            damping_ratio: *damping_ratio,
            free_vibration_periods: 1.0,
            static_correction: true,
            lane_centres_m: vec![0.0, 0.0],
            approach_m: 0.0,
            contact: crate::coupled::ContactLaw::Unilateral,
        },
        (BridgeCase::Pipeline { .. }, None) => anyhow::bail!("a pipeline bridge needs --config"),
    };
    if let Some(a) = r.approach_m {
        settings.approach_m = a;
    }
    if let Some(f) = r.free_vibration_periods {
        settings.free_vibration_periods = f;
    }
    if let Some(s) = r.static_correction {
        settings.static_correction = s;
    }
    if let Some(c) = r.contact {
        settings.contact = c;
    }
    let centres = settings.lanes(r.load_case);
    let (bridge, label, bridge_id): (ModalBridge, String, u32) = match &case.bridge {
        BridgeCase::Pipeline { id } => {
            let plan = plan.context("a pipeline bridge is --config's")?;
            (pipeline_bridge(plan, store, cfg, *id, &settings, &vehicle, &centres)?, format!("bridge {id}"), *id)
        }
        BridgeCase::Beam { span_m, ei_n_m2, mass_kg_per_m, damping_ratio, n_modes } => {
            let mut ys: Vec<f64> = Vec::new();
            for y in &centres {
                for c in &vehicle.contacts {
                    if !ys.contains(&(y + c.y_m)) {
                        ys.push(y + c.y_m);
                    }
                }
            }
            (ModalBridge::beam(*span_m, *ei_n_m2, *mass_kg_per_m, *damping_ratio, *n_modes).with_lines(&ys), format!("beam {span_m} m"), 0)
        }
    };
    settings.dt_s = match (r.dt_s, &case.bridge, plan) {
        (Some(dt), _, _) => dt,
        (None, BridgeCase::Pipeline { .. }, Some(p)) => p.coupled.dt_s,
        // A beam: 20 steps per period of its highest mode and of the vehicle, at most 2 ms.
        _ => {
            let f_bridge = bridge.omega.iter().fold(0.0f64, |a, w| a.max(*w)) / (2.0 * std::f64::consts::PI);
            let f_vehicle = vehicle.natural_frequencies_hz().last().copied().unwrap_or(0.0);
            (1.0 / (20.0 * f_bridge.max(f_vehicle))).min(0.002)
        }
    };
    let steps = ((settings.approach_m + bridge.span_m + vehicle.length_m()) / r.speed_m_s) / settings.dt_s;
    if steps > 5e7 {
        return Err(bad(format!(
            "{}: run.dt_s = {}: {steps:.2e} time steps; at most 5e7 are run (raise run.dt_s or lower run.approach_m)",
            case_path.display(),
            settings.dt_s
        )));
    }
    let cell = Cell { bridge: bridge_id, load_case: r.load_case, speed_kmh: r.speed_kmh, class, replicate };
    let profile = profile(plan, &case, &cell, &settings, &bridge, &vehicle)?;
    let res = study::crossing::run(&settings, &bridge, &vehicle, &centres, &profile, r.speed_m_s, true).map_err(|e| match e {
        study::CrossingError::Coupled(crate::coupled::run::CoupledError::TimeStep { .. }, _) => {
            bad(format!("{}: run.dt_s: {e}", case_path.display()))
        }
        other => anyhow::Error::new(super::exit::Exit(1)).context(other.to_string()),
    })?;
    let g = (0..res.rs_m.len()).max_by(|&a, &b| res.rs_m[a].total_cmp(&res.rs_m[b])).unwrap_or(0);
    let h = res.history.as_ref().context("the crossing recorded no history")?;
    std::fs::create_dir_all(out).with_context(|| format!("cannot create --out {}", out.display()))?;
    let parquet = stage_coupled::history_table(h).to_parquet()?;
    crate::engine::store::write_atomic(&out.join("history.parquet"), &parquet)?;
    let road_label = match &r.road {
        RoadCase::Class { class, .. } => format!("{} road", class.name().replace('_', " ")),
        RoadCase::File { path } => format!("road {}", path.file_name().map_or(String::new(), |n| n.to_string_lossy().to_string())),
    };
    let png = plot::png(&[history_chart(h, g, &label, r.speed_kmh, &road_label)], 1, (900, 420)).map_err(anyhow::Error::msg)?;
    crate::engine::store::write_atomic(&out.join("deflection.png"), &png)?;
    let line = json!({
        "girder": g + 1, "rd_m": res.rd_m[g], "rs_m": res.rs_m[g], "im": (res.rd_m[g] - res.rs_m[g]) / res.rs_m[g],
        "min_tyre_force_n": res.min_tyre_force_n, "liftoff": res.liftoff, "steps": res.steps, "dt_s": settings.dt_s,
        "approach_m": settings.approach_m, "rd_all_m": res.rd_m, "rs_all_m": res.rs_m, "out": out.display().to_string(),
    });
    println!("{line}");
    Ok(0)
}

/// Bridge `id` of the plan, from its cached (or freshly computed) modes.
fn pipeline_bridge(
    plan: &Plan,
    store: &Store,
    cfg: &Path,
    id: u32,
    settings: &Settings,
    vehicle: &VehicleModel,
    centres: &[f64],
) -> anyhow::Result<ModalBridge> {
    if plan.bridge(id).is_none() {
        let ids: Vec<String> = plan.bridges.iter().map(|b| b.id.to_string()).collect();
        return Err(bad(format!("bridge.id = {id}: no such bridge in {}; ids are {}", cfg.display(), ids.join(", "))));
    }
    if !plan.design.bridges().contains(&id) {
        return Err(bad(format!(
            "bridge.id = {id}: bridge {id} is not in the design of {}: add it to design.main_bridges or validation_bridges",
            cfg.display()
        )));
    }
    let walk = Walk { pipeline: &crate::stages::pipeline(), plan, store, progress: false };
    let reports = walk.walk(&["modes".to_string()], Mode::Execute).map_err(anyhow::Error::msg)?;
    let rep = &reports[0];
    if let crate::engine::State::Failed(e) = &rep.state {
        anyhow::bail!("stage modes failed: {e}");
    }
    let get = |n: &str| -> anyhow::Result<Table> {
        let a = rep.outputs.iter().find(|a| a.record.name == format!("{n}_b{id}")).with_context(|| format!("the modes stage has no {n}_b{id}"))?;
        Ok(Table::from_parquet(&a.bytes)?)
    };
    let data = study::read_bridge(&get("deck")?, &get("girders")?, &get("spectrum")?)?;
    Ok(study::modal_bridge(settings, &data, vehicle, centres)?)
}

/// The case's profile: for a pipeline bridge the pipeline's (the same random stream, on a grid
/// that starts at the case's own approach), for a beam one that covers its crossing.
fn profile(plan: Option<&Plan>, case: &CaseFile, cell: &Cell, s: &Settings, bridge: &ModalBridge, vehicle: &VehicleModel) -> anyhow::Result<Profile> {
    let f1 = bridge.omega[0] / (2.0 * std::f64::consts::PI);
    let beyond = vehicle.length_m() + case.run.speed_m_s * s.free_vibration_periods / f1 + 1.0;
    let road: RoadPlan = match plan {
        Some(p) => {
            let mut r = p.road.clone();
            r.approach_m = s.approach_m;
            r.run_out_m = r.run_out_m.max(beyond);
            r.lead_m = r.lead_m.max(vehicle.length_m());
            r
        }
        None => RoadPlan {
            convention: None,
            phi_n0_m3: [(RoadClass::Smooth, 0.0)].into_iter().collect(),
            n1_cycle_per_m: 0.01,
            n2_cycle_per_m: 3.0,
            bands: 1,
            spacing_m: 0.05,
            approach_m: s.approach_m,
            lead_m: LEAD_M.max(vehicle.length_m()),
            run_out_m: beyond,
            sample_replicates: 0,
            periodogram_points: 64,
            measured: None,
        },
    };
    if let RoadCase::File { path } = &case.run.road {
        // x from the entry support; zero outside the file's range (linear interpolation).
        let (m, _) = super::road::read_profile(path, None)?;
        let x0 = crate::plan::profile_x0_m(&road);
        let points = crate::plan::profile_points(&road, bridge.span_m);
        return Ok(m.crossing_profile(0, x0, road.spacing_m, points));
    }
    let spec: ProfileSpec = study::class_spec(&road, cell.class, bridge.span_m);
    if cell.class == RoadClass::Smooth {
        let psd = Psd { phi_n0: 0.0, ..spec.psd };
        return Ok(study::profile_of(&RoadSpec::Synthetic(ProfileSpec { psd, ..spec }), 0, &cell.id()));
    }
    let seed = plan.map(|p| p.seed).context("a rough road needs --config's seed")?;
    if let Some(m) = plan.and_then(|p| p.road.measured.as_ref()) {
        if cell.class != m.class {
            return Err(bad(format!(
                "run.road_class = {:?}: the road of --config is road.file {:?} (road.source = \"{}\"), of class {:?}; give run.road_class = {:?}",
                cell.class.name(),
                m.file,
                m.source.name(),
                m.class.name(),
                m.class.name()
            )));
        }
    }
    // The pipeline's spec of this cell (a window's offset is drawn for the pipeline's grid),
    // carried to the case's grid: a window keeps its place on the file.
    let pipeline_road = plan.map(|p| &p.road).unwrap_or(&road);
    Ok(match study::spec_of(pipeline_road, cell, bridge.span_m, seed) {
        RoadSpec::Window(w) => study::profile_of(
            &RoadSpec::Window(WindowSpec { start_m: w.start_m + (spec.x0_m - w.x0_m), x0_m: spec.x0_m, points: spec.points, ..w }),
            seed,
            &cell.id(),
        ),
        RoadSpec::Synthetic(p) => {
            study::profile_of(&RoadSpec::Synthetic(ProfileSpec { x0_m: spec.x0_m, points: spec.points, ..p }), seed, &cell.id())
        }
    })
}

pub fn history_chart(h: &History, g: usize, label: &str, speed_kmh: f64, road: &str) -> Chart {
    let mm = |v: &[f64]| -> Vec<(f64, f64)> { h.x_front_m.iter().zip(v).map(|(x, d)| (*x, d * 1e3)).collect() };
    Chart {
        title: format!("{label}, girder {} mid-span deflection, {speed_kmh:.0} km/h, {road}", g + 1),
        x_label: "front axle position (m)".into(),
        y_label: "deflection, downward (mm)".into(),
        series: vec![Series::line("dynamic", mm(&h.deflection_m[g]), COLORS[0]), Series::line("static", mm(&h.static_m[g]), COLORS[1]).dashed()],
        ..Default::default()
    }
}
