//! Constitutive laws μ(γ̇) of a yield-stress slurry.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A rheological parameter out of its range.
#[derive(Clone, Debug, Error, PartialEq)]
#[error("{field} = {value}: must be {allowed}")]
pub struct RheologyError {
    /// The parameter, with its unit.
    pub field: &'static str,
    /// The value given.
    pub value: f64,
    /// The allowed range.
    pub allowed: &'static str,
}

/// Parameters of a (generalised) Bingham fluid at one material age. SI units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RheologyParams {
    /// Yield stress τy (Pa, ≥ 0).
    pub yield_stress_pa: f64,
    /// Plastic viscosity η (Pa·s, > 0); for Herschel–Bulkley the consistency K
    /// (Pa·sⁿ).
    pub plastic_viscosity_pa_s: f64,
    /// Critical shear rate γ̇c (1/s, > 0) of the bi-viscosity switch (paper: 0.05);
    /// for Papanastasiou the regularisation exponent is m = 1/γ̇c (s).
    pub critical_shear_rate_per_s: f64,
    /// Flow index n of Herschel–Bulkley (–, > 0; 1 = Bingham; ignored by the other
    /// laws).
    pub flow_index: f64,
}

impl Default for RheologyParams {
    /// The paper's Case-1 at 0 min (Table 8): τy = 1.8 Pa, η = 0.09 Pa·s, γ̇c = 0.05 1/s.
    fn default() -> Self {
        Self::bingham(1.8, 0.09, 0.05)
    }
}

impl RheologyParams {
    /// Bingham parameters (flow index 1).
    pub fn bingham(yield_stress_pa: f64, plastic_viscosity_pa_s: f64, gamma_c: f64) -> Self {
        Self {
            yield_stress_pa,
            plastic_viscosity_pa_s,
            critical_shear_rate_per_s: gamma_c,
            flow_index: 1.0,
        }
    }

    /// Check the ranges; the error names the field.
    pub fn validate(&self) -> Result<(), RheologyError> {
        let bad = |field: &'static str, value: f64, allowed: &'static str| {
            Err(RheologyError {
                field,
                value,
                allowed,
            })
        };
        if !(self.yield_stress_pa >= 0.0 && self.yield_stress_pa.is_finite()) {
            return bad("yield stress (Pa)", self.yield_stress_pa, ">= 0");
        }
        if !(self.plastic_viscosity_pa_s > 0.0 && self.plastic_viscosity_pa_s.is_finite()) {
            return bad(
                "plastic viscosity (Pa s)",
                self.plastic_viscosity_pa_s,
                "> 0",
            );
        }
        if !(self.critical_shear_rate_per_s > 0.0 && self.critical_shear_rate_per_s.is_finite()) {
            return bad(
                "critical shear rate (1/s)",
                self.critical_shear_rate_per_s,
                "> 0",
            );
        }
        if !(self.flow_index > 0.0 && self.flow_index.is_finite()) {
            return bad("flow index", self.flow_index, "> 0");
        }
        Ok(())
    }

    /// Viscosity of the immobile region of the bi-viscosity law, μ_y = η + τy/γ̇c (Pa·s).
    pub fn unyielded_viscosity(&self) -> f64 {
        self.plastic_viscosity_pa_s + self.yield_stress_pa / self.critical_shear_rate_per_s
    }

    /// Linear interpolation between two parameter sets (weight `w` on `other`).
    pub fn lerp(&self, other: &Self, w: f64) -> Self {
        let l = |a: f64, b: f64| a + w * (b - a);
        Self {
            yield_stress_pa: l(self.yield_stress_pa, other.yield_stress_pa),
            plastic_viscosity_pa_s: l(self.plastic_viscosity_pa_s, other.plastic_viscosity_pa_s),
            critical_shear_rate_per_s: l(
                self.critical_shear_rate_per_s,
                other.critical_shear_rate_per_s,
            ),
            flow_index: l(self.flow_index, other.flow_index),
        }
    }
}

/// Which regularisation of the yield stress is used.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum ViscosityLaw {
    /// The paper's bi-viscosity Bingham law (Eq. 4–5): μ = η + τy/γ̇ for γ̇ ≥ γ̇c,
    /// μ = η + τy/γ̇c below (default).
    #[default]
    BiViscosity,
    /// Bi-viscosity Herschel–Bulkley: μ = τy/γ̇ + K γ̇ⁿ⁻¹ for γ̇ ≥ γ̇c, the value at γ̇c
    /// below.
    HerschelBulkley,
    /// Papanastasiou (1987): μ = η + τy (1 − exp(−m γ̇))/γ̇ with m = 1/γ̇c; μ(0) =
    /// η + τy m equals the bi-viscosity μ_y, so both laws share one parameter set.
    Papanastasiou,
}

impl ViscosityLaw {
    /// Name for reports.
    pub fn name(&self) -> &'static str {
        match self {
            Self::BiViscosity => "bi-viscosity Bingham",
            Self::HerschelBulkley => "bi-viscosity Herschel-Bulkley",
            Self::Papanastasiou => "Papanastasiou Bingham",
        }
    }

    /// Apparent viscosity μ (Pa·s) at shear rate γ̇ = sqrt(2 D:D) (1/s).
    pub fn viscosity(&self, p: &RheologyParams, shear_rate: f64) -> f64 {
        let g = shear_rate.max(0.0);
        let (ty, eta, gc) = (
            p.yield_stress_pa,
            p.plastic_viscosity_pa_s,
            p.critical_shear_rate_per_s,
        );
        match self {
            Self::BiViscosity => eta + ty / g.max(gc),
            Self::HerschelBulkley => {
                let g = g.max(gc);
                ty / g + eta * g.powf(p.flow_index - 1.0)
            }
            Self::Papanastasiou => {
                let m = 1.0 / gc;
                let x = m * g;
                // (1 − e^{−x})/γ̇ = m (1 − e^{−x})/x, with the series near 0.
                let f = if x < 1e-6 {
                    1.0 - 0.5 * x
                } else {
                    -(-x).exp_m1() / x
                };
                eta + ty * m * f
            }
        }
    }

    /// Shear stress τ = μ γ̇ (Pa) at shear rate γ̇ (1/s).
    pub fn stress(&self, p: &RheologyParams, shear_rate: f64) -> f64 {
        self.viscosity(p, shear_rate) * shear_rate
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bi_viscosity_matches_paper_form() {
        let p = RheologyParams::bingham(170.0, 2.0, 0.05);
        let l = ViscosityLaw::BiViscosity;
        assert!((l.viscosity(&p, 0.0) - 3402.0).abs() < 1e-9);
        assert!((p.unyielded_viscosity() - 3402.0).abs() < 1e-9);
        assert!((l.stress(&p, 10.0) - (170.0 + 20.0)).abs() < 1e-9);
        // Continuous at the switch.
        let a = l.viscosity(&p, 0.05 * (1.0 - 1e-12));
        let b = l.viscosity(&p, 0.05 * (1.0 + 1e-12));
        assert!((a - b).abs() / a < 1e-9);
    }

    #[test]
    fn herschel_bulkley_reduces_to_bingham_at_n1() {
        let p = RheologyParams::bingham(10.0, 0.5, 0.05);
        for g in [0.0, 0.01, 0.05, 1.0, 100.0] {
            let a = ViscosityLaw::BiViscosity.viscosity(&p, g);
            let b = ViscosityLaw::HerschelBulkley.viscosity(&p, g);
            assert!((a - b).abs() < 1e-9 * a, "{g}: {a} {b}");
        }
        let shear_thinning = RheologyParams {
            flow_index: 0.5,
            ..p
        };
        // τ = τy + K γ̇^n at γ̇ = 4: 10 + 0.5·2 = 11.
        let s = ViscosityLaw::HerschelBulkley.stress(&shear_thinning, 4.0);
        assert!((s - 11.0).abs() < 1e-9);
    }

    #[test]
    fn papanastasiou_limits() {
        let p = RheologyParams::bingham(10.0, 0.5, 0.05);
        let l = ViscosityLaw::Papanastasiou;
        // γ̇ → 0: η + τy m = bi-viscosity μ_y.
        assert!((l.viscosity(&p, 0.0) - p.unyielded_viscosity()).abs() < 1e-9);
        assert!((l.viscosity(&p, 1e-9) - p.unyielded_viscosity()).abs() < 1e-5);
        // Large γ̇: Bingham stress τy + η γ̇.
        let s = l.stress(&p, 100.0);
        assert!((s - 60.0).abs() < 1e-6);
    }

    #[test]
    fn validate_names_the_field() {
        let mut p = RheologyParams::default();
        assert!(p.validate().is_ok());
        p.plastic_viscosity_pa_s = 0.0;
        assert!(p
            .validate()
            .unwrap_err()
            .to_string()
            .contains("plastic viscosity"));
        p = RheologyParams {
            yield_stress_pa: -1.0,
            ..Default::default()
        };
        assert!(p
            .validate()
            .unwrap_err()
            .to_string()
            .contains("yield stress"));
    }
}
