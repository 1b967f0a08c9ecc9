//! The International Roughness Index, ASTM E1926 (Sayers 1995, "On the calculation of
//! International Roughness Index from longitudinal road profile").
//!
//! The golden quarter car, per unit sprung mass: c = cs/ms = 6.0 1/s, k1 = kt/ms = 653 1/s2,
//! k2 = ks/ms = 63.3 1/s2, mu = mu/ms = 0.15, driven at v = 80 km/h over the profile smoothed by
//! a 250 mm moving average:
//!
//! zs'' = -k2 (zs - zu) - c (zs' - zu'),  mu zu'' = k2 (zs - zu) + c (zs' - zu') - k1 (zu - y).
//!
//! As in the standard, the input is the slope of the smoothed profile,
//! s_i = (y_{i+k} - y_i) / (k dx) with k dx = 250 mm (k = 1 when dx >= 250 mm), the states are
//! the slopes of the original states (z1 = dzs/dX, ..., so z1 - z3 = (zs' - zu') / v), and the
//! step over dx is exact for an input held constant over the step:
//! z_{i+1} = ST z_i + PR s_i, ST = exp(A dx / v), PR = A^-1 (ST - I) B.
//! The initialisation: z1 = z3 = (y(11 m) - y(0)) / 11 m, z2 = z4 = 0 (the car in steady state
//! on the mean slope of the first 11 m). IRI = mean of |z1 - z3| over the steps, m/m, reported
//! in m/km. Per segment, the same run is averaged over the steps whose start lies in the segment
//! (the car is initialised once, at the start of the profile).

use nalgebra::{Matrix4, Vector4};

/// The golden car's parameters and the reference speed.
pub const C: f64 = 6.0;
pub const K1: f64 = 653.0;
pub const K2: f64 = 63.3;
pub const MU: f64 = 0.15;
pub const SPEED_M_S: f64 = 80.0 / 3.6;
/// The moving-average base, m.
pub const BASE_M: f64 = 0.25;
/// The initialisation length, m.
pub const INIT_M: f64 = 11.0;

/// State matrix of the golden car, states (zs, zs', zu, zu'), and the input vector.
#[allow(non_snake_case)]
fn golden_car() -> (Matrix4<f64>, Vector4<f64>) {
    let A = Matrix4::new(
        0.0,
        1.0,
        0.0,
        0.0, //
        -K2,
        -C,
        K2,
        C, //
        0.0,
        0.0,
        0.0,
        1.0, //
        K2 / MU,
        C / MU,
        -(K1 + K2) / MU,
        -C / MU,
    );
    let B = Vector4::new(0.0, 0.0, 0.0, K1 / MU);
    (A, B)
}

/// exp(M) by scaling and squaring of a Taylor series (M small after scaling; 4 x 4).
fn expm(m: &Matrix4<f64>) -> Matrix4<f64> {
    let norm = m.iter().fold(0.0f64, |a, v| a.max(v.abs())) * 4.0;
    let s = if norm > 0.5 { (norm / 0.5).log2().ceil() as i32 } else { 0 };
    let a = m / 2f64.powi(s);
    let (mut term, mut sum) = (Matrix4::identity(), Matrix4::identity());
    for k in 1..=20 {
        term = term * a / k as f64;
        sum += term;
    }
    for _ in 0..s {
        sum = sum * sum;
    }
    sum
}

/// IRI of a uniformly sampled profile.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Iri {
    /// Over the whole profile, m/km.
    pub overall_m_per_km: f64,
    /// Per segment: (start m, end m, IRI m/km), from the profile's start.
    pub segments: Vec<(f64, f64, f64)>,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum IriError {
    #[error("the profile is {length_m:.2} m long: IRI needs more than the {INIT_M} m of the initialisation")]
    TooShort { length_m: f64 },
    #[error("spacing {0} m: must be in [1e-4, 0.3] m (0.3 m is the longest interval ASTM E1926 admits)")]
    Spacing(f64),
    #[error("segment length {0} m: must be finite and at least the spacing")]
    Segment(f64),
}

/// IRI (ASTM E1926) of elevations `y` (m) sampled every `dx` m, overall and per `segment_m`.
#[allow(non_snake_case)]
pub fn iri(y: &[f64], dx: f64, segment_m: f64) -> Result<Iri, IriError> {
    if !(1e-4..=0.3).contains(&dx) {
        return Err(IriError::Spacing(dx));
    }
    if !(segment_m >= dx && segment_m.is_finite()) {
        return Err(IriError::Segment(segment_m));
    }
    let length_m = dx * y.len().saturating_sub(1) as f64;
    let k = ((BASE_M / dx).round() as usize).max(1);
    let i11 = (INIT_M / dx).round() as usize;
    if y.len() <= i11.max(k) + 1 {
        return Err(IriError::TooShort { length_m });
    }
    let (A, B) = golden_car();
    let ST = expm(&(A * (dx / SPEED_M_S)));
    let PR = A.try_inverse().expect("the golden car's A is invertible (k1 > 0)") * (ST - Matrix4::identity()) * B;
    let s0 = (y[i11] - y[0]) / (i11 as f64 * dx);
    let mut z = Vector4::new(s0, 0.0, s0, 0.0);
    let steps = y.len() - k;
    let nseg = ((steps as f64 * dx) / segment_m - 1e-9).ceil().max(1.0) as usize;
    let (mut sum, mut seg_sum, mut seg_n) = (0.0, vec![0.0; nseg], vec![0usize; nseg]);
    let base = k as f64 * dx;
    for i in 0..steps {
        let s = (y[i + k] - y[i]) / base;
        z = ST * z + PR * s;
        let rs = (z[0] - z[2]).abs();
        sum += rs;
        let g = (((i as f64 * dx) / segment_m) as usize).min(nseg - 1);
        seg_sum[g] += rs;
        seg_n[g] += 1;
    }
    let segments = (0..nseg)
        .filter(|g| seg_n[*g] > 0)
        .map(|g| (g as f64 * segment_m, ((g + 1) as f64 * segment_m).min(steps as f64 * dx), 1e3 * seg_sum[g] / seg_n[g] as f64))
        .collect();
    Ok(Iri { overall_m_per_km: 1e3 * sum / steps as f64, segments })
}

/// Steady-state amplitude ratio |zs - zu| / |y| of the golden car at circular frequency omega.
pub fn relative_gain(omega: f64) -> f64 {
    use rustfft::num_complex::Complex64 as C64;
    let s = C64::new(0.0, omega);
    let body = s * s + C * s + K2;
    let link = C * s + K2;
    let zu = C64::new(K1, 0.0) / (MU * s * s + link + K1 - link * link / body);
    (zu * (-(s * s)) / body).norm()
}

/// The closed form: IRI (m/km) of y = a sin(2 pi X / lambda) in steady state. The smoothed
/// slope has amplitude a (2 pi / lambda) sinc(pi B / lambda); z1 - z3 is that times the
/// relative gain at omega = 2 pi v / lambda; the mean of |sin| is 2 / pi.
pub fn iri_of_sinusoid(a_m: f64, lambda_m: f64) -> f64 {
    let q = std::f64::consts::PI * BASE_M / lambda_m;
    let slope = a_m * 2.0 * std::f64::consts::PI / lambda_m * q.sin() / q;
    1e3 * 2.0 / std::f64::consts::PI * slope * relative_gain(2.0 * std::f64::consts::PI * SPEED_M_S / lambda_m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn sine(a: f64, lambda: f64, dx: f64, length: f64) -> Vec<f64> {
        (0..=(length / dx).round() as usize).map(|j| a * (2.0 * PI * j as f64 * dx / lambda).sin()).collect()
    }

    #[test]
    fn iri_of_a_long_sinusoid_matches_the_golden_car_transfer_function() {
        // 0.5 % over wavelengths of 1-30 m; the profile is 200 wavelengths (at least 2 km) so the
        // start-up transient (decay length about 7 m) weighs little.
        let dx = 0.025;
        let mut worst: f64 = 0.0;
        for lambda in [1.0f64, 1.5, 2.0, 3.0, 5.0, 8.0, 12.0, 20.0, 30.0] {
            let length = (200.0 * lambda).max(2000.0);
            let got = iri(&sine(0.005, lambda, dx, length), dx, 1e9).unwrap().overall_m_per_km;
            let want = iri_of_sinusoid(0.005, lambda);
            let err = got / want - 1.0;
            eprintln!("lambda {lambda:>5} m: IRI {got:.5} m/km, closed form {want:.5}, error {:+.4} %", 100.0 * err);
            worst = worst.max(err.abs());
        }
        assert!(worst < 0.005, "worst relative error {worst}");
    }

    #[test]
    fn iri_is_linear_in_amplitude_and_zero_on_a_flat_road() {
        let dx = 0.05;
        let mut y: Vec<f64> = sine(0.003, 7.0, dx, 500.0);
        for (j, v) in y.iter_mut().enumerate() {
            *v += 0.001 * (2.0 * PI * j as f64 * dx / 2.3).cos();
        }
        let a = iri(&y, dx, 100.0).unwrap();
        let y3: Vec<f64> = y.iter().map(|v| 3.0 * v).collect();
        let b = iri(&y3, dx, 100.0).unwrap();
        assert!((b.overall_m_per_km / a.overall_m_per_km - 3.0).abs() < 1e-12);
        for (s, t) in a.segments.iter().zip(&b.segments) {
            assert!((t.2 / s.2 - 3.0).abs() < 1e-12);
        }
        assert_eq!(a.segments.len(), 5);
        assert!(a.segments[4].0 == 400.0 && (a.segments[4].1 - 499.8).abs() < 1e-9, "{:?}", a.segments[4]);
        let flat = iri(&vec![0.0; 2000], dx, 100.0).unwrap();
        assert_eq!(flat.overall_m_per_km, 0.0);
        // A constant grade is also flat for the car (the initialisation puts it in steady state).
        let grade: Vec<f64> = (0..2000).map(|j| 0.03 * j as f64 * dx).collect();
        assert!(iri(&grade, dx, 100.0).unwrap().overall_m_per_km < 1e-9);
    }

    #[test]
    fn bad_inputs_are_errors() {
        assert_eq!(iri(&[0.0; 100], 0.05, 100.0), Err(IriError::TooShort { length_m: 4.95 }));
        assert_eq!(iri(&[0.0; 100], 0.5, 100.0), Err(IriError::Spacing(0.5)));
        assert_eq!(iri(&[0.0; 1000], 0.05, 0.0), Err(IriError::Segment(0.0)));
    }

    #[test]
    fn the_step_matrices_are_exact() {
        // exp(A t) exp(A t) = exp(2 A t), and the state matrix's eigen-decay is the car's.
        let (a, _) = golden_car();
        let e1 = expm(&(a * 0.001));
        let e2 = expm(&(a * 0.002));
        assert!((e1 * e1 - e2).norm() < 1e-13);
    }
}
