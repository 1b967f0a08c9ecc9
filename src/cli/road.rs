//! `repro road PROFILE [--span-m L] [--format csv|erd]`: from a measured profile to an impact
//! factor. Prints one JSON summary (IRI overall and per segment, the PSD fit, the ISO 8608 class
//! and the paper's class under `road.convention`, the RSI of Eq. (11) from `[confidence] rsi`,
//! and the proposed IM of Eq. (11) for a span L) and writes DIR/road.png (the profile, the PSD
//! with the fit and the ISO class bands, IRI per segment). Without `--config`, in a folder without
//! pipeline.toml, the paper's configuration built into the binary serves, and the JSON says so
//! (`"config": "built-in defaults"`).
//!
//! Also the file reading that `repro simulate` shares (`run.road_file`).

use std::path::Path;

use serde_json::json;

use crate::plan::Plan;
use crate::plot::{self, Bars, Chart, Series, COLORS};
use crate::road::classify::{self, Method, ISO_N0};
use crate::road::measured::{self, Format, Measured};
use crate::road::{iri, RoadClass};

fn bad(msg: String) -> anyhow::Error {
    anyhow::Error::new(super::exit::Exit(2)).context(msg)
}

/// Reads and parses a profile file; any problem is exit 2, naming the file and the line.
pub fn read_profile(path: &Path, format: Option<Format>) -> anyhow::Result<(Measured, Format)> {
    let format = format.unwrap_or_else(|| Format::guess(&path.to_string_lossy()));
    let text = crate::plan::read_text(path, crate::plan::MAX_PROFILE_BYTES).map_err(|e| bad(format!("cannot read {}: {e}", path.display())))?;
    let m = measured::read(&text, format).map_err(|e| bad(format!("{}: {e}", path.display())))?;
    Ok((m, format))
}

/// What `repro road` is asked, resolved.
pub struct Request<'a> {
    pub profile: &'a Path,
    pub format: Option<Format>,
    pub span_m: Option<f64>,
    pub track: usize,
    pub segment_m: f64,
    pub welch_m: f64,
    pub band: (f64, f64),
    pub out: &'a Path,
    /// Which configuration the conventions come from: its path, or "built-in defaults".
    pub config: String,
}

#[derive(Debug, clap::Args)]
pub struct Args {
    profile: std::path::PathBuf,
    /// Span of the bridge for the proposed IM of Eq. (11), m.
    #[arg(long)]
    span_m: Option<f64>,
    /// File format [default: erd for a .erd name, csv otherwise].
    #[arg(long, value_parser = ["csv", "erd"])]
    format: Option<String>,
    /// Which wheel track (column) to analyse, from 1.
    #[arg(long, default_value_t = 1)]
    track: usize,
    /// IRI segment length, m.
    #[arg(long, default_value_t = 100.0)]
    segment_m: f64,
    /// Welch segment length, m.
    #[arg(long, default_value_t = 100.0)]
    welch_m: f64,
    /// Lower end of the PSD fit band, cycle/m.
    #[arg(long, default_value_t = 0.05)]
    band_lo: f64,
    /// Upper end of the PSD fit band, cycle/m.
    #[arg(long, default_value_t = 2.0)]
    band_hi: f64,
    /// Where road.png goes.
    #[arg(long, default_value = ".")]
    out: std::path::PathBuf,
}

/// `repro road PROFILE`.
pub fn run(env: &super::env::Env, a: &Args) -> anyhow::Result<i32> {
    let cli = env.cli;
    // An engineer with one measured profile has no configuration: the paper's serves.
    let (plan, config) = if !cli.config_given && !cli.config.exists() {
        (built_in()?, "built-in defaults".to_string())
    } else {
        (env.plan()?, cli.config.display().to_string())
    };
    let format = a.format.as_deref().map(|f| if f == "erd" { Format::Erd } else { Format::Csv });
    let request = Request {
        profile: &a.profile,
        format,
        span_m: a.span_m,
        track: a.track,
        segment_m: a.segment_m,
        welch_m: a.welch_m,
        band: (a.band_lo, a.band_hi),
        out: &a.out,
        config,
    };
    road(&plan, &request)
}

/// The paper's configuration, built into the binary (`repro road` without one).
pub const BUILT_IN: &str = include_str!("../../pipeline.toml");

pub fn built_in() -> anyhow::Result<Plan> {
    Plan::parse(BUILT_IN, Path::new("pipeline.toml (built in)")).map_err(|e| bad(format!("the built-in configuration: {e}")))
}

/// The class ladder of the configured convention (or the explicit phi(n0) table).
pub fn ladder(plan: &Plan) -> Vec<(RoadClass, f64)> {
    match plan.road.convention {
        Some(c) => RoadClass::ROUGH.iter().map(|k| (*k, c.phi_n0(*k))).collect(),
        None => plan.road.phi_n0_m3.iter().map(|(k, v)| (*k, *v)).collect(),
    }
}

/// The PSD fit and class placement of a uniform profile under the plan's convention.
pub fn classify_uniform(
    plan: &Plan,
    u: &measured::Uniform,
    method: Method,
    name: &str,
) -> anyhow::Result<(classify::Classification, Vec<f64>, Vec<f64>)> {
    classify::classify(&u.elevation_m, u.spacing_m, method, &ladder(plan)).map_err(|e| bad(format!("{name}: PSD: {e}")))
}

/// The fit band and Welch segment `repro road` and `repro rate` use unless told otherwise.
pub const DEFAULT_METHOD: Method = Method { segment_m: 100.0, n_lo_cycle_per_m: 0.05, n_hi_cycle_per_m: 2.0 };

/// An IRI no road has, refused; and one rougher than any paved road, warned of.
const IRI_REFUSED_M_PER_KM: f64 = 1000.0;
const IRI_WARNED_M_PER_KM: f64 = 30.0;

pub fn road(plan: &Plan, a: &Request) -> anyhow::Result<i32> {
    if let Some(l) = a.span_m {
        if !(l.is_finite() && l > 0.0) {
            return Err(bad(format!("--span-m {l}: must be a positive finite number of metres")));
        }
    }
    if !(a.band.0 > 0.0 && a.band.1 > a.band.0 && a.band.1.is_finite()) {
        return Err(bad(format!("--band-lo {} --band-hi {}: need 0 < lo < hi (cycle/m)", a.band.0, a.band.1)));
    }
    let (m, format) = read_profile(a.profile, a.format)?;
    if a.track == 0 || a.track > m.tracks.len() {
        return Err(bad(format!("--track {}: {} has {} track(s)", a.track, a.profile.display(), m.tracks.len())));
    }
    let k = a.track - 1;
    let u = m.uniform(k).map_err(|e| bad(format!("{}: {e}", a.profile.display())))?;
    let dx = u.spacing_m;
    let name = a.profile.display();
    let ir = iri::iri(&u.elevation_m, dx, a.segment_m).map_err(|e| bad(format!("{name}: IRI: {e}")))?;
    let mut per_track = Vec::new();
    for t in 0..m.tracks.len() {
        let ut = m.uniform(t).map_err(|e| bad(format!("{name}: {e}")))?;
        per_track.push(iri::iri(&ut.elevation_m, dx, a.segment_m).map_err(|e| bad(format!("{name}: IRI: {e}")))?.overall_m_per_km);
    }
    // Beyond any road: refused (a column in millimetres labelled metres gives some 17 000 m/km);
    // far from a road but possible: read, with a warning.
    if ir.overall_m_per_km > IRI_REFUSED_M_PER_KM {
        return Err(bad(format!(
            "{name}: IRI {:.1} m/km of track {:?}: beyond any road (at most {IRI_REFUSED_M_PER_KM} m/km; a very poor unpaved road is about 20): is the elevation column's unit right (its header names it)?",
            ir.overall_m_per_km, m.tracks[k].name
        )));
    }
    let mut warnings = m.warnings();
    if ir.overall_m_per_km > IRI_WARNED_M_PER_KM {
        warnings.push(format!("IRI {:.1} m/km: rougher than any paved road (a very poor unpaved road is about 20 m/km)", ir.overall_m_per_km));
    }
    for w in &warnings {
        eprintln!("warning: {name}: {w}");
    }
    let method = Method { segment_m: a.welch_m, n_lo_cycle_per_m: a.band.0, n_hi_cycle_per_m: a.band.1 };
    let (cl, n, g) = classify_uniform(plan, &u, method, &name.to_string())?;
    let paper = cl.paper.as_ref().map(|p| p.class);
    let rsi = paper.and_then(|c| plan.confidence.rsi.get(&c).copied());
    let im = match (a.span_m, rsi) {
        (Some(l), Some(r)) => Some(crate::codes::proposed(l, r)),
        _ => None,
    };
    let convention = plan.road.convention.map_or(json!("explicit"), |c| serde_json::to_value(c).unwrap_or(json!(null)));
    let summary = json!({
        "config": a.config,
        "file": name.to_string(),
        "format": match format { Format::Csv => "csv", Format::Erd => "erd" },
        "track": m.tracks[k].name,
        "tracks": m.tracks.len(),
        "samples": u.elevation_m.len(),
        "x0_m": u.x0_m,
        "length_m": u.length_m(),
        "spacing_m": dx,
        "resampled": u.resampled,
        "gaps": u.gaps,
        "iri": {
            "standard": "ASTM E1926: golden quarter car at 80 km/h, 250 mm moving average, slope of the first 11 m as the initial state",
            "overall_m_per_km": ir.overall_m_per_km,
            "per_track_m_per_km": per_track,
            "segment_m": a.segment_m,
            "segments": ir.segments.iter().map(|s| json!({"from_m": u.x0_m + s.0, "to_m": u.x0_m + s.1, "iri_m_per_km": s.2})).collect::<Vec<_>>(),
        },
        "psd": {
            "method": format!("Welch: {} ({} segments of {} samples = {:.2} m)", cl.window, cl.segments, cl.segment_points, cl.segment_points as f64 * dx),
            "n0_cycle_per_m": ISO_N0,
            "gd_n0_m3": cl.fit.gd_n0_m3,
            "w": cl.fit.w,
            "se_log2_gd": cl.fit.se_log2_gd,
            "se_w": cl.fit.se_w,
            "band_cycle_per_m": [cl.fit.n_lo_cycle_per_m, cl.fit.n_hi_cycle_per_m],
            "bins": cl.fit.bins,
            "phi_at_paper_n0_m3": cl.phi_n0_m3,
            "se_log2_phi_at_paper_n0": cl.se_log2_phi_n0,
        },
        "iso_class": cl.iso,
        "paper_class": { "convention": convention, "placement": cl.paper },
        "rsi": rsi,
        "span_m": a.span_m,
        "proposed_im": im,
        "warnings": warnings,
    });
    let pic = plot::picture(&charts(&u, &ir, &cl, &n, &g, &m.tracks[k].name), 1, (900, 400)).map_err(anyhow::Error::msg)?;
    std::fs::create_dir_all(a.out)?;
    crate::engine::store::write_atomic(&a.out.join("road.svg"), &pic.svg)?;
    crate::engine::store::write_atomic(&a.out.join("road.png"), &pic.png)?;
    println!("{summary}");
    Ok(0)
}

fn charts(u: &measured::Uniform, ir: &iri::Iri, cl: &classify::Classification, n: &[f64], g: &[f64], track: &str) -> Vec<Chart> {
    let step = (u.elevation_m.len() / 4000).max(1);
    let prof: Vec<(f64, f64)> = u.elevation_m.iter().enumerate().step_by(step).map(|(j, z)| (u.x0_m + j as f64 * u.spacing_m, z * 1e3)).collect();
    let lg = |v: f64| v.log10();
    let psd: Vec<(f64, f64)> = n.iter().zip(g).filter(|(_, g)| **g > 0.0).map(|(n, g)| (lg(*n), lg(*g))).collect();
    let (lo, hi) = (n[0], n[n.len() - 1]);
    let line =
        |f: &dyn Fn(f64) -> f64| -> Vec<(f64, f64)> { (0..=40).map(|i| lo * (hi / lo).powf(i as f64 / 40.0)).map(|x| (lg(x), lg(f(x)))).collect() };
    let mut series = vec![Series::line("Welch PSD", psd, COLORS[0])];
    // ISO 8608 class boundaries (w = 2) between A|B ... G|H: one legend row for the seven.
    for i in 0..7 {
        let b = 32e-6 * 4f64.powi(i);
        let label = if i == 0 {
            format!(
                "ISO 8608 class boundaries, {}|{} (lowest) to {}|{}",
                classify::ISO_CLASSES[0],
                classify::ISO_CLASSES[1],
                classify::ISO_CLASSES[6],
                classify::ISO_CLASSES[7]
            )
        } else {
            String::new()
        };
        series.push(Series::line(&label, line(&|x| b * (x / ISO_N0).powi(-2)), COLORS[7]).dashed());
    }
    let fit_pts: Vec<(f64, f64)> =
        line(&|x| cl.fit.at(x)).into_iter().filter(|p| p.0 >= lg(cl.fit.n_lo_cycle_per_m) && p.0 <= lg(cl.fit.n_hi_cycle_per_m)).collect();
    series.push(Series::line(
        &format!("fit: Gd(0.1) = {:.0} \u{d7} 10\u{207b}\u{2076} m\u{b3}, w = {:.2}, ISO {}", cl.fit.gd_n0_m3 * 1e6, cl.fit.w, cl.iso.class),
        fit_pts,
        COLORS[1],
    ));
    // The band the class is fitted on, between two dotted lines: outside it the PSD is not the
    // class's (a synthetic profile has no content past its n2; a measured one, its filters').
    let (ylo, yhi) = (psd_floor(g), lg(g.iter().fold(0.0f64, |a, v| a.max(*v))).max(lg(131072e-6 * (lo / ISO_N0).powi(-2))) + 0.3);
    for (k, n) in [cl.fit.n_lo_cycle_per_m, cl.fit.n_hi_cycle_per_m].into_iter().enumerate() {
        let label = if k == 0 {
            format!("the fit's band, {} to {} cycle/m", plot::tick(cl.fit.n_lo_cycle_per_m), plot::tick(cl.fit.n_hi_cycle_per_m))
        } else {
            String::new()
        };
        series.push(Series::line(&label, vec![(lg(n), ylo), (lg(n), yhi)], COLORS[6]).styled(plot::Style {
            color: COLORS[6],
            marker: plot::Marker::None,
            dash: plot::Dash::Dotted,
        }));
    }
    vec![
        Chart {
            title: format!("measured profile ({track})"),
            x_label: "x (m)".into(),
            y_label: "elevation (mm)".into(),
            series: vec![Series::line("", prof, COLORS[0])],
            ..Default::default()
        },
        Chart {
            title: "displacement PSD".into(),
            x_label: "log\u{2081}\u{2080} n (cycle/m)".into(),
            y_label: "log\u{2081}\u{2080} Gd (m\u{b3}/cycle)".into(),
            series,
            y_range: Some((ylo, yhi)),
            x_range: Some((lg(lo), lg(hi))),
            ..Default::default()
        },
        Chart {
            title: format!("IRI per {} m segment (overall {:.2} m/km)", ir.segments.first().map_or(0.0, |s| s.1 - s.0), ir.overall_m_per_km),
            x_label: "x (m)".into(),
            y_label: "IRI (m/km)".into(),
            bars: vec![Bars { label: "IRI".into(), bins: ir.segments.iter().map(|s| (u.x0_m + s.0, u.x0_m + s.1, s.2)).collect(), color: COLORS[2] }],
            ..Default::default()
        },
    ]
}

fn psd_floor(g: &[f64]) -> f64 {
    let min = g.iter().filter(|v| **v > 0.0).fold(f64::INFINITY, |a, v| a.min(*v));
    if min.is_finite() {
        min.log10() - 0.3
    } else {
        -12.0
    }
}
