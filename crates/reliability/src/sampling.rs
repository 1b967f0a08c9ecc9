//! Monte Carlo estimate of Pf by importance sampling: u = c + z with z standard normal and the
//! sampling centre c (the FORM design point, or the origin for crude Monte Carlo); each sample
//! weighs w = phi(u) / phi(z) = exp((|z|^2 - |u|^2) / 2), and
//!
//!   Pf = mean(1[g <= 0] w),  SE = sd(1[g <= 0] w) / sqrt(N).
//!
//! The estimate is unbiased whatever the centre, so it checks FORM without using FORM's
//! linearisation; the interval on beta maps Pf -+ z SE through beta = -Phi^-1(Pf).

use rand_core::Rng;
use serde::Serialize;

use super::{beta_of, phi_inv, LimitState, Marginal};

#[derive(Debug, Clone, Serialize)]
pub struct MonteCarlo {
    pub samples: usize,
    pub pf: f64,
    pub se: f64,
    pub beta: f64,
    /// The central interval of beta at `level` (from Pf -+ z SE; the upper end is infinite
    /// when Pf - z SE <= 0).
    pub beta_lo: f64,
    pub beta_hi: f64,
    pub level: f64,
}

/// A pair of independent standard normal variates (Box-Muller).
fn normals(rng: &mut impl Rng) -> (f64, f64) {
    let (a, b) = (1.0 - rng::uniform(rng), rng::uniform(rng));
    let r = (-2.0 * a.ln()).sqrt();
    let t = 2.0 * std::f64::consts::PI * b;
    (r * t.cos(), r * t.sin())
}

/// `samples` draws around `centre` (standard normal space), interval at `level` in (0, 1).
pub fn monte_carlo(vars: &[Marginal], ls: &impl LimitState, centre: &[f64], samples: usize, level: f64, rng: &mut impl Rng) -> MonteCarlo {
    let n = vars.len();
    let value: Vec<_> = vars.iter().map(Marginal::value_at).collect();
    let (mut z, mut x) = (vec![0.0; n], vec![0.0; n]);
    let (mut s1, mut s2) = (0.0, 0.0);
    for _ in 0..samples {
        for i in (0..n).step_by(2) {
            let (a, b) = normals(rng);
            z[i] = a;
            if i + 1 < n {
                z[i + 1] = b;
            }
        }
        let (mut zz, mut uu) = (0.0, 0.0);
        for i in 0..n {
            let u = centre[i] + z[i];
            zz += z[i] * z[i];
            uu += u * u;
            x[i] = value[i](u);
        }
        if ls.g(&x) <= 0.0 {
            let w = (0.5 * (zz - uu)).exp();
            s1 += w;
            s2 += w * w;
        }
    }
    let nf = samples as f64;
    let pf = s1 / nf;
    let var = ((s2 / nf - pf * pf) * nf / (nf - 1.0)).max(0.0);
    let se = (var / nf).sqrt();
    let q = -phi_inv((1.0 - level) / 2.0);
    let lo_pf = pf + q * se;
    let hi_pf = pf - q * se;
    MonteCarlo {
        samples,
        pf,
        se,
        beta: beta_of(pf),
        beta_lo: beta_of(lo_pf.min(1.0)),
        beta_hi: if hi_pf > 0.0 { beta_of(hi_pf) } else { f64::INFINITY },
        level,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::form::{form, Linear};
    use crate::{phi, Marginal as M};

    #[test]
    fn importance_sampling_finds_the_exact_pf_of_a_linear_margin() {
        let vars = [M::Normal { mean: 300.0, sd: 30.0 }, M::Normal { mean: 100.0, sd: 10.0 }, M::Normal { mean: 80.0, sd: 20.0 }];
        let ls = Linear { c0: 0.0, c: vec![1.0, -1.0, -1.0] };
        let f = form(&vars, &ls).unwrap();
        let exact = phi(-f.beta);
        let mc = monte_carlo(&vars, &ls, &f.u_star, 20_000, 0.95, &mut rng::stream(1, "test", "is"));
        assert!((mc.pf - exact).abs() < 4.0 * mc.se, "{} {} {}", mc.pf, exact, mc.se);
        assert!(mc.se < 0.02 * exact, "{}", mc.se / exact);
        assert!(mc.beta_lo < f.beta && f.beta < mc.beta_hi);
        // Crude sampling (centre at the origin) agrees, with a far larger error for the same N.
        let crude = monte_carlo(&vars, &ls, &[0.0; 3], 20_000, 0.95, &mut rng::stream(1, "test", "crude"));
        assert!((crude.pf - exact).abs() < 4.0 * crude.se.max(1e-12) || crude.pf == 0.0);
        assert!(crude.se > 3.0 * mc.se);
    }

    #[test]
    fn a_wrong_pf_is_outside_the_interval() {
        // The check the stage makes (FORM's beta inside the Monte Carlo interval) fails for a
        // beta that is off by 0.05: the interval is narrower than that.
        let vars = [M::LogNormal { mean: 2.5, sd: 0.25 }, M::ExtremeI { u: 1.0, beta: 0.12 }];
        struct D;
        impl LimitState for D {
            fn g(&self, x: &[f64]) -> f64 {
                x[0] - x[1]
            }
            fn gradient(&self, _: &[f64], o: &mut [f64]) {
                o.copy_from_slice(&[1.0, -1.0]);
            }
        }
        let f = form(&vars, &D).unwrap();
        let mc = monte_carlo(&vars, &D, &f.u_star, 100_000, 0.95, &mut rng::stream(2, "test", "is"));
        assert!(mc.beta_hi - mc.beta_lo < 0.05, "{mc:?}");
        assert!(!(mc.beta_lo..=mc.beta_hi).contains(&(f.beta + 0.05)));
    }
}
