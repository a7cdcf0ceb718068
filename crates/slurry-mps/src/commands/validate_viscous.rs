//! `slurry-mps validate trouton|squeeze|surface-mode`: the viscous stress operator against the
//! extensional-flow and free-surface references (docs/validation.md §7e).

use super::validate::case_and_solver;
use crate::common::{drive, write_csv, write_summary, RunSummary, SimOpts, WithRun};
use anyhow::Result;
use mps_core::cases::{squeeze, surface_mode, trouton};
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
    let (case, solver) =
        case_and_solver::<trouton::TroutonConfig>(opts, if D == 2 { 0.0025 } else { 0.005 })?;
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

/// Summary of the lubricated squeeze: forces in N/m (2-D, per metre of depth) or N (3-D).
#[derive(Serialize)]
struct SqueezeSummary {
    case: &'static str,
    dim: usize,
    spacing_m: f64,
    half_width_m: f64,
    gap_m: f64,
    viscosity_pa_s: f64,
    closing_speed_m_s: f64,
    max_dt_s: Option<f64>,
    ppe_density_weight: f64,
    reynolds: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    force_n_per_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    exact_force_n_per_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    force_n: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    exact_force_n: Option<f64>,
    force_error_percent: f64,
    force_ratio_scatter_percent: f64,
    window_samples: usize,
}

/// The lubricated squeeze between free-slip plates at g = 0.
pub fn squeeze<const D: usize>(opts: &SimOpts) -> Result<()> {
    let (case, solver) =
        case_and_solver::<squeeze::SqueezeConfig>(opts, if D == 2 { 0.00125 } else { 0.0025 })?;
    let mut sim = case.build::<D>(&solver)?;
    let mut probe = squeeze::PlateForceProbe {
        end_s: case.end_time,
        average_from_s: case.measure_from,
        ..Default::default()
    };
    let stats = drive(&mut sim, &mut probe, opts, &format!("squeeze {D}D"))?;
    let res = squeeze::evaluate::<D>(&probe, &case);
    let rows: Vec<Vec<f64>> = probe
        .series
        .iter()
        .map(|s| vec![s.t_s, s.gap_m, s.force, case.exact_force::<D>(s.gap_m)])
        .collect();
    let unit = if D == 2 { "n_per_m" } else { "n" };
    write_csv(
        opts.out_dir(),
        "plate_force.csv",
        &[
            "t_s".to_string(),
            "gap_m".to_string(),
            format!("force_{unit}"),
            format!("exact_force_{unit}"),
        ],
        &rows,
    )?;
    let per_m = |v: f64| (D == 2).then_some(v);
    let total = |v: f64| (D == 3).then_some(v);
    let summary = WithRun {
        summary: SqueezeSummary {
            case: "squeeze",
            dim: D,
            spacing_m: solver.spacing,
            half_width_m: case.half_width,
            gap_m: case.gap,
            viscosity_pa_s: case.viscosity,
            closing_speed_m_s: case.closing_speed,
            max_dt_s: sim.params().max_dt,
            ppe_density_weight: sim.params().ppe.density_weight,
            reynolds: res.reynolds,
            force_n_per_m: per_m(res.force),
            exact_force_n_per_m: per_m(res.exact_force),
            force_n: total(res.force),
            exact_force_n: total(res.exact_force),
            force_error_percent: res.force_error_percent,
            force_ratio_scatter_percent: res.force_ratio_scatter_percent,
            window_samples: res.samples,
        },
        run: RunSummary::new(&stats, sim.particles().len(), sim.steps()),
    };
    write_summary(opts.out_dir(), &summary)?;
    println!(
        "Squeeze {D}-D, l0 = {} m, {} particles, {} steps, {:.1} s wall, Re = {:.2e}",
        solver.spacing,
        sim.particles().len(),
        sim.steps(),
        stats.wall_time_s,
        res.reynolds
    );
    let unit = if D == 2 { "N/m" } else { "N" };
    println!(
        "  plate force {:.4} {unit}, exact {:.4} {unit} ({:+.2} %, scatter {:.2} %)",
        res.force, res.exact_force, res.force_error_percent, res.force_ratio_scatter_percent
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
    let (case, solver) = case_and_solver::<surface_mode::SurfaceModeConfig>(opts, 0.005)?;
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
