//! Every numeric value of the three kinds of input (the configuration, a `repro simulate` case
//! file, a measured profile), drawn across magnitudes from 1e-300 to 1e300 with either sign, in
//! the real binary: each run exits 0, or exits 2 before it writes anything to the cache, the
//! results or its output folder; never 1 (a refusal found late), never a panic or an abort, and
//! within a bounded time.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use rayon::prelude::*;

/// At most this long for one run (the largest accepted value runs a small design).
const TIMEOUT: Duration = Duration::from_secs(60);

/// The values one number is replaced by: the extremes, zero, minus one, and `draws` magnitudes
/// drawn (seeded) log-uniformly over 1e-300..1e300 with a random sign.
fn magnitudes(seed: u64, draws: usize) -> Vec<String> {
    let mut r = repro::rng::stream(seed, "magnitudes", "draws");
    let mut out: Vec<String> = ["1e-300", "-1e300", "1e300", "0", "-1"].map(str::to_string).to_vec();
    for _ in 0..draws {
        let e = (repro::rng::uniform(&mut r) * 600.0 - 300.0).round();
        let sign = if repro::rng::uniform(&mut r) < 0.5 { "-" } else { "" };
        out.push(format!("{sign}{:.3}e{e}", 1.0 + 9.0 * repro::rng::uniform(&mut r)));
    }
    out
}

/// Runs `repro args` in `dir`, killed after [`TIMEOUT`]: (exit code, or None when killed or
/// signalled; stderr's last line).
fn run(dir: &Path, args: &[&str]) -> (Option<i32>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_repro"))
        .args(args)
        .current_dir(dir)
        .env_remove("REPRO_TEST_PUBLISH_ABORT_AFTER")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut err = String::new();
            std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
            return (status.code(), err.lines().last().unwrap_or("").to_string());
        }
        if start.elapsed() > TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            return (None, format!("killed after {TIMEOUT:?}"));
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Each (line, replacement) of `text`: the numbers of `key = number` lines (and the first of a
/// `key = [numbers]` list) replaced by every magnitude.
fn mutations(text: &str, values: &[String]) -> Vec<(usize, String)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let Some((k, v)) = l.split_once('=') else { continue };
        let v = v.split('#').next().unwrap_or("").trim();
        let first = v.trim_start_matches('[').split(',').next().unwrap_or("").trim().trim_end_matches(']');
        if k.trim().is_empty() || k.contains('"') || first.parse::<f64>().is_err() {
            continue;
        }
        for m in values {
            let new_v = if v.starts_with('[') { v.replacen(first, m, 1) } else { m.clone() };
            let mut ls: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
            ls[i] = format!("{}= {new_v}", k);
            out.push((i + 1, ls.join("\n") + "\n"));
        }
    }
    out
}

/// Runs every mutation of `file` in its own folder; the failures, one line each.
fn sweep(base: &str, file: &str, extra: &[(&str, &str)], args: &[&str], values: &[String]) -> (usize, Vec<String>) {
    sweep_keys(base, file, extra, args, values, &[])
}

/// [`sweep`], of the lines whose key is one of `only` (every numeric line when empty).
fn sweep_keys(base: &str, file: &str, extra: &[(&str, &str)], args: &[&str], values: &[String], only: &[&str]) -> (usize, Vec<String>) {
    let keep = |text: &str, line: usize| {
        only.is_empty() || only.iter().any(|k| text.lines().nth(line - 1).unwrap_or("").trim_start().starts_with(&format!("{k} ")))
    };
    let ms: Vec<(usize, String)> = mutations(base, values).into_iter().filter(|(l, t)| keep(t, *l)).collect();
    let bad: Vec<String> = ms
        .par_iter()
        .filter_map(|(line, text)| {
            let d = tempfile::tempdir().unwrap();
            std::fs::write(d.path().join(file), text).unwrap();
            for (name, body) in extra {
                std::fs::write(d.path().join(name), body).unwrap();
            }
            let (code, err) = run(d.path(), args);
            let wrote = ["cache", "results", "figures", "out"].iter().any(|w| d.path().join(w).exists());
            let changed = text.lines().nth(line - 1).unwrap_or("").to_string();
            match code {
                Some(0) => None,
                Some(2) if !wrote => None,
                _ => Some(format!("{file} line {line} `{changed}`: exit {code:?}, wrote {wrote}: {err}")),
            }
        })
        .collect();
    (ms.len(), bad)
}

#[test]
fn every_configuration_number_at_every_magnitude_runs_or_is_refused_before_any_write() {
    // The optional [limits] table too, at its defaults.
    let base = format!(
        "{}\n[limits]\nmax_dofs = 200000\nmax_steps_per_crossing = 1000000\nmax_profile_points = 10000000\n",
        include_str!("data/faults.toml")
    );
    let (n, bad) = sweep(&base, "pipeline.toml", &[], &["run", "all"], &magnitudes(1, 2));
    assert!(n > 300, "{n} runs");
    assert!(bad.is_empty(), "{} of {n}:\n{}", bad.len(), bad.join("\n"));
}

#[test]
fn every_measured_road_number_at_every_magnitude_runs_or_is_refused_before_any_write() {
    // The [road] keys of a measured road, on the fault campaign's small design.
    let base = include_str!("data/faults.toml")
        .replacen("road_classes = [\"good\", \"poor\"]", "road_classes = [\"very_poor\"]", 1)
        .replacen("v60-good-r1", "v60-very_poor-r1", 1)
        .replacen(
        "[road]\n",
        "[road]\nsource = \"file\"\nfile = \"p.csv\"\nwindow = \"random\"\ntrack = 1\nfit_n_lo_cycle_per_m = 0.05\nfit_n_hi_cycle_per_m = 2.0\nwelch_segment_m = 100.0\n",
        1,
    );
    let csv = include_str!("../data/measured_class_d.csv");
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("pipeline.toml"), &base).unwrap();
    std::fs::write(d.path().join("p.csv"), csv).unwrap();
    assert_eq!(run(d.path(), &["run", "all"]).0, Some(0), "the unmutated measured-road study runs");
    let keys = ["track", "fit_n_lo_cycle_per_m", "fit_n_hi_cycle_per_m", "welch_segment_m"];
    let (n, bad) = sweep_keys(&base, "pipeline.toml", &[("p.csv", csv)], &["run", "all"], &magnitudes(7, 3), &keys);
    assert!(n >= 30, "{n} runs");
    assert!(bad.is_empty(), "{} of {n}:\n{}", bad.len(), bad.join("\n"));
}

#[test]
fn every_case_file_number_at_every_magnitude_runs_or_is_refused_before_any_write() {
    for (i, case) in [include_str!("../examples/beam_sprung_mass.toml"), include_str!("../examples/beam_moving_force.toml")].iter().enumerate() {
        let (n, bad) = sweep(case, "case.toml", &[], &["simulate", "case.toml", "--out", "out"], &magnitudes(2 + i as u64, 4));
        assert!(n > 50, "{n} runs");
        assert!(bad.is_empty(), "{} of {n}:\n{}", bad.len(), bad.join("\n"));
    }
}

#[test]
fn every_profile_number_at_every_magnitude_reads_or_is_refused_before_any_write() {
    // A short CSV profile and an ERD one; every distance and elevation of a few rows.
    let csv: String = (0..2000).fold("x_m,elevation_m,right_m\n".to_string(), |s, j| {
        format!("{s}{:.2},{:.5},{:.5}\n", j as f64 * 0.05, 1e-3 * ((j * 7) % 13) as f64, 1e-3 * ((j * 5) % 11) as f64)
    });
    let as_keys = |text: &str, rows: &[usize]| -> String {
        // `mutations` changes `key = number` lines: give each chosen row's fields as such.
        text.lines()
            .enumerate()
            .filter(|(i, _)| rows.contains(i))
            .flat_map(|(_, l)| l.split(',').map(|v| format!("v = {v}")).collect::<Vec<_>>())
            .collect::<Vec<_>>()
            .join("\n")
    };
    let base = tempfile::tempdir().unwrap();
    std::fs::write(base.path().join("p.csv"), &csv).unwrap();
    std::fs::write(base.path().join("pipeline.toml"), include_str!("../pipeline.toml")).unwrap();
    assert_eq!(run(base.path(), &["road", "p.csv", "--out", "out"]).0, Some(0), "the unmutated CSV profile reads");
    let rows = [1, 2, 1000, 2000];
    let keys = as_keys(&csv, &rows);
    let values = magnitudes(5, 3);
    let mut failures = Vec::new();
    let mut total = 0;
    let config = include_str!("../pipeline.toml");
    for (_, mutated_keys) in mutations(&keys, &values) {
        // Put the mutated fields back in their rows.
        let fields: Vec<String> = mutated_keys.lines().map(|l| l.trim_start_matches("v = ").to_string()).collect();
        let mut lines: Vec<String> = csv.lines().map(str::to_string).collect();
        for (k, r) in rows.iter().enumerate() {
            lines[*r] = fields[3 * k..3 * k + 3].join(",");
        }
        total += 1;
        let d = tempfile::tempdir().unwrap();
        std::fs::write(d.path().join("p.csv"), lines.join("\n") + "\n").unwrap();
        std::fs::write(d.path().join("pipeline.toml"), config).unwrap();
        let (code, err) = run(d.path(), &["road", "p.csv", "--out", "out"]);
        let wrote = d.path().join("out").exists();
        if !(code == Some(0) || (code == Some(2) && !wrote)) {
            failures.push(format!("exit {code:?}, wrote {wrote}: {err}"));
        }
    }
    assert!(total > 80, "{total} runs");
    assert!(failures.is_empty(), "{} of {total}:\n{}", failures.len(), failures.join("\n"));
}

#[test]
fn every_erd_header_number_at_every_magnitude_reads_or_is_refused_before_any_write() {
    // An ERD profile: its format line's sample count and interval, and its scale factors.
    let data: String = (0..2000).map(|j| format!("{:.3} {:.3}\n", ((j * 7) % 13) as f64, ((j * 5) % 11) as f64)).collect();
    let erd = |samples: &str, interval: &str, scale: &str| {
        format!("ERDFILEV2.00\n      2, {samples},     -1,      1,      5, {interval},     -1,\nTITLE   fuzz\nUNITSNAMmm      mm\nSCALFACT{scale}     1.0\nXUNITS  m\nEND\n{data}")
    };
    let config = include_str!("../pipeline.toml");
    let base = tempfile::tempdir().unwrap();
    std::fs::write(base.path().join("p.erd"), erd("2000", "0.05", "1.0")).unwrap();
    std::fs::write(base.path().join("pipeline.toml"), config).unwrap();
    assert_eq!(run(base.path(), &["road", "p.erd", "--out", "out"]).0, Some(0), "the unmutated ERD profile reads");
    let mut failures = Vec::new();
    let mut total = 0;
    for v in magnitudes(6, 4) {
        for (samples, interval, scale) in [(v.as_str(), "0.05", "1.0"), ("2000", v.as_str(), "1.0"), ("2000", "0.05", v.as_str())] {
            total += 1;
            let d = tempfile::tempdir().unwrap();
            std::fs::write(d.path().join("p.erd"), erd(samples, interval, scale)).unwrap();
            std::fs::write(d.path().join("pipeline.toml"), config).unwrap();
            let (code, err) = run(d.path(), &["road", "p.erd", "--out", "out"]);
            let wrote = d.path().join("out").exists();
            if !(code == Some(0) || (code == Some(2) && !wrote)) {
                failures.push(format!("samples {samples} interval {interval} scale {scale}: exit {code:?}, wrote {wrote}: {err}"));
            }
        }
    }
    assert!(total >= 27, "{total} runs");
    assert!(failures.is_empty(), "{} of {total}:\n{}", failures.len(), failures.join("\n"));
}
