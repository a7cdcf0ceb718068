//! Sample statistics as a summary object: mean, std, min, max and the percentiles keyed
//! "p2.5", "p50", … (JSON has no infinity: a non-finite value is null).

use crate::uncertainty::{stats, Stats};
use serde::ser::{Serialize, SerializeMap, Serializer};

/// Statistics of a sample, serialized flat with percentile keys.
#[derive(Clone, Debug, PartialEq)]
pub struct StatsSummary(pub Stats);

impl StatsSummary {
    /// Statistics of `values`.
    pub fn of(values: &[f64]) -> Self {
        Self(stats(values))
    }

    /// Percentile `q` (percent) if it is one of the computed levels.
    pub fn percentile(&self, q: f64) -> Option<f64> {
        self.0.percentiles.iter().find(|p| p.0 == q).map(|p| p.1)
    }
}

/// A finite number or nothing.
fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

impl Serialize for StatsSummary {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let st = &self.0;
        let mut m = s.serialize_map(Some(4 + st.percentiles.len()))?;
        m.serialize_entry("mean", &finite(st.mean))?;
        m.serialize_entry("std", &finite(st.std))?;
        m.serialize_entry("min", &finite(st.min))?;
        m.serialize_entry("max", &finite(st.max))?;
        for (q, v) in &st.percentiles {
            m.serialize_entry(&format!("p{q}"), &finite(*v))?;
        }
        m.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentiles_are_keyed_by_level_and_infinity_is_null() {
        let v = serde_json::to_value(StatsSummary::of(&[1.0, 2.0, 3.0, f64::INFINITY])).unwrap();
        assert_eq!(v["min"], 1.0);
        assert!(v["max"].is_null());
        assert!(v["mean"].is_null());
        // Type-7 median of 1, 2, 3, inf: 2.5 exactly.
        assert_eq!(v["p50"], 2.5);
        assert!(v.get("p2.5").is_some() && v.get("p97.5").is_some());
    }
}
