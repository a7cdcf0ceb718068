//! The pressure Poisson equation (PPE): assembly and solve.
//!
//! For every unknown particle i (fluid or wall, not on the free surface, walls only if a
//! fluid particle is within the Laplacian radius):
//!
//!   ⟨∇²p⟩_i − p_i/(c² Δt²) = β (ρ_i/Δt) ⟨∇·u*⟩_i + γ (ρ_i/Δt²)(n0 − n*_i)/n0
//!
//! evaluated on the predicted configuration x* (β = 0, γ = 0.2 is Koshizuka's
//! number-density source as in MPS-Basic; β = 1 with small γ is the Tanaka & Masunaga
//! 2010 mixed source; c the artificial sound speed, α ρ = 1/c²). Free-surface
//! particles and walls far from the fluid are Dirichlet p = 0; dummy particles do not
//! take part. With ⟨∇²p⟩_i = Σ_j a_ij (p_j − p_i) the matrix −(Laplacian) + 1/(c² Δt²) is
//! symmetric positive definite, solved by preconditioned CG (Jacobi with the two-level
//! coarse correction of [`crate::linalg::TwoLevel`] by default) warm-started from the
//! previous pressure.

use crate::linalg::{CgParams, RowMap, SolveWorkspace, SolverError};
use crate::operators::{LaplacianCoef, Stencil};
use crate::params::PpeParams;
use crate::particles::Kind;
use crate::symmetry::SymmetricPairs;
use rayon::prelude::*;

/// What the PPE solve did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PpeInfo {
    /// Number of unknowns.
    pub unknowns: usize,
    /// CG iterations.
    pub iterations: usize,
    /// Final relative residual.
    pub residual: f64,
    /// Assembly time (s).
    pub assembly_s: f64,
    /// Solve time (s).
    pub solve_s: f64,
}

/// Inputs of one PPE solve, all indexed by particle slot.
pub struct PpeInput<'a> {
    /// Particle kinds.
    pub kind: &'a [Kind],
    /// Densities (kg/m³).
    pub density: &'a [f64],
    /// Number densities at the current positions.
    pub number_density: &'a [f64],
    /// Free-surface flags.
    pub free_surface: &'a [bool],
    /// ⟨∇·u*⟩ (1/s).
    pub divergence: &'a [f64],
    /// Time step (s).
    pub dt: f64,
}

/// Assemble and solve; `pressure` holds the warm start on entry and the solution on exit
/// (0 on Dirichlet and dummy particles).
pub(crate) fn solve<const D: usize>(
    pairs: &SymmetricPairs<D>,
    input: &PpeInput,
    params: &PpeParams,
    pressure: &mut [f64],
    work: &mut SolveWorkspace,
) -> Result<PpeInfo, SolverError> {
    let t0 = std::time::Instant::now();
    let st = pairs.stencil();
    let coef = LaplacianCoef::new::<D>(params.laplacian, st.consts);
    let rows = unknowns(pairs, input, coef.radius());
    let m = rows.len();
    assemble(pairs, input, params, &coef, &rows, work);
    let rhs = source(st, input, params, &rows);
    let mut x = rows.gather(|i| pressure[i]);
    let assembly_s = t0.elapsed().as_secs_f64();
    let t1 = std::time::Instant::now();
    let coarse = params.coarse_cell.map(|c| c * st.consts.l0);
    work.precondition(coarse, |row| st.pos[rows.slot(row)]);
    let cg_params = CgParams {
        rel_tol: params.rel_tol,
        max_iter: params.max_iter,
    };
    let info = work.solve(&rhs, &mut x, &cg_params)?;
    pressure.iter_mut().for_each(|p| *p = 0.0);
    for (row, &i) in rows.slots().iter().enumerate() {
        pressure[i as usize] = x[row];
    }
    Ok(PpeInfo {
        unknowns: m,
        iterations: info.iterations,
        residual: info.residual,
        assembly_s,
        solve_s: t1.elapsed().as_secs_f64(),
    })
}

/// The unknowns: fluid and wall particles off the free surface, walls only with a fluid
/// neighbour within `re` and not hidden behind a symmetry plane.
fn unknowns<const D: usize>(pairs: &SymmetricPairs<D>, input: &PpeInput, re: f64) -> RowMap {
    let st = pairs.stencil();
    let is_unknown: Vec<bool> = (0..st.len())
        .into_par_iter()
        .with_min_len(crate::operators::MIN_LEN)
        .map(|i| match input.kind[i] {
            Kind::Dummy => false,
            _ if input.free_surface[i] || pairs.hidden(i) => false,
            Kind::Fluid => true,
            Kind::Wall => {
                let mut near = false;
                st.pairs(i, re, |j, _, _| near |= input.kind[j] == Kind::Fluid);
                near
            }
        })
        .collect();
    RowMap::select(&is_unknown)
}

/// The matrix −⟨∇²⟩ + 1/(c² Δt²) over the unknowns (Dirichlet neighbours only on the
/// diagonal, dummies left out; a particle's image of itself, p_i − p_i = 0, too).
fn assemble<const D: usize>(
    pairs: &SymmetricPairs<D>,
    input: &PpeInput,
    params: &PpeParams,
    coef: &LaplacianCoef,
    rows: &RowMap,
    work: &mut SolveWorkspace,
) {
    let (re, dt) = (coef.radius(), input.dt);
    work.assemble(rows.len(), |row, out| {
        let i = rows.slot(row);
        let mut diag = 1.0 / (params.sound_speed_m_s.powi(2) * dt * dt);
        out.push((row as u32, 0.0));
        pairs.each(i, re, |j, _, r, mask| {
            if input.kind[j] == Kind::Dummy || (mask != 0 && j == i) {
                return;
            }
            let a = coef.at(r);
            diag += a;
            if let Some(col) = rows.row(j) {
                out.push((col, -a));
            }
        });
        out[0].1 = diag;
    });
}

/// Right-hand side −(β (ρ/Δt)⟨∇·u*⟩ + γ (ρ/Δt²)(n0 − n*)/n0) of each unknown.
fn source<const D: usize>(
    st: &Stencil<D>,
    input: &PpeInput,
    params: &PpeParams,
    rows: &RowMap,
) -> Vec<f64> {
    let (n0, dt) = (st.consts.n0, input.dt);
    rows.gather(|i| {
        let rho = input.density[i];
        let s = params.divergence_weight * rho / dt * input.divergence[i]
            + params.density_weight * rho / (dt * dt) * (n0 - input.number_density[i]) / n0;
        -s
    })
}
