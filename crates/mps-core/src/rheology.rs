//! Constitutive laws that give each particle its dynamic viscosity.
//!
//! The core only needs μ(γ̇, phase, t); richer laws (ageing slurries, Herschel–Bulkley,
//! ...) live in the domain crate behind the same trait.

/// A viscosity law μ = f(γ̇, phase, t).
pub trait Rheology: Send + Sync {
    /// Dynamic viscosity (Pa·s) at shear rate `shear_rate` = sqrt(2 D:D) (1/s), for a
    /// particle of phase `phase`, at simulation time `time_s` (s).
    fn viscosity(&self, shear_rate: f64, phase: u8, time_s: f64) -> f64;

    /// True if μ does not depend on the shear rate (lets the solver skip γ̇ work).
    fn is_newtonian(&self) -> bool {
        false
    }

    /// Short human-readable description.
    fn describe(&self) -> String;
}

/// Constant viscosity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Newtonian {
    /// Dynamic viscosity μ (Pa·s).
    pub viscosity: f64,
}

impl Rheology for Newtonian {
    fn viscosity(&self, _: f64, _: u8, _: f64) -> f64 {
        self.viscosity
    }
    fn is_newtonian(&self) -> bool {
        true
    }
    fn describe(&self) -> String {
        format!("Newtonian mu = {} Pa s", self.viscosity)
    }
}

/// Bi-viscosity Bingham law: μ = η + τy/γ̇ for γ̇ ≥ γ̇c, μ_y = η + τy/γ̇c below.
///
/// The stress is continuous at γ̇c and the "unyielded" material creeps with viscosity μ_y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BiViscosity {
    /// Yield stress τy (Pa).
    pub yield_stress: f64,
    /// Plastic viscosity η (Pa·s).
    pub plastic_viscosity: f64,
    /// Critical shear rate γ̇c (1/s) below which μ = μ_y.
    pub critical_shear_rate: f64,
}

impl BiViscosity {
    /// Parameters that give a prescribed ratio μ_y/η (> 1): γ̇c = τy / (η (ratio − 1)).
    pub fn from_ratio(yield_stress: f64, plastic_viscosity: f64, ratio: f64) -> Self {
        Self {
            yield_stress,
            plastic_viscosity,
            critical_shear_rate: yield_stress / (plastic_viscosity * (ratio - 1.0)),
        }
    }

    /// Viscosity of the unyielded region, μ_y = η + τy/γ̇c (Pa·s).
    pub fn unyielded_viscosity(&self) -> f64 {
        self.plastic_viscosity + self.yield_stress / self.critical_shear_rate
    }
}

impl Rheology for BiViscosity {
    fn viscosity(&self, shear_rate: f64, _: u8, _: f64) -> f64 {
        let g = shear_rate.max(self.critical_shear_rate);
        self.plastic_viscosity + self.yield_stress / g
    }
    fn describe(&self) -> String {
        format!(
            "bi-viscosity Bingham tau_y = {} Pa, eta = {} Pa s, gamma_c = {} 1/s",
            self.yield_stress, self.plastic_viscosity, self.critical_shear_rate
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bi_viscosity_is_continuous_and_capped() {
        let b = BiViscosity::from_ratio(10.0, 1.0, 1000.0);
        assert!((b.unyielded_viscosity() - 1000.0).abs() < 1e-9);
        let gc = b.critical_shear_rate;
        assert!((b.viscosity(gc, 0, 0.0) - 1000.0).abs() < 1e-9);
        assert!((b.viscosity(0.0, 0, 0.0) - 1000.0).abs() < 1e-9);
        // Far above γ̇c the stress approaches τy + η γ̇.
        let s = b.viscosity(100.0, 0, 0.0) * 100.0;
        assert!((s - 110.0).abs() < 1e-9);
    }
}
