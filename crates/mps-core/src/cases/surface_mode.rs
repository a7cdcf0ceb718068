//! Decay of a surface-relaxation mode on a deep viscous layer (docs/validation.md §7e):
//! the test of the viscous operator's free-surface condition in a flow with no
//! extension of its own.
//!
//! A layer of depth h of a Newtonian fluid (density ρ, viscosity μ, ν = μ/ρ) under
//! gravity g carries a surface η(x, t) = a(t) cos kx, periodic in x (wavelength
//! λ = 2π/k). In the linear theory the mode decays as e^{s t} with s the root of Lamb's
//! (1932, Hydrodynamics §349) frequency equation for a deep layer,
//!
//!   (s + 2νk²)² + gk = 4ν²k³ m,   m = √(k² + s/ν),
//!
//! whose slow (creeping) root for g/(ν²k³) ≪ 1 is s ≈ −ρg/(2μk). The rate rests on the
//! zero-traction condition at the surface: with μ ∂u/∂n = 0 instead (the component-wise
//! Laplacian's natural condition) the shear stress at the surface is no longer zero and
//! the rate changes. The layer is deep when e^{−2kh} ≪ 1 (default h = λ: 3.5e-6).
//!
//! The amplitude is read from all the fluid, not from the surface particles: with
//! volume l0² a particle, a(t) = (2/λ) Σ_i l0² cos kx_i, since ∫∫ cos kx dy dx over one wavelength of the layer is a λ/2 (the mean depth
//! drops out). The rate is the least-squares slope of ln a(t) over the fit window.

use crate::boundary::WallMotion;
use crate::domain::Domain;
use crate::error::SimError;
use crate::lattice::Slab;
use crate::params::{check_range, ParamError, SolverParams};
use crate::particles::{Kind, Particles};
use crate::rheology::Newtonian;
use crate::runner::Probe;
use crate::solver::Simulation;
use crate::step_info::StepInfo;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use std::f64::consts::PI;

/// Layer geometry, fluid and fit window.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SurfaceModeConfig {
    /// Wavelength λ of the mode (m, default 0.2): the periodic domain's length.
    pub wavelength: f64,
    /// Mean depth h of the layer (m, default 0.2 = λ; at least λ/2).
    pub depth: f64,
    /// Initial amplitude a₀ of the surface (m, default 0.008: k a₀ = 0.25).
    pub amplitude: f64,
    /// Density ρ (kg/m³, default 1000).
    pub density: f64,
    /// Viscosity μ (Pa·s, default 500: decay time 2μk/(ρg) = 3.2 s).
    pub viscosity: f64,
    /// Simulated time (s, default 3).
    pub end_time: f64,
    /// Start of the fit window (s, default 0.1; the start-up transient lasts about
    /// ρ/(μk²) = 2 ms).
    pub fit_from: f64,
}

impl Default for SurfaceModeConfig {
    fn default() -> Self {
        Self {
            wavelength: 0.2,
            depth: 0.2,
            amplitude: 0.008,
            density: 1000.0,
            viscosity: 500.0,
            end_time: 3.0,
            fit_from: 0.1,
        }
    }
}

impl SurfaceModeConfig {
    /// Range checks, for particle spacing `spacing` (m) and gravity `g` (m/s²).
    pub fn validate(&self, spacing: f64, g: f64) -> Result<(), ParamError> {
        check_range("wavelength", self.wavelength, 0.0, f64::INFINITY, false)?;
        if spacing * 16.0 > self.wavelength {
            return Err(ParamError::new(
                "spacing",
                spacing,
                "at most a sixteenth of the wavelength",
            ));
        }
        check_range(
            "depth",
            self.depth,
            0.5 * self.wavelength,
            f64::INFINITY,
            true,
        )?;
        check_range(
            "amplitude",
            self.amplitude,
            spacing,
            0.1 * self.wavelength,
            true,
        )?;
        check_range("density", self.density, 0.0, f64::INFINITY, false)?;
        check_range("viscosity", self.viscosity, 0.0, f64::INFINITY, false)?;
        check_range("end_time", self.end_time, 0.0, f64::INFINITY, false)?;
        check_range("fit_from", self.fit_from, 0.0, self.end_time, false)?;
        let creeping = self.inertia_number(g);
        if creeping.is_nan() || creeping >= 0.1 {
            return Err(ParamError::new(
                "viscosity",
                self.viscosity,
                &format!("large enough that g/(nu^2 k^3) < 0.1 (the mode is then overdamped; here {creeping:.3})"),
            ));
        }
        Ok(())
    }

    /// Wavenumber k = 2π/λ (1/m).
    pub fn wavenumber(&self) -> f64 {
        2.0 * PI / self.wavelength
    }

    /// g/(ν²k³): the mode creeps (inertia negligible) when it is small.
    pub fn inertia_number(&self, g: f64) -> f64 {
        let nu = self.viscosity / self.density;
        g / (nu * nu * self.wavenumber().powi(3))
    }

    /// The creeping-flow rate ρg/(2μk) (1/s; the mode decays as e^{−rate t}).
    pub fn stokes_rate(&self, g: f64) -> f64 {
        self.density * g / (2.0 * self.viscosity * self.wavenumber())
    }

    /// The slow root of Lamb's deep-layer frequency equation, as a decay rate −s (1/s).
    pub fn lamb_rate(&self, g: f64) -> f64 {
        let (nu, k) = (self.viscosity / self.density, self.wavenumber());
        let f = |s: f64| {
            let m = (k * k + s / nu).max(0.0).sqrt();
            (s + 2.0 * nu * k * k).powi(2) + g * k - 4.0 * nu * nu * k.powi(3) * m
        };
        // f(0) = gk > 0; at max(−g/(νk), −νk²) f < 0 in the creeping regime.
        let (mut lo, mut hi) = ((-g / (nu * k)).max(-nu * k * k), 0.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if f(mid) > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        -0.5 * (lo + hi)
    }

    /// Build the layer: one wavelength, periodic in x, its surface at h + a₀ cos kx
    /// (the lattice's cell centres below it), on a no-slip plate.
    pub fn build(&self, params: &SolverParams) -> Result<Simulation<2>, SimError> {
        let g = params.gravity_vec::<2>()[1].abs();
        self.validate(params.spacing, g)?;
        let l0 = params.spacing;
        let mut p = Particles::<2>::new();
        let k = self.wavenumber();
        let columns = (self.wavelength / l0).round() as usize;
        for c in 0..columns {
            let x = (c as f64 + 0.5) * l0;
            let top = self.depth + self.amplitude * (k * x).cos();
            let mut y = 0.5 * l0;
            while y < top {
                p.push([x, y], Kind::Fluid, self.density);
                y += l0;
            }
        }
        Slab {
            lo: [0.0, 0.0],
            size: [columns as f64 * l0, 0.0],
            surface: 0.0,
            up: true,
            wall_layers: 2,
            dummy_layers: 2,
        }
        .build(&mut p, l0, self.density);
        let m = 5.0 * l0;
        let top = self.depth + self.amplitude + m;
        let dom = Domain::new([0.0, -m], [columns as f64 * l0, top]).with_periodic(0);
        Simulation::new(
            p,
            dom,
            params.clone(),
            Box::new(Newtonian {
                viscosity: self.viscosity,
            }),
            Vec::<Box<dyn WallMotion<2>>>::new(),
        )
    }
}

/// The mode's amplitude (2/λ) Σ l0² cos kx_i over the fluid (m).
pub fn mode_amplitude(sim: &Simulation<2>, wavelength: f64) -> f64 {
    let p = sim.particles();
    let (k, l0) = (2.0 * PI / wavelength, sim.consts().l0);
    let sum: f64 = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Fluid)
        .map(|i| (k * p.pos[i][0]).cos())
        .sum();
    2.0 * l0 * l0 * sum / wavelength
}

/// Records the mode's amplitude after every step.
#[derive(Clone, Debug, Default)]
pub struct AmplitudeProbe {
    /// Wavelength (m).
    pub wavelength: f64,
    /// End time (s).
    pub end_s: f64,
    /// (time s, amplitude m), the initial state first.
    pub series: Vec<(f64, f64)>,
}

impl Probe<2> for AmplitudeProbe {
    fn start(&mut self, sim: &Simulation<2>) {
        self.series = vec![(sim.time_s, mode_amplitude(sim, self.wavelength))];
    }
    fn record(&mut self, sim: &Simulation<2>, _: &StepInfo) {
        let a = mode_amplitude(sim, self.wavelength);
        self.series.push((sim.time_s, a));
    }
    fn finished(&self, sim: &Simulation<2>) -> bool {
        sim.time_s >= self.end_s
    }
    fn progress(&self, sim: &Simulation<2>) -> f64 {
        (sim.time_s / self.end_s).min(1.0)
    }
    fn save(&self) -> Value {
        json!({"wavelength": self.wavelength, "end_s": self.end_s, "series": self.series})
    }
    fn load(&mut self, v: &Value) -> Result<(), String> {
        let f = |k: &str| v[k].as_f64().ok_or(format!("missing {k}"));
        self.wavelength = f("wavelength")?;
        self.end_s = f("end_s")?;
        self.series = serde_json::from_value(v["series"].clone()).map_err(|e| e.to_string())?;
        Ok(())
    }
}

/// The measured decay rate against Lamb's and the creeping-flow rate.
#[derive(Clone, Debug, Serialize)]
pub struct SurfaceModeResult {
    /// Amplitude of the initial lattice surface (m).
    pub initial_amplitude_m: f64,
    /// Amplitude at the end (m).
    pub final_amplitude_m: f64,
    /// Least-squares slope of −ln a over the fit window (1/s).
    pub decay_rate_per_s: f64,
    /// Lamb's deep-layer rate (1/s).
    pub lamb_rate_per_s: f64,
    /// ρg/(2μk) (1/s).
    pub stokes_rate_per_s: f64,
    /// (measured − Lamb)/Lamb (%).
    pub rate_error_percent: f64,
}

/// Fit the recorded series and compare it with the references.
pub fn evaluate(
    sim: &Simulation<2>,
    probe: &AmplitudeProbe,
    cfg: &SurfaceModeConfig,
) -> SurfaceModeResult {
    let g = crate::vecn::norm(&sim.gravity());
    let window: Vec<(f64, f64)> = probe
        .series
        .iter()
        .filter(|(t, a)| *t >= cfg.fit_from && *a > 0.0)
        .map(|&(t, a)| (t, a.ln()))
        .collect();
    let rate = -slope(&window);
    let lamb = cfg.lamb_rate(g);
    SurfaceModeResult {
        initial_amplitude_m: probe.series.first().map_or(f64::NAN, |s| s.1),
        final_amplitude_m: probe.series.last().map_or(f64::NAN, |s| s.1),
        decay_rate_per_s: rate,
        lamb_rate_per_s: lamb,
        stokes_rate_per_s: cfg.stokes_rate(g),
        rate_error_percent: 100.0 * (rate - lamb) / lamb,
    }
}

/// Least-squares slope of y over x (NaN for fewer than two points).
fn slope(xy: &[(f64, f64)]) -> f64 {
    let n = xy.len() as f64;
    if xy.len() < 2 {
        return f64::NAN;
    }
    let (mx, my) = (
        xy.iter().map(|p| p.0).sum::<f64>() / n,
        xy.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = xy.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = xy.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    sxy / sxx
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lamb_root_is_the_creeping_rate_with_its_inertia_correction() {
        let cfg = SurfaceModeConfig::default();
        let g = 9.81;
        // ρg/(2μk) = 1000·9.81/(2·500·10π) = 0.31226 1/s; g/(ν²k³) = 1.26e-3.
        assert!((cfg.stokes_rate(g) - 0.312_26).abs() < 1e-5);
        let lamb = cfg.lamb_rate(g);
        let rel = lamb / cfg.stokes_rate(g) - 1.0;
        // Inertia makes the mode 4.75e-4 faster here (0.38 g/(ν²k³); the truncated
        // s² + 2νk² s + gk = 0 gives g/(4ν²k³)).
        assert!((rel - 4.751e-4).abs() < 1e-6, "{rel}");
        // The root satisfies Lamb's equation.
        let (nu, k) = (cfg.viscosity / cfg.density, cfg.wavenumber());
        let s = -lamb;
        let m = (k * k + s / nu).sqrt();
        let f = (s + 2.0 * nu * k * k).powi(2) + g * k - 4.0 * nu * nu * k.powi(3) * m;
        assert!(f.abs() < 1e-9 * g * k, "{f}");
    }

    #[test]
    fn the_lattice_layer_carries_the_initial_amplitude() {
        let params = SolverParams {
            spacing: 0.005,
            ..SolverParams::default()
        };
        let cfg = SurfaceModeConfig::default();
        let sim = cfg.build(&params).unwrap();
        // The staircase surface projects onto cos kx to within a fraction of l0.
        let a = mode_amplitude(&sim, cfg.wavelength);
        assert!((a - cfg.amplitude).abs() < 0.3 * params.spacing, "{a}");
    }

    #[test]
    fn bad_layers_are_refused() {
        let sp = 0.005;
        let bad = [
            SurfaceModeConfig {
                depth: 0.05,
                ..Default::default()
            },
            SurfaceModeConfig {
                amplitude: 0.001,
                ..Default::default()
            },
            SurfaceModeConfig {
                viscosity: 5.0,
                ..Default::default()
            },
        ];
        for cfg in bad {
            assert!(cfg.validate(sp, 9.81).is_err(), "{cfg:?}");
        }
        assert!(SurfaceModeConfig::default().validate(0.02, 9.81).is_err());
    }
}
