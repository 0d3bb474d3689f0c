//! Variable resolution: fine particles only where a case asks for them (near a body), coarse
//! ones elsewhere, by particle splitting.
//!
//! ## The method, and why
//! Three families were read for it:
//! - **Splitting and merging** (Vacondio et al. 2013, CMAME 256:132; 2016, CMAME 300:442): a
//!   particle that enters a finer region is replaced by daughters of smaller mass and smoothing
//!   length, coarse and fine particles interact directly through a symmetric h_ij, and the
//!   particles that leave may be merged again.
//! - **Adaptive particle refinement** (Chiron et al. 2018, J. Comput. Phys. 354:552): each
//!   level is a full particle set over its region and a buffer of guard particles whose fields
//!   are interpolated from the other level; the coarse particles under a fine region stay as
//!   inactive parents.
//! - **Coupled subdomains** (Ricci, Vacondio & Tafuni 2024, DualSPHysics 5.4 variable
//!   resolution): each resolution a separate subdomain with its own time step, coupled by
//!   buffer zones where particles are created and deleted as in open boundaries.
//!
//! splashdown splits (Vacondio's family), without merging, because it is the one that meets
//! what slamming needs with the fewest moving parts: mass is conserved exactly (a daughter
//! carries m/2^D, a power of two, so the daughters' masses add to the mother's to the last
//! bit), there are no guard or buffer particles whose interpolated fields have to be kept
//! consistent, the pair loop stays one loop over one particle set (only h_ij per pair, see
//! [`crate::sph::kernel::pair_h`]), and the body, the fluid near it and the force on it see one
//! resolution. The cost: fine particles that leave a region (the jets) stay fine, so a run
//! grows by the particles its moving regions sweep, and a level interface is a region of
//! mixed h where the SPH sums are less accurate than in the bulk; it is kept away from the
//! body by the region's margin and never jumps two levels at once (nested transition bands).
//! APR and coupled subdomains give each level its own time step; with splitting, particles of
//! every level share one set, and a case may still step each level at its own dt
//! (`time_step.per_level`, hierarchical time bins: [`crate::sph::integrator::level_kick_drift`]);
//! otherwise the whole scene takes the finest particles' step.
//!
//! ## Splitting
//! A particle of spacing dp is replaced by 2^D daughters at its position ± dp/4 on every
//! axis, of mass m/2^D and smoothing length h/2, with its velocity. The daughters of a lattice
//! particle lie on the lattice of spacing dp/2, so a region refined at the start is the fine
//! lattice itself. A daughter's density is the mother's moved along the pressure gradient
//! that the momentum equation gives at the mother, ∇P = ρ(g − a), so a split in still water
//! keeps the hydrostatic pressure at the daughter's depth.
//!
//! ## Smoothing length across a level interface
//! Where particles of two sizes meet, the kernel sums of a symmetric pair kernel are not
//! consistent if h jumps with the spacing: for a coarse particle near the interface,
//! Σ_j V_j ∇W(r_ij, h_ij) ≈ ∫_fine [∇W(h_ij) − ∇W(h_i)] dV ≠ 0, and in still water the
//! pressure term then pushes the particles by (2P/ρ) of that sum, many times gravity (measured:
//! still water at 0.45 m/s after 2 s with h jumping at a one-level interface). So h does not
//! jump: a daughter keeps her mother's h where she is born, at the edge of the finer box, and
//! h falls smoothly to the fine value over [`RAMP_SPACINGS`] fine spacings inside the box
//! (h from [`Refinement::smoothing_length`], refreshed whenever the cell list is rebuilt).
//! Every particle then sees neighbours whose h is close to its own, the sums are those of a
//! slowly varying h (consistent to O(∇h)), and the conservative symmetric form holds
//! everywhere, so action equals reaction across the interface too. The price is the ramp's
//! fine particles at up to twice their own h.

use crate::sph::math::{Real, Vect};
use crate::sph::particles::{Kind, Particles};
use crate::sph::rigid::BodyState;
use nalgebra::{UnitQuaternion, Vector3};

/// Most levels a region may ask for (each halves dp).
pub const MAX_LEVELS: u8 = 3;

/// Width of the band of each intermediate level around a finer region, in that level's
/// spacings: the ramp of h ([`RAMP_SPACINGS`]) plus a support of the widest pair beyond it,
/// so that no particle meets one two levels away.
pub const TRANSITION_SPACINGS: Real = 16.0;

/// Width over which h falls from the coarser level's to the box's own inside a box, in the
/// box's spacings (three coarser spacings: about two coarse kernel supports at h = √2 dp).
pub const RAMP_SPACINGS: Real = 12.0;

/// Where a region is.
#[derive(Debug, Clone)]
pub enum Place<const D: usize> {
    /// A fixed box (m).
    Fixed { min: Vect<D>, max: Vect<D> },
    /// The bounding box of body `body` (as it moves and turns) grown by `margin` (m).
    AroundBody { body: usize, margin: Real },
}

/// One refinement region: particles inside it are split down to `levels`.
#[derive(Debug, Clone)]
pub struct Region<const D: usize> {
    pub place: Place<D>,
    /// Finest level inside the region (1 to [`MAX_LEVELS`]).
    pub levels: u8,
}

/// A box and the level the particles inside it are split to.
#[derive(Debug, Clone, Copy)]
pub struct LevelBox<const D: usize> {
    pub min: Vect<D>,
    pub max: Vect<D>,
    pub level: u8,
}

impl<const D: usize> LevelBox<D> {
    #[inline]
    fn contains(&self, x: &Vect<D>) -> bool {
        (0..D).all(|k| x[k] >= self.min[k] && x[k] <= self.max[k])
    }
}

/// The refinement of a run.
#[derive(Debug, Clone)]
pub struct Refinement<const D: usize> {
    pub regions: Vec<Region<D>>,
    /// Spacing at level 0 (m), the case's `particle_spacing`.
    pub dp0: Real,
    /// Smoothing length at level 0 (m).
    pub h0: Real,
    /// Finest level of any region.
    pub max_level: u8,
    /// The tank, for splitting its walls no deeper than the fluid reaches and for leaving the
    /// ramp of h out at a box face on a tank face; None splits every wall particle whole and
    /// ramps at every face.
    pub walls: Option<WallDepth<D>>,
}

/// Where the tank's walls are, so that a split makes no wall particle that no fluid reaches.
///
/// A tank has `tank.layers` layers of the coarse spacing, as deep as a coarse particle reaches.
/// Split whole, a refined stretch of wall would hold 2^ℓ times as many layers of 2^(Dℓ) times
/// as many particles, though a fine particle reaches only κh of its own h: on the quarter
/// Zhao rig (dp 20 mm refined twice), 12 layers of 5 mm where 4 are reached, 359k of its 628k
/// particles. A wall daughter is therefore made only if her depth in the wall (her distance
/// from the tank's inner box) is at most κh at her birth plus one of her spacings, the farthest
/// a partner of her h reaches her (a pair reaches κ(h_i + h_j)/2, and next to her the fluid's
/// h is hers, from the same ramp of [`Refinement::smoothing_length`]).
///
/// h at her birth is the one that counts: a box that moves puts a wall particle's ramp where its
/// interior was only if it moves along the wall (a body that heaves moves its box's faces that
/// cross the tank walls along themselves only in the vertical, where the ramp sits above the
/// water); a split wall particle otherwise only finds her h falling as a box arrives.
#[derive(Debug, Clone, Copy)]
pub struct WallDepth<const D: usize> {
    /// The tank's inner box (m); `max` is +∞ upwards for an open top.
    pub min: Vect<D>,
    pub max: Vect<D>,
    /// Kernel support in units of h.
    pub kappa: Real,
}

impl<const D: usize> WallDepth<D> {
    /// Distance (m) of `x` from the tank's inner box, 0 inside it.
    pub fn depth(&self, x: &Vect<D>) -> Real {
        (0..D)
            .map(|k| {
                let d = (self.min[k] - x[k]).max(x[k] - self.max[k]).max(0.0);
                d * d
            })
            .sum::<Real>()
            .sqrt()
    }

    /// True when a wall particle at `x` of smoothing length `h` and spacing `dp` is reached
    /// by the fluid (see the type's doc).
    pub fn reached(&self, x: &Vect<D>, h: Real, dp: Real) -> bool {
        self.depth(x) <= self.kappa * h + dp
    }
}

/// Axis-aligned bounds of a box given in a body frame (`bounds`, m) at pose (origin, rotation).
pub fn body_box(
    bounds: &(Vector3<Real>, Vector3<Real>),
    origin: &Vector3<Real>,
    rotation: &UnitQuaternion<Real>,
) -> (Vector3<Real>, Vector3<Real>) {
    let (lo, hi) = bounds;
    let mut min = Vector3::repeat(Real::INFINITY);
    let mut max = Vector3::repeat(Real::NEG_INFINITY);
    for c in 0..8 {
        let corner = Vector3::new(
            if c & 1 == 0 { lo.x } else { hi.x },
            if c & 2 == 0 { lo.y } else { hi.y },
            if c & 4 == 0 { lo.z } else { hi.z },
        );
        let p = origin + rotation * corner;
        min = min.inf(&p);
        max = max.sup(&p);
    }
    (min, max)
}

impl<const D: usize> Refinement<D> {
    /// Spacing at `level` (m).
    pub fn spacing(&self, level: u8) -> Real {
        self.dp0 / (1u32 << level) as Real
    }

    /// The boxes of every region at the bodies' current poses, finest first within a region:
    /// the region at its `levels`, then a band of [`TRANSITION_SPACINGS`] around it for each
    /// coarser level down to 1. `body_bounds(k)` gives body k's axis-aligned box (m).
    pub fn boxes_with(
        &self,
        body_bounds: impl Fn(usize) -> (Vector3<Real>, Vector3<Real>),
        out: &mut Vec<LevelBox<D>>,
    ) {
        out.clear();
        for region in &self.regions {
            let (mut min, mut max) = match &region.place {
                Place::Fixed { min, max } => (*min, *max),
                Place::AroundBody { body, margin } => {
                    let (lo, hi) = body_bounds(*body);
                    (
                        Vect::<D>::from_fn(|k, _| lo[k] - margin),
                        Vect::<D>::from_fn(|k, _| hi[k] + margin),
                    )
                }
            };
            out.push(LevelBox {
                min,
                max,
                level: region.levels,
            });
            for level in (1..region.levels).rev() {
                let w = TRANSITION_SPACINGS * self.spacing(level);
                min.add_scalar_mut(-w);
                max.add_scalar_mut(w);
                out.push(LevelBox { min, max, level });
            }
        }
    }

    /// [`Refinement::boxes_with`] for bodies in their current state.
    pub fn boxes(&self, bodies: &[BodyState], out: &mut Vec<LevelBox<D>>) {
        self.boxes_with(
            |k| {
                let b = &bodies[k];
                body_box(&b.surface.bounds, &b.pose.origin, &b.pose.rotation)
            },
            out,
        )
    }

    /// The smoothing length of a particle of `level` at `x`: h₀/2^ℓ of the finest box that
    /// holds it, ramped up to the next coarser level's over [`RAMP_SPACINGS`] inside the box's
    /// faces, h = h_ℓ (2 − Π_k σ(d_k/R)), σ(t) = t²(3 − 2t), d_k the depth inside the box along
    /// axis k (infinite towards a face on or beyond the tank's, [`Refinement::walls`]); kept
    /// between the particle's own h₀/2^level and twice that.
    pub fn smoothing_length(&self, boxes: &[LevelBox<D>], x: &Vect<D>, level: u8) -> Real {
        let mut h = self.h0;
        for b in boxes.iter().filter(|b| b.contains(x)) {
            // Smoothstep per axis of the depth inside each face pair, multiplied: h is C¹
            // across the faces and the corners (a minimum over the axes would crease it along
            // the diagonals, where the sums' error then concentrates).
            // A face on or beyond a tank face (a symmetry plane, a wall) has no coarser
            // particles across it to ramp towards: inside along that axis is as deep as it
            // gets, and the walls behind it take the fine h.
            let ramp = RAMP_SPACINGS * self.spacing(b.level);
            let inside: Real = (0..D)
                .map(|k| {
                    let (open_lo, open_hi) = match &self.walls {
                        Some(w) => (b.min[k] <= w.min[k], b.max[k] >= w.max[k]),
                        None => (false, false),
                    };
                    let lo = if open_lo {
                        Real::INFINITY
                    } else {
                        x[k] - b.min[k]
                    };
                    let hi = if open_hi {
                        Real::INFINITY
                    } else {
                        b.max[k] - x[k]
                    };
                    let t = (lo.min(hi) / ramp).clamp(0.0, 1.0);
                    t * t * (3.0 - 2.0 * t)
                })
                .product();
            let fine = self.h0 / (1u32 << b.level) as Real;
            h = h.min(fine * (2.0 - inside));
        }
        let own = self.h0 / (1u32 << level) as Real;
        h.clamp(own, 2.0 * own)
    }

    /// Sets h of every fluid and wall particle from [`Refinement::smoothing_length`]; body
    /// particles keep the h they were seeded with.
    pub fn update_smoothing_lengths(
        &self,
        boxes: &[LevelBox<D>],
        kind: &[Kind],
        level: &[u8],
        pos: &[Vect<D>],
        h: &mut [Real],
    ) {
        use rayon::prelude::*;
        h.par_iter_mut()
            .enumerate()
            .with_min_len(2048)
            .for_each(|(i, h)| {
                if !matches!(kind[i], Kind::Body(_)) {
                    *h = self.smoothing_length(boxes, &pos[i], level[i]);
                }
            });
    }

    /// The level a particle at `x` belongs to: the finest of the boxes that hold it, 0 outside.
    pub fn target_level(boxes: &[LevelBox<D>], x: &Vect<D>) -> u8 {
        boxes
            .iter()
            .filter(|b| b.contains(x))
            .map(|b| b.level)
            .max()
            .unwrap_or(0)
    }

    /// False for a wall particle that no fluid reaches ([`WallDepth`]): one a split left as
    /// the shallowest of daughters none of whom is reached. True for every other particle, and
    /// for all of them without [`Refinement::walls`].
    pub fn wall_reached(&self, p: &Particles<D>, i: usize) -> bool {
        match &self.walls {
            Some(w) if p.kind[i] == Kind::Wall => {
                w.reached(&p.pos[i], p.h[i], self.spacing(p.level[i]))
            }
            _ => true,
        }
    }

    /// Splits every fluid and wall particle that lies in a box finer than its level, until
    /// none does (a particle that enters two levels down is split twice); of a wall particle
    /// only the daughters that fluid reaches ([`WallDepth`]). Body particles are
    /// seeded at their region's level and never split, nor a particle `may_split` refuses (it
    /// waits for a later call). `rho_of(mother, offset)` gives a
    /// daughter's density from its mother's index and its offset from her (m); `born(mother,
    /// daughter)` is called for every new particle so the caller can extend its own
    /// per-particle arrays. The mother becomes the first daughter. Returns the new particles.
    pub fn split(
        &self,
        boxes: &[LevelBox<D>],
        p: &mut Particles<D>,
        may_split: impl Fn(&Particles<D>, usize) -> bool,
        mut rho_of: impl FnMut(&Particles<D>, usize, &Vect<D>) -> Real,
        mut born: impl FnMut(usize, usize),
    ) -> usize {
        if boxes.is_empty() {
            return 0;
        }
        let start = p.len();
        let mut i = 0;
        // The loop also visits the daughters appended on the way.
        while i < p.len() {
            if matches!(p.kind[i], Kind::Body(_)) {
                i += 1;
                continue;
            }
            let target = Self::target_level(boxes, &p.pos[i]);
            if p.level[i] >= target || !may_split(p, i) {
                i += 1;
                continue;
            }
            let dp = self.spacing(p.level[i]);
            let centre = p.pos[i];
            let mass = p.mass[i] / (1u32 << D) as Real;
            let level = p.level[i] + 1;
            let offset_of = |c: usize| {
                Vect::<D>::from_fn(|k, _| {
                    if c >> k & 1 == 0 {
                        -0.25 * dp
                    } else {
                        0.25 * dp
                    }
                })
            };
            // A wall's daughters that no fluid reaches are not made ([`WallDepth`]); the
            // mother becomes the shallowest if none is reached.
            let thin = match (&self.walls, p.kind[i]) {
                (Some(w), Kind::Wall) => Some(w),
                _ => None,
            };
            let reached = |c: usize| {
                thin.is_none_or(|w| {
                    let x = centre + offset_of(c);
                    w.reached(&x, self.smoothing_length(boxes, &x, level), 0.5 * dp)
                })
            };
            let kept: u32 = (0..1usize << D)
                .filter(|&c| reached(c))
                .fold(0, |m, c| m | 1 << c);
            let mother_at = if kept == 0 {
                (0..1usize << D)
                    .min_by(|&a, &b| {
                        let w = thin.expect("only walls are thinned");
                        w.depth(&(centre + offset_of(a)))
                            .total_cmp(&w.depth(&(centre + offset_of(b))))
                    })
                    .expect("2^D > 0")
            } else {
                kept.trailing_zeros() as usize
            };
            let kept = kept | 1 << mother_at;
            let others = (0..1usize << D)
                .rev()
                .filter(|&c| c != mother_at && kept >> c & 1 != 0);
            for c in others.chain(std::iter::once(mother_at)) {
                let offset = offset_of(c);
                let rho = rho_of(p, i, &offset);
                // Daughters are copies of the mother; the mother herself takes the place
                // `mother_at`, changed last so that every copy is made from her unchanged state.
                let d = if c == mother_at { i } else { p.duplicate(i) };
                p.pos[d] = centre + offset;
                p.mass[d] = mass;
                p.h[d] = self.smoothing_length(boxes, &(centre + offset), level);
                p.level[d] = level;
                p.rho[d] = rho;
                if d != i {
                    born(i, d);
                }
            }
            // Visit the mother again: she may belong to a finer level still.
        }
        p.len() - start
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lattice(n: usize, dp: Real) -> Particles<2> {
        let mut p = Particles::<2>::default();
        for j in 0..n {
            for i in 0..n {
                let x = Vect::<2>::new((i as Real + 0.5) * dp, (j as Real + 0.5) * dp);
                p.push(Kind::Fluid, x, 1000.0, 1000.0 * dp * dp, 1.3 * dp, 0);
            }
        }
        p
    }

    /// Issue 33: a refined stretch of wall held 2^ℓ times the layers the fine fluid reaches
    /// (12 layers of 5 mm under a 20 mm tank's 3). Split with the tank known, and the mothers
    /// none of whose daughters is reached dropped as set-up drops them, a wall keeps exactly the
    /// layers within κh + dp of the tank's inner face: here κh = 15 mm at the fine h of
    /// 7.5 mm, plus 5 mm, so the four layers at 2.5 .. 17.5 mm under each of 40 fine columns.
    #[test]
    fn split_walls_keep_only_the_layers_the_fluid_reaches() {
        let dp = 0.02;
        let h0 = 1.5 * dp;
        let mut p = Particles::<2>::default();
        // Three wall layers under a floor at y = 0, 10 columns wide.
        for j in 0..3 {
            for i in 0..10 {
                let x = Vect::<2>::new((i as Real + 0.5) * dp, -(j as Real + 0.5) * dp);
                p.push(Kind::Wall, x, 1000.0, 1000.0 * dp * dp, h0, 0);
            }
        }
        let r = Refinement::<2> {
            regions: vec![Region {
                place: Place::Fixed {
                    min: Vect::<2>::new(-1.0, -1.0),
                    max: Vect::<2>::new(1.0, 1.0),
                },
                levels: 2,
            }],
            dp0: dp,
            h0,
            max_level: 2,
            walls: Some(WallDepth {
                min: Vect::<2>::new(-1.0, 0.0),
                max: Vect::<2>::new(1.0, Real::INFINITY),
                kappa: 2.0,
            }),
        };
        let mut boxes = Vec::new();
        r.boxes_with(|_| unreachable!(), &mut boxes);
        r.split(&boxes, &mut p, |_, _| true, |p, i, _| p.rho[i], |_, _| {});
        assert!((0..p.len()).all(|i| p.level[i] == 2));
        let keep: Vec<bool> = (0..p.len()).map(|i| r.wall_reached(&p, i)).collect();
        p.retain(|i| keep[i]);
        let mut depths: Vec<i64> = (0..p.len())
            .map(|i| (-p.pos[i][1] / 0.0025).round() as i64)
            .collect();
        assert_eq!(p.len(), 40 * 4);
        depths.sort_unstable();
        depths.dedup();
        assert_eq!(depths, vec![1, 3, 5, 7], "layer depths in units of 2.5 mm");
    }

    /// Splitting twice conserves mass to the last bit and puts the daughters on the lattice of
    /// dp/4 (every daughter at a distinct lattice point).
    #[test]
    fn split_conserves_mass_and_lands_on_the_fine_lattice() {
        let dp = 0.01;
        let mut p = lattice(10, dp);
        let before = p.total_mass(true);
        let r = Refinement::<2> {
            regions: vec![Region {
                place: Place::Fixed {
                    min: Vect::<2>::new(0.02, 0.02),
                    max: Vect::<2>::new(0.06, 0.06),
                },
                levels: 2,
            }],
            dp0: dp,
            h0: 1.3 * dp,
            max_level: 2,
            walls: None,
        };
        let mut boxes = Vec::new();
        r.boxes_with(|_| unreachable!(), &mut boxes);
        let mut born = 0;
        let added = r.split(
            &boxes,
            &mut p,
            |_, _| true,
            |p, i, _| p.rho[i],
            |_, _| born += 1,
        );
        assert_eq!(added, born);
        assert!(added > 0);
        // Every particle carries exactly m₀/4^ℓ, and the daughters account for their mothers
        // (n₀ + n₁/4 + n₂/16 = the particles before), so the mass is conserved to the last bit;
        // a float sum over more terms rounds differently, hence the 1e-14 on the total.
        let counts: Vec<usize> = (0..3)
            .map(|l| p.level.iter().filter(|&&x| x == l).count())
            .collect();
        assert_eq!(16 * counts[0] + 4 * counts[1] + counts[2], 16 * 100);
        assert!((p.total_mass(true) - before).abs() < 1e-14 * before);
        let fine = dp / 4.0;
        let mut seen = std::collections::HashSet::new();
        for i in 0..p.len() {
            let level = p.level[i];
            let s = r.spacing(level);
            assert_eq!(p.mass[i], 1000.0 * s * s);
            // h between the particle's own and twice that, its own deep inside the fine box.
            assert!(p.h[i] >= 1.3 * s * (1.0 - 1e-12) && p.h[i] <= 2.6 * s * (1.0 + 1e-12));
            if level == 2 {
                let ij = (p.pos[i] / fine).map(|v| v - 0.5);
                assert!(ij.iter().all(|v| (v - v.round()).abs() < 1e-9), "{ij}");
                assert!(seen.insert((ij[0].round() as i64, ij[1].round() as i64)));
            }
            // At least the level of the boxes (a daughter may sit just outside her mother's box).
            assert!(level >= Refinement::target_level(&boxes, &p.pos[i]));
        }
    }
}
