//! `slurry-mps bleed-1d`: the fast 1-D (Kynch) model of the JSCE F 522 bleeding test
//! (the study is `slurry::study::{bleed1d_run, bleed1d_compare}`); this file writes its
//! series, summary and tables.

use crate::common::{write_csv, write_summary};
use anyhow::{Context, Result};
use clap::Args;
use slurry::mix::paper_case;
use slurry::study::{
    bleed1d_compare, bleed1d_run, Bleed1dComparison, Bleed1dOptions, Bleed1dRunSummary,
    Bleed1dSetup,
};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Arguments of `bleed-1d`.
#[derive(Args)]
pub struct Bleed1dArgs {
    #[command(flatten)]
    study: Bleed1dOptions,
    /// TOML file with a `[case]` table of slurry::bleed1d::Bleed1dParams fields (SI
    /// units: m, s, kg/m3; unknown fields are errors). --cells and
    /// --settling-diameter-um override it.
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Output directory: summary.json, bleeding_kinetics.csv (time_h,
    /// bleeding_percent), profile.csv (height_mm, cement, bentonite, water volume
    /// fractions).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Print nothing on success (the summary is still written with --out).
    #[arg(long)]
    quiet: bool,
    /// Run the four runs of the paper's Table 7 (Case-1 and Case-2, time-dependent and
    /// constant) and the ±30 % settling-diameter sensitivity of Case-1
    /// time-dependent, and print the comparison with the measurements and the paper
    /// (--case and --viscosity are ignored).
    #[arg(long)]
    compare: bool,
}

/// Read the `[case]` table of a config file, if any.
fn config_table(path: Option<&Path>) -> Result<Option<toml::Table>> {
    let Some(p) = path else { return Ok(None) };
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct File {
        case: Option<toml::Table>,
    }
    let text = std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
    let f: File = toml::from_str(&text).with_context(|| format!("in config {}", p.display()))?;
    Ok(f.case)
}

fn fmt_opt(x: Option<f64>) -> String {
    x.map_or("-".into(), |x| format!("{x:.2}"))
}

/// Entry point.
pub fn run(a: Bleed1dArgs) -> Result<()> {
    let table = config_table(a.config.as_deref())?;
    if let Some(o) = &a.out {
        std::fs::create_dir_all(o).with_context(|| format!("creating {}", o.display()))?;
    }
    if a.compare {
        let c = bleed1d_compare(&a.study, table.as_ref())?;
        write_summary(a.out.as_deref(), &c)?;
        if !a.quiet {
            print_comparison(&c);
        }
        return Ok(());
    }
    let case = paper_case(&a.study.case)?.name;
    let s = Bleed1dSetup::new(&case, &a.study, table.as_ref())?;
    let (r, v) = bleed1d_run(&case, a.study.viscosity, &s)?;
    let out = a.out.as_deref();
    let kinetics: Vec<Vec<f64>> = r
        .kinetics
        .iter()
        .map(|&(t, b)| vec![t / 3600.0, b])
        .collect();
    write_csv(
        out,
        "bleeding_kinetics.csv",
        &["time_h", "bleeding_percent"],
        &kinetics,
    )?;
    let profile: Vec<Vec<f64>> = r
        .profile
        .iter()
        .map(|p| vec![p.height_m * 1e3, p.cement, p.bentonite, p.water])
        .collect();
    write_csv(
        out,
        "profile.csv",
        &["height_mm", "cement", "bentonite", "water"],
        &profile,
    )?;
    write_summary(out, &v)?;
    if !a.quiet {
        print_run(&v, &r.readings);
    }
    Ok(())
}

fn print_run(v: &Bleed1dRunSummary, readings: &[(f64, f64)]) {
    println!(
        "{}, {} rheology, D = {:.1} um ({} cells):",
        v.case,
        v.viscosity,
        v.parameters.settling_diameter_m * 1e6,
        v.cells
    );
    let readings: Vec<String> = readings
        .iter()
        .map(|(h, b)| format!("{h} h {b:.2} %"))
        .collect();
    println!("  bleeding  {}", readings.join(", "));
    println!(
        "  Br(24 h) = {:.2} %  (measured {} ± {} %, paper Table 7 {} %)",
        v.bleeding_rate_percent,
        fmt_opt(v.measured.bleeding_rate_percent),
        fmt_opt(v.measured.std_percent),
        fmt_opt(v.paper_table7_percent)
    );
    println!(
        "  cement bottom vs top third {:+.1} % (measured {}), wall time {:.3} s",
        v.cement_bottom_vs_top_percent,
        fmt_opt(v.measured.cement_bottom_vs_top_percent),
        v.wall_time_s
    );
    println!(
        "  clear water last grew at {:.2} h; all unpacked solids held from {}",
        v.bleeding_last_growth_h,
        v.arrest_age_min
            .map_or("never".into(), |t| format!("age {t:.1} min"))
    );
}

/// The table line of one comparison run.
fn compare_line(v: &Bleed1dRunSummary) -> String {
    let m = &v.measured;
    let at = |h: &str| v.bleeding_percent_at_h.get(h).copied();
    let measured = match (m.bleeding_rate_percent, m.std_percent) {
        (Some(b), Some(s)) => format!("{b:.1}±{s:.1}"),
        _ => "-".into(),
    };
    format!(
        "{:<7} {:<15} {:>7.2} {:>9} {:>7} | {:>6} {:>6} {:>6} {:>6} | {:>+7.1} {:>6}",
        v.case,
        v.viscosity,
        v.bleeding_rate_percent,
        measured,
        fmt_opt(v.paper_table7_percent),
        fmt_opt(at("1")),
        fmt_opt(at("3")),
        fmt_opt(at("6")),
        fmt_opt(at("12")),
        v.cement_bottom_vs_top_percent,
        fmt_opt(m.cement_bottom_vs_top_percent),
    )
}

fn print_comparison(c: &Bleed1dComparison) {
    println!(
        "1-D bleeding model, D = {:.1} um ({})",
        c.settling_diameter_um.unwrap_or(0.0),
        c.settling_diameter_provenance
    );
    println!(
        "case    rheology        Br24h % measured paper7 | {:>6} {:>6} {:>6} {:>6} | cem b/t % meas",
        "1 h", "3 h", "6 h", "12 h"
    );
    for v in &c.runs {
        println!("{}", compare_line(v));
    }
    let sens: &BTreeMap<_, _> = &c.sensitivity_case1_time_dependent;
    for f in ["0.7", "1.3"] {
        if let Some(s) = sens.get(&format!("diameter_x{f}")) {
            println!(
                "D x {f}: Br = {:.2} % ({:+.0} % of {:.2} %)",
                s.bleeding_rate_percent, s.change_percent, c.sensitivity_base_percent
            );
        }
    }
    println!("(paper: +-30 % particle size -> +-20 % bleeding)");
}
