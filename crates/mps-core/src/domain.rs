//! The computational box: bounds that particles may not leave, and an optional periodic axis.

use crate::vecn::Vector;
use serde::{Deserialize, Serialize};

/// Axis-aligned computational domain.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Domain<const D: usize> {
    /// Lower corner (m). A particle below it has escaped (except along the periodic axis).
    #[serde(with = "vec_serde")]
    pub min: Vector<D>,
    /// Upper corner (m).
    #[serde(with = "vec_serde")]
    pub max: Vector<D>,
    /// Axis that is periodic with period `max[a] − min[a]`, if any.
    pub periodic: Option<usize>,
}

mod vec_serde {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};
    pub fn serialize<S: Serializer, const D: usize>(v: &[f64; D], s: S) -> Result<S::Ok, S::Error> {
        v.as_slice().serialize(s)
    }
    pub fn deserialize<'de, De: Deserializer<'de>, const D: usize>(
        d: De,
    ) -> Result<[f64; D], De::Error> {
        let v = Vec::<f64>::deserialize(d)?;
        v.try_into()
            .map_err(|_| serde::de::Error::custom(format!("expected {D} components")))
    }
}

impl<const D: usize> Domain<D> {
    /// Non-periodic box.
    pub fn new(min: Vector<D>, max: Vector<D>) -> Self {
        Self {
            min,
            max,
            periodic: None,
        }
    }

    /// Box periodic along `axis`.
    pub fn with_periodic(mut self, axis: usize) -> Self {
        assert!(axis < D);
        self.periodic = Some(axis);
        self
    }

    /// Extent along axis `k` (m).
    pub fn extent(&self, k: usize) -> f64 {
        self.max[k] - self.min[k]
    }

    /// Displacement x_j − x_i with the minimum-image convention on the periodic axis.
    #[inline]
    pub fn delta(&self, xi: &Vector<D>, xj: &Vector<D>) -> Vector<D> {
        let mut d = [0.0; D];
        for k in 0..D {
            d[k] = xj[k] - xi[k];
        }
        if let Some(a) = self.periodic {
            let l = self.max[a] - self.min[a];
            if d[a] > 0.5 * l {
                d[a] -= l;
            } else if d[a] < -0.5 * l {
                d[a] += l;
            }
        }
        d
    }

    /// Wrap a position back into the box along the periodic axis.
    #[inline]
    pub fn wrap(&self, x: &mut Vector<D>) {
        if let Some(a) = self.periodic {
            let l = self.max[a] - self.min[a];
            while x[a] >= self.max[a] {
                x[a] -= l;
            }
            while x[a] < self.min[a] {
                x[a] += l;
            }
        }
    }

    /// True if `x` lies inside the box (the periodic axis always counts as inside).
    #[inline]
    pub fn contains(&self, x: &Vector<D>) -> bool {
        (0..D).all(|k| Some(k) == self.periodic || (x[k] >= self.min[k] && x[k] <= self.max[k]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn minimum_image_and_wrap() {
        let d = Domain::new([0.0, 0.0], [1.0, 1.0]).with_periodic(0);
        let dx = d.delta(&[0.05, 0.5], &[0.95, 0.5]);
        assert!((dx[0] + 0.1).abs() < 1e-12);
        let mut x = [1.02, 0.3];
        d.wrap(&mut x);
        assert!((x[0] - 0.02).abs() < 1e-12);
        assert!(d.contains(&[5.0, 0.5]));
        assert!(!d.contains(&[0.5, 1.5]));
    }
}
