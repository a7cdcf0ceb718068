//! Helpers shared by the command-line test files: the binary, running it, temporary
//! output directories, reading summary.json, comparing with recorded values.
#![allow(dead_code)] // each test binary uses its own subset

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `slurry-mps` binary built for this test run.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_slurry-mps"))
}

/// Run `slurry-mps ARGS` and return its output (whatever the exit status).
pub fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

/// Run `slurry-mps ARGS`, require success, return the output.
pub fn run_ok(args: &[&str]) -> Output {
    let out = run(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Run `slurry-mps ARGS --quiet --out DIR`, require success, return summary.json.
pub fn run_summary(args: &[&str], dir: &Path) -> serde_json::Value {
    let mut all = args.to_vec();
    all.extend(["--quiet", "--out", s(dir)]);
    run_ok(&all);
    summary(dir)
}

/// Expect failure (exit 1 for bad values, 2 for clap usage errors) with `needle` in
/// the message on stderr.
pub fn fails_with(args: &[&str], needle: &str) {
    let out = run(args);
    let code = out.status.code();
    assert!(
        matches!(code, Some(1 | 2)),
        "{args:?} should fail: {code:?}"
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(needle), "{args:?}: {err}");
}

/// A temporary directory that is removed when it goes out of scope, unless the test is
/// failing (then it stays, for inspection). Derefs to its path.
pub struct TempDir(PathBuf);

impl std::ops::Deref for TempDir {
    type Target = Path;

    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for TempDir {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        if !std::thread::panicking() {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// A fresh, empty temporary directory unique to this test process and `name`, removed
/// at the end of the test if it passes.
pub fn tmp(name: &str) -> TempDir {
    let d = std::env::temp_dir().join(format!("slurry-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    TempDir(d)
}

/// Write `text` to `dir/name` and return the path as a string (config files, CSV data).
pub fn write_file(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

/// A path as a command-line argument.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Parse a JSON file.
pub fn read_json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// `dir/summary.json`.
pub fn summary(dir: &Path) -> serde_json::Value {
    read_json(&dir.join("summary.json"))
}

/// The number at `path` (object keys or array indices) in `v`; panics with the path.
pub fn num(v: &serde_json::Value, path: &[&str]) -> f64 {
    let mut x = v;
    for k in path {
        x = match k.parse::<usize>() {
            Ok(i) if x.is_array() => &x[i],
            _ => x
                .get(k)
                .unwrap_or_else(|| panic!("missing {path:?} at {k}")),
        };
    }
    x.as_f64()
        .unwrap_or_else(|| panic!("{path:?} = {x} is not a number"))
}

/// Relative tolerance for a quantity that is bit-reproducible on this machine and across
/// thread counts: a few rounding steps of the summary's decimal printing and of other
/// platforms' libm, far below any physical change.
pub const REPRODUCIBLE: f64 = 1e-9;

/// Assert `got` is within `rel` (relative) of the recorded value `want`.
#[track_caller]
pub fn assert_recorded(what: &str, got: f64, want: f64, rel: f64) {
    let err = (got - want).abs() / want.abs().max(f64::MIN_POSITIVE);
    // SLURRY_RECORD=1 prints the recorded and the new value instead of failing (for
    // re-recording after a deliberate change of arithmetic; see tools/re-record.py).
    if std::env::var_os("SLURRY_RECORD").is_some() && err > rel {
        println!("RECORD {what} {want:?} {got:?}");
        return;
    }
    assert!(
        err <= rel,
        "{what} = {got:.12e}, recorded {want:.12e} (relative difference {err:.2e} > {rel:.0e})"
    );
}

/// Assert the number at `path` in `v` is within `rel` of the recorded `want`.
#[track_caller]
pub fn assert_at(v: &serde_json::Value, path: &[&str], want: f64, rel: f64) {
    assert_recorded(&path.join("."), num(v, path), want, rel);
}

/// Path of a file in the repository's examples/ directory.
pub fn example(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
        .to_string_lossy()
        .into_owned()
}
