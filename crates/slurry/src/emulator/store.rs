//! A design directory: `design.toml` (what is run), `runs.csv` (one result row per run),
//! `history.csv` (each run's front history), `costs.csv` (wall times). Rows are kept
//! sorted by design index, so a directory built in shards and merged has the same bytes
//! as one built on one machine. Every write goes to a temporary name and is renamed.

use super::design::DesignSpec;
use super::record::{
    DesignRun, HistoryRow, RecordError, RunCost, COSTS_HEADER, HISTORY_HEADER, RUNS_HEADER,
};
use crate::flow_test::FlowTestConfig;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// What a design runs: the points, the resolution and the flow test's set-up.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EmulatorSpec {
    /// The design's box and size.
    pub design: DesignSpec,
    /// Particle size l0 (m, default 0.002: the paper's).
    pub particle_size_m: f64,
    /// Keep one history sample every this many seconds (default 0.02).
    pub history_every_s: f64,
    /// The flow test (its rheology is replaced by each design point's; its density is
    /// the design's reference density). Default: `FlowTestConfig::default()` with a plate
    /// of 2 × the Roussel–Coussot radius (thin slurries overshoot it).
    pub flow: FlowTestConfig,
}

impl Default for EmulatorSpec {
    fn default() -> Self {
        Self {
            design: DesignSpec::default(),
            particle_size_m: 0.002,
            history_every_s: 0.02,
            flow: FlowTestConfig {
                plate_radius_factor: 2.0,
                ..Default::default()
            },
        }
    }
}

/// Errors of a design directory.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A malformed file.
    #[error(transparent)]
    Record(#[from] RecordError),
    /// A malformed `design.toml`.
    #[error("{path}: {message}")]
    Spec {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Two directories (or a directory and the options) describe different designs.
    #[error("{path} holds another design than {other}: {what} differs")]
    Mismatch {
        /// The directory.
        path: PathBuf,
        /// The other directory or "the options".
        other: String,
        /// What differs.
        what: String,
    },
    /// The same design point appears twice with different results.
    #[error("design point {index} appears in more than one shard with different results ({path})")]
    Duplicate {
        /// The index.
        index: usize,
        /// The directory where it appeared again.
        path: PathBuf,
    },
}

/// The contents of a design directory.
#[derive(Clone, Debug, PartialEq)]
pub struct DesignStore {
    /// What is run.
    pub spec: EmulatorSpec,
    /// Result rows, sorted by index.
    pub runs: Vec<DesignRun>,
    /// History rows, sorted by index (each run's in time order).
    pub history: Vec<HistoryRow>,
    /// Cost rows, sorted by index.
    pub costs: Vec<RunCost>,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> StoreError + '_ {
    move |source| StoreError::Io {
        path: path.to_path_buf(),
        source,
    }
}

impl DesignStore {
    /// An empty store for `spec`.
    pub fn new(spec: EmulatorSpec) -> Self {
        Self {
            spec,
            runs: Vec::new(),
            history: Vec::new(),
            costs: Vec::new(),
        }
    }

    /// Whether design point `index` has been run.
    pub fn has(&self, index: usize) -> bool {
        self.runs.binary_search_by_key(&index, |r| r.index).is_ok()
    }

    /// Whether this store holds `run` with the same row and history.
    fn same_run(&self, run: &DesignRun) -> bool {
        self.runs.iter().any(|r| r == run)
    }

    /// Add one finished run (replacing nothing: the caller skips points already run).
    pub fn add(&mut self, run: DesignRun, history: Vec<HistoryRow>, cost: RunCost) {
        let k = self.runs.partition_point(|r| r.index < run.index);
        self.runs.insert(k, run);
        let kh = self
            .history
            .partition_point(|h| h.index < history.first().map_or(0, |h| h.index));
        self.history.splice(kh..kh, history);
        let kc = self.costs.partition_point(|c| c.index < cost.index);
        self.costs.insert(kc, cost);
    }

    /// Read `dir` (an empty store for `spec` if it holds no design yet). A directory with
    /// a design of another spec is an error.
    pub fn open_or_create(dir: &Path, spec: &EmulatorSpec) -> Result<Self, StoreError> {
        if !dir.join("design.toml").exists() {
            return Ok(Self::new(spec.clone()));
        }
        let mut store = Self::load(dir)?;
        // The design is nested: a directory may grow to more points of the same design.
        let mut grown = store.spec.clone();
        grown.design.points = spec.design.points.max(store.spec.design.points);
        let mut asked = spec.clone();
        asked.design.points = grown.design.points;
        if grown != asked {
            return Err(StoreError::Mismatch {
                path: dir.to_path_buf(),
                other: "the options".into(),
                what: spec_difference(&store.spec, spec),
            });
        }
        store.spec = grown;
        Ok(store)
    }

    /// Read a design directory.
    pub fn load(dir: &Path) -> Result<Self, StoreError> {
        let read = |name: &str| {
            let path = dir.join(name);
            std::fs::read_to_string(&path).map_err(io(&path))
        };
        let spec = parse_spec(&read("design.toml")?, &dir.join("design.toml"))?;
        Self {
            spec,
            runs: parse_rows(
                &read("runs.csv")?,
                "runs.csv",
                RUNS_HEADER,
                DesignRun::from_csv,
            )?,
            history: parse_rows(
                &read("history.csv")?,
                "history.csv",
                HISTORY_HEADER,
                HistoryRow::from_csv,
            )?,
            costs: parse_rows(
                &read("costs.csv")?,
                "costs.csv",
                COSTS_HEADER,
                RunCost::from_csv,
            )?,
        }
        .checked()
    }

    /// The store if its runs are in strictly increasing index order (as written).
    fn checked(self) -> Result<Self, StoreError> {
        for (k, w) in self.runs.windows(2).enumerate() {
            if w[1].index <= w[0].index {
                return Err(RecordError {
                    file: "runs.csv".into(),
                    line: k + 3,
                    message: format!(
                        "design index {} after {}: rows must be in increasing index order, each once",
                        w[1].index, w[0].index
                    ),
                }
                .into());
            }
        }
        Ok(self)
    }

    /// A store from the texts of `design.toml` and `runs.csv` only (no history, no
    /// costs): what the built-in emulator embeds.
    pub fn from_texts(design_toml: &str, runs_csv: &str) -> Result<Self, StoreError> {
        Self {
            spec: parse_spec(design_toml, Path::new("design.toml"))?,
            runs: parse_rows(runs_csv, "runs.csv", RUNS_HEADER, DesignRun::from_csv)?,
            history: Vec::new(),
            costs: Vec::new(),
        }
        .checked()
    }

    /// Write the four files into `dir` (created if needed), each to a temporary name
    /// first.
    pub fn write(&self, dir: &Path) -> Result<(), StoreError> {
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let spec = toml::to_string(&self.spec).map_err(|e| StoreError::Spec {
            path: dir.join("design.toml"),
            message: e.to_string(),
        })?;
        write_atomic(&dir.join("design.toml"), &spec)?;
        let rows = |header: &str, lines: Vec<String>| {
            let mut s = String::from(header);
            s.push('\n');
            for l in lines {
                s.push_str(&l);
                s.push('\n');
            }
            s
        };
        write_atomic(
            &dir.join("runs.csv"),
            &rows(
                RUNS_HEADER,
                self.runs.iter().map(DesignRun::to_csv).collect(),
            ),
        )?;
        write_atomic(
            &dir.join("history.csv"),
            &rows(
                HISTORY_HEADER,
                self.history.iter().map(HistoryRow::to_csv).collect(),
            ),
        )?;
        write_atomic(
            &dir.join("costs.csv"),
            &rows(
                COSTS_HEADER,
                self.costs.iter().map(RunCost::to_csv).collect(),
            ),
        )
    }

    /// Join shard directories into one store: the same spec in each, no design point
    /// twice; rows sorted by index.
    pub fn merge(dirs: &[PathBuf]) -> Result<Self, StoreError> {
        let mut out: Option<Self> = None;
        for dir in dirs {
            let s = Self::load(dir)?;
            let Some(acc) = out.as_mut() else {
                out = Some(s);
                continue;
            };
            // Nested designs: shards of the same design at different sizes join into
            // the larger size.
            let points = s.spec.design.points.max(acc.spec.design.points);
            let mut sized = s.spec.clone();
            sized.design.points = points;
            acc.spec.design.points = points;
            if sized != acc.spec {
                return Err(StoreError::Mismatch {
                    path: dir.clone(),
                    other: dirs[0].display().to_string(),
                    what: spec_difference(&acc.spec, &s.spec),
                });
            }
            // A point in two shards is kept once if both ran it to the same result
            // (a directory copied to seed a second shard); different results are an error.
            if let Some(r) = s.runs.iter().find(|r| acc.has(r.index) && !acc.same_run(r)) {
                return Err(StoreError::Duplicate {
                    index: r.index,
                    path: dir.clone(),
                });
            }
            for r in s.runs {
                let idx = r.index;
                if acc.has(idx) {
                    continue;
                }
                let hist = s
                    .history
                    .iter()
                    .filter(|h| h.index == idx)
                    .copied()
                    .collect();
                let cost = s.costs.iter().find(|c| c.index == idx).cloned();
                acc.add(
                    r,
                    hist,
                    cost.unwrap_or(RunCost {
                        index: idx,
                        wall_time_s: f64::NAN,
                        threads: 0,
                        steps: 0,
                    }),
                );
            }
        }
        out.ok_or_else(|| StoreError::Spec {
            path: PathBuf::from("(no directory)"),
            message: "emulator merge needs at least one shard directory".into(),
        })
    }
}

/// Which top-level part of two specs differs (for the error message).
fn spec_difference(a: &EmulatorSpec, b: &EmulatorSpec) -> String {
    let (mut da, mut db) = (a.design, b.design);
    da.points = 0;
    db.points = 0;
    if da != db {
        "the design box".into()
    } else if a.design.points != b.design.points {
        format!(
            "the design size ({} vs {} points)",
            a.design.points, b.design.points
        )
    } else if a.particle_size_m != b.particle_size_m {
        format!(
            "the particle size ({} vs {} m)",
            a.particle_size_m, b.particle_size_m
        )
    } else if a.history_every_s != b.history_every_s {
        "the history interval".into()
    } else {
        "the flow-test set-up".into()
    }
}

fn parse_spec(text: &str, path: &Path) -> Result<EmulatorSpec, StoreError> {
    let bad = |message: String| StoreError::Spec {
        path: path.to_path_buf(),
        message,
    };
    let spec: EmulatorSpec = toml::from_str(text).map_err(|e| bad(e.to_string()))?;
    spec.design.validate().map_err(|e| bad(e.to_string()))?;
    spec.flow
        .validate(spec.particle_size_m)
        .map_err(|e| bad(e.to_string()))?;
    Ok(spec)
}

fn parse_rows<T>(
    text: &str,
    file: &str,
    header: &str,
    parse: impl Fn(&str) -> Result<T, String>,
) -> Result<Vec<T>, StoreError> {
    let err = |line: usize, message: String| RecordError {
        file: file.to_string(),
        line,
        message,
    };
    let mut lines = text.lines();
    if lines.next() != Some(header) {
        return Err(err(1, format!("expected the header '{header}'")).into());
    }
    lines
        .enumerate()
        .map(|(k, l)| parse(l).map_err(|m| err(k + 2, m).into()))
        .collect()
}

fn write_atomic(path: &Path, text: &str) -> Result<(), StoreError> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text).map_err(io(&tmp))?;
    std::fs::rename(&tmp, path).map_err(io(path))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::emulator::record::RunStatus;

    fn run(index: usize) -> (DesignRun, Vec<HistoryRow>, RunCost) {
        let r = DesignRun {
            index,
            yield_stress_pa: 1.0 + index as f64,
            plastic_viscosity_pa_s: 0.1 * (index as f64 + 1.0),
            density_kg_m3: 1191.0,
            particle_size_m: 0.004,
            status: RunStatus::Arrested,
            spread_m: 0.2 + 0.001 * index as f64,
            spread_equivalent_m: 0.21,
            stop_time_s: Some(0.3),
            spread_stop_rule_m: Some(0.19),
            arrest_time_s: Some(1.0),
            center_height_m: 0.012,
            flowing_fraction: 0.5,
            end_time_s: 1.0,
            steps: 100 + index as u64,
            fluid_particles: 1580,
            solver_hash: "h".into(),
        };
        let h = (0..3)
            .map(|k| HistoryRow {
                index,
                time_s: 0.1 * k as f64,
                spread_x_m: 0.08 + 0.01 * k as f64,
                spread_y_m: 0.08,
                spread_equivalent_m: 0.08,
                center_height_m: 0.08,
                flowing_fraction: 1.0,
                max_speed_m_s: 0.1,
            })
            .collect();
        let c = RunCost {
            index,
            wall_time_s: 1.5,
            threads: 1,
            steps: 100,
        };
        (r, h, c)
    }

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("slurry-store-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn shards_merge_to_the_bytes_of_one_build() {
        let spec = EmulatorSpec::default();
        let mut whole = DesignStore::new(spec.clone());
        let mut shards = vec![DesignStore::new(spec.clone()); 3];
        // Runs finish in another order than their index on a cluster.
        for i in [4, 0, 7, 2, 5, 1, 6, 3] {
            let (r, h, c) = run(i);
            shards[i % 3].add(r.clone(), h.clone(), c.clone());
            whole.add(r, h, c);
        }
        let dirs: Vec<PathBuf> = (0..3).map(|k| tmp(&format!("s{k}"))).collect();
        for (s, d) in shards.iter().zip(&dirs) {
            s.write(d).unwrap();
        }
        let (one, merged) = (tmp("one"), tmp("merged"));
        whole.write(&one).unwrap();
        DesignStore::merge(&dirs).unwrap().write(&merged).unwrap();
        for f in ["design.toml", "runs.csv", "history.csv", "costs.csv"] {
            let a = std::fs::read(one.join(f)).unwrap();
            assert_eq!(a, std::fs::read(merged.join(f)).unwrap(), "{f}");
        }
        assert_eq!(DesignStore::load(&merged).unwrap(), whole);
        for d in dirs.iter().chain([&one, &merged]) {
            let _ = std::fs::remove_dir_all(d);
        }
    }

    #[test]
    fn conflicting_shards_and_malformed_files_are_refused() {
        let spec = EmulatorSpec::default();
        let (a, b) = (tmp("ca"), tmp("cb"));
        let mut sa = DesignStore::new(spec.clone());
        let (r, h, c) = run(1);
        sa.add(r.clone(), h.clone(), c.clone());
        sa.write(&a).unwrap();
        let mut sb = DesignStore::new(spec);
        let mut r2 = r;
        r2.spread_m += 1e-6;
        sb.add(r2, h, c);
        sb.write(&b).unwrap();
        let e = DesignStore::merge(&[a.clone(), b.clone()]).unwrap_err();
        assert!(e.to_string().contains("design point 1"), "{e}");
        // The same point with the same result in two shards is kept once.
        let m = DesignStore::merge(&[a.clone(), a.clone()]).unwrap();
        assert_eq!(m.runs.len(), 1);
        std::fs::write(b.join("runs.csv"), "index,wrong\n").unwrap();
        let e = DesignStore::load(&b).unwrap_err().to_string();
        assert!(
            e.contains("runs.csv line 1") && e.contains("expected the header"),
            "{e}"
        );
        let mut text = std::fs::read_to_string(a.join("runs.csv")).unwrap();
        text = text.replace(",arrested,", ",melted,");
        std::fs::write(b.join("runs.csv"), text).unwrap();
        let e = DesignStore::load(&b).unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("melted"), "{e}");
        for d in [a, b] {
            let _ = std::fs::remove_dir_all(d);
        }
    }
}
