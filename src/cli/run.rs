//! `repro run [STAGES] [--dry-run] [--shard K/N]`: run stages and what they need upstream, and
//! publish the set when every stage completes.

use crate::engine::{Mode, Shard, State};

use super::env::Env;
use super::exit::usage;
use super::show;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Stage ids, or `all`.
    #[arg(default_value = "all")]
    stages: Vec<String>,
    /// Print what would run and why; exit 0 if nothing would, 1 otherwise.
    #[arg(long)]
    dry_run: bool,
    /// Compute only shard K of N of the case-level work into the cache, then stop (no
    /// downstream stages, nothing published); a later run without --shard assembles.
    #[arg(long, value_name = "K/N", conflicts_with = "dry_run")]
    shard: Option<Shard>,
}

pub fn run(env: &Env, a: &Args) -> anyhow::Result<i32> {
    let plan = env.plan()?;
    let walk = env.walk(&plan);
    if let Some(shard) = a.shard {
        let reports = walk.walk_each(&a.stages, Mode::Shard(shard), &mut show::stage).map_err(usage)?;
        show::errors(&reports);
        return Ok(if reports.iter().any(|r| r.state.is_error()) { 1 } else { 0 });
    }
    if a.dry_run {
        let reports = walk.walk(&a.stages, Mode::Inspect).map_err(usage)?;
        show::status(&reports);
        return Ok(if reports.iter().all(|r| r.state.is_fresh()) { 0 } else { 1 });
    }
    env.sweep_temps();
    let reports = walk.walk_each(&a.stages, Mode::Execute, &mut show::stage).map_err(usage)?;
    let ok = reports.iter().all(|r| r.state.is_fresh() || matches!(r.state, State::Computed { .. }));
    if ok {
        env.publish(&reports)?;
    }
    show::errors(&reports);
    if !ok {
        eprintln!("error: nothing was published (a run publishes only when every stage completes)");
    }
    Ok(if ok { 0 } else { 1 })
}
