//! Bad input is refused with a clear message, and `--help` documents options and units,
//! for every command. No simulation runs here (a refused input fails before the first
//! step).

mod common;

use common::{bin, example, fails_with, run, run_ok, s, tmp, write_file};

/// `slurry-mps ARGS --quiet --out DIR [--config case.toml]` must fail, mention `needle`
/// on stderr, and leave the summary.json already in DIR untouched.
fn refused_keeping_output(args: &[&str], config: Option<&str>, needle: &str) {
    let d = tmp("refused");
    std::fs::write(d.join("summary.json"), "{\"keep\": true}\n").unwrap();
    let mut cmd = bin();
    cmd.args(args).arg("--quiet").arg("--out").arg(&*d);
    if let Some(c) = config {
        cmd.arg("--config").arg(write_file(&d, "case.toml", c));
    }
    let out = cmd.output().unwrap();
    assert!(!out.status.success(), "expected failure for {args:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(needle),
        "stderr should mention `{needle}`: {err}"
    );
    assert_eq!(
        std::fs::read_to_string(d.join("summary.json")).unwrap(),
        "{\"keep\": true}\n"
    );
}

#[test]
fn validate_refuses_bad_configs() {
    let dam = ["validate", "dambreak"];
    refused_keeping_output(&dam, Some("[solver]\ncourant = 0.0\n"), "courant");
    refused_keeping_output(&dam, Some("[case]\ndensity = -5.0\n"), "density");
    refused_keeping_output(&dam, Some("[solver]\nspacing = 2.0\n"), "spacing");
    refused_keeping_output(&dam, Some("[solver]\ncourrant = 0.2\n"), "courrant");
    refused_keeping_output(
        &["validate", "hydrostatic"],
        Some("[case]\nviscosity = -1.0\n"),
        "viscosity",
    );
    refused_keeping_output(
        &["validate", "poiseuille", "--viscosity-ratio", "0.5"],
        None,
        "--viscosity-ratio 0.5: must be > 1",
    );
    refused_keeping_output(
        &["validate", "poiseuille"],
        Some("[case]\nviscosity_ratio = 0.5\n"),
        "viscosity_ratio",
    );
    refused_keeping_output(&["validate", "hydrostatic", "--dim", "4"], None, "--dim");
    // The divergence penalty is the stress operator's: refused with the Laplacian.
    refused_keeping_output(
        &["validate", "trouton"],
        Some("[solver.viscous]\nbulk_penalty = 10\n"),
        "viscous.bulk_penalty",
    );
    refused_keeping_output(
        &["validate", "dambreak", "--resume", "/nonexistent/run"],
        None,
        "resume",
    );
}

#[test]
fn mix_refuses_an_unknown_case() {
    assert!(!run(&["mix", "--case", "Case-9"]).status.success());
}

#[test]
fn flow_refuses_bad_inputs_keeping_output() {
    let cases: [(&[&str], &str); 7] = [
        (&["--yield-stress=-1"], "--yield-stress -1: must be ≥ 0 Pa"),
        (
            &["--plastic-viscosity", "0"],
            "--plastic-viscosity 0: must be > 0",
        ),
        (
            &["--critical-shear-rate", "0"],
            "--critical-shear-rate 0: must be > 0",
        ),
        (&["--particle-size", "8"], "particle size"),
        (&["--case", "Case-9", "--age", "0"], "unknown case"),
        (&["--case", "Case-1", "--age", "90"], "outside the data"),
        (&["--dim", "4"], "--dim"),
    ];
    let d = tmp("flow-bad");
    std::fs::write(d.join("summary.json"), "keep").unwrap();
    for (args, msg) in cases {
        let out = bin()
            .arg("flow")
            .args(args)
            .args(["--quiet", "--out"])
            .arg(&*d)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(err.contains(msg), "{args:?}: {err}");
    }
    assert_eq!(
        std::fs::read_to_string(d.join("summary.json")).unwrap(),
        "keep"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bleed_refuses_bad_inputs() {
    let d = tmp("bleed-bad");
    let cfg = |name: &str, text: &str| write_file(&d, name, text);
    let fr = cfg("fr.toml", "[case]\nwater_volume_fraction = 0.95\n");
    let bleed = |rest: &[&str], needle: &str| fails_with(&[&["bleed"], rest].concat(), needle);
    bleed(
        &["--config", &fr, "--particle-size", "5"],
        "sum of the volume fractions",
    );
    let rho = cfg("rho.toml", "[case]\ncement_density_kg_m3 = -2849.0\n");
    bleed(
        &["--config", &rho, "--particle-size", "5"],
        "cement_density_kg_m3",
    );
    let h = cfg("h.toml", "[case]\nfill_height_m = 0.35\n");
    bleed(&["--config", &h, "--particle-size", "5"], "bag height");
    bleed(&["--particle-size", "25"], "column radius");
    bleed(&["--case", "Case-9", "--particle-size", "5"], "Case-9");
    let unk = cfg("unk.toml", "[case]\nno_such_key = 1\n");
    bleed(&["--config", &unk], "no_such_key");
    bleed(
        &["--temperature", "99", "--particle-size", "5", "--quiet"],
        "temperature",
    );
}

#[test]
fn bleed_1d_refuses_bad_inputs() {
    let d = tmp("b1d-bad");
    let b1d = |rest: &[&str], needle: &str| {
        fails_with(&[&["bleed-1d", "--model", "kynch"], rest].concat(), needle)
    };
    b1d(&["--case", "Case-3"], "Case-3");
    let c = write_file(&d, "sum.toml", "[case]\nwater_volume_fraction = 0.80\n");
    b1d(&["--config", &c], "sum of the volume fractions");
    let c = write_file(&d, "rho.toml", "[case]\ncement_density_kg_m3 = -3140.0\n");
    b1d(&["--config", &c], "cement_density_kg_m3");
    let c = write_file(&d, "fill.toml", "[case]\nfill_height_m = 0.35\n");
    b1d(&["--config", &c, "--out", s(&d)], "bag height");
    b1d(&["--settling-diameter-um", "25000"], "column radius");
    b1d(&["--settling-diameter-um=-5"], "settling-diameter-um");
    let c = write_file(&d, "unknown.toml", "[case]\nsettling_speed = 1.0\n");
    b1d(&["--config", &c], "settling_speed");
    let c = write_file(&d, "table.toml", "[solver]\nspacing = 0.01\n");
    b1d(&["--config", &c], "solver");
    b1d(&["--cells", "3"], "cells");
    b1d(&["--viscosity", "sometimes"], "sometimes");
    b1d(&["--temperature", "65"], "-10 to 60");
    // Nothing was written by the failed run with --out.
    assert!(!d.join("summary.json").exists());
}

#[test]
fn bleed_1d_consolidation_refuses_bad_inputs() {
    let d = tmp("b1d-cons-bad");
    let b1d = |rest: &[&str], needle: &str| fails_with(&[&["bleed-1d"], rest].concat(), needle);
    let c = write_file(&d, "gel.toml", "[case]\ngel_point = 0.1\n");
    b1d(&["--config", &c, "--out", s(&d)], "gel_point");
    let c = write_file(
        &d,
        "ratio.toml",
        "[case]\ncompressive_to_shear_ratio = -2.0\n",
    );
    b1d(&["--config", &c], "compressive_to_shear_ratio");
    let c = write_file(
        &d,
        "k.toml",
        "[case]\nbentonite_specific_surface_m2_kg = 0.0\n",
    );
    b1d(&["--config", &c], "bentonite_specific_surface_m2_kg");
    let c = write_file(&d, "unknown.toml", "[case]\nsettling_diameter_m = 1e-4\n");
    b1d(&["--config", &c], "settling_diameter_m");
    b1d(&["--column-height-m", "0"], "column-height-m");
    b1d(&["--column-height-m=-3"], "column-height-m");
    b1d(&["--settling-diameter-um", "100"], "--model kynch");
    b1d(
        &["--model", "kynch", "--column-height-m", "5"],
        "--model consolidation",
    );
    b1d(&["--duration-h", "0"], "duration-h");
    assert!(!d.join("summary.json").exists());
}

#[test]
fn fit_refuses_an_unknown_case_and_a_negative_threshold() {
    let out = run(&["fit", "--case", "Case-7"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("Case-7") && err.contains("Case-1"), "{err}");
    assert!(!run(&["fit", "--threshold-mm", "-5"]).status.success());
}

/// Run `invert --data FILE` with `text` as the file; no simulation happens when the file
/// is rejected. Exit code 1 and every needle on stderr.
fn invert_csv_rejected(name: &str, text: &str, needles: &[&str]) {
    let d = tmp(&format!("inverse-{name}"));
    let f = write_file(&d, "data.csv", text);
    let out = run(&["invert", "--quiet", "--data", &f]);
    assert_rejected(&out, needles);
}

fn assert_rejected(out: &std::process::Output, needles: &[&str]) {
    assert_eq!(out.status.code(), Some(1), "should fail");
    let err = String::from_utf8_lossy(&out.stderr);
    for n in needles {
        assert!(err.contains(n), "stderr lacks {n:?}:\n{err}");
    }
}

#[test]
fn invert_csv_errors_name_the_line() {
    invert_csv_rejected(
        "missing",
        "# my data\ncase,age_min,stop_time_s\nA,0,0.3\n",
        &["line 2", "missing column(s) spread_mm"],
    );
    invert_csv_rejected(
        "negative",
        "case,age_min,spread_mm,stop_time_s\nA,0,245,0.35\nA,30,-200,0.35\n",
        &["line 3", "spread_mm = -200 must be positive"],
    );
    invert_csv_rejected(
        "small",
        "case,age_min,spread_mm\nA,0,245\nB,0,75\n",
        &["line 3", "spread_mm = 75", "80 mm cylinder"],
    );
    invert_csv_rejected(
        "order",
        "case,age_min,spread_mm\nA,0,245\nA,60,215\nB,0,240\nA,30,230\n",
        &["line 5", "ages out of order", "after 60 (line 3)"],
    );
    invert_csv_rejected(
        "nan",
        "case,age_min,spread_mm\nA,zero,245\n",
        &["line 2", "age_min 'zero' is not a number"],
    );
    invert_csv_rejected(
        "fields",
        "case,age_min,spread_mm\nA,0\n",
        &["line 2", "expected 3 fields"],
    );
}

#[test]
fn invert_refuses_retired_options_and_impossible_temperatures() {
    // The direct MPS inversion and its options are retired (docs/decisions.md).
    for gone in [
        &["--model", "mps"][..],
        &["--particle-size", "6"],
        &["--cache", "c"],
    ] {
        let out = run(&[&["invert", "--quiet"][..], gone].concat());
        assert_eq!(out.status.code(), Some(2), "{gone:?}");
        assert!(String::from_utf8_lossy(&out.stderr).contains("unexpected argument"));
    }
    fails_with(
        &["invert", "--temperature=-20", "--case", "Case-1", "--quiet"],
        "temperature",
    );
    let d = tmp("repro-temp");
    fails_with(
        &[
            "reproduce",
            "--temperature",
            "99",
            "--quiet",
            "--out",
            s(&d),
        ],
        "temperature",
    );
}

#[test]
fn study_commands_refuse_bad_inputs() {
    let f = example("mix-assess.toml");
    fails_with(&["assess", &f, "--temperature", "70"], "-10 to 60");
    fails_with(&["assess", &f, "--temperature", "-11"], "-10 to 60");
    fails_with(
        &["assess", &f, "--activation-energy", "-5", "--samples", "0"],
        "--activation-energy -5: must be > 0 kJ/mol",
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
        "--activation-energy -30",
    );
    fails_with(&["montecarlo", "--samples", "0"], "at least 1");
    fails_with(&["temperature", "--from", "-20"], "-10 to 60");
    fails_with(
        &["temperature", "--activation-energy", "-1"],
        "--activation-energy -1",
    );
    let flow30 = ["flow", "--case", "Case-1", "--age", "30"];
    fails_with(
        &[&flow30[..], &["--temperature", "80"]].concat(),
        "-10 to 60",
    );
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
    fails_with(
        &[
            "sensitivity",
            "--tau-y-change",
            "150",
            "--flow-model",
            "emulator",
        ],
        "(0, 100)",
    );
}

#[test]
fn assess_refuses_bad_mix_files() {
    let d = tmp("assess-bad");
    let mix = "[mix]\ncement_kg_m3 = 250.0\nwater_kg_m3 = 900.0\n";
    let spread =
        |age: f64, mm: f64| format!("[[spread]]\nage_min = {age:.1}\nspread_mm = {mm:.1}\n");
    let cases = [
        (
            "empty.toml",
            format!(
                "[mix]\ncement_kg_m3 = 0.0\nwater_kg_m3 = 0.0\n{}",
                spread(0.0, 200.0)
            ),
            "empty",
        ),
        ("none.toml", mix.to_string(), "no measurements"),
        (
            "grows.toml",
            format!("{mix}{}{}", spread(0.0, 200.0), spread(30.0, 220.0)),
            "grows with age",
        ),
        (
            "unknown.toml",
            format!("{mix}colour = 1\n{}", spread(0.0, 200.0)),
            "colour",
        ),
    ];
    for (name, text, needle) in cases {
        fails_with(&["assess", &write_file(&d, name, &text)], needle);
    }
}

/// `slurry-mps ARGS` prints help containing every needle.
fn help_lists(args: &[&str], needles: &[&str]) {
    let out = run_ok(args);
    let h = String::from_utf8_lossy(&out.stdout);
    for k in needles {
        assert!(h.contains(k), "{args:?}: {k} missing from\n{h}");
    }
}

#[test]
fn help_documents_options_and_units() {
    help_lists(
        &["flow", "--help"],
        &[
            "--yield-stress <PA>",
            "--particle-size <MM>",
            "--lift-speed <MM_S>",
            "(mm/s",
        ],
    );
    help_lists(
        &["bleed-1d", "--help"],
        &[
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
        ],
    );
    help_lists(
        &["fit", "--help"],
        &[
            "--case",
            "--threshold-mm",
            "in mm",
            "--horizon-min",
            "minutes",
            "--out",
            "--json",
        ],
    );
    help_lists(
        &["reproduce", "--help"],
        &["--temperature", "--out", "--quiet", "out/reproduce"],
    );
    let help = String::from_utf8_lossy(&run_ok(&["reproduce", "--help"]).stdout).to_string();
    for gone in ["--quick", "--fidelity", "--mps-inversion", "--cache"] {
        assert!(!help.contains(gone), "{gone}: {help}");
    }
}

/// Every command refuses a negative, a NaN and an out-of-range value of a numeric option
/// at the parser (exit 2, before any work), naming the option and the value as typed and
/// what it must be.
#[test]
fn every_command_names_the_option_of_a_bad_number() {
    let f = example("mix-assess.toml");
    // (command, [(option, value, message)]: negative, NaN, out of range).
    type Bad<'a> = (&'a str, &'a str, &'a str);
    let table: &[(&[&str], [Bad; 3])] = &[
        (
            &["validate", "dambreak"],
            [
                ("--spacing", "-0.01", "must be > 0 m"),
                ("--frames-every", "NaN", "must be a finite number"),
                ("--dim", "4", "must be 2 to 3"),
            ],
        ),
        (
            &["validate", "poiseuille"],
            [
                ("--half-width", "-10", "must be > 0 mm"),
                ("--viscosity-ratio", "nan", "must be a finite number"),
                ("--viscosity-ratio", "1", "must be > 1"),
            ],
        ),
        (
            &["bench"],
            [
                ("--steps", "-5", "must be ≥ 1"),
                ("--threads", "NaN", "must be a whole number ≥ 0"),
                ("--threads", "0", "must be ≥ 1"),
            ],
        ),
        (
            &["bleed"],
            [
                ("--duration-h", "-24", "must be > 0 h"),
                ("--particle-size", "NaN", "must be a finite number"),
                ("--temperature", "70", "must be -10 to 60 °C"),
            ],
        ),
        (
            &["bleed-1d"],
            [
                ("--column-height-m", "-3", "must be > 0 m"),
                ("--settling-diameter-um", "NaN", "must be a finite number"),
                ("--temperature", "-11", "must be -10 to 60 °C"),
            ],
        ),
        (
            &["fit"],
            [
                ("--threshold-mm", "-5", "must be > 0 mm"),
                ("--horizon-min", "NaN", "must be a finite number"),
                ("--horizon-min", "0", "must be > 0 min"),
            ],
        ),
        (
            &["flow"],
            [
                ("--yield-stress", "-3", "must be ≥ 0 Pa"),
                ("--plastic-viscosity", "NaN", "must be a finite number"),
                ("--temperature", "70", "must be -10 to 60 °C"),
            ],
        ),
        (
            &["emulator", "predict"],
            [
                ("--yield-stress", "-3", "must be ≥ 0 Pa"),
                ("--density", "nan", "must be a finite number"),
                ("--plastic-viscosity", "0", "must be > 0 Pa·s"),
            ],
        ),
        (
            &["emulator", "build"],
            [
                ("--particle-size", "-2", "must be > 0 mm"),
                ("--particle-size", "inf", "must be a finite number"),
                ("--points", "0", "must be ≥ 1"),
            ],
        ),
        (
            &["invert"],
            [
                ("--spread-sigma-mm", "-5", "must be > 0 mm"),
                ("--stop-time-sigma-s", "NaN", "must be a finite number"),
                ("--temperature", "61", "must be -10 to 60 °C"),
            ],
        ),
        (
            &["reproduce"],
            [
                ("--temperature", "-20", "must be -10 to 60 °C"),
                ("--temperature", "NaN", "must be a finite number"),
                ("--temperature", "99", "must be -10 to 60 °C"),
            ],
        ),
        (
            &["montecarlo"],
            [
                ("--tau-y-std", "-20", "must be ≥ 0 %"),
                ("--spot-age", "NaN", "must be a finite number"),
                ("--temperature", "61", "must be -10 to 60 °C"),
            ],
        ),
        (
            &["sensitivity"],
            [
                ("--age", "-1", "must be ≥ 0 min"),
                ("--particle-size", "NaN", "must be a finite number"),
                ("--tau-y-change", "150", "must be in (0, 100) %"),
            ],
        ),
        (
            &["temperature"],
            [
                ("--step", "-5", "must be > 0 °C"),
                ("--threshold", "NaN", "must be a finite number"),
                ("--from", "-20", "must be -10 to 60 °C"),
            ],
        ),
        (
            &["assess", &f],
            [
                ("--spread-std", "-5", "must be ≥ 0 mm"),
                ("--temperature-std", "NaN", "must be a finite number"),
                ("--temperature", "70", "must be -10 to 60 °C"),
            ],
        ),
    ];
    for (cmd, cases) in table {
        for (option, value, why) in cases {
            for args in [
                [&cmd[..], &[option, value]].concat(),
                [&cmd[..], &[&format!("{option}={value}")]].concat(),
            ] {
                let out = run(&args);
                let err = String::from_utf8_lossy(&out.stderr);
                assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
                let want = format!("error: {option} {value}: {why}\n");
                assert_eq!(err, want, "{args:?}");
            }
        }
    }
}

/// `mix` has no numeric options: its numbers are in the mix file, and the error names
/// the field and the file, each cause once.
#[test]
fn mix_names_the_field_of_a_bad_number_once() {
    let d = tmp("mix-numbers");
    for (value, shown) in [("-3.0", "-3"), ("nan", "NaN"), ("5000.0", "5000")] {
        let text = format!("cement_kg_m3 = {value}\nwater_kg_m3 = 900.0\n");
        let file = write_file(&d, "m.toml", &text);
        let out = run(&["mix", &file]);
        assert_eq!(out.status.code(), Some(1));
        let err = String::from_utf8_lossy(&out.stderr);
        let want = format!("cement_kg_m3 = {shown} kg/m³ is out of range");
        assert!(err.contains(&want), "{value}: {err}");
        assert_eq!(err.matches(&file).count(), 1, "{value}: {err}");
        assert_eq!(err.matches("out of range").count(), 1, "{value}: {err}");
    }
    let out = run(&["mix", "/dev/null"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.matches("/dev/null").count(), 1, "{err}");
    assert_eq!(err.matches("missing field").count(), 1, "{err}");
    assert!(
        err.starts_with("error: mix file /dev/null: invalid mix TOML: "),
        "{err}"
    );
}
