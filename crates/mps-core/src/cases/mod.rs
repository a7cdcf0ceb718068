//! Validation cases with references produced by others (analytic solutions,
//! experiments): each builds its particles, runs, and compares. See docs/validation.md.

pub mod dambreak;
pub mod hydrostatic;
pub mod poiseuille;
pub mod squeeze;
pub mod surface_mode;
pub mod trouton;
