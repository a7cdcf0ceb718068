//! The paper's study as a library API: what the CLI, a notebook or a Python binding calls.
//!
//! Each study function takes an options struct that owns its defaults (the CLI flattens the
//! same struct into its arguments, so no default is written twice), a [`Progress`] callback,
//! and returns a typed, `Serialize` result whose JSON is the command's `summary.json`.
//! Rendering (tables, figures, report pages) is not here: it belongs to the caller.

mod progress;

pub use progress::{no_progress, Progress, ProgressEvent};

pub mod inversion;
mod inversion_csv;
mod inversion_entry;
pub mod targets;

pub use inversion::{InversionError, InversionOptions, InversionResult};
pub use inversion_csv::{forward_runs_csv, table8_csv};
pub use inversion_entry::InversionEntry;

pub mod fit_summary;
pub mod fits;

pub use fit_summary::FitResult;
pub use fits::{CaseFits, FitOptions, FitsError};

pub mod reproduce;

pub use reproduce::{ReproduceError, ReproduceOptions, ReproduceResult};
