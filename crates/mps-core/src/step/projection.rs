//! Stage: the pressure projection at x* (number density, free surface, PPE).

use crate::error::SimError;
use crate::free_surface;
use crate::linalg::SolveWorkspace;
use crate::operators::{self, Stencil};
use crate::particles::Kind;
use crate::ppe::{self, PpeInfo, PpeInput};
use crate::solver::Simulation;
use crate::vecn::Vector;

/// The pressure at tⁿ⁺¹ and what the projection found at x*.
pub(super) struct Projection {
    /// Pressure (Pa), clamped at zero if `ppe.clamp_negative`.
    pub pressure: Vec<f64>,
    /// Number density n* at x*.
    pub number_density: Vec<f64>,
    /// Free-surface flags at x*.
    pub free_surface: Vec<bool>,
    /// The PPE solve.
    pub info: PpeInfo,
}

impl<const D: usize> Simulation<D> {
    /// Number density, free surface and the PPE at x* (`st` holds x*), starting from the
    /// previous pressure.
    pub(super) fn pressure_projection(
        &self,
        st: &Stencil<D>,
        u_star: &[Vector<D>],
        dt: f64,
        work: &mut SolveWorkspace,
    ) -> Result<Projection, SimError> {
        let p = &self.particles;
        let not_dummy = |j: usize| p.kind[j] != Kind::Dummy;
        let n = operators::number_density(st);
        let surface = free_surface::detect(st, &n, &self.params.free_surface, not_dummy);
        let div = operators::divergence(st, u_star, |_| true, not_dummy);
        let mut pressure = p.pressure.clone();
        let info = ppe::solve(
            st,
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
            work,
        )
        .map_err(|e| SimError::Solver {
            which: "PPE",
            step: self.step,
            time_s: self.time_s,
            source: e,
        })?;
        drop(div);
        if self.params.ppe.clamp_negative {
            pressure.iter_mut().for_each(|v| *v = v.max(0.0));
        }
        Ok(Projection {
            pressure,
            number_density: n,
            free_surface: surface,
            info,
        })
    }
}
