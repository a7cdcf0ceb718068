//! A member of the literature ensemble of the consolidation model's uncalibrated
//! constants (drawn and calibrated by [`super::band::literature_ensemble`]).

use super::params::ConsolidationParams;
use serde::Serialize;

/// One member of a literature ensemble: sampled (φg, m, r) and the bentonite surface
/// S_b calibrated with them on the calibration measurement.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LiteratureMember {
    /// Gel point φg (–).
    pub gel_point: f64,
    /// Exponent m of Py (–).
    pub yield_exponent: f64,
    /// r = Py(φ0)/τy (–).
    pub compressive_to_shear_ratio: f64,
    /// Calibrated S_b (m²/kg).
    pub bentonite_specific_surface_m2_kg: f64,
}

impl LiteratureMember {
    /// `p` with the member's (φg, m, r); S_b is left as in `p` (the sampler sets it).
    pub fn apply(&self, p: &ConsolidationParams) -> ConsolidationParams {
        ConsolidationParams {
            gel_point: self.gel_point,
            yield_exponent: self.yield_exponent,
            compressive_to_shear_ratio: self.compressive_to_shear_ratio,
            ..p.clone()
        }
    }
}
