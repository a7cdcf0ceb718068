//! Set-up of the cylinder flow test.

use crate::rheology::{RheologyParams, ViscosityLaw};
use mps_core::params::{check_range, ParamError, WallSlip};
use serde::{Deserialize, Serialize};

/// Full model or a symmetric part of it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Symmetry {
    /// One quadrant with two free-slip mirror planes through the axis (3-D); in 2-D one
    /// half with one mirror plane. Default: 4× (2×) fewer particles, and the same spread
    /// as the full model within 2 % (docs/validation.md).
    #[default]
    Quarter,
    /// The whole cylinder and plate.
    Full,
}

/// How the quarter (2-D: half) model's symmetry planes act on the pressure.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum SymmetryPressure {
    /// `images` with the viscous stress operator, `walls` with the Laplacian (the
    /// default: the Laplacian's runs, the built-in emulator among them, stay as they
    /// were; the stress operator's quarter model is the full model's, docs/decisions.md).
    #[default]
    Auto,
    /// The free-slip wall and dummy particles behind the planes take part in the
    /// number density and the PPE as walls.
    Walls,
    /// The pressure passes see the mirror images of the particles in front of the
    /// planes instead of the particles behind them (`mps_core::symmetry`): the number
    /// density, the PPE and the pressure gradient of the full model, restricted to
    /// mirror-symmetric flows. The wall particles stay for the viscous operators and
    /// the wall guard.
    Images,
}

/// The cylinder flow test. SI units; the CLI takes millimetres.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FlowTestConfig {
    /// Cylinder inner diameter (m, default 0.08: JHS A 313).
    pub cylinder_diameter_m: f64,
    /// Cylinder height = fill height (m, default 0.08).
    pub cylinder_height_m: f64,
    /// Slurry density (kg/m³, default 1191: the paper's Table 2).
    pub density_kg_m3: f64,
    /// Rheological parameters (default: the paper's Case-1 at 0 min, Table 8).
    pub rheology: RheologyParams,
    /// Viscosity law (default `bi-viscosity`, the paper's).
    pub law: ViscosityLaw,
    /// Cylinder lift speed (m/s, default 0.5). The paper does not state it. It must be
    /// fast for the measured 0.3–0.4 s stoppage times to be possible at all: at 0.5 m/s
    /// the cylinder clears the 80 mm sample in 0.17 s (ramp included).
    pub lift_speed_m_s: f64,
    /// Time to accelerate the cylinder to the lift speed (s, default 0.01).
    pub lift_ramp_s: f64,
    /// Plate wall condition (default `no-slip`: glass plate).
    pub plate: WallSlip,
    /// Cylinder wall condition (default `free-slip`). With no-slip the high unyielded
    /// viscosity glues a film of slurry to the rising shell, which later drips back onto
    /// the pancake from up to 0.1 m (seen as 1 m/s particles after the spread stopped).
    pub cylinder_wall: WallSlip,
    /// Full model or quarter (default quarter).
    pub symmetry: Symmetry,
    /// How the quarter model's symmetry planes act on the pressure (default `auto`;
    /// ignored by the full model).
    pub symmetry_pressure: SymmetryPressure,
    /// Plate radius (m). Default (None): `plate_radius_factor` × the Roussel–Coussot
    /// stop radius for the yield stress, at least 2 × the cylinder diameter, at most 0.4 m.
    pub plate_radius_m: Option<f64>,
    /// Factor on the Roussel–Coussot stop radius of the default plate radius (default
    /// 1.3; the emulator design uses 2, for the inertial overshoot of thin slurries).
    pub plate_radius_factor: f64,
    /// Wall-particle layers of the cylinder shell (default 3; all of them are wall
    /// particles so that the slurry is held on both faces).
    pub cylinder_layers: usize,
    /// Wall layers of the plate and symmetry planes (default 2).
    pub wall_layers: usize,
    /// Dummy layers behind them (default 1).
    pub dummy_layers: usize,
    /// Gravity (m/s², default 9.81).
    pub gravity_m_s2: f64,
    /// Stop rule for the flow: the paper's stoppage time.
    pub stop: StopRuleConfig,
    /// Arrest rule: when the spread is read and the run ends.
    pub arrest: ArrestRuleConfig,
}

/// When the flow counts as stopped. A bi-viscosity fluid never stops exactly (it creeps
/// at about τy/μ_y); the flow is "stopped" at the first time t_s after which the
/// equivalent-area front radius advances by less than `speed_m_s × hold_s` within the
/// following `hold_s` seconds (and the cylinder has been lifted clear).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StopRuleConfig {
    /// Front speed below which the flow counts as stopped (m/s, default 0.01).
    pub speed_m_s: f64,
    /// Hold time over which the front must stay that slow (s, default 0.2).
    pub hold_s: f64,
    /// Give up (report "not stopped") after this much simulated time (s, default 4).
    pub max_time_s: f64,
    /// Sampling interval of the measurements (s, default 0.005).
    pub sample_s: f64,
}

/// When the spread is read: the flow has "visibly stopped" at the first sample time t_a
/// (after the lift) at which the least-squares slope of the two-line front radius
/// (half the mean of the x and y spreads) over the preceding `window_s` is below
/// `speed_m_s`. The run ends there (or at `stop.max_time_s`, reported as not arrested).
/// The stop rule above fires earlier, while the deposit still spreads in plastic flow;
/// its reading stays in the results as `spread_stop_rule` (docs/decisions.md, "The flow
/// test's reading").
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ArrestRuleConfig {
    /// Front-radius speed below which the spread counts as arrested (m/s, default 0.001:
    /// the diameter grows by less than 2 mm, a fifth of the 10 mm ring spacing, per second).
    pub speed_m_s: f64,
    /// Window of the slope fit (s, default 0.5).
    pub window_s: f64,
}

impl Default for ArrestRuleConfig {
    fn default() -> Self {
        Self {
            speed_m_s: 0.001,
            window_s: 0.5,
        }
    }
}

impl Default for StopRuleConfig {
    fn default() -> Self {
        Self {
            speed_m_s: 0.01,
            hold_s: 0.2,
            max_time_s: 4.0,
            sample_s: 0.005,
        }
    }
}

impl Default for FlowTestConfig {
    fn default() -> Self {
        Self {
            cylinder_diameter_m: 0.08,
            cylinder_height_m: 0.08,
            density_kg_m3: 1191.0,
            rheology: RheologyParams::default(),
            law: ViscosityLaw::BiViscosity,
            lift_speed_m_s: 0.5,
            lift_ramp_s: 0.01,
            plate: WallSlip::NoSlip,
            cylinder_wall: WallSlip::FreeSlip,
            symmetry: Symmetry::Quarter,
            symmetry_pressure: SymmetryPressure::Auto,
            plate_radius_m: None,
            plate_radius_factor: 1.3,
            cylinder_layers: 3,
            wall_layers: 2,
            dummy_layers: 1,
            gravity_m_s2: 9.81,
            stop: StopRuleConfig::default(),
            arrest: ArrestRuleConfig::default(),
        }
    }
}

impl FlowTestConfig {
    /// Sample volume of the filled cylinder, π D² H / 4 (m³).
    pub fn sample_volume_m3(&self) -> f64 {
        std::f64::consts::PI * self.cylinder_diameter_m.powi(2) / 4.0 * self.cylinder_height_m
    }

    /// Roussel–Coussot (2005) thin-layer stop diameter for volume `omega_m3` (m):
    /// R = (225 ρ g Ω² / (128 π² τy))^(1/5); None if τy = 0 (no stop).
    pub fn roussel_coussot_diameter_m(&self, omega_m3: f64) -> Option<f64> {
        let ty = self.rheology.yield_stress_pa;
        (ty > 0.0).then(|| {
            let pi2 = std::f64::consts::PI.powi(2);
            2.0 * (225.0 * self.density_kg_m3 * self.gravity_m_s2 * omega_m3.powi(2)
                / (128.0 * pi2 * ty))
                .powf(0.2)
        })
    }

    /// Liu & Mei (1989) plane heap: half-length L from τy = 9 ρ g A² / (32 L³), for a
    /// heap of cross-section area `area_m2` (m²); None if τy = 0.
    pub fn heap_half_length_m(&self, area_m2: f64) -> Option<f64> {
        let ty = self.rheology.yield_stress_pa;
        (ty > 0.0).then(|| {
            (9.0 * self.density_kg_m3 * self.gravity_m_s2 * area_m2.powi(2) / (32.0 * ty))
                .powf(1.0 / 3.0)
        })
    }

    /// The plate radius used (m).
    pub fn plate_radius_for(&self, dim: usize) -> f64 {
        if let Some(r) = self.plate_radius_m {
            return r;
        }
        let d = self.cylinder_diameter_m;
        let stop = if dim == 3 {
            self.roussel_coussot_diameter_m(self.sample_volume_m3())
                .map(|x| 0.5 * x)
        } else {
            self.heap_half_length_m(d * self.cylinder_height_m)
        };
        let r = stop.map_or(0.4, |s| self.plate_radius_factor * s);
        r.max(2.0 * d).min(0.4)
    }

    /// Range checks against the particle spacing `l0` (m); the error names the field.
    pub fn validate(&self, l0: f64) -> Result<(), ParamError> {
        check_range(
            "cylinder_diameter_m",
            self.cylinder_diameter_m,
            0.0,
            f64::INFINITY,
            false,
        )?;
        check_range(
            "cylinder_height_m",
            self.cylinder_height_m,
            0.0,
            f64::INFINITY,
            false,
        )?;
        check_range(
            "density_kg_m3",
            self.density_kg_m3,
            0.0,
            f64::INFINITY,
            false,
        )?;
        self.rheology
            .validate()
            .map_err(|m| ParamError::new("rheology", "", &m.to_string()))?;
        check_range("lift_speed_m_s", self.lift_speed_m_s, 0.0, 100.0, false)?;
        check_range("lift_ramp_s", self.lift_ramp_s, 0.0, 10.0, true)?;
        check_range("gravity_m_s2", self.gravity_m_s2, 0.0, 100.0, false)?;
        check_range("stop.speed_m_s", self.stop.speed_m_s, 0.0, 10.0, false)?;
        check_range("stop.hold_s", self.stop.hold_s, 0.0, 100.0, false)?;
        check_range("stop.max_time_s", self.stop.max_time_s, 0.0, 1e4, false)?;
        check_range("arrest.speed_m_s", self.arrest.speed_m_s, 0.0, 10.0, false)?;
        check_range(
            "arrest.window_s",
            self.arrest.window_s,
            4.0 * self.stop.sample_s,
            100.0,
            true,
        )?;
        check_range(
            "stop.sample_s",
            self.stop.sample_s,
            0.0,
            self.stop.hold_s,
            false,
        )?;
        if !(l0 > 0.0 && l0 < 0.1 * self.cylinder_diameter_m.min(self.cylinder_height_m)) {
            return Err(ParamError::new(
                "particle size",
                l0,
                &format!(
                    "> 0 and smaller than a tenth of the cylinder ({} m)",
                    0.1 * self.cylinder_diameter_m.min(self.cylinder_height_m)
                ),
            ));
        }
        check_range(
            "plate_radius_factor",
            self.plate_radius_factor,
            1.0,
            10.0,
            true,
        )?;
        check_range(
            "plate_radius_factor",
            self.plate_radius_factor,
            1.0,
            10.0,
            true,
        )?;
        if let Some(r) = self.plate_radius_m {
            check_range(
                "plate_radius_m",
                r,
                0.5 * self.cylinder_diameter_m + 4.0 * l0,
                10.0,
                true,
            )?;
        }
        if self.cylinder_layers < 2 {
            return Err(ParamError::new(
                "cylinder_layers",
                self.cylinder_layers,
                ">= 2",
            ));
        }
        if self.wall_layers < 2 {
            return Err(ParamError::new("wall_layers", self.wall_layers, ">= 2"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roussel_coussot_matches_validation_md() {
        // validation.md §4: ρ = 1191, Ω = 4.021e-4 m³: 10 Pa → 255 mm, 20 → 222, 40 → 193.
        let mut c = FlowTestConfig::default();
        let omega = c.sample_volume_m3();
        assert!((omega - 4.021e-4).abs() < 1e-7);
        for (ty, d_mm) in [(10.0, 255.0), (20.0, 222.0), (40.0, 193.0)] {
            c.rheology.yield_stress_pa = ty;
            let d = c.roussel_coussot_diameter_m(omega).unwrap() * 1e3;
            assert!((d - d_mm).abs() < 1.0, "{ty} Pa: {d} mm");
        }
    }

    #[test]
    fn validate_rejects_coarse_particles() {
        let c = FlowTestConfig::default();
        assert!(c.validate(0.002).is_ok());
        let e = c.validate(0.008).unwrap_err();
        assert_eq!(e.field, "particle size");
    }
}
