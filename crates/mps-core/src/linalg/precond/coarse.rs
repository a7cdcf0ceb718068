//! The coarse operators of the two-level preconditioner: an aggregation coarse space.
//!
//! Jacobi-preconditioned CG needs a number of iterations proportional to L/l0 for a
//! Laplacian-like matrix over a region L across: the smooth, long-wavelength part of the
//! error converges slowest. A coarse space of piecewise-constant vectors, one per
//! aggregate (the unknowns whose particles fall in one cell of a coarse grid of spacing
//! H), takes that part out. With Z the n × nc aggregation matrix (Z_ia = 1 if row i is in
//! aggregate a), E = Zᵀ A Z, Q = Z E⁻¹ Zᵀ and P = I − A Q, the balancing preconditioner
//!
//!   M⁻¹_BNN = Pᵀ M⁻¹ P + Q
//!
//! (Tang, Nabben, Vuik & Erlangga 2009, "Comparison of two-level preconditioners derived
//! from deflation, domain decomposition and multigrid methods", J. Sci. Comput. 39, 340)
//! is symmetric positive definite for SPD A and any SPD one-level preconditioner M (the
//! Jacobi smoother, [`super::Jacobi`]), so plain CG applies, and its
//! condition number depends on H/l0 instead of L/l0.
//!
//! Implementation:
//! * aggregates are the occupied cells of a grid of spacing H over the unknowns'
//!   positions, numbered in lexicographic cell order with the axis of largest extent
//!   slowest ([`Aggregates::by_cells`]), so E has a narrow envelope (about one
//!   cross-section of cells);
//! * A Z is assembled as a sparse n × nc matrix (a few entries per row), so applying P
//!   and Pᵀ costs a few entries per row rather than a second product with A; (A Z)ᵀ y is
//!   summed per row block into one partial coarse vector per block, and the partials are
//!   added in block order (no stored transpose);
//! * E is factored by an envelope (skyline) Cholesky and solved sequentially.
//!
//! Every loop is either sequential or a gather that writes only its own row or
//! aggregate in a fixed order, so results do not depend on the thread count.

use super::Aggregates;
use crate::linalg::csr::{reserve_total, CsrMatrix, CHUNK};
use crate::linalg::operator::Operator;
use rayon::prelude::*;

/// The coarse operators of the balancing preconditioner for one matrix, rebuilt for
/// every solve into reused storage.
#[derive(Clone, Debug, Default)]
pub struct CoarseSpace {
    nc: usize,
    agg: Vec<u32>,
    /// Members of each aggregate: rows member[member_ptr[a]..member_ptr[a+1]].
    member_ptr: Vec<u32>,
    member: Vec<u32>,
    /// A Z (n × nc).
    az: CsrMatrix,
    /// Per-block partial sums of (A Z)ᵀ y, nc per row block of `az`.
    partial: Vec<f64>,
    /// Envelope Cholesky factor L of E = Zᵀ A Z: row a holds columns first[a]..=a at
    /// l[l_ptr[a]..l_ptr[a+1]].
    first: Vec<u32>,
    l_ptr: Vec<usize>,
    l: Vec<f64>,
    c: Vec<f64>,
    c2: Vec<f64>,
    s: Vec<f64>,
}

impl CoarseSpace {
    /// Rows of the matrix of the last build.
    pub fn rows(&self) -> usize {
        self.agg.len()
    }

    /// Build the coarse operators of `a` for the aggregation `agg`. Returns false (and
    /// the caller should fall back to the one-level preconditioner) if E is not positive
    /// definite, which happens only if A is not.
    pub fn build<A: Operator>(&mut self, a: &A, agg: &Aggregates) -> bool {
        let n = a.n();
        assert_eq!(agg.of_row.len(), n);
        self.nc = agg.count;
        self.agg.clear();
        reserve_total(&mut self.agg, n);
        self.agg.extend_from_slice(&agg.of_row);
        self.sort_members();
        self.assemble_az(a);
        self.assemble_e();
        self.factor()
    }

    /// Members of each aggregate by counting sort (rows ascending within an aggregate).
    fn sort_members(&mut self) {
        let (n, nc, of) = (self.agg.len(), self.nc, &self.agg);
        self.member_ptr.clear();
        reserve_total(&mut self.member_ptr, nc + 1);
        self.member_ptr.resize(nc + 1, 0);
        for &g in of {
            self.member_ptr[g as usize + 1] += 1;
        }
        for g in 0..nc {
            self.member_ptr[g + 1] += self.member_ptr[g];
        }
        self.member.clear();
        reserve_total(&mut self.member, n);
        self.member.resize(n, 0);
        let mut next: Vec<u32> = self.member_ptr[..nc].to_vec();
        for (row, &g) in of.iter().enumerate() {
            self.member[next[g as usize] as usize] = row as u32;
            next[g as usize] += 1;
        }
    }

    /// A Z: row i sums A's row over the columns of each aggregate (in the order of their
    /// first entry). A scalar matrix is summed entry by entry ([`scalar_az_row`]); a
    /// block matrix ([`Operator::block`] d > 1, aggregates blocked: column d·j + m in
    /// aggregate agg(d·j) + m) node by node, one d × d block per aggregate of the column
    /// nodes, its d rows written together.
    fn assemble_az<A: Operator>(&mut self, a: &A) {
        let (of, d) = (&self.agg, a.block());
        assert!(
            (0..a.n() / d).all(|j| (0..d).all(|m| of[d * j + m] == of[d * j] + m as u32)),
            "a block matrix needs blocked aggregates"
        );
        if d == 1 {
            return self
                .az
                .assemble(a.n(), |i, out| scalar_az_row(a, of, i, out));
        }
        self.az.assemble_grouped(a.n(), d, |i, bufs| {
            let mut sums: Vec<(u32, [f64; 9])> = Vec::new();
            // Particles are ordered by cell, so consecutive column nodes mostly share
            // an aggregate: try the last one first.
            let mut last = usize::MAX;
            a.node_blocks(i, |j, blk| {
                let g = of[d * j as usize];
                if last >= sums.len() || sums[last].0 != g {
                    last = match sums.iter().position(|e| e.0 == g) {
                        Some(k) => k,
                        None => {
                            sums.push((g, [0.0; 9]));
                            sums.len() - 1
                        }
                    };
                }
                for (s, v) in sums[last].1.iter_mut().zip(blk) {
                    *s += v;
                }
            });
            for (k, buf) in bufs.iter_mut().enumerate() {
                for (g, blk) in &sums {
                    buf.extend((0..d).map(|m| (g + m as u32, blk[k * d + m])));
                }
            }
        });
    }

    /// E = Zᵀ (A Z), lower envelope: E_ab = Σ_{i ∈ a} (A Z)_ib, b ≤ a. First the
    /// envelope (first column of each row), then the rows, each from its members.
    fn assemble_e(&mut self) {
        let nc = self.nc;
        let (member_ptr, member, az) = (&self.member_ptr, &self.member, &self.az);
        let members = |g: usize| &member[member_ptr[g] as usize..member_ptr[g + 1] as usize];
        self.first.clear();
        reserve_total(&mut self.first, nc);
        self.first.resize(nc, 0);
        self.first.par_iter_mut().enumerate().for_each(|(g, f)| {
            let mut lo = g as u32;
            for &i in members(g) {
                let (cols, _) = az.row(i as usize);
                lo = cols.iter().fold(lo, |m, &b| m.min(b));
            }
            *f = lo;
        });
        self.l_ptr.clear();
        reserve_total(&mut self.l_ptr, nc + 1);
        self.l_ptr.push(0);
        for g in 0..nc {
            let len = g - self.first[g] as usize + 1;
            self.l_ptr.push(self.l_ptr[g] + len);
        }
        self.l.clear();
        reserve_total(&mut self.l, self.l_ptr[nc]);
        self.l.resize(self.l_ptr[nc], 0.0);
        let first = &self.first;
        let mut rows: Vec<&mut [f64]> = Vec::with_capacity(nc);
        let mut rest = &mut self.l[..];
        for g in 0..nc {
            let (row, tail) = rest.split_at_mut(self.l_ptr[g + 1] - self.l_ptr[g]);
            rows.push(row);
            rest = tail;
        }
        rows.par_iter_mut().enumerate().for_each(|(g, row)| {
            let f = first[g] as usize;
            for &i in members(g) {
                let (cols, vals) = az.row(i as usize);
                for (&b, &v) in cols.iter().zip(vals) {
                    let b = b as usize;
                    if b <= g {
                        row[b - f] += v;
                    }
                }
            }
        });
    }

    /// In-place envelope Cholesky E = L Lᵀ (row-oriented). False if a pivot is not
    /// positive.
    fn factor(&mut self) -> bool {
        for i in 0..self.nc {
            let fi = self.first[i] as usize;
            let (done, rest) = self.l.split_at_mut(self.l_ptr[i]);
            let row_i = &mut rest[..i - fi + 1];
            for j in fi..i {
                let fj = self.first[j] as usize;
                let k0 = fi.max(fj);
                let row_j = &done[self.l_ptr[j]..self.l_ptr[j + 1]];
                let dot: f64 = row_i[k0 - fi..j - fi]
                    .iter()
                    .zip(&row_j[k0 - fj..j - fj])
                    .map(|(p, q)| p * q)
                    .sum();
                row_i[j - fi] = (row_i[j - fi] - dot) / row_j[j - fj];
            }
            let pivot = row_i[i - fi] - row_i[..i - fi].iter().map(|p| p * p).sum::<f64>();
            if !(pivot > 0.0 && pivot.is_finite()) {
                return false;
            }
            row_i[i - fi] = pivot.sqrt();
        }
        true
    }

    /// v ← E⁻¹ v by forward and back substitution.
    fn coarse_solve(first: &[u32], l_ptr: &[usize], l: &[f64], v: &mut [f64]) {
        let nc = v.len();
        for i in 0..nc {
            let fi = first[i] as usize;
            let row = &l[l_ptr[i]..l_ptr[i + 1]];
            let mut s = v[i];
            for k in fi..i {
                s -= row[k - fi] * v[k];
            }
            v[i] = s / row[i - fi];
        }
        for i in (0..nc).rev() {
            let fi = first[i] as usize;
            let row = &l[l_ptr[i]..l_ptr[i + 1]];
            v[i] /= row[i - fi];
            let vi = v[i];
            for k in fi..i {
                v[k] -= row[k - fi] * vi;
            }
        }
    }

    /// z = (Pᵀ M⁻¹ P + Q) r, with `smooth(s, z)` applying the one-level preconditioner
    /// z = M⁻¹ s to whole vectors.
    pub fn apply(&mut self, r: &[f64], z: &mut [f64], smooth: impl Fn(&[f64], &mut [f64])) {
        let n = r.len();
        let Self {
            nc,
            agg,
            member_ptr,
            member,
            az,
            partial,
            first,
            l_ptr,
            l,
            c,
            c2,
            s,
        } = self;
        let nc = *nc;
        // e = E⁻¹ Zᵀ r (kept in c).
        c.clear();
        reserve_total(c, nc);
        c.resize(nc, 0.0);
        c.par_iter_mut().enumerate().for_each(|(g, cg)| {
            *cg = member[member_ptr[g] as usize..member_ptr[g + 1] as usize]
                .iter()
                .map(|&i| r[i as usize])
                .sum();
        });
        Self::coarse_solve(first, l_ptr, l, c);
        // s = P r = r − (A Z) e.
        s.clear();
        reserve_total(s, n);
        s.resize(n, 0.0);
        let e = &c[..];
        s.par_chunks_mut(CHUNK)
            .zip(az.blocks.par_iter())
            .enumerate()
            .for_each(|(blk, (sc, b))| {
                let base = blk * CHUNK;
                for o in 0..sc.len() {
                    let mut acc = r[base + o];
                    for k in b.row_ptr[o] as usize..b.row_ptr[o + 1] as usize {
                        acc -= b.val[k] * e[b.col[k] as usize];
                    }
                    sc[o] = acc;
                }
            });
        // y = M⁻¹ P r (into z).
        smooth(s, z);
        // e2 = E⁻¹ (A Z)ᵀ y: per-block partials, added in block order.
        let nb = az.blocks.len();
        partial.clear();
        reserve_total(partial, nb * nc);
        partial.resize(nb * nc, 0.0);
        {
            let y = &*z;
            partial
                .par_chunks_mut(nc)
                .zip(az.blocks.par_iter())
                .enumerate()
                .for_each(|(blk, (pc, b))| {
                    let base = blk * CHUNK;
                    for o in 0..b.row_ptr.len() - 1 {
                        let yi = y[base + o];
                        for k in b.row_ptr[o] as usize..b.row_ptr[o + 1] as usize {
                            pc[b.col[k] as usize] += b.val[k] * yi;
                        }
                    }
                });
        }
        c2.clear();
        reserve_total(c2, nc);
        c2.resize(nc, 0.0);
        {
            let partial = &partial[..];
            c2.par_iter_mut()
                .enumerate()
                .for_each(|(g, cg)| *cg = (0..nb).map(|b| partial[b * nc + g]).sum());
        }
        Self::coarse_solve(first, l_ptr, l, c2);
        // z = Pᵀ y + Q r = y − Z e2 + Z e.
        let (e, e2, agg) = (&c[..], &c2[..], &agg[..]);
        z.par_chunks_mut(CHUNK).enumerate().for_each(|(blk, zc)| {
            let base = blk * CHUNK;
            for (o, zi) in zc.iter_mut().enumerate() {
                let g = agg[base + o] as usize;
                *zi += e[g] - e2[g];
            }
        });
    }
}

/// Row i of A Z for a scalar matrix: its entries summed per aggregate, straight into the
/// CSR's reused row buffer `out` (aggregates in the order of their first entry).
fn scalar_az_row<A: Operator>(a: &A, of: &[u32], i: usize, out: &mut Vec<(u32, f64)>) {
    // Particles are ordered by cell, so consecutive columns mostly share an aggregate:
    // try the last one first.
    let mut last = usize::MAX;
    a.row_entries(i, |j, v| {
        let g = of[j as usize];
        if last < out.len() && out[last].0 == g {
            out[last].1 += v;
            return;
        }
        match out.iter().position(|e| e.0 == g) {
            Some(k) => {
                out[k].1 += v;
                last = k;
            }
            None => {
                last = out.len();
                out.push((g, v));
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::precond::Aggregates;

    #[test]
    fn envelope_cholesky_solves_the_coarse_system() {
        // Dense SPD matrix through the aggregation identity (each row its own aggregate):
        // E = A, so E⁻¹ A x = x.
        let n = 40;
        let a = CsrMatrix::from_rows(n, |i, row| {
            for j in i.saturating_sub(3)..(i + 4).min(n) {
                let v = if i == j {
                    4.0
                } else {
                    -0.5 / (1 + i.abs_diff(j)) as f64
                };
                row.push((j as u32, v));
            }
        });
        let agg = Aggregates {
            of_row: (0..n as u32).collect(),
            count: n,
            ..Default::default()
        };
        let mut cs = CoarseSpace::default();
        assert!(cs.build(&a, &agg));
        let x: Vec<f64> = (0..n).map(|i| (i as f64 * 0.3).cos()).collect();
        let mut b = vec![0.0; n];
        a.spmv(&x, &mut b);
        CoarseSpace::coarse_solve(&cs.first, &cs.l_ptr, &cs.l, &mut b);
        for (p, q) in b.iter().zip(&x) {
            assert!((p - q).abs() < 1e-12, "{p} vs {q}");
        }
    }
}
