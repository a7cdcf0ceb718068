//! Uncertainty options of the Monte Carlo studies (`montecarlo`, `assess`): the standard
//! deviations of the inputs, the temperature law, the workability threshold and the 1-D
//! resolution. The defaults live in [`Default`] only; the CLI shows them from there.

use super::fast_error::{invalid, FastStudyError};
use crate::bleeding_model::{BleedingModel, BleedingModelChoice};
use crate::consolidation::band::{literature_ensemble, LiteratureRanges};
use crate::consolidation::literature::LiteratureMember;
use crate::temperature::{
    check_temperature_c, ActivationEnergy, Arrhenius, REFERENCE_TEMPERATURE_C,
};
use crate::uncertainty::{CaseModel, UncertaintySpec};

/// Cells of the consolidation model in the Monte Carlo studies (against 400 cells and
/// 60 s steps: Case-1 2.492 vs 2.500 %, Case-2 0.091 vs 0.098 %, constant rheology 5.523
/// vs 5.527 %; docs/bleeding-1d.md).
pub const MC_CONSOLIDATION_CELLS: usize = 25;
/// Largest time step of the consolidation model in the Monte Carlo studies (s).
pub const MC_CONSOLIDATION_STEP_S: f64 = 300.0;

/// Default 1-D resolution of the Monte Carlo (cells over the 200 mm fill height).
pub const DEFAULT_MC_CELLS: usize = 250;

/// Uncertainty options shared by the Monte Carlo and the screening of a new mix.
#[derive(Clone, Debug, PartialEq, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
pub struct UncertaintyOptions {
    /// Relative standard deviation of the inverse-analysis yield stress (percent;
    /// default 20, the paper's ±20 % of §5.5 read as one standard deviation).
    #[cfg_attr(feature = "clap", arg(long, value_name = "PCT", default_value_t = UncertaintyOptions::default().tau_y_std))]
    pub tau_y_std: f64,
    /// Relative standard deviation of the plastic viscosity (percent; default 20).
    #[cfg_attr(feature = "clap", arg(long, value_name = "PCT", default_value_t = UncertaintyOptions::default().eta_std))]
    pub eta_std: f64,
    /// Relative standard deviation of the critical shear rate (percent; default 50).
    #[cfg_attr(feature = "clap", arg(long, value_name = "PCT", default_value_t = UncertaintyOptions::default().gamma_c_std))]
    pub gamma_c_std: f64,
    /// Relative standard deviation of the settling (floc) diameter, model-form part
    /// (percent; default 30, the paper's particle-size range).
    #[cfg_attr(feature = "clap", arg(long, value_name = "PCT", default_value_t = UncertaintyOptions::default().diameter_std))]
    pub diameter_std: f64,
    /// Draw the settling-diameter factor independently per case (default: one factor
    /// for all cases of a sample, D being one model constant).
    #[cfg_attr(feature = "clap", arg(long))]
    pub independent_diameters: bool,
    /// Standard deviation of a spread measurement (mm; default 5, assumed: the paper
    /// states none). It enters the inverted yield stress as (1 + ε/F)^-5.
    #[cfg_attr(feature = "clap", arg(long, value_name = "MM", default_value_t = UncertaintyOptions::default().spread_std))]
    pub spread_std: f64,
    /// Standard deviation of the temperature around its mean (°C; default 2, the
    /// paper's 20 ± 2 °C).
    #[cfg_attr(feature = "clap", arg(long, value_name = "C", default_value_t = UncertaintyOptions::default().temperature_std))]
    pub temperature_std: f64,
    /// Constant activation energy E_a (kJ/mol, >= 0). Default: Freiesleben Hansen &
    /// Pedersen, 33.5 kJ/mol at T >= 20 °C and 33.5 + 1.47 (20 - T) below.
    #[cfg_attr(
        feature = "clap",
        arg(long, value_name = "KJ_MOL", allow_negative_numbers = true)
    )]
    pub activation_energy: Option<f64>,
    /// Workability threshold on the spread (mm; default 180).
    #[cfg_attr(feature = "clap", arg(long, value_name = "MM", default_value_t = UncertaintyOptions::default().threshold))]
    pub threshold: f64,
    /// Cells of the Kynch model (default 250: 2.479 % vs 2.500 % at 1000 cells for
    /// Case-1, docs/engineering-answers.md). The consolidation model runs at 25 cells
    /// and 300 s steps (docs/bleeding-1d.md).
    #[cfg_attr(feature = "clap", arg(long, value_name = "N", default_value_t = DEFAULT_MC_CELLS))]
    pub cells: usize,
    /// The 1-D bleeding model (default consolidation; `kynch` for comparison).
    #[cfg_attr(feature = "clap", arg(long, value_enum, default_value_t = BleedingModelChoice::default()))]
    pub bleeding_model: BleedingModelChoice,
    /// Members of the consolidation model's literature ensemble: φg, m, r drawn from
    /// their ranges (docs/bleeding-1d.md), S_b calibrated on the calibration measurement
    /// for each; every sample takes one (>= 1; default 64).
    #[cfg_attr(feature = "clap", arg(long, value_name = "N", default_value_t = UncertaintyOptions::default().literature_members))]
    pub literature_members: usize,
}

impl Default for UncertaintyOptions {
    fn default() -> Self {
        Self {
            tau_y_std: 20.0,
            eta_std: 20.0,
            gamma_c_std: 50.0,
            diameter_std: 30.0,
            independent_diameters: false,
            spread_std: 5.0,
            temperature_std: 2.0,
            activation_energy: None,
            threshold: 180.0,
            cells: DEFAULT_MC_CELLS,
            bleeding_model: BleedingModelChoice::default(),
            literature_members: 64,
        }
    }
}

/// The Arrhenius law of an optional constant activation energy (kJ/mol; `None`: the
/// Freiesleben Hansen & Pedersen law), at the reference temperature.
pub fn arrhenius_of(activation_energy_kj_mol: Option<f64>) -> Result<Arrhenius, FastStudyError> {
    let act = match activation_energy_kj_mol {
        None => ActivationEnergy::FreieslebenHansenPedersen,
        Some(kj) => ActivationEnergy::constant(kj * 1000.0)?,
    };
    Ok(Arrhenius::new(act, REFERENCE_TEMPERATURE_C)?)
}

impl UncertaintyOptions {
    /// `model` at the Monte Carlo resolution: Kynch at --cells, consolidation at
    /// `MC_CONSOLIDATION_CELLS` (25) and `MC_CONSOLIDATION_STEP_S` (300 s).
    pub fn resolution(&self, model: &BleedingModel) -> BleedingModel {
        match model {
            BleedingModel::Kynch(p) => BleedingModel::Kynch(crate::bleed1d::Bleed1dParams {
                cells: self.cells,
                ..p.clone()
            }),
            BleedingModel::Consolidation(p) => {
                BleedingModel::Consolidation(crate::consolidation::ConsolidationParams {
                    cells: MC_CONSOLIDATION_CELLS,
                    max_time_step_s: MC_CONSOLIDATION_STEP_S,
                    ..p.clone()
                })
            }
        }
    }

    /// The literature ensemble of a consolidation study, calibrated on `case` (its
    /// bleeding history) to `target_percent`, seeded with `seed`; empty for Kynch.
    pub fn literature(
        &self,
        case: &CaseModel,
        target_percent: f64,
        seed: u64,
    ) -> Result<Vec<LiteratureMember>, FastStudyError> {
        let BleedingModel::Consolidation(p) = &case.bleed else {
            return Ok(Vec::new());
        };
        if self.literature_members == 0 {
            return Err(invalid("--literature-members = 0: need at least 1"));
        }
        Ok(literature_ensemble(
            &LiteratureRanges::default(),
            (p, &case.bleeding_source, target_percent),
            self.literature_members,
            seed,
        )?)
    }

    /// The Arrhenius law of the options.
    pub fn arrhenius(&self) -> Result<Arrhenius, FastStudyError> {
        arrhenius_of(self.activation_energy)
    }

    /// The spec (diameter exponent still to be set), for mean temperature `t_c` (°C).
    pub fn spec(&self, t_c: f64) -> Result<UncertaintySpec, FastStudyError> {
        check_temperature_c("temperature", t_c)?;
        if !(self.temperature_std.is_finite() && self.temperature_std >= 0.0) {
            return Err(invalid(format!(
                "--temperature-std = {} °C: must be >= 0",
                self.temperature_std
            )));
        }
        let s = UncertaintySpec {
            tau_y_rel_std: self.tau_y_std / 100.0,
            eta_rel_std: self.eta_std / 100.0,
            gamma_c_rel_std: self.gamma_c_std / 100.0,
            diameter_rel_std: self.diameter_std / 100.0,
            diameter_common: !self.independent_diameters,
            spread_std_mm: self.spread_std,
            temperature_mean_c: t_c,
            temperature_std_c: self.temperature_std,
            arrhenius: self.arrhenius()?,
            threshold_mm: self.threshold,
            ..UncertaintySpec::default()
        };
        s.validate()?;
        check_cells(self.cells)?;
        Ok(s)
    }
}

/// The 1-D resolution must be at least 10 cells.
pub fn check_cells(cells: usize) -> Result<(), FastStudyError> {
    if cells < 10 {
        return Err(invalid(format!("--cells = {cells}: must be >= 10")));
    }
    Ok(())
}

/// The paper cases named by `case`: `all` (both) or one name.
pub fn paper_case_names(case: &str) -> Result<Vec<String>, FastStudyError> {
    Ok(if case.eq_ignore_ascii_case("all") {
        vec!["Case-1".into(), "Case-2".into()]
    } else {
        vec![crate::mix::paper_case(case)?.name]
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_spec_carries_the_options_as_fractions() {
        let s = UncertaintyOptions::default().spec(20.0).unwrap();
        assert_eq!(s.tau_y_rel_std, 0.2);
        assert_eq!(s.gamma_c_rel_std, 0.5);
        assert!(s.diameter_common);
        assert_eq!(s.threshold_mm, 180.0);
    }

    #[test]
    fn too_few_cells_and_a_negative_temperature_spread_are_refused() {
        let o = UncertaintyOptions {
            cells: 9,
            ..Default::default()
        };
        assert!(o
            .spec(20.0)
            .unwrap_err()
            .to_string()
            .contains("--cells = 9"));
        let o = UncertaintyOptions {
            temperature_std: -1.0,
            ..Default::default()
        };
        assert!(o.spec(20.0).is_err());
        assert!(paper_case_names("Case-3").is_err());
        assert_eq!(paper_case_names("ALL").unwrap().len(), 2);
    }
}
