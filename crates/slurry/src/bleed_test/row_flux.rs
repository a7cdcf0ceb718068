//! The consolidation model's flux on the particle rows (issue 17 item 5): the 1-D
//! consolidation column of `bleed-1d` ([`crate::consolidation`], the same parameters
//! and code), with one cell per material row of the particle column, advanced in step
//! with the particle model on physical time. Across each row face the particles owe the
//! solids that the column moved across that height in the step; the drift stepper
//! ([`super::DriftStepper::apply_owed`]) trades them with water, phase by phase in
//! proportion to the donor row's grains. One law, one code: the particle column follows
//! the 1-D model to within the rounding of whole grains.

use crate::consolidation::column::Column;
use crate::consolidation::laws::YieldScale;
use crate::consolidation::{
    column, step_error, water_viscosity_pa_s, yield_scale, ConsolidationError, ConsolidationParams,
};
use crate::rheology::AgeingSource;

/// The 1-D column behind the rows.
pub struct RowFlux<'a> {
    column: Column<'a>,
    /// Heights of the faces between rows a − 1 and a (m), a = 1..rows.
    faces_m: Vec<f64>,
    /// Solid volume per unit area below each face at the last step (m).
    below_m: Vec<f64>,
    cells: usize,
}

/// The consolidation parameters of the particle column: `bleed-1d`'s for `case` (its
/// true densities and the calibrated bentonite surface, whatever densities the
/// particles carry) with the rows' fill height `rows` l0, one cell per row, the start
/// age and the duration of the test, and the pore-water viscosity of `temperature_c`
/// (`None`: 20 °C).
pub fn row_params(
    case: &str,
    (rows, l0_m): (usize, f64),
    (age_at_start_s, duration_s): (f64, f64),
    temperature_c: Option<f64>,
) -> Result<ConsolidationParams, ConsolidationError> {
    let mut p = ConsolidationParams::for_case(case)?;
    p.fill_height_m = rows as f64 * l0_m;
    p.cells = rows.max(10);
    p.age_at_start_s = age_at_start_s;
    p.duration_s = duration_s;
    if let Some(t) = temperature_c {
        p.water_viscosity_pa_s = water_viscosity_pa_s(t);
    }
    p.validate()?;
    Ok(p)
}

/// The yield scale of `params` on `source` (kept by the caller, which the column
/// borrows).
pub fn row_scale<'a>(
    params: &ConsolidationParams,
    source: &'a dyn AgeingSource,
) -> Result<Box<dyn YieldScale + 'a>, ConsolidationError> {
    yield_scale(params, source)
}

impl<'a> RowFlux<'a> {
    /// The column of `params` on `scale`, faces every `l0_m` up to `rows` rows.
    pub fn new(
        params: &ConsolidationParams,
        scale: &'a dyn YieldScale,
        rows: usize,
        l0_m: f64,
    ) -> Self {
        let column = column(params, scale);
        let faces_m: Vec<f64> = (1..rows).map(|a| a as f64 * l0_m).collect();
        let below_m = faces_m.iter().map(|&z| column.solid_below_m(z)).collect();
        Self {
            column,
            faces_m,
            below_m,
            cells: params.cells,
        }
    }

    /// Advance to physical time `t_s` (s since the start); the solid volume per unit
    /// area (m) that crossed each face downward in the step, index a − 1 for the face
    /// between rows a − 1 and a.
    pub fn advance(&mut self, t_s: f64) -> Result<Vec<f64>, ConsolidationError> {
        self.column
            .advance_to(t_s)
            .map_err(|f| step_error(f, self.cells))?;
        Ok(self
            .faces_m
            .iter()
            .zip(self.below_m.iter_mut())
            .map(|(&z, below)| {
                let now = self.column.solid_below_m(z);
                let crossed = now - *below;
                *below = now;
                crossed
            })
            .collect())
    }

    /// The first row wholly above the column's mud line (rows r with r l0 ≥ h).
    pub fn first_clear_row(&self, l0_m: f64) -> usize {
        (self.column.height_m() / l0_m * (1.0 - 1e-12)).ceil() as usize
    }

    /// The column's clear water on top (percent of its fill height).
    pub fn bleeding_percent(&self) -> f64 {
        self.column.bleeding_percent()
    }
}
