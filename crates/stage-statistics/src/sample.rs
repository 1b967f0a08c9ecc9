//! The data model of the statistics: the impact factors grouped into cases ([`Data`], [`Case`]),
//! and the typed key of a statistic ([`Key`], [`Statistic`]) under which the bootstrap keeps
//! its estimate and interval (`bootstrap.parquet`, one row a key).

use ::engine::{StageError, Table};
use ::plan::Plan;
use ::road::RoadClass;
use ::stats::bootstrap::identity;
use ::stats::Family;
use ::study::Spans;

use crate::impact::columns as im;

/// What a statistic is. Its name is the `statistic` column of `bootstrap.parquet`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Statistic {
    /// Tables 3-4: the chi-square statistic of a family on the main bridges.
    Chi2,
    /// Section 6: the Extreme-I chi-square of a bridge group.
    Chi2Group,
    /// Table 5: the confidence level of the proposed IM, averaged over the load cases.
    Confidence,
    /// Table 6: the impact factors above the proposed IM.
    Exceedances,
    CaseMean,
    ClassMean,
    LargestCaseMean,
    /// The share of the main cases whose mean has a COV below 10 %.
    CovFraction,
    /// Fig. 12's means.
    MeanIm,
    /// The refit of Eq. (11) (`refit`).
    DesignValue,
    RefitRsi,
    RefitSlope,
    RefitConfidence,
    /// The trends (`trends`).
    SpeedCurve,
    SpeedRatio,
    SpanDrop,
    SpanChange,
    RoughnessMinRatio,
    ShortestLargestShare,
}

impl Statistic {
    pub fn name(self) -> &'static str {
        match self {
            Statistic::Chi2 => "chi2",
            Statistic::Chi2Group => "chi2_group",
            Statistic::Confidence => "confidence",
            Statistic::Exceedances => "exceedances",
            Statistic::CaseMean => "case_mean",
            Statistic::ClassMean => "class_mean",
            Statistic::LargestCaseMean => "largest_case_mean",
            Statistic::CovFraction => "cov_fraction",
            Statistic::MeanIm => "mean_im",
            Statistic::DesignValue => "design_value",
            Statistic::RefitRsi => "refit_rsi",
            Statistic::RefitSlope => "refit_slope",
            Statistic::RefitConfidence => "refit_confidence",
            Statistic::SpeedCurve => "speed_curve",
            Statistic::SpeedRatio => "speed_ratio",
            Statistic::SpanDrop => "span_drop",
            Statistic::SpanChange => "span_change",
            Statistic::RoughnessMinRatio => "roughness_min_ratio",
            Statistic::ShortestLargestShare => "shortest_largest_share",
        }
    }
}

/// Which load cases a statistic pools.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoadCases {
    One(u8),
    /// Load Cases I and II together.
    Both,
}

impl LoadCases {
    /// The `load_case` column's value: the case, or 0 for both.
    pub fn code(self) -> i64 {
        match self {
            LoadCases::One(lc) => lc as i64,
            LoadCases::Both => 0,
        }
    }

    /// Whether a case of load case `lc` is in.
    pub fn holds(self, lc: u8) -> bool {
        match self {
            LoadCases::One(l) => l == lc,
            LoadCases::Both => lc == 1 || lc == 2,
        }
    }
}

/// What a statistic is and which cell it belongs to. Built by [`Key::new`] and its setters;
/// what is not set is "every": every speed, every class, no distribution, both load cases.
#[derive(Debug, Clone, PartialEq)]
pub struct Key {
    pub statistic: Statistic,
    /// The bridge or group label ("1", "2-5").
    pub bridges: String,
    pub load_case: LoadCases,
    /// None: every speed.
    pub speed_kmh: Option<f64>,
    /// None: every class.
    pub road_class: Option<RoadClass>,
    /// None: no distribution.
    pub distribution: Option<Family>,
}

impl Key {
    pub fn new(statistic: Statistic, bridges: &str) -> Key {
        Key { statistic, bridges: bridges.to_string(), load_case: LoadCases::Both, speed_kmh: None, road_class: None, distribution: None }
    }
    pub fn load_case(self, lc: u8) -> Key {
        Key { load_case: LoadCases::One(lc), ..self }
    }
    pub fn load_cases(self, load_case: LoadCases) -> Key {
        Key { load_case, ..self }
    }
    pub fn speed(self, speed_kmh: f64) -> Key {
        Key { speed_kmh: Some(speed_kmh), ..self }
    }
    pub fn class(self, class: RoadClass) -> Key {
        Key { road_class: Some(class), ..self }
    }
    pub fn classes(self, road_class: Option<RoadClass>) -> Key {
        Key { road_class, ..self }
    }
    pub fn family(self, family: Family) -> Key {
        Key { distribution: Some(family), ..self }
    }
}

/// A case: one (bridge, load case, speed, class), and its rows of the impact-factor table (its
/// replicates).
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    pub bridge: u32,
    pub load_case: u8,
    pub speed_kmh: f64,
    pub class: RoadClass,
    pub rows: Vec<usize>,
}

/// A case with the impact factors of one (re)sample.
pub type Values<'a> = Vec<(&'a Case, Vec<f64>)>;

/// The impact factors, grouped into cases in the order of the table.
pub struct Data {
    im: Vec<f64>,
    cases: Vec<Case>,
}

impl Data {
    pub fn new(t: &Table) -> Result<Data, StageError> {
        let (b, l, s, c, v) = (t.i64s(im::BRIDGE)?, t.i64s(im::LOAD_CASE)?, t.f64s(im::SPEED_KMH)?, t.strs(im::ROAD_CLASS)?, t.f64s(im::IM)?);
        let mut cases: Vec<Case> = Vec::new();
        for i in 0..t.height() {
            let class = RoadClass::from_name(&c[i]).ok_or_else(|| StageError::failed(format!("impact factors: unknown road class {:?}", c[i])))?;
            let same = |x: &Case| (x.bridge, x.load_case, x.speed_kmh.to_bits(), x.class) == (b[i] as u32, l[i] as u8, s[i].to_bits(), class);
            match cases.iter_mut().rev().find(|x| same(x)) {
                Some(x) => x.rows.push(i),
                None => cases.push(Case { bridge: b[i] as u32, load_case: l[i] as u8, speed_kmh: s[i], class, rows: vec![i] }),
            }
        }
        Ok(Data { im: v.to_vec(), cases })
    }

    /// Each case's rows, in case order: what `stats::bootstrap` resamples.
    pub fn rows(&self) -> Vec<Vec<usize>> {
        self.cases.iter().map(|c| c.rows.clone()).collect()
    }

    /// The cases with the values of the sample `idx` (rows, case by case as `stats::bootstrap`
    /// draws them).
    pub fn values(&self, idx: &[usize]) -> Values<'_> {
        let mut at = 0;
        self.cases
            .iter()
            .map(|c| {
                let v = idx[at..at + c.rows.len()].iter().map(|&i| self.im[i]).collect();
                at += c.rows.len();
                (c, v)
            })
            .collect()
    }

    /// The cases with their own values.
    pub fn observed(&self) -> Values<'_> {
        self.values(&identity(&self.rows()))
    }
}

/// The impact factors of the cases of `bridges`, load case `lc` and `class`, pooled.
pub fn pooled(cases: &[(&Case, Vec<f64>)], bridges: &[u32], lc: u8, class: RoadClass) -> Vec<f64> {
    cases.iter().filter(|(c, _)| bridges.contains(&c.bridge) && c.load_case == lc && c.class == class).flat_map(|(_, v)| v.iter().copied()).collect()
}

/// The mean of `v` (NaN when empty).
pub fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// The rough classes of the design (the smooth class is a check of the model, not a class of
/// the paper), in the design's order.
pub fn rough_classes(classes: &[RoadClass]) -> Vec<RoadClass> {
    classes.iter().copied().filter(|c| *c != RoadClass::Smooth).collect()
}

/// A biased bootstrap's numbers (`Bootstrapped::biased`): its share of resamples below the
/// estimate and its plain percentile interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bias {
    pub share_below: f64,
    /// The plain percentile interval.
    pub percentile: (f64, f64),
}

/// The span of every bridge of the plan's design.
pub fn spans(plan: &Plan) -> Spans {
    Spans::of(&plan.design, &plan.bridges)
}
