//! The bridge as the coupled solver sees it: frequencies, damping, and mode shapes (and
//! static influence fields) along the lines the wheels run on.

use bridge::field::{hermite, LineField};

/// Values of several fields (modes, or influence fields) along one line of the deck.
pub trait Line: Send + Sync {
    fn fields(&self) -> usize;
    /// Writes f_i(x) and df_i/dx for every field; false (and nothing written) off the bridge.
    fn eval(&self, x: f64, f: &mut [f64], df: &mut [f64]) -> bool;
}

/// Exact cubic Hermite tables of finite-element fields along a line (see `bridge::field`).
/// Stored per element as four contiguous runs over the fields (w_i, w'_i, w_i+1, w'_i+1), so
/// the evaluation of all fields at a point is four vectorisable axpys.
#[derive(Debug, Clone)]
pub struct HermiteLine {
    x0: f64,
    dx: f64,
    elements: usize,
    fields: usize,
    /// [element][coefficient 0..4][field].
    data: Vec<f64>,
}

impl HermiteLine {
    pub fn new(lines: &[LineField]) -> Self {
        let first = &lines[0];
        let elements = first.wx_start.len();
        let fields = lines.len();
        let mut data = Vec::with_capacity(elements * fields * 4);
        for e in 0..elements {
            for k in 0..4 {
                data.extend(lines.iter().map(|l| l.element(e)[k]));
            }
        }
        HermiteLine { x0: first.x0, dx: first.dx, elements, fields, data }
    }
}

impl HermiteLine {
    /// The Hermite weights (value, slope) at x and the element's four coefficient runs.
    #[inline]
    fn block(&self, x: f64) -> Option<([f64; 4], [f64; 4], [&[f64]; 4])> {
        let t = (x - self.x0) / self.dx;
        if !(0.0..=self.elements as f64).contains(&t) {
            return None;
        }
        // t >= 0 here, so truncation is the floor (and needs no libm call).
        let e = (t as usize).min(self.elements - 1);
        let (v, d) = hermite(t - e as f64, self.dx);
        let n = self.fields;
        let block = &self.data[e * 4 * n..(e + 1) * 4 * n];
        let (c0, rest) = block.split_at(n);
        let (c1, rest) = rest.split_at(n);
        let (c2, c3) = rest.split_at(n);
        Some((v, d, [c0, c1, c2, c3]))
    }
}

impl Line for HermiteLine {
    fn fields(&self) -> usize {
        self.fields
    }
    #[inline]
    fn eval(&self, x: f64, f: &mut [f64], df: &mut [f64]) -> bool {
        let Some((v, d, [c0, c1, c2, c3])) = self.block(x) else { return false };
        for i in 0..self.fields {
            f[i] = v[0] * c0[i] + v[1] * c1[i] + v[2] * c2[i] + v[3] * c3[i];
            df[i] = d[0] * c0[i] + d[1] * c1[i] + d[2] * c2[i] + d[3] * c3[i];
        }
        true
    }
}

/// The modes of a simply supported uniform beam, mass-normalised:
/// phi_n(x) = sqrt(2 / (mu L)) sin(n pi x / L).
#[derive(Debug, Clone)]
pub struct SineLine {
    pub span_m: f64,
    pub modes: usize,
    pub mass_per_m: f64,
}

impl Line for SineLine {
    fn fields(&self) -> usize {
        self.modes
    }
    fn eval(&self, x: f64, f: &mut [f64], df: &mut [f64]) -> bool {
        if !(0.0..=self.span_m).contains(&x) {
            return false;
        }
        let a = (2.0 / (self.mass_per_m * self.span_m)).sqrt();
        for n in 0..self.modes {
            let k = (n + 1) as f64 * std::f64::consts::PI / self.span_m;
            f[n] = a * (k * x).sin();
            df[n] = a * k * (k * x).cos();
        }
        true
    }
}

/// Mid-span deflection (downward) of a simply supported beam per unit downward load at x:
/// x (3 L^2 - 4 x^2) / (48 EI) for x <= L/2, symmetric.
#[derive(Debug, Clone)]
pub struct BeamInfluence {
    pub span_m: f64,
    pub ei_n_m2: f64,
}

impl Line for BeamInfluence {
    fn fields(&self) -> usize {
        1
    }
    fn eval(&self, x: f64, f: &mut [f64], df: &mut [f64]) -> bool {
        let l = self.span_m;
        if !(0.0..=l).contains(&x) {
            return false;
        }
        let (a, s) = if x <= l / 2.0 { (x, 1.0) } else { (l - x, -1.0) };
        f[0] = a * (3.0 * l * l - 4.0 * a * a) / (48.0 * self.ei_n_m2);
        df[0] = s * (3.0 * l * l - 12.0 * a * a) / (48.0 * self.ei_n_m2);
        true
    }
}

/// Everything the coupled solver needs of a bridge.
pub struct ModalBridge {
    pub span_m: f64,
    /// Circular frequencies omega_i, rad/s.
    pub omega: Vec<f64>,
    /// Damping ratios eta_i.
    pub eta: Vec<f64>,
    /// Mode shapes along each wheel line, with the line's lateral position y.
    pub lines: Vec<(f64, Box<dyn Line>)>,
    /// Static influence fields (downward mid-span deflection of each girder per unit downward
    /// load) along the same lines, in the same order.
    pub influence: Vec<Box<dyn Line>>,
    /// phi_i at each girder's mid-span (upward), [girder][mode].
    pub girder_phi: Vec<Vec<f64>>,
    /// Along each line, per girder, the static response the modes miss:
    /// I_g(x) - sum_i phi_ig phi_i(x) / omega_i^2 (the mode-acceleration correction).
    pub residual: Vec<Box<dyn Line>>,
}

/// The residual of a simply supported beam's modal static response at mid-span, evaluated
/// from its closed forms (the verification bridge).
struct BeamResidual {
    influence: BeamInfluence,
    modes: SineLine,
    /// phi_i(L/2) / omega_i^2.
    weight: Vec<f64>,
}

impl Line for BeamResidual {
    fn fields(&self) -> usize {
        1
    }
    fn eval(&self, x: f64, f: &mut [f64], df: &mut [f64]) -> bool {
        let n = self.weight.len();
        let (mut p, mut dp) = (vec![0.0; n], vec![0.0; n]);
        if !self.influence.eval(x, f, df) || !self.modes.eval(x, &mut p, &mut dp) {
            return false;
        }
        for i in 0..n {
            f[0] -= self.weight[i] * p[i];
            df[0] -= self.weight[i] * dp[i];
        }
        true
    }
}

impl ModalBridge {
    pub fn modes(&self) -> usize {
        self.omega.len()
    }

    /// The line at lateral position y.
    pub fn line_at(&self, y: f64) -> Option<usize> {
        self.lines.iter().position(|(ly, _)| (ly - y).abs() < 1e-9)
    }

    /// The same beam with its mode line (and influence line) at each lateral position `ys`,
    /// for vehicles with several wheel lines on a beam (no variation across).
    pub fn with_lines(mut self, ys: &[f64]) -> Self {
        let mass_per_m = 2.0 / (self.span_m * self.girder_phi[0].first().map_or(1.0, |p| p * p));
        let ei = self.omega[0].powi(2) * mass_per_m / (std::f64::consts::PI / self.span_m).powi(4);
        self.set_beam_lines(ys, ei, mass_per_m);
        self
    }

    fn set_beam_lines(&mut self, ys: &[f64], ei_n_m2: f64, mass_per_m: f64) {
        let (span_m, modes) = (self.span_m, self.modes());
        let weight: Vec<f64> = (0..modes).map(|i| self.girder_phi[0][i] / self.omega[i].powi(2)).collect();
        self.lines = ys.iter().map(|&y| (y, Box::new(SineLine { span_m, modes, mass_per_m }) as Box<dyn Line>)).collect();
        self.influence = ys.iter().map(|_| Box::new(BeamInfluence { span_m, ei_n_m2 }) as Box<dyn Line>).collect();
        self.residual = ys
            .iter()
            .map(|_| {
                Box::new(BeamResidual {
                    influence: BeamInfluence { span_m, ei_n_m2 },
                    modes: SineLine { span_m, modes, mass_per_m },
                    weight: weight.clone(),
                }) as Box<dyn Line>
            })
            .collect();
    }

    /// A simply supported uniform beam with `modes` modes, one line at y = 0, one "girder".
    pub fn beam(span_m: f64, ei_n_m2: f64, mass_per_m: f64, damping_ratio: f64, modes: usize) -> Self {
        let omega = (1..=modes).map(|n| (n as f64 * std::f64::consts::PI / span_m).powi(2) * (ei_n_m2 / mass_per_m).sqrt()).collect();
        let a = (2.0 / (mass_per_m * span_m)).sqrt();
        let girder_phi = vec![(1..=modes).map(|n| a * (n as f64 * std::f64::consts::PI / 2.0).sin()).collect()];
        let mut b = ModalBridge {
            span_m,
            omega,
            eta: vec![damping_ratio; modes],
            lines: Vec::new(),
            influence: Vec::new(),
            girder_phi,
            residual: Vec::new(),
        };
        b.set_beam_lines(&[0.0], ei_n_m2, mass_per_m);
        b
    }
}

impl ModalBridge {
    /// From finite-element fields: mode shapes and influence fields on the deck grid, read
    /// along the wheel lines `line_y`. `omega` in rad/s; `girder_iy`/`mid_ix` locate each
    /// girder's mid-span node.
    #[allow(clippy::too_many_arguments)]
    pub fn from_fields(
        mesh: &bridge::model::Mesh,
        omega: Vec<f64>,
        eta: Vec<f64>,
        modes: &[bridge::field::DeckField],
        influence: &[bridge::field::DeckField],
        line_y: &[f64],
    ) -> Result<Self, String> {
        let mid = mesh.mid_ix();
        let girder_phi = mesh.girder_iy.iter().map(|&iy| modes.iter().map(|m| m.w[mesh.node(mid, iy)]).collect()).collect();
        let read = |fields: &[bridge::field::DeckField], y: f64| -> Result<HermiteLine, String> {
            let lines: Option<Vec<_>> = fields.iter().map(|f| f.along(mesh, y)).collect();
            Ok(HermiteLine::new(&lines.ok_or_else(|| format!("wheel line y = {y} m is off the deck (half width {} m)", mesh.ys[mesh.ys.len() - 1]))?))
        };
        let mut lines: Vec<(f64, Box<dyn Line>)> = Vec::new();
        let mut inf: Vec<Box<dyn Line>> = Vec::new();
        let mut residual: Vec<Box<dyn Line>> = Vec::new();
        let girder_phi: Vec<Vec<f64>> = girder_phi;
        for &y in line_y {
            lines.push((y, Box::new(read(modes, y)?)));
            inf.push(Box::new(read(influence, y)?));
            // Residual fields: the influence fields less the modal static response, per girder;
            // linear in the nodal data, so exact in the same Hermite form.
            let mode_lines: Vec<LineField> = modes.iter().map(|f| f.along(mesh, y).expect("checked above")).collect();
            let res: Vec<LineField> = influence
                .iter()
                .enumerate()
                .map(|(g, f)| {
                    let mut r = f.along(mesh, y).expect("checked above");
                    for (i, ml) in mode_lines.iter().enumerate() {
                        let wgt = girder_phi[g][i] / (omega[i] * omega[i]);
                        for (a, b) in r.w.iter_mut().zip(&ml.w) {
                            *a -= wgt * b;
                        }
                        for (a, b) in r.wx_start.iter_mut().zip(&ml.wx_start) {
                            *a -= wgt * b;
                        }
                        for (a, b) in r.wx_end.iter_mut().zip(&ml.wx_end) {
                            *a -= wgt * b;
                        }
                    }
                    r
                })
                .collect();
            residual.push(Box::new(HermiteLine::new(&res)));
        }
        Ok(ModalBridge { span_m: mesh.xs[mesh.xs.len() - 1] - mesh.xs[0], omega, eta, lines, influence: inf, girder_phi, residual })
    }
}
