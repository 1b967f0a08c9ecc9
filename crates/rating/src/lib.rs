//! The load side of a girder's flexure at mid-span, Strength I, and its load rating:
//!
//! - [`dead`]: DC1 (the girder), DC2 (deck, diaphragms, barriers) and DW (the wearing
//!   surface) from the bridge's own geometry and densities;
//! - [`live`]: the HL-93 live load of AASHTO LRFD (design truck or tandem, and the design
//!   lane), its mid-span moment on a simple span, multiple presence, and the girder's share
//!   of it from the finite-element influence fields or from AASHTO's distribution factors;
//! - [`girder`]: the governing girder of a bridge and load case, and its Strength I loads;
//! - [`lrfr`]: the design assumption phi Rn = 1.25 DC + 1.50 DW + 1.75 LL (1 + IM) and the
//!   rating factor of the AASHTO Manual for Bridge Evaluation (LRFR).
//!
//! Moments in kN m; lengths in m.

pub mod dead;
pub mod girder;
pub mod live;
pub mod lrfr;

pub use dead::{dead_loads, DeadLoads, WearingSurface};
pub use live::{aashto_share, fe_share, hl93_moment, Hl93, Share};
pub use lrfr::{designed_resistance, rating_factor, Factors, Rating};
