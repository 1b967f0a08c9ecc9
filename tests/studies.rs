//! Convergence studies of the coupled crossings on the paper's bridges (README, "Start and
//! step"): the approach length (a converged start), the time step (resolving the road band),
//! and linear against unilateral contact. The small versions run with the suite (seconds);
//! the full ones (`cargo test --release --test studies -- --ignored --nocapture`) print the
//! tables of the README.

use std::collections::BTreeMap;
use std::path::Path;

use rayon::prelude::*;
use repro::coupled::{ContactLaw, ModalBridge};
use repro::plan::Plan;
use repro::road::RoadClass;
use repro::stage_coupled::run_case;
use repro::stage_modes as modes;
use repro::study::{modal_bridge, profile_of, read_bridge, Cell};

/// The paper's plan with a reduced design.
fn plan(bridges: &[u32], load_cases: &[u8], speeds: &[f64], classes: &[RoadClass], replicates: u32) -> Plan {
    let mut p = Plan::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("pipeline.toml")).unwrap();
    p.design.main_bridges = bridges.to_vec();
    p.design.validation_bridges = Vec::new();
    p.design.load_cases = load_cases.to_vec();
    p.design.speeds_kmh = speeds.to_vec();
    p.design.road_classes = classes.to_vec();
    p.design.replicates = replicates;
    p
}

fn bridges(plan: &Plan) -> BTreeMap<(u32, u8), ModalBridge> {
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
fn run(plan: &Plan, mbs: &BTreeMap<(u32, u8), ModalBridge>, cells: &[Cell]) -> Vec<(f64, f64, u64)> {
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
fn mean_se(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (m, (var / n).sqrt())
}

fn by_class(cells: &[Cell], v: &[f64], class: RoadClass) -> Vec<f64> {
    cells.iter().zip(v).filter(|(c, _)| c.class == class).map(|(_, x)| *x).collect()
}

/// Mean IM per class against the approach length, with the paired change to the next longer
/// length. Returns, per class, the largest |change| beyond `from_m` relative to the mean.
fn approach_study(plan: &mut Plan, lengths: &[f64], print: bool) -> Vec<(RoadClass, f64, f64)> {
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

#[test]
fn a_longer_approach_than_the_default_changes_the_mean_im_by_less_than_2_percent() {
    // Bridge 1, Load Case I, the fastest and slowest speeds, two classes, 4 replicates.
    let mut p = plan(&[1], &[1], &[30.0, 120.0], &[RoadClass::Average, RoadClass::VeryPoor], 4);
    let a = p.road.approach_m;
    for (class, abs, rel) in approach_study(&mut p, &[a, 2.0 * a], false) {
        assert!(abs < 0.005 || rel < 0.02, "{}: the mean IM moves by {abs:.4} ({:.1} %) from {a} to {} m", class.name(), 100.0 * rel, 2.0 * a);
    }
}

#[test]
#[ignore]
fn approach_length_study() {
    let mut p = plan(&[1, 2, 5], &[1, 2], &[30.0, 75.0, 120.0], &RoadClass::ROUGH, 20);
    let lengths: Vec<f64> =
        std::env::var("APPROACH").map(|s| s.split(',').map(|v| v.parse().unwrap()).collect()).unwrap_or(vec![30.0, 60.0, 100.0, 200.0]);
    let worst = approach_study(&mut p, &lengths, true);
    for (class, abs, rel) in worst {
        println!("{}: last change {abs:.4} ({:.2} %)", class.name(), 100.0 * rel);
    }
}

/// max |IM(dt) - IM(dt / 4)| at 120 km/h on a very poor road.
fn dt_study(p: &mut Plan, print: bool) -> f64 {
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

#[test]
fn the_default_step_resolves_the_road_at_the_fastest_speed() {
    let mut p = plan(&[1, 2], &[1], &[120.0], &[RoadClass::VeryPoor], 3);
    let worst = dt_study(&mut p, false);
    assert!(worst < 0.005, "max |IM(dt) - IM(dt/4)| = {worst}");
}

#[test]
#[ignore]
fn time_step_study() {
    let mut p = plan(&[1, 2, 3, 4, 5], &[1, 2], &[120.0], &[RoadClass::VeryPoor], 20);
    dt_study(&mut p, true);
}

#[test]
#[ignore]
fn linear_against_unilateral_study() {
    let mut p = plan(&[1, 2, 5], &[1, 2], &[30.0, 75.0, 120.0], &RoadClass::ROUGH, 20);
    let mbs = bridges(&p);
    let cells = repro::study::cells(&p.design);
    let u = run(&p, &mbs, &cells);
    p.coupled.contact = ContactLaw::Linear;
    let l = run(&p, &mbs, &cells);
    println!("approach {} m | class | mean IM linear | mean IM unilateral | airborne fraction (unilateral) | crossings with a lift-off | separations per crossing |", p.road.approach_m);
    for &class in &p.design.road_classes {
        let f = |v: &[(f64, f64, u64)], k: usize| -> Vec<f64> {
            by_class(&cells, &v.iter().map(|r| [r.0, r.1, r.2 as f64][k]).collect::<Vec<_>>(), class)
        };
        let (ml, sl) = mean_se(&f(&l, 0));
        let (mu, su) = mean_se(&f(&u, 0));
        let air = mean_se(&f(&u, 1)).0;
        let lifted = f(&u, 2).iter().filter(|s| **s > 0.0).count() as f64 / f(&u, 2).len() as f64;
        let seps = mean_se(&f(&u, 2)).0;
        println!("| {} | {ml:.4} ± {sl:.4} | {mu:.4} ± {su:.4} | {:.2} % | {:.0} % | {seps:.1} |", class.name(), 100.0 * air, 100.0 * lifted);
    }
}

/// The time-step study on a chosen sub-design: env DT (s), BRIDGES, SPEED (km/h), CONTACT.
#[test]
#[ignore]
fn time_step_probe() {
    let env = |k: &str, d: &str| std::env::var(k).unwrap_or(d.to_string());
    let bridges: Vec<u32> = env("BRIDGES", "1").split(',').map(|v| v.parse().unwrap()).collect();
    let speed: f64 = env("SPEED", "120").parse().unwrap();
    let mut p = plan(&bridges, &[1, 2], &[speed], &[RoadClass::VeryPoor], 20);
    p.coupled.dt_s = env("DT", "0.002").parse().unwrap();
    if env("CONTACT", "unilateral") == "linear" {
        p.coupled.contact = ContactLaw::Linear;
    }
    println!("bridges {bridges:?}, {speed} km/h, {:?}:", p.coupled.contact);
    dt_study(&mut p, true);
}
