//! 2-D (and 3-D) dam break against Martin & Moyce (1952).
//!
//! A water column of width a and height 2a (n² = 2) collapses in a tank; the surge
//! front z (distance from the back wall) is compared with the experimental series
//! Z = z/a against T = t·sqrt(2g/a) (validation.md §2, data as shipped with PySPH).

use crate::boundary::WallMotion;
use crate::domain::Domain;
use crate::error::SimError;
use crate::lattice::{fill_box, Tank};
use crate::params::{check_range, ParamError, SolverParams};
use crate::particles::{Kind, Particles};
use crate::rheology::Newtonian;
use crate::runner::Probe;
use crate::solver::Simulation;
use crate::step_info::StepInfo;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};

/// Martin & Moyce (1952), a = 2.25 in, n² = 2: (T, Z) pairs.
pub const MARTIN_MOYCE: [(f64, f64); 15] = [
    (0.832, 1.217),
    (1.219, 1.474),
    (1.997, 2.292),
    (2.547, 2.995),
    (3.345, 4.134),
    (4.034, 4.944),
    (4.418, 5.881),
    (5.091, 6.980),
    (5.685, 7.945),
    (6.306, 8.966),
    (6.822, 9.986),
    (7.439, 10.963),
    (8.031, 11.977),
    (8.633, 13.005),
    (9.237, 13.970),
];

/// Dam-break geometry and fluid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DamBreakConfig {
    /// Column width a (m, default 0.1).
    pub column_width: f64,
    /// Column height (m, default 0.2 = 2a).
    pub column_height: f64,
    /// Column depth in 3-D (m, default 0.1; ignored in 2-D).
    pub column_depth: f64,
    /// Inner tank length (m, default 0.6 = 6a).
    pub tank_length: f64,
    /// Tank wall height (m, default 0.3).
    pub tank_height: f64,
    /// Water density (kg/m³, default 1000).
    pub density: f64,
    /// Water viscosity (Pa·s, default 1e-3).
    pub viscosity: f64,
    /// End of the run in Martin–Moyce time T = t sqrt(2g/a) (default 3.5).
    pub end_t_dimensionless: f64,
    /// Compare with the data up to this T (default 3.0).
    pub compare_up_to_t: f64,
    /// Wall-particle layers (default 2).
    pub wall_layers: usize,
    /// Dummy layers (default 2).
    pub dummy_layers: usize,
}

impl Default for DamBreakConfig {
    fn default() -> Self {
        Self {
            column_width: 0.1,
            column_height: 0.2,
            column_depth: 0.1,
            tank_length: 0.6,
            tank_height: 0.3,
            density: 1000.0,
            viscosity: 1e-3,
            end_t_dimensionless: 3.5,
            compare_up_to_t: 3.0,
            wall_layers: 2,
            dummy_layers: 2,
        }
    }
}

impl DamBreakConfig {
    /// The MPS-Basic peer benchmark geometry at l0 = 2.5 mm: 101 × 201 fluid particles in
    /// a tank 401 l0 wide with 241 l0 walls (23,865 particles with 2 wall + 2 dummy layers).
    pub fn mps_basic_peer(l0: f64) -> Self {
        Self {
            column_width: 101.0 * l0,
            column_height: 201.0 * l0,
            tank_length: 401.0 * l0,
            tank_height: 241.0 * l0,
            viscosity: 1e-3,
            ..Self::default()
        }
    }

    /// Range checks (names the field).
    pub fn validate(&self, spacing: f64) -> Result<(), ParamError> {
        check_range("column_width", self.column_width, 0.0, f64::INFINITY, false)?;
        check_range(
            "column_height",
            self.column_height,
            0.0,
            f64::INFINITY,
            false,
        )?;
        check_range("column_depth", self.column_depth, 0.0, f64::INFINITY, false)?;
        check_range(
            "tank_length",
            self.tank_length,
            self.column_width,
            f64::INFINITY,
            true,
        )?;
        check_range("tank_height", self.tank_height, 0.0, f64::INFINITY, false)?;
        check_range("density", self.density, 0.0, f64::INFINITY, false)?;
        check_range("viscosity", self.viscosity, 0.0, f64::INFINITY, true)?;
        check_range(
            "end_t_dimensionless",
            self.end_t_dimensionless,
            0.0,
            100.0,
            false,
        )?;
        if spacing > self.column_width.min(self.column_height) {
            return Err(ParamError::new(
                "spacing",
                spacing,
                &format!(
                    "smaller than the column ({} m x {} m)",
                    self.column_width, self.column_height
                ),
            ));
        }
        Ok(())
    }

    /// Time scale sqrt(a/(2g)) (s).
    pub fn time_scale(&self, g: f64) -> f64 {
        (self.column_width / (2.0 * g)).sqrt()
    }

    /// Build the simulation.
    pub fn build<const D: usize>(&self, params: &SolverParams) -> Result<Simulation<D>, SimError> {
        self.validate(params.spacing)?;
        let l0 = params.spacing;
        let mut p = Particles::<D>::new();
        let mut hi = [0.0; D];
        hi[0] = self.column_width;
        hi[D - 1] = self.column_height;
        let mut size = [0.0; D];
        size[0] = self.tank_length;
        size[D - 1] = self.tank_height;
        if D == 3 {
            hi[1] = self.column_depth;
            size[1] = self.column_depth;
        }
        fill_box(&mut p, [0.0; D], hi, l0, self.density);
        Tank {
            lo: [0.0; D],
            size,
            wall_layers: self.wall_layers,
            dummy_layers: self.dummy_layers,
        }
        .build(&mut p, l0, self.density);
        let layers = (self.wall_layers + self.dummy_layers + 1) as f64 * l0;
        let mut lo = [-layers; D];
        let mut top = [0.0; D];
        for k in 0..D {
            top[k] = size[k] + layers;
        }
        lo[D - 1] = -layers;
        top[D - 1] = self.tank_height.max(self.column_height) * 3.0;
        Simulation::new(
            p,
            Domain::new(lo, top),
            params.clone(),
            Box::new(Newtonian {
                viscosity: self.viscosity,
            }),
            Vec::<Box<dyn WallMotion<D>>>::new(),
        )
    }
}

/// Surge-front position (m from the back wall): the largest x of a fluid particle that
/// is not an isolated droplet (number density ≥ 0.3 n0), plus half a spacing.
pub fn front<const D: usize>(sim: &Simulation<D>) -> f64 {
    let p = &sim.particles;
    let n0 = sim.consts.n0;
    let mut f = f64::NEG_INFINITY;
    for i in 0..p.len() {
        if p.kind[i] == Kind::Fluid && p.number_density[i] >= 0.3 * n0 {
            f = f.max(p.pos[i][0]);
        }
    }
    f + 0.5 * sim.consts.l0
}

/// Records the front after every step; stops at the configured end time.
#[derive(Clone, Debug, Default)]
pub struct FrontProbe {
    /// (t, front) samples (s, m).
    pub series: Vec<(f64, f64)>,
    /// End time (s).
    pub end_s: f64,
}

impl<const D: usize> Probe<D> for FrontProbe {
    fn start(&mut self, sim: &Simulation<D>) {
        self.series.push((sim.time_s, front(sim)));
    }
    fn record(&mut self, sim: &Simulation<D>, _: &StepInfo) {
        self.series.push((sim.time_s, front(sim)));
    }
    fn finished(&self, sim: &Simulation<D>) -> bool {
        sim.time_s >= self.end_s
    }
    fn progress(&self, sim: &Simulation<D>) -> f64 {
        (sim.time_s / self.end_s).min(1.0)
    }
    fn save(&self) -> Value {
        json!({ "series": self.series, "end_s": self.end_s })
    }
    fn load(&mut self, v: &Value) -> Result<(), String> {
        self.series = serde_json::from_value(v["series"].clone()).map_err(|e| e.to_string())?;
        self.end_s = v["end_s"].as_f64().ok_or("missing end_s")?;
        Ok(())
    }
}

/// Comparison of a front series with Martin & Moyce.
#[derive(Clone, Debug, Serialize)]
pub struct FrontComparison {
    /// Per data point: (T, Z measured, Z simulated, error %).
    pub points: Vec<(f64, f64, f64, f64)>,
    /// Largest |Z_sim − Z_exp| / Z_exp over the compared points (%).
    pub max_front_error_percent: f64,
}

/// Interpolate the simulated front at each data time T ≤ `up_to_t` and compare.
pub fn compare(series: &[(f64, f64)], a: f64, g: f64, up_to_t: f64) -> FrontComparison {
    compare_shifted(series, a, g, up_to_t, 0.0)
}

/// Time shift ΔT between an instantly released column and Martin & Moyce's clock, which
/// starts before their gate has cleared the column (first motion at T ≲ 0.23): fixed from
/// the literature, never fitted per run (Landet et al. 2018: 0.20–0.30; Hirt & Nichols
/// 1981: about 0.29). The simulation at T is compared with the experiment at T + ΔT.
pub const LITERATURE_TIME_SHIFT: f64 = 0.25;

/// Window of Martin–Moyce time T over which the shift-free front speed dZ/dT is fitted.
pub const FRONT_SPEED_WINDOW: (f64, f64) = (1.19, 2.51);

/// Samples of the piecewise-linear Z(T) used by [`front_speed_fit`] (uniform in T).
const FRONT_SPEED_SAMPLES: usize = 1001;

/// Like [`compare`], with the simulated clock shifted by `shift` (in T): each data point
/// (T, Z) is compared with the simulated front at T − `shift`, i.e. Z_sim(T') against
/// Z_MM(T' + shift). `shift = 0` gives the numbers of [`compare`]; the points carry the
/// data time T.
pub fn compare_shifted(
    series: &[(f64, f64)],
    a: f64,
    g: f64,
    up_to_t: f64,
    shift: f64,
) -> FrontComparison {
    let ts = (a / (2.0 * g)).sqrt();
    let mut points = Vec::new();
    let mut worst: f64 = 0.0;
    for &(tt, z) in MARTIN_MOYCE.iter().filter(|d| d.0 <= up_to_t) {
        let Some(f) = interpolate(series, (tt - shift) * ts) else {
            continue;
        };
        let zs = f / a;
        let err = 100.0 * (zs - z).abs() / z;
        worst = worst.max(err);
        points.push((tt, z, zs, err));
    }
    FrontComparison {
        points,
        max_front_error_percent: worst,
    }
}

/// Linear interpolation of a (t, value) series at `t`; `None` outside the series.
fn interpolate(series: &[(f64, f64)], t: f64) -> Option<f64> {
    let k = series.windows(2).position(|w| w[0].0 <= t && t <= w[1].0)?;
    let (t0, f0) = series[k];
    let (t1, f1) = series[k + 1];
    Some(if t1 > t0 {
        f0 + (f1 - f0) * (t - t0) / (t1 - t0)
    } else {
        f0
    })
}

/// Least-squares slope of the piecewise-linear curve through `points` (x, y), sampled at
/// 1001 equally spaced abscissae over `[x0, x1]` (so an unevenly sampled series, such as
/// one sample per adaptive time step, weighs every part of the window alike). `None` if
/// the curve does not cover the window.
pub fn front_speed_fit(points: &[(f64, f64)], x0: f64, x1: f64) -> Option<f64> {
    let n = FRONT_SPEED_SAMPLES;
    let xs: Vec<f64> = (0..n)
        .map(|i| x0 + (x1 - x0) * i as f64 / (n - 1) as f64)
        .collect();
    let ys = xs
        .iter()
        .map(|&x| interpolate(points, x))
        .collect::<Option<Vec<f64>>>()?;
    let mx = xs.iter().sum::<f64>() / n as f64;
    let my = ys.iter().sum::<f64>() / n as f64;
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx) * (x - mx)).sum();
    Some(sxy / sxx)
}

/// Shift-free front speed dZ/dT of a simulated (t, front) series (s, m) over
/// [`FRONT_SPEED_WINDOW`], column width `a` (m), gravity `g` (m/s²).
pub fn front_speed(series: &[(f64, f64)], a: f64, g: f64) -> Option<f64> {
    let ts = (a / (2.0 * g)).sqrt();
    let tz: Vec<(f64, f64)> = series.iter().map(|&(t, f)| (t / ts, f / a)).collect();
    front_speed_fit(&tz, FRONT_SPEED_WINDOW.0, FRONT_SPEED_WINDOW.1)
}

/// Martin & Moyce's front speed dZ/dT over [`FRONT_SPEED_WINDOW`], by the same fit as
/// [`front_speed`] on the piecewise-linear curve through [`MARTIN_MOYCE`] (1.127).
pub fn front_speed_reference() -> f64 {
    front_speed_fit(&MARTIN_MOYCE, FRONT_SPEED_WINDOW.0, FRONT_SPEED_WINDOW.1)
        .expect("the data cover the window")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unshifted_comparison_is_compare() {
        // A front moving at 1.2 a per unit T from Z = 1: both paths give the same bits.
        let (a, g) = (0.1_f64, 9.81);
        let ts = (a / (2.0 * g)).sqrt();
        let series: Vec<(f64, f64)> = (0..400)
            .map(|i| {
                let t = i as f64 * 0.01;
                (t * ts, a * (1.0 + 1.2 * t))
            })
            .collect();
        let c = compare(&series, a, g, 3.0);
        let s = compare_shifted(&series, a, g, 3.0, 0.0);
        assert_eq!(c.points, s.points);
        assert_eq!(c.max_front_error_percent, s.max_front_error_percent);
        // Shifted by ΔT the simulated front is read ΔT earlier: 1.2 ΔT a less.
        let s = compare_shifted(&series, a, g, 3.0, LITERATURE_TIME_SHIFT);
        for (p, q) in s.points.iter().zip(&c.points) {
            assert!((q.2 - p.2 - 1.2 * LITERATURE_TIME_SHIFT).abs() < 1e-9);
        }
        // The fitted speed of a straight line is its slope.
        let v = front_speed(&series, a, g).unwrap();
        assert!((v - 1.2).abs() < 1e-9, "{v}");
    }

    #[test]
    fn reference_front_speed_from_the_data() {
        // Least squares over the piecewise-linear data on T = 1.19-2.51 (the slope between
        // the data points at 1.219 and 2.547 is 1.145).
        let v = front_speed_reference();
        assert!((v - 1.127).abs() < 5e-4, "{v}");
        assert_eq!(front_speed_fit(&MARTIN_MOYCE, 0.5, 2.0), None);
    }
}
