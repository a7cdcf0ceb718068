//! Small fixed-size vector helpers on `[f64; D]`, so 2D and 3D share one source.

/// A point or vector in `D` dimensions (metres, m/s, ... — SI throughout).
pub type Vector<const D: usize> = [f64; D];

/// Zero vector.
#[inline]
pub fn zero<const D: usize>() -> Vector<D> {
    [0.0; D]
}

/// a − b.
#[inline]
pub fn sub<const D: usize>(a: &Vector<D>, b: &Vector<D>) -> Vector<D> {
    let mut r = [0.0; D];
    for k in 0..D {
        r[k] = a[k] - b[k];
    }
    r
}

/// a + b.
#[inline]
pub fn add<const D: usize>(a: &Vector<D>, b: &Vector<D>) -> Vector<D> {
    let mut r = [0.0; D];
    for k in 0..D {
        r[k] = a[k] + b[k];
    }
    r
}

/// s · a.
#[inline]
pub fn scale<const D: usize>(a: &Vector<D>, s: f64) -> Vector<D> {
    let mut r = [0.0; D];
    for k in 0..D {
        r[k] = a[k] * s;
    }
    r
}

/// a · b.
#[inline]
pub fn dot<const D: usize>(a: &Vector<D>, b: &Vector<D>) -> f64 {
    let mut s = 0.0;
    for k in 0..D {
        s += a[k] * b[k];
    }
    s
}

/// |a|².
#[inline]
pub fn norm2<const D: usize>(a: &Vector<D>) -> f64 {
    dot(a, a)
}

/// |a|.
#[inline]
pub fn norm<const D: usize>(a: &Vector<D>) -> f64 {
    norm2(a).sqrt()
}

/// A `D × D` matrix stored row-major.
pub type Matrix<const D: usize> = [[f64; D]; D];

/// Inverse of a 2×2 or 3×3 matrix; `None` if (nearly) singular relative to its scale.
pub fn invert<const D: usize>(m: &Matrix<D>) -> Option<Matrix<D>> {
    let scale = m.iter().flatten().fold(0.0f64, |a, &b| a.max(b.abs()));
    if scale == 0.0 || !scale.is_finite() {
        return None;
    }
    let mut r = [[0.0; D]; D];
    match D {
        1 => {
            r[0][0] = 1.0 / m[0][0];
        }
        2 => {
            let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
            if det.abs() < 1e-6 * scale * scale {
                return None;
            }
            r[0][0] = m[1][1] / det;
            r[0][1] = -m[0][1] / det;
            r[1][0] = -m[1][0] / det;
            r[1][1] = m[0][0] / det;
        }
        3 => {
            let c00 = m[1][1] * m[2][2] - m[1][2] * m[2][1];
            let c01 = m[1][2] * m[2][0] - m[1][0] * m[2][2];
            let c02 = m[1][0] * m[2][1] - m[1][1] * m[2][0];
            let det = m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02;
            if det.abs() < 1e-9 * scale * scale * scale {
                return None;
            }
            let inv = 1.0 / det;
            r[0][0] = c00 * inv;
            r[1][0] = c01 * inv;
            r[2][0] = c02 * inv;
            r[0][1] = (m[0][2] * m[2][1] - m[0][1] * m[2][2]) * inv;
            r[1][1] = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) * inv;
            r[2][1] = (m[0][1] * m[2][0] - m[0][0] * m[2][1]) * inv;
            r[0][2] = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) * inv;
            r[1][2] = (m[0][2] * m[1][0] - m[0][0] * m[1][2]) * inv;
            r[2][2] = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) * inv;
        }
        _ => return None,
    }
    Some(r)
}

/// m · v.
#[inline]
pub fn mat_vec<const D: usize>(m: &Matrix<D>, v: &Vector<D>) -> Vector<D> {
    let mut r = [0.0; D];
    for a in 0..D {
        for b in 0..D {
            r[a] += m[a][b] * v[b];
        }
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_3x3_times_matrix_is_identity() {
        let m = [[2.0, 1.0, 0.5], [0.3, 3.0, 0.2], [0.1, 0.4, 1.5]];
        let inv = invert(&m).unwrap();
        for i in 0..3 {
            for j in 0..3 {
                let s: f64 = (0..3).map(|k| m[i][k] * inv[k][j]).sum();
                assert!((s - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12);
            }
        }
        assert!(invert(&[[1.0, 2.0], [2.0, 4.0]]).is_none());
    }
}
