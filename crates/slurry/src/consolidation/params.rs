//! Parameters of the consolidation model of the JSCE F 522 bleeding test (or of any
//! column height), their defaults with their sources, and their validation.

use super::laws::{Permeability, YieldShape};
use crate::bleed1d::{bad, check_fractions, positive, Bleed1dError, Bleed1dParams};
use crate::settling::GRAVITY_M_S2;
use serde::{Deserialize, Serialize};

/// The effective specific surface of the bentonite S_b (m²/kg) calibrated so that Case-1
/// with the time-dependent rheology of Table 8 bleeds the measured 2.5 % in 24 h, every
/// other parameter at its [`ConsolidationParams`] default. Reproduce with
/// [`super::calibrate`] (`slurry-mps bleed-1d --calibrate`); the test
/// `calibrated_surface_is_reproducible` checks that the two agree.
pub const CALIBRATED_BENTONITE_SURFACE_M2_KG: f64 = 54_289.0;

/// Viscosity of the pore water at 20 °C (Pa·s), the default of
/// [`ConsolidationParams::water_viscosity_pa_s`].
pub const WATER_VISCOSITY_20C_PA_S: f64 = 1.002e-3;

/// Viscosity of water (Pa·s) at `t_c` (°C): the Vogel equation μ = A 10^(B/(T − C)),
/// A = 2.414e-5 Pa·s, B = 247.8 K, C = 140 K (within 2.5 % from 0 to 370 °C), scaled to
/// [`WATER_VISCOSITY_20C_PA_S`] at 20 °C (a factor 1.0002). 1.300 mPa·s at 10 °C and
/// 0.797 at 30 °C (tables: 1.306, 0.797).
pub fn water_viscosity_pa_s(t_c: f64) -> f64 {
    let vogel = |t: f64| 2.414e-5 * 10f64.powf(247.8 / (t + 273.15 - 140.0));
    WATER_VISCOSITY_20C_PA_S * vogel(t_c) / vogel(20.0)
}

/// How the permeability is given.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PermeabilityChoice {
    /// Kozeny–Carman from the specific surfaces of cement and bentonite (default).
    #[default]
    KozenyCarman,
    /// Richardson–Zaki/Stokes with a particle diameter (the Kynch model's drift).
    RichardsonZaki,
}

/// Whether the compressive yield stress ages.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum YieldAgeing {
    /// Py(φ0, t) = r τy(t), τy(t) the shear yield stress of the rheology history
    /// (default).
    #[default]
    FollowsYieldStress,
    /// Py(φ0) = r τy(0) at every age.
    None,
}

/// Parameters of the consolidation model. SI units; every field has a default (Case-1,
/// the paper's bag test). In TOML (`[case]` of `bleed-1d --config`) unknown fields are
/// errors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ConsolidationParams {
    /// Height the slurry is poured to, H0 (m; default 0.200, JSCE F 522; any height for a
    /// borehole).
    pub fill_height_m: f64,
    /// Duration (s; default 86 400 = 24 h).
    pub duration_s: f64,
    /// Material age when the column is filled (s since mixing; default 0).
    pub age_at_start_s: f64,
    /// Initial water volume fraction (–; default Case-1, Table 3 convention: 0.91061).
    pub water_volume_fraction: f64,
    /// Initial cement volume fraction (–; default Case-1: 0.07977).
    pub cement_volume_fraction: f64,
    /// Initial bentonite volume fraction (–; default Case-1: 0.00963).
    pub bentonite_volume_fraction: f64,
    /// Pore-water density (kg/m³; default 1000).
    pub water_density_kg_m3: f64,
    /// Cement grain density (kg/m³; default 3140, Section 3.1).
    pub cement_density_kg_m3: f64,
    /// Bentonite grain density (kg/m³; default 2600, Section 3.1).
    pub bentonite_density_kg_m3: f64,
    /// Pore-water viscosity μ (Pa·s; default 1.002e-3, water at 20 °C; the studies at
    /// another temperature set [`water_viscosity_pa_s`] of it).
    pub water_viscosity_pa_s: f64,
    /// Permeability law (default `kozeny-carman`).
    pub permeability: PermeabilityChoice,
    /// Specific surface of the cement (m²/kg; default 330, the paper's Blaine fineness
    /// 3300 cm²/g).
    pub cement_specific_surface_m2_kg: f64,
    /// Effective specific surface of the bentonite that the pore water flows past (m²/kg;
    /// default [`CALIBRATED_BENTONITE_SURFACE_M2_KG`]). THE calibrated constant; compare
    /// the external (N₂-BET) surface of bentonites, 18–208 m²/g (docs/bleeding-1d.md).
    pub bentonite_specific_surface_m2_kg: f64,
    /// Kozeny constant C (–; default 5, Carman 1937).
    pub kozeny_constant: f64,
    /// Particle diameter of the `richardson-zaki` permeability (m; default 100 µm).
    pub particle_diameter_m: f64,
    /// Exponent n of the `richardson-zaki` permeability (–; default 4.65).
    pub hindrance_exponent: f64,
    /// Gel point φg in total solid fraction (–; default 0.045; must lie below φ0, since the
    /// mix has a measured yield stress; range in docs/bleeding-1d.md).
    pub gel_point: f64,
    /// Exponent m of Py = P ((φ/φg)^m − 1) (–; default 5; range 3–9 in docs/bleeding-1d.md).
    pub yield_exponent: f64,
    /// r = Py(φ0, t)/τy(t): compressive over shear yield stress of the network (–; default
    /// 5, inside the 3–10 quoted for flocculated mineral suspensions; docs/bleeding-1d.md).
    pub compressive_to_shear_ratio: f64,
    /// Ageing of Py (default `follows-yield-stress`).
    pub yield_ageing: YieldAgeing,
    /// Cells over the column (default 400).
    pub cells: usize,
    /// Largest time step (s; default 60; resolves the ageing of the rheology).
    pub max_time_step_s: f64,
    /// Interval of the kinetics series (s; default 600 = 10 min).
    pub output_interval_s: f64,
}

impl Default for ConsolidationParams {
    /// Case-1 in the paper's bag test.
    fn default() -> Self {
        Self::for_case("Case-1").expect("Case-1 is a built-in paper case")
    }
}

impl ConsolidationParams {
    /// Defaults with the composition of a paper case (the same as the Kynch model's:
    /// Table 3 convention, Section 3.1 densities).
    pub fn for_case(case: &str) -> Result<Self, Bleed1dError> {
        Ok(Self::with_composition_of(&Bleed1dParams::for_case(case)?))
    }

    /// Defaults with the composition (fill height, duration, volume fractions,
    /// densities) of the Kynch parameters `k`.
    pub fn with_composition_of(k: &Bleed1dParams) -> Self {
        Self {
            fill_height_m: k.fill_height_m,
            duration_s: k.duration_s,
            age_at_start_s: 0.0,
            water_volume_fraction: k.water_volume_fraction,
            cement_volume_fraction: k.cement_volume_fraction,
            bentonite_volume_fraction: k.bentonite_volume_fraction,
            water_density_kg_m3: k.water_density_kg_m3,
            cement_density_kg_m3: k.cement_density_kg_m3,
            bentonite_density_kg_m3: k.bentonite_density_kg_m3,
            water_viscosity_pa_s: WATER_VISCOSITY_20C_PA_S,
            permeability: PermeabilityChoice::KozenyCarman,
            cement_specific_surface_m2_kg: 330.0,
            bentonite_specific_surface_m2_kg: CALIBRATED_BENTONITE_SURFACE_M2_KG,
            kozeny_constant: 5.0,
            particle_diameter_m: 1e-4,
            hindrance_exponent: 4.65,
            gel_point: 0.045,
            yield_exponent: 5.0,
            compressive_to_shear_ratio: 5.0,
            yield_ageing: YieldAgeing::FollowsYieldStress,
            cells: 400,
            max_time_step_s: 60.0,
            output_interval_s: 600.0,
        }
    }

    /// Total initial solid fraction φ0 (–).
    pub fn initial_solid_fraction(&self) -> f64 {
        self.cement_volume_fraction + self.bentonite_volume_fraction
    }

    /// Volume-weighted solid density (kg/m³).
    pub fn solid_density_kg_m3(&self) -> f64 {
        (self.cement_volume_fraction * self.cement_density_kg_m3
            + self.bentonite_volume_fraction * self.bentonite_density_kg_m3)
            / self.initial_solid_fraction()
    }

    /// Δρ = solids − water (kg/m³).
    pub fn buoyant_density_kg_m3(&self) -> f64 {
        self.solid_density_kg_m3() - self.water_density_kg_m3
    }

    /// Specific surface per solid volume of the mix's solids (1/m).
    pub fn specific_surface_per_m(&self) -> f64 {
        (self.cement_volume_fraction
            * self.cement_density_kg_m3
            * self.cement_specific_surface_m2_kg
            + self.bentonite_volume_fraction
                * self.bentonite_density_kg_m3
                * self.bentonite_specific_surface_m2_kg)
            / self.initial_solid_fraction()
    }

    /// The permeability law.
    pub fn permeability_law(&self) -> Permeability {
        match self.permeability {
            PermeabilityChoice::KozenyCarman => Permeability::KozenyCarman {
                specific_surface_per_m: self.specific_surface_per_m(),
                kozeny_constant: self.kozeny_constant,
            },
            PermeabilityChoice::RichardsonZaki => Permeability::RichardsonZaki {
                diameter_m: self.particle_diameter_m,
                exponent: self.hindrance_exponent,
            },
        }
    }

    /// The yield shape.
    pub fn yield_shape(&self) -> YieldShape {
        YieldShape {
            gel_point: self.gel_point,
            exponent: self.yield_exponent,
        }
    }

    /// Gravity (m/s²).
    pub fn gravity_m_s2(&self) -> f64 {
        GRAVITY_M_S2
    }

    /// Check every range; the error names the field and the allowed range.
    pub fn validate(&self) -> Result<(), Bleed1dError> {
        self.check_positive()?;
        let phi0 = self.check_composition()?;
        if !(self.gel_point > 0.0 && self.gel_point < 0.64) {
            return Err(bad(
                "gel_point (-; total solid fraction)",
                self.gel_point,
                "must be in (0, 0.64)",
            ));
        }
        let _ = phi0;
        if !(10..=100_000).contains(&self.cells) {
            return Err(bad("cells", self.cells as f64, "must be in [10, 100000]"));
        }
        Ok(())
    }

    /// Lengths, times, densities, viscosity and the laws' constants are positive.
    fn check_positive(&self) -> Result<(), Bleed1dError> {
        let pos = positive;
        pos("fill_height_m (m; the column height)", self.fill_height_m)?;
        pos("duration_s (s)", self.duration_s)?;
        pos("water_density_kg_m3 (kg/m3)", self.water_density_kg_m3)?;
        pos("cement_density_kg_m3 (kg/m3)", self.cement_density_kg_m3)?;
        pos(
            "bentonite_density_kg_m3 (kg/m3)",
            self.bentonite_density_kg_m3,
        )?;
        pos("water_viscosity_pa_s (Pa s)", self.water_viscosity_pa_s)?;
        pos("max_time_step_s (s)", self.max_time_step_s)?;
        pos("output_interval_s (s)", self.output_interval_s)?;
        pos(
            "compressive_to_shear_ratio (-; Py(phi0)/tau_y)",
            self.compressive_to_shear_ratio,
        )?;
        pos("yield_exponent (-)", self.yield_exponent)?;
        match self.permeability {
            PermeabilityChoice::KozenyCarman => {
                pos(
                    "cement_specific_surface_m2_kg (m2/kg)",
                    self.cement_specific_surface_m2_kg,
                )?;
                pos(
                    "bentonite_specific_surface_m2_kg (m2/kg)",
                    self.bentonite_specific_surface_m2_kg,
                )?;
                pos("kozeny_constant (-)", self.kozeny_constant)?;
            }
            PermeabilityChoice::RichardsonZaki => {
                pos("particle_diameter_m (m)", self.particle_diameter_m)?;
                if !(0.0..=20.0).contains(&self.hindrance_exponent) {
                    return Err(bad(
                        "hindrance_exponent (-)",
                        self.hindrance_exponent,
                        "must be in [0, 20]",
                    ));
                }
            }
        }
        if !(self.age_at_start_s >= 0.0 && self.age_at_start_s.is_finite()) {
            return Err(bad(
                "age_at_start_s (s)",
                self.age_at_start_s,
                "must be >= 0",
            ));
        }
        Ok(())
    }

    /// The fractions lie in [0, 1] and sum to 1, the solids are denser than water;
    /// returns φ0.
    fn check_composition(&self) -> Result<f64, Bleed1dError> {
        let phi0 = check_fractions(
            self.water_volume_fraction,
            self.cement_volume_fraction,
            self.bentonite_volume_fraction,
        )?;
        if !(phi0 > 0.0 && phi0 < 0.64) {
            return Err(bad(
                "cement + bentonite volume fraction",
                phi0,
                "must be in (0, 0.64)",
            ));
        }
        if self.buoyant_density_kg_m3() <= 0.0 {
            return Err(bad(
                "solid density (volume-weighted, kg/m3)",
                self.solid_density_kg_m3(),
                format!(
                    "must exceed the water density {} kg/m3",
                    self.water_density_kg_m3
                ),
            ));
        }
        Ok(phi0)
    }

    /// The gel point lies below φ0, as the compressive yield stress tied to the shear
    /// yield stress needs (the mix is a network: it has a yield stress).
    pub fn check_network(&self) -> Result<(), Bleed1dError> {
        let phi0 = self.initial_solid_fraction();
        if !(self.gel_point > 0.0 && self.gel_point < phi0) {
            return Err(bad(
                "gel_point (-; total solid fraction)",
                self.gel_point,
                format!(
                    "must be in (0, initial solid fraction {phi0:.4}): the mix has a yield stress, so it is a network from the start"
                ),
            ));
        }
        Ok(())
    }
}
