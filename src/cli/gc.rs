//! `repro gc`: removes what no given configuration reaches.
//!
//! Reachable: the entry of every stage that is fresh for a configuration, the objects its
//! outputs name and the case entries it recorded, and the refs. A stage that is not fresh for
//! some configuration cannot say which of its entries it will need, so every entry of that
//! stage (and its case entries) is kept, and gc says so. Temporary files older than an hour
//! (left by killed writers) are removed.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

use crate::config::Plan;
use crate::pipeline::store::{Lookup, StageEntry};
use crate::pipeline::{Mode, Pipeline, State, Store, Walk};

pub fn gc(pipeline: &Pipeline<Plan>, store: &Store, configs: &[PathBuf], dry_run: bool) -> anyhow::Result<i32> {
    let mut keep: BTreeSet<PathBuf> = BTreeSet::new();
    let mut keep_stage: BTreeSet<&'static str> = BTreeSet::new();
    let mut live_objects: BTreeSet<String> = BTreeSet::new();
    let mut live_cases: BTreeSet<String> = BTreeSet::new();
    for path in configs {
        let plan = super::load_plan(path)?;
        let walk = Walk { pipeline, plan: &plan, store, progress: false };
        for r in walk.walk(&["all".into()], Mode::Inspect).map_err(anyhow::Error::msg)? {
            match (&r.state, &r.key) {
                (State::Fresh, Some(key)) => {
                    if let Lookup::Hit(e) = store.get_stage(r.stage, key) {
                        keep.insert(entry_path(store, r.stage, key));
                        live_objects.extend(e.outputs.iter().map(|o| o.hash.clone()));
                        live_cases.extend(e.cases.iter().cloned());
                    }
                }
                (State::NotImplemented, _) => {}
                _ => {
                    if keep_stage.insert(r.stage) {
                        println!("note: stage {} is not fresh for {}: all its entries are kept (run it, then gc)", r.stage, path.display());
                    }
                }
            }
        }
    }
    let mut doomed: Vec<PathBuf> = Vec::new();
    let old_tmp = |p: &Path| {
        p.file_name().is_some_and(|n| n.to_string_lossy().starts_with(".tmp-"))
            && p.metadata().and_then(|m| m.modified()).is_ok_and(|t| {
                SystemTime::now().duration_since(t).unwrap_or_default() > Duration::from_secs(3600)
            })
    };
    let is_tmp = |p: &Path| p.file_name().is_some_and(|n| n.to_string_lossy().starts_with(".tmp-"));
    for p in store.files("stages") {
        let stage = p.parent().and_then(|d| d.file_name()).map(|s| s.to_string_lossy().to_string()).unwrap_or_default();
        if is_tmp(&p) {
            if old_tmp(&p) {
                doomed.push(p);
            }
        } else if keep_stage.contains(stage.as_str()) {
            // Kept whole; its objects and cases stay alive too.
            if let Ok(bytes) = std::fs::read(&p) {
                if let Ok(e) = serde_json::from_slice::<StageEntry>(&bytes) {
                    live_objects.extend(e.outputs.iter().map(|o| o.hash.clone()));
                    live_cases.extend(e.cases.iter().cloned());
                }
            }
        } else if !keep.contains(&p) {
            doomed.push(p);
        }
    }
    for p in store.files("objects") {
        let name = p.file_name().map(|s| s.to_string_lossy().to_string()).unwrap_or_default();
        if (is_tmp(&p) && old_tmp(&p)) || (!is_tmp(&p) && !live_objects.contains(&name)) {
            doomed.push(p);
        }
    }
    for p in store.files("cases") {
        let stage = p.parent().and_then(|d| d.parent()).and_then(|d| d.file_name()).map(|s| s.to_string_lossy().to_string()).unwrap_or_default();
        let key = p.file_stem().map(|s| s.to_string_lossy().to_string()).unwrap_or_default();
        if is_tmp(&p) {
            if old_tmp(&p) {
                doomed.push(p);
            }
        } else if !keep_stage.contains(stage.as_str()) && !live_cases.contains(&key) {
            doomed.push(p);
        }
    }
    let bytes: u64 = doomed.iter().filter_map(|p| p.metadata().ok()).map(|m| m.len()).sum();
    let verb = if dry_run { "would remove" } else { "removed" };
    for p in &doomed {
        if !dry_run {
            std::fs::remove_file(p)?;
        }
    }
    println!("gc: {verb} {} files, {:.1} MB", doomed.len(), bytes as f64 / 1e6);
    Ok(0)
}

fn entry_path(store: &Store, stage: &str, key: &str) -> PathBuf {
    store.root().join("stages").join(stage).join(format!("{key}.json"))
}
