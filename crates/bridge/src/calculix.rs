//! The bridge model as a CalculiX input deck, for an independent check of the modes.
//!
//! The deck becomes S4 shells on the same grid; girders and diaphragms become B31 beams on
//! their own nodes at the section centroids, tied to the deck nodes by very stiff B31 links
//! (instead of this crate's exact rigid offsets); the supports sit on extra nodes at the girder
//! bottoms, linked the same way and fixed (this crate's penalty springs are 1e4 x the largest
//! diagonal stiffness, so nearly rigid). Barriers are MASS elements on the edge nodes. The
//! materials are the uncalibrated ones: compare with `uncalibrated_freq_hz` of
//! `results/modes.parquet`.
//!
//! ## Beams that are this crate's beams
//! CalculiX expands a B31 beam into one C3D8I brick across a rectangular section, and every
//! beam node here carries a link, so it becomes a rigid knot: the sections stay plane and
//! undistorted. A rectangle b x h of one isotropic material then twists with G (I_y + I_z) of
//! the rectangle (no warping), ~20 x the St Venant G J of an I-girder, and it bends in shear
//! with G A. Torsion enters the torsion modes fully (an earlier export that ignored this was
//! 5-63 % stiffer there). So each beam (girder: A, I_y, I_z, J; diaphragm: the rectangle's with
//! Roark's J) is written as two coincident B31 beams on the same nodes, each an orthotropic
//! `*ELASTIC, TYPE=ENGINEERING CONSTANTS` material with all Poisson ratios zero (a knotted
//! section cannot contract, so nu = 0 keeps E I exact) and E and rho scaled by the same factor:
//! - part V, a tall thin rectangle (h_v x h_v/k), carries most of A and all but a 1/k^2 share of
//!   I_y; part L, a wide flat one (b_l/k x b_l), the rest of A and most of I_z. The two heights
//!   solve sum E A = E A, sum E I_y = E I_y, sum E I_z = E I_z (`split`), and as rho/E is the
//!   same in both, the mass rho A and the torsional inertia rho (I_y + I_z) are the model's too;
//! - the shear moduli: part V's vertical and part L's lateral shear are stiff (SHEAR_STIFF and
//!   SHEAR_STIFF_LATERAL x G A, so bending is close to Euler-Bernoulli as in `beam.rs`: the shear
//!   flexibility is 1/30 (vertical) and 1/3 (lateral) of the real beam's, less where G J is too
//!   small for that), and the two remaining moduli make the knotted twist
//!   sum G_ij int x_j^2 dA exactly G J.
//!
//! A simply supported beam of the bridge 5 girder exported this way matches the closed-form
//! bending (both planes) and torsion frequencies within 0.3 %, along x and along y
//! (`ccx_simple_beam_matches_the_closed_forms`, run when `ccx` is installed). The one physical
//! difference left is the solid's rotary inertia rho I in bending, which `beam.rs` leaves out
//! (the closed form of that test includes it: -2 % on the second vertical mode of that 20 m beam;
//! small on the bridges, where the deck carries most of the mass).

use std::fmt::Write;

use super::model::{BridgeSpec, Material, Mesh};
use super::section::rectangle;

/// Numerical choices of the two-part beams (not physics: they only have to be large enough).
/// Aspect ratio k of each part's rectangle.
const ASPECT: f64 = 40.0;
/// Share of E A that part L carries.
const SHARE_L: f64 = 0.2;
/// Part V's vertical shear stiffness over G A.
const SHEAR_STIFF: f64 = 30.0;
/// Part L's lateral shear stiffness over G A.
const SHEAR_STIFF_LATERAL: f64 = 3.0;

/// One of the two coincident B31 rectangles a beam section becomes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Part {
    /// Thickness in the vertical direction (CalculiX's 1-direction, set to z).
    pub h_m: f64,
    /// Thickness in the lateral direction.
    pub b_m: f64,
    /// The part's E and rho are the model's times this.
    pub factor: f64,
    /// Shear moduli in the axial-lateral, axial-vertical and lateral-vertical planes.
    pub g_al: f64,
    pub g_av: f64,
    pub g_lv: f64,
}

impl Part {
    /// int z^2 dA and int y^2 dA of the rectangle (vertical z, lateral y).
    fn seconds(&self) -> (f64, f64) {
        (self.b_m * self.h_m.powi(3) / 12.0, self.h_m * self.b_m.powi(3) / 12.0)
    }
    /// The twist stiffness of the rigidly knotted rectangle: a twist phi moves u_lat = -z phi,
    /// u_vert = y phi, so the axial-lateral shear pairs with int z^2 and the axial-vertical one
    /// with int y^2.
    pub fn twist(&self) -> f64 {
        let (zz, yy) = self.seconds();
        self.g_al * zz + self.g_av * yy
    }
}

/// Splits a beam section (area, vertical and lateral second moments, St Venant J; shear
/// modulus `g`) into the parts V and L described in the module header. The sums over both
/// parts of factor x (A, int z^2, int y^2) are (A, I_v, I_l), and sum of twist is g J.
pub fn split(area: f64, i_vert: f64, i_lat: f64, j: f64, g: f64) -> [Part; 2] {
    // Large enough that each part's own minor moment is a small share (<= 1/4) of the other.
    let k = ASPECT.max(2.0 * (i_vert / i_lat).max(i_lat / i_vert).sqrt());
    let (k2, k4) = (k * k, k.powi(4));
    let (x, y) = ((1.0 - SHARE_L) * area, SHARE_L * area);
    // X p / 12 + Y q / (12 k^2) = I_v,  X p / (12 k^2) + Y q / 12 = I_l, with p = h_v^2, q = b_l^2.
    let p = 12.0 * (i_vert - i_lat / k2) / (x * (1.0 - 1.0 / k4));
    let q = 12.0 * (i_lat - i_vert / k2) / (y * (1.0 - 1.0 / k4));
    let (hv, bl) = (p.sqrt(), q.sqrt());
    let (bv, hl) = (hv / k, bl / k);
    let (fv, fl) = (x / (bv * hv), y / (bl * hl));
    let mut v = Part { h_m: hv, b_m: bv, factor: fv, g_al: 0.0, g_av: SHEAR_STIFF * g * area / (bv * hv), g_lv: g * fv };
    let mut l = Part { h_m: hl, b_m: bl, factor: fl, g_al: SHEAR_STIFF_LATERAL * g * area / (bl * hl), g_av: 0.0, g_lv: g * fl };
    // The stiff moduli take at most half of G J (scaled down for a section that needs it)...
    let stiff = v.twist() + l.twist();
    if stiff > 0.5 * g * j {
        let s = 0.5 * g * j / stiff;
        v.g_av *= s;
        l.g_al *= s;
    }
    // ... and the other two share the rest equally.
    let rest = g * j - v.twist() - l.twist();
    v.g_al = rest / 2.0 / v.seconds().0;
    l.g_av = rest / 2.0 / l.seconds().1;
    [v, l]
}

/// The input deck, with a frequency step asking for `modes` eigenvalues.
pub fn input_deck(spec: &BridgeSpec, mesh: &Mesh, title: &str, modes: usize) -> String {
    let mut s = String::new();
    let w = &mut s;
    let nx = mesh.xs.len();
    let ny = mesh.ys.len();
    let deck = |ix: usize, iy: usize| 1 + mesh.node(ix, iy);
    let mut next = 1 + mesh.nodes();
    let mut node = |out: &mut Vec<(usize, [f64; 3])>, p: [f64; 3]| {
        out.push((next, p));
        next += 1;
        next - 1
    };
    let mut extra = Vec::new();
    let (mut girder_el, mut dia_el, mut links) = (Vec::new(), Vec::new(), Vec::new());
    let t = spec.deck_thickness_m;
    let e = spec.girder_offset_m();
    let bottom = t / 2.0 + spec.girder.depth_m;
    let (mut fixed_x, mut fixed_yz) = (Vec::new(), Vec::new());
    for &iy in &mesh.girder_iy {
        let mut prev = None;
        for ix in 0..nx {
            let c = node(&mut extra, [mesh.xs[ix], mesh.ys[iy], -e]);
            links.push((deck(ix, iy), c));
            if let Some(p) = prev {
                girder_el.push((p, c));
            }
            prev = Some(c);
            if ix == 0 || ix == nx - 1 {
                let b = node(&mut extra, [mesh.xs[ix], mesh.ys[iy], -bottom]);
                links.push((c, b));
                if ix == 0 {
                    fixed_x.push(b)
                } else {
                    fixed_yz.push(b)
                }
            }
        }
    }
    let dd = spec.diaphragm_depth_m;
    if spec.girders > 1 && dd > 0.0 {
        let (first, last) = (mesh.girder_iy[0], mesh.girder_iy[spec.girders - 1]);
        for &ix in &mesh.diaphragm_ix {
            let mut prev = None;
            for iy in first..=last {
                let c = node(&mut extra, [mesh.xs[ix], mesh.ys[iy], -(t / 2.0 + dd / 2.0)]);
                links.push((deck(ix, iy), c));
                if let Some(p) = prev {
                    dia_el.push((p, c));
                }
                prev = Some(c);
            }
        }
    }
    let _ = writeln!(w, "*HEADING\n{title} (written by repro export-mesh)\n*NODE, NSET=NALL");
    for ix in 0..nx {
        for iy in 0..ny {
            let _ = writeln!(w, "{}, {:.6}, {:.6}, 0.0", deck(ix, iy), mesh.xs[ix], mesh.ys[iy]);
        }
    }
    for (id, p) in &extra {
        let _ = writeln!(w, "{id}, {:.6}, {:.6}, {:.6}", p[0], p[1], p[2]);
    }
    let mut el = 1;
    let _ = writeln!(w, "*ELEMENT, TYPE=S4, ELSET=DECK");
    for ix in 0..nx - 1 {
        for iy in 0..ny - 1 {
            let _ = writeln!(w, "{el}, {}, {}, {}, {}", deck(ix, iy), deck(ix + 1, iy), deck(ix + 1, iy + 1), deck(ix, iy + 1));
            el += 1;
        }
    }
    for (set, list) in [("GIRDERS_V", &girder_el), ("GIRDERS_L", &girder_el), ("DIAPHRAGMS_V", &dia_el), ("DIAPHRAGMS_L", &dia_el), ("LINKS", &links)]
    {
        if list.is_empty() {
            continue;
        }
        let _ = writeln!(w, "*ELEMENT, TYPE=B31, ELSET={set}");
        for (a, b) in list.iter() {
            let _ = writeln!(w, "{el}, {a}, {b}");
            el += 1;
        }
    }
    if spec.barrier_mass_kg_per_m > 0.0 {
        let _ = writeln!(w, "*ELEMENT, TYPE=MASS, ELSET=BARRIERS");
        let mut masses = Vec::new();
        for ix in 0..nx {
            let trib = (mesh.xs[(ix + 1).min(nx - 1)] - mesh.xs[ix.saturating_sub(1)]) / 2.0;
            for iy in [0, ny - 1] {
                let _ = writeln!(w, "{el}, {}", deck(ix, iy));
                masses.push((el, spec.barrier_mass_kg_per_m * trib));
                el += 1;
            }
        }
        for (id, m) in masses {
            let _ = writeln!(w, "*ELSET, ELSET=M{id}\n{id}\n*MASS, ELSET=M{id}\n{m:.6}");
        }
    }
    let (gm, dm) = (&spec.girder_material, &spec.deck_material);
    let _ = writeln!(w, "*MATERIAL, NAME=DECKMAT\n*ELASTIC\n{:e}, {}\n*DENSITY\n{}", dm.e_pa, dm.poisson, dm.density_kg_m3);
    let _ = writeln!(w, "*MATERIAL, NAME=RIGID\n*ELASTIC\n{:e}, 0.0\n*DENSITY\n1e-6", gm.e_pa * LINK_STIFFNESS);
    let _ = writeln!(w, "*SHELL SECTION, ELSET=DECK, MATERIAL=DECKMAT\n{t}");
    let g = &spec.girder;
    two_part_beam(w, "GIRDERS", gm, Axis::X, split(g.area_m2, g.inertia_m4, g.inertia_weak_m4, g.torsion_m4, gm.g_pa()));
    if !dia_el.is_empty() {
        let (a, i_vert, i_lat, j) = rectangle(spec.diaphragm_thickness_m, dd);
        two_part_beam(w, "DIAPHRAGMS", gm, Axis::Y, split(a, i_vert, i_lat, j, gm.g_pa()));
    }
    let _ = writeln!(w, "*BEAM SECTION, ELSET=LINKS, MATERIAL=RIGID, SECTION=RECT\n0.5, 0.5\n1.0, 0.0, 0.0");
    let _ = writeln!(w, "*BOUNDARY");
    for b in &fixed_x {
        let _ = writeln!(w, "{b}, 1, 3");
    }
    for b in &fixed_yz {
        let _ = writeln!(w, "{b}, 2, 3");
    }
    let _ = writeln!(w, "*STEP\n*FREQUENCY\n{modes}\n*NODE FILE\nU\n*END STEP");
    s
}

/// The links' E over the girders'. Stiff enough: 100 x stiffer links move bridge 2's first 10
/// CalculiX frequencies by at most +0.06 %.
const LINK_STIFFNESS: f64 = 1e3;

/// A beam's direction: the girders run along x, the diaphragms along y; z is vertical.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Axis {
    X,
    Y,
}

/// Materials and sections of the two parts of element sets `{set}_V` and `{set}_L`, in global
/// material axes (CalculiX's default for expanded beams). Numbers are written with 10
/// significant digits: CalculiX reads at most 20 characters of a field and silently drops
/// the rest (`1.7085144428234348e11` would become 17).
pub fn two_part_beam(w: &mut String, set: &str, m: &Material, axis: Axis, parts: [Part; 2]) {
    for (part, name) in parts.iter().zip(["V", "L"]) {
        let e = m.e_pa * part.factor;
        // G12 (xy), G13 (xz), G23 (yz): along x the lateral is y, along y it is x.
        let (g12, g13, g23) = match axis {
            Axis::X => (part.g_al, part.g_av, part.g_lv),
            Axis::Y => (part.g_al, part.g_lv, part.g_av),
        };
        let _ = writeln!(
            w,
            "*MATERIAL, NAME={set}_{name}\n*ELASTIC, TYPE=ENGINEERING CONSTANTS\n{e:.9e}, {e:.9e}, {e:.9e}, 0.0, 0.0, 0.0, {g12:.9e}, {g13:.9e}\n{g23:.9e}, 0.0\n*DENSITY\n{:.9e}",
            m.density_kg_m3 * part.factor
        );
        let _ =
            writeln!(w, "*BEAM SECTION, ELSET={set}_{name}, MATERIAL={set}_{name}, SECTION=RECT\n{:.8e}, {:.8e}\n0.0, 0.0, 1.0", part.h_m, part.b_m);
    }
}

/// The frequencies (Hz) of the first frequency step in the text of a ccx `.dat` file.
pub fn dat_frequencies(dat: &str) -> Vec<f64> {
    let Some(table) = dat.split("E I G E N V A L U E   O U T P U T").nth(1) else { return Vec::new() };
    table
        .lines()
        .map(|l| l.split_whitespace().collect::<Vec<_>>())
        .skip_while(|f| f.len() != 5 || f[0].parse::<usize>().is_err())
        .take_while(|f| f.len() == 5 && f[0].parse::<usize>().is_ok())
        .filter_map(|f| f[3].parse::<f64>().ok())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures::bridge_1;

    #[test]
    fn the_deck_names_every_node_and_element_once() {
        let spec = bridge_1(1.5);
        let mesh = spec.mesh();
        let text = input_deck(&spec, &mesh, "bridge 1", 10);
        let nodes = text.split("*NODE, NSET=NALL\n").nth(1).unwrap().split("\n*").next().unwrap().lines().count();
        let across = mesh.girder_iy[spec.girders - 1] - mesh.girder_iy[0] + 1;
        let extra = spec.girders * mesh.xs.len() + 2 * spec.girders + mesh.diaphragm_ix.len() * across; // centroids, bottoms, diaphragms
        assert_eq!(nodes, mesh.nodes() + extra);
        assert!(text.contains("*FREQUENCY\n10\n"));
        assert_eq!(text.matches("*BOUNDARY").count(), 1);
    }

    /// The bridge 5 girder (pipeline.toml: Type V, A and I of the paper, 72-in depth and yb).
    fn type_v() -> crate::section::GirderSection {
        let s = crate::section::aashto("V").unwrap();
        crate::section::GirderSection::from_shape(s, 0.753, 0.32859, 1.829, 0.924)
    }

    fn concrete() -> Material {
        Material { e_pa: 30e9, poisson: 0.2, density_kg_m3: 2400.0 }
    }

    #[test]
    fn the_two_parts_carry_the_section() {
        let m = concrete();
        let g = type_v();
        let (a, iv, il, j) = rectangle(0.25, 1.679);
        for (area, i_vert, i_lat, tor) in [(g.area_m2, g.inertia_m4, g.inertia_weak_m4, g.torsion_m4), (a, iv, il, j)] {
            let parts = split(area, i_vert, i_lat, tor, m.g_pa());
            let sum = |f: &dyn Fn(&Part) -> f64| parts.iter().map(f).sum::<f64>();
            let rel = |x: f64, y: f64| (x / y - 1.0).abs();
            assert!(rel(sum(&|p| p.factor * p.h_m * p.b_m), area) < 1e-12);
            assert!(rel(sum(&|p| p.factor * p.seconds().0), i_vert) < 1e-12);
            assert!(rel(sum(&|p| p.factor * p.seconds().1), i_lat) < 1e-12);
            assert!(rel(sum(&|p| p.twist()), m.g_pa() * tor) < 1e-12);
            // Every modulus positive; vertical bending shear at least 3 x G A.
            assert!(parts.iter().all(|p| p.g_al > 0.0 && p.g_av > 0.0 && p.g_lv > 0.0 && p.factor > 0.0));
            assert!(parts[0].g_av * parts[0].h_m * parts[0].b_m > 3.0 * m.g_pa() * area);
        }
    }

    /// A beam of `n` elements along `axis` (length `l`), every node linked to a free node above
    /// it (as in the bridge deck, so every node is a rigid knot), simply supported at its axis
    /// (axially held at node 1 only) with the twist held at both ends.
    fn simple_beam(axis: Axis, l: f64, n: usize, g: &crate::section::GirderSection, m: &Material) -> String {
        let mut s = String::from("*HEADING\ncantilever\n*NODE, NSET=NALL\n");
        let at = |t: f64| match axis {
            Axis::X => (t, 0.0),
            Axis::Y => (0.0, t),
        };
        for i in 0..=n {
            let (x, y) = at(l * i as f64 / n as f64);
            let _ = writeln!(s, "{}, {x:.6}, {y:.6}, 0.0\n{}, {x:.6}, {y:.6}, 1.0", i + 1, 1001 + i);
        }
        for (set, first) in [("BEAM_V", 1), ("BEAM_L", 101)] {
            let _ = writeln!(s, "*ELEMENT, TYPE=B31, ELSET={set}");
            for i in 0..n {
                let _ = writeln!(s, "{}, {}, {}", first + i, i + 1, i + 2);
            }
        }
        let _ = writeln!(s, "*ELEMENT, TYPE=B31, ELSET=LINKS");
        for i in 0..=n {
            let _ = writeln!(s, "{}, {}, {}", 201 + i, i + 1, 1001 + i);
        }
        two_part_beam(&mut s, "BEAM", m, axis, split(g.area_m2, g.inertia_m4, g.inertia_weak_m4, g.torsion_m4, m.g_pa()));
        let _ = writeln!(s, "*MATERIAL, NAME=RIGID\n*ELASTIC\n{:e}, 0.0\n*DENSITY\n1e-6", m.e_pa * LINK_STIFFNESS);
        let link_dir = match axis {
            Axis::X => "1.0, 0.0, 0.0",
            Axis::Y => "0.0, 1.0, 0.0",
        };
        let _ = writeln!(s, "*BEAM SECTION, ELSET=LINKS, MATERIAL=RIGID, SECTION=RECT\n0.5, 0.5\n{link_dir}");
        let (along, twist) = match axis {
            Axis::X => (1, 4),
            Axis::Y => (2, 5),
        };
        let lateral = 3 - along;
        let _ = writeln!(s, "*BOUNDARY\n1, {along}, {along}\n1, {lateral}, {lateral}\n1, 3, 3\n1, {twist}, {twist}\n{e}, {lateral}, {lateral}\n{e}, 3, 3\n{e}, {twist}, {twist}", e = n + 1);
        let _ = writeln!(s, "*STEP\n*FREQUENCY\n10\n*END STEP");
        s
    }

    /// The deck of `cantilever`, solved by ccx; None when ccx is not installed.
    fn ccx(deck: &str, name: &str) -> Option<Vec<f64>> {
        if std::process::Command::new("ccx").arg("-v").output().is_err() {
            println!("SKIPPED: ccx (CalculiX) is not installed; `apt-get install calculix-ccx` runs this check");
            return None;
        }
        let dir = std::env::temp_dir().join(format!("repro-ccx-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("beam.inp"), deck).unwrap();
        std::process::Command::new("ccx").arg("beam").current_dir(&dir).env("OMP_NUM_THREADS", "1").output().unwrap();
        let f = dat_frequencies(&std::fs::read_to_string(dir.join("beam.dat")).unwrap_or_default());
        let _ = std::fs::remove_dir_all(&dir);
        Some(f)
    }

    #[test]
    fn ccx_simple_beam_matches_the_closed_forms() {
        use std::f64::consts::PI;
        let (g, m, l) = (type_v(), concrete(), 20.0);
        let mu = m.density_kg_m3 * g.area_m2;
        // Simply supported Euler-Bernoulli beam with the rotary inertia rho I of a solid section
        // (Rayleigh): omega^2 = EI k^4 / (rho A (1 + (I / A) k^2)), k = n pi / L.
        let bend = |n: f64, i: f64| {
            let k = n * PI / l;
            (m.e_pa * i * k.powi(4) / (mu * (1.0 + i / g.area_m2 * k * k))).sqrt() / (2.0 * PI)
        };
        // St Venant torsion, twist held at both ends: f = n / (2 L) sqrt(G J / (rho I_p)).
        let twist = |n: f64| n / (2.0 * l) * (m.g_pa() * g.torsion_m4 / (m.density_kg_m3 * (g.inertia_m4 + g.inertia_weak_m4))).sqrt();
        let want = [
            ("lateral 1", bend(1.0, g.inertia_weak_m4)),
            ("lateral 2", bend(2.0, g.inertia_weak_m4)),
            ("vertical 1", bend(1.0, g.inertia_m4)),
            ("vertical 2", bend(2.0, g.inertia_m4)),
            ("torsion 1", twist(1.0)),
            ("torsion 2", twist(2.0)),
        ];
        for axis in [Axis::X, Axis::Y] {
            let Some(f) = ccx(&simple_beam(axis, l, 40, &g, &m), &format!("{axis:?}")) else { return };
            assert!(f.len() >= want.len(), "{axis:?}: ccx found {} modes", f.len());
            for (name, w) in want {
                // Matched to the nearest ccx frequency (these six are far apart).
                let near = f.iter().copied().min_by(|a, b| (a / w - 1.0).abs().total_cmp(&(b / w - 1.0).abs())).unwrap();
                let d = near / w - 1.0;
                println!("{axis:?} {name}: ccx {near:.4} Hz, closed form {w:.4} Hz, {:+.3} %", 100.0 * d);
                assert!(d.abs() < 0.003, "{axis:?} {name}: ccx {near} Hz against {w} Hz");
            }
        }
    }
}
