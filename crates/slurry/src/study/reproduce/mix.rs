//! Stage 1 of `reproduce`: the mix design of the paper's cases (Tables 1 and 2).

use crate::mix::{paper_case, MixError};
use crate::paper::paper;
use serde::Serialize;

/// Volume fractions of a mix (percent of the slurry volume).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VolumeFractions {
    /// Water.
    pub water: f64,
    /// Cement.
    pub cement: f64,
    /// Bentonite.
    pub bentonite: f64,
    /// Accelerator.
    pub accelerator: f64,
}

/// One case's mix design against Tables 1 and 2.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MixRow {
    /// Case name.
    pub case: String,
    /// Cement content (kg/m³).
    pub cement_kg_m3: f64,
    /// Bentonite content (kg/m³).
    pub bentonite_kg_m3: f64,
    /// Accelerator content (kg/m³).
    pub accelerator_kg_m3: f64,
    /// Water content (kg/m³).
    pub water_kg_m3: f64,
    /// Our mix-design density (kg/m³).
    pub density_kg_m3: f64,
    /// Table 2's density (kg/m³).
    pub paper_table2_density_kg_m3: Option<f64>,
    /// Ours − Table 2 (kg/m³).
    pub density_difference_kg_m3: Option<f64>,
    /// Our water–cement ratio.
    pub water_cement_ratio: Option<f64>,
    /// The paper's stated water–cement ratio.
    pub paper_water_cement_ratio: f64,
    /// Volume fractions (%).
    pub volume_fraction_percent: VolumeFractions,
    /// Volume closure error of the design (%).
    pub closure_error_percent: f64,
}

/// The mix design of each of `cases`.
pub fn mix_rows(cases: &[String]) -> Result<Vec<MixRow>, MixError> {
    let p = paper();
    let mut rows = Vec::new();
    for c in cases {
        let m = paper_case(c)?;
        let d = m.design();
        let pm = p.mix(c).ok_or_else(|| MixError::UnknownCase {
            name: c.clone(),
            valid: p.case_names().join(", "),
        })?;
        let t2 = p.flow_model.mixture_density_for(c);
        rows.push(MixRow {
            case: c.clone(),
            cement_kg_m3: m.cement_kg_m3,
            bentonite_kg_m3: m.bentonite_kg_m3,
            accelerator_kg_m3: m.accelerator_kg_m3,
            water_kg_m3: m.water_kg_m3,
            density_kg_m3: d.density_kg_m3,
            paper_table2_density_kg_m3: t2,
            density_difference_kg_m3: t2.map(|t| d.density_kg_m3 - t),
            water_cement_ratio: d.water_cement_ratio,
            paper_water_cement_ratio: pm.water_cement_ratio,
            volume_fraction_percent: VolumeFractions {
                water: d.water_volume_fraction_percent,
                cement: d.cement_volume_fraction_percent,
                bentonite: d.bentonite_volume_fraction_percent,
                accelerator: d.accelerator_volume_fraction_percent,
            },
            closure_error_percent: d.closure_error_percent,
        });
    }
    Ok(rows)
}
