//! Cell-linked list: a uniform grid of cells, particles sorted by cell (counting sort, stable),
//! so that the neighbours of a particle are a few contiguous index ranges. With cells of edge
//! `support / reach`, a particle's neighbours lie in the (2·reach + 1)^D block of cells around
//! its own: (2·reach + 1)^(D−1) rows, each a run of 2·reach + 1 cells adjacent in x, which are
//! contiguous in the sorted order. Half-support cells (reach 2) test fewer candidates than
//! full-support ones: 25 (κh/2)² against 9 (κh)² of area in 2D, 125/8 against 27 (κh)³ in 3D.

use crate::sph::math::{Real, Vect};
use rayon::prelude::*;

/// The grid and the cell ranges of the current particle order.
#[derive(Debug, Clone)]
pub struct CellList<const D: usize> {
    origin: Vect<D>,
    inv_cell: Real,
    /// Cells per axis, including one ghost layer on each side that never holds particles.
    dims: [usize; D],
    strides: [usize; D],
    /// Linear offsets of the middle cell of every neighbouring row ((2·reach + 1)^(D−1)).
    row_offsets: Vec<isize>,
    /// Cells searched on each side of a particle's own cell.
    reach: usize,
    /// `cell_start[c]..cell_start[c + 1]` are the particles in cell c.
    cell_start: Vec<u32>,
    /// Cell of each particle, in the current (sorted) order.
    cell_of: Vec<u32>,
    /// `fluid_before[c]`: fluid particles in cells before c, so that a contiguous run of cells
    /// can be skipped when it holds no fluid (boundary particles only interact with fluid).
    fluid_before: Vec<u32>,
    /// Permutation found by the last [`CellList::sort`]: new slot k holds old particle perm[k].
    pub perm: Vec<u32>,
    counts: Vec<u32>,
    fluid_counts: Vec<u32>,
    cell_tmp: Vec<u32>,
}

impl<const D: usize> CellList<D> {
    /// A grid covering the box `[lo, hi]` whose neighbour blocks reach at least `search`
    /// (m) from any point: cells of edge `search / reach`.
    pub fn new(lo: Vect<D>, hi: Vect<D>, search: Real, reach: usize) -> Self {
        assert!(reach >= 1);
        let min_cell = search / reach as Real;
        // `reach` ghost layers below lo; interior cells until hi is covered, then `reach` ghost
        // layers above, so that the block around any interior cell is in range.
        let origin = lo - Vect::<D>::repeat(min_cell * reach as Real);
        let mut dims = [0usize; D];
        let mut strides = [0usize; D];
        let mut stride = 1usize;
        for k in 0..D {
            let interior = (((hi[k] - lo[k]) / min_cell).floor() as usize) + 1;
            dims[k] = interior + 2 * reach;
            strides[k] = stride;
            stride *= dims[k];
        }
        let mut row_offsets = vec![0isize];
        for &s in strides.iter().skip(1) {
            let s = s as isize;
            let r = reach as isize;
            row_offsets = row_offsets
                .iter()
                .flat_map(|&o| (-r..=r).map(move |d| o + d * s))
                .collect();
        }
        Self {
            origin,
            inv_cell: 1.0 / min_cell,
            dims,
            strides,
            row_offsets,
            reach,
            cell_start: vec![0; stride + 1],
            cell_of: Vec::new(),
            fluid_before: vec![0; stride + 1],
            perm: Vec::new(),
            counts: vec![0; stride],
            fluid_counts: vec![0; stride],
            cell_tmp: Vec::new(),
        }
    }

    pub fn cell_count(&self) -> usize {
        self.counts.len()
    }

    /// Linear cell index of a point, clamped into the interior cells (a point outside the
    /// grid is caught by the domain guard; clamping keeps the search in bounds meanwhile).
    #[inline(always)]
    pub fn cell_index(&self, p: &Vect<D>) -> usize {
        let mut c = 0usize;
        for k in 0..D {
            let f = ((p[k] - self.origin[k]) * self.inv_cell).floor();
            let r = self.reach;
            let i = (f.max(r as Real) as usize).min(self.dims[k] - 1 - r);
            c += i * self.strides[k];
        }
        c
    }

    /// Finds the cell of every position and the stable counting-sort permutation by cell, and
    /// counts the fluid particles per cell (`is_fluid` of the particle's index before sorting).
    /// The caller then permutes its arrays with `self.perm`.
    pub fn sort(&mut self, pos: &[Vect<D>], is_fluid: impl Fn(usize) -> bool + Sync) {
        let n = pos.len();
        // Cell of every particle (parallel), then the histograms of particles and of fluid.
        let mut tmp = std::mem::take(&mut self.cell_tmp);
        tmp.resize(n, 0);
        tmp.par_iter_mut()
            .zip(pos)
            .with_min_len(4096)
            .for_each(|(c, p)| *c = self.cell_index(p) as u32);
        self.cell_tmp = tmp;
        self.counts.fill(0);
        self.fluid_counts.fill(0);
        for (i, &c) in self.cell_tmp.iter().enumerate() {
            self.counts[c as usize] += 1;
            self.fluid_counts[c as usize] += is_fluid(i) as u32;
        }
        // One pass over the cells: starts, fluid prefix, and the insertion cursors (in counts).
        let (mut acc, mut fluid) = (0u32, 0u32);
        for c in 0..self.counts.len() {
            self.cell_start[c] = acc;
            self.fluid_before[c] = fluid;
            acc += self.counts[c];
            fluid += self.fluid_counts[c];
            self.counts[c] = self.cell_start[c];
        }
        let nc = self.counts.len();
        self.cell_start[nc] = acc;
        self.fluid_before[nc] = fluid;
        // Stable scatter, then the cell of each sorted slot.
        self.perm.resize(n, 0);
        for (i, &c) in self.cell_tmp.iter().enumerate() {
            let slot = &mut self.counts[c as usize];
            self.perm[*slot as usize] = i as u32;
            *slot += 1;
        }
        self.cell_of.resize(n, 0);
        let tmp = &self.cell_tmp;
        self.cell_of
            .par_iter_mut()
            .zip(&self.perm[..])
            .with_min_len(4096)
            .for_each(|(c, &p)| *c = tmp[p as usize]);
    }

    /// Cell of particle `i` in the sorted order.
    #[inline(always)]
    pub fn cell_of(&self, i: usize) -> usize {
        self.cell_of[i] as usize
    }

    /// The contiguous particle ranges that can hold neighbours of a point in cell `c`: the one
    /// neighbour search every pass uses (the vectorised pair loop walks the ranges four
    /// candidates at a time; the scalar passes take [`Ranges::candidates`]).
    #[inline(always)]
    pub fn ranges(&self, c: usize) -> Ranges<'_, D> {
        Ranges {
            cells: self,
            c,
            row: 0,
            fluid_only: false,
        }
    }

    /// Like [`CellList::ranges`], but only the ranges that hold fluid particles (boundary
    /// particles interact with fluid only). The ranges may still hold boundary particles.
    #[inline(always)]
    pub fn fluid_ranges(&self, c: usize) -> Ranges<'_, D> {
        Ranges {
            cells: self,
            c,
            row: 0,
            fluid_only: true,
        }
    }

    /// [`CellList::ranges`] around a point that need not be a particle (a probe).
    #[inline]
    pub fn ranges_at(&self, p: &Vect<D>) -> Ranges<'_, D> {
        self.ranges(self.cell_index(p))
    }
}

/// Iterator over the neighbour ranges of a cell ([`CellList::ranges`]).
pub struct Ranges<'a, const D: usize> {
    cells: &'a CellList<D>,
    c: usize,
    row: usize,
    fluid_only: bool,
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
        let r = cl.reach;
        while self.row < cl.row_offsets.len() {
            let mid = (self.c as isize + cl.row_offsets[self.row]) as usize;
            self.row += 1;
            let (s, e) = (
                cl.cell_start[mid - r] as usize,
                cl.cell_start[mid + r + 1] as usize,
            );
            let keep = if self.fluid_only {
                cl.fluid_before[mid + r + 1] > cl.fluid_before[mid - r]
            } else {
                e > s
            };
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

    /// Every pair within the cut-off is found exactly once, compared with brute force.
    fn brute_force_matches<const D: usize>(n: usize, reach: usize) {
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as Real / (1u64 << 53) as Real
        };
        let lo = Vect::<D>::zeros();
        let hi = Vect::<D>::repeat(1.0);
        let cut = 0.13;
        let mut pos: Vec<Vect<D>> = (0..n).map(|_| Vect::<D>::from_fn(|_, _| rnd())).collect();
        let mut cl = CellList::<D>::new(lo, hi, cut, reach);
        cl.sort(&pos, |_| true);
        pos = cl.perm.iter().map(|&p| pos[p as usize]).collect();
        for i in 0..n {
            // The fluid-only ranges hold every neighbour when every particle is fluid.
            let fluid: Vec<usize> = cl
                .fluid_ranges(cl.cell_of(i))
                .candidates()
                .filter(|&j| j != i && (pos[i] - pos[j]).norm() < cut)
                .collect();
            let mut found: Vec<usize> = cl
                .ranges(cl.cell_of(i))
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
