//! Output and restart files.
//!
//! * [`atomic`]: crash-safe file replacement (write to a temporary sibling, `fsync`, rename).
//! * [`vtu`]: binary VTK XML UnstructuredGrid snapshots of the particles, for ParaView.
//! * [`pvd`]: the ParaView collection index tying the snapshots to their times.
//! * [`csv`]: small numeric tables (time series of diagnostics).
//! * [`checkpoint`]: bit-exact binary checkpoints of the full state, for restart.
//!
//! Every file is written through [`write_atomic`] / [`write_atomic_with`], so a run that
//! is killed mid-write leaves the previous version of each file intact.

pub mod atomic;
pub mod checkpoint;
pub mod csv;
pub mod pvd;
mod text;
pub mod vtu;

pub use atomic::{write_atomic, write_atomic_with};
pub use checkpoint::{Checkpoint, CheckpointError};
pub use csv::CsvTable;
pub use pvd::{PvdEntry, PvdIndex};
pub use vtu::{read_vtu_points, write_vtu, write_vtu_with, ExtraField};

use crate::particles::Particles;

/// Name of the first per-particle array whose length differs from `p.pos.len()`, if any.
pub(crate) fn inconsistent_field<const D: usize>(p: &Particles<D>) -> Option<&'static str> {
    let n = p.pos.len();
    let lens = [
        ("id", p.id.len()),
        ("vel", p.vel.len()),
        ("kind", p.kind.len()),
        ("phase", p.phase.len()),
        ("body", p.body.len()),
        ("density", p.density.len()),
        ("pressure", p.pressure.len()),
        ("number_density", p.number_density.len()),
        ("viscosity", p.viscosity.len()),
        ("shear_rate", p.shear_rate.len()),
        ("wall_distance", p.wall_distance.len()),
        ("free_surface", p.free_surface.len()),
    ];
    lens.iter().find(|&&(_, l)| l != n).map(|&(name, _)| name)
}

/// `InvalidInput` error for a particle set whose arrays have different lengths.
pub(crate) fn inconsistent_error<const D: usize>(p: &Particles<D>) -> Option<std::io::Error> {
    inconsistent_field(p).map(|name| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!(
                "particle array `{name}` has a different length from `pos` ({})",
                p.pos.len()
            ),
        )
    })
}

/// A fresh, empty directory under the system temp dir for one test.
#[cfg(test)]
pub(crate) fn test_dir(name: &str) -> std::path::PathBuf {
    use std::sync::atomic::{AtomicU64, Ordering};
    static N: AtomicU64 = AtomicU64::new(0);
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos())
        .unwrap_or(0);
    let dir = std::env::temp_dir().join(format!(
        "mps-io-test-{name}-{}-{nanos}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    std::fs::create_dir_all(&dir).expect("create test dir");
    dir
}
