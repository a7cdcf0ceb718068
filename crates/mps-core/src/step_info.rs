//! Per-step record: time step, solver work, energy and where the time went.

use serde::Serialize;

/// Wall-clock time of the phases of one step (s).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct StepTimings {
    /// Grid, neighbour list, reordering.
    pub neighbour_s: f64,
    /// Matrix + right-hand-side assembly (PPE and viscous).
    pub assembly_s: f64,
    /// PPE CG solve.
    pub ppe_s: f64,
    /// Viscous CG solves.
    pub viscous_s: f64,
    /// Everything else (operators, free surface, update, shifting, checks).
    pub rest_s: f64,
}

impl StepTimings {
    /// Sum of the phases.
    pub fn total(&self) -> f64 {
        self.neighbour_s + self.assembly_s + self.ppe_s + self.viscous_s + self.rest_s
    }

    /// Component-wise accumulation.
    pub fn add(&mut self, o: &StepTimings) {
        self.neighbour_s += o.neighbour_s;
        self.assembly_s += o.assembly_s;
        self.ppe_s += o.ppe_s;
        self.viscous_s += o.viscous_s;
        self.rest_s += o.rest_s;
    }
}

/// What one step did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct StepInfo {
    /// Step number after the step (1 for the first).
    pub step: u64,
    /// Time after the step (s).
    pub time_s: f64,
    /// Time step used (s).
    pub dt_s: f64,
    /// PPE unknowns.
    pub ppe_unknowns: usize,
    /// PPE CG iterations.
    pub ppe_iterations: usize,
    /// PPE final relative residual.
    pub ppe_residual: f64,
    /// Viscous CG iterations (sum over components).
    pub viscous_iterations: usize,
    /// Viscous final relative residual (max over components).
    pub viscous_residual: f64,
    /// Kinetic energy of the fluid, Σ ½ ρ l0^d |u|² (J, per metre of depth in 2-D).
    pub kinetic_energy_j: f64,
    /// Largest fluid speed (m/s).
    pub max_speed_m_s: f64,
    /// Number of free-surface particles.
    pub surface_particles: usize,
    /// Whether this step rebuilt the neighbour list (else it reused the last one).
    pub list_rebuilt: bool,
    /// Phase timings.
    pub timings: StepTimings,
}

impl StepInfo {
    /// CSV header matching [`StepInfo::csv_row`].
    pub const CSV_HEADER: [&'static str; 10] = [
        "step",
        "time_s",
        "dt_s",
        "kinetic_energy_j",
        "max_speed_m_s",
        "ppe_unknowns",
        "ppe_iterations",
        "ppe_residual",
        "viscous_iterations",
        "viscous_residual",
    ];

    /// One monitor row.
    pub fn csv_row(&self) -> Vec<f64> {
        vec![
            self.step as f64,
            self.time_s,
            self.dt_s,
            self.kinetic_energy_j,
            self.max_speed_m_s,
            self.ppe_unknowns as f64,
            self.ppe_iterations as f64,
            self.ppe_residual,
            self.viscous_iterations as f64,
            self.viscous_residual,
        ]
    }
}
