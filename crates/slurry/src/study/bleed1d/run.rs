//! One 1-D bleeding run of a paper case and its summary beside the measurement and the
//! paper's Table 7.

use super::setup::{Bleed1dCalibration, Bleed1dSetup};
use crate::bleed1d::{
    measured_cement_bottom_vs_top_percent, paper_source, paper_table7_percent, readings_by_hour,
    run as run_model, Bleed1dParams, Bleed1dResult, ViscosityHistory,
};
use crate::paper::paper;
use crate::rheology::AgeingSource;
use crate::study::fast_error::FastStudyError;
use crate::temperature::{Arrhenius, AtTemperature, EquivalentAge};
use serde::Serialize;
use std::collections::BTreeMap;

/// Measured (Table 6 and issue 4) values of a case.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MeasuredBleeding {
    /// 24 h bleeding (percent).
    pub bleeding_rate_percent: Option<f64>,
    /// Its standard deviation (percent).
    pub std_percent: Option<f64>,
    /// Cement content of the bottom against the top third (percent).
    pub cement_bottom_vs_top_percent: Option<f64>,
    /// The kinetics the paper describes.
    pub kinetics: &'static str,
}

impl MeasuredBleeding {
    /// The measurements of `case`.
    pub fn of(case: &str) -> Self {
        let m = paper().bleeding_measurement(case);
        Self {
            bleeding_rate_percent: m.map(|m| m.bleeding_rate_percent),
            std_percent: m.map(|m| m.std_percent),
            cement_bottom_vs_top_percent: measured_cement_bottom_vs_top_percent(case),
            kinetics: "Case-1: about 70 % of the 24 h bleeding within the first 6 h; \
                       Case-2: bleeding essentially ceases after 6 h (Section 4.2)",
        }
    }
}

/// Summary of one 1-D run (the `bleed-1d` summary.json).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Bleed1dRunSummary {
    /// "1d".
    pub model: &'static str,
    /// Case name.
    pub case: String,
    /// Rheology history name.
    pub viscosity: &'static str,
    /// Temperature (°C; `None`: 20 °C).
    pub temperature_c: Option<f64>,
    /// 24 h bleeding (percent).
    pub bleeding_rate_percent: f64,
    /// Readings keyed by the hour ("1", "3", ...).
    pub bleeding_percent_at_h: BTreeMap<String, f64>,
    /// Cement content of the bottom against the top third (percent).
    pub cement_bottom_vs_top_percent: f64,
    /// Wall time (s).
    pub wall_time_s: f64,
    /// Settling diameter (µm).
    pub settling_diameter_um: f64,
    /// Where it comes from.
    pub settling_diameter_provenance: String,
    /// The calibration, if made in this run.
    pub calibration: Option<Bleed1dCalibration>,
    /// The measurements.
    pub measured: MeasuredBleeding,
    /// The paper's Table 7 value.
    pub paper_table7_percent: Option<f64>,
    /// Age at which all unpacked solids are held (min).
    pub arrest_age_min: Option<f64>,
    /// When the clear water last grew (h).
    pub bleeding_last_growth_h: f64,
    /// Interface height (mm).
    pub interface_height_mm: f64,
    /// Sediment height (mm).
    pub sediment_height_mm: f64,
    /// Relative mass error.
    pub mass_error_relative: f64,
    /// Time steps.
    pub steps: u64,
    /// Cells.
    pub cells: usize,
    /// The drift law.
    pub drift: String,
    /// The rheology.
    pub rheology: String,
    /// The parameters.
    pub parameters: Bleed1dParams,
}

/// The rheology of `case` at temperature `t_c` (None: 20 °C as measured).
pub(crate) fn source_at(
    case: &str,
    h: ViscosityHistory,
    t_c: Option<f64>,
) -> Result<Box<dyn AgeingSource>, FastStudyError> {
    let src = paper_source(case, h)?;
    Ok(match t_c {
        None => src,
        Some(t) => Box::new(AtTemperature::new(
            src,
            EquivalentAge::constant(Arrhenius::default(), t)?,
        )),
    })
}

/// One run of `case` with rheology history `h`: the model's result and its summary.
pub fn bleed1d_run(
    case: &str,
    h: ViscosityHistory,
    s: &Bleed1dSetup,
) -> Result<(Bleed1dResult, Bleed1dRunSummary), FastStudyError> {
    let src = source_at(case, h, s.temperature_c)?;
    let r = run_model(&s.params, src.as_ref())?;
    let v = Bleed1dRunSummary {
        model: "1d",
        case: case.to_string(),
        viscosity: h.name(),
        temperature_c: s.temperature_c,
        bleeding_rate_percent: r.bleeding_rate_percent,
        bleeding_percent_at_h: readings_by_hour(&r.readings),
        cement_bottom_vs_top_percent: r.cement_bottom_vs_top_percent,
        wall_time_s: r.wall_time_s,
        settling_diameter_um: s.params.settling_diameter_m * 1e6,
        settling_diameter_provenance: s.provenance.clone(),
        calibration: s.calibration.clone(),
        measured: MeasuredBleeding::of(case),
        paper_table7_percent: paper_table7_percent(case, h),
        arrest_age_min: r.arrest_age_s.map(|a| a / 60.0),
        bleeding_last_growth_h: r.last_growth_s / 3600.0,
        interface_height_mm: r.interface_height_m * 1e3,
        sediment_height_mm: r.sediment_height_m * 1e3,
        mass_error_relative: r.mass_error,
        steps: r.steps,
        cells: s.params.cells,
        drift: r.drift.clone(),
        rheology: r.rheology.clone(),
        parameters: s.params.clone(),
    };
    Ok((r, v))
}
