//! Particle collision model (Koshizuka's MPS, as in MPS-Basic): a pair of particles
//! closer than `distance`·l0 that approach each other exchange an inelastic impulse
//! with restitution coefficient e. It enforces a minimum spacing and dissipates the
//! particle-scale noise that the MPS pressure gradient alone leaves undamped.
//!
//! Gather form (deterministic): each fluid particle i computes its own velocity change
//! from the pre-collision velocities of its close neighbours; for equal masses
//! Δu_i = −(1 + e)/2 · max(0, (u_i − u_j)·n_ij) n_ij, and against a wall particle
//! (infinite mass) Δu_i = −(1 + e) · max(0, (u_i − u_w)·n_ij) n_ij, n_ij = x_ij/|x_ij|.

use crate::operators::{Stencil, MIN_LEN};
use crate::params::CollisionParams;
use crate::particles::Kind;
use crate::vecn::Vector;
use rayon::prelude::*;

/// Velocities after collisions (fluid particles only change).
pub fn apply<const D: usize>(
    st: &Stencil<D>,
    kind: &[Kind],
    density: &[f64],
    vel: &[Vector<D>],
    params: &CollisionParams,
) -> Vec<Vector<D>> {
    let reach = params.distance * st.consts.l0;
    let e = params.restitution;
    (0..st.len())
        .into_par_iter()
        .with_min_len(MIN_LEN)
        .map(|i| {
            let mut u = vel[i];
            if kind[i] != Kind::Fluid {
                return u;
            }
            st.pairs(i, reach, |j, x, r| {
                let mut approach = 0.0;
                for k in 0..D {
                    approach += (vel[i][k] - vel[j][k]) * x[k] / r;
                }
                if approach <= 0.0 {
                    return;
                }
                let share = if kind[j] == Kind::Fluid {
                    density[j] / (density[i] + density[j])
                } else {
                    1.0
                };
                let f = (1.0 + e) * share * approach;
                for k in 0..D {
                    u[k] -= f * x[k] / r;
                }
            });
            u
        })
        .collect()
}
