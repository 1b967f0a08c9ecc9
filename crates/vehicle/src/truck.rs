//! Trucks as data: bodies, axles, suspensions, tyres and pivots, assembled by Lagrange.
//!
//! Generalised coordinates: for each body its bounce Z (unless it hangs on a pivot), pitch
//! theta (nose up) and roll phi (left side up); for each axle its bounce Z_a and roll phi_a. A
//! point of body b at (x, y) moves vertically by Z_b + (x - x_b) theta_b + y phi_b. A body on a
//! pivot (the fifth wheel: a ball joint at x_p) keeps its own pitch and roll, and its bounce
//! follows from the parent's motion at the pivot:
//!
//! Z_b = Z_parent + (x_p - x_parent) theta_parent - (x_p - x_b) theta_b.
//!
//! With every physical coordinate a linear row over q, Lagrange's equations give Eq. (1) with
//! T = 1/2 sum (m Z'^2 + I_pitch theta'^2 + I_roll phi'^2)  ->  M = sum m r_Z^T r_Z + ...,
//! V = 1/2 sum_axles sum_sides k_s Delta^2, Delta = (body point) - (axle point at y = s B)
//!   ->  K = sum k_s r_Delta^T r_Delta, and the same for the dampers;
//! F_G = -g sum m r_Z^T; and each tyre (per side, at y = s B) is a contact whose wheel point is
//! r_Z(axle) + s B r_phi(axle).
//!
//! The HS20-44 of the paper (Table 2; geometry as in docs/PARAMETERS.md) is two bodies, tractor and
//! trailer on a fifth wheel, and three axles: 3 + 2 + 3 x 2 = 11 degrees of freedom.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::model::{Contact, ContactKind, VehicleModel};

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Pivot {
    /// Index of the parent body (declared before this one).
    pub parent: usize,
    pub x_m: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Body {
    /// A display name: not part of any key (pivots and axles refer to bodies by index).
    #[serde(skip)]
    pub name: String,
    pub mass_kg: f64,
    pub pitch_inertia_kg_m2: f64,
    pub roll_inertia_kg_m2: f64,
    /// Centre of gravity, forward positive.
    pub x_m: f64,
    pub pivot: Option<Pivot>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Axle {
    /// A display name: not part of any key (pivots and axles refer to bodies by index).
    #[serde(skip)]
    pub name: String,
    /// Index of the body its suspension carries.
    pub body: usize,
    pub x_m: f64,
    pub mass_kg: f64,
    pub roll_inertia_kg_m2: f64,
    /// Springs, dampers and tyres act at y = +-B (values per side).
    pub half_track_m: f64,
    pub suspension_stiffness_n_per_m: f64,
    pub suspension_damping_ns_per_m: f64,
    pub tyre_stiffness_n_per_m: f64,
    pub tyre_damping_ns_per_m: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TruckSpec {
    pub bodies: Vec<Body>,
    pub axles: Vec<Axle>,
    pub gravity_m_s2: f64,
}

/// Rows over q of one body's (Z, theta, phi).
#[derive(Clone)]
struct Rows {
    z: DVector<f64>,
    pitch: DVector<f64>,
    roll: DVector<f64>,
}

impl TruckSpec {
    pub fn dofs(&self) -> usize {
        self.bodies.iter().map(|b| if b.pivot.is_some() { 2 } else { 3 }).sum::<usize>() + 2 * self.axles.len()
    }

    pub fn model(&self) -> VehicleModel {
        let n = self.dofs();
        let unit = |i: usize| {
            let mut v = DVector::zeros(n);
            v[i] = 1.0;
            v
        };
        let mut next = 0;
        let mut rows: Vec<Rows> = Vec::new();
        for b in &self.bodies {
            let own_z = if b.pivot.is_none() {
                next += 1;
                Some(unit(next - 1))
            } else {
                None
            };
            let pitch = unit(next);
            let roll = unit(next + 1);
            next += 2;
            let z = match (&b.pivot, own_z) {
                (Some(p), _) => {
                    let par = &rows[p.parent];
                    let xp = self.bodies[p.parent].x_m;
                    &par.z + &par.pitch * (p.x_m - xp) - &pitch * (p.x_m - b.x_m)
                }
                (None, Some(z)) => z,
                (None, None) => unreachable!("a body without a pivot has its own bounce"),
            };
            rows.push(Rows { z, pitch, roll });
        }
        let mut m = DMatrix::zeros(n, n);
        let mut g = DVector::zeros(n);
        for (b, r) in self.bodies.iter().zip(&rows) {
            m += &r.z * r.z.transpose() * b.mass_kg
                + &r.pitch * r.pitch.transpose() * b.pitch_inertia_kg_m2
                + &r.roll * r.roll.transpose() * b.roll_inertia_kg_m2;
            g -= &r.z * (b.mass_kg * self.gravity_m_s2);
        }
        let (mut k, mut c) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
        let mut contacts = Vec::new();
        let x_front = self.axles.iter().map(|a| a.x_m).fold(f64::NEG_INFINITY, f64::max);
        for (i, a) in self.axles.iter().enumerate() {
            let (az, aroll) = (unit(next), unit(next + 1));
            next += 2;
            m += &az * az.transpose() * a.mass_kg + &aroll * aroll.transpose() * a.roll_inertia_kg_m2;
            g -= &az * (a.mass_kg * self.gravity_m_s2);
            let body = &rows[a.body];
            let xb = self.bodies[a.body].x_m;
            for s in [1.0, -1.0] {
                let y = s * a.half_track_m;
                let wheel = &az + &aroll * y;
                let delta = &body.z + &body.pitch * (a.x_m - xb) + &body.roll * y - &wheel;
                k += &delta * delta.transpose() * a.suspension_stiffness_n_per_m;
                c += &delta * delta.transpose() * a.suspension_damping_ns_per_m;
                contacts.push(Contact {
                    x_m: a.x_m - x_front,
                    y_m: y,
                    kind: ContactKind::Tyre { k: a.tyre_stiffness_n_per_m, c: a.tyre_damping_ns_per_m, a: wheel },
                    axle: i + 1,
                });
            }
        }
        VehicleModel { mass: m, stiffness: k, damping: c, gravity: g, contacts }
    }
}

/// The HS20-44 truck of the paper's Table 2 with the geometry of docs/PARAMETERS.md (L1..L6, B):
/// tractor CG at x = 0, front axle at +L1, drive axle at -L2, fifth wheel at -L5, trailer CG at
/// -(L5 + L6), rear axle L4 behind the trailer CG. Used by tests; the configuration builds the
/// same truck from `[vehicle]`.
#[cfg(any(test, feature = "fixtures"))]
pub fn hs20() -> TruckSpec {
    let (l1, l2, l4, l5, l6, b) = (1.698, 2.569, 2.283, 2.215, 2.338, 1.1);
    let axle = |name: &str, body, x_m, mass_kg: f64, ks, cs, kt| Axle {
        name: name.into(),
        body,
        x_m,
        mass_kg,
        roll_inertia_kg_m2: mass_kg * b * b / 3.0,
        half_track_m: b,
        suspension_stiffness_n_per_m: ks,
        suspension_damping_ns_per_m: cs,
        tyre_stiffness_n_per_m: kt,
        tyre_damping_ns_per_m: 2000.0,
    };
    TruckSpec {
        bodies: vec![
            Body { name: "tractor".into(), mass_kg: 2612.0, pitch_inertia_kg_m2: 2022.0, roll_inertia_kg_m2: 8544.0, x_m: 0.0, pivot: None },
            Body {
                name: "trailer".into(),
                mass_kg: 26113.0,
                pitch_inertia_kg_m2: 33153.0,
                roll_inertia_kg_m2: 181216.0,
                x_m: -(l5 + l6),
                pivot: Some(Pivot { parent: 0, x_m: -l5 }),
            },
        ],
        axles: vec![
            axle("front", 0, l1, 490.0, 242604.0, 2190.0, 875082.0),
            axle("drive", 0, -l2, 808.0, 1903172.0, 7882.0, 3503307.0),
            axle("rear", 1, -(l5 + l6 + l4), 653.0, 1969034.0, 7182.0, 3507429.0),
        ],
        gravity_m_s2: 9.81,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hs20_has_11_dofs_and_symmetric_matrices() {
        let v = hs20().model();
        assert_eq!(v.dofs(), 11);
        assert!((&v.mass - v.mass.transpose()).norm() < 1e-9);
        assert!((&v.stiffness - v.stiffness.transpose()).norm() < 1e-6);
        assert!(v.mass.clone().cholesky().is_some());
        assert_eq!(v.contacts.len(), 6);
        assert!((v.length_m() - 2.0 * 4.267).abs() < 2e-3, "axle spacings 14 ft: {}", v.length_m());
    }

    #[test]
    fn static_axle_loads_follow_the_geometry_and_sum_to_the_weight() {
        let spec = hs20();
        let v = spec.model();
        let (_, p) = v.equilibrium(&[0.0; 6]);
        let axle: Vec<f64> = (0..3).map(|i| p[2 * i] + p[2 * i + 1]).collect();
        let g = 9.81;
        let mass: f64 = spec.bodies.iter().map(|b| b.mass_kg).sum::<f64>() + spec.axles.iter().map(|a| a.mass_kg).sum::<f64>();
        assert!((axle.iter().sum::<f64>() - mass * g).abs() < 1e-6 * mass * g);
        // Hand statics: the trailer hangs between the fifth wheel and the rear axle; the tractor
        // carries its own weight and the fifth-wheel load between its two axles.
        let (l1, l2, l4, l5, l6) = (1.698, 2.569, 2.283, 2.215, 2.338);
        let w2 = 26113.0 * g;
        let pivot = w2 * l4 / (l4 + l6);
        let rear = w2 - pivot + 653.0 * g;
        let w1 = 2612.0 * g;
        let front = (w1 * l2 + pivot * (l2 - l5)) / (l1 + l2) + 490.0 * g;
        let drive = w1 + pivot - (front - 490.0 * g) + 808.0 * g;
        for (got, want) in axle.iter().zip([front, drive, rear]) {
            assert!((got - want).abs() < 1e-6 * want, "{got} vs {want}");
        }
        // docs/PARAMETERS.md: about 30.7 / 134.2 / 136.0 kN.
        assert!((axle[0] / 1e3 - 30.7).abs() < 0.1 && (axle[1] / 1e3 - 134.2).abs() < 0.1 && (axle[2] / 1e3 - 136.0).abs() < 0.1, "{axle:?}");
        // Left and right tyres share each axle load equally.
        for i in 0..3 {
            assert!((p[2 * i] - p[2 * i + 1]).abs() < 1e-6 * p[2 * i]);
        }
    }

    #[test]
    fn rigid_lift_stores_no_suspension_energy_and_frequencies_are_plausible() {
        let v = hs20().model();
        // Lift everything by 1 m: bodies' bounce and axles' bounce (the trailer follows).
        let mut q = DVector::zeros(11);
        q[0] = 1.0; // tractor Z
        for i in [5, 7, 9] {
            q[i] = 1.0;
        }
        assert!((&v.stiffness * &q).norm() < 1e-6);
        let f = v.natural_frequencies_hz();
        assert_eq!(f.len(), 11);
        assert!(f[0] > 0.5 && f[0] < 5.0, "body modes: {f:?}");
        // Front axle hop: about sqrt(2 (k_s + k_t) / m_a) / 2 pi = 10.75 Hz.
        let hop = (2.0f64 * (242604.0 + 875082.0) / 490.0).sqrt() / (2.0 * std::f64::consts::PI);
        assert!(f.iter().any(|x| (x / hop - 1.0).abs() < 0.05), "no mode near {hop}: {f:?}");
    }
}
