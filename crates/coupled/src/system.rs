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
use super::wide;
use road::Profile;
use vehicle::{ContactKind, VehicleModel};

/// Road elevation and slope under a point (cubic Hermite on the profile's grid); flat if none.
pub fn road_at(profile: Option<&Profile>, x: f64) -> (f64, f64) {
    let Some(p) = profile else { return (0.0, 0.0) };
    let (i, v, d) = road_weights(p, x);
    road_sum(p, i, &v, &d)
}

/// The grid interval of x on p's grid and the Hermite weights (value, slope) there: the same
/// for every profile on the same grid.
#[inline]
fn road_weights(p: &Profile, x: f64) -> (usize, [f64; 4], [f64; 4]) {
    let n = p.elevation_m.len();
    let t = ((x - p.x0_m) / p.spacing_m).clamp(0.0, (n - 1) as f64);
    // t >= 0 after the clamp, so truncation is the floor (and needs no libm call).
    let i = (t as usize).min(n - 2);
    let (v, d) = bridge::field::hermite(t - i as f64, p.spacing_m);
    (i, v, d)
}

#[inline]
fn road_sum(p: &Profile, i: usize, v: &[f64; 4], d: &[f64; 4]) -> (f64, f64) {
    let e = [p.elevation_m[i], p.slope[i], p.elevation_m[i + 1], p.slope[i + 1]];
    (v[0] * e[0] + v[1] * e[1] + v[2] * e[2] + v[3] * e[3], d[0] * e[0] + d[1] * e[1] + d[2] * e[2] + d[3] * e[3])
}

fn same_grid(a: &Profile, b: &Profile) -> bool {
    a.x0_m.to_bits() == b.x0_m.to_bits() && a.spacing_m.to_bits() == b.spacing_m.to_bits() && a.elevation_m.len() == b.elevation_m.len()
}

/// One contact, flattened for the time loop.
#[derive(Clone)]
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

#[derive(Clone)]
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
#[derive(Debug, Clone, Error, PartialEq)]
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
    /// One road per lane: the system integrates `lanes` crossings that differ only in their
    /// roads, each with exactly the arithmetic of its own single-lane system.
    pub(crate) profiles: Vec<Option<&'a Profile>>,
    /// The lanes' roads interleaved, [point][lane] (elevation, slope), where they share one
    /// grid: a lookup then reads one place for every lane.
    grid: Option<(Vec<f64>, Vec<f64>)>,
    pub(crate) speed: f64,
    /// Front contact position at t = 0.
    pub(crate) x0: f64,
    /// The state length of one lane.
    dim1: usize,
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
        Self::lanes(bridge, vehicles, vec![profile], speed, x0)
    }

    /// The same crossing on several roads at once, one lane each (state and forces
    /// lane-minor, see `scratch.rs`).
    pub fn lanes(
        bridge: &'a ModalBridge,
        vehicles: &[(&VehicleModel, f64)],
        profiles: Vec<Option<&'a Profile>>,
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
        assert!(!profiles.is_empty(), "a system has at least one lane");
        let grid = match profiles.as_slice() {
            [Some(first), rest @ ..] if !rest.is_empty() && rest.iter().all(|p| p.is_some_and(|p| same_grid(p, first))) => {
                let nl = profiles.len();
                let n = first.elevation_m.len();
                let (mut e, mut sl) = (vec![0.0; n * nl], vec![0.0; n * nl]);
                for (l, p) in profiles.iter().flatten().enumerate() {
                    for i in 0..n {
                        e[i * nl + l] = p.elevation_m[i];
                        sl[i * nl + l] = p.slope[i];
                    }
                }
                Some((e, sl))
            }
            _ => None,
        };
        Ok(Coupled { bridge, vehicles: out, profiles, grid, speed, x0, dim1: offset, c_modal, k_modal, tol })
    }

    pub fn contacts(&self) -> usize {
        self.vehicles.iter().map(|v| v.wheels.len()).sum()
    }

    /// Lane l alone: the same system on lane l's road (what [`Coupled::new`] builds for it,
    /// without building it again).
    pub fn lane(&self, l: usize) -> Coupled<'a> {
        Coupled {
            bridge: self.bridge,
            vehicles: self.vehicles.clone(),
            profiles: vec![self.profiles[l]],
            grid: None,
            speed: self.speed,
            x0: self.x0,
            dim1: self.dim1,
            c_modal: self.c_modal.clone(),
            k_modal: self.k_modal.clone(),
            tol: self.tol.clone(),
        }
    }

    /// How many crossings the system integrates at once.
    pub fn lane_count(&self) -> usize {
        self.profiles.len()
    }

    /// The lane count, a constant 1 where the caller knows it (`ONE`).
    #[inline(always)]
    fn lanes_of<const ONE: bool>(&self) -> usize {
        if ONE {
            1
        } else {
            self.profiles.len()
        }
    }

    /// The state length of one lane.
    pub fn lane_dim(&self) -> usize {
        self.dim1
    }

    /// The road under contact `ci` at x, per lane, into the scratch (the stages at t + dt/2
    /// and the step's end repeat positions, and the wheels of an axle share them: reused).
    /// Returns the contact whose entries hold it.
    #[inline(always)]
    fn road(&self, w: &Wheel, ci: usize, x: f64, s: &mut Scratch) -> usize {
        if let Some(j) = w.same_road {
            return j;
        }
        if s.road_x[ci] != x {
            let nl = self.profiles.len();
            let (r, rp) = (&mut s.road_r[ci * nl..(ci + 1) * nl], &mut s.road_rp[ci * nl..(ci + 1) * nl]);
            match (&self.grid, self.profiles[0]) {
                (Some((e, sl)), Some(first)) => {
                    // `road_sum`'s terms, every lane at once.
                    let (i, v, d) = road_weights(first, x);
                    let (e0, s0, e1, s1) =
                        (&e[i * nl..(i + 1) * nl], &sl[i * nl..(i + 1) * nl], &e[(i + 1) * nl..(i + 2) * nl], &sl[(i + 1) * nl..(i + 2) * nl]);
                    for l in 0..nl {
                        r[l] = v[0] * e0[l] + v[1] * s0[l] + v[2] * e1[l] + v[3] * s1[l];
                        rp[l] = d[0] * e0[l] + d[1] * s0[l] + d[2] * e1[l] + d[3] * s1[l];
                    }
                }
                _ => {
                    for (l, p) in self.profiles.iter().enumerate() {
                        (r[l], rp[l]) = road_at(*p, x);
                    }
                }
            }
            s.road_x[ci] = x;
        }
        ci
    }

    /// The vehicles' equations with the contact forces; with `modal` = (xi, xi', dxi'/dt) also
    /// the bridge's loading. `y`, `dy`: the vehicles' part of the state (from offset 2 m).
    #[inline(always)]
    fn vehicles_rhs<const ONE: bool>(
        &self,
        t: f64,
        mut modal: Option<(&[f64], &[f64], &mut [f64])>,
        rest: &[f64],
        dveh: &mut [f64],
        s: &mut Scratch,
    ) {
        let b = self.bridge;
        let m = b.modes();
        let nl = self.lanes_of::<ONE>();
        let x_front = self.x0 + self.speed * t;
        let mut ci = 0;
        // Taken out of the scratch while the contacts use the rest of it.
        let mut fq_all = std::mem::take(&mut s.fq);
        for v in &self.vehicles {
            let off = (v.offset - 2 * m) * nl;
            let (q, qd) = (&rest[off..off + v.n * nl], &rest[off + v.n * nl..off + 2 * v.n * nl]);
            let fq = &mut fq_all[..v.n * nl];
            // Row by row, accumulated lane by lane (the same terms in the same order).
            for i in 0..v.n {
                let a = &mut fq[i * nl..(i + 1) * nl];
                a.fill(v.gravity[i]);
                for &(_, j, k, c) in &v.kc[v.kc_rows[i]..v.kc_rows[i + 1]] {
                    let (qj, qdj) = (&q[j * nl..(j + 1) * nl], &qd[j * nl..(j + 1) * nl]);
                    for l in 0..nl {
                        a[l] -= k * qj[l] + c * qdj[l];
                    }
                }
            }
            for w in &v.wheels {
                let x = x_front + w.x_m;
                let rc = self.road(w, ci, x, s);
                // The bridge under the contact: one mode-shape evaluation serves every lane.
                let on = match &modal {
                    Some(_) => {
                        if s.phi_x[ci] != x {
                            let (f, df) = (&mut s.phi[ci * m..(ci + 1) * m], &mut s.dphi[ci * m..(ci + 1) * m]);
                            s.phi_on[ci] = b.lines[w.line].1.eval(x, f, df);
                            s.phi_x[ci] = x;
                        }
                        s.phi_on[ci]
                    }
                    None => false,
                };
                let (wv, wd) = (&mut s.w[..nl], &mut s.wd[..nl]);
                if let (true, Some((xi, xid, _))) = (on, &modal) {
                    let (f, df) = (&s.phi[ci * m..(ci + 1) * m], &s.dphi[ci * m..(ci + 1) * m]);
                    wv.fill(0.0);
                    wd.fill(0.0);
                    for i in 0..m {
                        let (fi, dfi) = (f[i], df[i]);
                        let (x_i, xd_i) = (&xi[i * nl..(i + 1) * nl], &xid[i * nl..(i + 1) * nl]);
                        for l in 0..nl {
                            wv[l] += fi * x_i[l];
                            wd[l] += fi * xd_i[l] + self.speed * dfi * x_i[l];
                        }
                    }
                }
                // The surface under the contact, per lane: height into wv, its rate into wd.
                let (r, rp) = (&s.road_r[rc * nl..(rc + 1) * nl], &s.road_rp[rc * nl..(rc + 1) * nl]);
                if on {
                    // (road + deflection: the same sum either way round.)
                    for l in 0..nl {
                        wv[l] += r[l];
                        wd[l] += self.speed * rp[l];
                    }
                } else {
                    for l in 0..nl {
                        wv[l] = r[l];
                        wd[l] = self.speed * rp[l];
                    }
                }
                let (p, lin) = (&mut s.p[ci * nl..(ci + 1) * nl], &mut s.lin[ci * nl..(ci + 1) * nl]);
                match &w.tyre {
                    Some((k, c, a)) => {
                        let airborne = &s.airborne[ci * nl..(ci + 1) * nl];
                        let (z, zd) = (&mut s.z[..nl], &mut s.zd[..nl]);
                        z.fill(0.0);
                        zd.fill(0.0);
                        for &(j, aj) in a {
                            let (qj, qdj) = (&q[j * nl..(j + 1) * nl], &qd[j * nl..(j + 1) * nl]);
                            for l in 0..nl {
                                z[l] += aj * qj[l];
                                zd[l] += aj * qdj[l];
                            }
                        }
                        for l in 0..nl {
                            lin[l] = k * (wv[l] - z[l]) + c * (wd[l] - zd[l]);
                            p[l] = if airborne[l] { 0.0 } else { lin[l] };
                        }
                        for &(j, aj) in a {
                            for l in 0..nl {
                                fq[j * nl + l] += p[l] * aj;
                            }
                        }
                    }
                    None => {
                        p.fill(w.force);
                        lin.fill(w.force);
                    }
                }
                if let (true, Some((_, _, dxid))) = (on, modal.as_mut()) {
                    let f = &s.phi[ci * m..(ci + 1) * m];
                    for i in 0..m {
                        let d = &mut dxid[i * nl..(i + 1) * nl];
                        for l in 0..nl {
                            d[l] -= p[l] * f[i];
                        }
                    }
                }
                ci += 1;
            }
            if v.n == 0 {
                continue;
            }
            let (dq, dqd) = dveh[off..off + 2 * v.n * nl].split_at_mut(v.n * nl);
            dq.copy_from_slice(qd);
            // M^-1 F over the non-zero entries, in the order of the dense product (a skipped
            // zero adds nothing).
            for i in 0..v.n {
                let d = &mut dqd[i * nl..(i + 1) * nl];
                d.fill(0.0);
                for &(_, j, a) in &v.minv[v.minv_rows[i]..v.minv_rows[i + 1]] {
                    for l in 0..nl {
                        d[l] += a * fq[j * nl + l];
                    }
                }
            }
        }
        s.fq = fq_all;
    }

    /// The coupled right-hand side (see [`super::wide`] for how it is compiled).
    #[inline(always)]
    pub(crate) fn coupled_rhs<const ONE: bool>(&self, t: f64, y: &[f64], dy: &mut [f64], s: &mut Scratch) {
        let (m, nl) = (self.bridge.modes(), self.lanes_of::<ONE>());
        let (modal, rest) = y.split_at(2 * m * nl);
        let (xi, xid) = modal.split_at(m * nl);
        let (dmodal, dveh) = dy.split_at_mut(2 * m * nl);
        let (dxi, dxid) = dmodal.split_at_mut(m * nl);
        dxi.copy_from_slice(xid);
        for i in 0..m {
            let (c, k) = (self.c_modal[i], self.k_modal[i]);
            for l in 0..nl {
                let j = i * nl + l;
                dxid[j] = -c * xid[j] - k * xi[j];
            }
        }
        self.vehicles_rhs::<ONE>(t, Some((xi, xid, dxid)), rest, dveh, s);
    }

    /// The vehicles alone (the bridge at rest, not in the state).
    #[inline(always)]
    pub(crate) fn alone_rhs<const ONE: bool>(&self, t: f64, y: &[f64], dy: &mut [f64], s: &mut Scratch) {
        self.vehicles_rhs::<ONE>(t, None, y, dy, s);
    }
}

/// One evaluation of the right-hand side, for [`wide::arch`]'s dispatch: every call down to
/// the loops is inlined into the dispatched copy, so the loops are compiled for its
/// instruction set (a closure would not be inlined there).
struct Rhs<'r, 'a> {
    sys: &'r Coupled<'a>,
    alone: bool,
    t: f64,
    y: &'r [f64],
    dy: &'r mut [f64],
    s: &'r mut Scratch,
}

impl pulp::WithSimd for Rhs<'_, '_> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) {
        // One lane is compiled apart: its lane loops are then no loops at all.
        match (self.alone, self.sys.lane_count() == 1) {
            (true, true) => self.sys.alone_rhs::<true>(self.t, self.y, self.dy, self.s),
            (true, false) => self.sys.alone_rhs::<false>(self.t, self.y, self.dy, self.s),
            (false, true) => self.sys.coupled_rhs::<true>(self.t, self.y, self.dy, self.s),
            (false, false) => self.sys.coupled_rhs::<false>(self.t, self.y, self.dy, self.s),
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
        (self.0.dim1 - 2 * self.0.bridge.modes()) * self.0.lane_count()
    }

    fn scratch(&self) -> Scratch {
        self.0.scratch()
    }

    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64], s: &mut Scratch) {
        wide::arch().dispatch(Rhs { sys: self.0, alone: true, t, y, dy, s })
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
        self.dim1 * self.lane_count()
    }

    fn scratch(&self) -> Scratch {
        let (m, nl) = (self.bridge.modes(), self.lane_count());
        let nq = self.vehicles.iter().map(|v| v.n).max().unwrap_or(0);
        let nc = self.contacts();
        Scratch {
            phi: vec![0.0; nc * m],
            dphi: vec![0.0; nc * m],
            phi_x: vec![f64::NAN; nc],
            phi_on: vec![false; nc],
            fq: vec![0.0; nq * nl],
            p: vec![0.0; nc * nl],
            p_start: vec![0.0; nc * nl],
            lin: vec![0.0; nc * nl],
            airborne: vec![false; nc * nl],
            road_x: vec![f64::NAN; nc],
            road_r: vec![0.0; nc * nl],
            road_rp: vec![0.0; nc * nl],
            w: vec![0.0; nl],
            wd: vec![0.0; nl],
            z: vec![0.0; nl],
            zd: vec![0.0; nl],
        }
    }

    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64], s: &mut Scratch) {
        wide::arch().dispatch(Rhs { sys: self, alone: false, t, y, dy, s })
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
