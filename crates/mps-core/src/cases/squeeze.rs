//! Lubricated squeeze flow at g = 0 between free-slip plates (docs/validation.md §7e):
//! the viscous operator's normal stress in pure extension, exact at any gap-to-width ratio.
//!
//! A Newtonian block of half-width W (a square 2W × 2W in 3-D) fills the gap H between
//! two free-slip plates that close at speed V, its sides free. With perfect slip the flow
//! is pure extension at ε̇ = V/H: u_z = −ε̇ z across the gap, u_x = ε̇ x/(d − 1) along it,
//! with the uniform pressure p = 2 μ ε̇/(d − 1) that zeroes the traction on every vertical
//! side (−p + 2 μ ε̇/(d − 1) = 0, whatever the planform). The plates carry the normal
//! stress p + 2 μ ε̇: 4 μ ε̇ in plane strain (force 4 μ ε̇ · 2W per unit depth), 3 μ ε̇ in
//! 3-D (force 3 μ ε̇ A; 3 μ ε̇ π R² for a disk). The planform grows as the plates close,
//! A H constant, so the force is compared with its instantaneous exact value.
//!
//! **The model.** The flow is mirror symmetric about the mid-plane z = 0, which is a
//! fixed free-slip plane: it is declared a mirror plane of the viscous stress operator
//! ([`crate::mirror`]) and a symmetry plane of the pressure ([`crate::symmetry`]), and
//! needs no particles. Only the upper half-gap is modelled; its plate (wall and dummy
//! layers, body 1) moves down at V/2 through a [`crate::boundary::RampedVelocity`]. A
//! mirror plane cannot move (its position is fixed in the reflections), which is why
//! the moving plate is a wall and the fixed plane the mirror (docs/decisions.md,
//! "Lubricated squeeze").
//!
//! **The force.** Both viscous operators leave a free-slip wall's particles out, so the
//! moving plate transmits no viscous stress: its whole normal traction is the pressure
//! of its wall particles, and the force is Σ p_j l0^(d−1) over the plate's first wall
//! layer. (The viscous normal stress 2 μ ε̇ the exact solution carries at the plate is
//! taken up by the pressure in a layer next to it; force balance across the gap makes
//! the plate's force the same.)
//!
//! Inertia: Re = ρ V H/μ (6.25e-4 at the defaults); the fluid starts in the exact
//! extension field, so there is no start-up beyond the pressure's.

use crate::boundary::{RampedVelocity, WallMotion};
use crate::domain::Domain;
use crate::error::SimError;
use crate::lattice::{fill_box, Slab};
use crate::mirror::MirrorPlane;
use crate::params::{check_range, ParamError, SolverParams, WallSlip};
use crate::particles::{Kind, Particles};
use crate::rheology::Newtonian;
use crate::runner::Probe;
use crate::solver::Simulation;
use crate::step_info::StepInfo;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

/// Block geometry, fluid, plate speed and measuring window.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SqueezeConfig {
    /// Half-width W of the block (m, default 0.05; both horizontal axes in 3-D).
    pub half_width: f64,
    /// Initial gap H between the plates (m, default 0.025; half of it is modelled).
    pub gap: f64,
    /// Density (kg/m³, default 1000).
    pub density: f64,
    /// Viscosity μ (Pa·s, default 1000).
    pub viscosity: f64,
    /// Closing speed V of the plates, each moving at V/2 (m/s, default 0.025:
    /// ε̇ = 1 1/s at the start).
    pub closing_speed: f64,
    /// Simulated time (s, default 0.02: the gap closes by 2 %).
    pub end_time: f64,
    /// Start of the window over which the force is compared (s, default 0.005; the
    /// viscous start-up ρ H²/μ is 0.6 ms, the pressure settles in about 2.5 ms).
    pub measure_from: f64,
    /// Time-step cap (s, default 5e-5), used as `[solver] max_dt` when the solver
    /// config sets none (the solver's cap without gravity is 1e-3 s): the plate force
    /// is converged in Δt to about 1 % at 5e-5 s with the divergence-only PPE below
    /// (docs/validation.md §7e, "Lubricated squeeze").
    pub time_step: f64,
    /// Weight γ of the PPE's number-density term for this case (dimensionless, default
    /// 0: the divergence source alone), replacing `[solver.ppe] density_weight`. With
    /// the solver's 0.05 the plate force is not converged in Δt: it grows from −27 % at
    /// Δt = 5e-4 s to +5 % at 2.5e-5 s (stress operator, 1.25 mm), the density term's
    /// pressure scaling like 1/Δt; at 0 it settles (docs/validation.md §7e).
    pub ppe_density_weight: f64,
}

impl Default for SqueezeConfig {
    fn default() -> Self {
        Self {
            half_width: 0.05,
            gap: 0.025,
            density: 1000.0,
            viscosity: 1000.0,
            closing_speed: 0.025,
            end_time: 0.02,
            measure_from: 0.005,
            time_step: 5e-5,
            ppe_density_weight: 0.0,
        }
    }
}

impl SqueezeConfig {
    /// Range checks: the plate must stop short of the mid-plane (closing at most half
    /// the gap), and the half-gap must hold at least four particles.
    pub fn validate(&self, spacing: f64) -> Result<(), ParamError> {
        check_range("half_width", self.half_width, 0.0, f64::INFINITY, false)?;
        check_range("gap", self.gap, 0.0, f64::INFINITY, false)?;
        check_range("density", self.density, 0.0, f64::INFINITY, false)?;
        check_range("viscosity", self.viscosity, 0.0, f64::INFINITY, false)?;
        check_range(
            "closing_speed",
            self.closing_speed,
            0.0,
            f64::INFINITY,
            false,
        )?;
        let longest = 0.5 * self.gap / self.closing_speed;
        check_range("end_time", self.end_time, 0.0, longest, false)?;
        check_range("measure_from", self.measure_from, 0.0, self.end_time, true)?;
        check_range("time_step", self.time_step, 0.0, self.end_time, false)?;
        check_range(
            "ppe_density_weight",
            self.ppe_density_weight,
            0.0,
            1.0,
            true,
        )?;
        if spacing * 8.0 > self.gap || spacing * 4.0 > self.half_width {
            return Err(ParamError::new(
                "spacing",
                spacing,
                "at most an eighth of the gap and a quarter of the half-width",
            ));
        }
        Ok(())
    }

    /// The plates' normal stress over μ ε̇: 4 in plane strain, 3 in 3-D.
    pub fn plate_stress_factor<const D: usize>() -> f64 {
        Self::pressure_factor::<D>() + 2.0
    }

    /// The exact pressure over μ ε̇: 2/(d − 1), zero traction on the free sides.
    pub fn pressure_factor<const D: usize>() -> f64 {
        2.0 / (D as f64 - 1.0)
    }

    /// Planform area (m^(d−1); m in 2-D) at gap `h` (m): A H is conserved.
    pub fn area<const D: usize>(&self, h: f64) -> f64 {
        (2.0 * self.half_width).powi(D as i32 - 1) * self.gap / h
    }

    /// The exact plate force at gap `h` (m): N per metre of depth in 2-D, N in 3-D.
    pub fn exact_force<const D: usize>(&self, h: f64) -> f64 {
        let strain_rate = self.closing_speed / h;
        Self::plate_stress_factor::<D>() * self.viscosity * strain_rate * self.area::<D>(h)
    }

    /// Reynolds number ρ V H/μ at the initial gap.
    pub fn reynolds(&self) -> f64 {
        self.density * self.closing_speed * self.gap / self.viscosity
    }

    /// Build the simulation: the upper half of the block in the exact extension field,
    /// the moving plate above it (body 1), the mid-plane a mirror and symmetry plane.
    pub fn build<const D: usize>(&self, params: &SolverParams) -> Result<Simulation<D>, SimError> {
        self.validate(params.spacing)?;
        let l0 = params.spacing;
        let mut p = Particles::<D>::new();
        self.push_fluid(&mut p, l0);
        self.push_plate(&mut p, l0);
        let params = self.solver::<D>(params);
        let mut down = [0.0; D];
        down[D - 1] = -0.5 * self.closing_speed;
        let plate: Box<dyn WallMotion<D>> = Box::new(RampedVelocity {
            velocity: down,
            start_s: 0.0,
            ramp_s: 0.0,
        });
        let mid = vec![MirrorPlane::new([0.0; D], up::<D>())];
        Simulation::new(
            p,
            self.domain::<D>(l0),
            params,
            Box::new(Newtonian {
                viscosity: self.viscosity,
            }),
            vec![plate],
        )?
        .with_mirror_planes(mid.clone())
        .with_symmetry_planes(mid)
    }

    /// The solver parameters of the case: free-slip walls, g = 0, the case's time-step
    /// cap (unless `params` sets one) and PPE density weight.
    fn solver<const D: usize>(&self, params: &SolverParams) -> SolverParams {
        let mut params = params.clone();
        params.wall_slip = WallSlip::FreeSlip;
        params.gravity = Some(vec![0.0; D]);
        params.max_dt.get_or_insert(self.time_step);
        params.ppe.density_weight = self.ppe_density_weight;
        params
    }

    /// The fluid block [−W, W]^(d−1) × [0, H/2] at rest in the exact extension field.
    fn push_fluid<const D: usize>(&self, p: &mut Particles<D>, l0: f64) {
        let mut lo = [-self.half_width; D];
        lo[D - 1] = 0.0;
        let mut hi = [self.half_width; D];
        hi[D - 1] = 0.5 * self.gap;
        fill_box(p, lo, hi, l0, self.density);
        let rate = self.closing_speed / self.gap;
        for (x, u) in p.pos.iter().zip(p.vel.iter_mut()) {
            *u = std::array::from_fn(|k| {
                if k == D - 1 {
                    -rate * x[k]
                } else {
                    rate * x[k] / (D as f64 - 1.0)
                }
            });
        }
    }

    /// The plate above the block: two wall and two dummy layers, 1.5 × the block's
    /// width on each side of the axis, following body 1.
    fn push_plate<const D: usize>(&self, p: &mut Particles<D>, l0: f64) {
        let mut lo = [-1.5 * self.half_width; D];
        lo[D - 1] = 0.0;
        let mut size = [3.0 * self.half_width; D];
        size[D - 1] = 0.0;
        let first = p.len();
        Slab {
            lo,
            size,
            surface: 0.5 * self.gap,
            up: false,
            wall_layers: 2,
            dummy_layers: 2,
        }
        .build(p, l0, self.density);
        for b in &mut p.body[first..] {
            *b = 1;
        }
    }

    /// The domain: the plate's width and the half-gap with its four layers, plus margins.
    fn domain<const D: usize>(&self, l0: f64) -> Domain<D> {
        let m = 5.0 * l0;
        let mut lo = [-1.5 * self.half_width - m; D];
        lo[D - 1] = -m;
        let mut hi = [1.5 * self.half_width + m; D];
        hi[D - 1] = 0.5 * self.gap + 4.0 * l0 + m;
        Domain::new(lo, hi)
    }
}

/// The unit vector along the last axis (up).
fn up<const D: usize>() -> [f64; D] {
    std::array::from_fn(|k| f64::from(k == D - 1))
}

/// One sample of the plate force.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ForceSample {
    /// Time (s).
    pub t_s: f64,
    /// Gap between the plate and its mirror image (m).
    pub gap_m: f64,
    /// Plate force from the wall particles' pressure (N/m in 2-D, N in 3-D).
    pub force: f64,
}

/// Records the moving plate's force after each step.
#[derive(Clone, Debug, Default)]
pub struct PlateForceProbe {
    /// End time (s).
    pub end_s: f64,
    /// The comparison window starts at this time (s).
    pub average_from_s: f64,
    /// The force samples.
    pub series: Vec<ForceSample>,
}

impl PlateForceProbe {
    /// The plate's force and its gap now: Σ p_j l0^(d−1) and twice the mean height of
    /// the first wall layer less l0/2.
    fn sample<const D: usize>(sim: &Simulation<D>) -> (f64, f64) {
        let p = sim.particles();
        let l0 = sim.consts().l0;
        let (mut force, mut height, mut n) = (0.0, 0.0, 0usize);
        for i in 0..p.len() {
            if p.body[i] == 1 && p.kind[i] == Kind::Wall && p.wall_distance[i] < l0 {
                force += p.pressure[i];
                height += p.pos[i][D - 1];
                n += 1;
            }
        }
        let area = l0.powi(D as i32 - 1);
        (force * area, 2.0 * (height / n.max(1) as f64 - 0.5 * l0))
    }
}

impl<const D: usize> Probe<D> for PlateForceProbe {
    fn record(&mut self, sim: &Simulation<D>, _: &StepInfo) {
        let (force, gap) = Self::sample(sim);
        self.series.push(ForceSample {
            t_s: sim.time_s(),
            gap_m: gap,
            force,
        });
    }
    fn finished(&self, sim: &Simulation<D>) -> bool {
        sim.time_s() >= self.end_s
    }
    fn progress(&self, sim: &Simulation<D>) -> f64 {
        (sim.time_s() / self.end_s).min(1.0)
    }
    fn save(&self) -> Value {
        json!({"end_s": self.end_s, "average_from_s": self.average_from_s,
               "series": self.series})
    }
    fn load(&mut self, v: &Value) -> Result<(), String> {
        let f = |k: &str| v[k].as_f64().ok_or(format!("missing {k}"));
        self.end_s = f("end_s")?;
        self.average_from_s = f("average_from_s")?;
        self.series = serde_json::from_value(v["series"].clone()).map_err(|e| e.to_string())?;
        Ok(())
    }
}

/// The plate force against the exact one over the window.
#[derive(Clone, Debug, Serialize)]
pub struct SqueezeResult {
    /// Mean simulated force over the window (N/m in 2-D, N in 3-D).
    pub force: f64,
    /// Mean exact force at the same instants (same unit).
    pub exact_force: f64,
    /// (mean force − mean exact)/mean exact (%).
    pub force_error_percent: f64,
    /// Standard deviation of the force/exact ratio over the window (%): the pressure noise.
    pub force_ratio_scatter_percent: f64,
    /// Samples in the window.
    pub samples: usize,
    /// Reynolds number ρ V H/μ at the initial gap.
    pub reynolds: f64,
}

/// Compare the recorded plate force with the exact one over the probe's window.
pub fn evaluate<const D: usize>(probe: &PlateForceProbe, cfg: &SqueezeConfig) -> SqueezeResult {
    let window: Vec<(f64, f64)> = probe
        .series
        .iter()
        .filter(|s| s.t_s >= probe.average_from_s)
        .map(|s| (s.force, cfg.exact_force::<D>(s.gap_m)))
        .collect();
    let n = window.len().max(1) as f64;
    let force = window.iter().map(|s| s.0).sum::<f64>() / n;
    let exact = window.iter().map(|s| s.1).sum::<f64>() / n;
    let mean_ratio = window.iter().map(|s| s.0 / s.1).sum::<f64>() / n;
    let var = window
        .iter()
        .map(|s| (s.0 / s.1 - mean_ratio).powi(2))
        .sum::<f64>()
        / n;
    SqueezeResult {
        force,
        exact_force: exact,
        force_error_percent: 100.0 * (force - exact) / exact,
        force_ratio_scatter_percent: 100.0 * var.sqrt(),
        samples: window.len(),
        reynolds: cfg.reynolds(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plate_stress_is_pressure_plus_viscous_normal_stress() {
        // Plane strain: p = 2 μ ε̇, plate 4 μ ε̇; 3-D: p = μ ε̇, plate 3 μ ε̇.
        assert_eq!(SqueezeConfig::pressure_factor::<2>(), 2.0);
        assert_eq!(SqueezeConfig::plate_stress_factor::<2>(), 4.0);
        assert_eq!(SqueezeConfig::pressure_factor::<3>(), 1.0);
        assert_eq!(SqueezeConfig::plate_stress_factor::<3>(), 3.0);
    }

    #[test]
    fn exact_force_at_the_start_and_as_the_gap_closes() {
        let c = SqueezeConfig::default();
        // 2-D: 4 μ ε̇ · 2W = 4 · 1000 · 1 · 0.1 = 400 N/m.
        assert!((c.exact_force::<2>(c.gap) - 400.0).abs() < 1e-9);
        // 3-D: 3 μ ε̇ (2W)² = 30 N.
        assert!((c.exact_force::<3>(c.gap) - 30.0).abs() < 1e-9);
        // ε̇ and the area both grow as 1/h: the force as 1/h².
        let h = 0.9 * c.gap;
        let ratio = c.exact_force::<2>(h) / c.exact_force::<2>(c.gap);
        assert!((ratio - 1.0 / 0.81).abs() < 1e-12, "{ratio}");
    }

    #[test]
    fn the_disk_force_is_three_mu_strain_rate_pi_r_squared() {
        // The extension field has zero side traction on any planform: a disk of
        // radius R, area π R², carries 3 μ ε̇ π R² (issue 30).
        let (mu, rate, r) = (2.0, 0.5, 0.1);
        let force =
            SqueezeConfig::plate_stress_factor::<3>() * mu * rate * std::f64::consts::PI * r * r;
        assert!((force - 3.0 * mu * rate * std::f64::consts::PI * r * r).abs() < 1e-15);
        // Zero radial traction: −p + 2 μ ε̇/2 = 0.
        let p = SqueezeConfig::pressure_factor::<3>() * mu * rate;
        assert!((-p + 2.0 * mu * rate / 2.0).abs() < 1e-15);
    }

    #[test]
    fn reynolds_number_of_the_defaults_is_small() {
        let re = SqueezeConfig::default().reynolds();
        assert!((re - 6.25e-4).abs() < 1e-12, "{re}");
    }

    #[test]
    fn build_starts_in_the_extension_field_with_a_moving_plate() {
        let c = SqueezeConfig::default();
        let params = SolverParams {
            spacing: 0.0025,
            ..Default::default()
        };
        let sim = c.build::<2>(&params).expect("build");
        let p = sim.particles();
        assert_eq!(p.count(Kind::Fluid), 40 * 5);
        let plate = (0..p.len()).filter(|&i| p.body[i] == 1).count();
        assert_eq!(plate, 60 * 4);
        let i = (0..p.len()).find(|&i| p.kind[i] == Kind::Fluid).unwrap();
        let (x, u) = (p.pos[i], p.vel[i]);
        assert!((u[0] - x[0]).abs() < 1e-12 && (u[1] + x[1]).abs() < 1e-12);
        assert_eq!(sim.motions()[0].velocity(0.0), [0.0, -0.0125]);
        let (force, gap) = PlateForceProbe::sample(&sim);
        assert_eq!(force, 0.0);
        assert!((gap - c.gap).abs() < 1e-12, "{gap}");
    }

    #[test]
    fn validation_refuses_a_plate_through_the_mid_plane() {
        let c = SqueezeConfig {
            end_time: 1.0,
            ..Default::default()
        };
        assert!(c.validate(0.001).is_err());
        assert!(SqueezeConfig::default().validate(0.005).is_err());
        assert!(SqueezeConfig::default().validate(0.0025).is_ok());
    }
}
