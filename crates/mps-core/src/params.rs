//! Solver parameters. Every field documents its meaning, unit and default; configs are
//! TOML with unknown fields refused (`deny_unknown_fields`).

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A parameter outside its allowed range.
#[derive(Clone, Debug, Error, PartialEq)]
#[error("invalid parameter `{field}` = {value}: must be {allowed}")]
pub struct ParamError {
    /// Dotted field name, e.g. `ppe.rel_tol`.
    pub field: String,
    /// Offending value, as text.
    pub value: String,
    /// The allowed range, in words.
    pub allowed: String,
}

impl ParamError {
    /// Build an error for `field`.
    pub fn new(field: &str, value: impl ToString, allowed: &str) -> Self {
        Self {
            field: field.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }
    }
}

/// Check `lo < v < hi` (open) or `lo <= v <= hi` (closed), finite.
pub fn check_range(field: &str, v: f64, lo: f64, hi: f64, closed: bool) -> Result<(), ParamError> {
    let ok = v.is_finite()
        && if closed {
            v >= lo && v <= hi
        } else {
            v > lo && v < hi
        };
    if ok {
        Ok(())
    } else {
        let allowed = match (closed, hi.is_infinite()) {
            (false, true) => format!("> {lo}"),
            (true, true) => format!(">= {lo}"),
            (false, false) => format!("in ({lo}, {hi})"),
            (true, false) => format!("in [{lo}, {hi}]"),
        };
        Err(ParamError::new(field, v, &allowed))
    }
}

/// Laplacian model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LaplacianKind {
    /// Koshizuka's 2d/(λ n0) Σ (φj − φi) w(r).
    Standard,
    /// Khayyer–Gotoh-type kernel re/r³, normalised on the lattice.
    HigherOrder,
}

/// Velocity condition at walls.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WallSlip {
    /// Wall particles carry the wall velocity into the viscous term.
    NoSlip,
    /// Wall particles are left out of the viscous term (no tangential stress).
    FreeSlip,
}

/// Pressure Poisson equation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PpeParams {
    /// Relative residual tolerance of the CG solve (default 1e-5; the peer dam break's
    /// front agrees with a 1e-10 solve to better than 0.1 %, docs/benchmarks.md).
    pub rel_tol: f64,
    /// Iteration cap of the CG solve (default 5000).
    pub max_iter: usize,
    /// Weight β of the divergence term (ρ/Δt) ∇·u* of the source (default 1).
    pub divergence_weight: f64,
    /// Weight γ of the number-density term γ (ρ/Δt²)(n0 − n*)/n0 of the source;
    /// dimensionless in [0, 1] (default 0.05: at 0.01 a 3-D corner particle of a column
    /// at rest slowly sinks through the floor, docs/validation.md).
    pub density_weight: f64,
    /// Artificial sound speed c (m/s) of the PPE's artificial compressibility: adds
    /// 1/(c² Δt²) to the diagonal (α ρ/Δt² with α ρ = 1/c²) and keeps the matrix SPD when
    /// a region has no free surface. Default 1000 m/s: the former fixed α = 1e-9 1/Pa at
    /// the density of water. Stated as a speed, not as α in 1/Pa, so that the model is
    /// exactly similar in density (runs at equal τy/ρ and η/ρ agree to rounding,
    /// docs/validation.md §7b′). TOML `inf` for none.
    pub sound_speed_m_s: f64,
    /// Laplacian model of the PPE (default `higher-order`).
    pub laplacian: LaplacianKind,
    /// Set negative pressures to zero before the gradient (default true).
    pub clamp_negative: bool,
    /// Two-level preconditioning of the CG solve ([`crate::linalg::TwoLevel`]): size of
    /// the coarse cells that group the unknowns into aggregates, in units of l0, 2 to
    /// 1000; `None` = Jacobi only. Default `Some(5.0)` (the choice of 5 l0:
    /// docs/decisions.md, Linear solvers; gains: docs/benchmarks.md). TOML: a number, or `false` for off
    /// (absent = the default); the former spelling `0` for off is refused.
    #[serde(with = "cell_or_off")]
    pub coarse_cell: Option<f64>,
}

impl Default for PpeParams {
    fn default() -> Self {
        Self {
            rel_tol: 1e-5,
            max_iter: 5000,
            divergence_weight: 1.0,
            density_weight: 0.05,
            sound_speed_m_s: 1000.0,
            laplacian: LaplacianKind::HigherOrder,
            clamp_negative: true,
            coarse_cell: Some(5.0),
        }
    }
}

/// Implicit viscous step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ViscousParams {
    /// Relative residual tolerance of the CG solve per velocity component (default 1e-8).
    pub rel_tol: f64,
    /// Iteration cap (default 5000).
    pub max_iter: usize,
    /// Incremental projection (default true): the viscous predictor also carries the
    /// previous step's pressure force −∇pⁿ/ρ, which is taken out again before the PPE, so
    /// the implicit viscous operator acts only on the part of the forcing that pressure
    /// does not balance. Without it (false, the classic non-incremental MPS split) the
    /// predictor diffuses the whole of gravity; when μΔt/(ρ l0²) ≫ 1 (bi-viscosity plugs)
    /// the walls then carry part of the weight through viscous stress and the pressure
    /// falls below hydrostatic. Unstable in a closed channel at μΔt/(ρ l0²) ≈ 6·10⁵.
    /// Measurements: docs/decisions.md, "Incremental projection".
    pub incremental_pressure: bool,
    /// Viscosity of the no-slip wall coupling (default `wall-shear`): `particle` uses the
    /// fluid particle's own μ_i (from its neighbourhood-averaged shear rate);
    /// `wall-shear` evaluates the rheology at the wall shear rate |u_i − u_w|/d_i for the
    /// particles next to the wall (d_i < l0; farther ones keep μ_i), so the stress passed
    /// to the wall is the law's stress at the shear the wall term applies.
    /// With `particle` a yield-stress layer a few particles thick reads a smoothed γ̇ below
    /// γ̇c next to the plate and takes the unyielded viscosity there (measurements:
    /// docs/decisions.md, "Wall law for the no-slip coupling").
    pub wall_viscosity: WallViscosityModel,
    /// Moment-corrected viscous Laplacian: each fluid particle's pair weights carry a
    /// tensor that makes the operator exact for quadratic fields on its current
    /// neighbourhood, instead of the lattice constant 2d/(λ n0) of the standard
    /// Laplacian (`moment_laplacian.rs`). Default true (the effect on the Poiseuille,
    /// film and heap errors: docs/decisions.md, Operators). The viscous term always uses
    /// the standard Laplacian (the higher-order kernel was rejected, same place).
    pub moment_corrected: bool,
    /// Two-level preconditioning of the CG solves ([`crate::linalg::TwoLevel`]): coarse
    /// cell size in units of l0, 2 to 1000; `None` = Jacobi only. Default `Some(5.0)`
    /// (gains: docs/benchmarks.md). Used only in steps whose diffusion number max μΔt/(ρ l0²)
    /// exceeds [`crate::viscous::TWO_LEVEL_MIN_DIFFUSION`] (not for water). TOML: a
    /// number, or `false` for off (absent = the default); `0` is refused.
    #[serde(with = "cell_or_off")]
    pub coarse_cell: Option<f64>,
    /// The discrete viscous term (default `laplacian`, the component-wise ∇·(μ∇u));
    /// `stress` is ∇·(μ(∇u + ∇uᵀ)) as central pair forces along the pair direction,
    /// traction-free at a free surface ([`crate::viscous_stress`]). The stress operator
    /// is not yet the default: its comparison on the slurry runs is not complete
    /// (docs/decisions.md, "Viscous stress operator").
    pub operator: ViscousOperator,
    /// Divergence penalty of the stress operator, κ = λ/μ (default 0: off; 10 in
    /// `examples/viscous-stress.toml`): the implicit viscous step adds λ ∇(∇·u) with
    /// λ_i = κ μ_i, discretised as the exact adjoint of the MPS divergence of the fluid
    /// and its mirror images ([`crate::divergence_penalty`]), so the predictor carries
    /// the pressure −λ ∇·u, whose natural condition at a free surface is zero total
    /// traction, where the PPE holds p = 0. Only with `operator = "stress"`; 0 to 10⁴.
    /// Measurements and the choice of κ: docs/decisions.md, "Divergence penalty".
    pub bulk_penalty: f64,
}

/// The discrete viscous term of the implicit viscous step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ViscousOperator {
    /// Component-wise Laplacian Σ a_ij μ_ij (u_j − u_i): ∇·(μ∇u), natural condition
    /// μ ∂u/∂n = 0 at a free surface.
    Laplacian,
    /// Pairwise projected stress Σ (d+2) a_ij μ_ij ((u_j − u_i)·e_ij) e_ij: ∇·(μ(∇u + ∇uᵀ))
    /// plus a bulk term that vanishes for solenoidal u; zero traction at a free surface.
    Stress,
}

/// Viscosity of the no-slip wall coupling in the viscous step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WallViscosityModel {
    /// The fluid particle's own viscosity.
    Particle,
    /// The rheology at the wall shear rate |u_i − u_w|/d_i.
    WallShear,
}

impl Default for ViscousParams {
    fn default() -> Self {
        Self {
            rel_tol: 1e-8,
            max_iter: 5000,
            incremental_pressure: true,
            wall_viscosity: WallViscosityModel::WallShear,
            moment_corrected: true,
            coarse_cell: Some(5.0),
            operator: ViscousOperator::Laplacian,
            bulk_penalty: 0.0,
        }
    }
}

impl PpeParams {
    /// Check the ranges (field names as in `[solver.ppe]`).
    pub fn validate(&self) -> Result<(), ParamError> {
        check_range("ppe.rel_tol", self.rel_tol, 0.0, 1.0, false)?;
        if self.max_iter == 0 {
            return Err(ParamError::new("ppe.max_iter", 0, ">= 1"));
        }
        check_range(
            "ppe.divergence_weight",
            self.divergence_weight,
            0.0,
            1.0,
            true,
        )?;
        check_range("ppe.density_weight", self.density_weight, 0.0, 1.0, true)?;
        if self.sound_speed_m_s != f64::INFINITY {
            check_range(
                "ppe.sound_speed_m_s",
                self.sound_speed_m_s,
                1.0,
                f64::INFINITY,
                true,
            )?;
        }
        check_coarse_cell("ppe.coarse_cell", self.coarse_cell)
    }
}

impl ViscousParams {
    /// Check the ranges (field names as in `[solver.viscous]`).
    pub fn validate(&self) -> Result<(), ParamError> {
        check_range("viscous.rel_tol", self.rel_tol, 0.0, 1.0, false)?;
        if self.max_iter == 0 {
            return Err(ParamError::new("viscous.max_iter", 0, ">= 1"));
        }
        check_range("viscous.bulk_penalty", self.bulk_penalty, 0.0, 1e4, true)?;
        if self.bulk_penalty > 0.0 && self.operator != ViscousOperator::Stress {
            return Err(ParamError::new(
                "viscous.bulk_penalty",
                self.bulk_penalty,
                "0 unless operator = \"stress\" (the Laplacian has no divergence penalty)",
            ));
        }
        check_coarse_cell("viscous.coarse_cell", self.coarse_cell)
    }
}

/// A coarse cell size is off or 2 to 1000 (units of l0).
fn check_coarse_cell(field: &str, cell: Option<f64>) -> Result<(), ParamError> {
    match cell {
        Some(cc) if !(2.0..=1000.0).contains(&cc) => Err(ParamError::new(
            field,
            cc,
            "2 to 1000 (coarse cell size in units of l0), or false for off",
        )),
        _ => Ok(()),
    }
}

/// Serde form of an optional coarse cell size: a number, or `false` (or null) for `None`.
mod cell_or_off {
    use serde::de::{self, Visitor};
    use serde::{Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(h) => s.serialize_f64(*h),
            None => s.serialize_bool(false),
        }
    }

    struct CellOrOff;

    impl<'de> Visitor<'de> for CellOrOff {
        type Value = Option<f64>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a coarse cell size in units of l0, or false for off")
        }
        fn visit_bool<E: de::Error>(self, v: bool) -> Result<Self::Value, E> {
            if v {
                Err(E::invalid_value(de::Unexpected::Bool(v), &self))
            } else {
                Ok(None)
            }
        }
        fn visit_f64<E: de::Error>(self, v: f64) -> Result<Self::Value, E> {
            Ok(Some(v))
        }
        fn visit_i64<E: de::Error>(self, v: i64) -> Result<Self::Value, E> {
            Ok(Some(v as f64))
        }
        fn visit_u64<E: de::Error>(self, v: u64) -> Result<Self::Value, E> {
            Ok(Some(v as f64))
        }
        fn visit_unit<E: de::Error>(self) -> Result<Self::Value, E> {
            Ok(None)
        }
        fn visit_none<E: de::Error>(self) -> Result<Self::Value, E> {
            Ok(None)
        }
        fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<Self::Value, D::Error> {
            d.deserialize_any(CellOrOff)
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
        d.deserialize_any(CellOrOff)
    }
}

/// Free-surface detection.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FreeSurfaceParams {
    /// Candidate if n_i < beta · n0 (dimensionless, default 0.97).
    pub beta: f64,
    /// A candidate is on the surface if it has fewer than `count_beta` · N0 neighbours
    /// (default 0.85) ...
    pub count_beta: f64,
    /// ... or its neighbours' centroid is offset by more than `offset_alpha` · l0 from it
    /// (default 0.2).
    pub offset_alpha: f64,
}

impl Default for FreeSurfaceParams {
    fn default() -> Self {
        Self {
            beta: 0.97,
            count_beta: 0.85,
            offset_alpha: 0.2,
        }
    }
}

/// Particle shifting (Lind et al. 2012 concentration-gradient form). On by default;
/// `shifting = false` under `[solver]` switches it off ([`SolverParams::shifting`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ShiftingParams {
    /// Coefficient A in δr = −A l0 |u| Δt ∇C (dimensionless, default 2).
    pub coefficient: f64,
    /// Cap on |δr| as a fraction of l0 per step (default 0.1).
    pub max_fraction: f64,
}

impl Default for ShiftingParams {
    fn default() -> Self {
        Self {
            coefficient: 2.0,
            max_fraction: 0.1,
        }
    }
}

/// Particle collision model (and the wall guard). On by default; `collision = false`
/// under `[solver]` switches both off ([`SolverParams::collision`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CollisionParams {
    /// Collision distance as a fraction of l0 (default 0.5, as MPS-Basic).
    pub distance: f64,
    /// Restitution coefficient e in [0, 1] (default 0.2, as MPS-Basic).
    pub restitution: f64,
    /// Wall guard ([`crate::collision::wall_guard`]): smallest distance of a fluid
    /// particle in front of a wall surface, as a fraction of l0 in [0, 1] (default 0.25;
    /// the first fluid layer starts at 0.5). `wall_gap = false` switches the guard off.
    #[serde(with = "off_or")]
    pub wall_gap: Option<f64>,
}

impl Default for CollisionParams {
    fn default() -> Self {
        Self {
            distance: 0.5,
            restitution: 0.2,
            wall_gap: Some(0.25),
        }
    }
}

/// All solver parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SolverParams {
    /// Initial particle spacing l0 (m, default 0.01).
    pub spacing: f64,
    /// Number-density / gradient radius re as a multiple of l0 (default 2.1).
    pub re_nd_factor: f64,
    /// Laplacian radius as a multiple of l0 (default 2.1 in 2-D and 3-D; why not 3.1:
    /// docs/decisions.md, "Operators").
    pub re_lap_factor: Option<f64>,
    /// Gravity / body acceleration vector (m/s², default −9.81 along the last axis).
    pub gravity: Option<Vec<f64>>,
    /// Courant number C in Δt = C l0 / max|u| (default 0.2).
    pub courant: f64,
    /// Upper bound on Δt (s); default `gravity_courant`·sqrt(l0/|g|) (1e-3 s without
    /// gravity). Needed because a fluid at rest has no velocity scale.
    pub max_dt: Option<f64>,
    /// C_g in the default Δt cap C_g·sqrt(l0/|g|) (default 0.05; why: docs/decisions.md,
    /// "Time step").
    pub gravity_courant: f64,
    /// Fixed Δt (s), overriding the adaptive step (benchmarks); default none.
    pub fixed_dt: Option<f64>,
    /// Reorder particles by cell every this many steps (default 50; 0 = never).
    pub reorder_interval: u64,
    /// Velocity condition at walls (default `no-slip`).
    pub wall_slip: WallSlip,
    /// Pressure Poisson equation.
    pub ppe: PpeParams,
    /// Implicit viscosity.
    pub viscous: ViscousParams,
    /// Free-surface detection.
    pub free_surface: FreeSurfaceParams,
    /// Particle shifting (default on): a `[solver.shifting]` table sets its parameters,
    /// `shifting = false` switches it off (`None`).
    #[serde(with = "off_or")]
    pub shifting: Option<ShiftingParams>,
    /// Collision model and wall guard (default on): a `[solver.collision]` table sets
    /// its parameters, `collision = false` switches both off (`None`).
    #[serde(with = "off_or")]
    pub collision: Option<CollisionParams>,
}

impl Default for SolverParams {
    fn default() -> Self {
        Self {
            spacing: 0.01,
            re_nd_factor: 2.1,
            re_lap_factor: None,
            gravity: None,
            courant: 0.2,
            max_dt: None,
            gravity_courant: 0.05,
            fixed_dt: None,
            reorder_interval: 50,
            wall_slip: WallSlip::NoSlip,
            ppe: PpeParams::default(),
            viscous: ViscousParams::default(),
            free_surface: FreeSurfaceParams::default(),
            shifting: Some(ShiftingParams::default()),
            collision: Some(CollisionParams::default()),
        }
    }
}

impl SolverParams {
    /// Laplacian radius as a multiple of l0 (`re_lap_factor`, default 2.1 in 2-D and 3-D).
    pub fn re_lap_factor(&self) -> f64 {
        self.re_lap_factor.unwrap_or(2.1)
    }

    /// Gravity vector in `D` dimensions.
    pub fn gravity_vec<const D: usize>(&self) -> [f64; D] {
        let mut g = [0.0; D];
        match &self.gravity {
            Some(v) => {
                let m = D.min(v.len());
                g[..m].copy_from_slice(&v[..m]);
            }
            None => g[D - 1] = -9.81,
        }
        g
    }

    /// Refuse impossible values; names the field and the allowed range.
    pub fn validate(&self, dim: usize) -> Result<(), ParamError> {
        check_range("spacing", self.spacing, 0.0, f64::INFINITY, false)?;
        check_range("re_nd_factor", self.re_nd_factor, 1.0, 5.0, false)?;
        check_range("re_lap_factor", self.re_lap_factor(), 1.0, 5.0, false)?;
        if let Some(g) = &self.gravity {
            if g.len() != dim {
                return Err(ParamError::new(
                    "gravity",
                    format!("{g:?}"),
                    &format!("a vector of {dim} components"),
                ));
            }
            for &c in g {
                check_range("gravity", c, -1e4, 1e4, true)?;
            }
        }
        check_range("courant", self.courant, 0.0, 1.0, false)?;
        check_range("gravity_courant", self.gravity_courant, 0.0, 1.0, false)?;
        if let Some(v) = self.max_dt {
            check_range("max_dt", v, 0.0, f64::INFINITY, false)?;
        }
        if let Some(v) = self.fixed_dt {
            check_range("fixed_dt", v, 0.0, f64::INFINITY, false)?;
        }
        self.ppe.validate()?;
        self.viscous.validate()?;
        check_range("free_surface.beta", self.free_surface.beta, 0.0, 1.0, false)?;
        check_range(
            "free_surface.count_beta",
            self.free_surface.count_beta,
            0.0,
            1.0,
            true,
        )?;
        check_range(
            "free_surface.offset_alpha",
            self.free_surface.offset_alpha,
            0.0,
            2.0,
            true,
        )?;
        if let Some(c) = &self.collision {
            c.validate()?;
        }
        if let Some(s) = &self.shifting {
            s.validate()?;
        }
        Ok(())
    }
}

impl CollisionParams {
    /// Refuse impossible values.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_range("collision.distance", self.distance, 0.0, 1.0, true)?;
        check_range("collision.restitution", self.restitution, 0.0, 1.0, true)?;
        if let Some(g) = self.wall_gap {
            check_range("collision.wall_gap", g, 0.0, 1.0, true)?;
        }
        Ok(())
    }
}

impl ShiftingParams {
    /// Refuse impossible values.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_range("shifting.coefficient", self.coefficient, 0.0, 100.0, true)?;
        check_range("shifting.max_fraction", self.max_fraction, 0.0, 1.0, true)
    }
}

/// Serde form of an optional part of the model: `false` is `None` (off), anything else
/// is the part's own form (a table, a number). Serialises `None` as `false`.
mod off_or {
    use serde::de::{self, value, Deserializer, IntoDeserializer, Visitor};
    use serde::{Deserialize, Serialize, Serializer};
    use std::fmt;
    use std::marker::PhantomData;

    pub fn serialize<S: Serializer, T: Serialize>(v: &Option<T>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(x) => x.serialize(s),
            None => s.serialize_bool(false),
        }
    }

    pub fn deserialize<'de, D, T>(d: D) -> Result<Option<T>, D::Error>
    where
        D: Deserializer<'de>,
        T: Deserialize<'de>,
    {
        d.deserialize_any(OffOr(PhantomData))
    }

    struct OffOr<T>(PhantomData<T>);

    impl<'de, T: Deserialize<'de>> Visitor<'de> for OffOr<T> {
        type Value = Option<T>;

        fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
            f.write_str("`false` (off) or the settings")
        }

        fn visit_bool<E: de::Error>(self, v: bool) -> Result<Self::Value, E> {
            if v {
                Err(E::custom(
                    "`true` is not a setting: omit the key for the default, or give the settings",
                ))
            } else {
                Ok(None)
            }
        }

        fn visit_f64<E: de::Error>(self, v: f64) -> Result<Self::Value, E> {
            T::deserialize(v.into_deserializer()).map(Some)
        }

        fn visit_i64<E: de::Error>(self, v: i64) -> Result<Self::Value, E> {
            T::deserialize(v.into_deserializer()).map(Some)
        }

        fn visit_u64<E: de::Error>(self, v: u64) -> Result<Self::Value, E> {
            T::deserialize(v.into_deserializer()).map(Some)
        }

        fn visit_map<A: de::MapAccess<'de>>(self, map: A) -> Result<Self::Value, A::Error> {
            T::deserialize(value::MapAccessDeserializer::new(map)).map(Some)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_bad_values_name_the_field() {
        SolverParams::default().validate(2).unwrap();
        let p = SolverParams {
            courant: 0.0,
            ..Default::default()
        };
        let e = p.validate(2).unwrap_err();
        assert_eq!(e.field, "courant");
        assert!(e.to_string().contains("in (0, 1)"));
        let p = SolverParams {
            spacing: -1.0,
            ..Default::default()
        };
        assert_eq!(p.validate(3).unwrap_err().field, "spacing");
    }

    #[test]
    fn toml_unknown_field_is_refused() {
        let ok: SolverParams = toml::from_str("courant = 0.3\n[ppe]\nrel_tol = 1e-8\n").unwrap();
        assert_eq!(ok.courant, 0.3);
        assert_eq!(ok.ppe.rel_tol, 1e-8);
        let e = toml::from_str::<SolverParams>("[ppe]\nrel_tolerance = 1e-8\n").unwrap_err();
        assert!(e.to_string().contains("rel_tolerance"), "{e}");
    }

    #[test]
    fn the_divergence_penalty_needs_the_stress_operator() {
        let ok: SolverParams =
            toml::from_str("[viscous]\noperator = \"stress\"\nbulk_penalty = 10\n").unwrap();
        ok.validate(2).unwrap();
        assert_eq!(ok.viscous.bulk_penalty, 10.0);
        let lap: SolverParams = toml::from_str("[viscous]\nbulk_penalty = 10\n").unwrap();
        assert_eq!(lap.validate(2).unwrap_err().field, "viscous.bulk_penalty");
        let neg: SolverParams =
            toml::from_str("[viscous]\noperator = \"stress\"\nbulk_penalty = -1\n").unwrap();
        assert_eq!(neg.validate(2).unwrap_err().field, "viscous.bulk_penalty");
    }

    #[test]
    fn coarse_cell_is_a_size_or_false() {
        let p: SolverParams =
            toml::from_str("[ppe]\ncoarse_cell = false\n[viscous]\ncoarse_cell = 4\n").unwrap();
        assert_eq!(p.ppe.coarse_cell, None);
        assert_eq!(p.viscous.coarse_cell, Some(4.0));
        p.validate(2).unwrap();
        let d: SolverParams = toml::from_str("[ppe]\nrel_tol = 1e-6\n").unwrap();
        assert_eq!(d.ppe.coarse_cell, Some(5.0));
        let zero: SolverParams = toml::from_str("[ppe]\ncoarse_cell = 0\n").unwrap();
        assert_eq!(zero.validate(2).unwrap_err().field, "ppe.coarse_cell");
        assert!(toml::from_str::<SolverParams>("[ppe]\ncoarse_cell = true\n").is_err());
        let json = serde_json::to_string(&p).unwrap();
        let back: SolverParams = serde_json::from_str(&json).unwrap();
        assert_eq!(back, p);
    }

    #[test]
    fn optional_parts_are_switched_off_by_false() {
        let on: SolverParams = toml::from_str("[shifting]\ncoefficient = 1.5\n").unwrap();
        assert_eq!(on.shifting.as_ref().unwrap().coefficient, 1.5);
        assert_eq!(on.shifting.as_ref().unwrap().max_fraction, 0.1);
        assert_eq!(on.collision, Some(CollisionParams::default()));
        let off: SolverParams = toml::from_str("shifting = false\ncollision = false\n").unwrap();
        assert_eq!((off.shifting, off.collision), (None, None));
        let guard: SolverParams = toml::from_str("[collision]\nwall_gap = false\n").unwrap();
        assert_eq!(guard.collision.as_ref().unwrap().wall_gap, None);
        let gap: SolverParams = toml::from_str("[collision]\nwall_gap = 0\n").unwrap();
        assert_eq!(gap.collision.unwrap().wall_gap, Some(0.0));
        assert!(toml::from_str::<SolverParams>("shifting = true\n").is_err());
        let e = toml::from_str::<SolverParams>("[shifting]\nenabled = true\n").unwrap_err();
        assert!(e.to_string().contains("enabled"), "{e}");
        let bad = SolverParams {
            collision: Some(CollisionParams {
                wall_gap: Some(-0.1),
                ..Default::default()
            }),
            ..Default::default()
        };
        assert_eq!(bad.validate(2).unwrap_err().field, "collision.wall_gap");
    }

    #[test]
    fn off_round_trips_through_json() {
        let p = SolverParams {
            shifting: None,
            ..Default::default()
        };
        let j = serde_json::to_string(&p).unwrap();
        assert!(j.contains("\"shifting\":false"), "{j}");
        assert_eq!(serde_json::from_str::<SolverParams>(&j).unwrap(), p);
    }
}
