//! Validation at coarse resolution against references produced by others (analytic
//! solutions, experiment). Full-resolution tables: docs/validation.md.

use mps_core::cases::{dambreak, hydrostatic, poiseuille};
use mps_core::runner::{run, Probe, RunOptions};
use mps_core::{Kind, SimError, Simulation, SolverParams};

fn quiet<const D: usize>(
    sim: &mut Simulation<D>,
    probe: &mut dyn Probe<D>,
) -> mps_core::runner::RunStats {
    run(sim, probe, &RunOptions::default(), &mut |_, _| {}).expect("run")
}

fn hydro<const D: usize>(l0: f64, end: f64) -> hydrostatic::HydrostaticResult {
    hydro_with::<D>(l0, end, 1e-3, SolverParams::default())
}

fn hydro_with<const D: usize>(
    l0: f64,
    end: f64,
    viscosity: f64,
    params: SolverParams,
) -> hydrostatic::HydrostaticResult {
    let cfg = hydrostatic::HydrostaticConfig {
        end_time: end,
        viscosity,
        ..Default::default()
    };
    let params = SolverParams {
        spacing: l0,
        ..params
    };
    let mut sim = cfg.build::<D>(&params).unwrap();
    let mut probe = hydrostatic::PressureProbe {
        end_s: end,
        average_from_s: end * 0.75,
        ..Default::default()
    };
    quiet(&mut sim, &mut probe);
    hydrostatic::evaluate(&sim, &probe, &cfg)
}

#[test]
#[ignore = "slow validation: 2-D hydrostatic column for 2 s (15 s in nextest on 2 shared cores)"]
fn hydrostatic_2d_pressure_within_3_percent() {
    // 0.2 m × 0.4 m column, l0 = 10 mm (20 × 40 particles), 2 s.
    let r = hydro::<2>(0.01, 2.0);
    eprintln!("2D: {r:?}");
    assert!(
        r.pressure_error_percent < 3.0,
        "{}",
        r.pressure_error_percent
    );
    assert!(
        r.wall_pressure_error_percent < 3.0,
        "{}",
        r.wall_pressure_error_percent
    );
    // At rest up to particle-scale noise: rms speed below 2 % of sqrt(gH) ≈ 2 m/s.
    let rms = (2.0 * r.kinetic_energy_final_j / (1000.0 * 0.2 * 0.4)).sqrt();
    assert!(rms < 0.04, "rms speed {rms}");
}

#[test]
#[ignore = "slow validation: two 2-D columns at 200 Pa s (55 s in nextest on 2 shared cores)"]
fn very_viscous_column_at_rest_is_hydrostatic() {
    // μ = 200 Pa·s (a bi-viscosity plug): μΔt/(ρ l0²) ≈ 10 at l0 = 10 mm. The incremental
    // projection (default) keeps the pressure hydrostatic (measured 0.15 %); the classic
    // non-incremental split lets the walls carry part of the weight through viscous
    // stress (measured 13.5 % low).
    let r = hydro_with::<2>(0.01, 2.0, 200.0, SolverParams::default());
    eprintln!("incremental: {r:?}");
    assert!(
        r.pressure_error_percent < 1.0,
        "{}",
        r.pressure_error_percent
    );
    let mut old = SolverParams::default();
    old.viscous.incremental_pressure = false;
    let r = hydro_with::<2>(0.01, 2.0, 200.0, old);
    eprintln!("non-incremental: {r:?}");
    assert!(
        r.pressure_error_percent > 8.0,
        "{}",
        r.pressure_error_percent
    );
}

fn film(l0: f64, wall: mps_core::params::WallViscosityModel) -> poiseuille::PoiseuilleResult {
    let mut params = SolverParams {
        spacing: l0,
        ..Default::default()
    };
    params.viscous.wall_viscosity = wall;
    let cfg = poiseuille::PoiseuilleConfig {
        free_surface: true,
        half_width: 0.005,
        yield_stress: 5.0,
        ..Default::default()
    };
    let mut sim = cfg.build(&params).unwrap();
    let mut probe = poiseuille::SteadyProbe {
        end_s: cfg.end_time,
    };
    quiet(&mut sim, &mut probe);
    poiseuille::evaluate(&sim, &cfg)
}

#[test]
fn bingham_film_five_particles_thick_matches_exact_profile() {
    // Open-channel film 5 mm deep on a no-slip wall, l0 = 1 mm (5 particles), τy = 5 Pa
    // (plug: the upper half), μ_y/η = 1000. The wall law (default) evaluates the
    // rheology at the wall shear rate: L2 6.6 % measured (4.7 % without the moment-
    // corrected viscous Laplacian, which is exact only in the film's interior). With the particle's own,
    // neighbourhood-averaged shear rate the layer next to the wall reads γ̇ < γ̇c, takes
    // the unyielded viscosity and the film runs at half speed (51.5 % measured).
    use mps_core::params::WallViscosityModel;
    let r = film(0.001, WallViscosityModel::WallShear);
    eprintln!("wall law: L2 {:.2} %", r.l2_error_percent);
    assert!(r.l2_error_percent < 8.0, "{}", r.l2_error_percent);
    let r = film(0.001, WallViscosityModel::Particle);
    eprintln!("particle viscosity: L2 {:.2} %", r.l2_error_percent);
    assert!(r.l2_error_percent > 30.0, "{}", r.l2_error_percent);
}

#[test]
#[ignore = "slow validation: 3-D hydrostatic column (99 s in nextest on 2 shared cores)"]
fn hydrostatic_3d_pressure_within_3_percent() {
    // 0.2 × 0.2 × 0.4 m, l0 = 20 mm (10 × 10 × 20 particles), 1 s.
    let r = hydro::<3>(0.02, 1.0);
    eprintln!("3D: {r:?}");
    assert!(
        r.pressure_error_percent < 3.0,
        "{}",
        r.pressure_error_percent
    );
    // Coarse 3-D (10 × 10 × 20) is noisier: rms speed below 3 % of sqrt(gH) (measured 2.0 %).
    let rms = (2.0 * r.kinetic_energy_final_j / (1000.0 * 0.2 * 0.2 * 0.4)).sqrt();
    assert!(rms < 0.06, "rms speed {rms}");
}

#[test]
#[ignore = "slow validation: four channels at w/l0 = 40 (280 s in nextest on 2 shared cores)"]
fn bingham_poiseuille_matches_bi_viscosity_profile_at_every_ratio() {
    // w/l0 = 40; the time step must be the Courant one whatever μ_y/η.
    let params = SolverParams {
        spacing: 0.00025,
        ..Default::default()
    };
    // One channel run to steady state: the result and the number of steps.
    let run = |params: &SolverParams, ratio: f64| {
        let cfg = poiseuille::PoiseuilleConfig {
            viscosity_ratio: ratio,
            ..Default::default()
        };
        let mut sim = cfg.build(params).unwrap();
        let mut probe = poiseuille::SteadyProbe {
            end_s: cfg.end_time,
        };
        quiet(&mut sim, &mut probe);
        (poiseuille::evaluate(&sim, &cfg), sim.steps())
    };
    let mut steps = Vec::new();
    for ratio in [1e2, 1e3, 1e4] {
        let (r, step) = run(&params, ratio);
        eprintln!(
            "ratio {ratio}: L2 {:.3} %, vs ideal {:.3} %, steps {}",
            r.l2_error_percent, r.l2_error_vs_ideal_bingham_percent, step
        );
        // Measured 1.34 / 1.22 / 1.23 % with the moment-corrected viscous Laplacian
        // (docs/validation.md §4; 2.4 / 2.9 / 3.1 % with the lattice constant).
        assert!(
            r.l2_error_percent < 3.0,
            "ratio {ratio}: {}",
            r.l2_error_percent
        );
        assert!(r.cross_flow_ratio < 0.05);
        steps.push(step);
    }
    // Same number of steps (±2 %) at 1e2 and 1e4: no viscous time-step limit.
    let (a, b) = (steps[0] as f64, steps[2] as f64);
    assert!((a - b).abs() / a < 0.02, "steps {steps:?}");
    // The lattice-constant Laplacian loses strength as the layers slide (measured 3.1 %
    // at 10⁴): the correction is what brings the error under 3 %.
    let mut plain = params.clone();
    plain.viscous.moment_corrected = false;
    let (r, _) = run(&plain, 1e4);
    eprintln!(
        "lattice constant, ratio 1e4: L2 {:.3} %",
        r.l2_error_percent
    );
    assert!(r.l2_error_percent > 2.5, "{}", r.l2_error_percent);
}

fn dam(
    l0: f64,
    end_t: f64,
) -> (
    Simulation<2>,
    dambreak::FrontProbe,
    dambreak::DamBreakConfig,
) {
    let cfg = dambreak::DamBreakConfig {
        end_t_dimensionless: end_t,
        ..Default::default()
    };
    let params = SolverParams {
        spacing: l0,
        ..Default::default()
    };
    let sim = cfg.build::<2>(&params).unwrap();
    let probe = dambreak::FrontProbe {
        series: Vec::new(),
        end_s: end_t * cfg.time_scale(9.81),
    };
    (sim, probe, cfg)
}

/// Relative tolerance for a value recorded from this code: the solver is deterministic and
/// bit-identical across thread counts, so only a change of the arithmetic moves it.
const REPRODUCIBLE: f64 = 1e-9;

#[track_caller]
fn assert_recorded(what: &str, got: f64, want: f64, rel: f64) {
    let err = (got - want).abs() / want.abs();
    assert!(
        err <= rel,
        "{what} = {got:.12e}, recorded {want:.12e} (relative difference {err:.2e})"
    );
}

#[test]
fn dambreak_front_matches_martin_moyce_with_the_literature_shift() {
    // l0 = a/20, T ≤ 3 (docs/validation.md §3 has a/20 … a/80; the values below are those
    // of `slurry-mps validate dambreak --spacing 0.005`).
    let (mut sim, mut probe, cfg) = dam(0.005, 3.0);
    quiet(&mut sim, &mut probe);
    let (a, g) = (cfg.column_width, 9.81);
    let c = dambreak::compare(&probe.series, a, g, 3.0);
    eprintln!("{:?}", c.points);
    assert_eq!(c.points.len(), 4);
    // Unshifted, the front leads the data (Martin & Moyce's clock starts before their gate
    // has cleared the column): 21.3 %, recorded.
    assert_recorded(
        "unshifted error %",
        c.max_front_error_percent,
        21.314905076776636,
        REPRODUCIBLE,
    );
    // Ahead of the data at every point, and inside Ritter's inviscid bound.
    for p in &c.points {
        assert!(p.2 > p.1);
        assert!(p.2 < 1.0 + 2.0 * p.0);
    }
    // With the fixed literature shift ΔT = 0.25 (simulation at T vs data at T + ΔT) the
    // front is within issue 2's 10 % target: 3.92 % here, 3.97 % at a/40.
    let s = dambreak::compare_shifted(&probe.series, a, g, 3.0, dambreak::LITERATURE_TIME_SHIFT);
    eprintln!("shifted: {:?}", s.points);
    assert_eq!(s.points.len(), 4);
    assert!(
        s.max_front_error_percent < 10.0,
        "{}",
        s.max_front_error_percent
    );
    assert_recorded(
        "shifted error %",
        s.max_front_error_percent,
        3.9195572690929894,
        REPRODUCIBLE,
    );
    // The shift-free front speed dZ/dT over T = 1.19–2.51 against Martin & Moyce's 1.127
    // (same fit on their data): 1.234 here, 1.235 at a/40, i.e. 9.5 % fast, inside the
    // same 10 % target but only just.
    let v = dambreak::front_speed(&probe.series, a, g).unwrap();
    let v_ref = dambreak::front_speed_reference();
    eprintln!("front speed {v:.4}, Martin & Moyce {v_ref:.4}");
    assert!((v / v_ref - 1.0).abs() < 0.10, "{v} vs {v_ref}");
    assert_recorded("front speed", v, 1.2336665618807399, REPRODUCIBLE);
}

#[test]
fn dambreak_is_identical_on_one_and_two_threads() {
    let go = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let (mut sim, _, _) = dam(0.005, 1.0);
                for _ in 0..150 {
                    sim.step().unwrap();
                }
                let order = sim.particles().slots_by_id();
                order
                    .iter()
                    .map(|&s| sim.particles().pos[s])
                    .collect::<Vec<_>>()
            })
    };
    let a = go(1);
    let b = go(2);
    assert!(a
        .iter()
        .zip(&b)
        .all(|(x, y)| x[0].to_bits() == y[0].to_bits() && x[1].to_bits() == y[1].to_bits()));
}

#[test]
fn restart_from_checkpoint_reaches_the_same_state() {
    let dir = std::env::temp_dir().join(format!("mps-restart-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let end_t = 0.6;
    // Uninterrupted.
    let (mut a, mut pa, _) = dam(0.01, end_t);
    quiet(&mut a, &mut pa);
    // Killed after 40 steps (checkpoint every 20), then resumed.
    let (mut b, mut pb, _) = dam(0.01, end_t);
    let opts = RunOptions {
        out_dir: Some(dir.clone()),
        checkpoint_interval: Some(20),
        max_steps: Some(45),
        ..Default::default()
    };
    run(&mut b, &mut pb, &opts, &mut |_, _| {}).unwrap();
    let (mut c, mut pc, _) = dam(0.01, end_t);
    let opts = RunOptions {
        resume: true,
        max_steps: None,
        ..opts
    };
    run(&mut c, &mut pc, &opts, &mut |_, _| {}).unwrap();
    assert_eq!(a.steps(), c.steps());
    assert_eq!(a.time_s().to_bits(), c.time_s().to_bits());
    let (sa, sc) = (a.particles().slots_by_id(), c.particles().slots_by_id());
    for (&i, &j) in sa.iter().zip(&sc) {
        assert_eq!(
            a.particles().pos[i][0].to_bits(),
            c.particles().pos[j][0].to_bits()
        );
        assert_eq!(
            a.particles().vel[i][1].to_bits(),
            c.particles().vel[j][1].to_bits()
        );
    }
    assert_eq!(pa.series.len(), pc.series.len());
    for (x, y) in pa.series.iter().zip(&pc.series) {
        assert_eq!(
            (x.0.to_bits(), x.1.to_bits()),
            (y.0.to_bits(), y.1.to_bits())
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn escaping_particle_is_reported_with_step_time_and_id() {
    let cfg = dambreak::DamBreakConfig {
        end_t_dimensionless: 1.0,
        ..Default::default()
    };
    let params = SolverParams {
        spacing: 0.01,
        fixed_dt: Some(1e-4),
        ..Default::default()
    };
    let mut sim = cfg.build::<2>(&params).unwrap();
    let i = sim
        .particles()
        .kind
        .iter()
        .position(|&k| k == Kind::Fluid)
        .unwrap();
    let id = sim.particles().id[i];
    sim.particles_mut().vel[i] = [0.0, 1e6];
    match sim.step() {
        Err(SimError::Escaped { particle, step, .. }) => {
            assert_eq!(particle, id);
            assert_eq!(step, 1);
        }
        other => panic!("expected an escape error, got {other:?}"),
    }
}

#[test]
fn bad_setups_are_refused() {
    let p = SolverParams {
        spacing: 0.5,
        ..Default::default()
    };
    let e = dambreak::DamBreakConfig::default()
        .build::<2>(&p)
        .err()
        .unwrap();
    assert!(e.to_string().contains("spacing"), "{e}");
    let cfg = hydrostatic::HydrostaticConfig {
        density: -1.0,
        ..Default::default()
    };
    let e = cfg.build::<2>(&SolverParams::default()).err().unwrap();
    assert!(e.to_string().contains("density"), "{e}");
    let e = mps_core::Simulation::<2>::new(
        mps_core::Particles::new(),
        mps_core::domain::Domain::new([0.0; 2], [1.0; 2]),
        SolverParams::default(),
        Box::new(mps_core::rheology::Newtonian { viscosity: 1e-3 }),
        Vec::new(),
    )
    .err()
    .unwrap();
    assert!(e.to_string().contains("no fluid"), "{e}");
}

/// Plane Couette flow driven by a moving wall (moving-wall particles + no-slip mirror):
/// the steady profile is linear, u = U (y + w)/(2w). With free-slip walls the same moving
/// wall exerts no shear and the fluid stays at rest.
#[test]
fn moving_wall_drives_linear_couette_profile() {
    let (l2, umax) = couette(mps_core::params::WallSlip::NoSlip);
    eprintln!("Couette no-slip L2 error {l2:.3} %");
    assert!(l2 < 2.0, "Couette L2 error {l2} %");
    let (_, umax_free) = couette(mps_core::params::WallSlip::FreeSlip);
    eprintln!("Couette free-slip max fluid speed {umax_free:.2e} m/s (no-slip {umax:.3})");
    assert!(
        umax_free < 0.01 * 0.05,
        "free-slip wall dragged the fluid: {umax_free}"
    );
}

/// Runs the Couette case; returns (L2 error % of the linear profile, max fluid speed).
fn couette(slip: mps_core::params::WallSlip) -> (f64, f64) {
    use mps_core::boundary::RampedVelocity;
    use mps_core::domain::Domain;
    use mps_core::lattice::{fill_box, Slab};
    use mps_core::rheology::Newtonian;
    let (l0, w, len, rho, mu, u_top) = (0.001, 0.01, 0.012, 1000.0, 1.0, 0.05);
    let mut p = mps_core::Particles::<2>::new();
    fill_box(&mut p, [0.0, -w], [len, w], l0, rho);
    let first_top = p.len()
        + Slab {
            lo: [0.0, 0.0],
            size: [len, 0.0],
            surface: -w,
            up: true,
            wall_layers: 2,
            dummy_layers: 2,
        }
        .build(&mut p, l0, rho);
    Slab {
        lo: [0.0, 0.0],
        size: [len, 0.0],
        surface: w,
        up: false,
        wall_layers: 2,
        dummy_layers: 2,
    }
    .build(&mut p, l0, rho);
    for b in &mut p.body[first_top..] {
        *b = 1;
    }
    let y_top0 = p.pos[first_top][1];
    let params = SolverParams {
        spacing: l0,
        gravity: Some(vec![0.0, 0.0]),
        max_dt: Some(0.2 * l0 / u_top),
        wall_slip: slip,
        ..Default::default()
    };
    let dom = Domain::new([0.0, -w - 6.0 * l0], [len, w + 6.0 * l0]).with_periodic(0);
    let motion = RampedVelocity {
        velocity: [u_top, 0.0],
        start_s: 0.0,
        ramp_s: 0.0,
    };
    let mut sim = Simulation::new(
        p,
        dom,
        params,
        Box::new(Newtonian { viscosity: mu }),
        vec![Box::new(motion)],
    )
    .unwrap();
    // Diffusion time ρ (2w)²/μ = 0.4 s; run 1.2 s.
    while sim.time_s() < 1.2 {
        sim.step().unwrap();
    }
    let q = sim.particles();
    let (mut e2, mut n2) = (0.0, 0.0);
    for i in 0..q.len() {
        if q.kind[i] == Kind::Fluid {
            let exact = u_top * (q.pos[i][1] + w) / (2.0 * w);
            e2 += (q.vel[i][0] - exact).powi(2);
            n2 += exact * exact;
        }
    }
    let l2 = 100.0 * (e2 / n2).sqrt();
    // The moving wall kept its height and moved with its prescribed velocity.
    let s =
        q.id.iter()
            .position(|&id| id as usize == first_top)
            .unwrap();
    assert!((q.pos[s][1] - y_top0).abs() < 1e-12);
    assert!((q.vel[s][0] - u_top).abs() < 1e-12);
    let umax = (0..q.len())
        .filter(|&i| q.kind[i] == Kind::Fluid)
        .map(|i| q.vel[i][0].hypot(q.vel[i][1]))
        .fold(0.0, f64::max);
    (l2, umax)
}

fn trouton_ratio(operator: mps_core::params::ViscousOperator) -> f64 {
    let mut params = SolverParams {
        spacing: 0.0025,
        ..Default::default()
    };
    params.viscous.operator = operator;
    trouton_ratio_with(&params)
}

fn trouton_ratio_with(params: &SolverParams) -> f64 {
    use mps_core::cases::trouton;
    let cfg = trouton::TroutonConfig::default();
    let mut sim = cfg.build::<2>(params).expect("build");
    let mut probe = trouton::TopSpeedProbe {
        end_s: cfg.end_time,
        average_from_s: cfg.measure_from,
        ..Default::default()
    };
    quiet(&mut sim, &mut probe);
    trouton::evaluate(&sim, &probe, &cfg).effective_trouton_ratio
}

#[test]
#[ignore = "slow validation: two 2-D Trouton columns for 0.6 s (about 30 s on 2 shared cores)"]
fn trouton_column_resists_extension_with_the_stress_operator() {
    // W = 50 mm, H = 200 mm, μ = 8000 Pa·s, l0 = 2.5 mm (W/l0 = 20); exact T = 4 (plane
    // strain). The Laplacian's free sides carry μ ∂u/∂n = 0 (continuum T = 2): 1.702
    // measured; the stress operator, with the free-slip plate as a mirror plane, 3.460
    // with the fluid's exact mirror images across it (3.474 with the wall ghosts of the
    // first mirror, 3.276 with the plate left out; docs/validation.md §7e, recorded
    // values).
    use mps_core::params::ViscousOperator;
    assert_recorded(
        "Laplacian T",
        trouton_ratio(ViscousOperator::Laplacian),
        1.702,
        2e-3,
    );
    assert_recorded(
        "stress T",
        trouton_ratio(ViscousOperator::Stress),
        3.460,
        2e-3,
    );
}

#[test]
#[ignore = "slow validation: two 2-D Trouton columns at 5 mm for 0.6 s (about 6 s)"]
fn trouton_column_meets_the_slender_limit_with_the_divergence_penalty() {
    // The column above at l0 = 5 mm (W/l0 = 10), stress operator without and with the
    // divergence penalty κ = λ/μ = 10 (docs/decisions.md, "Divergence penalty"):
    // recorded T_eff 3.293 (+21.5 % in speed) and 4.114 (−2.8 %); exact T = 4, the
    // slender limit itself O((W/H)²) = 1/16 off.
    use mps_core::params::ViscousOperator;
    let mut params = SolverParams {
        spacing: 0.005,
        ..Default::default()
    };
    params.viscous.operator = ViscousOperator::Stress;
    assert_recorded("stress T", trouton_ratio_with(&params), 3.293, 2e-3);
    params.viscous.bulk_penalty = 10.0;
    let t = trouton_ratio_with(&params);
    assert_recorded("stress + penalty T", t, 4.114, 2e-3);
    assert!((t - 4.0).abs() / 4.0 < 0.05, "T_eff {t} against 4");
}

fn squeeze_error(operator: mps_core::params::ViscousOperator) -> f64 {
    use mps_core::cases::squeeze;
    let cfg = squeeze::SqueezeConfig::default();
    let mut params = SolverParams {
        spacing: 0.000625,
        ..Default::default()
    };
    params.viscous.operator = operator;
    let mut sim = cfg.build::<2>(&params).expect("build");
    let mut probe = squeeze::PlateForceProbe {
        end_s: cfg.end_time,
        average_from_s: cfg.measure_from,
        ..Default::default()
    };
    quiet(&mut sim, &mut probe);
    squeeze::evaluate::<2>(&probe, &cfg).force_error_percent
}

#[test]
#[ignore = "slow validation: two 2-D lubricated squeezes, 400 steps each (about 20 s on 2 shared cores)"]
fn lubricated_squeeze_force_with_both_viscous_operators() {
    // Half-width 50 mm, gap 25 mm (the upper half modelled, 20 particles across it at
    // l0 = 0.625 mm), μ = 1000 Pa·s, closing at 25 mm/s (ε̇ = 1 1/s, Re = 6.25e-4),
    // Δt = 5e-5 s, divergence-only PPE; the plate force over 0.005–0.02 s against the
    // exact 4 μ ε̇ · 2W at the instantaneous gap (docs/validation.md §7e, recorded
    // values). The Laplacian's free sides carry μ ∂u/∂n = 0 (continuum: half the force).
    // The stress operator does NOT meet the 5 %: it converges towards the exact
    // force (−34 / −27 / −17 / −11 % at l0 = 2.5 / 1.25 / 0.625 / 0.3125 mm), so only
    // that it beats the Laplacian is asserted beyond the recorded values.
    use mps_core::params::ViscousOperator;
    let lap = squeeze_error(ViscousOperator::Laplacian);
    let stress = squeeze_error(ViscousOperator::Stress);
    assert_recorded("Laplacian force error %", lap, LAPLACIAN_SQUEEZE, 2e-3);
    assert_recorded("stress force error %", stress, STRESS_SQUEEZE, 2e-3);
    assert!(
        stress.abs() < lap.abs(),
        "stress {stress} %, Laplacian {lap} %"
    );
}

/// Recorded force errors (%) of the 0.625 mm squeeze.
const LAPLACIAN_SQUEEZE: f64 = -60.070;
/// See [`LAPLACIAN_SQUEEZE`].
const STRESS_SQUEEZE: f64 = -17.067;

fn surface_mode_rate(operator: mps_core::params::ViscousOperator) -> f64 {
    use mps_core::cases::surface_mode;
    let cfg = surface_mode::SurfaceModeConfig::default();
    let mut params = SolverParams {
        spacing: 0.005,
        ..Default::default()
    };
    params.viscous.operator = operator;
    let mut sim = cfg.build(&params).expect("build");
    let mut probe = surface_mode::AmplitudeProbe {
        wavelength: cfg.wavelength,
        end_s: cfg.end_time,
        ..Default::default()
    };
    quiet(&mut sim, &mut probe);
    let res = surface_mode::evaluate(&sim, &probe, &cfg);
    res.decay_rate_per_s
}

#[test]
#[ignore = "slow validation: two 2-D viscous layers for 3 s (about 55 s CPU)"]
fn surface_mode_decays_at_lambs_rate_with_the_stress_operator() {
    // λ = 200 mm, h = 200 mm, a0 = 8 mm, μ = 500 Pa·s, l0 = 5 mm (λ/l0 = 40): Lamb's
    // deep-layer rate 0.31241 1/s (creeping limit ρg/(2μk) = 0.31226). Recorded: the
    // stress operator +5.7 %, the Laplacian +69 % (its free surface carries
    // μ ∂u/∂n = 0, not zero shear traction; docs/validation.md §7e).
    use mps_core::params::ViscousOperator;
    assert_recorded(
        "Laplacian rate",
        surface_mode_rate(ViscousOperator::Laplacian),
        0.5289,
        2e-3,
    );
    assert_recorded(
        "stress rate",
        surface_mode_rate(ViscousOperator::Stress),
        0.3302,
        2e-3,
    );
}
