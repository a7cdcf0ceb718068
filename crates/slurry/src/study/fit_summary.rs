//! The `fit` study: the paper's fit recipe ([`super::fits`]) for each case, and its
//! `summary.json` (per case: the data, every fit with its statistics and its value at
//! 24 h, the paper-consistency lines and the working times).

use super::fits::{fit_case, CaseFits, FitOptions, FitsError, BLEEDING_AGE_MIN};
use crate::ageing::{FitReport, PointCheck, YieldStressLaw};
use crate::paper::PaperData;
use crate::working_time::{NoWorkingTime, WorkingTime};
use serde::{Serialize, Serializer};
use std::collections::BTreeMap;

/// The result of [`run`].
#[derive(Clone, Debug)]
pub struct FitResult {
    /// The options.
    pub options: FitOptions,
    /// One recipe outcome per case, in the order asked for.
    pub cases: Vec<CaseFits>,
}

/// Fit `names` (cases of `p`) with the paper's recipe.
pub fn run(p: &PaperData, names: &[String], options: &FitOptions) -> Result<FitResult, FitsError> {
    options.validate()?;
    let cases = names
        .iter()
        .map(|n| fit_case(p, n, options))
        .collect::<Result<_, _>>()?;
    Ok(FitResult {
        options: *options,
        cases,
    })
}

/// The case names of `case` (a paper case, ASCII case ignored, or `all`).
pub fn case_names(p: &PaperData, case: &str) -> Result<Vec<String>, FitsError> {
    if case.eq_ignore_ascii_case("all") {
        return Ok(p.case_names().iter().map(|s| s.to_string()).collect());
    }
    match p
        .case_names()
        .into_iter()
        .find(|c| c.eq_ignore_ascii_case(case))
    {
        Some(c) => Ok(vec![c.to_string()]),
        None => Err(FitsError::Options(format!(
            "unknown case {case:?}: the paper's cases are {} (or all)",
            p.case_names().join(", ")
        ))),
    }
}

/// (report name, output key, factor to output units) of a law's parameters.
type Keys = [(&'static str, &'static str, f64)];

const KEYS8: [(&str, &str, f64); 4] = [
    ("f0_mm", "f0_mm", 1.0),
    ("f_inf_mm", "f_inf_mm", 1.0),
    ("alpha", "alpha", 1.0),
    ("b", "b", 1.0),
];
const KEYS9: [(&str, &str, f64); 4] = [
    ("tau_y0_pa", "tau_y0_pa", 1.0),
    ("delta_tau_y_pa", "delta_tau_y_pa", 1.0),
    ("tau_s", "tau_min", 1.0 / 60.0),
    ("beta", "beta", 1.0),
];
const KEYSL: [(&str, &str, f64); 2] = [
    ("tau_y0_pa", "tau_y0_pa", 1.0),
    ("a_thix_pa_per_s", "a_thix_pa_per_min", 60.0),
];

/// Output-key names of the report names in `list`.
pub fn renamed(list: &[&'static str], keys: &Keys) -> Vec<&'static str> {
    list.iter()
        .map(|n| keys.iter().find(|k| k.0 == *n).map_or(*n, |k| k.1))
        .collect()
}

#[derive(Serialize)]
enum Ssr {
    #[serde(rename = "ssr_mm2")]
    Mm2(f64),
    #[serde(rename = "ssr_pa2")]
    Pa2(f64),
}

/// Common statistics of a fit.
#[derive(Serialize)]
struct Stats {
    r_squared: f64,
    #[serde(flatten)]
    ssr: Ssr,
    n_points: usize,
    dof: usize,
    fixed: Vec<&'static str>,
    at_bound: Vec<&'static str>,
    std_errors: BTreeMap<&'static str, Option<f64>>,
    std_errors_note: &'static str,
    converged: bool,
    iterations: usize,
}

impl Stats {
    fn new(r: &FitReport, keys: &Keys, ssr: fn(f64) -> Ssr) -> Self {
        Self {
            r_squared: r.r_squared,
            ssr: ssr(r.ssr),
            n_points: r.n_points,
            dof: r.dof,
            fixed: renamed(&r.fixed, keys),
            at_bound: renamed(&r.at_bound, keys),
            std_errors: keys
                .iter()
                .map(|&(name, key, f)| (key, r.std_error(name).map(|s| s * f)))
                .collect(),
            std_errors_note: if r.dof == 0 {
                "unavailable: no degrees of freedom (points <= free parameters)"
            } else if r.std_errors.iter().all(Option::is_none) {
                "unavailable: the free parameters are not determined by the data"
            } else {
                "one sigma, s^2 (J^T J)^-1 with s^2 = SSR/dof"
            },
            converged: r.converged,
            iterations: r.iterations,
        }
    }
}

#[derive(Serialize)]
enum AtValue {
    #[serde(rename = "spread_mm")]
    SpreadMm(f64),
    #[serde(rename = "yield_stress_pa")]
    YieldStressPa(f64),
}

/// A fit's value at the bleeding age and how far outside the data that is.
#[derive(Serialize)]
struct At24h {
    age_min: f64,
    #[serde(flatten)]
    value: AtValue,
    extrapolated: bool,
    beyond_data_min: Option<f64>,
    ratio_to_data_end: Option<f64>,
}

impl At24h {
    /// `min_per_unit` converts the report's age unit to minutes (1/60 for s).
    fn new(value: AtValue, r: &FitReport, min_per_unit: f64) -> Self {
        let e = r.extrapolation(BLEEDING_AGE_MIN / min_per_unit);
        Self {
            age_min: BLEEDING_AGE_MIN,
            value,
            extrapolated: e.is_some(),
            beyond_data_min: e.map(|e| e.outside_by * min_per_unit),
            ratio_to_data_end: e.map(|e| e.ratio_to_data_end),
        }
    }
}

#[derive(Serialize)]
struct Eq8Json {
    f0_mm: f64,
    f_inf_mm: f64,
    alpha: f64,
    alpha_unit: &'static str,
    b: f64,
    #[serde(flatten)]
    stats: Stats,
    data_range_min: (f64, f64),
    at_24h: At24h,
}

#[derive(Serialize)]
struct KwwJson {
    tau_y0_pa: f64,
    delta_tau_y_pa: f64,
    tau_min: f64,
    beta: f64,
    #[serde(flatten)]
    stats: Stats,
    at_24h: At24h,
    #[serde(skip_serializing_if = "Option::is_none")]
    plastic_viscosity: Option<&'static str>,
}

impl KwwJson {
    fn new(law: &crate::ageing::Kww, rep: &FitReport, viscosity: Option<&'static str>) -> Self {
        Self {
            tau_y0_pa: law.tau_y0_pa,
            delta_tau_y_pa: law.delta_tau_y_pa,
            tau_min: law.tau_s / 60.0,
            beta: law.beta,
            stats: Stats::new(rep, &KEYS9, Ssr::Pa2),
            at_24h: At24h::new(
                AtValue::YieldStressPa(law.yield_stress_pa(BLEEDING_AGE_MIN * 60.0)),
                rep,
                1.0 / 60.0,
            ),
            plastic_viscosity: viscosity,
        }
    }
}

#[derive(Serialize)]
struct LinearJson {
    tau_y0_pa: f64,
    a_thix_pa_per_min: f64,
    #[serde(flatten)]
    stats: Stats,
    at_24h: At24h,
}

#[derive(Serialize)]
struct DataJson<'a> {
    flow_age_min: &'a [f64],
    flow_spread_mm: &'a [f64],
    table8_age_min: &'a [f64],
    table8_yield_stress_pa: &'a [f64],
}

#[derive(Serialize)]
struct Check8 {
    age_min: f64,
    measured_mm: f64,
    predicted_mm: f64,
}

#[derive(Serialize)]
struct Check9 {
    age_min: f64,
    table8_pa: f64,
    predicted_pa: f64,
}

#[derive(Serialize)]
struct Consistency8 {
    alpha: f64,
    b: f64,
    f0_mm: f64,
    end_age_min: f64,
    end_spread_mm: f64,
    implied_f_inf_mm: f64,
    f_inf_at_least_cylinder: bool,
    checks: Vec<Check8>,
}

#[derive(Serialize)]
struct Consistency9 {
    tau_min: f64,
    beta: f64,
    tau_y0_pa: f64,
    end_age_min: f64,
    end_yield_stress_pa: f64,
    implied_delta_tau_y_pa: f64,
    checks: Vec<Check9>,
}

#[derive(Serialize)]
struct ConsistencyJson {
    eq8: Consistency8,
    eq9: Consistency9,
}

#[derive(Serialize)]
struct WtJson {
    age_min: Option<f64>,
    reason: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    extrapolated: Option<bool>,
}

impl WtJson {
    fn new(r: &Result<WorkingTime, NoWorkingTime>, extrapolated: Option<bool>) -> Self {
        match r {
            Ok(w) => Self {
                age_min: Some(w.age_min),
                reason: None,
                extrapolated,
            },
            Err(e) => Self {
                age_min: None,
                reason: Some(format!("{e}")),
                extrapolated,
            },
        }
    }
}

#[derive(Serialize)]
struct WtDetails {
    eq8_fit: WtJson,
    measured_piecewise_linear: WtJson,
    paper_eq8_through_end_points: WtJson,
}

#[derive(Serialize)]
struct CaseJson<'a> {
    data: DataJson<'a>,
    eq8: Eq8Json,
    eq9: KwwJson,
    eq9_beta_fixed: KwwJson,
    linear_buildup: LinearJson,
    paper_consistency: ConsistencyJson,
    working_time_min: Option<f64>,
    working_time: WtDetails,
}

fn checks8(c: &[PointCheck]) -> Vec<Check8> {
    c.iter()
        .map(|c| Check8 {
            age_min: c.age_min,
            measured_mm: c.paper,
            predicted_mm: c.predicted,
        })
        .collect()
}

fn checks9(c: &[PointCheck]) -> Vec<Check9> {
    c.iter()
        .map(|c| Check9 {
            age_min: c.age_min,
            table8_pa: c.paper,
            predicted_pa: c.predicted,
        })
        .collect()
}

/// Whether the fitted-Eq. 8 working time lies beyond the data.
pub fn eq8_working_time_extrapolated(f: &CaseFits) -> bool {
    let fit_min = f.working_time.eq8_fit.as_ref().ok().map(|w| w.age_min);
    fit_min
        .and_then(|t| f.eq8.report.extrapolation(t))
        .is_some()
}

fn consistency_json(f: &CaseFits) -> ConsistencyJson {
    let (c8, c9) = (&f.consistency.eq8, &f.consistency.eq9);
    ConsistencyJson {
        eq8: Consistency8 {
            alpha: c8.alpha,
            b: c8.b,
            f0_mm: c8.f0_mm,
            end_age_min: c8.end_age_min,
            end_spread_mm: c8.end_spread_mm,
            implied_f_inf_mm: c8.implied_f_inf_mm,
            f_inf_at_least_cylinder: c8.f_inf_at_least_cylinder,
            checks: checks8(&c8.checks),
        },
        eq9: Consistency9 {
            tau_min: c9.tau_min,
            beta: c9.beta,
            tau_y0_pa: c9.tau_y0_pa,
            end_age_min: c9.end_age_min,
            end_yield_stress_pa: c9.end_yield_stress_pa,
            implied_delta_tau_y_pa: c9.implied_delta_tau_y_pa,
            checks: checks9(&c9.checks),
        },
    }
}

fn case_json(f: &CaseFits) -> CaseJson<'_> {
    let (l8, r8) = (&f.eq8.law, &f.eq8.report);
    let (ll, rl) = (&f.linear.law, &f.linear.report);
    let wt = &f.working_time;
    CaseJson {
        data: DataJson {
            flow_age_min: &f.flow_age_min,
            flow_spread_mm: &f.flow_spread_mm,
            table8_age_min: &f.table8_age_min,
            table8_yield_stress_pa: &f.table8_yield_stress_pa,
        },
        eq8: Eq8Json {
            f0_mm: l8.f0_mm,
            f_inf_mm: l8.f_inf_mm,
            alpha: l8.alpha,
            alpha_unit: "1/min^b",
            b: l8.b,
            stats: Stats::new(r8, &KEYS8, Ssr::Mm2),
            data_range_min: r8.data_range,
            at_24h: At24h::new(AtValue::SpreadMm(l8.spread_mm(BLEEDING_AGE_MIN)), r8, 1.0),
        },
        eq9: KwwJson::new(
            &f.eq9.law.law,
            &f.eq9.report,
            Some("Table 8, interpolated linearly, held at the end values"),
        ),
        eq9_beta_fixed: KwwJson::new(&f.eq9_beta_fixed.law, &f.eq9_beta_fixed.report, None),
        linear_buildup: LinearJson {
            tau_y0_pa: ll.tau_y0_pa,
            a_thix_pa_per_min: ll.a_thix_pa_per_s * 60.0,
            stats: Stats::new(rl, &KEYSL, Ssr::Pa2),
            at_24h: At24h::new(
                AtValue::YieldStressPa(ll.yield_stress_pa(BLEEDING_AGE_MIN * 60.0)),
                rl,
                1.0 / 60.0,
            ),
        },
        paper_consistency: consistency_json(f),
        working_time_min: wt.eq8_fit.as_ref().ok().map(|w| w.age_min),
        working_time: WtDetails {
            eq8_fit: WtJson::new(&wt.eq8_fit, Some(eq8_working_time_extrapolated(f))),
            measured_piecewise_linear: WtJson::new(&wt.measured, None),
            paper_eq8_through_end_points: WtJson::new(&wt.paper_eq8, None),
        },
    }
}

#[derive(Serialize)]
struct FitJson<'a> {
    threshold_mm: f64,
    horizon_min: f64,
    extrapolation_age_min: f64,
    cases: BTreeMap<&'a str, CaseJson<'a>>,
}

impl Serialize for FitResult {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        FitJson {
            threshold_mm: self.options.threshold_mm,
            horizon_min: self.options.horizon_min,
            extrapolation_age_min: BLEEDING_AGE_MIN,
            cases: self
                .cases
                .iter()
                .map(|c| (c.case.as_str(), case_json(c)))
                .collect(),
        }
        .serialize(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paper::paper;

    #[test]
    fn the_summary_has_every_fit_with_its_statistics() {
        let names = case_names(paper(), "all").unwrap();
        let r = run(paper(), &names, &FitOptions::default()).unwrap();
        let v = serde_json::to_value(&r).unwrap();
        assert_eq!(v["threshold_mm"], 180.0);
        assert_eq!(v["extrapolation_age_min"], 1440.0);
        let c2 = &v["cases"]["Case-2"];
        assert_eq!(c2["eq8"]["alpha_unit"], "1/min^b");
        assert!(c2["eq8"]["ssr_mm2"].is_number() && c2["eq9"]["ssr_pa2"].is_number());
        assert_eq!(c2["eq9"]["fixed"], serde_json::json!(["tau_min"]));
        assert!(c2["eq9_beta_fixed"].get("plastic_viscosity").is_none());
        assert_eq!(c2["eq9"]["at_24h"]["age_min"], 1440.0);
        assert_eq!(
            c2["working_time"]["measured_piecewise_linear"]["reason"],
            serde_json::Value::Null
        );
        assert!(c2["working_time"]["measured_piecewise_linear"]
            .get("extrapolated")
            .is_none());
        assert!(c2["working_time"]["eq8_fit"]["extrapolated"].is_boolean());
        assert_eq!(
            c2["data"]["table8_yield_stress_pa"],
            serde_json::json!([2.0, 30.0, 170.0])
        );
        assert_eq!(case_names(paper(), "CASE-1").unwrap(), ["Case-1"]);
        assert!(case_names(paper(), "Case-3").is_err());
    }
}
