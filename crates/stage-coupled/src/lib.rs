//! Stage `coupled`: every crossing of the study (paper §4-5), one cached case per crossing.
//!
//! Each case: bridge (modal, from `modes`), one truck (Load Case I, lane 1) or two side by side
//! (Load Case II, lanes 1 and 2), the case's road profile (from `profiles`, the same under every
//! wheel), speed; RK4 in time (Eq. 7). The case key holds exactly what the case depends on: its
//! bridge's own artifacts (by content hash), its profile spec and seed, the vehicle, speed, lanes
//! and integrator settings, so adding a speed or a replicate computes only the new cases.
//!
//! Output `coupled` -> results/coupled.parquet: per case and girder, `rd_m` (largest dynamic
//! mid-span deflection, downward), `rs_m` (largest static one, influence fields), `rs_modal_m`
//! (the same from the modes: shows modal truncation), `min_tyre_force_n`, `liftoff`,
//! `airborne_fraction`, `separations` (tyre statistics while a wheel is on the bridge).

use std::collections::BTreeMap;
use std::sync::Arc;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use config::Design;
use coupled::{check_step, History, ModalBridge, Work};
use engine::{CaseSpec, Column, Ctx, Handle, Output, Stage, StageError, Table};
use road::measured::Uniform;
use road::psd::PAPER_W;
use road::{Profile, ProfileSpec, Psd};
use study::{self, cells, modal_bridge, read_bridge_of, Cell, RoadSpec, Settings, WindowSpec};
use vehicle::{TruckSpec, VehicleModel};

pub const ID: &str = "coupled";

/// Every crossing's maxima at every girder (`coupled.parquet`).
pub const COUPLED: Handle = Handle::new(ID, "coupled");
/// The history of the crossing kept whole (`crossing_sample.parquet`).
pub const HISTORY: Handle = Handle::new(ID, "history");

/// What coupled reads of the profiles stage (not linked: its tables, not its code, rerun the
/// crossings; the pipeline checks each is among that stage's outputs), beside the modes
/// stage's tables that `study::read_bridge_of` reads.
pub const PROFILE_SPECS: Handle = Handle::new("profiles", "specs");
pub const PROFILE_ROAD: Handle = Handle::new("profiles", "road");

pub struct Coupled;

/// What the coupled stage reads: the design, the truck, the run settings, and which crossing
/// is kept whole. (The truck's display name is not read: renaming it recomputes nothing.)
#[derive(Debug, Clone, Serialize)]
pub struct Params {
    pub design: Design,
    pub truck: TruckSpec,
    pub settings: Settings,
    pub history_case: String,
}

/// What one crossing gives.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CaseResult {
    pub rd_m: Vec<f64>,
    pub rs_m: Vec<f64>,
    pub rs_modal_m: Vec<f64>,
    pub min_tyre_force_n: f64,
    pub liftoff: bool,
    pub airborne_fraction: f64,
    pub separations: u64,
}

/// The content hashes of one bridge's artifacts of the modes stage.
#[derive(Debug, Clone, Serialize)]
struct BridgeHashes {
    deck: String,
    girders: String,
    spectrum: String,
}

/// The profile part of a case key: everything that regenerates the profile. Synthetic and
/// matched profiles: the seed, the PSD (the waviness only where it is not Eq. 4's 2, so the
/// paper's keys are unchanged) and the grid; a window of a measured profile: the file's content
/// hash, its track, the offset and the grid (no seed: the offset is the draw).
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
enum ProfileKey {
    Synthetic {
        seed: u64,
        phi_n0: f64,
        n1: f64,
        n2: f64,
        bands: usize,
        #[serde(skip_serializing_if = "Option::is_none")]
        w: Option<f64>,
        x0_m: f64,
        spacing_m: f64,
        points: usize,
    },
    Window {
        file_blake3: String,
        track: usize,
        start_m: f64,
        x0_m: f64,
        spacing_m: f64,
        points: usize,
    },
}

impl ProfileKey {
    fn of(spec: &RoadSpec, seed: u64) -> ProfileKey {
        match spec {
            RoadSpec::Synthetic(s) => ProfileKey::Synthetic {
                seed,
                phi_n0: s.psd.phi_n0,
                n1: s.psd.n1,
                n2: s.psd.n2,
                bands: s.psd.bands,
                w: (s.psd.w != PAPER_W).then_some(s.psd.w),
                x0_m: s.x0_m,
                spacing_m: s.spacing_m,
                points: s.points,
            },
            RoadSpec::Window(w) => ProfileKey::Window {
                file_blake3: w.file_blake3.clone(),
                track: w.track,
                start_m: w.start_m,
                x0_m: w.x0_m,
                spacing_m: w.spacing_m,
                points: w.points,
            },
        }
    }
}

/// A crossing's cache key: exactly what its result depends on.
#[derive(Debug, Serialize)]
struct CaseKey<'a> {
    case: String,
    bridge: &'a BridgeHashes,
    load_case: u8,
    lanes: Vec<f64>,
    speed_kmh: f64,
    profile: ProfileKey,
    truck: &'a TruckSpec,
    settings: &'a Settings,
}

/// The measured track of the `profiles` stage's `road` artifact (a study on a file road).
fn road_data(t: &Table) -> Result<Arc<Uniform>, StageError> {
    let (x0, dx) = (t.f64s("x0_m")?, t.f64s("spacing_m")?);
    if x0.is_empty() {
        return Err(StageError::failed("the profiles stage's road artifact is empty"));
    }
    Ok(Arc::new(Uniform { x0_m: x0[0], spacing_m: dx[0], elevation_m: t.f64s("elevation_m")?.to_vec(), resampled: false, gaps: Vec::new() }))
}

/// Row `i` of the profiles stage's `specs`: the crossing's road and seed. Rows of a file
/// road (column `source` = "file") are windows of `data`.
fn spec_row(t: &Table, i: usize, data: Option<&Arc<Uniform>>) -> Result<(RoadSpec, u64), StageError> {
    let f = |c: &str| -> Result<f64, StageError> { Ok(t.f64s(c)?[i]) };
    let k = |c: &str| -> Result<i64, StageError> { Ok(t.i64s(c)?[i]) };
    let seed = k("seed")? as u64;
    let source = if t.column("source").is_ok() { t.strs("source")?[i].clone() } else { "synthetic".to_string() };
    if source == "file" {
        let data = data.ok_or_else(|| StageError::failed("a file road's specs without the profiles stage's road artifact"))?;
        let w = WindowSpec {
            file_blake3: t.strs("file_blake3")?[i].clone(),
            track: k("track")? as usize,
            start_m: f("start_m")?,
            x0_m: f("x0_m")?,
            spacing_m: f("spacing_m")?,
            points: k("points")? as usize,
            data: data.clone(),
        };
        return Ok((RoadSpec::Window(w), seed));
    }
    let w = if t.column("w").is_ok() { f("w")? } else { PAPER_W };
    Ok((
        RoadSpec::Synthetic(ProfileSpec {
            psd: Psd { phi_n0: f("phi_n0_m3")?, n1: f("n1_cycle_per_m")?, n2: f("n2_cycle_per_m")?, bands: k("bands")? as usize, w },
            x0_m: f("x0_m")?,
            spacing_m: f("spacing_m")?,
            points: k("points")? as usize,
        }),
        seed,
    ))
}

impl Stage for Coupled {
    type Params = Params;
    const ID: &'static str = ID;
    const PACKAGE: &'static str = env!("CARGO_PKG_NAME");
    const DEPS: &'static [&'static str] = &["modes", "profiles"];
    const READS: &'static [Handle] = &[study::MODES_DECK, study::MODES_GIRDERS, study::MODES_SPECTRUM, PROFILE_SPECS, PROFILE_ROAD];
    const WRITES: &'static [Handle] = &[COUPLED, HISTORY];

    fn run(&self, plan: &Params, ctx: &Ctx) -> Result<Vec<Output>, StageError> {
        let truck = plan.truck.model();
        let cases = cells(&plan.design);
        let specs = ctx.read(PROFILE_SPECS)?;
        let ids = specs.strs("case")?;
        let row_of: BTreeMap<&str, usize> = ids.iter().enumerate().map(|(i, s)| (s.as_str(), i)).collect();
        let file_road = specs.column("source").is_ok() && specs.strs("source")?.iter().any(|s| s == "file");
        let data = if file_road { Some(road_data(&ctx.read(PROFILE_ROAD)?)?) } else { None };
        // Each bridge and load case, prepared once and shared by its cases.
        let mut keys = Vec::new();
        for b in plan.design.bridges() {
            for &lc in &plan.design.load_cases {
                keys.push((b, lc));
            }
        }
        let prepared: Vec<((u32, u8), Result<(ModalBridge, BridgeHashes), StageError>)> = keys
            .par_iter()
            .map(|&(b, lc)| {
                let r = (|| {
                    let data = read_bridge_of(ctx, b)?;
                    let mb = modal_bridge(&plan.settings, &data, &truck, &plan.settings.lanes(lc))
                        .map_err(|e| StageError::failed(format!("bridge {b}, load case {lc}: {e}")))?;
                    // The step against this bridge's modes, once, before any crossing starts.
                    check_step(&mb, &[(&truck, 0.0)], plan.settings.dt_s)
                        .map_err(|e| StageError::failed(format!("bridge {b}: coupled.dt_s = {}: {e}", plan.settings.dt_s)))?;
                    let h = |n: &str| ctx.input_hash("modes", &format!("{n}_b{b}")).map(str::to_string);
                    Ok((mb, BridgeHashes { deck: h("deck")?, girders: h("girders")?, spectrum: h("spectrum")? }))
                })();
                ((b, lc), r)
            })
            .collect();
        let mut bridges = BTreeMap::new();
        for (k, r) in prepared {
            bridges.insert(k, r?);
        }
        let mut case_specs = Vec::with_capacity(cases.len());
        let mut profiles = Vec::with_capacity(cases.len());
        for c in &cases {
            let id = c.id();
            let row = *row_of.get(id.as_str()).ok_or_else(|| StageError::failed(format!("case {id} has no profile")))?;
            let (spec, seed) = spec_row(&specs, row, data.as_ref())?;
            let (_, bridge_hashes) = &bridges[&(c.bridge, c.load_case)];
            let profile = ProfileKey::of(&spec, seed);
            let key = CaseKey {
                case: id.clone(),
                bridge: bridge_hashes,
                load_case: c.load_case,
                lanes: plan.settings.lanes(c.load_case),
                speed_kmh: c.speed_kmh,
                profile,
                truck: &plan.truck,
                settings: &plan.settings,
            };
            case_specs.push(CaseSpec::new(id, &key)?);
            profiles.push((spec, seed));
        }
        // The crossings of one bridge, load case and speed differ only in their roads: they are
        // computed together, LANES at a time (each gives the bits it gives alone).
        let batch = batches(&cases);
        let work = std::sync::Mutex::new(Work::default());
        let clock = std::time::Instant::now();
        let results: Vec<CaseResult> = ctx.case_batches(&case_specs, &batch, LANES, |ix| {
            let c = &cases[ix[0]];
            let roads: Vec<Profile> = ix
                .iter()
                .map(|&i| {
                    let (spec, seed) = &profiles[i];
                    study::profile_of(spec, *seed, &case_specs[i].id)
                })
                .collect();
            let (mb, _) = &bridges[&(c.bridge, c.load_case)];
            let (rs, w) = run_cases(&plan.settings, mb, &truck, c, &roads);
            work.lock().expect("work tally").add(&w);
            rs
        })?;
        // Where the time went, for users choosing a design.
        let work = work.into_inner().expect("work tally");
        ctx.count("crossings", work.crossings as u64);
        ctx.count("steps before the bridge", work.approach_steps);
        ctx.count("steps on the bridge", work.bridge_steps);
        if work.crossings > 0 {
            let wall = clock.elapsed().as_secs_f64();
            eprintln!("coupled: {}; {:.0} crossings/s", work.summary(), work.crossings as f64 / wall);
        }
        // The whole history of one crossing, for figures and users.
        let hi = cases
            .iter()
            .position(|c| c.id() == plan.history_case)
            .ok_or_else(|| StageError::failed("coupled.history_case is not a case of the design"))?;
        let hc = &cases[hi];
        let (spec, seed) = &profiles[hi];
        let profile = study::profile_of(spec, *seed, &case_specs[hi].id);
        let (mb, _) = &bridges[&(hc.bridge, hc.load_case)];
        let r = study::crossing::run(&plan.settings, mb, &truck, &plan.settings.lanes(hc.load_case), &profile, hc.speed_kmh / 3.6, true)
            .map_err(|e| StageError::failed(format!("history case {}: {e}", hc.id())))?;
        let history = r.history.ok_or_else(|| StageError::failed("the history case recorded no history"))?;
        Ok(vec![
            Output::of(COUPLED, &table(&cases, &results), Some("coupled.parquet"))?,
            Output::of(HISTORY, &history_table(&history), Some("crossing_sample.parquet"))?,
        ])
    }
}

/// A crossing's history as a table: time, front axle position, per girder the dynamic and
/// static mid-span deflection (downward), per contact the tyre force.
pub fn history_table(h: &History) -> Table {
    let mut t = Table::new().with("t_s", Column::F64(h.t_s.clone())).with("x_front_m", Column::F64(h.x_front_m.clone()));
    for (k, d) in h.deflection_m.iter().enumerate() {
        t = t.with(&format!("deflection_g{}_m", k + 1), Column::F64(d.clone()));
        t = t.with(&format!("static_g{}_m", k + 1), Column::F64(h.static_m[k].clone()));
    }
    for (i, p) in h.tyre_force_n.iter().enumerate() {
        t = t.with(&format!("tyre_c{}_n", i + 1), Column::F64(p.clone()));
    }
    t
}

pub use study::{batches, LANES};

/// The crossings of cell `c`'s bridge, load case and speed on each of `profiles`, computed
/// together.
pub fn run_cases(
    s: &Settings,
    mb: &ModalBridge,
    truck: &VehicleModel,
    c: &Cell,
    profiles: &[Profile],
) -> (Vec<Result<CaseResult, StageError>>, Work) {
    let roads: Vec<&Profile> = profiles.iter().collect();
    let (rs, work) = study::crossing::run_batch(s, mb, truck, &s.lanes(c.load_case), &roads, c.speed_kmh / 3.6, false);
    let rs = rs
        .into_iter()
        .map(|r| {
            let r = r.map_err(StageError::failed)?;
            Ok(CaseResult {
                rd_m: r.rd_m,
                rs_m: r.rs_m,
                rs_modal_m: r.rs_modal_m,
                min_tyre_force_n: r.min_tyre_force_n,
                liftoff: r.liftoff,
                airborne_fraction: r.airborne_fraction,
                separations: r.separations as u64,
            })
        })
        .collect();
    (rs, work)
}

/// One crossing of the study.
pub fn run_case(s: &Settings, mb: &ModalBridge, truck: &VehicleModel, c: &Cell, profile: &Profile) -> Result<CaseResult, StageError> {
    run_cases(s, mb, truck, c, std::slice::from_ref(profile)).0.pop().expect("one profile, one result")
}

fn table(cases: &[Cell], results: &[CaseResult]) -> Table {
    let per_girder =
        |f: &dyn Fn(&CaseResult, usize) -> f64| results.iter().flat_map(|r| (0..r.rd_m.len()).map(move |g| f(r, g))).collect::<Vec<f64>>();
    let each = |r: &CaseResult| std::iter::repeat_n((), r.rd_m.len());
    study::columns::per_girder(cases, &results.iter().map(|r| r.rd_m.len()).collect::<Vec<_>>())
        .with("rd_m", Column::F64(per_girder(&|r, g| r.rd_m[g])))
        .with("rs_m", Column::F64(per_girder(&|r, g| r.rs_m[g])))
        .with("rs_modal_m", Column::F64(per_girder(&|r, g| r.rs_modal_m[g])))
        .with("min_tyre_force_n", Column::F64(per_girder(&|r, _| r.min_tyre_force_n)))
        .with("liftoff", Column::Bool(results.iter().flat_map(|r| each(r).map(|_| r.liftoff)).collect()))
        .with("airborne_fraction", Column::F64(per_girder(&|r, _| r.airborne_fraction)))
        .with("separations", Column::I64(results.iter().flat_map(|r| each(r).map(|_| r.separations as i64)).collect()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A synthetic profile's key is the one it always was (no `w` for Eq. 4's 2, fields in the
    /// same order), so synthetic crossings keep their cache entries; other sources add fields.
    #[test]
    fn a_synthetic_profile_key_is_unchanged_and_a_window_key_holds_the_hash() {
        let psd = Psd { phi_n0: 16e-6, n1: 0.01, n2: 3.0, bands: 1000, w: PAPER_W };
        let spec = RoadSpec::Synthetic(ProfileSpec { psd, x0_m: -215.0, spacing_m: 0.05, points: 5437 });
        let json = serde_json::to_string(&ProfileKey::of(&spec, 2010)).unwrap();
        // The struct the key was before measured roads, serialised.
        #[derive(Serialize)]
        struct Before {
            seed: u64,
            phi_n0: f64,
            n1: f64,
            n2: f64,
            bands: usize,
            x0_m: f64,
            spacing_m: f64,
            points: usize,
        }
        let before = Before { seed: 2010, phi_n0: 16e-6, n1: 0.01, n2: 3.0, bands: 1000, x0_m: -215.0, spacing_m: 0.05, points: 5437 };
        assert_eq!(json, serde_json::to_string(&before).unwrap());
        let matched = RoadSpec::Synthetic(ProfileSpec { psd: Psd { w: 1.98, ..psd }, x0_m: -215.0, spacing_m: 0.05, points: 5437 });
        assert!(serde_json::to_string(&ProfileKey::of(&matched, 2010)).unwrap().contains(r#""bands":1000,"w":1.98,"x0_m""#));
        let data = Arc::new(Uniform { x0_m: -300.0, spacing_m: 0.05, elevation_m: vec![0.0; 12001], resampled: false, gaps: Vec::new() });
        let w =
            RoadSpec::Window(WindowSpec { file_blake3: "ab".into(), track: 1, start_m: -120.5, x0_m: -215.0, spacing_m: 0.05, points: 5437, data });
        let json = serde_json::to_string(&ProfileKey::of(&w, 2010)).unwrap();
        assert_eq!(json, r#"{"file_blake3":"ab","track":1,"start_m":-120.5,"x0_m":-215.0,"spacing_m":0.05,"points":5437}"#);
    }
}
