//! The paper's Table 7 with the 1-D model: Case-1 and Case-2, time-dependent and
//! constant rheology, and the ±30 % settling-diameter sensitivity of Case-1.

use super::run::{bleed1d_run, source_at, Bleed1dRunSummary};
use super::setup::{Bleed1dCalibration, Bleed1dOptions, Bleed1dSetup};
use crate::bleed1d::{run as run_model, Bleed1dParams, ViscosityHistory};
use crate::study::fast_error::FastStudyError;
use serde::Serialize;
use std::collections::BTreeMap;
use std::time::Instant;

/// The bleeding of Case-1 time-dependent at a scaled settling diameter.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DiameterSensitivity {
    /// The scaled diameter (µm).
    pub settling_diameter_um: f64,
    /// Bleeding at it (percent).
    pub bleeding_rate_percent: f64,
    /// Change against the unscaled diameter (percent).
    pub change_percent: f64,
}

/// Result of the comparison (the `bleed-1d --compare` summary.json).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Bleed1dComparison {
    /// "1d".
    pub model: &'static str,
    /// The four runs.
    pub runs: Vec<Bleed1dRunSummary>,
    /// The settling diameter of the runs (µm).
    pub settling_diameter_um: Option<f64>,
    /// Where it comes from.
    pub settling_diameter_provenance: String,
    /// The calibration, if made in this run.
    pub calibration: Option<Bleed1dCalibration>,
    /// Keyed "diameter_x0.7", "diameter_x1.3".
    pub sensitivity_case1_time_dependent: BTreeMap<String, DiameterSensitivity>,
    /// What the paper states.
    pub paper_sensitivity: &'static str,
    /// Wall time (s).
    pub wall_time_s: f64,
    /// Bleeding of Case-1 time-dependent at the unscaled diameter (percent).
    #[serde(skip)]
    pub sensitivity_base_percent: f64,
}

/// Sensitivity of Case-1 time-dependent to the diameter (±30 %) and the base bleeding.
fn diameter_sensitivity(
    o: &Bleed1dOptions,
    table: Option<&toml::Table>,
) -> Result<(BTreeMap<String, DiameterSensitivity>, f64), FastStudyError> {
    let s1 = Bleed1dSetup::new("Case-1", o, table)?;
    let src = source_at("Case-1", ViscosityHistory::TimeDependent, o.temperature)?;
    let base = run_model(&s1.params, src.as_ref())?.bleeding_rate_percent;
    let mut sens = BTreeMap::new();
    for f in [0.7, 1.3] {
        let p = Bleed1dParams {
            settling_diameter_m: f * s1.params.settling_diameter_m,
            ..s1.params.clone()
        };
        let b = run_model(&p, src.as_ref())?.bleeding_rate_percent;
        sens.insert(
            format!("diameter_x{f}"),
            DiameterSensitivity {
                settling_diameter_um: p.settling_diameter_m * 1e6,
                bleeding_rate_percent: b,
                change_percent: 100.0 * (b / base - 1.0),
            },
        );
    }
    Ok((sens, base))
}

/// The Table 7 runs and the diameter sensitivity, with the overrides of `o` and the
/// config's `[case]` table (`o.case` and `o.viscosity` are not used).
pub fn bleed1d_compare(
    o: &Bleed1dOptions,
    table: Option<&toml::Table>,
) -> Result<Bleed1dComparison, FastStudyError> {
    let start = Instant::now();
    let mut runs = Vec::new();
    let mut last = None;
    for case in ["Case-1", "Case-2"] {
        let s = Bleed1dSetup::new(case, o, table)?;
        for h in [ViscosityHistory::TimeDependent, ViscosityHistory::Constant] {
            runs.push(bleed1d_run(case, h, &s)?.1);
        }
        last = Some(s);
    }
    let (sens, base) = diameter_sensitivity(o, table)?;
    Ok(Bleed1dComparison {
        model: "1d",
        runs,
        settling_diameter_um: last.as_ref().map(|s| s.params.settling_diameter_m * 1e6),
        settling_diameter_provenance: last
            .as_ref()
            .map(|s| s.provenance.clone())
            .unwrap_or_default(),
        calibration: last.and_then(|s| s.calibration),
        sensitivity_case1_time_dependent: sens,
        paper_sensitivity: "+-30 % particle size -> +-20 % bleeding (Section 5.5)",
        wall_time_s: start.elapsed().as_secs_f64(),
        sensitivity_base_percent: base,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_larger_floc_bleeds_more_and_the_runs_cover_table_7() {
        let o = Bleed1dOptions {
            cells: Some(100),
            ..Default::default()
        };
        let c = bleed1d_compare(&o, None).unwrap();
        assert_eq!(c.runs.len(), 4);
        let lo = &c.sensitivity_case1_time_dependent["diameter_x0.7"];
        let hi = &c.sensitivity_case1_time_dependent["diameter_x1.3"];
        // Stokes drift grows with D²: a larger diameter bleeds more.
        assert!(
            lo.change_percent < 0.0 && hi.change_percent > 0.0,
            "{lo:?} {hi:?}"
        );
        // The four runs carry the paper's Table 7 beside them.
        assert!(c.runs.iter().all(|r| r.paper_table7_percent.is_some()));
    }
}
