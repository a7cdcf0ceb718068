//! One MPS cylinder flow test as a study (`slurry-mps flow`, `slurry_mps.flow`): the
//! options on top of a configuration, the run, and its summary beside the run statistics.

use crate::flow_test::{self, FlowProbe, FlowTestConfig, Symmetry, SymmetryPressure};
use crate::mix::{paper_case, MixError};
use crate::paper::{paper, PaperError};
use crate::rheology::ViscosityLaw;
use crate::study::flow_summary::{FlowCase, FlowSummary};
use crate::study::plate_size::default_plate_radius_m;
use crate::temperature::{equivalent_age_min, TemperatureError};
use crate::uncertainty::FastFlow;
use mps_core::params::WallSlip;
use mps_core::run_summary::{RunSummary, WithRun};
use mps_core::runner::{run, RunOptions};
use mps_core::step_info::StepInfo;
use mps_core::{SimError, SolverParams};
use serde::Deserialize;

/// Options of one flow test: overrides of a configuration (the defaults of
/// [`FlowTestConfig`] and [`FlowOptions::default_solver`], or a config file's). The serde
/// names (a Python call's keywords) carry the units; the CLI options are the field names.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[cfg_attr(feature = "clap", derive(clap::Args))]
pub struct FlowOptions {
    /// Yield stress τy (Pa, ≥ 0). Overrides --case/--age and the config.
    #[serde(rename = "yield_stress_pa")]
    #[cfg_attr(feature = "clap", arg(long, value_name = "PA"))]
    pub yield_stress: Option<f64>,
    /// Plastic viscosity η (Pa·s, > 0). Overrides --case/--age and the config.
    #[serde(rename = "plastic_viscosity_pa_s")]
    #[cfg_attr(feature = "clap", arg(long, value_name = "PA_S"))]
    pub plastic_viscosity: Option<f64>,
    /// Critical shear rate γ̇c of the bi-viscosity switch (1/s, > 0; paper: 0.05).
    #[serde(rename = "critical_shear_rate_per_s")]
    #[cfg_attr(feature = "clap", arg(long, value_name = "PER_S"))]
    pub critical_shear_rate: Option<f64>,
    /// Viscosity law (default bi-viscosity).
    #[cfg_attr(feature = "clap", arg(long, value_enum))]
    pub law: Option<ViscosityLaw>,
    /// Slurry density (kg/m³). Default: the mix design of --case, else 1191 (Table 2).
    #[serde(rename = "density_kg_m3")]
    #[cfg_attr(feature = "clap", arg(long, value_name = "KG_M3"))]
    pub density: Option<f64>,
    /// Particle size l0 (mm, default 2: the paper's). Overrides --spacing.
    #[serde(rename = "particle_size_mm")]
    #[cfg_attr(feature = "clap", arg(long, value_name = "MM"))]
    pub particle_size: Option<f64>,
    /// Cylinder inner diameter (mm, default 80).
    #[serde(rename = "cylinder_diameter_mm")]
    #[cfg_attr(feature = "clap", arg(long, value_name = "MM"))]
    pub cylinder_diameter: Option<f64>,
    /// Cylinder height = fill height (mm, default 80).
    #[serde(rename = "cylinder_height_mm")]
    #[cfg_attr(feature = "clap", arg(long, value_name = "MM"))]
    pub cylinder_height: Option<f64>,
    /// Cylinder lift speed (mm/s, default 500; the paper does not state it, see
    /// docs/decisions.md).
    #[serde(rename = "lift_speed_mm_s")]
    #[cfg_attr(feature = "clap", arg(long, value_name = "MM_S"))]
    pub lift_speed: Option<f64>,
    /// Plate wall condition: no-slip (default) or free-slip.
    #[cfg_attr(feature = "clap", arg(long, value_name = "SLIP", value_parser = parse_slip))]
    pub plate: Option<WallSlip>,
    /// Cylinder wall condition: free-slip (default, see docs/decisions.md) or no-slip.
    #[cfg_attr(feature = "clap", arg(long, value_name = "SLIP", value_parser = parse_slip))]
    pub cylinder_wall: Option<WallSlip>,
    /// Full model, or one quadrant with two free-slip mirror planes (default quarter).
    #[cfg_attr(feature = "clap", arg(long, value_enum))]
    pub symmetry: Option<Symmetry>,
    /// How the quarter model's symmetry planes act on the pressure: auto (default:
    /// images with the viscous stress operator, walls with the Laplacian), walls (the
    /// wall particles behind the planes) or images (the fluid's mirror images).
    #[cfg_attr(feature = "clap", arg(long, value_enum))]
    pub symmetry_pressure: Option<SymmetryPressure>,
    /// Plate radius (mm). Default (3-D): the larger of 1.3 × the Roussel–Coussot stop
    /// radius (≥ 2 D, ≤ 400) and 1.3 × the flow-test emulator's predicted spread radius.
    #[serde(rename = "plate_radius_mm")]
    #[cfg_attr(feature = "clap", arg(long, value_name = "MM"))]
    pub plate_radius: Option<f64>,
    /// Give up after this much simulated time (s, default 4).
    #[serde(rename = "max_time_s")]
    #[cfg_attr(feature = "clap", arg(long, value_name = "S"))]
    pub max_time: Option<f64>,
    /// Dimension: 3 (cylinder) or 2 (plane column, the heap analogue).
    #[cfg_attr(feature = "clap", arg(long, default_value_t = 3))]
    pub dim: usize,
    /// Built-in paper case (Case-1, Case-2): rheology from Table 8 interpolated at --age.
    #[cfg_attr(feature = "clap", arg(long, value_name = "NAME"))]
    pub case: Option<String>,
    /// Slurry age for --case (min, within the Table 8 ages 0–60).
    #[serde(rename = "age_min")]
    #[cfg_attr(feature = "clap", arg(long, value_name = "MIN"))]
    pub age: Option<f64>,
    /// Slurry temperature since mixing (°C, -10 to 60) for --case/--age: Table 8
    /// (measured at 20 °C) is taken at the Arrhenius equivalent age of --age (default
    /// activation energy, docs/engineering-answers.md); the equivalent age must lie
    /// within 0–60 min.
    #[serde(rename = "temperature_c")]
    #[cfg_attr(
        feature = "clap",
        arg(long, value_name = "C", allow_negative_numbers = true)
    )]
    pub temperature: Option<f64>,
}

impl Default for FlowOptions {
    fn default() -> Self {
        Self {
            yield_stress: None,
            plastic_viscosity: None,
            critical_shear_rate: None,
            law: None,
            density: None,
            particle_size: None,
            cylinder_diameter: None,
            cylinder_height: None,
            lift_speed: None,
            plate: None,
            cylinder_wall: None,
            symmetry: None,
            symmetry_pressure: None,
            plate_radius: None,
            max_time: None,
            dim: 3,
            case: None,
            age: None,
            temperature: None,
        }
    }
}

/// A wall condition from its name (`no-slip`, `free-slip`).
#[cfg(feature = "clap")]
fn parse_slip(s: &str) -> Result<WallSlip, String> {
    match s {
        "no-slip" => Ok(WallSlip::NoSlip),
        "free-slip" => Ok(WallSlip::FreeSlip),
        _ => Err(format!("'{s}': expected no-slip or free-slip")),
    }
}

/// A failure of a flow test: bad options, a failed set-up or run, or a slurry that ran
/// off the plate.
#[derive(Debug, thiserror::Error)]
pub enum FlowRunError {
    /// A bad option; the message names it.
    #[error("{0}")]
    Invalid(String),
    /// A bad paper case or age.
    #[error("{0}")]
    Paper(#[from] PaperError),
    /// A bad mix.
    #[error(transparent)]
    Mix(#[from] MixError),
    /// A bad temperature.
    #[error(transparent)]
    Temperature(#[from] TemperatureError),
    /// The set-up or a step failed.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The slurry reached the edge of the plate.
    #[error(
        "the slurry reached the edge of the plate (radius {plate_radius_mm:.0} mm) at t = \
         {time_s:.3} s: rerun with a larger --plate-radius"
    )]
    PlateEdge {
        /// Plate radius (mm).
        plate_radius_mm: f64,
        /// Simulated time (s).
        time_s: f64,
    },
}

/// The result of one flow test: `summary.json` (the flow keys beside the run statistics)
/// and the sampled series (`flow_series.csv`, columns [`FlowProbe::CSV_HEADER`]).
#[derive(Clone, Debug)]
pub struct FlowRun {
    /// The summary.
    pub summary: WithRun<FlowSummary>,
    /// The sampled series, one row per sample.
    pub series: Vec<Vec<f64>>,
}

impl FlowOptions {
    /// The solver defaults of a flow test: the paper's 2 mm particles.
    pub fn default_solver() -> SolverParams {
        SolverParams {
            spacing: 0.002,
            ..Default::default()
        }
    }

    /// `solver` with the particle size of these options.
    pub fn solver(&self, mut solver: SolverParams) -> SolverParams {
        if let Some(mm) = self.particle_size {
            solver.spacing = mm * 1e-3;
        }
        solver
    }

    /// `case` with the paper case's rheology and density, then the overrides.
    pub fn config(&self, case: FlowTestConfig) -> Result<FlowTestConfig, FlowRunError> {
        let case = self.with_paper_case(case)?;
        Ok(self.with_overrides(case))
    }

    fn with_paper_case(&self, mut case: FlowTestConfig) -> Result<FlowTestConfig, FlowRunError> {
        let invalid = |m: &str| Err(FlowRunError::Invalid(m.into()));
        let Some(name) = &self.case else {
            if self.age.is_some() {
                return invalid("--age needs --case NAME");
            }
            if self.temperature.is_some() {
                return invalid("--temperature needs --case NAME --age MIN");
            }
            return Ok(case);
        };
        let Some(age) = self.age else {
            return invalid("--case needs --age MIN");
        };
        let age = match self.temperature {
            Some(t) => equivalent_age_min(age, t)?,
            None => age,
        };
        case.rheology = paper().table8_rheology_at(name, age).map_err(|e| {
            FlowRunError::Invalid(format!("{e} (with --temperature: the equivalent age)"))
        })?;
        case.density_kg_m3 = paper_case(name)?.design().density_kg_m3;
        Ok(case)
    }

    fn with_overrides(&self, mut case: FlowTestConfig) -> FlowTestConfig {
        let set = |v: Option<f64>, scale: f64, slot: &mut f64| {
            if let Some(v) = v {
                *slot = v * scale;
            }
        };
        let r = &mut case.rheology;
        set(self.yield_stress, 1.0, &mut r.yield_stress_pa);
        set(self.plastic_viscosity, 1.0, &mut r.plastic_viscosity_pa_s);
        set(
            self.critical_shear_rate,
            1.0,
            &mut r.critical_shear_rate_per_s,
        );
        set(self.density, 1.0, &mut case.density_kg_m3);
        set(self.cylinder_diameter, 1e-3, &mut case.cylinder_diameter_m);
        set(self.cylinder_height, 1e-3, &mut case.cylinder_height_m);
        set(self.lift_speed, 1e-3, &mut case.lift_speed_m_s);
        set(self.max_time, 1.0, &mut case.stop.max_time_s);
        case.law = self.law.unwrap_or(case.law);
        case.plate = self.plate.unwrap_or(case.plate);
        case.cylinder_wall = self.cylinder_wall.unwrap_or(case.cylinder_wall);
        case.symmetry = self.symmetry.unwrap_or(case.symmetry);
        case.symmetry_pressure = self.symmetry_pressure.unwrap_or(case.symmetry_pressure);
        if let Some(v) = self.plate_radius {
            case.plate_radius_m = Some(v * 1e-3);
        }
        case
    }

    /// Where the rheology came from (for the summary).
    fn origin(&self) -> FlowCase {
        FlowCase {
            case: self.case.clone(),
            age_min: self.age,
            temperature_c: self.temperature,
        }
    }
}

/// Run the flow test of `o` on top of `case` and `solver` (a config file's, or
/// `FlowTestConfig::default()` and [`FlowOptions::default_solver`]), writing what `run`
/// asks for; `on_step` gets the progress in [0, 1] and the step's statistics.
pub fn flow_run(
    o: &FlowOptions,
    case: FlowTestConfig,
    solver: SolverParams,
    run_options: &RunOptions,
    on_step: &mut dyn FnMut(f64, &StepInfo),
) -> Result<FlowRun, FlowRunError> {
    let mut case = o.config(case)?;
    let solver = o.solver(solver);
    let sizing = (o.dim == 3 && case.plate_radius_m.is_none())
        .then(|| -> Result<String, FlowRunError> {
            let flow = FastFlow::builtin().map_err(|e| FlowRunError::Invalid(e.to_string()))?;
            let (r, why) = default_plate_radius_m(&case, &flow);
            case.plate_radius_m = Some(r);
            Ok(why)
        })
        .transpose()?;
    let mut r = match o.dim {
        2 => run_dim::<2>(o, &case, &solver, run_options, on_step),
        3 => run_dim::<3>(o, &case, &solver, run_options, on_step),
        d => Err(FlowRunError::Invalid(format!(
            "--dim must be 2 or 3, got {d}"
        ))),
    }?;
    r.summary.summary.plate_sizing = sizing;
    Ok(r)
}

fn run_dim<const D: usize>(
    o: &FlowOptions,
    case: &FlowTestConfig,
    solver: &SolverParams,
    run_options: &RunOptions,
    on_step: &mut dyn FnMut(f64, &StepInfo),
) -> Result<FlowRun, FlowRunError> {
    let (mut sim, setup) = flow_test::build::<D>(case, solver)?;
    let mut probe = FlowProbe::new(&setup, case);
    let stats = run(&mut sim, &mut probe, run_options, on_step)?;
    if probe.reached_plate_edge {
        return Err(FlowRunError::PlateEdge {
            plate_radius_mm: setup.plate_radius_m * 1e3,
            time_s: sim.time_s(),
        });
    }
    let res = probe
        .result()
        .ok_or_else(|| SimError::Setup("no flow samples recorded".into()))?;
    let summary = FlowSummary::new::<D>(&o.origin(), case, &setup, &res, sim.time_s())?;
    Ok(FlowRun {
        summary: WithRun {
            summary,
            run: RunSummary::new(&stats, sim.particles().len(), sim.steps()),
        },
        series: probe.csv_rows(),
    })
}
