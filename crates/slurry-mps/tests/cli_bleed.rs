//! End-to-end checks of `slurry-mps bleed` (the MPS bleeding model): summary keys, CSV
//! columns, bad input.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("slurry-cli-bleed-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_slurry-mps"))
        .arg("bleed")
        .args(args)
        .output()
        .unwrap()
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
}

fn fails_with(args: &[&str], needle: &str) {
    let out = run(args);
    assert_ne!(out.status.code(), Some(0), "{args:?} should fail");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(needle),
        "{args:?}: '{err}' does not mention '{needle}'"
    );
}

#[test]
fn coarse_run_writes_the_contract() {
    let d = tmp("run");
    let ds = d.to_str().unwrap();
    let out = run(&[
        "--case",
        "Case-1",
        "--viscosity",
        "time-dependent",
        "--particle-size",
        "5",
        "--time-scale",
        "400000",
        "--quiet",
        "--out",
        ds,
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s = summary(&d);
    assert_eq!(s["model"], "mps");
    let br = s["bleeding_rate_percent"].as_f64().unwrap();
    assert!((0.0..=100.0).contains(&br), "{br}");
    for h in ["1", "3", "6", "12", "24"] {
        assert!(
            s["bleeding_percent_at_h"][h].as_f64().unwrap() >= 0.0,
            "{h}"
        );
    }
    for k in [
        "cement_bottom_vs_top_percent",
        "wall_time_s",
        "particles",
        "steps",
    ] {
        assert!(s[k].is_number(), "{k}");
    }
    assert_eq!(s["phase_counts_initial"], s["phase_counts_final"]);
    let kin = std::fs::read_to_string(d.join("bleeding_kinetics.csv")).unwrap();
    assert!(kin.starts_with("time_h,bleeding_percent,deficit_percent"));
    let prof = std::fs::read_to_string(d.join("profile.csv")).unwrap();
    assert!(prof.starts_with("height_mm,water_fraction,water,cement,bentonite"));
}

#[test]
fn bad_input_is_an_error() {
    let d = tmp("bad");
    let cfg = |name: &str, text: &str| {
        let p = d.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let fr = cfg("fr.toml", "[case]\nwater_volume_fraction = 0.95\n");
    fails_with(
        &["--config", &fr, "--particle-size", "5"],
        "sum of the volume fractions",
    );
    let rho = cfg("rho.toml", "[case]\ncement_density_kg_m3 = -2849.0\n");
    fails_with(
        &["--config", &rho, "--particle-size", "5"],
        "cement_density_kg_m3",
    );
    let h = cfg("h.toml", "[case]\nfill_height_m = 0.35\n");
    fails_with(&["--config", &h, "--particle-size", "5"], "bag height");
    fails_with(&["--particle-size", "25"], "column radius");
    fails_with(&["--case", "Case-9", "--particle-size", "5"], "Case-9");
    let unk = cfg("unk.toml", "[case]\nno_such_key = 1\n");
    fails_with(&["--config", &unk], "no_such_key");
}
