//! The small versions of the convergence studies, asserted with the suite (seconds); the full
//! ones print the README's tables: `cargo run --release --example studies -- approach|dt|contact|probe`.

use crate::common::studies::*;
use repro::road::RoadClass;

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
fn the_default_step_resolves_the_road_at_the_fastest_speed() {
    let mut p = plan(&[1, 2], &[1], &[120.0], &[RoadClass::VeryPoor], 3);
    let worst = dt_study(&mut p, false);
    assert!(worst < 0.005, "max |IM(dt) - IM(dt/4)| = {worst}");
}
