//! `slurry-mps validate <case>`: the solver against references produced by others.

use crate::common::{drive, load_config, write_csv, write_summary, RunSummary, SimOpts, WithRun};
use anyhow::{bail, Result};
use clap::{Args, Subcommand};
use mps_core::cases::{dambreak, hydrostatic, poiseuille};
use mps_core::SolverParams;
use serde::Serialize;

/// Arguments of `validate`.
#[derive(Args)]
pub struct ValidateArgs {
    #[command(subcommand)]
    case: Case,
}

#[derive(Subcommand)]
enum Case {
    /// Dam break (water column a × 2a) against Martin & Moyce (1952): surge front Z(T).
    Dambreak {
        /// Dimension (2 or 3).
        #[arg(long, default_value_t = 2)]
        dim: usize,
        #[command(flatten)]
        sim: SimOpts,
    },
    /// Water column at rest: pressure against ρ g (z_s − z), 2-D or 3-D.
    Hydrostatic {
        /// Dimension (2 or 3).
        #[arg(long, default_value_t = 2)]
        dim: usize,
        #[command(flatten)]
        sim: SimOpts,
    },
    /// Periodic plane Poiseuille flow of a bi-viscosity Bingham fluid vs the exact profile.
    Poiseuille {
        /// Ratio μ_y/η of unyielded to plastic viscosity (dimensionless, > 1).
        #[arg(long, value_name = "R")]
        viscosity_ratio: Option<f64>,
        /// Open-channel film: fluid from the wall up to a free surface at the channel
        /// axis, same exact profile in terms of depth (default: closed channel).
        #[arg(long)]
        film: bool,
        /// Channel half-width, or film depth with --film (mm, default 10).
        #[arg(long, value_name = "MM")]
        half_width: Option<f64>,
        #[command(flatten)]
        sim: SimOpts,
    },
    /// Newtonian column (μ = 8000 Pa·s) sinking under its own weight on a free-slip
    /// plate: top speed against Trouton's slender-limit ρ g H²/(2 T μ), T = 3 (3-D) or 4 (2-D).
    Trouton {
        /// Dimension (2 or 3).
        #[arg(long, default_value_t = 2)]
        dim: usize,
        #[command(flatten)]
        sim: SimOpts,
    },
    /// Surface mode a cos kx on a deep Newtonian layer (2-D, periodic, λ = 200 mm, μ =
    /// 500 Pa·s): decay rate against the root of Lamb's (1932) frequency equation,
    /// ρg/(2μk) = 0.312 1/s in the creeping limit. `[case]` keys: docs/validation.md §7e.
    SurfaceMode {
        #[command(flatten)]
        sim: SimOpts,
    },
    /// Newtonian block (μ = 1000 Pa·s, half-width 50 mm, gap 25 mm) squeezed at g = 0
    /// between free-slip plates closing at 25 mm/s (ε̇ = 1 1/s, Re = 6e-4): the plate
    /// force against the exact pure-extension 4 μ ε̇ · 2W (2-D, N/m) or 3 μ ε̇ (2W)² (3-D,
    /// N) at the instantaneous gap, over 0.005–0.02 s. Δt ≤ 5e-5 s and the PPE on its
    /// divergence source alone unless the config says otherwise (`[case] time_step`,
    /// `ppe_density_weight`). Default spacing 1.25 mm (2-D), 2.5 mm (3-D).
    Squeeze {
        /// Dimension (2 or 3).
        #[arg(long, default_value_t = 2)]
        dim: usize,
        #[command(flatten)]
        sim: SimOpts,
    },
}

/// One point of the dam-break front against Martin & Moyce.
#[derive(Serialize)]
struct FrontPoint {
    #[serde(rename = "T")]
    t: f64,
    #[serde(rename = "Z_measured")]
    z_measured: f64,
    #[serde(rename = "Z_simulated")]
    z_simulated: f64,
    error_percent: f64,
}

/// Summary of the dam break.
#[derive(Serialize)]
struct DamBreakSummary {
    case: &'static str,
    dim: usize,
    spacing_m: f64,
    column_width_m: f64,
    max_front_error_percent: f64,
    /// Literature time shift ΔT of the gate opening (dimensionless).
    #[serde(rename = "time_shift_T")]
    time_shift_t: f64,
    /// Front error with the simulation at T compared with the data at T + ΔT.
    max_front_error_shifted_percent: f64,
    /// Shift-free front speed dZ/dT over `front_speed_window_T` (None if too short).
    front_speed: Option<f64>,
    /// The same fit to Martin & Moyce's data.
    front_speed_reference: f64,
    #[serde(rename = "front_speed_window_T")]
    front_speed_window_t: (f64, f64),
    #[serde(rename = "compared_up_to_T")]
    compared_up_to_t: f64,
    comparison: Vec<FrontPoint>,
    final_front_m: Option<f64>,
}

/// Summary of the hydrostatic column.
#[derive(Serialize)]
struct HydrostaticSummary {
    case: &'static str,
    dim: usize,
    spacing_m: f64,
    pressure_error_percent: f64,
    wall_pressure_error_percent: f64,
    surface_level_m: f64,
    final_max_speed_m_s: f64,
    kinetic_energy_max_j: f64,
    kinetic_energy_final_j: f64,
}

/// Summary of the Bingham Poiseuille flow.
#[derive(Serialize)]
struct PoiseuilleSummary {
    case: &'static str,
    spacing_m: f64,
    viscosity_ratio: f64,
    film: bool,
    half_width_mm: f64,
    l2_error_percent: f64,
    l2_error_vs_ideal_bingham_percent: f64,
    cross_flow_ratio: f64,
    dt_mean_s: f64,
}

/// Entry point.
pub fn run(args: ValidateArgs) -> Result<()> {
    match args.case {
        Case::Dambreak { dim, sim } => match dim {
            2 => dam::<2>(&sim),
            3 => dam::<3>(&sim),
            _ => bail!("--dim must be 2 or 3, got {dim}"),
        },
        Case::Hydrostatic { dim, sim } => match dim {
            2 => hydro::<2>(&sim),
            3 => hydro::<3>(&sim),
            _ => bail!("--dim must be 2 or 3, got {dim}"),
        },
        Case::Poiseuille {
            viscosity_ratio,
            film,
            half_width,
            sim,
        } => pois(&sim, viscosity_ratio, film, half_width),
        Case::Trouton { dim, sim } => match dim {
            2 => super::validate_viscous::trouton::<2>(&sim),
            3 => super::validate_viscous::trouton::<3>(&sim),
            _ => bail!("--dim must be 2 or 3, got {dim}"),
        },
        Case::SurfaceMode { sim } => super::validate_viscous::surface_mode(&sim),
        Case::Squeeze { dim, sim } => match dim {
            2 => super::validate_viscous::squeeze::<2>(&sim),
            3 => super::validate_viscous::squeeze::<3>(&sim),
            _ => bail!("--dim must be 2 or 3, got {dim}"),
        },
    }
}

/// The case and solver settings of a validation run: the threads set, the `--config`
/// file read (the case's defaults and `default_spacing` (m) where it is silent), and
/// `--spacing` applied.
pub(super) fn case_and_solver<C: serde::de::DeserializeOwned + Default>(
    opts: &SimOpts,
    default_spacing: f64,
) -> Result<(C, SolverParams)> {
    opts.init_threads()?;
    let cfg = load_config::<C>(
        opts.config.as_deref(),
        SolverParams {
            spacing: default_spacing,
            ..Default::default()
        },
    )?;
    let mut solver = cfg.solver;
    if let Some(l0) = opts.spacing {
        solver.spacing = l0;
    }
    Ok((cfg.case, solver))
}

fn dam<const D: usize>(opts: &SimOpts) -> Result<()> {
    let (case, solver) =
        case_and_solver::<dambreak::DamBreakConfig>(opts, if D == 2 { 0.0025 } else { 0.01 })?;
    let mut sim = case.build::<D>(&solver)?;
    let g = mps_core::vecn::norm(&sim.gravity());
    let ts = case.time_scale(g);
    let mut probe = dambreak::FrontProbe {
        series: Vec::new(),
        end_s: case.end_t_dimensionless * ts,
    };
    let stats = drive(&mut sim, &mut probe, opts, &format!("dambreak {D}D"))?;
    let a = case.column_width;
    let cmp = dambreak::compare(&probe.series, a, g, case.compare_up_to_t);
    let shift = dambreak::LITERATURE_TIME_SHIFT;
    let shifted = dambreak::compare_shifted(&probe.series, a, g, case.compare_up_to_t, shift);
    let speed = dambreak::front_speed(&probe.series, a, g);
    let rows: Vec<Vec<f64>> = probe
        .series
        .iter()
        .map(|&(t, f)| vec![t, f, t / ts, f / a])
        .collect();
    write_csv(
        opts.out_dir(),
        "front.csv",
        &["t_s", "front_m", "T", "Z"],
        &rows,
    )?;
    let summary = WithRun {
        summary: DamBreakSummary {
            case: "dambreak",
            dim: D,
            spacing_m: solver.spacing,
            column_width_m: a,
            max_front_error_percent: cmp.max_front_error_percent,
            time_shift_t: shift,
            max_front_error_shifted_percent: shifted.max_front_error_percent,
            front_speed: speed,
            front_speed_reference: dambreak::front_speed_reference(),
            front_speed_window_t: dambreak::FRONT_SPEED_WINDOW,
            compared_up_to_t: case.compare_up_to_t,
            comparison: cmp
                .points
                .iter()
                .map(|p| FrontPoint {
                    t: p.0,
                    z_measured: p.1,
                    z_simulated: p.2,
                    error_percent: p.3,
                })
                .collect(),
            final_front_m: probe.series.last().map(|x| x.1),
        },
        run: RunSummary::new(&stats, sim.particles().len(), sim.steps()),
    };
    write_summary(opts.out_dir(), &summary)?;
    println!(
        "Dam break {D}-D, l0 = {} m, {} particles, {} steps, {:.1} s wall",
        solver.spacing,
        sim.particles().len(),
        sim.steps(),
        stats.wall_time_s
    );
    println!("  Martin & Moyce (1952), a = {a} m: surge front Z = z/a at T = t sqrt(2g/a)");
    println!(
        "  {:>6} {:>10} {:>10} {:>8}",
        "T", "Z exp", "Z MPS", "err %"
    );
    for p in &cmp.points {
        println!("  {:>6.3} {:>10.3} {:>10.3} {:>8.2}", p.0, p.1, p.2, p.3);
    }
    println!(
        "  max front error (T <= {}): {:.2} %",
        case.compare_up_to_t, cmp.max_front_error_percent
    );
    print_shift_and_speed(shifted.max_front_error_percent, speed);
    Ok(())
}

/// The dam break's shifted front error and front speed, as the console lines.
fn print_shift_and_speed(shifted_percent: f64, speed: Option<f64>) {
    let shift = dambreak::LITERATURE_TIME_SHIFT;
    println!(
        "  with the literature time shift dT = {shift} (simulation at T vs data at T + dT): {shifted_percent:.2} %"
    );
    let (t0, t1) = dambreak::FRONT_SPEED_WINDOW;
    println!(
        "  front speed dZ/dT over T = {t0}-{t1}: {} (Martin & Moyce {:.3})",
        speed.map_or("n/a".to_string(), |v| format!("{v:.3}")),
        dambreak::front_speed_reference()
    );
}

fn hydro<const D: usize>(opts: &SimOpts) -> Result<()> {
    let (case, solver) =
        case_and_solver::<hydrostatic::HydrostaticConfig>(opts, if D == 2 { 0.01 } else { 0.02 })?;
    let mut sim = case.build::<D>(&solver)?;
    let mut probe = hydrostatic::PressureProbe {
        end_s: case.end_time,
        average_from_s: case.end_time * (1.0 - case.average_fraction),
        ..Default::default()
    };
    let stats = drive(&mut sim, &mut probe, opts, &format!("hydrostatic {D}D"))?;
    let res = hydrostatic::evaluate(&sim, &probe, &case);
    let rows: Vec<Vec<f64>> = res.profile.iter().map(|p| vec![p.0, p.1, p.2]).collect();
    write_csv(
        opts.out_dir(),
        "pressure_profile.csv",
        &["depth_m", "pressure_pa", "exact_pa"],
        &rows,
    )?;
    let summary = WithRun {
        summary: HydrostaticSummary {
            case: "hydrostatic",
            dim: D,
            spacing_m: solver.spacing,
            pressure_error_percent: res.pressure_error_percent,
            wall_pressure_error_percent: res.wall_pressure_error_percent,
            surface_level_m: res.surface_level_m,
            final_max_speed_m_s: res.final_max_speed_m_s,
            kinetic_energy_max_j: res.kinetic_energy_max_j,
            kinetic_energy_final_j: res.kinetic_energy_final_j,
        },
        run: RunSummary::new(&stats, sim.particles().len(), sim.steps()),
    };
    write_summary(opts.out_dir(), &summary)?;
    println!(
        "Hydrostatic column {D}-D, l0 = {} m, {} particles, {} steps, {:.1} s wall",
        solver.spacing,
        sim.particles().len(),
        sim.steps(),
        stats.wall_time_s
    );
    println!(
        "  layer pressure error (depth >= {} H): {:.2} %",
        case.min_depth_fraction, res.pressure_error_percent
    );
    println!(
        "  bottom wall pressure error: {:.2} %",
        res.wall_pressure_error_percent
    );
    println!(
        "  final max speed {:.2e} m/s, kinetic energy max {:.3e} J -> final {:.3e} J",
        res.final_max_speed_m_s, res.kinetic_energy_max_j, res.kinetic_energy_final_j
    );
    Ok(())
}

fn pois(opts: &SimOpts, ratio: Option<f64>, film: bool, half_width_mm: Option<f64>) -> Result<()> {
    let (mut case, solver) = case_and_solver::<poiseuille::PoiseuilleConfig>(opts, 0.00025)?;
    if let Some(r) = ratio {
        case.viscosity_ratio = r;
    }
    if film {
        case.free_surface = true;
    }
    if let Some(w) = half_width_mm {
        case.half_width = w * 1e-3;
    }
    let mut sim = case.build(&solver)?;
    let mut probe = poiseuille::SteadyProbe {
        end_s: case.end_time,
    };
    let stats = drive(&mut sim, &mut probe, opts, "poiseuille")?;
    let res = poiseuille::evaluate(&sim, &case);
    let rows: Vec<Vec<f64>> = res.profile.iter().map(|p| vec![p.0, p.1, p.2]).collect();
    write_csv(
        opts.out_dir(),
        "profile.csv",
        &["y_m", "u_m_s", "exact_m_s"],
        &rows,
    )?;
    let dt_mean = case.end_time / sim.steps().max(1) as f64;
    let summary = WithRun {
        summary: PoiseuilleSummary {
            case: "poiseuille",
            spacing_m: solver.spacing,
            viscosity_ratio: case.viscosity_ratio,
            film: case.free_surface,
            half_width_mm: case.half_width * 1e3,
            l2_error_percent: res.l2_error_percent,
            l2_error_vs_ideal_bingham_percent: res.l2_error_vs_ideal_bingham_percent,
            cross_flow_ratio: res.cross_flow_ratio,
            dt_mean_s: dt_mean,
        },
        run: RunSummary::new(&stats, sim.particles().len(), sim.steps()),
    };
    write_summary(opts.out_dir(), &summary)?;
    println!(
        "Bingham Poiseuille, mu_y/eta = {}, l0 = {} m, {} steps (mean dt {:.3e} s), {:.1} s wall",
        case.viscosity_ratio,
        solver.spacing,
        sim.steps(),
        dt_mean,
        stats.wall_time_s
    );
    println!(
        "  L2 error vs exact bi-viscosity profile: {:.3} %",
        res.l2_error_percent
    );
    println!(
        "  L2 error vs ideal Bingham profile:      {:.3} %",
        res.l2_error_vs_ideal_bingham_percent
    );
    println!(
        "  mean viscous CG iterations per step: {:.1}",
        stats.viscous_iterations_mean
    );
    Ok(())
}
