//! Stage: the neighbour list at xⁿ (a Verlet list: rebuilt only when needed).

use crate::grid::CellGrid;
use crate::operators::Stencil;
use crate::particles::Kind;
use crate::solver::{Simulation, StepWorkspace, SKIN};
use crate::vecn::{norm, norm2, Vector};
use rayon::prelude::*;

impl<const D: usize> Simulation<D> {
    /// Bring `work.neighbours` up to date for a step of `dt` from xⁿ, and fill
    /// `work.pairs` with its pairs closer than `re` at xⁿ. Returns true if the list was
    /// rebuilt.
    ///
    /// A list built at the anchor positions xᵃ holds every pair closer than
    /// re_max + s, s = skin · l0 ([`SKIN`]). A pair closer than re_max at
    /// any position of this step was closer than re_max + 2 dₘ + 2 sₘ at xᵃ, with dₘ the
    /// largest move since the anchor and sₘ = (|u|ₘ + |g| Δt) Δt a bound of this step's
    /// move (|u|ₘ the largest speed at tⁿ). So the list is reused, unchanged, while
    /// 2 dₘ + 2 sₘ ≤ s; operators filter by distance. It is rebuilt otherwise, on a
    /// reorder step, and after [`Simulation::particles_mut`]. (A fresh list covers a
    /// relative move of skin · l0 within the step where the Courant number allows
    /// 2 · 0.2 l0: reuse is never looser than a rebuild.)
    pub(super) fn neighbours(&mut self, work: &mut StepWorkspace<D>, re: f64, dt: f64) -> bool {
        let reach = self.list_reach();
        let ri = self.params.reorder_interval;
        let reorder = ri > 0 && self.step.is_multiple_of(ri);
        if !reorder && self.list_holds(&work.anchor, reach, dt) {
            let st = Stencil {
                pos: &self.particles.pos,
                nl: &work.neighbours,
                domain: &self.domain,
                consts: &self.consts,
                skin: reach,
            };
            st.tightened(re, &mut work.pairs);
            return false;
        }
        self.rebuild_neighbours(work, re, reorder, reach);
        true
    }

    /// How much farther than re_max the list reaches at its anchor (m): skin · l0. (A
    /// list built wider, to be reused for longer, lost: docs/decisions.md, "Neighbour
    /// list reuse".)
    pub(super) fn list_reach(&self) -> f64 {
        SKIN * self.consts.l0
    }

    /// True if `anchor` has a position for every particle and the list built there
    /// with `reach` still covers this step of `dt` (the rule of [`Simulation::neighbours`];
    /// minimum image on a periodic axis).
    fn list_holds(&self, anchor: &[Vector<D>], reach: f64, dt: f64) -> bool {
        let p = &self.particles;
        if anchor.len() != p.len() {
            return false;
        }
        let (moved2, speed2) = p
            .pos
            .par_iter()
            .zip(anchor.par_iter())
            .zip(p.vel.par_iter())
            .with_min_len(crate::operators::MIN_LEN)
            .map(|((x, a), u)| (norm2(&self.domain.delta(x, a)), norm2(u)))
            .reduce(|| (0.0, 0.0), |a, b| (a.0.max(b.0), a.1.max(b.1)));
        let step_move = (speed2.sqrt() + norm(&self.gravity) * dt) * dt;
        // `max` passes over a NaN (a blown-up particle); the commit's check reports it.
        2.0 * moved2.sqrt() + 2.0 * step_move <= reach
    }

    /// Build the grid (reordering the particles by cell first if `reorder`) and the list
    /// at xⁿ with the radius re_max + `reach`, the pairs closer than `re` filled
    /// alongside; xⁿ becomes the anchor.
    fn rebuild_neighbours(
        &mut self,
        work: &mut StepWorkspace<D>,
        re: f64,
        reorder: bool,
        reach: f64,
    ) {
        let radius = self.consts.re_nd.max(self.consts.re_lap) + reach;
        let mut grid = CellGrid::build(&self.particles.pos, &self.domain, radius);
        if reorder {
            let order = grid.cell_order();
            self.particles.permute(&order);
            grid = CellGrid::build(&self.particles.pos, &self.domain, radius);
        }
        // Only fluid particles and the walls with a fluid particle within the list radius
        // use their own list while it lives: a pair closer than re at any position of its
        // life was within the list radius at the build, so every PPE row of a wall, every
        // wall surface flag a fluid particle reads, and every wall term comes from those.
        // Dummies never use theirs (no PPE row, no surface flag, no operator value; their
        // number density is read by nothing). So the others get an empty list and their
        // number density reads 0: walls and dummies with no fluid in the surrounding
        // cells are skipped before the search (`near`), dummies always, and the walls in
        // between are searched but keep their list only with a fluid neighbour (`seed`).
        let kind = &self.particles.kind;
        let fluid: Vec<bool> = kind.par_iter().map(|&k| k == Kind::Fluid).collect();
        let mut active = grid.near(|j| fluid[j]);
        active
            .par_iter_mut()
            .zip(kind.par_iter())
            .for_each(|(a, &k)| *a &= k != Kind::Dummy);
        work.neighbours.rebuild_with_pairs(
            &self.particles.pos,
            &self.domain,
            &grid,
            radius,
            self.consts.re_nd + reach,
            Some(&active),
            Some(&fluid),
            &mut work.pairs,
            re,
        );
        work.anchor.clone_from(&self.particles.pos);
    }
}

#[cfg(test)]
mod tests {
    use crate::cases::dambreak::DamBreakConfig;
    use crate::cases::hydrostatic::HydrostaticConfig;
    use crate::grid::NeighbourList;
    use crate::particles::Kind;
    use crate::solver::{Simulation, StepWorkspace};
    use crate::SolverParams;

    /// The sorted neighbours of each particle that has a fluid particle within the
    /// pair radius: fluid particles and the walls next to them. (A wall with no fluid that
    /// close gets a list or not according to the cells around it, at the build: its list
    /// is not compared.)
    fn near_fluid(nl: &NeighbourList, fresh: &NeighbourList, kind: &[Kind]) -> Vec<Vec<u32>> {
        (0..nl.len())
            .map(|i| {
                let fluid = |j: &u32| kind[*j as usize] == Kind::Fluid;
                if kind[i] != Kind::Fluid && !fresh.of(i).iter().any(fluid) {
                    return Vec::new();
                }
                let mut v = nl.of(i).to_vec();
                v.sort_unstable();
                v
            })
            .collect()
    }

    /// Runs `steps` steps of `sim`; before each, the list the step would use is checked
    /// against a fresh build at the same positions. Returns the number of steps that
    /// reused the list.
    fn reused_lists_match_fresh_builds<const D: usize>(
        mut sim: Simulation<D>,
        steps: usize,
    ) -> usize {
        let re = sim.consts.re_nd.max(sim.consts.re_lap);
        let mut reused = 0;
        for _ in 0..steps {
            let dt = sim.next_dt();
            let mut work = std::mem::take(&mut sim.work);
            reused += !sim.neighbours(&mut work, re, dt) as usize;
            let mut fresh = StepWorkspace::default();
            sim.rebuild_neighbours(&mut fresh, re, false, sim.list_reach());
            let kind = &sim.particles.kind;
            assert_eq!(
                near_fluid(&work.pairs, &fresh.pairs, kind),
                near_fluid(&fresh.pairs, &fresh.pairs, kind),
                "step {}",
                sim.step
            );
            sim.work = work;
            sim.step().unwrap();
        }
        reused
    }

    fn coarse() -> SolverParams {
        SolverParams {
            spacing: 0.02,
            ..Default::default()
        }
    }

    #[test]
    fn a_reused_list_has_the_pairs_of_a_fresh_build() {
        // A 2-D dam break (l0 = 2 cm): the column collapses and sloshes at up to 1.6 m/s,
        // so most steps rebuild. Recorded: 13 of 400 steps reuse.
        let dam: Simulation<2> = DamBreakConfig::default().build(&coarse()).unwrap();
        assert_eq!(reused_lists_match_fresh_builds(dam, 400), 13);
        // A 2-D column settling at rest: most steps reuse. Recorded: 366 of 400.
        let column: Simulation<2> = HydrostaticConfig::default().build(&coarse()).unwrap();
        assert_eq!(reused_lists_match_fresh_builds(column, 400), 366);
    }

    #[test]
    fn moving_particles_from_outside_forces_a_rebuild() {
        let mut sim: Simulation<2> = DamBreakConfig::default().build(&coarse()).unwrap();
        sim.step().unwrap();
        assert!(!sim.work.anchor.is_empty());
        let p = sim.particles_mut();
        p.pos.swap(0, 1);
        assert!(sim.work.anchor.is_empty());
        let info = sim.step().unwrap();
        assert!(info.list_rebuilt);
    }
}
