//! Options of an MPS bleeding run over a configuration: the case, its rheology history
//! and the overrides a caller (the CLI) gives.

use super::config::{BleedTestConfig, BleedTestError, DensityChoice};
use crate::bleed1d::ViscosityHistory;

/// How the two solid phases settle.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum SolidsSettling {
    /// Cement and bentonite settle as one floc of their volume-weighted mean density
    /// (as the 1-D model; default).
    #[default]
    Lumped,
    /// Each phase settles with its own density.
    Separate,
}

/// The case and the overrides of an MPS bleeding run.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
pub struct BleedOptions {
    /// Site temperature (°C, −10 to 60; default 20, the paper's): the rheology ages on
    /// the Arrhenius equivalent age (E_a 33.5 kJ/mol).
    #[cfg_attr(feature = "clap", arg(long, value_name = "C"))]
    pub temperature: Option<f64>,
    /// Paper case (Case-1 or Case-2): its mix fractions (Table 3 convention) and its
    /// Table 8 rheology.
    #[cfg_attr(feature = "clap", arg(long, default_value_t = BleedOptions::default().case, value_name = "NAME"))]
    pub case: String,
    /// Rheology during the 24 h test.
    #[cfg_attr(feature = "clap", arg(long, value_enum, default_value_t = BleedOptions::default().viscosity))]
    pub viscosity: ViscosityHistory,
    /// Time-scale factor S: physical seconds per simulated second (default 200000, so
    /// 24 h = 0.432 s simulated).
    #[cfg_attr(feature = "clap", arg(long, value_name = "S"))]
    pub time_scale: Option<f64>,
    /// Seed of the phase assignment (default 1).
    #[cfg_attr(feature = "clap", arg(long, value_name = "N"))]
    pub seed: Option<u64>,
    /// Particle densities (default table4).
    #[cfg_attr(feature = "clap", arg(long, value_enum))]
    pub densities: Option<DensityChoice>,
    /// How cement and bentonite settle (default lumped, as the 1-D model).
    #[cfg_attr(feature = "clap", arg(long, value_enum))]
    pub solids: Option<SolidsSettling>,
    /// Settling (floc) diameter of both solid phases in µm (default: calibrated on
    /// Case-1 time-dependent with the model's 1-D twin: 533.3 µm with Table 4
    /// densities, 469.4 µm with true densities).
    #[cfg_attr(feature = "clap", arg(long, value_name = "UM"))]
    pub settling_diameter_um: Option<f64>,
    /// Test duration in hours (default 24).
    #[cfg_attr(feature = "clap", arg(long, value_name = "H"))]
    pub duration_h: Option<f64>,
    /// Bleeding model (default consolidation: the particle rows follow the 1-D
    /// consolidation column of `bleed-1d`; kynch: Stokes drift, Kynch fluxes, wall-plug
    /// arrest).
    #[cfg_attr(feature = "clap", arg(long, value_enum))]
    pub model: Option<crate::bleeding_model::BleedingModelChoice>,
}

impl Default for BleedOptions {
    fn default() -> Self {
        Self {
            temperature: None,
            case: "Case-1".into(),
            viscosity: ViscosityHistory::TimeDependent,
            time_scale: None,
            seed: None,
            densities: None,
            solids: None,
            settling_diameter_um: None,
            duration_h: None,
            model: None,
        }
    }
}

impl BleedOptions {
    /// The configuration of one run of `case` with `history`: a config file's case
    /// (renamed) or the case's defaults, then the overrides.
    pub fn config(
        &self,
        file_case: Option<&BleedTestConfig>,
        case: &str,
        history: ViscosityHistory,
    ) -> Result<BleedTestConfig, BleedTestError> {
        let mut c = match file_case {
            Some(f) => BleedTestConfig {
                case: case.to_string(),
                history,
                ..f.clone()
            },
            None => BleedTestConfig::for_case(case, history, self.densities.unwrap_or_default())?,
        };
        if let Some(s) = self.time_scale {
            c.time_scale = s;
        }
        if let Some(t) = self.temperature {
            c.temperature_c = Some(t);
        }
        if let Some(s) = self.seed {
            c.seed = s;
        }
        if let Some(d) = self.settling_diameter_um {
            c.cement_settling_diameter_m = d * 1e-6;
            c.bentonite_settling_diameter_m = d * 1e-6;
        }
        if let Some(h) = self.duration_h {
            c.duration_s = h * 3600.0;
        }
        if let Some(sol) = self.solids {
            c.lumped_solids = sol == SolidsSettling::Lumped;
        }
        if let Some(m) = self.model {
            c.bleeding_model = m;
        }
        Ok(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overrides_replace_the_case_defaults() {
        let o = BleedOptions {
            settling_diameter_um: Some(500.0),
            duration_h: Some(2.0),
            solids: Some(SolidsSettling::Separate),
            ..Default::default()
        };
        let c = o
            .config(None, "Case-2", ViscosityHistory::Constant)
            .unwrap();
        assert_eq!(c.case, "Case-2");
        assert_eq!(c.duration_s, 7200.0);
        assert!((c.cement_settling_diameter_m - 5e-4).abs() < 1e-15);
        assert!(!c.lumped_solids);
        assert!(BleedOptions::default()
            .config(None, "Case-9", ViscosityHistory::Constant)
            .is_err());
    }
}
