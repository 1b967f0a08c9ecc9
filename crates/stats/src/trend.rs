//! Trend statistics of the impact factors against a design factor (the speed, the span), the
//! means behind the paper's statements of Section 5.1 and Fig. 12, and a permutation test that
//! can reject "no effect" whatever the shape of the effect.
//!
//! The data are groups (for the speed: a bridge, load case and road class), each with cells
//! (one per level of the factor, in the factor's order), each with its replicates.

use rand_core::Rng;

use rng::uniform;

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// The normalised case-mean curve of one group: each cell's mean over the mean of the cells'
/// means (1 everywhere when the factor has no effect).
pub fn normalised(cells: &[Vec<f64>]) -> Vec<f64> {
    let means: Vec<f64> = cells.iter().map(|c| mean(c)).collect();
    let m = mean(&means);
    means.iter().map(|x| x / m).collect()
}

/// The mean of the groups' normalised curves, level by level (every group has the same levels).
pub fn pooled_curve(groups: &[Vec<Vec<f64>>]) -> Vec<f64> {
    let curves: Vec<Vec<f64>> = groups.iter().map(|g| normalised(g)).collect();
    let levels = curves.first().map_or(0, Vec::len);
    (0..levels).map(|s| mean(&curves.iter().map(|c| c[s]).collect::<Vec<_>>())).collect()
}

/// The largest over the smallest value of a curve; NaN when the smallest is not positive (the
/// ratio then says nothing).
pub fn max_min_ratio(curve: &[f64]) -> f64 {
    let (lo, hi) = curve.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
    if lo > 0.0 && lo.is_finite() {
        hi / lo
    } else {
        f64::NAN
    }
}

/// The one-way analysis-of-variance F statistic of one group's cells: the variance between
/// the cells' means over the variance within the cells. Any difference between the means
/// raises it (a slope, a U or a jump alike); it does not depend on the values' scale.
/// 0 when the cells are all one value.
pub fn f_statistic(cells: &[Vec<f64>]) -> f64 {
    let n: usize = cells.iter().map(Vec::len).sum();
    let k = cells.len();
    if k < 2 || n <= k {
        return f64::NAN;
    }
    let grand = cells.iter().flatten().sum::<f64>() / n as f64;
    let between: f64 = cells.iter().map(|c| c.len() as f64 * (mean(c) - grand).powi(2)).sum::<f64>() / (k - 1) as f64;
    let within: f64 = cells.iter().map(|c| c.iter().map(|x| (x - mean(c)).powi(2)).sum::<f64>()).sum::<f64>() / (n - k) as f64;
    if within > 0.0 {
        between / within
    } else if between > 0.0 {
        f64::INFINITY
    } else {
        0.0
    }
}

/// The statistic of the test of "no effect": the sum of the groups' F statistics.
pub fn effect_statistic(groups: &[Vec<Vec<f64>>]) -> f64 {
    groups.iter().map(|g| f_statistic(g)).filter(|f| !f.is_nan()).sum()
}

/// A permutation test of "the factor has no effect": within each group the replicates are
/// exchangeable across the cells under that hypothesis, so each permutation shuffles a group's
/// values over its cells (keeping the cells' sizes) and recomputes `effect_statistic`.
/// Returns the observed statistic and the p-value (1 + #{permuted >= observed}) / (1 + n): an
/// exact test at any level, which a U-shaped effect rejects as readily as a slope.
pub fn permutation_test(groups: &[Vec<Vec<f64>>], permutations: usize, rng: &mut impl Rng) -> (f64, f64) {
    let observed = effect_statistic(groups);
    let mut pooled: Vec<Vec<f64>> = groups.iter().map(|g| g.iter().flatten().copied().collect()).collect();
    let mut at_least = 0usize;
    for _ in 0..permutations {
        let permuted: Vec<Vec<Vec<f64>>> = groups
            .iter()
            .zip(pooled.iter_mut())
            .map(|(g, values)| {
                shuffle(values, rng);
                let mut at = 0;
                g.iter()
                    .map(|c| {
                        let cell = values[at..at + c.len()].to_vec();
                        at += c.len();
                        cell
                    })
                    .collect()
            })
            .collect();
        if effect_statistic(&permuted) >= observed {
            at_least += 1;
        }
    }
    (observed, (1 + at_least) as f64 / (1 + permutations) as f64)
}

/// Fisher-Yates with the project's uniform draws (so the order is the same on every machine).
fn shuffle(v: &mut [f64], rng: &mut impl Rng) {
    for i in (1..v.len()).rev() {
        let j = ((uniform(rng) * (i + 1) as f64) as usize).min(i);
        v.swap(i, j);
    }
}

/// The least-squares slope of y on x; NaN with fewer than two distinct x.
pub fn slope(x: &[f64], y: &[f64]) -> f64 {
    let (mx, my) = (mean(x), mean(y));
    let sxx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    if sxx > 0.0 {
        sxy / sxx
    } else {
        f64::NAN
    }
}

/// The relative change of y across the range of x along its least-squares line:
/// slope x (max x - min x) / mean y. 0 for a flat line; 0.5 for a line that rises by half the
/// mean across the range.
pub fn relative_change(x: &[f64], y: &[f64]) -> f64 {
    let range = x.iter().copied().fold(f64::NEG_INFINITY, f64::max) - x.iter().copied().fold(f64::INFINITY, f64::min);
    slope(x, y) * range / mean(y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rng::stream;

    /// Replicates around given cell means: the same residuals in every cell, so the within-cell
    /// variance is known.
    fn cells(means: &[f64], residuals: &[f64]) -> Vec<Vec<f64>> {
        means.iter().map(|m| residuals.iter().map(|r| m + r).collect()).collect()
    }

    #[test]
    fn the_normalised_curve_of_a_flat_group_is_one() {
        let g = cells(&[0.5, 0.5, 0.5], &[-0.1, 0.0, 0.1]);
        assert!(normalised(&g).iter().all(|v| (v - 1.0).abs() < 1e-15));
        let u = cells(&[1.5, 0.5, 1.0], &[0.0]);
        assert_eq!(normalised(&u), vec![1.5, 0.5, 1.0]);
        assert_eq!(max_min_ratio(&normalised(&u)), 3.0);
        assert!(max_min_ratio(&[0.0, 1.0]).is_nan());
    }

    #[test]
    fn the_f_statistic_matches_a_hand_computed_anova() {
        // Means 1, 2, 3 with residuals -1, 0, 1: between = 3 (1 + 0 + 1) / 2 = 3, within = 6 / 6 = 1.
        let g = cells(&[1.0, 2.0, 3.0], &[-1.0, 0.0, 1.0]);
        assert!((f_statistic(&g) - 3.0).abs() < 1e-12);
        assert_eq!(f_statistic(&cells(&[1.0, 1.0], &[-1.0, 1.0])), 0.0);
        assert_eq!(f_statistic(&cells(&[1.0, 2.0], &[0.0, 0.0])), f64::INFINITY);
    }

    /// Groups of 7 cells x 20 replicates, cell means from `shape`, noise of sd 0.45 x mean (the
    /// model's per-IM scatter), seeded.
    fn noisy(shape: &[f64], groups: usize, seed: u64) -> Vec<Vec<Vec<f64>>> {
        let mut r = stream(seed, "trend test", "data");
        (0..groups)
            .map(|_| {
                shape
                    .iter()
                    .map(|m| {
                        (0..20)
                            .map(|_| {
                                // A sum of 12 uniforms is near-normal with variance 1.
                                let z: f64 = (0..12).map(|_| uniform(&mut r)).sum::<f64>() - 6.0;
                                m * (1.0 + 0.45 * z)
                            })
                            .collect()
                    })
                    .collect()
            })
            .collect()
    }

    #[test]
    fn the_permutation_test_rejects_a_u_and_a_slope_and_not_a_flat_curve() {
        let u = [1.2, 0.9, 0.75, 0.7, 0.75, 0.9, 1.3];
        let slope = [0.7, 0.8, 0.9, 1.0, 1.1, 1.2, 1.3];
        let flat = [1.0; 7];
        let p = |shape: &[f64], seed| permutation_test(&noisy(shape, 5, seed), 199, &mut stream(seed, "trend test", "permutations")).1;
        assert!(p(&u, 1) <= 0.01, "U: {}", p(&u, 1));
        assert!(p(&slope, 2) <= 0.01, "slope: {}", p(&slope, 2));
        // Under the null the p-value is uniform: over 40 seeds, about 5 % below 0.05.
        let rejections = (10..50).filter(|&s| p(&flat, s) < 0.05).count();
        assert!(rejections <= 6, "{rejections} of 40 flat curves rejected at 5 %");
        // A monotone rank correlation cannot see the U: the curve's halves cancel.
        let curve = pooled_curve(&noisy(&u, 5, 1));
        assert!(max_min_ratio(&curve) > 1.4, "{curve:?}");
    }

    #[test]
    fn the_permutation_p_value_is_one_over_n_plus_one_at_least() {
        // Two cells of 10 far apart: of the C(20, 10) = 184 756 arrangements only the observed
        // one and its mirror reach its F, so 99 permutations give p = 1 / 100.
        let residuals: Vec<f64> = (0..10).map(|i| 0.001 * i as f64).collect();
        let g = vec![cells(&[1.0, 5.0], &residuals)];
        let (f, p) = permutation_test(&g, 99, &mut stream(1, "trend test", "p"));
        assert!(f > 1e4);
        assert_eq!(p, 0.01);
    }

    #[test]
    fn slopes_and_relative_changes_of_lines() {
        let x = [16.76, 24.38, 32.0, 39.62];
        let y: Vec<f64> = x.iter().map(|l| 0.5 + 0.01 * l).collect();
        assert!((slope(&x, &y) - 0.01).abs() < 1e-12);
        let m = y.iter().sum::<f64>() / 4.0;
        assert!((relative_change(&x, &y) - 0.01 * (39.62 - 16.76) / m).abs() < 1e-12);
        assert_eq!(relative_change(&x, &[0.3; 4]), 0.0);
        assert!(slope(&[1.0, 1.0], &[0.0, 1.0]).is_nan());
    }
}
