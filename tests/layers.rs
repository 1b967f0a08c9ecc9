//! The workspace's layers. The compiler holds the arrows (a crate can name only what it depends
//! on); these tests hold the two things it cannot see: which crate may depend on which (a
//! `Cargo.toml` edit could add an arrow upwards), and that the physics crates do no I/O.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Every workspace package and the workspace packages it depends on (normal and build), from
/// `cargo metadata --no-deps`.
fn workspace() -> BTreeMap<String, BTreeSet<String>> {
    let m = crate::common::metadata();
    let names: BTreeSet<String> = m["packages"].as_array().unwrap().iter().map(|p| p["name"].as_str().unwrap().to_string()).collect();
    m["packages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let deps = p["dependencies"]
                .as_array()
                .unwrap()
                .iter()
                .filter(|d| d["kind"].as_str() != Some("dev"))
                .filter_map(|d| d["name"].as_str())
                .filter(|n| names.contains(*n))
                .map(str::to_string)
                .collect();
            (p["name"].as_str().unwrap().to_string(), deps)
        })
        .collect()
}

/// The physics and the mathematics: no I/O, no stage, no engine.
const PHYSICS: [&str; 11] = [
    "repro-bridge",
    "repro-road",
    "repro-vehicle",
    "repro-coupled",
    "repro-stats",
    "repro-codes",
    "repro-rng",
    "repro-digits",
    "repro-reliability",
    "repro-rating",
    "repro-gsa",
];

/// Physics crates depend on physics crates only; the engine on none of the study; the
/// crossings' configuration, the study and the three physics stages never on the statistics.
#[test]
fn each_layer_depends_only_on_the_layers_below() {
    let ws = workspace();
    let allowed = |pkg: &str| -> Option<Vec<&str>> {
        let physics = PHYSICS.to_vec();
        // What the stages that run crossings may link.
        let crossings = vec![
            "repro-bridge",
            "repro-road",
            "repro-vehicle",
            "repro-coupled",
            "repro-codes",
            "repro-rng",
            "repro-config",
            "repro-engine",
            "repro-study",
        ];
        Some(match pkg {
            p if PHYSICS.contains(&p) => physics,
            "repro-engine" => vec![],
            "repro-fingerprint" => vec![],
            "repro-config" => vec!["repro-bridge", "repro-road", "repro-vehicle", "repro-coupled", "repro-codes", "repro-rng", "repro-digits"],
            "repro-study" => {
                vec![
                    "repro-bridge",
                    "repro-road",
                    "repro-vehicle",
                    "repro-coupled",
                    "repro-codes",
                    "repro-rng",
                    "repro-config",
                    "repro-engine",
                    "repro-digits",
                ]
            }
            "repro-stage-modes" => vec!["repro-bridge", "repro-rng", "repro-engine"],
            "repro-stage-profiles" | "repro-stage-coupled" | "repro-stage-tails" => crossings.clone(),
            // The response stage solves the bridges again (the modes stage's `compute`) and runs
            // the crossings as `coupled` does.
            "repro-stage-response" => [crossings.as_slice(), &["repro-stage-modes"]].concat(),
            "repro-plan" => vec![
                "repro-bridge",
                "repro-road",
                "repro-vehicle",
                "repro-coupled",
                "repro-codes",
                "repro-rng",
                "repro-config",
                "repro-stats",
                "repro-reliability",
                "repro-rating",
            ],
            // The statistics read the crossings' tables, never their code: no crossing stage.
            "repro-stage-statistics" => vec![
                "repro-bridge",
                "repro-road",
                "repro-vehicle",
                "repro-coupled",
                "repro-codes",
                "repro-rng",
                "repro-digits",
                "repro-stats",
                "repro-reliability",
                "repro-rating",
                "repro-config",
                "repro-engine",
                "repro-study",
                "repro-plan",
            ],
            "repro-plot" => vec![],
            "repro-stage-figures" => {
                vec!["repro-road", "repro-codes", "repro-stats", "repro-engine", "repro-study", "repro-plan", "repro-plot", "repro-stage-statistics"]
            }
            "repro" => return None,
            _ => return Some(Vec::new()),
        })
    };
    let mut bad = Vec::new();
    for (pkg, deps) in &ws {
        if let Some(ok) = allowed(pkg) {
            bad.extend(deps.iter().filter(|d| !ok.contains(&d.as_str())).map(|d| format!("{pkg} -> {d}")));
        }
    }
    assert!(bad.is_empty(), "arrows that climb a layer: {bad:?}");
    assert!(ws.len() >= 16 && ws.contains_key("repro-stage-coupled"), "{:?}", ws.keys());
    // The statistics are outside the crossings' closure: statrs cannot rerun them.
    let closure = |pkg: &str| {
        let (mut seen, mut todo) = (BTreeSet::new(), vec![pkg.to_string()]);
        while let Some(p) = todo.pop() {
            if seen.insert(p.clone()) {
                todo.extend(ws[&p].iter().cloned());
            }
        }
        seen
    };
    for stage in ["repro-stage-modes", "repro-stage-profiles", "repro-stage-coupled", "repro-stage-response", "repro-stage-tails"] {
        assert!(!closure(stage).contains("repro-stats"), "{stage} links the statistics");
    }
    // No stage links the application, and the statistics link no plotting: an edit of the
    // command line, the page or the plots reruns no statistics stage.
    for (pkg, _) in ws.iter().filter(|(p, _)| p.as_str() != "repro") {
        assert!(!closure(pkg).contains("repro"), "{pkg} links the application");
    }
    assert!(!closure("repro-stage-statistics").contains("repro-plot"));
    assert!(!closure("repro-stage-modes").contains("repro-road"));
}

/// The code of a file without comments, string contents and its test module (the
/// `#[cfg(test)] mod tests` at its bottom): what it runs. A `#[cfg(test)]` item elsewhere stays
/// in, so the check errs on the strict side.
fn code(text: &str) -> String {
    let body = text.split("#[cfg(test)]\nmod tests").next().unwrap_or("");
    let lines = body.lines().map(|l| l.split("//").next().unwrap_or("")).collect::<Vec<_>>().join("\n");
    let mut out = String::new();
    let (mut in_str, mut esc) = (false, false);
    for c in lines.chars() {
        match (in_str, esc, c) {
            (true, true, _) => esc = false,
            (true, false, '\\') => esc = true,
            (true, false, '"') => in_str = false,
            (true, false, _) => {}
            (false, _, '"') => in_str = true,
            (false, _, c) => out.push(c),
        }
    }
    out
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().flatten().map(|e| e.path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The physics crates are pure: no files, tables, plots or printing in their code (their tests
/// may print what they measured). Files compiled for tests only (`#[cfg(test)] mod name;`)
/// are tests.
#[test]
fn physics_crates_do_no_io() {
    let effects = ["polars", "plotters", "std::fs", "File::", "println!", "eprintln!", "std::io::stdout", "std::env", "std::process"];
    let mut bad = Vec::new();
    let mut checked = 0;
    for pkg in PHYSICS {
        let src = root().join("crates").join(pkg.trim_start_matches("repro-")).join("src");
        let mut files = Vec::new();
        rust_files(&src, &mut files);
        let texts: Vec<(PathBuf, String)> = files.iter().map(|f| (f.clone(), std::fs::read_to_string(f).unwrap())).collect();
        let mut test_only = BTreeSet::new();
        for (f, text) in &texts {
            let dir = if f.ends_with("lib.rs") || f.ends_with("mod.rs") { f.parent().unwrap().to_path_buf() } else { f.with_extension("") };
            let lines: Vec<&str> = text.lines().map(str::trim).collect();
            for w in lines.windows(2) {
                if w[0] == "#[cfg(test)]" {
                    let decl = w[1].trim_start_matches("pub(crate) ").trim_start_matches("pub ");
                    if let Some(name) = decl.strip_prefix("mod ").and_then(|n| n.strip_suffix(';')) {
                        test_only.insert(dir.join(format!("{name}.rs")));
                    }
                }
            }
        }
        for (f, text) in &texts {
            if test_only.contains(f) {
                continue;
            }
            checked += 1;
            for line in code(text).lines() {
                if let Some(a) = effects.iter().find(|a| line.contains(*a)) {
                    bad.push(format!("{}: {a} in `{}`", f.display(), line.trim()));
                }
            }
        }
    }
    assert!(checked > 30, "only {checked} files checked");
    assert!(bad.is_empty(), "{bad:#?}");
}

/// A stage's key is a visible decision: the fields of every pre-image, listed.
#[test]
fn each_stage_key_holds_these_fields() {
    let plan = repro::plan::Plan::parse(include_str!("../pipeline.toml"), Path::new("pipeline.toml")).unwrap();
    let pipeline = repro::stages::pipeline();
    let fields = |id: &str| -> Vec<String> {
        match pipeline.stage(id).unwrap().params_value(&plan).unwrap() {
            serde_json::Value::Object(m) => m.keys().cloned().collect(),
            serde_json::Value::Null => Vec::new(),
            other => panic!("{id}: {other}"),
        }
    };
    assert_eq!(fields("modes"), ["bridges", "modes"]);
    assert_eq!(fields("profiles"), ["design", "road", "seed", "spans"]);
    assert_eq!(fields("coupled"), ["design", "history_case", "settings", "truck"]);
    assert_eq!(fields("response"), ["design", "kind", "modes", "road", "seed", "settings", "truck"]);
    // The paper's response keeps the statistics' keys as they were: the kind is left out.
    assert_eq!(fields("impact"), Vec::<String>::new());
    assert_eq!(fields("distribution"), ["design", "groups", "statistics"]);
    assert_eq!(fields("confidence"), ["confidence", "design", "groups", "spans"]);
    assert_eq!(fields("figures"), ["design", "figures", "history_case", "spans", "statistics"]);
    assert_eq!(
        fields("report"),
        [
            "bridges",
            "confidence",
            "coupled",
            "design",
            "figures",
            "modes",
            "rating",
            "reliability",
            "response",
            "road",
            "seed",
            "statistics",
            "vehicle"
        ]
    );
    assert_eq!(
        fields("reliability"),
        ["bridges", "classes", "groups", "lane_centres_m", "load_cases", "rating", "reliability", "rsi", "seed", "truck"]
    );
    assert_eq!(fields("tails"), ["load_cases", "main_bridges", "road", "seed", "settings", "truck"]);
    // Display names are in no physics key.
    let coupled = pipeline.stage("coupled").unwrap().params_value(&plan).unwrap().to_string();
    assert!(!coupled.contains("HS20-44") && !coupled.contains("tractor"), "{coupled}");
}

/// A crate's module tree from its `src/` files: each file's module path (`report::checks` for
/// `src/report/checks.rs`, the root `lib.rs`/`main.rs` the empty path) and its code.
fn modules(src: &Path) -> Vec<(Vec<String>, String)> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    files
        .iter()
        .filter_map(|f| {
            let rel = f.strip_prefix(src).ok()?;
            let mut parts: Vec<String> = rel.with_extension("").components().map(|c| c.as_os_str().to_string_lossy().to_string()).collect();
            if matches!(parts.last().map(String::as_str), Some("mod" | "lib" | "main")) {
                parts.pop();
            }
            Some((parts, code(&std::fs::read_to_string(f).ok()?)))
        })
        .collect()
}

/// The paths a module's code names: every `use` tree expanded (`use a::{b, c::d}` gives `a::b`
/// and `a::c::d`) and every `crate::`/`super::` path written inline.
fn named_paths(code: &str) -> Vec<Vec<String>> {
    fn expand(tree: &str, prefix: &[String], out: &mut Vec<Vec<String>>) {
        let tree = tree.trim();
        if let Some(open) = tree.find('{') {
            let head: Vec<String> = tree[..open].split("::").map(str::trim).filter(|s| !s.is_empty()).map(str::to_string).collect();
            let inner = &tree[open + 1..tree.rfind('}').unwrap_or(tree.len())];
            let (mut depth, mut start) = (0, 0);
            let mut parts = Vec::new();
            for (i, ch) in inner.char_indices() {
                match ch {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        parts.push(&inner[start..i]);
                        start = i + 1;
                    }
                    _ => {}
                }
            }
            parts.push(&inner[start..]);
            let p: Vec<String> = prefix.iter().cloned().chain(head).collect();
            for part in parts.into_iter().filter(|x| !x.trim().is_empty()) {
                expand(part, &p, out);
            }
        } else {
            let path = tree.split(" as ").next().unwrap_or(tree);
            out.push(prefix.iter().cloned().chain(path.split("::").map(str::trim).filter(|s| !s.is_empty()).map(str::to_string)).collect());
        }
    }
    let mut out = Vec::new();
    for stmt in code.split(';') {
        let s = stmt.trim_start();
        let s = s.strip_prefix("pub ").or_else(|| s.strip_prefix("pub(crate) ")).unwrap_or(s);
        if let Some(tree) = s.strip_prefix("use ") {
            expand(tree, &[], &mut out);
        }
    }
    for start in ["crate::", "super::"] {
        for (i, _) in code.match_indices(start) {
            if i > 0 && code[..i].ends_with(|c: char| c.is_alphanumeric() || c == '_' || c == ':') {
                continue;
            }
            let path: String = code[i..].chars().take_while(|c| c.is_alphanumeric() || *c == '_' || *c == ':').collect();
            out.push(path.split("::").filter(|s| !s.is_empty()).map(str::to_string).collect());
        }
    }
    out
}

/// The module cycles of a crate: the strongly connected components of more than one module of
/// the graph whose arrows go from a module to every module whose items it names.
fn module_cycles(mods: &[(Vec<String>, String)]) -> Vec<Vec<String>> {
    let known: BTreeSet<Vec<String>> = mods.iter().map(|m| m.0.clone()).collect();
    let resolve = |from: &[String], path: &[String]| -> Option<Vec<String>> {
        let mut abs: Vec<String> = match path.first().map(String::as_str) {
            Some("crate") => Vec::new(),
            Some("super") => from[..from.len().saturating_sub(1)].to_vec(),
            Some("self") => from.to_vec(),
            // A relative path starts at a child module of this one, or names nothing of ours.
            Some(first) if known.contains(&[from, &[first.to_string()]].concat()) => from.to_vec(),
            _ => return None,
        };
        let mut rest = path.iter().skip(usize::from(matches!(path[0].as_str(), "crate" | "super" | "self")));
        for seg in rest.by_ref() {
            if seg == "super" {
                abs.pop();
                continue;
            }
            let next = [abs.as_slice(), std::slice::from_ref(seg)].concat();
            if known.contains(&next) {
                abs = next;
            } else {
                break;
            }
        }
        Some(abs)
    };
    let mut edges: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for (m, text) in mods {
        for p in named_paths(text) {
            if let Some(to) = resolve(m, &p) {
                // A module's own descendants are declared by it, not imported back into it.
                if to != *m && !(m.is_empty() && to.len() == 1 && p.first().map(String::as_str) != Some("crate")) {
                    edges.entry(m.clone()).or_default().insert(to);
                }
            }
        }
    }
    // Tarjan-free: a module is in a cycle with every module that reaches it and that it reaches.
    let reach = |a: &Vec<String>| {
        let (mut seen, mut todo) = (BTreeSet::new(), vec![a.clone()]);
        while let Some(x) = todo.pop() {
            for y in edges.get(&x).into_iter().flatten() {
                if seen.insert(y.clone()) {
                    todo.push(y.clone());
                }
            }
        }
        seen
    };
    let all: Vec<(Vec<String>, BTreeSet<Vec<String>>)> = known.iter().map(|m| (m.clone(), reach(m))).collect();
    let mut cycles: BTreeSet<Vec<String>> = BTreeSet::new();
    for (m, r) in &all {
        if r.contains(m) {
            let comp: Vec<String> = all.iter().filter(|(n, rn)| r.contains(n) && rn.contains(m)).map(|(n, _)| n.join("::")).collect();
            cycles.insert(comp);
        }
    }
    cycles.into_iter().collect()
}

/// No module of any workspace package imports a module that imports it back (directly or
/// through others): each file does one job, and the arrows between files point one way.
#[test]
fn no_module_cycle_in_any_package() {
    let mut dirs = vec![root().join("src")];
    let mut crates: Vec<PathBuf> = std::fs::read_dir(root().join("crates")).unwrap().flatten().map(|e| e.path().join("src")).collect();
    crates.sort();
    dirs.extend(crates);
    let mut found = Vec::new();
    for d in &dirs {
        for c in module_cycles(&modules(d)) {
            found.push(format!("{}: {}", d.display(), c.join(" <-> ")));
        }
    }
    assert!(found.is_empty(), "module cycles: {found:#?}");
    // The check sees a cycle when there is one: the report imports the sample model; the model
    // importing the report back is a cycle.
    let mut stats = modules(&root().join("crates/stage-statistics/src"));
    let sample = stats.iter_mut().find(|m| m.0 == ["sample"]).unwrap();
    sample.1.push_str("\nuse crate::report::Report;\n");
    let cycles = module_cycles(&stats);
    assert!(cycles.iter().any(|c| c.contains(&"sample".to_string()) && c.contains(&"report".to_string())), "{cycles:?}");
    // And through a `super::` path and a use group.
    let toy = vec![
        (vec![], String::new()),
        (vec!["a".to_string()], "use crate::{b::{Thing}, c};".to_string()),
        (vec!["b".to_string()], "fn f() { super::a::g() }".to_string()),
        (vec!["c".to_string()], String::new()),
    ];
    assert_eq!(module_cycles(&toy), vec![vec!["a".to_string(), "b".to_string()]]);
}
