//! One crossing: the driver that owns time, stopping and recording (argmin's `Executor`).
//!
//! The vehicles start in static equilibrium on the (rough, rigid) approach with the front
//! contact `approach_m` before the bridge, cross at constant speed, and the run ends
//! `free_vibration_s` after the last contact leaves the bridge. Recorded: the largest
//! downward mid-span deflection of every girder (R_d of Eq. 8), the smallest tyre force, and
//! optionally the whole history. R_s of Eq. (8) is the largest static mid-span deflection of
//! every girder as the static contact forces move across, from the static influence fields
//! (full stiffness), and also from the modes (to show the modal truncation).
//!
//! While no contact is on the bridge, the bridge is at rest (it starts at rest, and nothing
//! loads it), so the vehicles are integrated alone ([`Alone`]): the same arithmetic, without the
//! modal coordinates, until the step whose end would bring the front contact onto the bridge.
//! A long approach then costs little. The tyre statistics (smallest force, lift-off, airborne
//! time, separations) are taken while some contact is on the bridge, [t_on, t_off].

use thiserror::Error;

use super::bridge::ModalBridge;
use super::contact::{ContactLaw, ContactLog};
use super::integrate::System;
use super::lanes::LaneStepper;
use super::system::{Alone, Coupled, Scratch, SystemError};
use road::Profile;
use vehicle::VehicleModel;

#[derive(Debug, Clone, Error, PartialEq)]
pub enum CoupledError {
    #[error("time step {dt_s} s is too coarse for the highest frequency in the system, {f_max_hz:.1} Hz ({what}): it must be at most {limit_s:.3e} s (8 steps per period)")]
    TimeStep { dt_s: f64, f_max_hz: f64, what: String, limit_s: f64 },
    #[error("the solution blew up (non-finite state) at t = {t_s:.4} s")]
    Diverged { t_s: f64 },
    #[error(transparent)]
    Setup(#[from] SystemError),
}

pub struct Crossing<'a> {
    pub bridge: &'a ModalBridge,
    /// Vehicles, each with the lateral position of its centre line; all move together.
    pub vehicles: Vec<(&'a VehicleModel, f64)>,
    pub profile: Option<&'a Profile>,
    pub speed_m_s: f64,
    pub approach_m: f64,
    pub free_vibration_s: f64,
    pub dt_s: f64,
    /// Add the static response of the truncated modes to the instantaneous contact forces
    /// (mode-acceleration method): u_g += sum_c P_c [I_g(x_c) - sum_i phi_ig phi_i(x_c) / omega_i^2].
    pub static_correction: bool,
    pub record_history: bool,
}

impl Crossing<'_> {
    /// From the start `approach_m` before the bridge until `free_vibration_s` after the last
    /// contact leaves it, s.
    pub fn duration_s(&self) -> f64 {
        let length = self.vehicles.iter().map(|(v, _)| v.length_m()).fold(0.0, f64::max);
        duration_s(self.approach_m, self.bridge.span_m, length, self.speed_m_s, self.free_vibration_s)
    }
}

/// How long a crossing runs: from the front axle `approach_m` before the bridge until
/// `free_vibration_s` after the rear axle (`length_m` behind) leaves the span, s. The run and
/// the checks that bound its cost before any work (`repro_plan::limits`, `repro simulate`)
/// both use it.
pub fn duration_s(approach_m: f64, span_m: f64, length_m: f64, speed_m_s: f64, free_vibration_s: f64) -> f64 {
    (approach_m + span_m + length_m) / speed_m_s + free_vibration_s
}

/// The RK4 steps of a crossing of `duration_s` at step `dt_s` (the run's own count).
pub fn steps(duration_s: f64, dt_s: f64) -> f64 {
    (duration_s / dt_s).ceil()
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct History {
    pub t_s: Vec<f64>,
    pub x_front_m: Vec<f64>,
    /// [girder][step], downward positive.
    pub deflection_m: Vec<Vec<f64>>,
    /// [girder][step]: the static deflection with the vehicles at that position.
    pub static_m: Vec<Vec<f64>>,
    /// [contact][step].
    pub tyre_force_n: Vec<Vec<f64>>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct CrossingResult {
    pub rd_m: Vec<f64>,
    pub rs_m: Vec<f64>,
    pub rs_modal_m: Vec<f64>,
    /// Smallest tyre force while some contact is on the bridge (>= 0 under unilateral contact).
    pub min_tyre_force_n: f64,
    /// Some wheel left the road (unilateral: lifted off; linear: would have pulled) while some
    /// contact was on the bridge.
    pub liftoff: bool,
    /// Time with at least one wheel airborne (linear: pulling) over the time some contact is
    /// on the bridge.
    pub airborne_fraction: f64,
    /// Lift-offs (linear: sign changes of a tyre force to pulling, at the steps) on the bridge.
    pub separations: usize,
    /// Every switch of a tyre's mode (unilateral): (time, contact, lift-off or landing).
    pub contact_events: Vec<(f64, usize, bool)>,
    pub steps: usize,
    pub history: Option<History>,
}

/// The vehicles of a crossing grouped by model: off the bridge, vehicles of the same model
/// have identical states (the same start, the same road under every wheel), so the approach
/// integrates the first of each model (`lead`) and [`Twins::expand`] copies it to the others
/// when the bridge joins. The arithmetic of each lead vehicle is that of the full system, so the
/// result is the same to the bit (tested).
pub(super) struct Twins<'a> {
    pub(super) lead: Vec<(&'a VehicleModel, f64)>,
    /// Per vehicle, its lead's index.
    of_vehicle: Vec<usize>,
    /// Per contact of the full system, the lead system's contact.
    of_contact: Vec<usize>,
}

impl<'a> Twins<'a> {
    pub(super) fn of(vehicles: &[(&'a VehicleModel, f64)]) -> Twins<'a> {
        let (mut lead, mut of_vehicle, mut of_contact) = (Vec::new(), Vec::new(), Vec::new());
        let mut first_contact: Vec<usize> = Vec::new();
        for (v, y) in vehicles {
            let li = match lead.iter().position(|(l, _): &(&VehicleModel, f64)| *l == *v) {
                Some(li) => li,
                None => {
                    first_contact.push(lead.iter().map(|(l, _): &(&VehicleModel, f64)| l.contacts.len()).sum());
                    lead.push((*v, *y));
                    lead.len() - 1
                }
            };
            of_vehicle.push(li);
            of_contact.extend((0..v.contacts.len()).map(|k| first_contact[li] + k));
        }
        Twins { lead, of_vehicle, of_contact }
    }

    /// The full system's contact forces from the lead system's (`lanes` lanes each).
    fn forces(&self, lead: &[f64], full: &mut [f64], lanes: usize) {
        for (c, &lc) in self.of_contact.iter().enumerate() {
            full[c * lanes..(c + 1) * lanes].copy_from_slice(&lead[lc * lanes..(lc + 1) * lanes]);
        }
    }

    /// Hands the approach over to the full system: every vehicle takes its lead's state and
    /// tyre modes, and the lead's contact events are logged for every twin (in time order), lane
    /// by lane.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn expand(
        &self,
        lead: &Coupled,
        full: &Coupled,
        y_lead: &[f64],
        y_full: &mut [f64],
        s_lead: &Scratch,
        s_full: &mut Scratch,
        logs_lead: &[ContactLog],
        logs: &mut [ContactLog],
    ) {
        let nl = full.lane_count();
        let m2 = 2 * full.bridge.modes();
        for (v, &li) in full.vehicles.iter().zip(&self.of_vehicle) {
            let (from, to) = ((lead.vehicles[li].offset - m2) * nl, (v.offset - m2) * nl);
            y_full[to..to + 2 * v.n * nl].copy_from_slice(&y_lead[from..from + 2 * v.n * nl]);
        }
        for (c, &lc) in self.of_contact.iter().enumerate() {
            s_full.airborne[c * nl..(c + 1) * nl].copy_from_slice(&s_lead.airborne[lc * nl..(lc + 1) * nl]);
        }
        self.forces(&s_lead.p_start, &mut s_full.p_start, nl);
        for (log_lead, log) in logs_lead.iter().zip(logs.iter_mut()) {
            let mut events: Vec<(f64, usize, bool)> = Vec::new();
            for &(t, l, lifted) in &log_lead.events {
                for (g, _) in self.of_contact.iter().enumerate().filter(|(_, &c)| c == l) {
                    events.push((t, g, lifted));
                    if lifted && log.inside(t) {
                        log.separations += 1;
                    }
                }
            }
            events.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            log.events.extend(events);
            log.airborne_s += log_lead.airborne_s;
            log.unresolved_steps += log_lead.unresolved_steps;
        }
    }
}

/// Static contact forces (flat road) and their positions behind the front contact.
fn static_loads(vehicles: &[(&VehicleModel, f64)]) -> Vec<(f64, f64, f64)> {
    let mut out = Vec::new();
    for (v, y) in vehicles {
        let (_, p) = v.equilibrium(&vec![0.0; v.contacts.len()]);
        for (c, pc) in v.contacts.iter().zip(p) {
            out.push((c.x_m, y + c.y_m, pc));
        }
    }
    out
}

/// Static mid-span deflection of every girder (downward) with the front contact at x_front:
/// (from the influence fields, from the modes). `f`, `df`, `modal` (modes long) and `fi`,
/// `dfi` (girders long) are scratch.
#[allow(clippy::too_many_arguments)]
fn static_at(
    b: &ModalBridge,
    loads: &[(f64, f64, f64)],
    x_front: f64,
    f: &mut [f64],
    df: &mut [f64],
    modal: &mut [f64],
    fi: &mut [f64],
    dfi: &mut [f64],
) -> (Vec<f64>, Vec<f64>) {
    let g = b.girder_phi.len();
    let mut full = vec![0.0; g];
    modal.iter_mut().for_each(|v| *v = 0.0);
    for &(xc, yc, p) in loads {
        let Some(l) = b.line_at(yc) else { continue };
        let x = x_front + xc;
        if b.influence[l].eval(x, fi, dfi) {
            for k in 0..g {
                full[k] += p * fi[k];
            }
        }
        if b.lines[l].1.eval(x, f, df) {
            for i in 0..b.modes() {
                modal[i] += p * f[i] / (b.omega[i] * b.omega[i]);
            }
        }
    }
    let md = (0..g).map(|k| (0..b.modes()).map(|i| b.girder_phi[k][i] * modal[i]).sum()).collect();
    (full, md)
}

/// Takes the deflection samples of one step into the running maxima: the sample itself, and
/// where the previous sample was a local maximum, the vertex of the parabola through it and its
/// neighbours (the peak between samples: its error falls as dt^3 instead of dt^2, so the step
/// need not be shrunk to sample the peak).
pub(super) fn peak(rd: &mut [f64], last: &mut [[f64; 2]], now: &[f64]) {
    for ((r, l), &y2) in rd.iter_mut().zip(last.iter_mut()).zip(now) {
        let [y0, y1] = *l;
        *r = r.max(y2);
        let curv = y0 - 2.0 * y1 + y2;
        if y1 >= y0 && y1 >= y2 && curv < 0.0 {
            *r = r.max(y1 - (y2 - y0).powi(2) / (8.0 * curv));
        }
        *l = [y1, y2];
    }
}

/// The highest frequency of the bridge and of the vehicles, and what it is.
pub fn highest_frequency(b: &ModalBridge, vehicles: &[(&VehicleModel, f64)]) -> (f64, String) {
    let (mut f_max, mut what) = (b.omega.iter().fold(0.0f64, |a, w| a.max(*w)) / (2.0 * std::f64::consts::PI), format!("bridge mode {}", b.modes()));
    for (v, _) in vehicles {
        if let Some(f) = v.natural_frequencies_hz().last() {
            if *f > f_max {
                (f_max, what) = (*f, "vehicle".to_string());
            }
        }
    }
    (f_max, what)
}

/// The time step against the highest natural frequency: at least 8 steps per period.
pub fn check_step(b: &ModalBridge, vehicles: &[(&VehicleModel, f64)], dt_s: f64) -> Result<(), CoupledError> {
    let (f_max, what) = highest_frequency(b, vehicles);
    let limit = 1.0 / (8.0 * f_max);
    if dt_s > limit || !(dt_s > 0.0) {
        return Err(CoupledError::TimeStep { dt_s, f_max_hz: f_max, what, limit_s: limit });
    }
    Ok(())
}

/// Runs one crossing with unilateral tyres.
pub fn crossing(c: &Crossing) -> Result<CrossingResult, CoupledError> {
    crossing_with(c, ContactLaw::Unilateral)
}

/// Runs one crossing under the given tyre law.
pub fn crossing_with(c: &Crossing, law: ContactLaw) -> Result<CrossingResult, CoupledError> {
    crossing_lanes(c, &[c.profile], law)?.0.pop().expect("one lane, one result")
}

/// Where the time of some crossings went: the steps with the vehicles alone before the bridge
/// and the steps with the bridge, each counted per crossing (lane), and the thread time of each.
#[derive(Debug, Clone, Copy, Default)]
pub struct Work {
    pub crossings: usize,
    pub approach_steps: u64,
    pub bridge_steps: u64,
    pub approach_s: f64,
    pub bridge_s: f64,
}

impl Work {
    pub fn add(&mut self, o: &Work) {
        self.crossings += o.crossings;
        self.approach_steps += o.approach_steps;
        self.bridge_steps += o.bridge_steps;
        self.approach_s += o.approach_s;
        self.bridge_s += o.bridge_s;
    }

    /// One line for users: the steps of each kind and their cost per step of one crossing.
    pub fn summary(&self) -> String {
        let us = |s: f64, n: u64| if n > 0 { s / n as f64 * 1e6 } else { 0.0 };
        format!(
            "{} crossings: {:.3e} steps before the bridge at {:.3} us, {:.3e} with the bridge at {:.3} us (per crossing and step, thread time {:.1} s)",
            self.crossings,
            self.approach_steps as f64,
            us(self.approach_s, self.approach_steps),
            self.bridge_steps as f64,
            us(self.bridge_s, self.bridge_steps),
            self.approach_s + self.bridge_s
        )
    }
}

/// Runs the crossing `c` on each of `profiles` (its own `profile` is not read), all in
/// lockstep ([`super::lanes`]): each result is bit for bit that of the crossing run alone. The
/// outer error is the setup's (every lane's); a lane that diverges fails alone. A history is
/// kept only of a single lane.
#[allow(clippy::type_complexity)]
pub fn crossing_lanes(
    c: &Crossing,
    profiles: &[Option<&Profile>],
    law: ContactLaw,
) -> Result<(Vec<Result<CrossingResult, CoupledError>>, Work), CoupledError> {
    let clock = std::time::Instant::now();
    let mut approach_s = 0.0;
    let b = c.bridge;
    let m = b.modes();
    let nl = profiles.len();
    assert!(nl >= 1, "at least one lane");
    assert!(!c.record_history || nl == 1, "a history is kept of one crossing at a time");
    check_step(b, &c.vehicles, c.dt_s)?;
    let length = c.vehicles.iter().map(|(v, _)| v.length_m()).fold(0.0, f64::max);
    let x0 = -c.approach_m;
    let v = c.speed_m_s;
    let sys = Coupled::lanes(b, &c.vehicles, profiles.to_vec(), v, x0)?;
    let d1 = sys.lane_dim();
    let mut y = vec![0.0; sys.dim()];
    // Off the bridge, vehicles of the same model move identically (they start together on the
    // one profile under every wheel), so the approach integrates each model once ([`Twins`]).
    let twins = Twins::of(&c.vehicles);
    let lead = Coupled::lanes(b, &twins.lead, profiles.to_vec(), v, x0)?;
    let alone = Alone(&lead);
    // Each lane alone, for its steps that switch a tyre.
    let singles: Vec<Coupled> = (0..nl).map(|l| sys.lane(l)).collect();
    let lead_singles: Vec<Coupled> = (0..nl).map(|l| lead.lane(l)).collect();
    let alone_singles: Vec<Alone> = lead_singles.iter().map(Alone).collect();
    let mut y_alone = vec![0.0; alone.dim()];
    // Static equilibrium on the approach, lane by lane.
    for (l, p) in profiles.iter().enumerate() {
        for (vi, (veh, _)) in twins.lead.iter().enumerate() {
            let u: Vec<f64> = veh.contacts.iter().map(|ct| super::system::road_at(*p, x0 + ct.x_m).0).collect();
            let (q, _) = veh.equilibrium(&u);
            let off = (lead.vehicles[vi].offset - 2 * m) * nl;
            for (k, qk) in q.iter().enumerate() {
                y_alone[off + k * nl + l] = *qk;
            }
        }
    }
    let t_end = c.duration_s();
    let steps = steps(t_end, c.dt_s) as usize;
    // Some contact is on the bridge in [t_on, t_off].
    let (t_on, t_off) = (c.approach_m / v, (c.approach_m + b.span_m + length) / v);
    let mut logs = vec![ContactLog::new((t_on, t_off)); nl];
    let g = b.girder_phi.len();
    let loads = static_loads(&c.vehicles);
    let mut s = sys.scratch();
    let nc = sys.contacts();
    let mut rd = vec![f64::NEG_INFINITY; g * nl];
    let mut min_p = vec![f64::INFINITY; nl];
    let mut hist = c.record_history.then(|| History {
        deflection_m: vec![Vec::new(); g],
        static_m: vec![Vec::new(); g],
        tyre_force_n: vec![Vec::new(); nc],
        ..Default::default()
    });
    let (mut f, mut df, mut modal) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
    // [girder][lane], downward.
    let mut now = vec![0.0; g * nl];
    let wheels: Vec<(f64, usize)> = sys.vehicles.iter().flat_map(|v| v.wheels.iter().map(|w| (w.x_m, w.line))).collect();
    let (mut inf, mut dinf) = (vec![0.0; g], vec![0.0; g]);
    // The last two samples of each girder's deflection, for the peak between samples.
    let mut last = vec![[f64::NAN; 2]; g * nl];
    // Linear law: pulling at the step starts stands for airborne.
    let mut pulling = vec![false; nc * nl];
    // The vehicles alone while every stage of the step is before the bridge (front contact
    // at x < 0 at the step's end, with half a step to spare).
    let alone_steps = (0..steps).take_while(|&n| x0 + v * ((n as f64 + 1.5) * c.dt_s) < 0.0).count();
    let mut stepper = LaneStepper::new(law, nl, alone.dim() / nl, lead.contacts());
    let (mut s_alone, mut logs_alone) = (lead.scratch(), vec![ContactLog::new((t_on, t_off)); nl]);
    let (mut s1_alone, mut s1) = (lead_singles[0].scratch(), singles[0].scratch());
    // Per lane: the time its state was found not finite.
    let mut diverged: Vec<Option<f64>> = vec![None; nl];
    let finite = |y: &[f64], l: usize| y.iter().skip(l).step_by(nl).all(|v| v.is_finite());
    for n in 0..=steps {
        let t = n as f64 * c.dt_s;
        if n == alone_steps {
            approach_s = clock.elapsed().as_secs_f64();
            twins.expand(&lead, &sys, &y_alone, &mut y[2 * m * nl..], &s_alone, &mut s, &logs_alone, &mut logs);
            let dead = std::mem::take(&mut stepper.dead);
            stepper = LaneStepper::new(law, nl, d1, nc);
            stepper.dead = dead;
        }
        if n >= alone_steps {
            // -(sum over the modes in order) per girder and lane, as `Iterator::sum` adds
            // (from -0.0), the lanes side by side.
            for k in 0..g {
                let d = &mut now[k * nl..(k + 1) * nl];
                d.fill(-0.0);
                for (i, gp) in b.girder_phi[k].iter().enumerate() {
                    let yi = &y[i * nl..(i + 1) * nl];
                    for l in 0..nl {
                        d[l] += gp * yi[l];
                    }
                }
                d.iter_mut().for_each(|v| *v = -*v);
            }
        } else {
            now.iter_mut().for_each(|v| *v = 0.0);
        }
        if n == steps {
            peak(&mut rd, &mut last, &now);
            break;
        }
        let t_next = (n + 1) as f64 * c.dt_s;
        // The step evaluates the contact forces at its start (t, y_n) into s.p_start.
        if n < alone_steps {
            stepper.step(&alone, &alone_singles, t, c.dt_s, t_next, &mut y_alone, &mut s_alone, &mut s1_alone, &mut logs_alone);
            // Off the bridge only the history reads the forces (the tyre statistics and the
            // static correction start on the bridge, where `expand` hands them over).
            if hist.is_some() {
                twins.forces(&s_alone.p_start, &mut s.p_start, nl);
            }
        } else {
            stepper.step(&sys, &singles, t, c.dt_s, t_next, &mut y, &mut s, &mut s1, &mut logs);
        }
        if c.static_correction && n >= alone_steps {
            let x_front = x0 + v * t;
            for (ci, &(xm, line)) in wheels.iter().enumerate() {
                if b.residual[line].eval(x_front + xm, &mut inf, &mut dinf) {
                    let p = &s.p_start[ci * nl..(ci + 1) * nl];
                    for k in 0..g {
                        for l in 0..nl {
                            now[k * nl + l] += p[l] * inf[k];
                        }
                    }
                }
            }
        }
        peak(&mut rd, &mut last, &now);
        if t >= t_on && t <= t_off {
            for (l, mp) in min_p.iter_mut().enumerate() {
                *mp = (0..nc).map(|ci| s.p_start[ci * nl + l]).fold(*mp, |a, p| a.min(p));
            }
            if law == ContactLaw::Linear {
                for (l, log) in logs.iter_mut().enumerate() {
                    let mut any = false;
                    for ci in 0..nc {
                        let (was, p) = (&mut pulling[ci * nl + l], s.p_start[ci * nl + l]);
                        let now_pulling = p < 0.0;
                        if now_pulling && !*was {
                            log.separations += 1;
                        }
                        *was = now_pulling;
                        any |= now_pulling;
                    }
                    if any {
                        log.airborne_s += (t_next.min(t_off) - t).max(0.0);
                    }
                }
            }
        }
        if let Some(h) = hist.as_mut() {
            let x_front = x0 + v * t;
            h.t_s.push(t);
            h.x_front_m.push(x_front);
            let (st, _) = static_at(b, &loads, x_front, &mut f, &mut df, &mut modal, &mut inf, &mut dinf);
            for k in 0..g {
                h.deflection_m[k].push(now[k]);
                h.static_m[k].push(st[k]);
            }
            for (i, p) in s.p_start.iter().enumerate() {
                h.tyre_force_n[i].push(*p);
            }
        }
        if n % 64 == 0 {
            for l in 0..nl {
                if diverged[l].is_none() && !(finite(&y, l) && finite(&y_alone, l)) {
                    diverged[l] = Some(t);
                    stepper.dead[l] = true;
                }
            }
        }
    }
    let work = Work {
        crossings: nl,
        approach_steps: (alone_steps * nl) as u64,
        bridge_steps: ((steps - alone_steps) * nl) as u64,
        approach_s,
        bridge_s: clock.elapsed().as_secs_f64() - approach_s,
    };
    // Static response: scan the vehicles across the bridge (the same for every lane).
    let positions = 2000;
    let (mut rs, mut rsm) = (vec![0.0f64; g], vec![0.0f64; g]);
    for j in 0..=positions {
        let xf = (b.span_m + length) * j as f64 / positions as f64;
        let (full, md) = static_at(b, &loads, xf, &mut f, &mut df, &mut modal, &mut inf, &mut dinf);
        for k in 0..g {
            rs[k] = rs[k].max(full[k]);
            rsm[k] = rsm[k].max(md[k]);
        }
    }
    let window = t_off - t_on;
    let results = logs
        .into_iter()
        .enumerate()
        .map(|(l, log)| {
            if let Some(t_s) = diverged[l] {
                return Err(CoupledError::Diverged { t_s });
            }
            if !finite(&y, l) {
                return Err(CoupledError::Diverged { t_s: t_end });
            }
            let (liftoff, min_p) = match law {
                ContactLaw::Linear => (min_p[l] < 0.0, min_p[l]),
                // Forces within the mode tolerance of zero count as zero; a lift-off between two
                // steps still makes the smallest force zero.
                ContactLaw::Unilateral => {
                    let lifted = log.separations > 0 || log.airborne_s > 0.0;
                    (lifted, if lifted { 0.0 } else { min_p[l].max(0.0) })
                }
            };
            let airborne_fraction = if window > 0.0 { log.airborne_s / window } else { 0.0 };
            Ok(CrossingResult {
                rd_m: (0..g).map(|k| rd[k * nl + l]).collect(),
                rs_m: rs.clone(),
                rs_modal_m: rsm.clone(),
                min_tyre_force_n: min_p,
                liftoff,
                airborne_fraction,
                separations: log.separations,
                contact_events: log.events,
                steps,
                history: hist.take(),
            })
        })
        .collect();
    Ok((results, work))
}
