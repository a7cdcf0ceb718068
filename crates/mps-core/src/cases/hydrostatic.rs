//! Hydrostatic column (validation.md §1): water at rest in a tank must stay at rest and
//! carry p = ρ g (z_s − z), with z_s the level of the surface particle layer (which
//! carries p = 0 in MPS).

use crate::boundary::WallMotion;
use crate::domain::Domain;
use crate::error::SimError;
use crate::lattice::{fill_box, Tank};
use crate::params::{check_range, ParamError, SolverParams};
use crate::particles::{Kind, Particles};
use crate::rheology::Newtonian;
use crate::runner::Probe;
use crate::solver::Simulation;
use crate::step_info::StepInfo;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

/// Column geometry and fluid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HydrostaticConfig {
    /// Tank inner width (m, default 0.2; also the depth in 3-D).
    pub width: f64,
    /// Water height H (m, default 0.4).
    pub height: f64,
    /// Density (kg/m³, default 1000).
    pub density: f64,
    /// Viscosity (Pa·s, default 1e-3).
    pub viscosity: f64,
    /// Simulated time (s, default 2.0).
    pub end_time: f64,
    /// Fraction of the run, at its end, over which pressures are time-averaged (default 0.25).
    pub average_fraction: f64,
    /// Compare only deeper than this fraction of H below the surface (default 0.2).
    pub min_depth_fraction: f64,
}

impl Default for HydrostaticConfig {
    fn default() -> Self {
        Self {
            width: 0.2,
            height: 0.4,
            density: 1000.0,
            viscosity: 1e-3,
            end_time: 2.0,
            average_fraction: 0.25,
            min_depth_fraction: 0.2,
        }
    }
}

impl HydrostaticConfig {
    /// Range checks.
    pub fn validate(&self, spacing: f64) -> Result<(), ParamError> {
        check_range("width", self.width, 0.0, f64::INFINITY, false)?;
        check_range("height", self.height, 0.0, f64::INFINITY, false)?;
        check_range("density", self.density, 0.0, f64::INFINITY, false)?;
        check_range("viscosity", self.viscosity, 0.0, f64::INFINITY, true)?;
        check_range("end_time", self.end_time, 0.0, f64::INFINITY, false)?;
        check_range("average_fraction", self.average_fraction, 0.0, 1.0, false)?;
        check_range(
            "min_depth_fraction",
            self.min_depth_fraction,
            0.0,
            1.0,
            true,
        )?;
        if spacing * 4.0 > self.width.min(self.height) {
            return Err(ParamError::new(
                "spacing",
                spacing,
                "at most a quarter of the column width and height",
            ));
        }
        Ok(())
    }

    /// Build the simulation.
    pub fn build<const D: usize>(&self, params: &SolverParams) -> Result<Simulation<D>, SimError> {
        self.validate(params.spacing)?;
        let l0 = params.spacing;
        let mut p = Particles::<D>::new();
        let mut hi = [self.width; D];
        hi[D - 1] = self.height;
        fill_box(&mut p, [0.0; D], hi, l0, self.density);
        let mut size = [self.width; D];
        size[D - 1] = self.height * 1.25;
        Tank {
            lo: [0.0; D],
            size,
            wall_layers: 2,
            dummy_layers: 2,
        }
        .build(&mut p, l0, self.density);
        let m = 5.0 * l0;
        let mut lo = [-m; D];
        let mut top = [self.width + m; D];
        lo[D - 1] = -m;
        top[D - 1] = self.height * 2.0;
        Simulation::new(
            p,
            Domain::new(lo, top),
            params.clone(),
            Box::new(Newtonian {
                viscosity: self.viscosity,
            }),
            Vec::<Box<dyn WallMotion<D>>>::new(),
        )
    }
}

/// Time-averages particle pressures over the last part of the run.
#[derive(Clone, Debug, Default)]
pub struct PressureProbe {
    /// End time (s).
    pub end_s: f64,
    /// Averaging starts at this time (s).
    pub average_from_s: f64,
    /// Per creation id: summed pressure (Pa·samples).
    pub sum: Vec<f64>,
    /// Samples taken.
    pub samples: u64,
    /// Kinetic energy after each step (J).
    pub energy: Vec<f64>,
}

impl<const D: usize> Probe<D> for PressureProbe {
    fn start(&mut self, sim: &Simulation<D>) {
        self.sum = vec![0.0; sim.particles.len()];
    }
    fn record(&mut self, sim: &Simulation<D>, info: &StepInfo) {
        self.energy.push(info.kinetic_energy_j);
        if sim.time_s >= self.average_from_s {
            let p = &sim.particles;
            for i in 0..p.len() {
                self.sum[p.id[i] as usize] += p.pressure[i];
            }
            self.samples += 1;
        }
    }
    fn finished(&self, sim: &Simulation<D>) -> bool {
        sim.time_s >= self.end_s
    }
    fn progress(&self, sim: &Simulation<D>) -> f64 {
        (sim.time_s / self.end_s).min(1.0)
    }
    fn save(&self) -> Value {
        json!({"end_s": self.end_s, "average_from_s": self.average_from_s,
               "sum": self.sum, "samples": self.samples, "energy": self.energy})
    }
    fn load(&mut self, v: &Value) -> Result<(), String> {
        let f = |k: &str| v[k].as_f64().ok_or(format!("missing {k}"));
        self.end_s = f("end_s")?;
        self.average_from_s = f("average_from_s")?;
        self.sum = serde_json::from_value(v["sum"].clone()).map_err(|e| e.to_string())?;
        self.samples = v["samples"].as_u64().ok_or("missing samples")?;
        self.energy = serde_json::from_value(v["energy"].clone()).map_err(|e| e.to_string())?;
        Ok(())
    }
}

/// Result of the hydrostatic comparison.
#[derive(Clone, Debug, Serialize)]
pub struct HydrostaticResult {
    /// Level of the surface particle layer at the end (m).
    pub surface_level_m: f64,
    /// Layer-averaged pressure profile: (depth m, simulated Pa, exact Pa).
    pub profile: Vec<(f64, f64, f64)>,
    /// Largest layer error |p̄ − ρ g d| / (ρ g d) below `min_depth_fraction`·H (%).
    pub pressure_error_percent: f64,
    /// Same, for the bottom wall particles (first wall layer) (%).
    pub wall_pressure_error_percent: f64,
    /// Largest fluid speed at the end (m/s).
    pub final_max_speed_m_s: f64,
    /// Kinetic energy: max over the first half of the run, and at the end (J).
    pub kinetic_energy_max_j: f64,
    /// Kinetic energy at the end (J).
    pub kinetic_energy_final_j: f64,
}

/// Compare the averaged pressures with ρ g (z_s − z).
pub fn evaluate<const D: usize>(
    sim: &Simulation<D>,
    probe: &PressureProbe,
    cfg: &HydrostaticConfig,
) -> HydrostaticResult {
    let p = &sim.particles;
    let l0 = sim.consts.l0;
    let g = crate::vecn::norm(&sim.gravity());
    // Surface level: mean height of surface-flagged fluid particles in the top layers.
    let top = p
        .pos
        .iter()
        .zip(&p.kind)
        .filter(|(_, &k)| k == Kind::Fluid)
        .map(|(x, _)| x[D - 1])
        .fold(f64::NEG_INFINITY, f64::max);
    let (mut zs, mut cnt) = (0.0, 0);
    for i in 0..p.len() {
        if p.kind[i] == Kind::Fluid && p.free_surface[i] && p.pos[i][D - 1] > top - 1.5 * l0 {
            zs += p.pos[i][D - 1];
            cnt += 1;
        }
    }
    let zs = if cnt > 0 { zs / cnt as f64 } else { top };
    let ns = probe.samples.max(1) as f64;
    // Layers one spacing thick, indexed by depth below zs.
    let nl = ((zs + 3.0 * l0) / l0).ceil() as usize + 1;
    let mut acc = vec![(0.0, 0.0, 0usize); nl];
    let mut wall_err: f64 = 0.0;
    for i in 0..p.len() {
        let z = p.pos[i][D - 1];
        let pbar = probe.sum[p.id[i] as usize] / ns;
        let exact = cfg.density * g * (zs - z);
        match p.kind[i] {
            Kind::Fluid => {
                let k = ((zs - z) / l0 + 0.5).floor().max(0.0) as usize;
                if k < nl {
                    acc[k].0 += pbar;
                    acc[k].1 += exact;
                    acc[k].2 += 1;
                }
            }
            Kind::Wall if z < 0.0 && z > -l0 => {
                // First bottom wall layer, away from the corners.
                let inside = (0..D - 1)
                    .all(|k| p.pos[i][k] > 2.0 * l0 && p.pos[i][k] < cfg.width - 2.0 * l0);
                if inside {
                    wall_err = wall_err.max((pbar - exact).abs() / exact);
                }
            }
            _ => {}
        }
    }
    let mut profile = Vec::new();
    let mut err: f64 = 0.0;
    for (k, &(ps, pe, c)) in acc.iter().enumerate() {
        if c == 0 {
            continue;
        }
        let depth = k as f64 * l0;
        let (ps, pe) = (ps / c as f64, pe / c as f64);
        profile.push((depth, ps, pe));
        if depth >= cfg.min_depth_fraction * cfg.height && pe > 0.0 {
            err = err.max((ps - pe).abs() / pe);
        }
    }
    let half = probe.energy.len() / 2;
    HydrostaticResult {
        surface_level_m: zs,
        profile,
        pressure_error_percent: 100.0 * err,
        wall_pressure_error_percent: 100.0 * wall_err,
        final_max_speed_m_s: crate::step::kinetic(p, l0).1,
        kinetic_energy_max_j: probe.energy[..half.max(1).min(probe.energy.len())]
            .iter()
            .fold(0.0, |a: f64, &b| a.max(b)),
        kinetic_energy_final_j: probe.energy.last().copied().unwrap_or(0.0),
    }
}
