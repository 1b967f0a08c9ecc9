//! `repro verify`: the checks of results/verification.parquet, printed by kind: reproduction
//! (numbers out of the simulation, with distance and bootstrap interval), formula (the paper's
//! equations transcribed) and calibration (shown, never counted); the agreements split by what they
//! rest on (`basis`). Exit 1 only when a formula
//! check fails or a reproduction check marked `required` differs.

use crate::engine::Table;
use crate::stage_statistics::check::{Kind, Verdict};
use crate::stage_statistics::report::columns as ver;

/// `repro verify`: runs what the report needs, publishes, and prints every check.
pub fn run(env: &super::env::Env) -> anyhow::Result<i32> {
    let plan = env.plan()?;
    env.sweep_temps();
    let reports = env.walk(&plan).walk(&["report".into()], crate::engine::Mode::Execute).map_err(super::usage)?;
    if let Some(bad) = reports.iter().find(|r| r.state.is_error() || matches!(r.state, crate::engine::State::Waiting { .. })) {
        super::show::run(&reports);
        anyhow::bail!("stage {} did not complete; nothing to verify (and nothing published)", bad.stage);
    }
    env.publish(&reports)?;
    if env.mixed() {
        anyhow::bail!("the published files are not the set manifest.json records");
    }
    let name = crate::stage_statistics::report::VERIFICATION.name;
    let art = reports.iter().flat_map(|r| r.outputs.iter()).find(|a| a.record.name == name).expect("the report stage writes it");
    print(&Table::from_parquet(&art.bytes)?)
}

/// Prints the checks; returns the exit code.
pub fn print(t: &Table) -> anyhow::Result<i32> {
    let (name, src, kind, paper, ours) = (t.strs(ver::CHECK)?, t.strs(ver::SOURCE)?, t.strs(ver::KIND)?, t.f64s(ver::PAPER)?, t.f64s(ver::OURS)?);
    let (lo, hi, dist, unit, rule, verdict, required) = (
        t.f64s(ver::LO)?,
        t.f64s(ver::HI)?,
        t.f64s(ver::DISTANCE)?,
        t.strs(ver::UNIT)?,
        t.strs(ver::RULE)?,
        t.strs(ver::VERDICT)?,
        t.bools(ver::REQUIRED)?,
    );
    // The table's words, read back into the report's types.
    let kind: Vec<Option<Kind>> = kind.iter().map(|k| Kind::from_name(k)).collect();
    let verdict_of: Vec<Option<Verdict>> = verdict.iter().map(|v| Verdict::from_name(v)).collect();
    let count = |k: Kind, v: Verdict| (0..t.height()).filter(|&i| kind[i] == Some(k) && verdict_of[i] == Some(v)).count();
    let total = |k: Kind| (0..t.height()).filter(|&i| kind[i] == Some(k)).count();
    for (k, title) in [
        (Kind::Reproduction, "reproduction checks (values out of the simulation; [bootstrap interval])"),
        (Kind::Formula, "formula checks (the paper's equations transcribed)"),
        (Kind::Calibration, "calibration (shown, never counted as agreement)"),
    ] {
        println!("{title}:");
        for i in (0..t.height()).filter(|&i| kind[i] == Some(k)) {
            let iv = if lo[i] == hi[i] { String::new() } else { format!(" [{:.4}, {:.4}]", lo[i], hi[i]) };
            let req = if required[i] { " REQUIRED" } else { "" };
            println!(
                "  {:<10} {:<66} paper {:>10.4}  ours {:>10.4}{iv}  distance {:+.4} {}  [{}; {}]{req}",
                verdict[i], name[i], paper[i], ours[i], dist[i], unit[i], rule[i], src[i]
            );
        }
    }
    let (fp, ff) = (count(Kind::Formula, Verdict::Pass), count(Kind::Formula, Verdict::Fail));
    let r = Kind::Reproduction;
    let (ra, rc, ri, rd) = (count(r, Verdict::Agrees), count(r, Verdict::Consistent), count(r, Verdict::Inconclusive), count(r, Verdict::Differs));
    let basis = t.strs(ver::BASIS)?;
    let agree_by = |b: &str| (0..t.height()).filter(|&i| kind[i] == Some(r) && verdict_of[i] == Some(Verdict::Agrees) && basis[i] == b).count();
    println!("formula checks: {fp} passed, {ff} failed");
    println!("calibration: {} shown (not counted)", total(Kind::Calibration));
    println!(
        "reproduction checks: {ra} of {} agree ({} value inside our interval, {} one-sided bound, {} same girder, {} statement of the paper), {rc} consistent in verdict only, {ri} inconclusive, {rd} differ (see results/REPORT.md)",
        total(r),
        agree_by("value"),
        agree_by("bound"),
        agree_by("girder"),
        agree_by("statement")
    );
    let required_differ = (0..t.height()).filter(|&i| kind[i] == Some(r) && required[i] && verdict_of[i] == Some(Verdict::Differs)).count();
    Ok(if ff == 0 && required_differ == 0 { 0 } else { 1 })
}
