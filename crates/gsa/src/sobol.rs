//! Variance-based (Sobol') sensitivity indices on a Saltelli design (Saltelli et al. 2010,
//! "Variance based sensitivity analysis of model output. Design and estimator for the total
//! sensitivity index", Computer Physics Communications 181, 259–270).
//!
//! The design: two N × k matrices A and B from one 2k-dimensional Owen-scrambled Sobol'
//! sequence (`sobol_burley`, Burley 2020; A from dimensions 0..k, B from k..2k), and for each
//! factor i the matrix AB_i, A with its column i taken from B: N (k + 2) runs in all.
//! N a power of two keeps the Sobol' points balanced.
//!
//! The estimators, Saltelli et al. (2010) Table 2, with f_A = f(A), f_B = f(B), f_i = f(AB_i)
//! row by row and V the variance of the 2N values f_A and f_B together (divisor 2N):
//!
//! * first order, Table 2 (b) (Saltelli et al. 2010):  S_i = (1/N) Σ_j f_B,j (f_i,j − f_A,j) / V;
//! * total, Table 2 (f) (Jansen 1999):                ST_i = (1/(2N)) Σ_j (f_A,j − f_i,j)² / V.
//!
//! The outputs enter the first-order sum centred on f0, the mean of f_A and f_B (f_B,j − f0
//! in place of f_B,j), as SALib standardises them: the expectation is unchanged, since
//! E(f_i − f_A) = 0, but an output offset c no longer adds c (1/N) Σ (f_i − f_A) / V, the
//! sampling error of a zero mean magnified by the offset. The indices are then, up to rounding,
//! invariant to a shift of the output.
//!
//! Intervals: the bootstrap over the N rows (a row carries its k + 2 runs together), the
//! percentile interval of each index over B resamples. The interaction share ST_i − S_i is
//! bootstrapped the same way, per resample, and `interaction` is set when its interval lies
//! above zero. (The bootstrap treats the quasi-random rows as a random sample, as is usual,
//! e.g. SALib; it then over- rather than understates the spread.)

use rand_core::Rng;

use crate::bootstrap::{percentile_interval, resample, Bootstrap};
use crate::design::{check_factors, Design, GsaError};
use crate::factor::Factor;

/// The largest base sample sobol_burley's sequence provides, 2^16.
pub const MAX_BASE_SAMPLES: usize = 1 << 16;

/// A Saltelli design: the base matrices A and B (N rows of k unit coordinates each).
#[derive(Debug, Clone, PartialEq)]
pub struct SaltelliDesign {
    /// The factors, in coordinate order.
    pub factors: Vec<Factor>,
    /// The scramble seed passed to `sobol_burley::sample`.
    pub scramble: u32,
    /// A, N rows, from Sobol' dimensions 0..k.
    pub a: Vec<Vec<f64>>,
    /// B, N rows, from Sobol' dimensions k..2k.
    pub b: Vec<Vec<f64>>,
}

impl SaltelliDesign {
    /// N, the base sample size.
    pub fn rows(&self) -> usize {
        self.a.len()
    }

    /// Row j of AB_i: row j of A with coordinate i from row j of B.
    pub fn ab(&self, i: usize, j: usize) -> Vec<f64> {
        let mut x = self.a[j].clone();
        x[i] = self.b[j][i];
        x
    }
}

impl Design for SaltelliDesign {
    fn factors(&self) -> &[Factor] {
        &self.factors
    }

    /// Row by row, k + 2 points per row: A_j, B_j, AB_1,j, ..., AB_k,j. A prefix of whole
    /// rows is itself a (smaller) Saltelli design.
    fn points(&self) -> Vec<Vec<f64>> {
        let k = self.factors.len();
        let mut out = Vec::with_capacity(self.runs());
        for j in 0..self.rows() {
            out.push(self.a[j].clone());
            out.push(self.b[j].clone());
            out.extend((0..k).map(|i| self.ab(i, j)));
        }
        out
    }

    fn runs(&self) -> usize {
        self.rows() * (self.factors.len() + 2)
    }
}

/// A Saltelli design of base size `n` (N ≤ 2^16, k ≤ 128 factors), its scramble seed the
/// first u32 of `rng::stream(seed, "gsa", "saltelli-scramble")`. A_j,i = sample(j, i, s),
/// B_j,i = sample(j, k + i, s).
pub fn saltelli_design(factors: &[Factor], n: usize, seed: u64) -> Result<SaltelliDesign, GsaError> {
    check_factors(factors)?;
    let k = factors.len();
    if n == 0 || n > MAX_BASE_SAMPLES {
        return Err(GsaError::SampleSize(n));
    }
    if 2 * k > sobol_burley::NUM_DIMENSIONS as usize {
        return Err(GsaError::TooManyFactors(k));
    }
    let scramble = rng::stream(seed, "gsa", "saltelli-scramble").next_u32();
    let row = |j: usize, d0: usize| -> Vec<f64> { (0..k).map(|i| sobol_burley::sample(j as u32, (d0 + i) as u32, scramble) as f64).collect() };
    let a = (0..n).map(|j| row(j, 0)).collect();
    let b = (0..n).map(|j| row(j, k)).collect();
    Ok(SaltelliDesign { factors: factors.to_vec(), scramble, a, b })
}

/// The Sobol' indices of one factor, with their bootstrap intervals.
#[derive(Debug, Clone, PartialEq)]
pub struct SobolIndex {
    /// The factor's name.
    pub name: String,
    /// S_i, the first-order index (Saltelli et al. 2010).
    pub first: f64,
    /// Percentile interval of S_i (NaN with no resamples).
    pub first_interval: (f64, f64),
    /// ST_i, the total index (Jansen 1999).
    pub total: f64,
    /// Percentile interval of ST_i.
    pub total_interval: (f64, f64),
    /// Percentile interval of ST_i − S_i, the share of V in interactions involving factor i.
    pub interaction_interval: (f64, f64),
    /// Whether that interval lies above zero (false with no resamples).
    pub interaction: bool,
}

/// Sobol' indices of every factor, and what entered them.
#[derive(Debug, Clone, PartialEq)]
pub struct SobolResult {
    /// One entry per factor, in coordinate order.
    pub indices: Vec<SobolIndex>,
    /// The mean of f_A and f_B together.
    pub mean: f64,
    /// V, their variance (divisor 2N); the indices are NaN when it is zero.
    pub variance: f64,
    /// Rows whose k + 2 outputs were all finite, the N of the estimators.
    pub rows_used: usize,
    /// Rows of the design.
    pub rows_total: usize,
}

/// The rows' outputs split by matrix: f_A, f_B and f_i (f_ab[i][j]).
struct Rows {
    fa: Vec<f64>,
    fb: Vec<f64>,
    fab: Vec<Vec<f64>>,
}

impl Rows {
    /// (mean, V, S_i, ST_i) over the rows `sel` (with repeats, for a resample).
    fn estimate(&self, sel: &[usize]) -> (f64, f64, Vec<f64>, Vec<f64>) {
        let n = sel.len() as f64;
        let mean = sel.iter().map(|&j| self.fa[j] + self.fb[j]).sum::<f64>() / (2.0 * n);
        let var = sel.iter().map(|&j| (self.fa[j] - mean).powi(2) + (self.fb[j] - mean).powi(2)).sum::<f64>() / (2.0 * n);
        // f_B centred on f0: the same estimator, invariant to a shift of the output.
        let first = self.fab.iter().map(|fi| sel.iter().map(|&j| (self.fb[j] - mean) * (fi[j] - self.fa[j])).sum::<f64>() / n / var).collect();
        let total = self.fab.iter().map(|fi| sel.iter().map(|&j| (self.fa[j] - fi[j]).powi(2)).sum::<f64>() / (2.0 * n) / var).collect();
        (mean, var, first, total)
    }
}

/// First-order and total Sobol' indices from the outputs in the order of [`Design::points`]
/// (the estimators in the module documentation). A row with any non-finite output (NaN: a
/// failed run) is dropped whole, all k + 2 of its runs; `rows_used` counts the rest. The
/// bootstrap draws from `rng::stream(boot.seed, "gsa-sobol-bootstrap", "rows")`.
pub fn sobol_indices(design: &SaltelliDesign, outputs: &[f64], boot: &Bootstrap) -> Result<SobolResult, GsaError> {
    boot.validate()?;
    let k = design.factors.len();
    if outputs.len() != design.runs() {
        return Err(GsaError::OutputLength { expected: design.runs(), got: outputs.len() });
    }
    let mut rows = Rows { fa: Vec::new(), fb: Vec::new(), fab: vec![Vec::new(); k] };
    for y in outputs.chunks(k + 2).filter(|y| y.iter().all(|v| v.is_finite())) {
        rows.fa.push(y[0]);
        rows.fb.push(y[1]);
        for i in 0..k {
            rows.fab[i].push(y[2 + i]);
        }
    }
    let n = rows.fa.len();
    if n < 2 {
        return Err(GsaError::TooFewRows(n));
    }
    let all: Vec<usize> = (0..n).collect();
    let (mean, variance, first, total) = rows.estimate(&all);

    let mut rng = rng::stream(boot.seed, "gsa-sobol-bootstrap", "rows");
    let (mut bf, mut bt, mut bd) = (vec![Vec::new(); k], vec![Vec::new(); k], vec![Vec::new(); k]);
    for _ in 0..boot.resamples {
        let (_, _, f, t) = rows.estimate(&resample(n, &mut rng));
        for i in 0..k {
            bf[i].push(f[i]);
            bt[i].push(t[i]);
            bd[i].push(t[i] - f[i]);
        }
    }
    let indices = (0..k)
        .map(|i| {
            let interaction_interval = percentile_interval(&bd[i], boot.level);
            SobolIndex {
                name: design.factors[i].name.clone(),
                first: first[i],
                first_interval: percentile_interval(&bf[i], boot.level),
                total: total[i],
                total_interval: percentile_interval(&bt[i], boot.level),
                interaction_interval,
                interaction: interaction_interval.0 > 0.0,
            }
        })
        .collect();
    Ok(SobolResult { indices, mean, variance, rows_used: n, rows_total: design.rows() })
}
