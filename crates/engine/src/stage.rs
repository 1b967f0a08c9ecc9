//! The stage contract and the context a running stage sees.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use serde::{de::DeserializeOwned, Serialize};
use serde_json::Value;
use thiserror::Error;

use super::fingerprint::{Code, Fingerprints};
use super::key::{KeyKind, Preimage, KEY_SCHEMA};
use super::shard::{Scope, Tally};
use super::store::{Lookup, OutputRecord, Publish, Store};
use super::table::{Table, TableError};

#[derive(Debug, Error)]
pub enum StageError {
    #[error("upstream artifact {0} is not available")]
    MissingInput(String),
    #[error("{0}")]
    Table(#[from] TableError),
    #[error("{0}")]
    Store(#[from] super::store::StoreError),
    #[error("the stage's parameters do not serialise: {0}")]
    Params(String),
    #[error("{0}")]
    Failed(String),
    /// The stage stopped after its case-level work, as its scope asked (a shard or a census).
    #[error("stopped after its cases (a shard or a count)")]
    Stopped,
}

impl StageError {
    pub fn failed(msg: impl std::fmt::Display) -> Self {
        StageError::Failed(msg.to_string())
    }
}

/// An output as its consumers name it: the stage that produces it and the output's name. A
/// producing stage exports one constant per output; a consumer reads through it
/// ([`Ctx::read`]) and lists it in [`Stage::READS`], from which [`super::Pipeline::new`] checks
/// [`Stage::DEPS`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct Handle {
    pub stage: &'static str,
    /// The output's name, or for a family the prefix of its members' names.
    pub name: &'static str,
    /// A family of outputs, one for each id: `deck_b` + `2`.
    pub family: bool,
}

impl Handle {
    pub const fn new(stage: &'static str, name: &'static str) -> Handle {
        Handle { stage, name, family: false }
    }

    /// A family of outputs named `prefix` followed by an id (a bridge's: `deck_b2`).
    pub const fn family(stage: &'static str, prefix: &'static str) -> Handle {
        Handle { stage, name: prefix, family: true }
    }

    /// Whether an output named `name` is this handle's: the name itself, or for a family the
    /// prefix followed by digits.
    pub fn names(&self, name: &str) -> bool {
        if self.family {
            name.strip_prefix(self.name).is_some_and(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()))
        } else {
            name == self.name
        }
    }
}

/// One artifact a stage produces.
#[derive(Debug, Clone)]
pub struct Output {
    pub name: String,
    pub bytes: Vec<u8>,
    pub publish: Publish,
}

impl Output {
    /// A table, stored as Parquet and published as `results/<file>` when `file` is given.
    pub fn table(name: &str, table: &Table, file: Option<&str>) -> Result<Self, StageError> {
        Ok(Self { name: name.to_string(), bytes: table.to_parquet()?, publish: file.map_or(Publish::No, |f| Publish::Results(f.to_string())) })
    }

    /// [`Output::table`] under its handle's name.
    pub fn of(handle: Handle, table: &Table, file: Option<&str>) -> Result<Self, StageError> {
        Self::table(handle.name, table, file)
    }
}

/// A stage's output as it is available downstream: its record and its (verified) bytes.
#[derive(Debug, Clone)]
pub struct Artifact {
    pub record: OutputRecord,
    pub bytes: Arc<Vec<u8>>,
}

/// A node of the DAG. The stage's computation sees only [`Stage::Params`], the typed slice of
/// the plan that its key covers: the application wires each stage to a function that cuts
/// that slice from its plan ([`wire`]), so reading a plan value outside the key is a compile
/// error, not a stale cache.
pub trait Stage: Sync {
    /// Everything the computation reads from the plan; its canonical JSON is hashed into the key.
    type Params: Serialize + Sync;
    const ID: &'static str;
    /// The package whose library holds this stage's code (`env!("CARGO_PKG_NAME")`). Its code
    /// fingerprint is that package's build closure: the sources of every workspace crate it
    /// links, the locked external crates and the compiler (see [`super::fingerprint`]).
    const PACKAGE: &'static str;
    /// Upstream stage ids; each must come earlier in the pipeline.
    const DEPS: &'static [&'static str];
    /// The upstream outputs the stage reads by handle. When given, [`super::Pipeline::new`]
    /// checks that their stages are exactly [`Stage::DEPS`].
    const READS: &'static [Handle] = &[];
    /// The outputs the stage writes that others read, by handle (a family stands for its
    /// members: `deck_b2`, `deck_b5`). When given, [`super::Pipeline::new`] checks that
    /// every handle a stage reads is among its producer's, and the runner that every output of
    /// a run is one of them.
    const WRITES: &'static [Handle] = &[];
    /// Bump to force a recompute when nothing else in the key would change.
    const VERSION: u32 = 1;
    /// A stage run only when named (`repro run tails`): `all` leaves it out, with what only it
    /// needs upstream.
    const ON_DEMAND: bool = false;
    fn run(&self, params: &Self::Params, ctx: &Ctx) -> Result<Vec<Output>, StageError>;
    /// Lines for a person, printed after the stage computes (e.g. a comparison with the paper).
    fn summary(&self, _outputs: &[Artifact]) -> Vec<String> {
        Vec::new()
    }
}

/// The object-safe face of a wired [`Stage`], which the runner holds.
pub trait Node<P>: Sync {
    fn id(&self) -> &'static str;
    fn deps(&self) -> &'static [&'static str];
    fn reads(&self) -> &'static [Handle];
    fn writes(&self) -> &'static [Handle];
    fn on_demand(&self) -> bool;
    fn version(&self) -> u32;
    /// The package whose closure is the stage's code fingerprint.
    fn package(&self) -> &'static str;
    /// The stage type's path (`repro_stage_modes::Modes`): its first segment is the crate the
    /// stage's code is in, which must be [`Node::package`]'s (a test of the application checks).
    fn type_name(&self) -> &'static str;
    fn code(&self) -> Result<Code, StageError>;
    /// The parameter slice, serialised for the key.
    fn params_value(&self, plan: &P) -> Result<Value, StageError>;
    /// Runs the stage on the parameter slice of `plan` (the one `params_value` serialised).
    fn run_plan(&self, plan: &P, ctx: &Ctx) -> Result<Vec<Output>, StageError>;
    fn summary(&self, outputs: &[Artifact]) -> Vec<String>;
}

/// A stage, the function that cuts its slice from a plan `P`, and its code fingerprint.
pub struct Wired<S: Stage, P> {
    stage: S,
    slice: fn(&P) -> S::Params,
    code: Option<Code>,
}

/// Wires `stage` to a plan type: `slice` is the only way its computation sees the plan, and its
/// value is hashed into the key, so the wiring code can change what a stage computes only
/// through the key. The code fingerprint is `prints`' entry for the stage's package.
pub fn wire<P: 'static, S: Stage + 'static>(stage: S, slice: fn(&P) -> S::Params, prints: &Fingerprints) -> Box<dyn Node<P>> {
    Box::new(Wired { stage, slice, code: prints.get(S::PACKAGE).cloned() })
}

impl<P, S: Stage> Node<P> for Wired<S, P> {
    fn id(&self) -> &'static str {
        S::ID
    }
    fn deps(&self) -> &'static [&'static str] {
        S::DEPS
    }
    fn reads(&self) -> &'static [Handle] {
        S::READS
    }
    fn writes(&self) -> &'static [Handle] {
        S::WRITES
    }
    fn on_demand(&self) -> bool {
        S::ON_DEMAND
    }
    fn version(&self) -> u32 {
        S::VERSION
    }
    fn package(&self) -> &'static str {
        S::PACKAGE
    }
    fn type_name(&self) -> &'static str {
        std::any::type_name::<S>()
    }
    fn code(&self) -> Result<Code, StageError> {
        self.code.clone().ok_or_else(|| StageError::failed(format!("stage {}: no code fingerprint for package {}", S::ID, S::PACKAGE)))
    }
    fn params_value(&self, plan: &P) -> Result<Value, StageError> {
        serde_json::to_value((self.slice)(plan)).map_err(|e| StageError::Params(e.to_string()))
    }
    fn run_plan(&self, plan: &P, ctx: &Ctx) -> Result<Vec<Output>, StageError> {
        self.stage.run(&(self.slice)(plan), ctx)
    }
    fn summary(&self, outputs: &[Artifact]) -> Vec<String> {
        self.stage.summary(outputs)
    }
}

/// One independent unit of work inside a stage, cached under its own key.
#[derive(Debug, Clone)]
pub struct CaseSpec {
    /// Human-readable id, e.g. `b2-lc1-v60-poor-r07`.
    pub id: String,
    /// Everything the case's result depends on (including hashes of the upstream artifacts it
    /// reads): this, not the stage's whole parameter slice, is its key.
    pub params: Value,
}

impl CaseSpec {
    /// A case keyed by a typed key struct.
    pub fn new(id: String, key: &impl Serialize) -> Result<Self, StageError> {
        Ok(CaseSpec { id, params: serde_json::to_value(key).map_err(|e| StageError::Params(e.to_string()))? })
    }
}

/// The batches [`Ctx::case_batches`] forms of `cases`: those of one `batch` id together, in
/// case order, at most `max` to a batch.
pub fn batches_of(batch: &[u64], cases: &[usize], max: usize) -> Vec<Vec<usize>> {
    let mut groups: BTreeMap<u64, Vec<usize>> = BTreeMap::new();
    for &i in cases {
        groups.entry(batch[i]).or_default().push(i);
    }
    groups.values().flat_map(|g| g.chunks(max.max(1)).map(<[usize]>::to_vec)).collect()
}

/// What a running stage can reach: its inputs and the case cache. Not the plan: the stage's
/// parameters come to `run` as its typed slice.
pub struct Ctx<'a> {
    pub(crate) stage: &'static str,
    pub(crate) version: u32,
    pub(crate) code: String,
    /// The first line of the compiler's `rustc -vV` (the code fingerprint's `compiler` entry).
    pub(crate) compiler: String,
    pub(crate) inputs: &'a BTreeMap<String, (String, Arc<Vec<u8>>)>,
    pub(crate) store: &'a Store,
    pub(crate) progress: bool,
    pub(crate) case_keys: Mutex<Vec<String>>,
    /// What the stage counted of its work, by name.
    pub(crate) work: Mutex<BTreeMap<&'static str, u64>>,
    pub(crate) computed: AtomicUsize,
    pub(crate) cached: AtomicUsize,
    /// Which cases to compute; a shard or a census stops the stage after them.
    pub(crate) scope: Scope,
    pub(crate) tally: Tally,
}

impl Ctx<'_> {
    /// The bytes of upstream output `dep/name`.
    pub fn input(&self, dep: &str, name: &str) -> Result<&[u8], StageError> {
        let id = format!("{dep}/{name}");
        self.inputs.get(&id).map(|(_, b)| b.as_slice()).ok_or(StageError::MissingInput(id))
    }

    /// The content hash of upstream output `dep/name`, for case keys.
    pub fn input_hash(&self, dep: &str, name: &str) -> Result<&str, StageError> {
        let id = format!("{dep}/{name}");
        self.inputs.get(&id).map(|(h, _)| h.as_str()).ok_or(StageError::MissingInput(id))
    }

    pub fn table(&self, dep: &str, name: &str) -> Result<Table, StageError> {
        Ok(Table::from_parquet(self.input(dep, name)?)?)
    }

    /// The upstream table of `handle`.
    pub fn read(&self, handle: Handle) -> Result<Table, StageError> {
        self.table(handle.stage, handle.name)
    }

    /// The member `id` of a family of upstream outputs (`deck_b` + `2`).
    pub fn read_of(&self, handle: Handle, id: &str) -> Result<Table, StageError> {
        debug_assert!(handle.family, "{}/{} is one output, not a family", handle.stage, handle.name);
        self.table(handle.stage, &format!("{}{id}", handle.name))
    }

    /// Counts `n` units of the stage's work (`crossings`, `steps`, `draws`), shown after it
    /// computes beside its wall and thread time.
    pub fn count(&self, what: &'static str, n: u64) {
        if let Ok(mut w) = self.work.lock() {
            *w.entry(what).or_insert(0) += n;
        }
    }

    /// The running stage's code fingerprint (its package's closure), for a provenance record.
    pub fn code_hash(&self) -> &str {
        &self.code
    }

    /// The compiler that built the running stage, as its code fingerprint names it ("" if the
    /// fingerprint does not).
    pub fn compiler(&self) -> &str {
        &self.compiler
    }

    /// Runs `f(i)` for every case not already in the cache, in parallel, and returns all
    /// results in case order. Each result is written as soon as it is computed, so a killed run
    /// keeps what it finished; a case that fails is not cached, and the first failure (in case
    /// order) is returned after the others finish. Under a shard scope only the shard's cases
    /// are looked up and computed, under a census scope none is computed; both then return
    /// [`StageError::Stopped`] (see `super::shard`). A failed cache write stops the stage at
    /// once: no case starts after it, the results of those running are dropped, and that
    /// write's error (naming the path) is returned.
    pub fn cases<R, F>(&self, specs: &[CaseSpec], f: F) -> Result<Vec<R>, StageError>
    where
        R: Serialize + DeserializeOwned + Send,
        F: Fn(usize) -> Result<R, StageError> + Sync,
    {
        let batch: Vec<u64> = (0..specs.len() as u64).collect();
        self.case_batches(specs, &batch, 1, |ix| ix.iter().map(|&i| f(i)).collect())
    }

    /// [`Ctx::cases`] for cases computed together: the cases to compute with the same
    /// `batch[i]` go to `f` in batches of at most `max_batch` (in case order), and `f` returns
    /// one result per case given. What a case gives must not depend on its batch (the caller's
    /// promise: the batch is only a way to share work), so the cache holds each case alone and
    /// a shard or a rerun may batch it differently.
    pub fn case_batches<R, F>(&self, specs: &[CaseSpec], batch: &[u64], max_batch: usize, f: F) -> Result<Vec<R>, StageError>
    where
        R: Serialize + DeserializeOwned + Send,
        F: Fn(&[usize]) -> Vec<Result<R, StageError>> + Sync,
    {
        assert_eq!(batch.len(), specs.len(), "one batch id per case");
        // Keys and lookups in parallel too: at 10^5-10^6 cases an assembly run is mostly these.
        let (stage, version, code, store) = (self.stage, self.version, &self.code, self.store);
        let keys: Vec<String> = specs
            .par_iter()
            .map(|s| {
                Preimage {
                    schema: KEY_SCHEMA,
                    stage: stage.to_string(),
                    stage_version: version,
                    code: code.clone(),
                    params: s.params.clone(),
                    inputs: BTreeMap::new(),
                    sources: BTreeMap::new(),
                }
                .key(KeyKind::Case)
            })
            .collect();
        let mine = match self.scope {
            Scope::Shard(s) => s.select_batches(&keys, batch, max_batch),
            Scope::All | Scope::Census => vec![true; keys.len()],
        };
        self.tally.total.fetch_add(keys.len(), Ordering::Relaxed);
        self.tally.in_scope.fetch_add(mine.iter().filter(|m| **m).count(), Ordering::Relaxed);
        let mut results: Vec<Option<R>> = keys
            .par_iter()
            .enumerate()
            .map(|(i, key)| {
                if !mine[i] {
                    return None;
                }
                match store.get_case(stage, key) {
                    Lookup::Hit(e) => serde_json::from_value(e.result).ok(),
                    Lookup::Corrupt(why) => {
                        eprintln!("warning: stage {stage}: case {} corrupt ({why}); recomputing", specs[i].id);
                        None
                    }
                    Lookup::Miss => None,
                }
            })
            .collect();
        let todo: Vec<usize> = (0..keys.len()).filter(|&i| mine[i] && results[i].is_none()).collect();
        self.cached.fetch_add(mine.iter().filter(|m| **m).count() - todo.len(), Ordering::Relaxed);
        if self.scope == Scope::Census {
            return Err(StageError::Stopped);
        }
        let bar = self.bar(todo.len() as u64);
        let abort = AtomicBool::new(false);
        let io_error: Mutex<Option<StageError>> = Mutex::new(None);
        let chunks = batches_of(batch, &todo, max_batch);
        let mut computed: Vec<(usize, Result<R, StageError>)> = chunks
            .par_iter()
            .flat_map_iter(|chunk| {
                let rs: Vec<Result<R, StageError>> = if abort.load(Ordering::Relaxed) {
                    chunk.iter().map(|_| Err(StageError::failed("abandoned after a failed cache write"))).collect()
                } else {
                    f(chunk)
                };
                assert_eq!(rs.len(), chunk.len(), "one result per case of the batch");
                chunk
                    .iter()
                    .zip(rs)
                    .map(|(&i, r)| {
                        let r = r.and_then(|r| {
                            if abort.load(Ordering::Relaxed) {
                                return Err(StageError::failed("abandoned after a failed cache write"));
                            }
                            let v = serde_json::to_value(&r).map_err(StageError::failed)?;
                            if let Err(e) = self.store.put_case(self.stage, &keys[i], &specs[i].id, v) {
                                abort.store(true, Ordering::Relaxed);
                                io_error.lock().expect("io error slot").get_or_insert(StageError::Store(e));
                                return Err(StageError::failed("cache write failed"));
                            }
                            Ok(r)
                        });
                        bar.inc(1);
                        (i, r)
                    })
                    .collect::<Vec<_>>()
            })
            .collect();
        bar.finish_and_clear();
        // The first failure is reported in case order, whatever the batches.
        computed.sort_by_key(|(i, _)| *i);
        if let Some(e) = io_error.into_inner().expect("io error slot") {
            return Err(e);
        }
        self.computed.fetch_add(computed.len(), Ordering::Relaxed);
        let mut first_err = None;
        for (i, r) in computed {
            match r {
                Ok(r) => results[i] = Some(r),
                Err(e) if first_err.is_none() => first_err = Some(StageError::Failed(format!("case {}: {e}", specs[i].id))),
                Err(_) => {}
            }
        }
        if let Some(e) = first_err {
            return Err(e);
        }
        if self.scope != Scope::All {
            return Err(StageError::Stopped);
        }
        self.case_keys.lock().expect("case key list").extend(keys);
        Ok(results.into_iter().map(|r| r.expect("every case is filled")).collect())
    }

    fn bar(&self, len: u64) -> ProgressBar {
        if !self.progress || len == 0 {
            return ProgressBar::hidden();
        }
        let bar = ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr());
        bar.set_style(
            ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} cases, {eta} left").expect("static template").progress_chars("=> "),
        );
        bar.set_prefix(self.stage);
        bar
    }
}
