//! Where rheological parameters come from as the slurry ages.
//!
//! An [`AgeingSource`] maps material age (s since mixing) to [`RheologyParams`].
//! Here: [`ConstantSource`] and [`PiecewiseLinearSource`] (the paper's "sequential
//! updating" between measured ages). Fitted laws (Eq. 9 stretched exponential,
//! linear structural build-up) implement the same trait in the ageing module.

use super::law::{RheologyError, RheologyParams};
use thiserror::Error;

/// A bad ageing source.
#[derive(Debug, Error, PartialEq)]
pub enum SourceError {
    /// Ages and parameter sets differ in number, or there are none.
    #[error("{ages} ages but {params} parameter sets (need the same number, at least 1)")]
    Length {
        /// Number of ages.
        ages: usize,
        /// Number of parameter sets.
        params: usize,
    },
    /// Ages not strictly increasing.
    #[error("ages must increase strictly: age {index} is {age_s} s after {prev_s} s")]
    Order {
        /// Index of the offending age.
        index: usize,
        /// Its value (s).
        age_s: f64,
        /// The previous age (s).
        prev_s: f64,
    },
    /// A parameter set out of range.
    #[error("parameter set {index}: {error}")]
    Params {
        /// Index of the set.
        index: usize,
        /// What is wrong.
        error: RheologyError,
    },
}

/// Rheological parameters as a function of material age.
pub trait AgeingSource: Send + Sync {
    /// Parameters at material age `age_s` (s since mixing).
    fn params_at(&self, age_s: f64) -> RheologyParams;

    /// The age range (s) the source was built from; outside it the source
    /// extrapolates (callers report when they do).
    fn data_range_s(&self) -> Option<(f64, f64)> {
        None
    }

    /// Short description for reports.
    fn describe(&self) -> String;
}

/// The same parameters at every age.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantSource(pub RheologyParams);

impl AgeingSource for ConstantSource {
    fn params_at(&self, _: f64) -> RheologyParams {
        self.0
    }
    fn describe(&self) -> String {
        format!(
            "constant tau_y = {} Pa, eta = {} Pa s",
            self.0.yield_stress_pa, self.0.plastic_viscosity_pa_s
        )
    }
}

/// Piecewise-linear interpolation between parameter sets at given ages, held
/// constant outside the range (no extrapolation of the trend).
#[derive(Clone, Debug, PartialEq)]
pub struct PiecewiseLinearSource {
    ages_s: Vec<f64>,
    params: Vec<RheologyParams>,
}

impl PiecewiseLinearSource {
    /// Build from ages (s, strictly increasing) and one parameter set per age.
    pub fn new(ages_s: Vec<f64>, params: Vec<RheologyParams>) -> Result<Self, SourceError> {
        if ages_s.is_empty() || ages_s.len() != params.len() {
            return Err(SourceError::Length {
                ages: ages_s.len(),
                params: params.len(),
            });
        }
        for i in 1..ages_s.len() {
            // NaN-safe: anything but a strict increase is an error.
            if ages_s[i].partial_cmp(&ages_s[i - 1]) != Some(std::cmp::Ordering::Greater) {
                return Err(SourceError::Order {
                    index: i,
                    age_s: ages_s[i],
                    prev_s: ages_s[i - 1],
                });
            }
        }
        for (i, p) in params.iter().enumerate() {
            p.validate()
                .map_err(|error| SourceError::Params { index: i, error })?;
        }
        Ok(Self { ages_s, params })
    }

    /// The ages (s).
    pub fn ages_s(&self) -> &[f64] {
        &self.ages_s
    }

    /// The parameter sets.
    pub fn params(&self) -> &[RheologyParams] {
        &self.params
    }
}

impl AgeingSource for PiecewiseLinearSource {
    fn params_at(&self, age_s: f64) -> RheologyParams {
        let a = &self.ages_s;
        if age_s <= a[0] {
            return self.params[0];
        }
        let last = a.len() - 1;
        if age_s >= a[last] {
            return self.params[last];
        }
        let k = a.partition_point(|&x| x <= age_s) - 1;
        let w = (age_s - a[k]) / (a[k + 1] - a[k]);
        self.params[k].lerp(&self.params[k + 1], w)
    }
    fn data_range_s(&self) -> Option<(f64, f64)> {
        Some((self.ages_s[0], self.ages_s[self.ages_s.len() - 1]))
    }
    fn describe(&self) -> String {
        format!(
            "piecewise-linear table of {} ages ({:.0}-{:.0} min)",
            self.ages_s.len(),
            self.ages_s[0] / 60.0,
            self.ages_s[self.ages_s.len() - 1] / 60.0
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> PiecewiseLinearSource {
        PiecewiseLinearSource::new(
            vec![0.0, 1800.0, 3600.0],
            vec![
                RheologyParams::bingham(1.8, 0.09, 0.05),
                RheologyParams::bingham(6.0, 0.3, 0.05),
                RheologyParams::bingham(29.0, 0.6, 0.05),
            ],
        )
        .unwrap()
    }

    #[test]
    fn interpolates_and_holds() {
        let t = table();
        assert_eq!(t.params_at(-5.0).yield_stress_pa, 1.8);
        assert_eq!(t.params_at(1800.0).yield_stress_pa, 6.0);
        assert!((t.params_at(2700.0).yield_stress_pa - 17.5).abs() < 1e-12);
        assert!((t.params_at(900.0).plastic_viscosity_pa_s - 0.195).abs() < 1e-12);
        assert_eq!(t.params_at(1e6).yield_stress_pa, 29.0);
        assert_eq!(t.data_range_s(), Some((0.0, 3600.0)));
    }

    #[test]
    fn rejects_bad_tables() {
        let p = RheologyParams::default();
        assert!(matches!(
            PiecewiseLinearSource::new(vec![0.0, 0.0], vec![p, p]),
            Err(SourceError::Order { index: 1, .. })
        ));
        assert!(matches!(
            PiecewiseLinearSource::new(vec![0.0], vec![p, p]),
            Err(SourceError::Length { .. })
        ));
        let bad = RheologyParams {
            plastic_viscosity_pa_s: -1.0,
            ..p
        };
        assert!(matches!(
            PiecewiseLinearSource::new(vec![0.0, 1.0], vec![p, bad]),
            Err(SourceError::Params { index: 1, .. })
        ));
    }
}
