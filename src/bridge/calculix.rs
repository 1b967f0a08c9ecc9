//! The bridge model as a CalculiX input deck, for an independent check of the modes.
//!
//! The deck becomes S4 shells on the same grid; girders and diaphragms become B31 beams on
//! their own nodes at the section centroids, tied to the deck nodes by very stiff B31 links
//! (instead of this crate's exact rigid offsets); the supports sit on extra nodes at the girder
//! bottoms, linked the same way. B31 needs a named section shape, so each girder is the
//! rectangle with the same A and I (h = sqrt(12 I / A), b = A / h): vertical bending is exact,
//! lateral bending and torsion are not (they barely enter the vertical modes). Barriers are
//! MASS elements on the edge nodes. The materials are the uncalibrated ones: compare with
//! `uncalibrated_freq_hz` of `results/modes.parquet`.

use std::fmt::Write;

use super::model::{BridgeSpec, Mesh};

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
                if ix == 0 { fixed_x.push(b) } else { fixed_yz.push(b) }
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
    for (set, list) in [("GIRDERS", &girder_el), ("DIAPHRAGMS", &dia_el), ("LINKS", &links)] {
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
    for (name, m) in [("GIRDER", gm), ("DECKMAT", dm)] {
        let _ = writeln!(w, "*MATERIAL, NAME={name}\n*ELASTIC\n{:e}, {}\n*DENSITY\n{}", m.e_pa, m.poisson, m.density_kg_m3);
    }
    let _ = writeln!(w, "*MATERIAL, NAME=RIGID\n*ELASTIC\n{:e}, 0.0\n*DENSITY\n1e-6", gm.e_pa * 1e3);
    let _ = writeln!(w, "*SHELL SECTION, ELSET=DECK, MATERIAL=DECKMAT\n{t}");
    let g = &spec.girder;
    let h = (12.0 * g.inertia_m4 / g.area_m2).sqrt();
    let _ = writeln!(w, "*BEAM SECTION, ELSET=GIRDERS, MATERIAL=GIRDER, SECTION=RECT\n{h:.6}, {:.6}\n0.0, 0.0, 1.0", g.area_m2 / h);
    if !dia_el.is_empty() {
        let _ = writeln!(w, "*BEAM SECTION, ELSET=DIAPHRAGMS, MATERIAL=GIRDER, SECTION=RECT\n{dd:.6}, {:.6}\n0.0, 0.0, 1.0", spec.diaphragm_thickness_m);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bridge::verify::bridge_1;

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
}
