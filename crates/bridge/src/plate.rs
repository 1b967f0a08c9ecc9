//! Rectangular Kirchhoff plate element of Adini, Clough and Melosh (ACM), 12 DOFs.
//!
//! Nodal DOFs (w, theta_x, theta_y) with theta_x = dw/dy, theta_y = -dw/dx. The deflection is
//! the 12-term polynomial P(x, y) = [1, x, y, x^2, xy, y^2, x^3, x^2 y, x y^2, y^3, x^3 y, x y^3]
//! on the local rectangle [0, a] x [0, b]; shape functions N = P C^-1 with C the DOF values of
//! P at the corners (0,0), (a,0), (a,b), (0,b). Along any line y = const, w is cubic in x and
//! fixed by (w, dw/dx) at the element's ends, which is what lets the coupled solver interpolate
//! mode shapes along a wheel path exactly.
//!
//! K = int B^T D B dA with curvatures (w_xx, w_yy, 2 w_xy) and D = E t^3 / (12 (1 - nu^2))
//! [[1, nu, 0], [nu, 1, 0], [0, 0, (1 - nu)/2]]; M = int rho t N^T N dA (Gauss 4 x 4, exact).
//!
//! ## Reference
//! Adini & Clough (1961); Zienkiewicz & Taylor, The Finite Element Method, vol. 2, sec. 4.5.

use nalgebra::{SMatrix, SVector};

pub type M12 = SMatrix<f64, 12, 12>;
pub type V12 = SVector<f64, 12>;

/// Gauss-Legendre points and weights on [0, 1], 4 points.
pub const GAUSS4: [(f64, f64); 4] = [
    (0.069_431_844_202_973_71, 0.173_927_422_568_726_93),
    (0.330_009_478_207_571_87, 0.326_072_577_431_273_07),
    (0.669_990_521_792_428_1, 0.326_072_577_431_273_07),
    (0.930_568_155_797_026_3, 0.173_927_422_568_726_93),
];

fn p(x: f64, y: f64) -> [f64; 12] {
    [1.0, x, y, x * x, x * y, y * y, x * x * x, x * x * y, x * y * y, y * y * y, x * x * x * y, x * y * y * y]
}
fn px(x: f64, y: f64) -> [f64; 12] {
    [0.0, 1.0, 0.0, 2.0 * x, y, 0.0, 3.0 * x * x, 2.0 * x * y, y * y, 0.0, 3.0 * x * x * y, y * y * y]
}
fn py(x: f64, y: f64) -> [f64; 12] {
    [0.0, 0.0, 1.0, 0.0, x, 2.0 * y, 0.0, x * x, 2.0 * x * y, 3.0 * y * y, x * x * x, 3.0 * x * y * y]
}
fn pxx(x: f64, y: f64) -> [f64; 12] {
    [0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 6.0 * x, 2.0 * y, 0.0, 0.0, 6.0 * x * y, 0.0]
}
fn pyy(x: f64, y: f64) -> [f64; 12] {
    [0.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 2.0 * x, 6.0 * y, 0.0, 6.0 * x * y]
}
fn pxy(x: f64, y: f64) -> [f64; 12] {
    [0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 2.0 * x, 2.0 * y, 0.0, 3.0 * x * x, 3.0 * y * y]
}

/// The ACM element on an a x b rectangle: C^-1 and its element matrices.
#[derive(Debug, Clone)]
pub struct Acm {
    pub a: f64,
    pub b: f64,
    c_inv: M12,
}

impl Acm {
    pub fn new(a: f64, b: f64) -> Self {
        let mut c = M12::zeros();
        for (i, (x, y)) in [(0.0, 0.0), (a, 0.0), (a, b), (0.0, b)].into_iter().enumerate() {
            let (v, vy, vx) = (p(x, y), py(x, y), px(x, y));
            for k in 0..12 {
                c[(3 * i, k)] = v[k];
                c[(3 * i + 1, k)] = vy[k];
                c[(3 * i + 2, k)] = -vx[k];
            }
        }
        let c_inv = c.try_inverse().expect("the ACM interpolation matrix is regular for a, b > 0");
        Acm { a, b, c_inv }
    }

    fn row(&self, f: fn(f64, f64) -> [f64; 12], x: f64, y: f64) -> V12 {
        let v = SMatrix::<f64, 1, 12>::from_row_slice(&f(x, y)) * self.c_inv;
        v.transpose()
    }

    /// Shape functions at local (x, y): w = N . d.
    pub fn n(&self, x: f64, y: f64) -> V12 {
        self.row(p, x, y)
    }

    /// d/dx of the shape functions: dw/dx = N_x . d.
    pub fn n_x(&self, x: f64, y: f64) -> V12 {
        self.row(px, x, y)
    }

    /// Bending stiffness for flexural rigidity D = E t^3 / (12 (1 - nu^2)).
    #[allow(non_snake_case)]
    pub fn stiffness(&self, d: f64, nu: f64) -> M12 {
        let mut K = M12::zeros();
        let dm = SMatrix::<f64, 3, 3>::new(1.0, nu, 0.0, nu, 1.0, 0.0, 0.0, 0.0, (1.0 - nu) / 2.0) * d;
        for (gx, wx) in GAUSS4 {
            for (gy, wy) in GAUSS4 {
                let (x, y) = (gx * self.a, gy * self.b);
                let mut bm = SMatrix::<f64, 3, 12>::zeros();
                bm.set_row(0, &self.row(pxx, x, y).transpose());
                bm.set_row(1, &self.row(pyy, x, y).transpose());
                bm.set_row(2, &(self.row(pxy, x, y) * 2.0).transpose());
                K += bm.transpose() * dm * bm * (wx * wy * self.a * self.b);
            }
        }
        K
    }

    /// Consistent mass for mass per area `mu` (rho t).
    pub fn mass(&self, mu: f64) -> M12 {
        let mut m = M12::zeros();
        for (gx, wx) in GAUSS4 {
            for (gy, wy) in GAUSS4 {
                let n = self.n(gx * self.a, gy * self.b);
                m += n * n.transpose() * (mu * wx * wy * self.a * self.b);
            }
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shape_functions_interpolate_their_dofs() {
        let e = Acm::new(0.8, 0.5);
        for (i, (x, y)) in [(0.0, 0.0), (0.8, 0.0), (0.8, 0.5), (0.0, 0.5)].into_iter().enumerate() {
            let n = e.n(x, y);
            let nx = e.n_x(x, y);
            for k in 0..12 {
                assert!((n[k] - if k == 3 * i { 1.0 } else { 0.0 }).abs() < 1e-12);
                // theta_y = -dw/dx
                assert!((nx[k] - if k == 3 * i + 2 { -1.0 } else { 0.0 }).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn rigid_motions_are_free_and_mass_is_conserved() {
        let e = Acm::new(0.8, 0.5);
        let k = e.stiffness(1e7, 0.2);
        let mut tilt = V12::zeros(); // w = 0.3 x + 0.7 y
        for (i, (x, y)) in [(0.0, 0.0), (0.8, 0.0), (0.8, 0.5), (0.0, 0.5)].into_iter().enumerate() {
            tilt[3 * i] = 0.3 * x + 0.7 * y;
            tilt[3 * i + 1] = 0.7;
            tilt[3 * i + 2] = -0.3;
        }
        assert!((k * tilt).norm() < 1e-6);
        let mut up = V12::zeros();
        for i in 0..4 {
            up[3 * i] = 1.0;
        }
        let m = e.mass(480.0);
        assert!(((up.transpose() * m * up)[0] - 480.0 * 0.4).abs() < 1e-9);
    }

    #[test]
    fn constant_curvature_energy_is_exact() {
        // w = x^2 / 2: curvature w_xx = 1, energy = D/2 * area.
        let (a, b, d) = (0.8, 0.5, 2.0);
        let e = Acm::new(a, b);
        let mut v = V12::zeros();
        for (i, (x, _y)) in [(0.0, 0.0), (a, 0.0), (a, b), (0.0, b)].into_iter().enumerate() {
            v[3 * i] = x * x / 2.0;
            v[3 * i + 2] = -x;
        }
        let energy = 0.5 * (v.transpose() * e.stiffness(d, 0.3) * v)[0];
        assert!((energy - 0.5 * d * a * b).abs() < 1e-12, "{energy}");
    }
}
