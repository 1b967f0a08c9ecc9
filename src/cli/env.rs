//! What every command shares: the global options, the pipeline, the cache, where a run
//! publishes, and the checks of a published set.

use crate::engine::publish::Destinations;
use crate::engine::{Pipeline, Report, Store, Walk};
use crate::plan::Plan;

use super::exit::load_plan;
use super::Cli;

/// A command's surroundings.
pub struct Env<'a> {
    pub cli: &'a Cli,
    pub pipeline: Pipeline<Plan>,
    pub store: Store,
    /// Progress bars (stderr is a terminal).
    pub progress: bool,
}

impl<'a> Env<'a> {
    pub fn new(cli: &'a Cli) -> Env<'a> {
        Env {
            cli,
            pipeline: crate::stages::pipeline(),
            store: Store::new(&cli.cache_dir),
            progress: std::io::IsTerminal::is_terminal(&std::io::stderr()),
        }
    }

    /// The plan of `--config`; a bad configuration is exit code 2.
    pub fn plan(&self) -> anyhow::Result<Plan> {
        load_plan(&self.cli.config)
    }

    /// A walk of the pipeline over `plan` on the cache.
    pub fn walk<'p>(&'p self, plan: &'p Plan) -> Walk<'p, Plan> {
        Walk { pipeline: &self.pipeline, plan, store: &self.store, progress: self.progress }
    }

    /// Where a run publishes: `--results-dir`, and `--figures-dir` or [`default_figures`].
    pub fn destinations(&self) -> Destinations {
        let cli = self.cli;
        let figures = cli.figures_dir.clone().unwrap_or_else(|| default_figures(&cli.results_dir));
        Destinations { results: cli.results_dir.clone(), figures, run_log: Some(cli.cache_dir.join("runs.jsonl")) }
    }

    /// Removes temporary files that killed runs left in the cache and the output directories.
    pub fn sweep_temps(&self) {
        let d = self.destinations();
        let n = crate::engine::store::sweep_temps(&[self.store.root(), &d.results, &d.figures]);
        if n > 0 {
            eprintln!("note: removed {n} temporary file(s) left by interrupted runs");
        }
    }

    /// Reports (on stderr) every published file that is not the one `manifest.json` records;
    /// true if the set is mixed.
    pub fn mixed(&self) -> bool {
        let mut bad = self.destinations().check();
        bad.extend(crate::site::check(&self.cli.results_dir));
        for b in &bad {
            eprintln!("warning: {b}");
        }
        if !bad.is_empty() {
            eprintln!("warning: {} published file(s) do not match manifest.json: the results are a mixed set (an interrupted publish?); `repro run` republishes them", bad.len());
        }
        !bad.is_empty()
    }

    /// Publishes a completed run's outputs and writes its page.
    pub fn publish(&self, reports: &[Report]) -> anyhow::Result<()> {
        // The error's text already holds its source: flatten it so the chain is not printed twice.
        let d = self.destinations();
        d.publish(reports).map_err(|e| anyhow::anyhow!("{e}"))?;
        crate::site::write(&d.results, &d.figures)?;
        Ok(())
    }
}

/// Where a run's figures go without `--figures-dir`: `figures` beside the default results
/// directory `results` (the paper run's committed layout), and inside any other, so that two
/// results directories never share (and overwrite) one figures folder.
pub fn default_figures(results: &std::path::Path) -> std::path::PathBuf {
    let plain: Vec<std::path::Component> = results.components().filter(|c| !matches!(c, std::path::Component::CurDir)).collect();
    if plain == [std::path::Component::Normal("results".as_ref())] {
        results.with_file_name("figures")
    } else {
        results.join("figures")
    }
}
