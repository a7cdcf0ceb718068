//! Temperature: Arrhenius equivalent age (Freiesleben Hansen & Pedersen 1977).
//!
//! Cement hydration, and with it the structural build-up of the slurry, runs faster
//! when it is warm. The maturity method maps the real age t of a slurry kept at a
//! temperature history T(t) to the *equivalent age* t_e at the reference temperature:
//!
//! t_e = Σ exp[−(E_a/R)(1/T − 1/T_ref)] Δt,   T in K, R = 8.314 J/(mol K),
//!
//! so that a property measured against age at T_ref (the paper's rheology, Table 8,
//! measured at 20 ± 2 °C) predicts the property at another temperature when evaluated
//! at t_e. [`AtTemperature`] is the [`AgeingSource`] adapter that does exactly this.
//!
//! * **Activation energy** (default, [`ActivationEnergy::FreieslebenHansenPedersen`]):
//!   E_a = 33.5 kJ/mol for T ≥ 20 °C and E_a = 33.5 + 1.47 (20 − T) kJ/mol below
//!   (T in °C), Freiesleben Hansen & Pedersen (1977), as in docs/validation.md §6. The
//!   paper quotes 30–40 kJ/mol; [`ActivationEnergy::Constant`] takes any value ≥ 0.
//! * **Reference temperature**: 20 °C ([`REFERENCE_TEMPERATURE_C`]), the paper's
//!   laboratory temperature.
//! * **Allowed range**: −10 °C to 60 °C ([`MIN_TEMPERATURE_C`], [`MAX_TEMPERATURE_C`]),
//!   where the maturity method is used for fresh cementitious materials; outside it
//!   (frozen slurry, steam curing) the inputs are refused with a typed error.
//!
//! With the default E_a the rate factor exp[−(E_a/R)(1/T − 1/T_ref)] is 0.497 at
//! 10 °C and 1.574 at 30 °C (the tests check these).

use crate::rheology::{AgeingSource, RheologyParams};
use serde::Serialize;
use std::ops::Deref;
use thiserror::Error;

/// Universal gas constant R (J/(mol K)), the value of the maturity literature.
pub const GAS_CONSTANT_J_PER_MOL_K: f64 = 8.314;
/// Reference temperature T_ref (°C): the paper's laboratory temperature.
pub const REFERENCE_TEMPERATURE_C: f64 = 20.0;
/// Lowest accepted temperature (°C).
pub const MIN_TEMPERATURE_C: f64 = -10.0;
/// Highest accepted temperature (°C).
pub const MAX_TEMPERATURE_C: f64 = 60.0;
/// Freiesleben Hansen & Pedersen (1977): E_a at and above 20 °C (J/mol).
pub const FHP_ACTIVATION_ENERGY_J_PER_MOL: f64 = 33_500.0;
/// Freiesleben Hansen & Pedersen (1977): increase of E_a per °C below 20 °C (J/mol/°C).
pub const FHP_SLOPE_J_PER_MOL_PER_C: f64 = 1_470.0;
/// Largest accepted constant activation energy (J/mol): 200 kJ/mol, far above any
/// value reported for cement hydration (a typo guard).
pub const MAX_ACTIVATION_ENERGY_J_PER_MOL: f64 = 200_000.0;
/// 0 °C in kelvin.
const KELVIN_OFFSET: f64 = 273.15;

/// A bad temperature input.
#[derive(Debug, Clone, Error, PartialEq)]
pub enum TemperatureError {
    /// A temperature outside [−10, 60] °C or not finite.
    #[error("{field} = {value_c} °C is out of range: allowed is {MIN_TEMPERATURE_C} to {MAX_TEMPERATURE_C} °C (the maturity method is not valid for frozen slurry or steam curing)")]
    OutOfRange {
        /// What the temperature is (e.g. "temperature").
        field: &'static str,
        /// The value given (°C).
        value_c: f64,
    },
    /// A negative, non-finite or absurdly large activation energy.
    #[error("activation energy = {value_j_per_mol} J/mol: must be finite, >= 0 and <= {MAX_ACTIVATION_ENERGY_J_PER_MOL} J/mol (the paper quotes 30-40 kJ/mol)")]
    ActivationEnergy {
        /// The value given (J/mol).
        value_j_per_mol: f64,
    },
    /// A bad temperature history.
    #[error("temperature history: {0}")]
    History(String),
}

/// Check that `value_c` (°C) lies in [−10, 60] °C.
pub fn check_temperature_c(field: &'static str, value_c: f64) -> Result<(), TemperatureError> {
    if value_c.is_finite() && (MIN_TEMPERATURE_C..=MAX_TEMPERATURE_C).contains(&value_c) {
        Ok(())
    } else {
        Err(TemperatureError::OutOfRange { field, value_c })
    }
}

/// The apparent activation energy of hydration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ActivationEnergy {
    /// 33.5 kJ/mol at T ≥ 20 °C, 33.5 + 1.47 (20 − T) kJ/mol below (default).
    #[default]
    FreieslebenHansenPedersen,
    /// The same value at every temperature (J/mol, ≥ 0).
    Constant(f64),
}

impl ActivationEnergy {
    /// A constant activation energy (J/mol), checked.
    pub fn constant(j_per_mol: f64) -> Result<Self, TemperatureError> {
        let a = Self::Constant(j_per_mol);
        a.validate()?;
        Ok(a)
    }

    /// Check the value of a constant activation energy.
    pub fn validate(&self) -> Result<(), TemperatureError> {
        match *self {
            Self::FreieslebenHansenPedersen => Ok(()),
            Self::Constant(e) => {
                if e.is_finite() && (0.0..=MAX_ACTIVATION_ENERGY_J_PER_MOL).contains(&e) {
                    Ok(())
                } else {
                    Err(TemperatureError::ActivationEnergy { value_j_per_mol: e })
                }
            }
        }
    }

    /// E_a (J/mol) at temperature `t_c` (°C).
    pub fn at_j_per_mol(&self, t_c: f64) -> f64 {
        match *self {
            Self::FreieslebenHansenPedersen => {
                if t_c >= 20.0 {
                    FHP_ACTIVATION_ENERGY_J_PER_MOL
                } else {
                    FHP_ACTIVATION_ENERGY_J_PER_MOL + FHP_SLOPE_J_PER_MOL_PER_C * (20.0 - t_c)
                }
            }
            Self::Constant(e) => e,
        }
    }

    /// Description for reports.
    pub fn describe(&self) -> String {
        match self {
            Self::FreieslebenHansenPedersen => "Freiesleben Hansen & Pedersen (1977): 33.5 kJ/mol at T >= 20 C, 33.5 + 1.47 (20 - T) kJ/mol below".into(),
            Self::Constant(e) => format!("constant {:.1} kJ/mol", e / 1000.0),
        }
    }
}

/// The Arrhenius rate law of the maturity method.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Arrhenius {
    /// Activation energy.
    pub activation: ActivationEnergy,
    /// Reference temperature T_ref (°C).
    pub reference_c: f64,
}

impl Default for Arrhenius {
    /// Freiesleben Hansen & Pedersen E_a, T_ref = 20 °C.
    fn default() -> Self {
        Self {
            activation: ActivationEnergy::default(),
            reference_c: REFERENCE_TEMPERATURE_C,
        }
    }
}

impl Arrhenius {
    /// A rate law with activation energy `activation` and reference `reference_c` (°C),
    /// both checked.
    pub fn new(activation: ActivationEnergy, reference_c: f64) -> Result<Self, TemperatureError> {
        activation.validate()?;
        check_temperature_c("reference temperature", reference_c)?;
        Ok(Self {
            activation,
            reference_c,
        })
    }

    /// Rate factor a(T) = exp[−(E_a(T)/R)(1/T − 1/T_ref)] (–) at `t_c` (°C), checked:
    /// equivalent age gained per unit real age.
    pub fn rate_factor(&self, t_c: f64) -> Result<f64, TemperatureError> {
        check_temperature_c("temperature", t_c)?;
        self.activation.validate()?;
        Ok(self.rate_factor_unchecked(t_c))
    }

    /// [`Arrhenius::rate_factor`] without the range checks.
    pub fn rate_factor_unchecked(&self, t_c: f64) -> f64 {
        let t = t_c + KELVIN_OFFSET;
        let tr = self.reference_c + KELVIN_OFFSET;
        let ea = self.activation.at_j_per_mol(t_c);
        (-(ea / GAS_CONSTANT_J_PER_MOL_K) * (1.0 / t - 1.0 / tr)).exp()
    }
}

/// One segment of a temperature history with its precomputed rate factor.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
struct Segment {
    /// Real age at the start of the segment (s).
    start_s: f64,
    /// Equivalent age at the start of the segment (s).
    equivalent_start_s: f64,
    /// Rate factor during the segment (–).
    factor: f64,
    /// Temperature during the segment (°C).
    temperature_c: f64,
}

/// Real age → equivalent age for a piecewise-constant temperature history (the last
/// temperature is held for ever).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EquivalentAge {
    /// The rate law.
    pub arrhenius: Arrhenius,
    segments: Vec<Segment>,
}

impl EquivalentAge {
    /// A constant temperature `t_c` (°C) from mixing on.
    pub fn constant(arrhenius: Arrhenius, t_c: f64) -> Result<Self, TemperatureError> {
        Self::steps(arrhenius, &[(f64::INFINITY, t_c)])
    }

    /// A history of (duration s, temperature °C) steps from mixing on; the last
    /// temperature holds after the last step. Durations must be > 0.
    pub fn steps(arrhenius: Arrhenius, steps: &[(f64, f64)]) -> Result<Self, TemperatureError> {
        arrhenius.activation.validate()?;
        check_temperature_c("reference temperature", arrhenius.reference_c)?;
        if steps.is_empty() {
            return Err(TemperatureError::History("no steps".into()));
        }
        let mut segments = Vec::with_capacity(steps.len());
        let (mut start, mut te) = (0.0, 0.0);
        for (i, &(dur, t_c)) in steps.iter().enumerate() {
            check_temperature_c("temperature", t_c)?;
            if dur.is_nan() || dur <= 0.0 {
                return Err(TemperatureError::History(format!(
                    "step {i}: duration {dur} s must be > 0"
                )));
            }
            let factor = arrhenius.rate_factor_unchecked(t_c);
            segments.push(Segment {
                start_s: start,
                equivalent_start_s: te,
                factor,
                temperature_c: t_c,
            });
            start += dur;
            te += factor * dur;
        }
        Ok(Self {
            arrhenius,
            segments,
        })
    }

    /// The rate factor if the history is a single temperature.
    pub fn constant_factor(&self) -> Option<f64> {
        (self.segments.len() == 1).then(|| self.segments[0].factor)
    }

    /// The temperature (°C) at real age `age_s` (s).
    pub fn temperature_c_at(&self, age_s: f64) -> f64 {
        self.segment_for_real(age_s).temperature_c
    }

    fn segment_for_real(&self, age_s: f64) -> &Segment {
        let k = self.segments.partition_point(|s| s.start_s <= age_s);
        &self.segments[k.saturating_sub(1)]
    }

    /// Equivalent age (s) at the reference temperature for real age `age_s` (s);
    /// negative ages map to themselves scaled by the first factor.
    pub fn equivalent_age_s(&self, age_s: f64) -> f64 {
        let s = self.segment_for_real(age_s);
        s.equivalent_start_s + s.factor * (age_s - s.start_s)
    }

    /// Real age (s) at which the equivalent age reaches `equivalent_s` (s): the inverse
    /// of [`EquivalentAge::equivalent_age_s`] (strictly increasing when every rate
    /// factor is > 0; a zero activation energy gives factor 1).
    pub fn real_age_s(&self, equivalent_s: f64) -> f64 {
        let k = self
            .segments
            .partition_point(|s| s.equivalent_start_s <= equivalent_s);
        let s = &self.segments[k.saturating_sub(1)];
        s.start_s + (equivalent_s - s.equivalent_start_s) / s.factor
    }

    /// Description for reports.
    pub fn describe(&self) -> String {
        match self.constant_factor() {
            Some(f) => format!(
                "Arrhenius equivalent age at {} C (rate factor {:.3} vs {} C; E_a {})",
                self.segments[0].temperature_c,
                f,
                self.arrhenius.reference_c,
                self.arrhenius.activation.describe()
            ),
            None => format!(
                "Arrhenius equivalent age over a {}-step temperature history (E_a {})",
                self.segments.len(),
                self.arrhenius.activation.describe()
            ),
        }
    }
}

/// Equivalent age (min) of a slurry `age_min` minutes old kept at `temperature_c` (°C)
/// since mixing, with the default activation energy and T_ref = 20 °C. The function
/// for callers that only need the number (e.g. `--temperature` of `invert`/`reproduce`).
pub fn equivalent_age_min(age_min: f64, temperature_c: f64) -> Result<f64, TemperatureError> {
    let clock = EquivalentAge::constant(Arrhenius::default(), temperature_c)?;
    Ok(clock.equivalent_age_s(age_min * 60.0) / 60.0)
}

/// Working time (min) at a temperature history from the working time `at_reference_min`
/// (min) found at the reference temperature: the real age at which the equivalent age
/// reaches it (the spread depends on the age only through the rheology, which ages on
/// equivalent age).
pub fn working_time_at_min(at_reference_min: f64, clock: &EquivalentAge) -> f64 {
    clock.real_age_s(at_reference_min * 60.0) / 60.0
}

/// An [`AgeingSource`] measured at the reference temperature, evaluated for a slurry
/// with a temperature history: parameters at real age t are the inner source's at the
/// equivalent age t_e(t). `S` is any pointer to a source (`Box<dyn AgeingSource>`,
/// `&PiecewiseLinearSource`, `Arc<…>`).
pub struct AtTemperature<S> {
    /// The source measured at the reference temperature.
    pub inner: S,
    /// Real age → equivalent age.
    pub clock: EquivalentAge,
}

impl<S> AtTemperature<S> {
    /// Wrap `inner` with the age mapping `clock`.
    pub fn new(inner: S, clock: EquivalentAge) -> Self {
        Self { inner, clock }
    }
}

impl<S> AgeingSource for AtTemperature<S>
where
    S: Deref + Send + Sync,
    S::Target: AgeingSource,
{
    fn params_at(&self, age_s: f64) -> RheologyParams {
        self.inner.params_at(self.clock.equivalent_age_s(age_s))
    }

    fn data_range_s(&self) -> Option<(f64, f64)> {
        self.inner
            .data_range_s()
            .map(|(a, b)| (self.clock.real_age_s(a), self.clock.real_age_s(b)))
    }

    fn describe(&self) -> String {
        format!("{} on {}", self.inner.describe(), self.clock.describe())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rheology::PiecewiseLinearSource;

    #[test]
    fn equivalent_age_equals_real_age_at_reference() {
        let c = EquivalentAge::constant(Arrhenius::default(), REFERENCE_TEMPERATURE_C).unwrap();
        for age in [0.0, 1.0, 600.0, 3600.0, 86_400.0] {
            assert!((c.equivalent_age_s(age) - age).abs() <= 1e-12 * age.max(1.0));
            assert!((c.real_age_s(age) - age).abs() <= 1e-12 * age.max(1.0));
        }
        // Also for a constant E_a and for a reference other than 20 °C.
        let a = Arrhenius::new(ActivationEnergy::constant(40_000.0).unwrap(), 25.0).unwrap();
        let c = EquivalentAge::constant(a, 25.0).unwrap();
        assert!((c.equivalent_age_s(1234.0) - 1234.0).abs() < 1e-9);
        assert!((equivalent_age_min(37.0, 20.0).unwrap() - 37.0).abs() < 1e-12);
    }

    #[test]
    fn closed_form_at_constant_temperature() {
        // t_e = exp(-(Ea/R)(1/T - 1/Tref)) t, by hand.
        for (t_c, ea) in [
            (30.0, 33_500.0),
            (35.0, 33_500.0),
            (10.0, 48_200.0),
            (5.0, 55_550.0),
        ] {
            let c = EquivalentAge::constant(Arrhenius::default(), t_c).unwrap();
            let f = (-(ea / 8.314) * (1.0 / (t_c + 273.15) - 1.0 / 293.15)).exp();
            let age = 3600.0;
            assert!(
                (c.equivalent_age_s(age) - f * age).abs() < 1e-9 * age,
                "{t_c} C: {} vs {}",
                c.equivalent_age_s(age),
                f * age
            );
        }
        let a = Arrhenius::default();
        assert!((a.rate_factor(10.0).unwrap() - 0.4973).abs() < 1e-3);
        assert!((a.rate_factor(30.0).unwrap() - 1.5736).abs() < 1e-3);
        // Zero activation energy: no temperature effect.
        let z = Arrhenius::new(ActivationEnergy::Constant(0.0), 20.0).unwrap();
        assert_eq!(z.rate_factor(45.0).unwrap(), 1.0);
    }

    #[test]
    fn monotone_in_temperature_and_history_sums_steps() {
        let a = Arrhenius::default();
        let mut prev = 0.0;
        for k in 0..=70 {
            let t = -10.0 + k as f64;
            let f = a.rate_factor(t).unwrap();
            assert!(f > prev, "{t} C: {f} <= {prev}");
            prev = f;
        }
        // Two steps: 1 h at 10 °C then 30 °C.
        let h = EquivalentAge::steps(a, &[(3600.0, 10.0), (1e9, 30.0)]).unwrap();
        let want = 3600.0 * a.rate_factor(10.0).unwrap() + 1800.0 * a.rate_factor(30.0).unwrap();
        assert!((h.equivalent_age_s(5400.0) - want).abs() < 1e-9);
        assert!((h.real_age_s(want) - 5400.0).abs() < 1e-9);
        assert_eq!(h.temperature_c_at(100.0), 10.0);
        assert_eq!(h.temperature_c_at(4000.0), 30.0);
        assert!(h.constant_factor().is_none());
    }

    #[test]
    fn adapter_maps_real_age_to_equivalent_age() {
        let table = PiecewiseLinearSource::new(
            vec![0.0, 3600.0],
            vec![
                RheologyParams::bingham(2.0, 0.1, 0.05),
                RheologyParams::bingham(20.0, 1.0, 0.05),
            ],
        )
        .unwrap();
        let warm = EquivalentAge::constant(Arrhenius::default(), 30.0).unwrap();
        let f = warm.constant_factor().unwrap();
        let src = AtTemperature::new(&table, warm);
        let p = src.params_at(1800.0);
        let want = table.params_at(1800.0 * f);
        assert!((p.yield_stress_pa - want.yield_stress_pa).abs() < 1e-12);
        // Warmer: the slurry stiffens sooner.
        assert!(p.yield_stress_pa > table.params_at(1800.0).yield_stress_pa);
        let (a, b) = src.data_range_s().unwrap();
        assert!(a.abs() < 1e-12 && (b - 3600.0 / f).abs() < 1e-9);
        let boxed: Box<dyn AgeingSource> = Box::new(table.clone());
        let cold = AtTemperature::new(
            boxed,
            EquivalentAge::constant(Arrhenius::default(), 5.0).unwrap(),
        );
        assert!(cold.params_at(1800.0).yield_stress_pa < 11.0);
        assert!(cold.describe().contains("Arrhenius"));
    }

    #[test]
    fn bad_inputs_are_refused() {
        let a = Arrhenius::default();
        assert!(matches!(
            a.rate_factor(-10.5),
            Err(TemperatureError::OutOfRange { value_c, .. }) if value_c == -10.5
        ));
        assert!(a.rate_factor(60.5).is_err());
        assert!(a.rate_factor(f64::NAN).is_err());
        assert!(a.rate_factor(-10.0).is_ok() && a.rate_factor(60.0).is_ok());
        assert!(matches!(
            ActivationEnergy::constant(-1.0),
            Err(TemperatureError::ActivationEnergy { .. })
        ));
        assert!(Arrhenius::new(ActivationEnergy::Constant(-5.0), 20.0).is_err());
        assert!(EquivalentAge::constant(a, 75.0).is_err());
        assert!(EquivalentAge::steps(a, &[]).is_err());
        assert!(EquivalentAge::steps(a, &[(0.0, 20.0)]).is_err());
        let msg = a.rate_factor(70.0).unwrap_err().to_string();
        assert!(msg.contains("70") && msg.contains("-10"), "{msg}");
    }
}
