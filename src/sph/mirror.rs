//! Symmetry planes: a scene symmetric about x = const (and, in 3D, z = const) runs as its half
//! (quarter), and the planes stand for the mirror image.
//!
//! Two things make the cut scene answer for the whole one:
//! - what it records is the whole scene's: body wrenches summed over the part and its images
//!   ([`Mirrors::whole`]), extensive sums scaled by [`Mirrors::copies`];
//! - the tank-wall particles beyond a plane are the mirror image of the particles in front of
//!   it ([`mirror_walls`]): each takes the state at its mirror point. Left as ordinary walls
//!   (at rest, extrapolated pressure) they hold the fluid beside the plane still along the
//!   plane, in the continuity and viscous terms, and under a body cut by the plane they stand
//!   where the body's moving image should be, so the body compresses less water: a 3D cone cut
//!   by one plane lost 5.4 % of the whole scene's impact force and by two 11.7 %
//!   (`tests/symmetry_3d.rs`, measured before the images).

use crate::sph::eos::Tait;
use crate::sph::kernel::{KernelFn, KernelShape};
use crate::sph::math::{Real, Vect};
use crate::sph::neighbours::CellList;
use crate::sph::particles::{Column, Kind};
use nalgebra::Vector3;
use rayon::prelude::*;

/// The symmetry planes a scene is cut by: x = `x` and z = `z` (m, world frame), each through
/// every body's origin (bodies sit on them unrotated and move along them). The simulated part
/// is the one at x ≥ `x` (z ≥ `z`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Mirrors {
    /// The plane x = const, if the scene is cut by one.
    pub x: Option<Real>,
    /// The plane z = const (3D), if the scene is cut by one.
    pub z: Option<Real>,
    /// Whether the walls beyond the planes are the image of the water ([`mirror_walls`]; the
    /// bodies are then seeded as far beyond the planes as the fluid reaches), or walls at
    /// rest with the wall model's pressure (the bodies seeded in the part only).
    pub images: bool,
}

impl Mirrors {
    /// No plane: the whole scene.
    pub const NONE: Mirrors = Mirrors {
        x: None,
        z: None,
        images: false,
    };

    /// Whether any plane cuts the scene.
    pub fn any(&self) -> bool {
        self.x.is_some() || self.z.is_some()
    }

    /// How many copies of the simulated part make the whole scene (1, 2 or 4): the factor on
    /// extensive sums such as mass and energy.
    pub fn copies(&self) -> Real {
        (if self.x.is_some() { 2.0 } else { 1.0 }) * (if self.z.is_some() { 2.0 } else { 1.0 })
    }

    /// Whether a point in a body's own frame (origin on the planes) lies in the simulated part.
    /// `slack` admits points on a plane that rounding put just behind it.
    pub fn keeps(&self, local: &Vector3<Real>, slack: Real) -> bool {
        (self.x.is_none() || local.x >= -slack) && (self.z.is_none() || local.z >= -slack)
    }

    /// A point in a body's own frame (origin on the planes) folded into the simulated part,
    /// and the mask of the planes it was reflected in (0: it lies in the part).
    pub fn fold<const D: usize>(&self, local: &Vect<D>) -> (Vect<D>, u8) {
        let mut m = 0;
        if self.x.is_some() && local[0] < 0.0 {
            m |= 1;
        }
        if self.z.is_some() && D == 3 && local[D - 1] < 0.0 {
            m |= 4;
        }
        (Self::reflect_vector(local, m), m)
    }

    /// The reflections the planes make, as masks of [`Mirrors::reflect_vector`] (the identity, 0,
    /// first): 1, 2 or 4 of them.
    pub fn reflections(&self) -> &'static [u8] {
        match (self.x.is_some(), self.z.is_some()) {
            (false, false) => &[0],
            (true, false) => &[0, 1],
            (false, true) => &[0, 4],
            (true, true) => &[0, 1, 4, 5],
        }
    }

    /// A torque (a pseudo-vector) under the reflections of `mask`: about x = const,
    /// (τx, −τy, −τz); about z = const, (−τx, −τy, τz).
    pub fn reflect_torque(t: &Vector3<Real>, mask: u8) -> Vector3<Real> {
        let mut w = *t;
        if mask & 1 != 0 {
            w = Vector3::new(w.x, -w.y, -w.z);
        }
        if mask & 4 != 0 {
            w = Vector3::new(-w.x, -w.y, w.z);
        }
        w
    }

    /// The whole body's force and torque from its simulated part's (torque about a point on the
    /// planes): the sum over the part and its mirror images. A reflection about x = const maps
    /// a force (Fx, Fy, Fz) to (−Fx, Fy, Fz) and a torque, a pseudo-vector, (τx, τy, τz) to
    /// (τx, −τy, −τz); about z = const, (Fx, Fy, −Fz) and (−τx, −τy, τz).
    pub fn whole(
        &self,
        force: Vector3<Real>,
        torque: Vector3<Real>,
    ) -> (Vector3<Real>, Vector3<Real>) {
        let (mut f, mut t) = (force, torque);
        if self.x.is_some() {
            f = Vector3::new(0.0, 2.0 * f.y, 2.0 * f.z);
            t = Vector3::new(2.0 * t.x, 0.0, 0.0);
        }
        if self.z.is_some() {
            f = Vector3::new(2.0 * f.x, 2.0 * f.y, 0.0);
            t = Vector3::new(0.0, 0.0, 2.0 * t.z);
        }
        (f, t)
    }

    /// The axes (0 for x, 2 for z) across whose plane a point lies beyond the simulated part,
    /// as a mask: bit k set for axis k. Zero for a point in the part.
    #[inline]
    fn beyond<const D: usize>(&self, p: &Vect<D>) -> u8 {
        let mut m = 0;
        if let Some(x) = self.x {
            if p[0] < x {
                m |= 1;
            }
        }
        if let (Some(z), true) = (self.z, D == 3) {
            if p[D - 1] < z {
                m |= 4;
            }
        }
        m
    }

    /// Distance (m) from the simulated part of `p` (a point in the part) reflected in the
    /// planes of `mask`: its distances from those planes, added in quadrature.
    #[inline]
    fn reflected_distance<const D: usize>(&self, p: &Vect<D>, mask: u8) -> Real {
        let mut d2 = 0.0;
        if mask & 1 != 0 {
            d2 += (p[0] - self.x.unwrap_or(0.0)).powi(2);
        }
        if mask & 4 != 0 {
            d2 += (p[D - 1] - self.z.unwrap_or(0.0)).powi(2);
        }
        d2.sqrt()
    }

    /// True when `p` lies beyond a plane whose walls are images ([`Mirrors::images`]).
    #[inline]
    pub fn is_beyond<const D: usize>(&self, p: &Vect<D>) -> bool {
        self.images && self.beyond(p) != 0
    }

    /// `p` reflected in the planes of `mask` ([`Mirrors::beyond`]).
    #[inline]
    fn reflect<const D: usize>(&self, p: &Vect<D>, mask: u8) -> Vect<D> {
        let mut q = *p;
        if mask & 1 != 0 {
            q[0] = 2.0 * self.x.unwrap_or(0.0) - q[0];
        }
        if mask & 4 != 0 {
            q[D - 1] = 2.0 * self.z.unwrap_or(0.0) - q[D - 1];
        }
        q
    }

    /// `v` with its components across the planes of `mask` negated (bit 1: x; bit 4: z, which
    /// only a 3D mask holds).
    #[inline]
    pub fn reflect_vector<const D: usize>(v: &Vect<D>, mask: u8) -> Vect<D> {
        let mut w = *v;
        if mask & 1 != 0 {
            w[0] = -w[0];
        }
        if mask & 4 != 0 {
            w[D - 1] = -w[D - 1];
        }
        w
    }
}

/// One mirror wall's state for an evaluation: ρ, P, v and mass.
type ImageState<const D: usize> = (Real, Real, Vect<D>, Real);

/// The mirror walls of an evaluation: their indices and states, kept between evaluations so
/// that the step allocates nothing once warm.
#[derive(Debug, Clone, Default)]
pub struct MirrorScratch<const D: usize> {
    index: Vec<u32>,
    state: Vec<ImageState<D>>,
}

impl<const D: usize> MirrorScratch<D> {
    /// Heap bytes held (capacities).
    pub fn heap_bytes(&self) -> usize {
        self.index.capacity() * std::mem::size_of::<u32>()
            + self.state.capacity() * std::mem::size_of::<ImageState<D>>()
    }
}

/// Symmetry-plane walls as the mirror image of the fluid: every tank-wall particle w beyond a
/// plane takes the state of the whole scene's field at its mirror point p_m (r_w reflected in
/// each plane it lies beyond). That field is the fluid and tank walls of the simulated part,
/// particles j, and their images R r_j (R each reflection the planes make, with velocity
/// R v_j), interpolated as Adami, Hu & Adams (2012) interpolate wall states:
/// φ_w = Σ_{R,j} φ_j W(R p_m − r_j, h_w) / Σ_{R,j} W(R p_m − r_j, h_w), for φ = P and v, and v_w
/// then reflected back: a free-slip, no-flux plane whose fluid sees its own image, as with the
/// ghost particles of a symmetry plane [Libersky et al. 1993, J. Comput. Phys. 109:67]. ρ_w is
/// the inverse Tait EOS of P_w, as for the other walls. `set_pressure` false leaves ρ and P to
/// the wall model (dynamic boundary particles evolve theirs) and mirrors v only.
///
/// The lattice of mirror walls is fixed while the image it stands for is not everywhere
/// water: above the free surface it is air, and inside a body it is the body, which is seeded
/// whole (its own particles beyond the plane are its image). So each mirror wall's mass is its
/// lattice mass ρ₀ (dp/2^ℓ)^D times the fill of the image at p_m,
/// φ = min(1, Σ_{R,j} (m_j/ρ_j) W(R p_m − r_j, h_w) / Σ_L) over the same particles (Σ_L: that
/// sum inside a fluid at rest on its lattice, [`crate::sph::kernel::lattice_sum`]): 1 inside
/// the water, about ½ at its surface and along a body, 0 in air and inside a body. Every pair
/// term is proportional to the partner's mass, so a mirror wall in air takes no part, as no
/// particle would there in the whole scene.
///
/// The kernel is the wall's own, at h_w, in a refined scene too: the field at p_m is sampled
/// as finely as the wall's level stands for, and the search is the wall's support. With the
/// pair's h_wj = (h_w + h_j)/2 a wall near a level interface searched as far as its widest
/// pair, and on the cone drop of `cases/boom2024_cone60_drop_3d.json` (two levels) the mirror
/// walls tested 116 M candidates an evaluation, 5,300 for each wall in reach of water: the
/// pass was 77 % of the step.
///
/// Measured on `tests/symmetry_3d.rs` (cone, dp = R/10; impact force of the half and quarter
/// scene against the whole): plain walls at rest −5.4 % and −11.7 %; the velocity mirrored,
/// −7.4 % and −15.4 %; with the body's image standing on the wall lattice instead of being
/// seeded, −2.1 % and −4.6 % at full masses, −1.0 % and −1.3 % with the fill.
///
/// Reads the other particles' `pos`, `h`, `mass`, `rho`, `press` and `vel`; writes `mass`,
/// `rho`, `press` and `vel` of the mirror walls.
#[allow(clippy::too_many_arguments)]
pub fn mirror_walls<const D: usize, K: KernelShape>(
    mirrors: &Mirrors,
    kernel: &KernelFn<K>,
    cells: &CellList<D>,
    eos: &Tait,
    dp: Real,
    set_pressure: bool,
    kind: &[Kind],
    pos: &[Vect<D>],
    h: &Column,
    level: &[u8],
    mass: &mut Column,
    rho: &mut [Real],
    press: &mut [Real],
    vel: &mut [Vect<D>],
    scratch: &mut MirrorScratch<D>,
) {
    let is_image = |i: usize| kind[i] == Kind::Wall && mirrors.beyond(&pos[i]) != 0;
    let is_source = |j: usize| !matches!(kind[j], Kind::Body(_)) && !is_image(j);
    // The fill of a full image: the kernel sum inside a fluid at rest on its lattice.
    let full = crate::sph::kernel::lattice_sum::<K>(D, kernel.h / dp);
    scratch.index.clear();
    scratch
        .index
        .extend((0..kind.len() as u32).filter(|&i| is_image(i as usize)));
    {
        let (press, vel, rho, mass) = (&*press, &*vel, &*rho, &*mass);
        scratch
            .index
            .par_iter()
            .with_min_len(256)
            .map(|&w| {
                let w = w as usize;
                let mask = mirrors.beyond(&pos[w]);
                let pm = mirrors.reflect(&pos[w], mask);
                let hw = h[w];
                let lattice_mass = eos.rho0 * (dp / (1u32 << level[w]) as Real).powi(D as i32);
                // The interpolation's kernel is the wall's own, W(·, h_w): its search is the
                // wall's own support, not the widest pair it could be in (a fine wall near
                // coarser water searched about six times the volume for the mean h_wj).
                let cells_out = cells.reach_for_h(hw);
                let search = cells.reach_length(cells_out);
                let search2 = search * search;
                // The reflections of p_m that lie within reach of the part: a source lies in
                // the part (give or take a fluid particle a little across a plane, hence a
                // spacing of slack), so a reflection farther than the search reaches meets
                // none, and its cells hold only mirror walls.
                let reach = search + dp;
                let mut reflections = [0u8; 4];
                let mut n = 0;
                for &r in mirrors.reflections() {
                    if mirrors.reflected_distance(&pm, r) <= reach {
                        reflections[n] = r;
                        n += 1;
                    }
                }
                let reflections = &reflections[..n];
                // No fluid within reach of the image or of the field it stands for (above the
                // water, deep in a corner): it takes no part, and costs no interpolation.
                if reflections.iter().all(|&r| {
                    let q = mirrors.reflect(&pm, r);
                    cells.ranges_at_reach(&q, cells_out, true).next().is_none()
                }) {
                    return (eos.rho0, 0.0, Vect::<D>::zeros(), 0.0);
                }
                let (mut sw, mut sp, mut fill) = (0.0, 0.0, 0.0);
                let mut sv = Vect::<D>::zeros();
                for &r in reflections {
                    // The image R r_j is as far from p_m as r_j from R p_m.
                    let q = mirrors.reflect(&pm, r);
                    let mut sv_r = Vect::<D>::zeros();
                    for (a, b) in cells.ranges_at_reach(&q, cells_out, false) {
                        for j in a..b {
                            // Beyond the search radius the kernel is zero: skip the candidate
                            // before looking at its kind (about half the cells' contents).
                            let r2 = (q - pos[j]).norm_squared();
                            if r2 >= search2 || !is_source(j) {
                                continue;
                            }
                            let wgt = kernel.w_pair(r2, hw, hw);
                            if wgt != 0.0 {
                                sw += wgt;
                                sp += press[j] * wgt;
                                sv_r += vel[j] * wgt;
                                fill += mass[j] / rho[j] * wgt;
                            }
                        }
                    }
                    sv += Mirrors::reflect_vector(&sv_r, r);
                }
                if sw > 0.0 {
                    let p = (sp / sw).max(0.0);
                    (
                        eos.density(p),
                        p,
                        Mirrors::reflect_vector(&(sv / sw), mask),
                        lattice_mass * (fill / full).min(1.0),
                    )
                } else {
                    (eos.rho0, 0.0, Vect::<D>::zeros(), 0.0)
                }
            })
            .collect_into_vec(&mut scratch.state);
    }
    for (&w, &(rw, pw, vw, mw)) in scratch.index.iter().zip(&scratch.state) {
        let w = w as usize;
        if set_pressure {
            rho[w] = rw;
            press[w] = pw;
        }
        vel[w] = vw;
        mass[w] = mw;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The images' sums: a heaving half body (force (0, Fy, Fz) doubled, torque τx doubled) and a
    /// quarter one (only Fy survives, four times).
    #[test]
    fn whole_wrench_sums_the_images() {
        let (f, t) = (Vector3::new(1.0, 2.0, 3.0), Vector3::new(4.0, 5.0, 6.0));
        let half = Mirrors {
            x: Some(0.0),
            z: None,
            images: true,
        };
        let quarter = Mirrors {
            x: Some(0.0),
            z: Some(0.0),
            images: true,
        };
        assert_eq!(
            half.whole(f, t),
            (Vector3::new(0.0, 4.0, 6.0), Vector3::new(8.0, 0.0, 0.0))
        );
        assert_eq!(
            quarter.whole(f, t),
            (Vector3::new(0.0, 8.0, 0.0), Vector3::zeros())
        );
        assert_eq!(Mirrors::NONE.whole(f, t), (f, t));
        assert_eq!(quarter.copies(), 4.0);
        assert_eq!(half.copies(), 2.0);
    }

    /// A point beyond both planes of a quarter scene reflects in both, and a velocity loses its
    /// components across them.
    #[test]
    fn reflection_in_each_plane_a_point_lies_beyond() {
        let m = Mirrors {
            x: Some(0.5),
            z: Some(-1.0),
            images: true,
        };
        let p = Vect::<3>::new(0.4, 7.0, -1.2);
        let mask = m.beyond(&p);
        assert_eq!(mask, 5);
        let q = m.reflect(&p, mask);
        assert!((q - Vect::<3>::new(0.6, 7.0, -0.8)).norm() < 1e-12, "{q}");
        assert_eq!(m.beyond(&q), 0);
        let v = Mirrors::reflect_vector(&Vect::<3>::new(1.0, 2.0, 3.0), mask);
        assert_eq!(v, Vect::<3>::new(-1.0, 2.0, -3.0));
        assert_eq!(m.beyond(&Vect::<3>::new(0.4, 0.0, 0.0)), 1);
        // In 2D only the x plane exists.
        assert_eq!(m.beyond(&Vect::<2>::new(0.6, -5.0)), 0);
    }
}
