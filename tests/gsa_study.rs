//! `repro study`: the whole command on configs/reduced.toml with 3 factors and 2 trajectories,
//! its determinism, and the refusals before any run.

use crate::common::Dir;

/// configs/reduced.toml, its base made absolute (as the Slurm script does).
fn reduced() -> String {
    let root = env!("CARGO_MANIFEST_DIR");
    std::fs::read_to_string(format!("{root}/configs/reduced.toml"))
        .unwrap()
        .replace("base = \"../pipeline.toml\"", &format!("base = \"{root}/pipeline.toml\""))
}

const FACTORS: &str = r#"
[[factor]]
name = "bridge damping"
keys = ["coupled.damping_ratio"]
lo = 0.005
hi = 0.05
scale = "log"
source = "test range"
[[factor]]
name = "tyre damping"
keys = ["vehicle.axles.*.tyre_damping_ns_per_m"]
lo = 0.1
hi = 3.0
scale = "log"
relative = true
source = "test range, times Table 2's values"
[[factor]]
name = "tyre law"
levels = [{ name = "unilateral", set = { "coupled.contact" = "unilateral" } }, { name = "linear", set = { "coupled.contact" = "linear" } }]
source = "the two laws"
"#;

fn study(extra: &str) -> String {
    format!("base = \"pipeline.toml\"\nseed = 11\nmax_hours = 1.0\n[morris]\ntrajectories = 2\nresamples = 100\n{extra}\n{FACTORS}")
}

#[test]
fn a_study_screens_decomposes_and_draws_and_is_the_same_again() {
    let d = Dir::new(&reduced());
    d.write("small.toml", &study("[sobol]\nsamples = 2\nkeep = 2\n[curves]\npoints = 3\n[nearest]\nevaluations = 3\nconfig = \"nearest.toml\"\n"));
    let o = d.run(&["study", "small.toml"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    // 1 base + 2 trajectories of 4 points; Sobol' N (k + 2) = 2 x 4 on the 2 kept; 2 x 3 curve
    // points; then the search's new points, at most 3.
    let t = repro::engine::Table::from_parquet(&d.read("results/small_runs.parquet")).unwrap();
    let designs = t.strs("design").unwrap().to_vec();
    let searched = designs.iter().filter(|x| *x == "nearest").count();
    assert!(designs.len() == 1 + 8 + 8 + 6 + searched && (1..=3).contains(&searched), "{designs:?}\n{}", o.all());
    // The nearest configuration: written under its own name, a configuration the checks accept,
    // run fully, and no farther from the paper than the base (the base is a candidate).
    // Every count's interval holds its value (passes and verdicts bracketed by the cells'
    // intervals, the non-positive IMs bootstrapped, the agreeing checks to the inconclusive).
    for count in ["extreme-i passes (of", "extreme-i verdicts as the paper (of", "non-positive IMs (of", "reproduction checks that agree (of"] {
        let name =
            t.names().into_iter().find(|n| n.starts_with(count) && !n.ends_with(" lo") && !n.ends_with(" hi")).unwrap_or_else(|| panic!("{count}"));
        let (v, lo, hi) = (t.f64s(name).unwrap(), t.f64s(&format!("{name} lo")).unwrap(), t.f64s(&format!("{name} hi")).unwrap());
        for i in 0..v.len() {
            assert!(lo[i] <= v[i] && v[i] <= hi[i], "{name}, run {i}: {} not in [{}, {}]", v[i], lo[i], hi[i]);
        }
    }
    let dist = t.f64s("distance to the paper").unwrap().to_vec();
    assert!(dist[0].is_finite() && dist.iter().all(|x| !x.is_finite() || *x >= 0.0), "{dist:?}");
    let md_now = String::from_utf8(d.read("results/SMALL.md")).unwrap();
    let nearest: f64 = md_now.split("distance **").nth(1).and_then(|r| r.split("**").next()).and_then(|v| v.parse().ok()).unwrap_or(f64::NAN);
    assert!(nearest <= dist[0] + 1e-9, "the nearest ({nearest}) is no farther than the base ({})", dist[0]);
    let config = String::from_utf8(d.read("nearest.toml")).unwrap();
    assert!(config.starts_with("# The configuration nearest the paper"), "{config}");
    let s = d.run(&["--config", "nearest.toml", "--results-dir", "results/paper-nearest", "status"]);
    assert_eq!(s.code(), 0, "{}", s.all());
    assert!(!d.read("results/paper-nearest/REPORT.md").is_empty());
    let md = String::from_utf8(d.read("results/SMALL.md")).unwrap();
    for part in [
        "## Screening (Morris: 2 trajectories",
        "## Variance decomposition",
        "## Response curves",
        "| tyre law | unilateral to linear |",
        "reproduction checks that agree",
        "## The configuration nearest the paper",
        "| Tables 3-6, verdict by verdict |",
        "How unique it is: ",
    ] {
        assert!(md.contains(part), "{part}:\n{md}");
    }
    for f in ["small_morris", "small_sobol", "small_curves"] {
        let pages = crate::common::pages(&d.path().join("figures"), f);
        assert!(!pages.is_empty(), "{f}: no page");
        for p in pages {
            assert!(!std::fs::read(&p).unwrap().is_empty() && !std::fs::read(p.with_extension("svg")).unwrap().is_empty(), "{}", p.display());
        }
    }
    assert!(crate::common::assert_print_ready(&d.path().join("figures")) >= 3);
    // Same seed, same design, same bytes (the second time from the cache).
    let names = [
        "results/small_indices.parquet",
        "results/small_runs.parquet",
        "results/SMALL.md",
        "figures/small_curves_p1.svg",
        "nearest.toml",
        "results/paper-nearest/REPORT.md",
    ];
    let first: Vec<Vec<u8>> = names.iter().map(|n| d.read(n)).collect();
    assert_eq!(d.run(&["study", "small.toml"]).code(), 0);
    for (n, f) in names.iter().zip(&first) {
        assert_eq!(&d.read(n), f, "{n} of a rerun differs");
    }
}

#[test]
fn a_bad_study_is_refused_before_any_run_naming_the_factor() {
    let d = Dir::new(&reduced());
    let cases = [
        ("inverted", study("").replace("lo = 0.005\nhi = 0.05", "lo = 0.05\nhi = 0.005"), "bridge damping"),
        ("unknown key", study("").replace("coupled.damping_ratio", "coupled.no_such_key"), "no_such_key"),
        ("outside the key's bounds", study("").replace("lo = 0.005\nhi = 0.05\nscale = \"log\"", "lo = -0.5\nhi = 0.05"), "damping_ratio"),
        ("empty reason", study("").replace("source = \"the two laws\"", "source = \" \""), "tyre law"),
        ("over budget", study("").replace("max_hours = 1.0", "max_hours = 0.0000001"), "max_hours"),
        ("a nearest config over the base", study("[nearest]\nconfig = \"pipeline.toml\"\n"), "[nearest] config"),
        ("a nearest config over the study", study("[nearest]\nconfig = \"bad.toml\"\n"), "[nearest] config"),
    ];
    for (what, text, names) in cases {
        d.write("bad.toml", &text);
        let o = d.run(&["study", "bad.toml"]);
        assert_eq!(o.code(), 2, "{what}: {}", o.all());
        assert!(o.stderr().contains(names), "{what}: the message names {names:?}: {}", o.all());
        assert!(!d.path().join("results").exists() && !d.path().join("cache").exists(), "{what}: nothing is run or written");
    }
}

#[test]
fn a_design_point_that_fails_is_recorded_and_the_others_go_on() {
    // Each end alone is valid, but a short run-out with a long free vibration is refused by the
    // run-out check: that corner of the design fails.
    let d = Dir::new(&reduced());
    d.write(
        "corner.toml",
        r#"base = "pipeline.toml"
seed = 3
[morris]
trajectories = 6
resamples = 100
[[factor]]
name = "run-out"
keys = ["road.run_out_m"]
lo = 16.0
hi = 40.0
source = "test"
[[factor]]
name = "free vibration"
keys = ["coupled.free_vibration_periods"]
lo = 1.0
hi = 3.0
source = "test"
"#,
    );
    let o = d.run(&["study", "corner.toml"]);
    assert_eq!(o.code(), 1, "a failed point makes exit 1: {}", o.all());
    let t = repro::engine::Table::from_parquet(&d.read("results/corner_runs.parquet")).unwrap();
    let errors: Vec<String> = t.strs("error").unwrap().to_vec();
    let failed = errors.iter().filter(|e| !e.is_empty()).count();
    assert!(failed >= 1 && failed < errors.len(), "{errors:?}");
    assert!(errors.iter().any(|e| e.contains("road.run_out_m")), "{errors:?}");
    let md = String::from_utf8(d.read("results/CORNER.md")).unwrap();
    assert!(md.contains("failed: ") && md.contains(&format!("{} completed", errors.len() - failed)), "{md}");
    // The estimators say how many effects they used: fewer than the trajectories somewhere.
    assert!(md.lines().any(|l| l.contains(" of 6 |") && !l.contains("| 6 of 6 |")), "{md}");
}

#[test]
fn the_committed_factor_list_passes_its_own_checks() {
    // Every range end and level of configs/gsa.toml makes a configuration the checks accept.
    let root = env!("CARGO_MANIFEST_DIR");
    let o =
        std::process::Command::new(env!("CARGO_BIN_EXE_repro")).args(["study", "configs/gsa.toml", "--check"]).current_dir(root).output().unwrap();
    let out = String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{out}");
    assert!(out.contains("20 factors") && out.contains("Morris 10 trajectories"), "{out}");
}

/// The trajectories' estimated costs of a one-factor study on the paper's design (`--check`
/// only: nothing runs), s on the reference machine.
fn trajectory_estimates(d: &Dir, name: &str, factor: &str) -> Vec<f64> {
    let base = format!("{}/pipeline.toml", env!("CARGO_MANIFEST_DIR"));
    d.write(&format!("{name}.toml"), &format!("base = \"{base}\"\nseed = 5\nmax_hours = 10.0\n[morris]\ntrajectories = 4\n{factor}"));
    let o = d.run(&["study", &format!("{name}.toml"), "--check"]);
    assert_eq!(o.code(), 0, "{name}: {}", o.all());
    let line = o.stdout().lines().find(|l| l.contains("trajectories' estimates")).map(str::to_string).unwrap_or_default();
    line.rsplit(": ").next().unwrap_or("").split(", ").filter_map(|v| v.parse().ok()).collect()
}

#[test]
fn the_cost_model_charges_a_point_only_the_stages_its_factor_moves() {
    // The engine's view: a factor read only by the statistics reruns the statistics; one read by
    // the crossings reruns them; one that selects another response adds the response stage's
    // pass over every crossing. A value seen before costs nothing again.
    let d = Dir::new(&reduced());
    let statistics = trajectory_estimates(
        &d,
        "fit",
        "[[factor]]\nname = \"fit\"\nlevels = [{ name = \"moments\", set = { \"statistics.fit\" = \"moments\" } }, { name = \"ml\", set = { \"statistics.fit\" = \"maximum-likelihood\" } }]\nsource = \"t\"\n",
    );
    let crossings =
        trajectory_estimates(&d, "damping", "[[factor]]\nname = \"d\"\nkeys = [\"coupled.damping_ratio\"]\nlo = 0.01\nhi = 0.04\nsource = \"t\"\n");
    let response = trajectory_estimates(
        &d,
        "response",
        "[[factor]]\nname = \"r\"\nlevels = [{ name = \"strain\", set = { \"response.kind\" = \"bottom-strain\" } }, { name = \"peak\", set = { \"response.kind\" = \"peak-deflection\" } }]\nsource = \"t\"\n",
    );
    assert!(statistics.len() == 4 && crossings.len() == 4 && response.len() == 4, "{statistics:?} {crossings:?} {response:?}");
    let sum = |v: &[f64]| v.iter().sum::<f64>();
    // The fit's one new level: the statistics stages once (about 2.7 s), then nothing.
    assert!(sum(&statistics) > 1.0 && sum(&statistics) <= 4.0 && statistics[1..].iter().all(|&s| s == 0.0), "{statistics:?}");
    // Four new dampings (the two ends and two inner levels), each the crossings again.
    assert!(sum(&crossings) / 4.0 > 5.0 * sum(&statistics), "{crossings:?} against {statistics:?}");
    // Two new responses in the first trajectory, each a pass over the crossings (the coupled
    // stage's is shared with the base).
    assert!(response[0] > 4.0 * sum(&statistics) && response[1..].iter().all(|&s| s == 0.0), "{response:?} against {statistics:?}");
}

/// Every file under `dir`, with its bytes (for "the assembly adds no cache entry").
fn entries(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

#[test]
fn a_study_run_as_tasks_of_two_phases_assembles_to_the_same_bytes() {
    // As `repro slurm --study` runs it: the Morris phase in 2 tasks, the later phase in 2 tasks,
    // then the assembly, which finds every point cached (it adds no cache entry) and writes
    // what one process writes.
    let spec = study("[sobol]\nsamples = 2\nkeep = 2\n[curves]\npoints = 3\n");
    let one = Dir::new(&reduced());
    one.write("small.toml", &spec);
    assert_eq!(one.run(&["study", "small.toml"]).code(), 0);
    let d = Dir::new(&reduced());
    d.write("small.toml", &spec);
    for (phase, total) in [("morris", 1 + 8), ("later", 8 + 6)] {
        let mut counts = Vec::new();
        for task in ["1/2", "2/2"] {
            let o = d.run(&["study", "small.toml", "--phase", phase, "--task", task]);
            assert_eq!(o.code(), 0, "{phase} {task}: {}", o.all());
            let said = format!("task {task} of the {phase} phase: ");
            let line = o.stdout().lines().find(|l| l.starts_with(&said)).map(str::to_string).unwrap_or_default();
            counts.push(line.trim_start_matches(&said).split(' ').next().and_then(|n| n.parse::<usize>().ok()).unwrap_or(0));
            assert!(!d.path().join("results").exists(), "a task writes no output");
        }
        // The tasks share the phase's points out (the later phase's tasks read every Morris
        // point from the cache as well; only their own Sobol' and curve points count).
        assert!(counts.iter().sum::<usize>() == total && counts.iter().all(|&c| c > 0 && c < total), "{phase}: {counts:?}");
    }
    let cached = || ["stages", "cases", "objects"].iter().flat_map(|c| entries(&d.path().join("cache").join(c))).collect::<Vec<_>>();
    let before = cached();
    assert!(!before.is_empty());
    let o = d.run(&["study", "small.toml"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    assert_eq!(cached(), before, "the assembly computed a point");
    for n in ["results/small_indices.parquet", "results/small_runs.parquet", "results/SMALL.md", "figures/small_curves_p1.svg"] {
        assert_eq!(d.read(n), one.read(n), "{n}");
    }
    // A phase without its task, or a task that is not K/N, is refused.
    for (args, says) in [(vec!["--phase", "morris"], "--task"), (vec!["--phase", "later", "--task", "3/2"], "3/2")] {
        let o = d.run(&[&["study", "small.toml"][..], &args].concat());
        assert_eq!(o.code(), 2, "{args:?}: {}", o.all());
        assert!(o.all().contains(says), "{args:?}: {}", o.all());
    }
}
