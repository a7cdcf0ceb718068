//! `summary.json`: pretty JSON, written atomically (temporary name, then rename).

use anyhow::{Context, Result};
use mps_core::io::write_atomic;
use serde::Serialize;
use std::path::Path;

/// Write `value` as pretty JSON to DIR/summary.json (atomically), if a directory is given.
pub fn write_summary<T: Serialize + ?Sized>(out: Option<&Path>, value: &T) -> Result<()> {
    if let Some(d) = out {
        let path = d.join("summary.json");
        let text = serde_json::to_string_pretty(value)? + "\n";
        write_atomic(&path, text.as_bytes())
            .with_context(|| format!("writing {}", path.display()))?;
    }
    Ok(())
}
