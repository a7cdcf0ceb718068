//! The inversion batch (paper §3.3, Table 8, Figures 13–14): yield stress and plastic
//! viscosity per case and age from the measured spread and stoppage time, by repeated 3-D
//! MPS runs ([`crate::inverse`]), all targets in parallel.

use super::inversion_entry::InversionEntry;
use super::progress::{Progress, ProgressEvent};
use super::targets::{TargetError, Targets, PAPER_STOP_SCATTER_S};
use crate::flow_test::FlowTestConfig;
use crate::inverse::{
    invert, CacheError, FlowModel, Forward, ForwardError, InverseError, InverseOptions,
    InverseResult, MpsFlowModel, RunCache, Target,
};
use crate::mix::{paper_case, MixError};
use crate::rheology::RheologyParams;
use crate::temperature::TemperatureError;
use rayon::prelude::*;
use serde::Serialize;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Default particle size of the `invert` command (mm): coarse, for speed (about 10 s per
/// forward run on 2 cores; the paper used 2 mm).
pub const DEFAULT_PARTICLE_SIZE_MM: f64 = 6.0;

/// One inversion's outcome: the result or the error.
pub type Outcome = Result<InverseResult, InverseError>;

/// Errors of an inversion batch (a single inversion's failure is an [`Outcome`] instead).
#[derive(Debug, thiserror::Error)]
pub enum InversionError {
    /// An option is out of range.
    #[error("{0}")]
    Options(String),
    /// The targets could not be read.
    #[error(transparent)]
    Targets(#[from] TargetError),
    /// Unknown case.
    #[error(transparent)]
    Mix(#[from] MixError),
    /// Bad measurement temperature.
    #[error(transparent)]
    Temperature(#[from] TemperatureError),
    /// The run cache could not be opened.
    #[error(transparent)]
    Cache(#[from] CacheError),
}

/// Options of the `invert` command (the CLI flattens this struct; lengths in mm at this
/// edge, SI in [`InverseOptions`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
pub struct InversionOptions {
    /// Particle size l0 of the forward runs (mm, default 6 for speed; must be below a
    /// tenth of the cylinder, 8 mm; the paper's is 2).
    #[cfg_attr(feature = "clap", arg(long = "particle-size", value_name = "MM", default_value_t = DEFAULT_PARTICLE_SIZE_MM))]
    pub particle_size_mm: f64,
    /// Optional coarse pass first at this particle size (mm), then refine at
    /// --particle-size.
    #[cfg_attr(
        feature = "clap",
        arg(long = "coarse-particle-size", value_name = "MM")
    )]
    pub coarse_particle_size_mm: Option<f64>,
    /// Spread tolerance (percent of the measured spread).
    #[cfg_attr(
        feature = "clap",
        arg(long, value_name = "PERCENT", default_value_t = 1.0)
    )]
    pub spread_tol_percent: f64,
    /// Stoppage-time tolerance (s).
    #[cfg_attr(feature = "clap", arg(long, value_name = "S", default_value_t = 0.02))]
    pub stop_tol_s: f64,
    /// Spread measurement scatter for the τy uncertainty (mm; default 5 = half the
    /// 10 mm ring spacing of the plate; the paper gives no spread scatter).
    #[cfg_attr(feature = "clap", arg(long, value_name = "MM", default_value_t = 5.0))]
    pub spread_scatter_mm: f64,
    /// Initial (and, without a stop-time target, fixed) plastic viscosity (Pa·s).
    #[cfg_attr(
        feature = "clap",
        arg(long = "eta-initial", value_name = "PA_S", default_value_t = 0.3)
    )]
    #[serde(rename = "eta_initial_pa_s")]
    pub eta_initial_pa_s: f64,
    /// Temperature at which the spreads were measured (°C, −10 to 60; default 20). The
    /// ages are converted to Arrhenius equivalent ages at 20 °C (E_a 33.5 kJ/mol) and the
    /// results are reported on that age scale.
    #[cfg_attr(feature = "clap", arg(long = "temperature", value_name = "C"))]
    #[serde(skip)]
    pub temperature_c: Option<f64>,
}

impl Default for InversionOptions {
    fn default() -> Self {
        Self {
            particle_size_mm: DEFAULT_PARTICLE_SIZE_MM,
            coarse_particle_size_mm: None,
            spread_tol_percent: 1.0,
            stop_tol_s: 0.02,
            spread_scatter_mm: 5.0,
            eta_initial_pa_s: 0.3,
            temperature_c: None,
        }
    }
}

/// Check a particle size (mm) against the cylinder: > 0 and below a tenth of it.
pub fn check_particle_size(name: &str, mm: f64) -> Result<(), InversionError> {
    if !(mm > 0.0 && mm < 8.0) {
        return Err(InversionError::Options(format!(
            "{name} = {mm} mm: must be > 0 and below 8 mm (a tenth of the 80 mm cylinder)"
        )));
    }
    Ok(())
}

impl InversionOptions {
    /// The inversion's tolerances and scatter in SI ([`PAPER_STOP_SCATTER_S`] for the
    /// stoppage time).
    pub fn inverse_options(&self) -> InverseOptions {
        InverseOptions {
            spread_tol_rel: self.spread_tol_percent / 100.0,
            stop_tol_s: self.stop_tol_s,
            eta_initial_pa_s: self.eta_initial_pa_s,
            spread_scatter_m: self.spread_scatter_mm * 1e-3,
            stop_scatter_s: PAPER_STOP_SCATTER_S,
            ..Default::default()
        }
    }

    /// Range checks; the error names the option.
    pub fn validate(&self) -> Result<(), InversionError> {
        check_particle_size("--particle-size", self.particle_size_mm)?;
        if let Some(c) = self.coarse_particle_size_mm {
            check_particle_size("--coarse-particle-size", c)?;
        }
        self.inverse_options()
            .validate()
            .map_err(|e| InversionError::Options(format!("invalid option: {e}")))
    }

    /// The batch settings with `cache`.
    pub fn batch(&self, cache: RunCache) -> Batch {
        Batch {
            l0_m: self.particle_size_mm * 1e-3,
            coarse_l0_m: self.coarse_particle_size_mm.map(|c| c * 1e-3),
            options: self.inverse_options(),
            cache,
        }
    }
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

impl Target {
    /// The flow-test configuration of this target: [`case_config`] of its case, at its
    /// density where the measurements give one.
    pub fn flow_config(&self) -> FlowTestConfig {
        let mut cfg = case_config(&self.case);
        if let Some(d) = self.density_kg_m3 {
            cfg.density_kg_m3 = d;
        }
        cfg
    }
}

/// Counts the forward simulations of a study (across its stages) and reports each one
/// through the progress callback, at the stage's current fraction.
pub struct SimulationCounter<'a> {
    progress: Progress<'a>,
    simulations: AtomicUsize,
    /// Current fraction of the whole computation, in millionths.
    position: AtomicUsize,
}

impl<'a> SimulationCounter<'a> {
    /// A counter at zero that reports to `progress`.
    pub fn new(progress: Progress<'a>) -> Self {
        Self {
            progress,
            simulations: AtomicUsize::new(0),
            position: AtomicUsize::new(0),
        }
    }

    /// Forward simulations run so far.
    pub fn simulations(&self) -> usize {
        self.simulations.load(Ordering::SeqCst)
    }

    /// Report a stage: `fraction` of the whole done, `message` what runs now.
    pub fn stage(&self, fraction: f64, message: impl Into<String>) {
        self.position
            .store((fraction * 1e6) as usize, Ordering::SeqCst);
        (self.progress)(ProgressEvent {
            fraction,
            message: message.into(),
        });
    }

    fn ran(&self, tau_y_pa: f64, eta_pa_s: f64) {
        let n = self.simulations.fetch_add(1, Ordering::SeqCst) + 1;
        (self.progress)(ProgressEvent {
            fraction: self.position.load(Ordering::SeqCst) as f64 * 1e-6,
            message: format!("{n} forward runs (last τy {tau_y_pa} Pa, η {eta_pa_s} Pa·s)"),
        });
    }
}

/// A forward model that counts its simulations.
pub struct Counted<'a> {
    /// The model.
    pub inner: MpsFlowModel,
    /// The counter.
    pub counter: &'a SimulationCounter<'a>,
}

impl FlowModel for Counted<'_> {
    fn key(&self) -> String {
        self.inner.key()
    }
    fn particle_size_m(&self) -> f64 {
        self.inner.particle_size_m()
    }
    fn run(&self, tau_y_pa: f64, eta_pa_s: f64) -> Result<Forward, ForwardError> {
        let r = self.inner.run(tau_y_pa, eta_pa_s);
        self.counter.ran(tau_y_pa, eta_pa_s);
        r
    }
    fn analytic_yield_stress_pa(&self, spread_m: f64) -> f64 {
        self.inner.analytic_yield_stress_pa(spread_m)
    }
}

/// Invert one target of the batch.
fn invert_one(t: &Target, b: &Batch, counter: &SimulationCounter) -> Outcome {
    let cfg = t.flow_config();
    let fine = Counted {
        inner: MpsFlowModel::new(cfg.clone(), b.l0_m)?,
        counter,
    };
    let coarse = match b.coarse_l0_m {
        Some(c) => Some(Counted {
            inner: MpsFlowModel::new(cfg, c)?,
            counter,
        }),
        None => None,
    };
    match &coarse {
        Some(c) => invert(t, c, Some(&fine), &b.cache, &b.options),
        None => invert(t, &fine, None, &b.cache, &b.options),
    }
}

/// Invert all targets, ages and cases in parallel (results in input order, independent
/// of the thread count). `counter` counts the simulations and reports them; the batch
/// advances the progress from `span.0` to `span.1` as targets finish.
pub fn run_batch(
    targets: &[Target],
    b: &Batch,
    counter: &SimulationCounter,
    span: (f64, f64),
) -> Result<Vec<Outcome>, InversionError> {
    b.options
        .validate()
        .map_err(|e| InversionError::Options(e.0))?;
    let done = AtomicUsize::new(0);
    let n = targets.len().max(1);
    Ok(targets
        .par_iter()
        .map(|t| {
            let r = invert_one(t, b, counter);
            let k = done.fetch_add(1, Ordering::SeqCst) + 1;
            let f = span.0 + (span.1 - span.0) * k as f64 / n as f64;
            counter.stage(f, format!("inverse analysis: {k} of {n} targets done"));
            r
        })
        .collect())
}

/// The result of [`run`]: the `invert` command's summary without its figure list.
#[derive(Clone, Debug, Serialize)]
pub struct InversionResult {
    /// Where the targets come from.
    pub source: String,
    /// Temperature of the measurements (°C; 20 unless given).
    pub measurement_temperature_c: f64,
    /// The ages were converted to Arrhenius equivalent ages at 20 °C.
    pub ages_are_equivalent_at_20c: bool,
    /// The options.
    #[serde(flatten)]
    pub options: InversionOptions,
    /// Stoppage-time scatter for the η range (s).
    pub stop_scatter_s: f64,
    /// The run cache directory.
    pub cache_dir: String,
    /// Forward runs used by all inversions (simulated or from the cache).
    pub forward_runs: usize,
    /// Forward runs simulated in this call.
    pub simulations: usize,
    /// Forward runs served from the cache.
    pub cache_hits: usize,
    /// Wall time of the batch (s).
    pub wall_time_s: f64,
    /// One entry per target, in input order.
    pub inverse: Vec<InversionEntry>,
}

impl InversionResult {
    /// Inversions that failed.
    pub fn failed(&self) -> usize {
        self.inverse.iter().filter(|e| e.outcome.is_err()).count()
    }
}

/// Totals of a batch's outcomes: (forward runs used, simulations run).
pub fn totals<'a>(outs: impl Iterator<Item = &'a Outcome> + Clone) -> (usize, usize) {
    let total_runs: usize = outs.clone().flatten().map(|r| r.runs.len()).sum();
    let sims: usize = outs.flatten().map(|r| r.simulations).sum();
    (total_runs, sims)
}

/// The `invert` study: `targets` (at `options.temperature_c` if given) inverted with
/// `options`, forward runs cached in `cache_dir`.
pub fn run(
    mut targets: Targets,
    options: &InversionOptions,
    cache_dir: &Path,
    progress: Progress,
) -> Result<InversionResult, InversionError> {
    let t0 = Instant::now();
    options.validate()?;
    if let Some(t) = options.temperature_c {
        targets.to_equivalent_ages(t)?;
    }
    let batch = options.batch(RunCache::on_disk(cache_dir)?);
    let counter = SimulationCounter::new(progress);
    let outs = run_batch(&targets.targets, &batch, &counter, (0.0, 1.0))?;
    let (forward_runs, simulations) = totals(outs.iter());
    Ok(InversionResult {
        source: targets.source,
        measurement_temperature_c: options.temperature_c.unwrap_or(20.0),
        ages_are_equivalent_at_20c: options.temperature_c.is_some(),
        options: options.clone(),
        stop_scatter_s: PAPER_STOP_SCATTER_S,
        cache_dir: cache_dir.display().to_string(),
        forward_runs,
        simulations,
        cache_hits: forward_runs - simulations,
        wall_time_s: t0.elapsed().as_secs_f64(),
        inverse: InversionEntry::zip(targets.targets, outs),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn options_convert_to_si_and_validate() {
        let o = InversionOptions::default();
        let si = o.inverse_options();
        assert_eq!(si.spread_tol_rel, 0.01);
        assert_eq!(si.stop_scatter_s, 0.05);
        assert!((si.spread_scatter_m - 0.005).abs() < 1e-15);
        assert!(o.validate().is_ok());
        let bad = InversionOptions {
            particle_size_mm: 8.0,
            ..Default::default()
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("below 8 mm"));
        let bad = InversionOptions {
            stop_tol_s: -1.0,
            ..Default::default()
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .starts_with("invalid option: stop-time tolerance"));
    }

    #[test]
    fn case_config_uses_the_mix_density() {
        let c = case_config("Case-1");
        let mix = paper_case("Case-1").unwrap().design().density_kg_m3;
        assert_eq!(c.density_kg_m3, mix);
        assert_eq!(case_config("user-mix").density_kg_m3, 1191.0);
        assert_eq!(c.rheology.critical_shear_rate_per_s, 0.05);
    }
}
