//! `repro gc`: removes what no given configuration reaches.
//!
//! Reachable: the entry of every stage that is fresh for a configuration, the objects its
//! outputs name and the case entries it recorded, and the refs. A stage that is not fresh for
//! some configuration cannot say which of its entries it will need, so every entry of that
//! stage (and its case entries) is kept, and gc says so. Temporary files older than an hour
//! (left by killed writers) are removed. The cache's layout is the store's (`Store::collect`).

use std::path::PathBuf;

use crate::engine::store::Live;
use crate::engine::{Mode, Pipeline, State, Store, Walk};
use crate::plan::Plan;

#[derive(Debug, clap::Args)]
pub struct Args {
    configs: Vec<PathBuf>,
    #[arg(long)]
    dry_run: bool,
}

/// `repro gc [CONFIGS]`.
pub fn run(env: &super::env::Env, a: &Args) -> anyhow::Result<i32> {
    let configs = if a.configs.is_empty() { vec![env.cli.config.clone()] } else { a.configs.clone() };
    gc(&env.pipeline, &env.store, &configs, a.dry_run)
}

pub fn gc(pipeline: &Pipeline<Plan>, store: &Store, configs: &[PathBuf], dry_run: bool) -> anyhow::Result<i32> {
    let mut live = Live::default();
    for path in configs {
        let plan = super::exit::load_plan(path)?;
        let walk = Walk { pipeline, plan: &plan, store, progress: false };
        // Every stage, the on-demand ones too (`repro tails`): what a configuration reaches.
        let every: Vec<String> = pipeline.ids().into_iter().map(str::to_string).collect();
        for r in walk.walk(&every, Mode::Inspect).map_err(anyhow::Error::msg)? {
            let on_demand = pipeline.stage(r.stage).is_some_and(|s| s.on_demand());
            match (&r.state, &r.key) {
                (State::Fresh, Some(key)) => {
                    live.entries.insert((r.stage.to_string(), key.clone()));
                }
                // An on-demand stage not run for this configuration keeps its entries quietly.
                _ if on_demand => {
                    live.whole_stages.insert(r.stage.to_string());
                }
                _ => {
                    if live.whole_stages.insert(r.stage.to_string()) {
                        println!("note: stage {} is not fresh for {}: all its entries are kept (run it, then gc)", r.stage, path.display());
                    }
                }
            }
        }
    }
    let swept = store.collect(&live, dry_run)?;
    let verb = if dry_run { "would remove" } else { "removed" };
    println!("gc: {verb} {} files, {:.1} MB", swept.files.len(), swept.bytes as f64 / 1e6);
    Ok(0)
}
