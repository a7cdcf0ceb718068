//! # mps-core
//!
//! A generic Moving Particle Semi-implicit (MPS) solver core in 2-D and 3-D (const
//! generic dimension `D`): structure-of-arrays particles, cell-linked-list neighbours,
//! MPS operators (number density, corrected gradient, higher-order Laplacian, strain
//! rate), an implicit viscous step with per-particle viscosity, a pressure Poisson
//! equation solved by two-level preconditioned CG, free surfaces, walls (fixed, moving,
//! no-slip / free-slip), particle shifting, adaptive time stepping and I/O (VTU/PVD, CSV,
//! checkpoints). It knows nothing about cement: materials enter through the
//! [`rheology::Rheology`] trait.
//!
//! Units are SI throughout.
#![warn(missing_docs)]
// Loops over the `D` components of small fixed-size vectors read best with an index.
#![allow(clippy::needless_range_loop)]

pub mod boundary;
pub mod cases;
pub mod collision;
pub mod divergence_penalty;
pub mod domain;
pub mod error;
pub mod free_surface;
pub mod grid;
pub mod io;
pub mod kernel;
pub mod lattice;
pub mod linalg;
pub mod mirror;
pub mod moment_laplacian;
pub mod moment_stress;
pub mod operators;
pub mod params;
pub mod particles;
pub mod ppe;
pub mod rheology;
pub mod run_summary;
pub mod runner;
pub mod shifting;
pub mod solver;
pub mod stencil;
pub mod step;
pub mod step_info;
pub mod symmetry;
pub mod vecn;
pub mod viscous;
pub mod viscous_stress;

pub use error::SimError;
pub use params::SolverParams;
pub use particles::{Kind, Particles};
pub use solver::Simulation;
