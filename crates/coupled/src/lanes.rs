//! Several crossings in lockstep: the replicates of one design cell share the bridge, the
//! vehicles, the speed and every time step, and differ only in their roads. A system of `lanes`
//! (see `system.rs`) integrates them together, so each mode-shape evaluation serves every lane
//! and the arithmetic of the lanes runs side by side (independent, so the processor overlaps
//! it, and vectorisable). Every lane does exactly the arithmetic of its own single-lane run, so
//! a crossing gives the same bits alone or in any batch (tested in `verify_lanes.rs`).
//!
//! A step is first taken by all lanes at once, with the checks of the tyre modes of
//! `contact.rs` per lane. A lane whose step holds a mode switch is then stepped again from the
//! same state by the single-lane [`Stepper`], which locates the switch; its state and tyre modes
//! are copied back. Under the linear tyre law there are no switches and the step is RK4 on the
//! whole lane-minor state.

use super::contact::{ContactLaw, ContactLog, Contacts, Stepper};
use super::integrate::{Integrator, Rk4};
use super::scratch::Scratch;

/// RK4 of several lanes at once, with a single-lane [`Stepper`] for the steps that switch a tyre.
pub struct LaneStepper {
    law: ContactLaw,
    lanes: usize,
    rk: Rk4,
    k: [Vec<f64>; 4],
    tmp: Vec<f64>,
    y1: Vec<f64>,
    f1: Vec<f64>,
    p1: Vec<f64>,
    lin1: Vec<f64>,
    /// Per lane: f1, p1 and lin1 hold the derivative and forces at its current state.
    cached: Vec<bool>,
    /// Per lane: its state is no longer finite; it is carried along, never stepped alone.
    pub(crate) dead: Vec<bool>,
    /// Per lane: the modes held at the stages, and at the end.
    stages: Vec<bool>,
    end: Vec<bool>,
    any_airborne: Vec<bool>,
    /// One lane's step that switches a tyre, and its state.
    single: Stepper,
    y_single: Vec<f64>,
}

impl LaneStepper {
    /// `dim`: the state length of one lane; `contacts`: the contacts of one lane.
    pub fn new(law: ContactLaw, lanes: usize, dim: usize, contacts: usize) -> Self {
        let v = || vec![0.0; dim * lanes];
        LaneStepper {
            law,
            lanes,
            rk: Rk4::new(dim * lanes),
            k: std::array::from_fn(|_| v()),
            tmp: v(),
            y1: v(),
            f1: v(),
            p1: vec![0.0; contacts * lanes],
            lin1: vec![0.0; contacts * lanes],
            cached: vec![false; lanes],
            dead: vec![false; lanes],
            stages: vec![false; lanes],
            end: vec![false; lanes],
            any_airborne: vec![false; lanes],
            single: Stepper::new(law, dim, contacts),
            y_single: vec![0.0; dim],
        }
    }

    /// Whether each lane's tyre modes agree with its would-be forces after the last evaluation,
    /// within the tolerance, and-ed into `ok` (reset first if `first`): for lane l,
    /// `Stepper::margin(..) >= -1` of the lane alone, decided without the division (so never
    /// true where that is false; where it is false and the margin rounds to -1, the lane is
    /// stepped alone, which gives what the single-lane run gives).
    #[inline(always)]
    fn check(s: &Scratch, tol: &[f64], ok: &mut [bool], first: bool) {
        let nl = ok.len();
        if first {
            ok.fill(true);
        }
        for (c, &tc) in tol.iter().enumerate().filter(|(_, t)| t.is_finite()) {
            let (air, lin) = (&s.airborne[c * nl..(c + 1) * nl], &s.lin[c * nl..(c + 1) * nl]);
            for l in 0..nl {
                let v = if air[l] { -lin[l] } else { lin[l] };
                ok[l] &= v >= -tc;
            }
        }
    }

    /// Advances every lane from t to t_next = t + dt; leaves the contact forces at t in
    /// `s.p_start`. `singles[l]`: lane l's system alone (its road), for the steps that switch a
    /// tyre; `s1` its scratch; `logs[l]`: lane l's contact log.
    #[allow(clippy::too_many_arguments)]
    pub fn step<S: Contacts, T: Contacts>(
        &mut self,
        sys: &S,
        singles: &[T],
        t: f64,
        dt: f64,
        t_next: f64,
        y: &mut [f64],
        s: &mut Scratch,
        s1: &mut Scratch,
        logs: &mut [ContactLog],
    ) {
        super::wide::arch().dispatch(Step { st: self, sys, singles, t, dt, t_next, y, s, s1, logs })
    }

    /// Lane l's step taken again by the single-lane stepper, from the step's start.
    #[allow(clippy::too_many_arguments)]
    fn alone<T: Contacts>(
        &mut self,
        l: usize,
        sys: &T,
        t: f64,
        dt: f64,
        t_next: f64,
        y: &mut [f64],
        s: &mut Scratch,
        s1: &mut Scratch,
        log: &mut ContactLog,
    ) {
        let nl = self.lanes;
        let nc = self.p1.len() / nl;
        for (k, v) in self.y_single.iter_mut().enumerate() {
            *v = y[k * nl + l];
        }
        for c in 0..nc {
            s1.airborne[c] = s.airborne[c * nl + l];
        }
        // The road entries of the scratch belong to the lane last stepped alone.
        s1.road_x.fill(f64::NAN);
        self.single.cached = false;
        self.single.step(sys, t, dt, t_next, &mut self.y_single, s1, log);
        for (k, v) in self.y_single.iter().enumerate() {
            y[k * nl + l] = *v;
        }
        self.cached[l] = self.single.cached;
        for (k, v) in self.single.f1.iter().enumerate() {
            self.f1[k * nl + l] = *v;
        }
        for c in 0..nc {
            s.airborne[c * nl + l] = s1.airborne[c];
            s.p_start[c * nl + l] = s1.p_start[c];
            self.p1[c * nl + l] = self.single.p1[c];
            self.lin1[c * nl + l] = self.single.lin1[c];
        }
    }
}

/// One lockstep step, for [`super::wide::arch`]'s dispatch (see `system.rs`'s `Rhs`).
struct Step<'r, S, T> {
    st: &'r mut LaneStepper,
    sys: &'r S,
    singles: &'r [T],
    t: f64,
    dt: f64,
    t_next: f64,
    y: &'r mut [f64],
    s: &'r mut Scratch,
    s1: &'r mut Scratch,
    logs: &'r mut [ContactLog],
}

impl<S: Contacts, T: Contacts> pulp::WithSimd for Step<'_, S, T> {
    type Output = ();
    /// The step itself ([`LaneStepper::step`]), compiled into each dispatched copy.
    #[inline(always)]
    fn with_simd<V: pulp::Simd>(self, _: V) {
        let Step { st, sys, singles, t, dt, t_next, y, s, s1, logs } = self;
        if st.law == ContactLaw::Linear {
            st.rk.step(sys, t, dt, y, s);
            return;
        }
        let nl = st.lanes;
        let n = y.len();
        let d1 = n / nl;
        let nc = st.p1.len() / nl;
        let tol = sys.tolerance();
        let h = dt;
        // k1: the end of the last step where it is cached (the same numbers), else evaluated.
        // (f1, p1 and lin1 are written again below, so they may take the old buffers.)
        if st.cached.iter().all(|c| *c) {
            std::mem::swap(&mut st.k[0], &mut st.f1);
            std::mem::swap(&mut s.p, &mut st.p1);
            std::mem::swap(&mut s.lin, &mut st.lin1);
        } else {
            sys.rhs(t, y, &mut st.k[0], s);
            for l in (0..nl).filter(|&l| st.cached[l]) {
                for k in 0..d1 {
                    st.k[0][k * nl + l] = st.f1[k * nl + l];
                }
                for c in 0..nc {
                    s.p[c * nl + l] = st.p1[c * nl + l];
                    s.lin[c * nl + l] = st.lin1[c * nl + l];
                }
            }
        }
        s.p_start.copy_from_slice(&s.p);
        for l in 0..nl {
            st.any_airborne[l] = (0..nc).any(|c| s.airborne[c * nl + l]);
        }
        // The trial step of `Stepper::trial`, all lanes at once, from y0 = y (a lane's entries of
        // y change only when its step is done).
        // (Slices, not the vectors: the loops then vectorise.)
        let [k1, k2, k3, k4] = &mut st.k;
        let (k1, k2, k3, k4) = (&mut k1[..n], &mut k2[..n], &mut k3[..n], &mut k4[..n]);
        let (tmp, y0, y1) = (&mut st.tmp[..n], &y[..n], &mut st.y1[..n]);
        for ((v, a), k) in tmp.iter_mut().zip(y0).zip(k1.iter()) {
            *v = a + 0.5 * h * k;
        }
        sys.rhs(t + 0.5 * h, tmp, k2, s);
        LaneStepper::check(s, tol, &mut st.stages, true);
        for ((v, a), k) in tmp.iter_mut().zip(y0).zip(k2.iter()) {
            *v = a + 0.5 * h * k;
        }
        sys.rhs(t + 0.5 * h, tmp, k3, s);
        LaneStepper::check(s, tol, &mut st.stages, false);
        for ((v, a), k) in tmp.iter_mut().zip(y0).zip(k3.iter()) {
            *v = a + h * k;
        }
        sys.rhs(t + h, tmp, k4, s);
        LaneStepper::check(s, tol, &mut st.stages, false);
        for (i, v) in y1.iter_mut().enumerate() {
            *v = y0[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        sys.rhs(t_next, y1, &mut st.f1, s);
        LaneStepper::check(s, tol, &mut st.end, true);
        // The forces at the end are the next step's; the scratch's copies are not read again
        // before the next evaluation.
        std::mem::swap(&mut s.p, &mut st.p1);
        std::mem::swap(&mut s.lin, &mut st.lin1);
        if (0..nl).all(|l| st.dead[l] || (st.stages[l] && st.end[l])) {
            y.copy_from_slice(&st.y1);
            st.cached.fill(true);
            for l in (0..nl).filter(|&l| st.any_airborne[l]) {
                logs[l].airborne_s += logs[l].overlap(t, t_next);
            }
            return;
        }
        for l in 0..nl {
            if st.dead[l] || (st.stages[l] && st.end[l]) {
                for k in 0..d1 {
                    y[k * nl + l] = st.y1[k * nl + l];
                }
                st.cached[l] = true;
                if st.any_airborne[l] {
                    logs[l].airborne_s += logs[l].overlap(t, t_next);
                }
            } else {
                st.alone(l, &singles[l], t, dt, t_next, y, s, s1, &mut logs[l]);
            }
        }
    }
}
