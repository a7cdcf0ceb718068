//! MPS differential operators on a neighbour list.
//!
//! All operators are gathers: each particle's value is computed from its own neighbours
//! and written only to its own slot, so results do not depend on the thread count.
//! Notation: x_ij = x_j − x_i, r = |x_ij|, w = w(r, re), n0 the lattice number density.

use crate::kernel::{hl_kernel, weight, LatticeConstants, MIN_DISTANCE_FRACTION};
use crate::params::LaplacianKind;
pub use crate::stencil::Stencil;
use crate::symmetry::SymmetricPairs;
use crate::vecn::{invert, mat_vec, norm2, Matrix, Vector};
use rayon::prelude::*;

/// Minimum parallel work unit (particles).
pub const MIN_LEN: usize = 512;

/// Number density n_i = Σ_j w(r_ij, re_nd) over all neighbours.
pub fn number_density<const D: usize>(st: &Stencil<D>) -> Vec<f64> {
    let re = st.consts.re_nd;
    (0..st.len())
        .into_par_iter()
        .with_min_len(MIN_LEN)
        .map(|i| {
            let mut n = 0.0;
            st.pairs(i, re, |_, _, r| n += weight(r, re));
            n
        })
        .collect()
}

/// Inverse moment matrices C_i = [(1/n0) Σ_j w x_ij⊗x_ij / r²]⁻¹ over neighbours with
/// `include(j)`; where the moment matrix is singular (too few neighbours) the standard
/// factor d·I is used instead.
pub fn correction_matrices<const D: usize>(
    st: &Stencil<D>,
    include: impl Fn(usize) -> bool + Sync,
) -> Vec<Matrix<D>> {
    correction_matrices_for(st, include, |_| true)
}

/// [`correction_matrices`] evaluated only for particles with `active(i)` (the others get
/// the fallback D·I, never used): walls need no correction matrix.
pub fn correction_matrices_for<const D: usize>(
    st: &Stencil<D>,
    include: impl Fn(usize) -> bool + Sync,
    active: impl Fn(usize) -> bool + Sync,
) -> Vec<Matrix<D>> {
    let re = st.consts.re_nd;
    let n0 = st.consts.n0;
    (0..st.len())
        .into_par_iter()
        .with_min_len(MIN_LEN)
        .map(|i| {
            if !active(i) {
                return fallback_correction::<D>();
            }
            let mut m = Moments::<D>::default();
            st.pairs(i, re, |j, x, r| {
                if include(j) {
                    m.add(weight(r, re) / (r * r * n0), x);
                }
            });
            m.inverse()
        })
        .collect()
}

/// The fallback correction matrix d·I (too few neighbours or an ill-conditioned moment).
fn fallback_correction<const D: usize>() -> Matrix<D> {
    let mut m = [[0.0; D]; D];
    for (k, row) in m.iter_mut().enumerate() {
        row[k] = D as f64;
    }
    m
}

/// The moment matrix (1/n0) Σ_j w x_ij⊗x_ij / r² of one particle, accumulated pair by
/// pair, and the number of pairs.
#[derive(Clone, Copy)]
struct Moments<const D: usize> {
    m: Matrix<D>,
    count: usize,
}

impl<const D: usize> Default for Moments<D> {
    fn default() -> Self {
        Self {
            m: [[0.0; D]; D],
            count: 0,
        }
    }
}

impl<const D: usize> Moments<D> {
    /// Add the pair x_ij with the factor `w` = w(r)/(r² n0).
    #[inline]
    fn add(&mut self, w: f64, x: &Vector<D>) {
        for a in 0..D {
            for b in 0..D {
                self.m[a][b] += w * x[a] * x[b];
            }
        }
        self.count += 1;
    }

    /// The correction matrix C_i: the inverse, or d·I with fewer than d + 1 pairs or an
    /// ill-conditioned moment.
    fn inverse(&self) -> Matrix<D> {
        if self.count < D + 1 {
            return fallback_correction::<D>();
        }
        // Reject badly conditioned moments (one-sided neighbourhoods, e.g. a lone
        // splash particle) — the inverse would amplify noise.
        match invert(&self.m) {
            Some(inv) if inv.iter().flatten().all(|v| v.abs() < 20.0 * D as f64) => inv,
            _ => fallback_correction::<D>(),
        }
    }
}

/// [`gradient`] with its correction matrices ([`correction_matrices_for`] with the same
/// `include` and `active`) accumulated in the same pass over the pairs: the same
/// arithmetic, hence the same bits, at the cost of one pass instead of two.
pub fn corrected_gradient<const D: usize>(
    st: &Stencil<D>,
    phi: &[f64],
    include: impl Fn(usize) -> bool + Sync,
    reference: impl Fn(usize) -> f64 + Sync,
    active: impl Fn(usize) -> bool + Sync,
) -> Vec<Vector<D>> {
    corrected_gradient_with(
        &SymmetricPairs::new(st, None),
        phi,
        include,
        reference,
        active,
    )
}

/// [`corrected_gradient`] over `pairs` (a scalar field: an image of j carries φ_j).
pub(crate) fn corrected_gradient_with<const D: usize>(
    pairs: &SymmetricPairs<D>,
    phi: &[f64],
    include: impl Fn(usize) -> bool + Sync,
    reference: impl Fn(usize) -> f64 + Sync,
    active: impl Fn(usize) -> bool + Sync,
) -> Vec<Vector<D>> {
    let st = pairs.stencil();
    let re = st.consts.re_nd;
    let n0 = st.consts.n0;
    (0..st.len())
        .into_par_iter()
        .with_min_len(MIN_LEN)
        .map(|i| {
            let mut g = [0.0; D];
            if !active(i) {
                return g;
            }
            let base = reference(i);
            let mut m = Moments::<D>::default();
            pairs.each(i, re, |j, x, r, _| {
                if include(j) {
                    let rrn = r * r * n0;
                    let w = weight(r, re);
                    m.add(w / rrn, x);
                    let f = (phi[j] - base) * w / rrn;
                    for k in 0..D {
                        g[k] += f * x[k];
                    }
                }
            });
            mat_vec(&m.inverse(), &g)
        })
        .collect()
}

/// [`velocity_gradient`] with its correction matrices ([`correction_matrices_for`] with
/// the same `include` and `active`) accumulated in the same pass: the same arithmetic,
/// hence the same bits, in one pass instead of two.
pub fn corrected_velocity_gradient<const D: usize>(
    st: &Stencil<D>,
    u: impl Fn(usize, usize) -> Vector<D> + Sync,
    include: impl Fn(usize) -> bool + Sync,
    active: impl Fn(usize) -> bool + Sync,
) -> Vec<Matrix<D>> {
    (0..st.len())
        .into_par_iter()
        .with_min_len(MIN_LEN)
        .map(|i| corrected_velocity_gradient_at(st, i, &u, &include, &active))
        .collect()
}

/// [`shear_rate`] of [`corrected_velocity_gradient`], without the array of tensors.
pub fn corrected_shear_rate<const D: usize>(
    st: &Stencil<D>,
    u: impl Fn(usize, usize) -> Vector<D> + Sync,
    include: impl Fn(usize) -> bool + Sync,
    active: impl Fn(usize) -> bool + Sync,
) -> Vec<f64> {
    (0..st.len())
        .into_par_iter()
        .with_min_len(MIN_LEN)
        .map(|i| {
            shear_rate(&corrected_velocity_gradient_at(
                st, i, &u, &include, &active,
            ))
        })
        .collect()
}

/// The sums of one particle's corrected velocity gradient: the moment matrix and
/// Σ (u_j − u_i) ⊗ x_ij w/(r² n0), pair by pair.
struct GradientSum<const D: usize> {
    mc: Moments<D>,
    m: Matrix<D>,
}

impl<const D: usize> GradientSum<D> {
    fn new() -> Self {
        Self {
            mc: Moments::default(),
            m: [[0.0; D]; D],
        }
    }

    /// Add the pair x_ij (length r) with velocities u_i, u_j.
    #[inline]
    fn add(&mut self, x: &Vector<D>, r: f64, ui: &Vector<D>, uj: &Vector<D>, re: f64, n0: f64) {
        let f = weight(r, re) / (r * r * n0);
        self.mc.add(f, x);
        for a in 0..D {
            let du = (uj[a] - ui[a]) * f;
            for c in 0..D {
                self.m[a][c] += du * x[c];
            }
        }
    }

    /// The corrected gradient.
    fn gradient(&self) -> Matrix<D> {
        mat_mul(&self.m, &self.mc.inverse())
    }
}

/// The velocity gradient of particle `i` ([`corrected_velocity_gradient`]).
#[inline]
fn corrected_velocity_gradient_at<const D: usize>(
    st: &Stencil<D>,
    i: usize,
    u: &impl Fn(usize, usize) -> Vector<D>,
    include: &impl Fn(usize) -> bool,
    active: &impl Fn(usize) -> bool,
) -> Matrix<D> {
    let re = st.consts.re_nd;
    let n0 = st.consts.n0;
    if !active(i) {
        return [[0.0; D]; D];
    }
    let mut sum = GradientSum::new();
    let ui = u(i, i);
    st.pairs(i, re, |j, x, r| {
        if include(j) {
            sum.add(x, r, &ui, &u(i, j), re, n0);
        }
    });
    sum.gradient()
}

/// [`corrected_shear_rate`] with the mirror images ([`crate::mirror`]) of the particles
/// with `imaged(j)` (and of i itself) as neighbours too, their velocities reflected: a
/// particle at a symmetry plane sees the whole neighbourhood of the symmetric flow, not a
/// one-sided one, so a velocity even through the plane has no normal derivative there
/// (one-sided, its curvature reads as a shear rate of order ∂²u/∂x² l0).
pub(crate) fn corrected_shear_rate_mirrored<const D: usize>(
    st: &Stencil<D>,
    u: impl Fn(usize) -> Vector<D> + Sync,
    include: impl Fn(usize) -> bool + Sync,
    imaged: impl Fn(usize) -> bool + Sync,
    active: impl Fn(usize) -> bool + Sync,
    reflections: &crate::mirror::Reflections<D>,
) -> Vec<f64> {
    let re = st.consts.re_nd;
    let n0 = st.consts.n0;
    let rmin = MIN_DISTANCE_FRACTION * st.consts.l0;
    (0..st.len())
        .into_par_iter()
        .with_min_len(MIN_LEN)
        .map(|i| {
            if !active(i) {
                return 0.0;
            }
            let (xi, ui) = (&st.pos[i], u(i));
            let near = reflections.near(xi, re);
            let mut sum = GradientSum::new();
            let images = |j: usize, sum: &mut GradientSum<D>| {
                let uj = u(j);
                reflections.images(xi, &st.pos[j], |mask, d| {
                    let r = norm2(&d).sqrt();
                    if r < re && r > rmin {
                        sum.add(&d, r, &ui, &crate::mirror::reflect(mask, &uj), re, n0);
                    }
                });
            };
            st.pairs(i, re, |j, x, r| {
                if include(j) {
                    sum.add(x, r, &ui, &u(j), re, n0);
                }
                if near && imaged(j) {
                    images(j, &mut sum);
                }
            });
            if near {
                images(i, &mut sum);
            }
            shear_rate(&sum.gradient())
        })
        .collect()
}

/// m · c for D×D matrices (the order of the sums of [`velocity_gradient`]).
#[inline]
fn mat_mul<const D: usize>(m: &Matrix<D>, c: &Matrix<D>) -> Matrix<D> {
    let mut g = [[0.0; D]; D];
    for a in 0..D {
        for b in 0..D {
            let mut s = 0.0;
            for k in 0..D {
                s += m[a][k] * c[k][b];
            }
            g[a][b] = s;
        }
    }
    g
}

/// Gradient ⟨∇φ⟩_i = C_i (1/n0) Σ_j (φ_j − φ̂_i) x_ij w / r² over neighbours with
/// `include(j)`; `reference(i)` gives φ̂_i; `corr` holds the inverse moment matrices C_i
/// ([`correction_matrices_for`]).
pub fn gradient<const D: usize>(
    st: &Stencil<D>,
    phi: &[f64],
    corr: &[Matrix<D>],
    include: impl Fn(usize) -> bool + Sync,
    reference: impl Fn(usize) -> f64 + Sync,
    active: impl Fn(usize) -> bool + Sync,
) -> Vec<Vector<D>> {
    let re = st.consts.re_nd;
    let n0 = st.consts.n0;
    (0..st.len())
        .into_par_iter()
        .with_min_len(MIN_LEN)
        .map(|i| {
            let mut g = [0.0; D];
            if !active(i) {
                return g;
            }
            let base = reference(i);
            st.pairs(i, re, |j, x, r| {
                if include(j) {
                    let f = (phi[j] - base) * weight(r, re) / (r * r * n0);
                    for k in 0..D {
                        g[k] += f * x[k];
                    }
                }
            });
            mat_vec(&corr[i], &g)
        })
        .collect()
}

/// Divergence ⟨∇·u⟩_i = (d/n0) Σ_j (u_j − u_i)·x_ij w / r² over neighbours with
/// `include(j)`, for particles with `active(i)`.
pub fn divergence<const D: usize>(
    st: &Stencil<D>,
    u: &[Vector<D>],
    include: impl Fn(usize) -> bool + Sync,
    active: impl Fn(usize) -> bool + Sync,
) -> Vec<f64> {
    let re = st.consts.re_nd;
    let c = D as f64 / st.consts.n0;
    (0..st.len())
        .into_par_iter()
        .with_min_len(MIN_LEN)
        .map(|i| {
            if !active(i) {
                return 0.0;
            }
            let ui = u[i];
            let mut s = 0.0;
            st.pairs(i, re, |j, x, r| {
                if include(j) {
                    let mut du = 0.0;
                    for k in 0..D {
                        du += (u[j][k] - ui[k]) * x[k];
                    }
                    s += du * weight(r, re) / (r * r);
                }
            });
            c * s
        })
        .collect()
}

/// Pair coefficient of a Laplacian model: ⟨∇²φ⟩_i = Σ_j a(r_ij) (φ_j − φ_i).
#[derive(Clone, Copy, Debug)]
pub struct LaplacianCoef {
    kind: LaplacianKind,
    re: f64,
    l0: f64,
    norm: f64,
}

impl LaplacianCoef {
    /// Coefficient for `kind` in `D` dimensions with the lattice constants `c`.
    pub fn new<const D: usize>(kind: LaplacianKind, c: &LatticeConstants) -> Self {
        let norm = match kind {
            LaplacianKind::Standard => c.std_lap_norm::<D>(),
            LaplacianKind::HigherOrder => c.hl_norm,
        };
        Self {
            kind,
            re: c.re_lap,
            l0: c.l0,
            norm,
        }
    }

    /// a(r) (1/m²).
    #[inline]
    pub fn at(&self, r: f64) -> f64 {
        self.norm
            * match self.kind {
                LaplacianKind::Standard => weight(r, self.re),
                LaplacianKind::HigherOrder => hl_kernel(r, self.re, self.l0),
            }
    }

    /// Radius of the stencil (m).
    pub fn radius(&self) -> f64 {
        self.re
    }
}

/// Laplacian of a scalar field over neighbours with `include(j)`.
pub fn laplacian<const D: usize>(
    st: &Stencil<D>,
    phi: &[f64],
    coef: &LaplacianCoef,
    include: impl Fn(usize) -> bool + Sync,
) -> Vec<f64> {
    let re = coef.radius();
    (0..st.len())
        .into_par_iter()
        .with_min_len(MIN_LEN)
        .map(|i| {
            let mut s = 0.0;
            st.pairs(i, re, |j, _, r| {
                if include(j) {
                    s += coef.at(r) * (phi[j] - phi[i]);
                }
            });
            s
        })
        .collect()
}

/// Velocity-gradient tensor G_ab = ∂u_a/∂x_b with the corrected gradient (C_i from
/// [`correction_matrices`]) over neighbours with `include(j)`, for `active(i)`.
/// `u(i, j)` is the velocity of particle j as seen from particle i (j's own velocity,
/// or for a wall neighbour a mirrored one; `u(i, i)` is i's own).
pub fn velocity_gradient<const D: usize>(
    st: &Stencil<D>,
    u: impl Fn(usize, usize) -> Vector<D> + Sync,
    corr: &[Matrix<D>],
    include: impl Fn(usize) -> bool + Sync,
    active: impl Fn(usize) -> bool + Sync,
) -> Vec<Matrix<D>> {
    let re = st.consts.re_nd;
    let n0 = st.consts.n0;
    (0..st.len())
        .into_par_iter()
        .with_min_len(MIN_LEN)
        .map(|i| {
            if !active(i) {
                return [[0.0; D]; D];
            }
            // m[a][c] = (1/n0) Σ (u_j − u_i)_a x_c w / r²; G = m · C.
            let mut m = [[0.0; D]; D];
            let ui = u(i, i);
            st.pairs(i, re, |j, x, r| {
                if include(j) {
                    let f = weight(r, re) / (r * r * n0);
                    let uj = u(i, j);
                    for a in 0..D {
                        let du = (uj[a] - ui[a]) * f;
                        for c in 0..D {
                            m[a][c] += du * x[c];
                        }
                    }
                }
            });
            mat_mul(&m, &corr[i])
        })
        .collect()
}

/// Shear-rate magnitude γ̇ = sqrt(2 D:D), D = (G + Gᵀ)/2.
#[inline]
pub fn shear_rate<const D: usize>(g: &Matrix<D>) -> f64 {
    let mut s = 0.0;
    for a in 0..D {
        for b in 0..D {
            let d = 0.5 * (g[a][b] + g[b][a]);
            s += d * d;
        }
    }
    (2.0 * s).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::Domain;
    use crate::grid::{CellGrid, NeighbourList};
    use crate::vecn::norm;
    use rand::{Rng, SeedableRng};

    /// A block of lattice points of spacing l0, optionally jittered by ±jitter·l0.
    fn lattice<const D: usize>(n: usize, l0: f64, jitter: f64, seed: u64) -> Vec<Vector<D>> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let total = n.pow(D as u32);
        (0..total)
            .map(|mut c| {
                let mut x = [0.0; D];
                for v in x.iter_mut() {
                    *v = (c % n) as f64 * l0 + jitter * l0 * (2.0 * rng.gen::<f64>() - 1.0);
                    c /= n;
                }
                x
            })
            .collect()
    }

    struct Setup<const D: usize> {
        pos: Vec<Vector<D>>,
        dom: Domain<D>,
        nl: NeighbourList,
        c: LatticeConstants,
        centre: Vec<usize>,
    }

    fn setup<const D: usize>(jitter: f64) -> Setup<D> {
        setup_re::<D>(jitter, 2.1)
    }

    fn setup_re<const D: usize>(jitter: f64, re_lap: f64) -> Setup<D> {
        let l0 = 0.01;
        let n = if D == 2 { 21 } else { 11 };
        let pos = lattice::<D>(n, l0, jitter, 3);
        let c = LatticeConstants::new::<D>(l0, 2.1 * l0, re_lap * l0);
        let dom = Domain::new([-l0; D], [n as f64 * l0; D]);
        let grid = CellGrid::build(&pos, &dom, c.re_lap);
        let nl = NeighbourList::build(&pos, &dom, &grid, c.re_lap);
        let mid = (n - 1) as f64 * l0 / 2.0;
        let centre = (0..pos.len())
            .filter(|&i| {
                let mut d = pos[i];
                for v in d.iter_mut() {
                    *v -= mid;
                }
                d.iter().all(|v| v.abs() < mid - 3.5 * l0)
            })
            .collect();
        Setup {
            pos,
            dom,
            nl,
            c,
            centre,
        }
    }

    fn grad_error<const D: usize>(s: &Setup<D>) -> f64 {
        let st = Stencil {
            pos: &s.pos,
            nl: &s.nl,
            domain: &s.dom,
            consts: &s.c,
            skin: 0.0,
        };
        let a: Vector<D> = std::array::from_fn(|k| 1.0 + k as f64);
        let phi: Vec<f64> = s.pos.iter().map(|x| crate::vecn::dot(&a, x)).collect();
        let corr = correction_matrices(&st, |_| true);
        let g = gradient(&st, &phi, &corr, |_| true, |i| phi[i], |_| true);
        s.centre
            .iter()
            .map(|&i| norm(&crate::vecn::sub(&g[i], &a)) / norm(&a))
            .fold(0.0, f64::max)
    }

    fn lap_error<const D: usize>(s: &Setup<D>, kind: LaplacianKind) -> f64 {
        let st = Stencil {
            pos: &s.pos,
            nl: &s.nl,
            domain: &s.dom,
            consts: &s.c,
            skin: 0.0,
        };
        // φ = |x|² → ∇²φ = 2D.
        let phi: Vec<f64> = s.pos.iter().map(norm2).collect();
        let coef = LaplacianCoef::new::<D>(kind, &s.c);
        let l = laplacian(&st, &phi, &coef, |_| true);
        let exact = 2.0 * D as f64;
        // RMS relative error over the interior.
        let se: f64 = s.centre.iter().map(|&i| (l[i] - exact).powi(2)).sum();
        (se / s.centre.len() as f64).sqrt() / exact
    }

    #[test]
    fn perfect_lattice_gradient_and_laplacian_are_exact() {
        let s2 = setup::<2>(0.0);
        assert!(grad_error(&s2) < 1e-10);
        assert!(lap_error(&s2, LaplacianKind::Standard) < 1e-10);
        assert!(lap_error(&s2, LaplacianKind::HigherOrder) < 1e-10);
        let s3 = setup::<3>(0.0);
        assert!(grad_error(&s3) < 1e-10);
        assert!(lap_error(&s3, LaplacianKind::Standard) < 1e-10);
        assert!(lap_error(&s3, LaplacianKind::HigherOrder) < 1e-10);
    }

    #[test]
    fn jittered_lattice_corrected_gradient_is_exact() {
        for s_cor in [grad_error(&setup::<2>(0.1)), grad_error(&setup::<3>(0.1))] {
            assert!(s_cor < 1e-10, "corrected gradient error {s_cor}");
        }
    }

    #[test]
    fn jittered_lattice_laplacian_error_is_bounded() {
        // ±10 % jitter, RMS relative error of ∇²|x|² over the interior. The MPS
        // Laplacians are not consistent on disordered particles; these bounds record the
        // measured values (docs/validation.md) so that a regression shows.
        let cases = [
            (2, 2.1, LaplacianKind::Standard, 0.80),
            (2, 3.1, LaplacianKind::Standard, 0.30),
            (2, 2.1, LaplacianKind::HigherOrder, 1.60),
            (2, 3.1, LaplacianKind::HigherOrder, 0.85),
            (3, 2.1, LaplacianKind::Standard, 0.25),
            (3, 2.1, LaplacianKind::HigherOrder, 0.30),
        ];
        for (d, re, kind, bound) in cases {
            let e = if d == 2 {
                lap_error(&setup_re::<2>(0.1, re), kind)
            } else {
                lap_error(&setup_re::<3>(0.1, re), kind)
            };
            eprintln!("laplacian {kind:?} {d}D re={re}: jitter 0.1 rms error {e:.4}");
            assert!(e < bound, "{kind:?} {d}D re {re}: {e}");
        }
        // Perfect lattice at 3.1 too.
        assert!(lap_error(&setup_re::<2>(0.0, 3.1), LaplacianKind::HigherOrder) < 1e-10);
    }

    #[test]
    fn fused_gradients_equal_the_two_pass_ones_bit_for_bit() {
        let s = setup::<3>(0.15);
        let st = Stencil {
            pos: &s.pos,
            nl: &s.nl,
            domain: &s.dom,
            consts: &s.c,
            skin: 0.0,
        };
        let phi: Vec<f64> = s
            .pos
            .iter()
            .map(|x| (40.0 * x[0]).sin() + x[1] * x[2])
            .collect();
        let u: Vec<Vector<3>> = s
            .pos
            .iter()
            .map(|x| [x[1] * x[1], -x[0], x[2].cos()])
            .collect();
        // Some neighbours left out and some particles inactive, as walls and dummies are.
        let include = |j: usize| j % 7 != 3;
        let active = |i: usize| i % 5 != 1;
        let reference = |i: usize| phi[i] - 0.1;
        let corr = correction_matrices_for(&st, include, active);
        let two = gradient(&st, &phi, &corr, include, reference, active);
        let one = corrected_gradient(&st, &phi, include, reference, active);
        assert_eq!(one, two);
        let uf = |_: usize, j: usize| u[j];
        let two = velocity_gradient(&st, uf, &corr, include, active);
        let one = corrected_velocity_gradient(&st, uf, include, active);
        assert_eq!(one, two);
        assert!(one.iter().flatten().flatten().any(|&v| v != 0.0));
    }

    #[test]
    fn shear_rate_of_simple_shear() {
        // u = (γ y, 0): G = [[0, γ], [0, 0]], γ̇ = γ.
        let g = [[0.0, 3.0], [0.0, 0.0]];
        assert!((shear_rate::<2>(&g) - 3.0).abs() < 1e-12);
    }
}
