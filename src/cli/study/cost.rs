//! What a study costs before it runs: each design point's stages, on the project's 2-core
//! reference machine, and the whole design on N such nodes.
//!
//! A point pays for a stage only where that stage's parameters, or those of a stage upstream of
//! it, differ from every earlier point's; where they are the same, so are its inputs (functions
//! of the upstream parameters and the code) and its key, and the cache serves it. So a factor
//! that only moves the statistics costs the statistics stages, and a trajectory's points share
//! what the factors they leave alone feed. The model starts from an empty cache (it does not read
//! the store), and where two parameter sets happen to give the same upstream outputs it charges
//! the stage twice: it can only over-charge for that.
//!
//! The stage costs, per thread on the reference machine, were measured there on 2026-12-23
//! (docs/PERFORMANCE.md, "The study's cost model"), each rounded up by 10 %:
//! - a step of the truck alone before the bridge 0.255 us, a step on the bridge 1.29 us (modes
//!   to 50 Hz, unilateral tyres; 1.20 us to 60 Hz with linear tyres);
//! - a profile 4.0e-4 s plus 7.7e-8 s per band of Eq. (3) (9 800 profiles: 4.70 s of thread
//!   time with 1 000 bands, 11.66 s with 10 000); the profiles stage draws every profile, and
//!   so does every stage that integrates crossings;
//! - the response stage's pass (`response.kind` other than the mid-span deflection): the
//!   coupled stage's steps again, times 1.02 for the bottom strain and 1.65 for the peak
//!   deflection (17.81 s and 28.75 s against the coupled stage's 17.42 s), and its profiles;
//! - wall: the modes of 7 bridges 1.43 s, reliability 0.65 s, the report 1.69 s; the other
//!   statistics stages 0.01 s each, charged 0.05 s.

use std::collections::BTreeSet;
use std::hash::{Hash, Hasher};

use crate::engine::Pipeline;
use crate::plan::{Plan, ResponseKind};

/// The cores of the reference machine.
pub const REFERENCE_CORES: f64 = 2.0;
const APPROACH_STEP_S: f64 = 0.28e-6;
const BRIDGE_STEP_S: f64 = 1.42e-6;
const PROFILE_S: f64 = 4.4e-4;
const PROFILE_BAND_S: f64 = 8.5e-8;
const MODES_PER_BRIDGE_S: f64 = 0.23;
const RELIABILITY_S: f64 = 0.72;
const REPORT_S: f64 = 1.86;
const OTHER_S: f64 = 0.05;

/// The stages a design point walks (`evaluate`'s target and everything upstream).
pub const TARGET: &str = "report";

/// A stage's wall time for `plan` on the reference machine, s.
fn stage_s(stage: &str, plan: &Plan) -> f64 {
    let (approach, bridge, crossings) = steps(plan);
    let profiles = crossings * (PROFILE_S + PROFILE_BAND_S * plan.road.bands as f64);
    let steps_s = approach * APPROACH_STEP_S + bridge * BRIDGE_STEP_S;
    let thread = match stage {
        "modes" => return MODES_PER_BRIDGE_S * plan.design.bridges().len() as f64,
        "reliability" => return RELIABILITY_S,
        "report" => return REPORT_S,
        "profiles" => profiles,
        "coupled" => steps_s + profiles,
        "response" => match plan.response.kind {
            ResponseKind::MidspanDeflection => 0.0,
            ResponseKind::BottomStrain => 1.02 * steps_s + profiles,
            ResponseKind::PeakDeflection => 1.65 * steps_s + profiles,
        },
        _ => return OTHER_S,
    };
    thread / REFERENCE_CORES
}

/// The design's steps before the bridge, its other steps, and its crossings.
fn steps(plan: &Plan) -> (f64, f64, f64) {
    let d = &plan.design;
    let total = crate::plan::limits::design_steps(
        d,
        &plan.bridges,
        &plan.road,
        plan.vehicle.truck.model().length_m(),
        plan.coupled.dt_s,
        plan.coupled.free_vibration_periods,
    );
    let crossings = crate::study::cells(d).len() as f64;
    let per_bridge = (d.load_cases.len() * d.road_classes.len() * d.replicates as usize) as f64;
    let approach: f64 = d.speeds_kmh.iter().map(|&kmh| (plan.road.approach_m / (kmh / 3.6) / plan.coupled.dt_s).floor()).sum::<f64>()
        * per_bridge
        * d.bridges().len() as f64;
    (approach.min(total), (total - approach).max(0.0), crossings)
}

/// The points' costs in order, each counting only the stages no earlier point computed; a
/// point whose configuration does not build costs nothing (it fails before any stage).
pub struct Ledger<'p> {
    pipeline: &'p Pipeline<Plan>,
    seen: BTreeSet<(&'static str, u64)>,
}

impl<'p> Ledger<'p> {
    pub fn new(pipeline: &'p Pipeline<Plan>) -> Self {
        Ledger { pipeline, seen: BTreeSet::new() }
    }

    /// What `plan` adds, s on the reference machine, and the stages it computes.
    pub fn add(&mut self, plan: &Plan) -> (f64, Vec<&'static str>) {
        let Ok(order) = self.pipeline.closure(&[TARGET.to_string()]) else { return (0.0, Vec::new()) };
        let ids = self.pipeline.ids();
        let mut chain: std::collections::BTreeMap<&'static str, u64> = std::collections::BTreeMap::new();
        let (mut s, mut computed) = (0.0, Vec::new());
        for i in order {
            let Some(stage) = self.pipeline.stage(ids[i]) else { continue };
            let mut h = std::hash::DefaultHasher::new();
            stage.id().hash(&mut h);
            stage.params_value(plan).map(|v| v.to_string()).unwrap_or_default().hash(&mut h);
            for d in stage.deps() {
                chain.get(d).hash(&mut h);
            }
            let key = h.finish();
            chain.insert(stage.id(), key);
            if self.seen.insert((stage.id(), key)) {
                s += stage_s(stage.id(), plan);
                computed.push(stage.id());
            }
        }
        (s, computed)
    }
}

/// The makespan of jobs dealt out in order, job j to node j mod `nodes`.
pub fn round_robin(jobs: &[f64], nodes: usize) -> f64 {
    let n = nodes.max(1);
    (0..n).map(|k| jobs.iter().skip(k).step_by(n).sum::<f64>()).fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_robin_is_the_busiest_nodes_sum() {
        assert_eq!(round_robin(&[3.0, 1.0, 1.0, 1.0], 2), 4.0);
        assert_eq!(round_robin(&[1.0; 8], 3), 3.0);
    }
}
