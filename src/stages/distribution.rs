//! Stage `distribution`: chi-square tests (Eq. 9, Tables 3 and 4) of the impact factors of the
//! main bridges per load case and road class against the Normal, log-normal and Extreme-I
//! distributions, and the Extreme-I fits per bridge group used for the confidence levels of
//! Table 5 (each short bridge, span < 16.76 m, alone; the others pooled: "1" and "2-5").

use serde::Serialize;

use crate::codes::table5_groups;
use crate::engine::{Column, Ctx, Output, Stage, StageError, Table};
use crate::plan::{Design, Plan, StatisticsPlan};
use crate::road::RoadClass;
use crate::stats::{chi_square, fit, Family};
use crate::study::Spans;

pub const ID: &str = "distribution";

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
pub fn chi_square_of(x: &[f64], family: Family, st: &crate::plan::StatisticsPlan) -> Result<(crate::stats::ChiSquare, crate::stats::Dist), String> {
    fit(family, st.fit, x)
        .map_err(|e| e.to_string())
        .and_then(|d| chi_square(x, &d, st.intervals, st.interval_scheme, st.level, st.min_expected).map_err(|e| e.to_string()).map(|c| (c, d)))
}

/// Impact factors of the given bridges, load case and class.
pub fn sample(t: &Table, bridges: &[u32], load_case: u8, class: RoadClass) -> Result<Vec<f64>, StageError> {
    let (b, l, c, im) = (t.i64s("bridge")?, t.i64s("load_case")?, t.strs("road_class")?, t.f64s("im")?);
    Ok((0..t.height()).filter(|&i| bridges.contains(&(b[i] as u32)) && l[i] == load_case as i64 && c[i] == class.name()).map(|i| im[i]).collect())
}

/// The slice of the plan this stage reads (its key's `params`).
pub fn params(plan: &Plan) -> Params {
    Params { statistics: plan.statistics.clone(), design: plan.design.clone(), groups: groups(&plan.design, &crate::stages::spans(plan)) }
}

impl Stage for Distribution {
    type Params = Params;
    const ID: &'static str = ID;
    const PACKAGE: &'static str = env!("CARGO_PKG_NAME");
    const DEPS: &'static [&'static str] = &["impact"];

    fn run(&self, plan: &Params, ctx: &Ctx) -> Result<Vec<Output>, StageError> {
        let st = &plan.statistics;
        let t = ctx.table("impact", "impact_factors")?;
        let classes: Vec<RoadClass> = plan.design.road_classes.iter().copied().filter(|c| *c != RoadClass::Smooth).collect();
        let mut rows: Vec<(i64, String, String, f64, f64, bool, f64, f64, i64, i64, String, i64)> = Vec::new();
        for &lc in &plan.design.load_cases {
            for &class in &classes {
                let x = sample(&t, &plan.design.main_bridges, lc, class)?;
                if x.is_empty() {
                    return Err(StageError::failed(format!(
                        "no impact factors for load case {lc}, class {}: is it in design.road_classes and did every main bridge run?",
                        class.name()
                    )));
                }
                let nonpositive = x.iter().filter(|v| **v <= 0.0).count() as i64;
                for family in Family::ALL {
                    let (chi2, thr, pass, a, b, note, k) = match chi_square_of(&x, family, st) {
                        Ok((c, d)) => (c.chi2, c.threshold, c.chi2 < c.threshold, d.a, d.b, String::new(), c.intervals as i64),
                        Err(e) => (f64::NAN, crate::stats::chisq::threshold(st.level, st.intervals - 3), false, f64::NAN, f64::NAN, e, 0),
                    };
                    rows.push((lc as i64, class.name().into(), family.name().into(), chi2, thr, pass, a, b, x.len() as i64, nonpositive, note, k));
                }
            }
        }
        let chi = Table::new()
            .with("load_case", Column::I64(rows.iter().map(|r| r.0).collect()))
            .with("road_class", Column::Str(rows.iter().map(|r| r.1.clone()).collect()))
            .with("distribution", Column::Str(rows.iter().map(|r| r.2.clone()).collect()))
            .with("chi2", Column::F64(rows.iter().map(|r| r.3).collect()))
            .with("threshold", Column::F64(rows.iter().map(|r| r.4).collect()))
            .with("passes", Column::Bool(rows.iter().map(|r| r.5).collect()))
            .with("param1_name", Column::Str(rows.iter().map(|r| family_of(&r.2).params().0.to_string()).collect()))
            .with("param1", Column::F64(rows.iter().map(|r| r.6).collect()))
            .with("param2_name", Column::Str(rows.iter().map(|r| family_of(&r.2).params().1.to_string()).collect()))
            .with("param2", Column::F64(rows.iter().map(|r| r.7).collect()))
            .with("n", Column::I64(rows.iter().map(|r| r.8).collect()))
            .with("nonpositive", Column::I64(rows.iter().map(|r| r.9).collect()))
            .with("intervals", Column::I64(rows.iter().map(|r| r.11).collect()))
            .with("note", Column::Str(rows.iter().map(|r| r.10.clone()).collect()));
        // Extreme-I fits per Table 5 group, and their chi-square test (the paper, Section 6:
        // "the impact factors of Bridge 1, and of Bridges 2-5 together, pass").
        let mut g: (Vec<String>, Vec<i64>, Vec<String>, Vec<f64>, Vec<f64>, Vec<i64>) = Default::default();
        let mut gc: (Vec<f64>, Vec<f64>, Vec<bool>) = Default::default();
        for (name, ids) in plan.groups.clone() {
            for &lc in &plan.design.load_cases {
                for &class in &classes {
                    let x = sample(&t, &ids, lc, class)?;
                    let d = fit(Family::ExtremeI, st.fit, &x)
                        .map_err(|e| StageError::failed(format!("Extreme-I fit, bridges {name}, load case {lc}, {}: {e}", class.name())))?;
                    g.0.push(name.clone());
                    g.1.push(lc as i64);
                    g.2.push(class.name().into());
                    g.3.push(d.a);
                    g.4.push(d.b);
                    g.5.push(x.len() as i64);
                    let test = chi_square(&x, &d, st.intervals, st.interval_scheme, st.level, st.min_expected);
                    gc.0.push(test.as_ref().map_or(f64::NAN, |c| c.chi2));
                    gc.1.push(test.as_ref().map_or_else(|_| crate::stats::chisq::threshold(st.level, st.intervals - 3), |c| c.threshold));
                    gc.2.push(test.as_ref().is_ok_and(|c| c.chi2 < c.threshold));
                }
            }
        }
        let fits = Table::new()
            .with("bridges", Column::Str(g.0))
            .with("load_case", Column::I64(g.1))
            .with("road_class", Column::Str(g.2))
            .with("u", Column::F64(g.3))
            .with("beta", Column::F64(g.4))
            .with("n", Column::I64(g.5))
            .with("chi2", Column::F64(gc.0))
            .with("threshold", Column::F64(gc.1))
            .with("passes", Column::Bool(gc.2));
        Ok(vec![Output::table("chi_square", &chi, Some("chi_square.parquet"))?, Output::table("gumbel_fits", &fits, Some("gumbel_fits.parquet"))?])
    }
}

fn family_of(name: &str) -> Family {
    Family::ALL.into_iter().find(|f| f.name() == name).expect("written above")
}
