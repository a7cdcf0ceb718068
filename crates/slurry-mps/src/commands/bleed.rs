//! `slurry-mps bleed`: the JSCE F 522 bleeding test as a multi-component MPS model.

use crate::common::{
    load_config, merge, progress, stats_json, write_csv, write_summary, SimOpts, ViscosityArg,
};
use anyhow::{bail, Context, Result};
use clap::{Args, ValueEnum};
use mps_core::SolverParams;
use serde_json::{json, Value};
use slurry::bleed1d::{measured_cement_bottom_vs_top_percent, run as run_1d, ViscosityHistory};
use slurry::bleed_test::{
    run_bleed, BleedOutcome, BleedRunOptions, BleedTestConfig, DensityChoice,
};
use slurry::paper::paper;
use slurry::settling::DriftLaw;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Particle densities.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum DensityArg {
    /// The paper's scaled Table 4 values (1000 / 2849 / 1093 kg/m³).
    Table4,
    /// True densities from the specific gravities (1000 / 3140 / 2600 kg/m³).
    True,
}

/// How the two solid phases settle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum SolidsArg {
    /// Cement and bentonite settle as one floc of their volume-weighted mean density
    /// (as the 1-D model; default).
    Lumped,
    /// Each phase settles with its own density.
    Separate,
}

/// Arguments of `bleed`.
#[derive(Args)]
pub struct BleedArgs {
    /// Site temperature (°C, −10 to 60; default 20, the paper's): the rheology ages on
    /// the Arrhenius equivalent age (E_a 33.5 kJ/mol).
    #[arg(long, value_name = "C")]
    temperature: Option<f64>,
    /// Paper case (Case-1 or Case-2): its mix fractions (Table 3 convention) and its
    /// Table 8 rheology.
    #[arg(long, default_value = "Case-1", value_name = "NAME")]
    case: String,
    /// Rheology during the 24 h test.
    #[arg(long, value_enum, default_value = "time-dependent")]
    viscosity: ViscosityArg,
    /// Dimension: 2 (the paper's 50 × 200 mm cross-section) or 3 (a 50 × 50 mm square
    /// section, 200 mm deep).
    #[arg(long, default_value_t = 2)]
    dim: usize,
    /// Particle size l0 (mm, default 1: the paper's). Overrides --spacing.
    #[arg(long, value_name = "MM")]
    particle_size: Option<f64>,
    /// Time-scale factor S: physical seconds per simulated second (default 200000, so
    /// 24 h = 0.432 s simulated).
    #[arg(long, value_name = "S")]
    time_scale: Option<f64>,
    /// Seed of the phase assignment (default 1).
    #[arg(long, value_name = "N")]
    seed: Option<u64>,
    /// Particle densities (default table4).
    #[arg(long, value_enum)]
    densities: Option<DensityArg>,
    /// How cement and bentonite settle (default lumped, as the 1-D model).
    #[arg(long, value_enum)]
    solids: Option<SolidsArg>,
    /// Settling (floc) diameter of both solid phases in µm (default: calibrated on
    /// Case-1 time-dependent with the model's 1-D twin: 533.3 µm with Table 4
    /// densities, 469.4 µm with true densities).
    #[arg(long, value_name = "UM")]
    settling_diameter_um: Option<f64>,
    /// Test duration in hours (default 24).
    #[arg(long, value_name = "H")]
    duration_h: Option<f64>,
    /// Run the four runs of the paper's Table 7 (Case-1/Case-2 × time-dependent/
    /// constant) with the other options as given, and the 1-D model beside them; print
    /// and write the comparison (--case and --viscosity are ignored).
    #[arg(long)]
    compare: bool,
    #[command(flatten)]
    sim: SimOpts,
}

fn history_name(h: ViscosityHistory) -> &'static str {
    h.name()
}

/// Build the config of one run from the file, the case, the history and the flags.
fn configure(
    a: &BleedArgs,
    file_case: Option<&BleedTestConfig>,
    case: &str,
    history: ViscosityHistory,
) -> Result<BleedTestConfig> {
    let densities = match a.densities {
        Some(DensityArg::True) => DensityChoice::True,
        _ => DensityChoice::Table4,
    };
    let mut c = match file_case {
        Some(f) => BleedTestConfig {
            case: case.to_string(),
            history,
            ..f.clone()
        },
        None => BleedTestConfig::for_case(case, history, densities)
            .with_context(|| format!("case '{case}'"))?,
    };
    if let Some(s) = a.time_scale {
        c.time_scale = s;
    }
    if let Some(t) = a.temperature {
        c.temperature_c = Some(t);
    }
    if let Some(s) = a.seed {
        c.seed = s;
    }
    if let Some(d) = a.settling_diameter_um {
        c.cement_settling_diameter_m = d * 1e-6;
        c.bentonite_settling_diameter_m = d * 1e-6;
    }
    if let Some(h) = a.duration_h {
        c.duration_s = h * 3600.0;
    }
    if let Some(sol) = a.solids {
        c.lumped_solids = sol == SolidsArg::Lumped;
    }
    Ok(c)
}

fn solver_params(a: &BleedArgs, file: SolverParams) -> Result<SolverParams> {
    let mut s = file;
    if let Some(l0) = a.sim.spacing {
        s.spacing = l0;
    }
    if let Some(mm) = a.particle_size {
        if !(mm > 0.0 && mm.is_finite()) {
            bail!("--particle-size must be > 0 mm, got {mm}");
        }
        s.spacing = mm * 1e-3;
    }
    Ok(s)
}

/// One run in `D` dimensions; returns the summary.
fn one<const D: usize>(
    a: &BleedArgs,
    cfg: &BleedTestConfig,
    solver: &SolverParams,
    out: Option<&Path>,
) -> Result<(Value, BleedOutcome)> {
    if let Some(d) = out {
        std::fs::create_dir_all(d).with_context(|| format!("creating {}", d.display()))?;
    }
    if let Some(f) = a.sim.frames_every {
        if !(f > 0.0 && f.is_finite()) {
            bail!("--frames-every must be > 0 seconds, got {f}");
        }
        if out.is_none() {
            bail!("--frames-every needs --out DIR");
        }
    }
    let opts = BleedRunOptions {
        out_dir: out.map(Path::to_path_buf),
        frame_interval_phys_s: a.sim.frames_every.map(|f| f * cfg.time_scale),
        max_steps: a.sim.max_steps,
    };
    let label = format!("bleed {D}D {} {}", cfg.case, history_name(cfg.history));
    let pb = progress(a.sim.quiet, &label);
    let (o, sim) = run_bleed::<D>(cfg, solver, &opts, &mut |f, info| {
        pb.set_position((f * 1000.0) as u64);
        if info.step % 20 == 0 {
            pb.set_message(format!("step {} ppe {} it", info.step, info.ppe_iterations));
        }
    })?;
    pb.finish_and_clear();
    let r = &o.result;
    let at_h: serde_json::Map<String, Value> = o
        .readings
        .iter()
        .map(|(h, br)| (format!("{h}"), json!(br)))
        .collect();
    let measured = paper().bleeding_measurement(&cfg.case);
    let t7 = paper()
        .bleeding_simulated
        .iter()
        .find(|b| b.case == cfg.case)
        .map(|b| match cfg.history {
            ViscosityHistory::TimeDependent => b.time_dependent_percent,
            ViscosityHistory::Constant => b.constant_viscosity_percent,
        });
    let mm = |m: f64| m * 1e3;
    let mut v = json!({
        "model": "mps",
        "dim": D,
        "case": cfg.case,
        "viscosity": history_name(cfg.history),
        "bleeding_rate_percent": r.bleeding_percent,
        "bleeding_percent_at_h": at_h,
        "bleeding_rate_deficit_percent": r.deficit_percent,
        "cement_bottom_vs_top_percent": r.cement_bottom_vs_top_percent,
        "bleeding_layer_bins": r.layer_bins,
        "water_fraction_mean": r.mean_water_fraction,
        "water_fraction_std": r.std_water_fraction,
        "measured": measured.map(|m| json!({
            "bleeding_rate_percent": m.bleeding_rate_percent,
            "std_percent": m.std_percent,
            "cement_bottom_vs_top_percent": measured_cement_bottom_vs_top_percent(&cfg.case),
        })),
        "paper_table7_percent": t7,
        "particle_size_mm": mm(o.setup.spacing_m),
        "fluid_particles": o.setup.fluid_particles,
        "wall_particles": o.setup.wall_particles,
        "phase_counts_initial": o.setup.phase_counts,
        "phase_counts_final": o.final_phase_counts,
        "time_scale": cfg.time_scale,
        "simulated_time_s": sim.time_s(),
        "physical_time_h": o.physical_time_s / 3600.0,
        "swaps": o.swaps,
        "max_drift_step_fraction_of_l0": o.max_step_fraction,
        "arrest_age_min": o.arrest_age_s.map(|s| s / 60.0),
        "max_mixture_speed_m_s": o.max_mixture_speed_m_s,
        "max_mixture_displacement_mm": mm(o.max_mixture_displacement_m),
        "settling_diameter_um": [cfg.cement_settling_diameter_m * 1e6, cfg.bentonite_settling_diameter_m * 1e6],
        "settling_diameter_provenance": if a.settling_diameter_um.is_some() { "--settling-diameter-um" } else { "calibrated on Case-1 time-dependent (2.5 %) with the 1-D twin of this model for its density set (bleed1d::CALIBRATED_SETTLING_DIAMETER_TABLE4_M = 533.3 um for Table 4, CALIBRATED_SETTLING_DIAMETER_M = 469.4 um for true densities); the MPS runs are not calibrated themselves" },
        "drift": cfg.drift().describe(),
        "seed": cfg.seed,
        "temperature_c": cfg.temperature_c.unwrap_or(20.0),
        "parameters": serde_json::to_value(cfg)?,
    });
    merge(
        &mut v,
        stats_json(&o.stats, sim.particles().len(), sim.steps()),
    );
    let kin: Vec<Vec<f64>> = o.kinetics.iter().map(|&(t, b, d)| vec![t, b, d]).collect();
    write_csv(
        out,
        "bleeding_kinetics.csv",
        &["time_h", "bleeding_percent", "deficit_percent"],
        &kin,
    )?;
    let prof: Vec<Vec<f64>> = o
        .profile
        .iter()
        .map(|b| {
            vec![
                mm(b.height_m),
                b.water_fraction(),
                b.water as f64,
                b.cement as f64,
                b.bentonite as f64,
            ]
        })
        .collect();
    write_csv(
        out,
        "profile.csv",
        &[
            "height_mm",
            "water_fraction",
            "water",
            "cement",
            "bentonite",
        ],
        &prof,
    )?;
    write_summary(out, &v)?;
    Ok((v, o))
}

fn dispatch(
    a: &BleedArgs,
    cfg: &BleedTestConfig,
    solver: &SolverParams,
    out: Option<&Path>,
) -> Result<(Value, BleedOutcome)> {
    match a.dim {
        2 => one::<2>(a, cfg, solver, out),
        3 => one::<3>(a, cfg, solver, out),
        d => bail!("--dim must be 2 or 3, got {d}"),
    }
}

fn readings_text(v: &Value) -> String {
    ["1", "3", "6", "12"]
        .iter()
        .map(|h| {
            v["bleeding_percent_at_h"][h]
                .as_f64()
                .map_or("-".into(), |x| format!("{x:.2}"))
        })
        .collect::<Vec<_>>()
        .join(" / ")
}

/// Entry point.
pub fn run(a: BleedArgs) -> Result<()> {
    if a.sim.checkpoint_every.is_some() || a.sim.resume.is_some() {
        bail!("bleed does not support --checkpoint-every / --resume (a 24 h run takes about a minute)");
    }
    a.sim.init_threads()?;
    if !(a.dim == 2 || a.dim == 3) {
        bail!("--dim must be 2 or 3, got {}", a.dim);
    }
    let file = load_config::<Option<BleedTestConfig>>(
        a.sim.config.as_deref(),
        SolverParams {
            spacing: 0.001,
            ..Default::default()
        },
    )?;
    let solver = solver_params(&a, file.solver.clone())?;
    let out = a.sim.out_dir();
    if !a.compare {
        let history: ViscosityHistory = a.viscosity.into();
        let cfg = configure(&a, file.case.as_ref(), &a.case, history)?;
        let (v, _) = dispatch(&a, &cfg, &solver, out)?;
        println!(
            "bleeding test MPS {}D {} {}: Br = {:.2} % (deficit estimate {:.2} %), 1/3/6/12 h: {} %, \
             cement bottom vs top {:+.1} %; {} particles, {} steps, {:.1} s wall",
            a.dim,
            cfg.case,
            history_name(cfg.history),
            v["bleeding_rate_percent"].as_f64().unwrap_or(f64::NAN),
            v["bleeding_rate_deficit_percent"].as_f64().unwrap_or(f64::NAN),
            readings_text(&v),
            v["cement_bottom_vs_top_percent"].as_f64().unwrap_or(f64::NAN),
            v["particles"],
            v["steps"],
            v["wall_time_s"].as_f64().unwrap_or(f64::NAN),
        );
        if let Some(m) = paper().bleeding_measurement(&cfg.case) {
            println!(
                "measured (Table 6): {:.1} +- {:.1} %",
                m.bleeding_rate_percent, m.std_percent
            );
        }
        return Ok(());
    }
    // The four runs.
    let start = Instant::now();
    let mut runs = Vec::new();
    let mut rows = Vec::new();
    println!(
        "| case | rheology | measured | paper Table 7 | MPS Br % | MPS deficit % | MPS 1/3/6/12 h % | MPS cement bottom vs top % | 1-D Br % | 1-D 1/3/6/12 h % | 1-D cement % | wall s |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    for case in ["Case-1", "Case-2"] {
        for history in [ViscosityHistory::TimeDependent, ViscosityHistory::Constant] {
            let cfg = configure(&a, file.case.as_ref(), case, history)?;
            let sub: Option<PathBuf> = out.map(|d| d.join(format!("{case}-{}", history.name())));
            let (mut v, _) = dispatch(&a, &cfg, &solver, sub.as_deref())?;
            // The 1-D twin: same densities, diameter, lumping and rheology source.
            let p1 = cfg.one_d_twin();
            let r1 = run_1d(&p1, cfg.source()?.as_ref())?;
            let measured = paper().bleeding_measurement(case);
            let t7 = v["paper_table7_percent"].as_f64();
            let at_h: serde_json::Map<String, Value> = r1
                .readings
                .iter()
                .map(|&(h, b)| (format!("{h}"), json!(b)))
                .collect();
            v["one_d"] = json!({
                "bleeding_rate_percent": r1.bleeding_rate_percent,
                "bleeding_percent_at_h": at_h,
                "cement_bottom_vs_top_percent": r1.cement_bottom_vs_top_percent,
                "arrest_age_min": r1.arrest_age_s.map(|s| s / 60.0),
                "parameters": serde_json::to_value(&p1)?,
            });
            let f = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.2}"));
            println!(
                "| {case} | {} | {} | {} | {:.2} | {:.2} | {} | {:+.1} | {:.2} | {} | {:+.1} | {:.1} |",
                history.name(),
                measured.map_or("-".into(), |m| format!(
                    "{:.1} +- {:.1}",
                    m.bleeding_rate_percent, m.std_percent
                )),
                f(t7),
                v["bleeding_rate_percent"].as_f64().unwrap_or(f64::NAN),
                v["bleeding_rate_deficit_percent"]
                    .as_f64()
                    .unwrap_or(f64::NAN),
                readings_text(&v),
                v["cement_bottom_vs_top_percent"]
                    .as_f64()
                    .unwrap_or(f64::NAN),
                r1.bleeding_rate_percent,
                readings_text(&v["one_d"]),
                r1.cement_bottom_vs_top_percent,
                v["wall_time_s"].as_f64().unwrap_or(f64::NAN),
            );
            rows.push(vec![
                if case == "Case-1" { 1.0 } else { 2.0 },
                if history == ViscosityHistory::TimeDependent {
                    1.0
                } else {
                    0.0
                },
                measured.map_or(f64::NAN, |m| m.bleeding_rate_percent),
                t7.unwrap_or(f64::NAN),
                v["bleeding_rate_percent"].as_f64().unwrap_or(f64::NAN),
                v["bleeding_rate_deficit_percent"]
                    .as_f64()
                    .unwrap_or(f64::NAN),
                v["cement_bottom_vs_top_percent"]
                    .as_f64()
                    .unwrap_or(f64::NAN),
                r1.bleeding_rate_percent,
                v["wall_time_s"].as_f64().unwrap_or(f64::NAN),
            ]);
            runs.push(v);
        }
    }
    write_csv(
        out,
        "compare.csv",
        &[
            "case",
            "time_dependent",
            "measured_percent",
            "paper_table7_percent",
            "mps_percent",
            "mps_deficit_percent",
            "mps_cement_bottom_vs_top_percent",
            "one_d_percent",
            "wall_time_s",
        ],
        &rows,
    )?;
    let summary = json!({
        "model": "mps",
        "compare": true,
        "runs": runs,
        "wall_time_s": start.elapsed().as_secs_f64(),
    });
    write_summary(out, &summary)?;
    println!("four runs in {:.1} s", start.elapsed().as_secs_f64());
    Ok(())
}
