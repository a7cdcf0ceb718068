//! `slurry-mps bench`: throughput on fixed cases.

use crate::common::TimeSplit;
use anyhow::{bail, Result};
use clap::Args;
use mps_core::cases::dambreak::{front, DamBreakConfig};
use mps_core::runner::{run as run_sim, Probe, RunStats};
use mps_core::step_info::StepInfo;
use mps_core::{Simulation, SolverParams};
use serde::Serialize;
use serde_json::{json, Value};

/// Arguments of `bench`.
#[derive(Args)]
pub struct BenchArgs {
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
    /// Run only this case: dambreak2d-peer, dambreak2d-peer-tight, dambreak3d (the default
    /// set), or the paper-resolution flow tests flow3d-quarter / flow3d-full (2 mm
    /// particles, τy = 15 Pa, η = 1 Pa·s, run to the stop; about 5 / 20+ minutes, so
    /// only when named).
    #[arg(long, value_name = "NAME")]
    case: Option<String>,
    /// Steps per case (default: 400 for the peer case, 100 for 3-D).
    #[arg(long, value_name = "N")]
    steps: Option<u64>,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

struct Steps(u64);
impl<const D: usize> Probe<D> for Steps {
    fn record(&mut self, _: &Simulation<D>, _: &StepInfo) {}
    fn finished(&self, sim: &Simulation<D>) -> bool {
        sim.steps() >= self.0
    }
    fn progress(&self, sim: &Simulation<D>) -> f64 {
        sim.steps() as f64 / self.0 as f64
    }
    fn save(&self) -> Value {
        json!(self.0)
    }
    fn load(&mut self, v: &Value) -> Result<(), String> {
        self.0 = v.as_u64().ok_or("bad")?;
        Ok(())
    }
}

/// What every bench case reports.
#[derive(Serialize)]
struct BenchCore {
    case: String,
    particles: usize,
    steps: u64,
    wall_time_s: f64,
    particle_steps_per_s: f64,
    ppe_iterations_mean: f64,
    viscous_iterations_mean: f64,
    threads: usize,
    time_split_percent: TimeSplit,
}

impl BenchCore {
    fn new(name: &str, particles: usize, stats: &RunStats) -> Self {
        let t = &stats.timings;
        Self {
            case: name.to_string(),
            particles,
            steps: stats.steps,
            wall_time_s: stats.wall_time_s,
            particle_steps_per_s: particles as f64 * stats.steps as f64 / stats.wall_time_s,
            ppe_iterations_mean: stats.ppe_iterations_mean,
            viscous_iterations_mean: stats.viscous_iterations_mean,
            threads: rayon::current_num_threads(),
            time_split_percent: TimeSplit::percent(t),
        }
    }
}

/// A dam-break bench case.
#[derive(Serialize)]
struct DamBreakBench {
    #[serde(flatten)]
    core: BenchCore,
    ppe_rel_tol: f64,
    final_front_m: f64,
}

/// A flow-test bench case.
#[derive(Serialize)]
struct FlowBench {
    #[serde(flatten)]
    core: BenchCore,
    fluid_particles: usize,
    spread_mm: f64,
    stop_time_s: Option<f64>,
}

fn measure<const D: usize>(
    name: &str,
    mut sim: Simulation<D>,
    steps: u64,
    quiet: bool,
) -> Result<Value> {
    let mut probe = Steps(steps);
    let pb = crate::common::progress(quiet, name);
    let stats = run_sim(&mut sim, &mut probe, &Default::default(), &mut |f, _| {
        pb.set_position((f * 1000.0) as u64)
    })?;
    pb.finish_and_clear();
    Ok(serde_json::to_value(DamBreakBench {
        core: BenchCore::new(name, sim.particles().len(), &stats),
        ppe_rel_tol: sim.params().ppe.rel_tol,
        final_front_m: front(&sim),
    })?)
}

/// The peer case: MPS-Basic's 2-D dam break at l0 = 2.5 mm, fixed Δt = 1e-4 s.
pub fn peer_case(rel_tol: f64) -> Result<Simulation<2>> {
    let l0 = 0.0025;
    let mut p = SolverParams {
        spacing: l0,
        fixed_dt: Some(1e-4),
        gravity: Some(vec![0.0, -9.8]),
        ..Default::default()
    };
    p.ppe.rel_tol = rel_tol;
    Ok(DamBreakConfig::mps_basic_peer(l0).build::<2>(&p)?)
}

/// 3-D dam break with about 100,000 particles, fixed Δt = 2e-4 s.
pub fn case_3d() -> Result<Simulation<3>> {
    let l0 = 0.01;
    // 35 × 30 × 50 fluid particles in a 0.8 × 0.3 × 0.55 m tank with 2 wall + 1 dummy
    // layers (enough support for re = 2.1 l0): 100,110 particles.
    let cfg = DamBreakConfig {
        column_width: 0.35,
        column_height: 0.5,
        column_depth: 0.3,
        tank_length: 0.8,
        tank_height: 0.55,
        wall_layers: 2,
        dummy_layers: 1,
        ..Default::default()
    };
    let p = SolverParams {
        spacing: l0,
        fixed_dt: Some(2e-4),
        ..Default::default()
    };
    Ok(cfg.build::<3>(&p)?)
}

/// The paper-resolution flow test to its stop (2 mm particles).
fn flow_case(name: &str, full: bool, quiet: bool) -> Result<Value> {
    use slurry::flow_test::{run_flow, FlowTestConfig, Symmetry};
    let cfg = FlowTestConfig {
        rheology: slurry::rheology::RheologyParams::bingham(15.0, 1.0, 0.05),
        symmetry: if full {
            Symmetry::Full
        } else {
            Symmetry::Quarter
        },
        ..Default::default()
    };
    let params = SolverParams {
        spacing: 0.002,
        ..Default::default()
    };
    let pb = crate::common::progress(quiet, name);
    let out = run_flow::<3>(&cfg, &params, &Default::default(), &mut |f| {
        pb.set_position((f * 1000.0) as u64)
    })?;
    pb.finish_and_clear();
    let n = out.setup.fluid_particles + out.setup.wall_particles;
    Ok(serde_json::to_value(FlowBench {
        core: BenchCore::new(name, n, &out.stats),
        fluid_particles: out.setup.fluid_particles,
        spread_mm: out.result.spread_m * 1e3,
        stop_time_s: out.result.stop_time_s,
    })?)
}

/// Entry point.
pub fn run(a: BenchArgs) -> Result<()> {
    if let Some(n) = a.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()?;
    }
    let names = ["dambreak2d-peer", "dambreak2d-peer-tight", "dambreak3d"];
    let named_only = ["flow3d-quarter", "flow3d-full"];
    let selected: Vec<&str> = match &a.case {
        Some(c) if names.contains(&c.as_str()) || named_only.contains(&c.as_str()) => {
            vec![c.as_str()]
        }
        Some(c) => bail!(
            "unknown bench case `{c}`; known: {}, {}",
            names.join(", "),
            named_only.join(", ")
        ),
        None => names.to_vec(),
    };
    let mut out = serde_json::Map::new();
    for name in selected {
        let v = match name {
            "dambreak2d-peer" => measure(
                name,
                peer_case(SolverParams::default().ppe.rel_tol)?,
                a.steps.unwrap_or(400),
                a.quiet,
            )?,
            "dambreak2d-peer-tight" => {
                measure(name, peer_case(1e-10)?, a.steps.unwrap_or(400), a.quiet)?
            }
            "flow3d-quarter" => flow_case(name, false, a.quiet)?,
            "flow3d-full" => flow_case(name, true, a.quiet)?,
            _ => measure(name, case_3d()?, a.steps.unwrap_or(100), a.quiet)?,
        };
        if !a.json {
            println!(
                "{:<24} {:>8} particles {:>5} steps {:>8.2} s  {:>10.0} particle-steps/s  PPE {:>6.1} it  visc {:>5.1} it",
                name,
                v["particles"],
                v["steps"],
                v["wall_time_s"].as_f64().unwrap_or(0.0),
                v["particle_steps_per_s"].as_f64().unwrap_or(0.0),
                v["ppe_iterations_mean"].as_f64().unwrap_or(0.0),
                v["viscous_iterations_mean"].as_f64().unwrap_or(0.0),
            );
            println!("{:<24} time split %: {}", "", v["time_split_percent"]);
        }
        out.insert(name.to_string(), v);
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&Value::Object(out))?);
    }
    Ok(())
}
