//! Targets of the inverse analysis: the paper's measured spreads, or a measurement CSV.

use crate::emulator::model::DENSITY_RANGE_KG_M3;
use crate::inverse::Target;
use crate::mix::{paper_case, MixError};
use crate::paper::paper;
use crate::temperature::{equivalent_age_min, TemperatureError};

/// The paper's stoppage time (Table 5: 0.3–0.4 s at every age) as a target: the middle (s).
pub const PAPER_STOP_TIME_S: f64 = 0.35;

/// Half the paper's stoppage-time range (s): the scatter used for the η uncertainty.
pub const PAPER_STOP_SCATTER_S: f64 = 0.05;

/// The targets of one inversion batch and where they come from (for reports).
#[derive(Clone, Debug, PartialEq)]
pub struct Targets {
    /// One target per case and age, in input order.
    pub targets: Vec<Target>,
    /// Where the targets come from, e.g. "user CSV data.csv".
    pub source: String,
}

/// A measurement CSV that cannot be read as targets. `line` is 1-based.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TargetError {
    /// The file has no header line.
    #[error("line 1: empty file: expected the header case,age_min,spread_mm[,stop_time_s,density_kg_m3]")]
    Empty,
    /// The header misses a required column.
    #[error("line {line}: missing column(s) {missing} in the header '{header}' (expected case,age_min,spread_mm[,stop_time_s,density_kg_m3])")]
    MissingColumns {
        /// Line of the header.
        line: usize,
        /// The missing columns, comma separated.
        missing: String,
        /// The header as written.
        header: String,
    },
    /// The header names a column that is not allowed.
    #[error(
        "line {line}: unknown column '{column}' (allowed: case, age_min, spread_mm, stop_time_s, density_kg_m3)"
    )]
    UnknownColumn {
        /// Line of the header.
        line: usize,
        /// The column.
        column: String,
    },
    /// A row is wrong (wrong field count, a value that is not a number or out of range).
    #[error("line {line}: {message}")]
    Row {
        /// Line of the row.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// The file has a header but no data rows.
    #[error("line {line}: the file has a header but no data rows")]
    NoRows {
        /// Line of the header.
        line: usize,
    },
}

fn row_err(line: usize, message: impl Into<String>) -> TargetError {
    TargetError::Row {
        line,
        message: message.into(),
    }
}

/// The columns a measurement CSV may have (the first three are required).
const COLUMNS: [&str; 5] = [
    "case",
    "age_min",
    "spread_mm",
    "stop_time_s",
    "density_kg_m3",
];

/// Column positions of a measurement CSV.
struct Columns {
    n: usize,
    names: String,
    case: usize,
    age: usize,
    spread: usize,
    stop: Option<usize>,
    density: Option<usize>,
}

impl Columns {
    fn parse(line: usize, header: &str) -> Result<Self, TargetError> {
        let cols: Vec<String> = header.split(',').map(|c| c.trim().to_lowercase()).collect();
        let find = |name: &str| cols.iter().position(|c| c == name);
        let missing: Vec<&str> = ["case", "age_min", "spread_mm"]
            .into_iter()
            .filter(|c| find(c).is_none())
            .collect();
        if !missing.is_empty() {
            return Err(TargetError::MissingColumns {
                line,
                missing: missing.join(", "),
                header: header.to_string(),
            });
        }
        if let Some(c) = cols.iter().find(|c| !COLUMNS.contains(&c.as_str())) {
            return Err(TargetError::UnknownColumn {
                line,
                column: c.clone(),
            });
        }
        Ok(Self {
            n: cols.len(),
            names: cols.join(","),
            case: find("case").unwrap_or(0),
            age: find("age_min").unwrap_or(0),
            spread: find("spread_mm").unwrap_or(0),
            stop: find("stop_time_s"),
            density: find("density_kg_m3"),
        })
    }
}

/// One data row read into a target; `cylinder_mm` is the smallest possible spread.
fn parse_row(n: usize, l: &str, c: &Columns, cylinder_mm: f64) -> Result<Target, TargetError> {
    let f: Vec<&str> = l.split(',').map(str::trim).collect();
    if f.len() != c.n {
        return Err(row_err(
            n,
            format!("expected {} fields ({}), found {}", c.n, c.names, f.len()),
        ));
    }
    let num = |i: usize, name: &str| -> Result<f64, TargetError> {
        let v: f64 = f[i]
            .parse()
            .map_err(|_| row_err(n, format!("{name} '{}' is not a number", f[i])))?;
        if !v.is_finite() {
            return Err(row_err(n, format!("{name} = {v} is not finite")));
        }
        Ok(v)
    };
    let case = f[c.case].to_string();
    if case.is_empty() {
        return Err(row_err(n, "empty case name"));
    }
    let age = num(c.age, "age_min")?;
    if age < 0.0 {
        return Err(row_err(n, format!("age_min = {age} is negative")));
    }
    let spread = num(c.spread, "spread_mm")?;
    if spread <= 0.0 {
        return Err(row_err(n, format!("spread_mm = {spread} must be positive")));
    }
    if spread <= cylinder_mm {
        return Err(row_err(
            n,
            format!(
                "spread_mm = {spread} is not larger than the {cylinder_mm} mm cylinder: \
                 a slurry cannot spread to less than the cylinder it leaves"
            ),
        ));
    }
    let stop = match c.stop {
        Some(i) if !f[i].is_empty() => {
            let s = num(i, "stop_time_s")?;
            if s <= 0.0 {
                return Err(row_err(n, format!("stop_time_s = {s} must be positive")));
            }
            Some(s)
        }
        _ => None,
    };
    let density = match c.density {
        Some(i) if !f[i].is_empty() => {
            let d = num(i, "density_kg_m3")?;
            let (lo, hi) = DENSITY_RANGE_KG_M3;
            if !(lo..=hi).contains(&d) {
                return Err(row_err(
                    n,
                    format!(
                        "density_kg_m3 = {d} is outside the emulator's validated range \
                         {lo}–{hi} kg/m³"
                    ),
                ));
            }
            Some(d)
        }
        _ => None,
    };
    Ok(Target {
        case,
        age_min: age,
        spread_m: spread * 1e-3,
        stop_time_s: stop,
        density_kg_m3: density,
    })
}

/// Parse a measurement CSV (`case,age_min,spread_mm[,stop_time_s,density_kg_m3]`, any column order,
/// blank lines and `#` comments skipped). `cylinder_mm` is the smallest possible spread;
/// ages must increase within a case. Errors name the line.
pub fn parse_targets(text: &str, cylinder_mm: f64) -> Result<Vec<Target>, TargetError> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let (hline, header) = lines.next().ok_or(TargetError::Empty)?;
    let cols = Columns::parse(hline, header)?;
    let mut out: Vec<Target> = Vec::new();
    let mut last: Vec<(String, f64, usize)> = Vec::new();
    for (n, l) in lines {
        let t = parse_row(n, l, &cols, cylinder_mm)?;
        if let Some((_, prev, pl)) = last.iter().find(|(c, _, _)| *c == t.case) {
            if t.age_min <= *prev {
                return Err(row_err(
                    n,
                    format!(
                        "ages out of order: {} at age_min = {} after {prev} (line {pl}); \
                         ages must increase within a case",
                        t.case, t.age_min
                    ),
                ));
            }
        }
        last.retain(|(c, _, _)| *c != t.case);
        last.push((t.case.clone(), t.age_min, n));
        out.push(t);
    }
    if out.is_empty() {
        return Err(TargetError::NoRows { line: hline });
    }
    Ok(out)
}

/// The paper's measured spreads (Section 4.1) as targets with the stoppage time
/// [`PAPER_STOP_TIME_S`] (Table 5), for `case` (a name or `all`), sorted by age per case.
pub fn paper_targets(case: &str) -> Result<Targets, MixError> {
    let p = paper();
    let names: Vec<String> = if case.eq_ignore_ascii_case("all") {
        p.case_names().iter().map(|s| s.to_string()).collect()
    } else {
        vec![paper_case(case)?.name]
    };
    let mut out = Vec::new();
    for name in names {
        let mut ms: Vec<_> = p.flow_measurements_for(&name).collect();
        ms.sort_by(|a, b| a.age_min.total_cmp(&b.age_min));
        for m in ms {
            out.push(Target {
                case: name.clone(),
                age_min: m.age_min,
                spread_m: m.spread_mm * 1e-3,
                stop_time_s: Some(PAPER_STOP_TIME_S),
                density_kg_m3: None,
            });
        }
    }
    Ok(Targets {
        targets: out,
        source: "paper: spreads of Section 4.1, stoppage time 0.35 s (Table 5: 0.3-0.4 s)".into(),
    })
}

impl Targets {
    /// Measurements taken at `temperature_c`: the ages become Arrhenius equivalent ages
    /// at 20 °C (the reference of Table 8 and of the ageing fits); the inversion itself
    /// (spread → τy, stop time → η) does not depend on the age.
    pub fn to_equivalent_ages(&mut self, temperature_c: f64) -> Result<(), TemperatureError> {
        for t in self.targets.iter_mut() {
            t.age_min = equivalent_age_min(t.age_min, temperature_c)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_ok_with_optional_stop() {
        let t = parse_targets(
            "case,age_min,spread_mm,stop_time_s\nA,0,245,0.35\nA,60,215,\n# c\nB,0,240,0.3\n",
            80.0,
        )
        .unwrap();
        assert_eq!(t.len(), 3);
        assert_eq!(t[1].stop_time_s, None);
        assert_eq!(t[2].stop_time_s, Some(0.3));
        assert!((t[0].spread_m - 0.245).abs() < 1e-12);
        // Any column order.
        let t = parse_targets("spread_mm,case,age_min\n200,A,5\n", 80.0).unwrap();
        assert_eq!((t[0].case.as_str(), t[0].age_min), ("A", 5.0));
    }

    #[test]
    fn csv_density_column_sets_the_flow_density() {
        let t = parse_targets(
            "case,age_min,spread_mm,density_kg_m3\nmine,0,245,1500\nmine,60,215,\n",
            80.0,
        )
        .unwrap();
        assert_eq!(t[0].density_kg_m3, Some(1500.0));
        assert_eq!(t[0].flow_config().density_kg_m3, 1500.0);
        // An empty cell: the case's density (1191 for a case not in the paper).
        assert_eq!(t[1].density_kg_m3, None);
        assert_eq!(t[1].flow_config().density_kg_m3, 1191.0);
        let e = parse_targets("case,age_min,spread_mm,density_kg_m3\nA,0,245,2900\n", 80.0)
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "line 2: density_kg_m3 = 2900 is outside the emulator's validated range \
             1000–2000 kg/m³"
        );
    }

    #[test]
    fn csv_errors_name_the_line() {
        let e = parse_targets("case,age_min\nA,0\n", 80.0).unwrap_err();
        assert!(
            e.to_string()
                .contains("line 1: missing column(s) spread_mm"),
            "{e}"
        );
        let e = parse_targets("case,age_min,spread_mm\nA,0,245\nA,10,-5\n", 80.0).unwrap_err();
        assert!(e.to_string().starts_with("line 3: spread_mm = -5"), "{e}");
        let e = parse_targets("case,age_min,spread_mm\nA,0,70\n", 80.0).unwrap_err();
        assert!(e.to_string().contains("line 2") && e.to_string().contains("80 mm cylinder"));
        let e = parse_targets(
            "case,age_min,spread_mm\nA,30,245\nB,0,200\nA,10,215\n",
            80.0,
        )
        .unwrap_err();
        assert!(
            e.to_string().starts_with("line 4: ages out of order"),
            "{e}"
        );
        assert_eq!(parse_targets("", 80.0), Err(TargetError::Empty));
        assert_eq!(
            parse_targets("# x\ncase,age_min,spread_mm\n", 80.0),
            Err(TargetError::NoRows { line: 2 })
        );
        assert!(matches!(
            parse_targets("case,age_min,spread_mm,x\n", 80.0),
            Err(TargetError::UnknownColumn { line: 1, .. })
        ));
    }

    #[test]
    fn paper_targets_are_the_section_4_1_spreads() {
        let t = paper_targets("all").unwrap().targets;
        let got: Vec<(&str, f64, f64)> = t
            .iter()
            .map(|t| (t.case.as_str(), t.age_min, t.spread_m * 1e3))
            .collect();
        assert_eq!(got.len(), 5);
        assert_eq!(got[0], ("Case-1", 0.0, 245.0));
        assert_eq!(got[1], ("Case-1", 60.0, 215.0));
        assert_eq!((got[4].0, got[4].1), ("Case-2", 60.0));
        assert!((got[4].2 - 160.0).abs() < 1e-9);
        assert!(t.iter().all(|t| t.stop_time_s == Some(0.35)));
        assert_eq!(paper_targets("case-2").unwrap().targets.len(), 3);
        assert!(paper_targets("Case-7").is_err());
    }
}
