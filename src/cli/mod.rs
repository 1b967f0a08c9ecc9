//! The command line. Arguments are parsed and the configuration validated into a [`Plan`]
//! before anything runs or is written; errors map to exit codes here and nowhere else:
//! 0 success, 1 a stage failed (or `--dry-run` found work), 2 bad
//! arguments or configuration.

mod bench;
pub mod case;
mod diff;
mod env;
mod exit;
mod explain;
mod export_mesh;
mod gc;
mod pages;
mod rate;
mod road;
mod run;
mod show;
mod simulate;
mod slurm;
mod status;
mod study;
mod sweep;
mod tails;
mod verify;

use std::path::PathBuf;

use clap::{Parser, Subcommand};

pub use exit::{load_plan, usage, Exit};

#[derive(Debug, Parser)]
#[command(name = "repro", version, about = "Regenerates Deng & Cai (2010) from one configuration file")]
pub struct Cli {
    /// The parameter set.
    #[arg(long, global = true, default_value = "pipeline.toml")]
    pub config: PathBuf,
    /// The content-addressed cache.
    #[arg(long, global = true, default_value = "cache")]
    pub cache_dir: PathBuf,
    /// Where Parquet results and manifest.json go.
    #[arg(long, global = true, default_value = "results")]
    pub results_dir: PathBuf,
    /// Where PNG figures go [default: `figures` beside `results`, inside any other results directory].
    #[arg(long, global = true)]
    pub figures_dir: Option<PathBuf>,
    /// Worker threads [default: all cores]. Results do not depend on it.
    #[arg(long, global = true)]
    pub jobs: Option<usize>,
    #[command(subcommand)]
    pub command: Command,
    /// Whether `--config` was given (not its default): `repro road` without one, in a folder
    /// without pipeline.toml, uses the built-in paper configuration.
    #[arg(skip)]
    pub config_given: bool,
}

/// The subcommands; each is a module of its own with its `Args` and its `run`.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run stages (default: all) and what they need upstream.
    Run(run::Args),
    /// Every stage: fresh, stale (with the reason) or missing.
    Status,
    /// Why a stage would rerun, field by field.
    #[command(alias = "why")]
    Explain(explain::Args),
    /// Run two parameter sets (sharing the cache) and compare parameters, stages and results.
    Diff(diff::Args),
    /// Time the expensive stages (no cache): `modes` or `coupled`.
    Bench(bench::Args),
    /// Compare the run with the paper's published numbers (runs what is needed first).
    Verify,
    /// Run a base configuration and one-at-a-time variants (SWEEP.toml) on one cache: the
    /// paper's headline numbers per variant (results/sensitivity.parquet, figures/sensitivity.png).
    Sweep(sweep::Args),
    /// A global sensitivity study of the departures from the paper (STUDY.toml: factors with
    /// their ranges): Morris screening, Sobol' indices and response curves on one cache
    /// (results/GSA.md, results/gsa_runs.parquet, results/gsa_indices.parquet).
    Study(study::Args),
    /// What makes the tails of the impact factors: every main-bridge crossing rerun with its
    /// history, its IM split into the truck's part and the bridge's (results/TAILS.md,
    /// results/tails.parquet, figures/tails.png).
    Tails,
    /// Run and show one crossing described by a small TOML (see examples/).
    Simulate(simulate::Args),
    /// A measured road profile: IRI, PSD fit, ISO class, RSI and the proposed IM (Eq. 11); writes road.png.
    Road(road::Args),
    /// The LRFR load rating of a bridge's governing girder on a road given as a class or a
    /// measured profile, with the impact factor three ways (0.33, Eq. 10, Eq. 11). One JSON line.
    Rate(rate::Args),
    /// Write a bridge's finite-element model for another FE code (CalculiX), with a frequency step.
    ExportMesh(export_mesh::Args),
    /// Write (and with --submit, submit) Slurm jobs: prepare, an array of shards, assembly.
    Slurm(slurm::SlurmArgs),
    /// Remove cache entries that the given configurations (default: --config) do not reach.
    Gc(gc::Args),
}

/// Parses arguments, runs, and returns the process exit code.
pub fn main() -> i32 {
    use clap::{CommandFactory, FromArgMatches};
    let parsed = Cli::command().try_get_matches().and_then(|m| {
        let given = m.value_source("config") == Some(clap::parser::ValueSource::CommandLine);
        Cli::from_arg_matches(&m).map(|c| Cli { config_given: given, ..c })
    });
    let cli = match parsed {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    match run(&cli) {
        Ok(code) => code,
        Err(e) => {
            // The chain of causes, without the exit code it carries (that is the status).
            let why: Vec<String> = e.chain().filter(|c| c.downcast_ref::<Exit>().is_none()).map(|c| c.to_string()).collect();
            eprintln!("error: {}", why.join(": "));
            e.downcast_ref::<Exit>().map_or(1, |x| x.0)
        }
    }
}

/// Sets the worker threads and dispatches to the subcommand's module.
fn run(cli: &Cli) -> anyhow::Result<i32> {
    if let Some(j) = cli.jobs {
        // More threads than a few per core only cost memory and start-up (each has its stack).
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let most = 4 * cores;
        if j == 0 || j > most {
            eprintln!("error: --jobs {j}: must be in [1, {most}] (4 threads for each of this machine's {cores} cores; results do not depend on it)");
            return Ok(2);
        }
        rayon::ThreadPoolBuilder::new().num_threads(j).build_global()?;
    }
    let env = env::Env::new(cli);
    match &cli.command {
        Command::Run(a) => run::run(&env, a),
        Command::Status => status::run(&env),
        Command::Explain(a) => explain::run(&env, a),
        Command::Diff(a) => diff::run(&env, a),
        Command::Bench(a) => bench::run(&env, a),
        Command::Verify => verify::run(&env),
        Command::Sweep(a) => sweep::run(&env, a),
        Command::Study(a) => study::run(&env, a),
        Command::Tails => tails::run(&env),
        Command::Simulate(a) => simulate::run(&env, a),
        Command::Road(a) => road::run(&env, a),
        Command::Rate(a) => rate::run(&env, a),
        Command::ExportMesh(a) => export_mesh::run(&env, a),
        Command::Slurm(a) => slurm::run(&env, a),
        Command::Gc(a) => gc::run(&env, a),
    }
}
