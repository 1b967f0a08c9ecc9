//! The code fingerprints: sound against what rustc read, and following exactly the crates, the
//! locked versions and the compiler each stage links.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use repro_fingerprint::{derive, Facts};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The facts of this checkout, as the build script gathers them (the compiler and build
/// settings stand for themselves here).
fn facts() -> Facts {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = std::process::Command::new(cargo)
        .args(["metadata", "--format-version", "1", "--no-deps", "--offline", "--manifest-path"])
        .arg(root().join("Cargo.toml"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    Facts {
        metadata: serde_json::from_slice(&out.stdout).unwrap(),
        lock: std::fs::read_to_string(root().join("Cargo.lock")).unwrap(),
        compiler: "rustc 1.95.0 (59807616e 2026-04-14)\nhost: x86_64-unknown-linux-gnu".into(),
        build: "PROFILE=release".into(),
    }
}

fn disk(p: &Path) -> std::io::Result<Vec<u8>> {
    std::fs::read(p)
}

type Table = BTreeMap<String, BTreeMap<String, String>>;

/// The stages whose package's entries differ between two tables.
fn stale(a: &Table, b: &Table) -> BTreeSet<&'static str> {
    let pipeline = repro::stages::pipeline();
    pipeline
        .ids()
        .into_iter()
        .filter(|id| {
            let pkg = pipeline.stage(id).unwrap().package();
            a.get(pkg).unwrap_or_else(|| panic!("no package {pkg}")) != b.get(pkg).unwrap()
        })
        .collect()
}

const ALL: [&str; 8] = ["modes", "profiles", "coupled", "impact", "distribution", "confidence", "figures", "report"];
const STATISTICS: [&str; 5] = ["impact", "distribution", "confidence", "figures", "report"];

/// The compiled-in table is the one the facts of this checkout give: the build derived it.
#[test]
fn the_built_table_is_this_checkouts() {
    let built = repro::fingerprints::PACKAGES;
    let want = derive(&facts(), &disk).unwrap();
    assert_eq!(built.len(), want.len());
    for (pkg, entries) in built {
        let w = &want[*pkg];
        let files = |m: &mut dyn Iterator<Item = (&str, &str)>| {
            m.filter(|(k, _)| !matches!(*k, "compiler" | "build")).map(|(k, v)| (k.to_string(), v.to_string())).collect::<BTreeMap<_, _>>()
        };
        assert_eq!(
            files(&mut entries.iter().copied()),
            files(&mut w.iter().map(|(k, v)| (k.as_str(), v.as_str()))),
            "{pkg}: rebuild (the table is from another checkout)"
        );
        assert!(entries.iter().any(|(k, v)| *k == "compiler" && v.starts_with("rustc ")), "{pkg}");
    }
}

/// An edit of one crate's file makes stale exactly the stages whose package links that crate.
#[test]
fn an_edit_reruns_exactly_the_stages_that_link_the_crate() {
    let f = facts();
    let base = derive(&f, &disk).unwrap();
    let edited = |file: &'static str| {
        let target = root().join(file);
        derive(&f, &move |p: &Path| if p == target { Ok(b"// edited".to_vec()) } else { std::fs::read(p) }).unwrap()
    };
    let set = |v: &[&'static str]| v.iter().copied().collect::<BTreeSet<_>>();
    // The road: profiles and coupled (and the statistics, which link everything), not modes.
    let road = edited("crates/road/src/psd.rs");
    assert_eq!(stale(&base, &road), set(&["profiles", "coupled", "impact", "distribution", "confidence", "figures", "report"]));
    // The bridge: every stage (the configuration's bridge table links it).
    assert_eq!(stale(&base, &edited("crates/bridge/src/eigen.rs")), set(&ALL));
    // The statistics and the application: the statistics stages only.
    assert_eq!(stale(&base, &edited("crates/stats/src/chisq.rs")), set(&STATISTICS));
    assert_eq!(stale(&base, &edited("src/cli/show.rs")), set(&STATISTICS));
    assert_eq!(stale(&base, &edited("data/paper.toml")), set(&STATISTICS));
    // The vehicle: not modes.
    assert!(!stale(&base, &edited("crates/vehicle/src/truck.rs")).contains("modes"));
    // The coupled stage's own file: coupled and the application (which links it).
    assert_eq!(
        stale(&base, &edited("crates/stage-coupled/src/lib.rs")),
        set(&["coupled", "impact", "distribution", "confidence", "figures", "report"])
    );
    // The entry names the file.
    assert!(road["repro-stage-coupled"].contains_key("file crates/road/src/psd.rs"));
}

/// A lockfile change of a crate only the statistics link leaves the crossings fresh.
#[test]
fn a_locked_version_of_statrs_reruns_only_the_statistics() {
    let mut f = facts();
    let base = derive(&f, &disk).unwrap();
    let (name, version) =
        ("name = \"statrs\"\nversion = \"", base["repro"].keys().find_map(|k| k.strip_prefix("crate statrs ")).unwrap().to_string());
    let at = f.lock.find(&format!("{name}{version}\"")).expect("statrs is locked");
    let entry_end = f.lock[at..].find("\n\n").map_or(f.lock.len(), |e| at + e);
    let entry = f.lock[at..entry_end].to_string();
    let other: String = entry
        .lines()
        .map(|l| {
            if l.starts_with("version = ") {
                "version = \"0.19.0\"".to_string()
            } else if l.starts_with("checksum = ") {
                format!("checksum = \"{}\"", "0".repeat(64))
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    f.lock = f.lock.replacen(&entry, &other, 1);
    let changed = derive(&f, &disk).unwrap();
    assert_eq!(stale(&base, &changed), STATISTICS.iter().copied().collect());
    assert!(changed["repro"].contains_key("crate statrs 0.19.0") && !changed["repro"].contains_key(&format!("crate statrs {version}")));
    for pkg in ["repro-stage-modes", "repro-stage-profiles", "repro-stage-coupled"] {
        assert!(!base[pkg].keys().any(|k| k.starts_with("crate statrs")), "{pkg} links statrs");
    }
}

/// Another compiler, or another profile, makes every stage stale.
#[test]
fn the_compiler_and_the_build_settings_rerun_every_stage() {
    let mut f = facts();
    let base = derive(&f, &disk).unwrap();
    f.compiler = "rustc 1.96.0 (0000000 2026-06-01)\nhost: x86_64-unknown-linux-gnu".into();
    assert_eq!(stale(&base, &derive(&f, &disk).unwrap()), ALL.iter().copied().collect());
    let mut g = facts();
    g.build = "PROFILE=debug".into();
    assert_eq!(stale(&base, &derive(&g, &disk).unwrap()), ALL.iter().copied().collect());
}

/// Sound against the compiler: every file rustc read to build a workspace library (its
/// dep-info, `.d`, beside the test binaries) is in that package's fingerprint, included files
/// and `#[path]` modules too.
#[test]
fn every_file_rustc_read_for_a_library_is_in_its_fingerprint() {
    let deps = std::env::current_exe().unwrap().parent().unwrap().to_path_buf();
    let table = derive(&facts(), &disk).unwrap();
    let mut newest: BTreeMap<String, (std::time::SystemTime, PathBuf)> = BTreeMap::new();
    for e in std::fs::read_dir(&deps).unwrap().flatten() {
        let p = e.path();
        let Some(name) = p.file_name().and_then(|n| n.to_str()).map(str::to_string) else { continue };
        let Some(stem) = name.strip_suffix(".d") else { continue };
        let Some((lib, _hash)) = stem.rsplit_once('-') else { continue };
        let pkg = lib.replace('_', "-");
        if !table.contains_key(&pkg) {
            continue;
        }
        let text = std::fs::read_to_string(&p).unwrap_or_default();
        // A library's dep-info names its rlib; a test harness's names an executable.
        if !text.lines().any(|l| l.contains(&format!("lib{stem}.rlib:"))) {
            continue;
        }
        let t = e.metadata().and_then(|m| m.modified()).unwrap();
        if newest.get(&pkg).is_none_or(|(old, _)| t > *old) {
            newest.insert(pkg, (t, p));
        }
    }
    assert!(newest.len() >= 14, "dep-info of only {:?} in {}", newest.keys(), deps.display());
    let mut missing = Vec::new();
    let ws = root();
    let target = deps.parent().and_then(Path::parent).unwrap().to_path_buf();
    for (pkg, (_, d)) in &newest {
        let text = std::fs::read_to_string(d).unwrap();
        let line = text.lines().find(|l| l.contains(".rlib:")).unwrap();
        for f in line.split_once(": ").map_or("", |(_, r)| r).split(' ').filter(|s| !s.is_empty()) {
            let p = Path::new(f);
            let Ok(rel) = p.strip_prefix(&ws) else { continue };
            // Build scripts' outputs are derived from what the fingerprint holds (build.rs and
            // the facts it reads).
            if !p.exists() || p.starts_with(&target) {
                continue;
            }
            let entry = format!("file {}", rel.to_string_lossy());
            if !table[pkg].contains_key(&entry) {
                missing.push(format!("{pkg}: {}", rel.display()));
            }
        }
    }
    assert!(missing.is_empty(), "read by rustc, not in the fingerprint: {missing:#?}");
}
