//! Mix design: from a recipe in kg per m³ of slurry to volumes, density and
//! ratios.
//!
//! A [`Mix`] lists the unit contents of the four constituents (cement,
//! bentonite, hydration accelerator, water) in kg per m³ of slurry, as in the
//! paper's Table 1, with their specific gravities. [`Mix::design`] computes
//! the [`MixDesign`]:
//!
//! * the absolute volume of each component, `V = m / (SG · 1000 kg/m³)`, in
//!   m³ per m³ of slurry, and their sum;
//! * the closure error `(1 − ΣV) · 100 %` of the recipe (positive: the
//!   recipe leaves part of the nominal cubic metre unfilled, i.e. air or a
//!   missing component; negative: it overfills it, usually from rounding);
//! * the air-free mix density `Σm / ΣV` and the nominal mass `Σm` per m³;
//! * the water–cement and bentonite–water mass ratios;
//! * the volume fractions of all four components (relative to `ΣV`) and the
//!   paper's "Table 3 convention": water/cement/bentonite only, with the
//!   accelerator left out and the three renormalised to 100 %.
//!
//! ## The paper's 1191 kg/m³ (Table 2)
//!
//! Table 2 gives 1191 kg/m³ as the mixture density of *both* cases and says
//! it was "calculated from the mixing proportions". With the Table 1 masses
//! and the Section 3.1 specific gravities this module finds:
//!
//! | convention                                   | Case-1  | Case-2  |
//! |----------------------------------------------|---------|---------|
//! | air-free `Σm/ΣV` ([`MixDesign::density_kg_m3`]) | 1188.54 | 1191.37 |
//! | nominal `Σm` per m³ ([`MixDesign::nominal_mass_kg_m3`]) | 1188.85 | 1191.65 |
//! | accelerator mass counted, its volume ignored | 1191.13 | 1196.58 |
//! | accelerator left out entirely                | 1186.12 | 1186.53 |
//!
//! 1191 is Case-2's air-free density rounded (or its nominal mass truncated).
//! No single convention gives 1191 for both cases: the only one that gives
//! 1191 for Case-1 (accelerator treated as dissolved, with no volume of its
//! own) gives 1197 for Case-2. The most likely reading is that Case-2's value
//! was used for both cases. Computed consistently, Case-1 is 1188.5 kg/m³,
//! 2.5 kg/m³ (0.21 %) below the paper's figure; Case-2 is 0.37 kg/m³
//! (0.03 %) above it. This crate reports the computed values and does not
//! substitute 1191.
//!
//! ## TOML
//!
//! A user mix is a TOML table with the field names of [`Mix`]; unknown keys
//! are refused, naming the key:
//!
//! ```toml
//! name = "lean mix"
//! cement_kg_m3 = 200.0
//! bentonite_kg_m3 = 30.0      # optional, default 0
//! accelerator_kg_m3 = 0.0     # optional, default 0
//! water_kg_m3 = 925.0
//!
//! [specific_gravity]          # optional, each entry defaults to the paper's
//! cement = 3.15
//! ```

use crate::paper::{paper, Materials, PaperMix};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Density of water that specific gravities are relative to, kg/m³.
pub const REFERENCE_WATER_DENSITY_KG_M3: f64 = 1000.0;

/// Smallest specific gravity accepted (exclusive), –.
pub const SPECIFIC_GRAVITY_MIN: f64 = 0.5;

/// Largest specific gravity accepted (exclusive), –.
pub const SPECIFIC_GRAVITY_MAX: f64 = 10.0;

/// Specific gravities of the four constituents, dimensionless (density
/// relative to [`REFERENCE_WATER_DENSITY_KG_M3`]).
///
/// Each must be finite and in the open interval
/// ([`SPECIFIC_GRAVITY_MIN`], [`SPECIFIC_GRAVITY_MAX`]). In TOML every entry
/// is optional and defaults to the paper's value (Section 3.1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SpecificGravities {
    /// Cement specific gravity, –. Default 3.14 (OPC, JIS R 5210 Type I).
    pub cement: f64,
    /// Bentonite specific gravity, –. Default 2.60.
    pub bentonite: f64,
    /// Hydration accelerator specific gravity, –. Default 2.30 ("EH").
    pub accelerator: f64,
    /// Water specific gravity, –. Default 1.00.
    pub water: f64,
}

impl From<Materials> for SpecificGravities {
    fn from(m: Materials) -> Self {
        Self {
            cement: m.cement_specific_gravity,
            bentonite: m.bentonite_specific_gravity,
            accelerator: m.accelerator_specific_gravity,
            water: m.water_specific_gravity,
        }
    }
}

impl Default for SpecificGravities {
    /// The paper's specific gravities (Section 3.1): 3.14, 2.60, 2.30, 1.00.
    fn default() -> Self {
        paper().materials.into()
    }
}

fn default_name() -> String {
    "user mix".to_owned()
}

/// A slurry recipe: unit contents in kg per m³ of slurry, as in Table 1.
///
/// [`Mix::default`] is the paper's Case-1. Loaded from TOML
/// ([`Mix::from_toml_str`], [`Mix::from_toml_file`]) unknown keys are refused
/// and the mix is validated ([`Mix::validate`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mix {
    /// Name of the mix, free text, used in reports. Default `"Case-1"`;
    /// optional in TOML, where it defaults to `"user mix"`.
    #[serde(default = "default_name")]
    pub name: String,
    /// Cement content, kg per m³ of slurry. Default 250 (Case-1); required in
    /// TOML. Allowed: finite, 0 ≤ value ≤ 1000 × cement specific gravity.
    pub cement_kg_m3: f64,
    /// Bentonite content, kg per m³ of slurry. Default 25 (Case-1); 0 if
    /// omitted in TOML. Allowed: finite, 0 ≤ value ≤ 1000 × its specific
    /// gravity.
    #[serde(default)]
    pub bentonite_kg_m3: f64,
    /// Hydration accelerator content, kg per m³ of slurry. Default 5
    /// (Case-1); 0 if omitted in TOML. Allowed: finite, 0 ≤ value ≤ 1000 ×
    /// its specific gravity.
    #[serde(default)]
    pub accelerator_kg_m3: f64,
    /// Water content, kg per m³ of slurry. Default 908.85 (Case-1); required
    /// in TOML. Allowed: finite, 0 ≤ value ≤ 1000 × water specific gravity.
    pub water_kg_m3: f64,
    /// Specific gravities of the constituents, –. Default (and for every
    /// entry omitted in TOML): the paper's 3.14 / 2.60 / 2.30 / 1.00.
    #[serde(default)]
    pub specific_gravity: SpecificGravities,
}

impl Default for Mix {
    /// The paper's Case-1 (Table 1).
    fn default() -> Self {
        paper_case("Case-1").expect("the built-in paper data has Case-1")
    }
}

/// Why a mix was refused or could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum MixError {
    /// A unit content is negative, not finite, or larger than one cubic metre
    /// of the pure component per cubic metre of slurry.
    #[error(
        "{field} = {value} kg/m³ is out of range: allowed is a finite number in \
         [0, {max_kg_m3}] kg/m³ (at most 1000 × its specific gravity, i.e. 1 m³ \
         of the pure component per m³ of slurry)"
    )]
    ContentOutOfRange {
        /// Name of the offending field, e.g. `"water_kg_m3"`.
        field: &'static str,
        /// The value given, kg/m³.
        value: f64,
        /// Upper end of the allowed range, kg/m³.
        max_kg_m3: f64,
    },
    /// A specific gravity is not finite or outside the allowed open interval.
    #[error(
        "{field} = {value} is out of range: allowed is a finite number in the open \
         interval ({min}, {max})"
    )]
    SpecificGravityOutOfRange {
        /// Name of the offending field, e.g. `"specific_gravity.cement"`.
        field: &'static str,
        /// The value given, –.
        value: f64,
        /// Lower end of the allowed interval (exclusive), –.
        min: f64,
        /// Upper end of the allowed interval (exclusive), –.
        max: f64,
    },
    /// All four unit contents are zero.
    #[error(
        "mix `{name}` is empty: cement_kg_m3, bentonite_kg_m3, accelerator_kg_m3 \
         and water_kg_m3 are all zero"
    )]
    Empty {
        /// Name of the mix.
        name: String,
    },
    /// [`paper_case`] was given a name the paper does not use.
    #[error("unknown paper case `{name}`; valid names are: {valid} (ASCII case ignored)")]
    UnknownCase {
        /// The name given.
        name: String,
        /// The valid names, comma separated.
        valid: String,
    },
    /// The TOML text is malformed, has an unknown key or a missing one.
    #[error("invalid mix TOML: {0}")]
    Toml(#[from] toml::de::Error),
    /// The mix could not be written as TOML.
    #[error("cannot write mix as TOML: {0}")]
    TomlWrite(#[from] toml::ser::Error),
    /// A mix file could not be read.
    #[error("cannot read mix file {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A mix file was read but its contents were refused.
    #[error("mix file {}: {source}", path.display())]
    InFile {
        /// The file.
        path: PathBuf,
        /// What was wrong with its contents.
        #[source]
        source: Box<MixError>,
    },
}

/// The paper's mix `name` (`"Case-1"` or `"Case-2"`, ASCII case ignored),
/// with the paper's specific gravities.
pub fn paper_case(name: &str) -> Result<Mix, MixError> {
    let p = paper();
    p.mix(name)
        .map(|m| Mix::from_paper(m, p.materials))
        .ok_or_else(|| MixError::UnknownCase {
            name: name.to_owned(),
            valid: p.case_names().join(", "),
        })
}

impl Mix {
    /// A mix from a Table 1 row and the paper's materials.
    pub fn from_paper(row: &PaperMix, materials: Materials) -> Self {
        Self {
            name: row.case.clone(),
            cement_kg_m3: row.cement_kg_m3,
            bentonite_kg_m3: row.bentonite_kg_m3,
            accelerator_kg_m3: row.accelerator_kg_m3,
            water_kg_m3: row.water_kg_m3,
            specific_gravity: materials.into(),
        }
    }

    /// Parses a mix from TOML text and validates it.
    pub fn from_toml_str(text: &str) -> Result<Self, MixError> {
        let mix: Self = toml::from_str(text)?;
        mix.validate()?;
        Ok(mix)
    }

    /// Reads a mix from a TOML file and validates it.
    pub fn from_toml_file(path: impl AsRef<Path>) -> Result<Self, MixError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| MixError::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::from_toml_str(&text).map_err(|e| MixError::InFile {
            path: path.to_owned(),
            source: Box::new(e),
        })
    }

    /// The mix as TOML text, readable by [`Mix::from_toml_str`].
    pub fn to_toml_string(&self) -> Result<String, MixError> {
        Ok(toml::to_string(self)?)
    }

    /// Checks that the mix is physically meaningful.
    ///
    /// Refused: a specific gravity that is not finite or outside
    /// ([`SPECIFIC_GRAVITY_MIN`], [`SPECIFIC_GRAVITY_MAX`]); a unit content
    /// that is not finite, negative, or above 1000 × its specific gravity
    /// kg/m³; a mix whose four contents are all zero. The first problem
    /// found is reported, naming the field and the allowed range.
    pub fn validate(&self) -> Result<(), MixError> {
        let sg = &self.specific_gravity;
        for (field, value) in [
            ("specific_gravity.cement", sg.cement),
            ("specific_gravity.bentonite", sg.bentonite),
            ("specific_gravity.accelerator", sg.accelerator),
            ("specific_gravity.water", sg.water),
        ] {
            if !(value.is_finite() && value > SPECIFIC_GRAVITY_MIN && value < SPECIFIC_GRAVITY_MAX)
            {
                return Err(MixError::SpecificGravityOutOfRange {
                    field,
                    value,
                    min: SPECIFIC_GRAVITY_MIN,
                    max: SPECIFIC_GRAVITY_MAX,
                });
            }
        }
        for (field, value, sg) in self.contents() {
            let max_kg_m3 = sg * REFERENCE_WATER_DENSITY_KG_M3;
            if !(value.is_finite() && (0.0..=max_kg_m3).contains(&value)) {
                return Err(MixError::ContentOutOfRange {
                    field,
                    value,
                    max_kg_m3,
                });
            }
        }
        if self.contents().iter().all(|&(_, value, _)| value == 0.0) {
            return Err(MixError::Empty {
                name: self.name.clone(),
            });
        }
        Ok(())
    }

    /// `(field name, content in kg/m³, specific gravity)` of the four
    /// constituents.
    fn contents(&self) -> [(&'static str, f64, f64); 4] {
        let sg = &self.specific_gravity;
        [
            ("cement_kg_m3", self.cement_kg_m3, sg.cement),
            ("bentonite_kg_m3", self.bentonite_kg_m3, sg.bentonite),
            ("accelerator_kg_m3", self.accelerator_kg_m3, sg.accelerator),
            ("water_kg_m3", self.water_kg_m3, sg.water),
        ]
    }

    /// Computes volumes, density, ratios and volume fractions.
    ///
    /// Meant for a mix that passes [`Mix::validate`]; for one that does not,
    /// some results may be infinite or NaN.
    pub fn design(&self) -> MixDesign {
        let sg = &self.specific_gravity;
        let volume = |mass_kg_m3: f64, sg: f64| mass_kg_m3 / (sg * REFERENCE_WATER_DENSITY_KG_M3);
        let v_cement = volume(self.cement_kg_m3, sg.cement);
        let v_bentonite = volume(self.bentonite_kg_m3, sg.bentonite);
        let v_accelerator = volume(self.accelerator_kg_m3, sg.accelerator);
        let v_water = volume(self.water_kg_m3, sg.water);
        let v_total = v_cement + v_bentonite + v_accelerator + v_water;
        let nominal_mass =
            self.cement_kg_m3 + self.bentonite_kg_m3 + self.accelerator_kg_m3 + self.water_kg_m3;
        let ratio = |num: f64, den: f64| (den > 0.0).then(|| num / den);
        let percent_of = |v: f64, total: f64| 100.0 * v / total;

        let v_table3 = v_water + v_cement + v_bentonite;
        let table3_convention = (v_table3 > 0.0).then(|| Table3Fractions {
            water_volume_fraction_percent: percent_of(v_water, v_table3),
            cement_volume_fraction_percent: percent_of(v_cement, v_table3),
            bentonite_volume_fraction_percent: percent_of(v_bentonite, v_table3),
        });

        MixDesign {
            mix: self.clone(),
            cement_volume_m3_per_m3: v_cement,
            bentonite_volume_m3_per_m3: v_bentonite,
            accelerator_volume_m3_per_m3: v_accelerator,
            water_volume_m3_per_m3: v_water,
            total_volume_m3_per_m3: v_total,
            closure_error_percent: 100.0 * (1.0 - v_total),
            nominal_mass_kg_m3: nominal_mass,
            density_kg_m3: nominal_mass / v_total,
            water_cement_ratio: ratio(self.water_kg_m3, self.cement_kg_m3),
            bentonite_water_ratio: ratio(self.bentonite_kg_m3, self.water_kg_m3),
            water_volume_fraction_percent: percent_of(v_water, v_total),
            cement_volume_fraction_percent: percent_of(v_cement, v_total),
            bentonite_volume_fraction_percent: percent_of(v_bentonite, v_total),
            accelerator_volume_fraction_percent: percent_of(v_accelerator, v_total),
            table3_convention,
        }
    }
}

/// Volume fractions in the paper's Table 3 convention: water, cement and
/// bentonite only, the accelerator left out, renormalised to 100 %.
///
/// This is how the paper seeds its three-particle-type bleeding model; its
/// Table 3 (91.04 / 7.99 / 0.97 %) is Case-2 in this convention.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Table3Fractions {
    /// Water, percent of water + cement + bentonite volume.
    pub water_volume_fraction_percent: f64,
    /// Cement, percent of water + cement + bentonite volume.
    pub cement_volume_fraction_percent: f64,
    /// Bentonite, percent of water + cement + bentonite volume.
    pub bentonite_volume_fraction_percent: f64,
}

/// The result of [`Mix::design`]. Serializes to JSON with the units in the
/// key names.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MixDesign {
    /// The mix this design was computed from.
    pub mix: Mix,
    /// Absolute volume of the cement, m³ per m³ of slurry: `m / (SG · 1000)`.
    pub cement_volume_m3_per_m3: f64,
    /// Absolute volume of the bentonite, m³ per m³ of slurry.
    pub bentonite_volume_m3_per_m3: f64,
    /// Absolute volume of the accelerator, m³ per m³ of slurry.
    pub accelerator_volume_m3_per_m3: f64,
    /// Absolute volume of the water, m³ per m³ of slurry.
    pub water_volume_m3_per_m3: f64,
    /// Sum of the four absolute volumes (solids + water), m³ per m³ of
    /// slurry. 1 for a recipe that exactly fills its cubic metre.
    pub total_volume_m3_per_m3: f64,
    /// Closure error `(1 − total volume) · 100`, percent of the nominal m³.
    /// Positive: that share of the cubic metre is unfilled (air, or a
    /// component missing from the recipe); negative: the components overfill
    /// it (in the paper's mixes, by 0.02–0.03 % from rounding).
    pub closure_error_percent: f64,
    /// Sum of the four unit contents, kg per nominal m³ of slurry (the
    /// density if the recipe closed exactly).
    pub nominal_mass_kg_m3: f64,
    /// Air-free mix density `Σ mass / Σ volume`, kg/m³: the density of the
    /// slurry the recipe actually makes. Case-1 1188.54, Case-2 1191.37; the
    /// paper's Table 2 says 1191 for both (see the [module docs](self)).
    pub density_kg_m3: f64,
    /// Water–cement mass ratio, –. `None` (JSON `null`) if there is no cement.
    pub water_cement_ratio: Option<f64>,
    /// Bentonite–water mass ratio, –. `None` (JSON `null`) if there is no
    /// water.
    pub bentonite_water_ratio: Option<f64>,
    /// Water volume, percent of the total volume.
    pub water_volume_fraction_percent: f64,
    /// Cement volume, percent of the total volume.
    pub cement_volume_fraction_percent: f64,
    /// Bentonite volume, percent of the total volume.
    pub bentonite_volume_fraction_percent: f64,
    /// Accelerator volume, percent of the total volume.
    pub accelerator_volume_fraction_percent: f64,
    /// Volume fractions with the accelerator left out (the paper's Table 3
    /// convention). `None` (JSON `null`) if water, cement and bentonite are
    /// all zero.
    pub table3_convention: Option<Table3Fractions>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn case(name: &str) -> MixDesign {
        paper_case(name).unwrap().design()
    }

    fn assert_close(actual: f64, expected: f64, tol: f64, what: &str) {
        assert!(
            (actual - expected).abs() <= tol,
            "{what}: {actual} differs from {expected} by more than {tol}"
        );
    }

    #[test]
    #[allow(clippy::approx_constant)] // 3.14 is the cement's specific gravity, not π
    fn default_is_case1_and_valid() {
        let m = Mix::default();
        assert_eq!(m, paper_case("Case-1").unwrap());
        assert_eq!(m.name, "Case-1");
        assert_eq!(m.cement_kg_m3, 250.0);
        assert_eq!(m.water_kg_m3, 908.85);
        assert_eq!(m.specific_gravity.cement, 3.14);
        m.validate().unwrap();
        paper_case("Case-2").unwrap().validate().unwrap();
    }

    #[test]
    fn paper_case_names() {
        assert_eq!(paper_case("case-2").unwrap().accelerator_kg_m3, 10.0);
        assert_eq!(paper_case("CASE-1").unwrap().accelerator_kg_m3, 5.0);
        let err = paper_case("Case-3").unwrap_err();
        assert!(matches!(err, MixError::UnknownCase { .. }));
        let msg = err.to_string();
        assert!(
            msg.contains("Case-3") && msg.contains("Case-1, Case-2"),
            "{msg}"
        );
    }

    #[test]
    fn water_cement_ratio_matches_text() {
        // Text, Section 3.1: 3.64 (Case-1) and 3.63 (Case-2), rounded.
        assert_close(
            case("Case-1").water_cement_ratio.unwrap(),
            3.64,
            0.01,
            "w/c 1",
        );
        assert_close(
            case("Case-2").water_cement_ratio.unwrap(),
            3.63,
            0.01,
            "w/c 2",
        );
        assert_close(
            case("Case-1").water_cement_ratio.unwrap(),
            3.6354,
            1e-12,
            "w/c 1",
        );
        assert_close(
            case("Case-2").water_cement_ratio.unwrap(),
            3.6266,
            1e-12,
            "w/c 2",
        );
        assert_close(
            case("Case-1").bentonite_water_ratio.unwrap(),
            25.0 / 908.85,
            1e-15,
            "b/w",
        );
    }

    #[test]
    fn volumes_and_closure() {
        for (name, v_acc, v_water, closure) in [
            ("Case-1", 5.0 / 2300.0, 0.90885, -0.025_713),
            ("Case-2", 10.0 / 2300.0, 0.90665, -0.023_105),
        ] {
            let d = case(name);
            assert_close(d.cement_volume_m3_per_m3, 250.0 / 3140.0, 1e-15, "cement");
            assert_close(
                d.bentonite_volume_m3_per_m3,
                25.0 / 2600.0,
                1e-15,
                "bentonite",
            );
            assert_close(d.accelerator_volume_m3_per_m3, v_acc, 1e-15, "accelerator");
            assert_close(d.water_volume_m3_per_m3, v_water, 1e-15, "water");
            assert_close(d.closure_error_percent, closure, 1e-6, "closure");
            let sum = d.water_volume_fraction_percent
                + d.cement_volume_fraction_percent
                + d.bentonite_volume_fraction_percent
                + d.accelerator_volume_fraction_percent;
            assert_close(sum, 100.0, 1e-12, "fractions sum");
        }
        let d = case("Case-1");
        assert_close(d.water_volume_fraction_percent, 90.8616, 1e-4, "water %");
        assert_close(d.cement_volume_fraction_percent, 7.9597, 1e-4, "cement %");
        assert_close(
            d.bentonite_volume_fraction_percent,
            0.9613,
            1e-4,
            "bentonite %",
        );
        assert_close(
            d.accelerator_volume_fraction_percent,
            0.2173,
            1e-4,
            "accel %",
        );
    }

    /// Table 3 (91.04 / 7.99 / 0.97 %) is Case-2 with the accelerator left
    /// out: Case-2's values round to the paper's two decimals exactly (all
    /// within 0.005 points). Case-1 would also pass a 0.05-point tolerance
    /// (91.06 / 7.98 / 0.96) but rounds to different figures, so the 0.005
    /// check is what identifies Case-2. With the accelerator included,
    /// Case-2's water share is 90.64 %, which does not match.
    #[test]
    fn table3_is_case2_without_accelerator() {
        let paper_t3 = paper().bleeding_model.volume_fraction_percent;
        let t2 = case("Case-2").table3_convention.unwrap();
        for (actual, expected, what) in [
            (t2.water_volume_fraction_percent, paper_t3.water, "water"),
            (t2.cement_volume_fraction_percent, paper_t3.cement, "cement"),
            (
                t2.bentonite_volume_fraction_percent,
                paper_t3.bentonite,
                "bentonite",
            ),
        ] {
            assert_close(actual, expected, 0.05, what);
            assert_close(actual, expected, 0.005, what);
        }
        let t1 = case("Case-1").table3_convention.unwrap();
        assert_close(
            t1.water_volume_fraction_percent,
            91.0595,
            1e-4,
            "Case-1 water",
        );
        assert_close(
            t1.cement_volume_fraction_percent,
            7.9771,
            1e-4,
            "Case-1 cement",
        );
        assert_close(
            t1.bentonite_volume_fraction_percent,
            0.9634,
            1e-4,
            "Case-1 bent.",
        );
        assert!((t1.water_volume_fraction_percent - paper_t3.water).abs() > 0.005);
        assert!((case("Case-2").water_volume_fraction_percent - paper_t3.water).abs() > 0.3);
    }

    /// The paper's Table 2 gives 1191 kg/m³ for both cases. Computed
    /// consistently from Table 1 and Section 3.1, the air-free density is
    /// 1188.54 (Case-1, 2.46 kg/m³ = 0.21 % below 1191) and 1191.37 (Case-2,
    /// 0.37 kg/m³ above). 1191 is Case-2's value; for Case-1 it can only be
    /// reproduced by ignoring the accelerator's volume (1191.13), a
    /// convention that would give 1196.58 for Case-2. So no single convention
    /// yields 1191 for both; most likely Case-2's density was reused for
    /// Case-1. See the module documentation for the full table.
    #[test]
    fn density_vs_table2() {
        let table2 = paper().flow_model.mixture_density_for("Case-1").unwrap();
        assert_eq!(table2, 1191.0);
        let d1 = case("Case-1");
        let d2 = case("Case-2");
        assert_close(d1.density_kg_m3, 1188.5444, 1e-4, "Case-1 density");
        assert_close(d2.density_kg_m3, 1191.3747, 1e-4, "Case-2 density");
        assert_close(d1.nominal_mass_kg_m3, 1188.85, 1e-9, "Case-1 mass");
        assert_close(d2.nominal_mass_kg_m3, 1191.65, 1e-9, "Case-2 mass");
        // Size of the discrepancy against Table 2.
        assert_close(d1.density_kg_m3 - table2, -2.4556, 1e-4, "Case-1 gap");
        assert_close(d2.density_kg_m3 - table2, 0.3747, 1e-4, "Case-2 gap");
        assert_close(
            100.0 * (d1.density_kg_m3 / table2 - 1.0),
            -0.2062,
            1e-4,
            "gap %",
        );
        // Case-2 rounds to the paper's figure, Case-1 does not.
        assert_eq!(d2.density_kg_m3.round(), table2);
        assert_ne!(d1.density_kg_m3.round(), table2);
        // The alternative convention: accelerator mass counted, volume ignored.
        let no_acc_volume = |d: &MixDesign| {
            d.nominal_mass_kg_m3 / (d.total_volume_m3_per_m3 - d.accelerator_volume_m3_per_m3)
        };
        assert_close(no_acc_volume(&d1), 1191.1331, 1e-4, "Case-1 alt");
        assert_close(no_acc_volume(&d2), 1196.5760, 1e-4, "Case-2 alt");
    }

    #[test]
    fn negative_water_is_refused() {
        let mix = Mix {
            water_kg_m3: -1.0,
            ..Mix::default()
        };
        let err = mix.validate().unwrap_err();
        match &err {
            MixError::ContentOutOfRange {
                field,
                value,
                max_kg_m3,
            } => {
                assert_eq!(*field, "water_kg_m3");
                assert_eq!(*value, -1.0);
                assert_eq!(*max_kg_m3, 1000.0);
            }
            other => panic!("unexpected error {other:?}"),
        }
        let msg = err.to_string();
        assert!(
            msg.contains("water_kg_m3") && msg.contains("[0, 1000]"),
            "{msg}"
        );
    }

    #[test]
    fn non_finite_and_too_large_contents_are_refused() {
        for (mix, field) in [
            (
                Mix {
                    cement_kg_m3: f64::NAN,
                    ..Mix::default()
                },
                "cement_kg_m3",
            ),
            (
                Mix {
                    bentonite_kg_m3: f64::INFINITY,
                    ..Mix::default()
                },
                "bentonite_kg_m3",
            ),
            (
                Mix {
                    accelerator_kg_m3: 2300.1,
                    ..Mix::default()
                },
                "accelerator_kg_m3",
            ),
        ] {
            let msg = mix.validate().unwrap_err().to_string();
            assert!(msg.starts_with(field), "{msg}");
        }
    }

    #[test]
    fn all_zero_mix_is_refused() {
        let mix = Mix {
            name: "nothing".into(),
            cement_kg_m3: 0.0,
            bentonite_kg_m3: 0.0,
            accelerator_kg_m3: 0.0,
            water_kg_m3: 0.0,
            specific_gravity: SpecificGravities::default(),
        };
        let err = mix.validate().unwrap_err();
        assert!(matches!(err, MixError::Empty { ref name } if name == "nothing"));
        assert!(err.to_string().contains("all zero"));
        let err = Mix::from_toml_str("cement_kg_m3 = 0.0\nwater_kg_m3 = 0.0\n").unwrap_err();
        assert!(matches!(err, MixError::Empty { .. }), "{err}");
    }

    #[test]
    fn specific_gravity_range() {
        for (value, ok) in [
            (0.5, false),
            (0.51, true),
            (9.99, true),
            (10.0, false),
            (f64::NAN, false),
        ] {
            let mut mix = Mix::default();
            mix.specific_gravity.bentonite = value;
            match mix.validate() {
                Ok(()) => assert!(ok, "{value} accepted"),
                Err(e) => {
                    assert!(!ok, "{value} refused: {e}");
                    let msg = e.to_string();
                    assert!(msg.contains("specific_gravity.bentonite"), "{msg}");
                    assert!(msg.contains("(0.5, 10)"), "{msg}");
                }
            }
        }
    }

    #[test]
    fn toml_round_trip() {
        let text = r#"
            name = "lean mix"
            cement_kg_m3 = 200.0
            bentonite_kg_m3 = 30.0
            water_kg_m3 = 925.0

            [specific_gravity]
            cement = 3.15
        "#;
        let mix = Mix::from_toml_str(text).unwrap();
        assert_eq!(mix.name, "lean mix");
        assert_eq!(mix.accelerator_kg_m3, 0.0);
        assert_eq!(mix.specific_gravity.cement, 3.15);
        assert_eq!(mix.specific_gravity.bentonite, 2.60);
        let written = mix.to_toml_string().unwrap();
        assert_eq!(Mix::from_toml_str(&written).unwrap(), mix);
        let case2 = paper_case("Case-2").unwrap();
        assert_eq!(
            Mix::from_toml_str(&case2.to_toml_string().unwrap()).unwrap(),
            case2
        );
        let minimal = Mix::from_toml_str("cement_kg_m3 = 1.0\nwater_kg_m3 = 2.0").unwrap();
        assert_eq!(minimal.name, "user mix");
    }

    #[test]
    fn toml_file() {
        let dir = std::env::temp_dir().join(format!("slurry-mix-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("mix.toml");
        std::fs::write(&path, Mix::default().to_toml_string().unwrap()).unwrap();
        assert_eq!(Mix::from_toml_file(&path).unwrap(), Mix::default());
        std::fs::write(&path, "cement_kg_m3 = 1.0\nwater_kg_m3 = -2.0").unwrap();
        let msg = Mix::from_toml_file(&path).unwrap_err().to_string();
        assert!(
            msg.contains("mix.toml") && msg.contains("water_kg_m3"),
            "{msg}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
        let err = Mix::from_toml_file(dir.join("missing.toml")).unwrap_err();
        assert!(matches!(err, MixError::Io { .. }));
    }

    #[test]
    fn unknown_toml_field_is_named() {
        let err = Mix::from_toml_str("cement_kg_m3 = 250.0\nwater_kg_m3 = 900.0\nsand_kg_m3 = 5.0")
            .unwrap_err();
        assert!(matches!(err, MixError::Toml(_)));
        assert!(err.to_string().contains("sand_kg_m3"), "{err}");
        let err = Mix::from_toml_str(
            "cement_kg_m3 = 250.0\nwater_kg_m3 = 900.0\n[specific_gravity]\nsand = 2.65",
        )
        .unwrap_err();
        assert!(err.to_string().contains("sand"), "{err}");
        let err = Mix::from_toml_str("cement_kg_m3 = 250.0").unwrap_err();
        assert!(err.to_string().contains("water_kg_m3"), "{err}");
    }

    #[test]
    fn json_keys_carry_units() {
        let json = serde_json::to_value(case("Case-2")).unwrap();
        for key in [
            "density_kg_m3",
            "nominal_mass_kg_m3",
            "closure_error_percent",
            "total_volume_m3_per_m3",
            "water_volume_fraction_percent",
            "accelerator_volume_fraction_percent",
            "water_cement_ratio",
        ] {
            assert!(json.get(key).is_some(), "missing {key}");
        }
        assert_eq!(json["mix"]["name"], "Case-2");
        assert!(json["table3_convention"]["cement_volume_fraction_percent"].is_number());
    }

    #[test]
    fn ratios_without_cement_or_water() {
        let d = Mix {
            cement_kg_m3: 0.0,
            ..Mix::default()
        }
        .design();
        assert_eq!(d.water_cement_ratio, None);
        let d = Mix {
            name: "accelerator only".into(),
            cement_kg_m3: 0.0,
            bentonite_kg_m3: 0.0,
            accelerator_kg_m3: 10.0,
            water_kg_m3: 0.0,
            specific_gravity: SpecificGravities::default(),
        }
        .design();
        assert_eq!(d.bentonite_water_ratio, None);
        assert_eq!(d.table3_convention, None);
        assert_close(d.density_kg_m3, 2300.0, 1e-9, "pure accelerator");
    }
}
