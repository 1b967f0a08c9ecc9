//! The roughness PSD of Eq. (4) and its discretisation into the N bands of Eq. (3).

use std::f64::consts::PI;

/// The discontinuity frequency n0 = 1/(2 pi) cycle/m of Eq. (4).
pub const N0: f64 = 1.0 / (2.0 * PI);

/// A one-sided displacement PSD phi(n) = phi(n0) (n/n0)^-2 on (n1, n2), cut into `bands`
/// equal bands whose centres carry the cosines of Eq. (3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Psd {
    /// phi(n0), m3/cycle.
    pub phi_n0: f64,
    /// Lower and upper cut-off spatial frequencies, cycle/m.
    pub n1: f64,
    pub n2: f64,
    pub bands: usize,
}

impl Psd {
    /// Eq. (4): phi(n) = phi(n0) (n / n0)^-2.
    pub fn phi(&self, n: f64) -> f64 {
        self.phi_n0 * (n / N0).powi(-2)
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

    /// Variance of the continuous PSD: the integral of phi over [n1, n2],
    /// phi(n0) n0^2 (1/n1 - 1/n2).
    pub fn variance(&self) -> f64 {
        self.phi_n0 * N0 * N0 * (1.0 / self.n1 - 1.0 / self.n2)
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
        let p = Psd { phi_n0: 16e-6, n1: 0.01, n2: 3.0, bands: 1000 };
        assert!((p.phi(N0) - 16e-6).abs() < 1e-18);
        assert!((p.phi(2.0 * N0) / p.phi(N0) - 0.25).abs() < 1e-12);
    }

    #[test]
    fn discrete_variance_converges_to_the_integral() {
        let mut p = Psd { phi_n0: 1e-6, n1: 0.01, n2: 3.0, bands: 100 };
        let mut last = f64::INFINITY;
        for bands in [100, 1000, 10000] {
            p.bands = bands;
            let err = (p.discrete_variance() / p.variance() - 1.0).abs();
            assert!(err < last, "midpoint error must shrink: {err} at N = {bands}");
            last = err;
        }
        assert!(last < 1e-4, "{last}");
    }
}
