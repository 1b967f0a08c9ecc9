//! Copies published artifacts into `results/` and `figures/` and keeps the provenance manifest.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::key::content_hash;
use super::runner::Report;
use super::store::{write_atomic, Publish, StoreError};

/// Provenance of one published file: recorded, never part of a key.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FileRecord {
    pub stage: String,
    pub key: String,
    pub hash: String,
    pub params: Value,
    pub crate_version: String,
    pub git_commit: Option<String>,
    pub git_dirty: Option<bool>,
    pub rustc: String,
    pub wall_s: Option<f64>,
}

#[derive(Debug, Default, Serialize, Deserialize)]
pub struct Manifest {
    pub files: BTreeMap<String, FileRecord>,
}

/// Where published files go.
pub struct Destinations {
    pub results: PathBuf,
    pub figures: PathBuf,
}

impl Destinations {
    fn path(&self, p: &Publish) -> Option<PathBuf> {
        match p {
            Publish::No => None,
            Publish::Results(f) => Some(self.results.join(f)),
            Publish::Figures(f) => Some(self.figures.join(f)),
        }
    }

    /// Writes every published output of the reports whose content differs from what is on
    /// disk, then merges their provenance into `manifest.json` (written last). Returns the paths
    /// written.
    pub fn publish(&self, reports: &[Report]) -> Result<Vec<PathBuf>, StoreError> {
        let (commit, dirty) = git_state();
        let mut written = Vec::new();
        let manifest_path = self.results.join("manifest.json");
        let mut manifest: Manifest = std::fs::read(&manifest_path)
            .ok()
            .and_then(|b| serde_json::from_slice(&b).ok())
            .unwrap_or_default();
        let before = serde_json::to_vec(&manifest).unwrap_or_default();
        for r in reports {
            for a in &r.outputs {
                let Some(path) = self.path(&a.record.publish) else { continue };
                let same = std::fs::read(&path).map(|b| content_hash(&b) == a.record.hash).unwrap_or(false);
                if !same {
                    write_atomic(&path, &a.bytes)?;
                    written.push(path.clone());
                }
                let record = FileRecord {
                    stage: r.stage.to_string(),
                    key: r.key.clone().unwrap_or_default(),
                    hash: a.record.hash.clone(),
                    params: r.preimage.as_ref().map_or(Value::Null, |p| p.params.clone()),
                    crate_version: env!("CARGO_PKG_VERSION").to_string(),
                    git_commit: commit.clone(),
                    git_dirty: dirty,
                    rustc: env!("REPRO_RUSTC_VERSION").to_string(),
                    wall_s: r.wall_s,
                };
                let name = display(&path);
                // Keep the earlier record (and its wall time) when nothing about the file changed.
                let keep = manifest.files.get(&name).is_some_and(|old| {
                    old.hash == record.hash && old.key == record.key && old.git_commit == record.git_commit
                        && old.git_dirty == record.git_dirty
                });
                if !keep {
                    manifest.files.insert(name, record);
                }
            }
        }
        let after = serde_json::to_vec(&manifest).unwrap_or_default();
        if after != before || !manifest_path.exists() {
            let pretty = serde_json::to_vec_pretty(&manifest).expect("manifest serialises");
            write_atomic(&manifest_path, &pretty)?;
        }
        Ok(written)
    }
}

fn display(p: &Path) -> String {
    p.to_string_lossy().replace('\\', "/")
}

fn git_state() -> (Option<String>, Option<bool>) {
    let run = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let commit = run(&["rev-parse", "HEAD"]);
    let dirty = commit
        .as_ref()
        .and_then(|_| run(&["status", "--porcelain", "--untracked-files=no"]))
        .map(|s| !s.is_empty());
    (commit, dirty)
}
