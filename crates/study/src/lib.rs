//! The study layer: between the physics rooms and the stages and commands. What two commands
//! both need lives here, never copied: the design cell, a cell's road profile, and the one
//! function that turns a cell into a ready crossing.

pub mod columns;
pub mod crossing;
pub mod profile;

pub use config::Cell;
pub use crossing::{modal_bridge, read_bridge, read_bridge_of, BridgeData, CrossingError, Settings, MODES_DECK, MODES_GIRDERS, MODES_SPECTRUM};
pub use profile::{class_spec, profile_of, spec_of, RoadSpec, WindowSpec};

use config::{Bridge, Design};

/// Every cell of a design, in table order.
pub fn cells(d: &Design) -> Vec<Cell> {
    d.cells()
}

/// The span of every bridge of a plan, for the stages that read spans only.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Spans(pub std::collections::BTreeMap<u32, f64>);

impl Spans {
    /// The spans of the design's bridges.
    pub fn of(design: &Design, bridges: &[Bridge]) -> Spans {
        Spans(design.bridges().iter().filter_map(|id| bridges.iter().find(|b| b.id == *id).map(|b| (*id, b.span_m))).collect())
    }

    /// The span of bridge `id` (0 for an unknown id, which the configuration never lets through).
    pub fn get(&self, id: u32) -> f64 {
        self.0.get(&id).copied().unwrap_or(0.0)
    }
}

/// How many crossings are integrated together at most: enough to share the mode shapes and
/// to fill the vector units, few enough that the lanes' state stays in the core's cache.
pub const LANES: usize = 100;

/// The batch of each cell: the cells of one bridge, load case and speed share everything but
/// their roads, so they are integrated together (`crossing::run_batch`).
pub fn batches(cells: &[Cell]) -> Vec<u64> {
    let mut ids: std::collections::BTreeMap<(u32, u8, u64), u64> = std::collections::BTreeMap::new();
    cells
        .iter()
        .map(|c| {
            let n = ids.len() as u64;
            *ids.entry((c.bridge, c.load_case, c.speed_kmh.to_bits())).or_insert(n)
        })
        .collect()
}
