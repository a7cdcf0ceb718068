//! Particle model of the cylinder flow test.
//!
//! Coordinates: the cylinder axis is the last axis (vertical), through the origin; the
//! plate surface is z = 0. Particles sit on the lattice (i + ½) l0 (the quarter model is
//! exactly the first quadrant of the full one). Bodies: 0 = plate (static, no-slip by
//! default), 1 = cylinder shell (lifted by an [`mps_core::boundary::Stroke`]; free-slip by default),
//! 2 = symmetry planes (static, free-slip) in the quarter (2-D: half) model.
//!
//! In 2-D the "cylinder" is a plane column of width D between two walls that lift: the
//! plane analogue used for the heap validation (Liu & Mei 1989).

use super::config::{FlowTestConfig, Symmetry};
use crate::rheology::{ConstantSource, SlurryRheology};
use mps_core::boundary::{RampedVelocity, Stroke, WallMotion};
use mps_core::domain::Domain;
use mps_core::error::SimError;
use mps_core::params::{SolverParams, WallSlip};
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
    let rho = cfg.density_kg_m3;
    let radius = 0.5 * cfg.cylinder_diameter_m;
    let height = cfg.cylinder_height_m;
    let quarter = cfg.symmetry == Symmetry::Quarter;
    let rp = cfg.plate_radius_for(D);
    let lw = (cfg.wall_layers + cfg.dummy_layers) as i64;
    let site = |i: i64| (i as f64 + 0.5) * l0;
    let mut p = Particles::<D>::new();

    // Fluid column.
    let n_r = (radius / l0).ceil() as i64 + 1;
    let n_z = (height / l0 + 1e-9).floor() as i64;
    let lo_f = if quarter { 0 } else { -n_r };
    for_each_index::<D>(lo_f, n_r, |idx| {
        let mut x = [0.0; D];
        for (k, &i) in idx.iter().enumerate() {
            x[k] = site(i);
        }
        if horizontal_radius(&x) < radius {
            for kz in 0..n_z {
                x[D - 1] = site(kz);
                p.push(x, Kind::Fluid, rho);
            }
        }
    });
    let fluid_particles = p.len();

    // Cylinder shell: rings (3-D) or two walls (2-D), all wall particles.
    let n_zc = n_z + 2;
    for m in 0..cfg.cylinder_layers {
        let r = radius + (m as f64 + 0.5) * l0;
        let mut ring: Vec<[f64; 2]> = Vec::new();
        if D == 3 {
            let n_full = (2.0 * std::f64::consts::PI * r / l0).round().max(8.0) as usize;
            let (n, span) = if quarter {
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
            if !quarter {
                ring.push([-r, 0.0]);
            }
        }
        for c in &ring {
            for kz in 0..n_zc {
                let mut x = [0.0; D];
                x[0] = c[0];
                if D == 3 {
                    x[1] = c[1];
                }
                x[D - 1] = site(kz);
                let s = p.push(x, Kind::Wall, rho);
                p.body[s] = CYLINDER;
                p.wall_distance[s] = (m as f64 + 0.5) * l0;
            }
        }
    }

    // Plate and symmetry planes on the lattice.
    let n_p = (rp / l0).ceil() as i64 + 1;
    let lo_h = if quarter { -lw } else { -n_p };
    let n_zs = if quarter {
        ((height + 4.0 * l0) / l0).ceil() as i64
    } else {
        0
    };
    for_each_index::<D>(lo_h, n_p, |idx| {
        let mut x = [0.0; D];
        let mut depth_sym = 0i64;
        for (k, &i) in idx.iter().enumerate() {
            x[k] = site(i);
            if quarter && i < 0 {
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
        for kz in -lw..n_zs.max(0) {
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
            x[D - 1] = site(kz);
            let s = p.push(x, kind, rho);
            p.wall_distance[s] = (depth as f64 - 0.5) * l0;
            p.body[s] = if depth_plate >= depth_sym {
                PLATE
            } else {
                SYMMETRY
            };
        }
    });
    let wall_particles = p.len() - fluid_particles;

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
    let margin = (lw + 2) as f64 * l0;
    let reach = rp + margin + cfg.cylinder_layers as f64 * l0;
    let mut lo = [-reach; D];
    let mut hi = [reach; D];
    if quarter {
        for v in lo[..D - 1].iter_mut() {
            *v = -margin;
        }
    }
    lo[D - 1] = -margin;
    hi[D - 1] = 2.5 * height + 10.0 * l0;
    let mut params = params.clone();
    let mut g = vec![0.0; D];
    g[D - 1] = -cfg.gravity_m_s2;
    params.gravity = Some(g);
    let rheology = SlurryRheology {
        law: cfg.law,
        source: Arc::new(ConstantSource(cfg.rheology)),
        age_at_start_s: 0.0,
        time_factor: 1.0,
    };
    let sim = Simulation::new(p, Domain::new(lo, hi), params, Box::new(rheology), motions)?
        .with_body_slip(vec![cfg.plate, cfg.cylinder_wall, WallSlip::FreeSlip])?;
    let fraction = if quarter {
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
        plate_radius_m: rp,
        lift_end_s,
    };
    Ok((sim, setup))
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
}
