//! The design generators: grid, one-at-a-time steps, seeds, factor maps, validation.

use repro_gsa::{morris_design, saltelli_design, Design, Factor, GsaError, Scale};

fn factors() -> Vec<Factor> {
    vec![
        Factor::linear("speed", 10.0, 120.0).unwrap(),
        Factor::new("stiffness", 1e5, 1e8, Scale::Log).unwrap(),
        Factor::new("road class", 0.0, 4.0, Scale::Levels(5)).unwrap(),
        Factor::new("girders", 3.0, 6.0, Scale::Levels(4)).unwrap(),
        Factor::linear("damping", 0.01, 0.05).unwrap(),
    ]
}

/// Mutation tried (fails this test): base indices drawn from the whole grid, 0..p, instead
/// of 0..p/2 (points leave [0, 1] by up to Δ).
#[test]
fn morris_trajectories_are_one_at_a_time_walks_on_the_grid() {
    let f = factors();
    let k = f.len();
    for p in [2, 4, 6, 10] {
        let d = morris_design(&f, 40, p, 17).unwrap();
        let delta = p as f64 / (2.0 * (p - 1) as f64);
        assert_eq!(d.delta, delta);
        assert_eq!(d.trajectories.len(), 40);
        let mut ups = 0;
        let mut starts = vec![0usize; p];
        for t in &d.trajectories {
            assert_eq!((t.points.len(), t.steps.len()), (k + 1, k));
            for x in &t.points {
                assert_eq!(x.len(), k);
                for &u in x {
                    let g = u * (p - 1) as f64;
                    assert!((0.0..=1.0).contains(&u) && (g - g.round()).abs() < 1e-12, "p={p}: {u} off the grid");
                }
            }
            for &u in &t.points[0] {
                starts[(u * (p - 1) as f64).round() as usize] += 1;
            }
            let mut changed = vec![0; k];
            for (m, s) in t.steps.iter().enumerate() {
                let (x0, x1) = (&t.points[m], &t.points[m + 1]);
                let diff: Vec<usize> = (0..k).filter(|&i| x0[i] != x1[i]).collect();
                assert_eq!(diff, [s.factor], "exactly the recorded factor changes");
                assert!((x1[s.factor] - x0[s.factor] - s.delta).abs() < 1e-12 && (s.delta.abs() - delta).abs() < 1e-15);
                changed[s.factor] += 1;
                ups += (s.delta > 0.0) as usize;
            }
            assert_eq!(changed, vec![1; k], "each factor moves once per trajectory");
        }
        // The random parts are used: both directions, and start points across the grid.
        assert!(ups > 40 * k / 4 && ups < 3 * 40 * k / 4, "p={p}: {ups} upward steps");
        assert!(starts.iter().all(|&c| c > 0), "p={p}: starts {starts:?}");
        assert_eq!(d.points().len(), 40 * (k + 1));
        assert_eq!(d.runs(), 40 * (k + 1));
        assert_eq!(d.points()[k + 1], d.trajectories[1].points[0], "trajectory by trajectory");
    }
    // The factor order is random too: not every trajectory moves factor 0 first.
    let d = morris_design(&f, 40, 4, 17).unwrap();
    assert!(d.trajectories.iter().any(|t| t.steps[0].factor != 0) && d.trajectories.iter().any(|t| t.steps[0].factor == 0));
}

#[test]
fn designs_are_reproducible_from_the_seed() {
    let f = factors();
    assert_eq!(morris_design(&f, 10, 4, 1).unwrap(), morris_design(&f, 10, 4, 1).unwrap());
    assert_ne!(morris_design(&f, 10, 4, 1).unwrap().points(), morris_design(&f, 10, 4, 2).unwrap().points());
    assert_eq!(saltelli_design(&f, 64, 1).unwrap(), saltelli_design(&f, 64, 1).unwrap());
    assert_ne!(saltelli_design(&f, 64, 1).unwrap().points(), saltelli_design(&f, 64, 2).unwrap().points());
}

#[test]
fn saltelli_points_are_a_b_and_the_radial_mixes() {
    let f = factors();
    let k = f.len();
    let n = 256;
    let d = saltelli_design(&f, n, 3).unwrap();
    let pts = d.points();
    assert_eq!((d.rows(), pts.len(), d.runs()), (n, n * (k + 2), n * (k + 2)));
    for j in 0..n {
        let row = &pts[j * (k + 2)..(j + 1) * (k + 2)];
        assert_eq!((&row[0], &row[1]), (&d.a[j], &d.b[j]));
        for i in 0..k {
            let ab = &row[2 + i];
            assert!((0..k).all(|c| ab[c] == if c == i { d.b[j][c] } else { d.a[j][c] }), "AB_{i} row {j}");
        }
    }
    for x in &pts {
        assert!(x.iter().all(|u| (0.0..1.0).contains(u)));
    }
    // A and B are different dimensions of one low-discrepancy sequence: each column of each
    // is stratified, one point in every 1/N interval (N a power of two).
    for m in [&d.a, &d.b] {
        for c in 0..k {
            let mut cells: Vec<usize> = m.iter().map(|r| (r[c] * n as f64) as usize).collect();
            cells.sort();
            assert_eq!(cells, (0..n).collect::<Vec<_>>(), "column {c}");
        }
    }
    assert_ne!(d.a[0], d.b[0]);
}

#[test]
fn log_and_level_factors_map_inside_their_ranges() {
    let f = factors();
    let m = morris_design(&f, 30, 6, 4).unwrap();
    let s = saltelli_design(&f, 128, 4).unwrap();
    for x in m.values().iter().chain(s.values().iter()) {
        for (v, f) in x.iter().zip(&f) {
            assert!((f.lo..=f.hi).contains(v), "{}: {v}", f.name);
            if let Scale::Levels(n) = f.scale {
                let i = (v - f.lo) / (f.hi - f.lo) * (n - 1) as f64;
                assert!((i - i.round()).abs() < 1e-12, "{}: {v} is not a level", f.name);
            }
        }
    }
    // Every level of "road class" (5 levels) is reached by the Saltelli design.
    let mut seen: Vec<f64> = s.values().iter().map(|x| x[2]).collect();
    seen.sort_by(f64::total_cmp);
    seen.dedup();
    assert_eq!(seen, [0.0, 1.0, 2.0, 3.0, 4.0]);
}

#[test]
fn bad_designs_are_refused_naming_the_factor() {
    let mut f = factors();
    assert_eq!(morris_design(&f, 10, 5, 0), Err(GsaError::MorrisLevels(5)));
    assert_eq!(morris_design(&f, 10, 0, 0), Err(GsaError::MorrisLevels(0)));
    assert_eq!(morris_design(&f, 0, 4, 0), Err(GsaError::NoTrajectories));
    assert_eq!(morris_design(&[], 10, 4, 0), Err(GsaError::NoFactors));
    assert_eq!(saltelli_design(&f, 0, 0), Err(GsaError::SampleSize(0)));
    assert_eq!(saltelli_design(&f, (1 << 16) + 1, 0), Err(GsaError::SampleSize(65537)));
    let many: Vec<Factor> = (0..129).map(|i| Factor::linear(format!("x{i}"), 0.0, 1.0).unwrap()).collect();
    assert_eq!(saltelli_design(&many, 8, 0), Err(GsaError::TooManyFactors(129)));
    assert!(saltelli_design(&many[..128], 8, 0).is_ok());
    f[1].lo = -1.0; // a log scale from a negative value
    let e = morris_design(&f, 10, 4, 0).unwrap_err().to_string();
    assert!(e.contains("`stiffness`") && e.contains("log"), "{e}");
    let e = saltelli_design(&f, 8, 0).unwrap_err().to_string();
    assert!(e.contains("`stiffness`"), "{e}");
    f[1].lo = 1e5;
    f[3].scale = Scale::Levels(1);
    assert!(saltelli_design(&f, 8, 0).unwrap_err().to_string().contains("`girders`"));
    f[3].scale = Scale::Levels(4);
    f[4].name = "speed".into();
    assert!(morris_design(&f, 8, 4, 0).unwrap_err().to_string().contains("`speed` appears more than once"));
}
