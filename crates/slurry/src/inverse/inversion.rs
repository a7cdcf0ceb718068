//! [`invert`]: one target through the passes (coarse, then optionally fine), each a τy
//! search at the current η followed by the η search, and the result with its
//! linearised uncertainty.

use super::cache::RunCache;
use super::eta_search::{predict_tau, solve_eta, EtaSolve};
use super::evaluator::Evaluator;
use super::forward::{FlowModel, Forward};
use super::options::{InverseOptions, Target};
use super::outcome::{EtaStatus, InverseError, InverseResult, RunRecord};
use super::tau_search::{solve_tau, TauSolve};

/// Invert one target on `coarse` and, if given, refine on `fine`. Every forward run goes
/// through `cache`.
pub fn invert(
    target: &Target,
    coarse: &dyn FlowModel,
    fine: Option<&dyn FlowModel>,
    cache: &RunCache,
    o: &InverseOptions,
) -> Result<InverseResult, InverseError> {
    o.validate().map_err(|e| InverseError::Input(e.0))?;
    validate_target(target)?;
    let analytic = coarse.analytic_yield_stress_pa(target.spread_m);
    let mut runs = Vec::new();
    let mut state = PassState {
        tau: analytic,
        eta: o.eta_initial_pa_s,
        slope_tau: -0.2,
    };
    let mut last = None;
    let models: Vec<&dyn FlowModel> = std::iter::once(coarse).chain(fine).collect();
    for (pass, model) in models.iter().enumerate() {
        let mut ev = Evaluator {
            model: *model,
            key: model.key(),
            cache,
            pass,
            runs: &mut runs,
        };
        last = Some(run_pass(&mut ev, target, o, &mut state)?);
    }
    let (ts, es) = last.expect("at least one pass");
    Ok(assemble(
        target,
        o,
        analytic,
        &ts,
        es,
        state.slope_tau,
        runs,
    ))
}

/// A target with a spread, and a stop time if any, that are positive and finite.
fn validate_target(target: &Target) -> Result<(), InverseError> {
    if !(target.spread_m > 0.0 && target.spread_m.is_finite()) {
        return Err(InverseError::Input(format!(
            "{} at {} min: spread {} m must be > 0",
            target.case, target.age_min, target.spread_m
        )));
    }
    if let Some(s) = target.stop_time_s {
        if !(s > 0.0 && s.is_finite()) {
            return Err(InverseError::Input(format!(
                "{} at {} min: stop time {s} s must be > 0",
                target.case, target.age_min
            )));
        }
    }
    Ok(())
}

/// What one pass hands to the next: where it ended and the τy slope it measured.
struct PassState {
    /// Yield stress (Pa).
    tau: f64,
    /// Plastic viscosity (Pa·s).
    eta: f64,
    /// d ln s / d ln τ, kept within [−1, −0.1].
    slope_tau: f64,
}

/// One pass on the evaluator's model: τy at the current η, then η along the
/// spread-matching curve (if the target has a stop time).
fn run_pass(
    ev: &mut Evaluator,
    target: &Target,
    o: &InverseOptions,
    state: &mut PassState,
) -> Result<(TauSolve, EtaSolve), InverseError> {
    let ts = solve_tau(
        ev,
        target,
        o,
        state.eta,
        state.tau,
        state.slope_tau,
        "tau-search",
    )?;
    state.tau = ts.tau;
    if let Some(s) = ts.slope.filter(|s| *s < -1e-3) {
        state.slope_tau = s.clamp(-1.0, -0.1);
    }
    let es = match target.stop_time_s {
        None => EtaSolve {
            eta: state.eta,
            tau: state.tau,
            f: ts.f.clone(),
            status: EtaStatus::NoTarget,
            slope: None,
        },
        Some(st) => eta_along_the_curve(ev, target, o, state, &ts, st)?,
    };
    state.eta = es.eta;
    state.tau = es.tau;
    Ok((ts, es))
}

/// The η search, each trial η with τy re-solved on the spread, warm-started from the
/// (η, τy) pairs found so far.
fn eta_along_the_curve(
    ev: &mut Evaluator,
    target: &Target,
    o: &InverseOptions,
    state: &PassState,
    ts: &TauSolve,
    stop_target_s: f64,
) -> Result<EtaSolve, InverseError> {
    let mut hist: Vec<(f64, f64)> = vec![(state.eta, state.tau)];
    let mut slope_c = state.slope_tau;
    let mut at_eta = |e: f64| -> Result<(f64, Forward), InverseError> {
        let pred = predict_tau(&hist, e);
        let r = solve_tau(ev, target, o, e, pred, slope_c, "eta-search")?;
        if let Some(s) = r.slope.filter(|s| *s < -1e-3) {
            slope_c = s.clamp(-1.0, -0.1);
        }
        hist.push((e, r.tau));
        Ok((r.tau, r.f))
    };
    solve_eta(
        o,
        state.eta,
        state.tau,
        ts.f.clone(),
        stop_target_s,
        &mut at_eta,
    )
}

/// The result of the last pass, with the ranges implied by the measurement scatter.
fn assemble(
    target: &Target,
    o: &InverseOptions,
    analytic: f64,
    ts: &TauSolve,
    es: EtaSolve,
    slope_tau: f64,
    runs: Vec<RunRecord>,
) -> InverseResult {
    let f = es.f;
    let spread_residual_rel = (f.spread_m - target.spread_m) / target.spread_m;
    let slope = ts.slope.or(Some(slope_tau)).filter(|s| *s < -1e-6);
    let (tau, eta) = (es.tau, es.eta);
    let yield_stress_range_pa = slope.map(|s| {
        let d = o.spread_scatter_m / target.spread_m;
        // Larger spread → smaller τ.
        let a = tau * (d / s).exp();
        let b = tau * (-d / s).exp();
        (a.min(b), a.max(b))
    });
    let viscosity_range_pa_s = match (&es.status, es.slope) {
        (EtaStatus::Matched, Some(s)) if s.abs() > 1e-9 => {
            let d = o.stop_scatter_s / s;
            let a = eta * (-d).exp();
            let b = eta * d.exp();
            Some((a.min(b), a.max(b)))
        }
        _ => None,
    };
    let simulations = runs.iter().filter(|r| !r.cached).count();
    let cache_hits = runs.len() - simulations;
    InverseResult {
        target: target.clone(),
        analytic_yield_stress_pa: analytic,
        yield_stress_pa: tau,
        plastic_viscosity_pa_s: eta,
        spread_simulated_m: f.spread_m,
        stop_time_simulated_s: f.stop_time_s,
        spread_residual_rel,
        stop_residual_s: match (f.stop_time_s, target.stop_time_s) {
            (Some(a), Some(b)) => Some(a - b),
            _ => None,
        },
        spread_converged: spread_residual_rel.abs() <= o.spread_tol_rel,
        eta_status: es.status,
        yield_stress_range_pa,
        viscosity_range_pa_s,
        dlns_dlntau: slope,
        dt_dlneta_s: es.slope,
        runs,
        simulations,
        cache_hits,
    }
}
