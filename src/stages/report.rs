//! Stage `report`: the run against the paper. Every published number of data/paper.toml
//! beside ours, with a verdict, as results/verification.parquet and results/REPORT.md.
//!
//! Three kinds of check, kept apart:
//! - `formula`: transcriptions of the paper's equations (Eq. 11 against Table 5, the chi-square
//!   threshold). They must hold; `repro verify` fails otherwise.
//! - `calibration`: what the model is tuned to (f1 after calibration equals Table 1 by
//!   construction; the uncalibrated f1 shows the gap the calibration closes). Shown, never
//!   counted as agreement.
//! - `reproduction`: numbers that come out of the simulation. Each has a distance to the paper
//!   (a ratio, percentage points or a count) and a bootstrap interval over the replicates
//!   (`stages::bootstrap`). It *agrees* when the paper's value lies inside our interval (for a
//!   bound the paper states, when the whole interval is on the stated side), is *consistent*
//!   when only the verdict (pass/fail, or the side of the bound) matches, and *differs*
//!   otherwise. None is `required`: every one depends on choices the paper leaves open (the
//!   road-class reading above all, docs/PARAMETERS.md), so a difference is a finding, not a bug.

use std::fmt::Write;

use super::bootstrap::{Bias, Bootstrapped, Data};
use super::distribution::{groups, label};
use super::paper::published;
use super::trends::on_region;
use crate::codes::proposed;
use crate::engine::{Column, Ctx, Output, Publish, Stage, StageError, Table};
use crate::plan::Plan;

pub const ID: &str = "report";

pub struct Report;

pub const FORMULA: &str = "formula";
pub const CALIBRATION: &str = "calibration";
pub const REPRODUCTION: &str = "reproduction";

#[derive(Debug, Clone)]
pub struct Check {
    pub name: String,
    pub source: String,
    /// FORMULA, CALIBRATION or REPRODUCTION.
    pub kind: &'static str,
    pub paper: f64,
    pub ours: f64,
    /// The bootstrap interval of `ours` (equal to it when nothing is resampled).
    pub lo: f64,
    pub hi: f64,
    /// How far ours is from the paper, in `unit`.
    pub distance: f64,
    pub unit: &'static str,
    /// The rule of the verdict.
    pub rule: String,
    /// `pass`/`FAIL` (formula), `shown` (calibration), `agrees`/`consistent`/`inconclusive`/
    /// `differs` (reproduction).
    pub verdict: &'static str,
    /// What a reproduction verdict rests on: `value` (the paper's value inside our interval),
    /// `verdict` (the same pass/fail), `bound` (a bound the paper states), `girder` (the same
    /// girder), `statement` (a statement of the paper read as a region, `stages::trends`),
    /// `test` (a permutation test); "" for formula and calibration checks.
    pub basis: &'static str,
    pub required: bool,
    /// Set when the bootstrap behind the interval is biased (`Bootstrapped::biased`): the
    /// interval ends at the estimate.
    pub biased: Option<Bias>,
}

/// An interval wider than this multiple of its value cannot place the paper's value: such a
/// check can only be consistent in verdict, never agree in value.
pub const WIDE: f64 = 2.0;

/// A reproduction check's verdict on a value with a pass/fail threshold (`pass`), and its
/// basis: inconclusive when our interval spans the threshold (both outcomes are in it);
/// agrees (basis `value`) when the paper's value is inside our interval, the verdicts agree and
/// the interval is no wider than `WIDE` times our value; consistent (basis `verdict`) when only
/// the verdicts agree; differs otherwise.
fn on_value(paper: f64, ours: f64, lo: f64, hi: f64, pass: impl Fn(f64) -> bool) -> (&'static str, &'static str) {
    on_verdicts(paper, pass(paper), ours, lo, hi, pass)
}

/// `on_value` where the paper's own verdict (`paper_passes`) comes from its own threshold.
fn on_verdicts(paper: f64, paper_passes: bool, ours: f64, lo: f64, hi: f64, pass: impl Fn(f64) -> bool) -> (&'static str, &'static str) {
    let same = paper_passes == pass(ours);
    if lo.is_nan() || hi.is_nan() || pass(lo) != pass(hi) {
        ("inconclusive", "verdict")
    } else if lo <= paper && paper <= hi && same && hi - lo <= WIDE * ours.abs() {
        ("agrees", "value")
    } else if same {
        ("consistent", "verdict")
    } else {
        ("differs", "verdict")
    }
}

/// A reproduction check's verdict on a bound the paper states (ours above or below it): the
/// whole interval on the stated side agrees, wholly on the other side differs, across the bound
/// is inconclusive.
fn on_bound(above: bool, bound: f64, lo: f64, hi: f64) -> (&'static str, &'static str) {
    let v = if above { on_region(lo, hi, bound, f64::INFINITY) } else { on_region(lo, hi, f64::NEG_INFINITY, bound) };
    (v, "bound")
}

/// The road classes in the column order of the paper's Tables 3-5 (very poor first).
pub const CLASSES: [&str; 5] = ["very_poor", "poor", "average", "good", "very_good"];

fn find(t: &Table, keys: &[(&str, &str)]) -> Option<usize> {
    (0..t.height()).find(|&i| keys.iter().all(|(c, v)| t.column(c).map(|col| col.cell(i) == *v).unwrap_or(false)))
}

/// The identity sample of the bootstrap must give the stages' own numbers.
fn same(what: &str, stage: f64, identity: f64) -> Result<(), StageError> {
    let ok = (stage.is_nan() && identity.is_nan()) || stage == identity || (stage - identity).abs() <= 1e-9 * stage.abs().max(1.0);
    if ok {
        Ok(())
    } else {
        Err(StageError::failed(format!("{what}: the stage gives {stage}, the bootstrap's identity sample {identity} (they must agree)")))
    }
}

/// Every check of the run against the paper.
#[allow(clippy::too_many_arguments)]
pub fn checks(
    plan: &Plan,
    f1: &Table,
    stat: &Table,
    chi: &Table,
    conf: &Table,
    exc: &Table,
    fits: &Table,
    boot: &Bootstrapped,
    speed_tests: &[(String, f64, f64)],
) -> Result<Vec<Check>, StageError> {
    let p = published();
    let mut out = Vec::new();
    let point = |v: f64| (v, v);
    let mut add = |name: String,
                   source: &str,
                   kind: &'static str,
                   paper: f64,
                   ours: f64,
                   (lo, hi): (f64, f64),
                   (distance, unit): (f64, &'static str),
                   rule: String,
                   (verdict, basis): (&'static str, &'static str),
                   biased: Option<Bias>| {
        out.push(Check { name, source: source.into(), kind, paper, ours, lo, hi, distance, unit, rule, verdict, basis, required: false, biased })
    };
    let formula = |ok: bool| (if ok { "pass" } else { "FAIL" }, "");
    // Formula: Eq. (11) reproduces Table 5's proposed values.
    for (group, span, key) in [("1", 9.14, "proposed_1"), ("2-5", 16.76, "proposed_2_5")] {
        for c in CLASSES {
            let rsi = plan.confidence.rsi.get(&crate::road::RoadClass::from_name(c).expect("known")).copied().unwrap_or(f64::NAN);
            let ours = proposed(span, rsi);
            let paper = p.table5[key][c];
            add(
                format!("Eq. 11 proposed IM, bridges {group}, {c}"),
                "Table 5, p. 29",
                FORMULA,
                paper,
                ours,
                point(ours),
                (ours - paper, "difference"),
                "equal to 2 decimals".into(),
                formula(((ours * 100.0).round() / 100.0 - paper).abs() < 1e-9),
                None,
            );
        }
    }
    // The nominal threshold: the configured intervals, before any merging.
    let thr = crate::stats::chisq::threshold(plan.statistics.level, plan.statistics.intervals.saturating_sub(3).max(1));
    add(
        "chi-square threshold".into(),
        "Section 5.1, p. 25",
        FORMULA,
        p.threshold.chi2,
        thr,
        point(thr),
        (thr - p.threshold.chi2, "difference"),
        "equal to 2 decimals".into(),
        formula(((thr * 100.0).round() / 100.0 - p.threshold.chi2).abs() < 1e-9),
        None,
    );
    // Calibration: shown, never counted.
    let (fb, fcal, fmod) = (f1.i64s("bridge")?, f1.f64s("f1_calibrated_hz")?, f1.f64s("f1_model_hz")?);
    for (i, b) in fb.iter().enumerate() {
        if let Some(paper) = p.table1.f1_hz.get(&b.to_string()) {
            add(
                format!("f1 of bridge {b} after calibration"),
                "Table 1, p. 22",
                CALIBRATION,
                *paper,
                fcal[i],
                point(fcal[i]),
                (fcal[i] / paper, "ratio"),
                "equal by construction (the calibration's target)".into(),
                ("shown", ""),
                None,
            );
            add(
                format!("f1 of bridge {b}, uncalibrated model"),
                "Table 1, p. 22",
                CALIBRATION,
                *paper,
                fmod[i],
                point(fmod[i]),
                (fmod[i] / paper, "ratio"),
                "the gap the calibration closes".into(),
                ("shown", ""),
                None,
            );
        }
    }
    // Reproduction: governing girders (static: no replicate scatter).
    let (sb, sl, sg, sgov, sp) =
        (stat.i64s("bridge")?, stat.i64s("load_case")?, stat.i64s("girder")?, stat.bools("governing")?, stat.i64s("paper_girder")?);
    for i in 0..stat.height() {
        if sgov[i] && sp[i] > 0 {
            let g = sg[i] as f64;
            add(
                format!("governing girder, bridge {}, load case {}", sb[i], sl[i]),
                "Section 5.1-5.2, Figs. 6 and 9",
                REPRODUCTION,
                sp[i] as f64,
                g,
                point(g),
                (g - sp[i] as f64, "girders"),
                "the same girder (static: no interval)".into(),
                (if g == sp[i] as f64 { "agrees" } else { "differs" }, "girder"),
                None,
            );
        }
    }
    let main = label(&plan.design.main_bridges);
    let pp = |ours: f64, paper: f64| ((ours - paper) * 100.0, "percentage points");
    // Reproduction: Tables 3 and 4, the chi-square statistics.
    for (lc, table, src) in [(1, &p.table3, "Table 3, p. 25"), (2, &p.table4, "Table 4, p. 26")] {
        for (dist, row) in table {
            for c in CLASSES {
                if let Some(i) = find(chi, &[("load_case", &lc.to_string()), ("distribution", dist), ("road_class", c)]) {
                    let ours = chi.f64s("chi2")?[i];
                    let own = chi.f64s("threshold")?[i];
                    let paper = row[c];
                    let name = format!("chi-square, {dist}, load case {lc}, {c}");
                    let (est, lo, hi) = boot.get("chi2", &main, lc, c, dist).unwrap_or((f64::NAN, f64::NAN, f64::NAN));
                    same(&name, ours, est)?;
                    // Ours passes against our own threshold (merging intervals lowers it), the
                    // paper's against its 18.48.
                    let verdict = on_verdicts(paper, paper < p.threshold.chi2, ours, lo, hi, |v| v < own);
                    let biased = boot.biased_at("chi2", &main, lc, c, dist);
                    add(
                        name,
                        src,
                        REPRODUCTION,
                        paper,
                        ours,
                        (lo, hi),
                        (ours / paper, "ratio"),
                        format!("paper inside our interval and the same pass/fail (ours against {own:.2}); interval across {own:.2}: inconclusive"),
                        verdict,
                        biased,
                    );
                }
            }
        }
    }
    // Reproduction: Table 5 confidence levels. The paper's verdict: 94 % or more.
    for (group, key) in [("1", "confidence_1"), ("2-5", "confidence_2_5")] {
        for c in CLASSES {
            if let Some(i) = find(conf, &[("bridges", group), ("road_class", c)]) {
                let ours = conf.f64s("confidence")?[i];
                let paper = p.table5[key][c];
                let name = format!("confidence of the proposed IM, bridges {group}, {c}");
                let (est, lo, hi) = boot.get("confidence", group, 0, c, "extreme-i").unwrap_or((f64::NAN, f64::NAN, f64::NAN));
                same(&name, ours, est)?;
                add(
                    name,
                    "Table 5, p. 29",
                    REPRODUCTION,
                    paper,
                    ours,
                    (lo, hi),
                    pp(ours, paper),
                    "paper inside our interval and both at least 94 % or both below; interval across 94 %: inconclusive".into(),
                    on_value(paper, ours, lo, hi, |v| v >= 0.94),
                    boot.biased_at("confidence", group, 0, c, "extreme-i"),
                );
            }
        }
    }
    // Reproduction: Table 6 exceedances, Load Case I (the paper's case, docs/PARAMETERS.md).
    for (b, row) in [(6, &p.table6.bridge_6), (7, &p.table6.bridge_7)] {
        for c in CLASSES {
            if let Some(i) = find(exc, &[("bridge", &b.to_string()), ("load_case", "1"), ("road_class", c)]) {
                let ours = exc.i64s("exceed")?[i] as f64;
                let n = exc.i64s("total")?[i] as f64;
                let paper = row[c] as f64;
                let name = format!("exceedances of the proposed IM, bridge {b}, {c} (of {n})");
                let (est, lo, hi) = boot.get("exceedances", &b.to_string(), 1, c, "").unwrap_or((f64::NAN, f64::NAN, f64::NAN));
                same(&name, ours, est)?;
                add(
                    name,
                    "Table 6, p. 30",
                    REPRODUCTION,
                    paper,
                    ours,
                    (lo, hi),
                    (ours - paper, "count"),
                    "paper inside our interval and both at most 1 or both above; interval across 1: inconclusive".into(),
                    on_value(paper, ours, lo, hi, |v| v <= 1.0),
                    boot.biased_at("exceedances", &b.to_string(), 1, c, ""),
                );
            }
        }
    }
    // Reproduction: the group tests of Section 6 (Extreme-I, Bridge 1 alone, Bridges 2-5 pooled).
    {
        let (gb, gl, gc, gchi, gthr) =
            (fits.strs("bridges")?, fits.i64s("load_case")?, fits.strs("road_class")?, fits.f64s("chi2")?, fits.f64s("threshold")?);
        for i in 0..fits.height() {
            let name = format!("chi-square, extreme-i, bridges {}, load case {}, {}", gb[i], gl[i], gc[i]);
            let (est, lo, hi) = boot.get("chi2_group", &gb[i], gl[i], &gc[i], "extreme-i").unwrap_or((f64::NAN, f64::NAN, f64::NAN));
            same(&name, gchi[i], est)?;
            add(
                name,
                "Section 6, p. 27 (passes, no value given)",
                REPRODUCTION,
                gthr[i],
                gchi[i],
                (lo, hi),
                (gchi[i] / gthr[i], "ratio to the threshold"),
                format!("the paper: passes; our whole interval below {:.2}: agrees, wholly above: differs, across: inconclusive", gthr[i]),
                on_bound(false, gthr[i], lo, hi),
                boot.biased_at("chi2_group", &gb[i], gl[i], &gc[i], "extreme-i"),
            );
        }
    }
    // Reproduction: the statements of Sections 5.1 and 6.
    let s = &p.statements;
    let ratio = |ours: f64, paper: f64| (ours / paper, "ratio");
    // "the average impact factor varying from greater than 1.0 when very poor to less than 0.15
    // when very good" (Load Case I): the per-case averages of Fig. 7 (20 replicates each).
    for (class, above, bound) in [("very_poor", true, s.lc1_mean_very_poor_above), ("very_good", false, s.lc1_mean_very_good_below)] {
        if let Some((ours, lo, hi)) = boot.get("largest_case_mean", &main, 1, class, "") {
            let side = if above { "above" } else { "below" };
            add(
                format!("largest case-mean IM, load case I, {} , {side}", class.replace('_', " ")).replace(" ,", ","),
                "Section 5.1, p. 24 (Fig. 7)",
                REPRODUCTION,
                bound,
                ours,
                (lo, hi),
                ratio(ours, bound),
                format!("our interval {side} the paper's bound"),
                on_bound(above, bound, lo, hi),
                boot.biased_at("largest_case_mean", &main, 1, class, ""),
            );
        }
    }
    // Section 5: "the COV of the mean estimate ... was calculated to be less than 10%" (20 runs).
    if let Some((frac, lo, hi)) = boot.get("cov_fraction", &main, 0, "", "") {
        add(
            "fraction of cases whose mean IM has a COV below 10 %".into(),
            "Section 5, p. 24",
            REPRODUCTION,
            1.0,
            frac,
            (lo, hi),
            pp(frac, 1.0),
            "the paper: every case (1.0) inside our interval and at least 0.9; interval across 0.9: inconclusive".into(),
            on_value(1.0, frac, lo, hi, |v| v >= 0.9),
            boot.biased_at("cov_fraction", &main, 0, "", ""),
        );
    }
    for (list, above) in [(&s.below_aashto, false), (&s.above_aashto, true)] {
        for c in list {
            if let Some((m, lo, hi)) = boot.get("class_mean", &main, 0, c, "") {
                let side = if above { "above" } else { "below" };
                add(
                    format!("mean IM (both load cases), {c}, {side} AASHTO LRFD"),
                    "Section 6, Fig. 12, p. 27",
                    REPRODUCTION,
                    0.33,
                    m,
                    (lo, hi),
                    ratio(m, 0.33),
                    format!("our interval {side} 0.33"),
                    on_bound(above, 0.33, lo, hi),
                    boot.biased_at("class_mean", &main, 0, c, ""),
                );
            }
        }
    }
    // Reproduction: the trends of Sections 5.1 and 6 (speed, span, roughness).
    out.extend(super::trends::checks(plan, boot, speed_tests));
    Ok(out)
}

/// The slice of the plan this stage reads (its key's `params`).
pub fn params(plan: &Plan) -> Plan {
    plan.clone()
}

impl Stage for Report {
    /// The whole plan: the report restates the configuration beside the paper.
    type Params = Plan;
    const ID: &'static str = ID;
    const PACKAGE: &'static str = env!("CARGO_PKG_NAME");
    const DEPS: &'static [&'static str] = &["modes", "impact", "distribution", "confidence", "reliability"];

    fn run(&self, plan: &Plan, ctx: &Ctx) -> Result<Vec<Output>, StageError> {
        let f1 = ctx.table("modes", "f1")?;
        let stat = ctx.table("impact", "static")?;
        let ims = ctx.table("impact", "impact_factors")?;
        let chi = ctx.table("distribution", "chi_square")?;
        let fits = ctx.table("distribution", "gumbel_fits")?;
        let conf = ctx.table("confidence", "confidence")?;
        let exc = ctx.table("confidence", "exceedance")?;
        let data = Data::new(&ims)?;
        let boot = Bootstrapped::run(plan, &data);
        let speed_tests = super::trends::speed_tests(plan, &data.observed());
        let cs = checks(plan, &f1, &stat, &chi, &conf, &exc, &fits, &boot, &speed_tests)?;
        let t = Table::new()
            .with("check", Column::Str(cs.iter().map(|c| c.name.clone()).collect()))
            .with("source", Column::Str(cs.iter().map(|c| c.source.clone()).collect()))
            .with("kind", Column::Str(cs.iter().map(|c| c.kind.to_string()).collect()))
            .with("paper", Column::F64(cs.iter().map(|c| c.paper).collect()))
            .with("ours", Column::F64(cs.iter().map(|c| c.ours).collect()))
            .with("lo", Column::F64(cs.iter().map(|c| c.lo).collect()))
            .with("hi", Column::F64(cs.iter().map(|c| c.hi).collect()))
            .with("distance", Column::F64(cs.iter().map(|c| c.distance).collect()))
            .with("unit", Column::Str(cs.iter().map(|c| c.unit.to_string()).collect()))
            .with("rule", Column::Str(cs.iter().map(|c| c.rule.clone()).collect()))
            .with("verdict", Column::Str(cs.iter().map(|c| c.verdict.to_string()).collect()))
            .with("basis", Column::Str(cs.iter().map(|c| c.basis.to_string()).collect()))
            .with("interval_biased", Column::Bool(cs.iter().map(|c| c.biased.is_some()).collect()))
            .with("required", Column::Bool(cs.iter().map(|c| c.required).collect()));
        let mut md = markdown(plan, &cs, &f1, &conf, &chi, &boot);
        md += &super::reliability_report::section(plan, &ctx.table("reliability", "reliability")?, &ctx.table("reliability", "rating")?)?;
        Ok(vec![
            Output::table("verification", &t, Some("verification.parquet"))?,
            Output::table("bootstrap", &boot.table(), Some("bootstrap.parquet"))?,
            Output { name: "report".into(), bytes: md.into_bytes(), publish: Publish::Results("REPORT.md".into()) },
        ])
    }
}

/// ", verdict" of the check named `name`, for a cell of the paper's tables ("" if none).
fn verdict_of(cs: &[Check], name: &str) -> String {
    cs.iter().find(|c| c.name == name).map_or(String::new(), |c| format!(", {}", c.verdict))
}

/// The figures that draw a check's numbers and the tables that keep them, from the place of the
/// paper it cites (`source`): the figures it names, Tables 3 and 4 with Figs. 8 and 11 (their
/// histograms and fits), Table 1 with the mode shapes; `bootstrap.parquet` for every interval.
pub fn origin(c: &Check) -> (Vec<&'static str>, Vec<&'static str>) {
    let s = c.source.as_str();
    let mut numbers: Vec<u32> = Vec::new();
    for (i, _) in s.match_indices("Fig") {
        let rest = &s[i..];
        let end = [", p.", ";", ")"].iter().filter_map(|t| rest.find(t)).min().unwrap_or(rest.len());
        numbers.extend(rest[..end].split(|ch: char| !ch.is_ascii_digit()).filter_map(|d| d.parse::<u32>().ok()));
    }
    if s.starts_with("Table 3") {
        numbers.push(8);
    }
    if s.starts_with("Table 4") {
        numbers.push(11);
    }
    if s.starts_with("Section 5.1, p. 25") {
        numbers.extend([8, 11]);
    }
    let mut figures: Vec<&'static str> = Vec::new();
    for n in numbers {
        let stem = format!("fig{n:02}");
        if let Some((f, _)) = FIGURES.iter().find(|(f, _)| f.starts_with(&stem)) {
            if !figures.contains(f) {
                figures.push(f);
            }
        }
    }
    if s.starts_with("Table 1") {
        figures.push("mode_shapes.png");
    }
    let table = if s.starts_with("Table 1") {
        "modes_f1.parquet"
    } else if s.contains("Figs. 6 and 9") {
        "static.parquet"
    } else if s.starts_with("Table 3") || s.starts_with("Table 4") || s.starts_with("Section 5.1, p. 25") {
        "chi_square.parquet"
    } else if s.starts_with("Table 5") {
        "confidence.parquet"
    } else if s.starts_with("Table 6") {
        "exceedance.parquet"
    } else if s.starts_with("Section 6, p. 27 (passes") {
        "gumbel_fits.parquet"
    } else {
        "im_means.parquet"
    };
    let mut files = vec![table];
    if c.lo < c.hi {
        files.push("bootstrap.parquet");
    }
    (figures, files)
}

/// "Fig. 8" for fig08_..., the file's stem in words otherwise.
fn figure_label(file: &str) -> String {
    match file.strip_prefix("fig").and_then(|r| r.get(..2)).and_then(|d| d.parse::<u32>().ok()) {
        Some(n) => format!("Fig. {n}"),
        None => file.trim_end_matches(".png").replace('_', " "),
    }
}

/// The section "Provenance": what this report was computed from, so that a reader can tell two
/// runs apart and name the code that made one.
fn provenance(w: &mut String, plan: &Plan) {
    let config = serde_json::to_vec(plan).map(|b| crate::engine::key::content_hash(&b)).unwrap_or_default();
    let prints = crate::fingerprints::all();
    let code = prints.get(env!("CARGO_PKG_NAME"));
    let compiler = code.and_then(|c| c.sources.get("compiler")).and_then(|v| v.lines().next()).unwrap_or("-");
    let _ = writeln!(w, "## Provenance\n\n| what | value |\n|---|---|");
    let _ = writeln!(w, "| configuration hash (blake3 of the checked configuration, every default filled in) | `{config}` |");
    let _ = writeln!(
        w,
        "| code fingerprint (every source file of the program, the Cargo.lock entry of every crate it links, the compiler, the build settings) | `{}` |",
        code.map_or("-", |c| c.hash.as_str())
    );
    let _ = writeln!(w, "| repro version | {} |", env!("CARGO_PKG_VERSION"));
    let _ = writeln!(w, "| compiler | {compiler} |");
    let _ = writeln!(w, "| seed (`seed`, master of every ChaCha stream) | {} |\n", plan.seed);
}

/// Counts of a kind's verdicts, in the order given.
pub fn tally(cs: &[Check], kind: &str, verdicts: &[&str]) -> Vec<usize> {
    verdicts.iter().map(|v| cs.iter().filter(|c| c.kind == kind && c.verdict == *v).count()).collect()
}

/// "x [lo, hi]" with a precision that suits the value.
fn with_interval(v: f64, lo: f64, hi: f64) -> String {
    if lo == hi && lo == v {
        readable(v)
    } else {
        format!("{} [{}, {}]", readable(v), readable(lo), readable(hi))
    }
}

/// A number with a precision that suits it; beyond 1e6 in scientific notation (a chi-square
/// of 9.4e30 is not read digit by digit).
fn readable(x: f64) -> String {
    let a = x.abs();
    if !x.is_finite() {
        format!("{x}")
    } else if a >= 1e6 {
        format!("{x:.3e}")
    } else if a >= 100.0 {
        format!("{x:.0}")
    } else if a >= 1.0 {
        format!("{x:.2}")
    } else {
        format!("{x:.4}")
    }
}

/// A signed distance: four decimals, beyond 1e6 in scientific notation.
fn signed(x: f64) -> String {
    if x.is_finite() && x.abs() >= 1e6 {
        format!("{x:+.3e}")
    } else {
        format!("{x:+.4}")
    }
}

/// The section "Where the reproduction departs from the paper, and why": this run's side of each
/// departure (its checks), and where the runs that look for its cause are written.
fn departures(w: &mut String, cs: &[Check], chi: &Table) {
    let _ = writeln!(w, "## Where the reproduction departs from the paper, and why

The departures this run measures, each with its check below. Their causes are looked for in runs of other configurations, which a stage of this run cannot make: `repro sweep configs/causes.toml` runs every candidate cause (the start, the road band, the truck's values, tyre and bridge damping, the modes and the static correction, the lanes, the response the IM is taken from, and the interactions they point to) and writes [`CAUSES.md`](CAUSES.md), with every departure variant by variant; `repro tails` splits every crossing's IM into the truck's part and the bridge's and writes [`TAILS.md`](TAILS.md). The finding in words, with the numbers, is the README's section of the same name.\n\n| departure | the paper | this run [interval] | verdict | causes studied in |\n|---|---|---|---|---|");
    let rows = [
        ("speed: largest over smallest normalised case mean, every class", "no clear trend (max/min below 1.25)", "CAUSES.md"),
        ("span: relative change of the mean IM across the spans past 16.76 m, every class", "little change (within +-0.25)", "CAUSES.md"),
        (
            "span: share of (load case, speed, class) cells where the shortest bridge has the largest case mean",
            "Bridge 1 largest most of the time (above 0.5)",
            "CAUSES.md",
        ),
        ("fraction of cases whose mean IM has a COV below 10 %", "every case (1.0)", "CAUSES.md"),
    ];
    for (name, paper, at) in rows {
        if let Some(c) = cs.iter().find(|c| c.name == name) {
            let _ = writeln!(w, "| {name} | {paper} | {} | {} | {at} |", with_interval(c.ours, c.lo, c.hi), c.verdict);
        }
    }
    let ext: Vec<&Check> = cs.iter().filter(|c| c.name.starts_with("chi-square, extreme-i, load case")).collect();
    let same = ext.iter().filter(|c| c.verdict == "agrees" || c.verdict == "consistent").count();
    let inconclusive = ext.iter().filter(|c| c.verdict == "inconclusive").count();
    let _ = writeln!(w, "| Extreme-I's chi-square, cell by cell (Tables 3-4) | its pass/fail in each of the {} cells | {same} with the paper's verdict, {inconclusive} inconclusive, {} differ | - | CAUSES.md |", ext.len(), ext.len() - same - inconclusive);
    if let (Ok(d), Ok(n)) = (chi.strs("distribution"), chi.i64s("nonpositive")) {
        let count: i64 = (0..chi.height()).filter(|&i| d[i] == "extreme-i").map(|i| n[i]).sum();
        let total: i64 = chi.i64s("n").map(|v| (0..chi.height()).filter(|&i| d[i] == "extreme-i").map(|i| v[i]).sum()).unwrap_or(0);
        let _ =
            writeln!(w, "| non-positive IMs of the main bridges | none (its log-normal statistics are finite) | {count} of {total} | - | TAILS.md |");
    }
    let _ = writeln!(w);
}

fn markdown(plan: &Plan, cs: &[Check], f1: &Table, conf: &Table, chi: &Table, boot: &Bootstrapped) -> String {
    let mut s = String::new();
    let w = &mut s;
    let f = tally(cs, FORMULA, &["pass", "FAIL"]);
    let cal = tally(cs, CALIBRATION, &["shown"]);
    let r = tally(cs, REPRODUCTION, &["agrees", "consistent", "inconclusive", "differs"]);
    let by = |b: &str| cs.iter().filter(|c| c.kind == REPRODUCTION && c.verdict == "agrees" && c.basis == b).count();
    let level = plan.statistics.bootstrap_level * 100.0;
    let _ = writeln!(w, "# Deng & Cai (2010), regenerated\n\nWritten by `repro run all` (stage `report`) from this run's results; every number of the paper that is compared here is in `data/paper.toml`, with its table and page.\n");
    let _ = writeln!(w, "**Reproduction checks (numbers that come out of the simulation): {} of {} agree**, {} are consistent in verdict only, {} are inconclusive (our {level:.0} % bootstrap interval holds both outcomes), {} differ. Formula checks (the paper's equations transcribed): {} pass, {} fail. Calibration: {} values shown, never counted as agreement.\n", r[0], r.iter().sum::<usize>(), r[1], r[2], r[3], f[0], f[1], cal[0]);
    let _ = writeln!(w, "The {} agreements by what they rest on: {} the paper's value inside our interval (with the same pass/fail, and the interval no wider than {WIDE} times our value), {} a bound the paper states with our whole interval on its side, {} the same governing girder (static, no interval), {} a statement of the paper about a trend, read as a region of its statistic with our whole interval inside (`src/stages/trends.rs`, thresholds in docs/PARAMETERS.md).\n", r[0], by("value"), by("bound"), by("girder"), by("statement"));
    let biased: Vec<(&Check, Bias)> = cs.iter().filter_map(|c| c.biased.map(|b| (c, b))).collect();
    let _ = writeln!(w, "**Biased bootstrap intervals: {} of the reproduction checks' intervals** come from a bootstrap whose resamples lie (nearly) all on one side of the estimate: the estimate is outside the central {level:.0} % of its own resamples, so the bias-corrected interval would end at the estimate, and the plain percentile interval does not hold it. Such an interval is the hull of the two, so that a verdict on it holds under both readings (column `interval_biased` of `verification.parquet`; `share_below`, `lo_percentile`, `hi_percentile` and `biased` of `bootstrap.parquet`).{}\n", biased.len(), if biased.is_empty() { String::new() } else { format!(" They are: {}.", biased.iter().map(|(c, b)| format!("{}: {}, {:.1} % of the resamples below it, plain percentile interval [{}, {}]", c.name, with_interval(c.ours, c.lo, c.hi), b.share_below * 100.0, readable(b.percentile.0), readable(b.percentile.1))).collect::<Vec<_>>().join("; ")) });
    let (chi_share, chi_n) = boot.median_share_below(&["chi2", "chi2_group"], None);
    let (ext_share, _) = boot.median_share_below(&["chi2", "chi2_group"], Some("extreme-i"));
    let _ = writeln!(w, "Why: a resample draws each case's replicates with replacement, so it has ties, and ties pile values into the same histogram intervals: a goodness-of-fit statistic grows with them. Over the {chi_n} chi-square statistics the median share of resamples below the estimate is {chi_share:.2} ({ext_share:.2} for Extreme-I), where an unbiased bootstrap gives 0.5; the bias correction moves each chi-square interval down accordingly, and where fewer than {:.0} % of the resamples are below the estimate it would end the interval there. A share of resampled cases whose mean has a COV below 10 % is biased the same way (a resample's variance has expectation (n - 1)/n of the sample's, so its COVs are smaller).\n", (1.0 - plan.statistics.bootstrap_level) * 50.0);
    provenance(w, plan);
    departures(w, cs, chi);
    let _ = writeln!(w, "Intervals: bootstrap over the replicates ({} resamples; within every case (bridge, load case, speed, class) its {} replicates are drawn with replacement, seeded from the master seed), central {level:.0} %: `results/bootstrap.parquet` holds every chi-square statistic, confidence level, exceedance count and case mean with its interval. No reproduction check is `required` (`repro verify` fails only on a formula check): each depends on choices the paper leaves open, the road-class reading first (see *What was fitted*).\n", boot.resamples, plan.design.replicates);
    let _ = writeln!(w, "## Table 1: fundamental frequencies\n\n| bridge | paper (Hz) | model, uncalibrated (Hz) | stiffness scale | calibrated (Hz) |\n|---|---|---|---|---|");
    if let (Ok(b), Ok(m), Ok(k), Ok(c)) = (f1.i64s("bridge"), f1.f64s("f1_model_hz"), f1.f64s("stiffness_scale"), f1.f64s("f1_calibrated_hz")) {
        for i in 0..f1.height() {
            let paper = published().table1.f1_hz.get(&b[i].to_string()).map_or("-".to_string(), |v| format!("{v:.2}"));
            let _ = writeln!(w, "| {} | {paper} | {:.2} | {:.3} | {:.2} |", b[i], m[i], k[i], c[i]);
        }
    }
    let main = label(&plan.design.main_bridges);
    let _ = writeln!(
        w,
        "\n## Tables 3 and 4: chi-square values, paper / ours [{level:.0} % interval]; threshold {:.2}\n",
        chi.f64s("threshold").ok().and_then(|t| t.first().copied()).unwrap_or(f64::NAN)
    );
    for (lc, table) in [(1, &published().table3), (2, &published().table4)] {
        let _ = writeln!(
            w,
            "Load Case {}\n\n| distribution | very poor | poor | average | good | very good |\n|---|---|---|---|---|---|",
            if lc == 1 { "I" } else { "II" }
        );
        for (dist, row) in table {
            let cells: Vec<String> = CLASSES
                .iter()
                .map(|c| {
                    let ours = boot.get("chi2", &main, lc, c, dist).map(|(v, lo, hi)| with_interval(v, lo, hi));
                    format!(
                        "{:.2} / {}{}",
                        row[*c],
                        ours.unwrap_or_else(|| "-".into()),
                        verdict_of(cs, &format!("chi-square, {dist}, load case {lc}, {c}"))
                    )
                })
                .collect();
            let _ = writeln!(w, "| {dist} | {} |", cells.join(" | "));
        }
        let _ = writeln!(w);
    }
    let _ = writeln!(w, "Large values come from single impact factors far in a fitted tail (e.g. negative IMs, where R_d < R_s, against the Extreme-I left tail): the paper's method (10 equal-width intervals, no merging of sparse ones) is followed as written.\n");
    let _ = writeln!(w, "## Section 6: Extreme-I for each bridge group (the paper: every one passes)\n\n| bridges | load case | very poor | poor | average | good | very good |\n|---|---|---|---|---|---|---|");
    for (name, _) in groups(&plan.design, &crate::stages::spans(plan)) {
        for &lc in &plan.design.load_cases {
            let cells: Vec<String> = CLASSES
                .iter()
                .map(|c| {
                    cs.iter().find(|k| k.name == format!("chi-square, extreme-i, bridges {name}, load case {lc}, {c}")).map_or("-".into(), |k| {
                        format!("{} ({}), {}", with_interval(k.ours, k.lo, k.hi), if k.ours < k.paper { "passes" } else { "fails" }, k.verdict)
                    })
                })
                .collect();
            let _ = writeln!(w, "| {name} | {lc} | {} |", cells.join(" | "));
        }
    }
    let _ = writeln!(w, "\n## Table 5: proposed IM (Eq. 11) and its confidence level, paper / ours [{level:.0} % interval]\n\n| bridges | very poor | poor | average | good | very good |\n|---|---|---|---|---|---|");
    for (group, pk, ck) in [("1", "proposed_1", "confidence_1"), ("2-5", "proposed_2_5", "confidence_2_5")] {
        let cells: Vec<String> = CLASSES
            .iter()
            .map(|c| {
                let ours = find(conf, &[("bridges", group), ("road_class", c)]).and_then(|i| conf.f64s("confidence").ok().map(|v| v[i]));
                let iv = boot
                    .get("confidence", group, 0, c, "extreme-i")
                    .map_or(String::new(), |(_, lo, hi)| format!(" [{:.1}, {:.1}]", lo * 100.0, hi * 100.0));
                format!(
                    "{:.2}: {:.1} % / {}{iv}{}",
                    published().table5[pk][*c],
                    published().table5[ck][*c] * 100.0,
                    ours.map_or("-".into(), |v| format!("{:.1} %", v * 100.0)),
                    verdict_of(cs, &format!("confidence of the proposed IM, bridges {group}, {c}"))
                )
            })
            .collect();
        let _ = writeln!(w, "| {group} | {} |", cells.join(" | "));
    }
    let _ = writeln!(w, "\n## Eq. (11) refitted to this model [{level:.0} % interval]\n\nEq. (11)'s form, IM = R x (0.33 + s (16.76 - L)) below 16.76 m and R x 0.33 past it, with the class terms R and the span slope s fitted (`src/stages/refit.rs`): for each bridge group and class the design value is the IM with a {:.1} % Extreme-I confidence (`confidence.refit_level`, the median of the paper's Table 5 levels; the CDF averaged over the load cases, as Table 5's), and the form is fitted to these by least squares on their logarithms.\n", plan.confidence.refit_level * 100.0);
    let slope = boot.get("refit_slope", &main, 0, "", "").map_or("-".into(), |(v, lo, hi)| with_interval(v, lo, hi));
    let _ = writeln!(w, "Span slope s: paper {} per m, refit {slope} per m.\n", crate::codes::SPAN_SLOPE);
    let group_names: Vec<String> = groups(&plan.design, &crate::stages::spans(plan)).into_iter().map(|g| g.0).collect();
    let _ = writeln!(
        w,
        "| class | RSI, paper | R, refit | {} | {} |\n|---|---|---|{}",
        group_names.iter().map(|g| format!("design value, bridges {g}")).collect::<Vec<_>>().join(" | "),
        group_names.iter().map(|g| format!("confidence under the refit, bridges {g}")).collect::<Vec<_>>().join(" | "),
        "---|".repeat(2 * group_names.len())
    );
    for c in CLASSES.iter().rev() {
        let Some(class) = crate::road::RoadClass::from_name(c).filter(|k| plan.design.road_classes.contains(k)) else { continue };
        let Some(rsi) = plan.confidence.rsi.get(&class) else { continue };
        let iv = |stat: &str, b: &str| boot.get(stat, b, 0, c, "").map_or("-".into(), |(v, lo, hi)| with_interval(v, lo, hi));
        let pct = |b: &str| {
            boot.get("refit_confidence", b, 0, c, "")
                .map_or("-".into(), |(v, lo, hi)| format!("{:.1} % [{:.1}, {:.1}]", v * 100.0, lo * 100.0, hi * 100.0))
        };
        let _ = writeln!(
            w,
            "| {} | {rsi} | {} | {} | {} |",
            c.replace('_', " "),
            iv("refit_rsi", &main),
            group_names.iter().map(|g| iv("design_value", g)).collect::<Vec<_>>().join(" | "),
            group_names.iter().map(|g| pct(g)).collect::<Vec<_>>().join(" | ")
        );
    }
    let _ = writeln!(w, "\nThe paper's Eq. (11) against the refit: where the refit's R is below the paper's RSI, Eq. (11) is conservative for this model (Table 5 above: its confidence levels); a refit slope whose interval excludes 0.01 says the span term does not carry over. The confidence under the refit differs from the level where one slope cannot serve every class.");
    let _ = writeln!(w, "\n## Trends: the normalised case-mean curve against speed [{level:.0} % interval]\n\nEach case mean (20 replicates) over its (bridge, load case, class) mean over the speeds, averaged over the main bridges and load cases; 1 everywhere if speed had no effect. The paper: \"jump up and down\", no clear trend (p. 27). The trend checks below read each statement of the paper as a region of its statistic (`src/stages/trends.rs`).\n");
    let mut speeds = plan.design.speeds_kmh.clone();
    speeds.sort_by(f64::total_cmp);
    let trend_classes: Vec<&str> = std::iter::once("").chain(CLASSES.iter().rev().copied()).collect();
    let _ = writeln!(
        w,
        "| speed (km/h) | {} |\n|---|{}",
        trend_classes.iter().map(|c| if c.is_empty() { "every class".to_string() } else { c.replace('_', " ") }).collect::<Vec<_>>().join(" | "),
        "---|".repeat(trend_classes.len())
    );
    for sp in &speeds {
        let cells: Vec<String> = trend_classes
            .iter()
            .map(|c| boot.get_at_speed("speed_curve", &main, *sp, c).map_or("-".into(), |(v, lo, hi)| with_interval(v, lo, hi)))
            .collect();
        let _ = writeln!(w, "| {sp} | {} |", cells.join(" | "));
    }
    for (kind, title, what) in [
        (
            REPRODUCTION,
            "Reproduction checks",
            "values that come out of the simulation; distance as a ratio, percentage points or a count; the interval is the bootstrap's",
        ),
        (FORMULA, "Formula checks", "the paper's equations transcribed: these must hold"),
        (CALIBRATION, "Calibration", "what the model is tuned to: shown, never counted as agreement"),
    ] {
        let _ = writeln!(
            w,
            "\n## {title}\n\n{what}; row: the check's row of `verification.parquet`; figure and data: where its numbers are drawn and kept.\n\n| row | check | source | paper | ours [interval] | distance | rule | verdict | figure and data |\n|---|---|---|---|---|---|---|---|---|"
        );
        for (row, c) in cs.iter().enumerate().filter(|(_, c)| c.kind == kind) {
            let (figures, files) = origin(c);
            let mut at: Vec<String> = figures.iter().map(|f| format!("[{}](../figures/{f})", figure_label(f))).collect();
            at.extend(files.iter().map(|f| format!("`{f}`")));
            let _ = writeln!(
                w,
                "| {row} | {} | {} | {:.4} | {} | {} {} | {} | {} | {} |",
                c.name,
                c.source,
                c.paper,
                with_interval(c.ours, c.lo, c.hi),
                signed(c.distance),
                c.unit,
                c.rule,
                c.verdict,
                at.join(", ")
            );
        }
    }
    let _ = writeln!(w, "\n## What was fitted\n\nChoices made because they reproduce the paper, not because the paper states them:\n\n- `road.convention = \"omega-table\"`: the paper's road classes are read with the PSD levels of its own table (phi(n0) 1, 4, 16, 64, 256 x 1e-6 m^3 for very good ... very poor). The other reading, ISO 8608's class midpoints (`configs/iso8608.toml`, PSD about 6.3 x larger), gives impact factors about 2.5 x larger and does not reproduce Tables 5 and 6 (`repro diff pipeline.toml configs/iso8608.toml`; README). This choice was kept *because* it matches Tables 5 and 6, so their agreement is partly fitted.\n- `calibrate_f1_hz`: the girder stiffness of bridges 1-5 is scaled so f1 equals Table 1 (the calibration checks above); bridges 6 and 7 take bridge 2's scale.\n- `statistics.min_expected = 0` and `interval_scheme = \"equal-width\"`: the paper's method as written; merging sparse intervals (`configs/merged-intervals.toml`) raises the Extreme-I passes.\n\nHow much every such choice moves the paper's conclusions: `repro sweep configs/sensitivity.toml` (below).\n");
    let _ = writeln!(w, "## Sensitivity\n\nWhich of the paper's conclusions survive every variant of the values it leaves out, and which depend on a choice: [`SENSITIVITY.md`](SENSITIVITY.md), with `results/sensitivity.parquet` and [`figures/sensitivity.png`](../figures/sensitivity.png). They are written by `repro sweep configs/sensitivity.toml` (one-at-a-time variants on one cache), not by this stage: this report holds only what `repro run all` computes, so a rerun never changes it.\n");
    let _ = writeln!(w, "\n## Choices this run used (docs/PARAMETERS.md: [choice] and [inferred])\n\n| key | value |\n|---|---|");
    let r = &plan.road;
    let rows: Vec<(String, String)> = vec![
        ("seed".into(), plan.seed.to_string()),
        ("road.convention".into(), r.convention.map_or("explicit".into(), |c| format!("{c:?}"))),
        ("road.phi_n0_m3".into(), r.phi_n0_m3.iter().map(|(k, v)| format!("{} {v:.3e}", k.name())).collect::<Vec<_>>().join(", ")),
        ("road.n1, n2, bands, spacing".into(), format!("{} to {} cycle/m, {} bands, {} m", r.n1_cycle_per_m, r.n2_cycle_per_m, r.bands, r.spacing_m)),
        ("road.approach_m".into(), r.approach_m.to_string()),
        ("coupled.dt_s, damping_ratio".into(), format!("{} s, {}", plan.coupled.dt_s, plan.coupled.damping_ratio)),
        ("coupled.free_vibration_periods".into(), plan.coupled.free_vibration_periods.to_string()),
        ("coupled.static_correction".into(), plan.coupled.static_correction.to_string()),
        ("coupled.lane_centres_m".into(), format!("{:?}", plan.coupled.lane_centres_m)),
        ("modes.cutoff_hz, min_modes".into(), format!("{} Hz, {}", plan.modes.cutoff_hz, plan.modes.min_modes)),
        ("statistics.fit, interval_scheme".into(), format!("{:?}, {:?}", plan.statistics.fit, plan.statistics.interval_scheme)),
        ("vehicle: axle roll inertia".into(), "mass x B^2 / 3 unless given".into()),
    ];
    for (k, v) in rows {
        let _ = writeln!(w, "| `{k}` | {v} |");
    }
    for b in &plan.bridges {
        let _ = writeln!(w, "| bridge {} | girder E {:.0} GPa, deck E {:.0} GPa, density {}, deck width {} m, barriers {} kg/m, girder depth {:.3} m, yb {:.3} m, calibrate {:?} / like {:?} |", b.id, b.girder_e_pa / 1e9, b.deck_e_pa / 1e9, b.density_kg_m3, b.deck_width_m, b.barrier_mass_kg_per_m, b.girder_depth_m, b.girder_yb_m, b.calibrate_f1_hz, b.calibrate_like);
    }
    let _ = writeln!(w, "\n## Figures\n");
    for (f, what) in FIGURES {
        let _ = writeln!(w, "- [{f}](../figures/{f}): {what}");
    }
    s
}

/// The figures of the `figures` stage, linked from the report.
pub const FIGURES: [(&str, &str); 11] = [
    ("fig06_static_lc1.png", "Fig. 6, maximum static mid-span deflections, Load Case I"),
    ("fig07_im_speed_lc1.png", "Fig. 7, mean IM against speed, Load Case I"),
    ("fig08_histograms_lc1.png", "Fig. 8, IM histograms and Extreme-I fits, Load Case I"),
    ("fig09_static_lc2.png", "Fig. 9, maximum static mid-span deflections, Load Case II"),
    ("fig10_im_speed_lc2.png", "Fig. 10, mean IM against speed, Load Case II"),
    ("fig11_histograms_lc2.png", "Fig. 11, IM histograms and Extreme-I fits, Load Case II"),
    ("fig12_im_parameters.png", "Fig. 12, mean IM against span, speed and road class"),
    ("mode_shapes.png", "the first mode shapes of the bridge named by figures.mode_shapes_bridge"),
    ("profiles_sample.png", "a sample road profile per class"),
    ("crossing_sample.png", "one crossing's mid-span deflection, dynamic and static"),
    ("reliability.png", "the reliability index against road class per design IM, with the LRFD target"),
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_value_verdict_is_inconclusive_across_the_threshold_and_never_agrees_in_a_wide_interval() {
        let pass = |v: f64| v < 18.48;
        // The paper's value inside a narrow interval on one side: agrees.
        assert_eq!(on_value(9.0, 9.3, 3.1, 11.5, pass), ("agrees", "value"));
        // Our interval spans the threshold: inconclusive, wherever the paper's value is.
        assert_eq!(on_value(16.44, 40.3, 6.25, 289.0, pass).0, "inconclusive");
        // Inside, on one side, but wider than twice our value: only the verdict counts.
        assert_eq!(on_value(40.0, 20.5, 19.0, 80.0, pass), ("consistent", "verdict"));
        // Outside, other verdict: differs.
        assert_eq!(on_value(23.39, 3.13, 1.16, 3.13, pass), ("differs", "verdict"));
        // The paper's own verdict decides where its threshold is not ours (merged intervals).
        assert_eq!(on_verdicts(17.0, true, 17.0, 16.5, 17.5, |v| v < 16.0).0, "differs");
    }

    #[test]
    fn a_bound_verdict_needs_the_whole_interval_on_its_side() {
        assert_eq!(on_bound(true, 1.0, 1.1, 1.4), ("agrees", "bound"));
        assert_eq!(on_bound(true, 1.0, 0.9, 1.4), ("inconclusive", "bound"));
        assert_eq!(on_bound(false, 0.33, 0.4, 0.5), ("differs", "bound"));
    }
}
