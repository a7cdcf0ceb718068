//! Options and helpers shared by the simulation commands.

use anyhow::{Context, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
pub use mps_core::run_summary::{RunSummary, TimeSplit, WithRun};
use mps_core::runner::{run as run_sim, Probe, RunOptions, RunStats};
use mps_core::step_info::StepInfo;
use mps_core::Simulation;
use serde::de::DeserializeOwned;
pub use slurry_report::write_summary;
use std::path::{Path, PathBuf};

/// Options every simulation command accepts.
#[derive(Args, Clone, Debug)]
pub struct SimOpts {
    /// Output directory: summary.json, CSV series, frames/ (VTU + .pvd), checkpoint.bin.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// TOML config with optional `[solver]` and `[case]` tables (unknown fields are errors).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Particle spacing l0 in metres (overrides the config).
    #[arg(long, value_name = "M")]
    pub spacing: Option<f64>,
    /// Write a VTU frame every S seconds of simulated time (needs --out).
    #[arg(long, value_name = "S")]
    pub frames_every: Option<f64>,
    /// Write checkpoint.bin every N steps (needs --out).
    #[arg(long, value_name = "N")]
    pub checkpoint_every: Option<u64>,
    /// Continue a killed run from DIR/checkpoint.bin, writing on into DIR (same case
    /// options as the first run; --out may be omitted or must name the same DIR).
    #[arg(long, value_name = "DIR")]
    pub resume: Option<PathBuf>,
    /// Stop after N steps of this invocation (for testing restarts).
    #[arg(long, value_name = "N")]
    pub max_steps: Option<u64>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

impl SimOpts {
    /// Runner options.
    pub fn run_options(&self) -> Result<RunOptions> {
        if let (Some(r), Some(o)) = (&self.resume, &self.out) {
            if r != o {
                anyhow::bail!(
                    "--resume {} and --out {} name different directories",
                    r.display(),
                    o.display()
                );
            }
        }
        if self.out_dir().is_none()
            && (self.frames_every.is_some() || self.checkpoint_every.is_some())
        {
            anyhow::bail!("--frames-every and --checkpoint-every need --out DIR");
        }
        if let Some(f) = self.frames_every {
            if !(f > 0.0 && f.is_finite()) {
                anyhow::bail!("--frames-every must be > 0 seconds, got {f}");
            }
        }
        if let Some(d) = self.out_dir() {
            std::fs::create_dir_all(d).with_context(|| format!("creating {}", d.display()))?;
        }
        Ok(RunOptions {
            out_dir: self.out_dir().map(Path::to_path_buf),
            frame_interval_s: self.frames_every,
            checkpoint_interval: self.checkpoint_every,
            max_steps: self.max_steps,
            resume: self.resume.is_some(),
        })
    }

    /// The output directory: --out, or the --resume directory.
    pub fn out_dir(&self) -> Option<&Path> {
        self.out.as_deref().or(self.resume.as_deref())
    }

    /// Install the rayon thread pool.
    pub fn init_threads(&self) -> Result<()> {
        if let Some(n) = self.threads {
            if n == 0 {
                anyhow::bail!("--threads must be >= 1");
            }
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build_global()
                .context("configuring threads")?;
        }
        Ok(())
    }
}

/// A config file: `[solver]` (mps_core::SolverParams) and `[case]` (case-specific).
#[derive(serde::Deserialize, Default)]
#[serde(
    deny_unknown_fields,
    bound(deserialize = "C: DeserializeOwned + Default")
)]
pub struct ConfigFile<C> {
    /// Solver parameters.
    #[serde(default)]
    pub solver: mps_core::SolverParams,
    /// Case parameters.
    #[serde(default)]
    pub case: C,
}

/// Load a config file, or defaults (with `default_solver`) if none is given.
pub fn load_config<C: DeserializeOwned + Default>(
    path: Option<&Path>,
    default_solver: mps_core::SolverParams,
) -> Result<ConfigFile<C>> {
    match path {
        None => Ok(ConfigFile {
            solver: default_solver,
            case: C::default(),
        }),
        Some(p) => {
            let text =
                std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            let mut cfg: ConfigFile<C> =
                toml::from_str(&text).with_context(|| format!("in config {}", p.display()))?;
            // A config that does not set the spacing keeps the command's default for it.
            let raw: toml::Value = toml::from_str(&text)?;
            if raw.get("solver").and_then(|s| s.get("spacing")).is_none() {
                cfg.solver.spacing = default_solver.spacing;
            }
            Ok(cfg)
        }
    }
}

/// A progress bar on stderr (hidden with --quiet).
pub fn progress(quiet: bool, label: &str) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(1000);
    pb.set_style(
        ProgressStyle::with_template("{prefix} [{elapsed_precise}] {wide_bar} {percent:>3}% {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    pb.set_prefix(label.to_string());
    pb
}

/// Write a CSV file atomically, if --out was given.
pub fn write_csv<H: AsRef<str>>(
    out: Option<&Path>,
    name: &str,
    header: &[H],
    rows: &[Vec<f64>],
) -> Result<()> {
    if let Some(d) = out {
        let h: Vec<&str> = header.iter().map(AsRef::as_ref).collect();
        let mut t = mps_core::io::CsvTable::new(&h);
        for r in rows {
            t.push(r.clone());
        }
        let path = d.join(name);
        t.write(&path)
            .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}

/// Run with a progress bar.
pub fn drive<const D: usize>(
    sim: &mut Simulation<D>,
    probe: &mut dyn Probe<D>,
    opts: &SimOpts,
    label: &str,
) -> Result<RunStats> {
    let ro = opts.run_options()?;
    let pb = progress(opts.quiet, label);
    let stats = run_sim(sim, probe, &ro, &mut step_callback(&pb))?;
    pb.finish_and_clear();
    Ok(stats)
}

/// A runner step callback that drives `pb`: the probe's progress, and every 20 steps the
/// step, time and pressure iterations.
pub fn step_callback(pb: &ProgressBar) -> impl FnMut(f64, &StepInfo) + '_ {
    move |f, info| {
        pb.set_position((f * 1000.0) as u64);
        if info.step % 20 == 0 {
            pb.set_message(format!(
                "step {} t={:.4}s ppe {} it",
                info.step, info.time_s, info.ppe_iterations
            ));
        }
    }
}

/// A study progress callback that drives `pb` (position in per mille of the bar's 1000).
pub fn bar_callback(pb: &ProgressBar) -> impl Fn(slurry::study::ProgressEvent) + Sync + '_ {
    move |e| {
        pb.set_position((e.fraction.clamp(0.0, 1.0) * 1000.0).round() as u64);
        pb.set_message(e.message);
    }
}
