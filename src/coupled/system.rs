//! The coupled equations of motion (Eq. 7) as a first-order system for the integrator.
//!
//! State layout: [xi (m), xi' (m), then per vehicle q (n_v), q' (n_v)].

use nalgebra::DMatrix;

use super::bridge::ModalBridge;
use super::integrate::System;
use crate::road::Profile;
use crate::vehicle::{ContactKind, VehicleModel};

/// Road elevation and slope under a point (cubic Hermite on the profile's grid); flat if none.
pub fn road_at(profile: Option<&Profile>, x: f64) -> (f64, f64) {
    let Some(p) = profile else { return (0.0, 0.0) };
    let n = p.elevation_m.len();
    let t = ((x - p.x0_m) / p.spacing_m).clamp(0.0, (n - 1) as f64);
    let i = (t.floor() as usize).min(n - 2);
    let (v, d) = crate::bridge::field::hermite(t - i as f64, p.spacing_m);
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
}

pub(crate) struct Vehicle {
    pub n: usize,
    pub offset: usize,
    pub minv: Vec<f64>,
    pub k: Vec<f64>,
    pub c: Vec<f64>,
    pub gravity: Vec<f64>,
    pub wheels: Vec<Wheel>,
}

pub struct Coupled<'a> {
    pub(crate) bridge: &'a ModalBridge,
    pub(crate) vehicles: Vec<Vehicle>,
    pub(crate) profile: Option<&'a Profile>,
    pub(crate) speed: f64,
    /// Front contact position at t = 0.
    pub(crate) x0: f64,
    dim: usize,
}

pub struct Scratch {
    pub phi: Vec<f64>,
    pub dphi: Vec<f64>,
    pub fq: Vec<f64>,
    /// Contact forces of the last evaluation, all vehicles' contacts in order.
    pub p: Vec<f64>,
    /// Contact forces at the start of the last step.
    pub p_start: Vec<f64>,
}

fn flat(m: &DMatrix<f64>) -> Vec<f64> {
    (0..m.nrows()).flat_map(|i| (0..m.ncols()).map(move |j| (i, j))).map(|(i, j)| m[(i, j)]).collect()
}

impl<'a> Coupled<'a> {
    /// `vehicles`: each with the lateral position of its centre line. Fails if a contact's
    /// lateral position has no line on the bridge.
    pub fn new(bridge: &'a ModalBridge, vehicles: &[(&VehicleModel, f64)], profile: Option<&'a Profile>, speed: f64, x0: f64) -> Result<Self, String> {
        let m = bridge.modes();
        let mut offset = 2 * m;
        let mut out = Vec::new();
        for (v, y) in vehicles {
            let n = v.dofs();
            let minv = if n > 0 { v.mass.clone().try_inverse().ok_or("singular vehicle mass matrix")? } else { DMatrix::zeros(0, 0) };
            let mut wheels = Vec::new();
            for c in &v.contacts {
                let yy = y + c.y_m;
                let line = bridge.line_at(yy).ok_or_else(|| format!("no mode-shape line at y = {yy} m on the bridge"))?;
                let (tyre, force) = match &c.kind {
                    ContactKind::Tyre { k, c, a } => (Some((*k, *c, a.iter().enumerate().filter(|(_, v)| **v != 0.0).map(|(i, v)| (i, *v)).collect())), 0.0),
                    ContactKind::Force { p } => (None, *p),
                };
                wheels.push(Wheel { x_m: c.x_m, line, tyre, force });
            }
            out.push(Vehicle { n, offset, minv: flat(&minv), k: flat(&v.stiffness), c: flat(&v.damping), gravity: v.gravity.iter().copied().collect(), wheels });
            offset += 2 * n;
        }
        Ok(Coupled { bridge, vehicles: out, profile, speed, x0, dim: offset })
    }

    pub fn contacts(&self) -> usize {
        self.vehicles.iter().map(|v| v.wheels.len()).sum()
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
        Scratch { phi: vec![0.0; m], dphi: vec![0.0; m], fq: vec![0.0; nq], p: vec![0.0; self.contacts()], p_start: vec![0.0; self.contacts()] }
    }

    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64], s: &mut Scratch) {
        let m = self.bridge.modes();
        let (xi, xid) = (&y[..m], &y[m..2 * m]);
        let b = self.bridge;
        dy[..m].copy_from_slice(xid);
        for i in 0..m {
            dy[m + i] = -2.0 * b.eta[i] * b.omega[i] * xid[i] - b.omega[i] * b.omega[i] * xi[i];
        }
        let x_front = self.x0 + self.speed * t;
        let mut ci = 0;
        for v in &self.vehicles {
            let (q, qd) = (&y[v.offset..v.offset + v.n], &y[v.offset + v.n..v.offset + 2 * v.n]);
            let fq = &mut s.fq[..v.n];
            for i in 0..v.n {
                let mut f = v.gravity[i];
                for j in 0..v.n {
                    f -= v.k[i * v.n + j] * q[j] + v.c[i * v.n + j] * qd[j];
                }
                fq[i] = f;
            }
            for w in &v.wheels {
                let x = x_front + w.x_m;
                let (r, rp) = road_at(self.profile, x);
                let (mut u, mut ud) = (r, self.speed * rp);
                let on = b.lines[w.line].1.eval(x, &mut s.phi, &mut s.dphi);
                if on {
                    let (mut wv, mut wd) = (0.0, 0.0);
                    for i in 0..m {
                        wv += s.phi[i] * xi[i];
                        wd += s.phi[i] * xid[i] + self.speed * s.dphi[i] * xi[i];
                    }
                    u += wv;
                    ud += wd;
                }
                let p = match &w.tyre {
                    Some((k, c, a)) => {
                        let (mut z, mut zd) = (0.0, 0.0);
                        for &(j, aj) in a {
                            z += aj * q[j];
                            zd += aj * qd[j];
                        }
                        let p = k * (u - z) + c * (ud - zd);
                        for &(j, aj) in a {
                            fq[j] += p * aj;
                        }
                        p
                    }
                    None => w.force,
                };
                s.p[ci] = p;
                ci += 1;
                if on {
                    for i in 0..m {
                        dy[m + i] -= p * s.phi[i];
                    }
                }
            }
            dy[v.offset..v.offset + v.n].copy_from_slice(qd);
            for i in 0..v.n {
                let mut a = 0.0;
                for j in 0..v.n {
                    a += v.minv[i * v.n + j] * fq[j];
                }
                dy[v.offset + v.n + i] = a;
            }
        }
    }

    fn at_step_start(&self, _t: f64, _y: &[f64], s: &mut Scratch) {
        s.p_start.copy_from_slice(&s.p);
    }
}
