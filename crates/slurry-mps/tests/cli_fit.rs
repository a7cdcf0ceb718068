//! End-to-end checks of `slurry-mps fit`: summary keys, the paper-consistency
//! numbers, working times and the error on an unknown case.

use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_slurry-mps"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("slurry-cli-fit-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn num(v: &serde_json::Value, path: &[&str]) -> f64 {
    let mut x = v;
    for k in path {
        x = x
            .get(k)
            .unwrap_or_else(|| panic!("missing {path:?} at {k}"));
    }
    x.as_f64()
        .unwrap_or_else(|| panic!("{path:?} = {x} is not a number"))
}

#[test]
fn fit_all_writes_summary_with_stable_keys() {
    let d = tmp("all");
    let out = bin().args(["fit", "--out"]).arg(&d).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("Case-1") && stdout.contains("Case-2"),
        "{stdout}"
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
    assert_eq!(num(&s, &["threshold_mm"]), 180.0);
    for case in ["Case-1", "Case-2"] {
        let c = &s["cases"][case];
        for k in ["f0_mm", "f_inf_mm", "alpha", "b", "r_squared"] {
            num(c, &["eq8", k]);
        }
        assert!(c["eq8"]["fixed"].is_array());
        for k in [
            "tau_y0_pa",
            "delta_tau_y_pa",
            "tau_min",
            "beta",
            "r_squared",
        ] {
            num(c, &["eq9", k]);
        }
        assert!(c["eq9"]["std_errors"].is_object());
        for k in ["tau_y0_pa", "a_thix_pa_per_min", "r_squared"] {
            num(c, &["linear_buildup", k]);
        }
        assert!(c["eq9"]["at_24h"]["extrapolated"].as_bool().unwrap());
        assert!(c.get("working_time_min").is_some());
    }
    // The paper's own fits forced through its end points (paper-data.toml).
    let c1 = &s["cases"]["Case-1"]["paper_consistency"];
    let f_inf1 = num(c1, &["eq8", "implied_f_inf_mm"]);
    assert!((f_inf1 + 430.0).abs() < 4.3, "{f_inf1}");
    let t30 = num(&c1["eq9"]["checks"][0], &["predicted_pa"]);
    assert!((t30 - 14.6).abs() < 0.146, "{t30}");
    let c2 = &s["cases"]["Case-2"]["paper_consistency"];
    let f_inf2 = num(c2, &["eq8", "implied_f_inf_mm"]);
    assert!((f_inf2 - 63.0).abs() < 0.63, "{f_inf2}");
    let t30 = num(&c2["eq9"]["checks"][0], &["predicted_pa"]);
    assert!((t30 - 85.0).abs() < 0.85, "{t30}");
    // Case-2 is workable for about 50 min by the paper's rule; the measured
    // points give exactly 50, the fitted Eq. 8 close to it.
    let wt2 = num(&s["cases"]["Case-2"], &["working_time_min"]);
    assert!((wt2 - 50.0).abs() < 5.0, "{wt2}");
    let meas = num(
        &s["cases"]["Case-2"]["working_time"]["measured_piecewise_linear"],
        &["age_min"],
    );
    assert!((meas - 50.0).abs() < 1e-6, "{meas}");
    // Case-1 never drops below 180 mm within its data.
    let r = &s["cases"]["Case-1"]["working_time"]["measured_piecewise_linear"];
    assert!(r["age_min"].is_null());
    assert!(r["reason"].as_str().unwrap().contains("180"));
}

#[test]
fn fit_one_case_json_and_threshold() {
    let out = bin()
        .args(["fit", "--case", "case-2", "--json", "--threshold-mm", "200"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let s: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let cases = s["cases"].as_object().unwrap();
    assert_eq!(cases.len(), 1);
    let wt = num(&s["cases"]["Case-2"], &["working_time_min"]);
    // A higher threshold is reached earlier; 200 mm lies between 0 and 50 min.
    assert!(wt > 0.0 && wt < 50.0, "{wt}");
}

#[test]
fn fit_unknown_case_fails_with_a_clear_message() {
    let out = bin().args(["fit", "--case", "Case-7"]).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("Case-7") && err.contains("Case-1"), "{err}");
    let out = bin()
        .args(["fit", "--threshold-mm", "-5"])
        .output()
        .unwrap();
    assert!(!out.status.success());
}

#[test]
fn fit_help_documents_units() {
    let out = bin().args(["fit", "--help"]).output().unwrap();
    let h = String::from_utf8_lossy(&out.stdout);
    for k in [
        "--case",
        "--threshold-mm",
        "in mm",
        "--horizon-min",
        "minutes",
        "--out",
        "--json",
    ] {
        assert!(h.contains(k), "missing {k} in\n{h}");
    }
}
