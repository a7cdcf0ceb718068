//! The design of the emulator: which (τy, η) points the expensive MPS flow-test runs are
//! made at, and how they are split into shards for independent machines.
//!
//! ## The design ([`design_points`])
//!
//! Index 0–3 are the four corners of the box, then the unscrambled two-dimensional Sobol
//! sequence (Sobol 1967; Antonov & Saleev 1979 Gray-code order, the order of
//! `scipy.stats.qmc.Sobol(2, scramble=False)` and of Joe & Kuo's tables) from its second
//! point on (its first point, (0, 0), is a corner), mapped to the box in log space:
//! ln τy = ln τmin + u₁ (ln τmax − ln τmin), ln η = ln ηmin + u₂ (ln ηmax − ln ηmin).
//!
//! Why this design:
//! * **Nested**: the first n points of a design of N > n points are exactly the design
//!   of n points, so a design grows across sessions (48 → 64 points) by running only the
//!   new points; no earlier run is ever recomputed or discarded.
//! * **Space-filling**: the Sobol sequence is a (0, 2)-sequence in base 2: every block of
//!   2^m consecutive points puts exactly one point in each of the 2^m elementary boxes of
//!   any shape 2^−a × 2^−b (a + b = m), so the points cover the plane evenly at every
//!   size, with none of a grid's repeated coordinates (each run brings a new τy and a
//!   new η). The corners pin the interpolant at the ends of both ranges.
//! * **Deterministic**: the Sobol coordinates are exact 32-bit integers (u = bits / 2³²);
//!   only the final `exp` of the log-space mapping is floating point.
//! * **Log space**: the spread is close to a power law of τy (Roussel & Coussot 2005:
//!   spread ∝ τy^(−1/5)) and both ranges span 2–3 decades.
//!
//! ## Shards ([`shard`])
//!
//! Shard k of n (1-based) holds the points with `index % n == k − 1` (round-robin), so
//! shards stay balanced as a design grows and their union is the design.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// The box and size of the emulator's design (SI units).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DesignSpec {
    /// Lower end of the yield stress range (Pa, default 1).
    pub yield_stress_min_pa: f64,
    /// Upper end of the yield stress range (Pa, default 400).
    pub yield_stress_max_pa: f64,
    /// Lower end of the plastic viscosity range (Pa·s, default 0.01).
    pub plastic_viscosity_min_pa_s: f64,
    /// Upper end of the plastic viscosity range (Pa·s, default 5).
    pub plastic_viscosity_max_pa_s: f64,
    /// Number of design points (default 64, the built-in design's; at least 6: the 4
    /// corners and 2 Sobol points).
    pub points: usize,
}

impl Default for DesignSpec {
    /// τy 1–400 Pa, η 0.01–5 Pa·s (issue 16's range), 64 points (the built-in design).
    fn default() -> Self {
        Self {
            yield_stress_min_pa: 1.0,
            yield_stress_max_pa: 400.0,
            plastic_viscosity_min_pa_s: 0.01,
            plastic_viscosity_max_pa_s: 5.0,
            points: 64,
        }
    }
}

/// Fewest points [`DesignSpec::validate`] accepts: the 4 corners and 2 Sobol points.
pub const MIN_DESIGN_POINTS: usize = 6;

impl DesignSpec {
    /// Checks the box (both minima finite and > 0, each maximum finite and above its
    /// minimum) and the size (`points` ≥ [`MIN_DESIGN_POINTS`]).
    pub fn validate(&self) -> Result<(), DesignError> {
        self.parameter_box().validate()?;
        if self.points < MIN_DESIGN_POINTS {
            return Err(DesignError::TooFewPoints {
                points: self.points,
                min: MIN_DESIGN_POINTS,
            });
        }
        Ok(())
    }

    /// The design's (τy, η) box.
    pub fn parameter_box(&self) -> ParameterBox {
        ParameterBox {
            yield_stress_min_pa: self.yield_stress_min_pa,
            yield_stress_max_pa: self.yield_stress_max_pa,
            plastic_viscosity_min_pa_s: self.plastic_viscosity_min_pa_s,
            plastic_viscosity_max_pa_s: self.plastic_viscosity_max_pa_s,
        }
    }
}

/// A box in the (τy, η) plane (SI units): the design's range, or the prior's support
/// in the posterior.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParameterBox {
    /// Lower end of the yield stress range (Pa).
    pub yield_stress_min_pa: f64,
    /// Upper end of the yield stress range (Pa).
    pub yield_stress_max_pa: f64,
    /// Lower end of the plastic viscosity range (Pa·s).
    pub plastic_viscosity_min_pa_s: f64,
    /// Upper end of the plastic viscosity range (Pa·s).
    pub plastic_viscosity_max_pa_s: f64,
}

impl Default for ParameterBox {
    /// The default design's box: τy 1–400 Pa, η 0.01–5 Pa·s.
    fn default() -> Self {
        DesignSpec::default().parameter_box()
    }
}

impl From<&DesignSpec> for ParameterBox {
    fn from(spec: &DesignSpec) -> Self {
        spec.parameter_box()
    }
}

impl ParameterBox {
    /// Checks that both minima are finite and > 0 and each maximum is finite and above
    /// its minimum; the error names the field (as spelled in [`DesignSpec`]).
    pub fn validate(&self) -> Result<(), DesignError> {
        check_range(
            ("yield_stress_min_pa", self.yield_stress_min_pa),
            ("yield_stress_max_pa", self.yield_stress_max_pa),
        )?;
        check_range(
            (
                "plastic_viscosity_min_pa_s",
                self.plastic_viscosity_min_pa_s,
            ),
            (
                "plastic_viscosity_max_pa_s",
                self.plastic_viscosity_max_pa_s,
            ),
        )
    }

    /// Natural logarithms of the yield stress range: (ln τmin, ln τmax), τ in Pa.
    pub fn ln_yield_stress(&self) -> (f64, f64) {
        (self.yield_stress_min_pa.ln(), self.yield_stress_max_pa.ln())
    }

    /// Natural logarithms of the plastic viscosity range: (ln ηmin, ln ηmax), η in Pa·s.
    pub fn ln_plastic_viscosity(&self) -> (f64, f64) {
        (
            self.plastic_viscosity_min_pa_s.ln(),
            self.plastic_viscosity_max_pa_s.ln(),
        )
    }
}

/// One `(name, value)` range check: min finite and > 0, max finite and > min.
fn check_range(min: (&'static str, f64), max: (&'static str, f64)) -> Result<(), DesignError> {
    if !(min.1.is_finite() && min.1 > 0.0) {
        return Err(DesignError::NotPositive {
            field: min.0,
            value: min.1,
        });
    }
    if !(max.1.is_finite() && max.1 > min.1) {
        return Err(DesignError::EmptyRange {
            min_field: min.0,
            min: min.1,
            max_field: max.0,
            max: max.1,
        });
    }
    Ok(())
}

/// One point of the design (SI units).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DesignPoint {
    /// Position in the design (0-based; 0–3 the corners, then the Sobol points).
    pub index: usize,
    /// Yield stress τy (Pa).
    pub yield_stress_pa: f64,
    /// Plastic viscosity η (Pa·s).
    pub plastic_viscosity_pa_s: f64,
}

/// A bad design or shard request.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum DesignError {
    /// A range's lower end is not a finite positive number (log space needs > 0).
    #[error("design: {field} must be finite and > 0, got {value}")]
    NotPositive {
        /// The field, as spelled in [`DesignSpec`].
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// A range's upper end is not finite or not above its lower end.
    #[error("design: {max_field} ({max}) must be finite and above {min_field} ({min})")]
    EmptyRange {
        /// The lower end's field.
        min_field: &'static str,
        /// Its value.
        min: f64,
        /// The upper end's field.
        max_field: &'static str,
        /// Its value.
        max: f64,
    },
    /// Fewer design points than the corners and two interior points.
    #[error("design: points must be at least {min}, got {points}")]
    TooFewPoints {
        /// The requested number.
        points: usize,
        /// The least accepted ([`MIN_DESIGN_POINTS`]).
        min: usize,
    },
    /// A shard K/N with K = 0, K > N or N = 0.
    #[error("shard {k}/{n}: need 1 <= K <= N")]
    BadShard {
        /// The requested shard (1-based).
        k: usize,
        /// The number of shards.
        n: usize,
    },
}

/// The first `spec.points` points of the nested design (module docs): the four corners
/// of the box (index 0: (τmin, ηmin), 1: (τmax, ηmin), 2: (τmin, ηmax), 3: (τmax, ηmax),
/// exactly the spec's bounds), then Sobol points 1, 2, … mapped to the box in log space.
/// Call [`DesignSpec::validate`] first: the points are computed from the spec as given.
pub fn design_points(spec: &DesignSpec) -> Vec<DesignPoint> {
    (0..spec.points).map(|i| design_point(spec, i)).collect()
}

/// Design point `index` of the nested design over `spec`'s box.
fn design_point(spec: &DesignSpec, index: usize) -> DesignPoint {
    let (tau, eta) = match index {
        0 => (spec.yield_stress_min_pa, spec.plastic_viscosity_min_pa_s),
        1 => (spec.yield_stress_max_pa, spec.plastic_viscosity_min_pa_s),
        2 => (spec.yield_stress_min_pa, spec.plastic_viscosity_max_pa_s),
        3 => (spec.yield_stress_max_pa, spec.plastic_viscosity_max_pa_s),
        _ => {
            let u = sobol_unit(index as u64 - 3);
            let b = spec.parameter_box();
            (
                log_map(b.ln_yield_stress(), u[0]),
                log_map(b.ln_plastic_viscosity(), u[1]),
            )
        }
    };
    DesignPoint {
        index,
        yield_stress_pa: tau,
        plastic_viscosity_pa_s: eta,
    }
}

/// exp(ln_min + u (ln_max − ln_min)).
fn log_map((ln_min, ln_max): (f64, f64), u: f64) -> f64 {
    (ln_min + u * (ln_max - ln_min)).exp()
}

/// Point `i` of the two-dimensional Sobol sequence in [0, 1)², Gray-code order
/// (i < 2³²; point 0 is (0, 0)). Exact: u = bits / 2³².
pub fn sobol_unit(i: u64) -> [f64; 2] {
    let bits = sobol_bits(i);
    let scale = 1.0 / 4_294_967_296.0; // 2^-32, exact
    [f64::from(bits[0]) * scale, f64::from(bits[1]) * scale]
}

/// The 32-bit integer coordinates of Sobol point `i` (Gray-code order): the XOR of the
/// direction numbers v_k of the set bits k of gray(i) = i ^ (i >> 1). Dimension 1:
/// v_k = 2^(32−k) (van der Corput base 2). Dimension 2 (primitive polynomial x + 1):
/// v_1 = 2³¹, v_k = v_{k−1} ^ (v_{k−1} >> 1).
fn sobol_bits(i: u64) -> [u32; 2] {
    assert!(i < 1 << 32, "Sobol index {i} beyond 2^32 points");
    let gray = i ^ (i >> 1);
    let (mut x1, mut x2) = (0u32, 0u32);
    let mut v2 = 1u32 << 31;
    for k in 0..32 {
        if gray >> k & 1 == 1 {
            x1 ^= 1u32 << (31 - k);
            x2 ^= v2;
        }
        v2 ^= v2 >> 1;
    }
    [x1, x2]
}

/// Shard `k` of `n` (1-based) of `points`: those with `index % n == k − 1`, in order.
pub fn shard(points: &[DesignPoint], k: usize, n: usize) -> Result<Vec<DesignPoint>, DesignError> {
    if n == 0 || k == 0 || k > n {
        return Err(DesignError::BadShard { k, n });
    }
    Ok(points
        .iter()
        .filter(|p| p.index % n == k - 1)
        .copied()
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Published unscrambled 2-D Sobol points 1–10 (scipy's `TestSobol.unscramble_nd`
    /// for 1–7, continued by the same Gray-code construction in Joe & Kuo's tables).
    const SOBOL_1_TO_10: [[f64; 2]; 10] = [
        [0.5, 0.5],
        [0.75, 0.25],
        [0.25, 0.75],
        [0.375, 0.375],
        [0.875, 0.875],
        [0.625, 0.125],
        [0.125, 0.625],
        [0.1875, 0.3125],
        [0.6875, 0.8125],
        [0.9375, 0.0625],
    ];

    #[test]
    fn sobol_points_match_the_published_sequence() {
        assert_eq!(sobol_unit(0), [0.0, 0.0]);
        for (i, want) in SOBOL_1_TO_10.iter().enumerate() {
            assert_eq!(sobol_unit(i as u64 + 1), *want, "Sobol point {}", i + 1);
        }
    }

    #[test]
    fn sobol_blocks_are_stratified() {
        // (0, 2)-sequence: points 0..64 put one point in each 1/8 × 1/8 cell.
        let mut seen = [[false; 8]; 8];
        for i in 0..64 {
            let u = sobol_unit(i);
            let (a, b) = ((u[0] * 8.0) as usize, (u[1] * 8.0) as usize);
            assert!(!seen[a][b], "cell ({a}, {b}) twice");
            seen[a][b] = true;
        }
    }

    #[test]
    fn design_starts_with_corners_then_sobol_in_log_space() {
        let spec = DesignSpec::default();
        let p = design_points(&spec);
        assert_eq!(p.len(), 64);
        assert_eq!(
            (p[0].yield_stress_pa, p[0].plastic_viscosity_pa_s),
            (1.0, 0.01)
        );
        assert_eq!(
            (p[1].yield_stress_pa, p[1].plastic_viscosity_pa_s),
            (400.0, 0.01)
        );
        assert_eq!(
            (p[2].yield_stress_pa, p[2].plastic_viscosity_pa_s),
            (1.0, 5.0)
        );
        assert_eq!(
            (p[3].yield_stress_pa, p[3].plastic_viscosity_pa_s),
            (400.0, 5.0)
        );
        // Point 4 is Sobol (0.5, 0.5): the geometric centre, √(1·400) = 20 Pa and
        // √(0.01·5) = 0.2236 Pa·s.
        assert!((p[4].yield_stress_pa - 20.0).abs() < 1e-12);
        assert!((p[4].plastic_viscosity_pa_s - 0.05f64.sqrt()).abs() < 1e-14);
        // Point 5 is Sobol (0.75, 0.25): τ = 400^0.75, η = 0.01 · 500^0.25.
        assert!((p[5].yield_stress_pa - 400f64.powf(0.75)).abs() < 1e-11);
        assert!((p[5].plastic_viscosity_pa_s - 0.01 * 500f64.powf(0.25)).abs() < 1e-14);
        for (i, q) in p.iter().enumerate() {
            assert_eq!(q.index, i);
            assert!((1.0..=400.0).contains(&q.yield_stress_pa));
            assert!((0.01..=5.0).contains(&q.plastic_viscosity_pa_s));
        }
    }

    #[test]
    fn design_is_nested() {
        let big = design_points(&DesignSpec {
            points: 96,
            ..DesignSpec::default()
        });
        for n in [6, 16, 24, 48, 64] {
            let small = design_points(&DesignSpec {
                points: n,
                ..DesignSpec::default()
            });
            assert_eq!(small[..], big[..n], "first {n} points");
        }
    }

    #[test]
    fn shards_partition_the_design() {
        let p = design_points(&DesignSpec::default());
        for n in [1, 3, 5, 64, 70] {
            let mut all: Vec<DesignPoint> = Vec::new();
            for k in 1..=n {
                let s = shard(&p, k, n).unwrap();
                assert!(s.iter().all(|q| q.index % n == k - 1));
                // Round-robin: sizes differ by at most one.
                assert!(s.len() == p.len() / n || s.len() == p.len().div_ceil(n));
                all.extend(s);
            }
            all.sort_by_key(|q| q.index);
            assert_eq!(all, p, "{n} shards");
        }
        assert_eq!(shard(&p, 2, 3).unwrap()[..2], [p[1], p[4]]);
    }

    #[test]
    fn bad_shards_are_refused() {
        let p = design_points(&DesignSpec::default());
        for (k, n) in [(0, 3), (4, 3), (0, 0), (1, 0)] {
            assert_eq!(shard(&p, k, n), Err(DesignError::BadShard { k, n }));
        }
    }

    #[test]
    fn validate_names_the_field() {
        assert_eq!(DesignSpec::default().validate(), Ok(()));
        let bad = DesignSpec {
            plastic_viscosity_min_pa_s: 0.0,
            ..DesignSpec::default()
        };
        let err = bad.validate().unwrap_err();
        assert!(
            err.to_string().contains("plastic_viscosity_min_pa_s"),
            "{err}"
        );
        let bad = DesignSpec {
            yield_stress_max_pa: 0.5,
            ..DesignSpec::default()
        };
        let err = bad.validate().unwrap_err();
        assert!(matches!(
            err,
            DesignError::EmptyRange {
                max_field: "yield_stress_max_pa",
                ..
            }
        ));
        let bad = DesignSpec {
            points: 5,
            ..DesignSpec::default()
        };
        assert_eq!(
            bad.validate(),
            Err(DesignError::TooFewPoints { points: 5, min: 6 })
        );
        let bad = DesignSpec {
            yield_stress_max_pa: f64::INFINITY,
            ..DesignSpec::default()
        };
        assert!(bad.validate().is_err());
    }

    #[test]
    fn spec_reads_partial_toml_and_refuses_unknown_keys() {
        let spec: DesignSpec = toml::from_str("points = 24").unwrap();
        assert_eq!(
            spec,
            DesignSpec {
                points: 24,
                ..DesignSpec::default()
            }
        );
        assert!(toml::from_str::<DesignSpec>("point = 24").is_err());
    }
}
