//! End-to-end checks of `slurry-mps bleed-1d` (summary keys, CSV columns, comparison,
//! bad input).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_slurry-mps"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("slurry-cli-b1d-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> Output {
    bin().arg("bleed-1d").args(args).output().unwrap()
}

fn run_ok(args: &[&str]) -> Output {
    let out = run(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

/// Run with `args`, expect failure (exit code 1 for bad values, 2 for clap usage
/// errors) and a message containing `needle`.
fn fails_with(args: &[&str], needle: &str) {
    let out = run(args);
    let code = out.status.code();
    assert!(
        matches!(code, Some(1 | 2)),
        "{args:?} should fail: {code:?}"
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(needle), "{args:?}: {err}");
}

fn config(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

#[test]
fn writes_summary_kinetics_and_profile() {
    let d = tmp("run");
    let ds = d.to_str().unwrap();
    run_ok(&["--case", "Case-1", "--cells", "400", "--quiet", "--out", ds]);
    let s = summary(&d);
    assert_eq!(s["model"], "1d");
    for k in [
        "bleeding_rate_percent",
        "cement_bottom_vs_top_percent",
        "wall_time_s",
        "settling_diameter_um",
        "paper_table7_percent",
    ] {
        assert!(s[k].is_number(), "{k}: {}", s[k]);
    }
    assert!(s["settling_diameter_provenance"]
        .as_str()
        .unwrap()
        .contains("calibrated"));
    assert_eq!(s["measured"]["bleeding_rate_percent"], 2.5);
    for h in ["1", "3", "6", "12", "24"] {
        assert!(s["bleeding_percent_at_h"][h].is_number(), "{h}");
    }
    let br = s["bleeding_rate_percent"].as_f64().unwrap();
    assert!((br - s["bleeding_percent_at_h"]["24"].as_f64().unwrap()).abs() < 1e-12);
    // Calibrated on Case-1 time-dependent at 1000 cells; 400 cells stays close.
    assert!((br - 2.5).abs() < 0.15, "{br}");
    assert!(s["wall_time_s"].as_f64().unwrap() < 1.0);
    let k = std::fs::read_to_string(d.join("bleeding_kinetics.csv")).unwrap();
    assert!(k.starts_with("time_h,bleeding_percent\n"), "{k}");
    assert_eq!(k.lines().count(), 1 + 1 + 144); // header, t = 0, every 10 min
    let p = std::fs::read_to_string(d.join("profile.csv")).unwrap();
    assert!(p.starts_with("height_mm,cement,bentonite,water\n"));
    assert_eq!(p.lines().count(), 401);
}

#[test]
fn constant_viscosity_bleeds_more_and_diameter_option_applies() {
    let d = tmp("const");
    let ds = d.to_str().unwrap();
    let args = ["--case", "case-2", "--cells", "200", "--quiet", "--out", ds];
    run_ok(&args);
    let td = summary(&d)["bleeding_rate_percent"].as_f64().unwrap();
    run_ok(&[&args[..], &["--viscosity", "constant"]].concat());
    let s = summary(&d);
    assert_eq!(s["case"], "Case-2");
    assert_eq!(s["viscosity"], "constant");
    assert_eq!(s["paper_table7_percent"], 4.46);
    let c = s["bleeding_rate_percent"].as_f64().unwrap();
    assert!(c > td, "constant {c} vs time-dependent {td}");
    run_ok(&[&args[..], &["--settling-diameter-um", "300"]].concat());
    let s = summary(&d);
    assert_eq!(s["settling_diameter_um"], 300.0);
    assert!(s["settling_diameter_provenance"]
        .as_str()
        .unwrap()
        .starts_with("user"));
    assert!(s["bleeding_rate_percent"].as_f64().unwrap() < td);
}

#[test]
fn compare_runs_the_four_table7_cases() {
    let d = tmp("cmp");
    let out = run_ok(&["--compare", "--cells", "200", "--out", d.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("Case-2") && text.contains("constant"),
        "{text}"
    );
    let s = summary(&d);
    let runs = s["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 4);
    let names: Vec<String> = runs
        .iter()
        .map(|r| format!("{} {}", r["case"], r["viscosity"]))
        .collect();
    assert_eq!(
        names,
        [
            "\"Case-1\" \"time-dependent\"",
            "\"Case-1\" \"constant\"",
            "\"Case-2\" \"time-dependent\"",
            "\"Case-2\" \"constant\""
        ]
    );
    let sens = &s["sensitivity_case1_time_dependent"];
    let lo = sens["diameter_x0.7"]["bleeding_rate_percent"]
        .as_f64()
        .unwrap();
    let hi = sens["diameter_x1.3"]["bleeding_rate_percent"]
        .as_f64()
        .unwrap();
    assert!(lo < hi);
}

#[test]
fn calibrate_flag_reproduces_the_constant() {
    let d = tmp("cal");
    run_ok(&["--calibrate", "--quiet", "--out", d.to_str().unwrap()]);
    let s = summary(&d);
    let c = &s["calibration"];
    let fitted = c["settling_diameter_um"].as_f64().unwrap();
    let builtin = c["built_in_constant_um"].as_f64().unwrap();
    assert!(
        (fitted / builtin - 1.0).abs() < 0.005,
        "{fitted} vs {builtin}"
    );
    assert!((s["bleeding_rate_percent"].as_f64().unwrap() - 2.5).abs() < 0.05);
}

#[test]
fn bad_input_is_a_clear_error() {
    let d = tmp("bad");
    fails_with(&["--case", "Case-3"], "Case-3");
    let c = config(&d, "sum.toml", "[case]\nwater_volume_fraction = 0.80\n");
    fails_with(&["--config", &c], "sum of the volume fractions");
    let c = config(&d, "rho.toml", "[case]\ncement_density_kg_m3 = -3140.0\n");
    fails_with(&["--config", &c], "cement_density_kg_m3");
    let c = config(&d, "fill.toml", "[case]\nfill_height_m = 0.35\n");
    let ds = d.to_str().unwrap();
    fails_with(&["--config", &c, "--out", ds], "bag height");
    fails_with(&["--settling-diameter-um", "25000"], "column radius");
    fails_with(&["--settling-diameter-um=-5"], "settling-diameter-um");
    let c = config(&d, "unknown.toml", "[case]\nsettling_speed = 1.0\n");
    fails_with(&["--config", &c], "settling_speed");
    let c = config(&d, "table.toml", "[solver]\nspacing = 0.01\n");
    fails_with(&["--config", &c], "solver");
    fails_with(&["--cells", "3"], "cells");
    fails_with(&["--viscosity", "sometimes"], "sometimes");
    // Nothing was written by the failed run with --out.
    assert!(!d.join("summary.json").exists());
}

#[test]
fn help_lists_options_with_units() {
    let out = run_ok(&["--help"]);
    let h = String::from_utf8_lossy(&out.stdout);
    for k in [
        "--case",
        "--viscosity",
        "--cells",
        "--settling-diameter-um",
        "micrometres",
        "--config",
        "--out",
        "--quiet",
        "--compare",
        "--calibrate",
    ] {
        assert!(h.contains(k), "{k} missing from --help");
    }
}
