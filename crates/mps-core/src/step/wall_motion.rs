//! Stage: wall particles take their prescribed velocity.

use crate::particles::Kind;
use crate::solver::Simulation;
use crate::vecn::Vector;

impl<const D: usize> Simulation<D> {
    /// Give every wall and dummy particle the velocity of its body at mid-step
    /// tⁿ + Δt/2 (zero for the static walls, body 0).
    pub(super) fn move_walls(&mut self, dt: f64) {
        let t_mid = self.time_s + 0.5 * dt;
        let wall_vel: Vec<Vector<D>> = self.motions.iter().map(|m| m.velocity(t_mid)).collect();
        let p = &mut self.particles;
        for i in 0..p.len() {
            if p.kind[i] != Kind::Fluid {
                p.vel[i] = match p.body[i] {
                    0 => [0.0; D],
                    b => wall_vel[b as usize - 1],
                };
            }
        }
    }
}
