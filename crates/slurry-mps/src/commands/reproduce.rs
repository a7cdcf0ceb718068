//! `slurry-mps reproduce`: the paper's whole study on its built-in data, as one report.
//!
//! The study runs in `slurry::study::reproduce` (mix design, forward flow runs with
//! Table 8, inverse analysis, ageing fits, working time, bleeding, the Fig. 10 snapshot);
//! this command renders its result as `report.md`, `report.html`, `figures/*.png|svg`,
//! the CSV tables and `summary.json` (every number of the report) in the output
//! directory. Forward runs are cached (`DIR/cache`), so a repeated call only re-renders.

use crate::commands::invert;
use crate::common::{bar_callback, progress};
use anyhow::{Context, Result};
use clap::Args;
use slurry::study::ReproduceOptions;
use slurry_report::reproduce::write_report;
use std::path::PathBuf;

/// Arguments of `reproduce`.
#[derive(Args)]
pub struct ReproduceArgs {
    #[command(flatten)]
    options: ReproduceOptions,
    /// Output directory (report.md, report.html, figures/, summary.json, cache/).
    #[arg(long, value_name = "DIR", default_value = "out/reproduce")]
    out: PathBuf,
    /// Forward-run cache directory (default: OUT/cache).
    #[arg(long, value_name = "DIR")]
    cache: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// Entry point.
pub fn run(a: ReproduceArgs) -> Result<()> {
    let dir = &a.out;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let cdir = invert::cache_dir(a.cache.as_deref(), Some(dir));
    let pb = progress(a.quiet, "reproduce");
    let r = slurry::study::reproduce::run(&a.options, &cdir, &bar_callback(&pb))?;
    pb.set_position(980);
    pb.set_message("report");
    write_report(dir, &a.options, &r)?;
    pb.finish_and_clear();
    println!(
        "reproduce: wrote {}/report.md, report.html, summary.json and figures/ in {:.0} s",
        dir.display(),
        r.wall_time_s
    );
    Ok(())
}
