//! What a package's code is made of, from what cargo knows: the inputs of every stage's code
//! fingerprint. The root package's build script calls [`derive`] with the facts of its build;
//! the tests call it with edited facts.
//!
//! A package's closure is the package and every workspace package it depends on (normal and
//! build dependencies, from `cargo metadata --no-deps`), then every external crate those reach
//! through `Cargo.lock`. Its entries (`file`, `manifest`, `crate`, `compiler`, `build`) are
//! tabled once, with what each covers, in ARCHITECTURE.md ("Code fingerprints").
//!
//! Sound first, precise second: every file under `src/` counts, whether or not the module tree
//! reaches it, and an external crate counts with all the dependencies its lock entry lists
//! (those of other platforms too). `tests/fingerprint.rs` checks the cover against the dep-info
//! files rustc writes: every file rustc read for a workspace library is in its package's set.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use serde_json::Value;

/// The facts of one build.
pub struct Facts {
    /// `cargo metadata --format-version 1 --no-deps`.
    pub metadata: Value,
    /// The text of `Cargo.lock`.
    pub lock: String,
    /// `rustc -vV`.
    pub compiler: String,
    /// The build's settings, one `key=value` a line.
    pub build: String,
}

/// A workspace package as the metadata gives it.
struct Member {
    dir: PathBuf,
    manifest: PathBuf,
    /// Workspace packages it depends on (normal and build), by package name.
    members: Vec<String>,
    /// External crates it depends on (normal and build), by package name.
    externals: Vec<String>,
    /// Files outside `src/` its code includes (`package.metadata.fingerprint.include`).
    include: Vec<PathBuf>,
}

/// A `[[package]]` of the lock.
struct Locked {
    name: String,
    version: String,
    value: String,
    deps: Vec<String>,
}

/// Each workspace package's entries (see the module doc), keyed by package name. `read`
/// returns a file's bytes (the build script reads the disk; tests may edit what it sees).
pub fn derive(facts: &Facts, read: &dyn Fn(&Path) -> std::io::Result<Vec<u8>>) -> Result<BTreeMap<String, BTreeMap<String, String>>, String> {
    let root = PathBuf::from(facts.metadata["workspace_root"].as_str().ok_or("cargo metadata: no workspace_root")?);
    let members = members(&facts.metadata)?;
    let locked = lock(&facts.lock)?;
    let hash =
        |p: &Path| -> Result<String, String> { read(p).map(|b| blake3::hash(&b).to_hex().to_string()).map_err(|e| format!("{}: {e}", p.display())) };
    let rel = |p: &Path| p.strip_prefix(&root).unwrap_or(p).to_string_lossy().replace('\\', "/");
    let mut manifests = BTreeMap::new();
    for m in members.values() {
        manifests.insert(format!("manifest {}", rel(&m.manifest)), hash(&m.manifest)?);
    }
    let mut files_of: BTreeMap<&str, BTreeMap<String, String>> = BTreeMap::new();
    for (name, m) in &members {
        let mut files = BTreeMap::new();
        let mut paths = Vec::new();
        walk(&m.dir.join("src"), &mut paths).map_err(|e| format!("{}: {e}", m.dir.display()))?;
        let build = m.dir.join("build.rs");
        if build.is_file() {
            paths.push(build);
        }
        paths.extend(m.include.iter().cloned());
        for p in paths {
            files.insert(format!("file {}", rel(&p)), hash(&p)?);
        }
        files_of.insert(name, files);
    }
    let mut out = BTreeMap::new();
    for name in members.keys() {
        let mut entries = manifests.clone();
        let (mut seen, mut todo) = (BTreeSet::new(), vec![name.clone()]);
        let mut externals = Vec::new();
        while let Some(n) = todo.pop() {
            if !seen.insert(n.clone()) {
                continue;
            }
            let m = &members[&n];
            entries.extend(files_of[n.as_str()].clone());
            todo.extend(m.members.iter().cloned());
            externals.extend(m.externals.iter().cloned());
        }
        // The lock's own spelling of each dependency (`name version` where several versions
        // are locked), for the names the metadata lists as normal or build dependencies.
        let mut roots = Vec::new();
        for n in &seen {
            let spec = locked.iter().find(|l| &l.name == n && l.value == "path").ok_or_else(|| format!("Cargo.lock has no workspace package {n}"))?;
            roots.extend(spec.deps.iter().filter(|d| externals.iter().any(|e| d.split(' ').next() == Some(e.as_str()))).cloned());
        }
        for (key, value) in external_closure(&roots, &locked, &members)? {
            entries.insert(key, value);
        }
        entries.insert("compiler".to_string(), facts.compiler.trim().to_string());
        entries.insert("build".to_string(), facts.build.trim().to_string());
        out.insert(name.clone(), entries);
    }
    Ok(out)
}

fn members(metadata: &Value) -> Result<BTreeMap<String, Member>, String> {
    let packages = metadata["packages"].as_array().ok_or("cargo metadata: no packages")?;
    let names: BTreeSet<&str> = packages.iter().filter_map(|p| p["name"].as_str()).collect();
    let mut out = BTreeMap::new();
    for p in packages {
        let name = p["name"].as_str().ok_or("cargo metadata: a package without a name")?;
        let manifest = PathBuf::from(p["manifest_path"].as_str().ok_or("cargo metadata: no manifest_path")?);
        let dir = manifest.parent().ok_or("cargo metadata: a manifest without a folder")?.to_path_buf();
        let (mut ws, mut ext) = (Vec::new(), Vec::new());
        for d in p["dependencies"].as_array().into_iter().flatten() {
            if d["kind"].as_str() == Some("dev") {
                continue;
            }
            let dep = d["name"].as_str().ok_or("cargo metadata: a dependency without a name")?.to_string();
            if d["path"].is_string() && names.contains(dep.as_str()) {
                ws.push(dep);
            } else {
                ext.push(dep);
            }
        }
        let include = p["metadata"]["fingerprint"]["include"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|f| f.as_str())
            .map(|f| lexical(&dir.join(f)))
            .collect();
        out.insert(name.to_string(), Member { dir, manifest, members: ws, externals: ext, include });
    }
    Ok(out)
}

fn lock(text: &str) -> Result<Vec<Locked>, String> {
    let doc: toml::Table = toml::from_str(text).map_err(|e| format!("Cargo.lock: {e}"))?;
    let mut out = Vec::new();
    for p in doc.get("package").and_then(|v| v.as_array()).ok_or("Cargo.lock: no [[package]]")? {
        let s = |k: &str| p.get(k).and_then(|v| v.as_str()).map(str::to_string);
        let name = s("name").ok_or("Cargo.lock: a package without a name")?;
        let version = s("version").ok_or("Cargo.lock: a package without a version")?;
        let value = s("checksum").or_else(|| s("source")).unwrap_or_else(|| "path".to_string());
        let deps = p
            .get("dependencies")
            .and_then(|v| v.as_array())
            .map(|a| a.iter().filter_map(|d| d.as_str().map(str::to_string)).collect())
            .unwrap_or_default();
        out.push(Locked { name, version, value, deps });
    }
    Ok(out)
}

/// The lock entries of `roots` (package names) and everything they depend on, as entries.
/// A dependency of a lock entry is `name`, `name version` or `name version (source)`.
fn external_closure(roots: &[String], locked: &[Locked], members: &BTreeMap<String, Member>) -> Result<BTreeMap<String, String>, String> {
    let find = |spec: &str| -> Result<&Locked, String> {
        let mut parts = spec.split(' ');
        let name = parts.next().unwrap_or("");
        let version = parts.next();
        let hits: Vec<&Locked> = locked.iter().filter(|l| l.name == name && version.is_none_or(|v| l.version == v)).collect();
        match hits.as_slice() {
            [one] => Ok(one),
            [] => Err(format!("Cargo.lock has no package {spec}")),
            _ => Err(format!("Cargo.lock has several packages {spec}; the dependency names no version")),
        }
    };
    let mut out = BTreeMap::new();
    let (mut seen, mut todo) = (BTreeSet::new(), roots.to_vec());
    while let Some(spec) = todo.pop() {
        if !seen.insert(spec.clone()) {
            continue;
        }
        let l = find(&spec)?;
        if members.contains_key(&l.name) {
            continue;
        }
        out.insert(format!("crate {} {}", l.name, l.version), l.value.clone());
        todo.extend(l.deps.iter().cloned());
    }
    Ok(out)
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)?.map(|e| e.map(|e| e.path())).collect::<Result<_, _>>()?;
    entries.sort();
    for p in entries {
        if p.is_dir() {
            walk(&p, out)?;
        } else {
            out.push(p);
        }
    }
    Ok(())
}

/// The rendered table the build script writes: `(package, &[(entry, value)])`, sorted.
pub fn render(table: &BTreeMap<String, BTreeMap<String, String>>) -> String {
    let mut code = String::from("/// Every workspace package's code fingerprint entries, derived by build.rs (`repro-fingerprint`).\npub const PACKAGES: &[(&str, &[(&str, &str)])] = &[\n");
    for (package, entries) in table {
        code.push_str(&format!("    ({package:?}, &[\n"));
        for (k, v) in entries {
            code.push_str(&format!("        ({k:?}, {v:?}),\n"));
        }
        code.push_str("    ]),\n");
    }
    code.push_str("];\n");
    code
}

/// `path` with its `..` and `.` resolved by their names (`crates/a/../../data/x` is `data/x`),
/// as rustc names a file it read.
fn lexical(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            std::path::Component::ParentDir => {
                out.pop();
            }
            std::path::Component::CurDir => {}
            other => out.push(other.as_os_str()),
        }
    }
    out
}
