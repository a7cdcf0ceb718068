//! Stage: commit the new state and check it.

use super::NextState;
use crate::error::SimError;
use crate::particles::{Kind, Particles};
use crate::solver::Simulation;
use crate::vecn::norm2;
use rayon::prelude::*;

impl<const D: usize> Simulation<D> {
    /// Store the state at tⁿ⁺¹, advance the clock and wrap periodic positions.
    pub(super) fn commit(&mut self, next: NextState<D>, dt: f64) {
        let p = &mut self.particles;
        p.vel = next.vel;
        p.pos = next.pos;
        p.pressure = next.pressure;
        p.number_density = next.number_density;
        p.viscosity = next.viscosity;
        p.shear_rate = next.shear_rate;
        p.free_surface = next.free_surface;
        self.step += 1;
        self.time_s += dt;
        for x in p.pos.iter_mut() {
            self.domain.wrap(x);
        }
    }

    /// Refuse a state with a non-finite position, velocity or pressure, or a particle
    /// outside the domain.
    pub(super) fn check(&self) -> Result<(), SimError> {
        let p = &self.particles;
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
        Ok(())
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
