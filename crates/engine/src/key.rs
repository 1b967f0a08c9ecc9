//! Cache keys: what is hashed, what is deliberately not, and why a key changed.
//!
//! A key is `blake3::derive_key` (domain-separated per kind of key) over the canonical JSON of a
//! [`Preimage`]. The pre-image is stored beside every entry so that `repro explain` can say,
//! field by field, why a stage would rerun.
//!
//! | in the key                                   | why                                           |
//! |----------------------------------------------|-----------------------------------------------|
//! | `schema`: [`KEY_SCHEMA`]                     | bumping it invalidates every entry at once    |
//! | `stage`: stage id                            | two stages never share an entry               |
//! | `stage_version`: declared by the stage       | a deliberate "recompute this" bump            |
//! | `code`: fold of `sources`                    | a change of the code the stage links reruns it|
//! | `sources`: the code fingerprint's entries    | the files of every workspace crate the stage's|
//! |                                              | package links, the locked external crates,    |
//! |                                              | the compiler and the build settings           |
//! |                                              | (`fingerprint`); `repro explain` names them   |
//! | `params`: typed parameter slice, as JSON     | only the values the stage reads, units resolved|
//! | `inputs`: content hashes of upstream outputs | early cut-off: same bytes upstream, same key  |
//!
//! | never in the key                    | why                                                |
//! |-------------------------------------|----------------------------------------------------|
//! | TOML text, comments, key order      | only the typed, resolved values matter             |
//! | absolute paths, cache or results dir| the same work is the same wherever it runs         |
//! | mtimes, wall-clock times            | a rerun must hit the cache                         |
//! | thread count (`--jobs`)             | results are identical for any thread count         |
//! | hostname, user, git commit, times   | provenance: the run log `cache/runs.jsonl`, never  |
//! |                                     | a committed file                                   |
//!
//! Canonical JSON: `serde_json` maps are ordered by key (no `preserve_order` feature), floats
//! print as the shortest string that round-trips, so equal values give equal bytes.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use serde_json::Value;

/// Version of the key layout and of the cache's on-disk format.
pub const KEY_SCHEMA: u32 = 3;

/// Everything a stage (or one case of a stage) key is made of.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Preimage {
    pub schema: u32,
    pub stage: String,
    pub stage_version: u32,
    pub code: String,
    pub params: Value,
    /// `"stage/output"` -> content hash of that upstream artifact.
    pub inputs: BTreeMap<String, String>,
    /// The code fingerprint's entries (`file <path>`, `manifest <path>`, `crate <name>
    /// <version>`, `compiler`, `build`) and their values; `code` folds them. Empty in case
    /// keys, which carry the fold only.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub sources: BTreeMap<String, String>,
}

/// Which kind of entry a key addresses; each kind hashes in its own domain.
#[derive(Debug, Clone, Copy)]
pub enum KeyKind {
    Stage,
    Case,
}

impl Preimage {
    pub fn key(&self, kind: KeyKind) -> String {
        let context = match kind {
            KeyKind::Stage => "repro 2026 stage key",
            KeyKind::Case => "repro 2026 case key",
        };
        let bytes = serde_json::to_vec(self).expect("a pre-image always serialises");
        let mut h = blake3::Hasher::new_derive_key(context);
        h.update(&bytes);
        h.finalize().to_hex().to_string()
    }
}

/// Content hash of an artifact's bytes.
pub fn content_hash(bytes: &[u8]) -> String {
    blake3::hash(bytes).to_hex().to_string()
}

/// One reason a key differs from an earlier one.
#[derive(Debug, Clone, PartialEq)]
pub enum Dirty {
    Schema {
        old: u32,
        new: u32,
    },
    Version {
        old: u32,
        new: u32,
    },
    /// The stage's code changed: the fingerprint entries added, removed or changed, as
    /// `(entry, old value, new value)`.
    Code {
        changes: Vec<(String, Option<String>, Option<String>)>,
    },
    Param {
        path: String,
        old: Option<Value>,
        new: Option<Value>,
    },
    Input {
        name: String,
        old: Option<String>,
        new: Option<String>,
    },
}

impl std::fmt::Display for Dirty {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let show = |v: &Option<Value>| v.as_ref().map_or("(absent)".to_string(), |v| v.to_string());
        let short = |h: &Option<String>| h.as_ref().map_or("(absent)".to_string(), |h| h.chars().take(12).collect());
        match self {
            Dirty::Schema { old, new } => write!(f, "cache key schema {old} -> {new}"),
            Dirty::Version { old, new } => write!(f, "stage version bumped {old} -> {new}"),
            Dirty::Code { changes } if changes.is_empty() => write!(f, "the stage's code changed"),
            Dirty::Code { changes } => write!(f, "{}", code_changes(changes)),
            Dirty::Param { path, old, new } => {
                write!(f, "parameter {path}: {} -> {}", show(old), show(new))
            }
            Dirty::Input { name, old, new } => {
                write!(f, "upstream artifact {name} changed: {} -> {}", short(old), short(new))
            }
        }
    }
}

/// A code change for a person: the files, the external crates with both versions, the compiler.
fn code_changes(changes: &[(String, Option<String>, Option<String>)]) -> String {
    let (mut files, mut crates, mut other) = (Vec::new(), BTreeMap::<&str, (Vec<&str>, Vec<&str>)>::new(), Vec::new());
    // The lines that differ (a compiler's host or LLVM line, a build setting), not just the first.
    let lines = |a: &Option<String>, b: &Option<String>| -> (String, String) {
        let (a, b) = (a.as_deref().unwrap_or("(absent)"), b.as_deref().unwrap_or("(absent)"));
        let (la, lb): (Vec<&str>, Vec<&str>) = (a.lines().collect(), b.lines().collect());
        let only = |x: &[&str], y: &[&str]| x.iter().filter(|l| !y.contains(l)).copied().collect::<Vec<_>>().join("; ");
        (only(&la, &lb), only(&lb, &la))
    };
    for (entry, old, new) in changes {
        if let Some(path) = entry.strip_prefix("file ").or_else(|| entry.strip_prefix("manifest ")) {
            files.push(path.to_string());
        } else if let Some(nv) = entry.strip_prefix("crate ") {
            let (name, version) = nv.split_once(' ').unwrap_or((nv, ""));
            match (old, new) {
                (Some(_), None) => crates.entry(name).or_default().0.push(version),
                (None, Some(_)) => crates.entry(name).or_default().1.push(version),
                _ => other.push(format!("crate {name} {version}: another checksum in Cargo.lock")),
            }
        } else {
            let (a, b) = lines(old, new);
            other.push(format!("{entry}: {a} -> {b}"));
        }
    }
    let mut parts = Vec::new();
    if !files.is_empty() {
        parts.push(format!("source changed: {}", files.join(", ")));
    }
    for (name, (old, new)) in crates {
        let show = |v: &[&str]| if v.is_empty() { "(absent)".to_string() } else { v.join(", ") };
        parts.push(format!("crate {name}: {} -> {}", show(&old), show(&new)));
    }
    parts.extend(other);
    parts.join("; ")
}

/// The code change between two fingerprints' entries: the entries added, removed or changed.
pub fn code_change(old: &BTreeMap<String, String>, new: &BTreeMap<String, String>) -> Dirty {
    let names: std::collections::BTreeSet<&String> = old.keys().chain(new.keys()).collect();
    let changes = names.into_iter().filter(|f| old.get(*f) != new.get(*f)).map(|f| (f.clone(), old.get(f).cloned(), new.get(f).cloned())).collect();
    Dirty::Code { changes }
}

/// Why `new` differs from `old`, field by field (empty when they are equal).
pub fn explain(old: &Preimage, new: &Preimage) -> Vec<Dirty> {
    let mut out = Vec::new();
    if old.schema != new.schema {
        out.push(Dirty::Schema { old: old.schema, new: new.schema });
    }
    if old.stage_version != new.stage_version {
        out.push(Dirty::Version { old: old.stage_version, new: new.stage_version });
    }
    if old.code != new.code {
        out.push(code_change(&old.sources, &new.sources));
    }
    for (path, o, n) in value_diff("", Some(&old.params), Some(&new.params)) {
        out.push(Dirty::Param { path, old: o, new: n });
    }
    let names: std::collections::BTreeSet<&String> = old.inputs.keys().chain(new.inputs.keys()).collect();
    for name in names {
        let (o, n) = (old.inputs.get(name), new.inputs.get(name));
        if o != n {
            out.push(Dirty::Input { name: name.clone(), old: o.cloned(), new: n.cloned() });
        }
    }
    out
}

/// Leaf-level differences between two JSON values, as `(path, old, new)`.
pub fn value_diff(path: &str, a: Option<&Value>, b: Option<&Value>) -> Vec<(String, Option<Value>, Option<Value>)> {
    let join = |k: &str| if path.is_empty() { k.to_string() } else { format!("{path}.{k}") };
    match (a, b) {
        (Some(Value::Object(x)), Some(Value::Object(y))) => {
            let keys: std::collections::BTreeSet<&String> = x.keys().chain(y.keys()).collect();
            keys.into_iter().flat_map(|k| value_diff(&join(k), x.get(k), y.get(k))).collect()
        }
        (Some(Value::Array(x)), Some(Value::Array(y))) if x.len() == y.len() => {
            x.iter().zip(y).enumerate().flat_map(|(i, (p, q))| value_diff(&format!("{path}[{i}]"), Some(p), Some(q))).collect()
        }
        (x, y) if x == y => Vec::new(),
        (x, y) => vec![(path.to_string(), x.cloned(), y.cloned())],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn pre(params: Value) -> Preimage {
        Preimage {
            schema: KEY_SCHEMA,
            stage: "modes".into(),
            stage_version: 1,
            code: "abc".into(),
            params,
            inputs: BTreeMap::new(),
            sources: BTreeMap::new(),
        }
    }

    #[test]
    fn key_depends_on_values_not_on_key_order() {
        let a: Value = serde_json::from_str(r#"{"a":1,"b":2.5}"#).unwrap();
        let b: Value = serde_json::from_str(r#"{"b":2.5,"a":1}"#).unwrap();
        assert_eq!(pre(a).key(KeyKind::Stage), pre(b.clone()).key(KeyKind::Stage));
        assert_ne!(pre(b.clone()).key(KeyKind::Stage), pre(b).key(KeyKind::Case));
        assert_ne!(pre(json!({"a": 1})).key(KeyKind::Stage), pre(json!({"a": 2})).key(KeyKind::Stage));
    }

    #[test]
    fn explain_names_the_changed_leaf() {
        let old = pre(json!({"bridges": [{"span_m": 9.14}, {"span_m": 16.76}]}));
        let mut new = pre(json!({"bridges": [{"span_m": 9.14}, {"span_m": 17.0}]}));
        new.code = "def".into();
        new.sources.insert("file crates/road/src/psd.rs".into(), "01".into());
        new.inputs.insert("modes/b1".into(), "ff".into());
        let why = explain(&old, &new);
        assert_eq!(why.len(), 3, "{why:?}");
        assert!(why.contains(&Dirty::Code { changes: vec![("file crates/road/src/psd.rs".into(), None, Some("01".into()))] }));
        assert_eq!(why.iter().find(|d| matches!(d, Dirty::Code { .. })).unwrap().to_string(), "source changed: crates/road/src/psd.rs");
        assert!(why.iter().any(|d| d.to_string() == "parameter bridges[1].span_m: 16.76 -> 17.0"));
        assert!(explain(&old, &old).is_empty());
    }

    #[test]
    fn explain_names_a_crate_with_both_versions_and_the_compiler() {
        let mut old = pre(json!({}));
        old.sources.insert("crate statrs 0.19.1".into(), "aa".into());
        old.sources.insert("compiler".into(), "rustc 1.95.0 (59807616e 2026-04-14)\nbinary: rustc".into());
        let mut new = pre(json!({}));
        new.code = "def".into();
        new.sources.insert("crate statrs 0.19.0".into(), "bb".into());
        new.sources.insert("compiler".into(), "rustc 1.96.0 (0 2026-06-01)\nbinary: rustc".into());
        let why = explain(&old, &new);
        assert_eq!(why.len(), 1, "{why:?}");
        assert_eq!(
            why[0].to_string(),
            "crate statrs: 0.19.1 -> 0.19.0; compiler: rustc 1.95.0 (59807616e 2026-04-14) -> rustc 1.96.0 (0 2026-06-01)"
        );
    }
}
