//! An independent integrator for the linear tyre law: Newmark's average-acceleration method
//! (gamma = 1/2, beta = 1/4) on the second-order form of Eq. (7), as a cross-check of the RK4
//! solver (`run.rs`). No stage calls it; the tests below compare it with closed forms and RK4.
//!
//! Unknowns x = [xi (m modes), then per vehicle q (n_v)]; with linear contact
//! (P_c = k_c (u_c - a_c.q) + c_c (u_c' - a_c.q'), may be negative) the system is linear but
//! time-varying:
//!
//! M x'' + C(t) x' + K(t) x = F(t),  M = diag(I, M_v),                       (N1)
//!
//! from xi'' + 2 eta omega xi' + omega^2 xi = -sum_c P_c phi(x_c) and
//! M_v q'' + C_v q' + K_v q = F_G + sum_c P_c a_c (Eq. 7). With phi_c = phi(x_c), phi'_c its
//! slope, r, r' the road under the contact and h_c = [phi_c; -a_c] (the contact's load shape),
//!
//! P_c = kv_c.x + cv_c.x' + f_c,  kv_c = [k phi_c + c v phi'_c; -k a_c],
//!       cv_c = [c phi_c; -c a_c],  f_c = k r + c v r'                         (N2)
//!
//! (a constant force: kv = cv = 0, f = p), so C = C_0 + sum_c h_c cv_c^T,
//! K = K_0 + sum_c h_c kv_c^T and F = F_G - sum_c h_c f_c. The step (t_n -> t_n+1):
//!
//! x_n+1 = x_n + dt x'_n + dt^2/4 (x''_n + x''_n+1),  x'_n+1 = x'_n + dt/2 (x''_n + x''_n+1), (N3)
//! (M + dt/2 C + dt^2/4 K) x''_n+1 = F - C (x'_n + dt/2 x''_n) - K (x_n + dt x'_n + dt^2/4 x''_n),
//!
//! C, K, F at t_n+1, solved densely (LU) every step.

use nalgebra::{DMatrix, DVector};

use super::bridge::ModalBridge;
use super::run::{check_step, peak, CoupledError, Crossing};
use super::system::{road_at, SystemError};
use vehicle::ContactKind;

/// What a Newmark crossing gives: the measure the study uses.
#[derive(Debug, Clone, PartialEq)]
pub struct NewmarkResult {
    /// Per girder, the largest downward mid-span deflection (R_d of Eq. 8), m.
    pub rd_m: Vec<f64>,
    /// [girder][step] downward mid-span deflection, if the crossing asks for its history.
    pub deflection_m: Option<Vec<Vec<f64>>>,
    pub steps: usize,
}

/// One contact: position behind the front contact, its line, and its law.
struct Wheel {
    x_m: f64,
    line: usize,
    /// Tyre (k, c, a over the whole x, zero on the modes), or a constant force p.
    tyre: Option<(f64, f64, DVector<f64>)>,
    p: f64,
}

/// The contact terms of (N2) at one time: per contact (h, kv, cv, f).
type Terms = Vec<(DVector<f64>, DVector<f64>, DVector<f64>, f64)>;

struct Model<'a> {
    bridge: &'a ModalBridge,
    wheels: Vec<Wheel>,
    m: DMatrix<f64>,
    c0: DMatrix<f64>,
    k0: DMatrix<f64>,
    fg: DVector<f64>,
}

impl Model<'_> {
    /// The contact terms (N2) with the front contact at x_front (speed and road: the crossing).
    fn terms(&self, c: &Crossing, x_front: f64) -> Terms {
        let (b, n, nm) = (self.bridge, self.m.nrows(), self.bridge.modes());
        let (mut f, mut df) = (vec![0.0; nm], vec![0.0; nm]);
        self.wheels
            .iter()
            .map(|w| {
                let x = x_front + w.x_m;
                if !b.lines[w.line].1.eval(x, &mut f, &mut df) {
                    f.iter_mut().chain(df.iter_mut()).for_each(|v| *v = 0.0);
                }
                let (mut h, mut kv, mut cv) = (DVector::zeros(n), DVector::zeros(n), DVector::zeros(n));
                h.rows_mut(0, nm).copy_from_slice(&f);
                match &w.tyre {
                    Some((k, cc, a)) => {
                        h -= a;
                        for i in 0..nm {
                            kv[i] = k * f[i] + cc * c.speed_m_s * df[i];
                            cv[i] = cc * f[i];
                        }
                        kv -= a * *k;
                        cv -= a * *cc;
                        let (r, rp) = road_at(c.profile, x);
                        (h, kv, cv, k * r + cc * c.speed_m_s * rp)
                    }
                    None => (h, kv, cv, w.p),
                }
            })
            .collect()
    }

    /// C(t), K(t), F(t) of (N1) from the contact terms.
    fn matrices(&self, terms: &Terms) -> (DMatrix<f64>, DMatrix<f64>, DVector<f64>) {
        let (mut c, mut k, mut f) = (self.c0.clone(), self.k0.clone(), self.fg.clone());
        for (h, kv, cv, f0) in terms {
            c += h * cv.transpose();
            k += h * kv.transpose();
            f -= h * *f0;
        }
        (c, k, f)
    }
}

/// The same crossing as [`super::run::crossing_with`] under `ContactLaw::Linear` (same vehicles,
/// start in static equilibrium `approach_m` before the bridge, same end time, same peak
/// measure, with the static correction if asked), integrated by Newmark's method (N3).
pub fn crossing(c: &Crossing) -> Result<NewmarkResult, CoupledError> {
    let b = c.bridge;
    let nm = b.modes();
    check_step(b, &c.vehicles, c.dt_s)?;
    let n = nm + c.vehicles.iter().map(|(v, _)| v.dofs()).sum::<usize>();
    let (mut m, mut c0, mut k0, mut fg) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n), DMatrix::zeros(n, n), DVector::zeros(n));
    let x0 = -c.approach_m;
    let mut x = DVector::zeros(n);
    let mut wheels = Vec::new();
    for i in 0..nm {
        m[(i, i)] = 1.0;
        c0[(i, i)] = 2.0 * b.eta[i] * b.omega[i];
        k0[(i, i)] = b.omega[i] * b.omega[i];
    }
    let mut off = nm;
    for (v, y) in &c.vehicles {
        let nv = v.dofs();
        m.view_mut((off, off), (nv, nv)).copy_from(&v.mass);
        c0.view_mut((off, off), (nv, nv)).copy_from(&v.damping);
        k0.view_mut((off, off), (nv, nv)).copy_from(&v.stiffness);
        fg.rows_mut(off, nv).copy_from(&v.gravity);
        // Static equilibrium on the approach (the bridge at rest).
        let u: Vec<f64> = v.contacts.iter().map(|ct| road_at(c.profile, x0 + ct.x_m).0).collect();
        x.rows_mut(off, nv).copy_from(&v.equilibrium(&u).0);
        for ct in &v.contacts {
            let line = b.line_at(y + ct.y_m).ok_or(SystemError::NoLine { y_m: y + ct.y_m })?;
            let (tyre, p) = match &ct.kind {
                ContactKind::Tyre { k, c, a } => {
                    let mut full = DVector::zeros(n);
                    full.rows_mut(off, nv).copy_from(a);
                    (Some((*k, *c, full)), 0.0)
                }
                ContactKind::Force { p } => (None, *p),
            };
            wheels.push(Wheel { x_m: ct.x_m, line, tyre, p });
        }
        off += nv;
    }
    let model = Model { bridge: b, wheels, m, c0, k0, fg };
    let steps = (c.duration_s() / c.dt_s).ceil() as usize;
    let dt = c.dt_s;
    let g = b.girder_phi.len();
    let mut xd = DVector::zeros(n);
    // x''_0 from (N1) at t = 0.
    let terms = model.terms(c, x0);
    let (cm, km, f) = model.matrices(&terms);
    let mut xdd = model.m.clone().lu().solve(&(f - &cm * &xd - &km * &x)).ok_or(CoupledError::Diverged { t_s: 0.0 })?;
    let mut terms = Some(terms);
    let (mut rd, mut last) = (vec![f64::NEG_INFINITY; g], vec![[f64::NAN; 2]; g]);
    let mut hist = c.record_history.then(|| vec![Vec::with_capacity(steps + 1); g]);
    let (mut inf, mut dinf) = (vec![0.0; g], vec![0.0; g]);
    for step in 0..=steps {
        let x_front = x0 + c.speed_m_s * step as f64 * dt;
        let terms_n = terms.take().unwrap_or_else(|| model.terms(c, x_front));
        // The sample: deflection = -sum_i phi_ig xi_i (run.rs), plus the truncated modes'
        // static response to the contact forces (N2) if asked.
        let mut now: Vec<f64> = (0..g).map(|k| -(0..nm).map(|i| b.girder_phi[k][i] * x[i]).sum::<f64>()).collect();
        if c.static_correction && step < steps {
            for (w, (_, kv, cv, f0)) in model.wheels.iter().zip(&terms_n) {
                let p = kv.dot(&x) + cv.dot(&xd) + f0;
                if b.residual[w.line].eval(x_front + w.x_m, &mut inf, &mut dinf) {
                    for k in 0..g {
                        now[k] += p * inf[k];
                    }
                }
            }
        }
        peak(&mut rd, &mut last, &now);
        if let Some(h) = hist.as_mut() {
            for k in 0..g {
                h[k].push(now[k]);
            }
        }
        if step == steps {
            break;
        }
        // (N3) at t_n+1.
        let terms1 = model.terms(c, x_front + c.speed_m_s * dt);
        let (cm, km, f) = model.matrices(&terms1);
        let pred_v = &xd + &xdd * (dt / 2.0);
        let pred_x = &x + &xd * dt + &xdd * (dt * dt / 4.0);
        let eff = &model.m + &cm * (dt / 2.0) + &km * (dt * dt / 4.0);
        let t1 = (step + 1) as f64 * dt;
        let a1 = eff.lu().solve(&(f - &cm * &pred_v - &km * &pred_x)).ok_or(CoupledError::Diverged { t_s: t1 })?;
        x = pred_x + &a1 * (dt * dt / 4.0);
        xd = pred_v + &a1 * (dt / 2.0);
        xdd = a1;
        terms = Some(terms1);
        if !x.iter().all(|v| v.is_finite()) {
            return Err(CoupledError::Diverged { t_s: t1 });
        }
    }
    Ok(NewmarkResult { rd_m: rd, deflection_m: hist, steps })
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use super::super::law::ContactLaw;
    use super::super::run::{crossing_with, Crossing};
    use super::super::verify::{fryba, EI, L, MU};
    use super::*;
    use road::Profile;
    use vehicle::moving_forces;

    fn sci(e: &[f64]) -> String {
        e.iter().map(|v| format!("{v:.3e}")).collect::<Vec<_>>().join(", ")
    }

    fn orders(e: &[f64]) -> Vec<f64> {
        e.windows(2).map(|p| (p[0] / p[1]).log2()).collect()
    }

    #[test]
    fn a_moving_force_matches_frybas_series_at_second_order() {
        let (p, modes, alpha) = (1.0e5, 5, 0.5);
        let f1 = PI / (2.0 * L * L) * (EI / MU).sqrt();
        let v = alpha * 2.0 * f1 * L;
        let force = moving_forces(&[(0.0, p)]);
        for zeta in [0.0, 0.02] {
            let b = ModalBridge::beam(L, EI, MU, zeta, modes);
            // dt = (L / v) / N: the force leaves the beam on a step.
            let ns = [1024.0, 2048.0, 4096.0, 8192.0];
            let (mut hist_err, mut peak_err) = (Vec::new(), Vec::new());
            let t_end = L / v + 1.0 / f1;
            // The exact peak: the largest of 200 000 samples, refined by golden sections.
            let samples = 200_000;
            let h = t_end / samples as f64;
            let i = (0..=samples).max_by(|a, b| fryba(p, v, zeta, modes, *a as f64 * h).total_cmp(&fryba(p, v, zeta, modes, *b as f64 * h))).unwrap();
            let (mut lo, mut hi) = ((i as f64 - 1.0) * h, (i as f64 + 1.0) * h);
            for _ in 0..100 {
                let (a, c) = (hi - 0.618 * (hi - lo), lo + 0.618 * (hi - lo));
                if fryba(p, v, zeta, modes, a) < fryba(p, v, zeta, modes, c) {
                    lo = a
                } else {
                    hi = c
                }
            }
            let exact = fryba(p, v, zeta, modes, 0.5 * (lo + hi));
            for n in ns {
                let dt = L / v / n;
                let c = Crossing {
                    bridge: &b,
                    vehicles: vec![(&force, 0.0)],
                    profile: None,
                    speed_m_s: v,
                    approach_m: 0.0,
                    free_vibration_s: 1.0 / f1,
                    dt_s: dt,
                    static_correction: false,
                    record_history: true,
                };
                let r = crossing(&c).unwrap();
                let w = &r.deflection_m.as_ref().unwrap()[0];
                let e = w.iter().enumerate().map(|(j, wj)| (wj - fryba(p, v, zeta, modes, j as f64 * dt)).abs()).fold(0.0, f64::max);
                hist_err.push(e / exact);
                peak_err.push(r.rd_m[0] / exact - 1.0);
            }
            let (oh, op) = (orders(&hist_err), orders(&peak_err.iter().map(|e| e.abs()).collect::<Vec<_>>()));
            eprintln!(
                "zeta {zeta}: history errors [{}] (orders {oh:.3?}); peak errors [{}] (orders {op:.3?}), exact peak {exact:.6e} m",
                sci(&hist_err),
                sci(&peak_err)
            );
            // Measured (dt = 230 to 29 us): history errors 1.4e-4 .. 2.2e-6 (zeta 0), 2.7e-5 ..
            // 4.3e-7 (zeta 0.02), orders 1.96-2.00; peak errors -2.4e-5 .. -3.6e-7, orders 2.00-2.06.
            assert!(oh.iter().all(|o| (o - 2.0).abs() < 0.1), "history orders {oh:?} from {hist_err:?}");
            assert!(op.iter().all(|o| (o - 2.0).abs() < 0.3), "peak orders {op:?} from {peak_err:?}");
            assert!(peak_err[3].abs() < 1e-6, "{peak_err:?}");
        }
    }

    fn rough_profile() -> Profile {
        use road::{ProfileSpec, Psd};
        let spec = ProfileSpec { psd: Psd { phi_n0: 64e-6, n1: 0.01, n2: 3.0, bands: 500, w: 2.0 }, x0_m: -45.0, spacing_m: 0.05, points: 2000 };
        road::synthesize(&spec, &mut rng::stream(3, "profiles", "verify-newmark"))
    }

    /// Newmark at dt0, dt0/2, dt0/4 and RK4 (linear law) at dt0/16 and dt0/32 on one crossing:
    /// relative peak differences and history differences (at Newmark's steps) of the governing
    /// girder (RK4's largest R_d), the extrapolated difference, and RK4's own step error.
    fn against_rk4(
        b: &ModalBridge,
        vehicles: Vec<(&vehicle::VehicleModel, f64)>,
        p: &Profile,
        speed: f64,
        dt0: f64,
    ) -> (Vec<f64>, Vec<f64>, f64, f64) {
        let cr = |dt: f64| Crossing {
            bridge: b,
            vehicles: vehicles.clone(),
            profile: Some(p),
            speed_m_s: speed,
            approach_m: 20.0,
            free_vibration_s: 0.2,
            dt_s: dt,
            static_correction: true,
            record_history: true,
        };
        let (rk, rk2) = (crossing_with(&cr(dt0 / 16.0), ContactLaw::Linear).unwrap(), crossing_with(&cr(dt0 / 32.0), ContactLaw::Linear).unwrap());
        let girder = (0..rk.rd_m.len()).max_by(|a, b| rk.rd_m[*a].total_cmp(&rk.rd_m[*b])).unwrap();
        let reference = rk.rd_m[girder];
        let rk_spread = rk2.rd_m[girder] / reference - 1.0;
        let hrk = &rk.history.as_ref().unwrap().deflection_m[girder];
        let (mut peak, mut hist, mut rd) = (Vec::new(), Vec::new(), Vec::new());
        for k in 0..3 {
            let r = crossing(&cr(dt0 / f64::from(1 << k))).unwrap();
            let w = &r.deflection_m.as_ref().unwrap()[girder];
            let stride = 16 >> k;
            let e = w.iter().enumerate().filter(|(j, _)| j * stride < hrk.len()).map(|(j, wj)| (wj - hrk[j * stride]).abs()).fold(0.0, f64::max);
            hist.push(e / reference);
            peak.push(r.rd_m[girder] / reference - 1.0);
            rd.push(r.rd_m[girder]);
        }
        // Richardson's extrapolation of the Newmark peaks (order 2).
        let richardson = (rd[2] + (rd[2] - rd[1]) / 3.0) / reference - 1.0;
        (peak, hist, richardson, rk_spread)
    }

    #[test]
    fn an_hs20_on_a_rough_road_agrees_with_rk4_at_second_order() {
        let truck = vehicle::hs20().model();
        let b = ModalBridge::beam(L, EI, MU, 0.02, 3).with_lines(&[1.1, -1.1]);
        let p = rough_profile();
        let (peak, hist, richardson, rk_spread) = against_rk4(&b, vec![(&truck, 0.0)], &p, 20.0, 1e-3);
        let (op, oh) = (orders(&peak.iter().map(|e| e.abs()).collect::<Vec<_>>()), orders(&hist));
        eprintln!("HS20 on a beam: Newmark peak - RK4 at dt 1, 0.5, 0.25 ms: [{}] (orders {op:.3?}); history [{}] (orders {oh:.3?}); Richardson {richardson:.2e}; RK4 dt/16 vs dt/32 {rk_spread:.2e}", sci(&peak), sci(&hist));
        assert!(oh.iter().all(|o| (o - 2.0).abs() < 0.3), "history orders {oh:?} from {hist:?}");
        assert!(op.iter().all(|o| (o - 2.0).abs() < 0.5), "peak orders {op:?} from {peak:?}");
        // Measured: 2.4e-4, 6.0e-5, 1.5e-5 (orders 1.97, 2.00); history 7.1e-4, 1.8e-4, 4.4e-5;
        // extrapolated 5e-8, RK4's own step error 5e-11. Newmark tends to RK4's answer: the
        // extrapolated peak is within 1e-6 (20 times the measured), 15 times under the error at dt/4.
        assert!(richardson.abs() < 1e-6, "Richardson {richardson:e} vs {peak:?}");
        assert!(peak[2].abs() < 1e-4, "{peak:?}");
    }

    #[test]
    fn two_hs20s_on_a_finite_element_bridge_agree_with_rk4() {
        // Bridge 1's coarse mesh (modes to 60 Hz), Load Case II, with the static correction.
        let b = super::super::verify::fe_bridge(60.0);
        let truck = vehicle::hs20().model();
        let p = rough_profile();
        let (peak, hist, richardson, rk_spread) = against_rk4(&b, vec![(&truck, 1.83), (&truck, -1.83)], &p, 20.0, 1e-3);
        let (op, oh) = (orders(&peak.iter().map(|e| e.abs()).collect::<Vec<_>>()), orders(&hist));
        eprintln!("two HS20 on bridge 1 ({} modes): Newmark peak - RK4 at dt 1, 0.5, 0.25 ms: [{}] (orders {op:.3?}); history [{}] (orders {oh:.3?}); Richardson {richardson:.2e}; RK4 dt/16 vs dt/32 {rk_spread:.2e}", b.modes(), sci(&peak), sci(&hist));
        // Measured (16 modes, the highest at 60 Hz): peak -8.0e-3, -2.0e-3, -5.1e-4 (orders 1.99,
        // 2.00); history 2.9e-2, 7.3e-3, 1.8e-3; extrapolated -7.2e-7, RK4's own step error 2.6e-7.
        assert!(oh.iter().chain(&op).all(|o| (o - 2.0).abs() < 0.3), "orders {oh:?} {op:?} from {hist:?} {peak:?}");
        assert!(richardson.abs() < 3e-6 && peak[2].abs() < 1e-3, "Richardson {richardson:e}, peaks {peak:?}");
    }
}
