//! The lowest eigenpairs of K phi = omega^2 M phi by shift-invert Lanczos.
//!
//! Lanczos runs on the operator (K - sigma M)^-1 M, which is symmetric in the M-inner product;
//! its largest eigenvalues theta are the eigenvalues omega^2 = sigma + 1/theta closest above the
//! shift, which converge first. Every new vector is M-orthogonalised twice against all earlier
//! ones (full reorthogonalisation), so no spurious copies appear. A Ritz pair is converged when
//! |beta_j s_ji| <= tol |theta_i|; the solve stops when a run of converged Ritz values from the
//! lowest up reaches past the cut-off (and at least `min_modes`), so no mode below the cut-off
//! is missed unless the start vector is exactly orthogonal to it. The start vector is a fixed
//! pseudo-random vector (the same for every model of a size, never the study's seed) and each
//! eigenvector's sign is fixed (its first entry larger than 1e-3 of its largest is positive),
//! so the modes of a model are the same bytes whatever the master seed. The factorisation is
//! faer's sparse Cholesky with AMD ordering, single-threaded, so results are reproducible.
//!
//! ## Reference
//! Ericsson & Ruhe (1980), The spectral transformation Lanczos method; Parlett, The Symmetric
//! Eigenvalue Problem (1998), ch. 13.

use nalgebra::DMatrix;
use thiserror::Error;

use super::sparse::SymMatrix;
use rng::{stream, uniform};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Request {
    /// Every mode up to this frequency...
    pub cutoff_hz: f64,
    /// ...and at least this many...
    pub min_modes: usize,
    /// ...but never more than this many.
    pub max_modes: usize,
    /// sigma in rad^2/s^2; negative keeps K - sigma M positive definite when K is singular.
    pub shift: f64,
    /// Relative residual at which a Ritz pair counts as converged.
    pub tol: f64,
}

#[derive(Debug, Error, PartialEq)]
pub enum EigenError {
    #[error("K - sigma M is not positive definite (an unsupported or mechanism-like model?)")]
    NotPositiveDefinite,
    #[error("Lanczos did not converge: {converged} converged modes after {steps} steps, wanted {wanted}; the mesh may be too coarse for the requested modes")]
    NoConvergence { converged: usize, wanted: usize, steps: usize },
}

/// Eigenvalues omega^2 (ascending) and M-orthonormal eigenvectors.
#[derive(Debug, Clone)]
pub struct Eigen {
    pub omega2: Vec<f64>,
    pub shapes: Vec<Vec<f64>>,
    pub lanczos_steps: usize,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn axpy(y: &mut [f64], a: f64, x: &[f64]) {
    y.iter_mut().zip(x).for_each(|(y, x)| *y += a * x);
}

/// The Lanczos start vector of an `n`-DOF model: fixed, pseudo-random (so no mode is
/// orthogonal to it by symmetry).
pub fn start_vector(n: usize) -> Vec<f64> {
    let mut rng = stream(0, "lanczos", "start vector");
    (0..n).map(|_| uniform(&mut rng) - 0.5).collect()
}

/// The sign convention: the first entry larger than 1e-3 of the largest is positive.
fn fix_sign(phi: &mut [f64]) {
    let big = phi.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if let Some(first) = phi.iter().find(|x| x.abs() > 1e-3 * big) {
        if *first < 0.0 {
            phi.iter_mut().for_each(|x| *x = -*x);
        }
    }
}

#[allow(non_snake_case)]
pub fn lowest_modes(K: &SymMatrix, M: &SymMatrix, req: &Request) -> Result<Eigen, EigenError> {
    let n = K.n;
    let shifted = if req.shift == 0.0 { K.clone() } else { K.plus_scaled(M, -req.shift) };
    let chol = shifted.cholesky().ok_or(EigenError::NotPositiveDefinite)?;
    let cutoff = (2.0 * std::f64::consts::PI * req.cutoff_hz).powi(2);
    let max_steps = n.min(3 * req.max_modes + 60);

    let mut q: Vec<Vec<f64>> = Vec::new();
    let mut mq: Vec<Vec<f64>> = Vec::new();
    let (mut alpha, mut beta): (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    let mut v: Vec<f64> = start_vector(n);
    let mut mv = M.apply(&v);
    let b0 = dot(&v, &mv).sqrt();
    v.iter_mut().for_each(|x| *x /= b0);
    mv.iter_mut().for_each(|x| *x /= b0);
    q.push(v);
    mq.push(mv);
    let mut last_converged = 0;
    for j in 0..max_steps {
        let mut w = mq[j].clone();
        chol.solve(&mut w);
        let a = dot(&mq[j], &w);
        axpy(&mut w, -a, &q[j]);
        if j > 0 {
            axpy(&mut w, -beta[j - 1], &q[j - 1]);
        }
        for _ in 0..2 {
            for i in 0..=j {
                let c = dot(&mq[i], &w);
                axpy(&mut w, -c, &q[i]);
            }
        }
        alpha.push(a);
        let mw = M.apply(&w);
        let b = dot(&w, &mw).max(0.0).sqrt();
        let steps = j + 1;
        let check = steps >= req.min_modes.min(n) && (steps % 10 == 0 || steps == max_steps || b < 1e-12 * a.abs());
        if check {
            let (lams, vecs, conv) = ritz(&alpha, &beta, b, req.tol);
            // Converged prefix, from the lowest omega^2 up.
            let prefix = conv.iter().take_while(|c| **c).count();
            last_converged = prefix;
            let lam = |i: usize| req.shift + 1.0 / lams[i];
            let done = prefix == lams.len() && b < 1e-12 * a.abs()
                || prefix > 0 && prefix >= req.min_modes.min(n) && (lam(prefix - 1) > cutoff || prefix >= req.max_modes);
            if done {
                let mut keep = (0..prefix).filter(|&i| lam(i) <= cutoff).count().max(req.min_modes.min(prefix));
                keep = keep.min(req.max_modes);
                let omega2 = (0..keep).map(lam).collect();
                let shapes = (0..keep)
                    .map(|i| {
                        let mut phi = vec![0.0; n];
                        for (k, qk) in q.iter().enumerate().take(steps) {
                            axpy(&mut phi, vecs[(k, i)], qk);
                        }
                        let norm = dot(&phi, &M.apply(&phi)).sqrt();
                        phi.iter_mut().for_each(|x| *x /= norm);
                        fix_sign(&mut phi);
                        phi
                    })
                    .collect();
                return Ok(Eigen { omega2, shapes, lanczos_steps: steps });
            }
        }
        if b < 1e-12 * a.abs() || steps == max_steps {
            break;
        }
        beta.push(b);
        q.push(w.iter().map(|x| x / b).collect());
        mq.push(mw.iter().map(|x| x / b).collect());
    }
    Err(EigenError::NoConvergence { converged: last_converged, wanted: req.min_modes, steps: alpha.len() })
}

/// Ritz values theta (descending, i.e. omega^2 ascending), vectors of T, and convergence flags.
fn ritz(alpha: &[f64], beta: &[f64], b_last: f64, tol: f64) -> (Vec<f64>, DMatrix<f64>, Vec<bool>) {
    let m = alpha.len();
    let mut t = DMatrix::zeros(m, m);
    for i in 0..m {
        t[(i, i)] = alpha[i];
        if i + 1 < m {
            t[(i, i + 1)] = beta[i];
            t[(i + 1, i)] = beta[i];
        }
    }
    let eig = t.symmetric_eigen();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let theta: Vec<f64> = order.iter().map(|&i| eig.eigenvalues[i]).collect();
    let mut vecs = DMatrix::zeros(m, m);
    for (c, &i) in order.iter().enumerate() {
        vecs.set_column(c, &eig.eigenvectors.column(i));
    }
    let conv = (0..m).map(|c| theta[c] > 0.0 && (b_last * vecs[(m - 1, c)]).abs() <= tol * theta[c].abs()).collect();
    (theta, vecs, conv)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sparse::Assembler;

    /// A chain of springs and masses: K = tridiag(-1, 2, -1) k, M = m I; closed-form spectrum.
    #[test]
    fn spring_chain_spectrum_is_exact() {
        let (n, k, m) = (400, 1e6, 10.0);
        let (mut ka, mut ma) = (Assembler::new(n), Assembler::new(n));
        for i in 0..n {
            ka.add_one(i, i, 2.0 * k);
            ma.add_one(i, i, m);
            if i + 1 < n {
                ka.add_one(i, i + 1, -k);
                ka.add_one(i + 1, i, -k);
            }
        }
        let (kk, mm) = (ka.finish(), ma.finish());
        let req = Request { cutoff_hz: 30.0, min_modes: 5, max_modes: 100, shift: 0.0, tol: 1e-10 };
        let e = lowest_modes(&kk, &mm, &req).unwrap();
        let exact = |j: usize| 4.0 * k / m * ((j as f64 * std::f64::consts::PI) / (2.0 * (n as f64 + 1.0))).sin().powi(2);
        let below = (1..=n).filter(|&j| exact(j) <= (2.0 * std::f64::consts::PI * 30.0f64).powi(2)).count();
        assert_eq!(e.omega2.len(), below.max(5));
        for (i, w2) in e.omega2.iter().enumerate() {
            assert!((w2 / exact(i + 1) - 1.0).abs() < 1e-9, "mode {}: {w2} vs {}", i + 1, exact(i + 1));
            let r: f64 = {
                let kp = kk.apply(&e.shapes[i]);
                let mp = mm.apply(&e.shapes[i]);
                kp.iter().zip(&mp).map(|(a, b)| (a - w2 * b).powi(2)).sum::<f64>().sqrt() / kp.iter().map(|a| a * a).sum::<f64>().sqrt()
            };
            assert!(r < 1e-7, "residual {r}");
        }
    }
}
