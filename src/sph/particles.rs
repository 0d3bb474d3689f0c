//! Struct-of-arrays particle storage: fluid and boundary particles in one set, sorted by cell.

use crate::sph::math::{Real, Vect};

/// What a particle is. Boundary particles (walls and bodies) carry the wall model's ρ and P.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Fluid,
    /// Tank wall particle (fixed).
    Wall,
    /// Boundary particle of body `k` (index into the body list).
    Body(u16),
}

impl Kind {
    #[inline(always)]
    pub fn is_fluid(self) -> bool {
        matches!(self, Kind::Fluid)
    }
}

/// Per-particle state. All arrays have the same length and are permuted together when the
/// set is reordered by cell ([`Particles::permute`]).
#[derive(Debug, Clone, Default)]
pub struct Particles<const D: usize> {
    /// Position r (m).
    pub pos: Vec<Vect<D>>,
    /// Velocity v (m/s); for boundary particles the wall's own velocity.
    pub vel: Vec<Vect<D>>,
    /// Density ρ (kg/m³).
    pub rho: Vec<Real>,
    /// Mass m (kg; kg per metre of span in 2D); one value while every particle has it.
    pub mass: Column,
    /// Smoothing length h (m): the case's h at level 0, halved at each refinement level; one
    /// value while every particle has it.
    pub h: Column,
    /// Refinement level: 0 at the case's spacing, ℓ at dp/2^ℓ (see `sph::refinement`).
    pub level: Vec<u8>,
    /// Specific thermal energy u (J/kg); empty unless the case switches thermal energy on.
    pub energy: Vec<Real>,
    pub kind: Vec<Kind>,
    /// Creation index, stable across reorderings.
    pub id: Vec<u32>,
    /// Body-frame coordinates of the body particles, by creation index
    /// ([`Particles::local_of`]); empty in a simulation without body particles.
    pub local: BodyCoords<D>,
}

/// A per-particle float stored once while every particle has the same value (mass and h
/// in a run without refinement: 16 B a particle), as an array once they differ. Reads index
/// it as an array; a write through `IndexMut` or [`Column::as_mut_slice`] makes it one.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Column {
    len: usize,
    /// Every particle's value while `each` is empty.
    value: Real,
    each: Vec<Real>,
}

impl Column {
    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The one value of every particle, if they share one.
    #[inline(always)]
    pub fn uniform(&self) -> Option<Real> {
        (self.each.is_empty() && self.len > 0).then_some(self.value)
    }

    /// The array, unless the particles share one value ([`Column::uniform`]).
    pub fn values(&self) -> Option<&[Real]> {
        (!self.each.is_empty()).then_some(&self.each[..])
    }

    /// Appends a value; one that differs from the shared value makes the column an array.
    pub fn push(&mut self, v: Real) {
        if self.len == 0 {
            self.value = v;
        } else if !self.each.is_empty() || v != self.value {
            self.spread();
            self.each.push(v);
        }
        self.len += 1;
    }

    /// The column as an array (allocates it if the particles shared one value).
    pub fn as_mut_slice(&mut self) -> &mut [Real] {
        self.spread();
        &mut self.each
    }

    /// Makes the array, when the value is shared.
    fn spread(&mut self) {
        if self.each.is_empty() && self.len > 0 {
            self.each = vec![self.value; self.len];
        }
    }

    /// The values in order.
    pub fn iter(&self) -> impl Iterator<Item = Real> + '_ {
        (0..self.len).map(|i| self[i])
    }

    /// Keeps the entries `idx` lists, in its order.
    fn select(&mut self, idx: &[usize]) {
        if !self.each.is_empty() {
            self.each = idx.iter().map(|&i| self.each[i]).collect();
        }
        self.len = idx.len();
    }

    fn permute(&mut self, perm: &[u32], scratch: &mut PermuteScratch) {
        if !self.each.is_empty() {
            gather(&mut self.each, perm, scratch);
        }
    }

    fn shrink_to_fit(&mut self) {
        self.each.shrink_to_fit();
    }

    /// Heap bytes held (capacity).
    pub fn heap_bytes(&self) -> usize {
        capacity_bytes(&self.each)
    }
}

impl From<Vec<Real>> for Column {
    /// The values as an array (or shared, when they are all equal).
    fn from(v: Vec<Real>) -> Self {
        let mut c = Column::default();
        for x in v {
            c.push(x);
        }
        c
    }
}

impl std::ops::Index<usize> for Column {
    type Output = Real;
    #[inline(always)]
    fn index(&self, i: usize) -> &Real {
        if self.each.is_empty() {
            assert!(i < self.len, "index {i} of a column of {}", self.len);
            &self.value
        } else {
            &self.each[i]
        }
    }
}

impl std::ops::IndexMut<usize> for Column {
    fn index_mut(&mut self, i: usize) -> &mut Real {
        &mut self.as_mut_slice()[i]
    }
}

/// Body-frame coordinates by creation index: entry k is particle `base + k`'s. A body's
/// particles are seeded one after another, so the entries span the body particles' ids and
/// little else; kept by id, they need no reordering at a sort, and the fluid and walls hold
/// none (in an array beside every particle they were 24 B a particle in 3D).
#[derive(Debug, Clone, Default)]
pub struct BodyCoords<const D: usize> {
    base: u32,
    coords: Vec<Vect<D>>,
}

impl<const D: usize> BodyCoords<D> {
    /// The coordinates of the particle with creation index `id` (zero for one that has none).
    #[inline]
    pub fn of(&self, id: u32) -> Vect<D> {
        let k = id.wrapping_sub(self.base) as usize;
        self.coords.get(k).copied().unwrap_or_else(Vect::<D>::zeros)
    }

    /// Sets the coordinates of the particle with creation index `id`, widening the span of
    /// ids held to reach it.
    pub fn set(&mut self, id: u32, x: Vect<D>) {
        if self.coords.is_empty() {
            self.base = id;
        } else if id < self.base {
            let shift = (self.base - id) as usize;
            self.coords
                .splice(0..0, std::iter::repeat_n(Vect::<D>::zeros(), shift));
            self.base = id;
        }
        let k = (id - self.base) as usize;
        if k >= self.coords.len() {
            self.coords.resize(k + 1, Vect::<D>::zeros());
        }
        self.coords[k] = x;
    }

    pub fn is_empty(&self) -> bool {
        self.coords.is_empty()
    }

    /// Heap bytes held (capacity).
    pub fn heap_bytes(&self) -> usize {
        capacity_bytes(&self.coords)
    }
}

/// What the neighbour passes read of every particle, in the current (sorted) order.
#[derive(Clone, Copy)]
pub struct View<'a, const D: usize> {
    pub pos: &'a [Vect<D>],
    pub rho: &'a [Real],
    pub mass: &'a Column,
    /// Smoothing lengths (m).
    pub h: &'a Column,
    pub kind: &'a [Kind],
}

impl<const D: usize> Particles<D> {
    /// Positions, densities, masses and kinds, for the neighbour passes.
    pub fn view(&self) -> View<'_, D> {
        View {
            pos: &self.pos,
            rho: &self.rho,
            mass: &self.mass,
            h: &self.h,
            kind: &self.kind,
        }
    }

    pub fn len(&self) -> usize {
        self.pos.len()
    }
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
    /// Appends a particle at rest at refinement `level` with smoothing length `h`.
    #[allow(clippy::too_many_arguments)]
    pub fn push(&mut self, kind: Kind, pos: Vect<D>, rho: Real, mass: Real, h: Real, level: u8) {
        self.id.push(self.pos.len() as u32);
        self.pos.push(pos);
        self.vel.push(Vect::<D>::zeros());
        self.rho.push(rho);
        self.mass.push(mass);
        self.h.push(h);
        self.level.push(level);
        self.kind.push(kind);
    }

    /// Appends a copy of particle `i` with a new id (the next creation index) and returns
    /// its index.
    pub fn duplicate(&mut self, i: usize) -> usize {
        let n = self.len();
        self.id.push(n as u32);
        self.pos.push(self.pos[i]);
        self.vel.push(self.vel[i]);
        self.rho.push(self.rho[i]);
        self.mass.push(self.mass[i]);
        self.h.push(self.h[i]);
        self.level.push(self.level[i]);
        if !self.energy.is_empty() {
            self.energy.push(self.energy[i]);
        }
        self.kind.push(self.kind[i]);
        if matches!(self.kind[i], Kind::Body(_)) {
            let x = self.local.of(self.id[i]);
            self.local.set(n as u32, x);
        }
        n
    }

    /// Total mass Σ m of the particles of one kind (fluid when `fluid`, else boundary).
    pub fn total_mass(&self, fluid: bool) -> Real {
        (0..self.len())
            .filter(|&i| self.kind[i].is_fluid() == fluid)
            .map(|i| self.mass[i])
            .sum()
    }

    /// Removes the particles for which `drop` is true (before the run starts).
    pub fn retain(&mut self, keep: impl Fn(usize) -> bool) {
        let idx: Vec<usize> = (0..self.len()).filter(|&i| keep(i)).collect();
        // The body particles' coordinates under their new ids (the positions kept).
        let bodies: Vec<(u32, Vect<D>)> = idx
            .iter()
            .enumerate()
            .filter(|&(_, &i)| matches!(self.kind[i], Kind::Body(_)))
            .map(|(new, &i)| (new as u32, self.local.of(self.id[i])))
            .collect();
        macro_rules! take {
            ($v:expr) => {
                if !$v.is_empty() {
                    $v = idx.iter().map(|&i| $v[i]).collect();
                }
            };
        }
        take!(self.pos);
        take!(self.vel);
        take!(self.rho);
        self.mass.select(&idx);
        self.h.select(&idx);
        take!(self.level);
        take!(self.energy);
        take!(self.kind);
        self.id = (0..idx.len() as u32).collect();
        self.local = BodyCoords::default();
        for (id, x) in bodies {
            self.local.set(id, x);
        }
    }

    /// Body-frame coordinates of particle `i` (current order); zero unless it is a body
    /// particle.
    #[inline]
    pub fn local_of(&self, i: usize) -> Vect<D> {
        self.local.of(self.id[i])
    }

    pub fn fluid_count(&self) -> usize {
        self.kind.iter().filter(|k| k.is_fluid()).count()
    }

    /// Total thermal energy of the fluid, Σ m u (J; J/m in 2D), when the case integrates it
    /// (seed eq. 6-25); None otherwise. Boundary particles carry no thermal energy.
    pub fn thermal_energy(&self) -> Option<Real> {
        (!self.energy.is_empty()).then(|| {
            (0..self.len())
                .filter(|&i| self.kind[i].is_fluid())
                .map(|i| self.mass[i] * self.energy[i])
                .sum()
        })
    }

    /// Gives back the capacity the arrays hold beyond their length (seeding pushes one
    /// particle at a time, which leaves up to half of each array spare).
    pub fn shrink_to_fit(&mut self) {
        self.pos.shrink_to_fit();
        self.vel.shrink_to_fit();
        self.rho.shrink_to_fit();
        self.mass.shrink_to_fit();
        self.h.shrink_to_fit();
        self.level.shrink_to_fit();
        self.energy.shrink_to_fit();
        self.kind.shrink_to_fit();
        self.id.shrink_to_fit();
        self.local.coords.shrink_to_fit();
    }

    /// Reorders every array so that new slot `k` holds old particle `perm[k]`.
    /// The one scratch buffer is reused so that no allocation happens once warm.
    pub fn permute(&mut self, perm: &[u32], scratch: &mut PermuteScratch) {
        gather_vectors(&mut self.pos, perm, scratch);
        gather_vectors(&mut self.vel, perm, scratch);
        gather(&mut self.rho, perm, scratch);
        self.mass.permute(perm, scratch);
        self.h.permute(perm, scratch);
        gather(&mut self.level, perm, scratch);
        if !self.energy.is_empty() {
            gather(&mut self.energy, perm, scratch);
        }
        gather(&mut self.kind, perm, scratch);
        gather(&mut self.id, perm, scratch);
    }
}

/// The one reusable buffer of [`Particles::permute`], [`gather`] and [`gather_vectors`]: 8 B
/// a particle (a float), shared by every array in turn; vectors go through it a component at
/// a time. (One buffer per element type held 33 B a particle in 2D, 41 B in 3D; one as wide
/// as a vector 16 and 24 B.) The simulation keeps one. (Until the pair data went to f32 it
/// borrowed the pair data's volume array, dead during a sort; an f32 array is half a float a
/// particle.)
#[derive(Debug, Default)]
pub struct PermuteScratch {
    /// 8-byte words, so that any element type aligned to 8 or less fits.
    words: Vec<Real>,
}

/// Heap bytes of a vector's capacity.
pub(crate) fn capacity_bytes<T>(v: &Vec<T>) -> usize {
    v.capacity() * std::mem::size_of::<T>()
}

impl<const D: usize> Particles<D> {
    /// Heap bytes held by the per-particle arrays (capacities).
    pub fn heap_bytes(&self) -> usize {
        use capacity_bytes as b;
        b(&self.pos)
            + b(&self.vel)
            + b(&self.rho)
            + self.mass.heap_bytes()
            + self.h.heap_bytes()
            + b(&self.level)
            + b(&self.energy)
            + b(&self.kind)
            + b(&self.id)
            + self.local.heap_bytes()
    }
}

impl PermuteScratch {
    /// Heap bytes held (capacities).
    pub fn heap_bytes(&self) -> usize {
        capacity_bytes(&self.words)
    }

    /// The buffer as `n` uninitialised slots of `T`, grown (only) when it is too short.
    fn slots<T: Copy>(&mut self, n: usize) -> &mut [std::mem::MaybeUninit<T>] {
        assert!(std::mem::align_of::<T>() <= std::mem::align_of::<Real>());
        let words = (n * std::mem::size_of::<T>()).div_ceil(8);
        if self.words.len() < words {
            self.words.resize(words, 0.0);
        }
        // SAFETY: the buffer holds at least n·size_of::<T>() bytes, aligned to 8 ≥ align_of::<T>(),
        // and the slots are MaybeUninit, so no value of T is claimed to be there.
        unsafe {
            std::slice::from_raw_parts_mut(
                self.words.as_mut_ptr().cast::<std::mem::MaybeUninit<T>>(),
                n,
            )
        }
    }
}

/// Reorders `v` so that new slot k holds old entry perm[k], through `scratch` (gathered into
/// it, then copied back).
pub(crate) fn gather<T: Copy + Send + Sync>(
    v: &mut [T],
    perm: &[u32],
    scratch: &mut PermuteScratch,
) {
    gather_part(v, perm, scratch, |x| *x, |x, s| *x = s);
}

/// [`gather`] for an array of vectors, one component at a time, so that the scratch holds a
/// float a particle rather than a vector (−8 B a particle in 2D, −16 B in 3D, for D − 1 more
/// passes over the array at a sort).
pub(crate) fn gather_vectors<const D: usize>(
    v: &mut [Vect<D>],
    perm: &[u32],
    scratch: &mut PermuteScratch,
) {
    for k in 0..D {
        gather_part(v, perm, scratch, |x| x[k], |x, s| x[k] = s);
    }
}

/// Reorders the part `get` reads of every element of `v` (`set` writes it back): new slot k
/// takes old entry perm[k]'s, through `scratch`.
fn gather_part<T: Send + Sync, P: Copy + Send + Sync>(
    v: &mut [T],
    perm: &[u32],
    scratch: &mut PermuteScratch,
    get: impl Fn(&T) -> P + Sync,
    set: impl Fn(&mut T, P) + Sync,
) {
    use rayon::prelude::*;
    assert_eq!(v.len(), perm.len(), "one permutation entry per element");
    let buf = scratch.slots::<P>(v.len());
    {
        let src = &*v;
        buf.par_iter_mut()
            .zip(perm.par_iter())
            .with_min_len(4096)
            .for_each(|(o, &p)| {
                o.write(get(&src[p as usize]));
            });
    }
    v.par_iter_mut()
        .zip(buf.par_iter())
        .with_min_len(4096)
        // SAFETY: the loop above wrote every one of the v.len() slots.
        .for_each(|(o, s)| set(o, unsafe { s.assume_init() }));
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A column holds one value until a different one arrives, then every value in order;
    /// writes, selection and permutation keep what indexing reads.
    #[test]
    fn column_is_shared_until_values_differ() {
        let mut c = Column::default();
        for _ in 0..5 {
            c.push(2.0);
        }
        assert_eq!((c.len(), c.uniform(), c.heap_bytes()), (5, Some(2.0), 0));
        assert_eq!(c[4], 2.0);
        c.push(3.0);
        assert_eq!(c.uniform(), None);
        assert_eq!(c.iter().collect::<Vec<_>>(), [2.0, 2.0, 2.0, 2.0, 2.0, 3.0]);
        let mut d = Column::from(vec![1.0; 4]);
        assert_eq!(d.uniform(), Some(1.0));
        d[2] = 7.0;
        assert_eq!(d.values(), Some(&[1.0, 1.0, 7.0, 1.0][..]));
        let mut scratch = PermuteScratch::default();
        d.permute(&[2, 0, 3, 1], &mut scratch);
        assert_eq!(d.values(), Some(&[7.0, 1.0, 1.0, 1.0][..]));
        d.select(&[0, 3]);
        assert_eq!((d.len(), d[0], d[1]), (2, 7.0, 1.0));
        let mut u = Column::from(vec![4.0; 3]);
        u.permute(&[1, 2, 0], &mut scratch);
        u.select(&[2]);
        assert_eq!((u.len(), u.uniform()), (1, Some(4.0)));
    }

    #[test]
    #[should_panic(expected = "index 3 of a column of 3")]
    fn a_shared_column_checks_its_bounds() {
        let c = Column::from(vec![1.0; 3]);
        let _ = c[3];
    }

    /// Component by component gives what a whole-vector gather gives, and the scratch it
    /// leaves holds a float a particle, not a vector.
    #[test]
    fn gather_vectors_matches_gather_with_a_float_of_scratch() {
        let n = 10_000;
        let perm: Vec<u32> = (0..n).map(|k| ((k * 7919 + 13) % n) as u32).collect();
        let old: Vec<Vect<3>> = (0..n)
            .map(|k| Vect::<3>::new(k as Real, -(k as Real) * 0.5, (k * k) as Real))
            .collect();
        let (mut whole, mut by_component) = (old.clone(), old.clone());
        gather(&mut whole, &perm, &mut PermuteScratch::default());
        let mut scratch = PermuteScratch::default();
        gather_vectors(&mut by_component, &perm, &mut scratch);
        assert_eq!(by_component, whole);
        assert_eq!(whole[5], old[perm[5] as usize]);
        assert_eq!(scratch.heap_bytes(), n * std::mem::size_of::<Real>());
    }
}
