//! Stage `distribution`: chi-square tests (Eq. 9, Tables 3 and 4) of the impact factors of the
//! main bridges per load case and road class against the Normal, log-normal and Extreme-I
//! distributions, and the Extreme-I fits per bridge group used for the confidence levels of
//! Table 5 (each short bridge, span < 16.76 m, alone; the others pooled: "1" and "2-5").

use serde::Serialize;

use ::codes::table5_groups;
use ::engine::{Column, Ctx, Handle, Output, Stage, StageError, Table};
use ::plan::{Design, Plan, StatisticsPlan};
use ::road::RoadClass;
use ::stats::{chi_square, fit, Family};
use ::study::Spans;

use crate::impact::{columns as im, IMPACT_FACTORS};
use crate::sample::rough_classes;
use columns::*;

pub const ID: &str = "distribution";

/// The chi-square tests of Tables 3-4, one row a (load case, class, family).
pub const CHI_SQUARE: Handle = Handle::new(ID, "chi_square");
/// The Extreme-I fits of Table 5's bridge groups, one row a (group, load case, class).
pub const GUMBEL_FITS: Handle = Handle::new(ID, "gumbel_fits");

/// The column names of the distribution stage's tables.
pub mod columns {
    pub use crate::impact::columns::{LOAD_CASE, ROAD_CLASS};
    pub const BRIDGES: &str = "bridges";
    pub const DISTRIBUTION: &str = "distribution";
    pub const CHI2: &str = "chi2";
    pub const THRESHOLD: &str = "threshold";
    pub const PASSES: &str = "passes";
    pub const PARAM1_NAME: &str = "param1_name";
    pub const PARAM1: &str = "param1";
    pub const PARAM2_NAME: &str = "param2_name";
    pub const PARAM2: &str = "param2";
    pub const N: &str = "n";
    pub const NONPOSITIVE: &str = "nonpositive";
    pub const INTERVALS: &str = "intervals";
    pub const NOTE: &str = "note";
    pub const U: &str = "u";
    pub const BETA: &str = "beta";
}

pub struct Distribution;

/// What the distribution stage reads.
#[derive(Debug, Clone, Serialize)]
pub struct Params {
    pub statistics: StatisticsPlan,
    pub design: Design,
    /// The bridge groups of Table 5.
    pub groups: Vec<(String, Vec<u32>)>,
}

/// The bridge groups of Table 5: (label, bridge ids).
pub fn groups(design: &Design, spans: &Spans) -> Vec<(String, Vec<u32>)> {
    let bridges: Vec<(u32, f64)> = design.main_bridges.iter().map(|b| (*b, spans.get(*b))).collect();
    table5_groups(&bridges).into_iter().map(|ids| (label(&ids), ids)).collect()
}

/// "2-5" for a run of consecutive ids, "2,4,6" otherwise.
pub fn label(ids: &[u32]) -> String {
    let consecutive = ids.windows(2).all(|w| w[1] == w[0] + 1);
    match (ids.len(), consecutive) {
        (1, _) => ids[0].to_string(),
        (_, true) => format!("{}-{}", ids[0], ids[ids.len() - 1]),
        _ => ids.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(","),
    }
}

/// A family fitted to `x` and its chi-square test (Eq. 9), as the statistics plan says.
pub fn chi_square_of(x: &[f64], family: Family, st: &StatisticsPlan) -> Result<(::stats::ChiSquare, ::stats::Dist), String> {
    fit(family, st.fit, x)
        .map_err(|e| e.to_string())
        .and_then(|d| chi_square(x, &d, st.intervals, st.interval_scheme, st.level, st.min_expected).map_err(|e| e.to_string()).map(|c| (c, d)))
}

/// Impact factors of the given bridges, load case and class.
pub fn sample(t: &Table, bridges: &[u32], load_case: u8, class: RoadClass) -> Result<Vec<f64>, StageError> {
    let (b, l, c, v) = (t.i64s(im::BRIDGE)?, t.i64s(im::LOAD_CASE)?, t.strs(im::ROAD_CLASS)?, t.f64s(im::IM)?);
    Ok((0..t.height()).filter(|&i| bridges.contains(&(b[i] as u32)) && l[i] == load_case as i64 && c[i] == class.name()).map(|i| v[i]).collect())
}

/// The slice of the plan this stage reads (its key's `params`).
pub fn params(plan: &Plan) -> Params {
    Params { statistics: plan.statistics.clone(), design: plan.design.clone(), groups: groups(&plan.design, &crate::sample::spans(plan)) }
}

/// One chi-square test of `chi_square.parquet`.
struct Test {
    load_case: u8,
    class: RoadClass,
    family: Family,
    chi2: f64,
    threshold: f64,
    passes: bool,
    param1: f64,
    param2: f64,
    n: usize,
    nonpositive: usize,
    intervals: usize,
    note: String,
}

/// One Extreme-I fit of a bridge group of `gumbel_fits.parquet`, and its test.
struct GroupFit {
    bridges: String,
    load_case: u8,
    class: RoadClass,
    u: f64,
    beta: f64,
    n: usize,
    chi2: f64,
    threshold: f64,
    passes: bool,
}

impl Stage for Distribution {
    type Params = Params;
    const ID: &'static str = ID;
    const PACKAGE: &'static str = env!("CARGO_PKG_NAME");
    const DEPS: &'static [&'static str] = &["impact"];
    const READS: &'static [Handle] = &[IMPACT_FACTORS];
    const WRITES: &'static [Handle] = &[CHI_SQUARE, GUMBEL_FITS];

    fn run(&self, plan: &Params, ctx: &Ctx) -> Result<Vec<Output>, StageError> {
        let st = &plan.statistics;
        let t = ctx.read(IMPACT_FACTORS)?;
        let classes = rough_classes(&plan.design.road_classes);
        // The nominal threshold, where a test could not be made.
        let nominal = ::stats::chisq::threshold(st.level, st.intervals - 3);
        let mut tests: Vec<Test> = Vec::new();
        for &lc in &plan.design.load_cases {
            for &class in &classes {
                let x = sample(&t, &plan.design.main_bridges, lc, class)?;
                if x.is_empty() {
                    return Err(StageError::failed(format!(
                        "no impact factors for load case {lc}, class {}: is it in design.road_classes and did every main bridge run?",
                        class.name()
                    )));
                }
                let nonpositive = x.iter().filter(|v| **v <= 0.0).count();
                for family in Family::ALL {
                    let row = |chi2, threshold, passes, param1, param2, intervals, note| Test {
                        load_case: lc,
                        class,
                        family,
                        chi2,
                        threshold,
                        passes,
                        param1,
                        param2,
                        n: x.len(),
                        nonpositive,
                        intervals,
                        note,
                    };
                    tests.push(match chi_square_of(&x, family, st) {
                        Ok((c, d)) => row(c.chi2, c.threshold, c.chi2 < c.threshold, d.a, d.b, c.intervals, String::new()),
                        Err(e) => row(f64::NAN, nominal, false, f64::NAN, f64::NAN, 0, e),
                    });
                }
            }
        }
        let chi = Table::new()
            .with(LOAD_CASE, Column::I64(tests.iter().map(|r| r.load_case as i64).collect()))
            .with(ROAD_CLASS, Column::Str(tests.iter().map(|r| r.class.name().to_string()).collect()))
            .with(DISTRIBUTION, Column::Str(tests.iter().map(|r| r.family.name().to_string()).collect()))
            .with(CHI2, Column::F64(tests.iter().map(|r| r.chi2).collect()))
            .with(THRESHOLD, Column::F64(tests.iter().map(|r| r.threshold).collect()))
            .with(PASSES, Column::Bool(tests.iter().map(|r| r.passes).collect()))
            .with(PARAM1_NAME, Column::Str(tests.iter().map(|r| r.family.params().0.to_string()).collect()))
            .with(PARAM1, Column::F64(tests.iter().map(|r| r.param1).collect()))
            .with(PARAM2_NAME, Column::Str(tests.iter().map(|r| r.family.params().1.to_string()).collect()))
            .with(PARAM2, Column::F64(tests.iter().map(|r| r.param2).collect()))
            .with(N, Column::I64(tests.iter().map(|r| r.n as i64).collect()))
            .with(NONPOSITIVE, Column::I64(tests.iter().map(|r| r.nonpositive as i64).collect()))
            .with(INTERVALS, Column::I64(tests.iter().map(|r| r.intervals as i64).collect()))
            .with(NOTE, Column::Str(tests.iter().map(|r| r.note.clone()).collect()));
        // Extreme-I fits per Table 5 group, and their chi-square test (the paper, Section 6:
        // "the impact factors of Bridge 1, and of Bridges 2-5 together, pass").
        let mut g: Vec<GroupFit> = Vec::new();
        for (name, ids) in plan.groups.clone() {
            for &lc in &plan.design.load_cases {
                for &class in &classes {
                    let x = sample(&t, &ids, lc, class)?;
                    let d = fit(Family::ExtremeI, st.fit, &x)
                        .map_err(|e| StageError::failed(format!("Extreme-I fit, bridges {name}, load case {lc}, {}: {e}", class.name())))?;
                    let test = chi_square(&x, &d, st.intervals, st.interval_scheme, st.level, st.min_expected);
                    g.push(GroupFit {
                        bridges: name.clone(),
                        load_case: lc,
                        class,
                        u: d.a,
                        beta: d.b,
                        n: x.len(),
                        chi2: test.as_ref().map_or(f64::NAN, |c| c.chi2),
                        threshold: test.as_ref().map_or(nominal, |c| c.threshold),
                        passes: test.as_ref().is_ok_and(|c| c.chi2 < c.threshold),
                    });
                }
            }
        }
        let fits = Table::new()
            .with(BRIDGES, Column::Str(g.iter().map(|r| r.bridges.clone()).collect()))
            .with(LOAD_CASE, Column::I64(g.iter().map(|r| r.load_case as i64).collect()))
            .with(ROAD_CLASS, Column::Str(g.iter().map(|r| r.class.name().to_string()).collect()))
            .with(U, Column::F64(g.iter().map(|r| r.u).collect()))
            .with(BETA, Column::F64(g.iter().map(|r| r.beta).collect()))
            .with(N, Column::I64(g.iter().map(|r| r.n as i64).collect()))
            .with(CHI2, Column::F64(g.iter().map(|r| r.chi2).collect()))
            .with(THRESHOLD, Column::F64(g.iter().map(|r| r.threshold).collect()))
            .with(PASSES, Column::Bool(g.iter().map(|r| r.passes).collect()));
        Ok(vec![Output::of(CHI_SQUARE, &chi, Some("chi_square.parquet"))?, Output::of(GUMBEL_FITS, &fits, Some("gumbel_fits.parquet"))?])
    }
}
