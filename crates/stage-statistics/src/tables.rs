//! The statistics of the paper's tables on one (re)sample of the replicates: the chi-square
//! statistics of Tables 3-4 and of the bridge groups (Section 6), the confidence levels of
//! Table 5 (and the refit of Eq. 11 on the same fits, `refit`), and the exceedance counts of
//! Table 6. On the identity sample they are the distribution and confidence stages' own numbers
//! (the report checks this).

use ::codes::proposed;
use ::plan::Plan;
use ::stats::{fit, Family};

use crate::bootstrap::Statistics;
use crate::distribution::{chi_square_of, groups, label};
use crate::refit::{self, GroupFits};
use crate::sample::{pooled, rough_classes, spans, Key, Statistic, Values};

/// Tables 3-6's statistics.
pub struct Tables;

impl Statistics for Tables {
    fn statistics(&self, plan: &Plan, cases: &Values, out: &mut Vec<(Key, f64)>) {
        let st = &plan.statistics;
        let classes = rough_classes(&plan.design.road_classes);
        let main = &plan.design.main_bridges;
        let main_label = label(main);
        let chi2 = |x: &[f64], family| chi_square_of(x, family, st).map_or(f64::NAN, |(c, _)| c.chi2);
        for &lc in &plan.design.load_cases {
            for &class in &classes {
                let x = pooled(cases, main, lc, class);
                for family in Family::ALL {
                    out.push((Key::new(Statistic::Chi2, &main_label).load_case(lc).class(class).family(family), chi2(&x, family)));
                }
            }
        }
        let span = |id: u32| plan.bridge(id).map_or(0.0, |b| b.span_m);
        // The Extreme-I fits of Table 5, per group (its shortest span) and class, for the refit.
        let mut table5: Vec<GroupFits> = Vec::new();
        for (name, ids) in groups(&plan.design, &spans(plan)) {
            let l = ids.iter().map(|&b| span(b)).fold(f64::INFINITY, f64::min);
            let mut by_class = Vec::new();
            for &class in &classes {
                let im = proposed(l, plan.confidence.rsi[&class]);
                let mut dists = Vec::new();
                for &lc in &plan.design.load_cases {
                    let x = pooled(cases, &ids, lc, class);
                    let key = Key::new(Statistic::Chi2Group, &name).load_case(lc).class(class).family(Family::ExtremeI);
                    out.push((key, chi2(&x, Family::ExtremeI)));
                    if lc == 1 || lc == 2 {
                        dists.push(fit(Family::ExtremeI, st.fit, &x).ok());
                    }
                }
                let levels: Vec<f64> = dists.iter().map(|d| d.as_ref().map_or(f64::NAN, |d| d.cdf(im))).collect();
                let key = Key::new(Statistic::Confidence, &name).class(class).family(Family::ExtremeI);
                out.push((key, levels.iter().sum::<f64>() / levels.len() as f64));
                by_class.push((class, dists));
            }
            table5.push(GroupFits { name, span_m: l, by_class });
        }
        out.extend(refit::statistics(plan, &table5, &main_label));
        for &b in &plan.design.validation_bridges {
            for &lc in &plan.design.load_cases {
                for &class in &classes {
                    let im = proposed(span(b), plan.confidence.rsi[&class]);
                    let n = pooled(cases, &[b], lc, class).iter().filter(|v| **v > im).count();
                    out.push((Key::new(Statistic::Exceedances, &b.to_string()).load_case(lc).class(class), n as f64));
                }
            }
        }
    }
}
