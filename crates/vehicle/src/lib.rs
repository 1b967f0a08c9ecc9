//! Vehicles (paper Section 3, Eq. 1): linear multibody models built from data, and the
//! verification vehicles (a moving force, a sprung mass).
//!
//! Every vehicle reduces to a [`VehicleModel`]: generalised coordinates q (displacements from
//! the unloaded reference, z up), M q'' + C q' + K q = F_G + sum_c P_c a_c (Eq. 1), where the
//! contacts c carry the wheel-road forces P_c (compression positive). A tyre contact is a
//! spring-damper between the wheel point, at vertical displacement a_c . q, and the surface
//! under it (road plus bridge deflection) u_c:
//! P_c = k_c (u_c - a_c . q) + c_c (u_c' - a_c . q'). A force contact carries a fixed P_c.

mod model;
mod simple;
pub(crate) mod truck;

pub use model::{Contact, ContactKind, VehicleModel};
pub use simple::{moving_forces, sprung_mass};
#[cfg(any(test, feature = "fixtures"))]
pub use truck::hs20;
pub use truck::{Axle, Body, Pivot, TruckSpec};
