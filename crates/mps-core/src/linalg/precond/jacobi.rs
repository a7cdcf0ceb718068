//! The diagonal (Jacobi) preconditioner M = diag(A).

use super::{Preconditioner, Update};
use crate::linalg::csr::CHUNK;
use crate::linalg::operator::Operator;
use rayon::prelude::*;

/// M = diag(A), with 1 in place of a diagonal entry that is not positive (or NaN), so M
/// is SPD for any matrix.
#[derive(Clone, Debug, Default)]
pub struct Jacobi {
    diag: Vec<f64>,
}

impl Jacobi {
    /// Set up for matrix `a` (storage reused from the previous call).
    pub fn build<A: Operator>(&mut self, a: &A) {
        a.diagonal_into(&mut self.diag);
        for d in self.diag.iter_mut() {
            if d.is_nan() || *d <= 0.0 {
                *d = 1.0;
            }
        }
    }

    /// Rows of the matrix of the last build.
    pub fn rows(&self) -> usize {
        self.diag.len()
    }

    /// z = M⁻¹ r, chunk by chunk in parallel.
    pub fn solve(&self, r: &[f64], z: &mut [f64]) {
        let diag = &self.diag[..];
        z.par_chunks_mut(CHUNK)
            .zip(r.par_chunks(CHUNK))
            .enumerate()
            .for_each(|(c, (zc, rc))| {
                let d = &diag[c * CHUNK..c * CHUNK + zc.len()];
                divide(rc, d, zc);
            });
    }
}

/// z = r / d elementwise.
#[inline]
fn divide(r: &[f64], d: &[f64], z: &mut [f64]) {
    for o in 0..r.len() {
        z[o] = r[o] / d[o];
    }
}

impl Preconditioner for Jacobi {
    fn apply(&mut self, r: &[f64], z: &mut [f64]) {
        self.solve(r, z);
    }

    /// One pass: per chunk x += αp, r −= αq, z = r/d and the two partial sums.
    fn update(&mut self, u: Update<'_>) -> (f64, f64) {
        let Update {
            alpha,
            p,
            q,
            x,
            r,
            z,
        } = u;
        let diag = &self.diag[..];
        let parts: Vec<(f64, f64)> = x
            .par_chunks_mut(CHUNK)
            .zip(r.par_chunks_mut(CHUNK))
            .zip(z.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(c, ((xc, rc), zc))| {
                let base = c * CHUNK;
                for o in 0..xc.len() {
                    let k = base + o;
                    xc[o] += alpha * p[k];
                    rc[o] -= alpha * q[k];
                }
                divide(rc, &diag[base..base + zc.len()], zc);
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
    }
}
