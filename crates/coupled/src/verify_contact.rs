//! Verification of unilateral contact: a sprung mass thrown off a bump against a closed-form,
//! event-located solution; the same on a flexible beam against an independent fine-step
//! solution; fourth-order convergence through the events; identity with the linear law where
//! no wheel separates; the vehicles-alone approach against the coupled system.

use std::f64::consts::PI;

use super::bridge::ModalBridge;
use super::contact::{ContactLaw, ContactLog, Stepper};
use super::integrate::System;
use super::run::{crossing_with, Crossing, Twins};
use super::system::{Alone, Coupled};
use road::Profile;
use vehicle::sprung_mass;

const G: f64 = 9.81;

/// A cosine bump of height `h` and length `len` from `xb`: (elevation, slope).
fn bump(x: f64, xb: f64, h: f64, len: f64) -> (f64, f64) {
    if x <= xb || x >= xb + len {
        return (0.0, 0.0);
    }
    let a = 2.0 * PI / len;
    (0.5 * h * (1.0 - (a * (x - xb)).cos()), 0.5 * h * a * (a * (x - xb)).sin())
}

fn bump_profile(x0: f64, x1: f64, xb: f64, h: f64, len: f64) -> Profile {
    let dx = 0.002;
    let n = ((x1 - x0) / dx).ceil() as usize + 1;
    let (e, s): (Vec<f64>, Vec<f64>) = (0..n).map(|j| bump(x0 + j as f64 * dx, xb, h, len)).unzip();
    Profile { x0_m: x0, spacing_m: dx, elevation_m: e, slope: s }
}

/// The sprung mass (m, k, c, massless wheel) over the bump at speed v, rigid road, exactly:
/// in contact m z'' + c z' + k z = k u + c u' - m g with u a constant or a cosine in time,
/// solved in closed form (particular + damped homogeneous solution); airborne free flight
/// z = z0 + w0 s - g s^2 / 2. The switches are where P = k (u - z) + c (u' - z') changes
/// sign, found by scanning every 10 us and bisection. Returns the switch times, the largest
/// z, and (z, z') at t_end.
struct Exact {
    m: f64,
    k: f64,
    c: f64,
    v: f64,
    tb: f64,
    tl: f64,
    h: f64,
}

impl Exact {
    fn u(&self, t: f64) -> (f64, f64) {
        let (e, s) = bump(self.v * t, self.v * self.tb, self.h, self.v * self.tl);
        (e, self.v * s)
    }

    /// State at t from (t0, z0, w0), no breakpoint or switch in between.
    fn advance(&self, t0: f64, z0: f64, w0: f64, contact: bool, t: f64) -> (f64, f64) {
        let s = t - t0;
        if !contact {
            return (z0 + w0 * s - 0.5 * G * s * s, w0 - G * s);
        }
        let (m, k, c) = (self.m, self.k, self.c);
        let on_bump = t0 >= self.tb - 1e-15 && t0 < self.tb + self.tl - 1e-15;
        // Forcing A0 + A1 cos(W tau) + B1 sin(W tau), tau = t - tb.
        let om_b = 2.0 * PI / self.tl;
        let (a0, a1, b1) = if on_bump { (k * self.h / 2.0 - m * G, -k * self.h / 2.0, c * self.h * om_b / 2.0) } else { (-m * G, 0.0, 0.0) };
        let det = (k - m * om_b * om_b).powi(2) + (c * om_b).powi(2);
        let cc = ((k - m * om_b * om_b) * a1 - c * om_b * b1) / det;
        let dd = ((k - m * om_b * om_b) * b1 + c * om_b * a1) / det;
        let zp = |t: f64| {
            let tau = t - self.tb;
            (a0 / k + cc * (om_b * tau).cos() + dd * (om_b * tau).sin(), om_b * (-cc * (om_b * tau).sin() + dd * (om_b * tau).cos()))
        };
        let w = (k / m).sqrt();
        let zeta = c / (2.0 * (k * m).sqrt());
        let wd = w * (1.0 - zeta * zeta).sqrt();
        let (p0, pd0) = zp(t0);
        let (a, b) = (z0 - p0, 0.0);
        let b = b + (w0 - pd0 + zeta * w * a) / wd;
        let ex = (-zeta * w * s).exp();
        let (cs, sn) = ((wd * s).cos(), (wd * s).sin());
        let e = ex * (a * cs + b * sn);
        let ed = ex * (-zeta * w * (a * cs + b * sn) + wd * (-a * sn + b * cs));
        let (p, pd) = zp(t);
        (p + e, pd + ed)
    }

    fn force(&self, t: f64, z: f64, w: f64) -> f64 {
        let (u, ud) = self.u(t);
        self.k * (u - z) + self.c * (ud - w)
    }

    fn solve(&self, t_end: f64) -> (Vec<(f64, bool)>, f64, (f64, f64)) {
        let (mut t0, mut z0, mut w0, mut contact) = (0.0, -self.m * G / self.k, 0.0, true);
        let mut events = Vec::new();
        let mut zmax = z0;
        let breaks = [self.tb, self.tb + self.tl, t_end];
        let scan = 1e-5;
        for &tb in &breaks {
            let mut t = t0;
            while t < tb {
                let tn = (t + scan).min(tb);
                let (z, w) = self.advance(t0, z0, w0, contact, tn);
                let p = self.force(tn, z, w);
                if (contact && p < 0.0) || (!contact && p > 0.0) {
                    let (mut a, mut b) = (t, tn);
                    for _ in 0..80 {
                        let mid = 0.5 * (a + b);
                        let (z, w) = self.advance(t0, z0, w0, contact, mid);
                        let p = self.force(mid, z, w);
                        if (contact && p < 0.0) || (!contact && p > 0.0) {
                            b = mid;
                        } else {
                            a = mid;
                        }
                    }
                    let (z, w) = self.advance(t0, z0, w0, contact, b);
                    if !contact && w0 > 0.0 {
                        zmax = zmax.max(z0 + w0 * w0 / (2.0 * G));
                    }
                    (t0, z0, w0) = (b, z, w);
                    contact = !contact;
                    events.push((b, !contact));
                    t = b;
                    continue;
                }
                zmax = zmax.max(z);
                t = tn;
            }
            let (z, w) = self.advance(t0, z0, w0, contact, tb);
            (t0, z0, w0) = (tb, z, w);
        }
        (events, zmax, (z0, w0))
    }
}

/// The sprung mass of the closed form, through the crossing's own machinery (the vehicle
/// alone on the approach, RK4 with event-located switches): switch times, largest z, final
/// (z, z').
fn numeric(e: &Exact, dt: f64, t_end: f64) -> (Vec<(f64, bool)>, f64, (f64, f64)) {
    let b = ModalBridge::beam(20.0, 1e10, 9000.0, 0.02, 2);
    let veh = sprung_mass(e.m, e.k, e.c, G);
    let x0 = -100.0;
    let p = bump_profile(x0 - 1.0, x0 + e.v * t_end + 1.0, x0 + e.v * e.tb, e.h, e.v * e.tl);
    let sys = Coupled::new(&b, &[(&veh, 0.0)], Some(&p), e.v, x0).unwrap();
    let alone = Alone(&sys);
    let mut y = vec![-e.m * G / e.k, 0.0];
    let mut s = alone.scratch();
    let mut st = Stepper::new(ContactLaw::Unilateral, 2, 1);
    let mut log = ContactLog::new((0.0, f64::INFINITY));
    let steps = (t_end / dt).round() as usize;
    let mut zmax = y[0];
    for n in 0..steps {
        st.step(&alone, n as f64 * dt, dt, (n + 1) as f64 * dt, &mut y, &mut s, &mut log);
        zmax = zmax.max(y[0]);
    }
    assert_eq!(log.unresolved_steps, 0);
    (log.events.iter().map(|(t, _, l)| (*t, *l)).collect(), zmax, (y[0], y[1]))
}

fn thrown() -> Exact {
    // 3.2 Hz, 5 % damping; an 8 cm bump 2 m long at 20 m/s: thrown up, several bounces.
    Exact { m: 2000.0, k: 8e5, c: 4000.0, v: 20.0, tb: 0.1, tl: 0.1, h: 0.08 }
}

#[test]
fn a_sprung_mass_thrown_off_a_bump_matches_the_closed_form() {
    let e = thrown();
    let t_end = 1.5;
    let (ev, zmax, _) = e.solve(t_end);
    assert!(ev.len() >= 2 && ev[0].1 && !ev[1].1, "the bump must throw the mass: {ev:?}");
    let (nev, nzmax, _) = numeric(&e, 1e-3, t_end);
    assert_eq!(ev.len(), nev.len(), "switches: exact {ev:?}, numeric {nev:?}");
    let z_static = -e.m * G / e.k;
    let peak_err = (nzmax - z_static) / (zmax - z_static) - 1.0;
    let landing = ev.iter().zip(&nev).filter(|(a, _)| !a.1).map(|(a, b)| (b.0 / a.0 - 1.0).abs()).fold(0.0, f64::max);
    let any = ev.iter().zip(&nev).map(|(a, b)| (b.0 - a.0).abs()).fold(0.0, f64::max);
    eprintln!("{} switches {ev:?}; peak rise {:.6} m, relative error {peak_err:.2e}; landing times within {landing:.2e} (relative), every switch within {any:.2e} s", ev.len(), zmax - z_static);
    assert!(peak_err.abs() < 0.005 && landing < 0.005, "peak {peak_err:e}, landing {landing:e}");
    // Far tighter than the 0.5 % asked (the peak is sampled at the steps: g dt^2 / 8).
    assert!(peak_err.abs() < 1e-4 && any < 1e-5, "peak {peak_err:e}, switch times {any:e} s");
}

#[test]
fn event_located_steps_converge_at_fourth_order() {
    // The bump's ends (kinks in u'') fall on step boundaries for every dt here; the contact
    // switches do not, and are located inside the steps.
    let e = thrown();
    let t_end = 1.2;
    let (ev, _, (z, w)) = e.solve(t_end);
    assert!(ev.len() >= 3);
    let err = |dt: f64| {
        let (nev, _, (nz, nw)) = numeric(&e, dt, t_end);
        assert_eq!(nev.len(), ev.len());
        ((nz - z).abs() / 0.05).max((nw - w).abs() / 1.0)
    };
    let dts = [2e-3, 1e-3, 5e-4, 2.5e-4];
    let errs: Vec<f64> = dts.iter().map(|d| err(*d)).collect();
    let orders: Vec<f64> = errs.windows(2).map(|p| (p[0] / p[1]).log2()).collect();
    eprintln!("{} switches; errors {errs:?} at dt {dts:?}: orders {orders:.2?}", ev.len());
    // Measured: errors 8.8e-8, 6.3e-9, 4.0e-10 at 2, 1, 0.5 ms (orders 3.81, 3.98).
    assert!(orders.iter().all(|o| *o > 3.6), "orders {orders:?} from errors {errs:?}");
}

/// The sprung mass over a bump on a simply supported beam, written out independently: modes
/// sin(n pi x / L), massless wheel, P = max(0, P_lin) evaluated in every stage (no event
/// location) at a very fine step. Returns the largest downward mid-span deflection and the
/// landing times (sign changes of P_lin from negative to positive, interpolated).
#[allow(clippy::too_many_arguments)]
fn beam_reference(
    m: f64,
    k: f64,
    c: f64,
    v: f64,
    ei: f64,
    mu: f64,
    span: f64,
    modes: usize,
    approach: f64,
    xb: f64,
    hb: f64,
    lb: f64,
    t_end: f64,
    dt: f64,
) -> (f64, Vec<f64>) {
    let a = (2.0 / (mu * span)).sqrt();
    let om: Vec<f64> = (1..=modes).map(|n| (n as f64 * PI / span).powi(2) * (ei / mu).sqrt()).collect();
    let n = 2 * modes + 2;
    let plin = |t: f64, y: &[f64]| -> (f64, bool, f64) {
        let x = -approach + v * t;
        let on = (0.0..=span).contains(&x);
        let (r, rp) = bump(x, xb, hb, lb);
        let (mut w, mut wd) = (r, v * rp);
        if on {
            for i in 0..modes {
                let kx = (i + 1) as f64 * PI / span;
                w += a * (kx * x).sin() * y[i];
                wd += a * (kx * x).sin() * y[modes + i] + v * a * kx * (kx * x).cos() * y[i];
            }
        }
        (k * (w - y[2 * modes]) + c * (wd - y[2 * modes + 1]), on, x)
    };
    let f = |t: f64, y: &[f64]| -> Vec<f64> {
        let (pl, on, x) = plin(t, y);
        let p = pl.max(0.0);
        let mut d = vec![0.0; n];
        for i in 0..modes {
            d[i] = y[modes + i];
            let kx = (i + 1) as f64 * PI / span;
            d[modes + i] = -om[i] * om[i] * y[i] - if on { p * a * (kx * x).sin() } else { 0.0 };
        }
        d[2 * modes] = y[2 * modes + 1];
        d[2 * modes + 1] = (p - m * G) / m;
        d
    };
    let mut y = vec![0.0; n];
    y[2 * modes] = -m * G / k;
    let steps = (t_end / dt).ceil() as usize;
    let mut best = f64::NEG_INFINITY;
    let mut landings = Vec::new();
    let mut prev = plin(0.0, &y).0;
    for s in 0..steps {
        let t = s as f64 * dt;
        super::verify::reference_rk4_step(&f, t, dt, &mut y);
        let w: f64 = -(0..modes).map(|i| a * ((i + 1) as f64 * PI / 2.0).sin() * y[i]).sum::<f64>();
        best = best.max(w);
        let p = plin(t + dt, &y).0;
        if prev < 0.0 && p >= 0.0 {
            landings.push(t + dt * (-prev / (p - prev)));
        }
        prev = p;
    }
    (best, landings)
}

#[test]
fn a_sprung_mass_thrown_off_a_bump_on_a_beam_matches_an_independent_solution() {
    let (span, ei, mu, modes) = (20.0, 3.0e10 * 0.35, 9000.0, 4);
    let (m, k, c, v, approach) = (4000.0, 1.6e6, 8000.0, 20.0, 5.0);
    let (xb, hb, lb) = (4.0, 0.06, 2.0);
    let b = ModalBridge::beam(span, ei, mu, 0.0, modes);
    let veh = sprung_mass(m, k, c, G);
    let f1 = b.omega[0] / (2.0 * PI);
    let p = bump_profile(-approach - 1.0, span + 30.0, xb, hb, lb);
    let cr = Crossing {
        bridge: &b,
        vehicles: vec![(&veh, 0.0)],
        profile: Some(&p),
        speed_m_s: v,
        approach_m: approach,
        free_vibration_s: 1.0 / f1,
        dt_s: 2e-4,
        static_correction: false,
        record_history: false,
    };
    let r = crossing_with(&cr, ContactLaw::Unilateral).unwrap();
    let t_end = (approach + span) / v + 1.0 / f1;
    let (want, landings) = beam_reference(m, k, c, v, ei, mu, span, modes, approach, xb, hb, lb, t_end, 2e-6);
    let got: Vec<f64> = r.contact_events.iter().filter(|e| !e.2).map(|e| e.0).collect();
    assert!(!landings.is_empty() && r.separations > 0, "the bump must throw the mass ({} separations)", r.separations);
    assert_eq!(got.len(), landings.len(), "landings: {got:?} vs {landings:?}");
    let peak = r.rd_m[0] / want - 1.0;
    let land = got.iter().zip(&landings).map(|(a, b)| (a / b - 1.0).abs()).fold(0.0, f64::max);
    eprintln!("peak mid-span deflection {:.4e} m vs {want:.4e} ({:+.2e}); {} landings, within {land:.2e} (relative); airborne {:.1} % of the time on the bridge", r.rd_m[0], peak, got.len(), 100.0 * r.airborne_fraction);
    assert!(peak.abs() < 0.005 && land < 0.005, "peak {peak:e}, landing {land:e}");
    assert!(r.min_tyre_force_n == 0.0 && r.liftoff);
}

fn gentle_profile(phi: f64) -> Profile {
    use road::{ProfileSpec, Psd};
    let spec = ProfileSpec { psd: Psd { phi_n0: phi, n1: 0.01, n2: 3.0, bands: 500, w: 2.0 }, x0_m: -45.0, spacing_m: 0.05, points: 2000 };
    road::synthesize(&spec, &mut rng::stream(3, "profiles", "verify-gentle"))
}

#[test]
fn unilateral_equals_linear_bit_for_bit_where_no_wheel_separates() {
    let truck = vehicle::hs20().model();
    let b = ModalBridge::beam(20.0, 3.0e10 * 0.35, 9000.0, 0.02, 3).with_lines(&[1.1, -1.1]);
    let p = gentle_profile(4e-6);
    let cr = Crossing {
        bridge: &b,
        vehicles: vec![(&truck, 0.0)],
        profile: Some(&p),
        speed_m_s: 25.0,
        approach_m: 20.0,
        free_vibration_s: 0.2,
        dt_s: 2e-3,
        static_correction: true,
        record_history: true,
    };
    let u = crossing_with(&cr, ContactLaw::Unilateral).unwrap();
    let l = crossing_with(&cr, ContactLaw::Linear).unwrap();
    assert!(!u.liftoff && !l.liftoff && u.separations == 0 && u.contact_events.is_empty(), "a wheel separated: min force {}", l.min_tyre_force_n);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&u.rd_m), bits(&l.rd_m));
    assert_eq!(u.min_tyre_force_n.to_bits(), l.min_tyre_force_n.to_bits());
    let (hu, hl) = (u.history.unwrap(), l.history.unwrap());
    for (a, b) in hu.tyre_force_n.iter().zip(&hl.tyre_force_n).chain(hu.deflection_m.iter().zip(&hl.deflection_m)) {
        assert_eq!(bits(a), bits(b));
    }
}

#[test]
fn on_a_very_poor_road_the_tyres_never_pull() {
    let truck = vehicle::hs20().model();
    let b = ModalBridge::beam(20.0, 3.0e10 * 0.35, 9000.0, 0.02, 3).with_lines(&[1.1, -1.1]);
    let p = gentle_profile(256e-6);
    let cr = Crossing {
        bridge: &b,
        vehicles: vec![(&truck, 0.0)],
        profile: Some(&p),
        speed_m_s: 33.3,
        approach_m: 20.0,
        free_vibration_s: 0.2,
        dt_s: 2e-3,
        static_correction: true,
        record_history: true,
    };
    let u = crossing_with(&cr, ContactLaw::Unilateral).unwrap();
    let l = crossing_with(&cr, ContactLaw::Linear).unwrap();
    eprintln!(
        "very poor: linear min {:.0} N, airborne {:.3}, {} separations; unilateral airborne {:.3}, {} separations",
        l.min_tyre_force_n, l.airborne_fraction, l.separations, u.airborne_fraction, u.separations
    );
    assert!(l.min_tyre_force_n < 0.0 && u.separations > 0 && u.liftoff);
    assert_eq!(u.min_tyre_force_n, 0.0);
    let h = u.history.unwrap();
    let worst = h.tyre_force_n.iter().flatten().fold(f64::INFINITY, |a, p| a.min(*p));
    // Within the mode tolerance (1e-8 m x k, under 0.04 N) of zero.
    assert!(worst > -0.04, "a tyre pulled with {worst} N");
}

#[test]
fn the_vehicles_alone_equal_the_coupled_system_before_the_bridge() {
    let truck = vehicle::hs20().model();
    let b = ModalBridge::beam(20.0, 3.0e10 * 0.35, 9000.0, 0.02, 3).with_lines(&[1.1, -1.1]);
    let p = gentle_profile(256e-6);
    let sys = Coupled::new(&b, &[(&truck, 0.0)], Some(&p), 30.0, -40.0).unwrap();
    let alone = Alone(&sys);
    let m = 2 * b.modes();
    let mut y = vec![0.0; sys.dim()];
    let (q, _) = truck.equilibrium(&[0.0; 6]);
    y[m..m + 11].copy_from_slice(q.as_slice());
    let mut ya = y[m..].to_vec();
    let (mut s, mut sa) = (sys.scratch(), sys.scratch());
    let (mut st, mut sta) = (Stepper::new(ContactLaw::Unilateral, sys.dim(), 6), Stepper::new(ContactLaw::Unilateral, alone.dim(), 6));
    let (mut log, mut loga) = (ContactLog::new((0.0, 10.0)), ContactLog::new((0.0, 10.0)));
    let dt = 2e-3;
    // 1.2 s at 30 m/s: the front axle stops 4 m before the bridge; wheels lift off on the way.
    for n in 0..600 {
        let (t, tn) = (n as f64 * dt, (n + 1) as f64 * dt);
        st.step(&sys, t, dt, tn, &mut y, &mut s, &mut log);
        sta.step(&alone, t, dt, tn, &mut ya, &mut sa, &mut loga);
    }
    assert!(loga.separations > 0, "the test should include lift-offs");
    assert!(y[..m].iter().all(|v| *v == 0.0), "the bridge moved");
    assert_eq!(y[m..].iter().map(|v| v.to_bits()).collect::<Vec<_>>(), ya.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
    assert_eq!(log.events, loga.events);
}

#[test]
fn twin_vehicles_integrated_once_equal_the_full_approach() {
    // Load Case II: two trucks side by side on one profile. The approach integrates one and
    // copies it (Twins); integrating both must give the same bits, tyre modes and events.
    let truck = vehicle::hs20().model();
    let b = ModalBridge::beam(20.0, 3.0e10 * 0.35, 9000.0, 0.02, 3).with_lines(&[1.1, -1.1, 4.7, 2.5]);
    let p = gentle_profile(256e-6);
    let vehicles = [(&truck, 0.0), (&truck, 3.6)];
    let full = Coupled::new(&b, &vehicles, Some(&p), 30.0, -40.0).unwrap();
    let twins = Twins::of(&vehicles);
    assert_eq!(twins.lead.len(), 1);
    let lead = Coupled::new(&b, &twins.lead, Some(&p), 30.0, -40.0).unwrap();
    let (af, al) = (Alone(&full), Alone(&lead));
    let (q, _) = truck.equilibrium(&[0.0; 6]);
    let mut yf = vec![0.0; af.dim()];
    yf[..11].copy_from_slice(q.as_slice());
    yf[22..33].copy_from_slice(q.as_slice());
    let mut yl = yf[..22].to_vec();
    let (mut sf, mut sl) = (full.scratch(), lead.scratch());
    let (mut stf, mut stl) = (Stepper::new(ContactLaw::Unilateral, af.dim(), 12), Stepper::new(ContactLaw::Unilateral, al.dim(), 6));
    let (mut logf, mut logl) = (ContactLog::new((0.0, 10.0)), ContactLog::new((0.0, 10.0)));
    let dt = 2e-3;
    for n in 0..600 {
        let (t, tn) = (n as f64 * dt, (n + 1) as f64 * dt);
        stf.step(&af, t, dt, tn, &mut yf, &mut sf, &mut logf);
        stl.step(&al, t, dt, tn, &mut yl, &mut sl, &mut logl);
    }
    assert!(logl.separations > 0, "the test should include lift-offs");
    let (mut y, mut s, mut log) = (vec![f64::NAN; af.dim()], full.scratch(), ContactLog::new((0.0, 10.0)));
    twins.expand(&lead, &full, &yl, &mut y, &sl, &mut s, &[logl], std::slice::from_mut(&mut log));
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&y), bits(&yf));
    assert_eq!(s.airborne, sf.airborne);
    assert_eq!(bits(&s.p_start), bits(&sf.p_start));
    assert_eq!(log.events, logf.events);
    assert_eq!((log.separations, log.airborne_s.to_bits()), (logf.separations, logf.airborne_s.to_bits()));
}
