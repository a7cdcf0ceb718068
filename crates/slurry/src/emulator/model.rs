//! The emulator: two Gaussian-process interpolants over a design's runs, in
//! x = (ln τy, ln η) at the design's reference density: ln(spread) and ln(stoppage time).
//! A query at another density is mapped by similarity (τy ρ_ref/ρ, η ρ_ref/ρ). Queries
//! outside the design's box, at a density outside [`DENSITY_RANGE_KG_M3`], or whose
//! predicted spread lies beyond the largest spread the design resolved are refused.

use super::interpolant::{
    Interpolant, InterpolantError, InterpolantOptions, Nugget, Trend, Warping,
};
use super::posterior::{Forward, ForwardPrediction};
use super::record::{DesignRun, RunStatus};
use super::store::{DesignStore, EmulatorSpec};
use serde::Serialize;

/// Densities for which the emulator answers (kg/m³). The model is similar in density to
/// rounding (docs/validation.md §7b′); the range is that of cement–bentonite slurries.
pub const DENSITY_RANGE_KG_M3: (f64, f64) = (1000.0, 2000.0);

/// Errors of the emulator.
#[derive(Debug, thiserror::Error)]
pub enum EmulatorError {
    /// An interpolant could not be fitted.
    #[error("fitting the {what} interpolant: {source}")]
    Fit {
        /// Which one.
        what: &'static str,
        /// The cause.
        source: InterpolantError,
    },
    /// A query outside the design.
    #[error("{field} = {value} is outside the emulator's range {lo}–{hi}{unit}{note}")]
    OutOfRange {
        /// The quantity.
        field: &'static str,
        /// Its value.
        value: f64,
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
        /// Unit (with a leading space).
        unit: &'static str,
        /// Explanation (with a leading separator) or empty.
        note: String,
    },
}

/// A prediction of the flow test.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EmulatorPrediction {
    /// Spread (m): the arrest-rule reading of `flow`.
    pub spread_m: f64,
    /// Its standard error from the interpolant (m).
    pub spread_std_m: f64,
    /// Stoppage time (s): the stop rule of `flow`.
    pub stop_time_s: f64,
    /// Its standard error (s).
    pub stop_time_std_s: f64,
    /// The query mapped to the reference density: τy (Pa).
    pub reference_yield_stress_pa: f64,
    /// And η (Pa·s).
    pub reference_plastic_viscosity_pa_s: f64,
}

/// The fitted emulator.
#[derive(Clone, Debug)]
pub struct Emulator {
    spec: EmulatorSpec,
    spread: Interpolant,
    stop: Interpolant,
    spread_runs: Vec<DesignRun>,
    stop_runs: Vec<DesignRun>,
    max_spread_m: f64,
    censored: usize,
}

fn x_of(r: &DesignRun) -> [f64; 2] {
    [r.yield_stress_pa.ln(), r.plastic_viscosity_pa_s.ln()]
}

impl Emulator {
    /// Fit the two interpolants to a design's runs (runs that reached the plate edge are
    /// censored: left out).
    pub fn fit(store: &DesignStore) -> Result<Self, EmulatorError> {
        let spread_runs: Vec<DesignRun> = store
            .runs
            .iter()
            .filter(|r| r.status != RunStatus::PlateEdge)
            .cloned()
            .collect();
        let stop_runs: Vec<DesignRun> = spread_runs
            .iter()
            .filter(|r| r.stop_time_s.is_some())
            .cloned()
            .collect();
        // MPS readings carry particle-scale noise: the nugget is estimated, not fixed
        // (with a fixed tiny nugget the GP shrinks its length scales and interpolates the
        // noise). The inputs are warped: the spread changes fastest at low η, the
        // inertial regime. The spread's trend is quadratic, the stop time's linear: each
        // the better in leave-one-out on both the 2 mm and the 4 mm designs
        // (docs/decisions.md, "Emulator input warping and trends").
        let opts = |trend| InterpolantOptions {
            nugget: Nugget::Estimated {
                min: 1e-8,
                max: 1.0,
            },
            warping: Warping::Kumaraswamy { min: 0.2, max: 5.0 },
            trend,
            ..Default::default()
        };
        let fit = |runs: &[DesignRun], y: &dyn Fn(&DesignRun) -> f64, trend, what| {
            let x: Vec<[f64; 2]> = runs.iter().map(x_of).collect();
            let y: Vec<f64> = runs.iter().map(y).collect();
            Interpolant::fit(&x, &y, &opts(trend))
                .map_err(|source| EmulatorError::Fit { what, source })
        };
        let spread = fit(
            &spread_runs,
            &|r| r.spread_m.ln(),
            Trend::Quadratic,
            "spread",
        )?;
        let stop = fit(
            &stop_runs,
            &|r| r.stop_time_s.unwrap_or(1.0).ln(),
            Trend::Linear,
            "stop time",
        )?;
        let max_spread_m = spread_runs.iter().map(|r| r.spread_m).fold(0.0, f64::max);
        Ok(Self {
            spec: store.spec.clone(),
            censored: store.runs.len() - spread_runs.len(),
            spread,
            stop,
            spread_runs,
            stop_runs,
            max_spread_m,
        })
    }

    /// The design's spec.
    pub fn spec(&self) -> &EmulatorSpec {
        &self.spec
    }

    /// Reference density of the design (kg/m³).
    pub fn reference_density_kg_m3(&self) -> f64 {
        self.spec.flow.density_kg_m3
    }

    /// Runs in the spread interpolant, and runs censored at the plate edge.
    pub fn run_counts(&self) -> (usize, usize) {
        (self.spread_runs.len(), self.censored)
    }

    /// The largest spread of the design's uncensored runs (m).
    pub fn max_spread_m(&self) -> f64 {
        self.max_spread_m
    }

    /// The smallest spread of the design's runs (m).
    pub fn min_spread_m(&self) -> f64 {
        self.spread_runs
            .iter()
            .map(|r| r.spread_m)
            .fold(f64::INFINITY, f64::min)
    }

    /// (τy, η) at `density` mapped to the reference density, checked against the box.
    pub fn to_reference(
        &self,
        yield_stress_pa: f64,
        plastic_viscosity_pa_s: f64,
        density_kg_m3: f64,
    ) -> Result<(f64, f64), EmulatorError> {
        let (dlo, dhi) = DENSITY_RANGE_KG_M3;
        if !(dlo..=dhi).contains(&density_kg_m3) {
            return Err(EmulatorError::OutOfRange {
                field: "density",
                value: density_kg_m3,
                lo: dlo,
                hi: dhi,
                unit: " kg/m³",
                note: String::new(),
            });
        }
        let f = self.reference_density_kg_m3() / density_kg_m3;
        let d = &self.spec.design;
        let scaled = |v: f64| v / f;
        let note = if (f - 1.0).abs() > 1e-12 {
            format!(" at {density_kg_m3} kg/m³ (the design's box scaled by similarity)")
        } else {
            String::new()
        };
        let check = |field, v: f64, lo: f64, hi: f64, unit| {
            let lo_q = scaled(lo);
            let hi_q = scaled(hi);
            if v >= lo_q * (1.0 - 1e-12) && v <= hi_q * (1.0 + 1e-12) {
                Ok(v * f)
            } else {
                Err(EmulatorError::OutOfRange {
                    field,
                    value: v,
                    lo: lo_q,
                    hi: hi_q,
                    unit,
                    note: note.clone(),
                })
            }
        };
        let ty = check(
            "yield stress",
            yield_stress_pa,
            d.yield_stress_min_pa,
            d.yield_stress_max_pa,
            " Pa",
        )?;
        let eta = check(
            "plastic viscosity",
            plastic_viscosity_pa_s,
            d.plastic_viscosity_min_pa_s,
            d.plastic_viscosity_max_pa_s,
            " Pa·s",
        )?;
        Ok((ty, eta))
    }

    /// Predict spread and stoppage time at (τy, η, ρ) without the spread-range check
    /// (the posterior evaluates the whole box).
    pub fn predict_unchecked_reference(&self, ty_ref: f64, eta_ref: f64) -> EmulatorPrediction {
        let x = [ty_ref.ln(), eta_ref.ln()];
        let s = self.spread.predict(x);
        let t = self.stop.predict(x);
        let spread = s.mean.exp();
        let stop = t.mean.exp();
        EmulatorPrediction {
            spread_m: spread,
            spread_std_m: spread * s.std,
            stop_time_s: stop,
            stop_time_std_s: stop * t.std,
            reference_yield_stress_pa: ty_ref,
            reference_plastic_viscosity_pa_s: eta_ref,
        }
    }

    /// Predict spread and stoppage time of a slurry.
    pub fn predict(
        &self,
        yield_stress_pa: f64,
        plastic_viscosity_pa_s: f64,
        density_kg_m3: f64,
    ) -> Result<EmulatorPrediction, EmulatorError> {
        let (ty, eta) =
            self.to_reference(yield_stress_pa, plastic_viscosity_pa_s, density_kg_m3)?;
        let p = self.predict_unchecked_reference(ty, eta);
        if p.spread_m > self.max_spread_m {
            return Err(EmulatorError::OutOfRange {
                field: "predicted spread (mm)",
                value: p.spread_m * 1e3,
                lo: 0.0,
                hi: self.max_spread_m * 1e3,
                unit: " mm",
                note: format!(
                    ": beyond the largest spread the design resolved ({} of its runs reached the plate edge)",
                    self.censored
                ),
            });
        }
        Ok(p)
    }

    /// Leave-one-out errors over the design.
    pub fn leave_one_out(&self) -> Vec<LooRow> {
        let s = self.spread.leave_one_out();
        let t = self.stop.leave_one_out();
        let stop_of = |index: usize| {
            self.stop_runs
                .iter()
                .position(|r| r.index == index)
                .map(|k| {
                    (
                        self.stop_runs[k].stop_time_s.unwrap_or(0.0),
                        t[k].mean.exp(),
                    )
                })
        };
        self.spread_runs
            .iter()
            .zip(s)
            .map(|(r, p)| {
                let loo = p.mean.exp();
                let stop = stop_of(r.index);
                LooRow {
                    index: r.index,
                    yield_stress_pa: r.yield_stress_pa,
                    plastic_viscosity_pa_s: r.plastic_viscosity_pa_s,
                    status: r.status,
                    spread_mm: r.spread_m * 1e3,
                    spread_loo_mm: loo * 1e3,
                    spread_error_percent: 100.0 * (loo / r.spread_m - 1.0),
                    spread_loo_std_percent: 100.0 * p.std,
                    stop_time_s: stop.map(|s| s.0),
                    stop_time_loo_s: stop.map(|s| s.1),
                    stop_time_error_s: stop.map(|s| s.1 - s.0),
                }
            })
            .collect()
    }

    /// The fitted spread and stop-time interpolants.
    pub fn interpolants(&self) -> (&Interpolant, &Interpolant) {
        (&self.spread, &self.stop)
    }
}

/// One row of the leave-one-out table.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[allow(missing_docs)] // keys carry their units
pub struct LooRow {
    pub index: usize,
    pub yield_stress_pa: f64,
    pub plastic_viscosity_pa_s: f64,
    pub status: RunStatus,
    pub spread_mm: f64,
    pub spread_loo_mm: f64,
    pub spread_error_percent: f64,
    pub spread_loo_std_percent: f64,
    pub stop_time_s: Option<f64>,
    pub stop_time_loo_s: Option<f64>,
    pub stop_time_error_s: Option<f64>,
}

/// The emulator at one density, as the posterior's forward model.
pub struct AtDensity<'a> {
    /// The emulator.
    pub emulator: &'a Emulator,
    /// Density of the slurry (kg/m³).
    pub density_kg_m3: f64,
}

impl Forward for AtDensity<'_> {
    fn predict(&self, tau_y_pa: f64, eta_pa_s: f64) -> ForwardPrediction {
        let f = self.emulator.reference_density_kg_m3() / self.density_kg_m3;
        let p = self
            .emulator
            .predict_unchecked_reference(tau_y_pa * f, eta_pa_s * f);
        ForwardPrediction {
            spread_m: p.spread_m,
            spread_std_m: p.spread_std_m,
            stop_time_s: Some(p.stop_time_s),
            stop_time_std_s: p.stop_time_std_s,
        }
    }
}
