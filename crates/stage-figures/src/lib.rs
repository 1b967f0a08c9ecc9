//! Stage `figures`: the paper's figures (6-12) and the pictures that help a user trust a run,
//! as PNGs in `figures/`. Every figure is built from tables only (results and the modes
//! stage's deck fields), by the chart builders below, whose data is what the tests check.

use serde::Serialize;

use ::codes::{aashto_standard_capped, AASHTO_LRFD};
use ::engine::{Ctx, Handle, Output, Publish, Stage, StageError, Table};
use ::plan::{Design, FiguresPlan, Plan, ResponseKind, StatisticsPlan};
use ::plot::{self, Bars, Chart, Print, Series, COLORS};
use ::road::RoadClass;
use ::stats::{Dist, Family};
use ::study::columns as key;
use ::study::Spans;
use stage_statistics::bootstrap::columns as boot;

pub mod names;
pub mod styles;
use stage_statistics::catalogue;
use stage_statistics::distribution::columns as chi;
use stage_statistics::distribution::CHI_SQUARE;
use stage_statistics::impact::columns as im;
use stage_statistics::impact::{IMPACT_FACTORS, IM_MEANS, STATIC};
use stage_statistics::reliability::columns as rel;
use stage_statistics::reliability::RELIABILITY;
use stage_statistics::report::BOOTSTRAP;

/// What the figures read of the crossing stages (not linked: their tables, not their code;
/// the pipeline checks each is among its producer's outputs).
pub const MODES: Handle = Handle::new("modes", "modes");
pub const PROFILE_SAMPLE: Handle = Handle::new("profiles", "sample");
pub const HISTORY: Handle = Handle::new("coupled", "history");

/// Every table the figures read.
const READS: [Handle; 10] =
    [::study::MODES_DECK, MODES, PROFILE_SAMPLE, HISTORY, STATIC, IM_MEANS, IMPACT_FACTORS, CHI_SQUARE, RELIABILITY, BOOTSTRAP];

pub const ID: &str = "figures";

pub struct Figures;

fn class_label(c: &str) -> String {
    names::class(c)
}

/// What the figures stage reads.
#[derive(Debug, Clone, Serialize)]
pub struct Params {
    pub figures: FiguresPlan,
    pub design: Design,
    pub statistics: StatisticsPlan,
    pub history_case: String,
    pub spans: Spans,
    /// The response the IMs are taken from (absent from the key when it is the paper's, so the
    /// paper run's key is what it was).
    #[serde(skip_serializing_if = "ResponseKind::is_paper")]
    pub response: ResponseKind,
}

impl Params {
    pub fn of(plan: &Plan) -> Params {
        Params {
            figures: plan.figures.clone(),
            design: plan.design.clone(),
            statistics: plan.statistics.clone(),
            history_case: plan.coupled.history_case.clone(),
            spans: stage_statistics::sample::spans(plan),
            response: plan.response.kind,
        }
    }
}

fn rough(plan: &Params) -> Vec<RoadClass> {
    plan.design.road_classes.iter().copied().filter(|c| *c != RoadClass::Smooth).collect()
}

/// Figs. 6 and 9: the largest static mid-span deflection of each girder, one line per bridge
/// (or the response `[response] kind` names).
pub fn fig_static(stat: &Table, lc: u8, bridges: &[u32], kind: ResponseKind) -> Result<Chart, StageError> {
    let (what, unit) = match kind {
        ResponseKind::MidspanDeflection => ("mid-span deflection", "deflection (mm)"),
        ResponseKind::PeakDeflection => ("deflection along the middle third", "deflection (mm)"),
        ResponseKind::BottomStrain => ("bottom-fibre strain at mid-span", "strain (\u{d7} 10\u{207b}\u{b3})"),
    };
    let (b, l, g, rs) = (stat.i64s(key::BRIDGE)?, stat.i64s(key::LOAD_CASE)?, stat.i64s(key::GIRDER)?, stat.f64s(im::RS_M)?);
    let series = bridges
        .iter()
        .enumerate()
        .map(|(k, &id)| {
            let pts = (0..stat.height()).filter(|&i| b[i] == id as i64 && l[i] == lc as i64).map(|i| (g[i] as f64, rs[i] * 1e3)).collect();
            Series::line(&format!("Bridge {id}"), pts, COLORS[0]).styled(styles::nth(k))
        })
        .collect();
    let girders = (0..stat.height()).filter(|&i| bridges.contains(&(b[i] as u32))).map(|i| g[i]).max().unwrap_or(1);
    Ok(Chart {
        title: format!("maximum static {what}, {}", names::load_case(lc)),
        x_label: "girder".into(),
        y_label: unit.into(),
        series,
        x_range: Some((0.75, girders as f64 + 0.25)),
        x_ticks: Some((1..=girders).map(|k| k as f64).collect()),
        ..Default::default()
    })
}

/// Figs. 7 and 10: mean IM against speed, one panel per bridge, one line per class, with
/// AASHTO LRFD and Eq. (10).
pub fn fig_im_speed(plan: &Params, means: &Table, lc: u8) -> Result<Vec<Chart>, StageError> {
    let (b, l, s, c, m) =
        (means.i64s(key::BRIDGE)?, means.i64s(key::LOAD_CASE)?, means.f64s(key::SPEED_KMH)?, means.strs(key::ROAD_CLASS)?, means.f64s(im::MEAN)?);
    let speeds = &plan.design.speeds_kmh;
    let (s0, s1) = (speeds.iter().cloned().fold(f64::INFINITY, f64::min), speeds.iter().cloned().fold(0.0, f64::max));
    // One y scale for every panel of Figs. 7 and 10 (both load cases), so that spans and load
    // cases compare: from 0 (or the lowest mean) to the highest mean or code line.
    let shown = |i: usize| plan.design.main_bridges.contains(&(b[i] as u32)) && rough(plan).iter().any(|r| r.name() == c[i]);
    let codes = plan.design.main_bridges.iter().map(|&id| aashto_standard_capped(plan.spans.get(id))).chain([AASHTO_LRFD]);
    let (lo, hi) = (0..means.height())
        .filter(|&i| shown(i))
        .map(|i| m[i])
        .chain(codes)
        .filter(|v| v.is_finite())
        .fold((0.0f64, f64::NEG_INFINITY), |a, v| (a.0.min(v), a.1.max(v)));
    let y_range = if hi > lo { (lo - if lo < 0.0 { 0.05 * (hi - lo) } else { 0.0 }, hi + 0.05 * (hi - lo)) } else { (0.0, 1.0) };
    let mut charts: Vec<Chart> = plan
        .design
        .main_bridges
        .iter()
        .map(|&id| {
            let mut series: Vec<Series> = rough(plan)
                .iter()
                .map(|class| {
                    let pts = (0..means.height())
                        .filter(|&i| b[i] == id as i64 && l[i] == lc as i64 && c[i] == class.name())
                        .map(|i| (s[i], m[i]))
                        .collect();
                    Series::line(&class_label(class.name()), pts, COLORS[0]).styled(styles::class(class.name()))
                })
                .collect();
            let span = plan.spans.get(id);
            series.push(Series::line("AASHTO LRFD", vec![(s0, AASHTO_LRFD), (s1, AASHTO_LRFD)], COLORS[6]).styled(styles::LRFD));
            series.push(
                Series::line(
                    "AASHTO Eq. (10), capped at 0.30",
                    vec![(s0, aashto_standard_capped(span)), (s1, aashto_standard_capped(span))],
                    COLORS[7],
                )
                .styled(styles::EQ10),
            );
            Chart {
                title: format!("Bridge {id}, {span} m"),
                x_label: "speed (km/h)".into(),
                y_label: "mean impact factor".into(),
                series,
                x_range: Some((s0 - 0.04 * (s1 - s0), s1 + 0.04 * (s1 - s0))),
                y_range: Some(y_range),
                same_y: true,
                x_ticks: Some(speeds.clone()),
                ..Default::default()
            }
        })
        .collect();
    // One legend for the figure, in a panel of its own; the panels' series go unlabelled.
    if let Some(first) = charts.first() {
        let mut rows = vec![Series::heading(&format!("{}, mean of the replicates", names::load_case(lc)))];
        rows.extend(first.series.iter().cloned());
        let legend = Chart { title: "key".into(), series: rows, legend_only: true, ..Default::default() };
        for c in &mut charts {
            c.series.iter_mut().for_each(|s| s.label.clear());
        }
        charts.push(legend);
    }
    names::label_panels(&mut charts);
    Ok(charts)
}

/// Figs. 8 and 11: per class, the histogram (as a density) of the main bridges' impact factors
/// in the chi-square test's intervals, with the fitted Extreme-I density.
pub fn fig_histograms(plan: &Params, ims: &Table, chi: &Table, lc: u8) -> Result<Vec<Chart>, StageError> {
    let mut out = Vec::new();
    for class in rough(plan) {
        let x = stage_statistics::distribution::sample(ims, &plan.design.main_bridges, lc, class)?;
        if x.len() < 2 {
            continue;
        }
        let n = plan.statistics.intervals;
        let (lo, hi) = (x.iter().cloned().fold(f64::INFINITY, f64::min), x.iter().cloned().fold(f64::NEG_INFINITY, f64::max));
        let w = (hi - lo) / n as f64;
        let mut counts = vec![0usize; n];
        for v in &x {
            counts[(((v - lo) / w) as usize).min(n - 1)] += 1;
        }
        let bins = (0..n).map(|i| (lo + i as f64 * w, lo + (i + 1) as f64 * w, counts[i] as f64 / (x.len() as f64 * w))).collect();
        let (cl, cd, cc) = (chi.i64s(key::LOAD_CASE)?, chi.strs(chi::DISTRIBUTION)?, chi.strs(key::ROAD_CLASS)?);
        let row = (0..chi.height()).find(|&i| cl[i] == lc as i64 && cd[i] == "extreme-i" && cc[i] == class.name());
        let mut series = Vec::new();
        if let Some(i) = row {
            let d = Dist { family: Family::ExtremeI, a: chi.f64s(chi::PARAM1)?[i], b: chi.f64s(chi::PARAM2)?[i] };
            let (chi2, thr, pass) = (chi.f64s(chi::CHI2)?[i], chi.f64s(chi::THRESHOLD)?[i], chi.bools(chi::PASSES)?[i]);
            let pts = (0..=200).map(|k| lo - w + (hi - lo + 2.0 * w) * k as f64 / 200.0).map(|v| (v, d.pdf(v))).collect();
            let verdict = if pass { format!("< {thr:.2}, passes") } else { format!("\u{2265} {thr:.2}, fails") };
            // The panel's own legend: its fit's chi-square and verdict; the key is the figure's.
            series.push(Series::line(&format!("\u{3c7}\u{b2} = {chi2:.1} {verdict}"), pts, COLORS[1]).styled(FIT));
        }
        out.push(Chart {
            title: format!("{} ({} values)", class_label(class.name()), x.len()),
            x_label: "impact factor".into(),
            y_label: "probability density".into(),
            bars: vec![Bars { label: String::new(), bins, color: COLORS[0] }],
            series,
            ..Default::default()
        });
    }
    // One density scale for the figure's panels, so that the classes' spreads compare: to the
    // highest bar or fitted density.
    let top = out
        .iter()
        .flat_map(|c| c.bars.iter().flat_map(|b| b.bins.iter().map(|b| b.2)).chain(c.series.iter().flat_map(|s| s.points.iter().map(|p| p.1))))
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max);
    for c in &mut out {
        c.y_range = Some((0.0, if top > 0.0 { 1.05 * top } else { 1.0 }));
        c.same_y = true;
    }
    if !out.is_empty() {
        let key = vec![
            Series::heading(&format!("{}, the main bridges", names::load_case(lc))),
            Series::line("simulated impact factors (density)", vec![(f64::NAN, f64::NAN)], COLORS[0]).with_band(vec![(f64::NAN, f64::NAN)]),
            Series::line(
                if plan.statistics.fit == ::stats::FitMethod::Moments { "Extreme-I fit (moments)" } else { "Extreme-I fit (maximum likelihood)" },
                vec![],
                COLORS[1],
            )
            .styled(FIT),
        ];
        let mut key = key;
        key.extend(chi_square_method(&plan.statistics).iter().map(|l| Series::heading(l)));
        out.push(Chart { title: "key".into(), series: key, legend_only: true, ..Default::default() });
    }
    names::label_panels(&mut out);
    Ok(out)
}

/// The chi-square test as configured, in words for a key, in two lines: the intervals, then
/// their merging and the threshold's level.
fn chi_square_method(st: &StatisticsPlan) -> [String; 2] {
    let scheme = match st.interval_scheme {
        ::stats::Intervals::EqualWidth => "equal-width",
        ::stats::Intervals::EqualProbability => "equal-probability",
    };
    let merged = if st.min_expected > 0.0 { format!("merged below {} expected, ", st.min_expected) } else { String::new() };
    [format!("\u{3c7}\u{b2} test: {} {scheme} intervals", st.intervals), format!("{merged}{:.0} % threshold", st.level * 100.0)]
}

/// A mean IM of Fig. 12 with its bootstrap interval (`stage_statistics::bootstrap`, statistic `mean_im`):
/// of `bridges` (one bridge, or the main group's label), load case `lc` (0: both), at `speed`
/// (None: every speed), class `class` ("": every class).
fn mean_im(boot: &Table, bridges: &str, lc: u8, speed: Option<f64>, class: &str) -> Result<(f64, f64, f64), StageError> {
    let (st, b, l, v, c) =
        (boot.strs(boot::STATISTIC)?, boot.strs(boot::BRIDGES)?, boot.i64s(key::LOAD_CASE)?, boot.f64s(key::SPEED_KMH)?, boot.strs(key::ROAD_CLASS)?);
    let (e, lo, hi) = (boot.f64s(boot::ESTIMATE)?, boot.f64s(boot::LO)?, boot.f64s(boot::HI)?);
    (0..boot.height())
        .find(|&i| st[i] == "mean_im" && b[i] == bridges && l[i] == lc as i64 && c[i] == class && speed.map_or(v[i].is_nan(), |s| v[i] == s))
        .map(|i| (e[i], lo[i], hi[i]))
        .ok_or_else(|| {
            StageError::failed(format!("bootstrap.parquet has no mean_im of bridges {bridges}, load case {lc}, speed {speed:?}, class {class:?}"))
        })
}

/// The fitted density of Figs. 8 and 11.
const FIT: plot::Style = plot::Style { color: COLORS[1], marker: plot::Marker::None, dash: plot::Dash::Solid };

/// Fig. 12: the mean IM of the main bridges against span, speed and road class, pooled as the
/// paper draws it (a-c, per load case) and per class (d-e, both load cases), each with its
/// bootstrap interval (bands; error bars on the class axis); the figure's one legend in the
/// sixth panel.
pub fn fig_parameters(plan: &Params, boot: &Table) -> Result<Vec<Chart>, StageError> {
    let main = stage_statistics::distribution::label(&plan.design.main_bridges);
    let lcs = &plan.design.load_cases;
    let spans: Vec<(u32, f64)> = plan.design.main_bridges.iter().map(|&id| (id, plan.spans.get(id))).collect();
    let classes = rough(plan);
    let speeds = &plan.design.speeds_kmh;
    let lc_name = names::load_case;
    // A line with its band, from (x, (estimate, lo, hi)) points.
    let banded = |label: &str, pts: Vec<(f64, (f64, f64, f64))>, st: plot::Style| {
        Series::line(label, pts.iter().map(|p| (p.0, p.1 .0)).collect(), st.color)
            .styled(st)
            .with_band(pts.iter().map(|p| (p.1 .1, p.1 .2)).collect())
    };
    let against_span = |lc: u8, class: &str| -> Result<Vec<(f64, (f64, f64, f64))>, StageError> {
        spans.iter().map(|&(id, sp)| Ok((sp, mean_im(boot, &id.to_string(), lc, None, class)?))).collect()
    };
    let against_speed = |lc: u8, class: &str| -> Result<Vec<(f64, (f64, f64, f64))>, StageError> {
        speeds.iter().map(|&v| Ok((v, mean_im(boot, &main, lc, Some(v), class)?))).collect()
    };
    let (l0, l1) = (spans.iter().map(|s| s.1).fold(f64::INFINITY, f64::min), spans.iter().map(|s| s.1).fold(0.0, f64::max));
    let codes_on_span = || {
        vec![
            Series::line("AASHTO LRFD", vec![(l0, AASHTO_LRFD), (l1, AASHTO_LRFD)], COLORS[6]).styled(styles::LRFD),
            Series::line(
                "AASHTO Eq. (10), capped at 0.30",
                (0..=40).map(|k| l0 + (l1 - l0) * k as f64 / 40.0).map(|x| (x, aashto_standard_capped(x))).collect(),
                COLORS[7],
            )
            .styled(styles::EQ10),
        ]
    };
    let (s0, s1) = (speeds.iter().cloned().fold(f64::INFINITY, f64::min), speeds.iter().cloned().fold(0.0, f64::max));
    let lrfd_on_speed = || Series::line("AASHTO LRFD", vec![(s0, AASHTO_LRFD), (s1, AASHTO_LRFD)], COLORS[6]).styled(styles::LRFD);
    let mut a = Vec::new();
    let mut b = Vec::new();
    let mut c = Vec::new();
    for (k, &lc) in lcs.iter().enumerate() {
        let st = styles::load_case(lc);
        a.push(banded(&lc_name(lc), against_span(lc, "")?, st));
        b.push(banded(&lc_name(lc), against_speed(lc, "")?, st));
        let pts: Vec<(f64, (f64, f64, f64))> = classes
            .iter()
            .enumerate()
            .map(|(j, cl)| Ok((j as f64 + 0.08 * (k as f64 - 0.5), mean_im(boot, &main, lc, None, cl.name())?)))
            .collect::<Result<_, StageError>>()?;
        c.push(
            Series::points(&lc_name(lc), pts.iter().map(|p| (p.0, p.1 .0)).collect(), st.color)
                .styled(st)
                .with_band(pts.iter().map(|p| (p.1 .1, p.1 .2)).collect()),
        );
    }
    a.extend(codes_on_span());
    b.push(lrfd_on_speed());
    c.push(Series::line("AASHTO LRFD", vec![(-0.3, AASHTO_LRFD), (classes.len().max(1) as f64 - 0.7, AASHTO_LRFD)], COLORS[6]).styled(styles::LRFD));
    let mut d = Vec::new();
    let mut e = Vec::new();
    for cl in &classes {
        d.push(banded(&class_label(cl.name()), against_span(0, cl.name())?, styles::class(cl.name())));
        e.push(banded(&class_label(cl.name()), against_speed(0, cl.name())?, styles::class(cl.name())));
    }
    d.extend(codes_on_span());
    e.push(lrfd_on_speed());
    let level = plan.statistics.bootstrap_level * 100.0;
    let charts = vec![
        Chart {
            title: "mean IM against span".into(),
            x_label: "span (m)".into(),
            y_label: "mean impact factor".into(),
            series: a,
            ..Default::default()
        },
        Chart {
            title: "mean IM against speed".into(),
            x_label: "speed (km/h)".into(),
            y_label: "mean impact factor".into(),
            series: b,
            x_ticks: Some(speeds.clone()),
            ..Default::default()
        },
        Chart {
            title: "mean IM against road class".into(),
            x_label: "road surface condition".into(),
            y_label: "mean impact factor".into(),
            series: c,
            x_categories: Some(classes.iter().map(|c| class_label(c.name())).collect()),
            x_range: Some((-0.5, classes.len() as f64 - 0.5)),
            ..Default::default()
        },
        Chart {
            title: "per class, against span".into(),
            x_label: "span (m)".into(),
            y_label: "mean impact factor".into(),
            series: d,
            ..Default::default()
        },
        Chart {
            title: "per class, against speed".into(),
            x_label: "speed (km/h)".into(),
            y_label: "mean impact factor".into(),
            series: e,
            x_ticks: Some(speeds.clone()),
            ..Default::default()
        },
    ];
    // Which panels this design can draw: one span (a single bridge, a measured road's run) has
    // no panel against span, one class none against class. Groups: the load cases' panels, the
    // classes'.
    let keep = [spans.len() > 1, true, classes.len() > 1, spans.len() > 1, true];
    let mut groups: [Vec<Chart>; 2] = [Vec::new(), Vec::new()];
    for (k, c) in charts.into_iter().enumerate().filter(|(k, _)| keep[*k]) {
        groups[usize::from(k >= 3)].push(c);
    }
    // One legend for the figure, in three groups: the load cases' series, the classes', the
    // codes and the intervals of every panel.
    let mut keyed: Vec<Series> = Vec::new();
    let mut once = |from: &[&Chart], heading: &str, keep: &dyn Fn(&Series) -> bool| {
        keyed.push(Series::heading(heading));
        for s in from.iter().flat_map(|c| c.series.iter()).filter(|s| keep(s)) {
            if !keyed.iter().any(|k| k.label == s.label) {
                let mut k = s.clone();
                k.band.clear();
                keyed.push(k);
            }
        }
    };
    let is_code = |s: &Series| s.label.starts_with("AASHTO");
    once(&groups[0].iter().collect::<Vec<_>>(), "load cases, pooled over the classes", &|s| !is_code(s));
    once(&groups[1].iter().collect::<Vec<_>>(), "road classes, both load cases", &|s| !is_code(s));
    let mut charts: Vec<Chart> = groups.into_iter().flatten().collect();
    once(&charts.iter().collect::<Vec<_>>(), "every panel", &is_code);
    // A swatch, not a line: a series whose one interval is unset draws as the band's colour.
    keyed.push(
        Series::line(&format!("bands, bars: {level:.0} % bootstrap interval"), vec![(f64::NAN, f64::NAN)], COLORS[7])
            .with_band(vec![(f64::NAN, f64::NAN)]),
    );
    for c in &mut charts {
        c.series.iter_mut().for_each(|s| s.label.clear());
    }
    charts.push(Chart { title: "key".into(), series: keyed, legend_only: true, ..Default::default() });
    names::label_panels(&mut charts);
    Ok(charts)
}

/// The reliability index against road class, one panel per load case: for each design IM the
/// Monte Carlo beta of every main bridge (points) and their mean (line), the live load shared
/// by the finite-element fields; the LRFD target as a dashed line.
pub fn fig_reliability(plan: &Params, rel: &Table, target: f64) -> Result<Vec<Chart>, StageError> {
    let (l, c, k, sh, beta) =
        (rel.i64s(key::LOAD_CASE)?, rel.strs(key::ROAD_CLASS)?, rel.strs(rel::DESIGN_IM)?, rel.strs(rel::SHARE)?, rel.f64s(rel::BETA_MC)?);
    let classes = rough(plan);
    let names =
        [("aashto-lrfd", "designed with AASHTO LRFD 0.33"), ("aashto-standard", "designed with Eq. (10)"), ("proposed", "designed with Eq. (11)")];
    let last = (classes.len().max(1) - 1) as f64;
    let mut charts = Vec::new();
    for &lc in &plan.design.load_cases {
        let mut series = Vec::new();
        for (j, (kind, label)) in names.iter().enumerate() {
            let rows = |cl: &'static str| -> Vec<usize> {
                (0..rel.height()).filter(|&i| l[i] == lc as i64 && k[i] == *kind && sh[i] == "finite-element" && c[i] == cl).collect()
            };
            let mut pts = Vec::new();
            let mut means = Vec::new();
            for (x, cl) in classes.iter().enumerate() {
                let v: Vec<f64> = rows(cl.name()).iter().map(|&i| beta[i]).collect();
                // Bridges side by side within a class, so that their points do not overlap.
                for (n, &i) in rows(cl.name()).iter().enumerate() {
                    pts.push((x as f64 + (j as f64 - 1.0) * 0.18 + (n as f64 - 2.0) * 0.025, beta[i]));
                }
                if !v.is_empty() {
                    means.push((x as f64 + (j as f64 - 1.0) * 0.18, v.iter().sum::<f64>() / v.len() as f64));
                }
            }
            // The bridges' points in the design's own style: they are the line's data.
            series.push(Series::line(label, means, COLORS[0]).styled(styles::nth(j)));
            series.push(Series::points("", pts, COLORS[0]).styled(styles::nth(j)));
        }
        series
            .push(Series::line(&format!("target \u{3b2} = {target}"), vec![(-0.5, target), (last + 0.5, target)], COLORS[7]).styled(styles::TARGET));
        // Room above the data for the legend.
        let (lo, hi) = series
            .iter()
            .flat_map(|s| s.points.iter().map(|p| p.1))
            .filter(|v| v.is_finite())
            .fold((0.0f64, target), |a, v| (a.0.min(v), a.1.max(v)));
        charts.push(Chart {
            title: format!("{}: each bridge (points), mean (line)", names::load_case(lc)),
            x_label: "road surface condition".into(),
            y_label: "reliability index \u{3b2} (Monte Carlo)".into(),
            series,
            x_categories: Some(classes.iter().map(|c| class_label(c.name())).collect()),
            x_range: Some((-0.5, last + 0.5)),
            y_range: Some((lo.floor(), hi)),
            same_y: true,
            ..Default::default()
        });
    }
    // One scale for the load cases, from the lowest to the highest beta of either.
    let (lo, hi) = charts.iter().filter_map(|c| c.y_range).fold((f64::INFINITY, f64::NEG_INFINITY), |a, r| (a.0.min(r.0), a.1.max(r.1)));
    for c in &mut charts {
        c.y_range = Some((lo, hi + 0.05 * (hi - lo)));
    }
    // One legend for the figure, in the first panel: the others draw the same series.
    for c in charts.iter_mut().skip(1) {
        c.series.iter_mut().for_each(|s| s.label.clear());
    }
    names::label_panels(&mut charts);
    Ok(charts)
}

/// The first mode shapes of a bridge: the deck's vertical displacement as a colour map.
pub fn fig_modes(deck: &Table, modes: &Table, bridge: u32, shown: usize) -> Result<Vec<Chart>, StageError> {
    let (field, ix, iy, x, y, w) = (deck.i64s("field")?, deck.i64s("ix")?, deck.i64s("iy")?, deck.f64s("x_m")?, deck.f64s("y_m")?, deck.f64s("w")?);
    let (mb, mm, mf, mk) = (modes.i64s(key::BRIDGE)?, modes.i64s("mode")?, modes.f64s("freq_hz")?, modes.strs("kind")?);
    let nx = ix.iter().copied().max().unwrap_or(0) as usize + 1;
    let ny = iy.iter().copied().max().unwrap_or(0) as usize + 1;
    let mut out = Vec::new();
    for m in 1..=shown as i64 {
        let rows: Vec<usize> = (0..deck.height()).filter(|&i| field[i] == m).collect();
        if rows.len() != nx * ny {
            continue;
        }
        let at = |i: usize, j: usize| rows[i * ny + j];
        // Each element in 2 x 2 cells, their values bilinear in the element's corner values, so
        // the field reads as a field, not as blocks of the mesh.
        const SUB: usize = 2;
        let mut cells = Vec::new();
        for i in 0..nx - 1 {
            for j in 0..ny - 1 {
                let (x0, x1, y0, y1) = (x[at(i, j)], x[at(i + 1, j)], y[at(i, j)], y[at(i, j + 1)]);
                let (w00, w10, w01, w11) = (w[at(i, j)], w[at(i + 1, j)], w[at(i, j + 1)], w[at(i + 1, j + 1)]);
                for a in 0..SUB {
                    for b in 0..SUB {
                        let (u, v) = ((a as f64 + 0.5) / SUB as f64, (b as f64 + 0.5) / SUB as f64);
                        let val = w00 * (1.0 - u) * (1.0 - v) + w10 * u * (1.0 - v) + w01 * (1.0 - u) * v + w11 * u * v;
                        let (xa, xb) = (x0 + (x1 - x0) * a as f64 / SUB as f64, x0 + (x1 - x0) * (a + 1) as f64 / SUB as f64);
                        let (ya, yb) = (y0 + (y1 - y0) * b as f64 / SUB as f64, y0 + (y1 - y0) * (b + 1) as f64 / SUB as f64);
                        cells.push((xa, xb, ya, yb, val));
                    }
                }
            }
        }
        let (along, across) = half_waves(&|i, j| w[at(i, j)], nx, ny);
        // The mode's kind when the modes stage names it, its half-waves otherwise.
        let info = (0..modes.height()).find(|&i| mb[i] == bridge as i64 && mm[i] == m).map_or(String::new(), |i| {
            let kind = if mk[i] == "other" { format!("{along} \u{d7} {across} half-waves") } else { mk[i].clone() };
            format!(", {:.2} Hz: {kind}", mf[i])
        });
        out.push(Chart {
            title: format!("mode {m}{info}"),
            x_label: "x along the span (m)".into(),
            y_label: "y across (m)".into(),
            cells,
            colorbar: Some("w / max |w|".into()),
            ..Default::default()
        });
    }
    names::label_panels(&mut out);
    Ok(out)
}

/// A mode's half-waves along the span and across the deck: one more than the sign changes of
/// the deck field along the line (across, along) where it is largest.
fn half_waves(w: &dyn Fn(usize, usize) -> f64, nx: usize, ny: usize) -> (usize, usize) {
    let (mut bi, mut bj, mut big) = (0, 0, -1.0);
    for i in 0..nx {
        for j in 0..ny {
            if w(i, j).abs() > big {
                (bi, bj, big) = (i, j, w(i, j).abs());
            }
        }
    }
    // A value below 2 % of the largest is a node, not a sign.
    let changes = |v: Vec<f64>| {
        let signs: Vec<bool> = v.into_iter().filter(|x| x.abs() > 0.02 * big).map(|x| x > 0.0).collect();
        signs.windows(2).filter(|p| p[0] != p[1]).count()
    };
    (changes((0..nx).map(|i| w(i, bj)).collect()) + 1, changes((0..ny).map(|j| w(bi, j)).collect()) + 1)
}

/// A sample road profile per class (replicate 1 of profiles_sample), one panel each (each on
/// its own elevation scale, so that a smooth class's profile reads too), smoothest first.
pub fn fig_profiles(sample: &Table) -> Result<Vec<Chart>, StageError> {
    let (c, r, x, z) = (sample.strs(key::ROAD_CLASS)?, sample.i64s(key::REPLICATE)?, sample.f64s("x_m")?, sample.f64s("elevation_m")?);
    let mut names: Vec<String> = Vec::new();
    for v in c {
        if !names.contains(v) {
            names.push(v.clone());
        }
    }
    let series: Vec<(String, Vec<(f64, f64)>)> =
        names.iter().map(|n| (n.clone(), (0..sample.height()).filter(|&i| &c[i] == n && r[i] == 1).map(|i| (x[i], z[i] * 1e3)).collect())).collect();
    let mut charts: Vec<Chart> = series
        .into_iter()
        .map(|(n, pts)| {
            // A profile is dense and has a panel of its own: its class's colour, a solid line.
            let st = plot::Style { marker: plot::Marker::None, dash: plot::Dash::Solid, ..styles::class(&n) };
            Chart {
                title: format!("{} road (Eqs. 3\u{2013}4)", class_label(&n)),
                x_label: "distance along the road (m); the bridge's entry support at 0".into(),
                y_label: "elevation (mm)".into(),
                series: vec![Series::line("", pts, st.color).styled(st)],
                ..Default::default()
            }
        })
        .collect();
    names::label_panels(&mut charts);
    Ok(charts)
}

/// One crossing: dynamic and static mid-span deflection of the girder with the largest static one.
pub fn fig_crossing(history: &Table, case: &str) -> Result<Chart, StageError> {
    let x = history.f64s("x_front_m")?;
    let mut g = 1;
    let mut best = f64::NEG_INFINITY;
    for k in 1.. {
        let Ok(s) = history.f64s(&format!("static_g{k}_m")) else { break };
        let m = s.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        if m > best {
            (best, g) = (m, k);
        }
    }
    let d = history.f64s(&format!("deflection_g{g}_m"))?;
    let s = history.f64s(&format!("static_g{g}_m"))?;
    let pts = |v: &[f64]| x.iter().zip(v).map(|(a, b)| (*a, b * 1e3)).collect();
    // From 25 m before the entry support: the approach before it is the converged start, flat.
    let x_end = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Ok(Chart {
        x_range: Some((-25.0f64.max(x.iter().copied().fold(f64::INFINITY, f64::min)), x_end)),
        title: format!("{}: girder {g} mid-span deflection", names::case(case)),
        x_label: "front axle position (m)".into(),
        y_label: "deflection, downward (mm)".into(),
        series: vec![Series::line("dynamic", pts(d), COLORS[0]), Series::line("static", pts(s), COLORS[1]).dashed()],
        ..Default::default()
    })
}

/// Each figure's grid: (file stem, columns, one panel's size in pixels, the width it prints
/// at). One place, for the stage and for the tests that lay the figures out again.
pub const GRID: [(&str, usize, (u32, u32), Print); 12] = [
    ("fig06", 1, (900, 760), Print::Single),
    ("fig07", 3, (560, 380), Print::Double),
    ("fig08", 2, (560, 380), Print::Double),
    ("fig09", 1, (900, 760), Print::Single),
    ("fig10", 3, (560, 380), Print::Double),
    ("fig11", 2, (560, 380), Print::Double),
    ("fig12", 2, (620, 420), Print::Double),
    ("mode_shapes", 2, (640, 330), Print::Double),
    ("profiles_", 1, (1000, 230), Print::Double),
    ("crossing_", 1, (1000, 450), Print::Double),
    ("reliability", 2, (620, 430), Print::Double),
    ("", 1, (900, 450), Print::Double),
];

/// The grid of the figure `stem` (a stem GRID does not list gets the last row's).
pub fn grid(stem: &str) -> (usize, (u32, u32), Print) {
    let g = GRID.iter().find(|g| g.0 == stem).unwrap_or(&GRID[GRID.len() - 1]);
    (g.1, g.2, g.3)
}

/// The slice of the plan this stage reads (its key's `params`).
pub fn params(plan: &Plan) -> Params {
    Params::of(plan)
}

impl Stage for Figures {
    type Params = Params;
    const ID: &'static str = ID;
    const PACKAGE: &'static str = env!("CARGO_PKG_NAME");
    /// The report's bootstrap gives Fig. 12's intervals.
    const DEPS: &'static [&'static str] = &["modes", "profiles", "coupled", "impact", "distribution", "reliability", "report"];
    const READS: &'static [Handle] = &READS;

    fn run(&self, plan: &Params, ctx: &Ctx) -> Result<Vec<Output>, StageError> {
        let stat = ctx.read(STATIC)?;
        let means = ctx.read(IM_MEANS)?;
        let ims = ctx.read(IMPACT_FACTORS)?;
        let chi = ctx.read(CHI_SQUARE)?;
        let file = |stem: &str| catalogue::file(stem).map(str::to_string).expect("listed in catalogue::FIGURES");
        let mut out = Vec::new();
        // Every figure twice, from one drawing: the PNG and, beside it, the SVG.
        let mut put = |stem: &str, charts: Vec<Chart>| -> Result<(), StageError> {
            let f = file(stem);
            let (cols, cell, print) = grid(stem);
            let p = plot::picture_at(&charts, cols, cell, print).map_err(|e| StageError::failed(format!("plotting {stem}: {e}")))?;
            out.push(Output { name: format!("{stem}_svg"), bytes: p.svg, publish: Publish::Figures(f.replace(".png", ".svg")) });
            out.push(Output { name: stem.to_string(), bytes: p.png, publish: Publish::Figures(f) });
            Ok(())
        };
        let all: Vec<u32> = plan.design.main_bridges.clone();
        for &lc in &plan.design.load_cases {
            let (s, i, h) = if lc == 1 { ("fig06", "fig07", "fig08") } else { ("fig09", "fig10", "fig11") };
            put(s, vec![fig_static(&stat, lc, &all, plan.response)?])?;
            put(i, fig_im_speed(plan, &means, lc)?)?;
            put(h, fig_histograms(plan, &ims, &chi, lc)?)?;
        }
        put("fig12", fig_parameters(plan, &ctx.read(BOOTSTRAP)?)?)?;
        let b = plan.figures.mode_shapes_bridge;
        put("mode_shapes", fig_modes(&ctx.read_of(::study::MODES_DECK, &b.to_string())?, &ctx.read(MODES)?, b, plan.figures.modes_shown)?)?;
        put("profiles_", fig_profiles(&ctx.read(PROFILE_SAMPLE)?)?)?;
        put("crossing_", vec![fig_crossing(&ctx.read(HISTORY)?, &plan.history_case)?])?;
        let rel = ctx.read(RELIABILITY)?;
        let target = rel.f64s(rel::TARGET_BETA)?.first().copied().unwrap_or(f64::NAN);
        put("reliability", fig_reliability(plan, &rel, target)?)?;
        ctx.count("figures", out.len() as u64 / 2);
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ::engine::Column;

    fn ims() -> Table {
        // Two bridges x two speeds x two classes x 6 replicates, load case 1.
        let (mut b, mut l, mut s, mut c, mut r, mut im) = (vec![], vec![], vec![], vec![], vec![], vec![]);
        for bridge in [1i64, 2] {
            for speed in [30.0, 60.0] {
                for (k, class) in ["good", "poor"].iter().enumerate() {
                    for rep in 1..=6i64 {
                        b.push(bridge);
                        l.push(1);
                        s.push(speed);
                        c.push(class.to_string());
                        r.push(rep);
                        im.push(0.1 * (k as f64 + 1.0) + 0.01 * rep as f64 + 0.001 * speed);
                    }
                }
            }
        }
        Table::new()
            .with("bridge", Column::I64(b))
            .with("load_case", Column::I64(l))
            .with("speed_kmh", Column::F64(s))
            .with("road_class", Column::Str(c))
            .with("replicate", Column::I64(r))
            .with("im", Column::F64(im))
    }

    #[test]
    fn histogram_bars_are_a_density_and_the_twelve_panels_carry_their_data() {
        let text = include_str!("../../../pipeline.toml")
            .replace("main_bridges = [1, 2, 3, 4, 5]", "main_bridges = [1, 2]")
            .replace("validation_bridges = [6, 7]", "validation_bridges = []")
            .replace("speeds_kmh = [30, 45, 60, 75, 90, 105, 120]", "speeds_kmh = [30, 60]")
            .replace("road_classes = [\"very_good\", \"good\", \"average\", \"poor\", \"very_poor\"]", "road_classes = [\"good\", \"poor\"]")
            .replace("load_cases = [1, 2]", "load_cases = [1]")
            .replace("history_case = \"b2-lc1-v60-poor-r1\"", "history_case = \"b2-lc1-v30-poor-r1\"");
        let plan = Plan::parse(&text, std::path::Path::new("test.toml")).unwrap();
        let t = ims();
        let chi = Table::new()
            .with("load_case", Column::I64(vec![1, 1]))
            .with("distribution", Column::Str(vec!["extreme-i".into(), "extreme-i".into()]))
            .with("road_class", Column::Str(vec!["good".into(), "poor".into()]))
            .with("param1", Column::F64(vec![0.14, 0.24]))
            .with("param2", Column::F64(vec![0.02, 0.02]))
            .with("chi2", Column::F64(vec![3.0, 4.0]))
            .with("threshold", Column::F64(vec![18.48, 18.48]))
            .with("passes", Column::Bool(vec![true, true]));
        let h = fig_histograms(&Params::of(&plan), &t, &chi, 1).unwrap();
        assert_eq!(h.len(), 3, "two classes and the key");
        assert!(h[2].legend_only && h[..2].iter().all(|c| !c.legend_only));
        for c in &h[..2] {
            let area: f64 = c.bars[0].bins.iter().map(|(a, b, d)| (b - a) * d).sum();
            assert!((area - 1.0).abs() < 1e-12, "density integrates to {area}");
            assert_eq!(c.bars[0].bins.len(), 10);
            assert_eq!(c.series.len(), 1, "the fitted density");
        }
        let boot = stage_statistics::bootstrap::Bootstrapped::run(
            &plan,
            &stage_statistics::sample::Data::new(&t).unwrap(),
            &stage_statistics::report::STATISTICS,
        )
        .table();
        let p = fig_parameters(&Params::of(&plan), &boot).unwrap();
        assert_eq!(p.len(), 6, "(a)-(e) and the key");
        // (b): the mean over bridges and classes at 30 km/h, inside its band.
        let at30 = p[1].series[0].points[0];
        let want: f64 =
            (0..t.height()).filter(|&i| t.f64s(key::SPEED_KMH).unwrap()[i] == 30.0).map(|i| t.f64s(im::IM).unwrap()[i]).sum::<f64>() / 24.0;
        assert_eq!(at30.0, 30.0);
        assert!((at30.1 - want).abs() < 1e-12);
        let (lo, hi) = p[1].series[0].band[0];
        assert!(lo < at30.1 && at30.1 < hi, "{lo} < {} < {hi}", at30.1);
        // (e): one line per class; poor above good at every speed.
        let (good, poor) = (&p[4].series[0], &p[4].series[1]);
        assert!(good.points.iter().zip(&poor.points).all(|(g, q)| g.1 < q.1));
        // Ticks at the simulated speeds and at the integer girders, never between them.
        let speeds = Some(plan.design.speeds_kmh.clone());
        assert_eq!(p[1].x_ticks, speeds);
        assert_eq!(p[4].x_ticks, speeds);
        let stat = Table::new()
            .with("bridge", Column::I64(vec![1; 5]))
            .with("load_case", Column::I64(vec![1; 5]))
            .with("girder", Column::I64((1..=5).collect()))
            .with("rs_m", Column::F64(vec![1e-3; 5]));
        let f6 = fig_static(&stat, 1, &[1], ResponseKind::MidspanDeflection).unwrap();
        assert_eq!(f6.x_ticks, Some(vec![1.0, 2.0, 3.0, 4.0, 5.0]));
        let labels: Vec<String> = f6.x_ticks.unwrap().iter().map(|t| plot::tick(*t)).collect();
        assert_eq!(labels, ["1", "2", "3", "4", "5"]);
        // One legend: only the key panel has labels.
        assert!(p[..5].iter().all(|c| c.series.iter().all(|s| s.label.is_empty())) && p[5].legend_only);
    }
}
