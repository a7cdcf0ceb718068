//! Small, dependency-free nonlinear least squares (Levenberg–Marquardt).
//!
//! Made for the handful-of-parameter curve fits of the ageing laws (the paper's
//! Eq. 8 and Eq. 9, linear structural build-up): [`fit_curve`] minimises
//! SSR = Σᵢ (model(xᵢ, p) − yᵢ)² over at most [`MAX_PARAMS`] parameters.
//!
//! * Jacobian by finite differences (central by default, forward on request);
//!   next to a bound the difference is taken one-sided, into the feasible box,
//!   so the model is never evaluated outside the bounds.
//! * Optional box bounds `lower ≤ pⱼ ≤ upper`, enforced by projection (every
//!   trial point is clamped into the box). A parameter that ends on a bound is
//!   flagged in [`FitResult::at_bound`].
//! * Marquardt damping (JᵀJ + λ diag(JᵀJ)) δ = −Jᵀr, λ divided by 10 after an
//!   accepted step and multiplied by 10 after a rejected one.
//! * Standard errors from the covariance s²·(JᵀJ)⁻¹ at the solution with
//!   s² = SSR/(n − p); they are `None` when there are no degrees of freedom
//!   (n ≤ p) or when JᵀJ is singular (a parameter the data do not determine).
//!
//! Dense linear algebra for p ≤ 6 is in [`cholesky_solve`] and
//! [`cholesky_inverse`].

use thiserror::Error;

/// Largest number of parameters [`fit_curve`] accepts.
pub const MAX_PARAMS: usize = 6;

/// How the Jacobian is approximated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Difference {
    /// (f(p + h) − f(p))/h: one extra model evaluation per parameter.
    Forward,
    /// (f(p + h) − f(p − h))/(2h): second order, two evaluations (default).
    #[default]
    Central,
}

/// Options of [`fit_curve`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LsqOptions {
    /// Maximum number of Jacobian evaluations (outer iterations).
    pub max_iterations: usize,
    /// Convergence tolerance, relative: the fit stops when two accepted steps in
    /// a row each change every parameter by less than `tolerance · (|pⱼ| +
    /// tolerance)` or reduce the SSR by less than `tolerance · SSR` (or when no
    /// damped step lowers the SSR any more, or the fit is exact to rounding).
    pub tolerance: f64,
    /// Initial Marquardt damping λ (–).
    pub initial_lambda: f64,
    /// Finite-difference scheme of the Jacobian.
    pub difference: Difference,
    /// Relative finite-difference step h = `relative_step` · |pⱼ| (or
    /// `relative_step` itself when pⱼ = 0).
    pub relative_step: f64,
}

impl Default for LsqOptions {
    fn default() -> Self {
        Self {
            max_iterations: 500,
            tolerance: 1e-12,
            initial_lambda: 1e-3,
            difference: Difference::Central,
            relative_step: 1e-6,
        }
    }
}

/// Result of a least-squares fit.
#[derive(Clone, Debug, PartialEq)]
pub struct FitResult {
    /// Best-fit parameters, in the order of the initial guess.
    pub params: Vec<f64>,
    /// One-sigma standard errors sqrt(diag(s²·(JᵀJ)⁻¹)), s² = SSR/(n − p);
    /// `None` when n ≤ p (no degrees of freedom) or JᵀJ is singular. A
    /// parameter on a bound is treated as fixed there: its entry is NaN and the
    /// others come from JᵀJ restricted to the parameters off their bounds
    /// (s² keeps n − p, the conservative choice).
    pub std_errors: Option<Vec<f64>>,
    /// Sum of squared residuals at the solution (units of y²).
    pub ssr: f64,
    /// Coefficient of determination 1 − SSR/SST with SST = Σ(yᵢ − ȳ)²;
    /// NaN when all yᵢ are equal.
    pub r_squared: f64,
    /// Degrees of freedom n − p (0 when n ≤ p).
    pub dof: usize,
    /// Outer iterations (Jacobian evaluations) used.
    pub iterations: usize,
    /// Whether a convergence criterion was met before `max_iterations`.
    pub converged: bool,
    /// For each parameter, whether it ended on a lower or upper bound.
    pub at_bound: Vec<bool>,
}

/// Why a fit could not be attempted or carried out.
#[derive(Debug, Error, PartialEq)]
pub enum LsqError {
    /// No parameters to fit.
    #[error("no parameters to fit")]
    NoParams,
    /// More parameters than the dense solver is meant for.
    #[error("{params} parameters: at most {max} are supported")]
    TooManyParams {
        /// Number of parameters given.
        params: usize,
        /// [`MAX_PARAMS`].
        max: usize,
    },
    /// No data points.
    #[error("no data points")]
    NoData,
    /// x and y differ in length.
    #[error("{x} x values but {y} y values")]
    LengthMismatch {
        /// Number of x values.
        x: usize,
        /// Number of y values.
        y: usize,
    },
    /// The bounds do not have one (lower, upper) pair per parameter.
    #[error("{bounds} bounds for {params} parameters")]
    BoundsLength {
        /// Number of bound pairs.
        bounds: usize,
        /// Number of parameters.
        params: usize,
    },
    /// A bound pair with lower > upper or a NaN.
    #[error("parameter {index}: bounds [{lower}, {upper}] are empty")]
    BadBounds {
        /// Parameter index.
        index: usize,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// A data value or initial parameter is NaN or infinite.
    #[error("{what} {index} is not finite")]
    NonFinite {
        /// `"x"`, `"y"` or `"initial parameter"`.
        what: &'static str,
        /// Its index.
        index: usize,
    },
    /// The model is not finite at the (clamped) initial guess.
    #[error("the model is not finite at the initial parameters {params:?}")]
    BadStart {
        /// The clamped initial parameters.
        params: Vec<f64>,
    },
}

/// Fit `model(x, p)` to the points (xᵢ, yᵢ) by Levenberg–Marquardt, starting
/// from `p0`, optionally within `bounds` (one (lower, upper) pair per
/// parameter; use ±∞ for none).
///
/// A trial point where the model is not finite counts as a rejected step, so
/// a model may return NaN where it is undefined.
pub fn fit_curve<F>(
    model: F,
    x: &[f64],
    y: &[f64],
    p0: &[f64],
    bounds: Option<&[(f64, f64)]>,
    opts: &LsqOptions,
) -> Result<FitResult, LsqError>
where
    F: Fn(f64, &[f64]) -> f64,
{
    check_inputs(x, y, p0)?;
    let bnds = checked_bounds(bounds, p0.len())?;
    let prob = Problem {
        model: &model,
        x,
        y,
        bnds: &bnds,
        opts,
    };
    let mut p = p0.to_vec();
    clamp(&mut p, &bnds);
    let mut r = vec![0.0; x.len()];
    let ssr = prob.residuals(&p, &mut r);
    if !ssr.is_finite() {
        return Err(LsqError::BadStart { params: p });
    }
    let mut it = Iterate {
        p,
        r,
        ssr,
        lambda: opts.initial_lambda.max(0.0),
    };
    let (iterations, converged) = minimise(&prob, &mut it);
    let (at_bound, dof, std_errors) = uncertainty(&prob, &it);
    Ok(FitResult {
        params: it.p,
        std_errors,
        ssr: it.ssr,
        r_squared: r_squared(y, it.ssr),
        dof,
        iterations,
        converged,
        at_bound,
    })
}

/// At the solution `it`: which parameters are on a bound, the degrees of
/// freedom n − p and the standard errors (`None` when n ≤ p or JᵀJ is singular).
fn uncertainty<F>(prob: &Problem<'_, F>, it: &Iterate) -> (Vec<bool>, usize, Option<Vec<f64>>)
where
    F: Fn(f64, &[f64]) -> f64,
{
    let n = prob.x.len();
    let np = it.p.len();
    let at_bound: Vec<bool> =
        it.p.iter()
            .zip(prob.bnds)
            .map(|(&v, &(lo, hi))| v <= lo || v >= hi)
            .collect();
    // Covariance at the solution, of the parameters off their bounds (those on a
    // bound are treated as fixed there and get NaN).
    let mut jac = vec![0.0; n * np];
    prob.jacobian(&it.p, &mut jac);
    let (a, _) = normal_equations(&jac, &it.r, n, np);
    let dof = n.saturating_sub(np);
    let std_errors = if dof == 0 {
        None
    } else {
        standard_errors(&a, &at_bound, it.ssr, dof)
    };
    (at_bound, dof, std_errors)
}

/// Reject an empty or oversized parameter vector, empty or mismatched data and
/// non-finite inputs.
fn check_inputs(x: &[f64], y: &[f64], p0: &[f64]) -> Result<(), LsqError> {
    let np = p0.len();
    if np == 0 {
        return Err(LsqError::NoParams);
    }
    if np > MAX_PARAMS {
        return Err(LsqError::TooManyParams {
            params: np,
            max: MAX_PARAMS,
        });
    }
    if x.is_empty() {
        return Err(LsqError::NoData);
    }
    if x.len() != y.len() {
        return Err(LsqError::LengthMismatch {
            x: x.len(),
            y: y.len(),
        });
    }
    for (what, v) in [("x", x), ("y", y), ("initial parameter", p0)] {
        if let Some(index) = v.iter().position(|a| !a.is_finite()) {
            return Err(LsqError::NonFinite { what, index });
        }
    }
    Ok(())
}

/// The box bounds, one (lower, upper) pair per parameter (±∞ when `bounds` is
/// `None`), checked for length and emptiness.
fn checked_bounds(bounds: Option<&[(f64, f64)]>, np: usize) -> Result<Vec<(f64, f64)>, LsqError> {
    let Some(b) = bounds else {
        return Ok(vec![(f64::NEG_INFINITY, f64::INFINITY); np]);
    };
    if b.len() != np {
        return Err(LsqError::BoundsLength {
            bounds: b.len(),
            params: np,
        });
    }
    for (index, &(lower, upper)) in b.iter().enumerate() {
        if lower.is_nan() || upper.is_nan() || lower > upper {
            return Err(LsqError::BadBounds {
                index,
                lower,
                upper,
            });
        }
    }
    Ok(b.to_vec())
}

/// Project `p` into the box `bnds`.
fn clamp(p: &mut [f64], bnds: &[(f64, f64)]) {
    for (v, &(lo, hi)) in p.iter_mut().zip(bnds) {
        *v = v.clamp(lo, hi);
    }
}

/// The fixed data of one fit: model, points, bounds and options.
struct Problem<'a, F> {
    model: &'a F,
    x: &'a [f64],
    y: &'a [f64],
    bnds: &'a [(f64, f64)],
    opts: &'a LsqOptions,
}

impl<F> Problem<'_, F>
where
    F: Fn(f64, &[f64]) -> f64,
{
    /// Residuals model(xᵢ, p) − yᵢ into `r`; returns their sum of squares.
    fn residuals(&self, p: &[f64], r: &mut [f64]) -> f64 {
        let mut s = 0.0;
        for ((ri, &xi), &yi) in r.iter_mut().zip(self.x).zip(self.y) {
            *ri = (self.model)(xi, p) - yi;
            s += *ri * *ri;
        }
        s
    }

    /// Finite-difference Jacobian at `p` into `jac` (row-major n × p).
    fn jacobian(&self, p: &[f64], jac: &mut [f64]) {
        jacobian(self.model, self.x, p, self.bnds, self.opts, jac);
    }
}

/// The current point of the iteration.
struct Iterate {
    /// Parameters.
    p: Vec<f64>,
    /// Residuals at `p`.
    r: Vec<f64>,
    /// Sum of squared residuals at `p`.
    ssr: f64,
    /// Marquardt damping λ (–).
    lambda: f64,
}

/// The Levenberg–Marquardt iteration from `it`; returns the outer iterations
/// used and whether a convergence criterion was met.
fn minimise<F>(prob: &Problem<'_, F>, it: &mut Iterate) -> (usize, bool)
where
    F: Fn(f64, &[f64]) -> f64,
{
    let n = prob.x.len();
    let np = it.p.len();
    let y_scale: f64 = prob
        .y
        .iter()
        .map(|v| v * v)
        .sum::<f64>()
        .max(f64::MIN_POSITIVE);
    let mut jac = vec![0.0; n * np];
    let mut trial = vec![0.0; np];
    let mut r_trial = vec![0.0; n];
    let mut iterations = 0;
    // Consecutive accepted steps that met a step or reduction criterion: two in a
    // row are needed, so that one heavily damped (tiny) step does not stop the fit.
    let mut stalled = 0;
    while iterations < prob.opts.max_iterations {
        if it.ssr <= 1e-30 * y_scale {
            return (iterations, true); // exact fit to rounding
        }
        iterations += 1;
        prob.jacobian(&it.p, &mut jac);
        let (mut a, mut g) = normal_equations(&jac, &it.r, n, np);
        let max_diag = (0..np).map(|j| a[j * np + j]).fold(0.0, f64::max);
        if max_diag == 0.0 {
            return (iterations, true); // the model does not depend on any parameter
        }
        freeze_active_bounds(&mut a, &mut g, &it.p, prob.bnds, max_diag);
        let Some(small) = damped_step(prob, &a, &g, max_diag, it, &mut trial, &mut r_trial) else {
            // No damped step lowers the SSR: stationary to rounding.
            return (iterations, true);
        };
        stalled = if small { stalled + 1 } else { 0 };
        if stalled >= 2 {
            return (iterations, true);
        }
    }
    (iterations, false)
}

/// Active set: a parameter on a bound whose descent direction (−g) points out
/// of the box is frozen for this step (δⱼ = 0), so that the step of the others
/// is not spoilt by projecting a step that wanted to leave.
fn freeze_active_bounds(
    a: &mut [f64],
    g: &mut [f64],
    p: &[f64],
    bnds: &[(f64, f64)],
    max_diag: f64,
) {
    let np = p.len();
    for j in 0..np {
        let (lo, hi) = bnds[j];
        if (p[j] <= lo && g[j] > 0.0) || (p[j] >= hi && g[j] < 0.0) {
            for k in 0..np {
                a[j * np + k] = 0.0;
                a[k * np + j] = 0.0;
            }
            a[j * np + j] = max_diag;
            g[j] = 0.0;
        }
    }
}

/// Raise the damping until a step of (JᵀJ + λ diag) δ = −Jᵀr lowers the SSR
/// and accept it into `it` (λ then divided by 10). Returns whether the
/// accepted step was small (in every parameter or in SSR reduction), or `None`
/// when no step with λ ≤ 1e16 lowers the SSR.
fn damped_step<F>(
    prob: &Problem<'_, F>,
    a: &[f64],
    g: &[f64],
    max_diag: f64,
    it: &mut Iterate,
    trial: &mut [f64],
    r_trial: &mut [f64],
) -> Option<bool>
where
    F: Fn(f64, &[f64]) -> f64,
{
    let np = it.p.len();
    let tol = prob.opts.tolerance;
    while it.lambda <= 1e16 {
        let mut al = a.to_vec();
        for j in 0..np {
            al[j * np + j] += it.lambda * a[j * np + j].max(1e-12 * max_diag);
        }
        let rhs: Vec<f64> = g.iter().map(|v| -v).collect();
        let Some(delta) = cholesky_solve(&al, &rhs, np) else {
            it.lambda = (it.lambda * 10.0).max(1e-12);
            continue;
        };
        for j in 0..np {
            trial[j] = it.p[j] + delta[j];
        }
        clamp(trial, prob.bnds);
        let ssr_new = prob.residuals(trial, r_trial);
        if ssr_new.is_finite() && ssr_new <= it.ssr {
            let small_step =
                (0..np).all(|j| (trial[j] - it.p[j]).abs() <= tol * (it.p[j].abs() + tol));
            let small_reduction = it.ssr - ssr_new <= tol * it.ssr;
            it.p.copy_from_slice(trial);
            it.r.copy_from_slice(r_trial);
            it.ssr = ssr_new;
            it.lambda = (it.lambda / 10.0).max(1e-15);
            return Some(small_step || small_reduction);
        }
        it.lambda = (it.lambda * 10.0).max(1e-12);
    }
    None
}

/// Standard errors sqrt(diag(s²·(JᵀJ)⁻¹)), s² = SSR/dof, of the parameters off
/// their bounds (NaN for those on a bound); `None` when that JᵀJ is singular.
fn standard_errors(a: &[f64], at_bound: &[bool], ssr: f64, dof: usize) -> Option<Vec<f64>> {
    let np = at_bound.len();
    let inner: Vec<usize> = (0..np).filter(|&j| !at_bound[j]).collect();
    let m = inner.len();
    let mut sub = vec![0.0; m * m];
    for (r_, &i) in inner.iter().enumerate() {
        for (c_, &k) in inner.iter().enumerate() {
            sub[r_ * m + c_] = a[i * np + k];
        }
    }
    let inv = if m == 0 {
        Some(vec![])
    } else {
        cholesky_inverse(&sub, m)
    };
    inv.map(|inv| {
        let s2 = ssr / dof as f64;
        let mut se = vec![f64::NAN; np];
        for (r_, &j) in inner.iter().enumerate() {
            se[j] = (s2 * inv[r_ * m + r_]).sqrt();
        }
        se
    })
}

/// Coefficient of determination 1 − SSR/SST; NaN when all yᵢ are equal.
fn r_squared(y: &[f64], ssr: f64) -> f64 {
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    let sst: f64 = y.iter().map(|v| (v - mean) * (v - mean)).sum();
    if sst > 0.0 {
        1.0 - ssr / sst
    } else {
        f64::NAN
    }
}

/// Finite-difference Jacobian ∂model(xᵢ, p)/∂pⱼ into `jac` (row-major n × p),
/// one-sided into the box next to a bound.
fn jacobian<F>(
    model: &F,
    x: &[f64],
    p: &[f64],
    bnds: &[(f64, f64)],
    opts: &LsqOptions,
    jac: &mut [f64],
) where
    F: Fn(f64, &[f64]) -> f64,
{
    let np = p.len();
    let mut q = p.to_vec();
    for j in 0..np {
        let h = if p[j] != 0.0 {
            opts.relative_step * p[j].abs()
        } else {
            opts.relative_step
        };
        let (lo, hi) = bnds[j];
        let up_ok = p[j] + h <= hi;
        let down_ok = p[j] - h >= lo;
        let (a, b) = match opts.difference {
            Difference::Central if up_ok && down_ok => (p[j] + h, p[j] - h),
            _ if up_ok => (p[j] + h, p[j]),
            _ => (p[j], p[j] - h),
        };
        for (i, &xi) in x.iter().enumerate() {
            q[j] = a;
            let fa = model(xi, &q);
            q[j] = b;
            let fb = model(xi, &q);
            jac[i * np + j] = (fa - fb) / (a - b);
        }
        q[j] = p[j];
    }
}

/// JᵀJ (row-major p × p) and Jᵀr.
fn normal_equations(jac: &[f64], r: &[f64], n: usize, np: usize) -> (Vec<f64>, Vec<f64>) {
    let mut a = vec![0.0; np * np];
    let mut g = vec![0.0; np];
    for i in 0..n {
        let row = &jac[i * np..(i + 1) * np];
        for j in 0..np {
            g[j] += row[j] * r[i];
            for k in 0..np {
                a[j * np + k] += row[j] * row[k];
            }
        }
    }
    (a, g)
}

/// Cholesky factor L (row-major, lower triangle) of a symmetric positive
/// definite p × p matrix; `None` if a pivot is not positive (relative to the
/// largest diagonal entry, below 1e-14) or not finite.
fn cholesky(a: &[f64], np: usize) -> Option<Vec<f64>> {
    let max_diag = (0..np).map(|j| a[j * np + j].abs()).fold(0.0, f64::max);
    let mut l = vec![0.0; np * np];
    for j in 0..np {
        let mut d = a[j * np + j];
        for k in 0..j {
            d -= l[j * np + k] * l[j * np + k];
        }
        if d.is_nan() || d <= 1e-14 * max_diag || !d.is_finite() {
            return None;
        }
        let d = d.sqrt();
        l[j * np + j] = d;
        for i in j + 1..np {
            let mut s = a[i * np + j];
            for k in 0..j {
                s -= l[i * np + k] * l[j * np + k];
            }
            l[i * np + j] = s / d;
        }
    }
    Some(l)
}

/// Solve A x = b for a symmetric positive definite p × p matrix `a`
/// (row-major) by Cholesky; `None` if A is not (numerically) positive definite.
pub fn cholesky_solve(a: &[f64], b: &[f64], np: usize) -> Option<Vec<f64>> {
    assert_eq!(a.len(), np * np, "matrix is not {np} x {np}");
    assert_eq!(b.len(), np, "right-hand side is not of length {np}");
    let l = cholesky(a, np)?;
    let mut z = vec![0.0; np];
    for i in 0..np {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i * np + k] * z[k];
        }
        z[i] = s / l[i * np + i];
    }
    let mut x = vec![0.0; np];
    for i in (0..np).rev() {
        let mut s = z[i];
        for k in i + 1..np {
            s -= l[k * np + i] * x[k];
        }
        x[i] = s / l[i * np + i];
    }
    Some(x)
}

/// Inverse of a symmetric positive definite p × p matrix (row-major) by
/// Cholesky; `None` if it is not (numerically) positive definite.
pub fn cholesky_inverse(a: &[f64], np: usize) -> Option<Vec<f64>> {
    let mut inv = vec![0.0; np * np];
    let mut e = vec![0.0; np];
    for j in 0..np {
        e.iter_mut().for_each(|v| *v = 0.0);
        e[j] = 1.0;
        let col = cholesky_solve(a, &e, np)?;
        for i in 0..np {
            inv[i * np + j] = col[i];
        }
    }
    Some(inv)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_exponential_from_noise_free_data() {
        let truth = [3.0, -0.7, 0.5];
        let model = |x: f64, p: &[f64]| p[0] * (p[1] * x).exp() + p[2];
        let x: Vec<f64> = (0..20).map(|i| i as f64 * 0.25).collect();
        let y: Vec<f64> = x.iter().map(|&v| model(v, &truth)).collect();
        for difference in [Difference::Central, Difference::Forward] {
            let opts = LsqOptions {
                difference,
                ..Default::default()
            };
            let f = fit_curve(model, &x, &y, &[1.0, -0.1, 0.0], None, &opts).unwrap();
            assert!(f.converged, "{difference:?}: {f:?}");
            for (a, b) in f.params.iter().zip(&truth) {
                assert!((a - b).abs() < 1e-8, "{difference:?}: {:?}", f.params);
            }
            assert!(f.ssr < 1e-20);
            assert!((f.r_squared - 1.0).abs() < 1e-12);
            assert_eq!(f.dof, 17);
        }
    }

    #[test]
    fn straight_line_standard_errors_match_regression_formula() {
        let x = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 7.0];
        let y = [1.1, 2.9, 5.2, 6.8, 9.3, 10.9, 15.2];
        let n = x.len() as f64;
        let f = fit_curve(
            |x, p| p[0] + p[1] * x,
            &x,
            &y,
            &[0.0, 0.0],
            None,
            &LsqOptions::default(),
        )
        .unwrap();
        // Closed form.
        let mx = x.iter().sum::<f64>() / n;
        let my = y.iter().sum::<f64>() / n;
        let sxx: f64 = x.iter().map(|v| (v - mx) * (v - mx)).sum();
        let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
        let slope = sxy / sxx;
        let icpt = my - slope * mx;
        let ssr: f64 = x
            .iter()
            .zip(&y)
            .map(|(a, b)| (b - icpt - slope * a).powi(2))
            .sum();
        let s2 = ssr / (n - 2.0);
        let se_slope = (s2 / sxx).sqrt();
        let se_icpt = (s2 * (1.0 / n + mx * mx / sxx)).sqrt();
        assert!((f.params[0] - icpt).abs() < 1e-9);
        assert!((f.params[1] - slope).abs() < 1e-9);
        assert!((f.ssr - ssr).abs() < 1e-9 * ssr);
        let se = f.std_errors.unwrap();
        assert!((se[0] - se_icpt).abs() < 1e-6 * se_icpt, "{se:?} {se_icpt}");
        assert!(
            (se[1] - se_slope).abs() < 1e-6 * se_slope,
            "{se:?} {se_slope}"
        );
        assert_eq!(f.dof, 5);
    }

    #[test]
    fn no_standard_errors_without_degrees_of_freedom() {
        let f = fit_curve(
            |x, p| p[0] + p[1] * x,
            &[0.0, 2.0],
            &[1.0, 5.0],
            &[0.0, 0.0],
            None,
            &LsqOptions::default(),
        )
        .unwrap();
        assert_eq!(f.dof, 0);
        assert!(f.std_errors.is_none());
        assert!((f.params[1] - 2.0).abs() < 1e-9);
    }

    #[test]
    fn bounds_clamp_and_are_reported() {
        // Unconstrained slope would be 2; the upper bound holds it at 1.5.
        let x = [0.0, 1.0, 2.0, 3.0];
        let y = [0.0, 2.0, 4.0, 6.0];
        let f = fit_curve(
            |x, p| p[0] * x,
            &x,
            &y,
            &[0.1],
            Some(&[(0.0, 1.5)]),
            &LsqOptions::default(),
        )
        .unwrap();
        assert_eq!(f.params, vec![1.5]);
        assert_eq!(f.at_bound, vec![true]);
        assert!(f.std_errors.unwrap()[0].is_nan());
        assert!(f.converged);
    }

    #[test]
    fn typed_errors() {
        let m = |x: f64, p: &[f64]| p[0] * x;
        let o = LsqOptions::default();
        assert_eq!(
            fit_curve(m, &[1.0], &[1.0, 2.0], &[1.0], None, &o),
            Err(LsqError::LengthMismatch { x: 1, y: 2 })
        );
        assert_eq!(
            fit_curve(m, &[], &[], &[1.0], None, &o),
            Err(LsqError::NoData)
        );
        assert_eq!(
            fit_curve(m, &[1.0], &[1.0], &[], None, &o),
            Err(LsqError::NoParams)
        );
        assert_eq!(
            fit_curve(m, &[1.0], &[1.0], &[0.0; 7], None, &o),
            Err(LsqError::TooManyParams { params: 7, max: 6 })
        );
        assert!(matches!(
            fit_curve(m, &[1.0], &[1.0], &[1.0], Some(&[(2.0, 1.0)]), &o),
            Err(LsqError::BadBounds { index: 0, .. })
        ));
        assert!(matches!(
            fit_curve(m, &[f64::NAN], &[1.0], &[1.0], None, &o),
            Err(LsqError::NonFinite { what: "x", .. })
        ));
        assert!(matches!(
            fit_curve(|_, p| p[0].ln(), &[1.0], &[1.0], &[-1.0], None, &o),
            Err(LsqError::BadStart { .. })
        ));
    }

    #[test]
    fn dense_solver_and_inverse() {
        let a = [4.0, 2.0, 0.6, 2.0, 5.0, 1.0, 0.6, 1.0, 3.0];
        let b = [1.0, 2.0, 3.0];
        let x = cholesky_solve(&a, &b, 3).unwrap();
        for i in 0..3 {
            let ax: f64 = (0..3).map(|k| a[i * 3 + k] * x[k]).sum();
            assert!((ax - b[i]).abs() < 1e-12);
        }
        let inv = cholesky_inverse(&a, 3).unwrap();
        for i in 0..3 {
            for j in 0..3 {
                let v: f64 = (0..3).map(|k| a[i * 3 + k] * inv[k * 3 + j]).sum();
                assert!((v - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12);
            }
        }
        assert!(cholesky_solve(&[1.0, 1.0, 1.0, 1.0], &[1.0, 1.0], 2).is_none());
    }
}
