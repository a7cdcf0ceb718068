//! One preconditioned conjugate-gradient loop, generic over the [`Preconditioner`].
//!
//! Each iteration makes two parallel passes over the rows: p = z + βp, q = A p = A z + βq
//! (the recurrence saves a separate pass over p after each reduction) and pᵀq in the
//! first; x += αp, r −= αq, z = M⁻¹ r, rᵀz and rᵀr in the second
//! ([`Preconditioner::update`]). Every reduction is a sum of per-chunk partial sums in
//! chunk order, so the result does not depend on the thread count.

use super::csr::{dot, reserve_total, CHUNK};
use super::operator::{product, Operator};
use super::precond::{Preconditioner, Update};
use rayon::prelude::*;
use thiserror::Error;

/// Conjugate-gradient parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CgParams {
    /// Stop when ‖b − A x‖₂ ≤ rel_tol · ‖b‖₂ (recursively updated residual; default
    /// 1e-6).
    pub rel_tol: f64,
    /// Iteration cap (default 10 000).
    pub max_iter: usize,
}

impl Default for CgParams {
    fn default() -> Self {
        Self {
            rel_tol: 1e-6,
            max_iter: 10_000,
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
    /// The matrix is not positive definite: pᵀAp ≤ 0 for a search direction p.
    #[error(
        "CG: matrix not positive definite (pᵀAp = {curvature:.3e} after {iterations} iterations)"
    )]
    OperatorNotSpd {
        /// Iterations performed.
        iterations: usize,
        /// The value of pᵀAp.
        curvature: f64,
    },
    /// The preconditioner is not positive definite: rᵀM⁻¹r ≤ 0 for a non-zero residual.
    #[error(
        "CG: preconditioner not positive definite (rᵀz = {rz:.3e} after {iterations} iterations)"
    )]
    PreconditionerNotSpd {
        /// Iterations performed.
        iterations: usize,
        /// The value of rᵀz.
        rz: f64,
    },
    /// NaN or ∞ in the right-hand side, the matrix or the iterates.
    #[error("CG: non-finite {quantity} after {iterations} iterations")]
    NonFinite {
        /// Iterations performed.
        iterations: usize,
        /// Which quantity: `right-hand side`, `pᵀAp`, `residual` or `rᵀz`.
        quantity: &'static str,
    },
}

/// Work vectors of [`cg`], kept by a caller that solves every step so the solve
/// allocates nothing once the sizes have settled.
#[derive(Clone, Debug, Default)]
pub struct CgWorkspace {
    pub(super) r: Vec<f64>,
    pub(super) z: Vec<f64>,
    pub(super) p: Vec<f64>,
    pub(super) q: Vec<f64>,
}

/// Solve A x = b for SPD `a` by CG preconditioned with `m` (set up for `a`), starting
/// from `x` (warm start).
pub fn cg<A: Operator, P: Preconditioner + ?Sized>(
    a: &A,
    b: &[f64],
    x: &mut [f64],
    params: &CgParams,
    m: &mut P,
    ws: &mut CgWorkspace,
) -> Result<CgInfo, SolverError> {
    let mut lane = Lane::start(a, b, x, params, m, ws);
    while lane.active(params.max_iter) {
        let pq = direction(a, &ws.z, lane.beta, &mut ws.p, &mut ws.q);
        lane.advance(pq, m, x, ws);
    }
    lane.finish()
}

/// The scalars of one system's CG recurrence between its passes over the matrix, and its
/// result once it has stopped. [`cg`] drives one lane;
/// [`cg_lockstep`](super::lockstep::cg_lockstep) drives several with one matrix pass
/// for all of them, each lane doing exactly the arithmetic it would do alone.
pub(super) struct Lane {
    bnorm: f64,
    target: f64,
    /// β of the next direction pass.
    pub(super) beta: f64,
    rz: f64,
    rnorm: f64,
    it: usize,
    result: Option<Result<CgInfo, SolverError>>,
}

impl Lane {
    /// ‖b‖, r = b − A x, z = M⁻¹ r and the checks before the first iteration (a zero
    /// right-hand side gives x = 0 at once).
    pub(super) fn start<A: Operator, P: Preconditioner + ?Sized>(
        a: &A,
        b: &[f64],
        x: &mut [f64],
        params: &CgParams,
        m: &mut P,
        ws: &mut CgWorkspace,
    ) -> Self {
        let n = a.n();
        assert_eq!(b.len(), n);
        assert_eq!(x.len(), n);
        let bnorm = dot(b, b).sqrt();
        let mut lane = Self {
            bnorm,
            target: params.rel_tol * bnorm,
            beta: 0.0,
            rz: 0.0,
            rnorm: 0.0,
            it: 0,
            result: None,
        };
        if !bnorm.is_finite() {
            lane.result = Some(Err(non_finite(0, "right-hand side")));
            return lane;
        }
        if bnorm == 0.0 {
            x.iter_mut().for_each(|v| *v = 0.0);
            lane.result = Some(Ok(CgInfo::default()));
            return lane;
        }
        let CgWorkspace { r, z, p, q } = ws;
        initial_residual(a, b, x, m, [&mut *r, &mut *z, &mut *q]);
        zeroed(p, n);
        // β = 0 in the first iteration makes p = z, q = A z.
        lane.rz = dot(r, z);
        lane.rnorm = dot(r, r).sqrt();
        if !lane.rnorm.is_finite() {
            lane.result = Some(Err(non_finite(0, "residual")));
        } else if let Err(e) = check_rz(lane.rz, lane.rnorm, lane.target, 0) {
            lane.result = Some(Err(e));
        }
        lane
    }

    /// Whether the lane needs another iteration; if not, its result is set (the
    /// tolerance reached, or the iteration cap).
    pub(super) fn active(&mut self, max_iter: usize) -> bool {
        if self.result.is_some() {
            return false;
        }
        // rnorm is finite here (a non-finite one has set the result).
        if self.rnorm <= self.target {
            self.result = Some(Ok(CgInfo {
                iterations: self.it,
                residual: self.rnorm / self.bnorm,
            }));
            return false;
        }
        if self.it >= max_iter {
            self.result = Some(Err(SolverError::NotConverged {
                iterations: self.it,
                residual: self.rnorm / self.bnorm,
            }));
            return false;
        }
        true
    }

    /// The rest of an iteration once the direction pass gave pᵀq = pᵀAp: the step
    /// length, the preconditioner's update pass, β and the checks.
    pub(super) fn advance<P: Preconditioner + ?Sized>(
        &mut self,
        pq: f64,
        m: &mut P,
        x: &mut [f64],
        ws: &mut CgWorkspace,
    ) {
        if !pq.is_finite() {
            self.result = Some(Err(non_finite(self.it, "pᵀAp")));
            return;
        }
        if pq <= 0.0 {
            self.result = Some(Err(SolverError::OperatorNotSpd {
                iterations: self.it,
                curvature: pq,
            }));
            return;
        }
        let CgWorkspace { r, z, p, q } = ws;
        let (rz_new, rr) = m.update(Update {
            alpha: self.rz / pq,
            p,
            q,
            x,
            r,
            z,
        });
        self.beta = rz_new / self.rz;
        self.rz = rz_new;
        self.rnorm = rr.sqrt();
        if !self.rnorm.is_finite() {
            self.result = Some(Err(non_finite(self.it, "residual")));
            return;
        }
        self.it += 1;
        if let Err(e) = check_rz(self.rz, self.rnorm, self.target, self.it) {
            self.result = Some(Err(e));
        }
    }

    /// The result of a lane that is no longer [`active`](Self::active).
    pub(super) fn finish(self) -> Result<CgInfo, SolverError> {
        self.result.expect("CG lane finished while still active")
    }
}

fn non_finite(iterations: usize, quantity: &'static str) -> SolverError {
    SolverError::NonFinite {
        iterations,
        quantity,
    }
}

/// rᵀz must be positive while the residual is above the target.
fn check_rz(rz: f64, rnorm: f64, target: f64, iterations: usize) -> Result<(), SolverError> {
    if rnorm <= target || rz > 0.0 {
        Ok(())
    } else if rz.is_nan() {
        Err(non_finite(iterations, "rᵀz"))
    } else {
        Err(SolverError::PreconditionerNotSpd { iterations, rz })
    }
}

/// `v` = n zeros, storage reused.
fn zeroed(v: &mut Vec<f64>, n: usize) {
    v.clear();
    reserve_total(v, n);
    v.resize(n, 0.0);
}

/// r = b − A x and z = M⁻¹ r (q zeroed for the first recurrence).
fn initial_residual<A: Operator, P: Preconditioner + ?Sized>(
    a: &A,
    b: &[f64],
    x: &[f64],
    m: &mut P,
    [r, z, q]: [&mut Vec<f64>; 3],
) {
    let n = a.n();
    for v in [&mut *r, &mut *z, &mut *q] {
        zeroed(v, n);
    }
    product(a, x, r);
    r.par_iter_mut()
        .zip(b.par_iter())
        .for_each(|(ri, bi)| *ri = bi - *ri);
    m.apply(r, z);
}

/// The first pass of an iteration: p = z + βp, q = A p = A z + βq, and pᵀq.
pub(super) fn direction<A: Operator>(
    a: &A,
    z: &[f64],
    beta: f64,
    p: &mut [f64],
    q: &mut [f64],
) -> f64 {
    a.prepare(z);
    let pq_parts: Vec<f64> = q
        .par_chunks_mut(CHUNK)
        .zip(p.par_chunks_mut(CHUNK))
        .enumerate()
        .map(|(c, (qc, pc))| {
            let base = c * CHUNK;
            a.chunk_product(c, z, |o, az| qc[o] = az + beta * qc[o]);
            // The rest on the chunk while it is in cache, in a loop of its own (the
            // same operations in the same order as fused into the product's).
            let zc = &z[base..base + pc.len()];
            let mut acc = 0.0;
            for o in 0..pc.len() {
                pc[o] = zc[o] + beta * pc[o];
                acc += qc[o] * pc[o];
            }
            acc
        })
        .collect();
    pq_parts.iter().sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::precond::{Aggregates, Jacobi, TwoLevel};
    use crate::linalg::system::SolveWorkspace;
    use crate::linalg::CsrMatrix;

    /// Run `f` in a pool of `threads` rayon threads.
    fn on_threads<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(f)
    }

    /// Jacobi-preconditioned CG with fresh work vectors.
    fn pcg(a: &CsrMatrix, b: &[f64], x: &mut [f64], p: &CgParams) -> Result<CgInfo, SolverError> {
        let mut m = Jacobi::default();
        m.build(a);
        cg(a, b, x, p, &mut m, &mut CgWorkspace::default())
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

    fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
        a.iter()
            .zip(b)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn pcg_solves_spd_system() {
        let n = 5000;
        let a = lap1d(n, 1e-3);
        let xs: Vec<f64> = (0..n).map(|i| (i as f64 * 0.01).sin()).collect();
        let mut b = vec![0.0; n];
        a.spmv(&xs, &mut b);
        let mut x = vec![0.0; n];
        let p = CgParams {
            rel_tol: 1e-10,
            max_iter: 20_000,
        };
        let info = pcg(&a, &b, &mut x, &p).unwrap();
        assert!(info.residual <= 1e-10);
        let err = max_abs_diff(&x, &xs);
        assert!(err < 1e-5, "max error {err}");
        // Warm start from the solution: zero iterations.
        let info2 = pcg(&a, &b, &mut x, &CgParams::default()).unwrap();
        assert_eq!(info2.iterations, 0);
    }

    #[test]
    fn reused_storage_gives_the_same_matrix_and_solution() {
        let b: Vec<f64> = (0..3000).map(|i| ((i * 13) % 7) as f64 - 3.0).collect();
        let p = CgParams {
            rel_tol: 1e-9,
            max_iter: 20_000,
        };
        // A workspace that last held a larger, different system.
        let mut ws = SolveWorkspace::default();
        ws.assemble(7000, |i, row| {
            row.push((i as u32, 2.5));
            if i + 1 < 7000 {
                row.push((i as u32 + 1, -1.0));
            }
            if i > 0 {
                row.push((i as u32 - 1, -1.0));
            }
        });
        ws.precondition::<1>(None, |_| [0.0]);
        let mut x = vec![1.0; 7000];
        ws.solve(&vec![2.0; 7000], &mut x, &p).unwrap();
        let fresh = lap1d(3000, 1e-3);
        ws.assemble(3000, |i, row| {
            if i > 0 {
                row.push((i as u32 - 1, -1.0));
            }
            row.push((i as u32, 2.0 + 1e-3));
            if i + 1 < 3000 {
                row.push((i as u32 + 1, -1.0));
            }
        });
        ws.precondition::<1>(None, |_| [0.0]);
        assert_eq!(ws.matrix().n(), 3000);
        assert_eq!(ws.matrix().nnz(), fresh.nnz());
        let (mut y1, mut y2) = (vec![0.0; 3000], vec![0.0; 3000]);
        fresh.spmv(&b, &mut y1);
        ws.matrix().spmv(&b, &mut y2);
        assert_eq!(y1, y2);
        let (mut x1, mut x2) = (vec![0.0; 3000], vec![0.0; 3000]);
        let i1 = pcg(&fresh, &b, &mut x1, &p).unwrap();
        let i2 = ws.solve(&b, &mut x2, &p).unwrap();
        assert_eq!(i1, i2);
        assert_eq!(x1, x2);
    }

    /// 5-point Laplacian on an nx × ny grid with Dirichlet boundaries (SPD), and the
    /// grid points' positions.
    fn lap2d(nx: usize, ny: usize) -> (CsrMatrix, Vec<[f64; 2]>) {
        super::super::test_matrices::lap2d(nx, ny, |_| 0.0)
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
        };
        let mut x1 = vec![0.0; n];
        let one = pcg(&a, &b, &mut x1, &p).unwrap();
        let mut agg = Aggregates::default();
        agg.by_cells(n, |k| pos[k], 4.0);
        assert_eq!(agg.count, 30 * 15);
        let mut m = TwoLevel::default();
        m.build(&a, &agg);
        assert!(m.has_coarse());
        let mut ws = CgWorkspace::default();
        let mut x2 = vec![0.0; n];
        let two = cg(&a, &b, &mut x2, &p, &mut m, &mut ws).unwrap();
        assert!(
            two.iterations * 4 < one.iterations,
            "two-level {two:?} vs Jacobi {one:?}"
        );
        let scale = x1.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let diff = max_abs_diff(&x1, &x2);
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
        // The shared path (positions in, aggregates inside) gives the same bits, and so
        // does a second right-hand side with the same preconditioner.
        let mut sys = SolveWorkspace::default();
        sys.assemble(n, |i, row| {
            let (c, v) = a.row(i);
            row.extend(c.iter().copied().zip(v.iter().copied()));
        });
        sys.precondition(Some(4.0), |k| pos[k]);
        let mut x3 = vec![0.0; n];
        assert_eq!(sys.solve(&b, &mut x3, &p).unwrap(), two);
        assert_eq!(x2, x3);
        let b2: Vec<f64> = b.iter().map(|v| v * 0.5 + 1.0).collect();
        let (mut y1, mut y2) = (vec![0.0; n], vec![0.0; n]);
        let i1 = sys.solve(&b2, &mut y1, &p).unwrap();
        let i2 = cg(&a, &b2, &mut y2, &p, &mut m, &mut ws).unwrap();
        assert_eq!(i1, i2);
        assert_eq!(y1, y2);
        // Same bits on 1 and 2 threads.
        let solve = || {
            let mut x = vec![0.0; n];
            let mut m = TwoLevel::default();
            m.build(&a, &agg);
            cg(&a, &b, &mut x, &p, &mut m, &mut CgWorkspace::default()).unwrap();
            x
        };
        assert_eq!(on_threads(1, solve), on_threads(2, solve));
    }

    #[test]
    fn pcg_reports_non_convergence() {
        let a = lap1d(2000, 0.0);
        let b = vec![1.0; 2000];
        let mut x = vec![0.0; 2000];
        let p = CgParams {
            rel_tol: 1e-12,
            max_iter: 5,
        };
        let e = pcg(&a, &b, &mut x, &p).unwrap_err();
        assert!(matches!(e, SolverError::NotConverged { iterations: 5, .. }));
    }

    #[test]
    fn errors_tell_a_non_spd_matrix_from_nan() {
        let b = vec![1.0; 100];
        let p = CgParams::default();
        // Negative definite: the first pᵀAp is negative.
        let neg = CsrMatrix::from_rows(100, |i, row| row.push((i as u32, -2.0)));
        let e = pcg(&neg, &b, &mut vec![0.0; 100], &p).unwrap_err();
        assert!(matches!(
            e,
            SolverError::OperatorNotSpd { iterations: 0, curvature } if curvature < 0.0
        ));
        // A NaN entry.
        let nan = CsrMatrix::from_rows(100, |i, row| {
            row.push((i as u32, if i == 7 { f64::NAN } else { 2.0 }))
        });
        let e = pcg(&nan, &b, &mut vec![0.0; 100], &p).unwrap_err();
        assert!(matches!(e, SolverError::NonFinite { .. }), "{e:?}");
        // A non-finite right-hand side.
        let mut bad = b.clone();
        bad[3] = f64::INFINITY;
        let e = pcg(&lap1d(100, 0.0), &bad, &mut vec![0.0; 100], &p).unwrap_err();
        assert_eq!(
            e,
            SolverError::NonFinite {
                iterations: 0,
                quantity: "right-hand side"
            }
        );
    }

    /// M⁻¹ = −I: negative definite.
    struct Negated;

    impl Preconditioner for Negated {
        fn apply(&mut self, r: &[f64], z: &mut [f64]) {
            z.iter_mut().zip(r).for_each(|(z, r)| *z = -r);
        }
        fn update(&mut self, u: Update<'_>) -> (f64, f64) {
            for k in 0..u.x.len() {
                u.x[k] += u.alpha * u.p[k];
                u.r[k] -= u.alpha * u.q[k];
            }
            self.apply(u.r, u.z);
            (dot(u.r, u.z), dot(u.r, u.r))
        }
    }

    #[test]
    fn a_negative_preconditioner_is_reported_as_such() {
        let a = lap1d(100, 0.0);
        let b = vec![1.0; 100];
        let e = cg(
            &a,
            &b,
            &mut vec![0.0; 100],
            &CgParams::default(),
            &mut Negated,
            &mut CgWorkspace::default(),
        )
        .unwrap_err();
        assert!(matches!(
            e,
            SolverError::PreconditionerNotSpd { iterations: 0, rz } if rz < 0.0
        ));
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
