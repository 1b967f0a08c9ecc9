//! The vehicle-bridge coupled system (paper Section 4, Eqs. 5-7).
//!
//! The bridge in modal coordinates (Eq. 6, d_b = Phi xi, Phi^T M Phi = I), the vehicles in
//! physical coordinates (Eq. 1), coupled through the wheel-road contacts. With u_c the surface
//! height under contact c, i.e. road profile r(x_c) plus bridge deflection Phi(x_c, y_c) xi, and
//! P_c the tyre force (compression positive),
//!
//! P_c = k_c (u_c - a_c . q) + c_c (u_c' - a_c . q'),
//! u_c' = v r'(x_c) + Phi(x_c) xi' + v Phi_x(x_c) xi      (the convective term v dw/dx),
//!
//! Eq. (7) reads, per mode i and per vehicle:
//!
//! xi_i'' + 2 eta_i omega_i xi_i' + omega_i^2 xi_i = - sum_c P_c Phi_i(x_c, y_c),
//! M_v q'' + C_v q' + K_v q = F_G + sum_c P_c a_c,
//!
//! which is Eq. (5)-(7) with the contact terms C_b-b, K_b-v, ... kept in this explicit,
//! time-dependent form instead of being assembled into matrices each step. Solved by
//! fourth-order Runge-Kutta as in the paper.

pub mod bridge;
pub mod contact;
pub mod integrate;
pub mod lanes;
pub mod law;
pub mod run;
pub mod scratch;
pub mod system;
mod wide;

pub use bridge::{HermiteLine, Line, ModalBridge, SineLine};
pub use law::ContactLaw;
pub use run::{check_step, crossing, crossing_lanes, crossing_with, Crossing, CrossingResult, History, Work};

/// Newmark's average acceleration, an independent cross-check of the RK4 solver: test-only.
#[cfg(test)]
mod newmark;
#[cfg(test)]
mod verify;
#[cfg(test)]
mod verify_contact;
#[cfg(test)]
mod verify_lanes;
