//! The mean impact factors on one (re)sample of the replicates: every case's mean, the class
//! means of Fig. 12 against AASHTO, Load Case I's largest case mean per class (Section 5.1's
//! bounds), the share of the cases whose mean has a COV below 10 % (Section 5), and Fig. 12's
//! means against span, speed and class.

use ::plan::Plan;
use ::road::RoadClass;

use crate::bootstrap::Statistics;
use crate::distribution::label;
use crate::sample::{mean, rough_classes, Case, Key, LoadCases, Statistic, Values};

/// The means' statistics.
pub struct Means;

impl Statistics for Means {
    fn statistics(&self, plan: &Plan, cases: &Values, out: &mut Vec<(Key, f64)>) {
        let classes = rough_classes(&plan.design.road_classes);
        let main = &plan.design.main_bridges;
        let main_label = label(main);
        for (c, v) in cases {
            let key = Key::new(Statistic::CaseMean, &c.bridge.to_string()).load_case(c.load_case).speed(c.speed_kmh).class(c.class);
            out.push((key, mean(v)));
        }
        for &class in &classes {
            let v: Vec<f64> = cases
                .iter()
                .filter(|(c, _)| main.contains(&c.bridge) && LoadCases::Both.holds(c.load_case) && c.class == class)
                .flat_map(|(_, v)| v.iter().copied())
                .collect();
            out.push((Key::new(Statistic::ClassMean, &main_label).class(class), mean(&v)));
            let top = cases
                .iter()
                .filter(|(c, _)| main.contains(&c.bridge) && c.load_case == 1 && c.class == class)
                .map(|(_, v)| mean(v))
                .fold(f64::NEG_INFINITY, f64::max);
            out.push((Key::new(Statistic::LargestCaseMean, &main_label).load_case(1).class(class), top));
        }
        let main_cases: Vec<&Vec<f64>> = cases.iter().filter(|(c, _)| main.contains(&c.bridge)).map(|(_, v)| v).collect();
        let below = main_cases
            .iter()
            .filter(|v| {
                let (m, sd) = ::stats::dist::moments(v);
                sd / (v.len() as f64).sqrt() / m < 0.10
            })
            .count();
        out.push((Key::new(Statistic::CovFraction, &main_label), below as f64 / main_cases.len().max(1) as f64));
        fig12(plan, cases, &classes, &main_label, out);
    }
}

/// Fig. 12's means with their intervals: `mean_im` of the cases of one main bridge (against
/// span) or of the main group at one speed (against speed) or at every speed (against class),
/// for each load case and both, and each class and every class.
fn fig12(plan: &Plan, cases: &Values, classes: &[RoadClass], main_label: &str, out: &mut Vec<(Key, f64)>) {
    let main = &plan.design.main_bridges;
    let lcs: Vec<LoadCases> = plan.design.load_cases.iter().map(|&lc| LoadCases::One(lc)).chain(std::iter::once(LoadCases::Both)).collect();
    let class_sets: Vec<Option<RoadClass>> = std::iter::once(None).chain(classes.iter().map(|c| Some(*c))).collect();
    let in_class = |c: &Case, class: Option<RoadClass>| class.map_or_else(|| classes.contains(&c.class), |k| c.class == k);
    let of = |f: &dyn Fn(&Case) -> bool| {
        let v: Vec<f64> = cases.iter().filter(|(c, _)| f(c)).flat_map(|(_, v)| v.iter().copied()).collect();
        if v.is_empty() {
            f64::NAN
        } else {
            mean(&v)
        }
    };
    for &lc in &lcs {
        for &class in &class_sets {
            let key = |bridges: &str| Key::new(Statistic::MeanIm, bridges).load_cases(lc).classes(class);
            // One main bridge is its own group: its row is the group's below (one key, one row).
            for &b in main.iter().filter(|_| main.len() > 1) {
                let m = of(&|c| c.bridge == b && lc.holds(c.load_case) && in_class(c, class));
                out.push((key(&b.to_string()), m));
            }
            for &v in &plan.design.speeds_kmh {
                let m = of(&|c| main.contains(&c.bridge) && c.speed_kmh == v && lc.holds(c.load_case) && in_class(c, class));
                out.push((key(main_label).speed(v), m));
            }
            let m = of(&|c| main.contains(&c.bridge) && lc.holds(c.load_case) && in_class(c, class));
            out.push((key(main_label), m));
        }
    }
}
