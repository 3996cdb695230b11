//! Linear systems whose matrix is periodic block tridiagonal: N square blocks of size b on the
//! diagonal, block j coupled only to blocks j − 1 and j + 1 (mod N). The Jacobian of the bladed
//! disc's harmonic balance over the full annulus is one (a sector's unknowns couple only to its
//! neighbours' through the disc and the dampers' contacts), mistuned or not, so it is solved in
//! O(N b³) instead of the O(N³ b³) of a dense LU.
//!
//! The method: the last block row and column are a border; the other N − 1 blocks are block
//! tridiagonal and eliminated by block Thomas (an LU with partial pivoting of each pivot
//! block), the border by its Schur complement. Block Thomas pivots only inside a block, so
//! where a pivot block is singular (or not finite) the factorisation falls back to a dense LU
//! of the whole matrix: the answer is then the same to rounding, only slower. N < 3 (where
//! the neighbours coincide) is always dense.
//!
//! [`Bordered`] adds the continuation's bordering row and column (`[A c; rᵀ d]`) by block
//! elimination with two solves of the factorised `A`.

use crate::analysis::continuation::Factored;
use nalgebra::{DMatrix, DVector, Dyn, linalg::LU};

/// A periodic block-tridiagonal matrix factorised (module docs).
#[derive(Debug, Clone)]
pub enum BlockCyclic {
    /// Dense LU of the whole (N < 3, or a pivot block was singular).
    Dense(LU<f64, Dyn, Dyn>),
    /// Block Thomas with the last block as the border.
    Blocks(Blocks),
}

/// The block factorisation of [`BlockCyclic`].
#[derive(Debug, Clone)]
pub struct Blocks {
    /// Block size b.
    b: usize,
    /// The pivot blocks' LUs, j = 0 … N − 2.
    pivots: Vec<LU<f64, Dyn, Dyn>>,
    /// The sub-diagonal blocks L_j (row j, column j − 1), j = 1 … N − 2.
    lower: Vec<DMatrix<f64>>,
    /// C_j = pivot_j⁻¹ U_j, j = 0 … N − 3.
    upper: Vec<DMatrix<f64>>,
    /// Y = T⁻¹ E: the inner blocks' solve of the border's column, (N − 1) b × b.
    y: DMatrix<f64>,
    /// The border's row: F_0 (row N − 1, column 0) and F_{N−2} (row N − 1, column N − 2).
    first: DMatrix<f64>,
    last: DMatrix<f64>,
    /// The Schur complement's LU.
    schur: LU<f64, Dyn, Dyn>,
}

impl BlockCyclic {
    /// Factorises `a` (square, of `blocks` blocks of equal size) read as periodic block
    /// tridiagonal: entries outside those blocks are ignored by the block method, so the
    /// caller's matrix must have none. `None` if `a` is singular.
    pub fn factor(a: &DMatrix<f64>, blocks: usize) -> Option<Self> {
        let n = a.nrows();
        if blocks < 3 || !n.is_multiple_of(blocks) || a.ncols() != n {
            return Self::dense(a);
        }
        match Blocks::factor(a, blocks) {
            Some(f) => Some(BlockCyclic::Blocks(f)),
            None => Self::dense(a),
        }
    }

    fn dense(a: &DMatrix<f64>) -> Option<Self> {
        let lu = a.clone().lu();
        lu.is_invertible().then_some(BlockCyclic::Dense(lu))
    }

    /// The solution of `A x = r`, `None` if it is not finite.
    pub fn solve(&self, r: &DVector<f64>) -> Option<DVector<f64>> {
        let x = match self {
            BlockCyclic::Dense(lu) => lu.solve(r)?,
            BlockCyclic::Blocks(f) => f.solve(r),
        };
        x.iter().all(|v| v.is_finite()).then_some(x)
    }
}

impl Blocks {
    fn factor(a: &DMatrix<f64>, blocks: usize) -> Option<Self> {
        let b = a.nrows() / blocks;
        let inner = blocks - 1;
        let block = |i: usize, j: usize| a.view((i * b, j * b), (b, b)).into_owned();
        let mut pivots = Vec::with_capacity(inner);
        let mut lower = Vec::with_capacity(inner);
        let mut upper: Vec<DMatrix<f64>> = Vec::with_capacity(inner);
        for j in 0..inner {
            let mut d = block(j, j);
            if j > 0 {
                let l = block(j, j - 1);
                d -= &l * &upper[j - 1];
                lower.push(l);
            }
            let lu = d.lu();
            if !lu.is_invertible() {
                return None;
            }
            if j + 1 < inner {
                upper.push(lu.solve(&block(j, j + 1))?);
            }
            pivots.push(lu);
        }
        // The border's column E: L_0 in row 0 and U_{N−2} in row N − 2.
        let mut e = DMatrix::zeros(inner * b, b);
        e.view_mut((0, 0), (b, b)).copy_from(&block(0, blocks - 1));
        let mut bottom = e.view_mut(((inner - 1) * b, 0), (b, b));
        bottom += block(inner - 1, blocks - 1);
        let mut f = Self {
            b,
            pivots,
            lower,
            upper,
            y: DMatrix::zeros(0, 0),
            first: block(blocks - 1, 0),
            last: block(blocks - 1, inner - 1),
            schur: DMatrix::<f64>::identity(1, 1).lu(),
        };
        let y = f.inner_solve(e);
        let s = block(blocks - 1, blocks - 1) - f.border_row(&y);
        let schur = s.lu();
        if !schur.is_invertible() || !y.iter().all(|v| v.is_finite()) {
            return None;
        }
        f.y = y;
        f.schur = schur;
        Some(f)
    }

    /// `F z`: the border row applied to inner columns `z` ((N − 1) b rows).
    fn border_row(&self, z: &DMatrix<f64>) -> DMatrix<f64> {
        let (b, inner) = (self.b, self.pivots.len());
        &self.first * z.rows(0, b) + &self.last * z.rows((inner - 1) * b, b)
    }

    /// `T⁻¹ r` for the inner block-tridiagonal matrix T, columns at once.
    fn inner_solve(&self, mut r: DMatrix<f64>) -> DMatrix<f64> {
        let (b, inner) = (self.b, self.pivots.len());
        for j in 0..inner {
            let mut rj = r.rows(j * b, b).into_owned();
            if j > 0 {
                rj -= &self.lower[j - 1] * r.rows((j - 1) * b, b);
            }
            self.pivots[j].solve_mut(&mut rj);
            r.rows_mut(j * b, b).copy_from(&rj);
        }
        for j in (0..inner - 1).rev() {
            let next = r.rows((j + 1) * b, b).into_owned();
            let mut rows = r.rows_mut(j * b, b);
            rows -= &self.upper[j] * next;
        }
        r
    }

    fn solve(&self, r: &DVector<f64>) -> DVector<f64> {
        let (b, inner) = (self.b, self.pivots.len());
        let rin = DMatrix::from_column_slice(inner * b, 1, &r.as_slice()[..inner * b]);
        let z = self.inner_solve(rin);
        let mut last = DMatrix::from_column_slice(b, 1, &r.as_slice()[inner * b..]);
        last -= self.border_row(&z);
        self.schur.solve_mut(&mut last);
        let xin = z - &self.y * &last;
        let mut x = DVector::zeros(r.len());
        x.rows_mut(0, inner * b).copy_from(&xin.column(0));
        x.rows_mut(inner * b, b).copy_from(&last.column(0));
        x
    }
}

/// `[A c; rᵀ d]` factorised by block elimination from `A`'s [`BlockCyclic`] factorisation:
/// with `v = A⁻¹ c` and `s = d − r·v`, `[A c; rᵀ d] [x; μ] = [g; h]` is
/// `μ = (h − r·A⁻¹g) / s`, `x = A⁻¹g − μ v`.
#[derive(Debug, Clone)]
pub struct Bordered {
    a: BlockCyclic,
    v: DVector<f64>,
    row: DVector<f64>,
    s: f64,
}

impl Bordered {
    /// `j` is `[A c]` (n × (n + 1)), `row` is `[r; d]` (n + 1); `A` of `blocks` blocks. `None`
    /// where `A` or the bordered matrix is singular.
    pub fn factor(j: &DMatrix<f64>, row: &DVector<f64>, blocks: usize) -> Option<Self> {
        let n = j.nrows();
        let a = BlockCyclic::factor(&j.columns(0, n).into_owned(), blocks)?;
        let v = a.solve(&j.column(n).into_owned())?;
        let r = row.rows(0, n).into_owned();
        let s = row[n] - r.dot(&v);
        (s != 0.0 && s.is_finite()).then_some(Self { a, v, row: r, s })
    }
}

impl Factored for Bordered {
    fn solve(&self, rhs: &DVector<f64>) -> Option<DVector<f64>> {
        let n = self.v.len();
        let w = self.a.solve(&rhs.rows(0, n).into_owned())?;
        let mu = (rhs[n] - self.row.dot(&w)) / self.s;
        Some((w - &self.v * mu).push(mu))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A periodic block-tridiagonal matrix of `blocks` blocks of size `b`, nonsymmetric, its
    /// entries from a fixed sequence.
    fn matrix(blocks: usize, b: usize) -> DMatrix<f64> {
        let n = blocks * b;
        let mut a = DMatrix::zeros(n, n);
        let mut seed = 0.5_f64;
        let mut next = || {
            seed = (seed * 3.7 + 0.13).fract();
            seed - 0.5
        };
        for j in 0..blocks {
            for (k, scale) in [
                (j, 4.0),
                ((j + 1) % blocks, 1.0),
                ((j + blocks - 1) % blocks, 1.0),
            ] {
                for r in 0..b {
                    for c in 0..b {
                        a[(j * b + r, k * b + c)] += scale * next();
                    }
                }
            }
            for r in 0..b {
                a[(j * b + r, j * b + r)] += 3.0;
            }
        }
        a
    }

    /// The block solve is the dense LU's, to rounding, for N from 2 (dense) up, and the
    /// bordered one is the dense bordered LU's.
    #[test]
    fn block_solves_are_the_dense_solves() {
        for (blocks, b) in [(2, 3), (3, 2), (4, 5), (24, 6)] {
            let a = matrix(blocks, b);
            let n = a.nrows();
            let r = DVector::from_fn(n, |i, _| (i as f64 * 0.37).sin());
            let dense = a.clone().lu().solve(&r).unwrap();
            let f = BlockCyclic::factor(&a, blocks).unwrap();
            assert_eq!(matches!(f, BlockCyclic::Blocks(_)), blocks >= 3);
            let x = f.solve(&r).unwrap();
            let err = (&x - &dense).amax() / dense.amax();
            assert!(err < 1e-12, "N = {blocks}, b = {b}: {err:.1e}");
            let mut j = DMatrix::zeros(n, n + 1);
            j.columns_mut(0, n).copy_from(&a);
            j.column_mut(n)
                .copy_from(&DVector::from_fn(n, |i, _| (i as f64).cos()));
            let row = DVector::from_fn(n + 1, |i, _| 0.1 * (i as f64 * 1.3).sin() + 0.5);
            let mut full = DMatrix::zeros(n + 1, n + 1);
            full.rows_mut(0, n).copy_from(&j);
            full.row_mut(n).copy_from(&row.transpose());
            let g = DVector::from_fn(n + 1, |i, _| 1.0 + i as f64 % 3.0);
            let dense = full.lu().solve(&g).unwrap();
            let x = Bordered::factor(&j, &row, blocks)
                .unwrap()
                .solve(&g)
                .unwrap();
            let err = (&x - &dense).amax() / dense.amax();
            assert!(err < 1e-11, "bordered N = {blocks}: {err:.1e}");
        }
    }

    /// A singular pivot block (a zero first block, the whole still regular) falls back to the
    /// dense LU, and a singular matrix is refused.
    #[test]
    fn singular_pivots_fall_back_and_singular_matrices_are_refused() {
        let mut a = matrix(4, 2);
        a.view_mut((0, 0), (2, 2)).fill(0.0);
        let r = DVector::from_element(8, 1.0);
        let f = BlockCyclic::factor(&a, 4).unwrap();
        assert!(matches!(f, BlockCyclic::Dense(_)));
        let x = f.solve(&r).unwrap();
        assert!((&a * &x - &r).amax() < 1e-12);
        let mut s = matrix(4, 2);
        s.row_mut(3).fill(0.0);
        assert!(BlockCyclic::factor(&s, 4).is_none());
    }
}
