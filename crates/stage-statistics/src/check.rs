//! The data model of a check against the paper: what it is ([`CheckId`]), its [`Kind`], its
//! [`Verdict`] and what the verdict rests on ([`Basis`]), and the rules that give a verdict
//! from a value, an interval and the paper's side ([`on_value`], [`on_bound`], [`on_region`]).
//!
//! Three kinds of check, kept apart:
//! - `formula`: transcriptions of the paper's equations (Eq. 11 against Table 5, the chi-square
//!   threshold). They must hold; `repro verify` fails otherwise.
//! - `calibration`: what the model is tuned to (f1 after calibration equals Table 1 by
//!   construction; the uncalibrated f1 shows the gap the calibration closes). Shown, never
//!   counted as agreement.
//! - `reproduction`: numbers that come out of the simulation. Each has a distance to the paper
//!   (a ratio, percentage points or a count) and a bootstrap interval over the replicates. It
//!   *agrees* when the paper's value lies inside our interval (for a bound the paper states,
//!   when the whole interval is on the stated side), is *consistent* when only the verdict
//!   (pass/fail, or the side of the bound) matches, and *differs* otherwise.

use ::road::RoadClass;
use ::stats::Family;

use crate::sample::Bias;

/// The kind of a check: its `kind` column in `verification.parquet`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Formula,
    Calibration,
    Reproduction,
}

impl Kind {
    pub const ALL: [Kind; 3] = [Kind::Formula, Kind::Calibration, Kind::Reproduction];
    pub fn name(self) -> &'static str {
        match self {
            Kind::Formula => "formula",
            Kind::Calibration => "calibration",
            Kind::Reproduction => "reproduction",
        }
    }
    pub fn from_name(s: &str) -> Option<Kind> {
        Kind::ALL.into_iter().find(|k| k.name() == s)
    }
}

/// A check's verdict: its `verdict` column, and the colour the page gives it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// A formula check holds.
    Pass,
    /// A formula check does not hold.
    Fail,
    /// A calibration value, never counted.
    Shown,
    Agrees,
    Consistent,
    /// Our interval holds both outcomes.
    Inconclusive,
    Differs,
}

impl Verdict {
    pub const ALL: [Verdict; 7] =
        [Verdict::Agrees, Verdict::Consistent, Verdict::Inconclusive, Verdict::Differs, Verdict::Pass, Verdict::Fail, Verdict::Shown];
    /// A reproduction check's verdicts, best first.
    pub const REPRODUCTION: [Verdict; 4] = [Verdict::Agrees, Verdict::Consistent, Verdict::Inconclusive, Verdict::Differs];
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Pass => "pass",
            Verdict::Fail => "FAIL",
            Verdict::Shown => "shown",
            Verdict::Agrees => "agrees",
            Verdict::Consistent => "consistent",
            Verdict::Inconclusive => "inconclusive",
            Verdict::Differs => "differs",
        }
    }
    pub fn from_name(s: &str) -> Option<Verdict> {
        Verdict::ALL.into_iter().find(|v| v.name() == s)
    }
    /// The page's CSS class for a cell with this verdict (`src/site/style.css`).
    pub fn css_class(self) -> &'static str {
        match self {
            Verdict::Pass => "v-pass",
            Verdict::Fail => "v-fail",
            Verdict::Shown => "v-shown",
            Verdict::Agrees => "v-agrees",
            Verdict::Consistent => "v-consistent",
            Verdict::Inconclusive => "v-inconclusive",
            Verdict::Differs => "v-differs",
        }
    }
    /// The same pass/fail as the paper (agrees or consistent).
    pub fn same_side(self) -> bool {
        matches!(self, Verdict::Agrees | Verdict::Consistent)
    }
}

/// What a reproduction verdict rests on: its `basis` column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Basis {
    /// Formula and calibration checks.
    None,
    /// The paper's value inside our interval.
    Value,
    /// The same pass/fail.
    Verdict,
    /// A bound the paper states.
    Bound,
    /// The same girder.
    Girder,
    /// A statement of the paper read as a region of its statistic (`trends`).
    Statement,
    /// A permutation test.
    Test,
}

impl Basis {
    pub fn name(self) -> &'static str {
        match self {
            Basis::None => "",
            Basis::Value => "value",
            Basis::Verdict => "verdict",
            Basis::Bound => "bound",
            Basis::Girder => "girder",
            Basis::Statement => "statement",
            Basis::Test => "test",
        }
    }
}

/// Which check: what the report's tables and sections find a check by (its display name is
/// built once, with the check).
#[derive(Debug, Clone, PartialEq)]
pub enum CheckId {
    /// Eq. (11) against Table 5's proposed IM of a group ("1", "2-5").
    Eq11 {
        group: &'static str,
        class: RoadClass,
    },
    /// The chi-square threshold of Section 5.1.
    Threshold,
    F1Calibrated {
        bridge: i64,
    },
    F1Model {
        bridge: i64,
    },
    Governing {
        bridge: i64,
        load_case: i64,
    },
    /// Tables 3-4.
    Chi2 {
        family: Family,
        load_case: u8,
        class: RoadClass,
    },
    /// Table 5's confidence level of a group.
    Confidence {
        group: &'static str,
        class: RoadClass,
    },
    /// Table 6.
    Exceedances {
        bridge: u32,
        class: RoadClass,
    },
    /// Section 6: the Extreme-I test of a bridge group.
    Chi2Group {
        bridges: String,
        load_case: i64,
        class: RoadClass,
    },
    /// Section 5.1's bounds on Load Case I's largest case mean.
    LargestCaseMean {
        class: RoadClass,
    },
    CovFraction,
    /// Fig. 12's class means against AASHTO LRFD's 0.33.
    ClassMean {
        class: RoadClass,
        above: bool,
    },
    /// The trends (`trends`); None: every class.
    SpeedRatio(Option<RoadClass>),
    SpanDrop(Option<RoadClass>),
    SpanChange(Option<RoadClass>),
    RoughnessMinRatio,
    ShortestLargestShare,
    SpeedTest(Option<RoadClass>),
}

/// One check of the run against the paper.
#[derive(Debug, Clone)]
pub struct Check {
    pub id: CheckId,
    /// The name a reader sees (`verification.parquet`'s `check`).
    pub name: String,
    pub source: String,
    pub kind: Kind,
    pub paper: f64,
    pub ours: f64,
    /// The bootstrap interval of `ours` (equal to it when nothing is resampled).
    pub lo: f64,
    pub hi: f64,
    /// How far ours is from the paper, in `unit`.
    pub distance: f64,
    pub unit: &'static str,
    /// The rule of the verdict.
    pub rule: String,
    pub verdict: Verdict,
    pub basis: Basis,
    pub required: bool,
    /// Set when the bootstrap behind the interval is biased (`Bootstrapped::biased`): the
    /// interval ends at the estimate.
    pub biased: Option<Bias>,
}

/// The check of `id` among `cs`.
pub fn find<'a>(cs: &'a [Check], id: &CheckId) -> Option<&'a Check> {
    cs.iter().find(|c| c.id == *id)
}

/// Counts of a kind's verdicts, in the order given.
pub fn tally(cs: &[Check], kind: Kind, verdicts: &[Verdict]) -> Vec<usize> {
    verdicts.iter().map(|v| cs.iter().filter(|c| c.kind == kind && c.verdict == *v).count()).collect()
}

/// An interval wider than this multiple of its value cannot place the paper's value: such a
/// check can only be consistent in verdict, never agree in value.
pub const WIDE: f64 = 2.0;

/// A reproduction check's verdict on a value with a pass/fail threshold (`pass`), and its
/// basis: inconclusive when our interval spans the threshold (both outcomes are in it);
/// agrees (basis `value`) when the paper's value is inside our interval, the verdicts agree and
/// the interval is no wider than `WIDE` times our value; consistent (basis `verdict`) when only
/// the verdicts agree; differs otherwise.
pub fn on_value(paper: f64, ours: f64, lo: f64, hi: f64, pass: impl Fn(f64) -> bool) -> (Verdict, Basis) {
    on_verdicts(paper, pass(paper), ours, lo, hi, pass)
}

/// `on_value` where the paper's own verdict (`paper_passes`) comes from its own threshold.
pub fn on_verdicts(paper: f64, paper_passes: bool, ours: f64, lo: f64, hi: f64, pass: impl Fn(f64) -> bool) -> (Verdict, Basis) {
    let same = paper_passes == pass(ours);
    if lo.is_nan() || hi.is_nan() || pass(lo) != pass(hi) {
        (Verdict::Inconclusive, Basis::Verdict)
    } else if lo <= paper && paper <= hi && same && hi - lo <= WIDE * ours.abs() {
        (Verdict::Agrees, Basis::Value)
    } else if same {
        (Verdict::Consistent, Basis::Verdict)
    } else {
        (Verdict::Differs, Basis::Verdict)
    }
}

/// A reproduction check's verdict on a bound the paper states (ours above or below it): the
/// whole interval on the stated side agrees, wholly on the other side differs, across the bound
/// is inconclusive.
pub fn on_bound(above: bool, bound: f64, lo: f64, hi: f64) -> (Verdict, Basis) {
    let v = if above { on_region(lo, hi, bound, f64::INFINITY) } else { on_region(lo, hi, f64::NEG_INFINITY, bound) };
    (v, Basis::Bound)
}

/// The verdict on a statement that holds where its statistic lies in (`from`, `to`): the whole
/// interval inside agrees, wholly outside differs, across an end is inconclusive.
pub fn on_region(lo: f64, hi: f64, from: f64, to: f64) -> Verdict {
    if lo.is_nan() || hi.is_nan() {
        Verdict::Inconclusive
    } else if from < lo && hi < to {
        Verdict::Agrees
    } else if hi <= from || lo >= to {
        Verdict::Differs
    } else {
        Verdict::Inconclusive
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Verdict::*;

    #[test]
    fn a_value_verdict_is_inconclusive_across_the_threshold_and_never_agrees_in_a_wide_interval() {
        let pass = |v: f64| v < 18.48;
        // The paper's value inside a narrow interval on one side: agrees.
        assert_eq!(on_value(9.0, 9.3, 3.1, 11.5, pass), (Agrees, Basis::Value));
        // Our interval spans the threshold: inconclusive, wherever the paper's value is.
        assert_eq!(on_value(16.44, 40.3, 6.25, 289.0, pass).0, Inconclusive);
        // Inside, on one side, but wider than twice our value: only the verdict counts.
        assert_eq!(on_value(40.0, 20.5, 19.0, 80.0, pass), (Consistent, Basis::Verdict));
        // Outside, other verdict: differs.
        assert_eq!(on_value(23.39, 3.13, 1.16, 3.13, pass), (Differs, Basis::Verdict));
        // The paper's own verdict decides where its threshold is not ours (merged intervals).
        assert_eq!(on_verdicts(17.0, true, 17.0, 16.5, 17.5, |v| v < 16.0).0, Differs);
    }

    #[test]
    fn a_bound_verdict_needs_the_whole_interval_on_its_side() {
        assert_eq!(on_bound(true, 1.0, 1.1, 1.4), (Agrees, Basis::Bound));
        assert_eq!(on_bound(true, 1.0, 0.9, 1.4), (Inconclusive, Basis::Bound));
        assert_eq!(on_bound(false, 0.33, 0.4, 0.5), (Differs, Basis::Bound));
    }

    #[test]
    fn a_region_verdict_needs_the_whole_interval() {
        assert_eq!(on_region(1.3, 1.5, 1.25, f64::INFINITY), Agrees);
        assert_eq!(on_region(1.0, 1.2, 1.25, f64::INFINITY), Differs);
        assert_eq!(on_region(1.2, 1.3, 1.25, f64::INFINITY), Inconclusive);
        assert_eq!(on_region(-0.5, 0.5, -0.25, 0.25), Inconclusive);
        assert_eq!(on_region(0.3, 0.5, -0.25, 0.25), Differs);
        assert_eq!(on_region(f64::NAN, 0.5, -0.25, 0.25), Inconclusive);
    }

    #[test]
    fn every_verdict_and_kind_reads_back_from_its_name_and_has_its_own_colour() {
        for v in Verdict::ALL {
            assert_eq!(Verdict::from_name(v.name()), Some(v));
            assert_eq!(Verdict::ALL.iter().filter(|w| w.css_class() == v.css_class()).count(), 1);
        }
        for k in Kind::ALL {
            assert_eq!(Kind::from_name(k.name()), Some(k));
        }
        assert_eq!(Verdict::from_name("disagrees"), None);
    }
}
