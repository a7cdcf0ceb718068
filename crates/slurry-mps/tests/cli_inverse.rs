//! End-to-end checks of `slurry-mps invert` (bad input, one small inversion and its
//! cache) and of `slurry-mps reproduce --help`. The whole `reproduce` is too slow for CI
//! (minutes); docs/inverse-and-reproduce.md records its measured wall time.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_slurry-mps"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("slurry-cli-inverse-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Run `invert --data FILE` with `text` as the file; no simulation happens when the file
/// is rejected.
fn invert_csv(name: &str, text: &str) -> (Output, PathBuf) {
    let d = tmp(name);
    let f = d.join("data.csv");
    std::fs::write(&f, text).unwrap();
    let out = bin()
        .args(["invert", "--quiet", "--data"])
        .arg(&f)
        .arg("--cache")
        .arg(d.join("cache"))
        .output()
        .unwrap();
    (out, d)
}

fn assert_rejected(out: &Output, needles: &[&str]) {
    assert_eq!(out.status.code(), Some(1), "should fail");
    let err = String::from_utf8_lossy(&out.stderr);
    for n in needles {
        assert!(err.contains(n), "stderr lacks {n:?}:\n{err}");
    }
}

#[test]
fn csv_missing_column_names_the_header_line() {
    let (out, _) = invert_csv("missing", "# my data\ncase,age_min,stop_time_s\nA,0,0.3\n");
    assert_rejected(&out, &["line 2", "missing column(s) spread_mm"]);
}

#[test]
fn csv_negative_spread_names_the_line() {
    let (out, _) = invert_csv(
        "negative",
        "case,age_min,spread_mm,stop_time_s\nA,0,245,0.35\nA,30,-200,0.35\n",
    );
    assert_rejected(&out, &["line 3", "spread_mm = -200 must be positive"]);
}

#[test]
fn csv_spread_below_cylinder_names_the_line() {
    let (out, _) = invert_csv("small", "case,age_min,spread_mm\nA,0,245\nB,0,75\n");
    assert_rejected(&out, &["line 3", "spread_mm = 75", "80 mm cylinder"]);
}

#[test]
fn csv_ages_out_of_order_names_the_line() {
    let (out, _) = invert_csv(
        "order",
        "case,age_min,spread_mm\nA,0,245\nA,60,215\nB,0,240\nA,30,230\n",
    );
    assert_rejected(&out, &["line 5", "ages out of order", "after 60 (line 3)"]);
}

#[test]
fn csv_bad_number_and_field_count_name_the_line() {
    let (out, _) = invert_csv("nan", "case,age_min,spread_mm\nA,zero,245\n");
    assert_rejected(&out, &["line 2", "age_min 'zero' is not a number"]);
    let (out, _) = invert_csv("fields", "case,age_min,spread_mm\nA,0\n");
    assert_rejected(&out, &["line 2", "expected 3 fields"]);
}

#[test]
fn particle_size_must_be_below_a_tenth_of_the_cylinder() {
    let out = bin()
        .args(["invert", "--quiet", "--particle-size", "8"])
        .output()
        .unwrap();
    assert_rejected(&out, &["--particle-size = 8 mm", "below 8 mm"]);
}

fn read_json(p: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// One point, spread only, coarse particles and a 3 % tolerance: a few forward runs
/// (about 20 s). The second call is served entirely from the cache.
#[test]
fn small_inversion_matches_the_spread_and_caches_its_runs() {
    let d = tmp("run");
    let f = d.join("one.csv");
    std::fs::write(&f, "case,age_min,spread_mm\nCase-1,0,230\n").unwrap();
    let run = |out: &Path| {
        let o = bin()
            .args([
                "invert",
                "--quiet",
                "--particle-size",
                "7.5",
                "--spread-tol-percent",
                "3",
                "--data",
            ])
            .arg(&f)
            .arg("--cache")
            .arg(d.join("cache"))
            .arg("--out")
            .arg(out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        read_json(&out.join("summary.json"))
    };
    let s1 = run(&d.join("a"));
    let inv = &s1["inverse"][0];
    assert_eq!(inv["case"], "Case-1");
    let meas = inv["spread_measured_mm"].as_f64().unwrap();
    let sim = inv["spread_simulated_mm"].as_f64().unwrap();
    assert_eq!(meas, 230.0);
    assert!((sim - meas).abs() <= 0.03 * meas, "{sim} vs {meas}");
    let ty = inv["yield_stress_pa"].as_f64().unwrap();
    assert!(ty > 0.5 && ty < 200.0, "{ty}");
    assert_eq!(inv["plastic_viscosity_pa_s"].as_f64().unwrap(), 0.3);
    assert_eq!(inv["viscosity_status"], "no target");
    assert!(inv["stop_time_simulated_s"].is_number() || inv["stop_time_simulated_s"].is_null());
    assert_eq!(inv["paper_table8_yield_stress_pa"].as_f64(), Some(1.8));
    let sims = s1["simulations"].as_u64().unwrap();
    assert!((1..=10).contains(&sims), "{sims}");
    for name in [
        "forward_runs.csv",
        "table8.csv",
        "figures/fig13_yield_stress_vs_age.png",
        "figures/fig13_yield_stress_vs_age.svg",
        "figures/fig14_plastic_viscosity_vs_age.png",
        "figures/fig14_plastic_viscosity_vs_age.svg",
    ] {
        assert!(d.join("a").join(name).is_file(), "{name}");
    }
    let runs = std::fs::read_to_string(d.join("a/forward_runs.csv")).unwrap();
    assert_eq!(runs.lines().count() as u64, 1 + sims);
    // Again: instant, from the cache, same numbers.
    let s2 = run(&d.join("b"));
    assert_eq!(s2["simulations"].as_u64(), Some(0));
    assert_eq!(s2["cache_hits"].as_u64(), Some(sims));
    assert_eq!(s2["inverse"][0]["yield_stress_pa"], inv["yield_stress_pa"]);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn reproduce_help_lists_its_options() {
    let o = bin().args(["reproduce", "--help"]).output().unwrap();
    assert!(o.status.success());
    let s = String::from_utf8_lossy(&o.stdout);
    for opt in ["--quick", "--fidelity", "--out", "--quiet", "out/reproduce"] {
        assert!(s.contains(opt), "help lacks {opt}:\n{s}");
    }
}

#[test]
fn reproduce_refuses_an_impossible_temperature() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_slurry-mps"))
        .args(["reproduce", "--temperature", "99", "--quiet", "--out"])
        .arg(std::env::temp_dir().join(format!("slurry-repro-temp-{}", std::process::id())))
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("temperature"));
}
