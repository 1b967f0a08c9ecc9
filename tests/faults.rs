//! The fault campaign of issue 14, kept as tests: the real `repro` binary on a reduced design
//! (tests/data/faults.toml: one bridge, one speed, two classes, two replicates, a coarse mesh)
//! is killed at random points, its cache is corrupted, two runs share a cache, disks fill up,
//! and malformed configurations are fed to it. Every scenario ends with a check that the results
//! are byte-identical to an undisturbed run's.

use std::collections::BTreeMap;

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common::{files, Dir, Out};
use std::time::{Duration, Instant};

const BASE: &str = include_str!("data/faults.toml");

/// A small seeded generator (xorshift64*), so every trial is reproducible.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

/// Every published file but the manifest (which holds wall times), by name.
fn published(root: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    for sub in ["results", "figures"] {
        for p in files(&root.join(sub)) {
            let name = format!("{sub}/{}", p.file_name().unwrap().to_string_lossy());
            // The manifest, and the page made from the set after it (`site::check` guards that).
            if !name.ends_with("manifest.json") && !name.ends_with("index.html") {
                out.insert(name, std::fs::read(&p).unwrap());
            }
        }
    }
    out
}

fn same_set(got: &BTreeMap<String, Vec<u8>>, want: &BTreeMap<String, Vec<u8>>, what: &str) {
    let names = |m: &BTreeMap<String, Vec<u8>>| m.keys().cloned().collect::<Vec<_>>();
    assert_eq!(names(got), names(want), "{what}: not the same files");
    for (name, bytes) in want {
        assert!(got[name] == *bytes, "{what}: {name} differs from the undisturbed run");
    }
}

fn temps(root: &Path) -> Vec<PathBuf> {
    files(root).into_iter().filter(|p| p.file_name().unwrap().to_string_lossy().starts_with(".tmp-")).collect()
}

fn reference(config: &str) -> (BTreeMap<String, Vec<u8>>, Duration) {
    let d = Dir::new(config);
    let t0 = Instant::now();
    let o = d.run(&["run", "all"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    (published(d.path()), t0.elapsed())
}

/// kill -9 at random points of `run all` (until 12 runs were killed mid-way; seeded), alternating two seeds over one
/// results directory so that a run republishes over another run's results. Each killed run is
/// followed by a rerun that must give the undisturbed run's bytes, a consistent set (`status`
/// exit 0) and no temporary files left behind.
#[test]
fn kill_9_at_random_points_then_a_rerun_gives_identical_results() {
    let configs = [BASE.to_string(), BASE.replace("seed = 7", "seed = 8")];
    let (ref_a, t_a) = reference(&configs[0]);
    let (ref_b, _) = reference(&configs[1]);
    let refs = [ref_a, ref_b];
    assert_ne!(refs[0]["results/coupled.parquet"], refs[1]["results/coupled.parquet"], "the two seeds must give different results");
    let window_ms = (t_a.as_millis() as u64).max(200);
    let mut rng = Rng(0x1405_2010);
    let d = Dir::new(&configs[0]);
    // Until 12 runs were killed while still running (at most 40 trials).
    let (mut trial, mut killed) = (0, 0);
    while killed < 12 && trial < 40 {
        let c = trial % 2;
        d.write("pipeline.toml", &configs[c]);
        // A fresh cache every other trial, so kills land in the computing stages too; a warm
        // cache runs in a fraction of the time (fresh stages, then publishing over the other
        // seed's results), so its kills come sooner.
        let cold = trial % 4 < 2;
        if cold {
            let _ = std::fs::remove_dir_all(d.path().join("cache"));
        }
        let delay = rng.below(if cold { window_ms } else { window_ms / 5 });
        let mut child = d.cmd(&["run", "all"]).stdout(std::process::Stdio::null()).stderr(std::process::Stdio::null()).spawn().unwrap();
        std::thread::sleep(Duration::from_millis(delay));
        if child.try_wait().unwrap().is_none() {
            killed += 1;
        }
        child.kill().ok(); // SIGKILL on Unix
        child.wait().unwrap();
        let o = d.run(&["run", "all"]);
        assert_eq!(o.code(), 0, "trial {trial} (kill after {delay} ms): {}", o.all());
        same_set(&published(d.path()), &refs[c], &format!("trial {trial}, kill after {delay} ms"));
        let o = d.run(&["status"]);
        assert_eq!(o.code(), 0, "trial {trial}: the set must be consistent: {}", o.all());
        assert!(temps(d.path()).is_empty(), "trial {trial}: temporary files left: {:?}", temps(d.path()));
        trial += 1;
    }
    assert!(killed >= 12, "only {killed} of {trial} runs were still running when killed");
    eprintln!("kill -9 campaign: {killed} runs killed mid-way in {trial} trials, 0 wrong reruns");
}

/// A kill at every point of publishing (the test hook aborts after K files): `status` names the
/// files that do not belong to the manifest's set, and a rerun repairs it.
#[test]
fn a_kill_at_any_point_of_publishing_is_reported_and_repaired() {
    let b_config = BASE.replace("seed = 7", "seed = 8");
    let (ref_b, _) = reference(&b_config);
    let d = Dir::new(BASE);
    assert_eq!(d.run(&["run", "all"]).code(), 0);
    d.write("pipeline.toml", &b_config);
    // The files the B run rewrites (the modes do not depend on the seed: not rewritten).
    let changed = {
        let a = published(d.path());
        ref_b.iter().filter(|(n, b)| a.get(*n) != Some(b)).count()
    };
    assert!(changed >= 10, "{changed}");
    assert!(published(d.path())["results/modes.parquet"] == ref_b["results/modes.parquet"], "modes.parquet must not depend on the seed");
    let mut mixed_seen = 0;
    for k in [0, 1, 2, changed / 2, changed - 1, changed] {
        // Start each trial from the complete A set.
        d.write("pipeline.toml", BASE);
        assert_eq!(d.run(&["run", "all"]).code(), 0);
        d.write("pipeline.toml", &b_config);
        let o = Out(d.cmd(&["run", "all"]).env("REPRO_TEST_PUBLISH_ABORT_AFTER", k.to_string()).output().unwrap());
        assert_ne!(o.code(), 0, "K = {k}: the hook must abort: {}", o.all());
        let s = d.run(&["status"]);
        if k == 0 {
            assert_eq!(s.code(), 0, "K = 0: nothing written, the old set is consistent: {}", s.all());
        } else {
            mixed_seen += 1;
            assert_eq!(s.code(), 1, "K = {k}: {}", s.all());
            assert!(s.stderr().contains("a mixed set") && s.stderr().contains("do not match manifest.json"), "K = {k}: {}", s.all());
            let named = s.stderr().lines().filter(|l| l.contains(": not the file manifest.json records")).count();
            assert_eq!(named, k.min(changed), "K = {k}: every new file is named: {}", s.all());
        }
        let o = d.run(&["run", "all"]);
        assert_eq!(o.code(), 0, "{}", o.all());
        same_set(&published(d.path()), &ref_b, &format!("after an abort at K = {k}"));
        assert_eq!(d.run(&["status"]).code(), 0);
    }
    assert!(mixed_seen >= 5);
}

/// 50 random cache files of every kind (objects, stage entries, case entries, refs) damaged in
/// five ways: every damage is detected or harmless, and the results are byte-identical.
#[test]
fn fifty_corrupted_cache_files_are_detected_or_recomputed() {
    let config = BASE.replace("replicates = 2", "replicates = 5");
    let (want, _) = reference(&config);
    let d = Dir::new(&config);
    assert_eq!(d.run(&["run", "all"]).code(), 0);
    // The run log (`cache/runs.jsonl`) is provenance the runs only append to, never a cache entry.
    let files: Vec<PathBuf> = files(&d.path().join("cache")).into_iter().filter(|p| !p.ends_with("runs.jsonl")).collect();
    assert!(files.len() >= 50, "{} cache files", files.len());
    let mut rng = Rng(50);
    let mut pick: Vec<PathBuf> = files.clone();
    for i in (1..pick.len()).rev() {
        pick.swap(i, rng.below(i as u64 + 1) as usize);
    }
    pick.truncate(50);
    let kind = |p: &Path| p.strip_prefix(d.path().join("cache")).unwrap().components().next().unwrap().as_os_str().to_string_lossy().to_string();
    let mut kinds: Vec<String> = pick.iter().map(|p| kind(p)).collect();
    kinds.sort();
    kinds.dedup();
    assert_eq!(kinds, ["cases", "objects", "refs", "stages"], "every kind of cache file is hit");
    for (i, p) in pick.iter().enumerate() {
        let mut b = std::fs::read(p).unwrap();
        match i % 5 {
            0 => b.truncate(b.len() / 2),
            1 => {
                let n = rng.below(b.len() as u64) as usize;
                b[n] ^= 1 << rng.below(8);
            }
            2 => b.clear(),
            3 => b = b"{\"key\": \"not this one\"}".to_vec(),
            _ => {
                // A changed digit keeps the JSON valid.
                if let Some(n) = b.iter().rposition(|c| c.is_ascii_digit()) {
                    b[n] = if b[n] == b'9' { b'0' } else { b[n] + 1 };
                } else {
                    b.push(b'x');
                }
            }
        }
        std::fs::write(p, b).unwrap();
    }
    std::fs::remove_dir_all(d.path().join("results")).unwrap();
    std::fs::remove_dir_all(d.path().join("figures")).unwrap();
    let o = d.run(&["run", "all"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    assert!(o.stderr().contains("damaged cache entry not used") || o.stderr().contains("corrupt"), "{}", o.all());
    same_set(&published(d.path()), &want, "after 50 corrupted cache files");
    // Repaired: the next run computes nothing.
    let o = d.run(&["run", "all"]);
    assert_eq!(String::from_utf8_lossy(&o.0.stdout).lines().filter(|l| l.ends_with(" fresh")).count(), 10, "{}", o.all());
}

/// Two concurrent `run all` on one cache and one results directory: both finish, the set is
/// consistent and identical to a lone run's.
#[test]
fn two_concurrent_runs_share_a_cache_and_results() {
    let (want, _) = reference(BASE);
    let d = Dir::new(BASE);
    let kids: Vec<_> =
        (0..2).map(|_| d.cmd(&["run", "all"]).stdout(std::process::Stdio::null()).stderr(std::process::Stdio::piped()).spawn().unwrap()).collect();
    for k in kids {
        let o = k.wait_with_output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    same_set(&published(d.path()), &want, "two concurrent runs");
    assert_eq!(d.run(&["status"]).code(), 0);
}

/// A tmpfs of `kib` KiB mounted at `dir`, unmounted on drop; None where mounting is not allowed.
struct Tmpfs(PathBuf);
impl Tmpfs {
    fn mount(dir: &Path, kib: u32) -> Option<Tmpfs> {
        std::fs::create_dir_all(dir).unwrap();
        let o = Command::new("mount").args(["-t", "tmpfs", "-o", &format!("size={kib}k"), "tmpfs"]).arg(dir).output();
        match o {
            Ok(o) if o.status.success() => Some(Tmpfs(dir.to_path_buf())),
            Ok(o) => {
                assert!(std::env::var_os("REPRO_REQUIRE_TMPFS").is_none(), "REPRO_REQUIRE_TMPFS is set (.ci/run) and no tmpfs can be mounted");
                eprintln!(
                    "SKIPPED: cannot mount a tmpfs here (needs root; REPRO_REQUIRE_TMPFS=1 makes this a failure): {}",
                    String::from_utf8_lossy(&o.stderr).trim()
                );
                None
            }
            Err(e) => {
                assert!(std::env::var_os("REPRO_REQUIRE_TMPFS").is_none(), "REPRO_REQUIRE_TMPFS is set (.ci/run) and no tmpfs can be mounted");
                eprintln!("SKIPPED: cannot run mount: {e}");
                None
            }
        }
    }
}
impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

/// A full disk stops the run at the first failed write, names the path and the directory kind
/// (cache or results), and publishes nothing; with space again, a rerun gives the same bytes.
#[test]
fn a_full_disk_stops_the_run_at_the_first_failed_write() {
    let (want, _) = reference(BASE);
    let d = Dir::new(BASE);
    // The cache of this design takes ~700 KiB: 256 KiB fills during the run.
    let Some(fs) = Tmpfs::mount(&d.path().join("small"), 256) else { return };
    let o = d.run(&["--cache-dir", "small/cache", "run", "all"]);
    assert_eq!(o.code(), 1, "{}", o.all());
    assert!(o.stderr().contains("cache I/O at small/cache/") && o.stderr().contains("No space left"), "{}", o.all());
    assert!(o.stderr().contains("nothing was published"), "{}", o.all());
    assert!(!d.path().join("results").exists() && !d.path().join("figures").exists(), "nothing may be published after a failed write");
    assert!(String::from_utf8_lossy(&o.0.stdout).contains("waiting for"), "the stages after the failure do not run: {}", o.all());
    drop(fs);
    // Results on the full disk: the message says so.
    let Some(fs) = Tmpfs::mount(&d.path().join("small"), 64) else { return };
    let o = d.run(&["--results-dir", "small/results", "run", "all"]);
    assert_eq!(o.code(), 1, "{}", o.all());
    assert!(o.stderr().contains("results I/O at small/results/") || o.stderr().contains("figures I/O at small/results/figures/"), "{}", o.all());
    assert!(!o.stderr().contains("cache I/O"), "{}", o.all());
    assert!(!o.stderr().contains("os error 28) at path") || o.stderr().matches("os error 28").count() == 1, "the cause is said once: {}", o.all());
    // What was written before the disk filled is not taken for a set.
    let s = d.run(&["--results-dir", "small/results", "status"]);
    assert_eq!(s.code(), 1, "{}", s.all());
    assert!(s.stderr().contains("published without a manifest.json"), "{}", s.all());
    drop(fs);
    let o = d.run(&["run", "all"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    same_set(&published(d.path()), &want, "after a full disk");
}

/// 60 malformed configurations: each is refused with exit code 2 before anything is written,
/// and its message names the key (in backticks).
#[test]
fn malformed_configurations_are_refused_naming_the_key() {
    let long = "x".repeat(5000);
    let long_name = format!("name = \"{long}\"");
    let table: Vec<(&str, String, &str)> = vec![
        // Syntax errors: the key of the line.
        ("spacing_m = 0.05", "spacing_m = 0.05.1".into(), "`road.spacing_m`: TOML parse error at line"),
        ("bands = 200", "bands = 200\nbands = 300".into(), "`road.bands`: TOML parse error at line"),
        ("span_m = 9.14", "span_m = 9.14 m".into(), "`bridges[0].span_m`: TOML parse error at line"),
        // Parse errors: the key path, the value, what is allowed.
        ("seed = 7", "seed = \"abc\"".into(), "`seed`: invalid type: string \"abc\", expected an integer"),
        ("seed = 7", "seed = -7".into(), "`seed`"),
        ("seed = 7", "seed = 1.5".into(), "`seed`"),
        ("replicates = 2", "replicates = 2.5".into(), "`design.replicates`: invalid type: floating point `2.5`, expected an integer in [0, 4294967295]"),
        ("replicates = 2", "replicates = \"two\"".into(), "`design.replicates`"),
        ("load_cases = [1]", "load_cases = [1.5]".into(), "`design.load_cases[0]`"),
        ("load_cases = [1]", "load_cases = [300]".into(), "`design.load_cases[0]`"),
        ("speeds_kmh = [60]", "speeds_kmh = 60".into(), "`design.speeds_kmh`"),
        ("speeds_kmh = [60]", "speeds_kmh = [\"60\"]".into(), "`design.speeds_kmh[0]`"),
        ("[\"good\", \"poor\"]", "[\"good\", \"excellent\"]".into(), "`design.road_classes[1]`: unknown variant `excellent`"),
        ("bands = 200", "bands = 2e2".into(), "`road.bands`"),
        ("static_correction = true", "static_correction = 1".into(), "`coupled.static_correction`: invalid type: integer `1`, expected true or false"),
        ("fit = \"moments\"", "fit = \"median\"".into(), "`statistics.fit`: unknown variant `median`"),
        ("[road]", "[road]\ncolour = \"red\"".into(), "`road.colour`: unknown field `colour`"),
        ("[modes]", "[modes]\ncut_off_hz = 1".into(), "`modes.cut_off_hz`: unknown field"),
        ("[design]", "[design]\nbridges = [1]".into(), "`design.bridges`: unknown field"),
        ("span_m = 9.14", "span_m = 9.14\nspan_x = 1".into(), "`bridges[0].span_x`: unknown field"),
        ("bands = 200\n", String::new(), "`road.bands`: missing field `bands`"),
        ("dt_s = 0.002\n", String::new(), "`coupled.dt_s`: missing field `dt_s`"),
        ("x_m = 1.698", "x_m = \"front\"".into(), "`vehicle.axles[0].x_m`"),
        ("mode_shapes_bridge = 1", "mode_shapes_bridge = -1".into(), "`figures.mode_shapes_bridge`"),
        ("[figures]", "[limits]\nmax_dofs = \"many\"\n[figures]".into(), "`limits.max_dofs`"),
        // Duplicates and the two bridge lists.
        ("speeds_kmh = [60]", "speeds_kmh = [60, 60]".into(), "`design.speeds_kmh` = 60: appears twice"),
        ("speeds_kmh = [60]", "speeds_kmh = [60, 90, 60.0]".into(), "`design.speeds_kmh` = 60: appears twice (positions 0 and 2)"),
        ("load_cases = [1]", "load_cases = [1, 1]".into(), "`design.load_cases` = 1: appears twice"),
        ("[\"good\", \"poor\"]", "[\"good\", \"poor\", \"good\"]".into(), "`design.road_classes` = good: appears twice"),
        ("main_bridges = [1]", "main_bridges = [1, 1]".into(), "`design.main_bridges` = 1: appears twice"),
        ("validation_bridges = []", "validation_bridges = [1]".into(), "`design.validation_bridges` = 1: is also in design.main_bridges"),
        // The model's own limits.
        ("girders = 5", "girders = 1".into(), "`bridges[0].girders` = 1: must be an integer in [2, 50]"),
        ("girders = 5", "girders = 51".into(), "`bridges[0].girders` = 51"),
        ("element_length_m = 1.5", "element_length_m = 0.001".into(), "`bridges[0].element_length_m` = 0.001: too fine"),
        ("element_width_m = 1.1", "element_width_m = 0.0005".into(), "`bridges[0].element_width_m` = 0.0005: too fine"),
        ("element_length_m = 1.5", "element_length_m = 0.0".into(), "`bridges[0].element_length_m` = 0"),
        // A bridge outside the design is solved when a design bridge is calibrated like it.
        ("calibrate_f1_hz = 15.51", "calibrate_like = 2\n[[bridges]]\nid = 2\nspan_m = 9.14\ngirder_type = \"II\"\nintermediate_diaphragms = 0\ncalibrate_f1_hz = 15.51\nelement_length_m = 0.001".into(), "`bridges[1].element_length_m` = 0.001: too fine"),
        ("element_length_m = 1.5", "element_length_m = 4.0".into(), "`bridges[0].element_length_m` = 4: too coarse"),
        ("dt_s = 0.002", "dt_s = 1e-7".into(), "`coupled.dt_s` = 1e-7: too fine"),
        ("dt_s = 0.002", "dt_s = -0.002".into(), "`coupled.dt_s` = -0.002"),
        ("[figures]", "[limits]\nmax_dofs = 10\n[figures]".into(), "`limits.max_dofs` = 10"),
        ("[figures]", "[limits]\nmax_steps_per_crossing = nan\n[figures]".into(), "`limits.max_steps_per_crossing` = NaN"),
        ("[figures]", "[limits]\nmax_steps_per_crossing = 1000\n[figures]".into(), "`coupled.dt_s` = 0.002: too fine"),
        // Bounded strings.
        ("name = \"HS20-44\"", long_name.clone(), "`vehicle.name` = \"xxxxxxxx"),
        ("name = \"HS20-44\"", "name = \"  \"".into(), "`vehicle.name` = \"  \": must be a label"),
        ("name = \"tractor\"", format!("name = \"{long}\""), "`vehicle.bodies[0].name`"),
        ("name = \"front\"", "name = \"drive\"".into(), "`vehicle.axles[1].name` = \"drive\": axle names must be unique"),
        ("convention = \"omega-table\"", format!("convention = \"{long}\""), "`road.convention` = \"xxxx"),
        ("history_case = \"b1-lc1-v60-good-r1\"", format!("history_case = \"{long}\""), "`coupled.history_case`"),
        // statistics.level: one message for both sides.
        ("level = 0.99", "level = 1".into(), "`statistics.level` = 1: must be a finite number in (0, 1)"),
        ("level = 0.99", "level = -0.5".into(), "`statistics.level` = -0.5: must be a finite number in (0, 1)"),
        ("level = 0.99", "level = nan".into(), "`statistics.level` = NaN: must be a finite number in (0, 1)"),
        // Other ranges.
        ("n2_cycle_per_m = 3.0", "n2_cycle_per_m = inf".into(), "`road.n2_cycle_per_m` = inf"),
        ("replicates = 2", "replicates = 0".into(), "`design.replicates` = 0"),
        ("intervals = 10", "intervals = 3".into(), "`statistics.intervals` = 3"),
        ("modes_shown = 4", "modes_shown = 0".into(), "`figures.modes_shown` = 0"),
        ("poisson = 0.2", "poisson = 0.5".into(), "`bridges[0].poisson` = 0.5"),
        ("mass_kg = 2612.0", "mass_kg = 0.0".into(), "`vehicle.bodies[0].mass_kg` = 0"),
        ("history_case = \"b1-lc1-v60-good-r1\"", "history_case = \"b1-lc1-v30-good-r1\"".into(), "`coupled.history_case` = \"b1-lc1-v30-good-r1\""),
        ("cutoff_hz = 40.0", "cutoff_hz = -1.0".into(), "`modes.cutoff_hz` = -1"),
    ];
    assert!(table.len() >= 50, "{}", table.len());
    for (from, to, want) in &table {
        assert!(BASE.contains(from), "test table: {from:?} not in the config");
        let d = Dir::new(&BASE.replacen(from, to, 1));
        let o = d.run(&["run", "all"]);
        assert_eq!(o.code(), 2, "{to:.80}: {}", o.all());
        assert!(o.stderr().contains(want), "{to:.80}: expected {want:?} in\n{:.2000}", o.all());
        assert!(o.stderr().len() < 2000, "{to:.80}: the message is bounded: {} bytes", o.stderr().len());
        let left: Vec<_> = std::fs::read_dir(d.path()).unwrap().flatten().map(|e| e.file_name()).collect();
        assert_eq!(left, vec![std::ffi::OsString::from("pipeline.toml")], "{to:.80}: nothing may be written");
    }
    // A 5 MB name is named and bounded; a 20 MB file is refused before it is parsed.
    let d = Dir::new(&BASE.replacen("name = \"HS20-44\"", &format!("name = \"{}\"", "x".repeat(5_000_000)), 1));
    let o = d.run(&["run", "all"]);
    assert_eq!(o.code(), 2, "{:.500}", o.all());
    assert!(
        o.stderr().contains("`vehicle.name` = \"xxx") && o.stderr().contains("(this one has 5000000)") && o.stderr().len() < 500,
        "{:.500}",
        o.all()
    );
    let d = Dir::new(&BASE.replacen("name = \"HS20-44\"", &format!("name = \"{}\"", "x".repeat(20_000_000)), 1));
    let o = d.run(&["run", "all"]);
    assert_eq!(o.code(), 2, "{:.500}", o.all());
    assert!(o.stderr().contains("`(file)` = 200") && o.stderr().contains("at most 16777216 bytes"), "{:.500}", o.all());
}

/// The modes do not read the master seed: `modes.parquet`, `modes_f1.parquet` and the mode
/// shapes themselves (the `deck_b1` artifact in the cache) are the same bytes for two seeds.
#[test]
fn modes_are_the_same_bytes_for_every_seed() {
    let outputs = |d: &Dir| -> BTreeMap<String, String> {
        let entries = files(&d.path().join("cache/stages/modes"));
        assert_eq!(entries.len(), 1);
        let e: serde_json::Value = serde_json::from_slice(&std::fs::read(&entries[0]).unwrap()).unwrap();
        e["outputs"].as_array().unwrap().iter().map(|o| (o["name"].as_str().unwrap().to_string(), o["hash"].as_str().unwrap().to_string())).collect()
    };
    let a = Dir::new(BASE);
    let b = Dir::new(&BASE.replace("seed = 7", "seed = 987654321"));
    for d in [&a, &b] {
        let o = d.run(&["run", "modes"]);
        assert_eq!(o.code(), 0, "{}", o.all());
    }
    for f in ["results/modes.parquet", "results/modes_f1.parquet"] {
        assert!(std::fs::read(a.path().join(f)).unwrap() == std::fs::read(b.path().join(f)).unwrap(), "{f} depends on the seed");
    }
    let (oa, ob) = (outputs(&a), outputs(&b));
    assert!(oa.contains_key("deck_b1"), "{oa:?}");
    assert_eq!(oa, ob, "the modal artifacts depend on the seed");
}

/// A log of a run shows each stage as it finishes, redirected or not: the first stage's line is
/// read while the run is still going.
#[test]
fn a_redirected_run_prints_each_stage_as_it_finishes() {
    let d = Dir::new(&BASE.replace("replicates = 2", "replicates = 60"));
    let mut child = d.cmd(&["run", "all"]).stdout(std::process::Stdio::piped()).stderr(std::process::Stdio::null()).spawn().unwrap();
    let mut out = std::io::BufReader::new(child.stdout.take().unwrap());
    let mut first = String::new();
    std::io::BufRead::read_line(&mut out, &mut first).unwrap();
    let running = child.try_wait().unwrap().is_none();
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut out, &mut rest).unwrap();
    assert!(child.wait().unwrap().success());
    assert!(first.starts_with("modes         computed"), "{first}");
    assert!(running, "the run had ended when its first line was read: the lines came at the end ({first}{rest})");
    assert!(rest.contains("coupled       computed") && rest.contains("report        computed"), "{rest}");
}

/// After a first publish killed half way, `status` names every file it wrote: the figures too.
#[test]
fn status_after_an_interrupted_first_publish_names_the_figures_too() {
    let d = Dir::new(BASE);
    // The figures publish last (they read the report's bootstrap): 26 files reach them.
    let o = Out(d.cmd(&["run", "all"]).env("REPRO_TEST_PUBLISH_ABORT_AFTER", "26").output().unwrap());
    assert_ne!(o.code(), 0, "{}", o.all());
    let written: Vec<String> = ["results", "figures"]
        .iter()
        .flat_map(|w| std::fs::read_dir(d.path().join(w)).into_iter().flatten().flatten())
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| !n.starts_with('.'))
        .collect();
    assert!(written.iter().any(|n| n.ends_with(".png")) && !written.iter().any(|n| n == "manifest.json"), "{written:?}");
    let s = d.run(&["status"]);
    assert_eq!(s.code(), 1, "{}", s.all());
    for n in &written {
        assert!(s.all().contains(n.as_str()), "{n} is not named: {}", s.all());
    }
}

/// Two configurations published into two results directories of one folder: each directory
/// owns its figures (inside it), so neither overwrites the other's, and each set is consistent
/// (`status` exit 0) with its own figures. The paper's layout (`results` beside `figures`)
/// stays.
#[test]
fn two_results_directories_in_one_folder_keep_their_own_figures() {
    let d = Dir::new(BASE);
    d.write("b.toml", &BASE.replace("seed = 7", "seed = 8"));
    let a = d.run(&["--results-dir", "resA", "run", "all"]);
    assert_eq!(a.code(), 0, "{}", a.all());
    let b = d.run(&["--config", "b.toml", "--results-dir", "resB", "run", "all"]);
    assert_eq!(b.code(), 0, "{}", b.all());
    assert!(!d.path().join("figures").exists(), "no shared figures folder beside resA and resB");
    let figs = |r: &str| files(&d.path().join(r).join("figures"));
    assert!(!figs("resA").is_empty() && figs("resA").len() == figs("resB").len());
    let differs = figs("resA").iter().zip(figs("resB")).any(|(x, y)| std::fs::read(x).unwrap() != std::fs::read(y).unwrap());
    assert!(differs, "two seeds draw different figures");
    for (config, r) in [("pipeline.toml", "resA"), ("b.toml", "resB")] {
        let s = d.run(&["--config", config, "--results-dir", r, "status"]);
        assert_eq!(s.code(), 0, "{r}: {}", s.all());
        let page = String::from_utf8(std::fs::read(d.path().join(r).join("index.html")).unwrap()).unwrap();
        assert!(page.contains("src=\"figures/fig") && !page.contains("src=\"../figures/"), "{r}'s page shows its own figures");
    }
    let o = d.run(&["run", "all"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    assert!(d.path().join("figures").is_dir() && d.path().join("results").is_dir(), "the default layout: figures beside results");
}
