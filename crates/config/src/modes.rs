//! `[modes]`: which modes of the finite-element model are kept, and the eigen-solver's settings.

use serde::Deserialize;

use super::checker::{invalid, num, Invalid};
pub use bridge::plan::ModesPlan;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawModes {
    pub cutoff_hz: f64,
    pub min_modes: u32,
    pub max_modes: u32,
    pub support_penalty: f64,
    pub drilling_factor: f64,
    pub tolerance: f64,
}

impl TryFrom<RawModes> for ModesPlan {
    type Error = Invalid;

    fn try_from(m: RawModes) -> Result<Self, Invalid> {
        let cutoff_hz = num("modes.cutoff_hz", m.cutoff_hz, 0.0, 10_000.0, false)?;
        if !(1..=2000).contains(&m.min_modes) {
            return Err(invalid("modes.min_modes", m.min_modes, "must be an integer in [1, 2000]"));
        }
        if m.max_modes < m.min_modes || m.max_modes > 2000 {
            return Err(invalid("modes.max_modes", m.max_modes, &format!("must be at least modes.min_modes = {} and at most 2000", m.min_modes)));
        }
        Ok(ModesPlan {
            cutoff_hz,
            min_modes: m.min_modes as usize,
            max_modes: m.max_modes as usize,
            support_penalty: num("modes.support_penalty", m.support_penalty, 1.0, 1e8, false)?,
            drilling_factor: num("modes.drilling_factor", m.drilling_factor, 0.0, 1.0, true)?,
            tolerance: num("modes.tolerance", m.tolerance, 0.0, 1e-3, true)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const OK: &str = "cutoff_hz = 40.0\nmin_modes = 6\nmax_modes = 60\nsupport_penalty = 1e4\ndrilling_factor = 1e-3\ntolerance = 1e-9\n";

    fn modes(text: &str) -> Result<ModesPlan, String> {
        let raw: RawModes = toml::from_str(text).map_err(|e| e.message().to_string())?;
        ModesPlan::try_from(raw).map_err(|e| e.to_string())
    }

    #[test]
    fn modes_are_read_as_written() {
        let m = modes(OK).unwrap();
        assert_eq!((m.cutoff_hz, m.min_modes, m.max_modes, m.support_penalty, m.tolerance), (40.0, 6, 60, 1e4, 1e-9));
        assert_eq!(modes(&OK.replace("max_modes = 60", "max_modes = 6")).unwrap().max_modes, 6);
    }

    #[test]
    fn bad_modes_name_the_key() {
        for (from, to, want) in [
            ("cutoff_hz = 40.0", "cutoff_hz = -1.0", "`modes.cutoff_hz` = -1: must be a finite number in [0, 10000]"),
            ("min_modes = 6", "min_modes = 0", "`modes.min_modes` = 0: must be an integer in [1, 2000]"),
            ("max_modes = 60", "max_modes = 2", "`modes.max_modes` = 2: must be at least modes.min_modes = 6"),
            ("max_modes = 60", "max_modes = 2001", "`modes.max_modes` = 2001"),
            ("support_penalty = 1e4", "support_penalty = 0.5", "`modes.support_penalty` = 0.5"),
            ("drilling_factor = 1e-3", "drilling_factor = 0.0", "`modes.drilling_factor` = 0: must be a finite number in (0, 1]"),
            ("tolerance = 1e-9", "tolerance = nan", "`modes.tolerance` = NaN"),
            ("min_modes = 6", "min_modes = -6", "invalid value: integer `-6`"),
            ("tolerance = 1e-9\n", "", "missing field `tolerance`"),
        ] {
            assert!(OK.contains(from), "{from}");
            let e = modes(&OK.replacen(from, to, 1)).unwrap_err();
            assert!(e.starts_with(want), "{to}: {e}");
        }
    }
}
