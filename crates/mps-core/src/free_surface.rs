//! Free-surface detection: number density plus neighbour distribution.
//!
//! A particle is on the free surface (and gets p = 0 in the PPE) if
//! n_i < β n0 (Koshizuka's criterion), or if it has fewer than β_N·N0 neighbours
//! *and* its neighbours' centroid is offset from it by more than α·l0 — the second test
//! catches surface particles whose number density is raised by local compression, which
//! the density test alone misses.

use crate::operators::{Stencil, MIN_LEN};
use crate::params::FreeSurfaceParams;
use crate::vecn::norm;
use rayon::prelude::*;

/// Surface flags for particles with `candidate(i)` (others get `false`).
pub fn detect<const D: usize>(
    st: &Stencil<D>,
    n: &[f64],
    params: &FreeSurfaceParams,
    candidate: impl Fn(usize) -> bool + Sync,
) -> Vec<bool> {
    let c = st.consts;
    let re = c.re_nd;
    let count0 = c.neighbours_nd as f64;
    (0..st.len())
        .into_par_iter()
        .with_min_len(MIN_LEN)
        .map(|i| {
            if !candidate(i) {
                return false;
            }
            if n[i] < params.beta * c.n0 {
                return true;
            }
            let mut count = 0usize;
            let mut centroid = [0.0; D];
            st.pairs(i, re, |_, x, _| {
                count += 1;
                for k in 0..D {
                    centroid[k] += x[k];
                }
            });
            if (count as f64) < params.count_beta * count0 && count > 0 {
                for v in centroid.iter_mut() {
                    *v /= count as f64;
                }
                return norm(&centroid) > params.offset_alpha * c.l0;
            }
            false
        })
        .collect()
}
