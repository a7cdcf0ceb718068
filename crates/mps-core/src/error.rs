//! Typed errors of a simulation run.

use crate::linalg::SolverError;
use crate::params::ParamError;
use thiserror::Error;

/// Why a simulation stopped.
#[derive(Debug, Error)]
pub enum SimError {
    /// A parameter is out of range.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The case cannot be set up (e.g. no fluid particles).
    #[error("invalid setup: {0}")]
    Setup(String),
    /// A linear solve failed.
    #[error("{which} solve failed at step {step}, t = {time_s:.6} s: {source}")]
    Solver {
        /// `PPE` or `viscous`.
        which: &'static str,
        /// Step number.
        step: u64,
        /// Simulation time (s).
        time_s: f64,
        /// Solver error.
        source: SolverError,
    },
    /// NaN or infinity appeared.
    #[error("non-finite {quantity} at step {step}, t = {time_s:.6} s, particle id {particle}")]
    NonFinite {
        /// Which quantity.
        quantity: &'static str,
        /// Step.
        step: u64,
        /// Time (s).
        time_s: f64,
        /// Particle creation id.
        particle: u32,
    },
    /// A particle left the domain.
    #[error("particle id {particle} left the domain at step {step}, t = {time_s:.6} s, position {position:?} m")]
    Escaped {
        /// Step.
        step: u64,
        /// Time (s).
        time_s: f64,
        /// Particle creation id.
        particle: u32,
        /// Position (m).
        position: Vec<f64>,
    },
    /// File output failed.
    #[error("I/O error on {path}: {source}")]
    Io {
        /// File.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
}
