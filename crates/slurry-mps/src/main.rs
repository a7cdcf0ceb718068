//! `slurry-mps`: command-line interface. Thin: parses options, builds cases from the core
//! and domain crates, shows progress, writes summaries.

mod commands;
mod common;

use clap::{Parser, Subcommand};

/// MPS simulation of cement–bentonite backfill slurries (and the solver's validation).
#[derive(Parser)]
#[command(name = "slurry-mps", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a validation case against its reference (analytic solution or experiment).
    Validate(commands::validate::ValidateArgs),
    /// Measure solver throughput (particle-steps per second) on fixed cases.
    Bench(commands::bench::BenchArgs),
    /// Mix design of a slurry: volumes, density, w/c, volume fractions.
    Mix(commands::mix::MixArgs),
}

fn main() {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Validate(a) => commands::validate::run(a),
        Command::Bench(a) => commands::bench::run(a),
        Command::Mix(a) => commands::mix::run(a),
    };
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}
