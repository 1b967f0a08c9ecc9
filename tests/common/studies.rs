//! The coupled crossings' convergence studies on the paper's bridges (README, "Start, step and
//! contact: measured"), shared by their small asserted versions (`tests/studies.rs`, with the
//! suite) and their full versions (`examples/studies.rs`, which print the README's tables).
#![allow(dead_code)] // each user takes its own part

use std::collections::BTreeMap;
use std::path::Path;

use rayon::prelude::*;
use repro::coupled::ModalBridge;
use repro::plan::Plan;
use repro::road::RoadClass;
use repro::stage_coupled::run_case;
use repro::stage_modes as modes;
use repro::study::{modal_bridge, profile_of, read_bridge, Cell};

/// The paper's plan with a reduced design.
pub fn plan(bridges: &[u32], load_cases: &[u8], speeds: &[f64], classes: &[RoadClass], replicates: u32) -> Plan {
    let mut p = Plan::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("pipeline.toml")).unwrap();
    p.design.main_bridges = bridges.to_vec();
    p.design.validation_bridges = Vec::new();
    p.design.load_cases = load_cases.to_vec();
    p.design.speeds_kmh = speeds.to_vec();
    p.design.road_classes = classes.to_vec();
    p.design.replicates = replicates;
    p
}

pub fn bridges(plan: &Plan) -> BTreeMap<(u32, u8), ModalBridge> {
    let (solved, scale) = modes::compute(&repro::stages::modes_params(plan)).unwrap();
    let truck = plan.vehicle.truck.model();
    let settings = repro::stages::settings(plan);
    let mut out = BTreeMap::new();
    for (s, k) in solved.iter().zip(&scale) {
        let (deck, girders, spectrum) = modes::tables_of(s, *k);
        let data = read_bridge(&deck, &girders, &spectrum).unwrap();
        for &lc in &plan.design.load_cases {
            out.insert((s.id, lc), modal_bridge(&settings, &data, &truck, &settings.lanes(lc)).unwrap());
        }
    }
    out
}

/// Per crossing: IM at the governing girder (largest static deflection), airborne fraction,
/// separations.
pub fn run(plan: &Plan, mbs: &BTreeMap<(u32, u8), ModalBridge>, cells: &[Cell]) -> Vec<(f64, f64, u64)> {
    let truck = plan.vehicle.truck.model();
    let (settings, pp) = (repro::stages::settings(plan), repro::stages::profiles_params(plan));
    cells
        .par_iter()
        .map(|c| {
            let profile = profile_of(&pp.spec(c), plan.seed, &c.id());
            let r = run_case(&settings, &mbs[&(c.bridge, c.load_case)], &truck, c, &profile).unwrap();
            let g = (0..r.rs_m.len()).max_by(|&a, &b| r.rs_m[a].total_cmp(&r.rs_m[b])).unwrap();
            ((r.rd_m[g] - r.rs_m[g]) / r.rs_m[g], r.airborne_fraction, r.separations)
        })
        .collect()
}

/// Mean and standard error.
pub fn mean_se(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (m, (var / n).sqrt())
}

pub fn by_class(cells: &[Cell], v: &[f64], class: RoadClass) -> Vec<f64> {
    cells.iter().zip(v).filter(|(c, _)| c.class == class).map(|(_, x)| *x).collect()
}

/// Mean IM per class against the approach length, with the paired change to the next longer
/// length. Returns, per class, the largest |change| beyond `from_m` relative to the mean.
pub fn approach_study(plan: &mut Plan, lengths: &[f64], print: bool) -> Vec<(RoadClass, f64, f64)> {
    let mbs = bridges(plan);
    let cells = repro::study::cells(&plan.design);
    let mut ims = Vec::new();
    for &a in lengths {
        plan.road.approach_m = a;
        let t0 = std::time::Instant::now();
        ims.push(run(plan, &mbs, &cells).iter().map(|r| r.0).collect::<Vec<f64>>());
        if print {
            eprintln!("approach {a} m: {} crossings in {:.1} s", cells.len(), t0.elapsed().as_secs_f64());
        }
    }
    if print {
        println!("| class | {} |", lengths.iter().map(|a| format!("{a} m")).collect::<Vec<_>>().join(" | "));
        println!("|---|{}", "---|".repeat(lengths.len()));
    }
    let mut worst = Vec::new();
    for &class in &plan.design.road_classes {
        let cols: Vec<Vec<f64>> = ims.iter().map(|v| by_class(&cells, v, class)).collect();
        let mut row = Vec::new();
        for (i, col) in cols.iter().enumerate() {
            let (m, se) = mean_se(col);
            let change = cols.get(i + 1).map(|next| {
                let d: Vec<f64> = next.iter().zip(col).map(|(b, a)| b - a).collect();
                mean_se(&d)
            });
            row.push(match change {
                Some((dm, dse)) => format!("{m:.4} ± {se:.4} (next {dm:+.4} ± {dse:.4})"),
                None => format!("{m:.4} ± {se:.4}"),
            });
        }
        if print {
            println!("| {} | {} |", class.name(), row.join(" | "));
        }
        // Change from the second-last to the last length, absolute and relative.
        let n = cols.len();
        let d = mean_se(&cols[n - 1]).0 - mean_se(&cols[n - 2]).0;
        worst.push((class, d.abs(), d.abs() / mean_se(&cols[n - 2]).0.abs()));
    }
    worst
}

/// max |IM(dt) - IM(dt / 4)| at 120 km/h on a very poor road.
pub fn dt_study(p: &mut Plan, print: bool) -> f64 {
    let mbs = bridges(p);
    let cells = repro::study::cells(&p.design);
    let dt = p.coupled.dt_s;
    let coarse = run(p, &mbs, &cells);
    p.coupled.dt_s = dt / 4.0;
    let fine = run(p, &mbs, &cells);
    p.coupled.dt_s = dt;
    let d: Vec<f64> = coarse.iter().zip(&fine).map(|(a, b)| a.0 - b.0).collect();
    let worst = d.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    if print {
        let (m, se) = mean_se(&d);
        let rms = (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt();
        let im = mean_se(&fine.iter().map(|r| r.0).collect::<Vec<_>>()).0;
        println!(
            "dt = {dt} s against {} s, {} crossings (mean IM {im:.3}): max |dIM| = {worst:.5}, rms {rms:.5}, mean {m:+.5} ± {se:.5}",
            dt / 4.0,
            cells.len()
        );
        for b in &p.design.main_bridges {
            let w = cells.iter().zip(&d).filter(|(c, _)| c.bridge == *b).fold(0.0f64, |a, (_, x)| a.max(x.abs()));
            println!("  bridge {b}: max |dIM| = {w:.5}");
        }
    }
    worst
}
