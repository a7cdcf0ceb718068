//! Options of a consolidation bleeding study and the parameters they give.

use crate::bleed1d::ViscosityHistory;
use crate::consolidation::{
    calibrate, water_viscosity_pa_s, ConsolidationParams, SurfaceCalibration,
    CALIBRATED_BENTONITE_SURFACE_M2_KG,
};
use crate::paper::paper;
use crate::study::bleed1d::source_at;
use crate::study::case_table::with_case_table;
use crate::study::fast_error::{invalid, FastStudyError};

/// Options of a consolidation study (the `bleed-1d` default model).
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ConsolidationOptions {
    /// Paper case (Case-1 or Case-2).
    pub case: String,
    /// Rheology history during the test.
    pub viscosity: ViscosityHistory,
    /// Cells over the column (default 400).
    pub cells: Option<usize>,
    /// Column (fill) height (m; default 0.2, the JSCE F 522 bag).
    pub column_height_m: Option<f64>,
    /// Duration (h; default 24).
    pub duration_h: Option<f64>,
    /// Calibrate the bentonite surface on Case-1 time-dependent (200 mm, 24 h) first.
    pub calibrate: bool,
    /// Temperature from mixing on (°C; `None`: 20 °C).
    pub temperature: Option<f64>,
    /// Samples of the uncertainty band (0: no band).
    pub band_samples: usize,
    /// Seed of the band.
    pub seed: u64,
}

impl Default for ConsolidationOptions {
    fn default() -> Self {
        Self {
            case: "Case-1".into(),
            viscosity: ViscosityHistory::TimeDependent,
            cells: None,
            column_height_m: None,
            duration_h: None,
            calibrate: false,
            temperature: None,
            band_samples: 16,
            seed: 1,
        }
    }
}

/// Cells of the band's runs (at most; the grid error at 100 cells is in docs).
pub(crate) const BAND_CELLS: usize = 100;

/// The parameters of one run with the provenance of the calibrated constant.
#[derive(Clone, Debug, PartialEq)]
pub struct ConsolidationSetup {
    /// Model parameters.
    pub params: ConsolidationParams,
    /// Temperature (°C; `None`: 20 °C).
    pub temperature_c: Option<f64>,
    /// Where the bentonite surface (the calibrated constant) comes from.
    pub provenance: String,
    /// The calibration, with `calibrate`.
    pub calibration: Option<SurfaceCalibration>,
}

/// The case's defaults, then the `[case]` table, then the overrides of `o`.
fn params_for(
    case: &str,
    o: &ConsolidationOptions,
    table: Option<&toml::Table>,
) -> Result<ConsolidationParams, FastStudyError> {
    let mut p = with_case_table(ConsolidationParams::for_case(case)?, table)?;
    if let Some(n) = o.cells {
        p.cells = n;
    }
    if let Some(h) = o.duration_h {
        if !(h > 0.0 && h.is_finite() && h <= 24.0 * 365.0) {
            return Err(invalid(format!(
                "--duration-h = {h}: must be in (0, 8760] h"
            )));
        }
        p.duration_s = h * 3600.0;
    }
    Ok(p)
}

/// The Case-1 time-dependent bag run the constant is calibrated on (24 h, 200 mm), with
/// the config and cells of `o`.
pub fn calibration_params(
    o: &ConsolidationOptions,
    table: Option<&toml::Table>,
) -> Result<ConsolidationParams, FastStudyError> {
    Ok(ConsolidationParams {
        duration_s: 24.0 * 3600.0,
        ..params_for(
            "Case-1",
            &ConsolidationOptions {
                duration_h: None,
                ..o.clone()
            },
            table,
        )?
    })
}

impl ConsolidationSetup {
    /// The setup of `case`; with `calibrate`, the bentonite surface is calibrated on
    /// Case-1 time-dependent in the 200 mm bag over 24 h (where it was measured) with
    /// the same config and cells, then the column height is applied.
    pub fn new(
        case: &str,
        o: &ConsolidationOptions,
        table: Option<&toml::Table>,
    ) -> Result<Self, FastStudyError> {
        let mut params = params_for(case, o, table)?;
        if let Some(t) = o.temperature {
            crate::temperature::check_temperature_c("--temperature", t)?;
        }
        let from_config = table.is_some_and(|t| t.contains_key("bentonite_specific_surface_m2_kg"));
        let mut provenance = if from_config {
            "user (config bentonite_specific_surface_m2_kg)".to_string()
        } else {
            format!(
                "built-in constant slurry::consolidation::CALIBRATED_BENTONITE_SURFACE_M2_KG = {CALIBRATED_BENTONITE_SURFACE_M2_KG} m2/kg, \
                 calibrated by bisection on Case-1 time-dependent to the measured 2.5 % (slurry-mps bleed-1d --calibrate)"
            )
        };
        let mut calibration = None;
        if o.calibrate {
            let base = ConsolidationParams {
                duration_s: 24.0 * 3600.0,
                ..params_for(
                    "Case-1",
                    &ConsolidationOptions {
                        duration_h: None,
                        ..o.clone()
                    },
                    table,
                )?
            };
            let target = paper()
                .bleeding_measurement("Case-1")
                .map(|m| m.bleeding_rate_percent)
                .ok_or_else(|| invalid("no Case-1 bleeding measurement"))?;
            let src = source_at("Case-1", ViscosityHistory::TimeDependent, None)?;
            let c = calibrate(&base, src.as_ref(), target)?;
            params.bentonite_specific_surface_m2_kg = c.bentonite_specific_surface_m2_kg;
            provenance = format!(
                "calibrated in this run: bisection on Case-1 time-dependent to the measured {target} % ({} iterations)",
                c.iterations
            );
            calibration = Some(c);
        }
        if let Some(h) = o.column_height_m {
            params.fill_height_m = h;
        }
        let mu_from_config = table.is_some_and(|t| t.contains_key("water_viscosity_pa_s"));
        if let (Some(t), false) = (o.temperature, mu_from_config) {
            params.water_viscosity_pa_s = water_viscosity_pa_s(t);
        }
        params.validate()?;
        Ok(Self {
            params,
            temperature_c: o.temperature,
            provenance,
            calibration,
        })
    }
}
