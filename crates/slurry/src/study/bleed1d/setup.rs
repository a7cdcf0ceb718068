//! Options and parameters of a 1-D bleeding run: the case's defaults, a config's
//! `[case]` table, the overrides, and optionally the calibrated settling diameter.

use crate::bleed1d::{
    calibrate, paper_source, Bleed1dParams, ViscosityHistory, CALIBRATED_SETTLING_DIAMETER_M,
};
use crate::paper::paper;
use crate::study::case_table::with_case_table;
use crate::study::fast_error::{invalid, FastStudyError};
use serde::Serialize;

/// Options of a 1-D bleeding study.
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
pub struct Bleed1dOptions {
    /// Paper case (Case-1 or Case-2): its mix (volume fractions, Table 3 convention)
    /// and its Table 8 rheology.
    #[cfg_attr(
        feature = "clap",
        arg(long, default_value_t = Bleed1dOptions::default().case, value_name = "NAME")
    )]
    pub case: String,
    /// Rheology during the 24 h test: time-dependent (Table 8 at 0/30/60 min, linear
    /// in between, held at the 60 min values afterwards) or constant (the 0 min values).
    #[cfg_attr(
        feature = "clap",
        arg(long, value_enum, default_value_t = Bleed1dOptions::default().viscosity)
    )]
    pub viscosity: ViscosityHistory,
    /// Finite-volume cells over the fill height (default 1000, i.e. 0.2 mm cells over
    /// 200 mm).
    #[cfg_attr(feature = "clap", arg(long, value_name = "N"))]
    pub cells: Option<usize>,
    /// Effective settling diameter D in micrometres (µm), the model's one free
    /// constant (default: the value calibrated on Case-1 time-dependent to the
    /// measured 2.5 %).
    #[cfg_attr(feature = "clap", arg(long, value_name = "UM"))]
    pub settling_diameter_um: Option<f64>,
    /// Calibrate the settling diameter first: bisection on Case-1 time-dependent to
    /// the measured 2.5 % bleeding (the other parameters from --config and --cells);
    /// replaces --settling-diameter-um.
    #[cfg_attr(feature = "clap", arg(long))]
    pub calibrate: bool,
    /// Temperature of the specimen from mixing on (°C, -10 to 60): the viscosity
    /// history runs on the Arrhenius equivalent age (Table 8 was measured at 20 °C;
    /// the calibration of --calibrate stays at 20 °C, where the bleeding was measured).
    #[cfg_attr(
        feature = "clap",
        arg(long, value_name = "C", allow_negative_numbers = true)
    )]
    pub temperature: Option<f64>,
}

impl Default for Bleed1dOptions {
    fn default() -> Self {
        Self {
            case: "Case-1".into(),
            viscosity: ViscosityHistory::TimeDependent,
            cells: None,
            settling_diameter_um: None,
            calibrate: false,
            temperature: None,
        }
    }
}

/// The calibration made with `calibrate`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Bleed1dCalibration {
    /// Calibrated settling diameter (µm).
    pub settling_diameter_um: f64,
    /// Bleeding at it (percent).
    pub bleeding_rate_percent: f64,
    /// The target (percent).
    pub target_percent: f64,
    /// Bisection iterations.
    pub iterations: u32,
    /// The built-in constant (µm), for comparison.
    pub built_in_constant_um: f64,
}

/// The parameters of one run, with the provenance of the diameter.
#[derive(Clone, Debug, PartialEq)]
pub struct Bleed1dSetup {
    /// Model parameters.
    pub params: Bleed1dParams,
    /// Temperature (°C; `None`: 20 °C as measured).
    pub temperature_c: Option<f64>,
    /// Where the settling diameter comes from.
    pub provenance: String,
    /// The calibration, with `calibrate`.
    pub calibration: Option<Bleed1dCalibration>,
}

/// Parameters for `case`: the case's defaults, then the config's `[case]` table, then
/// the overrides of `o`.
fn params_for(
    case: &str,
    o: &Bleed1dOptions,
    table: Option<&toml::Table>,
) -> Result<Bleed1dParams, FastStudyError> {
    let mut p = with_case_table(Bleed1dParams::for_case(case)?, table)?;
    if let Some(n) = o.cells {
        p.cells = n;
    }
    if let Some(d) = o.settling_diameter_um {
        if !(d > 0.0 && d.is_finite()) {
            return Err(invalid(format!(
                "--settling-diameter-um = {d}: must be > 0 micrometres"
            )));
        }
        p.settling_diameter_m = d / 1e6;
    }
    p.validate()?;
    Ok(p)
}

/// Calibrate the diameter on Case-1 time-dependent with the same overrides: the
/// calibration, the diameter (m) and the target (percent).
fn calibrated(
    o: &Bleed1dOptions,
    table: Option<&toml::Table>,
) -> Result<(Bleed1dCalibration, f64, f64), FastStudyError> {
    let base = params_for("Case-1", o, table)?;
    let src = paper_source("Case-1", ViscosityHistory::TimeDependent)?;
    let target = paper()
        .bleeding_measurement("Case-1")
        .map(|m| m.bleeding_rate_percent)
        .ok_or_else(|| invalid("no Table 6 measurement for Case-1"))?;
    let c = calibrate(&base, src.as_ref(), target)?;
    let summary = Bleed1dCalibration {
        settling_diameter_um: c.settling_diameter_m * 1e6,
        bleeding_rate_percent: c.bleeding_rate_percent,
        target_percent: c.target_percent,
        iterations: c.iterations,
        built_in_constant_um: CALIBRATED_SETTLING_DIAMETER_M * 1e6,
    };
    Ok((summary, c.settling_diameter_m, target))
}

impl Bleed1dSetup {
    /// The setup of `case`: its parameters and, with `calibrate`, the calibrated
    /// diameter (calibrated on Case-1 time-dependent with the same overrides).
    pub fn new(
        case: &str,
        o: &Bleed1dOptions,
        table: Option<&toml::Table>,
    ) -> Result<Self, FastStudyError> {
        let mut params = params_for(case, o, table)?;
        let from_config = table.is_some_and(|t| t.contains_key("settling_diameter_m"));
        let mut provenance = if o.settling_diameter_um.is_some() {
            "user (--settling-diameter-um)".to_string()
        } else if from_config {
            "user (config settling_diameter_m)".to_string()
        } else {
            "built-in constant slurry::bleed1d::CALIBRATED_SETTLING_DIAMETER_M, calibrated by \
             bisection on Case-1 time-dependent to the measured 2.5 % (slurry-mps bleed-1d --calibrate)"
                .to_string()
        };
        let mut calibration = None;
        if o.calibrate {
            let (c, d_m, target) = calibrated(o, table)?;
            params.settling_diameter_m = d_m;
            provenance = format!(
                "calibrated in this run: bisection on Case-1 time-dependent to the measured {target} % \
                 ({} iterations)",
                c.iterations
            );
            calibration = Some(c);
        }
        if let Some(t) = o.temperature {
            crate::temperature::check_temperature_c("--temperature", t)?;
        }
        Ok(Self {
            params,
            temperature_c: o.temperature,
            provenance,
            calibration,
        })
    }
}
