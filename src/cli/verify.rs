//! `repro verify`: the checks of results/verification.parquet, printed by kind: reproduction
//! (numbers out of the simulation, with distance and bootstrap interval), formula (the paper's
//! equations transcribed) and calibration (shown, never counted); the agreements split by what they
//! rest on (`basis`). Exit 1 only when a formula
//! check fails or a reproduction check marked `required` differs.

use crate::engine::Table;
use crate::stages::report::{CALIBRATION, FORMULA, REPRODUCTION};

/// Prints the checks; returns the exit code.
pub fn print(t: &Table) -> anyhow::Result<i32> {
    let (name, src, kind, paper, ours) = (t.strs("check")?, t.strs("source")?, t.strs("kind")?, t.f64s("paper")?, t.f64s("ours")?);
    let (lo, hi, dist, unit, rule, verdict, required) =
        (t.f64s("lo")?, t.f64s("hi")?, t.f64s("distance")?, t.strs("unit")?, t.strs("rule")?, t.strs("verdict")?, t.bools("required")?);
    let count = |k: &str, v: &str| (0..t.height()).filter(|&i| kind[i] == k && verdict[i] == v).count();
    let total = |k: &str| (0..t.height()).filter(|&i| kind[i] == k).count();
    for (k, title) in [
        (REPRODUCTION, "reproduction checks (values out of the simulation; [bootstrap interval])"),
        (FORMULA, "formula checks (the paper's equations transcribed)"),
        (CALIBRATION, "calibration (shown, never counted as agreement)"),
    ] {
        println!("{title}:");
        for i in (0..t.height()).filter(|&i| kind[i] == k) {
            let iv = if lo[i] == hi[i] { String::new() } else { format!(" [{:.4}, {:.4}]", lo[i], hi[i]) };
            let req = if required[i] { " REQUIRED" } else { "" };
            println!(
                "  {:<10} {:<66} paper {:>10.4}  ours {:>10.4}{iv}  distance {:+.4} {}  [{}; {}]{req}",
                verdict[i], name[i], paper[i], ours[i], dist[i], unit[i], rule[i], src[i]
            );
        }
    }
    let (fp, ff) = (count(FORMULA, "pass"), count(FORMULA, "FAIL"));
    let (ra, rc, ri, rd) =
        (count(REPRODUCTION, "agrees"), count(REPRODUCTION, "consistent"), count(REPRODUCTION, "inconclusive"), count(REPRODUCTION, "differs"));
    let basis = t.strs("basis")?;
    let agree_by = |b: &str| (0..t.height()).filter(|&i| kind[i] == REPRODUCTION && verdict[i] == "agrees" && basis[i] == b).count();
    println!("formula checks: {fp} passed, {ff} failed");
    println!("calibration: {} shown (not counted)", total(CALIBRATION));
    println!(
        "reproduction checks: {ra} of {} agree ({} value inside our interval, {} one-sided bound, {} same girder, {} statement of the paper), {rc} consistent in verdict only, {ri} inconclusive, {rd} differ (see results/REPORT.md)",
        total(REPRODUCTION),
        agree_by("value"),
        agree_by("bound"),
        agree_by("girder"),
        agree_by("statement")
    );
    let required_differ = (0..t.height()).filter(|&i| kind[i] == REPRODUCTION && required[i] && verdict[i] == "differs").count();
    Ok(if ff == 0 && required_differ == 0 { 0 } else { 1 })
}
