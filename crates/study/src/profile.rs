//! A cell's road profile: its spec from the plan, and the one way to draw it.
//!
//! Three sources (`road.source`): a synthetic profile of the cell's class (Eq. 3), a matched
//! one (Eq. 3 with the PSD fitted to `road.file`, waviness included), or a window of the
//! measured profile itself. A window covers what a synthetic profile covers, from
//! -(approach_m + lead_m) to span + run_out_m in bridge coordinates; its start in the file's
//! coordinates is the offset: drawn from the cell's stream (`road.window = "random"`: a whole
//! number of file samples, uniformly among those that keep the window inside the file), or
//! x0 itself (`"aligned"`: the file's x = 0 at the entry support).

use std::sync::Arc;

use config::{profile_points, profile_x0_m, RoadPlan, Source, Window};
use rng::{stream, uniform};
use road::measured::Uniform;
use road::{synthesize, Profile, ProfileSpec, Psd, RoadClass};

use super::Cell;

/// The name of the profiles' random streams (`rng::stream(seed, STREAM, cell id)`).
pub const STREAM: &str = "profiles";

/// A window of a measured profile.
#[derive(Debug, Clone, PartialEq)]
pub struct WindowSpec {
    /// blake3 of the file's bytes (with `track`, what names the data).
    pub file_blake3: String,
    pub track: usize,
    /// The window's first point in the file's coordinates, m (the offset).
    pub start_m: f64,
    /// The window's grid in bridge coordinates.
    pub x0_m: f64,
    pub spacing_m: f64,
    pub points: usize,
    /// The track on its uniform grid.
    pub data: Arc<Uniform>,
}

/// What determines one crossing's road besides its random stream.
#[derive(Debug, Clone, PartialEq)]
pub enum RoadSpec {
    /// Eq. (3): synthetic (the class's PSD) and matched (the file's fitted PSD) roads.
    Synthetic(ProfileSpec),
    /// A window of a measured profile (`road.source = "file"`).
    Window(WindowSpec),
}

/// The spec of a profile of `class` for a bridge of `span_m` (Eq. 3, w = 2): from
/// `approach_m + lead_m` before the entry support to `run_out_m` beyond the exit support.
/// `phi_n0` is the class's roughness; a class the plan does not list gets the configured
/// convention's value (0 for `explicit`).
pub fn class_spec(road: &RoadPlan, class: RoadClass, span_m: f64) -> ProfileSpec {
    let phi_n0 = road.phi_n0_m3.get(&class).copied().or_else(|| road.convention.map(|c| c.phi_n0(class))).unwrap_or(0.0);
    ProfileSpec {
        psd: Psd { phi_n0, n1: road.n1_cycle_per_m, n2: road.n2_cycle_per_m, bands: road.bands, w: road::psd::PAPER_W },
        x0_m: profile_x0_m(road),
        spacing_m: road.spacing_m,
        points: profile_points(road, span_m),
    }
}

/// The spec of cell `cell`'s road on a bridge of `span_m`, under the plan's road source. For
/// a random window the offset is drawn here, from the cell's stream.
pub fn spec_of(road: &RoadPlan, cell: &Cell, span_m: f64, seed: u64) -> RoadSpec {
    let base = class_spec(road, cell.class, span_m);
    let Some(m) = &road.measured else { return RoadSpec::Synthetic(base) };
    match (m.source, m.window) {
        (Source::File, Some(window)) => {
            let u = &m.profile;
            let needed = (base.points - 1) as f64 * base.spacing_m;
            let start_m = match window {
                Window::Aligned => base.x0_m,
                Window::Random => {
                    // Start indices 0..=last keep the window inside the file (checked with the plan).
                    let last = ((u.length_m() - needed) / u.spacing_m + 1e-9).floor().max(0.0) as usize;
                    let i = ((uniform(&mut stream(seed, STREAM, &cell.id())) * (last + 1) as f64) as usize).min(last);
                    u.x0_m + i as f64 * u.spacing_m
                }
            };
            RoadSpec::Window(WindowSpec {
                file_blake3: m.file_blake3.clone(),
                track: m.track,
                start_m,
                x0_m: base.x0_m,
                spacing_m: base.spacing_m,
                points: base.points,
                data: m.profile.clone(),
            })
        }
        _ => RoadSpec::Synthetic(ProfileSpec { psd: m.matched_psd(road.n1_cycle_per_m, road.n2_cycle_per_m, road.bands), ..base }),
    }
}

/// The profile of the cell named `cell_id`: the function every stage and command uses.
pub fn profile_of(spec: &RoadSpec, seed: u64, cell_id: &str) -> Profile {
    match spec {
        RoadSpec::Synthetic(s) => synthesize(s, &mut stream(seed, STREAM, cell_id)),
        RoadSpec::Window(w) => Profile { x0_m: w.x0_m, ..w.data.window(w.start_m, w.spacing_m, w.points) },
    }
}
