//! `slurry-mps sensitivity`: one-at-a-time sensitivity of spread, stoppage time and
//! bleeding to τy, η, γ̇c and the settling diameter, beside the paper's §5.5 ranges.

use crate::common::{progress, write_summary};
use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};
use serde_json::{json, Value};
use slurry::inverse::RunCache;
use slurry::paper::PAPER_DATA_TOML;
use slurry::sensitivity::{
    run_sensitivity, FlowChoice, Parameter, SensitivityRow, SensitivitySpec,
};
use slurry::uncertainty::CaseModel;
use slurry_plot::plot::{BarChart, Figure};
use std::path::PathBuf;
use std::time::Instant;

/// Flow model of the spread and stoppage-time rows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum FlowModelArg {
    /// 3-D MPS flow test (quarter model) at --particle-size; every run cached.
    Mps,
    /// Roussel–Coussot thin-layer stop spread (no stoppage time; independent of η and
    /// γ̇c).
    Analytic,
}

/// Arguments of `sensitivity`.
#[derive(Args)]
pub struct SensitivityArgs {
    /// Paper case (Case-1, Case-2) or `all`.
    #[arg(long, value_name = "NAME", default_value = "all")]
    case: String,
    /// Flow model for spread and stoppage time.
    #[arg(long, value_enum, default_value = "mps")]
    flow_model: FlowModelArg,
    /// Particle size of the MPS flow runs (mm; default 6, coarse; must be < 8).
    #[arg(long, value_name = "MM", default_value_t = 6.0)]
    particle_size: f64,
    /// Slurry age of the flow test (min; default 60: Table 8's last age, thickest
    /// pancakes).
    #[arg(long, value_name = "MIN", default_value_t = 60.0)]
    age: f64,
    /// Change of the yield stress (percent; default 20).
    #[arg(long, value_name = "PCT", default_value_t = 20.0)]
    tau_y_change: f64,
    /// Change of the plastic viscosity (percent; default 20).
    #[arg(long, value_name = "PCT", default_value_t = 20.0)]
    eta_change: f64,
    /// Change of the critical shear rate (percent; default 50).
    #[arg(long, value_name = "PCT", default_value_t = 50.0)]
    gamma_c_change: f64,
    /// Change of the settling (floc) diameter of the 1-D bleeding model (percent;
    /// default 30).
    #[arg(long, value_name = "PCT", default_value_t = 30.0)]
    diameter_change: f64,
    /// Cells of the 1-D bleeding model (default 1000).
    #[arg(long, value_name = "N", default_value_t = 1000)]
    cells: usize,
    /// Cache directory of the MPS runs (one JSON file per run, keyed by all its
    /// parameters). Default: DIR/cache with --out, else in memory only.
    #[arg(long, value_name = "DIR")]
    cache: Option<PathBuf>,
    /// Output directory: summary.json, sensitivity.csv, tornado plot (PNG + SVG).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// No progress bar and no table on stdout.
    #[arg(long)]
    quiet: bool,
}

/// The paper's stated range (percent) for a parameter and output, as text and as
/// (lo, hi) numbers; from `[sensitivity_paper]` of the built-in paper data.
fn paper_range(parameter: &str, output: &str) -> Option<(String, f64, f64)> {
    let v: toml::Value = toml::from_str(PAPER_DATA_TOML).ok()?;
    let s = v.get("sensitivity_paper")?;
    let pair = |t: &toml::Value, k: &str| -> Option<(f64, f64)> {
        let a = t.get(k)?;
        if let Some(arr) = a.as_array() {
            let lo = arr
                .first()?
                .as_float()
                .or(arr.first()?.as_integer().map(|i| i as f64))?;
            let hi = arr
                .last()?
                .as_float()
                .or(arr.last()?.as_integer().map(|i| i as f64))?;
            Some((lo, hi))
        } else {
            let x = a.as_float().or(a.as_integer().map(|i| i as f64))?;
            Some((x, x))
        }
    };
    let fmt = |(lo, hi): (f64, f64)| {
        if lo == hi {
            format!("±{lo}")
        } else {
            format!("±{lo}–{hi}")
        }
    };
    let (t, k, below) = match (parameter, output) {
        ("yield_stress", "spread") => ("yield_stress_pm20", "spread_percent", false),
        ("yield_stress", "bleeding") => ("yield_stress_pm20", "bleeding_percent", false),
        ("plastic_viscosity", "stoppage_time") => {
            ("plastic_viscosity_pm20", "stoppage_time_percent", false)
        }
        ("plastic_viscosity", "spread" | "bleeding") => (
            "plastic_viscosity_pm20",
            "spread_or_bleeding_percent_below",
            true,
        ),
        ("critical_shear_rate", "spread" | "stoppage_time") => {
            ("critical_shear_rate_pm50", "flow_percent", false)
        }
        ("settling_diameter", "bleeding") => {
            ("bleeding_particle_size_pm30", "bleeding_percent", false)
        }
        _ => return None,
    };
    let r = pair(s.get(t)?, k)?;
    Some(if below {
        (format!("<{}", r.0), 0.0, r.0)
    } else {
        (fmt(r), r.0, r.1)
    })
}

/// Entry point.
pub fn run(a: SensitivityArgs) -> Result<()> {
    let start = Instant::now();
    let names: Vec<String> = if a.case.eq_ignore_ascii_case("all") {
        vec!["Case-1".into(), "Case-2".into()]
    } else {
        vec![slurry::mix::paper_case(&a.case)?.name]
    };
    if a.cells < 10 {
        bail!("--cells = {}: must be >= 10", a.cells);
    }
    let cases = names
        .iter()
        .map(|n| CaseModel::paper(n, a.cells))
        .collect::<Result<Vec<_>, _>>()?;
    let spec = SensitivitySpec {
        changes: vec![
            (Parameter::YieldStress, a.tau_y_change),
            (Parameter::PlasticViscosity, a.eta_change),
            (Parameter::CriticalShearRate, a.gamma_c_change),
            (Parameter::SettlingDiameter, a.diameter_change),
        ],
        age_min: a.age,
        flow: match a.flow_model {
            FlowModelArg::Mps => FlowChoice::Mps {
                particle_size_m: a.particle_size * 1e-3,
            },
            FlowModelArg::Analytic => FlowChoice::Analytic,
        },
    };
    spec.validate()?;
    if let Some(o) = &a.out {
        std::fs::create_dir_all(o).with_context(|| format!("creating {}", o.display()))?;
    }
    let cache_dir = a
        .cache
        .clone()
        .or_else(|| a.out.as_ref().map(|o| o.join("cache")));
    let cache = match &cache_dir {
        Some(d) => RunCache::on_disk(d).map_err(anyhow::Error::msg)?,
        None => RunCache::in_memory(),
    };
    let pb = progress(a.quiet, "sensitivity");
    let total = (1 + 2 * 3) * cases.len();
    let mut done = 0usize;
    let res = run_sensitivity(&cases, &spec, &cache, &mut |msg| {
        pb.set_position((1000 * done / total.max(1)) as u64);
        pb.set_message(msg.to_string());
        done += 1;
    })?;
    pb.finish_and_clear();
    let rows = &res.rows;
    // Comparison table: one line per (parameter, output), both cases, paper's range.
    let mut table = Vec::new();
    let mut keys: Vec<(&str, &str)> = Vec::new();
    for r in rows {
        if !keys.contains(&(r.parameter, r.output)) {
            keys.push((r.parameter, r.output));
        }
    }
    for (p, o) in &keys {
        let mut per_case = serde_json::Map::new();
        for c in &cases {
            let get = |sign: f64| {
                rows.iter()
                    .find(|r| {
                        r.case == c.name
                            && r.parameter == *p
                            && r.output == *o
                            && r.change_percent.signum() == sign
                    })
                    .map(|r| r.response_percent)
            };
            per_case.insert(
                c.name.clone(),
                json!({ "minus": get(-1.0), "plus": get(1.0) }),
            );
        }
        let change = rows
            .iter()
            .find(|r| r.parameter == *p)
            .map(|r| r.change_percent.abs());
        let paper = paper_range(p, o);
        table.push(json!({
            "parameter": p,
            "output": o,
            "change_percent": change,
            "response_percent": Value::Object(per_case),
            "paper_range_percent": paper.as_ref().map(|x| x.0.clone()),
            "paper_low_percent": paper.as_ref().map(|x| x.1),
            "paper_high_percent": paper.as_ref().map(|x| x.2),
        }));
    }
    let mut figures = Vec::new();
    if let Some(o) = &a.out {
        let mut chart = BarChart::new(
            format!("One-at-a-time sensitivity (flow at {} min)", a.age),
            "response of the output (%)",
        )
        .pair_names("parameter lowered", "parameter raised")
        .size(1000, 160 + 34 * (rows.len() / 2) as u32);
        for c in &cases {
            for (p, out) in &keys {
                let find = |sign: f64| {
                    rows.iter().find(|r: &&SensitivityRow| {
                        r.case == c.name
                            && r.parameter == *p
                            && r.output == *out
                            && r.change_percent.signum() == sign
                    })
                };
                if let (Some(lo), Some(hi)) = (find(-1.0), find(1.0)) {
                    chart = chart.pair(
                        format!("{} {} ±{}% → {}", c.name, p, hi.change_percent, out),
                        lo.response_percent,
                        hi.response_percent,
                    );
                }
            }
        }
        chart.render(o.join("tornado"))?;
        figures.push("tornado");
        let mut text = String::from(
            "case,parameter,change_percent,output,unit,base_value,value,response_percent,model\n",
        );
        for r in rows {
            text += &format!(
                "{},{},{},{},{},{},{},{},{}\n",
                r.case,
                r.parameter,
                r.change_percent,
                r.output,
                r.unit,
                r.base_value,
                r.value,
                r.response_percent,
                r.model
            );
        }
        let path = o.join("sensitivity.csv");
        mps_core::io::write_atomic(&path, text.as_bytes())
            .with_context(|| format!("writing {}", path.display()))?;
    }
    let v = json!({
        "rows": rows,
        "comparison": table,
        "flow_model": spec.flow,
        "flow_age_min": a.age,
        "cells": a.cells,
        "mps_runs": res.mps_runs,
        "flow_evaluations": res.flow_evaluations,
        "cache_dir": cache_dir,
        "wall_time_s": start.elapsed().as_secs_f64(),
        "figures": figures,
        "notes": [
            "spread and stoppage time: flow test at the case's Table 8 rheology at flow_age_min",
            "bleeding: 1-D model, whole tau_y(age), eta(age) or gamma_c curve scaled; Table 8 continued by the Eq. 9 fit beyond 60 min",
            "analytic flow model: Roussel-Coussot thin-layer stop spread, independent of eta and gamma_c, no stoppage time",
        ],
    });
    write_summary(a.out.as_deref(), &v)?;
    if !a.quiet {
        println!(
            "sensitivity ({} flow model at {} min, 1-D bleeding at {} cells); response % for − / + change",
            match a.flow_model {
                FlowModelArg::Mps => format!("MPS l0 = {} mm", a.particle_size),
                FlowModelArg::Analytic => "analytic".into(),
            },
            a.age,
            a.cells
        );
        print!("{:<20} {:<14} {:>6}", "parameter", "output", "change");
        for c in &cases {
            print!(" {:>17}", c.name);
        }
        println!(" {:>10}", "paper");
        for t in &table {
            print!(
                "{:<20} {:<14} {:>5}%",
                t["parameter"].as_str().unwrap_or(""),
                t["output"].as_str().unwrap_or(""),
                t["change_percent"].as_f64().unwrap_or(f64::NAN)
            );
            for c in &cases {
                let r = &t["response_percent"][&c.name];
                let f = |v: &Value| v.as_f64().map_or("-".into(), |x| format!("{x:+.1}"));
                print!(" {:>8}/{:<8}", f(&r["minus"]), f(&r["plus"]));
            }
            println!(" {:>10}", t["paper_range_percent"].as_str().unwrap_or("-"));
        }
        println!(
            "{} MPS runs ({} flow evaluations), {:.1} s",
            res.mps_runs,
            res.flow_evaluations,
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
