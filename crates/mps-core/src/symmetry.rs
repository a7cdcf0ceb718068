//! Symmetry planes of the whole problem, for the pressure passes.
//!
//! Where the geometry, the body force and the initial state are all mirror symmetric
//! about a plane (the quarter model of an axisymmetric test: planes through the axis,
//! parallel to gravity), the pressure and the number density are mirror symmetric too,
//! and the exact way to model the half behind the plane is the mirror image of the half
//! in front of it. With [`crate::solver::Simulation::with_symmetry_planes`] the passes of
//! the pressure projection (number density, divergence and free-surface test at x*, the
//! PPE, the pressure gradient, the collisions) and the shifting see
//! - every particle in front of the planes, and its images under the group the planes
//!   generate (R1, R2, R1R2, as the viscous mirror of [`crate::mirror`]), vectors
//!   reflected;
//! - no wall or dummy particle behind a plane (a no-slip plate's particles behind it
//!   stay for the viscous operators, which take them as the plate's images).
//!
//! A plane guard keeps the fluid in front of the planes (`PressureImages::guard`), so
//! the planes need no wall particles of their own: the viscous operators and the shear
//! rate leave free-slip walls out anyway.
//!
//! An image of k is within r_e of i only if k is (both stand in front of the planes), so
//! the candidates are i's own neighbours and i itself. The PPE stays symmetric: the
//! image pair (i, R x_k) has the weight of (k, R x_i). A plane must not be normal to a
//! body force (a wall under gravity is no mirror of the pressure: ∂p/∂n ≠ 0 there), and
//! the reflected axes must not be periodic.

use crate::kernel::MIN_DISTANCE_FRACTION;
use crate::mirror::{MirrorPlane, Reflections};
use crate::particles::Kind;
use crate::stencil::Stencil;
use crate::vecn::{norm2, Vector};

/// The symmetry planes' reflections and the particles they hide from the pressure
/// passes.
#[derive(Clone, Debug)]
pub(crate) struct PressureImages<const D: usize> {
    reflections: Reflections<D>,
    planes: Vec<MirrorPlane<D>>,
    /// Wall and dummy particles behind a plane (index = particle slot).
    hidden: Vec<bool>,
}

impl<const D: usize> PressureImages<D> {
    /// The images of `planes` (axis-aligned, mutually orthogonal) with no particle
    /// hidden yet ([`PressureImages::hide_behind`]).
    pub(crate) fn new(planes: &[MirrorPlane<D>]) -> Self {
        Self {
            reflections: Reflections::new(planes),
            planes: planes.to_vec(),
            hidden: Vec::new(),
        }
    }

    /// Hide the wall and dummy particles behind a plane at positions `pos` (fluid
    /// particles are never hidden).
    pub(crate) fn hide_behind(&mut self, kind: &[Kind], pos: &[Vector<D>]) {
        let planes = &self.planes;
        self.hidden.clear();
        self.hidden.extend(
            kind.iter()
                .zip(pos)
                .map(|(&k, x)| k != Kind::Fluid && planes.iter().any(|p| p.height(x) < 0.0)),
        );
    }

    /// Whether particle `i` is hidden from the pressure passes.
    #[inline]
    pub(crate) fn hidden(&self, i: usize) -> bool {
        self.hidden[i]
    }

    /// Keep the fluid at least `gap` (m) in front of every plane: a fluid particle
    /// closer (or behind) is moved out along the normal to `gap`, and loses its velocity
    /// towards the plane. The planes need no wall particles for it; `gap` is the wall
    /// guard's, which is also where the fluid's collision with its own image would act
    /// (half the collision distance of 0.5 l0).
    pub(crate) fn guard(
        &self,
        kind: &[Kind],
        pos: &mut [Vector<D>],
        vel: &mut [Vector<D>],
        gap: f64,
    ) {
        for (i, (x, u)) in pos.iter_mut().zip(vel.iter_mut()).enumerate() {
            if kind[i] != Kind::Fluid {
                continue;
            }
            for p in &self.planes {
                let h = p.height(x);
                if h >= gap {
                    continue;
                }
                let un: f64 = (0..D).map(|k| u[k] * p.normal[k]).sum();
                for k in 0..D {
                    x[k] += (gap - h) * p.normal[k];
                    if un < 0.0 {
                        u[k] -= un * p.normal[k];
                    }
                }
            }
        }
    }
}

/// The pairs a pressure pass visits: a stencil's, or a stencil's with the symmetry
/// planes' images.
#[derive(Clone, Copy)]
pub(crate) struct SymmetricPairs<'s, 'a, const D: usize> {
    st: &'s Stencil<'a, D>,
    images: Option<&'s PressureImages<D>>,
}

impl<'s, 'a, const D: usize> SymmetricPairs<'s, 'a, D> {
    /// The pairs of `st`, with the images of `images` if given.
    pub(crate) fn new(st: &'s Stencil<'a, D>, images: Option<&'s PressureImages<D>>) -> Self {
        Self { st, images }
    }

    /// The stencil.
    pub(crate) fn stencil(&self) -> &Stencil<'a, D> {
        self.st
    }

    /// Whether particle `i` is hidden (behind a symmetry plane).
    #[inline]
    pub(crate) fn hidden(&self, i: usize) -> bool {
        self.images.is_some_and(|m| m.hidden(i))
    }

    /// Visit the partners of i closer than `re`: `f(j, x_ij, r, mask)`, mask 0 for the
    /// particle j itself, else the reflection whose image of j it is (x_ij then runs to
    /// the image; reflect j's vectors with [`crate::mirror::reflect`]). Without images
    /// this is exactly [`Stencil::pairs`]; with them the real pairs come first, in the
    /// same order, then i's own images, then its neighbours'.
    #[inline]
    pub(crate) fn each(&self, i: usize, re: f64, mut f: impl FnMut(usize, &Vector<D>, f64, u8)) {
        let Some(m) = self.images else {
            self.st.pairs(i, re, |j, x, r| f(j, x, r, 0));
            return;
        };
        self.st.pairs(i, re, |j, x, r| {
            if !m.hidden[j] {
                f(j, x, r, 0)
            }
        });
        let pos = self.st.pos;
        let xi = pos[i];
        if !m.reflections.near(&xi, re) {
            return;
        }
        let (re2, rmin) = (re * re, MIN_DISTANCE_FRACTION * self.st.consts.l0);
        let mut image_of = |j: usize| {
            m.reflections.images(&xi, &pos[j], |mask, d| {
                let r2 = norm2(&d);
                if r2 < re2 {
                    f(j, &d, r2.sqrt().max(rmin), mask);
                }
            });
        };
        image_of(i);
        self.st.pairs(i, re, |j, _, _| {
            if !m.hidden[j] {
                image_of(j);
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::Domain;
    use crate::grid::{CellGrid, NeighbourList};
    use crate::kernel::{weight, LatticeConstants};

    /// A 2-D lattice block on (i + ½) l0, its left half mirrored: the images of the right
    /// half stand where the left half's particles stand.
    #[test]
    fn images_replace_the_half_behind_the_plane_pair_for_pair() {
        let l0 = 0.01;
        let site = |i: i64| (i as f64 + 0.5) * l0;
        let full: Vec<Vector<2>> = (-6..6)
            .flat_map(|a| (0..8).map(move |b| [site(a), site(b)]))
            .collect();
        let half: Vec<Vector<2>> = full.iter().copied().filter(|x| x[0] > 0.0).collect();
        let c = LatticeConstants::new::<2>(l0, 3.1 * l0, 3.1 * l0);
        let dom = Domain::new([-0.1, -0.1], [0.1, 0.1]);
        let density = |pos: &[Vector<2>], images: Option<&PressureImages<2>>| {
            let grid = CellGrid::build(pos, &dom, c.re_nd);
            let nl = NeighbourList::build(pos, &dom, &grid, c.re_nd);
            let st = Stencil {
                pos,
                nl: &nl,
                domain: &dom,
                consts: &c,
                skin: 0.0,
            };
            let pairs = SymmetricPairs::new(&st, images);
            (0..pos.len())
                .map(|i| {
                    let mut n = 0.0;
                    let mut first = [0.0; 2];
                    pairs.each(i, c.re_nd, |_, x, r, _| {
                        let w = weight(r, c.re_nd);
                        n += w;
                        first[0] += w * x[0];
                        first[1] += w * x[1];
                    });
                    (n, first)
                })
                .collect::<Vec<_>>()
        };
        let plane = MirrorPlane::new([0.0, 0.0], [1.0, 0.0]);
        let mut images = PressureImages::new(&[plane]);
        images.hide_behind(&vec![Kind::Fluid; half.len()], &half);
        let with_images = density(&half, Some(&images));
        let reference = density(&full, None);
        for (k, x) in half.iter().enumerate() {
            let j = full.iter().position(|y| y == x).unwrap();
            let (a, b) = (with_images[k], reference[j]);
            assert!(
                (a.0 - b.0).abs() < 1e-12 * b.0,
                "n at {x:?}: {} vs {}",
                a.0,
                b.0
            );
            for d in 0..2 {
                assert!((a.1[d] - b.1[d]).abs() < 1e-12, "first moment at {x:?}");
            }
        }
    }

    #[test]
    fn a_symmetry_plane_under_a_normal_body_force_or_off_axis_is_an_error() {
        use crate::cases::hydrostatic::HydrostaticConfig;
        use crate::params::SolverParams;
        let params = SolverParams {
            spacing: 0.01,
            ..SolverParams::default()
        };
        let sim = || HydrostaticConfig::default().build::<2>(&params).unwrap();
        let vertical = MirrorPlane::new([0.0, 0.0], [1.0, 0.0]);
        assert!(sim().with_symmetry_planes(vec![vertical]).is_ok());
        let cases = [
            (MirrorPlane::new([0.0, 0.0], [0.0, 1.0]), "gravity"),
            (
                MirrorPlane::new([0.0, 0.0], [1.0, 1.0]),
                "not a coordinate axis",
            ),
        ];
        for (plane, says) in cases {
            let err = sim().with_symmetry_planes(vec![plane]).err().unwrap();
            assert!(err.to_string().contains(says), "{err}");
        }
        let twice = vec![vertical, MirrorPlane::new([0.1, 0.0], [-1.0, 0.0])];
        let err = sim().with_symmetry_planes(twice).err().unwrap();
        assert!(err.to_string().contains("orthogonal"), "{err}");
    }

    #[test]
    fn the_guard_moves_fluid_out_to_the_gap_and_stops_its_approach() {
        let planes = [
            MirrorPlane::new([0.0, 0.0], [1.0, 0.0]),
            MirrorPlane::new([0.0, 0.0], [0.0, 1.0]),
        ];
        let images = PressureImages::new(&planes);
        let kind = [Kind::Fluid, Kind::Fluid, Kind::Wall];
        let mut pos = [[-0.25, 4.0], [1.0, 0.25], [-0.25, 4.0]];
        let mut vel = [[-1.0, 2.0], [-1.0, 3.0], [-1.0, 0.0]];
        images.guard(&kind, &mut pos, &mut vel, 0.5);
        assert_eq!(pos, [[0.5, 4.0], [1.0, 0.5], [-0.25, 4.0]]);
        assert_eq!(vel, [[0.0, 2.0], [-1.0, 3.0], [-1.0, 0.0]]);
    }

    #[test]
    fn walls_behind_a_plane_are_hidden_fluid_never() {
        let plane = MirrorPlane::new([0.0, 0.0], [0.0, 1.0]);
        let mut images = PressureImages::new(&[plane]);
        let kind = [Kind::Fluid, Kind::Wall, Kind::Dummy, Kind::Wall];
        let pos = [[0.0, -0.001], [0.0, -0.001], [0.0, -0.002], [0.0, 0.001]];
        images.hide_behind(&kind, &pos);
        let hidden: Vec<bool> = (0..4).map(|i| images.hidden(i)).collect();
        assert_eq!(hidden, [false, true, true, false]);
    }
}
