//! Flow-test validation at coarse resolution (the full tables are in docs/validation.md).

use mps_core::params::SolverParams;
use mps_core::runner::RunOptions;
use slurry::flow_test::{run_flow, FlowOutcome, FlowTestConfig, Symmetry};
use slurry::rheology::RheologyParams;

fn run<const D: usize>(cfg: &FlowTestConfig, l0: f64) -> FlowOutcome {
    let params = SolverParams {
        spacing: l0,
        ..Default::default()
    };
    run_flow::<D>(cfg, &params, &RunOptions::default(), &mut |_| {}).unwrap()
}

/// A 3-D flow test with the viscous stress operator at spacing `l0` (m).
fn run_stress(cfg: &FlowTestConfig, l0: f64) -> FlowOutcome {
    let mut params = SolverParams {
        spacing: l0,
        ..Default::default()
    };
    params.viscous.operator = mps_core::params::ViscousOperator::Stress;
    run_flow::<3>(cfg, &params, &RunOptions::default(), &mut |_| {}).unwrap()
}

fn bingham(ty: f64, eta: f64) -> FlowTestConfig {
    FlowTestConfig {
        rheology: RheologyParams::bingham(ty, eta, 0.05),
        ..Default::default()
    }
}

/// 3-D cylinder, τy = 20 Pa, η = 1 Pa·s, 5 mm particles (quarter model): the final
/// spread is within 8 % of the Roussel–Coussot thin-layer stop solution for the simulated
/// sample volume (measured −6.1 % two-line, +0.4 % equivalent-area, 2026-12-14; −3.9 % before
/// the wall law and the incremental projection).
#[test]
#[ignore = "slow validation: 3-D cylinder at 5 mm to the stop (43 s in nextest on 2 shared cores)"]
fn cylinder_spread_matches_roussel_coussot() {
    let cfg = bingham(20.0, 1.0);
    let out = run::<3>(&cfg, 0.005);
    let rc = cfg
        .roussel_coussot_diameter_m(out.setup.sample_volume)
        .unwrap();
    let err = (out.result.spread_m - rc) / rc;
    eprintln!(
        "spread {:.1} mm, Roussel-Coussot {:.1} mm, error {:.2} %, stop {:?} s",
        out.result.spread_m * 1e3,
        rc * 1e3,
        100.0 * err,
        out.result.stop_time_s
    );
    assert!(err.abs() < 0.08, "error {:.2} %", 100.0 * err);
    assert!(out.result.stop_time_s.is_some());
    // x and y spreads agree (the quarter model is symmetric by construction).
    assert!((out.result.spread_x_m - out.result.spread_y_m).abs() < 0.01 * rc);
}

/// Plane heap (2-D), τy = 10 Pa, η = 1 Pa·s, 2 mm: half-length within 10 % of Liu & Mei
/// τy = 9 ρ g A² / (32 L³) in the thin regime (h0/L ≈ 0.09; measured −3.0 % with the CLI
/// run of docs/validation.md §7c, −6.8 % before the wall law and incremental projection).
#[test]
#[ignore = "slow validation: 2-D heap at 2 mm to the stop (40 s in nextest on 2 shared cores)"]
fn plane_heap_matches_liu_mei() {
    let cfg = bingham(10.0, 1.0);
    let out = run::<2>(&cfg, 0.002);
    let l = cfg.heap_half_length_m(out.setup.sample_volume).unwrap();
    let err = (0.5 * out.result.spread_m - l) / l;
    eprintln!(
        "half-length {:.1} mm, Liu-Mei {:.1} mm, error {:.2} %",
        0.5 * out.result.spread_m * 1e3,
        l * 1e3,
        100.0 * err
    );
    assert!(err.abs() < 0.10, "error {:.2} %", 100.0 * err);
}

/// τy = 0: the fluid keeps spreading, the stop rule must not fire.
#[test]
#[ignore = "slow validation: 2-D Newtonian spread for 0.8 s (24 s in nextest on 2 shared cores)"]
fn newtonian_limit_does_not_stop() {
    let mut cfg = bingham(0.0, 0.5);
    cfg.stop.max_time_s = 0.8;
    let out = run::<2>(&cfg, 0.002);
    assert_eq!(out.result.stop_time_s, None);
    let s = &out.probe.samples;
    let last = s.last().unwrap();
    let before = s
        .iter()
        .rev()
        .find(|x| x.time_s <= last.time_s - 0.2)
        .unwrap();
    let speed = 0.5 * (last.spread_eq_m - before.spread_eq_m) / (last.time_s - before.time_s);
    eprintln!("Newtonian front speed over the last 0.2 s: {speed:.4} m/s");
    assert!(speed > cfg.stop.speed_m_s, "front speed {speed}");
}

/// The symmetric (half) 2-D model gives the spread of the full one within 2 %.
#[test]
#[ignore = "slow validation: half and full 2-D models to the stop (105 s in nextest on 2 shared cores)"]
fn symmetric_model_matches_full_model() {
    let mut cfg = bingham(20.0, 1.0);
    let half = run::<2>(&cfg, 0.002);
    cfg.symmetry = Symmetry::Full;
    let full = run::<2>(&cfg, 0.002);
    let d = (half.result.spread_m - full.result.spread_m) / full.result.spread_m;
    eprintln!(
        "half {:.1} mm, full {:.1} mm ({:.2} %)",
        half.result.spread_m * 1e3,
        full.result.spread_m * 1e3,
        100.0 * d
    );
    assert!(d.abs() < 0.02, "{:.2} %", 100.0 * d);
}

/// The slump regime with the viscous stress operator (issue 30): τy = 400 Pa, η = 1 Pa·s,
/// 6 mm particles, quarter model with its symmetry planes mirrored. Pashias et al. (1996)
/// give a centre height of 79.1 mm for the 80 mm cylinder (77.1 mm with the von Mises
/// criterion of our law); recorded 76.37 mm with the pressure mirrored at the planes too
/// (76.11 with the PPE's walls there, 75.7 with the wall ghosts of the first viscous
/// mirror; docs/validation.md §7e).
/// The Laplacian operator gives 36.7 mm at this size.
#[test]
#[ignore = "slow validation: 3-D quarter slump at 6 mm to its arrest (about 35 s on 2 shared cores)"]
fn stiff_slump_holds_its_height_with_the_stress_operator() {
    let mut cfg = bingham(400.0, 1.0);
    cfg.stop.max_time_s = 8.0;
    let out = run_stress(&cfg, 0.006);
    let h = out.result.center_height_m * 1e3;
    eprintln!("centre height {h:.2} mm");
    assert!(
        (h - 76.37).abs() < 0.4,
        "centre height {h:.2} mm (recorded 76.37)"
    );
    assert!(
        (h - 79.1).abs() / 79.1 < 0.10,
        "{h:.2} mm against Pashias 79.1"
    );
}

/// The quasi-static slump with the divergence penalty (docs/validation.md §7e,
/// docs/decisions.md "Divergence penalty"): τy = 250 Pa, η = 30 Pa·s, quarter model at
/// 6 mm to the arrest, stress operator with κ = λ/μ = 10. Recorded 66.3 mm (52.3 mm
/// without the penalty); Pashias et al. (1996) 69.6 mm for the 80 mm cylinder (68.5 mm
/// for the 78 mm fill of 6 mm particles, 65.6 mm with our von Mises criterion).
#[test]
#[ignore = "slow validation: 3-D quarter slump at 6 mm to its arrest (about 35 s on 2 shared cores)"]
fn slump_with_the_divergence_penalty_is_within_ten_percent_of_pashias() {
    let mut cfg = bingham(250.0, 30.0);
    cfg.stop.max_time_s = 8.0;
    let mut params = SolverParams {
        spacing: 0.006,
        ..Default::default()
    };
    params.viscous.operator = mps_core::params::ViscousOperator::Stress;
    params.viscous.bulk_penalty = 10.0;
    let out = run_flow::<3>(&cfg, &params, &RunOptions::default(), &mut |_| {}).unwrap();
    let h = out.result.center_height_m * 1e3;
    eprintln!("centre height {h:.2} mm at {:.3} s", out.result.end_time_s);
    assert!(
        (h - RECORDED_PENALTY_SLUMP_MM).abs() < 0.4,
        "centre height {h:.2} mm (recorded {RECORDED_PENALTY_SLUMP_MM})"
    );
    assert!(
        (h - 69.6).abs() / 69.6 < 0.10,
        "{h:.2} mm against Pashias 69.6"
    );
}

/// Centre height (mm) of [`slump_with_the_divergence_penalty_is_within_ten_percent_of_pashias`].
const RECORDED_PENALTY_SLUMP_MM: f64 = 66.3;

/// The quasi-static slump protocol (docs/validation.md §7e): τy = 250 Pa with η = 100
/// Pa·s (inertia out) and γ̇c = 0.005 1/s (the bi-viscosity creep ten times slower than the
/// paper's), the full model at 6 mm (a 78 mm fill), the stress operator, read at 2 s.
/// Pashias et al. (1996) give 68.5 mm for the 78 mm fill (64.6 mm with the von Mises
/// criterion of our law). Recorded 66.30 mm; the deposit still creeps, 62.7 mm at 8 s.
/// The quarter model and the Laplacian operator are lower (docs/validation.md §7e).
#[test]
#[ignore = "slow validation: 3-D full slump at 6 mm to 2 s (about 110 s on 2 shared cores)"]
fn quasi_static_slump_is_within_ten_percent_of_pashias() {
    let mut cfg = FlowTestConfig {
        rheology: RheologyParams::bingham(250.0, 100.0, 0.005),
        symmetry: Symmetry::Full,
        ..Default::default()
    };
    cfg.stop.max_time_s = 2.0;
    cfg.arrest.speed_m_s = 1e-10;
    let out = run_stress(&cfg, 0.006);
    let h = out.result.center_height_m * 1e3;
    eprintln!("centre height {h:.3} mm at {:.3} s", out.result.end_time_s);
    assert!(
        (h - 66.30).abs() < 0.4,
        "centre height {h:.2} mm (recorded 66.30)"
    );
    assert!(
        (h - 68.5).abs() / 68.5 < 0.10,
        "{h:.2} mm against Pashias 68.5"
    );
}
