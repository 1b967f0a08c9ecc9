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
mod cost;
mod counts;
mod evaluate;
mod file;
mod nearest;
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
    /// Run only one phase's share of the points into the cache, as one task of a job array
    /// (`repro slurm --study`): `morris` (task K: the trajectories t with t mod N = K - 1, and the
    /// base for K = 1) or `later` (every Morris point, from the cache, then the Sobol' and curve
    /// points of index i with i mod N = K - 1). Writes no output; `repro study FILE` then
    /// assembles from the cache and runs the search nearest the paper.
    #[arg(long, requires = "task", value_enum)]
    phase: Option<Phase>,
    /// This task, K/N (with --phase).
    #[arg(long, requires = "phase")]
    task: Option<crate::engine::Shard>,
}

/// The phases of a study run as job arrays.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Phase {
    Morris,
    Later,
}

/// The error of a point another task runs (never written: a task writes no output).
const ELSEWHERE: &str = "run by another task";

/// Checks a study file as `repro study FILE --check` does, with every refusal (exit 2) and the
/// cost printed (for `repro slurm --study`, before any script is written).
pub fn check(env: &super::env::Env, path: &std::path::Path) -> anyhow::Result<i32> {
    run(env, &Args { study: path.to_path_buf(), check: true, phase: None, task: None })
}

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
    // The cost before any run, on the project's 2-core reference machine whatever this one is
    // (so a study file is accepted or refused the same everywhere), as if nothing were cached:
    // each Morris point the stages no earlier point computed (`cost`), and each later point,
    // whose factors screening picks, all its stages at the costliest Morris point's price.
    let plan_of = |values: &[f64]| study.config(values).ok().and_then(|t| study.plan(&t).ok());
    let base_plan = study.plan(&study.config(&vec![f64::NAN; factors.len()]).map_err(usage)?).map_err(usage)?;
    let mut ledger = cost::Ledger::new(&env.pipeline);
    let base_s = ledger.add(&base_plan).0;
    let (mut trajectory_s, mut full) = (Vec::new(), Vec::new());
    let per = factors.len() + 1;
    for (i, v) in morris.values().iter().enumerate() {
        if i % per == 0 {
            trajectory_s.push(0.0);
        }
        let Some(p) = plan_of(v) else { continue };
        if let Some(t) = trajectory_s.last_mut() {
            *t += ledger.add(&p).0;
        }
        full.push(cost::Ledger::new(&env.pipeline).add(&p).0);
    }
    // A later point's price, whichever factors screening keeps: the costliest point's.
    let most = full.iter().copied().fold(base_s, f64::max);
    let spread = study.sobol.as_ref().map_or(0, |s| s.samples * (keep + 2)) + study.curves.as_ref().map_or(0, |c| c.points * keep);
    // The search nearest the paper runs its points one after another, in the assembly.
    let serial = study.nearest.as_ref().map_or(0, |n| n.evaluations + 1);
    let later = spread + serial;
    let planned = 1 + morris.runs() + later;
    // On N nodes as `repro slurm --study` runs the design: trajectory t on task t mod N, the
    // Sobol' and curve points likewise, then the search alone.
    let on = |nodes: usize| {
        (base_s + cost::round_robin(&trajectory_s, nodes) + cost::round_robin(&vec![most; spread], nodes) + serial as f64 * most) / 3600.0
    };
    let hours = on(1);
    println!(
        "{}: {} factors, Morris {} trajectories ({} runs), {} runs at most in all. Estimated by the cost model on the {}-core reference machine, from an empty cache: the base {base_s:.0} s, the Morris trajectories {:.2} h ({:.0}-{:.0} s each), the later runs (Sobol', curves, the search nearest the paper and its full run) up to {:.2} h ({later} at the costliest point's {most:.0} s); in all up to {hours:.2} h on one such machine, {:.2} h on 2, {:.2} h on 4, {:.2} h on 8 (as `repro slurm --study` runs it: trajectories and the Sobol' and curve points over the tasks, then the search alone)",
        a.study.display(),
        factors.len(),
        study.morris.trajectories,
        morris.runs(),
        planned,
        cost::REFERENCE_CORES,
        trajectory_s.iter().sum::<f64>() / 3600.0,
        trajectory_s.iter().copied().fold(f64::INFINITY, f64::min).min(trajectory_s.iter().copied().fold(0.0, f64::max)),
        trajectory_s.iter().copied().fold(0.0, f64::max),
        later as f64 * most / 3600.0,
        on(2),
        on(4),
        on(8),
    );
    let each: Vec<String> = trajectory_s.iter().map(|t| format!("{t:.1}")).collect();
    println!("  the Morris trajectories' estimates, s: {}", each.join(", "));
    let typical = full.iter().sum::<f64>() / full.len().max(1) as f64;
    println!(
        "  the later runs at a Morris point's mean price ({typical:.0} s, all its stages): {:.2} h, in all {:.2} h on one machine",
        later as f64 * typical / 3600.0,
        (base_s + trajectory_s.iter().sum::<f64>() + later as f64 * typical) / 3600.0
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
    // Each point's estimate beside its measured time, as the cost model would have it here.
    let live = std::cell::RefCell::new(cost::Ledger::new(&env.pipeline));
    // This task's share of the points (every point without --phase).
    let share = a.phase.zip(a.task);
    let (morris_ix, later_ix) = (std::cell::Cell::new(0usize), std::cell::Cell::new(0usize));
    let mine = |design: &str| -> bool {
        let next = |c: &std::cell::Cell<usize>| {
            let i = c.get();
            c.set(i + 1);
            i
        };
        match (share, design) {
            (None, _) => true,
            (Some((Phase::Morris, t)), "base") => t.k() == 1,
            (Some((Phase::Morris, t)), "morris") => (next(&morris_ix) / (factors.len() + 1)) % t.n() == t.k() - 1,
            (Some((Phase::Later, _)), "base" | "morris") => true,
            (Some((Phase::Later, t)), "sobol" | "curve") => next(&later_ix) % t.n() == t.k() - 1,
            _ => false,
        }
    };
    let point = |design: &'static str, values: Vec<f64>| -> Run {
        if !mine(design) {
            return Run { design, values, result: Err(ELSEWHERE.into()) };
        }
        let plan = study.config(&values).and_then(|t| study.plan(&t));
        let est = plan.as_ref().map_or(0.0, |p| live.borrow_mut().add(p).0);
        let result = plan.and_then(|plan| evaluate::evaluate(&env.pipeline, &env.store, &plan));
        match &result {
            Ok((_, c)) => println!("{design:<7} {:>6.1} s (estimated {est:.0} s)  {}", c.seconds, describe(&study, &values)),
            Err(e) => println!("{design:<7} failed  {}: {e}", describe(&study, &values)),
        }
        Run { design, values, result }
    };
    let base = point("base", vec![f64::NAN; factors.len()]);
    // A task's phase ends in the cache: it reports its own points and writes nothing.
    let task_done = |t: crate::engine::Shard, phase: &str, runs: &[&Run]| -> i32 {
        let own: Vec<&&Run> = runs.iter().filter(|r| r.result.as_ref().err().is_none_or(|e| e != ELSEWHERE)).collect();
        let failed = own.iter().filter(|r| r.result.is_err()).count();
        // A point that fails is recorded by the assembly, which runs it again and goes on: the
        // task succeeds, so that the arrays chained after it (afterok) run.
        println!(
            "task {}/{} of the {phase} phase: {} points run into the cache, {failed} failed (the assembly records them)",
            t.k(),
            t.n(),
            own.len()
        );
        0
    };
    if let Some((Phase::Morris, t)) = share {
        let runs: Vec<Run> = morris.values().into_iter().map(|v| point("morris", v)).collect();
        return Ok(task_done(t, "morris", &std::iter::once(&base).chain(&runs).collect::<Vec<_>>()));
    }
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
    if let Some((Phase::Later, t)) = share {
        return Ok(task_done(t, "later", &sobol_runs.iter().chain(&curve_runs).collect::<Vec<_>>()));
    }
    let mut runs = vec![base];
    runs.extend(morris_runs);
    runs.extend(sobol_runs);
    runs.extend(curve_runs);
    // The configuration nearest the paper, over the kept factors.
    // (Without [sobol], the factors screening keeps at most 8 of.)
    let pool = if kept.is_empty() { screening.kept(factors.len(), 8) } else { kept.clone() };
    let nearest = match &study.nearest {
        Some(n) if !pool.is_empty() => {
            let found = nearest::search(&study, &pool, &runs, &base_metrics, &deps, n.evaluations, &|v| point("nearest", v));
            let evaluated = found.len();
            runs.extend(found);
            nearest::optimum(&study, n, &pool, &runs, &base_metrics, &deps, evaluated)
        }
        _ => None,
    };
    let wall = t0.elapsed().as_secs_f64();
    println!("{} runs in {wall:.1} s", runs.len());
    let out = write::Outputs {
        stem: &stem,
        study: &study,
        runs: &runs,
        deps: &deps,
        screening: &screening,
        kept: &kept,
        sobol: sobol.as_ref(),
        nearest: nearest.as_ref(),
        base: &base_metrics,
    };
    let written = out.write(&env.cli.results_dir, &env.destinations().figures)?;
    for p in written {
        println!("wrote {}", p.display());
    }
    let mut code = if runs.iter().all(|r| r.result.is_ok()) { 0 } else { 1 };
    if let Some(n) = &nearest {
        code = code.max(nearest::publish(env, n)?);
    }
    if let Some(p) = crate::site::write(&env.cli.results_dir, &env.destinations().figures)? {
        println!("wrote {}", p.display());
    }
    Ok(code)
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
