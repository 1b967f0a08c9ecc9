//! Stage `report`: the run against the paper. Every published number of data/paper.toml
//! beside ours, with a verdict, as results/verification.parquet and results/REPORT.md.
//!
//! The checks and their kinds are `check`'s; each table of the paper has its function in
//! [`checks`]; REPORT.md is written by [`markdown`]. No reproduction check is `required`: every
//! one depends on choices the paper leaves open (the road-class reading above all,
//! docs/PARAMETERS.md), so a difference is a finding, not a bug.

mod checks;
mod inputs;
mod markdown;

use ::engine::{Column, Ctx, Handle, Output, Publish, Stage, StageError, Table};
use ::plan::Plan;

use crate::bootstrap::{Bootstrapped, Statistics};
use crate::check::Check;
use crate::means::Means;
use crate::sample::Data;
use crate::tables::Tables;
use crate::trends::{speed_tests, Trends};
pub use markdown::{origin, Provenance};

pub const ID: &str = "report";

/// Every check against the paper, one row each.
pub const VERIFICATION: Handle = Handle::new(ID, "verification");
/// Every statistic with its bootstrap interval, one row a [`crate::sample::Key`].
pub const BOOTSTRAP: Handle = Handle::new(ID, "bootstrap");
/// REPORT.md.
pub const REPORT: Handle = Handle::new(ID, "report");

/// The statistics the report bootstraps, in the order of `bootstrap.parquet`.
pub const STATISTICS: [&dyn Statistics; 3] = [&Tables, &Means, &Trends];

/// The column names of `verification.parquet`.
pub mod columns {
    pub const CHECK: &str = "check";
    pub const SOURCE: &str = "source";
    pub const KIND: &str = "kind";
    pub const PAPER: &str = "paper";
    pub const OURS: &str = "ours";
    pub const LO: &str = "lo";
    pub const HI: &str = "hi";
    pub const DISTANCE: &str = "distance";
    pub const UNIT: &str = "unit";
    pub const RULE: &str = "rule";
    pub const VERDICT: &str = "verdict";
    pub const BASIS: &str = "basis";
    pub const INTERVAL_BIASED: &str = "interval_biased";
    pub const REQUIRED: &str = "required";
}

pub struct Report;

/// The slice of the plan this stage reads (its key's `params`).
pub fn params(plan: &Plan) -> Plan {
    plan.clone()
}

/// The checks as `verification.parquet`.
fn verification(cs: &[Check]) -> Table {
    use columns::*;
    Table::new()
        .with(CHECK, Column::Str(cs.iter().map(|c| c.name.clone()).collect()))
        .with(SOURCE, Column::Str(cs.iter().map(|c| c.source.clone()).collect()))
        .with(KIND, Column::Str(cs.iter().map(|c| c.kind.name().to_string()).collect()))
        .with(PAPER, Column::F64(cs.iter().map(|c| c.paper).collect()))
        .with(OURS, Column::F64(cs.iter().map(|c| c.ours).collect()))
        .with(LO, Column::F64(cs.iter().map(|c| c.lo).collect()))
        .with(HI, Column::F64(cs.iter().map(|c| c.hi).collect()))
        .with(DISTANCE, Column::F64(cs.iter().map(|c| c.distance).collect()))
        .with(UNIT, Column::Str(cs.iter().map(|c| c.unit.to_string()).collect()))
        .with(RULE, Column::Str(cs.iter().map(|c| c.rule.clone()).collect()))
        .with(VERDICT, Column::Str(cs.iter().map(|c| c.verdict.name().to_string()).collect()))
        .with(BASIS, Column::Str(cs.iter().map(|c| c.basis.name().to_string()).collect()))
        .with(INTERVAL_BIASED, Column::Bool(cs.iter().map(|c| c.biased.is_some()).collect()))
        .with(REQUIRED, Column::Bool(cs.iter().map(|c| c.required).collect()))
}

impl Stage for Report {
    /// The whole plan: the report restates the configuration beside the paper.
    type Params = Plan;
    const ID: &'static str = ID;
    const PACKAGE: &'static str = env!("CARGO_PKG_NAME");
    const DEPS: &'static [&'static str] = &["modes", "impact", "distribution", "confidence", "reliability"];
    const READS: &'static [Handle] = &inputs::READS;
    const WRITES: &'static [Handle] = &[VERIFICATION, BOOTSTRAP, REPORT];

    fn run(&self, plan: &Plan, ctx: &Ctx) -> Result<Vec<Output>, StageError> {
        let t = inputs::Inputs::read(ctx)?;
        let data = Data::new(&t.ims)?;
        let boot = Bootstrapped::run(plan, &data, &STATISTICS);
        let tests = speed_tests(plan, &data.observed());
        let cs = checks::checks(plan, &t, &boot, &tests)?;
        ctx.count("checks", cs.len() as u64);
        ctx.count("resamples", boot.resamples as u64);
        let code = Provenance { code: ctx.code_hash().to_string(), compiler: ctx.compiler().to_string() };
        let mut md = markdown::markdown(plan, &cs, &t, &boot, &code);
        md += &crate::reliability_report::section(plan, &t.reliability, &t.rating)?;
        Ok(vec![
            Output::of(VERIFICATION, &verification(&cs), Some("verification.parquet"))?,
            Output::of(BOOTSTRAP, &boot.table(), Some("bootstrap.parquet"))?,
            Output { name: REPORT.name.into(), bytes: md.into_bytes(), publish: Publish::Results("REPORT.md".into()) },
        ])
    }
}
