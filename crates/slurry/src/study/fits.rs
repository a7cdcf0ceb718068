//! The paper's ageing-fit recipe for one case (docs/ageing-fits.md), used by the `fit` and
//! `reproduce` studies: Eq. 8 on the measured spreads (F∞ at the cylinder, b at the
//! paper's), Eq. 9 KWW on Table 8's yield stresses (τ at the paper's; a variant with β at
//! the paper's), linear build-up on Table 8, the consistency of the paper's own fits, and
//! the working times.

use crate::ageing::{
    paper_consistency, AgeingError, FitReport, FlowDecay, FlowDecayFitSpec, Kww, KwwFitSpec,
    KwwSource, LinearBuildUp, LinearFitSpec, PaperConsistency, Param, ViscosityModel,
};
use crate::paper::{Eq8Fit, Eq9Fit, PaperData};
use crate::working_time::{
    working_time, NoWorkingTime, SpreadCurve, SpreadCurveError, WorkingTime, WorkingTimeOptions,
    DEFAULT_HORIZON_MIN, DEFAULT_THRESHOLD_MM,
};
use serde::Serialize;

/// Age (min) at which fitted laws are evaluated to show their extrapolation: the 24 h of
/// the bleeding test.
pub const BLEEDING_AGE_MIN: f64 = 24.0 * 60.0;

/// Errors of the fit recipe.
#[derive(Debug, thiserror::Error)]
pub enum FitsError {
    /// The paper lacks data for the case.
    #[error("{0}")]
    Paper(String),
    /// A fit failed.
    #[error(transparent)]
    Ageing(#[from] AgeingError),
    /// The measured spreads do not form a curve.
    #[error(transparent)]
    Curve(#[from] SpreadCurveError),
    /// An option is out of range.
    #[error("{0}")]
    Options(String),
}

/// Options of the working time in the fit recipe (the CLI flattens this struct).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
pub struct FitOptions {
    /// Workability threshold on the flow spread, in mm (paper: 180).
    #[cfg_attr(feature = "clap", arg(long, value_name = "MM", default_value_t = DEFAULT_THRESHOLD_MM))]
    pub threshold_mm: f64,
    /// Search horizon of the working time on the fitted Eq. 8, in minutes
    /// (the measured curve is searched only within its data).
    #[cfg_attr(feature = "clap", arg(long, value_name = "MIN", default_value_t = DEFAULT_HORIZON_MIN))]
    pub horizon_min: f64,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            threshold_mm: DEFAULT_THRESHOLD_MM,
            horizon_min: DEFAULT_HORIZON_MIN,
        }
    }
}

impl FitOptions {
    /// Both must be > 0 and finite; the error names the option.
    pub fn validate(&self) -> Result<(), FitsError> {
        if !(self.threshold_mm > 0.0 && self.threshold_mm.is_finite()) {
            return Err(FitsError::Options(format!(
                "--threshold-mm must be > 0 mm, got {}",
                self.threshold_mm
            )));
        }
        if !(self.horizon_min > 0.0 && self.horizon_min.is_finite()) {
            return Err(FitsError::Options(format!(
                "--horizon-min must be > 0 min, got {}",
                self.horizon_min
            )));
        }
        Ok(())
    }

    /// The working-time search options.
    pub fn working_time_options(&self) -> WorkingTimeOptions {
        WorkingTimeOptions {
            threshold_mm: self.threshold_mm,
            horizon_min: self.horizon_min,
            ..Default::default()
        }
    }
}

/// A fitted law and its report.
#[derive(Clone, Debug, PartialEq)]
pub struct Fitted<L> {
    /// The law.
    pub law: L,
    /// What the fit found.
    pub report: FitReport,
}

/// The three working times of a case.
#[derive(Clone, Debug, PartialEq)]
pub struct WorkingTimes {
    /// On the fitted Eq. 8.
    pub eq8_fit: Result<WorkingTime, NoWorkingTime>,
    /// On the measured points, piecewise linear.
    pub measured: Result<WorkingTime, NoWorkingTime>,
    /// On the paper's Eq. 8 forced through the end points.
    pub paper_eq8: Result<WorkingTime, NoWorkingTime>,
}

/// The recipe's outcome for one case.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseFits {
    /// Case name.
    pub case: String,
    /// Cylinder inner diameter (mm): Eq. 8's fixed F∞.
    pub cylinder_mm: f64,
    /// The paper's Eq. 8 fit.
    pub eq8_paper: Eq8Fit,
    /// The paper's Eq. 9 fit.
    pub eq9_paper: Eq9Fit,
    /// Measured flow ages (min), sorted.
    pub flow_age_min: Vec<f64>,
    /// Measured spreads (mm), same order.
    pub flow_spread_mm: Vec<f64>,
    /// Table 8 ages (min).
    pub table8_age_min: Vec<f64>,
    /// Table 8 yield stresses (Pa).
    pub table8_yield_stress_pa: Vec<f64>,
    /// Eq. 8 on the measured spreads.
    pub eq8: Fitted<FlowDecay>,
    /// Eq. 9 on Table 8 with τ at the paper's value, as an ageing source (η from Table 8).
    pub eq9: Fitted<KwwSource>,
    /// Eq. 9 on Table 8 with β at the paper's value instead.
    pub eq9_beta_fixed: Fitted<Kww>,
    /// Linear build-up on Table 8.
    pub linear: Fitted<LinearBuildUp>,
    /// The paper's own fits through its end points.
    pub consistency: PaperConsistency,
    /// Working times.
    pub working_time: WorkingTimes,
}

/// Eq. 8 on `(ages, spreads)`: F∞ fixed at the cylinder, b at the paper's value.
pub fn fit_eq8(
    ages_min: &[f64],
    spreads_mm: &[f64],
    cylinder_mm: f64,
    paper: &Eq8Fit,
) -> Result<Fitted<FlowDecay>, AgeingError> {
    let spec = FlowDecayFitSpec {
        f_inf_mm: Param::Fixed(cylinder_mm),
        b: Param::Fixed(paper.b),
        ..Default::default()
    };
    let (law, report) = FlowDecay::fit(ages_min, spreads_mm, &spec)?;
    Ok(Fitted { law, report })
}

/// Eq. 9 on `(ages s, τy Pa)`: τ fixed at the paper's value, τy0, Δτy, β free.
pub fn fit_eq9(
    ages_s: &[f64],
    tau_y_pa: &[f64],
    paper: &Eq9Fit,
) -> Result<Fitted<Kww>, AgeingError> {
    let spec = KwwFitSpec {
        tau_s: Param::Fixed(paper.tau_min * 60.0),
        ..Default::default()
    };
    let (law, report) = Kww::fit(ages_s, tau_y_pa, &spec)?;
    Ok(Fitted { law, report })
}

/// Linear build-up on `(ages s, τy Pa)`.
pub fn fit_linear(ages_s: &[f64], tau_y_pa: &[f64]) -> Result<Fitted<LinearBuildUp>, AgeingError> {
    let (law, report) = LinearBuildUp::fit(ages_s, tau_y_pa, &LinearFitSpec::default())?;
    Ok(Fitted { law, report })
}

/// The three working times of a case: on the fitted Eq. 8, on the measured points, and on
/// the paper's Eq. 8 through the end points.
fn working_times(
    eq8: &FlowDecay,
    c: &PaperConsistency,
    ages_min: &[f64],
    spreads_mm: &[f64],
    o: &FitOptions,
) -> Result<WorkingTimes, FitsError> {
    let wt_opts = o.working_time_options();
    let eq8_fit = working_time(|t| eq8.spread_mm(t), &wt_opts);
    let measured = SpreadCurve::new(ages_min.to_vec(), spreads_mm.to_vec())?;
    let paper_curve = FlowDecay {
        f_inf_mm: c.eq8.implied_f_inf_mm,
        f0_mm: c.eq8.f0_mm,
        alpha: c.eq8.alpha,
        b: c.eq8.b,
    };
    Ok(WorkingTimes {
        eq8_fit,
        measured: measured.working_time(o.threshold_mm),
        paper_eq8: working_time(|t| paper_curve.spread_mm(t), &wt_opts),
    })
}

/// The recipe for `case` of `p`.
pub fn fit_case(p: &PaperData, case: &str, o: &FitOptions) -> Result<CaseFits, FitsError> {
    let missing = |what: &str| FitsError::Paper(format!("no {what} for {case}"));
    let eq8_paper = p
        .eq8_fit_for(case)
        .ok_or_else(|| missing("Eq. 8 fit in the paper"))?;
    let eq9_paper = p
        .eq9_fit_for(case)
        .ok_or_else(|| missing("Eq. 9 fit in the paper"))?;
    let inv = p
        .rheology_inverse_for(case)
        .ok_or_else(|| missing("Table 8 row"))?;
    let (ages_min, spreads): (Vec<f64>, Vec<f64>) = p.flow_points_sorted(case).into_iter().unzip();
    let cyl_mm = p.flow_model.cylinder_inner_diameter_mm;
    let eq8 = fit_eq8(&ages_min, &spreads, cyl_mm, &eq8_paper)?;
    let ages_s: Vec<f64> = inv.age_min.iter().map(|m| m * 60.0).collect();
    let ty = &inv.yield_stress_pa;
    let spec9 = KwwFitSpec {
        tau_s: Param::Fixed(eq9_paper.tau_min * 60.0),
        ..Default::default()
    };
    let viscosity = ViscosityModel::from_table8(inv);
    let (src9, rep9) = KwwSource::fit(
        &ages_s,
        ty,
        &spec9,
        viscosity,
        inv.critical_shear_rate_per_s,
    )?;
    let spec9b = KwwFitSpec {
        beta: Param::Fixed(eq9_paper.beta),
        ..Default::default()
    };
    let (law9b, rep9b) = Kww::fit(&ages_s, ty, &spec9b)?;
    let linear = fit_linear(&ages_s, ty)?;
    let consistency = paper_consistency(p, case)?;
    let working_time = working_times(&eq8.law, &consistency, &ages_min, &spreads, o)?;
    Ok(CaseFits {
        case: case.to_string(),
        cylinder_mm: cyl_mm,
        eq8_paper,
        eq9_paper,
        flow_age_min: ages_min,
        flow_spread_mm: spreads,
        table8_age_min: inv.age_min.clone(),
        table8_yield_stress_pa: ty.clone(),
        eq8,
        eq9: Fitted {
            law: src9,
            report: rep9,
        },
        eq9_beta_fixed: Fitted {
            law: law9b,
            report: rep9b,
        },
        linear,
        consistency,
        working_time,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::paper;

    #[test]
    fn case2_recipe_fixes_what_the_data_cannot_determine() {
        let f = fit_case(paper(), "Case-2", &FitOptions::default()).unwrap();
        // Eq. 8: F∞ at the 80 mm cylinder and b at the paper's value are fixed.
        assert_eq!(f.eq8.law.f_inf_mm, 80.0);
        assert_eq!(f.eq8.law.b, f.eq8_paper.b);
        assert_eq!(f.eq8.report.fixed, ["f_inf_mm", "b"]);
        // Through the first measured spread (245 mm at 0 min: exp(0) = 1) within 1 mm.
        assert!((f.eq8.law.spread_mm(0.0) - f.flow_spread_mm[0]).abs() < 1.0);
        // Eq. 9: τ at the paper's 41.3 min.
        assert!((f.eq9.law.law.tau_s - 41.3 * 60.0).abs() < 1e-9);
        // Case-2's spread falls through 180 mm at the measured 50 min point (180 mm).
        let wm = f.working_time.measured.as_ref().unwrap().age_min;
        assert!((wm - 50.0).abs() < 1e-6, "{wm}");
        assert!(f.working_time.eq8_fit.is_ok());
    }

    #[test]
    fn bad_options_are_refused() {
        let o = FitOptions {
            threshold_mm: 0.0,
            ..Default::default()
        };
        assert!(o
            .validate()
            .unwrap_err()
            .to_string()
            .contains("--threshold-mm"));
        assert!(fit_case(paper(), "Case-9", &FitOptions::default()).is_err());
    }
}
