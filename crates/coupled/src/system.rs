//! The coupled equations of motion (Eq. 7) as a first-order system for the integrator.
//!
//! State layout: [xi (m), xi' (m), then per vehicle q (n_v), q' (n_v)].
//!
//! Each tyre has a mode (`Scratch::airborne`): in contact it carries the would-be force
//! P_lin = k (u - a.q) + c (u' - a.q'), airborne nothing (see `contact.rs`, which switches the
//! modes). [`Alone`] is the same system without the bridge, for while no wheel is on it.

use nalgebra::DMatrix;
use thiserror::Error;

use super::bridge::ModalBridge;
use super::contact::Contacts;
use super::integrate::System;
pub use super::scratch::Scratch;
use road::Profile;
use vehicle::{ContactKind, VehicleModel};

/// Road elevation and slope under a point (cubic Hermite on the profile's grid); flat if none.
pub fn road_at(profile: Option<&Profile>, x: f64) -> (f64, f64) {
    let Some(p) = profile else { return (0.0, 0.0) };
    let n = p.elevation_m.len();
    let t = ((x - p.x0_m) / p.spacing_m).clamp(0.0, (n - 1) as f64);
    // t >= 0 after the clamp, so truncation is the floor (and needs no libm call).
    let i = (t as usize).min(n - 2);
    let (v, d) = bridge::field::hermite(t - i as f64, p.spacing_m);
    let e = [p.elevation_m[i], p.slope[i], p.elevation_m[i + 1], p.slope[i + 1]];
    (v[0] * e[0] + v[1] * e[1] + v[2] * e[2] + v[3] * e[3], d[0] * e[0] + d[1] * e[1] + d[2] * e[2] + d[3] * e[3])
}

/// One contact, flattened for the time loop.
pub(crate) struct Wheel {
    pub x_m: f64,
    pub line: usize,
    /// Tyre: (k, c, sparse wheel row); force: fixed p.
    pub tyre: Option<(f64, f64, Vec<(usize, f64)>)>,
    pub force: f64,
    /// An earlier contact (of any vehicle) at the same distance behind the front contact: it
    /// stands on the same road (one profile under every wheel), so its lookup is reused.
    pub same_road: Option<usize>,
}

pub(crate) struct Vehicle {
    pub n: usize,
    pub offset: usize,
    /// The non-zero entries of M^-1, row by row: (row, column, value).
    pub minv: Vec<(usize, usize, f64)>,
    /// Non-zero (i, j, K_ij, C_ij) of the suspension matrices.
    pub kc: Vec<(usize, usize, f64, f64)>,
    /// The entries of `kc` (and of `minv`) of each row: row i is kc[kc_rows[i]..kc_rows[i + 1]].
    pub kc_rows: Vec<usize>,
    pub minv_rows: Vec<usize>,
    pub gravity: Vec<f64>,
    pub wheels: Vec<Wheel>,
}

/// Why a coupled system cannot be set up.
#[derive(Debug, Error, PartialEq)]
pub enum SystemError {
    #[error("singular vehicle mass matrix (vehicle {vehicle})")]
    SingularMass { vehicle: usize },
    #[error("no mode-shape line at y = {y_m} m on the bridge")]
    NoLine { y_m: f64 },
}

/// Deflection below which a tyre's force counts as zero in the mode check, m (x k: N).
const CONTACT_TOL_M: f64 = 1e-8;

pub struct Coupled<'a> {
    pub(crate) bridge: &'a ModalBridge,
    pub(crate) vehicles: Vec<Vehicle>,
    pub(crate) profile: Option<&'a Profile>,
    pub(crate) speed: f64,
    /// Front contact position at t = 0.
    pub(crate) x0: f64,
    dim: usize,
    /// 2 eta_i omega_i and omega_i^2.
    c_modal: Vec<f64>,
    k_modal: Vec<f64>,
    /// Per contact: the mode-check tolerance, N (infinite for a fixed force).
    tol: Vec<f64>,
}

fn flat(m: &DMatrix<f64>) -> Vec<f64> {
    (0..m.nrows()).flat_map(|i| (0..m.ncols()).map(move |j| (i, j))).map(|(i, j)| m[(i, j)]).collect()
}

impl<'a> Coupled<'a> {
    /// `vehicles`: each with the lateral position of its centre line. Fails if a contact's
    /// lateral position has no line on the bridge.
    pub fn new(
        bridge: &'a ModalBridge,
        vehicles: &[(&VehicleModel, f64)],
        profile: Option<&'a Profile>,
        speed: f64,
        x0: f64,
    ) -> Result<Self, SystemError> {
        let m = bridge.modes();
        let mut offset = 2 * m;
        let mut out = Vec::new();
        let mut tol = Vec::new();
        let mut behind: Vec<f64> = Vec::new();
        for (vi, (v, y)) in vehicles.iter().enumerate() {
            let n = v.dofs();
            let minv = if n > 0 { v.mass.clone().try_inverse().ok_or(SystemError::SingularMass { vehicle: vi + 1 })? } else { DMatrix::zeros(0, 0) };
            let mut wheels = Vec::new();
            for c in &v.contacts {
                let yy = y + c.y_m;
                let line = bridge.line_at(yy).ok_or(SystemError::NoLine { y_m: yy })?;
                let (tyre, force) = match &c.kind {
                    ContactKind::Tyre { k, c, a } => {
                        (Some((*k, *c, a.iter().enumerate().filter(|(_, v)| **v != 0.0).map(|(i, v)| (i, *v)).collect())), 0.0)
                    }
                    ContactKind::Force { p } => (None, *p),
                };
                tol.push(match &c.kind {
                    ContactKind::Tyre { k, .. } => k * CONTACT_TOL_M,
                    ContactKind::Force { .. } => f64::INFINITY,
                });
                let same_road = behind.iter().position(|x| x.to_bits() == c.x_m.to_bits());
                behind.push(c.x_m);
                wheels.push(Wheel { x_m: c.x_m, line, tyre, force, same_road });
            }
            let kc: Vec<(usize, usize, f64, f64)> = (0..n)
                .flat_map(|i| (0..n).map(move |j| (i, j)))
                .filter(|&(i, j)| v.stiffness[(i, j)] != 0.0 || v.damping[(i, j)] != 0.0)
                .map(|(i, j)| (i, j, v.stiffness[(i, j)], v.damping[(i, j)]))
                .collect();
            let minv: Vec<(usize, usize, f64)> =
                flat(&minv).into_iter().enumerate().filter(|(_, v)| *v != 0.0).map(|(k, v)| (k / n, k % n, v)).collect();
            let rows = |ix: Vec<usize>| (0..=n).map(|i| ix.iter().filter(|r| **r < i).count()).collect::<Vec<usize>>();
            let kc_rows = rows(kc.iter().map(|e: &(usize, usize, f64, f64)| e.0).collect());
            let minv_rows = rows(minv.iter().map(|e: &(usize, usize, f64)| e.0).collect());
            out.push(Vehicle { n, offset, minv, kc, kc_rows, minv_rows, gravity: v.gravity.iter().copied().collect(), wheels });
            offset += 2 * n;
        }
        let c_modal = bridge.eta.iter().zip(&bridge.omega).map(|(e, w)| 2.0 * e * w).collect();
        let k_modal = bridge.omega.iter().map(|w| w * w).collect();
        Ok(Coupled { bridge, vehicles: out, profile, speed, x0, dim: offset, c_modal, k_modal, tol })
    }

    pub fn contacts(&self) -> usize {
        self.vehicles.iter().map(|v| v.wheels.len()).sum()
    }

    /// The vehicles' equations with the contact forces; with `modal` = (xi, xi', dxi'/dt) also
    /// the bridge's loading. `y`, `dy`: the vehicles' part of the state (from offset 2 m).
    fn vehicles_rhs(&self, t: f64, mut modal: Option<(&[f64], &[f64], &mut [f64])>, rest: &[f64], dveh: &mut [f64], s: &mut Scratch) {
        let b = self.bridge;
        let m = b.modes();
        let x_front = self.x0 + self.speed * t;
        let phi = &mut s.phi[..m];
        let mut ci = 0;
        for v in &self.vehicles {
            let off = v.offset - 2 * m;
            let (q, qd) = (&rest[off..off + v.n], &rest[off + v.n..off + 2 * v.n]);
            let fq = &mut s.fq[..v.n];
            // Row by row, accumulated in a register (the same terms in the same order).
            for i in 0..v.n {
                let mut a = v.gravity[i];
                for &(_, j, k, c) in &v.kc[v.kc_rows[i]..v.kc_rows[i + 1]] {
                    a -= k * q[j] + c * qd[j];
                }
                fq[i] = a;
            }
            for w in &v.wheels {
                let x = x_front + w.x_m;
                // The stages at t + dt/2 (and the step's end) repeat positions, and the wheels
                // of an axle share them: reuse.
                let (r, rp) = match (w.same_road, s.road[ci]) {
                    (Some(j), _) => (s.road[j].1, s.road[j].2),
                    (None, (cx, r, rp)) if cx == x => (r, rp),
                    _ => {
                        let (r, rp) = road_at(self.profile, x);
                        s.road[ci] = (x, r, rp);
                        (r, rp)
                    }
                };
                let (mut u, mut ud) = (r, self.speed * rp);
                let deflection = match &modal {
                    Some((xi, xid, _)) => b.lines[w.line].1.deflection(x, self.speed, xi, xid, phi, &mut s.dphi),
                    None => None,
                };
                if let Some((wv, wd)) = deflection {
                    u += wv;
                    ud += wd;
                }
                let (p, lin) = match &w.tyre {
                    Some((k, c, a)) => {
                        let (mut z, mut zd) = (0.0, 0.0);
                        for &(j, aj) in a {
                            z += aj * q[j];
                            zd += aj * qd[j];
                        }
                        let lin = k * (u - z) + c * (ud - zd);
                        let p = if s.airborne[ci] { 0.0 } else { lin };
                        for &(j, aj) in a {
                            fq[j] += p * aj;
                        }
                        (p, lin)
                    }
                    None => (w.force, w.force),
                };
                s.p[ci] = p;
                s.lin[ci] = lin;
                ci += 1;
                if let (Some(_), Some((_, _, dxid))) = (deflection, modal.as_mut()) {
                    for (d, f) in dxid.iter_mut().zip(phi.iter()) {
                        *d -= p * f;
                    }
                }
            }
            if v.n == 0 {
                continue;
            }
            let (dq, dqd) = dveh[off..off + 2 * v.n].split_at_mut(v.n);
            dq.copy_from_slice(qd);
            // M^-1 F over the non-zero entries, in the order of the dense product (a skipped
            // zero adds nothing).
            for (i, d) in dqd.iter_mut().enumerate() {
                let mut acc = 0.0;
                for &(_, j, a) in &v.minv[v.minv_rows[i]..v.minv_rows[i + 1]] {
                    acc += a * fq[j];
                }
                *d = acc;
            }
        }
    }
}

/// The vehicles alone on the rigid road (the bridge at rest, not in the state): valid while
/// no contact is on the bridge. State: the vehicles' part of [`Coupled`]'s, same order; each
/// evaluation does exactly the vehicles' arithmetic of the coupled one.
pub struct Alone<'c, 'a>(pub &'c Coupled<'a>);

impl System for Alone<'_, '_> {
    type Scratch = Scratch;

    fn dim(&self) -> usize {
        self.0.dim - 2 * self.0.bridge.modes()
    }

    fn scratch(&self) -> Scratch {
        self.0.scratch()
    }

    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64], s: &mut Scratch) {
        self.0.vehicles_rhs(t, None, y, dy, s);
    }

    fn at_step_start(&self, _t: f64, _y: &[f64], s: &mut Scratch) {
        s.p_start.copy_from_slice(&s.p);
    }
}

impl Contacts for Coupled<'_> {
    fn tolerance(&self) -> &[f64] {
        &self.tol
    }
}

impl Contacts for Alone<'_, '_> {
    fn tolerance(&self) -> &[f64] {
        &self.0.tol
    }
}

impl System for Coupled<'_> {
    type Scratch = Scratch;

    fn dim(&self) -> usize {
        self.dim
    }

    fn scratch(&self) -> Scratch {
        let m = self.bridge.modes();
        let nq = self.vehicles.iter().map(|v| v.n).max().unwrap_or(0);
        let nc = self.contacts();
        Scratch {
            phi: vec![0.0; m],
            dphi: vec![0.0; m],
            fq: vec![0.0; nq],
            p: vec![0.0; nc],
            p_start: vec![0.0; nc],
            lin: vec![0.0; nc],
            airborne: vec![false; nc],
            road: vec![(f64::NAN, 0.0, 0.0); nc],
        }
    }

    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64], s: &mut Scratch) {
        let m = self.bridge.modes();
        let (modal, rest) = y.split_at(2 * m);
        let (xi, xid) = modal.split_at(m);
        let (dmodal, dveh) = dy.split_at_mut(2 * m);
        let (dxi, dxid) = dmodal.split_at_mut(m);
        dxi.copy_from_slice(xid);
        for (((d, c), k), (x, xd)) in dxid.iter_mut().zip(&self.c_modal).zip(&self.k_modal).zip(xi.iter().zip(xid)) {
            *d = -c * xd - k * x;
        }
        self.vehicles_rhs(t, Some((xi, xid, dxid)), rest, dveh, s);
    }

    fn at_step_start(&self, _t: f64, _y: &[f64], s: &mut Scratch) {
        s.p_start.copy_from_slice(&s.p);
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn between_grid_points_of_a_measured_window_the_road_lookup_is_exact_on_a_straight_piece() {
        let m = road::measured::read_csv("x_m,elevation_m\n10,0\n11,0.02\n12,0\n").unwrap();
        let p = m.crossing_profile(0, -5.0, 0.05, 401);
        let (z, dz) = super::road_at(Some(&p), 10.4321);
        assert!((z - 0.004321 * 2.0).abs() < 1e-12 && (dz - 0.02).abs() < 1e-9, "{z} {dz}");
    }
}
