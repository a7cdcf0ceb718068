//! `slurry-mps invert`: the inverse analysis of the flow test (paper §3.3, Table 8,
//! Figures 13–14): yield stress and plastic viscosity per case and age from the measured
//! spread and stoppage time, by repeated 3-D MPS runs (`slurry::inverse`).

use crate::common::progress;
use anyhow::{bail, Context, Result};
use clap::Args;
use indicatif::ProgressBar;
use mps_core::io::write_atomic;
use rayon::prelude::*;
use serde_json::{json, Value};
use slurry::flow_test::FlowTestConfig;
use slurry::inverse::{
    invert, FlowModel, Forward, InverseOptions, InverseResult, MpsFlowModel, RunCache, Target,
};
use slurry::mix::paper_case;
use slurry::paper::paper;
use slurry::rheology::RheologyParams;
use slurry_plot::plot::{Figure, LineChart, Series};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Default particle size of `invert` (mm): coarse, for speed (about 10 s per forward
/// run on 2 cores; the paper used 2 mm).
pub const DEFAULT_PARTICLE_SIZE_MM: f64 = 6.0;

/// The paper's stoppage time (Table 5: 0.3–0.4 s at every age) as a target: the middle.
pub const PAPER_STOP_TIME_S: f64 = 0.35;

/// Half the paper's stoppage-time range (s): the scatter used for the η uncertainty.
pub const PAPER_STOP_SCATTER_S: f64 = 0.05;

/// Arguments of `invert`.
#[derive(Args)]
pub struct InvertArgs {
    /// Paper case (Case-1, Case-2) or all; ignored with --data.
    #[arg(long, value_name = "NAME", default_value = "all")]
    case: String,
    /// CSV of measurements with header `case,age_min,spread_mm,stop_time_s` (the stop
    /// time column and its values are optional). Default: the paper's measured spreads
    /// (Case-1 0/60 min, Case-2 0/50/60 min) with the stoppage time 0.35 s (Table 5).
    #[arg(long, value_name = "CSV")]
    data: Option<PathBuf>,
    /// Particle size l0 of the forward runs (mm, default 6 for speed; must be below a
    /// tenth of the cylinder, 8 mm; the paper's is 2).
    #[arg(long, value_name = "MM", default_value_t = DEFAULT_PARTICLE_SIZE_MM)]
    particle_size: f64,
    /// Optional coarse pass first at this particle size (mm), then refine at
    /// --particle-size.
    #[arg(long, value_name = "MM")]
    coarse_particle_size: Option<f64>,
    /// Spread tolerance (percent of the measured spread).
    #[arg(long, value_name = "PERCENT", default_value_t = 1.0)]
    spread_tol_percent: f64,
    /// Stoppage-time tolerance (s).
    #[arg(long, value_name = "S", default_value_t = 0.02)]
    stop_tol_s: f64,
    /// Spread measurement scatter for the τy uncertainty (mm; default 5 = half the
    /// 10 mm ring spacing of the plate; the paper gives no spread scatter).
    #[arg(long, value_name = "MM", default_value_t = 5.0)]
    spread_scatter_mm: f64,
    /// Initial (and, without a stop-time target, fixed) plastic viscosity (Pa·s).
    #[arg(long, value_name = "PA_S", default_value_t = 0.3)]
    eta_initial: f64,
    /// Cache directory of forward runs (default: OUT/cache with --out, else
    /// .slurry-cache/). A repeated call with the same settings runs no simulation.
    #[arg(long, value_name = "DIR")]
    cache: Option<PathBuf>,
    /// Temperature at which the spreads were measured (°C, −10 to 60; default 20). The
    /// ages are converted to Arrhenius equivalent ages at 20 °C (E_a 33.5 kJ/mol) and the
    /// results are reported on that age scale.
    #[arg(long, value_name = "C")]
    temperature: Option<f64>,
    /// Output directory: summary.json, forward_runs.csv, table8.csv, figures/.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

/// Settings of an inversion batch (shared with `reproduce`).
pub struct Batch {
    /// Particle size of the final pass (m).
    pub l0_m: f64,
    /// Optional coarse pass (m).
    pub coarse_l0_m: Option<f64>,
    /// Inversion options.
    pub options: InverseOptions,
    /// The cache.
    pub cache: RunCache,
}

/// One inversion's outcome: the result or the error message.
pub type Outcome = std::result::Result<InverseResult, String>;

/// A measurement CSV line that is wrong, with its 1-based line number.
fn line_err(line: usize, msg: impl std::fmt::Display) -> anyhow::Error {
    anyhow::anyhow!("line {line}: {msg}")
}

/// Parse a measurement CSV (`case,age_min,spread_mm[,stop_time_s]`, any column order,
/// blank lines and `#` comments skipped). `cylinder_mm` is the smallest possible spread.
/// Errors name the line.
pub fn parse_targets(text: &str, cylinder_mm: f64) -> Result<Vec<Target>> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let (hline, header) = lines
        .next()
        .context("line 1: empty file: expected the header case,age_min,spread_mm[,stop_time_s]")?;
    let cols: Vec<String> = header.split(',').map(|c| c.trim().to_lowercase()).collect();
    let find = |name: &str| cols.iter().position(|c| c == name);
    let missing: Vec<&str> = ["case", "age_min", "spread_mm"]
        .into_iter()
        .filter(|c| find(c).is_none())
        .collect();
    if !missing.is_empty() {
        return Err(line_err(
            hline,
            format!(
                "missing column(s) {} in the header '{header}' (expected case,age_min,spread_mm[,stop_time_s])",
                missing.join(", ")
            ),
        ));
    }
    if let Some(c) = cols
        .iter()
        .find(|c| !["case", "age_min", "spread_mm", "stop_time_s"].contains(&c.as_str()))
    {
        return Err(line_err(
            hline,
            format!("unknown column '{c}' (allowed: case, age_min, spread_mm, stop_time_s)"),
        ));
    }
    let (ic, ia, is) = (
        find("case").unwrap_or(0),
        find("age_min").unwrap_or(0),
        find("spread_mm").unwrap_or(0),
    );
    let it = find("stop_time_s");
    let mut out: Vec<Target> = Vec::new();
    let mut last: Vec<(String, f64, usize)> = Vec::new();
    for (n, l) in lines {
        let f: Vec<&str> = l.split(',').map(str::trim).collect();
        if f.len() != cols.len() {
            return Err(line_err(
                n,
                format!(
                    "expected {} fields ({}), found {}",
                    cols.len(),
                    cols.join(","),
                    f.len()
                ),
            ));
        }
        let num = |i: usize, name: &str| -> Result<f64> {
            let v: f64 = f[i]
                .parse()
                .map_err(|_| line_err(n, format!("{name} '{}' is not a number", f[i])))?;
            if !v.is_finite() {
                return Err(line_err(n, format!("{name} = {v} is not finite")));
            }
            Ok(v)
        };
        let case = f[ic].to_string();
        if case.is_empty() {
            return Err(line_err(n, "empty case name"));
        }
        let age = num(ia, "age_min")?;
        if age < 0.0 {
            return Err(line_err(n, format!("age_min = {age} is negative")));
        }
        let spread = num(is, "spread_mm")?;
        if spread <= 0.0 {
            return Err(line_err(
                n,
                format!("spread_mm = {spread} must be positive"),
            ));
        }
        if spread <= cylinder_mm {
            return Err(line_err(
                n,
                format!(
                    "spread_mm = {spread} is not larger than the {cylinder_mm} mm cylinder: \
                     a slurry cannot spread to less than the cylinder it leaves"
                ),
            ));
        }
        let stop = match it {
            Some(i) if !f[i].is_empty() => {
                let s = num(i, "stop_time_s")?;
                if s <= 0.0 {
                    return Err(line_err(n, format!("stop_time_s = {s} must be positive")));
                }
                Some(s)
            }
            _ => None,
        };
        if let Some((_, prev, pl)) = last.iter().find(|(c, _, _)| *c == case) {
            if age <= *prev {
                return Err(line_err(
                    n,
                    format!(
                        "ages out of order: {case} at age_min = {age} after {prev} (line {pl}); \
                         ages must increase within a case"
                    ),
                ));
            }
        }
        last.retain(|(c, _, _)| *c != case);
        last.push((case.clone(), age, n));
        out.push(Target {
            case,
            age_min: age,
            spread_m: spread * 1e-3,
            stop_time_s: stop,
        });
    }
    if out.is_empty() {
        bail!("line {hline}: the file has a header but no data rows");
    }
    Ok(out)
}

/// The paper's measured spreads (Section 4.1) as targets with the stoppage time
/// 0.35 s (Table 5), for `case` (a name or `all`).
pub fn paper_targets(case: &str) -> Result<Vec<Target>> {
    let p = paper();
    let names: Vec<String> = if case.eq_ignore_ascii_case("all") {
        p.case_names().iter().map(|s| s.to_string()).collect()
    } else {
        vec![paper_case(case)?.name]
    };
    let mut out = Vec::new();
    for name in names {
        let mut ms: Vec<_> = p.flow_measurements_for(&name).collect();
        ms.sort_by(|a, b| a.age_min.total_cmp(&b.age_min));
        for m in ms {
            out.push(Target {
                case: name.clone(),
                age_min: m.age_min,
                spread_m: m.spread_mm * 1e-3,
                stop_time_s: Some(PAPER_STOP_TIME_S),
            });
        }
    }
    Ok(out)
}

/// The flow-test configuration of a case: the mix-design density of a built-in case,
/// else Table 2's 1191 kg/m³; γ̇c = 0.05 1/s (Table 8).
pub fn case_config(case: &str) -> FlowTestConfig {
    let density = paper_case(case)
        .map(|m| m.design().density_kg_m3)
        .unwrap_or(1191.0);
    FlowTestConfig {
        density_kg_m3: density,
        rheology: RheologyParams::bingham(20.0, 0.3, 0.05),
        ..Default::default()
    }
}

/// A forward model that counts its simulations and shows them on a progress bar.
pub struct Counted<'a> {
    /// The model.
    pub inner: MpsFlowModel,
    /// Bar to update.
    pub pb: &'a ProgressBar,
    /// Shared counter of simulations.
    pub count: &'a AtomicUsize,
}

impl FlowModel for Counted<'_> {
    fn key(&self) -> String {
        self.inner.key()
    }
    fn particle_size_m(&self) -> f64 {
        self.inner.particle_size_m()
    }
    fn run(&self, tau_y_pa: f64, eta_pa_s: f64) -> std::result::Result<Forward, String> {
        let r = self.inner.run(tau_y_pa, eta_pa_s);
        let n = self.count.fetch_add(1, Ordering::SeqCst) + 1;
        self.pb.set_message(format!(
            "{n} forward runs (last τy {tau_y_pa} Pa, η {eta_pa_s} Pa·s)"
        ));
        r
    }
    fn analytic_yield_stress_pa(&self, spread_m: f64) -> f64 {
        self.inner.analytic_yield_stress_pa(spread_m)
    }
}

/// Invert all targets, ages and cases in parallel (results in input order, independent
/// of the thread count). `pb` gets the progress; `count` counts simulations.
pub fn run_batch(
    targets: &[Target],
    b: &Batch,
    pb: &ProgressBar,
    count: &AtomicUsize,
) -> Result<Vec<Outcome>> {
    b.options.validate().map_err(anyhow::Error::msg)?;
    let done = AtomicUsize::new(0);
    let n = targets.len().max(1);
    let outcomes = targets
        .par_iter()
        .map(|t| -> Outcome {
            let cfg = case_config(&t.case);
            let fine = Counted {
                inner: MpsFlowModel::new(cfg.clone(), b.l0_m)?,
                pb,
                count,
            };
            let coarse = match b.coarse_l0_m {
                Some(c) => Some(Counted {
                    inner: MpsFlowModel::new(cfg, c)?,
                    pb,
                    count,
                }),
                None => None,
            };
            let r = match &coarse {
                Some(c) => invert(t, c, Some(&fine), &b.cache, &b.options),
                None => invert(t, &fine, None, &b.cache, &b.options),
            }
            .map_err(|e| e.to_string());
            let k = done.fetch_add(1, Ordering::SeqCst) + 1;
            pb.set_position((k * 1000 / n) as u64);
            r
        })
        .collect();
    Ok(outcomes)
}

/// Table 8 value (τy Pa, η Pa·s) of a paper case at an age, if the paper lists that age.
pub fn table8_at(case: &str, age_min: f64) -> Option<(f64, f64)> {
    let inv = paper().rheology_inverse_for(case)?;
    let i = inv
        .age_min
        .iter()
        .position(|a| (a - age_min).abs() < 1e-9)?;
    Some((inv.yield_stress_pa[i], inv.plastic_viscosity_pa_s[i]))
}

/// Table 8 interpolated linearly in age (τy Pa, η Pa·s), within its ages.
pub fn table8_interp(case: &str, age_min: f64) -> Option<(f64, f64)> {
    let inv = paper().rheology_inverse_for(case)?;
    let a = &inv.age_min;
    if age_min < a[0] || age_min > a[a.len() - 1] {
        return None;
    }
    let k = a.windows(2).position(|w| age_min <= w[1]).unwrap_or(0);
    let w = (age_min - a[k]) / (a[k + 1] - a[k]);
    let lerp = |v: &[f64]| v[k] + w * (v[k + 1] - v[k]);
    Some((
        lerp(&inv.yield_stress_pa),
        lerp(&inv.plastic_viscosity_pa_s),
    ))
}

/// One inversion as the contract's JSON object.
pub fn inverse_json(t: &Target, o: &Outcome) -> Value {
    let paper8 = table8_at(&t.case, t.age_min);
    let paper_interp = table8_interp(&t.case, t.age_min);
    let mut v = json!({
        "case": t.case,
        "age_min": t.age_min,
        "spread_measured_mm": t.spread_m * 1e3,
        "stop_time_measured_s": t.stop_time_s,
        "paper_table8_yield_stress_pa": paper8.map(|p| p.0),
        "paper_table8_plastic_viscosity_pa_s": paper8.map(|p| p.1),
        "paper_table8_interpolated": paper8.is_none() && paper_interp.is_some(),
        "paper_table8_interpolated_yield_stress_pa": paper_interp.map(|p| p.0),
        "paper_table8_interpolated_plastic_viscosity_pa_s": paper_interp.map(|p| p.1),
    });
    let m = v.as_object_mut().expect("object");
    match o {
        Ok(r) => {
            let ext = json!({
                "spread_simulated_mm": r.spread_simulated_m * 1e3,
                "yield_stress_pa": r.yield_stress_pa,
                "plastic_viscosity_pa_s": r.plastic_viscosity_pa_s,
                "stop_time_simulated_s": r.stop_time_simulated_s,
                "spread_residual_percent": r.spread_residual_rel * 100.0,
                "stop_residual_s": r.stop_residual_s,
                "spread_converged": r.spread_converged,
                "viscosity_status": r.eta_status.name(),
                "viscosity_detail": serde_json::to_value(&r.eta_status).unwrap_or(Value::Null),
                "analytic_yield_stress_pa": r.analytic_yield_stress_pa,
                "yield_stress_range_pa": r.yield_stress_range_pa.map(|(a, b)| json!([a, b])),
                "plastic_viscosity_range_pa_s": r.viscosity_range_pa_s.map(|(a, b)| json!([a, b])),
                "dlnspread_dlntau": r.dlns_dlntau,
                "dstop_dlneta_s": r.dt_dlneta_s,
                "runs_used": r.runs.len(),
                "simulations": r.simulations,
                "cache_hits": r.cache_hits,
                "forward_wall_time_s": r.runs.iter().filter(|x| !x.cached).map(|x| x.forward.wall_time_s).sum::<f64>(),
                "error": null,
            });
            if let Value::Object(e) = ext {
                m.extend(e);
            }
        }
        Err(e) => {
            for k in [
                "spread_simulated_mm",
                "yield_stress_pa",
                "plastic_viscosity_pa_s",
                "stop_time_simulated_s",
            ] {
                m.insert(k.into(), Value::Null);
            }
            m.insert("error".into(), json!(e));
        }
    }
    v
}

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| format!("{x}"))
}

/// CSV text of every forward run of every inversion.
pub fn forward_runs_csv(targets: &[Target], outs: &[Outcome]) -> String {
    let mut s = String::from(
        "case,age_min,run,pass,particle_size_mm,purpose,yield_stress_pa,plastic_viscosity_pa_s,\
         spread_mm,stop_time_s,reached_plate_edge,cached,steps,wall_time_s,fluid_particles\n",
    );
    for (t, o) in targets.iter().zip(outs) {
        if let Ok(r) = o {
            for (k, x) in r.runs.iter().enumerate() {
                s += &format!(
                    "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                    t.case,
                    t.age_min,
                    k + 1,
                    x.pass,
                    x.particle_size_m * 1e3,
                    x.purpose,
                    x.tau_y_pa,
                    x.eta_pa_s,
                    x.forward.spread_m * 1e3,
                    opt(x.forward.stop_time_s),
                    x.forward.reached_plate_edge,
                    x.cached,
                    x.forward.steps,
                    x.forward.wall_time_s,
                    x.forward.fluid_particles
                );
            }
        }
    }
    s
}

/// CSV text of the Table-8-like result table.
pub fn table8_csv(targets: &[Target], outs: &[Outcome]) -> String {
    let mut s = String::from(
        "case,age_min,spread_measured_mm,spread_simulated_mm,stop_time_measured_s,\
         stop_time_simulated_s,yield_stress_pa,yield_stress_lo_pa,yield_stress_hi_pa,\
         plastic_viscosity_pa_s,plastic_viscosity_lo_pa_s,plastic_viscosity_hi_pa_s,\
         viscosity_status,runs_used,simulations,paper_yield_stress_pa,paper_plastic_viscosity_pa_s,error\n",
    );
    for (t, o) in targets.iter().zip(outs) {
        let p8 = table8_at(&t.case, t.age_min);
        let (a, b) = (opt(p8.map(|p| p.0)), opt(p8.map(|p| p.1)));
        match o {
            Ok(r) => {
                let tr = r.yield_stress_range_pa;
                let er = r.viscosity_range_pa_s;
                s += &format!(
                    "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{a},{b},\n",
                    t.case,
                    t.age_min,
                    t.spread_m * 1e3,
                    r.spread_simulated_m * 1e3,
                    opt(t.stop_time_s),
                    opt(r.stop_time_simulated_s),
                    r.yield_stress_pa,
                    opt(tr.map(|x| x.0)),
                    opt(tr.map(|x| x.1)),
                    r.plastic_viscosity_pa_s,
                    opt(er.map(|x| x.0)),
                    opt(er.map(|x| x.1)),
                    r.eta_status.name(),
                    r.runs.len(),
                    r.simulations
                );
            }
            Err(e) => {
                s += &format!(
                    "{},{},{},,{},,,,,,,,,,,{a},{b},\"{}\"\n",
                    t.case,
                    t.age_min,
                    t.spread_m * 1e3,
                    opt(t.stop_time_s),
                    e.replace('"', "'")
                );
            }
        }
    }
    s
}

/// Figures 13 (τy vs age) and 14 (η vs age), ours against Table 8, into `dir/figures/`.
/// Returns the two stems relative to `dir`.
pub fn figures(dir: &Path, targets: &[Target], outs: &[Outcome]) -> Result<[String; 2]> {
    let mut cases: Vec<&str> = Vec::new();
    for t in targets {
        if !cases.contains(&t.case.as_str()) {
            cases.push(&t.case);
        }
    }
    let mut f13 = LineChart::new("Fig. 13: yield stress vs age (inverse analysis)")
        .axes("age (min)", "yield stress τy (Pa)")
        .log_y(true);
    let mut f14 = LineChart::new("Fig. 14: plastic viscosity vs age (inverse analysis)")
        .axes("age (min)", "plastic viscosity η (Pa·s)")
        .log_y(true);
    for case in cases {
        let ok: Vec<(&Target, &InverseResult)> = targets
            .iter()
            .zip(outs)
            .filter(|(t, _)| t.case == case)
            .filter_map(|(t, o)| o.as_ref().ok().map(|r| (t, r)))
            .collect();
        let tau: Vec<(f64, f64)> = ok
            .iter()
            .map(|(t, r)| (t.age_min, r.yield_stress_pa))
            .collect();
        let tau_err: Vec<f64> = ok
            .iter()
            .map(|(_, r)| r.yield_stress_range_pa.map_or(0.0, |(a, b)| 0.5 * (b - a)))
            .collect();
        let eta: Vec<(f64, f64)> = ok
            .iter()
            .map(|(t, r)| (t.age_min, r.plastic_viscosity_pa_s))
            .collect();
        let eta_err: Vec<f64> = ok
            .iter()
            .map(|(_, r)| r.viscosity_range_pa_s.map_or(0.0, |(a, b)| 0.5 * (b - a)))
            .collect();
        if !tau.is_empty() {
            f13 = f13.series(
                Series::new(
                    format!("{case} MPS inverse"),
                    tau,
                    slurry_plot::plot::SeriesStyle::LineMarkers,
                )
                .y_err(tau_err),
            );
            f14 = f14.series(
                Series::new(
                    format!("{case} MPS inverse"),
                    eta,
                    slurry_plot::plot::SeriesStyle::LineMarkers,
                )
                .y_err(eta_err),
            );
        }
        if let Some(inv) = paper().rheology_inverse_for(case) {
            let pt: Vec<(f64, f64)> = inv
                .age_min
                .iter()
                .copied()
                .zip(inv.yield_stress_pa.iter().copied())
                .collect();
            let pe: Vec<(f64, f64)> = inv
                .age_min
                .iter()
                .copied()
                .zip(inv.plastic_viscosity_pa_s.iter().copied())
                .collect();
            f13 = f13.series(Series::markers(format!("{case} paper Table 8"), pt));
            f14 = f14.series(Series::markers(format!("{case} paper Table 8"), pe));
        }
    }
    let s13 = "figures/fig13_yield_stress_vs_age".to_string();
    let s14 = "figures/fig14_plastic_viscosity_vs_age".to_string();
    f13.render(dir.join(&s13))?;
    f14.render(dir.join(&s14))?;
    Ok([s13, s14])
}

/// The cache directory: --cache, else OUT/cache, else .slurry-cache.
pub fn cache_dir(cache: Option<&Path>, out: Option<&Path>) -> PathBuf {
    cache
        .map(Path::to_path_buf)
        .or_else(|| out.map(|o| o.join("cache")))
        .unwrap_or_else(|| PathBuf::from(".slurry-cache"))
}

/// Check a particle size (mm) against the cylinder: > 0 and below a tenth of it.
pub fn check_particle_size(name: &str, mm: f64) -> Result<()> {
    if !(mm > 0.0 && mm < 8.0) {
        bail!("{name} = {mm} mm: must be > 0 and below 8 mm (a tenth of the 80 mm cylinder)");
    }
    Ok(())
}

/// Entry point.
pub fn run(a: InvertArgs) -> Result<()> {
    let t0 = Instant::now();
    check_particle_size("--particle-size", a.particle_size)?;
    if let Some(c) = a.coarse_particle_size {
        check_particle_size("--coarse-particle-size", c)?;
    }
    let cyl_mm = paper().flow_model.cylinder_inner_diameter_mm;
    let (targets, source) = match &a.data {
        Some(p) => {
            let text =
                std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            let t = parse_targets(&text, cyl_mm).with_context(|| format!("in {}", p.display()))?;
            (t, format!("user CSV {}", p.display()))
        }
        None => (
            paper_targets(&a.case)?,
            "paper: spreads of Section 4.1, stoppage time 0.35 s (Table 5: 0.3-0.4 s)".into(),
        ),
    };
    // Measurements taken at a site temperature: the ages become Arrhenius equivalent ages
    // at 20 °C (the reference of Table 8 and of the ageing fits); the inversion itself
    // (spread -> τy, stop time -> η) does not depend on the age.
    let mut targets = targets;
    if let Some(t) = a.temperature {
        for tg in targets.iter_mut() {
            tg.age_min = slurry::temperature::equivalent_age_min(tg.age_min, t)?;
        }
    }
    let options = InverseOptions {
        spread_tol_rel: a.spread_tol_percent / 100.0,
        stop_tol_s: a.stop_tol_s,
        eta_initial_pa_s: a.eta_initial,
        spread_scatter_m: a.spread_scatter_mm * 1e-3,
        stop_scatter_s: PAPER_STOP_SCATTER_S,
        ..Default::default()
    };
    options
        .validate()
        .map_err(|e| anyhow::anyhow!("invalid option: {e}"))?;
    if let Some(o) = &a.out {
        std::fs::create_dir_all(o).with_context(|| format!("creating {}", o.display()))?;
    }
    let cdir = cache_dir(a.cache.as_deref(), a.out.as_deref());
    let batch = Batch {
        l0_m: a.particle_size * 1e-3,
        coarse_l0_m: a.coarse_particle_size.map(|c| c * 1e-3),
        options,
        cache: RunCache::on_disk(&cdir).map_err(anyhow::Error::msg)?,
    };
    let pb = progress(a.quiet, "invert");
    let count = AtomicUsize::new(0);
    let outs = run_batch(&targets, &batch, &pb, &count)?;
    pb.finish_and_clear();
    let wall = t0.elapsed().as_secs_f64();
    let inverse: Vec<Value> = targets
        .iter()
        .zip(&outs)
        .map(|(t, o)| inverse_json(t, o))
        .collect();
    let total_runs: usize = outs.iter().flatten().map(|r| r.runs.len()).sum();
    let sims: usize = outs.iter().flatten().map(|r| r.simulations).sum();
    if let Some(dir) = &a.out {
        let [s13, s14] = figures(dir, &targets, &outs)?;
        write_atomic(
            &dir.join("forward_runs.csv"),
            forward_runs_csv(&targets, &outs).as_bytes(),
        )
        .context("writing forward_runs.csv")?;
        write_atomic(
            &dir.join("table8.csv"),
            table8_csv(&targets, &outs).as_bytes(),
        )
        .context("writing table8.csv")?;
        let summary = json!({
            "source": source,
            "measurement_temperature_c": a.temperature.unwrap_or(20.0),
            "ages_are_equivalent_at_20c": a.temperature.is_some(),
            "particle_size_mm": a.particle_size,
            "coarse_particle_size_mm": a.coarse_particle_size,
            "spread_tol_percent": a.spread_tol_percent,
            "stop_tol_s": a.stop_tol_s,
            "spread_scatter_mm": a.spread_scatter_mm,
            "stop_scatter_s": PAPER_STOP_SCATTER_S,
            "eta_initial_pa_s": a.eta_initial,
            "cache_dir": cdir.display().to_string(),
            "forward_runs": total_runs,
            "simulations": sims,
            "cache_hits": total_runs - sims,
            "wall_time_s": wall,
            "figures": [s13, s14],
            "inverse": inverse,
        });
        crate::common::write_summary(Some(dir), &summary)?;
    }
    println!(
        "inverse analysis at l0 = {} mm{} ({source}):",
        a.particle_size,
        a.coarse_particle_size
            .map_or(String::new(), |c| format!(" after a {c} mm pass"))
    );
    println!(
        "{:<8} {:>5} {:>8} {:>8} {:>9} {:>9} {:>7} {:>13} {:>5}  {:>12}",
        "case",
        "age",
        "meas mm",
        "sim mm",
        "tau_y Pa",
        "eta Pa.s",
        "stop s",
        "eta status",
        "runs",
        "Table 8"
    );
    for (t, o) in targets.iter().zip(&outs) {
        let p8 =
            table8_at(&t.case, t.age_min).map_or("-".to_string(), |(a, b)| format!("{a} / {b}"));
        match o {
            Ok(r) => println!(
                "{:<8} {:>5} {:>8.1} {:>8.1} {:>9.3} {:>9.3} {:>7} {:>13} {:>5}  {:>12}",
                t.case,
                t.age_min,
                t.spread_m * 1e3,
                r.spread_simulated_m * 1e3,
                r.yield_stress_pa,
                r.plastic_viscosity_pa_s,
                r.stop_time_simulated_s
                    .map_or("none".into(), |s| format!("{s:.3}")),
                r.eta_status.name(),
                r.runs.len(),
                p8
            ),
            Err(e) => println!("{:<8} {:>5} failed: {e}", t.case, t.age_min),
        }
    }
    println!(
        "{total_runs} forward runs, {sims} simulated, {} from the cache ({}); wall time {wall:.1} s",
        total_runs - sims,
        cdir.display()
    );
    let failed = outs.iter().filter(|o| o.is_err()).count();
    if failed == outs.len() {
        bail!("every inversion failed (see above)");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_ok_with_optional_stop() {
        let t = parse_targets(
            "case,age_min,spread_mm,stop_time_s\nA,0,245,0.35\nA,60,215,\n# c\nB,0,240,0.3\n",
            80.0,
        )
        .unwrap();
        assert_eq!(t.len(), 3);
        assert_eq!(t[1].stop_time_s, None);
        assert!((t[0].spread_m - 0.245).abs() < 1e-12);
    }

    #[test]
    fn csv_errors_name_the_line() {
        let e = parse_targets("case,age_min\nA,0\n", 80.0).unwrap_err();
        assert!(
            e.to_string()
                .contains("line 1: missing column(s) spread_mm"),
            "{e}"
        );
        let e = parse_targets("case,age_min,spread_mm\nA,0,245\nA,10,-5\n", 80.0).unwrap_err();
        assert!(e.to_string().starts_with("line 3: spread_mm = -5"), "{e}");
        let e = parse_targets("case,age_min,spread_mm\nA,0,70\n", 80.0).unwrap_err();
        assert!(e.to_string().contains("line 2") && e.to_string().contains("80 mm cylinder"));
        let e = parse_targets(
            "case,age_min,spread_mm\nA,30,245\nB,0,200\nA,10,215\n",
            80.0,
        )
        .unwrap_err();
        assert!(
            e.to_string().starts_with("line 4: ages out of order"),
            "{e}"
        );
    }

    #[test]
    fn table8_interpolation() {
        assert_eq!(table8_at("Case-2", 30.0), Some((30.0, 0.6)));
        assert_eq!(table8_at("Case-2", 50.0), None);
        let (t, e) = table8_interp("Case-2", 45.0).unwrap();
        assert!((t - 100.0).abs() < 1e-9 && (e - 1.3).abs() < 1e-9);
    }
}
