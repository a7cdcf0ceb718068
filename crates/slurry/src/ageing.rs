//! Ageing laws of the slurry and their fits to the paper's data.
//!
//! * [`Kww`]: the paper's Eq. 9, a stretched (Kohlrausch–Williams–Watts)
//!   exponential growth of the yield stress,
//!   τy(t) = τy0 + Δτy (1 − exp(−(t/τ)^β)).
//! * [`LinearBuildUp`]: linear structural build-up at rest (Roussel 2006),
//!   τy(t) = τy0 + A_thix t.
//! * [`YieldStressSource`] (aliases [`KwwSource`], [`LinearBuildUpSource`])
//!   turns a yield-stress law into an [`AgeingSource`] for the simulation.
//! * [`FlowDecay`]: the paper's Eq. 8 for the flow spread,
//!   F(t) = F∞ + (F0 − F∞) exp(−α t^b), t in **minutes** as in the paper.
//! * [`paper_consistency`]: what the paper's published α, b (Eq. 8) and τ, β
//!   (Eq. 9) imply when forced through the paper's own end points.
//!
//! ## Choices
//!
//! * Only τy ages through the fitted law. The plastic viscosity η comes from a
//!   [`ViscosityModel`]: constant, or interpolated linearly in a table (Table 8
//!   gives η at 0, 30 and 60 min) and held at the end values outside it: η is
//!   never extrapolated along a trend. γ̇c is constant (the paper fixes 0.05 1/s)
//!   and the flow index is 1 (Bingham).
//! * Every fit takes a [`Param`] per law parameter: `Free` or `Fixed(value)`.
//!   With the paper's two or three points per case the four-parameter laws are
//!   under-determined; the caller fixes parameters and the [`FitReport`] lists
//!   which were fixed, which ended on a bound, and gives no standard errors when
//!   there are no degrees of freedom (n ≤ number of free parameters).
//! * Bounds (physical): τy0, Δτy, A_thix ≥ 0; β ∈ [0.1, 10]; τ ∈ [10⁻³, 100] ×
//!   the last data age; F0 > 0, F∞ ≥ 0, α ≥ 0, b ∈ [0.1, 5].
//! * Ages outside the data are extrapolation: [`YieldStressSource::extrapolation`]
//!   and [`FitReport::extrapolation`] say how far outside an age is.
//!
//! Ages are seconds (SI) everywhere except in [`FlowDecay`], which keeps the
//! paper's minutes (its α has units min^−b).

use crate::lsq::{fit_curve, LsqError, LsqOptions};
use crate::paper::PaperData;
use crate::rheology::{AgeingSource, RheologyParams};
use serde::Serialize;
use thiserror::Error;

/// A failed ageing fit or a bad ageing law.
#[derive(Debug, Error, PartialEq)]
pub enum AgeingError {
    /// The least-squares solver refused the problem.
    #[error("least squares: {0}")]
    Lsq(#[from] LsqError),
    /// Bad input data (lengths, non-finite values, too few points).
    #[error("bad data: {0}")]
    Data(String),
    /// A law or viscosity model out of range.
    #[error("bad parameters: {0}")]
    Params(String),
    /// The paper has no such case or lacks the data for it.
    #[error("paper data: {0}")]
    Paper(String),
}

/// How a fit treats one parameter of a law.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum Param {
    /// Fitted (from an automatic initial guess, within the law's bounds).
    #[default]
    Free,
    /// Held at the given value (in the units of the law's field).
    Fixed(f64),
}

/// Where an age lies relative to the data a law was fitted to.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Extrapolation {
    /// The age asked for (units of the data: s, or min for [`FlowDecay`]).
    pub age: f64,
    /// First data age.
    pub data_start: f64,
    /// Last data age.
    pub data_end: f64,
    /// Distance outside the data range (> 0), same units.
    pub outside_by: f64,
    /// `true` if the age is after the last data age, `false` if before the first.
    pub after: bool,
    /// age / last data age (e.g. 24 for 24 h on data ending at 60 min; ∞ if the
    /// data end at 0).
    pub ratio_to_data_end: f64,
}

impl Extrapolation {
    /// `None` if `age` is within `range` (inclusive), else how far outside it is.
    pub fn check(range: (f64, f64), age: f64) -> Option<Self> {
        let (a, b) = range;
        let (outside_by, after) = if age > b {
            (age - b, true)
        } else if age < a {
            (a - age, false)
        } else {
            return None;
        };
        Some(Self {
            age,
            data_start: a,
            data_end: b,
            outside_by,
            after,
            ratio_to_data_end: if b != 0.0 { age / b } else { f64::INFINITY },
        })
    }
}

impl std::fmt::Display for Extrapolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "age {} is {} {} the data ({} to {}), {:.3} x the last data age",
            self.age,
            self.outside_by,
            if self.after { "after" } else { "before" },
            self.data_start,
            self.data_end,
            self.ratio_to_data_end
        )
    }
}

/// What a fit found, parameter by parameter, in the units of the law's fields.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FitReport {
    /// Parameter names, in the law's order (e.g. `tau_y0_pa`, `tau_s`).
    pub names: Vec<&'static str>,
    /// Parameter values (fitted or fixed).
    pub values: Vec<f64>,
    /// One-sigma standard errors of the free parameters; `None` for fixed
    /// ones and for those that ended on a bound, and for all when there are no
    /// degrees of freedom or the free parameters are not determined by the data
    /// (singular JᵀJ).
    pub std_errors: Vec<Option<f64>>,
    /// Names of the parameters held fixed.
    pub fixed: Vec<&'static str>,
    /// Names of the free parameters that ended on a bound (the data push them
    /// beyond the physical range; the fit is then a constrained optimum).
    pub at_bound: Vec<&'static str>,
    /// Number of data points.
    pub n_points: usize,
    /// Degrees of freedom: points − free parameters (0 if negative).
    pub dof: usize,
    /// Sum of squared residuals (units of the data squared).
    pub ssr: f64,
    /// 1 − SSR/SST (NaN if all data values are equal).
    pub r_squared: f64,
    /// Root-mean-square residual sqrt(SSR/n) (units of the data).
    pub rms_residual: f64,
    /// Levenberg–Marquardt iterations (0 if nothing was free).
    pub iterations: usize,
    /// Whether the solver met its convergence criterion.
    pub converged: bool,
    /// (first, last) data age, units of the data ages.
    pub data_range: (f64, f64),
}

impl FitReport {
    /// Value of the parameter `name`.
    pub fn value(&self, name: &str) -> Option<f64> {
        self.names
            .iter()
            .position(|n| *n == name)
            .map(|i| self.values[i])
    }

    /// Standard error of the parameter `name` (`None` if fixed or unavailable).
    pub fn std_error(&self, name: &str) -> Option<f64> {
        self.names
            .iter()
            .position(|n| *n == name)
            .and_then(|i| self.std_errors[i])
    }

    /// `None` if `age` is within the fitted data range, else how far outside.
    pub fn extrapolation(&self, age: f64) -> Option<Extrapolation> {
        Extrapolation::check(self.data_range, age)
    }
}

/// Check fit data: equal lengths, at least one point, finite values.
fn check_data(ages: &[f64], values: &[f64]) -> Result<(f64, f64), AgeingError> {
    if ages.len() != values.len() {
        return Err(AgeingError::Data(format!(
            "{} ages but {} values",
            ages.len(),
            values.len()
        )));
    }
    if ages.is_empty() {
        return Err(AgeingError::Data("no data points".into()));
    }
    if let Some(i) = ages
        .iter()
        .zip(values)
        .position(|(a, v)| !a.is_finite() || !v.is_finite())
    {
        return Err(AgeingError::Data(format!("point {i} is not finite")));
    }
    let lo = ages.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = ages.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    Ok((lo, hi))
}

/// Fit `model(x, full_params)` with the parameters marked [`Param::Fixed`] held,
/// and describe the result.
#[allow(clippy::too_many_arguments)]
fn report<F>(
    names: &[&'static str],
    specs: &[Param],
    initial: &[f64],
    bounds: &[(f64, f64)],
    model: F,
    x: &[f64],
    y: &[f64],
    opts: &LsqOptions,
) -> Result<FitReport, AgeingError>
where
    F: Fn(f64, &[f64]) -> f64,
{
    let data_range = check_data(x, y)?;
    let np = names.len();
    let mut template = Vec::with_capacity(np);
    for j in 0..np {
        template.push(match specs[j] {
            Param::Fixed(v) if !v.is_finite() => {
                return Err(AgeingError::Params(format!("{} fixed at {v}", names[j])))
            }
            Param::Fixed(v) => v,
            Param::Free => initial[j],
        });
    }
    let free: Vec<usize> = (0..np).filter(|&j| specs[j] == Param::Free).collect();
    let fixed: Vec<&'static str> = (0..np)
        .filter(|&j| specs[j] != Param::Free)
        .map(|j| names[j])
        .collect();
    let expand = |q: &[f64]| {
        let mut p = template.clone();
        for (k, &j) in free.iter().enumerate() {
            p[j] = q[k];
        }
        p
    };
    let n = x.len();
    let mut std_errors = vec![None; np];
    let mut at_bound = Vec::new();
    let (values, ssr, iterations, converged) = if free.is_empty() {
        let ssr: f64 = x
            .iter()
            .zip(y)
            .map(|(&t, &v)| (model(t, &template) - v).powi(2))
            .sum();
        (template.clone(), ssr, 0, true)
    } else {
        let p0: Vec<f64> = free.iter().map(|&j| initial[j]).collect();
        let b: Vec<(f64, f64)> = free.iter().map(|&j| bounds[j]).collect();
        let r = fit_curve(|t, q| model(t, &expand(q)), x, y, &p0, Some(&b), opts)?;
        for (k, &j) in free.iter().enumerate() {
            std_errors[j] = r
                .std_errors
                .as_ref()
                .map(|se| se[k])
                .filter(|v| v.is_finite());
            if r.at_bound[k] {
                at_bound.push(names[j]);
            }
        }
        (expand(&r.params), r.ssr, r.iterations, r.converged)
    };
    let mean = y.iter().sum::<f64>() / n as f64;
    let sst: f64 = y.iter().map(|v| (v - mean) * (v - mean)).sum();
    Ok(FitReport {
        names: names.to_vec(),
        values,
        std_errors,
        fixed,
        at_bound,
        n_points: n,
        dof: n.saturating_sub(free.len()),
        ssr,
        r_squared: if sst > 0.0 { 1.0 - ssr / sst } else { f64::NAN },
        rms_residual: (ssr / n as f64).sqrt(),
        iterations,
        converged,
        data_range,
    })
}

/// A yield-stress law τy(age).
pub trait YieldStressLaw: Send + Sync {
    /// Yield stress (Pa) at material age `age_s` (s; negative ages count as 0).
    fn yield_stress_pa(&self, age_s: f64) -> f64;
    /// Short description for reports.
    fn describe(&self) -> String;
}

/// The paper's Eq. 9: τy(t) = τy0 + Δτy (1 − exp(−(t/τ)^β)), SI units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Kww {
    /// Initial yield stress τy0 (Pa).
    pub tau_y0_pa: f64,
    /// Maximum additional yield stress Δτy (Pa); τy → τy0 + Δτy as t → ∞.
    pub delta_tau_y_pa: f64,
    /// Characteristic time τ (s).
    pub tau_s: f64,
    /// Stretching exponent β (–).
    pub beta: f64,
}

/// Options of [`Kww::fit`]: one [`Param`] per parameter (units of [`Kww`]'s
/// fields) and the solver options.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct KwwFitSpec {
    /// τy0 (Pa).
    pub tau_y0_pa: Param,
    /// Δτy (Pa).
    pub delta_tau_y_pa: Param,
    /// τ (s).
    pub tau_s: Param,
    /// β (–).
    pub beta: Param,
    /// Solver options.
    pub options: LsqOptions,
}

impl Kww {
    /// Parameter names in [`FitReport`] order.
    pub const NAMES: [&'static str; 4] = ["tau_y0_pa", "delta_tau_y_pa", "tau_s", "beta"];

    fn eval(age_s: f64, p: &[f64]) -> f64 {
        let t = age_s.max(0.0);
        p[0] + p[1] * (-(-(t / p[2]).powf(p[3])).exp_m1())
    }

    /// Fit to yield stresses `values_pa` at ages `ages_s` (s).
    pub fn fit(
        ages_s: &[f64],
        values_pa: &[f64],
        spec: &KwwFitSpec,
    ) -> Result<(Kww, FitReport), AgeingError> {
        let (_, end) = check_data(ages_s, values_pa)?;
        let (vmin, vmax) = min_max(values_pa);
        let first = values_pa[argmin(ages_s)];
        let end = if end > 0.0 { end } else { 1.0 };
        let initial = [
            first.max(0.0),
            (2.0 * (vmax - vmin)).max(1.0),
            end,
            match spec.beta {
                Param::Fixed(b) => b,
                Param::Free => 1.5,
            },
        ];
        let bounds = [
            (0.0, f64::INFINITY),
            (0.0, f64::INFINITY),
            (1e-3 * end, 100.0 * end),
            (0.1, 10.0),
        ];
        let specs = [spec.tau_y0_pa, spec.delta_tau_y_pa, spec.tau_s, spec.beta];
        let rep = report(
            &Self::NAMES,
            &specs,
            &initial,
            &bounds,
            Self::eval,
            ages_s,
            values_pa,
            &spec.options,
        )?;
        let v = &rep.values;
        let law = Kww {
            tau_y0_pa: v[0],
            delta_tau_y_pa: v[1],
            tau_s: v[2],
            beta: v[3],
        };
        Ok((law, rep))
    }
}

impl YieldStressLaw for Kww {
    fn yield_stress_pa(&self, age_s: f64) -> f64 {
        Self::eval(
            age_s,
            &[self.tau_y0_pa, self.delta_tau_y_pa, self.tau_s, self.beta],
        )
    }
    fn describe(&self) -> String {
        format!(
            "KWW tau_y = {:.3} + {:.3} (1 - exp(-(t/{:.2} min)^{:.3})) Pa",
            self.tau_y0_pa,
            self.delta_tau_y_pa,
            self.tau_s / 60.0,
            self.beta
        )
    }
}

/// Linear structural build-up (Roussel 2006): τy(t) = τy0 + A_thix t, SI units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LinearBuildUp {
    /// Yield stress at age 0 (Pa).
    pub tau_y0_pa: f64,
    /// Structuration rate A_thix (Pa/s).
    pub a_thix_pa_per_s: f64,
}

/// Options of [`LinearBuildUp::fit`] (units of [`LinearBuildUp`]'s fields).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct LinearFitSpec {
    /// τy0 (Pa).
    pub tau_y0_pa: Param,
    /// A_thix (Pa/s).
    pub a_thix_pa_per_s: Param,
    /// Solver options.
    pub options: LsqOptions,
}

impl LinearBuildUp {
    /// Parameter names in [`FitReport`] order.
    pub const NAMES: [&'static str; 2] = ["tau_y0_pa", "a_thix_pa_per_s"];

    fn eval(age_s: f64, p: &[f64]) -> f64 {
        p[0] + p[1] * age_s.max(0.0)
    }

    /// Fit to yield stresses `values_pa` at ages `ages_s` (s), with τy0 ≥ 0
    /// and A_thix ≥ 0.
    pub fn fit(
        ages_s: &[f64],
        values_pa: &[f64],
        spec: &LinearFitSpec,
    ) -> Result<(LinearBuildUp, FitReport), AgeingError> {
        let (start, end) = check_data(ages_s, values_pa)?;
        let (vmin, vmax) = min_max(values_pa);
        let span = if end > start { end - start } else { 1.0 };
        let initial = [vmin.max(0.0), ((vmax - vmin) / span).max(0.0)];
        let bounds = [(0.0, f64::INFINITY), (0.0, f64::INFINITY)];
        let specs = [spec.tau_y0_pa, spec.a_thix_pa_per_s];
        let rep = report(
            &Self::NAMES,
            &specs,
            &initial,
            &bounds,
            Self::eval,
            ages_s,
            values_pa,
            &spec.options,
        )?;
        let law = LinearBuildUp {
            tau_y0_pa: rep.values[0],
            a_thix_pa_per_s: rep.values[1],
        };
        Ok((law, rep))
    }
}

impl YieldStressLaw for LinearBuildUp {
    fn yield_stress_pa(&self, age_s: f64) -> f64 {
        Self::eval(age_s, &[self.tau_y0_pa, self.a_thix_pa_per_s])
    }
    fn describe(&self) -> String {
        format!(
            "linear build-up tau_y = {:.3} Pa + {:.4} Pa/min t",
            self.tau_y0_pa,
            self.a_thix_pa_per_s * 60.0
        )
    }
}

fn min_max(v: &[f64]) -> (f64, f64) {
    v.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        })
}

fn argmin(v: &[f64]) -> usize {
    (0..v.len())
        .min_by(|&i, &j| v[i].total_cmp(&v[j]))
        .unwrap_or(0)
}

/// Plastic viscosity as a function of age, for a [`YieldStressSource`].
#[derive(Clone, Debug, PartialEq)]
pub enum ViscosityModel {
    /// The same η (Pa·s) at every age.
    Constant(f64),
    /// Linear interpolation in a table (ages in s, strictly increasing; η in
    /// Pa·s), held at the first/last value outside it (no trend extrapolation).
    Table {
        /// Ages (s).
        ages_s: Vec<f64>,
        /// η at each age (Pa·s).
        plastic_viscosity_pa_s: Vec<f64>,
    },
}

impl ViscosityModel {
    /// Table 8's η of the paper's case `inv` (0, 30, 60 min).
    pub fn from_table8(inv: &crate::paper::RheologyInverse) -> Self {
        Self::Table {
            ages_s: inv.age_min.iter().map(|m| m * 60.0).collect(),
            plastic_viscosity_pa_s: inv.plastic_viscosity_pa_s.clone(),
        }
    }

    /// Check ranges: η > 0 and finite; table ages strictly increasing.
    pub fn validate(&self) -> Result<(), AgeingError> {
        let bad_eta = |v: f64| !(v > 0.0 && v.is_finite());
        match self {
            Self::Constant(v) => {
                if bad_eta(*v) {
                    return Err(AgeingError::Params(format!(
                        "plastic viscosity {v} Pa s: must be > 0"
                    )));
                }
            }
            Self::Table {
                ages_s,
                plastic_viscosity_pa_s: eta,
            } => {
                if ages_s.is_empty() || ages_s.len() != eta.len() {
                    return Err(AgeingError::Params(format!(
                        "viscosity table: {} ages, {} values (need the same number, >= 1)",
                        ages_s.len(),
                        eta.len()
                    )));
                }
                if ages_s
                    .windows(2)
                    .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
                {
                    return Err(AgeingError::Params(
                        "viscosity table: ages must increase strictly".into(),
                    ));
                }
                if let Some(v) = eta.iter().find(|v| bad_eta(**v)) {
                    return Err(AgeingError::Params(format!(
                        "viscosity table: {v} Pa s must be > 0"
                    )));
                }
            }
        }
        Ok(())
    }

    /// η (Pa·s) at age `age_s` (s).
    pub fn at(&self, age_s: f64) -> f64 {
        match self {
            Self::Constant(v) => *v,
            Self::Table {
                ages_s: a,
                plastic_viscosity_pa_s: e,
            } => {
                let last = a.len() - 1;
                if age_s <= a[0] {
                    return e[0];
                }
                if age_s >= a[last] {
                    return e[last];
                }
                let k = a.partition_point(|&x| x <= age_s) - 1;
                let w = (age_s - a[k]) / (a[k + 1] - a[k]);
                e[k] + w * (e[k + 1] - e[k])
            }
        }
    }
}

/// An [`AgeingSource`] whose yield stress follows a [`YieldStressLaw`], with η
/// from a [`ViscosityModel`] and a constant γ̇c (flow index 1).
#[derive(Clone, Debug, PartialEq)]
pub struct YieldStressSource<L> {
    /// The yield-stress law.
    pub law: L,
    /// Plastic viscosity as a function of age.
    pub viscosity: ViscosityModel,
    /// Critical shear rate γ̇c (1/s, > 0) of the bi-viscosity law.
    pub critical_shear_rate_per_s: f64,
    /// The age range (s) of the data behind the law, if known.
    pub data_range_s: Option<(f64, f64)>,
}

/// The paper's Eq. 9 as an ageing source.
pub type KwwSource = YieldStressSource<Kww>;
/// Linear structural build-up as an ageing source.
pub type LinearBuildUpSource = YieldStressSource<LinearBuildUp>;

impl<L: YieldStressLaw> YieldStressSource<L> {
    /// Build a source; checks η and γ̇c. `data_range_s` is the age range (s)
    /// the law was fitted to (`None` if it was not fitted).
    pub fn new(
        law: L,
        viscosity: ViscosityModel,
        critical_shear_rate_per_s: f64,
        data_range_s: Option<(f64, f64)>,
    ) -> Result<Self, AgeingError> {
        viscosity.validate()?;
        if !(critical_shear_rate_per_s > 0.0 && critical_shear_rate_per_s.is_finite()) {
            return Err(AgeingError::Params(format!(
                "critical shear rate {critical_shear_rate_per_s} 1/s: must be > 0"
            )));
        }
        Ok(Self {
            law,
            viscosity,
            critical_shear_rate_per_s,
            data_range_s,
        })
    }

    /// `None` if `age_s` (s) lies within the fitted data range (or the range is
    /// unknown), else how far outside it is (in s).
    pub fn extrapolation(&self, age_s: f64) -> Option<Extrapolation> {
        self.data_range_s
            .and_then(|r| Extrapolation::check(r, age_s))
    }
}

impl YieldStressSource<Kww> {
    /// Fit Eq. 9 to (age s, τy Pa) data and wrap it as a source.
    pub fn fit(
        ages_s: &[f64],
        values_pa: &[f64],
        spec: &KwwFitSpec,
        viscosity: ViscosityModel,
        critical_shear_rate_per_s: f64,
    ) -> Result<(Self, FitReport), AgeingError> {
        let (law, rep) = Kww::fit(ages_s, values_pa, spec)?;
        let s = Self::new(
            law,
            viscosity,
            critical_shear_rate_per_s,
            Some(rep.data_range),
        )?;
        Ok((s, rep))
    }
}

impl YieldStressSource<LinearBuildUp> {
    /// Fit linear build-up to (age s, τy Pa) data and wrap it as a source.
    pub fn fit(
        ages_s: &[f64],
        values_pa: &[f64],
        spec: &LinearFitSpec,
        viscosity: ViscosityModel,
        critical_shear_rate_per_s: f64,
    ) -> Result<(Self, FitReport), AgeingError> {
        let (law, rep) = LinearBuildUp::fit(ages_s, values_pa, spec)?;
        let s = Self::new(
            law,
            viscosity,
            critical_shear_rate_per_s,
            Some(rep.data_range),
        )?;
        Ok((s, rep))
    }
}

impl<L: YieldStressLaw> AgeingSource for YieldStressSource<L> {
    fn params_at(&self, age_s: f64) -> RheologyParams {
        RheologyParams::bingham(
            self.law.yield_stress_pa(age_s).max(0.0),
            self.viscosity.at(age_s),
            self.critical_shear_rate_per_s,
        )
    }
    fn data_range_s(&self) -> Option<(f64, f64)> {
        self.data_range_s
    }
    fn describe(&self) -> String {
        let eta = match &self.viscosity {
            ViscosityModel::Constant(v) => format!("constant eta = {v} Pa s"),
            ViscosityModel::Table { ages_s, .. } => {
                format!("eta interpolated in a {}-age table", ages_s.len())
            }
        };
        let range = match self.data_range_s {
            Some((a, b)) => format!(", fitted to {:.0}-{:.0} min", a / 60.0, b / 60.0),
            None => String::new(),
        };
        format!("{}; {eta}{range}", self.law.describe())
    }
}

/// The paper's Eq. 8: F(t) = F∞ + (F0 − F∞) exp(−α t^b), t in **min**, F in mm.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FlowDecay {
    /// Asymptotic minimum spread F∞ (mm).
    pub f_inf_mm: f64,
    /// Spread at age 0, F0 (mm).
    pub f0_mm: f64,
    /// Rate constant α (min^−b).
    pub alpha: f64,
    /// Exponent b (–).
    pub b: f64,
}

/// Options of [`FlowDecay::fit`] (units of [`FlowDecay`]'s fields).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct FlowDecayFitSpec {
    /// F0 (mm).
    pub f0_mm: Param,
    /// F∞ (mm).
    pub f_inf_mm: Param,
    /// α (min^−b).
    pub alpha: Param,
    /// b (–).
    pub b: Param,
    /// Solver options.
    pub options: LsqOptions,
}

impl FlowDecay {
    /// Parameter names in [`FitReport`] order.
    pub const NAMES: [&'static str; 4] = ["f0_mm", "f_inf_mm", "alpha", "b"];

    fn eval(age_min: f64, p: &[f64]) -> f64 {
        let t = age_min.max(0.0);
        p[1] + (p[0] - p[1]) * (-p[2] * t.powf(p[3])).exp()
    }

    /// Spread (mm) at age `age_min` (min; negative ages count as 0).
    pub fn spread_mm(&self, age_min: f64) -> f64 {
        Self::eval(age_min, &[self.f0_mm, self.f_inf_mm, self.alpha, self.b])
    }

    /// Fit to spreads `spreads_mm` (mm) at ages `ages_min` (min). The report's
    /// data range is in minutes.
    pub fn fit(
        ages_min: &[f64],
        spreads_mm: &[f64],
        spec: &FlowDecayFitSpec,
    ) -> Result<(FlowDecay, FitReport), AgeingError> {
        check_data(ages_min, spreads_mm)?;
        let (vmin, _) = min_max(spreads_mm);
        let i0 = argmin(ages_min);
        let i1 = (0..ages_min.len())
            .max_by(|&i, &j| ages_min[i].total_cmp(&ages_min[j]))
            .unwrap_or(0);
        let val = |p: Param, guess: f64| match p {
            Param::Fixed(v) => v,
            Param::Free => guess,
        };
        let f0 = val(spec.f0_mm, spreads_mm[i0].max(1.0));
        let finf = val(spec.f_inf_mm, 0.5 * vmin.max(0.0));
        let b = val(spec.b, 1.5);
        // α through the last point, if it lies between F∞ and F0.
        let (t1, f1) = (ages_min[i1], spreads_mm[i1]);
        let ratio = (f1 - finf) / (f0 - finf);
        let alpha = if t1 > 0.0 && ratio > 0.0 && ratio < 1.0 {
            -ratio.ln() / t1.powf(b)
        } else {
            1e-4
        };
        let initial = [f0, finf, alpha, b];
        let bounds = [
            (1e-9, f64::INFINITY),
            (0.0, f64::INFINITY),
            (0.0, f64::INFINITY),
            (0.1, 5.0),
        ];
        let specs = [spec.f0_mm, spec.f_inf_mm, spec.alpha, spec.b];
        let rep = report(
            &Self::NAMES,
            &specs,
            &initial,
            &bounds,
            Self::eval,
            ages_min,
            spreads_mm,
            &spec.options,
        )?;
        let v = &rep.values;
        Ok((
            FlowDecay {
                f0_mm: v[0],
                f_inf_mm: v[1],
                alpha: v[2],
                b: v[3],
            },
            rep,
        ))
    }
}

/// F∞ (mm) that makes Eq. 8 with the given α (min^−b) and b pass through
/// F(0) = `f0_mm` and F(`end_age_min`) = `end_spread_mm`:
/// F∞ = (F1 − F0 e)/(1 − e), e = exp(−α t1^b).
pub fn eq8_implied_f_inf_mm(
    alpha: f64,
    b: f64,
    f0_mm: f64,
    end_age_min: f64,
    end_spread_mm: f64,
) -> f64 {
    let e = (-alpha * end_age_min.powf(b)).exp();
    (end_spread_mm - f0_mm * e) / (1.0 - e)
}

/// Δτy (Pa) that makes Eq. 9 with the given τ (min) and β pass through
/// τy(0) = `tau_y0_pa` and τy(`end_age_min`) = `end_yield_stress_pa`.
pub fn eq9_implied_delta_tau_y_pa(
    tau_min: f64,
    beta: f64,
    tau_y0_pa: f64,
    end_age_min: f64,
    end_yield_stress_pa: f64,
) -> f64 {
    let g = -(-(end_age_min / tau_min).powf(beta)).exp_m1();
    (end_yield_stress_pa - tau_y0_pa) / g
}

/// A data point against the value a law predicts there.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PointCheck {
    /// Age (min).
    pub age_min: f64,
    /// The paper's value (mm for spreads, Pa for yield stresses).
    pub paper: f64,
    /// The law's prediction, same unit.
    pub predicted: f64,
}

/// Eq. 8 with the paper's α, b forced through the paper's end points.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Eq8Consistency {
    /// The paper's α (min^−b).
    pub alpha: f64,
    /// The paper's b (–).
    pub b: f64,
    /// Measured spread at the first age (taken as F0), mm.
    pub f0_mm: f64,
    /// Last measured age (min).
    pub end_age_min: f64,
    /// Measured spread at the last age (mm).
    pub end_spread_mm: f64,
    /// The F∞ this requires (mm).
    pub implied_f_inf_mm: f64,
    /// Whether that F∞ is at least the cylinder's inner diameter (a spread
    /// cannot be smaller than the cylinder it is released from).
    pub f_inf_at_least_cylinder: bool,
    /// Interior measurements against the resulting curve (mm).
    pub checks: Vec<PointCheck>,
}

/// Eq. 9 with the paper's τ, β forced through Table 8's end points.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Eq9Consistency {
    /// The paper's τ (min).
    pub tau_min: f64,
    /// The paper's β (–).
    pub beta: f64,
    /// Table 8 yield stress at the first age (taken as τy0), Pa.
    pub tau_y0_pa: f64,
    /// Last Table 8 age (min).
    pub end_age_min: f64,
    /// Table 8 yield stress at the last age (Pa).
    pub end_yield_stress_pa: f64,
    /// The Δτy this requires (Pa).
    pub implied_delta_tau_y_pa: f64,
    /// Interior Table 8 points against the resulting curve (Pa).
    pub checks: Vec<PointCheck>,
}

/// Both consistency checks of one case.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PaperConsistency {
    /// Case name as in the paper.
    pub case: String,
    /// Eq. 8.
    pub eq8: Eq8Consistency,
    /// Eq. 9.
    pub eq9: Eq9Consistency,
}

/// Force the paper's published Eq. 8 (α, b) and Eq. 9 (τ, β) through the
/// paper's first and last data points of `case` (flow measurements for Eq. 8,
/// Table 8 for Eq. 9; the first point is taken as the t = 0 value) and compare
/// the interior points.
pub fn paper_consistency(paper: &PaperData, case: &str) -> Result<PaperConsistency, AgeingError> {
    let missing = |what: &str| AgeingError::Paper(format!("no {what} for case {case:?}"));
    let eq8 = paper
        .eq8_flow_decay_fit
        .iter()
        .find(|(k, _)| k.eq_ignore_ascii_case(case))
        .map(|(_, v)| *v)
        .ok_or_else(|| missing("Eq. 8 fit"))?;
    let eq9 = paper
        .eq9_kww_fit
        .iter()
        .find(|(k, _)| k.eq_ignore_ascii_case(case))
        .map(|(_, v)| *v)
        .ok_or_else(|| missing("Eq. 9 fit"))?;
    let mut flow: Vec<(f64, f64)> = paper
        .flow_measurements_for(case)
        .map(|m| (m.age_min, m.spread_mm))
        .collect();
    flow.sort_by(|a, b| a.0.total_cmp(&b.0));
    if flow.len() < 2 {
        return Err(missing("two flow measurements"));
    }
    let inv = paper
        .rheology_inverse_for(case)
        .ok_or_else(|| missing("Table 8 row"))?;
    let mut ty: Vec<(f64, f64)> = inv
        .age_min
        .iter()
        .copied()
        .zip(inv.yield_stress_pa.iter().copied())
        .collect();
    ty.sort_by(|a, b| a.0.total_cmp(&b.0));
    if ty.len() < 2 {
        return Err(missing("two Table 8 yield stresses"));
    }

    let (f0, fl) = (flow[0], flow[flow.len() - 1]);
    let f_inf = eq8_implied_f_inf_mm(eq8.alpha, eq8.b, f0.1, fl.0 - f0.0, fl.1);
    let curve8 = FlowDecay {
        f_inf_mm: f_inf,
        f0_mm: f0.1,
        alpha: eq8.alpha,
        b: eq8.b,
    };
    let checks8 = flow[1..flow.len() - 1]
        .iter()
        .map(|&(a, s)| PointCheck {
            age_min: a,
            paper: s,
            predicted: curve8.spread_mm(a - f0.0),
        })
        .collect();

    let (t0, tl) = (ty[0], ty[ty.len() - 1]);
    let delta = eq9_implied_delta_tau_y_pa(eq9.tau_min, eq9.beta, t0.1, tl.0 - t0.0, tl.1);
    let curve9 = Kww {
        tau_y0_pa: t0.1,
        delta_tau_y_pa: delta,
        tau_s: eq9.tau_min * 60.0,
        beta: eq9.beta,
    };
    let checks9 = ty[1..ty.len() - 1]
        .iter()
        .map(|&(a, v)| PointCheck {
            age_min: a,
            paper: v,
            predicted: curve9.yield_stress_pa((a - t0.0) * 60.0),
        })
        .collect();

    Ok(PaperConsistency {
        case: inv.case.clone(),
        eq8: Eq8Consistency {
            alpha: eq8.alpha,
            b: eq8.b,
            f0_mm: f0.1,
            end_age_min: fl.0,
            end_spread_mm: fl.1,
            implied_f_inf_mm: f_inf,
            f_inf_at_least_cylinder: f_inf >= paper.flow_model.cylinder_inner_diameter_mm,
            checks: checks8,
        },
        eq9: Eq9Consistency {
            tau_min: eq9.tau_min,
            beta: eq9.beta,
            tau_y0_pa: t0.1,
            end_age_min: tl.0,
            end_yield_stress_pa: tl.1,
            implied_delta_tau_y_pa: delta,
            checks: checks9,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::paper;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn paper_consistency_reproduces_the_documented_numbers() {
        let p = paper();
        let c1 = paper_consistency(p, "Case-1").unwrap();
        assert!(rel(c1.eq8.implied_f_inf_mm, -430.0) < 0.01, "{c1:?}");
        assert!(!c1.eq8.f_inf_at_least_cylinder);
        assert!(c1.eq8.checks.is_empty());
        assert_eq!(c1.eq9.checks.len(), 1);
        assert_eq!(c1.eq9.checks[0].age_min, 30.0);
        assert_eq!(c1.eq9.checks[0].paper, 6.0);
        assert!(rel(c1.eq9.checks[0].predicted, 14.6) < 0.01, "{c1:?}");

        let c2 = paper_consistency(p, "case-2").unwrap();
        assert!(rel(c2.eq8.implied_f_inf_mm, 63.0) < 0.01, "{c2:?}");
        assert!(!c2.eq8.f_inf_at_least_cylinder);
        // The 50-min point (180 mm) lies close to that curve.
        assert_eq!(c2.eq8.checks.len(), 1);
        assert!((c2.eq8.checks[0].predicted - 180.0).abs() < 5.0, "{c2:?}");
        assert!(rel(c2.eq9.checks[0].predicted, 85.0) < 0.01, "{c2:?}");
        assert!(c2.eq9.checks[0].paper == 30.0);

        assert!(matches!(
            paper_consistency(p, "Case-9"),
            Err(AgeingError::Paper(_))
        ));
    }

    #[test]
    fn implied_values_reproduce_their_end_points() {
        let f_inf = eq8_implied_f_inf_mm(3e-4, 1.6, 250.0, 45.0, 190.0);
        let c = FlowDecay {
            f_inf_mm: f_inf,
            f0_mm: 250.0,
            alpha: 3e-4,
            b: 1.6,
        };
        assert!((c.spread_mm(45.0) - 190.0).abs() < 1e-9);
        let d = eq9_implied_delta_tau_y_pa(50.0, 1.2, 2.0, 60.0, 40.0);
        let k = Kww {
            tau_y0_pa: 2.0,
            delta_tau_y_pa: d,
            tau_s: 3000.0,
            beta: 1.2,
        };
        assert!((k.yield_stress_pa(3600.0) - 40.0).abs() < 1e-9);
    }

    #[test]
    fn kww_fit_recovers_synthetic_law() {
        let truth = Kww {
            tau_y0_pa: 2.0,
            delta_tau_y_pa: 150.0,
            tau_s: 2400.0,
            beta: 1.7,
        };
        let ages: Vec<f64> = (0..=12).map(|i| i as f64 * 300.0).collect();
        let vals: Vec<f64> = ages.iter().map(|&a| truth.yield_stress_pa(a)).collect();
        let (law, rep) = Kww::fit(&ages, &vals, &KwwFitSpec::default()).unwrap();
        assert!(rep.converged, "{rep:?}");
        assert!(rel(law.tau_y0_pa, 2.0) < 1e-6, "{law:?}");
        assert!(rel(law.delta_tau_y_pa, 150.0) < 1e-6, "{law:?}");
        assert!(rel(law.tau_s, 2400.0) < 1e-6, "{law:?}");
        assert!(rel(law.beta, 1.7) < 1e-6, "{law:?}");
        assert_eq!(rep.dof, 9);
        assert!(rep.fixed.is_empty());
        assert!(rep.at_bound.is_empty());
        assert_eq!(rep.data_range, (0.0, 3600.0));
    }

    #[test]
    fn kww_with_fixed_parameters_reports_them_and_no_std_errors_at_zero_dof() {
        // Table 8, Case-1, τ fixed at the paper's 92.6 min: 3 points, 3 free
        // parameters, an exact interpolation.
        let inv = paper().rheology_inverse_for("Case-1").unwrap();
        let ages: Vec<f64> = inv.age_min.iter().map(|m| m * 60.0).collect();
        let spec = KwwFitSpec {
            tau_s: Param::Fixed(92.6 * 60.0),
            ..Default::default()
        };
        let (law, rep) = Kww::fit(&ages, &inv.yield_stress_pa, &spec).unwrap();
        assert_eq!(rep.fixed, vec!["tau_s"]);
        assert_eq!(rep.dof, 0);
        assert!(rep.std_errors.iter().all(Option::is_none));
        for (a, v) in ages.iter().zip(&inv.yield_stress_pa) {
            assert!((law.yield_stress_pa(*a) - v).abs() < 1e-6, "{law:?}");
        }
        // The interpolation needs a much larger β than the paper's 1.31.
        assert!(law.beta > 2.5, "{law:?}");
    }

    #[test]
    fn kww_with_paper_beta_runs_to_the_tau_bound() {
        // With β fixed at the paper's 1.31, Table 8 Case-1 rises faster than any
        // KWW curve can (it needs β ≥ log2(27.2/4.2) = 2.70): the best fit is
        // the power-law limit τ → ∞, here the upper bound.
        let inv = paper().rheology_inverse_for("Case-1").unwrap();
        let ages: Vec<f64> = inv.age_min.iter().map(|m| m * 60.0).collect();
        let spec = KwwFitSpec {
            beta: Param::Fixed(1.31),
            ..Default::default()
        };
        let (law, rep) = Kww::fit(&ages, &inv.yield_stress_pa, &spec).unwrap();
        // (τy0 also ends on its bound 0: the power law through the data wants
        // a negative intercept.)
        assert_eq!(rep.at_bound, vec!["tau_y0_pa", "tau_s"], "{rep:?}");
        assert!(rep.converged);
        assert!((law.tau_s - 100.0 * 3600.0).abs() < 1e-6);
        assert!(rep.r_squared < 0.95);
    }

    #[test]
    fn linear_buildup_fit_and_source() {
        let ages = [0.0, 600.0, 1200.0, 1800.0];
        let vals = [3.0, 9.0, 15.0, 21.0]; // 0.01 Pa/s from 3 Pa
        let (src, rep) = LinearBuildUpSource::fit(
            &ages,
            &vals,
            &LinearFitSpec::default(),
            ViscosityModel::Constant(0.2),
            0.05,
        )
        .unwrap();
        assert!((src.law.a_thix_pa_per_s - 0.01).abs() < 1e-10);
        assert!((src.law.tau_y0_pa - 3.0).abs() < 1e-8);
        assert!(rep.std_errors.iter().all(|s| s.unwrap() < 1e-6));
        let p = src.params_at(900.0);
        assert!((p.yield_stress_pa - 12.0).abs() < 1e-8);
        assert_eq!(p.plastic_viscosity_pa_s, 0.2);
        assert_eq!(p.critical_shear_rate_per_s, 0.05);
        assert_eq!(src.data_range_s(), Some((0.0, 1800.0)));
        assert!(src.extrapolation(900.0).is_none());
        let e = src.extrapolation(7200.0).unwrap();
        assert!(e.after && (e.outside_by - 5400.0).abs() < 1e-9);
        assert!((e.ratio_to_data_end - 4.0).abs() < 1e-12);
        // Negative intercept data: τy0 is held at its bound 0 and says so.
        let (law, rep) = LinearBuildUp::fit(
            &[0.0, 1800.0, 3600.0],
            &[1.8, 6.0, 29.0],
            &LinearFitSpec::default(),
        )
        .unwrap();
        assert_eq!(rep.at_bound, vec!["tau_y0_pa"]);
        assert_eq!(law.tau_y0_pa, 0.0);
        assert!(rep.std_error("tau_y0_pa").is_none());
        // With τy0 held at 0 the slope is the through-origin regression
        // Σty/Σt² and its standard error sqrt(s²/Σt²), s² = SSR/(n − 2).
        let stt = 1800.0f64.powi(2) + 3600.0f64.powi(2);
        let a = (1800.0 * 6.0 + 3600.0 * 29.0) / stt;
        assert!((law.a_thix_pa_per_s - a).abs() < 1e-9 * a);
        let ssr = 1.8f64.powi(2) + (6.0 - a * 1800.0).powi(2) + (29.0 - a * 3600.0).powi(2);
        let se = (ssr / 1.0 / stt).sqrt();
        let got = rep.std_error("a_thix_pa_per_s").unwrap();
        assert!((got - se).abs() < 1e-6 * se, "{got} {se}");
    }

    #[test]
    fn kww_source_24h_extrapolation_is_reported() {
        let inv = paper().rheology_inverse_for("Case-2").unwrap();
        let ages: Vec<f64> = inv.age_min.iter().map(|m| m * 60.0).collect();
        let spec = KwwFitSpec {
            tau_s: Param::Fixed(41.3 * 60.0),
            ..Default::default()
        };
        let (src, _) = KwwSource::fit(
            &ages,
            &inv.yield_stress_pa,
            &spec,
            ViscosityModel::from_table8(inv),
            inv.critical_shear_rate_per_s,
        )
        .unwrap();
        let e = src.extrapolation(24.0 * 3600.0).unwrap();
        assert!((e.ratio_to_data_end - 24.0).abs() < 1e-12);
        assert!((e.outside_by - 23.0 * 3600.0).abs() < 1e-9);
        let p = src.params_at(24.0 * 3600.0);
        // η is held at Table 8's last value, τy at the KWW plateau.
        assert_eq!(p.plastic_viscosity_pa_s, 2.0);
        assert!((p.yield_stress_pa - (src.law.tau_y0_pa + src.law.delta_tau_y_pa)).abs() < 1e-6);
        assert!(p.validate().is_ok());
        assert!(src.describe().contains("KWW"));
    }

    #[test]
    fn flow_decay_fit_with_fixed_b_and_f_inf() {
        let truth = FlowDecay {
            f_inf_mm: 80.0,
            f0_mm: 240.0,
            alpha: 4e-4,
            b: 1.8,
        };
        let ages = [0.0, 20.0, 40.0, 60.0];
        let vals: Vec<f64> = ages.iter().map(|&a| truth.spread_mm(a)).collect();
        let spec = FlowDecayFitSpec {
            f_inf_mm: Param::Fixed(80.0),
            b: Param::Fixed(1.8),
            ..Default::default()
        };
        let (law, rep) = FlowDecay::fit(&ages, &vals, &spec).unwrap();
        assert!(rel(law.alpha, 4e-4) < 1e-7, "{law:?}");
        assert!(rel(law.f0_mm, 240.0) < 1e-9);
        assert_eq!(rep.fixed, vec!["f_inf_mm", "b"]);
        assert_eq!(rep.dof, 2);
        assert!(rep.std_error("alpha").is_some());
        assert!(rep.std_error("b").is_none());
        assert_eq!(rep.value("b"), Some(1.8));
        assert!(rep.extrapolation(120.0).is_some());
        assert!(rep.extrapolation(30.0).is_none());
    }

    #[test]
    fn case2_flow_decay_fit_is_a_least_squares_minimum() {
        // The CLI's Eq. 8 set-up: F∞ = cylinder diameter, b = paper's b; F0, α free.
        let p = paper();
        let m: Vec<_> = p.flow_measurements_for("Case-2").collect();
        let ages: Vec<f64> = m.iter().map(|m| m.age_min).collect();
        let vals: Vec<f64> = m.iter().map(|m| m.spread_mm).collect();
        let spec = FlowDecayFitSpec {
            f_inf_mm: Param::Fixed(p.flow_model.cylinder_inner_diameter_mm),
            b: Param::Fixed(p.eq8_flow_decay_fit["Case-2"].b),
            ..Default::default()
        };
        let (law, rep) = FlowDecay::fit(&ages, &vals, &spec).unwrap();
        assert!(rep.converged && rep.dof == 1);
        let ssr = |l: &FlowDecay| -> f64 {
            ages.iter()
                .zip(&vals)
                .map(|(&a, &v)| (l.spread_mm(a) - v).powi(2))
                .sum()
        };
        assert!((ssr(&law) - rep.ssr).abs() < 1e-9);
        for (df0, da) in [(1e-3, 0.0), (-1e-3, 0.0), (0.0, 1e-4), (0.0, -1e-4)] {
            let q = FlowDecay {
                f0_mm: law.f0_mm * (1.0 + df0),
                alpha: law.alpha * (1.0 + da),
                ..law
            };
            assert!(ssr(&q) > rep.ssr, "{df0} {da}: {} vs {}", ssr(&q), rep.ssr);
        }
        assert!(rep.std_error("alpha").unwrap() > 0.0);
    }

    #[test]
    fn bad_inputs_are_errors() {
        assert!(matches!(
            Kww::fit(&[0.0, 1.0], &[1.0], &KwwFitSpec::default()),
            Err(AgeingError::Data(_))
        ));
        assert!(matches!(
            FlowDecay::fit(&[], &[], &FlowDecayFitSpec::default()),
            Err(AgeingError::Data(_))
        ));
        assert!(KwwSource::new(
            Kww {
                tau_y0_pa: 1.0,
                delta_tau_y_pa: 1.0,
                tau_s: 1.0,
                beta: 1.0
            },
            ViscosityModel::Constant(-1.0),
            0.05,
            None
        )
        .is_err());
        assert!(ViscosityModel::Table {
            ages_s: vec![0.0, 0.0],
            plastic_viscosity_pa_s: vec![1.0, 1.0]
        }
        .validate()
        .is_err());
    }
}
