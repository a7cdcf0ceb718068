//! A case model of the fast models from a mix and its measured spreads: the yield
//! stress of each spread by the analytic Roussel–Coussot inversion, linear in age.

use super::input::{Continuation, RheologyAssumptions, SpreadPoint};
use crate::bleed1d::{Bleed1dParams, CALIBRATED_SETTLING_DIAMETER_M};
use crate::bleeding_model::{BleedingModel, BleedingModelChoice};
use crate::consolidation::ConsolidationParams;
use crate::mix::Mix;
use crate::rheology::{PiecewiseLinearSource, RheologyParams};
use crate::study::fast_error::{invalid, FastStudyError};
use crate::uncertainty::{analytic_yield_stress_pa, CaseModel};

/// Step of the linear build-up after the last measurement (s).
const CONTINUATION_STEP_S: f64 = 600.0;

/// The bleeding model `choice` of `mix`'s composition (Table 3 convention volumes, its
/// specific gravities) with the model's built-in constant and default resolution.
pub fn bleeding_model_of(
    mix: &Mix,
    choice: BleedingModelChoice,
) -> Result<BleedingModel, FastStudyError> {
    let t3 = mix
        .design()
        .table3_convention
        .ok_or_else(|| invalid("the mix has no water, cement or bentonite: nothing to bleed"))?;
    let sg = mix.specific_gravity;
    let kynch = Bleed1dParams {
        water_volume_fraction: t3.water_volume_fraction_percent / 100.0,
        cement_volume_fraction: t3.cement_volume_fraction_percent / 100.0,
        bentonite_volume_fraction: t3.bentonite_volume_fraction_percent / 100.0,
        water_density_kg_m3: 1000.0 * sg.water,
        cement_density_kg_m3: 1000.0 * sg.cement,
        bentonite_density_kg_m3: 1000.0 * sg.bentonite,
        settling_diameter_m: CALIBRATED_SETTLING_DIAMETER_M,
        ..Bleed1dParams::default()
    };
    Ok(match choice {
        BleedingModelChoice::Consolidation => {
            BleedingModel::Consolidation(ConsolidationParams::with_composition_of(&kynch))
        }
        BleedingModelChoice::Kynch => BleedingModel::Kynch(kynch),
    })
}

/// A case model from a mix and its measured spreads (Roussel–Coussot inversion) with
/// the bleeding model `bleed`. The flow outputs see the rheology continued as
/// `rheo` says; the bleeding model sees the measured ages only, held after the last
/// (as for the paper cases).
pub fn case_from_spreads(
    name: &str,
    mix: &Mix,
    spreads: &[SpreadPoint],
    rheo: &RheologyAssumptions,
    bleed: BleedingModel,
) -> Result<CaseModel, FastStudyError> {
    let rho = mix.design().density_kg_m3;
    let (ages, params) = inverted_history(rho, spreads, rheo);
    let source = PiecewiseLinearSource::new(ages, params)?;
    let held = RheologyAssumptions {
        after_last_measurement: Continuation::Hold,
        ..*rheo
    };
    let (ages, params) = inverted_history(rho, spreads, &held);
    let bleeding_source = PiecewiseLinearSource::new(ages, params)?;
    Ok(CaseModel::new(
        name,
        rho,
        source,
        bleeding_source,
        bleed,
        spreads[0].spread_mm,
        match rheo.after_last_measurement {
            Continuation::Linear => "Roussel-Coussot inversion of each measured spread, linear in age, continued after the last one by linear build-up with the last slope (extrapolated; the bleeding model sees it held)",
            Continuation::Hold => "Roussel-Coussot inversion of each measured spread, linear in age, held after the last one",
        },
    )?)
}

/// Ages (s) and rheology of the inverted spreads, continued to 24 h by the linear
/// build-up of the last two when asked.
fn inverted_history(
    rho: f64,
    spreads: &[SpreadPoint],
    rheo: &RheologyAssumptions,
) -> (Vec<f64>, Vec<RheologyParams>) {
    let mut params: Vec<RheologyParams> = spreads
        .iter()
        .map(|s| {
            RheologyParams::bingham(
                analytic_yield_stress_pa(rho, s.spread_mm),
                rheo.plastic_viscosity_pa_s,
                rheo.critical_shear_rate_per_s,
            )
        })
        .collect();
    let mut ages: Vec<f64> = spreads.iter().map(|s| s.age_min * 60.0).collect();
    let n = ages.len();
    if rheo.after_last_measurement == Continuation::Linear && n >= 2 {
        let slope = (params[n - 1].yield_stress_pa - params[n - 2].yield_stress_pa)
            / (ages[n - 1] - ages[n - 2]);
        let (t_last, last) = (ages[n - 1], params[n - 1]);
        let mut t = t_last + CONTINUATION_STEP_S;
        while t <= 24.0 * 3600.0 + 1e-9 {
            ages.push(t);
            params.push(RheologyParams {
                yield_stress_pa: last.yield_stress_pa + slope * (t - t_last),
                ..last
            });
            t += CONTINUATION_STEP_S;
        }
    }
    (ages, params)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spreads() -> Vec<SpreadPoint> {
        vec![
            SpreadPoint {
                age_min: 0.0,
                spread_mm: 240.0,
            },
            SpreadPoint {
                age_min: 60.0,
                spread_mm: 180.0,
            },
        ]
    }

    #[test]
    fn the_linear_continuation_keeps_the_last_slope_to_24_h() {
        let (ages, p) = inverted_history(1200.0, &spreads(), &RheologyAssumptions::default());
        // 0, 60 min measured, then every 10 min from 70 min to 1440 min: 2 + 138 points.
        assert_eq!(ages.len(), 2 + 138);
        assert_eq!(*ages.last().unwrap(), 24.0 * 3600.0);
        let slope = (p[1].yield_stress_pa - p[0].yield_stress_pa) / 3600.0;
        let extrap = p[1].yield_stress_pa + slope * (24.0 * 3600.0 - 3600.0);
        assert!((p.last().unwrap().yield_stress_pa - extrap).abs() <= 1e-9 * extrap);
        // A smaller spread means a stiffer slurry.
        assert!(p[1].yield_stress_pa > p[0].yield_stress_pa);
    }

    #[test]
    fn held_rheology_stops_at_the_last_measurement() {
        let hold = RheologyAssumptions {
            after_last_measurement: Continuation::Hold,
            ..Default::default()
        };
        let (ages, _) = inverted_history(1200.0, &spreads(), &hold);
        assert_eq!(ages, vec![0.0, 3600.0]);
    }
}
