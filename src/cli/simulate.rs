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
use crate::engine::Store;
use crate::plan::{Plan, RoadPlan};
use crate::plot::{self, Chart, Series, COLORS};
use crate::road::{Profile, ProfileSpec, Psd, RoadClass};
use crate::study::{self, Cell, RoadSpec, Settings, WindowSpec};
use crate::vehicle::{moving_forces, sprung_mass, VehicleModel};

#[derive(Debug, clap::Args)]
pub struct Args {
    case: std::path::PathBuf,
    /// Where history.parquet and deflection.png go.
    #[arg(long, default_value = "simulate")]
    out: std::path::PathBuf,
}

/// `repro simulate CASE.toml`.
pub fn run(env: &super::env::Env, a: &Args) -> anyhow::Result<i32> {
    simulate(&env.cli.config, &env.store, &a.case, &a.out)
}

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
    let road = road_plan(plan, &case, &settings, &bridge, &vehicle);
    check_cost(&case, &settings, &bridge, &vehicle, centres.len(), &road).map_err(|why| bad(format!("{}: {why}", case_path.display())))?;
    let cell = Cell { bridge: bridge_id, load_case: r.load_case, speed_kmh: r.speed_kmh, class, replicate };
    let profile = profile(plan, &case, &cell, &road, &bridge)?;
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
    let pic = plot::picture(&[history_chart(h, g, &label, r.speed_kmh, &road_label)], 1, (900, 420)).map_err(anyhow::Error::msg)?;
    crate::engine::store::write_atomic(&out.join("deflection.svg"), &pic.svg)?;
    crate::engine::store::write_atomic(&out.join("deflection.png"), &pic.png)?;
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
    let data = super::rate::modes_of(plan, store, id)?;
    Ok(study::modal_bridge(settings, &data, vehicle, centres)?)
}

/// The case's profile: for a pipeline bridge the pipeline's (the same random stream, on a grid
/// that starts at the case's own approach), for a beam one that covers its crossing.
/// What one simulated crossing costs at most, before any work: the run's own step count (its
/// free vibration included), the history it keeps, and its profile's samples.
const MAX_STEPS: f64 = 5e7;
const MAX_HISTORY_BYTES: f64 = 2e9;
const MAX_PROFILE_POINTS: f64 = 1e7;

/// The case's cost against the bounds above, naming the key that drives it.
fn check_cost(case: &CaseFile, s: &Settings, bridge: &ModalBridge, vehicle: &VehicleModel, lanes: usize, road: &RoadPlan) -> Result<(), String> {
    use crate::plan::checker::{show, sig};
    let r = &case.run;
    let f1 = bridge.omega[0] / (2.0 * std::f64::consts::PI);
    let free_s = s.free_vibration_periods / f1;
    let travel_s = crate::coupled::run::duration_s(s.approach_m, bridge.span_m, vehicle.length_m(), r.speed_m_s, 0.0);
    let steps = crate::coupled::run::steps(travel_s + free_s, s.dt_s);
    let per_step = 8.0 * (2 + 2 * bridge.girder_phi.len() + lanes * vehicle.contacts.len()) as f64;
    let points = (bridge.span_m + road.run_out_m + road.approach_m + road.lead_m) / road.spacing_m + 1.0;
    let over = steps > MAX_STEPS || steps * per_step > MAX_HISTORY_BYTES || points > MAX_PROFILE_POINTS;
    if !over {
        return Ok(());
    }
    // The key that drives the cost: the free vibration (its periods, or a beam so soft its first
    // period is long), the speed, the approach, or the step.
    let speed_key = if r.speed_kmh_given { ("run.speed_kmh", show(r.speed_kmh)) } else { ("run.speed_m_s", show(r.speed_m_s)) };
    let beam_ei = match case.bridge {
        BridgeCase::Beam { ei_n_m2, .. } => Some(ei_n_m2),
        BridgeCase::Pipeline { .. } => None,
    };
    let (key, value) = if free_s > travel_s {
        match (r.free_vibration_periods, beam_ei) {
            (None, Some(ei)) => ("bridge.ei_n_m2", show(ei)),
            _ => ("run.free_vibration_periods", show(s.free_vibration_periods)),
        }
    } else if r.speed_m_s < 1.0 {
        speed_key
    } else if s.approach_m > 10.0 * bridge.span_m.max(vehicle.length_m()) {
        ("run.approach_m", show(s.approach_m))
    } else {
        ("run.dt_s", show(s.dt_s))
    };
    Err(format!(
        "`{key}` = {value}: the crossing would take {} time steps of {} s ({} s on the road at {} km/h, then {} s of free vibration: {} periods of the first mode at {} Hz), keep {} of history and a profile of {} samples; at most {} steps, {} of history and {} samples are run",
        sig(steps, 4),
        show(s.dt_s),
        sig(travel_s, 4),
        sig(r.speed_m_s * 3.6, 6),
        sig(free_s, 4),
        show(s.free_vibration_periods),
        sig(f1, 4),
        gb(steps * per_step),
        sig(points, 4),
        sig(MAX_STEPS, 2),
        gb(MAX_HISTORY_BYTES),
        sig(MAX_PROFILE_POINTS, 2)
    ))
}

fn gb(b: f64) -> String {
    format!("{} GB", crate::plan::checker::sig(b / 1e9, 3))
}

/// The road plan of a simulated crossing: the pipeline's road (or a smooth one) reaching from
/// `approach_m` before the bridge to the end of the free vibration beyond it.
fn road_plan(plan: Option<&Plan>, case: &CaseFile, s: &Settings, bridge: &ModalBridge, vehicle: &VehicleModel) -> RoadPlan {
    let f1 = bridge.omega[0] / (2.0 * std::f64::consts::PI);
    let beyond = vehicle.length_m() + case.run.speed_m_s * s.free_vibration_periods / f1 + 1.0;
    match plan {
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
    }
}

fn profile(plan: Option<&Plan>, case: &CaseFile, cell: &Cell, road: &RoadPlan, bridge: &ModalBridge) -> anyhow::Result<Profile> {
    let road = road.clone();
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
    // Only the part from 25 m before the entry support is drawn.
    let mm = |v: &[f64]| -> Vec<(f64, f64)> { h.x_front_m.iter().zip(v).filter(|(x, _)| **x >= -25.0).map(|(x, d)| (*x, d * 1e3)).collect() };
    let x0 = h.x_front_m.iter().copied().fold(f64::INFINITY, f64::min);
    let x1 = h.x_front_m.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Chart {
        title: format!("{label}, girder {}, {speed_kmh:.0} km/h, {road}", g + 1),
        x_label: "front axle position (m)".into(),
        y_label: "deflection, downward (mm)".into(),
        series: vec![Series::line("dynamic", mm(&h.deflection_m[g]), COLORS[0]), Series::line("static", mm(&h.static_m[g]), COLORS[1]).dashed()],
        // From 25 m before the entry support (the approach before it is the converged start,
        // flat) to the end of the record.
        x_range: Some((x0.max(-25.0), x1)),
        ..Default::default()
    }
}
