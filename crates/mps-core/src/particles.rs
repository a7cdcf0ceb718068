//! Structure-of-arrays particle storage.
//!
//! Every per-particle quantity lives in its own `Vec`, indexed by the particle's current
//! slot. Slots are permuted when particles are reordered by cell ([`Particles::permute`]);
//! `id` keeps the original creation index so that output can be matched across steps.

use crate::vecn::Vector;
use serde::{Deserialize, Serialize};

/// What a particle is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[repr(u8)]
pub enum Kind {
    /// Moves with the flow; unknown in the viscous step and the PPE.
    Fluid = 0,
    /// Wall particle: prescribed velocity, pressure solved in the PPE.
    Wall = 1,
    /// Dummy wall particle behind the wall layers: counts in the number density only.
    Dummy = 2,
}

impl Kind {
    /// Integer code used in output files (0 fluid, 1 wall, 2 dummy).
    pub fn code(self) -> u8 {
        self as u8
    }
    /// Inverse of [`Kind::code`].
    pub fn from_code(c: u8) -> Option<Kind> {
        match c {
            0 => Some(Kind::Fluid),
            1 => Some(Kind::Wall),
            2 => Some(Kind::Dummy),
            _ => None,
        }
    }
}

/// Particle arrays. All quantities SI.
#[derive(Clone, Debug, Default)]
pub struct Particles<const D: usize> {
    /// Creation index, stable under reordering.
    pub id: Vec<u32>,
    /// Position (m).
    pub pos: Vec<Vector<D>>,
    /// Velocity (m/s). For wall and dummy particles: the prescribed wall velocity.
    pub vel: Vec<Vector<D>>,
    /// Fluid / wall / dummy.
    pub kind: Vec<Kind>,
    /// Phase id (0 by default; the slurry layer uses it for water, cement, bentonite).
    pub phase: Vec<u8>,
    /// Moving-wall body id (0 = fixed; other ids index the simulation's wall motions).
    pub body: Vec<u16>,
    /// Particle density (kg/m³).
    pub density: Vec<f64>,
    /// Pressure (Pa).
    pub pressure: Vec<f64>,
    /// Particle number density with the number-density radius (dimensionless).
    pub number_density: Vec<f64>,
    /// Dynamic viscosity used in the last viscous step (Pa·s).
    pub viscosity: Vec<f64>,
    /// Shear-rate magnitude sqrt(2 D:D) (1/s).
    pub shear_rate: Vec<f64>,
    /// Wall and dummy particles: distance behind the wall surface (m), used to mirror
    /// the fluid velocity for no-slip; 0 for fluid particles (or unknown).
    pub wall_distance: Vec<f64>,
    /// True if the particle was on the free surface (p = 0) in the last PPE.
    pub free_surface: Vec<bool>,
}

impl<const D: usize> Particles<D> {
    /// Empty set.
    pub fn new() -> Self {
        Self {
            id: Vec::new(),
            pos: Vec::new(),
            vel: Vec::new(),
            kind: Vec::new(),
            phase: Vec::new(),
            body: Vec::new(),
            density: Vec::new(),
            pressure: Vec::new(),
            number_density: Vec::new(),
            viscosity: Vec::new(),
            shear_rate: Vec::new(),
            wall_distance: Vec::new(),
            free_surface: Vec::new(),
        }
    }

    /// Number of particles of all kinds.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True if there are no particles.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Append one particle at rest; returns its slot.
    pub fn push(&mut self, pos: Vector<D>, kind: Kind, density: f64) -> usize {
        let i = self.pos.len();
        self.id.push(i as u32);
        self.pos.push(pos);
        self.vel.push([0.0; D]);
        self.kind.push(kind);
        self.phase.push(0);
        self.body.push(0);
        self.density.push(density);
        self.pressure.push(0.0);
        self.number_density.push(0.0);
        self.viscosity.push(0.0);
        self.shear_rate.push(0.0);
        self.wall_distance.push(0.0);
        self.free_surface.push(false);
        i
    }

    /// Number of particles of one kind.
    pub fn count(&self, kind: Kind) -> usize {
        self.kind.iter().filter(|&&k| k == kind).count()
    }

    /// Reorder all arrays so that new slot `s` holds old slot `order[s]`.
    pub fn permute(&mut self, order: &[usize]) {
        assert_eq!(order.len(), self.len());
        fn apply<T: Copy>(v: &mut Vec<T>, order: &[usize]) {
            let n: Vec<T> = order.iter().map(|&o| v[o]).collect();
            *v = n;
        }
        apply(&mut self.id, order);
        apply(&mut self.pos, order);
        apply(&mut self.vel, order);
        apply(&mut self.kind, order);
        apply(&mut self.phase, order);
        apply(&mut self.body, order);
        apply(&mut self.density, order);
        apply(&mut self.pressure, order);
        apply(&mut self.number_density, order);
        apply(&mut self.viscosity, order);
        apply(&mut self.shear_rate, order);
        apply(&mut self.wall_distance, order);
        apply(&mut self.free_surface, order);
    }

    /// Slots sorted by creation id (for output in a stable order).
    pub fn slots_by_id(&self) -> Vec<usize> {
        let mut s: Vec<usize> = (0..self.len()).collect();
        s.sort_by_key(|&i| self.id[i]);
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permute_moves_every_field_together() {
        let mut p = Particles::<2>::new();
        p.push([0.0, 0.0], Kind::Fluid, 1000.0);
        p.push([1.0, 0.0], Kind::Wall, 1000.0);
        p.push([2.0, 0.0], Kind::Dummy, 1000.0);
        p.pressure[2] = 7.0;
        p.permute(&[2, 0, 1]);
        assert_eq!(p.id, vec![2, 0, 1]);
        assert_eq!(p.kind[0], Kind::Dummy);
        assert_eq!(p.pressure[0], 7.0);
        assert_eq!(p.pos[2], [1.0, 0.0]);
        assert_eq!(p.slots_by_id(), vec![1, 2, 0]);
    }
}
