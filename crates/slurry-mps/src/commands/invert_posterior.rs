//! `slurry-mps invert` on the emulator (the default): the posterior of (τy, η) per
//! measured age (`slurry::study::posterior_inversion`), its table, figures and the
//! optional MPS check at the posterior medians.

use anyhow::Result;
use slurry::inverse::Target;
use slurry::study::posterior_inversion::{
    run as run_posterior, PosteriorInversion, PosteriorInversionOptions,
};
use slurry::study::{verify_at_medians, VerifyRow};
use slurry_report::posterior::write_posterior;
use std::path::Path;

/// Run the posterior inversion of `targets`, write DIR, print the table.
pub fn run(
    targets: &[Target],
    source: &str,
    opts: &PosteriorInversionOptions,
    design: Option<&Path>,
    verify_l0_mm: Option<f64>,
    out: Option<&Path>,
) -> Result<PosteriorInversion> {
    opts.validate().map_err(anyhow::Error::msg)?;
    let (emulator, esrc) = super::emulator_predict::load_emulator(design)?;
    let r = run_posterior(targets, source, &emulator, &esrc, opts);
    let verify = match verify_l0_mm {
        Some(l0) => verify_at_medians(&r, l0),
        None => Vec::new(),
    };
    print_table(&r, &verify);
    if let Some(dir) = out {
        write_posterior(dir, &r, &verify)?;
    }
    Ok(r)
}

fn fmt_ci(ci: Option<[f64; 2]>) -> String {
    ci.map_or("-".into(), |[a, b]| format!("{a:.3}–{b:.3}"))
}

fn print_table(r: &PosteriorInversion, verify: &[VerifyRow]) {
    println!(
        "inverse analysis on the emulator ({}, {} mm, {} runs, {} censored; {}):",
        r.emulator.source,
        r.emulator.particle_size_mm,
        r.emulator.runs,
        r.emulator.censored_runs,
        r.source
    );
    println!(
        "{:<8} {:>5} {:>8} {:>9} {:>17} {:>9} {:>17} {:>6} {:>9}  {:>12}",
        "case",
        "age",
        "meas mm",
        "tau_y Pa",
        "90% CI",
        "eta Pa.s",
        "90% CI",
        "eta?",
        "fwd mm",
        "Table 8"
    );
    for e in &r.entries {
        if let Some(err) = &e.error {
            println!("{:<8} {:>5} failed: {err}", e.case, e.age_min);
            continue;
        }
        let t8 = e.table8.as_ref().map_or("-".into(), |t| {
            format!(
                "{} / {} → {}",
                t.yield_stress_pa,
                t.plastic_viscosity_pa_s,
                t.spread_mm
                    .map_or("out of range".into(), |s| format!("{s:.0} mm"))
            )
        });
        println!(
            "{:<8} {:>5} {:>8.1} {:>9.3} {:>17} {:>9.3} {:>17} {:>6} {:>9.1}  {}",
            e.case,
            e.age_min,
            e.spread_measured_mm,
            e.yield_stress_pa.unwrap_or(f64::NAN),
            fmt_ci(e.yield_stress_ci90_pa),
            e.plastic_viscosity_pa_s.unwrap_or(f64::NAN),
            fmt_ci(e.plastic_viscosity_ci90_pa_s),
            if e.plastic_viscosity_identified == Some(true) {
                "yes"
            } else {
                "no"
            },
            e.spread_at_median_mm.unwrap_or(f64::NAN),
            t8
        );
    }
    for a in &r.ageing {
        println!(
            "{}: yield stress {} with age where the spread falls ({:?} Pa at {:?} min)",
            a.case,
            if a.yield_stress_rises_where_spread_falls {
                "rises"
            } else {
                "does NOT rise"
            },
            a.yield_stress_pa
                .iter()
                .map(|v| (v * 100.0).round() / 100.0)
                .collect::<Vec<_>>(),
            a.ages_min
        );
    }
    for v in verify {
        println!(
            "verify {} {} min at the median ({:.3} Pa, {:.3} Pa·s), {} mm MPS: spread {} mm (emulator {:.1}), stop {} s (emulator {})",
            v.case,
            v.age_min,
            v.yield_stress_pa,
            v.plastic_viscosity_pa_s,
            v.particle_size_mm,
            v.mps_spread_mm.map_or("failed".into(), |s| format!("{s:.1}")),
            v.emulator_spread_mm,
            v.mps_stop_time_s.map_or("-".into(), |s| format!("{s:.3}")),
            v.emulator_stop_time_s.map_or("-".into(), |s| format!("{s:.3}")),
        );
    }
    println!("wall time {:.2} s", r.wall_time_s);
}
