//! The settling step: solid particles drift relative to the mixture, water is displaced
//! upward by a conservative exchange with the site below.
//!
//! **Material sites.** Every fluid particle keeps the lattice site it was created on
//! (site k = ⌊x_k / l0⌋, the column's lower inner corner at the origin) as its
//! *material site*: the MPS particle is a fixed parcel of the mixture, and the phases
//! move between parcels. The exchange and the local solid fraction are evaluated on
//! these sites, not on the current positions: in the bag at rest the mixture's only
//! motion is the solver's numerical compaction of the initial square lattice (the
//! whole 2-D column sinks by up to ≈ 1.9 l0 at l0 = 2.5 mm while its particles
//! rearrange), and on the current positions that rearrangement scrambles the rows —
//! a swap partner "below" may sit in the same material row, a solid is pushed into a
//! clear top row — which the physics (a mixture at rest) does not contain. The
//! bleeding measurement bins by the same material rows ([`super::measure`]).
//!
//! After every MPS step (Δt_sim) each solid particle i gets its drift velocity v_i from
//! the [`DriftLaw`] (the same [`crate::settling::StokesDrift`] as the 1-D model) with
//! its phase's settling particle, the water density as the fluid density, the rheology
//! at the material age of the middle of the step and the *local* solid fraction φ_i =
//! solid / all sites of its neighbourhood (itself excluded, so a lone grain sees φ = 0;
//! sites outside the column do not count): by default the material rows within ±3 of
//! its own across the section (`layer`, the 1-D model's horizontal average), or the
//! sites within `fraction_radius_factor` l0 of its site (`sphere`, noisier: see
//! [`FractionNeighbourhood`]). It accumulates
//! the drift displacement s_i += v_i Δt_phys, Δt_phys = S Δt_sim (physical time). Once
//! |s_i| ≥ l0 the particle trades phases with a water particle on the next site in the
//! drift direction: the site straight below (above for upward drift), else one of its
//! horizontal neighbours on that row (2 in 2-D, 4 in 3-D; the first water one in an
//! order rotated by the mover's site, so no side is preferred), provided that row is
//! below the packing limit φmax (the 1-D model's "room left" limit on the face flux).
//! The two particles
//! exchange phase, density and accumulator (the solid keeps s_i − l0). Positions and
//! velocities stay, so the MPS mixture sees no disturbance and every phase's particle
//! count (mass) is conserved exactly; the swap *is* the displacement of the water by
//! the settling solid (its incompressible counterflow at the lattice scale). Movers are
//! processed from the bottom row up (downward drift; top down for upward), so a stack
//! of solids settles together. A particle whose targets are all solid or outside the
//! column waits with s_i capped at l0. Each particle moves at most one site per step;
//! the step's largest |v| Δt_phys / l0 is reported (it should stay below 1 for the
//! drift to be resolved).

// Loops over the `D` components of small fixed-size vectors read best with an index.
#![allow(clippy::needless_range_loop)]

use super::config::{BleedTestConfig, FractionNeighbourhood, BENTONITE, CEMENT, WATER};
use crate::rheology::RheologyParams;
use crate::settling::{batch_flux_peak, godunov_batch_flux, DriftLaw, LocalState};
use mps_core::particles::{Kind, Particles};
use mps_core::solver::Simulation;

/// Statistics of one drift step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DriftStepStats {
    /// Solid–water exchanges made.
    pub swaps: usize,
    /// Movers that found no water on the target sites.
    pub blocked: usize,
    /// Largest |v| Δt_phys / l0 of the step.
    pub max_step_fraction: f64,
    /// Largest |v| of the step (m/s).
    pub max_speed_m_s: f64,
}

/// Grains that move this step, as (slot, site).
type Movers<const D: usize> = Vec<(usize, [usize; D])>;

/// What sets the drift of one site step.
struct SiteStep<'a> {
    cfg: &'a BleedTestConfig,
    drift: &'a dyn DriftLaw,
    params: &'a RheologyParams,
    /// Material age (s).
    age_s: f64,
    /// Physical time of the step (s).
    dt_phys_s: f64,
    /// Particle spacing (m).
    l0: f64,
}

/// Sites and solid grains per material row, and the packing limit a receiving row
/// must stay below.
struct RowRoom {
    sites: Vec<usize>,
    solid: Vec<usize>,
    max_packing_fraction: f64,
}

impl RowRoom {
    /// Row `row` is out of the lattice, or one more grain would put it above φmax.
    fn is_full(&self, row: i64) -> bool {
        row < 0
            || row >= self.sites.len() as i64
            || (self.solid[row as usize] + 1) as f64
                > self.max_packing_fraction * self.sites[row as usize] as f64
    }
}

/// The drift state: material sites and accumulated displacement per particle id.
#[derive(Clone, Debug)]
pub struct DriftStepper<const D: usize> {
    /// Accumulated drift displacement per particle id (m, positive downwards).
    acc_by_id: Vec<f64>,
    /// Material site of each fluid particle id (`None` for walls).
    site_by_id: Vec<Option<[usize; D]>>,
    /// Lattice dimensions (sites per axis).
    dims: [usize; D],
    /// Particle id on each site (row-major, the first axis fastest).
    id_at_site: Vec<u32>,
    /// Site offsets within the local-fraction radius (self excluded; `sphere`).
    offsets: Vec<[i64; D]>,
    /// Horizontal neighbour offsets (±1 along each horizontal axis): where a grain
    /// goes when the site straight below (above) holds no water.
    side: Vec<[i64; D]>,
    /// `row` neighbourhood (else `sphere`).
    by_row: bool,
    /// `row`: grains owed across the face below each row, per solid phase (cement,
    /// bentonite).
    face_acc: Vec<[f64; 2]>,
    /// Steps taken (rotates the choice of the grain that crosses a face).
    steps: u64,
}

impl<const D: usize> DriftStepper<D> {
    /// A stepper for the particles of `sim`, which must still be on their creation
    /// lattice (call it before the first step): the fluid particles' sites are read off
    /// their positions, all accumulators are zero. `fraction_radius_factor` is the
    /// radius of the local solid fraction in l0.
    pub fn new(
        sim: &Simulation<D>,
        neighbourhood: FractionNeighbourhood,
        fraction_radius_factor: f64,
    ) -> Self {
        let p = sim.particles();
        let l0 = sim.consts().l0;
        let n = p.id.iter().map(|&i| i as usize + 1).max().unwrap_or(0);
        let mut site_by_id = vec![None; n];
        let mut dims = [0usize; D];
        for i in 0..p.len() {
            if p.kind[i] != Kind::Fluid {
                continue;
            }
            let mut s = [0usize; D];
            for k in 0..D {
                s[k] = (p.pos[i][k] / l0).floor().max(0.0) as usize;
                dims[k] = dims[k].max(s[k] + 1);
            }
            site_by_id[p.id[i] as usize] = Some(s);
        }
        let nsites: usize = dims.iter().product();
        let mut id_at_site = vec![u32::MAX; nsites];
        for (id, s) in site_by_id.iter().enumerate() {
            if let Some(s) = s {
                id_at_site[Self::flat(&dims, s)] = id as u32;
            }
        }
        let r = fraction_radius_factor;
        let m = r.floor() as i64;
        let mut offsets = Vec::new();
        let mut off = [-m; D];
        loop {
            let d2: f64 = off.iter().map(|&o| (o * o) as f64).sum();
            if d2 > 0.0 && d2 <= r * r + 1e-9 {
                offsets.push(off);
            }
            let mut k = 0;
            loop {
                if k == D {
                    return Self {
                        acc_by_id: vec![0.0; n],
                        site_by_id,
                        dims,
                        id_at_site,
                        offsets,
                        side: Self::side_offsets(),
                        by_row: neighbourhood == FractionNeighbourhood::Row,
                        face_acc: vec![[0.0; 2]; dims[D - 1]],
                        steps: 0,
                    };
                }
                off[k] += 1;
                if off[k] > m {
                    off[k] = -m;
                    k += 1;
                } else {
                    break;
                }
            }
        }
    }

    fn flat(dims: &[usize; D], s: &[usize; D]) -> usize {
        let mut idx = 0usize;
        for k in (0..D).rev() {
            idx = idx * dims[k] + s[k];
        }
        idx
    }

    /// The site `s + off`, if it lies in the lattice.
    fn shifted(&self, s: &[usize; D], off: &[i64; D]) -> Option<[usize; D]> {
        let mut t = [0usize; D];
        for k in 0..D {
            let v = s[k] as i64 + off[k];
            if v < 0 || v >= self.dims[k] as i64 {
                return None;
            }
            t[k] = v as usize;
        }
        Some(t)
    }

    /// Current slot of every particle id (the core reorders particles by cell);
    /// `usize::MAX` for ids not present.
    fn index_of_id(&self, p: &Particles<D>) -> Vec<usize> {
        let mut index_of_id = vec![usize::MAX; self.acc_by_id.len()];
        for i in 0..p.len() {
            if let Some(slot) = index_of_id.get_mut(p.id[i] as usize) {
                *slot = i;
            }
        }
        index_of_id
    }

    /// Current slot of the particle on site `s`, if any (`id_at_site`, `dims`: the
    /// stepper's fields, passed apart so callers can borrow the rest mutably).
    fn index_at(
        id_at_site: &[u32],
        dims: &[usize; D],
        index_of_id: &[usize],
        s: &[usize; D],
    ) -> Option<usize> {
        let id = id_at_site[Self::flat(dims, s)];
        (id != u32::MAX)
            .then(|| index_of_id[id as usize])
            .filter(|&i| i != usize::MAX)
    }

    /// Sites and grains (cement, bentonite) per material row.
    fn row_counts(&self, p: &Particles<D>, index_of_id: &[usize]) -> (Vec<usize>, Vec<[usize; 2]>) {
        let nrows = self.dims[D - 1];
        let mut sites = vec![0usize; nrows];
        let mut grains = vec![[0usize; 2]; nrows];
        for (id, site) in self.site_by_id.iter().enumerate() {
            let Some(site) = site else { continue };
            let i = index_of_id[id];
            if i == usize::MAX {
                continue;
            }
            let r = site[D - 1];
            sites[r] += 1;
            match p.phase[i] {
                CEMENT => grains[r][0] += 1,
                BENTONITE => grains[r][1] += 1,
                _ => {}
            }
        }
        (sites, grains)
    }

    /// Accumulated drift displacement of particle `id` (m, positive downwards).
    pub fn accumulated_m(&self, id: u32) -> f64 {
        self.acc_by_id.get(id as usize).copied().unwrap_or(0.0)
    }

    /// Material site of particle `id` (`None` for a wall particle).
    pub fn site_of(&self, id: u32) -> Option<[usize; D]> {
        self.site_by_id.get(id as usize).copied().flatten()
    }

    /// Material row (site index along the vertical) of every particle id, `u32::MAX`
    /// for walls: the bins of the bleeding profile.
    pub fn rows_by_id(&self) -> Vec<u32> {
        self.site_by_id
            .iter()
            .map(|s| s.map_or(u32::MAX, |s| s[D - 1] as u32))
            .collect()
    }

    /// Number of material rows.
    pub fn rows(&self) -> usize {
        self.dims[D - 1]
    }

    /// One drift step over the physical time `dt_phys_s` with the rheology `params`
    /// (at material age `age_s`).
    pub fn apply(
        &mut self,
        sim: &mut Simulation<D>,
        cfg: &BleedTestConfig,
        drift: &dyn DriftLaw,
        params: &RheologyParams,
        age_s: f64,
        dt_phys_s: f64,
    ) -> DriftStepStats {
        self.steps += 1;
        if self.by_row {
            return self.apply_rows(sim, cfg, drift, params, age_s, dt_phys_s);
        }
        let l0 = sim.consts().l0;
        let index_of_id = self.index_of_id(sim.particles());
        let p = sim.particles_mut();
        let mut stats = DriftStepStats::default();
        // Solid and site counts per material row (the packing limit of the receiving
        // row).
        let (sites, grains) = self.row_counts(p, &index_of_id);
        let mut room = RowRoom {
            sites,
            solid: grains.iter().map(|g| g[0] + g[1]).collect(),
            max_packing_fraction: cfg.max_packing_fraction,
        };
        let step = SiteStep {
            cfg,
            drift,
            params,
            age_s,
            dt_phys_s,
            l0,
        };
        let movers = self.accumulate_drift(p, &index_of_id, &step, &mut stats);
        stats.max_step_fraction = stats.max_speed_m_s * dt_phys_s / l0;
        let (down, up) = self.ordered_movers(p, movers);
        for (list, sign) in [(down, 1.0f64), (up, -1.0f64)] {
            for (i, site) in list {
                self.move_grain(p, &index_of_id, &mut room, (i, site), sign, l0, &mut stats);
            }
        }
        stats
    }

    /// Add each grain's drift v Δt_phys (v from its local solid fraction) to its
    /// accumulator: the grains whose accumulator reached l0 move, as (index, site).
    fn accumulate_drift(
        &mut self,
        p: &Particles<D>,
        index_of_id: &[usize],
        step: &SiteStep,
        stats: &mut DriftStepStats,
    ) -> Movers<D> {
        let rho_f = step.cfg.water_density_kg_m3;
        let weight = step.cfg.solids_buoyant_weight_n_m3();
        let mut movers = Vec::new();
        for (id, site) in self.site_by_id.iter().enumerate() {
            let Some(site) = site else { continue };
            let i = index_of_id[id];
            if i == usize::MAX {
                continue;
            }
            let Some(particle) = step.cfg.settling_particle(p.phase[i]) else {
                continue;
            };
            let local = LocalState {
                solid_fraction: self.local_solid_fraction(p, index_of_id, site),
                solids_buoyant_weight_n_m3: weight,
                age_s: step.age_s,
            };
            let v = step
                .drift
                .drift_velocity_m_s(&particle, rho_f, &local, step.params);
            self.acc_by_id[id] += v * step.dt_phys_s;
            stats.max_speed_m_s = stats.max_speed_m_s.max(v.abs());
            if self.acc_by_id[id].abs() >= step.l0 {
                movers.push((i, *site));
            }
        }
        movers
    }

    /// Solid fraction of the sites within the local-fraction radius of `site` (self
    /// excluded; 0 with none).
    fn local_solid_fraction(
        &self,
        p: &Particles<D>,
        index_of_id: &[usize],
        site: &[usize; D],
    ) -> f64 {
        let (mut all, mut solid) = (0usize, 0usize);
        for off in &self.offsets {
            if let Some(j) = self.particle_at_offset(index_of_id, site, off) {
                all += 1;
                if p.phase[j] != WATER {
                    solid += 1;
                }
            }
        }
        if all > 0 {
            solid as f64 / all as f64
        } else {
            0.0
        }
    }

    /// Current slot of the particle on the site `site + off`, if the site exists and
    /// holds one.
    fn particle_at_offset(
        &self,
        index_of_id: &[usize],
        site: &[usize; D],
        off: &[i64; D],
    ) -> Option<usize> {
        let t = self.shifted(site, off)?;
        Self::index_at(&self.id_at_site, &self.dims, index_of_id, &t)
    }

    /// Downward movers bottom-up, then upward movers top-down; ties in site order.
    fn ordered_movers(
        &self,
        p: &Particles<D>,
        movers: Vec<(usize, [usize; D])>,
    ) -> (Movers<D>, Movers<D>) {
        let (mut down, mut up): (Movers<D>, Movers<D>) = movers
            .into_iter()
            .partition(|&(i, _)| self.acc_by_id[p.id[i] as usize] > 0.0);
        let key = |s: &[usize; D]| Self::flat(&self.dims, s);
        down.sort_by_key(|(_, s)| key(s));
        up.sort_by_key(|(_, s)| std::cmp::Reverse(key(s)));
        (down, up)
    }

    /// Move grain `i` on `site` one row (down for `sign` > 0): it trades places with
    /// the water straight below (above) or, failing that, on a side site of that row
    /// (the first water in a rotating order); it is blocked where the row is out of
    /// the lattice, full to φmax, or has no water there (its accumulator then holds at
    /// ± l0).
    #[allow(clippy::too_many_arguments)]
    fn move_grain(
        &mut self,
        p: &mut Particles<D>,
        index_of_id: &[usize],
        room: &mut RowRoom,
        (i, site): (usize, [usize; D]),
        sign: f64,
        l0: f64,
        stats: &mut DriftStepStats,
    ) {
        let dz: i64 = if sign > 0.0 { -1 } else { 1 };
        let id_i = p.id[i] as usize;
        let to_row = site[D - 1] as i64 + dz;
        // The receiving row must have room below the packing limit (as the 1-D model's
        // face flux): a grain does not enter a row at φ ≥ φmax.
        let target = if room.is_full(to_row) {
            None
        } else {
            self.water_site(p, index_of_id, &site, dz)
        };
        let Some(j) = target else {
            self.acc_by_id[id_i] = sign * l0;
            stats.blocked += 1;
            return;
        };
        let id_j = p.id[j] as usize;
        room.solid[site[D - 1]] -= 1;
        room.solid[to_row as usize] += 1;
        p.phase[j] = p.phase[i];
        p.density.swap(i, j);
        p.phase[i] = WATER;
        self.acc_by_id[id_j] = self.acc_by_id[id_i] - sign * l0;
        self.acc_by_id[id_i] = 0.0;
        stats.swaps += 1;
    }

    /// The water particle a grain on `site` moves into on the row `dz` away: straight
    /// across, else the side sites of that row from a start that rotates with the site.
    fn water_site(
        &self,
        p: &Particles<D>,
        index_of_id: &[usize],
        site: &[usize; D],
        dz: i64,
    ) -> Option<usize> {
        let water = |off: &[i64; D]| {
            self.particle_at_offset(index_of_id, site, off)
                .filter(|&j| p.phase[j] == WATER)
        };
        let mut straight = [0i64; D];
        straight[D - 1] = dz;
        if let Some(j) = water(&straight) {
            return Some(j);
        }
        let side = &self.side;
        if side.is_empty() {
            return None;
        }
        let start = site.iter().sum::<usize>() % side.len();
        (0..side.len()).find_map(|n| {
            let mut off = side[(start + n) % side.len()];
            off[D - 1] = dz;
            water(&off)
        })
    }

    /// Horizontal neighbour offsets (±1 along each horizontal axis).
    fn side_offsets() -> Vec<[i64; D]> {
        let mut side = Vec::new();
        for k in 0..D - 1 {
            for o in [-1i64, 1] {
                let mut off = [0i64; D];
                off[k] = o;
                side.push(off);
            }
        }
        side
    }

    /// The `row` step: Kynch's conservation law on the material rows, in whole
    /// grains. Through the face below row a the solids flux (volume per area and time)
    /// is the 1-D model's: F = v̄ · min(g(min(φa, φ*)), g(max(φb, φ*))) (Godunov), limited
    /// by the room below φmax in row b = a − 1, with φ the row fractions at the start
    /// of the step, v̄ the fraction-weighted unhindered velocity of row a's grains (0
    /// where the yield stress holds them) and φ* the peak of the batch flux. The face
    /// accumulates F Δt_phys · (sites per row) / l0 grains (split among the phases in
    /// proportion to φk vk); each whole grain owed moves one grain of that phase from
    /// row a to the nearest water site of row b (straight below if it is water; the row
    /// is the unit of the model, so the lateral position only keeps the motion local),
    /// trading places with the water. Faces are
    /// processed bottom-up, so a grain crosses at most one face per step. A face whose
    /// row a has no grain with a water site below keeps at most one grain owed.
    fn apply_rows(
        &mut self,
        sim: &mut Simulation<D>,
        cfg: &BleedTestConfig,
        drift: &dyn DriftLaw,
        params: &RheologyParams,
        age_s: f64,
        dt_phys_s: f64,
    ) -> DriftStepStats {
        let l0 = sim.consts().l0;
        let index_of_id = self.index_of_id(sim.particles());
        let nrows = self.dims[D - 1];
        // Row contents at the start of the step: sites, grains per phase.
        let (sites, grains) = self.row_counts(sim.particles(), &index_of_id);
        let rho_f = cfg.water_density_kg_m3;
        let weight = cfg.solids_buoyant_weight_n_m3();
        let phases = [CEMENT, BENTONITE];
        let particles: Vec<Option<crate::settling::SettlingParticle>> =
            phases.iter().map(|&ph| cfg.settling_particle(ph)).collect();
        let peak = batch_flux_peak(drift, cfg.max_packing_fraction);
        let mut stats = DriftStepStats::default();
        let phi = |r: usize, g: &[[usize; 2]]| (g[r][0] + g[r][1]) as f64 / sites[r].max(1) as f64;
        // Owed grains per face (face a = between rows a and a − 1), from the
        // start-of-step state.
        for a in 1..nrows {
            let (phi_a, phi_b) = (phi(a, &grains), phi(a - 1, &grains));
            if phi_a <= 0.0 {
                continue;
            }
            let local = LocalState {
                solid_fraction: phi_a,
                solids_buoyant_weight_n_m3: weight,
                age_s,
            };
            let mut vk = [0.0f64; 2];
            for k in 0..2 {
                if let Some(pt) = &particles[k] {
                    if !drift.is_arrested(pt, rho_f, &local, params) {
                        vk[k] = drift.terminal_velocity_m_s(pt, rho_f, params).max(0.0);
                    }
                }
            }
            let wk = [grains[a][0] as f64 * vk[0], grains[a][1] as f64 * vk[1]];
            let sum_w = wk[0] + wk[1];
            if sum_w <= 0.0 {
                continue;
            }
            let vbar = sum_w / (grains[a][0] + grains[a][1]) as f64;
            stats.max_speed_m_s = stats.max_speed_m_s.max(vbar * drift.hindrance(phi_a));
            let room = (cfg.max_packing_fraction - phi_b).max(0.0) * l0 / dt_phys_s;
            let f = (vbar * godunov_batch_flux(drift, peak, phi_a, phi_b)).min(room);
            let owed = f * dt_phys_s * sites[a] as f64 / l0;
            for k in 0..2 {
                self.face_acc[a][k] += owed * wk[k] / sum_w;
            }
        }
        stats.max_step_fraction = stats.max_speed_m_s * dt_phys_s / l0;
        let moved = self.move_owed(sim);
        stats.swaps = moved.swaps;
        stats.blocked = moved.blocked;
        stats
    }

    /// The consolidation step (`row` neighbourhood): the solid volume per unit area
    /// `crossed_m[a − 1]` (m) that the 1-D column moved down across the face between
    /// rows a − 1 and a ([`super::row_flux::RowFlux::advance`]) is owed as
    /// crossed · (sites of row a) / l0 grains, split among the phases in proportion to
    /// row a's grains, and moved as in the Kynch row step. Upward crossings (none in a
    /// consolidating column) are ignored. Rows from `clear_from_row` up lie wholly above
    /// the column's mud line: they owe all their grains (so the rounding to whole grains
    /// leaves no grain in the clear water).
    pub fn apply_owed(
        &mut self,
        sim: &mut Simulation<D>,
        crossed_m: &[f64],
        clear_from_row: usize,
    ) -> DriftStepStats {
        self.steps += 1;
        let l0 = sim.consts().l0;
        let index_of_id = self.index_of_id(sim.particles());
        let (sites, grains) = self.row_counts(sim.particles(), &index_of_id);
        for (f, &c) in crossed_m.iter().enumerate() {
            let a = f + 1;
            let total = (grains[a][0] + grains[a][1]) as f64;
            if c <= 0.0 || total == 0.0 || a >= sites.len() {
                continue;
            }
            let owed = c * sites[a] as f64 / l0;
            for k in 0..2 {
                self.face_acc[a][k] += owed * grains[a][k] as f64 / total;
            }
        }
        for a in clear_from_row.max(1)..grains.len() {
            for k in 0..2 {
                self.face_acc[a][k] = self.face_acc[a][k].max(grains[a][k] as f64);
            }
        }
        self.move_owed(sim)
    }

    /// Move the whole grains owed across the faces (`face_acc`), bottom face first: each
    /// goes from row a to the nearest water site of row a − 1 (straight below if it is
    /// water), trading places with the water.
    fn move_owed(&mut self, sim: &mut Simulation<D>) -> DriftStepStats {
        let index_of_id = self.index_of_id(sim.particles());
        let (ids, dims) = (&self.id_at_site, self.dims);
        let at = |s: &[usize; D]| Self::index_at(ids, &dims, &index_of_id, s);
        let p = sim.particles_mut();
        let nrows = self.dims[D - 1];
        let per_row: usize = self.dims[..D - 1].iter().product();
        let site_of_flat = |mut f: usize| -> [usize; D] {
            let mut s = [0usize; D];
            for k in 0..D {
                s[k] = f % self.dims[k];
                f /= self.dims[k];
            }
            s
        };
        let phases = [CEMENT, BENTONITE];
        let mut stats = DriftStepStats::default();
        for a in 1..nrows {
            for k in 0..2 {
                let phase = phases[k];
                while self.face_acc[a][k] >= 1.0 {
                    // The grains of this phase in row a, in an order rotated by the step.
                    let start = (self.steps as usize).wrapping_mul(7919) % per_row.max(1);
                    let mut moved = false;
                    for n in 0..per_row {
                        let s = site_of_flat(a * per_row + (start + n) % per_row);
                        let Some(i) = at(&s) else { continue };
                        if p.phase[i] != phase {
                            continue;
                        }
                        // The nearest water site of row a − 1 (horizontal distance;
                        // ties to the first in the rotated order).
                        let mut target: Option<(usize, i64)> = None;
                        for m in 0..per_row {
                            let t = site_of_flat((a - 1) * per_row + (start + n + m) % per_row);
                            let Some(j) = at(&t) else { continue };
                            if p.phase[j] != WATER {
                                continue;
                            }
                            let d2: i64 = (0..D - 1)
                                .map(|k| {
                                    let d = t[k] as i64 - s[k] as i64;
                                    d * d
                                })
                                .sum();
                            if target.is_none_or(|(_, b)| d2 < b) {
                                target = Some((j, d2));
                                if d2 == 0 {
                                    break;
                                }
                            }
                        }
                        let target = target.map(|(j, _)| j);
                        if let Some(j) = target {
                            p.phase[j] = phase;
                            p.phase[i] = WATER;
                            p.density.swap(i, j);
                            self.face_acc[a][k] -= 1.0;
                            stats.swaps += 1;
                            moved = true;
                            break;
                        }
                    }
                    if !moved {
                        stats.blocked += 1;
                        self.face_acc[a][k] = self.face_acc[a][k].min(1.0);
                        break;
                    }
                }
            }
        }
        stats
    }
}
