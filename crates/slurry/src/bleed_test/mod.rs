//! The JSCE F 522 bleeding test as an MPS particle model (paper §3.3.3, Figures 8, 11,
//! 12, Tables 3, 4, 7).
//!
//! Slurry is poured 200 mm deep into a 50 mm bag (300 mm tall) and left for 24 h; the
//! clear water on top is the bleeding, Br = Wb/V × 100. The particle model represents
//! water, cement and bentonite as distinct MPS particles on the lattice (phases 0, 1,
//! 2, seeded assignment with the mix's volume fractions, per-phase densities); the
//! mixture is solved by `mps_core` as one (time-dependent) Bingham fluid; after every
//! MPS step the solids drift relative to the mixture with the shared
//! [`crate::settling::DriftLaw`] and exchange places with the water they displace. Time
//! is scaled: one simulated second is S physical seconds, for the rheology's age and for
//! the drift alike. See docs/bleeding-mps.md for the decisions and the numbers.
//!
//! * [`config`]: [`BleedTestConfig`] (geometry, mix, densities, drift law, time scale);
//! * [`setup`]: the column in its bag and the phase assignment;
//! * [`drift`]: the settling / exchange step ([`DriftStepper`]);
//! * [`measure`]: profile, bleeding layer (mean + 2σ), Wb, Br, cement bottom vs top;
//! * [`options`]: the case and overrides of a run ([`BleedOptions`]);
//! * [`run`]: the driver loop ([`run_bleed`]);
//! * [`summary`]: the summary of a run ([`BleedSummary`]).

pub mod config;
pub mod drift;
pub mod measure;
pub mod options;
pub mod row_flux;
pub mod run;
pub mod setup;
pub mod summary;

pub use config::{
    BleedTestConfig, BleedTestError, DensityChoice, FractionNeighbourhood, SolverDensity,
    DEFAULT_TIME_SCALE,
};
pub use drift::{DriftStepStats, DriftStepper};
pub use measure::{BleedMeasure, ProfileBin};
pub use options::{BleedOptions, SolidsSettling};
pub use run::{run_bleed, BleedOutcome, BleedRunOptions};
pub use setup::{assign_phases, assign_phases_layered, build, phase_counts, BleedSetup};
pub use summary::{BleedMeasured, BleedSummary, OneDTwin, TwinParameters};
