//! Symmetry planes: a scene symmetric about x = const (and, in 3D, z = const) runs as its half
//! (quarter), and the planes stand for the mirror image.
//!
//! Two things make the cut scene answer for the whole one:
//! - what it records is the whole scene's: body wrenches summed over the part and its images
//!   ([`Mirrors::whole`]), extensive sums scaled by [`Mirrors::copies`];
//! - the tank-wall particles beyond a plane are the mirror images of the particles in front of
//!   it ([`Images`]): each is one particle's image, reflected. Left as ordinary walls
//!   (at rest, extrapolated pressure) they hold the fluid beside the plane still along the
//!   plane, in the continuity and viscous terms, and under a body cut by the plane they stand
//!   where the body's moving image should be, so the body compresses less water: a 3D cone cut
//!   by one plane lost 5.4 % of the whole scene's impact force and by two 11.7 %
//!   (`tests/symmetry_3d.rs`, measured before the images).

use crate::sph::math::{Real, Vect};
use crate::sph::particles::{Column, Kind};
use nalgebra::Vector3;

/// The symmetry planes a scene is cut by: x = `x` and z = `z` (m, world frame), each through
/// every body's origin (bodies sit on them unrotated and move along them). The simulated part
/// is the one at x ≥ `x` (z ≥ `z`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Mirrors {
    /// The plane x = const, if the scene is cut by one.
    pub x: Option<Real>,
    /// The plane z = const (3D), if the scene is cut by one.
    pub z: Option<Real>,
    /// Whether the walls beyond the planes are the image of the water ([`Images`]; the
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

    /// Whether `p` lies in the simulated part and on none of its planes (a particle on a
    /// plane would coincide with its image).
    #[inline]
    pub fn strictly_inside<const D: usize>(&self, p: &Vect<D>) -> bool {
        self.x.is_none_or(|x| p[0] > x) && (D < 3 || self.z.is_none_or(|z| p[D - 1] > z))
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

/// The images of the particles in front of the symmetry planes: Libersky ghosts. Every fluid
/// and tank-wall particle j strictly inside the simulated part and within reach of a plane has
/// an image, a tank-wall particle at R r_j (R the reflection in that plane, or in both at a
/// corner) with velocity R v_j and j's density, pressure, mass and smoothing length, refreshed
/// from j before every evaluation ([`Images::refresh`]): across the planes the fluid meets
/// the whole scene's field, a free-slip, no-flux plane whose fluid sees its own image
/// [Libersky et al. 1993, J. Comput. Phys. 109:67]. The bodies are seeded whole as far beyond
/// the planes as the fluid reaches (their own particles there are their image), so a body
/// particle has none.
///
/// The images are the tank-wall particles beyond the planes: the layers seeded there, and
/// more when those are too few. At every sort ([`Images::plan`], [`Images::assign`],
/// [`Images::remap`]) each becomes the image of one particle in reach, and the rest take no
/// part (mass 0, so every pair term with them vanishes). A particle is in reach while its
/// distance from the plane is within the search of its own cells (its widest pair and the
/// cells' skin): between sorts no particle moves farther than the skin allows, and an image
/// moves with its particle.
///
/// They replaced walls on a fixed lattice that took the field at their mirror point by a
/// kernel interpolation (as Adami, Hu & Adams (2012) interpolate wall states), their mass
/// scaled by the image's fill there: that interpolation was the largest stage of a 3D quarter
/// scene (48 % of the 3D rig's step, 46-77 % of the cone drop's), and the fill only
/// approximated what the ghosts are.
#[derive(Debug, Clone, Default)]
pub struct Images {
    /// (image, particle, reflection mask) in the current order; valid until the next sort.
    links: Vec<(u32, u32, u8)>,
    /// The tank-wall particles beyond the planes (scratch of a sort).
    slots: Vec<u32>,
    /// The inverse of a sort's permutation (scratch).
    inverse: Vec<u32>,
}

impl Images {
    /// Heap bytes held (capacities).
    pub fn heap_bytes(&self) -> usize {
        self.links.capacity() * std::mem::size_of::<(u32, u32, u8)>()
            + 4 * (self.slots.capacity() + self.inverse.capacity())
    }

    /// The particle that the k-th image planned stands for.
    pub fn source(&self, k: usize) -> usize {
        self.links[k].1 as usize
    }

    /// Slots found by the last [`Images::plan`] (and [`Images::assign`]).
    pub fn slots(&self) -> usize {
        self.slots.len()
    }

    /// First stage of a sort: finds the slots (tank-wall particles beyond the planes) and the
    /// images needed: each fluid or tank-wall particle j strictly inside the part whose
    /// distance from the part's image across a plane ([`Mirrors::reflected_distance`]) is
    /// below `reach(j)`, and whose image lies `inside` the domain. Returns how many slots are
    /// missing; the caller appends that many tank-wall particles before [`Images::assign`].
    pub fn plan<const D: usize>(
        &mut self,
        mirrors: &Mirrors,
        kind: &[Kind],
        pos: &[Vect<D>],
        reach: impl Fn(usize) -> Real,
        inside: impl Fn(&Vect<D>) -> bool,
    ) -> usize {
        self.slots.clear();
        self.slots
            .extend((0..kind.len() as u32).filter(|&i| {
                kind[i as usize] == Kind::Wall && mirrors.is_beyond(&pos[i as usize])
            }));
        self.links.clear();
        let masks = &mirrors.reflections()[1..];
        for (j, (k, p)) in kind.iter().zip(pos).enumerate() {
            if matches!(k, Kind::Body(_)) || !mirrors.strictly_inside(p) {
                continue;
            }
            let r = reach(j);
            for &m in masks {
                if mirrors.reflected_distance(p, m) < r && inside(&mirrors.reflect(p, m)) {
                    self.links.push((u32::MAX, j as u32, m));
                }
            }
        }
        self.links.len().saturating_sub(self.slots.len())
    }

    /// Second stage of a sort: the particles of `added` (tank-wall particles appended since
    /// [`Images::plan`]) join the slots; each image needed takes a slot and its particle's
    /// state ([`Images::refresh`]) with its mass, h and level, and the slots left over take no
    /// part: mass 0, at rest, at level `idle.0` and smoothing length `idle.1` (where h is per
    /// particle), where they are. Writes the slots' `pos`, `vel`, `rho`, `press` (if not
    /// empty), `mass`, `h` and `level`.
    #[allow(clippy::too_many_arguments)]
    pub fn assign<const D: usize>(
        &mut self,
        mirrors: &Mirrors,
        added: std::ops::Range<usize>,
        rho0: Real,
        idle: (u8, Real),
        pos: &mut [Vect<D>],
        vel: &mut [Vect<D>],
        rho: &mut [Real],
        press: &mut [Real],
        mass: &mut Column,
        h: &mut Column,
        level: &mut [u8],
    ) {
        self.slots.extend(added.map(|i| i as u32));
        debug_assert!(self.slots.len() >= self.links.len());
        for (link, &s) in self.links.iter_mut().zip(&self.slots) {
            link.0 = s;
        }
        let used = self.links.len();
        // A uniform mass column stays shared unless a slot is left over (mass 0).
        let mut masses =
            (mass.uniform().is_none() || self.slots.len() > used).then(|| mass.as_mut_slice());
        let mut hs = h.values().is_some().then(|| h.as_mut_slice());
        for &(s, j, _) in &self.links {
            let (s, j) = (s as usize, j as usize);
            if let Some(ms) = masses.as_deref_mut() {
                ms[s] = ms[j];
            }
            if let Some(hs) = hs.as_deref_mut() {
                hs[s] = hs[j];
            }
            level[s] = level[j];
        }
        for &s in &self.slots[used..] {
            let s = s as usize;
            if let Some(ms) = masses.as_deref_mut() {
                ms[s] = 0.0;
            }
            if let Some(hs) = hs.as_deref_mut() {
                hs[s] = idle.1;
            }
            level[s] = idle.0;
            vel[s] = Vect::<D>::zeros();
            rho[s] = rho0;
            if !press.is_empty() {
                press[s] = 0.0;
            }
        }
        self.refresh(mirrors, true, pos, vel, rho, press);
    }

    /// Last stage of a sort: the links follow the permutation (new slot k holds old particle
    /// `perm[k]`).
    pub fn remap(&mut self, perm: &[u32]) {
        if self.links.is_empty() {
            return;
        }
        self.inverse.resize(perm.len(), 0);
        for (k, &old) in perm.iter().enumerate() {
            self.inverse[old as usize] = k as u32;
        }
        for link in &mut self.links {
            link.0 = self.inverse[link.0 as usize];
            link.1 = self.inverse[link.1 as usize];
        }
    }

    /// Every image takes its particle's state: r = R r_j, v = R v_j, ρ_j and (`set_pressure`,
    /// `press` not empty) P_j. Writes the images' `pos`, `vel`, `rho` and `press`.
    pub fn refresh<const D: usize>(
        &self,
        mirrors: &Mirrors,
        set_pressure: bool,
        pos: &mut [Vect<D>],
        vel: &mut [Vect<D>],
        rho: &mut [Real],
        press: &mut [Real],
    ) {
        let set_pressure = set_pressure && !press.is_empty();
        for &(s, j, m) in &self.links {
            let (s, j) = (s as usize, j as usize);
            pos[s] = mirrors.reflect(&pos[j], m);
            vel[s] = Mirrors::reflect_vector(&vel[j], m);
            rho[s] = rho[j];
            if set_pressure {
                press[s] = press[j];
            }
        }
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
