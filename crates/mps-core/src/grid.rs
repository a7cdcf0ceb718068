//! Cell-linked-list neighbour search.
//!
//! Particles are binned into cubic cells no smaller than half the search radius by a
//! counting sort; a particle's neighbours are then found in the 5^D surrounding cells
//! (a row of 5 cells along the first axis at a time). The result is a compressed
//! neighbour list ([`NeighbourList`]) rebuilt every step and shared by all operators.
//! Construction is parallel over fixed chunks of particles and concatenated in chunk
//! order, so the list is identical for any number of threads.

use crate::domain::Domain;
use crate::vecn::{norm2, Vector};
use rayon::prelude::*;

/// Chunk size used for deterministic parallel construction.
pub const CHUNK: usize = 1024;

/// Counting-sorted cell structure.
///
/// The cells have half the edge of the search cells (edge ≥ `radius` / 2, the search
/// cells split in two along each axis), and a particle's candidates are the particles of
/// the 5^D cells around its own: a box of 2.5 radii instead of 3 radii of the 3^D search
/// cells, 1.7× fewer candidates in 3-D.
#[derive(Clone, Debug)]
pub struct CellGrid<const D: usize> {
    /// Cells along each axis (twice the search cells).
    dims: [usize; D],
    periodic: Option<usize>,
    /// Start of each cell in `sorted` (length = cells + 1).
    cell_start: Vec<u32>,
    /// Particle slots ordered by cell.
    sorted: Vec<u32>,
    /// Cell index of each particle.
    cell_of: Vec<u32>,
}

/// Call `f(cell)` for each cell within `reach` cells of the cell `ic` along every axis of
/// a grid of `dims` cells, the first axis fastest. Along the periodic axis the offsets
/// wrap, and a grid with fewer than 2 `reach` + 1 cells there has each cell visited once.
#[inline]
fn for_each_cell_around<const D: usize>(
    ic: [usize; D],
    dims: [usize; D],
    periodic: Option<usize>,
    reach: usize,
    mut f: impl FnMut(usize),
) {
    let w = 2 * reach + 1;
    let nk = w.pow(D as u32);
    'outer: for m in 0..nk {
        let mut mm = m;
        let mut cidx = 0usize;
        // Build the neighbour cell index, most significant axis last.
        let mut offs = [0usize; D];
        for o in offs.iter_mut() {
            *o = mm % w;
            mm /= w;
        }
        for k in (0..D).rev() {
            let n = dims[k];
            let Some(j) = offset_cell(ic[k], offs[k], n, reach, Some(k) == periodic) else {
                continue 'outer;
            };
            cidx = cidx * n + j;
        }
        f(cidx);
    }
}

/// Along one axis of `n` cells: the cell at offset `o` − `reach` from cell `i`, wrapped if
/// `periodic`; `None` outside the grid, or, on a periodic axis with fewer cells than
/// offsets, for an offset that would visit a cell twice.
#[inline]
fn offset_cell(i: usize, o: usize, n: usize, reach: usize, periodic: bool) -> Option<usize> {
    if periodic {
        (o < n).then(|| (i + o + n * (reach / n + 1) - reach) % n)
    } else {
        (i + o >= reach && i + o - reach < n).then(|| i + o - reach)
    }
}

impl<const D: usize> CellGrid<D> {
    /// Bin `pos` into cells of half a search cell, the search cells being of size ≥
    /// `radius` covering `domain` (plus one cell margin).
    pub fn build(pos: &[Vector<D>], domain: &Domain<D>, radius: f64) -> Self {
        let mut origin = [0.0; D];
        let mut cell = [radius; D];
        let mut dims = [1usize; D];
        for k in 0..D {
            if Some(k) == domain.periodic {
                let l = domain.extent(k);
                let n = ((l / radius).floor() as usize).max(1);
                dims[k] = n;
                cell[k] = l / n as f64;
                origin[k] = domain.min[k];
            } else {
                origin[k] = domain.min[k] - radius;
                dims[k] = ((domain.extent(k) + 2.0 * radius) / radius).ceil() as usize + 1;
            }
            // Halving is exact: a half cell's index halved is its search cell's.
            dims[k] *= 2;
            cell[k] *= 0.5;
        }
        let ncell: usize = dims.iter().product();
        let cell_of: Vec<u32> = pos
            .par_iter()
            .with_min_len(CHUNK)
            .map(|x| {
                let mut c = 0usize;
                for k in (0..D).rev() {
                    let f = ((x[k] - origin[k]) / cell[k]).floor();
                    let ik = (f.max(0.0) as usize).min(dims[k] - 1);
                    c = c * dims[k] + ik;
                }
                c as u32
            })
            .collect();
        let mut cell_start = vec![0u32; ncell + 1];
        for &c in &cell_of {
            cell_start[c as usize + 1] += 1;
        }
        for c in 0..ncell {
            cell_start[c + 1] += cell_start[c];
        }
        let mut fill = cell_start.clone();
        let mut sorted = vec![0u32; pos.len()];
        for (i, &c) in cell_of.iter().enumerate() {
            let s = &mut fill[c as usize];
            sorted[*s as usize] = i as u32;
            *s += 1;
        }
        Self {
            dims,
            periodic: domain.periodic,
            cell_start,
            sorted,
            cell_of,
        }
    }

    /// Particle slots in cell order: a permutation that improves memory locality.
    pub fn cell_order(&self) -> Vec<usize> {
        self.sorted.iter().map(|&i| i as usize).collect()
    }

    /// Coordinates of cell `c`.
    #[inline]
    fn coords(&self, mut c: usize) -> [usize; D] {
        let mut ic = [0usize; D];
        for k in 0..D {
            ic[k] = c % self.dims[k];
            c /= self.dims[k];
        }
        ic
    }

    /// Call `f(j)` for every particle in the 5^D cells around particle `i` (including
    /// i), cell by cell with the first axis fastest.
    #[inline]
    pub fn for_each_candidate(&self, i: usize, mut f: impl FnMut(usize)) {
        self.for_each_candidate_run(i, |run| {
            for &j in run {
                f(j as usize);
            }
        });
    }

    /// [`CellGrid::for_each_candidate`] a run of particles at a time: the cells along
    /// the first axis follow each other in `sorted`, so each row of up to 5 cells is one
    /// run (a periodic first axis takes a cell at a time).
    #[inline]
    fn for_each_candidate_run(&self, i: usize, mut f: impl FnMut(&[u32])) {
        let ic = self.coords(self.cell_of[i] as usize);
        let run = |a: usize, b: usize| {
            &self.sorted[self.cell_start[a] as usize..self.cell_start[b] as usize]
        };
        if self.periodic == Some(0) {
            for_each_cell_around(ic, self.dims, self.periodic, 2, |c| f(run(c, c + 1)));
            return;
        }
        let (lo, hi) = (ic[0].saturating_sub(2), (ic[0] + 2).min(self.dims[0] - 1));
        'rows: for m in 0..5usize.pow(D as u32 - 1) {
            let mut mm = m;
            let (mut base, mut stride) = (0, self.dims[0]);
            for k in 1..D {
                let o = mm % 5;
                mm /= 5;
                let n = self.dims[k];
                let Some(j) = offset_cell(ic[k], o, n, 2, Some(k) == self.periodic) else {
                    continue 'rows;
                };
                base += j * stride;
                stride *= n;
            }
            f(run(base + lo, base + hi + 1));
        }
    }

    /// Flags the particles that have a `seed` particle in the 3^D search cells around
    /// their own (seeds included): every particle within the search cell size of a seed
    /// is flagged, and some up to two search cells away. Used to skip the neighbour lists
    /// of wall particles far from any fluid.
    pub fn near(&self, seed: impl Fn(usize) -> bool + Sync) -> Vec<bool> {
        let mut big = self.dims;
        for b in big.iter_mut() {
            *b /= 2;
        }
        let nbig: usize = big.iter().product();
        let mut seeded = vec![false; nbig];
        for c in 0..self.cell_start.len() - 1 {
            let (s, e) = (self.cell_start[c] as usize, self.cell_start[c + 1] as usize);
            if self.sorted[s..e].iter().any(|&j| seed(j as usize)) {
                let ic = self.coords(c);
                let mut cb = 0;
                for k in (0..D).rev() {
                    cb = cb * big[k] + ic[k] / 2;
                }
                seeded[cb] = true;
            }
        }
        // The flag depends on the particle's cell only: consecutive particles mostly share
        // a cell (they are ordered by cell), so the last cell's flag is reused.
        (0..self.cell_of.len())
            .into_par_iter()
            .with_min_len(CHUNK)
            .map_init(
                || (u32::MAX, false),
                |(last, hit), i| {
                    if self.cell_of[i] != *last {
                        *last = self.cell_of[i];
                        *hit = false;
                        let ic = self.coords(self.cell_of[i] as usize).map(|x| x / 2);
                        for_each_cell_around(ic, big, self.periodic, 1, |c| *hit |= seeded[c]);
                    }
                    *hit
                },
            )
            .collect()
    }
}

/// The candidates of the particles of one cell (the particles of the 5^D cells around
/// it, in [`CellGrid::for_each_candidate`] order) with their positions copied side by
/// side: particles are ordered by cell, so consecutive particles mostly share a cell and
/// reuse the copy instead of walking the cells and gathering positions again.
#[derive(Default)]
struct Candidates<const D: usize> {
    cell: Option<u32>,
    slot: Vec<u32>,
    pos: Vec<Vector<D>>,
}

impl<const D: usize> Candidates<D> {
    /// The candidates of particle `i`.
    #[inline]
    fn load(&mut self, grid: &CellGrid<D>, pos: &[Vector<D>], i: usize) {
        let c = grid.cell_of[i];
        if self.cell == Some(c) {
            return;
        }
        self.cell = Some(c);
        self.slot.clear();
        self.pos.clear();
        grid.for_each_candidate_run(i, |run| {
            self.slot.extend_from_slice(run);
            self.pos.extend(run.iter().map(|&j| pos[j as usize]));
        });
    }
}

/// One neighbour search: positions, grid, radii and the particles that get a list.
struct Search<'a, const D: usize> {
    pos: &'a [Vector<D>],
    domain: &'a Domain<D>,
    grid: &'a CellGrid<D>,
    radius: f64,
    inner_radius: f64,
    active: Option<&'a [bool]>,
    /// If given, an active particle that is not a seed keeps its list only if a seed is
    /// in it (a wall with a fluid particle within the radius).
    seed: Option<&'a [bool]>,
    /// Radius of the pair list filled alongside (if one is).
    pair_radius: f64,
}

impl<const D: usize> Search<'_, D> {
    /// The lists of particles lo..hi into `b` and, if given, their pairs closer than
    /// `pair_radius` into `t`, in the order of `b` (inner part first, then the outer).
    ///
    /// Each candidate is written to both the inner and the outer buffer, and the end of
    /// each advances by the comparison (a compaction without branches): about one
    /// candidate in six is a neighbour, a rate at which a branch per candidate is
    /// mispredicted often.
    fn fill_block(&self, lo: usize, hi: usize, b: &mut ListBlock, mut t: Option<&mut ListBlock>) {
        let r2max = self.radius * self.radius;
        let r2in = self.inner_radius.min(self.radius).powi(2);
        let r2pair = self.pair_radius * self.pair_radius;
        b.clear(hi - lo);
        if let Some(t) = t.as_deref_mut() {
            t.clear(hi - lo);
        }
        let mut cand = Candidates::default();
        let mut hits = Hits::default();
        for i in lo..hi {
            let (mut ni, mut no) = (0, 0);
            if self.active.is_none_or(|a| a[i]) {
                let xi = self.pos[i];
                cand.load(self.grid, self.pos, i);
                let n = cand.slot.len();
                hits.fit(n);
                let (iv, ir) = (&mut hits.inner[..n], &mut hits.inner_r2[..n]);
                let (ov, or) = (&mut hits.outer[..n], &mut hits.outer_r2[..n]);
                for (&j, xj) in cand.slot.iter().zip(&cand.pos) {
                    let r2 = norm2(&self.domain.delta(&xi, xj));
                    let other = j as usize != i;
                    let inside = r2 < r2in;
                    (iv[ni], ir[ni]) = (j, r2);
                    (ov[no], or[no]) = (j, r2);
                    ni += (other & inside) as usize;
                    no += (other & !inside & (r2 < r2max)) as usize;
                }
                if let Some(s) = self.seed {
                    let hit = |v: &[u32]| v.iter().any(|&j| s[j as usize]);
                    if !s[i] && !hit(&hits.inner[..ni]) && !hit(&hits.outer[..no]) {
                        (ni, no) = (0, 0);
                    }
                }
            }
            crate::linalg::grow_by_eighth(&mut b.idx, ni + no);
            b.idx.extend_from_slice(&hits.inner[..ni]);
            b.split.push(b.idx.len() as u32);
            b.idx.extend_from_slice(&hits.outer[..no]);
            b.start.push(b.idx.len() as u32);
            if let Some(t) = t.as_deref_mut() {
                let inner = hits.inner[..ni].iter().zip(&hits.inner_r2[..ni]);
                let outer = hits.outer[..no].iter().zip(&hits.outer_r2[..no]);
                let base = t.idx.len();
                crate::linalg::grow_by_eighth(&mut t.idx, ni + no);
                t.idx.resize(base + ni + no, 0);
                let mut m = base;
                for (&j, &r2) in inner.chain(outer) {
                    t.idx[m] = j;
                    m += (r2 < r2pair) as usize;
                }
                t.idx.truncate(m);
                t.split.push(t.idx.len() as u32);
                t.start.push(t.idx.len() as u32);
            }
        }
    }
}

/// The neighbours of one particle found among its candidates, split at the inner
/// radius, with their squared distances; each buffer has room for every candidate.
#[derive(Default)]
struct Hits {
    inner: Vec<u32>,
    inner_r2: Vec<f64>,
    outer: Vec<u32>,
    outer_r2: Vec<f64>,
}

impl Hits {
    /// Room for `n` candidates.
    #[inline]
    fn fit(&mut self, n: usize) {
        if self.inner.len() < n {
            self.inner.resize(n, 0);
            self.inner_r2.resize(n, 0.0);
            self.outer.resize(n, 0);
            self.outer_r2.resize(n, 0.0);
        }
    }
}

/// One block of [`CHUNK`] consecutive particles of a [`NeighbourList`].
#[derive(Clone, Debug, Default)]
struct ListBlock {
    /// Local offsets into `idx`, length particles + 1.
    start: Vec<u32>,
    /// End of the inner part of each particle's list (local index into `idx`).
    split: Vec<u32>,
    /// Neighbour slots.
    idx: Vec<u32>,
}

impl ListBlock {
    /// Empty, with room for the offsets of `particles` particles.
    fn clear(&mut self, particles: usize) {
        self.start.clear();
        self.split.clear();
        self.idx.clear();
        self.start.reserve_exact(particles + 1);
        self.split.reserve_exact(particles);
        self.start.push(0);
    }
}

/// List of neighbours within a radius (excluding the particle itself), in a
/// deterministic order. Stored as blocks of [`CHUNK`] particles that are filled in
/// parallel and never concatenated (no transient second copy). Each particle's list is
/// partitioned: the neighbours closer than `inner_radius` come first, so short-range
/// operators skip the long-range tail.
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    blocks: Vec<ListBlock>,
    /// Search radius used (m).
    pub radius: f64,
    /// Radius of the inner part (m).
    pub inner_radius: f64,
}

impl NeighbourList {
    /// All pairs closer than `radius` (minimum image on the periodic axis).
    pub fn build<const D: usize>(
        pos: &[Vector<D>],
        domain: &Domain<D>,
        grid: &CellGrid<D>,
        radius: f64,
    ) -> Self {
        Self::build_split(pos, domain, grid, radius, radius)
    }

    /// Like [`NeighbourList::build`], with each list partitioned at `inner_radius`.
    pub fn build_split<const D: usize>(
        pos: &[Vector<D>],
        domain: &Domain<D>,
        grid: &CellGrid<D>,
        radius: f64,
        inner_radius: f64,
    ) -> Self {
        Self::build_split_active(pos, domain, grid, radius, inner_radius, None)
    }

    /// Like [`NeighbourList::build_split`]; particles with `active[i] == false` get an
    /// empty list (they still appear in the lists of active particles).
    pub fn build_split_active<const D: usize>(
        pos: &[Vector<D>],
        domain: &Domain<D>,
        grid: &CellGrid<D>,
        radius: f64,
        inner_radius: f64,
        active: Option<&[bool]>,
    ) -> Self {
        let mut nl = Self::default();
        nl.rebuild(pos, domain, grid, radius, inner_radius, active);
        nl
    }

    /// [`NeighbourList::build_split_active`] into this list's storage (reused from step
    /// to step: once the sizes have settled a rebuild allocates nothing).
    pub fn rebuild<const D: usize>(
        &mut self,
        pos: &[Vector<D>],
        domain: &Domain<D>,
        grid: &CellGrid<D>,
        radius: f64,
        inner_radius: f64,
        active: Option<&[bool]>,
    ) {
        let search = Search {
            pos,
            domain,
            grid,
            radius,
            inner_radius,
            active,
            seed: None,
            pair_radius: radius,
        };
        self.rebuild_inner(&search, None);
    }

    /// [`NeighbourList::rebuild`], and at the same time `pairs` (storage reused): the
    /// pairs closer than `pair_radius` at `pos`, in the order of this list, exactly what
    /// [`crate::operators::Stencil::tightened`] would filter from it afterwards, without
    /// a second pass over the distances. With `seed`, an active particle that is not a
    /// seed keeps its list (and its pairs) only if a seed lies within `radius`: walls
    /// get a list only where a fluid particle is that close.
    #[allow(clippy::too_many_arguments)]
    pub fn rebuild_with_pairs<const D: usize>(
        &mut self,
        pos: &[Vector<D>],
        domain: &Domain<D>,
        grid: &CellGrid<D>,
        radius: f64,
        inner_radius: f64,
        active: Option<&[bool]>,
        seed: Option<&[bool]>,
        pairs: &mut NeighbourList,
        pair_radius: f64,
    ) {
        let search = Search {
            pos,
            domain,
            grid,
            radius,
            inner_radius,
            active,
            seed,
            pair_radius,
        };
        self.rebuild_inner(&search, Some(pairs));
    }

    fn rebuild_inner<const D: usize>(&mut self, q: &Search<D>, pairs: Option<&mut NeighbourList>) {
        let n = q.pos.len();
        let nb = n.div_ceil(CHUNK);
        self.blocks.truncate(nb);
        self.blocks.resize_with(nb, ListBlock::default);
        let fill = |c: usize, b: &mut ListBlock, t: Option<&mut ListBlock>| {
            let lo = c * CHUNK;
            q.fill_block(lo, (lo + CHUNK).min(n), b, t);
        };
        match pairs {
            None => self
                .blocks
                .par_iter_mut()
                .enumerate()
                .for_each(|(c, b)| fill(c, b, None)),
            Some(t) => {
                t.blocks.truncate(nb);
                t.blocks.resize_with(nb, ListBlock::default);
                self.blocks
                    .par_iter_mut()
                    .zip(t.blocks.par_iter_mut())
                    .enumerate()
                    .for_each(|(c, (b, tb))| fill(c, b, Some(tb)));
                t.radius = q.pair_radius.min(q.radius);
                t.inner_radius = t.radius;
            }
        }
        self.radius = q.radius;
        self.inner_radius = q.inner_radius.min(q.radius);
    }

    /// Refill this list from `src` (storage reused from step to step), keeping, in
    /// order, the neighbours j of each particle i with `keep(i, j)`: the pairs that
    /// an operator visits at given positions, found once for several operator passes.
    /// `radius` is the radius those pairs lie within (the list's radius and inner
    /// radius).
    pub fn refill_filtered(
        &mut self,
        src: &NeighbourList,
        radius: f64,
        keep: impl Fn(usize, usize) -> bool + Sync,
    ) {
        let n = src.len();
        crate::linalg::refill_blocks(&mut self.blocks, n, CHUNK, |lo, hi, b| {
            b.start.clear();
            b.split.clear();
            b.idx.clear();
            b.start.reserve_exact(hi - lo + 1);
            b.split.reserve_exact(hi - lo);
            b.start.push(0);
            for i in lo..hi {
                let from = src.of(i);
                crate::linalg::grow_by_eighth(&mut b.idx, from.len());
                b.idx.extend(from.iter().filter(|&&j| keep(i, j as usize)));
                b.split.push(b.idx.len() as u32);
                b.start.push(b.idx.len() as u32);
            }
        });
        self.radius = radius;
        self.inner_radius = radius;
    }

    /// Number of particles the list covers.
    pub fn len(&self) -> usize {
        self.blocks.iter().map(|b| b.split.len()).sum()
    }

    /// True if the list covers no particles.
    pub fn is_empty(&self) -> bool {
        self.blocks.is_empty()
    }

    /// Neighbours of particle `i`.
    #[inline]
    pub fn of(&self, i: usize) -> &[u32] {
        let b = &self.blocks[i / CHUNK];
        let o = i % CHUNK;
        &b.idx[b.start[o] as usize..b.start[o + 1] as usize]
    }

    /// Neighbours of `i` that may lie within `re` (the inner part if `re` fits in it).
    #[inline]
    pub fn within(&self, i: usize, re: f64) -> &[u32] {
        let b = &self.blocks[i / CHUNK];
        let o = i % CHUNK;
        let end = if re <= self.inner_radius {
            b.split[o]
        } else {
            b.start[o + 1]
        };
        &b.idx[b.start[o] as usize..end as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn brute<const D: usize>(pos: &[Vector<D>], dom: &Domain<D>, r: f64) -> Vec<Vec<u32>> {
        (0..pos.len())
            .map(|i| {
                let mut v: Vec<u32> = (0..pos.len())
                    .filter(|&j| j != i && norm2(&dom.delta(&pos[i], &pos[j])) < r * r)
                    .map(|j| j as u32)
                    .collect();
                v.sort();
                v
            })
            .collect()
    }

    /// `n` uniform random points in the unit box.
    fn random_positions<const D: usize>(n: usize, seed: u64) -> Vec<Vector<D>> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| {
                let mut x = [0.0; D];
                for v in x.iter_mut() {
                    *v = rng.gen::<f64>();
                }
                x
            })
            .collect()
    }

    fn check<const D: usize>(periodic: Option<usize>) {
        let mut dom = Domain::new([0.0; D], [1.0; D]);
        dom.periodic = periodic;
        let pos = random_positions::<D>(600, 7);
        let r = 0.13;
        let grid = CellGrid::build(&pos, &dom, r);
        let nl = NeighbourList::build(&pos, &dom, &grid, r);
        let want = brute(&pos, &dom, r);
        for (i, w) in want.iter().enumerate() {
            let mut got = nl.of(i).to_vec();
            got.sort();
            assert_eq!(&got, w, "particle {i}");
        }
    }

    /// `near` flags every particle within the radius of a seed (a superset is allowed),
    /// and the masked list is empty exactly for the unflagged particles.
    fn check_near<const D: usize>(periodic: Option<usize>) {
        let mut dom = Domain::new([0.0; D], [1.0; D]);
        dom.periodic = periodic;
        let pos = random_positions::<D>(800, 11);
        let r = 0.09;
        // Seeds: the particles in a small ball near a corner (periodic wrap included).
        let seed = |j: usize| norm2(&dom.delta(&pos[j], &[0.05; D])) < 0.15 * 0.15;
        let grid = CellGrid::build(&pos, &dom, r);
        let active = grid.near(seed);
        let want = brute(&pos, &dom, r);
        let mut flagged = 0;
        for (i, w) in want.iter().enumerate() {
            let need = seed(i) || w.iter().any(|&j| seed(j as usize));
            assert!(!need || active[i], "particle {i} is within r of a seed");
            flagged += active[i] as usize;
        }
        assert!(flagged < pos.len() / 2, "flags {flagged} of {}", pos.len());
        let nl = NeighbourList::build_split_active(&pos, &dom, &grid, r, r, Some(&active));
        for (i, w) in want.iter().enumerate() {
            let mut got = nl.of(i).to_vec();
            got.sort();
            if active[i] {
                assert_eq!(&got, w, "particle {i}");
            } else {
                assert!(got.is_empty());
            }
        }
    }

    #[test]
    fn near_flags_all_particles_within_the_radius_of_a_seed() {
        check_near::<2>(None);
        check_near::<2>(Some(0));
        check_near::<3>(None);
        check_near::<3>(Some(1));
    }

    /// The pair list filled with the neighbour list is the list filtered afterwards,
    /// also when the pair radius lies between the inner radius and the list radius.
    #[test]
    fn pairs_built_with_the_list_equal_the_filtered_list() {
        let dom = Domain::new([0.0; 3], [1.0; 3]).with_periodic(1);
        let pos = random_positions::<3>(900, 13);
        let grid = CellGrid::build(&pos, &dom, 0.12);
        let active: Vec<bool> = (0..pos.len()).map(|i| i % 9 != 2).collect();
        for (inner, pr) in [(0.09, 0.1), (0.12, 0.1), (0.05, 0.12)] {
            let (mut nl, mut pairs) = (NeighbourList::default(), NeighbourList::default());
            nl.rebuild_with_pairs(
                &pos,
                &dom,
                &grid,
                0.12,
                inner,
                Some(&active),
                None,
                &mut pairs,
                pr,
            );
            let plain =
                NeighbourList::build_split_active(&pos, &dom, &grid, 0.12, inner, Some(&active));
            let mut want = NeighbourList::default();
            want.refill_filtered(&plain, pr, |i, j| {
                norm2(&dom.delta(&pos[i], &pos[j])) < pr * pr
            });
            for i in 0..pos.len() {
                assert_eq!(nl.of(i), plain.of(i), "list of {i}");
                assert_eq!(nl.within(i, inner), plain.within(i, inner));
                assert_eq!(pairs.of(i), want.of(i), "pairs of {i}");
            }
            let count = |l: &NeighbourList| (0..pos.len()).map(|i| l.of(i).len()).sum::<usize>();
            assert!(
                count(&pairs) > 1000 && (count(&pairs) < count(&nl) || pr >= 0.12),
                "{}",
                count(&pairs)
            );
            assert_eq!(pairs.radius, pr);
        }
    }

    /// With seeds, a non-seed particle keeps its list (and its pairs) exactly when a
    /// seed lies within the radius; seeds and the others keep what the plain masked
    /// build gives them.
    #[test]
    fn non_seeds_keep_their_list_only_with_a_seed_within_the_radius() {
        let dom = Domain::new([0.0; 3], [1.0; 3]).with_periodic(0);
        let pos = random_positions::<3>(900, 17);
        let r = 0.12;
        let grid = CellGrid::build(&pos, &dom, r);
        let seed: Vec<bool> = pos.iter().map(|x| x[2] < 0.3).collect();
        let active: Vec<bool> = (0..pos.len()).map(|i| i % 7 != 3).collect();
        let (mut nl, mut pairs) = (NeighbourList::default(), NeighbourList::default());
        let (mut plain, mut plain_pairs) = (NeighbourList::default(), NeighbourList::default());
        nl.rebuild_with_pairs(
            &pos,
            &dom,
            &grid,
            r,
            0.09,
            Some(&active),
            Some(&seed),
            &mut pairs,
            0.1,
        );
        plain.rebuild_with_pairs(
            &pos,
            &dom,
            &grid,
            r,
            0.09,
            Some(&active),
            None,
            &mut plain_pairs,
            0.1,
        );
        let want = brute(&pos, &dom, r);
        let (mut kept, mut dropped) = (0, 0);
        for i in 0..pos.len() {
            let keep = seed[i] || want[i].iter().any(|&j| seed[j as usize]);
            if keep {
                assert_eq!(nl.of(i), plain.of(i), "list of {i}");
                assert_eq!(nl.within(i, 0.09), plain.within(i, 0.09));
                assert_eq!(pairs.of(i), plain_pairs.of(i), "pairs of {i}");
                kept += (active[i] && !seed[i]) as usize;
            } else {
                assert!(
                    nl.of(i).is_empty() && pairs.of(i).is_empty(),
                    "particle {i}"
                );
                dropped += active[i] as usize;
            }
        }
        assert!(kept > 50 && dropped > 200, "kept {kept}, dropped {dropped}");
    }

    #[test]
    fn grid_matches_brute_force_2d_3d_periodic() {
        check::<2>(None);
        check::<2>(Some(0));
        check::<3>(None);
        check::<3>(Some(1));
    }
}
