//! Rectangular membrane element with Wilson's incompatible modes (QM6) and a drilling penalty.
//!
//! Nodal DOFs (u, v, theta_z). In-plane displacements are bilinear plus the internal modes
//! (1 - xi^2), (1 - eta^2) for u and v, condensed out (K = Kcc - Kci Kii^-1 Kic), which makes the
//! element exact for in-plane bending of a rectangle. theta_z has no membrane stiffness of its
//! own; a penalty ties it to the element's in-plane rotation omega = (v_x - u_y)/2 at the centre,
//! energy (k_d / 8) sum_i (theta_z,i - omega)^2 with k_d = alpha G t A, which carries no energy for
//! a rigid in-plane rotation. alpha (`modes.drilling_factor`) is a numerical choice, not
//! physics; results are insensitive to it over decades (tested in the bridge model).
//!
//! ## Reference
//! Wilson, Taylor, Doherty & Ghaboussi (1973); Cook et al., Concepts and Applications of FEA,
//! sec. 6.7.

use nalgebra::{SMatrix, SVector};

pub type M12 = SMatrix<f64, 12, 12>;

const XI: [f64; 4] = [-1.0, 1.0, 1.0, -1.0];
const ETA: [f64; 4] = [-1.0, -1.0, 1.0, 1.0];
const G2: [f64; 2] = [-0.577_350_269_189_625_8, 0.577_350_269_189_625_8];

/// Membrane stiffness (with drilling penalty) and consistent mass of an a x b rectangle, in
/// the DOF order (u, v, theta_z) per node, nodes (0,0), (a,0), (a,b), (0,b).
pub fn matrices(a: f64, b: f64, e: f64, nu: f64, t: f64, rho: f64, alpha: f64) -> (M12, M12) {
    let d = SMatrix::<f64, 3, 3>::new(1.0, nu, 0.0, nu, 1.0, 0.0, 0.0, 0.0, (1.0 - nu) / 2.0) * (e * t / (1.0 - nu * nu));
    // 8 compatible (u1, v1, ..., u4, v4) + 4 incompatible (a1u, a2u, a1v, a2v).
    let mut k = SMatrix::<f64, 12, 12>::zeros();
    let jac = a * b / 4.0;
    for xi in G2 {
        for eta in G2 {
            let mut bm = SMatrix::<f64, 3, 12>::zeros();
            for i in 0..4 {
                let nx = XI[i] * (1.0 + eta * ETA[i]) / 4.0 * (2.0 / a);
                let ny = ETA[i] * (1.0 + xi * XI[i]) / 4.0 * (2.0 / b);
                bm[(0, 2 * i)] = nx;
                bm[(1, 2 * i + 1)] = ny;
                bm[(2, 2 * i)] = ny;
                bm[(2, 2 * i + 1)] = nx;
            }
            let (p1x, p2y) = (-2.0 * xi * (2.0 / a), -2.0 * eta * (2.0 / b));
            bm[(0, 8)] = p1x;
            bm[(2, 9)] = p2y;
            bm[(1, 11)] = p2y;
            bm[(2, 10)] = p1x;
            k += bm.transpose() * d * bm * jac;
        }
    }
    let kcc = k.fixed_view::<8, 8>(0, 0).into_owned();
    let kci = k.fixed_view::<8, 4>(0, 8).into_owned();
    let kii = k.fixed_view::<4, 4>(8, 8).into_owned();
    let k8 = kcc - kci * kii.try_inverse().expect("internal modes are regular") * kci.transpose();

    let mut km = M12::zeros();
    let mut mm = M12::zeros();
    let map = |i: usize, c: usize| 3 * i + c; // (u, v) of node i -> element DOF
    for i in 0..4 {
        for j in 0..4 {
            for (ci, cj) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
                km[(map(i, ci), map(j, cj))] = k8[(2 * i + ci, 2 * j + cj)];
            }
            // Consistent bilinear mass: rho t a b / 36 * (1 + [xi]) (1 + [eta]) pattern.
            let f = (if XI[i] == XI[j] { 2.0 } else { 1.0 }) * (if ETA[i] == ETA[j] { 2.0 } else { 1.0 });
            let mij = rho * t * a * b / 36.0 * f;
            mm[(map(i, 0), map(j, 0))] = mij;
            mm[(map(i, 1), map(j, 1))] = mij;
        }
    }
    // Drilling penalty: g_i = theta_z,i - omega_c, omega_c = (v_x - u_y)/2 at the centre.
    let g_mod = e / (2.0 * (1.0 + nu));
    let kd = alpha * g_mod * t * a * b;
    let mut omega = SVector::<f64, 12>::zeros();
    for i in 0..4 {
        omega[map(i, 1)] += 0.5 * XI[i] / (2.0 * a);
        omega[map(i, 0)] -= 0.5 * ETA[i] / (2.0 * b);
    }
    for i in 0..4 {
        let mut g = -omega;
        g[map(i, 2)] += 1.0;
        km += g * g.transpose() * (kd / 4.0);
    }
    (km, mm)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nodes(a: f64, b: f64) -> [(f64, f64); 4] {
        [(0.0, 0.0), (a, 0.0), (a, b), (0.0, b)]
    }

    #[test]
    fn rigid_in_plane_motions_are_free() {
        let (a, b) = (0.8, 0.5);
        let (k, _) = matrices(a, b, 25e9, 0.2, 0.2, 2400.0, 1e-3);
        let mut rot = SVector::<f64, 12>::zeros();
        for (i, (x, y)) in nodes(a, b).into_iter().enumerate() {
            rot[3 * i] = -y;
            rot[3 * i + 1] = x;
            rot[3 * i + 2] = 1.0;
        }
        assert!((k * rot).norm() < 1e-6 * k.norm());
        let mut tx = SVector::<f64, 12>::zeros();
        for i in 0..4 {
            tx[3 * i] = 1.0;
        }
        assert!((k * tx).norm() < 1e-6 * k.norm());
    }

    #[test]
    fn uniform_stretch_energy_is_exact() {
        // u = eps x: energy = 1/2 E t / (1 - nu^2) eps^2 a b.
        let (a, b, e, nu, t) = (0.8, 0.5, 25e9, 0.2, 0.2);
        let (k, m) = matrices(a, b, e, nu, t, 2400.0, 1e-3);
        let mut u = SVector::<f64, 12>::zeros();
        for (i, (x, _)) in nodes(a, b).into_iter().enumerate() {
            u[3 * i] = 1e-4 * x;
        }
        let energy = 0.5 * (u.transpose() * k * u)[0];
        let want = 0.5 * e * t / (1.0 - nu * nu) * 1e-8 * a * b;
        assert!((energy / want - 1.0).abs() < 1e-10, "{energy} vs {want}");
        let mut ones = SVector::<f64, 12>::zeros();
        for i in 0..4 {
            ones[3 * i + 1] = 1.0;
        }
        assert!(((ones.transpose() * m * ones)[0] - 2400.0 * t * a * b).abs() < 1e-9);
    }
}
