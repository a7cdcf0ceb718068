//! Linear algebra: block-CSR matrices ([`csr`]), block matrices stored by their
//! rank-one pairs ([`pair_matrix`], the viscous stress operator's), the [`Operator`]
//! trait both implement, one preconditioned conjugate-gradient loop
//! ([`cg()`](cg::cg)) generic over the operator and its [`Preconditioner`] (Jacobi, or
//! two-level with an aggregation coarse space, [`precond`]), the same loop for several
//! right-hand sides with one CSR pass ([`lockstep`]), and the assemble-and-solve path
//! shared by the PPE and the viscous step ([`system`]).
//!
//! A leaf module: it imports nothing from the rest of the crate (aggregates are built
//! from plain coordinates). All reductions are sums of per-chunk partial sums in chunk
//! order, so results are bit-identical for any number of rayon threads.

pub mod cg;
pub mod csr;
pub mod lockstep;
pub mod operator;
pub mod pair_matrix;
pub mod precond;
pub mod system;
#[cfg(test)]
mod test_matrices;

pub use cg::{cg, CgInfo, CgParams, CgWorkspace, SolverError};
pub use csr::{dot, CsrBlock, CsrMatrix, CHUNK};
pub(crate) use csr::{grow_by_eighth, refill_blocks};
pub use lockstep::{cg_lockstep, System, MAX_SYSTEMS};
pub use operator::{product, Operator};
pub use pair_matrix::{NodeWriter, PairMatrix};
pub use precond::{Aggregates, Jacobi, Preconditioner, TwoLevel};
pub use system::{Preconditioners, RowMap, SolveWorkspace};
