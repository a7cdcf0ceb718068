//! Rendering of slurry-mps results: typed figures ([`plot`]) drawn with `plotters` and
//! written as PNG + SVG with an embedded font, and reports ([`report`]) written as
//! markdown plus a self-contained HTML page with the figures inlined.
//!
//! This crate knows nothing about slurries or particles: the CLI (and any notebook
//! binding) builds figures and tables from the typed results of `slurry::study` and hands
//! them here. It is its own crate so that the CLI stays a thin parse–call–render–write
//! layer and so that a binding can render the same figures.

pub mod plot;
pub mod report;
