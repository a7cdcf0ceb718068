//! The viscous stress operator: ∇·(μ(∇u + ∇uᵀ)) as central pair forces, solved
//! implicitly with the velocity components coupled.
//!
//! For every fluid particle i the implicit step solves
//!
//!   (ρ_i/Δt) u*_i − Σ_j b_ij ((u*_j − u*_i)·e_ij) e_ij = (ρ_i/Δt) uⁿ_i + ρ_i (g + a_i),
//!
//! with e_ij the unit pair direction and b_ij = (d+2) a_ij μ_ij, a_ij the standard
//! Laplacian pair coefficient 2d w_ij/(λ n0) (with `moment_corrected`, the default,
//! the direction-dependent coefficient of [`crate::moment_stress`] instead, exact for
//! quadratic fields on the particle's own neighbourhood) and μ_ij the harmonic mean (a no-slip wall
//! neighbour takes the wall coupling's μ and the mirror factor 1 + d_j/d_i of
//! [`crate::viscous`], free-slip walls and dummies are left out; across the symmetry
//! planes of [`crate::mirror`] the exact images of the fluid particles are neighbours).
//!
//! **Continuum limit.** For a smooth u and a full, isotropic neighbourhood the pair sum
//! is ½ Σ w r² (e e e e) : ∇∇u, and the isotropic fourth moment gives
//! (d+2) a-weighted → ∇²u + 2∇(∇·u) = ∇·(∇u + ∇uᵀ) + ∇(∇·u): the Newtonian stress
//! 2μD plus a bulk term μ(∇·u) I, which vanishes for the solenoidal velocity the
//! projection delivers (Weiler, Koschier, Brand & Bender 2018 write the SPH form of the
//! same projection). With μ_ij taken at each pair, the stress lives on the pairs, so a
//! jump of μ carries the (∇u)ᵀ∇μ term that the component-wise Laplacian ∇·(μ∇u) drops.
//!
//! **Free surface.** The force is a sum of pair forces, each along e_ij (central) and
//! equal and opposite on i and j: momentum and angular momentum are conserved, a rigid
//! rotation (u_j − u_i ⊥ e_ij) exerts no force, and a particle at a free surface feels
//! only the pairs that exist: the natural condition of the operator is zero traction,
//! 2μD·n = 0, where the Laplacian's is μ ∂u/∂n = 0 (Batty & Bridson 2008 on why a free
//! surface needs the full stress). The pressure stays Dirichlet p = 0 there.
//!
//! **Matrix.** The quadratic form is ½ Σ_ij b_ij ((u_j − u_i)·e_ij)² + Σ_i (ρ_i/Δt)|u_i|²
//! (plus the positive wall terms), so the D·n × D·n matrix is symmetric positive definite
//! for any μ ratio and Δt. Its off-diagonal blocks are rank one, so it is stored by its
//! pairs ([`crate::linalg::PairMatrix`]: a column and √b e a pair, the D × D diagonal
//! blocks apart) with the D components of each particle interleaved (unknown D·row + k),
//! and solved by CG with Jacobi, or the two-level preconditioner with one aggregate per
//! cell and component.

use crate::divergence_penalty::{DivergencePenalty, Penalised};
use crate::kernel::weight;
use crate::linalg::{CgParams, RowMap, SolveWorkspace, SolverError};
use crate::mirror::{reflect, Reflections};
use crate::moment_stress::{Basis, Quartic};
use crate::operators::{LaplacianCoef, Stencil};
use crate::params::{LaplacianKind, ViscousParams, WallSlip};
use crate::particles::Kind;
use crate::vecn::Vector;
use crate::viscous::{harmonic, stiff, wall_couplings, ViscousInfo, ViscousInput};
use rayon::prelude::*;

/// Solve the coupled system for the fluid rows; `out` holds the warm start uⁿ + Δt g on
/// entry and u* on return.
pub(crate) fn solve<const D: usize>(
    st: &Stencil<D>,
    input: &ViscousInput<D>,
    params: &ViscousParams,
    rows: &RowMap,
    out: &mut [Vector<D>],
    work: &mut SolveWorkspace,
) -> Result<ViscousInfo, SolverError> {
    let t0 = std::time::Instant::now();
    let c = StressCouplings::new(st, input, params, rows);
    let pen = (params.bulk_penalty > 0.0)
        .then(|| DivergencePenalty::new(st, input, rows, c.re, params.bulk_penalty));
    let pen_diag = pen
        .as_ref()
        .map(|p| p.diagonal_blocks())
        .unwrap_or_default();
    c.assemble(work, &pen_diag);
    let rhs = c.right_hand_side();
    let mut info = ViscousInfo {
        assembly_s: t0.elapsed().as_secs_f64(),
        ..Default::default()
    };
    let t1 = std::time::Instant::now();
    let fluid = rows.slots();
    let coarse = params
        .coarse_cell
        .filter(|_| stiff(input, fluid, st.consts.l0))
        .map(|cell| cell * st.consts.l0);
    let pos = |row| st.pos[rows.slot(row)];
    match pen {
        None => work.precondition_blocked(coarse, D, pos),
        Some(_) => work.aggregate_blocked(coarse, D, pos),
    }
    let mut x: Vec<f64> = fluid.iter().flat_map(|&i| out[i as usize]).collect();
    let cg = CgParams {
        rel_tol: params.rel_tol,
        max_iter: params.max_iter,
    };
    let r = match &pen {
        None => work.solve(&rhs, &mut x, &cg)?,
        Some(p) => work.solve_pairs_with(|a, m, ws| {
            let op = Penalised {
                a,
                pen: p,
                diag: &pen_diag,
            };
            m.build(&op);
            crate::linalg::cg(&op, &rhs, &mut x, &cg, m.get(), ws)
        })?,
    };
    info.iterations = r.iterations;
    info.residual = r.residual;
    for (row, &i) in fluid.iter().enumerate() {
        out[i as usize].copy_from_slice(&x[D * row..D * row + D]);
    }
    info.solve_s = t1.elapsed().as_secs_f64();
    Ok(info)
}

/// The pair couplings b_ij of one solve, with the wall gaps and wall viscosities.
struct StressCouplings<'a, const D: usize> {
    st: &'a Stencil<'a, D>,
    input: &'a ViscousInput<'a, D>,
    rows: &'a RowMap,
    coef: LaplacianCoef,
    re: f64,
    /// Gap d_i to the nearest no-slip wall surface, per row.
    wall_gap: Vec<f64>,
    /// Viscosity of the wall coupling, per row.
    mu_wall: Vec<f64>,
    /// Moment-corrected quartics c_i(e) per particle slot (`moment_corrected`).
    quartics: Option<Vec<Quartic>>,
    /// Their monomial basis.
    basis: Basis<D>,
    /// The reflections of the mirror planes (none without planes).
    reflections: Reflections<D>,
}

/// What a coupled neighbour is.
#[derive(Clone, Copy, PartialEq)]
enum Partner {
    /// A fluid particle.
    Fluid,
    /// A no-slip wall particle (its b carries the mirror factor).
    Wall,
    /// The mirror image of a fluid particle under the reflection with this mask.
    Image(u8),
}

impl<'a, const D: usize> StressCouplings<'a, D> {
    fn new(
        st: &'a Stencil<'a, D>,
        input: &'a ViscousInput<'a, D>,
        params: &ViscousParams,
        rows: &'a RowMap,
    ) -> Self {
        let coef = LaplacianCoef::new::<D>(LaplacianKind::Standard, st.consts);
        let re = coef.radius();
        let (wall_gap, mu_wall) = wall_couplings(st, input, rows, re);
        let reflections = Reflections::new(input.mirror_planes);
        let quartics = params.moment_corrected.then(|| {
            let fluid = |j: usize| input.kind[j] == Kind::Fluid;
            crate::moment_stress::quartics_mirrored(
                st,
                re,
                (D + 2) as f64 * st.consts.std_lap_norm::<D>(),
                |j| fluid(j) || input.no_slip(j),
                fluid,
                (!reflections.is_empty()).then_some(&reflections),
                fluid,
            )
        });
        Self {
            st,
            input,
            rows,
            coef,
            re,
            wall_gap,
            mu_wall,
            quartics,
            basis: Basis::new(),
            reflections,
        }
    }

    /// The pair coefficient (d+2) a of particle i and the partner at distance r in
    /// direction e from it; with the moment fit the mean of i's quartic at e and the
    /// partner's (slot `k`, at e, or for an image at its reflection `ek`).
    #[inline]
    fn coefficient(
        &self,
        i: usize,
        k: Option<usize>,
        e: &Vector<D>,
        ek: Option<&Vector<D>>,
        r: f64,
    ) -> f64 {
        match &self.quartics {
            None => (D + 2) as f64 * self.coef.at(r),
            Some(q) => {
                let v = self.basis.values(e);
                let ci = self.basis.eval(&q[i], &v);
                let c = match (k, ek) {
                    (Some(k), None) => 0.5 * (ci + self.basis.eval(&q[k], &v)),
                    // An image's direction is none the fit checked: its mean is kept
                    // within the fit's ±50 % of the lattice constant (symmetric in i, k).
                    (Some(k), Some(ek)) => {
                        let c = (D + 2) as f64 * self.st.consts.std_lap_norm::<D>();
                        let m = 0.5 * (ci + self.basis.eval(&q[k], &self.basis.values(ek)));
                        let dev = crate::moment_stress::MAX_DEVIATION;
                        m.clamp((1.0 - dev) * c, (1.0 + dev) * c)
                    }
                    (None, _) => ci,
                };
                weight(r, self.re) * c
            }
        }
    }

    /// The images of fluid particle `k` (`k` = i: i's own) that are neighbours of
    /// particle i: `f(k, b, e, Partner::Image(mask))`.
    #[inline]
    fn image_couplings(
        &self,
        i: usize,
        k: usize,
        f: &mut impl FnMut(usize, f64, &Vector<D>, Partner),
    ) {
        let (xi, xk) = (&self.st.pos[i], &self.st.pos[k]);
        let (re2, l0) = (self.re * self.re, self.st.consts.l0);
        let rmin = crate::kernel::MIN_DISTANCE_FRACTION * l0;
        self.reflections.images(xi, xk, |mask, d| {
            let r2: f64 = d.iter().map(|v| v * v).sum();
            if r2 >= re2 || r2 < 1e-24 * l0 * l0 {
                return;
            }
            let len = r2.sqrt();
            let e: Vector<D> = d.map(|v| v / len);
            let a = self.coefficient(i, Some(k), &e, Some(&reflect(mask, &e)), len.max(rmin));
            let mu = harmonic(self.input.viscosity[i], self.input.viscosity[k]);
            f(k, a * mu, &e, Partner::Image(mask));
        });
    }

    /// Visit the coupled neighbours of row `row`: `f(j, b_ij, e_ij, partner)`: fluid
    /// particles, no-slip walls (whose b carries the mirror factor) and, across the
    /// mirror planes, the images of fluid particles (slot j of the imaged particle, i's
    /// own included). With `walls_only` only the walls are visited, the fluid
    /// neighbours skipped before their coefficient is evaluated.
    #[inline]
    fn couplings(
        &self,
        row: usize,
        walls_only: bool,
        mut f: impl FnMut(usize, f64, &Vector<D>, Partner),
    ) {
        let input = self.input;
        let i = self.rows.slot(row);
        let mu_i = input.viscosity[i];
        let images = !walls_only && self.reflections.near(&self.st.pos[i], self.re);
        self.st.pairs(i, self.re, |j, x, r| {
            let fluid = input.kind[j] == Kind::Fluid;
            if (fluid && walls_only) || (!fluid && !input.no_slip(j)) {
                return;
            }
            let mut e = *x;
            for v in e.iter_mut() {
                *v /= r;
            }
            let a = self.coefficient(i, fluid.then_some(j), &e, None, r);
            if fluid {
                f(
                    j,
                    a * harmonic(mu_i, input.viscosity[j]),
                    &e,
                    Partner::Fluid,
                );
                if images {
                    self.image_couplings(i, j, &mut f);
                }
            } else {
                let mirror = 1.0 + input.wall_distance[j] / self.wall_gap[row];
                f(j, a * self.mu_wall[row] * mirror, &e, Partner::Wall);
            }
        });
        if images {
            self.image_couplings(i, i, &mut f);
        }
    }

    /// Each particle's diagonal block (ρ/Δt) I + Σ_j b e eᵀ and its fluid pairs
    /// (b_ij, e_ij), in one pass over its pairs, into the workspace's [`PairMatrix`]
    /// (the off-diagonal blocks −b e eᵀ are never stored).
    ///
    /// [`PairMatrix`]: crate::linalg::PairMatrix
    fn assemble(&self, work: &mut SolveWorkspace, extra: &[[[f64; D]; D]]) {
        let (input, rows) = (self.input, self.rows);
        work.assemble_pairs(rows.len(), D, |row, w| {
            let i = rows.slot(row);
            let mut diag = [[0.0; D]; D];
            for (k, d) in diag.iter_mut().enumerate() {
                d[k] = input.density[i] / input.dt;
            }
            self.couplings(row, false, |j, b, e, partner| {
                for k in 0..D {
                    for m in 0..D {
                        diag[k][m] += b * e[k] * e[m];
                    }
                }
                match partner {
                    Partner::Fluid => {
                        if let Some(col) = rows.row(j) {
                            w.pair(col, b, e);
                        }
                    }
                    // The pair with its own image: −b e (s∘e)ᵀ on the diagonal.
                    Partner::Image(mask) if j == i => {
                        for k in 0..D {
                            let se = reflect(mask, e);
                            for m in 0..D {
                                diag[k][m] -= b * e[k] * se[m];
                            }
                        }
                    }
                    Partner::Image(mask) => {
                        if let Some(col) = rows.row(j) {
                            w.image_pair(col, b, e, mask);
                        }
                    }
                    Partner::Wall => {}
                }
            });
            for k in 0..D {
                for m in 0..D {
                    *w.diag(k, m) = diag[k][m] + extra.get(row).map_or(0.0, |b| b[k][m]);
                }
            }
        });
    }

    /// ρ uⁿ/Δt + ρ (g + a_i) + Σ_wall b (u_w·e) e, interleaved.
    fn right_hand_side(&self) -> Vec<f64> {
        let (input, dt) = (self.input, self.input.dt);
        let walls_in = input.body_slip.contains(&WallSlip::NoSlip);
        let per_row: Vec<Vector<D>> = (0..self.rows.len())
            .into_par_iter()
            .with_min_len(crate::operators::MIN_LEN)
            .map(|row| {
                let i = self.rows.slot(row);
                let rho = input.density[i];
                let mut b = [0.0; D];
                if walls_in {
                    self.couplings(row, true, |j, c, e, _| {
                        let uw = &input.velocity[j];
                        let s: f64 = (0..D).map(|m| uw[m] * e[m]).sum();
                        for k in 0..D {
                            b[k] += c * s * e[k];
                        }
                    });
                }
                for k in 0..D {
                    b[k] += rho / dt * input.velocity[i][k] + rho * input.body_accel(i, k);
                }
                b
            })
            .collect();
        per_row.into_iter().flatten().collect()
    }
}

#[cfg(test)]
mod tests {
    use crate::domain::Domain;
    use crate::grid::{CellGrid, NeighbourList};
    use crate::kernel::LatticeConstants;
    use crate::linalg::SolveWorkspace;
    use crate::mirror::MirrorPlane;
    use crate::operators::Stencil;
    use crate::params::{ViscousOperator, ViscousParams, WallSlip};
    use crate::particles::Kind;
    use crate::vecn::Vector;
    use crate::viscous::{solve, ViscousInput};
    use rand::{Rng, SeedableRng};

    /// One viscous step of D-dimensional particles at spacing l0 = 0.01 m (ρ = 1000,
    /// μ = 40 Pa·s, Δt = 1 s: μΔt/(ρ l0²) = 400) in the domain [lo, hi]^D l0, solved to
    /// 1e-13: u*.
    fn viscous_step<const D: usize>(
        pos: &[Vector<D>],
        kind: &[Kind],
        vel: &[Vector<D>],
        domain_l0: (f64, f64),
        slip: WallSlip,
        mirror_planes: &[MirrorPlane<D>],
        operator: ViscousOperator,
    ) -> Vec<Vector<D>> {
        let l0 = 0.01;
        let c = LatticeConstants::new::<D>(l0, 2.1 * l0, 2.1 * l0);
        let dom = Domain::new([domain_l0.0 * l0; D], [domain_l0.1 * l0; D]);
        let grid = CellGrid::build(pos, &dom, c.re_nd);
        let nl = NeighbourList::build(pos, &dom, &grid, c.re_nd);
        let st = Stencil {
            pos,
            nl: &nl,
            domain: &dom,
            consts: &c,
            skin: 0.0,
        };
        let n = pos.len();
        let (density, viscosity) = (vec![1000.0; n], vec![40.0; n]);
        let (zeros, body) = (vec![0.0; n], vec![0u16; n]);
        let input = ViscousInput {
            kind,
            density: &density,
            viscosity: &viscosity,
            velocity: vel,
            gravity: [0.0; D],
            accel: None,
            dt: 1.0,
            wall_distance: &zeros,
            body: &body,
            body_slip: &[slip],
            wall_viscosity: None,
            mirror_planes,
        };
        let params = ViscousParams {
            rel_tol: 1e-13,
            operator,
            ..Default::default()
        };
        let (out, info) = solve(&st, &input, &params, &mut SolveWorkspace::default()).unwrap();
        assert!(info.residual <= 1e-13, "residual {}", info.residual);
        out
    }

    /// A jittered free 2-D block of 12 × 9 fluid particles (all faces free surfaces)
    /// with velocity `u(x)`, solved once by the viscous step at μΔt/(ρ l0²) = 400:
    /// returns positions, uⁿ and u*.
    fn block_step(
        op: ViscousOperator,
        u: impl Fn(&Vector<2>) -> Vector<2>,
    ) -> (Vec<Vector<2>>, Vec<Vector<2>>, Vec<Vector<2>>) {
        let l0 = 0.01;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let pos: Vec<Vector<2>> = (0..12 * 9)
            .map(|c| {
                let g = [c % 12, c / 12];
                std::array::from_fn(|k| (g[k] as f64 + 0.2 * (rng.gen::<f64>() - 0.5)) * l0)
            })
            .collect();
        let vel: Vec<Vector<2>> = pos.iter().map(&u).collect();
        let kind = vec![Kind::Fluid; pos.len()];
        let out = viscous_step(&pos, &kind, &vel, (-3.0, 15.0), WallSlip::NoSlip, &[], op);
        (pos, vel, out)
    }

    /// How the planes x_k = 0 (k < `mirrored`) of [`mirror_block`] are modelled.
    #[derive(Clone, Copy, PartialEq)]
    enum Planes {
        /// The mirror-image fluid is there: the full symmetric block.
        Full,
        /// 3 free-slip wall layers behind each plane, declared mirror planes.
        Mirrored,
        /// The same walls, no mirror planes: the viscous step leaves them out.
        LeftOut,
    }

    /// One viscous step (μΔt/(ρ l0²) = 400, stress operator) of a lattice block of
    /// fluid sites 0..hi[k] along each axis in the flow `u`, which must be odd in x_k
    /// through the planes x_k = 0 (k < `mirrored`) for u_k and even for the other
    /// components. Returns u* of the sites in front of all planes, in site order.
    fn mirror_block<const D: usize>(
        hi: [i32; D],
        mirrored: usize,
        planes: Planes,
        u: impl Fn(&Vector<D>) -> Vector<D>,
    ) -> Vec<Vector<D>> {
        let l0 = 0.01;
        let lo: [i32; D] = std::array::from_fn(|k| match (k < mirrored, planes) {
            (false, _) => 0,
            (true, Planes::Full) => -hi[k],
            (true, _) => -3,
        });
        let total: i32 = (0..D).map(|k| hi[k] - lo[k]).product();
        let (mut pos, mut kind) = (vec![], vec![]);
        for c in 0..total {
            let mut rest = c;
            let idx: [i32; D] = std::array::from_fn(|k| {
                let n = hi[k] - lo[k];
                let v = lo[k] + rest % n;
                rest /= n;
                v
            });
            pos.push(idx.map(|i| (i as f64 + 0.5) * l0));
            let behind = idx.iter().any(|&i| i < 0);
            kind.push(if behind && planes != Planes::Full {
                Kind::Wall
            } else {
                Kind::Fluid
            });
        }
        let vel: Vec<Vector<D>> = pos
            .iter()
            .zip(&kind)
            .map(|(x, k)| if *k == Kind::Fluid { u(x) } else { [0.0; D] })
            .collect();
        let declared: Vec<MirrorPlane<D>> = (0..mirrored)
            .filter(|_| planes == Planes::Mirrored)
            .map(|k| MirrorPlane::new([0.0; D], std::array::from_fn(|m| f64::from(m == k))))
            .collect();
        let out = viscous_step(
            &pos,
            &kind,
            &vel,
            (-15.0, 15.0),
            WallSlip::FreeSlip,
            &declared,
            ViscousOperator::Stress,
        );
        (0..pos.len())
            .filter(|&i| pos[i].iter().all(|&v| v > 0.0))
            .map(|i| out[i])
            .collect()
    }

    /// The largest change between the mirrored (or left-out) block and the full block,
    /// relative to the full block's largest velocity.
    fn mirror_error<const D: usize>(
        hi: [i32; D],
        mirrored: usize,
        planes: Planes,
        u: impl Fn(&Vector<D>) -> Vector<D> + Copy,
    ) -> f64 {
        let full = mirror_block(hi, mirrored, Planes::Full, u);
        let scale = full.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        largest_change(&mirror_block(hi, mirrored, planes, u), &full) / scale
    }

    #[test]
    fn a_mirror_plane_reproduces_the_full_symmetric_block() {
        // 12 × 9 sites on x > 0, odd u_x and even u_y about x = 0.
        let u = |x: &Vector<2>| [x[0] + 40.0 * x[0] * x[1], -x[1] - 20.0 * x[0] * x[0]];
        let mirrored = mirror_error([12, 9], 1, Planes::Mirrored, u);
        let left_out = mirror_error([12, 9], 1, Planes::LeftOut, u);
        // Recorded: the images 4.6e-14 of the largest velocity (the wall ghosts of the
        // first mirror, with the particle's own tangential velocity: 0.52 %), left out
        // 155 % (the plane acts as a free surface, u_x is free to run through it until
        // the PPE).
        assert!(mirrored < 1e-12, "mirror {mirrored}");
        assert!((left_out - 1.550).abs() < 0.01, "left out {left_out}");
    }

    #[test]
    fn two_mirror_planes_reproduce_the_full_block_at_their_corner() {
        // 8 × 8 sites a quadrant; u_x odd in x and even in y, u_y the reverse. The
        // corner's particles need the image through both planes (R1 R2).
        let u = |x: &Vector<2>| {
            [
                x[0] + 40.0 * x[0] * x[1] * x[1],
                -x[1] - 20.0 * x[0] * x[0] * x[1],
            ]
        };
        let err = mirror_error([8, 8], 2, Planes::Mirrored, u);
        assert!(err < 1e-12, "quadrant {err}");
    }

    #[test]
    fn a_quarter_with_two_mirror_planes_reproduces_the_full_3d_block() {
        // 5 × 5 × 4 sites a quarter; u_x odd in x, u_y odd in y, the rest even.
        let u = |x: &Vector<3>| {
            [
                x[0] * (1.0 + 40.0 * x[1] * x[1] + 10.0 * x[2]),
                x[1] * (1.0 - 20.0 * x[0] * x[0]),
                -2.0 * x[2] + 30.0 * x[0] * x[0] * x[1] * x[1] + 5.0 * x[1] * x[1],
            ]
        };
        let err = mirror_error([5, 5, 4], 2, Planes::Mirrored, u);
        assert!(err < 1e-12, "quarter {err}");
    }

    fn largest_change<const D: usize>(a: &[Vector<D>], b: &[Vector<D>]) -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (0..D).map(|k| (x[k] - y[k]).abs()).fold(0.0, f64::max))
            .fold(0.0, f64::max)
    }

    #[test]
    fn rigid_motion_exerts_no_force_at_a_free_surface() {
        // u = U + ω × (x − x_c), |u| up to 0.1 m/s.
        let rigid = |x: &Vector<2>| [0.02 - (x[1] - 0.04), 0.01 + (x[0] - 0.055)];
        let (_, u0, u1) = block_step(ViscousOperator::Stress, rigid);
        assert!(
            largest_change(&u0, &u1) < 1e-11,
            "{}",
            largest_change(&u0, &u1)
        );
        // The component-wise Laplacian brakes the rotation at the surface.
        let (_, u0, u1) = block_step(ViscousOperator::Laplacian, rigid);
        assert!(
            largest_change(&u0, &u1) > 1e-3,
            "{}",
            largest_change(&u0, &u1)
        );
    }

    #[test]
    fn linear_and_angular_momentum_are_conserved() {
        let swirl = |x: &Vector<2>| {
            [
                (37.0 * x[0]).sin() * (23.0 * x[1]).cos(),
                (19.0 * x[0] * x[1] * 100.0).cos() - 0.3,
            ]
        };
        let (pos, u0, u1) = block_step(ViscousOperator::Stress, swirl);
        let momentum = |u: &[Vector<2>]| {
            let (mut p, mut l) = ([0.0; 2], 0.0);
            for (x, v) in pos.iter().zip(u) {
                p[0] += v[0];
                p[1] += v[1];
                l += x[0] * v[1] - x[1] * v[0];
            }
            (p, l)
        };
        let ((p0, l0), (p1, l1)) = (momentum(&u0), momentum(&u1));
        // The step damps the field strongly (largest change ≈ 1 m/s) ...
        assert!(largest_change(&u0, &u1) > 0.1);
        // ... and keeps both momenta to the solver's tolerance.
        assert!((p1[0] - p0[0]).abs() < 1e-9 && (p1[1] - p0[1]).abs() < 1e-9);
        assert!((l1 - l0).abs() < 1e-10, "{l0} → {l1}");
    }
}
