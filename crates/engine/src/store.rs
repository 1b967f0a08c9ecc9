//! The content-addressed cache on disk.
//!
//! ```text
//! cache/objects/ab/<blake3 of bytes>      artifact bytes (Parquet, PNG), named by content
//! cache/stages/<stage>/<key>.json         stage entry: pre-image, outputs, case keys
//! cache/cases/<stage>/ab/<key>.json       one case's result with its content hash
//! cache/refs/<stage>.json                 pre-image of the stage's last run (for `explain`)
//! ```
//!
//! Every file is written to a temporary file in its own directory and renamed into place, so a
//! reader sees either nothing or a complete file; objects, stage entries and refs are fsynced
//! first, case entries are not (their hash check on read covers a crash). A stage entry is written only
//! after all of its objects, so a writer killed half way leaves no entry that points at missing
//! data. Every read is verified (objects against their name, case results against their
//! recorded hash, entries against their key); what fails is reported as [`Lookup::Corrupt`] and
//! recomputed by the caller, never used. Concurrent writers of one key write identical content;
//! the last rename wins and both finish. There is no lock file to leave behind.

use std::collections::BTreeSet;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

use serde::{de::DeserializeOwned, Deserialize, Serialize};
use serde_json::Value;
use thiserror::Error;

use super::key::{content_hash, KeyKind, Preimage};

#[derive(Debug, Error)]
pub enum StoreError {
    #[error("cache I/O at {path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("cache object {0} is missing")]
    MissingObject(String),
    #[error("cache object {hash} is corrupt: {why}")]
    CorruptObject { hash: String, why: String },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> StoreError + '_ {
    move |source| StoreError::Io { path: path.to_path_buf(), source }
}

/// The result of looking an entry up.
#[derive(Debug)]
pub enum Lookup<T> {
    Hit(T),
    Miss,
    /// The entry exists but cannot be trusted; the text says why.
    Corrupt(String),
}

/// Where a stage output is published besides the cache.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum Publish {
    No,
    /// A file in the results directory.
    Results(String),
    /// A file in the figures directory.
    Figures(String),
}

/// One output of a stage as recorded in its entry.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OutputRecord {
    pub name: String,
    pub hash: String,
    pub size: u64,
    pub publish: Publish,
}

/// A completed stage: written last, after its objects.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StageEntry {
    pub key: String,
    pub preimage: Preimage,
    pub outputs: Vec<OutputRecord>,
    /// Keys of the case entries this run used (kept alive by `gc`).
    pub cases: Vec<String>,
    /// Seconds the stage took when it was computed (provenance only).
    pub wall_s: f64,
    /// Content hash of the entry's canonical JSON with this field empty, set by `put_stage`:
    /// the key covers only the pre-image, this covers the outputs' names, hashes and
    /// destinations too (a damaged name would otherwise publish to the wrong file).
    #[serde(default)]
    pub integrity: String,
}

impl StageEntry {
    fn seal(&self) -> String {
        let mut e = self.clone();
        e.integrity = String::new();
        content_hash(&to_json(&e))
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CaseEntry {
    pub key: String,
    pub case: String,
    pub result: Value,
    /// Content hash of the canonical JSON of `result`.
    pub hash: String,
}

#[derive(Debug, Clone)]
pub struct Store {
    root: PathBuf,
}

impl Store {
    pub fn new(root: impl Into<PathBuf>) -> Self {
        Self { root: root.into() }
    }

    pub fn root(&self) -> &Path {
        &self.root
    }

    fn object_path(&self, hash: &str) -> PathBuf {
        self.root.join("objects").join(&hash[..2]).join(hash)
    }

    fn stage_path(&self, stage: &str, key: &str) -> PathBuf {
        self.root.join("stages").join(stage).join(format!("{key}.json"))
    }

    fn case_path(&self, stage: &str, key: &str) -> PathBuf {
        self.root.join("cases").join(stage).join(&key[..2]).join(format!("{key}.json"))
    }

    fn ref_path(&self, stage: &str) -> PathBuf {
        self.root.join("refs").join(format!("{stage}.json"))
    }

    /// Stores bytes under their content hash (rewriting a damaged copy) and returns the hash.
    pub fn put_object(&self, bytes: &[u8]) -> Result<String, StoreError> {
        let hash = content_hash(bytes);
        let path = self.object_path(&hash);
        if fs::read(&path).map(|b| content_hash(&b) == hash).unwrap_or(false) {
            return Ok(hash);
        }
        write_atomic(&path, bytes)?;
        Ok(hash)
    }

    /// Reads an object and checks its bytes against its name.
    pub fn get_object(&self, hash: &str) -> Result<Vec<u8>, StoreError> {
        let path = self.object_path(hash);
        let bytes = match fs::read(&path) {
            Ok(b) => b,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Err(StoreError::MissingObject(hash.to_string())),
            Err(e) => return Err(io(&path)(e)),
        };
        let found = content_hash(&bytes);
        if found != hash {
            return Err(StoreError::CorruptObject { hash: hash.to_string(), why: format!("{} bytes hash to {}", bytes.len(), &found[..12]) });
        }
        Ok(bytes)
    }

    pub fn put_stage(&self, entry: &StageEntry) -> Result<(), StoreError> {
        let path = self.stage_path(&entry.preimage.stage, &entry.key);
        let mut sealed = entry.clone();
        sealed.integrity = entry.seal();
        write_atomic(&path, &to_json(&sealed))
    }

    pub fn get_stage(&self, stage: &str, key: &str) -> Lookup<StageEntry> {
        let path = self.stage_path(stage, key);
        match read_json::<StageEntry>(&path) {
            Lookup::Hit(e) if e.key != key || e.preimage.key(KeyKind::Stage) != key => {
                Lookup::Corrupt(format!("{}: pre-image does not hash to its key", path.display()))
            }
            Lookup::Hit(e) if e.integrity != e.seal() => Lookup::Corrupt(format!("{}: entry does not match its integrity hash", path.display())),
            other => other,
        }
    }

    pub fn put_case(&self, stage: &str, key: &str, case: &str, result: Value) -> Result<(), StoreError> {
        let hash = content_hash(&to_json(&result));
        let entry = CaseEntry { key: key.to_string(), case: case.to_string(), result, hash };
        write_renamed(&self.case_path(stage, key), &to_json(&entry), false)
    }

    pub fn get_case(&self, stage: &str, key: &str) -> Lookup<CaseEntry> {
        let path = self.case_path(stage, key);
        match read_json::<CaseEntry>(&path) {
            Lookup::Hit(e) if e.key != key || content_hash(&to_json(&e.result)) != e.hash => {
                Lookup::Corrupt(format!("{}: result does not match its hash", path.display()))
            }
            other => other,
        }
    }

    /// Whether any case of `stage` was ever cached (so the stage has case-level work to count).
    pub fn has_cases(&self, stage: &str) -> bool {
        self.root.join("cases").join(stage).is_dir()
    }

    pub fn put_ref(&self, pre: &Preimage) -> Result<(), StoreError> {
        write_atomic(&self.ref_path(&pre.stage), &to_json(pre))
    }

    pub fn get_ref(&self, stage: &str) -> Option<Preimage> {
        match read_json(&self.ref_path(stage)) {
            Lookup::Hit(p) => Some(p),
            _ => None,
        }
    }

    /// Every file under a cache sub-directory (`objects`, `stages`, `cases`), for `gc`.
    pub fn files(&self, sub: &str) -> Vec<PathBuf> {
        let mut out = Vec::new();
        walk(&self.root.join(sub), &mut out);
        out.sort();
        out
    }
}

// Garbage collection: the layout stays the store's; the caller only says what is alive.

/// What some configurations reach.
#[derive(Debug, Default)]
pub struct Live {
    /// (stage, key) of every entry to keep; its objects and case entries stay alive too.
    pub entries: BTreeSet<(String, String)>,
    /// Stages whose every entry is kept (not fresh for some configuration, so which entries
    /// it will need is not known).
    pub whole_stages: BTreeSet<String>,
}

/// What a collection removed (or would remove).
#[derive(Debug, Default)]
pub struct Swept {
    pub files: Vec<PathBuf>,
    pub bytes: u64,
}

/// Temporary files older than this are debris of killed writers.
const TMP_AGE: Duration = Duration::from_secs(3600);

fn is_tmp(p: &Path) -> bool {
    p.file_name().is_some_and(|n| n.to_string_lossy().starts_with(".tmp-"))
}

fn old(p: &Path) -> bool {
    p.metadata().and_then(|m| m.modified()).is_ok_and(|t| SystemTime::now().duration_since(t).unwrap_or_default() > TMP_AGE)
}

impl Store {
    /// Removes every entry, object and case entry that `live` does not reach, and temporary
    /// files older than an hour; with `dry_run`, only lists them.
    pub fn collect(&self, live: &Live, dry_run: bool) -> Result<Swept, StoreError> {
        let mut objects: BTreeSet<String> = BTreeSet::new();
        let mut cases: BTreeSet<String> = BTreeSet::new();
        let mut doomed = Vec::new();
        let entry_of = |p: &Path| std::fs::read(p).ok().and_then(|b| serde_json::from_slice::<StageEntry>(&b).ok());
        for p in self.files("stages") {
            let stage = p.parent().and_then(|d| d.file_name()).map(|s| s.to_string_lossy().to_string()).unwrap_or_default();
            let key = p.file_stem().map(|s| s.to_string_lossy().to_string()).unwrap_or_default();
            if is_tmp(&p) {
                if old(&p) {
                    doomed.push(p);
                }
                continue;
            }
            if live.whole_stages.contains(&stage) || live.entries.contains(&(stage, key)) {
                if let Some(e) = entry_of(&p) {
                    objects.extend(e.outputs.iter().map(|o| o.hash.clone()));
                    cases.extend(e.cases.iter().cloned());
                }
            } else {
                doomed.push(p);
            }
        }
        for p in self.files("objects") {
            let name = p.file_name().map(|s| s.to_string_lossy().to_string()).unwrap_or_default();
            if (is_tmp(&p) && old(&p)) || (!is_tmp(&p) && !objects.contains(&name)) {
                doomed.push(p);
            }
        }
        for p in self.files("cases") {
            let stage = p.parent().and_then(|d| d.parent()).and_then(|d| d.file_name()).map(|s| s.to_string_lossy().to_string()).unwrap_or_default();
            let key = p.file_stem().map(|s| s.to_string_lossy().to_string()).unwrap_or_default();
            if is_tmp(&p) {
                if old(&p) {
                    doomed.push(p);
                }
            } else if !live.whole_stages.contains(&stage) && !cases.contains(&key) {
                doomed.push(p);
            }
        }
        let bytes = doomed.iter().filter_map(|p| p.metadata().ok()).map(|m| m.len()).sum();
        if !dry_run {
            for p in &doomed {
                std::fs::remove_file(p).map_err(|source| StoreError::Io { path: p.clone(), source })?;
            }
        }
        Ok(Swept { files: doomed, bytes })
    }
}

fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(rd) = fs::read_dir(dir) else { return };
    for e in rd.flatten() {
        let p = e.path();
        if p.is_dir() {
            walk(&p, out);
        } else {
            out.push(p);
        }
    }
}

fn to_json<T: Serialize + ?Sized>(v: &T) -> Vec<u8> {
    serde_json::to_vec(v).expect("cache records always serialise")
}

fn read_json<T: DeserializeOwned>(path: &Path) -> Lookup<T> {
    match fs::read(path) {
        Ok(bytes) => match serde_json::from_slice(&bytes) {
            Ok(v) => Lookup::Hit(v),
            Err(e) => Lookup::Corrupt(format!("{}: {e}", path.display())),
        },
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Lookup::Miss,
        Err(e) => Lookup::Corrupt(format!("{}: {e}", path.display())),
    }
}

/// Temporary files are named `.tmp-<writer's pid>-<random>`.
const TEMP_PREFIX: &str = ".tmp-";
/// A temporary file older than this is a leftover whoever wrote it.
const TEMP_MAX_AGE: std::time::Duration = std::time::Duration::from_secs(3600);

/// Removes the temporary files that killed writers left under `dirs` (recursively) and returns
/// how many. A temporary file is removed only if no live writer owns it: the pid in its name is
/// not a running process (checked through /proc), or it is older than an hour (a write takes
/// milliseconds), which also covers files of older versions without a pid.
pub fn sweep_temps(dirs: &[&Path]) -> usize {
    let procfs = Path::new("/proc/self").exists();
    let mut files = Vec::new();
    for d in dirs {
        walk(d, &mut files);
    }
    let mut removed = 0;
    for p in files {
        let Some(name) = p.file_name().and_then(|n| n.to_str()) else { continue };
        let Some(rest) = name.strip_prefix(TEMP_PREFIX) else { continue };
        let pid = rest.split('-').next().and_then(|s| s.parse::<u32>().ok());
        let dead = match pid {
            Some(pid) if procfs => pid != std::process::id() && !Path::new("/proc").join(pid.to_string()).exists(),
            _ => false,
        };
        let old = fs::metadata(&p).and_then(|m| m.modified()).ok().and_then(|t| t.elapsed().ok()).is_some_and(|age| age > TEMP_MAX_AGE);
        if (dead || old) && fs::remove_file(&p).is_ok() {
            removed += 1;
        }
    }
    removed
}

/// Writes `bytes` to `path` through a fsynced temporary file in the same directory.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), StoreError> {
    write_renamed(path, bytes, true)
}

/// Writes through a temporary file and a rename; `durable` adds the fsync. Case entries skip
/// it: a case entry damaged by a crash fails its hash check on read and is recomputed, so
/// fsync would buy durability of cheap results, not correctness (and cost ~2 ms per case).
fn write_renamed(path: &Path, bytes: &[u8], durable: bool) -> Result<(), StoreError> {
    let dir = path.parent().expect("cache paths have a parent");
    fs::create_dir_all(dir).map_err(io(dir))?;
    let prefix = format!("{TEMP_PREFIX}{}-", std::process::id());
    let mut tmp = tempfile::Builder::new().prefix(&prefix).tempfile_in(dir).map_err(io(dir))?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        // tempfile creates 0600; cache and results are ordinary readable files.
        tmp.as_file().set_permissions(fs::Permissions::from_mode(0o644)).map_err(io(path))?;
    }
    tmp.write_all(bytes).map_err(io(path))?;
    if durable {
        tmp.as_file().sync_all().map_err(io(path))?;
    }
    tmp.persist(path).map_err(|e| StoreError::Io { path: path.to_path_buf(), source: e.error })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn objects_are_verified_and_damage_is_repaired() {
        let dir = tempfile::tempdir().unwrap();
        let s = Store::new(dir.path());
        let h = s.put_object(b"hello").unwrap();
        assert_eq!(s.get_object(&h).unwrap(), b"hello");
        fs::write(s.object_path(&h), b"hell").unwrap();
        assert!(matches!(s.get_object(&h), Err(StoreError::CorruptObject { .. })));
        s.put_object(b"hello").unwrap();
        assert_eq!(s.get_object(&h).unwrap(), b"hello");
        assert!(matches!(s.get_object(&"0".repeat(64)), Err(StoreError::MissingObject(_))));
    }

    #[test]
    fn case_results_round_trip_exactly() {
        // serde_json's default float parser is not exact; `float_roundtrip` makes it so, and
        // without it cached results would differ from fresh ones by an ulp (and fail the hash).
        let dir = tempfile::tempdir().unwrap();
        let s = Store::new(dir.path());
        let mut r = rng::stream(9, "t", "floats");
        let xs: Vec<f64> = (0..2000).map(|_| (rng::uniform(&mut r) - 0.5) * 10f64.powi((rng::uniform(&mut r) * 40.0) as i32 - 20)).collect();
        let key = "ef".repeat(32);
        s.put_case("c", &key, "x", serde_json::to_value(&xs).unwrap()).unwrap();
        let Lookup::Hit(e) = s.get_case("c", &key) else { panic!("entry must verify") };
        let back: Vec<f64> = serde_json::from_value(e.result).unwrap();
        assert!(back.iter().zip(&xs).all(|(a, b)| a.to_bits() == b.to_bits()));
    }

    #[test]
    fn a_stage_entry_with_a_damaged_output_record_is_not_trusted() {
        let dir = tempfile::tempdir().unwrap();
        let s = Store::new(dir.path());
        let pre = Preimage {
            schema: 1,
            stage: "modes".into(),
            stage_version: 1,
            code: "c".into(),
            params: json!({"a": 1}),
            sources: Default::default(),
            inputs: Default::default(),
        };
        let key = pre.key(KeyKind::Stage);
        let out = OutputRecord { name: "modes".into(), hash: "ab".repeat(32), size: 3, publish: Publish::Results("modes.parquet".into()) };
        let entry = StageEntry { key: key.clone(), preimage: pre, outputs: vec![out], cases: vec![], wall_s: 0.5, integrity: String::new() };
        s.put_stage(&entry).unwrap();
        assert!(matches!(s.get_stage("modes", &key), Lookup::Hit(_)));
        // Damage the key does not cover: the destination, the output's name, the wall time.
        let p = s.stage_path("modes", &key);
        let text = fs::read_to_string(&p).unwrap();
        for (from, to) in [("modes.parquet", "modes.parqueu"), ("\"name\":\"modes\"", "\"name\":\"model\""), ("0.5", "0.6")] {
            assert!(text.contains(from), "{from}");
            fs::write(&p, text.replacen(from, to, 1)).unwrap();
            assert!(matches!(s.get_stage("modes", &key), Lookup::Corrupt(_)), "{from} -> {to} must be detected");
        }
    }

    #[test]
    fn leftover_temporary_files_are_swept_but_live_ones_kept() {
        let dir = tempfile::tempdir().unwrap();
        let sub = dir.path().join("cases/coupled/ab");
        fs::create_dir_all(&sub).unwrap();
        // pid_max is at most 2^22 on Linux: this writer cannot be alive.
        let dead = sub.join(".tmp-4194999-abc");
        let mine = sub.join(format!(".tmp-{}-def", std::process::id()));
        let other = sub.join("ab12.json");
        for p in [&dead, &mine, &other] {
            fs::write(p, b"x").unwrap();
        }
        let n = sweep_temps(&[dir.path()]);
        assert_eq!(n, 1);
        assert!(!dead.exists() && mine.exists() && other.exists());
    }

    #[test]
    fn case_entries_are_verified() {
        let dir = tempfile::tempdir().unwrap();
        let s = Store::new(dir.path());
        let key = "ab".repeat(32);
        s.put_case("coupled", &key, "b1", json!({"rd": 1.5})).unwrap();
        assert!(matches!(s.get_case("coupled", &key), Lookup::Hit(_)));
        let p = s.case_path("coupled", &key);
        let text = fs::read_to_string(&p).unwrap().replace("1.5", "2.5");
        fs::write(&p, text).unwrap();
        assert!(matches!(s.get_case("coupled", &key), Lookup::Corrupt(_)));
        fs::write(&p, b"{\"key\":").unwrap();
        assert!(matches!(s.get_case("coupled", &key), Lookup::Corrupt(_)));
        assert!(matches!(s.get_case("coupled", &"cd".repeat(32)), Lookup::Miss));
    }
}
