//! Modal analysis of a bridge model: the modes of Eq. (6), their kinds, and the static
//! influence fields used for R_s of Eq. (8).

use super::eigen::{lowest_modes, EigenError, Request};
use super::model::Model;

/// What a mode looks like.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModeKind {
    /// All girders move vertically the same way.
    VerticalBending,
    /// Girders move vertically in proportion to their position across the deck.
    Torsion,
    /// Sway across the bridge.
    Lateral,
    /// Motion along the span.
    Longitudinal,
    /// Anything else (transverse plate bending of the deck, mixed).
    Other,
}

impl ModeKind {
    pub fn name(self) -> &'static str {
        match self {
            ModeKind::VerticalBending => "vertical bending",
            ModeKind::Torsion => "torsion",
            ModeKind::Lateral => "lateral",
            ModeKind::Longitudinal => "longitudinal",
            ModeKind::Other => "other",
        }
    }
}

#[derive(Debug, Clone)]
pub struct Mode {
    pub freq_hz: f64,
    pub omega2: f64,
    /// M-normalised: phi^T M phi = 1. Sign fixed so the largest vertical deck value is positive.
    pub shape: Vec<f64>,
    pub kind: ModeKind,
    /// Half-waves along the span.
    pub half_waves: usize,
}

pub fn modes(model: &Model, req: &Request) -> Result<Vec<Mode>, EigenError> {
    let e = lowest_modes(&model.K, &model.M, req)?;
    Ok(e.omega2
        .iter()
        .zip(e.shapes)
        .map(|(&omega2, mut shape)| {
            // The first node within 1e-6 of the largest |w|: mirror nodes of a symmetric deck
            // tie up to round-off, and the first of them is the same node whatever the round-off.
            let big = (0..model.mesh.nodes()).map(|n| shape[6 * n + 2].abs()).fold(0.0f64, f64::max);
            let imax = (0..model.mesh.nodes()).find(|&n| shape[6 * n + 2].abs() >= big * (1.0 - 1e-6)).unwrap_or(0);
            if shape[6 * imax + 2] < 0.0 {
                shape.iter_mut().for_each(|v| *v = -*v);
            }
            let (kind, half_waves) = classify(model, &shape);
            Mode { freq_hz: omega2.max(0.0).sqrt() / (2.0 * std::f64::consts::PI), omega2, shape, kind, half_waves }
        })
        .collect())
}

/// Classifies a mode from the deck's translations and the girder lines' vertical motion.
pub fn classify(model: &Model, phi: &[f64]) -> (ModeKind, usize) {
    let mesh = &model.mesh;
    let mut t = [0.0; 3];
    for n in 0..mesh.nodes() {
        for (c, tc) in t.iter_mut().enumerate() {
            *tc += phi[6 * n + c].powi(2);
        }
    }
    let half_waves = |line: &[f64]| {
        let big = line.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let signs: Vec<f64> = line.iter().filter(|v| v.abs() > 0.05 * big).map(|v| v.signum()).collect();
        1 + signs.windows(2).filter(|w| w[0] != w[1]).count()
    };
    if t[1] > t[0].max(t[2]) {
        let line: Vec<f64> = (0..mesh.xs.len()).map(|ix| phi[6 * mesh.node(ix, mesh.ys.len() / 2) + 1]).collect();
        return (ModeKind::Lateral, half_waves(&line));
    }
    if t[0] > t[2] {
        return (ModeKind::Longitudinal, 1);
    }
    let w = |ix: usize, g: usize| phi[6 * mesh.node(ix, mesh.girder_iy[g]) + 2];
    let ng = mesh.girder_iy.len();
    let ix_star = (0..mesh.xs.len())
        .max_by(|&a, &b| {
            let s = |ix| (0..ng).map(|g| w(ix, g).abs()).sum::<f64>();
            s(a).total_cmp(&s(b))
        })
        .unwrap_or(0);
    let v: Vec<f64> = (0..ng).map(|g| w(ix_star, g)).collect();
    let big = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let same_sign = v.iter().all(|x| x.abs() <= 0.05 * big || x.signum() == v.iter().max_by(|a, b| a.abs().total_cmp(&b.abs())).unwrap().signum());
    if same_sign {
        let line: Vec<f64> = (0..mesh.xs.len()).map(|ix| (0..ng).map(|g| w(ix, g)).sum()).collect();
        return (ModeKind::VerticalBending, half_waves(&line));
    }
    let ys: Vec<f64> = mesh.girder_iy.iter().map(|&iy| mesh.ys[iy]).collect();
    let corr = {
        let (my, mv) = (ys.iter().sum::<f64>() / ng as f64, v.iter().sum::<f64>() / ng as f64);
        let sxy: f64 = ys.iter().zip(&v).map(|(y, x)| (y - my) * (x - mv)).sum();
        let sxx: f64 = ys.iter().map(|y| (y - my).powi(2)).sum();
        let syy: f64 = v.iter().map(|x| (x - mv).powi(2)).sum();
        sxy / (sxx * syy).sqrt()
    };
    if corr.abs() > 0.9 {
        let line: Vec<f64> = (0..mesh.xs.len()).map(|ix| w(ix, ng - 1) - w(ix, 0)).collect();
        return (ModeKind::Torsion, half_waves(&line));
    }
    (ModeKind::Other, 1)
}

/// Influence fields of the girders' mid-span deflections: field g holds, at every DOF, the
/// displacement under a unit *downward* load at girder g's mid-span, sign-flipped, so that by
/// Maxwell's reciprocity its deck deflection at (x, y) is the downward mid-span deflection of
/// girder g per unit downward load at (x, y).
pub fn influence_fields(model: &Model) -> Result<Vec<Vec<f64>>, EigenError> {
    let chol = model.K.cholesky().ok_or(EigenError::NotPositiveDefinite)?;
    let mesh = &model.mesh;
    let x_mid = mesh.xs[mesh.mid_ix()];
    Ok(mesh
        .girder_iy
        .iter()
        .map(|&iy| {
            let mut u = model.point_load(x_mid, mesh.ys[iy], -1.0).expect("mid-span lies on the deck");
            chol.solve(&mut u);
            u.iter_mut().for_each(|v| *v = -*v);
            u
        })
        .collect())
}
