//! Crossings integrated together (lanes) against the same crossings run alone: bit for bit,
//! with tyres lifting off in some lanes and not in others, two trucks side by side, both tyre
//! laws; and a lane that blows up fails alone.

use super::bridge::ModalBridge;
use super::contact::ContactLaw;
use super::run::{crossing_lanes, crossing_with, Crossing, CrossingResult};
use road::{Profile, ProfileSpec, Psd};

fn profile(phi: f64, seed: &str) -> Profile {
    let spec = ProfileSpec { psd: Psd { phi_n0: phi, n1: 0.01, n2: 3.0, bands: 500, w: 2.0 }, x0_m: -45.0, spacing_m: 0.05, points: 2000 };
    road::synthesize(&spec, &mut rng::stream(7, "profiles", seed))
}

fn bits(r: &CrossingResult) -> Vec<u64> {
    let mut v: Vec<u64> = r.rd_m.iter().chain(&r.rs_m).chain(&r.rs_modal_m).map(|x| x.to_bits()).collect();
    v.extend([r.min_tyre_force_n.to_bits(), r.airborne_fraction.to_bits(), r.separations as u64, r.steps as u64, r.liftoff as u64]);
    v.extend(r.contact_events.iter().flat_map(|e| [e.0.to_bits(), e.1 as u64, e.2 as u64]));
    v
}

fn crossing<'a>(b: &'a ModalBridge, vehicles: Vec<(&'a vehicle::VehicleModel, f64)>) -> Crossing<'a> {
    Crossing {
        bridge: b,
        vehicles,
        profile: None,
        speed_m_s: 25.0,
        approach_m: 30.0,
        free_vibration_s: 0.3,
        dt_s: 2e-3,
        static_correction: true,
        record_history: false,
    }
}

#[test]
fn crossings_in_lanes_equal_each_crossing_alone_bit_for_bit() {
    let truck = vehicle::hs20().model();
    let b = ModalBridge::beam(20.0, 3.0e10 * 0.35, 9000.0, 0.02, 3).with_lines(&[1.1, -1.1, 4.7, 2.5]);
    // From smooth (no wheel leaves the road) to very poor (wheels lift off on the approach and
    // on the bridge).
    let roads: Vec<Profile> =
        [2e-6, 1024e-6, 16e-6, 4096e-6, 256e-6].iter().enumerate().map(|(i, phi)| profile(*phi, &format!("lane-{i}"))).collect();
    let lanes: Vec<Option<&Profile>> = roads.iter().map(Some).collect();
    for vehicles in [vec![(&truck, 0.0)], vec![(&truck, 0.0), (&truck, 3.6)]] {
        for law in [ContactLaw::Unilateral, ContactLaw::Linear] {
            let c = crossing(&b, vehicles.clone());
            let (together, work) = crossing_lanes(&c, &lanes, law).unwrap();
            assert_eq!((work.crossings, together.len()), (roads.len(), roads.len()));
            let mut lifted = 0;
            for (p, t) in roads.iter().zip(&together) {
                let alone = crossing_with(&Crossing { profile: Some(p), ..crossing(&b, vehicles.clone()) }, law).unwrap();
                let t = t.as_ref().unwrap();
                assert_eq!(bits(t), bits(&alone), "{} trucks, {law:?}", vehicles.len());
                lifted += alone.liftoff as usize;
            }
            // The batch must mix lanes that switch tyres with lanes that do not.
            assert!(lifted > 0 && lifted < roads.len(), "{lifted} of {} lanes lifted off", roads.len());
        }
    }
}

#[test]
fn a_lane_that_blows_up_fails_alone() {
    let truck = vehicle::hs20().model();
    let b = ModalBridge::beam(20.0, 3.0e10 * 0.35, 9000.0, 0.02, 3).with_lines(&[1.1, -1.1]);
    let good = profile(256e-6, "good");
    let mut bad = good.clone();
    bad.elevation_m[600] = f64::NAN;
    let c = crossing(&b, vec![(&truck, 0.0)]);
    let (rs, _) = crossing_lanes(&c, &[Some(&good), Some(&bad), Some(&good)], ContactLaw::Unilateral).unwrap();
    let alone = crossing_with(&Crossing { profile: Some(&good), ..crossing(&b, vec![(&truck, 0.0)]) }, ContactLaw::Unilateral).unwrap();
    assert!(matches!(rs[1], Err(super::run::CoupledError::Diverged { .. })), "{:?}", rs[1]);
    for r in [&rs[0], &rs[2]] {
        assert_eq!(bits(r.as_ref().unwrap()), bits(&alone));
    }
}

#[test]
fn the_wide_build_of_the_equations_gives_the_baseline_build_s_bits() {
    use super::integrate::System;
    use super::system::{Alone, Coupled};
    let truck = vehicle::hs20().model();
    let b = ModalBridge::beam(20.0, 3.0e10 * 0.35, 9000.0, 0.02, 3).with_lines(&[1.1, -1.1, 4.7, 2.5]);
    let roads: Vec<Profile> = (0..7).map(|i| profile(256e-6, &format!("wide-{i}"))).collect();
    let lanes: Vec<Option<&Profile>> = roads.iter().map(Some).collect();
    let sys = Coupled::lanes(&b, &[(&truck, 0.0), (&truck, 3.6)], lanes, 25.0, -10.0).unwrap();
    // A state of no particular meaning, every entry different.
    let y: Vec<f64> = (0..sys.dim()).map(|i| 1e-2 * ((i * 7919 % 1009) as f64 / 504.5 - 1.0)).collect();
    let (mut s1, mut s2) = (sys.scratch(), sys.scratch());
    for (i, a) in s1.airborne.iter_mut().enumerate() {
        *a = i % 5 == 0;
    }
    s2.airborne.clone_from(&s1.airborne);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    // With the front axle 10.4 m onto the bridge: wheels on and off it.
    let (mut d1, mut d2) = (vec![0.0; sys.dim()], vec![0.0; sys.dim()]);
    sys.rhs(0.83, &y, &mut d1, &mut s1);
    sys.coupled_rhs::<false>(0.83, &y, &mut d2, &mut s2);
    assert_eq!(bits(&d1), bits(&d2));
    assert_eq!((bits(&s1.p), bits(&s1.lin)), (bits(&s2.p), bits(&s2.lin)));
    let alone = Alone(&sys);
    let ya = &y[..alone.dim()];
    let (mut a1, mut a2) = (vec![0.0; alone.dim()], vec![0.0; alone.dim()]);
    alone.rhs(0.1, ya, &mut a1, &mut s1);
    sys.alone_rhs::<false>(0.1, ya, &mut a2, &mut s2);
    assert_eq!(bits(&a1), bits(&a2));
    // Where the processor has AVX2 the dispatched copy is the wide one (else both are the
    // baseline and this test compares a build with itself).
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
        assert!(matches!(super::wide::arch(), pulp::Arch::V3(_)), "{:?}", super::wide::arch());
    }
}
