//! The error of the fast-model studies (assess, temperature, Monte Carlo, sensitivity).

use crate::bleed1d::Bleed1dError;
use crate::mix::MixError;
use crate::rheology::SourceError;
use crate::temperature::TemperatureError;
use crate::uncertainty::UncertaintyError;
use thiserror::Error;

/// A failure of a fast-model study: a bad option or input, or a model that refused it.
#[derive(Debug, Error)]
pub enum FastStudyError {
    /// A bad option or input; the message names it and its allowed range.
    #[error("{0}")]
    Invalid(String),
    /// The uncertainty analysis refused its input.
    #[error(transparent)]
    Uncertainty(#[from] UncertaintyError),
    /// The 1-D bleeding model refused its input.
    #[error(transparent)]
    Bleed(#[from] Bleed1dError),
    /// A bleeding run failed.
    #[error(transparent)]
    Bleeding(#[from] crate::bleeding_model::BleedingError),
    /// The consolidation bleeding model refused its input or failed.
    #[error(transparent)]
    Consolidation(#[from] crate::consolidation::ConsolidationError),
    /// A bad temperature or activation energy.
    #[error(transparent)]
    Temperature(#[from] TemperatureError),
    /// A bad mix.
    #[error(transparent)]
    Mix(#[from] MixError),
    /// A bad rheology history.
    #[error(transparent)]
    Source(#[from] SourceError),
    /// An input file could not be read.
    #[error("reading {}: {error}", path.display())]
    Read {
        /// The file.
        path: std::path::PathBuf,
        /// What went wrong.
        error: std::io::Error,
    },
    /// An input file is not valid TOML of the expected shape.
    #[error("in {}: {error}", path.display())]
    Parse {
        /// The file.
        path: std::path::PathBuf,
        /// What went wrong.
        error: toml::de::Error,
    },
    /// An MPS flow run (spot check or sensitivity run) failed.
    #[error("MPS flow run: {0}")]
    Flow(String),
}

/// A [`FastStudyError::Invalid`] with `msg`.
pub(crate) fn invalid(msg: impl Into<String>) -> FastStudyError {
    FastStudyError::Invalid(msg.into())
}
