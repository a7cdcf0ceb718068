//! ParaView collection index (`.pvd`) listing the snapshot files of a run with their times.
//!
//! The index is rewritten atomically after every change, so a run that is killed at any
//! point still leaves a valid `.pvd` listing all snapshots written so far.

use super::atomic::write_atomic;
use super::text::{escape_xml, find_tags, Num};
use std::cmp::Ordering;
use std::io;
use std::path::{Component, Path, PathBuf};

/// One snapshot listed in a [`PvdIndex`].
#[derive(Clone, Debug, PartialEq)]
pub struct PvdEntry {
    /// Simulation time of the snapshot (s).
    pub time_s: f64,
    /// File name relative to the index's directory, with `/` separators.
    pub file: String,
}

/// The `.pvd` index `{dir}/{name}.pvd` of a series of snapshots in `dir`.
#[derive(Clone, Debug)]
pub struct PvdIndex {
    dir: PathBuf,
    name: String,
    entries: Vec<PvdEntry>,
}

impl PvdIndex {
    /// An empty index for `{dir}/{name}.pvd`. Nothing is written until [`PvdIndex::add`].
    pub fn new(dir: &Path, name: &str) -> Self {
        Self {
            dir: dir.to_path_buf(),
            name: name.to_string(),
            entries: Vec::new(),
        }
    }

    /// Read an existing `{dir}/{name}.pvd` (as written by this type) to continue it, e.g.
    /// on restart; combine with [`PvdIndex::truncate_after`]. Fails with `NotFound` if the
    /// file does not exist and `InvalidData` if it is not a VTK collection.
    pub fn load(dir: &Path, name: &str) -> io::Result<Self> {
        let mut index = Self::new(dir, name);
        let path = index.path();
        let text = std::fs::read_to_string(&path)
            .map_err(|e| io::Error::new(e.kind(), format!("reading {}: {e}", path.display())))?;
        let bad = |msg: String| {
            io::Error::new(
                io::ErrorKind::InvalidData,
                format!("{}: {msg}", path.display()),
            )
        };
        let is_collection = find_tags(&text, "VTKFile")
            .first()
            .is_some_and(|t| t.get("type") == Some("Collection"));
        if !is_collection {
            return Err(bad("not a VTK Collection file".to_string()));
        }
        for tag in find_tags(&text, "DataSet") {
            let time = tag.get("timestep").unwrap_or("");
            let time_s = time
                .parse::<f64>()
                .map_err(|_| bad(format!("bad DataSet timestep {time:?}")))?;
            let file = tag
                .get("file")
                .ok_or_else(|| bad("DataSet without file".to_string()))?
                .to_string();
            index.entries.push(PvdEntry { time_s, file });
        }
        Ok(index)
    }

    /// Path of the index file, `{dir}/{name}.pvd`.
    pub fn path(&self) -> PathBuf {
        self.dir.join(format!("{}.pvd", self.name))
    }

    /// The snapshots listed so far, in the order they were added.
    pub fn entries(&self) -> &[PvdEntry] {
        &self.entries
    }

    /// List snapshot `file_name` at time `time_s` (s) and rewrite the index atomically.
    ///
    /// `file_name` is relative to the index's directory; an absolute path inside that
    /// directory is made relative, any other absolute path (or one with `..`) is rejected
    /// with `InvalidInput`. An earlier entry for the same file is replaced (a restarted run
    /// rewriting a snapshot). If the write fails the entry is still kept in memory and
    /// goes out with the next successful write.
    pub fn add(&mut self, time_s: f64, file_name: &str) -> io::Result<()> {
        let file = self.relative(file_name)?;
        self.entries.retain(|e| e.file != file);
        self.entries.push(PvdEntry { time_s, file });
        self.write()
    }

    /// Drop the entries with time > `time_s` (s), e.g. when restarting from a checkpoint at
    /// that time, and rewrite the index atomically.
    pub fn truncate_after(&mut self, time_s: f64) -> io::Result<()> {
        self.entries
            .retain(|e| e.time_s.partial_cmp(&time_s) != Some(Ordering::Greater));
        self.write()
    }

    /// Rewrite `{dir}/{name}.pvd` atomically from the current entries.
    pub fn write(&self) -> io::Result<()> {
        let mut s = String::from(
            "<?xml version=\"1.0\"?>\n\
             <VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  \
             <Collection>\n",
        );
        for e in &self.entries {
            s.push_str(&format!(
                "    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{}\"/>\n",
                Num(e.time_s),
                escape_xml(&e.file)
            ));
        }
        s.push_str("  </Collection>\n</VTKFile>\n");
        write_atomic(&self.path(), s.as_bytes())
    }

    /// `file_name` as a `/`-separated path relative to the index's directory.
    fn relative(&self, file_name: &str) -> io::Result<String> {
        let p = Path::new(file_name);
        let bad = || {
            io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "snapshot {file_name:?} is not a path inside {}",
                    self.dir.display()
                ),
            )
        };
        let rel = if p.is_absolute() {
            p.strip_prefix(&self.dir).map_err(|_| bad())?
        } else {
            p
        };
        let mut parts = Vec::new();
        for c in rel.components() {
            match c {
                Component::Normal(s) => parts.push(s.to_str().ok_or_else(bad)?),
                Component::CurDir => {}
                _ => return Err(bad()),
            }
        }
        if parts.is_empty() {
            return Err(bad());
        }
        Ok(parts.join("/"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::test_dir;

    #[test]
    fn add_rewrites_and_load_restores() {
        let dir = test_dir("pvd");
        let mut idx = PvdIndex::new(&dir, "run");
        for (i, t) in [0.0, 0.1, 0.2, 1.0 / 3.0, 2.5e-7].iter().enumerate() {
            idx.add(*t, &format!("vtu/run_{i:06}.vtu")).unwrap();
            // Valid after every call.
            let back = PvdIndex::load(&dir, "run").unwrap();
            assert_eq!(back.entries(), idx.entries());
        }
        let text = std::fs::read_to_string(dir.join("run.pvd")).unwrap();
        assert!(text
            .contains(r#"<DataSet timestep="0.1" group="" part="0" file="vtu/run_000001.vtu"/>"#));
        assert!(text.trim_end().ends_with("</VTKFile>"));
        assert_eq!(idx.entries()[3].time_s.to_bits(), (1.0f64 / 3.0).to_bits());

        let mut back = PvdIndex::load(&dir, "run").unwrap();
        back.truncate_after(0.1).unwrap();
        let files: Vec<&str> = back.entries().iter().map(|e| e.file.as_str()).collect();
        assert_eq!(
            files,
            [
                "vtu/run_000000.vtu",
                "vtu/run_000001.vtu",
                "vtu/run_000004.vtu"
            ]
        );
        // Re-adding a file replaces its entry.
        back.add(0.15, "vtu/run_000001.vtu").unwrap();
        back.add(0.2, "./vtu/run_000002.vtu").unwrap();
        let again = PvdIndex::load(&dir, "run").unwrap();
        assert_eq!(again.entries().len(), 4);
        assert_eq!(again.entries()[2].time_s, 0.15);
        assert_eq!(again.entries()[3].file, "vtu/run_000002.vtu");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn paths_are_relative_and_escaped() {
        let dir = test_dir("pvd-rel");
        let mut idx = PvdIndex::new(&dir, "s");
        idx.add(1.0, dir.join("a&b.vtu").to_str().unwrap()).unwrap();
        assert_eq!(idx.entries()[0].file, "a&b.vtu");
        assert!(std::fs::read_to_string(idx.path())
            .unwrap()
            .contains("file=\"a&amp;b.vtu\""));
        assert_eq!(
            PvdIndex::load(&dir, "s").unwrap().entries()[0].file,
            "a&b.vtu"
        );
        for bad in ["/elsewhere/x.vtu", "../x.vtu", ""] {
            assert_eq!(
                idx.add(2.0, bad).unwrap_err().kind(),
                io::ErrorKind::InvalidInput
            );
        }
        assert_eq!(
            PvdIndex::load(&dir, "missing").unwrap_err().kind(),
            io::ErrorKind::NotFound
        );
        std::fs::write(dir.join("junk.pvd"), "hello").unwrap();
        assert_eq!(
            PvdIndex::load(&dir, "junk").unwrap_err().kind(),
            io::ErrorKind::InvalidData
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
