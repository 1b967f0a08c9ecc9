//! Spectral estimates of generated profiles: the periodogram and a power-law fit, to check
//! that profiles have the PSD of Eq. (4) they claim.

use std::f64::consts::PI;

use rustfft::num_complex::Complex64;

use super::fft;
use super::psd::N0;

/// One-sided PSD estimate (m3/cycle) of `r` sampled at `dx`, Hann-windowed, at the frequencies
/// n_m = m / (M dx), m = 1 .. M/2 - 1. Returns (n, G).
pub fn periodogram(r: &[f64], dx: f64) -> (Vec<f64>, Vec<f64>) {
    let m = r.len();
    let w: Vec<f64> = (0..m).map(|j| 0.5 - 0.5 * fft::cos(2.0 * PI * j as f64 / m as f64)).collect();
    let u = w.iter().map(|x| x * x).sum::<f64>() / m as f64;
    let mut buf: Vec<Complex64> = r.iter().zip(&w).map(|(x, w)| Complex64::new(x * w, 0.0)).collect();
    fft::forward(m).process(&mut buf);
    let scale = 2.0 * dx / (u * m as f64);
    let n = (1..m / 2).map(|k| k as f64 / (m as f64 * dx)).collect();
    let g = (1..m / 2).map(|k| buf[k].norm_sqr() * scale).collect();
    (n, g)
}

/// Least-squares fit of ln G = ln phi(n0) - w ln(n / n0) over lo <= n <= hi.
/// Returns (w, phi(n0)); Eq. (4) has w = 2.
pub fn fit_power_law(n: &[f64], g: &[f64], lo: f64, hi: f64) -> (f64, f64) {
    let pts: Vec<(f64, f64)> = n.iter().zip(g).filter(|(n, g)| **n >= lo && **n <= hi && **g > 0.0).map(|(n, g)| ((n / N0).ln(), g.ln())).collect();
    let k = pts.len() as f64;
    let (sx, sy) = pts.iter().fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
    let (mx, my) = (sx / k, sy / k);
    let (sxy, sxx) = pts.iter().fold((0.0, 0.0), |(a, b), (x, y)| (a + (x - mx) * (y - my), b + (x - mx) * (x - mx)));
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    (-slope, intercept.exp())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_single_cosine_carries_its_variance() {
        // A cosine of amplitude A on a bin frequency: the periodogram integrates to A^2/2.
        let (m, dx) = (1024, 0.05);
        let f = 64.0 / (m as f64 * dx);
        let r: Vec<f64> = (0..m).map(|j| 0.3 * (2.0 * PI * f * j as f64 * dx).cos()).collect();
        let (n, g) = periodogram(&r, dx);
        let dn = n[1] - n[0];
        let power: f64 = g.iter().sum::<f64>() * dn;
        assert!((power - 0.045).abs() < 1e-3 * 0.045, "{power}");
    }

    #[test]
    fn fit_recovers_an_exact_power_law() {
        let n: Vec<f64> = (1..200).map(|k| k as f64 * 0.01).collect();
        let g: Vec<f64> = n.iter().map(|n| 5e-6 * (n / N0).powf(-2.0)).collect();
        let (w, p) = fit_power_law(&n, &g, 0.05, 1.5);
        assert!((w - 2.0).abs() < 1e-12 && (p / 5e-6 - 1.0).abs() < 1e-12, "{w} {p}");
    }
}
