//! What an inversion returns: its result, its runs, how the viscosity search ended, and
//! its errors.

use super::forward::{Forward, ForwardError};
use super::options::Target;
use serde::{Deserialize, Serialize};

/// Errors of the inversion.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum InverseError {
    /// Bad options or target.
    #[error("{0}")]
    Input(String),
    /// A forward run failed.
    #[error(transparent)]
    Forward(#[from] ForwardError),
    /// The spread did not decrease with τy (beyond [`InverseOptions::monotone_slack_rel`](super::InverseOptions::monotone_slack_rel)).
    #[error("{case} at {age_min} min: the simulated spread is not monotone decreasing in the yield stress: τy = {tau_lo_pa:.4} Pa gives {spread_lo_mm:.1} mm but the larger τy = {tau_hi_pa:.4} Pa gives {spread_hi_mm:.1} mm (η = {eta_pa_s} Pa·s); cannot bracket the measured {target_mm:.1} mm")]
    NotMonotone {
        /// Case.
        case: String,
        /// Age (min).
        age_min: f64,
        /// Smaller yield stress (Pa).
        tau_lo_pa: f64,
        /// Its spread (mm).
        spread_lo_mm: f64,
        /// Larger yield stress (Pa).
        tau_hi_pa: f64,
        /// Its (larger) spread (mm).
        spread_hi_mm: f64,
        /// Viscosity (Pa·s).
        eta_pa_s: f64,
        /// Target spread (mm).
        target_mm: f64,
    },
    /// The target spread lies outside what the τy range gives.
    #[error("{case} at {age_min} min: the measured spread {target_mm:.1} mm cannot be bracketed: τy = {tau_pa} Pa (search bound) gives {spread_mm:.1} mm")]
    NoBracket {
        /// Case.
        case: String,
        /// Age (min).
        age_min: f64,
        /// The bound reached (Pa).
        tau_pa: f64,
        /// Spread there (mm).
        spread_mm: f64,
        /// Target (mm).
        target_mm: f64,
    },
}

/// One forward run of an inversion, as reported.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Pass: 0 coarse (or the only pass), 1 fine.
    pub pass: usize,
    /// Particle size of the model (m).
    pub particle_size_m: f64,
    /// What the run was for: `tau-search` (τy at the initial η) or `eta-search` (a τy
    /// search at a trial η).
    pub purpose: String,
    /// Yield stress (Pa).
    pub tau_y_pa: f64,
    /// Plastic viscosity (Pa·s).
    pub eta_pa_s: f64,
    /// The measurements.
    pub forward: Forward,
    /// Served from the cache (no simulation).
    pub cached: bool,
}

/// How the viscosity search ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "status", rename_all = "kebab-case")]
pub enum EtaStatus {
    /// Stop time within tolerance.
    Matched,
    /// No stop time given: η kept at its initial value.
    NoTarget,
    /// Changing η by ×4 and ÷4 moved the stop time by less than half the tolerance:
    /// the stop time does not determine η; η kept at its initial value.
    Insensitive {
        /// Shortest stop time seen (s).
        stop_min_s: f64,
        /// Longest stop time seen (s).
        stop_max_s: f64,
    },
    /// The target lies outside the stop times reachable within the η bounds; η is the
    /// closest end.
    OutOfRange {
        /// Shortest stop time seen (s).
        stop_min_s: f64,
        /// Longest stop time seen (s).
        stop_max_s: f64,
    },
    /// The search used its run budget without meeting the tolerance.
    NotConverged,
}

impl EtaStatus {
    /// Short name for tables.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Matched => "matched",
            Self::NoTarget => "no target",
            Self::Insensitive { .. } => "insensitive",
            Self::OutOfRange { .. } => "out of range",
            Self::NotConverged => "not converged",
        }
    }
}

/// Result of one inversion (one case and age).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct InverseResult {
    /// The target.
    pub target: Target,
    /// Analytic start value of τy (Pa, Roussel–Coussot).
    pub analytic_yield_stress_pa: f64,
    /// Inverted yield stress (Pa).
    pub yield_stress_pa: f64,
    /// Inverted plastic viscosity (Pa·s).
    pub plastic_viscosity_pa_s: f64,
    /// Simulated spread at the result (m).
    pub spread_simulated_m: f64,
    /// Simulated stoppage time at the result (s).
    pub stop_time_simulated_s: Option<f64>,
    /// (simulated − measured) / measured spread.
    pub spread_residual_rel: f64,
    /// Simulated − measured stoppage time (s).
    pub stop_residual_s: Option<f64>,
    /// Spread within tolerance.
    pub spread_converged: bool,
    /// The viscosity search's outcome.
    pub eta_status: EtaStatus,
    /// τy range implied by spread ± the scatter (Pa; linearised), if known.
    pub yield_stress_range_pa: Option<(f64, f64)>,
    /// η range implied by stop time ± the scatter (Pa·s; linearised), if known.
    pub viscosity_range_pa_s: Option<(f64, f64)>,
    /// Local sensitivity d ln(spread) / d ln(τy) at the result.
    pub dlns_dlntau: Option<f64>,
    /// Local sensitivity d(stop time) / d ln(η) at the result (s).
    pub dt_dlneta_s: Option<f64>,
    /// Every forward run, in order.
    pub runs: Vec<RunRecord>,
    /// Forward runs simulated (not served from the cache).
    pub simulations: usize,
    /// Forward runs served from the cache.
    pub cache_hits: usize,
}
