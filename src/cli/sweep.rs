//! `repro sweep SWEEP.toml`: a base configuration and one-at-a-time variants, run on one cache
//! (like `repro diff`: every stage or crossing a variant shares with the base is computed once),
//! and the paper's headline numbers and conclusions per variant.
//!
//! ```toml
//! base = "../pipeline.toml"            # relative to the sweep file
//! [[variant]]
//! name = "damping 0.05"
//! factor = "damping ratio"             # variants of one factor form a row of the tornado
//! set = { "coupled.damping_ratio" = 0.05 }          # dotted keys; array index or "*": "bridges.*.x"
//! unset = ["bridges.*.calibrate_f1_hz"]              # keys removed from the base
//! [[variant]]
//! name = "start at the bridge"
//! config = "causes/paper-start.toml"   # or a whole configuration file (relative to the sweep file)
//! ```
//!
//! Outputs, named after the sweep file (`configs/sensitivity.toml`: `results/sensitivity.parquet`,
//! one row per variant and metric; `figures/sensitivity.png`, a tornado per metric;
//! `results/SENSITIVITY.md`), each written atomically; `REPORT.md` (the
//! report stage's, recorded in the manifest) is left alone and links to them. A variant whose configuration is invalid (e.g. a key the
//! configuration does not know yet) is reported, with the error, and skipped; the exit code is
//! then 1. A bad sweep file is exit 2. `--check` only validates every variant.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::{usage, Exit};
use crate::engine::{Column, Mode, Pipeline, Store, Table, Walk};
use crate::plan::compose::{at_path, compose};
use crate::plan::Plan;
use crate::stage_statistics::confidence::columns as conf;
use crate::stage_statistics::distribution::columns as chi;
use crate::stage_statistics::impact::columns as im;
use crate::stage_statistics::paper::CLASS_COLUMNS;
use crate::stage_statistics::reliability::columns as rel;
use crate::stage_statistics::sample::{Data, Statistic};
use crate::stage_statistics::trends::{CLEAR, TEST_LEVEL};
use crate::study::columns as key;

#[derive(Debug, clap::Args)]
pub struct Args {
    sweep: PathBuf,
    /// Only check that every variant's configuration is valid (runs nothing).
    #[arg(long)]
    check: bool,
}

/// `repro sweep SWEEP.toml`.
pub fn run(env: &super::env::Env, a: &Args) -> anyhow::Result<i32> {
    sweep(&env.pipeline, &env.store, &a.sweep, &env.cli.results_dir, &env.destinations().figures, env.progress, a.check)
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    base: PathBuf,
    /// The heading of the Markdown file (default: the sensitivity study's).
    title: Option<String>,
    #[serde(default)]
    variant: Vec<VariantFile>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct VariantFile {
    name: String,
    factor: Option<String>,
    /// A whole configuration file (relative to the sweep file, usually with its own `base`)
    /// instead of `set`/`unset`.
    config: Option<PathBuf>,
    #[serde(default)]
    set: BTreeMap<String, toml::Value>,
    #[serde(default)]
    unset: Vec<String>,
}

/// A variant as run: its name, factor, the overrides in words, and its plan or why none.
struct Variant {
    name: String,
    factor: String,
    overrides: String,
    plan: Result<Plan, String>,
}

/// A configuration's values by dotted key (`road.approach_m` -> `0.0`, `vehicle.axles.0.mass_kg`).
fn flatten(prefix: &str, v: &toml::Value, out: &mut BTreeMap<String, String>) {
    let at = |k: &str| if prefix.is_empty() { k.to_string() } else { format!("{prefix}.{k}") };
    match v {
        toml::Value::Table(t) => t.iter().for_each(|(k, x)| flatten(&at(k), x, out)),
        toml::Value::Array(a) if a.iter().any(|x| x.is_table()) => a.iter().enumerate().for_each(|(i, x)| flatten(&at(&i.to_string()), x, out)),
        x => drop(out.insert(prefix.to_string(), x.to_string())),
    }
}

/// The base TOML with a variant's `set` and `unset` applied.
fn apply(base: &toml::Value, v: &VariantFile) -> Result<String, String> {
    let mut doc = base.clone();
    for (k, val) in &v.set {
        at_path(&mut doc, k, &mut |t, last| {
            t.insert(last.to_string(), val.clone());
            Ok(())
        })?;
    }
    for k in &v.unset {
        at_path(&mut doc, k, &mut |t, last| {
            t.remove(last);
            Ok(())
        })?;
    }
    toml::to_string(&doc).map_err(|e| e.to_string())
}

fn load(path: &Path) -> anyhow::Result<(Option<String>, Vec<Variant>)> {
    let text = crate::plan::read_text(path, crate::plan::MAX_FILE_BYTES).map_err(|e| usage(format!("{}: {e}", path.display())))?;
    let file: SweepFile = toml::from_str(&text).map_err(|e| usage(format!("{}: {e}", path.display())))?;
    let base_path = path.parent().unwrap_or(Path::new(".")).join(&file.base);
    let base_text = crate::plan::read_text(&base_path, crate::plan::MAX_FILE_BYTES)
        .map_err(|e| usage(format!("{}: base = {:?}: {e}", path.display(), file.base)))?;
    // A base built on another is composed first, so `set` and `unset` see every key.
    let composed = compose(&base_text, &base_path).map_err(|e| anyhow::Error::new(Exit(2)).context(format!("the base configuration: {e}")))?;
    let base: toml::Value = toml::from_str(composed.as_deref().unwrap_or(&base_text)).map_err(|e| usage(format!("{}: {e}", base_path.display())))?;
    let mut variants = vec![Variant {
        name: "base".into(),
        factor: "base".into(),
        overrides: String::new(),
        plan: Plan::parse(&base_text, &base_path).map_err(|e| e.to_string()),
    }];
    if let Err(e) = &variants[0].plan {
        return Err(anyhow::Error::new(Exit(2)).context(format!("the base configuration: {e}")));
    }
    let mut names = std::collections::BTreeSet::new();
    for v in &file.variant {
        if !names.insert(v.name.clone()) || v.name == "base" {
            return Err(usage(format!("{}: variant name {:?} is used twice (or is \"base\")", path.display(), v.name)));
        }
        let (words, plan) = match &v.config {
            Some(_) if !v.set.is_empty() || !v.unset.is_empty() => {
                return Err(usage(format!("{}: variant {:?}: `config` and `set`/`unset` exclude each other", path.display(), v.name)))
            }
            Some(file) => {
                let at = path.parent().unwrap_or(Path::new(".")).join(file);
                let text = crate::plan::read_text(&at, crate::plan::MAX_FILE_BYTES)
                    .map_err(|e| usage(format!("{}: variant {:?}: config = {:?}: {e}", path.display(), v.name, file)))?;
                // The overrides in words: every key whose value differs from the base's.
                let composed = compose(&text, &at).map_err(|e| anyhow::Error::new(Exit(2)).context(format!("variant {:?}: {e}", v.name)))?;
                let own: toml::Value = toml::from_str(composed.as_deref().unwrap_or(&text)).map_err(|e| usage(format!("{}: {e}", at.display())))?;
                let (mut was, mut now) = (BTreeMap::new(), BTreeMap::new());
                flatten("", &base, &mut was);
                flatten("", &own, &mut now);
                let mut keys: Vec<String> = now.iter().filter(|(k, x)| was.get(*k) != Some(*x)).map(|(k, x)| format!("{k} = {x}")).collect();
                keys.extend(was.keys().filter(|k| !now.contains_key(*k)).map(|k| format!("{k} removed")));
                (vec![format!("{}: {}", file.display(), keys.join("; "))], Plan::parse(&text, &at).map_err(|e| e.to_string()))
            }
            None => (
                v.set.iter().map(|(k, x)| format!("{k} = {x}")).chain(v.unset.iter().map(|k| format!("{k} removed"))).collect(),
                apply(&base, v).and_then(|t| Plan::parse(&t, &base_path).map_err(|e| e.to_string())),
            ),
        };
        variants.push(Variant {
            name: v.name.clone(),
            factor: v.factor.clone().unwrap_or_else(|| v.name.clone()),
            overrides: words.join("; "),
            plan,
        });
    }
    Ok((file.title, variants))
}

/// The paper's headline numbers of one run, by name, in a fixed order.
pub fn metrics(tables: &BTreeMap<String, Table>, plan: &Plan) -> anyhow::Result<Vec<(String, f64)>> {
    let get = |n: &str| tables.get(n).ok_or_else(|| anyhow::anyhow!("the run wrote no {n} table"));
    let mut out = Vec::new();
    let chi = get("chi_square")?;
    let (dist, pass) = (chi.strs(chi::DISTRIBUTION)?, chi.bools(chi::PASSES)?);
    let cells = dist.iter().filter(|d| *d == "extreme-i").count();
    for d in ["extreme-i", "log-normal", "normal"] {
        out.push((format!("{d} passes (of {cells})"), (0..chi.height()).filter(|&i| dist[i] == d && pass[i]).count() as f64));
    }
    // Extreme-I's verdicts cell by cell against the paper's Tables 3-4 (its threshold 18.48).
    let (lc, class, thr) = (chi.i64s(key::LOAD_CASE)?, chi.strs(key::ROAD_CLASS)?, chi.f64s(chi::THRESHOLD)?);
    let (chi2, paper) = (chi.f64s(chi::CHI2)?, crate::stage_statistics::paper::published());
    let matches = (0..chi.height())
        .filter(|&i| dist[i] == "extreme-i")
        .filter(|&i| {
            let table = if lc[i] == 1 { &paper.table3 } else { &paper.table4 };
            table.get("extreme-i").and_then(|r| r.get(&class[i])).is_some_and(|&v| (v < paper.threshold.chi2) == (chi2[i] < thr[i]))
        })
        .count();
    out.push((format!("extreme-i verdicts as the paper (of {cells})"), matches as f64));
    let conf_t = get("confidence")?;
    let conf = conf_t.f64s(conf::CONFIDENCE)?.to_vec();
    out.push(("Table 5 confidence, min".into(), conf.iter().copied().fold(f64::INFINITY, f64::min)));
    out.push(("Table 5 confidence, max".into(), conf.iter().copied().fold(f64::NEG_INFINITY, f64::max)));
    // The order of the groups: Bridge 1's mean confidence over the classes less the others'.
    let groups = conf_t.strs(chi::BRIDGES)?;
    let mean_of = |first: bool| {
        let v: Vec<f64> = (0..conf.len()).filter(|&i| (groups[i] == groups[0]) == first).map(|i| conf[i]).collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    out.push(("Table 5: shortest group's mean confidence less the others' (points)".into(), 100.0 * (mean_of(true) - mean_of(false))));
    let exc = get("exceedance")?;
    let (el, ee) = (exc.i64s(key::LOAD_CASE)?, exc.i64s(conf::EXCEED)?);
    out.push((
        "Table 6 max exceedances (load case I)".into(),
        (0..exc.height()).filter(|&i| el[i] == 1).map(|i| ee[i]).max().map_or(f64::NAN, |m| m as f64),
    ));
    let ims = get("impact_factors")?;
    let (b, l, c, im) = (ims.i64s(key::BRIDGE)?, ims.i64s(key::LOAD_CASE)?, ims.strs(key::ROAD_CLASS)?, ims.f64s(im::IM)?);
    for class in class_names().iter().rev() {
        let v: Vec<f64> = (0..ims.height())
            .filter(|&i| plan.design.main_bridges.contains(&(b[i] as u32)) && (l[i] == 1 || l[i] == 2) && c[i] == *class)
            .map(|i| im[i])
            .collect();
        // Both load cases, as the report's class means (Fig. 12).
        out.push((format!("mean IM, {class}"), v.iter().sum::<f64>() / v.len() as f64));
    }
    let main_im: Vec<f64> = (0..ims.height()).filter(|&i| plan.design.main_bridges.contains(&(b[i] as u32))).map(|i| im[i]).collect();
    out.push((format!("non-positive IMs (of {})", main_im.len()), main_im.iter().filter(|&&x| x <= 0.0).count() as f64));
    // Section 5: every case mean with a COV below 10 % (20 replicates).
    let means = get("im_means")?;
    let (mb, cov) = (means.i64s(key::BRIDGE)?, means.f64s(im::COV_OF_MEAN)?);
    let main_cases: Vec<f64> = (0..means.height()).filter(|&i| plan.design.main_bridges.contains(&(mb[i] as u32))).map(|i| cov[i]).collect();
    out.push((format!("case means with a COV below 10 % (of {})", main_cases.len()), main_cases.iter().filter(|&&c| c < 0.1).count() as f64));
    let st = get("static")?;
    let (gov, g, pg) = (st.bools(im::GOVERNING)?, st.i64s(key::GIRDER)?, st.i64s(im::PAPER_GIRDER)?);
    let named = (0..st.height()).filter(|&i| gov[i] && pg[i] > 0).count();
    out.push((
        format!("governing girders as the paper (of {named})"),
        (0..st.height()).filter(|&i| gov[i] && pg[i] > 0 && g[i] == pg[i]).count() as f64,
    ));
    // The trends, as the report computes them (`stage_statistics::trends`), without the bootstrap.
    let data = Data::new(ims)?;
    let cases = data.observed();
    let main = crate::stage_statistics::distribution::label(&plan.design.main_bridges);
    let trend = crate::stage_statistics::trends::statistics(plan, &cases, &main);
    let stat =
        |s: Statistic| trend.iter().find(|(k, _)| k.statistic == s && k.road_class.is_none() && k.speed_kmh.is_none()).map_or(f64::NAN, |x| x.1);
    let p = crate::stage_statistics::trends::speed_tests(plan, &cases).into_iter().find(|t| t.class.is_none()).map_or(f64::NAN, |t| t.p);
    out.push(("speed: max/min of the normalised case-mean curve".into(), stat(Statistic::SpeedRatio)));
    out.push(("speed: permutation p of no speed effect".into(), p));
    out.push(("span: shortest bridge over the first past 16.76 m".into(), stat(Statistic::SpanDrop)));
    out.push(("span: relative change past 16.76 m".into(), stat(Statistic::SpanChange)));
    out.push(("span: share of cells where the shortest bridge is largest".into(), stat(Statistic::ShortestLargestShare)));
    // The reliability index (stage `reliability`, Monte Carlo, finite-element share): its range
    // over the classes' bridge means per design IM, and its lowest value.
    let rel = get("reliability")?;
    let (k, sh, cl, beta) = (rel.strs(rel::DESIGN_IM)?, rel.strs(rel::SHARE)?, rel.strs(key::ROAD_CLASS)?, rel.f64s(rel::BETA_MC)?);
    for (kind, label) in [("aashto-lrfd", "AASHTO LRFD 0.33"), ("proposed", "Eq. (11)")] {
        let fe = |i: usize| k[i] == kind && sh[i] == "finite-element";
        let means: Vec<f64> = class_names()
            .iter()
            .filter_map(|c| {
                let v: Vec<f64> = (0..rel.height()).filter(|&i| fe(i) && cl[i] == *c).map(|i| beta[i]).collect();
                (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
            })
            .collect();
        let (lo, hi) = means.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, v| (a.0.min(*v), a.1.max(*v)));
        out.push((format!("beta designed with {label}: spread over the classes"), hi - lo));
        out.push((
            format!("beta designed with {label}: lowest"),
            (0..rel.height()).filter(|&i| fe(i)).map(|i| beta[i]).fold(f64::INFINITY, f64::min),
        ));
    }
    Ok(out)
}

/// The paper's conclusions, each as a test on a run's metrics (the trends with the report's
/// thresholds, `stage_statistics::trends`, on the point estimates).
pub fn conclusions(m: &[(String, f64)]) -> Vec<(&'static str, bool)> {
    let v = |prefix: &str| m.iter().find(|(k, _)| k.starts_with(prefix)).map_or(f64::NAN, |x| x.1);
    let classes: Vec<f64> = class_names().iter().rev().map(|c| v(&format!("mean IM, {c}"))).collect();
    vec![
        ("Extreme-I fits best of the three", v("extreme-i passes") > v("log-normal passes") && v("extreme-i passes") > v("normal passes")),
        ("the proposed IM holds at 94 % or more (Table 5)", v("Table 5 confidence, min") >= 0.94),
        ("Table 6: at most 1 exceedance of 140", v("Table 6 max exceedances") <= 1.0),
        ("mean IM grows with road class", classes.windows(2).all(|w| w[1] > w[0])),
        (
            "speed has no clear effect (no effect found at 5 % and the curve's max/min below 1.25)",
            v("speed: permutation p") >= TEST_LEVEL && v("speed: max/min") < CLEAR,
        ),
        ("a large drop from the shortest span to 16.76 m (ratio above 1.25)", v("span: shortest bridge over") > CLEAR),
        ("little change past 16.76 m (relative change within +-0.25)", v("span: relative change").abs() < CLEAR - 1.0),
        ("the shortest bridge gives the largest IM most of the time", v("span: share of cells") > 0.5),
        (
            "the proposed IM keeps beta more uniform over the classes than 0.33 (half the spread or less)",
            v("beta designed with Eq. (11): spread") <= v("beta designed with AASHTO LRFD 0.33: spread") / 2.0,
        ),
    ]
}

/// The paper's side of each departure the cause study follows: (what, metric prefix, the
/// paper's value in words, does a run's value agree, how far it is from the paper).
/// The closures take the value and the count the metric is out of (its name's "(of N)").
pub(super) type Departure = (&'static str, &'static str, String, Box<dyn Fn(f64, f64) -> bool>, Box<dyn Fn(f64, f64) -> f64>);

pub(super) fn departures() -> Vec<Departure> {
    let p = crate::stage_statistics::paper::published();
    let ext_pass =
        [&p.table3, &p.table4].iter().filter_map(|t| t.get("extreme-i")).flat_map(|r| r.values()).filter(|&&v| v < p.threshold.chi2).count() as f64;
    let conf: Vec<f64> = ["confidence_1", "confidence_2_5"].iter().filter_map(|k| p.table5.get(*k)).flat_map(|r| r.values().copied()).collect();
    let (cmin, cmax) = (conf.iter().copied().fold(f64::INFINITY, f64::min), conf.iter().copied().fold(f64::NEG_INFINITY, f64::max));
    let mean = |k: &str| p.table5.get(k).map_or(f64::NAN, |r| r.values().sum::<f64>() / r.len() as f64);
    let order = 100.0 * (mean("confidence_1") - mean("confidence_2_5"));
    let band = CLEAR - 1.0;
    fn d(
        what: &'static str,
        prefix: &'static str,
        paper: String,
        agrees: impl Fn(f64, f64) -> bool + 'static,
        far: impl Fn(f64, f64) -> f64 + 'static,
    ) -> Departure {
        // A missing value (NaN) is neither on the paper's side nor at a distance from it.
        (
            what,
            prefix,
            paper,
            Box::new(move |v, of| !v.is_nan() && agrees(v, of)),
            Box::new(move |v, of| if v.is_nan() { f64::NAN } else { far(v, of) }),
        )
    }
    vec![
        d("speed: no clear trend", "speed: max/min", format!("below {CLEAR}"), |v, _| v < CLEAR, |v, _| (v - CLEAR).max(0.0)),
        d(
            "span: little change past 16.76 m",
            "span: relative change",
            format!("within +-{band}"),
            move |v, _| v.abs() < band,
            move |v, _| (v.abs() - band).max(0.0),
        ),
        d("span: a large drop to 16.76 m", "span: shortest bridge over", format!("above {CLEAR}"), |v, _| v > CLEAR, |v, _| (CLEAR - v).max(0.0)),
        d("Bridge 1 largest most of the time", "span: share of cells", "above 0.5".into(), |v, _| v > 0.5, |v, _| (0.5 - v).max(0.0)),
        d("no non-positive IM", "non-positive IMs", "0 (finite log-normal statistics)".into(), |v, _| v == 0.0, |v, _| v),
        d("Extreme-I's verdicts cell by cell", "extreme-i verdicts as the paper", "all cells".into(), |v, of| v == of, |v, of| of - v),
        d("Extreme-I passes", "extreme-i passes", format!("{ext_pass:.0} of 10"), move |v, _| v == ext_pass, move |v, _| (v - ext_pass).abs()),
        d(
            "Table 5: lowest confidence",
            "Table 5 confidence, min",
            format!("{cmin:.3}"),
            move |v, _| (v - cmin).abs() < 0.005,
            move |v, _| (v - cmin).abs(),
        ),
        d(
            "Table 5: highest confidence",
            "Table 5 confidence, max",
            format!("{cmax:.3}"),
            move |v, _| (v - cmax).abs() < 0.005,
            move |v, _| (v - cmax).abs(),
        ),
        d("Table 5: Bridge 1 below Bridges 2-5", "Table 5: shortest group's", format!("{order:+.1} points"), |v, _| v < 0.0, |v, _| v.max(0.0)),
        d("Section 5: every case mean with a COV below 10 %", "case means with a COV", "every case".into(), |v, of| v == of, |v, of| of - v),
    ]
}

pub fn sweep(
    pipeline: &Pipeline<Plan>,
    store: &Store,
    path: &Path,
    results: &Path,
    figures: &Path,
    progress: bool,
    check: bool,
) -> anyhow::Result<i32> {
    // The outputs are named after the sweep file: configs/causes.toml writes causes.parquet,
    // CAUSES.md and causes.png.
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or_default().to_string();
    if stem.is_empty() || !stem.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_') {
        return Err(usage(format!(
            "sweep file {}: its name (without .toml) names the outputs and must be letters, digits, '-' or '_'",
            path.display()
        )));
    }
    // Its figure must not take the name of another's: a run's figures, the tails study's, a
    // study's (`<study>_morris` ...), which writing its pages would overwrite or delete.
    let taken = crate::stage_statistics::catalogue::FIGURES.iter().map(|(f, _)| f.trim_end_matches(".png")).chain(["tails"]);
    if let Some(other) = taken.clone().find(|t| crate::plot::is_page_of(t, &stem) || crate::plot::is_page_of(&stem, t)) {
        return Err(usage(format!(
            "sweep file {}: its figure would be figures/{stem}, which is the figure {other} of another command: rename the sweep file",
            path.display()
        )));
    }
    if ["_morris", "_sobol", "_curves"].iter().any(|s| stem.ends_with(s)) {
        return Err(usage(format!(
            "sweep file {}: a name ending in _morris, _sobol or _curves is a study's figure: rename the sweep file",
            path.display()
        )));
    }
    let (title, variants) = load(path)?;
    if check {
        for v in &variants {
            match &v.plan {
                Ok(_) => println!("ok       {:<32} {}", v.name, v.overrides),
                Err(e) => println!("INVALID  {:<32} {}: {e}", v.name, v.overrides),
            }
        }
        return Ok(if variants.iter().all(|v| v.plan.is_ok()) { 0 } else { 1 });
    }
    let mut rows: Vec<(String, String, String, String, f64)> = Vec::new();
    let mut runs: Vec<(usize, Vec<(String, f64)>)> = Vec::new();
    let mut skipped = Vec::new();
    for (vi, v) in variants.iter().enumerate() {
        let plan = match &v.plan {
            Ok(p) => p,
            Err(e) => {
                eprintln!("variant {:?} ({}): not run: {e}", v.name, v.overrides);
                skipped.push((v.name.clone(), e.clone()));
                continue;
            }
        };
        let t0 = std::time::Instant::now();
        let reports = Walk { pipeline, plan, store, progress }
            .walk(&["confidence".to_string(), "reliability".to_string()], Mode::Execute)
            .map_err(anyhow::Error::msg)?;
        if let Some(bad) = reports.iter().find(|r| r.state.is_error()) {
            let e = format!("stage {} did not complete: {:?}", bad.stage, bad.state);
            eprintln!("variant {:?}: {e}", v.name);
            skipped.push((v.name.clone(), e));
            continue;
        }
        let (mut cases, mut cached, mut stages) = (0, 0, Vec::new());
        for r in &reports {
            if let crate::engine::State::Computed { cases_computed, cases_cached, .. } = r.state {
                stages.push(r.stage);
                cases += cases_computed;
                cached += cases_cached;
            }
        }
        let computed = format!(
            "computed: {}; {cases} cases computed, {cached} cached",
            if stages.is_empty() { "nothing".to_string() } else { stages.join(" ") }
        );
        let mut tables = BTreeMap::new();
        for a in reports.iter().flat_map(|r| r.outputs.iter()) {
            if let Ok(t) = Table::from_parquet(&a.bytes) {
                tables.insert(a.record.name.clone(), t);
            }
        }
        let m = metrics(&tables, plan)?;
        println!(
            "{:<40} {:>6.1} s ({computed})  {}",
            v.name,
            t0.elapsed().as_secs_f64(),
            m.iter().map(|(k, x)| format!("{k}: {x:.4}")).collect::<Vec<_>>().join(", ")
        );
        for (k, x) in &m {
            rows.push((v.name.clone(), v.factor.clone(), v.overrides.clone(), k.clone(), *x));
        }
        runs.push((vi, m));
    }
    let base: BTreeMap<String, f64> = runs.first().map(|r| r.1.iter().cloned().collect()).unwrap_or_default();
    let t = Table::new()
        .with("variant", Column::Str(rows.iter().map(|r| r.0.clone()).collect()))
        .with("factor", Column::Str(rows.iter().map(|r| r.1.clone()).collect()))
        .with("overrides", Column::Str(rows.iter().map(|r| r.2.clone()).collect()))
        .with("metric", Column::Str(rows.iter().map(|r| r.3.clone()).collect()))
        .with("value", Column::F64(rows.iter().map(|r| r.4).collect()))
        .with("base", Column::F64(rows.iter().map(|r| base.get(&r.3).copied().unwrap_or(f64::NAN)).collect()))
        .with("change", Column::F64(rows.iter().map(|r| r.4 - base.get(&r.3).copied().unwrap_or(f64::NAN)).collect()));
    // Written beside the run's results, each atomically; REPORT.md (the report stage's, in the
    // manifest) is left alone and links to SENSITIVITY.md.
    let write = |path: std::path::PathBuf, bytes: &[u8]| {
        crate::engine::store::write_atomic(&path, bytes).map_err(|e| anyhow::anyhow!("results I/O at {}: {e}", path.display()))
    };
    let (parquet, md_path) = (results.join(format!("{stem}.parquet")), results.join(format!("{}.md", stem.to_uppercase())));
    write(parquet.clone(), &t.to_parquet()?)?;
    // The tornado, in pages a journal page holds each.
    let pics = figure(&variants, &runs).map_err(anyhow::Error::msg)?;
    super::pages::write(figures, &stem, &pics)?;
    let md = section(path, &stem, &variants, &runs, &skipped);
    let title = title.unwrap_or_else(|| "Sensitivity of the paper's conclusions".into());
    write(md_path.clone(), format!("# {title}\n\n{md}").as_bytes())?;
    println!("wrote {}, {} ({} pages), {}", parquet.display(), figures.join(&stem).display(), pics.len(), md_path.display());
    // The run's page embeds the study: it is written anew with it.
    if let Some(p) = crate::site::write(results, figures)? {
        println!("wrote {}", p.display());
    }
    Ok(if skipped.is_empty() { 0 } else { 1 })
}

/// The tornado: per metric, each factor's range over its variants against the base.
fn figure(variants: &[Variant], runs: &[(usize, Vec<(String, f64)>)]) -> Result<Vec<crate::plot::Picture>, crate::plot::PlotError> {
    use crate::plot::tornado::{pages, Panel};
    // A panel's rows: at most MOST_ROWS factors, a 7 pt line each.
    let cell = (780, 120 + 36 * crate::plot::tornado::MOST_ROWS as u32);
    let Some((_, base)) = runs.first() else { return pages(&[], 1, cell) };
    let panels: Vec<Panel> = base
        .iter()
        .enumerate()
        .map(|(j, (metric, b))| {
            let mut by: BTreeMap<&str, (f64, f64)> = BTreeMap::new();
            for (vi, m) in runs.iter().skip(1) {
                let x = m.get(j).map_or(f64::NAN, |p| p.1);
                let e = by.entry(variants[*vi].factor.as_str()).or_insert((x, x));
                *e = (e.0.min(x), e.1.max(x));
            }
            let (x_label, integer) = axis_of(metric);
            let title = format!("{} {}", crate::stage_figures::names::panel(j), crate::stage_figures::names::metric(metric));
            Panel { title, x_label, integer, base: *b, rows: by.into_iter().map(|(k, (lo, hi))| (k.to_string(), lo, hi)).collect() }
        })
        .collect();
    pages(&panels, 2, cell)
}

/// A metric's axis label with its unit, and whether it is a count (integer ticks).
pub(super) fn axis_of(metric: &str) -> (String, bool) {
    let count = metric.contains("(of ") || metric.contains("exceedances");
    let label = if count {
        "count"
    } else if metric.starts_with("mean IM") {
        "mean impact factor"
    } else if metric.starts_with("beta") {
        "reliability index \u{3b2}"
    } else if metric.contains("(points)") {
        "percentage points"
    } else if metric.contains("confidence") {
        "confidence level"
    } else if metric.contains("permutation p") {
        "p-value"
    } else if metric.contains("share") {
        "share of cells"
    } else {
        "ratio"
    };
    (label.to_string(), count)
}

/// The Markdown section: the conclusions per variant, which survive every variant, the metrics.
fn section(path: &Path, stem: &str, variants: &[Variant], runs: &[(usize, Vec<(String, f64)>)], skipped: &[(String, String)]) -> String {
    let mut s = String::new();
    let w = &mut s;
    let _ = writeln!(w, "Written by `repro sweep {}`: the base and its variants on one cache; `results/{stem}.parquet` has every number, the figure `figures/{stem}` the tornado (bars: the range over a factor's variants; line: the base), in as many pages (`{stem}_p1.png`, ...) as a journal page needs.\n", path.display());
    let verdicts: Vec<(usize, Vec<(&str, bool)>)> = runs.iter().map(|(vi, m)| (*vi, conclusions(m))).collect();
    if let Some((_, first)) = verdicts.first() {
        let _ = writeln!(w, "| the paper's conclusion | holds in | fails under |\n|---|---|---|");
        for (j, (claim, _)) in first.iter().enumerate() {
            let fails: Vec<String> = verdicts.iter().filter(|(_, c)| !c[j].1).map(|(vi, _)| variants[*vi].name.clone()).collect();
            let holds = verdicts.len() - fails.len();
            let _ = writeln!(
                w,
                "| {claim} | {holds} of {} runs{} | {} |",
                verdicts.len(),
                if fails.is_empty() { " (survives every variant)" } else { "" },
                if fails.is_empty() { "-".into() } else { fails.join(", ") }
            );
        }
    }
    // The departures from the paper: where each stands in the base, which variants reach the
    // paper's side, and which comes closest.
    if runs.len() > 1 {
        let _ = writeln!(w, "\n### The departures from the paper, variant by variant\n\n| departure | the paper | base | variants that reach the paper | closest variant (value) |\n|---|---|---|---|---|");
        for (what, prefix, paper, agrees, distance) in departures() {
            // The value, and the count it is out of ("... (of 350)").
            let value = |m: &[(String, f64)]| {
                m.iter().find(|(k, _)| k.starts_with(prefix)).map_or((f64::NAN, f64::NAN), |(k, x)| {
                    (*x, k.rsplit_once("(of ").and_then(|(_, n)| n.trim_end_matches(')').parse().ok()).unwrap_or(f64::NAN))
                })
            };
            let agrees = |m: &[(String, f64)]| {
                let (v, of) = value(m);
                agrees(v, of)
            };
            let far = |m: &[(String, f64)]| {
                let (v, of) = value(m);
                distance(v, of)
            };
            let base = value(&runs[0].1).0;
            let reach: Vec<&str> = runs.iter().skip(1).filter(|(_, m)| agrees(m)).map(|(vi, _)| variants[*vi].name.as_str()).collect();
            let closest = runs.iter().skip(1).min_by(|a, b| far(&a.1).total_cmp(&far(&b.1)));
            let show = |v: f64| if v.fract() == 0.0 { format!("{v:.0}") } else { format!("{v:.3}") };
            let _ = writeln!(
                w,
                "| {what} | {paper} | {}{} | {} | {} |",
                show(base),
                if agrees(&runs[0].1) { " (agrees)" } else { "" },
                if reach.is_empty() { "none".into() } else { reach.join(", ") },
                closest.map_or("-".into(), |(vi, m)| format!("{} ({})", variants[*vi].name, show(value(m).0)))
            );
        }
    }
    if let Some((_, base)) = runs.first() {
        let _ = writeln!(
            w,
            "\n| variant | overrides | {} |\n|---|---|{}",
            base.iter().map(|(k, _)| k.as_str()).collect::<Vec<_>>().join(" | "),
            "---|".repeat(base.len())
        );
        for (vi, m) in runs {
            let _ = writeln!(
                w,
                "| {} | {} | {} |",
                variants[*vi].name,
                if variants[*vi].overrides.is_empty() { "-" } else { &variants[*vi].overrides },
                m.iter().map(|(_, x)| if x.fract() == 0.0 { format!("{x:.0}") } else { format!("{x:.3}") }).collect::<Vec<_>>().join(" | ")
            );
        }
    }
    for (name, e) in skipped {
        let _ = writeln!(w, "\nNot run: variant {name:?}: {e}");
    }
    let _ = writeln!(w);
    s
}

/// The road classes' names in the column order of the paper's tables (very poor first).
fn class_names() -> [&'static str; 5] {
    CLASS_COLUMNS.map(|c| c.name())
}
