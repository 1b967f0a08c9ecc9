//! `repro study STUDY.toml`: a global sensitivity study of the departures from the paper over
//! the factors' whole ranges. Screening by Morris's elementary effects over every factor, then
//! Sobol' indices and response curves on the factors screening keeps (`[sobol]`, `[curves]`).
//! Every design point is a configuration run on the one cache, so what points share (a factor
//! that moves only the statistics leaves the crossings cached) is computed once.
//!
//! Outputs, named after the study file (`configs/gsa.toml`: `results/GSA.md`,
//! `results/gsa_runs.parquet` one row per run with every factor value, every metric and its
//! error, `results/gsa_indices.parquet`, and the figures `gsa_morris`, `gsa_sobol`,
//! `gsa_curves` as PNG and SVG), each written atomically. Exit 2 for a study refused before any
//! run (a bad range, key, level, or a design over `max_hours`); a design point that fails is
//! recorded with its error and the estimators use the others (they say how many).

mod analysis;
mod evaluate;
mod file;
mod write;

use std::path::PathBuf;

use super::usage;
use crate::gsa::{Bootstrap, Design, Factor};

use analysis::Departure;
use evaluate::{Cost, Metrics};
use file::Study;

#[derive(Debug, clap::Args)]
pub struct Args {
    study: PathBuf,
    /// Check the study file and print the design and its estimated cost (runs nothing).
    #[arg(long)]
    check: bool,
}

/// Cost of one RK4 step of the coupled stage per thread, s: the paper run's 27 s of thread time
/// for 6.8e7 steps on this project's 2-core machine (README, Performance), rounded up.
const STEP_S: f64 = 0.5e-6;
/// The other stages of a run on that machine, s, whatever its crossings: the paper run's modes,
/// profiles, reliability, report and figures take about 8 s cold (README, Performance).
const OTHER_S: f64 = 8.0;
/// The cores of the machine those costs were measured on.
const REFERENCE_CORES: f64 = 2.0;

/// One run of the study.
pub struct Run {
    /// "base", "morris", "sobol" or "curve".
    pub design: &'static str,
    /// Each factor's value (NaN: the base configuration's).
    pub values: Vec<f64>,
    pub result: Result<(Metrics, Cost), String>,
}

impl Run {
    fn metrics(&self) -> Option<Metrics> {
        self.result.as_ref().ok().map(|r| r.0.clone())
    }
}

pub fn run(env: &super::env::Env, a: &Args) -> anyhow::Result<i32> {
    let stem = a.study.file_stem().and_then(|s| s.to_str()).unwrap_or_default().to_string();
    if stem.is_empty() || !stem.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_') {
        return Err(usage(format!(
            "study file {}: its name (without .toml) names the outputs and must be letters, digits, '-' or '_'",
            a.study.display()
        )));
    }
    let study = Study::load(&a.study).map_err(usage)?;
    let factors: Vec<Factor> = study.factors.iter().map(|f| f.factor.clone()).collect();
    let morris = crate::gsa::morris_design(&factors, study.morris.trajectories, study.morris.levels, study.seed)
        .map_err(|e| usage(format!("{}: [morris]: {e}", a.study.display())))?;
    let keep = study.sobol.as_ref().map_or(0, |s| s.keep.min(factors.len()));
    // The cost before any run, on the project's 2-core machine whatever this one is (so a
    // study file is accepted or refused the same everywhere): each Morris point's own crossings,
    // the later points' at the most a Morris point has, and the other stages, as if nothing
    // were cached (what points share costs less).
    let steps_of = |values: &[f64]| study.config(values).ok().and_then(|t| study.plan(&t).ok()).map(|p| design_steps(&p));
    let base_plan = study.plan(&study.config(&vec![f64::NAN; factors.len()]).map_err(usage)?).map_err(usage)?;
    let base_steps = design_steps(&base_plan);
    let morris_steps: Vec<f64> = morris.values().iter().map(|v| steps_of(v).unwrap_or(base_steps)).collect();
    let most = morris_steps.iter().copied().fold(base_steps, f64::max);
    let later = study.sobol.as_ref().map_or(0, |s| s.samples * (keep + 2)) + study.curves.as_ref().map_or(0, |c| c.points * keep);
    let planned = 1 + morris.runs() + later;
    let run_s = |steps: f64| steps * STEP_S / REFERENCE_CORES + OTHER_S;
    let hours = (run_s(base_steps) + morris_steps.iter().map(|&x| run_s(x)).sum::<f64>() + later as f64 * run_s(most)) / 3600.0;
    println!(
        "{}: {} factors, Morris {} trajectories ({} runs), {} runs at most in all; at most {hours:.2} h on {REFERENCE_CORES} cores, none cached (the base {base_steps:.3e} steps, the most {most:.3e}, at {} us per step and thread, and {OTHER_S} s of the other stages a run)",
        a.study.display(),
        factors.len(),
        study.morris.trajectories,
        morris.runs(),
        planned,
        STEP_S * 1e6
    );
    if hours > study.max_hours {
        return Err(usage(format!(
            "{}: the design's estimated cost, {hours:.2} h ({planned} runs), exceeds max_hours = {} (fewer trajectories or samples, a smaller [design] in the base, or a larger max_hours)",
            a.study.display(),
            study.max_hours
        )));
    }
    if a.check {
        for f in &study.factors {
            println!("  {:<28} [{}, {}] {:?}: {}", f.factor.name, f.describe(f.factor.lo), f.describe(f.factor.hi), f.factor.scale, f.source);
        }
        return Ok(0);
    }
    let t0 = std::time::Instant::now();
    let point = |design: &'static str, values: Vec<f64>| -> Run {
        let result = study.config(&values).and_then(|t| study.plan(&t)).and_then(|plan| evaluate::evaluate(&env.pipeline, &env.store, &plan));
        match &result {
            Ok((_, c)) => println!("{design:<7} {:>6.1} s  {}", c.seconds, describe(&study, &values)),
            Err(e) => println!("{design:<7} failed  {}: {e}", describe(&study, &values)),
        }
        Run { design, values, result }
    };
    let base = point("base", vec![f64::NAN; factors.len()]);
    let Some(base_metrics) = base.metrics() else {
        return Err(anyhow::anyhow!("the base configuration did not run: {}", base.result.err().unwrap_or_default()));
    };
    let deps: Vec<Departure> = analysis::departures(&base_metrics);
    let morris_runs: Vec<Run> = morris.values().into_iter().map(|v| point("morris", v)).collect();
    let boot = Bootstrap { resamples: study.morris.resamples, level: study.morris.level, seed: study.seed };
    let screening = analysis::screen(&morris, &morris_runs.iter().map(Run::metrics).collect::<Vec<_>>(), &deps, &base_metrics, &boot)
        .map_err(anyhow::Error::msg)?;
    let kept = study.sobol.as_ref().map_or_else(Vec::new, |s| screening.kept(factors.len(), s.keep));
    // Sobol' on the kept factors, the others at the base.
    let mut sobol = None;
    let mut sobol_runs = Vec::new();
    if let (Some(s), false) = (&study.sobol, kept.is_empty()) {
        let sub: Vec<Factor> = kept.iter().map(|&i| factors[i].clone()).collect();
        let design = crate::gsa::saltelli_design(&sub, s.samples, study.seed).map_err(|e| usage(format!("[sobol]: {e}")))?;
        for v in design.values() {
            let mut all = vec![f64::NAN; factors.len()];
            kept.iter().zip(&v).for_each(|(&i, x)| all[i] = *x);
            sobol_runs.push(point("sobol", all));
        }
        let out = analysis::sobol(&design, &sobol_runs.iter().map(Run::metrics).collect::<Vec<_>>(), &deps, &boot);
        sobol = Some((design, out));
    }
    // The response curves: each kept factor along its range, the others at the base.
    let mut curve_runs = Vec::new();
    if let Some(c) = &study.curves {
        for &i in &kept {
            for p in 0..c.points {
                let mut all = vec![f64::NAN; factors.len()];
                all[i] = factors[i].value(p as f64 / (c.points - 1) as f64);
                curve_runs.push(point("curve", all));
            }
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    let mut runs = vec![base];
    runs.extend(morris_runs);
    runs.extend(sobol_runs);
    runs.extend(curve_runs);
    println!("{} runs in {wall:.1} s", runs.len());
    let out = write::Outputs { stem: &stem, study: &study, runs: &runs, deps: &deps, screening: &screening, kept: &kept, sobol: sobol.as_ref() };
    let written = out.write(&env.cli.results_dir, &env.destinations().figures)?;
    for p in written {
        println!("wrote {}", p.display());
    }
    if let Some(p) = crate::site::write(&env.cli.results_dir, &env.destinations().figures)? {
        println!("wrote {}", p.display());
    }
    Ok(if runs.iter().all(|r| r.result.is_ok()) { 0 } else { 1 })
}

/// A design point in words: the factors away from the base.
fn describe(study: &Study, values: &[f64]) -> String {
    let v: Vec<String> =
        study.factors.iter().zip(values).filter(|(_, v)| !v.is_nan()).map(|(f, v)| format!("{} = {}", f.factor.name, f.describe(*v))).collect();
    if v.is_empty() {
        "the base".into()
    } else {
        v.join(", ")
    }
}

/// The RK4 steps of a plan's crossings (the configuration's own estimate, before the modes).
fn design_steps(p: &crate::plan::Plan) -> f64 {
    crate::plan::limits::design_steps(
        &p.design,
        &p.bridges,
        &p.road,
        p.vehicle.truck.model().length_m(),
        p.coupled.dt_s,
        p.coupled.free_vibration_periods,
    )
}
