//! Several CG solves with one matrix and one preconditioner, in lockstep: the viscous
//! step solves one system per velocity component with the same matrix.
//!
//! Each iteration's direction pass (p = z + βp, q = A p, pᵀq) reads the matrix once for
//! every system still iterating instead of once per system; the rest of an iteration
//! (the preconditioner's update pass) is each system's own. Every system does exactly
//! the arithmetic of [`cg`](super::cg::cg) on its own and stops at its own tolerance, so
//! its iterate, iteration count and result are bit for bit those of a separate solve.

use super::cg::{direction, CgInfo, CgParams, CgWorkspace, Lane, SolverError};
use super::csr::{CsrMatrix, CHUNK};
use super::precond::Preconditioner;
use rayon::prelude::*;

/// Most systems one [`cg_lockstep`] call takes (one per velocity component).
pub const MAX_SYSTEMS: usize = 3;

/// One system of a lockstep solve: A x = b from the warm start `x`, with its own work
/// vectors.
pub struct System<'a> {
    /// Right-hand side b.
    pub b: &'a [f64],
    /// Iterate x (warm start in, solution out).
    pub x: &'a mut [f64],
    /// Its CG work vectors.
    pub ws: &'a mut CgWorkspace,
}

/// Solve A xₖ = bₖ for each system (at most [`MAX_SYSTEMS`]) by CG with the matrix `a`
/// and the preconditioner `m` set up for it. Returns each system's result in order,
/// bit for bit what [`cg`](super::cg::cg) returns for that system alone.
pub fn cg_lockstep<P: Preconditioner + ?Sized>(
    a: &CsrMatrix,
    systems: &mut [System<'_>],
    params: &CgParams,
    m: &mut P,
) -> Vec<Result<CgInfo, SolverError>> {
    assert!(
        systems.len() <= MAX_SYSTEMS,
        "cg_lockstep: {} systems, at most {MAX_SYSTEMS}",
        systems.len()
    );
    let mut lanes: Vec<Lane> = systems
        .iter_mut()
        .map(|s| Lane::start(a, s.b, s.x, params, m, s.ws))
        .collect();
    loop {
        let active: Vec<usize> = (0..lanes.len())
            .filter(|&k| lanes[k].active(params.max_iter))
            .collect();
        if active.is_empty() {
            break;
        }
        let pq = directions(a, systems, &lanes, &active);
        for (&k, pq) in active.iter().zip(pq) {
            let s = &mut systems[k];
            lanes[k].advance(pq, m, s.x, s.ws);
        }
    }
    lanes.into_iter().map(Lane::finish).collect()
}

/// One system's view in a direction pass.
struct Dir<'a> {
    z: &'a [f64],
    beta: f64,
    p: &'a mut [f64],
    q: &'a mut [f64],
}

/// The direction pass of the `active` systems: pᵀq of each, in `active`'s order.
fn directions(
    a: &CsrMatrix,
    systems: &mut [System<'_>],
    lanes: &[Lane],
    active: &[usize],
) -> Vec<f64> {
    let mut dirs: Vec<Dir<'_>> = systems
        .iter_mut()
        .enumerate()
        .filter(|(k, _)| active.contains(k))
        .map(|(k, s)| {
            let CgWorkspace { z, p, q, .. } = &mut *s.ws;
            Dir {
                z,
                beta: lanes[k].beta,
                p,
                q,
            }
        })
        .collect();
    match dirs.len() {
        1 => {
            let d = dirs.pop().expect("one system");
            vec![direction(a, d.z, d.beta, d.p, d.q)]
        }
        2 => directions_k::<2>(a, dirs).to_vec(),
        3 => directions_k::<3>(a, dirs).to_vec(),
        k => unreachable!("{k} active systems"),
    }
}

/// [`direction`] for K systems in one pass over the matrix: per row and per system the
/// same operations in the same order, pᵀq summed over the same chunks.
fn directions_k<const K: usize>(a: &CsrMatrix, dirs: Vec<Dir<'_>>) -> [f64; K] {
    let z: [&[f64]; K] = std::array::from_fn(|k| dirs[k].z);
    let beta: [f64; K] = std::array::from_fn(|k| dirs[k].beta);
    let mut chunks: Vec<Vec<(&mut [f64], &mut [f64])>> =
        (0..a.blocks.len()).map(|_| Vec::with_capacity(K)).collect();
    for d in dirs {
        let pq = d.p.chunks_mut(CHUNK).zip(d.q.chunks_mut(CHUNK));
        for (c, pair) in pq.enumerate() {
            chunks[c].push(pair);
        }
    }
    let parts: Vec<[f64; K]> = chunks
        .par_iter_mut()
        .zip(a.blocks.par_iter())
        .enumerate()
        .map(|(c, (pq, blk))| {
            let base = c * CHUNK;
            let mut acc = [0.0; K];
            for o in 0..pq[0].0.len() {
                let dots = blk.row_dots(o, z);
                for (k, (p, q)) in pq.iter_mut().enumerate() {
                    q[o] = dots[k] + beta[k] * q[o];
                    p[o] = z[k][base + o] + beta[k] * p[o];
                    acc[k] += q[o] * p[o];
                }
            }
            acc
        })
        .collect();
    std::array::from_fn(|k| parts.iter().map(|v| v[k]).sum())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::cg::cg;
    use crate::linalg::precond::{Aggregates, Jacobi, TwoLevel};
    use crate::linalg::test_matrices::lap2d;

    /// The 2-D Laplacian on 70 × 70 points (three row blocks of CHUNK; rows of 3–5
    /// entries: both the unrolled and the remainder part of a row product) with a
    /// varying shift, and the points' positions.
    fn matrix() -> (CsrMatrix, Vec<[f64; 2]>) {
        lap2d(70, 70, |k| 0.01 * ((k * 37) % 11) as f64)
    }

    /// Three right-hand sides that need different iteration counts (one zero).
    fn right_hand_sides(n: usize) -> Vec<Vec<f64>> {
        vec![
            (0..n).map(|i| (i as f64 * 0.013).sin()).collect(),
            (0..n).map(|i| ((i * 7919) % 101) as f64 - 50.0).collect(),
            vec![0.0; n],
        ]
    }

    /// Each system alone with [`cg`], then all in lockstep: same bits, same results.
    fn compare<P: Preconditioner>(
        m: &mut P,
        params: &CgParams,
    ) -> Vec<Result<CgInfo, SolverError>> {
        let (a, _) = matrix();
        let n = a.n();
        let bs = right_hand_sides(n);
        let start = |k: usize| -> Vec<f64> { (0..n).map(|i| 0.1 * (k + i % 3) as f64).collect() };
        let mut alone = Vec::new();
        let mut x_alone = Vec::new();
        for (k, b) in bs.iter().enumerate() {
            let mut x = start(k);
            alone.push(cg(&a, b, &mut x, params, m, &mut CgWorkspace::default()));
            x_alone.push(x);
        }
        let mut xs: Vec<Vec<f64>> = (0..bs.len()).map(start).collect();
        let mut ws: Vec<CgWorkspace> = (0..bs.len()).map(|_| CgWorkspace::default()).collect();
        let mut systems: Vec<System<'_>> = bs
            .iter()
            .zip(xs.iter_mut())
            .zip(ws.iter_mut())
            .map(|((b, x), ws)| System { b, x, ws })
            .collect();
        let together = cg_lockstep(&a, &mut systems, params, m);
        assert_eq!(together, alone);
        for (x, y) in xs.iter().zip(&x_alone) {
            assert!(x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits()));
        }
        together
    }

    #[test]
    fn lockstep_equals_separate_solves_bit_for_bit() {
        let params = CgParams {
            rel_tol: 1e-9,
            max_iter: 1000,
        };
        let (a, pos) = matrix();
        let mut jacobi = Jacobi::default();
        jacobi.build(&a);
        let r = compare(&mut jacobi, &params);
        let its: Vec<usize> = r.iter().map(|r| r.unwrap().iterations).collect();
        assert_eq!(its, [109, 106, 0]);
        let mut agg = Aggregates::default();
        agg.by_cells(a.n(), |k| pos[k], 7.0);
        let mut two_level = TwoLevel::default();
        two_level.build(&a, &agg);
        assert!(two_level.has_coarse());
        let r = compare(&mut two_level, &params);
        let its: Vec<usize> = r.iter().map(|r| r.unwrap().iterations).collect();
        assert_eq!(its, [53, 56, 0]);
    }

    #[test]
    fn a_system_at_the_cap_fails_alone_and_the_others_converge() {
        let params = CgParams {
            rel_tol: 1e-9,
            max_iter: 107,
        };
        let (a, _) = matrix();
        let mut jacobi = Jacobi::default();
        jacobi.build(&a);
        let r = compare(&mut jacobi, &params);
        assert!(matches!(
            r[0],
            Err(SolverError::NotConverged {
                iterations: 107,
                ..
            })
        ));
        assert_eq!(r[1].unwrap().iterations, 106);
        assert_eq!(r[2].unwrap().iterations, 0);
    }
}
