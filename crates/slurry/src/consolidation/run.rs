//! One run of the consolidation model: the column, the readings and the closed forms.

use super::column::{Column, ColumnGrid, ColumnLaws, StepFailure};
use super::equilibrium::{ClosedForms, ColumnAtRest};
use super::laws::{FixedScale, ShearTiedScale, YieldScale};
use super::params::{ConsolidationParams, YieldAgeing};
use crate::bleed1d::{Bleed1dError, READING_TIMES_H};
use crate::rheology::AgeingSource;
use serde::Serialize;
use std::time::Instant;
use thiserror::Error;

/// A failed consolidation run.
#[derive(Debug, Error)]
pub enum ConsolidationError {
    /// Bad input.
    #[error(transparent)]
    Input(#[from] Bleed1dError),
    /// The shear yield stress of the rheology is not positive at the start.
    #[error("the rheology has tau_y = {0} Pa at the start; the compressive yield stress is tied to it and needs tau_y > 0")]
    NoYieldStress(f64),
    /// A step failed even at the smallest time step.
    #[error("consolidation step failed at t = {time_s} s (step {time_step_s} s), cell {cell} of {cells} (0 = base): {reason}")]
    Step {
        /// Time (s).
        time_s: f64,
        /// Step (s).
        time_step_s: f64,
        /// Cell.
        cell: usize,
        /// Cells.
        cells: usize,
        /// Why.
        reason: String,
    },
}

/// One row of the final profile.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ConsolidationRow {
    /// Height of the cell centre above the base (m).
    pub height_m: f64,
    /// Total solid fraction (–).
    pub solid_fraction: f64,
    /// Cement volume fraction (–).
    pub cement: f64,
    /// Bentonite volume fraction (–).
    pub bentonite: f64,
    /// Network stress (Pa).
    pub stress_pa: f64,
}

/// The outcome of a consolidation run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConsolidationResult {
    /// Bleeding after the duration (percent of the fill height).
    pub bleeding_rate_percent: f64,
    /// Settlement of the mud line H0 − h (m).
    pub settlement_m: f64,
    /// Bleeding at the JSCE F 522 readings within the duration: (time h, percent).
    pub readings: Vec<(f64, f64)>,
    /// (time s, bleeding percent) every output interval and at the readings, from 0.
    pub kinetics: Vec<(f64, f64)>,
    /// Final profile, base to top.
    pub profile: Vec<ConsolidationRow>,
    /// Solid (hence cement) content of the bottom third of the settled column against
    /// its top third, minus 1 (percent).
    pub cement_bottom_vs_top_percent: f64,
    /// Mean bleeding rate over the first 10 min (m/s).
    pub initial_rate_m_s: f64,
    /// When the bleeding reached 99 % of its final value (s since the start).
    pub time_to_99_percent_s: f64,
    /// Closed forms with the yield stress at the start.
    pub closed_forms_start: ClosedForms,
    /// Closed forms with the yield stress at the end (the capacity it would settle to).
    pub closed_forms_end: ClosedForms,
    /// |Σ solids − φ0 H0| / (φ0 H0) (–).
    pub solids_volume_error: f64,
    /// Time steps, Newton iterations, retried steps.
    pub steps: u64,
    /// Newton iterations over all steps.
    pub newton_iterations: u64,
    /// Steps retried with a smaller step.
    pub retried_steps: u64,
    /// Wall time (s).
    pub wall_time_s: f64,
    /// The permeability law.
    pub permeability: String,
    /// The compressive yield stress and its ageing.
    pub compressive_yield: String,
}

/// Output times: every interval, the readings, the end, and 10 min.
fn output_times(p: &ConsolidationParams) -> Vec<f64> {
    let dur = p.duration_s;
    let mut times: Vec<f64> = (1..)
        .map(|k| k as f64 * p.output_interval_s)
        .take_while(|&t| t < dur)
        .collect();
    times.extend(
        READING_TIMES_H
            .iter()
            .map(|h| h * 3600.0)
            .filter(|&t| t <= dur),
    );
    times.push(dur.min(600.0));
    times.push(dur);
    times.sort_by(f64::total_cmp);
    times.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    times
}

/// Run the consolidation model with `params` and the shear rheology `source` (its τy(t)
/// sets the ageing of the compressive yield stress).
pub fn run(
    params: &ConsolidationParams,
    source: &dyn AgeingSource,
) -> Result<ConsolidationResult, ConsolidationError> {
    let scale = yield_scale(params, source)?;
    run_with_scale(params, scale.as_ref())
}

/// The yield scale P(t) of `params` on the rheology history `source`: tied to τy(t),
/// or fixed at its start value (checks the parameters and the network first).
pub fn yield_scale<'a>(
    params: &ConsolidationParams,
    source: &'a dyn AgeingSource,
) -> Result<Box<dyn YieldScale + 'a>, ConsolidationError> {
    params.validate()?;
    params.check_network()?;
    let tau0 = source.params_at(params.age_at_start_s).yield_stress_pa;
    if tau0.is_nan() || tau0 <= 0.0 {
        return Err(ConsolidationError::NoYieldStress(tau0));
    }
    let f0 = params.yield_shape().f(params.initial_solid_fraction());
    Ok(match params.yield_ageing {
        YieldAgeing::FollowsYieldStress => Box::new(ShearTiedScale {
            ratio: params.compressive_to_shear_ratio,
            shape_at_phi0: f0,
            source,
        }),
        YieldAgeing::None => Box::new(FixedScale(params.compressive_to_shear_ratio * tau0 / f0)),
    })
}

/// A column of `params` filled uniformly, on the yield scale `scale`.
pub fn column<'a>(params: &ConsolidationParams, scale: &'a dyn YieldScale) -> Column<'a> {
    let laws = ColumnLaws {
        permeability: params.permeability_law(),
        shape: params.yield_shape(),
        scale,
        water_viscosity_pa_s: params.water_viscosity_pa_s,
        buoyant_density_kg_m3: params.buoyant_density_kg_m3(),
        gravity_m_s2: params.gravity_m_s2(),
    };
    let grid = ColumnGrid {
        fill_height_m: params.fill_height_m,
        initial_solid_fraction: params.initial_solid_fraction(),
        cells: params.cells,
        age_at_start_s: params.age_at_start_s,
        max_time_step_s: params.max_time_step_s,
    };
    Column::new(laws, grid)
}

/// The error of a failed step of a column of `cells` cells.
pub fn step_error(f: StepFailure, cells: usize) -> ConsolidationError {
    ConsolidationError::Step {
        time_s: f.time_s,
        time_step_s: f.time_step_s,
        cell: f.cell,
        cells,
        reason: f.reason,
    }
}

/// Run with an explicit yield scale P(t).
pub fn run_with_scale(
    params: &ConsolidationParams,
    scale: &dyn YieldScale,
) -> Result<ConsolidationResult, ConsolidationError> {
    params.validate()?;
    let start = Instant::now();
    let mut col = column(params, scale);
    let mut kinetics = vec![(0.0, 0.0)];
    let mut readings = Vec::new();
    for t in output_times(params) {
        col.advance_to(t).map_err(|f| step_error(f, params.cells))?;
        let b = col.bleeding_percent();
        kinetics.push((t, b));
        if let Some(h) = READING_TIMES_H
            .iter()
            .find(|&&h| (h * 3600.0 - t).abs() < 1e-9)
        {
            readings.push((*h, b));
        }
    }
    Ok(summarise(params, scale, &col, kinetics, readings, start))
}

/// The result of a finished column.
fn summarise(
    params: &ConsolidationParams,
    scale: &dyn YieldScale,
    col: &Column,
    kinetics: Vec<(f64, f64)>,
    readings: Vec<(f64, f64)>,
    start: Instant,
) -> ConsolidationResult {
    let phi0 = params.initial_solid_fraction();
    let rest = ColumnAtRest {
        fill_height_m: params.fill_height_m,
        initial_solid_fraction: phi0,
        buoyant_density_kg_m3: params.buoyant_density_kg_m3(),
        gravity_m_s2: params.gravity_m_s2(),
        water_viscosity_pa_s: params.water_viscosity_pa_s,
    };
    let k = params.permeability_law();
    let shape = params.yield_shape();
    let end_age = params.age_at_start_s + params.duration_s;
    let b_end = col.bleeding_percent();
    let t99 = kinetics
        .iter()
        .find(|&&(_, b)| b >= 0.99 * b_end)
        .map_or(0.0, |&(t, _)| t);
    let rate10 = kinetics
        .iter()
        .find(|&&(t, _)| (t - 600.0).abs() < 1e-9)
        .map_or(0.0, |&(_, b)| b / 100.0 * params.fill_height_m / 600.0);
    let (steps, newton, retries) = col.counters();
    let dm = col.cell_solid_volume_m();
    let solids: f64 = col.thicknesses_m().iter().map(|&h| dm / h * h).sum();
    ConsolidationResult {
        bleeding_rate_percent: b_end,
        settlement_m: params.fill_height_m - col.height_m(),
        readings,
        kinetics,
        profile: profile(params, col),
        cement_bottom_vs_top_percent: bottom_vs_top_percent(col),
        initial_rate_m_s: rate10,
        time_to_99_percent_s: t99,
        closed_forms_start: rest.closed_forms(&k, &shape, scale.scale_pa(params.age_at_start_s)),
        closed_forms_end: rest.closed_forms(&k, &shape, scale.scale_pa(end_age)),
        solids_volume_error: (solids - phi0 * params.fill_height_m).abs()
            / (phi0 * params.fill_height_m),
        steps,
        newton_iterations: newton,
        retried_steps: retries,
        wall_time_s: start.elapsed().as_secs_f64(),
        permeability: k.describe(),
        compressive_yield: format!(
            "Py = P(t) ((phi/{})^{} - 1), {}",
            shape.gel_point,
            shape.exponent,
            scale.describe()
        ),
    }
}

/// The final profile, one row per cell.
fn profile(params: &ConsolidationParams, col: &Column) -> Vec<ConsolidationRow> {
    let phi0 = params.initial_solid_fraction();
    let (wc, wb) = (
        params.cement_volume_fraction / phi0,
        params.bentonite_volume_fraction / phi0,
    );
    let dm = col.cell_solid_volume_m();
    let mut z = 0.0;
    col.thicknesses_m()
        .iter()
        .zip(col.stresses_pa())
        .map(|(&h, &s)| {
            let phi = dm / h;
            let row = ConsolidationRow {
                height_m: z + 0.5 * h,
                solid_fraction: phi,
                cement: wc * phi,
                bentonite: wb * phi,
                stress_pa: s,
            };
            z += h;
            row
        })
        .collect()
}

/// Solids in the bottom third of the settled column over those in its top third, minus 1
/// (percent); cement and bentonite move together in the network, so this is also the
/// cement ratio.
fn bottom_vs_top_percent(col: &Column) -> f64 {
    let top = col.height_m();
    let dm = col.cell_solid_volume_m();
    let solids_between = |z0: f64, z1: f64| {
        let mut z = 0.0;
        let mut v = 0.0;
        for &h in col.thicknesses_m() {
            let overlap = ((z + h).min(z1) - z.max(z0)).max(0.0);
            v += overlap * dm / h;
            z += h;
        }
        v
    };
    100.0 * (solids_between(0.0, top / 3.0) / solids_between(2.0 * top / 3.0, top) - 1.0)
}
