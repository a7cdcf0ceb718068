//! Tests of the inversion on analytic stand-in models (and the MPS model's cache key).

use super::*;
use crate::flow_test::FlowTestConfig;
use std::sync::atomic::{AtomicUsize, Ordering};

#[test]
fn the_mps_cache_key_names_the_solver_sources_not_the_package_version() {
    assert_eq!(SOLVER_SOURCE_HASH.len(), 16);
    assert!(SOLVER_SOURCE_HASH.chars().all(|c| c.is_ascii_hexdigit()));
    let m = MpsFlowModel::new(FlowTestConfig::default(), 0.007).unwrap();
    let key = m.key();
    assert!(
        key.starts_with(&format!("mps-3d src={SOLVER_SOURCE_HASH} config=")),
        "{key}"
    );
    assert!(
        !key.contains(concat!(" v", env!("CARGO_PKG_VERSION"), " ")),
        "{key}"
    );
    // τy and η are not part of the model key (the cache adds the run's own).
    let mut other = m.clone();
    other.config.rheology.yield_stress_pa = 99.0;
    assert_eq!(other.key(), key);
    other.solver.spacing = 0.006;
    assert_ne!(other.key(), key);
}

/// Analytic stand-in: spread = k × Roussel–Coussot (τ) × (1 + c ln η) (a weak η
/// effect), stop time = t0 + a ln(η / 0.1).
struct Synthetic {
    k: f64,
    c: f64,
    t0: f64,
    a: f64,
    non_monotone: bool,
    calls: AtomicUsize,
}

impl Synthetic {
    fn new() -> Self {
        Self {
            k: 1.08,
            c: -0.01,
            t0: 0.25,
            a: 0.05,
            non_monotone: false,
            calls: AtomicUsize::new(0),
        }
    }
    fn spread(&self, tau: f64, eta: f64) -> f64 {
        let omega = std::f64::consts::PI * 0.04f64.powi(2) * 0.08;
        let d = 2.0
            * (225.0 * 1191.0 * 9.81 * omega * omega
                / (128.0 * std::f64::consts::PI.powi(2) * tau))
                .powf(0.2);
        let d = if self.non_monotone {
            // Increases with τ: the wrong sign.
            0.2 * (tau / 10.0).powf(0.1)
        } else {
            d
        };
        self.k * d * (1.0 + self.c * eta.ln())
    }
}

impl FlowModel for Synthetic {
    fn key(&self) -> String {
        format!(
            "synthetic k={} c={} t0={} a={} nm={}",
            self.k, self.c, self.t0, self.a, self.non_monotone
        )
    }
    fn particle_size_m(&self) -> f64 {
        0.0
    }
    fn run(&self, tau: f64, eta: f64) -> Result<Forward, ForwardError> {
        self.calls.fetch_add(1, Ordering::SeqCst);
        Ok(Forward {
            spread_m: self.spread(tau, eta),
            stop_time_s: Some(self.t0 + self.a * (eta / 0.1).ln()),
            steps: 0,
            wall_time_s: 0.0,
            fluid_particles: 0,
            reached_plate_edge: false,
        })
    }
    fn analytic_yield_stress_pa(&self, spread_m: f64) -> f64 {
        roussel_coussot_yield_stress_pa(1191.0, 9.81, self.volume(), spread_m)
    }
}

impl Synthetic {
    fn volume(&self) -> f64 {
        std::f64::consts::PI * 0.04f64.powi(2) * 0.08
    }
}

/// `invert` with the default options, no fine pass and an in-memory cache.
fn invert_in_memory(m: &dyn FlowModel, t: Target) -> InverseResult {
    invert(
        &t,
        m,
        None,
        &RunCache::in_memory(),
        &InverseOptions::default(),
    )
    .unwrap()
}

fn target(spread_mm: f64, stop: Option<f64>) -> Target {
    Target {
        case: "Case-X".into(),
        age_min: 0.0,
        spread_m: spread_mm * 1e-3,
        stop_time_s: stop,
        density_kg_m3: None,
    }
}

#[test]
fn analytic_inversion_round_trips_flow_test_config() {
    let mut c = FlowTestConfig::default();
    let omega = c.sample_volume_m3();
    c.rheology.yield_stress_pa = 20.0;
    let d = c.roussel_coussot_diameter_m(omega).unwrap();
    let ty = roussel_coussot_yield_stress_pa(c.density_kg_m3, c.gravity_m_s2, omega, d);
    assert!((ty - 20.0).abs() < 1e-9, "{ty}");
}

#[test]
fn converges_on_spread_and_stop_time() {
    let m = Synthetic::new();
    let cache = RunCache::in_memory();
    let o = InverseOptions::default();
    let t = target(245.0, Some(0.35));
    let r = invert(&t, &m, None, &cache, &o).unwrap();
    assert!(r.spread_converged, "{r:?}");
    assert!(r.spread_residual_rel.abs() <= 0.01);
    assert_eq!(r.eta_status, EtaStatus::Matched, "{r:?}");
    assert!(r.stop_residual_s.unwrap().abs() <= 0.02);
    // The true η for 0.35 s is 0.1 e^2 = 0.739; the tolerance allows ±0.02 s / 0.05.
    let eta_true = 0.1 * (0.1f64 / 0.05).exp();
    assert!(
        (r.plastic_viscosity_pa_s.ln() - eta_true.ln()).abs() < 0.02 / 0.05 + 1e-9,
        "{}",
        r.plastic_viscosity_pa_s
    );
    // The analytic start is biased by k = 1.08 (τ ∝ k^5 = 1.47 ×).
    assert!(r.yield_stress_pa > 1.3 * r.analytic_yield_stress_pa);
    assert!(r.runs.len() <= 12, "{} runs", r.runs.len());
    assert_eq!(r.simulations, m.calls.load(Ordering::SeqCst));
    // Uncertainty: spread ± 5 mm with slope ≈ −0.2 → τ × exp(±0.0204 / 0.2) ≈ ±10 %.
    let (lo, hi) = r.yield_stress_range_pa.unwrap();
    assert!(lo < r.yield_stress_pa && hi > r.yield_stress_pa);
    assert!(
        ((hi / lo).ln() - 2.0 * 0.005 / 0.245 / 0.2).abs() < 0.02,
        "{lo} {hi}"
    );
    let (elo, ehi) = r.viscosity_range_pa_s.unwrap();
    assert!(((ehi / elo).ln() - 2.0).abs() < 0.05, "{elo} {ehi}");
}

#[test]
fn strongly_coupled_spread_and_stop_time_both_match() {
    // The spread falls 10 % per factor 4 in η, as the 7 mm MPS model does.
    let mut m = Synthetic::new();
    m.c = -0.075;
    let t = target(245.0, Some(0.38));
    let r = invert(
        &t,
        &m,
        None,
        &RunCache::in_memory(),
        &InverseOptions::default(),
    )
    .unwrap();
    assert!(r.spread_converged, "{r:?}");
    assert_eq!(r.eta_status, EtaStatus::Matched, "{r:?}");
    assert!(r.stop_residual_s.unwrap().abs() <= 0.02);
    // The reported pair reproduces the reported spread.
    let s = m.spread(r.yield_stress_pa, r.plastic_viscosity_pa_s);
    assert!((s - r.spread_simulated_m).abs() < 1e-12);
    assert!(r.runs.len() <= 20, "{} runs", r.runs.len());
}

#[test]
fn stepwise_spread_stops_at_the_resolution_and_says_so() {
    // Spread in 8 mm steps (a coarse particle model): 1 % of 180 mm is unreachable
    // when the target lies between two steps.
    struct Steps;
    impl FlowModel for Steps {
        fn key(&self) -> String {
            "steps".into()
        }
        fn particle_size_m(&self) -> f64 {
            0.008
        }
        fn run(&self, tau: f64, _eta: f64) -> Result<Forward, ForwardError> {
            let d = 0.4 * (tau / 1.0).powf(-0.2);
            Ok(Forward {
                spread_m: (d / 0.008).floor() * 0.008 + 0.004,
                stop_time_s: Some(0.3),
                steps: 0,
                wall_time_s: 0.0,
                fluid_particles: 0,
                reached_plate_edge: false,
            })
        }
        fn analytic_yield_stress_pa(&self, spread_m: f64) -> f64 {
            (spread_m / 0.4).powf(-5.0)
        }
    }
    // Steps at ..., 0.172, 0.180, 0.188 m: the target 0.178 m is 1.1 % from the
    // nearest step.
    let t = target(178.0, None);
    let r = invert(
        &t,
        &Steps,
        None,
        &RunCache::in_memory(),
        &InverseOptions::default(),
    )
    .unwrap();
    assert!(!r.spread_converged, "{r:?}");
    assert!(
        r.spread_residual_rel.abs() < 0.03,
        "{}",
        r.spread_residual_rel
    );
    assert!(r.runs.len() <= 11, "{} runs", r.runs.len());
}

#[test]
fn spread_only_target_keeps_eta() {
    let m = Synthetic::new();
    let r = invert_in_memory(&m, target(200.0, None));
    assert_eq!(r.eta_status, EtaStatus::NoTarget);
    assert_eq!(r.plastic_viscosity_pa_s, 0.3);
    assert!(r.spread_converged);
    assert!(r.stop_residual_s.is_none());
}

#[test]
fn insensitive_stop_time_is_reported_not_faked() {
    let mut m = Synthetic::new();
    m.a = 0.0; // the stop time does not depend on η
    m.t0 = 0.25;
    let r = invert_in_memory(&m, target(230.0, Some(0.35)));
    assert!(
        matches!(r.eta_status, EtaStatus::Insensitive { .. }),
        "{:?}",
        r.eta_status
    );
    assert_eq!(r.plastic_viscosity_pa_s, 0.3);
    assert!((r.stop_residual_s.unwrap() + 0.1).abs() < 1e-12);
    assert!(r.viscosity_range_pa_s.is_none());
}

#[test]
fn unreachable_stop_time_is_out_of_range() {
    let m = Synthetic::new();
    // 0.25 + 0.05 ln(10/0.1) = 0.48 s at the upper bound: 0.9 s is unreachable.
    let r = invert_in_memory(&m, target(230.0, Some(0.9)));
    assert!(
        matches!(r.eta_status, EtaStatus::OutOfRange { .. }),
        "{:?}",
        r.eta_status
    );
    assert_eq!(r.plastic_viscosity_pa_s, 10.0);
}

#[test]
fn repeated_call_is_served_from_the_disk_cache() {
    let dir = std::env::temp_dir().join(format!("slurry-inverse-cache-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let t = target(215.0, Some(0.35));
    let o = InverseOptions::default();
    let m1 = Synthetic::new();
    let r1 = invert(&t, &m1, None, &RunCache::on_disk(&dir).unwrap(), &o).unwrap();
    assert!(r1.simulations > 0 && r1.cache_hits == 0);
    // A fresh cache object (a new process) on the same directory.
    let m2 = Synthetic::new();
    let r2 = invert(&t, &m2, None, &RunCache::on_disk(&dir).unwrap(), &o).unwrap();
    assert_eq!(m2.calls.load(Ordering::SeqCst), 0);
    assert_eq!(r2.simulations, 0);
    assert_eq!(r2.cache_hits, r1.runs.len());
    assert_eq!(r2.yield_stress_pa, r1.yield_stress_pa);
    assert_eq!(r2.plastic_viscosity_pa_s, r1.plastic_viscosity_pa_s);
    // A different model (key) does not hit.
    let mut m3 = Synthetic::new();
    m3.k = 1.05;
    let r3 = invert(&t, &m3, None, &RunCache::on_disk(&dir).unwrap(), &o).unwrap();
    assert!(r3.simulations > 0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn non_monotone_model_fails_with_a_clear_message() {
    let mut m = Synthetic::new();
    m.non_monotone = true;
    let e = invert(
        &target(245.0, None),
        &m,
        None,
        &RunCache::in_memory(),
        &InverseOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(e, InverseError::NotMonotone { .. }), "{e}");
    let msg = e.to_string();
    assert!(msg.contains("not monotone decreasing"), "{msg}");
    assert!(msg.contains("Case-X"), "{msg}");
}

#[test]
fn unreachable_spread_reports_no_bracket() {
    let m = Synthetic::new();
    let o = InverseOptions {
        tau_bounds_pa: (1.0, 100.0),
        ..Default::default()
    };
    // 1 Pa gives about 390 mm with k = 1.08: 600 mm needs τ < 1 Pa.
    let e = invert(&target(600.0, None), &m, None, &RunCache::in_memory(), &o).unwrap_err();
    assert!(matches!(e, InverseError::NoBracket { .. }), "{e}");
    assert!(e.to_string().contains("cannot be bracketed"));
}

#[test]
fn fine_pass_refines_from_the_coarse_result() {
    let coarse = Synthetic::new();
    let mut fine = Synthetic::new();
    fine.k = 1.05; // a converged solver gives a smaller spread
    let t = target(240.0, Some(0.3));
    let r = invert(
        &t,
        &coarse,
        Some(&fine),
        &RunCache::in_memory(),
        &InverseOptions::default(),
    )
    .unwrap();
    assert!(r.runs.iter().any(|x| x.pass == 1));
    assert!(r.spread_converged);
    // The final spread is the fine model's.
    let s = fine.spread(r.yield_stress_pa, r.plastic_viscosity_pa_s);
    assert!((s - r.spread_simulated_m).abs() < 1e-12);
    assert!(
        fine.calls.load(Ordering::SeqCst) <= 6,
        "fine runs {:?}",
        fine.calls
    );
}

#[test]
fn parallel_inversions_share_the_cache_deterministically() {
    let m = Synthetic::new();
    let cache = RunCache::in_memory();
    let o = InverseOptions::default();
    let ts = [target(245.0, Some(0.35)), target(215.0, Some(0.3))];
    let serial: Vec<InverseResult> = ts
        .iter()
        .map(|t| invert(t, &m, None, &RunCache::in_memory(), &o).unwrap())
        .collect();
    let par: Vec<InverseResult> = std::thread::scope(|s| {
        let hs: Vec<_> = ts
            .iter()
            .map(|t| s.spawn(|| invert(t, &m, None, &cache, &o).unwrap()))
            .collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (a, b) in serial.iter().zip(&par) {
        assert_eq!(a.yield_stress_pa, b.yield_stress_pa);
        assert_eq!(a.plastic_viscosity_pa_s, b.plastic_viscosity_pa_s);
    }
}

#[test]
fn round_param_keeps_four_digits() {
    assert_eq!(round_param(12.3456), 12.35);
    assert_eq!(round_param(0.0012344), 0.001234);
    assert_eq!(round_param(0.0), 0.0);
}

#[test]
fn options_are_checked() {
    let o = InverseOptions {
        spread_tol_rel: 0.0,
        ..Default::default()
    };
    assert!(o.validate().unwrap_err().0.contains("spread tolerance"));
    let o = InverseOptions {
        eta_initial_pa_s: 50.0,
        ..Default::default()
    };
    assert!(o.validate().unwrap_err().0.contains("outside the bounds"));
}
