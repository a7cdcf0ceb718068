//! Stage 6 of `reproduce`: bleeding of each case and viscosity history, by the 1-D
//! consolidation model (the default), the 1-D Kynch model (kept for comparison) and the
//! 2-D MPS model on the consolidation flux (Tables 6 and 7, Figures 11–12).

use crate::bleed1d::{self, paper_source, Bleed1dParams, ViscosityHistory};
use crate::bleed_test::{run_bleed, BleedRunOptions, BleedTestConfig, DensityChoice};
use crate::consolidation::{self, ConsolidationParams};
use crate::paper::paper;
use mps_core::particles::Kind;
use mps_core::SolverParams;
use serde::Serialize;

/// Status line of the MPS bleeding rows.
const MPS_STATUS: &str = "the particle rows follow the 1-D consolidation column (same code and parameters); within one row of it (docs/bleeding-mps.md)";

/// A 1-D bleeding result.
#[derive(Clone, Debug, Serialize)]
pub struct Bleed1dRow {
    /// Bleeding rate after 24 h (%).
    pub bleeding_rate_percent: f64,
    /// Table 6 mean (%).
    pub measured_percent: Option<f64>,
    /// Table 6 standard deviation (%).
    pub measured_std_percent: Option<f64>,
    /// Cement fraction bottom vs top (%).
    pub cement_bottom_vs_top_percent: f64,
    /// Readings (h, Br %).
    pub readings_h_percent: Vec<(f64, f64)>,
    /// Water fraction profile after 24 h: (water fraction, height mm), for Fig. 12.
    #[serde(skip)]
    pub profile: Vec<(f64, f64)>,
}

/// An MPS bleeding result.
#[derive(Clone, Debug, Serialize)]
pub struct BleedMpsRow {
    /// Bleeding rate after 24 h (%).
    pub bleeding_rate_percent: f64,
    /// Particle size (mm).
    pub particle_size_mm: f64,
    /// Table 6 mean (%).
    pub measured_percent: Option<f64>,
    /// Deficit estimate of the clear water (%).
    pub deficit_estimate_percent: f64,
    /// Wall time (s).
    pub wall_time_s: f64,
    /// What the model is checked against.
    pub status: &'static str,
    /// Particles after 24 h by phase (water, cement, bentonite): (x mm, height mm), for
    /// Fig. 11.
    #[serde(skip)]
    pub particles: [Vec<(f64, f64)>; 3],
}

/// What a model gave.
#[derive(Clone, Debug, Serialize)]
#[serde(untagged)]
pub enum BleedOutcome {
    /// The 1-D model's result.
    OneD(Bleed1dRow),
    /// The MPS model's result.
    Mps(BleedMpsRow),
    /// The model failed.
    Failed {
        /// Always `None` (the summary's `bleeding_rate_percent: null`).
        bleeding_rate_percent: Option<f64>,
        /// The error.
        error: String,
    },
}

/// One bleeding row: case, viscosity history, model and its outcome.
#[derive(Clone, Debug, Serialize)]
pub struct BleedRow {
    /// Case.
    pub case: String,
    /// Viscosity history name.
    pub viscosity: &'static str,
    /// `consolidation` (the default model), `1d` (Kynch) or `mps` (consolidation on
    /// particles).
    pub model: &'static str,
    /// Table 7's simulated rate (%).
    pub paper_table7_percent: Option<f64>,
    /// The outcome.
    #[serde(flatten)]
    pub outcome: BleedOutcome,
}

impl BleedRow {
    /// The bleeding rate, if the model ran.
    pub fn bleeding_rate_percent(&self) -> Option<f64> {
        match &self.outcome {
            BleedOutcome::OneD(r) => Some(r.bleeding_rate_percent),
            BleedOutcome::Mps(r) => Some(r.bleeding_rate_percent),
            BleedOutcome::Failed { .. } => None,
        }
    }
}

fn run_1d(case: &str, h: ViscosityHistory) -> BleedOutcome {
    let r = Bleed1dParams::for_case(case)
        .and_then(|prm| paper_source(case, h).and_then(|src| bleed1d::run(&prm, src.as_ref())));
    outcome(
        case,
        r.map(|r| {
            let profile = r.profile.iter().map(|x| (x.water, x.height_m * 1e3));
            OneDReading {
                bleeding_rate_percent: r.bleeding_rate_percent,
                cement_bottom_vs_top_percent: r.cement_bottom_vs_top_percent,
                profile: profile.collect(),
                readings_h_percent: r.readings,
            }
        }),
    )
}

/// What a 1-D run gives the report: its bleeding, segregation, water profile (water
/// fraction, height mm) and hourly readings.
struct OneDReading {
    bleeding_rate_percent: f64,
    cement_bottom_vs_top_percent: f64,
    profile: Vec<(f64, f64)>,
    readings_h_percent: Vec<(f64, f64)>,
}

/// The outcome of a 1-D run of `case` beside its measurement.
fn outcome(case: &str, r: Result<OneDReading, impl std::fmt::Display>) -> BleedOutcome {
    let meas = paper().bleeding_measurement(case);
    match r {
        Ok(r) => BleedOutcome::OneD(Bleed1dRow {
            bleeding_rate_percent: r.bleeding_rate_percent,
            measured_percent: meas.map(|m| m.bleeding_rate_percent),
            measured_std_percent: meas.map(|m| m.std_percent),
            cement_bottom_vs_top_percent: r.cement_bottom_vs_top_percent,
            profile: r.profile,
            readings_h_percent: r.readings_h_percent,
        }),
        Err(e) => BleedOutcome::Failed {
            bleeding_rate_percent: None,
            error: e.to_string(),
        },
    }
}

/// Fluid particles by phase (water, cement, bentonite): (x mm, height mm).
fn particles_by_phase(p: &mps_core::particles::Particles<2>) -> [Vec<(f64, f64)>; 3] {
    let mut by_phase: [Vec<(f64, f64)>; 3] = Default::default();
    for i in 0..p.len() {
        if p.kind[i] == Kind::Fluid && (p.phase[i] as usize) < 3 {
            by_phase[p.phase[i] as usize].push((p.pos[i][0] * 1e3, p.pos[i][1] * 1e3));
        }
    }
    by_phase
}

fn run_consolidation(case: &str, h: ViscosityHistory) -> BleedOutcome {
    let r = ConsolidationParams::for_case(case)
        .map_err(consolidation::ConsolidationError::from)
        .and_then(|prm| {
            let src = paper_source(case, h)?;
            consolidation::run(&prm, src.as_ref())
        });
    outcome(
        case,
        r.map(|r| {
            let profile = r
                .profile
                .iter()
                .map(|x| (1.0 - x.solid_fraction, x.height_m * 1e3));
            OneDReading {
                bleeding_rate_percent: r.bleeding_rate_percent,
                cement_bottom_vs_top_percent: r.cement_bottom_vs_top_percent,
                profile: profile.collect(),
                readings_h_percent: r.readings,
            }
        }),
    )
}

fn run_mps(case: &str, h: ViscosityHistory, l0_m: f64) -> BleedOutcome {
    let meas = paper().bleeding_measurement(case);
    let mps = BleedTestConfig::for_case(case, h, DensityChoice::Table4).and_then(|cfg| {
        let prm = SolverParams {
            spacing: l0_m,
            ..Default::default()
        };
        run_bleed::<2>(&cfg, &prm, &BleedRunOptions::default(), &mut |_, _| {})
    });
    match mps {
        Ok((o, bsim)) => BleedOutcome::Mps(BleedMpsRow {
            bleeding_rate_percent: o.result.bleeding_percent,
            particle_size_mm: l0_m * 1e3,
            measured_percent: meas.map(|m| m.bleeding_rate_percent),
            deficit_estimate_percent: o.result.deficit_percent,
            wall_time_s: o.stats.wall_time_s,
            status: MPS_STATUS,
            particles: particles_by_phase(bsim.particles()),
        }),
        Err(e) => BleedOutcome::Failed {
            bleeding_rate_percent: None,
            error: e.to_string(),
        },
    }
}

/// The three models (`consolidation`, `1d` = Kynch, `mps`) for each of `cases` and both
/// viscosity histories; the MPS model at particle size `mps_l0_m`.
pub fn bleeding(cases: &[String], mps_l0_m: f64) -> Vec<BleedRow> {
    let p = paper();
    let mut rows = Vec::new();
    for c in cases {
        let sim = p.bleeding_simulated.iter().find(|s| &s.case == c);
        for h in [ViscosityHistory::TimeDependent, ViscosityHistory::Constant] {
            let paper7 = sim.map(|s| match h {
                ViscosityHistory::TimeDependent => s.time_dependent_percent,
                ViscosityHistory::Constant => s.constant_viscosity_percent,
            });
            for (model, outcome) in [
                ("consolidation", run_consolidation(c, h)),
                ("1d", run_1d(c, h)),
                ("mps", run_mps(c, h, mps_l0_m)),
            ] {
                rows.push(BleedRow {
                    case: c.clone(),
                    viscosity: h.name(),
                    model,
                    paper_table7_percent: paper7,
                    outcome,
                });
            }
        }
    }
    rows
}
