//! The bootstrap over the replicates: every statistic of a list of [`Statistics`] providers on
//! the identity sample (the estimate) and on resamples that draw each case's replicates with
//! replacement (`stats::bootstrap`), seeded from the master seed, giving each number's interval.

use rayon::prelude::*;

use ::engine::{Column, Table};
use ::plan::Plan;
use ::stats::bootstrap::{identity, interval, intervals, resample, share_below};

use crate::sample::{Bias, Data, Key, Statistic, Values};

/// The random stream of the resamples (named after the report stage, which runs them).
const STREAM: &str = "report";

/// A provider of statistics: what it computes on one (re)sample of the cases, appended to
/// `out` in a fixed order (the same keys on every sample).
pub trait Statistics: Sync {
    fn statistics(&self, plan: &Plan, cases: &Values, out: &mut Vec<(Key, f64)>);
}

/// Every provider's statistics on the sample `idx` (rows of `data`, case by case as
/// `stats::bootstrap` draws them), in provider order.
pub fn statistics(plan: &Plan, data: &Data, idx: &[usize], providers: &[&dyn Statistics]) -> Vec<(Key, f64)> {
    let cases = data.values(idx);
    let mut out = Vec::new();
    for p in providers {
        p.statistics(plan, &cases, &mut out);
    }
    out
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
    pub fn run(plan: &Plan, data: &Data, providers: &[&dyn Statistics]) -> Bootstrapped {
        let rows = data.rows();
        let base = statistics(plan, data, &identity(&rows), providers);
        let n = plan.statistics.bootstrap_resamples;
        let draws: Vec<Vec<f64>> = (0..n)
            .into_par_iter()
            .map(|k| {
                let mut r = ::rng::stream(plan.seed, STREAM, &format!("bootstrap resample {k}"));
                statistics(plan, data, &resample(&rows, &mut r), providers).into_iter().map(|(_, v)| v).collect()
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
    pub fn biased_at(&self, key: &Key) -> Option<Bias> {
        self.position(key).filter(|&i| self.biased(i)).map(|i| Bias { share_below: self.share_below[i], percentile: self.percentile[i] })
    }

    /// The median share of the resamples below the estimate over the statistics named (of one
    /// distribution, if given), with how many there are (NaN shares left out).
    pub fn median_share_below(&self, statistics: &[Statistic], distribution: Option<::stats::Family>) -> (f64, usize) {
        let mut v: Vec<f64> = (0..self.keys.len())
            .filter(|&i| statistics.contains(&self.keys[i].statistic) && distribution.is_none_or(|d| self.keys[i].distribution == Some(d)))
            .map(|i| self.share_below[i])
            .filter(|s| !s.is_nan())
            .collect();
        v.sort_by(f64::total_cmp);
        (::stats::bootstrap::quantile(&v, 0.5), v.len())
    }

    fn position(&self, key: &Key) -> Option<usize> {
        self.keys.iter().position(|k| k == key)
    }

    /// The estimate and interval of a statistic.
    pub fn get(&self, key: &Key) -> Option<(f64, f64, f64)> {
        self.position(key).map(|i| (self.estimate[i], self.lo[i], self.hi[i]))
    }

    pub fn table(&self) -> Table {
        use columns::*;
        let k = &self.keys;
        Table::new()
            .with(STATISTIC, Column::Str(k.iter().map(|k| k.statistic.name().to_string()).collect()))
            .with(BRIDGES, Column::Str(k.iter().map(|k| k.bridges.clone()).collect()))
            .with(LOAD_CASE, Column::I64(k.iter().map(|k| k.load_case.code()).collect()))
            .with(SPEED_KMH, Column::F64(k.iter().map(|k| k.speed_kmh.unwrap_or(f64::NAN)).collect()))
            .with(ROAD_CLASS, Column::Str(k.iter().map(|k| k.road_class.map_or("", |c| c.name()).to_string()).collect()))
            .with(DISTRIBUTION, Column::Str(k.iter().map(|k| k.distribution.map_or("", |d| d.name()).to_string()).collect()))
            .with(ESTIMATE, Column::F64(self.estimate.clone()))
            .with(LO, Column::F64(self.lo.clone()))
            .with(HI, Column::F64(self.hi.clone()))
            .with(SHARE_BELOW, Column::F64(self.share_below.clone()))
            .with(LO_PERCENTILE, Column::F64(self.percentile.iter().map(|p| p.0).collect()))
            .with(HI_PERCENTILE, Column::F64(self.percentile.iter().map(|p| p.1).collect()))
            .with(BIASED, Column::Bool((0..k.len()).map(|i| self.biased(i)).collect()))
            .with(LEVEL, Column::F64(vec![self.level; k.len()]))
            .with(RESAMPLES, Column::I64(vec![self.resamples as i64; k.len()]))
    }
}

/// The column names of `bootstrap.parquet` (the report stage's `bootstrap` output).
pub mod columns {
    pub use crate::distribution::columns::{BRIDGES, DISTRIBUTION};
    pub use crate::impact::columns::{LOAD_CASE, ROAD_CLASS, SPEED_KMH};
    /// [`super::Statistic::name`].
    pub const STATISTIC: &str = "statistic";
    pub const ESTIMATE: &str = "estimate";
    pub const LO: &str = "lo";
    pub const HI: &str = "hi";
    pub const SHARE_BELOW: &str = "share_below";
    pub const LO_PERCENTILE: &str = "lo_percentile";
    pub const HI_PERCENTILE: &str = "hi_percentile";
    pub const BIASED: &str = "biased";
    pub const LEVEL: &str = "level";
    pub const RESAMPLES: &str = "resamples";
}
