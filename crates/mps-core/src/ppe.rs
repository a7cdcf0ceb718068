//! The pressure Poisson equation (PPE): assembly and solve.
//!
//! For every unknown particle i (fluid or wall, not on the free surface, walls only if a
//! fluid particle is within the Laplacian radius):
//!
//!   ⟨∇²p⟩_i − α ρ_i/Δt² p_i = β (ρ_i/Δt) ⟨∇·u*⟩_i + γ (ρ_i/Δt²)(n0 − n*_i)/n0
//!
//! evaluated on the predicted configuration x* (β = 0, γ = 0.2 is Koshizuka's
//! number-density source as in MPS-Basic; β = 1 with small γ is the Tanaka & Masunaga
//! 2010 mixed source; α the artificial compressibility). Free-surface
//! particles and walls far from the fluid are Dirichlet p = 0; dummy particles do not
//! take part. With ⟨∇²p⟩_i = Σ_j a_ij (p_j − p_i) the matrix −(Laplacian) + α ρ/Δt² is
//! symmetric positive definite, solved by preconditioned CG (Jacobi with the two-level
//! coarse correction of [`crate::coarse`] by default) warm-started from the
//! previous pressure.

use crate::operators::{LaplacianCoef, Stencil};
use crate::params::PpeParams;
use crate::particles::Kind;
use crate::sparse::{pcg_in, pcg_two_level, CgInfo, CgParams, Coarse, SolveWorkspace, SolverError};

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
pub fn solve<const D: usize>(
    st: &Stencil<D>,
    input: &PpeInput,
    params: &PpeParams,
    pressure: &mut [f64],
    work: &mut SolveWorkspace,
) -> Result<PpeInfo, SolverError> {
    let t0 = std::time::Instant::now();
    let n = st.len();
    let coef = LaplacianCoef::new::<D>(params.laplacian, st.consts);
    let re = coef.radius();
    let n0 = st.consts.n0;
    let dt = input.dt;
    // Which particles are unknowns.
    let is_unknown: Vec<bool> = {
        use rayon::prelude::*;
        (0..n)
            .into_par_iter()
            .with_min_len(crate::operators::MIN_LEN)
            .map(|i| match input.kind[i] {
                Kind::Dummy => false,
                _ if input.free_surface[i] => false,
                Kind::Fluid => true,
                Kind::Wall => {
                    let mut near = false;
                    st.pairs(i, re, |j, _, _| near |= input.kind[j] == Kind::Fluid);
                    near
                }
            })
            .collect()
    };
    let mut slot_of: Vec<u32> = Vec::new();
    let mut unknown_of = vec![u32::MAX; n];
    for i in 0..n {
        if is_unknown[i] {
            unknown_of[i] = slot_of.len() as u32;
            slot_of.push(i as u32);
        }
    }
    let m = slot_of.len();
    let SolveWorkspace {
        matrix,
        cg,
        aggregates,
    } = work;
    matrix.assemble(m, |row, out| {
        let i = slot_of[row] as usize;
        let mut diag = params.compressibility * input.density[i] / (dt * dt);
        out.push((row as u32, 0.0));
        st.pairs(i, re, |j, _, r| {
            if input.kind[j] == Kind::Dummy {
                return;
            }
            let a = coef.at(r);
            diag += a;
            if unknown_of[j] != u32::MAX {
                out.push((unknown_of[j], -a));
            }
        });
        out[0].1 = diag;
    });
    let rhs: Vec<f64> = slot_of
        .iter()
        .map(|&i| {
            let i = i as usize;
            let rho = input.density[i];
            let s = params.divergence_weight * rho / dt * input.divergence[i]
                + params.density_weight * rho / (dt * dt) * (n0 - input.number_density[i]) / n0;
            -s
        })
        .collect();
    let mut x: Vec<f64> = slot_of.iter().map(|&i| pressure[i as usize]).collect();
    let assembly_s = t0.elapsed().as_secs_f64();
    let t1 = std::time::Instant::now();
    let cg_params = CgParams {
        rel_tol: params.rel_tol,
        max_iter: params.max_iter,
        precond: params.precond,
    };
    let info: CgInfo = if params.coarse_cell > 0.0 {
        let h = params.coarse_cell * st.consts.l0;
        aggregates.by_cells(m, |row| st.pos[slot_of[row] as usize], h);
        pcg_two_level(
            matrix,
            &rhs,
            &mut x,
            &cg_params,
            cg,
            Coarse::Build(aggregates),
        )?
    } else {
        pcg_in(matrix, &rhs, &mut x, &cg_params, cg)?
    };
    pressure.iter_mut().for_each(|p| *p = 0.0);
    for (row, &i) in slot_of.iter().enumerate() {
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
