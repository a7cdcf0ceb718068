//! Step 2 of the inversion: τy on the spread at fixed η (module docs of
//! [`crate::inverse`]): Newton steps on ln s against ln τy until two runs bracket the
//! target, then regula falsi (Illinois) inside the bracket.

use super::cache::round_param;
use super::evaluator::Evaluator;
use super::forward::Forward;
use super::options::{InverseOptions, Target};
use super::outcome::InverseError;

/// Outcome of the τy search.
pub(super) struct TauSolve {
    /// The yield stress of the best run (Pa).
    pub(super) tau: f64,
    /// Its measurements.
    pub(super) f: Forward,
    /// d ln s / d ln τ at the last run (None with one run).
    pub(super) slope: Option<f64>,
}

/// A run of the search: (τy in Pa, its measurements).
type Point = (f64, Forward);

/// What the search does next.
enum Next {
    /// Run at this τy (Pa).
    Run(f64),
    /// Stop and keep the best run so far.
    KeepBest,
}

/// Solve spread(τy) = target at fixed η. `slope0` is the assumed d ln s / d ln τ.
pub(super) fn solve_tau(
    ev: &mut Evaluator,
    t: &Target,
    o: &InverseOptions,
    eta: f64,
    tau0: f64,
    slope0: f64,
    label: &str,
) -> Result<TauSolve, InverseError> {
    let slack = o
        .monotone_slack_rel
        .max(1.5 * ev.model.particle_size_m() / t.spread_m);
    let (lo_b, hi_b) = o.tau_bounds_pa;
    let tau = round_param(tau0.clamp(lo_b, hi_b));
    let mut pts: Vec<Point> = vec![(tau, ev.eval(tau, eta, label)?)];
    let mut illinois = Illinois::default();
    for _ in 0..o.max_runs_per_search {
        check_monotone(&pts, t, eta, slack)?;
        let (tau_c, f_c) = pts.last().cloned().expect("one point");
        let slope = local_slope(&pts);
        if ((f_c.spread_m - t.spread_m) / t.spread_m).abs() <= o.spread_tol_rel {
            return Ok(TauSolve {
                tau: tau_c,
                f: f_c,
                slope,
            });
        }
        let next = match bracket(&pts, t.spread_m) {
            Some((a, b)) if (b.0 / a.0).ln() < o.tau_resolution_rel => {
                // The bracket is narrower than the resolution: the spread jumps across
                // the target (particle-scale steps).
                Next::KeepBest
            }
            Some((a, b)) => Next::Run(illinois.step(a, b, &f_c, t.spread_m)),
            None => Next::Run(newton_step(t, o, (tau_c, &f_c), slope, slope0)?),
        };
        let Next::Run(next) = next else { break };
        let tau = round_param(next);
        if pts.iter().any(|p| p.0 == tau) {
            // The 4-digit grid cannot resolve further: accept the best point.
            break;
        }
        pts.push((tau, ev.eval(tau, eta, label)?));
    }
    let (tau, f) = closest_spread(&pts, t.spread_m);
    Ok(TauSolve {
        tau,
        f,
        slope: local_slope(&pts),
    })
}

/// A pair of runs in which a larger τy gives a larger spread (beyond `slack`, relative)
/// stops the inversion: the model is not monotone there.
fn check_monotone(pts: &[Point], t: &Target, eta: f64, slack: f64) -> Result<(), InverseError> {
    let mut sorted: Vec<&Point> = pts.iter().collect();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    for w in sorted.windows(2) {
        let (a, b) = (w[0], w[1]);
        if b.0 > a.0 && b.1.spread_m > a.1.spread_m * (1.0 + slack) {
            return Err(InverseError::NotMonotone {
                case: t.case.clone(),
                age_min: t.age_min,
                tau_lo_pa: a.0,
                spread_lo_mm: a.1.spread_m * 1e3,
                tau_hi_pa: b.0,
                spread_hi_mm: b.1.spread_m * 1e3,
                eta_pa_s: eta,
                target_mm: t.spread_m * 1e3,
            });
        }
    }
    Ok(())
}

/// The bracket of the target spread: the largest τy with a spread above it and the
/// smallest with a spread below, if both exist in that order.
fn bracket(pts: &[Point], target_m: f64) -> Option<(&Point, &Point)> {
    let above = pts
        .iter()
        .filter(|p| p.1.spread_m > target_m)
        .max_by(|a, b| a.0.total_cmp(&b.0))?;
    let below = pts
        .iter()
        .filter(|p| p.1.spread_m < target_m)
        .min_by(|a, b| a.0.total_cmp(&b.0))?;
    (above.0 < below.0).then_some((above, below))
}

/// Regula falsi on ln s − ln target against ln τ, Illinois variant: the weight of the
/// end that stayed twice in a row is halved.
#[derive(Default)]
struct Illinois {
    /// Side of the target the last run fell on: +1 above, −1 below, 0 none yet.
    last_side: i32,
    /// How many runs in a row fell on that side, less one.
    same_side: usize,
}

impl Illinois {
    /// The next τy (Pa) inside the bracket `a` (spread above) – `b` (below), after the
    /// last run `f_c`; bisection where the secant leaves the bracket.
    fn step(&mut self, a: &Point, b: &Point, f_c: &Forward, target_m: f64) -> f64 {
        let ls_t = target_m.ln();
        let (x0, y0) = (a.0.ln(), a.1.spread_m.ln() - ls_t);
        let (x1, y1) = (b.0.ln(), b.1.spread_m.ln() - ls_t);
        let side = if f_c.spread_m > target_m { 1 } else { -1 };
        if side == self.last_side {
            self.same_side += 1;
        } else {
            self.same_side = 0;
        }
        self.last_side = side;
        let (mut w0, mut w1) = (y0, y1);
        if self.same_side >= 1 {
            if side > 0 {
                w1 *= 0.5;
            } else {
                w0 *= 0.5;
            }
        }
        let mut x = x0 - w0 * (x1 - x0) / (w1 - w0);
        if !(x > x0 && x < x1 && x.is_finite()) {
            x = 0.5 * (x0 + x1);
        }
        x.exp()
    }
}

/// No bracket yet: a Newton step on ln s against ln τ from the last run `(tau_c, f_c)`
/// with the secant slope (if it has the right sign) or the assumed `slope0`, at most a
/// factor 8, within the τy bounds. A step that cannot move (at a bound) is
/// [`InverseError::NoBracket`].
fn newton_step(
    t: &Target,
    o: &InverseOptions,
    (tau_c, f_c): (f64, &Forward),
    slope: Option<f64>,
    slope0: f64,
) -> Result<f64, InverseError> {
    let (lo_b, hi_b) = o.tau_bounds_pa;
    // The slope is kept within [-1, -0.1]: noise or a viscosity-limited spread can make
    // the secant almost flat, and a flat secant would throw the next τy far away.
    let s = slope
        .filter(|s| *s < -1e-3)
        .unwrap_or(slope0)
        .clamp(-1.0, -0.1);
    let dx = ((t.spread_m.ln() - f_c.spread_m.ln()) / s).clamp(-8f64.ln(), 8f64.ln());
    let x = (tau_c.ln() + dx).exp().clamp(lo_b, hi_b);
    if (round_param(x) - tau_c).abs() <= 1e-12 * tau_c {
        return Err(InverseError::NoBracket {
            case: t.case.clone(),
            age_min: t.age_min,
            tau_pa: tau_c,
            spread_mm: f_c.spread_m * 1e3,
            target_mm: t.spread_m * 1e3,
        });
    }
    Ok(x)
}

/// The run whose spread is closest to the target.
fn closest_spread(pts: &[Point], target_m: f64) -> Point {
    pts.iter()
        .min_by(|a, b| {
            (a.1.spread_m - target_m)
                .abs()
                .total_cmp(&(b.1.spread_m - target_m).abs())
        })
        .cloned()
        .expect("one point")
}

/// d ln s / d ln τ from the two points closest to the last one (None with one point).
fn local_slope(pts: &[Point]) -> Option<f64> {
    let (tc, _) = pts.last()?;
    let mut others: Vec<&Point> = pts.iter().filter(|p| p.0 != *tc).collect();
    others.sort_by(|a, b| {
        (a.0.ln() - tc.ln())
            .abs()
            .total_cmp(&(b.0.ln() - tc.ln()).abs())
    });
    let o = others.first()?;
    let c = pts.last()?;
    let s = (c.1.spread_m.ln() - o.1.spread_m.ln()) / (c.0.ln() - o.0.ln());
    s.is_finite().then_some(s)
}
