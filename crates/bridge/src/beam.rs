//! 3D Euler-Bernoulli beam element, with rotation into place and a rigid offset to the nodes
//! it hangs from.
//!
//! Local DOFs per node, x along the beam: (u, v, w, theta_x, theta_y, theta_z). Bending in the
//! x-z plane uses (w, theta_y) with theta_y = -dw/dx; in the x-y plane (v, theta_z) with
//! theta_z = dv/dx. Consistent mass (translations and torsional inertia rho I_p).
//!
//! A girder's centroid lies a distance e below the deck node it is tied to. A rigid link
//! gives the beam node's motion from the deck node's: u_b = u_d + theta x r with r = (0, 0, -e),
//! i.e. u_bx = u_dx - e theta_y, u_by = u_dy + e theta_x, rotations equal.
//! Element matrices in deck DOFs are then (R T)^T K_local (R T).
//!
//! ## Reference
//! Przemieniecki, Theory of Matrix Structural Analysis (1968), ch. 5 and 11.

use nalgebra::{Matrix3, SMatrix, Vector3};

pub type M12 = SMatrix<f64, 12, 12>;

/// Section and material of a beam.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamSection {
    pub e_pa: f64,
    pub g_pa: f64,
    pub density_kg_m3: f64,
    pub area_m2: f64,
    /// Second moment resisting bending in the local x-z plane (vertical for a girder).
    pub iy_m4: f64,
    /// Second moment resisting bending in the local x-y plane (lateral for a girder).
    pub iz_m4: f64,
    /// Saint-Venant torsion constant.
    pub j_m4: f64,
}

/// Local stiffness and consistent mass of a beam of length `l`.
#[allow(non_snake_case)]
pub fn local_matrices(s: &BeamSection, l: f64) -> (M12, M12) {
    let mut K = M12::zeros();
    let mut M = M12::zeros();
    let put = |m: &mut M12, idx: &[usize], vals: &[f64], n: usize, scale: f64| {
        for i in 0..n {
            for j in 0..n {
                m[(idx[i], idx[j])] += scale * vals[i * n + j];
            }
        }
    };
    let bar = [1.0, -1.0, -1.0, 1.0];
    put(&mut K, &[0, 6], &bar, 2, s.e_pa * s.area_m2 / l);
    put(&mut K, &[3, 9], &bar, 2, s.g_pa * s.j_m4 / l);
    let mass2 = [2.0, 1.0, 1.0, 2.0];
    put(&mut M, &[0, 6], &mass2, 2, s.density_kg_m3 * s.area_m2 * l / 6.0);
    put(&mut M, &[3, 9], &mass2, 2, s.density_kg_m3 * (s.iy_m4 + s.iz_m4) * l / 6.0);
    // Bending: the x-y plane with theta_z = dv/dx uses +l, the x-z plane with theta_y = -dw/dx
    // is the same matrix with l -> -l.
    for (idx, ei, sl) in [([1, 5, 7, 11], s.e_pa * s.iz_m4, l), ([2, 4, 8, 10], s.e_pa * s.iy_m4, -l)] {
        let k = [
            12.0,
            6.0 * sl,
            -12.0,
            6.0 * sl,
            6.0 * sl,
            4.0 * l * l,
            -6.0 * sl,
            2.0 * l * l,
            -12.0,
            -6.0 * sl,
            12.0,
            -6.0 * sl,
            6.0 * sl,
            2.0 * l * l,
            -6.0 * sl,
            4.0 * l * l,
        ];
        put(&mut K, &idx, &k, 4, ei / l.powi(3));
        let m = [
            156.0,
            22.0 * sl,
            54.0,
            -13.0 * sl,
            22.0 * sl,
            4.0 * l * l,
            13.0 * sl,
            -3.0 * l * l,
            54.0,
            13.0 * sl,
            156.0,
            -22.0 * sl,
            -13.0 * sl,
            -3.0 * l * l,
            -22.0 * sl,
            4.0 * l * l,
        ];
        put(&mut M, &idx, &m, 4, s.density_kg_m3 * s.area_m2 * l / 420.0);
    }
    (K, M)
}

/// Maps the 12 deck-node DOFs (global axes) to the beam's local DOFs: direction `axis`
/// (unit, global), local z along global z where possible, and the beam's centroid a distance
/// `offset_m` below each deck node.
pub fn placement(axis: Vector3<f64>, offset_m: f64) -> M12 {
    let ex = axis.normalize();
    let up = if ex.z.abs() < 0.9 { Vector3::z() } else { Vector3::x() };
    let ey = up.cross(&ex).normalize();
    let ez = ex.cross(&ey);
    let r = Matrix3::from_rows(&[ex.transpose(), ey.transpose(), ez.transpose()]);
    // Rigid link, global axes: u_b = u_d + theta x (0, 0, -e).
    let mut link = SMatrix::<f64, 6, 6>::identity();
    link[(0, 4)] = -offset_m;
    link[(1, 3)] = offset_m;
    let mut rot6 = SMatrix::<f64, 6, 6>::zeros();
    rot6.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
    rot6.fixed_view_mut::<3, 3>(3, 3).copy_from(&r);
    let node = rot6 * link;
    let mut t = M12::zeros();
    t.fixed_view_mut::<6, 6>(0, 0).copy_from(&node);
    t.fixed_view_mut::<6, 6>(6, 6).copy_from(&node);
    t
}

/// Stiffness and mass in deck DOFs: T^T K T, T^T M T.
#[allow(non_snake_case)]
pub fn placed_matrices(s: &BeamSection, l: f64, axis: Vector3<f64>, offset_m: f64) -> (M12, M12) {
    let (K, M) = local_matrices(s, l);
    let t = placement(axis, offset_m);
    (t.transpose() * K * t, t.transpose() * M * t)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn section() -> BeamSection {
        BeamSection { e_pa: 30e9, g_pa: 12.5e9, density_kg_m3: 2400.0, area_m2: 0.238, iy_m4: 0.02122, iz_m4: 0.005, j_m4: 0.003 }
    }

    #[test]
    fn cantilever_tip_deflection_is_pl3_over_3ei() {
        // One element, node 1 fixed: the 6 DOFs of node 2 under a vertical tip load.
        let s = section();
        let l = 3.0;
        let (k, _) = local_matrices(&s, l);
        let k22 = k.fixed_view::<6, 6>(6, 6).into_owned();
        let f = nalgebra::Vector6::new(0.0, 0.0, -1000.0, 0.0, 0.0, 0.0);
        let u = k22.try_inverse().unwrap() * f;
        let want = -1000.0 * l.powi(3) / (3.0 * s.e_pa * s.iy_m4);
        assert!((u[2] / want - 1.0).abs() < 1e-12, "{} vs {want}", u[2]);
        // theta_y = -dw/dx: a downward tip deflection gives a positive rotation.
        assert!((u[4] - 1000.0 * l * l / (2.0 * s.e_pa * s.iy_m4)).abs() < 1e-12 * u[4].abs().max(1.0));
    }

    #[test]
    fn rigid_motions_carry_no_energy_and_mass_is_conserved() {
        let s = section();
        let (k, m) = placed_matrices(&s, 2.0, Vector3::new(0.0, 1.0, 0.0), 0.8);
        assert!((k - k.transpose()).norm() < 1e-6 * k.norm());
        // Rigid translation in z and rigid rotation about x of the deck nodes (nodes at y = 0, 2).
        let mut tz = nalgebra::SVector::<f64, 12>::zeros();
        tz[2] = 1.0;
        tz[8] = 1.0;
        assert!((k * tz).norm() < 1e-6 * k.norm());
        let mut rx = nalgebra::SVector::<f64, 12>::zeros();
        rx[3] = 1.0;
        rx[9] = 1.0;
        rx[8] = 2.0; // w = theta_x * y at the second node (y = 2)
        assert!((k * rx).norm() < 1e-6 * k.norm(), "{}", (k * rx).norm());
        // Translational mass in each direction equals rho A L.
        for d in 0..3 {
            let mut t = nalgebra::SVector::<f64, 12>::zeros();
            t[d] = 1.0;
            t[6 + d] = 1.0;
            let mass = (t.transpose() * m * t)[0];
            assert!((mass / (2400.0 * 0.238 * 2.0) - 1.0).abs() < 1e-12, "direction {d}: {mass}");
        }
    }
}
