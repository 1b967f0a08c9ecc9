//! What one evaluation of the coupled equations leaves behind for the integrator, the contact
//! logic and the recorder: the time loop never allocates.
//!
//! A system integrates `lanes` crossings at once (see `system.rs`): per-lane quantities are
//! stored lane-minor, entry `[k * lanes + l]` for quantity k of lane l. With one lane that is
//! the plain layout.

/// Scratch space of a coupled (or truck-alone) system.
pub struct Scratch {
    /// Per contact: the mode shapes and their slopes along x at `phi_x`, [contact][mode]; the
    /// stages of a step repeat positions, and every lane stands on the same bridge, so each
    /// evaluation serves them all.
    pub phi: Vec<f64>,
    pub dphi: Vec<f64>,
    /// Per contact: the position of the last mode-shape evaluation (NaN: none), and whether it
    /// was on the bridge.
    pub phi_x: Vec<f64>,
    pub phi_on: Vec<bool>,
    /// Generalised forces of one vehicle, [dof][lane].
    pub fq: Vec<f64>,
    /// Contact forces of the last evaluation, all vehicles' contacts in order, [contact][lane].
    pub p: Vec<f64>,
    /// Contact forces at the start of the last step.
    pub p_start: Vec<f64>,
    /// Would-be (linear-law) contact forces of the last evaluation.
    pub lin: Vec<f64>,
    /// Tyre modes: true while the wheel is airborne (carries no force).
    pub airborne: Vec<bool>,
    /// The last road evaluation per contact: its position, and per lane elevation and slope.
    pub road_x: Vec<f64>,
    pub road_r: Vec<f64>,
    pub road_rp: Vec<f64>,
    /// Per lane: the surface deflection and its rate under the current contact (then the
    /// surface's height and rate), and the wheel point's (a . q, a . q').
    pub w: Vec<f64>,
    pub wd: Vec<f64>,
    pub z: Vec<f64>,
    pub zd: Vec<f64>,
}
