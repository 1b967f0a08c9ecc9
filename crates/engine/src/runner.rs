//! Walks the DAG: decides per stage fresh / stale / missing, runs what must run, and reports.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use super::key::{explain, Dirty, KeyKind, Preimage, KEY_SCHEMA};
use super::shard::{CaseCount, Scope, Shard, Tally};
use super::stage::{Artifact, Ctx, Node, StageError};
use super::store::{Lookup, OutputRecord, StageEntry, Store};

/// The stages of a study, in an order where every stage comes after its dependencies.
pub struct Pipeline<P> {
    stages: Vec<Box<dyn Node<P>>>,
}

impl<P> Pipeline<P> {
    /// Checks that ids are unique and that every dependency is declared earlier.
    pub fn new(stages: Vec<Box<dyn Node<P>>>) -> Result<Self, String> {
        for (i, s) in stages.iter().enumerate() {
            if stages[..i].iter().any(|t| t.id() == s.id()) {
                return Err(format!("stage {} is declared twice", s.id()));
            }
            for d in s.deps() {
                if !stages[..i].iter().any(|t| t.id() == *d) {
                    return Err(format!("stage {} depends on {d}, which is not declared before it", s.id()));
                }
            }
            if !s.reads().is_empty() {
                let mut read: Vec<&str> = s.reads().iter().map(|h| h.stage).collect();
                let mut deps: Vec<&str> = s.deps().to_vec();
                read.sort_unstable();
                read.dedup();
                deps.sort_unstable();
                deps.dedup();
                if read != deps {
                    return Err(format!("stage {}: it reads outputs of {read:?} but declares the dependencies {deps:?}", s.id()));
                }
            }
            for h in s.reads() {
                let producer = stages[..i].iter().find(|t| t.id() == h.stage).expect("a dependency, checked above");
                if !producer.writes().is_empty() && !producer.writes().contains(h) {
                    return Err(format!("stage {} reads {}/{}, which stage {} does not declare it writes", s.id(), h.stage, h.name, h.stage));
                }
            }
        }
        Ok(Self { stages })
    }

    pub fn ids(&self) -> Vec<&'static str> {
        self.stages.iter().map(|s| s.id()).collect()
    }

    pub fn stage(&self, id: &str) -> Option<&dyn Node<P>> {
        self.stages.iter().find(|s| s.id() == id).map(|s| s.as_ref())
    }

    /// The targets and everything upstream of them, in pipeline order. `all` selects every stage
    /// but the on-demand ones ([`super::Stage::ON_DEMAND`]).
    pub fn closure(&self, targets: &[String]) -> Result<Vec<usize>, String> {
        let mut want = vec![false; self.stages.len()];
        for t in targets {
            if t == "all" {
                // Every stage but those run only when named.
                want.iter_mut().zip(&self.stages).for_each(|(w, s)| *w |= !s.on_demand());
                continue;
            }
            let i = self.index(t).ok_or_else(|| format!("unknown stage `{t}`; stages are: all, {}", self.ids().join(", ")))?;
            want[i] = true;
        }
        for i in (0..self.stages.len()).rev() {
            if want[i] {
                for d in self.stages[i].deps() {
                    want[self.index(d).expect("checked in new")] = true;
                }
            }
        }
        Ok((0..self.stages.len()).filter(|&i| want[i]).collect())
    }

    fn index(&self, id: &str) -> Option<usize> {
        self.stages.iter().position(|s| s.id() == id)
    }
}

/// Run the stages that need it, or only look.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    Execute,
    Inspect,
    /// Execute, but compute only this shard of each stage's cases; a stage with case-level work
    /// stops after them ([`State::Partial`]), so nothing downstream of it runs.
    Shard(Shard),
    /// Inspect, and count the cached cases of stages that would run (see [`Report::cases`]).
    Census,
}

/// What happened to (or would happen to) one stage.
#[derive(Debug, Clone)]
pub enum State {
    Fresh,
    Computed {
        wall_s: f64,
        cases_computed: usize,
        cases_cached: usize,
        /// The process's CPU time over the stage (every thread's), where the platform says
        /// (Linux: /proc/self/stat).
        thread_s: Option<f64>,
        /// What the stage counted of its work ([`super::Ctx::count`]): crossings, steps, draws.
        work: Vec<(&'static str, u64)>,
    },
    /// Inspect mode: it would run; the reasons, or none when it never ran.
    Stale {
        reasons: Vec<Dirty>,
    },
    Missing,
    /// Its inputs are not known yet because an upstream stage must run (or failed) first.
    Waiting {
        upstream: &'static str,
    },
    Failed(String),
    /// A shard of the stage's cases was computed; no entry was written for the stage.
    Partial {
        wall_s: f64,
        shard: Shard,
        cases_computed: usize,
        cases_cached: usize,
        cases_in_shard: usize,
        cases_total: usize,
    },
}

impl State {
    pub fn is_fresh(&self) -> bool {
        matches!(self, State::Fresh)
    }
    pub fn is_error(&self) -> bool {
        matches!(self, State::Failed(_))
    }
}

#[derive(Debug, Clone)]
pub struct Report {
    pub stage: &'static str,
    pub state: State,
    pub key: Option<String>,
    pub preimage: Option<Preimage>,
    pub outputs: Vec<Artifact>,
    /// Damaged cache entries found on the way (they were not used).
    pub warnings: Vec<String>,
    pub wall_s: Option<f64>,
    /// The stage's own summary, when it computed.
    pub summary: Vec<String>,
    /// Its cases, cached of needed, where known (a fresh entry, or a census).
    pub cases: Option<CaseCount>,
}

/// Settings of one walk.
pub struct Walk<'a, P> {
    pub pipeline: &'a Pipeline<P>,
    pub plan: &'a P,
    pub store: &'a Store,
    pub progress: bool,
}

impl<P: Sync> Walk<'_, P> {
    /// Visits the closure of `targets` in order; in `Execute` mode runs what is not fresh.
    pub fn walk(&self, targets: &[String], mode: Mode) -> Result<Vec<Report>, String> {
        self.walk_each(targets, mode, &mut |_| {})
    }

    /// [`Walk::walk`], calling `each` with every stage's report as soon as the stage is done,
    /// so a person (or a log) sees how far a run got.
    pub fn walk_each(&self, targets: &[String], mode: Mode, each: &mut dyn FnMut(&Report)) -> Result<Vec<Report>, String> {
        let order = self.pipeline.closure(targets)?;
        let mut avail: BTreeMap<&'static str, Vec<Artifact>> = BTreeMap::new();
        let mut reports: Vec<Report> = Vec::new();
        for i in order {
            let stage = self.pipeline.stages[i].as_ref();
            // Fail fast: after a failure nothing more runs (not even stages that do not need
            // the failed one); they are reported as waiting for it.
            let failed = reports.iter().find(|r| matches!(r.state, State::Failed(_))).map(|r| r.stage);
            let report = match failed {
                Some(upstream) if mode == Mode::Execute => {
                    let mut r = self.visit(stage, &avail, Mode::Inspect);
                    if !r.state.is_fresh() {
                        r.state = State::Waiting { upstream };
                    }
                    r
                }
                _ => self.visit(stage, &avail, mode),
            };
            if matches!(report.state, State::Fresh | State::Computed { .. }) {
                avail.insert(stage.id(), report.outputs.clone());
            }
            each(&report);
            reports.push(report);
        }
        Ok(reports)
    }

    fn visit(&self, stage: &dyn Node<P>, avail: &BTreeMap<&'static str, Vec<Artifact>>, mode: Mode) -> Report {
        let mut report = Report {
            stage: stage.id(),
            state: State::Missing,
            key: None,
            preimage: None,
            outputs: Vec::new(),
            warnings: Vec::new(),
            wall_s: None,
            summary: Vec::new(),
            cases: None,
        };
        let mut inputs = BTreeMap::new();
        for d in stage.deps() {
            let Some(arts) = avail.get(d) else {
                report.state = State::Waiting { upstream: d };
                return report;
            };
            for a in arts {
                inputs.insert(format!("{d}/{}", a.record.name), (a.record.hash.clone(), a.bytes.clone()));
            }
        }
        let (code, params) = match (stage.code(), stage.params_value(self.plan)) {
            (Ok(c), Ok(p)) => (c, p),
            (Err(e), _) | (_, Err(e)) => {
                report.state = State::Failed(e.to_string());
                return report;
            }
        };
        let pre = Preimage {
            schema: KEY_SCHEMA,
            stage: stage.id().to_string(),
            stage_version: stage.version(),
            code: code.hash,
            params,
            inputs: inputs.iter().map(|(k, (h, _))| (k.clone(), h.clone())).collect(),
            sources: code.sources,
        };
        let key = pre.key(KeyKind::Stage);
        report.key = Some(key.clone());
        report.preimage = Some(pre.clone());

        match self.store.get_stage(stage.id(), &key) {
            Lookup::Hit(entry) => match self.load(&entry) {
                Ok(outputs) => {
                    report.outputs = outputs;
                    report.wall_s = Some(entry.wall_s);
                    report.state = State::Fresh;
                    let n = entry.cases.len();
                    report.cases = (n > 0).then_some(CaseCount { cached: n, needed: n });
                    if mode == Mode::Execute && self.store.get_ref(stage.id()).as_ref() != Some(&pre) {
                        let _ = self.store.put_ref(&pre);
                    }
                    return report;
                }
                Err(why) => report.warnings.push(why),
            },
            Lookup::Corrupt(why) => report.warnings.push(why),
            Lookup::Miss => {}
        }

        if matches!(mode, Mode::Inspect | Mode::Census) {
            if mode == Mode::Census && self.store.has_cases(stage.id()) {
                let ctx = self.ctx(stage, &pre, &inputs, Scope::Census);
                if let Err(StageError::Stopped) = stage.run_plan(self.plan, &ctx) {
                    let c = ctx.cached.load(Ordering::Relaxed);
                    report.cases = Some(CaseCount { cached: c, needed: ctx.tally.total.load(Ordering::Relaxed) });
                }
            }
            report.state = match self.store.get_ref(stage.id()) {
                Some(old) => {
                    let mut reasons = explain(&old, &pre);
                    if reasons.is_empty() {
                        // Same pre-image as the last run, but its entry is gone or damaged.
                        reasons.push(Dirty::Input { name: "(cache entry missing or damaged)".into(), old: None, new: None });
                    }
                    State::Stale { reasons }
                }
                None => State::Missing,
            };
            return report;
        }

        let t0 = Instant::now();
        let cpu0 = cpu_s();
        let scope = if let Mode::Shard(s) = mode { Scope::Shard(s) } else { Scope::All };
        let ctx = self.ctx(stage, &pre, &inputs, scope);
        let declared = |outs: Vec<super::stage::Output>| {
            let w = stage.writes();
            match outs.iter().find(|o| !w.is_empty() && !w.iter().any(|h| h.names(&o.name))) {
                Some(o) => Err(StageError::failed(format!("stage {} wrote {}, which it does not declare among its outputs", stage.id(), o.name))),
                None => Ok(outs),
            }
        };
        match stage.run_plan(self.plan, &ctx).and_then(declared).and_then(|outs| self.commit(&pre, &key, outs, &ctx, t0)) {
            Ok(outputs) => {
                let wall_s = t0.elapsed().as_secs_f64();
                report.summary = stage.summary(&outputs);
                report.outputs = outputs;
                report.wall_s = Some(wall_s);
                report.state = State::Computed {
                    wall_s,
                    cases_computed: ctx.computed.load(Ordering::Relaxed),
                    cases_cached: ctx.cached.load(Ordering::Relaxed),
                    thread_s: cpu_s().zip(cpu0).map(|(b, a)| b - a),
                    work: ctx.work.lock().map(|w| w.iter().map(|(k, v)| (*k, *v)).collect()).unwrap_or_default(),
                };
            }
            Err(StageError::Stopped) if matches!(scope, Scope::Shard(_)) => {
                let Scope::Shard(shard) = scope else { unreachable!("matched above") };
                report.state = State::Partial {
                    wall_s: t0.elapsed().as_secs_f64(),
                    shard,
                    cases_computed: ctx.computed.load(Ordering::Relaxed),
                    cases_cached: ctx.cached.load(Ordering::Relaxed),
                    cases_in_shard: ctx.tally.in_scope.load(Ordering::Relaxed),
                    cases_total: ctx.tally.total.load(Ordering::Relaxed),
                };
            }
            Err(e) => report.state = State::Failed(e.to_string()),
        }
        report
    }

    fn ctx<'s>(&'s self, stage: &dyn Node<P>, pre: &Preimage, inputs: &'s BTreeMap<String, (String, Arc<Vec<u8>>)>, scope: Scope) -> Ctx<'s> {
        Ctx {
            stage: stage.id(),
            version: stage.version(),
            code: pre.code.clone(),
            compiler: pre.sources.get("compiler").and_then(|c| c.lines().next()).unwrap_or("").to_string(),
            inputs,
            store: self.store,
            progress: self.progress,
            case_keys: Mutex::new(Vec::new()),
            work: Mutex::new(BTreeMap::new()),
            computed: AtomicUsize::new(0),
            cached: AtomicUsize::new(0),
            scope,
            tally: Tally::default(),
        }
    }

    /// Loads and verifies every output of a cached entry.
    fn load(&self, entry: &StageEntry) -> Result<Vec<Artifact>, String> {
        entry
            .outputs
            .iter()
            .map(|r| {
                let bytes = self
                    .store
                    .get_object(&r.hash)
                    .map_err(|e| format!("stage {} entry {}: output {}: {e}", entry.preimage.stage, &entry.key[..12], r.name))?;
                Ok(Artifact { record: r.clone(), bytes: Arc::new(bytes) })
            })
            .collect()
    }

    /// Stores objects, then the entry (last), then the ref.
    fn commit(&self, pre: &Preimage, key: &str, outs: Vec<super::stage::Output>, ctx: &Ctx, t0: Instant) -> Result<Vec<Artifact>, StageError> {
        let mut arts = Vec::new();
        for o in outs {
            let hash = self.store.put_object(&o.bytes)?;
            let record = OutputRecord { name: o.name, hash, size: o.bytes.len() as u64, publish: o.publish };
            arts.push(Artifact { record, bytes: Arc::new(o.bytes) });
        }
        let entry = StageEntry {
            key: key.to_string(),
            preimage: pre.clone(),
            outputs: arts.iter().map(|a| a.record.clone()).collect(),
            cases: std::mem::take(&mut *ctx.case_keys.lock().expect("case keys")),
            wall_s: t0.elapsed().as_secs_f64(),
            integrity: String::new(),
        };
        self.store.put_stage(&entry)?;
        self.store.put_ref(pre)?;
        Ok(arts)
    }
}

/// The process's CPU time so far (user and system, every thread), in seconds: Linux's
/// /proc/self/stat counts it in USER_HZ (100 a second); None elsewhere.
fn cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The fields after the command's closing parenthesis: state is the 3rd, utime the 14th.
    let rest = stat.rsplit_once(')')?.1;
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = f.get(11)?.parse::<u64>().ok()? + f.get(12)?.parse::<u64>().ok()?;
    Some(ticks as f64 / 100.0)
}
