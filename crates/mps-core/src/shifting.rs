//! Particle shifting (Lind et al. 2012, concentration-gradient form, in MPS notation).
//!
//! δr_i = −A l0 |u_i| Δt ∇C_i with ∇C_i = (d/n0) Σ_j x_ij w(r_ij)/r_ij² over all
//! neighbours (walls and dummies included, so nothing is pushed into a wall), capped at
//! `max_fraction`·l0. ∇C_i points towards crowded neighbours, so particles move into
//! gaps. Restricted away from the free surface: free-surface particles and particles with
//! a free-surface neighbour are not shifted (the simple, conservative form of Lind's
//! surface treatment; it cannot move particles out through the surface).

use crate::kernel::weight;
use crate::operators::{Stencil, MIN_LEN};
use crate::params::ShiftingParams;
use crate::particles::Kind;
use crate::symmetry::SymmetricPairs;
use crate::vecn::{norm, Vector};
use rayon::prelude::*;

/// Shifting displacements (m) for every particle (zero for non-fluid or excluded ones).
pub fn displacements<const D: usize>(
    st: &Stencil<D>,
    kind: &[Kind],
    free_surface: &[bool],
    vel: &[Vector<D>],
    dt: f64,
    params: &ShiftingParams,
) -> Vec<Vector<D>> {
    let pairs = SymmetricPairs::new(st, None);
    displacements_with(&pairs, kind, free_surface, vel, dt, params)
}

/// [`displacements`] over `pairs` (the concentration is a scalar: an image of j counts
/// as j does).
pub(crate) fn displacements_with<const D: usize>(
    pairs: &SymmetricPairs<D>,
    kind: &[Kind],
    free_surface: &[bool],
    vel: &[Vector<D>],
    dt: f64,
    params: &ShiftingParams,
) -> Vec<Vector<D>> {
    let st = pairs.stencil();
    let c = st.consts;
    let re = c.re_nd;
    let fac = D as f64 / c.n0;
    let cap = params.max_fraction * c.l0;
    (0..st.len())
        .into_par_iter()
        .with_min_len(MIN_LEN)
        .map(|i| {
            let mut d = [0.0; D];
            if kind[i] != Kind::Fluid || free_surface[i] {
                return d;
            }
            let mut near_surface = false;
            let mut grad = [0.0; D];
            pairs.each(i, re, |j, x, r, _| {
                near_surface |= free_surface[j];
                let f = fac * weight(r, re) / (r * r);
                for k in 0..D {
                    grad[k] += f * x[k];
                }
            });
            if near_surface {
                return d;
            }
            let s = params.coefficient * c.l0 * norm(&vel[i]) * dt;
            for k in 0..D {
                d[k] = -s * grad[k];
            }
            let len = norm(&d);
            if len > cap {
                for v in d.iter_mut() {
                    *v *= cap / len;
                }
            }
            d
        })
        .collect()
}
