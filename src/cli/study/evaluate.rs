//! One design point: its configuration run to the report on the shared cache (what it shares
//! with an earlier point is not computed again: a factor that moves only the statistics costs
//! the statistics stages), and its departure metrics.

use std::collections::BTreeMap;

use crate::engine::{Mode, Pipeline, State, Store, Table, Walk};
use crate::plan::Plan;
use crate::stage_statistics::bootstrap::columns as boot;
use crate::stage_statistics::report::columns as ver;
use crate::stage_statistics::sample::Statistic;

/// The metrics of one run, by name, in a fixed order: the sweep's (`repro sweep`, every
/// departure of CAUSES.md among them) and the count of agreeing reproduction checks.
pub type Metrics = Vec<(String, f64)>;

/// What a point cost: the stages it computed and its crossings computed and cached.
#[derive(Debug, Clone, Default)]
pub struct Cost {
    pub seconds: f64,
    pub stages: Vec<&'static str>,
    pub crossings_computed: usize,
    pub crossings_cached: usize,
}

/// The name of the agreement metric (its count out of the checks is in the name).
pub const AGREEING: &str = "reproduction checks that agree";

/// The name of the verdict-by-verdict metric of the paper's Tables 3-6 (the distance to the
/// paper's tables that `nearest` minimises).
pub const TABLES: &str = "Tables 3-6: mean verdict rank (0 every check agrees, 1 every check differs)";

/// The metrics with a bootstrap interval in the report's `bootstrap.parquet` (the main group,
/// both load cases, every speed and class): the metric's prefix and its statistic; a count's
/// interval is the fraction's times the count it is out of.
const INTERVALS: [(&str, Statistic); 5] = [
    ("speed: max/min", Statistic::SpeedRatio),
    ("span: relative change", Statistic::SpanChange),
    ("span: shortest bridge over", Statistic::SpanDrop),
    ("span: share of cells", Statistic::ShortestLargestShare),
    ("case means with a COV below 10 %", Statistic::CovFraction),
];

/// The bootstrap interval of metric `name` in a run's metrics (NaN where it has none).
pub fn interval(m: &Metrics, name: &str) -> (f64, f64) {
    let at = |k: &str| m.iter().find(|(n, _)| n == k).map_or(f64::NAN, |x| x.1);
    (at(&format!("{name} lo")), at(&format!("{name} hi")))
}

/// Runs `plan` to the report and reads its metrics.
pub fn evaluate(pipeline: &Pipeline<Plan>, store: &Store, plan: &Plan) -> Result<(Metrics, Cost), String> {
    let t0 = std::time::Instant::now();
    let reports = Walk { pipeline, plan, store, progress: false }.walk(&["report".to_string()], Mode::Execute)?;
    if let Some(bad) = reports.iter().find(|r| r.state.is_error()) {
        return Err(format!("stage {} did not complete: {:?}", bad.stage, bad.state));
    }
    let mut cost = Cost::default();
    for r in &reports {
        if let State::Computed { cases_computed, cases_cached, .. } = r.state {
            cost.stages.push(r.stage);
            if r.stage == "coupled" {
                cost.crossings_computed += cases_computed;
                cost.crossings_cached += cases_cached;
            }
        }
    }
    let mut tables = BTreeMap::new();
    for a in reports.iter().flat_map(|r| r.outputs.iter()) {
        if let Ok(t) = Table::from_parquet(&a.bytes) {
            tables.insert(a.record.name.clone(), t);
        }
    }
    let mut m = super::super::sweep::metrics(&tables, plan).map_err(|e| e.to_string())?;
    let v = tables.get("verification").ok_or("the run wrote no verification table")?;
    let (kind, verdict) = (v.strs(ver::KIND).map_err(|e| e.to_string())?, v.strs(ver::VERDICT).map_err(|e| e.to_string())?);
    let reproduction = (0..v.height()).filter(|&i| kind[i] == "reproduction").count();
    let agree = (0..v.height()).filter(|&i| kind[i] == "reproduction" && verdict[i] == "agrees").count();
    m.push((format!("{AGREEING} (of {reproduction})"), agree as f64));
    // Each check of Tables 3-6 by its verdict's rank, best first: agrees 0, consistent 1/3,
    // inconclusive 2/3, differs 1.
    let source = v.strs(ver::SOURCE).map_err(|e| e.to_string())?;
    let order = crate::stage_statistics::check::Verdict::REPRODUCTION;
    let ranks: Vec<f64> = (0..v.height())
        .filter(|&i| kind[i] == "reproduction" && ["Table 3", "Table 4", "Table 5", "Table 6"].iter().any(|t| source[i].starts_with(t)))
        .filter_map(|i| order.iter().position(|o| o.name() == verdict[i]))
        .map(|r| r as f64 / (order.len() - 1) as f64)
        .collect();
    m.push((TABLES.to_string(), if ranks.is_empty() { f64::NAN } else { ranks.iter().sum::<f64>() / ranks.len() as f64 }));
    // The intervals, as "<metric> lo" and "<metric> hi".
    let b = tables.get("bootstrap").ok_or("the run wrote no bootstrap table")?;
    let e = |e: crate::engine::table::TableError| e.to_string();
    let (stat, class, lc, speed, lo, hi) = (
        b.strs(boot::STATISTIC).map_err(e)?,
        b.strs(boot::ROAD_CLASS).map_err(e)?,
        b.i64s(boot::LOAD_CASE).map_err(e)?,
        b.f64s(boot::SPEED_KMH).map_err(e)?,
        b.f64s(boot::LO).map_err(e)?,
        b.f64s(boot::HI).map_err(e)?,
    );
    let main = crate::stage_statistics::distribution::label(&plan.design.main_bridges);
    let bridges = b.strs(boot::BRIDGES).map_err(e)?;
    for (prefix, s) in INTERVALS {
        let Some((name, _)) = m.iter().find(|(k, _)| k.starts_with(prefix)).cloned() else { continue };
        let Some(i) = (0..b.height()).find(|&i| stat[i] == s.name() && class[i].is_empty() && lc[i] == 0 && speed[i].is_nan() && bridges[i] == main)
        else {
            continue;
        };
        let of = name.rsplit_once("(of ").and_then(|(_, n)| n.trim_end_matches(')').parse::<f64>().ok()).unwrap_or(1.0);
        m.push((format!("{name} lo"), lo[i] * of));
        m.push((format!("{name} hi"), hi[i] * of));
    }
    let counts = super::counts::intervals(&tables, plan, &m, AGREEING)?;
    m.extend(counts);
    cost.seconds = t0.elapsed().as_secs_f64();
    Ok((m, cost))
}
