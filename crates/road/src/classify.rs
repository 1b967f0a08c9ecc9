//! The ISO 8608 class of a measured profile, and the paper's class under a convention.
//!
//! 1. The displacement PSD by Welch's method: segments of `segment_points` samples overlapping
//!    by half, each detrended (least-squares straight line removed) and Hann-windowed, their
//!    one-sided periodograms (m3/cycle) averaged. A profile shorter than one segment is one
//!    segment.
//! 2. A least-squares line through (log2 (n / n0), log2 G) over the bins in [n_lo, n_hi]:
//!    Gd(n) = Gd(n0) (n / n0)^-w with ISO 8608's n0 = 0.1 cycle/m. The standard errors are the
//!    ordinary least-squares ones (they treat bins as independent; neighbouring Hann bins are
//!    correlated, so they understate the error somewhat).
//! 3. The ISO class: Gd(n0) against ISO 8608's boundaries, 32 x 4^(i-1) x 1e-6 m3 between class
//!    i - 1 and i (A below 32e-6, H above 131072e-6); the distances to the class's boundaries
//!    are given in log2 of Gd (a class is 2 wide).
//! 4. The paper's class: the fit evaluated at the paper's n0 = 1/(2 pi) cycle/m of Eq. (4)
//!    against a ladder of phi(n0) per class (from the configured convention), with boundaries
//!    at the geometric means of neighbours, the ends open.
//!
//! A matched study's profiles and keys hold the fit, so its logarithms and powers are the `libm`
//! crate's: the same bits on every machine (see `fft.rs`).

use std::f64::consts::PI;

use rustfft::num_complex::Complex64;

use super::class::RoadClass;
use super::psd::N0;

/// ISO 8608's reference spatial frequency, cycle/m.
pub const ISO_N0: f64 = 0.1;
pub const ISO_CLASSES: [char; 8] = ['A', 'B', 'C', 'D', 'E', 'F', 'G', 'H'];

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ClassifyError {
    #[error("Welch segment of {0} samples: at least 16 are needed")]
    Segment(usize),
    #[error("the profile has no roughness in the fit band [{lo}, {hi}] cycle/m (a flat road has no PSD to fit)")]
    Flat { lo: f64, hi: f64 },
    #[error("fit band [{lo}, {hi}] cycle/m holds {bins} PSD bin(s) for this profile (resolution {resolution:.4} cycle/m, Nyquist {nyquist:.3}): at least 3 are needed")]
    Band { lo: f64, hi: f64, bins: usize, resolution: f64, nyquist: f64 },
}

/// Welch's PSD estimate: (n cycle/m, G m3/cycle, segments averaged).
pub fn welch(y: &[f64], dx: f64, segment_points: usize) -> (Vec<f64>, Vec<f64>, usize) {
    let m = segment_points.min(y.len());
    let w: Vec<f64> = (0..m).map(|j| 0.5 - 0.5 * super::fft::cos(2.0 * PI * j as f64 / m as f64)).collect();
    let sw2: f64 = w.iter().map(|v| v * v).sum();
    let fft = super::fft::forward(m);
    let hop = (m / 2).max(1);
    let starts: Vec<usize> = (0..).map(|s| s * hop).take_while(|s| s + m <= y.len()).collect();
    let mut g = vec![0.0; m / 2];
    let t: Vec<f64> = (0..m).map(|j| j as f64 - (m as f64 - 1.0) / 2.0).collect();
    let stt: f64 = t.iter().map(|v| v * v).sum();
    for &s in &starts {
        let seg = &y[s..s + m];
        let mean = seg.iter().sum::<f64>() / m as f64;
        let slope = seg.iter().zip(&t).map(|(v, t)| v * t).sum::<f64>() / stt;
        let mut buf: Vec<Complex64> = (0..m).map(|j| Complex64::new((seg[j] - mean - slope * t[j]) * w[j], 0.0)).collect();
        fft.process(&mut buf);
        for k in 1..m / 2 {
            g[k] += buf[k].norm_sqr() * 2.0 * dx / sw2;
        }
    }
    let k = starts.len() as f64;
    let n = (1..m / 2).map(|i| i as f64 / (m as f64 * dx)).collect();
    (n, g[1..].iter().map(|v| v / k).collect(), starts.len())
}

/// The power-law fit of Gd(n) = Gd(n0) (n / n0)^-w, n0 = 0.1 cycle/m.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Fit {
    pub gd_n0_m3: f64,
    pub w: f64,
    /// Standard errors of log2 Gd(n0) and of w.
    pub se_log2_gd: f64,
    pub se_w: f64,
    pub n_lo_cycle_per_m: f64,
    pub n_hi_cycle_per_m: f64,
    pub bins: usize,
    // The least-squares pieces, to evaluate the fit and its error anywhere.
    #[serde(skip)]
    mean_x: f64,
    #[serde(skip)]
    sxx: f64,
    #[serde(skip)]
    s2: f64,
}

impl Fit {
    /// The fitted PSD at n, m3/cycle.
    pub fn at(&self, n: f64) -> f64 {
        self.gd_n0_m3 * libm::pow(n / ISO_N0, -self.w)
    }
    /// Standard error of log2 of the fitted PSD at n.
    pub fn se_log2_at(&self, n: f64) -> f64 {
        let x = libm::log2(n / ISO_N0);
        (self.s2 * (1.0 / self.bins as f64 + (x - self.mean_x).powi(2) / self.sxx)).sqrt()
    }
}

/// Least squares of log2 G against log2(n / 0.1) over lo <= n <= hi.
pub fn fit(n: &[f64], g: &[f64], lo: f64, hi: f64) -> Result<Fit, ClassifyError> {
    let pts: Vec<(f64, f64)> =
        n.iter().zip(g).filter(|(n, g)| **n >= lo && **n <= hi && **g > 0.0).map(|(n, g)| (libm::log2(n / ISO_N0), libm::log2(*g))).collect();
    let k = pts.len();
    if k == 0 && n.iter().any(|n| *n >= lo && *n <= hi) {
        return Err(ClassifyError::Flat { lo, hi });
    }
    if k < 3 {
        let res = n.first().copied().unwrap_or(f64::NAN);
        return Err(ClassifyError::Band { lo, hi, bins: k, resolution: res, nyquist: n.last().copied().unwrap_or(f64::NAN) });
    }
    let kf = k as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / kf;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / kf;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let b = sxy / sxx;
    let a = my - b * mx;
    let s2 = pts.iter().map(|p| (p.1 - a - b * p.0).powi(2)).sum::<f64>() / (kf - 2.0);
    Ok(Fit {
        gd_n0_m3: libm::exp2(a),
        w: -b,
        se_log2_gd: (s2 * (1.0 / kf + mx * mx / sxx)).sqrt(),
        se_w: (s2 / sxx).sqrt(),
        n_lo_cycle_per_m: lo,
        n_hi_cycle_per_m: hi,
        bins: k,
        mean_x: mx,
        sxx,
        s2,
    })
}

/// A class on a log ladder, with the distances (log2) to its boundaries (None: open end).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Placement<C> {
    pub class: C,
    pub log2_above_lower: Option<f64>,
    pub log2_below_upper: Option<f64>,
}

/// ISO 8608 class of Gd(0.1 cycle/m).
pub fn iso_class(gd_n0_m3: f64) -> Placement<char> {
    let x = libm::log2(gd_n0_m3 / 32e-6); // 0 at the A/B boundary; every class is 2 wide
    let i = ((x / 2.0).floor() + 1.0).clamp(0.0, 7.0) as usize;
    let lower = (i > 0).then_some(x - 2.0 * (i as f64 - 1.0));
    let upper = (i < 7).then_some(2.0 * i as f64 - x);
    Placement { class: ISO_CLASSES[i], log2_above_lower: lower, log2_below_upper: upper }
}

/// The class of phi (at the paper's n0) on a ladder of (class, phi(n0)), boundaries at the
/// geometric means of neighbours. `ladder` need not be sorted; `smooth` (phi 0) is ignored.
pub fn paper_class(phi_n0_m3: f64, ladder: &[(RoadClass, f64)]) -> Option<Placement<RoadClass>> {
    let mut l: Vec<(RoadClass, f64)> = ladder.iter().copied().filter(|c| c.1 > 0.0).collect();
    l.sort_by(|a, b| a.1.total_cmp(&b.1));
    if l.is_empty() {
        return None;
    }
    let bounds: Vec<f64> = l.windows(2).map(|w| (w[0].1 * w[1].1).sqrt()).collect();
    let i = bounds.iter().filter(|b| phi_n0_m3 >= **b).count();
    Some(Placement {
        class: l[i].0,
        log2_above_lower: (i > 0).then(|| libm::log2(phi_n0_m3 / bounds[i - 1])),
        log2_below_upper: (i < bounds.len()).then(|| libm::log2(bounds[i] / phi_n0_m3)),
    })
}

/// How the PSD is estimated and fitted.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Method {
    pub segment_m: f64,
    pub n_lo_cycle_per_m: f64,
    pub n_hi_cycle_per_m: f64,
}

/// Everything the classification found.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Classification {
    pub method: Method,
    pub window: &'static str,
    pub segments: usize,
    pub segment_points: usize,
    pub fit: Fit,
    pub iso: Placement<char>,
    /// The fit at n0 = 1/(2 pi) cycle/m (Eq. 4) and its standard error in log2.
    pub phi_n0_m3: f64,
    pub se_log2_phi_n0: f64,
    pub paper: Option<Placement<RoadClass>>,
}

/// Classifies a uniformly sampled profile; also returns the Welch PSD (n, G) for plotting.
pub fn classify(y: &[f64], dx: f64, method: Method, ladder: &[(RoadClass, f64)]) -> Result<(Classification, Vec<f64>, Vec<f64>), ClassifyError> {
    let points = ((method.segment_m / dx).round() as usize).min(y.len());
    if points < 16 {
        return Err(ClassifyError::Segment(points));
    }
    let (n, g, segments) = welch(y, dx, points);
    let f = fit(&n, &g, method.n_lo_cycle_per_m, method.n_hi_cycle_per_m)?;
    let phi = f.at(N0);
    let c = Classification {
        method,
        window: "Hann, 50 % overlap, linear detrend per segment",
        segments,
        segment_points: points,
        iso: iso_class(f.gd_n0_m3),
        phi_n0_m3: phi,
        se_log2_phi_n0: f.se_log2_at(N0),
        paper: paper_class(phi, ladder),
        fit: f,
    };
    Ok((c, n, g))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{synthesize, Convention, ProfileSpec, Psd};
    use rng::stream;

    #[test]
    fn iso_boundaries_and_distances() {
        let p = iso_class(256e-6);
        assert_eq!(p.class, 'C');
        assert!((p.log2_above_lower.unwrap() - 1.0).abs() < 1e-12 && (p.log2_below_upper.unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(iso_class(31.9e-6).class, 'A');
        assert_eq!(iso_class(32.1e-6).class, 'B');
        assert_eq!(iso_class(1e-9).log2_above_lower, None);
        let h = iso_class(1.0);
        assert_eq!((h.class, h.log2_below_upper), ('H', None));
        assert_eq!(iso_class(131071e-6).class, 'G');
    }

    #[test]
    fn paper_ladder_boundaries() {
        let ladder: Vec<(RoadClass, f64)> = RoadClass::ROUGH.iter().map(|c| (*c, Convention::OmegaTable.phi_n0(*c))).collect();
        assert_eq!(paper_class(16e-6, &ladder).unwrap().class, RoadClass::Average);
        assert_eq!(paper_class(7.9e-6, &ladder).unwrap().class, RoadClass::Good);
        assert_eq!(paper_class(8.1e-6, &ladder).unwrap().class, RoadClass::Average);
        let vp = paper_class(1e-3, &ladder).unwrap();
        assert_eq!((vp.class, vp.log2_below_upper), (RoadClass::VeryPoor, None));
        assert!((vp.log2_above_lower.unwrap() - (1e-3 / 128e-6f64).log2()).abs() < 1e-12);
    }

    #[test]
    fn welch_recovers_white_noise_level() {
        // White noise of variance s2 sampled at dx has the one-sided PSD 2 s2 dx.
        let mut r = stream(5, "test", "white");
        let y: Vec<f64> = (0..65536).map(|_| rng::uniform(&mut r) - 0.5).collect();
        let (_, g, k) = welch(&y, 0.1, 1024);
        let mean = g.iter().sum::<f64>() / g.len() as f64;
        let want = 2.0 * (1.0 / 12.0) * 0.1;
        assert_eq!(k, 127);
        assert!((mean / want - 1.0).abs() < 0.01, "{mean} vs {want}");
    }

    /// Profiles of each ISO class (Gd(n0) at the class's geometric mean, w = 2), 600 m at 0.05 m,
    /// the pipeline's band 0.01-3 cycle/m and 1000 bands: recovered to their class in at least
    /// 95 % of 100 seeded draws, and to the paper's class under the iso8608 convention (A-E).
    /// Harder: 15 draws each at a quarter class (0.5 in log2) inside either boundary. And the
    /// estimate itself: its rms error in log2 Gd(n0) is below 0.1 (a class is 2 wide), and the
    /// stated standard error is within a factor 2 of it (it treats correlated bins as independent).
    #[test]
    fn synthetic_profiles_are_recovered_to_their_class() {
        let method = Method { segment_m: 100.0, n_lo_cycle_per_m: 0.05, n_hi_cycle_per_m: 2.0 };
        let ladder: Vec<(RoadClass, f64)> = RoadClass::ROUGH.iter().map(|c| (*c, Convention::Iso8608.phi_n0(*c))).collect();
        let draw = |gd: f64, name: &str| {
            let psd = Psd { phi_n0: gd * (ISO_N0 / N0).powi(2), n1: 0.01, n2: 3.0, bands: 1000, w: 2.0 };
            let spec = ProfileSpec { psd, x0_m: 0.0, spacing_m: 0.05, points: 12001 };
            let p = synthesize(&spec, &mut stream(11, "classify-test", name));
            classify(&p.elevation_m, 0.05, method, &ladder).unwrap().0
        };
        for (i, letter) in ISO_CLASSES.iter().enumerate() {
            let gd = 16e-6 * 4f64.powi(i as i32);
            let (mut iso_ok, mut paper_ok, mut se2, mut err2, mut bias) = (0, 0, 0.0, 0.0, 0.0);
            for d in 0..100 {
                let c = draw(gd, &format!("{letter}-{d}"));
                iso_ok += (c.iso.class == *letter) as usize;
                if i < 5 {
                    paper_ok += (c.paper.as_ref().unwrap().class == RoadClass::ROUGH[i]) as usize;
                }
                se2 += c.fit.se_log2_gd.powi(2);
                let e = (c.fit.gd_n0_m3 / gd).log2();
                err2 += e * e;
                bias += e / 100.0;
            }
            let (rms, se) = ((err2 / 100.0f64).sqrt(), (se2 / 100.0f64).sqrt());
            let mut near = 0;
            for (s, shift) in [("lo", -0.75), ("hi", 0.75)] {
                for d in 0..15 {
                    near += (draw(gd * 2f64.powf(shift), &format!("{letter}-{s}-{d}")).iso.class == *letter) as usize;
                }
            }
            let paper = if i < 5 { format!(", paper class {paper_ok}/100") } else { String::new() };
            eprintln!("ISO {letter}: {iso_ok}/100 recovered{paper}, {near}/30 a quarter class inside the boundaries; log2 Gd error: bias {bias:+.4}, rms {rms:.4}, stated SE (rms) {se:.4}");
            assert!(iso_ok >= 95, "ISO {letter}: {iso_ok} of 100");
            assert!(near >= 28, "ISO {letter}: {near} of 30 near the boundaries");
            if i < 5 {
                assert!(paper_ok >= 95, "ISO {letter}: paper class {paper_ok} of 100");
            }
            assert!(rms < 0.1 && se > rms / 2.0 && se < 2.0 * rms, "ISO {letter}: rms {rms}, SE {se}");
        }
    }

    #[test]
    fn too_narrow_a_band_is_an_error() {
        let y: Vec<f64> = (0..1000).map(|j| (j as f64 * 0.7).sin() * 1e-3).collect();
        let m = Method { segment_m: 10.0, n_lo_cycle_per_m: 0.01, n_hi_cycle_per_m: 0.05 };
        assert!(matches!(classify(&y, 0.05, m, &[]), Err(ClassifyError::Band { .. })));
        let m = Method { segment_m: 10.0, n_lo_cycle_per_m: 0.05, n_hi_cycle_per_m: 2.0 };
        assert_eq!(classify(&vec![0.0; 1000], 0.05, m, &[]), Err(ClassifyError::Flat { lo: 0.05, hi: 2.0 }));
        let m = Method { segment_m: 0.1, n_lo_cycle_per_m: 0.05, n_hi_cycle_per_m: 2.0 };
        assert_eq!(classify(&y, 0.05, m, &[]), Err(ClassifyError::Segment(2)));
    }
}
