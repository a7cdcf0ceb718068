//! `slurry-mps fit`: the paper's ageing laws fitted to the paper's own data.
//!
//! Per case: Eq. 8 (flow decay) fitted to the measured spreads, Eq. 9 (KWW) and
//! linear build-up fitted to Table 8's yield stresses, the consistency check of
//! the paper's published Eq. 8/9 parameters, and the working time. What is
//! fixed in each fit, and why, is in docs/ageing-fits.md.

use crate::common::write_summary;
use anyhow::{bail, Result};
use clap::Args;
use serde_json::{json, Map, Value};
use slurry::ageing::{
    paper_consistency, FitReport, FlowDecay, FlowDecayFitSpec, Kww, KwwFitSpec, KwwSource,
    LinearBuildUp, LinearFitSpec, Param, ViscosityModel, YieldStressLaw,
};
use slurry::paper::{paper, PaperData};
use slurry::working_time::{working_time, SpreadCurve, WorkingTimeOptions};
use std::path::PathBuf;

/// Age (min) at which fitted laws are evaluated to show their extrapolation:
/// the 24 h of the bleeding test.
const BLEEDING_AGE_MIN: f64 = 24.0 * 60.0;

/// Arguments of `fit`.
#[derive(Args)]
pub struct FitArgs {
    /// Paper case to fit: Case-1, Case-2 or all (ASCII case ignored).
    #[arg(long, value_name = "NAME", default_value = "all")]
    case: String,
    /// Workability threshold on the flow spread, in mm (paper: 180).
    #[arg(long, value_name = "MM", default_value_t = slurry::working_time::DEFAULT_THRESHOLD_MM)]
    threshold_mm: f64,
    /// Search horizon of the working time on the fitted Eq. 8, in minutes
    /// (the measured curve is searched only within its data).
    #[arg(long, value_name = "MIN", default_value_t = 1440.0)]
    horizon_min: f64,
    /// Output directory for summary.json (created if missing).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Print the summary as JSON instead of the table.
    #[arg(long)]
    json: bool,
}

/// Entry point.
pub fn run(a: FitArgs) -> Result<()> {
    if !(a.threshold_mm > 0.0 && a.threshold_mm.is_finite()) {
        bail!("--threshold-mm must be > 0 mm, got {}", a.threshold_mm);
    }
    if !(a.horizon_min > 0.0 && a.horizon_min.is_finite()) {
        bail!("--horizon-min must be > 0 min, got {}", a.horizon_min);
    }
    let p = paper();
    let names: Vec<String> = if a.case.eq_ignore_ascii_case("all") {
        p.case_names().iter().map(|s| s.to_string()).collect()
    } else {
        match p
            .case_names()
            .into_iter()
            .find(|c| c.eq_ignore_ascii_case(&a.case))
        {
            Some(c) => vec![c.to_string()],
            None => bail!(
                "unknown case {:?}: the paper's cases are {} (or all)",
                a.case,
                p.case_names().join(", ")
            ),
        }
    };
    let mut cases = Map::new();
    let mut texts = Vec::new();
    for name in &names {
        let (v, text) = fit_case(p, name, a.threshold_mm, a.horizon_min)?;
        cases.insert(name.clone(), v);
        texts.push(text);
    }
    let summary = json!({
        "threshold_mm": a.threshold_mm,
        "horizon_min": a.horizon_min,
        "extrapolation_age_min": BLEEDING_AGE_MIN,
        "cases": cases,
    });
    if let Some(o) = &a.out {
        std::fs::create_dir_all(o)?;
    }
    write_summary(a.out.as_deref(), &summary)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        print!("{}", texts.join("\n"));
    }
    Ok(())
}

/// Standard errors of the parameters as `{name: value|null}` with the names
/// (and scales) of `keys`: (report name, output key, factor to output units).
fn std_errors_json(r: &FitReport, keys: &[(&str, &str, f64)]) -> Value {
    let mut m = Map::new();
    for &(name, key, factor) in keys {
        m.insert(key.into(), json!(r.std_error(name).map(|s| s * factor)));
    }
    Value::Object(m)
}

/// Output-key names of the report names in `list`.
fn renamed(list: &[&str], keys: &[(&str, &str, f64)]) -> Vec<String> {
    list.iter()
        .map(|n| {
            keys.iter()
                .find(|k| k.0 == *n)
                .map_or(n.to_string(), |k| k.1.to_string())
        })
        .collect()
}

/// Common statistics of a fit.
fn stats_json(r: &FitReport, keys: &[(&str, &str, f64)], ssr_key: &str) -> Map<String, Value> {
    let mut m = Map::new();
    m.insert("r_squared".into(), json!(r.r_squared));
    m.insert(ssr_key.into(), json!(r.ssr));
    m.insert("n_points".into(), json!(r.n_points));
    m.insert("dof".into(), json!(r.dof));
    m.insert("fixed".into(), json!(renamed(&r.fixed, keys)));
    m.insert("at_bound".into(), json!(renamed(&r.at_bound, keys)));
    m.insert("std_errors".into(), std_errors_json(r, keys));
    m.insert(
        "std_errors_note".into(),
        json!(if r.dof == 0 {
            "unavailable: no degrees of freedom (points <= free parameters)"
        } else if r.std_errors.iter().all(Option::is_none) {
            "unavailable: the free parameters are not determined by the data"
        } else {
            "one sigma, s^2 (J^T J)^-1 with s^2 = SSR/dof"
        }),
    );
    m.insert("converged".into(), json!(r.converged));
    m.insert("iterations".into(), json!(r.iterations));
    m
}

/// A fit's value at the bleeding age and how far outside the data that is;
/// `min_per_unit` converts the report's age unit to minutes (1/60 for s).
fn extrapolation_json(value_key: &str, value: f64, r: &FitReport, min_per_unit: f64) -> Value {
    let e = r.extrapolation(BLEEDING_AGE_MIN / min_per_unit);
    json!({
        "age_min": BLEEDING_AGE_MIN,
        value_key: value,
        "extrapolated": e.is_some(),
        "beyond_data_min": e.map(|e| e.outside_by * min_per_unit),
        "ratio_to_data_end": e.map(|e| e.ratio_to_data_end),
    })
}

fn f2(v: f64) -> String {
    format!("{v:.4}")
}

fn se_text(r: &FitReport, name: &str, factor: f64) -> String {
    match r.std_error(name) {
        Some(s) => format!(" +- {:.3e}", s * factor),
        None => String::new(),
    }
}

/// Fit one case: the JSON object and the readable text.
fn fit_case(
    p: &PaperData,
    case: &str,
    threshold_mm: f64,
    horizon_min: f64,
) -> Result<(Value, String)> {
    let eq8_paper = p
        .eq8_flow_decay_fit
        .iter()
        .find(|(k, _)| k.eq_ignore_ascii_case(case))
        .map(|(_, v)| *v)
        .ok_or_else(|| anyhow::anyhow!("no Eq. 8 fit in the paper for {case}"))?;
    let eq9_paper = p
        .eq9_kww_fit
        .iter()
        .find(|(k, _)| k.eq_ignore_ascii_case(case))
        .map(|(_, v)| *v)
        .ok_or_else(|| anyhow::anyhow!("no Eq. 9 fit in the paper for {case}"))?;
    let inv = p
        .rheology_inverse_for(case)
        .ok_or_else(|| anyhow::anyhow!("no Table 8 row for {case}"))?;
    let mut flow: Vec<(f64, f64)> = p
        .flow_measurements_for(case)
        .map(|m| (m.age_min, m.spread_mm))
        .collect();
    flow.sort_by(|a, b| a.0.total_cmp(&b.0));
    let ages_min: Vec<f64> = flow.iter().map(|f| f.0).collect();
    let spreads: Vec<f64> = flow.iter().map(|f| f.1).collect();
    let cyl_mm = p.flow_model.cylinder_inner_diameter_mm;
    let mut text = format!("== {case} ==\n");

    // Eq. 8: F_inf fixed at the cylinder diameter, b at the paper's value.
    let spec8 = FlowDecayFitSpec {
        f_inf_mm: Param::Fixed(cyl_mm),
        b: Param::Fixed(eq8_paper.b),
        ..Default::default()
    };
    let (law8, rep8) = FlowDecay::fit(&ages_min, &spreads, &spec8)?;
    let keys8 = [
        ("f0_mm", "f0_mm", 1.0),
        ("f_inf_mm", "f_inf_mm", 1.0),
        ("alpha", "alpha", 1.0),
        ("b", "b", 1.0),
    ];
    let mut eq8 = Map::new();
    eq8.insert("f0_mm".into(), json!(law8.f0_mm));
    eq8.insert("f_inf_mm".into(), json!(law8.f_inf_mm));
    eq8.insert("alpha".into(), json!(law8.alpha));
    eq8.insert("alpha_unit".into(), json!("1/min^b"));
    eq8.insert("b".into(), json!(law8.b));
    eq8.extend(stats_json(&rep8, &keys8, "ssr_mm2"));
    eq8.insert(
        "data_range_min".into(),
        json!([rep8.data_range.0, rep8.data_range.1]),
    );
    eq8.insert(
        "at_24h".into(),
        extrapolation_json("spread_mm", law8.spread_mm(BLEEDING_AGE_MIN), &rep8, 1.0),
    );
    text += &format!(
        "Eq. 8  F(t) = F_inf + (F0 - F_inf) exp(-alpha t^b), t in min; fitted to {} spreads, fixed: F_inf = {} mm (cylinder), b = {} (paper)\n",
        rep8.n_points, cyl_mm, eq8_paper.b
    );
    text += &format!(
        "       F0 = {} mm{}   alpha = {:.4e} 1/min^b{}   R2 = {}   dof = {}{}\n",
        f2(law8.f0_mm),
        se_text(&rep8, "f0_mm", 1.0),
        law8.alpha,
        se_text(&rep8, "alpha", 1.0),
        f2(rep8.r_squared),
        rep8.dof,
        if rep8.dof == 0 {
            " (exact, no std errors)"
        } else {
            ""
        }
    );

    // Eq. 9 and linear build-up on Table 8.
    let ages_s: Vec<f64> = inv.age_min.iter().map(|m| m * 60.0).collect();
    let ty = &inv.yield_stress_pa;
    let keys9 = [
        ("tau_y0_pa", "tau_y0_pa", 1.0),
        ("delta_tau_y_pa", "delta_tau_y_pa", 1.0),
        ("tau_s", "tau_min", 1.0 / 60.0),
        ("beta", "beta", 1.0),
    ];
    let kww_json = |law: &Kww, rep: &FitReport| {
        let mut m = Map::new();
        m.insert("tau_y0_pa".into(), json!(law.tau_y0_pa));
        m.insert("delta_tau_y_pa".into(), json!(law.delta_tau_y_pa));
        m.insert("tau_min".into(), json!(law.tau_s / 60.0));
        m.insert("beta".into(), json!(law.beta));
        m.extend(stats_json(rep, &keys9, "ssr_pa2"));
        m.insert(
            "at_24h".into(),
            extrapolation_json(
                "yield_stress_pa",
                law.yield_stress_pa(BLEEDING_AGE_MIN * 60.0),
                rep,
                1.0 / 60.0,
            ),
        );
        m
    };
    // Primary: τ fixed at the paper's value, τy0, Δτy, β free.
    let spec9 = KwwFitSpec {
        tau_s: Param::Fixed(eq9_paper.tau_min * 60.0),
        ..Default::default()
    };
    let (src9, rep9) = KwwSource::fit(
        &ages_s,
        ty,
        &spec9,
        ViscosityModel::from_table8(inv),
        inv.critical_shear_rate_per_s,
    )?;
    let law9 = src9.law;
    let mut eq9 = kww_json(&law9, &rep9);
    eq9.insert(
        "plastic_viscosity".into(),
        json!("Table 8, interpolated linearly, held at the end values"),
    );
    // Variant: β fixed at the paper's value instead.
    let spec9b = KwwFitSpec {
        beta: Param::Fixed(eq9_paper.beta),
        ..Default::default()
    };
    let (law9b, rep9b) = Kww::fit(&ages_s, ty, &spec9b)?;
    let eq9b = kww_json(&law9b, &rep9b);
    text += &format!(
        "Eq. 9  tau_y = tau_y0 + d_tau_y (1 - exp(-(t/tau)^beta)); fitted to Table 8 ({} points), fixed: tau = {} min (paper)\n",
        rep9.n_points, eq9_paper.tau_min
    );
    text += &format!(
        "       tau_y0 = {} Pa   d_tau_y = {} Pa   beta = {}   R2 = {}   dof = {}   tau_y(24 h) = {:.2} Pa (extrapolated {}x the data)\n",
        f2(law9.tau_y0_pa),
        f2(law9.delta_tau_y_pa),
        f2(law9.beta),
        f2(rep9.r_squared),
        rep9.dof,
        law9.yield_stress_pa(BLEEDING_AGE_MIN * 60.0),
        src9.extrapolation(BLEEDING_AGE_MIN * 60.0)
            .map_or(1.0, |e| e.ratio_to_data_end)
    );
    text += &format!(
        "       variant beta = {} (paper) fixed: tau_y0 = {} Pa  d_tau_y = {:.4e} Pa  tau = {:.1} min  R2 = {}  at bound: {:?}\n",
        eq9_paper.beta,
        f2(law9b.tau_y0_pa),
        law9b.delta_tau_y_pa,
        law9b.tau_s / 60.0,
        f2(rep9b.r_squared),
        renamed(&rep9b.at_bound, &keys9)
    );

    let keysl = [
        ("tau_y0_pa", "tau_y0_pa", 1.0),
        ("a_thix_pa_per_s", "a_thix_pa_per_min", 60.0),
    ];
    let (lawl, repl) = LinearBuildUp::fit(&ages_s, ty, &LinearFitSpec::default())?;
    let mut lin = Map::new();
    lin.insert("tau_y0_pa".into(), json!(lawl.tau_y0_pa));
    lin.insert(
        "a_thix_pa_per_min".into(),
        json!(lawl.a_thix_pa_per_s * 60.0),
    );
    lin.extend(stats_json(&repl, &keysl, "ssr_pa2"));
    lin.insert(
        "at_24h".into(),
        extrapolation_json(
            "yield_stress_pa",
            lawl.yield_stress_pa(BLEEDING_AGE_MIN * 60.0),
            &repl,
            1.0 / 60.0,
        ),
    );
    text += &format!(
        "Linear build-up  tau_y = tau_y0 + A_thix t: tau_y0 = {} Pa{}  A_thix = {} Pa/min{}  R2 = {}  at bound: {:?}\n",
        f2(lawl.tau_y0_pa),
        se_text(&repl, "tau_y0_pa", 1.0),
        f2(lawl.a_thix_pa_per_s * 60.0),
        se_text(&repl, "a_thix_pa_per_s", 60.0),
        f2(repl.r_squared),
        renamed(&repl.at_bound, &keysl)
    );

    // Consistency of the paper's own fits.
    let pc = paper_consistency(p, case)?;
    let pc_json = json!({
        "eq8": {
            "alpha": pc.eq8.alpha,
            "b": pc.eq8.b,
            "f0_mm": pc.eq8.f0_mm,
            "end_age_min": pc.eq8.end_age_min,
            "end_spread_mm": pc.eq8.end_spread_mm,
            "implied_f_inf_mm": pc.eq8.implied_f_inf_mm,
            "f_inf_at_least_cylinder": pc.eq8.f_inf_at_least_cylinder,
            "checks": pc.eq8.checks.iter().map(|c| json!({
                "age_min": c.age_min, "measured_mm": c.paper, "predicted_mm": c.predicted
            })).collect::<Vec<_>>(),
        },
        "eq9": {
            "tau_min": pc.eq9.tau_min,
            "beta": pc.eq9.beta,
            "tau_y0_pa": pc.eq9.tau_y0_pa,
            "end_age_min": pc.eq9.end_age_min,
            "end_yield_stress_pa": pc.eq9.end_yield_stress_pa,
            "implied_delta_tau_y_pa": pc.eq9.implied_delta_tau_y_pa,
            "checks": pc.eq9.checks.iter().map(|c| json!({
                "age_min": c.age_min, "table8_pa": c.paper, "predicted_pa": c.predicted
            })).collect::<Vec<_>>(),
        },
    });
    text += &format!(
        "Paper's own fits through its end points: Eq. 8 (alpha = {}, b = {}) needs F_inf = {:.1} mm{}",
        pc.eq8.alpha,
        pc.eq8.b,
        pc.eq8.implied_f_inf_mm,
        if pc.eq8.f_inf_at_least_cylinder {
            String::new()
        } else {
            format!(" (below the {cyl_mm} mm cylinder: impossible)")
        }
    );
    for c in &pc.eq8.checks {
        text += &format!(
            "; F({}) = {:.1} mm vs {} measured",
            c.age_min, c.predicted, c.paper
        );
    }
    text += &format!(
        "\n       Eq. 9 (tau = {} min, beta = {}) needs d_tau_y = {:.1} Pa",
        pc.eq9.tau_min, pc.eq9.beta, pc.eq9.implied_delta_tau_y_pa
    );
    for c in &pc.eq9.checks {
        text += &format!(
            "; tau_y({}) = {:.1} Pa vs {} in Table 8",
            c.age_min, c.predicted, c.paper
        );
    }
    text += "\n";

    // Working times.
    let wt_opts = WorkingTimeOptions {
        threshold_mm,
        horizon_min,
        ..Default::default()
    };
    let wt_fit = working_time(|t| law8.spread_mm(t), &wt_opts);
    let measured = SpreadCurve::new(ages_min.clone(), spreads.clone())?;
    let wt_meas = measured.working_time(threshold_mm);
    let paper_curve = FlowDecay {
        f_inf_mm: pc.eq8.implied_f_inf_mm,
        f0_mm: pc.eq8.f0_mm,
        alpha: pc.eq8.alpha,
        b: pc.eq8.b,
    };
    let wt_paper = working_time(|t| paper_curve.spread_mm(t), &wt_opts);
    let wt_json = |r: &Result<slurry::working_time::WorkingTime, _>| match r {
        Ok(w) => json!({"age_min": w.age_min, "reason": null}),
        Err(e) => json!({"age_min": null, "reason": format!("{e}")}),
    };
    let fit_min = wt_fit.as_ref().ok().map(|w| w.age_min);
    let fit_extrapolated = fit_min.and_then(|t| rep8.extrapolation(t)).is_some();
    let mut wt_fit_json = wt_json(&wt_fit);
    wt_fit_json["extrapolated"] = json!(fit_extrapolated);
    let wt_details = json!({
        "eq8_fit": wt_fit_json,
        "measured_piecewise_linear": wt_json(&wt_meas),
        "paper_eq8_through_end_points": wt_json(&wt_paper),
    });
    let show = |r: &Result<
        slurry::working_time::WorkingTime,
        slurry::working_time::NoWorkingTime,
    >| match r {
        Ok(w) => format!("{:.1} min", w.age_min),
        Err(e) => format!("none ({e})"),
    };
    text += &format!(
        "Working time (spread >= {threshold_mm} mm): fitted Eq. 8 {}{}; measured points {}; paper's Eq. 8 {}\n",
        show(&wt_fit),
        if fit_extrapolated {
            " (extrapolated beyond the data)"
        } else {
            ""
        },
        show(&wt_meas),
        show(&wt_paper)
    );

    let v = json!({
        "data": {
            "flow_age_min": ages_min,
            "flow_spread_mm": spreads,
            "table8_age_min": inv.age_min,
            "table8_yield_stress_pa": ty,
        },
        "eq8": eq8,
        "eq9": eq9,
        "eq9_beta_fixed": eq9b,
        "linear_buildup": lin,
        "paper_consistency": pc_json,
        "working_time_min": fit_min,
        "working_time": wt_details,
    });
    Ok((v, text))
}
