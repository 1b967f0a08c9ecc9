//! `[statistics]`: the chi-square test of the impact factors' distribution (intervals, level,
//! fitting method, interval scheme, merging of sparse intervals).

use serde::{Deserialize, Serialize};

use config::checker::{invalid, num, Invalid};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawStatistics {
    pub intervals: u32,
    pub level: f64,
    pub fit: stats::FitMethod,
    pub interval_scheme: stats::Intervals,
    /// Merge adjacent intervals expecting fewer values than this (0: never, the paper's method).
    #[serde(default)]
    pub min_expected: f64,
    /// Resamples of the bootstrap over replicates behind every reproduction check's interval.
    #[serde(default = "default_bootstrap_resamples")]
    pub bootstrap_resamples: u32,
    /// Central probability of the bootstrap intervals.
    #[serde(default = "default_bootstrap_level")]
    pub bootstrap_level: f64,
    /// Permutations of the test of "no speed effect" (the report's trend checks).
    #[serde(default = "default_permutations")]
    pub permutations: u32,
}

fn default_permutations() -> u32 {
    999
}

fn default_bootstrap_resamples() -> u32 {
    1000
}

fn default_bootstrap_level() -> f64 {
    0.90
}

#[derive(Debug, Clone, Serialize)]
pub struct StatisticsPlan {
    pub intervals: usize,
    pub level: f64,
    pub fit: stats::FitMethod,
    pub interval_scheme: stats::Intervals,
    pub min_expected: f64,
    pub bootstrap_resamples: usize,
    pub bootstrap_level: f64,
    pub permutations: usize,
}

impl TryFrom<RawStatistics> for StatisticsPlan {
    type Error = Invalid;

    fn try_from(s: RawStatistics) -> Result<Self, Invalid> {
        if !(4..=1000).contains(&s.intervals) {
            return Err(invalid("statistics.intervals", s.intervals, "must be an integer in [4, 1000] (3 degrees of freedom are used by the fit)"));
        }
        let level = s.level;
        if !(level.is_finite() && level > 0.0 && level < 1.0) {
            return Err(invalid("statistics.level", level, "must be a finite number in (0, 1)"));
        }
        let min_expected = num("statistics.min_expected", s.min_expected, 0.0, 1e6, false)?;
        if !(10..=100_000).contains(&s.bootstrap_resamples) {
            return Err(invalid("statistics.bootstrap_resamples", s.bootstrap_resamples, "must be an integer in [10, 100000]"));
        }
        let bootstrap_level = s.bootstrap_level;
        if !(bootstrap_level.is_finite() && bootstrap_level > 0.0 && bootstrap_level < 1.0) {
            return Err(invalid("statistics.bootstrap_level", bootstrap_level, "must be a finite number in (0, 1)"));
        }
        if !(19..=100_000).contains(&s.permutations) {
            return Err(invalid(
                "statistics.permutations",
                s.permutations,
                "must be an integer in [19, 100000] (19 is the fewest that can reach p = 0.05)",
            ));
        }
        Ok(StatisticsPlan {
            intervals: s.intervals as usize,
            level,
            fit: s.fit,
            interval_scheme: s.interval_scheme,
            min_expected,
            bootstrap_resamples: s.bootstrap_resamples as usize,
            bootstrap_level,
            permutations: s.permutations as usize,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use stats::{FitMethod, Intervals};

    const OK: &str = "intervals = 10\nlevel = 0.99\nfit = \"moments\"\ninterval_scheme = \"equal-width\"\n";

    fn statistics(text: &str) -> Result<StatisticsPlan, String> {
        let raw: RawStatistics = toml::from_str(text).map_err(|e| e.message().to_string())?;
        StatisticsPlan::try_from(raw).map_err(|e| e.to_string())
    }

    #[test]
    fn statistics_are_read_with_their_spellings() {
        let s = statistics(OK).unwrap();
        assert_eq!((s.intervals, s.level, s.fit, s.interval_scheme, s.min_expected), (10, 0.99, FitMethod::Moments, Intervals::EqualWidth, 0.0));
        let s = statistics(&OK.replace("moments", "maximum-likelihood").replace("equal-width", "equal-probability")).unwrap();
        assert_eq!((s.fit, s.interval_scheme), (FitMethod::MaximumLikelihood, Intervals::EqualProbability));
        assert_eq!(statistics(&format!("{OK}min_expected = 5")).unwrap().min_expected, 5.0);
    }

    #[test]
    fn bad_statistics_name_the_key() {
        for (from, to, want) in [
            ("intervals = 10", "intervals = 3", "`statistics.intervals` = 3: must be an integer in [4, 1000]"),
            ("level = 0.99", "level = 1.0", "`statistics.level` = 1: must be a finite number in (0, 1)"),
            ("level = 0.99", "level = nan", "`statistics.level` = NaN"),
            ("\"equal-width\"\n", "\"equal-width\"\nmin_expected = -1.0\n", "`statistics.min_expected` = -1"),
            ("\"moments\"", "\"median\"", "unknown variant `median`"),
            ("\"equal-width\"\n", "\"equal-width\"\npermutations = 18\n", "`statistics.permutations` = 18: must be an integer in [19, 100000]"),
            ("\"equal-width\"", "\"equal\"", "unknown variant `equal`"),
        ] {
            assert!(OK.contains(from), "{from}");
            let e = statistics(&OK.replacen(from, to, 1)).unwrap_err();
            assert!(e.starts_with(want), "{to}: {e}");
        }
    }
}
