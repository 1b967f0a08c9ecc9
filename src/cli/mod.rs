//! The command line. Arguments are parsed and the configuration validated into a [`Plan`]
//! before anything runs or is written; errors map to exit codes here and nowhere else:
//! 0 success, 1 a stage failed (or `--dry-run` found work), 2 bad
//! arguments or configuration.

mod bench;
pub mod case;
mod diff;
mod exit;
mod gc;
mod rate;
mod road;
mod show;
mod simulate;
mod slurm;
mod sweep;
mod tails;
mod verify;

use std::path::PathBuf;

use clap::{Parser, Subcommand};

use crate::engine::publish::Destinations;
use crate::engine::{Mode, Report, Store, Walk};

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
    /// Where PNG figures go [default: `figures` beside the results directory].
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

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run stages (default: all) and what they need upstream.
    Run {
        /// Stage ids, or `all`.
        #[arg(default_value = "all")]
        stages: Vec<String>,
        /// Print what would run and why; exit 0 if nothing would, 1 otherwise.
        #[arg(long)]
        dry_run: bool,
        /// Compute only shard K of N of the case-level work into the cache, then stop (no
        /// downstream stages, nothing published); a later run without --shard assembles.
        #[arg(long, value_name = "K/N", conflicts_with = "dry_run")]
        shard: Option<crate::engine::Shard>,
    },
    /// Every stage: fresh, stale (with the reason) or missing.
    Status,
    /// Why a stage would rerun, field by field.
    #[command(alias = "why")]
    Explain { stage: String },
    /// Run two parameter sets (sharing the cache) and compare parameters, stages and results.
    Diff {
        a: PathBuf,
        b: PathBuf,
        /// Differing rows printed per table at most.
        #[arg(long, default_value_t = 20)]
        max_rows: usize,
    },
    /// Time the expensive stages (no cache): `modes` or `coupled`.
    Bench {
        /// What to time.
        #[arg(value_parser = ["modes", "coupled"])]
        what: String,
        /// Repeats per measurement (the median is reported).
        #[arg(long, default_value_t = 5)]
        repeat: usize,
        /// `coupled`: crossings integrated together, at most (the coupled stage's batch is the
        /// default; 1 times them one by one). The sample is the same whatever the value.
        #[arg(long, default_value_t = crate::stage_coupled::LANES as u64, value_parser = clap::value_parser!(u64).range(1..=10_000))]
        lanes: u64,
    },
    /// Compare the run with the paper's published numbers (runs what is needed first).
    Verify,
    /// Run a base configuration and one-at-a-time variants (SWEEP.toml) on one cache: the
    /// paper's headline numbers per variant (results/sensitivity.parquet, figures/sensitivity.png).
    Sweep {
        sweep: PathBuf,
        /// Only check that every variant's configuration is valid (runs nothing).
        #[arg(long)]
        check: bool,
    },
    /// What makes the tails of the impact factors: every main-bridge crossing rerun with its
    /// history, its IM split into the truck's part and the bridge's (results/TAILS.md,
    /// results/tails.parquet, figures/tails.png).
    Tails,
    /// Run and show one crossing described by a small TOML (see examples/).
    Simulate {
        case: PathBuf,
        /// Where history.parquet and deflection.png go.
        #[arg(long, default_value = "simulate")]
        out: PathBuf,
    },
    /// A measured road profile: IRI, PSD fit, ISO class, RSI and the proposed IM (Eq. 11); writes road.png.
    Road {
        profile: PathBuf,
        /// Span of the bridge for the proposed IM of Eq. (11), m.
        #[arg(long)]
        span_m: Option<f64>,
        /// File format [default: erd for a .erd name, csv otherwise].
        #[arg(long, value_parser = ["csv", "erd"])]
        format: Option<String>,
        /// Which wheel track (column) to analyse, from 1.
        #[arg(long, default_value_t = 1)]
        track: usize,
        /// IRI segment length, m.
        #[arg(long, default_value_t = 100.0)]
        segment_m: f64,
        /// Welch segment length, m.
        #[arg(long, default_value_t = 100.0)]
        welch_m: f64,
        /// Lower end of the PSD fit band, cycle/m.
        #[arg(long, default_value_t = 0.05)]
        band_lo: f64,
        /// Upper end of the PSD fit band, cycle/m.
        #[arg(long, default_value_t = 2.0)]
        band_hi: f64,
        /// Where road.png goes.
        #[arg(long, default_value = ".")]
        out: PathBuf,
    },
    /// The LRFR load rating of a bridge's governing girder on a road given as a class or a
    /// measured profile, with the impact factor three ways (0.33, Eq. 10, Eq. 11). One JSON line.
    Rate {
        #[arg(long)]
        bridge: u32,
        /// The road's class (a class of confidence.rsi).
        #[arg(long, conflicts_with = "profile", required_unless_present = "profile")]
        class: Option<String>,
        /// A measured profile (CSV or ERD), classed as `repro road` classes it.
        #[arg(long)]
        profile: Option<PathBuf>,
        /// One load case [default: every load case of the design].
        #[arg(long)]
        load_case: Option<u8>,
        /// How the live load is shared out to the girders.
        #[arg(long, value_parser = ["finite-element", "aashto"], default_value = "finite-element")]
        share: String,
    },
    /// Write a bridge's finite-element model for another FE code (CalculiX), with a frequency step.
    ExportMesh {
        #[arg(long)]
        bridge: u32,
        #[arg(long, value_parser = ["calculix"], default_value = "calculix")]
        format: String,
        /// Eigenvalues the frequency step asks for.
        #[arg(long, default_value_t = 20)]
        modes: usize,
        out: PathBuf,
    },
    /// Write (and with --submit, submit) Slurm jobs: prepare, an array of shards, assembly.
    Slurm(slurm::SlurmArgs),
    /// Remove cache entries that the given configurations (default: --config) do not reach.
    Gc {
        configs: Vec<PathBuf>,
        #[arg(long)]
        dry_run: bool,
    },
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
    let pipeline = crate::stages::pipeline();
    let store = Store::new(&cli.cache_dir);
    let progress = std::io::IsTerminal::is_terminal(&std::io::stderr());
    match &cli.command {
        Command::Run { stages, shard: Some(shard), .. } => {
            let plan = load_plan(&cli.config)?;
            let walk = Walk { pipeline: &pipeline, plan: &plan, store: &store, progress };
            let reports = walk.walk_each(stages, Mode::Shard(*shard), &mut show::stage).map_err(usage)?;
            show::errors(&reports);
            Ok(if reports.iter().any(|r| r.state.is_error()) { 1 } else { 0 })
        }
        Command::Run { stages, dry_run, shard: None } => {
            let plan = load_plan(&cli.config)?;
            let walk = Walk { pipeline: &pipeline, plan: &plan, store: &store, progress };
            if *dry_run {
                let reports = walk.walk(stages, Mode::Inspect).map_err(usage)?;
                show::status(&reports);
                return Ok(if reports.iter().all(|r| r.state.is_fresh()) { 0 } else { 1 });
            }
            sweep(cli, &store);
            let reports = walk.walk_each(stages, Mode::Execute, &mut show::stage).map_err(usage)?;
            let ok = reports.iter().all(|r| r.state.is_fresh() || matches!(r.state, crate::engine::State::Computed { .. }));
            if ok {
                publish(cli, &reports)?;
            }
            show::errors(&reports);
            if !ok {
                eprintln!("error: nothing was published (a run publishes only when every stage completes)");
            }
            Ok(if ok { 0 } else { 1 })
        }
        Command::Status => {
            let plan = load_plan(&cli.config)?;
            let walk = Walk { pipeline: &pipeline, plan: &plan, store: &store, progress };
            show::status(&walk.walk(&["all".into()], Mode::Census).map_err(usage)?);
            Ok(if mixed(cli) { 1 } else { 0 })
        }
        Command::Explain { stage } => {
            let plan = load_plan(&cli.config)?;
            let walk = Walk { pipeline: &pipeline, plan: &plan, store: &store, progress };
            let reports = walk.walk(std::slice::from_ref(stage), Mode::Inspect).map_err(usage)?;
            let code = pipeline.stage(stage).and_then(|s| s.code().ok());
            show::explain(stage, &reports, &store, code.as_ref());
            Ok(0)
        }
        Command::Diff { a, b, max_rows } => {
            // diff compares runs through the cache; a torn results directory is only reported.
            mixed(cli);
            sweep(cli, &store);
            diff::diff(&pipeline, &store, a, b, *max_rows, progress)
        }
        Command::Bench { what, repeat, lanes } => {
            let plan = load_plan(&cli.config)?;
            match what.as_str() {
                "modes" => bench::modes_bench(&plan, (*repeat).max(1))?,
                "coupled" => bench::coupled_bench(&plan, (*repeat).max(1), *lanes as usize)?,
                other => unreachable!("clap admits only the listed benches, not {other}"),
            }
            Ok(0)
        }
        Command::Verify => {
            let plan = load_plan(&cli.config)?;
            let walk = Walk { pipeline: &pipeline, plan: &plan, store: &store, progress };
            sweep(cli, &store);
            let reports = walk.walk(&["report".into()], Mode::Execute).map_err(usage)?;
            if let Some(bad) = reports.iter().find(|r| r.state.is_error() || matches!(r.state, crate::engine::State::Waiting { .. })) {
                show::run(&reports);
                anyhow::bail!("stage {} did not complete; nothing to verify (and nothing published)", bad.stage);
            }
            publish(cli, &reports)?;
            if mixed(cli) {
                anyhow::bail!("the published files are not the set manifest.json records");
            }
            let art = reports.iter().flat_map(|r| r.outputs.iter()).find(|a| a.record.name == "verification").expect("the report stage writes it");
            verify::print(&crate::engine::Table::from_parquet(&art.bytes)?)
        }
        Command::Sweep { sweep, check } => sweep::sweep(&pipeline, &store, sweep, &cli.results_dir, &destinations(cli).figures, progress, *check),
        Command::Tails => {
            let plan = load_plan(&cli.config)?;
            tails::tails(&pipeline, &store, &plan, &cli.results_dir, &destinations(cli).figures, progress)
        }
        Command::Simulate { case, out } => simulate::simulate(&cli.config, &store, case, out),
        Command::Road { profile, span_m, format, track, segment_m, welch_m, band_lo, band_hi, out } => {
            // An engineer with one measured profile has no configuration: the paper's serves.
            let (plan, config) = if !cli.config_given && !cli.config.exists() {
                (road::built_in()?, "built-in defaults".to_string())
            } else {
                (load_plan(&cli.config)?, cli.config.display().to_string())
            };
            let format = format.as_deref().map(|f| if f == "erd" { crate::road::measured::Format::Erd } else { crate::road::measured::Format::Csv });
            road::road(
                &plan,
                &road::Args {
                    profile,
                    format,
                    span_m: *span_m,
                    track: *track,
                    segment_m: *segment_m,
                    welch_m: *welch_m,
                    band: (*band_lo, *band_hi),
                    out,
                    config,
                },
            )
        }
        Command::Rate { bridge, class, profile, load_case, share } => {
            let plan = load_plan(&cli.config)?;
            let share = if share == "aashto" { crate::rating::girder::Share::Aashto } else { crate::rating::girder::Share::FiniteElement };
            rate::rate_cmd(
                &plan,
                &cli.config,
                &store,
                &rate::Args { bridge: *bridge, class: class.as_deref(), profile: profile.as_deref(), load_case: *load_case, share },
            )
        }
        Command::ExportMesh { bridge, format, modes, out } => {
            let plan = load_plan(&cli.config)?;
            let Some(b) = plan.bridge(*bridge) else {
                let ids: Vec<String> = plan.bridges.iter().map(|b| b.id.to_string()).collect();
                return Err(usage(format!("--bridge {bridge}: no such bridge in {}; ids are {}", cli.config.display(), ids.join(", "))));
            };
            let spec = crate::bridge::plan::bridge_spec(b, &plan.modes);
            spec.check().map_err(|e| usage(format!("bridge {bridge}: {e}")))?;
            let deck = match format.as_str() {
                "calculix" => crate::bridge::calculix::input_deck(&spec, &spec.mesh(), &format!("repro bridge {bridge}"), *modes),
                other => unreachable!("clap admits only calculix, not {other}"),
            };
            std::fs::write(out, deck)?;
            println!(
                "wrote {} (bridge {bridge}, {} deck nodes; uncalibrated materials: compare with uncalibrated_freq_hz)",
                out.display(),
                spec.mesh().nodes()
            );
            Ok(0)
        }
        Command::Slurm(args) => {
            let d = destinations(cli);
            slurm::slurm(&slurm::Paths { config: &cli.config, cache_dir: &cli.cache_dir, results_dir: &d.results, figures_dir: &d.figures }, args)
        }
        Command::Gc { configs, dry_run } => {
            let configs = if configs.is_empty() { vec![cli.config.clone()] } else { configs.clone() };
            gc::gc(&pipeline, &store, &configs, *dry_run)
        }
    }
}

fn destinations(cli: &Cli) -> Destinations {
    let figures = cli.figures_dir.clone().unwrap_or_else(|| cli.results_dir.with_file_name("figures"));
    Destinations { results: cli.results_dir.clone(), figures, run_log: Some(cli.cache_dir.join("runs.jsonl")) }
}

/// Removes temporary files that killed runs left in the cache and the output directories.
fn sweep(cli: &Cli, store: &Store) {
    let d = destinations(cli);
    let n = crate::engine::store::sweep_temps(&[store.root(), &d.results, &d.figures]);
    if n > 0 {
        eprintln!("note: removed {n} temporary file(s) left by interrupted runs");
    }
}

/// Reports (on stderr) every published file that is not the one `manifest.json` records;
/// true if the set is mixed.
fn mixed(cli: &Cli) -> bool {
    let mut bad = destinations(cli).check();
    bad.extend(crate::site::check(&cli.results_dir));
    for b in &bad {
        eprintln!("warning: {b}");
    }
    if !bad.is_empty() {
        eprintln!("warning: {} published file(s) do not match manifest.json: the results are a mixed set (an interrupted publish?); `repro run` republishes them", bad.len());
    }
    !bad.is_empty()
}

fn publish(cli: &Cli, reports: &[Report]) -> anyhow::Result<()> {
    // The error's text already holds its source: flatten it so the chain is not printed twice.
    let d = destinations(cli);
    d.publish(reports).map_err(|e| anyhow::anyhow!("{e}"))?;
    crate::site::write(&d.results, &d.figures)?;
    Ok(())
}
