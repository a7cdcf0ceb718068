//! What an inversion matches ([`Target`]) and its tolerances, bounds and scatter
//! ([`InverseOptions`]).

use serde::{Deserialize, Serialize};

/// What to match for one age.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Target {
    /// Case name (for reports).
    pub case: String,
    /// Slurry age (min).
    pub age_min: f64,
    /// Measured spread (m).
    pub spread_m: f64,
    /// Measured stoppage time (s); None: η is not fitted (kept at its initial value).
    pub stop_time_s: Option<f64>,
    /// Slurry density (kg/m³); None: the paper case's mix design, else 1191 (Table 2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density_kg_m3: Option<f64>,
}

/// Tolerances, bounds and scatter of the inversion.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct InverseOptions {
    /// Spread tolerance, relative (default 0.01 = 1 %).
    pub spread_tol_rel: f64,
    /// Stoppage-time tolerance (s, default 0.02).
    pub stop_tol_s: f64,
    /// Initial plastic viscosity (Pa·s, default 0.3; the middle of Table 8's range).
    pub eta_initial_pa_s: f64,
    /// Yield-stress search range (Pa, default 0.05–5000).
    pub tau_bounds_pa: (f64, f64),
    /// Viscosity search range (Pa·s, default 0.01–10).
    pub eta_bounds_pa_s: (f64, f64),
    /// Most forward runs per 1-D search (default 10).
    pub max_runs_per_search: usize,
    /// Relative width of a τy bracket below which the search stops and keeps the best
    /// run (default 0.02, below the τy uncertainty from a 5 mm spread scatter). At coarse particles the two-line spread moves in steps of
    /// about one particle (4 % of 180 mm at 7 mm), so the spread tolerance may be
    /// unreachable; the result then says `spread_converged: false`.
    pub tau_resolution_rel: f64,
    /// A larger τy may give a spread larger by up to this fraction before the model
    /// counts as non-monotone (default 0.03; at least 1.5 particle sizes of the model
    /// relative to the target: the two-line spread of a particle model jumps by about one
    /// particle).
    pub monotone_slack_rel: f64,
    /// Most viscosities tried by the η search per pass (default 5; each costs a τy
    /// search, usually 1–3 runs).
    pub max_eta_points: usize,
    /// Measurement scatter of the spread for the uncertainty (m, default 0.005: half
    /// the 10 mm ring spacing of the plate).
    pub spread_scatter_m: f64,
    /// Measurement scatter of the stoppage time (s, default 0.05: the paper's
    /// 0.3–0.4 s range as 0.35 ± 0.05).
    pub stop_scatter_s: f64,
}

impl Default for InverseOptions {
    fn default() -> Self {
        Self {
            spread_tol_rel: 0.01,
            stop_tol_s: 0.02,
            eta_initial_pa_s: 0.3,
            tau_bounds_pa: (0.05, 5000.0),
            eta_bounds_pa_s: (0.01, 10.0),
            max_runs_per_search: 10,
            max_eta_points: 5,
            tau_resolution_rel: 0.02,
            monotone_slack_rel: 0.03,
            spread_scatter_m: 0.005,
            stop_scatter_s: 0.05,
        }
    }
}

impl InverseOptions {
    /// Range checks; the error names the option.
    pub fn validate(&self) -> Result<(), OptionsError> {
        let err = |m: String| Err(OptionsError(m));
        let pos = |name: &str, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                err(format!("{name} = {v}: must be > 0"))
            }
        };
        pos("spread tolerance", self.spread_tol_rel)?;
        if self.spread_tol_rel >= 0.5 {
            return err(format!(
                "spread tolerance = {}: must be < 0.5 (50 %)",
                self.spread_tol_rel
            ));
        }
        pos("stop-time tolerance (s)", self.stop_tol_s)?;
        pos("initial viscosity (Pa·s)", self.eta_initial_pa_s)?;
        pos("spread scatter (m)", self.spread_scatter_m)?;
        pos("stop-time scatter (s)", self.stop_scatter_s)?;
        pos("τy resolution", self.tau_resolution_rel)?;
        if !(self.monotone_slack_rel >= 0.0 && self.monotone_slack_rel < 0.5) {
            return err(format!(
                "monotone slack = {}: must be in [0, 0.5)",
                self.monotone_slack_rel
            ));
        }
        for (name, (lo, hi)) in [
            ("yield-stress bounds (Pa)", self.tau_bounds_pa),
            ("viscosity bounds (Pa·s)", self.eta_bounds_pa_s),
        ] {
            pos(name, lo)?;
            if !(hi > lo && hi.is_finite()) {
                return err(format!("{name}: upper {hi} must exceed lower {lo}"));
            }
        }
        if !(self.eta_initial_pa_s >= self.eta_bounds_pa_s.0
            && self.eta_initial_pa_s <= self.eta_bounds_pa_s.1)
        {
            return err(format!(
                "initial viscosity {} Pa·s is outside the bounds {:?}",
                self.eta_initial_pa_s, self.eta_bounds_pa_s
            ));
        }
        if self.max_runs_per_search < 2 || self.max_eta_points < 1 {
            return err("max_runs_per_search must be >= 2 and max_eta_points >= 1".into());
        }
        Ok(())
    }
}

/// An inversion option out of range (the message names the option).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct OptionsError(pub String);
