//! Sparse matrices stored as blocks of [`CHUNK`] rows in CSR form, the storage helpers
//! that let a matrix or work vector be refilled every step without reallocating, and the
//! deterministic dot product.
//!
//! All reductions are computed over fixed chunks of [`CHUNK`] rows whose partial sums are
//! added in chunk order, so results are bit-identical for any number of rayon threads.

use super::operator::Operator;
use rayon::prelude::*;

/// Rows per chunk in parallel loops and reductions (fixed: determinism does not depend on
/// the thread count).
pub const CHUNK: usize = 2048;

/// One block of [`CHUNK`] consecutive rows in CSR form (local row offsets).
#[derive(Clone, Debug, Default)]
pub struct CsrBlock {
    /// Row offsets into `col`/`val`, length rows + 1.
    pub row_ptr: Vec<u32>,
    /// Column indices (global).
    pub col: Vec<u32>,
    /// Values.
    pub val: Vec<f64>,
}

/// Sparse matrix stored as blocks of [`CHUNK`] rows, each in CSR form. Assembly fills the
/// blocks in parallel and never concatenates them (no transient second copy), and the
/// parallel loops of the solver run block by block.
#[derive(Clone, Debug, Default)]
pub struct CsrMatrix {
    n: usize,
    /// Row blocks; block b holds rows b·CHUNK .. min((b+1)·CHUNK, n).
    pub blocks: Vec<CsrBlock>,
}

impl CsrMatrix {
    /// Number of rows.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Number of stored entries.
    pub fn nnz(&self) -> usize {
        self.blocks.iter().map(|b| b.val.len()).sum()
    }

    /// Assemble an `n`-row matrix in parallel: `row(i, &mut entries)` pushes the
    /// (column, value) pairs of row i. The result does not depend on the thread count.
    pub fn from_rows(n: usize, row: impl Fn(usize, &mut Vec<(u32, f64)>) + Sync) -> Self {
        let mut m = Self::default();
        m.assemble(n, row);
        m
    }

    /// Like [`CsrMatrix::from_rows`], reusing this matrix's storage: a solver that
    /// assembles a matrix of about the same size every step keeps one and refills it, so
    /// the step allocates (and page-faults) nothing once the sizes have settled. Storage
    /// grows by 1/8 when a block outgrows it, and is never shrunk.
    pub fn assemble(&mut self, n: usize, row: impl Fn(usize, &mut Vec<(u32, f64)>) + Sync) {
        self.assemble_grouped(n, 1, |i, bufs| row(i, &mut bufs[0]));
    }

    /// Like [`assemble`](Self::assemble) for a matrix whose rows come in groups of
    /// `group` consecutive rows per node (row group·node + k, k < group):
    /// `rows(node, bufs)` pushes the entries of the node's `group` rows at once into
    /// `bufs[k]`, so work shared by a node's rows (its pair loop) is done once. A node
    /// whose rows straddle two blocks is visited by both; each keeps its own rows, so
    /// the matrix is the same as row-by-row assembly and does not depend on the thread
    /// count.
    pub fn assemble_grouped(
        &mut self,
        n: usize,
        group: usize,
        rows: impl Fn(usize, &mut [Vec<(u32, f64)>]) + Sync,
    ) {
        assert!(
            group > 0 && n.is_multiple_of(group),
            "rows not a multiple of the group"
        );
        self.n = n;
        refill_blocks(&mut self.blocks, n, CHUNK, |lo, hi, b| {
            b.row_ptr.clear();
            b.col.clear();
            b.val.clear();
            b.row_ptr.reserve_exact(hi - lo + 1);
            b.row_ptr.push(0);
            let mut bufs = vec![Vec::new(); group];
            for node in lo / group..hi.div_ceil(group) {
                bufs.iter_mut().for_each(Vec::clear);
                rows(node, &mut bufs);
                for (k, buf) in bufs.iter().enumerate() {
                    let r = group * node + k;
                    if r < lo || r >= hi {
                        continue;
                    }
                    grow_by_eighth(&mut b.col, buf.len());
                    grow_by_eighth(&mut b.val, buf.len());
                    for &(cidx, v) in buf {
                        b.col.push(cidx);
                        b.val.push(v);
                    }
                    b.row_ptr.push(b.col.len() as u32);
                }
            }
        });
    }

    /// Diagonal entries (0 where absent).
    pub fn diagonal(&self) -> Vec<f64> {
        let mut d = Vec::new();
        self.diagonal_into(&mut d);
        d
    }

    /// Diagonal entries into `d` (resized to n; 0 where absent).
    pub fn diagonal_into(&self, d: &mut Vec<f64>) {
        d.clear();
        reserve_total(d, self.n);
        d.resize(self.n, 0.0);
        for (c, b) in self.blocks.iter().enumerate() {
            let base = c * CHUNK;
            for o in 0..b.row_ptr.len() - 1 {
                let (s, e) = (b.row_ptr[o] as usize, b.row_ptr[o + 1] as usize);
                if let Some(k) = (s..e).find(|&k| b.col[k] as usize == base + o) {
                    d[base + o] = b.val[k];
                }
            }
        }
    }

    /// Column indices and values of row i.
    pub fn row(&self, i: usize) -> (&[u32], &[f64]) {
        let b = &self.blocks[i / CHUNK];
        let o = i % CHUNK;
        let (s, e) = (b.row_ptr[o] as usize, b.row_ptr[o + 1] as usize);
        (&b.col[s..e], &b.val[s..e])
    }

    /// y = A x.
    pub fn spmv(&self, x: &[f64], y: &mut [f64]) {
        y.par_chunks_mut(CHUNK)
            .zip(self.blocks.par_iter())
            .for_each(|(yc, b)| {
                for (o, yi) in yc.iter_mut().enumerate() {
                    *yi = b.row_dot(o, x);
                }
            });
    }
}

impl Operator for CsrMatrix {
    fn n(&self) -> usize {
        self.n
    }

    #[inline]
    fn chunk_product(&self, c: usize, x: &[f64], mut f: impl FnMut(usize, f64)) {
        let b = &self.blocks[c];
        for o in 0..b.row_ptr.len() - 1 {
            f(o, b.row_dot(o, x));
        }
    }

    fn row_entries(&self, i: usize, mut f: impl FnMut(u32, f64)) {
        let (cols, vals) = self.row(i);
        for (&c, &v) in cols.iter().zip(vals) {
            f(c, v);
        }
    }

    fn diagonal_into(&self, d: &mut Vec<f64>) {
        CsrMatrix::diagonal_into(self, d);
    }
}

impl CsrBlock {
    /// Σ_k A[row o][k] x[k] of local row `o`, summed in four interleaved partial sums
    /// (entries k ≡ 0, 1, 2, 3 mod 4, added as (s0 + s1) + (s2 + s3), then the
    /// remainder): four independent chains of additions instead of one, which is what
    /// bounds a row of ~40 entries. A fixed order, so still thread-count independent.
    #[inline]
    pub(crate) fn row_dot(&self, o: usize, x: &[f64]) -> f64 {
        let (s, e) = (self.row_ptr[o] as usize, self.row_ptr[o + 1] as usize);
        let (cols, vals) = (&self.col[s..e], &self.val[s..e]);
        let mut acc = [0.0; 4];
        let (c4, v4) = (cols.chunks_exact(4), vals.chunks_exact(4));
        let (cr, vr) = (c4.remainder(), v4.remainder());
        for (c, v) in c4.zip(v4) {
            for l in 0..4 {
                acc[l] += v[l] * x[c[l] as usize];
            }
        }
        let mut sum = (acc[0] + acc[1]) + (acc[2] + acc[3]);
        for (&c, &v) in cr.iter().zip(vr) {
            sum += v * x[c as usize];
        }
        sum
    }

    /// [`row_dot`](Self::row_dot) of row `o` with K vectors at once: the row's entries
    /// are read once, and each vector's sum is formed in exactly the order of
    /// `row_dot`, so each result equals it bit for bit.
    #[inline]
    pub(crate) fn row_dots<const K: usize>(&self, o: usize, x: [&[f64]; K]) -> [f64; K] {
        let (s, e) = (self.row_ptr[o] as usize, self.row_ptr[o + 1] as usize);
        let (cols, vals) = (&self.col[s..e], &self.val[s..e]);
        let mut acc = [[0.0; 4]; K];
        let (c4, v4) = (cols.chunks_exact(4), vals.chunks_exact(4));
        let (cr, vr) = (c4.remainder(), v4.remainder());
        for (c, v) in c4.zip(v4) {
            for l in 0..4 {
                let (cl, vl) = (c[l] as usize, v[l]);
                for k in 0..K {
                    acc[k][l] += vl * x[k][cl];
                }
            }
        }
        let mut sum: [f64; K] =
            std::array::from_fn(|k| (acc[k][0] + acc[k][1]) + (acc[k][2] + acc[k][3]));
        for (&c, &v) in cr.iter().zip(vr) {
            for k in 0..K {
                sum[k] += v * x[k][c as usize];
            }
        }
        sum
    }
}

/// Resize `blocks` to one per `chunk` of `n` items (keeping the existing blocks'
/// storage) and refill them in parallel: `fill(lo, hi, block)` for items lo..hi.
pub(crate) fn refill_blocks<B: Default + Send>(
    blocks: &mut Vec<B>,
    n: usize,
    chunk: usize,
    fill: impl Fn(usize, usize, &mut B) + Sync,
) {
    let nb = n.div_ceil(chunk);
    blocks.truncate(nb);
    blocks.resize_with(nb, B::default);
    blocks.par_iter_mut().enumerate().for_each(|(c, b)| {
        let lo = c * chunk;
        fill(lo, (lo + chunk).min(n), b)
    });
}

/// Make room for `extra` more elements; when the vector must grow, it grows by at least
/// an eighth of its capacity instead of doubling (storage reused over steps stays within
/// about 12 % of the largest size needed).
pub(crate) fn grow_by_eighth<T>(v: &mut Vec<T>, extra: usize) {
    if v.len() + extra > v.capacity() {
        v.reserve_exact(extra.max(v.capacity() / 8).max(64));
    }
}

/// Make room for `n` elements in total; when the vector must grow, it grows to n plus an
/// eighth instead of doubling (work vectors refilled every step stay within about 12 %
/// of the largest size needed).
pub(crate) fn reserve_total<T>(v: &mut Vec<T>, n: usize) {
    if n > v.capacity() {
        v.reserve_exact(n + n / 8 - v.len());
    }
}

/// Deterministic parallel dot product.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    let partial: Vec<f64> = a
        .par_chunks(CHUNK)
        .zip(b.par_chunks(CHUNK))
        .map(|(x, y)| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>())
        .collect();
    partial.iter().sum()
}

#[cfg(test)]
mod tests {
    use super::{CsrMatrix, CHUNK};

    /// Entries of row r of a 3-row-per-node test matrix: its own node's rows and the
    /// next node's, with values that encode (row, column).
    fn entries(r: usize, nodes: usize) -> Vec<(u32, f64)> {
        let node = r / 3;
        [node, (node + 1) % nodes]
            .iter()
            .flat_map(|&n| (0..3).map(move |m| 3 * n + m))
            .map(|c| (c as u32, (r * 10_000 + c) as f64))
            .collect()
    }

    #[test]
    fn grouped_assembly_equals_row_by_row_across_block_boundaries() {
        // 3 does not divide CHUNK, so nodes straddle the block boundaries.
        let nodes = CHUNK; // 3·CHUNK rows: three blocks, two straddled nodes.
        let n = 3 * nodes;
        let by_row = CsrMatrix::from_rows(n, |r, e| e.extend(entries(r, nodes)));
        let mut grouped = CsrMatrix::default();
        grouped.assemble_grouped(n, 3, |node, bufs| {
            for (k, b) in bufs.iter_mut().enumerate() {
                b.extend(entries(3 * node + k, nodes));
            }
        });
        assert_eq!(grouped.n(), n);
        assert_eq!(grouped.nnz(), 6 * n);
        for r in [0, 1, CHUNK - 1, CHUNK, CHUNK + 1, 2 * CHUNK, n - 1] {
            assert_eq!(grouped.row(r), by_row.row(r), "row {r}");
        }
        for (a, b) in grouped.blocks.iter().zip(&by_row.blocks) {
            assert_eq!((&a.row_ptr, &a.col, &a.val), (&b.row_ptr, &b.col, &b.val));
        }
    }
}
