//! A simulation's share of a decomposed scene (`sph::domain`): which of its particles are
//! ghosts, the records it sends its neighbours after a step and rebuilds its particles from,
//! and the per-rank sums the run reduces. The communication itself is the run's
//! (`crate::parallel`, which `sph` does not know).

use super::Simulation;
use crate::error::Error;
use crate::sph::domain::Slabs;
use crate::sph::math::{Real, Vect};
use crate::sph::pairs::ExtraRates;
use crate::sph::particles::{Kind, Particles};
use nalgebra::Vector3;

/// One particle's record: everything a step reads of it between steps.
struct Record<const D: usize> {
    id: u32,
    kind: Kind,
    level: u8,
    /// Whether the receiver owns it.
    owned: bool,
    pos: Vect<D>,
    vel: Vect<D>,
    rho: Real,
    mass: Real,
    h: Real,
    energy: Option<Real>,
    /// The last rates (the leapfrog's next kick reads them), as the pair loop's f32 sums.
    rates: Option<([f32; D], f32)>,
    extra: Option<ExtraRates<D>>,
}

fn kind_code(k: Kind) -> u32 {
    match k {
        Kind::Fluid => 0,
        Kind::Wall => 1,
        Kind::Body(b) => 2 + u32::from(b),
    }
}

fn kind_of(c: u32) -> Kind {
    match c {
        0 => Kind::Fluid,
        1 => Kind::Wall,
        b => Kind::Body((b - 2) as u16),
    }
}

/// A force and a torque as six floats (the run's sums over the ranks).
pub fn six(f: &Vector3<Real>, t: &Vector3<Real>) -> [Real; 6] {
    [f.x, f.y, f.z, t.x, t.y, t.z]
}

/// The force and torque of [`six`]'s floats.
pub fn pair_of(w: &[Real]) -> (Vector3<Real>, Vector3<Real>) {
    (
        Vector3::new(w[0], w[1], w[2]),
        Vector3::new(w[3], w[4], w[5]),
    )
}

/// Appends and reads records in one fixed layout (little endian).
struct Writer<'a>(&'a mut Vec<u8>);

impl Writer<'_> {
    fn f(&mut self, x: Real) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn f32(&mut self, x: f32) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
    fn u32(&mut self, x: u32) {
        self.0.extend_from_slice(&x.to_le_bytes());
    }
}

struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let out = self.b[self.at..self.at + N]
            .try_into()
            .expect("record length");
        self.at += N;
        out
    }
    fn f(&mut self) -> Real {
        Real::from_le_bytes(self.take())
    }
    fn f32(&mut self) -> f32 {
        f32::from_le_bytes(self.take())
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.take())
    }
    fn done(&self) -> bool {
        self.at >= self.b.len()
    }
}

/// Which optional parts every record of a run carries (the same on every rank).
#[derive(Clone, Copy)]
struct Layout {
    energy: bool,
    rates: bool,
    extra: bool,
}

impl Layout {
    /// Bytes of one record ([`Record::write`]).
    fn record_bytes<const D: usize>(self) -> usize {
        8 + 8 * (2 * D + 3)
            + 8 * usize::from(self.energy)
            + 4 * (D + 1) * usize::from(self.rates)
            + 8 * (D + 1) * usize::from(self.extra)
    }
}

impl<const D: usize> Record<D> {
    fn write(&self, layout: Layout, out: &mut Vec<u8>) {
        let mut w = Writer(out);
        w.u32(self.id);
        w.u32(kind_code(self.kind) | (u32::from(self.level) << 24) | (u32::from(self.owned) << 23));
        for k in 0..D {
            w.f(self.pos[k]);
        }
        for k in 0..D {
            w.f(self.vel[k]);
        }
        w.f(self.rho);
        w.f(self.mass);
        w.f(self.h);
        if layout.energy {
            w.f(self.energy.unwrap_or(0.0));
        }
        if layout.rates {
            let (a, d) = self.rates.unwrap_or(([0.0; D], 0.0));
            for x in a {
                w.f32(x);
            }
            w.f32(d);
        }
        if layout.extra {
            let e = self.extra.unwrap_or_default();
            w.f(e.du);
            for k in 0..D {
                w.f(e.xsph[k]);
            }
        }
    }

    fn read(layout: Layout, r: &mut Reader) -> Self {
        let id = r.u32();
        let code = r.u32();
        let pos = Vect::<D>::from_fn(|_, _| r.f());
        let vel = Vect::<D>::from_fn(|_, _| r.f());
        let (rho, mass, h) = (r.f(), r.f(), r.f());
        let energy = layout.energy.then(|| r.f());
        let rates = layout.rates.then(|| {
            let a = std::array::from_fn(|_| r.f32());
            (a, r.f32())
        });
        let extra = layout.extra.then(|| {
            let du = r.f();
            ExtraRates {
                du,
                xsph: Vect::<D>::from_fn(|_, _| r.f()),
            }
        });
        Self {
            id,
            kind: kind_of(code & 0x7f_ffff),
            level: (code >> 24) as u8,
            owned: code & (1 << 23) != 0,
            pos,
            vel,
            rho,
            mass,
            h,
            energy,
            rates,
            extra,
        }
    }
}

/// One rank's part of a decomposed scene ([`Simulation::rank_shares`]).
#[derive(Debug, Clone, Copy, Default)]
pub struct RankShare {
    /// Particles whose slab is this rank's.
    pub owned: usize,
    /// Particles it holds: its own and the ghosts of its halo.
    pub held: usize,
    /// Bytes of records it sends the other ranks at each halo refresh.
    pub sent_bytes: usize,
}

/// What [`Simulation::census`] counts.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Census {
    pub count: u64,
    pub ids: u64,
    pub ids2: u64,
    pub fluid_mass: Real,
}

impl Census {
    /// Little-endian bytes (for the ranks' gather).
    pub fn to_bytes(self) -> Vec<u8> {
        [self.count, self.ids, self.ids2, self.fluid_mass.to_bits()]
            .iter()
            .flat_map(|x| x.to_le_bytes())
            .collect()
    }

    /// The sum of the censuses in `parts` ([`Census::to_bytes`]), in rank order.
    pub fn total(parts: &[Vec<u8>]) -> Self {
        let mut t = Census::default();
        for b in parts {
            let w: Vec<u64> = b
                .chunks_exact(8)
                .map(|c| u64::from_le_bytes(c.try_into().expect("8 bytes")))
                .collect();
            t.count += w[0];
            t.ids = t.ids.wrapping_add(w[1]);
            t.ids2 = t.ids2.wrapping_add(w[2]);
            t.fluid_mass += Real::from_bits(w[3]);
        }
        t
    }

    /// Whether `self` counts the same particles as `whole`: the integers exactly, the
    /// fluid's mass within the round-off of a sum of `count` terms in another order (n ε).
    pub fn matches(&self, whole: &Census) -> bool {
        let bound = whole.count as Real * Real::EPSILON * whole.fluid_mass.abs();
        self.count == whole.count
            && self.ids == whole.ids
            && self.ids2 == whole.ids2
            && (self.fluid_mass - whole.fluid_mass).abs() <= bound
    }
}

/// Which local particles go to which rank between rebuilds: the halo refreshed in place
/// ([`Simulation::halo_records`], [`Simulation::refresh_halo`]).
#[derive(Debug, Default)]
pub(super) struct Halo {
    /// Per rank, the own particles (local indices) whose state it holds as ghosts.
    send: Vec<Vec<u32>>,
    /// Per rank, the local slots of its particles, in the order it sends them.
    recv: Vec<Vec<u32>>,
    /// How far any particle can have moved since the lists were made (m): Σ dt·max|v|.
    travelled: Real,
    bound: bool,
    /// Scratch of [`Simulation::remap_halo`]: each old slot's new one.
    new_of: Vec<u32>,
}

/// The halo's slack for motion between redistributions, in support radii κh: the halo is
/// this much deeper than its chained passes need, and the ghosts stay in place until a
/// particle may have moved half of it (a rank's own particle outwards, another's inwards).
/// A quarter measured 4 redistributions in 300 steps of the 3D obstacle case on 2 ranks,
/// against 161 in 595 when every sort by cell redistributed (each one packs, sends and sorts
/// every particle).
const HALO_SLACK: Real = 0.25;

impl<const D: usize> Simulation<D> {
    /// Takes this rank's share of a scene every rank has built whole: keeps the particles
    /// rank `slabs.rank` holds (its own and its ghosts), in their order. Refuses what a
    /// decomposed run does not do yet, naming the case field.
    pub fn decompose(&mut self, slabs: Slabs) -> Result<(), Error> {
        self.check_decomposable()?;
        let axis = slabs.axis;
        let mut records = Vec::new();
        let layout = self.layout();
        for i in 0..self.particles.len() {
            let x = self.particles.pos[i][axis];
            if slabs.holds(slabs.rank, x) {
                self.record(i, slabs.owner(x) == slabs.rank, layout, &mut records);
            }
        }
        self.slabs = Some(slabs);
        self.rebuild(&[&records[..]], layout);
        Ok(())
    }

    /// Refuses what a decomposed run does not do yet, naming the case field.
    pub fn check_decomposable(&self) -> Result<(), Error> {
        let refuse = |field: &str, what: &str| {
            Err(Error::CaseValue(crate::error::CaseError::new(
                field,
                format!("{what} do not run over several processes yet (issue 35)"),
            )))
        };
        if self.params.refinement.is_some() {
            return refuse("refinement", "refined scenes");
        }
        if self.params.mirrors.any() {
            return refuse("symmetry", "cut (symmetric) scenes");
        }
        if self.params.per_level {
            return refuse("time_step.per_level", "per-level time steps");
        }
        Ok(())
    }

    /// How `ranks` processes would share this (whole, undecomposed) scene
    /// ([`Simulation::balanced_slabs`]): each rank's own and held particles and the bytes of
    /// particle records it sends the others at a halo refresh (`check --ranks`).
    pub fn rank_shares(&self, ranks: usize) -> (Slabs, Vec<RankShare>) {
        let slabs = self.balanced_slabs(ranks, 0);
        let record = Layout {
            energy: !self.particles.energy.is_empty(),
            rates: self.params.integrator == super::Integrator::Leapfrog,
            extra: !self.extra.is_empty(),
        }
        .record_bytes::<D>();
        let mut shares = vec![RankShare::default(); ranks];
        for x in &self.particles.pos {
            let x = x[slabs.axis];
            let owner = slabs.owner(x);
            shares[owner].owned += 1;
            for q in 0..ranks {
                if slabs.holds(q, x) {
                    shares[q].held += 1;
                    if q != owner {
                        shares[owner].sent_bytes += record;
                    }
                }
            }
        }
        (slabs, shares)
    }

    /// The decomposition this simulation is a part of, if any.
    pub fn slabs(&self) -> Option<&Slabs> {
        self.slabs.as_ref()
    }

    /// Whether local particle `i` is a copy of another rank's (always false undecomposed).
    #[inline]
    pub fn is_ghost(&self, i: usize) -> bool {
        self.ghost.get(i).copied().unwrap_or(false)
    }

    /// Fluid particles this rank owns.
    pub fn owned_fluid_count(&self) -> usize {
        let p = &self.particles;
        (0..p.len())
            .filter(|&i| p.kind[i].is_fluid() && !self.is_ghost(i))
            .count()
    }

    /// The own fluid's thermal energy Σ m u (J; J/m in 2D), when the case integrates it.
    pub fn thermal_energy(&self) -> Option<Real> {
        let p = &self.particles;
        (!p.energy.is_empty()).then(|| {
            (0..p.len())
                .filter(|&i| p.kind[i].is_fluid() && !self.is_ghost(i))
                .map(|i| p.mass[i] * p.energy[i])
                .sum()
        })
    }

    /// Evaluates the rates of the state as it is and keeps them for the first step (a
    /// decomposed run's first step must not sum the bodies' wrench itself: the run adds the
    /// ranks' parts first).
    ///
    /// The leapfrog's first step evaluates the initial state before it moves the bodies
    /// with its wrench; a decomposed run evaluates it here instead, the run sums the
    /// wrench ([`Simulation::set_wrenches`]) and [`Simulation::stash_wrenches`] keeps it for
    /// that step, so that the recording at t = 0 holds what one process records then (no
    /// load yet). The symplectic step moves the bodies before it evaluates: nothing to do.
    pub fn prime(&mut self) -> Result<(), Error> {
        if self.params.integrator == super::Integrator::Leapfrog {
            self.evaluate()?;
            self.rates_current = true;
        }
        Ok(())
    }

    /// After [`Simulation::prime`] and the sum of the wrench: keeps it for the first step
    /// and shows no load until then.
    pub fn stash_wrenches(&mut self) {
        if self.params.integrator == super::Integrator::Leapfrog {
            self.primed = Some(self.wrench_parts());
            self.set_wrenches(&vec![0.0; 6 * self.bodies.len()]);
        }
    }

    /// Slabs of equal work for `ranks` processes along the longest axis of the scene (fluid
    /// particles weigh 1, boundary particles, which only meet fluid, 1/4), with the halo
    /// this case's neighbour passes need ([`crate::sph::domain::halo_passes`]).
    pub fn balanced_slabs(&self, ranks: usize, rank: usize) -> Slabs {
        let p = &self.particles;
        let (mut lo, mut hi) = (
            Vect::<D>::repeat(Real::INFINITY),
            Vect::<D>::repeat(Real::NEG_INFINITY),
        );
        for x in &p.pos {
            lo = lo.inf(x);
            hi = hi.sup(x);
        }
        let axis = (0..D)
            .max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b])))
            .unwrap_or(0);
        let points = (0..p.len())
            .map(|i| {
                (
                    p.pos[i][axis],
                    if p.kind[i].is_fluid() { 1.0 } else { 0.25 },
                )
            })
            .collect();
        Slabs::balanced(axis, points, ranks, self.halo_width(), rank)
    }

    /// How far beyond its slab a rank must hold particles (m): a support radius κh for
    /// each chained neighbour pass, and [`HALO_SLACK`] of one for the motion between
    /// redistributions.
    pub fn halo_width(&self) -> Real {
        let pr = &self.params;
        let support = pr.kernel.kappa() * pr.h;
        support * (self.halo_passes() as Real + HALO_SLACK)
    }

    /// The chained neighbour passes of this case's step ([`crate::sph::domain::halo_passes`]).
    fn halo_passes(&self) -> usize {
        use crate::sph::physics::density_diffusion::DensityDiffusion;
        let pr = &self.params;
        let first = !pr.wall_model.evolves_density()
            || matches!(pr.density_diffusion, DensityDiffusion::Antuono { .. });
        let after = pr.shepard_every.is_some();
        crate::sph::domain::halo_passes(first, after)
    }

    /// This rank's own particles in numbers that a particle lost or counted twice changes:
    /// how many, Σ id and Σ id² (wrapping integers, exact in any order), and Σ m of the fluid
    /// (kg; kg/m in 2D). Summed over the ranks they are the whole scene's ([`Census`]).
    pub fn census(&self) -> Census {
        let p = &self.particles;
        let mut c = Census::default();
        for i in (0..p.len()).filter(|&i| !self.is_ghost(i)) {
            let id = u64::from(p.id[i]);
            c.count += 1;
            c.ids = c.ids.wrapping_add(id);
            c.ids2 = c.ids2.wrapping_add(id.wrapping_mul(id));
            if p.kind[i].is_fluid() {
                c.fluid_mass += p.mass[i];
            }
        }
        c
    }

    /// Sets the density of the own particle with global id `id` to NaN (fault injection:
    /// the next step's guards must stop the run on every rank with its diagnosis; its
    /// neighbours' rates turn NaN with it, its position stays finite); returns whether this
    /// rank owns it.
    pub fn plant_nan(&mut self, id: u32) -> bool {
        let p = &mut self.particles;
        let Some(i) =
            (0..p.len()).find(|&i| p.id[i] == id && !self.ghost.get(i).copied().unwrap_or(false))
        else {
            return false;
        };
        p.rho[i] = Real::NAN;
        true
    }

    /// The smallest id of this rank's own fluid particles.
    pub fn smallest_fluid_id(&self) -> Option<u32> {
        let p = &self.particles;
        (0..p.len())
            .filter(|&i| p.kind[i].is_fluid() && !self.is_ghost(i))
            .map(|i| p.id[i])
            .min()
    }

    /// The own particles' extent along the decomposition's axis (m).
    pub fn own_extent(&self) -> (Real, Real) {
        let slabs = self.slabs.as_ref().expect("decomposed");
        (0..self.particles.len())
            .filter(|&i| !self.is_ghost(i))
            .map(|i| self.particles.pos[i][slabs.axis])
            .fold((Real::INFINITY, Real::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            })
    }

    /// A histogram of the own particles along the axis over [lo, hi] in `bins` bins, each
    /// weighted as [`Simulation::balanced_slabs`] weighs them, the whole scaled to `total`
    /// (this rank's measured step time: the sum over the ranks is then a histogram of cost).
    pub fn cost_histogram(&self, lo: Real, hi: Real, bins: usize, total: Real) -> Vec<Real> {
        let slabs = self.slabs.as_ref().expect("decomposed");
        let p = &self.particles;
        let mut h = vec![0.0; bins];
        let width = (hi - lo) / bins as Real;
        for i in (0..p.len()).filter(|&i| !self.is_ghost(i)) {
            let b = ((p.pos[i][slabs.axis] - lo) / width).floor();
            let b = if b.is_finite() {
                (b.max(0.0) as usize).min(bins - 1)
            } else {
                0
            };
            h[b] += if p.kind[i].is_fluid() { 1.0 } else { 0.25 };
        }
        let sum: Real = h.iter().sum();
        if sum > 0.0 {
            for x in &mut h {
                *x *= total / sum;
            }
        }
        h
    }

    /// Replaces the decomposition's cuts (the next redistribution moves the particles).
    pub fn set_slabs(&mut self, slabs: Slabs) {
        self.slabs = Some(slabs);
        self.halo.bound = false;
    }

    /// Local particles this rank owns.
    pub fn owned_count(&self) -> usize {
        (0..self.particles.len())
            .filter(|&i| !self.is_ghost(i))
            .count()
    }

    fn layout(&self) -> Layout {
        Layout {
            energy: !self.particles.energy.is_empty(),
            rates: self.rates_current,
            extra: !self.extra.is_empty(),
        }
    }

    fn record(&self, i: usize, owned: bool, layout: Layout, out: &mut Vec<u8>) {
        let p = &self.particles;
        Record::<D> {
            id: p.id[i],
            kind: p.kind[i],
            level: p.level[i],
            owned,
            pos: p.pos[i],
            vel: p.vel[i],
            rho: p.rho[i],
            mass: p.mass[i],
            h: p.h[i],
            energy: p.energy.get(i).copied(),
            rates: layout.rates.then(|| self.pair_sums.rate_f32(i)),
            extra: self.extra.get(i).copied(),
        }
        .write(layout, out);
    }

    /// After a step: the records of this rank's own particles for each rank that holds them
    /// (itself included), marked owned for the rank whose slab they are in now.
    pub fn emigrants(&self) -> Vec<Vec<u8>> {
        let slabs = self.slabs.as_ref().expect("decomposed");
        let layout = self.layout();
        let mut out = vec![vec![layout.rates as u8]; slabs.ranks()];
        for i in 0..self.particles.len() {
            if self.is_ghost(i) {
                continue;
            }
            let x = self.particles.pos[i][slabs.axis];
            let owner = slabs.owner(x);
            for (q, buf) in out.iter_mut().enumerate() {
                if slabs.holds(q, x) {
                    self.record(i, q == owner, layout, buf);
                }
            }
        }
        out
    }

    /// Rebuilds this rank's particles from the records every rank sent it
    /// ([`Simulation::emigrants`]), in rank order, and sorts them by cell.
    pub fn settle(&mut self, incoming: &[Vec<u8>]) {
        let rates = incoming.first().and_then(|b| b.first()) == Some(&1);
        let layout = Layout {
            rates,
            ..self.layout()
        };
        let bodies: Vec<&[u8]> = incoming.iter().map(|b| &b[1..]).collect();
        self.rates_current = rates;
        self.rebuild(&bodies, layout);
    }

    /// After [`Simulation::settle`]: the ids of the own particles each other rank holds as
    /// ghosts, in the order this rank will send their state ([`Simulation::halo_records`]).
    pub fn halo_ids(&mut self) -> Vec<Vec<u8>> {
        let slabs = self.slabs.as_ref().expect("decomposed");
        let mut send = vec![Vec::new(); slabs.ranks()];
        for i in 0..self.particles.len() {
            if self.is_ghost(i) {
                continue;
            }
            let x = self.particles.pos[i][slabs.axis];
            for (q, list) in send.iter_mut().enumerate() {
                if q != slabs.rank && slabs.holds(q, x) {
                    list.push(i as u32);
                }
            }
        }
        let ids = send
            .iter()
            .map(|l| {
                l.iter()
                    .flat_map(|&i| self.particles.id[i as usize].to_le_bytes())
                    .collect()
            })
            .collect();
        self.halo.send = send;
        ids
    }

    /// Binds each rank's ids ([`Simulation::halo_ids`]) to this rank's ghost slots.
    pub fn bind_halo(&mut self, incoming: &[Vec<u8>]) {
        let slot: std::collections::HashMap<u32, u32> = (0..self.particles.len())
            .filter(|&i| self.is_ghost(i))
            .map(|i| (self.particles.id[i], i as u32))
            .collect();
        let recv: Vec<Vec<u32>> = incoming
            .iter()
            .map(|b| {
                b.chunks_exact(4)
                    .map(|c| {
                        let id = u32::from_le_bytes(c.try_into().expect("4 bytes"));
                        *slot
                            .get(&id)
                            .expect("every ghost has an owner that sends it")
                    })
                    .collect()
            })
            .collect();
        let bound: usize = recv.iter().map(Vec::len).sum();
        assert_eq!(bound, slot.len(), "every ghost is sent by its owner");
        self.halo.recv = recv;
        self.halo.travelled = 0.0;
        self.halo.bound = true;
    }

    /// After a sort by cell (`perm`: new slot k holds old particle perm[k]): the halo's lists
    /// follow their particles to their new slots.
    pub(super) fn remap_halo(&mut self, perm: &[u32]) {
        if !self.halo.bound {
            return;
        }
        let new_of = &mut self.halo.new_of;
        new_of.resize(perm.len(), 0);
        for (k, &old) in perm.iter().enumerate() {
            new_of[old as usize] = k as u32;
        }
        let new_of = &self.halo.new_of;
        for list in self.halo.send.iter_mut().chain(self.halo.recv.iter_mut()) {
            for i in list.iter_mut() {
                *i = new_of[*i as usize];
            }
        }
    }

    /// Which particles' rates the pair loop must compute in a decomposed run: this rank's
    /// own (fluid, bodies, and walls whose density evolves); a ghost's come from its owner.
    /// Returns whether the evaluation is masked (false undecomposed).
    pub(super) fn mark_owned(&mut self) -> bool {
        if self.ghost.is_empty() {
            return false;
        }
        let (kind, ghost) = (&self.particles.kind, &self.ghost);
        let dbc = self.params.wall_model.evolves_density();
        self.wanted.clear();
        self.wanted.extend((0..kind.len()).map(|i| {
            !ghost[i]
                && match kind[i] {
                    Kind::Wall => dbc,
                    _ => true,
                }
        }));
        let wanted = &self.wanted;
        self.cells.mark_cells(&mut self.wanted_cells, |i| wanted[i]);
        true
    }

    /// After a step: whether the next one needs the particles redistributed rather than
    /// the ghosts refreshed in place: the lists are unbound, or by the end of the next step a
    /// particle may have moved more than half the halo's slack since they were made
    /// ([`HALO_SLACK`]; the halo is that much deeper than its passes need,
    /// [`Simulation::halo_width`]). Until then a rank's own particles stay with it wherever
    /// they go and the ghosts in their slots (which follow them through the sorts by cell).
    pub fn needs_rebuild(&mut self) -> bool {
        let v = self.max_speed();
        self.halo.travelled += self.last_dt * v;
        let slack = self.halo_width()
            - self.halo_passes() as Real * self.params.kernel.kappa() * self.params.h;
        !self.halo.bound || 2.0 * (self.halo.travelled + 1.5 * self.dt * v) > slack
    }

    /// The state of the particles each other rank holds as ghosts, in the bound order.
    pub fn halo_records(&self) -> Vec<Vec<u8>> {
        let layout = self.layout();
        self.halo
            .send
            .iter()
            .map(|list| {
                let mut out = Vec::new();
                for &i in list {
                    self.record(i as usize, false, layout, &mut out);
                }
                out
            })
            .collect()
    }

    /// The bytes of [`Simulation::halo_records`] each rank sends this one.
    pub fn halo_expected(&self) -> Vec<usize> {
        let size = self.layout().record_bytes::<D>();
        self.halo.recv.iter().map(|l| l.len() * size).collect()
    }

    /// Writes the ghosts' state from their owners' [`Simulation::halo_records`].
    pub fn refresh_halo(&mut self, incoming: &[Vec<u8>]) {
        let layout = self.layout();
        let recv = std::mem::take(&mut self.halo.recv);
        for (b, slots) in incoming.iter().zip(&recv) {
            let mut r = Reader { b, at: 0 };
            for &slot in slots {
                let rec = Record::<D>::read(layout, &mut r);
                let i = slot as usize;
                let p = &mut self.particles;
                debug_assert_eq!(p.id[i], rec.id);
                p.pos[i] = rec.pos;
                p.vel[i] = rec.vel;
                p.rho[i] = rec.rho;
                if let Some(e) = rec.energy {
                    p.energy[i] = e;
                }
                if let Some(rates) = rec.rates {
                    self.pair_sums.set_rate(i, rates);
                }
                if let Some(e) = rec.extra {
                    self.extra[i] = e;
                }
            }
            assert!(r.done(), "a halo record per bound slot");
        }
        self.halo.recv = recv;
    }

    /// Replaces the particles by the records in `parts` and sorts them.
    fn rebuild(&mut self, parts: &[&[u8]], layout: Layout) {
        // The halo's lists name the particles being replaced: bound again after the sort.
        self.halo.bound = false;
        let mut p = Particles::<D> {
            local: std::mem::take(&mut self.particles.local),
            ..Default::default()
        };
        let mut ghost = Vec::new();
        let mut acc: Vec<[f32; D]> = Vec::new();
        let mut drho = Vec::new();
        let mut extra = Vec::new();
        for part in parts {
            let mut r = Reader { b: part, at: 0 };
            while !r.done() {
                let rec = Record::<D>::read(layout, &mut r);
                p.id.push(rec.id);
                p.kind.push(rec.kind);
                p.level.push(rec.level);
                p.pos.push(rec.pos);
                p.vel.push(rec.vel);
                p.rho.push(rec.rho);
                p.mass.push(rec.mass);
                p.h.push(rec.h);
                if let Some(e) = rec.energy {
                    p.energy.push(e);
                }
                if let Some((a, d)) = rec.rates {
                    acc.push(a);
                    drho.push(d);
                }
                if let Some(e) = rec.extra {
                    extra.push(e);
                }
                ghost.push(!rec.owned);
            }
        }
        self.particles = p;
        self.ghost = ghost;
        if layout.rates {
            self.pair_sums.set_rates(&acc, &drho);
        } else {
            self.rates_current = false;
        }
        if layout.extra {
            self.extra = extra;
        }
        self.fit_scratch();
        self.refresh_cells();
    }

    /// This rank's part of the sums the run adds over the ranks after a step: each body's
    /// force and torque (own particles only, in particle order).
    pub fn wrench_parts(&self) -> Vec<Real> {
        self.bodies
            .iter()
            .flat_map(|b| six(&b.force, &b.torque))
            .collect()
    }

    /// Sets each body's force and torque from the sums of [`Simulation::wrench_parts`].
    pub fn set_wrenches(&mut self, v: &[Real]) {
        for (b, w) in self.bodies.iter_mut().zip(v.chunks_exact(6)) {
            (b.force, b.torque) = pair_of(w);
        }
    }

    /// The viscous parts of [`Simulation::split_body_wrenches`] as [`Simulation::wrench_parts`].
    pub fn viscous_parts(&self) -> Vec<Real> {
        self.bodies
            .iter()
            .flat_map(|b| {
                six(
                    &b.force_viscous.unwrap_or_default(),
                    &b.torque_viscous.unwrap_or_default(),
                )
            })
            .collect()
    }

    /// Sets the viscous parts from the sums of [`Simulation::viscous_parts`].
    pub fn set_viscous(&mut self, v: &[Real]) {
        for (b, w) in self.bodies.iter_mut().zip(v.chunks_exact(6)) {
            let (f, t) = pair_of(w);
            (b.force_viscous, b.torque_viscous) = (Some(f), Some(t));
        }
    }

    /// max |a| over this rank's own fluid particles (m/s²), from the last rates.
    pub(super) fn owned_max_acc(&self) -> Real {
        let p = &self.particles;
        (0..p.len())
            .filter(|&i| p.kind[i].is_fluid() && !self.is_ghost(i))
            .map(|i| self.pair_sums.acc(i).norm_squared())
            .fold(0.0, Real::max)
            .sqrt()
    }

    /// Particle i's last acceleration as the recording reads it: zero for another rank's
    /// particle, for one without rates yet, and before the first step (one process has no
    /// rates then; a decomposed run's are [`Simulation::prime`]'s).
    pub(super) fn recorded_acc(&self, i: usize) -> Vect<D> {
        if self.is_ghost(i) || self.primed.is_some() {
            Vect::<D>::zeros()
        } else {
            self.pair_sums.acc_or_zero(i)
        }
    }

    /// Whether this rank reads the probe or surface point at `x` (the rank that owns the
    /// point; every rank when undecomposed).
    pub fn reads_at(&self, x: &Vect<D>) -> bool {
        self.slabs
            .as_ref()
            .is_none_or(|s| s.owner(x[s.axis]) == s.rank)
    }
}
