//! Verification of the coupled solver against closed forms and independent solutions.

use std::f64::consts::PI;

use super::bridge::ModalBridge;
use super::integrate::{Integrator, Rk4, System};
use super::run::{crossing, Crossing};
use super::system::Coupled;
use vehicle::{moving_forces, sprung_mass};

pub(super) const L: f64 = 20.0;
pub(super) const EI: f64 = 3.0e10 * 0.35;
pub(super) const MU: f64 = 9000.0;

fn beam(modes: usize, zeta: f64) -> ModalBridge {
    ModalBridge::beam(L, EI, MU, zeta, modes)
}

/// Frýba's series for a constant force P crossing a simply supported beam from rest:
/// each mode xi'' + 2 zeta omega xi' + omega^2 xi = -P a sin(Omega t) while the force is on,
/// free vibration after; downward mid-span deflection at time t.
pub(super) fn fryba(p: f64, v: f64, zeta: f64, modes: usize, t: f64) -> f64 {
    let a = (2.0 / (MU * L)).sqrt();
    let tl = L / v;
    let mut w = 0.0;
    for n in 1..=modes {
        let om = (n as f64 * PI / L).powi(2) * (EI / MU).sqrt();
        let big = n as f64 * PI * v / L;
        let f = -p * a;
        let d = (om * om - big * big).powi(2) + (2.0 * zeta * om * big).powi(2);
        let (pa, pb) = (f * (om * om - big * big) / d, -2.0 * zeta * om * big * f / d);
        let wd = om * (1.0 - zeta * zeta).sqrt();
        let (c1, c2) = (-pb, (zeta * om * (-pb) - pa * big) / wd);
        let q = |t: f64| pa * (big * t).sin() + pb * (big * t).cos() + (-zeta * om * t).exp() * (c1 * (wd * t).cos() + c2 * (wd * t).sin());
        let qd = |t: f64| {
            pa * big * (big * t).cos() - pb * big * (big * t).sin()
                + (-zeta * om * t).exp()
                    * ((-zeta * om) * (c1 * (wd * t).cos() + c2 * (wd * t).sin()) + (-c1 * wd * (wd * t).sin() + c2 * wd * (wd * t).cos()))
        };
        let xi = if t <= tl {
            q(t)
        } else {
            let (q0, v0, tau) = (q(tl), qd(tl), t - tl);
            (-zeta * om * tau).exp() * (q0 * (wd * tau).cos() + (v0 + zeta * om * q0) / wd * (wd * tau).sin())
        };
        w -= a * (n as f64 * PI / 2.0).sin() * xi;
    }
    w
}

#[test]
fn moving_force_matches_frybas_series_undamped_and_damped() {
    let p = 1.0e5;
    let modes = 5;
    let f1 = PI / (2.0 * L * L) * (EI / MU).sqrt();
    for zeta in [0.0, 0.02, 0.05] {
        // alpha = 1 is exact resonance of mode 1 (the undamped series divides by zero there).
        for alpha in [0.05, 0.1, 0.25, 0.5, 0.8, 1.2] {
            // Speed parameter alpha = v / (2 f1 L).
            let v = alpha * 2.0 * f1 * L;
            let b = beam(modes, zeta);
            let force = moving_forces(&[(0.0, p)]);
            let t_max = (modes as f64 * PI / L).powi(2) * (EI / MU).sqrt();
            let dt = 2.0 * PI / t_max / 60.0;
            let c = Crossing {
                bridge: &b,
                vehicles: vec![(&force, 0.0)],
                profile: None,
                speed_m_s: v,
                approach_m: 0.0,
                free_vibration_s: 1.0 / f1,
                dt_s: dt,
                static_correction: false,
                record_history: false,
            };
            let r = crossing(&c).unwrap();
            let t_end = L / v + 1.0 / f1;
            let samples = 200_000;
            let exact = (0..=samples).map(|i| fryba(p, v, zeta, modes, t_end * i as f64 / samples as f64)).fold(f64::NEG_INFINITY, f64::max);
            let err = r.rd_m[0] / exact - 1.0;
            assert!(err.abs() < 0.005, "zeta {zeta}, alpha {alpha}: {} vs {exact} ({:+.3} %)", r.rd_m[0], err * 100.0);
            // The static response is PL^3/48EI.
            assert!((r.rs_m[0] / (p * L.powi(3) / (48.0 * EI)) - 1.0).abs() < 1e-6);
        }
    }
}

/// The same sprung mass on the same beam, written out independently: modes sin(n pi x/L),
/// massless wheel, the mass starting in equilibrium on the rigid approach.
fn sprung_reference(m: f64, k: f64, c: f64, v: f64, modes: usize, approach: f64, t_end: f64, dt: f64) -> f64 {
    let a = (2.0 / (MU * L)).sqrt();
    let om: Vec<f64> = (1..=modes).map(|n| (n as f64 * PI / L).powi(2) * (EI / MU).sqrt()).collect();
    let n = 2 * modes + 2;
    let f = |t: f64, y: &[f64]| -> Vec<f64> {
        let x = -approach + v * t;
        let on = (0.0..=L).contains(&x);
        let (mut w, mut wd) = (0.0, 0.0);
        if on {
            for i in 0..modes {
                let kx = (i + 1) as f64 * PI / L;
                w += a * (kx * x).sin() * y[i];
                wd += a * (kx * x).sin() * y[modes + i] + v * a * kx * (kx * x).cos() * y[i];
            }
        }
        let (z, zd) = (y[2 * modes], y[2 * modes + 1]);
        let p = k * (w - z) + c * (wd - zd);
        let mut d = vec![0.0; n];
        for i in 0..modes {
            d[i] = y[modes + i];
            let kx = (i + 1) as f64 * PI / L;
            d[modes + i] = -om[i] * om[i] * y[i] - if on { p * a * (kx * x).sin() } else { 0.0 };
        }
        d[2 * modes] = zd;
        d[2 * modes + 1] = (p - m * 9.81) / m;
        d
    };
    let mut y = vec![0.0; n];
    y[2 * modes] = -m * 9.81 / k;
    let steps = (t_end / dt).ceil() as usize;
    let mut best = f64::NEG_INFINITY;
    for s in 0..=steps {
        let t = s as f64 * dt;
        let w: f64 = -(0..modes).map(|i| a * ((i + 1) as f64 * PI / 2.0).sin() * y[i]).sum::<f64>();
        best = best.max(w);
        if s == steps {
            break;
        }
        reference_rk4_step(&f, t, dt, &mut y);
    }
    best
}

/// The classical RK4 step written out again, on allocating closures: the independent
/// reference solutions' integrator (not `integrate::Rk4`, which they check).
pub(super) fn reference_rk4_step(f: &dyn Fn(f64, &[f64]) -> Vec<f64>, t: f64, dt: f64, y: &mut [f64]) {
    let k1 = f(t, y);
    let y2: Vec<f64> = y.iter().zip(&k1).map(|(a, b)| a + 0.5 * dt * b).collect();
    let k2 = f(t + 0.5 * dt, &y2);
    let y3: Vec<f64> = y.iter().zip(&k2).map(|(a, b)| a + 0.5 * dt * b).collect();
    let k3 = f(t + 0.5 * dt, &y3);
    let y4: Vec<f64> = y.iter().zip(&k3).map(|(a, b)| a + dt * b).collect();
    let k4 = f(t + dt, &y4);
    for i in 0..y.len() {
        y[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
}

#[test]
fn sprung_mass_matches_an_independent_solution() {
    let (m, k, c) = (20_000.0, 2.0e6, 1.0e4);
    let (modes, v, approach) = (4, 15.0, 5.0);
    let b = beam(modes, 0.0);
    let veh = sprung_mass(m, k, c, 9.81);
    let f1 = b.omega[0] / (2.0 * PI);
    let dt = 2e-4;
    let cr = Crossing {
        bridge: &b,
        vehicles: vec![(&veh, 0.0)],
        profile: None,
        speed_m_s: v,
        approach_m: approach,
        free_vibration_s: 1.0 / f1,
        dt_s: dt,
        static_correction: false,
        record_history: false,
    };
    let r = crossing(&cr).unwrap();
    let t_end = (approach + L) / v + 1.0 / f1;
    let want = sprung_reference(m, k, c, v, modes, approach, t_end, dt / 4.0);
    assert!((r.rd_m[0] / want - 1.0).abs() < 1e-4, "{} vs {want}", r.rd_m[0]);
}

#[test]
fn a_light_stiff_sprung_mass_acts_as_a_moving_force() {
    let (modes, v) = (5, 10.0);
    let b = beam(modes, 0.02);
    let m = 500.0; // 0.3 % of the beam's mass, on a stiff spring
    let veh = sprung_mass(m, 5.0e8, 1.0e4, 9.81);
    let force = moving_forces(&[(0.0, m * 9.81)]);
    let f1 = b.omega[0] / (2.0 * PI);
    let run = |veh| {
        let c = Crossing {
            bridge: &b,
            vehicles: vec![(veh, 0.0)],
            profile: None,
            speed_m_s: v,
            approach_m: 2.0,
            free_vibration_s: 1.0 / f1,
            dt_s: 5e-5,
            static_correction: false,
            record_history: false,
        };
        crossing(&c).unwrap().rd_m[0]
    };
    let (a, bf) = (run(&veh), run(&force));
    assert!((a / bf - 1.0).abs() < 0.01, "sprung {a} vs force {bf}");
}

#[test]
fn the_truck_at_rest_stays_in_equilibrium() {
    let truck = vehicle::hs20().model();
    let b = beam(3, 0.02).with_lines(&[1.1, -1.1]);
    let sys = Coupled::new(&b, &[(&truck, 0.0)], None, 0.0, -60.0).unwrap();
    let mut y = vec![0.0; sys.dim()];
    let (q, _) = truck.equilibrium(&[0.0; 6]);
    y[6..17].copy_from_slice(q.as_slice());
    let start = y.clone();
    let mut s = sys.scratch();
    let mut rk = Rk4::new(sys.dim());
    for n in 0..2000 {
        rk.step(&sys, n as f64 * 1e-3, 1e-3, &mut y, &mut s);
    }
    let drift = y.iter().zip(&start).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(drift < 1e-12, "drift {drift}");
    let total: f64 = s.p_start.iter().sum();
    assert!((total - truck.weight()).abs() < 1e-6 * total, "{total} vs {}", truck.weight());
}

#[test]
fn rk4_on_the_coupled_system_converges_at_fourth_order() {
    let b = beam(3, 0.02);
    let veh = sprung_mass(20_000.0, 2.0e6, 1.0e4, 9.81);
    let state_at = |dt: f64| {
        // On the bridge the whole time (x from 2 to 11.6 m): entering it is a kink in f.
        let sys = Coupled::new(&b, &[(&veh, 0.0)], None, 12.0, 2.0).unwrap();
        let mut y = vec![0.0; sys.dim()];
        y[6] = -20_000.0 * 9.81 / 2.0e6;
        let mut s = sys.scratch();
        let mut rk = Rk4::new(sys.dim());
        let n = (0.8 / dt).round() as usize;
        for i in 0..n {
            rk.step(&sys, i as f64 * dt, dt, &mut y, &mut s);
        }
        y[0]
    };
    let reference = state_at(0.8 / 6400.0);
    let e: Vec<f64> = [100.0, 200.0, 400.0].iter().map(|n| (state_at(0.8 / n) - reference).abs()).collect();
    let (o1, o2) = ((e[0] / e[1]).log2(), (e[1] / e[2]).log2());
    assert!(o1 > 3.5 && o2 > 3.5, "orders {o1:.2} {o2:.2} from errors {e:?}");
}

#[test]
fn a_too_coarse_time_step_is_refused() {
    let b = beam(5, 0.02);
    let force = moving_forces(&[(0.0, 1e5)]);
    let c = Crossing {
        bridge: &b,
        vehicles: vec![(&force, 0.0)],
        profile: None,
        speed_m_s: 10.0,
        approach_m: 0.0,
        free_vibration_s: 0.1,
        dt_s: 0.05,
        static_correction: false,
        record_history: false,
    };
    assert!(matches!(crossing(&c), Err(super::run::CoupledError::TimeStep { .. })));
}

/// Bridge 1 (coarse) as the coupled solver sees it, with lines under both lanes' wheels.
pub(super) fn fe_bridge(cutoff_hz: f64) -> ModalBridge {
    use bridge::eigen::Request;
    use bridge::field::DeckField;
    use bridge::modal::{influence_fields, modes};
    let model = bridge::fixtures::bridge_1(1.2).build().unwrap();
    let r = Request { cutoff_hz, min_modes: 6, max_modes: 200, shift: 0.0, tol: 1e-10 };
    let ms = modes(&model, &r).unwrap();
    let fields: Vec<DeckField> = ms.iter().map(|m| DeckField::from_dofs(&model.mesh, &m.shape)).collect();
    let inf: Vec<DeckField> = influence_fields(&model).unwrap().iter().map(|u| DeckField::from_dofs(&model.mesh, u)).collect();
    let omega = ms.iter().map(|m| m.omega2.sqrt()).collect();
    ModalBridge::from_fields(&model.mesh, omega, vec![0.02; ms.len()], &fields, &inf, &[1.83 + 1.1, 1.83 - 1.1, -1.83 + 1.1, -1.83 - 1.1]).unwrap()
}

fn rough_profile() -> road::Profile {
    use road::{ProfileSpec, Psd};
    let spec = ProfileSpec { psd: Psd { phi_n0: 64e-6, n1: 0.01, n2: 3.0, bands: 500, w: 2.0 }, x0_m: -45.0, spacing_m: 0.05, points: 2000 };
    road::synthesize(&spec, &mut rng::stream(3, "profiles", "verify-rough"))
}

#[test]
fn two_trucks_on_a_symmetric_bridge_give_a_symmetric_response() {
    let b = fe_bridge(60.0);
    let truck = vehicle::hs20().model();
    let p = rough_profile();
    let c = Crossing {
        bridge: &b,
        vehicles: vec![(&truck, 1.83), (&truck, -1.83)],
        profile: Some(&p),
        speed_m_s: 20.0,
        approach_m: 10.0,
        free_vibration_s: 0.1,
        dt_s: 1e-3,
        static_correction: true,
        record_history: false,
    };
    let r = crossing(&c).unwrap();
    for (g, h) in [(0, 4), (1, 3)] {
        assert!((r.rd_m[g] - r.rd_m[h]).abs() < 1e-6 * r.rd_m[g], "girders {} and {}: {} vs {}", g + 1, h + 1, r.rd_m[g], r.rd_m[h]);
        assert!((r.rs_m[g] - r.rs_m[h]).abs() < 1e-9 * r.rs_m[g]);
    }
}

#[test]
fn the_impact_factor_does_not_change_when_modes_are_added() {
    // The default cut-off (50 Hz) against twice and four times that, with the static correction.
    let truck = vehicle::hs20().model();
    let p = rough_profile();
    let im = |cutoff: f64| {
        let b = fe_bridge(cutoff);
        let c = Crossing {
            bridge: &b,
            vehicles: vec![(&truck, 1.83)],
            profile: Some(&p),
            speed_m_s: 25.0,
            approach_m: 10.0,
            free_vibration_s: 0.1,
            dt_s: 4e-4,
            static_correction: true,
            record_history: false,
        };
        let r = crossing(&c).unwrap();
        let g = 3; // girder 4 governs under lane 1
        (r.rd_m[g] - r.rs_m[g]) / r.rs_m[g]
    };
    let (a, b, c) = (im(50.0), im(100.0), im(200.0));
    eprintln!("IM with modes to 50, 100, 200 Hz: {a:.4} {b:.4} {c:.4}");
    // Measured on this coarse mesh at IM ~ 0.7: 0.698, 0.685, 0.683. Converged past 100 Hz; the
    // default cut-off is within ~2 % of it (the paper bridges at their default mesh: < 0.006).
    assert!((b - c).abs() < 0.005, "{a} {b} {c}");
    assert!((a - c).abs() < 0.03 * c.abs(), "{a} {b} {c}");
}
