//! `[road] source`: where the crossings' roads come from.
//!
//! - `synthetic` (default): random profiles of each class of `design.road_classes` (Eq. 3).
//! - `file`: windows of a measured profile, `road.file` (CSV or ERD, read by
//!   `road::measured`), one window per crossing: at a seeded random offset (`road.window =
//!   "random"`) or with the file's x = 0 at the bridge's entry support (`"aligned"`).
//! - `matched`: random profiles (Eq. 3) with the PSD fitted to `road.file` (`road::classify`:
//!   Gd(0.1 cycle/m) and the waviness w over `road.fit_n_lo_cycle_per_m` ..
//!   `road.fit_n_hi_cycle_per_m`, Welch segments of `road.welch_segment_m`).
//!
//! The file is read and checked here, when the configuration is checked, so a bad file stops
//! the run (exit 2, naming `road.file`, the line and the reason) before any work. What the
//! plan keeps of it is its content (the track on a uniform grid, not serialised) and its blake3
//! content hash (serialised): keys hold the hash, never the path, so a moved or renamed file
//! with the same bytes recomputes nothing.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::{Deserialize, Deserializer, Serialize};

use super::checker::{invalid, num, one_of, Invalid};
use road::classify::{self, Method};
use road::measured::{self, Format, Uniform};
use road::{Psd, RoadClass};

/// Where the roads come from (`road.source`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Source {
    Synthetic,
    File,
    Matched,
}

impl Source {
    pub const NAMES: [(&'static str, Source); 3] = [("synthetic", Source::Synthetic), ("file", Source::File), ("matched", Source::Matched)];

    pub fn name(self) -> &'static str {
        Self::NAMES.iter().find(|(_, s)| *s == self).map_or("", |(n, _)| n)
    }
}

impl<'de> Deserialize<'de> for Source {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        one_of(d, &Self::NAMES)
    }
}

/// How a crossing's window is placed on a measured profile (`road.window`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Window {
    /// At an offset drawn from the crossing's random stream: replicates see different road.
    Random,
    /// The file's x = 0 at the bridge's entry support: one road, so one crossing per cell.
    Aligned,
}

impl Window {
    pub const NAMES: [(&'static str, Window); 2] = [("random", Window::Random), ("aligned", Window::Aligned)];
}

impl<'de> Deserialize<'de> for Window {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        one_of(d, &Self::NAMES)
    }
}

/// `road.format`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FileFormat {
    Csv,
    Erd,
}

impl FileFormat {
    pub const NAMES: [(&'static str, FileFormat); 2] = [("csv", FileFormat::Csv), ("erd", FileFormat::Erd)];

    fn reader(self) -> Format {
        match self {
            FileFormat::Csv => Format::Csv,
            FileFormat::Erd => Format::Erd,
        }
    }
}

impl<'de> Deserialize<'de> for FileFormat {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        one_of(d, &Self::NAMES)
    }
}

/// The `[road]` keys of a measured road, as written (all optional).
#[derive(Debug, Default, Deserialize)]
pub struct RawSource {
    pub source: Option<Source>,
    pub file: Option<String>,
    pub format: Option<FileFormat>,
    pub track: Option<i64>,
    pub window: Option<Window>,
    pub fit_n_lo_cycle_per_m: Option<f64>,
    pub fit_n_hi_cycle_per_m: Option<f64>,
    pub welch_segment_m: Option<f64>,
}

/// The defaults of the fit, the same as `repro road`'s.
pub const FIT_N_LO: f64 = 0.05;
pub const FIT_N_HI: f64 = 2.0;
pub const WELCH_SEGMENT_M: f64 = 100.0;

/// A measured road, read, checked and classified.
#[derive(Debug, Clone, Serialize)]
pub struct MeasuredRoad {
    pub source: Source,
    /// blake3 of the file's bytes, hex.
    pub file_blake3: String,
    pub format: FileFormat,
    /// 1-based wheel track.
    pub track: usize,
    /// `None` for `matched` (no windows).
    pub window: Option<Window>,
    pub fit_method: Method,
    /// The fit: Gd(0.1 cycle/m) (ISO 8608), w, their standard errors.
    pub fit: classify::Fit,
    pub iso_class: char,
    /// The fit at the paper's n0 = 1/(2 pi) cycle/m, and the paper's class it falls in.
    pub phi_n0_m3: f64,
    pub class: RoadClass,
    /// The track on its uniform grid (not serialised: the hash stands for it).
    #[serde(skip)]
    pub profile: Arc<Uniform>,
    /// The path as written in the configuration, for messages only (never in a key).
    #[serde(skip)]
    pub file: String,
    #[serde(skip)]
    pub path: PathBuf,
}

impl MeasuredRoad {
    /// The PSD of a matched road's profiles: the fit carried to the paper's n0, with the fitted
    /// waviness, over the synthesis band of `[road]`.
    pub fn matched_psd(&self, n1: f64, n2: f64, bands: usize) -> Psd {
        Psd { phi_n0: Psd::phi_n0_from_iso(self.fit.gd_n0_m3, classify::ISO_N0, self.fit.w), n1, n2, bands, w: self.fit.w }
    }
}

fn file_err(file: &str, allowed: String) -> Invalid {
    invalid("road.file", format!("{file:?}"), &allowed)
}

/// Checks the source keys; for `file` and `matched` reads `road.file` (relative to `base`,
/// the configuration's folder), checks and classifies it against `ladder` (the classes of
/// `road.convention`, or the explicit `road.phi_n0_m3`).
pub fn load(raw: &RawSource, base: &Path, ladder: &[(RoadClass, f64)], convention: &str) -> Result<Option<MeasuredRoad>, Invalid> {
    let source = raw.source.unwrap_or(Source::Synthetic);
    if source == Source::Synthetic {
        let given = [
            ("road.file", raw.file.is_some()),
            ("road.format", raw.format.is_some()),
            ("road.track", raw.track.is_some()),
            ("road.window", raw.window.is_some()),
            ("road.fit_n_lo_cycle_per_m", raw.fit_n_lo_cycle_per_m.is_some()),
            ("road.fit_n_hi_cycle_per_m", raw.fit_n_hi_cycle_per_m.is_some()),
            ("road.welch_segment_m", raw.welch_segment_m.is_some()),
        ];
        if let Some((key, _)) = given.iter().find(|g| g.1) {
            let which = if *key == "road.window" { "\"file\"" } else { "\"file\" or \"matched\"" };
            return Err(invalid(key, "(given)", &format!("is only read with road.source = {which}; remove it or set road.source")));
        }
        return Ok(None);
    }
    if source == Source::Matched && raw.window.is_some() {
        return Err(invalid("road.window", "(given)", "is only read with road.source = \"file\" (matched profiles are synthesised, not windows)"));
    }
    let name = source.name();
    let file = match &raw.file {
        Some(f) if !f.trim().is_empty() => f.clone(),
        Some(_) => {
            return Err(file_err(
                "",
                format!("must be the path of a profile file (CSV or ERD), relative to the configuration file, for road.source = \"{name}\""),
            ))
        }
        None => {
            return Err(invalid(
                "road.file",
                "(missing)",
                &format!("road.source = \"{name}\" needs road.file, the path of a profile file (CSV or ERD), relative to the configuration file"),
            ))
        }
    };
    let path = base.join(&file);
    let format = raw.format.unwrap_or(if Format::guess(&file) == Format::Erd { FileFormat::Erd } else { FileFormat::Csv });
    let bytes = super::parse::read_bounded(&path, super::parse::MAX_PROFILE_BYTES)
        .map_err(|e| file_err(&file, format!("cannot read {}: {e}", path.display())))?;
    let file_blake3 = blake3::hash(&bytes).to_hex().to_string();
    let text = String::from_utf8(bytes)
        .map_err(|e| file_err(&file, format!("not a text file (byte {} is not UTF-8); CSV and text ERD are read", e.utf8_error().valid_up_to())))?;
    let fmt = match format {
        FileFormat::Csv => "csv",
        FileFormat::Erd => "erd",
    };
    let m = measured::read(&text, format.reader()).map_err(|e| file_err(&file, format!("read as {fmt}: {e}")))?;
    let track = raw.track.unwrap_or(1);
    if track < 1 || track as usize > m.tracks.len() {
        return Err(invalid(
            "road.track",
            track,
            &format!("must be a wheel track of road.file, 1 to {} ({} holds {} track(s))", m.tracks.len(), file, m.tracks.len()),
        ));
    }
    let track = track as usize;
    let u = m.uniform(track - 1).map_err(|e| file_err(&file, e.to_string()))?;
    let lo = num("road.fit_n_lo_cycle_per_m", raw.fit_n_lo_cycle_per_m.unwrap_or(FIT_N_LO), 0.0, 100.0, true)?;
    let hi = num("road.fit_n_hi_cycle_per_m", raw.fit_n_hi_cycle_per_m.unwrap_or(FIT_N_HI), 0.0, 100.0, true)?;
    if lo >= hi {
        return Err(invalid("road.fit_n_lo_cycle_per_m", lo, &format!("must be below road.fit_n_hi_cycle_per_m = {hi}")));
    }
    let seg = num("road.welch_segment_m", raw.welch_segment_m.unwrap_or(WELCH_SEGMENT_M), 0.0, 1e6, true)?;
    let method = Method { segment_m: seg, n_lo_cycle_per_m: lo, n_hi_cycle_per_m: hi };
    let (c, _, _) = classify::classify(&u.elevation_m, u.spacing_m, method, ladder).map_err(|e| {
        file_err(&file, format!("its PSD cannot be fitted: {e} (see road.fit_n_lo_cycle_per_m, road.fit_n_hi_cycle_per_m, road.welch_segment_m)"))
    })?;
    let class = c.paper.as_ref().map(|p| p.class).ok_or_else(|| {
        invalid(
            "road.convention",
            convention,
            "gives no class ladder to place the measured road in (with \"explicit\", road.phi_n0_m3 must give the classes)",
        )
    })?;
    if !c.fit.w.is_finite() || c.fit.w <= 0.0 || c.fit.w > 10.0 {
        return Err(file_err(&file, format!("the fitted waviness w = {} is outside (0, 10]: not a road PSD", c.fit.w)));
    }
    Ok(Some(MeasuredRoad {
        source,
        file_blake3,
        format,
        track,
        window: (source == Source::File).then(|| raw.window.unwrap_or(Window::Random)),
        fit_method: method,
        iso_class: c.iso.class,
        phi_n0_m3: c.phi_n0_m3,
        class,
        fit: c.fit,
        profile: Arc::new(u),
        file,
        path,
    }))
}

/// `design.road_classes` for a measured road: left out (empty), it becomes the estimated
/// class; given, it must be exactly that class.
pub fn design_classes(classes: &mut Vec<RoadClass>, m: &MeasuredRoad, convention: &str) -> Result<(), Invalid> {
    if classes.is_empty() {
        classes.push(m.class);
        return Ok(());
    }
    if classes.as_slice() != [m.class] {
        let given: Vec<&str> = classes.iter().map(|c| c.name()).collect();
        return Err(invalid(
            "design.road_classes",
            format!("{given:?}"),
            &format!(
                "with road.source = \"{}\" the study has one road, road.file = {:?}, estimated as class {:?} (phi(n0) = {:.3e} m3 at n0 = 1/(2 pi), ISO 8608 class {}, under road.convention = {convention}): leave design.road_classes out or list exactly [{:?}]",
                m.source.name(),
                m.file,
                m.class.name(),
                m.phi_n0_m3,
                m.iso_class,
                m.class.name()
            ),
        ));
    }
    Ok(())
}

/// A window of a file road covers what a synthetic profile covers: `needed_m` for bridge
/// `id` (from `road.approach_m + road.lead_m + span + road.run_out_m` on the grid), from
/// `x0_m` (bridge coordinates). Random windows need a file at least that long; an aligned
/// window needs the file to cover [x0, x0 + needed] in its own coordinates. `aligned` also
/// gives one road per cell: one replicate.
pub fn check_windows(m: &MeasuredRoad, x0_m: f64, needs: &[(u32, f64, f64)], replicates: u32) -> Result<(), Invalid> {
    let Some(window) = m.window else { return Ok(()) };
    let u = &m.profile;
    let (start, end) = (u.x0_m, u.x0_m + u.length_m());
    for &(id, span_m, needed_m) in needs {
        let why = format!("bridge {id}'s crossing needs {needed_m:.2} m of road (road.approach_m + road.lead_m + span {span_m} m + road.run_out_m, on the road.spacing_m grid)");
        let fix = "give a longer profile, shorten road.approach_m or road.run_out_m, or use road.source = \"matched\" (synthetic profiles with the file's PSD)";
        match window {
            Window::Random if u.length_m() < needed_m => {
                return Err(file_err(&m.file, format!("its profile is {:.2} m long (x from {start} to {end} m); {why}: {fix}", u.length_m())));
            }
            Window::Aligned if start > x0_m + 1e-9 || end < x0_m + needed_m - 1e-9 => {
                return Err(file_err(&m.file, format!("with road.window = \"aligned\" its x must cover [{x0_m}, {:.2}] m (x = 0 at the entry support), the file covers [{start}, {end}] m; {why}: {fix}, or road.window = \"random\"", x0_m + needed_m)));
            }
            _ => {}
        }
    }
    if window == Window::Aligned && replicates != 1 {
        return Err(invalid("design.replicates", replicates, "must be 1 with road.window = \"aligned\": every replicate would cross the same road (use road.window = \"random\" or road.source = \"matched\" for replicates)"));
    }
    Ok(())
}
