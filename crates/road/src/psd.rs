//! The roughness PSD of Eq. (4) and its discretisation into the N bands of Eq. (3).
//!
//! Eq. (4) fixes the waviness at 2, phi(n) = phi(n0) (n/n0)^-2; ISO 8608 fits a general
//! waviness w, Gd(n) = Gd(n0) (n/n0)^-w. [`Psd::w`] holds it: w = 2 takes the paper's exact
//! arithmetic (`powi(-2)`), any other w `libm::pow` (glibc's pow picks FMA code at run time, so
//! its last bits could differ between CPU types; see `fft.rs`). Two reference frequencies are in use: the
//! paper's n0 = 1/(2 pi) cycle/m ([`N0`], here) and ISO 8608's 0.1 cycle/m
//! (`classify::ISO_N0`); [`Psd::phi_n0_from_iso`] carries a level from one to the other along
//! the power law.

use std::f64::consts::PI;

/// The discontinuity frequency n0 = 1/(2 pi) cycle/m of Eq. (4).
pub const N0: f64 = 1.0 / (2.0 * PI);

/// The paper's waviness (Eq. 4).
pub const PAPER_W: f64 = 2.0;

/// A one-sided displacement PSD phi(n) = phi(n0) (n/n0)^-w on (n1, n2) (w = 2 in Eq. 4), cut
/// into `bands` equal bands whose centres carry the cosines of Eq. (3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Psd {
    /// phi(n0), m3/cycle.
    pub phi_n0: f64,
    /// Lower and upper cut-off spatial frequencies, cycle/m.
    pub n1: f64,
    pub n2: f64,
    pub bands: usize,
    /// Waviness w: 2 ([`PAPER_W`]) in Eq. (4); a measured road's fitted value for `matched`.
    pub w: f64,
}

impl Psd {
    /// Eq. (4): phi(n) = phi(n0) (n / n0)^-2; with a general waviness phi(n0) (n / n0)^-w.
    pub fn phi(&self, n: f64) -> f64 {
        if self.w == PAPER_W {
            self.phi_n0 * (n / N0).powi(-2)
        } else {
            self.phi_n0 * libm::pow(n / N0, -self.w)
        }
    }

    /// phi(n0) at the paper's n0 = 1/(2 pi) of a PSD whose level is `gd_iso` at ISO 8608's
    /// `iso_n0` (0.1 cycle/m) with waviness w: Gd(iso_n0) (n0 / iso_n0)^-w = Gd (iso_n0 / n0)^w
    /// (for w = 2 with `powi(2)`, as `Convention::Iso8608` and the shipped sample do).
    pub fn phi_n0_from_iso(gd_iso: f64, iso_n0: f64, w: f64) -> f64 {
        if w == PAPER_W {
            gd_iso * (iso_n0 / N0).powi(2)
        } else {
            gd_iso * libm::pow(iso_n0 / N0, w)
        }
    }

    /// Band width dn = (n2 - n1) / N.
    pub fn dn(&self) -> f64 {
        (self.n2 - self.n1) / self.bands as f64
    }

    /// Centre of band k (0-based): n_k = n1 + (k + 1/2) dn.
    pub fn n_k(&self, k: usize) -> f64 {
        self.n1 + (k as f64 + 0.5) * self.dn()
    }

    /// Amplitude of the k-th cosine of Eq. (3): sqrt(2 phi(n_k) dn).
    pub fn amplitude(&self, k: usize) -> f64 {
        (2.0 * self.phi(self.n_k(k)) * self.dn()).sqrt()
    }

    /// Variance of the continuous PSD: the integral of phi over [n1, n2]: for w = 2
    /// phi(n0) n0^2 (1/n1 - 1/n2); in general phi(n0) n0^w (n1^(1-w) - n2^(1-w)) / (w - 1),
    /// and phi(n0) n0 ln(n2 / n1) for w = 1.
    pub fn variance(&self) -> f64 {
        if self.w == PAPER_W {
            self.phi_n0 * N0 * N0 * (1.0 / self.n1 - 1.0 / self.n2)
        } else if self.w == 1.0 {
            self.phi_n0 * N0 * libm::log(self.n2 / self.n1)
        } else {
            let e = 1.0 - self.w;
            self.phi_n0 * libm::pow(N0, self.w) * (libm::pow(self.n1, e) - libm::pow(self.n2, e)) / (self.w - 1.0)
        }
    }

    /// Variance of the profile of Eq. (3) exactly: sum of A_k^2 / 2 = sum of phi(n_k) dn.
    pub fn discrete_variance(&self) -> f64 {
        (0..self.bands).map(|k| self.phi(self.n_k(k)) * self.dn()).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn psd_passes_through_phi_n0_with_slope_minus_two() {
        let p = Psd { phi_n0: 16e-6, n1: 0.01, n2: 3.0, bands: 1000, w: PAPER_W };
        assert!((p.phi(N0) - 16e-6).abs() < 1e-18);
        assert!((p.phi(2.0 * N0) / p.phi(N0) - 0.25).abs() < 1e-12);
    }

    #[test]
    fn discrete_variance_converges_to_the_integral() {
        let mut p = Psd { phi_n0: 1e-6, n1: 0.01, n2: 3.0, bands: 100, w: PAPER_W };
        let mut last = f64::INFINITY;
        for bands in [100, 1000, 10000] {
            p.bands = bands;
            let err = (p.discrete_variance() / p.variance() - 1.0).abs();
            assert!(err < last, "midpoint error must shrink: {err} at N = {bands}");
            last = err;
        }
        assert!(last < 1e-4, "{last}");
    }

    #[test]
    fn general_waviness_variance_is_the_limit_of_the_discrete_one() {
        // The closed form against the midpoint sum at growing N, for w on both sides of 1 and 2
        // and at w = 1 (the log case); and continuity of the closed form through w = 1 and 2.
        for w in [0.5, 1.0, 1.5, 1.9, 2.5, 3.0] {
            let mut p = Psd { phi_n0: 4e-6, n1: 0.02, n2: 2.5, bands: 100, w };
            let mut last = f64::INFINITY;
            for bands in [100, 1000, 10000, 100000] {
                p.bands = bands;
                let err = (p.discrete_variance() / p.variance() - 1.0).abs();
                assert!(err < last, "w = {w}: midpoint error must shrink: {err} at N = {bands}");
                last = err;
            }
            assert!(last < 1e-6, "w = {w}: {last}");
        }
        let v = |w: f64| Psd { phi_n0: 4e-6, n1: 0.02, n2: 2.5, bands: 10, w }.variance();
        for w0 in [1.0, 2.0] {
            let (lo, hi) = (v(w0 - 1e-7), v(w0 + 1e-7));
            assert!((lo / v(w0) - 1.0).abs() < 1e-5 && (hi / v(w0) - 1.0).abs() < 1e-5, "w0 = {w0}: {lo} {} {hi}", v(w0));
        }
    }

    #[test]
    fn w_two_takes_the_paper_arithmetic_and_general_w_the_power_law() {
        let paper = Psd { phi_n0: 16e-6, n1: 0.01, n2: 3.0, bands: 1000, w: PAPER_W };
        for k in [0, 17, 999] {
            let n = paper.n_k(k);
            assert_eq!(paper.phi(n).to_bits(), (16e-6 * (n / N0).powi(-2)).to_bits());
        }
        let p = Psd { w: 2.5, ..paper };
        assert!((p.phi(N0) - 16e-6).abs() < 1e-18);
        assert!((p.phi(2.0 * N0) / p.phi(N0) - 2f64.powf(-2.5)).abs() < 1e-12);
    }

    #[test]
    fn the_two_reference_frequencies_convert_exactly() {
        // A level at ISO's 0.1 cycle/m and the level at 1/(2 pi) describe one PSD: evaluated at
        // any n they agree, for every w; for w = 2 the factor is (0.2 pi)^2.
        let iso_n0 = 0.1;
        for w in [1.0, 1.7, 2.0, 2.8] {
            let gd = 1024e-6;
            let p = Psd { phi_n0: Psd::phi_n0_from_iso(gd, iso_n0, w), n1: 0.01, n2: 3.0, bands: 10, w };
            for n in [0.01, iso_n0, 0.5, 2.9] {
                let iso = gd * (n / iso_n0).powf(-w);
                assert!((p.phi(n) / iso - 1.0).abs() < 1e-12, "w = {w}, n = {n}: {} vs {iso}", p.phi(n));
            }
            assert!((p.phi(iso_n0) / gd - 1.0).abs() < 1e-12);
        }
        let f = Psd::phi_n0_from_iso(1.0, iso_n0, 2.0);
        assert!((f - (0.2 * std::f64::consts::PI).powi(2)).abs() < 1e-15, "{f}");
        // The conversion the ISO convention and the shipped sample use, bit for bit.
        assert_eq!(Psd::phi_n0_from_iso(16e-6, iso_n0, 2.0).to_bits(), (16e-6 * (0.1 / N0).powi(2)).to_bits());
    }
}
