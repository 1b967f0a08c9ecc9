//! `repro explain STAGE`: why a stage would rerun, field by field.

use crate::engine::Mode;

use super::env::Env;
use super::exit::usage;
use super::show;

#[derive(Debug, clap::Args)]
pub struct Args {
    stage: String,
}

pub fn run(env: &Env, a: &Args) -> anyhow::Result<i32> {
    let plan = env.plan()?;
    let reports = env.walk(&plan).walk(std::slice::from_ref(&a.stage), Mode::Inspect).map_err(usage)?;
    let code = env.pipeline.stage(&a.stage).and_then(|s| s.code().ok());
    show::explain(&a.stage, &reports, &env.store, code.as_ref());
    Ok(0)
}
