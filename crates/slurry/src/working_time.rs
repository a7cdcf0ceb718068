//! Working time: the age at which the flow spread falls below a threshold.
//!
//! The paper's rule (Section 5) is "spread above 180 mm"; with it Case-2 stays
//! workable for about 50 min. [`working_time`] takes any spread-vs-age curve
//! (a closure `age_min -> spread_mm`: the fitted Eq. 8
//! [`crate::ageing::FlowDecay`], or a [`SpreadCurve`] interpolating measured or
//! simulated spreads), scans it from the start age in steps to bracket the
//! first crossing, and bisects the bracket.
//!
//! Units are the laboratory's, labelled in every name: ages in minutes, spreads
//! in mm (the inputs and outputs of this module are user-facing figures).

use thiserror::Error;

/// The paper's workability threshold on the flow spread, mm.
pub const DEFAULT_THRESHOLD_MM: f64 = 180.0;

/// Default search horizon of the working time (min): 24 h, the bleeding test.
pub const DEFAULT_HORIZON_MIN: f64 = 24.0 * 60.0;

/// Options of [`working_time`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorkingTimeOptions {
    /// The spread (mm) below which the slurry is no longer workable.
    pub threshold_mm: f64,
    /// First age searched (min).
    pub start_min: f64,
    /// Last age searched (min); beyond it the answer is "not within the horizon".
    pub horizon_min: f64,
    /// Scan step (min) used to bracket the first crossing; crossings that
    /// come back above the threshold within one step can be missed.
    pub scan_step_min: f64,
    /// Bisection stops when the bracket is narrower than this (min).
    pub tolerance_min: f64,
}

impl Default for WorkingTimeOptions {
    /// 180 mm, searched from 0 to 1440 min (24 h) in 0.5-min steps to 1e-9 min.
    fn default() -> Self {
        Self {
            threshold_mm: DEFAULT_THRESHOLD_MM,
            start_min: 0.0,
            horizon_min: DEFAULT_HORIZON_MIN,
            scan_step_min: 0.5,
            tolerance_min: 1e-9,
        }
    }
}

/// A working time found by [`working_time`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WorkingTime {
    /// Age (min) at which the spread reaches the threshold (first crossing).
    pub age_min: f64,
    /// The threshold used (mm).
    pub threshold_mm: f64,
    /// The final bracket (min): spread ≥ threshold at the first, < at the second.
    pub bracket_min: (f64, f64),
}

/// Why there is no working time.
#[derive(Clone, Copy, Debug, Error, PartialEq)]
pub enum NoWorkingTime {
    /// The spread is already below the threshold at the start age.
    #[error("the spread is {spread_mm} mm at {age_min} min, already below the {threshold_mm} mm threshold")]
    StartsBelow {
        /// Start age (min).
        age_min: f64,
        /// Spread there (mm).
        spread_mm: f64,
        /// Threshold (mm).
        threshold_mm: f64,
    },
    /// The spread stays at or above the threshold up to the horizon.
    #[error("the spread stays at or above {threshold_mm} mm up to the {horizon_min} min horizon ({spread_at_horizon_mm} mm there)")]
    NeverBelow {
        /// Search horizon (min).
        horizon_min: f64,
        /// Spread at the horizon (mm).
        spread_at_horizon_mm: f64,
        /// Threshold (mm).
        threshold_mm: f64,
    },
    /// The curve returned NaN or ±∞.
    #[error("the spread curve is not finite at {age_min} min")]
    NonFinite {
        /// Age (min) of the bad value.
        age_min: f64,
    },
    /// Impossible options.
    #[error("bad options: {0}")]
    BadOptions(&'static str),
}

/// First age (min) in `[start_min, horizon_min]` at which `spread_mm(age_min)`
/// falls below `opts.threshold_mm`, or the reason there is none.
pub fn working_time<F>(
    spread_mm: F,
    opts: &WorkingTimeOptions,
) -> Result<WorkingTime, NoWorkingTime>
where
    F: Fn(f64) -> f64,
{
    let o = opts;
    if !(o.threshold_mm.is_finite() && o.start_min.is_finite() && o.horizon_min.is_finite()) {
        return Err(NoWorkingTime::BadOptions(
            "threshold, start and horizon must be finite",
        ));
    }
    if o.horizon_min < o.start_min {
        return Err(NoWorkingTime::BadOptions("horizon before the start age"));
    }
    if !(o.scan_step_min > 0.0 && o.tolerance_min > 0.0) {
        return Err(NoWorkingTime::BadOptions(
            "scan step and tolerance must be > 0",
        ));
    }
    let eval = |t: f64| {
        let v = spread_mm(t);
        if v.is_finite() {
            Ok(v)
        } else {
            Err(NoWorkingTime::NonFinite { age_min: t })
        }
    };
    let below = |v: f64| v < o.threshold_mm;
    let s0 = eval(o.start_min)?;
    if below(s0) {
        return Err(NoWorkingTime::StartsBelow {
            age_min: o.start_min,
            spread_mm: s0,
            threshold_mm: o.threshold_mm,
        });
    }
    let mut lo = o.start_min;
    let mut k = 1u64;
    let hi = loop {
        let t = (o.start_min + k as f64 * o.scan_step_min).min(o.horizon_min);
        let v = eval(t)?;
        if below(v) {
            break t;
        }
        if t >= o.horizon_min {
            return Err(NoWorkingTime::NeverBelow {
                horizon_min: o.horizon_min,
                spread_at_horizon_mm: v,
                threshold_mm: o.threshold_mm,
            });
        }
        lo = t;
        k += 1;
    };
    let mut hi = hi;
    while hi - lo > o.tolerance_min {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break; // bracket at rounding level
        }
        if below(eval(mid)?) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(WorkingTime {
        age_min: 0.5 * (lo + hi),
        threshold_mm: o.threshold_mm,
        bracket_min: (lo, hi),
    })
}

/// A bad [`SpreadCurve`].
#[derive(Clone, Debug, Error, PartialEq)]
#[error("spread curve: {0}")]
pub struct SpreadCurveError(pub String);

/// Piecewise-linear spread (mm) against age (min), e.g. measured or simulated
/// spreads; held at the end values outside the ages (use
/// [`SpreadCurve::working_time`] to search only within them).
#[derive(Clone, Debug, PartialEq)]
pub struct SpreadCurve {
    ages_min: Vec<f64>,
    spreads_mm: Vec<f64>,
}

impl SpreadCurve {
    /// Build from ages (min, strictly increasing) and spreads (mm).
    pub fn new(ages_min: Vec<f64>, spreads_mm: Vec<f64>) -> Result<Self, SpreadCurveError> {
        if ages_min.is_empty() || ages_min.len() != spreads_mm.len() {
            return Err(SpreadCurveError(format!(
                "{} ages and {} spreads (need the same number, >= 1)",
                ages_min.len(),
                spreads_mm.len()
            )));
        }
        if ages_min.iter().chain(&spreads_mm).any(|v| !v.is_finite()) {
            return Err(SpreadCurveError("values must be finite".into()));
        }
        if ages_min
            .windows(2)
            .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
        {
            return Err(SpreadCurveError("ages must increase strictly".into()));
        }
        Ok(Self {
            ages_min,
            spreads_mm,
        })
    }

    /// (first, last) age (min).
    pub fn range_min(&self) -> (f64, f64) {
        (self.ages_min[0], self.ages_min[self.ages_min.len() - 1])
    }

    /// Interpolated spread (mm) at `age_min` (min).
    pub fn spread_mm(&self, age_min: f64) -> f64 {
        let (a, s) = (&self.ages_min, &self.spreads_mm);
        let last = a.len() - 1;
        if age_min <= a[0] {
            return s[0];
        }
        if age_min >= a[last] {
            return s[last];
        }
        let k = a.partition_point(|&x| x <= age_min) - 1;
        let w = (age_min - a[k]) / (a[k + 1] - a[k]);
        s[k] + w * (s[k + 1] - s[k])
    }

    /// Working time searched only within the data (no extrapolation):
    /// from the first to the last age, scanning node to node.
    pub fn working_time(&self, threshold_mm: f64) -> Result<WorkingTime, NoWorkingTime> {
        let (a, b) = self.range_min();
        let min_gap = self
            .ages_min
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
        let opts = WorkingTimeOptions {
            threshold_mm,
            start_min: a,
            horizon_min: b,
            scan_step_min: if min_gap.is_finite() { min_gap } else { 1.0 },
            ..Default::default()
        };
        working_time(|t| self.spread_mm(t), &opts)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_curve_crosses_where_expected() {
        // 240 mm falling 1.2 mm/min: 180 mm at 50 min.
        let w = working_time(|t| 240.0 - 1.2 * t, &WorkingTimeOptions::default()).unwrap();
        assert!((w.age_min - 50.0).abs() < 1e-8, "{w:?}");
        assert!(w.bracket_min.0 <= 50.0 + 1e-9 && w.bracket_min.1 >= 50.0 - 1e-9);
    }

    #[test]
    fn exponential_decay_matches_closed_form() {
        // F = 80 + 160 exp(-a t^1.8): F = 180 at t = (ln(160/100)/a)^(1/1.8).
        let a = 4e-4;
        let f = |t: f64| 80.0 + 160.0 * (-a * t.powf(1.8)).exp();
        let exact = ((160.0f64 / 100.0).ln() / a).powf(1.0 / 1.8);
        let w = working_time(f, &WorkingTimeOptions::default()).unwrap();
        assert!((w.age_min - exact).abs() < 1e-6, "{w:?} vs {exact}");
        let w200 = working_time(
            f,
            &WorkingTimeOptions {
                threshold_mm: 200.0,
                ..Default::default()
            },
        )
        .unwrap();
        assert!(w200.age_min < w.age_min);
    }

    #[test]
    fn reasons_when_there_is_none() {
        let o = WorkingTimeOptions {
            horizon_min: 60.0,
            ..Default::default()
        };
        assert!(matches!(
            working_time(|_| 200.0, &o),
            Err(NoWorkingTime::NeverBelow { horizon_min, .. }) if horizon_min == 60.0
        ));
        assert!(matches!(
            working_time(|_| 150.0, &o),
            Err(NoWorkingTime::StartsBelow { .. })
        ));
        assert!(matches!(
            working_time(|t| if t > 10.0 { f64::NAN } else { 200.0 }, &o),
            Err(NoWorkingTime::NonFinite { .. })
        ));
        let bad = WorkingTimeOptions {
            horizon_min: -1.0,
            ..o
        };
        assert!(matches!(
            working_time(|_| 200.0, &bad),
            Err(NoWorkingTime::BadOptions(_))
        ));
        let msg = working_time(|_| 200.0, &o).unwrap_err().to_string();
        assert!(msg.contains("60 min"), "{msg}");
    }

    #[test]
    fn spread_curve_interpolates_and_stays_within_data() {
        // The paper's Case-2 points.
        let c = SpreadCurve::new(vec![0.0, 50.0, 60.0], vec![240.0, 180.0, 160.0]).unwrap();
        assert_eq!(c.spread_mm(25.0), 210.0);
        assert_eq!(c.spread_mm(100.0), 160.0);
        let w = c.working_time(180.0).unwrap();
        assert!((w.age_min - 50.0).abs() < 1e-7, "{w:?}");
        let w2 = c.working_time(170.0).unwrap();
        assert!((w2.age_min - 55.0).abs() < 1e-7, "{w2:?}");
        // Case-1 (245 → 215 mm) stays workable over its data.
        let c1 = SpreadCurve::new(vec![0.0, 60.0], vec![245.0, 215.0]).unwrap();
        assert!(matches!(
            c1.working_time(180.0),
            Err(NoWorkingTime::NeverBelow { horizon_min, .. }) if horizon_min == 60.0
        ));
        assert!(SpreadCurve::new(vec![0.0, 0.0], vec![1.0, 1.0]).is_err());
        assert!(SpreadCurve::new(vec![0.0], vec![]).is_err());
    }
}
