//! The estimators against functions whose indices are known in closed form.

use std::f64::consts::PI;

use repro_gsa::{elementary_effects, morris_design, saltelli_design, sobol_indices, Bootstrap, Design, Factor, Scale, SobolResult};

/// Runs `f` (on factor values) over a Saltelli design of N = `n` and returns the indices.
fn sobol_of(factors: &[Factor], n: usize, seed: u64, boot: &Bootstrap, f: impl Fn(&[f64]) -> f64) -> SobolResult {
    let d = saltelli_design(factors, n, seed).unwrap();
    let y: Vec<f64> = d.values().iter().map(|x| f(x)).collect();
    sobol_indices(&d, &y, boot).unwrap()
}

fn report(what: &str, r: &SobolResult, s: &[f64], st: &[f64]) -> (f64, f64) {
    let mut worst = (0.0f64, 0.0f64);
    for (i, x) in r.indices.iter().enumerate() {
        eprintln!(
            "{what} {}: S = {:.4} (exact {:.4}, err {:+.4}) ST = {:.4} (exact {:.4}, err {:+.4}) S in [{:.4}, {:.4}] ST in [{:.4}, {:.4}] ST-S in [{:.4}, {:.4}] interaction {}",
            x.name,
            x.first,
            s[i],
            x.first - s[i],
            x.total,
            st[i],
            x.total - st[i],
            x.first_interval.0,
            x.first_interval.1,
            x.total_interval.0,
            x.total_interval.1,
            x.interaction_interval.0,
            x.interaction_interval.1,
            x.interaction
        );
        worst = (worst.0.max((x.first - s[i]).abs()), worst.1.max((x.total - st[i]).abs()));
    }
    eprintln!("{what}: worst |S err| {:.4}, worst |ST err| {:.4}", worst.0, worst.1);
    worst
}

/// Ishigami & Homma (1990): f = sin x1 + a sin² x2 + b x3⁴ sin x1 on [−π, π]³. With
/// a = 7, b = 0.1: V = a²/8 + bπ⁴/5 + b²π⁸/18 + 1/2, V1 = (1 + bπ⁴/5)²/2, V2 = a²/8, V3 = 0,
/// V13 = b²π⁸ (1/18 − 1/50): S = (0.314, 0.442, 0), ST = (0.558, 0.442, 0.244).
///
/// The same indices must come out of f + 1000 (to 1e-9): both estimators are invariant to a
/// shift of the output once f_B is centred on f0.
///
/// Mutations tried (each fails this test): the first-order product f_A·f_i instead of
/// f_B (f_i − f_A) (S is ~0.76 off: it estimates 1 − ST_i); dropping the centring of f_B on
/// f0 (the shifted run moves S_i); the Saltelli (2002) form ((1/N) Σ f_B f_i − f0²)/V (the
/// shifted run moves S_i); Jansen's total without the 1/2 (ST = 2× exact).
#[test]
fn ishigami_indices_match_the_closed_form() {
    let (a, b) = (7.0, 0.1);
    let factors: Vec<Factor> = (1..=3).map(|i| Factor::linear(format!("x{i}"), -PI, PI).unwrap()).collect();
    let boot = Bootstrap { resamples: 300, level: 0.95, seed: 11 };
    let ishigami = |x: &[f64]| x[0].sin() + a * x[1].sin().powi(2) + b * x[2].powi(4) * x[0].sin();
    let r = sobol_of(&factors, 1 << 13, 2026, &boot, ishigami);
    let shifted = sobol_of(&factors, 1 << 13, 2026, &boot, |x| ishigami(x) + 1000.0);
    for (p, q) in r.indices.iter().zip(&shifted.indices) {
        let moved = (p.first - q.first).abs().max((p.total - q.total).abs());
        eprintln!("ishigami {}: shift by 1000 moves S or ST by {moved:.1e}", p.name);
        assert!(moved < 1e-9, "{}: S {} vs {}, ST {} vs {}", p.name, p.first, q.first, p.total, q.total);
    }
    let pi4 = PI.powi(4);
    let v = a * a / 8.0 + b * pi4 / 5.0 + b * b * pi4 * pi4 / 18.0 + 0.5;
    let v1 = 0.5 * (1.0 + b * pi4 / 5.0).powi(2);
    let v2 = a * a / 8.0;
    let v13 = b * b * pi4 * pi4 * (1.0 / 18.0 - 1.0 / 50.0);
    let s = [v1 / v, v2 / v, 0.0];
    let st = [(v1 + v13) / v, v2 / v, v13 / v];
    assert!((s[0] - 0.314).abs() < 5e-4 && (st[2] - 0.244).abs() < 5e-4, "closed form {s:?} {st:?}");
    let (es, et) = report("ishigami", &r, &s, &st);
    assert!(es < 0.02 && et < 0.02, "S err {es}, ST err {et}");
    assert!((r.variance - v).abs() / v < 0.02, "V = {} vs {v}", r.variance);
    assert_eq!((r.rows_used, r.rows_total), (1 << 13, 1 << 13));
    // x1 and x3 interact (V13 > 0); x2 enters additively.
    let flags: Vec<bool> = r.indices.iter().map(|x| x.interaction).collect();
    assert_eq!(flags, [true, false, true]);
    for (i, x) in r.indices.iter().enumerate() {
        assert!(x.first_interval.0 <= x.first && x.first <= x.first_interval.1, "{x:?}");
        assert!(x.total_interval.0 <= x.total && x.total <= x.total_interval.1, "{x:?}");
        // The intervals are honest about the error: they hold the exact values here.
        assert!(x.first_interval.0 <= s[i] && s[i] <= x.first_interval.1, "{x:?}");
        assert!(x.total_interval.0 <= st[i] && st[i] <= x.total_interval.1, "{x:?}");
    }
}

/// Sobol's G function g = Π (|4x_i − 2| + a_i)/(1 + a_i) on [0, 1]^6 (Saltelli et al. 2010,
/// §4): V_i = (1/3)/(1 + a_i)², V = Π (1 + V_i) − 1, S_i = V_i/V, ST_i = V_i Π_{j≠i}(1 + V_j)/V.
///
/// Mutation tried (fails this test): f_A in place of f_B in the first-order product,
/// (1/N) Σ f_A (f_i − f_A), which estimates −ST_i·V instead of V_i.
#[test]
fn g_function_indices_match_the_closed_form() {
    let a = [0.0, 1.0, 4.5, 9.0, 99.0, 99.0];
    let factors: Vec<Factor> = (1..=6).map(|i| Factor::linear(format!("x{i}"), 0.0, 1.0).unwrap()).collect();
    let boot = Bootstrap { resamples: 0, ..Bootstrap::default() };
    let r = sobol_of(&factors, 1 << 13, 7, &boot, |x| x.iter().zip(&a).map(|(x, a)| ((4.0 * x - 2.0).abs() + a) / (1.0 + a)).product());
    let vi: Vec<f64> = a.iter().map(|a| 1.0 / 3.0 / (1.0 + a).powi(2)).collect();
    let prod: f64 = vi.iter().map(|v| 1.0 + v).product();
    let v = prod - 1.0;
    let s: Vec<f64> = vi.iter().map(|x| x / v).collect();
    let st: Vec<f64> = vi.iter().map(|x| x * prod / (1.0 + x) / v).collect();
    let (es, et) = report("G", &r, &s, &st);
    // Tolerance 0.01 on every index (the errors measured are in the report line).
    assert!(es < 0.01 && et < 0.01, "S err {es}, ST err {et}");
    assert!(r.indices.iter().all(|x| x.first_interval.0.is_nan() && !x.interaction), "no resamples: no intervals");
}

/// y = Σ c_i x_i with x_i on [lo_i, hi_i]: every elementary effect in unit coordinates is
/// c_i (hi_i − lo_i), so μ = c_i (hi_i − lo_i), μ* = |c_i| (hi_i − lo_i), σ = 0, and the
/// bootstrap interval of μ* has zero width.
///
/// Mutations tried (each fails this test): dividing the output change by the factor's raw
/// value range (hi − lo) instead of Δ (μ* comes out |c_i| Δ: for f1, 3 instead of 30 at
/// p = 2); not dividing by Δ at all (μ* = |c_i| (hi − lo) Δ, 2/3 of exact at p = 4).
#[test]
fn morris_on_a_linear_function_is_exact() {
    let c = [2.0, -3.0, 0.5, 0.0, 10.0];
    let ranges = [(0.0, 1.0), (-5.0, 5.0), (100.0, 250.0), (1.0, 2.0), (0.001, 0.003)];
    let factors: Vec<Factor> = ranges.iter().enumerate().map(|(i, &(lo, hi))| Factor::linear(format!("f{i}"), lo, hi).unwrap()).collect();
    for levels in [2, 4, 6, 8] {
        let d = morris_design(&factors, 25, levels, 5).unwrap();
        let y: Vec<f64> = d.values().iter().map(|x| x.iter().zip(&c).map(|(x, c)| x * c).sum()).collect();
        let m = elementary_effects(&d, &y).unwrap();
        let mut worst = 0.0f64;
        for (i, s) in m.iter().enumerate() {
            let w = ranges[i].1 - ranges[i].0;
            let tol = 1e-12 * (1.0 + (c[i] * w).abs());
            assert!((s.mu_star - c[i].abs() * w).abs() < tol, "p={levels} {}: mu* {} vs {}", s.name, s.mu_star, c[i].abs() * w);
            assert!((s.mu - c[i] * w).abs() < tol, "p={levels} {}: mu {} vs {}", s.name, s.mu, c[i] * w);
            assert!(s.sigma.abs() < tol, "p={levels} {}: sigma {}", s.name, s.sigma);
            assert_eq!((s.used, s.total, s.effects.len()), (25, 25, 25));
            let (lo, hi) = s.mu_star_interval(&Bootstrap { resamples: 200, level: 0.9, seed: 1 }).unwrap();
            assert!((lo - s.mu_star).abs() < tol && (hi - s.mu_star).abs() < tol, "{lo} {hi}");
            worst = worst.max((s.mu_star - c[i].abs() * w).abs()).max((s.mu - c[i] * w).abs()).max(s.sigma.abs());
        }
        eprintln!("linear Morris p = {levels}: worst |error| of mu, mu*, sigma {worst:.2e}");
    }
}

/// Morris screening of Sobol's G function g = Π g_j, g_j = (|4x_j − 2| + a_j)/(1 + a_j), on the
/// p = 4 grid {0, 1/3, 2/3, 1} with Δ = 2/3. A step of factor i joins the grid pair (0, 2/3)
/// or (1/3, 1), on both of which |g_i(x + Δ) − g_i(x)| / Δ = (4/3)/(2/3)/(1 + a_i) = 2/(1 + a_i),
/// with opposite signs; every other coordinate is uniform on the grid, independently, where
/// E g_j = (4/3 + a_j)/(1 + a_j). So E μ*_i = 2/(1 + a_i) Π_{j≠i} (4/3 + a_j)/(1 + a_j) and
/// E μ_i = 0. Asserted: μ*_i and μ_i within 4 standard errors of those, the ranking by a_i,
/// and the μ* bootstrap interval holding μ*, seeded.
///
/// Mutation tried (fails this test): μ* as |mean EE| (= |μ|) instead of mean |EE|, which
/// lets the V-shaped g_i's effects of opposite sign cancel.
#[test]
fn morris_on_the_g_function_matches_its_grid_expectation() {
    let a = [0.0, 1.0, 4.5, 9.0, 99.0];
    let factors: Vec<Factor> = (1..=5).map(|i| Factor::new(format!("x{i}"), 0.0, 1.0, Scale::Linear).unwrap()).collect();
    let r = 400;
    let d = morris_design(&factors, r, 4, 3).unwrap();
    let y: Vec<f64> = d.values().iter().map(|x| x.iter().zip(&a).map(|(x, a)| ((4.0 * x - 2.0).abs() + a) / (1.0 + a)).product()).collect();
    let m = elementary_effects(&d, &y).unwrap();
    let eg: Vec<f64> = a.iter().map(|a| (4.0 / 3.0 + a) / (1.0 + a)).collect();
    for (i, s) in m.iter().enumerate() {
        let expect = 2.0 / (1.0 + a[i]) * eg.iter().enumerate().filter(|&(j, _)| j != i).map(|(_, g)| g).product::<f64>();
        let abs: Vec<f64> = s.effects.iter().map(|e| e.abs()).collect();
        let sd_abs = (abs.iter().map(|e| (e - s.mu_star).powi(2)).sum::<f64>() / (r - 1) as f64).sqrt();
        let (se_star, se_mu) = (sd_abs / (r as f64).sqrt(), s.sigma / (r as f64).sqrt());
        eprintln!(
            "G Morris {}: mu* = {:.4} (expected {expect:.4}, {:+.2} se), mu = {:+.4} ({:+.2} se), sigma = {:.4}",
            s.name,
            s.mu_star,
            (s.mu_star - expect) / se_star,
            s.mu,
            s.mu / se_mu,
            s.sigma
        );
        assert!((s.mu_star - expect).abs() < 4.0 * se_star, "{}: mu* {} vs {expect} (se {se_star})", s.name, s.mu_star);
        assert!(s.mu.abs() < 4.0 * se_mu, "{}: mu {} (se {se_mu})", s.name, s.mu);
    }
    assert!(m.windows(2).all(|w| w[0].mu_star > w[1].mu_star));
    let boot = Bootstrap { resamples: 500, level: 0.95, seed: 9 };
    let (lo, hi) = m[0].mu_star_interval(&boot).unwrap();
    assert!(lo < m[0].mu_star && m[0].mu_star < hi, "{lo} {} {hi}", m[0].mu_star);
    assert_eq!(m[0].mu_star_interval(&boot).unwrap(), (lo, hi), "seeded");
    assert_ne!(m[0].mu_star_interval(&Bootstrap { seed: 10, ..boot }).unwrap(), (lo, hi));
}
