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

/// Translation at constant speed after a linear ramp, stopping once the body has
/// travelled `stroke` metres (e.g. a cylinder lifted off a plate and then held).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stroke<const D: usize> {
    /// Direction of motion (normalised internally).
    pub direction: Vector<D>,
    /// Cruise speed (m/s, > 0).
    pub speed: f64,
    /// Ramp from rest to `speed` (s, ≥ 0).
    pub ramp_s: f64,
    /// Distance travelled before the body stops (m).
    pub stroke: f64,
}

impl<const D: usize> Stroke<D> {
    /// Distance travelled by time t (s).
    pub fn travel(&self, t: f64) -> f64 {
        let (v, r) = (self.speed, self.ramp_s.max(0.0));
        let s = if t <= 0.0 {
            0.0
        } else if t < r {
            0.5 * v * t * t / r
        } else {
            0.5 * v * r + v * (t - r)
        };
        s.min(self.stroke)
    }

    /// Time (s) at which the stroke is complete.
    pub fn end_s(&self) -> f64 {
        let r = self.ramp_s.max(0.0);
        if self.stroke <= 0.5 * self.speed * r {
            (2.0 * self.stroke * r / self.speed).sqrt()
        } else {
            r + (self.stroke - 0.5 * self.speed * r) / self.speed
        }
    }
}

impl<const D: usize> WallMotion<D> for Stroke<D> {
    fn velocity(&self, t: f64) -> Vector<D> {
        let n = crate::vecn::norm(&self.direction);
        if t <= 0.0 || t >= self.end_s() || n == 0.0 {
            return [0.0; D];
        }
        let v = if t < self.ramp_s {
            self.speed * t / self.ramp_s
        } else {
            self.speed
        };
        crate::vecn::scale(&self.direction, v / n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stroke_stops_after_its_distance() {
        let s = Stroke::<3> {
            direction: [0.0, 0.0, 2.0],
            speed: 0.5,
            ramp_s: 0.02,
            stroke: 0.1,
        };
        // 0.005 m during the ramp, then 0.095 m at 0.5 m/s: 0.02 + 0.19 s.
        assert!((s.end_s() - 0.21).abs() < 1e-12);
        assert!((s.travel(0.01) - 0.00125).abs() < 1e-12);
        assert_eq!(s.velocity(0.1), [0.0, 0.0, 0.5]);
        assert_eq!(s.velocity(0.3), [0.0; 3]);
        // Integrating the velocity gives the travel.
        let n = 21_000;
        let dt = 0.3 / n as f64;
        let x: f64 = (0..n)
            .map(|k| s.velocity((k as f64 + 0.5) * dt)[2] * dt)
            .sum();
        assert!((x - 0.1).abs() < 1e-4, "{x}");
    }
}
