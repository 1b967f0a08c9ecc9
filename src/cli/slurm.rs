//! `repro slurm`: the study as a Slurm job array over one shared cache.
//!
//! Three batch scripts, written to `--out` (default `slurm/`) with every path absolute:
//! - `prepare.sh`: `repro run modes profiles`, the stages upstream of the crossings, once (else
//!   every task would compute them, and on nodes of different CPU types possibly not to the
//!   same bits, so that tasks would key their crossings differently);
//! - `shards.sh`, a job array with indices 1..=N, submitted with `--dependency=afterok:<prepare>`:
//!   task K runs `repro run all --shard K/N --jobs $SLURM_CPUS_PER_TASK`, which finds the modes
//!   and profiles cached and computes shard K of the crossings into the cache;
//! - `assemble.sh`, submitted with `--dependency=afterok:<array job>`: `repro run all` (every
//!   crossing is cached by then, so it only assembles) and `repro verify`.
//!
//! Without `--submit` the scripts are written and printed with the `sbatch` command lines that
//! would submit them; with `--submit` `sbatch --parsable` is called and the job ids printed.
//! `--tasks 2,4` submits only those array tasks (and a new assembly job after them, no prepare
//! job): the way to rerun a task that failed or was cancelled.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::Context;
use clap::Args;

use super::exit::{load_plan, usage};

/// `repro slurm`.
pub fn run(env: &super::env::Env, a: &SlurmArgs) -> anyhow::Result<i32> {
    if let Some(study) = &a.study {
        // Every refusal of `repro study` here, not on the cluster.
        super::study::check(env, study)?;
    }
    let d = env.destinations();
    let cli = env.cli;
    slurm(&Paths { config: &cli.config, cache_dir: &cli.cache_dir, results_dir: &d.results, figures_dir: &d.figures }, a)
}

/// Where the study lives: the paths a job script names (made absolute).
pub struct Paths<'a> {
    pub config: &'a Path,
    pub cache_dir: &'a Path,
    pub results_dir: &'a Path,
    pub figures_dir: &'a Path,
}

#[derive(Debug, Args)]
pub struct SlurmArgs {
    /// Array tasks, one shard of the crossings each.
    #[arg(long, default_value_t = 4)]
    shards: usize,
    /// The Slurm partition (default: the cluster's default partition).
    #[arg(long)]
    partition: Option<String>,
    /// Time limit of each job, [D-]HH:MM:SS.
    #[arg(long, default_value = "01:00:00")]
    time: String,
    /// CPUs of each task; each shard runs that many threads (--jobs).
    #[arg(long, default_value_t = 1)]
    cpus_per_task: usize,
    /// Submit only these array tasks (a Slurm index list within 1..=N, e.g. `2` or `1,3-4`),
    /// with a new assembly job after them: to rerun a failed or cancelled task.
    #[arg(long)]
    tasks: Option<String>,
    /// Where the scripts and the jobs' logs go.
    #[arg(long, default_value = "slurm")]
    out: PathBuf,
    /// Call sbatch and print the job ids (otherwise print what sbatch would get).
    #[arg(long)]
    submit: bool,
    /// A study file (`repro study`): write its design points as two arrays of --shards tasks
    /// (the Morris phase, then the Sobol' and curve phase) and an assembly job, instead of the
    /// configuration's crossings.
    #[arg(long)]
    study: Option<PathBuf>,
}

pub fn slurm(cli: &Paths, a: &SlurmArgs) -> anyhow::Result<i32> {
    if a.shards == 0 {
        return Err(usage("--shards 0: the number of shards must be at least 1".into()));
    }
    if a.cpus_per_task == 0 {
        return Err(usage("--cpus-per-task 0: must be at least 1".into()));
    }
    check_time(&a.time).map_err(usage)?;
    if let Some(p) = &a.partition {
        if p.is_empty() || !p.chars().all(|c| c.is_ascii_alphanumeric() || "-_.,".contains(c)) {
            return Err(usage(format!("--partition `{p}`: expected a partition name (letters, digits, - _ . ,)")));
        }
    }
    if let Some(t) = &a.tasks {
        check_tasks(t, a.shards).map_err(usage)?;
    }
    if let Some(study) = &a.study {
        return study_jobs(cli, a, study);
    }
    // A bad configuration is found here, not by N jobs on the cluster.
    let plan = load_plan(cli.config)?;
    let cases = crate::study::cells(&plan.design).len();

    let abs = |p: &Path| std::path::absolute(p).with_context(|| format!("cannot make {} absolute", p.display()));
    let config = abs(cli.config)?;
    let cache = abs(cli.cache_dir)?;
    let results = abs(cli.results_dir)?;
    let figures = abs(cli.figures_dir)?;
    let out = abs(&a.out)?;
    let workdir = std::env::current_dir()?;
    let exe = std::env::current_exe().context("cannot find the repro binary's own path")?;
    let common =
        format!("{} --config {} --cache-dir {} --results-dir {} --figures-dir {}", sh(&exe), sh(&config), sh(&cache), sh(&results), sh(&figures));
    let header = |name: &str, log: &str| header(a, name, &workdir, &out.join(log));
    let n = a.shards;
    let pipeline = crate::stages::pipeline();
    let upstream = pipeline.stage(stage_coupled::ID).map(|s| s.deps().join(" ")).unwrap_or_default();
    let prepare = format!(
        "{}# Written by `repro slurm`: the stages upstream of the crossings, once, before the array.\n\
         set -euo pipefail\n\
         exec {common} --jobs \"${{SLURM_CPUS_PER_TASK:-1}}\" run {upstream}\n",
        header("repro-prepare", "prepare-%j.out")
    );
    let shards = format!(
        "{}#SBATCH --array=1-{n}\n\
         # Written by `repro slurm`. Task K computes shard K of {n} of the crossings ({cases} in all)\n\
         # into the shared cache {}; the assembly job then only assembles.\n\
         set -euo pipefail\n\
         exec {common} --jobs \"${{SLURM_CPUS_PER_TASK:-1}}\" run all --shard \"${{SLURM_ARRAY_TASK_ID}}/{n}\"\n",
        header("repro-shards", "shard-%A_%a.out"),
        cache.display()
    );
    let assemble = format!(
        "{}# Written by `repro slurm`: runs after every shard succeeded (--dependency=afterok).\n\
         set -euo pipefail\n\
         {common} --jobs \"${{SLURM_CPUS_PER_TASK:-1}}\" run all\n\
         exec {common} --jobs \"${{SLURM_CPUS_PER_TASK:-1}}\" verify\n",
        header("repro-assemble", "assemble-%j.out")
    );
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    let (prepare_path, shards_path, assemble_path) = (out.join("prepare.sh"), out.join("shards.sh"), out.join("assemble.sh"));
    for (p, text) in [(&prepare_path, &prepare), (&shards_path, &shards), (&assemble_path, &assemble)] {
        std::fs::write(p, text).with_context(|| format!("cannot write {}", p.display()))?;
    }
    let array_arg: Vec<String> = a.tasks.iter().map(|t| format!("--array={t}")).collect();
    if !a.submit {
        println!("# {cases} crossings in {n} shards (about {} each); scripts in {}", cases.div_ceil(n), out.display());
        if a.tasks.is_none() {
            println!("# sbatch --parsable {}", prepare_path.display());
            print!("{prepare}");
        }
        let after = if a.tasks.is_none() { "--dependency=afterok:<the prepare job's id> " } else { "" };
        println!("# sbatch --parsable {after}{}{}", array_arg.iter().map(|s| format!("{s} ")).collect::<String>(), shards_path.display());
        print!("{shards}");
        println!("# sbatch --parsable --dependency=afterok:<the array's job id> {}", assemble_path.display());
        print!("{assemble}");
        return Ok(0);
    }
    let prep = match a.tasks {
        None => Some(sbatch(&[prepare_path.display().to_string()])?),
        Some(_) => None,
    };
    let after: Vec<String> = prep.iter().map(|p| format!("--dependency=afterok:{p}")).collect();
    let array = sbatch(&[after.as_slice(), array_arg.as_slice(), &[shards_path.display().to_string()]].concat())?;
    let assembly = sbatch(&[format!("--dependency=afterok:{array}"), assemble_path.display().to_string()])?;
    let tasks = a.tasks.clone().unwrap_or_else(|| format!("1-{n}"));
    if let Some(p) = &prep {
        println!("prepare_job={p} (run {upstream})");
    }
    println!("shards_job={array} (array tasks {tasks} of {n}, {cases} crossings; logs {})", out.display());
    println!("assembly_job={assembly} (after every task of job {array} succeeds: run all, verify)");
    Ok(0)
}

/// `repro slurm --study FILE`: `study-morris.sh` (array 1..=N: `repro study FILE --phase morris
/// --task K/N`), `study-later.sh` (array 1..=N after every Morris task: `--phase later`) and
/// `study-assemble.sh` (after every later task: `repro study FILE`, which finds every point
/// cached, runs the search nearest the paper, and writes the outputs). A stage two tasks both
/// compute is stored once, by the first to finish (the store's writes are atomic); on nodes of
/// one CPU type the two agree to the bit, and otherwise a later reader that misses the other's
/// downstream entries computes them again: never a wrong result, only more work. A task whose
/// points fail still succeeds, so the arrays after it run; the assembly records the failures.
fn study_jobs(cli: &Paths, a: &SlurmArgs, study: &Path) -> anyhow::Result<i32> {
    if a.tasks.is_some() {
        return Err(usage("--tasks: not with --study (rerun a phase's array; its finished points are cached)".into()));
    }
    let abs = |p: &Path| std::path::absolute(p).with_context(|| format!("cannot make {} absolute", p.display()));
    let (file, cache, results, figures, out) = (abs(study)?, abs(cli.cache_dir)?, abs(cli.results_dir)?, abs(cli.figures_dir)?, abs(&a.out)?);
    let workdir = std::env::current_dir()?;
    let exe = std::env::current_exe().context("cannot find the repro binary's own path")?;
    let common = format!(
        "{} --cache-dir {} --results-dir {} --figures-dir {} --jobs \"${{SLURM_CPUS_PER_TASK:-1}}\" study {}",
        sh(&exe),
        sh(&cache),
        sh(&results),
        sh(&figures),
        sh(&file)
    );
    let n = a.shards;
    let header = |name: &str, log: &str, array: bool| {
        header(a, name, &workdir, &out.join(log)) + &if array { format!("#SBATCH --array=1-{n}\n") } else { String::new() }
    };
    let phase = |p: &str| {
        format!(
            "{}# Written by `repro slurm --study`: task K of {n} runs its share of the {p} phase's points\n\
             # into the shared cache {}; the outputs come from the assembly job.\n\
             set -euo pipefail\n\
             exec {common} --phase {p} --task \"${{SLURM_ARRAY_TASK_ID}}/{n}\"\n",
            header(&format!("repro-study-{p}"), &format!("study-{p}-%A_%a.out"), true),
            cache.display()
        )
    };
    let (morris, later) = (phase("morris"), phase("later"));
    let assemble = format!(
        "{}# Written by `repro slurm --study`: after every task of the later phase succeeded.\n\
         set -euo pipefail\n\
         exec {common}\n",
        header("repro-study-assemble", "study-assemble-%j.out", false)
    );
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    let paths = [out.join("study-morris.sh"), out.join("study-later.sh"), out.join("study-assemble.sh")];
    for (p, text) in paths.iter().zip([&morris, &later, &assemble]) {
        std::fs::write(p, text).with_context(|| format!("cannot write {}", p.display()))?;
    }
    if !a.submit {
        println!("# the study {} in {n} tasks a phase; scripts in {}", file.display(), out.display());
        println!("# sbatch --parsable {}", paths[0].display());
        print!("{morris}");
        println!("# sbatch --parsable --dependency=afterok:<the Morris array's job id> {}", paths[1].display());
        print!("{later}");
        println!("# sbatch --parsable --dependency=afterok:<the later array's job id> {}", paths[2].display());
        print!("{assemble}");
        return Ok(0);
    }
    let m = sbatch(&[paths[0].display().to_string()])?;
    let l = sbatch(&[format!("--dependency=afterok:{m}"), paths[1].display().to_string()])?;
    let s = sbatch(&[format!("--dependency=afterok:{l}"), paths[2].display().to_string()])?;
    println!("morris_job={m} (array tasks 1-{n}; logs {})", out.display());
    println!("later_job={l} (array tasks 1-{n}, after every Morris task succeeds)");
    println!("assembly_job={s} (after every later task succeeds: repro study {})", file.display());
    Ok(0)
}

/// A batch script's `#SBATCH` header: the job's name, CPUs, time limit, partition, working
/// folder and log.
fn header(a: &SlurmArgs, name: &str, workdir: &Path, log: &Path) -> String {
    let mut h = format!("#!/bin/bash\n#SBATCH --job-name={name}\n#SBATCH --cpus-per-task={}\n#SBATCH --time={}\n", a.cpus_per_task, a.time);
    if let Some(p) = &a.partition {
        h += &format!("#SBATCH --partition={p}\n");
    }
    h + &format!("#SBATCH --chdir={}\n#SBATCH --output={}\n", workdir.display(), log.display())
}

/// `sbatch --parsable ARGS`; the job id it prints (`id` or `id;cluster`).
fn sbatch(args: &[String]) -> anyhow::Result<String> {
    let o = Command::new("sbatch").arg("--parsable").args(args).output().context("cannot run sbatch (is Slurm installed and on PATH?)")?;
    if !o.status.success() {
        anyhow::bail!("sbatch {} failed ({}): {}", args.join(" "), o.status, String::from_utf8_lossy(&o.stderr).trim());
    }
    let text = String::from_utf8_lossy(&o.stdout);
    let id = text.trim().split(';').next().unwrap_or("").to_string();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        anyhow::bail!("sbatch {} printed `{}`, not a job id", args.join(" "), text.trim());
    }
    Ok(id)
}

/// A path as one shell word.
fn sh(p: &Path) -> String {
    format!("'{}'", p.display().to_string().replace('\'', r"'\''"))
}

/// `[D-]HH:MM:SS`.
fn check_time(t: &str) -> Result<(), String> {
    let bad = || format!("--time `{t}`: expected [D-]HH:MM:SS, e.g. 01:30:00 or 2-00:00:00");
    let hms = match t.split_once('-') {
        Some((d, rest)) if !d.is_empty() && d.chars().all(|c| c.is_ascii_digit()) => rest,
        Some(_) => return Err(bad()),
        None => t,
    };
    let parts: Vec<&str> = hms.split(':').collect();
    let ok = parts.len() == 3
        && parts.iter().all(|p| !p.is_empty() && p.len() <= 2 && p.chars().all(|c| c.is_ascii_digit()))
        && parts[1].parse::<u32>().is_ok_and(|m| m < 60)
        && parts[2].parse::<u32>().is_ok_and(|s| s < 60);
    if ok && t != "00:00:00" {
        Ok(())
    } else {
        Err(bad())
    }
}

/// A Slurm array index list (`2`, `1,3-4`) within 1..=n.
fn check_tasks(t: &str, n: usize) -> Result<(), String> {
    let bad = |why: &str| format!("--tasks `{t}`: {why}; expected indices or ranges within 1..={n}, e.g. 2 or 1,3-4");
    for part in t.split(',') {
        let (lo, hi) = part.split_once('-').unwrap_or((part, part));
        let (lo, hi): (usize, usize) = match (lo.parse(), hi.parse()) {
            (Ok(l), Ok(h)) => (l, h),
            _ => return Err(bad(&format!("`{part}` is not an index or a range"))),
        };
        if lo < 1 || hi > n || lo > hi {
            return Err(bad(&format!("`{part}` is outside 1..={n}")));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_and_task_lists_are_validated() {
        for ok in ["01:00:00", "00:05:00", "2-00:00:00", "99:59:59"] {
            assert!(check_time(ok).is_ok(), "{ok}");
        }
        for bad in ["1:00", "60", "01:60:00", "00:00:00", "a-01:00:00", "-01:00:00", "01:00:00:00", ""] {
            assert!(check_time(bad).unwrap_err().contains(bad), "{bad}");
        }
        assert!(check_tasks("2", 4).is_ok());
        assert!(check_tasks("1,3-4", 4).is_ok());
        for bad in ["0", "5", "3-2", "x", "1,", "2-5"] {
            assert!(check_tasks(bad, 4).is_err(), "{bad}");
        }
    }

    #[test]
    fn paths_are_one_shell_word() {
        assert_eq!(sh(Path::new("/a b/c'd")), r"'/a b/c'\''d'");
    }
}
