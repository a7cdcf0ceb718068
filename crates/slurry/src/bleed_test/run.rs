//! Running the bleeding test: MPS step, drift step, measurements, output.

use super::config::{BleedTestConfig, BleedTestError};
use super::drift::{DriftStepStats, DriftStepper};
use super::measure::{measure, profile, BleedMeasure, ProfileBin};
use super::row_flux::{row_params, row_scale, RowFlux};
use super::setup::{build, BleedSetup};
use crate::bleed1d::READING_TIMES_H;
use crate::bleeding_model::BleedingModelChoice;
use crate::consolidation::ConsolidationParams;
use crate::rheology::AgeingSource;
use crate::settling::StokesDrift;
use mps_core::io::{write_vtu, CsvTable, PvdIndex};
use mps_core::params::SolverParams;
use mps_core::runner::RunStats;
use mps_core::solver::Simulation;
use mps_core::step_info::StepInfo;
use std::path::PathBuf;
use std::time::Instant;

/// Output options of a bleeding run.
#[derive(Clone, Debug, Default)]
pub struct BleedRunOptions {
    /// Output directory for `monitor.csv` and frames (None: write nothing).
    pub out_dir: Option<PathBuf>,
    /// Write a VTU frame every this many *physical* seconds (None: no frames).
    pub frame_interval_phys_s: Option<f64>,
    /// Hard cap on MPS steps (None: run the whole duration).
    pub max_steps: Option<u64>,
}

/// The outcome of a bleeding run.
#[derive(Clone, Debug)]
pub struct BleedOutcome {
    /// What was built.
    pub setup: BleedSetup,
    /// Final measurement.
    pub result: BleedMeasure,
    /// Readings at 1, 3, 6, 12, 24 h (h, Br %), those within the duration.
    pub readings: Vec<(f64, f64)>,
    /// Kinetics: (physical time h, Br %, deficit estimate %), every
    /// `kinetics_interval_s` and at the readings.
    pub kinetics: Vec<(f64, f64, f64)>,
    /// Final profile.
    pub profile: Vec<ProfileBin>,
    /// Final particle counts per phase (water, cement, bentonite).
    pub final_phase_counts: [usize; 3],
    /// Physical time reached (s).
    pub physical_time_s: f64,
    /// Total solid–water exchanges.
    pub swaps: u64,
    /// Largest |v| Δt_phys / l0 of the run.
    pub max_step_fraction: f64,
    /// Material age at which the drift stopped everywhere for good (s), if it did.
    pub arrest_age_s: Option<f64>,
    /// Largest fluid speed of the MPS mixture over the run (m/s, simulated time).
    pub max_mixture_speed_m_s: f64,
    /// Largest vertical displacement of a fluid particle from its start (m), by the
    /// MPS mixture motion alone (swaps do not move particles).
    pub max_mixture_displacement_m: f64,
    /// Run statistics (steps, wall time, iterations, monitors).
    pub stats: RunStats,
}

/// Particles per phase.
pub fn phase_counts_of<const D: usize>(sim: &Simulation<D>) -> [usize; 3] {
    let mut c = [0usize; 3];
    for i in 0..sim.particles().len() {
        if sim.particles().kind[i] == mps_core::Kind::Fluid {
            let ph = sim.particles().phase[i] as usize;
            if ph < 3 {
                c[ph] += 1;
            }
        }
    }
    c
}

fn io_error(path: &std::path::Path, e: std::io::Error) -> BleedTestError {
    BleedTestError::Io {
        path: path.display().to_string(),
        source: e,
    }
}

/// VTU frames every `frame_interval_phys_s` physical seconds, indexed in physical hours.
struct Frames<'a> {
    opts: &'a BleedRunOptions,
    pvd: Option<PvdIndex>,
    frame_no: u64,
    next_frame: f64,
}

impl<'a> Frames<'a> {
    fn new(opts: &'a BleedRunOptions) -> Self {
        Self {
            opts,
            pvd: opts
                .out_dir
                .as_ref()
                .map(|d| PvdIndex::new(&d.join("frames"), "particles")),
            frame_no: 0,
            next_frame: 0.0,
        }
    }

    fn write<const D: usize>(
        &mut self,
        sim: &Simulation<D>,
        t_phys: f64,
    ) -> Result<(), BleedTestError> {
        if let (Some(d), Some(idx)) = (&self.opts.out_dir, self.pvd.as_mut()) {
            let name = format!("frame_{:05}.vtu", self.frame_no);
            let path = d.join("frames").join(&name);
            write_vtu(&path, sim.particles(), sim.time_s()).map_err(|e| io_error(&path, e))?;
            // The index is in physical hours, the frame's TIME field in simulated s.
            idx.add(t_phys / 3600.0, &name)
                .map_err(|e| io_error(&path, e))?;
            self.frame_no += 1;
        }
        Ok(())
    }

    /// The frame at the start, if frames are asked for.
    fn start<const D: usize>(&mut self, sim: &Simulation<D>) -> Result<(), BleedTestError> {
        if self.opts.frame_interval_phys_s.is_some() {
            self.write(sim, 0.0)?;
            self.next_frame += self.opts.frame_interval_phys_s.unwrap_or(0.0);
        }
        Ok(())
    }

    /// A frame if one is due at physical time `t_phys` (s).
    fn after_step<const D: usize>(
        &mut self,
        sim: &Simulation<D>,
        t_phys: f64,
    ) -> Result<(), BleedTestError> {
        if let Some(iv) = self.opts.frame_interval_phys_s {
            if t_phys >= self.next_frame - 1e-6 {
                self.write(sim, t_phys)?;
                while self.next_frame <= t_phys + 1e-6 {
                    self.next_frame += iv;
                }
            }
        }
        Ok(())
    }
}

/// The JSCE readings and the kinetics series, sampled as the run goes.
struct Sampler {
    /// Reading times not yet taken (physical s), in order.
    read_times: std::collections::VecDeque<f64>,
    readings: Vec<(f64, f64)>,
    kinetics: Vec<(f64, f64, f64)>,
    next_k: f64,
    interval: f64,
}

impl Sampler {
    /// A sampler of `cfg`'s readings and kinetics, starting from measurement `m0`.
    fn new(cfg: &BleedTestConfig, m0: &BleedMeasure) -> Self {
        Self {
            read_times: READING_TIMES_H
                .iter()
                .map(|h| h * 3600.0)
                .filter(|&t| t <= cfg.duration_s + 1e-9)
                .collect(),
            readings: Vec::new(),
            kinetics: vec![(0.0, m0.bleeding_percent, m0.deficit_percent)],
            next_k: cfg.kinetics_interval_s,
            interval: cfg.kinetics_interval_s,
        }
    }

    /// Take the readings and the kinetics point due at physical time `t_phys` (s).
    fn sample(&mut self, t_phys: f64, meas: &dyn Fn() -> BleedMeasure) {
        let mut take = false;
        while self.read_times.front().is_some_and(|&t| t_phys >= t - 1e-6) {
            self.read_times.pop_front();
            take = true;
            let m = meas();
            self.readings
                .push(((t_phys / 3600.0 * 1e6).round() / 1e6, m.bleeding_percent));
        }
        if t_phys >= self.next_k - 1e-6 || take {
            while self.next_k <= t_phys + 1e-6 {
                self.next_k += self.interval;
            }
            let m = meas();
            self.kinetics
                .push((t_phys / 3600.0, m.bleeding_percent, m.deficit_percent));
        }
    }
}

/// Height of every particle by id at the start.
fn heights_by_id<const D: usize>(sim: &Simulation<D>) -> Vec<f64> {
    let n = sim
        .particles()
        .id
        .iter()
        .map(|&i| i as usize + 1)
        .max()
        .unwrap_or(0);
    let mut z = vec![0.0; n];
    for i in 0..sim.particles().len() {
        z[sim.particles().id[i] as usize] = sim.particles().pos[i][D - 1];
    }
    z
}

/// Largest vertical displacement of a fluid particle from its start height `z0` (m).
fn max_vertical_displacement<const D: usize>(sim: &Simulation<D>, z0: &[f64]) -> f64 {
    let mut max_disp = 0.0f64;
    for i in 0..sim.particles().len() {
        if sim.particles().kind[i] == mps_core::Kind::Fluid {
            let d = (sim.particles().pos[i][D - 1] - z0[sim.particles().id[i] as usize]).abs();
            max_disp = max_disp.max(d);
        }
    }
    max_disp
}

/// Running totals of a bleeding run: solver statistics, swaps, extremes, arrest age.
#[derive(Default)]
struct Tally {
    stats: RunStats,
    ppe_iterations: u64,
    viscous_iterations: u64,
    swaps: u64,
    max_step_fraction: f64,
    max_speed: f64,
    /// Age (s) from which no solid has moved, if none has since.
    arrested_since: Option<f64>,
}

impl Tally {
    /// The run's statistics: the summed ones with the mean iterations, the wall time
    /// and the monitors.
    fn run_stats(&mut self, monitors: CsvTable, wall_time_s: f64) -> RunStats {
        let mut stats = std::mem::take(&mut self.stats);
        let n = stats.steps.max(1) as f64;
        stats.ppe_iterations_mean = self.ppe_iterations as f64 / n;
        stats.viscous_iterations_mean = self.viscous_iterations as f64 / n;
        stats.wall_time_s = wall_time_s;
        stats.monitors = monitors;
        stats
    }

    /// Record one step that ended at physical time `t_phys` after `dt_phys` (s).
    fn record(
        &mut self,
        info: &StepInfo,
        st: &DriftStepStats,
        age_at_start_s: f64,
        t_phys: f64,
        dt_phys: f64,
    ) {
        self.swaps += st.swaps as u64;
        self.max_step_fraction = self.max_step_fraction.max(st.max_step_fraction);
        self.max_speed = self.max_speed.max(info.max_speed_m_s);
        if st.max_speed_m_s > 0.0 {
            self.arrested_since = None;
        } else if self.arrested_since.is_none() {
            self.arrested_since = Some(age_at_start_s + t_phys - dt_phys);
        }
        self.stats.steps += 1;
        self.stats.timings.add(&info.timings);
        self.ppe_iterations += info.ppe_iterations as u64;
        self.viscous_iterations += info.viscous_iterations as u64;
    }
}

/// Build and run the bleeding test in `D` dimensions with spacing `params.spacing`;
/// `on_step` gets the progress in [0, 1] and the step info.
pub fn run_bleed<const D: usize>(
    cfg: &BleedTestConfig,
    params: &SolverParams,
    opts: &BleedRunOptions,
    on_step: &mut dyn FnMut(f64, &StepInfo),
) -> Result<(BleedOutcome, Simulation<D>), BleedTestError> {
    let t_wall = Instant::now();
    let (mut sim, setup) = build::<D>(cfg, params)?;
    let source = cfg.source()?;
    let l0 = setup.spacing_m;
    let phi0 = cfg.cement_volume_fraction + cfg.bentonite_volume_fraction;
    let mut stepper =
        DriftStepper::new(&sim, cfg.fraction_neighbourhood, cfg.fraction_radius_factor);
    let rows_by_id = stepper.rows_by_id();
    let nrows = stepper.rows();
    let consolidation = consolidation_params(cfg, nrows, l0)?;
    let scale = consolidation
        .as_ref()
        .map(|p| row_scale(p, source.as_ref()))
        .transpose()?;
    let mut solids = match consolidation.as_ref().zip(scale.as_deref()) {
        Some((p, sc)) => SolidsMotion::Consolidation {
            flux: Box::new(RowFlux::new(p, sc, nrows, l0)),
            l0,
        },
        None => SolidsMotion::Drift {
            drift: cfg.drift(),
            source: source.as_ref(),
        },
    };
    let z0 = heights_by_id(&sim);
    let meas = |sim: &Simulation<D>| {
        let b = profile(sim.particles(), &rows_by_id, nrows, l0);
        let m = measure(&b, l0, D, setup.cross_section, setup.volume, phi0);
        (b, m)
    };
    let mut monitors = CsvTable::new(&StepInfo::CSV_HEADER);
    let mut frames = Frames::new(opts);
    let mut sampler = Sampler::new(cfg, &meas(&sim).1);
    frames.start(&sim)?;
    let mut tally = Tally::default();
    let mut t_phys = 0.0f64;
    while t_phys < cfg.duration_s * (1.0 - 1e-12) {
        if opts.max_steps.is_some_and(|m| tally.stats.steps >= m) {
            break;
        }
        let t0 = sim.time_s();
        let info = sim.step()?;
        let dt_phys = (cfg.time_scale * (sim.time_s() - t0)).min(cfg.duration_s - t_phys);
        let st = solids.step(&mut sim, &mut stepper, cfg, t_phys, dt_phys)?;
        t_phys += dt_phys;
        tally.record(&info, &st, cfg.age_at_start_s, t_phys, dt_phys);
        monitors.push(info.csv_row());
        sampler.sample(t_phys, &|| meas(&sim).1);
        frames.after_step(&sim, t_phys)?;
        on_step(t_phys / cfg.duration_s, &info);
    }
    let (bins, result) = meas(&sim);
    let max_disp = max_vertical_displacement(&sim, &z0);
    if let Some(d) = &opts.out_dir {
        let path = d.join("monitor.csv");
        monitors.write(&path).map_err(|e| io_error(&path, e))?;
    }
    let stats = tally.run_stats(monitors, t_wall.elapsed().as_secs_f64());
    let outcome = BleedOutcome {
        final_phase_counts: phase_counts_of(&sim),
        setup,
        result,
        readings: nominal_readings(sampler.readings),
        kinetics: sampler.kinetics,
        profile: bins,
        physical_time_s: t_phys,
        swaps: tally.swaps,
        max_step_fraction: tally.max_step_fraction,
        arrest_age_s: tally.arrested_since,
        max_mixture_speed_m_s: tally.max_speed,
        max_mixture_displacement_m: max_disp,
        stats,
    };
    Ok((outcome, sim))
}

/// The consolidation parameters of the particle column if the bleeding model is
/// consolidation (`None`: Kynch).
fn consolidation_params(
    cfg: &BleedTestConfig,
    nrows: usize,
    l0: f64,
) -> Result<Option<ConsolidationParams>, BleedTestError> {
    Ok(match cfg.bleeding_model {
        BleedingModelChoice::Consolidation => Some(row_params(
            &cfg.case,
            (nrows, l0),
            (cfg.age_at_start_s, cfg.duration_s),
            cfg.temperature_c,
        )?),
        BleedingModelChoice::Kynch => None,
    })
}

/// How the solids move each step.
enum SolidsMotion<'a> {
    /// The consolidation column's face fluxes, in whole grains, on rows of height
    /// `l0` (m).
    Consolidation { flux: Box<RowFlux<'a>>, l0: f64 },
    /// The Kynch drift law with the rheology at the mid-step age.
    Drift {
        drift: StokesDrift,
        source: &'a dyn AgeingSource,
    },
}

impl SolidsMotion<'_> {
    /// Move the solids over the physical step `dt_phys` that starts at `t_phys` (s).
    fn step<const D: usize>(
        &mut self,
        sim: &mut Simulation<D>,
        stepper: &mut DriftStepper<D>,
        cfg: &BleedTestConfig,
        t_phys: f64,
        dt_phys: f64,
    ) -> Result<DriftStepStats, BleedTestError> {
        Ok(match self {
            Self::Consolidation { flux, l0 } => {
                let crossed = flux.advance(t_phys + dt_phys)?;
                stepper.apply_owed(sim, &crossed, flux.first_clear_row(*l0))
            }
            Self::Drift { drift, source } => {
                let age_mid = cfg.age_at_start_s + t_phys + 0.5 * dt_phys;
                let params_mid = source.params_at(age_mid);
                stepper.apply(sim, cfg, drift, &params_mid, age_mid, dt_phys)
            }
        })
    }
}

/// The readings labelled by their nominal hour.
fn nominal_readings(readings: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    READING_TIMES_H
        .iter()
        .zip(readings)
        .map(|(&h, (_, br))| (h, br))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bleed_test::config::{
        BleedTestConfig, FractionNeighbourhood, BENTONITE, CEMENT, WATER,
    };
    use crate::bleed_test::setup::{assign_phases, assign_phases_layered, phase_counts};
    use crate::rheology::RheologyParams;
    use crate::settling::{DriftLaw, SettlingParticle, StokesDrift, RICHARDSON_ZAKI_EXPONENT};

    fn solver(l0: f64) -> SolverParams {
        SolverParams {
            spacing: l0,
            ..SolverParams::default()
        }
    }

    /// Issue 4 item 8: one cement particle in a quiescent Newtonian column (τy = 0,
    /// η = 1 Pa·s, water elsewhere, 20 × 60 mm at l0 = 1 mm, S = 10 000, no arrest) sinks at the
    /// Stokes velocity D²Δρg/(18η) within 5 %: speed from its sites between 5 and
    /// 45 mm below the start (40 lattice sites). Both neighbourhoods: `sphere` (a lone
    /// grain sees φ = 0, Richardson–Zaki on) and `row` (the grain is the row's φ = 1/20,
    /// so the check is run without hindrance: the flux is then φ v_t, the grain's speed
    /// v_t).
    #[test]
    #[ignore = "slow validation: a 2-D MPS settling run, about 3 s in release"]
    fn single_particle_stokes_terminal_velocity() {
        for (hood, n) in [
            (FractionNeighbourhood::Sphere, RICHARDSON_ZAKI_EXPONENT),
            (FractionNeighbourhood::Row, 0.0),
        ] {
            stokes_check(hood, n);
        }
    }

    fn stokes_check(hood: FractionNeighbourhood, exponent: f64) {
        let l0 = 1e-3;
        let mut cfg = BleedTestConfig {
            bleeding_model: BleedingModelChoice::Kynch,
            fraction_neighbourhood: hood,
            hindrance_exponent: exponent,
            column_width_m: 0.02,
            fill_height_m: 0.06,
            bag_height_m: 0.08,
            water_volume_fraction: 1.0,
            cement_volume_fraction: 0.0,
            bentonite_volume_fraction: 0.0,
            rheology_override: Some(RheologyParams::bingham(0.0, 1.0, 0.05)),
            time_scale: 10_000.0,
            // No yield stress, no solids in the mix: no arrest criterion applies.
            arrest: crate::bleed1d::ArrestChoice::None,
            ..BleedTestConfig::default()
        };
        cfg.cement_settling_diameter_m = 2e-4;
        let (mut sim, _) = build::<2>(&cfg, &solver(l0)).unwrap();
        // Put the one cement particle in the middle of the top row but 5 rows down.
        let target = [0.0105, 0.0545];
        let slot = (0..sim.particles().len())
            .filter(|&i| sim.particles().kind[i] == mps_core::Kind::Fluid)
            .min_by(|&a, &b| {
                let d = |i: usize| {
                    let x = sim.particles().pos[i];
                    (x[0] - target[0]).powi(2) + (x[1] - target[1]).powi(2)
                };
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        sim.particles_mut().phase[slot] = CEMENT;
        let drift = cfg.drift();
        let v_stokes = {
            let p = cfg.settling_particle(CEMENT).unwrap();
            let d = p.diameter_m;
            d * d * (p.density_kg_m3 - cfg.water_density_kg_m3) * 9.81 / 18.0
        };
        let params = RheologyParams::bingham(0.0, 1.0, 0.05);
        assert!(
            (drift.terminal_velocity_m_s(
                &SettlingParticle {
                    diameter_m: 2e-4,
                    density_kg_m3: cfg.cement_density_kg_m3
                },
                cfg.water_density_kg_m3,
                &params
            ) / v_stokes
                - 1.0)
                .abs()
                < 1e-9
        );
        let mut stepper =
            DriftStepper::new(&sim, cfg.fraction_neighbourhood, cfg.fraction_radius_factor);
        // Height of the grain's material site (the exchange moves it site by site).
        let z_of_cement = |sim: &Simulation<2>, st: &DriftStepper<2>| {
            (0..sim.particles().len())
                .find(|&i| sim.particles().phase[i] == CEMENT)
                .and_then(|i| st.site_of(sim.particles().id[i]))
                .map(|s| (s[1] as f64 + 0.5) * l0)
                .unwrap()
        };
        let z_start = z_of_cement(&sim, &stepper);
        let (mut t, mut t_a, mut z_a) = (0.0, None, 0.0);
        let mut result = None;
        for _ in 0..20_000 {
            let t0 = sim.time_s();
            sim.step().unwrap();
            let dt = cfg.time_scale * (sim.time_s() - t0);
            stepper.apply(&mut sim, &cfg, &drift as &StokesDrift, &params, t, dt);
            t += dt;
            let z = z_of_cement(&sim, &stepper);
            if t_a.is_none() && z_start - z >= 5.0 * l0 - 1e-4 {
                t_a = Some(t);
                z_a = z;
            }
            if let Some(ta) = t_a {
                if z_start - z >= 45.0 * l0 - 1e-4 {
                    result = Some((z_a - z) / (t - ta));
                    break;
                }
            }
        }
        let v = result.expect("the particle did not fall 45 mm");
        let err = v / v_stokes - 1.0;
        eprintln!(
            "Stokes check ({hood:?}): v = {v:.4e} m/s, Stokes {v_stokes:.4e} m/s, error {:.2} %",
            100.0 * err
        );
        assert!(err.abs() < 0.05, "error {err}");
    }

    #[test]
    fn phase_assignment_is_reproducible_and_exact() {
        let f = [0.9104, 0.0799, 0.0097];
        for n in [1, 7, 1000, 10_000] {
            let c = phase_counts(n, f);
            assert_eq!(c.iter().sum::<usize>(), n);
            for k in 0..3 {
                assert!((c[k] as f64 - f[k] / f.iter().sum::<f64>() * n as f64).abs() <= 1.0);
            }
        }
        let a = assign_phases(10_000, f, 7);
        assert_eq!(a, assign_phases(10_000, f, 7));
        assert_ne!(a, assign_phases(10_000, f, 8));
        let cement = a.iter().filter(|&&p| p == CEMENT).count();
        assert_eq!(cement, 799);
        // Shuffled: the cement is not all in one place.
        let first_half = a[..5000].iter().filter(|&&p| p == CEMENT).count();
        assert!((300..500).contains(&first_half), "{first_half}");
        assert_eq!(a.iter().filter(|&&p| p == WATER).count(), 9104);
        // Layered: same totals, every row of 50 within one grain of its share.
        let l = assign_phases_layered(10_000, 50, f, 7);
        assert_eq!(l, assign_phases_layered(10_000, 50, f, 7));
        assert_ne!(l, assign_phases_layered(10_000, 50, f, 8));
        for (ph, total) in [(WATER, 9104), (CEMENT, 799), (BENTONITE, 97)] {
            assert_eq!(l.iter().filter(|&&p| p == ph).count(), total);
        }
        for row in l.chunks(50) {
            let c = row.iter().filter(|&&p| p == CEMENT).count() as f64;
            let b = row.iter().filter(|&&p| p == BENTONITE).count() as f64;
            assert!((c - 50.0 * 0.0799).abs() <= 1.0, "{c}");
            assert!((b - 50.0 * 0.0097).abs() <= 1.0, "{b}");
        }
        // Shuffled within the rows: not the same pattern in every row.
        assert_ne!(l[..50], l[50..100]);
    }

    /// The MPS model against its 1-D twin (same densities, diameter, drift law,
    /// arrest, rheology; `BleedTestConfig::one_d_twin`), Case-1 at l0 = 2.5 mm (80
    /// rows, one row = 1.25 % of the specimen): constant viscosity over 6 h (readings
    /// at 1, 3, 6 h) and the time-dependent rheology over 24 h. Every phase's particle
    /// count is conserved exactly. Tolerance: the clear-water rule and the
    /// solids-deficit estimate within 3 rows of the 1-D model. At 2.5 mm a row holds only
    /// ~1.8 grains; rows of 1 and 2 grains send very different fluxes (g(φ) is concave),
    /// so the lattice front lags the continuum, by 2.8 rows after 6 h here (at 1 mm: 1.3
    /// percentage points = 2.6 rows of 0.5 %, docs/bleeding-mps.md). The first version of
    /// the model (own-neighbourhood drift on current positions) was 13 rows behind at
    /// 6 h and fails this test.
    #[test]
    #[ignore = "slow validation: a coarse 2-D MPS bleeding run against the 1-D twin, about 4 s in release"]
    fn mps_bleeding_agrees_with_the_one_d_twin() {
        for (history, hours, scale) in [
            (crate::bleed1d::ViscosityHistory::Constant, 6.0, 200_000.0),
            (
                crate::bleed1d::ViscosityHistory::TimeDependent,
                24.0,
                400_000.0,
            ),
        ] {
            let cfg = BleedTestConfig {
                bleeding_model: BleedingModelChoice::Kynch,
                history,
                duration_s: hours * 3600.0,
                time_scale: scale,
                ..BleedTestConfig::default()
            };
            let (o, _) = run_bleed::<2>(
                &cfg,
                &solver(0.0025),
                &BleedRunOptions::default(),
                &mut |_, _| {},
            )
            .unwrap();
            assert_eq!(o.final_phase_counts, o.setup.phase_counts);
            assert!(o.max_step_fraction < 1.0, "{}", o.max_step_fraction);
            let twin =
                crate::bleed1d::run(&cfg.one_d_twin(), cfg.source().unwrap().as_ref()).unwrap();
            let row = 100.0 / 80.0;
            eprintln!(
                "{:?}: MPS readings {:?}, Br {:.2} %, deficit {:.2} %; 1-D readings {:?}, Br {:.2} %",
                history,
                o.readings,
                o.result.bleeding_percent,
                o.result.deficit_percent,
                twin.readings,
                twin.bleeding_rate_percent
            );
            for (&(h, mps), &(h1, one)) in o.readings.iter().zip(&twin.readings) {
                assert!((h - h1).abs() < 1e-9);
                assert!(
                    (mps - one).abs() <= 3.0 * row,
                    "{h} h: MPS {mps} vs 1-D {one}"
                );
            }
            assert!(
                (o.result.deficit_percent - twin.bleeding_rate_percent).abs() <= 3.0 * row,
                "deficit {} vs 1-D {}",
                o.result.deficit_percent,
                twin.bleeding_rate_percent
            );
        }
    }

    /// The consolidation model on the rows (issue 17 item 5): a 2-D 2.5 mm bag (80 rows,
    /// 1.25 % a row) follows the 1-D consolidation column of `bleed-1d` (80 cells, the
    /// same parameters): every hourly reading and the deficit within one row, Case-1's
    /// 24 h reading the 2 rows (2.50 %) of the column's 2.499 %, phases conserved.
    #[test]
    #[ignore = "slow validation: two coarse 2-D MPS consolidation runs, about 10 s in release"]
    fn mps_consolidation_follows_the_one_d_column() {
        for (case, want) in [("Case-1", 2.5), ("Case-2", 0.0)] {
            let cfg = BleedTestConfig {
                case: case.into(),
                ..BleedTestConfig::default()
            };
            assert_eq!(cfg.bleeding_model, BleedingModelChoice::Consolidation);
            let (o, _) = run_bleed::<2>(
                &cfg,
                &solver(0.0025),
                &BleedRunOptions::default(),
                &mut |_, _| {},
            )
            .unwrap();
            assert_eq!(o.final_phase_counts, o.setup.phase_counts);
            let p = row_params(case, (80, 0.0025), (0.0, 86_400.0), None).unwrap();
            let twin = crate::consolidation::run(&p, cfg.source().unwrap().as_ref()).unwrap();
            let row = 100.0 / 80.0;
            for (&(h, mps), &(_, one)) in o.readings.iter().zip(&twin.readings) {
                assert!(
                    (mps - one).abs() <= row,
                    "{case} {h} h: MPS {mps} vs 1-D {one}"
                );
            }
            assert!(
                (o.result.deficit_percent - twin.bleeding_rate_percent).abs() <= row,
                "{case}: deficit {} vs 1-D {}",
                o.result.deficit_percent,
                twin.bleeding_rate_percent
            );
            assert_eq!(o.result.bleeding_percent, want, "{case}");
        }
    }

    #[test]
    fn bad_input_is_rejected_with_the_field() {
        let l0 = 1e-3;
        let base = BleedTestConfig::default();
        let msg = |c: &BleedTestConfig, l: f64| c.validate(l).unwrap_err().to_string();
        assert!(base.validate(l0).is_ok());
        let c = BleedTestConfig {
            water_volume_fraction: 0.95,
            ..base.clone()
        };
        assert!(msg(&c, l0).contains("sum of the volume fractions"));
        let c = BleedTestConfig {
            cement_density_kg_m3: -1.0,
            ..base.clone()
        };
        assert!(msg(&c, l0).contains("cement_density_kg_m3"));
        let c = BleedTestConfig {
            fill_height_m: 0.31,
            ..base.clone()
        };
        assert!(msg(&c, l0).contains("bag height"));
        assert!(msg(&base, 0.025).contains("column radius"));
        assert!(BleedTestConfig::for_case(
            "Case-9",
            crate::bleed1d::ViscosityHistory::TimeDependent,
            crate::bleed_test::DensityChoice::Table4
        )
        .is_err());
    }
}
