//! The study file of `repro study`: the base configuration, every factor with its range and
//! the reason for it, and the sizes of the design. Everything is checked before any run: a
//! factor's range (with `repro_gsa`'s rules), its keys (each end of the range, and each level,
//! is applied to the base and the configuration checks it), and the cost of the whole design.
//!
//! ```toml
//! base = "../pipeline.toml"
//! seed = 2026
//! max_hours = 2.0                  # the design's estimated cost (2 cores) may not exceed this
//! [morris]
//! trajectories = 10
//! levels = 4
//! [sobol]                          # optional: indices on the factors screening keeps
//! samples = 16                     # N; N (k + 2) runs
//! keep = 8
//! [curves]                         # optional: each kept factor along its range, others at base
//! points = 7
//! [nearest]                        # optional: the configuration nearest the paper (nearest.rs)
//! evaluations = 24                 # new points the search may run
//! config = "paper-nearest.toml"    # written beside the study file, then run fully into
//! results = "paper-nearest"        # this folder of the results directory
//! within = 0.1                     # report the configurations this near the optimum
//! [[factor]]
//! name = "approach"
//! keys = ["road.approach_m"]      # dotted keys, "*" for every entry of an array
//! lo = 20.0
//! hi = 2000.0
//! scale = "log"                    # or "linear"
//! relative = false                 # true: the value multiplies the base's value at each key
//! source = "why this range"
//! [[factor]]
//! name = "tyre law"
//! levels = [{ name = "unilateral", set = { "coupled.contact" = "unilateral" } },
//!           { name = "linear", set = { "coupled.contact" = "linear" } }]
//! source = "..."
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::gsa::{Factor, Scale};
use crate::plan::compose::{at_path, compose};
use crate::plan::Plan;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StudyFile {
    base: PathBuf,
    title: Option<String>,
    #[serde(default = "one")]
    seed: u64,
    #[serde(default = "two")]
    max_hours: f64,
    morris: MorrisSpec,
    sobol: Option<SobolSpec>,
    curves: Option<CurveSpec>,
    nearest: Option<NearestSpec>,
    #[serde(default)]
    factor: Vec<FactorSpec>,
}

fn one() -> u64 {
    1
}
fn two() -> f64 {
    2.0
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MorrisSpec {
    pub trajectories: usize,
    #[serde(default = "four")]
    pub levels: usize,
    /// Bootstrap resamples of the effects, for the interval on mu*.
    #[serde(default = "thousand")]
    pub resamples: usize,
    #[serde(default = "ninety")]
    pub level: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SobolSpec {
    pub samples: usize,
    #[serde(default = "eight")]
    pub keep: usize,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurveSpec {
    #[serde(default = "seven")]
    pub points: usize,
}

/// The search for the configuration nearest the paper (`nearest.rs`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NearestSpec {
    /// New points the search may run.
    #[serde(default = "twenty_four")]
    pub evaluations: usize,
    /// The configuration it writes, relative to the study file.
    #[serde(default = "nearest_config")]
    pub config: PathBuf,
    /// The folder of its full run, inside the results directory.
    #[serde(default = "nearest_results")]
    pub results: String,
    /// The other configurations reported as nearly as near: within this share of the way from
    /// the base's distance to the optimum's.
    #[serde(default = "a_tenth")]
    pub within: f64,
}

fn twenty_four() -> usize {
    24
}
fn nearest_config() -> PathBuf {
    PathBuf::from("paper-nearest.toml")
}
fn nearest_results() -> String {
    "paper-nearest".into()
}
fn a_tenth() -> f64 {
    0.1
}
fn four() -> usize {
    4
}
fn seven() -> usize {
    7
}
fn eight() -> usize {
    8
}
fn thousand() -> usize {
    1000
}
fn ninety() -> f64 {
    0.9
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct FactorSpec {
    name: String,
    #[serde(default)]
    keys: Vec<String>,
    lo: Option<f64>,
    hi: Option<f64>,
    scale: Option<String>,
    #[serde(default)]
    relative: bool,
    #[serde(default)]
    levels: Vec<LevelSpec>,
    source: String,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LevelSpec {
    pub name: String,
    #[serde(default)]
    pub set: BTreeMap<String, toml::Value>,
    #[serde(default)]
    pub unset: Vec<String>,
}

/// How a factor's value is written into a configuration.
#[derive(Debug, Clone)]
pub enum Apply {
    /// The value at every key (times the base's value there when `relative`).
    Keys { keys: Vec<String>, relative: bool },
    /// Level i: its `set` and `unset`.
    Levels(Vec<LevelSpec>),
}

/// One factor: its range (for the estimators), how it is applied, and its reason.
#[derive(Debug, Clone)]
pub struct StudyFactor {
    pub factor: Factor,
    pub apply: Apply,
    pub source: String,
    /// The unit coordinate of the base configuration's own value (NaN where the base is not on
    /// the range, or for levels: the base is the first level's configuration or none).
    pub base_u: f64,
}

impl StudyFactor {
    /// A value's words: the number, or the level's name.
    pub fn describe(&self, value: f64) -> String {
        match &self.apply {
            Apply::Keys { .. } => crate::plot::tick(value),
            Apply::Levels(l) => l.get(value as usize).map_or_else(|| format!("level {value}"), |l| l.name.clone()),
        }
    }
}

/// A checked study.
#[derive(Debug)]
pub struct Study {
    pub path: PathBuf,
    pub title: String,
    pub seed: u64,
    pub max_hours: f64,
    pub morris: MorrisSpec,
    pub sobol: Option<SobolSpec>,
    pub curves: Option<CurveSpec>,
    pub nearest: Option<NearestSpec>,
    pub factors: Vec<StudyFactor>,
    /// The base configuration, composed (every key its file gives), and where it is.
    pub base: toml::Value,
    pub base_path: PathBuf,
}

/// A refusal: the message names the factor or key; `repro study` exits 2 with it.
pub type Refusal = String;

impl Study {
    pub fn load(path: &Path) -> Result<Study, Refusal> {
        let at = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
        let text = crate::plan::read_text(path, crate::plan::MAX_FILE_BYTES).map_err(|e| at(&e))?;
        let file: StudyFile = toml::from_str(&text).map_err(|e| at(&e))?;
        let base_path = path.parent().unwrap_or(Path::new(".")).join(&file.base);
        let base_text = crate::plan::read_text(&base_path, crate::plan::MAX_FILE_BYTES).map_err(|e| at(&format!("base = {:?}: {e}", file.base)))?;
        let composed = compose(&base_text, &base_path).map_err(|e| at(&format!("the base configuration: {e}")))?;
        let base: toml::Value = toml::from_str(composed.as_deref().unwrap_or(&base_text)).map_err(|e| at(&e))?;
        Plan::parse(&base_text, &base_path).map_err(|e| at(&format!("the base configuration: {e}")))?;
        if !(file.max_hours > 0.0 && file.max_hours.is_finite()) {
            return Err(at(&format!("max_hours = {}: must be a number of hours above 0", file.max_hours)));
        }
        if file.factor.is_empty() {
            return Err(at(&"no [[factor]]: a study needs at least one"));
        }
        if let Some(s) = &file.sobol {
            if s.keep == 0 || s.samples < 2 {
                return Err(at(&format!("[sobol] samples = {}, keep = {}: need samples >= 2 and keep >= 1", s.samples, s.keep)));
            }
        }
        if let Some(c) = &file.curves {
            if c.points < 2 {
                return Err(at(&format!("[curves] points = {}: need at least 2", c.points)));
            }
        }
        if let Some(n) = &file.nearest {
            let name_ok = !n.results.is_empty() && n.results.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
            if !name_ok || n.evaluations == 0 || !(n.within >= 0.0 && n.within <= 1.0) {
                return Err(at(&format!(
                    "[nearest] evaluations = {}, results = {:?}, within = {}: need evaluations >= 1, results a folder name of letters, digits, '-' or '_', and within in [0, 1]",
                    n.evaluations, n.results, n.within
                )));
            }
            if n.config.extension().and_then(|e| e.to_str()) != Some("toml") {
                return Err(at(&format!("[nearest] config = {:?}: must name a .toml file", n.config)));
            }
            // It is written beside the study file: never over the study, its base or the paper's
            // default; and its relative paths (road.file) must mean what they mean in the base.
            let dir = path.parent().unwrap_or(Path::new("."));
            let abs = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
            let target = abs(&dir.join(&n.config));
            if target == abs(path) || target == abs(&base_path) || n.config.file_name().is_some_and(|f| f == "pipeline.toml") {
                return Err(at(&format!(
                    "[nearest] config = {:?}: would overwrite the study file, its base or pipeline.toml; name a file of its own",
                    n.config
                )));
            }
            let file = base.get("road").and_then(|r| r.get("file")).and_then(|v| v.as_str()).map(PathBuf::from);
            if let Some(f) = file.filter(|f| f.is_relative()) {
                if abs(target.parent().unwrap_or(Path::new("."))) != abs(base_path.parent().unwrap_or(Path::new("."))) {
                    return Err(at(&format!(
                        "[nearest] config = {:?}: the base reads road.file = {:?} relative to its own folder, so the nearest configuration must be written there too (give config a path into the base's folder)",
                        n.config, f
                    )));
                }
            }
        }
        if !(file.morris.level > 0.0 && file.morris.level < 1.0) || file.morris.resamples == 0 {
            return Err(at(&format!(
                "[morris] level = {}, resamples = {}: need a level in (0, 1) and resamples >= 1",
                file.morris.level, file.morris.resamples
            )));
        }
        let mut factors = Vec::new();
        for f in &file.factor {
            factors.push(factor(f, &base, &base_path).map_err(|e| at(&format!("factor {:?}: {e}", f.name)))?);
        }
        crate::gsa::validate(&factors.iter().map(|f| f.factor.clone()).collect::<Vec<_>>()).map_err(|e| at(&e))?;
        Ok(Study {
            path: path.to_path_buf(),
            title: file.title.unwrap_or_else(|| "A global sensitivity study of the departures".into()),
            seed: file.seed,
            max_hours: file.max_hours,
            morris: file.morris,
            sobol: file.sobol,
            curves: file.curves,
            nearest: file.nearest,
            factors,
            base,
            base_path,
        })
    }

    /// The configuration text with each factor at its value (`values[i]` for factor i; NaN
    /// leaves a factor at the base). The levels are written first, then the keys, so that a
    /// relative factor scales the values a level sets (Table 2 per axle, then its tyre damping
    /// times 0.1), whatever the order of the file.
    pub fn config(&self, values: &[f64]) -> Result<String, String> {
        let mut doc = self.base.clone();
        let levels_first = |f: &&StudyFactor| !matches!(f.apply, Apply::Levels(_));
        let mut order: Vec<(&StudyFactor, f64)> = self.factors.iter().zip(values.iter().copied()).collect();
        order.sort_by_key(|(f, _)| levels_first(f));
        for (f, v) in order {
            if !v.is_nan() {
                apply(&mut doc, &f.apply, v).map_err(|e| format!("factor {:?} = {}: {e}", f.factor.name, f.describe(v)))?;
            }
        }
        toml::to_string(&doc).map_err(|e| e.to_string())
    }

    /// The checked plan of a configuration text from [`Study::config`].
    pub fn plan(&self, text: &str) -> Result<Plan, String> {
        Plan::parse(text, &self.base_path).map_err(|e| e.to_string())
    }
}

/// A factor of the file, checked: its range, its scale, each end (or level) applied to the base
/// and checked by the configuration.
fn factor(f: &FactorSpec, base: &toml::Value, base_path: &Path) -> Result<StudyFactor, String> {
    let (factor, how) = if f.levels.is_empty() {
        if f.keys.is_empty() {
            return Err("needs `keys` (with `lo`, `hi`) or `levels`".into());
        }
        let (Some(lo), Some(hi)) = (f.lo, f.hi) else { return Err("a factor on keys needs `lo` and `hi`".into()) };
        let scale = match f.scale.as_deref().unwrap_or("linear") {
            "linear" => Scale::Linear,
            "log" => Scale::Log,
            other => return Err(format!("scale = {other:?}: must be \"linear\" or \"log\"")),
        };
        (Factor::new(f.name.clone(), lo, hi, scale).map_err(|e| e.to_string())?, Apply::Keys { keys: f.keys.clone(), relative: f.relative })
    } else {
        if !f.keys.is_empty() || f.lo.is_some() || f.hi.is_some() || f.scale.is_some() || f.relative {
            return Err("`levels` excludes `keys`, `lo`, `hi`, `scale` and `relative`".into());
        }
        let n = f.levels.len();
        (
            Factor::new(f.name.clone(), 0.0, (n.max(2) - 1) as f64, Scale::Levels(n as u32)).map_err(|e| e.to_string())?,
            Apply::Levels(f.levels.clone()),
        )
    };
    if f.source.trim().is_empty() {
        return Err("`source` is empty: every range needs its reason".into());
    }
    // Each end of the range, or each level, must make a configuration the checks accept.
    let ends: Vec<f64> = match &how {
        Apply::Keys { .. } => vec![factor.lo, factor.hi],
        Apply::Levels(l) => (0..l.len()).map(|i| i as f64).collect(),
    };
    for v in ends {
        let mut doc = base.clone();
        apply(&mut doc, &how, v)?;
        let text = toml::to_string(&doc).map_err(|e| e.to_string())?;
        Plan::parse(&text, base_path).map_err(|e| format!("at {}: {e}", describe(&how, v)))?;
    }
    let base_u = match &how {
        Apply::Keys { keys, relative } => {
            let b = if *relative { Some(1.0) } else { value_at(base, &keys[0]) };
            b.map_or(f64::NAN, |b| unit(&factor, b))
        }
        Apply::Levels(_) => f64::NAN,
    };
    Ok(StudyFactor { factor, apply: how, source: f.source.clone(), base_u })
}

fn describe(apply: &Apply, v: f64) -> String {
    match apply {
        Apply::Keys { .. } => format!("{v}"),
        Apply::Levels(l) => format!("level {:?}", l[v as usize].name),
    }
}

/// The unit coordinate of value `v` on the factor's range (NaN off it).
pub(super) fn unit(f: &Factor, v: f64) -> f64 {
    let u = match f.scale {
        Scale::Log if v > 0.0 => (v.ln() - f.lo.ln()) / (f.hi.ln() - f.lo.ln()),
        Scale::Log => f64::NAN,
        _ => (v - f.lo) / (f.hi - f.lo),
    };
    if (-1e-12..=1.0 + 1e-12).contains(&u) {
        u.clamp(0.0, 1.0)
    } else {
        f64::NAN
    }
}

/// The base's number at a dotted key (the first entry for "*").
fn value_at(base: &toml::Value, key: &str) -> Option<f64> {
    let mut doc = base.clone();
    let mut out = None;
    at_path(&mut doc, key, &mut |t, last| {
        if out.is_none() {
            out = t.get(last).and_then(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)));
        }
        Ok(())
    })
    .ok()?;
    out
}

/// Creates the tables a plain dotted key's parents name where the document has none (an
/// optional section such as `[response]`); keys through arrays are left to `at_path`.
fn with_tables(doc: &mut toml::Value, key: &str) {
    let segs: Vec<&str> = key.split('.').collect();
    let mut at = doc;
    for s in &segs[..segs.len().saturating_sub(1)] {
        let toml::Value::Table(t) = at else { return };
        at = t.entry(s.to_string()).or_insert_with(|| toml::Value::Table(toml::Table::new()));
    }
}

/// Writes value `v` of a factor into `doc` (`relative`: times the value `doc` has there).
fn apply(doc: &mut toml::Value, a: &Apply, v: f64) -> Result<(), String> {
    match a {
        Apply::Keys { keys, relative } => {
            for k in keys {
                at_path(doc, k, &mut |t, last| {
                    let old = t.get(last).cloned();
                    let x = if *relative {
                        let b = old.as_ref().and_then(|o| o.as_float().or_else(|| o.as_integer().map(|i| i as f64))).ok_or_else(|| {
                            format!("`{k}`: relative needs a number in the base, which has {}", old.as_ref().map_or("none".into(), |o| o.to_string()))
                        })?;
                        b * v
                    } else {
                        v
                    };
                    // An integer key stays an integer (rounded).
                    let new = match old {
                        Some(toml::Value::Integer(_)) => toml::Value::Integer(x.round() as i64),
                        _ => toml::Value::Float(x),
                    };
                    t.insert(last.to_string(), new);
                    Ok(())
                })?;
            }
        }
        Apply::Levels(levels) => {
            let l = levels.get(v as usize).ok_or_else(|| format!("level {v} of {}", levels.len()))?;
            for (k, x) in &l.set {
                with_tables(doc, k);
                at_path(doc, k, &mut |t, last| {
                    t.insert(last.to_string(), x.clone());
                    Ok(())
                })?;
            }
            for k in &l.unset {
                at_path(doc, k, &mut |t, last| {
                    t.remove(last);
                    Ok(())
                })?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn doc() -> toml::Value {
        toml::from_str("[road]\nbands = 1000\napproach_m = 200.0\n[[axles]]\nc = 2000.0\n[[axles]]\nc = 3000.0\n").unwrap()
    }

    #[test]
    fn a_value_is_written_scaled_rounded_or_as_a_level() {
        let mut d = doc();
        apply(&mut d, &Apply::Keys { keys: vec!["axles.*.c".into()], relative: true }, 0.5).unwrap();
        assert_eq!((d["axles"][0]["c"].as_float(), d["axles"][1]["c"].as_float()), (Some(1000.0), Some(1500.0)));
        apply(&mut d, &Apply::Keys { keys: vec!["road.bands".into()], relative: false }, 316.2).unwrap();
        assert_eq!(d["road"]["bands"].as_integer(), Some(316), "an integer key stays an integer");
        apply(&mut d, &Apply::Keys { keys: vec!["road.approach_m".into()], relative: false }, 40.0).unwrap();
        assert_eq!(d["road"]["approach_m"].as_float(), Some(40.0));
        let level = LevelSpec {
            name: "strain".into(),
            set: [("response.kind".to_string(), toml::Value::from("bottom-strain"))].into(),
            unset: vec!["road.bands".into()],
        };
        apply(&mut d, &Apply::Levels(vec![level]), 0.0).unwrap();
        assert_eq!(d["response"]["kind"].as_str(), Some("bottom-strain"), "an absent section is made");
        assert!(d["road"].get("bands").is_none());
        // Relative on a key the base lacks is refused, naming it.
        let e = apply(&mut doc(), &Apply::Keys { keys: vec!["road.nothing".into()], relative: true }, 2.0).unwrap_err();
        assert!(e.contains("road.nothing"), "{e}");
    }
}
