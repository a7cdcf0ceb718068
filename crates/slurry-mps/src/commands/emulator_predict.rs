//! `slurry-mps emulator predict` and `emulator loo`: queries of the fitted emulator
//! (the built-in design, or a design directory).

use crate::common::{write_csv, write_summary};
use anyhow::{Context, Result};
use clap::Args;
use slurry::emulator::model::Emulator;
use slurry::study::{emulator_loo, emulator_predict};
use std::path::{Path, PathBuf};

/// The emulator of `--design DIR`, else the built-in one, with where it came from.
pub fn load_emulator(design: Option<&Path>) -> Result<(Emulator, String)> {
    Ok(slurry::study::load_emulator(design)?)
}

/// Arguments of `emulator predict`.
#[derive(Args)]
pub struct PredictArgs {
    /// Yield stress τy (Pa).
    #[arg(long, value_name = "PA")]
    yield_stress: f64,
    /// Plastic viscosity η (Pa·s).
    #[arg(long, value_name = "PA_S")]
    plastic_viscosity: f64,
    /// Slurry density (kg/m³, default 1191: the paper's Table 2; 1000–2000 by similarity).
    #[arg(long, value_name = "KG_M3", default_value_t = 1191.0)]
    density: f64,
    /// A design directory (`emulator build --out DIR`) instead of the built-in design.
    #[arg(long, value_name = "DIR")]
    design: Option<PathBuf>,
    /// Output directory: summary.json.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Print nothing on success.
    #[arg(long)]
    quiet: bool,
}

/// Entry point of `emulator predict`.
pub fn run(a: PredictArgs) -> Result<()> {
    let (e, source) = load_emulator(a.design.as_deref())?;
    let s = emulator_predict(
        &e,
        &source,
        (a.yield_stress, a.plastic_viscosity, a.density),
    )?;
    if let Some(o) = &a.out {
        std::fs::create_dir_all(o).with_context(|| format!("creating {}", o.display()))?;
    }
    write_summary(a.out.as_deref(), &s)?;
    if !a.quiet {
        println!(
            "emulator ({}, {} mm): spread {:.1} ± {:.1} mm, stop time {:.3} ± {:.3} s",
            s.emulator_source,
            s.particle_size_mm,
            s.spread_mm,
            s.spread_std_mm,
            s.stop_time_s,
            s.stop_time_std_s
        );
    }
    Ok(())
}

/// Arguments of `emulator loo`.
#[derive(Args)]
pub struct LooArgs {
    /// A design directory instead of the built-in design.
    #[arg(long, value_name = "DIR")]
    design: Option<PathBuf>,
    /// Output directory: summary.json, loo.csv.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// Entry point of `emulator loo`: the leave-one-out error over the design.
pub fn loo(a: LooArgs) -> Result<()> {
    let (e, source) = load_emulator(a.design.as_deref())?;
    let s = emulator_loo(&e, &source);
    let table: Vec<Vec<f64>> = s
        .rows
        .iter()
        .map(|r| {
            vec![
                r.index as f64,
                r.yield_stress_pa,
                r.plastic_viscosity_pa_s,
                r.spread_mm,
                r.spread_loo_mm,
                r.spread_error_percent,
                r.stop_time_s.unwrap_or(f64::NAN),
                r.stop_time_loo_s.unwrap_or(f64::NAN),
                r.stop_time_error_s.unwrap_or(f64::NAN),
            ]
        })
        .collect();
    if let Some(o) = &a.out {
        std::fs::create_dir_all(o).with_context(|| format!("creating {}", o.display()))?;
    }
    write_csv(
        a.out.as_deref(),
        "loo.csv",
        &[
            "index",
            "yield_stress_pa",
            "plastic_viscosity_pa_s",
            "spread_mm",
            "spread_loo_mm",
            "spread_error_percent",
            "stop_time_s",
            "stop_time_loo_s",
            "stop_time_error_s",
        ],
        &table,
    )?;
    write_summary(a.out.as_deref(), &s)?;
    println!(
        "leave-one-out over {} runs ({} censored) of {}: spread RMS {:.2} %, max {:.2} %; stop time RMS {:.3} s, max {:.3} s",
        s.runs,
        s.censored_runs,
        s.emulator_source,
        s.spread_rms_error_percent,
        s.spread_max_error_percent,
        s.stop_time_rms_error_s,
        s.stop_time_max_error_s
    );
    Ok(())
}
