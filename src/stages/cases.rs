//! The crossings of the study: one case per (bridge, load case, speed, road class, replicate).

use crate::config::Plan;
use crate::road::RoadClass;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    pub bridge: u32,
    pub load_case: u8,
    pub speed_kmh: f64,
    pub class: RoadClass,
    /// 1-based.
    pub replicate: u32,
}

impl Crossing {
    /// Stable, readable id; also the name of the case's random stream.
    pub fn id(&self) -> String {
        format!(
            "b{}-lc{}-v{}-{}-r{}",
            self.bridge,
            self.load_case,
            self.speed_kmh,
            self.class.name(),
            self.replicate
        )
    }
}

/// Every crossing of the design, in table order: bridge, load case, speed, class, replicate.
pub fn crossings(plan: &Plan) -> Vec<Crossing> {
    let d = &plan.design;
    let mut out = Vec::new();
    for bridge in d.bridges() {
        for &load_case in &d.load_cases {
            for &speed_kmh in &d.speeds_kmh {
                for &class in &d.road_classes {
                    for replicate in 1..=d.replicates {
                        out.push(Crossing { bridge, load_case, speed_kmh, class, replicate });
                    }
                }
            }
        }
    }
    out
}
