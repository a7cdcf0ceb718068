//! Free-surface detection: number density plus neighbour distribution.
//!
//! A particle is on the free surface (and gets p = 0 in the PPE) if its number density
//! is low, n_i < β n0 (Koshizuka's criterion), *and* its neighbourhood is one-sided or
//! sparse: the neighbours' centroid is offset by more than α·l0, or it has fewer than
//! β_N·N0 neighbours (in the spirit of Khayyer, Gotoh & Shao 2009). The second test
//! rejects interior particles whose number density dips in a locally disordered region;
//! setting such a particle to p = 0 makes its neighbours collapse into the hole, which is
//! the classic route to instability of a column at rest.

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
            if n[i] >= params.beta * c.n0 {
                return false;
            }
            let mut count = 0usize;
            let mut centroid = [0.0; D];
            st.pairs(i, re, |_, x, _| {
                count += 1;
                for k in 0..D {
                    centroid[k] += x[k];
                }
            });
            if count == 0 || (count as f64) < params.count_beta * count0 {
                return true;
            }
            for v in centroid.iter_mut() {
                *v /= count as f64;
            }
            norm(&centroid) > params.offset_alpha * c.l0
        })
        .collect()
}
