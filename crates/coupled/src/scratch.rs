//! What one evaluation of the coupled equations leaves behind for the integrator, the contact
//! logic and the recorder: the time loop never allocates.

/// Scratch space of a coupled (or truck-alone) system.
pub struct Scratch {
    pub phi: Vec<f64>,
    pub dphi: Vec<f64>,
    pub fq: Vec<f64>,
    /// Contact forces of the last evaluation, all vehicles' contacts in order.
    pub p: Vec<f64>,
    /// Contact forces at the start of the last step.
    pub p_start: Vec<f64>,
    /// Would-be (linear-law) contact forces of the last evaluation.
    pub lin: Vec<f64>,
    /// Tyre modes: true while the wheel is airborne (carries no force).
    pub airborne: Vec<bool>,
    /// The last road evaluation per contact: (x, elevation, slope).
    pub road: Vec<(f64, f64, f64)>,
}
