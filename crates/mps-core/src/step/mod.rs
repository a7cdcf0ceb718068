//! The semi-implicit time step as a sequence of named stages (as MPS-Basic's
//! `stepForward`). One step from (xⁿ, uⁿ):
//! 1. Δt from the Courant number (no viscous limit: viscosity is implicit,
//!    [`Simulation::next_dt`]);
//! 2. `neighbours`: grid and list with a skin, rebuilt at xⁿ once a particle could have
//!    crossed the skin since the last build, else reused (particles reordered by cell
//!    every `reorder_interval` steps);
//! 3. `wall_motion`: wall particles take their prescribed velocity at mid-step;
//! 4. `viscosity`: velocity gradient → shear rate → viscosity μ_i at xⁿ;
//! 5. `predictor`: implicit viscous step with body force → u* ([`crate::viscous`]);
//!    x* = xⁿ + Δt u*;
//! 6. `projection`: number density, free surface and PPE at x* ([`crate::ppe`]);
//! 7. `correction`: uⁿ⁺¹ = u* − Δt/ρ ∇p at x* (corrected gradient), collisions of
//!    pairs closer than 0.5 l0 that approach ([`crate::collision`]),
//!    xⁿ⁺¹ = xⁿ + Δt uⁿ⁺¹;
//! 8. `guards`: particle shifting, wall guard ([`crate::collision::wall_guard`]);
//! 9. `commit`: new state, periodic wrap, NaN and escape checks.

mod commit;
mod correction;
mod guards;
mod neighbours;
mod predictor;
mod projection;
mod viscosity;
mod wall_motion;

pub use commit::kinetic;

use crate::error::SimError;
use crate::operators::Stencil;
use crate::ppe::PpeInfo;
use crate::solver::Simulation;
use crate::step_info::{StepInfo, StepTimings};
use crate::vecn::Vector;
use crate::viscous::ViscousInfo;
use std::time::Instant;

/// What a step computes before it is committed to the particles.
struct NextState<const D: usize> {
    vel: Vec<Vector<D>>,
    pos: Vec<Vector<D>>,
    pressure: Vec<f64>,
    number_density: Vec<f64>,
    viscosity: Vec<f64>,
    shear_rate: Vec<f64>,
    free_surface: Vec<bool>,
    ppe: PpeInfo,
    viscous: ViscousInfo,
    list_rebuilt: bool,
}

impl<const D: usize> Simulation<D> {
    /// Advance one step.
    ///
    /// The step runs on a thread of rayon's pool: called from outside the pool, every
    /// parallel loop of the step (about 700 in a step of the peer benchmark, most of them
    /// in the CG iterations) would be a job handed to the pool and waited for, a futex
    /// wake-up and sleep each time; here that hand-over happens once per step.
    pub fn step(&mut self) -> Result<StepInfo, SimError> {
        if rayon::current_thread_index().is_some() {
            self.step_in_pool()
        } else {
            rayon::scope(|_| self.step_in_pool())
        }
    }

    fn step_in_pool(&mut self) -> Result<StepInfo, SimError> {
        let t_start = Instant::now();
        let mut tm = StepTimings::default();
        let dt = self.next_dt();
        let mut work = std::mem::take(&mut self.work);
        let next = self.advance(dt, &mut work, &mut tm);
        self.work = work;
        let next = next?;
        let (ppe, visc, list_rebuilt) = (next.ppe, next.viscous, next.list_rebuilt);
        let surface_particles = next.free_surface.iter().filter(|&&s| s).count();
        self.commit(next, dt);
        self.check()?;
        let (ke, vmax) = kinetic(&self.particles, self.consts.l0);
        tm.rest_s = (t_start.elapsed().as_secs_f64() - tm.total()).max(0.0);
        Ok(StepInfo {
            step: self.step,
            time_s: self.time_s,
            dt_s: dt,
            ppe_unknowns: ppe.unknowns,
            ppe_iterations: ppe.iterations,
            ppe_residual: ppe.residual,
            viscous_iterations: visc.iterations,
            viscous_residual: visc.residual,
            kinetic_energy_j: ke,
            max_speed_m_s: vmax,
            surface_particles,
            list_rebuilt,
            timings: tm,
        })
    }

    /// The stages from xⁿ to the uncommitted state at tⁿ⁺¹.
    fn advance(
        &mut self,
        dt: f64,
        work: &mut crate::solver::StepWorkspace<D>,
        tm: &mut StepTimings,
    ) -> Result<NextState<D>, SimError> {
        let t = Instant::now();
        // Every operator pass at xⁿ and at x* visits the pairs within re: found once per
        // stage (at xⁿ with the list) instead of once per pass among the skin candidates.
        let re = self.consts.re_nd.max(self.consts.re_lap);
        let list_rebuilt = self.neighbours(work, re, dt);
        tm.neighbour_s = t.elapsed().as_secs_f64();
        self.move_walls(dt);
        if let Some(images) = self.symmetry.as_mut() {
            images.hide_behind(&self.particles.kind, &self.particles.pos);
        }
        let skin_st = Stencil {
            pos: &self.particles.pos,
            nl: &work.neighbours,
            domain: &self.domain,
            consts: &self.consts,
            skin: self.list_reach(),
        };
        let st = Stencil {
            nl: &work.pairs,
            skin: 0.0,
            ..skin_st
        };
        let (shear_rate, viscosity) = self.viscosity_field(&st);
        let pred = self.viscous_predictor(&st, &viscosity, dt, &mut work.solve)?;
        tm.assembly_s += pred.info.assembly_s;
        tm.viscous_s += pred.info.solve_s;
        let skin_st = Stencil {
            pos: &pred.x_star,
            ..skin_st
        };
        let st = skin_st.tightened(re, &mut work.pairs);
        let proj = self.pressure_projection(&st, &pred.u_star, dt, &mut work.solve)?;
        tm.assembly_s += proj.info.assembly_s;
        tm.ppe_s += proj.info.solve_s;
        let (mut vel, mut pos) = self.correction(&st, &proj.pressure, &pred, dt);
        self.shift_and_guard(&skin_st, &proj.free_surface, &mut pos, &mut vel, dt);
        Ok(NextState {
            vel,
            pos,
            pressure: proj.pressure,
            number_density: proj.number_density,
            viscosity,
            shear_rate,
            free_surface: proj.free_surface,
            ppe: proj.info,
            viscous: pred.info,
            list_rebuilt,
        })
    }
}
