//! Inverse analysis of the cylinder flow test (paper §3.3, Figure 7, Table 8): find the
//! yield stress τy and plastic viscosity η that reproduce a measured spread and
//! stoppage time.
//!
//! The forward model is anything that implements [`FlowModel`]: the 3-D MPS flow test
//! ([`MpsFlowModel`]) or, in tests, an analytic stand-in. Every forward run goes through
//! a [`RunCache`] keyed by the model's full description and the two parameters, so a
//! repeated inversion (or one that revisits a point) costs nothing.
//!
//! ## Algorithm ([`invert`])
//!
//! 1. **Start** from the Roussel–Coussot (2005) thin-layer stop solution inverted for
//!    the measured spread, τy = 225 ρ g Ω² / (128 π² R⁵) (R = spread / 2), at the
//!    initial viscosity [`InverseOptions::eta_initial_pa_s`].
//! 2. **τy on the spread** at fixed η: the spread decreases monotonically with τy. Steps
//!    are taken on ln s against ln τy (the thin-layer law is a straight line there with
//!    slope −1/5, used until two points give a secant); as soon as two runs bracket the
//!    target, the step is the secant of the bracket (regula falsi, Illinois variant),
//!    bisection if the secant leaves it; the search also stops when the bracket is
//!    narrower than [`InverseOptions::tau_resolution_rel`] (the spread of a coarse model
//!    moves in particle-sized steps). A pair of runs in which a larger τy gives a
//!    larger spread (beyond [`InverseOptions::monotone_slack_rel`]) stops the inversion with
//!    [`InverseError::NotMonotone`]; a target that stays outside the spreads at the
//!    τy bounds gives [`InverseError::NoBracket`].
//! 3. **η on the stoppage time along the spread-matching curve**: for every trial η,
//!    τy is re-solved as in 2 (warm-started by ln–ln extrapolation of the earlier
//!    (η, τy) pairs), because the spread depends on η as well (at 6–7 mm particles
//!    η = 0.3 → 1.2 Pa·s shrinks the spread by 10 %). The steps: ×4 (or ÷4) in the
//!    direction that moves the stop time toward the target, expanding until the target
//!    is bracketed, then regula falsi on ln η. If η changes the stop time by less than half
//!    the tolerance in both directions, the outcome is [`EtaStatus::Insensitive`] with the
//!    observed range, and η stays at its initial value: the stop time does *not*
//!    determine η then, and nothing pretends it does. A target outside the reachable
//!    range gives [`EtaStatus::OutOfRange`] (closest end reported).
//! 4. An optional **fine pass** repeats 2–3 on a second model (finer particles) starting
//!    from the coarse result and its local slope.
//!
//! The **uncertainty** implied by the measurement scatter is the linearised response
//! from the final local slopes: τy at spread ± [`InverseOptions::spread_scatter_m`] and
//! η at stop time ± [`InverseOptions::stop_scatter_s`] (the paper's 0.3–0.4 s range is
//! 0.35 ± 0.05 s). It needs no extra forward runs; it is `None` where the slope is
//! unknown or zero (η insensitive).

mod cache;
mod eta_search;
mod evaluator;
mod forward;
mod inversion;
mod options;
mod outcome;
mod tau_search;
#[cfg(test)]
mod tests;

pub use cache::{fnv1a64, round_param, CacheError, RunCache};
pub use forward::{
    roussel_coussot_yield_stress_pa, FlowModel, Forward, ForwardError, MpsFlowModel,
};
pub use inversion::invert;
pub use options::{InverseOptions, OptionsError, Target};
pub use outcome::{EtaStatus, InverseError, InverseResult, RunRecord};

#[cfg(test)]
mod source_hash;

/// Hash of the solver sources (every `.rs` file of `mps-core/src` and `slurry/src`, made
/// by the build script): part of every MPS cache key, so runs of other code are never
/// reused.
pub const SOLVER_SOURCE_HASH: &str = env!("SLURRY_SOLVER_HASH");
