//! The paper's DAG, wired: each stage with the function that cuts the slice of the plan it
//! reads (hashed into its key), and its package's code fingerprint. The DAG itself is drawn
//! once, in ARCHITECTURE.md.
//!
//! Every stage is in a crate of its own (`crates/stage-*`): what it links is what its
//! fingerprint covers, so an edit of this application (the command line, the page) reruns
//! none of them.

use crate::engine::{wire, Pipeline};
use crate::plan::{Bridge, Plan};
use crate::stage_figures as figures;
use crate::stage_statistics::{confidence, distribution, impact, reliability, report};
use crate::study::{Settings, Spans};

/// The study's pipeline, in dependency order.
pub fn pipeline() -> Pipeline<Plan> {
    let prints = crate::fingerprints::all();
    Pipeline::new(vec![
        wire(stage_modes::Modes, modes_params, &prints),
        wire(stage_profiles::Profiles, profiles_params, &prints),
        wire(stage_coupled::Coupled, coupled_params, &prints),
        wire(stage_response::Response, response_params, &prints),
        wire(impact::Impact, impact::params, &prints),
        wire(distribution::Distribution, distribution::params, &prints),
        wire(confidence::Confidence, confidence::params, &prints),
        wire(reliability::Reliability, reliability::params, &prints),
        wire(report::Report, report::params, &prints),
        wire(figures::Figures, figures::params, &prints),
        wire(stage_tails::Tails, tails_params, &prints),
    ])
    .expect("the study's DAG is well formed")
}

/// What `modes` reads: the solver settings, and the bridges the design uses with those their
/// calibration refers to, in id order.
pub fn modes_params(plan: &Plan) -> stage_modes::Params {
    let used = plan.design.bridges();
    let mut ids: Vec<u32> = used.clone();
    ids.extend(used.iter().filter_map(|id| plan.bridge(*id).and_then(|b| b.calibrate_like)));
    ids.sort_unstable();
    ids.dedup();
    // The rating's capacity is not part of the modal model.
    let bridges: Vec<Bridge> = ids.iter().filter_map(|id| plan.bridge(*id)).cloned().map(|b| Bridge { moment_capacity_knm: None, ..b }).collect();
    stage_modes::Params { modes: plan.modes.clone(), bridges }
}

/// What `profiles` reads: the seed, the design, the road, and each bridge's span.
pub fn profiles_params(plan: &Plan) -> stage_profiles::Params {
    let spans = plan.design.bridges().iter().filter_map(|id| plan.bridge(*id).map(|b| (*id, b.span_m))).collect();
    stage_profiles::Params { seed: plan.seed, design: plan.design.clone(), road: plan.road.clone(), spans }
}

/// What `coupled` reads: the design, the truck, the run settings, and the crossing kept whole.
pub fn coupled_params(plan: &Plan) -> stage_coupled::Params {
    stage_coupled::Params {
        design: plan.design.clone(),
        truck: plan.vehicle.truck.clone(),
        settings: settings(plan),
        history_case: plan.coupled.history_case.clone(),
    }
}

/// What `response` reads: the response, and what the crossings read (the bridges through the
/// modes stage's parameters). With the paper's response it computes nothing.
pub fn response_params(plan: &Plan) -> stage_response::Params {
    use crate::plan::ResponseKind as R;
    use stage_response::Kind as K;
    let kind = match plan.response.kind {
        R::MidspanDeflection => K::MidspanDeflection,
        R::PeakDeflection => K::PeakDeflection,
        R::BottomStrain => K::BottomStrain,
    };
    stage_response::Params {
        kind,
        modes: modes_params(plan),
        design: plan.design.clone(),
        road: plan.road.clone(),
        seed: plan.seed,
        truck: plan.vehicle.truck.clone(),
        settings: settings(plan),
    }
}

/// What `tails` reads: what the crossings read, and the main bridges.
pub fn tails_params(plan: &Plan) -> stage_tails::Params {
    stage_tails::Params {
        settings: settings(plan),
        truck: plan.vehicle.truck.clone(),
        road: plan.road.clone(),
        seed: plan.seed,
        main_bridges: plan.design.main_bridges.clone(),
        load_cases: plan.design.load_cases.clone(),
    }
}

/// The crossings' run settings of a plan.
pub fn settings(plan: &Plan) -> Settings {
    Settings::of(&plan.coupled, &plan.road)
}

/// The span of every bridge of the plan's design.
pub fn spans(plan: &Plan) -> Spans {
    Spans::of(&plan.design, &plan.bridges)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::{cells, profile_of};

    #[test]
    fn a_profile_does_not_depend_on_the_other_cases() {
        let text = include_str!("../pipeline.toml");
        let full = Plan::parse(text, std::path::Path::new("a.toml")).unwrap();
        let small = Plan::parse(
            &text.replace("speeds_kmh = [30, 45, 60, 75, 90, 105, 120]", "speeds_kmh = [60]").replace("replicates = 20", "replicates = 3"),
            std::path::Path::new("b.toml"),
        )
        .unwrap();
        let pick = |plan: &Plan| {
            let p = profiles_params(plan);
            let c = cells(&plan.design).into_iter().find(|c| c.id() == "b2-lc1-v60-poor-r3").unwrap();
            profile_of(&p.spec(&c), plan.seed, &c.id())
        };
        assert_eq!(pick(&full), pick(&small));
        assert!(cells(&full.design).len() > 100 * cells(&small.design).len() / 10);
    }
}
