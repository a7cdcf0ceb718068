//! Inverse analysis of the cylinder flow test (paper §3.3, Figure 7, Table 8): find the
//! yield stress τy and plastic viscosity η that reproduce a measured spread and
//! stoppage time.
//!
//! The forward model is anything that implements [`FlowModel`]: the 3-D MPS flow test
//! ([`MpsFlowModel`]) or, in tests, an analytic stand-in. Every forward run goes through
//! a [`RunCache`] keyed by the model's full description and the two parameters, so a
//! repeated inversion (or one that revisits a point) costs nothing.
//!
//! ## Algorithm ([`invert`])
//!
//! 1. **Start** from the Roussel–Coussot (2005) thin-layer stop solution inverted for
//!    the measured spread, τy = 225 ρ g Ω² / (128 π² R⁵) (R = spread / 2), at the
//!    initial viscosity [`InverseOptions::eta_initial_pa_s`].
//! 2. **τy on the spread** at fixed η: the spread decreases monotonically with τy. Steps
//!    are taken on ln s against ln τy (the thin-layer law is a straight line there with
//!    slope −1/5, used until two points give a secant); as soon as two runs bracket the
//!    target, the step is the secant of the bracket (regula falsi, Illinois variant),
//!    bisection if the secant leaves it; the search also stops when the bracket is
//!    narrower than [`InverseOptions::tau_resolution_rel`] (the spread of a coarse model
//!    moves in particle-sized steps). A pair of runs in which a larger τy gives a
//!    larger spread (beyond [`InverseOptions::monotone_slack_rel`]) stops the inversion with
//!    [`InverseError::NotMonotone`]; a target that stays outside the spreads at the
//!    τy bounds gives [`InverseError::NoBracket`].
//! 3. **η on the stoppage time along the spread-matching curve**: for every trial η,
//!    τy is re-solved as in 2 (warm-started by ln–ln extrapolation of the earlier
//!    (η, τy) pairs), because the spread depends on η as well (at 6–7 mm particles
//!    η = 0.3 → 1.2 Pa·s shrinks the spread by 10 %). The steps: ×4 (or ÷4) in the
//!    direction that moves the stop time toward the target, expanding until the target
//!    is bracketed, then regula falsi on ln η. If η changes the stop time by less than half
//!    the tolerance in both directions, the outcome is [`EtaStatus::Insensitive`] with the
//!    observed range, and η stays at its initial value: the stop time does *not*
//!    determine η then, and nothing pretends it does. A target outside the reachable
//!    range gives [`EtaStatus::OutOfRange`] (closest end reported).
//! 4. An optional **fine pass** repeats 2–3 on a second model (finer particles) starting
//!    from the coarse result and its local slope.
//!
//! The **uncertainty** implied by the measurement scatter is the linearised response
//! from the final local slopes: τy at spread ± [`InverseOptions::spread_scatter_m`] and
//! η at stop time ± [`InverseOptions::stop_scatter_s`] (the paper's 0.3–0.4 s range is
//! 0.35 ± 0.05 s). It needs no extra forward runs; it is `None` where the slope is
//! unknown or zero (η insensitive).

use crate::flow_test::{run_flow, FlowError, FlowTestConfig};
use crate::rheology::RheologyParams;
use mps_core::params::SolverParams;
use mps_core::runner::RunOptions;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// One forward run's measurements.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Forward {
    /// Spread diameter (m; the paper's two-line mean).
    pub spread_m: f64,
    /// Stoppage time (s); None if the flow had not stopped at the end of the run.
    pub stop_time_s: Option<f64>,
    /// Time steps of the run (0 for analytic models).
    pub steps: u64,
    /// Wall-clock time of the run (s).
    pub wall_time_s: f64,
    /// Fluid particles (0 for analytic models).
    pub fluid_particles: usize,
    /// The slurry reached the edge of the plate even after one retry on a 1.6× larger
    /// plate: `spread_m` is then the plate diameter, a lower bound.
    #[serde(default)]
    pub reached_plate_edge: bool,
}

#[cfg(test)]
mod source_hash;

/// Hash of the solver sources (every `.rs` file of `mps-core/src` and `slurry/src`, made
/// by the build script): part of every MPS cache key, so runs of other code are never
/// reused.
pub const SOLVER_SOURCE_HASH: &str = env!("SLURRY_SOLVER_HASH");

/// A forward model of the flow test: parameters in, spread and stoppage time out.
pub trait FlowModel: Sync {
    /// Everything except τy and η that determines the result (configuration, particle
    /// size, solver settings, code: [`SOLVER_SOURCE_HASH`]), as a string: the cache key.
    fn key(&self) -> String;

    /// Particle size of the model (m; 0 for analytic models), for reports.
    fn particle_size_m(&self) -> f64;

    /// Run once with yield stress `tau_y_pa` (Pa) and plastic viscosity `eta_pa_s` (Pa·s).
    fn run(&self, tau_y_pa: f64, eta_pa_s: f64) -> Result<Forward, ForwardError>;

    /// The analytic start value of τy (Pa) for a spread `spread_m` (m).
    fn analytic_yield_stress_pa(&self, spread_m: f64) -> f64;
}

/// A forward run that could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ForwardError {
    /// The flow-test configuration is invalid at this particle size (names the field).
    #[error("{0}")]
    Config(String),
    /// The simulation failed.
    #[error("forward run τy = {tau_y_pa} Pa, η = {eta_pa_s} Pa·s failed: {message}")]
    Run {
        /// Yield stress (Pa).
        tau_y_pa: f64,
        /// Plastic viscosity (Pa·s).
        eta_pa_s: f64,
        /// The solver's error.
        message: String,
    },
    /// The run gave no usable spread.
    #[error("forward run τy = {tau_y_pa} Pa, η = {eta_pa_s} Pa·s gave spread {spread_m} m")]
    BadSpread {
        /// Yield stress (Pa).
        tau_y_pa: f64,
        /// Plastic viscosity (Pa·s).
        eta_pa_s: f64,
        /// The spread it gave (m).
        spread_m: f64,
    },
    /// The run cache failed.
    #[error(transparent)]
    Cache(#[from] CacheError),
}

/// The run cache could not be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CacheError {
    /// The cache directory could not be created.
    #[error("creating cache directory {}: {message}", .dir.display())]
    CreateDir {
        /// The directory.
        dir: PathBuf,
        /// The I/O error.
        message: String,
    },
    /// A cache file could not be written.
    #[error("writing cache file {}: {message}", .path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        message: String,
    },
    /// An entry could not be encoded as JSON.
    #[error("{0}")]
    Encode(String),
}

/// An inversion option out of range (the message names the option).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct OptionsError(pub String);

/// Roussel–Coussot (2005) thin-layer stop solution inverted for the yield stress (Pa):
/// τy = 225 ρ g Ω² / (128 π² R⁵) with R = `spread_m` / 2.
pub fn roussel_coussot_yield_stress_pa(
    density_kg_m3: f64,
    gravity_m_s2: f64,
    volume_m3: f64,
    spread_m: f64,
) -> f64 {
    let r = 0.5 * spread_m;
    225.0 * density_kg_m3 * gravity_m_s2 * volume_m3.powi(2)
        / (128.0 * std::f64::consts::PI.powi(2) * r.powi(5))
}

/// The 3-D MPS cylinder flow test as a forward model.
#[derive(Clone, Debug)]
pub struct MpsFlowModel {
    /// Flow-test set-up; its rheology's τy and η are replaced per run (γ̇c and the law
    /// are kept).
    pub config: FlowTestConfig,
    /// Solver parameters (particle size `spacing`).
    pub solver: SolverParams,
}

impl MpsFlowModel {
    /// A model of `config` at particle size `l0_m` with default solver settings;
    /// checks the configuration (the error names the field).
    pub fn new(config: FlowTestConfig, l0_m: f64) -> Result<Self, ForwardError> {
        config
            .validate(l0_m)
            .map_err(|e| ForwardError::Config(e.to_string()))?;
        Ok(Self {
            config,
            solver: SolverParams {
                spacing: l0_m,
                ..Default::default()
            },
        })
    }
}

impl FlowModel for MpsFlowModel {
    fn key(&self) -> String {
        let mut c = self.config.clone();
        c.rheology.yield_stress_pa = 0.0;
        c.rheology.plastic_viscosity_pa_s = 0.0;
        format!(
            "mps-3d src={} config={} solver={}",
            SOLVER_SOURCE_HASH,
            serde_json::to_string(&c).unwrap_or_default(),
            serde_json::to_string(&self.solver).unwrap_or_default()
        )
    }

    fn particle_size_m(&self) -> f64 {
        self.solver.spacing
    }

    fn run(&self, tau_y_pa: f64, eta_pa_s: f64) -> Result<Forward, ForwardError> {
        let mut cfg = self.config.clone();
        cfg.rheology = RheologyParams {
            yield_stress_pa: tau_y_pa,
            plastic_viscosity_pa_s: eta_pa_s,
            ..self.config.rheology
        };
        let fail = |e: FlowError| ForwardError::Run {
            tau_y_pa,
            eta_pa_s,
            message: e.to_string(),
        };
        // A low-viscosity slurry overshoots the thin-layer stop radius the default plate
        // is sized for: retry once on a 1.6× larger plate, then report a lower bound.
        for attempt in 0..2 {
            match run_flow::<3>(&cfg, &self.solver, &RunOptions::default(), &mut |_| {}) {
                Ok(out) => {
                    return Ok(Forward {
                        spread_m: out.result.spread_m,
                        stop_time_s: out.result.stop_time_s,
                        steps: out.stats.steps,
                        wall_time_s: out.stats.wall_time_s,
                        fluid_particles: out.setup.fluid_particles,
                        reached_plate_edge: false,
                    })
                }
                Err(FlowError::PlateEdge { radius_mm, .. }) => {
                    let r = radius_mm * 1e-3;
                    if attempt == 1 {
                        return Ok(Forward {
                            spread_m: 2.0 * r,
                            stop_time_s: None,
                            steps: 0,
                            wall_time_s: 0.0,
                            fluid_particles: 0,
                            reached_plate_edge: true,
                        });
                    }
                    cfg.plate_radius_m = Some(1.6 * r);
                }
                Err(e) => return Err(fail(e)),
            }
        }
        unreachable!("the loop returns")
    }

    fn analytic_yield_stress_pa(&self, spread_m: f64) -> f64 {
        roussel_coussot_yield_stress_pa(
            self.config.density_kg_m3,
            self.config.gravity_m_s2,
            self.config.sample_volume_m3(),
            spread_m,
        )
    }
}

/// Round to 4 significant digits: the parameters a forward run actually uses (so that
/// cache keys are short and revisited points hit).
pub fn round_param(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    format!("{x:.3e}").parse().unwrap_or(x)
}

/// 64-bit FNV-1a hash (stable across platforms and versions), for cache file names.
pub fn fnv1a64(s: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in s.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// A cache entry on disk (one JSON file per run).
#[derive(Clone, Debug, Serialize, Deserialize)]
struct CacheEntry {
    key: String,
    tau_y_pa: f64,
    eta_pa_s: f64,
    forward: Forward,
}

/// Cache of forward runs by (model key, τy, η): in memory, and optionally on disk as one
/// JSON file per run (`DIR/run-<hash>.json`, written atomically; the file holds the full
/// key, which is compared on read). Safe to share between threads.
#[derive(Debug, Default)]
pub struct RunCache {
    dir: Option<PathBuf>,
    mem: Mutex<HashMap<String, Forward>>,
}

impl RunCache {
    /// An in-memory cache only.
    pub fn in_memory() -> Self {
        Self::default()
    }

    /// A cache persisted in `dir` (created if missing).
    pub fn on_disk(dir: &Path) -> Result<Self, CacheError> {
        std::fs::create_dir_all(dir).map_err(|e| CacheError::CreateDir {
            dir: dir.to_path_buf(),
            message: e.to_string(),
        })?;
        Ok(Self {
            dir: Some(dir.to_path_buf()),
            mem: Mutex::new(HashMap::new()),
        })
    }

    /// The cache directory, if persisted.
    pub fn dir(&self) -> Option<&Path> {
        self.dir.as_deref()
    }

    fn full_key(model_key: &str, tau_y_pa: f64, eta_pa_s: f64) -> String {
        format!("{model_key} tau_y_pa={tau_y_pa:e} eta_pa_s={eta_pa_s:e}")
    }

    fn file(&self, key: &str) -> Option<PathBuf> {
        self.dir
            .as_ref()
            .map(|d| d.join(format!("run-{:016x}.json", fnv1a64(key))))
    }

    /// A cached result, if any.
    pub fn get(&self, model_key: &str, tau_y_pa: f64, eta_pa_s: f64) -> Option<Forward> {
        let key = Self::full_key(model_key, tau_y_pa, eta_pa_s);
        if let Some(f) = self.mem.lock().ok()?.get(&key) {
            return Some(f.clone());
        }
        let text = std::fs::read_to_string(self.file(&key)?).ok()?;
        let e: CacheEntry = serde_json::from_str(&text).ok()?;
        if e.key != key {
            return None;
        }
        self.mem.lock().ok()?.insert(key, e.forward.clone());
        Some(e.forward)
    }

    /// Store a result (in memory, and on disk if persisted).
    pub fn put(
        &self,
        model_key: &str,
        tau_y_pa: f64,
        eta_pa_s: f64,
        f: &Forward,
    ) -> Result<(), CacheError> {
        let key = Self::full_key(model_key, tau_y_pa, eta_pa_s);
        if let Some(path) = self.file(&key) {
            let e = CacheEntry {
                key: key.clone(),
                tau_y_pa,
                eta_pa_s,
                forward: f.clone(),
            };
            let text =
                serde_json::to_string_pretty(&e).map_err(|e| CacheError::Encode(e.to_string()))?;
            mps_core::io::write_atomic(&path, text.as_bytes()).map_err(|e| CacheError::Write {
                path: path.clone(),
                message: e.to_string(),
            })?;
        }
        if let Ok(mut m) = self.mem.lock() {
            m.insert(key, f.clone());
        }
        Ok(())
    }
}

/// What to match for one age.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Target {
    /// Case name (for reports).
    pub case: String,
    /// Slurry age (min).
    pub age_min: f64,
    /// Measured spread (m).
    pub spread_m: f64,
    /// Measured stoppage time (s); None: η is not fitted (kept at its initial value).
    pub stop_time_s: Option<f64>,
    /// Slurry density (kg/m³); None: the paper case's mix design, else 1191 (Table 2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density_kg_m3: Option<f64>,
}

/// Tolerances, bounds and scatter of the inversion.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct InverseOptions {
    /// Spread tolerance, relative (default 0.01 = 1 %).
    pub spread_tol_rel: f64,
    /// Stoppage-time tolerance (s, default 0.02).
    pub stop_tol_s: f64,
    /// Initial plastic viscosity (Pa·s, default 0.3; the middle of Table 8's range).
    pub eta_initial_pa_s: f64,
    /// Yield-stress search range (Pa, default 0.05–5000).
    pub tau_bounds_pa: (f64, f64),
    /// Viscosity search range (Pa·s, default 0.01–10).
    pub eta_bounds_pa_s: (f64, f64),
    /// Most forward runs per 1-D search (default 10).
    pub max_runs_per_search: usize,
    /// Relative width of a τy bracket below which the search stops and keeps the best
    /// run (default 0.02, below the τy uncertainty from a 5 mm spread scatter). At coarse particles the two-line spread moves in steps of
    /// about one particle (4 % of 180 mm at 7 mm), so the spread tolerance may be
    /// unreachable; the result then says `spread_converged: false`.
    pub tau_resolution_rel: f64,
    /// A larger τy may give a spread larger by up to this fraction before the model
    /// counts as non-monotone (default 0.03; at least 1.5 particle sizes of the model
    /// relative to the target: the two-line spread of a particle model jumps by about one
    /// particle).
    pub monotone_slack_rel: f64,
    /// Most viscosities tried by the η search per pass (default 5; each costs a τy
    /// search, usually 1–3 runs).
    pub max_eta_points: usize,
    /// Measurement scatter of the spread for the uncertainty (m, default 0.005: half
    /// the 10 mm ring spacing of the plate).
    pub spread_scatter_m: f64,
    /// Measurement scatter of the stoppage time (s, default 0.05: the paper's
    /// 0.3–0.4 s range as 0.35 ± 0.05).
    pub stop_scatter_s: f64,
}

impl Default for InverseOptions {
    fn default() -> Self {
        Self {
            spread_tol_rel: 0.01,
            stop_tol_s: 0.02,
            eta_initial_pa_s: 0.3,
            tau_bounds_pa: (0.05, 5000.0),
            eta_bounds_pa_s: (0.01, 10.0),
            max_runs_per_search: 10,
            max_eta_points: 5,
            tau_resolution_rel: 0.02,
            monotone_slack_rel: 0.03,
            spread_scatter_m: 0.005,
            stop_scatter_s: 0.05,
        }
    }
}

impl InverseOptions {
    /// Range checks; the error names the option.
    pub fn validate(&self) -> Result<(), OptionsError> {
        let err = |m: String| Err(OptionsError(m));
        let pos = |name: &str, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                err(format!("{name} = {v}: must be > 0"))
            }
        };
        pos("spread tolerance", self.spread_tol_rel)?;
        if self.spread_tol_rel >= 0.5 {
            return err(format!(
                "spread tolerance = {}: must be < 0.5 (50 %)",
                self.spread_tol_rel
            ));
        }
        pos("stop-time tolerance (s)", self.stop_tol_s)?;
        pos("initial viscosity (Pa·s)", self.eta_initial_pa_s)?;
        pos("spread scatter (m)", self.spread_scatter_m)?;
        pos("stop-time scatter (s)", self.stop_scatter_s)?;
        pos("τy resolution", self.tau_resolution_rel)?;
        if !(self.monotone_slack_rel >= 0.0 && self.monotone_slack_rel < 0.5) {
            return err(format!(
                "monotone slack = {}: must be in [0, 0.5)",
                self.monotone_slack_rel
            ));
        }
        for (name, (lo, hi)) in [
            ("yield-stress bounds (Pa)", self.tau_bounds_pa),
            ("viscosity bounds (Pa·s)", self.eta_bounds_pa_s),
        ] {
            pos(name, lo)?;
            if !(hi > lo && hi.is_finite()) {
                return err(format!("{name}: upper {hi} must exceed lower {lo}"));
            }
        }
        if !(self.eta_initial_pa_s >= self.eta_bounds_pa_s.0
            && self.eta_initial_pa_s <= self.eta_bounds_pa_s.1)
        {
            return err(format!(
                "initial viscosity {} Pa·s is outside the bounds {:?}",
                self.eta_initial_pa_s, self.eta_bounds_pa_s
            ));
        }
        if self.max_runs_per_search < 2 || self.max_eta_points < 1 {
            return err("max_runs_per_search must be >= 2 and max_eta_points >= 1".into());
        }
        Ok(())
    }
}

/// Errors of the inversion.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum InverseError {
    /// Bad options or target.
    #[error("{0}")]
    Input(String),
    /// A forward run failed.
    #[error(transparent)]
    Forward(#[from] ForwardError),
    /// The spread did not decrease with τy (beyond [`InverseOptions::monotone_slack_rel`]).
    #[error("{case} at {age_min} min: the simulated spread is not monotone decreasing in the yield stress: τy = {tau_lo_pa:.4} Pa gives {spread_lo_mm:.1} mm but the larger τy = {tau_hi_pa:.4} Pa gives {spread_hi_mm:.1} mm (η = {eta_pa_s} Pa·s); cannot bracket the measured {target_mm:.1} mm")]
    NotMonotone {
        /// Case.
        case: String,
        /// Age (min).
        age_min: f64,
        /// Smaller yield stress (Pa).
        tau_lo_pa: f64,
        /// Its spread (mm).
        spread_lo_mm: f64,
        /// Larger yield stress (Pa).
        tau_hi_pa: f64,
        /// Its (larger) spread (mm).
        spread_hi_mm: f64,
        /// Viscosity (Pa·s).
        eta_pa_s: f64,
        /// Target spread (mm).
        target_mm: f64,
    },
    /// The target spread lies outside what the τy range gives.
    #[error("{case} at {age_min} min: the measured spread {target_mm:.1} mm cannot be bracketed: τy = {tau_pa} Pa (search bound) gives {spread_mm:.1} mm")]
    NoBracket {
        /// Case.
        case: String,
        /// Age (min).
        age_min: f64,
        /// The bound reached (Pa).
        tau_pa: f64,
        /// Spread there (mm).
        spread_mm: f64,
        /// Target (mm).
        target_mm: f64,
    },
}

/// One forward run of an inversion, as reported.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// Pass: 0 coarse (or the only pass), 1 fine.
    pub pass: usize,
    /// Particle size of the model (m).
    pub particle_size_m: f64,
    /// What the run was for: `tau-search` (τy at the initial η) or `eta-search` (a τy
    /// search at a trial η).
    pub purpose: String,
    /// Yield stress (Pa).
    pub tau_y_pa: f64,
    /// Plastic viscosity (Pa·s).
    pub eta_pa_s: f64,
    /// The measurements.
    pub forward: Forward,
    /// Served from the cache (no simulation).
    pub cached: bool,
}

/// How the viscosity search ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "status", rename_all = "kebab-case")]
pub enum EtaStatus {
    /// Stop time within tolerance.
    Matched,
    /// No stop time given: η kept at its initial value.
    NoTarget,
    /// Changing η by ×4 and ÷4 moved the stop time by less than half the tolerance:
    /// the stop time does not determine η; η kept at its initial value.
    Insensitive {
        /// Shortest stop time seen (s).
        stop_min_s: f64,
        /// Longest stop time seen (s).
        stop_max_s: f64,
    },
    /// The target lies outside the stop times reachable within the η bounds; η is the
    /// closest end.
    OutOfRange {
        /// Shortest stop time seen (s).
        stop_min_s: f64,
        /// Longest stop time seen (s).
        stop_max_s: f64,
    },
    /// The search used its run budget without meeting the tolerance.
    NotConverged,
}

impl EtaStatus {
    /// Short name for tables.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Matched => "matched",
            Self::NoTarget => "no target",
            Self::Insensitive { .. } => "insensitive",
            Self::OutOfRange { .. } => "out of range",
            Self::NotConverged => "not converged",
        }
    }
}

/// Result of one inversion (one case and age).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct InverseResult {
    /// The target.
    pub target: Target,
    /// Analytic start value of τy (Pa, Roussel–Coussot).
    pub analytic_yield_stress_pa: f64,
    /// Inverted yield stress (Pa).
    pub yield_stress_pa: f64,
    /// Inverted plastic viscosity (Pa·s).
    pub plastic_viscosity_pa_s: f64,
    /// Simulated spread at the result (m).
    pub spread_simulated_m: f64,
    /// Simulated stoppage time at the result (s).
    pub stop_time_simulated_s: Option<f64>,
    /// (simulated − measured) / measured spread.
    pub spread_residual_rel: f64,
    /// Simulated − measured stoppage time (s).
    pub stop_residual_s: Option<f64>,
    /// Spread within tolerance.
    pub spread_converged: bool,
    /// The viscosity search's outcome.
    pub eta_status: EtaStatus,
    /// τy range implied by spread ± the scatter (Pa; linearised), if known.
    pub yield_stress_range_pa: Option<(f64, f64)>,
    /// η range implied by stop time ± the scatter (Pa·s; linearised), if known.
    pub viscosity_range_pa_s: Option<(f64, f64)>,
    /// Local sensitivity d ln(spread) / d ln(τy) at the result.
    pub dlns_dlntau: Option<f64>,
    /// Local sensitivity d(stop time) / d ln(η) at the result (s).
    pub dt_dlneta_s: Option<f64>,
    /// Every forward run, in order.
    pub runs: Vec<RunRecord>,
    /// Forward runs simulated (not served from the cache).
    pub simulations: usize,
    /// Forward runs served from the cache.
    pub cache_hits: usize,
}

/// Runs one model through the cache and records what it did.
struct Evaluator<'a> {
    model: &'a dyn FlowModel,
    key: String,
    cache: &'a RunCache,
    pass: usize,
    runs: &'a mut Vec<RunRecord>,
}

impl Evaluator<'_> {
    fn eval(&mut self, tau: f64, eta: f64, purpose: &str) -> Result<Forward, InverseError> {
        let (tau, eta) = (round_param(tau), round_param(eta));
        let (f, cached) = match self.cache.get(&self.key, tau, eta) {
            Some(f) => (f, true),
            None => {
                let f = self.model.run(tau, eta)?;
                if !(f.spread_m.is_finite() && f.spread_m > 0.0) {
                    return Err(ForwardError::BadSpread {
                        tau_y_pa: tau,
                        eta_pa_s: eta,
                        spread_m: f.spread_m,
                    }
                    .into());
                }
                self.cache
                    .put(&self.key, tau, eta, &f)
                    .map_err(ForwardError::from)?;
                (f, false)
            }
        };
        self.runs.push(RunRecord {
            pass: self.pass,
            particle_size_m: self.model.particle_size_m(),
            purpose: purpose.to_string(),
            tau_y_pa: tau,
            eta_pa_s: eta,
            forward: f.clone(),
            cached,
        });
        Ok(f)
    }
}

/// Outcome of the τy search.
struct TauSolve {
    tau: f64,
    f: Forward,
    slope: Option<f64>,
}

/// Solve spread(τy) = target at fixed η. `slope0` is the assumed d ln s / d ln τ.
fn solve_tau(
    ev: &mut Evaluator,
    t: &Target,
    o: &InverseOptions,
    eta: f64,
    tau0: f64,
    slope0: f64,
    label: &str,
) -> Result<TauSolve, InverseError> {
    let ls_t = t.spread_m.ln();
    let slack = o
        .monotone_slack_rel
        .max(1.5 * ev.model.particle_size_m() / t.spread_m);
    let (lo_b, hi_b) = o.tau_bounds_pa;
    let mut pts: Vec<(f64, Forward)> = Vec::new();
    let mut tau = round_param(tau0.clamp(lo_b, hi_b));
    let f = ev.eval(tau, eta, label)?;
    pts.push((tau, f));
    let mut last_side_sign = 0i32;
    let mut same_side_count = 0;
    for _ in 0..o.max_runs_per_search {
        // Monotonicity over all points so far.
        let mut sorted: Vec<&(f64, Forward)> = pts.iter().collect();
        sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
        for w in sorted.windows(2) {
            let (a, b) = (w[0], w[1]);
            if b.0 > a.0 && b.1.spread_m > a.1.spread_m * (1.0 + slack) {
                return Err(InverseError::NotMonotone {
                    case: t.case.clone(),
                    age_min: t.age_min,
                    tau_lo_pa: a.0,
                    spread_lo_mm: a.1.spread_m * 1e3,
                    tau_hi_pa: b.0,
                    spread_hi_mm: b.1.spread_m * 1e3,
                    eta_pa_s: eta,
                    target_mm: t.spread_m * 1e3,
                });
            }
        }
        let (tau_c, f_c) = pts.last().cloned().expect("one point");
        let slope = local_slope(&pts);
        if ((f_c.spread_m - t.spread_m) / t.spread_m).abs() <= o.spread_tol_rel {
            return Ok(TauSolve {
                tau: tau_c,
                f: f_c,
                slope,
            });
        }
        // Bracket: largest τ with spread above target, smallest τ with spread below.
        let above = pts
            .iter()
            .filter(|p| p.1.spread_m > t.spread_m)
            .max_by(|a, b| a.0.total_cmp(&b.0));
        let below = pts
            .iter()
            .filter(|p| p.1.spread_m < t.spread_m)
            .min_by(|a, b| a.0.total_cmp(&b.0));
        let next = match (above, below) {
            (Some(a), Some(b)) if a.0 < b.0 && (b.0 / a.0).ln() < o.tau_resolution_rel => {
                // The bracket is narrower than the resolution: the spread jumps across
                // the target (particle-scale steps). Keep the best run.
                break;
            }
            (Some(a), Some(b)) if a.0 < b.0 => {
                let (x0, y0) = (a.0.ln(), a.1.spread_m.ln() - ls_t);
                let (x1, y1) = (b.0.ln(), b.1.spread_m.ln() - ls_t);
                // Illinois: halve the weight of the end that stayed twice in a row.
                let side = if f_c.spread_m > t.spread_m { 1 } else { -1 };
                if side == last_side_sign {
                    same_side_count += 1;
                } else {
                    same_side_count = 0;
                }
                last_side_sign = side;
                let (mut w0, mut w1) = (y0, y1);
                if same_side_count >= 1 {
                    if side > 0 {
                        w1 *= 0.5;
                    } else {
                        w0 *= 0.5;
                    }
                }
                let mut x = x0 - w0 * (x1 - x0) / (w1 - w0);
                if !(x > x0 && x < x1 && x.is_finite()) {
                    x = 0.5 * (x0 + x1);
                }
                x.exp()
            }
            _ => {
                // No bracket yet: Newton step on ln s vs ln τ with the secant slope (if it
                // has the right sign) or the assumed one, at most a factor 8.
                // The slope is kept within [-1, -0.1]: noise or a viscosity-limited
                // spread can make the secant almost flat, and a flat secant would throw
                // the next τy far away.
                let s = slope
                    .filter(|s| *s < -1e-3)
                    .unwrap_or(slope0)
                    .clamp(-1.0, -0.1);
                let dx = ((ls_t - f_c.spread_m.ln()) / s).clamp(-8f64.ln(), 8f64.ln());
                let x = (tau_c.ln() + dx).exp().clamp(lo_b, hi_b);
                if (round_param(x) - tau_c).abs() <= 1e-12 * tau_c {
                    return Err(InverseError::NoBracket {
                        case: t.case.clone(),
                        age_min: t.age_min,
                        tau_pa: tau_c,
                        spread_mm: f_c.spread_m * 1e3,
                        target_mm: t.spread_m * 1e3,
                    });
                }
                x
            }
        };
        tau = round_param(next);
        if pts.iter().any(|p| p.0 == tau) {
            // The 4-digit grid cannot resolve further: accept the best point.
            break;
        }
        let f = ev.eval(tau, eta, label)?;
        pts.push((tau, f));
    }
    let best = pts
        .iter()
        .min_by(|a, b| {
            (a.1.spread_m - t.spread_m)
                .abs()
                .total_cmp(&(b.1.spread_m - t.spread_m).abs())
        })
        .cloned()
        .expect("one point");
    let slope = local_slope(&pts);
    Ok(TauSolve {
        tau: best.0,
        f: best.1,
        slope,
    })
}

/// d ln s / d ln τ from the two points closest to the last one (None with one point).
fn local_slope(pts: &[(f64, Forward)]) -> Option<f64> {
    let (tc, _) = pts.last()?;
    let mut others: Vec<&(f64, Forward)> = pts.iter().filter(|p| p.0 != *tc).collect();
    others.sort_by(|a, b| {
        (a.0.ln() - tc.ln())
            .abs()
            .total_cmp(&(b.0.ln() - tc.ln()).abs())
    });
    let o = others.first()?;
    let c = pts.last()?;
    let s = (c.1.spread_m.ln() - o.1.spread_m.ln()) / (c.0.ln() - o.0.ln());
    s.is_finite().then_some(s)
}

/// Outcome of the η search.
struct EtaSolve {
    eta: f64,
    tau: f64,
    f: Forward,
    status: EtaStatus,
    slope: Option<f64>,
}

/// Stop time for comparisons: not stopped counts as +∞ (later than any target).
fn stop_of(f: &Forward) -> f64 {
    f.stop_time_s.unwrap_or(f64::INFINITY)
}

/// A run at viscosity η with τy re-solved on the spread: (τy, measurements).
type AtEta<'a> = dyn FnMut(f64) -> Result<(f64, Forward), InverseError> + 'a;

/// Solve stop(η) = target along the curve on which the spread matches (`eval` re-solves
/// τy for each η), starting from (eta0, tau0, f0).
fn solve_eta(
    o: &InverseOptions,
    eta0: f64,
    tau0: f64,
    f0: Forward,
    target_s: f64,
    eval: &mut AtEta,
) -> Result<EtaSolve, InverseError> {
    let mut taus: Vec<(f64, f64)> = vec![(eta0, tau0)];
    let (lo_b, hi_b) = o.eta_bounds_pa_s;
    let mut pts: Vec<(f64, Forward)> = vec![(eta0, f0.clone())];
    let close = |f: &Forward| (stop_of(f) - target_s).abs() <= o.stop_tol_s;
    let range = |pts: &[(f64, Forward)]| {
        let ts: Vec<f64> = pts.iter().map(|p| stop_of(&p.1)).collect();
        (
            ts.iter().cloned().fold(f64::INFINITY, f64::min),
            ts.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        )
    };
    if close(&f0) {
        return Ok(EtaSolve {
            eta: eta0,
            tau: tau0,
            f: f0,
            status: EtaStatus::Matched,
            slope: None,
        });
    }
    // Direction: assume the stop time grows with η first; flip if the data say so.
    let t0 = stop_of(&f0);
    let mut dir: f64 = if t0 < target_s { 1.0 } else { -1.0 };
    let mut flipped = false;
    for _ in 0..o.max_eta_points {
        let mut sorted = pts.clone();
        sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
        let bracket = sorted.windows(2).find_map(|w| {
            let (ya, yb) = (stop_of(&w[0].1) - target_s, stop_of(&w[1].1) - target_s);
            (ya.signum() != yb.signum()).then(|| (w[0].clone(), w[1].clone()))
        });
        let next = if let Some((a, b)) = bracket {
            let (xa, xb) = (a.0.ln(), b.0.ln());
            let (ya, yb) = (stop_of(&a.1) - target_s, stop_of(&b.1) - target_s);
            let x = if ya.is_finite() && yb.is_finite() {
                xa - ya * (xb - xa) / (yb - ya)
            } else {
                0.5 * (xa + xb)
            };
            // Keep away from the ends (guards against regula-falsi stagnation).
            let x = if x.is_finite() { x } else { 0.5 * (xa + xb) };
            x.clamp(xa + 0.1 * (xb - xa), xb - 0.1 * (xb - xa)).exp()
        } else {
            let extreme = |d: f64| -> (f64, Forward) {
                if d > 0.0 {
                    sorted.last().cloned().expect("point")
                } else {
                    sorted[0].clone()
                }
            };
            // Progress in a direction: its extreme point is closer to the target by
            // more than half the tolerance than the start.
            let progress = |d: f64| {
                let e = extreme(d);
                e.0 != eta0
                    && (stop_of(&e.1) - target_s).abs() < (t0 - target_s).abs() - 0.5 * o.stop_tol_s
            };
            let step = |d: f64| {
                let from = extreme(d).0;
                let x = round_param((from * 4f64.powf(d)).clamp(lo_b, hi_b));
                (x != from).then_some(x)
            };
            let tried = extreme(dir).0 != eta0;
            let x = if tried && !progress(dir) {
                // η had no useful effect this way: try the other once.
                if flipped {
                    None
                } else {
                    flipped = true;
                    dir = -dir;
                    step(dir)
                }
            } else {
                match step(dir) {
                    Some(x) => Some(x),
                    // At the bound: the other way only if this one did not help.
                    None if !flipped && !progress(dir) => {
                        flipped = true;
                        dir = -dir;
                        step(dir)
                    }
                    None => None,
                }
            };
            match x {
                Some(x) => x,
                None => break,
            }
        };
        let eta = round_param(next);
        if pts.iter().any(|p| p.0 == eta) {
            break;
        }
        let (tau_e, f) = eval(eta)?;
        taus.push((eta, tau_e));
        let done = close(&f);
        pts.push((eta, f));
        if done {
            break;
        }
    }
    let best = pts
        .iter()
        .min_by(|a, b| {
            (stop_of(&a.1) - target_s)
                .abs()
                .total_cmp(&(stop_of(&b.1) - target_s).abs())
        })
        .cloned()
        .expect("point");
    let (tmin, tmax) = range(&pts);
    let slope = eta_slope(&pts, best.0);
    let status = if close(&best.1) {
        EtaStatus::Matched
    } else if tmax - tmin < 0.5 * o.stop_tol_s {
        EtaStatus::Insensitive {
            stop_min_s: tmin,
            stop_max_s: tmax,
        }
    } else if target_s < tmin || target_s > tmax {
        EtaStatus::OutOfRange {
            stop_min_s: tmin,
            stop_max_s: tmax,
        }
    } else {
        EtaStatus::NotConverged
    };
    // Insensitive: the stop time does not determine η; keep the start value.
    let (eta_out, f_out) = if matches!(status, EtaStatus::Insensitive { .. }) {
        (eta0, f0)
    } else {
        (best.0, best.1)
    };
    let tau_out = taus
        .iter()
        .rev()
        .find(|(e, _)| *e == eta_out)
        .map_or(tau0, |x| x.1);
    Ok(EtaSolve {
        eta: eta_out,
        tau: tau_out,
        f: f_out,
        status,
        slope,
    })
}

/// τy expected at viscosity `eta` from earlier (η, τy*) pairs: linear in ln–ln through the
/// two nearest, the nearest alone with one pair; at most a factor 4 from the nearest.
fn predict_tau(hist: &[(f64, f64)], eta: f64) -> f64 {
    let mut h: Vec<(f64, f64)> = hist.to_vec();
    h.sort_by(|a, b| {
        (a.0.ln() - eta.ln())
            .abs()
            .total_cmp(&(b.0.ln() - eta.ln()).abs())
    });
    let (e0, t0) = h[0];
    match h.get(1) {
        Some(&(e1, t1)) if (e1.ln() - e0.ln()).abs() > 1e-9 => {
            let k = (t1.ln() - t0.ln()) / (e1.ln() - e0.ln());
            let x = t0.ln() + k * (eta.ln() - e0.ln());
            x.clamp(t0.ln() - 4f64.ln(), t0.ln() + 4f64.ln()).exp()
        }
        _ => t0,
    }
}

/// d stop / d ln η between `at` and its nearest neighbour (finite stop times only).
fn eta_slope(pts: &[(f64, Forward)], at: f64) -> Option<f64> {
    let c = pts.iter().find(|p| p.0 == at)?;
    let tc = c.1.stop_time_s?;
    let o = pts
        .iter()
        .filter(|p| p.0 != at && p.1.stop_time_s.is_some())
        .min_by(|a, b| {
            (a.0.ln() - at.ln())
                .abs()
                .total_cmp(&(b.0.ln() - at.ln()).abs())
        })?;
    let s = (tc - o.1.stop_time_s?) / (at.ln() - o.0.ln());
    s.is_finite().then_some(s)
}

/// Invert one target on `coarse` and, if given, refine on `fine`. Every forward run goes
/// through `cache`.
pub fn invert(
    target: &Target,
    coarse: &dyn FlowModel,
    fine: Option<&dyn FlowModel>,
    cache: &RunCache,
    o: &InverseOptions,
) -> Result<InverseResult, InverseError> {
    o.validate().map_err(|e| InverseError::Input(e.0))?;
    if !(target.spread_m > 0.0 && target.spread_m.is_finite()) {
        return Err(InverseError::Input(format!(
            "{} at {} min: spread {} m must be > 0",
            target.case, target.age_min, target.spread_m
        )));
    }
    if let Some(s) = target.stop_time_s {
        if !(s > 0.0 && s.is_finite()) {
            return Err(InverseError::Input(format!(
                "{} at {} min: stop time {s} s must be > 0",
                target.case, target.age_min
            )));
        }
    }
    let analytic = coarse.analytic_yield_stress_pa(target.spread_m);
    let mut runs = Vec::new();
    let mut tau = analytic;
    let mut eta = o.eta_initial_pa_s;
    let mut slope_tau = -0.2;
    let mut state: Option<(TauSolve, EtaSolve)> = None;
    let models: Vec<&dyn FlowModel> = std::iter::once(coarse).chain(fine).collect();
    for (pass, model) in models.iter().enumerate() {
        let mut ev = Evaluator {
            model: *model,
            key: model.key(),
            cache,
            pass,
            runs: &mut runs,
        };
        let ts = solve_tau(&mut ev, target, o, eta, tau, slope_tau, "tau-search")?;
        tau = ts.tau;
        if let Some(s) = ts.slope.filter(|s| *s < -1e-3) {
            slope_tau = s.clamp(-1.0, -0.1);
        }
        let es = match target.stop_time_s {
            None => EtaSolve {
                eta,
                tau,
                f: ts.f.clone(),
                status: EtaStatus::NoTarget,
                slope: None,
            },
            Some(st) => {
                // (η, τy*(η)) pairs for the warm start of each τy search.
                let mut hist: Vec<(f64, f64)> = vec![(eta, tau)];
                let mut slope_c = slope_tau;
                let mut at_eta = |e: f64| -> Result<(f64, Forward), InverseError> {
                    let pred = predict_tau(&hist, e);
                    let r = solve_tau(&mut ev, target, o, e, pred, slope_c, "eta-search")?;
                    if let Some(s) = r.slope.filter(|s| *s < -1e-3) {
                        slope_c = s.clamp(-1.0, -0.1);
                    }
                    hist.push((e, r.tau));
                    Ok((r.tau, r.f))
                };
                solve_eta(o, eta, tau, ts.f.clone(), st, &mut at_eta)?
            }
        };
        eta = es.eta;
        tau = es.tau;
        state = Some((ts, es));
    }
    let (ts, es) = state.expect("at least one pass");
    let f = es.f.clone();
    let spread_residual_rel = (f.spread_m - target.spread_m) / target.spread_m;
    let slope = ts.slope.or(Some(slope_tau)).filter(|s| *s < -1e-6);
    let tau = es.tau;
    let eta = es.eta;
    let yield_stress_range_pa = slope.map(|s| {
        let d = o.spread_scatter_m / target.spread_m;
        // Larger spread → smaller τ.
        let a = tau * (d / s).exp();
        let b = tau * (-d / s).exp();
        (a.min(b), a.max(b))
    });
    let viscosity_range_pa_s = match (&es.status, es.slope) {
        (EtaStatus::Matched, Some(s)) if s.abs() > 1e-9 => {
            let d = o.stop_scatter_s / s;
            let a = eta * (-d).exp();
            let b = eta * d.exp();
            Some((a.min(b), a.max(b)))
        }
        _ => None,
    };
    let simulations = runs.iter().filter(|r| !r.cached).count();
    let cache_hits = runs.len() - simulations;
    Ok(InverseResult {
        target: target.clone(),
        analytic_yield_stress_pa: analytic,
        yield_stress_pa: tau,
        plastic_viscosity_pa_s: eta,
        spread_simulated_m: f.spread_m,
        stop_time_simulated_s: f.stop_time_s,
        spread_residual_rel,
        stop_residual_s: match (f.stop_time_s, target.stop_time_s) {
            (Some(a), Some(b)) => Some(a - b),
            _ => None,
        },
        spread_converged: spread_residual_rel.abs() <= o.spread_tol_rel,
        eta_status: es.status,
        yield_stress_range_pa,
        viscosity_range_pa_s,
        dlns_dlntau: slope,
        dt_dlneta_s: es.slope,
        runs,
        simulations,
        cache_hits,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[test]
    fn the_mps_cache_key_names_the_solver_sources_not_the_package_version() {
        assert_eq!(SOLVER_SOURCE_HASH.len(), 16);
        assert!(SOLVER_SOURCE_HASH.chars().all(|c| c.is_ascii_hexdigit()));
        let m = MpsFlowModel::new(FlowTestConfig::default(), 0.007).unwrap();
        let key = m.key();
        assert!(
            key.starts_with(&format!("mps-3d src={SOLVER_SOURCE_HASH} config=")),
            "{key}"
        );
        assert!(
            !key.contains(concat!(" v", env!("CARGO_PKG_VERSION"), " ")),
            "{key}"
        );
        // τy and η are not part of the model key (the cache adds the run's own).
        let mut other = m.clone();
        other.config.rheology.yield_stress_pa = 99.0;
        assert_eq!(other.key(), key);
        other.solver.spacing = 0.006;
        assert_ne!(other.key(), key);
    }

    /// Analytic stand-in: spread = k × Roussel–Coussot (τ) × (1 + c ln η) (a weak η
    /// effect), stop time = t0 + a ln(η / 0.1).
    struct Synthetic {
        k: f64,
        c: f64,
        t0: f64,
        a: f64,
        non_monotone: bool,
        calls: AtomicUsize,
    }

    impl Synthetic {
        fn new() -> Self {
            Self {
                k: 1.08,
                c: -0.01,
                t0: 0.25,
                a: 0.05,
                non_monotone: false,
                calls: AtomicUsize::new(0),
            }
        }
        fn spread(&self, tau: f64, eta: f64) -> f64 {
            let omega = std::f64::consts::PI * 0.04f64.powi(2) * 0.08;
            let d = 2.0
                * (225.0 * 1191.0 * 9.81 * omega * omega
                    / (128.0 * std::f64::consts::PI.powi(2) * tau))
                    .powf(0.2);
            let d = if self.non_monotone {
                // Increases with τ: the wrong sign.
                0.2 * (tau / 10.0).powf(0.1)
            } else {
                d
            };
            self.k * d * (1.0 + self.c * eta.ln())
        }
    }

    impl FlowModel for Synthetic {
        fn key(&self) -> String {
            format!(
                "synthetic k={} c={} t0={} a={} nm={}",
                self.k, self.c, self.t0, self.a, self.non_monotone
            )
        }
        fn particle_size_m(&self) -> f64 {
            0.0
        }
        fn run(&self, tau: f64, eta: f64) -> Result<Forward, ForwardError> {
            self.calls.fetch_add(1, Ordering::SeqCst);
            Ok(Forward {
                spread_m: self.spread(tau, eta),
                stop_time_s: Some(self.t0 + self.a * (eta / 0.1).ln()),
                steps: 0,
                wall_time_s: 0.0,
                fluid_particles: 0,
                reached_plate_edge: false,
            })
        }
        fn analytic_yield_stress_pa(&self, spread_m: f64) -> f64 {
            roussel_coussot_yield_stress_pa(1191.0, 9.81, self.volume(), spread_m)
        }
    }

    impl Synthetic {
        fn volume(&self) -> f64 {
            std::f64::consts::PI * 0.04f64.powi(2) * 0.08
        }
    }

    fn target(spread_mm: f64, stop: Option<f64>) -> Target {
        Target {
            case: "Case-X".into(),
            age_min: 0.0,
            spread_m: spread_mm * 1e-3,
            stop_time_s: stop,
            density_kg_m3: None,
        }
    }

    #[test]
    fn analytic_inversion_round_trips_flow_test_config() {
        let mut c = FlowTestConfig::default();
        let omega = c.sample_volume_m3();
        c.rheology.yield_stress_pa = 20.0;
        let d = c.roussel_coussot_diameter_m(omega).unwrap();
        let ty = roussel_coussot_yield_stress_pa(c.density_kg_m3, c.gravity_m_s2, omega, d);
        assert!((ty - 20.0).abs() < 1e-9, "{ty}");
    }

    #[test]
    fn converges_on_spread_and_stop_time() {
        let m = Synthetic::new();
        let cache = RunCache::in_memory();
        let o = InverseOptions::default();
        let t = target(245.0, Some(0.35));
        let r = invert(&t, &m, None, &cache, &o).unwrap();
        assert!(r.spread_converged, "{r:?}");
        assert!(r.spread_residual_rel.abs() <= 0.01);
        assert_eq!(r.eta_status, EtaStatus::Matched, "{r:?}");
        assert!(r.stop_residual_s.unwrap().abs() <= 0.02);
        // The true η for 0.35 s is 0.1 e^2 = 0.739; the tolerance allows ±0.02 s / 0.05.
        let eta_true = 0.1 * (0.1f64 / 0.05).exp();
        assert!(
            (r.plastic_viscosity_pa_s.ln() - eta_true.ln()).abs() < 0.02 / 0.05 + 1e-9,
            "{}",
            r.plastic_viscosity_pa_s
        );
        // The analytic start is biased by k = 1.08 (τ ∝ k^5 = 1.47 ×).
        assert!(r.yield_stress_pa > 1.3 * r.analytic_yield_stress_pa);
        assert!(r.runs.len() <= 12, "{} runs", r.runs.len());
        assert_eq!(r.simulations, m.calls.load(Ordering::SeqCst));
        // Uncertainty: spread ± 5 mm with slope ≈ −0.2 → τ × exp(±0.0204 / 0.2) ≈ ±10 %.
        let (lo, hi) = r.yield_stress_range_pa.unwrap();
        assert!(lo < r.yield_stress_pa && hi > r.yield_stress_pa);
        assert!(
            ((hi / lo).ln() - 2.0 * 0.005 / 0.245 / 0.2).abs() < 0.02,
            "{lo} {hi}"
        );
        let (elo, ehi) = r.viscosity_range_pa_s.unwrap();
        assert!(((ehi / elo).ln() - 2.0).abs() < 0.05, "{elo} {ehi}");
    }

    #[test]
    fn strongly_coupled_spread_and_stop_time_both_match() {
        // The spread falls 10 % per factor 4 in η, as the 7 mm MPS model does.
        let mut m = Synthetic::new();
        m.c = -0.075;
        let t = target(245.0, Some(0.38));
        let r = invert(
            &t,
            &m,
            None,
            &RunCache::in_memory(),
            &InverseOptions::default(),
        )
        .unwrap();
        assert!(r.spread_converged, "{r:?}");
        assert_eq!(r.eta_status, EtaStatus::Matched, "{r:?}");
        assert!(r.stop_residual_s.unwrap().abs() <= 0.02);
        // The reported pair reproduces the reported spread.
        let s = m.spread(r.yield_stress_pa, r.plastic_viscosity_pa_s);
        assert!((s - r.spread_simulated_m).abs() < 1e-12);
        assert!(r.runs.len() <= 20, "{} runs", r.runs.len());
    }

    #[test]
    fn stepwise_spread_stops_at_the_resolution_and_says_so() {
        // Spread in 8 mm steps (a coarse particle model): 1 % of 180 mm is unreachable
        // when the target lies between two steps.
        struct Steps;
        impl FlowModel for Steps {
            fn key(&self) -> String {
                "steps".into()
            }
            fn particle_size_m(&self) -> f64 {
                0.008
            }
            fn run(&self, tau: f64, _eta: f64) -> Result<Forward, ForwardError> {
                let d = 0.4 * (tau / 1.0).powf(-0.2);
                Ok(Forward {
                    spread_m: (d / 0.008).floor() * 0.008 + 0.004,
                    stop_time_s: Some(0.3),
                    steps: 0,
                    wall_time_s: 0.0,
                    fluid_particles: 0,
                    reached_plate_edge: false,
                })
            }
            fn analytic_yield_stress_pa(&self, spread_m: f64) -> f64 {
                (spread_m / 0.4).powf(-5.0)
            }
        }
        // Steps at ..., 0.172, 0.180, 0.188 m: the target 0.178 m is 1.1 % from the
        // nearest step.
        let t = target(178.0, None);
        let r = invert(
            &t,
            &Steps,
            None,
            &RunCache::in_memory(),
            &InverseOptions::default(),
        )
        .unwrap();
        assert!(!r.spread_converged, "{r:?}");
        assert!(
            r.spread_residual_rel.abs() < 0.03,
            "{}",
            r.spread_residual_rel
        );
        assert!(r.runs.len() <= 11, "{} runs", r.runs.len());
    }

    #[test]
    fn spread_only_target_keeps_eta() {
        let m = Synthetic::new();
        let r = invert(
            &target(200.0, None),
            &m,
            None,
            &RunCache::in_memory(),
            &InverseOptions::default(),
        )
        .unwrap();
        assert_eq!(r.eta_status, EtaStatus::NoTarget);
        assert_eq!(r.plastic_viscosity_pa_s, 0.3);
        assert!(r.spread_converged);
        assert!(r.stop_residual_s.is_none());
    }

    #[test]
    fn insensitive_stop_time_is_reported_not_faked() {
        let mut m = Synthetic::new();
        m.a = 0.0; // the stop time does not depend on η
        m.t0 = 0.25;
        let r = invert(
            &target(230.0, Some(0.35)),
            &m,
            None,
            &RunCache::in_memory(),
            &InverseOptions::default(),
        )
        .unwrap();
        assert!(
            matches!(r.eta_status, EtaStatus::Insensitive { .. }),
            "{:?}",
            r.eta_status
        );
        assert_eq!(r.plastic_viscosity_pa_s, 0.3);
        assert!((r.stop_residual_s.unwrap() + 0.1).abs() < 1e-12);
        assert!(r.viscosity_range_pa_s.is_none());
    }

    #[test]
    fn unreachable_stop_time_is_out_of_range() {
        let m = Synthetic::new();
        // 0.25 + 0.05 ln(10/0.1) = 0.48 s at the upper bound: 0.9 s is unreachable.
        let r = invert(
            &target(230.0, Some(0.9)),
            &m,
            None,
            &RunCache::in_memory(),
            &InverseOptions::default(),
        )
        .unwrap();
        assert!(
            matches!(r.eta_status, EtaStatus::OutOfRange { .. }),
            "{:?}",
            r.eta_status
        );
        assert_eq!(r.plastic_viscosity_pa_s, 10.0);
    }

    #[test]
    fn repeated_call_is_served_from_the_disk_cache() {
        let dir = std::env::temp_dir().join(format!("slurry-inverse-cache-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let t = target(215.0, Some(0.35));
        let o = InverseOptions::default();
        let m1 = Synthetic::new();
        let r1 = invert(&t, &m1, None, &RunCache::on_disk(&dir).unwrap(), &o).unwrap();
        assert!(r1.simulations > 0 && r1.cache_hits == 0);
        // A fresh cache object (a new process) on the same directory.
        let m2 = Synthetic::new();
        let r2 = invert(&t, &m2, None, &RunCache::on_disk(&dir).unwrap(), &o).unwrap();
        assert_eq!(m2.calls.load(Ordering::SeqCst), 0);
        assert_eq!(r2.simulations, 0);
        assert_eq!(r2.cache_hits, r1.runs.len());
        assert_eq!(r2.yield_stress_pa, r1.yield_stress_pa);
        assert_eq!(r2.plastic_viscosity_pa_s, r1.plastic_viscosity_pa_s);
        // A different model (key) does not hit.
        let mut m3 = Synthetic::new();
        m3.k = 1.05;
        let r3 = invert(&t, &m3, None, &RunCache::on_disk(&dir).unwrap(), &o).unwrap();
        assert!(r3.simulations > 0);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn non_monotone_model_fails_with_a_clear_message() {
        let mut m = Synthetic::new();
        m.non_monotone = true;
        let e = invert(
            &target(245.0, None),
            &m,
            None,
            &RunCache::in_memory(),
            &InverseOptions::default(),
        )
        .unwrap_err();
        assert!(matches!(e, InverseError::NotMonotone { .. }), "{e}");
        let msg = e.to_string();
        assert!(msg.contains("not monotone decreasing"), "{msg}");
        assert!(msg.contains("Case-X"), "{msg}");
    }

    #[test]
    fn unreachable_spread_reports_no_bracket() {
        let m = Synthetic::new();
        let o = InverseOptions {
            tau_bounds_pa: (1.0, 100.0),
            ..Default::default()
        };
        // 1 Pa gives about 390 mm with k = 1.08: 600 mm needs τ < 1 Pa.
        let e = invert(&target(600.0, None), &m, None, &RunCache::in_memory(), &o).unwrap_err();
        assert!(matches!(e, InverseError::NoBracket { .. }), "{e}");
        assert!(e.to_string().contains("cannot be bracketed"));
    }

    #[test]
    fn fine_pass_refines_from_the_coarse_result() {
        let coarse = Synthetic::new();
        let mut fine = Synthetic::new();
        fine.k = 1.05; // a converged solver gives a smaller spread
        let t = target(240.0, Some(0.3));
        let r = invert(
            &t,
            &coarse,
            Some(&fine),
            &RunCache::in_memory(),
            &InverseOptions::default(),
        )
        .unwrap();
        assert!(r.runs.iter().any(|x| x.pass == 1));
        assert!(r.spread_converged);
        // The final spread is the fine model's.
        let s = fine.spread(r.yield_stress_pa, r.plastic_viscosity_pa_s);
        assert!((s - r.spread_simulated_m).abs() < 1e-12);
        assert!(
            fine.calls.load(Ordering::SeqCst) <= 6,
            "fine runs {:?}",
            fine.calls
        );
    }

    #[test]
    fn parallel_inversions_share_the_cache_deterministically() {
        let m = Synthetic::new();
        let cache = RunCache::in_memory();
        let o = InverseOptions::default();
        let ts = [target(245.0, Some(0.35)), target(215.0, Some(0.3))];
        let serial: Vec<InverseResult> = ts
            .iter()
            .map(|t| invert(t, &m, None, &RunCache::in_memory(), &o).unwrap())
            .collect();
        let par: Vec<InverseResult> = std::thread::scope(|s| {
            let hs: Vec<_> = ts
                .iter()
                .map(|t| s.spawn(|| invert(t, &m, None, &cache, &o).unwrap()))
                .collect();
            hs.into_iter().map(|h| h.join().unwrap()).collect()
        });
        for (a, b) in serial.iter().zip(&par) {
            assert_eq!(a.yield_stress_pa, b.yield_stress_pa);
            assert_eq!(a.plastic_viscosity_pa_s, b.plastic_viscosity_pa_s);
        }
    }

    #[test]
    fn round_param_keeps_four_digits() {
        assert_eq!(round_param(12.3456), 12.35);
        assert_eq!(round_param(0.0012344), 0.001234);
        assert_eq!(round_param(0.0), 0.0);
    }

    #[test]
    fn options_are_checked() {
        let o = InverseOptions {
            spread_tol_rel: 0.0,
            ..Default::default()
        };
        assert!(o.validate().unwrap_err().0.contains("spread tolerance"));
        let o = InverseOptions {
            eta_initial_pa_s: 50.0,
            ..Default::default()
        };
        assert!(o.validate().unwrap_err().0.contains("outside the bounds"));
    }
}
