//! The semi-implicit time step.
//!
//! One step from (xⁿ, uⁿ):
//! 1. Δt from the Courant number (no viscous limit: viscosity is implicit);
//! 2. neighbour grid and list at xⁿ with a skin (particles reordered by cell every
//!    `reorder_interval` steps);
//! 3. velocity gradient → shear rate → viscosity μ_i at xⁿ;
//! 4. implicit viscous step with body force → u* ([`crate::viscous`]); predictor
//!    x* = xⁿ + Δt u*;
//! 5. number density, free surface and PPE at x* ([`crate::ppe`]);
//! 6. uⁿ⁺¹ = u* − Δt/ρ ∇p at x* (corrected gradient by default), xⁿ⁺¹ = xⁿ + Δt uⁿ⁺¹;
//!    moving walls advance with their prescribed velocity;
//!    pairs closer than 0.5 l0 that approach collide inelastically ([`crate::collision`]);
//! 7. particle shifting; wall guard ([`crate::collision::wall_guard`]); periodic wrap;
//!    NaN and escape checks.

use crate::boundary::WallMotion;
use crate::collision;
use crate::domain::Domain;
use crate::error::SimError;
use crate::free_surface;
use crate::grid::{CellGrid, NeighbourList};
use crate::kernel::LatticeConstants;
use crate::linalg::SolveWorkspace;
use crate::operators::{self, Stencil, MIN_LEN};
use crate::params::{GradientKind, GradientReference, SolverParams, WallSlip, WallViscosityModel};
use crate::particles::{Kind, Particles};
use crate::ppe::{self, PpeInput};
use crate::rheology::Rheology;
use crate::shifting;
use crate::step_info::{StepInfo, StepTimings};
use crate::vecn::{norm, norm2, Vector};
use crate::viscous::{self, ViscousInput};
use rayon::prelude::*;
use std::time::Instant;

/// Neighbour-list skin (multiple of l0) covering the predictor displacement. With the
/// Courant number 0.2 a particle moves at most 0.2 l0 per step; a pair missed by the skin
/// would have to close more than 0.3 l0 in one step and sits at r ≥ re − 0.1 l0, where
/// w(r) ≤ 0.05: a negligible weight. (0.3 l0 keeps the 3-D list at 56 instead of 80
/// neighbours, inside the 1 KiB/particle budget.)
pub const SKIN: f64 = 0.3;

/// A running simulation.
pub struct Simulation<const D: usize> {
    /// Particle state.
    pub particles: Particles<D>,
    /// Computational domain.
    pub domain: Domain<D>,
    /// Solver parameters.
    pub params: SolverParams,
    /// Lattice constants n0, λ, ...
    pub consts: LatticeConstants,
    /// Viscosity law.
    pub rheology: Box<dyn Rheology>,
    /// Wall motions; wall particles with body id b ≥ 1 follow `motions[b − 1]`.
    pub motions: Vec<Box<dyn WallMotion<D>>>,
    /// Wall condition per wall body (index = body id; 0 = static walls). Defaults to
    /// `params.wall_slip` for every body; a case may change entries after `new`.
    pub body_slip: Vec<WallSlip>,
    /// Simulation time (s).
    pub time_s: f64,
    /// Steps taken.
    pub step: u64,
    gravity: Vector<D>,
    work: StepWorkspace,
}

/// Storage kept from step to step (neighbour list; one matrix and CG vectors, used by the
/// viscous step and then the PPE) so that a step allocates, and page-faults, nothing for
/// them once the sizes have settled. Not part of the state: results do not depend on it (bit-identical).
#[derive(Clone, Debug, Default)]
struct StepWorkspace {
    neighbours: NeighbourList,
    solve: SolveWorkspace,
}

impl<const D: usize> Simulation<D> {
    /// Validate and build. Fails on bad parameters or an empty fluid.
    pub fn new(
        particles: Particles<D>,
        domain: Domain<D>,
        params: SolverParams,
        rheology: Box<dyn Rheology>,
        motions: Vec<Box<dyn WallMotion<D>>>,
    ) -> Result<Self, SimError> {
        params.validate(D)?;
        if particles.count(Kind::Fluid) == 0 {
            return Err(SimError::Setup("no fluid particles".into()));
        }
        let l0 = params.spacing;
        for k in 0..D {
            if domain.extent(k) < l0 {
                return Err(SimError::Setup(format!(
                    "spacing {l0} m is larger than the domain extent {} m along axis {k}",
                    domain.extent(k)
                )));
            }
        }
        let consts = LatticeConstants::new::<D>(
            l0,
            params.re_nd_factor * l0,
            params.re_lap_factor_for(D) * l0,
        );
        if let Some(a) = domain.periodic {
            let need = 2.0 * consts.re_nd.max(consts.re_lap) + l0;
            if domain.extent(a) < need {
                return Err(SimError::Setup(format!(
                    "periodic length {} m along axis {a} must be at least {need} m (2 re + l0)",
                    domain.extent(a)
                )));
            }
        }
        for (i, &b) in particles.body.iter().enumerate() {
            if b as usize > motions.len() {
                return Err(SimError::Setup(format!(
                    "particle {i} follows wall body {b}, but only {} motions are given",
                    motions.len()
                )));
            }
        }
        for (i, x) in particles.pos.iter().enumerate() {
            if !domain.contains(x) {
                return Err(SimError::Setup(format!(
                    "particle {i} at {x:?} m starts outside the domain"
                )));
            }
        }
        for (i, &rho) in particles.density.iter().enumerate() {
            if !(rho > 0.0 && rho.is_finite()) {
                return Err(SimError::Setup(format!(
                    "particle {i} has density {rho} kg/m3: must be > 0"
                )));
            }
        }
        let gravity = params.gravity_vec::<D>();
        let body_slip = vec![params.wall_slip; motions.len() + 1];
        let mut sim = Self {
            body_slip,
            particles,
            domain,
            params,
            consts,
            rheology,
            motions,
            time_s: 0.0,
            step: 0,
            gravity,
            work: StepWorkspace::default(),
        };
        let n = sim.number_density_now();
        sim.particles.number_density = n;
        Ok(sim)
    }

    /// Body acceleration (m/s²).
    pub fn gravity(&self) -> Vector<D> {
        self.gravity
    }

    fn number_density_now(&self) -> Vec<f64> {
        let r = self.consts.re_nd.max(self.consts.re_lap);
        let grid = CellGrid::build(&self.particles.pos, &self.domain, r);
        let nl = NeighbourList::build(&self.particles.pos, &self.domain, &grid, r);
        let st = Stencil {
            pos: &self.particles.pos,
            nl: &nl,
            domain: &self.domain,
            consts: &self.consts,
            skin: 0.0,
        };
        operators::number_density(&st)
    }

    /// The time step the next step will use (s).
    pub fn next_dt(&self) -> f64 {
        if let Some(dt) = self.params.fixed_dt {
            return dt;
        }
        let p = &self.particles;
        let vmax = (0..p.len())
            .into_par_iter()
            .with_min_len(MIN_LEN)
            .map(|i| norm2(&p.vel[i]))
            .reduce(|| 0.0, f64::max)
            .sqrt();
        let l0 = self.consts.l0;
        let c = self.params.courant;
        let g = norm(&self.gravity);
        let cap = self.params.max_dt.unwrap_or(if g > 0.0 {
            self.params.gravity_courant * (l0 / g).sqrt()
        } else {
            1e-3
        });
        if vmax > 0.0 {
            (c * l0 / vmax).min(cap)
        } else {
            cap
        }
    }

    /// Pressure gradient on `st` with the configured model (fluid particles; zero on
    /// walls and dummies). Dummies do not enter.
    fn pressure_gradient(
        &self,
        st: &Stencil<D>,
        pressure: &[f64],
        pref: GradientReference,
    ) -> Vec<Vector<D>> {
        let kind = &self.particles.kind;
        let not_dummy = |j: usize| kind[j] != Kind::Dummy;
        let is_fluid = |i: usize| kind[i] == Kind::Fluid;
        let reference = |i: usize| match pref {
            GradientReference::Own => pressure[i],
            GradientReference::NeighbourMin => {
                let mut m = pressure[i];
                st.pairs(i, st.consts.re_nd, |j, _, _| {
                    if not_dummy(j) {
                        m = m.min(pressure[j]);
                    }
                });
                m
            }
        };
        let corr = match self.params.gradient.kind {
            GradientKind::Corrected => {
                Some(operators::correction_matrices_for(st, not_dummy, is_fluid))
            }
            GradientKind::Standard => None,
        };
        operators::gradient(
            st,
            pressure,
            corr.as_deref(),
            not_dummy,
            reference,
            is_fluid,
        )
    }

    /// The pressure force per unit mass −∇p/ρ on `st` (fluid particles), for the
    /// incremental predictor: the correction's own operator, so the two balance where
    /// the viscous step does not act. (Measured alternatives, docs/decisions.md: the
    /// particle's own pressure as reference left a μ = 200 Pa·s column 13 % below
    /// hydrostatic at the wall; a neighbour average of the force made the Poiseuille
    /// error worse and did not cure the closed-channel instability at w/l0 = 80.)
    fn pressure_accel(&self, st: &Stencil<D>, pressure: &[f64]) -> Vec<Vector<D>> {
        let rho = &self.particles.density;
        let mut a = self.pressure_gradient(st, pressure, self.params.gradient.reference);
        for (i, v) in a.iter_mut().enumerate() {
            for x in v.iter_mut() {
                *x = if rho[i] > 0.0 { -*x / rho[i] } else { 0.0 };
            }
        }
        a
    }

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
        let mut tm = StepTimings::default();
        let t_start = Instant::now();
        let dt = self.next_dt();
        let l0 = self.consts.l0;
        // The list is built once at xⁿ with a skin that covers the predictor move, and
        // reused (distances recomputed, filtered by re) at x* and xⁿ⁺¹.
        let radius = self.consts.re_nd.max(self.consts.re_lap) + SKIN * l0;

        // 2. Neighbours (+ periodic reordering for locality).
        let t = Instant::now();
        let mut grid = CellGrid::build(&self.particles.pos, &self.domain, radius);
        let ri = self.params.reorder_interval;
        if ri > 0 && self.step.is_multiple_of(ri) {
            let order = grid.cell_order();
            self.particles.permute(&order);
            grid = CellGrid::build(&self.particles.pos, &self.domain, radius);
        }
        let skin = SKIN * l0;
        // Walls and dummies with no fluid in the surrounding cells take no part in this
        // step (no fluid within the list radius, so no PPE row, no wall term): they get
        // an empty list, and their number density reads 0.
        let kind = &self.particles.kind;
        let active = grid.near(|j| kind[j] == Kind::Fluid);
        let mut work = std::mem::take(&mut self.work);
        work.neighbours.rebuild(
            &self.particles.pos,
            &self.domain,
            &grid,
            radius,
            self.consts.re_nd + skin,
            Some(&active),
        );
        let nl = &work.neighbours;
        tm.neighbour_s = t.elapsed().as_secs_f64();

        // Prescribed wall velocities at mid-step.
        let t_mid = self.time_s + 0.5 * dt;
        let wall_vel: Vec<Vector<D>> = self.motions.iter().map(|m| m.velocity(t_mid)).collect();
        {
            let p = &mut self.particles;
            for i in 0..p.len() {
                if p.kind[i] != Kind::Fluid {
                    p.vel[i] = match p.body[i] {
                        0 => [0.0; D],
                        b => wall_vel[b as usize - 1],
                    };
                }
            }
        }

        let t_ops = Instant::now();
        let p = &self.particles;
        let st = Stencil {
            pos: &p.pos,
            nl,
            domain: &self.domain,
            consts: &self.consts,
            skin,
        };
        let not_dummy = |j: usize| p.kind[j] != Kind::Dummy;
        let is_fluid = |i: usize| p.kind[i] == Kind::Fluid;
        // 3. Shear rate and viscosity at xⁿ.
        let newtonian = self.rheology.is_newtonian();
        let gamma: Vec<f64> = if newtonian {
            vec![0.0; p.len()]
        } else {
            // Shear rate from fluid and no-slip wall neighbours (free-slip walls and
            // dummies are left out), a wall particle with its own wall velocity.
            let slip = &self.body_slip;
            let no_slip_wall =
                |j: usize| p.kind[j] == Kind::Wall && slip[p.body[j] as usize] == WallSlip::NoSlip;
            let include = |j: usize| p.kind[j] == Kind::Fluid || no_slip_wall(j);
            let corr_g = operators::correction_matrices_for(&st, include, is_fluid);
            let u = |_: usize, j: usize| p.vel[j];
            let g = operators::velocity_gradient(&st, u, &corr_g, include, is_fluid);
            g.iter().map(operators::shear_rate).collect()
        };
        let time = self.time_s;
        let rheo = &*self.rheology;
        let mu: Vec<f64> = (0..p.len())
            .into_par_iter()
            .with_min_len(MIN_LEN)
            .map(|i| {
                if p.kind[i] == Kind::Fluid {
                    rheo.viscosity(gamma[i], p.phase[i], time)
                } else {
                    0.0
                }
            })
            .collect();
        // Incremental projection: the previous pressure force −∇pⁿ/ρ at xⁿ (same
        // gradient operator as the correction below), given to the viscous predictor and
        // taken out again after it.
        let pressure_accel: Option<Vec<Vector<D>>> = (self.params.viscous.incremental_pressure
            && mu.iter().any(|&m| m > 0.0))
        .then(|| self.pressure_accel(&st, &p.pressure));
        tm.rest_s += t_ops.elapsed().as_secs_f64();

        // Wall model: the rheology at the wall shear rate.
        let phase = &p.phase;
        let wall_shear_mu = move |i: usize, g: f64| rheo.viscosity(g, phase[i], time);
        let wall_mu: Option<&viscous::WallViscosityFn> = (!newtonian
            && self.params.viscous.wall_viscosity == WallViscosityModel::WallShear)
            .then_some(&wall_shear_mu);

        // 4. Implicit viscous step with body force at xⁿ → u*.
        let (u_star, vinfo) = viscous::solve(
            &st,
            &ViscousInput {
                kind: &p.kind,
                density: &p.density,
                viscosity: &mu,
                velocity: &p.vel,
                gravity: self.gravity,
                accel: pressure_accel.as_deref(),
                dt,
                wall_distance: &p.wall_distance,
                body: &p.body,
                body_slip: &self.body_slip,
                wall_viscosity: wall_mu,
            },
            &self.params.viscous,
            &mut work.solve,
        )
        .map_err(|e| SimError::Solver {
            which: "viscous",
            step: self.step,
            time_s: self.time_s,
            source: e,
        })?;
        tm.assembly_s += vinfo.assembly_s;
        tm.viscous_s += vinfo.solve_s;
        let mut u_star = u_star;
        if let Some(a) = &pressure_accel {
            for i in 0..p.len() {
                if p.kind[i] == Kind::Fluid {
                    for k in 0..D {
                        u_star[i][k] -= dt * a[i][k];
                    }
                }
            }
        }
        // Freed before the PPE, the step's memory peak.
        drop(pressure_accel);

        // Predictor x* = xⁿ + Δt u* (walls move with their prescribed velocity).
        let t = Instant::now();
        let x_star: Vec<Vector<D>> = p
            .pos
            .iter()
            .zip(&u_star)
            .map(|(x, u)| {
                let mut y = *x;
                for k in 0..D {
                    y[k] += dt * u[k];
                }
                y
            })
            .collect();
        let st = Stencil { pos: &x_star, ..st };
        // 5. Number density, free surface and PPE at x*.
        let n = operators::number_density(&st);
        let surface = free_surface::detect(&st, &n, &self.params.free_surface, not_dummy);
        let div = operators::divergence(&st, &u_star, |_| true, not_dummy);
        tm.rest_s += t.elapsed().as_secs_f64();
        let mut pressure = p.pressure.clone();
        let pinfo = ppe::solve(
            &st,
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
            &mut work.solve,
        )
        .map_err(|e| SimError::Solver {
            which: "PPE",
            step: self.step,
            time_s: self.time_s,
            source: e,
        })?;
        tm.assembly_s += pinfo.assembly_s;
        tm.ppe_s += pinfo.solve_s;
        drop(div);

        // 6. Pressure gradient at x* and correction.
        let t = Instant::now();
        if self.params.ppe.clamp_negative {
            pressure.iter_mut().for_each(|v| *v = v.max(0.0));
        }
        let grad = self.pressure_gradient(&st, &pressure, self.params.gradient.reference);
        let mut new_vel = u_star.clone();
        for i in 0..p.len() {
            if p.kind[i] == Kind::Fluid {
                let f = dt / p.density[i];
                for k in 0..D {
                    new_vel[i][k] -= f * grad[i][k];
                }
            }
        }
        if self.params.collision.enabled {
            new_vel = collision::apply(&st, &p.kind, &p.density, &new_vel, &self.params.collision);
        }
        // xⁿ⁺¹ = x* + Δt (uⁿ⁺¹ − u*) = xⁿ + Δt uⁿ⁺¹.
        let mut new_pos = x_star.clone();
        for i in 0..p.len() {
            if p.kind[i] == Kind::Fluid {
                for k in 0..D {
                    new_pos[i][k] += dt * (new_vel[i][k] - u_star[i][k]);
                }
            }
        }
        // 7. Shifting at xⁿ⁺¹.
        if self.params.shifting.enabled {
            let st_new = Stencil {
                pos: &new_pos,
                ..st
            };
            let shift = shifting::displacements(
                &st_new,
                &p.kind,
                &surface,
                &new_vel,
                dt,
                &self.params.shifting,
            );
            for (x, d) in new_pos.iter_mut().zip(&shift) {
                for k in 0..D {
                    x[k] += d[k];
                }
            }
        }
        if self.params.collision.enabled && self.params.collision.wall_gap >= 0.0 {
            let st_new = Stencil {
                pos: &new_pos,
                ..st
            };
            let fixes = collision::wall_guard(
                &st_new,
                &p.kind,
                &p.wall_distance,
                &new_vel,
                &self.params.collision,
            );
            for (i, f) in fixes.into_iter().enumerate() {
                if let Some((x, u)) = f {
                    new_pos[i] = x;
                    new_vel[i] = u;
                }
            }
        }
        let surface_count = surface.iter().filter(|&&s| s).count();
        self.work = work;
        // Commit.
        let p = &mut self.particles;
        p.vel = new_vel;
        p.pos = new_pos;
        p.pressure = pressure;
        p.number_density = n;
        p.viscosity = mu;
        p.shear_rate = gamma;
        p.free_surface = surface;
        self.step += 1;
        self.time_s += dt;
        for x in p.pos.iter_mut() {
            self.domain.wrap(x);
        }
        // Checks: NaN and escape.
        for i in 0..p.len() {
            let bad = |q: &'static str| SimError::NonFinite {
                quantity: q,
                step: self.step,
                time_s: self.time_s,
                particle: p.id[i],
            };
            if p.pos[i].iter().any(|v| !v.is_finite()) {
                return Err(bad("position"));
            }
            if p.vel[i].iter().any(|v| !v.is_finite()) {
                return Err(bad("velocity"));
            }
            if !p.pressure[i].is_finite() {
                return Err(bad("pressure"));
            }
            if !self.domain.contains(&p.pos[i]) {
                return Err(SimError::Escaped {
                    step: self.step,
                    time_s: self.time_s,
                    particle: p.id[i],
                    position: p.pos[i].to_vec(),
                });
            }
        }
        let (ke, vmax) = kinetic(p, l0);
        tm.rest_s += t.elapsed().as_secs_f64();
        let total = t_start.elapsed().as_secs_f64();
        tm.rest_s += (total - tm.total()).max(0.0);
        Ok(StepInfo {
            step: self.step,
            time_s: self.time_s,
            dt_s: dt,
            ppe_unknowns: pinfo.unknowns,
            ppe_iterations: pinfo.iterations,
            ppe_residual: pinfo.residual,
            viscous_iterations: vinfo.iterations,
            viscous_residual: vinfo.residual,
            kinetic_energy_j: ke,
            max_speed_m_s: vmax,
            surface_particles: surface_count,
            timings: tm,
        })
    }
}

/// Kinetic energy Σ ½ ρ l0^d |u|² (fixed-order chunked sum) and the largest speed of the
/// fluid.
pub fn kinetic<const D: usize>(p: &Particles<D>, l0: f64) -> (f64, f64) {
    let vol = l0.powi(D as i32);
    let parts: Vec<(f64, f64)> = (0..p.len())
        .collect::<Vec<_>>()
        .par_chunks(crate::linalg::CHUNK)
        .map(|c| {
            let mut e = 0.0;
            let mut v: f64 = 0.0;
            for &i in c {
                if p.kind[i] == Kind::Fluid {
                    let s2 = norm2(&p.vel[i]);
                    e += 0.5 * p.density[i] * vol * s2;
                    v = v.max(s2);
                }
            }
            (e, v)
        })
        .collect();
    let e = parts.iter().map(|x| x.0).sum();
    let v = parts.iter().fold(0.0f64, |a, x| a.max(x.1)).sqrt();
    (e, v)
}
