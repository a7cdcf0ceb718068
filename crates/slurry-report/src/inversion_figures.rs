//! Figures 13 (τy vs age) and 14 (η vs age) of a direct MPS inversion, against Table 8.

use anyhow::Result;
use slurry::paper::paper;
use slurry::study::InversionEntry;
use slurry_plot::plot::{Figure, LineChart, Series, SeriesStyle};
use std::path::Path;

/// (age, value) points and half-range error bars of one case's successful inversions.
fn case_points(
    entries: &[InversionEntry],
    case: &str,
    value: impl Fn(&slurry::inverse::InverseResult) -> (f64, Option<(f64, f64)>),
) -> (Vec<(f64, f64)>, Vec<f64>) {
    entries
        .iter()
        .filter(|e| e.target.case == case)
        .filter_map(|e| {
            e.outcome
                .as_ref()
                .ok()
                .map(|r| (e.target.age_min, value(r)))
        })
        .map(|(age, (v, range))| ((age, v), range.map_or(0.0, |(a, b)| 0.5 * (b - a))))
        .unzip()
}

/// Figures 13 (τy vs age) and 14 (η vs age), ours against Table 8, into `dir/figures/`.
/// Returns the two stems relative to `dir`.
pub fn figures(dir: &Path, entries: &[InversionEntry]) -> Result<[String; 2]> {
    let mut cases: Vec<&str> = Vec::new();
    for e in entries {
        if !cases.contains(&e.target.case.as_str()) {
            cases.push(&e.target.case);
        }
    }
    let mut f13 = LineChart::new("Fig. 13: yield stress vs age (inverse analysis)")
        .axes("age (min)", "yield stress τy (Pa)")
        .log_y(true);
    let mut f14 = LineChart::new("Fig. 14: plastic viscosity vs age (inverse analysis)")
        .axes("age (min)", "plastic viscosity η (Pa·s)")
        .log_y(true);
    for case in cases {
        let (tau, tau_err) = case_points(entries, case, |r| {
            (r.yield_stress_pa, r.yield_stress_range_pa)
        });
        let (eta, eta_err) = case_points(entries, case, |r| {
            (r.plastic_viscosity_pa_s, r.viscosity_range_pa_s)
        });
        if !tau.is_empty() {
            let label = format!("{case} MPS inverse");
            f13 = f13.series(Series::new(&label, tau, SeriesStyle::LineMarkers).y_err(tau_err));
            f14 = f14.series(Series::new(&label, eta, SeriesStyle::LineMarkers).y_err(eta_err));
        }
        if let Some(inv) = paper().rheology_inverse_for(case) {
            let ages = inv.age_min.iter().copied();
            let pt = ages.clone().zip(inv.yield_stress_pa.iter().copied());
            let pe = ages.zip(inv.plastic_viscosity_pa_s.iter().copied());
            f13 = f13.series(Series::markers(
                format!("{case} paper Table 8"),
                pt.collect(),
            ));
            f14 = f14.series(Series::markers(
                format!("{case} paper Table 8"),
                pe.collect(),
            ));
        }
    }
    let s13 = "figures/fig13_yield_stress_vs_age".to_string();
    let s14 = "figures/fig14_plastic_viscosity_vs_age".to_string();
    f13.render(dir.join(&s13))?;
    f14.render(dir.join(&s14))?;
    Ok([s13, s14])
}
