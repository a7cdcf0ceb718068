//! A Gaussian-process (kriging) interpolant over two inputs, with its leave-one-out
//! error in closed form.
//!
//! ## Model
//!
//! The caller passes inputs x = (x₁, x₂) (for the emulator, x = (ln τy, ln η)) and
//! outputs y (ln spread, or the stop time). Inside, inputs are mapped to the unit box
//! u = (x − x_min) / (x_max − x_min) of the training inputs' bounding box, and outputs
//! are standardised, y_s = (y − ȳ) / s_y (s_y the population standard deviation; 1 if
//! y is constant). On those:
//!
//! y_s(u) = f(u)ᵀβ + Z(u),   Cov[Z(u), Z(u′)] = σ² (c(u, u′) + g δ_{uu′})
//!
//! * **Trend** f(u): [`Trend::Linear`] (default) f = (1, u₁, u₂), or [`Trend::Constant`]
//!   f = 1. β has a flat prior and is estimated by generalised least squares, so the
//!   predictive variance includes the trend's uncertainty (universal kriging; Rasmussen &
//!   Williams 2006, §2.7). Linear is the default because the emulated quantities are
//!   close to power laws of τy (linear in ln τy): the Gaussian process then only models
//!   the departure from a plane, and reverts to the plane, not to a constant, between
//!   and beyond the design points.
//! * **Kernel** c: anisotropic Matérn 5/2 (default) or squared exponential, with one
//!   length scale per input (in unit-box units); see [`Kernel`].
//! * **Nugget** g, relative to σ²: default 1e-8, [`Nugget::Fixed`], which only keeps the
//!   Cholesky factorisation well conditioned (the interpolant reproduces the data to
//!   about g·|y|); or [`Nugget::Estimated`] within bounds, for noisy data such as MPS
//!   spreads that move in particle-sized steps.
//! * **Input warping** w: default [`Warping::None`], the unit-box inputs enter kernel and
//!   trend as they are; or [`Warping::Kumaraswamy`], each input through the Kumaraswamy
//!   CDF w(u) = 1 − (1 − u^a)^b with a, b estimated (Snoek et al. 2014, "Input warping
//!   for Bayesian optimisation of non-stationary functions"). A warp with a < 1 stretches
//!   the low end of the axis: a stationary kernel in w is one whose length scale is
//!   shorter there in u. The emulator's spread changes fastest at low η (the inertial
//!   regime), so it warps (docs/decisions.md, "Emulator input warping").
//!
//! ## Fitting ([`Interpolant::fit`])
//!
//! σ² is profiled out analytically; the length scales (and the nugget if estimated)
//! maximise the restricted log marginal likelihood (β integrated out; R&W eq. 2.45)
//!
//! ln L = −½ [(n − m)(1 + ln 2π σ̂²) + ln |R| + ln |Fᵀ R⁻¹ F|],   σ̂² = yᵀ Q y / (n − m),
//!
//! with R = C + g I, m the number of trend terms and Q = R⁻¹ − R⁻¹F (FᵀR⁻¹F)⁻¹ FᵀR⁻¹.
//! The search is deterministic: a fixed log-spaced grid of length scales (× about one
//! nugget level a decade if estimated) without warping, then a fixed number of
//! Nelder–Mead iterations in log coordinates (ln a, ln b of a warp starting at 0, the
//! identity) from the best grid point, clamped to the bounds; with warping the simplex
//! is rebuilt around its best vertex and the iterations repeated
//! ([`InterpolantOptions::restarts`]), since a simplex of 7 coordinates collapses before
//! it has crossed the warp's range. With warping that chain runs from five warp starts
//! (the identity and (ln a, ln b) = (±d, ±d), d a quarter of the warp's log range) and
//! the highest likelihood wins: the likelihood over the warp can have more than one
//! optimum. No randomness, no threads: the same
//! input gives bit-identical hyper-parameters and predictions.
//!
//! ## Leave-one-out ([`Interpolant::leave_one_out`])
//!
//! In closed form with the hyper-parameters held fixed and β re-estimated without the
//! point (Dubrule 1983; with a known mean this is R&W eq. 5.12):
//! μ₋ᵢ = yᵢ − [Q y]ᵢ / Qᵢᵢ and σ²₋ᵢ = σ² / Qᵢᵢ, the predictive variance of the held-out
//! observation (nugget included, as in [`Interpolant::predict`]).

use super::dense::{dot, Cholesky, Matrix};
use super::nelder_mead;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// The correlation function of the Gaussian process, of the scaled distance
/// r = √(Σ_d ((u_d − u′_d) / ℓ_d)²).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kernel {
    /// Matérn ν = 5/2: (1 + √5 r + 5r²/3) e^(−√5 r). Twice differentiable, less prone
    /// than the squared exponential to ill conditioning and to overshoot between points.
    /// Default.
    #[default]
    Matern52,
    /// Squared exponential e^(−r²/2): infinitely smooth.
    SquaredExponential,
}

impl Kernel {
    /// The correlation at squared scaled distance r² (dimensionless, 1 at r = 0).
    pub fn correlation(self, r2: f64) -> f64 {
        match self {
            Kernel::Matern52 => {
                let s = (5.0 * r2).sqrt();
                (1.0 + s + s * s / 3.0) * (-s).exp()
            }
            Kernel::SquaredExponential => (-0.5 * r2).exp(),
        }
    }
}

/// The mean function of the Gaussian process (coefficients estimated by GLS).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Trend {
    /// A constant (ordinary kriging).
    Constant,
    /// A plane in the unit-box inputs: β₀ + β₁ u₁ + β₂ u₂ (universal kriging). Default.
    #[default]
    Linear,
    /// A full quadratic: the plane + β₃ u₁² + β₄ u₁u₂ + β₅ u₂².
    Quadratic,
}

impl Trend {
    /// Number of trend terms m.
    pub fn terms(self) -> usize {
        match self {
            Trend::Constant => 1,
            Trend::Linear => 3,
            Trend::Quadratic => 6,
        }
    }

    /// The trend's basis functions at unit-box point u.
    fn basis(self, u: [f64; 2]) -> Vec<f64> {
        match self {
            Trend::Constant => vec![1.0],
            Trend::Linear => vec![1.0, u[0], u[1]],
            Trend::Quadratic => vec![1.0, u[0], u[1], u[0] * u[0], u[0] * u[1], u[1] * u[1]],
        }
    }
}

/// The nugget g: variance added to the diagonal, relative to the signal variance σ².
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Nugget {
    /// A fixed relative nugget (default 1e-8: conditioning only).
    Fixed(f64),
    /// Estimated by maximum likelihood within [min, max] (relative).
    Estimated {
        /// Lower bound (relative to σ²).
        min: f64,
        /// Upper bound (relative to σ²).
        max: f64,
    },
}

impl Default for Nugget {
    /// Fixed at 1e-8 of the signal variance.
    fn default() -> Self {
        Nugget::Fixed(DEFAULT_NUGGET)
    }
}

/// Warping of each unit-box input before kernel and trend.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Warping {
    /// No warping (a stationary GP in the unit box). Default.
    #[default]
    None,
    /// The Kumaraswamy CDF w(u) = 1 − (1 − u^a)^b on each input, with a and b of each
    /// estimated by maximum likelihood within [min, max] (dimensionless; a = b = 1 is
    /// the identity). Outside the unit box the input is first clamped to it.
    Kumaraswamy {
        /// Lower bound of a and b (0 < min < 1).
        min: f64,
        /// Upper bound of a and b (max > 1).
        max: f64,
    },
}

/// The identity warp: (a, b) = (1, 1) on both inputs.
pub const IDENTITY_WARP: [[f64; 2]; 2] = [[1.0, 1.0], [1.0, 1.0]];

/// The Kumaraswamy CDF 1 − (1 − u^a)^b of u clamped to [0, 1]; u itself, unclamped, for
/// the identity (a = b = 1), so that an unwarped interpolant extrapolates with its trend.
fn kumaraswamy(u: f64, [a, b]: [f64; 2]) -> f64 {
    if a == 1.0 && b == 1.0 {
        return u;
    }
    let u = u.clamp(0.0, 1.0);
    1.0 - (1.0 - u.powf(a)).powf(b)
}

/// The default relative nugget: keeps the kernel matrix of 48 Matérn points well
/// conditioned (condition number ≤ n / g ≈ 5e9) and perturbs the fit at the 1e-8 level.
pub const DEFAULT_NUGGET: f64 = 1e-8;

/// Options of [`Interpolant::fit`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InterpolantOptions {
    /// Correlation function (default Matérn 5/2).
    pub kernel: Kernel,
    /// Mean function (default linear).
    pub trend: Trend,
    /// Nugget (default fixed at 1e-8 of σ²).
    pub nugget: Nugget,
    /// Input warping (default none).
    pub warping: Warping,
    /// Bounds of the length scales in unit-box units (default [0.03, 10]: from a fifth
    /// of the spacing of 48 points to flat across the box, Matérn correlation 0.98
    /// corner to corner; a larger upper bound only worsens the conditioning).
    pub length_scale_bounds: [f64; 2],
    /// Grid points per length scale of the initial search, log-spaced over the bounds
    /// (default 9).
    pub grid: usize,
    /// Nelder–Mead iterations after the grid (default 200).
    pub iterations: usize,
    /// Nelder–Mead runs with warping, each from a fresh simplex around the previous
    /// run's best vertex (default 4; without warping there is one run).
    pub restarts: usize,
}

impl Default for InterpolantOptions {
    /// Matérn 5/2, linear trend, nugget 1e-8, no warping, ℓ ∈ [0.03, 10], 9 × 9 grid,
    /// 200 iterations (4 runs of them with warping).
    fn default() -> Self {
        Self {
            kernel: Kernel::default(),
            trend: Trend::default(),
            nugget: Nugget::default(),
            warping: Warping::default(),
            length_scale_bounds: [0.03, 10.0],
            grid: 9,
            iterations: 200,
            restarts: 4,
        }
    }
}

/// The fitted hyper-parameters and the normalisation of a [`Interpolant`] (everything
/// that, with the training data, fixes its predictions).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Hyper {
    /// Correlation function.
    pub kernel: Kernel,
    /// Mean function.
    pub trend: Trend,
    /// Lower corner of the input box (x units): the training inputs' minima.
    pub x_min: [f64; 2],
    /// Upper corner of the input box (x units): the training inputs' maxima.
    pub x_max: [f64; 2],
    /// Mean of the training outputs ȳ (y units).
    pub y_mean: f64,
    /// Standard deviation of the training outputs s_y (y units; 1 if they are constant).
    pub y_scale: f64,
    /// Length scales ℓ in unit-box units (multiply by x_max − x_min for x units).
    pub length_scales: [f64; 2],
    /// Signal variance σ² of the standardised outputs (dimensionless; × s_y² for y²).
    pub signal_variance: f64,
    /// Nugget g relative to σ².
    pub nugget: f64,
    /// Kumaraswamy warp (a, b) of each input ([`IDENTITY_WARP`] if not warped).
    pub warp: [[f64; 2]; 2],
    /// Trend coefficients β on the standardised outputs and unit-box inputs.
    pub trend_coefficients: Vec<f64>,
    /// Restricted log marginal likelihood of the standardised outputs at these values.
    pub ln_marginal_likelihood: f64,
}

impl Hyper {
    /// Length scales in the caller's x units: ℓ (x_max − x_min).
    pub fn length_scales_x(&self) -> [f64; 2] {
        [0, 1].map(|d| self.length_scales[d] * (self.x_max[d] - self.x_min[d]))
    }

    /// Signal standard deviation in y units: σ s_y.
    pub fn signal_std_y(&self) -> f64 {
        self.signal_variance.sqrt() * self.y_scale
    }

    /// Unit-box coordinates of x.
    fn to_unit(&self, x: [f64; 2]) -> [f64; 2] {
        [0, 1].map(|d| (x[d] - self.x_min[d]) / (self.x_max[d] - self.x_min[d]))
    }
}

/// A prediction of the interpolant (y units).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Prediction {
    /// Predictive mean (y units).
    pub mean: f64,
    /// Predictive standard deviation of an observation at the point (y units): the
    /// Gaussian process's uncertainty including the trend's and the nugget.
    pub std: f64,
}

/// Why an interpolant could not be fitted.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum InterpolantError {
    /// Too few training points for the trend (at least 3, and one more than the trend's
    /// terms).
    #[error("interpolant: {got} training points, need at least {need}")]
    TooFewPoints {
        /// Points given.
        got: usize,
        /// Points needed.
        need: usize,
    },
    /// x and y differ in length.
    #[error("interpolant: {x} inputs but {y} outputs")]
    LengthMismatch {
        /// Number of inputs.
        x: usize,
        /// Number of outputs.
        y: usize,
    },
    /// An input or output is NaN or infinite.
    #[error("interpolant: training point {index} is not finite (x = {x:?}, y = {y})")]
    NonFinite {
        /// Index of the point.
        index: usize,
        /// Its input.
        x: [f64; 2],
        /// Its output.
        y: f64,
    },
    /// Two training inputs coincide (within 1e-9 of the unit box).
    #[error("interpolant: training points {first} and {second} coincide (x = {x:?})")]
    Duplicate {
        /// The first point's index.
        first: usize,
        /// The second point's index.
        second: usize,
        /// Their input.
        x: [f64; 2],
    },
    /// All inputs share one coordinate: the box has zero width on that axis.
    #[error("interpolant: every training input has the same coordinate {axis}")]
    FlatAxis {
        /// The axis (0 or 1).
        axis: usize,
    },
    /// The inputs do not determine the trend (e.g. collinear points with a linear trend).
    #[error("interpolant: the training inputs do not determine the {trend:?} trend")]
    TrendNotIdentifiable {
        /// The trend.
        trend: Trend,
    },
    /// The kernel matrix is not numerically positive definite.
    #[error("interpolant: kernel matrix not positive definite (pivot {pivot}); raise the nugget")]
    NotPositiveDefinite {
        /// The failing pivot (0-based).
        pivot: usize,
    },
    /// An option is out of range.
    #[error("interpolant: option {field} = {value} is out of range")]
    BadOption {
        /// The option.
        field: &'static str,
        /// Its value.
        value: f64,
    },
}

/// A fitted Gaussian-process interpolant. Serialises as its hyper-parameters and
/// training data (`{"hyper": …, "x": […], "y": […]}`); deserialising rebuilds the
/// factorisation with [`Interpolant::fit_with_hyper`], which reproduces the fitted
/// interpolant bit for bit.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(try_from = "StoredInterpolant")]
pub struct Interpolant {
    hyper: Hyper,
    x: Vec<[f64; 2]>,
    y: Vec<f64>,
    #[serde(skip)]
    model: Model,
}

/// The serialised form of an [`Interpolant`].
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StoredInterpolant {
    hyper: Hyper,
    x: Vec<[f64; 2]>,
    y: Vec<f64>,
}

impl TryFrom<StoredInterpolant> for Interpolant {
    type Error = InterpolantError;

    fn try_from(s: StoredInterpolant) -> Result<Self, Self::Error> {
        Interpolant::fit_with_hyper(&s.x, &s.y, &s.hyper)
    }
}

/// The training data in unit-box inputs and standardised outputs.
#[derive(Clone, Debug)]
struct Data {
    u: Vec<[f64; 2]>,
    ys: Vec<f64>,
}

/// Kernel, trend, length scales, nugget and warp: what the factorisation depends on.
#[derive(Clone, Copy, Debug)]
struct Shape {
    kernel: Kernel,
    trend: Trend,
    ell: [f64; 2],
    nugget: f64,
    warp: [[f64; 2]; 2],
}

impl Shape {
    /// The warped coordinates w(u) of unit-box point u.
    fn warped(&self, u: [f64; 2]) -> [f64; 2] {
        [0, 1].map(|d| kumaraswamy(u[d], self.warp[d]))
    }

    /// Correlation between warped points a and b (no nugget).
    fn corr(&self, a: [f64; 2], b: [f64; 2]) -> f64 {
        let d0 = (a[0] - b[0]) / self.ell[0];
        let d1 = (a[1] - b[1]) / self.ell[1];
        self.kernel.correlation(d0 * d0 + d1 * d1)
    }
}

/// The factorised GP on standardised data at one [`Shape`] (σ² not included).
#[derive(Clone, Debug)]
struct Model {
    shape: Shape,
    /// The training inputs, warped.
    w_in: Vec<[f64; 2]>,
    /// Cholesky factor L of R = C + g I.
    chol: Cholesky,
    /// Columns of L⁻¹F (m columns of n).
    w: Vec<Vec<f64>>,
    /// Cholesky factor of A = FᵀR⁻¹F (m × m).
    a_chol: Cholesky,
    /// GLS trend coefficients β.
    beta: Vec<f64>,
    /// α = R⁻¹(y − Fβ) = Q y.
    alpha: Vec<f64>,
    /// yᵀ Q y.
    yqy: f64,
}

/// Why a [`Model`] could not be built.
enum ModelError {
    Kernel(usize),
    Trend,
}

impl Model {
    /// Factorises the GP of `data` at `shape`.
    fn new(data: &Data, shape: Shape) -> Result<Self, ModelError> {
        let n = data.u.len();
        let w_in: Vec<[f64; 2]> = data.u.iter().map(|&u| shape.warped(u)).collect();
        let r = Matrix::from_fn(n, |i, j| {
            shape.corr(w_in[i], w_in[j]) + if i == j { shape.nugget } else { 0.0 }
        });
        let chol = Cholesky::new(&r).map_err(|e| ModelError::Kernel(e.pivot))?;
        let m = shape.trend.terms();
        let basis: Vec<Vec<f64>> = w_in.iter().map(|&w| shape.trend.basis(w)).collect();
        let w: Vec<Vec<f64>> = (0..m)
            .map(|k| chol.solve_lower(&basis.iter().map(|f| f[k]).collect::<Vec<_>>()))
            .collect();
        let a = Matrix::from_fn(m, |i, j| dot(&w[i], &w[j]));
        let a_chol = Cholesky::new(&a).map_err(|_| ModelError::Trend)?;
        let z = chol.solve_lower(&data.ys);
        let beta = a_chol.solve(&w.iter().map(|wk| dot(wk, &z)).collect::<Vec<_>>());
        let resid: Vec<f64> = (0..n)
            .map(|i| z[i] - (0..m).map(|k| w[k][i] * beta[k]).sum::<f64>())
            .collect();
        let yqy = dot(&resid, &resid);
        let alpha = chol.solve_upper(&resid);
        Ok(Self {
            shape,
            w_in,
            chol,
            w,
            a_chol,
            beta,
            alpha,
            yqy,
        })
    }

    /// Restricted log marginal likelihood at signal variance σ² (standardised units).
    fn ln_likelihood(&self, sigma2: f64) -> f64 {
        let dof = (self.w_in.len() - self.shape.trend.terms()) as f64;
        -0.5 * (self.yqy / sigma2
            + dof * (sigma2 * std::f64::consts::TAU).ln()
            + self.chol.ln_det()
            + self.a_chol.ln_det())
    }

    /// The profiled σ̂² = yᵀQy / (n − m), floored at 1e-12 (data exactly on the trend).
    fn sigma2_hat(&self) -> f64 {
        let dof = (self.w_in.len() - self.shape.trend.terms()) as f64;
        (self.yqy / dof).max(1e-12)
    }

    /// Mean and variance (in units of σ², nugget included) at unit-box point u.
    fn predict(&self, u: [f64; 2]) -> (f64, f64) {
        let w = self.shape.warped(u);
        let k: Vec<f64> = self.w_in.iter().map(|&wi| self.shape.corr(w, wi)).collect();
        let f = self.shape.trend.basis(w);
        let mean = dot(&f, &self.beta) + dot(&k, &self.alpha);
        let v = self.chol.solve_lower(&k);
        let c: Vec<f64> = f
            .iter()
            .zip(&self.w)
            .map(|(fk, wk)| fk - dot(wk, &v))
            .collect();
        let trend_var = dot(&c, &self.a_chol.solve(&c));
        let var = 1.0 + self.shape.nugget - dot(&v, &v) + trend_var;
        (mean, var.max(0.0))
    }

    /// Diagonal of Q = R⁻¹ − R⁻¹F A⁻¹ FᵀR⁻¹.
    fn q_diagonal(&self) -> Vec<f64> {
        let n = self.w_in.len();
        let r_inv = self.chol.inverse();
        // Rows of B = R⁻¹F = L⁻ᵀ W.
        let b_cols: Vec<Vec<f64>> = self.w.iter().map(|wk| self.chol.solve_upper(wk)).collect();
        (0..n)
            .map(|i| {
                let bi: Vec<f64> = b_cols.iter().map(|col| col[i]).collect();
                r_inv.at(i, i) - dot(&bi, &self.a_chol.solve(&bi))
            })
            .collect()
    }
}

impl Interpolant {
    /// Fits the interpolant to inputs `x` (any units; the emulator passes
    /// (ln τy, ln η)) and outputs `y`, choosing the hyper-parameters by restricted
    /// maximum likelihood (module docs).
    pub fn fit(
        x: &[[f64; 2]],
        y: &[f64],
        opts: &InterpolantOptions,
    ) -> Result<Self, InterpolantError> {
        check_options(opts)?;
        check_data(x, y, opts.trend)?;
        let (x_min, x_max) = bounding_box(x)?;
        let (y_mean, y_scale) = mean_and_scale(y);
        let data = normalise(x, y, x_min, x_max, y_mean, y_scale)?;
        let shape = search_hyper(&data, opts)?;
        let model = Model::new(&data, shape).map_err(model_error(opts.trend))?;
        let sigma2 = model.sigma2_hat();
        let hyper = Hyper {
            kernel: opts.kernel,
            trend: opts.trend,
            x_min,
            x_max,
            y_mean,
            y_scale,
            length_scales: shape.ell,
            signal_variance: sigma2,
            nugget: shape.nugget,
            warp: shape.warp,
            trend_coefficients: model.beta.clone(),
            ln_marginal_likelihood: model.ln_likelihood(sigma2),
        };
        Ok(Self {
            hyper,
            x: x.to_vec(),
            y: y.to_vec(),
            model,
        })
    }

    /// Builds the interpolant of `x`, `y` at fixed hyper-parameters: `hyper`'s kernel,
    /// trend, normalisation (input box, ȳ, s_y), length scales, signal variance and nugget
    /// are kept; only the trend coefficients β are re-estimated (GLS), and the likelihood
    /// is re-evaluated. Used to rebuild a fitted interpolant from its JSON, and by the
    /// leave-one-out check.
    pub fn fit_with_hyper(
        x: &[[f64; 2]],
        y: &[f64],
        hyper: &Hyper,
    ) -> Result<Self, InterpolantError> {
        check_data(x, y, hyper.trend)?;
        let data = normalise(x, y, hyper.x_min, hyper.x_max, hyper.y_mean, hyper.y_scale)?;
        let shape = Shape {
            kernel: hyper.kernel,
            trend: hyper.trend,
            ell: hyper.length_scales,
            nugget: hyper.nugget,
            warp: hyper.warp,
        };
        let model = Model::new(&data, shape).map_err(model_error(hyper.trend))?;
        let hyper = Hyper {
            trend_coefficients: model.beta.clone(),
            ln_marginal_likelihood: model.ln_likelihood(hyper.signal_variance),
            ..hyper.clone()
        };
        Ok(Self {
            hyper,
            x: x.to_vec(),
            y: y.to_vec(),
            model,
        })
    }

    /// Predictive mean and standard deviation at `q` (x units in, y units out). Works
    /// outside the training box too (the trend extrapolates; a warped interpolant answers
    /// with its value on the box's edge, the warp clamping); refusing such queries is
    /// the caller's choice ([`Hyper::x_min`], [`Hyper::x_max`]).
    pub fn predict(&self, q: [f64; 2]) -> Prediction {
        let (mean, var) = self.model.predict(self.hyper.to_unit(q));
        self.to_y(mean, var)
    }

    /// Leave-one-out predictions of every training output, in training order, in closed
    /// form at fixed hyper-parameters (module docs).
    pub fn leave_one_out(&self) -> Vec<Prediction> {
        let q = self.model.q_diagonal();
        let ys = normalised_y(&self.y, self.hyper.y_mean, self.hyper.y_scale);
        (0..self.y.len())
            .map(|i| self.to_y(ys[i] - self.model.alpha[i] / q[i], 1.0 / q[i]))
            .collect()
    }

    /// The fitted hyper-parameters and normalisation.
    pub fn hyper(&self) -> &Hyper {
        &self.hyper
    }

    /// The training inputs (x units).
    pub fn inputs(&self) -> &[[f64; 2]] {
        &self.x
    }

    /// The training outputs (y units).
    pub fn outputs(&self) -> &[f64] {
        &self.y
    }

    /// Standardised mean and variance (in σ² units) to y units.
    fn to_y(&self, mean: f64, var: f64) -> Prediction {
        let h = &self.hyper;
        Prediction {
            mean: h.y_mean + h.y_scale * mean,
            std: h.y_scale * (h.signal_variance * var).sqrt(),
        }
    }
}

/// Maps a [`ModelError`] to the public error.
fn model_error(trend: Trend) -> impl Fn(ModelError) -> InterpolantError {
    move |e| match e {
        ModelError::Kernel(pivot) => InterpolantError::NotPositiveDefinite { pivot },
        ModelError::Trend => InterpolantError::TrendNotIdentifiable { trend },
    }
}

/// Checks the options' ranges.
fn check_options(opts: &InterpolantOptions) -> Result<(), InterpolantError> {
    let bad = |field, value| Err(InterpolantError::BadOption { field, value });
    let [lo, hi] = opts.length_scale_bounds;
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return bad("length_scale_bounds", if lo > 0.0 { hi } else { lo });
    }
    if opts.grid < 2 {
        return bad("grid", opts.grid as f64);
    }
    if let Warping::Kumaraswamy { min, max } = opts.warping {
        if !(min > 0.0 && min < 1.0) {
            return bad("warping.min", min);
        }
        if !(max > 1.0 && max.is_finite()) {
            return bad("warping.max", max);
        }
    }
    if opts.restarts == 0 {
        return bad("restarts", 0.0);
    }
    match opts.nugget {
        Nugget::Fixed(g) if !(g > 0.0 && g < 1.0) => bad("nugget", g),
        Nugget::Estimated { min, max } if !(min > 0.0 && max > min && max <= 1.0) => {
            bad("nugget", if min > 0.0 { max } else { min })
        }
        _ => Ok(()),
    }
}

/// Checks lengths, count and finiteness of the training data.
fn check_data(x: &[[f64; 2]], y: &[f64], trend: Trend) -> Result<(), InterpolantError> {
    if x.len() != y.len() {
        return Err(InterpolantError::LengthMismatch {
            x: x.len(),
            y: y.len(),
        });
    }
    let need = (trend.terms() + 1).max(3);
    if x.len() < need {
        return Err(InterpolantError::TooFewPoints { got: x.len(), need });
    }
    for (index, (&xi, &yi)) in x.iter().zip(y).enumerate() {
        if !(xi[0].is_finite() && xi[1].is_finite() && yi.is_finite()) {
            return Err(InterpolantError::NonFinite {
                index,
                x: xi,
                y: yi,
            });
        }
    }
    Ok(())
}

/// The bounding box of the inputs; an error if it is flat on an axis.
fn bounding_box(x: &[[f64; 2]]) -> Result<([f64; 2], [f64; 2]), InterpolantError> {
    let mut lo = x[0];
    let mut hi = x[0];
    for p in x {
        for d in 0..2 {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    for axis in 0..2 {
        if hi[axis] <= lo[axis] {
            return Err(InterpolantError::FlatAxis { axis });
        }
    }
    Ok((lo, hi))
}

/// Mean and population standard deviation of y (scale 1 if y is constant).
fn mean_and_scale(y: &[f64]) -> (f64, f64) {
    let n = y.len() as f64;
    let mean = y.iter().sum::<f64>() / n;
    let var = y.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
    let scale = var.sqrt();
    (mean, if scale > 0.0 { scale } else { 1.0 })
}

/// (y − ȳ) / s_y.
fn normalised_y(y: &[f64], mean: f64, scale: f64) -> Vec<f64> {
    y.iter().map(|v| (v - mean) / scale).collect()
}

/// The data in unit-box inputs and standardised outputs; an error on coinciding inputs.
fn normalise(
    x: &[[f64; 2]],
    y: &[f64],
    x_min: [f64; 2],
    x_max: [f64; 2],
    y_mean: f64,
    y_scale: f64,
) -> Result<Data, InterpolantError> {
    let u: Vec<[f64; 2]> = x
        .iter()
        .map(|p| [0, 1].map(|d| (p[d] - x_min[d]) / (x_max[d] - x_min[d])))
        .collect();
    for i in 0..u.len() {
        for j in 0..i {
            let d = (u[i][0] - u[j][0]).hypot(u[i][1] - u[j][1]);
            if d < 1e-9 {
                return Err(InterpolantError::Duplicate {
                    first: j,
                    second: i,
                    x: x[i],
                });
            }
        }
    }
    Ok(Data {
        u,
        ys: normalised_y(y, y_mean, y_scale),
    })
}

/// The search coordinates: (ln ℓ₁, ln ℓ₂), then ln g if estimated, then
/// (ln a₁, ln b₁, ln a₂, ln b₂) if warped.
struct Search {
    kernel: Kernel,
    trend: Trend,
    ln_ell: [f64; 2],
    ln_nugget: [f64; 2],
    /// Bounds of ln a and ln b; None without warping.
    ln_warp: Option<[f64; 2]>,
}

impl Search {
    fn new(opts: &InterpolantOptions) -> Self {
        let [lo, hi] = opts.length_scale_bounds;
        let (gmin, gmax) = match opts.nugget {
            Nugget::Fixed(g) => (g, g),
            Nugget::Estimated { min, max } => (min, max),
        };
        let ln_warp = match opts.warping {
            Warping::None => None,
            Warping::Kumaraswamy { min, max } => Some([min.ln(), max.ln()]),
        };
        Self {
            kernel: opts.kernel,
            trend: opts.trend,
            ln_ell: [lo.ln(), hi.ln()],
            ln_nugget: [gmin.ln(), gmax.ln()],
            ln_warp,
        }
    }

    /// The search point of ln ℓ and ln g (dropped if the nugget is fixed), unwarped
    /// (ln a = ln b = 0, the identity) if warping: the grid is searched unwarped.
    fn point(&self, ln_ell: [f64; 2], ln_g: f64) -> Vec<f64> {
        let mut z = ln_ell.to_vec();
        if self.estimates_nugget() {
            z.push(ln_g);
        }
        if self.ln_warp.is_some() {
            z.extend([0.0; 4]);
        }
        z
    }

    /// Index of the first warp coordinate in z.
    fn warp_at(&self) -> usize {
        2 + usize::from(self.estimates_nugget())
    }

    /// Grid levels of an estimated nugget: about one per decade, at least 3.
    fn nugget_levels(&self) -> usize {
        let decades = (self.ln_nugget[1] - self.ln_nugget[0]) / std::f64::consts::LN_10;
        (decades.ceil() as usize + 1).max(3)
    }

    fn estimates_nugget(&self) -> bool {
        self.ln_nugget[1] > self.ln_nugget[0]
    }

    /// The shape at search point z, clamped to the bounds.
    fn shape(&self, z: &[f64]) -> Shape {
        let clamp = |v: f64, b: [f64; 2]| v.clamp(b[0], b[1]).exp();
        let nugget = if self.estimates_nugget() {
            clamp(z[2], self.ln_nugget)
        } else {
            self.ln_nugget[0].exp()
        };
        let warp = match self.ln_warp {
            None => IDENTITY_WARP,
            Some(b) => {
                let k = self.warp_at();
                [0, 1].map(|d| [clamp(z[k + 2 * d], b), clamp(z[k + 2 * d + 1], b)])
            }
        };
        Shape {
            kernel: self.kernel,
            trend: self.trend,
            ell: [clamp(z[0], self.ln_ell), clamp(z[1], self.ln_ell)],
            nugget,
            warp,
        }
    }

    /// −(profiled restricted log likelihood) at z; +∞ where R is not positive definite.
    fn cost(&self, data: &Data, z: &[f64]) -> f64 {
        match Model::new(data, self.shape(z)) {
            Ok(m) => -m.ln_likelihood(m.sigma2_hat()),
            Err(_) => f64::INFINITY,
        }
    }
}

/// The starts of the warped search: the grid's best point `z` with the identity warp,
/// then with (ln a, ln b) = (d, d), (−d, −d), (d, −d), (−d, d) on both inputs (the warp
/// coordinates start at index `k`). The likelihood over the warp is multimodal: on the
/// 61-point 2 mm design the stop time's chain from the identity alone ends 2.0 lower in
/// ln L than the best of these five (docs/decisions.md, "Emulator input warping").
fn warp_starts(z: &[f64], k: usize, d: f64) -> Vec<Vec<f64>> {
    [[0.0, 0.0], [d, d], [-d, -d], [d, -d], [-d, d]]
        .iter()
        .map(|w| {
            let mut z = z.to_vec();
            for axis in 0..2 {
                z[k + 2 * axis..k + 2 * axis + 2].copy_from_slice(w);
            }
            z
        })
        .collect()
}

/// The hyper-parameters maximising the likelihood: grid, then Nelder–Mead (from five
/// warp starts when warping).
fn search_hyper(data: &Data, opts: &InterpolantOptions) -> Result<Shape, InterpolantError> {
    let s = Search::new(opts);
    let axis = |b: [f64; 2], k: usize| {
        (0..k)
            .map(|i| b[0] + (b[1] - b[0]) * i as f64 / (k - 1) as f64)
            .collect::<Vec<_>>()
    };
    let ells = axis(s.ln_ell, opts.grid);
    let nuggets = if s.estimates_nugget() {
        axis(s.ln_nugget, s.nugget_levels())
    } else {
        vec![s.ln_nugget[0]]
    };
    let mut best: Option<(Vec<f64>, f64)> = None;
    for &a in &ells {
        for &b in &ells {
            for &g in &nuggets {
                let z = s.point([a, b], g);
                let c = s.cost(data, &z);
                let better = match &best {
                    None => c.is_finite(),
                    Some((_, bc)) => c < *bc,
                };
                if better {
                    best = Some((z, c));
                }
            }
        }
    }
    let Some((start, _)) = best else {
        // Every grid point failed: report the failure at the best-conditioned one
        // (shortest length scales, largest nugget).
        let z = s.point([s.ln_ell[0]; 2], s.ln_nugget[1]);
        return Err(Model::new(data, s.shape(&z)).err().map_or(
            InterpolantError::NotPositiveDefinite { pivot: 0 },
            model_error(opts.trend),
        ));
    };
    let cell = (s.ln_ell[1] - s.ln_ell[0]) / (opts.grid - 1) as f64;
    let mut step = vec![cell, cell];
    if s.estimates_nugget() {
        step.push((s.ln_nugget[1] - s.ln_nugget[0]) / (s.nugget_levels() - 1) as f64);
    }
    let (runs, inits) = match s.ln_warp {
        None => (1, vec![start]),
        Some(b) => {
            // A quarter of the warp's range across the first simplex, and as far from
            // the identity in each of the four warp starts.
            let d = (b[1] - b[0]) / 4.0;
            step.extend([d; 4]);
            (opts.restarts, warp_starts(&start, s.warp_at(), d))
        }
    };
    // From each start its chain of Nelder–Mead runs; the highest likelihood at the
    // chains' ends wins (the first start on a tie).
    let mut best: Option<(Vec<f64>, f64)> = None;
    for mut z in inits {
        let mut c = f64::INFINITY;
        for _ in 0..runs {
            (z, c) = nelder_mead::minimise(&mut |z| s.cost(data, z), &z, &step, opts.iterations);
        }
        if best.as_ref().is_none_or(|(_, bc)| c < *bc) {
            best = Some((z, c));
        }
    }
    let (z, _) = best.expect("at least one start");
    Ok(s.shape(&z))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::emulator::design::{design_points, DesignSpec};

    /// The shape of the real problem in log space: ln spread (m) with spread ∝ τy^(−1/5)
    /// and a weak, wavy dependence on η; a = ln τy, b = ln η.
    fn ln_spread(a: f64, b: f64) -> f64 {
        0.25f64.ln() - 0.2 * a + 0.02 * b + 0.01 * (3.0 * b).sin()
    }

    /// A deterministic stand-in for the particle noise of MPS spreads: uniform in ±1.
    fn hash_noise(a: f64, b: f64) -> f64 {
        let h = (12.9898 * a + 78.233 * b).sin() * 43758.5453;
        2.0 * (h - h.floor()) - 1.0
    }

    /// [`ln_spread`] with ±0.3 % uniform noise (standard deviation 0.003/√3 = 1.73e-3).
    fn noisy_ln_spread(a: f64, b: f64) -> f64 {
        ln_spread(a, b) + 0.003 * hash_noise(a, b)
    }

    /// The first n points of the default design as (ln τy, ln η) and f there.
    fn design_data(n: usize, f: fn(f64, f64) -> f64) -> (Vec<[f64; 2]>, Vec<f64>) {
        let spec = DesignSpec {
            points: n,
            ..DesignSpec::default()
        };
        let x: Vec<[f64; 2]> = design_points(&spec)
            .iter()
            .map(|p| [p.yield_stress_pa.ln(), p.plastic_viscosity_pa_s.ln()])
            .collect();
        let y = x.iter().map(|p| f(p[0], p[1])).collect();
        (x, y)
    }

    /// RMS and max of the relative LOO error of exp(y) against exp(target):
    /// exp(μ₋ᵢ − targetᵢ) − 1.
    fn rel_errors(loo: &[Prediction], target: &[f64]) -> (f64, f64) {
        let rel: Vec<f64> = loo
            .iter()
            .zip(target)
            .map(|(p, t)| (p.mean - t).exp_m1())
            .collect();
        let rms = (rel.iter().map(|e| e * e).sum::<f64>() / rel.len() as f64).sqrt();
        (rms, rel.iter().fold(0.0f64, |m, e| m.max(e.abs())))
    }

    /// Fit with `o` on the first n design points of f; LOO (rms, max) relative errors.
    fn loo_of(n: usize, f: fn(f64, f64) -> f64, o: &InterpolantOptions) -> (Interpolant, f64, f64) {
        let (x, y) = design_data(n, f);
        let gp = Interpolant::fit(&x, &y, o).unwrap();
        let (rms, max) = rel_errors(&gp.leave_one_out(), &y);
        eprintln!(
            "{:?} {:?} {:?} n={n}: LOO rms {rms:.3e} max {max:.3e}, ell {:?}, g {:.1e}",
            o.kernel,
            o.trend,
            o.nugget,
            gp.hyper().length_scales,
            gp.hyper().nugget
        );
        (gp, rms, max)
    }

    fn opts(kernel: Kernel, trend: Trend, nugget: Nugget) -> InterpolantOptions {
        InterpolantOptions {
            kernel,
            trend,
            nugget,
            ..InterpolantOptions::default()
        }
    }

    /// `got` within `rel` of `want` (a recorded value).
    fn near(got: f64, want: f64, rel: f64) -> bool {
        (got / want - 1.0).abs() <= rel
    }

    #[test]
    fn closed_form_loo_matches_refitting_without_the_point() {
        // Hyper-parameters fixed, β re-estimated: the closed form is exact, so the two
        // agree to rounding. Measured: ≤ 4e-15 (Matérn, linear trend), ≤ 2e-9 (squared
        // exponential, constant trend: length scales at the upper bound, R ill
        // conditioned) in the mean; ≤ 1e-14 σ² in the variance.
        let (x, y) = design_data(24, ln_spread);
        for kernel in [Kernel::Matern52, Kernel::SquaredExponential] {
            for trend in [Trend::Linear, Trend::Constant] {
                let gp = Interpolant::fit(&x, &y, &opts(kernel, trend, Nugget::default())).unwrap();
                let (s_y, sigma2) = (gp.hyper().y_scale, gp.hyper().signal_variance);
                let loo = gp.leave_one_out();
                let mut worst = (0.0f64, 0.0f64);
                for i in 0..x.len() {
                    let others = || (0..x.len()).filter(move |&j| j != i);
                    let xs: Vec<[f64; 2]> = others().map(|j| x[j]).collect();
                    let ys: Vec<f64> = others().map(|j| y[j]).collect();
                    let refit = Interpolant::fit_with_hyper(&xs, &ys, gp.hyper());
                    let p = refit.unwrap().predict(x[i]);
                    worst.0 = worst.0.max((p.mean - loo[i].mean).abs() / s_y);
                    let dvar = (p.std * p.std - loo[i].std * loo[i].std).abs();
                    worst.1 = worst.1.max(dvar / (sigma2 * s_y * s_y));
                }
                eprintln!(
                    "{kernel:?} {trend:?}: LOO vs refit |dmu|/s_y {:.1e}, |dvar|/sigma2 {:.1e}",
                    worst.0, worst.1
                );
                assert!(
                    worst.0 < 1e-8 && worst.1 < 1e-12,
                    "{kernel:?} {trend:?}: {worst:?}"
                );
                if (kernel, trend) == (Kernel::Matern52, Trend::Linear) {
                    assert!(worst.0 < 1e-12, "default options: {worst:?}");
                }
            }
        }
    }

    #[test]
    fn loo_error_falls_as_the_design_grows() {
        // Default options (Matérn 5/2, linear trend, nugget 1e-8) on ln_spread: the LOO
        // relative error of the spread itself, exp(μ₋ᵢ − yᵢ) − 1, recorded (rms, max)
        // at 16 / 24 / 48 points, within 25 %.
        let want = [
            (16, 1.560e-3, 3.567e-3),
            (24, 3.018e-4, 7.031e-4),
            (48, 1.007e-4, 4.106e-4),
        ];
        let mut last = f64::INFINITY;
        for (n, rms_want, max_want) in want {
            let (_, rms, max) = loo_of(n, ln_spread, &InterpolantOptions::default());
            assert!(
                near(rms, rms_want, 0.25) && near(max, max_want, 0.25),
                "n={n}: {rms:e} {max:e}"
            );
            assert!(rms < last, "n={n}: LOO rms {rms:e} not below {last:e}");
            last = rms;
        }
    }

    #[test]
    fn squared_exponential_wins_on_smooth_data_matern_on_noisy_data() {
        // Recorded LOO rms at 48 points, nugget fixed at 1e-8. Smooth ln_spread:
        // squared exponential 2.90e-5 vs Matérn 1.01e-4. With ±0.3 % noise the squared
        // exponential chases it (length scale 0.33 → 0.06 in the unit box) and loses:
        // 3.86e-3 vs Matérn 2.49e-3. MPS spreads are noisy: Matérn is the default.
        let n = Nugget::default();
        let (_, se, _) = loo_of(
            48,
            ln_spread,
            &opts(Kernel::SquaredExponential, Trend::Linear, n),
        );
        let (_, ma, _) = loo_of(48, ln_spread, &opts(Kernel::Matern52, Trend::Linear, n));
        assert!(
            near(se, 2.897e-5, 0.25) && se < ma,
            "smooth: SE {se:e} Matérn {ma:e}"
        );
        let (_, se, _) = loo_of(
            48,
            noisy_ln_spread,
            &opts(Kernel::SquaredExponential, Trend::Linear, n),
        );
        let (_, ma, _) = loo_of(
            48,
            noisy_ln_spread,
            &opts(Kernel::Matern52, Trend::Linear, n),
        );
        assert!(
            near(se, 3.859e-3, 0.25) && near(ma, 2.489e-3, 0.25),
            "noisy: SE {se:e} Matérn {ma:e}"
        );
        // A constant trend needs far more points for the same error (rms 1.87e-3 at 48).
        let (_, c, _) = loo_of(48, ln_spread, &opts(Kernel::Matern52, Trend::Constant, n));
        assert!(near(c, 1.865e-3, 0.25), "constant trend: {c:e}");
    }

    #[test]
    fn estimated_nugget_recovers_the_noise_level() {
        // ±0.3 % uniform noise has standard deviation 1.73e-3 in ln spread; the fitted
        // nugget gives 1.77e-3 (recorded, within 20 %), and the LOO prediction of the
        // noiseless truth (rms 1.08e-3) is better than of the noisy data (2.30e-3).
        let o = opts(
            Kernel::Matern52,
            Trend::Linear,
            Nugget::Estimated {
                min: 1e-8,
                max: 1.0,
            },
        );
        let (gp, rms, _) = loo_of(48, noisy_ln_spread, &o);
        let h = gp.hyper();
        let noise = (h.nugget * h.signal_variance).sqrt() * h.y_scale;
        assert!(near(noise, 0.003 / 3f64.sqrt(), 0.2), "noise std {noise:e}");
        let truth: Vec<f64> = gp.inputs().iter().map(|p| ln_spread(p[0], p[1])).collect();
        let (rms_truth, _) = rel_errors(&gp.leave_one_out(), &truth);
        assert!(
            near(rms, 2.299e-3, 0.25) && near(rms_truth, 1.082e-3, 0.25),
            "{rms:e} {rms_truth:e}"
        );
        // The LOO standard deviations are calibrated: RMS z-score 1.00 (within 0.2).
        let z2: f64 = gp
            .leave_one_out()
            .iter()
            .zip(gp.outputs())
            .map(|(p, y)| ((p.mean - y) / p.std).powi(2))
            .sum();
        assert!(
            ((z2 / 48.0).sqrt() - 1.0).abs() < 0.2,
            "z rms {}",
            (z2 / 48.0).sqrt()
        );
    }

    #[test]
    fn interpolates_the_design_points_to_the_nugget_level() {
        let (x, y) = design_data(48, ln_spread);
        let gp = Interpolant::fit(&x, &y, &InterpolantOptions::default()).unwrap();
        let s_y = gp.hyper().y_scale;
        for (xi, yi) in x.iter().zip(&y) {
            let p = gp.predict(*xi);
            // Residual ≈ g σ² |α| ≪ 1e-6 s_y; std ≈ √g σ s_y = 1e-4 σ s_y.
            assert!(
                (p.mean - yi).abs() < 1e-6 * s_y,
                "{xi:?}: {} vs {yi}",
                p.mean
            );
            assert!(
                p.std < 2e-4 * gp.hyper().signal_std_y(),
                "{xi:?}: std {}",
                p.std
            );
        }
        // Between points the std is larger, and covers the actual error.
        let q = [(1.0f64).ln() + 1.0, (0.01f64).ln() + 0.05];
        let p = gp.predict(q);
        let err = (p.mean - ln_spread(q[0], q[1])).abs();
        assert!(
            p.std > 1e-3 * gp.hyper().signal_std_y() && err < 3.0 * p.std,
            "{p:?} err {err:e}"
        );
    }

    /// The 2 mm design's stop times at 61 points (a fixture: the design grown to 61 of
    /// 64 points, whose likelihood over the warp has two optima).
    fn stop_time_61() -> (Vec<[f64; 2]>, Vec<f64>) {
        include_str!("testdata/stop-time-61.csv")
            .lines()
            .filter(|l| !l.starts_with('#'))
            .map(|l| {
                let v: Vec<f64> = l.split(',').map(|f| f.parse().unwrap()).collect();
                ([v[0], v[1]], v[2])
            })
            .unzip()
    }

    #[test]
    fn the_warp_starts_find_the_higher_of_two_likelihood_optima() {
        let (x, y) = stop_time_61();
        assert_eq!(x.len(), 61);
        let o = InterpolantOptions {
            nugget: Nugget::Estimated {
                min: 1e-8,
                max: 1.0,
            },
            warping: Warping::Kumaraswamy { min: 0.2, max: 5.0 },
            ..Default::default()
        };
        let f = Interpolant::fit(&x, &y, &o).unwrap();
        // From the identity warp alone the search ended at ln L = 40.981 (τy warp
        // a = 0.84, b = 1.65; LOO 0.028 s RMS); the best of the five starts is 42.983
        // (recorded, 1e-9), with the τy warp a = 2.15, b = 5 (the 60-point fit's: 1.95, 2.82).
        let h = f.hyper();
        assert!(
            (h.ln_marginal_likelihood / 42.98263585683908 - 1.0).abs() < 1e-9,
            "{}",
            h.ln_marginal_likelihood
        );
        assert!(h.warp[0][0] > 1.5 && h.warp[0][1] > 2.0, "{:?}", h.warp);
    }

    #[test]
    fn fit_is_deterministic_and_survives_json() {
        let (x, y) = design_data(24, noisy_ln_spread);
        let o = opts(
            Kernel::Matern52,
            Trend::Linear,
            Nugget::Estimated {
                min: 1e-8,
                max: 1.0,
            },
        );
        let a = Interpolant::fit(&x, &y, &o).unwrap();
        let b = Interpolant::fit(&x, &y, &o).unwrap();
        assert_eq!(a.hyper(), b.hyper());
        let json = serde_json::to_string(&a).unwrap();
        let c: Interpolant = serde_json::from_str(&json).unwrap();
        assert_eq!(a.hyper(), c.hyper());
        let q = [2.0, -1.0];
        assert_eq!(a.predict(q), c.predict(q));
        assert_eq!(a.leave_one_out(), c.leave_one_out());
    }

    #[test]
    fn bad_training_data_is_refused() {
        let o = InterpolantOptions::default();
        let (x, y) = design_data(8, ln_spread);
        let err = |x: &[[f64; 2]], y: &[f64]| Interpolant::fit(x, y, &o).unwrap_err();
        assert_eq!(
            err(&x[..3], &y[..3]),
            InterpolantError::TooFewPoints { got: 3, need: 4 }
        );
        let c = opts(Kernel::Matern52, Trend::Constant, Nugget::default());
        assert!(Interpolant::fit(&x[..3], &y[..3], &c).is_ok());
        assert_eq!(
            err(&x, &y[..7]),
            InterpolantError::LengthMismatch { x: 8, y: 7 }
        );
        let mut yn = y.clone();
        yn[5] = f64::NAN;
        assert!(matches!(
            err(&x, &yn),
            InterpolantError::NonFinite { index: 5, .. }
        ));
        let mut xd = x.clone();
        xd[6] = xd[4];
        assert!(matches!(
            err(&xd, &y),
            InterpolantError::Duplicate {
                first: 4,
                second: 6,
                ..
            }
        ));
        let flat: Vec<[f64; 2]> = (0..5).map(|i| [i as f64, 1.0]).collect();
        assert_eq!(err(&flat, &y[..5]), InterpolantError::FlatAxis { axis: 1 });
        let line: Vec<[f64; 2]> = (0..5).map(|i| [i as f64, 2.0 * i as f64]).collect();
        assert_eq!(
            err(&line, &y[..5]),
            InterpolantError::TrendNotIdentifiable {
                trend: Trend::Linear
            }
        );
        // Near-constant correlation with no nugget to speak of: R is singular.
        let singular = InterpolantOptions {
            kernel: Kernel::SquaredExponential,
            nugget: Nugget::Fixed(1e-300),
            length_scale_bounds: [1e4, 1e5],
            ..o
        };
        assert!(matches!(
            Interpolant::fit(&x, &y, &singular),
            Err(InterpolantError::NotPositiveDefinite { .. })
        ));
        let bad = InterpolantOptions {
            nugget: Nugget::Fixed(0.0),
            ..o
        };
        assert!(matches!(
            Interpolant::fit(&x, &y, &bad),
            Err(InterpolantError::BadOption {
                field: "nugget",
                ..
            })
        ));
        for (warping, field) in [
            (Warping::Kumaraswamy { min: 1.0, max: 5.0 }, "warping.min"),
            (Warping::Kumaraswamy { min: 0.2, max: 1.0 }, "warping.max"),
        ] {
            let bad = InterpolantOptions { warping, ..o };
            assert!(
                matches!(
                    Interpolant::fit(&x, &y, &bad),
                    Err(InterpolantError::BadOption { field: f, .. }) if f == field
                ),
                "{field}"
            );
        }
        let bad = InterpolantOptions { restarts: 0, ..o };
        assert!(matches!(
            Interpolant::fit(&x, &y, &bad),
            Err(InterpolantError::BadOption {
                field: "restarts",
                ..
            })
        ));
    }

    /// The kind of non-stationarity of the MPS spread: a steep rise towards low η (the
    /// inertial regime), flat above; a = ln τy, b = ln η (η from 0.01 to 5 Pa·s).
    fn inertial_ln_spread(a: f64, b: f64) -> f64 {
        ln_spread(a, b) + 0.3 * (-(b - 0.01f64.ln()) * 2.0).exp()
    }

    fn warped(trend: Trend) -> InterpolantOptions {
        InterpolantOptions {
            warping: Warping::Kumaraswamy { min: 0.2, max: 5.0 },
            ..opts(
                Kernel::Matern52,
                trend,
                Nugget::Estimated {
                    min: 1e-8,
                    max: 1.0,
                },
            )
        }
    }

    #[test]
    fn the_warp_maps_the_unit_interval_onto_itself_monotonically() {
        assert_eq!(kumaraswamy(-0.5, [1.0, 1.0]), -0.5);
        assert_eq!(kumaraswamy(1.5, [1.0, 1.0]), 1.5);
        for ab in [[0.3, 1.0], [0.6, 2.5], [4.0, 0.25]] {
            assert_eq!(kumaraswamy(0.0, ab), 0.0);
            assert_eq!(kumaraswamy(1.0, ab), 1.0);
            assert_eq!(kumaraswamy(-0.2, ab), 0.0);
            assert_eq!(kumaraswamy(1.2, ab), 1.0);
            let w: Vec<f64> = (0..=20).map(|i| kumaraswamy(i as f64 / 20.0, ab)).collect();
            assert!(w.windows(2).all(|p| p[1] > p[0]), "{ab:?}: {w:?}");
        }
        // a < 1 stretches the low end: w(0.1) = 1 − (1 − 0.1^0.5) = 0.316 at b = 1.
        assert!((kumaraswamy(0.1, [0.5, 1.0]) - 0.1f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn warping_learns_a_steep_low_end_and_cuts_the_loo_error() {
        // On 48 design points of a function that rises steeply towards low η, the warp
        // stretches the low-η end (a₂ < 1) and leaves τy's axis alone (a₁ = b₁ = 1.000),
        // and the LOO error falls 2.5×. Recorded: unwarped RMS 1.432e-3 (max 6.68e-3);
        // warped 5.75e-4 (3.36e-3), a₂ = 0.426, b₂ = 0.751; tolerance 25 % (the
        // optimiser's end point).
        let plain = opts(
            Kernel::Matern52,
            Trend::Linear,
            Nugget::Estimated {
                min: 1e-8,
                max: 1.0,
            },
        );
        let (_, rms_plain, max_plain) = loo_of(48, inertial_ln_spread, &plain);
        let (gp, rms_warp, max_warp) = loo_of(48, inertial_ln_spread, &warped(Trend::Linear));
        let warp = gp.hyper().warp;
        eprintln!("plain {rms_plain:e} {max_plain:e} warped {rms_warp:e} {max_warp:e} {warp:?}");
        assert!(
            near(rms_plain, 1.432e-3, 0.25) && near(max_plain, 6.68e-3, 0.25),
            "{rms_plain:e} {max_plain:e}"
        );
        assert!(
            near(rms_warp, 5.75e-4, 0.25) && near(max_warp, 3.36e-3, 0.25),
            "{rms_warp:e} {max_warp:e}"
        );
        assert!(
            warp[1][0] < 0.55 && (warp[0][0] - 1.0).abs() < 0.05,
            "{warp:?}"
        );
    }

    #[test]
    fn quadratic_trend_reproduces_a_quadratic_exactly() {
        // y a full quadratic in the unit-box inputs: the GLS trend takes all of it, the
        // residual process is zero, and the LOO predictions equal the data to rounding.
        let (x, _) = design_data(24, ln_spread);
        let (lo, hi) = bounding_box(&x).unwrap();
        let u = |p: [f64; 2]| [0, 1].map(|d| (p[d] - lo[d]) / (hi[d] - lo[d]));
        let q = |p: [f64; 2]| {
            let [u1, u2] = u(p);
            0.3 - 0.5 * u1 + 0.2 * u2 + 0.7 * u1 * u1 - 0.4 * u1 * u2 + 0.1 * u2 * u2
        };
        let y: Vec<f64> = x.iter().map(|&p| q(p)).collect();
        let o = opts(Kernel::Matern52, Trend::Quadratic, Nugget::default());
        let gp = Interpolant::fit(&x, &y, &o).unwrap();
        let worst = gp
            .leave_one_out()
            .iter()
            .zip(&y)
            .map(|(p, y)| (p.mean - y).abs())
            .fold(0.0f64, f64::max);
        assert!(worst < 1e-9, "{worst:e}");
        let mid = [(lo[0] + hi[0]) / 2.0, lo[1] + 0.3 * (hi[1] - lo[1])];
        assert!((gp.predict(mid).mean - q(mid)).abs() < 1e-9);
        // A linear trend leaves the curvature to the GP: visibly worse.
        let lin = Interpolant::fit(
            &x,
            &y,
            &opts(Kernel::Matern52, Trend::Linear, Nugget::default()),
        );
        let worst_lin = lin
            .unwrap()
            .leave_one_out()
            .iter()
            .zip(&y)
            .map(|(p, y)| (p.mean - y).abs())
            .fold(0.0f64, f64::max);
        assert!(worst_lin > 1e-4, "{worst_lin:e}");
    }

    #[test]
    fn warped_fit_is_deterministic_and_survives_json() {
        let (x, y) = design_data(24, inertial_ln_spread);
        let o = warped(Trend::Quadratic);
        let a = Interpolant::fit(&x, &y, &o).unwrap();
        let b = Interpolant::fit(&x, &y, &o).unwrap();
        assert_eq!(a.hyper(), b.hyper());
        assert_ne!(a.hyper().warp, IDENTITY_WARP);
        let c: Interpolant = serde_json::from_str(&serde_json::to_string(&a).unwrap()).unwrap();
        assert_eq!(a.hyper(), c.hyper());
        for q in [[2.0, -1.0], [0.5, -4.0]] {
            assert_eq!(a.predict(q), c.predict(q));
        }
        assert_eq!(a.leave_one_out(), c.leave_one_out());
    }
}
