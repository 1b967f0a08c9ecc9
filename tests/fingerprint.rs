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
    Facts {
        metadata: crate::common::metadata(),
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

/// Every stage of the pipeline.
fn all() -> BTreeSet<&'static str> {
    repro::stages::pipeline().ids().into_iter().collect()
}

/// The stages that link the statistics (statrs): those a locked version of it reruns.
fn statistics() -> BTreeSet<&'static str> {
    let p = repro::stages::pipeline();
    let table = derive(&facts(), &disk).unwrap();
    p.ids().into_iter().filter(|id| table[p.stage(id).unwrap().package()].keys().any(|k| k.starts_with("crate statrs "))).collect()
}

/// Each stage names the package its type is in: its fingerprint is the code it runs.
#[test]
fn every_stage_names_its_own_package() {
    let pipeline = repro::stages::pipeline();
    for id in pipeline.ids() {
        let node = pipeline.stage(id).unwrap();
        let krate = node.type_name().split("::").next().unwrap();
        assert_eq!(krate, node.package().replace('-', "_"), "stage {id}: {} declares package {}", node.type_name(), node.package());
    }
}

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

/// The rows of ARCHITECTURE.md's table "what an edit reruns": (file, the stages it reruns).
fn reruns_table() -> Vec<(String, BTreeSet<String>)> {
    let text = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    let body = text.split("<!-- reruns: begin -->").nth(1).and_then(|t| t.split("<!-- reruns: end -->").next()).expect("the table's markers");
    body.lines()
        .filter(|l| l.starts_with("| `"))
        .map(|l| {
            let cells: Vec<&str> = l.trim_matches('|').split('|').map(str::trim).collect();
            let stages = if cells[1] == "none" { BTreeSet::new() } else { cells[1].split(", ").map(str::to_string).collect() };
            (cells[0].trim_matches('`').to_string(), stages)
        })
        .collect()
}

/// An edit of one crate's file makes stale exactly the stages whose package links that crate:
/// every row of ARCHITECTURE.md's table, and an edit of the command line, the page or the
/// plotting reruns no statistics stage.
#[test]
fn an_edit_reruns_exactly_the_stages_that_link_the_crate() {
    let f = facts();
    let base = derive(&f, &disk).unwrap();
    let edited = |file: &str| {
        let target = root().join(file);
        assert!(target.exists(), "{file}: no such file (ARCHITECTURE.md's table names it)");
        derive(&f, &move |p: &Path| if p == target { Ok(b"// edited".to_vec()) } else { std::fs::read(p) }).unwrap()
    };
    let rows = reruns_table();
    assert!(rows.len() >= 20, "{rows:?}");
    for (file, want) in &rows {
        let got: BTreeSet<String> = stale(&base, &edited(file)).into_iter().map(str::to_string).collect();
        assert_eq!(&got, want, "{file}: ARCHITECTURE.md's table says {want:?}");
    }
    // The command line, the page and the plotting rerun no statistics stage.
    for file in ["src/cli/show.rs", "src/site/mod.rs", "crates/plot/src/lib.rs"] {
        let stale = stale(&base, &edited(file));
        assert!(statistics().iter().all(|s| *s == "figures" || !stale.contains(s)), "{file}: {stale:?}");
    }
    // The entry names the file.
    assert!(edited("crates/road/src/psd.rs")["repro-stage-coupled"].contains_key("file crates/road/src/psd.rs"));
}

/// A lockfile change of a crate only the statistics link leaves the crossings fresh.
#[test]
fn a_locked_version_of_statrs_reruns_only_the_statistics() {
    let mut f = facts();
    let base = derive(&f, &disk).unwrap();
    let (name, version) =
        ("name = \"statrs\"\nversion = \"", base["repro-stage-statistics"].keys().find_map(|k| k.strip_prefix("crate statrs ")).unwrap().to_string());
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
    assert_eq!(stale(&base, &changed), statistics());
    assert_eq!(statistics().len(), 6);
    let stats = &changed["repro-stage-statistics"];
    assert!(stats.contains_key("crate statrs 0.19.0") && !stats.contains_key(&format!("crate statrs {version}")));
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
    assert_eq!(stale(&base, &derive(&f, &disk).unwrap()), all());
    let mut g = facts();
    g.build = "PROFILE=debug".into();
    assert_eq!(stale(&base, &derive(&g, &disk).unwrap()), all());
}

/// A path of a dep-info file, relative to the workspace root (cargo gives rustc workspace
/// paths relative to it), with `..` resolved: `crates/stage-statistics/../../data/paper.toml` is
/// `data/paper.toml`.
fn normal(ws: &Path, f: &str) -> Option<String> {
    let p = Path::new(f);
    let rel = if p.is_absolute() { p.strip_prefix(ws).ok()?.to_path_buf() } else { p.to_path_buf() };
    let mut parts: Vec<String> = Vec::new();
    for c in rel.components() {
        match c {
            std::path::Component::ParentDir => {
                parts.pop()?;
            }
            std::path::Component::Normal(s) => parts.push(s.to_string_lossy().to_string()),
            _ => {}
        }
    }
    Some(parts.join("/"))
}

/// Every file rustc read for each workspace library (its dep-info, `.d`, beside the test
/// binaries; the newest of each), relative to the workspace root; build scripts' outputs left
/// out (they are derived from build.rs and the facts it reads, which the fingerprint holds).
fn read_by_rustc() -> BTreeMap<String, Vec<String>> {
    let deps = std::env::current_exe().unwrap().parent().unwrap().to_path_buf();
    let target = deps.parent().and_then(Path::parent).unwrap().to_path_buf();
    let ws = root();
    let packages: BTreeSet<String> = derive(&facts(), &disk).unwrap().into_keys().collect();
    let mut newest: BTreeMap<String, (std::time::SystemTime, PathBuf)> = BTreeMap::new();
    for e in std::fs::read_dir(&deps).unwrap().flatten() {
        let p = e.path();
        let Some(name) = p.file_name().and_then(|n| n.to_str()).map(str::to_string) else { continue };
        let Some(stem) = name.strip_suffix(".d") else { continue };
        let Some((lib, _hash)) = stem.rsplit_once('-') else { continue };
        let pkg = lib.replace('_', "-");
        if !packages.contains(&pkg) {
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
    newest
        .into_iter()
        .map(|(pkg, (_, d))| {
            let text = std::fs::read_to_string(&d).unwrap();
            let line = text.lines().find(|l| l.contains(".rlib:")).unwrap().to_string();
            let files = line
                .split_once(": ")
                .map_or("", |(_, r)| r)
                .split(' ')
                .filter(|s| !s.is_empty())
                .filter(|f| !Path::new(f).starts_with(&target) && !ws.join(f).starts_with(&target))
                .filter_map(|f| normal(&ws, f))
                .filter(|f| ws.join(f).exists())
                .collect();
            (pkg, files)
        })
        .collect()
}

/// The files rustc read that a package's entries miss.
fn uncovered(table: &Table, read: &BTreeMap<String, Vec<String>>) -> Vec<String> {
    // A manifest rustc read (cargo names the workspace's for its `[lints]`) is a `manifest` entry.
    let covered = |pkg: &str, f: &str| table[pkg].contains_key(&format!("file {f}")) || table[pkg].contains_key(&format!("manifest {f}"));
    read.iter().flat_map(|(pkg, files)| files.iter().filter(|f| !covered(pkg, f)).map(move |f| format!("{pkg}: {f}"))).collect()
}

/// Sound against the compiler: every file rustc read to build a workspace library is in that
/// package's fingerprint, included files and `#[path]` modules too; and the check sees a miss.
#[test]
fn every_file_rustc_read_for_a_library_is_in_its_fingerprint() {
    let read = read_by_rustc();
    assert!(read.len() >= 14, "dep-info of only {:?}", read.keys());
    let all: usize = read.values().map(Vec::len).sum();
    assert!(
        all > 100
            && read["repro-stage-statistics"].contains(&"data/paper.toml".to_string())
            && read["repro-road"].contains(&"crates/road/src/psd.rs".to_string()),
        "{read:?}"
    );
    let table = derive(&facts(), &disk).unwrap();
    let missing = uncovered(&table, &read);
    assert!(missing.is_empty(), "read by rustc, not in the fingerprint: {missing:#?}");
    // Without the manifest's include, the included file is a miss the check names.
    let mut f = facts();
    for p in f.metadata["packages"].as_array_mut().unwrap() {
        if p["name"] == "repro" || p["name"] == "repro-stage-statistics" {
            p["metadata"] = serde_json::Value::Null;
        }
    }
    assert_eq!(
        uncovered(&derive(&f, &disk).unwrap(), &read),
        ["repro: pipeline.toml", "repro: CITATION.cff", "repro: docs/OPEN_POINTS.md", "repro-stage-statistics: data/paper.toml"]
    );
}
