//! The statistics that the reproduction checks compare with the paper, computed from the impact
//! factors of one (re)sample of the replicates: the chi-square statistics of Tables 3-4 and of
//! the bridge groups (Section 6), the confidence levels of Table 5, the exceedance counts of
//! Table 6 and the case means. On the identity resample they are the distribution and
//! confidence stages' own numbers (the report checks this); on bootstrap resamples
//! (`stats::bootstrap`) they give each number's interval.

use rayon::prelude::*;

use super::distribution::{chi_square_of, groups, label};
use crate::codes::proposed;
use crate::engine::{Column, StageError, Table};
use crate::plan::Plan;
use crate::road::RoadClass;
use crate::stats::bootstrap::{identity, interval, intervals, resample, share_below};
use crate::stats::{fit, Family};

/// The random stream of the resamples (named after the report stage, which runs them).
const STREAM: &str = "report";

/// What a statistic is and which cell it belongs to.
#[derive(Debug, Clone, PartialEq)]
pub struct Key {
    /// `chi2`, `chi2_group`, `confidence`, `exceedances`, `case_mean`, `class_mean`,
    /// `largest_case_mean`, `cov_fraction`, and the trends' (`stages::trends`): `speed_curve`,
    /// `speed_ratio`, `span_drop`, `span_change`, `roughness_min_ratio`,
    /// `shortest_largest_share`; Fig. 12's `mean_im`.
    pub statistic: &'static str,
    pub bridges: String,
    /// 0: both load cases.
    pub load_case: i64,
    /// NaN: every speed.
    pub speed_kmh: f64,
    /// "": every class.
    pub road_class: String,
    /// "": no distribution.
    pub distribution: String,
}

/// A case: (bridge, load case, speed, class, its rows).
pub type Case = (u32, u8, f64, String, Vec<usize>);

/// The impact factors, grouped into cases (bridge, load case, speed, class) in the order of
/// the table; each case lists its rows (the replicates).
pub struct Data {
    im: Vec<f64>,
    cases: Vec<Case>,
}

impl Data {
    pub fn new(t: &Table) -> Result<Data, StageError> {
        let (b, l, s, c, im) = (t.i64s("bridge")?, t.i64s("load_case")?, t.f64s("speed_kmh")?, t.strs("road_class")?, t.f64s("im")?);
        let mut cases: Vec<Case> = Vec::new();
        for i in 0..t.height() {
            let k = (b[i] as u32, l[i] as u8, s[i], c[i].clone());
            match cases.iter_mut().rev().find(|x| (x.0, x.1, x.2.to_bits(), &x.3) == (k.0, k.1, k.2.to_bits(), &k.3)) {
                Some(x) => x.4.push(i),
                None => cases.push((k.0, k.1, k.2, k.3, vec![i])),
            }
        }
        Ok(Data { im: im.to_vec(), cases })
    }

    fn rows(&self) -> Vec<Vec<usize>> {
        self.cases.iter().map(|c| c.4.clone()).collect()
    }

    /// The cases with the values of the sample `idx` (rows, case by case as `stats::bootstrap`
    /// draws them).
    pub fn values(&self, idx: &[usize]) -> Vec<(&Case, Vec<f64>)> {
        let mut at = 0;
        self.cases
            .iter()
            .map(|c| {
                let v = idx[at..at + c.4.len()].iter().map(|&i| self.im[i]).collect();
                at += c.4.len();
                (c, v)
            })
            .collect()
    }

    /// The cases with their own values.
    pub fn observed(&self) -> Vec<(&Case, Vec<f64>)> {
        self.values(&identity(&self.rows()))
    }
}

/// Every statistic on the sample `idx` (rows of `data`, case by case as `stats::bootstrap`
/// draws them).
pub fn statistics(plan: &Plan, data: &Data, idx: &[usize]) -> Vec<(Key, f64)> {
    let st = &plan.statistics;
    let cases = data.values(idx);
    let sample = |ids: &[u32], lc: u8, class: &str| -> Vec<f64> {
        cases.iter().filter(|(c, _)| ids.contains(&c.0) && c.1 == lc && c.3 == class).flat_map(|(_, v)| v.iter().copied()).collect()
    };
    let key = |statistic, bridges: &str, load_case: i64, speed_kmh: f64, road_class: &str, distribution: &str| Key {
        statistic,
        bridges: bridges.into(),
        load_case,
        speed_kmh,
        road_class: road_class.into(),
        distribution: distribution.into(),
    };
    let classes: Vec<RoadClass> = plan.design.road_classes.iter().copied().filter(|c| *c != RoadClass::Smooth).collect();
    let main = &plan.design.main_bridges;
    let main_label = label(main);
    let mut out = Vec::new();
    let chi2 = |x: &[f64], family| chi_square_of(x, family, st).map_or(f64::NAN, |(c, _)| c.chi2);
    for &lc in &plan.design.load_cases {
        for &class in &classes {
            let x = sample(main, lc, class.name());
            for family in Family::ALL {
                out.push((key("chi2", &main_label, lc as i64, f64::NAN, class.name(), family.name()), chi2(&x, family)));
            }
        }
    }
    let span = |id: u32| plan.bridge(id).map_or(0.0, |b| b.span_m);
    // The Extreme-I fits of Table 5, per group (its shortest span) and class, for the refit.
    let mut table5: Vec<super::refit::GroupFits> = Vec::new();
    for (name, ids) in groups(&plan.design, &crate::stages::spans(plan)) {
        let l = ids.iter().map(|&b| span(b)).fold(f64::INFINITY, f64::min);
        let mut by_class = Vec::new();
        for &class in &classes {
            let im = proposed(l, plan.confidence.rsi[&class]);
            let mut dists = Vec::new();
            for &lc in &plan.design.load_cases {
                let x = sample(&ids, lc, class.name());
                out.push((key("chi2_group", &name, lc as i64, f64::NAN, class.name(), Family::ExtremeI.name()), chi2(&x, Family::ExtremeI)));
                if lc == 1 || lc == 2 {
                    dists.push(fit(Family::ExtremeI, st.fit, &x).ok());
                }
            }
            let levels: Vec<f64> = dists.iter().map(|d| d.as_ref().map_or(f64::NAN, |d| d.cdf(im))).collect();
            out.push((
                key("confidence", &name, 0, f64::NAN, class.name(), Family::ExtremeI.name()),
                levels.iter().sum::<f64>() / levels.len() as f64,
            ));
            by_class.push((class, dists));
        }
        table5.push(super::refit::GroupFits { name, span_m: l, by_class });
    }
    out.extend(super::refit::statistics(plan, &table5, &main_label));
    for &b in &plan.design.validation_bridges {
        for &lc in &plan.design.load_cases {
            for &class in &classes {
                let im = proposed(span(b), plan.confidence.rsi[&class]);
                let n = sample(&[b], lc, class.name()).iter().filter(|v| **v > im).count();
                out.push((key("exceedances", &b.to_string(), lc as i64, f64::NAN, class.name(), ""), n as f64));
            }
        }
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    for (c, v) in &cases {
        out.push((key("case_mean", &c.0.to_string(), c.1 as i64, c.2, &c.3, ""), mean(v)));
    }
    for &class in &classes {
        let v: Vec<f64> = cases
            .iter()
            .filter(|(c, _)| main.contains(&c.0) && (c.1 == 1 || c.1 == 2) && c.3 == class.name())
            .flat_map(|(_, v)| v.iter().copied())
            .collect();
        out.push((key("class_mean", &main_label, 0, f64::NAN, class.name(), ""), mean(&v)));
        let top = cases
            .iter()
            .filter(|(c, _)| main.contains(&c.0) && c.1 == 1 && c.3 == class.name())
            .map(|(_, v)| mean(v))
            .fold(f64::NEG_INFINITY, f64::max);
        out.push((key("largest_case_mean", &main_label, 1, f64::NAN, class.name(), ""), top));
    }
    let main_cases: Vec<&Vec<f64>> = cases.iter().filter(|(c, _)| main.contains(&c.0)).map(|(_, v)| v).collect();
    let below = main_cases
        .iter()
        .filter(|v| {
            let (m, sd) = crate::stats::dist::moments(v);
            sd / (v.len() as f64).sqrt() / m < 0.10
        })
        .count();
    out.push((key("cov_fraction", &main_label, 0, f64::NAN, "", ""), below as f64 / main_cases.len().max(1) as f64));
    // Fig. 12's means with their intervals: `mean_im` of the cases of one main bridge (against
    // span) or of the main group at one speed (against speed) or at every speed (against class),
    // for each load case (0: both) and class ("": every class).
    let lcs: Vec<u8> = plan.design.load_cases.iter().copied().chain(std::iter::once(0)).collect();
    let class_names: Vec<&str> = std::iter::once("").chain(classes.iter().map(|c| c.name())).collect();
    let in_lc = |c: &Case, lc: u8| if lc == 0 { c.1 == 1 || c.1 == 2 } else { c.1 == lc };
    let in_class = |c: &Case, class: &str| if class.is_empty() { classes.iter().any(|k| k.name() == c.3) } else { c.3 == class };
    let pooled = |f: &dyn Fn(&Case) -> bool| {
        let v: Vec<f64> = cases.iter().filter(|(c, _)| f(c)).flat_map(|(_, v)| v.iter().copied()).collect();
        if v.is_empty() {
            f64::NAN
        } else {
            mean(&v)
        }
    };
    for &lc in &lcs {
        for &class in &class_names {
            // One main bridge is its own group: its row is the group's below (one key, one row).
            for &b in main.iter().filter(|_| main.len() > 1) {
                let m = pooled(&|c| c.0 == b && in_lc(c, lc) && in_class(c, class));
                out.push((key("mean_im", &b.to_string(), lc as i64, f64::NAN, class, ""), m));
            }
            for &v in &plan.design.speeds_kmh {
                let m = pooled(&|c| main.contains(&c.0) && c.2 == v && in_lc(c, lc) && in_class(c, class));
                out.push((key("mean_im", &main_label, lc as i64, v, class, ""), m));
            }
            let m = pooled(&|c| main.contains(&c.0) && in_lc(c, lc) && in_class(c, class));
            out.push((key("mean_im", &main_label, lc as i64, f64::NAN, class, ""), m));
        }
    }
    out.extend(super::trends::statistics(plan, &cases, &main_label));
    out
}

/// A biased bootstrap's numbers (`Bootstrapped::biased`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bias {
    pub share_below: f64,
    /// The plain percentile interval.
    pub percentile: (f64, f64),
}

/// Every statistic with its estimate (the identity sample) and its bootstrap interval.
pub struct Bootstrapped {
    pub keys: Vec<Key>,
    pub estimate: Vec<f64>,
    pub lo: Vec<f64>,
    pub hi: Vec<f64>,
    /// The share of the resamples below the estimate (ties count half).
    pub share_below: Vec<f64>,
    /// The plain percentile interval (no bias correction), for the biased ones' comparison.
    pub percentile: Vec<(f64, f64)>,
    pub resamples: usize,
    pub level: f64,
}

impl Bootstrapped {
    pub fn run(plan: &Plan, data: &Data) -> Bootstrapped {
        let rows = data.rows();
        let base = statistics(plan, data, &identity(&rows));
        let n = plan.statistics.bootstrap_resamples;
        let draws: Vec<Vec<f64>> = (0..n)
            .into_par_iter()
            .map(|k| {
                let mut r = crate::rng::stream(plan.seed, STREAM, &format!("bootstrap resample {k}"));
                statistics(plan, data, &resample(&rows, &mut r)).into_iter().map(|(_, v)| v).collect()
            })
            .collect();
        let (keys, estimate): (Vec<Key>, Vec<f64>) = base.into_iter().unzip();
        let iv = intervals(&draws, &estimate, plan.statistics.bootstrap_level);
        let column = |j: usize| draws.iter().map(|d| d[j]).collect::<Vec<_>>();
        let share_below = (0..estimate.len()).map(|j| share_below(&column(j), estimate[j])).collect();
        let percentile = (0..estimate.len()).map(|j| interval(&column(j), plan.statistics.bootstrap_level)).collect();
        let mut b = Bootstrapped {
            keys,
            estimate,
            lo: iv.iter().map(|i| i.0).collect(),
            hi: iv.iter().map(|i| i.1).collect(),
            share_below,
            percentile,
            resamples: n,
            level: plan.statistics.bootstrap_level,
        };
        // A biased bootstrap's bias-corrected interval ends at the estimate; the percentile
        // interval lies on the resamples' side of it. Neither alone is the interval, so a biased
        // statistic's interval is their hull: a verdict on it holds under both readings.
        for i in 0..b.keys.len() {
            if b.biased(i) {
                b.lo[i] = b.lo[i].min(b.percentile[i].0);
                b.hi[i] = b.hi[i].max(b.percentile[i].1);
            }
        }
        b
    }

    /// Whether statistic `i`'s bootstrap is biased: its estimate lies outside the central
    /// percentile interval of its own resamples (fewer than (1 - level)/2 of them on one side),
    /// so the bias-corrected interval ends at the estimate instead of holding it inside.
    pub fn biased(&self, i: usize) -> bool {
        let a = (1.0 - self.level) / 2.0;
        let s = self.share_below[i];
        !s.is_nan() && (s < a || s > 1.0 - a)
    }

    /// For a biased statistic (`biased`), its share of resamples below the estimate and its
    /// plain percentile interval; None when unbiased or unknown.
    pub fn biased_at(&self, statistic: &str, bridges: &str, load_case: i64, road_class: &str, distribution: &str) -> Option<Bias> {
        self.position(statistic, bridges, load_case, road_class, distribution)
            .filter(|&i| self.biased(i))
            .map(|i| Bias { share_below: self.share_below[i], percentile: self.percentile[i] })
    }

    /// The median share of the resamples below the estimate over the statistics named, with
    /// how many there are (NaN shares left out).
    pub fn median_share_below(&self, statistics: &[&str], distribution: Option<&str>) -> (f64, usize) {
        let mut v: Vec<f64> = (0..self.keys.len())
            .filter(|&i| statistics.contains(&self.keys[i].statistic) && distribution.is_none_or(|d| self.keys[i].distribution == d))
            .map(|i| self.share_below[i])
            .filter(|s| !s.is_nan())
            .collect();
        v.sort_by(f64::total_cmp);
        (crate::stats::bootstrap::quantile(&v, 0.5), v.len())
    }

    fn position(&self, statistic: &str, bridges: &str, load_case: i64, road_class: &str, distribution: &str) -> Option<usize> {
        self.keys.iter().position(|k| {
            k.statistic == statistic
                && k.bridges == bridges
                && k.load_case == load_case
                && k.road_class == road_class
                && k.distribution == distribution
                && k.speed_kmh.is_nan()
        })
    }

    /// The entry of a statistic at one speed (`speed_curve`).
    pub fn get_at_speed(&self, statistic: &str, bridges: &str, speed_kmh: f64, road_class: &str) -> Option<(f64, f64, f64)> {
        self.keys
            .iter()
            .position(|k| k.statistic == statistic && k.bridges == bridges && k.speed_kmh == speed_kmh && k.road_class == road_class)
            .map(|i| (self.estimate[i], self.lo[i], self.hi[i]))
    }

    /// The entry of a statistic.
    pub fn get(&self, statistic: &str, bridges: &str, load_case: i64, road_class: &str, distribution: &str) -> Option<(f64, f64, f64)> {
        self.position(statistic, bridges, load_case, road_class, distribution).map(|i| (self.estimate[i], self.lo[i], self.hi[i]))
    }

    pub fn table(&self) -> Table {
        let k = &self.keys;
        Table::new()
            .with("statistic", Column::Str(k.iter().map(|k| k.statistic.to_string()).collect()))
            .with("bridges", Column::Str(k.iter().map(|k| k.bridges.clone()).collect()))
            .with("load_case", Column::I64(k.iter().map(|k| k.load_case).collect()))
            .with("speed_kmh", Column::F64(k.iter().map(|k| k.speed_kmh).collect()))
            .with("road_class", Column::Str(k.iter().map(|k| k.road_class.clone()).collect()))
            .with("distribution", Column::Str(k.iter().map(|k| k.distribution.clone()).collect()))
            .with("estimate", Column::F64(self.estimate.clone()))
            .with("lo", Column::F64(self.lo.clone()))
            .with("hi", Column::F64(self.hi.clone()))
            .with("share_below", Column::F64(self.share_below.clone()))
            .with("lo_percentile", Column::F64(self.percentile.iter().map(|p| p.0).collect()))
            .with("hi_percentile", Column::F64(self.percentile.iter().map(|p| p.1).collect()))
            .with("biased", Column::Bool((0..k.len()).map(|i| self.biased(i)).collect()))
            .with("level", Column::F64(vec![self.level; k.len()]))
            .with("resamples", Column::I64(vec![self.resamples as i64; k.len()]))
    }
}
