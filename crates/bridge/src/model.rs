//! The slab-on-girder bridge model: mesh, assembly, supports and loads.
//!
//! Global axes: x along the span (0 at the pinned end, L at the roller end), y across
//! (girder 1 at the most negative y), z up. The deck is a grid of flat shell elements at its
//! mid-plane: ACM plate bending (w, theta_x, theta_y) plus QM6 membrane with drilling
//! (u, v, theta_z), 6 DOFs per node. Girders are beams along the girder lines at their own
//! centroids, a distance e = t/2 + (depth - yb) below the deck nodes, tied by rigid offsets, so
//! composite action and lateral load distribution come out of the model. Diaphragms are beams
//! across the girders at the ends and at the intermediate positions (mid-span, or third
//! points), their tops at the deck soffit. Barriers are line masses on the deck edges.
//!
//! Supports at the bottom of each girder end, as stiff penalty springs on the bottom point's
//! motion u_bottom = u + theta x (0, 0, -h), h = t/2 + depth: vertical and transverse at both
//! ends, longitudinal at x = 0 only (docs/PARAMETERS.md: restraining sideways at one end only lets a
//! spurious sway mode appear; longitudinally at both ends adds arching).

use nalgebra::Vector3;
use thiserror::Error;

use super::beam::{self, BeamSection};
pub use super::grid::{Layout, Mesh};
use super::membrane;
use super::plate::Acm;
use super::section::{rectangle, GirderSection};
use super::sparse::{Assembler, SymMatrix};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Material {
    pub e_pa: f64,
    pub poisson: f64,
    pub density_kg_m3: f64,
}

impl Material {
    pub fn g_pa(&self) -> f64 {
        self.e_pa / (2.0 * (1.0 + self.poisson))
    }
}

/// Everything that defines one bridge model, SI units, validated by the configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct BridgeSpec {
    pub span_m: f64,
    pub girders: usize,
    pub girder_spacing_m: f64,
    pub deck_width_m: f64,
    pub deck_thickness_m: f64,
    pub girder: GirderSection,
    pub girder_material: Material,
    pub deck_material: Material,
    pub diaphragm_thickness_m: f64,
    /// Depth of a diaphragm (girder depth less a clearance).
    pub diaphragm_depth_m: f64,
    pub intermediate_diaphragms: usize,
    pub barrier_mass_kg_per_m: f64,
    /// Target element length along the span (rounded so diaphragms and mid-span fall on nodes).
    pub element_length_m: f64,
    /// Largest element width across the deck.
    pub element_width_m: f64,
    /// Support springs = this factor times the largest diagonal entry of K.
    pub support_penalty: f64,
    pub drilling_factor: f64,
    /// Supports present (false only for rigid-body checks).
    pub supported: bool,
}

#[derive(Debug, Error, PartialEq)]
pub enum ModelError {
    #[error("{key} = {value}: {allowed}")]
    Invalid { key: &'static str, value: String, allowed: String },
}

fn invalid(key: &'static str, value: impl std::fmt::Display, allowed: &str) -> ModelError {
    ModelError::Invalid { key, value: value.to_string(), allowed: allowed.to_string() }
}

/// The twelve plate DOFs (w, theta_x, theta_y at four corners) of deck element (ix, iy).
pub fn plate_dofs(mesh: &Mesh, ix: usize, iy: usize) -> [usize; 12] {
    let corners = [mesh.node(ix, iy), mesh.node(ix + 1, iy), mesh.node(ix + 1, iy + 1), mesh.node(ix, iy + 1)];
    let mut d = [0; 12];
    for (i, n) in corners.iter().enumerate() {
        d[3 * i] = 6 * n + 2;
        d[3 * i + 1] = 6 * n + 3;
        d[3 * i + 2] = 6 * n + 4;
    }
    d
}

#[allow(non_snake_case)]
pub struct Model {
    pub spec: BridgeSpec,
    pub mesh: Mesh,
    pub K: SymMatrix,
    pub M: SymMatrix,
    /// Support springs: (direction 0/1/2 = x/y/z, stiffness, the bottom point's displacement
    /// as a combination of DOFs). Their forces are the support reactions.
    pub supports: Vec<Support>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Support {
    pub girder: usize,
    pub at_x_m: f64,
    pub direction: usize,
    pub stiffness: f64,
    pub row: Vec<(usize, f64)>,
}

impl BridgeSpec {
    pub fn girder_y(&self) -> Vec<f64> {
        self.layout().girder_y()
    }

    /// Girder centroid below the deck mid-plane.
    pub fn girder_offset_m(&self) -> f64 {
        self.deck_thickness_m / 2.0 + self.girder.depth_m - self.girder.yb_m
    }

    pub fn check(&self) -> Result<(), ModelError> {
        let pos =
            |key: &'static str, v: f64| if v.is_finite() && v > 0.0 { Ok(()) } else { Err(invalid(key, v, "must be a positive finite number")) };
        pos("span_m", self.span_m)?;
        pos("deck_thickness_m", self.deck_thickness_m)?;
        pos("deck_width_m", self.deck_width_m)?;
        pos("element_length_m", self.element_length_m)?;
        pos("element_width_m", self.element_width_m)?;
        if self.girders == 0 {
            return Err(invalid("girders", 0, "must be at least 1"));
        }
        if self.girders > 1 {
            pos("girder_spacing_m", self.girder_spacing_m)?;
        }
        let extent = (self.girders as f64 - 1.0) * self.girder_spacing_m;
        if extent >= self.deck_width_m {
            return Err(invalid("deck_width_m", self.deck_width_m, &format!("must exceed the girders' extent (girders - 1) x spacing = {extent} m")));
        }
        if self.intermediate_diaphragms > 0 && (self.span_m / (self.intermediate_diaphragms as f64 + 1.0)) < self.element_length_m {
            return Err(invalid(
                "intermediate_diaphragms",
                self.intermediate_diaphragms,
                "leaves diaphragm bays shorter than one element; use fewer or a finer mesh",
            ));
        }
        if self.diaphragm_depth_m <= 0.0 && (self.intermediate_diaphragms > 0) {
            return Err(invalid("diaphragm_depth_m", self.diaphragm_depth_m, "must be positive (girder depth less the clearance)"));
        }
        Ok(())
    }

    /// Elements along and across the deck that [`Self::mesh`] makes, counted in floating point
    /// without building the mesh (so an absurdly fine mesh can be refused before it is built).
    /// Elements along and across the deck, computed without building the mesh (for cost
    /// checks of a configuration).
    pub fn element_counts(&self) -> (f64, f64) {
        self.layout().counts()
    }

    pub fn mesh(&self) -> Mesh {
        self.layout().mesh()
    }

    fn layout(&self) -> Layout {
        Layout {
            span_m: self.span_m,
            element_length_m: self.element_length_m,
            intermediate_diaphragms: self.intermediate_diaphragms,
            deck_width_m: self.deck_width_m,
            element_width_m: self.element_width_m,
            girders: self.girders,
            girder_spacing_m: self.girder_spacing_m,
        }
    }

    /// Assembles K and M.
    #[allow(non_snake_case)]
    pub fn build(&self) -> Result<Model, ModelError> {
        self.check()?;
        let mesh = self.mesh();
        let n = 6 * mesh.nodes();
        let (mut K, mut M) = (Assembler::new(n), Assembler::new(n));
        let (nx, ny) = (mesh.xs.len() - 1, mesh.ys.len() - 1);
        let dm = &self.deck_material;
        let t = self.deck_thickness_m;
        let flex = dm.e_pa * t.powi(3) / (12.0 * (1.0 - dm.poisson * dm.poisson));
        // Deck.
        for ix in 0..nx {
            for iy in 0..ny {
                let (a, b) = (mesh.xs[ix + 1] - mesh.xs[ix], mesh.ys[iy + 1] - mesh.ys[iy]);
                let acm = Acm::new(a, b);
                let pd = plate_dofs(&mesh, ix, iy);
                let (kp, mp) = (acm.stiffness(flex, dm.poisson), acm.mass(dm.density_kg_m3 * t));
                K.add(&pd, |i, j| kp[(i, j)]);
                M.add(&pd, |i, j| mp[(i, j)]);
                let (km, mm) = membrane::matrices(a, b, dm.e_pa, dm.poisson, t, dm.density_kg_m3, self.drilling_factor);
                let corners = [mesh.node(ix, iy), mesh.node(ix + 1, iy), mesh.node(ix + 1, iy + 1), mesh.node(ix, iy + 1)];
                let mut mdofs = [0; 12];
                for (i, c) in corners.iter().enumerate() {
                    mdofs[3 * i] = 6 * c;
                    mdofs[3 * i + 1] = 6 * c + 1;
                    mdofs[3 * i + 2] = 6 * c + 5;
                }
                K.add(&mdofs, |i, j| km[(i, j)]);
                M.add(&mdofs, |i, j| mm[(i, j)]);
            }
        }
        let node_dofs = |a: usize, b: usize| -> [usize; 12] { std::array::from_fn(|k| if k < 6 { 6 * a + k } else { 6 * b + k - 6 }) };
        // Girders.
        let gm = &self.girder_material;
        let g = &self.girder;
        let girder = BeamSection {
            e_pa: gm.e_pa,
            g_pa: gm.g_pa(),
            density_kg_m3: gm.density_kg_m3,
            area_m2: g.area_m2,
            iy_m4: g.inertia_m4,
            iz_m4: g.inertia_weak_m4,
            j_m4: g.torsion_m4,
        };
        let e = self.girder_offset_m();
        for &iy in &mesh.girder_iy {
            for ix in 0..nx {
                let (kb, mb) = beam::placed_matrices(&girder, mesh.xs[ix + 1] - mesh.xs[ix], Vector3::x(), e);
                let d = node_dofs(mesh.node(ix, iy), mesh.node(ix + 1, iy));
                K.add(&d, |i, j| kb[(i, j)]);
                M.add(&d, |i, j| mb[(i, j)]);
            }
        }
        // Diaphragms, between the outer girders.
        if self.girders > 1 && self.diaphragm_depth_m > 0.0 {
            let (a, i_vert, i_lat, j) = rectangle(self.diaphragm_thickness_m, self.diaphragm_depth_m);
            let dia =
                BeamSection { e_pa: gm.e_pa, g_pa: gm.g_pa(), density_kg_m3: gm.density_kg_m3, area_m2: a, iy_m4: i_vert, iz_m4: i_lat, j_m4: j };
            let ed = t / 2.0 + self.diaphragm_depth_m / 2.0;
            let (first, last) = (mesh.girder_iy[0], mesh.girder_iy[self.girders - 1]);
            for &ix in &mesh.diaphragm_ix {
                for iy in first..last {
                    let (kb, mb) = beam::placed_matrices(&dia, mesh.ys[iy + 1] - mesh.ys[iy], Vector3::y(), ed);
                    let d = node_dofs(mesh.node(ix, iy), mesh.node(ix, iy + 1));
                    K.add(&d, |i, j| kb[(i, j)]);
                    M.add(&d, |i, j| mb[(i, j)]);
                }
            }
        }
        // Barriers: line masses on both deck edges, lumped by tributary length.
        if self.barrier_mass_kg_per_m > 0.0 {
            for ix in 0..=nx {
                let trib = (mesh.xs[(ix + 1).min(nx)] - mesh.xs[ix.saturating_sub(1)]) / 2.0;
                for iy in [0, ny] {
                    for c in 0..3 {
                        let dof = 6 * mesh.node(ix, iy) + c;
                        M.add_one(dof, dof, self.barrier_mass_kg_per_m * trib);
                    }
                }
            }
        }
        let mut k = K.finish();
        let mut supports = Vec::new();
        if self.supported {
            let kp = self.support_penalty * k.diag_max();
            let h = t / 2.0 + g.depth_m;
            let mut springs = k.to_assembler();
            for (gi, &iy) in mesh.girder_iy.iter().enumerate() {
                for (ix, directions) in [(0, &[0usize, 1, 2][..]), (nx, &[1, 2][..])] {
                    let node = mesh.node(ix, iy);
                    for &dir in directions {
                        // Row a of the bottom point's displacement in direction `dir`.
                        let a: Vec<(usize, f64)> = match dir {
                            0 => vec![(6 * node, 1.0), (6 * node + 4, -h)],
                            1 => vec![(6 * node + 1, 1.0), (6 * node + 3, h)],
                            _ => vec![(6 * node + 2, 1.0)],
                        };
                        for &(r, x) in &a {
                            for &(c, y) in &a {
                                springs.add_one(r, c, kp * x * y);
                            }
                        }
                        supports.push(Support { girder: gi + 1, at_x_m: mesh.xs[ix], direction: dir, stiffness: kp, row: a });
                    }
                }
            }
            k = springs.finish();
        }
        Ok(Model { spec: self.clone(), mesh, K: k, M: M.finish(), supports })
    }
}

impl Model {
    pub fn dofs(&self) -> usize {
        self.K.n
    }

    /// The forces the supports exert on the bridge for displacements `u`, summed by direction.
    pub fn reactions(&self, u: &[f64]) -> [f64; 3] {
        let mut r = [0.0; 3];
        for s in &self.supports {
            let d: f64 = s.row.iter().map(|(i, c)| c * u[*i]).sum();
            r[s.direction] -= s.stiffness * d;
        }
        r
    }

    /// Consistent nodal loads of a vertical force `fz_n` (positive up) at deck point (x, y).
    pub fn point_load(&self, x: f64, y: f64, fz_n: f64) -> Option<Vec<f64>> {
        let (ix, iy, lx, ly) = self.mesh.locate(x, y)?;
        let acm = self.element(ix, iy);
        let nvec = acm.n(lx, ly);
        let mut f = vec![0.0; self.dofs()];
        for (k, d) in plate_dofs(&self.mesh, ix, iy).iter().enumerate() {
            f[*d] += nvec[k] * fz_n;
        }
        Some(f)
    }

    fn element(&self, ix: usize, iy: usize) -> Acm {
        let m = &self.mesh;
        Acm::new(m.xs[ix + 1] - m.xs[ix], m.ys[iy + 1] - m.ys[iy])
    }

    #[cfg(test)]
    /// Vertical displacement and its x-derivative of a DOF vector at deck point (x, y).
    pub fn deck_w(&self, u: &[f64], x: f64, y: f64) -> Option<(f64, f64)> {
        let (ix, iy, lx, ly) = self.mesh.locate(x, y)?;
        let acm = self.element(ix, iy);
        let (n, nx) = (acm.n(lx, ly), acm.n_x(lx, ly));
        let d = plate_dofs(&self.mesh, ix, iy);
        let w = (0..12).map(|k| n[k] * u[d[k]]).sum();
        let wx = (0..12).map(|k| nx[k] * u[d[k]]).sum();
        Some((w, wx))
    }
}
