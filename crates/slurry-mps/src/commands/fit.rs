//! `slurry-mps fit`: the paper's ageing laws fitted to the paper's own data.
//!
//! Per case: Eq. 8 (flow decay) fitted to the measured spreads, Eq. 9 (KWW) and
//! linear build-up fitted to Table 8's yield stresses, the consistency check of
//! the paper's published Eq. 8/9 parameters, and the working time
//! (`slurry::study::fits`). What is fixed in each fit, and why, is in
//! docs/ageing-fits.md.

use crate::common::write_summary;
use anyhow::Result;
use clap::Args;
use slurry::ageing::{FitReport, YieldStressLaw};
use slurry::paper::paper;
use slurry::study::fit_summary::{self, eq8_working_time_extrapolated, renamed};
use slurry::study::fits::BLEEDING_AGE_MIN;
use slurry::study::{CaseFits, FitOptions};
use slurry::working_time::{NoWorkingTime, WorkingTime};
use std::path::PathBuf;

/// Arguments of `fit`.
#[derive(Args)]
pub struct FitArgs {
    /// Paper case to fit: Case-1, Case-2 or all (ASCII case ignored).
    #[arg(long, value_name = "NAME", default_value = "all")]
    case: String,
    #[command(flatten)]
    options: FitOptions,
    /// Output directory for summary.json (created if missing).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Print the summary as JSON instead of the table.
    #[arg(long)]
    json: bool,
}

/// Entry point.
pub fn run(a: FitArgs) -> Result<()> {
    a.options.validate()?;
    let p = paper();
    let names = fit_summary::case_names(p, &a.case)?;
    let r = fit_summary::run(p, &names, &a.options)?;
    let summary = serde_json::to_value(&r)?;
    if let Some(o) = &a.out {
        std::fs::create_dir_all(o)?;
    }
    write_summary(a.out.as_deref(), &summary)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    } else {
        let texts: Vec<String> = r.cases.iter().map(|c| case_text(c, &a.options)).collect();
        print!("{}", texts.join("\n"));
    }
    Ok(())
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

/// The readable text of one case.
fn case_text(f: &CaseFits, o: &FitOptions) -> String {
    let mut text = format!("== {} ==\n", f.case);
    text += &eq8_text(f);
    text += &eq9_text(f);
    text += &linear_text(f);
    text += &consistency_text(f);
    text += &working_time_text(f, o);
    text
}

fn eq8_text(f: &CaseFits) -> String {
    let (law8, rep8) = (&f.eq8.law, &f.eq8.report);
    format!(
        "Eq. 8  F(t) = F_inf + (F0 - F_inf) exp(-alpha t^b), t in min; fitted to {} spreads, fixed: F_inf = {} mm (cylinder), b = {} (paper)\n",
        rep8.n_points, f.cylinder_mm, f.eq8_paper.b
    ) + &format!(
        "       F0 = {} mm{}   alpha = {:.4e} 1/min^b{}   R2 = {}   dof = {}{}\n",
        f2(law8.f0_mm),
        se_text(rep8, "f0_mm", 1.0),
        law8.alpha,
        se_text(rep8, "alpha", 1.0),
        f2(rep8.r_squared),
        rep8.dof,
        if rep8.dof == 0 {
            " (exact, no std errors)"
        } else {
            ""
        }
    )
}

fn eq9_text(f: &CaseFits) -> String {
    let (src9, rep9) = (&f.eq9.law, &f.eq9.report);
    let law9 = &src9.law;
    let (law9b, rep9b) = (&f.eq9_beta_fixed.law, &f.eq9_beta_fixed.report);
    let keys9 = [
        ("tau_y0_pa", "tau_y0_pa", 1.0),
        ("delta_tau_y_pa", "delta_tau_y_pa", 1.0),
        ("tau_s", "tau_min", 1.0 / 60.0),
        ("beta", "beta", 1.0),
    ];
    format!(
        "Eq. 9  tau_y = tau_y0 + d_tau_y (1 - exp(-(t/tau)^beta)); fitted to Table 8 ({} points), fixed: tau = {} min (paper)\n",
        rep9.n_points, f.eq9_paper.tau_min
    ) + &format!(
        "       tau_y0 = {} Pa   d_tau_y = {} Pa   beta = {}   R2 = {}   dof = {}   tau_y(24 h) = {:.2} Pa (extrapolated {}x the data)\n",
        f2(law9.tau_y0_pa),
        f2(law9.delta_tau_y_pa),
        f2(law9.beta),
        f2(rep9.r_squared),
        rep9.dof,
        law9.yield_stress_pa(BLEEDING_AGE_MIN * 60.0),
        src9.extrapolation(BLEEDING_AGE_MIN * 60.0)
            .map_or(1.0, |e| e.ratio_to_data_end)
    ) + &format!(
        "       variant beta = {} (paper) fixed: tau_y0 = {} Pa  d_tau_y = {:.4e} Pa  tau = {:.1} min  R2 = {}  at bound: {:?}\n",
        f.eq9_paper.beta,
        f2(law9b.tau_y0_pa),
        law9b.delta_tau_y_pa,
        law9b.tau_s / 60.0,
        f2(rep9b.r_squared),
        renamed(&rep9b.at_bound, &keys9)
    )
}

fn linear_text(f: &CaseFits) -> String {
    let (lawl, repl) = (&f.linear.law, &f.linear.report);
    let keysl = [
        ("tau_y0_pa", "tau_y0_pa", 1.0),
        ("a_thix_pa_per_s", "a_thix_pa_per_min", 60.0),
    ];
    format!(
        "Linear build-up  tau_y = tau_y0 + A_thix t: tau_y0 = {} Pa{}  A_thix = {} Pa/min{}  R2 = {}  at bound: {:?}\n",
        f2(lawl.tau_y0_pa),
        se_text(repl, "tau_y0_pa", 1.0),
        f2(lawl.a_thix_pa_per_s * 60.0),
        se_text(repl, "a_thix_pa_per_s", 60.0),
        f2(repl.r_squared),
        renamed(&repl.at_bound, &keysl)
    )
}

fn consistency_text(f: &CaseFits) -> String {
    let pc = &f.consistency;
    let mut text = format!(
        "Paper's own fits through its end points: Eq. 8 (alpha = {}, b = {}) needs F_inf = {:.1} mm{}",
        pc.eq8.alpha,
        pc.eq8.b,
        pc.eq8.implied_f_inf_mm,
        if pc.eq8.f_inf_at_least_cylinder {
            String::new()
        } else {
            format!(" (below the {} mm cylinder: impossible)", f.cylinder_mm)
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
    text + "\n"
}

fn working_time_text(f: &CaseFits, o: &FitOptions) -> String {
    let show = |r: &Result<WorkingTime, NoWorkingTime>| match r {
        Ok(w) => format!("{:.1} min", w.age_min),
        Err(e) => format!("none ({e})"),
    };
    let wt = &f.working_time;
    format!(
        "Working time (spread >= {} mm): fitted Eq. 8 {}{}; measured points {}; paper's Eq. 8 {}\n",
        o.threshold_mm,
        show(&wt.eq8_fit),
        if eq8_working_time_extrapolated(f) {
            " (extrapolated beyond the data)"
        } else {
            ""
        },
        show(&wt.measured),
        show(&wt.paper_eq8)
    )
}
