//! The forward-run cache: by (model key, τy, η), in memory and optionally on disk.

use super::forward::Forward;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The run cache could not be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CacheError {
    /// The cache directory could not be created.
    #[error("creating cache directory {}: {message}", .dir.display())]
    CreateDir {
        /// The directory.
        dir: PathBuf,
        /// The I/O error.
        message: String,
    },
    /// A cache file could not be written.
    #[error("writing cache file {}: {message}", .path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        message: String,
    },
    /// An entry could not be encoded as JSON.
    #[error("{0}")]
    Encode(String),
}

/// Round to 4 significant digits: the parameters a forward run actually uses (so that
/// cache keys are short and revisited points hit).
pub fn round_param(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    format!("{x:.3e}").parse().unwrap_or(x)
}

/// 64-bit FNV-1a hash (stable across platforms and versions), for cache file names.
pub fn fnv1a64(s: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in s.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// A cache entry on disk (one JSON file per run).
#[derive(Clone, Debug, Serialize, Deserialize)]
struct CacheEntry {
    key: String,
    tau_y_pa: f64,
    eta_pa_s: f64,
    forward: Forward,
}

/// Cache of forward runs by (model key, τy, η): in memory, and optionally on disk as one
/// JSON file per run (`DIR/run-<hash>.json`, written atomically; the file holds the full
/// key, which is compared on read). Safe to share between threads.
#[derive(Debug, Default)]
pub struct RunCache {
    dir: Option<PathBuf>,
    mem: Mutex<HashMap<String, Forward>>,
}

impl RunCache {
    /// An in-memory cache only.
    pub fn in_memory() -> Self {
        Self::default()
    }

    /// A cache persisted in `dir` (created if missing).
    pub fn on_disk(dir: &Path) -> Result<Self, CacheError> {
        std::fs::create_dir_all(dir).map_err(|e| CacheError::CreateDir {
            dir: dir.to_path_buf(),
            message: e.to_string(),
        })?;
        Ok(Self {
            dir: Some(dir.to_path_buf()),
            mem: Mutex::new(HashMap::new()),
        })
    }

    /// The cache directory, if persisted.
    pub fn dir(&self) -> Option<&Path> {
        self.dir.as_deref()
    }

    fn full_key(model_key: &str, tau_y_pa: f64, eta_pa_s: f64) -> String {
        format!("{model_key} tau_y_pa={tau_y_pa:e} eta_pa_s={eta_pa_s:e}")
    }

    fn file(&self, key: &str) -> Option<PathBuf> {
        self.dir
            .as_ref()
            .map(|d| d.join(format!("run-{:016x}.json", fnv1a64(key))))
    }

    /// A cached result, if any.
    pub fn get(&self, model_key: &str, tau_y_pa: f64, eta_pa_s: f64) -> Option<Forward> {
        let key = Self::full_key(model_key, tau_y_pa, eta_pa_s);
        if let Some(f) = self.mem.lock().ok()?.get(&key) {
            return Some(f.clone());
        }
        let text = std::fs::read_to_string(self.file(&key)?).ok()?;
        let e: CacheEntry = serde_json::from_str(&text).ok()?;
        if e.key != key {
            return None;
        }
        self.mem.lock().ok()?.insert(key, e.forward.clone());
        Some(e.forward)
    }

    /// Store a result (in memory, and on disk if persisted).
    pub fn put(
        &self,
        model_key: &str,
        tau_y_pa: f64,
        eta_pa_s: f64,
        f: &Forward,
    ) -> Result<(), CacheError> {
        let key = Self::full_key(model_key, tau_y_pa, eta_pa_s);
        if let Some(path) = self.file(&key) {
            let e = CacheEntry {
                key: key.clone(),
                tau_y_pa,
                eta_pa_s,
                forward: f.clone(),
            };
            let text =
                serde_json::to_string_pretty(&e).map_err(|e| CacheError::Encode(e.to_string()))?;
            mps_core::io::write_atomic(&path, text.as_bytes()).map_err(|e| CacheError::Write {
                path: path.clone(),
                message: e.to_string(),
            })?;
        }
        if let Ok(mut m) = self.mem.lock() {
            m.insert(key, f.clone());
        }
        Ok(())
    }
}
