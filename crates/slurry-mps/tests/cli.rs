//! End-to-end checks of the command-line contract (summary keys, CSV columns, errors).

use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_slurry-mps"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("slurry-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Run `slurry-mps ARGS --out DIR` (or with DIR as the last argument's value) and
/// require success.
fn run_ok(args: &[&str], dir: &std::path::Path) {
    let out = bin().args(args).arg(dir).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn summary(dir: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

#[test]
fn dambreak_writes_summary_front_csv_and_frames() {
    let d = tmp("dam");
    let out = bin()
        .args([
            "validate",
            "dambreak",
            "--spacing",
            "0.01",
            "--quiet",
            "--frames-every",
            "0.05",
            "--out",
        ])
        .arg(&d)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s = summary(&d);
    for k in [
        "particles",
        "steps",
        "wall_time_s",
        "max_front_error_percent",
    ] {
        assert!(s.get(k).is_some(), "missing {k}");
    }
    let csv = std::fs::read_to_string(d.join("front.csv")).unwrap();
    assert_eq!(csv.lines().next().unwrap(), "t_s,front_m,T,Z");
    assert!(csv.lines().count() > 10);
    let pvd = std::fs::read_to_string(d.join("frames/particles.pvd")).unwrap();
    assert!(pvd.contains("frame_00000.vtu"));
    assert!(d.join("monitor.csv").exists());
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("Martin & Moyce"), "{stdout}");
}

#[test]
fn hydrostatic_and_poiseuille_summary_keys() {
    let d = tmp("hydro");
    run_ok(
        &[
            "validate",
            "hydrostatic",
            "--dim",
            "2",
            "--spacing",
            "0.02",
            "--quiet",
            "--out",
        ],
        &d,
    );
    assert!(summary(&d)["pressure_error_percent"].as_f64().unwrap() < 5.0);
    let d = tmp("pois");
    run_ok(
        &[
            "validate",
            "poiseuille",
            "--viscosity-ratio",
            "100",
            "--spacing",
            "0.001",
            "--quiet",
            "--out",
        ],
        &d,
    );
    assert!(summary(&d)["l2_error_percent"].as_f64().is_some());
}

#[test]
fn bench_json_has_the_contract_keys() {
    let out = bin()
        .args([
            "bench",
            "--json",
            "--case",
            "dambreak2d-peer",
            "--steps",
            "2",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let c = &v["dambreak2d-peer"];
    assert_eq!(c["particles"].as_u64(), Some(23_865));
    for k in [
        "steps",
        "wall_time_s",
        "particle_steps_per_s",
        "ppe_iterations_mean",
        "viscous_iterations_mean",
    ] {
        assert!(c.get(k).is_some(), "missing {k}");
    }
}

fn fails_with(args: &[&str], config: Option<&str>, needle: &str) {
    let d = tmp("bad");
    std::fs::write(d.join("summary.json"), "{\"keep\": true}\n").unwrap();
    let mut cmd = bin();
    cmd.args(args).arg("--quiet").arg("--out").arg(&d);
    if let Some(c) = config {
        let f = d.join("case.toml");
        std::fs::write(&f, c).unwrap();
        cmd.arg("--config").arg(f);
    }
    let out = cmd.output().unwrap();
    assert!(!out.status.success(), "expected failure for {args:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(needle),
        "stderr should mention `{needle}`: {err}"
    );
    // Nothing already written is lost.
    assert_eq!(
        std::fs::read_to_string(d.join("summary.json")).unwrap(),
        "{\"keep\": true}\n"
    );
}

#[test]
fn bad_input_is_refused_with_a_clear_message() {
    fails_with(
        &["validate", "dambreak"],
        Some("[solver]\ncourant = 0.0\n"),
        "courant",
    );
    fails_with(
        &["validate", "dambreak"],
        Some("[case]\ndensity = -5.0\n"),
        "density",
    );
    fails_with(
        &["validate", "dambreak"],
        Some("[solver]\nspacing = 2.0\n"),
        "spacing",
    );
    fails_with(
        &["validate", "dambreak"],
        Some("[solver]\ncourrant = 0.2\n"),
        "courrant",
    );
    fails_with(
        &["validate", "hydrostatic"],
        Some("[case]\nviscosity = -1.0\n"),
        "viscosity",
    );
    fails_with(
        &["validate", "poiseuille", "--viscosity-ratio", "0.5"],
        None,
        "viscosity_ratio",
    );
    fails_with(&["validate", "hydrostatic", "--dim", "4"], None, "--dim");
    fails_with(
        &["validate", "dambreak", "--resume", "/nonexistent/run"],
        None,
        "resume",
    );
}

#[test]
fn killed_run_resumes_to_the_same_front() {
    let full = tmp("full");
    run_ok(
        &[
            "validate",
            "dambreak",
            "--spacing",
            "0.01",
            "--quiet",
            "--out",
        ],
        &full,
    );
    let part = tmp("part");
    run_ok(
        &[
            "validate",
            "dambreak",
            "--spacing",
            "0.01",
            "--quiet",
            "--checkpoint-every",
            "25",
            "--max-steps",
            "60",
            "--out",
        ],
        &part,
    );
    run_ok(
        &[
            "validate",
            "dambreak",
            "--spacing",
            "0.01",
            "--quiet",
            "--checkpoint-every",
            "25",
            "--resume",
        ],
        &part,
    );
    let a = std::fs::read_to_string(full.join("front.csv")).unwrap();
    let b = std::fs::read_to_string(part.join("front.csv")).unwrap();
    assert_eq!(a, b);
    assert_eq!(summary(&full)["steps"], summary(&part)["steps"]);
}

#[test]
fn mix_reports_the_paper_case() {
    let out = bin().args(["mix", "--case", "Case-2"]).output().unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rho = v["density_kg_m3"].as_f64().unwrap();
    assert!((rho - 1191.37).abs() < 0.05, "{rho}");
    let out = bin().args(["mix", "--case", "Case-9"]).output().unwrap();
    assert!(!out.status.success());
}
