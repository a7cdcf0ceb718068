//! Body-force-driven plane Poiseuille flow of a bi-viscosity Bingham fluid in a periodic
//! channel (validation.md §3), with the exact steady profile of the bi-viscosity model.
//!
//! With `free_surface` the case is the open-channel (film) variant: the fluid fills only
//! the lower half, −w ≤ y ≤ 0, on a no-slip wall, with a free surface at y = 0 and gravity
//! `normal_gravity` pressing it onto the wall. The stress is G·|y| as in the closed channel
//! (the surface takes the place of the axis), so the exact profile is the same function of
//! the depth |y|. A film a few particles thick is the test bed of the thin-layer regime.

use crate::boundary::WallMotion;
use crate::domain::Domain;
use crate::error::SimError;
use crate::lattice::{fill_box, Slab};
use crate::params::{check_range, ParamError, SolverParams};
use crate::particles::{Kind, Particles};
use crate::rheology::BiViscosity;
use crate::runner::Probe;
use crate::solver::Simulation;
use crate::step_info::StepInfo;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

/// Channel and fluid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PoiseuilleConfig {
    /// Channel half-width w (m, default 0.01): wall surfaces at y = ±w.
    pub half_width: f64,
    /// Periodic length in x (m, default 0.012).
    pub length: f64,
    /// Density ρ (kg/m³, default 1000).
    pub density: f64,
    /// Plastic viscosity η (Pa·s, default 1).
    pub plastic_viscosity: f64,
    /// Yield stress τy (Pa, default 10: plug half-width y0 = τy/G = w/2).
    pub yield_stress: f64,
    /// Ratio μ_y/η of the unyielded to the plastic viscosity (default 1000).
    pub viscosity_ratio: f64,
    /// Driving pressure gradient G = ρ g_x (Pa/m, default 2000).
    pub driving_gradient: f64,
    /// Simulated time (s, default 1.0 = 10 ρw²/η).
    pub end_time: f64,
    /// Open-channel film (default false): fluid from the wall at y = −w up to a free
    /// surface at y = 0, instead of a closed channel between walls at ±w.
    pub free_surface: bool,
    /// Gravity normal to the film, towards the wall (m/s², default 9.81; film only). It
    /// makes the pressure hydrostatic and does not enter the exact profile.
    pub normal_gravity: f64,
}

impl Default for PoiseuilleConfig {
    fn default() -> Self {
        Self {
            half_width: 0.01,
            length: 0.012,
            density: 1000.0,
            plastic_viscosity: 1.0,
            yield_stress: 10.0,
            viscosity_ratio: 1000.0,
            driving_gradient: 2000.0,
            end_time: 1.0,
            free_surface: false,
            normal_gravity: 9.81,
        }
    }
}

impl PoiseuilleConfig {
    /// Range checks.
    pub fn validate(&self, spacing: f64) -> Result<(), ParamError> {
        check_range("half_width", self.half_width, 0.0, f64::INFINITY, false)?;
        check_range("length", self.length, 0.0, f64::INFINITY, false)?;
        check_range("density", self.density, 0.0, f64::INFINITY, false)?;
        check_range(
            "plastic_viscosity",
            self.plastic_viscosity,
            0.0,
            f64::INFINITY,
            false,
        )?;
        check_range("yield_stress", self.yield_stress, 0.0, f64::INFINITY, true)?;
        check_range("viscosity_ratio", self.viscosity_ratio, 1.0, 1e8, false)?;
        check_range(
            "driving_gradient",
            self.driving_gradient,
            0.0,
            f64::INFINITY,
            false,
        )?;
        check_range("end_time", self.end_time, 0.0, f64::INFINITY, false)?;
        check_range("normal_gravity", self.normal_gravity, 0.0, 1e3, true)?;
        if spacing * 4.0 > self.half_width {
            return Err(ParamError::new(
                "spacing",
                spacing,
                "at most a quarter of half_width",
            ));
        }
        Ok(())
    }

    /// The bi-viscosity law of this case.
    pub fn rheology(&self) -> BiViscosity {
        BiViscosity::from_ratio(
            self.yield_stress,
            self.plastic_viscosity,
            self.viscosity_ratio,
        )
    }

    /// Exact steady velocity of the bi-viscosity model at distance y from the axis.
    pub fn exact(&self, y: f64) -> f64 {
        let b = self.rheology();
        let (g, w, eta) = (
            self.driving_gradient,
            self.half_width,
            self.plastic_viscosity,
        );
        let mu_y = b.unyielded_viscosity();
        let tau_c = mu_y * b.critical_shear_rate;
        let tau_b = tau_c * (1.0 - eta / mu_y);
        let yc = (tau_c / g).min(w);
        let outer = |y: f64| (g * (w * w - y * y) / 2.0 - tau_b * (w - y)) / eta;
        let y = y.abs();
        if y >= yc {
            outer(y)
        } else {
            outer(yc) + g * (yc * yc - y * y) / (2.0 * mu_y)
        }
    }

    /// Ideal Bingham profile (the limit μ_y/η → ∞).
    pub fn ideal_bingham(&self, y: f64) -> f64 {
        let (g, w, eta) = (
            self.driving_gradient,
            self.half_width,
            self.plastic_viscosity,
        );
        let y0 = (self.yield_stress / g).min(w);
        let y = y.abs().max(y0);
        g / (2.0 * eta) * ((w - y0).powi(2) - (y - y0).powi(2))
    }

    /// Build the simulation (2-D only: the flow is plane).
    pub fn build(&self, params: &SolverParams) -> Result<Simulation<2>, SimError> {
        self.validate(params.spacing)?;
        let l0 = params.spacing;
        let w = self.half_width;
        let mut p = Particles::<2>::new();
        let top = if self.free_surface { 0.0 } else { w };
        fill_box(&mut p, [0.0, -w], [self.length, top], l0, self.density);
        let walls: &[(f64, bool)] = if self.free_surface {
            &[(-w, true)]
        } else {
            &[(-w, true), (w, false)]
        };
        for &(surface, up) in walls {
            Slab {
                lo: [0.0, 0.0],
                size: [self.length, 0.0],
                surface,
                up,
                wall_layers: 2,
                dummy_layers: 2,
            }
            .build(&mut p, l0, self.density);
        }
        let mut params = params.clone();
        let gy = if self.free_surface {
            -self.normal_gravity
        } else {
            0.0
        };
        params.gravity = Some(vec![self.driving_gradient / self.density, gy]);
        // The case knows its velocity scale: cap Δt at the Courant step of the steady
        // centreline speed instead of the gravity cap (which is for flows starting from
        // rest under gravity and would make this run 4× longer).
        if params.max_dt.is_none() {
            let umax = self.exact(0.0).max(1e-12);
            let mut dt = params.courant * params.spacing / umax;
            if self.free_surface && self.normal_gravity > 0.0 {
                // The film's free surface under gravity: the usual gravity cap.
                dt = dt.min(params.gravity_courant * (params.spacing / self.normal_gravity).sqrt());
            }
            params.max_dt = Some(dt);
        }
        let m = 6.0 * l0;
        let dom = Domain::new([0.0, -w - m], [self.length, w + m]).with_periodic(0);
        Simulation::new(
            p,
            dom,
            params,
            Box::new(self.rheology()),
            Vec::<Box<dyn WallMotion<2>>>::new(),
        )
    }
}

/// Stops at the end time.
#[derive(Clone, Debug, Default)]
pub struct SteadyProbe {
    /// End time (s).
    pub end_s: f64,
}

impl Probe<2> for SteadyProbe {
    fn record(&mut self, _: &Simulation<2>, _: &StepInfo) {}
    fn finished(&self, sim: &Simulation<2>) -> bool {
        sim.time_s >= self.end_s
    }
    fn progress(&self, sim: &Simulation<2>) -> f64 {
        (sim.time_s / self.end_s).min(1.0)
    }
    fn save(&self) -> Value {
        json!({"end_s": self.end_s})
    }
    fn load(&mut self, v: &Value) -> Result<(), String> {
        self.end_s = v["end_s"].as_f64().ok_or("missing end_s")?;
        Ok(())
    }
}

/// Result of the comparison.
#[derive(Clone, Debug, Serialize)]
pub struct PoiseuilleResult {
    /// L2 error of u_x against the exact bi-viscosity profile, ‖u − u_ex‖/‖u_ex‖ (%).
    pub l2_error_percent: f64,
    /// Same, against the ideal Bingham profile (%).
    pub l2_error_vs_ideal_bingham_percent: f64,
    /// Largest |u_y| / max u_x (spurious cross-flow).
    pub cross_flow_ratio: f64,
    /// Row-averaged profile: (y m, simulated m/s, exact m/s).
    pub profile: Vec<(f64, f64, f64)>,
}

/// Compare the fluid velocities with the exact profile.
pub fn evaluate(sim: &Simulation<2>, cfg: &PoiseuilleConfig) -> PoiseuilleResult {
    let p = &sim.particles;
    let l0 = sim.consts.l0;
    let (mut e2, mut n2, mut b2) = (0.0, 0.0, 0.0);
    let mut vy: f64 = 0.0;
    let mut umax: f64 = 0.0;
    let depth = if cfg.free_surface { 1.0 } else { 2.0 } * cfg.half_width;
    let rows = (depth / l0).round() as usize;
    let mut acc = vec![(0.0, 0.0, 0usize); rows];
    for i in 0..p.len() {
        if p.kind[i] != Kind::Fluid {
            continue;
        }
        let y = p.pos[i][1];
        let u = p.vel[i][0];
        let ue = cfg.exact(y);
        let ub = cfg.ideal_bingham(y);
        e2 += (u - ue).powi(2);
        n2 += ue * ue;
        b2 += (u - ub).powi(2);
        vy = vy.max(p.vel[i][1].abs());
        umax = umax.max(u.abs());
        let r = (((y + cfg.half_width) / l0).floor().max(0.0) as usize).min(rows - 1);
        acc[r].0 += y;
        acc[r].1 += u;
        acc[r].2 += 1;
    }
    let profile = acc
        .iter()
        .filter(|a| a.2 > 0)
        .map(|&(y, u, c)| {
            let y = y / c as f64;
            (y, u / c as f64, cfg.exact(y))
        })
        .collect();
    let nb: f64 = p
        .pos
        .iter()
        .zip(&p.kind)
        .filter(|(_, &k)| k == Kind::Fluid)
        .map(|(x, _)| cfg.ideal_bingham(x[1]).powi(2))
        .sum();
    PoiseuilleResult {
        l2_error_percent: 100.0 * (e2 / n2).sqrt(),
        l2_error_vs_ideal_bingham_percent: 100.0 * (b2 / nb).sqrt(),
        cross_flow_ratio: if umax > 0.0 { vy / umax } else { 0.0 },
        profile,
    }
}
