//! The two-level (balancing) preconditioner: Jacobi plus a coarse correction over
//! aggregates ([`super::CoarseSpace`]).

use super::{Aggregates, CoarseSpace, Jacobi, Preconditioner, Update};
use crate::linalg::csr::{dot, CHUNK};
use crate::linalg::operator::Operator;
use rayon::prelude::*;

/// M⁻¹ = Pᵀ J⁻¹ P + Q with the Jacobi smoother J (see [`super::CoarseSpace`]); the plain
/// Jacobi preconditioner if the coarse matrix of the last build was not positive
/// definite or there were no aggregates.
#[derive(Clone, Debug, Default)]
pub struct TwoLevel {
    jacobi: Jacobi,
    coarse: CoarseSpace,
    coarse_ok: bool,
}

impl TwoLevel {
    /// Set up for matrix `a` and the aggregation `agg` (storage reused from the previous
    /// call).
    pub fn build<A: Operator>(&mut self, a: &A, agg: &Aggregates) {
        self.coarse_ok = agg.count > 0 && self.coarse.build(a, agg);
        self.jacobi.build(a);
    }

    /// Whether the coarse correction is in use (false: fell back to Jacobi).
    pub fn has_coarse(&self) -> bool {
        self.coarse_ok
    }
}

impl Preconditioner for TwoLevel {
    fn apply(&mut self, r: &[f64], z: &mut [f64]) {
        if !self.coarse_ok {
            return self.jacobi.apply(r, z);
        }
        let jacobi = &self.jacobi;
        self.coarse.apply(r, z, |s, y| jacobi.solve(s, y));
    }

    /// x += αp, r −= αq and the partial sums of rᵀr in one pass; then the two-level
    /// z = M⁻¹ r, which needs the whole new r, and rᵀz by [`dot`].
    fn update(&mut self, u: Update<'_>) -> (f64, f64) {
        if !self.coarse_ok {
            return self.jacobi.update(u);
        }
        let Update {
            alpha,
            p,
            q,
            x,
            r,
            z,
        } = u;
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
        self.apply(r, z);
        (dot(r, z), parts.iter().sum::<f64>())
    }
}
