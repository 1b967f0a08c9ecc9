//! `repro export-mesh --bridge N OUT`: a bridge's finite-element model for another FE code
//! (CalculiX), with a frequency step.

use std::path::PathBuf;

use super::env::Env;
use super::exit::usage;

#[derive(Debug, clap::Args)]
pub struct Args {
    #[arg(long)]
    bridge: u32,
    #[arg(long, value_parser = ["calculix"], default_value = "calculix")]
    format: String,
    /// Eigenvalues the frequency step asks for.
    #[arg(long, default_value_t = 20)]
    modes: usize,
    out: PathBuf,
}

pub fn run(env: &Env, a: &Args) -> anyhow::Result<i32> {
    let plan = env.plan()?;
    let bridge = a.bridge;
    let Some(b) = plan.bridge(bridge) else {
        let ids: Vec<String> = plan.bridges.iter().map(|b| b.id.to_string()).collect();
        return Err(usage(format!("--bridge {bridge}: no such bridge in {}; ids are {}", env.cli.config.display(), ids.join(", "))));
    };
    let spec = crate::bridge::plan::bridge_spec(b, &plan.modes);
    spec.check().map_err(|e| usage(format!("bridge {bridge}: {e}")))?;
    let deck = match a.format.as_str() {
        "calculix" => crate::bridge::calculix::input_deck(&spec, &spec.mesh(), &format!("repro bridge {bridge}"), a.modes),
        other => unreachable!("clap admits only calculix, not {other}"),
    };
    std::fs::write(&a.out, deck)?;
    println!(
        "wrote {} (bridge {bridge}, {} deck nodes; uncalibrated materials: compare with uncalibrated_freq_hz)",
        a.out.display(),
        spec.mesh().nodes()
    );
    Ok(0)
}
