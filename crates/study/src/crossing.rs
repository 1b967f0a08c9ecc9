//! The one function that turns a cell into a ready crossing, and what it reads.
//!
//! The coupled stage, `repro simulate` and `repro bench coupled` all build their crossings
//! here: the modal bridge from the modes stage's tables, the vehicles in their lanes, the
//! profile, and the run settings.

use std::collections::BTreeMap;

use serde::Serialize;
use thiserror::Error;

use bridge::field::DeckField;
use bridge::model::Mesh;
use config::{CoupledPlan, RoadPlan};
use coupled::{Crossing, CrossingResult, ModalBridge};
use engine::{Ctx, Handle, Table};
use road::Profile;
use vehicle::VehicleModel;

#[derive(Debug, Error)]
pub enum CrossingError {
    #[error("{0}")]
    Table(#[from] engine::table::TableError),
    #[error("the modes table is inconsistent: {0}")]
    Modes(String),
    #[error("{0}")]
    Lanes(String),
    #[error("the profile is too short: at {} km/h the front axle reaches x = {end_m:.2} m, the profile ends at {covered_m:.2} m (raise road.run_out_m)", digits::sig(*speed_kmh, 6))]
    ProfileTooShort { speed_kmh: f64, end_m: f64, covered_m: f64 },
    #[error("{0} (coupled.dt_s = {1})")]
    Coupled(coupled::run::CoupledError, f64),
}

/// How a crossing is run: everything it reads from the plan besides its cell, its vehicle and
/// its bridge's modes. Part of every crossing's cache key.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Settings {
    pub dt_s: f64,
    pub damping_ratio: f64,
    pub free_vibration_periods: f64,
    pub static_correction: bool,
    /// Lane centre lines: lane 1 for Load Case I, lanes 1 and 2 for Load Case II.
    pub lane_centres_m: Vec<f64>,
    /// The front axle starts this far before the entry support.
    pub approach_m: f64,
    /// The tyre law: unilateral (wheels lift off) or linear (they may pull).
    pub contact: coupled::ContactLaw,
}

impl Settings {
    pub fn of(c: &CoupledPlan, road: &RoadPlan) -> Settings {
        Settings {
            dt_s: c.dt_s,
            damping_ratio: c.damping_ratio,
            free_vibration_periods: c.free_vibration_periods,
            static_correction: c.static_correction,
            lane_centres_m: c.lane_centres_m.clone(),
            approach_m: road.approach_m,
            contact: c.contact,
        }
    }

    /// The lateral centre line of each truck of a load case.
    pub fn lanes(&self, load_case: u8) -> Vec<f64> {
        self.lane_centres_m.iter().take(load_case as usize).copied().collect()
    }
}

/// A bridge read back from the modes stage's tables.
pub struct BridgeData {
    pub mesh: Mesh,
    pub freq_hz: Vec<f64>,
    pub modes: Vec<DeckField>,
    pub influence: Vec<DeckField>,
}

/// The modes stage's tables of one bridge, `deck_b<id>`, `girders_b<id>` and `spectrum_b<id>`:
/// what [`read_bridge`] reads. The modes stage is not linked here (its tables, not its code,
/// are what a crossing needs); the pipeline checks each is among that stage's outputs.
pub const MODES_DECK: Handle = Handle::family("modes", "deck_b");
pub const MODES_GIRDERS: Handle = Handle::family("modes", "girders_b");
pub const MODES_SPECTRUM: Handle = Handle::family("modes", "spectrum_b");

/// Bridge `id`'s fields and spectrum from the modes stage's tables.
pub fn read_bridge_of(ctx: &Ctx, id: u32) -> Result<BridgeData, engine::StageError> {
    let t = |h: Handle| ctx.read_of(h, &id.to_string());
    read_bridge(&t(MODES_DECK)?, &t(MODES_GIRDERS)?, &t(MODES_SPECTRUM)?).map_err(|e| engine::StageError::failed(format!("bridge {id}: {e}")))
}

/// Reads `deck_b<id>`, `girders_b<id>` and `spectrum_b<id>` of the modes stage.
pub fn read_bridge(deck: &Table, girders: &Table, spectrum: &Table) -> Result<BridgeData, CrossingError> {
    let (field, ix, iy) = (deck.i64s("field")?, deck.i64s("ix")?, deck.i64s("iy")?);
    let (x, y, w, tx, ty) = (deck.f64s("x_m")?, deck.f64s("y_m")?, deck.f64s("w")?, deck.f64s("theta_x")?, deck.f64s("theta_y")?);
    let nx = ix.iter().copied().max().unwrap_or(0) as usize + 1;
    let ny = iy.iter().copied().max().unwrap_or(0) as usize + 1;
    let n = nx * ny;
    let (mut xs, mut ys) = (vec![0.0; nx], vec![0.0; ny]);
    for r in 0..n.min(field.len()) {
        xs[ix[r] as usize] = x[r];
        ys[iy[r] as usize] = y[r];
    }
    let mut fields: BTreeMap<i64, DeckField> = BTreeMap::new();
    for r in 0..field.len() {
        let f = fields.entry(field[r]).or_insert_with(|| DeckField { w: vec![0.0; n], theta_x: vec![0.0; n], theta_y: vec![0.0; n] });
        let node = ix[r] as usize * ny + iy[r] as usize;
        f.w[node] = w[r];
        f.theta_x[node] = tx[r];
        f.theta_y[node] = ty[r];
    }
    let girder_iy: Vec<usize> = girders.i64s("iy")?.iter().map(|v| *v as usize).collect();
    let freq_hz = spectrum.f64s("freq_hz")?.to_vec();
    let modes = (1..=freq_hz.len() as i64)
        .map(|m| fields.remove(&m).ok_or_else(|| CrossingError::Modes(format!("mode {m} missing from the deck table"))))
        .collect::<Result<_, _>>()?;
    let influence = (1..=girder_iy.len() as i64)
        .map(|g| fields.remove(&-g).ok_or_else(|| CrossingError::Modes(format!("influence field of girder {g} missing"))))
        .collect::<Result<_, _>>()?;
    let mesh = Mesh { xs, ys, girder_iy, diaphragm_ix: Vec::new() };
    Ok(BridgeData { mesh, freq_hz, modes, influence })
}

/// The modal bridge with mode and influence lines under every wheel of `vehicle` in the lanes
/// centred at `centres`.
pub fn modal_bridge(s: &Settings, data: &BridgeData, vehicle: &VehicleModel, centres: &[f64]) -> Result<ModalBridge, CrossingError> {
    let mut ys: Vec<f64> = Vec::new();
    for lane in centres {
        for c in &vehicle.contacts {
            let y = lane + c.y_m;
            if !ys.iter().any(|v| (v - y).abs() < 1e-12) {
                ys.push(y);
            }
        }
    }
    let omega = data.freq_hz.iter().map(|f| 2.0 * std::f64::consts::PI * f).collect();
    ModalBridge::from_fields(&data.mesh, omega, vec![s.damping_ratio; data.freq_hz.len()], &data.modes, &data.influence, &ys)
        .map_err(|e| CrossingError::Lanes(format!("{e} (coupled.lane_centres_m)")))
}

/// Runs one crossing: `vehicle` in each lane of `centres`, all at `speed_m_s`, over `profile`
/// (the same under every wheel).
pub fn run(
    s: &Settings,
    bridge: &ModalBridge,
    vehicle: &VehicleModel,
    centres: &[f64],
    profile: &Profile,
    speed_m_s: f64,
    record_history: bool,
) -> Result<CrossingResult, CrossingError> {
    run_batch(s, bridge, vehicle, centres, &[profile], speed_m_s, record_history).0.pop().expect("one profile, one result")
}

/// Runs the crossing of [`run`] on each of `profiles`, computed together (in lockstep, see
/// `coupled::lanes`); each result is bit for bit the one [`run`] gives alone. Also where the
/// time went.
pub fn run_batch(
    s: &Settings,
    bridge: &ModalBridge,
    vehicle: &VehicleModel,
    centres: &[f64],
    profiles: &[&Profile],
    speed_m_s: f64,
    record_history: bool,
) -> (Vec<Result<CrossingResult, CrossingError>>, coupled::Work) {
    let f1 = bridge.omega[0] / (2.0 * std::f64::consts::PI);
    let free_s = s.free_vibration_periods / f1;
    let end_m = bridge.span_m + vehicle.length_m() + speed_m_s * free_s;
    let short = |p: &Profile| {
        let covered_m = p.x(p.elevation_m.len().saturating_sub(1));
        (end_m > covered_m + 1e-9).then_some(CrossingError::ProfileTooShort { speed_kmh: speed_m_s * 3.6, end_m, covered_m })
    };
    let mut out: Vec<Option<Result<CrossingResult, CrossingError>>> = profiles.iter().map(|p| short(p).map(Err)).collect();
    let ok: Vec<usize> = (0..profiles.len()).filter(|&i| out[i].is_none()).collect();
    let mut work = coupled::Work::default();
    if !ok.is_empty() {
        let cr = Crossing {
            bridge,
            vehicles: centres.iter().map(|y| (vehicle, *y)).collect(),
            profile: None,
            speed_m_s,
            approach_m: s.approach_m,
            free_vibration_s: free_s,
            dt_s: s.dt_s,
            static_correction: s.static_correction,
            record_history,
        };
        let lanes: Vec<Option<&Profile>> = ok.iter().map(|&i| Some(profiles[i])).collect();
        match coupled::crossing_lanes(&cr, &lanes, s.contact) {
            Ok((rs, w)) => {
                work = w;
                for (&i, r) in ok.iter().zip(rs) {
                    out[i] = Some(r.map_err(|e| CrossingError::Coupled(e, s.dt_s)));
                }
            }
            Err(e) => {
                for &i in &ok {
                    out[i] = Some(Err(CrossingError::Coupled(e.clone(), s.dt_s)));
                }
            }
        }
    }
    (out.into_iter().map(|r| r.expect("every profile has a result")).collect(), work)
}
