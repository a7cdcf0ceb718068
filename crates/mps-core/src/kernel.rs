//! MPS weight function and the lattice constants n0, λ derived from it.
//!
//! w(r) = re/r − 1 for 0 < r < re, else 0 (Koshizuka & Oka 1996). The constants are
//! measured on the perfect initial lattice (square in 2-D, cubic in 3-D) of spacing l0,
//! exactly as the particles are laid out, so that a fully surrounded particle of the
//! initial state has number density n0.

use crate::vecn::Vector;

/// Smallest distance used in weights, as a fraction of l0 (guards coincident particles).
pub const MIN_DISTANCE_FRACTION: f64 = 1e-3;

/// The standard MPS weight w(r) = re/r − 1 (0 outside re).
#[inline]
pub fn weight(r: f64, re: f64) -> f64 {
    if r >= re || r <= 0.0 {
        0.0
    } else {
        re / r - 1.0
    }
}

/// Kernel used in the higher-order (Khayyer–Gotoh type) Laplacian: K(r) = re/r³.
///
/// Khayyer & Gotoh (2010) obtain (3 − d)·re/r³ by taking the divergence of the MPS
/// gradient with w = re/r − 1; the d-dependent prefactor vanishes in 3-D, so we use the
/// kernel shape re/r³ in both dimensions and normalise it on the lattice
/// ([`LatticeConstants::hl_norm`]) so that it is exact for quadratic fields on the
/// perfect lattice. The lower bound on r keeps the steeper kernel finite.
#[inline]
pub fn hl_kernel(r: f64, re: f64, l0: f64) -> f64 {
    if r >= re || r <= 0.0 {
        0.0
    } else {
        let rr = r.max(0.5 * l0);
        re / (rr * rr * rr)
    }
}

/// Constants measured on the initial lattice.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LatticeConstants {
    /// Particle spacing l0 (m).
    pub l0: f64,
    /// Effective radius for number density and gradient (m).
    pub re_nd: f64,
    /// Effective radius for the Laplacian (m).
    pub re_lap: f64,
    /// Reference number density with re_nd: n0 = Σ w(r_ij, re_nd).
    pub n0: f64,
    /// Reference number density with re_lap: Σ w(r_ij, re_lap).
    pub n0_lap: f64,
    /// λ = Σ r² w(r, re_lap) / Σ w(r, re_lap) (m²), Koshizuka's Laplacian constant.
    pub lambda: f64,
    /// Number of lattice neighbours within re_nd.
    pub neighbours_nd: usize,
    /// Coefficient 2d/Σ K(r) r² of the higher-order Laplacian (1/m² per unit K·m²).
    pub hl_norm: f64,
}

impl LatticeConstants {
    /// Measure the constants on a perfect lattice of spacing `l0` in `D` dimensions.
    pub fn new<const D: usize>(l0: f64, re_nd: f64, re_lap: f64) -> Self {
        let reach = (re_nd.max(re_lap) / l0).ceil() as i64 + 1;
        let mut n0 = 0.0;
        let mut n0_lap = 0.0;
        let mut r2w = 0.0;
        let mut kr2 = 0.0;
        let mut count = 0;
        let mut idx = [0i64; D];
        for k in 0..D {
            idx[k] = -reach;
        }
        loop {
            let mut x: Vector<D> = [0.0; D];
            for k in 0..D {
                x[k] = idx[k] as f64 * l0;
            }
            let r = crate::vecn::norm(&x);
            if r > 0.0 {
                let w = weight(r, re_nd);
                if w > 0.0 {
                    n0 += w;
                    count += 1;
                }
                let wl = weight(r, re_lap);
                n0_lap += wl;
                r2w += r * r * wl;
                kr2 += hl_kernel(r, re_lap, l0) * r * r;
            }
            // odometer increment
            let mut k = 0;
            loop {
                if k == D {
                    let lambda = r2w / n0_lap;
                    return Self {
                        l0,
                        re_nd,
                        re_lap,
                        n0,
                        n0_lap,
                        lambda,
                        neighbours_nd: count,
                        hl_norm: 2.0 * D as f64 / kr2,
                    };
                }
                idx[k] += 1;
                if idx[k] > reach {
                    idx[k] = -reach;
                    k += 1;
                } else {
                    break;
                }
            }
        }
    }

    /// Coefficient of Koshizuka's standard Laplacian, 2d/(λ n0_lap).
    pub fn std_lap_norm<const D: usize>(&self) -> f64 {
        2.0 * D as f64 / (self.lambda * self.n0_lap)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn n0_and_lambda_on_square_lattice() {
        // Hand count for re = 2.1 l0 in 2-D: 4 at 1, 4 at sqrt2, 4 at 2.
        let c = LatticeConstants::new::<2>(1.0, 2.1, 2.1);
        let expect = 4.0 * (2.1 - 1.0) + 4.0 * (2.1 / 2f64.sqrt() - 1.0) + 4.0 * (2.1 / 2.0 - 1.0);
        assert!((c.n0 - expect).abs() < 1e-12);
        assert_eq!(c.neighbours_nd, 12);
        // λ is scale-covariant: λ(l0) = l0² λ(1).
        let c2 = LatticeConstants::new::<2>(0.01, 0.021, 0.021);
        assert!((c2.lambda / 1e-4 - c.lambda).abs() < 1e-9);
        let c3 = LatticeConstants::new::<3>(1.0, 2.1, 2.1);
        assert_eq!(c3.neighbours_nd, 32);
    }
}
