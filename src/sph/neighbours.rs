//! Cell-linked list: a uniform grid of cells, particles sorted by cell (counting sort, stable),
//! so that the neighbours of a particle are a few contiguous index ranges. With cells of edge
//! `support / reach`, a particle's neighbours lie in the (2·reach + 1)^D block of cells around
//! its own: (2·reach + 1)^(D−1) rows, each a run of 2·reach + 1 cells adjacent in x, which are
//! contiguous in the sorted order. Half-support cells (reach 2) test fewer candidates than
//! full-support ones: 25 (κh/2)² against 9 (κh)² of area in 2D, 125/8 against 27 (κh)³ in 3D.
//!
//! With variable resolution ([`CellList::with_levels`]) the cells are sized by the finest
//! particles and every particle gets its own reach, enough for the widest pair it can be in:
//! a pair interacts within κh_ij, h_ij = (h_i + h_j)/2, so particle i searches
//! ⌈reach·(h_i + H_i)/(2h_min)⌉ cells, H_i the largest h in the 5^D blocks (of half the largest
//! reach in cells per axis) around its own, which hold every cell a partner could be in. Fine particles
//! away from coarser ones keep the uniform reach, so the fine region costs what a uniform fine
//! run costs.

use crate::sph::math::{Real, Vect};
use crate::sph::particles::Column;
use rayon::prelude::*;

/// The grid and the cell ranges of the current particle order.
#[derive(Debug, Clone)]
pub struct CellList<const D: usize> {
    origin: Vect<D>,
    inv_cell: Real,
    /// Cells per axis, including one ghost layer on each side that never holds particles.
    dims: [usize; D],
    strides: [usize; D],
    /// For each reach r (index r), the linear offsets of the middle cell of every neighbouring
    /// row ((2r + 1)^(D−1) of them).
    row_offsets: Vec<Vec<isize>>,
    /// For each reach, the offsets of `row_offsets` that are positive: the rows after the own
    /// one in the sorted order (the half shell, [`CellList::forward_ranges`]).
    forward_offsets: Vec<Vec<isize>>,
    /// Cells searched on each side of a particle's own cell (at the finest h).
    reach: usize,
    /// The largest reach any particle gets (= `reach` in a uniform run); the ghost layers.
    max_reach: usize,
    /// Smoothing length that `reach` is sized for (variable resolution only).
    h_min: Real,
    /// Reach of each particle in the sorted order; empty in a uniform run.
    reach_of: Vec<u8>,
    /// Blocks of half the widest reach with the largest h around each (variable resolution
    /// only; [`Blocks`]).
    blocks: Blocks<D>,
    /// `cell_start[c]..cell_start[c + 1]` are the particles in cell c.
    cell_start: Vec<u32>,
    /// Cell of each particle, in the current (sorted) order.
    cell_of: Vec<u32>,
    /// One bit a cell, set when the cell holds a fluid particle, so that a contiguous run of
    /// cells can be skipped when it holds no fluid (boundary particles only interact with
    /// fluid); [`CellList::any_fluid`]. (A prefix count of u32 a cell held 4 B a cell, 9 B a
    /// particle on the 2D dam break's mostly empty tank.)
    fluid_cells: Vec<u64>,
    /// Permutation found by the last [`CellList::sort`]: new slot k holds old particle perm[k].
    pub perm: Vec<u32>,
}

impl<const D: usize> CellList<D> {
    /// A grid covering the box `[lo, hi]` whose neighbour blocks reach at least `search`
    /// (m) from any point: cells of edge `search / reach`.
    pub fn new(lo: Vect<D>, hi: Vect<D>, search: Real, reach: usize) -> Self {
        Self::build(lo, hi, search, reach, reach, 0.0)
    }

    /// A grid for particles of smoothing lengths from `h_min` to `h_max`, with `search` the
    /// search radius of the finest pairs (κ h_min times the skin): cells of edge
    /// `search / reach`, and reaches up to `reach · h_max / h_min` (see the module doc).
    pub fn with_levels(
        lo: Vect<D>,
        hi: Vect<D>,
        search: Real,
        reach: usize,
        h_min: Real,
        h_max: Real,
    ) -> Self {
        let max_reach = ((reach as Real * h_max / h_min) - 1e-9)
            .ceil()
            .max(reach as Real);
        Self::build(lo, hi, search, reach, max_reach as usize, h_min)
    }

    fn build(
        lo: Vect<D>,
        hi: Vect<D>,
        search: Real,
        reach: usize,
        max_reach: usize,
        h_min: Real,
    ) -> Self {
        assert!(reach >= 1 && max_reach >= reach && max_reach < 256);
        let min_cell = search / reach as Real;
        // `max_reach` ghost layers below lo; interior cells until hi is covered, then
        // `max_reach` ghost layers above, so that the block around any interior cell is in range.
        let origin = lo - Vect::<D>::repeat(min_cell * max_reach as Real);
        let mut dims = [0usize; D];
        let mut strides = [0usize; D];
        let mut stride = 1usize;
        for k in 0..D {
            let interior = (((hi[k] - lo[k]) / min_cell).floor() as usize) + 1;
            dims[k] = interior + 2 * max_reach;
            strides[k] = stride;
            stride *= dims[k];
        }
        let row_offsets: Vec<Vec<isize>> = (0..=max_reach)
            .map(|r| {
                let mut offsets = vec![0isize];
                for &s in strides.iter().skip(1) {
                    let s = s as isize;
                    let r = r as isize;
                    offsets = offsets
                        .iter()
                        .flat_map(|&o| (-r..=r).map(move |d| o + d * s))
                        .collect();
                }
                offsets
            })
            .collect();
        let variable = max_reach > reach;
        let forward_offsets = row_offsets
            .iter()
            .map(|o| o.iter().copied().filter(|&d| d > 0).collect())
            .collect();
        Self {
            origin,
            inv_cell: 1.0 / min_cell,
            dims,
            strides,
            row_offsets,
            forward_offsets,
            reach,
            max_reach,
            h_min,
            reach_of: Vec::new(),
            blocks: if variable {
                Blocks::new(&dims, max_reach)
            } else {
                Blocks::default()
            },
            cell_start: vec![0; stride + 1],
            cell_of: Vec::new(),
            fluid_cells: vec![0; stride.div_ceil(64)],
            perm: Vec::new(),
        }
    }

    /// Particles in the list's last sort (the end of the last cell's range).
    pub fn sorted_len(&self) -> usize {
        self.cell_start.last().map_or(0, |&e| e as usize)
    }

    pub fn cell_count(&self) -> usize {
        self.cell_start.len() - 1
    }

    /// Whether any of cells a..b holds a fluid particle.
    #[inline(always)]
    pub fn any_fluid(&self, a: usize, b: usize) -> bool {
        any_bit(&self.fluid_cells, a, b)
    }

    /// Sets one bit a cell in `bits`, for the cells holding a particle that `marked` says
    /// (sorted order): what [`CellList::forward_ranges_marked`] keeps.
    pub fn mark_cells(&self, bits: &mut Vec<u64>, marked: impl Fn(usize) -> bool) {
        bits.clear();
        bits.resize(self.cell_count().div_ceil(64), 0);
        for (i, &c) in self.cell_of.iter().enumerate() {
            if marked(i) {
                bits[c as usize / 64] |= 1u64 << (c % 64);
            }
        }
    }

    /// Heap bytes held by the grid and the per-particle arrays (capacities).
    pub fn heap_bytes(&self) -> usize {
        4 * (self.cell_start.capacity() + self.cell_of.capacity() + self.perm.capacity())
            + 8 * self.fluid_cells.capacity()
            + self.reach_of.capacity()
            + 8 * (self.blocks.hmax.capacity()
                + self.blocks.dilated.capacity()
                + self.blocks.scratch.capacity())
    }

    /// Linear cell index of a point, clamped into the interior cells (a point outside the
    /// grid is caught by the domain guard; clamping keeps the search in bounds meanwhile).
    #[inline(always)]
    pub fn cell_index(&self, p: &Vect<D>) -> usize {
        let mut c = 0usize;
        for k in 0..D {
            // Truncation is the floor for the coordinates that are not clamped (at least
            // `max_reach`, the ghost layers); below, both clamp to the first interior cell, and
            // so does NaN (`as` gives 0). (`floor` is a libm call on the portable build.)
            let f = ((p[k] - self.origin[k]) * self.inv_cell) as i64;
            let r = self.max_reach as i64;
            let i = f.clamp(r, self.dims[k] as i64 - 1 - r) as usize;
            c += i * self.strides[k];
        }
        c
    }

    /// Finds the cell of every position and the stable counting-sort permutation by cell, and
    /// counts the fluid particles per cell (`is_fluid` of the particle's index before sorting).
    /// With variable resolution, `h` (smoothing lengths before sorting) sets each particle's
    /// reach. The caller then permutes its arrays with `self.perm`.
    pub fn sort(&mut self, pos: &[Vect<D>], h: &Column, is_fluid: impl Fn(usize) -> bool + Sync) {
        let n = pos.len();
        // Cell of every particle in the order before the sort (parallel), in `cell_of`'s
        // buffer until the scatter, then the histograms of particles and of fluid.
        let mut old = std::mem::take(&mut self.cell_of);
        old.resize(n, 0);
        old.par_iter_mut()
            .zip(pos)
            .with_min_len(4096)
            .for_each(|(c, p)| *c = self.cell_index(p) as u32);
        // The histogram of particles, cell c counted at c + 1, then its inclusive prefix sum
        // in place: cell_start[c + 1] is where cell c ends; and the cells holding fluid.
        self.cell_start.fill(0);
        self.fluid_cells.fill(0);
        for (i, &c) in old.iter().enumerate() {
            let c = c as usize;
            self.cell_start[c + 1] += 1;
            self.fluid_cells[c / 64] |= (is_fluid(i) as u64) << (c % 64);
        }
        for c in 1..self.cell_start.len() {
            self.cell_start[c] += self.cell_start[c - 1];
        }
        // Stable scatter from the back: each particle, last first, takes the last free slot of
        // its cell, which moves cell_start[c + 1] down to where cell c starts. Shifting the
        // array down by one then gives the starts, and n at the end.
        self.perm.resize(n, 0);
        for (i, &c) in old.iter().enumerate().rev() {
            let end = &mut self.cell_start[c as usize + 1];
            *end -= 1;
            self.perm[*end as usize] = i as u32;
        }
        let nc = self.cell_start.len() - 1;
        self.cell_start.copy_within(1.., 0);
        self.cell_start[nc] = n as u32;
        // The cells in the sorted order, found again from the positions (the same function, so
        // the same cells) rather than gathered from a second array.
        let mut sorted = old;
        sorted
            .par_iter_mut()
            .zip(&self.perm[..])
            .with_min_len(4096)
            .for_each(|(c, &p)| *c = self.cell_index(&pos[p as usize]) as u32);
        self.cell_of = sorted;
        if self.max_reach > self.reach {
            self.set_reaches(h);
        }
    }

    /// Each particle's reach from the largest h within `max_reach` cells of its own:
    /// ⌈reach·(h_i + H)/(2 h_min)⌉ (see the module doc).
    fn set_reaches(&mut self, h: &Column) {
        // Per block: the largest h of its particles, then dilated over the blocks around.
        let b = &mut self.blocks;
        b.hmax.fill(0.0);
        for (&c, &i) in self.cell_of.iter().zip(&self.perm) {
            let k = b.block_of(c as usize, &self.strides);
            b.hmax[k] = b.hmax[k].max(h[i as usize]);
        }
        b.dilate();
        self.reach_of.resize(self.perm.len(), 0);
        let (reach, max_reach) = (self.reach as Real, self.max_reach as Real);
        let scale = reach / (2.0 * self.h_min);
        let (perm, cell_of, blocks, strides) =
            (&self.perm, &self.cell_of, &self.blocks, &self.strides);
        self.reach_of
            .par_iter_mut()
            .enumerate()
            .with_min_len(4096)
            .for_each(|(k, r)| {
                let hmax = blocks.around(cell_of[k] as usize, strides);
                let need = (scale * (h[perm[k] as usize] + hmax) - 1e-9).ceil();
                *r = need.clamp(reach, max_reach) as u8;
            });
    }

    /// Cells searched on each side of particle `i` (sorted order).
    #[inline(always)]
    pub fn reach_of(&self, i: usize) -> usize {
        if self.reach_of.is_empty() {
            self.reach
        } else {
            self.reach_of[i] as usize
        }
    }

    /// How far (m) the cells searched around particle `i` reach at least: every partner it
    /// has lies within this distance ([`CellList::reach_of`] cells of the grid's edge).
    #[inline(always)]
    pub fn reach_length_of(&self, i: usize) -> Real {
        self.reach_of(i) as Real / self.inv_cell
    }

    /// Cell of particle `i` in the sorted order.
    #[inline(always)]
    pub fn cell_of(&self, i: usize) -> usize {
        self.cell_of[i] as usize
    }

    /// How far (m) the point `x` lies outside the box of the cell particle `i` was sorted into
    /// (0 inside): the list still finds every pair while no particle is farther than half the
    /// cells' skin from its cell ([`crate::sph::simulation::Simulation`]'s re-sort test). Two
    /// particles within κh of each other then lie in cells whose boxes are at most κh + skin
    /// apart, which the search's reach covers. (Measured from the position at the sort instead,
    /// the test needed a copy of every position, 8 B a particle in 2D and 12 B in 3D, and
    /// was stricter: a particle sorted near a cell's face may drift further from the face's
    /// other side.)
    #[inline(always)]
    pub fn outside_own_cell(&self, i: usize, x: &Vect<D>) -> Real {
        // Most particles are still in their cell: the cell of x, without a division.
        if self.cell_index(x) == self.cell_of[i] as usize {
            return 0.0;
        }
        self.outside_cell(self.cell_of[i] as usize, x)
    }

    /// [`CellList::outside_own_cell`] for a point not in cell `cell`.
    #[inline(never)]
    fn outside_cell(&self, cell: usize, x: &Vect<D>) -> Real {
        let mut rest = cell;
        let mut d2 = 0.0;
        for k in (0..D).rev() {
            let c = rest / self.strides[k];
            rest %= self.strides[k];
            // The point's coordinate in cells; outside [c, c + 1] by `out` cells. The first
            // and last interior cells also hold every point beyond them ([`Self::cell_index`]
            // clamps), so their boxes are open on that side.
            let u = (x[k] - self.origin[k]) * self.inv_cell;
            let r = self.max_reach;
            let below = if c == r { 0.0 } else { c as Real - u };
            let above = if c == self.dims[k] - 1 - r {
                0.0
            } else {
                u - (c + 1) as Real
            };
            let out = below.max(above).max(0.0);
            d2 += out * out;
        }
        d2.sqrt() / self.inv_cell
    }

    /// The contiguous particle ranges that can hold neighbours of a point in cell `c`: the one
    /// neighbour search every pass uses (the vectorised pair loop walks the ranges four
    /// candidates at a time; the scalar passes take [`Ranges::candidates`]).
    #[inline(always)]
    pub fn ranges(&self, i: usize) -> Ranges<'_, D> {
        self.ranges_with(self.cell_of(i), self.reach_of(i), false)
    }

    /// Like [`CellList::ranges`], but only the ranges that hold fluid particles (boundary
    /// particles interact with fluid only). The ranges may still hold boundary particles.
    #[inline(always)]
    pub fn fluid_ranges(&self, i: usize) -> Ranges<'_, D> {
        self.ranges_with(self.cell_of(i), self.reach_of(i), true)
    }

    /// The half shell of particle `i`: every candidate j that comes after i in the order of
    /// rows (the rows of [`CellList::ranges`] whose offset is positive, lexicographic in z,
    /// y), and i's own row from its own cell on (the own cell's particles up to i included,
    /// which the caller masks: j > i; starting at the cell keeps the lanes every particle of
    /// the cell loads the same). Each pair of [`CellList::ranges`] is in exactly one of its
    /// particles' half shells (j in i's ⇔ i not in j's), so a loop over half shells meets
    /// every pair once.
    ///
    /// (Trimming each row to the cells within the search ball was measured: 10 % slower on
    /// the 3D obstacle case, the per-row arithmetic costing more than the candidates saved.)
    #[inline(always)]
    pub fn forward_ranges(&self, i: usize) -> HalfShell<'_, D> {
        self.forward_ranges_marked(i, false, None)
    }

    /// Like [`CellList::forward_ranges`], but only the rows that hold fluid particles.
    #[inline(always)]
    pub fn forward_fluid_ranges(&self, i: usize) -> HalfShell<'_, D> {
        self.forward_ranges_marked(i, true, None)
    }

    /// [`CellList::forward_ranges`] (`fluid_only`: [`CellList::forward_fluid_ranges`]), and
    /// with `marked` only the rows that hold a cell whose bit is set in it
    /// ([`CellList::mark_cells`]): the half shell of a particle that needs no rates of its
    /// own, which meets only the partners that do (per-level time stepping).
    #[inline(always)]
    pub fn forward_ranges_marked<'a>(
        &'a self,
        i: usize,
        fluid_only: bool,
        marked: Option<&'a [u64]>,
    ) -> HalfShell<'a, D> {
        let (c, r) = (self.cell_of(i), self.reach_of(i));
        let e = c + r + 1;
        let own = if (!fluid_only || self.any_fluid(c, e))
            && marked.is_none_or(|bits| any_bit(bits, c, e))
        {
            (self.cell_start[c] as usize, self.cell_start[e] as usize)
        } else {
            (0, 0)
        };
        HalfShell {
            own,
            rows: Ranges {
                cells: self,
                offsets: &self.forward_offsets[r],
                r,
                c,
                row: 0,
                fluid_only,
                marked,
            },
        }
    }

    /// Slabs of the particle order for the half-shell loop: runs of whole planes of cells
    /// along the last axis, each `max_reach + 1` planes thick, as particle ranges into `out`.
    /// A half shell reaches at most `max_reach` planes up, so the pairs of slab k's particles
    /// lie in slabs k and k + 1: the even slabs can run at the same time, then the odd ones.
    /// A batch of lanes that runs past the end of a range would spill into whatever particles
    /// come next, which past empty planes can be two slabs on, so the pair loop stores whole
    /// vectors only up to the end of slab k + 1 and masks the lanes beyond. The partition
    /// depends on the grid only, not on the thread count.
    pub fn slabs(&self, out: &mut Vec<(usize, usize)>) {
        out.clear();
        let plane = self.strides[D - 1];
        let planes = self.dims[D - 1];
        let w = self.max_reach + 1;
        let mut p = 0;
        while p < planes {
            let q = (p + w).min(planes);
            let (s, e) = (
                self.cell_start[p * plane] as usize,
                self.cell_start[q * plane] as usize,
            );
            out.push((s, e));
            p = q;
        }
    }

    /// The ranges around a point that need not be a particle (a probe), wide enough for the
    /// coarsest particle's support.
    #[inline]
    pub fn ranges_at(&self, p: &Vect<D>) -> Ranges<'_, D> {
        self.ranges_with(self.cell_index(p), self.max_reach, false)
    }

    /// The largest reach any particle gets, in cells (= the uniform reach without levels).
    #[inline]
    pub fn widest_reach(&self) -> usize {
        self.max_reach
    }

    /// How far (m) `r` cells of the grid reach at least ([`CellList::reach_length_of`]).
    #[inline]
    pub fn reach_length(&self, r: usize) -> Real {
        r as Real / self.inv_cell
    }

    #[inline(always)]
    fn ranges_with(&self, c: usize, r: usize, fluid_only: bool) -> Ranges<'_, D> {
        Ranges {
            cells: self,
            offsets: &self.row_offsets[r],
            r,
            c,
            row: 0,
            fluid_only,
            marked: None,
        }
    }
}

/// Blocks of `size` cells per axis (half the widest reach, rounded up) with the largest h of the
/// particles in each, and that largest h dilated over the 5^D blocks around each block: every
/// cell within the widest reach of a cell lies in the 5^D blocks around the cell's own
/// (a reach of at most 2·size cells crosses at most two block borders), so a particle looks up
/// one dilated value instead of visiting blocks.
#[derive(Debug, Clone)]
struct Blocks<const D: usize> {
    size: usize,
    dims: [usize; D],
    strides: [usize; D],
    hmax: Vec<Real>,
    dilated: Vec<Real>,
    /// One axis's input to [`Blocks::dilate`], kept so that a sort allocates nothing.
    scratch: Vec<Real>,
}

impl<const D: usize> Default for Blocks<D> {
    fn default() -> Self {
        Self {
            size: 1,
            dims: [0; D],
            strides: [0; D],
            hmax: Vec::new(),
            dilated: Vec::new(),
            scratch: Vec::new(),
        }
    }
}

/// Blocks on each side that [`Blocks::dilate`] spans.
const BLOCK_SPAN: isize = 2;

impl<const D: usize> Blocks<D> {
    fn new(cell_dims: &[usize; D], max_reach: usize) -> Self {
        let size = max_reach.div_ceil(2).max(1);
        let mut dims = [0usize; D];
        let mut strides = [0usize; D];
        let mut stride = 1;
        for k in 0..D {
            dims[k] = cell_dims[k].div_ceil(size);
            strides[k] = stride;
            stride *= dims[k];
        }
        Self {
            size,
            dims,
            strides,
            hmax: vec![0.0; stride],
            dilated: vec![0.0; stride],
            scratch: vec![0.0; stride],
        }
    }

    /// Block coordinates of cell `c` (cell strides `cs`).
    #[inline]
    fn coords(&self, c: usize, cs: &[usize; D]) -> [usize; D] {
        let mut rest = c;
        let mut out = [0usize; D];
        for k in (0..D).rev() {
            out[k] = rest / cs[k] / self.size;
            rest %= cs[k];
        }
        out
    }

    #[inline]
    fn block_of(&self, c: usize, cs: &[usize; D]) -> usize {
        let x = self.coords(c, cs);
        (0..D).map(|k| x[k] * self.strides[k]).sum()
    }

    /// `dilated` = the largest `hmax` within [`BLOCK_SPAN`] blocks along every axis, one axis
    /// at a time (a separable max filter).
    fn dilate(&mut self) {
        self.dilated.copy_from_slice(&self.hmax);
        let line = &mut self.scratch;
        for k in 0..D {
            let (n, stride) = (self.dims[k], self.strides[k]);
            line.copy_from_slice(&self.dilated);
            for (idx, out) in self.dilated.iter_mut().enumerate() {
                let x = (idx / stride % n) as isize;
                let mut m = 0.0 as Real;
                for d in -BLOCK_SPAN..=BLOCK_SPAN {
                    let y = x + d;
                    if y >= 0 && y < n as isize {
                        m = m.max(line[(idx as isize + d * stride as isize) as usize]);
                    }
                }
                *out = m;
            }
        }
    }

    /// The largest h within the widest reach of cell `c` (after [`Blocks::dilate`]).
    #[inline]
    fn around(&self, c: usize, cs: &[usize; D]) -> Real {
        self.dilated[self.block_of(c, cs)]
    }
}

/// Whether any of bits a..b of `words` (one bit a cell) is set.
#[inline(always)]
fn any_bit(words: &[u64], a: usize, b: usize) -> bool {
    if a >= b {
        return false;
    }
    let (first, last) = (a / 64, (b - 1) / 64);
    let lo = !0u64 << (a % 64);
    let hi = !0u64 >> (63 - (b - 1) % 64);
    if first == last {
        words[first] & lo & hi != 0
    } else {
        words[first] & lo != 0
            || words[first + 1..last].iter().any(|&x| x != 0)
            || words[last] & hi != 0
    }
}

/// The ranges of a half shell ([`CellList::forward_ranges`]): the own row's (possibly empty),
/// then the rows after.
pub struct HalfShell<'a, const D: usize> {
    own: (usize, usize),
    rows: Ranges<'a, D>,
}

impl<const D: usize> Iterator for HalfShell<'_, D> {
    type Item = (usize, usize);
    #[inline(always)]
    fn next(&mut self) -> Option<(usize, usize)> {
        if self.own.1 > self.own.0 {
            let own = self.own;
            self.own = (0, 0);
            return Some(own);
        }
        self.rows.next()
    }
}

/// Iterator over the neighbour ranges of a cell ([`CellList::ranges`]).
pub struct Ranges<'a, const D: usize> {
    cells: &'a CellList<D>,
    offsets: &'a [isize],
    r: usize,
    c: usize,
    row: usize,
    fluid_only: bool,
    /// Only rows holding a cell whose bit is set ([`CellList::forward_ranges_marked`]).
    marked: Option<&'a [u64]>,
}

impl<'a, const D: usize> Ranges<'a, D> {
    /// Every candidate index of the ranges, one at a time (for the scalar passes).
    #[inline(always)]
    pub fn candidates(self) -> impl Iterator<Item = usize> + 'a {
        self.flat_map(|(s, e)| s..e)
    }
}

impl<const D: usize> Iterator for Ranges<'_, D> {
    type Item = (usize, usize);
    #[inline(always)]
    fn next(&mut self) -> Option<(usize, usize)> {
        let cl = self.cells;
        let r = self.r;
        while self.row < self.offsets.len() {
            let mid = (self.c as isize + self.offsets[self.row]) as usize;
            self.row += 1;
            let (s, e) = (
                cl.cell_start[mid - r] as usize,
                cl.cell_start[mid + r + 1] as usize,
            );
            let keep = if self.fluid_only {
                cl.any_fluid(mid - r, mid + r + 1)
            } else {
                e > s
            } && self
                .marked
                .is_none_or(|bits| any_bit(bits, mid - r, mid + r + 1));
            if keep {
                return Some((s, e));
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Uniform numbers in [0, 1) from a fixed seed (a 64-bit LCG), so the tests are repeatable.
    fn uniform(mut seed: u64) -> impl FnMut() -> Real {
        move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as Real / (1u64 << 53) as Real
        }
    }

    /// `any_fluid` over runs of cells within one word, across two and across many agrees with
    /// counting the fluid particles of the run.
    #[test]
    fn any_fluid_agrees_with_counting() {
        let mut rnd = uniform(777u64);
        let n = 400;
        let pos: Vec<Vect<2>> = (0..n).map(|_| Vect::<2>::new(rnd(), rnd())).collect();
        // One particle in 20 fluid, so that many runs hold none.
        let fluid = |i: usize| i % 20 == 3;
        let mut cl = CellList::<2>::new(Vect::<2>::zeros(), Vect::<2>::repeat(1.0), 0.1, 2);
        cl.sort(&pos, &Column::default(), fluid);
        let cells = cl.cell_count();
        assert!(cells > 3 * 64, "runs must cross words");
        let counted = |a: usize, b: usize| {
            (a..b).any(|c| {
                (cl.cell_start[c]..cl.cell_start[c + 1])
                    .any(|k| fluid(cl.perm[k as usize] as usize))
            })
        };
        let (mut some, mut none) = (0, 0);
        for a in 0..cells {
            for len in [0, 1, 2, 5, 63, 64, 65, 130] {
                let b = (a + len).min(cells);
                let want = counted(a, b);
                assert_eq!(cl.any_fluid(a, b), want, "cells {a}..{b}");
                if want {
                    some += 1
                } else {
                    none += 1
                }
            }
        }
        assert!(
            some > 100 && none > 100,
            "{some} runs with fluid, {none} without"
        );
    }

    /// The re-sort test: 0 for the positions sorted, the distance out of the cell's box
    /// otherwise, open beyond the grid's edge cells (clamped there); and while every particle
    /// stays within half the skin of its cell, the old list still finds every pair.
    #[test]
    fn a_list_holds_while_particles_stay_within_half_the_skin_of_their_cells() {
        let mut rnd = uniform(4242u64);
        let (cut, skin) = (0.1, 1.3);
        let n = 3000;
        let pos: Vec<Vect<2>> = (0..n).map(|_| Vect::<2>::new(rnd(), rnd())).collect();
        let mut cl = CellList::<2>::new(Vect::<2>::zeros(), Vect::<2>::repeat(1.0), cut * skin, 2);
        cl.sort(&pos, &Column::default(), |_| true);
        let sorted: Vec<Vect<2>> = cl.perm.iter().map(|&p| pos[p as usize]).collect();
        assert!(sorted
            .iter()
            .enumerate()
            .all(|(i, x)| cl.outside_own_cell(i, x) == 0.0));
        // Straight out of the cell across its upper x face, by 0.01: that far out (the
        // cell's edge is 0.065, well inside the grid).
        let edge = 1.0 / cl.inv_cell;
        let c = cl.cell_of(0);
        let x0 = cl.origin[0] + ((c % cl.strides[1]) as Real + 1.0) * edge + 0.01;
        let probe = Vect::<2>::new(x0, sorted[0][1]);
        if c % cl.strides[1] != cl.dims[0] - 1 - cl.max_reach {
            assert!((cl.outside_own_cell(0, &probe) - 0.01).abs() < 1e-12);
        }
        // A particle of the last interior row, far beyond the grid's top: clamped, 0.
        let top = (0..n)
            .find(|&i| cl.cell_of(i) / cl.strides[1] == cl.dims[1] - 1 - cl.max_reach)
            .expect("a particle in the top row");
        let above = Vect::<2>::new(sorted[top][0], 5.0);
        assert_eq!(cl.outside_own_cell(top, &above), 0.0);
        // Random moves of up to a skin, kept where the test allows them.
        let allowed = 0.5 * (skin - 1.0) * cut;
        let mut moved = sorted.clone();
        let mut kept = 0;
        for (i, x) in moved.iter_mut().enumerate() {
            let step = Vect::<2>::new(rnd() - 0.5, rnd() - 0.5) * (2.0 * skin * cut);
            if cl.outside_own_cell(i, &(*x + step)) <= allowed {
                *x += step;
                kept += 1;
            }
        }
        assert!(kept > n / 10 && kept < n, "{kept} of {n} moves kept");
        for i in 0..n {
            let found: Vec<usize> = cl.ranges(i).candidates().collect();
            for j in 0..n {
                if j != i && (moved[i] - moved[j]).norm() < cut {
                    assert!(found.contains(&j), "pair {i}-{j} lost");
                }
            }
        }
    }

    /// Every pair within the cut-off is found exactly once, compared with brute force.
    fn brute_force_matches<const D: usize>(n: usize, reach: usize) {
        let mut rnd = uniform(12345u64);
        let lo = Vect::<D>::zeros();
        let hi = Vect::<D>::repeat(1.0);
        let cut = 0.13;
        let mut pos: Vec<Vect<D>> = (0..n).map(|_| Vect::<D>::from_fn(|_, _| rnd())).collect();
        let mut cl = CellList::<D>::new(lo, hi, cut, reach);
        cl.sort(&pos, &Column::default(), |_| true);
        pos = cl.perm.iter().map(|&p| pos[p as usize]).collect();
        for i in 0..n {
            // The fluid-only ranges hold every neighbour when every particle is fluid.
            let fluid: Vec<usize> = cl
                .fluid_ranges(i)
                .candidates()
                .filter(|&j| j != i && (pos[i] - pos[j]).norm() < cut)
                .collect();
            let mut found: Vec<usize> = cl
                .ranges(i)
                .candidates()
                .filter(|&j| j != i && (pos[i] - pos[j]).norm() < cut)
                .collect();
            found.sort();
            let brute: Vec<usize> = (0..n)
                .filter(|&j| j != i && (pos[i] - pos[j]).norm() < cut)
                .collect();
            assert_eq!(found, brute, "particle {i}");
            let mut fluid = fluid;
            fluid.sort();
            assert_eq!(fluid, brute, "particle {i}, fluid ranges");
        }
    }

    /// With mixed smoothing lengths every pair within κh_ij, h_ij = (h_i + h_j)/2, is found
    /// from both sides, and fine particles far from coarse ones keep the uniform reach.
    fn mixed_h_matches<const D: usize>(n: usize) {
        let mut rnd = uniform(777u64);
        let (kappa, h_min) = (2.0, 0.01);
        let mut pos: Vec<Vect<D>> = (0..n).map(|_| Vect::<D>::from_fn(|_, _| rnd())).collect();
        // Coarse (4 h_min) on the right, 2 h_min in the middle, fine on the left.
        let mut h: Vec<Real> = pos
            .iter()
            .map(|p| {
                if p[0] > 0.7 {
                    4.0 * h_min
                } else if p[0] > 0.45 {
                    2.0 * h_min
                } else {
                    h_min
                }
            })
            .collect();
        let lo = Vect::<D>::zeros();
        let hi = Vect::<D>::repeat(1.0);
        let mut cl = CellList::<D>::with_levels(lo, hi, kappa * h_min, 2, h_min, 4.0 * h_min);
        cl.sort(&pos, &Column::from(h.clone()), |_| true);
        pos = cl.perm.iter().map(|&p| pos[p as usize]).collect();
        h = cl.perm.iter().map(|&p| h[p as usize]).collect();
        let near = |i: usize, j: usize| {
            let hij = 0.5 * (h[i] + h[j]);
            j != i && (pos[i] - pos[j]).norm() < kappa * hij
        };
        let mut uniform_reach = 0;
        for i in 0..n {
            let mut found: Vec<usize> = cl.ranges(i).candidates().filter(|&j| near(i, j)).collect();
            found.sort();
            let brute: Vec<usize> = (0..n).filter(|&j| near(i, j)).collect();
            assert_eq!(found, brute, "particle {i}, h {}", h[i]);
            if pos[i][0] < 0.2 {
                assert_eq!(cl.reach_of(i), 2, "a fine particle far from coarse ones");
                uniform_reach += 1;
            }
        }
        assert!(uniform_reach > 0);
    }

    #[test]
    fn cell_list_with_levels_finds_all_pairs() {
        mixed_h_matches::<2>(3000);
        mixed_h_matches::<3>(4000);
    }

    /// The half shells meet every pair within the support once (boundary–boundary pairs
    /// excluded), with the particles moved since the sort by up to half the skin (search
    /// radius = support × skin).
    fn half_shells_match<const D: usize>(n: usize, reach: usize) {
        let mut rnd = uniform(4242u64);
        let (search, skin) = (0.13, 1.3);
        let support = search / skin;
        let drift = 0.999 * (search - support) / 2.0;
        let mut pos: Vec<Vect<D>> = (0..n).map(|_| Vect::<D>::from_fn(|_, _| rnd())).collect();
        let mut cl = CellList::<D>::new(Vect::<D>::zeros(), Vect::<D>::repeat(1.0), search, reach);
        cl.sort(&pos, &Column::default(), |i| i % 3 != 0);
        pos = cl.perm.iter().map(|&p| pos[p as usize]).collect();
        let fluid: Vec<bool> = cl.perm.iter().map(|&p| p % 3 != 0).collect();
        // Move every particle by `drift` in a random direction.
        for p in &mut pos {
            let d = Vect::<D>::from_fn(|_, _| rnd() - 0.5);
            *p += d * (drift / d.norm());
        }
        let near = |i: usize, j: usize| j != i && (pos[i] - pos[j]).norm() < support;
        let mut met = vec![Vec::new(); n];
        for i in 0..n {
            let shell: Vec<usize> = if fluid[i] {
                cl.forward_ranges(i).flat_map(|(s, e)| s..e).collect()
            } else {
                // A boundary particle's half shell holds every fluid partner.
                cl.forward_fluid_ranges(i).flat_map(|(s, e)| s..e).collect()
            };
            for j in shell.into_iter().filter(|&j| j > i && near(i, j)) {
                if fluid[i] || fluid[j] {
                    met[i].push(j);
                    met[j].push(i);
                }
            }
        }
        for i in 0..n {
            let mut got = met[i].clone();
            got.sort();
            let brute: Vec<usize> = (0..n)
                .filter(|&j| near(i, j) && (fluid[i] || fluid[j]))
                .collect();
            assert_eq!(got, brute, "particle {i}");
        }
    }

    #[test]
    fn half_shells_meet_every_pair_once() {
        half_shells_match::<2>(1500, 1);
        half_shells_match::<2>(1500, 2);
        half_shells_match::<3>(1500, 2);
    }

    #[test]
    fn cell_list_finds_all_pairs_2d() {
        brute_force_matches::<2>(800, 1);
        brute_force_matches::<2>(800, 2);
    }

    #[test]
    fn cell_list_finds_all_pairs_3d() {
        brute_force_matches::<3>(600, 1);
        brute_force_matches::<3>(600, 2);
    }
}
