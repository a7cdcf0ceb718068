//! Fast 1-D engineering model of the JSCE F 522 bleeding test.
//!
//! The slurry is poured to a height H (200 mm) into a bag of diameter 50 mm and left
//! for 24 h; the clear water that collects on top, as a percentage of the specimen
//! volume, is the bleeding rate Br = Wb/V × 100 (paper, Eq. 1).
//!
//! ## Model
//!
//! Kynch (1952) batch settling of the solid phases k (cement, bentonite) in a closed
//! column, z upwards from the bottom (0 ≤ z ≤ H):
//!
//! ∂φk/∂t − ∂(φk vk)/∂z = 0,  vk = vt,k(age) · h(φ) · [not arrested],
//!
//! with vk the downward drift velocity relative to the (zero) volume-averaged
//! mixture velocity, from a [`DriftLaw`] (the same trait the MPS model uses):
//! Stokes' law with the slurry's time-dependent rheology from an
//! [`AgeingSource`], Richardson–Zaki hindrance h(φ) = (1 − φ)ⁿ with the *total*
//! solid fraction φ = Σ φk and a packing limit φmax above which solids no longer
//! move, and a yield-stress arrest criterion. Water fills the rest (φw = 1 − φ) and
//! moves up as the solids move down; the mixture level stays at H, and the clear
//! water collects at the top of the column. The bag height only bounds the fill
//! height (the specimen does not swell).
//!
//! * The rheology depends on the age only (uniform in the column): the paper gives
//!   no dependence of τy and η on the local solid fraction.
//! * **Arrest** (default): the wall-plug criterion 2 τy/R ≥ g Σ φk,0 Δρk with the
//!   mix's solid content φk,0 — the slurry's network holds as a whole once the
//!   yield stress along the bag wall carries its buoyant weight (22.8 Pa for the
//!   paper's mixes in the 50 mm bag). No free constant.
//! * **Solids.** By default the two solid phases are *lumped*: cement and bentonite
//!   settle together as flocs of one effective diameter and of the volume-weighted
//!   mean solid density (both phases keep their initial ratio). With
//!   `lumped_solids = false` each phase settles with its own density (same
//!   diameter — the model has only one free constant).
//! * **Scheme.** Finite volumes, explicit Euler, CFL-limited steps. The flux
//!   through a cell face is the exact Godunov flux of the unimodal batch flux
//!   f(φ) = v̄ φ h(φ) written in demand–supply form, F = min(D(φabove),
//!   S(φbelow)), D(φ) = f(min(φ, φ*)), S(φ) = f(max(φ, φ*)), φ* the peak of f,
//!   with v̄ the fraction-weighted mean velocity of the cell above (split among the
//!   phases in proportion to φk vk); it is also limited by the room left below φmax
//!   in the receiving cell. Bottom and top faces carry no flux, so solids stop at
//!   the bottom, and the total solid volume of each phase is conserved to
//!   round-off. Δt = min(CFL Δz / max v, max step, time to the next output).
//! * **Clear-water level** z_i: the highest height where φ falls through half the
//!   initial total solid fraction (linear interpolation between cell centres); the
//!   bleeding rate is (H − z_i)/H × 100. A first-order scheme keeps the compressive
//!   suspension/clear-water shock within a few cells, so the half level follows it
//!   to about half a cell (validated against Kynch's exact solution in the tests).
//! * **Cement bottom vs top**: the mean cement fraction in the bottom third of the
//!   settled specimen [0, z_i] over that in its top third, minus 1, in percent.
//!
//! See docs/bleeding-1d.md for the decisions, the validation numbers, the
//! calibration and the predictions.

use crate::mix::{paper_case, MixError};
use crate::paper::paper;
use crate::rheology::{
    AgeingSource, ConstantSource, PiecewiseLinearSource, RheologyParams, SourceError, ViscosityLaw,
};
use crate::settling::{
    batch_flux_peak, godunov_batch_flux, ArrestCriterion, DriftLaw, Hindrance, LocalState,
    SettlingParticle, StokesDrift, ViscosityChoice, BERIS_CRITICAL_YIELD_NUMBER, GRAVITY_M_S2,
    RANDOM_CLOSE_PACKING, RICHARDSON_ZAKI_EXPONENT,
};
use serde::{Deserialize, Serialize};
use std::time::Instant;
use thiserror::Error;

/// The effective settling diameter D (m) calibrated so that Case-1 with the
/// time-dependent rheology of Table 8 bleeds the measured 2.5 % in 24 h, with every
/// other parameter at its [`Bleed1dParams`] default. Reproduce with [`calibrate`]
/// (`slurry-mps bleed-1d --calibrate`); the test `calibrated_constant_is_reproducible`
/// checks that the two agree.
pub const CALIBRATED_SETTLING_DIAMETER_M: f64 = 4.694e-4;

/// The same calibration with the paper's scaled Table 4 particle densities (cement
/// 2849, bentonite 1093 kg/m³) instead of the true ones (m): the default of the MPS
/// bleeding model, whose default densities are Table 4's (its 1-D twin,
/// `bleed_test::BleedTestConfig::one_d_twin`, is calibrated; the test
/// `table4_calibration_is_reproducible` checks it). Not a second free constant: the
/// one constant, recalibrated for the other density set.
pub const CALIBRATED_SETTLING_DIAMETER_TABLE4_M: f64 = 5.333e-4;

/// The readings of the JSCE F 522 test (h).
pub const READING_TIMES_H: [f64; 5] = [1.0, 3.0, 6.0, 12.0, 24.0];

/// Bleeding readings (hour, percent) keyed by the hour ("1", "3", ...).
pub fn readings_by_hour(readings: &[(f64, f64)]) -> std::collections::BTreeMap<String, f64> {
    readings.iter().map(|&(h, b)| (format!("{h}"), b)).collect()
}

/// The paper's Table 7 value (percent) of a case and rheology history.
pub fn paper_table7_percent(case: &str, h: ViscosityHistory) -> Option<f64> {
    paper()
        .bleeding_simulated
        .iter()
        .find(|s| s.case.eq_ignore_ascii_case(case))
        .map(|s| match h {
            ViscosityHistory::TimeDependent => s.time_dependent_percent,
            ViscosityHistory::Constant => s.constant_viscosity_percent,
        })
}

/// Cement concentration of the bottom third relative to the top third after 24 h
/// (percent), as quoted in issue 4 for `case` (Case-1 +22 %, Case-2 +8 %); `None`
/// for other cases.
pub fn measured_cement_bottom_vs_top_percent(case: &str) -> Option<f64> {
    if case.eq_ignore_ascii_case("Case-1") {
        Some(22.0)
    } else if case.eq_ignore_ascii_case("Case-2") {
        Some(8.0)
    } else {
        None
    }
}

/// A bad bleeding-model input.
#[derive(Debug, Error)]
pub enum Bleed1dError {
    /// A parameter out of range.
    #[error("{field} = {value}: {allowed}")]
    Invalid {
        /// The parameter (with its unit).
        field: &'static str,
        /// Its value.
        value: f64,
        /// What is allowed.
        allowed: String,
    },
    /// An unknown mix (paper case).
    #[error(transparent)]
    Mix(#[from] MixError),
    /// No Table 8 parameters for the case.
    #[error("no Table 8 rheology for case {0:?} (known: Case-1, Case-2)")]
    NoRheology(String),
    /// A bad ageing source.
    #[error(transparent)]
    Source(#[from] SourceError),
    /// The calibration target is not bracketed.
    #[error("calibration: {0}")]
    Calibration(String),
}

/// Which rheology the slurry follows during the test.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum ViscosityHistory {
    /// Table 8 parameters at 0, 30 and 60 min, linear in between, held at the 60 min
    /// values afterwards (the paper gives nothing later; no extrapolation of the
    /// trend) (default).
    #[default]
    TimeDependent,
    /// The 0 min parameters forever (the paper's "constant viscosity" runs).
    Constant,
}

impl ViscosityHistory {
    /// Name for reports (`time-dependent`, `constant`).
    pub fn name(&self) -> &'static str {
        match self {
            Self::TimeDependent => "time-dependent",
            Self::Constant => "constant",
        }
    }
}

/// The rheology of a paper case (Table 8) as an ageing source.
pub fn paper_source(
    case: &str,
    history: ViscosityHistory,
) -> Result<Box<dyn AgeingSource>, Bleed1dError> {
    let t8 = paper()
        .rheology_inverse_for(case)
        .ok_or_else(|| Bleed1dError::NoRheology(case.to_string()))?;
    let params: Vec<RheologyParams> = t8
        .yield_stress_pa
        .iter()
        .zip(&t8.plastic_viscosity_pa_s)
        .map(|(&ty, &eta)| RheologyParams::bingham(ty, eta, t8.critical_shear_rate_per_s))
        .collect();
    Ok(match history {
        ViscosityHistory::Constant => {
            params[0]
                .validate()
                .map_err(|error| SourceError::Params { index: 0, error })?;
            Box::new(ConstantSource(params[0]))
        }
        ViscosityHistory::TimeDependent => Box::new(PiecewiseLinearSource::new(
            t8.age_min.iter().map(|m| m * 60.0).collect(),
            params,
        )?),
    })
}

/// Which yield-stress arrest criterion the model uses (see
/// [`crate::settling::ArrestCriterion`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ArrestChoice {
    /// Never arrested; the bi-viscosity law's large unyielded viscosity still slows
    /// the solids down.
    None,
    /// Per particle: τy ≥ Yc D Δρ g, Yc = `critical_yield_number`.
    ParticleYield,
    /// Per slice of the column: 2 τy / R ≥ g Σ φk Δρk with R the bag radius
    /// (default; no free constant).
    #[default]
    WallPlug,
}

/// Parameters of the 1-D bleeding model. SI units; every field has a default
/// (Case-1, the paper's bag test). In TOML (`[case]` of `bleed-1d --config`) unknown
/// fields are errors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Bleed1dParams {
    /// Height the slurry is poured to, H (m; default 0.200, JSCE F 522).
    pub fill_height_m: f64,
    /// Height of the bag (m; default 0.300); the fill height must not exceed it.
    pub bag_height_m: f64,
    /// Inner diameter of the bag (m; default 0.050).
    pub column_diameter_m: f64,
    /// Duration of the test (s; default 86 400 = 24 h).
    pub duration_s: f64,
    /// Material age when the test starts (s since mixing; default 0).
    pub age_at_start_s: f64,
    /// Initial water volume fraction (–; default Case-1 in the paper's Table 3
    /// convention, accelerator left out: 0.91061). The three fractions must sum to 1
    /// within ±0.005.
    pub water_volume_fraction: f64,
    /// Initial cement volume fraction (–; default Case-1: 0.07977).
    pub cement_volume_fraction: f64,
    /// Initial bentonite volume fraction (–; default Case-1: 0.00963).
    pub bentonite_volume_fraction: f64,
    /// Density of the pore fluid (kg/m³; default 1000, water).
    pub water_density_kg_m3: f64,
    /// Density of the cement grains (kg/m³; default 3140, specific gravity of
    /// Section 3.1 — not the paper's scaled Table 4 value).
    pub cement_density_kg_m3: f64,
    /// Density of the bentonite grains (kg/m³; default 2600, Section 3.1).
    pub bentonite_density_kg_m3: f64,
    /// Effective settling (floc) diameter D (m; default
    /// [`CALIBRATED_SETTLING_DIAMETER_M`]). THE calibrated constant of the model; it
    /// must be below the column radius.
    pub settling_diameter_m: f64,
    /// Viscosity in Stokes' law (default `apparent-viscosity`).
    pub viscosity: ViscosityChoice,
    /// Constitutive law of the slurry (default `bi-viscosity`, the paper's).
    pub law: ViscosityLaw,
    /// Richardson–Zaki exponent n (–; default 4.65; 0 = no hindrance).
    pub hindrance_exponent: f64,
    /// Maximum packing fraction of the sediment φmax (–; default 0.64).
    pub max_packing_fraction: f64,
    /// Yield-stress arrest criterion (default `wall-plug`).
    pub arrest: ArrestChoice,
    /// Critical yield number Yc of the `particle-yield` criterion (–; default 0.048,
    /// Beris et al. 1985).
    pub critical_yield_number: f64,
    /// Evaluate the `wall-plug` criterion with the local solid content of each cell
    /// (true) or with the mix's (false, default: the slurry's network holds or
    /// yields as a whole; with the local content the partly emptied cells of the
    /// smeared clear-water front are held first, which makes the result depend on
    /// the grid).
    pub arrest_uses_local_fraction: bool,
    /// Settle cement and bentonite as one floc (true, default) or each with its
    /// own density (false).
    pub lumped_solids: bool,
    /// Number of finite-volume cells over the fill height (default 1000, Δz = 0.2 mm).
    pub cells: usize,
    /// CFL number of the explicit step (–; in (0, 1]; default 0.9).
    pub cfl: f64,
    /// Largest time step (s; default 60; resolves the ageing of the rheology).
    pub max_time_step_s: f64,
    /// Interval of the bleeding kinetics series (s; default 600 = 10 min).
    pub output_interval_s: f64,
}

impl Default for Bleed1dParams {
    /// Case-1 in the paper's bag test.
    fn default() -> Self {
        Self::for_case("Case-1").expect("Case-1 is a built-in paper case")
    }
}

/// A [`Bleed1dError::Invalid`] of `field`.
pub(crate) fn bad(field: &'static str, value: f64, allowed: impl Into<String>) -> Bleed1dError {
    Bleed1dError::Invalid {
        field,
        value,
        allowed: allowed.into(),
    }
}

/// `v` is finite and > 0, else an error naming `field`.
pub(crate) fn positive(field: &'static str, v: f64) -> Result<(), Bleed1dError> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(bad(field, v, "must be > 0"))
    }
}

/// The water, cement and bentonite volume fractions lie in [0, 1] and sum to 1 within
/// ±0.005; returns the solid fraction φ0 = cement + bentonite.
pub(crate) fn check_fractions(
    water: f64,
    cement: f64,
    bentonite: f64,
) -> Result<f64, Bleed1dError> {
    for (f, v) in [
        ("water_volume_fraction", water),
        ("cement_volume_fraction", cement),
        ("bentonite_volume_fraction", bentonite),
    ] {
        if !((0.0..=1.0).contains(&v)) {
            return Err(bad(f, v, "must be in [0, 1]"));
        }
    }
    let sum = water + cement + bentonite;
    if (sum - 1.0).abs() > 0.005 {
        return Err(bad(
            "sum of the volume fractions (water + cement + bentonite)",
            sum,
            "must be 1 within +-0.005",
        ));
    }
    Ok(cement + bentonite)
}

impl Bleed1dParams {
    /// Defaults with the initial fractions of a paper case (Table 3 convention:
    /// water, cement and bentonite renormalised, accelerator left out) and the
    /// solid densities of Section 3.1.
    pub fn for_case(case: &str) -> Result<Self, Bleed1dError> {
        let mix = paper_case(case)?;
        let d = mix.design();
        let t3 = d.table3_convention.ok_or(Bleed1dError::Invalid {
            field: "mix volume",
            value: 0.0,
            allowed: "the mix has no water, cement or bentonite".into(),
        })?;
        let sg = mix.specific_gravity;
        Ok(Self {
            fill_height_m: 0.2,
            bag_height_m: 0.3,
            column_diameter_m: 0.05,
            duration_s: 24.0 * 3600.0,
            age_at_start_s: 0.0,
            water_volume_fraction: t3.water_volume_fraction_percent / 100.0,
            cement_volume_fraction: t3.cement_volume_fraction_percent / 100.0,
            bentonite_volume_fraction: t3.bentonite_volume_fraction_percent / 100.0,
            water_density_kg_m3: 1000.0 * sg.water,
            cement_density_kg_m3: 1000.0 * sg.cement,
            bentonite_density_kg_m3: 1000.0 * sg.bentonite,
            settling_diameter_m: CALIBRATED_SETTLING_DIAMETER_M,
            viscosity: ViscosityChoice::ApparentViscosity,
            law: ViscosityLaw::BiViscosity,
            hindrance_exponent: RICHARDSON_ZAKI_EXPONENT,
            max_packing_fraction: RANDOM_CLOSE_PACKING,
            arrest: ArrestChoice::WallPlug,
            critical_yield_number: BERIS_CRITICAL_YIELD_NUMBER,
            arrest_uses_local_fraction: false,
            lumped_solids: true,
            cells: 1000,
            cfl: 0.9,
            max_time_step_s: 60.0,
            output_interval_s: 600.0,
        })
    }

    /// Total initial solid fraction φ0 (–).
    pub fn initial_solid_fraction(&self) -> f64 {
        self.cement_volume_fraction + self.bentonite_volume_fraction
    }

    /// Check every range; the error names the field and the allowed range.
    pub fn validate(&self) -> Result<(), Bleed1dError> {
        self.check_geometry_and_times()?;
        let phi0 = self.check_composition()?;
        self.check_model_constants(phi0)
    }

    /// Lengths, densities and times are positive; the fill fits in the bag; the
    /// settling diameter is smaller than the column radius.
    fn check_geometry_and_times(&self) -> Result<(), Bleed1dError> {
        let pos = positive;
        pos("fill_height_m (m)", self.fill_height_m)?;
        pos("bag_height_m (m)", self.bag_height_m)?;
        pos("column_diameter_m (m)", self.column_diameter_m)?;
        pos("duration_s (s)", self.duration_s)?;
        pos("water_density_kg_m3 (kg/m3)", self.water_density_kg_m3)?;
        pos("cement_density_kg_m3 (kg/m3)", self.cement_density_kg_m3)?;
        pos(
            "bentonite_density_kg_m3 (kg/m3)",
            self.bentonite_density_kg_m3,
        )?;
        pos("settling_diameter_m (m)", self.settling_diameter_m)?;
        pos("max_time_step_s (s)", self.max_time_step_s)?;
        pos("output_interval_s (s)", self.output_interval_s)?;
        if self.fill_height_m > self.bag_height_m {
            return Err(bad(
                "fill_height_m (m)",
                self.fill_height_m,
                format!("must not exceed the bag height {} m", self.bag_height_m),
            ));
        }
        let radius = 0.5 * self.column_diameter_m;
        if self.settling_diameter_m >= radius {
            return Err(bad(
                "settling_diameter_m (m)",
                self.settling_diameter_m,
                format!("must be smaller than the column radius {radius} m"),
            ));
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

    /// The volume fractions lie in [0, 1] and sum to 1, something settles and every
    /// present solid is denser than water; returns the initial solid fraction.
    fn check_composition(&self) -> Result<f64, Bleed1dError> {
        let phi0 = check_fractions(
            self.water_volume_fraction,
            self.cement_volume_fraction,
            self.bentonite_volume_fraction,
        )?;
        if phi0 <= 0.0 {
            return Err(bad(
                "cement + bentonite volume fraction",
                phi0,
                "must be > 0 (nothing settles)",
            ));
        }
        for (f, v, phi) in [
            (
                "cement_density_kg_m3 (kg/m3)",
                self.cement_density_kg_m3,
                self.cement_volume_fraction,
            ),
            (
                "bentonite_density_kg_m3 (kg/m3)",
                self.bentonite_density_kg_m3,
                self.bentonite_volume_fraction,
            ),
        ] {
            if phi > 0.0 && v <= self.water_density_kg_m3 {
                return Err(bad(
                    f,
                    v,
                    format!(
                        "must exceed the water density {} kg/m3 (the 1-D model settles, it does not cream)",
                        self.water_density_kg_m3
                    ),
                ));
            }
        }
        Ok(phi0)
    }

    /// Packing, hindrance, arrest and discretisation constants lie in their ranges.
    fn check_model_constants(&self, phi0: f64) -> Result<(), Bleed1dError> {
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
        if !(self.critical_yield_number > 0.0 && self.critical_yield_number.is_finite()) {
            return Err(bad(
                "critical_yield_number",
                self.critical_yield_number,
                "must be > 0",
            ));
        }
        if !(10..=1_000_000).contains(&self.cells) {
            return Err(bad("cells", self.cells as f64, "must be in [10, 1000000]"));
        }
        if !(self.cfl > 0.0 && self.cfl <= 1.0) {
            return Err(bad("cfl", self.cfl, "must be in (0, 1]"));
        }
        Ok(())
    }

    /// The drift law these parameters describe.
    pub fn drift(&self) -> StokesDrift {
        let max_packing = self.max_packing_fraction;
        StokesDrift {
            viscosity: self.viscosity,
            law: self.law,
            hindrance: if self.hindrance_exponent > 0.0 {
                Hindrance::RichardsonZaki {
                    exponent: self.hindrance_exponent,
                    max_packing,
                }
            } else {
                Hindrance::None { max_packing }
            },
            arrest: match self.arrest {
                ArrestChoice::None => ArrestCriterion::None,
                ArrestChoice::ParticleYield => ArrestCriterion::ParticleYield {
                    critical_yield_number: self.critical_yield_number,
                },
                ArrestChoice::WallPlug => ArrestCriterion::WallPlug {
                    column_radius_m: 0.5 * self.column_diameter_m,
                },
            },
            gravity_m_s2: GRAVITY_M_S2,
        }
    }

    /// The settling particles of the two solid phases (cement, bentonite).
    pub fn particles(&self) -> [SettlingParticle; 2] {
        let d = self.settling_diameter_m;
        if self.lumped_solids {
            let phi = self.initial_solid_fraction();
            let rho = (self.cement_volume_fraction * self.cement_density_kg_m3
                + self.bentonite_volume_fraction * self.bentonite_density_kg_m3)
                / phi;
            let p = SettlingParticle {
                diameter_m: d,
                density_kg_m3: rho,
            };
            [p, p]
        } else {
            [
                SettlingParticle {
                    diameter_m: d,
                    density_kg_m3: self.cement_density_kg_m3,
                },
                SettlingParticle {
                    diameter_m: d,
                    density_kg_m3: self.bentonite_density_kg_m3,
                },
            ]
        }
    }
}

/// Solid fractions below this count as empty (no flux leaves the cell).
const EMPTY: f64 = 1e-12;

/// The state of the 1-D column during a run.
pub struct Column<'a> {
    p: Bleed1dParams,
    drift: &'a dyn DriftLaw,
    source: &'a dyn AgeingSource,
    particles: [SettlingParticle; 2],
    densities: [f64; 2],
    /// φk per cell, bottom to top.
    phi: [Vec<f64>; 2],
    dz: f64,
    phi0: f64,
    peak: f64,
    max_packing: f64,
    /// A cell at or above this fraction is full (φmax less round-off).
    full: f64,
    time_s: f64,
    steps: u64,
    arrest_age_s: Option<f64>,
    last_growth_s: f64,
    /// Buoyant weight of the mix's solids per volume, g Σ φk,0 Δρk (N/m³).
    mix_weight: f64,
    initial_volume: [f64; 2],
    // Work arrays.
    flux: [Vec<f64>; 2],
    vel: [Vec<f64>; 2],
}

/// One row of the final profile.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ProfileRow {
    /// Height of the cell centre above the bottom (m).
    pub height_m: f64,
    /// Cement volume fraction (–).
    pub cement: f64,
    /// Bentonite volume fraction (–).
    pub bentonite: f64,
    /// Water volume fraction (–).
    pub water: f64,
}

impl<'a> Column<'a> {
    /// A column filled uniformly with the initial fractions of `params` (validated
    /// here), with drift law `drift` and rheology `source`. The packing limit is
    /// `params.max_packing_fraction` (the drift's hindrance should vanish there); the
    /// peak φ* of the batch flux φ h(φ) is found numerically on [0, φmax).
    pub fn new(
        params: &Bleed1dParams,
        drift: &'a dyn DriftLaw,
        source: &'a dyn AgeingSource,
    ) -> Result<Self, Bleed1dError> {
        params.validate()?;
        let n = params.cells;
        let dz = params.fill_height_m / n as f64;
        let max_packing = params.max_packing_fraction;
        let peak = batch_flux_peak(drift, max_packing);
        let phi = [
            vec![params.cement_volume_fraction; n],
            vec![params.bentonite_volume_fraction; n],
        ];
        let initial_volume = [
            params.cement_volume_fraction * params.fill_height_m,
            params.bentonite_volume_fraction * params.fill_height_m,
        ];
        Ok(Self {
            particles: params.particles(),
            densities: [params.cement_density_kg_m3, params.bentonite_density_kg_m3],
            p: params.clone(),
            drift,
            source,
            phi,
            dz,
            phi0: params.initial_solid_fraction(),
            peak,
            max_packing,
            full: max_packing * (1.0 - 1e-9),
            time_s: 0.0,
            steps: 0,
            arrest_age_s: None,
            last_growth_s: 0.0,
            mix_weight: GRAVITY_M_S2
                * (params.cement_volume_fraction
                    * (params.cement_density_kg_m3 - params.water_density_kg_m3)
                    + params.bentonite_volume_fraction
                        * (params.bentonite_density_kg_m3 - params.water_density_kg_m3)),
            initial_volume,
            flux: [vec![0.0; n + 1], vec![0.0; n + 1]],
            vel: [vec![0.0; n], vec![0.0; n]],
        })
    }

    /// Time since the start of the test (s).
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Steps taken so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The first material age (s) at which every cell holding unpacked solids was
    /// arrested, if that happened.
    pub fn arrest_age_s(&self) -> Option<f64> {
        self.arrest_age_s
    }

    /// Total solid fraction of cell `i`.
    fn total(&self, i: usize) -> f64 {
        self.phi[0][i] + self.phi[1][i]
    }

    /// Advance to time `t_end_s` (s since the start of the test).
    pub fn advance_to(&mut self, t_end_s: f64) {
        while self.time_s < t_end_s * (1.0 - 1e-15) {
            self.step(t_end_s - self.time_s);
        }
    }

    /// Fill the per-cell velocities (terminal velocity, or 0 where arrested) at
    /// material age `age`; returns the CFL speed (largest mean velocity of a cell
    /// above a face that can still receive solids) and whether some unpacked solids
    /// are present and whether some of them move.
    fn velocities(&mut self, age: f64) -> (f64, bool, bool) {
        let n = self.p.cells;
        let rho_f = self.p.water_density_kg_m3;
        let params = self.source.params_at(age);
        let vt = [
            self.drift
                .terminal_velocity_m_s(&self.particles[0], rho_f, &params)
                .max(0.0),
            self.drift
                .terminal_velocity_m_s(&self.particles[1], rho_f, &params)
                .max(0.0),
        ];
        let mut any_solid = false;
        let mut any_moving = false;
        for i in 0..n {
            let tot = self.total(i);
            let weight = if self.p.arrest_uses_local_fraction {
                GRAVITY_M_S2
                    * (self.phi[0][i] * (self.densities[0] - rho_f)
                        + self.phi[1][i] * (self.densities[1] - rho_f))
            } else {
                self.mix_weight
            };
            let local = LocalState {
                solid_fraction: tot,
                solids_buoyant_weight_n_m3: weight,
                age_s: age,
            };
            for (k, &v) in vt.iter().enumerate() {
                let arrested = self
                    .drift
                    .is_arrested(&self.particles[k], rho_f, &local, &params);
                self.vel[k][i] = if arrested { 0.0 } else { v };
            }
            // Packed (sediment) cells neither count as moving nor as held.
            if tot > EMPTY && tot < self.full {
                any_solid = true;
                if self.vel[0][i] > 0.0 || self.vel[1][i] > 0.0 {
                    any_moving = true;
                }
            }
        }
        let mut vmax: f64 = 0.0;
        for j in 1..n {
            if self.total(j - 1) < self.full {
                vmax = vmax.max(self.mean_velocity(j));
            }
        }
        (vmax, any_solid, any_moving)
    }

    /// Fraction-weighted mean velocity of cell `a` (m/s).
    fn mean_velocity(&self, a: usize) -> f64 {
        let tot = self.total(a);
        if tot < EMPTY {
            return 0.0;
        }
        (self.phi[0][a] * self.vel[0][a] + self.phi[1][a] * self.vel[1][a]) / tot
    }

    /// One explicit step of at most `max_dt` seconds. The rheology is taken at the
    /// middle of the step (Δt from the CFL speeds at its start and middle, so the
    /// bound holds for the velocities used).
    fn step(&mut self, max_dt: f64) {
        let n = self.p.cells;
        let age0 = self.p.age_at_start_s + self.time_s;
        let limit = |s: &Self, v: f64| {
            let dt = max_dt.min(s.p.max_time_step_s);
            if v > 0.0 {
                dt.min(s.p.cfl * s.dz / v)
            } else {
                dt
            }
        };
        let (v0, _, _) = self.velocities(age0);
        let dt0 = limit(self, v0);
        let (v1, any_solid, any_moving) = self.velocities(age0 + 0.5 * dt0);
        let dt = dt0.min(limit(self, v1));
        let vmax = v0.max(v1);
        if any_solid && !any_moving && self.arrest_age_s.is_none() {
            self.arrest_age_s = Some(age0);
        }
        let clear_before = self.clear_water_m();
        // Godunov (demand-supply) fluxes, downward, positive.
        self.flux[0].iter_mut().for_each(|f| *f = 0.0);
        self.flux[1].iter_mut().for_each(|f| *f = 0.0);
        if vmax > 0.0 {
            for j in 1..n {
                let (a, b) = (j, j - 1);
                let vbar = self.mean_velocity(a);
                if vbar <= 0.0 {
                    continue;
                }
                let (phi_a, phi_b) = (self.total(a), self.total(b));
                let demand_supply = vbar * godunov_batch_flux(self.drift, self.peak, phi_a, phi_b);
                if phi_b >= self.full {
                    continue;
                }
                let room = (self.max_packing - phi_b).max(0.0) * self.dz / dt;
                let f = demand_supply.min(room);
                if f <= 0.0 {
                    continue;
                }
                let tot_a = phi_a * vbar;
                for k in 0..2 {
                    self.flux[k][j] = f * self.phi[k][a] * self.vel[k][a] / tot_a;
                }
            }
            let c = dt / self.dz;
            for k in 0..2 {
                for i in 0..n {
                    self.phi[k][i] += c * (self.flux[k][i + 1] - self.flux[k][i]);
                }
            }
        }
        self.time_s += dt;
        self.steps += 1;
        if self.clear_water_m() > clear_before + 1e-9 {
            self.last_growth_s = self.time_s;
        }
    }

    /// The end of the last step in which the clear water grew by more than 1 nm
    /// (s since the start; 0 if it never did).
    pub fn last_growth_s(&self) -> f64 {
        self.last_growth_s
    }

    /// Height of the centre of cell `i` (m).
    fn centre(&self, i: usize) -> f64 {
        (i as f64 + 0.5) * self.dz
    }

    /// Thickness of the clear water on top, Wb/A (m).
    ///
    /// The front between the suspension (φ0) and the clear water is located by
    /// its half level: i* is the highest cell with φ ≥ φ0/2. The clear water is the
    /// solids deficit, Δz Σ max(0, 1 − φi/φ0), over the cells above i*, i* itself
    /// and the cell below it: the equivalent thickness of solid-free water, exact in
    /// mass for a front smeared over up to three cells and continuous in time (no
    /// jump when the first cell empties). A column whose top is only slightly
    /// diluted (no front) has almost no clear water.
    pub fn clear_water_m(&self) -> f64 {
        let n = self.p.cells;
        let thr = 0.5 * self.phi0;
        let start = (0..n)
            .rev()
            .find(|&i| self.total(i) >= thr)
            .map_or(0, |i| i.saturating_sub(1));
        (start..n)
            .map(|i| (1.0 - self.total(i) / self.phi0).clamp(0.0, 1.0))
            .sum::<f64>()
            * self.dz
    }

    /// Height of the clear-water interface z_i = H − [`Column::clear_water_m`] (m).
    pub fn interface_height_m(&self) -> f64 {
        self.p.fill_height_m - self.clear_water_m()
    }

    /// Height of the top of the sediment (m): where φ falls through the mean of the
    /// initial fraction and φmax, searching from the bottom; 0 if there is none.
    pub fn sediment_height_m(&self) -> f64 {
        let n = self.p.cells;
        let thr = 0.5 * (self.phi0 + self.max_packing);
        let Some(i) = (0..n).find(|&i| self.total(i) < thr) else {
            return self.p.fill_height_m;
        };
        if i == 0 {
            return 0.0;
        }
        let (lo, hi) = (self.total(i - 1), self.total(i));
        self.centre(i - 1) + self.dz * (lo - thr) / (lo - hi)
    }

    /// Bleeding rate Br = (H − z_i)/H × 100 (percent).
    pub fn bleeding_percent(&self) -> f64 {
        100.0 * (self.p.fill_height_m - self.interface_height_m()) / self.p.fill_height_m
    }

    /// Volume of phase `k` (0 cement, 1 bentonite) per unit area between heights
    /// `z0` and `z1` (m).
    fn phase_volume(&self, k: usize, z0: f64, z1: f64) -> f64 {
        let mut v = 0.0;
        for i in 0..self.p.cells {
            let (a, b) = (i as f64 * self.dz, (i + 1) as f64 * self.dz);
            let overlap = (b.min(z1) - a.max(z0)).max(0.0);
            v += overlap * self.phi[k][i];
        }
        v
    }

    /// Cement concentration of the bottom third of the settled specimen [0, z_i]
    /// relative to its top third, (bottom/top − 1) × 100 (percent).
    pub fn cement_bottom_vs_top_percent(&self) -> f64 {
        let zi = self.interface_height_m();
        let bottom = self.phase_volume(0, 0.0, zi / 3.0);
        let top = self.phase_volume(0, 2.0 * zi / 3.0, zi);
        100.0 * (bottom / top - 1.0)
    }

    /// Largest relative change of a phase's total volume since the start (–).
    pub fn mass_error(&self) -> f64 {
        (0..2)
            .filter(|&k| self.initial_volume[k] > 0.0)
            .map(|k| {
                let v: f64 = self.phi[k].iter().sum::<f64>() * self.dz;
                ((v - self.initial_volume[k]) / self.initial_volume[k]).abs()
            })
            .fold(0.0, f64::max)
    }

    /// Smallest and largest total solid fraction over the cells.
    pub fn solid_fraction_range(&self) -> (f64, f64) {
        (0..self.p.cells)
            .map(|i| self.total(i))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), t| {
                (lo.min(t), hi.max(t))
            })
    }

    /// The profile, one row per cell, bottom to top.
    pub fn profile(&self) -> Vec<ProfileRow> {
        (0..self.p.cells)
            .map(|i| ProfileRow {
                height_m: self.centre(i),
                cement: self.phi[0][i],
                bentonite: self.phi[1][i],
                water: 1.0 - self.total(i),
            })
            .collect()
    }
}

/// The outcome of a 1-D bleeding run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Bleed1dResult {
    /// Bleeding rate after the test duration (percent of the specimen volume).
    pub bleeding_rate_percent: f64,
    /// Bleeding at the JSCE F 522 readings within the duration: (time h, percent).
    pub readings: Vec<(f64, f64)>,
    /// Kinetics series: (time s, bleeding percent), every output interval and at the
    /// readings, from t = 0.
    pub kinetics: Vec<(f64, f64)>,
    /// Final profile, bottom to top.
    pub profile: Vec<ProfileRow>,
    /// Cement bottom third vs top third of the settled specimen (percent).
    pub cement_bottom_vs_top_percent: f64,
    /// Final clear-water interface height (m).
    pub interface_height_m: f64,
    /// Final sediment height (m).
    pub sediment_height_m: f64,
    /// Material age (s) at which all unpacked solids were arrested, if they were.
    pub arrest_age_s: Option<f64>,
    /// Time (s since the start) of the last step in which the clear water grew.
    pub last_growth_s: f64,
    /// Largest relative change of a phase's total volume (–).
    pub mass_error: f64,
    /// Steps taken.
    pub steps: u64,
    /// Wall-clock time of the run (s).
    pub wall_time_s: f64,
    /// The drift law's description.
    pub drift: String,
    /// The rheology source's description.
    pub rheology: String,
}

/// Run the bleeding test with `params`, the drift law they describe and the rheology
/// `source`.
pub fn run(
    params: &Bleed1dParams,
    source: &dyn AgeingSource,
) -> Result<Bleed1dResult, Bleed1dError> {
    let drift = params.drift();
    run_with(params, &drift, source)
}

/// Run the bleeding test with an explicit drift law.
pub fn run_with(
    params: &Bleed1dParams,
    drift: &dyn DriftLaw,
    source: &dyn AgeingSource,
) -> Result<Bleed1dResult, Bleed1dError> {
    let start = Instant::now();
    let mut col = Column::new(params, drift, source)?;
    let dur = params.duration_s;
    let mut times: Vec<f64> = (1..)
        .map(|k| k as f64 * params.output_interval_s)
        .take_while(|&t| t < dur)
        .collect();
    times.extend(
        READING_TIMES_H
            .iter()
            .map(|h| h * 3600.0)
            .filter(|&t| t <= dur),
    );
    times.push(dur);
    times.sort_by(f64::total_cmp);
    times.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    let mut kinetics = vec![(0.0, col.bleeding_percent())];
    let mut readings = Vec::new();
    for &t in &times {
        col.advance_to(t);
        let br = col.bleeding_percent();
        kinetics.push((t, br));
        if let Some(h) = READING_TIMES_H
            .iter()
            .find(|&&h| (h * 3600.0 - t).abs() < 1e-9)
        {
            readings.push((*h, br));
        }
    }
    Ok(Bleed1dResult {
        bleeding_rate_percent: col.bleeding_percent(),
        readings,
        kinetics,
        profile: col.profile(),
        cement_bottom_vs_top_percent: col.cement_bottom_vs_top_percent(),
        interface_height_m: col.interface_height_m(),
        sediment_height_m: col.sediment_height_m(),
        arrest_age_s: col.arrest_age_s(),
        last_growth_s: col.last_growth_s(),
        mass_error: col.mass_error(),
        steps: col.steps(),
        wall_time_s: start.elapsed().as_secs_f64(),
        drift: drift.describe(),
        rheology: source.describe(),
    })
}

/// The result of [`calibrate`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Calibration {
    /// The calibrated effective settling diameter (m).
    pub settling_diameter_m: f64,
    /// The bleeding rate it gives (percent).
    pub bleeding_rate_percent: f64,
    /// The target (percent).
    pub target_percent: f64,
    /// Bisection iterations.
    pub iterations: u32,
}

/// Calibrate THE free constant, the effective settling diameter D, so that the run
/// with `base` (all else fixed) and `source` bleeds `target_percent` after the test
/// duration: bisection on ln D between 1 µm and just below the column radius (the
/// bleeding rate increases with D), stopped when Br is within 1e-4 percentage
/// points of the target or the bracket is narrower than 1e-9 relative.
pub fn calibrate(
    base: &Bleed1dParams,
    source: &dyn AgeingSource,
    target_percent: f64,
) -> Result<Calibration, Bleed1dError> {
    let br = |d: f64| -> Result<f64, Bleed1dError> {
        let p = Bleed1dParams {
            settling_diameter_m: d,
            ..base.clone()
        };
        Ok(run(&p, source)?.bleeding_rate_percent)
    };
    let (mut lo, mut hi) = (1e-6_f64, 0.499 * base.column_diameter_m);
    let (b_lo, b_hi) = (br(lo)?, br(hi)?);
    if !(b_lo < target_percent && target_percent < b_hi) {
        return Err(Bleed1dError::Calibration(format!(
            "target {target_percent} % not between {b_lo:.4} % (D = {} um) and {b_hi:.4} % (D = {} um)",
            lo * 1e6,
            hi * 1e6
        )));
    }
    let mut iterations = 0;
    loop {
        iterations += 1;
        let mid = (lo * hi).sqrt();
        let b = br(mid)?;
        if (b - target_percent).abs() < 1e-4 || hi / lo - 1.0 < 1e-9 || iterations >= 100 {
            return Ok(Calibration {
                settling_diameter_m: mid,
                bleeding_rate_percent: b,
                target_percent,
                iterations,
            });
        }
        if b < target_percent {
            lo = mid;
        } else {
            hi = mid;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn constant(ty: f64, eta: f64) -> ConstantSource {
        ConstantSource(RheologyParams::bingham(ty, eta, 0.05))
    }

    #[test]
    fn defaults_are_case1_and_valid() {
        let p = Bleed1dParams::default();
        p.validate().unwrap();
        assert!((p.cement_volume_fraction - 0.07977).abs() < 1e-4);
        assert!((p.water_volume_fraction - 0.91061).abs() < 1e-4);
        let c2 = Bleed1dParams::for_case("Case-2").unwrap();
        // Table 3 is Case-2 in this convention: 91.04 / 7.99 / 0.97 %.
        assert!((c2.water_volume_fraction - 0.9104).abs() < 1e-4);
        assert!((c2.cement_volume_fraction - 0.0799).abs() < 1e-4);
        assert!((c2.bentonite_volume_fraction - 0.0097).abs() < 1e-4);
        assert!(Bleed1dParams::for_case("Case-9").is_err());
        // TOML round trip; unknown keys rejected.
        let text = toml::to_string(&p).unwrap();
        let back: Bleed1dParams = toml::from_str(&text).unwrap();
        assert_eq!(back, p);
        assert!(toml::from_str::<Bleed1dParams>("cells = 10\nbogus = 1").is_err());
    }

    #[test]
    fn bad_input_names_the_field() {
        let base = Bleed1dParams::default();
        let err = |p: Bleed1dParams| p.validate().unwrap_err().to_string();
        let e = err(Bleed1dParams {
            water_volume_fraction: 0.95,
            ..base.clone()
        });
        assert!(e.contains("sum of the volume fractions"), "{e}");
        // Within ±0.5 %: accepted.
        Bleed1dParams {
            water_volume_fraction: base.water_volume_fraction + 0.004,
            ..base.clone()
        }
        .validate()
        .unwrap();
        let e = err(Bleed1dParams {
            cement_density_kg_m3: -3140.0,
            ..base.clone()
        });
        assert!(e.contains("cement_density"), "{e}");
        let e = err(Bleed1dParams {
            fill_height_m: 0.35,
            ..base.clone()
        });
        assert!(e.contains("fill_height") && e.contains("bag height"), "{e}");
        let e = err(Bleed1dParams {
            settling_diameter_m: 0.025,
            ..base.clone()
        });
        assert!(e.contains("column radius"), "{e}");
        let e = err(Bleed1dParams {
            cells: 2,
            ..base.clone()
        });
        assert!(e.contains("cells"), "{e}");
        assert!(paper_source("Case-7", ViscosityHistory::Constant).is_err());
    }

    /// Kynch's exact solution for a uniform start: the clear-water interface falls
    /// at v(φ0) = vt (1 − φ0)ⁿ and the sediment (φmax) rises at f(φ0)/(φmax − φ0).
    fn kynch_case(cells: usize) -> (Bleed1dParams, ConstantSource, f64, f64) {
        let p = Bleed1dParams {
            cells,
            viscosity: ViscosityChoice::PlasticViscosity,
            arrest: ArrestChoice::None,
            settling_diameter_m: 100e-6,
            ..Default::default()
        };
        let src = constant(1.8, 0.09);
        let drift = p.drift();
        let vt = drift.terminal_velocity_m_s(&p.particles()[0], 1000.0, &src.0);
        let phi0 = p.initial_solid_fraction();
        let v0 = vt * (1.0 - phi0).powf(4.65);
        let rise = phi0 * v0 / (p.max_packing_fraction - phi0);
        (p, src, v0, rise)
    }

    #[test]
    fn kynch_interface_falls_at_hindered_speed() {
        let (p, src, v0, rise) = kynch_case(400);
        let drift = p.drift();
        let mut col = Column::new(&p, &drift, &src).unwrap();
        let h = p.fill_height_m;
        let t_meet = h / (v0 + rise);
        let dz = h / 400.0;
        let (mut e_i, mut e_s) = (0.0_f64, 0.0_f64);
        for frac in [0.25, 0.5, 0.75, 0.9] {
            let t = frac * t_meet;
            col.advance_to(t);
            let zi = col.interface_height_m();
            let exact = h - v0 * t;
            assert!(
                (zi - exact).abs() < 0.1 * dz,
                "t/t* = {frac}: interface {zi} vs exact {exact} (dz {dz})"
            );
            let zs = col.sediment_height_m();
            let exact_s = rise * t;
            assert!(
                (zs - exact_s).abs() < 0.5 * dz,
                "t/t* = {frac}: sediment {zs} vs exact {exact_s}"
            );
            assert!(col.mass_error() < 1e-12, "mass {}", col.mass_error());
            let (lo, hi) = col.solid_fraction_range();
            assert!(lo >= -1e-15 && hi <= p.max_packing_fraction + 1e-12);
            e_i = e_i.max((zi - exact).abs() / dz);
            e_s = e_s.max((zs - exact_s).abs() / dz);
        }
        eprintln!(
            "Kynch, 400 cells: max interface error {e_i:.3} dz, sediment {e_s:.3} dz, \
             mass {:.1e}",
            col.mass_error()
        );
        // After the meeting everything is sediment: Br = 1 − φ0/φmax.
        col.advance_to(2.0 * t_meet);
        let full = 100.0 * (1.0 - p.initial_solid_fraction() / p.max_packing_fraction);
        assert!((col.bleeding_percent() - full).abs() < 100.0 * dz / h * 1.5);
        assert!(col.mass_error() < 1e-12);
    }

    #[test]
    fn hindered_settling_rate_equals_richardson_zaki() {
        // Interface speed over the first quarter of the run, for n = 4.65 and n = 0.
        for n_exp in [4.65, 0.0] {
            let (mut p, src, _, _) = kynch_case(1000);
            p.hindrance_exponent = n_exp;
            let drift = p.drift();
            let vt = drift.terminal_velocity_m_s(&p.particles()[0], 1000.0, &src.0);
            let phi0 = p.initial_solid_fraction();
            let v_rz = vt * (1.0 - phi0).powf(n_exp);
            let mut col = Column::new(&p, &drift, &src).unwrap();
            let t1 = 0.05 * p.fill_height_m / v_rz;
            let t2 = 0.25 * p.fill_height_m / v_rz;
            col.advance_to(t1);
            let z1 = col.interface_height_m();
            col.advance_to(t2);
            let z2 = col.interface_height_m();
            let v = (z1 - z2) / (t2 - t1);
            let err = (v / v_rz - 1.0).abs();
            eprintln!("Richardson-Zaki n = {n_exp}, 1000 cells: interface speed error {err:.2e}");
            // n = 0 is a linear (contact) front that smears like sqrt(t): looser.
            let tol = if n_exp > 0.0 { 1e-4 } else { 1e-2 };
            assert!(err < tol, "n = {n_exp}: {v} vs {v_rz} ({err})");
        }
    }

    #[test]
    fn yield_stress_above_arrest_threshold_means_no_bleeding() {
        let p = Bleed1dParams {
            cells: 200,
            ..Default::default()
        };
        // Wall-plug threshold: R/2 · g Σ φk Δρk.
        let w = GRAVITY_M_S2
            * (p.cement_volume_fraction * (p.cement_density_kg_m3 - 1000.0)
                + p.bentonite_volume_fraction * (p.bentonite_density_kg_m3 - 1000.0));
        let thr = 0.25 * p.column_diameter_m * w;
        assert!((thr - 22.8).abs() < 0.2, "{thr}");
        let held = run(&p, &constant(1.01 * thr, 0.3)).unwrap();
        assert_eq!(held.bleeding_rate_percent, 0.0);
        assert_eq!(held.arrest_age_s, Some(0.0));
        let free = run(&p, &constant(0.5 * thr, 0.3)).unwrap();
        assert!(
            free.bleeding_rate_percent > 0.1,
            "{}",
            free.bleeding_rate_percent
        );
        // The particle criterion with the calibrated diameter.
        let pp = Bleed1dParams {
            arrest: ArrestChoice::ParticleYield,
            ..p.clone()
        };
        let d = &pp.particles()[0];
        let thr = BERIS_CRITICAL_YIELD_NUMBER * d.diameter_m * (d.density_kg_m3 - 1000.0) * 9.81;
        assert_eq!(
            run(&pp, &constant(1.01 * thr, 0.09))
                .unwrap()
                .bleeding_rate_percent,
            0.0
        );
        assert!(
            run(&pp, &constant(0.5 * thr, 0.09))
                .unwrap()
                .bleeding_rate_percent
                > 0.0
        );
    }

    #[test]
    fn more_yield_stress_less_bleeding() {
        for arrest in [ArrestChoice::WallPlug, ArrestChoice::None] {
            // D = 100 µm keeps every run short of complete separation.
            let p = Bleed1dParams {
                cells: 200,
                arrest,
                settling_diameter_m: 100e-6,
                ..Default::default()
            };
            let mut last = f64::INFINITY;
            for ty in [2.0, 4.0, 8.0, 16.0, 22.0] {
                let br = run(&p, &constant(ty, 0.09)).unwrap().bleeding_rate_percent;
                assert!(br < last, "{arrest:?}: tau_y {ty}: {br} !< {last}");
                last = br;
            }
        }
    }

    #[test]
    fn two_phase_mass_conservation_and_segregation() {
        let p = Bleed1dParams {
            cells: 300,
            lumped_solids: false,
            arrest: ArrestChoice::None,
            ..Default::default()
        };
        let src = paper_source("Case-1", ViscosityHistory::Constant).unwrap();
        let r = run(&p, src.as_ref()).unwrap();
        assert!(r.mass_error < 1e-12, "{}", r.mass_error);
        assert!(r.bleeding_rate_percent > 0.0);
        assert!(r.cement_bottom_vs_top_percent > 0.0);
    }

    #[test]
    fn calibrated_constant_is_reproducible() {
        let base = Bleed1dParams::default();
        let src = assert_calibrates_to(&base, CALIBRATED_SETTLING_DIAMETER_M);
        let r = run(&base, src.as_ref()).unwrap();
        assert!(
            (r.bleeding_rate_percent - 2.5).abs() < 0.05,
            "{}",
            r.bleeding_rate_percent
        );
        assert_eq!(r.readings.len(), 5);
        assert!(r.wall_time_s < 1.0);
    }

    #[test]
    fn table4_calibration_is_reproducible() {
        let bm = &paper().bleeding_model;
        let base = Bleed1dParams {
            cement_density_kg_m3: bm.particle_density_kg_m3.cement,
            bentonite_density_kg_m3: bm.particle_density_kg_m3.bentonite,
            ..Bleed1dParams::default()
        };
        assert_calibrates_to(&base, CALIBRATED_SETTLING_DIAMETER_TABLE4_M);
    }

    /// Calibrating `base` on Case-1 time-dependent (2.5 %) gives `constant` within 0.5 %;
    /// returns the viscosity source used.
    fn assert_calibrates_to(base: &Bleed1dParams, constant: f64) -> Box<dyn AgeingSource> {
        let src = paper_source("Case-1", ViscosityHistory::TimeDependent).unwrap();
        let c = calibrate(base, src.as_ref(), 2.5).unwrap();
        assert!(
            (c.settling_diameter_m / constant - 1.0).abs() < 0.005,
            "calibrated {} m vs the constant {} m",
            c.settling_diameter_m,
            constant
        );
        src
    }
}
