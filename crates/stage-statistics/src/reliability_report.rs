//! The report's section on the reliability index and the load rating (stage `reliability`'s
//! tables, written into REPORT.md by the report stage).

use std::fmt::Write as _;

use ::engine::{StageError, Table};
use ::plan::Plan;
use ::road::RoadClass;

use crate::reliability::columns as rel;

/// The rows of `t` with these key values.
fn rows<'a>(t: &'a Table, lc: i64, kind: &'a str, share: &'a str, class: &'a str) -> Result<Vec<usize>, StageError> {
    let (l, k, s, c) = (
        t.i64s(rel::LOAD_CASE)?,
        t.strs(if t.column(rel::DESIGN_IM).is_ok() { rel::DESIGN_IM } else { rel::RATING_IM })?,
        t.strs(rel::SHARE)?,
        t.strs(rel::ROAD_CLASS)?,
    );
    Ok((0..t.height()).filter(|&i| l[i] == lc && k[i] == kind && s[i] == share && c[i] == class).collect())
}

fn range(v: &[f64]) -> (f64, f64) {
    v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, x| (a.0.min(*x), a.1.max(*x)))
}

const KINDS: [(&str, &str); 3] = [("aashto-lrfd", "AASHTO LRFD 0.33"), ("aashto-standard", "Eq. (10)"), ("proposed", "Eq. (11)")];

/// Which rows break "beta grows with the design IM" (per bridge, load case, class and share).
pub fn monotone_breaks(rel: &Table) -> Result<(usize, usize), StageError> {
    let (b, l, c, s, im, beta) = (
        rel.i64s(rel::BRIDGE)?,
        rel.i64s(rel::LOAD_CASE)?,
        rel.strs(rel::ROAD_CLASS)?,
        rel.strs(rel::SHARE)?,
        rel.f64s(rel::IM_DESIGN)?,
        rel.f64s(rel::BETA_MC)?,
    );
    let mut groups: std::collections::BTreeMap<(i64, i64, &str, &str), Vec<(f64, f64)>> = Default::default();
    for i in 0..rel.height() {
        groups.entry((b[i], l[i], c[i].as_str(), s[i].as_str())).or_default().push((im[i], beta[i]));
    }
    let mut breaks = 0;
    for v in groups.values_mut() {
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        // Equal IMs (e.g. Eq. (11) = 0.33 on good roads past 16.76 m) may differ by sampling only.
        breaks += v.windows(2).filter(|w| w[1].0 > w[0].0 + 1e-12 && w[1].1 < w[0].1).count();
    }
    Ok((breaks, groups.len()))
}

pub fn section(plan: &Plan, rel: &Table, rating: &Table) -> Result<String, StageError> {
    let mut s = String::new();
    let w = &mut s;
    let r = &plan.reliability;
    let classes: Vec<RoadClass> = plan.design.road_classes.iter().copied().filter(|c| *c != RoadClass::Smooth).collect();
    let (beta, lo, hi, fb, sb) =
        (rel.f64s(rel::BETA_MC)?, rel.f64s(rel::BETA_MC_LO)?, rel.f64s(rel::BETA_MC_HI)?, rel.f64s(rel::BETA_FORM)?, rel.f64s(rel::BETA_SORM)?);
    let (fin, sin, err) = (rel.bools(rel::FORM_WITHIN_MC)?, rel.bools(rel::SORM_WITHIN_MC)?, rel.strs(rel::FORM_ERROR)?);
    let n = rel.height();
    let _ = writeln!(w, "\n## The paper's future work: the reliability index of the proposed IM, and the load rating\n");
    let _ = writeln!(w, "Stage `reliability` (`results/reliability.parquet`, every variable of every row in `results/reliability_inputs.parquet`, the rating in `results/rating.parquet`, [figure](../figures/reliability.png)). For each main bridge, load case, class and design IM, the governing girder's flexure at mid-span is designed to exactly meet AASHTO LRFD Strength I, phi Rn = 1.25 DC + 1.50 DW + 1.75 (LL + IM_design) (phi = {}), with LL the HL-93 load shared out by the finite-element influence fields (or by AASHTO's distribution factors, rows `share = aashto`); then g = R - DC1 - DC2 - DW - LL (1 + IM), with IM this study's Extreme-I fit of the load case and class (Table 5's grouping) and the other variables the LRFD calibration's (docs/PARAMETERS.md). Beta below is the importance-sampling Monte Carlo estimate ({} evaluations per row around the FORM design point, in antithetic pairs, integrating exactly over whichever of R and IM weighs more at the design point; its {:.0} % interval in the table), the reference FORM is checked against.\n", r.resistance_factor, r.monte_carlo_samples, r.monte_carlo_level * 100.0);
    for &lc in &plan.design.load_cases {
        let _ = writeln!(
            w,
            "**Load Case {}**, beta over the main bridges (min - max), finite-element share; target {}:\n",
            if lc == 1 { "I" } else { "II" },
            r.target_beta
        );
        let _ = writeln!(
            w,
            "| designed with | {} | spread over the classes |",
            classes.iter().map(|c| c.name().replace('_', " ")).collect::<Vec<_>>().join(" | ")
        );
        let _ = writeln!(w, "|---|{}---|", "---|".repeat(classes.len()));
        for (kind, label) in KINDS {
            let mut cells = Vec::new();
            let mut means = Vec::new();
            for c in &classes {
                let v: Vec<f64> = rows(rel, lc as i64, kind, "finite-element", c.name())?.iter().map(|&i| beta[i]).collect();
                let (a, b) = range(&v);
                means.push(v.iter().sum::<f64>() / v.len() as f64);
                cells.push(format!("{a:.2} - {b:.2}"));
            }
            let (m0, m1) = range(&means);
            let _ = writeln!(w, "| {label} | {} | {:.2} |", cells.join(" | "), m1 - m0);
        }
        let _ = writeln!(w);
    }
    // The headline, measured.
    let spread = |kind: &str| -> Result<f64, StageError> {
        let mut worst: f64 = 0.0;
        for &lc in &plan.design.load_cases {
            let means: Vec<f64> = classes
                .iter()
                .map(|c| rows(rel, lc as i64, kind, "finite-element", c.name()).map(|v| v.iter().map(|&i| beta[i]).sum::<f64>() / v.len() as f64))
                .collect::<Result<_, _>>()?;
            let (a, b) = range(&means);
            worst = worst.max(b - a);
        }
        Ok(worst)
    };
    let (sl, ss, sp) = (spread("aashto-lrfd")?, spread("aashto-standard")?, spread("proposed")?);
    let _ = writeln!(w, "**Headline (measured).** The spread of the bridges' mean beta over the road classes, worst load case: {sl:.2} with AASHTO LRFD's 0.33, {ss:.2} with Eq. (10), {sp:.2} with the proposed Eq. (11). {}\n",
        if sp < sl / 2.0 { "The proposed IM keeps beta far more uniform across road classes than the code values, under which beta falls on poor and very poor roads; it is not uniform: it still falls from the good to the very poor roads, where the IM's own scatter (its Extreme-I tail) grows faster than Eq. (11)'s mean term." } else { "The proposed IM does not make beta markedly more uniform than the code values here." });
    // FORM against Monte Carlo.
    let d_form: Vec<f64> = (0..n).filter(|&i| fb[i].is_finite()).map(|i| fb[i] - beta[i]).collect();
    let d_sorm: Vec<f64> = (0..n).filter(|&i| sb[i].is_finite()).map(|i| sb[i] - beta[i]).collect();
    let half: Vec<f64> = (0..n).map(|i| (hi[i] - lo[i]) / 2.0).collect();
    let (df0, df1) = range(&d_form);
    let (ds0, ds1) = range(&d_sorm);
    let (h0, h1) = range(&half);
    let failed = (0..n).filter(|&i| !err[i].is_empty()).count();
    let _ = writeln!(w, "**FORM against Monte Carlo, every row ({n}).** FORM's beta lies inside the Monte Carlo interval on {} of them; FORM - MC ranges over [{df0:.3}, {df1:.3}] while the interval's half-width is {h0:.4} - {h1:.4}. FORM is not exact here, and the Monte Carlo interval is narrow enough to show it: the limit state curves (principal curvatures at the design point down to {:.3}, from the product LL (1 + IM) with the Gumbel tail of IM), so the failure domain is larger than FORM's half-space and FORM overstates beta. SORM (Breitung with Hohenbichler-Rackwitz's correction) closes most of the gap: SORM - MC over [{ds0:.3}, {ds1:.3}], inside the interval on {} of them. {}\n",
        fin.iter().filter(|x| **x).count(), rel.f64s(rel::CURVATURE_MIN)?.iter().copied().fold(f64::INFINITY, f64::min), sin.iter().filter(|x| **x).count(),
        if failed == 0 { "FORM converged on every row.".to_string() } else { format!("FORM did not converge on {failed} rows (their `form_error`; no FORM beta is printed for them).") });
    let (breaks, groups) = monotone_breaks(rel)?;
    let _ = writeln!(
        w,
        "**Beta grows with the design IM**: checked in every (bridge, load case, class, share) group ({groups} groups): {}.\n",
        if breaks == 0 { "no exception".to_string() } else { format!("{breaks} exceptions") }
    );
    // Load rating.
    let (inv, op) = (rating.f64s(rel::RF_INVENTORY)?, rating.f64s(rel::RF_OPERATING)?);
    let _ = writeln!(w, "**Load rating (LRFR, HL-93), finite-element share.** The capacity of each governing girder is the one designed with `rating.designed_with = {}` (no bridge of this run gives `moment_capacity_knm`); inventory rating factor over the main bridges (min - max), operating in brackets:\n", plan.rating.designed_with.name());
    let _ = writeln!(w, "| load case | rated with | {} |", classes.iter().map(|c| c.name().replace('_', " ")).collect::<Vec<_>>().join(" | "));
    let _ = writeln!(w, "|---|---|{}", "---|".repeat(classes.len()));
    for &lc in &plan.design.load_cases {
        for (kind, label) in KINDS {
            let mut cells = Vec::new();
            for c in &classes {
                let ix = rows(rating, lc as i64, kind, "finite-element", c.name())?;
                let (a, b) = range(&ix.iter().map(|&i| inv[i]).collect::<Vec<_>>());
                let (oa, ob) = range(&ix.iter().map(|&i| op[i]).collect::<Vec<_>>());
                cells.push(format!("{a:.2} - {b:.2} ({oa:.2} - {ob:.2})"));
            }
            let _ = writeln!(w, "| {} | {label} | {} |", if lc == 1 { "I" } else { "II" }, cells.join(" | "));
        }
    }
    // The two shares side by side.
    let (sh, df, b, l) = (rel.strs(rel::SHARE)?, rel.f64s(rel::DISTRIBUTION_FACTOR)?, rel.i64s(rel::BRIDGE)?, rel.i64s(rel::LOAD_CASE)?);
    let mut pairs = Vec::new();
    for &id in &plan.design.main_bridges {
        for &lc in &plan.design.load_cases {
            let get = |name: &str| (0..n).find(|&i| b[i] == id as i64 && l[i] == lc as i64 && sh[i] == name).map(|i| df[i]);
            if let (Some(fe), Some(aa)) = (get("finite-element"), get("aashto")) {
                pairs.push(format!("bridge {id} LC {}: {fe:.3} / {aa:.3}", if lc == 1 { "I" } else { "II" }));
            }
        }
    }
    let _ = writeln!(w, "\nThe governing girder's distribution factor (lanes, multiple presence included), finite element / AASHTO: {}. AASHTO's lever rule for the edge girder under one lane is the larger by far; the reliability and rating rows of `share = aashto` show what it does to beta and RF. `repro rate --bridge ID --class NAME` (or `--profile FILE.csv`) rates one bridge on one road.\n", pairs.join("; "));
    Ok(s)
}
