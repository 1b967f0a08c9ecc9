//! Stage `response`: every crossing again, for a response other than the paper's (issue 21's
//! cause study). The paper takes the impact factor from "the mid-span deflection of the
//! governing girder" (§5); that is the `coupled` stage's, and with `[response] kind =
//! "midspan-deflection"` (the default) this stage does nothing. The others:
//!
//! - `peak-deflection`: the largest deflection anywhere along the girder's middle third
//!   (every deck node of the girder line with L/3 <= x <= 2L/3). Under any set of downward
//!   static loads a simply supported girder's largest deflection lies within 0.4226 L ..
//!   0.5774 L (each point load's lies there), so the band holds the static maximum with room for
//!   the dynamic one.
//! - `bottom-strain`: the axial strain of the girder's bottom fibre at mid-span,
//!   eps = du_b/dx + y_b w'' (tension positive), from the girder's beam elements: u_b = u - e
//!   theta_y is the beam axis's axial displacement (rigid offset e, `bridge::beam`), w'' the
//!   Hermite curvature of each element at the mid-span node, averaged over its two elements,
//!   y_b the centroid's height above the bottom. It stands for the bending moment (and the
//!   axial force of composite action), what a strain gauge reads.
//!
//! Each response r is linear in the displacements: r = -c_r . u (c_r "upward", as the
//! deflection's unit vector), so the coupled solver takes it unchanged: its modal values
//! c_r . phi_i replace the girders' phi_i(mid), its influence field K^-1 c_r (by Maxwell-Betti,
//! r per unit downward load at (x, y)) replaces theirs, and the static correction subtracts the
//! modes' part of it. With c_r the mid-span node's unit vector the crossing equals `coupled`'s
//! (tested).
//!
//! Output `response` (not published; the impact stage reads it): per case and girder, `rd` and
//! `rs` (the largest dynamic and static response: m, or strain), as `coupled`'s `rd_m`, `rs_m`.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use bridge::field::DeckField;
use bridge::model::Mesh;
use config::{Design, RoadPlan};
use coupled::bridge::{HermiteLine, Line};
use coupled::ModalBridge;
use engine::{CaseSpec, Column, Ctx, Handle, Output, Stage, StageError};
use study::{Cell, Settings};
use vehicle::TruckSpec;

pub const ID: &str = "response";

/// Every crossing's dynamic and static response at every girder.
pub const RESPONSE: Handle = Handle::new(ID, "response");

pub struct Response;

/// The response an impact factor is taken from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kind {
    /// The paper's: the girders' mid-span deflection (the `coupled` stage's; this stage idles).
    MidspanDeflection,
    /// The largest deflection along the girder's middle third.
    PeakDeflection,
    /// The girder's bottom-fibre strain at mid-span.
    BottomStrain,
}

/// What the stage reads: the response, and what the coupled stage's crossings read (the
/// bridges' model through the modes stage's parameters, which it solves again for the axial
/// and rotational DOFs the deck fields do not keep).
#[derive(Debug, Clone, Serialize)]
pub struct Params {
    pub kind: Kind,
    pub modes: stage_modes::Params,
    pub design: Design,
    pub road: RoadPlan,
    pub seed: u64,
    pub truck: TruckSpec,
    pub settings: Settings,
}

/// One response: the girder (from 0) it belongs to and its vector c over the DOFs.
pub struct Dof {
    pub girder: usize,
    pub c: Vec<(usize, f64)>,
}

/// The responses of `kind` on a solved bridge (`model` its finite-element model).
pub fn responses(kind: Kind, model: &bridge::model::Model) -> Vec<Dof> {
    let mesh = &model.mesh;
    let w = |ix: usize, iy: usize| 6 * mesh.node(ix, iy) + 2;
    let span = mesh.xs[mesh.xs.len() - 1] - mesh.xs[0];
    let mut out = Vec::new();
    for (g, &iy) in mesh.girder_iy.iter().enumerate() {
        match kind {
            Kind::MidspanDeflection => out.push(Dof { girder: g, c: vec![(w(mesh.mid_ix(), iy), 1.0)] }),
            Kind::PeakDeflection => {
                for ix in 0..mesh.xs.len() {
                    let x = mesh.xs[ix] - mesh.xs[0];
                    if x >= span / 3.0 - 1e-9 && x <= 2.0 * span / 3.0 + 1e-9 {
                        out.push(Dof { girder: g, c: vec![(w(ix, iy), 1.0)] });
                    }
                }
            }
            Kind::BottomStrain => out.push(Dof { girder: g, c: strain(model, iy).into_iter().map(|(d, v)| (d, -v)).collect() }),
        }
    }
    out
}

/// The bottom-fibre strain of the girder on line iy at the mid-span node, as a vector over the
/// DOFs (tension positive): the mean over the node's two elements of u_b' + y_b w''.
fn strain(model: &bridge::model::Model, iy: usize) -> Vec<(usize, f64)> {
    let mesh = &model.mesh;
    let (e, yb) = (model.spec.girder_offset_m(), model.spec.girder.yb_m);
    let mid = mesh.mid_ix();
    let dof = |ix: usize, k: usize| 6 * mesh.node(ix, iy) + k;
    let mut c: Vec<(usize, f64)> = Vec::new();
    // Element [a, b] of length l; s = dw/dx = -theta_y; u_b = u - e theta_y.
    for (a, b, at_b) in [(mid - 1, mid, true), (mid, mid + 1, false)] {
        let l = mesh.xs[b] - mesh.xs[a];
        // Axial: (u_b(b) - u_b(a)) / l.
        for (ix, sgn) in [(b, 1.0), (a, -1.0)] {
            c.push((dof(ix, 0), 0.5 * sgn / l));
            c.push((dof(ix, 4), -0.5 * sgn * e / l));
        }
        // Curvature at the node: w''(0) = 6 (w_b - w_a) / l^2 - (4 s_a + 2 s_b) / l,
        // w''(l) = -6 (w_b - w_a) / l^2 + (2 s_a + 4 s_b) / l, with s = -theta_y.
        let (dw, sa, sb) = if at_b { (-6.0 / (l * l), 2.0 / l, 4.0 / l) } else { (6.0 / (l * l), -4.0 / l, -2.0 / l) };
        let k = 0.5 * yb;
        c.push((dof(b, 2), k * dw));
        c.push((dof(a, 2), -k * dw));
        c.push((dof(a, 4), -k * sa));
        c.push((dof(b, 4), -k * sb));
    }
    c
}

/// The coupled solver's bridge for a set of responses: the modes along the wheel lines `ys`,
/// each response's modal values, influence field (divided by the stiffness scale) and
/// residual (the field less the modes' static part of it).
pub fn response_bridge(
    mesh: &Mesh,
    omega: Vec<f64>,
    eta: Vec<f64>,
    shapes: &[&[f64]],
    fields: &[Vec<f64>],
    dofs: &[Dof],
    ys: &[f64],
) -> Result<ModalBridge, String> {
    let girder_phi: Vec<Vec<f64>> = dofs.iter().map(|d| shapes.iter().map(|s| d.c.iter().map(|(k, v)| v * s[*k]).sum()).collect()).collect();
    let modes: Vec<DeckField> = shapes.iter().map(|s| DeckField::from_dofs(mesh, s)).collect();
    let infl: Vec<DeckField> = fields.iter().map(|u| DeckField::from_dofs(mesh, u)).collect();
    let along = |f: &DeckField, y: f64| f.along(mesh, y).ok_or_else(|| format!("wheel line y = {y} m is off the deck"));
    let (mut lines, mut influence, mut residual): (Vec<(f64, Box<dyn Line>)>, Vec<Box<dyn Line>>, Vec<Box<dyn Line>>) = (vec![], vec![], vec![]);
    for &y in ys {
        let ml: Vec<_> = modes.iter().map(|f| along(f, y)).collect::<Result<_, _>>()?;
        let il: Vec<_> = infl.iter().map(|f| along(f, y)).collect::<Result<_, _>>()?;
        let res: Vec<_> = il
            .iter()
            .enumerate()
            .map(|(r, f)| {
                let mut f = f.clone();
                for (i, m) in ml.iter().enumerate() {
                    let wgt = girder_phi[r][i] / (omega[i] * omega[i]);
                    for (dst, src) in [(&mut f.w, &m.w), (&mut f.wx_start, &m.wx_start), (&mut f.wx_end, &m.wx_end)] {
                        dst.iter_mut().zip(src).for_each(|(a, b)| *a -= wgt * b);
                    }
                }
                f
            })
            .collect();
        lines.push((y, Box::new(HermiteLine::new(&ml))));
        influence.push(Box::new(HermiteLine::new(&il)));
        residual.push(Box::new(HermiteLine::new(&res)));
    }
    Ok(ModalBridge { span_m: mesh.xs[mesh.xs.len() - 1] - mesh.xs[0], omega, eta, lines, influence, girder_phi, residual })
}

/// One bridge ready for the crossings: per load case its modal bridge, and each response's girder.
struct Prepared {
    by_lc: Vec<(u8, ModalBridge)>,
    girder: Vec<usize>,
    girders: usize,
}

fn prepare(p: &Params, solved: &stage_modes::Solved, scale: f64, truck: &vehicle::VehicleModel) -> Result<Prepared, StageError> {
    let b = p.modes.bridge(solved.id).ok_or_else(|| StageError::failed(format!("bridge {} is not in the modes stage's parameters", solved.id)))?;
    let fail = |e: &dyn std::fmt::Display| StageError::failed(format!("bridge {}: {e}", solved.id));
    let model = bridge::plan::bridge_spec(b, &p.modes.modes).build().map_err(|e| fail(&e))?;
    let chol = model.K.cholesky().ok_or_else(|| fail(&"the stiffness matrix is not positive definite"))?;
    let dofs = responses(p.kind, &model);
    let fields: Vec<Vec<f64>> = dofs
        .par_iter()
        .map(|d| {
            let mut u = vec![0.0; model.dofs()];
            for (k, v) in &d.c {
                u[*k] += v;
            }
            chol.solve(&mut u);
            u.iter_mut().for_each(|v| *v /= scale);
            u
        })
        .collect();
    // The frequencies as the modes stage's spectrum has them, and as `study` turns them into omega.
    let omega: Vec<f64> = solved.modes.iter().map(|m| 2.0 * std::f64::consts::PI * (m.freq_hz * scale.sqrt())).collect();
    let shapes: Vec<&[f64]> = solved.modes.iter().map(|m| m.shape.as_slice()).collect();
    let mut by_lc = Vec::new();
    for &lc in &p.design.load_cases {
        let mut ys: Vec<f64> = Vec::new();
        for lane in p.settings.lanes(lc) {
            for c in &truck.contacts {
                let y = lane + c.y_m;
                if !ys.iter().any(|v| (v - y).abs() < 1e-12) {
                    ys.push(y);
                }
            }
        }
        let eta = vec![p.settings.damping_ratio; omega.len()];
        let mb = response_bridge(&solved.mesh, omega.clone(), eta, &shapes, &fields, &dofs, &ys)
            .map_err(|e| fail(&format!("{e} (coupled.lane_centres_m)")))?;
        by_lc.push((lc, mb));
    }
    Ok(Prepared { by_lc, girder: dofs.iter().map(|d| d.girder).collect(), girders: solved.mesh.girder_iy.len() })
}

/// A case's key: its id and everything its crossing reads.
#[derive(Serialize)]
struct CaseKey<'a> {
    case: String,
    params: &'a Params,
}

/// Per girder: the largest dynamic and static response.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct CaseResult {
    rd: Vec<f64>,
    rs: Vec<f64>,
}

impl Stage for Response {
    type Params = Params;
    const ID: &'static str = ID;
    const PACKAGE: &'static str = env!("CARGO_PKG_NAME");
    const DEPS: &'static [&'static str] = &[];
    const WRITES: &'static [Handle] = &[RESPONSE];

    fn run(&self, p: &Params, ctx: &Ctx) -> Result<Vec<Output>, StageError> {
        let cells: Vec<Cell> = if p.kind == Kind::MidspanDeflection { Vec::new() } else { study::cells(&p.design) };
        let mut prepared = std::collections::BTreeMap::new();
        let truck = p.truck.model();
        if !cells.is_empty() {
            let (solved, scales) = stage_modes::compute(&p.modes)?;
            for id in p.design.bridges() {
                let i = solved.iter().position(|s| s.id == id).ok_or_else(|| StageError::failed(format!("bridge {id} was not solved")))?;
                prepared.insert(id, prepare(p, &solved[i], scales[i], &truck)?);
            }
        }
        let specs: Vec<CaseSpec> = cells.iter().map(|c| CaseSpec::new(c.id(), &CaseKey { case: c.id(), params: p })).collect::<Result<_, _>>()?;
        // The crossings of one bridge, load case and speed differ only in their roads: they are
        // computed together, study::LANES at a time, as the coupled stage computes them (each
        // gives the bits it gives alone).
        let batch = study::batches(&cells);
        let results: Vec<CaseResult> = ctx.case_batches(&specs, &batch, study::LANES, |ix| {
            let c = &cells[ix[0]];
            let pr = &prepared[&c.bridge];
            let Some((_, mb)) = pr.by_lc.iter().find(|(lc, _)| *lc == c.load_case) else {
                return ix.iter().map(|_| Err(StageError::failed("load case not prepared"))).collect();
            };
            let roads: Vec<_> =
                ix.iter().map(|&i| study::profile_of(&study::spec_of(&p.road, &cells[i], mb.span_m, p.seed), p.seed, &cells[i].id())).collect();
            let refs: Vec<_> = roads.iter().collect();
            let (rs, _) = study::crossing::run_batch(&p.settings, mb, &truck, &p.settings.lanes(c.load_case), &refs, c.speed_kmh / 3.6, false);
            rs.into_iter()
                .map(|r| {
                    let r = r.map_err(StageError::failed)?;
                    let (mut rd, mut rs) = (vec![f64::NEG_INFINITY; pr.girders], vec![f64::NEG_INFINITY; pr.girders]);
                    for (k, &g) in pr.girder.iter().enumerate() {
                        rd[g] = rd[g].max(r.rd_m[k]);
                        rs[g] = rs[g].max(r.rs_m[k]);
                    }
                    Ok(CaseResult { rd, rs })
                })
                .collect()
        })?;
        let per_girder = |f: &dyn Fn(&CaseResult) -> &[f64]| results.iter().flat_map(|r| f(r).iter().copied()).collect::<Vec<f64>>();
        let table = study::columns::per_girder(&cells, &results.iter().map(|r| r.rd.len()).collect::<Vec<_>>())
            .with("rd", Column::F64(per_girder(&|r| &r.rd)))
            .with("rs", Column::F64(per_girder(&|r| &r.rs)));
        Ok(vec![Output::of(RESPONSE, &table, None)?])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bridge::eigen::Request;
    use bridge::modal::{influence_fields, modes};

    struct Fixture {
        model: bridge::model::Model,
        modes: Vec<bridge::modal::Mode>,
    }

    fn fixture() -> Fixture {
        let model = bridge::fixtures::bridge_1(1.0).build().unwrap();
        let req = Request { cutoff_hz: 60.0, min_modes: 10, max_modes: 40, shift: 0.0, tol: 1e-10 };
        let modes = modes(&model, &req).unwrap();
        Fixture { model, modes }
    }

    fn solve(model: &bridge::model::Model, d: &Dof) -> Vec<f64> {
        let mut u = vec![0.0; model.dofs()];
        for (k, v) in &d.c {
            u[*k] += v;
        }
        model.K.cholesky().unwrap().solve(&mut u);
        u
    }

    fn bridge_of(f: &Fixture, kind: Kind, ys: &[f64]) -> (ModalBridge, Vec<Dof>) {
        let dofs = responses(kind, &f.model);
        let fields: Vec<Vec<f64>> = dofs.iter().map(|d| solve(&f.model, d)).collect();
        let omega: Vec<f64> = f.modes.iter().map(|m| 2.0 * std::f64::consts::PI * m.freq_hz).collect();
        let shapes: Vec<&[f64]> = f.modes.iter().map(|m| m.shape.as_slice()).collect();
        (response_bridge(&f.model.mesh, omega.clone(), vec![0.02; omega.len()], &shapes, &fields, &dofs, ys).unwrap(), dofs)
    }

    fn cross(b: &ModalBridge) -> coupled::CrossingResult {
        let truck = vehicle::moving_forces(&[(0.0, 60e3), (-4.3, 140e3)]);
        let profile = road::Profile { x0_m: -10.0, spacing_m: 0.05, elevation_m: vec![0.0; 800], slope: vec![0.0; 800] };
        let s = Settings {
            dt_s: 0.0005,
            damping_ratio: 0.02,
            free_vibration_periods: 1.0,
            static_correction: true,
            lane_centres_m: vec![1.83, -1.83],
            approach_m: 0.0,
            contact: coupled::ContactLaw::Unilateral,
        };
        study::crossing::run(&s, b, &truck, &[1.83], &profile, 20.0, false).unwrap()
    }

    /// With the mid-span node's unit vector, the response bridge is the coupled stage's: the
    /// same crossing to rounding.
    #[test]
    fn the_midspan_response_is_the_coupled_stages() {
        let f = fixture();
        let (ours, _) = bridge_of(&f, Kind::MidspanDeflection, &[1.83]);
        let omega: Vec<f64> = f.modes.iter().map(|m| 2.0 * std::f64::consts::PI * m.freq_hz).collect();
        let decks: Vec<DeckField> = f.modes.iter().map(|m| DeckField::from_dofs(&f.model.mesh, &m.shape)).collect();
        let infl: Vec<DeckField> = influence_fields(&f.model).unwrap().iter().map(|u| DeckField::from_dofs(&f.model.mesh, u)).collect();
        let theirs = ModalBridge::from_fields(&f.model.mesh, omega.clone(), vec![0.02; omega.len()], &decks, &infl, &[1.83]).unwrap();
        let (a, b) = (cross(&ours), cross(&theirs));
        for g in 0..5 {
            assert!((a.rd_m[g] / b.rd_m[g] - 1.0).abs() < 1e-9, "girder {g}: {} vs {}", a.rd_m[g], b.rd_m[g]);
            assert!((a.rs_m[g] / b.rs_m[g] - 1.0).abs() < 1e-9, "girder {g}: {} vs {}", a.rs_m[g], b.rs_m[g]);
        }
    }

    /// Maxwell-Betti and the signs: the influence field of the bottom strain at a load point is
    /// the strain the load causes (solved directly), and a downward load stretches the bottom
    /// fibre (tension positive); the peak deflection is at least the mid-span one.
    #[test]
    fn the_strain_field_is_reciprocal_and_a_downward_load_stretches_the_bottom() {
        let f = fixture();
        let m = &f.model;
        let dofs = responses(Kind::BottomStrain, m);
        assert_eq!(dofs.len(), 5);
        let field = solve(m, &dofs[2]);
        let (x, y) = (3.0, m.mesh.ys[m.mesh.girder_iy[2]]);
        let load = m.point_load(x, y, -1.0).unwrap();
        let mut u = load.clone();
        m.K.cholesky().unwrap().solve(&mut u);
        let direct: f64 = -dofs[2].c.iter().map(|(k, v)| v * u[*k]).sum::<f64>();
        // The field's deck deflection at (x, y), by the element's shape functions (the load's).
        let w_field: f64 = -field.iter().zip(&load).map(|(a, b)| a * b).sum::<f64>();
        assert!(direct > 0.0, "a downward load stretches the bottom: {direct}");
        assert!((w_field / direct - 1.0).abs() < 1e-9, "influence {w_field} vs direct {direct}");
        // Strain of a plausible size: 1 MN at mid-span on a 9 m bridge, order 1e-5 .. 1e-3.
        let mut u = m.point_load(m.mesh.xs[m.mesh.mid_ix()], y, -1e6).unwrap();
        m.K.cholesky().unwrap().solve(&mut u);
        let eps: f64 = -dofs[2].c.iter().map(|(k, v)| v * u[*k]).sum::<f64>();
        assert!(eps > 1e-5 && eps < 1e-3, "{eps}");
        let (peak, _) = bridge_of(&f, Kind::PeakDeflection, &[1.83]);
        let (mid, _) = bridge_of(&f, Kind::MidspanDeflection, &[1.83]);
        let (p, q) = (cross(&peak), cross(&mid));
        let max_of = |r: &coupled::CrossingResult, g: usize, n: usize| (0..n).map(|k| r.rs_m[g * n + k]).fold(f64::NEG_INFINITY, f64::max);
        let per = peak.girder_phi.len() / 5;
        for g in 0..5 {
            assert!(max_of(&p, g, per) >= q.rs_m[g] * (1.0 - 1e-12), "girder {g}");
        }
    }
}
