//! The checks of the run against the paper, one function per table or section of the paper;
//! each check's verdict by the rules of `check`.

use ::codes::proposed;
use ::engine::{StageError, Table};
use ::plan::Plan;
use ::stats::Family;

use super::inputs::Inputs;
use crate::bootstrap::Bootstrapped;
use crate::check::{on_bound, on_value, on_verdicts, Basis, Check, CheckId, Kind, Verdict};
use crate::confidence::columns as conf_columns;
use crate::distribution::{columns as chi_columns, label};
use crate::impact::columns as im_columns;
use crate::paper::{published, CLASS_COLUMNS};
use crate::sample::{Bias, Key, Statistic};
use crate::trends::{self, SpeedTest};

/// Every check of the run against the paper, in the order of `verification.parquet`.
pub fn checks(plan: &Plan, t: &Inputs, boot: &Bootstrapped, speed_tests: &[SpeedTest]) -> Result<Vec<Check>, StageError> {
    let mut out = formulas(plan);
    out.extend(calibration(&t.f1)?);
    out.extend(governing_girders(&t.stat)?);
    out.extend(tables_3_4(plan, &t.chi, boot)?);
    out.extend(table_5(&t.conf, boot)?);
    out.extend(table_6(&t.exc, boot)?);
    out.extend(section_6(&t.fits, boot)?);
    out.extend(statements(plan, boot));
    out.extend(trends::checks(plan, boot, speed_tests));
    Ok(out)
}

/// A check before its verdict.
struct Row {
    id: CheckId,
    name: String,
    source: &'static str,
    paper: f64,
    ours: f64,
    interval: (f64, f64),
    distance: (f64, &'static str),
    rule: String,
}

impl Row {
    fn judged(self, kind: Kind, (verdict, basis): (Verdict, Basis), biased: Option<Bias>) -> Check {
        Check {
            id: self.id,
            name: self.name,
            source: self.source.into(),
            kind,
            paper: self.paper,
            ours: self.ours,
            lo: self.interval.0,
            hi: self.interval.1,
            distance: self.distance.0,
            unit: self.distance.1,
            rule: self.rule,
            verdict,
            basis,
            required: false,
            biased,
        }
    }
}

fn point(v: f64) -> (f64, f64) {
    (v, v)
}

fn formula(ok: bool) -> (Verdict, Basis) {
    (if ok { Verdict::Pass } else { Verdict::Fail }, Basis::None)
}

fn pp(ours: f64, paper: f64) -> (f64, &'static str) {
    ((ours - paper) * 100.0, "percentage points")
}

fn ratio(ours: f64, paper: f64) -> (f64, &'static str) {
    (ours / paper, "ratio")
}

/// The row of `t` whose columns hold these values, if any.
pub(super) fn row_of(t: &Table, keys: &[(&str, &str)]) -> Option<usize> {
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

/// The bootstrap's estimate and interval of `key` (NaN where it has none).
fn boot_of(boot: &Bootstrapped, key: &Key) -> (f64, f64, f64) {
    boot.get(key).unwrap_or((f64::NAN, f64::NAN, f64::NAN))
}

/// Table 5's two groups, with their span and their keys in `data/paper.toml`.
pub const TABLE5_GROUPS: [(&str, f64, &str, &str); 2] = [("1", 9.14, "proposed_1", "confidence_1"), ("2-5", 16.76, "proposed_2_5", "confidence_2_5")];

/// Formula: Eq. (11) reproduces Table 5's proposed values; the chi-square threshold.
fn formulas(plan: &Plan) -> Vec<Check> {
    let p = published();
    let mut out = Vec::new();
    for (group, span, key, _) in TABLE5_GROUPS {
        for c in CLASS_COLUMNS {
            let rsi = plan.confidence.rsi.get(&c).copied().unwrap_or(f64::NAN);
            let ours = proposed(span, rsi);
            let paper = p.table5[key][c.name()];
            let row = Row {
                id: CheckId::Eq11 { group, class: c },
                name: format!("Eq. 11 proposed IM, bridges {group}, {}", c.name()),
                source: "Table 5, p. 29",
                paper,
                ours,
                interval: point(ours),
                distance: (ours - paper, "difference"),
                rule: "equal to 2 decimals".into(),
            };
            out.push(row.judged(Kind::Formula, formula(((ours * 100.0).round() / 100.0 - paper).abs() < 1e-9), None));
        }
    }
    // The nominal threshold: the configured intervals, before any merging.
    let thr = ::stats::chisq::threshold(plan.statistics.level, plan.statistics.intervals.saturating_sub(3).max(1));
    let row = Row {
        id: CheckId::Threshold,
        name: "chi-square threshold".into(),
        source: "Section 5.1, p. 25",
        paper: p.threshold.chi2,
        ours: thr,
        interval: point(thr),
        distance: (thr - p.threshold.chi2, "difference"),
        rule: "equal to 2 decimals".into(),
    };
    out.push(row.judged(Kind::Formula, formula(((thr * 100.0).round() / 100.0 - p.threshold.chi2).abs() < 1e-9), None));
    out
}

/// The modes stage's `f1` table's columns.
pub mod f1_columns {
    pub const BRIDGE: &str = "bridge";
    pub const F1_MODEL_HZ: &str = "f1_model_hz";
    pub const STIFFNESS_SCALE: &str = "stiffness_scale";
    pub const F1_CALIBRATED_HZ: &str = "f1_calibrated_hz";
}

/// Calibration (Table 1): shown, never counted.
fn calibration(f1: &Table) -> Result<Vec<Check>, StageError> {
    let p = published();
    let (fb, fcal, fmod) = (f1.i64s(f1_columns::BRIDGE)?, f1.f64s(f1_columns::F1_CALIBRATED_HZ)?, f1.f64s(f1_columns::F1_MODEL_HZ)?);
    let mut out = Vec::new();
    for (i, &b) in fb.iter().enumerate() {
        if let Some(&paper) = p.table1.f1_hz.get(&b.to_string()) {
            for (id, name, ours, rule) in [
                (
                    CheckId::F1Calibrated { bridge: b },
                    format!("f1 of bridge {b} after calibration"),
                    fcal[i],
                    "equal by construction (the calibration's target)",
                ),
                (CheckId::F1Model { bridge: b }, format!("f1 of bridge {b}, uncalibrated model"), fmod[i], "the gap the calibration closes"),
            ] {
                let row = Row {
                    id,
                    name,
                    source: "Table 1, p. 22",
                    paper,
                    ours,
                    interval: point(ours),
                    distance: (ours / paper, "ratio"),
                    rule: rule.into(),
                };
                out.push(row.judged(Kind::Calibration, (Verdict::Shown, Basis::None), None));
            }
        }
    }
    Ok(out)
}

/// Reproduction: the governing girders (static: no replicate scatter).
fn governing_girders(stat: &Table) -> Result<Vec<Check>, StageError> {
    use im_columns::*;
    let (sb, sl, sg, sgov, sp) = (stat.i64s(BRIDGE)?, stat.i64s(LOAD_CASE)?, stat.i64s(GIRDER)?, stat.bools(GOVERNING)?, stat.i64s(PAPER_GIRDER)?);
    let mut out = Vec::new();
    for i in (0..stat.height()).filter(|&i| sgov[i] && sp[i] > 0) {
        let g = sg[i] as f64;
        let row = Row {
            id: CheckId::Governing { bridge: sb[i], load_case: sl[i] },
            name: format!("governing girder, bridge {}, load case {}", sb[i], sl[i]),
            source: "Section 5.1-5.2, Figs. 6 and 9",
            paper: sp[i] as f64,
            ours: g,
            interval: point(g),
            distance: (g - sp[i] as f64, "girders"),
            rule: "the same girder (static: no interval)".into(),
        };
        out.push(row.judged(Kind::Reproduction, (if g == sp[i] as f64 { Verdict::Agrees } else { Verdict::Differs }, Basis::Girder), None));
    }
    Ok(out)
}

/// Reproduction: Tables 3 and 4, the chi-square statistics.
fn tables_3_4(plan: &Plan, chi: &Table, boot: &Bootstrapped) -> Result<Vec<Check>, StageError> {
    let p = published();
    let main = label(&plan.design.main_bridges);
    let mut out = Vec::new();
    for (lc, table, src) in [(1u8, &p.table3, "Table 3, p. 25"), (2, &p.table4, "Table 4, p. 26")] {
        for (dist, row) in table {
            let Some(family) = Family::ALL.into_iter().find(|f| f.name() == dist) else {
                return Err(StageError::failed(format!("data/paper.toml: unknown distribution {dist:?}")));
            };
            for c in CLASS_COLUMNS {
                let at = [
                    (chi_columns::LOAD_CASE, lc.to_string()),
                    (chi_columns::DISTRIBUTION, dist.clone()),
                    (chi_columns::ROAD_CLASS, c.name().to_string()),
                ];
                let Some(i) = row_of(chi, &at.iter().map(|(k, v)| (*k, v.as_str())).collect::<Vec<_>>()) else { continue };
                let ours = chi.f64s(chi_columns::CHI2)?[i];
                let own = chi.f64s(chi_columns::THRESHOLD)?[i];
                let paper = row[c.name()];
                let name = format!("chi-square, {dist}, load case {lc}, {}", c.name());
                let key = Key::new(Statistic::Chi2, &main).load_case(lc).class(c).family(family);
                let (est, lo, hi) = boot_of(boot, &key);
                same(&name, ours, est)?;
                // Ours passes against our own threshold (merging intervals lowers it), the
                // paper's against its 18.48.
                let verdict = on_verdicts(paper, paper < p.threshold.chi2, ours, lo, hi, |v| v < own);
                let row = Row {
                    id: CheckId::Chi2 { family, load_case: lc, class: c },
                    name,
                    source: src,
                    paper,
                    ours,
                    interval: (lo, hi),
                    distance: (ours / paper, "ratio"),
                    rule: format!("paper inside our interval and the same pass/fail (ours against {own:.2}); interval across {own:.2}: inconclusive"),
                };
                out.push(row.judged(Kind::Reproduction, verdict, boot.biased_at(&key)));
            }
        }
    }
    Ok(out)
}

/// Reproduction: Table 5's confidence levels. The paper's verdict: 94 % or more.
fn table_5(conf: &Table, boot: &Bootstrapped) -> Result<Vec<Check>, StageError> {
    let p = published();
    let mut out = Vec::new();
    for (group, _, _, key) in TABLE5_GROUPS {
        for c in CLASS_COLUMNS {
            let Some(i) = row_of(conf, &[(conf_columns::BRIDGES, group), (conf_columns::ROAD_CLASS, c.name())]) else { continue };
            let ours = conf.f64s(conf_columns::CONFIDENCE)?[i];
            let paper = p.table5[key][c.name()];
            let name = format!("confidence of the proposed IM, bridges {group}, {}", c.name());
            let k = Key::new(Statistic::Confidence, group).class(c).family(Family::ExtremeI);
            let (est, lo, hi) = boot_of(boot, &k);
            same(&name, ours, est)?;
            let row = Row {
                id: CheckId::Confidence { group, class: c },
                name,
                source: "Table 5, p. 29",
                paper,
                ours,
                interval: (lo, hi),
                distance: pp(ours, paper),
                rule: "paper inside our interval and both at least 94 % or both below; interval across 94 %: inconclusive".into(),
            };
            out.push(row.judged(Kind::Reproduction, on_value(paper, ours, lo, hi, |v| v >= 0.94), boot.biased_at(&k)));
        }
    }
    Ok(out)
}

/// Reproduction: Table 6's exceedances, Load Case I (the paper's case, docs/PARAMETERS.md).
fn table_6(exc: &Table, boot: &Bootstrapped) -> Result<Vec<Check>, StageError> {
    use conf_columns::*;
    let p = published();
    let mut out = Vec::new();
    for (b, row) in [(6u32, &p.table6.bridge_6), (7, &p.table6.bridge_7)] {
        for c in CLASS_COLUMNS {
            let Some(i) = row_of(exc, &[(BRIDGE, &b.to_string()), (LOAD_CASE, "1"), (ROAD_CLASS, c.name())]) else { continue };
            let ours = exc.i64s(EXCEED)?[i] as f64;
            let n = exc.i64s(TOTAL)?[i] as f64;
            let paper = row[c.name()] as f64;
            let name = format!("exceedances of the proposed IM, bridge {b}, {} (of {n})", c.name());
            let k = Key::new(Statistic::Exceedances, &b.to_string()).load_case(1).class(c);
            let (est, lo, hi) = boot_of(boot, &k);
            same(&name, ours, est)?;
            let r = Row {
                id: CheckId::Exceedances { bridge: b, class: c },
                name,
                source: "Table 6, p. 30",
                paper,
                ours,
                interval: (lo, hi),
                distance: (ours - paper, "count"),
                rule: "paper inside our interval and both at most 1 or both above; interval across 1: inconclusive".into(),
            };
            out.push(r.judged(Kind::Reproduction, on_value(paper, ours, lo, hi, |v| v <= 1.0), boot.biased_at(&k)));
        }
    }
    Ok(out)
}

/// Reproduction: the group tests of Section 6 (Extreme-I, Bridge 1 alone, Bridges 2-5 pooled).
fn section_6(fits: &Table, boot: &Bootstrapped) -> Result<Vec<Check>, StageError> {
    use chi_columns::*;
    let (gb, gl, gc, gchi, gthr) = (fits.strs(BRIDGES)?, fits.i64s(LOAD_CASE)?, fits.strs(ROAD_CLASS)?, fits.f64s(CHI2)?, fits.f64s(THRESHOLD)?);
    let mut out = Vec::new();
    for i in 0..fits.height() {
        let class = ::road::RoadClass::from_name(&gc[i]).ok_or_else(|| StageError::failed(format!("gumbel_fits: unknown class {:?}", gc[i])))?;
        let name = format!("chi-square, {}, bridges {}, load case {}, {}", Family::ExtremeI.name(), gb[i], gl[i], gc[i]);
        let k = Key::new(Statistic::Chi2Group, &gb[i]).load_case(gl[i] as u8).class(class).family(Family::ExtremeI);
        let (est, lo, hi) = boot_of(boot, &k);
        same(&name, gchi[i], est)?;
        let row = Row {
            id: CheckId::Chi2Group { bridges: gb[i].clone(), load_case: gl[i], class },
            name,
            source: "Section 6, p. 27 (passes, no value given)",
            paper: gthr[i],
            ours: gchi[i],
            interval: (lo, hi),
            distance: (gchi[i] / gthr[i], "ratio to the threshold"),
            rule: format!("the paper: passes; our whole interval below {:.2}: agrees, wholly above: differs, across: inconclusive", gthr[i]),
        };
        out.push(row.judged(Kind::Reproduction, on_bound(false, gthr[i], lo, hi), boot.biased_at(&k)));
    }
    Ok(out)
}

/// Reproduction: the statements of Sections 5 and 6 on the means (the trends are `trends`').
fn statements(plan: &Plan, boot: &Bootstrapped) -> Vec<Check> {
    let s = &published().statements;
    let main = label(&plan.design.main_bridges);
    let mut out = Vec::new();
    // "the average impact factor varying from greater than 1.0 when very poor to less than 0.15
    // when very good" (Load Case I): the per-case averages of Fig. 7 (20 replicates each).
    use ::road::RoadClass::{VeryGood, VeryPoor};
    for (class, above, bound) in [(VeryPoor, true, s.lc1_mean_very_poor_above), (VeryGood, false, s.lc1_mean_very_good_below)] {
        let k = Key::new(Statistic::LargestCaseMean, &main).load_case(1).class(class);
        if let Some((ours, lo, hi)) = boot.get(&k) {
            let side = if above { "above" } else { "below" };
            let row = Row {
                id: CheckId::LargestCaseMean { class },
                name: format!("largest case-mean IM, load case I, {}, {side}", class.name().replace('_', " ")),
                source: "Section 5.1, p. 24 (Fig. 7)",
                paper: bound,
                ours,
                interval: (lo, hi),
                distance: ratio(ours, bound),
                rule: format!("our interval {side} the paper's bound"),
            };
            out.push(row.judged(Kind::Reproduction, on_bound(above, bound, lo, hi), boot.biased_at(&k)));
        }
    }
    // Section 5: "the COV of the mean estimate ... was calculated to be less than 10%" (20 runs).
    let k = Key::new(Statistic::CovFraction, &main);
    if let Some((frac, lo, hi)) = boot.get(&k) {
        let row = Row {
            id: CheckId::CovFraction,
            name: "fraction of cases whose mean IM has a COV below 10 %".into(),
            source: "Section 5, p. 24",
            paper: 1.0,
            ours: frac,
            interval: (lo, hi),
            distance: pp(frac, 1.0),
            rule: "the paper: every case (1.0) inside our interval and at least 0.9; interval across 0.9: inconclusive".into(),
        };
        out.push(row.judged(Kind::Reproduction, on_value(1.0, frac, lo, hi, |v| v >= 0.9), boot.biased_at(&k)));
    }
    for (list, above) in [(&s.below_aashto, false), (&s.above_aashto, true)] {
        for c in list {
            let Some(class) = ::road::RoadClass::from_name(c) else { continue };
            let k = Key::new(Statistic::ClassMean, &main).class(class);
            if let Some((m, lo, hi)) = boot.get(&k) {
                let side = if above { "above" } else { "below" };
                let row = Row {
                    id: CheckId::ClassMean { class, above },
                    name: format!("mean IM (both load cases), {c}, {side} AASHTO LRFD"),
                    source: "Section 6, Fig. 12, p. 27",
                    paper: 0.33,
                    ours: m,
                    interval: (lo, hi),
                    distance: ratio(m, 0.33),
                    rule: format!("our interval {side} 0.33"),
                };
                out.push(row.judged(Kind::Reproduction, on_bound(above, 0.33, lo, hi), boot.biased_at(&k)));
            }
        }
    }
    out
}
