//! Scale-out: `run --shard K/N` over one cache, `repro slurm`, and the shared-cache assumptions
//! the cluster relies on (atomic entries, verified reads), on the real binary and store.

use std::collections::BTreeSet;

use std::path::Path;

use std::process::Command;

use crate::common::{files, Dir, Out};

use repro::engine::store::Lookup;
use repro::engine::Store;

/// configs/reduced.toml: 2 bridges, 2 load cases, 2 speeds, 2 classes, 3 replicates.
const CASES: usize = 48;
/// The coupled stage's batch: the crossings of one bridge, load case and speed (2 classes x 3
/// replicates); shards take whole batches.
const BATCH: usize = 6;

/// Its text, with `base` made absolute (the tests write it into a temporary directory).
fn reduced() -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("configs/reduced.toml")).unwrap();
    assert!(text.contains("base = \"../pipeline.toml\""));
    text.replace("base = \"../pipeline.toml\"", &format!("base = {:?}", root.join("pipeline.toml").display().to_string()))
}

/// From the `coupled` line of a shard run: (computed, cached, in this shard, in all).
fn shard_counts(o: &Out) -> (usize, usize, usize, usize) {
    let line = o.stdout().lines().find(|l| l.starts_with("coupled ")).unwrap_or_else(|| panic!("no coupled line: {}", o.all())).to_string();
    let num = |after: &str| -> usize {
        let i = line.find(after).unwrap_or_else(|| panic!("`{after}` not in `{line}`"));
        let tail = &line[..i];
        tail.rsplit(|c: char| !c.is_ascii_digit()).find(|s| !s.is_empty()).unwrap().parse().unwrap()
    };
    (num(" cases computed"), num(" cached"), num(" in this shard"), num(" in all"))
}

fn case_files(d: &Dir) -> BTreeSet<String> {
    files(&d.path().join("cache/cases/coupled"))
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().to_string())
        .filter(|n| !n.starts_with(".tmp"))
        .collect()
}

/// Every published Parquet, PNG and REPORT.md, by path relative to the directory.
fn published(root: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = [root.join("results"), root.join("figures")]
        .iter()
        .flat_map(|d| files(d))
        .filter(|p| p.file_name().is_some_and(|n| n != "manifest.json"))
        .map(|p| (p.strip_prefix(root).unwrap().display().to_string(), std::fs::read(&p).unwrap()))
        .collect();
    v.sort();
    v
}

#[test]
fn shards_fill_the_cache_and_a_plain_run_only_assembles_the_same_bytes() {
    let d = Dir::new(&reduced());
    let mut computed = 0;
    let mut counts = Vec::new();
    for k in 1..=3 {
        let o = d.run(&["--jobs", "2", "run", "all", "--shard", &format!("{k}/3")]);
        assert_eq!(o.code(), 0, "{}", o.all());
        let (c, cached, mine, all) = shard_counts(&o);
        assert_eq!((cached, all), (0, CASES), "shard {k}: {}", o.all());
        // Whole batches: 8 batches of 6 over 3 shards, LPT: 18, 18, 12.
        assert_eq!(mine % BATCH, 0, "shard {k} split a batch: {}", o.all());
        assert_eq!(c, mine);
        computed += c;
        counts.push(mine);
        for downstream in ["impact", "distribution", "confidence", "figures", "report"] {
            assert!(o.stdout().lines().any(|l| l.starts_with(&format!("{downstream:<13} waiting for "))), "{}", o.all());
        }
    }
    assert_eq!(computed, CASES, "every case computed exactly once over the shards");
    assert!(counts.iter().max().unwrap() - counts.iter().min().unwrap() <= BATCH, "balanced within one batch: {counts:?}");
    assert!(!d.path().join("results").exists(), "a shard publishes nothing");
    assert!(!d.path().join("cache/stages/coupled").exists(), "no stage entry for a partial stage");
    // A shard run again finds its cases cached.
    let o = d.run(&["run", "coupled", "--shard", "2/3"]);
    assert_eq!(shard_counts(&o), (0, counts[1], counts[1], CASES), "{}", o.all());

    let o = d.run(&["status"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    assert!(o.stdout().lines().any(|l| l.starts_with("coupled ") && l.ends_with(&format!("[cases: {CASES} / {CASES} cached]"))), "{}", o.all());
    let o = d.run(&["run", "all"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    assert!(o.stdout().contains(&format!("(0 of {CASES} cases computed, {CASES} cached)")), "{}", o.all());
    let o = d.run(&["status"]);
    assert!(o.stdout().lines().any(|l| l.starts_with("coupled ") && l.contains("fresh [cases: 48 / 48 cached]")), "{}", o.all());

    let plain = Dir::new(&reduced());
    let o = plain.run(&["run", "all"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    let (a, b) = (published(d.path()), published(plain.path()));
    assert!(a.len() > 15, "{:?}", a.iter().map(|x| &x.0).collect::<Vec<_>>());
    assert_eq!(a.iter().map(|x| &x.0).collect::<Vec<_>>(), b.iter().map(|x| &x.0).collect::<Vec<_>>());
    for ((name, x), (_, y)) in a.iter().zip(&b) {
        assert!(x == y, "{name} differs between the sharded and the plain run");
    }
}

#[test]
fn status_counts_cases_of_a_partly_sharded_stage() {
    let d = Dir::new(&reduced());
    assert_eq!(d.run(&["run", "all", "--shard", "1/4"]).code(), 0);
    let o = d.run(&["status"]);
    let line = o.stdout().lines().find(|l| l.starts_with("coupled ")).unwrap().to_string();
    assert!(line.contains("missing") && line.ends_with(&format!("[cases: {} / {CASES} cached]", CASES / 4)), "{}", o.all());
    // Nothing was computed by status.
    assert_eq!(case_files(&d).len(), CASES / 4);
}

#[test]
fn shard_membership_does_not_depend_on_the_thread_count() {
    let (a, b) = (Dir::new(&reduced()), Dir::new(&reduced()));
    assert_eq!(a.run(&["--jobs", "1", "run", "coupled", "--shard", "2/5"]).code(), 0);
    assert_eq!(b.run(&["--jobs", "2", "run", "coupled", "--shard", "2/5"]).code(), 0);
    let (ka, kb) = (case_files(&a), case_files(&b));
    // 8 whole batches of 6 over 5 shards: 12 or 6 crossings each.
    assert!(ka.len() % BATCH == 0 && (BATCH..=2 * BATCH).contains(&ka.len()), "{}", ka.len());
    assert_eq!(ka, kb);
}

#[test]
fn bad_shards_are_refused_with_exit_2_and_nothing_written() {
    let d = Dir::new(&reduced());
    for (arg, says) in
        [("0/4", "K = 0 is not in 1..=4"), ("5/4", "K = 5 is not in 1..=4"), ("1/0", "at least 1"), ("3", "not K/N"), ("a/b", "not K/N")]
    {
        let o = d.run(&["run", "all", "--shard", arg]);
        assert_eq!(o.code(), 2, "{arg}: {}", o.all());
        assert!(o.all().contains(says) && o.all().contains("--shard"), "{arg}: {}", o.all());
    }
    let o = d.run(&["run", "all", "--shard", "1/2", "--dry-run"]);
    assert_eq!(o.code(), 2, "{}", o.all());
    assert!(!d.path().join("cache").exists());
}

#[test]
fn slurm_writes_an_array_and_an_assembly_job_with_absolute_paths() {
    let d = Dir::new(&reduced());
    let o = d.run(&["slurm", "--shards", "4", "--partition", "short", "--time", "00:20:00", "--cpus-per-task", "8", "--out", "jobs"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    let root = std::fs::canonicalize(d.path()).unwrap();
    let shards = std::fs::read_to_string(d.path().join("jobs/shards.sh")).unwrap();
    let assemble = std::fs::read_to_string(d.path().join("jobs/assemble.sh")).unwrap();
    let prepare = std::fs::read_to_string(d.path().join("jobs/prepare.sh")).unwrap();
    assert!(prepare.trim_end().ends_with(" run modes profiles"), "{prepare}");
    for want in [
        "#SBATCH --array=1-4",
        "#SBATCH --cpus-per-task=8",
        "#SBATCH --time=00:20:00",
        "#SBATCH --partition=short",
        "--jobs \"${SLURM_CPUS_PER_TASK:-1}\" run all --shard \"${SLURM_ARRAY_TASK_ID}/4\"",
    ] {
        assert!(shards.contains(want), "{want}:\n{shards}");
    }
    for p in ["pipeline.toml", "cache", "results", "figures"] {
        let abs = format!("'{}'", root.join(p).display());
        assert!(shards.contains(&abs) && assemble.contains(&abs), "{abs}:\n{shards}\n{assemble}");
    }
    assert!(assemble.contains(" run all\n") && assemble.trim_end().ends_with(" verify"), "{assemble}");
    assert!(
        o.stdout().contains("--dependency=afterok:")
            && o.stdout().contains(&shards)
            && o.stdout().contains(&assemble)
            && o.stdout().contains(&prepare),
        "{}",
        o.all()
    );
    for (args, says) in [
        (vec!["--shards", "0"], "--shards 0"),
        (vec!["--time", "90"], "--time `90`"),
        (vec!["--cpus-per-task", "0"], "--cpus-per-task 0"),
        (vec!["--tasks", "5"], "--tasks `5`"),
        (vec!["--partition", "a b"], "--partition `a b`"),
    ] {
        let o = d.run(&[&["slurm"][..], &args].concat());
        assert_eq!(o.code(), 2, "{args:?}: {}", o.all());
        assert!(o.all().contains(says), "{args:?}: {}", o.all());
    }
}

/// A stand-in sbatch in `d/bin`: records its arguments in `d/sbatch.log` and answers like
/// `sbatch --parsable` (job ids 101, 102, ..., each followed by `suffix`, e.g. ";cluster").
/// The log's path and a PATH that finds it first.
#[cfg(unix)]
fn fake_sbatch(d: &Dir, suffix: &str) -> (std::path::PathBuf, String) {
    use std::os::unix::fs::PermissionsExt;
    let bin = d.path().join("bin");
    std::fs::create_dir(&bin).unwrap();
    let log = d.path().join("sbatch.log");
    let fake = format!("#!/bin/sh\necho \"$@\" >> '{}'\nn=$(wc -l < '{}')\necho \"$((100 + n)){suffix}\"\n", log.display(), log.display());
    std::fs::write(bin.join("sbatch"), fake).unwrap();
    std::fs::set_permissions(bin.join("sbatch"), std::fs::Permissions::from_mode(0o755)).unwrap();
    (log, format!("{}:{}", bin.display(), std::env::var("PATH").unwrap_or_default()))
}

#[cfg(unix)]
#[test]
fn slurm_submit_chains_the_assembly_job_after_the_array() {
    let d = Dir::new(&reduced());
    let (log, path) = fake_sbatch(&d, ";cluster");
    let run = |args: &[&str]| Out(Command::new(env!("CARGO_BIN_EXE_repro")).args(args).current_dir(d.path()).env("PATH", &path).output().unwrap());
    let o = run(&["slurm", "--shards", "3", "--submit"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    assert!(
        o.stdout().contains("prepare_job=101 ") && o.stdout().contains("shards_job=102 ") && o.stdout().contains("assembly_job=103 "),
        "{}",
        o.all()
    );
    let o = run(&["slurm", "--shards", "3", "--tasks", "2", "--submit"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    let calls = std::fs::read_to_string(&log).unwrap();
    let lines: Vec<&str> = calls.lines().collect();
    assert_eq!(lines.len(), 5, "{calls}");
    assert!(lines[0].starts_with("--parsable ") && lines[0].ends_with("slurm/prepare.sh"), "{calls}");
    assert!(lines[1].starts_with("--parsable --dependency=afterok:101 ") && lines[1].ends_with("slurm/shards.sh"), "{calls}");
    assert!(lines[2].starts_with("--parsable --dependency=afterok:102 ") && lines[2].ends_with("slurm/assemble.sh"), "{calls}");
    // A resubmission of one task: no prepare job; the assembly waits for the new array job.
    assert!(lines[3].starts_with("--parsable --array=2 ") && lines[3].ends_with("slurm/shards.sh"), "{calls}");
    assert!(lines[4].starts_with("--parsable --dependency=afterok:104 "), "{calls}");
}

#[test]
fn concurrent_writers_and_readers_of_one_key_never_see_a_partial_entry() {
    // The shared-filesystem contract the cluster relies on, on this filesystem: writers of one
    // key (two shards, or a shard and its resubmission) write identical bytes through a
    // temporary file and a rename; a reader sees nothing or a whole entry that verifies.
    let dir = tempfile::tempdir().unwrap();
    let store = Store::new(dir.path());
    let key = "5a".repeat(32);
    let result = serde_json::json!({ "rd_m": (0..2000).map(|i| i as f64 * 1.25e-4).collect::<Vec<f64>>() });
    let blob: Vec<u8> = (0..200_000u32).map(|i| (i % 251) as u8).collect();
    std::thread::scope(|s| {
        for _ in 0..4 {
            s.spawn(|| {
                for _ in 0..50 {
                    store.put_case("coupled", &key, "b1-lc1-v60-good-r1", result.clone()).unwrap();
                    store.put_object(&blob).unwrap();
                }
            });
        }
        for _ in 0..2 {
            s.spawn(|| {
                let mut hits = 0;
                for _ in 0..400 {
                    match store.get_case("coupled", &key) {
                        Lookup::Hit(e) => {
                            assert_eq!(e.result, result);
                            hits += 1;
                        }
                        Lookup::Miss => {}
                        Lookup::Corrupt(why) => panic!("a reader saw a partial entry: {why}"),
                    }
                }
                hits
            });
        }
    });
    let Lookup::Hit(e) = store.get_case("coupled", &key) else { panic!("the entry must be there") };
    assert_eq!(e.result, result);
    let hash = repro::engine::key::content_hash(&blob);
    assert_eq!(store.get_object(&hash).unwrap(), blob);
}

#[test]
fn a_writer_killed_before_its_rename_leaves_nothing_visible() {
    // What a cancelled shard leaves: temporary files, never an entry under a key.
    let dir = tempfile::tempdir().unwrap();
    let store = Store::new(dir.path());
    let key = "7c".repeat(32);
    let tmpdir = dir.path().join("cases/coupled").join(&key[..2]);
    std::fs::create_dir_all(&tmpdir).unwrap();
    std::fs::write(tmpdir.join(".tmp-killed"), br#"{"key":"7c7c"#).unwrap();
    assert!(matches!(store.get_case("coupled", &key), Lookup::Miss));
    // A truncated entry under its real name (a filesystem that broke the rename contract) is
    // refused, never used.
    std::fs::write(tmpdir.join(format!("{key}.json")), br#"{"key":"7c"#).unwrap();
    assert!(matches!(store.get_case("coupled", &key), Lookup::Corrupt(_)));
    store.put_case("coupled", &key, "c", serde_json::json!([1.5])).unwrap();
    assert!(matches!(store.get_case("coupled", &key), Lookup::Hit(_)));
}

#[cfg(unix)]
#[test]
fn slurm_runs_a_study_as_two_arrays_and_an_assembly() {
    let d = Dir::new(&reduced());
    d.write(
        "small.toml",
        "base = \"pipeline.toml\"\n[morris]\ntrajectories = 2\n[[factor]]\nname = \"d\"\nkeys = [\"coupled.damping_ratio\"]\nlo = 0.01\nhi = 0.04\nsource = \"t\"\n",
    );
    let o = d.run(&["slurm", "--study", "small.toml", "--shards", "3", "--out", "jobs"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    let root = std::fs::canonicalize(d.path()).unwrap();
    let read = |n: &str| std::fs::read_to_string(d.path().join("jobs").join(n)).unwrap();
    let (morris, later, assemble) = (read("study-morris.sh"), read("study-later.sh"), read("study-assemble.sh"));
    let file = format!("study '{}'", root.join("small.toml").display());
    for (script, phase) in [(&morris, "morris"), (&later, "later")] {
        assert!(script.contains("#SBATCH --array=1-3"), "{script}");
        assert!(script.contains(&format!("{file} --phase {phase} --task \"${{SLURM_ARRAY_TASK_ID}}/3\"")), "{script}");
    }
    assert!(assemble.trim_end().ends_with(&file) && !assemble.contains("--array"), "{assemble}");
    assert!(morris.contains(&format!("'{}'", root.join("cache").display())), "{morris}");
    // Submitted: the later array after every Morris task, the assembly after every later task.
    let (log, path) = fake_sbatch(&d, "");
    let o = Out(Command::new(env!("CARGO_BIN_EXE_repro"))
        .args(["slurm", "--study", "small.toml", "--shards", "3", "--submit"])
        .current_dir(d.path())
        .env("PATH", &path)
        .output()
        .unwrap());
    assert_eq!(o.code(), 0, "{}", o.all());
    let calls = std::fs::read_to_string(&log).unwrap();
    let lines: Vec<&str> = calls.lines().collect();
    assert_eq!(lines.len(), 3, "{calls}");
    assert!(lines[0].starts_with("--parsable ") && lines[0].ends_with("slurm/study-morris.sh"), "{calls}");
    assert!(lines[1].starts_with("--parsable --dependency=afterok:101 ") && lines[1].ends_with("slurm/study-later.sh"), "{calls}");
    assert!(lines[2].starts_with("--parsable --dependency=afterok:102 ") && lines[2].ends_with("slurm/study-assemble.sh"), "{calls}");
    // A bad study file is refused before any script is written.
    d.write("bad.toml", "base = \"pipeline.toml\"\n[morris]\ntrajectories = 2\n");
    let o = d.run(&["slurm", "--study", "bad.toml", "--out", "bad-jobs"]);
    assert_eq!(o.code(), 2, "{}", o.all());
    assert!(!d.path().join("bad-jobs").exists());
}
