//! Domain decomposition for runs over several processes (`mpiexec -n N splashdown run`): the
//! scene is cut into slabs along one axis, one slab a rank. A rank owns the particles whose
//! coordinate along the axis lies in its slab and holds, beside them, copies (ghosts) of the
//! particles of the other slabs within `halo` of its own: every particle a term of one of its
//! own particles reads, through every chain of neighbour passes a step makes (see
//! [`halo_passes`]). The ghosts are replaced by their owners' state after every step
//! (`Simulation::emigrants` and `Simulation::settle`), so between steps every rank's particles
//! are exactly their owners'.
//!
//! Nothing here communicates: the cuts are computed from the whole scene, which every rank
//! builds at set-up, so every rank finds the same ones.

use crate::sph::math::Real;

/// The slabs of a decomposition and this rank's place in it.
#[derive(Debug, Clone, PartialEq)]
pub struct Slabs {
    /// The axis the slabs are cut along (0 = x).
    pub axis: usize,
    /// Rank k owns the coordinates in `cuts[k] <= x < cuts[k + 1]`; the first is −∞ and the
    /// last +∞, so that every particle has an owner wherever it goes.
    pub cuts: Vec<Real>,
    /// How far beyond its slab a rank holds the other ranks' particles (m).
    pub halo: Real,
    /// This process's rank.
    pub rank: usize,
}

impl Slabs {
    /// Ranks of the decomposition.
    pub fn ranks(&self) -> usize {
        self.cuts.len() - 1
    }

    /// The rank that owns coordinate `x` along the axis.
    #[inline]
    pub fn owner(&self, x: Real) -> usize {
        // cuts[0] = −∞ is below every x (NaN included: partition_point stops at the first
        // cut that is not below it, so a NaN goes to rank 0, whose guards then name it).
        let above = self.cuts[1..self.ranks()].partition_point(|&c| c <= x);
        above.min(self.ranks() - 1)
    }

    /// Whether rank `q` holds a particle at coordinate `x` (owned or as a ghost).
    #[inline]
    pub fn holds(&self, q: usize, x: Real) -> bool {
        x >= self.cuts[q] - self.halo && x < self.cuts[q + 1] + self.halo
    }

    /// Cuts `ranks` slabs along `axis` so that each holds about the same weight: `points` are
    /// (coordinate, weight) of every particle of the scene. A cut lies halfway between the two
    /// particles it separates.
    pub fn balanced(
        axis: usize,
        mut points: Vec<(Real, Real)>,
        ranks: usize,
        halo: Real,
        rank: usize,
    ) -> Self {
        assert!(ranks >= 1 && rank < ranks);
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        let total: Real = points.iter().map(|p| p.1).sum();
        let mut cuts = vec![Real::NEG_INFINITY];
        let mut below = 0.0;
        let mut k = 1;
        for w in points.windows(2) {
            if k == ranks {
                break;
            }
            below += w[0].1;
            if below >= total * k as Real / ranks as Real && w[1].0 > w[0].0 {
                cuts.push(0.5 * (w[0].0 + w[1].0));
                k += 1;
            }
        }
        // Fewer distinct coordinates than ranks: the last slabs are empty.
        let last = *cuts.last().expect("one cut");
        while cuts.len() < ranks {
            cuts.push(last.max(points.last().map_or(0.0, |p| p.0)) + halo * cuts.len() as Real);
        }
        cuts.push(Real::INFINITY);
        Self {
            axis,
            cuts,
            halo,
            rank,
        }
    }
}

impl Slabs {
    /// Cuts for equal shares of `hist`, a histogram of work along the axis over [lo, hi]
    /// (bins of equal width; the ranks' histograms summed), each cut interpolated within its
    /// bin. Keeps `halo` and `rank`.
    pub fn rebalanced(&self, hist: &[Real], lo: Real, hi: Real) -> Self {
        let n = self.ranks();
        let total: Real = hist.iter().sum();
        let width = (hi - lo) / hist.len().max(1) as Real;
        let mut cuts = vec![Real::NEG_INFINITY];
        let mut below = 0.0;
        let mut k = 1;
        for (b, &w) in hist.iter().enumerate() {
            while k < n && w > 0.0 && below + w >= total * k as Real / n as Real {
                let f = (total * k as Real / n as Real - below) / w;
                cuts.push(lo + (b as Real + f.clamp(0.0, 1.0)) * width);
                k += 1;
            }
            below += w;
        }
        while cuts.len() < n {
            cuts.push(hi);
        }
        cuts.push(Real::INFINITY);
        Self {
            cuts,
            ..self.clone()
        }
    }
}

/// How many support radii deep the halo must be: a particle's rates read its neighbours'
/// state (1), and with a pass before the pair loop whose results the loop reads of its
/// neighbours (extrapolated wall pressure, Antuono's density gradient) theirs too (+1); a
/// stage after the kick that reads the neighbours' new density (Shepard's filter) reads the
/// rates of particles one more radius out (+1).
pub fn halo_passes(first_pass: bool, after_kick: bool) -> usize {
    1 + usize::from(first_pass) + usize::from(after_kick)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn owner_and_holds() {
        let s = Slabs {
            axis: 0,
            cuts: vec![Real::NEG_INFINITY, 1.0, 2.0, Real::INFINITY],
            halo: 0.25,
            rank: 1,
        };
        assert_eq!(s.ranks(), 3);
        assert_eq!(s.owner(-5.0), 0);
        assert_eq!(s.owner(0.999), 0);
        assert_eq!(s.owner(1.0), 1);
        assert_eq!(s.owner(1.5), 1);
        assert_eq!(s.owner(2.0), 2);
        assert_eq!(s.owner(1e9), 2);
        assert!(s.holds(1, 0.8) && !s.holds(1, 0.7));
        assert!(s.holds(1, 2.2) && !s.holds(1, 2.25));
        assert!(s.holds(0, -1e9) && s.holds(2, 1e9));
    }

    /// Equal weights on a line: each of 4 slabs gets a quarter of the points.
    #[test]
    fn balanced_slabs_share_the_weight() {
        let pts: Vec<(Real, Real)> = (0..1000).map(|i| (i as Real * 0.01, 1.0)).collect();
        let s = Slabs::balanced(0, pts.clone(), 4, 0.05, 0);
        assert_eq!(s.cuts.len(), 5);
        for q in 0..4 {
            let n = pts.iter().filter(|p| s.owner(p.0) == q).count();
            assert_eq!(n, 250, "slab {q}: {:?}", s.cuts);
        }
        // Heavier points on the right move the cuts there.
        let heavy: Vec<(Real, Real)> = pts
            .iter()
            .map(|&(x, _)| (x, if x >= 5.0 { 3.0 } else { 1.0 }))
            .collect();
        let h = Slabs::balanced(0, heavy, 2, 0.05, 0);
        assert!(h.cuts[1] > 6.5 && h.cuts[1] < 6.8, "{:?}", h.cuts);
        // From a histogram: equal weight per bin over [0, 10): cuts at 2.5, 5, 7.5; a bin
        // holding the whole weight puts every cut inside it.
        let r = s.rebalanced(&[1.0; 10], 0.0, 10.0);
        for (c, want) in r.cuts[1..4].iter().zip([2.5, 5.0, 7.5]) {
            assert!((c - want).abs() < 1e-12, "{:?}", r.cuts);
        }
        let mut one_bin = [0.0; 10];
        one_bin[3] = 4.0;
        let r = s.rebalanced(&one_bin, 0.0, 10.0);
        assert!(
            r.cuts[1..4].iter().all(|&c| (3.0..=4.0).contains(&c)),
            "{:?}",
            r.cuts
        );
        assert!(r.cuts[1] < r.cuts[2] && r.cuts[2] < r.cuts[3]);
        // One rank: one slab of everything.
        let one = Slabs::balanced(0, pts, 1, 0.05, 0);
        assert_eq!(one.cuts, vec![Real::NEG_INFINITY, Real::INFINITY]);
    }
}
