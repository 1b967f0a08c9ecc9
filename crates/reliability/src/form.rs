//! FORM: the design point u* of g(x(u)) = 0 nearest the origin of the standard normal space,
//! found by the improved Hasofer-Lind-Rackwitz-Fiessler iteration (iHL-RF: Zhang and Der
//! Kiureghian 1995). From u_k, with G = g(x(u_k)) and its gradient a = dG/du,
//!
//!   u_HL = ((a . u_k - G) / |a|^2) a,
//!
//! and the step u_k + lambda (u_HL - u_k), lambda halved from 1 until the merit
//! m(u) = |u|^2 / 2 + c |G(u)| falls (c = 2 |u_k| / |a| + 10). Converged when the step moves u
//! by less than `tol` (1 + |u|) and |G| is below `tol` times |G(0)| (G is taken over |G(0)|). Then beta = |u*|, negative
//! when the means themselves fail (G(0) < 0), and the importance factors are
//! alpha = -a / |a| at u* (u* = beta alpha: alpha < 0 for a resistance, > 0 for a load; the
//! alpha_i^2 sum to 1 and share the variance of the linearised margin).

use serde::Serialize;
use thiserror::Error;

use super::Marginal;

/// A limit state: g(x) (failure where g <= 0) and its gradient in x.
pub trait LimitState {
    fn g(&self, x: &[f64]) -> f64;
    fn gradient(&self, x: &[f64], out: &mut [f64]);
    /// The variables in which g is monotone, so that P[g <= 0 | the others] has a closed form
    /// ([`LimitState::conditional_pf`]); Monte Carlo then integrates over one of them exactly.
    fn exact_variables(&self) -> &[usize] {
        &[]
    }
    /// P[g <= 0 | x without x_k] for a k of [`LimitState::exact_variables`], x_k distributed as
    /// `marginal` (x_k itself is to be ignored).
    fn conditional_pf(&self, _k: usize, _x: &[f64], _marginal: &Marginal) -> f64 {
        f64::NAN
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct Form {
    pub beta: f64,
    /// The design point in the standard normal space, and in the variables' own units.
    pub u_star: Vec<f64>,
    pub x_star: Vec<f64>,
    /// Importance factors alpha_i (u* = beta alpha).
    pub alpha: Vec<f64>,
    pub iterations: usize,
}

#[derive(Debug, Clone, PartialEq, Error)]
pub enum FormError {
    #[error("FORM did not converge in {iterations} iterations (last beta {beta:.6}, last step {step:.3e}, last g {g:.3e})")]
    NotConverged { iterations: usize, beta: f64, step: f64, g: f64 },
    #[error("FORM met a zero or non-finite gradient of the limit state at iteration {0}")]
    BadGradient(usize),
    #[error("FORM met a non-finite limit state value at iteration {0}")]
    BadValue(usize),
}

pub const MAX_ITERATIONS: usize = 200;
pub const TOLERANCE: f64 = 1e-10;

/// The value and u-gradient of G(u) = g(x(u)) / scale.
fn eval(vars: &[Marginal], ls: &impl LimitState, scale: f64, u: &[f64], x: &mut [f64], dx: &mut [f64], gx: &mut [f64], a: &mut [f64]) -> f64 {
    for i in 0..vars.len() {
        (x[i], dx[i]) = vars[i].from_standard(u[i]);
    }
    ls.gradient(x, gx);
    for i in 0..vars.len() {
        a[i] = gx[i] * dx[i] / scale;
    }
    ls.g(x) / scale
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// FORM of `ls` with independent variables `vars`.
pub fn form(vars: &[Marginal], ls: &impl LimitState) -> Result<Form, FormError> {
    let n = vars.len();
    let (mut u, mut x, mut dx, mut gx, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    // G is taken over |g| at the means, so that the merit function's two terms are both
    // dimensionless whatever the units of g.
    let g0 = eval(vars, ls, 1.0, &u, &mut x, &mut dx, &mut gx, &mut a);
    if !g0.is_finite() {
        return Err(FormError::BadValue(0));
    }
    let scale = g0.abs().max(f64::MIN_POSITIVE);
    let mut g = eval(vars, ls, scale, &u, &mut x, &mut dx, &mut gx, &mut a);
    let (mut trial, mut xt, mut dxt, mut gxt, mut at) = (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut step = f64::INFINITY;
    for it in 1..=MAX_ITERATIONS {
        let an = norm(&a);
        if !(an.is_finite() && an > 0.0) {
            return Err(FormError::BadGradient(it));
        }
        let s = (a.iter().zip(&u).map(|(a, u)| a * u).sum::<f64>() - g) / (an * an);
        let d: Vec<f64> = (0..n).map(|i| s * a[i] - u[i]).collect();
        let c = 2.0 * norm(&u) / an + 10.0;
        let merit = |u: &[f64], g: f64| 0.5 * u.iter().map(|v| v * v).sum::<f64>() + c * g.abs();
        let m0 = merit(&u, g);
        let mut lambda = 1.0;
        let mut gt;
        loop {
            for i in 0..n {
                trial[i] = u[i] + lambda * d[i];
            }
            gt = eval(vars, ls, scale, &trial, &mut xt, &mut dxt, &mut gxt, &mut at);
            if !gt.is_finite() {
                return Err(FormError::BadValue(it));
            }
            if merit(&trial, gt) < m0 || lambda < 1e-3 {
                break;
            }
            lambda /= 2.0;
        }
        step = norm(&d) * lambda;
        std::mem::swap(&mut u, &mut trial);
        std::mem::swap(&mut x, &mut xt);
        std::mem::swap(&mut a, &mut at);
        g = gt;
        if step <= TOLERANCE * (1.0 + norm(&u)) && g.abs() <= TOLERANCE {
            let an = norm(&a);
            let sign = if g0 < 0.0 { -1.0 } else { 1.0 };
            return Ok(Form { beta: sign * norm(&u), alpha: a.iter().map(|v| -v / an).collect(), u_star: u, x_star: x, iterations: it });
        }
    }
    Err(FormError::NotConverged { iterations: MAX_ITERATIONS, beta: norm(&u), step, g: g * scale })
}

/// g = sum_i c_i x_i + c_0: a linear margin.
pub struct Linear {
    pub c0: f64,
    pub c: Vec<f64>,
}

impl LimitState for Linear {
    fn g(&self, x: &[f64]) -> f64 {
        self.c0 + self.c.iter().zip(x).map(|(c, x)| c * x).sum::<f64>()
    }
    fn gradient(&self, _x: &[f64], out: &mut [f64]) {
        out.copy_from_slice(&self.c);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{beta_of, Marginal as M};

    #[test]
    fn a_linear_margin_of_normals_gives_mean_over_sd_exactly() {
        // g = R - D - L, R ~ N(300, 30), D ~ N(100, 10), L ~ N(80, 20).
        let vars = [M::Normal { mean: 300.0, sd: 30.0 }, M::Normal { mean: 100.0, sd: 10.0 }, M::Normal { mean: 80.0, sd: 20.0 }];
        let f = form(&vars, &Linear { c0: 0.0, c: vec![1.0, -1.0, -1.0] }).unwrap();
        let exact = 120.0 / (900.0f64 + 100.0 + 400.0).sqrt();
        assert!((f.beta - exact).abs() < 1e-9, "{} {exact}", f.beta);
        // alpha = -(c_i s_i) / sigma_g: R's negative, the loads' positive, squares summing to 1.
        let sg = 1400f64.sqrt();
        for (a, e) in f.alpha.iter().zip([-30.0 / sg, 10.0 / sg, 20.0 / sg]) {
            assert!((a - e).abs() < 1e-9, "{a} {e}");
        }
        assert!((f.x_star[0] - f.x_star[1] - f.x_star[2]).abs() < 1e-6);
        // A failing mean gives a negative beta.
        let f = form(&vars, &Linear { c0: -200.0, c: vec![1.0, -1.0, -1.0] }).unwrap();
        assert!((f.beta - (-80.0 / sg)).abs() < 1e-9, "{}", f.beta);
    }

    /// g = R - S with log-normal R and S: the surface ln R = ln S is a plane in u, so FORM is
    /// exact: beta = (mu_R - mu_S) / sqrt(s_R^2 + s_S^2) in the log parameters.
    struct Ratio;
    impl LimitState for Ratio {
        fn g(&self, x: &[f64]) -> f64 {
            x[0] - x[1]
        }
        fn gradient(&self, _x: &[f64], out: &mut [f64]) {
            out.copy_from_slice(&[1.0, -1.0]);
        }
    }

    #[test]
    fn log_normal_resistance_and_load_give_the_closed_form() {
        let (r, s) = (M::LogNormal { mean: 2.5, sd: 0.25 }, M::LogNormal { mean: 1.0, sd: 0.3 });
        let f = form(&[r, s], &Ratio).unwrap();
        let lp = |m: M| match m.params() {
            [(_, mu), (_, s)] => (mu, s),
        };
        let ((mr, sr), (ms, ss)) = (lp(r), lp(s));
        let exact = (mr - ms) / (sr * sr + ss * ss).sqrt();
        assert!((f.beta - exact).abs() < 1e-9, "{} {exact}", f.beta);
        assert!(f.iterations < 50);
        let _ = beta_of(0.5);
    }

    #[test]
    fn a_limit_state_that_never_fails_is_reported_not_converged() {
        // g = 1 + x^2 > 0 everywhere: no design point.
        struct Never;
        impl LimitState for Never {
            fn g(&self, x: &[f64]) -> f64 {
                1.0 + x[0] * x[0]
            }
            fn gradient(&self, x: &[f64], out: &mut [f64]) {
                out[0] = 2.0 * x[0];
            }
        }
        let e = form(&[M::Normal { mean: 1.0, sd: 1.0 }], &Never).unwrap_err();
        assert!(matches!(e, FormError::NotConverged { iterations: MAX_ITERATIONS, .. } | FormError::BadGradient(_)), "{e}");
    }
}
