//! The paper's DAG: one file per stage. Stages are the only place physics meets storage.
//!
//! ```text
//! modes ──┐
//!         ├─> coupled -> impact -> distribution -> confidence -> figures
//! profiles┘
//! ```

pub mod cases;
pub mod coupled;
mod declared;
pub mod modes;
pub mod profiles;

use crate::config::Plan;
use crate::pipeline::Pipeline;
use declared::Declared;

/// The study's pipeline, in dependency order.
pub fn pipeline() -> Pipeline<Plan> {
    Pipeline::new(vec![
        Box::new(modes::Modes),
        Box::new(profiles::Profiles),
        Box::new(coupled::Coupled),
        Box::new(Declared { id: "impact", deps: &["coupled"] }),
        Box::new(Declared { id: "distribution", deps: &["impact"] }),
        Box::new(Declared { id: "confidence", deps: &["impact", "distribution"] }),
        Box::new(Declared { id: "figures", deps: &["modes", "profiles", "impact", "distribution", "confidence"] }),
    ])
    .expect("the study's DAG is well formed")
}
