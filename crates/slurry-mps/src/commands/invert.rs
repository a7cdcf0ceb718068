//! `slurry-mps invert`: the inverse analysis of the flow test (paper §3.3, Table 8,
//! Figures 13–14): yield stress and plastic viscosity per case and age from the measured
//! spread and stoppage time — by default as a posterior on the flow-test emulator
//! (`invert_posterior`), with `--model mps` by repeated 3-D MPS runs
//! (`slurry::study::inversion`).

use crate::common::{bar_callback, progress, write_summary};
use anyhow::{bail, Context, Result};
use clap::Args;
use mps_core::io::write_atomic;
use serde::Serialize;
use slurry::paper::paper;
use slurry::study::inversion::{self, InversionOptions, InversionResult};
use slurry::study::posterior_inversion::PosteriorInversionOptions;
use slurry::study::targets::{paper_targets, parse_targets, Targets};
use slurry::study::{forward_runs_csv, table8_csv};
use std::path::{Path, PathBuf};

/// Arguments of `invert`.
#[derive(Args)]
pub struct InvertArgs {
    /// Paper case (Case-1, Case-2) or all; ignored with --data.
    #[arg(long, value_name = "NAME", default_value = "all")]
    case: String,
    /// CSV of measurements with header `case,age_min,spread_mm,stop_time_s,density_kg_m3`
    /// (the stop time and density columns and their values are optional; density: kg/m³,
    /// default the paper case's, else 1191). Default: the paper's measured spreads
    /// (Case-1 0/60 min, Case-2 0/50/60 min) with the stoppage time 0.35 s (Table 5).
    #[arg(long, value_name = "CSV")]
    data: Option<PathBuf>,
    /// Forward model: `emulator` (default: the posterior of (τy, η) on the flow-test
    /// emulator, seconds) or `mps` (repeated MPS runs at --particle-size, minutes to hours).
    #[arg(long, value_enum, default_value_t = Model::Emulator)]
    model: Model,
    #[command(flatten)]
    posterior: PosteriorInversionOptions,
    /// With the emulator: a design directory (`emulator build --out DIR`) instead of the
    /// built-in design.
    #[arg(long, value_name = "DIR")]
    design: Option<PathBuf>,
    /// With the emulator: also run one MPS flow test at each posterior median, at this
    /// particle size (mm; e.g. the design's), and report its spread and stop time beside
    /// the emulator's.
    #[arg(long, value_name = "MM")]
    verify: Option<f64>,
    #[command(flatten)]
    options: InversionOptions,
    /// Cache directory of forward runs (default: OUT/cache with --out, else
    /// .slurry-cache/). A repeated call with the same settings runs no simulation.
    #[arg(long, value_name = "DIR")]
    cache: Option<PathBuf>,
    /// Output directory: summary.json, forward_runs.csv, table8.csv, figures/.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// Forward model of the inversion.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum Model {
    /// The posterior on the flow-test emulator.
    Emulator,
    /// Repeated MPS forward runs (the direct inversion).
    Mps,
}

/// The `invert` summary: the study result and the figures drawn from it.
#[derive(Serialize)]
struct Summary<'a> {
    #[serde(flatten)]
    result: &'a InversionResult,
    figures: [String; 2],
}

/// The targets: the CSV of --data, else the paper's spreads of --case.
fn load_targets(a: &InvertArgs) -> Result<Targets> {
    let Some(p) = &a.data else {
        return Ok(paper_targets(&a.case)?);
    };
    let cyl_mm = paper().flow_model.cylinder_inner_diameter_mm;
    let text = std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
    let targets = parse_targets(&text, cyl_mm).with_context(|| format!("in {}", p.display()))?;
    Ok(Targets {
        targets,
        source: format!("user CSV {}", p.display()),
    })
}

/// The cache directory: --cache, else OUT/cache, else .slurry-cache.
pub fn cache_dir(cache: Option<&Path>, out: Option<&Path>) -> PathBuf {
    cache
        .map(Path::to_path_buf)
        .or_else(|| out.map(|o| o.join("cache")))
        .unwrap_or_else(|| PathBuf::from(".slurry-cache"))
}

/// Entry point.
pub fn run(a: InvertArgs) -> Result<()> {
    a.options.validate()?;
    let mut targets = load_targets(&a)?;
    if a.model == Model::Emulator {
        if let Some(t) = a.options.temperature_c {
            targets.to_equivalent_ages(t)?;
        }
        let r = super::invert_posterior::run(
            &targets.targets,
            &targets.source,
            &a.posterior,
            a.design.as_deref(),
            a.verify,
            a.out.as_deref(),
        )?;
        if let Some(first) = r.entries.iter().find_map(|e| e.error.as_ref()) {
            if r.entries.iter().all(|e| e.error.is_some()) {
                bail!("every inversion failed; the first: {first}");
            }
        }
        return Ok(());
    }
    if let Some(o) = &a.out {
        std::fs::create_dir_all(o).with_context(|| format!("creating {}", o.display()))?;
    }
    let cdir = cache_dir(a.cache.as_deref(), a.out.as_deref());
    let pb = progress(a.quiet, "invert");
    let r = inversion::run(targets, &a.options, &cdir, &bar_callback(&pb))?;
    pb.finish_and_clear();
    if let Some(dir) = &a.out {
        let figures = slurry_report::inversion_figures::figures(dir, &r.inverse)?;
        write_atomic(
            &dir.join("forward_runs.csv"),
            forward_runs_csv(&r.inverse).as_bytes(),
        )
        .context("writing forward_runs.csv")?;
        write_atomic(&dir.join("table8.csv"), table8_csv(&r.inverse).as_bytes())
            .context("writing table8.csv")?;
        let summary = Summary {
            result: &r,
            figures,
        };
        write_summary(Some(dir), &serde_json::to_value(&summary)?)?;
    }
    print_table(&r);
    if r.failed() == r.inverse.len() {
        bail!("every inversion failed (see above)");
    }
    Ok(())
}

/// The result table on stdout.
fn print_table(r: &InversionResult) {
    let o = &r.options;
    println!(
        "inverse analysis at l0 = {} mm{} ({}):",
        o.particle_size_mm,
        o.coarse_particle_size_mm
            .map_or(String::new(), |c| format!(" after a {c} mm pass")),
        r.source
    );
    println!(
        "{:<8} {:>5} {:>8} {:>8} {:>9} {:>9} {:>7} {:>13} {:>5}  {:>12}",
        "case",
        "age",
        "meas mm",
        "sim mm",
        "tau_y Pa",
        "eta Pa.s",
        "stop s",
        "eta status",
        "runs",
        "Table 8"
    );
    for e in &r.inverse {
        let t = &e.target;
        let p8 = e.table8().map_or("-".to_string(), |p| {
            format!("{} / {}", p.yield_stress_pa, p.plastic_viscosity_pa_s)
        });
        match &e.outcome {
            Ok(r) => println!(
                "{:<8} {:>5} {:>8.1} {:>8.1} {:>9.3} {:>9.3} {:>7} {:>13} {:>5}  {:>12}",
                t.case,
                t.age_min,
                t.spread_m * 1e3,
                r.spread_simulated_m * 1e3,
                r.yield_stress_pa,
                r.plastic_viscosity_pa_s,
                r.stop_time_simulated_s
                    .map_or("none".into(), |s| format!("{s:.3}")),
                r.eta_status.name(),
                r.runs.len(),
                p8
            ),
            Err(e) => println!("{:<8} {:>5} failed: {e}", t.case, t.age_min),
        }
    }
    println!(
        "{} forward runs, {} simulated, {} from the cache ({}); wall time {:.1} s",
        r.forward_runs, r.simulations, r.cache_hits, r.cache_dir, r.wall_time_s
    );
}
