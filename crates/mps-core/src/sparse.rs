//! Sparse symmetric matrices (blocked CSR) and a preconditioned conjugate-gradient solver
//! (Jacobi or block symmetric Gauss–Seidel, optionally with the two-level coarse
//! correction of [`crate::coarse`]).
//!
//! All reductions (dot products) are computed over fixed chunks of [`CHUNK`] rows whose
//! partial sums are added in chunk order, so results are bit-identical for any number of
//! rayon threads.

use crate::coarse::{Aggregates, CoarseSpace};
use rayon::prelude::*;
use thiserror::Error;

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
        self.n = n;
        refill_blocks(&mut self.blocks, n, CHUNK, |lo, hi, b| {
            b.row_ptr.clear();
            b.col.clear();
            b.val.clear();
            b.row_ptr.reserve_exact(hi - lo + 1);
            b.row_ptr.push(0);
            let mut buf = Vec::new();
            for i in lo..hi {
                buf.clear();
                row(i, &mut buf);
                grow_by_eighth(&mut b.col, buf.len());
                grow_by_eighth(&mut b.val, buf.len());
                for &(cidx, v) in &buf {
                    b.col.push(cidx);
                    b.val.push(v);
                }
                b.row_ptr.push(b.col.len() as u32);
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

impl CsrBlock {
    #[inline]
    fn row_dot(&self, o: usize, x: &[f64]) -> f64 {
        let (s, e) = (self.row_ptr[o] as usize, self.row_ptr[o + 1] as usize);
        let mut acc = 0.0;
        for k in s..e {
            acc += self.val[k] * x[self.col[k] as usize];
        }
        acc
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

/// Preconditioner of the CG solve.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Preconditioner {
    /// Diagonal (Jacobi).
    #[default]
    Jacobi,
    /// Symmetric Gauss–Seidel on each block of [`CHUNK`] rows (block-Jacobi of SGS):
    /// M = (D + L) D⁻¹ (D + U) restricted to the diagonal blocks. SPD for SPD A; the
    /// blocks are fixed, so the result does not depend on the thread count. Particles are
    /// reordered by cell, so a block is a compact patch of the fluid.
    BlockSgs,
}

/// Conjugate-gradient parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CgParams {
    /// Stop when ‖b − A x‖₂ ≤ rel_tol · ‖b‖₂ (default 1e-6).
    pub rel_tol: f64,
    /// Iteration cap (default 10 000).
    pub max_iter: usize,
    /// Preconditioner (default Jacobi).
    pub precond: Preconditioner,
}

impl Default for CgParams {
    fn default() -> Self {
        Self {
            rel_tol: 1e-6,
            max_iter: 10_000,
            precond: Preconditioner::default(),
        }
    }
}

/// z = M⁻¹ r on one block (rows base..base+len) for the chosen preconditioner.
fn precondition_block(
    kind: Preconditioner,
    blk: &CsrBlock,
    base: usize,
    diag: &[f64],
    r: &[f64],
    z: &mut [f64],
) {
    let len = r.len();
    match kind {
        Preconditioner::Jacobi => {
            for o in 0..len {
                z[o] = r[o] / diag[o];
            }
        }
        Preconditioner::BlockSgs => {
            // Forward sweep (D + L) y = r.
            for o in 0..len {
                let (s0, e0) = (blk.row_ptr[o] as usize, blk.row_ptr[o + 1] as usize);
                let mut acc = r[o];
                for k in s0..e0 {
                    let j = blk.col[k] as usize;
                    if j >= base && j < base + o {
                        acc -= blk.val[k] * z[j - base];
                    }
                }
                z[o] = acc / diag[o];
            }
            // Backward sweep (D + U) z = D y.
            for o in (0..len).rev() {
                let (s0, e0) = (blk.row_ptr[o] as usize, blk.row_ptr[o + 1] as usize);
                let mut acc = z[o] * diag[o];
                for k in s0..e0 {
                    let j = blk.col[k] as usize;
                    if j > base + o && j < base + len {
                        acc -= blk.val[k] * z[j - base];
                    }
                }
                z[o] = acc / diag[o];
            }
        }
    }
}

/// What a solve did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CgInfo {
    /// Iterations performed.
    pub iterations: usize,
    /// Final relative residual ‖r‖/‖b‖ (recursively updated residual).
    pub residual: f64,
}

/// Why a solve failed.
#[derive(Clone, Copy, Debug, Error, PartialEq)]
pub enum SolverError {
    /// The tolerance was not reached within the iteration cap.
    #[error("CG did not converge: relative residual {residual:.3e} after {iterations} iterations")]
    NotConverged {
        /// Iterations performed.
        iterations: usize,
        /// Relative residual reached.
        residual: f64,
    },
    /// NaN/∞ appeared, or the matrix is not positive definite.
    #[error("CG breakdown after {iterations} iterations (matrix not SPD or non-finite values)")]
    Breakdown {
        /// Iterations performed.
        iterations: usize,
    },
}

/// Work vectors of [`pcg_in`], kept by a caller that solves every step so the solve
/// allocates nothing once the sizes have settled.
#[derive(Clone, Debug, Default)]
pub struct CgWorkspace {
    diag: Vec<f64>,
    r: Vec<f64>,
    z: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
    coarse: CoarseSpace,
    coarse_ok: bool,
}

/// A matrix and CG vectors that a time loop keeps from one solve to the next: the
/// viscous step and the PPE of a step run one after the other and share one, so a step
/// allocates (and page-faults) nothing for them once the sizes have settled, and holds
/// one matrix at a time. Results do not depend on it.
#[derive(Clone, Debug, Default)]
pub struct SolveWorkspace {
    /// Matrix storage, refilled by [`CsrMatrix::assemble`].
    pub matrix: CsrMatrix,
    /// CG work vectors.
    pub cg: CgWorkspace,
    /// Aggregates of a two-level solve ([`pcg_two_level`]).
    pub aggregates: Aggregates,
}

/// Solve A x = b for SPD `a` with preconditioned CG, starting from `x` (warm start).
pub fn pcg(
    a: &CsrMatrix,
    b: &[f64],
    x: &mut [f64],
    params: &CgParams,
) -> Result<CgInfo, SolverError> {
    pcg_in(a, b, x, params, &mut CgWorkspace::default())
}

/// [`pcg`] with caller-owned work vectors (same arithmetic, same result).
pub fn pcg_in(
    a: &CsrMatrix,
    b: &[f64],
    x: &mut [f64],
    params: &CgParams,
    ws: &mut CgWorkspace,
) -> Result<CgInfo, SolverError> {
    pcg_impl(a, b, x, params, ws, None)
}

/// Where the coarse space of a two-level solve ([`pcg_two_level`]) comes from.
#[derive(Clone, Copy, Debug)]
pub enum Coarse<'a> {
    /// Build it for this matrix from these aggregates.
    Build(&'a Aggregates),
    /// Reuse the one the previous two-level call with this workspace built: the caller
    /// guarantees the matrix is the same (e.g. the velocity components of one viscous
    /// step).
    Reuse,
}

/// [`pcg_in`] with the two-level (balancing) preconditioner of [`crate::coarse`]: the
/// one-level preconditioner of `params` plus a coarse correction over aggregates of the
/// rows. Falls back to the one-level preconditioner if the coarse matrix is not
/// positive definite.
pub fn pcg_two_level(
    a: &CsrMatrix,
    b: &[f64],
    x: &mut [f64],
    params: &CgParams,
    ws: &mut CgWorkspace,
    coarse: Coarse,
) -> Result<CgInfo, SolverError> {
    pcg_impl(a, b, x, params, ws, Some(coarse))
}

/// z = M⁻¹ r for the one-level preconditioner, block by block.
fn precondition_all(kind: Preconditioner, a: &CsrMatrix, diag: &[f64], r: &[f64], z: &mut [f64]) {
    z.par_chunks_mut(CHUNK)
        .zip(r.par_chunks(CHUNK))
        .zip(a.blocks.par_iter())
        .enumerate()
        .for_each(|(c, ((zc, rc), blk))| {
            let base = c * CHUNK;
            let d = &diag[base..base + zc.len()];
            precondition_block(kind, blk, base, d, rc, zc);
        });
}

fn pcg_impl(
    a: &CsrMatrix,
    b: &[f64],
    x: &mut [f64],
    params: &CgParams,
    ws: &mut CgWorkspace,
    two_level: Option<Coarse>,
) -> Result<CgInfo, SolverError> {
    let n = a.n();
    assert_eq!(b.len(), n);
    assert_eq!(x.len(), n);
    let CgWorkspace {
        diag,
        r,
        z,
        p,
        q,
        coarse,
        coarse_ok,
    } = ws;
    let two_level = match two_level {
        None => false,
        Some(Coarse::Build(agg)) => {
            *coarse_ok = agg.count > 0 && coarse.build(a, agg);
            *coarse_ok
        }
        Some(Coarse::Reuse) => {
            assert_eq!(coarse.rows(), n, "coarse space built for another matrix");
            *coarse_ok
        }
    };
    let bnorm = dot(b, b).sqrt();
    if !bnorm.is_finite() {
        return Err(SolverError::Breakdown { iterations: 0 });
    }
    if bnorm == 0.0 {
        x.iter_mut().for_each(|v| *v = 0.0);
        return Ok(CgInfo::default());
    }
    a.diagonal_into(diag);
    for d in diag.iter_mut() {
        if d.is_nan() || *d <= 0.0 {
            *d = 1.0;
        }
    }
    let diag = &diag[..];
    for v in [&mut *r, &mut *z, &mut *q] {
        v.clear();
        reserve_total(v, n);
        v.resize(n, 0.0);
    }
    a.spmv(x, r);
    r.par_iter_mut()
        .zip(b.par_iter())
        .for_each(|(ri, bi)| *ri = bi - *ri);
    let smooth = |r: &[f64], z: &mut [f64]| precondition_all(params.precond, a, diag, r, z);
    if two_level {
        coarse.apply(r, z, smooth);
    } else {
        smooth(r, z);
    }
    p.clear();
    reserve_total(p, n);
    p.resize(n, 0.0);
    // β = 0 in the first iteration makes p = z, q = A z.
    let mut beta = 0.0;
    let mut rz = dot(r, z);
    let mut rnorm = dot(r, r).sqrt();
    let target = params.rel_tol * bnorm;
    let mut it = 0;
    while rnorm > target {
        if it >= params.max_iter {
            return Err(SolverError::NotConverged {
                iterations: it,
                residual: rnorm / bnorm,
            });
        }
        // p = z + βp, q = A p = A z + βq (the recurrence saves the separate pass over p
        // after each reduction: two parallel passes per iteration instead of three, each
        // a wake-up of the thread pool), and p·q, in one pass.
        let pq_parts: Vec<f64> = q
            .par_chunks_mut(CHUNK)
            .zip(p.par_chunks_mut(CHUNK))
            .zip(a.blocks.par_iter())
            .enumerate()
            .map(|(c, ((qc, pc), blk))| {
                let base = c * CHUNK;
                let mut acc = 0.0;
                for o in 0..qc.len() {
                    qc[o] = blk.row_dot(o, z) + beta * qc[o];
                    pc[o] = z[base + o] + beta * pc[o];
                    acc += qc[o] * pc[o];
                }
                acc
            })
            .collect();
        let pq: f64 = pq_parts.iter().sum();
        if pq.is_nan() || pq <= 0.0 || !pq.is_finite() {
            return Err(SolverError::Breakdown { iterations: it });
        }
        let alpha = rz / pq;
        let (rz_new, rr) = if two_level {
            // x += αp, r −= αq and ‖r‖² in one pass, then the two-level z = M⁻¹ r.
            let parts: Vec<f64> = x
                .par_chunks_mut(CHUNK)
                .zip(r.par_chunks_mut(CHUNK))
                .enumerate()
                .map(|(c, (xc, rc))| {
                    let base = c * CHUNK;
                    let mut s_rr = 0.0;
                    for o in 0..xc.len() {
                        let k = base + o;
                        xc[o] += alpha * p[k];
                        rc[o] -= alpha * q[k];
                        s_rr += rc[o] * rc[o];
                    }
                    s_rr
                })
                .collect();
            coarse.apply(r, z, smooth);
            (dot(r, z), parts.iter().sum::<f64>())
        } else {
            // x += αp, r −= αq, z = M⁻¹ r, and the two reductions in one pass.
            let parts: Vec<(f64, f64)> = x
                .par_chunks_mut(CHUNK)
                .zip(r.par_chunks_mut(CHUNK))
                .zip(z.par_chunks_mut(CHUNK))
                .zip(a.blocks.par_iter())
                .enumerate()
                .map(|(c, (((xc, rc), zc), blk))| {
                    let base = c * CHUNK;
                    for o in 0..xc.len() {
                        let k = base + o;
                        xc[o] += alpha * p[k];
                        rc[o] -= alpha * q[k];
                    }
                    let d = &diag[base..base + zc.len()];
                    precondition_block(params.precond, blk, base, d, rc, zc);
                    let (mut s_rz, mut s_rr) = (0.0, 0.0);
                    for o in 0..xc.len() {
                        s_rz += rc[o] * zc[o];
                        s_rr += rc[o] * rc[o];
                    }
                    (s_rz, s_rr)
                })
                .collect();
            let (mut rz_new, mut rr) = (0.0, 0.0);
            for (a1, a2) in parts {
                rz_new += a1;
                rr += a2;
            }
            (rz_new, rr)
        };
        beta = rz_new / rz;
        rz = rz_new;
        rnorm = rr.sqrt();
        if !rnorm.is_finite() {
            return Err(SolverError::Breakdown { iterations: it });
        }
        it += 1;
    }
    Ok(CgInfo {
        iterations: it,
        residual: rnorm / bnorm,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Run `f` in a pool of `threads` rayon threads.
    fn on_threads<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(f)
    }

    /// 1-D Laplacian with Dirichlet ends plus a shift: SPD, known solution.
    fn lap1d(n: usize, shift: f64) -> CsrMatrix {
        CsrMatrix::from_rows(n, |i, row| {
            if i > 0 {
                row.push((i as u32 - 1, -1.0));
            }
            row.push((i as u32, 2.0 + shift));
            if i + 1 < n {
                row.push((i as u32 + 1, -1.0));
            }
        })
    }

    #[test]
    fn pcg_solves_spd_system() {
        let n = 5000;
        let a = lap1d(n, 1e-3);
        let xs: Vec<f64> = (0..n).map(|i| (i as f64 * 0.01).sin()).collect();
        let mut b = vec![0.0; n];
        a.spmv(&xs, &mut b);
        let mut x = vec![0.0; n];
        let info = pcg(
            &a,
            &b,
            &mut x,
            &CgParams {
                rel_tol: 1e-10,
                max_iter: 20_000,
                ..Default::default()
            },
        )
        .unwrap();
        assert!(info.residual <= 1e-10);
        let err = x
            .iter()
            .zip(&xs)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-5, "max error {err}");
        // Warm start from the solution: zero iterations.
        let info2 = pcg(&a, &b, &mut x, &CgParams::default()).unwrap();
        assert_eq!(info2.iterations, 0);
    }

    #[test]
    fn block_sgs_converges_in_fewer_iterations() {
        let n = 5000;
        let a = lap1d(n, 1e-3);
        let b: Vec<f64> = (0..n).map(|i| ((i * 37) % 11) as f64 - 5.0).collect();
        let run = |precond| {
            let mut x = vec![0.0; n];
            let p = CgParams {
                rel_tol: 1e-8,
                max_iter: 50_000,
                precond,
            };
            (pcg(&a, &b, &mut x, &p).unwrap(), x)
        };
        let (ij, xj) = run(Preconditioner::Jacobi);
        let (is, xs) = run(Preconditioner::BlockSgs);
        assert!(is.iterations < ij.iterations, "{is:?} vs {ij:?}");
        let diff = xj
            .iter()
            .zip(&xs)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
        let scale = xj.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(diff < 1e-5 * scale, "{diff} vs {scale}");
    }

    #[test]
    fn reused_storage_gives_the_same_matrix_and_solution() {
        let b: Vec<f64> = (0..3000).map(|i| ((i * 13) % 7) as f64 - 3.0).collect();
        let p = CgParams {
            rel_tol: 1e-9,
            max_iter: 20_000,
            ..Default::default()
        };
        // A workspace that last held a larger, different system.
        let mut ws = SolveWorkspace {
            matrix: lap1d(7000, 0.5),
            ..Default::default()
        };
        let mut x = vec![1.0; 7000];
        pcg_in(&ws.matrix, &vec![2.0; 7000], &mut x, &p, &mut ws.cg).unwrap();
        let fresh = lap1d(3000, 1e-3);
        ws.matrix.assemble(3000, |i, row| {
            if i > 0 {
                row.push((i as u32 - 1, -1.0));
            }
            row.push((i as u32, 2.0 + 1e-3));
            if i + 1 < 3000 {
                row.push((i as u32 + 1, -1.0));
            }
        });
        assert_eq!(ws.matrix.n(), 3000);
        assert_eq!(ws.matrix.nnz(), fresh.nnz());
        let (mut y1, mut y2) = (vec![0.0; 3000], vec![0.0; 3000]);
        fresh.spmv(&b, &mut y1);
        ws.matrix.spmv(&b, &mut y2);
        assert_eq!(y1, y2);
        let (mut x1, mut x2) = (vec![0.0; 3000], vec![0.0; 3000]);
        let i1 = pcg(&fresh, &b, &mut x1, &p).unwrap();
        let i2 = pcg_in(&ws.matrix, &b, &mut x2, &p, &mut ws.cg).unwrap();
        assert_eq!(i1, i2);
        assert_eq!(x1, x2);
    }

    /// 5-point Laplacian on an nx × ny grid with Dirichlet boundaries (SPD), and the
    /// grid points' positions.
    fn lap2d(nx: usize, ny: usize) -> (CsrMatrix, Vec<[f64; 2]>) {
        let a = CsrMatrix::from_rows(nx * ny, |k, row| {
            let (i, j) = (k % nx, k / nx);
            if j > 0 {
                row.push(((k - nx) as u32, -1.0));
            }
            if i > 0 {
                row.push(((k - 1) as u32, -1.0));
            }
            row.push((k as u32, 4.0));
            if i + 1 < nx {
                row.push(((k + 1) as u32, -1.0));
            }
            if j + 1 < ny {
                row.push(((k + nx) as u32, -1.0));
            }
        });
        let pos = (0..nx * ny)
            .map(|k| [(k % nx) as f64, (k / nx) as f64])
            .collect();
        (a, pos)
    }

    #[test]
    fn two_level_cg_needs_far_fewer_iterations_for_the_same_solution() {
        let (nx, ny) = (120, 60);
        let (a, pos) = lap2d(nx, ny);
        let n = nx * ny;
        let b: Vec<f64> = (0..n).map(|k| ((k * 29) % 17) as f64 - 8.0).collect();
        let p = CgParams {
            rel_tol: 1e-9,
            max_iter: 20_000,
            ..Default::default()
        };
        let mut x1 = vec![0.0; n];
        let one = pcg(&a, &b, &mut x1, &p).unwrap();
        let mut agg = Aggregates::default();
        agg.by_cells(n, |k| pos[k], 4.0);
        assert_eq!(agg.count, 30 * 15);
        let mut ws = CgWorkspace::default();
        let mut x2 = vec![0.0; n];
        let two = pcg_two_level(&a, &b, &mut x2, &p, &mut ws, Coarse::Build(&agg)).unwrap();
        assert!(
            two.iterations * 4 < one.iterations,
            "two-level {two:?} vs Jacobi {one:?}"
        );
        let scale = x1.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let diff = x1
            .iter()
            .zip(&x2)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
        assert!(diff < 1e-6 * scale, "{diff} vs {scale}");
        // The true residual meets the tolerance (not only the recursive one).
        let mut ax = vec![0.0; n];
        a.spmv(&x2, &mut ax);
        let res = ax
            .iter()
            .zip(&b)
            .map(|(p, q)| (p - q) * (p - q))
            .sum::<f64>();
        assert!(res.sqrt() <= 2e-9 * dot(&b, &b).sqrt());
        // Reusing the coarse space for a second right-hand side = building it again.
        let b2: Vec<f64> = b.iter().map(|v| v * 0.5 + 1.0).collect();
        let (mut y1, mut y2) = (vec![0.0; n], vec![0.0; n]);
        let i1 = pcg_two_level(&a, &b2, &mut y1, &p, &mut ws, Coarse::Reuse).unwrap();
        let i2 = pcg_two_level(&a, &b2, &mut y2, &p, &mut ws, Coarse::Build(&agg)).unwrap();
        assert_eq!(i1, i2);
        assert_eq!(y1, y2);
        // Same bits on 1 and 2 threads.
        let solve = || {
            let mut x = vec![0.0; n];
            let mut w = CgWorkspace::default();
            pcg_two_level(&a, &b, &mut x, &p, &mut w, Coarse::Build(&agg)).unwrap();
            x
        };
        assert_eq!(on_threads(1, solve), on_threads(2, solve));
    }

    #[test]
    fn pcg_reports_non_convergence() {
        let a = lap1d(2000, 0.0);
        let b = vec![1.0; 2000];
        let mut x = vec![0.0; 2000];
        let e = pcg(
            &a,
            &b,
            &mut x,
            &CgParams {
                rel_tol: 1e-12,
                max_iter: 5,
                ..Default::default()
            },
        )
        .unwrap_err();
        assert!(matches!(e, SolverError::NotConverged { iterations: 5, .. }));
    }

    #[test]
    fn dot_is_thread_count_independent() {
        let v: Vec<f64> = (0..100_000)
            .map(|i| ((i * 7919) % 1000) as f64 * 1e-3 + 1e-9)
            .collect();
        let d1 = on_threads(1, || dot(&v, &v));
        let d2 = on_threads(2, || dot(&v, &v));
        assert_eq!(d1.to_bits(), d2.to_bits());
    }
}
