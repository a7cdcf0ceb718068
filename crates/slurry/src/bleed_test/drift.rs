//! The settling step: solid particles drift relative to the mixture, water is displaced
//! upward by a conservative exchange with the site below.
//!
//! After every MPS step (Δt_sim) each solid particle i gets its drift velocity v_i from
//! the [`DriftLaw`] (the same [`crate::settling::StokesDrift`] as the 1-D model) with
//! its phase's settling particle, the water density as the fluid density, the rheology
//! at the material age of the middle of the step and the *local* solid fraction φ_i =
//! solid / all fluid particles within `fraction_radius_factor` l0 of it (itself
//! excluded, so a lone grain sees φ = 0). It accumulates the drift displacement
//! s_i += v_i Δt_phys, Δt_phys = S Δt_sim (physical time). Once |s_i| ≥ l0 the particle
//! trades places with the water particle on the next lattice site in the drift
//! direction (the fluid particle closest to x_i ∓ l0 e_z, within 0.5–1.5 l0 vertically
//! and within l0 horizontally, so a staggered row still counts): the two particles exchange phase, density and
//! accumulator (the solid keeps s_i − l0). Positions and velocities stay, so the MPS
//! mixture sees no disturbance and every phase's particle count (mass) is conserved
//! exactly; the swap *is* the displacement of the water by the settling solid (its
//! incompressible counterflow at the lattice scale). Movers are processed from the
//! bottom up (downward drift; top down for upward), so a stack of solids settles
//! together. A particle whose target site is solid, a wall or missing waits with
//! s_i capped at l0. Each particle moves at most one site per step; the step's largest
//! |v| Δt_phys / l0 is reported (it should stay below 1 for the drift to be resolved).

// Loops over the `D` components of small fixed-size vectors read best with an index.
#![allow(clippy::needless_range_loop)]

use super::config::{BleedTestConfig, WATER};
use crate::rheology::RheologyParams;
use crate::settling::{DriftLaw, LocalState};
use mps_core::particles::Kind;
use mps_core::solver::Simulation;

/// Statistics of one drift step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DriftStepStats {
    /// Solid–water exchanges made.
    pub swaps: usize,
    /// Movers that found no water on the target site.
    pub blocked: usize,
    /// Largest |v| Δt_phys / l0 of the step.
    pub max_step_fraction: f64,
    /// Largest |v| of the step (m/s).
    pub max_speed_m_s: f64,
}

/// The drift state: accumulated displacement per particle id.
#[derive(Clone, Debug, Default)]
pub struct DriftStepper {
    acc_by_id: Vec<f64>,
}

/// A dense cell grid over the fluid particles.
struct Grid<const D: usize> {
    lo: [f64; D],
    h: f64,
    dims: [usize; D],
    start: Vec<usize>,
    items: Vec<usize>,
}

impl<const D: usize> Grid<D> {
    fn build(pos: &[[f64; D]], slots: &[usize], h: f64) -> Self {
        let mut lo = [f64::INFINITY; D];
        let mut hi = [f64::NEG_INFINITY; D];
        for &s in slots {
            for k in 0..D {
                lo[k] = lo[k].min(pos[s][k]);
                hi[k] = hi[k].max(pos[s][k]);
            }
        }
        let mut dims = [1usize; D];
        for k in 0..D {
            dims[k] = (((hi[k] - lo[k]) / h).floor() as usize + 1).max(1);
        }
        let ncell: usize = dims.iter().product();
        let mut g = Self {
            lo,
            h,
            dims,
            start: vec![0; ncell + 1],
            items: vec![0; slots.len()],
        };
        let cells: Vec<usize> = slots.iter().map(|&s| g.cell_of(&pos[s])).collect();
        for &c in &cells {
            g.start[c + 1] += 1;
        }
        for c in 0..ncell {
            g.start[c + 1] += g.start[c];
        }
        let mut fill = g.start.clone();
        for (k, &c) in cells.iter().enumerate() {
            g.items[fill[c]] = slots[k];
            fill[c] += 1;
        }
        g
    }

    fn coord(&self, x: &[f64; D]) -> [i64; D] {
        let mut c = [0i64; D];
        for k in 0..D {
            c[k] =
                (((x[k] - self.lo[k]) / self.h).floor() as i64).clamp(0, self.dims[k] as i64 - 1);
        }
        c
    }

    fn cell_of(&self, x: &[f64; D]) -> usize {
        let c = self.coord(x);
        let mut idx = 0usize;
        for k in (0..D).rev() {
            idx = idx * self.dims[k] + c[k] as usize;
        }
        idx
    }

    /// Visit every slot in the cells within ±1 of the cell of `x`.
    fn around(&self, x: &[f64; D], mut f: impl FnMut(usize)) {
        let c = self.coord(x);
        let mut off = [-1i64; D];
        loop {
            let mut ok = true;
            let mut idx = 0usize;
            for k in (0..D).rev() {
                let v = c[k] + off[k];
                if v < 0 || v >= self.dims[k] as i64 {
                    ok = false;
                    break;
                }
                idx = idx * self.dims[k] + v as usize;
            }
            if ok {
                for &s in &self.items[self.start[idx]..self.start[idx + 1]] {
                    f(s);
                }
            }
            let mut k = 0;
            loop {
                if k == D {
                    return;
                }
                off[k] += 1;
                if off[k] > 1 {
                    off[k] = -1;
                    k += 1;
                } else {
                    break;
                }
            }
        }
    }
}

impl DriftStepper {
    /// A stepper for the particles of `sim` (all accumulators zero).
    pub fn new<const D: usize>(sim: &Simulation<D>) -> Self {
        let n = sim
            .particles
            .id
            .iter()
            .map(|&i| i as usize + 1)
            .max()
            .unwrap_or(0);
        Self {
            acc_by_id: vec![0.0; n],
        }
    }

    /// Accumulated drift displacement of particle `id` (m, positive downwards).
    pub fn accumulated_m(&self, id: u32) -> f64 {
        self.acc_by_id.get(id as usize).copied().unwrap_or(0.0)
    }

    /// One drift step over the physical time `dt_phys_s` with the rheology `params`
    /// (at material age `age_s`).
    pub fn apply<const D: usize>(
        &mut self,
        sim: &mut Simulation<D>,
        cfg: &BleedTestConfig,
        drift: &dyn DriftLaw,
        params: &RheologyParams,
        age_s: f64,
        dt_phys_s: f64,
    ) -> DriftStepStats {
        let l0 = sim.consts.l0;
        let r = cfg.fraction_radius_factor * l0;
        let r2 = r * r;
        let p = &sim.particles;
        let fluid: Vec<usize> = (0..p.len()).filter(|&i| p.kind[i] == Kind::Fluid).collect();
        let grid = Grid::<D>::build(&p.pos, &fluid, r);
        let rho_f = cfg.water_density_kg_m3;
        let weight = cfg.solids_buoyant_weight_n_m3();
        let mut stats = DriftStepStats::default();
        let mut movers: Vec<(usize, f64)> = Vec::new();
        for &i in &fluid {
            let Some(particle) = cfg.settling_particle(p.phase[i]) else {
                continue;
            };
            let (mut all, mut solid) = (0usize, 0usize);
            let xi = p.pos[i];
            grid.around(&xi, |j| {
                if j == i {
                    return;
                }
                let mut d2 = 0.0;
                for k in 0..D {
                    let d = p.pos[j][k] - xi[k];
                    d2 += d * d;
                }
                if d2 <= r2 {
                    all += 1;
                    if p.phase[j] != WATER {
                        solid += 1;
                    }
                }
            });
            let phi = if all > 0 {
                solid as f64 / all as f64
            } else {
                0.0
            };
            let local = LocalState {
                solid_fraction: phi,
                solids_buoyant_weight_n_m3: weight,
                age_s,
            };
            let v = drift.drift_velocity_m_s(&particle, rho_f, &local, params);
            let id = p.id[i] as usize;
            self.acc_by_id[id] += v * dt_phys_s;
            stats.max_speed_m_s = stats.max_speed_m_s.max(v.abs());
            if self.acc_by_id[id].abs() >= l0 {
                movers.push((i, xi[D - 1]));
            }
        }
        stats.max_step_fraction = stats.max_speed_m_s * dt_phys_s / l0;
        // Downward movers bottom-up, then upward movers top-down.
        type Movers = Vec<(usize, f64)>;
        let (mut down, mut up): (Movers, Movers) = movers
            .into_iter()
            .partition(|&(i, _)| self.acc_by_id[p.id[i] as usize] > 0.0);
        down.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        up.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        let p = &mut sim.particles;
        for (list, sign) in [(down, 1.0f64), (up, -1.0f64)] {
            for (i, _) in list {
                let xi = p.pos[i];
                let mut best: Option<(usize, f64)> = None;
                let mut target = xi;
                target[D - 1] -= sign * l0;
                grid.around(&target, |j| {
                    if p.phase[j] != WATER {
                        return;
                    }
                    let dz = sign * (xi[D - 1] - p.pos[j][D - 1]);
                    if !(0.5 * l0..=1.5 * l0).contains(&dz) {
                        return;
                    }
                    let mut h2 = 0.0;
                    for k in 0..D - 1 {
                        let d = p.pos[j][k] - xi[k];
                        h2 += d * d;
                    }
                    if h2 > l0 * l0 {
                        return;
                    }
                    let score = h2 + (dz - l0) * (dz - l0);
                    match best {
                        Some((_, s)) if s <= score => {}
                        _ => best = Some((j, score)),
                    }
                });
                let id_i = p.id[i] as usize;
                match best {
                    Some((j, _)) => {
                        let id_j = p.id[j] as usize;
                        p.phase[j] = p.phase[i];
                        p.density.swap(i, j);
                        p.phase[i] = WATER;
                        self.acc_by_id[id_j] = self.acc_by_id[id_i] - sign * l0;
                        self.acc_by_id[id_i] = 0.0;
                        stats.swaps += 1;
                    }
                    None => {
                        self.acc_by_id[id_i] = sign * l0;
                        stats.blocked += 1;
                    }
                }
            }
        }
        stats
    }
}
