//! The reference paper's figures, built in.
//!
//! The data come from `crates/slurry/data/paper-data.toml` (a copy of the
//! project's cleaned `paper-data.toml`), embedded in the binary with
//! [`include_str!`] at compile time and parsed once, on first use, by
//! [`paper`].
//!
//! The structs mirror the file and therefore the paper's own units (mm, min,
//! h, °C, %); every field says its unit in its name or its documentation, and
//! the structs offer conversions to SI where a simulation needs them. Free
//! text tables of the file that carry no numbers the code needs (for example
//! `[sensitivity_paper]`) are not deserialized; every table that is
//! deserialized refuses unknown keys, so a change in the file's schema is
//! caught by the tests rather than silently ignored.
//!
//! Case names are the paper's: `"Case-1"` (5 kg/m³ accelerator) and
//! `"Case-2"` (10 kg/m³ accelerator). Look-ups by case name ignore ASCII case.

use serde::Deserialize;
use std::collections::BTreeMap;
use std::sync::OnceLock;

/// The text of the built-in paper data file (TOML).
pub const PAPER_DATA_TOML: &str = include_str!("../data/paper-data.toml");

/// Everything the code uses from the reference paper.
///
/// Build one with [`paper`] (the built-in data) or [`PaperData::from_toml_str`].
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct PaperData {
    /// Specific gravities of the constituents (Section 3.1).
    pub materials: Materials,
    /// Mix proportions of Table 1, one entry per case.
    #[serde(rename = "mix")]
    pub mixes: Vec<PaperMix>,
    /// Set-up of the flow-test simulation, Table 2 and Section 3.3.3.
    pub flow_model: FlowModel,
    /// Set-up of the bleeding-test simulation, Tables 3 and 4.
    pub bleeding_model: BleedingModel,
    /// Flow spread diameters stated in the text (Figure 9, Section 4.1).
    #[serde(rename = "flow_measurement")]
    pub flow_measurements: Vec<FlowMeasurement>,
    /// Flow stoppage times, Table 5.
    pub stoppage: Stoppage,
    /// Measured bleeding rates after 24 h, Table 6.
    #[serde(rename = "bleeding_measurement")]
    pub bleeding_measurements: Vec<BleedingMeasurement>,
    /// The paper's simulated bleeding rates, Table 7.
    #[serde(rename = "bleeding_simulated")]
    pub bleeding_simulated: Vec<BleedingSimulated>,
    /// Rheological parameters from the paper's inverse analysis, Table 8.
    #[serde(rename = "rheology_inverse")]
    pub rheology_inverse: Vec<RheologyInverse>,
    /// The paper's fit of Eq. 8 (flow decay), keyed by case name.
    #[serde(rename = "eq8_flow_decay_paper_fit")]
    pub eq8_flow_decay_fit: BTreeMap<String, Eq8Fit>,
    /// The paper's fit of Eq. 9 (KWW yield-stress growth), keyed by case name.
    #[serde(rename = "eq9_kww_paper_fit")]
    pub eq9_kww_fit: BTreeMap<String, Eq9Fit>,
    /// Known disagreements among the paper's own figures, keyed by topic
    /// (`mixture_density`, `eq8`, `eq9`, `yield_vs_spread`), as free text.
    pub inconsistencies: BTreeMap<String, String>,
}

/// Specific gravities of the constituents (Section 3.1), dimensionless
/// (density relative to 1000 kg/m³ water).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Materials {
    /// Ordinary Portland cement, JIS R 5210 Type I: 3.14.
    pub cement_specific_gravity: f64,
    /// Sodium-activated bentonite: 2.60.
    pub bentonite_specific_gravity: f64,
    /// Hydration accelerator "EH" (calcium nitrate/nitrite based): 2.30.
    pub accelerator_specific_gravity: f64,
    /// Mixing water: 1.00.
    pub water_specific_gravity: f64,
}

/// One row of Table 1: unit contents in kg per m³ of slurry.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PaperMix {
    /// Case name, `"Case-1"` or `"Case-2"`.
    pub case: String,
    /// Cement content, kg/m³.
    #[serde(rename = "cement")]
    pub cement_kg_m3: f64,
    /// Bentonite content, kg/m³.
    #[serde(rename = "bentonite")]
    pub bentonite_kg_m3: f64,
    /// Hydration accelerator content, kg/m³.
    #[serde(rename = "accelerator")]
    pub accelerator_kg_m3: f64,
    /// Water content, kg/m³.
    #[serde(rename = "water")]
    pub water_kg_m3: f64,
    /// Water–cement mass ratio as stated in the text (rounded to 0.01), –.
    pub water_cement_ratio: f64,
}

/// Flow-test simulation set-up: Table 2 and Section 3.3.3 (JHS A 313 cylinder).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlowModel {
    /// Mixture density used in the flow simulation, kg/m³, keyed by case.
    /// The paper states 1191 for both cases; see
    /// [`PaperData::inconsistencies`] and the `mix` module's tests.
    #[serde(rename = "mixture_density")]
    pub mixture_density_kg_m3: BTreeMap<String, f64>,
    /// Inner diameter of the brass cylinder, mm.
    pub cylinder_inner_diameter_mm: f64,
    /// Height of the brass cylinder, mm.
    pub cylinder_height_mm: f64,
    /// Particle diameter of the flow model, mm.
    pub particle_diameter_mm: f64,
    /// Critical shear rate of the bi-viscosity model, 1/s.
    pub critical_shear_rate_per_s: f64,
    /// Description of the plate the slurry spreads on.
    pub plate: String,
    /// How the final spread diameter is measured.
    pub spread_measurement: String,
}

impl FlowModel {
    /// Inner diameter of the cylinder, m.
    pub fn cylinder_inner_diameter_m(&self) -> f64 {
        self.cylinder_inner_diameter_mm * 1e-3
    }
    /// Height of the cylinder, m.
    pub fn cylinder_height_m(&self) -> f64 {
        self.cylinder_height_mm * 1e-3
    }
    /// Particle diameter, m.
    pub fn particle_diameter_m(&self) -> f64 {
        self.particle_diameter_mm * 1e-3
    }
    /// Mixture density stated in Table 2 for `case` (ASCII case ignored), kg/m³.
    pub fn mixture_density_for(&self, case: &str) -> Option<f64> {
        self.mixture_density_kg_m3
            .iter()
            .find(|(k, _)| k.eq_ignore_ascii_case(case))
            .map(|(_, v)| *v)
    }
}

/// A value for each of the three particle types of the bleeding model.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PerComponent {
    /// Water particles.
    pub water: f64,
    /// Cement particles.
    pub cement: f64,
    /// Bentonite particles.
    pub bentonite: f64,
}

/// Bleeding-test simulation set-up: Tables 3 and 4, JSCE F 522 bag method.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BleedingModel {
    /// Diameter of the simulated column (and of the bag), mm.
    pub column_diameter_mm: f64,
    /// Height the slurry is filled to, mm.
    pub fill_height_mm: f64,
    /// Height of the polyethylene bag, mm.
    pub bag_height_mm: f64,
    /// Particle diameter of the bleeding model, mm.
    pub particle_diameter_mm: f64,
    /// Table 3: volume fractions of the three particle types, percent. They are
    /// Case-2's water/cement/bentonite absolute volumes with the accelerator
    /// left out (see [`crate::mix::MixDesign::table3_convention`]).
    #[serde(rename = "volume_fraction_percent")]
    pub volume_fraction_percent: PerComponent,
    /// Table 4: scaled particle densities used in the simulation, kg/m³ (not
    /// the real solid densities; the paper scales them to tune settling).
    #[serde(rename = "particle_density")]
    pub particle_density_kg_m3: PerComponent,
    /// Duration of the test, h.
    pub duration_h: f64,
    /// Test temperature, °C (± 2).
    pub temperature_c: f64,
    /// How the simulated bleeding layer is identified.
    pub bleeding_layer_rule: String,
    /// Bleeding rate formula, Eq. 1 (`Br = Wb / V * 100`).
    pub bleeding_rate_formula: String,
    /// Acceptance limit on the bleeding rate, percent.
    pub acceptance_limit_percent: f64,
}

impl BleedingModel {
    /// Column diameter, m.
    pub fn column_diameter_m(&self) -> f64 {
        self.column_diameter_mm * 1e-3
    }
    /// Fill height, m.
    pub fn fill_height_m(&self) -> f64 {
        self.fill_height_mm * 1e-3
    }
    /// Particle diameter, m.
    pub fn particle_diameter_m(&self) -> f64 {
        self.particle_diameter_mm * 1e-3
    }
    /// Test duration, s.
    pub fn duration_s(&self) -> f64 {
        self.duration_h * 3600.0
    }
}

/// A flow spread diameter stated in the text (Figure 9 itself is not available).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FlowMeasurement {
    /// Case name.
    pub case: String,
    /// Age of the slurry since mixing, min.
    pub age_min: f64,
    /// Final spread diameter (mean of two perpendicular directions), mm.
    pub spread_mm: f64,
}

impl FlowMeasurement {
    /// Age since mixing, s.
    pub fn age_s(&self) -> f64 {
        self.age_min * 60.0
    }
    /// Spread diameter, m.
    pub fn spread_m(&self) -> f64 {
        self.spread_mm * 1e-3
    }
}

/// Table 5: flow stoppage time, the same range for both cases at every age.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stoppage {
    /// Ages at which the stoppage time was recorded, min.
    pub ages_min: Vec<f64>,
    /// Range `[low, high]` of the stoppage time, s.
    pub stoppage_time_s: [f64; 2],
}

/// Table 6: measured bleeding rate after 24 h (mean of 3 replicates).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BleedingMeasurement {
    /// Case name.
    pub case: String,
    /// Mean bleeding rate, percent of the initial specimen volume.
    pub bleeding_rate_percent: f64,
    /// Standard deviation of the bleeding rate, percentage points.
    pub std_percent: f64,
}

/// Table 7: the paper's simulated bleeding rates.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BleedingSimulated {
    /// Case name.
    pub case: String,
    /// Bleeding rate with time-dependent viscosity, percent.
    #[serde(rename = "time_dependent")]
    pub time_dependent_percent: f64,
    /// Bleeding rate with constant viscosity, percent.
    #[serde(rename = "constant_viscosity")]
    pub constant_viscosity_percent: f64,
}

/// Table 8: rheological parameters found by the paper's inverse analysis.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RheologyInverse {
    /// Case name.
    pub case: String,
    /// Ages since mixing, min.
    pub age_min: Vec<f64>,
    /// Bingham yield stress at each age, Pa.
    pub yield_stress_pa: Vec<f64>,
    /// Plastic viscosity at each age, Pa·s.
    pub plastic_viscosity_pa_s: Vec<f64>,
    /// Critical shear rate of the bi-viscosity model, 1/s.
    pub critical_shear_rate_per_s: f64,
}

impl RheologyInverse {
    /// First and last age of the table (min).
    pub fn age_range_min(&self) -> (f64, f64) {
        (self.age_min[0], self.age_min[self.age_min.len() - 1])
    }
}

/// A Bingham parameter pair of Table 8 (looked up or interpolated).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct BinghamPoint {
    /// Yield stress, Pa.
    pub yield_stress_pa: f64,
    /// Plastic viscosity, Pa·s.
    pub plastic_viscosity_pa_s: f64,
}

/// Errors of the paper-data look-ups.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PaperError {
    /// The case is not one of the paper's.
    #[error("unknown case '{case}' (built-in: {known})")]
    UnknownCase {
        /// The name asked for.
        case: String,
        /// The paper's case names, comma separated.
        known: String,
    },
    /// The age lies outside Table 8's ages of the case.
    #[error("--age {age_min} min is outside the data of {case} ({first_min}-{last_min} min)")]
    AgeOutsideTable8 {
        /// Case.
        case: String,
        /// The age asked for (min).
        age_min: f64,
        /// First age of Table 8 (min).
        first_min: f64,
        /// Last age of Table 8 (min).
        last_min: f64,
    },
    /// Table 8 does not form a valid rheology source.
    #[error(transparent)]
    Source(#[from] crate::rheology::SourceError),
}

/// The paper's fit of Eq. 8, `F(t) = F_inf + (F0 − F_inf)·exp(−alpha·t^b)`,
/// t in min. (Known to be inconsistent with the measurements; see
/// [`PaperData::inconsistencies`].)
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Eq8Fit {
    /// Rate constant, min^(−b).
    pub alpha: f64,
    /// Exponent, –.
    pub b: f64,
}

/// The paper's fit of Eq. 9, `τy(t) = τy0 + Δτy·(1 − exp(−(t/τ)^β))`, t in min.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Eq9Fit {
    /// Characteristic time τ, min.
    pub tau_min: f64,
    /// Stretching exponent β, –.
    pub beta: f64,
}

impl PaperData {
    /// Parses paper data from TOML text in the schema of the built-in file.
    pub fn from_toml_str(text: &str) -> Result<Self, toml::de::Error> {
        toml::from_str(text)
    }

    /// The names of the paper's cases, in Table 1 order.
    pub fn case_names(&self) -> Vec<&str> {
        self.mixes.iter().map(|m| m.case.as_str()).collect()
    }

    /// Table 1 row of `case` (ASCII case ignored).
    pub fn mix(&self, case: &str) -> Option<&PaperMix> {
        self.mixes
            .iter()
            .find(|m| m.case.eq_ignore_ascii_case(case))
    }

    /// Flow measurements of `case` (ASCII case ignored), in file order.
    pub fn flow_measurements_for<'a>(
        &'a self,
        case: &'a str,
    ) -> impl Iterator<Item = &'a FlowMeasurement> + 'a {
        self.flow_measurements
            .iter()
            .filter(move |m| m.case.eq_ignore_ascii_case(case))
    }

    /// Table 6 bleeding measurement of `case` (ASCII case ignored).
    pub fn bleeding_measurement(&self, case: &str) -> Option<&BleedingMeasurement> {
        self.bleeding_measurements
            .iter()
            .find(|m| m.case.eq_ignore_ascii_case(case))
    }

    /// Table 8 inverse-analysis parameters of `case` (ASCII case ignored).
    pub fn rheology_inverse_for(&self, case: &str) -> Option<&RheologyInverse> {
        self.rheology_inverse
            .iter()
            .find(|m| m.case.eq_ignore_ascii_case(case))
    }

    /// Table 8 value of `case` at `age_min` (min), if the paper lists that age
    /// (within 1e-9 min).
    pub fn table8_at(&self, case: &str, age_min: f64) -> Option<BinghamPoint> {
        let inv = self.rheology_inverse_for(case)?;
        let i = inv
            .age_min
            .iter()
            .position(|a| (a - age_min).abs() < 1e-9)?;
        Some(BinghamPoint {
            yield_stress_pa: inv.yield_stress_pa[i],
            plastic_viscosity_pa_s: inv.plastic_viscosity_pa_s[i],
        })
    }

    /// Table 8 of `case` interpolated linearly in age (min), within its ages (`None`
    /// outside them or for an unknown case).
    pub fn table8_interp(&self, case: &str, age_min: f64) -> Option<BinghamPoint> {
        let inv = self.rheology_inverse_for(case)?;
        let a = &inv.age_min;
        if age_min < a[0] || age_min > a[a.len() - 1] {
            return None;
        }
        let k = a.windows(2).position(|w| age_min <= w[1]).unwrap_or(0);
        let w = (age_min - a[k]) / (a[k + 1] - a[k]);
        let lerp = |v: &[f64]| v[k] + w * (v[k + 1] - v[k]);
        Some(BinghamPoint {
            yield_stress_pa: lerp(&inv.yield_stress_pa),
            plastic_viscosity_pa_s: lerp(&inv.plastic_viscosity_pa_s),
        })
    }

    /// Bingham rheology of `case` at `age_min` (min) from Table 8: linear in age
    /// between its ages (interpolated on ages in seconds, as the rheology sources do),
    /// with Table 8's critical shear rate. Errors for an unknown case or an age outside
    /// the table.
    pub fn table8_rheology_at(
        &self,
        case: &str,
        age_min: f64,
    ) -> Result<crate::rheology::RheologyParams, PaperError> {
        use crate::rheology::{AgeingSource, PiecewiseLinearSource, RheologyParams};
        let inv = self
            .rheology_inverse_for(case)
            .ok_or_else(|| PaperError::UnknownCase {
                case: case.to_string(),
                known: self.case_names().join(", "),
            })?;
        let (a0, a1) = inv.age_range_min();
        if !(age_min >= a0 && age_min <= a1) {
            return Err(PaperError::AgeOutsideTable8 {
                case: inv.case.clone(),
                age_min,
                first_min: a0,
                last_min: a1,
            });
        }
        let params: Vec<RheologyParams> = inv
            .yield_stress_pa
            .iter()
            .zip(&inv.plastic_viscosity_pa_s)
            .map(|(&t, &e)| RheologyParams::bingham(t, e, inv.critical_shear_rate_per_s))
            .collect();
        let ages: Vec<f64> = inv.age_min.iter().map(|m| m * 60.0).collect();
        let src = PiecewiseLinearSource::new(ages, params)?;
        Ok(src.params_at(age_min * 60.0))
    }

    /// The paper's Eq. 8 fit of `case` (ASCII case ignored).
    pub fn eq8_fit_for(&self, case: &str) -> Option<Eq8Fit> {
        self.eq8_flow_decay_fit
            .iter()
            .find(|(k, _)| k.eq_ignore_ascii_case(case))
            .map(|(_, v)| *v)
    }

    /// The paper's Eq. 9 fit of `case` (ASCII case ignored).
    pub fn eq9_fit_for(&self, case: &str) -> Option<Eq9Fit> {
        self.eq9_kww_fit
            .iter()
            .find(|(k, _)| k.eq_ignore_ascii_case(case))
            .map(|(_, v)| *v)
    }

    /// Flow measurements of `case` sorted by age: (age min, spread mm).
    pub fn flow_points_sorted(&self, case: &str) -> Vec<(f64, f64)> {
        let mut flow: Vec<(f64, f64)> = self
            .flow_measurements_for(case)
            .map(|m| (m.age_min, m.spread_mm))
            .collect();
        flow.sort_by(|a, b| a.0.total_cmp(&b.0));
        flow
    }
}

/// The built-in paper data, parsed on first call.
///
/// # Panics
///
/// Never in practice: the embedded file is fixed at compile time and the
/// tests parse it; a parse failure would be a build defect and panics with
/// the TOML error.
pub fn paper() -> &'static PaperData {
    static PAPER: OnceLock<PaperData> = OnceLock::new();
    PAPER.get_or_init(|| {
        PaperData::from_toml_str(PAPER_DATA_TOML)
            .unwrap_or_else(|e| panic!("built-in paper-data.toml does not parse: {e}"))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn built_in_file_parses() {
        PaperData::from_toml_str(PAPER_DATA_TOML).unwrap();
    }

    #[test]
    #[allow(clippy::approx_constant)] // 3.14 is the cement's specific gravity, not π
    fn materials() {
        let m = &paper().materials;
        assert!(close(m.cement_specific_gravity, 3.14));
        assert!(close(m.bentonite_specific_gravity, 2.60));
        assert!(close(m.accelerator_specific_gravity, 2.30));
        assert!(close(m.water_specific_gravity, 1.00));
    }

    #[test]
    fn table1_mixes() {
        let p = paper();
        assert_eq!(p.case_names(), ["Case-1", "Case-2"]);
        let c1 = p.mix("case-1").unwrap();
        assert!(close(c1.cement_kg_m3, 250.0));
        assert!(close(c1.bentonite_kg_m3, 25.0));
        assert!(close(c1.accelerator_kg_m3, 5.0));
        assert!(close(c1.water_kg_m3, 908.85));
        assert!(close(c1.water_cement_ratio, 3.64));
        let c2 = p.mix("CASE-2").unwrap();
        assert!(close(c2.cement_kg_m3, 250.0));
        assert!(close(c2.bentonite_kg_m3, 25.0));
        assert!(close(c2.accelerator_kg_m3, 10.0));
        assert!(close(c2.water_kg_m3, 906.65));
        assert!(close(c2.water_cement_ratio, 3.63));
        assert!(p.mix("Case-3").is_none());
    }

    #[test]
    fn flow_model_table2() {
        let f = &paper().flow_model;
        assert_eq!(f.mixture_density_for("case-1"), Some(1191.0));
        assert_eq!(f.mixture_density_for("Case-2"), Some(1191.0));
        assert!(close(f.cylinder_inner_diameter_m(), 0.080));
        assert!(close(f.cylinder_height_m(), 0.080));
        assert!(close(f.particle_diameter_m(), 0.002));
        assert!(close(f.critical_shear_rate_per_s, 0.05));
    }

    #[test]
    fn bleeding_model_tables3_4() {
        let b = &paper().bleeding_model;
        let v = b.volume_fraction_percent;
        assert!(close(v.water, 91.04));
        assert!(close(v.cement, 7.99));
        assert!(close(v.bentonite, 0.97));
        assert!(close(v.water + v.cement + v.bentonite, 100.0));
        let d = b.particle_density_kg_m3;
        assert!(close(d.water, 1000.0));
        assert!(close(d.cement, 2849.0));
        assert!(close(d.bentonite, 1093.0));
        assert!(close(b.column_diameter_m(), 0.050));
        assert!(close(b.fill_height_m(), 0.200));
        assert!(close(b.particle_diameter_m(), 0.001));
        assert!(close(b.duration_s(), 86_400.0));
        assert!(close(b.acceptance_limit_percent, 3.0));
    }

    #[test]
    fn measurements() {
        let p = paper();
        let c1: Vec<_> = p.flow_measurements_for("Case-1").collect();
        assert_eq!(c1.len(), 2);
        assert!(close(c1[0].age_s(), 0.0) && close(c1[0].spread_mm, 245.0));
        assert!(close(c1[1].age_s(), 3600.0) && close(c1[1].spread_m(), 0.215));
        let c2: Vec<_> = p.flow_measurements_for("case-2").collect();
        assert_eq!(c2.len(), 3);
        assert!(close(c2[2].spread_mm, 160.0));

        assert_eq!(p.stoppage.ages_min.len(), 7);
        assert_eq!(p.stoppage.stoppage_time_s, [0.3, 0.4]);

        let b1 = p.bleeding_measurement("Case-1").unwrap();
        assert!(close(b1.bleeding_rate_percent, 2.5) && close(b1.std_percent, 0.3));
        let b2 = p.bleeding_measurement("Case-2").unwrap();
        assert!(close(b2.bleeding_rate_percent, 1.5) && close(b2.std_percent, 0.2));

        assert_eq!(p.bleeding_simulated.len(), 2);
        assert!(close(
            p.bleeding_simulated[1].constant_viscosity_percent,
            4.46
        ));

        let r2 = p.rheology_inverse_for("Case-2").unwrap();
        assert_eq!(r2.age_min, [0.0, 30.0, 60.0]);
        assert_eq!(r2.yield_stress_pa, [2.0, 30.0, 170.0]);
        assert_eq!(r2.plastic_viscosity_pa_s, [0.18, 0.6, 2.0]);

        assert!(close(p.eq8_flow_decay_fit["Case-1"].alpha, 0.00012));
        assert!(close(p.eq9_kww_fit["Case-2"].tau_min, 41.3));
        for key in ["mixture_density", "eq8", "eq9", "yield_vs_spread"] {
            assert!(p.inconsistencies.contains_key(key), "{key}");
        }
    }

    #[test]
    fn table8_lookup_and_interpolation() {
        let p = paper();
        let at = p.table8_at("Case-2", 30.0).unwrap();
        assert_eq!((at.yield_stress_pa, at.plastic_viscosity_pa_s), (30.0, 0.6));
        assert_eq!(p.table8_at("Case-2", 50.0), None);
        assert_eq!(p.table8_at("Case-3", 0.0), None);
        // Halfway between 30 min (30 Pa, 0.6 Pa·s) and 60 min (170 Pa, 2.0 Pa·s).
        let i = p.table8_interp("Case-2", 45.0).unwrap();
        assert!((i.yield_stress_pa - 100.0).abs() < 1e-9);
        assert!((i.plastic_viscosity_pa_s - 1.3).abs() < 1e-9);
        assert_eq!(p.table8_interp("Case-2", 61.0), None);
        let r = p.table8_rheology_at("case-2", 45.0).unwrap();
        assert!((r.yield_stress_pa - 100.0).abs() < 1e-9);
        assert!((r.plastic_viscosity_pa_s - 1.3).abs() < 1e-9);
        assert_eq!(r.critical_shear_rate_per_s, 0.05);
        let e = p
            .table8_rheology_at("Case-2", 70.0)
            .unwrap_err()
            .to_string();
        assert_eq!(e, "--age 70 min is outside the data of Case-2 (0-60 min)");
        assert!(matches!(
            p.table8_rheology_at("Case-9", 0.0),
            Err(PaperError::UnknownCase { .. })
        ));
        assert_eq!(p.eq9_fit_for("CASE-2").unwrap().tau_min, 41.3);
        assert_eq!(p.eq8_fit_for("Case-1").unwrap().alpha, 0.00012);
        assert_eq!(
            p.flow_points_sorted("Case-1"),
            [(0.0, 245.0), (60.0, 215.0)]
        );
    }

    #[test]
    fn unknown_key_in_fixed_table_is_refused() {
        let text = PAPER_DATA_TOML.replace(
            "water_specific_gravity = 1.00",
            "water_specific_gravity = 1.00\nair_specific_gravity = 0.0",
        );
        let err = PaperData::from_toml_str(&text).unwrap_err().to_string();
        assert!(err.contains("air_specific_gravity"), "{err}");
    }
}
