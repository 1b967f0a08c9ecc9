//! Stage `profiles`: the road profile of every crossing (Eqs. 3-4), and proof of its PSD.
//!
//! The artifact `specs` holds, per crossing, everything that regenerates its profile exactly
//! (PSD, grid, seed; the stream is `rng::stream(seed, "profiles", case id)`), not the
//! profiles themselves: 9 800 profiles would be ~150 MB, and regenerating one by FFT takes a
//! fraction of a millisecond. `coupled` calls [`profile_of`] with a row of `specs`. Both lanes
//! of Load Case II and both wheel tracks of a truck use the case's one profile (paper §5).
//!
//! On a measured road (`road.source = "file"`) a row of `specs` is a window: the file's content
//! hash, the track, the offset (`start_m`, the file's x at the window's start) and the grid; the
//! columns `source`, `w`, `file_blake3`, `track` and `start_m` are added, and the file's track on
//! its uniform grid is the artifact `road` (read by `coupled`). Matched rows carry the fitted
//! PSD (`phi_n0_m3` at n0 = 1/(2 pi), `w`). Synthetic studies write the columns they always did.

use rayon::prelude::*;
use serde::Serialize;

use config::{Design, RoadPlan, Source};
use engine::{Column, Ctx, Handle, Output, Stage, StageError, Table};
use road::{spectrum, Profile, ProfileSpec, Psd, RoadClass};
use study::{cells, profile_of, spec_of, Cell, RoadSpec};

pub const ID: &str = "profiles";

/// Every crossing's road: its specification (the key of its profile).
pub const SPECS: Handle = Handle::new(ID, "specs");
/// A sample profile of each class (`profiles_sample.parquet`).
pub const SAMPLE: Handle = Handle::new(ID, "sample");
/// Every profile's statistics (`profiles_stats.parquet`).
pub const STATS: Handle = Handle::new(ID, "stats");
/// A measured road, when the design reads one.
pub const ROAD: Handle = Handle::new(ID, "road");

pub struct Profiles;

/// What the profiles stage reads: the seed, the design, the road, and each bridge's span.
#[derive(Debug, Clone, Serialize)]
pub struct Params {
    pub seed: u64,
    pub design: Design,
    pub road: RoadPlan,
    /// (bridge id, span) of every bridge of the design.
    pub spans: Vec<(u32, f64)>,
}

impl Params {
    fn span(&self, bridge: u32) -> f64 {
        self.spans.iter().find(|(id, _)| *id == bridge).map_or(0.0, |(_, s)| *s)
    }

    /// The spec of one crossing's profile.
    pub fn spec(&self, c: &Cell) -> RoadSpec {
        spec_of(&self.road, c, self.span(c.bridge), self.seed)
    }
}

impl Stage for Profiles {
    type Params = Params;
    const ID: &'static str = ID;
    const PACKAGE: &'static str = env!("CARGO_PKG_NAME");
    const DEPS: &'static [&'static str] = &[];
    const WRITES: &'static [Handle] = &[SPECS, SAMPLE, STATS, ROAD];

    fn run(&self, plan: &Params, ctx: &Ctx) -> Result<Vec<Output>, StageError> {
        let cases = cells(&plan.design);
        ctx.count("profiles", cases.len() as u64);
        if cases.is_empty() {
            return Err(StageError::failed("the design has no crossings"));
        }
        let specs: Vec<RoadSpec> = cases.iter().map(|c| plan.spec(c)).collect();
        let mut out = vec![
            Output::of(SPECS, &specs_table(plan, &cases, &specs), None)?,
            Output::of(SAMPLE, &sample_table(plan, &cases, &specs), Some("profiles_sample.parquet"))?,
            Output::of(STATS, &stats_table(plan, &cases, &specs), Some("profiles_stats.parquet"))?,
        ];
        if let Some(m) = plan.road.measured.as_ref().filter(|m| m.source == Source::File) {
            let u = &m.profile;
            let n = u.elevation_m.len();
            let t = Table::new()
                .with("x0_m", Column::F64(vec![u.x0_m; n]))
                .with("spacing_m", Column::F64(vec![u.spacing_m; n]))
                .with("elevation_m", Column::F64(u.elevation_m.clone()));
            out.push(Output::of(ROAD, &t, None)?);
        }
        Ok(out)
    }
}

/// The PSD columns of a row: the PSD of a synthetic or matched profile; for a window the fit
/// of the file (for information: a window's key holds its hash and offset, not these).
fn psd_of(plan: &Params, s: &RoadSpec) -> (Psd, f64, f64, usize) {
    match s {
        RoadSpec::Synthetic(p) => (p.psd, p.x0_m, p.spacing_m, p.points),
        RoadSpec::Window(w) => {
            let r = &plan.road;
            let psd = r.measured.as_ref().map_or(Psd { phi_n0: 0.0, n1: r.n1_cycle_per_m, n2: r.n2_cycle_per_m, bands: r.bands, w: 2.0 }, |m| {
                m.matched_psd(r.n1_cycle_per_m, r.n2_cycle_per_m, r.bands)
            });
            (psd, w.x0_m, w.spacing_m, w.points)
        }
    }
}

fn specs_table(plan: &Params, cases: &[Cell], road_specs: &[RoadSpec]) -> Table {
    let specs: Vec<ProfileSpec> =
        road_specs.iter().map(|s| psd_of(plan, s)).map(|(psd, x0_m, spacing_m, points)| ProfileSpec { psd, x0_m, spacing_m, points }).collect();
    let f = |g: fn(&ProfileSpec) -> f64| Column::F64(specs.iter().map(g).collect());
    let t = Table::new()
        .with("case", Column::Str(cases.iter().map(Cell::id).collect()))
        .with("bridge", Column::I64(cases.iter().map(|c| c.bridge as i64).collect()))
        .with("load_case", Column::I64(cases.iter().map(|c| c.load_case as i64).collect()))
        .with("speed_kmh", Column::F64(cases.iter().map(|c| c.speed_kmh).collect()))
        .with("road_class", Column::Str(cases.iter().map(|c| c.class.name().to_string()).collect()))
        .with("replicate", Column::I64(cases.iter().map(|c| c.replicate as i64).collect()))
        .with("seed", Column::I64(vec![plan.seed as i64; cases.len()]))
        .with("phi_n0_m3", f(|s| s.psd.phi_n0))
        .with("n1_cycle_per_m", f(|s| s.psd.n1))
        .with("n2_cycle_per_m", f(|s| s.psd.n2))
        .with("bands", Column::I64(specs.iter().map(|s| s.psd.bands as i64).collect()))
        .with("x0_m", f(|s| s.x0_m))
        .with("spacing_m", f(|s| s.spacing_m))
        .with("points", Column::I64(specs.iter().map(|s| s.points as i64).collect()));
    let Some(m) = &plan.road.measured else { return t };
    let win = |s: &RoadSpec| if let RoadSpec::Window(w) = s { w.start_m } else { f64::NAN };
    t.with("source", Column::Str(vec![m.source.name().to_string(); cases.len()]))
        .with("w", f(|s| s.psd.w))
        .with("file_blake3", Column::Str(vec![m.file_blake3.clone(); cases.len()]))
        .with("track", Column::I64(vec![m.track as i64; cases.len()]))
        .with("start_m", Column::F64(road_specs.iter().map(win).collect()))
}

/// The first `road.sample_replicates` profiles of each class, for the first bridge, load case
/// and speed of the design.
fn sample_table(plan: &Params, cases: &[Cell], specs: &[RoadSpec]) -> Table {
    let first = cases[0];
    let (mut class, mut rep, mut x, mut z) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (c, s) in cases.iter().zip(specs) {
        let same_run = c.bridge == first.bridge && c.load_case == first.load_case && c.speed_kmh == first.speed_kmh;
        if !same_run || c.replicate > plan.road.sample_replicates {
            continue;
        }
        let p = profile_of(s, plan.seed, &c.id());
        for (j, e) in p.elevation_m.iter().enumerate() {
            class.push(c.class.name().to_string());
            rep.push(c.replicate as i64);
            x.push(p.x(j));
            z.push(*e);
        }
    }
    Table::new()
        .with("road_class", Column::Str(class))
        .with("replicate", Column::I64(rep))
        .with("x_m", Column::F64(x))
        .with("elevation_m", Column::F64(z))
}

/// Statistics of the generated profiles of one class.
#[derive(Debug, Clone, Copy)]
pub struct ClassStats {
    pub profiles: usize,
    pub measured_variance: f64,
    pub variance_se: f64,
    pub mean: f64,
    pub exponent: f64,
    pub fitted_phi_n0: f64,
    pub fit_lo: f64,
    pub fit_hi: f64,
}

/// Ensemble statistics over profiles: the mean of r^2 over all points (an unbiased estimate of
/// the variance, since the process has zero mean), its standard error from the spread between
/// profiles, and a power-law fit to the averaged Hann periodogram of the first `points` points.
pub fn class_stats(profiles: &[Profile], points: usize, n1: f64, n2: f64) -> ClassStats {
    let per: Vec<(f64, f64, Vec<f64>)> = profiles
        .par_iter()
        .map(|p| {
            let z = &p.elevation_m;
            let ms = z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64;
            let mean = z.iter().sum::<f64>() / z.len() as f64;
            let (_, g) = spectrum::periodogram(&z[..points], p.spacing_m);
            (ms, mean, g)
        })
        .collect();
    let k = per.len() as f64;
    let var = per.iter().map(|p| p.0).sum::<f64>() / k;
    let sd = (per.iter().map(|p| (p.0 - var).powi(2)).sum::<f64>() / (k - 1.0).max(1.0)).sqrt();
    let mean = per.iter().map(|p| p.1).sum::<f64>() / k;
    let mut g = vec![0.0; per[0].2.len()];
    for p in &per {
        for (a, b) in g.iter_mut().zip(&p.2) {
            *a += b / k;
        }
    }
    let dx = profiles[0].spacing_m;
    let n: Vec<f64> = (1..points / 2).map(|m| m as f64 / (points as f64 * dx)).collect();
    // Fit away from the window's resolution at the low end and the cut-off at the high end.
    let (lo, hi) = ((4.0 / (points as f64 * dx)).max(2.0 * n1), 0.7 * n2);
    let (exponent, fitted_phi_n0) = spectrum::fit_power_law(&n, &g, lo, hi);
    ClassStats { profiles: per.len(), measured_variance: var, variance_se: sd / k.sqrt(), mean, exponent, fitted_phi_n0, fit_lo: lo, fit_hi: hi }
}

/// Per class: the ensemble's variance against the PSD's (synthetic and matched: the integral
/// of the PSD over [n1, n2], Eq. 3's discrete sum), its mean, and a power-law fit of the
/// averaged periodogram. For windows of a file the target is the file's own variance about its
/// mean (`target_variance_m2`; `discrete_variance_m2` is NaN): each window's mean square about
/// the file's mean estimates it (windows of a uniform offset cover the file's ends less often,
/// so this is a check that the windows are the file's, within the spread between windows);
/// `phi_n0_m3` and the fit are the file's PSD fit against the windows' periodogram.
fn stats_table(plan: &Params, cases: &[Cell], specs: &[RoadSpec]) -> Table {
    let classes: Vec<RoadClass> = plan.design.road_classes.clone();
    let mut rows = Vec::new();
    for class in &classes {
        let idx: Vec<usize> = (0..cases.len()).filter(|&i| cases[i].class == *class).collect();
        let mut profiles: Vec<Profile> = idx.par_iter().map(|&i| profile_of(&specs[i], plan.seed, &cases[i].id())).collect();
        let psd = psd_of(plan, &specs[idx[0]]).0;
        if let RoadSpec::Window(w) = &specs[idx[0]] {
            let z = &w.data.elevation_m;
            let mean = z.iter().sum::<f64>() / z.len() as f64;
            let var = z.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / z.len() as f64;
            for p in &mut profiles {
                p.elevation_m.iter_mut().for_each(|v| *v -= mean);
            }
            let s = class_stats(&profiles, plan.road.periodogram_points, psd.n1, psd.n2);
            rows.push((class.name().to_string(), psd, s, Some(var)));
            continue;
        }
        let s = if psd.phi_n0 > 0.0 {
            class_stats(&profiles, plan.road.periodogram_points, psd.n1, psd.n2)
        } else {
            ClassStats {
                profiles: profiles.len(),
                measured_variance: 0.0,
                variance_se: 0.0,
                mean: 0.0,
                exponent: f64::NAN,
                fitted_phi_n0: 0.0,
                fit_lo: f64::NAN,
                fit_hi: f64::NAN,
            }
        };
        rows.push((class.name().to_string(), psd, s, None));
    }
    type Row = (String, Psd, ClassStats, Option<f64>);
    let f = |g: &dyn Fn(&Row) -> f64| Column::F64(rows.iter().map(g).collect());
    Table::new()
        .with("road_class", Column::Str(rows.iter().map(|r| r.0.clone()).collect()))
        .with("profiles", Column::I64(rows.iter().map(|r| r.2.profiles as i64).collect()))
        .with("phi_n0_m3", f(&|r| r.1.phi_n0))
        .with("target_variance_m2", f(&|r| r.3.unwrap_or_else(|| r.1.variance())))
        .with("discrete_variance_m2", f(&|r| if r.3.is_some() { f64::NAN } else { r.1.discrete_variance() }))
        .with("measured_variance_m2", f(&|r| r.2.measured_variance))
        .with("variance_se_m2", f(&|r| r.2.variance_se))
        .with("mean_m", f(&|r| r.2.mean))
        .with("fitted_exponent", f(&|r| r.2.exponent))
        .with("fitted_phi_n0_m3", f(&|r| r.2.fitted_phi_n0))
        .with("fit_n_lo_cycle_per_m", f(&|r| r.2.fit_lo))
        .with("fit_n_hi_cycle_per_m", f(&|r| r.2.fit_hi))
}

#[cfg(test)]
mod tests {
    use super::*;
    use road::psd::N0;

    fn ensemble(phi_n0: f64, count: usize, points: usize) -> (Psd, Vec<Profile>) {
        let psd = Psd { phi_n0, n1: 0.01, n2: 3.0, bands: 1000, w: 2.0 };
        let spec = ProfileSpec { psd, x0_m: -45.0, spacing_m: 0.05, points };
        (psd, (0..count).map(|r| profile_of(&RoadSpec::Synthetic(spec), 2010, &format!("test-r{r}"))).collect())
    }

    #[test]
    fn ensemble_variance_equals_the_psd_integral_within_sampling_error() {
        let (psd, ps) = ensemble(16e-6, 400, 2048);
        let s = class_stats(&ps, 1024, psd.n1, psd.n2);
        let target = psd.variance();
        let z = (s.measured_variance - target) / s.variance_se;
        assert!(z.abs() < 4.0, "variance {} vs {target} (se {}): z = {z}", s.measured_variance, s.variance_se);
        assert!((s.measured_variance / target - 1.0).abs() < 0.15);
        // Zero mean: within a few standard errors of the variance's square root.
        assert!(s.mean.abs() < 4.0 * (target / 400.0).sqrt(), "mean {}", s.mean);
    }

    #[test]
    fn periodogram_has_slope_minus_two_and_the_stated_level() {
        let (psd, ps) = ensemble(64e-6, 200, 2048);
        let s = class_stats(&ps, 2048, psd.n1, psd.n2);
        assert!((s.exponent - 2.0).abs() < 0.1, "exponent {}", s.exponent);
        assert!((s.fitted_phi_n0 / psd.phi(N0) - 1.0).abs() < 0.15, "level {} vs {}", s.fitted_phi_n0, psd.phi_n0);
    }

    #[test]
    fn different_cases_are_independent() {
        let (_, ps) = ensemble(16e-6, 2, 4096);
        let (a, b) = (&ps[0].elevation_m, &ps[1].elevation_m);
        // Correlation of the increments (the raw profiles are dominated by a few long waves).
        let da: Vec<f64> = a.windows(2).map(|w| w[1] - w[0]).collect();
        let db: Vec<f64> = b.windows(2).map(|w| w[1] - w[0]).collect();
        let dot = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>();
        let rho = dot(&da, &db) / (dot(&da, &da) * dot(&db, &db)).sqrt();
        assert!(rho.abs() < 0.1, "correlation {rho}");
    }
}
