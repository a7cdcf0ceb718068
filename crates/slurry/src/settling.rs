//! Drift laws: how fast a solid phase moves relative to the mixture.
//!
//! A [`DriftLaw`] gives the relative (drift) velocity of a solid phase — cement or
//! bentonite — with respect to the volume-averaged mixture velocity, from the
//! particle's diameter and density, the fluid density, the local solid volume
//! fraction and the local rheological parameters. The fast 1-D bleeding model
//! ([`crate::bleed1d`]) and the MPS bleeding model use the same trait, so the
//! constitutive choices (which viscosity, hindrance, arrest) are shared.
//!
//! The implementation here is [`StokesDrift`]:
//!
//! * **Stokes** terminal velocity v = D² (ρp − ρf) g / (18 μ) (the paper's Eq. 7,
//!   docs/validation.md §5), with μ chosen by [`ViscosityChoice`]: the plastic
//!   viscosity η, the apparent viscosity of the slurry's own law at the particle's
//!   shear rate, or water.
//! * **Apparent viscosity at the particle's own shear rate.** The shear rate a
//!   settling sphere imposes on the fluid is taken as γ̇p = v/D (one diameter of
//!   fluid sheared by the relative velocity; a scale, documented choice). With
//!   μ = μ(γ̇p), Stokes' law becomes μ(γ̇p)·γ̇p = D Δρ g / 18: the particle shears the
//!   fluid at the rate where the law's stress τ(γ̇) equals the *buoyant stress*
//!   σb = D Δρ g / 18. For the paper's bi-viscosity Bingham law this has a closed
//!   form: below τy + η γ̇c the fluid is in the "unyielded" branch and the particle
//!   creeps at v = D² Δρ g / (18 μy), μy = η + τy/γ̇c (this is what makes ageing
//!   slurries "freeze": μy grows with τy); above it v = D (σb − τy)/η. In the ideal
//!   Bingham limit (γ̇c → 0) this drag law holds a particle at rest exactly when
//!   τy ≥ D Δρ g / 18, i.e. at a yield number Y = τy/(D Δρ g) = 1/18 ≈ 0.056, close
//!   to the 0.048 of the exact creeping-flow solution for a sphere in a Bingham
//!   fluid (Beris et al. 1985, J. Fluid Mech. 158:219, as usually quoted).
//! * **Hindered settling** ([`Hindrance`]): Richardson & Zaki (1954),
//!   v = v_Stokes (1 − φ)ⁿ, n = 4.65 for particle Reynolds numbers below 0.2,
//!   with φ the *total* local solid fraction. The Richardson–Zaki law gives the
//!   settling velocity in a closed vessel (zero volume flux), which is the solid
//!   velocity relative to the volume-averaged mixture velocity: that is the
//!   drift velocity here. Above a maximum packing fraction φmax (default 0.64,
//!   random close packing of spheres, Scott & Kilgour 1969) solids no longer move:
//!   that is the sediment.
//! * **Yield-stress arrest** ([`ArrestCriterion`]): the drift is zero when the
//!   yield stress can carry the buoyant weight. Two criteria, both without a
//!   free constant: per particle (τy ≥ Yc D Δρ g, Yc = 0.048 after Beris et al.
//!   1985), or per column (the *wall-plug* criterion: the solids' skeleton of a
//!   slice of the column is held by the yield stress along the container wall
//!   when 2 τy / R ≥ g Σ φk (ρk − ρf) — the force balance of a Bingham plug in a
//!   tube of radius R, as in the Buckingham–Reiner start-up condition
//!   ΔP/L · R/2 = τy).
//!
//! Velocities are positive downwards (in the direction of gravity), m/s.

use crate::rheology::{RheologyParams, ViscosityLaw};
use serde::{Deserialize, Serialize};

/// Standard gravity g (m/s²).
pub const GRAVITY_M_S2: f64 = 9.81;

/// Viscosity of water at 20 °C (Pa·s), the temperature of the JSCE F 522 test.
pub const WATER_VISCOSITY_20C_PA_S: f64 = 1.002e-3;

/// Richardson–Zaki exponent for particle Reynolds numbers below 0.2 (Richardson &
/// Zaki 1954; docs/validation.md §5).
pub const RICHARDSON_ZAKI_EXPONENT: f64 = 4.65;

/// Random close packing of monodisperse spheres, φ ≈ 0.64 (Scott & Kilgour 1969):
/// the default maximum solid fraction of the sediment.
pub const RANDOM_CLOSE_PACKING: f64 = 0.64;

/// Critical yield number Yc = τy/(D Δρ g) below which a sphere settles in a
/// Bingham fluid: 0.048, from the creeping-flow solution of Beris et al. (1985), as
/// usually quoted (e.g. Chhabra, *Bubbles, Drops and Particles in Non-Newtonian
/// Fluids*, 2007).
pub const BERIS_CRITICAL_YIELD_NUMBER: f64 = 0.048;

/// A settling particle (one solid phase): diameter and density.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SettlingParticle {
    /// (Effective) particle diameter D (m, > 0).
    pub diameter_m: f64,
    /// Particle density ρp (kg/m³, > 0).
    pub density_kg_m3: f64,
}

/// The local state of the mixture around a particle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LocalState {
    /// Total local solid volume fraction φ (all solid phases, –, in [0, 1]).
    pub solid_fraction: f64,
    /// Buoyant weight of the solids per unit mixture volume, g Σ φk (ρk − ρf)
    /// (N/m³); used by the wall-plug arrest criterion. The caller decides whether
    /// this is the local value or the mix's (the 1-D model passes the mix's by
    /// default, see [`crate::bleed1d::Bleed1dParams::arrest_uses_local_fraction`]).
    pub solids_buoyant_weight_n_m3: f64,
    /// Material age (s since mixing); informative (the parameters passed alongside
    /// are already those at this age).
    pub age_s: f64,
}

/// A drift law: the velocity of a solid phase relative to the volume-averaged
/// mixture velocity, positive downwards (m/s).
///
/// The velocity factorises into an unhindered terminal velocity (depending on the
/// particle, the fluid and the rheology), a hindrance factor (depending on the
/// local solid fraction) and an arrest switch; implementations provide the three,
/// and [`DriftLaw::drift_velocity_m_s`] combines them. Callers that evaluate many
/// cells at the same age (the 1-D model) call the parts separately.
pub trait DriftLaw: Send + Sync {
    /// Unhindered terminal velocity of `particle` in the fluid of density
    /// `fluid_density_kg_m3` with rheology `params` (m/s, positive downwards; negative
    /// for a particle lighter than the fluid).
    fn terminal_velocity_m_s(
        &self,
        particle: &SettlingParticle,
        fluid_density_kg_m3: f64,
        params: &RheologyParams,
    ) -> f64;

    /// Hindrance factor h(φ) in [0, 1] at total solid fraction `solid_fraction`;
    /// 0 where the solids are packed.
    fn hindrance(&self, solid_fraction: f64) -> f64;

    /// True if the yield stress holds the particle (no drift).
    fn is_arrested(
        &self,
        particle: &SettlingParticle,
        fluid_density_kg_m3: f64,
        local: &LocalState,
        params: &RheologyParams,
    ) -> bool;

    /// Drift velocity (m/s, positive downwards): terminal × hindrance, or 0 when
    /// arrested.
    fn drift_velocity_m_s(
        &self,
        particle: &SettlingParticle,
        fluid_density_kg_m3: f64,
        local: &LocalState,
        params: &RheologyParams,
    ) -> f64 {
        if self.is_arrested(particle, fluid_density_kg_m3, local, params) {
            return 0.0;
        }
        self.terminal_velocity_m_s(particle, fluid_density_kg_m3, params)
            * self.hindrance(local.solid_fraction)
    }

    /// Short description for reports.
    fn describe(&self) -> String;
}

/// Peak φ* of the batch flux φ h(φ) of `drift` on [0, `max_packing`): a grid of 4096
/// points, then golden-section refinement.
pub fn batch_flux_peak(drift: &dyn DriftLaw, max_packing: f64) -> f64 {
    let g = |phi: f64| phi * drift.hindrance(phi);
    let m = 4096;
    let mut best: usize = 0;
    for i in 0..m {
        if g(max_packing * i as f64 / m as f64) > g(max_packing * best as f64 / m as f64) {
            best = i;
        }
    }
    let (mut a, mut b) = (
        max_packing * (best.saturating_sub(1)) as f64 / m as f64,
        max_packing * ((best + 1).min(m - 1)) as f64 / m as f64,
    );
    let r = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..100 {
        let c = b - r * (b - a);
        let d = a + r * (b - a);
        if g(c) >= g(d) {
            b = d;
        } else {
            a = c;
        }
    }
    0.5 * (a + b)
}

/// Godunov (demand–supply) batch flux through a horizontal face, per unit unhindered
/// velocity: min(g(min(φa, φ*)), g(max(φb, φ*))), g(φ) = φ h(φ), with φa the solid
/// fraction above the face, φb below, φ* = [`batch_flux_peak`]. The exact Riemann flux
/// of Kynch's unimodal flux: a dense layer over a dilute one releases solids at the
/// peak flux (rarefaction), a dilute one over a dense one sends its own flux (shock).
pub fn godunov_batch_flux(drift: &dyn DriftLaw, peak: f64, phi_above: f64, phi_below: f64) -> f64 {
    let g = |phi: f64| phi * drift.hindrance(phi);
    g(phi_above.min(peak)).min(g(phi_below.max(peak)))
}

/// Which viscosity enters Stokes' law.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ViscosityChoice {
    /// The plastic viscosity η of the slurry (Pa·s), ignoring the yield stress.
    PlasticViscosity,
    /// The apparent viscosity μ(γ̇p) of the slurry's law at the particle's own shear
    /// rate γ̇p = v/D, solved self-consistently (see the [module docs](self)); for
    /// the bi-viscosity law at rest this is μy = η + τy/γ̇c, which grows with τy
    /// as the slurry ages (default).
    #[default]
    ApparentViscosity,
    /// Water at 20 °C, [`WATER_VISCOSITY_20C_PA_S`] (the settling of an isolated
    /// grain in the mixing water).
    Water,
}

impl ViscosityChoice {
    /// Name for reports.
    pub fn name(&self) -> &'static str {
        match self {
            Self::PlasticViscosity => "plastic viscosity",
            Self::ApparentViscosity => "apparent viscosity at the particle shear rate v/D",
            Self::Water => "water (20 C)",
        }
    }
}

/// Hindered settling.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub enum Hindrance {
    /// No hindrance below the packing limit: h = 1 for φ < φmax, 0 above.
    None {
        /// Maximum packing fraction φmax (–, in (0, 1]).
        max_packing: f64,
    },
    /// Richardson–Zaki: h = (1 − φ)ⁿ for φ < φmax, 0 above.
    RichardsonZaki {
        /// Exponent n (–, ≥ 0; 4.65 for Re < 0.2).
        exponent: f64,
        /// Maximum packing fraction φmax (–, in (0, 1]).
        max_packing: f64,
    },
}

impl Default for Hindrance {
    /// Richardson–Zaki with n = 4.65 and φmax = 0.64.
    fn default() -> Self {
        Self::RichardsonZaki {
            exponent: RICHARDSON_ZAKI_EXPONENT,
            max_packing: RANDOM_CLOSE_PACKING,
        }
    }
}

impl Hindrance {
    /// The factor h(φ).
    pub fn factor(&self, solid_fraction: f64) -> f64 {
        let phi = solid_fraction.max(0.0);
        match *self {
            Self::None { max_packing } => {
                if phi < max_packing {
                    1.0
                } else {
                    0.0
                }
            }
            Self::RichardsonZaki {
                exponent,
                max_packing,
            } => {
                if phi < max_packing {
                    (1.0 - phi).powf(exponent)
                } else {
                    0.0
                }
            }
        }
    }

    /// The maximum packing fraction φmax.
    pub fn max_packing(&self) -> f64 {
        match *self {
            Self::None { max_packing } | Self::RichardsonZaki { max_packing, .. } => max_packing,
        }
    }

    /// The solid fraction φ* in [0, φmax) where the batch flux φ h(φ) peaks
    /// (1/(n+1) for Richardson–Zaki, capped below φmax).
    pub fn flux_peak_fraction(&self) -> f64 {
        match *self {
            Self::None { max_packing } => max_packing * (1.0 - 1e-12),
            Self::RichardsonZaki {
                exponent,
                max_packing,
            } => (1.0 / (exponent + 1.0)).min(max_packing * (1.0 - 1e-12)),
        }
    }

    /// Check the ranges; the error names the field.
    pub fn validate(&self) -> Result<(), SettlingError> {
        let m = self.max_packing();
        if !(m > 0.0 && m <= 1.0) {
            return Err(SettlingError::MaxPacking(m));
        }
        if let Self::RichardsonZaki { exponent, .. } = *self {
            if !(exponent >= 0.0 && exponent.is_finite()) {
                return Err(SettlingError::Exponent(exponent));
            }
        }
        Ok(())
    }
}

/// A settling parameter out of its range.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum SettlingError {
    /// The maximum packing fraction is not in (0, 1].
    #[error("max packing fraction = {0}: must be in (0, 1]")]
    MaxPacking(f64),
    /// The Richardson–Zaki exponent is negative or not finite.
    #[error("Richardson-Zaki exponent = {0}: must be >= 0")]
    Exponent(f64),
    /// The critical yield number is not > 0.
    #[error("critical yield number = {0}: must be > 0")]
    CriticalYieldNumber(f64),
    /// The column radius is not > 0.
    #[error("column radius (m) = {0}: must be > 0")]
    ColumnRadius(f64),
    /// Gravity is not > 0.
    #[error("gravity = {0}: must be > 0")]
    Gravity(f64),
}

/// When the yield stress stops the drift.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub enum ArrestCriterion {
    /// Never arrested (the regularised law still slows the particle down).
    None,
    /// Per particle: arrested when τy ≥ Yc · D (ρp − ρf) g
    /// ([`BERIS_CRITICAL_YIELD_NUMBER`] is the usual Yc).
    ParticleYield {
        /// Critical yield number Yc (–, > 0).
        critical_yield_number: f64,
    },
    /// Per column slice: arrested when 2 τy / R ≥ g Σ φk (ρk − ρf), i.e. the yield
    /// stress along the container wall carries the buoyant weight of the solids.
    WallPlug {
        /// Radius R of the container (m, > 0).
        column_radius_m: f64,
    },
}

impl ArrestCriterion {
    /// Check the ranges; the error names the field.
    pub fn validate(&self) -> Result<(), SettlingError> {
        match *self {
            Self::None => Ok(()),
            Self::ParticleYield {
                critical_yield_number: y,
            } => (y > 0.0 && y.is_finite())
                .then_some(())
                .ok_or(SettlingError::CriticalYieldNumber(y)),
            Self::WallPlug { column_radius_m: r } => (r > 0.0 && r.is_finite())
                .then_some(())
                .ok_or(SettlingError::ColumnRadius(r)),
        }
    }

    /// The yield stress (Pa) at and above which the drift stops, for this particle
    /// and local state; `None` for [`ArrestCriterion::None`].
    pub fn threshold_pa(
        &self,
        particle: &SettlingParticle,
        fluid_density_kg_m3: f64,
        local: &LocalState,
        gravity_m_s2: f64,
    ) -> Option<f64> {
        match *self {
            Self::None => None,
            Self::ParticleYield {
                critical_yield_number,
            } => Some(
                critical_yield_number
                    * particle.diameter_m
                    * (particle.density_kg_m3 - fluid_density_kg_m3).abs()
                    * gravity_m_s2,
            ),
            Self::WallPlug { column_radius_m } => {
                Some(0.5 * column_radius_m * local.solids_buoyant_weight_n_m3.abs())
            }
        }
    }
}

/// Stokes drift with a choice of viscosity, hindrance and arrest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StokesDrift {
    /// Which viscosity enters Stokes' law.
    pub viscosity: ViscosityChoice,
    /// The slurry's constitutive law (used by [`ViscosityChoice::ApparentViscosity`]).
    pub law: ViscosityLaw,
    /// Hindered settling.
    pub hindrance: Hindrance,
    /// Yield-stress arrest.
    pub arrest: ArrestCriterion,
    /// Gravity g (m/s²).
    pub gravity_m_s2: f64,
}

impl Default for StokesDrift {
    /// Apparent viscosity of the bi-viscosity law, Richardson–Zaki (4.65, 0.64), no
    /// arrest, g = 9.81 m/s².
    fn default() -> Self {
        Self {
            viscosity: ViscosityChoice::ApparentViscosity,
            law: ViscosityLaw::BiViscosity,
            hindrance: Hindrance::default(),
            arrest: ArrestCriterion::None,
            gravity_m_s2: GRAVITY_M_S2,
        }
    }
}

/// The shear rate (1/s) at which `law` with `params` carries the shear stress
/// `stress_pa` (≥ 0): the inverse of τ(γ̇). Closed form for the bi-viscosity law,
/// bisection to round-off for the others (τ(γ̇) is increasing for all of them).
pub fn shear_rate_at_stress(law: ViscosityLaw, params: &RheologyParams, stress_pa: f64) -> f64 {
    let s = stress_pa.max(0.0);
    if s == 0.0 {
        return 0.0;
    }
    if law == ViscosityLaw::BiViscosity {
        let gc = params.critical_shear_rate_per_s;
        let switch = params.yield_stress_pa + params.plastic_viscosity_pa_s * gc;
        return if s <= switch {
            s / params.unyielded_viscosity()
        } else {
            (s - params.yield_stress_pa) / params.plastic_viscosity_pa_s
        };
    }
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    let mut n = 0;
    while law.stress(params, hi) < s && n < 2000 {
        lo = hi;
        hi *= 2.0;
        n += 1;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if law.stress(params, mid) < s {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

impl StokesDrift {
    /// The viscosity (Pa·s) Stokes' law uses for `particle` (for the apparent
    /// viscosity, at the self-consistent particle shear rate).
    pub fn stokes_viscosity_pa_s(
        &self,
        particle: &SettlingParticle,
        fluid_density_kg_m3: f64,
        params: &RheologyParams,
    ) -> f64 {
        match self.viscosity {
            ViscosityChoice::PlasticViscosity => params.plastic_viscosity_pa_s,
            ViscosityChoice::Water => WATER_VISCOSITY_20C_PA_S,
            ViscosityChoice::ApparentViscosity => {
                let sigma = self.buoyant_stress_pa(particle, fluid_density_kg_m3).abs();
                let g = shear_rate_at_stress(self.law, params, sigma);
                self.law.viscosity(params, g)
            }
        }
    }

    /// Buoyant stress σb = D (ρp − ρf) g / 18 (Pa): the stress scale Stokes' drag
    /// balances.
    pub fn buoyant_stress_pa(&self, particle: &SettlingParticle, fluid_density_kg_m3: f64) -> f64 {
        particle.diameter_m * (particle.density_kg_m3 - fluid_density_kg_m3) * self.gravity_m_s2
            / 18.0
    }

    /// Check the ranges; the error names the field.
    pub fn validate(&self) -> Result<(), SettlingError> {
        self.hindrance.validate()?;
        self.arrest.validate()?;
        if !(self.gravity_m_s2 > 0.0 && self.gravity_m_s2.is_finite()) {
            return Err(SettlingError::Gravity(self.gravity_m_s2));
        }
        Ok(())
    }
}

impl DriftLaw for StokesDrift {
    fn terminal_velocity_m_s(
        &self,
        particle: &SettlingParticle,
        fluid_density_kg_m3: f64,
        params: &RheologyParams,
    ) -> f64 {
        let d = particle.diameter_m;
        let drho = particle.density_kg_m3 - fluid_density_kg_m3;
        match self.viscosity {
            // v = γ̇p D with τ(γ̇p) = σb: exactly Stokes with μ = μ(γ̇p).
            ViscosityChoice::ApparentViscosity => {
                let sigma = self.buoyant_stress_pa(particle, fluid_density_kg_m3);
                sigma.signum() * shear_rate_at_stress(self.law, params, sigma.abs()) * d
            }
            _ => {
                let mu = self.stokes_viscosity_pa_s(particle, fluid_density_kg_m3, params);
                d * d * drho * self.gravity_m_s2 / (18.0 * mu)
            }
        }
    }

    fn hindrance(&self, solid_fraction: f64) -> f64 {
        self.hindrance.factor(solid_fraction)
    }

    fn is_arrested(
        &self,
        particle: &SettlingParticle,
        fluid_density_kg_m3: f64,
        local: &LocalState,
        params: &RheologyParams,
    ) -> bool {
        match self
            .arrest
            .threshold_pa(particle, fluid_density_kg_m3, local, self.gravity_m_s2)
        {
            None => false,
            Some(t) => params.yield_stress_pa >= t,
        }
    }

    fn describe(&self) -> String {
        let h = match self.hindrance {
            Hindrance::None { max_packing } => format!("no hindrance, packing {max_packing}"),
            Hindrance::RichardsonZaki {
                exponent,
                max_packing,
            } => format!("Richardson-Zaki n = {exponent}, packing {max_packing}"),
        };
        let a = match self.arrest {
            ArrestCriterion::None => "no arrest".to_string(),
            ArrestCriterion::ParticleYield {
                critical_yield_number,
            } => format!("particle arrest at Y = {critical_yield_number}"),
            ArrestCriterion::WallPlug { column_radius_m } => {
                format!("wall-plug arrest, R = {} mm", column_radius_m * 1e3)
            }
        };
        format!(
            "Stokes drift ({}, {}), {h}, {a}",
            self.viscosity.name(),
            self.law.name()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cement(d: f64) -> SettlingParticle {
        SettlingParticle {
            diameter_m: d,
            density_kg_m3: 3140.0,
        }
    }

    fn local(phi: f64) -> LocalState {
        LocalState {
            solid_fraction: phi,
            solids_buoyant_weight_n_m3: phi * 2140.0 * GRAVITY_M_S2,
            age_s: 0.0,
        }
    }

    #[test]
    fn stokes_terminal_velocity_formula() {
        // D = 20 µm, Δρ = 2140 kg/m³, η = 0.09 Pa s: v = D² Δρ g / (18 η).
        let p = RheologyParams::bingham(1.8, 0.09, 0.05);
        let drift = StokesDrift {
            viscosity: ViscosityChoice::PlasticViscosity,
            hindrance: Hindrance::None { max_packing: 1.0 },
            ..Default::default()
        };
        let v = drift.terminal_velocity_m_s(&cement(20e-6), 1000.0, &p);
        let exact = 20e-6_f64.powi(2) * 2140.0 * 9.81 / (18.0 * 0.09);
        assert!((v - exact).abs() < 1e-15 * exact.max(1.0), "{v} {exact}");
        assert!((exact - 5.183_555_6e-6).abs() < 1e-12);
        let water = StokesDrift {
            viscosity: ViscosityChoice::Water,
            ..drift
        };
        let vw = water.terminal_velocity_m_s(&cement(20e-6), 1000.0, &p);
        assert!((vw / v - 0.09 / WATER_VISCOSITY_20C_PA_S).abs() < 1e-9);
        // Twice the diameter: four times the speed; lighter than the fluid: rises.
        let v2 = drift.terminal_velocity_m_s(&cement(40e-6), 1000.0, &p);
        assert!((v2 / v - 4.0).abs() < 1e-12);
        let light = SettlingParticle {
            diameter_m: 20e-6,
            density_kg_m3: 900.0,
        };
        assert!(drift.terminal_velocity_m_s(&light, 1000.0, &p) < 0.0);
    }

    #[test]
    fn apparent_viscosity_is_self_consistent_stokes() {
        let drift = StokesDrift::default();
        for (ty, eta, d) in [
            (1.8, 0.09, 100e-6), // unyielded branch: creep with μy
            (1.8, 0.09, 5e-3),   // yielded branch
            (29.0, 0.6, 0.5e-3),
            (0.0, 0.09, 100e-6), // no yield stress: Newtonian η
        ] {
            let p = RheologyParams::bingham(ty, eta, 0.05);
            let pt = cement(d);
            let v = drift.terminal_velocity_m_s(&pt, 1000.0, &p);
            let mu = drift.stokes_viscosity_pa_s(&pt, 1000.0, &p);
            // Stokes' law with μ = μ(v/D).
            let stokes = d * d * 2140.0 * 9.81 / (18.0 * mu);
            assert!(
                (v - stokes).abs() <= 1e-12 * stokes,
                "{ty} {d}: {v} {stokes}"
            );
            let mu_again = ViscosityLaw::BiViscosity.viscosity(&p, v / d);
            assert!((mu - mu_again).abs() <= 1e-12 * mu);
        }
        // Creep branch: μ = μy exactly.
        let p = RheologyParams::bingham(1.8, 0.09, 0.05);
        let mu = drift.stokes_viscosity_pa_s(&cement(100e-6), 1000.0, &p);
        assert!((mu - p.unyielded_viscosity()).abs() < 1e-12);
        // Yielded branch: v = D (σb − τy)/η.
        let d = 5e-3;
        let sigma = d * 2140.0 * 9.81 / 18.0;
        let v = drift.terminal_velocity_m_s(&cement(d), 1000.0, &p);
        assert!((v - d * (sigma - 1.8) / 0.09).abs() < 1e-12);
    }

    #[test]
    fn bisection_inverse_matches_closed_form() {
        // The bisection path (Papanastasiou, Herschel–Bulkley) inverts τ(γ̇).
        let p = RheologyParams::bingham(10.0, 0.5, 0.05);
        for law in [ViscosityLaw::Papanastasiou, ViscosityLaw::HerschelBulkley] {
            for s in [0.01, 0.4, 10.2, 60.0] {
                let g = shear_rate_at_stress(law, &p, s);
                assert!((law.stress(&p, g) - s).abs() < 1e-9 * s, "{law:?} {s}");
            }
        }
        for s in [0.1, 10.0, 10.025, 30.0] {
            let g = shear_rate_at_stress(ViscosityLaw::BiViscosity, &p, s);
            let back = ViscosityLaw::BiViscosity.stress(&p, g);
            assert!((back - s).abs() < 1e-12 * s, "{s}: {back}");
        }
    }

    #[test]
    fn richardson_zaki_factor() {
        let h = Hindrance::default();
        assert!((h.factor(0.0) - 1.0).abs() < 1e-15);
        assert!((h.factor(0.1) - 0.9_f64.powf(4.65)).abs() < 1e-15);
        assert!((h.factor(0.1) - 0.612_671_5).abs() < 1e-7);
        assert!((h.factor(0.3) - 0.7_f64.powf(4.65)).abs() < 1e-15);
        assert_eq!(h.factor(0.64), 0.0);
        assert_eq!(h.factor(0.7), 0.0);
        assert!((h.flux_peak_fraction() - 1.0 / 5.65).abs() < 1e-15);
        // The drift velocity is terminal × hindrance.
        let drift = StokesDrift::default();
        let p = RheologyParams::bingham(1.8, 0.09, 0.05);
        let pt = cement(100e-6);
        let v0 = drift.terminal_velocity_m_s(&pt, 1000.0, &p);
        let v = drift.drift_velocity_m_s(&pt, 1000.0, &local(0.2), &p);
        assert!((v - v0 * 0.8_f64.powf(4.65)).abs() < 1e-15 * v0);
        assert!(Hindrance::RichardsonZaki {
            exponent: -1.0,
            max_packing: 0.6
        }
        .validate()
        .is_err());
        assert!(Hindrance::None { max_packing: 0.0 }.validate().is_err());
    }

    #[test]
    fn arrest_criteria() {
        let pt = cement(1e-3);
        // Particle: threshold 0.048 · 1 mm · 2140 · 9.81 = 1.0077 Pa.
        let drift = StokesDrift {
            arrest: ArrestCriterion::ParticleYield {
                critical_yield_number: BERIS_CRITICAL_YIELD_NUMBER,
            },
            ..Default::default()
        };
        let thr = drift
            .arrest
            .threshold_pa(&pt, 1000.0, &local(0.1), 9.81)
            .unwrap();
        assert!((thr - 0.048 * 1e-3 * 2140.0 * 9.81).abs() < 1e-12);
        let below = RheologyParams::bingham(0.99 * thr, 0.09, 0.05);
        let above = RheologyParams::bingham(1.01 * thr, 0.09, 0.05);
        assert!(drift.drift_velocity_m_s(&pt, 1000.0, &local(0.1), &below) > 0.0);
        assert_eq!(
            drift.drift_velocity_m_s(&pt, 1000.0, &local(0.1), &above),
            0.0
        );
        // Wall plug, R = 25 mm, φ = 0.1 cement: 0.0125 · 0.1 · 2140 · 9.81 = 26.24 Pa.
        let wall = StokesDrift {
            arrest: ArrestCriterion::WallPlug {
                column_radius_m: 0.025,
            },
            ..Default::default()
        };
        let thr = wall
            .arrest
            .threshold_pa(&pt, 1000.0, &local(0.1), 9.81)
            .unwrap();
        assert!((thr - 0.0125 * 0.1 * 2140.0 * 9.81).abs() < 1e-12);
        let p = RheologyParams::bingham(26.0, 0.6, 0.05);
        assert!(!wall.is_arrested(&pt, 1000.0, &local(0.1), &p));
        let p = RheologyParams::bingham(26.5, 0.6, 0.05);
        assert!(wall.is_arrested(&pt, 1000.0, &local(0.1), &p));
        assert!(ArrestCriterion::WallPlug {
            column_radius_m: -1.0
        }
        .validate()
        .is_err());
        assert!(!StokesDrift::default().describe().is_empty());
    }
}
