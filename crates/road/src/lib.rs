//! Road surface roughness (paper Section 4.3): the PSD of Eq. (4), profiles by Eq. (3), and the
//! spectral estimates that check them. Pure functions; the random generator is passed in.
//! Measured profiles: readers (`measured`), IRI (`iri`), ISO 8608 class estimates (`classify`).

mod class;
pub mod classify;
pub mod fft;
pub mod iri;
pub mod measured;
pub mod psd;
pub mod sample;
pub mod spectrum;
pub mod synth;

pub use class::{Convention, RoadClass};
pub use psd::Psd;
pub use synth::{synthesize, Profile, ProfileSpec};
