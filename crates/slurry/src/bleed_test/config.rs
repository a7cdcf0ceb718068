//! Set-up of the MPS bleeding test: geometry, mix, densities, drift law, time scaling.

use crate::bleed1d::{
    paper_source, ArrestChoice, Bleed1dError, Bleed1dParams, ViscosityHistory,
    CALIBRATED_SETTLING_DIAMETER_M, CALIBRATED_SETTLING_DIAMETER_TABLE4_M,
};
use crate::mix::paper_case;
use crate::paper::paper;
use crate::rheology::{AgeingSource, ConstantSource, RheologyParams, ViscosityLaw};
use crate::settling::{
    SettlingParticle, StokesDrift, ViscosityChoice, BERIS_CRITICAL_YIELD_NUMBER, GRAVITY_M_S2,
    RANDOM_CLOSE_PACKING, RICHARDSON_ZAKI_EXPONENT,
};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Phase code of water particles (`Particles::phase`).
pub const WATER: u8 = 0;
/// Phase code of cement particles.
pub const CEMENT: u8 = 1;
/// Phase code of bentonite particles.
pub const BENTONITE: u8 = 2;

/// Default time-scale factor S: physical seconds per simulated second. 24 h then take
/// 86 400 / S = 0.432 s of simulated time, about 856 MPS steps at l0 = 1 mm
/// (Δt = 0.05 √(l0/g) = 0.5 ms); one step carries Δt_phys = 101 s of settling, at most
/// 0.51 l0 of drift (Case-1). Converged: S = 1e5 / 2e5 / 4e5 give the same 24 h
/// reading at 1 mm (docs/bleeding-mps.md).
pub const DEFAULT_TIME_SCALE: f64 = 200_000.0;

/// Errors of the bleeding-test set-up.
#[derive(Debug, Error)]
pub enum BleedTestError {
    /// A field is outside its allowed range.
    #[error("{field} = {value}: {allowed}")]
    Invalid {
        /// Field name (with unit).
        field: &'static str,
        /// Offending value.
        value: f64,
        /// Allowed range, in words.
        allowed: String,
    },
    /// Unknown case, or no rheology for it.
    #[error(transparent)]
    Case(#[from] Bleed1dError),
    /// Solver set-up or step failure.
    #[error(transparent)]
    Sim(#[from] mps_core::SimError),
    /// The consolidation column behind the rows failed.
    #[error(transparent)]
    Consolidation(#[from] crate::consolidation::ConsolidationError),
    /// Output failure.
    #[error("writing {path}: {source}")]
    Io {
        /// File.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
}

/// Which particle densities the three phases carry.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum DensityChoice {
    /// The paper's scaled Table 4 values: water 1000, cement 2849, bentonite 1093 kg/m³
    /// (default, as the issue asks).
    #[default]
    Table4,
    /// The true densities from the specific gravities of Section 3.1 (1000, 3140, 2600),
    /// as the 1-D model uses.
    True,
}

/// The neighbourhood over which a settling grain's local solid fraction φ (which sets
/// its hindered speed) is counted, on the material sites.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FractionNeighbourhood {
    /// The grain's own material row across the whole section (default): the
    /// horizontal average a cell of the 1-D model takes, one row high. With the layered
    /// phase assignment every row starts at φ0 (±1 grain), all grains of a row move
    /// together, and the clear-water front descends at Kynch's v(φ0) without smearing.
    #[default]
    Row,
    /// The sites within r = `fraction_radius_factor` l0 of the grain's site (28 in 2-D
    /// at r = 3). The sampling noise of φ (σφ ≈ 0.054 at φ = 0.09) makes the hindered
    /// speeds of neighbouring grains differ by ±28 % (Richardson–Zaki n = 4.65), which
    /// smears the clear-water front over several rows (measured: Case-1 time-dependent
    /// at 1 mm 0.50 % against the 1-D twin's 1.93 %, docs/bleeding-mps.md).
    Sphere,
}

/// Which density the MPS solver gives the fluid particles.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SolverDensity {
    /// Every fluid particle carries the mix density Σ φk ρk (default). The phase
    /// densities then enter only the drift law: the settling is the drift law's,
    /// over physical (scaled) time. With per-phase densities a 1 mm "cement particle"
    /// of 2849 kg/m³ sinks through the mixture on *simulated* time (its buoyant stress
    /// Δρ g l0 ≈ 18 Pa exceeds τy ≈ 2 Pa), a settling that the time scaling does not
    /// scale (docs/bleeding-mps.md).
    #[default]
    Mixture,
    /// Each fluid particle carries its phase's density (water, cement, bentonite).
    Phase,
}

/// The MPS bleeding test. SI units (the CLI takes millimetres). Every field has a
/// default (Case-1, time-dependent, the paper's bag test in 2-D cross-section); in TOML
/// (`[case]` of `bleed --config`) unknown fields are errors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BleedTestConfig {
    /// Paper case whose Table 8 rheology the slurry follows (default `Case-1`).
    pub case: String,
    /// How the solids move (default `consolidation`: the rows follow the 1-D
    /// consolidation column of `bleed-1d`, [`super::row_flux`]; `kynch`: Stokes drift
    /// with Kynch fluxes and the wall-plug arrest).
    pub bleeding_model: crate::bleeding_model::BleedingModelChoice,
    /// Time-dependent (Table 8 at 0/30/60 min, linear, held after 60 min) or constant
    /// (the 0 min values) rheology (default time-dependent).
    pub history: ViscosityHistory,
    /// Constant rheology replacing the case's Table 8 history (default none; used by
    /// the Stokes check with τy = 0, a Newtonian fluid).
    pub rheology_override: Option<RheologyParams>,
    /// Viscosity law of the mixture (default `bi-viscosity`, the paper's).
    pub law: ViscosityLaw,
    /// Site temperature (°C, −10 to 60; default none = the paper's 20 °C). The rheology,
    /// measured at 20 °C, then ages on the Arrhenius equivalent age
    /// ([`crate::temperature::AtTemperature`]).
    pub temperature_c: Option<f64>,
    /// Column width (m, default 0.05): the width of the 2-D cross-section, the side of
    /// the square 3-D section. The bag is 50 mm in diameter.
    pub column_width_m: f64,
    /// Fill height H (m, default 0.200).
    pub fill_height_m: f64,
    /// Bag height (m, default 0.300): the wall height of the tank.
    pub bag_height_m: f64,
    /// Test duration (s, default 86 400 = 24 h).
    pub duration_s: f64,
    /// Material age at the start (s since mixing, default 0).
    pub age_at_start_s: f64,
    /// Water volume fraction (–, default: the case's mix in the Table 3 convention,
    /// Case-1 0.91061). The three fractions must sum to 1 within ±0.005.
    pub water_volume_fraction: f64,
    /// Cement volume fraction (–, default Case-1 0.07977).
    pub cement_volume_fraction: f64,
    /// Bentonite volume fraction (–, default Case-1 0.00963).
    pub bentonite_volume_fraction: f64,
    /// Water particle density (kg/m³, > 0; default 1000).
    pub water_density_kg_m3: f64,
    /// Cement particle density (kg/m³, > 0; default 2849, Table 4 scaled).
    pub cement_density_kg_m3: f64,
    /// Bentonite particle density (kg/m³, > 0; default 1093, Table 4 scaled).
    pub bentonite_density_kg_m3: f64,
    /// Density of the fluid particles in the MPS solver (default `mixture`).
    pub solver_density: SolverDensity,
    /// Settling diameter of the cement phase (m; default the floc diameter calibrated on
    /// Case-1 time-dependent with the 1-D twin of this model: 533.3 µm with the Table 4
    /// densities, 469.4 µm with the true ones; no calibration on the MPS runs
    /// themselves).
    pub cement_settling_diameter_m: f64,
    /// Settling diameter of the bentonite phase (m; default the same as the cement's).
    pub bentonite_settling_diameter_m: f64,
    /// Settle cement and bentonite as one floc (true, default, as the 1-D model) or
    /// each with its own density and diameter (false). The floc has the
    /// volume-weighted mean density and diameter of the two solid phases; with the
    /// Table 4 densities (bentonite 1093 kg/m³, Δρ = 93 kg/m³) separate phases leave
    /// the bentonite dispersed over most of the column after 24 h (docs/bleeding-mps.md).
    pub lumped_solids: bool,
    /// Viscosity in Stokes' law (default `apparent-viscosity`, as the 1-D model).
    pub viscosity: ViscosityChoice,
    /// Richardson–Zaki exponent n (–, default 4.65; 0 = no hindrance).
    pub hindrance_exponent: f64,
    /// Packing limit φmax (–, default 0.64).
    pub max_packing_fraction: f64,
    /// Yield-stress arrest (default `wall-plug`, R = half the column width, with the
    /// mix's solid content: as the 1-D model).
    pub arrest: ArrestChoice,
    /// Critical yield number of the `particle-yield` arrest (–, default 0.048).
    pub critical_yield_number: f64,
    /// Time-scale factor S (physical s per simulated s, ≥ 1; default
    /// [`DEFAULT_TIME_SCALE`]). The rheology ages on physical time t = age0 + S t_sim;
    /// each MPS step moves the solids by their drift over Δt_phys = S Δt_sim.
    pub time_scale: f64,
    /// Seed of the phase assignment (default 1).
    pub seed: u64,
    /// Where the local solid fraction of a settling grain is counted (default `row`).
    pub fraction_neighbourhood: FractionNeighbourhood,
    /// Radius of the `sphere` neighbourhood of the local solid fraction, in units of l0
    /// (default 3.0: 28 neighbours in 2-D; > 1; unused by `row`).
    pub fraction_radius_factor: f64,
    /// Interval of the kinetics series (physical s, default 600).
    pub kinetics_interval_s: f64,
    /// Wall layers of the bag (default 2).
    pub wall_layers: usize,
    /// Dummy layers behind them (default 2).
    pub dummy_layers: usize,
    /// Gravity (m/s², default 9.81).
    pub gravity_m_s2: f64,
}

impl Default for BleedTestConfig {
    /// Case-1, time-dependent, Table 4 densities.
    fn default() -> Self {
        Self::for_case(
            "Case-1",
            ViscosityHistory::TimeDependent,
            DensityChoice::Table4,
        )
        .expect("Case-1 is a built-in paper case")
    }
}

/// A [`BleedTestError::Invalid`] of `field`.
fn bad(field: &'static str, value: f64, allowed: impl Into<String>) -> BleedTestError {
    BleedTestError::Invalid {
        field,
        value,
        allowed: allowed.into(),
    }
}

impl BleedTestConfig {
    /// Defaults for a paper case: its mix fractions (Table 3 convention), the chosen
    /// densities, the Table 8 history.
    pub fn for_case(
        case: &str,
        history: ViscosityHistory,
        densities: DensityChoice,
    ) -> Result<Self, BleedTestError> {
        let p1 = Bleed1dParams::for_case(case)?;
        let bm = &paper().bleeding_model;
        let (rw, rc, rb) = match densities {
            DensityChoice::Table4 => (
                bm.particle_density_kg_m3.water,
                bm.particle_density_kg_m3.cement,
                bm.particle_density_kg_m3.bentonite,
            ),
            DensityChoice::True => {
                let sg = paper_case(case)
                    .map_err(Bleed1dError::from)?
                    .specific_gravity;
                (1000.0 * sg.water, 1000.0 * sg.cement, 1000.0 * sg.bentonite)
            }
        };
        // The one calibrated constant, for the chosen density set.
        let diameter = match densities {
            DensityChoice::Table4 => CALIBRATED_SETTLING_DIAMETER_TABLE4_M,
            DensityChoice::True => CALIBRATED_SETTLING_DIAMETER_M,
        };
        Ok(Self {
            case: case.to_string(),
            bleeding_model: Default::default(),
            history,
            rheology_override: None,
            law: ViscosityLaw::BiViscosity,
            temperature_c: None,
            column_width_m: bm.column_diameter_m(),
            fill_height_m: bm.fill_height_m(),
            bag_height_m: bm.bag_height_mm * 1e-3,
            duration_s: bm.duration_s(),
            age_at_start_s: 0.0,
            water_volume_fraction: p1.water_volume_fraction,
            cement_volume_fraction: p1.cement_volume_fraction,
            bentonite_volume_fraction: p1.bentonite_volume_fraction,
            water_density_kg_m3: rw,
            cement_density_kg_m3: rc,
            bentonite_density_kg_m3: rb,
            solver_density: SolverDensity::Mixture,
            cement_settling_diameter_m: diameter,
            bentonite_settling_diameter_m: diameter,
            lumped_solids: true,
            viscosity: ViscosityChoice::ApparentViscosity,
            hindrance_exponent: RICHARDSON_ZAKI_EXPONENT,
            max_packing_fraction: RANDOM_CLOSE_PACKING,
            arrest: ArrestChoice::WallPlug,
            critical_yield_number: BERIS_CRITICAL_YIELD_NUMBER,
            time_scale: DEFAULT_TIME_SCALE,
            seed: 1,
            fraction_neighbourhood: FractionNeighbourhood::Row,
            fraction_radius_factor: 3.0,
            kinetics_interval_s: 600.0,
            wall_layers: 2,
            dummy_layers: 2,
            gravity_m_s2: GRAVITY_M_S2,
        })
    }

    /// Check every range for particle spacing `l0` (m); the error names the field.
    pub fn validate(&self, l0: f64) -> Result<(), BleedTestError> {
        self.check_geometry(l0)?;
        self.check_composition()?;
        self.check_model()
    }

    /// Lengths and densities are positive, the fill fits in the bag and spans three
    /// particles, particles and settling diameters are smaller than the column radius.
    fn check_geometry(&self, l0: f64) -> Result<(), BleedTestError> {
        let pos = |field: &'static str, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(bad(field, v, "must be > 0"))
            }
        };
        pos("column_width_m (m)", self.column_width_m)?;
        pos("fill_height_m (m)", self.fill_height_m)?;
        pos("bag_height_m (m)", self.bag_height_m)?;
        pos("duration_s (s)", self.duration_s)?;
        pos("water_density_kg_m3 (kg/m3)", self.water_density_kg_m3)?;
        pos("cement_density_kg_m3 (kg/m3)", self.cement_density_kg_m3)?;
        pos(
            "bentonite_density_kg_m3 (kg/m3)",
            self.bentonite_density_kg_m3,
        )?;
        pos(
            "cement_settling_diameter_m (m)",
            self.cement_settling_diameter_m,
        )?;
        pos(
            "bentonite_settling_diameter_m (m)",
            self.bentonite_settling_diameter_m,
        )?;
        pos("kinetics_interval_s (s)", self.kinetics_interval_s)?;
        pos("gravity_m_s2 (m/s2)", self.gravity_m_s2)?;
        pos("particle size l0 (m)", l0)?;
        if self.fill_height_m > self.bag_height_m {
            return Err(bad(
                "fill_height_m (m)",
                self.fill_height_m,
                format!("must not exceed the bag height {} m", self.bag_height_m),
            ));
        }
        let radius = 0.5 * self.column_width_m;
        if l0 >= radius {
            return Err(bad(
                "particle size l0 (m)",
                l0,
                format!("must be smaller than the column radius {radius} m"),
            ));
        }
        if self.fill_height_m < 3.0 * l0 {
            return Err(bad(
                "fill_height_m (m)",
                self.fill_height_m,
                format!("must be at least 3 particle sizes ({} m)", 3.0 * l0),
            ));
        }
        for (f, v) in [
            (
                "cement_settling_diameter_m (m)",
                self.cement_settling_diameter_m,
            ),
            (
                "bentonite_settling_diameter_m (m)",
                self.bentonite_settling_diameter_m,
            ),
        ] {
            if v >= radius {
                return Err(bad(
                    f,
                    v,
                    format!("must be smaller than the column radius {radius} m"),
                ));
            }
        }
        Ok(())
    }

    /// The start age is >= 0 and the volume fractions lie in [0, 1] and sum to 1.
    fn check_composition(&self) -> Result<(), BleedTestError> {
        if !(self.age_at_start_s >= 0.0 && self.age_at_start_s.is_finite()) {
            return Err(bad(
                "age_at_start_s (s)",
                self.age_at_start_s,
                "must be >= 0",
            ));
        }
        for (f, v) in [
            ("water_volume_fraction", self.water_volume_fraction),
            ("cement_volume_fraction", self.cement_volume_fraction),
            ("bentonite_volume_fraction", self.bentonite_volume_fraction),
        ] {
            if !((0.0..=1.0).contains(&v)) {
                return Err(bad(f, v, "must be in [0, 1]"));
            }
        }
        let sum = self.water_volume_fraction
            + self.cement_volume_fraction
            + self.bentonite_volume_fraction;
        if (sum - 1.0).abs() > 0.005 {
            return Err(bad(
                "sum of the volume fractions (water + cement + bentonite)",
                sum,
                "must be 1 within +-0.005",
            ));
        }
        Ok(())
    }

    /// Time scale, fraction neighbourhood, packing, hindrance, temperature, rheology
    /// override and drift law lie in their ranges.
    fn check_model(&self) -> Result<(), BleedTestError> {
        if !(self.time_scale >= 1.0 && self.time_scale.is_finite()) {
            return Err(bad(
                "time_scale (physical s per simulated s)",
                self.time_scale,
                "must be >= 1",
            ));
        }
        if !(self.fraction_radius_factor > 1.0 && self.fraction_radius_factor <= 5.0) {
            return Err(bad(
                "fraction_radius_factor (l0)",
                self.fraction_radius_factor,
                "must be in (1, 5]",
            ));
        }
        let phi0 = self.cement_volume_fraction + self.bentonite_volume_fraction;
        if !(self.max_packing_fraction > phi0 && self.max_packing_fraction <= 1.0) {
            return Err(bad(
                "max_packing_fraction",
                self.max_packing_fraction,
                format!("must be in (initial solid fraction {phi0:.4}, 1]"),
            ));
        }
        if !(self.hindrance_exponent >= 0.0 && self.hindrance_exponent <= 20.0) {
            return Err(bad(
                "hindrance_exponent",
                self.hindrance_exponent,
                "must be in [0, 20]",
            ));
        }
        if let Some(t) = self.temperature_c {
            if !(-10.0..=60.0).contains(&t) {
                return Err(bad("temperature_c (°C)", t, "-10 to 60 °C"));
            }
        }
        if let Some(r) = &self.rheology_override {
            r.validate()
                .map_err(|m| bad("rheology_override", r.yield_stress_pa, m.to_string()))?;
        }
        self.drift()
            .validate()
            .map_err(|m| bad("drift law", 0.0, m.to_string()))?;
        Ok(())
    }

    /// The drift law: built by the 1-D model's own constructor
    /// ([`Bleed1dParams::drift`]) from the same fields, so both models share it.
    pub fn drift(&self) -> StokesDrift {
        Bleed1dParams {
            viscosity: self.viscosity,
            law: self.law,
            hindrance_exponent: self.hindrance_exponent,
            max_packing_fraction: self.max_packing_fraction,
            arrest: self.arrest,
            critical_yield_number: self.critical_yield_number,
            column_diameter_m: self.column_width_m,
            ..Bleed1dParams::default()
        }
        .drift()
    }

    /// The 1-D model of the same column with the same constitutive choices (fractions,
    /// densities, settling diameter — the volume-weighted mean of the two phases' —,
    /// lumping, drift law, arrest, duration): the like-for-like cross-check of the MPS
    /// model. Its source is [`Self::source`] as well.
    pub fn one_d_twin(&self) -> Bleed1dParams {
        let (fc, fb) = (self.cement_volume_fraction, self.bentonite_volume_fraction);
        let diameter = self
            .floc()
            .map_or(self.cement_settling_diameter_m, |f| f.diameter_m);
        Bleed1dParams {
            fill_height_m: self.fill_height_m,
            bag_height_m: self.bag_height_m,
            column_diameter_m: self.column_width_m,
            duration_s: self.duration_s,
            age_at_start_s: self.age_at_start_s,
            water_volume_fraction: self.water_volume_fraction,
            cement_volume_fraction: fc,
            bentonite_volume_fraction: fb,
            water_density_kg_m3: self.water_density_kg_m3,
            cement_density_kg_m3: self.cement_density_kg_m3,
            bentonite_density_kg_m3: self.bentonite_density_kg_m3,
            settling_diameter_m: diameter,
            viscosity: self.viscosity,
            law: self.law,
            hindrance_exponent: self.hindrance_exponent,
            max_packing_fraction: self.max_packing_fraction,
            arrest: self.arrest,
            critical_yield_number: self.critical_yield_number,
            lumped_solids: self.lumped_solids,
            ..Bleed1dParams::default()
        }
    }

    /// The floc of cement and bentonite: volume-weighted mean diameter and density of
    /// the two solid phases (`None` if the mix has no solids).
    fn floc(&self) -> Option<SettlingParticle> {
        let (fc, fb) = (self.cement_volume_fraction, self.bentonite_volume_fraction);
        let phi = fc + fb;
        (phi > 0.0).then(|| SettlingParticle {
            diameter_m: (fc * self.cement_settling_diameter_m
                + fb * self.bentonite_settling_diameter_m)
                / phi,
            density_kg_m3: (fc * self.cement_density_kg_m3 + fb * self.bentonite_density_kg_m3)
                / phi,
        })
    }

    /// The settling particle of a phase (`None` for water): the floc of
    /// [`Self::lumped_solids`] for both solid phases, or the phase's own.
    pub fn settling_particle(&self, phase: u8) -> Option<SettlingParticle> {
        if self.lumped_solids && (phase == CEMENT || phase == BENTONITE) {
            if let Some(f) = self.floc() {
                return Some(f);
            }
        }
        match phase {
            CEMENT => Some(SettlingParticle {
                diameter_m: self.cement_settling_diameter_m,
                density_kg_m3: self.cement_density_kg_m3,
            }),
            BENTONITE => Some(SettlingParticle {
                diameter_m: self.bentonite_settling_diameter_m,
                density_kg_m3: self.bentonite_density_kg_m3,
            }),
            _ => None,
        }
    }

    /// Mix density Σ φk ρk with the configured fractions and phase densities (kg/m³).
    pub fn mix_density_kg_m3(&self) -> f64 {
        let sum = self.water_volume_fraction
            + self.cement_volume_fraction
            + self.bentonite_volume_fraction;
        (self.water_volume_fraction * self.water_density_kg_m3
            + self.cement_volume_fraction * self.cement_density_kg_m3
            + self.bentonite_volume_fraction * self.bentonite_density_kg_m3)
            / sum
    }

    /// Density the MPS solver gives a fluid particle of `phase` (kg/m³).
    pub fn solver_density_kg_m3(&self, phase: u8) -> f64 {
        match self.solver_density {
            SolverDensity::Mixture => self.mix_density_kg_m3(),
            SolverDensity::Phase => self.phase_density(phase),
        }
    }

    /// Particle density of a phase (kg/m³).
    pub fn phase_density(&self, phase: u8) -> f64 {
        match phase {
            CEMENT => self.cement_density_kg_m3,
            BENTONITE => self.bentonite_density_kg_m3,
            _ => self.water_density_kg_m3,
        }
    }

    /// Buoyant weight of the mix's solids per unit volume, g Σ φk,0 (ρk − ρw) (N/m³):
    /// the wall-plug arrest uses the mix's content, as the 1-D model by default.
    pub fn solids_buoyant_weight_n_m3(&self) -> f64 {
        self.gravity_m_s2
            * (self.cement_volume_fraction * (self.cement_density_kg_m3 - self.water_density_kg_m3)
                + self.bentonite_volume_fraction
                    * (self.bentonite_density_kg_m3 - self.water_density_kg_m3))
    }

    /// The rheology source: the override, or the case's Table 8 history.
    pub fn source(&self) -> Result<Box<dyn AgeingSource>, BleedTestError> {
        let src: Box<dyn AgeingSource> = match self.rheology_override {
            Some(r) => Box::new(ConstantSource(r)),
            None => paper_source(&self.case, self.history)?,
        };
        Ok(match self.temperature_c {
            None => src,
            Some(t) => {
                use crate::temperature::{Arrhenius, AtTemperature, EquivalentAge};
                let clock = EquivalentAge::constant(Arrhenius::default(), t).map_err(|e| {
                    BleedTestError::Invalid {
                        field: "temperature_c (°C)",
                        value: t,
                        allowed: e.to_string(),
                    }
                })?;
                Box::new(AtTemperature::new(src, clock))
            }
        })
    }
}
