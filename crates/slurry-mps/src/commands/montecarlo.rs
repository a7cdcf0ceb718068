//! `slurry-mps montecarlo`: seeded Monte Carlo of Case-1 vs Case-2 through the fast
//! models (1-D bleeding, analytic thin-layer flow spread, working time).

use crate::common::{write_csv, write_summary};
use anyhow::{bail, Context, Result};
use clap::Args;
use serde_json::{json, Value};
use slurry::flow_test::FlowTestConfig;
use slurry::inverse::{FlowModel, MpsFlowModel};
use slurry::rheology::AgeingSource;
use slurry::temperature::{
    check_temperature_c, ActivationEnergy, Arrhenius, AtTemperature, EquivalentAge,
    REFERENCE_TEMPERATURE_C,
};
use slurry::uncertainty::{
    analytic_spread_mm, bleeding_diameter_exponent, normal_cdf, run_monte_carlo, stats, CaseModel,
    MonteCarloRun, Scaled, Stats, UncertaintySpec,
};
use slurry_plot::plot::{Figure, Histogram};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Default 1-D resolution of the Monte Carlo (cells over the 200 mm fill height).
pub const DEFAULT_MC_CELLS: usize = 250;

/// Uncertainty options shared by `montecarlo` and `assess`.
#[derive(Args, Clone, Debug)]
pub struct UncertaintyArgs {
    /// Relative standard deviation of the inverse-analysis yield stress (percent;
    /// default 20, the paper's ±20 % of §5.5 read as one standard deviation).
    #[arg(long, value_name = "PCT", default_value_t = 20.0)]
    pub tau_y_std: f64,
    /// Relative standard deviation of the plastic viscosity (percent; default 20).
    #[arg(long, value_name = "PCT", default_value_t = 20.0)]
    pub eta_std: f64,
    /// Relative standard deviation of the critical shear rate (percent; default 50).
    #[arg(long, value_name = "PCT", default_value_t = 50.0)]
    pub gamma_c_std: f64,
    /// Relative standard deviation of the settling (floc) diameter, model-form part
    /// (percent; default 30, the paper's particle-size range).
    #[arg(long, value_name = "PCT", default_value_t = 30.0)]
    pub diameter_std: f64,
    /// Draw the settling-diameter factor independently per case (default: one factor
    /// for all cases of a sample, D being one model constant).
    #[arg(long)]
    pub independent_diameters: bool,
    /// Standard deviation of a spread measurement (mm; default 5, assumed: the paper
    /// states none). It enters the inverted yield stress as (1 + ε/F)^-5.
    #[arg(long, value_name = "MM", default_value_t = 5.0)]
    pub spread_std: f64,
    /// Standard deviation of the temperature around its mean (°C; default 2, the
    /// paper's 20 ± 2 °C).
    #[arg(long, value_name = "C", default_value_t = 2.0)]
    pub temperature_std: f64,
    /// Constant activation energy E_a (kJ/mol, >= 0). Default: Freiesleben Hansen &
    /// Pedersen, 33.5 kJ/mol at T >= 20 °C and 33.5 + 1.47 (20 - T) below.
    #[arg(long, value_name = "KJ_MOL", allow_negative_numbers = true)]
    pub activation_energy: Option<f64>,
    /// Workability threshold on the spread (mm; default 180).
    #[arg(long, value_name = "MM", default_value_t = 180.0)]
    pub threshold: f64,
    /// Cells of the 1-D bleeding model (default 250: 2.479 % vs 2.500 % at 1000 cells
    /// for Case-1, docs/engineering-answers.md).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MC_CELLS)]
    pub cells: usize,
}

impl UncertaintyArgs {
    /// The Arrhenius law of the options.
    pub fn arrhenius(&self) -> Result<Arrhenius> {
        let act = match self.activation_energy {
            None => ActivationEnergy::FreieslebenHansenPedersen,
            Some(kj) => ActivationEnergy::constant(kj * 1000.0)?,
        };
        Ok(Arrhenius::new(act, REFERENCE_TEMPERATURE_C)?)
    }

    /// The spec (diameter exponent still to be set), for mean temperature `t_c` (°C).
    pub fn spec(&self, t_c: f64) -> Result<UncertaintySpec> {
        check_temperature_c("temperature", t_c)?;
        if !(self.temperature_std.is_finite() && self.temperature_std >= 0.0) {
            bail!(
                "--temperature-std = {} °C: must be >= 0",
                self.temperature_std
            );
        }
        let s = UncertaintySpec {
            tau_y_rel_std: self.tau_y_std / 100.0,
            eta_rel_std: self.eta_std / 100.0,
            gamma_c_rel_std: self.gamma_c_std / 100.0,
            diameter_rel_std: self.diameter_std / 100.0,
            diameter_common: !self.independent_diameters,
            spread_std_mm: self.spread_std,
            temperature_mean_c: t_c,
            temperature_std_c: self.temperature_std,
            arrhenius: self.arrhenius()?,
            threshold_mm: self.threshold,
            ..UncertaintySpec::default()
        };
        s.validate()?;
        if self.cells < 10 {
            bail!("--cells = {}: must be >= 10", self.cells);
        }
        Ok(s)
    }
}

/// Arguments of `montecarlo`.
#[derive(Args)]
pub struct MonteCarloArgs {
    /// Number of samples (>= 1; 10 000 take a few seconds).
    #[arg(long, value_name = "N", default_value_t = 10_000)]
    samples: u64,
    /// Seed of the sampler; the same seed gives the same samples on any thread count.
    #[arg(long, value_name = "S", default_value_t = 1)]
    seed: u64,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Mean temperature of the scenarios (°C, -10 to 60; default 20).
    #[arg(
        long,
        value_name = "C",
        default_value_t = 20.0,
        allow_negative_numbers = true
    )]
    temperature: f64,
    #[command(flatten)]
    unc: UncertaintyArgs,
    /// Check the analytic flow model of the first K samples against the 3-D MPS flow
    /// test (coarse, --spot-particle-size) at --spot-age (default 0 checks).
    #[arg(long, value_name = "K", default_value_t = 0)]
    mps_spot_checks: usize,
    /// Particle size of the MPS spot checks (mm; default 6).
    #[arg(long, value_name = "MM", default_value_t = 6.0)]
    spot_particle_size: f64,
    /// Age of the MPS spot checks (min; default 60, where the pancakes are thickest).
    #[arg(long, value_name = "MIN", default_value_t = 60.0)]
    spot_age: f64,
    /// Histogram bins (default 40).
    #[arg(long, value_name = "N", default_value_t = 40)]
    bins: usize,
    /// Output directory: summary.json, samples.csv, histogram plots (PNG + SVG).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Print nothing on success.
    #[arg(long)]
    quiet: bool,
}

/// Statistics as JSON: mean, std, min, max and percentiles keyed "p2.5", "p50", ….
pub fn stats_json(s: &Stats) -> Value {
    let mut m = serde_json::Map::new();
    m.insert("mean".into(), json!(finite(s.mean)));
    m.insert("std".into(), json!(finite(s.std)));
    m.insert("min".into(), json!(finite(s.min)));
    m.insert("max".into(), json!(finite(s.max)));
    for (q, v) in &s.percentiles {
        m.insert(format!("p{q}"), json!(finite(*v)));
    }
    Value::Object(m)
}

/// A finite number or null (JSON has no infinity).
fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// Per-case summary of a run.
pub fn case_json(run: &MonteCarloRun, k: usize, name: &str, threshold_mm: f64) -> Value {
    let b = run.bleeding(k);
    let w = run.working_time(k);
    let s = run.spread(k);
    let beyond = w.iter().filter(|x| !x.is_finite()).count();
    json!({
        "case": name,
        "bleeding_percent": stats_json(&stats(&b)),
        "working_time_min": stats_json(&stats(&w)),
        "working_time_beyond_horizon_samples": beyond,
        "spread_at_placement_mm": stats_json(&stats(&s)),
        "p_bleeding_below_3_percent": slurry::uncertainty::probability(b.iter().map(|&x| x < 3.0)),
        "p_spread_at_placement_at_least_threshold": slurry::uncertainty::probability(
            s.iter().map(|&x| x >= threshold_mm)
        ),
    })
}

/// Prepare the paper cases and the spec (diameter exponent of Case-1).
pub fn paper_setup(unc: &UncertaintyArgs, t_c: f64) -> Result<(Vec<CaseModel>, UncertaintySpec)> {
    let cases = vec![
        CaseModel::paper("Case-1", unc.cells)?,
        CaseModel::paper("Case-2", unc.cells)?,
    ];
    let mut spec = unc.spec(t_c)?;
    spec.diameter_exponent = bleeding_diameter_exponent(&cases[0])?;
    Ok((cases, spec))
}

fn histograms(
    run: &MonteCarloRun,
    cases: &[CaseModel],
    bins: usize,
    out: &Path,
) -> Result<Vec<String>> {
    let mut files = Vec::new();
    for (k, c) in cases.iter().enumerate() {
        let b = run.bleeding(k);
        let mut h = Histogram::new(
            format!("24 h bleeding, {} ({} samples)", c.name, b.len()),
            b,
            bins,
        )
        .axes("bleeding rate (%)", "samples")
        .marker(3.0, "3 % limit");
        if let Some(m) = slurry::paper::paper().bleeding_measurement(&c.name) {
            h = h.marker(m.bleeding_rate_percent, "measured");
        }
        let stem = format!("hist_bleeding_{}", c.name.to_lowercase());
        h.render(out.join(&stem))?;
        files.push(stem);
        let w: Vec<f64> = run
            .working_time(k)
            .into_iter()
            .filter(|x| x.is_finite())
            .collect();
        if !w.is_empty() {
            let stem = format!("hist_working_time_{}", c.name.to_lowercase());
            Histogram::new(
                format!("Working time (analytic flow model), {}", c.name),
                w,
                bins,
            )
            .axes("working time (min)", "samples")
            .render(out.join(&stem))?;
            files.push(stem);
        }
    }
    Ok(files)
}

/// MPS spot checks: the analytic spread vs the coarse 3-D MPS flow test for the inputs
/// of the first `k` samples (both cases) at `age_min`.
fn spot_checks(
    run: &MonteCarloRun,
    cases: &[CaseModel],
    spec: &UncertaintySpec,
    a: &MonteCarloArgs,
) -> Result<Vec<Value>> {
    let mut v = Vec::new();
    for s in run.samples.iter().take(a.mps_spot_checks) {
        for (c, cs) in cases.iter().zip(&s.cases) {
            let scaled = Scaled {
                inner: &c.source,
                tau_y: cs.inputs.tau_y_factor,
                eta: cs.inputs.eta_factor,
                gamma_c: cs.inputs.gamma_c_factor,
            };
            let clock = EquivalentAge::constant(spec.arrhenius, s.temperature_c)?;
            let src = AtTemperature::new(&scaled, clock);
            let p = src.params_at(a.spot_age * 60.0);
            let cfg = FlowTestConfig {
                density_kg_m3: c.density_kg_m3,
                rheology: p,
                ..FlowTestConfig::default()
            };
            let model =
                MpsFlowModel::new(cfg, a.spot_particle_size * 1e-3).map_err(anyhow::Error::msg)?;
            let f = model
                .run(p.yield_stress_pa, p.plastic_viscosity_pa_s)
                .map_err(anyhow::Error::msg)?;
            let analytic = analytic_spread_mm(c.density_kg_m3, p.yield_stress_pa);
            let mps = f.spread_m * 1e3;
            if !a.quiet {
                println!(
                    "  spot check sample {} {}: tau_y {:.2} Pa, analytic {:.1} mm, MPS {:.1} mm ({:+.1} %), {:.1} s",
                    s.index,
                    c.name,
                    p.yield_stress_pa,
                    analytic,
                    mps,
                    100.0 * (analytic / mps - 1.0),
                    f.wall_time_s
                );
            }
            v.push(json!({
                "sample": s.index,
                "case": c.name,
                "age_min": a.spot_age,
                "temperature_c": s.temperature_c,
                "yield_stress_pa": p.yield_stress_pa,
                "plastic_viscosity_pa_s": p.plastic_viscosity_pa_s,
                "critical_shear_rate_per_s": p.critical_shear_rate_per_s,
                "analytic_spread_mm": analytic,
                "mps_spread_mm": mps,
                "analytic_vs_mps_percent": 100.0 * (analytic / mps - 1.0),
                "mps_stop_time_s": f.stop_time_s,
                "mps_reached_plate_edge": f.reached_plate_edge,
                "mps_wall_time_s": f.wall_time_s,
                "particle_size_mm": a.spot_particle_size,
            }));
        }
    }
    Ok(v)
}

/// Entry point.
pub fn run(a: MonteCarloArgs) -> Result<()> {
    let start = Instant::now();
    if let Some(n) = a.threads {
        if n == 0 {
            bail!("--threads must be >= 1");
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build_global()
            .context("configuring threads")?;
    }
    if a.samples == 0 {
        bail!("--samples = 0: need at least 1 sample");
    }
    if a.mps_spot_checks > 0 {
        FlowTestConfig::default()
            .validate(a.spot_particle_size * 1e-3)
            .context("--spot-particle-size")?;
    }
    let (cases, spec) = paper_setup(&a.unc, a.temperature)?;
    let run = run_monte_carlo(&cases, &spec, a.samples, a.seed)?;
    let p_bleed = run.p_bleeds_less(0, 1);
    let p_work = run.p_works_longer(0, 1);
    // The measurements alone: P(B2 < B1) for independent normal Table 6 values.
    let m1 = slurry::paper::paper().bleeding_measurement("Case-1");
    let m2 = slurry::paper::paper().bleeding_measurement("Case-2");
    let p_meas = match (m1, m2) {
        (Some(m1), Some(m2)) => Some(normal_cdf(
            (m1.bleeding_rate_percent - m2.bleeding_rate_percent)
                / (m1.std_percent.powi(2) + m2.std_percent.powi(2)).sqrt(),
        )),
        _ => None,
    };
    let out = a.out.as_deref();
    let mut figures = Vec::new();
    if let Some(o) = out {
        std::fs::create_dir_all(o).with_context(|| format!("creating {}", o.display()))?;
        let rows: Vec<Vec<f64>> = run
            .samples
            .iter()
            .map(|s| {
                let mut r = vec![
                    s.index as f64,
                    s.temperature_c,
                    s.calibration_bleeding_percent,
                ];
                for c in &s.cases {
                    r.extend([
                        c.inputs.tau_y_factor,
                        c.inputs.eta_factor,
                        c.inputs.gamma_c_factor,
                        c.inputs.settling_diameter_m * 1e6,
                        c.bleeding_percent,
                        c.working_time_min.unwrap_or(f64::INFINITY),
                        c.spread_at_placement_mm,
                    ]);
                }
                r
            })
            .collect();
        let mut header = vec![
            "sample".to_string(),
            "temperature_c".into(),
            "calibration_bleeding_percent".into(),
        ];
        for c in &cases {
            let n = c.name.to_lowercase().replace('-', "");
            for f in [
                "tau_y_factor",
                "eta_factor",
                "gamma_c_factor",
                "settling_diameter_um",
                "bleeding_percent",
                "working_time_min",
                "spread_at_placement_mm",
            ] {
                header.push(format!("{n}_{f}"));
            }
        }
        let h: Vec<&str> = header.iter().map(String::as_str).collect();
        write_csv(out, "samples.csv", &h, &rows)?;
        figures = histograms(&run, &cases, a.bins, o)?;
    }
    let spots = spot_checks(&run, &cases, &spec, &a)?;
    let v = json!({
        "samples": a.samples,
        "seed": a.seed,
        "threads": rayon::current_num_threads(),
        "wall_time_s": run.wall_time_s,
        "total_wall_time_s": start.elapsed().as_secs_f64(),
        "p_case2_better_bleeding": p_bleed.p,
        "p_case2_better_bleeding_stderr": p_bleed.stderr,
        "p_case2_better_working_time": p_work.p,
        "p_case2_better_working_time_stderr": p_work.stderr,
        "definitions": {
            "p_case2_better_bleeding": "P(24 h bleeding of Case-2 < Case-1), 1-D model",
            "p_case2_better_working_time": "P(working time of Case-2 > Case-1): longer workability, analytic flow model; beyond the horizon counts as longer, two beyond it tie",
            "stderr": "Monte Carlo standard error sqrt(p (1 - p) / N)",
        },
        "p_case2_better_bleeding_measurements_only": p_meas,
        "paper_statement": "Case-2 outperforms Case-1 in bleeding resistance in 95 % of scenarios (Section 6)",
        "cases": [
            case_json(&run, 0, &cases[0].name, spec.threshold_mm),
            case_json(&run, 1, &cases[1].name, spec.threshold_mm),
        ],
        "spec": spec,
        "cells": a.unc.cells,
        "models": {
            "bleeding": "1-D Kynch model (slurry::bleed1d), stopped at the wall-plug arrest (exact for a non-decreasing tau_y)",
            "flow": "analytic: Roussel-Coussot thin-layer stop spread (vs 3-D MPS at 2 mm: -0.3 % at 15 Pa, -4.7 % at 10 Pa, -12.9 % at 5 Pa)",
            "rheology": [cases[0].provenance.clone(), cases[1].provenance.clone()],
        },
        "mps_spot_checks": spots,
        "figures": figures,
    });
    write_summary(out, &v)?;
    if !a.quiet {
        println!(
            "Monte Carlo: {} samples, seed {}, {} threads, {:.2} s ({} cells in the 1-D model)",
            a.samples,
            a.seed,
            rayon::current_num_threads(),
            run.wall_time_s,
            a.unc.cells
        );
        for (k, c) in cases.iter().enumerate() {
            let b = stats(&run.bleeding(k));
            let w = stats(&run.working_time(k));
            let pct = |s: &Stats, q: f64| {
                s.percentiles
                    .iter()
                    .find(|p| p.0 == q)
                    .map_or(f64::NAN, |p| p.1)
            };
            println!(
                "  {}: bleeding median {:.2} % (5-95 %: {:.2}-{:.2}), working time median {:.1} min (5-95 %: {:.1}-{:.1})",
                c.name,
                pct(&b, 50.0),
                pct(&b, 5.0),
                pct(&b, 95.0),
                pct(&w, 50.0),
                pct(&w, 5.0),
                pct(&w, 95.0)
            );
        }
        println!(
            "  P(Case-2 bleeds less) = {:.4} ± {:.4}   (paper: 95 % of scenarios; measurements alone: {})",
            p_bleed.p,
            p_bleed.stderr,
            p_meas.map_or("-".into(), |p| format!("{p:.4}"))
        );
        println!(
            "  P(Case-2 workable longer) = {:.4} ± {:.4}",
            p_work.p, p_work.stderr
        );
    }
    Ok(())
}
