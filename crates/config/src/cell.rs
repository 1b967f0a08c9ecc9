//! The design cell: one crossing of the study, (bridge, load case, speed, road class,
//! replicate), and the order in which the design enumerates them.
//! The design owns its cells ([`super::Design::cells`]): the configuration checks
//! `coupled.history_case` against them, and the study layer runs them.

use road::RoadClass;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    pub bridge: u32,
    pub load_case: u8,
    pub speed_kmh: f64,
    pub class: RoadClass,
    /// 1-based.
    pub replicate: u32,
}

impl Cell {
    /// Stable, readable id; also the name of the case's random stream.
    pub fn id(&self) -> String {
        format!("b{}-lc{}-v{}-{}-r{}", self.bridge, self.load_case, self.speed_kmh, self.class.name(), self.replicate)
    }
}

/// Every cell of a design, in table order: bridge, load case, speed, class, replicate.
pub fn enumerate(bridges: &[u32], load_cases: &[u8], speeds_kmh: &[f64], classes: &[RoadClass], replicates: u32) -> Vec<Cell> {
    let mut out = Vec::new();
    for &bridge in bridges {
        for &load_case in load_cases {
            for &speed_kmh in speeds_kmh {
                for &class in classes {
                    for replicate in 1..=replicates {
                        out.push(Cell { bridge, load_case, speed_kmh, class, replicate });
                    }
                }
            }
        }
    }
    out
}
