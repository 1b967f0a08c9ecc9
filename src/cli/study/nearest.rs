//! The configuration nearest the paper: a seeded, deterministic search over the factors
//! screening keeps, within their ranges, for the smallest declared distance to the paper's
//! published statements. It is offered under that name (`[nearest] config`, by default
//! `paper-nearest.toml` beside the study file) and never becomes the default.
//!
//! The distance is a sum of terms, each 0 on the paper's side, written down term by term:
//! - **Tables 3-6, verdict by verdict:** the mean rank of the verdicts of the tables' checks
//!   (agrees 0, consistent 1/3, inconclusive 2/3, differs 1; `evaluate::TABLES`);
//! - **the trend statements and the COV claim:** each departure of the study whose metric is a
//!   speed trend, a span trend or the share of case means with a COV below 10 %, as its distance
//!   from the paper's side over the base's (at least the metric's resolution): 1 at the base.
//!
//! The tables' term counts verdicts, and "agrees" means the paper's value lies inside our
//! interval: a configuration whose intervals are wider agrees more easily. The report prints the
//! agreements beside the terms so that a reader sees which moved.
//!
//! The search starts from the nearest of the base and the runs that move only kept factors (the
//! Sobol' and curve runs), then moves one kept factor at a time by a step of its normalised
//! range (half of it first; a level factor by one level), in an order drawn from the seed,
//! keeping a move that lowers the distance; a round without one halves the step. It stops after
//! `evaluations` new points or below a step of 1/16.

use super::analysis::{value, Departure};
use super::evaluate::{Metrics, TABLES};
use super::file::{unit, NearestSpec, Study};
use super::Run;
use crate::gsa::Scale;

/// The departures whose metrics are the paper's trend statements and its COV claim.
const STATEMENTS: [&str; 2] = ["speed:", "span:"];
const COV: &str = "case means with a COV below 10 %";

/// The distance's terms of a run's metrics, by name, in a fixed order: those the base's design
/// can state (a term NaN at the base, such as the span trend of a design without a bridge past
/// 16.76 m, is left out; NaN in a run makes its distance NaN).
pub fn terms(m: &Metrics, base: &Metrics, deps: &[Departure]) -> Vec<(String, f64)> {
    let mut out = vec![("Tables 3-6, verdict by verdict".to_string(), value(m, TABLES).0, value(base, TABLES).0)];
    for d in deps.iter().filter(|d| STATEMENTS.iter().any(|p| d.metric.starts_with(p)) || d.metric.starts_with(COV)) {
        let (v, of) = value(m, &d.metric);
        let (b, bof) = value(base, &d.metric);
        let resolution = if d.count { 1.0 } else { 0.01 };
        let at_base = (d.distance)(b, bof);
        out.push((d.what.clone(), (d.distance)(v, of) / at_base.max(resolution), at_base));
    }
    out.into_iter().filter(|t| !t.2.is_nan()).map(|t| (t.0, t.1)).collect()
}

/// The distance: the sum of the terms (NaN if any is).
pub fn distance(m: &Metrics, base: &Metrics, deps: &[Departure]) -> f64 {
    terms(m, base, deps).iter().map(|t| t.1).sum()
}

/// A run's distance; None for a failed run or a distance that is not a number.
fn run_distance(r: &Run, base: &Metrics, deps: &[Departure]) -> Option<f64> {
    r.metrics().map(|m| distance(&m, base, deps)).filter(|d| !d.is_nan())
}

/// Whether a run moves no factor but the `kept` ones (the others at the base).
fn moves_only(r: &Run, kept: &[usize]) -> bool {
    r.values.iter().enumerate().all(|(i, v)| v.is_nan() || kept.contains(&i))
}

/// The search's runs, in order (the points it evaluated; a point it had seen is not run again).
pub fn search(
    study: &Study,
    kept: &[usize],
    runs: &[Run],
    base: &Metrics,
    deps: &[Departure],
    evaluations: usize,
    point: &dyn Fn(Vec<f64>) -> Run,
) -> Vec<Run> {
    // A point that failed, or whose distance is not a number, is never the nearest.
    let d_of = |r: &Run| run_distance(r, base, deps).unwrap_or(f64::INFINITY);
    let Some(start) = runs.iter().filter(|r| moves_only(r, kept)).min_by(|a, b| d_of(a).total_cmp(&d_of(b))) else { return Vec::new() };
    let (mut x, mut best) = (start.values.clone(), d_of(start));
    // A point is new when its configuration is (a level that sets the base's own value is the
    // base again).
    let text = |v: &[f64]| study.config(v).unwrap_or_default();
    let mut seen: std::collections::BTreeSet<String> = runs.iter().map(|r| text(&r.values)).collect();
    let mut out: Vec<Run> = Vec::new();
    let mut rng = crate::rng::stream(study.seed, "gsa", "nearest-search");
    let mut step = 0.5;
    while out.len() < evaluations && step >= 1.0 / 16.0 {
        // The factors' order of this round, by a Fisher-Yates shuffle from the seed's stream.
        let mut order = kept.to_vec();
        for j in (1..order.len()).rev() {
            order.swap(j, ((crate::rng::uniform(&mut rng) * (j + 1) as f64) as usize).min(j));
        }
        let mut moved = false;
        for &i in &order {
            let f = &study.factors[i].factor;
            let u = if x[i].is_nan() { study.factors[i].base_u } else { unit(f, x[i]) };
            for to in moves(f.scale, u, step) {
                if out.len() >= evaluations {
                    break;
                }
                let mut y = x.clone();
                y[i] = f.value(to);
                if !seen.insert(text(&y)) {
                    continue;
                }
                let r = point(y.clone());
                let d = d_of(&r);
                out.push(r);
                if d < best {
                    (x, best, moved) = (y, d, true);
                    break;
                }
            }
        }
        if !moved {
            step /= 2.0;
        }
    }
    out
}

/// The unit coordinates a factor at `u` (NaN: off its range, or a level the base is not) moves
/// to with a step: both ends when it has no coordinate; one level either way for levels.
fn moves(scale: Scale, u: f64, step: f64) -> Vec<f64> {
    if u.is_nan() {
        return vec![0.0, 1.0];
    }
    let step = match scale {
        Scale::Levels(n) => 1.0 / (n.max(2) - 1) as f64,
        _ => step,
    };
    let mut v: Vec<f64> = [u - step, u + step].into_iter().filter(|t| (-1e-12..=1.0 + 1e-12).contains(t)).map(|t| t.clamp(0.0, 1.0)).collect();
    v.dedup();
    v
}

/// The search's result: the nearest run, its distance term by term against the base's, and the
/// runs nearly as near.
pub struct Nearest {
    /// The kept factors the search moved.
    pub factors: Vec<usize>,
    /// The index of the nearest run among the study's runs, and its factor values.
    pub run: usize,
    pub values: Vec<f64>,
    pub terms: Vec<(String, f64)>,
    pub base_terms: Vec<(String, f64)>,
    /// New points the search ran.
    pub evaluated: usize,
    /// The other runs (that move only those factors) within `limit` of the distance: (index,
    /// distance).
    pub near: Vec<(usize, f64)>,
    pub limit: f64,
    pub within: f64,
    /// Where the configuration goes, its text, and the folder of its full run.
    pub config: std::path::PathBuf,
    pub text: String,
    pub results: String,
}

impl Nearest {
    pub fn distance(&self) -> f64 {
        self.terms.iter().map(|t| t.1).sum()
    }
    pub fn base_distance(&self) -> f64 {
        self.base_terms.iter().map(|t| t.1).sum()
    }
}

/// The nearest of the runs that move only the `kept` factors (the base among them).
pub fn optimum(
    study: &Study,
    n: &NearestSpec,
    kept: &[usize],
    runs: &[Run],
    base: &Metrics,
    deps: &[Departure],
    evaluated: usize,
) -> Option<Nearest> {
    let candidates: Vec<(usize, f64)> =
        runs.iter().enumerate().filter(|(_, r)| moves_only(r, kept)).filter_map(|(i, r)| run_distance(r, base, deps).map(|d| (i, d))).collect();
    let &(best, d) = candidates.iter().min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)))?;
    let metrics = runs[best].metrics()?;
    let base_d = distance(base, base, deps);
    let limit = d + n.within * (base_d - d).max(0.0);
    let near = candidates.iter().copied().filter(|&(i, x)| i != best && x <= limit).collect();
    let values = runs[best].values.clone();
    let body = study.config(&values).ok()?;
    let moved: Vec<String> = kept
        .iter()
        .filter(|&&i| !values[i].is_nan())
        .map(|&i| format!("#   {} = {}", study.factors[i].factor.name, study.factors[i].describe(values[i])))
        .collect();
    let text = format!(
        "# The configuration nearest the paper that `repro study {}` found (its report, \"The configuration\n\
         # nearest the paper\"): the study's base with the factors below moved, within their ranges, to\n\
         # the smallest distance to the paper's published statements ({d:.4}; the base {base_d:.4}). A reading\n\
         # that reproduces more of the paper's statements, offered under its own name: it is not the\n\
         # default, and pipeline.toml stays the paper run.\n{}\n\n{body}",
        study.path.file_name().map_or_else(|| study.path.display().to_string(), |f| f.to_string_lossy().into_owned()),
        if moved.is_empty() { "#   (none: the base is the nearest)".to_string() } else { moved.join("\n") }
    );
    Some(Nearest {
        factors: kept.to_vec(),
        run: best,
        values,
        terms: terms(&metrics, base, deps),
        base_terms: terms(base, base, deps),
        evaluated,
        near,
        limit,
        within: n.within,
        config: study.path.parent().unwrap_or(std::path::Path::new(".")).join(&n.config),
        text,
        results: n.results.clone(),
    })
}

/// Writes the configuration, checks it, and runs it fully (`repro run all` into its folder of the
/// results directory, on the study's cache); the run's exit code.
pub fn publish(env: &crate::cli::env::Env, n: &Nearest) -> anyhow::Result<i32> {
    crate::engine::store::write_atomic(&n.config, n.text.as_bytes()).map_err(|e| anyhow::anyhow!("writing {}: {e}", n.config.display()))?;
    println!("wrote {}", n.config.display());
    if let Err(e) = crate::plan::Plan::load(&n.config) {
        eprintln!("error: {}: the configuration nearest the paper does not check: {e}", n.config.display());
        return Ok(1);
    }
    let dir = env.cli.results_dir.join(&n.results);
    let mut cmd = std::process::Command::new(std::env::current_exe()?);
    cmd.arg("--config")
        .arg(&n.config)
        .arg("--cache-dir")
        .arg(&env.cli.cache_dir)
        .arg("--results-dir")
        .arg(&dir)
        .arg("--figures-dir")
        .arg(dir.join("figures"));
    if let Some(j) = env.cli.jobs {
        cmd.arg("--jobs").arg(j.to_string());
    }
    let status = cmd.args(["run", "all"]).stdout(std::process::Stdio::null()).status()?;
    if status.success() {
        println!("ran {} fully: {}", n.config.display(), dir.join("REPORT.md").display());
        Ok(0)
    } else {
        eprintln!("error: the full run of {} failed ({status})", n.config.display());
        Ok(1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moves_stay_on_the_range_and_levels_move_by_one() {
        assert_eq!(moves(Scale::Linear, 0.5, 0.5), vec![0.0, 1.0]);
        assert_eq!(moves(Scale::Log, 0.0, 0.25), vec![0.25]);
        assert_eq!(moves(Scale::Levels(3), 0.5, 0.125), vec![0.0, 1.0]);
        assert_eq!(moves(Scale::Levels(2), 0.0, 0.5), vec![1.0]);
        assert_eq!(moves(Scale::Linear, f64::NAN, 0.5), vec![0.0, 1.0]);
    }
}
