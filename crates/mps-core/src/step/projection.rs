//! Stage: the pressure projection at x* (number density, free surface, PPE).

use crate::error::SimError;
use crate::free_surface::Spread;
use crate::kernel::weight;
use crate::linalg::SolveWorkspace;
use crate::mirror::reflect;
use crate::operators::{Stencil, MIN_LEN};
use crate::params::FreeSurfaceParams;
use crate::particles::Kind;
use crate::ppe::{self, PpeInfo, PpeInput};
use crate::solver::Simulation;
use crate::symmetry::SymmetricPairs;
use crate::vecn::Vector;
use rayon::prelude::*;

/// The pressure at tⁿ⁺¹ and what the projection found at x*.
pub(super) struct Projection {
    /// Pressure (Pa), clamped at zero if `ppe.clamp_negative`.
    pub pressure: Vec<f64>,
    /// Number density n* at x*.
    pub number_density: Vec<f64>,
    /// Free-surface flags at x*.
    pub free_surface: Vec<bool>,
    /// The PPE solve.
    pub info: PpeInfo,
}

impl<const D: usize> Simulation<D> {
    /// Number density, free surface and the PPE at x* (`st` holds x*), starting from the
    /// previous pressure.
    pub(super) fn pressure_projection(
        &self,
        st: &Stencil<D>,
        u_star: &[Vector<D>],
        dt: f64,
        work: &mut SolveWorkspace,
    ) -> Result<Projection, SimError> {
        let p = &self.particles;
        let not_dummy = |j: usize| p.kind[j] != Kind::Dummy;
        let pairs = SymmetricPairs::new(st, self.symmetry.as_ref());
        let (n, div, surface) =
            density_divergence_surface(&pairs, u_star, not_dummy, &self.params.free_surface);
        let mut pressure = p.pressure.clone();
        let info = ppe::solve(
            &pairs,
            &PpeInput {
                kind: &p.kind,
                density: &p.density,
                number_density: &n,
                free_surface: &surface,
                divergence: &div,
                dt,
            },
            &self.params.ppe,
            &mut pressure,
            work,
        )
        .map_err(|e| SimError::Solver {
            which: "PPE",
            step: self.step,
            time_s: self.time_s,
            source: e,
        })?;
        drop(div);
        if self.params.ppe.clamp_negative {
            pressure.iter_mut().for_each(|v| *v = v.max(0.0));
        }
        Ok(Projection {
            pressure,
            number_density: n,
            free_surface: surface,
            info,
        })
    }
}

/// Number density n*, divergence ⟨∇·u*⟩ (over all neighbours, for the particles with
/// `not_dummy(i)`) and free-surface flags (candidates `not_dummy`) in one pass over the
/// pairs: the results, bit for bit, of [`crate::operators::number_density`],
/// [`crate::operators::divergence`] and [`crate::free_surface::detect`], which would
/// take three.
fn density_divergence_surface<const D: usize>(
    pairs: &SymmetricPairs<D>,
    u: &[Vector<D>],
    not_dummy: impl Fn(usize) -> bool + Sync,
    params: &FreeSurfaceParams,
) -> (Vec<f64>, Vec<f64>, Vec<bool>) {
    let st = pairs.stencil();
    let re = st.consts.re_nd;
    let c = D as f64 / st.consts.n0;
    let per: Vec<(f64, f64, bool)> = (0..st.len())
        .into_par_iter()
        .with_min_len(MIN_LEN)
        .map(|i| {
            let mut n = 0.0;
            if !not_dummy(i) {
                pairs.each(i, re, |_, _, r, _| n += weight(r, re));
                return (n, 0.0, false);
            }
            let ui = u[i];
            let mut s = 0.0;
            let mut spread = Spread::default();
            pairs.each(i, re, |j, x, r, mask| {
                let w = weight(r, re);
                n += w;
                let uj = if mask == 0 {
                    u[j]
                } else {
                    reflect(mask, &u[j])
                };
                let mut du = 0.0;
                for k in 0..D {
                    du += (uj[k] - ui[k]) * x[k];
                }
                s += du * w / (r * r);
                spread.add(x);
            });
            (n, c * s, spread.is_surface(n, st.consts, params))
        })
        .collect();
    let n = per.iter().map(|v| v.0).collect();
    let div = per.iter().map(|v| v.1).collect();
    let surface = per.iter().map(|v| v.2).collect();
    (n, div, surface)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::Domain;
    use crate::grid::{CellGrid, NeighbourList};
    use crate::kernel::LatticeConstants;
    use crate::{free_surface, operators};
    use rand::{Rng, SeedableRng};

    #[test]
    fn one_pass_equals_number_density_divergence_and_surface_bit_for_bit() {
        let l0 = 0.01;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        // A jittered 9³ block: its faces are free surfaces.
        let pos: Vec<Vector<3>> = (0..9 * 9 * 9)
            .map(|c| {
                let g = [c % 9, (c / 9) % 9, c / 81];
                std::array::from_fn(|k| (g[k] as f64 + 0.2 * (rng.gen::<f64>() - 0.5)) * l0)
            })
            .collect();
        let u: Vec<Vector<3>> = pos.iter().map(|x| [x[1], -x[0] * x[2], 0.3]).collect();
        let c = LatticeConstants::new::<3>(l0, 2.1 * l0, 2.1 * l0);
        let dom = Domain::new([-3.0 * l0; 3], [12.0 * l0; 3]);
        let grid = CellGrid::build(&pos, &dom, c.re_nd);
        let nl = NeighbourList::build(&pos, &dom, &grid, c.re_nd);
        let st = Stencil {
            pos: &pos,
            nl: &nl,
            domain: &dom,
            consts: &c,
            skin: 0.0,
        };
        let params = FreeSurfaceParams::default();
        let not_dummy = |j: usize| j % 11 != 4;
        let (n, div, surface) =
            density_divergence_surface(&SymmetricPairs::new(&st, None), &u, not_dummy, &params);
        let n2 = operators::number_density(&st);
        assert_eq!(n, n2);
        assert_eq!(div, operators::divergence(&st, &u, |_| true, not_dummy));
        assert_eq!(surface, free_surface::detect(&st, &n2, &params, not_dummy));
        let flagged = surface.iter().filter(|&&s| s).count();
        assert!(
            flagged > 100 && flagged < 600,
            "{flagged} surface particles"
        );
    }
}
