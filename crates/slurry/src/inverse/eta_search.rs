//! Step 3 of the inversion: η on the stoppage time along the curve on which the spread
//! matches (module docs of [`crate::inverse`]): steps of ×4 or ÷4 until the target is
//! bracketed, then regula falsi on ln η; the outcome says when η is not determined.

use super::cache::round_param;
use super::forward::Forward;
use super::options::InverseOptions;
use super::outcome::{EtaStatus, InverseError};

/// Outcome of the η search.
pub(super) struct EtaSolve {
    /// The viscosity kept (Pa·s).
    pub(super) eta: f64,
    /// The yield stress that matches the spread at it (Pa).
    pub(super) tau: f64,
    /// Its measurements.
    pub(super) f: Forward,
    /// How the search ended.
    pub(super) status: EtaStatus,
    /// d stop / d ln η at the best run (s).
    pub(super) slope: Option<f64>,
}

/// A run of the search: (η in Pa·s, its measurements).
type Point = (f64, Forward);

/// Stop time for comparisons: not stopped counts as +∞ (later than any target).
fn stop_of(f: &Forward) -> f64 {
    f.stop_time_s.unwrap_or(f64::INFINITY)
}

/// A run at viscosity η with τy re-solved on the spread: (τy, measurements).
pub(super) type AtEta<'a> = dyn FnMut(f64) -> Result<(f64, Forward), InverseError> + 'a;

/// Solve stop(η) = target along the curve on which the spread matches (`eval` re-solves
/// τy for each η), starting from (eta0, tau0, f0).
pub(super) fn solve_eta(
    o: &InverseOptions,
    eta0: f64,
    tau0: f64,
    f0: Forward,
    target_s: f64,
    eval: &mut AtEta,
) -> Result<EtaSolve, InverseError> {
    let close = |f: &Forward| (stop_of(f) - target_s).abs() <= o.stop_tol_s;
    if close(&f0) {
        return Ok(EtaSolve {
            eta: eta0,
            tau: tau0,
            f: f0,
            status: EtaStatus::Matched,
            slope: None,
        });
    }
    let mut taus: Vec<(f64, f64)> = vec![(eta0, tau0)];
    let mut pts: Vec<Point> = vec![(eta0, f0.clone())];
    let mut expansion = Expansion::new(eta0, stop_of(&f0), target_s);
    for _ in 0..o.max_eta_points {
        let mut sorted = pts.clone();
        sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
        let next = match bracket(&sorted, target_s) {
            Some((a, b)) => regula_falsi(&a, &b, target_s),
            None => match expansion.step(&sorted, o) {
                Some(x) => x,
                None => break,
            },
        };
        let eta = round_param(next);
        if pts.iter().any(|p| p.0 == eta) {
            break;
        }
        let (tau_e, f) = eval(eta)?;
        taus.push((eta, tau_e));
        let done = close(&f);
        pts.push((eta, f));
        if done {
            break;
        }
    }
    let best = closest_stop(&pts, target_s);
    let slope = eta_slope(&pts, best.0);
    let status = classify(&pts, &best.1, o, target_s);
    // Insensitive: the stop time does not determine η; keep the start value.
    let (eta, f) = if matches!(status, EtaStatus::Insensitive { .. }) {
        (eta0, f0)
    } else {
        best
    };
    let tau = taus
        .iter()
        .rev()
        .find(|(e, _)| *e == eta)
        .map_or(tau0, |x| x.1);
    Ok(EtaSolve {
        eta,
        tau,
        f,
        status,
        slope,
    })
}

/// The first pair of neighbouring runs (sorted by η) whose stop times lie on either side
/// of the target.
fn bracket(sorted: &[Point], target_s: f64) -> Option<(Point, Point)> {
    sorted.windows(2).find_map(|w| {
        let (ya, yb) = (stop_of(&w[0].1) - target_s, stop_of(&w[1].1) - target_s);
        (ya.signum() != yb.signum()).then(|| (w[0].clone(), w[1].clone()))
    })
}

/// The regula-falsi η (Pa·s) on ln η inside the bracket, kept a tenth of the bracket
/// away from its ends (against stagnation); its middle where a stop time is infinite.
fn regula_falsi(a: &Point, b: &Point, target_s: f64) -> f64 {
    let (xa, xb) = (a.0.ln(), b.0.ln());
    let (ya, yb) = (stop_of(&a.1) - target_s, stop_of(&b.1) - target_s);
    let x = if ya.is_finite() && yb.is_finite() {
        xa - ya * (xb - xa) / (yb - ya)
    } else {
        0.5 * (xa + xb)
    };
    let x = if x.is_finite() { x } else { 0.5 * (xa + xb) };
    x.clamp(xa + 0.1 * (xb - xa), xb - 0.1 * (xb - xa)).exp()
}

/// The search before a bracket: ×4 (or ÷4) from the extreme run in one direction,
/// assuming first that the stop time grows with η; it turns once, where a direction
/// gives no progress or ends at a bound.
struct Expansion {
    /// +1: larger η, −1: smaller.
    dir: f64,
    /// The direction has been turned (it turns once).
    flipped: bool,
    /// The starting viscosity (Pa·s).
    eta0: f64,
    /// Its stop time (s; +∞ if it did not stop).
    t0: f64,
    /// The target stop time (s).
    target_s: f64,
}

impl Expansion {
    fn new(eta0: f64, t0: f64, target_s: f64) -> Self {
        Self {
            dir: if t0 < target_s { 1.0 } else { -1.0 },
            flipped: false,
            eta0,
            t0,
            target_s,
        }
    }

    /// The next η (Pa·s), or None where both directions are spent.
    fn step(&mut self, sorted: &[Point], o: &InverseOptions) -> Option<f64> {
        let tried = extreme(sorted, self.dir).0 != self.eta0;
        if tried && !self.progress(sorted, o, self.dir) {
            // η had no useful effect this way: try the other once.
            return self.turn(sorted, o);
        }
        match self.times_four(sorted, o, self.dir) {
            Some(x) => Some(x),
            // At the bound: the other way only if this one did not help.
            None if !self.flipped && !self.progress(sorted, o, self.dir) => self.turn(sorted, o),
            None => None,
        }
    }

    /// Turn once and step the other way; None if already turned.
    fn turn(&mut self, sorted: &[Point], o: &InverseOptions) -> Option<f64> {
        if self.flipped {
            return None;
        }
        self.flipped = true;
        self.dir = -self.dir;
        self.times_four(sorted, o, self.dir)
    }

    /// Progress in direction `d`: its extreme run is closer to the target than the
    /// start by more than half the tolerance.
    fn progress(&self, sorted: &[Point], o: &InverseOptions, d: f64) -> bool {
        let e = extreme(sorted, d);
        e.0 != self.eta0
            && (stop_of(&e.1) - self.target_s).abs()
                < (self.t0 - self.target_s).abs() - 0.5 * o.stop_tol_s
    }

    /// The extreme η in direction `d`, ×4 or ÷4, within the bounds; None at a bound.
    fn times_four(&self, sorted: &[Point], o: &InverseOptions, d: f64) -> Option<f64> {
        let (lo_b, hi_b) = o.eta_bounds_pa_s;
        let from = extreme(sorted, d).0;
        let x = round_param((from * 4f64.powf(d)).clamp(lo_b, hi_b));
        (x != from).then_some(x)
    }
}

/// The run with the largest (`d` > 0) or smallest η.
fn extreme(sorted: &[Point], d: f64) -> &Point {
    if d > 0.0 {
        sorted.last().expect("point")
    } else {
        &sorted[0]
    }
}

/// The run whose stop time is closest to the target.
fn closest_stop(pts: &[Point], target_s: f64) -> Point {
    pts.iter()
        .min_by(|a, b| {
            (stop_of(&a.1) - target_s)
                .abs()
                .total_cmp(&(stop_of(&b.1) - target_s).abs())
        })
        .cloned()
        .expect("point")
}

/// How the search ended, from the best run and the range of stop times seen.
fn classify(pts: &[Point], best: &Forward, o: &InverseOptions, target_s: f64) -> EtaStatus {
    let ts = pts.iter().map(|p| stop_of(&p.1));
    let tmin = ts.clone().fold(f64::INFINITY, f64::min);
    let tmax = ts.fold(f64::NEG_INFINITY, f64::max);
    if (stop_of(best) - target_s).abs() <= o.stop_tol_s {
        EtaStatus::Matched
    } else if tmax - tmin < 0.5 * o.stop_tol_s {
        EtaStatus::Insensitive {
            stop_min_s: tmin,
            stop_max_s: tmax,
        }
    } else if target_s < tmin || target_s > tmax {
        EtaStatus::OutOfRange {
            stop_min_s: tmin,
            stop_max_s: tmax,
        }
    } else {
        EtaStatus::NotConverged
    }
}

/// τy expected at viscosity `eta` from earlier (η, τy*) pairs: linear in ln–ln through the
/// two nearest, the nearest alone with one pair; at most a factor 4 from the nearest.
pub(super) fn predict_tau(hist: &[(f64, f64)], eta: f64) -> f64 {
    let mut h: Vec<(f64, f64)> = hist.to_vec();
    h.sort_by(|a, b| {
        (a.0.ln() - eta.ln())
            .abs()
            .total_cmp(&(b.0.ln() - eta.ln()).abs())
    });
    let (e0, t0) = h[0];
    match h.get(1) {
        Some(&(e1, t1)) if (e1.ln() - e0.ln()).abs() > 1e-9 => {
            let k = (t1.ln() - t0.ln()) / (e1.ln() - e0.ln());
            let x = t0.ln() + k * (eta.ln() - e0.ln());
            x.clamp(t0.ln() - 4f64.ln(), t0.ln() + 4f64.ln()).exp()
        }
        _ => t0,
    }
}

/// d stop / d ln η between `at` and its nearest neighbour (finite stop times only).
fn eta_slope(pts: &[Point], at: f64) -> Option<f64> {
    let c = pts.iter().find(|p| p.0 == at)?;
    let tc = c.1.stop_time_s?;
    let o = pts
        .iter()
        .filter(|p| p.0 != at && p.1.stop_time_s.is_some())
        .min_by(|a, b| {
            (a.0.ln() - at.ln())
                .abs()
                .total_cmp(&(b.0.ln() - at.ln()).abs())
        })?;
    let s = (tc - o.1.stop_time_s?) / (at.ln() - o.0.ln());
    s.is_finite().then_some(s)
}
