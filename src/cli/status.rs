//! `repro status`: every stage fresh, stale (with the reason) or missing, and whether the
//! published set is the one its manifest records.

use crate::engine::Mode;

use super::env::Env;
use super::exit::usage;
use super::show;

pub fn run(env: &Env) -> anyhow::Result<i32> {
    let plan = env.plan()?;
    show::status(&env.walk(&plan).walk(&["all".into()], Mode::Census).map_err(usage)?);
    Ok(if env.mixed() { 1 } else { 0 })
}
