//! Monte Carlo estimate of Pf by importance sampling: u = c + z with z standard normal and the
//! sampling centre c (the FORM design point, or the origin for crude Monte Carlo); each sample
//! weighs w = phi(u) / phi(z) = exp((|z|^2 - |u|^2) / 2), and
//!
//!   Pf = mean(p(x) w),  SE = sd(p(x) w) / sqrt(N),
//!
//! with p(x) = 1[g(x) <= 0] in general. Where g is monotone in some variables
//! ([`LimitState::exact_variables`]: R in g = R - S, or a load), the one of them with the largest
//! |u*_k| (the most important at the design point) is integrated exactly and only the others are
//! drawn: p = P[g <= 0 | x_-k], from X_k's CDF (conditional Monte Carlo: Rubinstein and Kroese
//! 2017, Sec. 5.4; Ditlevsen and Madsen 1996, Ch. 8). The estimate is unbiased either way, and
//! conditioning never raises its variance (the law of total variance), so it checks FORM without
//! FORM's linearisation, with fewer draws.
//! The draws come in antithetic pairs z and -z around the centre (Rubinstein and Kroese 2017,
//! Sec. 5.2), the pair's mean one sample: unbiased, and on the paper run's 300 rows it narrows
//! the interval at the same cost (docs/VERIFICATION.md).
//! The interval on beta maps Pf -+ z SE through beta = -Phi^-1(Pf).

use rand_core::Rng;
use serde::Serialize;

use super::{beta_of, phi_inv, LimitState, Marginal};

#[derive(Debug, Clone, Serialize)]
pub struct MonteCarlo {
    /// Evaluations of the limit state: twice the antithetic pairs.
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

/// Independent standard normal variates by Marsaglia's polar method, in pairs, the second of a
/// pair kept for the next call.
struct Normals {
    spare: Option<f64>,
}

impl Normals {
    fn next(&mut self, rng: &mut impl Rng) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        loop {
            let (a, b) = (2.0 * rng::uniform(rng) - 1.0, 2.0 * rng::uniform(rng) - 1.0);
            let s = a * a + b * b;
            if s > 0.0 && s < 1.0 {
                let f = (-2.0 * s.ln() / s).sqrt();
                self.spare = Some(b * f);
                return a * f;
            }
        }
    }
}

/// `samples` evaluations (rounded up to whole pairs, at least 2) around `centre` (standard normal
/// space), interval at `level` in (0, 1).
/// The variable integrated exactly is drawn from no stream, and its centre is unused.
pub fn monte_carlo(vars: &[Marginal], ls: &impl LimitState, centre: &[f64], samples: usize, level: f64, rng: &mut impl Rng) -> MonteCarlo {
    let n = vars.len();
    let value: Vec<_> = vars.iter().map(Marginal::value_at).collect();
    // The first of the largest |u*_k|, so ties are settled by the order of the variables.
    let exact = ls.exact_variables().iter().copied().filter(|&k| k < n).fold(None, |best: Option<usize>, k| match best {
        Some(b) if centre[b].abs() >= centre[k].abs() => Some(b),
        _ => Some(k),
    });
    let drawn: Vec<usize> = (0..n).filter(|&i| Some(i) != exact).collect();
    let (mut z, mut x) = (vec![0.0; n], vec![0.0; n]);
    let (mut s1, mut s2) = (0.0, 0.0);
    let mut normals = Normals { spare: None };
    // Antithetic pairs: z and -z, each standard normal, so each pair's mean is unbiased; the
    // pairs are independent, so the error is that of their means.
    let pairs = samples.div_ceil(2).max(2);
    for _ in 0..pairs {
        for &i in &drawn {
            z[i] = normals.next(rng);
        }
        let mut pw = 0.0;
        for sign in [1.0, -1.0] {
            let (mut zz, mut uu) = (0.0, 0.0);
            for &i in &drawn {
                let zi = sign * z[i];
                let u = centre[i] + zi;
                zz += zi * zi;
                uu += u * u;
                x[i] = value[i](u);
            }
            let p = match exact {
                Some(k) => ls.conditional_pf(k, &x, &vars[k]),
                None => f64::from(u8::from(ls.g(&x) <= 0.0)),
            };
            if p > 0.0 {
                pw += 0.5 * p * (0.5 * (zz - uu)).exp();
            }
        }
        s1 += pw;
        s2 += pw * pw;
    }
    let nf = pairs as f64;
    let pf = s1 / nf;
    let var = ((s2 / nf - pf * pf) * nf / (nf - 1.0)).max(0.0);
    let se = (var / nf).sqrt();
    let q = -phi_inv((1.0 - level) / 2.0);
    let lo_pf = pf + q * se;
    let hi_pf = pf - q * se;
    MonteCarlo {
        samples: 2 * pairs,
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

    /// g = R - S with R log-normal and S normal, integrated exactly over R or S, or neither.
    struct Margin(&'static [usize]);
    impl LimitState for Margin {
        fn g(&self, x: &[f64]) -> f64 {
            x[0] - x[1]
        }
        fn gradient(&self, _: &[f64], o: &mut [f64]) {
            o.copy_from_slice(&[1.0, -1.0]);
        }
        fn exact_variables(&self) -> &[usize] {
            self.0
        }
        fn conditional_pf(&self, k: usize, x: &[f64], m: &Marginal) -> f64 {
            match k {
                0 => m.cdf(x[1]),
                _ => m.sf(x[0]),
            }
        }
    }

    #[test]
    fn integrating_the_resistance_exactly_agrees_and_narrows_the_interval() {
        let vars = [M::LogNormal { mean: 300.0, sd: 30.0 }, M::Normal { mean: 150.0, sd: 25.0 }];
        // The exact Pf: the integral of f_S(s) F_R(s) ds, by the trapezoid rule on +-10 sd of S.
        let (r, s) = (vars[0], vars[1]);
        let (a, b, m) = (150.0 - 250.0, 150.0 + 250.0, 200_000);
        let h = (b - a) / m as f64;
        let exact: f64 = (0..=m)
            .map(|i| {
                let x = a + h * i as f64;
                let w = if i == 0 || i == m { 0.5 } else { 1.0 };
                w * h * crate::density((x - s.mean()) / s.sd()) / s.sd() * r.cdf(x)
            })
            .sum();
        assert!(exact > 1e-5 && exact < 1e-3, "{exact}");
        let f = form(&vars, &Margin(&[])).unwrap();
        let run =
            |exact: &'static [usize], case: &str| monte_carlo(&vars, &Margin(exact), &f.u_star, 20_000, 0.95, &mut rng::stream(3, "test", case));
        let (plain, on_r, on_s, chosen) = (run(&[], "plain"), run(&[0], "r"), run(&[1], "s"), run(&[0, 1], "chosen"));
        for mc in [&plain, &on_r, &on_s, &chosen] {
            assert!((mc.pf - exact).abs() < 4.0 * mc.se, "{} {} {}", mc.pf, exact, mc.se);
        }
        // Conditioning removes the indicator's variance: at the same N its error is a fraction
        // of the plain one, the more so on the more important variable (S here: |u*_S| > |u*_R|).
        assert!(f.u_star[1].abs() > f.u_star[0].abs());
        assert!(on_r.se < 0.5 * plain.se && on_s.se < on_r.se, "{} {} {}", on_s.se, on_r.se, plain.se);
        assert_eq!((chosen.pf, chosen.se), (run(&[1], "chosen").pf, run(&[1], "chosen").se));
        assert!((on_s.pf - exact).abs() < 0.01 * exact, "{} {}", on_s.pf, exact);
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
