//! Morris elementary effects: screening by one-at-a-time trajectories (Morris 1991,
//! "Factorial sampling plans for preliminary computational experiments", Technometrics 33),
//! with μ*, the mean of the absolute effects (Campolongo, Cariboni & Saltelli 2007, "An
//! effective screening design for sensitivity analysis of large models", Env. Modelling &
//! Software 22).
//!
//! The grid is {0, 1/(p − 1), ..., 1} in every unit coordinate, p even, and the jump is
//! Δ = p / (2 (p − 1)). A trajectory is the B* matrix of Morris (1991), in the notation of
//! Saltelli et al. (2008, "Global Sensitivity Analysis. The Primer", eq. 3.2):
//!
//! B* = (J x* + (Δ/2) [(2B − J) D* + J]) P*,
//!
//! with B the (k+1)×k strictly lower-triangular matrix of ones, J the matrix of ones, x* a
//! random base point of the grid with every coordinate in {0, ..., 1 − Δ}, D* a random
//! diagonal of ±1 (the directions) and P* a random permutation (the factor order). Row m of
//! B* differs from row m − 1 in factor P*(m) only, by d Δ; every coordinate stays within
//! [x*_i, x*_i + Δ] ⊂ [0, 1]. It is built here on integer grid indices (base index in
//! 0..p/2, jump p/2), so every point lies exactly on the grid.
//!
//! The elementary effect of step m, factor i, is EE_i = (y(x + Δ e_i) − y(x)) / Δ in unit-cube
//! coordinates: an effect per unit of the factor's normalised range, so μ* compares factors
//! of different units and ranges. For y = Σ c_i x_i with x_i = lo_i + u_i (hi_i − lo_i),
//! EE_i = c_i (hi_i − lo_i) exactly, hence μ = c_i (hi_i − lo_i), μ* = |c_i| (hi_i − lo_i), σ = 0.

use rand_chacha::ChaCha20Rng;

use crate::bootstrap::{percentile_interval, resample, Bootstrap};
use crate::design::{check_factors, Design, GsaError};
use crate::factor::Factor;

/// One step of a trajectory: the factor that changed and by how much (in unit coordinates,
/// +Δ or −Δ).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// The index of the factor that changed.
    pub factor: usize,
    /// The signed jump, ±Δ.
    pub delta: f64,
}

/// One Morris trajectory: k + 1 grid points, point m differing from point m − 1 by `steps[m − 1]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// The k + 1 points, each with k unit coordinates.
    pub points: Vec<Vec<f64>>,
    /// The k steps; each factor changes in exactly one.
    pub steps: Vec<Step>,
}

/// A Morris design: r trajectories on the p-level grid of the factors' unit cube.
#[derive(Debug, Clone, PartialEq)]
pub struct MorrisDesign {
    /// The factors, in coordinate order.
    pub factors: Vec<Factor>,
    /// p, the number of grid levels per coordinate.
    pub levels: usize,
    /// Δ = p / (2 (p − 1)).
    pub delta: f64,
    /// The r trajectories.
    pub trajectories: Vec<Trajectory>,
}

impl Design for MorrisDesign {
    fn factors(&self) -> &[Factor] {
        &self.factors
    }

    /// Trajectory by trajectory, each's k + 1 points in order: r (k + 1) points.
    fn points(&self) -> Vec<Vec<f64>> {
        self.trajectories.iter().flat_map(|t| t.points.iter().cloned()).collect()
    }

    fn runs(&self) -> usize {
        self.trajectories.len() * (self.factors.len() + 1)
    }
}

/// A Morris design of `trajectories` (r) trajectories on a `levels`-point (p, even; 4 or 6 is
/// usual) grid, drawn from `rng::stream(seed, "gsa", "morris-design")`.
pub fn morris_design(factors: &[Factor], trajectories: usize, levels: usize, seed: u64) -> Result<MorrisDesign, GsaError> {
    morris_design_with(factors, trajectories, levels, &mut rng::stream(seed, "gsa", "morris-design"))
}

/// As [`morris_design`], from the caller's generator. Per trajectory the draws are, in order:
/// the k base indices (floor(u p/2)), the k directions (u < 1/2: +Δ), then the factor order
/// by a Fisher–Yates shuffle, all from `rng::uniform`.
pub fn morris_design_with(factors: &[Factor], trajectories: usize, levels: usize, rng: &mut ChaCha20Rng) -> Result<MorrisDesign, GsaError> {
    check_factors(factors)?;
    if levels < 2 || levels % 2 != 0 {
        return Err(GsaError::MorrisLevels(levels));
    }
    if trajectories == 0 {
        return Err(GsaError::NoTrajectories);
    }
    let k = factors.len();
    let half = levels / 2;
    let top = (levels - 1) as f64;
    let delta = half as f64 / top;
    let coords = |idx: &[usize]| idx.iter().map(|&i| i as f64 / top).collect::<Vec<f64>>();
    let draw = |rng: &mut ChaCha20Rng, n: usize| ((rng::uniform(rng) * n as f64) as usize).min(n - 1);
    let trajectories = (0..trajectories)
        .map(|_| {
            let base: Vec<usize> = (0..k).map(|_| draw(rng, half)).collect();
            let up: Vec<bool> = (0..k).map(|_| rng::uniform(rng) < 0.5).collect();
            let mut order: Vec<usize> = (0..k).collect();
            for j in (1..k).rev() {
                order.swap(j, draw(rng, j + 1));
            }
            // A factor moving down starts at the top of its pair, x* + Δ.
            let mut idx: Vec<usize> = (0..k).map(|i| base[i] + if up[i] { 0 } else { half }).collect();
            let mut points = vec![coords(&idx)];
            let mut steps = Vec::with_capacity(k);
            for &i in &order {
                if up[i] {
                    idx[i] += half;
                } else {
                    idx[i] -= half;
                }
                points.push(coords(&idx));
                steps.push(Step { factor: i, delta: if up[i] { delta } else { -delta } });
            }
            Trajectory { points, steps }
        })
        .collect();
    Ok(MorrisDesign { factors: factors.to_vec(), levels, delta, trajectories })
}

/// Morris statistics of one factor.
#[derive(Debug, Clone, PartialEq)]
pub struct MorrisStats {
    /// The factor's name.
    pub name: String,
    /// μ = mean of the elementary effects (Morris 1991); NaN when none was usable.
    pub mu: f64,
    /// μ* = mean of |EE| (Campolongo et al. 2007); NaN when none was usable.
    pub mu_star: f64,
    /// σ = standard deviation of the effects, divisor n − 1 (Morris 1991); NaN below 2 effects.
    pub sigma: f64,
    /// How many effects entered the statistics (r, less those touching a failed run).
    pub used: usize,
    /// How many effects the design has for the factor (r, one per trajectory).
    pub total: usize,
    /// The usable effects, in trajectory order.
    pub effects: Vec<f64>,
}

impl MorrisStats {
    /// The bootstrap percentile interval of μ*, resampling this factor's effects, from
    /// `rng::stream(boot.seed, "gsa-morris-bootstrap", name)` (so a factor's interval does
    /// not depend on the other factors).
    pub fn mu_star_interval(&self, boot: &Bootstrap) -> Result<(f64, f64), GsaError> {
        boot.validate()?;
        let mut rng = rng::stream(boot.seed, "gsa-morris-bootstrap", &self.name);
        Ok(mu_star_interval(&self.effects, boot.resamples, boot.level, &mut rng))
    }
}

/// The elementary effects and their μ, μ*, σ per factor, from the outputs in the order of
/// [`Design::points`]. EE = (y_m − y_{m−1}) / (±Δ) for step m (see the module documentation).
/// A non-finite output (NaN: a failed run) drops the one or two effects that use that point,
/// and only those; `used` counts the rest.
pub fn elementary_effects(design: &MorrisDesign, outputs: &[f64]) -> Result<Vec<MorrisStats>, GsaError> {
    let k = design.factors.len();
    if outputs.len() != design.runs() {
        return Err(GsaError::OutputLength { expected: design.runs(), got: outputs.len() });
    }
    let mut effects = vec![Vec::with_capacity(design.trajectories.len()); k];
    for (t, y) in design.trajectories.iter().zip(outputs.chunks(k + 1)) {
        for (m, s) in t.steps.iter().enumerate() {
            let (a, b) = (y[m], y[m + 1]);
            if a.is_finite() && b.is_finite() {
                effects[s.factor].push((b - a) / s.delta);
            }
        }
    }
    Ok(design
        .factors
        .iter()
        .zip(effects)
        .map(|(f, ee)| {
            let n = ee.len() as f64;
            let mu = ee.iter().sum::<f64>() / n;
            let mu_star = ee.iter().map(|e| e.abs()).sum::<f64>() / n;
            let sigma = if ee.len() < 2 { f64::NAN } else { (ee.iter().map(|e| (e - mu).powi(2)).sum::<f64>() / (n - 1.0)).sqrt() };
            MorrisStats { name: f.name.clone(), mu, mu_star, sigma, used: ee.len(), total: design.trajectories.len(), effects: ee }
        })
        .collect())
}

/// The bootstrap percentile interval of μ* = mean |EE|: `resamples` times, draw as many
/// effects as there are with replacement and take the mean of their absolute values
/// (Campolongo et al. 2007 report such intervals); (NaN, NaN) with no effects or resamples.
pub fn mu_star_interval(effects: &[f64], resamples: usize, level: f64, rng: &mut ChaCha20Rng) -> (f64, f64) {
    if effects.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = effects.len();
    let draws: Vec<f64> = (0..resamples).map(|_| resample(n, rng).iter().map(|&j| effects[j].abs()).sum::<f64>() / n as f64).collect();
    percentile_interval(&draws, level)
}
