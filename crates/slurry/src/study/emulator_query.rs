//! Queries of the flow-test emulator as study results: a prediction at (τy, η, ρ) and
//! the leave-one-out error over the design (`emulator predict`, `emulator loo`; what a
//! notebook calls for the same `summary.json`).

use crate::emulator::builtin::{builtin_store, BuiltinError, BUILTIN_SOURCE};
use crate::emulator::interpolant::Hyper;
use crate::emulator::model::{Emulator, EmulatorError, LooRow};
use crate::emulator::store::{DesignStore, StoreError};
use serde::Serialize;
use std::path::Path;

/// Errors of an emulator query.
#[derive(Debug, thiserror::Error)]
pub enum EmulatorQueryError {
    /// The design directory could not be read.
    #[error("reading the design {path}: {source}")]
    Design {
        /// The directory.
        path: String,
        /// The cause.
        source: StoreError,
    },
    /// The built-in design is broken.
    #[error(transparent)]
    Builtin(#[from] BuiltinError),
    /// The interpolants could not be fitted to the design.
    #[error("fitting the emulator of {design}: {source}")]
    Fit {
        /// Where the design comes from.
        design: String,
        /// The cause.
        source: EmulatorError,
    },
    /// The emulator refused the query or could not be fitted.
    #[error(transparent)]
    Emulator(#[from] EmulatorError),
}

/// The emulator of the design in `design` (a directory of `emulator build`), else the
/// built-in one, with where it came from.
pub fn load_emulator(design: Option<&Path>) -> Result<(Emulator, String), EmulatorQueryError> {
    let (store, source) = match design {
        Some(d) => (
            DesignStore::load(d).map_err(|source| EmulatorQueryError::Design {
                path: d.display().to_string(),
                source,
            })?,
            d.display().to_string(),
        ),
        None => (
            builtin_store().map_err(BuiltinError::from)?,
            BUILTIN_SOURCE.to_string(),
        ),
    };
    let e = Emulator::fit(&store).map_err(|e| EmulatorQueryError::Fit {
        design: source.clone(),
        source: e,
    })?;
    Ok((e, source))
}

/// A prediction of the flow test (the `emulator predict` summary).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EmulatorPredictSummary {
    /// Yield stress asked for (Pa).
    pub yield_stress_pa: f64,
    /// Plastic viscosity asked for (Pa·s).
    pub plastic_viscosity_pa_s: f64,
    /// Density asked for (kg/m³).
    pub density_kg_m3: f64,
    /// Predicted spread (mm).
    pub spread_mm: f64,
    /// Its standard error (mm).
    pub spread_std_mm: f64,
    /// Predicted stoppage time (s).
    pub stop_time_s: f64,
    /// Its standard error (s).
    pub stop_time_std_s: f64,
    /// Density of the design (kg/m³).
    pub reference_density_kg_m3: f64,
    /// τy mapped to the design's density by similarity (Pa).
    pub reference_yield_stress_pa: f64,
    /// η mapped likewise (Pa·s).
    pub reference_plastic_viscosity_pa_s: f64,
    /// Where the design comes from.
    pub emulator_source: String,
    /// Particle size of the design's runs (mm).
    pub particle_size_mm: f64,
}

/// Predict the flow test at τy `yield_stress_pa` (Pa), η `plastic_viscosity_pa_s`
/// (Pa·s) and density `density_kg_m3` (kg/m³) with emulator `e` from `source`.
pub fn emulator_predict(
    e: &Emulator,
    source: &str,
    (yield_stress_pa, plastic_viscosity_pa_s, density_kg_m3): (f64, f64, f64),
) -> Result<EmulatorPredictSummary, EmulatorQueryError> {
    let p = e.predict(yield_stress_pa, plastic_viscosity_pa_s, density_kg_m3)?;
    Ok(EmulatorPredictSummary {
        yield_stress_pa,
        plastic_viscosity_pa_s,
        density_kg_m3,
        spread_mm: p.spread_m * 1e3,
        spread_std_mm: p.spread_std_m * 1e3,
        stop_time_s: p.stop_time_s,
        stop_time_std_s: p.stop_time_std_s,
        reference_density_kg_m3: e.reference_density_kg_m3(),
        reference_yield_stress_pa: p.reference_yield_stress_pa,
        reference_plastic_viscosity_pa_s: p.reference_plastic_viscosity_pa_s,
        emulator_source: source.to_string(),
        particle_size_mm: e.spec().particle_size_m * 1e3,
    })
}

/// The leave-one-out error of an emulator over its design (the `emulator loo` summary).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EmulatorLooSummary {
    /// Where the design comes from.
    pub emulator_source: String,
    /// Runs in the spread interpolant.
    pub runs: usize,
    /// Runs censored at the plate edge.
    pub censored_runs: usize,
    /// RMS of the spread errors (percent).
    pub spread_rms_error_percent: f64,
    /// Largest spread error (percent).
    pub spread_max_error_percent: f64,
    /// RMS of the stop-time errors (s).
    pub stop_time_rms_error_s: f64,
    /// Largest stop-time error (s).
    pub stop_time_max_error_s: f64,
    /// The spread interpolant's fitted hyper-parameters (of ln spread in m over
    /// (ln τy, ln η); length scales in unit-box units, warp (a, b) per input).
    pub spread_hyper: Hyper,
    /// The stop-time interpolant's (of ln stop time in s).
    pub stop_time_hyper: Hyper,
    /// One row per run.
    pub rows: Vec<LooRow>,
}

fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt()
}

/// The leave-one-out error of `e` from `source`.
pub fn emulator_loo(e: &Emulator, source: &str) -> EmulatorLooSummary {
    let rows = e.leave_one_out();
    let se: Vec<f64> = rows.iter().map(|r| r.spread_error_percent).collect();
    let te: Vec<f64> = rows.iter().filter_map(|r| r.stop_time_error_s).collect();
    let (runs, censored_runs) = e.run_counts();
    let (spread, stop) = e.interpolants();
    EmulatorLooSummary {
        emulator_source: source.to_string(),
        runs,
        censored_runs,
        spread_rms_error_percent: rms(&se),
        spread_max_error_percent: se.iter().fold(0.0, |m: f64, x| m.max(x.abs())),
        stop_time_rms_error_s: rms(&te),
        stop_time_max_error_s: te.iter().fold(0.0, |m: f64, x| m.max(x.abs())),
        spread_hyper: spread.hyper().clone(),
        stop_time_hyper: stop.hyper().clone(),
        rows,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_builtin_prediction_and_its_refusals() {
        let (e, source) = load_emulator(None).unwrap();
        assert_eq!(source, BUILTIN_SOURCE);
        // The values of the CLI test `emulator_predict_is_similar_in_density_…`.
        let s = emulator_predict(&e, &source, (20.0, 1.0, 1191.0)).unwrap();
        assert!(
            (s.spread_mm / 231.53227204653825 - 1.0).abs() < 1e-9,
            "{}",
            s.spread_mm
        );
        assert!((s.stop_time_s / 0.2573336334643826 - 1.0).abs() < 1e-9);
        let err = emulator_predict(&e, &source, (1000.0, 1.0, 1191.0)).unwrap_err();
        assert!(
            err.to_string().contains("outside the emulator's range"),
            "{err}"
        );
        let missing = load_emulator(Some(Path::new("/nonexistent-design"))).unwrap_err();
        assert!(missing
            .to_string()
            .starts_with("reading the design /nonexistent-design"));
        let loo = emulator_loo(&e, &source);
        // The 2 mm design, all 64 points; the LOO errors of docs/emulator.md (recorded,
        // 1e-9: deterministic arithmetic on the design's data).
        assert_eq!(loo.runs + loo.censored_runs, 64);
        for (what, got, want) in [
            (
                "spread RMS %",
                loo.spread_rms_error_percent,
                1.5305434065917336,
            ),
            (
                "spread max %",
                loo.spread_max_error_percent,
                5.328377889708169,
            ),
            (
                "stop RMS s",
                loo.stop_time_rms_error_s,
                0.021211579981487372,
            ),
            ("stop max s", loo.stop_time_max_error_s, 0.10691727126211137),
        ] {
            assert!((got / want - 1.0).abs() < 1e-9, "{what}: {got}");
        }
    }
}
