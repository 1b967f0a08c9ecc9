//! The linear vehicle model every vehicle reduces to.

use nalgebra::{DMatrix, DVector};

/// How a contact acts on the surface under it.
#[derive(Debug, Clone, PartialEq)]
pub enum ContactKind {
    /// A tyre: spring k and damper c between the wheel point a . q and the surface.
    Tyre { k: f64, c: f64, a: DVector<f64> },
    /// A constant force (compression positive, i.e. downward on the surface).
    Force { p: f64 },
}

#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    /// Position behind the vehicle's front contact (<= 0), m.
    pub x_m: f64,
    /// Lateral offset from the vehicle's centre line (y up the bridge's width), m.
    pub y_m: f64,
    pub kind: ContactKind,
    /// Which axle (for reporting), from 1.
    pub axle: usize,
}

#[derive(Debug, Clone, PartialEq)]
pub struct VehicleModel {
    pub mass: DMatrix<f64>,
    pub stiffness: DMatrix<f64>,
    pub damping: DMatrix<f64>,
    /// Gravity forces F_G (generalised).
    pub gravity: DVector<f64>,
    pub contacts: Vec<Contact>,
}

impl VehicleModel {
    pub fn dofs(&self) -> usize {
        self.mass.nrows()
    }

    /// Total weight carried by the contacts on a flat rigid surface, N.
    pub fn weight(&self) -> f64 {
        self.equilibrium(&vec![0.0; self.contacts.len()]).1.iter().sum()
    }

    /// Stiffness with the tyres on a rigid surface: K + sum k_c a_c a_c^T.
    pub fn stiffness_on_ground(&self) -> DMatrix<f64> {
        let mut k = self.stiffness.clone();
        for c in &self.contacts {
            if let ContactKind::Tyre { k: kc, a, .. } = &c.kind {
                k += a * a.transpose() * *kc;
            }
        }
        k
    }

    /// Static equilibrium on a rigid surface whose height under contact c is `u[c]`:
    /// (K + sum k a a^T) q = F_G + sum k_c u_c a_c. Returns q and the contact forces P_c.
    pub fn equilibrium(&self, u: &[f64]) -> (DVector<f64>, Vec<f64>) {
        let mut rhs = self.gravity.clone();
        for (c, uc) in self.contacts.iter().zip(u) {
            if let ContactKind::Tyre { k, a, .. } = &c.kind {
                rhs += a * (*k * uc);
            }
        }
        let q = if self.dofs() == 0 {
            DVector::zeros(0)
        } else {
            self.stiffness_on_ground().cholesky().expect("a vehicle on its tyres is stable").solve(&rhs)
        };
        let p = self
            .contacts
            .iter()
            .zip(u)
            .map(|(c, uc)| match &c.kind {
                ContactKind::Tyre { k, a, .. } => k * (uc - a.dot(&q)),
                ContactKind::Force { p } => *p,
            })
            .collect();
        (q, p)
    }

    /// Undamped natural frequencies on a rigid surface, Hz, ascending.
    pub fn natural_frequencies_hz(&self) -> Vec<f64> {
        if self.dofs() == 0 {
            return Vec::new();
        }
        // M^-1/2 K M^-1/2 via Cholesky of M: L^-1 K L^-T.
        let l = self.mass.clone().cholesky().expect("mass matrix is positive definite").l();
        let li = l.clone().try_inverse().expect("regular");
        let a = &li * self.stiffness_on_ground() * li.transpose();
        let mut f: Vec<f64> = a.symmetric_eigen().eigenvalues.iter().map(|w2| w2.max(0.0).sqrt() / (2.0 * std::f64::consts::PI)).collect();
        f.sort_by(f64::total_cmp);
        f
    }

    /// The fastest decay rate its dampers impose on a rigid surface, 1/s: the largest eigenvalue
    /// of M^-1 (C + sum c_c a_c a_c^T), the real eigenvalue an overdamped mode tends to. An
    /// explicit integrator's step must resolve it as it resolves the frequencies.
    pub fn damping_rate_max_per_s(&self) -> f64 {
        if self.dofs() == 0 {
            return 0.0;
        }
        let mut c = self.damping.clone();
        for ct in &self.contacts {
            if let ContactKind::Tyre { c: cc, a, .. } = &ct.kind {
                c += a * a.transpose() * *cc;
            }
        }
        let l = self.mass.clone().cholesky().expect("mass matrix is positive definite").l();
        let li = l.clone().try_inverse().expect("regular");
        (&li * c * li.transpose()).symmetric_eigen().eigenvalues.iter().fold(0.0, |a: f64, r| a.max(*r))
    }

    /// Front-to-rear contact length, m.
    pub fn length_m(&self) -> f64 {
        -self.contacts.iter().map(|c| c.x_m).fold(0.0, f64::min)
    }
}
