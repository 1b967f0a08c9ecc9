//! The paper's published numbers (data/paper.toml), parsed once.

use std::collections::BTreeMap;
use std::sync::OnceLock;

use ::road::RoadClass;
use serde::Deserialize;

pub const TEXT: &str = include_str!("../../../data/paper.toml");

/// The road classes in the column order of the paper's Tables 3-6 (very poor first).
pub const CLASS_COLUMNS: [RoadClass; 5] = [RoadClass::VeryPoor, RoadClass::Poor, RoadClass::Average, RoadClass::Good, RoadClass::VeryGood];

#[derive(Debug, Deserialize)]
pub struct Published {
    pub table1: Table1,
    pub governing_girder: Governing,
    pub threshold: Threshold,
    pub table3: BTreeMap<String, BTreeMap<String, f64>>,
    pub table4: BTreeMap<String, BTreeMap<String, f64>>,
    pub table5: BTreeMap<String, BTreeMap<String, f64>>,
    pub table6: Table6,
    pub statements: Statements,
}

#[derive(Debug, Deserialize)]
pub struct Table1 {
    pub f1_hz: BTreeMap<String, f64>,
}
#[derive(Debug, Deserialize)]
pub struct Governing {
    pub load_case_1: BTreeMap<String, i64>,
    pub load_case_2: BTreeMap<String, i64>,
}
#[derive(Debug, Deserialize)]
pub struct Threshold {
    pub chi2: f64,
}
#[derive(Debug, Deserialize)]
pub struct Table6 {
    pub bridge_6: BTreeMap<String, i64>,
    pub bridge_7: BTreeMap<String, i64>,
    pub total: i64,
}
#[derive(Debug, Deserialize)]
pub struct Statements {
    pub lc1_mean_very_poor_above: f64,
    pub lc1_mean_very_good_below: f64,
    pub below_aashto: Vec<String>,
    pub above_aashto: Vec<String>,
}

pub fn published() -> &'static Published {
    static P: OnceLock<Published> = OnceLock::new();
    P.get_or_init(|| toml::from_str(TEXT).expect("data/paper.toml is valid (tested)"))
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_published_data_parse() {
        let p = super::published();
        assert_eq!(p.table1.f1_hz["1"], 15.51);
        assert_eq!(p.table3["extreme-i"]["good"], 23.39);
        assert_eq!(p.table6.total, 140);
    }
}
