//! REPORT.md: the run against the paper in words and tables, from the checks and the
//! bootstrap (the reliability section is `reliability_report`'s).

use std::fmt::Write;

use ::plan::Plan;
use ::road::RoadClass;
use ::stats::Family;

use super::checks::{f1_columns, row_of, TABLE5_GROUPS};
use super::inputs::Inputs;
use crate::bootstrap::Bootstrapped;
use crate::catalogue::FIGURES;
use crate::check::{find, tally, Basis, Check, CheckId, Kind, Verdict, WIDE};
use crate::confidence::columns as conf_columns;
use crate::distribution::{columns as chi_columns, groups, label};
use crate::paper::{published, CLASS_COLUMNS};
use crate::sample::{spans, Bias, Key, Statistic};
use ::engine::Table;

/// ", verdict" of the check `id`, for a cell of the paper's tables ("" if none).
fn verdict_of(cs: &[Check], id: &CheckId) -> String {
    find(cs, id).map_or(String::new(), |c| format!(", {}", c.verdict.name()))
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

/// What a report was computed from, so that a reader can tell two runs apart and name the
/// code that made one.
pub struct Provenance {
    /// The report stage's code fingerprint.
    pub code: String,
    pub compiler: String,
}

/// The section "Provenance".
fn provenance(w: &mut String, plan: &Plan, code: &Provenance) {
    let config = serde_json::to_vec(plan).map(|b| ::engine::key::content_hash(&b)).unwrap_or_default();
    let _ = writeln!(w, "## Provenance\n\n| what | value |\n|---|---|");
    let _ = writeln!(w, "| configuration hash (blake3 of the checked configuration, every default filled in) | `{config}` |");
    let _ = writeln!(
        w,
        "| code fingerprint of the report (every source file of the statistics stages, the Cargo.lock entry of every crate they link, the compiler, the build settings) | `{}` |",
        if code.code.is_empty() { "-" } else { code.code.as_str() }
    );
    let _ = writeln!(w, "| repro version | {} |", env!("CARGO_PKG_VERSION"));
    let _ = writeln!(w, "| compiler | {} |", if code.compiler.is_empty() { "-" } else { code.compiler.as_str() });
    let _ = writeln!(w, "| seed (`seed`, master of every ChaCha stream) | {} |\n", plan.seed);
}

/// "x [lo, hi]" with a precision that suits the value.
pub fn with_interval(v: f64, lo: f64, hi: f64) -> String {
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
        (CheckId::SpeedRatio(None), "no clear trend (max/min below 1.25)", "CAUSES.md"),
        (CheckId::SpanChange(None), "little change (within +-0.25)", "CAUSES.md"),
        (CheckId::ShortestLargestShare, "Bridge 1 largest most of the time (above 0.5)", "CAUSES.md"),
        (CheckId::CovFraction, "every case (1.0)", "CAUSES.md"),
    ];
    for (id, paper, at) in rows {
        if let Some(c) = find(cs, &id) {
            let _ = writeln!(w, "| {} | {paper} | {} | {} | {at} |", c.name, with_interval(c.ours, c.lo, c.hi), c.verdict.name());
        }
    }
    let ext: Vec<&Check> = cs.iter().filter(|c| matches!(c.id, CheckId::Chi2 { family: Family::ExtremeI, .. })).collect();
    let same = ext.iter().filter(|c| c.verdict.same_side()).count();
    let inconclusive = ext.iter().filter(|c| c.verdict == Verdict::Inconclusive).count();
    let _ = writeln!(w, "| Extreme-I's chi-square, cell by cell (Tables 3-4) | its pass/fail in each of the {} cells | {same} with the paper's verdict, {inconclusive} inconclusive, {} differ | - | CAUSES.md |", ext.len(), ext.len() - same - inconclusive);
    if let (Ok(d), Ok(n)) = (chi.strs(chi_columns::DISTRIBUTION), chi.i64s(chi_columns::NONPOSITIVE)) {
        let ext = |i: &usize| d[*i] == Family::ExtremeI.name();
        let count: i64 = (0..chi.height()).filter(ext).map(|i| n[i]).sum();
        let total: i64 = chi.i64s(chi_columns::N).map(|v| (0..chi.height()).filter(ext).map(|i| v[i]).sum()).unwrap_or(0);
        let _ =
            writeln!(w, "| non-positive IMs of the main bridges | none (its log-normal statistics are finite) | {count} of {total} | - | TAILS.md |");
    }
    let _ = writeln!(w);
}

/// REPORT.md, less its reliability section (`reliability_report`).
pub fn markdown(plan: &Plan, cs: &[Check], t: &Inputs, boot: &Bootstrapped, code: &Provenance) -> String {
    let mut s = String::new();
    let w = &mut s;
    summary(w, plan, cs, boot);
    provenance(w, plan, code);
    departures(w, cs, &t.chi);
    intervals(w, plan, boot);
    table_1(w, &t.f1);
    tables_3_4(w, plan, cs, &t.chi, boot);
    section_6(w, plan, cs);
    table_5(w, plan, cs, &t.conf, boot);
    refit(w, plan, boot);
    trends(w, plan, boot);
    check_tables(w, cs);
    fitted(w);
    choices(w, plan);
    figures(w);
    s
}

/// The title, the tally of the checks and the biased intervals.
fn summary(w: &mut String, plan: &Plan, cs: &[Check], boot: &Bootstrapped) {
    let f = tally(cs, Kind::Formula, &[Verdict::Pass, Verdict::Fail]);
    let cal = tally(cs, Kind::Calibration, &[Verdict::Shown]);
    let r = tally(cs, Kind::Reproduction, &Verdict::REPRODUCTION);
    let by = |b: Basis| cs.iter().filter(|c| c.kind == Kind::Reproduction && c.verdict == Verdict::Agrees && c.basis == b).count();
    let level = plan.statistics.bootstrap_level * 100.0;
    let _ = writeln!(w, "# Deng & Cai (2010), regenerated\n\nWritten by `repro run all` (stage `report`) from this run's results; every number of the paper that is compared here is in `data/paper.toml`, with its table and page.\n");
    let _ = writeln!(w, "**Reproduction checks (numbers that come out of the simulation): {} of {} agree**, {} are consistent in verdict only, {} are inconclusive (our {level:.0} % bootstrap interval holds both outcomes), {} differ. Formula checks (the paper's equations transcribed): {} pass, {} fail. Calibration: {} values shown, never counted as agreement.\n", r[0], r.iter().sum::<usize>(), r[1], r[2], r[3], f[0], f[1], cal[0]);
    let _ = writeln!(w, "The {} agreements by what they rest on: {} the paper's value inside our interval (with the same pass/fail, and the interval no wider than {WIDE} times our value), {} a bound the paper states with our whole interval on its side, {} the same governing girder (static, no interval), {} a statement of the paper about a trend, read as a region of its statistic with our whole interval inside (`crates/stage-statistics/src/trends.rs`, thresholds in docs/PARAMETERS.md).\n", r[0], by(Basis::Value), by(Basis::Bound), by(Basis::Girder), by(Basis::Statement));
    let biased: Vec<(&Check, Bias)> = cs.iter().filter_map(|c| c.biased.map(|b| (c, b))).collect();
    let _ = writeln!(w, "**Biased bootstrap intervals: {} of the reproduction checks' intervals** come from a bootstrap whose resamples lie (nearly) all on one side of the estimate: the estimate is outside the central {level:.0} % of its own resamples, so the bias-corrected interval would end at the estimate, and the plain percentile interval does not hold it. Such an interval is the hull of the two, so that a verdict on it holds under both readings (column `interval_biased` of `verification.parquet`; `share_below`, `lo_percentile`, `hi_percentile` and `biased` of `bootstrap.parquet`).{}\n", biased.len(), if biased.is_empty() { String::new() } else { format!(" They are: {}.", biased.iter().map(|(c, b)| format!("{}: {}, {:.1} % of the resamples below it, plain percentile interval [{}, {}]", c.name, with_interval(c.ours, c.lo, c.hi), b.share_below * 100.0, readable(b.percentile.0), readable(b.percentile.1))).collect::<Vec<_>>().join("; ")) });
    let (chi_share, chi_n) = boot.median_share_below(&[Statistic::Chi2, Statistic::Chi2Group], None);
    let (ext_share, _) = boot.median_share_below(&[Statistic::Chi2, Statistic::Chi2Group], Some(Family::ExtremeI));
    let _ = writeln!(w, "Why: a resample draws each case's replicates with replacement, so it has ties, and ties pile values into the same histogram intervals: a goodness-of-fit statistic grows with them. Over the {chi_n} chi-square statistics the median share of resamples below the estimate is {chi_share:.2} ({ext_share:.2} for Extreme-I), where an unbiased bootstrap gives 0.5; the bias correction moves each chi-square interval down accordingly, and where fewer than {:.0} % of the resamples are below the estimate it would end the interval there. A share of resampled cases whose mean has a COV below 10 % is biased the same way (a resample's variance has expectation (n - 1)/n of the sample's, so its COVs are smaller).\n", (1.0 - plan.statistics.bootstrap_level) * 50.0);
}

/// How the intervals are made.
fn intervals(w: &mut String, plan: &Plan, boot: &Bootstrapped) {
    let level = plan.statistics.bootstrap_level * 100.0;
    let _ = writeln!(w, "Intervals: bootstrap over the replicates ({} resamples; within every case (bridge, load case, speed, class) its {} replicates are drawn with replacement, seeded from the master seed), central {level:.0} %: `results/bootstrap.parquet` holds every chi-square statistic, confidence level, exceedance count and case mean with its interval. No reproduction check is `required` (`repro verify` fails only on a formula check): each depends on choices the paper leaves open, the road-class reading first (see *What was fitted*).\n", boot.resamples, plan.design.replicates);
}

/// Table 1: the fundamental frequencies.
fn table_1(w: &mut String, f1: &Table) {
    let _ = writeln!(w, "## Table 1: fundamental frequencies\n\n| bridge | paper (Hz) | model, uncalibrated (Hz) | stiffness scale | calibrated (Hz) |\n|---|---|---|---|---|");
    if let (Ok(b), Ok(m), Ok(k), Ok(c)) =
        (f1.i64s(f1_columns::BRIDGE), f1.f64s(f1_columns::F1_MODEL_HZ), f1.f64s(f1_columns::STIFFNESS_SCALE), f1.f64s(f1_columns::F1_CALIBRATED_HZ))
    {
        for i in 0..f1.height() {
            let paper = published().table1.f1_hz.get(&b[i].to_string()).map_or("-".to_string(), |v| format!("{v:.2}"));
            let _ = writeln!(w, "| {} | {paper} | {:.2} | {:.3} | {:.2} |", b[i], m[i], k[i], c[i]);
        }
    }
}

/// Tables 3 and 4: the chi-square values.
fn tables_3_4(w: &mut String, plan: &Plan, cs: &[Check], chi: &Table, boot: &Bootstrapped) {
    let level = plan.statistics.bootstrap_level * 100.0;
    let main = label(&plan.design.main_bridges);
    let _ = writeln!(
        w,
        "\n## Tables 3 and 4: chi-square values, paper / ours [{level:.0} % interval]; threshold {:.2}\n",
        chi.f64s(chi_columns::THRESHOLD).ok().and_then(|t| t.first().copied()).unwrap_or(f64::NAN)
    );
    for (lc, table) in [(1u8, &published().table3), (2, &published().table4)] {
        let _ = writeln!(
            w,
            "Load Case {}\n\n| distribution | very poor | poor | average | good | very good |\n|---|---|---|---|---|---|",
            if lc == 1 { "I" } else { "II" }
        );
        for (dist, row) in table {
            let Some(family) = Family::ALL.into_iter().find(|f| f.name() == dist) else { continue };
            let cells: Vec<String> = CLASS_COLUMNS
                .iter()
                .map(|&c| {
                    let key = Key::new(Statistic::Chi2, &main).load_case(lc).class(c).family(family);
                    let ours = boot.get(&key).map(|(v, lo, hi)| with_interval(v, lo, hi));
                    format!(
                        "{:.2} / {}{}",
                        row[c.name()],
                        ours.unwrap_or_else(|| "-".into()),
                        verdict_of(cs, &CheckId::Chi2 { family, load_case: lc, class: c })
                    )
                })
                .collect();
            let _ = writeln!(w, "| {dist} | {} |", cells.join(" | "));
        }
        let _ = writeln!(w);
    }
    let _ = writeln!(w, "Large values come from single impact factors far in a fitted tail (e.g. negative IMs, where R_d < R_s, against the Extreme-I left tail): the paper's method (10 equal-width intervals, no merging of sparse ones) is followed as written.\n");
}

/// Section 6: Extreme-I for each bridge group.
fn section_6(w: &mut String, plan: &Plan, cs: &[Check]) {
    let _ = writeln!(w, "## Section 6: Extreme-I for each bridge group (the paper: every one passes)\n\n| bridges | load case | very poor | poor | average | good | very good |\n|---|---|---|---|---|---|---|");
    for (name, _) in groups(&plan.design, &spans(plan)) {
        for &lc in &plan.design.load_cases {
            let cells: Vec<String> = CLASS_COLUMNS
                .iter()
                .map(|&c| {
                    let id = CheckId::Chi2Group { bridges: name.clone(), load_case: lc as i64, class: c };
                    find(cs, &id).map_or("-".into(), |k| {
                        format!("{} ({}), {}", with_interval(k.ours, k.lo, k.hi), if k.ours < k.paper { "passes" } else { "fails" }, k.verdict.name())
                    })
                })
                .collect();
            let _ = writeln!(w, "| {name} | {lc} | {} |", cells.join(" | "));
        }
    }
}

/// Table 5: the proposed IM and its confidence level.
fn table_5(w: &mut String, plan: &Plan, cs: &[Check], conf: &Table, boot: &Bootstrapped) {
    let level = plan.statistics.bootstrap_level * 100.0;
    let _ = writeln!(w, "\n## Table 5: proposed IM (Eq. 11) and its confidence level, paper / ours [{level:.0} % interval]\n\n| bridges | very poor | poor | average | good | very good |\n|---|---|---|---|---|---|");
    for (group, _, pk, ck) in TABLE5_GROUPS {
        let cells: Vec<String> = CLASS_COLUMNS
            .iter()
            .map(|&c| {
                let ours = row_of(conf, &[(conf_columns::BRIDGES, group), (conf_columns::ROAD_CLASS, c.name())])
                    .and_then(|i| conf.f64s(conf_columns::CONFIDENCE).ok().map(|v| v[i]));
                let iv = boot
                    .get(&Key::new(Statistic::Confidence, group).class(c).family(Family::ExtremeI))
                    .map_or(String::new(), |(_, lo, hi)| format!(" [{:.1}, {:.1}]", lo * 100.0, hi * 100.0));
                format!(
                    "{:.2}: {:.1} % / {}{iv}{}",
                    published().table5[pk][c.name()],
                    published().table5[ck][c.name()] * 100.0,
                    ours.map_or("-".into(), |v| format!("{:.1} %", v * 100.0)),
                    verdict_of(cs, &CheckId::Confidence { group, class: c })
                )
            })
            .collect();
        let _ = writeln!(w, "| {group} | {} |", cells.join(" | "));
    }
}

/// Eq. (11) refitted to this model.
fn refit(w: &mut String, plan: &Plan, boot: &Bootstrapped) {
    let level = plan.statistics.bootstrap_level * 100.0;
    let main = label(&plan.design.main_bridges);
    let _ = writeln!(w, "\n## Eq. (11) refitted to this model [{level:.0} % interval]\n\nEq. (11)'s form, IM = R x (0.33 + s (16.76 - L)) below 16.76 m and R x 0.33 past it, with the class terms R and the span slope s fitted (`crates/stage-statistics/src/refit.rs`): for each bridge group and class the design value is the IM with a {:.1} % Extreme-I confidence (`confidence.refit_level`, the median of the paper's Table 5 levels; the CDF averaged over the load cases, as Table 5's), and the form is fitted to these by least squares on their logarithms.\n", plan.confidence.refit_level * 100.0);
    let slope = boot.get(&Key::new(Statistic::RefitSlope, &main)).map_or("-".into(), |(v, lo, hi)| with_interval(v, lo, hi));
    let _ = writeln!(w, "Span slope s: paper {} per m, refit {slope} per m.\n", ::codes::SPAN_SLOPE);
    let group_names: Vec<String> = groups(&plan.design, &spans(plan)).into_iter().map(|g| g.0).collect();
    let _ = writeln!(
        w,
        "| class | RSI, paper | R, refit | {} | {} |\n|---|---|---|{}",
        group_names.iter().map(|g| format!("design value, bridges {g}")).collect::<Vec<_>>().join(" | "),
        group_names.iter().map(|g| format!("confidence under the refit, bridges {g}")).collect::<Vec<_>>().join(" | "),
        "---|".repeat(2 * group_names.len())
    );
    for class in CLASS_COLUMNS.iter().rev().copied().filter(|k| plan.design.road_classes.contains(k)) {
        let Some(rsi) = plan.confidence.rsi.get(&class) else { continue };
        let key = |stat, b: &str| Key::new(stat, b).class(class);
        let iv = |stat, b: &str| boot.get(&key(stat, b)).map_or("-".into(), |(v, lo, hi)| with_interval(v, lo, hi));
        let pct = |b: &str| {
            boot.get(&key(Statistic::RefitConfidence, b))
                .map_or("-".into(), |(v, lo, hi)| format!("{:.1} % [{:.1}, {:.1}]", v * 100.0, lo * 100.0, hi * 100.0))
        };
        let _ = writeln!(
            w,
            "| {} | {rsi} | {} | {} | {} |",
            class.name().replace('_', " "),
            iv(Statistic::RefitRsi, &main),
            group_names.iter().map(|g| iv(Statistic::DesignValue, g)).collect::<Vec<_>>().join(" | "),
            group_names.iter().map(|g| pct(g)).collect::<Vec<_>>().join(" | ")
        );
    }
    let _ = writeln!(w, "\nThe paper's Eq. (11) against the refit: where the refit's R is below the paper's RSI, Eq. (11) is conservative for this model (Table 5 above: its confidence levels); a refit slope whose interval excludes 0.01 says the span term does not carry over. The confidence under the refit differs from the level where one slope cannot serve every class.");
}

/// The normalised case-mean curve against speed.
fn trends(w: &mut String, plan: &Plan, boot: &Bootstrapped) {
    let level = plan.statistics.bootstrap_level * 100.0;
    let main = label(&plan.design.main_bridges);
    let _ = writeln!(w, "\n## Trends: the normalised case-mean curve against speed [{level:.0} % interval]\n\nEach case mean (20 replicates) over its (bridge, load case, class) mean over the speeds, averaged over the main bridges and load cases; 1 everywhere if speed had no effect. The paper: \"jump up and down\", no clear trend (p. 27). The trend checks below read each statement of the paper as a region of its statistic (`crates/stage-statistics/src/trends.rs`).\n");
    let mut speeds = plan.design.speeds_kmh.clone();
    speeds.sort_by(f64::total_cmp);
    let trend_classes: Vec<Option<RoadClass>> = std::iter::once(None).chain(CLASS_COLUMNS.iter().rev().map(|c| Some(*c))).collect();
    let _ = writeln!(
        w,
        "| speed (km/h) | {} |\n|---|{}",
        trend_classes.iter().map(|c| c.map_or_else(|| "every class".to_string(), |c| c.name().replace('_', " "))).collect::<Vec<_>>().join(" | "),
        "---|".repeat(trend_classes.len())
    );
    for sp in &speeds {
        let cells: Vec<String> = trend_classes
            .iter()
            .map(|c| {
                boot.get(&Key::new(Statistic::SpeedCurve, &main).speed(*sp).classes(*c)).map_or("-".into(), |(v, lo, hi)| with_interval(v, lo, hi))
            })
            .collect();
        let _ = writeln!(w, "| {sp} | {} |", cells.join(" | "));
    }
}

/// Every check, by kind.
fn check_tables(w: &mut String, cs: &[Check]) {
    for (kind, title, what) in [
        (
            Kind::Reproduction,
            "Reproduction checks",
            "values that come out of the simulation; distance as a ratio, percentage points or a count; the interval is the bootstrap's",
        ),
        (Kind::Formula, "Formula checks", "the paper's equations transcribed: these must hold"),
        (Kind::Calibration, "Calibration", "what the model is tuned to: shown, never counted as agreement"),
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
                c.verdict.name(),
                at.join(", ")
            );
        }
    }
}

/// What was fitted, and the sensitivity study.
fn fitted(w: &mut String) {
    let _ = writeln!(w, "\n## What was fitted\n\nChoices made because they reproduce the paper, not because the paper states them:\n\n- `road.convention = \"omega-table\"`: the paper's road classes are read with the PSD levels of its own table (phi(n0) 1, 4, 16, 64, 256 x 1e-6 m^3 for very good ... very poor). The other reading, ISO 8608's class midpoints (`configs/iso8608.toml`, PSD about 6.3 x larger), gives impact factors about 2.5 x larger and does not reproduce Tables 5 and 6 (`repro diff pipeline.toml configs/iso8608.toml`; README). This choice was kept *because* it matches Tables 5 and 6, so their agreement is partly fitted.\n- `calibrate_f1_hz`: the girder stiffness of bridges 1-5 is scaled so f1 equals Table 1 (the calibration checks above); bridges 6 and 7 take bridge 2's scale.\n- `statistics.min_expected = 0` and `interval_scheme = \"equal-width\"`: the paper's method as written; merging sparse intervals (`configs/merged-intervals.toml`) raises the Extreme-I passes.\n\nHow much every such choice moves the paper's conclusions: `repro sweep configs/sensitivity.toml` (below).\n");
    let _ = writeln!(w, "## Sensitivity\n\nWhich of the paper's conclusions survive every variant of the values it leaves out, and which depend on a choice: [`SENSITIVITY.md`](SENSITIVITY.md), with `results/sensitivity.parquet` and [`figures/sensitivity.png`](../figures/sensitivity.png). They are written by `repro sweep configs/sensitivity.toml` (one-at-a-time variants on one cache), not by this stage: this report holds only what `repro run all` computes, so a rerun never changes it.\n");
}

/// The choices this run used.
fn choices(w: &mut String, plan: &Plan) {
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
}

/// The figures of the run.
fn figures(w: &mut String) {
    let _ = writeln!(w, "\n## Figures\n");
    for (f, what) in FIGURES {
        let _ = writeln!(w, "- [{f}](../figures/{f}): {what}");
    }
}
