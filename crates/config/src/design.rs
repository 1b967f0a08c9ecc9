//! `[design]`: which crossings are run (bridges, load cases, speeds, road classes, replicates).

use serde::{Deserialize, Serialize};

use super::checker::{invalid, num, unique, Invalid};
use codes::{table5_groups, REFERENCE_SPAN_M};
use road::RoadClass;

/// The experimental design as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawDesign {
    /// Bridge ids (from `[[bridges]]`) of the main study: Tables 3-5.
    pub main_bridges: Vec<u32>,
    /// Bridge ids of the check of Section 6: Table 6.
    pub validation_bridges: Vec<u32>,
    pub load_cases: Vec<u8>,
    pub speeds_kmh: Vec<f64>,
    /// Required for synthetic roads; with a measured road (`road.source`), left out or the
    /// estimated class.
    #[serde(default)]
    pub road_classes: Vec<RoadClass>,
    pub replicates: u32,
}

#[derive(Debug, Clone, Serialize)]
pub struct Design {
    pub main_bridges: Vec<u32>,
    pub validation_bridges: Vec<u32>,
    pub load_cases: Vec<u8>,
    pub speeds_kmh: Vec<f64>,
    pub road_classes: Vec<RoadClass>,
    pub replicates: u32,
}

impl Design {
    /// Every bridge of the design, main ones first, without repeats.
    /// Every cell of the design, in table order.
    pub fn cells(&self) -> Vec<super::Cell> {
        super::cell::enumerate(&self.bridges(), &self.load_cases, &self.speeds_kmh, &self.road_classes, self.replicates)
    }

    pub fn bridges(&self) -> Vec<u32> {
        let mut out: Vec<u32> = Vec::new();
        for b in self.main_bridges.iter().chain(&self.validation_bridges) {
            if !out.contains(b) {
                out.push(*b);
            }
        }
        out
    }
}

/// Checks the design against the `[[bridges]]` entries ((id, span), in order): the only other
/// table it needs.
pub fn check(d: RawDesign, bridges: &[(u32, f64)]) -> Result<Design, Invalid> {
    let bridge_ids: Vec<u32> = bridges.iter().map(|b| b.0).collect();
    for (key, list) in [("design.main_bridges", &d.main_bridges), ("design.validation_bridges", &d.validation_bridges)] {
        if let Some(bad) = list.iter().find(|b| !bridge_ids.contains(b)) {
            let ids: Vec<String> = bridge_ids.iter().map(|b| b.to_string()).collect();
            return Err(invalid(key, bad, &format!("each id must be one of the [[bridges]] ids: {}", ids.join(", "))));
        }
    }
    if d.main_bridges.is_empty() {
        return Err(invalid("design.main_bridges", "[]", "must name at least one bridge"));
    }
    lists(&d)?;
    if d.load_cases.is_empty() || d.load_cases.iter().any(|lc| !(1..=2).contains(lc)) {
        return Err(invalid("design.load_cases", format!("{:?}", d.load_cases), "must be a non-empty list of 1 (one truck) and/or 2 (two trucks)"));
    }
    if d.speeds_kmh.is_empty() {
        return Err(invalid("design.speeds_kmh", "[]", "must list at least one speed"));
    }
    for (i, v) in d.speeds_kmh.iter().enumerate() {
        num(&format!("design.speeds_kmh[{i}]"), *v, 0.0, 300.0, true)?;
    }
    if d.road_classes.is_empty() {
        return Err(invalid("design.road_classes", "[]", "must list at least one road class"));
    }
    if !(1..=10_000).contains(&d.replicates) {
        return Err(invalid("design.replicates", d.replicates, "must be an integer in [1, 10000]"));
    }
    // The distribution tests fit each (load case, class) over the main bridges' speeds and
    // replicates, and Table 5's Extreme-I fits over each of its bridge groups: a fit needs two
    // values.
    let main: Vec<(u32, f64)> = bridges.iter().copied().filter(|b| d.main_bridges.contains(&b.0)).collect();
    for group in table5_groups(&main) {
        let pooled = group.len() * d.speeds_kmh.len() * d.replicates as usize;
        if pooled < 2 {
            let names: Vec<String> = group.iter().map(|b| b.to_string()).collect();
            let why = format!(
                "gives {pooled} impact factor per load case and class for Table 5's group of bridge(s) {} ({} bridge x {} speed x {} replicate; each main bridge shorter than {REFERENCE_SPAN_M} m is a group, the longer ones one group); the distribution fits need at least 2: add a replicate or a speed (a measured road with road.window = \"aligned\" has one replicate: add a speed, or take replicates from road.source = \"matched\")",
                names.join(", "),
                group.len(),
                d.speeds_kmh.len(),
                d.replicates
            );
            return Err(invalid("design.replicates", d.replicates, &why));
        }
    }
    Ok(Design {
        main_bridges: d.main_bridges,
        validation_bridges: d.validation_bridges,
        load_cases: d.load_cases,
        speeds_kmh: d.speeds_kmh,
        road_classes: d.road_classes,
        replicates: d.replicates,
    })
}

/// Duplicates in any design list, and a bridge in both lists.
fn lists(d: &RawDesign) -> Result<(), Invalid> {
    unique("design.main_bridges", &d.main_bridges)?;
    unique("design.validation_bridges", &d.validation_bridges)?;
    unique("design.load_cases", &d.load_cases)?;
    unique("design.speeds_kmh", &d.speeds_kmh)?;
    let names: Vec<&str> = d.road_classes.iter().map(|c| c.name()).collect();
    unique("design.road_classes", &names)?;
    if let Some(b) = d.validation_bridges.iter().find(|b| d.main_bridges.contains(b)) {
        return Err(invalid(
            "design.validation_bridges",
            b,
            "is also in design.main_bridges; a bridge is either a main bridge (Tables 3-5) or a validation bridge (Table 6)",
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    const OK: &str = "main_bridges = [1, 2]\nvalidation_bridges = [3]\nload_cases = [1, 2]\nspeeds_kmh = [30, 60.5]\nroad_classes = [\"good\", \"poor\"]\nreplicates = 2\n";

    fn design(text: &str) -> Result<Design, String> {
        let raw: RawDesign = toml::from_str(text).map_err(|e| e.message().to_string())?;
        check(raw, &[(1, 9.14), (2, 20.0), (3, 24.0)]).map_err(|e| e.to_string())
    }

    #[test]
    fn a_design_is_read_as_written() {
        let d = design(OK).unwrap();
        assert_eq!(d.bridges(), [1, 2, 3]);
        assert_eq!(d.speeds_kmh, [30.0, 60.5]);
        assert_eq!(d.road_classes, [RoadClass::Good, RoadClass::Poor]);
    }

    #[test]
    fn bad_designs_name_the_key() {
        for (from, to, want) in [
            ("[1, 2]\nv", "[1, 9]\nv", "`design.main_bridges` = 9: each id must be one of the [[bridges]] ids: 1, 2, 3"),
            ("[1, 2]\nv", "[]\nv", "`design.main_bridges` = []: must name at least one bridge"),
            ("[1, 2]\nv", "[1, 1]\nv", "`design.main_bridges` = 1: appears twice (positions 0 and 1)"),
            ("[3]", "[2]", "`design.validation_bridges` = 2: is also in design.main_bridges"),
            ("[1, 2]\ns", "[1, 3]\ns", "`design.load_cases` = [1, 3]: must be a non-empty list of 1"),
            ("[30, 60.5]", "[]", "`design.speeds_kmh` = []: must list at least one speed"),
            ("[30, 60.5]", "[30, nan]", "`design.speeds_kmh[1]` = NaN: must be a finite number in (0, 300]"),
            ("[30, 60.5]", "[60.5, 60.5]", "`design.speeds_kmh` = 60.5: appears twice"),
            ("[\"good\", \"poor\"]", "[]", "`design.road_classes` = []: must list at least one road class"),
            ("[\"good\", \"poor\"]", "[\"poor\", \"poor\"]", "`design.road_classes` = poor: appears twice"),
            ("replicates = 2", "replicates = 0", "`design.replicates` = 0: must be an integer in [1, 10000]"),
            ("[1, 2]\nvalidation_bridges = [3]\nload_cases = [1, 2]\nspeeds_kmh = [30, 60.5]\nroad_classes = [\"good\", \"poor\"]\nreplicates = 2", "[1]\nvalidation_bridges = [3]\nload_cases = [1, 2]\nspeeds_kmh = [30]\nroad_classes = [\"good\", \"poor\"]\nreplicates = 1", "`design.replicates` = 1: gives 1 impact factor per load case and class for Table 5's group of bridge(s) 1 (1 bridge x 1 speed x 1 replicate"),
            ("[1, 2]\nv", "[1]\nv", "ok: 1 bridge x 2 speeds x 2 replicates"),
            ("[1, 2]\nvalidation_bridges = [3]\nload_cases = [1, 2]\nspeeds_kmh = [30, 60.5]\nroad_classes = [\"good\", \"poor\"]\nreplicates = 2", "[2, 3]\nvalidation_bridges = [1]\nload_cases = [1, 2]\nspeeds_kmh = [30]\nroad_classes = [\"good\", \"poor\"]\nreplicates = 1", "ok: two long bridges are one group of 2 values"),
            ("speeds_kmh = [30, 60.5]\nroad_classes = [\"good\", \"poor\"]\nreplicates = 2", "speeds_kmh = [30]\nroad_classes = [\"good\", \"poor\"]\nreplicates = 1", "`design.replicates` = 1: gives 1 impact factor per load case and class for Table 5's group of bridge(s) 1 (1 bridge x 1 speed x 1 replicate"),
            ("replicates = 2", "replicates = 2\nruns = 1", "unknown field `runs`"),
            ("[\"good\", \"poor\"]", "[\"excellent\"]", "unknown variant `excellent`"),
        ] {
            assert!(OK.contains(from), "{from}");
            if want.starts_with("ok") {
                assert!(design(&OK.replacen(from, to, 1)).is_ok(), "{want}");
                continue;
            }
            let e = design(&OK.replacen(from, to, 1)).unwrap_err();
            assert!(e.starts_with(want), "{to}: {e}");
        }
    }
}
