//! Stages 4–5 of `reproduce`: the paper's fit recipe per case ([`crate::study::fits`]),
//! the same laws on our inverted yield stresses, and the working time at the site
//! temperature.

use crate::ageing::{FitReport, Kww, LinearBuildUp};
use crate::paper::PaperData;
use crate::study::fits::{fit_case, fit_eq9, fit_linear, CaseFits, FitOptions, FitsError, Fitted};
use crate::study::InversionEntry;
use crate::temperature::{working_time_at_min, EquivalentAge};
use serde::{Serialize, Serializer};

/// Linear build-up (and Eq. 9 with at least 3 ages) fitted to our inverted τy.
#[derive(Clone, Debug, PartialEq)]
pub struct InvertedFits {
    /// Linear build-up.
    pub linear: Fitted<LinearBuildUp>,
    /// Eq. 9 with τ at the paper's value, if 3 or more ages inverted and the fit converged.
    pub eq9: Option<Fitted<Kww>>,
}

/// One case's fits in the study.
#[derive(Clone, Debug, PartialEq)]
pub struct ReproduceFits {
    /// The paper's recipe on its data.
    pub recipe: CaseFits,
    /// The laws on our inverted τy (`None` with fewer than 2 inverted ages).
    pub inverted: Option<InvertedFits>,
    /// Working time on the fitted Eq. 8 at the site temperature (min), if any.
    pub at_site_temperature_min: Option<f64>,
    /// Site temperature (°C).
    pub site_temperature_c: f64,
}

/// (age s, τy Pa) of the successful inversions of `case`.
pub fn inverted_points(entries: &[InversionEntry], case: &str) -> Vec<(f64, f64)> {
    entries
        .iter()
        .filter(|e| e.target.case == case)
        .filter_map(|e| {
            e.outcome
                .as_ref()
                .ok()
                .map(|r| (e.target.age_min * 60.0, r.yield_stress_pa))
        })
        .collect()
}

fn inverted_fits(
    ours: &[(f64, f64)],
    recipe: &CaseFits,
) -> Result<Option<InvertedFits>, FitsError> {
    if ours.len() < 2 {
        return Ok(None);
    }
    let (xa, ya): (Vec<f64>, Vec<f64>) = ours.iter().copied().unzip();
    let linear = fit_linear(&xa, &ya)?;
    let eq9 = if ours.len() >= 3 {
        fit_eq9(&xa, &ya, &recipe.eq9_paper).ok()
    } else {
        None
    };
    Ok(Some(InvertedFits { linear, eq9 }))
}

/// The fits of `case`: the recipe with the default options, the laws on our inverted τy
/// (`entries`), and the working time on `site_clock`.
pub fn reproduce_fits(
    p: &PaperData,
    case: &str,
    entries: &[InversionEntry],
    site_clock: &EquivalentAge,
    site_temperature_c: f64,
) -> Result<ReproduceFits, FitsError> {
    let recipe = fit_case(p, case, &FitOptions::default())?;
    let inverted = inverted_fits(&inverted_points(entries, case), &recipe)?;
    // At the site temperature the rheology ages on equivalent age: the working time is
    // the real age at which the equivalent age reaches the 20 °C working time.
    let at_site_temperature_min = recipe
        .working_time
        .eq8_fit
        .as_ref()
        .ok()
        .map(|w| working_time_at_min(w.age_min, site_clock));
    Ok(ReproduceFits {
        recipe,
        inverted,
        at_site_temperature_min,
        site_temperature_c,
    })
}

#[derive(Serialize)]
struct Eq8J<'a> {
    f0_mm: f64,
    alpha: f64,
    b: f64,
    f_inf_mm: f64,
    r_squared: f64,
    dof: usize,
    fixed: &'a [&'static str],
}

#[derive(Serialize)]
struct KwwJ {
    tau_y0_pa: f64,
    delta_tau_y_pa: f64,
    tau_min: f64,
    beta: f64,
    r_squared: f64,
}

impl KwwJ {
    fn new(k: &Kww, r: &FitReport) -> Self {
        Self {
            tau_y0_pa: k.tau_y0_pa,
            delta_tau_y_pa: k.delta_tau_y_pa,
            tau_min: k.tau_s / 60.0,
            beta: k.beta,
            r_squared: r.r_squared,
        }
    }
}

#[derive(Serialize)]
struct LinJ {
    tau_y0_pa: f64,
    a_thix_pa_per_min: f64,
    r_squared: f64,
}

impl LinJ {
    fn new(l: &LinearBuildUp, r: &FitReport) -> Self {
        Self {
            tau_y0_pa: l.tau_y0_pa,
            a_thix_pa_per_min: l.a_thix_pa_per_s * 60.0,
            r_squared: r.r_squared,
        }
    }
}

#[derive(Serialize)]
struct InvJ {
    linear_buildup: LinJ,
    eq9: Option<KwwJ>,
}

#[derive(Serialize)]
struct Check9J {
    age_min: f64,
    predicted_pa: f64,
    table8_pa: f64,
}

#[derive(Serialize)]
struct ConsJ {
    eq8_implied_f_inf_mm: f64,
    eq8_f_inf_at_least_cylinder: bool,
    eq9_implied_delta_tau_y_pa: f64,
    eq9_checks: Vec<Check9J>,
}

#[derive(Serialize)]
struct FitsJ<'a> {
    eq8: Eq8J<'a>,
    eq9_table8: KwwJ,
    linear_buildup_table8: LinJ,
    inverted: Option<InvJ>,
    paper_consistency: ConsJ,
}

impl Serialize for ReproduceFits {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let f = &self.recipe;
        let (l8, r8) = (&f.eq8.law, &f.eq8.report);
        let pc = &f.consistency;
        FitsJ {
            eq8: Eq8J {
                f0_mm: l8.f0_mm,
                alpha: l8.alpha,
                b: l8.b,
                f_inf_mm: l8.f_inf_mm,
                r_squared: r8.r_squared,
                dof: r8.dof,
                fixed: &r8.fixed,
            },
            eq9_table8: KwwJ::new(&f.eq9.law.law, &f.eq9.report),
            linear_buildup_table8: LinJ::new(&f.linear.law, &f.linear.report),
            inverted: self.inverted.as_ref().map(|i| InvJ {
                linear_buildup: LinJ::new(&i.linear.law, &i.linear.report),
                eq9: i.eq9.as_ref().map(|k| KwwJ::new(&k.law, &k.report)),
            }),
            paper_consistency: ConsJ {
                eq8_implied_f_inf_mm: pc.eq8.implied_f_inf_mm,
                eq8_f_inf_at_least_cylinder: pc.eq8.f_inf_at_least_cylinder,
                eq9_implied_delta_tau_y_pa: pc.eq9.implied_delta_tau_y_pa,
                eq9_checks: pc
                    .eq9
                    .checks
                    .iter()
                    .map(|x| Check9J {
                        age_min: x.age_min,
                        predicted_pa: x.predicted,
                        table8_pa: x.paper,
                    })
                    .collect(),
            },
        }
        .serialize(s)
    }
}

/// The working-time detail of one case (`working_time` in the summary).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WorkingTimeDetail {
    /// On the fitted Eq. 8 at 20 °C (min).
    pub eq8_fit_min: Option<f64>,
    /// At the site temperature (min).
    pub at_site_temperature_min: Option<f64>,
    /// Site temperature (°C).
    pub site_temperature_c: f64,
    /// Why there is none on the fitted Eq. 8.
    pub eq8_fit_reason: Option<String>,
    /// On the measured points (min).
    pub measured_piecewise_linear_min: Option<f64>,
    /// Why there is none on the measured points.
    pub measured_reason: Option<String>,
}

impl ReproduceFits {
    /// The working-time detail.
    pub fn working_time_detail(&self) -> WorkingTimeDetail {
        let wt = &self.recipe.working_time;
        WorkingTimeDetail {
            eq8_fit_min: wt.eq8_fit.as_ref().ok().map(|w| w.age_min),
            at_site_temperature_min: self.at_site_temperature_min,
            site_temperature_c: self.site_temperature_c,
            eq8_fit_reason: wt.eq8_fit.as_ref().err().map(|e| e.to_string()),
            measured_piecewise_linear_min: wt.measured.as_ref().ok().map(|w| w.age_min),
            measured_reason: wt.measured.as_ref().err().map(|e| e.to_string()),
        }
    }
}
