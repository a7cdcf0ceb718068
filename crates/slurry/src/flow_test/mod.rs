//! The JHS A 313 cylinder flow test (paper §3.2.1, Figures 3, 6, 10; Table 5).
//!
//! An open cylinder (default 80 mm × 80 mm) standing on a level plate is filled with
//! slurry and lifted; the slurry spreads; the final spread diameter is measured along two
//! perpendicular lines through the centre and averaged, and the time until the flow
//! stops is recorded.
//!
//! * [`config`]: the test set-up ([`FlowTestConfig`]), with defaults and range checks;
//! * [`setup`]: the particle model (fluid column, cylinder wall body that lifts, plate,
//!   optional symmetry planes) as an `mps_core` simulation, in 2-D (plane column) or 3-D;
//! * [`measure`]: spread, equivalent-area diameter, stoppage time, central height,
//!   front shear rate, flowing fraction ([`FlowProbe`]);
//! * [`run`]: one forward run to the stop, for callers without a CLI ([`run_flow`]).

pub mod config;
pub mod measure;
pub mod run;
pub mod setup;

pub use config::{FlowTestConfig, Symmetry, SymmetryPressure};
pub use measure::{FlowProbe, FlowResult, StopRule};
pub use run::{run_flow, FlowError, FlowOutcome};
pub use setup::build;
