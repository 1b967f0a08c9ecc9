//! A field on the deck (a mode shape or a static influence field) as nodal (w, theta_x,
//! theta_y) on the structured grid, read back anywhere through the ACM shape functions.
//!
//! Along a line y = const the ACM deflection is cubic in x within each element, so the
//! values (w, dw/dx) at the grid's x-nodes on that line define it exactly by cubic Hermite
//! interpolation: that is what [`LineField`] stores for the coupled solver.

use super::model::{plate_dofs, Mesh};
use super::plate::Acm;

/// Nodal values of one field, node-major as in the mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct DeckField {
    pub w: Vec<f64>,
    pub theta_x: Vec<f64>,
    pub theta_y: Vec<f64>,
}

impl DeckField {
    /// The plate DOFs of a full DOF vector.
    pub fn from_dofs(mesh: &Mesh, u: &[f64]) -> Self {
        let n = mesh.nodes();
        DeckField {
            w: (0..n).map(|i| u[6 * i + 2]).collect(),
            theta_x: (0..n).map(|i| u[6 * i + 3]).collect(),
            theta_y: (0..n).map(|i| u[6 * i + 4]).collect(),
        }
    }

    fn element_dofs(&self, mesh: &Mesh, ix: usize, iy: usize) -> [f64; 12] {
        let d = plate_dofs(mesh, ix, iy);
        std::array::from_fn(|k| {
            let node = d[k] / 6;
            match d[k] % 6 {
                2 => self.w[node],
                3 => self.theta_x[node],
                _ => self.theta_y[node],
            }
        })
    }

    /// (w, dw/dx) at deck point (x, y); None off the deck.
    pub fn at(&self, mesh: &Mesh, x: f64, y: f64) -> Option<(f64, f64)> {
        let (ix, iy, lx, ly) = mesh.locate(x, y)?;
        let acm = Acm::new(mesh.xs[ix + 1] - mesh.xs[ix], mesh.ys[iy + 1] - mesh.ys[iy]);
        let (n, nx) = (acm.n(lx, ly), acm.n_x(lx, ly));
        let d = self.element_dofs(mesh, ix, iy);
        Some(((0..12).map(|k| n[k] * d[k]).sum(), (0..12).map(|k| nx[k] * d[k]).sum()))
    }

    /// The field along the line y = const: w at every x-node, and dw/dx at both ends of every
    /// element (the ACM element is conforming in w but not in its normal slope, so the slope
    /// jumps at element boundaries).
    pub fn along(&self, mesh: &Mesh, y: f64) -> Option<LineField> {
        let (_, iy, _, ly) = mesh.locate(mesh.xs[0], y)?;
        let b = mesh.ys[iy + 1] - mesh.ys[iy];
        let ne = mesh.xs.len() - 1;
        let (mut w, mut wx0, mut wx1) = (Vec::with_capacity(ne + 1), Vec::with_capacity(ne), Vec::with_capacity(ne));
        for ix in 0..ne {
            let a = mesh.xs[ix + 1] - mesh.xs[ix];
            let acm = Acm::new(a, b);
            let d = self.element_dofs(mesh, ix, iy);
            let dot = |n: super::plate::V12| (0..12).map(|k| n[k] * d[k]).sum::<f64>();
            if ix == 0 {
                w.push(dot(acm.n(0.0, ly)));
            }
            w.push(dot(acm.n(a, ly)));
            wx0.push(dot(acm.n_x(0.0, ly)));
            wx1.push(dot(acm.n_x(a, ly)));
        }
        Some(LineField { x0: mesh.xs[0], dx: mesh.xs[1] - mesh.xs[0], w, wx_start: wx0, wx_end: wx1 })
    }
}

/// A field along a line over equal elements: w at the nodes, dw/dx at each element's ends;
/// exact cubic Hermite in between.
#[derive(Debug, Clone, PartialEq)]
pub struct LineField {
    pub x0: f64,
    pub dx: f64,
    pub w: Vec<f64>,
    pub wx_start: Vec<f64>,
    pub wx_end: Vec<f64>,
}

/// Cubic Hermite basis on one interval of length h at s in [0, 1]: the weights of
/// (w_i, w'_i, w_i+1, w'_i+1) for the value and for the x-derivative.
#[inline]
pub fn hermite(s: f64, h: f64) -> ([f64; 4], [f64; 4]) {
    let (s2, s3) = (s * s, s * s * s);
    let v = [2.0 * s3 - 3.0 * s2 + 1.0, (s3 - 2.0 * s2 + s) * h, -2.0 * s3 + 3.0 * s2, (s3 - s2) * h];
    let d = [(6.0 * s2 - 6.0 * s) / h, 3.0 * s2 - 4.0 * s + 1.0, (-6.0 * s2 + 6.0 * s) / h, 3.0 * s2 - 2.0 * s];
    (v, d)
}

impl LineField {
    /// The element and local coordinate of x; None off the line's extent.
    #[inline]
    pub fn locate(&self, x: f64) -> Option<(usize, f64)> {
        let n = self.wx_start.len();
        let t = (x - self.x0) / self.dx;
        if !(0.0..=n as f64).contains(&t) {
            return None;
        }
        let i = (t.floor() as usize).min(n - 1);
        Some((i, t - i as f64))
    }

    /// The four Hermite values (w_i, w'_i, w_i+1, w'_i+1) of element i.
    #[inline]
    pub fn element(&self, i: usize) -> [f64; 4] {
        [self.w[i], self.wx_start[i], self.w[i + 1], self.wx_end[i]]
    }

    /// (w, dw/dx) at x; zero off the line.
    pub fn at(&self, x: f64) -> (f64, f64) {
        let Some((i, s)) = self.locate(x) else { return (0.0, 0.0) };
        let (v, d) = hermite(s, self.dx);
        let e = self.element(i);
        (v.iter().zip(&e).map(|(a, b)| a * b).sum(), d.iter().zip(&e).map(|(a, b)| a * b).sum())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::bridge_1;

    #[test]
    fn a_line_field_reproduces_the_deck_field_exactly() {
        let model = bridge_1(1.2).build().unwrap();
        let mesh = &model.mesh;
        // Any smooth DOF vector: a static deflection under two loads.
        let mut f = model.point_load(3.1, 0.4, -1e5).unwrap();
        let g = model.point_load(6.0, -2.0, -5e4).unwrap();
        f.iter_mut().zip(&g).for_each(|(a, b)| *a += b);
        model.K.cholesky().unwrap().solve(&mut f);
        let field = DeckField::from_dofs(mesh, &f);
        for y in [-2.93, -0.73, 0.73, 2.93] {
            let line = field.along(mesh, y).unwrap();
            for k in 0..50 {
                let x = 9.14 * k as f64 / 49.0;
                let (a, b) = line.at(x);
                let (c, d) = field.at(mesh, x, y).unwrap();
                assert!((a - c).abs() < 1e-12 * c.abs().max(1e-9), "w at ({x}, {y}): {a} vs {c}");
                assert!((b - d).abs() < 1e-9 * d.abs().max(1e-6), "dw/dx at ({x}, {y}): {b} vs {d}");
            }
        }
    }
}
