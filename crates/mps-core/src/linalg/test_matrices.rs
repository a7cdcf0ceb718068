//! Test matrices of the linear-algebra unit tests.

use super::csr::CsrMatrix;

/// The 5-point Laplacian on nx × ny points (4 + `shift(row)` on the diagonal, −1 to
/// each neighbour: SPD), and the points' positions (unit spacing).
pub(crate) fn lap2d(
    nx: usize,
    ny: usize,
    shift: impl Fn(usize) -> f64 + Sync,
) -> (CsrMatrix, Vec<[f64; 2]>) {
    let a = CsrMatrix::from_rows(nx * ny, |k, row| {
        let (i, j) = (k % nx, k / nx);
        if j > 0 {
            row.push(((k - nx) as u32, -1.0));
        }
        if i > 0 {
            row.push(((k - 1) as u32, -1.0));
        }
        row.push((k as u32, 4.0 + shift(k)));
        if i + 1 < nx {
            row.push(((k + 1) as u32, -1.0));
        }
        if j + 1 < ny {
            row.push(((k + nx) as u32, -1.0));
        }
    });
    let pos = (0..nx * ny)
        .map(|k| [(k % nx) as f64, (k / nx) as f64])
        .collect();
    (a, pos)
}
