//! The assemble-and-solve path shared by the PPE and the viscous step: a subset of the
//! particles as the rows ([`RowMap`]), one matrix assembled into reused storage, its
//! preconditioner (Jacobi, or two-level over aggregates of the rows' positions) and CG.

use super::cg::{cg, CgInfo, CgParams, CgWorkspace, SolverError};
use super::csr::CsrMatrix;
use super::lockstep::{cg_lockstep, System, MAX_SYSTEMS};
use super::operator::Operator;
use super::pair_matrix::{NodeWriter, PairMatrix};
use super::precond::{Aggregates, Jacobi, Preconditioner, TwoLevel};

/// The unknowns of a linear system as a subset of the particle slots: row r is slot
/// `slot(r)`, in increasing slot order.
#[derive(Clone, Debug, Default)]
pub struct RowMap {
    slot_of_row: Vec<u32>,
    row_of_slot: Vec<u32>,
}

impl RowMap {
    /// The slots 0..n with `keep(slot)`, in order.
    pub fn select(keep: &[bool]) -> Self {
        let mut m = Self {
            slot_of_row: Vec::new(),
            row_of_slot: vec![u32::MAX; keep.len()],
        };
        for (i, &k) in keep.iter().enumerate() {
            if k {
                m.row_of_slot[i] = m.slot_of_row.len() as u32;
                m.slot_of_row.push(i as u32);
            }
        }
        m
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.slot_of_row.len()
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.slot_of_row.is_empty()
    }

    /// Slot of row `row`.
    #[inline]
    pub fn slot(&self, row: usize) -> usize {
        self.slot_of_row[row] as usize
    }

    /// The slots of the rows, in row order.
    pub fn slots(&self) -> &[u32] {
        &self.slot_of_row
    }

    /// Row of slot `slot`, if it is one.
    #[inline]
    pub fn row(&self, slot: usize) -> Option<u32> {
        Some(self.row_of_slot[slot]).filter(|&r| r != u32::MAX)
    }

    /// `f(slot)` for every row, in row order.
    pub fn gather(&self, f: impl Fn(usize) -> f64) -> Vec<f64> {
        self.slot_of_row.iter().map(|&i| f(i as usize)).collect()
    }
}

/// Which storage the last assembly filled.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
enum Stored {
    #[default]
    Csr,
    Pairs,
}

/// Which preconditioner [`SolveWorkspace::precondition`] sets up.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
enum Active {
    #[default]
    Jacobi,
    TwoLevel,
}

impl Active {
    fn of(two_level: bool) -> Self {
        if two_level {
            Active::TwoLevel
        } else {
            Active::Jacobi
        }
    }
}

/// A matrix, its preconditioner and the CG vectors that a time loop keeps from one solve
/// to the next: the viscous step and the PPE of a step run one after the other and share
/// one, so a step allocates (and page-faults) nothing for them once the sizes have
/// settled, and holds one matrix at a time. Results do not depend on it.
///
/// Use: [`assemble`](Self::assemble) (a scalar CSR) or
/// [`assemble_pairs`](Self::assemble_pairs) (a [`PairMatrix`]), then
/// [`precondition`](Self::precondition), then one or more [`solve`](Self::solve)s with
/// that matrix. The two storages are kept apart, so a step that solves a pair system and
/// a CSR one reuses both.
#[derive(Clone, Debug, Default)]
pub struct SolveWorkspace {
    matrix: CsrMatrix,
    pairs: PairMatrix,
    stored: Stored,
    /// CG vectors of each right-hand side (one per velocity component).
    cg: [CgWorkspace; MAX_SYSTEMS],
    jacobi: Jacobi,
    two_level: TwoLevel,
    aggregates: Aggregates,
    active: Active,
}

impl SolveWorkspace {
    /// The matrix of the last [`assemble`](Self::assemble).
    pub fn matrix(&self) -> &CsrMatrix {
        &self.matrix
    }

    /// Assemble an `n`-row matrix into the reused storage ([`CsrMatrix::assemble`]).
    pub fn assemble(&mut self, n: usize, row: impl Fn(usize, &mut Vec<(u32, f64)>) + Sync) {
        self.matrix.assemble(n, row);
        self.stored = Stored::Csr;
    }

    /// Assemble a matrix of `group` interleaved rows per node into the reused storage
    /// ([`CsrMatrix::assemble_grouped`]).
    pub fn assemble_grouped(
        &mut self,
        n: usize,
        group: usize,
        rows: impl Fn(usize, &mut [Vec<(u32, f64)>]) + Sync,
    ) {
        self.matrix.assemble_grouped(n, group, rows);
        self.stored = Stored::Csr;
    }

    /// Assemble a [`PairMatrix`] of `nodes` nodes with `d` components each into the
    /// reused storage ([`PairMatrix::assemble`]).
    pub fn assemble_pairs(
        &mut self,
        nodes: usize,
        d: usize,
        fill: impl Fn(usize, &mut NodeWriter) + Sync,
    ) {
        self.pairs.assemble(nodes, d, fill);
        self.stored = Stored::Pairs;
    }

    /// Rows of the last assembled matrix.
    fn rows(&self) -> usize {
        match self.stored {
            Stored::Csr => self.matrix.n(),
            Stored::Pairs => self.pairs.n(),
        }
    }

    /// Jacobi, or two-level over the current aggregates, for the last assembled matrix.
    fn build_preconditioner(&mut self, two_level: bool) {
        self.active = Active::of(two_level);
        let Self {
            matrix,
            pairs,
            stored,
            jacobi,
            two_level: tl,
            aggregates,
            ..
        } = self;
        let mut set = Preconditioners {
            jacobi,
            two_level: tl,
            aggregates,
            two: two_level,
        };
        match stored {
            Stored::Csr => set.build(&*matrix),
            Stored::Pairs => set.build(&*pairs),
        }
    }

    /// Set up the preconditioner of the assembled matrix: with `coarse_cell = Some(h)`
    /// two-level over the cells of spacing h (m) of the rows' positions `pos(row)`,
    /// else Jacobi (`pos` unused).
    pub fn precondition<const D: usize>(
        &mut self,
        coarse_cell: Option<f64>,
        pos: impl Fn(usize) -> [f64; D] + Sync,
    ) {
        if let Some(h) = coarse_cell {
            self.aggregates.by_cells(self.rows(), pos, h);
        }
        self.build_preconditioner(coarse_cell.is_some());
    }

    /// Like [`precondition`](Self::precondition) for a matrix whose unknowns are `block`
    /// interleaved components of each node (unknown `block·node + k`, `pos(node)`): the
    /// coarse space aggregates each component separately
    /// ([`Aggregates::by_cells_blocked`]).
    pub fn precondition_blocked<const D: usize>(
        &mut self,
        coarse_cell: Option<f64>,
        block: usize,
        pos: impl Fn(usize) -> [f64; D] + Sync,
    ) {
        self.aggregate_blocked(coarse_cell, block, pos);
        self.build_preconditioner(coarse_cell.is_some());
    }

    /// The choice and aggregates of [`precondition_blocked`](Self::precondition_blocked)
    /// without the build, for [`solve_pairs_with`](Self::solve_pairs_with), which builds
    /// on its own operator.
    pub fn aggregate_blocked<const D: usize>(
        &mut self,
        coarse_cell: Option<f64>,
        block: usize,
        pos: impl Fn(usize) -> [f64; D] + Sync,
    ) {
        let n = self.rows();
        assert_eq!(n % block, 0, "rows not a multiple of the block");
        if let Some(h) = coarse_cell {
            self.aggregates.by_cells_blocked(n / block, block, pos, h);
        }
        self.active = Active::of(coarse_cell.is_some());
    }

    /// Solve A x = b with the assembled matrix and its preconditioner, starting from `x`.
    pub fn solve(
        &mut self,
        b: &[f64],
        x: &mut [f64],
        params: &CgParams,
    ) -> Result<CgInfo, SolverError> {
        let pairs = self.stored == Stored::Pairs;
        self.with_preconditioner(|a, pm, m, work| {
            if pairs {
                cg(pm, b, x, params, m, &mut work[0])
            } else {
                cg(a, b, x, params, m, &mut work[0])
            }
        })
    }

    /// Solve A xₖ = bₖ for up to [`MAX_SYSTEMS`] right-hand sides with the assembled
    /// matrix and its preconditioner, in lockstep ([`cg_lockstep`]: one matrix pass an
    /// iteration for all); each result is bit for bit that of [`solve`](Self::solve).
    pub fn solve_many(
        &mut self,
        bs: &[Vec<f64>],
        xs: &mut [Vec<f64>],
        params: &CgParams,
    ) -> Vec<Result<CgInfo, SolverError>> {
        assert_eq!(bs.len(), xs.len());
        assert_eq!(self.stored, Stored::Csr, "solve_many needs a CSR matrix");
        assert!(
            bs.len() <= MAX_SYSTEMS,
            "at most {MAX_SYSTEMS} right-hand sides"
        );
        self.with_preconditioner(|a, _, m, work| {
            let mut systems: Vec<System<'_>> = bs
                .iter()
                .zip(xs.iter_mut())
                .zip(work.iter_mut())
                .map(|((b, x), ws)| System { b, x, ws })
                .collect();
            cg_lockstep(a, &mut systems, params, m)
        })
    }

    /// Solve with an operator built on the assembled pair matrix (e.g. the matrix plus a
    /// matrix-free term): `run(pairs, preconditioners, CG vectors)` wraps the pair
    /// matrix, builds the preconditioner that [`aggregate_blocked`](Self::aggregate_blocked)
    /// chose on the wrapped operator ([`Preconditioners::build`]) and solves.
    pub fn solve_pairs_with(
        &mut self,
        run: impl FnOnce(
            &PairMatrix,
            &mut Preconditioners<'_>,
            &mut CgWorkspace,
        ) -> Result<CgInfo, SolverError>,
    ) -> Result<CgInfo, SolverError> {
        assert_eq!(
            self.stored,
            Stored::Pairs,
            "solve_pairs_with needs a pair matrix"
        );
        let Self {
            pairs,
            cg: work,
            jacobi,
            two_level,
            aggregates,
            active,
            ..
        } = self;
        let mut set = Preconditioners {
            jacobi,
            two_level,
            aggregates,
            two: *active == Active::TwoLevel,
        };
        run(pairs, &mut set, &mut work[0])
    }

    /// `f(CSR, pair matrix, preconditioner, CG vectors)` with the preconditioner that
    /// [`precondition`](Self::precondition) set up.
    fn with_preconditioner<R>(
        &mut self,
        f: impl FnOnce(
            &CsrMatrix,
            &PairMatrix,
            &mut dyn Preconditioner,
            &mut [CgWorkspace; MAX_SYSTEMS],
        ) -> R,
    ) -> R {
        let n = self.rows();
        let Self {
            matrix,
            pairs,
            cg: work,
            jacobi,
            two_level,
            active,
            ..
        } = self;
        let m: &mut dyn Preconditioner = match active {
            Active::Jacobi => {
                assert_eq!(jacobi.rows(), n, "precondition() not called");
                jacobi
            }
            Active::TwoLevel => two_level,
        };
        f(matrix, pairs, m, work)
    }
}

/// The preconditioners of a [`SolveWorkspace`], for [`SolveWorkspace::solve_pairs_with`]:
/// Jacobi or two-level, as [`SolveWorkspace::aggregate_blocked`] chose.
pub struct Preconditioners<'a> {
    jacobi: &'a mut Jacobi,
    two_level: &'a mut TwoLevel,
    aggregates: &'a Aggregates,
    two: bool,
}

impl Preconditioners<'_> {
    /// Set up the chosen preconditioner for the operator `a`.
    pub fn build<A: Operator>(&mut self, a: &A) {
        if self.two {
            self.two_level.build(a, self.aggregates);
        } else {
            self.jacobi.build(a);
        }
    }

    /// The preconditioner set up by the last [`build`](Self::build).
    pub fn get(&mut self) -> &mut dyn Preconditioner {
        if self.two {
            self.two_level
        } else {
            self.jacobi
        }
    }
}
