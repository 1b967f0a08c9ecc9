//! Unilateral tyre contact: P = max(0, k delta + c delta'), with the kink located in time.
//!
//! A tyre cannot pull. While the would-be force P_lin = k (u - a.q) + c (u' - a.q') is negative
//! the wheel is airborne: P = 0, and the surface under it (road or bridge) gets nothing.
//!
//! The right-hand side is continuous but has a kink where P_lin = 0, and an RK4 step across a
//! kink loses two orders. So each tyre has a mode (in contact: P = P_lin, airborne: P = 0) that
//! stays fixed within a step; inside a step both laws are smooth and RK4 keeps its order. After
//! each step the modes are checked against the would-be forces at the stages and at the end: a
//! contact whose P_lin fell below -tol, or an airborne wheel whose P_lin rose above tol, means
//! an event inside the step. Its time is then located:
//! 1. on the step's cubic Hermite dense output (y_n, f_n, y_n+1, f_n+1), a first estimate;
//! 2. on the true RK4 map theta -> y(t_n + theta) (a sub-step of length theta from y_n), by a
//!    safeguarded Illinois iteration, until the smallest normalised margin lies in [-tol, 0].
//!
//! The step is then split there: RK4 to the event, the crossing tyres switch mode, RK4 on to
//! the end of the step (further events in the rest are found the same way). The result is
//! fourth order in dt (tested in `verify_contact.rs`). Without separation the steps are exactly
//! those of the linear law, so both give identical bytes.
//!
//! tol = 1e-8 m x k_c per tyre: forces within it of zero count as zero.

use super::integrate::{Integrator, Rk4, System};
pub use super::law::ContactLaw;
use super::scratch::Scratch;

/// A system whose contacts have modes in `Scratch::airborne` and would-be forces in
/// `Scratch::lin` after each evaluation.
pub trait Contacts: System<Scratch = Scratch> {
    /// Per contact: the force tolerance of the mode check, N (infinite: never switches).
    fn tolerance(&self) -> &[f64];
}

/// What the contacts did, over a time window (the vehicles on the bridge).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ContactLog {
    pub window: (f64, f64),
    /// Time inside the window with at least one wheel airborne, s.
    pub airborne_s: f64,
    /// Lift-offs inside the window.
    pub separations: usize,
    /// Every switch: (time, contact, true for a lift-off, false for a landing).
    pub events: Vec<(f64, usize, bool)>,
    /// Steps in which the event search gave up (more than `MAX_EVENTS` switches).
    pub unresolved_steps: usize,
}

impl ContactLog {
    pub fn new(window: (f64, f64)) -> Self {
        ContactLog { window, ..Default::default() }
    }

    pub(crate) fn overlap(&self, a: f64, b: f64) -> f64 {
        (b.min(self.window.1) - a.max(self.window.0)).max(0.0)
    }

    pub(crate) fn inside(&self, t: f64) -> bool {
        t >= self.window.0 && t <= self.window.1
    }
}

/// Switches allowed inside one step before the step is accepted as it is.
const MAX_EVENTS: usize = 64;

/// RK4 with event-located mode switches (or plain RK4 under the linear law).
pub struct Stepper {
    law: ContactLaw,
    /// The classical step, used as it is under linear contact.
    rk: Rk4,
    k: [Vec<f64>; 4],
    tmp: Vec<f64>,
    y0: Vec<f64>,
    y1: Vec<f64>,
    pub(crate) f1: Vec<f64>,
    /// f1, p1 and lin1 hold the derivative, forces and would-be forces at the current state.
    pub(crate) cached: bool,
    pub(crate) p1: Vec<f64>,
    pub(crate) lin1: Vec<f64>,
    lin0: Vec<f64>,
    dense: Vec<f64>,
    ddense: Vec<f64>,
}

impl Stepper {
    pub fn new(law: ContactLaw, dim: usize, contacts: usize) -> Self {
        let v = || vec![0.0; dim];
        Stepper {
            law,
            rk: Rk4::new(dim),
            k: std::array::from_fn(|_| v()),
            tmp: v(),
            y0: v(),
            y1: v(),
            f1: v(),
            cached: false,
            p1: vec![0.0; contacts],
            lin1: vec![0.0; contacts],
            lin0: vec![0.0; contacts],
            dense: v(),
            ddense: v(),
        }
    }

    /// Advances y from t to t_next = t + dt (t_next given, so a grid time is exact); leaves
    /// the contact forces at t in `s.p_start`.
    pub fn step<S: Contacts>(&mut self, sys: &S, t: f64, dt: f64, t_next: f64, y: &mut [f64], s: &mut Scratch, log: &mut ContactLog) {
        match self.law {
            ContactLaw::Linear => self.linear(sys, t, dt, y, s),
            ContactLaw::Unilateral => self.unilateral(sys, t, dt, t_next, y, s, log),
        }
    }

    /// The classical RK4 step (the system leaves the forces at t in `s.p_start`).
    fn linear<S: Contacts>(&mut self, sys: &S, t: f64, dt: f64, y: &mut [f64], s: &mut Scratch) {
        self.rk.step(sys, t, dt, y, s);
    }

    /// Smallest normalised margin of the modes after the last evaluation (< -1: inconsistent).
    fn margin(s: &Scratch, tol: &[f64]) -> f64 {
        let mut m = f64::INFINITY;
        for c in 0..tol.len() {
            if tol[c].is_finite() {
                let v = if s.airborne[c] { -s.lin[c] } else { s.lin[c] } / tol[c];
                m = m.min(v);
            }
        }
        m
    }

    /// One RK4 sub-step of length h from (ta, y0) with k1 = self.k[0], into self.y1, and the
    /// evaluation at its end (time t_end) into f1, p1, lin1. Returns the smallest margin seen
    /// at the stages and at the end.
    fn trial<S: Contacts>(&mut self, sys: &S, ta: f64, h: f64, t_end: f64, s: &mut Scratch) -> (f64, f64) {
        let tol = sys.tolerance();
        let [k1, k2, k3, k4] = &mut self.k;
        let (tmp, y0, y1) = (&mut self.tmp, &self.y0, &mut self.y1);
        let n = y0.len();
        for i in 0..n {
            tmp[i] = y0[i] + 0.5 * h * k1[i];
        }
        sys.rhs(ta + 0.5 * h, tmp, k2, s);
        let mut stages = Self::margin(s, tol);
        for i in 0..n {
            tmp[i] = y0[i] + 0.5 * h * k2[i];
        }
        sys.rhs(ta + 0.5 * h, tmp, k3, s);
        stages = stages.min(Self::margin(s, tol));
        for i in 0..n {
            tmp[i] = y0[i] + h * k3[i];
        }
        sys.rhs(ta + h, tmp, k4, s);
        stages = stages.min(Self::margin(s, tol));
        for i in 0..n {
            y1[i] = y0[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        sys.rhs(t_end, y1, &mut self.f1, s);
        self.p1.copy_from_slice(&s.p);
        self.lin1.copy_from_slice(&s.lin);
        (stages, Self::margin(s, tol))
    }

    /// The margin on the cubic Hermite dense output of the last trial (length h) at theta.
    fn dense_margin<S: Contacts>(&mut self, sys: &S, ta: f64, h: f64, theta: f64, s: &mut Scratch) -> f64 {
        let u = theta / h;
        let (h00, h10, h01, h11) =
            (1.0 - 3.0 * u * u + 2.0 * u * u * u, u - 2.0 * u * u + u * u * u, 3.0 * u * u - 2.0 * u * u * u, u * u * u - u * u);
        for i in 0..self.y0.len() {
            self.dense[i] = h00 * self.y0[i] + h10 * h * self.k[0][i] + h01 * self.y1[i] + h11 * h * self.f1[i];
        }
        sys.rhs(ta + theta, &self.dense, &mut self.ddense, s);
        Self::margin(s, sys.tolerance())
    }

    #[allow(clippy::too_many_arguments)]
    fn unilateral<S: Contacts>(&mut self, sys: &S, t: f64, dt: f64, t_next: f64, y: &mut [f64], s: &mut Scratch, log: &mut ContactLog) {
        let tol = sys.tolerance();
        let mut ta = t;
        let mut first = true;
        let mut events = 0;
        loop {
            let h = if first { dt } else { t_next - ta };
            self.y0.copy_from_slice(y);
            if self.cached {
                self.k[0].copy_from_slice(&self.f1);
                s.p.copy_from_slice(&self.p1);
                s.lin.copy_from_slice(&self.lin1);
            } else {
                let k1 = &mut self.k[0];
                sys.rhs(ta, y, k1, s);
            }
            if first {
                s.p_start.copy_from_slice(&s.p);
            }
            self.lin0.copy_from_slice(&s.lin);
            let start = Self::margin(s, tol);
            let any_airborne = s.airborne.iter().any(|a| *a);
            let (stages, end) = self.trial(sys, ta, h, t_next, s);
            if (stages >= -1.0 && end >= -1.0) || events >= MAX_EVENTS {
                if events >= MAX_EVENTS {
                    log.unresolved_steps += 1;
                }
                return self.accept(y, ta, t_next, any_airborne, log);
            }
            // An event inside [ta, t_next]: bracket it on the real map.
            let g = |m: f64| m + 0.5;
            let (a, ga) = (0.0, g(start));
            if ga <= 0.0 {
                // A contact already at its switching point: switch it now, no sub-step.
                s.lin.copy_from_slice(&self.lin0);
                self.switch(ta, s, tol, log, false);
                self.cached = false;
                events += 1;
                first = false;
                continue;
            }
            let (mut b, mut gb) = (h, g(end));
            let mut guess = None;
            if gb > -0.5 {
                // Only a stage was inconsistent: look on the dense output for where.
                let mut found = None;
                for q in [0.25, 0.5, 0.75] {
                    if self.dense_margin(sys, ta, h, q * h, s) < -1.0 {
                        found = Some(q * h);
                        break;
                    }
                }
                let Some(th) = found else { return self.accept(y, ta, t_next, any_airborne, log) };
                let (_, m) = self.trial(sys, ta, th, ta + th, s);
                if m >= -1.0 {
                    // A graze within tolerance: keep the step.
                    self.trial(sys, ta, h, t_next, s);
                    return self.accept(y, ta, t_next, any_airborne, log);
                }
                (b, gb) = (th, g(m));
            } else {
                // First estimate on the dense output (regula falsi, a few iterations).
                let (mut da, mut dga, mut db, mut dgb) = (a, ga, b, gb);
                for _ in 0..8 {
                    let x = db - dgb * (db - da) / (dgb - dga);
                    let gx = g(self.dense_margin(sys, ta, h, x, s));
                    if gx > 0.0 {
                        (da, dga) = (x, gx);
                    } else {
                        (db, dgb) = (x, gx);
                    }
                    if gx.abs() < 0.5 {
                        break;
                    }
                }
                guess = Some(if dga.abs() < dgb.abs() { da } else { db });
            }
            // Illinois on theta -> margin(RK4 sub-step of length theta).
            let (mut a, mut ga) = (a, ga);
            let mut side = 0;
            let mut theta = b;
            for it in 0..60 {
                let x = match (it, guess) {
                    (0, Some(x)) if x > a && x < b => x,
                    _ => b - gb * (b - a) / (gb - ga),
                };
                let x = if x > a && x < b { x } else { 0.5 * (a + b) };
                let (_, m) = self.trial(sys, ta, x, ta + x, s);
                let gx = g(m);
                theta = x;
                if gx.abs() <= 0.5 {
                    break;
                }
                if gx > 0.0 {
                    (a, ga) = (x, gx);
                    if side == 1 {
                        gb *= 0.5;
                    }
                    side = 1;
                } else {
                    (b, gb) = (x, gx);
                    if side == -1 {
                        ga *= 0.5;
                    }
                    side = -1;
                }
                if b - a <= 1e-14 * (1.0 + ta.abs()) {
                    // Converged in time: take the far side, where the margin has crossed.
                    if theta != b {
                        self.trial(sys, ta, b, ta + b, s);
                        theta = b;
                    }
                    break;
                }
            }
            // Accept the sub-step to the event and switch the tyres that crossed.
            self.accept(y, ta, ta + theta, any_airborne, log);
            ta += theta;
            s.lin.copy_from_slice(&self.lin1);
            self.switch(ta, s, tol, log, true);
            self.cached = false;
            events += 1;
            first = false;
            if t_next - ta <= 1e-12 * dt {
                return;
            }
        }
    }

    /// Takes the trial's end state; logs the sub-step [ta, tb].
    fn accept(&mut self, y: &mut [f64], ta: f64, tb: f64, any_airborne: bool, log: &mut ContactLog) {
        y.copy_from_slice(&self.y1);
        self.cached = true;
        if any_airborne {
            log.airborne_s += log.overlap(ta, tb);
        }
    }

    /// Switches every tyre whose margin (in `s.lin`) is negative (or, if `crossed_only` is
    /// false, below half the tolerance).
    fn switch(&mut self, t: f64, s: &mut Scratch, tol: &[f64], log: &mut ContactLog, crossed_only: bool) {
        let limit = if crossed_only { 0.0 } else { -0.5 };
        for c in 0..tol.len() {
            if !tol[c].is_finite() {
                continue;
            }
            let m = if s.airborne[c] { -s.lin[c] } else { s.lin[c] } / tol[c];
            if m < limit {
                s.airborne[c] = !s.airborne[c];
                let lifted = s.airborne[c];
                log.events.push((t, c, lifted));
                if lifted && log.inside(t) {
                    log.separations += 1;
                }
            }
        }
    }
}
