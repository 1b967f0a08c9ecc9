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

use ::codes::REFERENCE_SPAN_M;
use ::plan::Plan;
use ::road::RoadClass;
use ::stats::trend::{max_min_ratio, permutation_test, pooled_curve, relative_change};

use crate::bootstrap::{Bootstrapped, Statistics};
use crate::check::{on_region, Basis, Check, CheckId, Kind, Verdict};
use crate::distribution::label;
use crate::paper::CLASS_COLUMNS;
use crate::sample::{mean, rough_classes, spans, Key, LoadCases, Statistic, Values};

/// A change is "clear" (or "significant", or not "little") from a factor of 1.25 on: 25 %.
pub const CLEAR: f64 = 1.25;
/// The level of the permutation test.
pub const TEST_LEVEL: f64 = 0.05;

/// The rough road classes of the design, smoothest first.
fn classes(plan: &Plan) -> Vec<RoadClass> {
    let mut c = rough_classes(&plan.design.road_classes);
    c.sort_by_key(|c| std::cmp::Reverse(CLASS_COLUMNS.iter().position(|k| k == c)));
    c
}

/// The speed groups of the main bridges: one per (bridge, load case, class) (of one class, or
/// of every class), its cells the speeds in increasing order, each cell its replicates.
pub fn speed_groups(plan: &Plan, cases: &Values, class: Option<RoadClass>) -> Vec<Vec<Vec<f64>>> {
    let mut speeds: Vec<f64> = plan.design.speeds_kmh.clone();
    speeds.sort_by(f64::total_cmp);
    let mut out = Vec::new();
    for &b in &plan.design.main_bridges {
        for &lc in &plan.design.load_cases {
            for c in classes(plan).iter().filter(|c| class.is_none_or(|k| k == **c)) {
                let cells: Vec<Vec<f64>> = speeds
                    .iter()
                    .filter_map(|s| {
                        cases.iter().find(|(k, _)| k.bridge == b && k.load_case == lc && k.speed_kmh == *s && k.class == *c).map(|(_, v)| v.clone())
                    })
                    .collect();
                if cells.len() == speeds.len() && speeds.len() >= 2 {
                    out.push(cells);
                }
            }
        }
    }
    out
}

/// The trends' statistics.
pub struct Trends;

impl Statistics for Trends {
    fn statistics(&self, plan: &Plan, cases: &Values, out: &mut Vec<(Key, f64)>) {
        out.extend(statistics(plan, cases, &label(&plan.design.main_bridges)));
    }
}

/// The trend statistics of one (re)sample of the cases.
pub fn statistics(plan: &Plan, cases: &Values, main_label: &str) -> Vec<(Key, f64)> {
    let mut out = Vec::new();
    let key = |statistic, class: Option<RoadClass>| Key::new(statistic, main_label).classes(class);
    let mut speeds: Vec<f64> = plan.design.speeds_kmh.clone();
    speeds.sort_by(f64::total_cmp);
    let names = classes(plan);
    for class in std::iter::once(None).chain(names.iter().map(|n| Some(*n))) {
        let groups = speed_groups(plan, cases, class);
        if groups.is_empty() {
            continue;
        }
        let curve = pooled_curve(&groups);
        for (s, v) in speeds.iter().zip(&curve) {
            out.push((key(Statistic::SpeedCurve, class).speed(*s), *v));
        }
        out.push((key(Statistic::SpeedRatio, class), max_min_ratio(&curve)));
    }
    // The span: bridge means per class (both load cases, every speed).
    let spans = spans(plan);
    let mut main: Vec<(u32, f64)> = plan.design.main_bridges.iter().map(|b| (*b, spans.get(*b))).collect();
    main.sort_by(|a, b| a.1.total_cmp(&b.1));
    let bridge_mean = |b: u32, class: RoadClass| {
        let v: Vec<f64> = cases
            .iter()
            .filter(|(k, _)| k.bridge == b && LoadCases::Both.holds(k.load_case) && k.class == class)
            .flat_map(|(_, v)| v.iter().copied())
            .collect();
        mean(&v)
    };
    let long: Vec<(u32, f64)> = main.iter().copied().filter(|b| b.1 >= REFERENCE_SPAN_M).collect();
    let shortest = main.first().copied().filter(|b| b.1 < REFERENCE_SPAN_M);
    let (mut drops, mut changes) = (Vec::new(), Vec::new());
    for &class in &names {
        if let (Some(s), Some(l)) = (shortest, long.first()) {
            let d = bridge_mean(s.0, class) / bridge_mean(l.0, class);
            drops.push(d);
            out.push((key(Statistic::SpanDrop, Some(class)), d));
        }
        if long.len() >= 2 {
            let x: Vec<f64> = long.iter().map(|b| b.1).collect();
            let y: Vec<f64> = long.iter().map(|b| bridge_mean(b.0, class)).collect();
            let c = relative_change(&x, &y);
            changes.push(c);
            out.push((key(Statistic::SpanChange, Some(class)), c));
        }
    }
    if !drops.is_empty() {
        out.push((key(Statistic::SpanDrop, None), mean(&drops)));
    }
    if !changes.is_empty() {
        out.push((key(Statistic::SpanChange, None), mean(&changes)));
    }
    // Roughness: the smallest ratio of a class mean to the next smoother class's.
    let class_mean = |class: RoadClass| {
        let v: Vec<f64> = cases
            .iter()
            .filter(|(k, _)| plan.design.main_bridges.contains(&k.bridge) && LoadCases::Both.holds(k.load_case) && k.class == class)
            .flat_map(|(_, v)| v.iter().copied())
            .collect();
        mean(&v)
    };
    if names.len() >= 2 {
        let m: Vec<f64> = names.iter().map(|c| class_mean(*c)).collect();
        let r = m.windows(2).map(|w| w[1] / w[0]).fold(f64::INFINITY, f64::min);
        out.push((key(Statistic::RoughnessMinRatio, None), r));
    }
    // The shortest bridge's share of the cells where it has the largest case mean.
    if let Some(s) = shortest.filter(|_| main.len() >= 2) {
        let (mut cells, mut largest) = (0usize, 0usize);
        for &lc in &plan.design.load_cases {
            for &sp in &speeds {
                for &class in &names {
                    let m: Vec<(u32, f64)> = main
                        .iter()
                        .filter_map(|b| {
                            cases
                                .iter()
                                .find(|(k, _)| k.bridge == b.0 && k.load_case == lc && k.speed_kmh == sp && k.class == class)
                                .map(|(_, v)| (b.0, mean(v)))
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
            out.push((key(Statistic::ShortestLargestShare, None), largest as f64 / cells as f64));
        }
    }
    out
}

/// A permutation test of "no speed effect": of one class, or of every class (None).
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedTest {
    pub class: Option<RoadClass>,
    /// The sum of one-way F statistics.
    pub f: f64,
    pub p: f64,
}

/// The permutation tests of "no speed effect", pooled and per class.
pub fn speed_tests(plan: &Plan, cases: &Values) -> Vec<SpeedTest> {
    let names = classes(plan);
    std::iter::once(None)
        .chain(names.iter().map(|n| Some(*n)))
        .filter_map(|class| {
            let groups = speed_groups(plan, cases, class);
            let label = class.map_or("", |c| c.name());
            let mut r = ::rng::stream(plan.seed, "report", &format!("speed permutation test {label}"));
            (!groups.is_empty()).then(|| {
                let (f, p) = permutation_test(&groups, plan.statistics.permutations, &mut r);
                SpeedTest { class, f, p }
            })
        })
        .collect()
}

/// "every class" or the class in words.
fn of(class: Option<RoadClass>) -> String {
    class.map_or_else(|| "every class".to_string(), |c| c.name().replace('_', " "))
}

/// The trend checks: each statement of the paper, pooled and per class where it is per class.
pub fn checks(plan: &Plan, boot: &Bootstrapped, tests: &[SpeedTest]) -> Vec<Check> {
    let main = label(&plan.design.main_bridges);
    let mut out = Vec::new();
    // Each statement's check, from the bootstrap entry of its statistic (none: no check).
    let mut add = |id: CheckId, statistic, class: Option<RoadClass>, name: String, source: &str, threshold: f64, rule: String, region: (f64, f64)| {
        let key = Key::new(statistic, &main).classes(class);
        let Some((ours, lo, hi)) = boot.get(&key) else { return };
        out.push(Check {
            id,
            name,
            source: source.into(),
            kind: Kind::Reproduction,
            basis: Basis::Statement,
            paper: threshold,
            ours,
            lo,
            hi,
            distance: ours - threshold,
            unit: "difference from the threshold",
            rule,
            verdict: on_region(lo, hi, region.0, region.1),
            required: false,
            biased: boot.biased_at(&key),
        })
    };
    let classes: Vec<Option<RoadClass>> = std::iter::once(None).chain(classes(plan).into_iter().map(Some)).collect();
    for &c in &classes {
        add(
            CheckId::SpeedRatio(c),
            Statistic::SpeedRatio,
            c,
            format!("speed: largest over smallest normalised case mean, {}", of(c)),
            "Section 5.1, p. 24; Section 6, p. 27 (Figs. 7, 10, 12b)",
            CLEAR,
            format!("\"no clear trend with speed\": the curve's max/min below {CLEAR}"),
            (0.0, CLEAR),
        );
    }
    for &c in &classes {
        add(
            CheckId::SpanDrop(c),
            Statistic::SpanDrop,
            c,
            format!("span: mean IM of the shortest bridge over the first at or past 16.76 m, {}", of(c)),
            "Section 6, p. 27 (Fig. 12a)",
            CLEAR,
            format!("\"a significant decrease from 9.14 m to 16.76 m\": the ratio above {CLEAR}"),
            (CLEAR, f64::INFINITY),
        );
    }
    let little = CLEAR - 1.0;
    for &c in &classes {
        add(
            CheckId::SpanChange(c),
            Statistic::SpanChange,
            c,
            format!("span: relative change of the mean IM across the spans past 16.76 m, {}", of(c)),
            "Section 6, p. 27 (Fig. 12a)",
            little,
            format!("\"does not change significantly\": slope x span range / mean within +-{little}"),
            (-little, little),
        );
    }
    add(
        CheckId::RoughnessMinRatio,
        Statistic::RoughnessMinRatio,
        None,
        "roughness: smallest ratio of a class mean IM to the next smoother class's".into(),
        "Section 5.1, p. 24 (Figs. 7, 10, 12c)",
        1.0,
        "\"the average impact factors increase as the road surface condition becomes worse\": every ratio above 1".into(),
        (1.0, f64::INFINITY),
    );
    add(
        CheckId::ShortestLargestShare,
        Statistic::ShortestLargestShare,
        None,
        "span: share of (load case, speed, class) cells where the shortest bridge has the largest case mean".into(),
        "Section 5.1, p. 24",
        0.5,
        "\"most of the time Bridge 1 seems to produce the largest impact factors\": the share above one half".into(),
        (0.5, f64::INFINITY),
    );
    for t in tests {
        out.push(Check {
            id: CheckId::SpeedTest(t.class),
            name: format!("speed: permutation test of no speed effect, {}", of(t.class)),
            source: "Section 5.1, p. 24; Section 6, p. 27 (Figs. 7, 10, 12b)".into(),
            kind: Kind::Reproduction,
            basis: Basis::Test,
            paper: TEST_LEVEL,
            ours: t.p,
            lo: t.p,
            hi: t.p,
            distance: t.p - TEST_LEVEL,
            unit: "p-value minus the level",
            rule: format!(
                "sum of one-way F statistics over (bridge, load case, class) = {:.1}, {} permutations within each; p below {TEST_LEVEL}: differs (a speed effect is found); else consistent (none found, which is not proof of none)",
                t.f, plan.statistics.permutations
            ),
            verdict: if t.p < TEST_LEVEL { Verdict::Differs } else { Verdict::Consistent },
            required: false,
            biased: None,
        });
    }
    out
}

#[cfg(test)]
mod on_data {
    use super::*;
    use crate::sample::Data;
    use ::engine::{Column, Table};

    /// The paper's design with impact factors made from a shape: IM = class level x span factor
    /// x speed factor x (1 + noise), 20 replicates, deterministic noise of +-20 %.
    fn data(speed_factor: impl Fn(f64) -> f64, span_factor: impl Fn(u32) -> f64) -> (Plan, Table) {
        let plan = Plan::parse(include_str!("../../../pipeline.toml"), std::path::Path::new("pipeline.toml")).unwrap();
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

    fn stat(out: &[(Key, f64)], name: Statistic) -> f64 {
        out.iter().find(|(k, _)| k.statistic == name && k.road_class.is_none() && k.speed_kmh.is_none()).unwrap().1
    }

    #[test]
    fn the_trend_statistics_recover_a_designed_u_and_span_effect() {
        // A U in speed (max/min 2), bridge 1 twice bridge 2, bridges 2-5 flat.
        let u = |v: f64| 1.0 + ((v - 75.0) / 45.0).powi(2);
        let (plan, t) = data(u, |b| if b == 1 { 2.0 } else { 1.0 });
        let d = Data::new(&t).unwrap();
        let cases = d.observed();
        let out = statistics(&plan, &cases, "1-5");
        assert!((stat(&out, Statistic::SpeedRatio) - 2.0).abs() < 0.05, "{}", stat(&out, Statistic::SpeedRatio));
        assert!((stat(&out, Statistic::SpanDrop) - 2.0).abs() < 0.05, "{}", stat(&out, Statistic::SpanDrop));
        assert!(stat(&out, Statistic::SpanChange).abs() < 0.02, "{}", stat(&out, Statistic::SpanChange));
        assert!((stat(&out, Statistic::RoughnessMinRatio) - 2.0).abs() < 0.1, "{}", stat(&out, Statistic::RoughnessMinRatio));
        assert_eq!(stat(&out, Statistic::ShortestLargestShare), 1.0);
        let tests = speed_tests(&plan, &cases);
        assert_eq!(tests.len(), 6);
        assert!(tests.iter().all(|t| t.p <= 0.01), "{tests:?}");
    }

    #[test]
    fn a_flat_design_shows_no_speed_or_span_effect() {
        let (plan, t) = data(|_| 1.0, |_| 1.0);
        let d = Data::new(&t).unwrap();
        let cases = d.observed();
        let out = statistics(&plan, &cases, "1-5");
        assert!(stat(&out, Statistic::SpeedRatio) < 1.1, "{}", stat(&out, Statistic::SpeedRatio));
        assert!((stat(&out, Statistic::SpanDrop) - 1.0).abs() < 0.1);
        let pooled = speed_tests(&plan, &cases).into_iter().find(|t| t.class.is_none()).unwrap();
        assert!(pooled.p > 0.05, "{pooled:?}");
    }
}
