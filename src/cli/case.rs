//! The case file of `repro simulate`, read and checked like the configuration: every key for
//! its type and range, unknown keys refused, before anything runs. A bad value is an error that
//! names the key, the value and what is allowed (exit 2).

use std::path::{Path, PathBuf};

use thiserror::Error;

use crate::road::RoadClass;

#[derive(Debug, Error, PartialEq)]
pub enum CaseError {
    #[error("cannot read {path}: {why}")]
    Read { path: PathBuf, why: String },
    #[error("{path}: not valid TOML: {why}")]
    Syntax { path: PathBuf, why: String },
    #[error("{path}: `{key}` = {value}: {allowed}")]
    Invalid { path: PathBuf, key: String, value: String, allowed: String },
}

impl CaseError {
    /// The key the error is about (`None` for read and syntax errors).
    pub fn key(&self) -> Option<&str> {
        match self {
            CaseError::Invalid { key, .. } => Some(key),
            _ => None,
        }
    }
}

/// The bridge a case crosses.
#[derive(Debug, Clone, PartialEq)]
pub enum BridgeCase {
    /// A bridge of `--config`, by id (its cached modes).
    Pipeline { id: u32 },
    /// A simply supported uniform beam with closed-form modes.
    Beam { span_m: f64, ei_n_m2: f64, mass_kg_per_m: f64, damping_ratio: f64, n_modes: usize },
}

#[derive(Debug, Clone, PartialEq)]
pub enum VehicleCase {
    /// The truck of `--config`.
    Hs20,
    MovingForce {
        force_n: f64,
    },
    SprungMass {
        mass_kg: f64,
        stiffness_n_per_m: f64,
        damping_ns_per_m: f64,
    },
}

/// The road under the wheels.
#[derive(Debug, Clone, PartialEq)]
pub enum RoadCase {
    /// A random profile of a class (the pipeline's for a pipeline bridge), or `smooth`.
    Class { class: RoadClass, replicate: u32 },
    /// A measured or designed profile (CSV or ERD), resolved against the case file's folder.
    File { path: PathBuf },
}

#[derive(Debug, Clone, PartialEq)]
pub struct RunCase {
    pub speed_m_s: f64,
    /// The speed as given in km/h (it names the case and its random stream as the pipeline does).
    pub speed_kmh: f64,
    /// Whether the case gave `run.speed_kmh` (else `run.speed_m_s`): the key a message names.
    pub speed_kmh_given: bool,
    pub load_case: u8,
    pub road: RoadCase,
    pub approach_m: Option<f64>,
    pub dt_s: Option<f64>,
    pub free_vibration_periods: Option<f64>,
    pub static_correction: Option<bool>,
    pub gravity_m_s2: Option<f64>,
    pub contact: Option<crate::coupled::ContactLaw>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct CaseFile {
    pub bridge: BridgeCase,
    pub vehicle: VehicleCase,
    pub run: RunCase,
}

impl CaseFile {
    /// Whether the case reads anything from `--config`: a pipeline bridge, the configured
    /// truck, or a rough road class (its PSD settings).
    pub fn needs_config(&self) -> bool {
        let rough = matches!(&self.run.road, RoadCase::Class { class, .. } if *class != RoadClass::Smooth);
        matches!(self.bridge, BridgeCase::Pipeline { .. }) || self.vehicle == VehicleCase::Hs20 || rough
    }
}

/// Reads and checks a case file.
pub fn load(path: &Path) -> Result<CaseFile, CaseError> {
    let text =
        crate::plan::read_text(path, crate::plan::MAX_FILE_BYTES).map_err(|e| CaseError::Read { path: path.to_path_buf(), why: e.to_string() })?;
    parse(&text, path)
}

/// Parses and checks case-file text (`path` names it in errors).
pub fn parse(text: &str, path: &Path) -> Result<CaseFile, CaseError> {
    let doc: toml::Table =
        text.parse().map_err(|e: toml::de::Error| CaseError::Syntax { path: path.to_path_buf(), why: e.to_string().trim().to_string() })?;
    let c = Checker { path };
    c.only(&doc, "", &["bridge", "vehicle", "run"])?;
    let bridge = c.bridge(c.table(&doc, "bridge")?)?;
    let vehicle = c.vehicle(c.table(&doc, "vehicle")?)?;
    let run = c.run(c.table(&doc, "run")?)?;
    Ok(CaseFile { bridge, vehicle, run })
}

struct Checker<'a> {
    path: &'a Path,
}

fn show(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) if s.len() > 60 => {
            format!("{:?}... ({} characters)", &s[..s.char_indices().nth(40).map_or(s.len(), |(i, _)| i)], s.chars().count())
        }
        toml::Value::String(s) => format!("{s:?}"),
        other => {
            let t = other.to_string();
            if t.len() > 60 {
                format!("{}...", &t[..t.char_indices().nth(40).map_or(t.len(), |(i, _)| i)])
            } else {
                t
            }
        }
    }
}

impl Checker<'_> {
    fn err(&self, key: &str, value: impl Into<String>, allowed: &str) -> CaseError {
        CaseError::Invalid { path: self.path.to_path_buf(), key: key.to_string(), value: value.into(), allowed: allowed.to_string() }
    }

    fn table<'t>(&self, doc: &'t toml::Table, name: &str) -> Result<&'t toml::Table, CaseError> {
        match doc.get(name) {
            Some(toml::Value::Table(t)) => Ok(t),
            Some(v) => Err(self.err(name, show(v), "must be a table ([bridge], [vehicle], [run])")),
            None => Err(self.err(name, "(missing)", "every case file has [bridge], [vehicle] and [run]")),
        }
    }

    /// Refuses keys outside `allowed`.
    fn only(&self, t: &toml::Table, prefix: &str, allowed: &[&str]) -> Result<(), CaseError> {
        for k in t.keys() {
            if !allowed.contains(&k.as_str()) {
                let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                return Err(self.err(&key, show(&t[k]), &format!("unknown key; allowed here: {}", allowed.join(", "))));
            }
        }
        Ok(())
    }

    /// A finite number in [lo, hi] (or (lo, hi] with `open`); integers are accepted.
    fn num(&self, t: &toml::Table, prefix: &str, k: &str, lo: f64, hi: f64, open: bool) -> Result<Option<f64>, CaseError> {
        let key = format!("{prefix}.{k}");
        let b = if open { "(" } else { "[" };
        let allowed = format!("must be a finite number in {b}{}, {}]", crate::plan::checker::show(lo), crate::plan::checker::show(hi));
        let v = match t.get(k) {
            None => return Ok(None),
            Some(toml::Value::Float(f)) => *f,
            Some(toml::Value::Integer(i)) => *i as f64,
            Some(v) => return Err(self.err(&key, show(v), &allowed)),
        };
        let ok = v.is_finite() && (if open { v > lo } else { v >= lo }) && v <= hi;
        if ok {
            Ok(Some(v))
        } else {
            Err(self.err(&key, crate::plan::checker::show(v), &allowed))
        }
    }

    fn need(&self, v: Option<f64>, key: &str, allowed: &str) -> Result<f64, CaseError> {
        v.ok_or_else(|| self.err(key, "(missing)", allowed))
    }

    /// An integer in [lo, hi].
    fn int(&self, t: &toml::Table, prefix: &str, k: &str, lo: i64, hi: i64) -> Result<Option<i64>, CaseError> {
        let key = format!("{prefix}.{k}");
        let allowed = format!("must be an integer in [{lo}, {hi}]");
        match t.get(k) {
            None => Ok(None),
            Some(toml::Value::Integer(i)) if (lo..=hi).contains(i) => Ok(Some(*i)),
            Some(v) => Err(self.err(&key, show(v), &allowed)),
        }
    }

    fn string<'t>(&self, t: &'t toml::Table, prefix: &str, k: &str, allowed: &[&str]) -> Result<Option<&'t str>, CaseError> {
        let key = format!("{prefix}.{k}");
        let names: Vec<String> = allowed.iter().map(|a| format!("{a:?}")).collect();
        let msg = format!("must be one of {}", names.join(", "));
        match t.get(k) {
            None => Ok(None),
            Some(toml::Value::String(s)) if allowed.contains(&s.as_str()) => Ok(Some(s.as_str())),
            Some(v) => Err(self.err(&key, show(v), &msg)),
        }
    }

    fn bridge(&self, t: &toml::Table) -> Result<BridgeCase, CaseError> {
        let kind = self
            .string(t, "bridge", "kind", &["pipeline", "beam"])?
            .ok_or_else(|| self.err("bridge.kind", "(missing)", "must be \"pipeline\" (a bridge of --config) or \"beam\""))?;
        if kind == "pipeline" {
            self.only(t, "bridge", &["kind", "id"])?;
            let id = self
                .int(t, "bridge", "id", 1, u32::MAX as i64)?
                .ok_or_else(|| self.err("bridge.id", "(missing)", "a pipeline bridge needs the id of a [[bridges]] entry of --config"))?;
            return Ok(BridgeCase::Pipeline { id: id as u32 });
        }
        self.only(t, "bridge", &["kind", "span_m", "ei_n_m2", "mass_kg_per_m", "damping_ratio", "n_modes"])?;
        let span_m =
            self.need(self.num(t, "bridge", "span_m", 0.0, 500.0, true)?, "bridge.span_m", "a beam needs its span, a finite number in (0, 500] m")?;
        let ei_n_m2 = self.need(
            self.num(t, "bridge", "ei_n_m2", 0.0, 1e15, true)?,
            "bridge.ei_n_m2",
            "a beam needs its bending stiffness EI, a finite number in (0, 1e15] N m2",
        )?;
        let mass_kg_per_m = self.need(
            self.num(t, "bridge", "mass_kg_per_m", 0.0, 1e6, true)?,
            "bridge.mass_kg_per_m",
            "a beam needs its mass per length, a finite number in (0, 1e6] kg/m",
        )?;
        let damping_ratio = self.num(t, "bridge", "damping_ratio", 0.0, 0.99, false)?.unwrap_or(0.0);
        let n_modes = self.int(t, "bridge", "n_modes", 1, 200)?.unwrap_or(5) as usize;
        Ok(BridgeCase::Beam { span_m, ei_n_m2, mass_kg_per_m, damping_ratio, n_modes })
    }

    fn vehicle(&self, t: &toml::Table) -> Result<VehicleCase, CaseError> {
        let kind = self
            .string(t, "vehicle", "kind", &["hs20", "moving_force", "sprung_mass"])?
            .ok_or_else(|| self.err("vehicle.kind", "(missing)", "must be \"hs20\" (the truck of --config), \"moving_force\" or \"sprung_mass\""))?;
        match kind {
            "hs20" => {
                self.only(t, "vehicle", &["kind"])?;
                Ok(VehicleCase::Hs20)
            }
            "moving_force" => {
                self.only(t, "vehicle", &["kind", "force_n"])?;
                let force_n = self.need(
                    self.num(t, "vehicle", "force_n", 0.0, 1e9, true)?,
                    "vehicle.force_n",
                    "a moving force needs force_n, a finite number in (0, 1e9] N (downward)",
                )?;
                Ok(VehicleCase::MovingForce { force_n })
            }
            _ => {
                self.only(t, "vehicle", &["kind", "mass_kg", "stiffness_n_per_m", "damping_ns_per_m"])?;
                let mass_kg = self.need(
                    self.num(t, "vehicle", "mass_kg", 0.0, 1e7, true)?,
                    "vehicle.mass_kg",
                    "a sprung mass needs mass_kg, a finite number in (0, 1e7] kg",
                )?;
                let stiffness_n_per_m = self.need(
                    self.num(t, "vehicle", "stiffness_n_per_m", 0.0, 1e12, true)?,
                    "vehicle.stiffness_n_per_m",
                    "a sprung mass needs stiffness_n_per_m, a finite number in (0, 1e12] N/m",
                )?;
                let damping_ns_per_m = self.num(t, "vehicle", "damping_ns_per_m", 0.0, 1e12, false)?.unwrap_or(0.0);
                Ok(VehicleCase::SprungMass { mass_kg, stiffness_n_per_m, damping_ns_per_m })
            }
        }
    }

    fn run(&self, t: &toml::Table) -> Result<RunCase, CaseError> {
        self.only(
            t,
            "run",
            &[
                "speed_kmh",
                "speed_m_s",
                "load_case",
                "road_class",
                "road_file",
                "replicate",
                "approach_m",
                "dt_s",
                "integrator",
                "free_vibration_periods",
                "static_correction",
                "gravity_m_s2",
                "contact",
            ],
        )?;
        let kmh = self.num(t, "run", "speed_kmh", 0.0, 300.0, true)?;
        let ms = self.num(t, "run", "speed_m_s", 0.0, 300.0 / 3.6, true)?;
        let speed_kmh_given = kmh.is_some();
        let (speed_m_s, speed_kmh) = match (kmh, ms) {
            (Some(v), None) => (v / 3.6, v),
            (None, Some(v)) => (v, v * 3.6),
            (Some(_), Some(_)) => {
                return Err(self.err("run.speed_m_s", "(given with run.speed_kmh)", "give exactly one of run.speed_kmh and run.speed_m_s"))
            }
            (None, None) => return Err(self.err("run.speed_kmh", "(missing)", "give exactly one of run.speed_kmh and run.speed_m_s")),
        };
        let load_case = self.int(t, "run", "load_case", 1, 2)?.unwrap_or(1) as u8;
        let names: Vec<&str> = [RoadClass::Smooth].into_iter().chain(RoadClass::ROUGH).map(RoadClass::name).collect();
        let class = self.string(t, "run", "road_class", &names)?;
        let replicate = self.int(t, "run", "replicate", 1, 10_000)?.unwrap_or(1) as u32;
        let road = match (class, t.get("road_file")) {
            (Some(c), None) => {
                RoadCase::Class { class: RoadClass::from_name(c).ok_or_else(|| self.err("run.road_class", c, "must be a road class"))?, replicate }
            }
            (None, Some(toml::Value::String(f))) if !f.is_empty() => RoadCase::File { path: self.path.parent().unwrap_or(Path::new(".")).join(f) },
            (None, Some(v)) => {
                return Err(self.err("run.road_file", show(v), "must be the path of a profile file (CSV or ERD), relative to the case file"))
            }
            (Some(_), Some(_)) => {
                return Err(self.err("run.road_file", "(given with run.road_class)", "give exactly one of run.road_class and run.road_file"))
            }
            (None, None) => {
                return Err(self.err("run.road_class", "(missing)", &format!("give run.road_class (one of {}) or run.road_file", names.join(", "))))
            }
        };
        self.string(t, "run", "integrator", &["rk4"])?;
        let static_correction = match t.get("static_correction") {
            None => None,
            Some(toml::Value::Boolean(b)) => Some(*b),
            Some(v) => return Err(self.err("run.static_correction", show(v), "must be true or false")),
        };
        Ok(RunCase {
            speed_m_s,
            speed_kmh,
            speed_kmh_given,
            load_case,
            road,
            approach_m: self.num(t, "run", "approach_m", 0.0, 10_000.0, false)?,
            dt_s: self.num(t, "run", "dt_s", 0.0, 0.1, true)?,
            free_vibration_periods: self.num(t, "run", "free_vibration_periods", 0.0, 100.0, false)?,
            static_correction,
            // A planet's: the impact factor divides by the static deflection the weight makes (Eq. 8).
            gravity_m_s2: self.num(t, "run", "gravity_m_s2", 1.0, 100.0, false)?,
            contact: match self.string(t, "run", "contact", &["unilateral", "linear"])? {
                Some("linear") => Some(crate::coupled::ContactLaw::Linear),
                Some(_) => Some(crate::coupled::ContactLaw::Unilateral),
                None => None,
            },
        })
    }
}
