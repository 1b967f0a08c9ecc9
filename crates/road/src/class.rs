//! Road classes and the two readings of "the ISO classification" (see `docs/PARAMETERS.md`).

use serde::{Deserialize, Serialize};

/// The paper's five road surface conditions, plus `smooth` (no roughness) for verification.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RoadClass {
    Smooth,
    VeryGood,
    Good,
    Average,
    Poor,
    VeryPoor,
}

impl RoadClass {
    pub const ROUGH: [RoadClass; 5] = [RoadClass::VeryGood, RoadClass::Good, RoadClass::Average, RoadClass::Poor, RoadClass::VeryPoor];

    /// The name used in tables and keys, e.g. `very_good`.
    pub fn name(self) -> &'static str {
        match self {
            RoadClass::Smooth => "smooth",
            RoadClass::VeryGood => "very_good",
            RoadClass::Good => "good",
            RoadClass::Average => "average",
            RoadClass::Poor => "poor",
            RoadClass::VeryPoor => "very_poor",
        }
    }

    pub fn from_name(s: &str) -> Option<RoadClass> {
        [RoadClass::Smooth].into_iter().chain(Self::ROUGH).find(|c| c.name() == s)
    }

    /// Position in the ISO ladder, very good = 0 (ISO class A) ... very poor = 4 (class E).
    fn iso_index(self) -> Option<i32> {
        Self::ROUGH.iter().position(|c| *c == self).map(|i| i as i32)
    }
}

/// How a class name becomes a roughness coefficient phi(n0) of Eq. (4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Convention {
    /// ISO 8608's geometric means at Omega0 = 1 rad/m, 1, 4, 16, 64, 256 x 1e-6 m3, used as
    /// written in Eq. (4) with n0 = 1/(2 pi) cycle/m (the reading of later papers).
    #[serde(rename = "omega-table")]
    OmegaTable,
    /// The true ISO 8608 class PSD, Gd(0.1 cycle/m) = 16, 64, 256, 1024, 4096 x 1e-6 m3,
    /// carried to n0 = 1/(2 pi) along the n^-2 law: phi(n0) = Gd(0.1) (0.1/n0)^2.
    #[serde(rename = "iso8608")]
    Iso8608,
}

impl Convention {
    /// phi(n0) in m3/cycle for a class; 0 for `smooth`.
    pub fn phi_n0(self, class: RoadClass) -> f64 {
        let Some(i) = class.iso_index() else { return 0.0 };
        let ladder = 4f64.powi(i); // each class is 4 times (twice in amplitude) the previous
        match self {
            Convention::OmegaTable => 1e-6 * ladder,
            Convention::Iso8608 => {
                let gd_01 = 16e-6 * ladder;
                gd_01 * (0.1 / super::psd::N0).powi(2)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iso_values_match_parameters_md() {
        let want = [6.32e-6, 25.3e-6, 101e-6, 404e-6, 1617e-6];
        for (c, w) in RoadClass::ROUGH.iter().zip(want) {
            let got = Convention::Iso8608.phi_n0(*c);
            assert!((got / w - 1.0).abs() < 2e-3, "{c:?}: {got} vs {w}");
        }
        assert_eq!(Convention::OmegaTable.phi_n0(RoadClass::Average), 16e-6);
        assert_eq!(Convention::OmegaTable.phi_n0(RoadClass::Smooth), 0.0);
    }

    #[test]
    fn classes_are_ordered_by_a_factor_of_four() {
        for conv in [Convention::OmegaTable, Convention::Iso8608] {
            for w in RoadClass::ROUGH.windows(2) {
                let r = conv.phi_n0(w[1]) / conv.phi_n0(w[0]);
                assert!((r - 4.0).abs() < 1e-12, "{conv:?} {w:?}: {r}");
            }
        }
        let ratio = Convention::Iso8608.phi_n0(RoadClass::Good) / Convention::OmegaTable.phi_n0(RoadClass::Good);
        assert!((ratio - 16.0 * (0.2 * std::f64::consts::PI).powi(2)).abs() < 1e-9);
    }

    #[test]
    fn names_round_trip() {
        for c in [RoadClass::Smooth].into_iter().chain(RoadClass::ROUGH) {
            assert_eq!(RoadClass::from_name(c.name()), Some(c));
        }
        assert_eq!(RoadClass::from_name("excellent"), None);
    }
}
