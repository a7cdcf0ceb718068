//! Wall motion: prescribed velocities of wall bodies.

use crate::vecn::Vector;

/// Prescribed velocity of a rigid wall body (translation only).
pub trait WallMotion<const D: usize>: Send + Sync {
    /// Velocity (m/s) at simulation time `time_s` (s).
    fn velocity(&self, time_s: f64) -> Vector<D>;
}

/// Constant velocity after a linear ramp from rest: v(t) = v · min(1, t/ramp), zero
/// before `start_s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RampedVelocity<const D: usize> {
    /// Final velocity (m/s).
    pub velocity: Vector<D>,
    /// Time at which motion starts (s).
    pub start_s: f64,
    /// Ramp duration (s); 0 = impulsive start.
    pub ramp_s: f64,
}

impl<const D: usize> WallMotion<D> for RampedVelocity<D> {
    fn velocity(&self, t: f64) -> Vector<D> {
        let f = if t < self.start_s {
            0.0
        } else if self.ramp_s <= 0.0 {
            1.0
        } else {
            ((t - self.start_s) / self.ramp_s).min(1.0)
        };
        crate::vecn::scale(&self.velocity, f)
    }
}
