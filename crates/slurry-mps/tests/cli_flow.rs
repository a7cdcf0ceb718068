//! Command-line contract of `slurry-mps flow`.

use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_slurry-mps"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("slurry-cli-flow-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn flow_case_writes_summary_series_and_frames() {
    let d = tmp("case");
    let out = bin()
        .args([
            "flow",
            "--case",
            "Case-1",
            "--age",
            "0",
            "--particle-size",
            "7",
            "--max-time",
            "0.3",
            "--frames-every",
            "0.1",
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
    for k in [
        "spread_mm",
        "spread_x_mm",
        "spread_y_mm",
        "stop_time_s",
        "center_height_mm",
        "particles",
        "steps",
        "wall_time_s",
        "spread_equivalent_mm",
        "max_front_shear_rate_per_s",
    ] {
        assert!(s.get(k).is_some(), "missing {k}");
    }
    assert_eq!(s["yield_stress_pa"], 1.8);
    assert_eq!(s["measured_spread_mm"], 245.0);
    let spread = s["spread_mm"].as_f64().unwrap();
    assert!(spread > 80.0 && spread < 800.0, "{spread}");
    let csv = std::fs::read_to_string(d.join("flow_series.csv")).unwrap();
    assert!(csv.starts_with("time_s,spread_x_mm,spread_y_mm,spread_mm"));
    assert!(csv.lines().count() > 10);
    assert!(d.join("frames/particles.pvd").exists());
    // Frames carry the flowing/immobile flag (the paper's Figure 10 colouring).
    let frame = std::fs::read(d.join("frames/frame_00001.vtu")).unwrap();
    let head = String::from_utf8_lossy(&frame[..4000.min(frame.len())]);
    assert!(head.contains("Name=\"flowing\""), "no flowing field");
    assert!(d.join("monitor.csv").exists());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn flow_bad_inputs_fail_clearly() {
    let cases: [(&[&str], &str); 7] = [
        (&["--yield-stress=-1"], "yield stress"),
        (&["--plastic-viscosity", "0"], "plastic viscosity"),
        (&["--critical-shear-rate", "0"], "critical shear rate"),
        (&["--particle-size", "8"], "particle size"),
        (&["--case", "Case-9", "--age", "0"], "unknown case"),
        (&["--case", "Case-1", "--age", "90"], "outside the data"),
        (&["--dim", "4"], "--dim"),
    ];
    let d = tmp("bad");
    std::fs::write(d.join("summary.json"), "keep").unwrap();
    for (args, msg) in cases {
        let out = bin()
            .arg("flow")
            .args(args)
            .args(["--quiet", "--out"])
            .arg(&d)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(err.contains(msg), "{args:?}: {err}");
    }
    // Nothing already written is lost.
    assert_eq!(
        std::fs::read_to_string(d.join("summary.json")).unwrap(),
        "keep"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn flow_help_documents_units() {
    let out = bin().args(["flow", "--help"]).output().unwrap();
    let h = String::from_utf8_lossy(&out.stdout);
    for s in [
        "--yield-stress <PA>",
        "--particle-size <MM>",
        "--lift-speed <MM_S>",
        "(mm/s",
    ] {
        assert!(h.contains(s), "{s} missing from --help");
    }
}
