//! Geometry builders on the particle lattice: blocks of fluid and layered walls.
//!
//! Convention: particles sit at cell centres, x = origin + (i + ½) l0. A wall surface at
//! x = x_w therefore has its first wall layer at x_w − ½ l0 and the adjacent fluid layer
//! at x_w + ½ l0. The first `wall_layers` layers behind a wall surface are wall
//! particles (pressure solved); the next `dummy_layers` are dummies (number density only).
//! Each wall/dummy particle records its distance behind the wall surface
//! (`Particles::wall_distance`), used by the no-slip velocity mirror.

use crate::particles::{Kind, Particles};
use crate::vecn::Vector;

/// Add fluid particles at the cell centres of the box [lo, hi] (m); returns how many.
pub fn fill_box<const D: usize>(
    p: &mut Particles<D>,
    lo: Vector<D>,
    hi: Vector<D>,
    l0: f64,
    density: f64,
) -> usize {
    let mut counts = [0usize; D];
    for k in 0..D {
        counts[k] = ((hi[k] - lo[k]) / l0 + 1e-9).floor() as usize;
    }
    let total: usize = counts.iter().product();
    for mut c in 0..total {
        let mut x = [0.0; D];
        for k in 0..D {
            x[k] = lo[k] + ((c % counts[k]) as f64 + 0.5) * l0;
            c /= counts[k];
        }
        p.push(x, Kind::Fluid, density);
    }
    total
}

/// An open-top rectangular tank (2-D: bottom + two sides; 3-D: bottom + four sides).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tank<const D: usize> {
    /// Inner lower corner (m): the wall surfaces pass through it.
    pub lo: Vector<D>,
    /// Inner extent along each axis (m); the last axis is the wall height.
    pub size: Vector<D>,
    /// Wall-particle layers (default 2).
    pub wall_layers: usize,
    /// Dummy layers behind them (default 2).
    pub dummy_layers: usize,
}

impl<const D: usize> Tank<D> {
    /// Add the tank's wall and dummy particles; returns how many.
    pub fn build(&self, p: &mut Particles<D>, l0: f64, density: f64) -> usize {
        let layers = (self.wall_layers + self.dummy_layers) as i64;
        let mut n_in = [0i64; D];
        for k in 0..D {
            n_in[k] = (self.size[k] / l0 + 1e-9).floor() as i64;
        }
        // Index ranges: horizontal axes −layers..n_in+layers, vertical −layers..n_in.
        let mut lo_i = [0i64; D];
        let mut hi_i = [0i64; D];
        for k in 0..D {
            lo_i[k] = -layers;
            hi_i[k] = if k == D - 1 {
                n_in[k]
            } else {
                n_in[k] + layers
            };
        }
        let mut idx = lo_i;
        let mut added = 0;
        loop {
            // Depth behind the nearest wall surface (0 = inside the tank).
            let mut depth = 0i64;
            for k in 0..D {
                let d = if idx[k] < 0 {
                    -idx[k]
                } else if k < D - 1 && idx[k] >= n_in[k] {
                    idx[k] - n_in[k] + 1
                } else {
                    0
                };
                depth = depth.max(d);
            }
            if depth > 0 {
                let kind = if depth as usize <= self.wall_layers {
                    Kind::Wall
                } else {
                    Kind::Dummy
                };
                let mut x = [0.0; D];
                for k in 0..D {
                    x[k] = self.lo[k] + (idx[k] as f64 + 0.5) * l0;
                }
                let slot = p.push(x, kind, density);
                p.wall_distance[slot] = (depth as f64 - 0.5) * l0;
                added += 1;
            }
            let mut k = 0;
            loop {
                if k == D {
                    return added;
                }
                idx[k] += 1;
                if idx[k] >= hi_i[k] {
                    idx[k] = lo_i[k];
                    k += 1;
                } else {
                    break;
                }
            }
        }
    }
}

/// Horizontal wall slab (normal along the last axis) spanning `lo..lo+size` in the other
/// axes, with its surface at height `surface` (m), facing up (`up = true`, layers below
/// the surface) or down (layers above).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slab<const D: usize> {
    /// Lower corner in the tangential axes (m; the last component is ignored).
    pub lo: Vector<D>,
    /// Extent in the tangential axes (m; the last component is ignored).
    pub size: Vector<D>,
    /// Height of the wall surface (m).
    pub surface: f64,
    /// True if the fluid is above the slab.
    pub up: bool,
    /// Wall-particle layers.
    pub wall_layers: usize,
    /// Dummy layers behind them.
    pub dummy_layers: usize,
}

impl<const D: usize> Slab<D> {
    /// Add the slab's particles; returns how many.
    pub fn build(&self, p: &mut Particles<D>, l0: f64, density: f64) -> usize {
        let mut counts = [1usize; D];
        for k in 0..D - 1 {
            counts[k] = (self.size[k] / l0 + 1e-9).floor() as usize;
        }
        let per_layer: usize = counts.iter().product();
        let mut added = 0;
        for layer in 0..self.wall_layers + self.dummy_layers {
            let kind = if layer < self.wall_layers {
                Kind::Wall
            } else {
                Kind::Dummy
            };
            let offset = (layer as f64 + 0.5) * l0;
            let z = if self.up {
                self.surface - offset
            } else {
                self.surface + offset
            };
            for mut c in 0..per_layer {
                let mut x = [0.0; D];
                for k in 0..D - 1 {
                    x[k] = self.lo[k] + ((c % counts[k]) as f64 + 0.5) * l0;
                    c /= counts[k];
                }
                x[D - 1] = z;
                let slot = p.push(x, kind, density);
                p.wall_distance[slot] = offset;
                added += 1;
            }
        }
        added
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn peer_tank_particle_count_matches_mps_basic() {
        // MPS-Basic's dam break at l0 = 2.5 mm: 20,301 fluid + 3,564 wall/dummy = 23,865.
        let l0 = 0.0025;
        let mut p = Particles::<2>::new();
        let nf = fill_box(&mut p, [0.0, 0.0], [101.0 * l0, 201.0 * l0], l0, 1000.0);
        let nw = Tank {
            lo: [0.0, 0.0],
            size: [401.0 * l0, 241.0 * l0],
            wall_layers: 2,
            dummy_layers: 2,
        }
        .build(&mut p, l0, 1000.0);
        assert_eq!(nf, 20_301);
        assert_eq!(nf + nw, 23_865);
        assert_eq!(p.count(Kind::Wall) + p.count(Kind::Dummy), 3_564);
    }
}
