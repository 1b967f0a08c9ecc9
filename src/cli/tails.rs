//! `repro tails`: what makes the tails of the impact factors (issue 21, item 3): the
//! non-positive IMs and the crossings far above their case's mean. The stage `tails`
//! (`crates/stage-tails`, on demand) reruns every main-bridge crossing and splits its IM into the
//! truck's part and the bridge's; this command runs it and writes what it found.
//!
//! Writes `results/tails.parquet` (one row per crossing), `results/TAILS.md` (the findings,
//! with the numbers) and the figure `figures/tails` in pages (the split over all crossings, and the histories of
//! the most negative, the furthest above its case and the largest crossing); the three are case
//! files `results/tails/*.toml` too, so `repro simulate` shows them (README).

use crate::stage_figures::names;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use anyhow::Context;

use crate::coupled::ModalBridge;
use crate::engine::{Mode, Table};
use crate::plan::Plan;
use crate::plot::{self, Chart, Series, COLORS};
use crate::stage_tails::{self, contacts, static_under, Row};
use crate::study;
use crate::vehicle::VehicleModel;

/// A crossing "far above its case": this many times its case's mean IM (the 3-4x).
pub const FAR_ABOVE: f64 = 3.0;

/// `repro tails`.
pub fn run(env: &super::env::Env) -> anyhow::Result<i32> {
    let plan = env.plan()?;
    tails(env, &plan, &env.cli.results_dir, &env.destinations().figures)
}

/// Runs the `tails` stage (and what it needs), then writes its table, TAILS.md, the figure, the
/// extremes' case files and the page.
fn tails(env: &super::env::Env, plan: &Plan, results: &Path, figures: &Path) -> anyhow::Result<i32> {
    let walk = env.walk(plan);
    let reports = walk.walk(&[stage_tails::ID.to_string()], Mode::Execute).map_err(anyhow::Error::msg)?;
    if let Some(bad) = reports.iter().find(|r| r.state.is_error()) {
        anyhow::bail!("stage {} did not complete: {:?}", bad.stage, bad.state);
    }
    let artifact = |name: &str| -> anyhow::Result<Table> {
        let a = reports.iter().flat_map(|r| r.outputs.iter()).find(|a| a.record.name == name).with_context(|| format!("no {name} artifact"))?;
        Ok(Table::from_parquet(&a.bytes)?)
    };
    let table = artifact(stage_tails::TAILS.name)?;
    let rows = stage_tails::rows(&table)?;
    let settings = crate::stages::settings(plan);
    let truck = plan.vehicle.truck.model();
    let mut bridges: BTreeMap<(u32, u8), ModalBridge> = BTreeMap::new();
    for &b in &plan.design.main_bridges {
        let t = |h: crate::engine::Handle| artifact(&format!("{}{b}", h.name));
        let data = study::read_bridge(&t(study::MODES_DECK)?, &t(study::MODES_GIRDERS)?, &t(study::MODES_SPECTRUM)?)?;
        for &lc in &plan.design.load_cases {
            bridges.insert((b, lc), study::modal_bridge(&settings, &data, &truck, &settings.lanes(lc))?);
        }
    }
    let write = |path: std::path::PathBuf, bytes: &[u8]| {
        crate::engine::store::write_atomic(&path, bytes).map_err(|e| anyhow::anyhow!("results I/O at {}: {e}", path.display()))
    };
    // The published table: the stage's, less the split's own IM (within 1e-9 of `im`).
    write(results.join("tails.parquet"), &table.without(stage_tails::columns::SPLIT_IM).to_parquet()?)?;
    let ext = extremes(&rows);
    let pics = figure(plan, &bridges, &truck, &settings, &rows, &ext)?;
    super::pages::write(figures, "tails", &pics)?;
    std::fs::create_dir_all(results.join("tails")).with_context(|| format!("cannot create {}", results.join("tails").display()))?;
    for (name, i) in ext {
        write(results.join("tails").join(format!("{name}.toml")), case_file(&rows[i]).as_bytes())?;
    }
    write(results.join("TAILS.md"), report(&rows, &ext).as_bytes())?;
    // The run's page embeds the study: it is written anew with it.
    crate::site::write(results, figures)?;
    println!(
        "wrote {}, {} ({} pages), {}",
        results.join("tails.parquet").display(),
        figures.join("tails").display(),
        pics.len(),
        results.join("TAILS.md").display()
    );
    Ok(0)
}

/// The extreme crossings, by name: the most negative, the one furthest above its case's mean,
/// and the largest.
fn extremes(rows: &[Row]) -> [(&'static str, usize); 3] {
    let by = |key: &dyn Fn(&Row) -> f64| (0..rows.len()).max_by(|&a, &b| key(&rows[a]).total_cmp(&key(&rows[b]))).unwrap_or(0);
    [
        ("most-negative", by(&|r| -r.split.im)),
        ("furthest-above-its-case", by(&|r| if r.case_mean > 0.0 { r.split.im / r.case_mean } else { f64::NEG_INFINITY })),
        ("largest", by(&|r| r.split.im)),
    ]
}

/// A `repro simulate` case file of a crossing of the pipeline.
fn case_file(r: &Row) -> String {
    format!(
        "# Written by `repro tails`: {} (IM {:.3}, its case's mean {:.3}).\n# repro simulate results/tails/<this file> --out simulate/<name>\n[bridge]\nkind = \"pipeline\"\nid = {}\n\n[vehicle]\nkind = \"hs20\"\n\n[run]\nload_case = {}\nspeed_kmh = {}\nroad_class = \"{}\"\nreplicate = {}\n",
        r.cell.id(),
        r.pipeline_im,
        r.case_mean,
        r.cell.bridge,
        r.cell.load_case,
        r.cell.speed_kmh,
        r.cell.class.name(),
        r.cell.replicate
    )
}

fn corr(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let sab: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let saa: f64 = a.iter().map(|x| (x - ma).powi(2)).sum();
    let sbb: f64 = b.iter().map(|y| (y - mb).powi(2)).sum();
    sab / (saa * sbb).sqrt()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        f64::NAN
    } else {
        v[v.len() / 2]
    }
}

/// The non-positive IMs a case's own spread predicts: sum over cases of n F(0), with F the
/// normal and the Extreme-I law of the case's mean and SD (moments), per road class.
fn expected_non_positive(rows: &[Row]) -> BTreeMap<&'static str, (usize, f64, f64)> {
    use crate::stats::dist::{fit, Family, FitMethod};
    let mut cases: BTreeMap<(u32, u8, u64, &'static str), Vec<f64>> = BTreeMap::new();
    for r in rows {
        cases.entry((r.cell.bridge, r.cell.load_case, r.cell.speed_kmh.to_bits(), r.cell.class.name())).or_default().push(r.split.im);
    }
    let mut out: BTreeMap<&'static str, (usize, f64, f64)> = BTreeMap::new();
    for ((_, _, _, class), v) in &cases {
        let p = |family| fit(family, FitMethod::Moments, v).map_or(f64::NAN, |d| d.cdf(0.0));
        let e = out.entry(class).or_insert((0, 0.0, 0.0));
        e.0 += v.iter().filter(|&&x| x <= 0.0).count();
        e.1 += v.len() as f64 * p(Family::Normal);
        e.2 += v.len() as f64 * p(Family::ExtremeI);
    }
    out
}

fn report(rows: &[Row], extremes: &[(&'static str, usize)]) -> String {
    let mut s = String::from("# The tails of the impact factors: what makes them\n\n");
    let w = &mut s;
    let all_im: Vec<f64> = rows.iter().map(|r| r.split.im).collect();
    let truck: Vec<f64> = rows.iter().map(|r| r.split.truck_part).collect();
    let bridge: Vec<f64> = rows.iter().map(|r| r.split.bridge_part).collect();
    let _ = writeln!(w, "Written by `repro tails` over the {} crossings of the main bridges (both load cases), each run again with its whole history; every rerun IM equals `impact_factors.parquet`'s to 1e-9. Each IM is split into a **truck part**, max R_q / R_s - 1 with R_q(t) the girder's static deflection under the truck's dynamic tyre forces at their positions, and a **bridge part**, (R_d - max R_q) / R_s. `results/tails.parquet` has every crossing; the figure `figures/tails` (PNG and SVG, in as many pages `tails_p1`, `tails_p2`, ... as a journal page needs) shows the split and the three extreme crossings (the most negative, the furthest above its case, the largest), whose case files are in `results/tails/` for `repro simulate`.\n", rows.len());
    let _ = writeln!(w, "Over all crossings: correlation of IM with the truck part {:.3}, with the bridge part {:.3}; median truck part {:.3}, median bridge part {:.3}.\n", corr(&all_im, &truck), corr(&all_im, &bridge), median(truck.clone()), median(bridge.clone()));
    let groups: [(&str, Box<dyn Fn(&Row) -> bool>); 3] = [
        ("non-positive IMs (IM <= 0)", Box::new(|r: &Row| r.split.im <= 0.0)),
        ("far above their case (IM >= 3 x its case's mean)", Box::new(|r: &Row| r.split.im >= FAR_ABOVE * r.case_mean && r.case_mean > 0.0)),
        ("all crossings", Box::new(|_: &Row| true)),
    ];
    let _ = writeln!(w, "| crossings | count | truck part < 0 | median truck part | median bridge part | median entry load ratio | median abs entry load ratio | lifted off | classes (very good .. very poor) | speeds 90-120 km/h |\n|---|---|---|---|---|---|---|---|---|---|");
    for (name, keep) in &groups {
        let sel: Vec<&Row> = rows.iter().filter(|r| keep(r)).collect();
        if sel.is_empty() {
            let _ = writeln!(w, "| {name} | 0 | - | - | - | - | - | - | - | - |");
            continue;
        }
        let n = sel.len();
        let pct = |k: usize| format!("{k} ({:.0} %)", 100.0 * k as f64 / n as f64);
        let classes: Vec<String> = ["very_good", "good", "average", "poor", "very_poor"]
            .iter()
            .map(|c| sel.iter().filter(|r| r.cell.class.name() == *c).count().to_string())
            .collect();
        let _ = writeln!(
            w,
            "| {name} | {n} | {} | {:.3} | {:.3} | {:+.3} | {:.3} | {} | {} | {} |",
            pct(sel.iter().filter(|r| r.split.truck_part < 0.0).count()),
            median(sel.iter().map(|r| r.split.truck_part).collect()),
            median(sel.iter().map(|r| r.split.bridge_part).collect()),
            median(sel.iter().map(|r| r.split.entry_load).collect()),
            median(sel.iter().map(|r| r.split.entry_load.abs()).collect()),
            pct(sel.iter().filter(|r| r.liftoff).count()),
            classes.join(" / "),
            pct(sel.iter().filter(|r| r.cell.speed_kmh >= 90.0).count()),
        );
    }
    // The split of the mean IM by speed and by bridge: where the speed curve's U and the span
    // trend come from.
    for (what, by_speed) in [("speed (km/h)", true), ("bridge", false)] {
        let mut by: BTreeMap<i64, (f64, f64, f64, usize)> = BTreeMap::new();
        for r in rows {
            let k = if by_speed { r.cell.speed_kmh as i64 } else { r.cell.bridge as i64 };
            let e = by.entry(k).or_insert((0.0, 0.0, 0.0, 0));
            *e = (e.0 + r.split.im, e.1 + r.split.truck_part, e.2 + r.split.bridge_part, e.3 + 1);
        }
        let _ = writeln!(w, "\nThe mean IM and its two parts by {what} (every class and load case):\n\n| {what} | mean IM | truck part | bridge part |\n|---|---|---|---|");
        for (k, (im, t, b, n)) in by {
            let n = n as f64;
            let _ = writeln!(w, "| {k} | {:.3} | {:.3} | {:.3} |", im / n, t / n, b / n);
        }
    }
    let exp = expected_non_positive(rows);
    let _ = writeln!(w, "\nThe non-positive IMs against what each case's own spread predicts (n F(0) summed over the cases, F the normal or the Extreme-I law with the case's mean and SD):\n\n| road class | non-positive IMs | expected, normal | expected, Extreme-I |\n|---|---|---|---|");
    for c in ["very_good", "good", "average", "poor", "very_poor"] {
        if let Some((n, en, eg)) = exp.get(c) {
            let _ = writeln!(w, "| {} | {n} | {en:.1} | {eg:.1} |", c.replace('_', " "));
        }
    }
    for &(what, i) in extremes {
        let r = &rows[i];
        let _ = writeln!(
            w,
            "\n**{}**: {} (girder {}): IM {:.3} against its case's mean {:.3}; truck part {:+.3}, bridge part {:+.3}; load ratio at the entry {:+.3} (rate {:+.2}/s), at the dynamic maximum {:+.3} (front axle at {:.1} m); {}.",
            what.replace('-', " "),
            r.cell.id(),
            r.girder,
            r.split.im,
            r.case_mean,
            r.split.truck_part,
            r.split.bridge_part,
            r.split.entry_load,
            r.split.entry_rate_per_s,
            r.split.load_at_peak,
            r.split.x_peak_m,
            if r.liftoff { "a wheel lifted off on the bridge" } else { "no wheel lifted off" }
        );
    }
    let _ = writeln!(w);
    s
}

/// The split over all crossings, and the two extreme crossings' histories with R_q.
#[allow(clippy::too_many_arguments)]
fn figure(
    plan: &Plan,
    bridges: &BTreeMap<(u32, u8), ModalBridge>,
    truck: &VehicleModel,
    settings: &study::Settings,
    rows: &[Row],
    extremes: &[(&'static str, usize)],
) -> anyhow::Result<Vec<plot::Picture>> {
    let pts =
        |keep: &dyn Fn(&Row) -> bool| -> Vec<(f64, f64)> { rows.iter().filter(|r| keep(r)).map(|r| (r.split.truck_part, r.split.im)).collect() };
    let far = |r: &Row| r.case_mean > 0.0 && r.split.im >= FAR_ABOVE * r.case_mean;
    let scatter = Chart {
        title: "every crossing: IM against its truck part".into(),
        x_label: "truck part, max Rq / Rs \u{2212} 1".into(),
        y_label: "IM".into(),
        series: vec![
            Series::points("other crossings", pts(&|r| r.split.im > 0.0 && !far(r)), COLORS[0]),
            Series::points("IM \u{2264} 0", pts(&|r| r.split.im <= 0.0), COLORS[1]).styled(plot::Style {
                color: COLORS[1],
                marker: plot::Marker::Square,
                dash: plot::Dash::Solid,
            }),
            Series::points("IM \u{2265} 3 \u{d7} case mean", pts(&far), COLORS[2]).styled(plot::Style {
                color: COLORS[6],
                marker: plot::Marker::Cross,
                dash: plot::Dash::Solid,
            }),
            {
                let (lo, hi) = rows.iter().fold((0.0f64, 0.0f64), |(a, b), r| (a.min(r.split.truck_part), b.max(r.split.truck_part)));
                Series::line("IM = truck part (no bridge part)", vec![(lo, lo), (hi, hi)], COLORS[4]).dashed()
            },
        ],
        ..Default::default()
    };
    let mut charts = vec![scatter];
    for &(_, i) in extremes {
        let r = &rows[i];
        let bridge = &bridges[&(r.cell.bridge, r.cell.load_case)];
        let centres = settings.lanes(r.cell.load_case);
        let profile = study::profile_of(&study::spec_of(&plan.road, &r.cell, bridge.span_m, plan.seed), plan.seed, &r.cell.id());
        let res = study::crossing::run(settings, bridge, truck, &centres, &profile, r.cell.speed_kmh / 3.6, true)?;
        let h = res.history.as_ref().context("no history")?;
        let wheels = contacts(bridge, truck, &centres).map_err(anyhow::Error::msg)?;
        let g = r.girder - 1;
        let on: Vec<usize> =
            (0..h.t_s.len()).filter(|&n| h.x_front_m[n] >= -5.0 && h.x_front_m[n] <= bridge.span_m + truck.length_m() + 5.0).collect();
        let mm = |v: &dyn Fn(usize) -> f64| -> Vec<(f64, f64)> { on.iter().map(|&n| (h.x_front_m[n], v(n) * 1e3)).collect() };
        let rq = |n: usize| static_under(bridge, &wheels, g, h.x_front_m[n], |c| h.tyre_force_n[c][n]);
        charts.push(Chart {
            title: format!("{} (IM {:.3}, case mean {:.3}), girder {}", names::case(&r.cell.id()), r.split.im, r.case_mean, r.girder),
            x_label: "front axle position (m)".into(),
            y_label: "mid-span deflection, downward (mm)".into(),
            series: vec![
                Series::line("dynamic Rd(t)", mm(&|n| h.deflection_m[g][n]), COLORS[0]),
                Series::line("static under the dynamic tyre forces Rq(t)", mm(&rq), COLORS[2]).styled(plot::Style {
                    color: COLORS[2],
                    marker: plot::Marker::None,
                    dash: plot::Dash::Dotted,
                }),
                Series::line("static Rs(t)", mm(&|n| h.static_m[g][n]), COLORS[1]).dashed(),
            ],
            ..Default::default()
        });
        let weight: f64 = wheels.iter().map(|w| w.2).sum();
        charts.push(Chart {
            title: format!("{}: the truck's tyre forces", names::case(&r.cell.id())),
            x_label: "front axle position (m)".into(),
            y_label: "sum of tyre forces / weight".into(),
            series: vec![Series::line(
                "sum P / W",
                on.iter().map(|&n| (h.x_front_m[n], h.tyre_force_n.iter().map(|p| p[n]).sum::<f64>() / weight)).collect(),
                COLORS[3],
            )],
            ..Default::default()
        });
    }
    plot::pages(&charts, 1, (900, 360), plot::Print::Double).map_err(anyhow::Error::msg)
}
