//! Verification of the bridge room against closed forms and identities.

use std::f64::consts::PI;

use super::beam::{self, BeamSection};
use super::eigen::{lowest_modes, Request};
use super::fixtures::bridge_1;
use super::modal::{influence_fields, modes, ModeKind};
use super::plate::Acm;
use super::sparse::Assembler;

fn req(min_modes: usize) -> Request {
    Request { cutoff_hz: 0.0, min_modes, max_modes: 200, shift: 0.0, tol: 1e-10 }
}

/// A simply supported beam, `ne` 3D beam elements, only (w, theta_y) free.
fn beam_frequencies(ne: usize) -> Vec<f64> {
    let s = BeamSection { e_pa: 30e9, g_pa: 12.5e9, density_kg_m3: 2400.0, area_m2: 0.238, iy_m4: 0.02122, iz_m4: 0.005, j_m4: 0.003 };
    let l = 16.76;
    let n = 6 * (ne + 1);
    let (mut k, mut m) = (Assembler::new(n), Assembler::new(n));
    for e in 0..ne {
        let (ke, me) = beam::local_matrices(&s, l / ne as f64);
        let d: Vec<usize> = (6 * e..6 * e + 12).collect();
        k.add(&d, |i, j| ke[(i, j)]);
        m.add(&d, |i, j| me[(i, j)]);
    }
    // Fix every DOF but w and theta_y, and w at both ends, by stiff springs.
    let big = 1e20;
    for node in 0..=ne {
        for c in [0, 1, 3, 5] {
            k.add_one(6 * node + c, 6 * node + c, big);
        }
    }
    k.add_one(2, 2, big);
    k.add_one(6 * ne + 2, 6 * ne + 2, big);
    let e = lowest_modes(&k.finish(), &m.finish(), &req(3)).unwrap();
    e.omega2.iter().map(|w| w.sqrt() / (2.0 * PI)).collect()
}

#[test]
fn simply_supported_beam_frequencies_match_the_closed_form() {
    let (l, ei, mu): (f64, f64, f64) = (16.76, 30e9 * 0.02122, 2400.0 * 0.238);
    let f = beam_frequencies(20);
    for (i, fi) in f.iter().enumerate().take(3) {
        let nn = (i + 1) as f64;
        let exact = (nn * PI / l).powi(2) * (ei / mu).sqrt() / (2.0 * PI);
        assert!((fi / exact - 1.0).abs() < 0.005, "mode {}: {fi} vs {exact}", i + 1);
    }
}

/// A simply supported a x b plate of `nx` x `ny` ACM elements (w = 0 on the edges).
fn plate_frequencies(nx: usize, ny: usize, modes_wanted: usize) -> Vec<f64> {
    let (a, b, t, e, nu, rho): (f64, f64, f64, f64, f64, f64) = (4.0, 3.0, 0.2, 25e9, 0.2, 2400.0);
    let d = e * t.powi(3) / (12.0 * (1.0 - nu * nu));
    let node = |i: usize, j: usize| i * (ny + 1) + j;
    let n = 3 * (nx + 1) * (ny + 1);
    let (mut k, mut m) = (Assembler::new(n), Assembler::new(n));
    let acm = Acm::new(a / nx as f64, b / ny as f64);
    let (ke, me) = (acm.stiffness(d, nu), acm.mass(rho * t));
    for i in 0..nx {
        for j in 0..ny {
            let corners = [node(i, j), node(i + 1, j), node(i + 1, j + 1), node(i, j + 1)];
            let dofs: Vec<usize> = corners.iter().flat_map(|c| [3 * c, 3 * c + 1, 3 * c + 2]).collect();
            k.add(&dofs, |p, q| ke[(p, q)]);
            m.add(&dofs, |p, q| me[(p, q)]);
        }
    }
    for i in 0..=nx {
        for j in 0..=ny {
            if i == 0 || j == 0 || i == nx || j == ny {
                k.add_one(3 * node(i, j), 3 * node(i, j), 1e18);
            }
        }
    }
    let e = lowest_modes(&k.finish(), &m.finish(), &req(modes_wanted)).unwrap();
    e.omega2.iter().map(|w| w.sqrt() / (2.0 * PI)).collect()
}

fn navier(a: f64, b: f64, count: usize) -> Vec<f64> {
    let (t, e, nu, rho): (f64, f64, f64, f64) = (0.2, 25e9, 0.2, 2400.0);
    let d = e * t.powi(3) / (12.0 * (1.0 - nu * nu));
    let mut f: Vec<f64> = (1..6)
        .flat_map(|m| (1..6).map(move |n| (m as f64, n as f64)))
        .map(|(m, n)| PI / 2.0 * ((m / a).powi(2) + (n / b).powi(2)) * (d / (rho * t)).sqrt())
        .collect();
    f.sort_by(f64::total_cmp);
    f.truncate(count);
    f
}

#[test]
fn simply_supported_plate_matches_navier_and_converges_at_second_order() {
    let exact = navier(4.0, 3.0, 3);
    let errs: Vec<f64> = [(4, 3), (8, 6), (16, 12)]
        .iter()
        .map(|&(nx, ny)| {
            let f = plate_frequencies(nx, ny, 3);
            (0..3).map(|i| (f[i] / exact[i] - 1.0).abs()).fold(0.0, f64::max)
        })
        .collect();
    assert!(errs[2] < 0.01, "16 x 12 mesh: worst error {}", errs[2]);
    for w in errs.windows(2) {
        let order = (w[0] / w[1]).log2();
        assert!(order > 1.7, "convergence order {order} from errors {errs:?}");
    }
}

#[test]
fn bridge_modes_satisfy_the_defining_identities() {
    let model = bridge_1(1.2).build().unwrap();
    assert!(model.K.asymmetry() < 1e-12 && model.M.asymmetry() < 1e-12);
    let r = Request { cutoff_hz: 40.0, min_modes: 8, max_modes: 60, shift: 0.0, tol: 1e-10 };
    let ms = modes(&model, &r).unwrap();
    for (i, a) in ms.iter().enumerate() {
        let ka = model.K.apply(&a.shape);
        let ma = model.M.apply(&a.shape);
        let res = ka.iter().zip(&ma).map(|(k, m)| (k - a.omega2 * m).powi(2)).sum::<f64>().sqrt() / ka.iter().map(|k| k * k).sum::<f64>().sqrt();
        assert!(res < 1e-6, "mode {}: residual {res}", i + 1);
        for b in &ms[..=i] {
            let g: f64 = b.shape.iter().zip(&ma).map(|(x, y)| x * y).sum();
            let want = if std::ptr::eq(a, b) { 1.0 } else { 0.0 };
            assert!((g - want).abs() < 1e-8, "phi^T M phi = {g}");
        }
    }
    assert!(ms.windows(2).all(|w| w[0].omega2 <= w[1].omega2));
    assert!(ms.iter().any(|m| m.kind == ModeKind::VerticalBending && m.half_waves == 1));
    assert!(ms.iter().any(|m| m.kind == ModeKind::Torsion));
}

#[test]
fn a_free_bridge_has_six_rigid_body_modes() {
    let mut spec = bridge_1(1.5);
    spec.supported = false;
    let model = spec.build().unwrap();
    let r = Request { cutoff_hz: 0.0, min_modes: 8, max_modes: 20, shift: -10.0, tol: 1e-10 };
    let e = lowest_modes(&model.K, &model.M, &r).unwrap();
    let f: Vec<f64> = e.omega2.iter().map(|w| w.abs().sqrt() / (2.0 * PI)).collect();
    assert!(f[..6].iter().all(|f| *f < 0.05), "{f:?}");
    assert!(f[6] > 1.0, "the first flexible mode: {f:?}");
}

#[test]
fn a_symmetric_bridge_has_symmetric_and_antisymmetric_modes() {
    let model = bridge_1(1.2).build().unwrap();
    let r = Request { cutoff_hz: 0.0, min_modes: 6, max_modes: 20, shift: 0.0, tol: 1e-10 };
    let ms = modes(&model, &r).unwrap();
    let mesh = &model.mesh;
    let ny = mesh.ys.len();
    for m in &ms {
        let (mut sym, mut anti, mut norm) = (0.0, 0.0, 0.0);
        for ix in 0..mesh.xs.len() {
            for iy in 0..ny {
                let a = m.shape[6 * mesh.node(ix, iy) + 2];
                let b = m.shape[6 * mesh.node(ix, ny - 1 - iy) + 2];
                sym += (a - b).powi(2);
                anti += (a + b).powi(2);
                norm += a * a;
            }
        }
        let best = sym.min(anti) / norm;
        assert!(best < 1e-10, "mode {:?} {} Hz is neither symmetric nor antisymmetric: {best}", m.kind, m.freq_hz);
    }
}

/// A one-girder bridge with a narrow deck: a composite beam, PL^3 / 48 EI.
#[test]
fn one_girder_static_deflection_is_pl3_over_48ei_and_reactions_balance() {
    let mut spec = bridge_1(0.5);
    spec.span_m = 16.76;
    spec.girders = 1;
    spec.deck_width_m = 1.0;
    spec.barrier_mass_kg_per_m = 0.0;
    spec.element_width_m = 0.25;
    let mut model = spec.build().unwrap();
    // One girder on knife edges can roll about its bearing line: restrain theta_x at the ends
    // (a pure moment, which carries no vertical reaction).
    let mut k = model.K.to_assembler();
    for ix in [0, model.mesh.xs.len() - 1] {
        for iy in 0..model.mesh.ys.len() {
            let d = 6 * model.mesh.node(ix, iy) + 3;
            k.add_one(d, d, 1e12);
        }
    }
    model.K = k.finish();
    let fields = influence_fields(&model).unwrap();
    let x_mid = model.mesh.xs[model.mesh.mid_ix()];
    let (delta, _) = model.deck_w(&fields[0], x_mid, 0.0).unwrap();
    // Transformed composite section, girder units: deck area scaled by n = E_deck / E_girder.
    let g = &spec.girder;
    let n = spec.deck_material.e_pa / spec.girder_material.e_pa;
    let (t, w) = (spec.deck_thickness_m, spec.deck_width_m);
    let ad = n * w * t;
    let e = spec.girder_offset_m();
    let ybar = ad * e / (ad + g.area_m2); // composite centroid below the deck mid-plane... measured from the girder
    let i_comp = g.inertia_m4 + g.area_m2 * ybar.powi(2) + n * w * t.powi(3) / 12.0 + ad * (e - ybar).powi(2);
    let exact = spec.span_m.powi(3) / (48.0 * spec.girder_material.e_pa * i_comp);
    assert!((delta / exact - 1.0).abs() < 0.02, "{delta} vs {exact}");
    // The downward unit load is carried by upward reactions summing to 1 N.
    let mut u = fields[0].clone();
    u.iter_mut().for_each(|v| *v = -*v);
    let r = model.reactions(&u);
    assert!((r[2] - 1.0).abs() < 1e-6, "vertical reactions {r:?}");
    assert!(r[0].abs() < 1e-6 && r[1].abs() < 1e-6, "{r:?}");
}

#[test]
fn bridge_f1_converges_as_the_mesh_is_refined() {
    let r = Request { cutoff_hz: 0.0, min_modes: 3, max_modes: 20, shift: 0.0, tol: 1e-10 };
    let f1: Vec<f64> = [1.5, 0.75, 0.375]
        .iter()
        .map(|&h| {
            let mut spec = bridge_1(h);
            spec.element_width_m = h * 0.8;
            let model = spec.build().unwrap();
            let ms = modes(&model, &r).unwrap();
            ms.iter().find(|m| m.kind == ModeKind::VerticalBending && m.half_waves == 1).unwrap().freq_hz
        })
        .collect();
    let (d1, d2) = ((f1[0] - f1[1]).abs(), (f1[1] - f1[2]).abs());
    eprintln!("bridge 1 f1 at h = 1.5, 0.75, 0.375 m: {f1:?}; successive changes {d1:.2e}, {d2:.2e}");
    assert!(d2 < d1 / 2.5, "changes must shrink at about second order: {d1} then {d2}");
    // Observed order ~1.5 (eccentric beams: linear axial against cubic bending fields); the
    // default 0.75 m mesh is within ~0.5 % of the Richardson-extrapolated f1.
    assert!(d2 / f1[2] < 5e-3);
}

/// The counted mesh size (used to refuse absurd meshes before building them) is the built one.
#[test]
fn element_counts_match_the_built_mesh() {
    for (el, ew, girders, diaphragms) in [(0.75, 0.55, 5, 0), (1.5, 1.1, 5, 1), (0.5, 0.3, 7, 2), (2.0, 3.0, 2, 0), (0.9, 0.6, 4, 3)] {
        let mut spec = bridge_1(el);
        spec.element_width_m = ew;
        spec.girders = girders;
        spec.girder_spacing_m = 9.0 / girders as f64;
        spec.intermediate_diaphragms = diaphragms;
        let mesh = spec.mesh();
        let (nx, ny) = spec.element_counts();
        assert_eq!((nx as usize, ny as usize), (mesh.xs.len() - 1, mesh.ys.len() - 1), "{el} {ew} {girders} {diaphragms}");
    }
}
