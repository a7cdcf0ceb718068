//! The pair visitor every operator pass runs on: positions, a neighbour list and the
//! domain.

use crate::domain::Domain;
use crate::grid::NeighbourList;
use crate::kernel::{LatticeConstants, MIN_DISTANCE_FRACTION};
use crate::vecn::{norm2, Vector};

/// Positions + neighbour list + domain: everything an operator needs to visit pairs.
#[derive(Clone, Copy)]
pub struct Stencil<'a, const D: usize> {
    /// Particle positions (m).
    pub pos: &'a [Vector<D>],
    /// Neighbours within the largest radius.
    pub nl: &'a NeighbourList,
    /// Domain (for the periodic minimum image).
    pub domain: &'a Domain<D>,
    /// Lattice constants.
    pub consts: &'a LatticeConstants,
    /// How far (m) particles may have moved since the list was built: a query of radius
    /// re uses the inner part of the list if re + skin fits in it.
    pub skin: f64,
}

impl<'a, const D: usize> Stencil<'a, D> {
    /// Visit neighbours j of i closer than `re`: `f(j, x_ij, r)`. The list must have been
    /// built with a radius of at least re + `skin`.
    #[inline]
    pub fn pairs(&self, i: usize, re: f64, mut f: impl FnMut(usize, &Vector<D>, f64)) {
        let xi = &self.pos[i];
        let re2 = re * re;
        let rmin = MIN_DISTANCE_FRACTION * self.consts.l0;
        debug_assert!(
            re + self.skin <= self.nl.radius,
            "pairs beyond the list radius"
        );
        for &j in self.nl.within(i, re + self.skin) {
            let j = j as usize;
            let d = self.domain.delta(xi, &self.pos[j]);
            let r2 = norm2(&d);
            if r2 < re2 {
                f(j, &d, r2.sqrt().max(rmin));
            }
        }
    }

    /// The pairs closer than `re` at these positions as a list of their own, filled
    /// into `out` (storage reused): a stencil on `out` (skin 0) visits exactly the pairs
    /// that [`Stencil::pairs`] with a radius ≤ `re` visits on this one, in the same
    /// order, without the candidates of the skin. Worth it where several operator
    /// passes run on the same positions.
    pub fn tightened<'b>(&self, re: f64, out: &'b mut NeighbourList) -> Stencil<'b, D>
    where
        'a: 'b,
    {
        let re2 = re * re;
        let (pos, domain) = (self.pos, self.domain);
        debug_assert!(re + self.skin <= self.nl.radius);
        out.refill_filtered(self.nl, re, |i, j| {
            norm2(&domain.delta(&pos[i], &pos[j])) < re2
        });
        Stencil {
            nl: out,
            skin: 0.0,
            ..*self
        }
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True if there are no particles.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
}
