//! The 1-D bleeding model that the fast studies (`sensitivity`, `temperature`,
//! `montecarlo`, `assess`) run: consolidation of the ageing gel ([`crate::consolidation`],
//! the default) or Kynch hindered settling ([`crate::bleed1d`], kept for comparison).
//!
//! Each model has one calibrated constant: the bentonite's effective specific surface
//! S_b (m²/kg) of the consolidation model, the settling (floc) diameter D (m) of the Kynch
//! model. [`BleedingModel::constant`] and [`BleedingModel::with_constant`] read and set
//! it, [`BleedingModel::calibrate`] fits it to a measured bleeding, and
//! [`BleedingModel::constant_exponent`] gives the local exponent k of Br ∝ c^k that the
//! Monte Carlo uses to carry the scatter of the calibration measurement into the constant.

use crate::bleed1d::{calibrate as calibrate_kynch, Bleed1dError, Bleed1dParams, Column};
use crate::consolidation::{
    calibrate as calibrate_consolidation, run as run_consolidation, water_viscosity_pa_s,
    ConsolidationError, ConsolidationParams,
};
use crate::rheology::AgeingSource;
use serde::{Deserialize, Serialize};

/// Which bleeding model.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum BleedingModelChoice {
    /// Consolidation of the ageing gel (Buscall & White): Darcy flow through a network
    /// that yields in compression (default).
    #[default]
    Consolidation,
    /// Kynch hindered settling of one floc size with a yield-stress arrest (the earlier
    /// default, kept for comparison).
    Kynch,
}

impl BleedingModelChoice {
    /// Name in summaries (`consolidation`, `kynch`).
    pub fn name(self) -> &'static str {
        match self {
            Self::Consolidation => "consolidation",
            Self::Kynch => "kynch",
        }
    }
}

/// A failure of a bleeding run.
#[derive(Debug, thiserror::Error)]
pub enum BleedingError {
    /// The Kynch model refused its input.
    #[error(transparent)]
    Kynch(#[from] Bleed1dError),
    /// The consolidation model refused its input or failed.
    #[error(transparent)]
    Consolidation(#[from] ConsolidationError),
}

/// A bleeding model with its parameters (composition, the calibrated constant, cells).
#[derive(Clone, Debug, PartialEq)]
pub enum BleedingModel {
    /// Consolidation (default).
    Consolidation(ConsolidationParams),
    /// Kynch settling.
    Kynch(Bleed1dParams),
}

impl BleedingModel {
    /// The paper case's parameters of `choice` with `cells` cells (`None`: the model's
    /// default, 400 for consolidation, 1000 for Kynch).
    pub fn for_case(
        choice: BleedingModelChoice,
        case: &str,
        cells: Option<usize>,
    ) -> Result<Self, Bleed1dError> {
        Ok(match choice {
            BleedingModelChoice::Consolidation => {
                let mut p = ConsolidationParams::for_case(case)?;
                p.cells = cells.unwrap_or(p.cells);
                Self::Consolidation(p)
            }
            BleedingModelChoice::Kynch => {
                let mut p = Bleed1dParams::for_case(case)?;
                p.cells = cells.unwrap_or(p.cells);
                Self::Kynch(p)
            }
        })
    }

    /// Which model.
    pub fn choice(&self) -> BleedingModelChoice {
        match self {
            Self::Consolidation(_) => BleedingModelChoice::Consolidation,
            Self::Kynch(_) => BleedingModelChoice::Kynch,
        }
    }

    /// Cells over the column.
    pub fn cells(&self) -> usize {
        match self {
            Self::Consolidation(p) => p.cells,
            Self::Kynch(p) => p.cells,
        }
    }

    /// Check the parameters (the message names the field).
    pub fn validate(&self) -> Result<(), Bleed1dError> {
        match self {
            Self::Consolidation(p) => {
                p.validate()?;
                p.check_network()
            }
            Self::Kynch(p) => p.validate(),
        }
    }

    /// The calibrated constant: S_b (m²/kg) or D (m).
    pub fn constant(&self) -> f64 {
        match self {
            Self::Consolidation(p) => p.bentonite_specific_surface_m2_kg,
            Self::Kynch(p) => p.settling_diameter_m,
        }
    }

    /// Name of the constant with its unit, as in summaries.
    pub fn constant_name(&self) -> &'static str {
        match self {
            Self::Consolidation(_) => "bentonite_specific_surface_m2_kg",
            Self::Kynch(_) => "settling_diameter_m",
        }
    }

    /// The same model with the constant set to `c`.
    pub fn with_constant(&self, c: f64) -> Self {
        match self {
            Self::Consolidation(p) => Self::Consolidation(ConsolidationParams {
                bentonite_specific_surface_m2_kg: c,
                ..p.clone()
            }),
            Self::Kynch(p) => Self::Kynch(Bleed1dParams {
                settling_diameter_m: c,
                ..p.clone()
            }),
        }
    }

    /// The model for a column at `t_c` (°C): consolidation takes the pore-water
    /// viscosity of that temperature ([`crate::consolidation::water_viscosity_pa_s`]);
    /// the Kynch model is unchanged (its drift has no temperature).
    pub fn at_temperature(&self, t_c: f64) -> Self {
        match self {
            Self::Consolidation(p) => Self::Consolidation(ConsolidationParams {
                water_viscosity_pa_s: water_viscosity_pa_s(t_c),
                ..p.clone()
            }),
            Self::Kynch(p) => Self::Kynch(p.clone()),
        }
    }

    /// 24 h bleeding (percent) with the rheology history `source`. Kynch: stops as soon
    /// as all unpacked solids are arrested (exact when τy(age) never decreases, see
    /// [`crate::uncertainty::bleeding_fast`]).
    pub fn bleeding_percent(&self, source: &dyn AgeingSource) -> Result<f64, BleedingError> {
        match self {
            Self::Consolidation(p) => Ok(run_consolidation(p, source)?.bleeding_rate_percent),
            Self::Kynch(p) => Ok(kynch_until_arrest(p, source)?),
        }
    }

    /// The model with its constant calibrated so that `source` bleeds `target_percent`
    /// (bisection, the same as `bleed-1d --calibrate`).
    pub fn calibrate(
        &self,
        source: &dyn AgeingSource,
        target_percent: f64,
    ) -> Result<Self, BleedingError> {
        Ok(match self {
            Self::Consolidation(p) => self.with_constant(
                calibrate_consolidation(p, source, target_percent)?
                    .bentonite_specific_surface_m2_kg,
            ),
            Self::Kynch(p) => {
                self.with_constant(calibrate_kynch(p, source, target_percent)?.settling_diameter_m)
            }
        })
    }

    /// Local exponent k of Br ∝ c^k (–) at the model's constant c for `source`: from runs
    /// at 0.7 c and 1.3 c, k = ln(Br₊/Br₋)/ln(1.3/0.7). Positive for D (larger flocs
    /// bleed more), negative for S_b (a larger surface is a tighter network). An error
    /// if the bleeding does not change monotonically or vanishes.
    pub fn constant_exponent(&self, source: &dyn AgeingSource) -> Result<f64, BleedingError> {
        let c = self.constant();
        let lo = self.with_constant(0.7 * c).bleeding_percent(source)?;
        let hi = self.with_constant(1.3 * c).bleeding_percent(source)?;
        let k = (hi / lo).ln() / (1.3f64 / 0.7).ln();
        if !(lo > 0.0 && hi > 0.0 && k.is_finite() && k != 0.0) {
            return Err(Bleed1dError::Calibration(format!(
                "the bleeding does not change with {} ({lo} % at 0.7 x, {hi} % at 1.3 x)",
                self.constant_name()
            ))
            .into());
        }
        Ok(k)
    }
}

/// Kynch bleeding (percent), stopped at the arrest of all unpacked solids.
pub(crate) fn kynch_until_arrest(
    params: &Bleed1dParams,
    source: &dyn AgeingSource,
) -> Result<f64, Bleed1dError> {
    let drift = params.drift();
    let mut col = Column::new(params, &drift, source)?;
    let dur = params.duration_s;
    let mut t = 0.0;
    while t < dur {
        t = (t + params.output_interval_s).min(dur);
        col.advance_to(t);
        if col.arrest_age_s().is_some() {
            break;
        }
    }
    Ok(col.bleeding_percent())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bleed1d::{paper_source, ViscosityHistory};
    use crate::consolidation::{water_viscosity_pa_s, CALIBRATED_BENTONITE_SURFACE_M2_KG};

    #[test]
    fn water_viscosity_follows_the_tables() {
        // Recorded; tables (Kestin et al. 1978): 1.306 / 1.002 / 0.797 / 0.653 mPa s.
        let want = [
            (10.0, 1.2998628109411605e-3),
            (20.0, 1.002e-3),
            (30.0, 7.974323687162027e-4),
            (40.0, 6.51591263775007e-4),
        ];
        for (t, mu) in want {
            let got = water_viscosity_pa_s(t);
            assert!((got / mu - 1.0).abs() < 1e-12, "{t} C: {got}");
        }
    }

    #[test]
    fn the_consolidation_constant_is_the_surface_and_bleeding_falls_with_it() {
        let m = BleedingModel::for_case(BleedingModelChoice::Consolidation, "Case-1", Some(50))
            .unwrap();
        assert_eq!(m.constant(), CALIBRATED_BENTONITE_SURFACE_M2_KG);
        assert_eq!(m.constant_name(), "bentonite_specific_surface_m2_kg");
        let src = paper_source("Case-1", ViscosityHistory::TimeDependent).unwrap();
        // Recorded at 50 cells (2.500 % at 400); Br ∝ S_b^k with k = −1.367 (recorded;
        // −2 would be a pure Kozeny–Carman rate).
        let b = m.bleeding_percent(src.as_ref()).unwrap();
        assert!((b - 2.498422799974609).abs() < 1e-9, "{b}");
        let k = m.constant_exponent(src.as_ref()).unwrap();
        assert!((k - -1.3666753567482017).abs() < 1e-9, "{k}");
        // Warmer water is thinner: more bleeding at 30 °C for the same network.
        let warm = m
            .at_temperature(30.0)
            .bleeding_percent(src.as_ref())
            .unwrap();
        // Recorded: +18 % for a water viscosity 1.256 times lower.
        assert!((warm - 2.9528059635916426).abs() < 1e-9, "{warm} vs {b}");
        // Calibration on its own output returns the constant.
        let cal = m
            .with_constant(2.0 * m.constant())
            .calibrate(src.as_ref(), b)
            .unwrap();
        assert!(
            (cal.constant() / m.constant() - 1.0).abs() < 1e-4,
            "{}",
            cal.constant()
        );
    }
}
