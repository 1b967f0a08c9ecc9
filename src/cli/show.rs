//! How reports are printed.

use crate::engine::{Report, State, Store};

/// A count as a person reads it: in full below a million, else to three digits (6.71e7).
fn count(n: u64) -> String {
    if n < 1_000_000 {
        n.to_string()
    } else {
        format!("{:.2e}", n as f64)
    }
}

fn line(r: &Report) -> String {
    match &r.state {
        State::Fresh => "fresh".into(),
        State::Computed { wall_s, cases_computed, cases_cached, thread_s, work } => {
            let cases = cases_computed + cases_cached;
            let mut s = format!("computed in {wall_s:.2} s");
            if let Some(t) = thread_s {
                s += &format!(", thread {t:.2} s");
            }
            let counted: Vec<String> = work.iter().map(|(what, n)| format!("{} {what}", count(*n))).collect();
            if !counted.is_empty() {
                s += &format!(" ({})", counted.join(", "));
            }
            if cases > 0 {
                s += &format!(" ({cases_computed} of {cases} cases computed, {cases_cached} cached)");
            }
            s
        }
        State::Stale { reasons } => {
            let first = reasons.first().map(|d| d.to_string()).unwrap_or_default();
            let more = if reasons.len() > 1 { format!(" (+{} more; see `repro explain {}`)", reasons.len() - 1, r.stage) } else { String::new() };
            format!("stale: {first}{more}")
        }
        State::Missing => "missing (never run)".into(),
        State::Waiting { upstream } => format!("waiting for {upstream}"),
        State::Failed(e) => format!("FAILED: {e}"),
        State::Partial { wall_s, shard, cases_computed, cases_cached, cases_in_shard, cases_total } => format!(
            "shard {shard} in {wall_s:.2} s ({cases_computed} cases computed, {cases_cached} cached, of {cases_in_shard} in this shard and {cases_total} in all; no stage entry: a run without --shard assembles)"
        ),
    }
}

/// The line, with the stage's case counts where they are known (`repro status`).
fn line_with_cases(r: &Report) -> String {
    match r.cases {
        Some(c) if !matches!(r.state, State::Partial { .. }) => format!("{} [cases: {} / {} cached]", line(r), c.cached, c.needed),
        _ => line(r),
    }
}

fn warnings(reports: &[Report]) {
    for r in reports {
        for w in &r.warnings {
            eprintln!("warning: stage {}: damaged cache entry not used, recomputed: {w}", r.stage);
        }
    }
}

pub fn run(reports: &[Report]) {
    for r in reports {
        stage(r);
    }
    errors(reports);
}

/// One stage's lines, printed and flushed as the stage completes (a log of a killed run shows
/// how far it got, whether or not the output is a terminal).
pub fn stage(r: &Report) {
    use std::io::Write;
    warnings(std::slice::from_ref(r));
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{:<13} {}", r.stage, line(r));
    for l in &r.summary {
        let _ = writeln!(out, "              {l}");
    }
    let _ = out.flush();
}

/// The failed stages' errors, after the run.
pub fn errors(reports: &[Report]) {
    for r in reports {
        if let State::Failed(e) = &r.state {
            eprintln!("error: stage {}: {e}", r.stage);
        }
    }
}

pub fn status(reports: &[Report]) {
    for r in reports {
        println!("{:<13} {}", r.stage, line_with_cases(r));
    }
}

/// Why `stage` would rerun. `code` is the stage's current code fingerprint: while an upstream
/// stage must run first the key is not known yet, but a change of the stage's own code is.
pub fn explain(stage: &str, reports: &[Report], store: &Store, code: Option<&crate::engine::Code>) {
    let Some(r) = reports.iter().find(|r| r.stage == stage) else { return };
    match &r.state {
        State::Fresh => println!("{stage} is fresh: key {} matches the cache", r.key.as_deref().unwrap_or("")),
        State::Stale { reasons } => {
            println!("{stage} would rerun because:");
            for d in reasons {
                println!("  - {d}");
            }
        }
        State::Missing => println!("{stage} would run: it has never run with this cache ({})", store.root().display()),
        State::Waiting { upstream } => {
            println!("{stage} depends on {upstream}, which must run first; it reruns if {upstream}'s outputs change.");
            if let (Some(code), Some(old)) = (code, store.get_ref(stage)) {
                if old.code != code.hash {
                    println!("{stage} would rerun in any case: {}", crate::engine::key::code_change(&old.sources, &code.sources));
                }
            }
            explain(upstream, reports, store, None);
        }
        State::Computed { .. } | State::Failed(_) | State::Partial { .. } => println!("{stage}: {}", line(r)),
    }
}
