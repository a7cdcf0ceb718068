//! A running simulation: its state, construction and time-step size. The step itself
//! is a sequence of named stages in [`crate::step`].

use crate::boundary::WallMotion;
use crate::domain::Domain;
use crate::error::SimError;
use crate::grid::{CellGrid, NeighbourList};
use crate::kernel::LatticeConstants;
use crate::linalg::SolveWorkspace;
use crate::mirror::MirrorPlane;
use crate::operators::{self, Stencil, MIN_LEN};
use crate::params::{SolverParams, WallSlip};
use crate::particles::{Kind, Particles};
use crate::rheology::Rheology;
use crate::symmetry::PressureImages;
use crate::vecn::{norm, norm2, Vector};
use rayon::prelude::*;

/// Neighbour-list skin (multiple of l0) covering the predictor displacement. With the
/// Courant number 0.2 a particle moves at most 0.2 l0 per step; a pair missed by the skin
/// would have to close more than 0.3 l0 in one step and sits at r ≥ re − 0.1 l0, where
/// w(r) ≤ 0.05: a negligible weight. (0.3 l0 keeps the 3-D list at 56 instead of 80
/// neighbours, inside the 1 KiB/particle budget.)
pub const SKIN: f64 = 0.3;

/// A running simulation: built by [`Simulation::new`] (plus [`Simulation::with_body_slip`]
/// for per-body wall conditions), advanced by [`Simulation::step`], read through its
/// accessors. The fields are visible to the step's stages only.
pub struct Simulation<const D: usize> {
    /// Particle state.
    pub(crate) particles: Particles<D>,
    /// Computational domain.
    pub(crate) domain: Domain<D>,
    /// Solver parameters (validated by `new`).
    pub(crate) params: SolverParams,
    /// Lattice constants n0, λ, ...
    pub(crate) consts: LatticeConstants,
    /// Viscosity law.
    pub(crate) rheology: Box<dyn Rheology>,
    /// Wall motions; wall particles with body id b ≥ 1 follow `motions[b − 1]`.
    pub(crate) motions: Vec<Box<dyn WallMotion<D>>>,
    /// Wall condition per wall body (index = body id; 0 = static walls).
    pub(crate) body_slip: Vec<WallSlip>,
    /// Symmetry planes mirrored by the viscous stress operator ([`crate::mirror`]).
    pub(crate) mirror_planes: Vec<MirrorPlane<D>>,
    /// Symmetry planes of the whole problem, mirrored by the pressure passes
    /// ([`crate::symmetry`]; None: the walls behind them act as walls).
    pub(crate) symmetry: Option<PressureImages<D>>,
    /// Simulation time (s).
    pub(crate) time_s: f64,
    /// Steps taken.
    pub(crate) step: u64,
    pub(crate) gravity: Vector<D>,
    pub(crate) work: StepWorkspace<D>,
}

/// Storage kept from step to step (neighbour lists; one matrix and CG vectors, used by the
/// viscous step and then the PPE) so that a step allocates, and page-faults, nothing for
/// them once the sizes have settled. Not part of the state: results do not depend on it (bit-identical).
#[derive(Clone, Debug, Default)]
pub(crate) struct StepWorkspace<const D: usize> {
    pub(crate) neighbours: NeighbourList,
    /// Where the particles were when `neighbours` was built (empty: no valid list). The
    /// list is reused while every particle stays within the Verlet margin of its anchor.
    pub(crate) anchor: Vec<Vector<D>>,
    /// The pairs within the operators' radius at the positions of the current stage
    /// (xⁿ, then x*), filtered from `neighbours` ([`Stencil::tightened`]).
    pub(crate) pairs: NeighbourList,
    pub(crate) solve: SolveWorkspace,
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
        let consts =
            LatticeConstants::new::<D>(l0, params.re_nd_factor * l0, params.re_lap_factor() * l0);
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
            mirror_planes: Vec::new(),
            symmetry: None,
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

    /// Set the wall condition of each wall body (index = body id, 0 = the static walls;
    /// one entry per body, `motions.len() + 1`). Without it every body has
    /// `params.wall_slip`.
    pub fn with_body_slip(mut self, body_slip: Vec<WallSlip>) -> Result<Self, SimError> {
        if body_slip.len() != self.motions.len() + 1 {
            return Err(SimError::Setup(format!(
                "{} wall conditions given for {} wall bodies",
                body_slip.len(),
                self.motions.len() + 1
            )));
        }
        self.body_slip = body_slip;
        Ok(self)
    }

    /// Declare symmetry planes (axis-aligned, mutually orthogonal): the viscous stress
    /// operator couples the fluid to its exact mirror images across them
    /// ([`crate::mirror`]; the Laplacian operator,
    /// whose free-slip condition ∂u/∂n = 0 is already the mirror's for the tangential
    /// components, does not use them).
    pub fn with_mirror_planes(mut self, planes: Vec<MirrorPlane<D>>) -> Self {
        self.mirror_planes = planes;
        self
    }

    /// Declare planes about which the whole problem is mirror symmetric (axis-aligned,
    /// mutually orthogonal, parallel to gravity): the pressure passes take the particles'
    /// images across them and ignore the wall and dummy particles behind them
    /// ([`crate::symmetry`]). Independent of [`Simulation::with_mirror_planes`], which
    /// sets what the viscous stress operator mirrors.
    pub fn with_symmetry_planes(mut self, planes: Vec<MirrorPlane<D>>) -> Result<Self, SimError> {
        if planes.is_empty() {
            self.symmetry = None;
            return Ok(self);
        }
        let g = self.gravity;
        for p in &planes {
            let axis = (0..D).filter(|&k| p.normal[k].abs() == 1.0).count();
            if axis != 1 {
                return Err(SimError::Setup(format!(
                    "symmetry plane normal {:?} is not a coordinate axis",
                    p.normal
                )));
            }
            let gn: f64 = (0..D).map(|k| g[k] * p.normal[k]).sum();
            if gn != 0.0 {
                return Err(SimError::Setup(format!(
                    "symmetry plane normal {:?} has gravity {gn} m/s2 along it: the pressure \
                     is not mirror symmetric about a plane under a normal body force",
                    p.normal
                )));
            }
        }
        for (a, p) in planes.iter().enumerate() {
            if planes[..a]
                .iter()
                .any(|q| q.normal.map(f64::abs) == p.normal.map(f64::abs))
            {
                return Err(SimError::Setup(format!(
                    "two symmetry planes with normal {:?}: they must be orthogonal",
                    p.normal
                )));
            }
        }
        self.symmetry = Some(PressureImages::new(&planes));
        Ok(self)
    }

    /// Body acceleration (m/s²).
    pub fn gravity(&self) -> Vector<D> {
        self.gravity
    }

    /// Particle state.
    pub fn particles(&self) -> &Particles<D> {
        &self.particles
    }

    /// Particle state, for models that act on the particles between steps (settling,
    /// phase changes). Slots, kinds and wall bodies must stay consistent with the walls
    /// the simulation was built with.
    pub fn particles_mut(&mut self) -> &mut Particles<D> {
        // The caller may move or swap particles: the next step rebuilds the list.
        self.work.anchor.clear();
        &mut self.particles
    }

    /// Computational domain.
    pub fn domain(&self) -> &Domain<D> {
        &self.domain
    }

    /// Solver parameters.
    pub fn params(&self) -> &SolverParams {
        &self.params
    }

    /// Lattice constants n0, λ, ...
    pub fn consts(&self) -> &LatticeConstants {
        &self.consts
    }

    /// Viscosity law.
    pub fn rheology(&self) -> &dyn Rheology {
        &*self.rheology
    }

    /// Wall motions; wall particles with body id b ≥ 1 follow `motions()[b − 1]`.
    pub fn motions(&self) -> &[Box<dyn WallMotion<D>>] {
        &self.motions
    }

    /// Wall condition per wall body (index = body id; 0 = static walls).
    pub fn body_slip(&self) -> &[WallSlip] {
        &self.body_slip
    }

    /// Simulation time (s).
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.step
    }

    /// Continue from a saved state (a checkpoint): particles, step count and time.
    pub fn resume(&mut self, particles: Particles<D>, steps: u64, time_s: f64) {
        self.particles = particles;
        self.step = steps;
        self.time_s = time_s;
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
}
