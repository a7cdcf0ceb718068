//! Stage 2 of `reproduce`: forward flow runs with the paper's Table 8 parameters.

use crate::inverse::{FlowModel, Forward, ForwardError, MpsFlowModel, RunCache};
use crate::paper::paper;
use crate::study::inversion::{case_config, Counted, SimulationCounter};
use rayon::prelude::*;
use serde::{Serialize, Serializer};

/// One forward run with Table 8's parameters, beside the measured spread.
#[derive(Clone, Debug)]
pub struct ForwardRow {
    /// Case.
    pub case: String,
    /// Age (min).
    pub age_min: f64,
    /// Table 8 yield stress (Pa).
    pub yield_stress_pa: f64,
    /// Table 8 plastic viscosity (Pa·s).
    pub plastic_viscosity_pa_s: f64,
    /// Measured spread at that age (mm), if the paper gives one.
    pub spread_measured_mm: Option<f64>,
    /// Roussel–Coussot thin-layer stop spread at this τy (mm).
    pub thin_layer_spread_mm: Option<f64>,
    /// Paper's stoppage-time range (Table 5, s).
    pub stop_time_paper_range_s: [f64; 2],
    /// Particle size (mm).
    pub particle_size_mm: f64,
    /// The run and whether it came from the cache, or the error message.
    pub run: Result<(Forward, bool), ForwardError>,
}

#[derive(Serialize)]
struct OkJson<'a> {
    case: &'a str,
    age_min: f64,
    yield_stress_pa: f64,
    plastic_viscosity_pa_s: f64,
    spread_simulated_mm: f64,
    reached_plate_edge: bool,
    spread_measured_mm: Option<f64>,
    thin_layer_spread_mm: Option<f64>,
    stop_time_simulated_s: Option<f64>,
    stop_time_paper_range_s: [f64; 2],
    steps: u64,
    wall_time_s: f64,
    cached: bool,
    particle_size_mm: f64,
    error: Option<&'a str>,
}

#[derive(Serialize)]
struct ErrJson<'a> {
    case: &'a str,
    age_min: f64,
    yield_stress_pa: f64,
    plastic_viscosity_pa_s: f64,
    spread_simulated_mm: Option<f64>,
    spread_measured_mm: Option<f64>,
    thin_layer_spread_mm: Option<f64>,
    error: String,
}

impl Serialize for ForwardRow {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match &self.run {
            Ok((f, cached)) => OkJson {
                case: &self.case,
                age_min: self.age_min,
                yield_stress_pa: self.yield_stress_pa,
                plastic_viscosity_pa_s: self.plastic_viscosity_pa_s,
                spread_simulated_mm: f.spread_m * 1e3,
                reached_plate_edge: f.reached_plate_edge,
                spread_measured_mm: self.spread_measured_mm,
                thin_layer_spread_mm: self.thin_layer_spread_mm,
                stop_time_simulated_s: f.stop_time_s,
                stop_time_paper_range_s: self.stop_time_paper_range_s,
                steps: f.steps,
                wall_time_s: f.wall_time_s,
                cached: *cached,
                particle_size_mm: self.particle_size_mm,
                error: None,
            }
            .serialize(s),
            Err(e) => ErrJson {
                case: &self.case,
                age_min: self.age_min,
                yield_stress_pa: self.yield_stress_pa,
                plastic_viscosity_pa_s: self.plastic_viscosity_pa_s,
                spread_simulated_mm: None,
                spread_measured_mm: self.spread_measured_mm,
                thin_layer_spread_mm: self.thin_layer_spread_mm,
                error: e.to_string(),
            }
            .serialize(s),
        }
    }
}

/// One forward run through the cache: the result and whether it was cached.
fn cached_run(
    case: &str,
    ty: f64,
    eta: f64,
    l0_m: f64,
    cache: &RunCache,
    counter: &SimulationCounter,
) -> Result<(Forward, bool), ForwardError> {
    let m = Counted {
        inner: MpsFlowModel::new(case_config(case), l0_m)?,
        counter,
    };
    let key = m.key();
    if let Some(f) = cache.get(&key, ty, eta) {
        return Ok((f, true));
    }
    let f = m.run(ty, eta)?;
    cache.put(&key, ty, eta, &f)?;
    Ok((f, false))
}

/// Every Table 8 (case, age) of `cases` run forward at `l0_mm` (in parallel, through
/// `cache`), with the measured spread and the thin-layer spread beside it.
pub fn forward_table8(
    cases: &[String],
    l0_mm: f64,
    cache: &RunCache,
    counter: &SimulationCounter,
) -> Vec<ForwardRow> {
    let p = paper();
    let mut items = Vec::new();
    for c in cases {
        let Some(inv) = p.rheology_inverse_for(c) else {
            continue;
        };
        for (i, &age) in inv.age_min.iter().enumerate() {
            items.push((
                c.clone(),
                age,
                inv.yield_stress_pa[i],
                inv.plastic_viscosity_pa_s[i],
            ));
        }
    }
    let runs: Vec<Result<(Forward, bool), ForwardError>> = items
        .par_iter()
        .map(|(c, _, ty, eta)| cached_run(c, *ty, *eta, l0_mm * 1e-3, cache, counter))
        .collect();
    let (stop_lo, stop_hi) = (p.stoppage.stoppage_time_s[0], p.stoppage.stoppage_time_s[1]);
    items
        .into_iter()
        .zip(runs)
        .map(|((c, age, ty, eta), run)| {
            let meas = p
                .flow_measurements_for(&c)
                .find(|m| m.age_min == age)
                .map(|m| m.spread_mm);
            let mut cfg = case_config(&c);
            cfg.rheology.yield_stress_pa = ty;
            let rc = cfg
                .roussel_coussot_diameter_m(cfg.sample_volume_m3())
                .map(|d| d * 1e3);
            ForwardRow {
                case: c,
                age_min: age,
                yield_stress_pa: ty,
                plastic_viscosity_pa_s: eta,
                spread_measured_mm: meas,
                thin_layer_spread_mm: rc,
                stop_time_paper_range_s: [stop_lo, stop_hi],
                particle_size_mm: l0_mm,
                run,
            }
        })
        .collect()
}
