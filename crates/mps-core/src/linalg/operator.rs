//! What the CG loop and the preconditioners need of a matrix: its product, chunk by
//! chunk, and its entries row by row. Two storages implement it: the scalar
//! [`CsrMatrix`](super::CsrMatrix) (the PPE, the component-wise viscous Laplacian) and
//! the [`PairMatrix`](super::PairMatrix) of rank-one pair blocks (the viscous stress
//! operator), which never stores its D × D off-diagonal blocks.

use super::csr::CHUNK;
use rayon::prelude::*;

/// A square matrix as the solver sees it.
pub trait Operator: Sync {
    /// Number of rows.
    fn n(&self) -> usize;

    /// Number of row chunks: `n().div_ceil(CHUNK)`.
    fn chunks(&self) -> usize {
        self.n().div_ceil(CHUNK)
    }

    /// `f(o, (A x)_{c·CHUNK + o})` for every row of chunk `c`, in row order. Each row's
    /// value is formed in a fixed order, so results do not depend on the thread count.
    fn chunk_product(&self, c: usize, x: &[f64], f: impl FnMut(usize, f64));

    /// Called once with `x` before the chunk products of A x (an operator whose rows
    /// need a whole-vector pass first forms it here); nothing by default.
    fn prepare(&self, _x: &[f64]) {}

    /// `f(column, value)` for every stored entry of row `i`, the diagonal entry
    /// included (the preconditioners' set-up).
    fn row_entries(&self, i: usize, f: impl FnMut(u32, f64));

    /// The diagonal entries into `d` (resized to n; 0 where absent).
    fn diagonal_into(&self, d: &mut Vec<f64>);

    /// Rows per node of the matrix's block structure (1 for a scalar matrix); row
    /// `block·node + k` is component k of a node.
    fn block(&self) -> usize {
        1
    }

    /// `f(column node, block)` for the stored blocks of node `i`'s rows, each a
    /// row-major [`block`](Self::block)² slice (a column node may come more than once).
    /// The default, for a scalar matrix, visits row i's entries as 1 × 1 blocks.
    fn node_blocks(&self, i: usize, mut f: impl FnMut(u32, &[f64])) {
        self.row_entries(i, |c, v| f(c, &[v]));
    }
}

/// y = A x, chunk by chunk in parallel.
pub fn product<A: Operator>(a: &A, x: &[f64], y: &mut [f64]) {
    assert_eq!(y.len(), a.n());
    a.prepare(x);
    y.par_chunks_mut(CHUNK)
        .enumerate()
        .for_each(|(c, yc)| a.chunk_product(c, x, |o, v| yc[o] = v));
}
