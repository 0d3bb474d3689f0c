//! Cell-linked list: a uniform grid of cells at least one kernel support wide, particles
//! sorted by cell (counting sort, stable), so that the neighbours of a particle are a few
//! contiguous index ranges: in each of the 3^(D−1) neighbouring rows, three cells adjacent in x.

use crate::math::{Real, Vect};

/// The grid and the cell ranges of the current particle order.
#[derive(Debug, Clone)]
pub struct CellList<const D: usize> {
    origin: Vect<D>,
    inv_cell: Real,
    /// Cells per axis, including one ghost layer on each side that never holds particles.
    dims: [usize; D],
    strides: [usize; D],
    /// Linear offsets of the middle cell of every neighbouring row (3^(D−1) of them).
    row_offsets: Vec<isize>,
    /// `cell_start[c]..cell_start[c + 1]` are the particles in cell c.
    cell_start: Vec<u32>,
    /// Cell of each particle, in the current (sorted) order.
    cell_of: Vec<u32>,
    /// Permutation found by the last [`CellList::sort`]: new slot k holds old particle perm[k].
    pub perm: Vec<u32>,
    counts: Vec<u32>,
}

impl<const D: usize> CellList<D> {
    /// A grid covering the box `[lo, hi]` with cells of edge at least `min_cell` (m).
    pub fn new(lo: Vect<D>, hi: Vect<D>, min_cell: Real) -> Self {
        // One ghost layer below lo; interior cells from index 1 until hi is covered, then one
        // ghost layer above, so that the 3^D block around any interior cell is in range.
        let origin = lo - Vect::<D>::repeat(min_cell);
        let mut dims = [0usize; D];
        let mut strides = [0usize; D];
        let mut stride = 1usize;
        for k in 0..D {
            let interior = (((hi[k] - lo[k]) / min_cell).floor() as usize) + 1;
            dims[k] = interior + 2;
            strides[k] = stride;
            stride *= dims[k];
        }
        let mut row_offsets = vec![0isize];
        for &s in strides.iter().skip(1) {
            let s = s as isize;
            row_offsets = row_offsets.iter().flat_map(|&o| [o - s, o, o + s]).collect();
        }
        Self {
            origin,
            inv_cell: 1.0 / min_cell,
            dims,
            strides,
            row_offsets,
            cell_start: vec![0; stride + 1],
            cell_of: Vec::new(),
            perm: Vec::new(),
            counts: vec![0; stride],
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
            let i = (f.max(1.0) as usize).min(self.dims[k] - 2);
            c += i * self.strides[k];
        }
        c
    }

    /// Finds the cell of every position and the stable counting-sort permutation by cell.
    /// The caller permutes its arrays with `self.perm`, then calls [`CellList::rebuild_sorted`].
    pub fn sort(&mut self, pos: &[Vect<D>]) {
        self.counts.iter_mut().for_each(|c| *c = 0);
        self.cell_of.clear();
        for p in pos {
            let c = self.cell_index(p);
            self.cell_of.push(c as u32);
            self.counts[c] += 1;
        }
        let mut acc = 0u32;
        for (c, n) in self.counts.iter().enumerate() {
            self.cell_start[c] = acc;
            acc += n;
        }
        let nc = self.counts.len();
        self.cell_start[nc] = acc;
        self.perm.clear();
        self.perm.resize(pos.len(), 0);
        // Reuse counts as the running insertion cursor of each cell.
        for c in 0..nc {
            self.counts[c] = self.cell_start[c];
        }
        for (i, &c) in self.cell_of.iter().enumerate() {
            let slot = &mut self.counts[c as usize];
            self.perm[*slot as usize] = i as u32;
            *slot += 1;
        }
        // After the caller permutes, the cell of slot k is the cell of old particle perm[k].
        let cells: &mut Vec<u32> = &mut self.cell_of;
        for c in 0..nc {
            let (s, e) = (self.cell_start[c] as usize, self.cell_start[c + 1] as usize);
            for k in s..e {
                cells[k] = c as u32;
            }
        }
    }

    /// Cell of particle `i` in the sorted order.
    #[inline(always)]
    pub fn cell_of(&self, i: usize) -> usize {
        self.cell_of[i] as usize
    }

    /// Calls `f(start, end)` for the contiguous particle ranges that can hold neighbours of a
    /// point in cell `c`.
    #[inline(always)]
    pub fn for_each_range(&self, c: usize, mut f: impl FnMut(usize, usize)) {
        for &o in &self.row_offsets {
            let mid = (c as isize + o) as usize;
            let s = self.cell_start[mid - 1] as usize;
            let e = self.cell_start[mid + 2] as usize;
            if e > s {
                f(s, e);
            }
        }
    }

    /// Same as [`CellList::for_each_range`] for a point that need not be a particle.
    #[inline]
    pub fn for_each_range_at(&self, p: &Vect<D>, f: impl FnMut(usize, usize)) {
        self.for_each_range(self.cell_index(p), f)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every pair within the cut-off is found exactly once, compared with brute force.
    fn brute_force_matches<const D: usize>(n: usize) {
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as Real / (1u64 << 53) as Real
        };
        let lo = Vect::<D>::zeros();
        let hi = Vect::<D>::repeat(1.0);
        let cut = 0.13;
        let mut pos: Vec<Vect<D>> = (0..n).map(|_| Vect::<D>::from_fn(|_, _| rnd())).collect();
        let mut cl = CellList::<D>::new(lo, hi, cut);
        cl.sort(&pos);
        pos = cl.perm.iter().map(|&p| pos[p as usize]).collect();
        for i in 0..n {
            let mut found = Vec::new();
            cl.for_each_range(cl.cell_of(i), |s, e| {
                for j in s..e {
                    if j != i && (pos[i] - pos[j]).norm() < cut {
                        found.push(j);
                    }
                }
            });
            found.sort();
            let brute: Vec<usize> =
                (0..n).filter(|&j| j != i && (pos[i] - pos[j]).norm() < cut).collect();
            assert_eq!(found, brute, "particle {i}");
        }
    }

    #[test]
    fn cell_list_finds_all_pairs_2d() {
        brute_force_matches::<2>(800);
    }

    #[test]
    fn cell_list_finds_all_pairs_3d() {
        brute_force_matches::<3>(600);
    }
}
