//! `slurry-mps validate trouton|surface-mode`: the viscous stress operator against the
//! extensional-flow and free-surface references (docs/validation.md §7e).

use super::validate::solver_with_spacing;
use crate::common::{drive, load_config, write_csv, write_summary, RunSummary, SimOpts, WithRun};
use anyhow::Result;
use mps_core::cases::{surface_mode, trouton};
use mps_core::SolverParams;
use serde::Serialize;

/// Summary of the Trouton column.
#[derive(Serialize)]
struct TroutonSummary {
    case: &'static str,
    dim: usize,
    spacing_m: f64,
    width_m: f64,
    height_m: f64,
    viscosity_pa_s: f64,
    top_speed_mm_s: f64,
    exact_top_speed_mm_s: f64,
    top_speed_error_percent: f64,
    effective_trouton_ratio: f64,
    trouton_ratio_exact: f64,
}

/// The Trouton column.
pub fn trouton<const D: usize>(opts: &SimOpts) -> Result<()> {
    opts.init_threads()?;
    let default_spacing = if D == 2 { 0.0025 } else { 0.005 };
    let cfg = load_config::<trouton::TroutonConfig>(
        opts.config.as_deref(),
        SolverParams {
            spacing: default_spacing,
            ..Default::default()
        },
    )?;
    let solver = solver_with_spacing(cfg.solver, opts);
    let case = cfg.case;
    let mut sim = case.build::<D>(&solver)?;
    let mut probe = trouton::TopSpeedProbe {
        end_s: case.end_time,
        average_from_s: case.measure_from,
        ..Default::default()
    };
    let stats = drive(&mut sim, &mut probe, opts, &format!("trouton {D}D"))?;
    let res = trouton::evaluate(&sim, &probe, &case);
    let rows: Vec<Vec<f64>> = probe.series.iter().map(|&(t, w)| vec![t, w]).collect();
    write_csv(
        opts.out_dir(),
        "top_speed.csv",
        &["t_s", "top_sinking_speed_m_s"],
        &rows,
    )?;
    let summary = WithRun {
        summary: TroutonSummary {
            case: "trouton",
            dim: D,
            spacing_m: solver.spacing,
            width_m: case.width,
            height_m: case.height,
            viscosity_pa_s: case.viscosity,
            top_speed_mm_s: 1e3 * res.top_speed_m_s,
            exact_top_speed_mm_s: 1e3 * res.exact_top_speed_m_s,
            top_speed_error_percent: res.top_speed_error_percent,
            effective_trouton_ratio: res.effective_trouton_ratio,
            trouton_ratio_exact: trouton::TroutonConfig::trouton_ratio::<D>(),
        },
        run: RunSummary::new(&stats, sim.particles().len(), sim.steps()),
    };
    write_summary(opts.out_dir(), &summary)?;
    println!(
        "Trouton column {D}-D, l0 = {} m, {} particles, {} steps, {:.1} s wall",
        solver.spacing,
        sim.particles().len(),
        sim.steps(),
        stats.wall_time_s
    );
    println!(
        "  top speed {:.4} mm/s, slender limit {:.4} mm/s ({:+.2} %), effective T = {:.3} (exact {})",
        1e3 * res.top_speed_m_s,
        1e3 * res.exact_top_speed_m_s,
        res.top_speed_error_percent,
        res.effective_trouton_ratio,
        trouton::TroutonConfig::trouton_ratio::<D>()
    );
    Ok(())
}

/// Summary of the surface-relaxation mode.
#[derive(Serialize)]
struct SurfaceModeSummary {
    case: &'static str,
    spacing_m: f64,
    wavelength_m: f64,
    depth_m: f64,
    viscosity_pa_s: f64,
    /// g/(ν²k³): inertia's share (small: creeping).
    inertia_number: f64,
    initial_amplitude_mm: f64,
    final_amplitude_mm: f64,
    decay_rate_per_s: f64,
    lamb_rate_per_s: f64,
    stokes_rate_per_s: f64,
    rate_error_percent: f64,
}

/// The surface-relaxation mode.
pub fn surface_mode(opts: &SimOpts) -> Result<()> {
    opts.init_threads()?;
    let cfg = load_config::<surface_mode::SurfaceModeConfig>(
        opts.config.as_deref(),
        SolverParams {
            spacing: 0.005,
            ..Default::default()
        },
    )?;
    let solver = solver_with_spacing(cfg.solver, opts);
    let case = cfg.case;
    let mut sim = case.build(&solver)?;
    let mut probe = surface_mode::AmplitudeProbe {
        wavelength: case.wavelength,
        end_s: case.end_time,
        ..Default::default()
    };
    let stats = drive(&mut sim, &mut probe, opts, "surface mode")?;
    let res = surface_mode::evaluate(&sim, &probe, &case);
    let rows: Vec<Vec<f64>> = probe.series.iter().map(|&(t, a)| vec![t, a]).collect();
    write_csv(
        opts.out_dir(),
        "amplitude.csv",
        &["t_s", "amplitude_m"],
        &rows,
    )?;
    let g = mps_core::vecn::norm(&sim.gravity());
    let summary = WithRun {
        summary: SurfaceModeSummary {
            case: "surface-mode",
            spacing_m: solver.spacing,
            wavelength_m: case.wavelength,
            depth_m: case.depth,
            viscosity_pa_s: case.viscosity,
            inertia_number: case.inertia_number(g),
            initial_amplitude_mm: 1e3 * res.initial_amplitude_m,
            final_amplitude_mm: 1e3 * res.final_amplitude_m,
            decay_rate_per_s: res.decay_rate_per_s,
            lamb_rate_per_s: res.lamb_rate_per_s,
            stokes_rate_per_s: res.stokes_rate_per_s,
            rate_error_percent: res.rate_error_percent,
        },
        run: RunSummary::new(&stats, sim.particles().len(), sim.steps()),
    };
    write_summary(opts.out_dir(), &summary)?;
    println!(
        "surface mode 2-D, l0 = {} m, {} particles, {} steps, {:.1} s wall",
        solver.spacing,
        sim.particles().len(),
        sim.steps(),
        stats.wall_time_s
    );
    println!(
        "  amplitude {:.3} -> {:.3} mm, decay rate {:.4} 1/s, Lamb {:.4} 1/s ({:+.2} %), creeping limit {:.4} 1/s",
        1e3 * res.initial_amplitude_m,
        1e3 * res.final_amplitude_m,
        res.decay_rate_per_s,
        res.lamb_rate_per_s,
        res.rate_error_percent,
        res.stokes_rate_per_s
    );
    Ok(())
}
