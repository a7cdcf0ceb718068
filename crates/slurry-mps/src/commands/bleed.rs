//! `slurry-mps bleed`: the JSCE F 522 bleeding test as a multi-component MPS model.

use crate::common::{
    load_config, progress, write_csv, write_summary, RunSummary, SimOpts, WithRun,
};
use anyhow::{bail, Context, Result};
use clap::Args;
use mps_core::SolverParams;
use serde::Serialize;
use slurry::bleed1d::{run as run_1d, ViscosityHistory};
use slurry::bleed_test::row_flux::row_params;
use slurry::bleed_test::{
    run_bleed, BleedOptions, BleedOutcome, BleedRunOptions, BleedSummary, BleedTestConfig, OneDTwin,
};
use slurry::bleeding_model::BleedingModelChoice;
use slurry::paper::paper;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `bleed`.
#[derive(Args)]
pub struct BleedArgs {
    #[command(flatten)]
    study: BleedOptions,
    /// Dimension: 2 (the paper's 50 × 200 mm cross-section) or 3 (a 50 × 50 mm square
    /// section, 200 mm deep).
    #[arg(long, default_value_t = 2)]
    dim: usize,
    /// Particle size l0 (mm, default 1: the paper's). Overrides --spacing.
    #[arg(long, value_name = "MM")]
    particle_size: Option<f64>,
    /// Run the four runs of the paper's Table 7 (Case-1/Case-2 × time-dependent/
    /// constant) with the other options as given, and the 1-D model beside them; print
    /// and write the comparison (--case and --viscosity are ignored).
    #[arg(long)]
    compare: bool,
    #[command(flatten)]
    sim: SimOpts,
}

/// The configuration of one run of `case` with `history`.
fn configure(
    a: &BleedArgs,
    file_case: Option<&BleedTestConfig>,
    case: &str,
    history: ViscosityHistory,
) -> Result<BleedTestConfig> {
    a.study
        .config(file_case, case, history)
        .with_context(|| format!("case '{case}'"))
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

/// The kinetics and profile CSV files of a run.
fn write_series(out: Option<&Path>, o: &BleedOutcome) -> Result<()> {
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
                b.height_m * 1e3,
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
    )
}

/// One run in `D` dimensions; writes its files and returns its summary.
fn one<const D: usize>(
    a: &BleedArgs,
    cfg: &BleedTestConfig,
    solver: &SolverParams,
    out: Option<&Path>,
) -> Result<WithRun<BleedSummary>> {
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
    let label = format!("bleed {D}D {} {}", cfg.case, cfg.history.name());
    let pb = progress(a.sim.quiet, &label);
    let (o, sim) = run_bleed::<D>(cfg, solver, &opts, &mut |f, info| {
        pb.set_position((f * 1000.0) as u64);
        if info.step % 20 == 0 {
            pb.set_message(format!("step {} ppe {} it", info.step, info.ppe_iterations));
        }
    })?;
    pb.finish_and_clear();
    let v = WithRun {
        summary: BleedSummary::new(
            cfg,
            &o,
            D,
            sim.time_s(),
            a.study.settling_diameter_um.is_some(),
        ),
        run: RunSummary::new(&o.stats, sim.particles().len(), sim.steps()),
    };
    write_series(out, &o)?;
    write_summary(out, &v)?;
    Ok(v)
}

fn dispatch(
    a: &BleedArgs,
    cfg: &BleedTestConfig,
    solver: &SolverParams,
    out: Option<&Path>,
) -> Result<WithRun<BleedSummary>> {
    match a.dim {
        2 => one::<2>(a, cfg, solver, out),
        3 => one::<3>(a, cfg, solver, out),
        d => bail!("--dim must be 2 or 3, got {d}"),
    }
}

/// The 1, 3, 6 and 12 h readings as text.
fn readings_text(m: &BTreeMap<String, f64>) -> String {
    ["1", "3", "6", "12"]
        .iter()
        .map(|h| m.get(*h).map_or("-".into(), |x| format!("{x:.2}")))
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
    if a.compare {
        return compare(&a, file.case.as_ref(), &solver);
    }
    let cfg = configure(&a, file.case.as_ref(), &a.study.case, a.study.viscosity)?;
    let v = dispatch(&a, &cfg, &solver, a.sim.out_dir())?;
    let s = &v.summary;
    println!(
        "bleeding test MPS {}D {} {}: Br = {:.2} % (one row = {:.2} %; deficit estimate {:.2} %), \
         1/3/6/12 h: {} %, cement bottom vs top {:+.1} %; {} particles, {} steps, {:.1} s wall",
        a.dim,
        cfg.case,
        cfg.history.name(),
        s.bleeding_rate_percent,
        s.bleeding_resolution_percent,
        s.bleeding_rate_deficit_percent,
        readings_text(&s.bleeding_percent_at_h),
        s.cement_bottom_vs_top_percent,
        v.run.particles,
        v.run.steps,
        v.run.wall_time_s,
    );
    if let Some(m) = paper().bleeding_measurement(&cfg.case) {
        println!(
            "measured (Table 6): {:.1} +- {:.1} %",
            m.bleeding_rate_percent, m.std_percent
        );
    }
    Ok(())
}

/// Summary of `--compare`.
#[derive(Serialize)]
struct CompareSummary {
    model: &'static str,
    compare: bool,
    runs: Vec<WithRun<BleedSummary>>,
    wall_time_s: f64,
}

/// Columns of compare.csv.
const COMPARE_HEADER: [&str; 9] = [
    "case",
    "time_dependent",
    "measured_percent",
    "paper_table7_percent",
    "mps_percent",
    "mps_deficit_percent",
    "mps_cement_bottom_vs_top_percent",
    "one_d_percent",
    "wall_time_s",
];

/// One run of `--compare` with its 1-D twin (same densities, diameter, lumping and
/// rheology source).
fn compare_one(
    a: &BleedArgs,
    file_case: Option<&BleedTestConfig>,
    solver: &SolverParams,
    case: &str,
    history: ViscosityHistory,
) -> Result<WithRun<BleedSummary>> {
    let cfg = configure(a, file_case, case, history)?;
    let sub: Option<PathBuf> = a
        .sim
        .out_dir()
        .map(|d| d.join(format!("{case}-{}", history.name())));
    let mut v = dispatch(a, &cfg, solver, sub.as_deref())?;
    let source = cfg.source()?;
    v.summary.one_d = Some(match cfg.bleeding_model {
        BleedingModelChoice::Kynch => {
            let p1 = cfg.one_d_twin();
            OneDTwin::new(&run_1d(&p1, source.as_ref())?, p1)
        }
        BleedingModelChoice::Consolidation => {
            let l0 = v.summary.particle_size_mm * 1e-3;
            let rows = (cfg.fill_height_m / l0).round() as usize;
            let p1 = row_params(
                case,
                (rows, l0),
                (cfg.age_at_start_s, cfg.duration_s),
                cfg.temperature_c,
            )?;
            OneDTwin::consolidation(&slurry::consolidation::run(&p1, source.as_ref())?, p1)
        }
    });
    Ok(v)
}

/// The table line and the CSV row of one `--compare` run.
fn compare_line(v: &WithRun<BleedSummary>) -> (String, Vec<f64>) {
    let s = &v.summary;
    let one_d = s.one_d.as_ref().expect("compare runs carry their 1-D twin");
    let f = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.2}"));
    let line = format!(
        "| {} | {} | {} | {} | {:.2} | {:.2} | {} | {:+.1} | {:.2} | {} | {:+.1} | {:.1} |",
        s.case,
        s.viscosity,
        s.measured.as_ref().map_or("-".into(), |m| format!(
            "{:.1} +- {:.1}",
            m.bleeding_rate_percent, m.std_percent
        )),
        f(s.paper_table7_percent),
        s.bleeding_rate_percent,
        s.bleeding_rate_deficit_percent,
        readings_text(&s.bleeding_percent_at_h),
        s.cement_bottom_vs_top_percent,
        one_d.bleeding_rate_percent,
        readings_text(&one_d.bleeding_percent_at_h),
        one_d.cement_bottom_vs_top_percent,
        v.run.wall_time_s,
    );
    let row = vec![
        if s.case == "Case-1" { 1.0 } else { 2.0 },
        if s.viscosity == ViscosityHistory::TimeDependent.name() {
            1.0
        } else {
            0.0
        },
        s.measured
            .as_ref()
            .map_or(f64::NAN, |m| m.bleeding_rate_percent),
        s.paper_table7_percent.unwrap_or(f64::NAN),
        s.bleeding_rate_percent,
        s.bleeding_rate_deficit_percent,
        s.cement_bottom_vs_top_percent,
        one_d.bleeding_rate_percent,
        v.run.wall_time_s,
    ];
    (line, row)
}

/// `--compare`: the four runs of Table 7 and their 1-D twins.
fn compare(
    a: &BleedArgs,
    file_case: Option<&BleedTestConfig>,
    solver: &SolverParams,
) -> Result<()> {
    let start = Instant::now();
    let mut runs = Vec::new();
    let mut rows = Vec::new();
    println!(
        "| case | rheology | measured | paper Table 7 | MPS Br % | MPS deficit % | MPS 1/3/6/12 h % | MPS cement bottom vs top % | 1-D Br % | 1-D 1/3/6/12 h % | 1-D cement % | wall s |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    for case in ["Case-1", "Case-2"] {
        for history in [ViscosityHistory::TimeDependent, ViscosityHistory::Constant] {
            let v = compare_one(a, file_case, solver, case, history)?;
            let (line, row) = compare_line(&v);
            println!("{line}");
            rows.push(row);
            runs.push(v);
        }
    }
    let out = a.sim.out_dir();
    write_csv(out, "compare.csv", &COMPARE_HEADER, &rows)?;
    let summary = CompareSummary {
        model: "mps",
        compare: true,
        runs,
        wall_time_s: start.elapsed().as_secs_f64(),
    };
    write_summary(out, &summary)?;
    println!("four runs in {:.1} s", start.elapsed().as_secs_f64());
    Ok(())
}
