//! A symmetric sparse matrix assembled from element contributions, and its Cholesky factor
//! (faer, AMD ordering).

use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use faer::Side;

/// Full (both triangles) CSR storage; duplicates summed at `finish`.
#[derive(Debug, Clone)]
pub struct SymMatrix {
    pub n: usize,
    row_ptr: Vec<usize>,
    col: Vec<usize>,
    val: Vec<f64>,
}

/// Collects (row, col, value) contributions.
#[derive(Debug, Default)]
pub struct Assembler {
    n: usize,
    entries: Vec<(usize, usize, f64)>,
}

impl Assembler {
    pub fn new(n: usize) -> Self {
        Self { n, entries: Vec::new() }
    }

    /// Adds an element matrix `k` (dense, row-major in `dofs` order).
    pub fn add(&mut self, dofs: &[usize], k: impl Fn(usize, usize) -> f64) {
        for (i, &r) in dofs.iter().enumerate() {
            for (j, &c) in dofs.iter().enumerate() {
                let v = k(i, j);
                if v != 0.0 {
                    self.entries.push((r, c, v));
                }
            }
        }
    }

    pub fn add_one(&mut self, r: usize, c: usize, v: f64) {
        self.entries.push((r, c, v));
    }

    /// Sorts and sums duplicates in a fixed order, so the result is deterministic.
    pub fn finish(mut self) -> SymMatrix {
        self.entries.sort_by_key(|e| (e.0, e.1));
        let mut row_ptr = vec![0usize; self.n + 1];
        let (mut col, mut val): (Vec<usize>, Vec<f64>) = (Vec::new(), Vec::new());
        let mut last: Option<(usize, usize)> = None;
        for (r, c, v) in self.entries {
            if last == Some((r, c)) {
                *val.last_mut().expect("an entry precedes") += v;
            } else {
                col.push(c);
                val.push(v);
                row_ptr[r + 1] += 1;
                last = Some((r, c));
            }
        }
        for i in 0..self.n {
            row_ptr[i + 1] += row_ptr[i];
        }
        SymMatrix { n: self.n, row_ptr, col, val }
    }
}

impl SymMatrix {
    /// y = A x.
    pub fn mul(&self, x: &[f64], y: &mut [f64]) {
        for r in 0..self.n {
            let mut s = 0.0;
            for k in self.row_ptr[r]..self.row_ptr[r + 1] {
                s += self.val[k] * x[self.col[k]];
            }
            y[r] = s;
        }
    }

    pub fn apply(&self, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; self.n];
        self.mul(x, &mut y);
        y
    }

    /// self + s * other.
    pub fn plus_scaled(&self, other: &SymMatrix, s: f64) -> SymMatrix {
        let mut a = self.to_assembler();
        for r in 0..other.n {
            for k in other.row_ptr[r]..other.row_ptr[r + 1] {
                a.entries.push((r, other.col[k], s * other.val[k]));
            }
        }
        a.finish()
    }

    /// Back to triplets, to add more contributions.
    pub fn to_assembler(&self) -> Assembler {
        let mut a = Assembler::new(self.n);
        for r in 0..self.n {
            for k in self.row_ptr[r]..self.row_ptr[r + 1] {
                a.entries.push((r, self.col[k], self.val[k]));
            }
        }
        a
    }

    pub fn get(&self, r: usize, c: usize) -> f64 {
        (self.row_ptr[r]..self.row_ptr[r + 1]).find(|&k| self.col[k] == c).map_or(0.0, |k| self.val[k])
    }

    pub fn diag_max(&self) -> f64 {
        (0..self.n).map(|i| self.get(i, i).abs()).fold(0.0, f64::max)
    }

    #[cfg(test)]
    /// Largest |A - A^T| entry relative to the largest entry.
    pub fn asymmetry(&self) -> f64 {
        let mut worst: f64 = 0.0;
        let big = self.val.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for r in 0..self.n {
            for k in self.row_ptr[r]..self.row_ptr[r + 1] {
                worst = worst.max((self.val[k] - self.get(self.col[k], r)).abs());
            }
        }
        worst / big
    }

    /// Scales every entry (stiffness calibration).
    pub fn scale(&mut self, s: f64) {
        self.val.iter_mut().for_each(|v| *v *= s);
    }

    /// Cholesky factor; `None` if the matrix is not positive definite.
    pub fn cholesky(&self) -> Option<Cholesky> {
        let mut t = Vec::new();
        for r in 0..self.n {
            for k in self.row_ptr[r]..self.row_ptr[r + 1] {
                if self.col[k] <= r {
                    t.push(Triplet::new(r, self.col[k], self.val[k]));
                }
            }
        }
        let a = SparseColMat::<usize, f64>::try_new_from_triplets(self.n, self.n, &t).ok()?;
        let llt = a.sp_cholesky(Side::Lower).ok()?;
        Some(Cholesky { n: self.n, llt })
    }
}

pub struct Cholesky {
    n: usize,
    llt: faer::sparse::linalg::solvers::Llt<usize, f64>,
}

impl Cholesky {
    /// Solves A x = b in place.
    pub fn solve(&self, b: &mut [f64]) {
        let m = faer::MatMut::from_column_major_slice_mut(b, self.n, 1);
        self.llt.solve_in_place(m);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn assembly_sums_duplicates_and_cholesky_solves() {
        let mut a = Assembler::new(3);
        a.add(&[0, 1], |i, j| if i == j { 2.0 } else { -1.0 });
        a.add(&[1, 2], |i, j| if i == j { 2.0 } else { -1.0 });
        a.add_one(0, 0, 1.0);
        let m = a.finish();
        assert_eq!(m.get(1, 1), 4.0);
        assert_eq!(m.asymmetry(), 0.0);
        let mut x = vec![1.0, 2.0, 3.0];
        let b = m.apply(&x);
        m.cholesky().unwrap().solve(&mut x);
        let back = m.apply(&x);
        let mut y = b.clone();
        m.cholesky().unwrap().solve(&mut y);
        assert!((y[0] - 1.0).abs() < 1e-12 && (y[2] - 3.0).abs() < 1e-12, "{y:?}");
        let _ = back;
    }
}
