//! End-to-end checks of the issue-6 commands: `montecarlo`, `sensitivity`,
//! `temperature`, `assess`, and `--temperature` on `flow` and `bleed-1d`. Fast models
//! only (analytic flow, coarse 1-D).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_slurry-mps"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("slurry-cli-i6-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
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

/// Expect failure (exit 1 for bad values, 2 for clap usage errors) with `needle` in
/// the message.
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

fn example(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn montecarlo_keys_and_identical_on_1_and_2_threads() {
    let (d1, d2) = (tmp("mc1"), tmp("mc2"));
    let common = [
        "montecarlo",
        "--samples",
        "300",
        "--seed",
        "5",
        "--cells",
        "60",
        "--quiet",
    ];
    let mut a1 = common.to_vec();
    a1.extend(["--threads", "1", "--out", s(&d1)]);
    let mut a2 = common.to_vec();
    a2.extend(["--threads", "2", "--out", s(&d2)]);
    run_ok(&a1);
    run_ok(&a2);
    let (v1, v2) = (summary(&d1), summary(&d2));
    for k in [
        "p_case2_better_bleeding",
        "p_case2_better_bleeding_stderr",
        "p_case2_better_working_time",
        "p_case2_better_working_time_stderr",
        "samples",
        "wall_time_s",
    ] {
        assert!(v1.get(k).is_some(), "missing {k}");
    }
    assert_eq!(v1["samples"], 300);
    let p = v1["p_case2_better_bleeding"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&p));
    let se = v1["p_case2_better_bleeding_stderr"].as_f64().unwrap();
    assert!((se - (p * (1.0 - p) / 300.0).sqrt()).abs() < 1e-12);
    assert_eq!(v1["p_case2_better_bleeding"], v2["p_case2_better_bleeding"]);
    assert_eq!(v1["cases"], v2["cases"]);
    assert_eq!(v1["threads"], 1);
    assert_eq!(v2["threads"], 2);
    let c1 = std::fs::read_to_string(d1.join("samples.csv")).unwrap();
    let c2 = std::fs::read_to_string(d2.join("samples.csv")).unwrap();
    assert_eq!(c1, c2);
    assert_eq!(c1.lines().count(), 301);
    for f in ["hist_bleeding_case-1.png", "hist_bleeding_case-2.svg"] {
        assert!(d1.join(f).exists(), "{f}");
    }
    // Percentiles of Case-1's bleeding are ordered.
    let b = &v1["cases"][0]["bleeding_percent"];
    let (p5, p50, p95) = (
        b["p5"].as_f64().unwrap(),
        b["p50"].as_f64().unwrap(),
        b["p95"].as_f64().unwrap(),
    );
    assert!(p5 < p50 && p50 < p95, "{b}");
}

#[test]
fn sensitivity_analytic_rows_signs_and_tornado() {
    let d = tmp("sens");
    run_ok(&[
        "sensitivity",
        "--flow-model",
        "analytic",
        "--cells",
        "100",
        "--quiet",
        "--out",
        s(&d),
    ]);
    let v = summary(&d);
    let rows = v["rows"].as_array().unwrap();
    assert!(!rows.is_empty());
    for r in rows {
        for k in ["parameter", "change_percent", "output", "response_percent"] {
            assert!(r.get(k).is_some(), "row without {k}: {r}");
        }
    }
    let find = |case: &str, p: &str, c: f64, o: &str| {
        rows.iter()
            .find(|r| {
                r["case"] == case
                    && r["parameter"] == p
                    && r["change_percent"].as_f64() == Some(c)
                    && r["output"] == o
            })
            .unwrap_or_else(|| panic!("{case} {p} {c} {o}"))["response_percent"]
            .as_f64()
            .unwrap()
    };
    for case in ["Case-1", "Case-2"] {
        assert!(find(case, "yield_stress", 20.0, "spread") < 0.0);
        assert!(find(case, "yield_stress", -20.0, "spread") > 0.0);
        assert!(find(case, "yield_stress", 20.0, "bleeding") < 0.0);
        assert!(find(case, "settling_diameter", 30.0, "bleeding") > 0.0);
    }
    assert!(d.join("tornado.png").exists() && d.join("tornado.svg").exists());
    assert!(d.join("sensitivity.csv").exists());
    let cmp = v["comparison"].as_array().unwrap();
    assert!(cmp
        .iter()
        .any(|c| c["parameter"] == "yield_stress" && c["paper_range_percent"] == "±15–18"));
}

#[test]
fn temperature_table_is_monotone() {
    let d = tmp("temp");
    run_ok(&[
        "temperature",
        "--from",
        "10",
        "--to",
        "30",
        "--step",
        "10",
        "--cells",
        "100",
        "--quiet",
        "--out",
        s(&d),
    ]);
    let v = summary(&d);
    let rows = v["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 6);
    for case in ["Case-1", "Case-2"] {
        let r: Vec<&serde_json::Value> = rows.iter().filter(|r| r["case"] == case).collect();
        let wt: Vec<f64> = r
            .iter()
            .map(|x| x["working_time_min"].as_f64().unwrap())
            .collect();
        let b: Vec<f64> = r
            .iter()
            .map(|x| x["bleeding_rate_percent"].as_f64().unwrap())
            .collect();
        assert!(wt[0] > wt[1] && wt[1] > wt[2], "{case} {wt:?}");
        assert!(b[0] > b[1] && b[1] > b[2], "{case} {b:?}");
        assert_eq!(r[1]["working_time_change_percent"].as_f64(), Some(0.0));
    }
    assert!(d.join("working_time_vs_temperature.png").exists());
    assert!(d.join("bleeding_vs_temperature.svg").exists());
}

#[test]
fn assess_example_and_temperature_changes_working_time() {
    let (d20, d30) = (tmp("as20"), tmp("as30"));
    let f = example("mix-assess.toml");
    let base = [
        "assess",
        f.as_str(),
        "--samples",
        "200",
        "--cells",
        "100",
        "--quiet",
    ];
    let mut a = base.to_vec();
    a.extend(["--out", s(&d20)]);
    run_ok(&a);
    let mut a = base.to_vec();
    a.extend(["--temperature", "30", "--out", s(&d30)]);
    run_ok(&a);
    let (v20, v30) = (summary(&d20), summary(&d30));
    let w20 = v20["working_time_min"].as_f64().unwrap();
    let w30 = v30["working_time_min"].as_f64().unwrap();
    // 240/180/160 mm at 0/50/60 min: the spread reaches 180 mm at 50 min at 20 °C.
    assert!((w20 - 50.0).abs() < 0.01, "{w20}");
    let f30 = v30["rate_factor"].as_f64().unwrap();
    assert!((w30 - w20 / f30).abs() < 0.01, "{w30} vs {}", w20 / f30);
    assert!(v20["bleeding_rate_percent"].as_f64().unwrap() > 0.0);
    assert!(v20["pass"].is_boolean());
    assert!(d20.join("report.md").exists() && d20.join("report.html").exists());
    let p = v20["uncertainty"]["p_pass"]["p"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&p));
    // With the measured bleeding, the mix is calibrated to it at 20 °C (250 cells: at
    // 100 the clear-water level moves in jumps and the bisection ends at 2.48 %).
    let db = tmp("asb");
    let fb = example("mix-assess-bleeding.toml");
    run_ok(&[
        "assess",
        &fb,
        "--samples",
        "0",
        "--cells",
        "250",
        "--quiet",
        "--out",
        s(&db),
    ]);
    let vb = summary(&db);
    assert!((vb["bleeding_rate_percent"].as_f64().unwrap() - 2.5).abs() < 0.01);
}

#[test]
fn temperature_options_on_bleed1d_and_flow() {
    let (d20, d30) = (tmp("b20"), tmp("b30"));
    run_ok(&["bleed-1d", "--cells", "100", "--quiet", "--out", s(&d20)]);
    run_ok(&[
        "bleed-1d",
        "--cells",
        "100",
        "--quiet",
        "--temperature",
        "30",
        "--out",
        s(&d30),
    ]);
    let b20 = summary(&d20)["bleeding_rate_percent"].as_f64().unwrap();
    let b30 = summary(&d30)["bleeding_rate_percent"].as_f64().unwrap();
    assert!(b30 < b20, "{b30} vs {b20}");
    assert_eq!(summary(&d30)["temperature_c"], 30.0);
    // 50 min at 30 °C is 78.7 min of equivalent age: beyond Table 8's 60 min.
    fails_with(
        &[
            "flow",
            "--case",
            "Case-1",
            "--age",
            "50",
            "--temperature",
            "30",
        ],
        "equivalent age",
    );
    fails_with(
        &["flow", "--yield-stress", "10", "--temperature", "30"],
        "--case",
    );
}

#[test]
fn bad_inputs_are_refused() {
    let f = example("mix-assess.toml");
    fails_with(&["assess", &f, "--temperature", "70"], "-10 to 60");
    fails_with(&["assess", &f, "--temperature", "-11"], "-10 to 60");
    fails_with(
        &["assess", &f, "--activation-energy", "-5", "--samples", "0"],
        "activation energy",
    );
    fails_with(
        &["montecarlo", "--temperature", "61", "--samples", "10"],
        "-10 to 60",
    );
    fails_with(
        &[
            "montecarlo",
            "--activation-energy",
            "-30",
            "--samples",
            "10",
        ],
        "activation energy",
    );
    fails_with(&["montecarlo", "--samples", "0"], "at least 1");
    fails_with(&["temperature", "--from", "-20"], "-10 to 60");
    fails_with(
        &["temperature", "--activation-energy", "-1"],
        "activation energy",
    );
    fails_with(&["bleed-1d", "--temperature", "65"], "-10 to 60");
    fails_with(
        &[
            "flow",
            "--case",
            "Case-1",
            "--age",
            "30",
            "--temperature",
            "80",
        ],
        "-10 to 60",
    );
    fails_with(
        &[
            "sensitivity",
            "--tau-y-change",
            "150",
            "--flow-model",
            "analytic",
        ],
        "(0, 100)",
    );
    let d = tmp("bad");
    let empty = d.join("empty.toml");
    std::fs::write(
        &empty,
        "[mix]\ncement_kg_m3 = 0.0\nwater_kg_m3 = 0.0\n[[spread]]\nage_min = 0.0\nspread_mm = 200.0\n",
    )
    .unwrap();
    fails_with(&["assess", s(&empty)], "empty");
    let none = d.join("none.toml");
    std::fs::write(&none, "[mix]\ncement_kg_m3 = 250.0\nwater_kg_m3 = 900.0\n").unwrap();
    fails_with(&["assess", s(&none)], "no measurements");
    let grows = d.join("grows.toml");
    std::fs::write(
        &grows,
        "[mix]\ncement_kg_m3 = 250.0\nwater_kg_m3 = 900.0\n[[spread]]\nage_min = 0.0\nspread_mm = 200.0\n[[spread]]\nage_min = 30.0\nspread_mm = 220.0\n",
    )
    .unwrap();
    fails_with(&["assess", s(&grows)], "grows with age");
    let unknown = d.join("unknown.toml");
    std::fs::write(
        &unknown,
        "[mix]\ncement_kg_m3 = 250.0\nwater_kg_m3 = 900.0\ncolour = 1\n[[spread]]\nage_min = 0.0\nspread_mm = 200.0\n",
    )
    .unwrap();
    fails_with(&["assess", s(&unknown)], "colour");
}

#[test]
fn temperature_options_on_bleed_and_invert_are_checked() {
    let bin = env!("CARGO_BIN_EXE_slurry-mps");
    for args in [
        &[
            "bleed",
            "--temperature",
            "99",
            "--particle-size",
            "5",
            "--quiet",
        ][..],
        &["invert", "--temperature=-20", "--case", "Case-1", "--quiet"][..],
    ] {
        let out = std::process::Command::new(bin).args(args).output().unwrap();
        assert!(!out.status.success(), "{args:?} succeeded");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("temperature"), "{args:?}: {err}");
    }
    // A valid temperature on the MPS bleeding test runs and is reported.
    let d = std::env::temp_dir().join(format!("slurry-bleed-temp-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    let out = std::process::Command::new(bin)
        .args([
            "bleed",
            "--temperature",
            "10",
            "--particle-size",
            "5",
            "--quiet",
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
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["temperature_c"], 10.0);
    let _ = std::fs::remove_dir_all(&d);
}
