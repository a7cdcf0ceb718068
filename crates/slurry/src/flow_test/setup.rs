//! Particle model of the cylinder flow test.
//!
//! Coordinates: the cylinder axis is the last axis (vertical), through the origin; the
//! plate surface is z = 0. Particles sit on the lattice (i + ½) l0 (the quarter model is
//! exactly the first quadrant of the full one). Bodies: 0 = plate (static, no-slip by
//! default), 1 = cylinder shell (lifted by an [`mps_core::boundary::Stroke`]; free-slip by default),
//! 2 = symmetry planes (static, free-slip) in the quarter (2-D: half) model whose pressure
//! takes them as walls ([`SymmetryPressure::Walls`]; with the images they carry no
//! particles above the plate).
//!
//! In 2-D the "cylinder" is a plane column of width D between two walls that lift: the
//! plane analogue used for the heap validation (Liu & Mei 1989).

use super::config::{FlowTestConfig, Symmetry, SymmetryPressure};
use crate::rheology::{ConstantSource, SlurryRheology};
use mps_core::boundary::{RampedVelocity, Stroke, WallMotion};
use mps_core::domain::Domain;
use mps_core::error::SimError;
use mps_core::mirror::MirrorPlane;
use mps_core::params::{SolverParams, ViscousOperator, WallSlip};
use mps_core::particles::{Kind, Particles};
use mps_core::solver::Simulation;
use std::sync::Arc;

/// Body id of the plate.
pub const PLATE: u16 = 0;
/// Body id of the cylinder shell.
pub const CYLINDER: u16 = 1;
/// Body id of the symmetry planes.
pub const SYMMETRY: u16 = 2;

/// What was built.
#[derive(Clone, Debug, PartialEq)]
pub struct FlowSetup {
    /// Particle spacing l0 (m).
    pub spacing_m: f64,
    /// Fluid particles in the model.
    pub fluid_particles: usize,
    /// Wall and dummy particles.
    pub wall_particles: usize,
    /// Fraction of the full model simulated (1, ½ or ¼).
    pub model_fraction: f64,
    /// Sample volume represented by the particles, scaled to the full model: N l0³ / f
    /// (m³; in 2-D an area per unit depth, m²).
    pub sample_volume: f64,
    /// Plate radius (half-length in 2-D) (m).
    pub plate_radius_m: f64,
    /// Time at which the cylinder stops rising (s).
    pub lift_end_s: f64,
}

/// Distance from the cylinder axis (the last axis) of a point (m).
pub(crate) fn horizontal_radius<const D: usize>(x: &[f64; D]) -> f64 {
    x[..D - 1].iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// Visit every index of the (D−1)-dimensional box lo..hi (exclusive).
fn for_each_index<const D: usize>(lo: i64, hi: i64, mut f: impl FnMut(&[i64])) {
    let h = D - 1;
    if hi <= lo {
        return;
    }
    let mut idx = vec![lo; h];
    loop {
        f(&idx);
        let mut k = 0;
        loop {
            if k == h {
                return;
            }
            idx[k] += 1;
            if idx[k] >= hi {
                idx[k] = lo;
                k += 1;
            } else {
                break;
            }
        }
    }
}

/// The lattice and dimensions shared by the set-up stages.
struct Lattice {
    /// Particle spacing l0 (m).
    l0: f64,
    /// Slurry density (kg/m³).
    rho: f64,
    /// Cylinder inner radius (half-width in 2-D) (m).
    radius: f64,
    /// Sample height (m).
    height: f64,
    /// Whether only the quarter (2-D: half) model is built.
    quarter: bool,
    /// Whether the pressure mirrors the quarter model's symmetry planes
    /// ([`SymmetryPressure`]): then they need no wall particles above the plate.
    images: bool,
    /// Plate radius (half-length in 2-D) (m).
    rp: f64,
    /// Wall plus dummy layers below the plate and behind the symmetry planes.
    lw: i64,
}

impl Lattice {
    fn new<const D: usize>(cfg: &FlowTestConfig, params: &SolverParams) -> Self {
        let quarter = cfg.symmetry == Symmetry::Quarter;
        Self {
            images: quarter && pressure_images(cfg, params),
            l0: params.spacing,
            rho: cfg.density_kg_m3,
            radius: 0.5 * cfg.cylinder_diameter_m,
            height: cfg.cylinder_height_m,
            quarter,
            rp: cfg.plate_radius_for(D),
            lw: (cfg.wall_layers + cfg.dummy_layers) as i64,
        }
    }

    /// Coordinate of lattice site `i`: (i + ½) l0 (m).
    fn site(&self, i: i64) -> f64 {
        (i as f64 + 0.5) * self.l0
    }

    /// Fluid layers in the sample height.
    fn fluid_layers(&self) -> i64 {
        (self.height / self.l0 + 1e-9).floor() as i64
    }
}

/// Build the flow-test simulation with spacing `params.spacing`. `params.gravity` is
/// overwritten with the configured gravity.
pub fn build<const D: usize>(
    cfg: &FlowTestConfig,
    params: &SolverParams,
) -> Result<(Simulation<D>, FlowSetup), SimError> {
    if !(D == 2 || D == 3) {
        return Err(SimError::Setup(format!(
            "flow test needs 2 or 3 dimensions, not {D}"
        )));
    }
    let l0 = params.spacing;
    cfg.validate(l0)?;
    let lat = Lattice::new::<D>(cfg, params);
    let mut p = Particles::<D>::new();
    push_fluid_column(&lat, &mut p);
    let fluid_particles = p.len();
    push_cylinder_shell(cfg, &lat, &mut p);
    push_plate_and_symmetry(cfg, &lat, &mut p);
    let wall_particles = p.len() - fluid_particles;

    let (motions, lift_end_s) = wall_motions::<D>(cfg, lat.height);
    let domain = domain_box::<D>(cfg, &lat);
    let params = with_gravity(params, cfg.gravity_m_s2, D);
    let symmetry = symmetry_planes::<D>(lat.images);
    let sim = Simulation::new(p, domain, params, Box::new(rheology(cfg)), motions)?
        .with_body_slip(vec![cfg.plate, cfg.cylinder_wall, WallSlip::FreeSlip])?
        .with_mirror_planes(mirror_planes::<D>(lat.quarter, cfg.plate))
        .with_symmetry_planes(symmetry)?;
    let fraction = if lat.quarter {
        0.5f64.powi(D as i32 - 1)
    } else {
        1.0
    };
    let setup = FlowSetup {
        spacing_m: l0,
        fluid_particles,
        wall_particles,
        model_fraction: fraction,
        sample_volume: fluid_particles as f64 * l0.powi(D as i32) / fraction,
        plate_radius_m: lat.rp,
        lift_end_s,
    };
    Ok((sim, setup))
}

/// The mirror planes of the stress operator: the quarter model's symmetry planes
/// through the axis, x_k = 0 for the horizontal axes k (none for the full model), and
/// the plate's surface z = 0 when the plate is free-slip.
fn mirror_planes<const D: usize>(quarter: bool, plate: WallSlip) -> Vec<MirrorPlane<D>> {
    let axis = |k: usize| MirrorPlane::new([0.0; D], std::array::from_fn(|m| f64::from(m == k)));
    let horizontal = if quarter { D - 1 } else { 0 };
    let mut planes: Vec<_> = (0..horizontal).map(axis).collect();
    if plate == WallSlip::FreeSlip {
        planes.push(axis(D - 1));
    }
    planes
}

/// Whether the pressure mirrors the symmetry planes: [`SymmetryPressure::Images`], or
/// `Auto` with the stress operator.
fn pressure_images(cfg: &FlowTestConfig, params: &SolverParams) -> bool {
    match cfg.symmetry_pressure {
        SymmetryPressure::Images => true,
        SymmetryPressure::Walls => false,
        SymmetryPressure::Auto => params.viscous.operator == ViscousOperator::Stress,
    }
}

/// The planes the pressure passes mirror: the quarter model's symmetry planes if
/// `images`, else none.
fn symmetry_planes<const D: usize>(images: bool) -> Vec<MirrorPlane<D>> {
    if !images {
        return Vec::new();
    }
    (0..D - 1)
        .map(|k| MirrorPlane::new([0.0; D], std::array::from_fn(|m| f64::from(m == k))))
        .collect()
}

/// Fluid column: every lattice column inside the cylinder, filled to the sample height.
fn push_fluid_column<const D: usize>(lat: &Lattice, p: &mut Particles<D>) {
    let n_r = (lat.radius / lat.l0).ceil() as i64 + 1;
    let n_z = lat.fluid_layers();
    let lo_f = if lat.quarter { 0 } else { -n_r };
    for_each_index::<D>(lo_f, n_r, |idx| {
        let mut x = [0.0; D];
        for (k, &i) in idx.iter().enumerate() {
            x[k] = lat.site(i);
        }
        if horizontal_radius(&x) < lat.radius {
            for kz in 0..n_z {
                x[D - 1] = lat.site(kz);
                p.push(x, Kind::Fluid, lat.rho);
            }
        }
    });
}

/// Horizontal positions of shell layer `m` at radius `r`: a ring (3-D) or two walls
/// (2-D), only the first quadrant (half) in the quarter model.
fn shell_ring<const D: usize>(r: f64, lat: &Lattice) -> Vec<[f64; 2]> {
    let mut ring: Vec<[f64; 2]> = Vec::new();
    if D == 3 {
        let n_full = (2.0 * std::f64::consts::PI * r / lat.l0).round().max(8.0) as usize;
        let (n, span) = if lat.quarter {
            (n_full.div_ceil(4), 0.5 * std::f64::consts::PI)
        } else {
            (n_full, 2.0 * std::f64::consts::PI)
        };
        for j in 0..n {
            let th = (j as f64 + 0.5) * span / n as f64;
            ring.push([r * th.cos(), r * th.sin()]);
        }
    } else {
        ring.push([r, 0.0]);
        if !lat.quarter {
            ring.push([-r, 0.0]);
        }
    }
    ring
}

/// Cylinder shell: rings (3-D) or two walls (2-D), all wall particles of body
/// [`CYLINDER`], two layers taller than the fluid. A particle's wall distance is its depth
/// below the nearest face the slurry can touch: the inner face, and once the cylinder is
/// lifted also the outer face and the bottom rim (slurry flows out under the rim).
fn push_cylinder_shell<const D: usize>(cfg: &FlowTestConfig, lat: &Lattice, p: &mut Particles<D>) {
    let l0 = lat.l0;
    let n_zc = lat.fluid_layers() + 2;
    let layers = cfg.cylinder_layers;
    for m in 0..layers {
        let depth_faces = m.min(layers - 1 - m);
        let r = lat.radius + (m as f64 + 0.5) * l0;
        for c in &shell_ring::<D>(r, lat) {
            for kz in 0..n_zc {
                let mut x = [0.0; D];
                x[0] = c[0];
                if D == 3 {
                    x[1] = c[1];
                }
                x[D - 1] = lat.site(kz);
                let s = p.push(x, Kind::Wall, lat.rho);
                p.body[s] = CYLINDER;
                p.wall_distance[s] = ((depth_faces as i64).min(kz) as f64 + 0.5) * l0;
            }
        }
    }
}

/// Plate and symmetry planes on the lattice: wall and dummy layers below the plate
/// (a disc, in the quarter model also behind the symmetry planes) and, in the quarter
/// model whose pressure does not mirror the planes, behind the symmetry planes up to
/// above the sample. (With the images the planes' wall particles would serve only the
/// wall guard, and the planes guard the fluid themselves: `mps_core::symmetry`.)
fn push_plate_and_symmetry<const D: usize>(
    cfg: &FlowTestConfig,
    lat: &Lattice,
    p: &mut Particles<D>,
) {
    let (l0, rp, lw) = (lat.l0, lat.rp, lat.lw);
    let n_p = (rp / l0).ceil() as i64 + 1;
    let lo_h = if lat.quarter { -lw } else { -n_p };
    let n_zs = if lat.quarter && !lat.images {
        ((lat.height + 4.0 * l0) / l0).ceil() as i64
    } else {
        0
    };
    for_each_index::<D>(lo_h, n_p, |idx| {
        let mut x = [0.0; D];
        let mut depth_sym = 0i64;
        for (k, &i) in idx.iter().enumerate() {
            x[k] = lat.site(i);
            if lat.quarter && i < 0 {
                depth_sym = depth_sym.max(-i);
            }
        }
        // The plate is a disc; the symmetry walls follow its edge.
        let mut xr = x;
        for v in xr[..D - 1].iter_mut() {
            *v = v.max(0.0);
        }
        if horizontal_radius(&xr) > rp + 0.5 * l0 {
            return;
        }
        push_boundary_column(cfg, lat, p, x, depth_sym, n_zs);
    });
}

/// One vertical column of plate / symmetry particles at horizontal position `x`,
/// `depth_sym` layers behind the symmetry planes, symmetry walls up to layer `n_zs`.
fn push_boundary_column<const D: usize>(
    cfg: &FlowTestConfig,
    lat: &Lattice,
    p: &mut Particles<D>,
    mut x: [f64; D],
    depth_sym: i64,
    n_zs: i64,
) {
    for kz in -lat.lw..n_zs.max(0) {
        let depth_plate = if kz < 0 { -kz } else { 0 };
        if depth_sym == 0 && depth_plate == 0 {
            continue;
        }
        if depth_plate == 0 && kz >= n_zs {
            continue;
        }
        let depth = depth_sym.max(depth_plate);
        let kind = if depth as usize <= cfg.wall_layers {
            Kind::Wall
        } else {
            Kind::Dummy
        };
        x[D - 1] = lat.site(kz);
        let s = p.push(x, kind, lat.rho);
        p.wall_distance[s] = (depth as f64 - 0.5) * lat.l0;
        p.body[s] = if depth_plate >= depth_sym {
            PLATE
        } else {
            SYMMETRY
        };
    }
}

/// Motions of the bodies: the cylinder rises by 1.25 × the sample height, the plate
/// stays (the symmetry planes have no motion). Also returns when the lift ends (s).
fn wall_motions<const D: usize>(
    cfg: &FlowTestConfig,
    height: f64,
) -> (Vec<Box<dyn WallMotion<D>>>, f64) {
    let stroke = Stroke::<D> {
        direction: {
            let mut d = [0.0; D];
            d[D - 1] = 1.0;
            d
        },
        speed: cfg.lift_speed_m_s,
        ramp_s: cfg.lift_ramp_s,
        stroke: 1.25 * height,
    };
    let lift_end_s = stroke.end_s();
    let motions: Vec<Box<dyn WallMotion<D>>> = vec![
        Box::new(stroke),
        Box::new(RampedVelocity::<D> {
            velocity: [0.0; D],
            start_s: 0.0,
            ramp_s: 0.0,
        }),
    ];
    (motions, lift_end_s)
}

/// Simulation box: the plate and the shell with a margin, up to well above the
/// lifted cylinder.
fn domain_box<const D: usize>(cfg: &FlowTestConfig, lat: &Lattice) -> Domain<D> {
    let l0 = lat.l0;
    let margin = (lat.lw + 2) as f64 * l0;
    let reach = lat.rp + margin + cfg.cylinder_layers as f64 * l0;
    let mut lo = [-reach; D];
    let mut hi = [reach; D];
    if lat.quarter {
        for v in lo[..D - 1].iter_mut() {
            *v = -margin;
        }
    }
    lo[D - 1] = -margin;
    hi[D - 1] = 2.5 * lat.height + 10.0 * l0;
    Domain::new(lo, hi)
}

/// `params` with gravity `gravity_m_s2` (m/s²) pointing down the last axis.
fn with_gravity(params: &SolverParams, gravity_m_s2: f64, dim: usize) -> SolverParams {
    let mut params = params.clone();
    let mut g = vec![0.0; dim];
    g[dim - 1] = -gravity_m_s2;
    params.gravity = Some(g);
    params
}

/// Time-independent slurry rheology of the configured law and parameters.
fn rheology(cfg: &FlowTestConfig) -> SlurryRheology {
    SlurryRheology {
        law: cfg.law,
        source: Arc::new(ConstantSource(cfg.rheology)),
        age_at_start_s: 0.0,
        time_factor: 1.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quarter_is_a_quarter_of_full() {
        let params = SolverParams {
            spacing: 0.005,
            ..SolverParams::default()
        };
        let mut cfg = FlowTestConfig {
            rheology: crate::rheology::RheologyParams::bingham(20.0, 1.0, 0.05),
            ..Default::default()
        };
        let (_, q) = build::<3>(&cfg, &params).unwrap();
        cfg.symmetry = Symmetry::Full;
        let (sim, f) = build::<3>(&cfg, &params).unwrap();
        assert_eq!(4 * q.fluid_particles, f.fluid_particles);
        assert!((q.sample_volume - f.sample_volume).abs() < 1e-12);
        // 80 × 80 mm at 5 mm: within 5 % of the cylinder volume.
        let omega = cfg.sample_volume_m3();
        assert!(
            (f.sample_volume - omega).abs() / omega < 0.05,
            "{}",
            f.sample_volume
        );
        assert!(sim.particles().body.iter().all(|&b| b <= CYLINDER));
    }

    /// Largest fluid position difference (m) and pressure difference (relative to the
    /// largest pressure) between the 2-D half model with `pressure` and the full model,
    /// after `steps` steps of the viscous stress operator (its mirror exact), from the
    /// same lattice. Coarse corrections off and tolerances tight: the two CG solves then
    /// take the same iterates (the full system restricted to mirror-symmetric vectors);
    /// at the default 1e-5 the iteration counts may differ by one (3e-10 m, 3e-6).
    fn half_against_full(pressure: SymmetryPressure, steps: usize) -> (f64, f64) {
        let mut params = SolverParams {
            spacing: 0.0075,
            ..SolverParams::default()
        };
        params.viscous.operator = ViscousOperator::Stress;
        params.viscous.coarse_cell = None;
        params.ppe.coarse_cell = None;
        params.ppe.rel_tol = 1e-12;
        params.viscous.rel_tol = 1e-12;
        let mut cfg = FlowTestConfig {
            rheology: crate::rheology::RheologyParams::bingham(250.0, 100.0, 0.005),
            symmetry_pressure: pressure,
            ..Default::default()
        };
        let run = |cfg: &FlowTestConfig| {
            let (mut sim, _) = build::<2>(cfg, &params).unwrap();
            for _ in 0..steps {
                sim.step().unwrap();
            }
            let p = sim.particles();
            let mut by_site: Vec<([f64; 2], [f64; 2], f64)> = Vec::new();
            let mut start = vec![[0.0; 2]; p.len()];
            let (sim0, _) = build::<2>(cfg, &params).unwrap();
            for (i, x) in sim0.particles().pos.iter().enumerate() {
                start[sim0.particles().id[i] as usize] = *x;
            }
            for i in 0..p.len() {
                if p.kind[i] == Kind::Fluid {
                    by_site.push((start[p.id[i] as usize], p.pos[i], p.pressure[i]));
                }
            }
            by_site
        };
        let half = run(&cfg);
        cfg.symmetry = Symmetry::Full;
        let full = run(&cfg);
        let p_max = full.iter().fold(0.0f64, |m, v| m.max(v.2.abs()));
        let (mut dx, mut dp) = (0.0f64, 0.0f64);
        for (site, x, p) in &half {
            let (_, y, q) = full.iter().find(|f| f.0 == *site).unwrap();
            dx = dx.max((x[0] - y[0]).abs().max((x[1] - y[1]).abs()));
            dp = dp.max((p - q).abs() / p_max);
        }
        (dx, dp)
    }

    #[test]
    fn pressure_images_make_the_half_model_the_full_model_step_for_step() {
        // Recorded after 40 steps (7.5 mm, τy = 250 Pa): images 2.4e-15 m and 1.1e-12 of
        // the largest pressure (round-off); the PPE's walls at the plane 5.0e-5 m and 71 %.
        let (dx, dp) = half_against_full(SymmetryPressure::Images, 40);
        let (wx, wp) = half_against_full(SymmetryPressure::Walls, 40);
        eprintln!("images {dx:.3e} m {dp:.3e}; walls {wx:.3e} m {wp:.3e}");
        assert!(dx < 1e-12 && dp < 1e-9, "images {dx:.3e} m, {dp:.3e}");
        assert!((wp - 0.712).abs() < 0.01, "walls {wp:.3e}");
    }
}
