//! The summary of one MPS bleeding run: the measured bleeding and profile beside
//! Table 6 and the paper's Table 7, the run's set-up and diagnostics.

use super::config::BleedTestConfig;
use super::run::BleedOutcome;
use crate::bleed1d::{
    measured_cement_bottom_vs_top_percent, readings_by_hour, Bleed1dParams, Bleed1dResult,
    ViscosityHistory,
};
use crate::paper::paper;
use crate::settling::DriftLaw;
use serde::Serialize;
use std::collections::BTreeMap;

/// The Table 6 measurement of a case.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BleedMeasured {
    /// 24 h bleeding (percent).
    pub bleeding_rate_percent: f64,
    /// Its standard deviation (percent).
    pub std_percent: f64,
    /// Cement content of the bottom against the top third (percent).
    pub cement_bottom_vs_top_percent: Option<f64>,
}

/// The 1-D twin of an MPS run (same densities, diameter, lumping and rheology source).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OneDTwin {
    /// 24 h bleeding (percent).
    pub bleeding_rate_percent: f64,
    /// Readings keyed by the hour.
    pub bleeding_percent_at_h: BTreeMap<String, f64>,
    /// Cement content of the bottom against the top third (percent).
    pub cement_bottom_vs_top_percent: f64,
    /// Age at which all unpacked solids are held (min; Kynch only).
    pub arrest_age_min: Option<f64>,
    /// Its parameters.
    pub parameters: TwinParameters,
}

/// The parameters of a 1-D twin, of either model.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum TwinParameters {
    /// Kynch settling.
    Kynch(Bleed1dParams),
    /// Consolidation.
    Consolidation(crate::consolidation::ConsolidationParams),
}

impl OneDTwin {
    /// The twin of a Kynch 1-D result `r` with parameters `p`.
    pub fn new(r: &Bleed1dResult, p: Bleed1dParams) -> Self {
        Self {
            bleeding_rate_percent: r.bleeding_rate_percent,
            bleeding_percent_at_h: readings_by_hour(&r.readings),
            cement_bottom_vs_top_percent: r.cement_bottom_vs_top_percent,
            arrest_age_min: r.arrest_age_s.map(|s| s / 60.0),
            parameters: TwinParameters::Kynch(p),
        }
    }

    /// The twin of a consolidation result `r` with parameters `p`.
    pub fn consolidation(
        r: &crate::consolidation::ConsolidationResult,
        p: crate::consolidation::ConsolidationParams,
    ) -> Self {
        Self {
            bleeding_rate_percent: r.bleeding_rate_percent,
            bleeding_percent_at_h: readings_by_hour(&r.readings),
            cement_bottom_vs_top_percent: r.cement_bottom_vs_top_percent,
            arrest_age_min: None,
            parameters: TwinParameters::Consolidation(p),
        }
    }
}

/// Summary of one MPS bleeding run (the `bleed` summary.json beside the run
/// statistics).
#[derive(Clone, Debug, Serialize)]
pub struct BleedSummary {
    /// "mps".
    pub model: &'static str,
    /// How the solids move (`consolidation`, `kynch`).
    pub bleeding_model: &'static str,
    /// Dimension.
    pub dim: usize,
    /// Case name.
    pub case: String,
    /// Rheology history name.
    pub viscosity: &'static str,
    /// 24 h bleeding (percent).
    pub bleeding_rate_percent: f64,
    /// Readings keyed by the hour.
    pub bleeding_percent_at_h: BTreeMap<String, f64>,
    /// Bleeding from the water deficit of the column (percent).
    pub bleeding_rate_deficit_percent: f64,
    /// Cement content of the bottom against the top third (percent).
    pub cement_bottom_vs_top_percent: f64,
    /// Bins of the bleeding layer.
    pub bleeding_layer_bins: usize,
    /// The reading's resolution: one particle row of the fill height, 100 l0/H0
    /// (percent; 0.5 % at the default 1 mm). The layer is read row by row, so a
    /// bleeding below this is not resolved.
    pub bleeding_resolution_percent: f64,
    /// Mean water fraction of the column.
    pub water_fraction_mean: f64,
    /// Its standard deviation.
    pub water_fraction_std: f64,
    /// The Table 6 measurement.
    pub measured: Option<BleedMeasured>,
    /// The paper's Table 7 value (percent).
    pub paper_table7_percent: Option<f64>,
    /// Particle size (mm).
    pub particle_size_mm: f64,
    /// Fluid particles.
    pub fluid_particles: usize,
    /// Wall particles.
    pub wall_particles: usize,
    /// Water, cement and bentonite particles at the start.
    pub phase_counts_initial: [usize; 3],
    /// The same at the end.
    pub phase_counts_final: [usize; 3],
    /// Physical seconds per simulated second.
    pub time_scale: f64,
    /// Simulated time (s).
    pub simulated_time_s: f64,
    /// Physical time (h).
    pub physical_time_h: f64,
    /// Phase swaps.
    pub swaps: u64,
    /// Largest drift step as a fraction of l0.
    pub max_drift_step_fraction_of_l0: f64,
    /// Age at which the drift stopped everywhere (min).
    pub arrest_age_min: Option<f64>,
    /// Largest mixture speed (m/s).
    pub max_mixture_speed_m_s: f64,
    /// Largest mixture displacement (mm).
    pub max_mixture_displacement_mm: f64,
    /// Settling diameters of cement and bentonite (µm).
    pub settling_diameter_um: [f64; 2],
    /// Where they come from.
    pub settling_diameter_provenance: &'static str,
    /// The drift law.
    pub drift: String,
    /// Seed of the phase assignment.
    pub seed: u64,
    /// Temperature (°C).
    pub temperature_c: f64,
    /// The configuration.
    pub parameters: BleedTestConfig,
    /// The 1-D twin (with `--compare`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub one_d: Option<OneDTwin>,
}

impl BleedSummary {
    /// Summary of run `o` of `cfg` in `dim` dimensions that ended at simulated time
    /// `time_s`; `diameter_given`: the settling diameter was set by the user.
    pub fn new(
        cfg: &BleedTestConfig,
        o: &BleedOutcome,
        dim: usize,
        time_s: f64,
        diameter_given: bool,
    ) -> Self {
        let r = &o.result;
        let measured = paper()
            .bleeding_measurement(&cfg.case)
            .map(|m| BleedMeasured {
                bleeding_rate_percent: m.bleeding_rate_percent,
                std_percent: m.std_percent,
                cement_bottom_vs_top_percent: measured_cement_bottom_vs_top_percent(&cfg.case),
            });
        let t7 = paper()
            .bleeding_simulated
            .iter()
            .find(|b| b.case == cfg.case)
            .map(|b| match cfg.history {
                ViscosityHistory::TimeDependent => b.time_dependent_percent,
                ViscosityHistory::Constant => b.constant_viscosity_percent,
            });
        Self {
            model: "mps",
            bleeding_model: cfg.bleeding_model.name(),
            dim,
            case: cfg.case.clone(),
            viscosity: cfg.history.name(),
            bleeding_rate_percent: r.bleeding_percent,
            bleeding_percent_at_h: readings_by_hour(&o.readings),
            bleeding_rate_deficit_percent: r.deficit_percent,
            cement_bottom_vs_top_percent: r.cement_bottom_vs_top_percent,
            bleeding_layer_bins: r.layer_bins,
            bleeding_resolution_percent: 100.0 * o.setup.spacing_m / cfg.fill_height_m,
            water_fraction_mean: r.mean_water_fraction,
            water_fraction_std: r.std_water_fraction,
            measured,
            paper_table7_percent: t7,
            particle_size_mm: o.setup.spacing_m * 1e3,
            fluid_particles: o.setup.fluid_particles,
            wall_particles: o.setup.wall_particles,
            phase_counts_initial: o.setup.phase_counts,
            phase_counts_final: o.final_phase_counts,
            time_scale: cfg.time_scale,
            simulated_time_s: time_s,
            physical_time_h: o.physical_time_s / 3600.0,
            swaps: o.swaps,
            max_drift_step_fraction_of_l0: o.max_step_fraction,
            arrest_age_min: o.arrest_age_s.map(|s| s / 60.0),
            max_mixture_speed_m_s: o.max_mixture_speed_m_s,
            max_mixture_displacement_mm: o.max_mixture_displacement_m * 1e3,
            settling_diameter_um: [
                cfg.cement_settling_diameter_m * 1e6,
                cfg.bentonite_settling_diameter_m * 1e6,
            ],
            settling_diameter_provenance: if diameter_given {
                "--settling-diameter-um"
            } else {
                "calibrated on Case-1 time-dependent (2.5 %) with the 1-D twin of this model for its density set (bleed1d::CALIBRATED_SETTLING_DIAMETER_TABLE4_M = 533.3 um for Table 4, CALIBRATED_SETTLING_DIAMETER_M = 469.4 um for true densities); the MPS runs are not calibrated themselves"
            },
            drift: match cfg.bleeding_model {
                crate::bleeding_model::BleedingModelChoice::Consolidation => format!(
                    "consolidation: the material rows follow the 1-D consolidation column of bleed-1d (one cell per row, S_b = {} m2/kg, Py tied to tau_y); the settling diameters are not used",
                    crate::consolidation::CALIBRATED_BENTONITE_SURFACE_M2_KG
                ),
                crate::bleeding_model::BleedingModelChoice::Kynch => cfg.drift().describe(),
            },
            seed: cfg.seed,
            temperature_c: cfg.temperature_c.unwrap_or(20.0),
            parameters: cfg.clone(),
            one_d: None,
        }
    }
}
