//! The key columns of a crossings' table, named and built once: the coupled stage's and the
//! response stage's tables both start with them, and the statistics read them by these names.

use engine::{Column, Table};

use crate::Cell;

pub const BRIDGE: &str = "bridge";
pub const LOAD_CASE: &str = "load_case";
pub const SPEED_KMH: &str = "speed_kmh";
pub const ROAD_CLASS: &str = "road_class";
pub const REPLICATE: &str = "replicate";
/// The girder, from 1.
pub const GIRDER: &str = "girder";

/// The six key columns of a table with one row for each girder of each crossing: crossing by
/// crossing, its `girders[i]` girders in order. A stage adds its value columns, flattened in
/// the same order.
pub fn per_girder(cells: &[Cell], girders: &[usize]) -> Table {
    assert_eq!(cells.len(), girders.len(), "one girder count per crossing");
    let rows = || cells.iter().zip(girders).flat_map(|(c, &n)| (0..n).map(move |g| (c, g)));
    Table::new()
        .with(BRIDGE, Column::I64(rows().map(|(c, _)| c.bridge as i64).collect()))
        .with(LOAD_CASE, Column::I64(rows().map(|(c, _)| c.load_case as i64).collect()))
        .with(SPEED_KMH, Column::F64(rows().map(|(c, _)| c.speed_kmh).collect()))
        .with(ROAD_CLASS, Column::Str(rows().map(|(c, _)| c.class.name().to_string()).collect()))
        .with(REPLICATE, Column::I64(rows().map(|(c, _)| c.replicate as i64).collect()))
        .with(GIRDER, Column::I64(rows().map(|(_, g)| g as i64 + 1).collect()))
}
