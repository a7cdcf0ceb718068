//! The divergence penalty λ∇(∇·u) of the implicit viscous step, as the exact adjoint of
//! the MPS divergence.
//!
//! With B the discrete divergence of the fluid rows,
//!
//!   (B u)_k = Σ_j c_kj · (u_j − u_k),   c_kj = (d/n0) w(r_kj) r_kj / r_kj²
//!
//! (fluid neighbours, and across the mirror planes the images S u_j of the fluid), the
//! step adds K = Bᵀ Λ B, Λ = diag(λ_k), to the
//! stress operator's matrix: the quadratic form gains ½ Σ_k λ_k (∇·u)_k², so the matrix
//! stays symmetric positive definite. Its force −K u is the gradient, in the sum form
//! −Σ_j c_ij (q_i + q_j), of q = λ ∇·u: the pressure −λ ∇·u of a penalty (or bulk)
//! viscosity, whose continuum limit is ∇(λ ∇·u) and whose natural condition at a free
//! surface, where the neighbours that would balance the sum are missing, is zero total
//! traction (−p_λ I + 2μD)·n = 0 together with the stress operator's.
//!
//! The matrix is never formed (its stencil is the neighbours' neighbours): a product is
//! q = Λ B x over the rows, then (Bᵀ q)_i = b_ii q_i − Σ_j c_ij q_j from row i's own
//! pairs, since c_ji = −c_ij for a fluid pair and S c_kj' = −c_jk' for an image pair.
//! The D × D diagonal blocks of K go into the stored matrix's diagonal, so the Jacobi
//! smoother sees them, and the product takes them out again; K's off-diagonal blocks are
//! handed to the two-level coarse space row by row (`Penalised`'s `node_blocks`), so
//! its coarse matrix is that of the whole operator (without them, 2-D Trouton column at
//! κ = 10: 108.6 / 261 viscous CG iterations a step at l0 = 5 / 2.5 mm; with them 76.5 /
//! 102; docs/decisions.md, "Divergence penalty").

use crate::kernel::weight;
use crate::linalg::{Operator, PairMatrix, RowMap, CHUNK};
use crate::mirror::{reflect, Reflections};
use crate::operators::Stencil;
use crate::particles::Kind;
use crate::vecn::Vector;
use crate::viscous::ViscousInput;
use rayon::prelude::*;
use std::sync::RwLock;

/// One row of B while it is built: its pairs (column row, c, mask) and its own
/// coefficient.
type RowPairs<const D: usize> = (Vec<(u32, Vector<D>, u8)>, Vector<D>);

/// The divergence rows B of one viscous step and the penalty λ of each row.
pub(crate) struct DivergencePenalty<const D: usize> {
    /// Pair offsets per row, length rows + 1.
    ptr: Vec<u32>,
    /// Column row of each pair (a fluid particle, or the particle an image is of).
    col: Vec<u32>,
    /// c of each pair (for an image pair c_kj', whose column coefficient is S c).
    c: Vec<Vector<D>>,
    /// Reflection mask of each pair (0: a fluid pair; bit m: component m reversed).
    mask: Vec<u8>,
    /// b_kk: the row's coefficient of its own velocity.
    own: Vec<Vector<D>>,
    /// λ_k (Pa·s).
    lambda: Vec<f64>,
    /// q = Λ B x of the product in progress.
    q: RwLock<Vec<f64>>,
}

impl<const D: usize> DivergencePenalty<D> {
    /// The divergence rows of the fluid rows at radius `re` with λ_k = κ μ_k.
    pub(crate) fn new(
        st: &Stencil<D>,
        input: &ViscousInput<D>,
        rows: &RowMap,
        re: f64,
        kappa: f64,
    ) -> Self {
        let reflections = Reflections::new(input.mirror_planes);
        let norm = D as f64 / st.consts.n0_lap;
        let per_row: Vec<RowPairs<D>> = (0..rows.len())
            .into_par_iter()
            .with_min_len(crate::operators::MIN_LEN)
            .map(|row| Self::row(st, input, rows, &reflections, re, norm, row))
            .collect();
        let mut pen = Self {
            ptr: Vec::with_capacity(rows.len() + 1),
            col: vec![],
            c: vec![],
            mask: vec![],
            own: Vec::with_capacity(rows.len()),
            lambda: rows.gather(|i| kappa * input.viscosity[i]),
            q: RwLock::new(vec![0.0; rows.len()]),
        };
        pen.ptr.push(0);
        for (pairs, own) in per_row {
            for (col, c, mask) in pairs {
                pen.col.push(col);
                pen.c.push(c);
                pen.mask.push(mask);
            }
            pen.ptr.push(pen.col.len() as u32);
            pen.own.push(own);
        }
        pen
    }

    /// Row `row`'s pairs (column, c, mask) and its own coefficient. Walls and dummies are
    /// not in the divergence: a wall's normal force passes through the pressure alone, as
    /// it does in the stress operator for free-slip walls (docs/decisions.md, "Divergence
    /// penalty").
    fn row(
        st: &Stencil<D>,
        input: &ViscousInput<D>,
        rows: &RowMap,
        reflections: &Reflections<D>,
        re: f64,
        norm: f64,
        row: usize,
    ) -> RowPairs<D> {
        let i = rows.slot(row);
        let (mut pairs, mut own) = (vec![], [0.0; D]);
        let coef = |d: &Vector<D>, r: f64| -> Vector<D> {
            let s = norm * weight(r, re) / (r * r);
            d.map(|v| s * v)
        };
        let images = reflections.near(&st.pos[i], re);
        let rmin = crate::kernel::MIN_DISTANCE_FRACTION * st.consts.l0;
        let image_pairs = |k: usize, pairs: &mut Vec<(u32, Vector<D>, u8)>, own: &mut Vector<D>| {
            reflections.images(&st.pos[i], &st.pos[k], |mask, d| {
                let r2: f64 = d.iter().map(|v| v * v).sum();
                if r2 >= re * re || r2 < 1e-24 * st.consts.l0 * st.consts.l0 {
                    return;
                }
                let c = coef(&d, r2.sqrt().max(rmin));
                for m in 0..D {
                    own[m] -= c[m];
                }
                if k == i {
                    let sc = reflect(mask, &c);
                    for m in 0..D {
                        own[m] += sc[m];
                    }
                } else if let Some(col) = rows.row(k) {
                    pairs.push((col, c, mask));
                }
            });
        };
        st.pairs(i, re, |j, d, r| {
            if input.kind[j] != Kind::Fluid {
                return;
            }
            let c = coef(d, r);
            for m in 0..D {
                own[m] -= c[m];
            }
            if let Some(col) = rows.row(j) {
                pairs.push((col, c, 0));
            }
            if images {
                image_pairs(j, &mut pairs, &mut own);
            }
        });
        if images {
            image_pairs(i, &mut pairs, &mut own);
        }
        (pairs, own)
    }

    /// Row `row`'s pairs: `(column row, c, mask)`.
    #[inline]
    fn pairs(&self, row: usize) -> impl Iterator<Item = (usize, &Vector<D>, u8)> {
        let (s, e) = (self.ptr[row] as usize, self.ptr[row + 1] as usize);
        self.col[s..e]
            .iter()
            .zip(&self.c[s..e])
            .zip(&self.mask[s..e])
            .map(|((&j, c), &m)| (j as usize, c, m))
    }

    /// The D × D diagonal block of K at row `row`: Σ_k λ_k B_ki B_kiᵀ over i's own row
    /// (B_ii) and the rows that hold column i ([`Self::rows_holding`]).
    pub(crate) fn diagonal_block(&self, row: usize) -> [[f64; D]; D] {
        let mut blk = [[0.0; D]; D];
        let mut add = |lambda: f64, v: &Vector<D>| {
            for k in 0..D {
                for m in 0..D {
                    blk[k][m] += lambda * v[k] * v[m];
                }
            }
        };
        add(self.lambda[row], &self.own[row]);
        self.rows_holding(row, |j, bji| add(self.lambda[j], bji));
        blk
    }

    /// `f(j, B_ji)` for each row j ≠ `row` that holds column `row`: row `row`'s pair
    /// columns, with B_ji = −Σ c over the pair and its images (which follow the pair in
    /// the list), since c_ji = −c_ij and S c_kj' = −c_jk'.
    fn rows_holding(&self, row: usize, mut f: impl FnMut(usize, &Vector<D>)) {
        let mut group: Option<(usize, Vector<D>)> = None;
        for (j, c, _) in self.pairs(row) {
            match &mut group {
                Some((g, v)) if *g == j => (0..D).for_each(|k| v[k] -= c[k]),
                _ => {
                    if let Some((g, v)) = &group {
                        f(*g, v);
                    }
                    group = Some((j, c.map(|v| -v)));
                }
            }
        }
        if let Some((g, v)) = &group {
            f(*g, v);
        }
    }

    /// The D × D diagonal blocks of K, one a row.
    pub(crate) fn diagonal_blocks(&self) -> Vec<[[f64; D]; D]> {
        (0..self.lambda.len())
            .into_par_iter()
            .with_min_len(crate::operators::MIN_LEN)
            .map(|r| self.diagonal_block(r))
            .collect()
    }

    /// Row `row`'s off-diagonal D × D blocks of K (row-major), `f(column row, block)`:
    /// K_im = Σ_k λ_k B_ki B_kmᵀ over the rows k that hold column i, which are i's own
    /// and its pairs' columns (the neighbour relation and the images are symmetric), for
    /// every m ≠ i of row k. A column may come more than once; the blocks add.
    pub(crate) fn off_diagonal_blocks(&self, row: usize, mut f: impl FnMut(u32, &[f64])) {
        let mut blk = [0.0; 9];
        let mut emit = |k: usize, bki: &Vector<D>| {
            let lambda = self.lambda[k];
            let mut out = |m: usize, bkm: &Vector<D>| {
                for a in 0..D {
                    for b in 0..D {
                        blk[a * D + b] = lambda * bki[a] * bkm[b];
                    }
                }
                f(m as u32, &blk[..D * D]);
            };
            if k != row {
                out(k, &self.own[k]);
            }
            for (m, c, mask) in self.pairs(k) {
                if m != row {
                    out(m, &reflect(mask, c));
                }
            }
        };
        emit(row, &self.own[row]);
        self.rows_holding(row, emit);
    }

    /// (Bᵀ q) of row `row`'s D components: an image pair's c enters unreflected, as
    /// S c_kj' = −c_jk'.
    #[inline]
    fn transpose_row(&self, row: usize, q: &[f64]) -> Vector<D> {
        let mut y = self.own[row].map(|v| v * q[row]);
        for (j, c, _) in self.pairs(row) {
            for k in 0..D {
                y[k] -= c[k] * q[j];
            }
        }
        y
    }

    /// q = Λ B x into the stored vector.
    fn prepare(&self, x: &[f64]) {
        let mut q = self.q.write().expect("penalty vector lock");
        q.par_iter_mut()
            .with_min_len(crate::operators::MIN_LEN)
            .enumerate()
            .for_each(|(row, qk)| {
                let xr = &x[D * row..D * row + D];
                let mut s: f64 = (0..D).map(|k| self.own[row][k] * xr[k]).sum();
                for (j, c, mask) in self.pairs(row) {
                    let (xj, sc) = (&x[D * j..D * j + D], reflect(mask, c));
                    for k in 0..D {
                        s += sc[k] * xj[k];
                    }
                }
                *qk = self.lambda[row] * s;
            });
    }
}

/// The stress operator's stored matrix (whose diagonal blocks carry K's) plus the
/// off-diagonal part of the penalty, as one operator for CG.
pub(crate) struct Penalised<'a, const D: usize> {
    pub(crate) a: &'a PairMatrix,
    pub(crate) pen: &'a DivergencePenalty<D>,
    /// K's diagonal blocks, row-major D × D a row (already in `a`).
    pub(crate) diag: &'a [[[f64; D]; D]],
}

impl<const D: usize> Operator for Penalised<'_, D> {
    fn n(&self) -> usize {
        self.a.n()
    }

    fn prepare(&self, x: &[f64]) {
        self.pen.prepare(x);
    }

    fn chunk_product(&self, c: usize, x: &[f64], mut f: impl FnMut(usize, f64)) {
        let q = self.pen.q.read().expect("penalty vector lock");
        let base = c * CHUNK;
        let hi = (base + CHUNK).min(self.n());
        let mut extra = [0.0; CHUNK];
        for node in base / D..hi.div_ceil(D) {
            let y = self.pen.transpose_row(node, &q);
            let xi = &x[D * node..D * node + D];
            for k in 0..D {
                let r = D * node + k;
                if (base..hi).contains(&r) {
                    let d: f64 = (0..D).map(|m| self.diag[node][k][m] * xi[m]).sum();
                    extra[r - base] = y[k] - d;
                }
            }
        }
        self.a.chunk_product(c, x, |o, v| f(o, v + extra[o]));
    }

    fn row_entries(&self, i: usize, f: impl FnMut(u32, f64)) {
        self.a.row_entries(i, f);
    }

    fn diagonal_into(&self, d: &mut Vec<f64>) {
        self.a.diagonal_into(d);
    }

    fn block(&self) -> usize {
        self.a.block()
    }

    /// The stored matrix's blocks (with K's diagonal), then K's off-diagonal ones, so the
    /// two-level coarse space sees the whole operator.
    fn node_blocks(&self, i: usize, mut f: impl FnMut(u32, &[f64])) {
        self.a.node_blocks(i, &mut f);
        self.pen.off_diagonal_blocks(i, f);
    }
}

#[cfg(test)]
mod tests {
    use super::DivergencePenalty;
    use crate::domain::Domain;
    use crate::grid::{CellGrid, NeighbourList};
    use crate::kernel::LatticeConstants;
    use crate::linalg::RowMap;
    use crate::mirror::MirrorPlane;
    use crate::operators::Stencil;
    use crate::params::WallSlip;
    use crate::particles::Kind;
    use crate::vecn::Vector;
    use crate::viscous::ViscousInput;
    use rand::{Rng, SeedableRng};

    /// A jittered 2-D block of 10 × 8 sites at l0 = 0.01 m on x > 0, three wall rows
    /// under it (y < 0) moving at `wall_u`, a mirror plane x = 0: K = Bᵀ Λ B column by
    /// column (unit vectors through the prepared product), and B of the field `u`.
    fn penalty_of(
        wall_u: Vector<2>,
        u: impl Fn(&Vector<2>) -> Vector<2>,
    ) -> (
        Vec<Vec<f64>>,
        Vec<f64>,
        DivergencePenalty<2>,
        Vec<Vector<2>>,
    ) {
        let l0 = 0.01;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let (mut pos, mut kind) = (vec![], vec![]);
        for c in 0..10 * 11 {
            let g = [c % 10, c / 10];
            let wall = g[1] < 3;
            let jit = if wall { 0.0 } else { 0.2 };
            pos.push(std::array::from_fn(|k| {
                let base = g[k] as f64 + 0.5 - if k == 1 { 3.0 } else { 0.0 };
                (base + jit * (rng.gen::<f64>() - 0.5)) * l0
            }));
            kind.push(if wall { Kind::Wall } else { Kind::Fluid });
        }
        let c = LatticeConstants::new::<2>(l0, 2.1 * l0, 2.1 * l0);
        let dom = Domain::new([-5.0 * l0; 2], [15.0 * l0; 2]);
        let grid = CellGrid::build(&pos, &dom, c.re_nd);
        let nl = NeighbourList::build(&pos, &dom, &grid, c.re_nd);
        let st = Stencil {
            pos: &pos,
            nl: &nl,
            domain: &dom,
            consts: &c,
            skin: 0.0,
        };
        let n = pos.len();
        let viscosity: Vec<f64> = (0..n).map(|i| 10.0 + i as f64).collect();
        let vel: Vec<Vector<2>> = (0..n)
            .map(|i| {
                if kind[i] == Kind::Wall {
                    wall_u
                } else {
                    u(&pos[i])
                }
            })
            .collect();
        let (density, zeros, body) = (vec![1000.0; n], vec![0.0; n], vec![0u16; n]);
        let planes = [MirrorPlane::new([0.0; 2], [1.0, 0.0])];
        let input = ViscousInput {
            kind: &kind,
            density: &density,
            viscosity: &viscosity,
            velocity: &vel,
            gravity: [0.0; 2],
            accel: None,
            dt: 1.0,
            wall_distance: &zeros,
            body: &body,
            body_slip: &[WallSlip::NoSlip],
            wall_viscosity: None,
            mirror_planes: &planes,
        };
        let keep: Vec<bool> = kind.iter().map(|k| *k == Kind::Fluid).collect();
        let rows = RowMap::select(&keep);
        let pen = DivergencePenalty::new(&st, &input, &rows, c.re_lap, 3.0);
        let m = 2 * rows.len();
        let columns: Vec<Vec<f64>> = (0..m)
            .map(|col| {
                let mut x = vec![0.0; m];
                x[col] = 1.0;
                pen.prepare(&x);
                let q = pen.q.read().unwrap().clone();
                (0..rows.len())
                    .flat_map(|r| pen.transpose_row(r, &q))
                    .collect()
            })
            .collect();
        let x: Vec<f64> = rows.slots().iter().flat_map(|&i| vel[i as usize]).collect();
        pen.prepare(&x);
        let q = pen.q.read().unwrap().clone();
        let div = (0..rows.len()).map(|r| q[r] / pen.lambda[r]).collect();
        let pos_rows = rows.slots().iter().map(|&i| pos[i as usize]).collect();
        (columns, div, pen, pos_rows)
    }

    #[test]
    fn the_penalty_is_symmetric_and_its_blocks_are_exact() {
        let (k, _, pen, _) = penalty_of([0.0; 2], |_| [0.0; 2]);
        let m = k.len();
        let scale = (0..m).map(|i| k[i][i]).fold(0.0, f64::max);
        let asym = (0..m)
            .flat_map(|i| (0..m).map(move |j| (i, j)))
            .map(|(i, j)| (k[i][j] - k[j][i]).abs())
            .fold(0.0, f64::max);
        assert!(asym < 1e-12 * scale, "asymmetry {asym} of {scale}");
        for row in 0..m / 2 {
            let blk = pen.diagonal_block(row);
            for a in 0..2 {
                for b in 0..2 {
                    let err = (blk[a][b] - k[2 * row + b][2 * row + a]).abs();
                    assert!(err < 1e-12 * scale, "row {row} ({a}, {b}): {err}");
                }
            }
        }
        // The off-diagonal blocks (the coarse space's view) rebuild K's rows.
        for row in 0..m / 2 {
            let mut dense = vec![[0.0; 2]; m];
            pen.off_diagonal_blocks(row, |col, blk| {
                for a in 0..2 {
                    for b in 0..2 {
                        dense[2 * col as usize + b][a] += blk[2 * a + b];
                    }
                }
            });
            dense[2 * row] = [0.0; 2];
            dense[2 * row + 1] = [0.0; 2];
            for col in (0..m).filter(|c| c / 2 != row) {
                for a in 0..2 {
                    let err = (dense[col][a] - k[col][2 * row + a]).abs();
                    assert!(err < 1e-12 * scale, "row {row}.{a}, column {col}: {err}");
                }
            }
        }
        // Positive semi-definite: xᵀ K x = Σ λ (B x)² ≥ 0 on a few vectors.
        for s in 0..5 {
            let x: Vec<f64> = (0..m)
                .map(|i| ((i * 7 + s * 13) % 11) as f64 - 5.0)
                .collect();
            let xkx: f64 = (0..m)
                .map(|i| x[i] * (0..m).map(|j| k[j][i] * x[j]).sum::<f64>())
                .sum();
            assert!(xkx > 0.0, "{xkx}");
        }
    }

    #[test]
    fn the_divergence_rows_are_exact_for_translations_and_read_linear_fields() {
        // The fluid in translation along the plane over walls at rest: no divergence in
        // any row, also next to the walls, which stay out of the rows.
        let (_, div, _, _) = penalty_of([0.0, 0.0], |_| [0.0, -0.2]);
        assert!(div.iter().all(|d| d.abs() < 1e-12), "{div:?}");
        // u = (2x, y) (divergence 3 1/s), mirrored through x = 0 (u_x odd): interior
        // particles away from the top surface read 3 within the jitter's error.
        let (_, div, _, pos) = penalty_of([0.0, 0.0], |x| [2.0 * x[0], x[1]]);
        let inner: Vec<f64> = (0..div.len())
            .filter(|&r| pos[r][1] > 0.025 && pos[r][1] < 0.055 && pos[r][0] < 0.075)
            .map(|r| div[r])
            .collect();
        assert!(inner.len() > 10);
        let mean = inner.iter().sum::<f64>() / inner.len() as f64;
        assert!((mean - 3.0).abs() < 0.15, "mean {mean} of {inner:?}");
    }
}
