//! `slurry-mps assess MIX.toml` (screening a new mix) and `slurry-mps temperature`
//! (working time and bleeding of the paper's cases against temperature).

use crate::commands::montecarlo::{stats_json, UncertaintyArgs};
use crate::common::{write_csv, write_summary};
use anyhow::{bail, Context, Result};
use clap::Args;
use serde::Deserialize;
use serde_json::json;
use slurry::bleed1d::{calibrate, Bleed1dParams};
use slurry::mix::Mix;
use slurry::rheology::{AgeingSource, PiecewiseLinearSource, RheologyParams};
use slurry::temperature::{check_temperature_c, AtTemperature, EquivalentAge};
use slurry::uncertainty::{
    analytic_spread_mm, analytic_yield_stress_pa, bleeding_diameter_exponent, bleeding_fast,
    probability, run_monte_carlo, stats, working_time_min, CaseModel,
};
use slurry_plot::plot::{Figure, Histogram, LineChart, Series};
use slurry_plot::report::{Align, Report, Table};
use std::path::{Path, PathBuf};
use std::time::Instant;

// ---------------------------------------------------------------------------------
// temperature
// ---------------------------------------------------------------------------------

/// Arguments of `temperature`.
#[derive(Args)]
pub struct TemperatureArgs {
    /// Paper case (Case-1, Case-2) or `all`.
    #[arg(long, value_name = "NAME", default_value = "all")]
    case: String,
    /// First temperature (°C, -10 to 60; default 5).
    #[arg(
        long,
        value_name = "C",
        default_value_t = 5.0,
        allow_negative_numbers = true
    )]
    from: f64,
    /// Last temperature (°C, -10 to 60; default 35).
    #[arg(
        long,
        value_name = "C",
        default_value_t = 35.0,
        allow_negative_numbers = true
    )]
    to: f64,
    /// Temperature step (°C, > 0; default 5).
    #[arg(long, value_name = "C", default_value_t = 5.0)]
    step: f64,
    /// Constant activation energy E_a (kJ/mol, >= 0). Default: Freiesleben Hansen &
    /// Pedersen (33.5 kJ/mol at T >= 20 °C, 33.5 + 1.47 (20 - T) below).
    #[arg(long, value_name = "KJ_MOL", allow_negative_numbers = true)]
    activation_energy: Option<f64>,
    /// Cells of the 1-D bleeding model (default 1000).
    #[arg(long, value_name = "N", default_value_t = 1000)]
    cells: usize,
    /// Workability threshold on the spread (mm; default 180).
    #[arg(long, value_name = "MM", default_value_t = 180.0)]
    threshold: f64,
    /// Output directory: summary.json, temperature.csv, plots (PNG + SVG).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Print nothing on success.
    #[arg(long)]
    quiet: bool,
}

/// Working time (min, analytic flow model) and 24 h bleeding (percent, 1-D model) of
/// `case` kept at `t_c` (°C) from mixing, with the rheology aged on equivalent age.
/// The function the `--temperature` of `reproduce`/`invert` can call.
pub fn case_at_temperature(
    case: &CaseModel,
    clock: &EquivalentAge,
    threshold_mm: f64,
) -> Result<(Option<f64>, f64)> {
    let wt = working_time_min(
        &case.source,
        clock,
        case.density_kg_m3,
        threshold_mm,
        1440.0,
    );
    let src = AtTemperature::new(&case.source, clock.clone());
    let b = bleeding_fast(&case.bleed, &src)?;
    Ok((wt, b))
}

/// Entry point of `temperature`.
pub fn run_temperature(a: TemperatureArgs) -> Result<()> {
    let start = Instant::now();
    check_temperature_c("--from", a.from)?;
    check_temperature_c("--to", a.to)?;
    if !(a.step > 0.0 && a.step.is_finite()) {
        bail!("--step = {} °C: must be > 0", a.step);
    }
    if a.to < a.from {
        bail!("--to {} °C is below --from {} °C", a.to, a.from);
    }
    if a.cells < 10 {
        bail!("--cells = {}: must be >= 10", a.cells);
    }
    let unc = UncertaintyArgs {
        activation_energy: a.activation_energy,
        ..default_unc()
    };
    let arr = unc.arrhenius()?;
    let names: Vec<String> = if a.case.eq_ignore_ascii_case("all") {
        vec!["Case-1".into(), "Case-2".into()]
    } else {
        vec![slurry::mix::paper_case(&a.case)?.name]
    };
    let cases = names
        .iter()
        .map(|n| CaseModel::paper(n, a.cells))
        .collect::<Result<Vec<_>, _>>()?;
    let n = ((a.to - a.from) / a.step + 1e-9).floor() as usize + 1;
    let temps: Vec<f64> = (0..n).map(|i| a.from + i as f64 * a.step).collect();
    let ref_clock = EquivalentAge::constant(arr, 20.0)?;
    let refs = cases
        .iter()
        .map(|c| case_at_temperature(c, &ref_clock, a.threshold))
        .collect::<Result<Vec<_>>>()?;
    let mut rows = Vec::new();
    let mut csv = Vec::new();
    let mut wt_series: Vec<Vec<(f64, f64)>> = vec![Vec::new(); cases.len()];
    let mut b_series: Vec<Vec<(f64, f64)>> = vec![Vec::new(); cases.len()];
    for &t in &temps {
        let clock = EquivalentAge::constant(arr, t)?;
        let f = clock.constant_factor().unwrap_or(f64::NAN);
        let mut line = vec![t, f];
        for (k, c) in cases.iter().enumerate() {
            let (wt, b) = case_at_temperature(c, &clock, a.threshold)?;
            let (wt0, b0) = refs[k];
            let wchg = match (wt, wt0) {
                (Some(w), Some(w0)) if w0 > 0.0 => Some(100.0 * (w / w0 - 1.0)),
                _ => None,
            };
            rows.push(json!({
                "temperature_c": t,
                "rate_factor": f,
                "activation_energy_kj_mol": arr.activation.at_j_per_mol(t) / 1000.0,
                "case": c.name,
                "working_time_min": wt,
                "working_time_change_percent": wchg,
                "bleeding_rate_percent": b,
                "bleeding_change_percent": 100.0 * (b / b0 - 1.0),
            }));
            line.extend([wt.unwrap_or(f64::NAN), b]);
            if let Some(w) = wt {
                wt_series[k].push((t, w));
            }
            b_series[k].push((t, b));
        }
        csv.push(line);
    }
    let out = a.out.as_deref();
    let mut figures = Vec::new();
    if let Some(o) = out {
        std::fs::create_dir_all(o).with_context(|| format!("creating {}", o.display()))?;
        let mut header = vec!["temperature_c".to_string(), "rate_factor".into()];
        for c in &cases {
            let n = c.name.to_lowercase().replace('-', "");
            header.push(format!("{n}_working_time_min"));
            header.push(format!("{n}_bleeding_percent"));
        }
        let h: Vec<&str> = header.iter().map(String::as_str).collect();
        write_csv(out, "temperature.csv", &h, &csv)?;
        let mut wchart = LineChart::new("Working time vs temperature (analytic flow model)")
            .axes("temperature (°C)", "working time, spread ≥ 180 mm (min)");
        let mut bchart = LineChart::new("24 h bleeding vs temperature (1-D model)")
            .axes("temperature (°C)", "bleeding rate (%)")
            .reference_line(3.0, "3 % limit");
        for (k, c) in cases.iter().enumerate() {
            wchart = wchart.series(Series::line(c.name.clone(), wt_series[k].clone()));
            bchart = bchart.series(Series::line(c.name.clone(), b_series[k].clone()));
        }
        wchart.render(o.join("working_time_vs_temperature"))?;
        bchart.render(o.join("bleeding_vs_temperature"))?;
        figures = vec!["working_time_vs_temperature", "bleeding_vs_temperature"];
    }
    let v = json!({
        "rows": rows,
        "activation_energy": arr.activation.describe(),
        "reference_temperature_c": arr.reference_c,
        "threshold_mm": a.threshold,
        "cells": a.cells,
        "models": {
            "working_time": "first age at which the Roussel-Coussot spread of tau_y(equivalent age) falls below the threshold",
            "bleeding": "1-D model on the rheology at equivalent age",
            "rheology": cases.iter().map(|c| c.provenance.clone()).collect::<Vec<_>>(),
        },
        "paper_statement": "+/-10-15 C alters hydration kinetics by 50-70 % (Arrhenius, 30-40 kJ/mol)",
        "wall_time_s": start.elapsed().as_secs_f64(),
        "figures": figures,
    });
    write_summary(out, &v)?;
    if !a.quiet {
        print!("{:>6} {:>7}", "T (C)", "a(T)");
        for c in &cases {
            print!(" {:>14} {:>10}", format!("{} WT min", c.name), "Br24h %");
        }
        println!();
        for line in &csv {
            print!("{:>6.1} {:>7.3}", line[0], line[1]);
            for k in 0..cases.len() {
                print!(" {:>14.1} {:>10.3}", line[2 + 2 * k], line[3 + 2 * k]);
            }
            println!();
        }
    }
    Ok(())
}

/// The uncertainty options at their defaults.
fn default_unc() -> UncertaintyArgs {
    UncertaintyArgs {
        tau_y_std: 20.0,
        eta_std: 20.0,
        gamma_c_std: 50.0,
        diameter_std: 30.0,
        independent_diameters: false,
        spread_std: 5.0,
        temperature_std: 2.0,
        activation_energy: None,
        threshold: 180.0,
        cells: crate::commands::montecarlo::DEFAULT_MC_CELLS,
    }
}

// ---------------------------------------------------------------------------------
// assess
// ---------------------------------------------------------------------------------

/// One measured spread.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpreadPoint {
    /// Slurry age (min since mixing).
    pub age_min: f64,
    /// Spread diameter (mm).
    pub spread_mm: f64,
}

/// A measured 24 h bleeding (at 20 °C).
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BleedingPoint {
    /// Bleeding rate (percent).
    pub rate_percent: f64,
    /// Its standard deviation (percent; default 0.3, the paper's largest).
    #[serde(default = "default_bleed_std")]
    pub std_percent: f64,
}

fn default_bleed_std() -> f64 {
    0.3
}

/// Acceptance criteria.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Criteria {
    /// Smallest acceptable spread at placement (mm; default 180).
    pub min_spread_mm: f64,
    /// Age at placement (min; default 0).
    pub placement_age_min: f64,
    /// Bleeding must stay below this (percent; default 3).
    pub max_bleeding_percent: f64,
}

impl Default for Criteria {
    fn default() -> Self {
        Self {
            min_spread_mm: 180.0,
            placement_age_min: 0.0,
            max_bleeding_percent: 3.0,
        }
    }
}

/// How τy continues after the last measured age.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Continuation {
    /// Linear structural build-up (Roussel 2006) with the slope of the last two
    /// measurements, to 24 h (default; an extrapolation; held with one measurement).
    #[default]
    Linear,
    /// Held at the last value (as `bleed-1d` holds Table 8's 60 min values).
    Hold,
}

/// Rheology not identifiable from spreads.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RheologyAssumptions {
    /// Plastic viscosity (Pa·s; default 0.3, mid-range of Table 8: the thin-layer stop
    /// spread does not depend on it).
    pub plastic_viscosity_pa_s: f64,
    /// Critical shear rate (1/s; default 0.05, the paper's).
    pub critical_shear_rate_per_s: f64,
    /// τy after the last measured age (default `linear`).
    pub after_last_measurement: Continuation,
}

impl Default for RheologyAssumptions {
    fn default() -> Self {
        Self {
            plastic_viscosity_pa_s: 0.3,
            critical_shear_rate_per_s: 0.05,
            after_last_measurement: Continuation::Linear,
        }
    }
}

/// The assess input file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AssessFile {
    /// Mix proportions (kg/m³), as `slurry mix` files.
    pub mix: Mix,
    /// Measured spreads (at least one).
    #[serde(default)]
    pub spread: Vec<SpreadPoint>,
    /// Measured 24 h bleeding, if any.
    pub bleeding: Option<BleedingPoint>,
    /// Acceptance criteria.
    #[serde(default)]
    pub criteria: Criteria,
    /// Assumed η and γ̇c.
    #[serde(default)]
    pub rheology: RheologyAssumptions,
}

/// Arguments of `assess`.
#[derive(Args)]
pub struct AssessArgs {
    /// The mix file (TOML): `[mix]` proportions in kg/m³, `[[spread]]` measurements
    /// (age_min, spread_mm), optional `[bleeding]` (rate_percent, std_percent),
    /// `[criteria]` and `[rheology]`; see examples/mix-assess.toml.
    #[arg(value_name = "MIX.toml")]
    file: PathBuf,
    /// Temperature of the slurry from mixing to placement and during the bleeding
    /// test (°C, -10 to 60; default 20, the laboratory's).
    #[arg(
        long,
        value_name = "C",
        default_value_t = 20.0,
        allow_negative_numbers = true
    )]
    temperature: f64,
    /// Monte Carlo samples of the uncertainty (default 2000; 0 = no uncertainty).
    #[arg(long, value_name = "N", default_value_t = 2000)]
    samples: u64,
    /// Seed of the Monte Carlo.
    #[arg(long, value_name = "S", default_value_t = 1)]
    seed: u64,
    #[command(flatten)]
    unc: UncertaintyArgs,
    /// Output directory: summary.json, report.md, report.html, bleeding histogram.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Print nothing on success.
    #[arg(long)]
    quiet: bool,
}

/// Read and check an assess file.
pub fn load_assess(path: &Path) -> Result<AssessFile> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let f: AssessFile = toml::from_str(&text).with_context(|| format!("in {}", path.display()))?;
    f.mix
        .validate()
        .with_context(|| format!("[mix] of {}", path.display()))?;
    if f.spread.is_empty() {
        bail!(
            "{}: no measurements: give at least one [[spread]] with age_min and spread_mm",
            path.display()
        );
    }
    let mut prev: Option<SpreadPoint> = None;
    for (i, s) in f.spread.iter().enumerate() {
        if !(s.age_min.is_finite() && s.age_min >= 0.0) {
            bail!("[[spread]] {i}: age_min = {} must be >= 0", s.age_min);
        }
        if !(s.spread_mm.is_finite() && s.spread_mm > 80.0 && s.spread_mm < 1000.0) {
            bail!(
                "[[spread]] {i}: spread_mm = {} must be in (80, 1000) mm (80 mm is the cylinder)",
                s.spread_mm
            );
        }
        if let Some(p) = prev {
            if s.age_min <= p.age_min {
                bail!(
                    "[[spread]] {i}: ages must increase ({} after {} min)",
                    s.age_min,
                    p.age_min
                );
            }
            if s.spread_mm > p.spread_mm {
                bail!(
                    "[[spread]] {i}: the spread grows with age ({} mm at {} min after {} mm at {} min); \
                     the analytic inversion needs a yield stress that does not fall with age",
                    s.spread_mm, s.age_min, p.spread_mm, p.age_min
                );
            }
        }
        prev = Some(*s);
    }
    if let Some(b) = f.bleeding {
        if !(b.rate_percent > 0.0 && b.rate_percent < 100.0) {
            bail!(
                "[bleeding] rate_percent = {}: must be in (0, 100)",
                b.rate_percent
            );
        }
        if !(b.std_percent >= 0.0 && b.std_percent.is_finite()) {
            bail!("[bleeding] std_percent = {}: must be >= 0", b.std_percent);
        }
    }
    let c = f.criteria;
    if !(c.min_spread_mm > 0.0 && c.placement_age_min >= 0.0 && c.max_bleeding_percent > 0.0) {
        bail!("[criteria]: min_spread_mm and max_bleeding_percent must be > 0, placement_age_min >= 0");
    }
    RheologyParams::bingham(
        1.0,
        f.rheology.plastic_viscosity_pa_s,
        f.rheology.critical_shear_rate_per_s,
    )
    .validate()
    .map_err(|e| anyhow::anyhow!("[rheology]: {e}"))?;
    Ok(f)
}

/// A case model from a mix and its measured spreads (Roussel–Coussot inversion), with
/// settling diameter `d_m` and `cells` cells.
pub fn case_from_spreads(
    name: &str,
    mix: &Mix,
    spreads: &[SpreadPoint],
    rheo: &RheologyAssumptions,
    d_m: f64,
    cells: usize,
) -> Result<CaseModel> {
    let design = mix.design();
    let rho = design.density_kg_m3;
    let t3 = design
        .table3_convention
        .context("the mix has no water, cement or bentonite: nothing to bleed")?;
    let mut params: Vec<RheologyParams> = spreads
        .iter()
        .map(|s| {
            RheologyParams::bingham(
                analytic_yield_stress_pa(rho, s.spread_mm),
                rheo.plastic_viscosity_pa_s,
                rheo.critical_shear_rate_per_s,
            )
        })
        .collect();
    let mut ages: Vec<f64> = spreads.iter().map(|s| s.age_min * 60.0).collect();
    let n = ages.len();
    if rheo.after_last_measurement == Continuation::Linear && n >= 2 {
        let slope = (params[n - 1].yield_stress_pa - params[n - 2].yield_stress_pa)
            / (ages[n - 1] - ages[n - 2]);
        let (t_last, last) = (ages[n - 1], params[n - 1]);
        let mut t = t_last + 600.0;
        while t <= 24.0 * 3600.0 + 1e-9 {
            ages.push(t);
            params.push(RheologyParams {
                yield_stress_pa: last.yield_stress_pa + slope * (t - t_last),
                ..last
            });
            t += 600.0;
        }
    }
    let source = PiecewiseLinearSource::new(ages, params)?;
    let sg = mix.specific_gravity;
    let bleed = Bleed1dParams {
        water_volume_fraction: t3.water_volume_fraction_percent / 100.0,
        cement_volume_fraction: t3.cement_volume_fraction_percent / 100.0,
        bentonite_volume_fraction: t3.bentonite_volume_fraction_percent / 100.0,
        water_density_kg_m3: 1000.0 * sg.water,
        cement_density_kg_m3: 1000.0 * sg.cement,
        bentonite_density_kg_m3: 1000.0 * sg.bentonite,
        settling_diameter_m: d_m,
        cells,
        ..Bleed1dParams::default()
    };
    Ok(CaseModel::new(
        name,
        rho,
        source,
        bleed,
        spreads[0].spread_mm,
        match rheo.after_last_measurement {
            Continuation::Linear => "Roussel-Coussot inversion of each measured spread, linear in age, continued after the last one by linear build-up with the last slope (extrapolated)",
            Continuation::Hold => "Roussel-Coussot inversion of each measured spread, linear in age, held after the last one",
        },
    )?)
}

/// Entry point of `assess`.
pub fn run_assess(a: AssessArgs) -> Result<()> {
    let start = Instant::now();
    check_temperature_c("--temperature", a.temperature)?;
    let file = load_assess(&a.file)?;
    let mut spec = a.unc.spec(a.temperature)?;
    spec.placement_age_min = file.criteria.placement_age_min;
    spec.threshold_mm = a.unc.threshold;
    let cells = a.unc.cells;
    let name = file.mix.name.clone();
    // Settling diameter: calibrated on the user's measured bleeding, else on Case-1's
    // measured 2.5 % through the same chain (analytic inversion of its spreads).
    let paper = slurry::paper::paper();
    let (cal_case, target, target_std, provenance) = match file.bleeding {
        Some(b) => (
            case_from_spreads(
                &name,
                &file.mix,
                &file.spread,
                &file.rheology,
                4.694e-4,
                cells,
            )?,
            b.rate_percent,
            b.std_percent,
            format!(
                "calibrated on this mix's measured bleeding {} ± {} %",
                b.rate_percent, b.std_percent
            ),
        ),
        None => {
            let c1: Vec<SpreadPoint> = paper
                .flow_measurements_for("Case-1")
                .map(|m| SpreadPoint {
                    age_min: m.age_min,
                    spread_mm: m.spread_mm,
                })
                .collect();
            let m = paper
                .bleeding_measurement("Case-1")
                .context("no Case-1 bleeding in the paper data")?;
            (
                case_from_spreads(
                    "Case-1",
                    &slurry::mix::paper_case("Case-1")?,
                    &c1,
                    &file.rheology,
                    4.694e-4,
                    cells,
                )?,
                m.bleeding_rate_percent,
                m.std_percent,
                format!(
                    "no bleeding measured: calibrated on Case-1's measured {} ± {} % through the same chain \
                     (Roussel-Coussot inversion of its spreads 245/215 mm, same eta and gamma_c)",
                    m.bleeding_rate_percent, m.std_percent
                ),
            )
        }
    };
    let cal = calibrate(&cal_case.bleed, &cal_case.source, target)
        .context("calibrating the settling diameter")?;
    let d = cal.settling_diameter_m;
    let mut cal_case = cal_case;
    cal_case.bleed.settling_diameter_m = d;
    spec.calibration_bleeding_percent = target;
    spec.calibration_bleeding_std_percent = target_std;
    spec.diameter_exponent = bleeding_diameter_exponent(&cal_case)?;
    let case = case_from_spreads(&name, &file.mix, &file.spread, &file.rheology, d, cells)?;
    // Deterministic predictions at the temperature.
    let clock = EquivalentAge::constant(spec.arrhenius, a.temperature)?;
    let wt = working_time_min(
        &case.source,
        &clock,
        case.density_kg_m3,
        spec.threshold_mm,
        spec.horizon_min,
    );
    let src = AtTemperature::new(&case.source, clock.clone());
    let bleeding = bleeding_fast(&case.bleed, &src)?;
    let crit = file.criteria;
    let ty_place = src.params_at(crit.placement_age_min * 60.0).yield_stress_pa;
    let spread_place = analytic_spread_mm(case.density_kg_m3, ty_place);
    let last_age = file.spread.last().map_or(0.0, |s| s.age_min);
    let beyond = wt.is_none();
    let wt_lower = match file.rheology.after_last_measurement {
        Continuation::Hold => clock.real_age_s(last_age * 60.0) / 60.0,
        Continuation::Linear => spec.horizon_min,
    };
    let extrapolated =
        wt.is_some_and(|w| clock.equivalent_age_s(w * 60.0) > last_age * 60.0 + 1e-6);
    let wt_text = match wt {
        Some(w) if extrapolated => format!("{w:.1} (extrapolated beyond the last measurement)"),
        Some(w) => format!("{w:.1}"),
        None => format!("> {wt_lower:.0} (not reached)"),
    };
    let spread_ok = spread_place >= crit.min_spread_mm;
    let bleed_ok = bleeding < crit.max_bleeding_percent;
    let pass = spread_ok && bleed_ok;
    // Uncertainty.
    let mut mc = serde_json::Value::Null;
    let mut figure = None;
    if a.samples > 0 {
        let run = run_monte_carlo(std::slice::from_ref(&case), &spec, a.samples, a.seed)?;
        let b = run.bleeding(0);
        let s = run.spread(0);
        let w = run.working_time(0);
        let p_b = probability(b.iter().map(|&x| x < crit.max_bleeding_percent));
        let p_s = probability(s.iter().map(|&x| x >= crit.min_spread_mm));
        let p_both = probability(
            b.iter()
                .zip(&s)
                .map(|(&x, &y)| x < crit.max_bleeding_percent && y >= crit.min_spread_mm),
        );
        if let Some(o) = &a.out {
            std::fs::create_dir_all(o)?;
            Histogram::new(
                format!("24 h bleeding, {name} ({} samples)", b.len()),
                b.clone(),
                40,
            )
            .axes("bleeding rate (%)", "samples")
            .marker(crit.max_bleeding_percent, "limit")
            .render(o.join("hist_bleeding"))?;
            figure = Some("hist_bleeding");
        }
        mc = json!({
            "samples": a.samples,
            "seed": a.seed,
            "wall_time_s": run.wall_time_s,
            "bleeding_percent": stats_json(&stats(&b)),
            "spread_at_placement_mm": stats_json(&stats(&s)),
            "working_time_min": stats_json(&stats(&w)),
            "p_bleeding_ok": p_b,
            "p_spread_ok": p_s,
            "p_pass": p_both,
            "spec": spec,
        });
    }
    let v = json!({
        "mix": file.mix,
        "density_kg_m3": case.density_kg_m3,
        "temperature_c": a.temperature,
        "rate_factor": clock.constant_factor(),
        "inverted_rheology": file.spread.iter().zip(case.source.params()).map(|(s, p)| json!({
            "age_min": s.age_min,
            "spread_mm": s.spread_mm,
            "yield_stress_pa": p.yield_stress_pa,
            "plastic_viscosity_pa_s": p.plastic_viscosity_pa_s,
            "critical_shear_rate_per_s": p.critical_shear_rate_per_s,
        })).collect::<Vec<_>>(),
        "inversion": "analytic Roussel-Coussot thin-layer stop solution per measured spread (vs 3-D MPS: -0.3 % at 15 Pa, -4.7 % at 10 Pa, -12.9 % at 5 Pa); the MPS inversion is `slurry-mps invert`",
        "working_time_min": wt,
        "working_time_beyond_data": beyond,
        "working_time_extrapolated": extrapolated,
        "working_time_at_least_min": if beyond { Some(wt_lower) } else { None },
        "spread_at_placement_mm": spread_place,
        "bleeding_rate_percent": bleeding,
        "settling_diameter_um": d * 1e6,
        "settling_diameter_provenance": provenance,
        "criteria": {
            "min_spread_mm": crit.min_spread_mm,
            "placement_age_min": crit.placement_age_min,
            "max_bleeding_percent": crit.max_bleeding_percent,
        },
        "spread_ok": spread_ok,
        "bleeding_ok": bleed_ok,
        "pass": pass,
        "uncertainty": mc,
        "cells": cells,
        "wall_time_s": start.elapsed().as_secs_f64(),
    });
    let out = a.out.as_deref();
    if let Some(o) = out {
        std::fs::create_dir_all(o)?;
        write_summary(out, &v)?;
        // The measured spreads and the yield stress inverted from each.
        let rows: Vec<Vec<f64>> = v["inverted_rheology"]
            .as_array()
            .map(|a| {
                a.iter()
                    .map(|r| {
                        [
                            "age_min",
                            "spread_mm",
                            "yield_stress_pa",
                            "plastic_viscosity_pa_s",
                        ]
                        .iter()
                        .map(|k| r[*k].as_f64().unwrap_or(f64::NAN))
                        .collect()
                    })
                    .collect()
            })
            .unwrap_or_default();
        write_csv(
            out,
            "inverted_rheology.csv",
            &[
                "age_min",
                "spread_mm",
                "yield_stress_pa",
                "plastic_viscosity_pa_s",
            ],
            &rows,
        )?;
        let mut r = Report::new(format!("Screening of mix: {name}"));
        r.paragraph(format!(
            "Produced by `slurry-mps assess {}` at **{} °C**. Yield stress from each measured spread by the \
             analytic Roussel–Coussot inversion; working time = first age at which the analytic spread falls \
             below {} mm (rheology on Arrhenius equivalent age); bleeding from the 1-D model (settling diameter {:.1} µm, {}).",
            a.file.display(), a.temperature, spec.threshold_mm, d * 1e6, provenance
        ));
        let mut t = Table::new(["age (min)", "spread (mm)", "τy (Pa)"]).align([
            Align::Right,
            Align::Right,
            Align::Right,
        ]);
        for (s, p) in file.spread.iter().zip(case.source.params()) {
            t = t.row([
                format!("{}", s.age_min),
                format!("{}", s.spread_mm),
                format!("{:.2}", p.yield_stress_pa),
            ]);
        }
        r.heading(2, "Inverted rheology").table(t);
        let fmt_mc = |k: &str| -> String {
            let m = &mc[k];
            match (m["p5"].as_f64(), m["p95"].as_f64()) {
                (Some(lo), Some(hi)) => format!("{lo:.2}–{hi:.2}"),
                _ => "-".into(),
            }
        };
        let t = Table::new([
            "quantity",
            "prediction",
            "5–95 % (MC)",
            "criterion",
            "verdict",
        ])
        .row([
            format!("spread at {} min (mm)", crit.placement_age_min),
            format!("{spread_place:.1}"),
            fmt_mc("spread_at_placement_mm"),
            format!("≥ {}", crit.min_spread_mm),
            (if spread_ok { "pass" } else { "FAIL" }).to_string(),
        ])
        .row([
            "24 h bleeding (%)".to_string(),
            format!("{bleeding:.2}"),
            fmt_mc("bleeding_percent"),
            format!("< {}", crit.max_bleeding_percent),
            (if bleed_ok { "pass" } else { "FAIL" }).to_string(),
        ])
        .row([
            "working time (min)".to_string(),
            match wt {
                Some(w) => format!("{w:.1}"),
                None => format!("> {wt_lower:.0} (beyond the data)"),
            },
            fmt_mc("working_time_min"),
            "-".to_string(),
            "-".to_string(),
        ]);
        r.heading(2, "Predictions and verdict").table(t);
        r.paragraph(format!(
            "**Overall: {}**",
            if pass { "PASS" } else { "FAIL" }
        ));
        if let Some(p) = mc["p_pass"]["p"].as_f64() {
            r.paragraph(format!("Probability of passing both criteria over the input uncertainty: {p:.3} ({} samples).", a.samples));
        }
        if let Some(fg) = figure {
            r.figure(fg, "Distribution of the predicted 24 h bleeding");
        }
        r.note("The analytic spread is the thin-layer stop solution; it over-predicts the MPS spread of thin pancakes (−12.9 % at 5 Pa) and the paper's Table 8 yield stresses do not follow it (paper-data.toml [inconsistencies]).");
        r.write(o)?;
    }
    if !a.quiet {
        println!(
            "mix {name} at {} °C (density {:.1} kg/m3):",
            a.temperature, case.density_kg_m3
        );
        println!(
            "  spread at {} min {spread_place:.1} mm ({}), bleeding {bleeding:.2} % ({}), working time {wt_text} min",
            crit.placement_age_min,
            if spread_ok { "ok" } else { "too small" },
            if bleed_ok { "ok" } else { "too high" },
        );
        if let Some(p) = mc["p_pass"]["p"].as_f64() {
            println!("  P(pass) = {p:.3} over {} samples", a.samples);
        }
        println!("  verdict: {}", if pass { "PASS" } else { "FAIL" });
    }
    Ok(())
}
