//! The paper's statements about trends (Section 5.1, Fig. 7, 10 and 12), as statistics of the
//! impact factors that can contradict them, with their bootstrap intervals and a permutation
//! test, and the reproduction checks they give.
//!
//! - "an increase of vehicle speed does not necessarily guarantee an increase of the impact
//!   factor" / "jump up and down" (p. 24, 27): the normalised case-mean curve against speed (each
//!   case mean over its (bridge, load case, class) mean over the speeds, then averaged), its
//!   largest over its smallest value, and a permutation test of "no speed effect" (the sum of
//!   one-way F statistics, `stats::trend`) that rejects a U as readily as a slope.
//! - "a significant decrease of the average impact factor as the bridge span length increases
//!   from 9.14 m to 16.76 m ... as the span length further increases, the average impact factor
//!   does not change significantly" (p. 27): the mean IM of the shortest bridge over that of the
//!   shortest bridge at or past 16.76 m, and the relative change along the least-squares line of
//!   the bridge means against the span past 16.76 m.
//! - "the average impact factors increase as the road surface condition becomes worse" (p. 24):
//!   the smallest ratio of a class mean to the next smoother class's.
//! - "most of the time Bridge 1 (the shortest bridge) seems to produce the largest impact
//!   factors" (p. 24): the share of (load case, speed, class) cells where it has the largest
//!   case mean.
//!
//! A statement is read as a region of its statistic (the thresholds below are this project's
//! reading of "clear", "significant" and "little": the paper gives none). Its check agrees when
//! the whole bootstrap interval is inside the region, differs when it is wholly outside, and is
//! inconclusive otherwise.

use super::bootstrap::{Case, Key};
use super::report::{Check, REPRODUCTION};
use crate::codes::REFERENCE_SPAN_M;
use crate::plan::Plan;
use crate::road::RoadClass;
use crate::stats::trend::{max_min_ratio, permutation_test, pooled_curve, relative_change};

/// A change is "clear" (or "significant", or not "little") from a factor of 1.25 on: 25 %.
pub const CLEAR: f64 = 1.25;
/// The level of the permutation test.
pub const TEST_LEVEL: f64 = 0.05;

/// The road classes of the trends, smoothest first (the smooth class is a check of the model, not
/// a class of the paper).
fn classes(plan: &Plan) -> Vec<RoadClass> {
    let mut c: Vec<RoadClass> = plan.design.road_classes.iter().copied().filter(|c| *c != RoadClass::Smooth).collect();
    c.sort_by_key(|c| std::cmp::Reverse(super::report::CLASSES.iter().position(|n| *n == c.name())));
    c
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// The speed groups of the main bridges: one per (bridge, load case, class) (of one class, or
/// of every class), its cells the speeds in increasing order, each cell its replicates.
pub fn speed_groups(plan: &Plan, cases: &[(&Case, Vec<f64>)], class: Option<&str>) -> Vec<Vec<Vec<f64>>> {
    let mut speeds: Vec<f64> = plan.design.speeds_kmh.clone();
    speeds.sort_by(f64::total_cmp);
    let mut out = Vec::new();
    for &b in &plan.design.main_bridges {
        for &lc in &plan.design.load_cases {
            for c in classes(plan).iter().filter(|c| class.is_none_or(|n| n == c.name())) {
                let cells: Vec<Vec<f64>> = speeds
                    .iter()
                    .filter_map(|s| cases.iter().find(|(k, _)| k.0 == b && k.1 == lc && k.2 == *s && k.3 == c.name()).map(|(_, v)| v.clone()))
                    .collect();
                if cells.len() == speeds.len() && speeds.len() >= 2 {
                    out.push(cells);
                }
            }
        }
    }
    out
}

/// The trend statistics of one (re)sample of the cases, for `bootstrap::statistics`.
pub fn statistics(plan: &Plan, cases: &[(&Case, Vec<f64>)], main_label: &str) -> Vec<(Key, f64)> {
    let mut out = Vec::new();
    let key = |statistic, speed_kmh: f64, road_class: &str| Key {
        statistic,
        bridges: main_label.into(),
        load_case: 0,
        speed_kmh,
        road_class: road_class.into(),
        distribution: String::new(),
    };
    let mut speeds: Vec<f64> = plan.design.speeds_kmh.clone();
    speeds.sort_by(f64::total_cmp);
    let names: Vec<&str> = classes(plan).iter().map(|c| c.name()).collect();
    for class in std::iter::once(None).chain(names.iter().map(|n| Some(*n))) {
        let groups = speed_groups(plan, cases, class);
        if groups.is_empty() {
            continue;
        }
        let curve = pooled_curve(&groups);
        let label = class.unwrap_or("");
        for (s, v) in speeds.iter().zip(&curve) {
            out.push((key("speed_curve", *s, label), *v));
        }
        out.push((key("speed_ratio", f64::NAN, label), max_min_ratio(&curve)));
    }
    // The span: bridge means per class (both load cases, every speed).
    let spans = crate::stages::spans(plan);
    let mut main: Vec<(u32, f64)> = plan.design.main_bridges.iter().map(|b| (*b, spans.get(*b))).collect();
    main.sort_by(|a, b| a.1.total_cmp(&b.1));
    let bridge_mean = |b: u32, class: &str| {
        let v: Vec<f64> =
            cases.iter().filter(|(k, _)| k.0 == b && (k.1 == 1 || k.1 == 2) && k.3 == class).flat_map(|(_, v)| v.iter().copied()).collect();
        mean(&v)
    };
    let long: Vec<(u32, f64)> = main.iter().copied().filter(|b| b.1 >= REFERENCE_SPAN_M).collect();
    let shortest = main.first().copied().filter(|b| b.1 < REFERENCE_SPAN_M);
    let (mut drops, mut changes) = (Vec::new(), Vec::new());
    for class in &names {
        if let (Some(s), Some(l)) = (shortest, long.first()) {
            let d = bridge_mean(s.0, class) / bridge_mean(l.0, class);
            drops.push(d);
            out.push((key("span_drop", f64::NAN, class), d));
        }
        if long.len() >= 2 {
            let x: Vec<f64> = long.iter().map(|b| b.1).collect();
            let y: Vec<f64> = long.iter().map(|b| bridge_mean(b.0, class)).collect();
            let c = relative_change(&x, &y);
            changes.push(c);
            out.push((key("span_change", f64::NAN, class), c));
        }
    }
    if !drops.is_empty() {
        out.push((key("span_drop", f64::NAN, ""), mean(&drops)));
    }
    if !changes.is_empty() {
        out.push((key("span_change", f64::NAN, ""), mean(&changes)));
    }
    // Roughness: the smallest ratio of a class mean to the next smoother class's.
    let class_mean = |class: &str| {
        let v: Vec<f64> = cases
            .iter()
            .filter(|(k, _)| plan.design.main_bridges.contains(&k.0) && (k.1 == 1 || k.1 == 2) && k.3 == class)
            .flat_map(|(_, v)| v.iter().copied())
            .collect();
        mean(&v)
    };
    if names.len() >= 2 {
        let m: Vec<f64> = names.iter().map(|c| class_mean(c)).collect();
        let r = m.windows(2).map(|w| w[1] / w[0]).fold(f64::INFINITY, f64::min);
        out.push((key("roughness_min_ratio", f64::NAN, ""), r));
    }
    // The shortest bridge's share of the cells where it has the largest case mean.
    if let Some(s) = shortest.filter(|_| main.len() >= 2) {
        let (mut cells, mut largest) = (0usize, 0usize);
        for &lc in &plan.design.load_cases {
            for &sp in &speeds {
                for class in &names {
                    let m: Vec<(u32, f64)> = main
                        .iter()
                        .filter_map(|b| {
                            cases.iter().find(|(k, _)| k.0 == b.0 && k.1 == lc && k.2 == sp && k.3 == *class).map(|(_, v)| (b.0, mean(v)))
                        })
                        .collect();
                    if m.len() == main.len() {
                        cells += 1;
                        let top = m.iter().fold((0, f64::NEG_INFINITY), |a, x| if x.1 > a.1 { *x } else { a });
                        largest += usize::from(top.0 == s.0);
                    }
                }
            }
        }
        if cells > 0 {
            out.push((key("shortest_largest_share", f64::NAN, ""), largest as f64 / cells as f64));
        }
    }
    out
}

/// The verdict on a statement that holds where its statistic lies in (`from`, `to`): the whole
/// interval inside agrees, wholly outside differs, across an end is inconclusive.
pub fn on_region(lo: f64, hi: f64, from: f64, to: f64) -> &'static str {
    if lo.is_nan() || hi.is_nan() {
        "inconclusive"
    } else if from < lo && hi < to {
        "agrees"
    } else if hi <= from || lo >= to {
        "differs"
    } else {
        "inconclusive"
    }
}

/// The permutation tests of "no speed effect", pooled and per class: (class or "", F sum, p).
pub fn speed_tests(plan: &Plan, cases: &[(&Case, Vec<f64>)]) -> Vec<(String, f64, f64)> {
    let names: Vec<&str> = classes(plan).iter().map(|c| c.name()).collect();
    std::iter::once(None)
        .chain(names.iter().map(|n| Some(*n)))
        .filter_map(|class| {
            let groups = speed_groups(plan, cases, class);
            let label = class.unwrap_or("").to_string();
            let mut r = crate::rng::stream(plan.seed, "report", &format!("speed permutation test {label}"));
            (!groups.is_empty()).then(|| {
                let (f, p) = permutation_test(&groups, plan.statistics.permutations, &mut r);
                (label, f, p)
            })
        })
        .collect()
}

/// The trend checks: each statement of the paper, pooled and per class where it is per class.
pub fn checks(plan: &Plan, boot: &super::bootstrap::Bootstrapped, tests: &[(String, f64, f64)]) -> Vec<Check> {
    let main = super::distribution::label(&plan.design.main_bridges);
    let mut out = Vec::new();
    // Each statement's check, from the bootstrap entry of its statistic (none: no check).
    let mut add = |statistic: &str, class: &str, name: String, source: &str, threshold: f64, rule: String, region: (f64, f64)| {
        let Some((ours, lo, hi)) = boot.get(statistic, &main, 0, class, "") else { return };
        out.push(Check {
            name,
            source: source.into(),
            kind: REPRODUCTION,
            basis: "statement",
            paper: threshold,
            ours,
            lo,
            hi,
            distance: ours - threshold,
            unit: "difference from the threshold",
            rule,
            verdict: on_region(lo, hi, region.0, region.1),
            required: false,
            biased: boot.biased_at(statistic, &main, 0, class, ""),
        })
    };
    let of = |class: &str| if class.is_empty() { "every class".to_string() } else { class.replace('_', " ") };
    let classes: Vec<String> = std::iter::once(String::new()).chain(classes(plan).iter().map(|c| c.name().to_string())).collect();
    for c in &classes {
        add(
            "speed_ratio",
            c,
            format!("speed: largest over smallest normalised case mean, {}", of(c)),
            "Section 5.1, p. 24; Section 6, p. 27 (Figs. 7, 10, 12b)",
            CLEAR,
            format!("\"no clear trend with speed\": the curve's max/min below {CLEAR}"),
            (0.0, CLEAR),
        );
    }
    for c in &classes {
        add(
            "span_drop",
            c,
            format!("span: mean IM of the shortest bridge over the first at or past 16.76 m, {}", of(c)),
            "Section 6, p. 27 (Fig. 12a)",
            CLEAR,
            format!("\"a significant decrease from 9.14 m to 16.76 m\": the ratio above {CLEAR}"),
            (CLEAR, f64::INFINITY),
        );
    }
    let little = CLEAR - 1.0;
    for c in &classes {
        add(
            "span_change",
            c,
            format!("span: relative change of the mean IM across the spans past 16.76 m, {}", of(c)),
            "Section 6, p. 27 (Fig. 12a)",
            little,
            format!("\"does not change significantly\": slope x span range / mean within +-{little}"),
            (-little, little),
        );
    }
    add(
        "roughness_min_ratio",
        "",
        "roughness: smallest ratio of a class mean IM to the next smoother class's".into(),
        "Section 5.1, p. 24 (Figs. 7, 10, 12c)",
        1.0,
        "\"the average impact factors increase as the road surface condition becomes worse\": every ratio above 1".into(),
        (1.0, f64::INFINITY),
    );
    add(
        "shortest_largest_share",
        "",
        "span: share of (load case, speed, class) cells where the shortest bridge has the largest case mean".into(),
        "Section 5.1, p. 24",
        0.5,
        "\"most of the time Bridge 1 seems to produce the largest impact factors\": the share above one half".into(),
        (0.5, f64::INFINITY),
    );
    let mut tested = Vec::new();
    for (c, f, p) in tests {
        let verdict = if *p < TEST_LEVEL { "differs" } else { "consistent" };
        tested.push(Check {
            name: format!("speed: permutation test of no speed effect, {}", of(c)),
            source: "Section 5.1, p. 24; Section 6, p. 27 (Figs. 7, 10, 12b)".into(),
            kind: REPRODUCTION,
            basis: "test",
            paper: TEST_LEVEL,
            ours: *p,
            lo: *p,
            hi: *p,
            distance: *p - TEST_LEVEL,
            unit: "p-value minus the level",
            rule: format!(
                "sum of one-way F statistics over (bridge, load case, class) = {f:.1}, {} permutations within each; p below {TEST_LEVEL}: differs (a speed effect is found); else consistent (none found, which is not proof of none)",
                plan.statistics.permutations
            ),
            verdict,
            required: false,
            biased: None,
        });
    }
    out.extend(tested);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_region_verdict_needs_the_whole_interval() {
        assert_eq!(on_region(1.3, 1.5, 1.25, f64::INFINITY), "agrees");
        assert_eq!(on_region(1.0, 1.2, 1.25, f64::INFINITY), "differs");
        assert_eq!(on_region(1.2, 1.3, 1.25, f64::INFINITY), "inconclusive");
        assert_eq!(on_region(-0.5, 0.5, -0.25, 0.25), "inconclusive");
        assert_eq!(on_region(0.3, 0.5, -0.25, 0.25), "differs");
        assert_eq!(on_region(f64::NAN, 0.5, -0.25, 0.25), "inconclusive");
    }
}

#[cfg(test)]
mod on_data {
    use super::*;
    use crate::engine::{Column, Table};
    use crate::stages::bootstrap::Data;

    /// The paper's design with impact factors made from a shape: IM = class level x span factor
    /// x speed factor x (1 + noise), 20 replicates, deterministic noise of +-20 %.
    fn data(speed_factor: impl Fn(f64) -> f64, span_factor: impl Fn(u32) -> f64) -> (Plan, Table) {
        let plan = Plan::parse(include_str!("../../pipeline.toml"), std::path::Path::new("pipeline.toml")).unwrap();
        let (mut b, mut l, mut s, mut c, mut im) = (vec![], vec![], vec![], vec![], vec![]);
        let mut k = 0u64;
        for &bridge in &plan.design.main_bridges {
            for &lc in &plan.design.load_cases {
                for &speed in &plan.design.speeds_kmh {
                    for (ci, class) in ["very_good", "good", "average", "poor", "very_poor"].iter().enumerate() {
                        for _ in 0..20 {
                            k += 1;
                            let noise = 0.2 * (((k * 2654435761) % 1000) as f64 / 500.0 - 1.0);
                            b.push(bridge as i64);
                            l.push(lc as i64);
                            s.push(speed);
                            c.push(class.to_string());
                            im.push(0.1 * 2f64.powi(ci as i32) * span_factor(bridge) * speed_factor(speed) * (1.0 + noise));
                        }
                    }
                }
            }
        }
        let t = Table::new()
            .with("bridge", Column::I64(b))
            .with("load_case", Column::I64(l))
            .with("speed_kmh", Column::F64(s))
            .with("road_class", Column::Str(c))
            .with("im", Column::F64(im));
        (plan, t)
    }

    fn stat(out: &[(Key, f64)], name: &str) -> f64 {
        out.iter().find(|(k, _)| k.statistic == name && k.road_class.is_empty() && k.speed_kmh.is_nan()).unwrap().1
    }

    #[test]
    fn the_trend_statistics_recover_a_designed_u_and_span_effect() {
        // A U in speed (max/min 2), bridge 1 twice bridge 2, bridges 2-5 flat.
        let u = |v: f64| 1.0 + ((v - 75.0) / 45.0).powi(2);
        let (plan, t) = data(u, |b| if b == 1 { 2.0 } else { 1.0 });
        let d = Data::new(&t).unwrap();
        let cases = d.observed();
        let out = statistics(&plan, &cases, "1-5");
        assert!((stat(&out, "speed_ratio") - 2.0).abs() < 0.05, "{}", stat(&out, "speed_ratio"));
        assert!((stat(&out, "span_drop") - 2.0).abs() < 0.05, "{}", stat(&out, "span_drop"));
        assert!(stat(&out, "span_change").abs() < 0.02, "{}", stat(&out, "span_change"));
        assert!((stat(&out, "roughness_min_ratio") - 2.0).abs() < 0.1, "{}", stat(&out, "roughness_min_ratio"));
        assert_eq!(stat(&out, "shortest_largest_share"), 1.0);
        let tests = speed_tests(&plan, &cases);
        assert_eq!(tests.len(), 6);
        assert!(tests.iter().all(|t| t.2 <= 0.01), "{tests:?}");
    }

    #[test]
    fn a_flat_design_shows_no_speed_or_span_effect() {
        let (plan, t) = data(|_| 1.0, |_| 1.0);
        let d = Data::new(&t).unwrap();
        let cases = d.observed();
        let out = statistics(&plan, &cases, "1-5");
        assert!(stat(&out, "speed_ratio") < 1.1, "{}", stat(&out, "speed_ratio"));
        assert!((stat(&out, "span_drop") - 1.0).abs() < 0.1);
        let pooled = speed_tests(&plan, &cases).into_iter().find(|t| t.0.is_empty()).unwrap();
        assert!(pooled.2 > 0.05, "{pooled:?}");
    }
}
