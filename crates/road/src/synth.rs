//! Profiles of Eq. (3), evaluated exactly on a uniform grid by a chirp-z (Bluestein) transform.
//!
//! Eq. (3): r(X) = sum_k A_k cos(2 pi n_k X + theta_k), A_k = sqrt(2 phi(n_k) dn), with
//! theta_k uniform on [0, 2 pi). With n_k = a + k dn and X_j = x0 + j dx,
//!
//! r_j = Re[ e^{i 2 pi a X_j} sum_k b_k W^{kj} ],  b_k = A_k e^{i theta_k} e^{i 2 pi k dn x0},
//! W = e^{i 2 pi dn dx},
//!
//! and the inner sum is a chirp-z transform: with kj = (k^2 + j^2 - (j - k)^2)/2 it becomes a
//! convolution done by FFT in O((N + J) log(N + J)) instead of O(N J). Nothing is approximated:
//! the grid values equal the direct sum of cosines to rounding (tested). The slope dr/dX comes
//! from the same transform with b_k multiplied by i 2 pi n_k.

use std::cell::RefCell;
use std::collections::HashMap;
use std::f64::consts::PI;
use std::sync::Arc;

use rand_core::Rng;
use rustfft::num_complex::Complex64;
use rustfft::Fft;

use super::fft::{self, polar};

use super::psd::Psd;
use rng::uniform;

/// What determines one profile besides its random stream.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfileSpec {
    pub psd: Psd,
    /// Position of the first grid point, m (the bridge starts at 0).
    pub x0_m: f64,
    pub spacing_m: f64,
    pub points: usize,
}

/// Elevation and slope on a uniform grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    pub x0_m: f64,
    pub spacing_m: f64,
    pub elevation_m: Vec<f64>,
    pub slope: Vec<f64>,
}

impl Profile {
    pub fn x(&self, j: usize) -> f64 {
        self.x0_m + j as f64 * self.spacing_m
    }
}

/// Draws the N phase angles theta_k (in band order) and evaluates Eq. (3) on the grid.
pub fn synthesize(spec: &ProfileSpec, rng: &mut impl Rng) -> Profile {
    let psd = &spec.psd;
    let theta: Vec<f64> = (0..psd.bands).map(|_| 2.0 * PI * uniform(rng)).collect();
    let (elevation_m, slope) = evaluate(spec, &theta);
    Profile { x0_m: spec.x0_m, spacing_m: spec.spacing_m, elevation_m, slope }
}

/// Eq. (3) and its derivative on the grid for given phases.
pub fn evaluate(spec: &ProfileSpec, theta: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let psd = &spec.psd;
    let (n, j) = (psd.bands, spec.points);
    if psd.phi_n0 == 0.0 || n == 0 {
        return (vec![0.0; j], vec![0.0; j]);
    }
    let dn = psd.dn();
    let a = psd.n_k(0);
    let b: Vec<Complex64> = (0..n).map(|k| polar(psd.amplitude(k), theta[k] + 2.0 * PI * k as f64 * dn * spec.x0_m)).collect();
    let db: Vec<Complex64> = (0..n).map(|k| b[k] * Complex64::new(0.0, 2.0 * PI * psd.n_k(k))).collect();
    let sums = chirp_z(&[b, db], dn * spec.spacing_m, j);
    with_carrier(a, spec.x0_m, spec.spacing_m, j, |carrier| {
        let elevation = (0..j).map(|jj| (carrier[jj] * sums[0][jj]).re).collect();
        // d/dX of e^{i 2 pi a X} sum_k b_k e^{i 2 pi k dn X}: the carrier's i 2 pi a is folded
        // into n_k = a + k dn, so the slope is Re[carrier * sum_k b_k i 2 pi n_k W^{kj}].
        let slope = (0..j).map(|jj| (carrier[jj] * sums[1][jj]).re).collect();
        (elevation, slope)
    })
}

/// Runs `job` with the carrier e^{i 2 pi a X_j} on the grid X_j = x0 + j dx, j < m: the same
/// for every profile of one band and grid, so each thread keeps it (as [`with_chirp`]).
fn with_carrier<T>(a: f64, x0: f64, dx: f64, m: usize, job: impl FnOnce(&[Complex64]) -> T) -> T {
    thread_local! {
        static CARRIERS: RefCell<HashMap<(u64, u64, u64, usize), Vec<Complex64>>> = RefCell::new(HashMap::new());
    }
    CARRIERS.with(|cell| {
        let mut cache = cell.borrow_mut();
        if cache.len() >= 32 {
            cache.clear();
        }
        let c = cache
            .entry((a.to_bits(), x0.to_bits(), dx.to_bits(), m))
            .or_insert_with(|| (0..m).map(|jj| polar(1.0, 2.0 * PI * a * (x0 + jj as f64 * dx))).collect());
        job(c)
    })
}

/// y_j = sum_k x_k W^{kj} for j < m, W = e^{i 2 pi f}, for each input sequence.
fn chirp_z(inputs: &[Vec<Complex64>], f: f64, m: usize) -> Vec<Vec<Complex64>> {
    let n = inputs[0].len();
    with_chirp(n, f, m, |c| {
        let len = c.kernel.len();
        inputs
            .iter()
            .map(|x| {
                let mut u = vec![Complex64::new(0.0, 0.0); len];
                for k in 0..n {
                    u[k] = x[k] * c.w[k];
                }
                c.fwd.process_with_scratch(&mut u, &mut c.scratch);
                for (ui, vi) in u.iter_mut().zip(&c.kernel) {
                    *ui *= vi;
                }
                c.inv.process_with_scratch(&mut u, &mut c.scratch);
                let scale = 1.0 / len as f64;
                (0..m).map(|jj| u[jj] * c.w[jj] * scale).collect()
            })
            .collect()
    })
}

/// What a chirp-z transform of given (n, f, m) computes before it sees its input: the FFT
/// plans, the chirp w(q) = W^{q^2/2} = e^{i pi f q^2} for q < max(n, m), and the FFT of the
/// kernel v_p = W^{-p^2/2}, p = -(n-1) .. (m-1), laid out circularly. Every profile of a
/// bridge shares them, so each thread keeps them (the same values, computed once).
struct Chirp {
    fwd: Arc<dyn Fft<f64>>,
    inv: Arc<dyn Fft<f64>>,
    w: Vec<Complex64>,
    kernel: Vec<Complex64>,
    scratch: Vec<Complex64>,
}

impl Chirp {
    fn new(n: usize, f: f64, m: usize) -> Chirp {
        let len = (n + m - 1).next_power_of_two();
        // q^2 reduced modulo 2/f would lose nothing for exact f, but f is arbitrary, so the
        // phase is formed in f64 directly (q <= 2^20 keeps it exact to ~1e-9 rad).
        let w: Vec<Complex64> = (0..n.max(m)).map(|q| polar(1.0, PI * f * (q as f64) * (q as f64))).collect();
        let (fwd, inv) = (fft::forward(len), fft::inverse(len));
        let mut kernel = vec![Complex64::new(0.0, 0.0); len];
        for p in 0..m {
            kernel[p] = w[p].conj();
        }
        for p in 1..n {
            kernel[len - p] = w[p].conj();
        }
        let mut scratch = vec![Complex64::new(0.0, 0.0); fwd.get_inplace_scratch_len().max(inv.get_inplace_scratch_len())];
        fwd.process_with_scratch(&mut kernel, &mut scratch);
        Chirp { fwd, inv, w, kernel, scratch }
    }
}

/// Runs `job` with this thread's [`Chirp`] for (n, f, m), made on first use. A handful of
/// shapes per study (one per span); the cache is dropped if a run uses more.
fn with_chirp<T>(n: usize, f: f64, m: usize, job: impl FnOnce(&mut Chirp) -> T) -> T {
    thread_local! {
        static CHIRPS: RefCell<HashMap<(usize, u64, usize), Chirp>> = RefCell::new(HashMap::new());
    }
    CHIRPS.with(|cell| {
        let mut cache = cell.borrow_mut();
        if cache.len() >= 32 {
            cache.clear();
        }
        job(cache.entry((n, f.to_bits(), m)).or_insert_with(|| Chirp::new(n, f, m)))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rng::stream;

    fn spec(phi_n0: f64, bands: usize, points: usize) -> ProfileSpec {
        ProfileSpec { psd: Psd { phi_n0, n1: 0.01, n2: 3.0, bands, w: 2.0 }, x0_m: -45.0, spacing_m: 0.05, points }
    }

    #[test]
    fn fft_synthesis_equals_the_direct_sum_of_eq_3() {
        let s = spec(64e-6, 300, 700);
        let theta: Vec<f64> = {
            let mut r = stream(3, "test", "direct");
            (0..300).map(|_| 2.0 * PI * uniform(&mut r)).collect()
        };
        let (r, dr) = evaluate(&s, &theta);
        let scale = s.psd.variance().sqrt();
        for j in (0..700).step_by(37) {
            let x = s.x0_m + j as f64 * s.spacing_m;
            let (mut direct, mut slope) = (0.0, 0.0);
            for k in 0..300 {
                let arg = 2.0 * PI * s.psd.n_k(k) * x + theta[k];
                direct += s.psd.amplitude(k) * arg.cos();
                slope -= s.psd.amplitude(k) * 2.0 * PI * s.psd.n_k(k) * arg.sin();
            }
            assert!((r[j] - direct).abs() < 1e-10 * scale, "j={j}: {} vs {direct}", r[j]);
            assert!((dr[j] - slope).abs() < 1e-9 * scale, "j={j}: {} vs {slope}", dr[j]);
        }
    }

    #[test]
    fn same_stream_same_profile_and_smooth_is_flat() {
        let s = spec(16e-6, 1000, 2000);
        let a = synthesize(&s, &mut stream(1, "profiles", "b1-lc1-v30-good-r1"));
        let b = synthesize(&s, &mut stream(1, "profiles", "b1-lc1-v30-good-r1"));
        assert_eq!(a, b);
        let flat = synthesize(&spec(0.0, 1000, 10), &mut stream(1, "p", "c"));
        assert!(flat.elevation_m.iter().all(|&z| z == 0.0));
    }

    #[test]
    fn a_thread_s_cached_transform_gives_the_bits_of_a_fresh_one() {
        let (a, b) = (spec(64e-6, 300, 700), spec(16e-6, 200, 900));
        let theta: Vec<f64> = (0..300).map(|k| 0.01 * k as f64).collect();
        // A fresh thread has an empty cache; here the shapes alternate through the cache.
        let fresh = std::thread::spawn(move || evaluate(&a, &theta[..300])).join().unwrap();
        let theta: Vec<f64> = (0..300).map(|k| 0.01 * k as f64).collect();
        evaluate(&a, &theta);
        evaluate(&b, &theta[..200]);
        let again = evaluate(&a, &theta);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!((bits(&fresh.0), bits(&fresh.1)), (bits(&again.0), bits(&again.1)));
    }
}
