//! The particle simulations end to end (validation cases, bench, checkpoint/resume, the
//! flow test, the MPS bleeding test, a small inversion): files written, summary keys and
//! recorded values.
//!
//! Recorded values come from the command quoted above each one (the code of 2026-12-17,
//! issue 15). The solver is deterministic and bit-identical across thread counts, so they
//! are compared with `REPRODUCIBLE` (1e-9 relative): a change of the arithmetic shows.
//! Comparisons with a reference (Martin & Moyce) state their own tolerance.

mod common;

use common::{
    assert_at, fails_with, num, run_ok, run_summary, s, summary, tmp, write_file, REPRODUCIBLE,
};

#[test]
fn dambreak_writes_summary_front_csv_and_frames() {
    let d = tmp("dam");
    // slurry-mps validate dambreak --spacing 0.01 --frames-every 0.05 --out DIR
    let out = run_ok(&[
        "validate",
        "dambreak",
        "--spacing",
        "0.01",
        "--quiet",
        "--frames-every",
        "0.05",
        "--out",
        s(&d),
    ]);
    let v = summary(&d);
    assert_eq!(
        (v["particles"].as_u64(), v["steps"].as_u64()),
        (Some(712), Some(214))
    );
    assert!(v["wall_time_s"].is_number());
    assert_at(
        &v,
        &["max_front_error_percent"],
        19.964157349502198,
        REPRODUCIBLE,
    );
    assert_at(
        &v,
        &["max_front_error_shifted_percent"],
        3.628775658679532,
        REPRODUCIBLE,
    );
    assert_at(&v, &["front_speed"], 1.2112577237977753, REPRODUCIBLE);
    assert_at(
        &v,
        &["front_speed_reference"],
        1.1270031454551577,
        REPRODUCIBLE,
    );
    assert_eq!(v["time_shift_T"], 0.25);
    assert_at(&v, &["final_front_m"], 0.46895167852292136, REPRODUCIBLE);
    let csv = std::fs::read_to_string(d.join("front.csv")).unwrap();
    assert_eq!(csv.lines().next().unwrap(), "t_s,front_m,T,Z");
    assert_eq!(csv.lines().count(), 1 + 1 + 214); // header, t = 0, every step
    let pvd = std::fs::read_to_string(d.join("frames/particles.pvd")).unwrap();
    assert!(pvd.contains("frame_00000.vtu"));
    assert!(d.join("monitor.csv").exists());
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("Martin & Moyce"), "{stdout}");
    assert!(stdout.contains("time shift dT = 0.25"), "{stdout}");
}

#[test]
fn hydrostatic_and_poiseuille_values() {
    let d = tmp("hydro");
    // slurry-mps validate hydrostatic --dim 2 --spacing 0.02 --quiet --out DIR
    let v = run_summary(
        &["validate", "hydrostatic", "--dim", "2", "--spacing", "0.02"],
        &d,
    );
    assert_eq!(v["steps"], 886);
    assert_at(
        &v,
        &["pressure_error_percent"],
        1.4690739735702336,
        REPRODUCIBLE,
    );
    assert_at(
        &v,
        &["wall_pressure_error_percent"],
        0.5713467291050544,
        REPRODUCIBLE,
    );
    assert_at(
        &v,
        &["kinetic_energy_final_j"],
        0.0767773647100725,
        REPRODUCIBLE,
    );
    let d = tmp("pois");
    // slurry-mps validate poiseuille --viscosity-ratio 100 --spacing 0.001 --quiet --out DIR
    let v = run_summary(
        &[
            "validate",
            "poiseuille",
            "--viscosity-ratio",
            "100",
            "--spacing",
            "0.001",
        ],
        &d,
    );
    assert_eq!(v["steps"], 127);
    assert_at(&v, &["l2_error_percent"], 3.9397628168529737, REPRODUCIBLE);
    assert_at(
        &v,
        &["l2_error_vs_ideal_bingham_percent"],
        3.91019864865065,
        REPRODUCIBLE,
    );
    assert_at(
        &v,
        &["cross_flow_ratio"],
        0.0041155998690533616,
        REPRODUCIBLE,
    );
}

/// The stress operator's example configs, with and without the divergence penalty, on
/// a coarse Trouton column (W/l0 = 5, 180 particles, 376 steps; exact T = 4):
/// `slurry-mps validate trouton --dim 2 --spacing 0.01 --config
/// examples/viscous-stress[-penalty].toml` (recorded 2026-12-25).
#[test]
fn the_viscous_stress_examples_run_with_their_operators() {
    for (file, t) in [
        ("viscous-stress.toml", 3.0224228995132405),
        ("viscous-stress-penalty.toml", 4.37252369436207),
    ] {
        let d = tmp("stress-example");
        let cfg = common::example(file);
        let v = run_summary(
            &[
                "validate",
                "trouton",
                "--dim",
                "2",
                "--spacing",
                "0.01",
                "--config",
                &cfg,
            ],
            &d,
        );
        assert_at(&v, &["effective_trouton_ratio"], t, REPRODUCIBLE);
    }
}

#[test]
fn bench_json_has_the_contract_keys() {
    let out = run_ok(&[
        "bench",
        "--json",
        "--case",
        "dambreak2d-peer",
        "--steps",
        "2",
    ]);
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

/// `bench --config` reads the `[solver.viscous]` table: a misspelt field is an error
/// that names it, before any case runs.
#[test]
fn bench_config_names_a_bad_viscous_field() {
    let dir = std::env::temp_dir().join(format!("bench-config-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("bad.toml");
    std::fs::write(&f, "[solver.viscous]\noperater = \"stress\"\n").unwrap();
    fails_with(
        &[
            "bench",
            "--case",
            "flow3d-quarter",
            "--config",
            f.to_str().unwrap(),
        ],
        "operater",
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `bench --roofline` on a coarse peer case: the machine's keys, and the sampled PPE
/// rows equal the solver's own unknowns (the counting replicates the solver's rows).
#[test]
fn bench_roofline_counts_the_solvers_rows() {
    let out = run_ok(&[
        "bench",
        "--json",
        "--roofline",
        "--case",
        "dambreak2d-peer",
        "--spacing",
        "0.01",
        "--steps",
        "1",
        "--quiet",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for k in ["triad_gb_per_s", "triad_l3_gb_per_s", "fma_gflop_per_s"] {
        for t in ["threads_1", "threads_2"] {
            let r = v["machine"][k][t]["median"].as_f64().unwrap();
            assert!(r > 0.0, "{k} {t}: {r}");
        }
    }
    let r = &v["dambreak2d-peer"]["roofline"];
    let c = &r["counters"];
    assert_eq!(c["samples"].as_u64(), Some(1));
    let sampled = c["sampled"]["ppe"]["rows"].as_f64().unwrap();
    let solver = c["ppe_rows"].as_f64().unwrap();
    assert_eq!(sampled, solver);
    assert!(sampled > 0.0);
    // Viscous rows: the fluid particles.
    let fluid = c["sampled"]["fluid"].as_f64().unwrap();
    assert_eq!(c["sampled"]["viscous"]["rows"].as_f64(), Some(fluid));
    assert_eq!(r["stages"].as_array().map(|a| a.len()), Some(6));
}

#[test]
fn killed_run_resumes_to_the_same_front() {
    let dam = ["validate", "dambreak", "--spacing", "0.01"];
    let full = tmp("full");
    run_summary(&dam, &full);
    let part = tmp("part");
    let every = ["--checkpoint-every", "25"];
    run_summary(&[&dam[..], &every, &["--max-steps", "60"]].concat(), &part);
    run_ok(&[&dam[..], &every, &["--quiet", "--resume", s(&part)]].concat());
    let a = std::fs::read_to_string(full.join("front.csv")).unwrap();
    let b = std::fs::read_to_string(part.join("front.csv")).unwrap();
    assert_eq!(a, b);
    assert_eq!(without_wall(summary(&full)), without_wall(summary(&part)));
}

/// `v` without the wall-clock keys (this invocation's time and throughput).
fn without_wall(mut v: serde_json::Value) -> serde_json::Value {
    let o = v.as_object_mut().expect("summary.json is an object");
    for k in ["wall_time_s", "particle_steps_per_s", "time_split_s"] {
        assert!(o.remove(k).is_some(), "missing {k}");
    }
    v
}

/// A flow test killed after 100 steps and resumed from its step-80 checkpoint writes the
/// summary.json of an uninterrupted run, run statistics included (wall times aside), and
/// the same series.
#[test]
fn killed_flow_resumes_to_the_same_summary() {
    let flow = [
        "flow",
        "--case",
        "Case-1",
        "--age",
        "30",
        "--particle-size",
        "7",
        "--max-time",
        "0.3",
    ];
    let full = tmp("flow-full");
    let whole = run_summary(&flow, &full);
    let part = tmp("flow-part");
    let every = ["--checkpoint-every", "40"];
    run_summary(
        &[&flow[..], &every, &["--max-steps", "100"]].concat(),
        &part,
    );
    run_ok(&[&flow[..], &every, &["--quiet", "--resume", s(&part)]].concat());
    assert_eq!(without_wall(whole), without_wall(summary(&part)));
    for f in ["flow_series.csv", "monitor.csv"] {
        let a = std::fs::read_to_string(full.join(f)).unwrap();
        assert_eq!(a, std::fs::read_to_string(part.join(f)).unwrap(), "{f}");
    }
}

#[test]
fn flow_case_writes_summary_series_and_frames() {
    let d = tmp("flow");
    // slurry-mps flow --case Case-1 --age 0 --particle-size 7 --max-time 0.3
    //   --frames-every 0.1 --quiet --out DIR
    let v = run_summary(
        &[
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
        ],
        &d,
    );
    for k in ["stop_time_s", "wall_time_s"] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert_eq!(v["yield_stress_pa"], 1.8);
    assert_eq!(v["measured_spread_mm"], 245.0);
    assert_eq!(
        (v["particles"].as_u64(), v["steps"].as_u64()),
        (Some(8134), Some(225))
    );
    // Stopped by --max-time 0.3 s while still spreading.
    assert!(v["stop_time_s"].is_null());
    assert_eq!(v["stopped"], false);
    assert_at(&v, &["spread_mm"], 361.3687691585121, REPRODUCIBLE);
    assert_at(&v, &["spread_x_mm"], 364.5031282581643, REPRODUCIBLE);
    assert_at(&v, &["spread_y_mm"], 358.2344100588599, REPRODUCIBLE);
    assert_at(
        &v,
        &["spread_equivalent_mm"],
        269.01846725224397,
        REPRODUCIBLE,
    );
    assert_at(&v, &["center_height_mm"], 4.880716188731791, REPRODUCIBLE);
    assert_at(
        &v,
        &["max_front_shear_rate_per_s"],
        176.7325521148511,
        REPRODUCIBLE,
    );
    assert_at(
        &v,
        &["analytic_stop_spread_mm"],
        366.276342617031,
        REPRODUCIBLE,
    );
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
fn bleed_coarse_run_writes_the_contract() {
    let d = tmp("bleed-run");
    // slurry-mps bleed --case Case-1 --viscosity time-dependent --particle-size 5
    //   --time-scale 400000 --model kynch --quiet --out DIR
    let v = run_summary(
        &[
            "bleed",
            "--case",
            "Case-1",
            "--viscosity",
            "time-dependent",
            "--particle-size",
            "5",
            "--time-scale",
            "400000",
            "--model",
            "kynch",
        ],
        &d,
    );
    assert_eq!(v["model"], "mps");
    assert_eq!(
        (v["particles"].as_u64(), v["steps"].as_u64()),
        (Some(952), Some(192))
    );
    // At this time scale the mix arrests (45 min) before a bleeding layer forms: a
    // zero below the reading's resolution of one 5 mm row in 200 mm.
    assert_eq!(num(&v, &["bleeding_rate_percent"]), 0.0);
    assert_at(&v, &["bleeding_resolution_percent"], 2.5, 1e-12);
    for h in ["1", "3", "6", "12", "24"] {
        assert_eq!(num(&v, &["bleeding_percent_at_h", h]), 0.0, "{h}");
    }
    assert_at(&v, &["arrest_age_min"], 45.152364098573095, REPRODUCIBLE);
    assert_at(
        &v,
        &["max_mixture_displacement_mm"],
        1.2106984906010698,
        REPRODUCIBLE,
    );
    assert_at(
        &v,
        &["max_mixture_speed_m_s"],
        0.13460212441589547,
        REPRODUCIBLE,
    );
    assert!(v["cement_bottom_vs_top_percent"].is_number());
    assert_eq!(v["phase_counts_initial"], v["phase_counts_final"]);
    let kin = std::fs::read_to_string(d.join("bleeding_kinetics.csv")).unwrap();
    assert!(kin.starts_with("time_h,bleeding_percent,deficit_percent"));
    let prof = std::fs::read_to_string(d.join("profile.csv")).unwrap();
    assert!(prof.starts_with("height_mm,water_fraction,water,cement,bentonite"));
}

#[test]
fn bleed_at_10_degrees_is_reported() {
    let d = tmp("bleed-10");
    // slurry-mps bleed --temperature 10 --particle-size 5 --model kynch --quiet --out DIR
    let v = run_summary(
        &[
            "bleed",
            "--temperature",
            "10",
            "--particle-size",
            "5",
            "--model",
            "kynch",
        ],
        &d,
    );
    assert_eq!(v["temperature_c"], 10.0);
    assert_eq!(
        (v["particles"].as_u64(), v["steps"].as_u64()),
        (Some(952), Some(383))
    );
    assert_at(&v, &["bleeding_rate_percent"], 2.5, REPRODUCIBLE);
    assert_at(&v, &["arrest_age_min"], 94.06742520536054, REPRODUCIBLE);
    assert_at(
        &v,
        &["cement_bottom_vs_top_percent"],
        10.000000000000009,
        REPRODUCIBLE,
    );
    assert_at(
        &v,
        &["max_mixture_displacement_mm"],
        1.3194992938316048,
        REPRODUCIBLE,
    );
    let _ = std::fs::remove_dir_all(&d);
}

/// A small design (6 points, 7 mm, runs cut at 0.4 s) built on one machine and in three
/// shards: the merged files are byte-identical to the one-machine build.
#[test]
#[ignore = "slow validation: twelve short 3-D flow runs (about a minute on 2 cores)"]
fn emulator_shards_merge_bit_identically() {
    let d = tmp("emulator-shards");
    let spec = write_file(
        &d,
        "spec.toml",
        "particle_size_m = 0.007\n[design]\npoints = 6\n[flow.stop]\nmax_time_s = 0.4\n",
    );
    let one = d.join("one");
    run_ok(&[
        "emulator",
        "build",
        "--spec",
        &spec,
        "--out",
        s(&one),
        "--threads",
        "1",
        "--quiet",
    ]);
    let mut shards = Vec::new();
    for k in 1..=3 {
        let sd = d.join(format!("shard{k}"));
        run_ok(&[
            "emulator",
            "build",
            "--spec",
            &spec,
            "--shard",
            &format!("{k}/3"),
            "--out",
            s(&sd),
            "--threads",
            "2",
            "--quiet",
        ]);
        shards.push(sd);
    }
    let merged = d.join("merged");
    let mut args = vec!["emulator", "merge"];
    args.extend(shards.iter().map(|p| s(p)));
    args.extend(["--out", s(&merged)]);
    run_ok(&args);
    for f in ["design.toml", "runs.csv", "history.csv"] {
        let a = std::fs::read(one.join(f)).unwrap();
        assert_eq!(a, std::fs::read(merged.join(f)).unwrap(), "{f} differs");
    }
    let runs = std::fs::read_to_string(one.join("runs.csv")).unwrap();
    assert_eq!(runs.lines().count(), 7, "{runs}");
    // A second build of the same directory runs nothing.
    let out = run_ok(&["emulator", "build", "--spec", &spec, "--out", s(&one)]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("0 run now, 6 already done"));
}

#[test]
#[ignore = "slow validation: four 2-D MPS bleeding runs at 2.5 mm, about 20 s"]
fn bleed_on_consolidation_follows_its_one_d_column() {
    let d = tmp("bleed-cons");
    // slurry-mps bleed --particle-size 2.5 --compare --quiet --out DIR (four runs, 2-D)
    let v = run_summary(&["bleed", "--particle-size", "2.5", "--compare"], &d);
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 4);
    for r in runs {
        assert_eq!(r["bleeding_model"], "consolidation");
        let row = num(r, &["bleeding_resolution_percent"]);
        assert_eq!(row, 1.25);
        let (mps, one) = (
            num(r, &["bleeding_rate_percent"]),
            num(r, &["one_d", "bleeding_rate_percent"]),
        );
        assert!(
            (mps - one).abs() <= row,
            "{}: MPS {mps} vs 1-D {one}",
            r["case"]
        );
        assert_eq!(r["phase_counts_initial"], r["phase_counts_final"]);
    }
    // Recorded: Case-1 time-dependent two rows, the 1-D column at 80 cells 2.499 %.
    assert_at(&runs[0], &["bleeding_rate_percent"], 2.5, 1e-12);
    assert_at(
        &runs[0],
        &["one_d", "bleeding_rate_percent"],
        2.499255670376954,
        REPRODUCIBLE,
    );
}

/// The whole `reproduce` with and without an option: the report states the command that
/// made it, warns of nothing the run did not do, and states every section's model and
/// resolution, the same as summary.json's `sources`.
#[test]
#[ignore = "slow validation: the whole reproduce, two bleeding MPS runs per case and one 3 mm flow test (4-11 min on 2 shared cores)"]
fn reproduce_report_states_its_run_truthfully() {
    let d = tmp("reproduce-truth");
    // slurry-mps reproduce --temperature 25 --quiet --out DIR
    run_ok(&[
        "reproduce",
        "--temperature",
        "25",
        "--quiet",
        "--out",
        s(&d),
    ]);
    let md = std::fs::read_to_string(d.join("report.md")).unwrap();
    let v = summary(&d);
    assert!(md.contains("Generated by `slurry-mps reproduce --temperature 25` on"));
    assert!(md.contains("site temperature 25 °C"));
    for gone in [
        "--quick",
        "--fidelity",
        "--mps-inversion",
        "Quick mode",
        "Warning",
    ] {
        assert!(!md.contains(gone), "{gone}");
    }
    let sources = v["sources"].as_array().unwrap();
    assert_eq!(sources.len(), 7);
    for src in sources {
        let row = format!(
            "| {} | {} |",
            src["section"].as_str().unwrap(),
            src["statement"].as_str().unwrap()
        );
        assert!(md.contains(&row), "{row}");
    }
    let l0 = |i: usize| sources[i]["particle_size_mm"].as_f64();
    assert_eq!(
        (l0(1), l0(2), l0(5), l0(6)),
        (Some(2.0), Some(2.0), Some(2.5), Some(3.0))
    );
    // Section 2 is the emulator's (2 mm), section 7 one MPS run at the stated 3 mm.
    for row in v["forward_table8"].as_array().unwrap() {
        assert_eq!(row["particle_size_mm"], 2.0);
        assert!(row["emulator"]["spread_mm"].is_number(), "{row}");
    }
    assert_eq!(v["snapshot"]["particle_size_mm"], 3.0);
    assert!(md.contains("one live 3-D MPS run at l0 = 3 mm"));
    assert!(md.contains("Comparison model — no gel: the free-settling bound."));
}

/// `flow ARGS` with default options (no --plate-radius) runs to the end on a plate
/// sized from the emulator; returns its summary.
fn default_plate_runs_to_the_end(tag: &str, args: &[&str]) -> serde_json::Value {
    let d = tmp(tag);
    let v = run_summary(
        &["flow"].iter().chain(args).copied().collect::<Vec<_>>(),
        &d,
    );
    let sizing = v["plate_sizing"].as_str().unwrap_or_default().to_string();
    assert!(sizing.contains("emulator"), "{sizing}");
    v
}

#[test]
fn the_default_plate_holds_issue_33s_mix() {
    // At 6 mm to stay fast: the 2 mm run (slow suite below) runs to the end on the same
    // 196 mm plate (307.2 mm against 284.6 mm here), the behaviour is the same.
    // slurry-mps flow --particle-size 6 --yield-stress 21 --plastic-viscosity 0.15 --density 1300 --quiet --out DIR
    let v = default_plate_runs_to_the_end(
        "plate-33",
        &[
            "--particle-size",
            "6",
            "--yield-stress",
            "21",
            "--plastic-viscosity",
            "0.15",
            "--density",
            "1300",
        ],
    );
    // 1.3 x the emulator's 301 mm / 2 (the thin-layer plate was 160 mm).
    assert_at(&v, &["plate_radius_mm"], 195.52932115726864, REPRODUCIBLE);
    assert_at(&v, &["spread_mm"], 284.5677214642158, REPRODUCIBLE);
}

#[test]
#[ignore = "slow validation: two 2 mm flow tests on large plates (minutes)"]
fn the_default_plate_holds_the_low_eta_corner_at_2_mm() {
    // The box's (1 Pa, 0.01 Pa.s) corner at the emulator's 2 mm: at 6 mm the film runs
    // past the plate the 2 mm spread suggests (the 383 mm plate is reached at 0.61 s):
    // not the same behaviour, so this check is at 2 mm only.
    // slurry-mps flow --yield-stress 1 --plastic-viscosity 0.01 --quiet --out DIR
    let v = default_plate_runs_to_the_end(
        "plate-corner",
        &["--yield-stress", "1", "--plastic-viscosity", "0.01"],
    );
    // 1.3 x the emulator's 590 mm / 2 (the thin-layer plate was 263 mm); the spread is
    // the design's run at this point (measured 2026-12-22: 633 s wall).
    assert_at(&v, &["plate_radius_mm"], 382.8359289708973, REPRODUCIBLE);
    assert_at(&v, &["spread_mm"], 590.0022629046393, REPRODUCIBLE);
    // slurry-mps flow --yield-stress 21 --plastic-viscosity 0.15 --density 1300 --quiet --out DIR
    let v = default_plate_runs_to_the_end(
        "plate-33-2mm",
        &[
            "--yield-stress",
            "21",
            "--plastic-viscosity",
            "0.15",
            "--density",
            "1300",
        ],
    );
    assert_at(&v, &["plate_radius_mm"], 195.52932115726864, REPRODUCIBLE);
    assert_at(&v, &["spread_mm"], 307.1982711729491, REPRODUCIBLE);
}
