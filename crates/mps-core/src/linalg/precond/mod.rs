//! Preconditioners of the CG solve ([`crate::linalg::cg()`]): the diagonal ([`Jacobi`]) and
//! the two-level balancing operator over an aggregation coarse space ([`TwoLevel`], with
//! [`Aggregates`] and [`CoarseSpace`]).
//!
//! A CG iteration makes two parallel passes over the rows. The second one updates x and
//! r, applies M⁻¹ and forms the reductions rᵀz and rᵀr; how that is fused depends on the
//! preconditioner (Jacobi does all of it chunk by chunk in one pass; the two-level
//! operator needs the whole new r before its coarse solve), so it is the
//! [`Preconditioner::update`] hook of the trait and the CG loop itself stays one.

mod aggregates;
mod coarse;
mod jacobi;
mod two_level;

pub use aggregates::Aggregates;
pub use coarse::CoarseSpace;
pub use jacobi::Jacobi;
pub use two_level::TwoLevel;

/// The vectors of the second pass of a CG iteration: x += αp, r −= αq, z = M⁻¹ r.
pub struct Update<'a> {
    /// Step length α = rᵀz / pᵀAp.
    pub alpha: f64,
    /// Search direction p.
    pub p: &'a [f64],
    /// q = A p.
    pub q: &'a [f64],
    /// Iterate x (updated).
    pub x: &'a mut [f64],
    /// Residual r (updated).
    pub r: &'a mut [f64],
    /// Preconditioned residual z (overwritten with M⁻¹ r).
    pub z: &'a mut [f64],
}

/// A symmetric positive definite preconditioner M of a CG solve, set up for one matrix.
pub trait Preconditioner {
    /// z = M⁻¹ r.
    fn apply(&mut self, r: &[f64], z: &mut [f64]);

    /// The second pass of a CG iteration: x += αp, r −= αq, then z = M⁻¹ r with the new
    /// r; returns (rᵀz, rᵀr) of the new r and z, each summed over fixed chunks of
    /// [`crate::linalg::CHUNK`] rows in chunk order (thread-count independent).
    fn update(&mut self, u: Update<'_>) -> (f64, f64);
}
