//! The 1-D consolidating column in material (Lagrangian) coordinates, advanced by
//! backward Euler with a semismooth Newton method per step.
//!
//! The column is cut into N cells of equal solid volume Δm = φ0 H0 / N per unit area;
//! cell i (0 at the closed base) has thickness h_i, solid fraction φ_i = Δm / h_i and
//! network stress σ_i. The solids velocity through the face j between cells j−1 and j is
//!
//! u_j = −a(φ_{j−1}) (Δρ g + (σ_j − σ_{j−1}) / Δm),  a = k(φ) φ / μ,
//!
//! (Darcy's law with zero net volume flux, F = φ u = −(kφ/μ)(Δρ g φ + ∂σ/∂z), written with
//! ∂/∂z = φ ∂/∂m), u_0 = 0 at the base and σ = 0 at the mud line, half a cell above the
//! top cell centre. The mobility is taken from the cell below the face (upwind for the
//! settling wave, which runs up the material coordinate). Each cell obeys
//! h_i^{n+1} = h_i^n + Δt (u_{i+1} − u_i) and the constitutive graph of the network:
//!
//! * below the gel point (σ = 0) the suspension may thicken or thin freely (Kynch);
//! * a network cell cannot carry tension and cannot swell (σ ≥ 0, h ≤ h^n);
//! * while σ < Py(φ^n, t^{n+1}) it does not deform (it is frozen: the ageing of Py
//!   freezes a network that stiffens faster than it is loaded);
//! * where it yields, σ = Py(φ^{n+1}, t^{n+1}).
//!
//! The graph is a monotone curve in the (h, σ) plane, parametrised by one unknown x per
//! cell: x < 0 the free branch (σ = 0, h = h_c − x L), 0 ≤ x ≤ Py(φ_c) the frozen one
//! (h = h_c, σ = x), x > Py(φ_c) the yielding one (σ = x, h = Δm / Φ(x)), with
//! h_c = min(h^n, Δm/φg) and Φ the inverse of Py. The residuals are tridiagonal in x;
//! Newton's Jacobian (exact, including the mobility's dependence on h) is an M-matrix, so
//! each step is a Thomas solve. Solids volume is conserved exactly (it is the
//! coordinate); the clear-water height is H0 − Σ h_i, without a front to smear.

use super::laws::{Permeability, YieldScale, YieldShape};
use super::tridiag::solve_tridiagonal;

/// What the column needs to know about the material.
pub struct ColumnLaws<'a> {
    /// k(φ).
    pub permeability: Permeability,
    /// f(φ) of Py = P(t) f(φ).
    pub shape: YieldShape,
    /// P(t).
    pub scale: &'a dyn YieldScale,
    /// Viscosity of the pore water μ (Pa·s).
    pub water_viscosity_pa_s: f64,
    /// Solids density minus water density Δρ (kg/m³; > 0).
    pub buoyant_density_kg_m3: f64,
    /// Gravity g (m/s²).
    pub gravity_m_s2: f64,
}

/// Discretisation of the column.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColumnGrid {
    /// Fill height H0 (m).
    pub fill_height_m: f64,
    /// Initial (uniform) solid fraction φ0 (–).
    pub initial_solid_fraction: f64,
    /// Cells N.
    pub cells: usize,
    /// Material age at the start (s).
    pub age_at_start_s: f64,
    /// Largest time step (s).
    pub max_time_step_s: f64,
}

/// Why a step could not be taken.
#[derive(Clone, Debug, PartialEq)]
pub struct StepFailure {
    /// Time since the start (s) at the beginning of the failed step.
    pub time_s: f64,
    /// The step (s) at which it gave up.
    pub time_step_s: f64,
    /// The cell with the largest residual (0 = base).
    pub cell: usize,
    /// What happened.
    pub reason: String,
}

/// Newton tolerance on the thickness residual, relative to the initial cell thickness.
const TOLERANCE: f64 = 1e-11;
/// Newton iterations before the step is retried with a quarter of the step.
const MAX_NEWTON: usize = 100;
/// Newton iterations in which a step that changes branches is taken whole; later ones
/// must lower the residual (no cycling between branches).
const FREE_BRANCH_CHANGES: usize = 30;
/// Smallest step (s) before a failure is reported.
const MIN_STEP_S: f64 = 1e-6;

/// The size of a residual.
#[derive(Clone, Copy, Debug)]
struct Merit {
    sum_sq: f64,
    max: f64,
    cell: usize,
}

/// One point of the constitutive graph of a cell.
#[derive(Clone, Copy, Debug, Default)]
struct GraphPoint {
    h: f64,
    dh: f64,
    sigma: f64,
    dsigma: f64,
}

/// The state of the column.
pub struct Column<'a> {
    laws: ColumnLaws<'a>,
    grid: ColumnGrid,
    dm: f64,
    /// Thickness of each cell (m), base to top.
    h: Vec<f64>,
    /// Network stress of each cell (Pa).
    sigma: Vec<f64>,
    time_s: f64,
    next_step_s: f64,
    steps: u64,
    newton_iterations: u64,
    retries: u64,
    // Per-step work arrays.
    h_c: Vec<f64>,
    p_c: Vec<f64>,
    slope: Vec<f64>,
    x: Vec<f64>,
    trial: Vec<f64>,
    delta: Vec<f64>,
    side: Vec<bool>,
    trial_side: Vec<bool>,
    target_side: Vec<bool>,
    /// Buoyant weight of all solids per area, the stress scale (Pa).
    sigma_ref: f64,
    pts: Vec<GraphPoint>,
    res: Vec<f64>,
    lower: Vec<f64>,
    diag: Vec<f64>,
    upper: Vec<f64>,
    work: Vec<f64>,
}

impl<'a> Column<'a> {
    /// A column filled uniformly at φ0, unloaded (σ = 0). The inputs are assumed valid
    /// (the parameter structs check them).
    pub fn new(laws: ColumnLaws<'a>, grid: ColumnGrid) -> Self {
        let n = grid.cells;
        let dm = grid.initial_solid_fraction * grid.fill_height_m / n as f64;
        let z = vec![0.0; n];
        let sigma_ref = laws.buoyant_density_kg_m3
            * laws.gravity_m_s2
            * grid.initial_solid_fraction
            * grid.fill_height_m;
        Self {
            h: vec![dm / grid.initial_solid_fraction; n],
            sigma: z.clone(),
            laws,
            grid,
            dm,
            time_s: 0.0,
            next_step_s: grid.max_time_step_s.min(1.0),
            steps: 0,
            newton_iterations: 0,
            retries: 0,
            h_c: z.clone(),
            p_c: z.clone(),
            slope: z.clone(),
            x: z.clone(),
            trial: z.clone(),
            delta: z.clone(),
            side: vec![true; n],
            trial_side: vec![true; n],
            target_side: vec![true; n],
            sigma_ref,
            pts: vec![GraphPoint::default(); n],
            res: z.clone(),
            lower: z.clone(),
            diag: z.clone(),
            upper: z.clone(),
            work: z,
        }
    }

    /// Time since the start (s).
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Steps taken, Newton iterations over all steps, and retried steps.
    pub fn counters(&self) -> (u64, u64, u64) {
        (self.steps, self.newton_iterations, self.retries)
    }

    /// Solid volume per unit area of one cell Δm (m).
    pub fn cell_solid_volume_m(&self) -> f64 {
        self.dm
    }

    /// Cell thicknesses (m), base to top.
    pub fn thicknesses_m(&self) -> &[f64] {
        &self.h
    }

    /// Network stresses (Pa), base to top.
    pub fn stresses_pa(&self) -> &[f64] {
        &self.sigma
    }

    /// Solid volume per unit area below height `z_m` (m): whole cells, and the share
    /// of the cell that holds `z_m` (uniform within a cell).
    pub fn solid_below_m(&self, z_m: f64) -> f64 {
        let mut top = 0.0;
        for (k, &h) in self.h.iter().enumerate() {
            if z_m < top + h {
                return self.dm * (k as f64 + ((z_m - top) / h).max(0.0));
            }
            top += h;
        }
        self.dm * self.h.len() as f64
    }

    /// Height of the mud line (the top of the solids) (m).
    pub fn height_m(&self) -> f64 {
        self.h.iter().sum()
    }

    /// Clear water on top as a percentage of the fill height.
    pub fn bleeding_percent(&self) -> f64 {
        100.0 * (1.0 - self.height_m() / self.grid.fill_height_m)
    }

    /// Advance to `t_end_s` (s since the start).
    pub fn advance_to(&mut self, t_end_s: f64) -> Result<(), StepFailure> {
        while self.time_s < t_end_s * (1.0 - 1e-15) {
            let dt = self
                .next_step_s
                .min(self.grid.max_time_step_s)
                .min(t_end_s - self.time_s);
            match self.try_step(dt) {
                Ok(iterations) => {
                    self.commit(dt);
                    let grow = if iterations <= 8 { 2.0 } else { 1.0 };
                    self.next_step_s =
                        (self.next_step_s.max(dt) * grow).min(self.grid.max_time_step_s);
                }
                Err(_) if dt > MIN_STEP_S => {
                    self.retries += 1;
                    self.next_step_s = 0.25 * dt;
                }
                Err(f) => return Err(f),
            }
        }
        Ok(())
    }

    /// Accept the trial state `x` as the state at time + dt.
    fn commit(&mut self, dt: f64) {
        for i in 0..self.grid.cells {
            let p = self.pts[i];
            self.h[i] = p.h;
            self.sigma[i] = p.sigma;
        }
        self.time_s += dt;
        self.steps += 1;
    }

    /// Set up the graphs of the step to age `age` (h_c, Py(φ_c), the free branch slope)
    /// and the initial guess from the present state.
    fn prepare(&mut self, scale: f64) {
        let shape = self.laws.shape;
        let h_gel = self.dm / shape.gel_point;
        let sigma_ref = self.sigma_ref;
        for i in 0..self.grid.cells {
            let hc = self.h[i].min(h_gel);
            self.h_c[i] = hc;
            self.p_c[i] = if self.h[i] < h_gel {
                scale * shape.f(self.dm / hc)
            } else {
                0.0
            };
            self.slope[i] = hc / sigma_ref;
            self.x[i] = if self.h[i] > hc {
                -(self.h[i] - hc) / self.slope[i]
            } else {
                self.sigma[i].max(0.0)
            };
            self.side[i] = true;
        }
    }

    /// The graph point of cell `i` at parameter `x` with yield scale `scale`; at a
    /// breakpoint (x = 0 or x = Py(φ_c)) `upper` picks the branch above it.
    fn graph(&self, i: usize, x: f64, upper: bool, scale: f64) -> GraphPoint {
        let pc = self.p_c[i];
        let free = x < 0.0 || (x == 0.0 && !upper);
        let frozen = !free && (x < pc || (x == pc && !upper));
        if free {
            GraphPoint {
                h: self.h_c[i] - x * self.slope[i],
                dh: -self.slope[i],
                sigma: 0.0,
                dsigma: 0.0,
            }
        } else if frozen {
            GraphPoint {
                h: self.h_c[i],
                dh: 0.0,
                sigma: x,
                dsigma: 1.0,
            }
        } else {
            let shape = self.laws.shape;
            let phi = shape.inverse(x, scale).max(self.dm / self.h_c[i]);
            GraphPoint {
                h: self.dm / phi,
                dh: -self.dm / (phi * phi) * shape.inverse_derivative(x, scale),
                sigma: x,
                dsigma: 1.0,
            }
        }
    }

    /// Move cell `i` from `x` by `d`, stopping at the first breakpoint crossed (0 or
    /// Py(φ_c)); returns the new parameter and the side flag for the next linearisation.
    fn clip(&self, i: usize, x: f64, d: f64) -> (f64, bool) {
        let t = x + d;
        let pc = self.p_c[i];
        if d > 0.0 {
            for b in [0.0, pc] {
                if x < b && b < t {
                    return (b, true);
                }
            }
            (t, true)
        } else {
            for b in [pc, 0.0] {
                if t < b && b < x {
                    return (b, false);
                }
            }
            (t, false)
        }
    }

    /// Mobility a(h) = k φ / μ of a cell of thickness h and its derivative da/dh.
    fn mobility(&self, h: f64) -> (f64, f64) {
        let phi = self.dm / h;
        let (kp, dkp) = self.laws.permeability.k_phi(phi);
        let mu = self.laws.water_viscosity_pa_s;
        (kp / mu, -dkp * phi / (h * mu))
    }

    /// Fill the graph points and residuals at `x` (at `self.trial` when `use_trial`), with
    /// the Jacobian when `jacobian`; returns the squared 2-norm of the scaled residual, its
    /// largest scaled entry and that entry's cell.
    fn residual(&mut self, use_trial: bool, scale: f64, dt: f64, jacobian: bool) -> Merit {
        let n = self.grid.cells;
        for i in 0..n {
            let (x, up) = if use_trial {
                (self.trial[i], self.trial_side[i])
            } else {
                (self.x[i], self.side[i])
            };
            self.pts[i] = self.graph(i, x, up, scale);
        }
        let w = self.laws.buoyant_density_kg_m3 * self.laws.gravity_m_s2;
        let dm = self.dm;
        for i in 0..n {
            self.res[i] = self.pts[i].h - self.h[i];
            self.diag[i] = self.pts[i].dh;
            self.lower[i] = 0.0;
            self.upper[i] = 0.0;
        }
        // Faces 1..=n: face j between cells j-1 (below) and j (above; the mud line for j = n).
        for j in 1..=n {
            let below = self.pts[j - 1];
            let (a, da) = self.mobility(below.h);
            let (g, d_above) = if j < n {
                let above = self.pts[j];
                (w + (above.sigma - below.sigma) / dm, above.dsigma / dm)
            } else {
                (w - 2.0 * below.sigma / dm, 0.0)
            };
            let coef_below = if j < n { 1.0 } else { 2.0 };
            let u = -a * g;
            // Cell j-1 has face j on top: res_{j-1} -= dt u_j; cell j has it below: += dt u_j.
            self.res[j - 1] -= dt * u;
            if j < n {
                self.res[j] += dt * u;
            }
            if jacobian {
                let du_below = -da * below.dh * g + a * coef_below * below.dsigma / dm;
                let du_above = -a * d_above;
                self.diag[j - 1] -= dt * du_below;
                if j < n {
                    self.upper[j - 1] -= dt * du_above;
                    self.lower[j] += dt * du_below;
                    self.diag[j] += dt * du_above;
                }
            }
        }
        let tol = TOLERANCE * dm / self.grid.initial_solid_fraction;
        let mut m = Merit {
            sum_sq: 0.0,
            max: 0.0,
            cell: 0,
        };
        for i in 0..n {
            let r = self.res[i] / tol;
            let r = if r.is_finite() {
                r.abs()
            } else {
                f64::INFINITY
            };
            m.sum_sq += r * r;
            if r > m.max {
                m.max = r;
                m.cell = i;
            }
        }
        m
    }

    /// Try one backward-Euler step of `dt`; on success the new state is in `self.pts`
    /// and the Newton iterations are returned. Converged when the residual is below the
    /// tolerance and the Newton update below 1e-9 of the base stress (the stress is then
    /// determined even where the mobility is tiny).
    fn try_step(&mut self, dt: f64) -> Result<usize, StepFailure> {
        let age = self.grid.age_at_start_s + self.time_s + dt;
        let scale = self.laws.scale.scale_pa(age);
        self.prepare(scale);
        let fail = |s: &Self, cell: usize, reason: &str| StepFailure {
            time_s: s.time_s,
            time_step_s: dt,
            cell,
            reason: reason.to_string(),
        };
        let step_tol = 1e-9 * self.sigma_ref;
        let mut merit = self.residual(false, scale, dt, true);
        for it in 0..MAX_NEWTON {
            if !merit.sum_sq.is_finite() {
                return Err(fail(self, merit.cell, "residual not finite"));
            }
            for i in 0..self.grid.cells {
                self.delta[i] = -self.res[i];
            }
            if let Err(row) = solve_tridiagonal(
                &self.lower,
                &self.diag,
                &self.upper,
                &mut self.delta,
                &mut self.work,
            ) {
                return Err(fail(self, row, "singular Newton matrix"));
            }
            // The step, stopped at the first breakpoint of each cell's graph (the next
            // iteration linearises on the branch beyond it).
            let mut step = 0.0_f64;
            let mut clipped = false;
            for i in 0..self.grid.cells {
                let (t, up) = self.clip(i, self.x[i], self.delta[i]);
                clipped |= t != self.x[i] + self.delta[i];
                self.delta[i] = t - self.x[i];
                self.target_side[i] = up;
                step = step.max(self.delta[i].abs());
            }
            if merit.max <= 1.0 && step <= step_tol {
                self.newton_iterations += it as u64;
                return Ok(it);
            }
            // Backtracking on the squared 2-norm (Armijo).
            let mut lambda = 1.0;
            loop {
                for i in 0..self.grid.cells {
                    self.trial[i] = if lambda == 1.0 {
                        self.x[i] + self.delta[i]
                    } else {
                        self.x[i] + lambda * self.delta[i]
                    };
                    self.trial_side[i] = self.target_side[i];
                }
                let m = self.residual(true, scale, dt, false);
                // Below the tolerance the residual is round-off, which cannot rank steps:
                // take the Newton step (it still determines the stress). A step that
                // stops cells at their breakpoints changes the active branches: take it
                // whole, the next linearisation is on the new branches.
                if (clipped && lambda == 1.0 && it < FREE_BRANCH_CHANGES)
                    || m.sum_sq <= (1.0 - 1e-4 * lambda) * merit.sum_sq
                    || m.max <= 1.0
                    || lambda * step <= step_tol
                {
                    std::mem::swap(&mut self.x, &mut self.trial);
                    std::mem::swap(&mut self.side, &mut self.trial_side);
                    merit = self.residual(false, scale, dt, true);
                    break;
                }
                lambda *= 0.5;
                if lambda < 1e-8 {
                    return Err(fail(self, m.cell, "line search failed"));
                }
            }
        }
        Err(fail(self, merit.cell, "Newton did not converge"))
    }
}
