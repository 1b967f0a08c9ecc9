//! Stage `modes`: the finite-element model and modal analysis of every bridge (paper §2,
//! Table 1, Eq. 6), the model updating to Table 1's frequencies, and the static influence
//! fields of the girders' mid-span deflections (for R_s of Eq. 8).
//!
//! Outputs: `modes` (results/modes.parquet), `f1` (results/modes_f1.parquet: the comparison
//! with Table 1), and per bridge `deck_b<id>` (every field's nodal w, theta_x, theta_y on the deck
//! grid: mode m as field m >= 1, the influence field of girder g as field -g), `girders_b<id>` and
//! `spectrum_b<id>` (calibrated frequencies).
//!
//! Calibration (`calibrate_f1_hz`, the model updating of the paper's ref. [26]): the whole
//! stiffness matrix is scaled by s = (f_target / f1)^2, where f1 is the model's first vertical
//! bending mode. Mode shapes (M-normalised) do not change; every frequency scales by sqrt(s)
//! and every static deflection by 1/s, so nothing is solved twice.

use rayon::prelude::*;
use serde::Serialize;

use bridge::eigen::{EigenError, Request};
use bridge::field::DeckField;
use bridge::modal::{influence_fields, modes, Mode, ModeKind};
use bridge::model::Mesh;
use bridge::plan::{Bridge, ModesPlan};
use engine::{Artifact, Column, Ctx, Handle, Output, Stage, StageError, Table};

pub const ID: &str = "modes";

/// Every mode of every bridge (`modes.parquet`).
pub const MODES: Handle = Handle::new(ID, "modes");
/// Each bridge's fundamental frequency, modelled and calibrated (`modes_f1.parquet`).
pub const F1: Handle = Handle::new(ID, "f1");
/// One bridge's deck fields, girder lines and spectrum: the name is followed by the bridge id
/// (`deck_b2`).
pub const DECK: Handle = Handle::family(ID, "deck_b");
pub const GIRDERS: Handle = Handle::family(ID, "girders_b");
pub const SPECTRUM: Handle = Handle::family(ID, "spectrum_b");

pub struct Modes;

/// What the modes stage reads: the solver settings and the bridges the design needs. Not the
/// master seed: the Lanczos start vector is fixed and every eigenvector's sign is set by a
/// convention, so the modes do not depend on the road's random numbers.
#[derive(Debug, Clone, Serialize)]
pub struct Params {
    pub modes: ModesPlan,
    /// The bridges the design uses, and those their calibration refers to, in id order.
    pub bridges: Vec<Bridge>,
}

impl Params {
    pub fn bridge(&self, id: u32) -> Option<&Bridge> {
        self.bridges.iter().find(|b| b.id == id)
    }
}

/// One bridge's modal solution.
pub struct Solved {
    pub id: u32,
    pub mesh: Mesh,
    pub modes: Vec<Mode>,
    pub influence: Vec<Vec<f64>>,
    /// Index of the first vertical-bending mode with one half-wave.
    pub f1_index: usize,
    pub dofs: usize,
}

/// Solves bridge `b`; `scale` is the stiffness scale its frequencies will be multiplied by
/// (sqrt), so that the cut-off applies to the frequencies the coupled runs use.
pub fn solve(plan: &Params, b: &Bridge, scale: Option<f64>) -> Result<Solved, StageError> {
    let fail = |e: &dyn std::fmt::Display| StageError::failed(format!("bridge {}: {e}", b.id));
    let model = bridge::plan::bridge_spec(b, &plan.modes).build().map_err(|e| fail(&e))?;
    let m = &plan.modes;
    let cutoff_hz = m.cutoff_hz / scale.unwrap_or(1.0).sqrt();
    let req = Request { cutoff_hz, min_modes: m.min_modes, max_modes: m.max_modes, shift: 0.0, tol: m.tolerance };
    let ms = modes(&model, &req).map_err(|e| match e {
        EigenError::NoConvergence { .. } => fail(&format!(
            "{e} (modes.min_modes = {}, modes.max_modes = {}, bridges element_length_m = {})",
            m.min_modes, m.max_modes, b.element_length_m
        )),
        _ => fail(&e),
    })?;
    let f1_index = ms.iter().position(|m| m.kind == ModeKind::VerticalBending && m.half_waves == 1).ok_or_else(|| {
        fail(&format!("no first vertical-bending mode among the {} modes found; raise modes.min_modes or modes.cutoff_hz", ms.len()))
    })?;
    let influence = influence_fields(&model).map_err(|e| fail(&e))?;
    Ok(Solved { id: b.id, dofs: model.dofs(), mesh: model.mesh, modes: ms, influence, f1_index })
}

/// The stiffness scale of each bridge from the model's own f1 (before any cut-off correction).
fn scales(plan: &Params, solved: &[Solved]) -> Result<Vec<f64>, StageError> {
    let f1 = |id: u32| {
        solved
            .iter()
            .find(|s| s.id == id)
            .map(|s| s.modes[s.f1_index].freq_hz)
            .ok_or_else(|| StageError::failed(format!("bridge {id} was not solved")))
    };
    plan.bridges
        .iter()
        .map(|b| match (b.calibrate_f1_hz, b.calibrate_like) {
            (Some(target), _) => Ok((target / f1(b.id)?).powi(2)),
            (None, Some(r)) => {
                let target = plan
                    .bridge(r)
                    .and_then(|rb| rb.calibrate_f1_hz)
                    .ok_or_else(|| StageError::failed(format!("bridge {}: calibrate_like = {r} has no calibrate_f1_hz", b.id)))?;
                Ok((target / f1(r)?).powi(2))
            }
            _ => Ok(1.0),
        })
        .collect()
}

/// Solves, calibrates and truncates every bridge the design needs: their solutions and
/// stiffness scales, in the order of `plan.bridges`. The stage and `repro bench modes` both
/// call this.
pub fn compute(plan: &Params) -> Result<(Vec<Solved>, Vec<f64>), StageError> {
    let bridges = &plan.bridges;
    let mut solved: Vec<Solved> = bridges.par_iter().map(|b| solve(plan, b, None)).collect::<Result<_, _>>()?;
    let scale = scales(plan, &solved)?;
    // A softened bridge (scale < 1) has more modes below the cut-off: solve it again for them.
    // Mode shapes and f1 do not depend on the cut-off, so the scales stay as they are.
    let again: Vec<(usize, Result<Solved, StageError>)> =
        (0..bridges.len()).into_par_iter().filter(|&i| scale[i] < 1.0).map(|i| (i, solve(plan, &bridges[i], Some(scale[i])))).collect();
    for (i, s) in again {
        solved[i] = s?;
    }
    // Keep the modes at or below the cut-off after scaling (and at least min_modes).
    for (s, k) in solved.iter_mut().zip(&scale) {
        let keep = s.modes.iter().filter(|m| m.freq_hz * k.sqrt() <= plan.modes.cutoff_hz).count().max(plan.modes.min_modes.min(s.modes.len()));
        s.modes.truncate(keep);
    }
    Ok((solved, scale))
}

impl Stage for Modes {
    type Params = Params;
    const ID: &'static str = ID;
    const PACKAGE: &'static str = env!("CARGO_PKG_NAME");
    const DEPS: &'static [&'static str] = &[];
    const WRITES: &'static [Handle] = &[MODES, F1, DECK, GIRDERS, SPECTRUM];

    fn run(&self, plan: &Params, ctx: &Ctx) -> Result<Vec<Output>, StageError> {
        let (solved, scale) = compute(plan)?;
        ctx.count("bridges", solved.len() as u64);
        let mut outs = vec![
            Output::of(MODES, &modes_table(&solved, &scale), Some("modes.parquet"))?,
            Output::of(F1, &f1_table(&plan.bridges, &solved, &scale), Some("modes_f1.parquet"))?,
        ];
        for (s, k) in solved.iter().zip(&scale) {
            let (deck, girders, spectrum) = tables_of(s, *k);
            outs.push(Output::table(&format!("{}{}", DECK.name, s.id), &deck, None)?);
            outs.push(Output::table(&format!("{}{}", GIRDERS.name, s.id), &girders, None)?);
            outs.push(Output::table(&format!("{}{}", SPECTRUM.name, s.id), &spectrum, None)?);
        }
        Ok(outs)
    }

    fn summary(&self, outputs: &[Artifact]) -> Vec<String> {
        let Some(a) = outputs.iter().find(|a| a.record.name == "f1") else { return Vec::new() };
        let Ok(t) = Table::from_parquet(&a.bytes) else { return Vec::new() };
        let (Ok(b), Ok(fm), Ok(ft), Ok(k), Ok(kind), Ok(n)) = (
            t.i64s("bridge"),
            t.f64s("f1_model_hz"),
            t.f64s("f1_target_hz"),
            t.f64s("stiffness_scale"),
            t.strs("first_mode_kind"),
            t.i64s("f1_mode"),
        ) else {
            return Vec::new();
        };
        (0..t.height())
            .map(|i| {
                let target = if ft[i].is_nan() {
                    "no target".to_string()
                } else {
                    format!("Table 1 {:.2} Hz ({:+.1} %)", ft[i], (fm[i] / ft[i] - 1.0) * 100.0)
                };
                format!(
                    "bridge {}: f1 of the model {:.2} Hz (mode {}; mode 1 is {}), {target}, stiffness scale {:.3}",
                    b[i], fm[i], n[i], kind[i], k[i]
                )
            })
            .collect()
    }
}

fn modes_table(solved: &[Solved], scale: &[f64]) -> Table {
    let (mut bridge, mut mode, mut f, mut f0, mut kind, mut hw, mut sc) = (vec![], vec![], vec![], vec![], vec![], vec![], vec![]);
    for (s, k) in solved.iter().zip(scale) {
        for (i, m) in s.modes.iter().enumerate() {
            bridge.push(s.id as i64);
            mode.push(i as i64 + 1);
            f.push(m.freq_hz * k.sqrt());
            f0.push(m.freq_hz);
            kind.push(m.kind.name().to_string());
            hw.push(m.half_waves as i64);
            sc.push(*k);
        }
    }
    Table::new()
        .with("bridge", Column::I64(bridge))
        .with("mode", Column::I64(mode))
        .with("freq_hz", Column::F64(f))
        .with("kind", Column::Str(kind))
        .with("half_waves", Column::I64(hw))
        .with("uncalibrated_freq_hz", Column::F64(f0))
        .with("stiffness_scale", Column::F64(sc))
}

fn f1_table(bridges: &[Bridge], solved: &[Solved], scale: &[f64]) -> Table {
    let col_f = |g: &dyn Fn(usize) -> f64| Column::F64((0..solved.len()).map(g).collect());
    Table::new()
        .with("bridge", Column::I64(solved.iter().map(|s| s.id as i64).collect()))
        .with("f1_model_hz", col_f(&|i| solved[i].modes[solved[i].f1_index].freq_hz))
        .with("f1_target_hz", col_f(&|i| bridges[i].calibrate_f1_hz.unwrap_or(f64::NAN)))
        .with("f1_calibrated_hz", col_f(&|i| solved[i].modes[solved[i].f1_index].freq_hz * scale[i].sqrt()))
        .with("stiffness_scale", col_f(&|i| scale[i]))
        .with("f1_mode", Column::I64(solved.iter().map(|s| s.f1_index as i64 + 1).collect()))
        .with("first_mode_kind", Column::Str(solved.iter().map(|s| s.modes[0].kind.name().to_string()).collect()))
        .with("first_mode_hz", col_f(&|i| solved[i].modes[0].freq_hz * scale[i].sqrt()))
        .with("modes", Column::I64(solved.iter().map(|s| s.modes.len() as i64).collect()))
        .with("dofs", Column::I64(solved.iter().map(|s| s.dofs as i64).collect()))
}

/// Every field's nodal (w, theta_x, theta_y): modes as given, influence fields divided by the
/// stiffness scale.
fn deck_table(s: &Solved, scale: f64) -> Table {
    let mesh = &s.mesh;
    let ny = mesh.ys.len();
    let mut cols: [Vec<f64>; 5] = Default::default();
    let (mut field, mut ix, mut iy) = (vec![], vec![], vec![]);
    let fields = s
        .modes
        .iter()
        .enumerate()
        .map(|(i, m)| (i as i64 + 1, &m.shape, 1.0))
        .chain(s.influence.iter().enumerate().map(|(g, u)| (-(g as i64) - 1, u, 1.0 / scale)));
    for (id, u, k) in fields {
        let d = DeckField::from_dofs(mesh, u);
        for n in 0..mesh.nodes() {
            field.push(id);
            ix.push((n / ny) as i64);
            iy.push((n % ny) as i64);
            cols[0].push(mesh.xs[n / ny]);
            cols[1].push(mesh.ys[n % ny]);
            cols[2].push(d.w[n] * k);
            cols[3].push(d.theta_x[n] * k);
            cols[4].push(d.theta_y[n] * k);
        }
    }
    let [x, y, w, tx, ty] = cols;
    Table::new()
        .with("field", Column::I64(field))
        .with("ix", Column::I64(ix))
        .with("iy", Column::I64(iy))
        .with("x_m", Column::F64(x))
        .with("y_m", Column::F64(y))
        .with("w", Column::F64(w))
        .with("theta_x", Column::F64(tx))
        .with("theta_y", Column::F64(ty))
}

/// The per-bridge artifacts: deck fields, girder lines, calibrated spectrum.
pub fn tables_of(s: &Solved, scale: f64) -> (Table, Table, Table) {
    (deck_table(s, scale), girders_table(s), spectrum_table(s, scale))
}

/// One bridge's calibrated frequencies (so a downstream case keys on its own bridge only).
fn spectrum_table(s: &Solved, scale: f64) -> Table {
    Table::new()
        .with("mode", Column::I64((1..=s.modes.len() as i64).collect()))
        .with("freq_hz", Column::F64(s.modes.iter().map(|m| m.freq_hz * scale.sqrt()).collect()))
}

fn girders_table(s: &Solved) -> Table {
    let m = &s.mesh;
    Table::new()
        .with("girder", Column::I64((1..=m.girder_iy.len() as i64).collect()))
        .with("y_m", Column::F64(m.girder_iy.iter().map(|&i| m.ys[i]).collect()))
        .with("iy", Column::I64(m.girder_iy.iter().map(|&i| i as i64).collect()))
        .with("mid_ix", Column::I64(vec![m.mid_ix() as i64; m.girder_iy.len()]))
}
