//! `slurry-mps emulator`: build the flow-test design (in shards), merge shards, and
//! query the emulator. The library does the work (`slurry::emulator`); this file parses,
//! calls and writes.

use crate::common::{bar_callback, progress, write_summary};
use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use slurry::emulator::build::build_design;
use slurry::emulator::store::{DesignStore, EmulatorSpec};
use std::path::PathBuf;

/// Arguments of `emulator`.
#[derive(Args)]
pub struct EmulatorArgs {
    #[command(subcommand)]
    command: EmulatorCommand,
}

#[derive(Subcommand)]
enum EmulatorCommand {
    /// Run the design's MPS flow tests (or one shard of them) into DIR: design.toml,
    /// runs.csv, history.csv, costs.csv. Points already in DIR are skipped, and a killed
    /// run resumes from its checkpoint, so the same command continues a build.
    Build(BuildArgs),
    /// Join shard directories into one design directory (bit-identical to a build on one
    /// machine).
    Merge(MergeArgs),
    /// Predict the spread and stoppage time of a slurry from the emulator.
    Predict(super::emulator_predict::PredictArgs),
    /// The emulator's leave-one-out error over its design (loo.csv, summary.json).
    Loo(super::emulator_predict::LooArgs),
}

#[derive(Args)]
struct BuildArgs {
    /// Output (design) directory.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Run only shard K of N (1-based, round-robin over the design index), e.g. 2/3.
    #[arg(long, value_name = "K/N", default_value = "1/1")]
    shard: String,
    /// Number of design points (default: the spec's, 64). The design is nested: the
    /// first n points of a larger design are the design of n points.
    #[arg(long, value_name = "N")]
    points: Option<usize>,
    /// Particle size l0 (mm, default 2: the paper's).
    #[arg(long, value_name = "MM")]
    particle_size: Option<f64>,
    /// A TOML file with the whole spec (`[design]`, `particle_size_m`, `history_every_s`,
    /// `[flow]`: a new cylinder size or lift speed); the options above override it.
    #[arg(long, value_name = "FILE")]
    spec: Option<PathBuf>,
    /// Worker threads per run (default: all cores). Results do not depend on it; on a
    /// 2-core machine two single-thread shards side by side use it best.
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

#[derive(Args)]
struct MergeArgs {
    /// Shard directories to join.
    #[arg(required = true, value_name = "DIR")]
    shards: Vec<PathBuf>,
    /// Output directory (must not be one of the shards).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

/// Entry point.
pub fn run(a: EmulatorArgs) -> Result<()> {
    match a.command {
        EmulatorCommand::Build(b) => build(b),
        EmulatorCommand::Merge(m) => merge(m),
        EmulatorCommand::Predict(p) => super::emulator_predict::run(p),
        EmulatorCommand::Loo(l) => super::emulator_predict::loo(l),
    }
}

fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let (k, n) = s
        .split_once('/')
        .with_context(|| format!("--shard '{s}': expected K/N, e.g. 2/3"))?;
    let k: usize = k
        .trim()
        .parse()
        .with_context(|| format!("--shard '{s}': K"))?;
    let n: usize = n
        .trim()
        .parse()
        .with_context(|| format!("--shard '{s}': N"))?;
    if n == 0 || k == 0 || k > n {
        bail!("--shard '{s}': need 1 <= K <= N");
    }
    Ok((k, n))
}

fn spec_of(b: &BuildArgs) -> Result<EmulatorSpec> {
    let mut spec = match &b.spec {
        Some(p) => {
            let t =
                std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            toml::from_str(&t).with_context(|| format!("parsing {}", p.display()))?
        }
        None => EmulatorSpec::default(),
    };
    if let Some(n) = b.points {
        spec.design.points = n;
    }
    if let Some(mm) = b.particle_size {
        if !(mm > 0.0 && mm.is_finite()) {
            bail!("--particle-size {mm}: must be > 0 mm");
        }
        spec.particle_size_m = mm * 1e-3;
    }
    spec.design.validate()?;
    spec.flow.validate(spec.particle_size_m)?;
    Ok(spec)
}

fn build(b: BuildArgs) -> Result<()> {
    let shard = parse_shard(&b.shard)?;
    let spec = spec_of(&b)?;
    let threads = match b.threads {
        Some(0) => bail!("--threads must be >= 1"),
        Some(n) => {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build_global()
                .context("configuring threads")?;
            n
        }
        None => rayon::current_num_threads(),
    };
    let pb = progress(b.quiet, "emulator build");
    let cb = bar_callback(&pb);
    let summary = build_design(&spec, &b.out, shard, threads, &cb)?;
    pb.finish_and_clear();
    if !b.quiet {
        println!(
            "emulator build shard {}/{}: {} points, {} run now, {} already done; {} runs in {} ({:.0} s)",
            shard.0,
            shard.1,
            summary.shard_points,
            summary.run_now,
            summary.already_done,
            summary.runs_in_directory,
            b.out.display(),
            summary.wall_time_s
        );
    }
    Ok(())
}

fn merge(m: MergeArgs) -> Result<()> {
    if m.shards.iter().any(|s| s == &m.out) {
        bail!("--out {} is one of the shards", m.out.display());
    }
    let store = DesignStore::merge(&m.shards)?;
    store.write(&m.out)?;
    write_summary(
        Some(&m.out),
        &serde_json::json!({
            "shards": m.shards.len(),
            "runs": store.runs.len(),
            "design_points": store.spec.design.points,
        }),
    )?;
    println!(
        "emulator merge: {} shards, {} runs of {} design points → {}",
        m.shards.len(),
        store.runs.len(),
        store.spec.design.points,
        m.out.display()
    );
    Ok(())
}
