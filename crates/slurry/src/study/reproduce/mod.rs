//! The `reproduce` study: the paper's whole study on its built-in data.
//!
//! Stages: mix design (Tables 1–2); forward flow runs with the paper's Table 8
//! parameters; the inverse analysis; the ageing fits (Eq. 8, Eq. 9, linear build-up) with
//! the paper-consistency lines; working time; bleeding (1-D and MPS models); the Fig. 10
//! flow snapshot. Forward runs go through the run cache, so a repeated call with the same
//! code and settings only re-renders.

mod bleeding;
mod fits;
mod forward;
mod mix;
mod snapshot;

pub use bleeding::{Bleed1dRow, BleedMpsRow, BleedOutcome, BleedRow};
pub use fits::{inverted_points, InvertedFits, ReproduceFits, WorkingTimeDetail};
pub use forward::ForwardRow;
pub use mix::{MixRow, VolumeFractions};
pub use snapshot::{Shot, Snapshot, SnapshotError};

use super::fits::FitsError;
use super::inversion::{run_batch, totals, Batch, InversionError, SimulationCounter};
use super::posterior_inversion::{self, PosteriorInversion, PosteriorInversionOptions};
use super::progress::Progress;
use super::targets::{paper_targets, PAPER_STOP_SCATTER_S};
use super::InversionEntry;
use crate::emulator::builtin::{builtin, BUILTIN_SOURCE};
use crate::inverse::{CacheError, InverseOptions, RunCache};
use crate::mix::MixError;
use crate::paper::paper;
use crate::temperature::{Arrhenius, EquivalentAge, TemperatureError};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

/// Particle size of `--quick` (mm): the coarsest the 80 mm cylinder allows with margin.
pub const QUICK_PARTICLE_SIZE_MM: f64 = 7.0;

/// Resolution of the study.
#[derive(Clone, Copy, PartialEq, Eq, Debug, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Fidelity {
    /// The paper's 2 mm flow particles.
    Paper,
}

/// Options of the `reproduce` study (the CLI flattens this struct).
#[derive(Clone, Debug, Default, PartialEq, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
pub struct ReproduceOptions {
    /// Coarse, fast run (the default): 7 mm flow particles, single inversion pass;
    /// about 5–10 minutes on 2 cores.
    #[cfg_attr(feature = "clap", arg(long, conflicts_with = "fidelity"))]
    pub quick: bool,
    /// `paper`: the paper's 2 mm flow particles, inversion refined from a 6 mm pass
    /// (hours on 2 cores).
    #[cfg_attr(feature = "clap", arg(long, value_enum))]
    pub fidelity: Option<Fidelity>,
    /// Site temperature (°C, −10 to 60; default 20, the paper's). Changes the working time
    /// through the Arrhenius equivalent age (E_a 33.5 kJ/mol, docs/engineering-answers.md);
    /// the flow and bleeding runs stay at the paper's 20 °C.
    #[cfg_attr(feature = "clap", arg(long, value_name = "C"))]
    pub temperature: Option<f64>,
    /// Invert by repeated MPS runs at the flow particle size (the direct inversion;
    /// minutes at 7 mm, hours at 2 mm) instead of the posterior on the built-in
    /// flow-test emulator (the default, seconds).
    #[cfg_attr(feature = "clap", arg(long))]
    pub mps_inversion: bool,
}

impl ReproduceOptions {
    /// The paper's resolution (2 mm flow particles).
    pub fn paper_fidelity(&self) -> bool {
        self.fidelity == Some(Fidelity::Paper)
    }

    /// Flow particle size (mm) and the optional coarse inversion pass (mm).
    pub fn flow_particle_sizes_mm(&self) -> (f64, Option<f64>) {
        if self.paper_fidelity() {
            (2.0, Some(6.0))
        } else {
            (QUICK_PARTICLE_SIZE_MM, None)
        }
    }

    /// Particle size of the MPS bleeding model (m).
    pub fn bleeding_particle_size_m(&self) -> f64 {
        if self.paper_fidelity() {
            1e-3
        } else {
            2.5e-3
        }
    }

    /// Site temperature (°C).
    pub fn site_temperature_c(&self) -> f64 {
        self.temperature.unwrap_or(20.0)
    }
}

/// Errors of the study (a failed forward run, inversion or bleeding model is a row of the
/// result instead).
#[derive(Debug, thiserror::Error)]
pub enum ReproduceError {
    /// Bad site temperature.
    #[error(transparent)]
    Temperature(#[from] TemperatureError),
    /// A paper case is missing.
    #[error(transparent)]
    Mix(#[from] MixError),
    /// The inversion batch could not start.
    #[error(transparent)]
    Inversion(#[from] InversionError),
    /// A fit failed.
    #[error(transparent)]
    Fits(#[from] FitsError),
    /// The run cache could not be opened.
    #[error(transparent)]
    Cache(#[from] CacheError),
    /// The built-in emulator could not be loaded.
    #[error("{0}")]
    Emulator(String),
}

/// Totals of the inversion's forward runs.
#[derive(Clone, Debug, Serialize)]
pub struct InverseRuns {
    /// Forward runs used.
    pub forward_runs: usize,
    /// Simulated in this call.
    pub simulations: usize,
    /// From the cache.
    pub cache_hits: usize,
    /// The cache directory.
    pub cache_dir: String,
    /// Particle size (mm).
    pub particle_size_mm: f64,
    /// Coarse pass (mm).
    pub coarse_particle_size_mm: Option<f64>,
}

/// The result of [`run`]: the `reproduce` summary without its figure lists.
#[derive(Debug, Serialize)]
pub struct ReproduceResult {
    /// The paper's cases, in Table 1 order.
    #[serde(skip)]
    pub cases: Vec<String>,
    /// The inversion options.
    #[serde(skip)]
    pub inverse_options: InverseOptions,
    /// Stage 1: mix design.
    pub mix: Vec<MixRow>,
    /// Stage 2: forward runs with Table 8.
    pub forward_table8: Vec<ForwardRow>,
    /// Stage 3: the inversions (the posterior medians and 90 % intervals in this shape
    /// when the emulator inverts).
    pub inverse: Vec<InversionEntry>,
    /// Stage 3 on the emulator: the posterior per age (None with `--mps-inversion`).
    pub posterior: Option<PosteriorInversion>,
    /// Stage 3: forward-run totals.
    pub inverse_runs: InverseRuns,
    /// Stage 4: fits per case.
    pub fits: BTreeMap<String, ReproduceFits>,
    /// Stage 5: working time on the fitted Eq. 8 at the site temperature (min).
    pub working_time_min: BTreeMap<String, Option<f64>>,
    /// Site temperature (°C).
    pub site_temperature_c: f64,
    /// Stage 5: working-time detail.
    pub working_time: BTreeMap<String, WorkingTimeDetail>,
    /// Stage 6: bleeding.
    pub bleeding: Vec<BleedRow>,
    /// Stage 7: the Fig. 10 run (absent if it failed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub snapshot: Option<Snapshot>,
    /// Why the Fig. 10 run failed.
    #[serde(skip)]
    pub snapshot_error: Option<String>,
    /// Wall time of the study (s).
    pub wall_time_s: f64,
    /// `quick` or `paper`.
    pub fidelity: &'static str,
    /// Flow particle size (mm).
    pub particle_size_mm: f64,
    /// Forward simulations run in this call.
    pub simulations: usize,
}

/// The inversion stage: the paper's targets, default options (stoppage-time scatter
/// [`PAPER_STOP_SCATTER_S`]).
fn inversion_stage(
    l0_mm: f64,
    coarse_mm: Option<f64>,
    cache: RunCache,
    counter: &SimulationCounter,
) -> Result<(Vec<InversionEntry>, InverseOptions), ReproduceError> {
    let targets = paper_targets("all")?.targets;
    let batch = Batch {
        l0_m: l0_mm * 1e-3,
        coarse_l0_m: coarse_mm.map(|c| c * 1e-3),
        options: InverseOptions {
            stop_scatter_s: PAPER_STOP_SCATTER_S,
            ..Default::default()
        },
        cache,
    };
    let outs = run_batch(&targets, &batch, counter, (0.2, 0.85))?;
    Ok((InversionEntry::zip(targets, outs), batch.options))
}

/// The inversion stage on the built-in emulator: the posterior of every paper target.
fn posterior_stage() -> Result<(Vec<InversionEntry>, PosteriorInversion), ReproduceError> {
    let targets = paper_targets("all")?;
    let emulator = builtin().map_err(|e| ReproduceError::Emulator(e.to_string()))?;
    let post = posterior_inversion::run(
        &targets.targets,
        &targets.source,
        &emulator,
        BUILTIN_SOURCE,
        &PosteriorInversionOptions::default(),
    );
    let entries = post
        .entries
        .iter()
        .zip(&targets.targets)
        .map(|(e, t)| e.to_inversion_entry(t))
        .collect();
    Ok((entries, post))
}

/// Stage 7: the Fig. 10 run of Case-1 at 0 min with our inverted τy, η (Table 8's if
/// that inversion failed).
fn snapshot_stage(inverse: &[InversionEntry], l0_mm: f64) -> Result<Snapshot, SnapshotError> {
    let snap_case = "Case-1";
    let snap = inverse
        .iter()
        .find(|e| e.target.case == snap_case && e.target.age_min == 0.0 && e.outcome.is_ok())
        .and_then(|e| e.outcome.as_ref().ok())
        .map(|r| (r.yield_stress_pa, r.plastic_viscosity_pa_s));
    let (sty, seta, src) = match snap {
        Some((a, b)) => (a, b, "inverted"),
        None => (1.8, 0.09, "Table 8"),
    };
    snapshot::snapshot(snap_case, sty, seta, l0_mm * 1e-3, src)
}

/// The whole study with `options`, forward runs cached in `cache_dir`.
pub fn run(
    options: &ReproduceOptions,
    cache_dir: &Path,
    progress: Progress,
) -> Result<ReproduceResult, ReproduceError> {
    let t0 = Instant::now();
    let site_temperature_c = options.site_temperature_c();
    let site_clock = EquivalentAge::constant(Arrhenius::default(), site_temperature_c)?;
    let (l0_mm, coarse_mm) = options.flow_particle_sizes_mm();
    let cache = RunCache::on_disk(cache_dir)?;
    let p = paper();
    let cases: Vec<String> = p.case_names().iter().map(|s| s.to_string()).collect();
    let counter = SimulationCounter::new(progress);
    counter.stage(0.01, "mix design");
    let mix = mix::mix_rows(&cases)?;
    counter.stage(0.03, "forward flow runs with Table 8");
    let forward_table8 = forward::forward_table8(&cases, l0_mm, &cache, &counter);
    counter.stage(0.2, "inverse analysis");
    let (inverse, inverse_options, posterior) = if options.mps_inversion {
        let (i, o) = inversion_stage(l0_mm, coarse_mm, cache, &counter)?;
        (i, o, None)
    } else {
        let (i, post) = posterior_stage()?;
        (i, InverseOptions::default(), Some(post))
    };
    let (forward_runs, sims) = totals_of(&inverse);
    counter.stage(0.87, "ageing fits");
    let mut fits = BTreeMap::new();
    for c in &cases {
        let f = fits::reproduce_fits(p, c, &inverse, &site_clock, site_temperature_c)?;
        fits.insert(c.clone(), f);
    }
    counter.stage(0.9, "bleeding (1-D and MPS models)");
    let bleeding = bleeding::bleeding(&cases, options.bleeding_particle_size_m());
    counter.stage(0.93, "flow snapshot");
    // Fig. 10 from a real resolution: 3 mm (one forward run), 2 mm at paper fidelity.
    let snap_l0_mm = if options.paper_fidelity() { 2.0 } else { 3.0 };
    let snap = snapshot_stage(&inverse, snap_l0_mm);
    Ok(ReproduceResult {
        inverse_runs: InverseRuns {
            forward_runs,
            simulations: sims,
            cache_hits: forward_runs - sims,
            cache_dir: cache_dir.display().to_string(),
            particle_size_mm: l0_mm,
            coarse_particle_size_mm: coarse_mm,
        },
        working_time_min: fits
            .iter()
            .map(|(c, f)| (c.clone(), f.at_site_temperature_min))
            .collect(),
        working_time: fits
            .iter()
            .map(|(c, f)| (c.clone(), f.working_time_detail()))
            .collect(),
        cases,
        inverse_options,
        mix,
        forward_table8,
        inverse,
        posterior,
        fits,
        site_temperature_c,
        bleeding,
        snapshot_error: snap.as_ref().err().map(|e| e.to_string()),
        snapshot: snap.ok(),
        wall_time_s: t0.elapsed().as_secs_f64(),
        fidelity: if options.paper_fidelity() {
            "paper"
        } else {
            "quick"
        },
        particle_size_mm: l0_mm,
        simulations: counter.simulations(),
    })
}

/// (forward runs used, simulations) of the inversions.
fn totals_of(entries: &[InversionEntry]) -> (usize, usize) {
    totals(entries.iter().map(|e| &e.outcome))
}
