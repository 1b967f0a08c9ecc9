//! The engine on small test stages: freshness, invalidation, early cut-off, case granularity,
//! damaged and half-written entries, concurrency.

use std::sync::{Arc, Mutex};

use repro::engine::{
    wire, CaseSpec, Code, Column, Ctx, Dirty, Fingerprints, Mode, Output, Pipeline, Report, Stage, StageError, State, Store, Table, Walk,
};
use serde::Serialize;
use serde_json::json;

/// The plan of the test pipeline; `calls` records every computation (not part of any key).
#[derive(Clone, Default)]
struct P {
    x: i64,
    y: i64,
    cases: Vec<i64>,
    fail_case: Option<i64>,
    /// Compute c's cases in batches of at most 2 cases with the same value mod 3.
    batched: bool,
    calls: Arc<Mutex<Vec<String>>>,
}

impl P {
    fn new(x: i64, y: i64, cases: &[i64]) -> Self {
        P { x, y, cases: cases.to_vec(), ..Default::default() }
    }
    fn took(&self) -> Vec<String> {
        std::mem::take(&mut *self.calls.lock().unwrap())
    }
}

fn one(v: i64) -> Table {
    Table::new().with("v", Column::I64(vec![v]))
}

fn read(ctx: &Ctx, dep: &str) -> Result<i64, StageError> {
    Ok(ctx.table(dep, "out")?.i64s("v")?[0])
}

/// The call log travels with each stage's parameters but is not serialised: not in any key.
#[derive(Serialize)]
struct Px {
    x: i64,
    #[serde(skip)]
    calls: Arc<Mutex<Vec<String>>>,
}

/// `a` publishes x / 10: changing x inside a decade leaves its output bytes unchanged.
struct A;
impl Stage for A {
    type Params = Px;
    const ID: &'static str = "a";
    const PACKAGE: &'static str = "pkg-a";
    const DEPS: &'static [&'static str] = &[];
    fn run(&self, p: &Px, _ctx: &Ctx) -> Result<Vec<Output>, StageError> {
        p.calls.lock().unwrap().push("a".into());
        Ok(vec![Output::table("out", &one(p.x / 10), Some("a.parquet"))?])
    }
}

#[derive(Serialize)]
struct Py {
    y: i64,
    #[serde(skip)]
    calls: Arc<Mutex<Vec<String>>>,
}

struct B;
impl Stage for B {
    type Params = Py;
    const ID: &'static str = "b";
    const PACKAGE: &'static str = "pkg-b";
    const DEPS: &'static [&'static str] = &["a"];
    fn run(&self, p: &Py, ctx: &Ctx) -> Result<Vec<Output>, StageError> {
        p.calls.lock().unwrap().push("b".into());
        let v = read(ctx, "a")? + p.y;
        Ok(vec![Output::table("out", &one(v), Some("b.parquet"))?])
    }
}

#[derive(Serialize)]
struct Pc {
    cases: Vec<i64>,
    #[serde(skip)]
    fail_case: Option<i64>,
    #[serde(skip)]
    batched: bool,
    #[serde(skip)]
    calls: Arc<Mutex<Vec<String>>>,
}

/// `c` has one cached case per entry of `cases`, keyed by the case value and b's output hash.
struct C;
impl Stage for C {
    type Params = Pc;
    const ID: &'static str = "c";
    const PACKAGE: &'static str = "pkg-c";
    const DEPS: &'static [&'static str] = &["b"];
    fn run(&self, p: &Pc, ctx: &Ctx) -> Result<Vec<Output>, StageError> {
        let b = read(ctx, "b")?;
        let hb = ctx.input_hash("b", "out")?.to_string();
        let specs: Vec<CaseSpec> = p.cases.iter().map(|c| CaseSpec { id: format!("case{c}"), params: json!({ "c": c, "b": hb }) }).collect();
        let one = |i: usize| {
            let c = p.cases[i];
            if p.fail_case == Some(c) {
                return Err(StageError::failed("deliberate failure"));
            }
            Ok(b * 100 + c)
        };
        let out: Vec<i64> = if p.batched {
            let batch: Vec<u64> = p.cases.iter().map(|c| c.rem_euclid(3) as u64).collect();
            ctx.case_batches(&specs, &batch, 2, |ix| {
                p.calls.lock().unwrap().push(format!("c{:?}", ix.iter().map(|&i| p.cases[i]).collect::<Vec<_>>()));
                ix.iter().map(|&i| one(i)).collect()
            })?
        } else {
            ctx.cases(&specs, |i| {
                p.calls.lock().unwrap().push(format!("c{}", p.cases[i]));
                one(i)
            })?
        };
        Ok(vec![Output::table("out", &Table::new().with("v", Column::I64(out)), Some("c.parquet"))?])
    }
}

/// The test stages' code fingerprints: each stands for itself.
fn prints() -> Fingerprints {
    Fingerprints::new(["a", "b", "c"].map(|s| (format!("pkg-{s}"), Code::fixed(&format!("code-{s}")))))
}

fn pipeline() -> Pipeline<P> {
    let prints = prints();
    Pipeline::new(vec![
        wire(A, |p: &P| Px { x: p.x, calls: p.calls.clone() }, &prints),
        wire(B, |p: &P| Py { y: p.y, calls: p.calls.clone() }, &prints),
        wire(C, |p: &P| Pc { cases: p.cases.clone(), fail_case: p.fail_case, batched: p.batched, calls: p.calls.clone() }, &prints),
    ])
    .unwrap()
}

fn run(store: &Store, p: &P) -> Vec<Report> {
    let pl = pipeline();
    Walk { pipeline: &pl, plan: p, store, progress: false }.walk(&["all".into()], Mode::Execute).unwrap()
}

fn inspect(store: &Store, p: &P, stage: &str) -> Vec<Report> {
    let pl = pipeline();
    Walk { pipeline: &pl, plan: p, store, progress: false }.walk(&[stage.into()], Mode::Inspect).unwrap()
}

fn states(rs: &[Report]) -> Vec<&'static str> {
    rs.iter()
        .map(|r| match r.state {
            State::Fresh => "fresh",
            State::Computed { .. } => "computed",
            State::Failed(_) => "failed",
            _ => "other",
        })
        .collect()
}

fn c_values(rs: &[Report]) -> Vec<i64> {
    let out = rs.iter().find(|r| r.stage == "c").unwrap().outputs[0].bytes.clone();
    Table::from_parquet(&out).unwrap().i64s("v").unwrap().to_vec()
}

#[test]
fn second_run_is_fresh_and_computes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::new(dir.path());
    let p = P::new(10, 1, &[1, 2, 3]);
    assert_eq!(states(&run(&store, &p)), ["computed"; 3]);
    assert_eq!(p.took(), ["a", "b", "c1", "c2", "c3"]);
    let again = run(&store, &p);
    assert_eq!(states(&again), ["fresh"; 3]);
    assert!(p.took().is_empty());
    assert_eq!(c_values(&again), [201, 202, 203]);
}

#[test]
fn a_changed_parameter_reruns_exactly_its_downstream_and_explain_names_it() {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::new(dir.path());
    run(&store, &P::new(10, 1, &[1, 2]));
    let p = P::new(10, 5, &[1, 2]);
    let looked = inspect(&store, &p, "b");
    assert!(looked[0].state.is_fresh());
    match &looked[1].state {
        State::Stale { reasons } => assert_eq!(reasons, &[Dirty::Param { path: "y".into(), old: Some(json!(1)), new: Some(json!(5)) }]),
        s => panic!("b should be stale, is {s:?}"),
    }
    assert_eq!(states(&run(&store, &p)), ["fresh", "computed", "computed"]);
    assert_eq!(p.took(), ["b", "c1", "c2"]);
}

#[test]
fn identical_upstream_bytes_cut_off_downstream() {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::new(dir.path());
    run(&store, &P::new(10, 1, &[1]));
    let p = P::new(11, 1, &[1]); // 11 / 10 == 10 / 10
    assert_eq!(states(&run(&store, &p)), ["computed", "fresh", "fresh"]);
    assert_eq!(p.took(), ["a"]);
}

#[test]
fn an_added_case_runs_alone() {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::new(dir.path());
    run(&store, &P::new(10, 1, &[1, 2]));
    let p = P::new(10, 1, &[1, 2, 7]);
    let rs = run(&store, &p);
    assert_eq!(p.took(), ["c7"]);
    match rs[2].state {
        State::Computed { cases_computed, cases_cached, .. } => assert_eq!((cases_computed, cases_cached), (1, 2)),
        ref s => panic!("{s:?}"),
    }
    assert_eq!(c_values(&rs), [201, 202, 207]);
}

#[test]
fn batched_cases_are_cached_one_by_one_and_give_what_they_give_alone() {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::new(dir.path());
    let mut p = P::new(10, 1, &[1, 2, 4, 7, 5, 10, 3]);
    p.batched = true;
    let rs = run(&store, &p);
    // Batches of one residue mod 3, at most 2 cases each, each in case order (the batches
    // run in parallel, so in any order).
    let mut took = p.took();
    took.retain(|c| c.starts_with("c["));
    took.sort();
    assert_eq!(took, ["c[1, 4]", "c[2, 5]", "c[3]", "c[7, 10]"]);
    let alone = tempfile::tempdir().unwrap();
    let q = P::new(10, 1, &[1, 2, 4, 7, 5, 10, 3]);
    assert_eq!(c_values(&rs), c_values(&run(&Store::new(alone.path()), &q)));
    // The cache holds each case alone: unbatched, a run with one case more computes only it.
    let q = P::new(10, 1, &[1, 2, 4, 7, 5, 10, 3, 8]);
    let rs = run(&store, &q);
    assert_eq!(q.took(), ["c8"]);
    assert_eq!(c_values(&rs), [201, 202, 204, 207, 205, 210, 203, 208]);
    // A failure is that case's alone, reported by its name; its batch mates are cached.
    let dir = tempfile::tempdir().unwrap();
    let store = Store::new(dir.path());
    let mut p = P::new(10, 1, &[1, 4, 2]);
    (p.batched, p.fail_case) = (true, Some(4));
    match &run(&store, &p)[2].state {
        State::Failed(e) => assert!(e.contains("case case4") && e.contains("deliberate"), "{e}"),
        s => panic!("{s:?}"),
    }
    p.took();
    (p.batched, p.fail_case) = (false, None);
    run(&store, &p);
    assert_eq!(p.took(), ["c4"]);
}

#[test]
fn damaged_entries_are_reported_and_recomputed() {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::new(dir.path());
    let p = P::new(10, 1, &[1, 2]);
    let first = run(&store, &p);
    p.took();
    // Corrupt b's output object.
    let hb = &first[1].outputs[0].record.hash;
    let obj = dir.path().join("objects").join(&hb[..2]).join(hb);
    std::fs::write(&obj, b"garbage").unwrap();
    // Truncate a's stage entry.
    let ka = first[0].key.clone().unwrap();
    let entry = dir.path().join("stages/a").join(format!("{ka}.json"));
    let text = std::fs::read(&entry).unwrap();
    std::fs::write(&entry, &text[..text.len() / 2]).unwrap();
    // Flip a value inside one case entry.
    let case_file = store.files("cases").into_iter().next().unwrap();
    let t = std::fs::read_to_string(&case_file).unwrap().replace("20", "99");
    std::fs::write(&case_file, t).unwrap();

    let rs = run(&store, &p);
    assert!(!rs[0].warnings.is_empty() && !rs[1].warnings.is_empty(), "damage must be reported");
    assert_eq!(states(&rs), ["computed", "computed", "fresh"]);
    assert_eq!(p.took(), ["a", "b"]);
    assert_eq!(c_values(&rs), [201, 202]);
    // c stayed fresh (its key did not change); its damaged case is caught when it is read.
    std::fs::remove_dir_all(dir.path().join("stages/c")).unwrap();
    let rs = run(&store, &p);
    assert_eq!(c_values(&rs), [201, 202]);
    let took = p.took();
    assert_eq!(took.len(), 1, "exactly the damaged case is recomputed: {took:?}");
}

#[test]
fn a_killed_writer_leaves_nothing_that_is_trusted() {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::new(dir.path());
    let p = P::new(10, 1, &[1]);
    let first = run(&store, &p);
    p.took();
    // What a writer killed before its entry was written leaves: objects, temporary files, and
    // no entry. Simulate it for every stage: remove the entries, leave debris behind.
    std::fs::remove_dir_all(dir.path().join("stages")).unwrap();
    std::fs::remove_dir_all(dir.path().join("cases")).unwrap();
    std::fs::create_dir_all(dir.path().join("stages/b")).unwrap();
    std::fs::write(dir.path().join("stages/b/.tmp-half"), b"{\"key\":\"").unwrap();
    let kb = first[1].key.clone().unwrap();
    std::fs::write(dir.path().join("stages/b").join(format!("{kb}.json")), b"{\"key\":\"").unwrap();
    let rs = run(&store, &p);
    assert_eq!(states(&rs), ["computed"; 3]);
    assert_eq!(p.took(), ["a", "b", "c1"]);
    assert_eq!(c_values(&rs), [201]);
}

#[test]
fn a_failing_case_is_not_cached_and_the_others_are() {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::new(dir.path());
    let mut p = P::new(10, 1, &[1, 2, 3]);
    p.fail_case = Some(2);
    let rs = run(&store, &p);
    match &rs[2].state {
        State::Failed(e) => assert!(e.contains("case case2") && e.contains("deliberate"), "{e}"),
        s => panic!("{s:?}"),
    }
    p.took();
    p.fail_case = None;
    let rs = run(&store, &p);
    assert_eq!(p.took(), ["c2"]);
    assert_eq!(c_values(&rs), [201, 202, 203]);
}

#[test]
fn concurrent_runs_on_one_cache_both_finish_with_the_same_results() {
    let dir = tempfile::tempdir().unwrap();
    let cases: Vec<i64> = (0..200).collect();
    let results: Vec<Vec<i64>> = std::thread::scope(|s| {
        let hs: Vec<_> = (0..2)
            .map(|_| {
                let store = Store::new(dir.path());
                let cases = cases.clone();
                s.spawn(move || c_values(&run(&store, &P::new(10, 1, &cases))))
            })
            .collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(results[0], results[1]);
    let p = P::new(10, 1, &cases);
    assert_eq!(states(&run(&Store::new(dir.path()), &p)), ["fresh"; 3]);
}

#[test]
fn a_bad_dag_is_refused() {
    struct Orphan;
    impl Stage for Orphan {
        type Params = ();
        const ID: &'static str = "orphan";
        const PACKAGE: &'static str = "pkg-orphan";
        const DEPS: &'static [&'static str] = &["nowhere"];
        fn run(&self, _: &(), _: &Ctx) -> Result<Vec<Output>, StageError> {
            Ok(vec![])
        }
    }
    assert!(Pipeline::new(vec![wire(Orphan, |_: &P| (), &prints())]).is_err());
    assert!(pipeline().closure(&["zzz".into()]).unwrap_err().contains("unknown stage `zzz`"));
    assert_eq!(pipeline().closure(&["b".into()]).unwrap(), [0, 1]);
}

/// An on-demand stage is left out of `all` and run when named, with what it needs.
#[test]
fn an_on_demand_stage_runs_only_when_named() {
    struct Late;
    impl Stage for Late {
        type Params = ();
        const ID: &'static str = "late";
        const PACKAGE: &'static str = "pkg-a";
        const DEPS: &'static [&'static str] = &["b"];
        const ON_DEMAND: bool = true;
        fn run(&self, _: &(), ctx: &Ctx) -> Result<Vec<Output>, StageError> {
            Ok(vec![Output::table("out", &one(read(ctx, "b")?), None)?])
        }
    }
    let pr = prints();
    let p = Pipeline::new(vec![
        wire(A, |p: &P| Px { x: p.x, calls: p.calls.clone() }, &pr),
        wire(B, |p: &P| Py { y: p.y, calls: p.calls.clone() }, &pr),
        wire(Late, |_: &P| (), &pr),
    ])
    .unwrap();
    assert_eq!(p.closure(&["all".into()]).unwrap(), [0, 1]);
    assert_eq!(p.closure(&["late".into()]).unwrap(), [0, 1, 2]);
    assert_eq!(p.closure(&["all".into(), "late".into()]).unwrap(), [0, 1, 2]);
}

/// Handles: a stage that reads an output its producer does not declare, or whose reads are not
/// its dependencies, is refused when the pipeline is built; a stage that writes an output it
/// does not declare fails its run, and nothing of it is cached.
#[test]
fn reads_and_writes_by_handle_are_checked() {
    use repro::engine::Handle;
    const OUT: Handle = Handle::new("w", "out");
    const DECK: Handle = Handle::family("w", "deck_b");
    struct W(&'static str);
    impl Stage for W {
        type Params = ();
        const ID: &'static str = "w";
        const PACKAGE: &'static str = "pkg-a";
        const DEPS: &'static [&'static str] = &[];
        const WRITES: &'static [Handle] = &[OUT, DECK];
        fn run(&self, _: &(), _: &Ctx) -> Result<Vec<Output>, StageError> {
            Ok(vec![Output::table(self.0, &one(1), None)?, Output::table("deck_b2", &one(2), None)?])
        }
    }
    struct R<const N: usize>;
    const READS: [&[Handle]; 3] = [&[OUT], &[Handle::new("w", "other")], &[]];
    impl<const N: usize> Stage for R<N> {
        type Params = ();
        const ID: &'static str = "r";
        const PACKAGE: &'static str = "pkg-b";
        const DEPS: &'static [&'static str] = if N == 2 { &["w", "x"] } else { &["w"] };
        const READS: &'static [Handle] = READS[N % 2];
        fn run(&self, _: &(), ctx: &Ctx) -> Result<Vec<Output>, StageError> {
            Ok(vec![Output::table("out", &ctx.read(OUT)?, None)?, Output::table("deck", &ctx.read_of(DECK, "2")?, None)?])
        }
    }
    struct X;
    impl Stage for X {
        type Params = ();
        const ID: &'static str = "x";
        const PACKAGE: &'static str = "pkg-c";
        const DEPS: &'static [&'static str] = &[];
        fn run(&self, _: &(), _: &Ctx) -> Result<Vec<Output>, StageError> {
            Ok(vec![])
        }
    }
    let pr = prints();
    let p = |w: W, r: Box<dyn repro::engine::Node<P>>| Pipeline::new(vec![wire(X, |_: &P| (), &pr), wire(w, |_: &P| (), &pr), r]);
    // A declared read of a declared output: built, run, and the family member read.
    let good = p(W("out"), wire(R::<0>, |_: &P| (), &pr)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let store = Store::new(dir.path());
    let plan = P::new(1, 1, &[]);
    let walk = Walk { pipeline: &good, plan: &plan, store: &store, progress: false };
    let r = walk.walk(&["r".into()], Mode::Execute).unwrap();
    assert!(r.iter().all(|r| matches!(r.state, repro::engine::State::Computed { .. })), "{:?}", r.iter().map(|r| &r.state).collect::<Vec<_>>());
    // A read its producer does not declare; reads that are not the dependencies.
    let e = p(W("out"), wire(R::<1>, |_: &P| (), &pr)).err().unwrap();
    assert!(e.contains("reads w/other") && e.contains("does not declare"), "{e}");
    let e = p(W("out"), wire(R::<2>, |_: &P| (), &pr)).err().unwrap();
    assert!(e.contains("declares the dependencies"), "{e}");
    // An output the producer does not declare fails its run; nothing downstream runs.
    let bad = p(W("stray"), wire(R::<0>, |_: &P| (), &pr)).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let store = Store::new(dir.path());
    let walk = Walk { pipeline: &bad, plan: &plan, store: &store, progress: false };
    let r = walk.walk(&["r".into()], Mode::Execute).unwrap();
    let w = r.iter().find(|r| r.stage == "w").unwrap();
    assert!(matches!(&w.state, repro::engine::State::Failed(m) if m.contains("wrote stray")), "{:?}", w.state);
    assert!(!r.iter().any(|r| r.stage == "r" && matches!(r.state, repro::engine::State::Computed { .. })));
}

/// The first failed case write stops the stage: nothing more starts, the error names the path,
/// and nothing after it runs. (A regular file where the case directory should be makes every
/// case write fail, on any filesystem and as any user.)
#[test]
fn a_failed_case_write_stops_the_stage_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::new(dir.path());
    std::fs::create_dir_all(dir.path().join("cases")).unwrap();
    std::fs::write(dir.path().join("cases/c"), b"not a directory").unwrap();
    let cases: Vec<i64> = (0..400).collect();
    let p = P::new(10, 1, &cases);
    let rs = run(&store, &p);
    match &rs[2].state {
        State::Failed(e) => assert!(e.starts_with("cache I/O at ") && e.contains("cases/c/"), "{e}"),
        s => panic!("{s:?}"),
    }
    let started = p.took().iter().filter(|c| c.starts_with('c')).count();
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    assert!(started <= 2 * threads, "{started} cases started after the first failed write (threads: {threads})");
}
