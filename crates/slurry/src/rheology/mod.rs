//! Slurry rheology: viscosity laws of a yield-stress fluid and their ageing.
//!
//! * [`law`]: the constitutive laws (bi-viscosity Bingham as in the paper,
//!   bi-viscosity Herschel–Bulkley, Papanastasiou-regularised Bingham) giving an
//!   apparent viscosity μ(γ̇) from a set of [`RheologyParams`].
//! * [`source`]: where the parameters come from as the slurry ages: the
//!   [`source::AgeingSource`] trait with constant and piecewise-linear
//!   implementations (fitted laws live in the ageing module).
//! * [`SlurryRheology`]: glues a law and a source into the core's
//!   [`mps_core::rheology::Rheology`] trait, mapping simulation time to material
//!   age.
//!
//! ## Strain-rate convention
//!
//! The shear rate is γ̇ = sqrt(2 D:D) with D the symmetric strain-rate tensor
//! (D = ½(∇u + ∇uᵀ)); in simple shear u = γ̇ y this is the usual γ̇. The paper
//! writes the bi-viscosity switch with Π = ε̇ᵢⱼε̇ᵢⱼ and Πc = 2πc² (Eq. 4–6). That
//! relation is consistent with a simple-shear rate πc only if the paper's ε̇ is
//! the *engineering* rate ε̇ = 2D (then Π = 2γ̇² in simple shear and Πc = 2πc²
//! ⇔ γ̇c = πc). We adopt this reading: the paper's πc = 0.05 1/s is our γ̇c.
//! (Were ε̇ = D, the paper's switch would sit at γ̇ = 2πc = 0.1 1/s; the final
//! spread is insensitive to γ̇c over a decade, see docs/validation.md.)

pub mod law;
pub mod source;

pub use law::{RheologyError, RheologyParams, ViscosityLaw};
pub use source::{AgeingSource, ConstantSource, PiecewiseLinearSource, SourceError};

use mps_core::rheology::Rheology;
use std::sync::Arc;

/// A slurry viscosity law whose parameters follow the material age.
///
/// The material age at simulation time t (s) is `age_at_start_s + time_factor · t`:
/// the flow test lasts about a second, so its age is effectively constant; the
/// bleeding test uses `time_factor` > 1 to cover 24 h of ageing in a short simulation.
#[derive(Clone)]
pub struct SlurryRheology {
    /// The constitutive law.
    pub law: ViscosityLaw,
    /// Parameters as a function of age.
    pub source: Arc<dyn AgeingSource>,
    /// Material age at simulation time 0 (s).
    pub age_at_start_s: f64,
    /// Physical seconds of ageing per simulated second (1 = real time).
    pub time_factor: f64,
}

impl SlurryRheology {
    /// Material age (s) at simulation time `time_s` (s).
    pub fn age_s(&self, time_s: f64) -> f64 {
        self.age_at_start_s + self.time_factor * time_s
    }

    /// The parameters in force at simulation time `time_s` (s).
    pub fn params_at(&self, time_s: f64) -> RheologyParams {
        self.source.params_at(self.age_s(time_s))
    }
}

impl std::fmt::Debug for SlurryRheology {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SlurryRheology")
            .field("law", &self.law)
            .field("source", &self.source.describe())
            .field("age_at_start_s", &self.age_at_start_s)
            .field("time_factor", &self.time_factor)
            .finish()
    }
}

impl Rheology for SlurryRheology {
    fn viscosity(&self, shear_rate: f64, _phase: u8, time_s: f64) -> f64 {
        self.law.viscosity(&self.params_at(time_s), shear_rate)
    }

    fn describe(&self) -> String {
        format!(
            "{} with parameters from {} (age at start {:.1} min, time factor {})",
            self.law.name(),
            self.source.describe(),
            self.age_at_start_s / 60.0,
            self.time_factor
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn age_maps_simulation_time() {
        let src = PiecewiseLinearSource::new(
            vec![0.0, 3600.0],
            vec![
                RheologyParams::bingham(2.0, 0.1, 0.05),
                RheologyParams::bingham(20.0, 1.0, 0.05),
            ],
        )
        .unwrap();
        let r = SlurryRheology {
            law: ViscosityLaw::BiViscosity,
            source: Arc::new(src),
            age_at_start_s: 1800.0,
            time_factor: 100.0,
        };
        assert_eq!(r.age_s(9.0), 2700.0);
        let p = r.params_at(0.0);
        assert!((p.yield_stress_pa - 11.0).abs() < 1e-12);
        // Far below γ̇c the viscosity is the capped one η + τy/γ̇c.
        let mu = r.viscosity(1e-9, 0, 0.0);
        assert!((mu - (0.55 + 11.0 / 0.05)).abs() < 1e-9);
    }
}
