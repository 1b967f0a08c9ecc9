//! The full convergence studies of the coupled crossings (README, "Start, step and contact:
//! measured"), printing the README's tables; their small versions are asserted by
//! `tests/studies.rs`. `cargo run --release --example studies -- STUDY`, STUDY one of:
//! - `approach`: the mean IM per class against the approach length (env APPROACH=30,60,100,200);
//! - `dt`: IM(dt) against IM(dt/4) at 120 km/h on a very poor road, bridges 1-5;
//! - `contact`: linear against unilateral tyre contact;
//! - `probe`: the step study on a chosen sub-design (env DT, BRIDGES, SPEED, CONTACT).

#[path = "../tests/common/studies.rs"]
mod studies;

use repro::coupled::ContactLaw;
use repro::road::RoadClass;
use studies::*;

fn main() {
    match std::env::args().nth(1).as_deref() {
        Some("approach") => approach_length_study(),
        Some("dt") => time_step_study(),
        Some("contact") => linear_against_unilateral_study(),
        Some("probe") => time_step_probe(),
        other => {
            eprintln!("error: the study {other:?} is not one of approach, dt, contact, probe");
            std::process::exit(2);
        }
    }
}

fn approach_length_study() {
    let mut p = plan(&[1, 2, 5], &[1, 2], &[30.0, 75.0, 120.0], &RoadClass::ROUGH, 20);
    let lengths: Vec<f64> =
        std::env::var("APPROACH").map(|s| s.split(',').map(|v| v.parse().unwrap()).collect()).unwrap_or(vec![30.0, 60.0, 100.0, 200.0]);
    let worst = approach_study(&mut p, &lengths, true);
    for (class, abs, rel) in worst {
        println!("{}: last change {abs:.4} ({:.2} %)", class.name(), 100.0 * rel);
    }
}

fn time_step_study() {
    let mut p = plan(&[1, 2, 3, 4, 5], &[1, 2], &[120.0], &[RoadClass::VeryPoor], 20);
    dt_study(&mut p, true);
}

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
