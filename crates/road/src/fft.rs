//! Transforms and trigonometry that give the same bits on every machine.
//!
//! A crossing's profile is synthesised again wherever the crossing runs (a Slurm task on any
//! node), from its spec and seed: the key promises the same bytes everywhere. rustfft's default
//! planner picks AVX or SSE code at run time, and the bits of its results differ from the scalar
//! code's (measured: 8 135 of 8 192 values of one transform); glibc's sin and cos dispatch on
//! the CPU too. So the road room uses rustfft's scalar planner and the pure-Rust `libm` crate.

use std::sync::Arc;

use rustfft::num_complex::Complex64;
use rustfft::{Fft, FftPlannerScalar};

/// The forward FFT of length `len` (unnormalised).
pub fn forward(len: usize) -> Arc<dyn Fft<f64>> {
    FftPlannerScalar::<f64>::new().plan_fft_forward(len)
}

/// The inverse FFT of length `len` (unnormalised).
pub fn inverse(len: usize) -> Arc<dyn Fft<f64>> {
    FftPlannerScalar::<f64>::new().plan_fft_inverse(len)
}

/// r e^{i theta}.
pub fn polar(r: f64, theta: f64) -> Complex64 {
    let (s, c) = libm::sincos(theta);
    Complex64::new(r * c, r * s)
}

/// cos(x).
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polar_and_cos_agree_with_the_platform_to_rounding() {
        for k in 0..1000 {
            let t = -50.0 + 0.1037 * k as f64;
            let (a, b) = (polar(2.0, t), Complex64::from_polar(2.0, t));
            assert!((a - b).norm() < 1e-15 * 2.0, "{t}");
            assert!((cos(t) - t.cos()).abs() < 4e-16, "{t}");
        }
    }

    #[test]
    fn the_scalar_transform_inverts() {
        let x: Vec<Complex64> = (0..96).map(|j| Complex64::new((j as f64 * 0.37).sin(), (j as f64 * 0.11).cos())).collect();
        let mut y = x.clone();
        forward(96).process(&mut y);
        inverse(96).process(&mut y);
        for (a, b) in x.iter().zip(&y) {
            assert!((a - b / 96.0).norm() < 1e-14);
        }
    }
}
