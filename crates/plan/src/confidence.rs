//! `[confidence]`: the road surface index of Eq. (11) per road class, and the confidence level
//! of the report's refit of Eq. (11).

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use config::checker::{invalid, num, Invalid};
use road::RoadClass;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawConfidence {
    /// The road surface index of Eq. (11) per class.
    pub rsi: BTreeMap<RoadClass, f64>,
    /// The confidence level the refit of Eq. (11) gives every design value.
    #[serde(default = "default_refit_level")]
    pub refit_level: f64,
}

fn default_refit_level() -> f64 {
    0.99
}

#[derive(Debug, Clone, Serialize)]
pub struct ConfidencePlan {
    pub rsi: BTreeMap<RoadClass, f64>,
    pub refit_level: f64,
}

/// Checks the table for the design's road classes (`classes`, from `[design]`): every rough
/// one needs its index.
pub fn check(c: RawConfidence, classes: &[RoadClass]) -> Result<ConfidencePlan, Invalid> {
    for class in classes.iter().filter(|c| **c != RoadClass::Smooth) {
        let key = format!("confidence.rsi.{}", class.name());
        let v =
            c.rsi.get(class).ok_or_else(|| invalid(&key, "(missing)", "every rough class of design.road_classes needs its road surface index"))?;
        num(&key, *v, 0.0, 1000.0, true)?;
    }
    let refit_level = c.refit_level;
    if !(refit_level.is_finite() && refit_level > 0.5 && refit_level < 1.0) {
        return Err(invalid("confidence.refit_level", refit_level, "must be a finite number in (0.5, 1): a confidence level of a design value"));
    }
    Ok(ConfidencePlan { rsi: c.rsi, refit_level })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn confidence(text: &str, classes: &[RoadClass]) -> Result<ConfidencePlan, String> {
        let raw: RawConfidence = toml::from_str(text).map_err(|e| e.message().to_string())?;
        check(raw, classes).map_err(|e| e.to_string())
    }

    #[test]
    fn every_rough_class_of_the_design_needs_its_index() {
        let c = confidence("rsi = { good = 1.0, poor = 3.0 }", &[RoadClass::Smooth, RoadClass::Good, RoadClass::Poor]).unwrap();
        assert_eq!(c.rsi[&RoadClass::Poor], 3.0);
        // Classes outside the design are kept, not required.
        assert!(confidence("rsi = { good = 1.0, poor = 3.0 }", &[RoadClass::Good]).is_ok());
        let e = confidence("rsi = { good = 1.0 }", &[RoadClass::Good, RoadClass::Poor]).unwrap_err();
        assert_eq!(e, "`confidence.rsi.poor` = (missing): every rough class of design.road_classes needs its road surface index");
        let e = confidence("rsi = { good = 0.0 }", &[RoadClass::Good]).unwrap_err();
        assert_eq!(e, "`confidence.rsi.good` = 0: must be a finite number in (0, 1000]");
        assert!(confidence("rsi = { great = 1.0 }", &[]).unwrap_err().starts_with("unknown variant `great`"));
        assert!(confidence("rsi = { good = 1.0 }\nrsj = 1", &[]).unwrap_err().starts_with("unknown field `rsj`"));
        assert_eq!(confidence("rsi = { good = 1.0 }", &[]).unwrap().refit_level, 0.99);
        let e = confidence("rsi = { good = 1.0 }\nrefit_level = 1.0", &[]).unwrap_err();
        assert!(e.starts_with("`confidence.refit_level` = 1: must be a finite number in (0.5, 1)"), "{e}");
    }
}
