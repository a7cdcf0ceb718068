//! Moment-corrected pair coefficients of the viscous stress operator.
//!
//! The projected pair sum Σ_j c w_ij ((u_j − u_i)·e_ij) e_ij of
//! [`crate::viscous_stress`] responds to a quadratic field through the fourth moment
//! ½ Σ_j c w r² e⊗e⊗e⊗e, which must equal I4 = δ_ab δ_kl + δ_ak δ_bl + δ_al δ_bk for the
//! operator to be ∇²u + 2∇(∇·u). With the lattice constant c = (d+2)·2d/(λ n0) that holds
//! only for an isotropic neighbourhood, and a square or cubic lattice is not isotropic
//! in its fourth moment: at re = 2.1 l0, Σ w r² e_x⁴ / Σ w r² e_x² e_y² is 3.68 (2-D) and
//! 3.32 (3-D) against 3, so shear along the lattice axes is 14.5 % (2-D) too soft and
//! extension along them as much too stiff. A Bingham film 5 particles thick, sheared
//! along the rows, then runs 11 % off the exact profile (6.6 % with the Laplacian).
//!
//! The correction replaces the constant c by a direction-dependent quartic
//! c_i(e) = Σ_{|α|=4} a_α e^α, its coefficients chosen so that the fourth moment is I4
//! on particle i's current neighbourhood:
//!
//!   ½ Σ_j w_ij r_ij² c_i(e_ij) e_ij^β = I4_β  for every monomial β of degree 4
//!
//! (a 5 × 5 system in 2-D, 15 × 15 in 3-D, eighth moments of the neighbourhood). On an
//! isotropic neighbourhood c_i(e) ≡ c. The pair coefficient is the symmetric mean
//! ½ (c_i(e) + c_j(e)), so the matrix stays symmetric; where the fit strays from c by
//! more than [`MAX_DEVIATION`] at one of the particle's pair directions (incomplete
//! neighbourhoods: free surface, corners), the particle keeps c. Every accepted pair
//! coefficient is thus positive and the matrix stays positive definite. On the square
//! lattice the fit is c_i(e)/c = 0.87 along the axes and 1.17 along the diagonals.

use crate::kernel::weight;
use crate::operators::{Stencil, MIN_LEN};
use crate::vecn::Vector;
use rayon::prelude::*;

/// Largest |c_i(e_ij)/c − 1| accepted at a pair direction; beyond it the particle keeps c.
pub const MAX_DEVIATION: f64 = 0.5;

/// Most monomials of degree 4 (3-D: 15).
const MAX_TERMS: usize = 15;

/// Most monomials of degree 8 (3-D: 45).
const MAX_TERMS8: usize = 45;

/// Coefficients a_α of one particle's quartic c_i(e), in [`monomials`] order.
pub type Quartic = [f64; MAX_TERMS];

/// The exponent vectors α (|α| = 4) of the monomials of degree 4 in D variables.
pub fn monomials<const D: usize>() -> Vec<[u8; D]> {
    monomials_of_degree(4)
}

/// The exponent vectors α with |α| = `deg` in D variables, the first exponent largest
/// first.
fn monomials_of_degree<const D: usize>(deg: u8) -> Vec<[u8; D]> {
    let mut out = Vec::new();
    let mut a = [0u8; D];
    fill(&mut out, &mut a, 0, deg);
    out
}

fn fill<const D: usize>(out: &mut Vec<[u8; D]>, a: &mut [u8; D], k: usize, left: u8) {
    if k == D - 1 {
        a[k] = left;
        out.push(*a);
        return;
    }
    for v in (0..=left).rev() {
        a[k] = v;
        fill(out, a, k + 1, left - v);
    }
}

/// The monomials of the quartics (degree 4) and of their products (degree 8), evaluated
/// at a direction from per-axis power tables: e^α = Π_k e_k^α_k is D − 1 products of
/// table entries instead of |α| multiplications in loops.
#[derive(Clone, Debug)]
pub struct Basis<const D: usize> {
    mono: Vec<[u8; D]>,
    mono8: Vec<[u8; D]>,
    /// Index in `mono8` of e^(α_p + α_q), row-major over the degree-4 monomials.
    product: Vec<u8>,
    /// For each degree-8 monomial, one pair (p, q) of degree-4 monomials with
    /// α_p + α_q its exponent.
    split8: Vec<(u8, u8)>,
}

impl<const D: usize> Default for Basis<D> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const D: usize> Basis<D> {
    /// The bases of D variables.
    pub fn new() -> Self {
        let mono = monomials_of_degree::<D>(4);
        let mono8 = monomials_of_degree::<D>(8);
        let product = mono
            .iter()
            .flat_map(|a| {
                let mono8 = &mono8;
                mono.iter().map(move |b| {
                    let s: [u8; D] = std::array::from_fn(|k| a[k] + b[k]);
                    mono8.iter().position(|m| *m == s).expect("degree 8") as u8
                })
            })
            .collect::<Vec<u8>>();
        let n = mono.len();
        let split8 = (0..mono8.len())
            .map(|t| {
                let k = product
                    .iter()
                    .position(|&s| s as usize == t)
                    .expect("a split");
                ((k / n) as u8, (k % n) as u8)
            })
            .collect();
        Self {
            mono,
            mono8,
            product,
            split8,
        }
    }

    /// Number of degree-4 monomials (2-D: 5, 3-D: 15).
    pub fn len(&self) -> usize {
        self.mono.len()
    }

    /// Whether the basis is empty (never: D ≥ 1).
    pub fn is_empty(&self) -> bool {
        self.mono.is_empty()
    }

    /// The degree-4 monomials e^α at `e` (the first [`len`](Self::len) entries).
    #[inline]
    pub fn values(&self, e: &Vector<D>) -> Quartic {
        let p = powers::<D, 5>(e);
        let mut v = [0.0; MAX_TERMS];
        for (t, a) in self.mono.iter().enumerate() {
            v[t] = (1..D).fold(p[0][a[0] as usize], |acc, k| acc * p[k][a[k] as usize]);
        }
        v
    }

    /// The degree-8 monomials from the degree-4 values `v4` of one direction: one product
    /// each.
    #[inline]
    fn values8(&self, v4: &Quartic) -> [f64; MAX_TERMS8] {
        let mut v = [0.0; MAX_TERMS8];
        for (t, &(p, q)) in self.split8.iter().enumerate() {
            v[t] = v4[p as usize] * v4[q as usize];
        }
        v
    }

    /// c(e) = Σ_α q_α e^α from the monomial values `v` of [`values`](Self::values).
    #[inline]
    pub fn eval(&self, q: &Quartic, v: &Quartic) -> f64 {
        let mut c = 0.0;
        for t in 0..self.mono.len() {
            c += q[t] * v[t];
        }
        c
    }
}

/// e_k^0 ..= e_k^(N−1) for each axis k.
#[inline]
fn powers<const D: usize, const N: usize>(e: &Vector<D>) -> [[f64; N]; D] {
    std::array::from_fn(|k| {
        let mut p = [1.0; N];
        for m in 1..N {
            p[m] = p[m - 1] * e[k];
        }
        p
    })
}

/// The coefficient of e^α in (e·e)² = (Σ e_k²)²: 2!/Π (α_k/2)! for even α, else 0.
fn multinomial<const D: usize>(alpha: &[u8; D]) -> f64 {
    if alpha.iter().any(|&k| k % 2 == 1) {
        return 0.0;
    }
    let f = |n: u8| (1..=n as u32).product::<u32>() as f64;
    2.0 / alpha.iter().map(|&k| f(k / 2)).product::<f64>()
}

/// I4 for the index multiset α: (δδ + δδ + δδ) with indices a b k l drawn from α.
fn iso4<const D: usize>(alpha: &[u8; D]) -> f64 {
    let mut idx = Vec::with_capacity(4);
    for (k, &n) in alpha.iter().enumerate() {
        for _ in 0..n {
            idx.push(k);
        }
    }
    let d = |x: usize, y: usize| if idx[x] == idx[y] { 1.0 } else { 0.0 };
    d(0, 1) * d(2, 3) + d(0, 2) * d(1, 3) + d(0, 3) * d(1, 2)
}

/// The isotropic quartic c (e·e)² of constant `c`.
pub fn isotropic<const D: usize>(c: f64) -> Quartic {
    let mut q = [0.0; MAX_TERMS];
    for (t, alpha) in monomials::<D>().iter().enumerate() {
        q[t] = c * multinomial(alpha);
    }
    q
}

/// The quartic of every particle with `active(i)`, over the neighbours with `include(j)`
/// within `re`; `c` is the lattice constant (d+2)·2d/(λ n0). Inactive particles and
/// rejected fits get the isotropic quartic of c.
pub fn quartics<const D: usize>(
    st: &Stencil<D>,
    re: f64,
    c: f64,
    include: impl Fn(usize) -> bool + Sync,
    active: impl Fn(usize) -> bool + Sync,
) -> Vec<Quartic> {
    quartics_mirrored(st, re, c, include, active, None, |_| false)
}

/// [`quartics`] with the mirror images ([`crate::mirror`]) of the neighbours with
/// `imaged(j)`, and of i itself, in each neighbourhood: the neighbourhood the stress
/// operator's pairs see at a symmetry plane.
pub(crate) fn quartics_mirrored<const D: usize>(
    st: &Stencil<D>,
    re: f64,
    c: f64,
    include: impl Fn(usize) -> bool + Sync,
    active: impl Fn(usize) -> bool + Sync,
    images: Option<&crate::mirror::Reflections<D>>,
    imaged: impl Fn(usize) -> bool + Sync,
) -> Vec<Quartic> {
    let basis = Basis::<D>::new();
    let (n, n8) = (basis.mono.len(), basis.mono8.len());
    let iso = isotropic::<D>(c);
    let rhs: Vec<f64> = basis.mono.iter().map(iso4).collect();
    let iso_q = isotropic::<D>(1.0);
    let rhs_iso: f64 = (0..n).map(|t| rhs[t] * iso_q[t]).sum();
    (0..st.len())
        .into_par_iter()
        .with_min_len(MIN_LEN)
        .map_init(Vec::new, |dirs: &mut Vec<Quartic>, i| {
            if !active(i) {
                return iso;
            }
            // The moment matrix ½ Σ w r² e^(α_p + α_q), from the eighth moments; the
            // pair directions' quartic monomials are kept for the acceptance check.
            dirs.clear();
            let mut m8 = [0.0; MAX_TERMS8];
            let mut add = |x: &Vector<D>, r: f64, dirs: &mut Vec<Quartic>| {
                let e: Vector<D> = std::array::from_fn(|k| x[k] / r);
                let f = 0.5 * weight(r, re) * r * r;
                let v4 = basis.values(&e);
                let v = basis.values8(&v4);
                for t in 0..n8 {
                    m8[t] += f * v[t];
                }
                dirs.push(v4);
            };
            let rmin = crate::kernel::MIN_DISTANCE_FRACTION * st.consts.l0;
            let near = images.filter(|refl| refl.near(&st.pos[i], re));
            let image_of = |j: usize, add: &mut dyn FnMut(&Vector<D>, f64)| {
                if let Some(refl) = near {
                    refl.images(&st.pos[i], &st.pos[j], |_, d| {
                        let r = d.iter().map(|v| v * v).sum::<f64>().sqrt();
                        if r < re && r > rmin {
                            add(&d, r);
                        }
                    });
                }
            };
            st.pairs(i, re, |j, x, r| {
                if include(j) {
                    add(x, r, dirs);
                }
                if imaged(j) {
                    image_of(j, &mut |d, r| add(d, r, dirs));
                }
            });
            image_of(i, &mut |d, r| add(d, r, dirs));
            let mut m = [[0.0; MAX_TERMS]; MAX_TERMS];
            for p in 0..n {
                for q in 0..n {
                    m[p][q] = m8[basis.product[p * n + q] as usize];
                }
            }
            let mut b = [0.0; MAX_TERMS];
            b[..n].copy_from_slice(&rhs);
            // A lattice's pair directions leave some quartics unseen (the square
            // lattice's directions kπ/4 do not see sin 4θ): a Tikhonov term of relative
            // size 1e-6 toward the isotropic quartic fixes those, and only those.
            let eps = 1e-6 * (0..n).map(|p| m[p][p]).sum::<f64>() / n as f64;
            let scale: f64 = rhs_iso
                / (0..n)
                    .map(|p| (0..n).map(|q| iso_q[p] * m[p][q] * iso_q[q]).sum::<f64>())
                    .sum::<f64>();
            for p in 0..n {
                m[p][p] += eps;
                b[p] += eps * scale * iso_q[p];
            }
            match solve_spd(&mut m, &b, n) {
                Some(a) if within(dirs, &a, &basis, c) => a,
                _ => iso,
            }
        })
        .collect()
}

/// Cholesky solve of the symmetric positive definite leading n × n block of `a` (its
/// lower triangle is overwritten by the factor); None if a pivot is not positive beyond
/// round-off (1e-12 of the largest diagonal entry). The moment matrix is a Gram matrix
/// plus the Tikhonov term, so it is SPD: half the flops of an elimination, no pivoting.
fn solve_spd<const N: usize>(a: &mut [[f64; N]; N], b: &[f64; N], n: usize) -> Option<[f64; N]> {
    let scale = (0..n).map(|k| a[k][k]).fold(0.0, f64::max);
    for k in 0..n {
        let d = a[k][k] - (0..k).map(|c| a[k][c] * a[k][c]).sum::<f64>();
        if d.is_nan() || d <= 1e-12 * scale {
            return None;
        }
        let l = d.sqrt();
        a[k][k] = l;
        for r in k + 1..n {
            let s = a[r][k] - (0..k).map(|c| a[r][c] * a[k][c]).sum::<f64>();
            a[r][k] = s / l;
        }
    }
    let mut x = [0.0; N];
    for k in 0..n {
        x[k] = (b[k] - (0..k).map(|c| a[k][c] * x[c]).sum::<f64>()) / a[k][k];
    }
    for k in (0..n).rev() {
        x[k] = (x[k] - (k + 1..n).map(|r| a[r][k] * x[r]).sum::<f64>()) / a[k][k];
    }
    Some(x)
}

/// Whether c_i(e_ij)/c lies within 1 ± [`MAX_DEVIATION`] at every included neighbour
/// direction, given by its quartic monomials `dirs` (so every pair coefficient
/// ½ (c_i + c_j) of i is positive: c is even in e).
fn within<const D: usize>(dirs: &[Quartic], a: &Quartic, basis: &Basis<D>, c: f64) -> bool {
    dirs.iter()
        .all(|v| (basis.eval(a, v) / c - 1.0).abs() <= MAX_DEVIATION)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::operators::Stencil;

    #[test]
    fn monomials_of_degree_four() {
        assert_eq!(monomials::<2>().len(), 5);
        assert_eq!(monomials::<3>().len(), 15);
        // (e·e)² = 1 on unit vectors.
        let q = isotropic::<3>(2.5);
        let e = [0.36, 0.48, 0.8];
        let basis = Basis::<3>::new();
        assert!((basis.eval(&q, &basis.values(&e)) - 2.5).abs() < 1e-12);
        // e^(α_p + α_q) = e^α_p e^α_q.
        let v4 = basis.values(&e);
        let v8 = basis.values8(&v4);
        for p in 0..15 {
            for q in 0..15 {
                let s = v8[basis.product[p * 15 + q] as usize];
                assert!((s - v4[p] * v4[q]).abs() < 1e-15, "{p} {q}");
            }
        }
        assert_eq!(Basis::<2>::new().mono8.len(), 9);
        assert_eq!(iso4(&[4u8, 0, 0]), 3.0);
        assert_eq!(iso4(&[2u8, 2, 0]), 1.0);
        assert_eq!(iso4(&[2u8, 1, 1]), 0.0);
    }

    #[test]
    fn the_spd_solve_matches_the_elimination() {
        // A 15 × 15 Gram matrix of random-ish vectors plus a ridge.
        let mut a = [[0.0; MAX_TERMS]; MAX_TERMS];
        for p in 0..15 {
            for q in 0..15 {
                a[p][q] = (0..20)
                    .map(|t| ((p * 7 + t * 3) as f64).sin() * ((q * 7 + t * 3) as f64).sin())
                    .sum::<f64>()
                    + if p == q { 0.1 } else { 0.0 };
            }
        }
        let b: [f64; MAX_TERMS] = std::array::from_fn(|k| (k as f64).cos());
        let x = solve_spd(&mut a.clone(), &b, 15).unwrap();
        let y = crate::moment_laplacian::solve_small(&mut a.clone(), &mut b.clone(), 15).unwrap();
        for k in 0..15 {
            assert!((x[k] - y[k]).abs() < 1e-10 * y[k].abs().max(1.0), "{k}");
        }
        // Not positive definite: refused.
        let mut neg = a;
        neg[3][3] = -1.0;
        assert!(solve_spd(&mut neg, &b, 15).is_none());
    }

    #[test]
    fn lattice_fit_is_exact_for_quadratic_fields() {
        use crate::domain::Domain;
        use crate::grid::{CellGrid, NeighbourList};
        use crate::kernel::LatticeConstants;
        // 2-D square lattice, the centre particle: the plain constant reads shear along
        // the axes 14.5 % soft (1.709 for ∂²u_x/∂y² = 2), the fit is exact (to the
        // 1e-6 regularisation).
        let l0 = 1.0;
        let pos: Vec<Vector<2>> = (0..49).map(|c| [(c % 7) as f64, (c / 7) as f64]).collect();
        let k = LatticeConstants::new::<2>(l0, 2.1, 2.1);
        let dom = Domain::new([-2.0; 2], [9.0; 2]);
        let grid = CellGrid::build(&pos, &dom, k.re_nd);
        let nl = NeighbourList::build(&pos, &dom, &grid, k.re_nd);
        let st = Stencil {
            pos: &pos,
            nl: &nl,
            domain: &dom,
            consts: &k,
            skin: 0.0,
        };
        let c = 4.0 * k.std_lap_norm::<2>();
        let q = quartics(&st, 2.1, c, |_| true, |i| i == 24);
        let basis = Basis::<2>::new();
        let apply = |u: &dyn Fn(&Vector<2>) -> Vector<2>, corrected: bool| {
            let mut f = [0.0; 2];
            st.pairs(24, 2.1, |j, x, r| {
                let e = [x[0] / r, x[1] / r];
                let cij = if corrected {
                    basis.eval(&q[24], &basis.values(&e))
                } else {
                    c
                };
                let (uj, ui) = (u(&pos[j]), u(&pos[24]));
                let s = (uj[0] - ui[0]) * e[0] + (uj[1] - ui[1]) * e[1];
                for k in 0..2 {
                    f[k] += cij * weight(r, 2.1) * s * e[k];
                }
            });
            f
        };
        let shear = |x: &Vector<2>| [(x[1] - 3.0).powi(2), 0.0];
        let plain = apply(&shear, false);
        assert!((plain[0] - 1.709_098).abs() < 1e-5, "{plain:?}");
        let fit = apply(&shear, true);
        assert!(
            (fit[0] - 2.0).abs() < 1e-5 && fit[1].abs() < 1e-10,
            "{fit:?}"
        );
        // ∂²u_x/∂x² = 2 → ∇²u + 2∇(∇·u) = (6, 0).
        let stretch = |x: &Vector<2>| [(x[0] - 3.0).powi(2), 0.0];
        let fit = apply(&stretch, true);
        assert!(
            (fit[0] - 6.0).abs() < 1e-5 && fit[1].abs() < 1e-10,
            "{fit:?}"
        );
    }
}
