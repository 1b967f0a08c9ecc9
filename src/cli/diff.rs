//! `repro diff A.toml B.toml`: both parameter sets run against one cache (so every entry they
//! have in common is computed once), then (1) the parameters that differ, (2) the stages each
//! difference reaches, (3) the rows of every results table whose values differ.

use std::collections::BTreeMap;
use std::path::Path;

use crate::engine::key::{explain, value_diff};
use crate::engine::Artifact;
use crate::engine::{Column, Mode, Pipeline, Publish, Report, Store, Table, Walk};
use crate::plan::Plan;

#[derive(Debug, clap::Args)]
pub struct Args {
    a: std::path::PathBuf,
    b: std::path::PathBuf,
    /// Differing rows printed per table at most.
    #[arg(long, default_value_t = 20)]
    max_rows: usize,
}

/// `repro diff A B`.
pub fn run(env: &super::env::Env, a: &Args) -> anyhow::Result<i32> {
    // diff compares runs through the cache; a torn results directory is only reported.
    env.mixed();
    env.sweep_temps();
    diff(&env.pipeline, &env.store, &a.a, &a.b, a.max_rows, env.progress)
}

pub fn diff(pipeline: &Pipeline<Plan>, store: &Store, a: &Path, b: &Path, max_rows: usize, progress: bool) -> anyhow::Result<i32> {
    let (pa, pb) = (super::exit::load_plan(a)?, super::exit::load_plan(b)?);
    println!("parameters that differ ({} -> {}):", a.display(), b.display());
    let va = serde_json::to_value(&pa)?;
    let vb = serde_json::to_value(&pb)?;
    let params = value_diff("", Some(&va), Some(&vb));
    if params.is_empty() {
        println!("  (none)");
    }
    for (path, o, n) in &params {
        let s = |v: &Option<serde_json::Value>| v.as_ref().map_or("(absent)".into(), |v| v.to_string());
        println!("  {path}: {} -> {}", s(o), s(n));
    }
    let all = vec!["all".to_string()];
    let ra = Walk { pipeline, plan: &pa, store, progress }.walk(&all, Mode::Execute).map_err(anyhow::Error::msg)?;
    let rb = Walk { pipeline, plan: &pb, store, progress }.walk(&all, Mode::Execute).map_err(anyhow::Error::msg)?;

    println!("stages:");
    let mut failed = false;
    for (x, y) in ra.iter().zip(&rb) {
        let label = match (&x.preimage, &y.preimage, x.state.is_error() || y.state.is_error()) {
            (_, _, true) => {
                failed = true;
                let s = |r: &Report| match &r.state {
                    crate::engine::State::Failed(e) => format!("failed: {e}"),
                    _ => "ran".into(),
                };
                format!("A {}; B {}", s(x), s(y))
            }
            (Some(_), Some(_), _) if x.key == y.key => "same key: computed once, shared".into(),
            (Some(p), Some(q), _) => {
                let why: Vec<String> = explain(p, q).iter().map(|d| d.to_string()).collect();
                format!("differs: {}", why.join("; "))
            }
            _ => "not reached (an upstream stage did not complete)".into(),
        };
        println!("  {:<13} {label}", x.stage);
    }

    println!("results:");
    let tables = |rs: &[Report]| -> BTreeMap<String, Artifact> {
        rs.iter()
            .flat_map(|r| r.outputs.iter())
            .filter_map(|a| match &a.record.publish {
                Publish::Results(f) if f.ends_with(".parquet") => Some((f.clone(), a.clone())),
                _ => None,
            })
            .collect()
    };
    let (ta, tb) = (tables(&ra), tables(&rb));
    for (name, x) in &ta {
        let Some(y) = tb.get(name) else {
            println!("  {name}: only in A");
            continue;
        };
        if x.record.hash == y.record.hash {
            println!("  {name}: identical");
            continue;
        }
        let (t, u) = (Table::from_parquet(&x.bytes)?, Table::from_parquet(&y.bytes)?);
        compare(name, &t, &u, max_rows);
    }
    for name in tb.keys().filter(|n| !ta.contains_key(*n)) {
        println!("  {name}: only in B");
    }
    Ok(if failed { 1 } else { 0 })
}

/// The key columns of each results table (the leading columns that name a row); a table not
/// listed here is keyed by its leading non-float columns.
const KEYS: [(&str, usize); 17] = [
    ("modes.parquet", 2),
    ("modes_f1.parquet", 1),
    ("profiles_sample.parquet", 2),
    ("profiles_stats.parquet", 1),
    ("coupled.parquet", 6),
    ("crossing_sample.parquet", 0),
    ("static.parquet", 3),
    ("impact_factors.parquet", 5),
    ("im_means.parquet", 4),
    ("chi_square.parquet", 3),
    ("gumbel_fits.parquet", 3),
    ("confidence.parquet", 2),
    ("exceedance.parquet", 3),
    ("codes.parquet", 1),
    ("verification.parquet", 1),
    ("verification", 1),
    ("bootstrap.parquet", 6),
];

/// Rows are matched by their key columns (and, among rows with equal keys, by order); every
/// other column is compared value by value.
fn compare(name: &str, a: &Table, b: &Table, max_rows: usize) {
    let lead = |t: &Table| t.columns.iter().take_while(|(_, c)| !matches!(c, Column::F64(_))).count();
    let nk = KEYS.iter().find(|(n, _)| *n == name).map_or(lead(a).min(lead(b)), |(_, k)| *k).min(a.columns.len()).min(b.columns.len());
    let key = |t: &Table, i: usize| -> String { t.columns[..nk].iter().map(|(n, c)| format!("{n}={}", c.cell(i))).collect::<Vec<_>>().join(" ") };
    let index = |t: &Table| {
        let mut seen: BTreeMap<String, usize> = BTreeMap::new();
        let mut out = BTreeMap::new();
        for i in 0..t.height() {
            let k = key(t, i);
            let n = seen.entry(k.clone()).or_insert(0);
            out.insert((k, *n), i);
            *n += 1;
        }
        out
    };
    let (ia, ib) = (index(a), index(b));
    let mut lines = Vec::new();
    let mut differing = 0;
    for ((k, n), &i) in &ia {
        let Some(&j) = ib.get(&(k.clone(), *n)) else {
            differing += 1;
            lines.push(format!("    {k}: only in A"));
            continue;
        };
        let mut cells = Vec::new();
        for (cname, ca) in &a.columns[nk..] {
            let Ok(cb) = b.column(cname) else { continue };
            let (mut x, mut y) = (ca.cell(i), cb.cell(j));
            if x != y {
                if let (Column::F64(p), Column::F64(q)) = (ca, cb) {
                    // Six significant digits, unless that hides the difference.
                    if g6(p[i]) != g6(q[j]) {
                        (x, y) = (g6(p[i]), g6(q[j]));
                    }
                }
                let change = match (ca, cb) {
                    (Column::F64(p), Column::F64(q)) if p[i] != 0.0 => format!(" ({:+.3}%)", (q[j] / p[i] - 1.0) * 100.0),
                    _ => String::new(),
                };
                cells.push(format!("{cname} {x} -> {y}{change}"));
            }
        }
        if !cells.is_empty() {
            differing += 1;
            let label = if k.is_empty() { format!("row {}", n + 1) } else { k.clone() };
            lines.push(format!("    {label}: {}", cells.join(", ")));
        }
    }
    for (k, _) in ib.keys().filter(|k| !ia.contains_key(*k)) {
        differing += 1;
        lines.push(format!("    {k}: only in B"));
    }
    let shown = if lines.len() > max_rows { format!(" (first {max_rows} shown; --max-rows to see more)") } else { String::new() };
    println!("  {name}: {differing} of {} rows differ{shown}", ia.len().max(ib.len()));
    for l in lines.iter().take(max_rows) {
        println!("{l}");
    }
}

/// A number with six significant digits, in plain or exponent notation.
fn g6(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return v.to_string();
    }
    let e = v.abs().log10().floor() as i32;
    if (-3..6).contains(&e) {
        let d = (5 - e).max(0) as usize;
        let s = format!("{v:.d$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{v:.5e}")
    }
}
