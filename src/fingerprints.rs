//! Every workspace package's code fingerprint, as the build script derived it from what cargo
//! knows (`build.rs`, `crates/fingerprint`): a stage's fingerprint is its package's.

use crate::engine::{Code, Fingerprints};

include!(concat!(env!("OUT_DIR"), "/fingerprints.rs"));

/// The fingerprints of every workspace package.
pub fn all() -> Fingerprints {
    Fingerprints::new(PACKAGES.iter().map(|(package, entries)| (package.to_string(), Code::fold(entries.iter().copied()))))
}
