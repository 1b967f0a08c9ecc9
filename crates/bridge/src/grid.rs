//! The structured deck grid: where the node lines go. Apart from the finite elements so that a
//! configuration can be sized (its DOFs counted) without reaching the FE code.

/// What fixes the grid of a bridge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layout {
    pub span_m: f64,
    pub element_length_m: f64,
    pub intermediate_diaphragms: usize,
    pub deck_width_m: f64,
    pub element_width_m: f64,
    pub girders: usize,
    pub girder_spacing_m: f64,
}

/// Node lines of the structured deck grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    /// Index into `ys` of each girder line, girder 1 first.
    pub girder_iy: Vec<usize>,
    /// Index into `xs` of each diaphragm line (ends included).
    pub diaphragm_ix: Vec<usize>,
}

impl Mesh {
    pub fn nodes(&self) -> usize {
        self.xs.len() * self.ys.len()
    }
    pub fn node(&self, ix: usize, iy: usize) -> usize {
        ix * self.ys.len() + iy
    }
    pub fn mid_ix(&self) -> usize {
        (self.xs.len() - 1) / 2
    }
    /// The element containing (x, y) and the local coordinates in it; None off the deck.
    pub fn locate(&self, x: f64, y: f64) -> Option<(usize, usize, f64, f64)> {
        let find = |v: &[f64], t: f64| -> Option<usize> {
            if t < v[0] - 1e-9 || t > v[v.len() - 1] + 1e-9 {
                return None;
            }
            Some(v.partition_point(|&c| c <= t).clamp(1, v.len() - 1) - 1)
        };
        let (ix, iy) = (find(&self.xs, x)?, find(&self.ys, y)?);
        Some((ix, iy, x - self.xs[ix], y - self.ys[iy]))
    }
}

impl Layout {
    /// Girder centre lines across the deck, centred on y = 0, girder 1 at the most negative y.
    pub fn girder_y(&self) -> Vec<f64> {
        let n = self.girders as f64;
        (0..self.girders).map(|g| (g as f64 - (n - 1.0) / 2.0) * self.girder_spacing_m).collect()
    }

    /// Elements along x and across y, without building the grid.
    pub fn counts(&self) -> (f64, f64) {
        let step = lcm(2, self.intermediate_diaphragms.saturating_add(1)) as f64;
        let nx = ((self.span_m / self.element_length_m).ceil() / step).ceil().max(1.0) * step;
        let half = self.deck_width_m / 2.0;
        let mut lines = vec![-half];
        lines.extend(self.girder_y());
        lines.push(half);
        let ny = lines.windows(2).map(|w| ((w[1] - w[0]) / self.element_width_m).ceil().max(1.0)).sum();
        (nx, ny)
    }

    pub fn mesh(&self) -> Mesh {
        // Elements along x: a multiple of 2 (mid-span node) and of (diaphragms + 1).
        let step = lcm(2, self.intermediate_diaphragms + 1);
        let mut nx = (self.span_m / self.element_length_m).ceil() as usize;
        nx = nx.div_ceil(step).max(1) * step;
        let xs: Vec<f64> = (0..=nx).map(|i| self.span_m * i as f64 / nx as f64).collect();
        let mut diaphragm_ix = vec![0];
        for k in 1..=self.intermediate_diaphragms {
            diaphragm_ix.push(nx * k / (self.intermediate_diaphragms + 1));
        }
        diaphragm_ix.push(nx);
        // Lines across: deck edges, girder lines, subdivided to at most element_width_m.
        let half = self.deck_width_m / 2.0;
        let mut lines = vec![-half];
        lines.extend(self.girder_y());
        lines.push(half);
        let mut ys = vec![lines[0]];
        let mut girder_iy = Vec::new();
        for w in lines.windows(2) {
            let parts = ((w[1] - w[0]) / self.element_width_m).ceil().max(1.0) as usize;
            for p in 1..=parts {
                ys.push(w[0] + (w[1] - w[0]) * p as f64 / parts as f64);
            }
            if girder_iy.len() < self.girders {
                girder_iy.push(ys.len() - 1);
            }
        }
        Mesh { xs, ys, girder_iy, diaphragm_ix }
    }
}

fn lcm(a: usize, b: usize) -> usize {
    let gcd = |mut x: usize, mut y: usize| {
        while y != 0 {
            (x, y) = (y, x % y);
        }
        x
    };
    a / gcd(a, b) * b
}
