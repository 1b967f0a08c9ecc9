//! Verification vehicles: constant moving forces, and a single sprung mass.

use nalgebra::{DMatrix, DVector};

use super::model::{Contact, ContactKind, VehicleModel};

/// A train of constant forces (N, compression positive) at positions behind the front one.
pub fn moving_forces(forces: &[(f64, f64)]) -> VehicleModel {
    VehicleModel {
        mass: DMatrix::zeros(0, 0),
        stiffness: DMatrix::zeros(0, 0),
        damping: DMatrix::zeros(0, 0),
        gravity: DVector::zeros(0),
        contacts: forces.iter().enumerate().map(|(i, &(x, p))| Contact { x_m: x, y_m: 0.0, kind: ContactKind::Force { p }, axle: i + 1 }).collect(),
    }
}

/// A mass on a spring and damper whose lower end rides on the surface (a massless wheel):
/// one DOF, the mass's displacement z; P = k (u - z) + c (u' - z') on the surface.
pub fn sprung_mass(mass_kg: f64, stiffness_n_per_m: f64, damping_ns_per_m: f64, gravity_m_s2: f64) -> VehicleModel {
    VehicleModel {
        mass: DMatrix::from_element(1, 1, mass_kg),
        stiffness: DMatrix::zeros(1, 1),
        damping: DMatrix::zeros(1, 1),
        gravity: DVector::from_element(1, -mass_kg * gravity_m_s2),
        contacts: vec![Contact {
            x_m: 0.0,
            y_m: 0.0,
            kind: ContactKind::Tyre { k: stiffness_n_per_m, c: damping_ns_per_m, a: DVector::from_element(1, 1.0) },
            axle: 1,
        }],
    }
}
