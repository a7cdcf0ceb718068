//! Small numeric CSV tables (time series of diagnostics).
//!
//! One header line of column names, then one line of comma-separated numbers per row.
//! Numbers are written so that reading them back gives the same `f64` bit for bit. The
//! whole table is rewritten atomically on every [`CsvTable::write`].

use super::atomic::write_atomic_with;
use super::text::Num;
use std::cmp::Ordering;
use std::io::{self, Write};
use std::path::Path;

/// A table of `f64` rows under a header of column names.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CsvTable {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl CsvTable {
    /// An empty table with the given column names.
    ///
    /// # Panics
    /// If `header` is empty or a name contains `,`, `"`, a line break, or starts with `#`.
    pub fn new(header: &[&str]) -> Self {
        assert!(!header.is_empty(), "CSV table needs at least one column");
        for h in header {
            assert!(
                !h.contains([',', '"', '\n', '\r']),
                "CSV column name {h:?} contains a comma, quote or line break"
            );
        }
        assert!(
            !header[0].starts_with('#'),
            "first CSV column name {:?} would read back as a comment",
            header[0]
        );
        Self {
            header: header.iter().map(|s| s.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// Column names.
    pub fn header(&self) -> &[String] {
        &self.header
    }

    /// All rows, each with one value per column.
    pub fn rows(&self) -> &[Vec<f64>] {
        &self.rows
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// True if there are no rows.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Index of the column called `name`, if any.
    pub fn column_index(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// Append a row.
    ///
    /// # Panics
    /// If `row.len()` differs from the number of columns.
    pub fn push(&mut self, row: Vec<f64>) {
        assert_eq!(
            row.len(),
            self.header.len(),
            "CSV row has {} values, the table has {} columns",
            row.len(),
            self.header.len()
        );
        self.rows.push(row);
    }

    /// Drop the rows whose value in `column` is greater than `value` (e.g. rows after the
    /// restart time); rows with NaN there are kept.
    ///
    /// # Panics
    /// If `column` is out of range.
    pub fn truncate_after(&mut self, column: usize, value: f64) {
        assert!(
            column < self.header.len(),
            "column {column} out of range ({} columns)",
            self.header.len()
        );
        self.rows
            .retain(|r| r[column].partial_cmp(&value) != Some(Ordering::Greater));
    }

    /// Write the table to `path`, replacing it atomically.
    pub fn write(&self, path: &Path) -> io::Result<()> {
        write_atomic_with(path, |w| {
            writeln!(w, "{}", self.header.join(","))?;
            for row in &self.rows {
                for (j, &x) in row.iter().enumerate() {
                    if j > 0 {
                        w.write_all(b",")?;
                    }
                    write!(w, "{}", Num(x))?;
                }
                w.write_all(b"\n")?;
            }
            Ok(())
        })
    }

    /// Read a table: the first line that is neither blank nor starts with `#` is the
    /// header, later such lines are rows. Fails with `InvalidData` (naming the file and
    /// line) on a non-numeric value or a row of the wrong length.
    pub fn read(path: &Path) -> io::Result<CsvTable> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| io::Error::new(e.kind(), format!("reading {}: {e}", path.display())))?;
        let bad = |line: usize, msg: String| {
            io::Error::new(
                io::ErrorKind::InvalidData,
                format!("{}:{line}: {msg}", path.display()),
            )
        };
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(i, l)| (i + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let (_, head) = lines
            .next()
            .ok_or_else(|| bad(1, "no header line".to_string()))?;
        let header: Vec<String> = head.split(',').map(|s| s.trim().to_string()).collect();
        let mut rows = Vec::new();
        for (no, line) in lines {
            let row = line
                .split(',')
                .map(|s| {
                    let s = s.trim();
                    s.parse::<f64>()
                        .map_err(|_| bad(no, format!("{s:?} is not a number")))
                })
                .collect::<io::Result<Vec<f64>>>()?;
            if row.len() != header.len() {
                return Err(bad(
                    no,
                    format!("{} values, header has {} columns", row.len(), header.len()),
                ));
            }
            rows.push(row);
        }
        Ok(CsvTable { header, rows })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::test_dir;

    #[test]
    fn write_read_round_trip_bit_exact() {
        let dir = test_dir("csv");
        let path = dir.join("diag/series.csv");
        let mut t = CsvTable::new(&["time_s", "kinetic_J", "max_p_Pa"]);
        t.push(vec![0.0, -0.0, 1e-300]);
        t.push(vec![0.1, 1.0 / 3.0, 2.5e20]);
        t.push(vec![0.2, f64::INFINITY, f64::MIN_POSITIVE]);
        t.write(&path).unwrap();
        let back = CsvTable::read(&path).unwrap();
        assert_eq!(back.header(), t.header());
        assert_eq!(back.len(), 3);
        for (a, b) in back.rows().iter().zip(t.rows()) {
            let a: Vec<u64> = a.iter().map(|x| x.to_bits()).collect();
            let b: Vec<u64> = b.iter().map(|x| x.to_bits()).collect();
            assert_eq!(a, b);
        }
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("time_s,kinetic_J,max_p_Pa\n0,-0,1e-300\n0.1,"));
        assert_eq!(back.column_index("max_p_Pa"), Some(2));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn read_skips_comments_and_truncate_drops_later_rows() {
        let dir = test_dir("csv-read");
        let path = dir.join("t.csv");
        std::fs::write(&path, "# a comment\nt, x\r\n0,1\n# mid\n\n0.5, 2\n1,3\n").unwrap();
        let mut t = CsvTable::read(&path).unwrap();
        assert_eq!(t.header(), ["t", "x"]);
        assert_eq!(t.rows(), [vec![0.0, 1.0], vec![0.5, 2.0], vec![1.0, 3.0]]);
        t.truncate_after(0, 0.5);
        assert_eq!(t.rows(), [vec![0.0, 1.0], vec![0.5, 2.0]]);
        t.push(vec![0.75, 4.0]);
        t.write(&path).unwrap();
        assert_eq!(CsvTable::read(&path).unwrap(), t);

        std::fs::write(&path, "t,x\n0,1,2\n").unwrap();
        let e = CsvTable::read(&path).unwrap_err();
        assert!(e.to_string().contains("t.csv:2"), "{e}");
        std::fs::write(&path, "t,x\n0,abc\n").unwrap();
        assert_eq!(
            CsvTable::read(&path).unwrap_err().kind(),
            io::ErrorKind::InvalidData
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    #[should_panic(expected = "2 values, the table has 3 columns")]
    fn push_wrong_length_panics() {
        CsvTable::new(&["a", "b", "c"]).push(vec![1.0, 2.0]);
    }
}
