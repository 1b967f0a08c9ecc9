//! Failed runs (NaN outputs) drop only what they touch, and the counts say so.

use repro_gsa::{elementary_effects, morris_design, saltelli_design, sobol_indices, Bootstrap, Design, Factor, GsaError};

fn unit(k: usize) -> Vec<Factor> {
    (0..k).map(|i| Factor::linear(format!("x{i}"), 0.0, 2.0).unwrap()).collect()
}

/// Mutation tried (fails this test): skipping the whole trajectory that holds a NaN run
/// instead of the one or two effects touching it.
#[test]
fn a_failed_morris_run_drops_only_its_effects() {
    let k = 4;
    let c = [1.0, -2.0, 3.0, 0.5];
    let d = morris_design(&unit(k), 10, 4, 8).unwrap();
    let mut y: Vec<f64> = d.values().iter().map(|x| x.iter().zip(&c).map(|(x, c)| c * x).sum()).collect();
    // Trajectory 2: a failed interior point (m = 2) and, in trajectory 5, a failed last point.
    y[2 * (k + 1) + 2] = f64::NAN;
    y[5 * (k + 1) + k] = f64::NAN;
    let (t2, t5) = (&d.trajectories[2], &d.trajectories[5]);
    let mut lost = vec![0; k];
    lost[t2.steps[1].factor] += 1; // into point 2
    lost[t2.steps[2].factor] += 1; // out of point 2
    lost[t5.steps[k - 1].factor] += 1; // into the last point
    let m = elementary_effects(&d, &y).unwrap();
    for (i, s) in m.iter().enumerate() {
        assert_eq!((s.used, s.total, s.effects.len()), (10 - lost[i], 10, 10 - lost[i]), "{}", s.name);
        // What is left is still exact: EE = c_i (hi − lo).
        assert!((s.mu_star - 2.0 * c[i].abs()).abs() < 1e-12 && s.sigma.abs() < 1e-12, "{s:?}");
    }
    assert_eq!(lost.iter().sum::<usize>(), 3);
    // Every run failed: no effects, NaN statistics, no panic.
    let m = elementary_effects(&d, &vec![f64::NAN; d.runs()]).unwrap();
    assert!(m.iter().all(|s| s.used == 0 && s.mu_star.is_nan() && s.sigma.is_nan()));
    assert!(m[0].mu_star_interval(&Bootstrap::default()).unwrap().0.is_nan());
    assert_eq!(elementary_effects(&d, &y[1..]), Err(GsaError::OutputLength { expected: 50, got: 49 }));
}

/// Mutation tried (fails this test): dropping a row only when f_A is NaN (so a NaN in an
/// AB_i run is kept, or the row's other runs still enter).
#[test]
fn a_failed_saltelli_run_drops_its_whole_row() {
    let k = 3;
    let d = saltelli_design(&unit(k), 512, 5).unwrap();
    let f = |x: &[f64]| x[0] + 2.0 * x[1] * x[2] + x[2].powi(2);
    let clean: Vec<f64> = d.values().iter().map(|x| f(x)).collect();
    let boot = Bootstrap { resamples: 50, level: 0.9, seed: 2 };
    let row = |j: usize| j * (k + 2)..(j + 1) * (k + 2);
    // Row 7 fails in its AB_2 run, row 100 in its B run.
    let mut y = clean.clone();
    y[row(7).start + 2 + 1] = f64::NAN;
    y[row(100).start + 1] = f64::NAN;
    let r = sobol_indices(&d, &y, &boot).unwrap();
    assert_eq!((r.rows_used, r.rows_total), (510, 512));
    assert!(r.indices.iter().all(|x| x.first.is_finite() && x.total.is_finite() && x.total_interval.1.is_finite()));
    // The dropped rows' other runs do not enter: changing them changes nothing.
    let mut z = y.clone();
    for v in &mut z[row(7)] {
        *v = if v.is_nan() { f64::NAN } else { 1e6 };
    }
    z[row(100).start] = -1e9;
    assert_eq!(sobol_indices(&d, &z, &boot).unwrap(), r);
    // And the result is that of the design without those rows.
    let keep: Vec<usize> = (0..512).filter(|&j| j != 7 && j != 100).collect();
    let mut smaller = d.clone();
    smaller.a = keep.iter().map(|&j| d.a[j].clone()).collect();
    smaller.b = keep.iter().map(|&j| d.b[j].clone()).collect();
    let ys: Vec<f64> = keep.iter().flat_map(|&j| clean[row(j)].to_vec()).collect();
    let rs = sobol_indices(&smaller, &ys, &boot).unwrap();
    assert_eq!((rs.indices.clone(), rs.rows_used), (r.indices.clone(), 510));
    // Too few rows left, wrong length, bad level.
    let mut all_bad = clean.clone();
    for j in 1..512 {
        all_bad[row(j).start] = f64::NAN;
    }
    assert_eq!(sobol_indices(&d, &all_bad, &boot), Err(GsaError::TooFewRows(1)));
    assert_eq!(sobol_indices(&d, &clean[..10], &boot), Err(GsaError::OutputLength { expected: 512 * 5, got: 10 }));
    assert!(sobol_indices(&d, &clean, &Bootstrap { level: 0.0, ..boot }).unwrap_err().to_string().contains("level"));
}
