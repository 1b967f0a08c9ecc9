//! Intervals on the count metrics of a run, as `"<metric> lo"` and `"<metric> hi"`:
//! - a family's passes and Extreme-I's verdicts as the paper: brackets from each cell's bootstrap
//!   interval on chi-square (the report's, `bootstrap.parquet`): from the cells that pass (or
//!   match the paper's verdict) with all of their interval on that side, to the cells that pass
//!   (match) or have some of their interval there;
//! - the non-positive IMs: a percentile interval of the count over resamples of every case's
//!   replicates, at the report's level, from the run's seed (`rng::stream(seed, "study",
//!   "non-positive IMs")`);
//! - the agreeing reproduction checks: from those that agree to those that agree or are
//!   inconclusive (an interval that holds both outcomes may agree).

use std::collections::BTreeMap;

use crate::engine::Table;
use crate::plan::Plan;
use crate::stage_statistics::bootstrap::columns as boot;
use crate::stage_statistics::distribution::columns as chi;
use crate::stage_statistics::impact::columns as im;
use crate::stage_statistics::report::columns as ver;

/// Bootstrap resamples of the non-positive count.
const RESAMPLES: usize = 1000;

/// A run's metrics by name (`evaluate::Metrics`).
type Metrics = Vec<(String, f64)>;

/// The intervals of the count metrics among `m`; `agreeing` names the agreeing checks' metric.
pub fn intervals(tables: &BTreeMap<String, Table>, plan: &Plan, m: &[(String, f64)], agreeing: &str) -> Result<Metrics, String> {
    let e = |e: crate::engine::table::TableError| e.to_string();
    let get = |n: &str| tables.get(n).ok_or_else(|| format!("the run wrote no {n} table"));
    let name = |prefix: &str| m.iter().find(|(k, _)| k.starts_with(prefix)).map(|(k, _)| k.clone());
    let mut out = Vec::new();
    // Each cell's chi-square interval and threshold, by (family, load case, class).
    let (b, c) = (get("bootstrap")?, get("chi_square")?);
    let main = crate::stage_statistics::distribution::label(&plan.design.main_bridges);
    let (stat, bridges, lc, speed, class, fam, lo, hi) = (
        b.strs(boot::STATISTIC).map_err(e)?,
        b.strs(boot::BRIDGES).map_err(e)?,
        b.i64s(boot::LOAD_CASE).map_err(e)?,
        b.f64s(boot::SPEED_KMH).map_err(e)?,
        b.strs(boot::ROAD_CLASS).map_err(e)?,
        b.strs(boot::DISTRIBUTION).map_err(e)?,
        b.f64s(boot::LO).map_err(e)?,
        b.f64s(boot::HI).map_err(e)?,
    );
    let mut ci: BTreeMap<(String, i64, String), (f64, f64)> = BTreeMap::new();
    for i in (0..b.height()).filter(|&i| stat[i] == "chi2" && bridges[i] == main && speed[i].is_nan() && !class[i].is_empty()) {
        ci.insert((fam[i].clone(), lc[i], class[i].clone()), (lo[i], hi[i]));
    }
    // Per cell: the family, load case, class, threshold, chi-square interval and whether the
    // cell's own fit passes (a fit that failed does not: its resamples that fitted do not make
    // it pass).
    let (cl, cc, cf, thr, pass) = (
        c.i64s(chi::LOAD_CASE).map_err(e)?,
        c.strs(chi::ROAD_CLASS).map_err(e)?,
        c.strs(chi::DISTRIBUTION).map_err(e)?,
        c.f64s(chi::THRESHOLD).map_err(e)?,
        c.bools(chi::PASSES).map_err(e)?,
    );
    let cells: Vec<(String, i64, String, f64, (f64, f64), bool)> = (0..c.height())
        .filter_map(|i| ci.get(&(cf[i].clone(), cl[i], cc[i].clone())).map(|&x| (cf[i].clone(), cl[i], cc[i].clone(), thr[i], x, pass[i])))
        .collect();
    // Certain: the cell passes and its whole interval lies below the threshold; possible: it
    // passes, or some of its interval lies below. So the count lies between them.
    for d in ["extreme-i", "log-normal", "normal"] {
        let Some(n) = name(&format!("{d} passes (of ")) else { continue };
        let of: Vec<_> = cells.iter().filter(|x| x.0 == d).collect();
        out.push((format!("{n} lo"), of.iter().filter(|x| x.5 && x.4 .1 < x.3).count() as f64));
        out.push((format!("{n} hi"), of.iter().filter(|x| x.5 || x.4 .0 < x.3).count() as f64));
    }
    if let Some(n) = name("extreme-i verdicts as the paper (of ") {
        let paper = crate::stage_statistics::paper::published();
        let (mut certain, mut possible) = (0, 0);
        for (_, l, class, t, (a, z), passes) in cells.iter().filter(|x| x.0 == "extreme-i") {
            let table = if *l == 1 { &paper.table3 } else { &paper.table4 };
            let Some(&v) = table.get("extreme-i").and_then(|r| r.get(class)) else { continue };
            let paper_passes = v < paper.threshold.chi2;
            let matches = *passes == paper_passes;
            let (all, any) = if paper_passes { (*z < *t, *a < *t) } else { (*a >= *t, *z >= *t) };
            certain += usize::from(matches && all);
            possible += usize::from(matches || any);
        }
        out.push((format!("{n} lo"), certain as f64));
        out.push((format!("{n} hi"), possible as f64));
    }
    if let Some(n) = name("non-positive IMs (of ") {
        let (lo, hi) = non_positive(get("impact_factors")?, plan)?;
        out.push((format!("{n} lo"), lo));
        out.push((format!("{n} hi"), hi));
    }
    if let Some(n) = name(agreeing) {
        let v = get("verification")?;
        let (kind, verdict) = (v.strs(ver::KIND).map_err(e)?, v.strs(ver::VERDICT).map_err(e)?);
        let count = |w: &[&str]| (0..v.height()).filter(|&i| kind[i] == "reproduction" && w.contains(&verdict[i].as_str())).count() as f64;
        out.push((format!("{n} lo"), count(&["agrees"])));
        out.push((format!("{n} hi"), count(&["agrees", "inconclusive"])));
    }
    Ok(out)
}

/// The percentile interval of the main bridges' non-positive IMs over resamples of each case's
/// replicates.
fn non_positive(t: &Table, plan: &Plan) -> Result<(f64, f64), String> {
    let e = |e: crate::engine::table::TableError| e.to_string();
    let (b, l, s, c, v) = (
        t.i64s(im::BRIDGE).map_err(e)?,
        t.i64s(im::LOAD_CASE).map_err(e)?,
        t.f64s(im::SPEED_KMH).map_err(e)?,
        t.strs(im::ROAD_CLASS).map_err(e)?,
        t.f64s(im::IM).map_err(e)?,
    );
    // Each case's rows, resampled within the case (`stats::bootstrap`, as the report does).
    let mut cases: BTreeMap<(i64, i64, u64, &str), Vec<usize>> = BTreeMap::new();
    for i in (0..t.height()).filter(|&i| plan.design.main_bridges.contains(&(b[i] as u32))) {
        cases.entry((b[i], l[i], s[i].to_bits(), c[i].as_str())).or_default().push(i);
    }
    let cases: Vec<Vec<usize>> = cases.into_values().collect();
    let mut rng = crate::rng::stream(plan.seed, "study", "non-positive IMs");
    let counts: Vec<f64> =
        (0..RESAMPLES).map(|_| crate::stats::bootstrap::resample(&cases, &mut rng).iter().filter(|&&i| v[i] <= 0.0).count() as f64).collect();
    Ok(crate::stats::bootstrap::interval(&counts, plan.statistics.bootstrap_level))
}
