//! Eq. (11) refitted to this model's impact factors: its form, IM = R x (0.33 + s (16.76 - L))
//! below 16.76 m and R x 0.33 past it, with its class terms R (the paper's RSI) and span slope
//! s (the paper's 0.01 per m) fitted instead of chosen, and the confidence levels of Table 5
//! under the refit.
//!
//! The paper proposes values with a confidence of 94-99.9 % (Table 5). The refit asks which
//! values give this model's impact factors one confidence level, `confidence.refit_level`
//! (0.99, the median of the paper's Table 5 levels): for each bridge group and class, the
//! design value is the IM whose Extreme-I confidence (the CDF averaged over the two load cases,
//! as Table 5's) is that level; Eq. (11)'s form is fitted to these design values by least
//! squares on their logarithms (`codes::fit_eq11_form`). Each number is bootstrapped with the
//! rest (`bootstrap`, through `tables`).

use ::codes::{eq11_form, fit_eq11_form};
use ::plan::Plan;
use ::road::RoadClass;
use ::stats::Dist;

use crate::sample::{Key, Statistic};

/// One bridge group's Extreme-I fits: per class, one per load case (None where the fit failed).
pub struct GroupFits {
    pub name: String,
    /// The group's shortest span, as Table 5 uses it.
    pub span_m: f64,
    pub by_class: Vec<(RoadClass, Vec<Option<Dist>>)>,
}

/// The mean of the fits' CDFs at x (NaN when a fit is missing).
fn confidence(dists: &[Option<Dist>], x: f64) -> f64 {
    dists.iter().map(|d| d.as_ref().map_or(f64::NAN, |d| d.cdf(x))).sum::<f64>() / dists.len() as f64
}

/// The IM whose mean confidence over the fits is `level`: bisection between the smallest and
/// the largest of the fits' own quantiles at that level (the mean CDF is between them there).
pub fn design_value(dists: &[Option<Dist>], level: f64) -> f64 {
    let q: Vec<f64> = dists.iter().map(|d| d.as_ref().map_or(f64::NAN, |d| d.quantile(level))).collect();
    if dists.is_empty() || q.iter().any(|v| !v.is_finite()) {
        return f64::NAN;
    }
    let (mut a, mut b) = (q.iter().copied().fold(f64::INFINITY, f64::min), q.iter().copied().fold(f64::NEG_INFINITY, f64::max));
    for _ in 0..100 {
        let m = 0.5 * (a + b);
        if confidence(dists, m) < level {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// The refit's statistics: `design_value` per (group, class), `refit_rsi` per class,
/// `refit_slope`, and `refit_confidence` per (group, class).
pub fn statistics(plan: &Plan, groups: &[GroupFits], main_label: &str) -> Vec<(Key, f64)> {
    let level = plan.confidence.refit_level;
    let key = |statistic, bridges: &str, class: Option<RoadClass>| Key::new(statistic, bridges).classes(class);
    let mut out = Vec::new();
    let Some(first) = groups.first() else { return out };
    let classes: Vec<RoadClass> = first.by_class.iter().map(|c| c.0).collect();
    // x[c][g]: the design value of class c for group g.
    let x: Vec<Vec<f64>> =
        classes.iter().enumerate().map(|(ci, _)| groups.iter().map(|g| design_value(&g.by_class[ci].1, level)).collect()).collect();
    for (ci, c) in classes.iter().enumerate() {
        for (gi, g) in groups.iter().enumerate() {
            out.push((key(Statistic::DesignValue, &g.name, Some(*c)), x[ci][gi]));
        }
    }
    let spans: Vec<f64> = groups.iter().map(|g| g.span_m).collect();
    let (rsi, slope) = fit_eq11_form(&spans, &x).unwrap_or((vec![f64::NAN; classes.len()], f64::NAN));
    for (c, r) in classes.iter().zip(&rsi) {
        out.push((key(Statistic::RefitRsi, main_label, Some(*c)), *r));
    }
    out.push((key(Statistic::RefitSlope, main_label, None), slope));
    for (ci, c) in classes.iter().enumerate() {
        for g in groups {
            let im = eq11_form(g.span_m, rsi[ci], if slope.is_nan() { 0.0 } else { slope });
            out.push((key(Statistic::RefitConfidence, &g.name, Some(*c)), confidence(&g.by_class[ci].1, im)));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use ::stats::Family;

    #[test]
    fn the_design_value_has_the_level_as_its_mean_confidence() {
        let d = |a: f64, b: f64| Some(Dist { family: Family::ExtremeI, a, b });
        let fits = vec![d(0.3, 0.1), d(0.5, 0.2)];
        let x = design_value(&fits, 0.99);
        assert!((confidence(&fits, x) - 0.99).abs() < 1e-12, "{x}");
        // One fit: its own quantile.
        let one = vec![d(0.3, 0.1)];
        assert!((design_value(&one, 0.95) - one[0].as_ref().unwrap().quantile(0.95)).abs() < 1e-12);
        assert!(design_value(&[d(0.3, 0.1), None], 0.95).is_nan());
    }
}
