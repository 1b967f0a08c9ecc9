//! `[figures]`: which bridge's mode shapes are drawn, and how many.

use serde::{Deserialize, Serialize};

use config::checker::{invalid, Invalid};
use config::Design;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawFigures {
    /// The bridge whose first mode shapes are drawn.
    pub mode_shapes_bridge: u32,
    pub modes_shown: u32,
}

#[derive(Debug, Clone, Serialize)]
pub struct FiguresPlan {
    pub mode_shapes_bridge: u32,
    pub modes_shown: usize,
}

/// Checks the table against the (checked) design: the bridge drawn is one of its bridges.
pub fn check(f: RawFigures, design: &Design) -> Result<FiguresPlan, Invalid> {
    if !design.bridges().contains(&f.mode_shapes_bridge) {
        return Err(invalid(
            "figures.mode_shapes_bridge",
            f.mode_shapes_bridge,
            "must be a bridge of the design (design.main_bridges or validation_bridges)",
        ));
    }
    if !(1..=12).contains(&f.modes_shown) {
        return Err(invalid("figures.modes_shown", f.modes_shown, "must be an integer in [1, 12]"));
    }
    Ok(FiguresPlan { mode_shapes_bridge: f.mode_shapes_bridge, modes_shown: f.modes_shown as usize })
}

#[cfg(test)]
mod tests {
    use super::*;
    use road::RoadClass;

    fn figures(text: &str) -> Result<FiguresPlan, String> {
        let raw: RawFigures = toml::from_str(text).map_err(|e| e.message().to_string())?;
        let design = Design {
            main_bridges: vec![1],
            validation_bridges: vec![6],
            load_cases: vec![1],
            speeds_kmh: vec![60.0],
            road_classes: vec![RoadClass::Good],
            replicates: 1,
        };
        check(raw, &design).map_err(|e| e.to_string())
    }

    #[test]
    fn the_bridge_drawn_is_one_of_the_design() {
        let f = figures("mode_shapes_bridge = 6\nmodes_shown = 12").unwrap();
        assert_eq!((f.mode_shapes_bridge, f.modes_shown), (6, 12));
        assert!(figures("mode_shapes_bridge = 2\nmodes_shown = 4")
            .unwrap_err()
            .starts_with("`figures.mode_shapes_bridge` = 2: must be a bridge of the design"));
        assert_eq!(figures("mode_shapes_bridge = 1\nmodes_shown = 0").unwrap_err(), "`figures.modes_shown` = 0: must be an integer in [1, 12]");
        assert!(figures("mode_shapes_bridge = -1\nmodes_shown = 4").unwrap_err().contains("invalid value: integer `-1`"));
        assert!(figures("mode_shapes_bridge = 1").unwrap_err().starts_with("missing field `modes_shown`"));
    }
}
