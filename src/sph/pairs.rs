//! The pair loop: every pair of neighbours evaluates the terms of [`crate::sph::physics`] once
//! and adds both of its sides.
//!
//! Each particle i walks its half shell ([`CellList::forward_ranges`]: the candidates after it
//! in the sorted order of rows), so every pair is met once. The terms of a pair are the same
//! numbers from both sides (r_ij = −r_ji, v_ij·r_ij and F_ij symmetric), so i keeps its side in
//! its lanes and the partner's side is added at once into struct-of-arrays sums ([`PairSums`])
//! at j..j+W: the momentum term on j is exactly the negation of i's (action equals reaction by
//! construction). Threads own slabs of whole cell planes, in two colours, so that no entry has
//! two writers at a time, and every entry is added to in an order fixed by the grid: the result
//! does not depend on the number of threads ([`CellList::slabs`]).
//!
//! 2D runs take the same loop. (Until 21 December 2026 they gathered from all neighbours
//! instead, every pair evaluated from both sides, because the half shell had measured 15 %
//! slower in 2D; after the loop's later changes it measured 10-17 % faster on the 2D dam
//! break, 1 and 2 threads, and equal on the refined Zhao drop, so the gathering loop went.)
//!
//! Candidates come W at a time ([`Lanes`]) from the contiguous cell ranges of [`PairData`];
//! lanes that are not neighbours (beyond the support, coincident, past the range) are masked,
//! so the loop has no data-dependent branch, and a partner's lanes past the range are neither
//! read-modified nor written.

// Per-axis loops index the lane arrays of r_ij, v_ij and the sums together.
#![allow(clippy::needless_range_loop)]

use crate::sph::kernel::{pair_h, KernelFn, KernelShape};
use crate::sph::lanes::{Lanes, SimdPath, P8};
use crate::sph::math::{Real, Vect, UP};
use crate::sph::neighbours::CellList;
use crate::sph::particles::{Column, Kind};
use crate::sph::physics::density_diffusion::{DensityDiffusion, HydrostaticSeries};
use crate::sph::physics::shifting::{self, ShiftSums};
use crate::sph::physics::{
    continuity, density_diffusion, energy, momentum, riemann, viscosity, xsph,
};
use crate::sph::staggered::Staggered;
use rayon::prelude::*;

/// Time derivatives of one particle from one evaluation of the pair loop.
#[derive(Debug, Clone, Copy)]
pub struct Rates<const D: usize> {
    /// dv/dt (m/s²), gravity included for fluid particles. For a body's boundary particle,
    /// the fluid's force on it divided by its mass (no gravity).
    pub acc: Vect<D>,
    /// dρ/dt (kg/m³/s), continuity plus density diffusion.
    pub drho: Real,
}

/// The rates of the optional terms, kept in their own array, which is empty (and costs
/// nothing) unless XSPH or thermal energy is on.
#[derive(Debug, Clone, Copy)]
pub struct ExtraRates<const D: usize> {
    /// du/dt (J/kg/s), when thermal energy is on.
    pub du: Real,
    /// XSPH sum Σ_j (m_j/ρ̄_ij) v_ji W_ij (m/s), without ε; zero when XSPH is off.
    pub xsph: Vect<D>,
}

impl<const D: usize> Default for ExtraRates<D> {
    fn default() -> Self {
        Self {
            du: 0.0,
            xsph: Vect::<D>::zeros(),
        }
    }
}

/// Time bins of per-level time stepping: one a refinement level
/// ([`crate::sph::refinement::MAX_LEVELS`] + 1).
pub const BINS: usize = crate::sph::refinement::MAX_LEVELS as usize + 1;

/// The largest rates over the fluid particles of one evaluation, for the time step.
#[derive(Debug, Clone, Copy, Default)]
pub struct RateMaxima {
    /// max |a_i| (m/s²).
    pub acc: Real,
    /// max h |v_ij·r_ij| / (|r_ij|² + η²) over the pairs (1/s), for the viscous time-step
    /// criterion. Every pair the loop meets has a fluid particle, and the value is the same
    /// from both sides, so this is the largest over the fluid particles of their largest.
    pub visc_dt: Real,
}

/// What the pair loop gathers for particle shifting at level interfaces (variable resolution
/// only; [`crate::sph::physics::shifting`]): the kernel sum C_i = Σ_j V_j W_ij (j = i included),
/// its gradient ∇C_i = Σ_j V_j ∇_i W_ij, both at the pair's h_ij over all neighbours, and whether
/// any neighbour has another level or smoothing length.
#[derive(Debug, Clone, Copy)]
pub struct InterfaceSum<const D: usize> {
    /// ∇C_i (1/m).
    pub grad_c: Vect<D>,
    /// C_i (dimensionless; about 1 in the bulk, ½ at a free surface).
    pub kernel_sum: Real,
    /// A neighbour of another level or h within the support.
    pub mixed: bool,
}

impl<const D: usize> Default for InterfaceSum<D> {
    fn default() -> Self {
        Self {
            grad_c: Vect::<D>::zeros(),
            kernel_sum: 0.0,
            mixed: false,
        }
    }
}

/// Which terms the pair loop evaluates; a term that is off is skipped by a loop-invariant branch.
#[derive(Debug, Clone, Copy)]
pub struct PairTerms<const D: usize> {
    /// Smoothing length h (m).
    pub h: Real,
    /// η² = 0.01 h² (m²).
    pub eta2: Real,
    /// Artificial viscosity α.
    pub alpha: Real,
    /// Monaghan's quadratic viscosity β, 0 when it is off.
    pub beta: Real,
    /// Factor on α and β for fluid–boundary pairs (DualSPHysics' ViscoBoundFactor).
    pub boundary_viscosity: Real,
    /// Riemann-solver SPH's limiter η, when it replaces the bracket, Π and diffusion
    /// ([`riemann`]).
    pub riemann: Option<Real>,
    /// 2δhc₀ for density diffusion, 0 when it is off.
    pub two_delta_h_c0: Real,
    /// Use the Fourtakas dynamic density difference: from `hydrostatic`, or with `rho_h` in a
    /// tank too deep for its series.
    pub fourtakas: bool,
    /// The hydrostatic density's series for the Fourtakas term, when it holds over the domain
    /// ([`HydrostaticSeries::new`]): ρ^H_j − ρ^H_i is then found from r_ij in the loop.
    pub hydrostatic: Option<HydrostaticSeries<D>>,
    /// Antuono's δ-SPH correction (needs `grad_rho`, [`density_gradients`]).
    pub antuono: bool,
    pub xsph: bool,
    pub energy: bool,
    /// Dynamic boundary particles: walls evolve ρ by continuity.
    pub boundary_continuity: bool,
    /// Gravity (m/s²), added to fluid accelerations.
    pub gravity: Vect<D>,
    /// Smoothing lengths differ between particles (variable resolution): every pair takes its
    /// own h_ij ([`pair_h`]) for the kernel, η², Π_ij and the diffusion term.
    pub variable_h: bool,
    /// κ², the support in units of h_ij squared (variable resolution).
    pub kappa2: Real,
    /// 2δc₀, times h_ij for the diffusion coefficient (variable resolution; 0 when off).
    pub two_delta_c0: Real,
}

impl<const D: usize> PairTerms<D> {
    /// The terms a run's parameters switch on.
    pub fn new(p: &crate::sph::simulation::Params<D>) -> Self {
        Self {
            h: p.h,
            eta2: 0.01 * p.h * p.h,
            alpha: p.viscosity_alpha,
            beta: p.viscosity_beta,
            boundary_viscosity: p.boundary_viscosity,
            riemann: p.riemann,
            two_delta_h_c0: p
                .density_diffusion
                .delta()
                .map_or(0.0, |d| 2.0 * d * p.h * p.eos.c0),
            fourtakas: matches!(p.density_diffusion, DensityDiffusion::Fourtakas { .. }),
            hydrostatic: matches!(p.density_diffusion, DensityDiffusion::Fourtakas { .. })
                .then(|| {
                    let (lo, hi) = &p.guards.domain;
                    HydrostaticSeries::new(&p.eos, &p.gravity, p.still_water_level, (lo, hi))
                })
                .flatten(),
            antuono: matches!(p.density_diffusion, DensityDiffusion::Antuono { .. }),
            xsph: p.xsph_epsilon.is_some(),
            energy: p.thermal_energy,
            boundary_continuity: p.wall_model.evolves_density(),
            gravity: p.gravity,
            variable_h: p.refinement.is_some(),
            kappa2: p.kernel.kappa().powi(2),
            two_delta_c0: p
                .density_diffusion
                .delta()
                .map_or(0.0, |d| 2.0 * d * p.eos.c0),
        }
    }
}

/// What the pair loop reads of every particle, as struct-of-arrays of f32 in the sorted order,
/// each array padded with [`PAD`] inert entries so that a batch of lanes can always be loaded.
/// Filled once per evaluation by [`PairData::fill`] from the f64 state. Single precision keeps
/// the small differences the terms act on because of what is stored: positions about
/// `origin`, a point inside the domain, as two f32 (`pos` and `pos_lo`: one alone has an ulp
/// of 3e-8 m half a metre out, 6e-6 dp at dp = 5 mm, which moved the Zhao drop's force peak
/// by 1 %), and the density as ρ − ρ₀ (a few kg/m³, ulp 1e-6, where ρ itself would have 6e-5:
/// the hydrostatic density step between neighbours is 1e-3 kg/m³ at c₀ = 100 m/s).
#[derive(Debug, Clone)]
pub struct PairData<const D: usize> {
    /// Position minus `origin` (m), rounded to f32, and what that rounding left,
    /// `pos_lo` = (x − origin) − pos, also in f32: together they hold the position to about
    /// 1e-15 m, and r_ij = (x_i − x_j) + (lo_i − lo_j) keeps it in every pair (the first
    /// difference is exact in f32 for neighbours).
    pub pos: [Staggered; D],
    pub pos_lo: [Staggered; D],
    pub vel: [Staggered; D],
    /// ρ − ρ₀ (kg/m³).
    pub rho: Staggered,
    /// Mass of each particle; empty when every particle has the same mass (a run without
    /// refinement), which `uniform_mass` then holds.
    pub mass: Staggered,
    /// The one mass of every particle, when they share it (the loop splats it instead of
    /// loading an array: 8 B a particle less).
    pub uniform_mass: Option<Real>,
    /// Volume m/ρ.
    pub vol: Staggered,
    /// P/ρ² (fluid from the EOS, boundary from the wall model).
    pub p_over_rho2: Staggered,
    /// Local sound speed, with the particle's kind in its sign: +c for fluid, −c for boundary
    /// particles, 0 on the padding ([`Batch::fluid_and_cs`]; a separate 0/1 array of the
    /// fluid flag cost 8 B a particle and a load a batch).
    pub cs: Staggered,
    /// Hydrostatic density at the particle's depth, less ρ₀: the Fourtakas term in a tank too
    /// deep for [`PairTerms::hydrostatic`]'s series only, else empty.
    pub rho_h: Staggered,
    /// Smoothing length h (m); filled only with variable resolution.
    pub h: Staggered,
    /// Refinement level as a number; filled only with variable resolution.
    pub level: Staggered,
    /// Renormalised density gradient ⟨∇ρ⟩ᴸ (kg/m⁴) per axis; filled only for Antuono's
    /// diffusion ([`density_gradients`]), else empty.
    pub grad_rho: [Staggered; D],
    /// The largest of `cs` (m/s), kept by the fill for the time step.
    max_cs: Real,
    /// The point positions are stored about (m), set by the fill.
    origin: [Real; D],
    /// ρ₀ of the EOS, which `rho` and `rho_h` are stored less (kg/m³), set by the fill.
    rho0: Real,
}

impl<const D: usize> Default for PairData<D> {
    fn default() -> Self {
        Self {
            // Colours 0..17 (the sums take 18..30): every array the pair loop reads its own.
            pos: std::array::from_fn(|k| Staggered::new(k as u8)),
            // Colour 17 and the sums' rarely used ones (24: XSPH, 31).
            pos_lo: std::array::from_fn(|k| Staggered::new(17 + 7 * k as u8)),
            vel: std::array::from_fn(|k| Staggered::new(3 + k as u8)),
            rho: Staggered::new(6),
            mass: Staggered::new(7),
            uniform_mass: None,
            vol: Staggered::new(8),
            p_over_rho2: Staggered::new(9),
            cs: Staggered::new(10),
            rho_h: Staggered::new(11),
            h: Staggered::new(12),
            level: Staggered::new(13),
            grad_rho: std::array::from_fn(|k| Staggered::new(14 + k as u8)),
            max_cs: 0.0,
            origin: [0.0; D],
            rho0: 0.0,
        }
    }
}

/// The pressures [`PairData::fill`] packs.
pub enum Pressure<'a> {
    /// Computed before (the EOS pass, then the wall model's boundary pressures).
    Given(&'a [Real]),
    /// To compute in the fill from the EOS for every particle, fluid and boundary (dynamic
    /// boundary particles, whose wall model needs no pressures of its own): the EOS pass
    /// folded into the fill. They are not kept: the run's pressure is then the EOS of its
    /// density wherever it is read.
    FromEos,
}

/// Raw views of the [`PairData`] arrays for the chunks of [`PairData::fill`].
struct FillPtrs<const D: usize> {
    pos: [*mut f32; D],
    pos_lo: [*mut f32; D],
    vel: [*mut f32; D],
    rho: *mut f32,
    vol: *mut f32,
    p_over_rho2: *mut f32,
    cs: *mut f32,
    /// Dangling (an empty array's) unless the Fourtakas term is on.
    rho_h: *mut f32,
    origin: [Real; D],
    rho0: Real,
}

// SAFETY: the fill's chunks are disjoint ranges of particles, so every entry has one writer.
unsafe impl<const D: usize> Send for FillPtrs<D> {}
unsafe impl<const D: usize> Sync for FillPtrs<D> {}

impl<const D: usize> FillPtrs<D> {
    /// Writes particle i's entries, rounded to f32: position less the origin, velocity,
    /// [ρ − ρ₀, V, P/ρ², ±c] from s = [ρ, V, P/ρ², ±c] and, when given, the hydrostatic density
    /// less ρ₀.
    ///
    /// # Safety
    /// i is below the arrays' length (`rho_h`'s too when `rho_h` is given), and no other
    /// thread accesses entry i meanwhile.
    #[inline(always)]
    unsafe fn write(&self, i: usize, x: &Vect<D>, v: &Vect<D>, s: [Real; 4], rho_h: Option<Real>) {
        unsafe {
            for k in 0..D {
                let rel = x[k] - self.origin[k];
                let hi = rel as f32;
                *self.pos[k].add(i) = hi;
                *self.pos_lo[k].add(i) = (rel - f64::from(hi)) as f32;
                *self.vel[k].add(i) = v[k] as f32;
            }
            let [rho, vol, p_over_rho2, cs] = s;
            for (p, value) in [self.rho, self.vol, self.p_over_rho2, self.cs]
                .into_iter()
                .zip([rho - self.rho0, vol, p_over_rho2, cs])
            {
                *p.add(i) = value as f32;
            }
            if let Some(r) = rho_h {
                *self.rho_h.add(i) = (r - self.rho0) as f32;
            }
        }
    }
}

/// Padding entries after the last particle (the widest lanes' width).
pub const PAD: usize = 16;

impl<const D: usize> PairData<D> {
    /// Resizes for `n` particles plus padding (allocates only when `n` grows); the optional
    /// arrays only when they are used: `rho_h` with the Fourtakas term, `h` and `level` with
    /// variable resolution (otherwise they stay empty and are never read).
    fn resize(&mut self, n: usize, rho_h: bool, variable_h: bool) {
        let len = n + PAD;
        for k in 0..D {
            self.pos[k].resize(len, 0.0);
            self.pos_lo[k].resize(len, 0.0);
            self.vel[k].resize(len, 0.0);
        }
        for v in [
            &mut self.rho,
            &mut self.vol,
            &mut self.p_over_rho2,
            &mut self.cs,
        ] {
            v.resize(len, 0.0);
        }
        for (v, used) in [
            (&mut self.rho_h, rho_h),
            (&mut self.h, variable_h),
            (&mut self.level, variable_h),
        ] {
            if used {
                v.resize(len, 0.0);
            } else {
                v.free();
            }
        }
        // Inert padding: far away, massless, not fluid, finite everywhere.
        for p in n..len {
            for k in 0..D {
                self.pos[k][p] = 1e10;
                self.pos_lo[k][p] = 0.0;
                self.vel[k][p] = 0.0;
            }
            self.rho[p] = 0.0;
            self.vol[p] = 0.0;
            self.p_over_rho2[p] = 0.0;
            self.cs[p] = 0.0;
            if rho_h {
                self.rho_h[p] = 0.0;
            }
            if variable_h {
                // Any positive h keeps 1/h_ij finite on padding lanes (they are masked).
                self.h[p] = 1.0;
                self.level[p] = 0.0;
            }
        }
    }

    /// Fills the arrays from the particle state and this evaluation's pressures (given, or
    /// computed here from the EOS for every particle, [`Pressure`]). `state(i)` is particle
    /// i's velocity and density: the stored ones, or the leapfrog's prediction from its half
    /// step ([`crate::sph::integrator::predicted`]), made here so that it needs no array of
    /// its own; the EOS pressure is of that density. The sound speed is the
    /// Tait one, c = c₀(ρ/ρ₀)^((γ−1)/2). With `hydrostatic` = (g, still-water
    /// level) it also computes each particle's hydrostatic density for the Fourtakas term
    /// ([`density_diffusion::hydrostatic_density`]); `h` and `level` are empty in a uniform run.
    /// Positions are stored about `origin`, a point inside the domain.
    #[allow(clippy::too_many_arguments)]
    pub fn fill(
        &mut self,
        eos: &crate::sph::eos::Tait,
        origin: &Vect<D>,
        pos: &[Vect<D>],
        state: impl Fn(usize) -> (Vect<D>, Real) + Sync,
        mass: &Column,
        h: Option<&Column>,
        level: &[u8],
        kind: &[Kind],
        press: Pressure<'_>,
        hydrostatic: Option<(&Vect<D>, Real)>,
    ) {
        let n = pos.len();
        let variable_h = h.is_some();
        if self.rho.len() != n + PAD
            || self.vol.len() != n + PAD
            || self.rho_h.is_empty() == hydrostatic.is_some()
            || self.h.is_empty() == variable_h
        {
            self.resize(n, hydrostatic.is_some(), variable_h);
        }
        // One pass over chunks of particles writes every array (a pass per array cost a
        // fork-join and a sweep over the state each). The EOS and the gravity are moved into
        // the chunks' closure by value, so that the compiler sees that the stores through the
        // arrays' pointers cannot change them and keeps their constants (1/γ, the series'
        // coefficients) out of the loop: read through references, they were recomputed for
        // every particle, three divisions each.
        let eos = *eos;
        let inv_rho0 = 1.0 / eos.rho0;
        self.origin = std::array::from_fn(|k| origin[k]);
        self.rho0 = eos.rho0;
        let hydrostatic = hydrostatic.map(|(g, surface)| (*g, surface));
        let given = match press {
            Pressure::Given(p) => Some(p),
            Pressure::FromEos => None,
        };
        let out = FillPtrs {
            pos: std::array::from_fn(|k| self.pos[k].as_mut_ptr()),
            pos_lo: std::array::from_fn(|k| self.pos_lo[k].as_mut_ptr()),
            vel: std::array::from_fn(|k| self.vel[k].as_mut_ptr()),
            rho: self.rho.as_mut_ptr(),
            vol: self.vol.as_mut_ptr(),
            p_over_rho2: self.p_over_rho2.as_mut_ptr(),
            cs: self.cs.as_mut_ptr(),
            rho_h: self.rho_h.as_mut_ptr(),
            origin: self.origin,
            rho0: self.rho0,
        };
        assert!(
            given.is_none_or(|p| p.len() >= n),
            "one pressure per particle"
        );
        assert!(mass.len() == n && kind.len() == n);
        let state = &state;
        const CHUNK: usize = 2048;
        self.max_cs = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(move |c| {
                let eos = &eos;
                let mut largest: Real = 0.0;
                for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
                    let (vel, rho) = state(i);
                    // One division a particle: ρ/ρ₀ and the volume and P/ρ² from 1/ρ (the
                    // values go to f32, whose rounding hides the f64 ulp this moves).
                    let inv_rho = 1.0 / rho;
                    let x = rho * inv_rho0;
                    let pr = match given {
                        Some(p) => p[i],
                        None => eos.pressure_at(x),
                    };
                    let c = eos.sound_speed_at(x);
                    largest = largest.max(c);
                    let rh = hydrostatic.as_ref().map(|(g, surface)| {
                        density_diffusion::hydrostatic_density(eos, g, *surface, &pos[i])
                    });
                    // SAFETY: i < n and every array holds n + PAD entries (resized above, the
                    // Fourtakas one when `hydrostatic` is given); the chunks are disjoint.
                    unsafe {
                        out.write(
                            i,
                            &pos[i],
                            &vel,
                            [
                                rho,
                                mass[i] * inv_rho,
                                momentum::p_over_rho2(pr, inv_rho),
                                if kind[i].is_fluid() { c } else { -c },
                            ],
                            rh,
                        )
                    };
                }
                largest
            })
            .reduce(|| 0.0, Real::max);
        self.fill_masses(mass);
        if let Some(h) = h {
            for (o, v) in self.h[..n].iter_mut().zip(h.iter()) {
                *o = v as f32;
            }
        }
        for (o, &l) in self.level[..level.len()].iter_mut().zip(level) {
            *o = f32::from(l);
        }
    }

    /// The masses: one value when every particle has the same (the array is then freed),
    /// else the array with massless padding. Checked at every fill, since a program may
    /// change the particles between steps.
    fn fill_masses(&mut self, column: &Column) {
        let (shared, mass) = match column.values() {
            None => (Some(column.uniform().unwrap_or(0.0)), &[][..]),
            Some(mass) => {
                let first = mass.first().copied().unwrap_or(0.0);
                let uniform = mass
                    .par_iter()
                    .with_min_len(8192)
                    .all(|&m| m.to_bits() == first.to_bits());
                (uniform.then_some(first), mass)
            }
        };
        if let Some(m) = shared {
            self.uniform_mass = Some(m);
            self.mass.free();
        } else {
            self.uniform_mass = None;
            let n = mass.len();
            self.mass.resize(n + PAD, 0.0);
            self.mass[..n]
                .par_iter_mut()
                .zip(mass)
                .with_min_len(2048)
                .for_each(|(o, &m)| *o = m as f32);
            self.mass[n..].fill(0.0);
        }
    }

    /// Particle i's mass.
    #[inline(always)]
    pub fn mass_of(&self, i: usize) -> Real {
        match self.uniform_mass {
            Some(m) => m,
            None => f64::from(self.mass[i]),
        }
    }

    /// Heap bytes held (capacities).
    pub fn heap_bytes(&self) -> usize {
        let b = Staggered::heap_bytes;
        self.pos
            .iter()
            .chain(&self.pos_lo)
            .chain(&self.vel)
            .map(b)
            .sum::<usize>()
            + [
                &self.rho,
                &self.mass,
                &self.vol,
                &self.p_over_rho2,
                &self.cs,
                &self.rho_h,
                &self.h,
                &self.level,
            ]
            .into_iter()
            .map(b)
            .sum::<usize>()
            + self.grad_rho.iter().map(b).sum::<usize>()
    }

    /// Panics unless every array the pair loop reads with `terms` holds `n` particles and the
    /// padding, and the cell list's ranges lie within the `n` particles: the precondition of the
    /// loop's unchecked lane loads ([`Lanes::load`]), checked once per pass.
    fn assert_loadable(&self, n: usize, terms: &PairTerms<D>, cells: &CellList<D>) {
        let len = n + PAD;
        let always = self.pos.iter().chain(&self.pos_lo).chain(&self.vel).chain([
            &self.rho,
            &self.vol,
            &self.p_over_rho2,
            &self.cs,
        ]);
        let optional = [
            (self.uniform_mass.is_none(), &self.mass),
            (terms.fourtakas && terms.hydrostatic.is_none(), &self.rho_h),
            (terms.variable_h, &self.h),
            (terms.variable_h, &self.level),
        ]
        .into_iter()
        .chain(self.grad_rho.iter().map(|g| (terms.antuono, g)))
        .filter(|(used, _)| *used)
        .map(|(_, a)| a);
        for a in always.chain(optional) {
            assert_eq!(
                a.len(),
                len,
                "pair data filled for {n} particles and the padding"
            );
        }
        assert_eq!(
            cells.sorted_len(),
            n,
            "cell list sorted for these particles"
        );
    }

    /// (2ρ₀ + (ρ_i − ρ₀), P_i/ρ_i², c_i) of particle i in every lane: the first is what
    /// ρ_i + ρ_j is made from, by adding the partner's ρ_j − ρ₀.
    #[inline(always)]
    fn own_lanes<V: Lanes>(&self, i: usize) -> (V, V, V) {
        (
            V::splat(2.0 * self.rho0 + f64::from(self.rho[i])),
            V::splat(f64::from(self.p_over_rho2[i])),
            V::splat(f64::from(self.cs[i].abs())),
        )
    }

    /// Whether the last [`PairData::fill`] packed `n` particles (a run that has not evaluated
    /// yet has packed none).
    pub fn holds(&self, n: usize) -> bool {
        self.pos[0].len() == n + PAD
    }

    /// (ρ_i, P_i, c_i, V_i) of particle i in every lane, absolute ρ and P from the stored
    /// ρ − ρ₀ and P/ρ²: i's side of a Riemann-solver pair ([`riemann_pair`]).
    #[inline(always)]
    fn riemann_own<V: Lanes>(&self, i: usize) -> (V, V, V, V) {
        let (_, prhoi, ci) = self.own_lanes::<V>(i);
        let rho = V::splat(self.rho0 + f64::from(self.rho[i]));
        (rho, prhoi * rho * rho, ci, V::splat(f64::from(self.vol[i])))
    }

    /// Particle i's position (m), from the stored f32 one and the origin.
    pub fn position_of(&self, i: usize) -> Vect<D> {
        Vect::<D>::from_fn(|k, _| {
            self.origin[k] + f64::from(self.pos[k][i]) + f64::from(self.pos_lo[k][i])
        })
    }

    /// Largest sound speed present (m/s), found by the last [`PairData::fill`].
    pub fn max_sound_speed(&self) -> Real {
        self.max_cs
    }
}

/// Which particles a pass wants rates for (per-level time stepping: those whose steps end
/// with it, and the boundary particles whose rates are read). A particle not wanted walks
/// only the rows of its half shell that hold a wanted one (`cells`, one bit a cell,
/// [`CellList::mark_cells`]); the sums of the particles not wanted are then partial and are
/// not rates (the caller keeps theirs).
#[derive(Debug, Clone, Copy)]
pub struct Activity<'a> {
    /// Per particle (sorted order): its rates are wanted.
    pub wanted: &'a [bool],
    /// Per cell: it holds a wanted particle.
    pub cells: &'a [u64],
}

/// Evaluates continuity, density diffusion, pressure, artificial viscosity, XSPH and thermal
/// energy for every particle (seed eqs. 6-15, 6-19, 6-21, 6-22, 6-25), writing `rates`.
///
/// Fluid particles interact with all neighbours (diffusion and XSPH with fluid ones only).
/// Boundary particles meet fluid neighbours only: continuity when `boundary_continuity`
/// (dynamic boundary particles), and the momentum bracket when they belong to a body, which
/// gives the exact reaction to the fluid-side force (the body force is Σ_b m_b acc_b).
///
/// Every pair is evaluated once, over half shells ([`half_shell`], with `sums` as its
/// scratch).
///
/// Returns the largest |a| and viscous criterion over the fluid ([`RateMaxima`]).
/// With XSPH or thermal energy on, the fluid loop also writes every particle's
/// [`ExtraRates`] into `extra` (as long as `rates`), and with variable resolution
/// (`terms.variable_h`) its [`InterfaceSum`] into `interface`; otherwise they are not touched.
#[allow(clippy::too_many_arguments)]
pub fn compute_rates<const D: usize, K: KernelShape>(
    simd: SimdPath,
    kernel: &KernelFn<K>,
    cells: &CellList<D>,
    terms: &PairTerms<D>,
    kind: &[Kind],
    pd: &PairData<D>,
    sums: &mut PairSums<D>,
    extra: &mut [ExtraRates<D>],
    interface: &mut [InterfaceSum<D>],
    activity: Option<Activity<'_>>,
) -> RateMaxima {
    if terms.xsph || terms.energy {
        assert_eq!(extra.len(), kind.len(), "one extra rate per particle");
    }
    pd.assert_loadable(kind.len(), terms, cells);
    // XSPH and thermal energy are compile-time switches of the fluid loop, so that when they
    // are off their accumulators do not occupy registers. Thermal energy without XSPH runs the
    // instance with both: XSPH's sums are then computed and not used (the integrator adds them
    // only for ε ≠ 0, so the results are the same to the bit), which costs that rare option
    // the XSPH accumulators and saves a first build a quarter of the loop's instances (issue
    // 32). Read at run time instead, thermal energy cost every run 3.5 % more instructions in
    // the pair loop (callgrind, 2D dam break).
    // Variable resolution is a third one, so that a uniform run evaluates exactly the
    // operations it did before smoothing lengths were per particle.
    macro_rules! go {
        ($x:literal, $e:literal) => {
            if terms.variable_h {
                assert_eq!(
                    interface.len(),
                    kind.len(),
                    "one interface sum per particle"
                );
                run_loop::<D, K, $x, $e, true>(
                    simd, kernel, cells, terms, kind, pd, sums, extra, interface, activity,
                )
            } else {
                run_loop::<D, K, $x, $e, false>(
                    simd,
                    kernel,
                    cells,
                    terms,
                    kind,
                    pd,
                    sums,
                    extra,
                    &mut [],
                    activity,
                )
            }
        };
    }
    match (terms.xsph, terms.energy) {
        (false, false) => go!(false, false),
        (true, false) => go!(true, false),
        (false, true) => go!(true, true),
        (true, true) => go!(true, true),
    }
}

/// Writes every fluid particle's renormalised density gradient ⟨∇ρ⟩ᴸ into `pd.grad_rho`
/// ([`density_diffusion::renormalised_gradient`]; boundary particles get zero, their entries
/// are never read: the diffusion term sums over fluid neighbours). All neighbours, fluid and
/// boundary, enter the sums, so the matrix stays well conditioned along walls. `scratch` holds
/// one gradient per particle. Runs on the portable lanes on every SIMD path, so its results do
/// not depend on the path.
pub fn density_gradients<const D: usize, K: KernelShape>(
    kernel: &KernelFn<K>,
    cells: &CellList<D>,
    terms: &PairTerms<D>,
    kind: &[Kind],
    pd: &mut PairData<D>,
    scratch: &mut Vec<Vect<D>>,
) {
    let n = kind.len();
    // This pass reads no gradients (it writes them).
    pd.assert_loadable(
        n,
        &PairTerms {
            antuono: false,
            ..*terms
        },
        cells,
    );
    scratch.resize(n, Vect::<D>::zeros());
    {
        let pd = &*pd;
        scratch
            .par_iter_mut()
            .with_min_len(128)
            .enumerate()
            .for_each(|(i, out)| {
                *out = if !kind[i].is_fluid() {
                    Vect::<D>::zeros()
                } else if terms.variable_h {
                    gradient_of::<D, K, P8, true>(i, kernel, cells, terms, pd)
                } else {
                    gradient_of::<D, K, P8, false>(i, kernel, cells, terms, pd)
                };
            });
    }
    for k in 0..D {
        let g = &mut pd.grad_rho[k];
        g.resize(n + PAD, 0.0);
        g[..n]
            .par_iter_mut()
            .zip(&scratch[..])
            .with_min_len(2048)
            .for_each(|(o, v)| *o = v[k] as f32);
        g[n..].fill(0.0);
    }
}

#[inline(always)]
fn gradient_of<const D: usize, K: KernelShape, V: Lanes, const VAR: bool>(
    i: usize,
    kernel: &KernelFn<K>,
    cells: &CellList<D>,
    t: &PairTerms<D>,
    pd: &PairData<D>,
) -> Vect<D> {
    let zero = V::splat(0.0);
    // ρ − ρ₀ (only differences enter).
    let rhoi = V::splat(f64::from(pd.rho[i]));
    let mut m = [[zero; D]; D];
    let mut g = [zero; D];
    for_each_neighbour_batch::<D, K, V, VAR, false>(
        i,
        cells.ranges(i),
        false,
        kernel,
        t,
        pd,
        #[inline(always)]
        |l| {
            let vf = l.get(&pd.vol) * l.fac;
            let dr = l.get(&pd.rho) - rhoi;
            for a in 0..D {
                let va = vf * l.dx[a];
                g[a] += dr * va;
                for b in a..D {
                    m[a][b] += va * l.dx[b];
                }
            }
        },
    );
    let mat = nalgebra::SMatrix::<Real, D, D>::from_fn(|a, b| {
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        m[a][b].sum()
    });
    let gv = Vect::<D>::from_fn(|a, _| g[a].sum());
    density_diffusion::renormalised_gradient(&mat, &gv)
}

/// The sums δ⁺-SPH's shifting reads ([`shifting::delta_plus_shift`]) for every fluid particle
/// (boundary particles get the default, and are not shifted), over all its neighbours, fluid
/// and boundary, on the packed data of the last evaluation: Σ_j [1 + R (W_ij/W(Δx))^n] ∇W V_j,
/// ∇C_i and λ_i. `dp_over_h` gives the spacing Δx = h_ij·dp/h at which W(Δx) is taken.
/// Portable lanes on every SIMD path.
#[allow(clippy::too_many_arguments)]
pub fn shifting_sums<const D: usize, K: KernelShape>(
    kernel: &KernelFn<K>,
    cells: &CellList<D>,
    terms: &PairTerms<D>,
    kind: &[Kind],
    pd: &PairData<D>,
    (r, n, dp_over_h): (Real, i32, Real),
    out: &mut Vec<ShiftSums<D>>,
) {
    out.clear();
    out.resize(kind.len(), ShiftSums::default());
    if !pd.holds(kind.len()) {
        return;
    }
    pd.assert_loadable(kind.len(), terms, cells);
    out.par_iter_mut()
        .with_min_len(128)
        .enumerate()
        .for_each(|(i, o)| {
            if kind[i].is_fluid() {
                *o = if terms.variable_h {
                    shift_sums_of::<D, K, P8, true>(i, kernel, cells, terms, pd, (r, n, dp_over_h))
                } else {
                    shift_sums_of::<D, K, P8, false>(i, kernel, cells, terms, pd, (r, n, dp_over_h))
                };
            }
        });
}

#[inline(always)]
fn shift_sums_of<const D: usize, K: KernelShape, V: Lanes, const VAR: bool>(
    i: usize,
    kernel: &KernelFn<K>,
    cells: &CellList<D>,
    t: &PairTerms<D>,
    pd: &PairData<D>,
    (r_coef, n, dp_over_h): (Real, i32, Real),
) -> ShiftSums<D> {
    let zero = V::splat(0.0);
    let one = V::splat(1.0);
    let r_coef = V::splat(r_coef);
    let dp_over_h = V::splat(dp_over_h);
    // W(Δx) of a uniform run, once.
    let w_dx_run = kernel.w_at(V::splat(t.h) * dp_over_h, V::splat(1.0 / t.h));
    let mut m = [[zero; D]; D];
    let mut sum = [zero; D];
    let mut grad = [zero; D];
    for_each_neighbour_batch::<D, K, V, VAR, false>(
        i,
        cells.ranges(i),
        false,
        kernel,
        t,
        pd,
        #[inline(always)]
        |l| {
            let vf = l.get(&pd.vol) * l.fac;
            let (w, w_dx) = if VAR {
                (
                    kernel.w_at(l.r, l.inv_h),
                    kernel.w_at(l.h * dp_over_h, l.inv_h),
                )
            } else {
                (kernel.w_unmasked(l.r), w_dx_run)
            };
            let ratio = V::select(l.m, w / w_dx, zero);
            let mut pw = ratio;
            for _ in 1..n {
                pw = pw * ratio;
            }
            let anti = one + r_coef * pw;
            for a in 0..D {
                let va = vf * l.dx[a];
                grad[a] += va;
                sum[a] += anti * va;
                for b in 0..D {
                    m[a][b] -= l.dx[b] * va;
                }
            }
        },
    );
    let mat = nalgebra::SMatrix::<Real, D, D>::from_fn(|a, b| m[a][b].sum());
    ShiftSums {
        sum: Vect::<D>::from_fn(|a, _| sum[a].sum()),
        grad_c: Vect::<D>::from_fn(|a, _| grad[a].sum()),
        lambda: shifting::smallest_eigenvalue(&mat),
    }
}

/// The viscous part of the pair loop's acceleration of every body particle, for the split of a
/// body's load into its pressure and viscous parts: a_b^visc = −Σ_f m_f Π_bf ∇_b W_bf over the
/// fluid neighbours f of b, Π_bf Monaghan's viscosity with the boundary factor (and its
/// quadratic term when β is on), or under the Riemann solver the star pressure's dissipative
/// part 2P*_d/(ρ_b ρ_f) ([`riemann::star_pressure`]), evaluated on the same packed data,
/// kernel gradients and h_ij as the pair loop's bracket P_b/ρ_b² + P_f/ρ_f² + Π_bf ([`bracket_with_viscosity`]), so
/// that m_b(a_b − a_b^visc) is the pressure part of the same force. `index` receives the body
/// particles (sorted order, ascending) and `out` their accelerations, in the same order.
/// Portable lanes on every SIMD path; the pair loop itself is not touched.
pub fn body_viscous_accelerations<const D: usize, K: KernelShape>(
    kernel: &KernelFn<K>,
    cells: &CellList<D>,
    terms: &PairTerms<D>,
    kind: &[Kind],
    pd: &PairData<D>,
    index: &mut Vec<u32>,
    out: &mut Vec<Vect<D>>,
) {
    index.clear();
    index.extend(
        kind.iter()
            .enumerate()
            .filter(|(_, k)| matches!(k, Kind::Body(_)))
            .map(|(i, _)| i as u32),
    );
    out.clear();
    out.resize(index.len(), Vect::<D>::zeros());
    let dissipation = terms.alpha != 0.0 || terms.beta != 0.0 || terms.riemann.is_some();
    if index.is_empty() || !dissipation || !pd.holds(kind.len()) {
        return;
    }
    pd.assert_loadable(kind.len(), terms, cells);
    out.par_iter_mut()
        .zip(&index[..])
        .with_min_len(64)
        .for_each(|(a, &i)| {
            *a = if terms.variable_h {
                viscous_of::<D, K, P8, true>(i as usize, kernel, cells, terms, pd)
            } else {
                viscous_of::<D, K, P8, false>(i as usize, kernel, cells, terms, pd)
            };
        });
}

/// One body particle's a^visc ([`body_viscous_accelerations`]).
#[inline(always)]
fn viscous_of<const D: usize, K: KernelShape, V: Lanes, const VAR: bool>(
    i: usize,
    kernel: &KernelFn<K>,
    cells: &CellList<D>,
    t: &PairTerms<D>,
    pd: &PairData<D>,
) -> Vect<D> {
    let (rho_base, _, ci) = pd.own_lanes::<V>(i);
    let alpha_b = V::splat(t.alpha * t.boundary_viscosity);
    let beta_b = (t.beta != 0.0).then(|| V::splat(t.beta * t.boundary_viscosity));
    let riemann_eta = t.riemann.map(V::splat);
    let own = pd.riemann_own::<V>(i);
    let rho0_g_up = V::splat(pd.rho0 * t.gravity[UP]);
    let mut acc = [V::splat(0.0); D];
    for_each_neighbour_batch::<D, K, V, VAR, false>(
        i,
        cells.fluid_ranges(i),
        true,
        kernel,
        t,
        pd,
        #[inline(always)]
        |l| {
            let rho_j = l.get(&pd.rho);
            let cj = l.get(&pd.cs).abs();
            let pi = if let Some(eta) = riemann_eta {
                let ((_, dissipative), _) = riemann_pair(l, pd, own, rho_j, cj, eta, rho0_g_up);
                dissipative
            } else {
                monaghan_pi(l, alpha_b, beta_b, rho_base + rho_j, ci + cj).0
            };
            let c = l.mass(pd) * pi * l.fac;
            for k in 0..D {
                acc[k] = l.dx[k].neg_mul_add(c, acc[k]);
            }
        },
    );
    Vect::<D>::from_fn(|k, _| acc[k].sum())
}

/// The half-shell loop's sums, struct-of-arrays in the sorted order, n + [`PAD`] entries each:
/// every pair adds its two sides here, particle i's own lanes summed at the end of its half
/// shell, the partner's j..j+W lanes with one vector load-add-store per sum. The optional sums
/// are empty unless their term is on. Then [`PairSums::finish`] turns the acceleration and
/// density sums into the rates in place, and they are the run's rates until the next pass
/// ([`PairSums::acc`], [`PairSums::drho`]): no second per-particle array of rates (24 B a
/// particle in 2D, 32 B in 3D).
#[derive(Debug, Clone)]
pub struct PairSums<const D: usize> {
    /// Particles the sums are for (0 before the first pass).
    n: usize,
    acc: [Staggered; D],
    drho: Staggered,
    du: Staggered,
    xsph: [Staggered; D],
    csum: Staggered,
    grad_c: [Staggered; D],
    mixed: Staggered,
    /// The slabs of the last pass ([`CellList::slabs`]).
    slabs: Vec<(usize, usize)>,
}

impl<const D: usize> Default for PairSums<D> {
    fn default() -> Self {
        // Colours 18..30, after the pair data's.
        let from = |c: u8| std::array::from_fn(|k| Staggered::new(c + k as u8));
        Self {
            n: 0,
            acc: from(18),
            drho: Staggered::new(21),
            du: Staggered::new(22),
            xsph: from(23),
            csum: Staggered::new(26),
            grad_c: from(27),
            mixed: Staggered::new(30),
            slabs: Vec::new(),
        }
    }
}

/// Raw views of [`PairSums`] for the threads of one colour of slabs.
#[derive(Clone, Copy)]
struct SumPtrs<const D: usize> {
    acc: [*mut f32; D],
    drho: *mut f32,
    du: *mut f32,
    xsph: [*mut f32; D],
    csum: *mut f32,
    grad_c: [*mut f32; D],
    mixed: *mut f32,
}

// SAFETY: the pointers are only written through by the half-shell loop, whose colouring of
// slabs ([`CellList::slabs`]) gives every entry one writer at a time.
unsafe impl<const D: usize> Send for SumPtrs<D> {}
unsafe impl<const D: usize> Sync for SumPtrs<D> {}

impl<const D: usize> SumPtrs<D> {
    /// Particle i's sums made its rates (see [`PairSums::finish`]); returns |a|² for a fluid
    /// particle, else 0.
    ///
    /// # Safety
    /// i is a particle of the arrays, and no other thread accesses its entries meanwhile.
    #[inline(always)]
    unsafe fn finish_rate(&self, i: usize, kind: Kind, t: &PairTerms<D>) -> Real {
        unsafe {
            let drho = self.drho.add(i);
            match kind {
                Kind::Fluid => {
                    let mut a2 = 0.0;
                    for k in 0..D {
                        let a = self.acc[k].add(i);
                        *a = (f64::from(*a) + t.gravity[k]) as f32;
                        a2 += f64::from(*a) * f64::from(*a);
                    }
                    return a2;
                }
                Kind::Wall => {
                    for k in 0..D {
                        *self.acc[k].add(i) = 0.0;
                    }
                }
                Kind::Body(_) => {}
            }
            if !t.boundary_continuity {
                *drho = 0.0;
            }
            0.0
        }
    }
}

impl<const D: usize> SumPtrs<D> {
    /// Copies particle i's acceleration and dρ/dt from `src`; returns |a|².
    ///
    /// # Safety
    /// i is a particle of both, and no other thread accesses its entries of `self` meanwhile.
    #[inline(always)]
    unsafe fn copy_rate(&self, src: &SumPtrs<D>, i: usize) -> Real {
        unsafe {
            *self.drho.add(i) = *src.drho.add(i);
            let mut a2 = 0.0;
            for k in 0..D {
                let a = *src.acc[k].add(i);
                *self.acc[k].add(i) = a;
                a2 += f64::from(a) * f64::from(a);
            }
            a2
        }
    }

    /// Pointers into `sums` for reading only (the arrays are not written through them).
    fn of(sums: &PairSums<D>) -> Self {
        let p = |v: &Staggered| v.as_ptr() as *mut f32;
        SumPtrs {
            acc: std::array::from_fn(|k| p(&sums.acc[k])),
            drho: p(&sums.drho),
            du: p(&sums.du),
            xsph: std::array::from_fn(|k| p(&sums.xsph[k])),
            csum: p(&sums.csum),
            grad_c: std::array::from_fn(|k| p(&sums.grad_c[k])),
            mixed: p(&sums.mixed),
        }
    }
}

impl<const D: usize> PairSums<D> {
    /// Zeroes the sums a pass with these switches writes, for `n` particles plus padding;
    /// the others are freed.
    fn reset(&mut self, n: usize, xsph: bool, energy: bool, var: bool) {
        self.n = n;
        let len = n + PAD;
        let zero = |v: &mut Staggered, used: bool| {
            if used {
                v.clear();
                v.resize(len, 0.0);
            } else {
                v.free();
            }
        };
        for k in 0..D {
            zero(&mut self.acc[k], true);
            zero(&mut self.xsph[k], xsph);
            zero(&mut self.grad_c[k], var);
        }
        zero(&mut self.drho, true);
        zero(&mut self.du, energy);
        zero(&mut self.csum, var);
        zero(&mut self.mixed, var);
    }

    fn ptrs(&mut self) -> SumPtrs<D> {
        let p = |v: &mut Staggered| v.as_mut_ptr();
        SumPtrs {
            acc: std::array::from_fn(|k| self.acc[k].as_mut_ptr()),
            drho: p(&mut self.drho),
            du: p(&mut self.du),
            xsph: std::array::from_fn(|k| self.xsph[k].as_mut_ptr()),
            csum: p(&mut self.csum),
            grad_c: std::array::from_fn(|k| self.grad_c[k].as_mut_ptr()),
            mixed: p(&mut self.mixed),
        }
    }

    /// Particles whose rates the sums hold: those of the last pass, or 0 before the first.
    pub fn len(&self) -> usize {
        self.n
    }

    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Particle i's dv/dt after the last pass (m/s², as [`Rates::acc`]).
    #[inline(always)]
    pub fn acc(&self, i: usize) -> Vect<D> {
        Vect::<D>::from_fn(|k, _| f64::from(self.acc[k][i]))
    }

    /// [`PairSums::acc`], or zero for a particle without rates yet (before the first pass,
    /// or split off since without them).
    #[inline(always)]
    pub fn acc_or_zero(&self, i: usize) -> Vect<D> {
        if i < self.n {
            self.acc(i)
        } else {
            Vect::<D>::zeros()
        }
    }

    /// Particle i's dρ/dt after the last pass (kg/m³/s, as [`Rates::drho`]).
    #[inline(always)]
    pub fn drho(&self, i: usize) -> Real {
        f64::from(self.drho[i])
    }

    /// Particle i's rates after the last pass.
    #[inline(always)]
    pub fn rates(&self, i: usize) -> Rates<D> {
        Rates {
            acc: self.acc(i),
            drho: self.drho(i),
        }
    }

    /// Particle i's acceleration and dρ/dt as the sums hold them (f32), to move them between
    /// processes unchanged.
    pub fn rate_f32(&self, i: usize) -> ([f32; D], f32) {
        (std::array::from_fn(|k| self.acc[k][i]), self.drho[i])
    }

    /// Sets particle i's rates (from [`PairSums::rate_f32`]).
    pub fn set_rate(&mut self, i: usize, (a, d): ([f32; D], f32)) {
        for k in 0..D {
            self.acc[k][i] = a[k];
        }
        self.drho[i] = d;
    }

    /// Sums holding exactly these rates (from [`PairSums::rate_f32`]) for `acc.len()`
    /// particles; the other sums are cleared.
    pub fn set_rates(&mut self, acc: &[[f32; D]], drho: &[f32]) {
        let (xsph, energy, var) = (
            !self.xsph[0].is_empty(),
            !self.du.is_empty(),
            !self.csum.is_empty(),
        );
        self.reset(acc.len(), xsph, energy, var);
        for (i, (a, &d)) in acc.iter().zip(drho).enumerate() {
            for k in 0..D {
                self.acc[k][i] = a[k];
            }
            self.drho[i] = d;
        }
    }

    /// Appends a copy of particle m's rates as particle `len()` (a daughter of refinement
    /// takes her mother's, which the leapfrog's next kick reads); the padding moves along.
    pub fn push_copy(&mut self, m: usize) {
        let n = self.n;
        assert!(m < n, "particle {m} has no rates (of {n})");
        for v in self.acc.iter_mut().chain([&mut self.drho]) {
            let r = v[m];
            v.truncate(n);
            v.push(r);
            v.resize(n + 1 + PAD, 0.0);
        }
        self.n = n + 1;
    }

    /// Sums holding the given rates (unit tests of the integrator).
    #[cfg(test)]
    pub(crate) fn with_rates(acc: &[Vect<D>], drho: &[Real]) -> Self {
        let mut s = Self::default();
        s.reset(acc.len(), false, false, false);
        for (i, (a, &d)) in acc.iter().zip(drho).enumerate() {
            for k in 0..D {
                s.acc[k][i] = a[k] as f32;
            }
            s.drho[i] = d as f32;
        }
        s
    }

    /// Per-level time stepping: particle i's acceleration and dρ/dt from `fresh` (the last
    /// pass's) where `taken(i)` gives its bin; the others keep theirs (their last
    /// evaluation's, which their steps still run on). Both hold the same particles. Returns
    /// the largest |a|² over each bin's fluid particles taken (one pass over the arrays).
    pub fn take_rates_from(
        &mut self,
        fresh: &PairSums<D>,
        kind: &[Kind],
        taken: impl Fn(usize) -> Option<usize> + Sync,
    ) -> [Real; BINS] {
        const CHUNK: usize = 2048;
        assert_eq!(self.n, fresh.n, "rates of the same particles");
        let n = self.n;
        let (src, dst) = (SumPtrs::of(fresh), self.ptrs());
        (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| {
                let mut m: [Real; BINS] = [0.0; BINS];
                for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
                    let Some(b) = taken(i) else { continue };
                    // SAFETY: i < n ≤ both arrays' lengths; the chunks are disjoint, so every
                    // entry of `dst` has one writer, and `src` is only read.
                    let a2 = unsafe { dst.copy_rate(&src, i) };
                    if kind[i].is_fluid() {
                        m[b] = m[b].max(a2);
                    }
                }
                m
            })
            .reduce(
                || [0.0 as Real; BINS],
                |a, b| std::array::from_fn(|k| a[k].max(b[k])),
            )
    }

    /// The rate arrays without their padding, to reorder them with a cell sort's permutation.
    pub fn rate_arrays_mut(&mut self) -> impl Iterator<Item = &mut [f32]> {
        let n = self.n;
        self.acc
            .iter_mut()
            .chain([&mut self.drho])
            .map(move |v| &mut v[..n])
    }

    /// Heap bytes held (capacities).
    pub fn heap_bytes(&self) -> usize {
        let b = Staggered::heap_bytes;
        self.acc
            .iter()
            .chain(&self.xsph)
            .chain(&self.grad_c)
            .chain([&self.drho, &self.du, &self.csum, &self.mixed])
            .map(b)
            .sum::<usize>()
            + self.slabs.capacity() * std::mem::size_of::<(usize, usize)>()
    }
}

/// `p[j..j + W] += v` when `full`, else only the first n lanes (the rest are not touched).
/// A full store adds zeros on lanes past the range: it keeps the store a whole vector, which
/// the next particle's load of the same lanes can take from the store buffer (a masked store
/// cannot be forwarded).
///
/// # Safety
/// `p` is one of [`SumPtrs`]' arrays, `j + W ≤ n_particles + PAD`, and no other thread
/// accesses `p[j..j + W]` (`full`) or `p[j..j + n]` meanwhile (the colouring).
#[inline(always)]
unsafe fn add_lanes<V: Lanes>(p: *mut f32, j: usize, (full, n): (bool, usize), v: V) {
    unsafe {
        let q = p.add(j);
        let s = V::load_ptr(q) + v;
        if full {
            s.store_ptr(q);
        } else {
            s.store_first_ptr(q, n);
        }
    }
}

/// `p[i] += s`: particle i's own lanes, summed in f64 ([`Lanes::sum`]), added to what its
/// partners put there, in f64, and rounded once.
///
/// # Safety
/// As [`add_lanes`] for entry i.
#[inline(always)]
unsafe fn add_own(p: *mut f32, i: usize, s: f64) {
    unsafe {
        let q = p.add(i);
        *q = (f64::from(*q) + s) as f32;
    }
}

/// `p[j..j + n] = max(p[j..j + n], v)`, as [`add_lanes`].
#[inline(always)]
unsafe fn max_lanes<V: Lanes>(p: *mut f32, j: usize, (full, n): (bool, usize), v: V) {
    unsafe {
        let q = p.add(j);
        let s = V::load_ptr(q).max(v);
        if full {
            s.store_ptr(q);
        } else {
            s.store_first_ptr(q, n);
        }
    }
}

/// The loop over particles on one SIMD path: the slabs of the particle order in two colours
/// (even slabs at the same time, then the odd ones, [`CellList::slabs`]), every particle of a
/// slab in order adding both sides of the pairs of its half shell ([`half_shell`]) into
/// `sums`. Every entry of the sums is therefore added to in an order fixed by the grid alone,
/// whatever the number of threads. Then [`PairSums::finish`] writes the rates.
#[allow(clippy::too_many_arguments)]
fn run_loop<
    const D: usize,
    K: KernelShape,
    const XSPH: bool,
    const ENERGY: bool,
    const VAR: bool,
>(
    simd: SimdPath,
    kernel: &KernelFn<K>,
    cells: &CellList<D>,
    terms: &PairTerms<D>,
    kind: &[Kind],
    pd: &PairData<D>,
    sums: &mut PairSums<D>,
    extra: &mut [ExtraRates<D>],
    interface: &mut [InterfaceSum<D>],
    activity: Option<Activity<'_>>,
) -> RateMaxima {
    let n = kind.len();
    sums.reset(n, XSPH, ENERGY, VAR);
    let mut slabs = std::mem::take(&mut sums.slabs);
    cells.slabs(&mut slabs);
    let out = sums.ptrs();
    // A boundary particle's half shell takes XSPH = false whatever the run's: XSPH is a
    // fluid-fluid term (`XSPH && FLUID` in [`half_shell`]), so the instance is the same code,
    // and not compiling it twice takes a quarter of the pair loop's instances out of a build.
    let portable = |fluid: bool, i: usize, limit: usize, idle: Option<&[u64]>| {
        if fluid {
            half_shell::<D, K, P8, XSPH, ENERGY, VAR, true>(
                i, limit, idle, kernel, cells, terms, pd, out,
            )
        } else {
            half_shell::<D, K, P8, false, ENERGY, VAR, false>(
                i, limit, idle, kernel, cells, terms, pd, out,
            )
        }
    };
    let one = |i: usize, limit: usize| {
        let fluid = kind[i].is_fluid();
        // A particle whose rates are not wanted meets only the partners whose are.
        let idle = activity.filter(|a| !a.wanted[i]).map(|a| a.cells);
        // ... and none, most of them, away from the wanted ones: nothing to walk.
        if idle.is_some()
            && cells
                .forward_ranges_marked(i, !fluid, idle)
                .next()
                .is_none()
        {
            return 0.0;
        }
        // A kernel without vector instances (`KernelShape::VECTOR_PATHS`) takes the portable
        // lanes whatever the path. The condition is a constant of the instance, so the vector
        // arms below are not compiled for it.
        if !K::VECTOR_PATHS {
            return portable(fluid, i, limit, idle);
        }
        match simd {
            SimdPath::Portable => portable(fluid, i, limit, idle),
            // SAFETY: a SimdPath other than Portable exists only where `available()` said the
            // CPU has it (SimdPath::parse / detect).
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx2 => unsafe {
                entry::avx2::<D, K, XSPH, ENERGY, VAR>(
                    fluid, i, limit, idle, kernel, cells, terms, pd, out,
                )
            },
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx512 => unsafe {
                entry::avx512::<D, K, XSPH, ENERGY, VAR>(
                    fluid, i, limit, idle, kernel, cells, terms, pd, out,
                )
            },
            #[cfg(not(target_arch = "x86_64"))]
            _ => unreachable!("only the portable path exists off x86-64"),
        }
    };
    // A slab's particles may write whole vectors up to the end of the next slab (the last
    // slab: into the padding), which no thread of the same colour touches.
    // The viscous criterion's maximum is reduced here (max is exact, so in any order).
    let slabs_ref = &slabs;
    let mut visc_dt: Real = 0.0;
    for colour in 0..2 {
        let largest = (0..slabs.len().saturating_sub(colour).div_ceil(2))
            .into_par_iter()
            .map(|q| {
                let k = 2 * q + colour;
                let (s, e) = slabs_ref[k];
                let limit = slabs_ref.get(k + 1).map_or(n + PAD, |next| next.1);
                (s..e).map(|i| one(i, limit)).fold(0.0, Real::max)
            })
            .reduce(|| 0.0, Real::max);
        visc_dt = visc_dt.max(largest);
    }
    sums.slabs = slabs;
    let acc = sums.finish::<K, XSPH, ENERGY, VAR>(kernel, terms, kind, pd, extra, interface);
    RateMaxima { acc, visc_dt }
}

impl<const D: usize> PairSums<D> {
    /// The rates from the sums, in place: gravity added to the fluid's accelerations; a wall
    /// particle keeps only dρ/dt, and only when the wall model evolves its density; a body
    /// particle its acceleration (the fluid's force over its mass) and that dρ/dt. Returns the
    /// largest |a| over the fluid. The extra rates and interface sums are written out, the
    /// latter with the particle's own kernel value.
    #[allow(clippy::too_many_arguments)]
    fn finish<K: KernelShape, const XSPH: bool, const ENERGY: bool, const VAR: bool>(
        &mut self,
        kernel: &KernelFn<K>,
        t: &PairTerms<D>,
        kind: &[Kind],
        pd: &PairData<D>,
        extra: &mut [ExtraRates<D>],
        interface: &mut [InterfaceSum<D>],
    ) -> Real {
        const CHUNK: usize = 2048;
        let n = kind.len();
        let out = self.ptrs();
        let acc2 = (0..n.div_ceil(CHUNK))
            .into_par_iter()
            .map(|c| {
                (c * CHUNK..((c + 1) * CHUNK).min(n))
                    // SAFETY: i < n ≤ the arrays' length; the chunks are disjoint, so every
                    // entry has one writer, and nothing else reads the sums meanwhile.
                    .map(|i| unsafe { out.finish_rate(i, kind[i], t) })
                    .fold(0.0, Real::max)
            })
            .reduce(|| 0.0, Real::max);
        if XSPH || ENERGY {
            extra
                .par_iter_mut()
                .enumerate()
                .with_min_len(2048)
                .for_each(|(i, e)| {
                    *e = if kind[i].is_fluid() {
                        ExtraRates {
                            du: if ENERGY { f64::from(self.du[i]) } else { 0.0 },
                            xsph: if XSPH {
                                Vect::<D>::from_fn(|k, _| f64::from(self.xsph[k][i]))
                            } else {
                                Vect::<D>::zeros()
                            },
                        }
                    } else {
                        ExtraRates::default()
                    }
                });
        }
        if VAR {
            interface
                .par_iter_mut()
                .enumerate()
                .with_min_len(2048)
                .for_each(|(i, c)| {
                    *c = if kind[i].is_fluid() {
                        InterfaceSum {
                            grad_c: Vect::<D>::from_fn(|k, _| f64::from(self.grad_c[k][i])),
                            kernel_sum: f64::from(self.csum[i])
                                + f64::from(pd.vol[i]) * kernel.w_at(0.0, 1.0 / f64::from(pd.h[i])),
                            mixed: self.mixed[i] > 0.0,
                        }
                    } else {
                        InterfaceSum::default()
                    }
                });
        }
        acc2.sqrt()
    }
}

/// The `#[target_feature]` entry points: [`half_shell`] compiled with each path's
/// instruction set (everything it calls is `#[inline(always)]`).
#[cfg(target_arch = "x86_64")]
mod entry {
    use super::*;
    use crate::sph::lanes::{Avx2x8, Avx512x16};

    #[target_feature(enable = "avx2")]
    pub(super) fn avx2<
        const D: usize,
        K: KernelShape,
        const XSPH: bool,
        const ENERGY: bool,
        const VAR: bool,
    >(
        fluid: bool,
        i: usize,
        limit: usize,
        idle: Option<&[u64]>,
        kernel: &KernelFn<K>,
        cells: &CellList<D>,
        terms: &PairTerms<D>,
        pd: &PairData<D>,
        out: SumPtrs<D>,
    ) -> Real {
        if fluid {
            half_shell::<D, K, Avx2x8, XSPH, ENERGY, VAR, true>(
                i, limit, idle, kernel, cells, terms, pd, out,
            )
        } else {
            half_shell::<D, K, Avx2x8, false, ENERGY, VAR, false>(
                i, limit, idle, kernel, cells, terms, pd, out,
            )
        }
    }

    #[target_feature(enable = "avx512f,avx2,fma")]
    pub(super) fn avx512<
        const D: usize,
        K: KernelShape,
        const XSPH: bool,
        const ENERGY: bool,
        const VAR: bool,
    >(
        fluid: bool,
        i: usize,
        limit: usize,
        idle: Option<&[u64]>,
        kernel: &KernelFn<K>,
        cells: &CellList<D>,
        terms: &PairTerms<D>,
        pd: &PairData<D>,
        out: SumPtrs<D>,
    ) -> Real {
        if fluid {
            half_shell::<D, K, Avx512x16, XSPH, ENERGY, VAR, true>(
                i, limit, idle, kernel, cells, terms, pd, out,
            )
        } else {
            half_shell::<D, K, Avx512x16, false, ENERGY, VAR, false>(
                i, limit, idle, kernel, cells, terms, pd, out,
            )
        }
    }
}
/// W candidates j..j+W of particle i, with what every term needs: the mask of lanes that are
/// neighbours, r_ij, |r_ij|, the kernel gradient factor F (∇_i W_ij = F r_ij, zero on masked
/// lanes), v_ij and v_ij·r_ij, and the pair's smoothing length h_ij with 1/h_ij and
/// η² = 0.01 h_ij² (the run's h in a uniform run).
struct Batch<const D: usize, V: Lanes> {
    j: usize,
    /// Lanes before the end of the range (at most W): the lanes a partner's sum may write.
    n: usize,
    m: V::Mask,
    h: V,
    inv_h: V,
    eta2: V,
    dx: [V; D],
    r2: V,
    r: V,
    fac: V,
    dv: [V; D],
    vdotr: V,
}

impl<const D: usize, V: Lanes> Batch<D, V> {
    /// `a` at the batch's candidates j..j+W; `a` is one of the [`PairData`] arrays.
    #[inline(always)]
    fn get(&self, a: &[f32]) -> V {
        // SAFETY: batches exist only inside `compute_rates` and `density_gradients`, which
        // have asserted (`PairData::assert_loadable`) that every array they read holds n + PAD
        // entries, with j < n a particle and PAD ≥ W.
        unsafe { V::load(a, self.j) }
    }

    /// The lanes whose candidate is a fluid particle (not boundary or padding) and the
    /// candidates' sound speeds, from the signed speeds of [`PairData::cs`].
    #[inline(always)]
    fn fluid_and_cs(&self, pd: &PairData<D>) -> (V::Mask, V) {
        let cs = self.get(&pd.cs);
        (cs.gt(V::splat(0.0)), cs.abs())
    }

    /// The candidates' masses: the one mass splatted, or the array's lanes. (Padding lanes
    /// then carry a mass, but every term they enter is masked through F or W.)
    #[inline(always)]
    fn mass(&self, pd: &PairData<D>) -> V {
        match pd.uniform_mass {
            Some(m) => V::splat(m),
            None => self.get(&pd.mass),
        }
    }
}

/// Lanes j..j+W that are neighbours of a particle at squared distance `r2`: inside the support,
/// not the particle itself (r2 = 0; coincident particles have no direction), before `end`.
#[inline(always)]
fn neighbour_mask<V: Lanes>(r2: V, support2: V, j: usize, end: usize) -> V::Mask {
    let inside = V::mask_and(r2.lt(support2), r2.gt(V::splat(0.0)));
    V::mask_and(inside, V::index_mask(j, 0, end))
}

/// [`neighbour_mask`] in a half shell: also only the lanes after particle `i` (the own row
/// starts at the own cell's first particle, so that every particle of a cell loads the same
/// lanes of the partners' sums as the one before).
#[inline(always)]
fn half_shell_mask<V: Lanes>(r2: V, support2: V, j: usize, i: usize, end: usize) -> V::Mask {
    let inside = V::mask_and(r2.lt(support2), r2.gt(V::splat(0.0)));
    V::mask_and(inside, V::index_mask(j, i + 1, end))
}

/// The one walk over a particle's neighbours that both sides of the pair loop use: candidates
/// `W` at a time from `ranges`, `f` called for every batch with at least one neighbour.
/// `fluid_only` also masks out boundary candidates. `VAR`: every pair at its own h_ij.
///
/// (Evaluating the terms only on neighbours, gathered by index from a queue filled by the
/// distance test, was tried: a third of the lanes is then wasted instead of half or more, but
/// on this loop's eleven arrays the gathers and the queue's store-to-load forwarding cost more
/// than the lanes saved, 7.6 against 4.8 s on the 2D dam break.)
#[inline(always)]
fn for_each_neighbour_batch<
    const D: usize,
    K: KernelShape,
    V: Lanes,
    const VAR: bool,
    const HALF: bool,
>(
    i: usize,
    ranges: impl Iterator<Item = (usize, usize)>,
    fluid_only: bool,
    kernel: &KernelFn<K>,
    t: &PairTerms<D>,
    pd: &PairData<D>,
    mut f: impl FnMut(&Batch<D, V>),
) {
    let xi: [V; D] = std::array::from_fn(|k| V::splat(f64::from(pd.pos[k][i])));
    let xi_lo: [V; D] = std::array::from_fn(|k| V::splat(f64::from(pd.pos_lo[k][i])));
    let vi: [V; D] = std::array::from_fn(|k| V::splat(f64::from(pd.vel[k][i])));
    let zero = V::splat(0.0);
    let (h_run, inv_h_run, eta2_run) = (V::splat(t.h), V::splat(1.0 / t.h), V::splat(t.eta2));
    let support2_run = V::splat(kernel.support2);
    let hi = if VAR {
        V::splat(f64::from(pd.h[i]))
    } else {
        h_run
    };
    for (s, e) in ranges {
        let mut j = s;
        while j < e {
            // SAFETY for the loads here: as in `Batch::get` (j < e ≤ n, arrays of n + PAD).
            let dx: [V; D] = std::array::from_fn(|k| {
                (xi[k] - unsafe { V::load(&pd.pos[k], j) })
                    + (xi_lo[k] - unsafe { V::load(&pd.pos_lo[k], j) })
            });
            let r2 = dot(&dx, &dx);
            let (h, support2) = if VAR {
                let h = pair_h(hi, unsafe { V::load(&pd.h, j) });
                (h, V::splat(t.kappa2) * h * h)
            } else {
                (h_run, support2_run)
            };
            let mut m = if HALF {
                half_shell_mask(r2, support2, j, i, e)
            } else {
                neighbour_mask(r2, support2, j, e)
            };
            if fluid_only {
                m = V::mask_and(m, unsafe { V::load(&pd.cs, j) }.gt(zero));
            }
            if V::mask_any(m) {
                let r = r2.sqrt();
                let (inv_h, eta2, fac) = if VAR {
                    let inv_h = V::splat(1.0) / h;
                    let fac = kernel.grad_factor_at(r, inv_h);
                    (inv_h, V::splat(0.01) * h * h, fac)
                } else {
                    (inv_h_run, eta2_run, kernel.grad_factor_unmasked(r))
                };
                let fac = V::select(m, fac, zero);
                let dv: [V; D] = std::array::from_fn(|k| vi[k] - unsafe { V::load(&pd.vel[k], j) });
                let vdotr = dot(&dv, &dx);
                f(&Batch {
                    j,
                    n: (e - j).min(V::W),
                    m,
                    h,
                    inv_h,
                    eta2,
                    dx,
                    r2,
                    r,
                    fac,
                    dv,
                    vdotr,
                });
            }
            j += V::W;
        }
    }
}

/// The momentum bracket of a pair with Monaghan's viscosity, P_i/ρ_i² + P_j/ρ_j² + Π_ij
/// (seed eqs. 6-19, 6-21; with `beta_ij`, Π_ij's quadratic term too), and 1/(r² + η²) for
/// the other velocity terms. `rho_sum` is ρ_i + ρ_j.
#[inline(always)]
fn bracket_with_viscosity<const D: usize, V: Lanes>(
    l: &Batch<D, V>,
    pd: &PairData<D>,
    alpha_ij: V,
    beta_ij: Option<V>,
    rho_sum: V,
    (prhoi, ci): (V, V),
    cj: V,
) -> (V, V) {
    let (pi_ij, inv) = monaghan_pi(l, alpha_ij, beta_ij, rho_sum, ci + cj);
    (
        momentum::pressure_bracket(prhoi, l.get(&pd.p_over_rho2)) + pi_ij,
        viscosity::inv_r2_eta2(inv, rho_sum),
    )
}

/// Monaghan's Π_ij of a pair (α's linear term, and β's quadratic one when on) and the pair's
/// one division 1/((r² + η²)(ρ_i + ρ_j)), from ρ_i + ρ_j and c_i + c_j: what the pair loop's
/// bracket adds ([`bracket_with_viscosity`]) and the split of a body's load counts as viscous
/// ([`body_viscous_accelerations`]).
#[inline(always)]
fn monaghan_pi<const D: usize, V: Lanes>(
    l: &Batch<D, V>,
    alpha_ij: V,
    beta_ij: Option<V>,
    rho_sum: V,
    c_sum: V,
) -> (V, V) {
    let inv = viscosity::inv_denominator(l.r2 + l.eta2, rho_sum);
    let mut pi_ij = viscosity::artificial_viscosity(alpha_ij, l.h, l.vdotr, inv, c_sum);
    if let Some(beta) = beta_ij {
        pi_ij += viscosity::quadratic_viscosity(beta, l.h, l.vdotr, inv, rho_sum);
    }
    (pi_ij, inv)
}

/// A pair under Riemann-solver SPH ([`riemann`]): the momentum bracket 2P*/(ρ_i ρ_j) as its
/// central and dissipative parts (the dissipative one is what the split of a body's load counts
/// as viscous) and the continuity of both sides, from i's (ρ_i, P_i, c_i, V_i)
/// ([`PairData::riemann_own`]) and the partner's ρ_j − ρ₀ and c_j.
/// The limiter's c̄ is the impedance-weighted (Z_i + Z_j)/(ρ_i + ρ_j), which is the mean of
/// c_i and c_j to second order in their difference and needs no division of its own; the
/// pair's one division gives 1/(Z_i + Z_j), 1/(ρ_i ρ_j) and 1/|r_ij|.
#[inline(always)]
fn riemann_pair<const D: usize, V: Lanes>(
    l: &Batch<D, V>,
    pd: &PairData<D>,
    (rho_i, p_i, c_i, vol_i): (V, V, V, V),
    rho_j_rel: V,
    c_j: V,
    eta: V,
    rho0_g_up: V,
) -> ((V, V), (V, V)) {
    let rho_j = rho_j_rel + V::splat(pd.rho0);
    let p_j = l.get(&pd.p_over_rho2) * rho_j * rho_j;
    let (z_i, z_j) = (rho_i * c_i, rho_j * c_j);
    let z_sum = z_i + z_j;
    let rr = rho_i * rho_j;
    // Masked lanes may have r = 0; their terms are zeroed through F.
    let r = l.r + V::splat(1e-30);
    let inv = V::splat(1.0) / (z_sum * rr * r);
    let inv_z = inv * rr * r;
    let inv_rr = inv * z_sum * r;
    let closing = -(l.vdotr * inv * z_sum * rr);
    let (central, dissipative) = riemann::star_pressure(
        (p_i, z_i),
        (p_j, z_j),
        inv_z,
        closing,
        eta * (rho_i + rho_j) * inv_z,
    );
    let dynamic_jump = p_i - p_j - rho0_g_up * l.dx[UP];
    let jump_r = riemann::star_velocity_jump_r((z_i, z_j), inv_z, l.vdotr, dynamic_jump, l.r);
    let drho = riemann::continuity(
        (rho_i, vol_i),
        (rho_j, l.get(&pd.vol)),
        l.fac,
        l.vdotr,
        jump_r,
    );
    (
        (
            riemann::bracket(central, inv_rr),
            riemann::bracket(dissipative, inv_rr),
        ),
        drho,
    )
}

/// Both sides of every pair in particle i's half shell ([`CellList::forward_ranges`]), added
/// into `out`: i's own sums over its lanes at the end, each partner's at once (j..j+W).
///
/// `FLUID`: i is a fluid particle and meets every candidate; a boundary particle meets fluid
/// candidates only (boundary–boundary pairs have no term). Per pair (seed eqs. 6-15, 6-19,
/// 6-21, 6-22, 6-25), with r_ij = −r_ji, v_ij·r_ij and F_ij the same from both sides:
/// - continuity m_j F v_ij·r_ij to i and m_i F v_ij·r_ij to j;
/// - the momentum bracket B_ij (pressure and Monaghan viscosity, α times the boundary factor
///   when either is a boundary particle): −m_j B_ij F r_ij to i and +m_i B_ij F r_ij to j,
///   so the force on a body is exactly the negated fluid side (action equals reaction);
/// - density diffusion between fluid particles, D_ij V_j to i and −D_ij V_i to j (the
///   term is odd in the pair: ψ_ji = −ψ_ij and the Antuono gradient sum flips with r_ij);
/// - thermal energy ½ m B_ij F v_ij·r_ij to both; XSPH (m/ρ̄) v_ji W to i, (m/ρ̄) v_ij W to j;
/// - with `VAR` the interface sums V W, ±V F r_ij and the level or h difference.
///
/// What a particle's kind does not use (a wall's acceleration, a boundary particle's
/// diffusion) is dropped afterwards by [`PairSums::finish`].
#[inline(always)]
fn half_shell<
    const D: usize,
    K: KernelShape,
    V: Lanes,
    const XSPH: bool,
    const ENERGY: bool,
    const VAR: bool,
    const FLUID: bool,
>(
    i: usize,
    limit: usize,
    idle: Option<&[u64]>,
    kernel: &KernelFn<K>,
    cells: &CellList<D>,
    t: &PairTerms<D>,
    pd: &PairData<D>,
    out: SumPtrs<D>,
) -> Real {
    let (rho_base, prhoi, ci) = pd.own_lanes::<V>(i);
    // ρ_i − ρ₀: the density differences are of the stored ρ − ρ₀.
    let rhoi = V::splat(f64::from(pd.rho[i]));
    let (mi, voli) = (V::splat(pd.mass_of(i)), V::splat(f64::from(pd.vol[i])));
    // The Fourtakas term's ρ^H_j − ρ^H_i: from the series about particle i and δ = −k·r_ij,
    // or from the particles' ρ^H.
    let series = t.hydrostatic.map(|s| {
        let xi = s.x_at(&pd.position_of(i));
        (V::splat(-s.k_up()), s.coefficients(xi).map(V::splat))
    });
    let rhohi = V::splat(if t.fourtakas && series.is_none() {
        f64::from(pd.rho_h[i])
    } else {
        0.0
    });
    let grad_i: [V; D] = std::array::from_fn(|k| {
        V::splat(if t.antuono {
            f64::from(pd.grad_rho[k][i])
        } else {
            0.0
        })
    });
    let alpha = V::splat(t.alpha);
    let alpha_b = V::splat(t.alpha * t.boundary_viscosity);
    // β as α: times the boundary factor when either particle is a boundary one; None when off.
    let betas =
        (t.beta != 0.0).then(|| (V::splat(t.beta), V::splat(t.beta * t.boundary_viscosity)));
    // Riemann-solver SPH: η, i's absolute density and pressure, and ρ₀ g_up for the
    // hydrostatic part of the pressure jump.
    let riemann_eta = t.riemann.map(V::splat);
    let riemann_i = pd.riemann_own::<V>(i);
    let rho0_g_up = V::splat(pd.rho0 * t.gravity[UP]);
    let tdhc_run = V::splat(t.two_delta_h_c0);
    let tdc = V::splat(t.two_delta_c0);
    let diffusion = FLUID && t.two_delta_h_c0 != 0.0;
    let zero = V::splat(0.0);
    let one = V::splat(1.0);
    let half = V::splat(0.5);
    let mut acc = [zero; D];
    let mut xs = [zero; D];
    let (mut drho, mut du, mut vmax) = (zero, zero, zero);
    // Interface sums (VAR only): C_i, ∇C_i, and the largest level or h difference seen.
    let (mut csum, mut gc, mut mixed) = (zero, [zero; D], zero);
    let (hi, leveli) = if VAR {
        (
            V::splat(f64::from(pd.h[i])),
            V::splat(f64::from(pd.level[i])),
        )
    } else {
        (zero, zero)
    };
    let ranges = cells.forward_ranges_marked(i, !FLUID, idle);
    for_each_neighbour_batch::<D, K, V, VAR, true>(
        i,
        ranges,
        !FLUID,
        kernel,
        t,
        pd,
        #[inline(always)]
        |l| {
            let j = l.j;
            let n = (j + V::W <= limit, l.n);
            let vdg = l.fac * l.vdotr;
            // ρ_j − ρ₀, and ρ_i + ρ_j from it.
            let (mj, rhoj) = (l.mass(pd), l.get(&pd.rho));
            let rho_sum = rho_base + rhoj;
            let (fluid_j, cj) = l.fluid_and_cs(pd);
            let (bracket, inv_r2e, mut drho_j) = if let Some(eta) = riemann_eta {
                let ((central, dissipative), (di, dj)) =
                    riemann_pair(l, pd, riemann_i, rhoj, cj, eta, rho0_g_up);
                drho += di;
                (central + dissipative, zero, dj)
            } else {
                drho += continuity::continuity(mj, vdg);
                // α, times the boundary factor when either particle is a boundary one.
                let alpha_ij = if FLUID {
                    V::select(fluid_j, alpha, alpha_b)
                } else {
                    alpha_b
                };
                let beta_ij = betas.map(|(beta, beta_b)| {
                    if FLUID {
                        V::select(fluid_j, beta, beta_b)
                    } else {
                        beta_b
                    }
                });
                let (bracket, inv_r2e) =
                    bracket_with_viscosity(l, pd, alpha_ij, beta_ij, rho_sum, (prhoi, ci), cj);
                (bracket, inv_r2e, continuity::continuity(mi, vdg))
            };
            let bf = bracket * l.fac;
            let (ci, cj) = (mj * bf, mi * bf);
            for k in 0..D {
                acc[k] = l.dx[k].neg_mul_add(ci, acc[k]);
                // SAFETY (every write into `out` here): j + W ≤ n + PAD, the n lanes before
                // the range's end are particles of this slab or the next (CellList::slabs),
                // which no other thread touches in this colour.
                unsafe { add_lanes(out.acc[k], j, n, l.dx[k] * cj) };
            }
            if ENERGY {
                du += energy::thermal_energy(mj, bracket, vdg);
                unsafe { add_lanes(out.du, j, n, energy::thermal_energy(mi, bracket, vdg)) };
            }
            // (Zero under the Riemann solver, which has no Π for the viscous criterion.)
            vmax = vmax.max(V::select(l.m, (l.h * l.vdotr * inv_r2e).abs(), zero));
            if diffusion {
                let psi = if t.fourtakas {
                    let difference = match &series {
                        // δ = x_j − x_i = −k·r_ij, k along the vertical.
                        Some((minus_k, c)) => {
                            density_diffusion::hydrostatic_difference(*c, *minus_k * l.dx[UP])
                        }
                        None => l.get(&pd.rho_h) - rhohi,
                    };
                    density_diffusion::fourtakas_psi(rhoi, rhoj, difference)
                } else {
                    rhoj - rhoi
                };
                let tdhc = if VAR { tdc * l.h } else { tdhc_run };
                // Per unit volume of the partner, fluid partners only; odd in the pair.
                let mut d =
                    density_diffusion::molteni_colagrossi(tdhc, psi, l.fac, l.r2, inv_r2e, one);
                if t.antuono {
                    let mut gr = zero;
                    for k in 0..D {
                        gr += (grad_i[k] + l.get(&pd.grad_rho[k])) * l.dx[k];
                    }
                    d += density_diffusion::antuono_correction(tdhc, l.fac, gr, one);
                }
                let d = V::select(fluid_j, d, zero);
                drho += d * l.get(&pd.vol);
                drho_j -= d * voli;
            }
            unsafe { add_lanes(out.drho, j, n, drho_j) };
            let w_var = if VAR {
                V::select(l.m, kernel.w_at(l.r, l.inv_h), zero)
            } else {
                zero
            };
            if XSPH && FLUID {
                let w = if VAR {
                    w_var
                } else {
                    V::select(l.m, kernel.w_unmasked(l.r), zero)
                };
                let rho_mean = half * rho_sum;
                let wi = xsph::xsph_weight(mj, rho_mean, V::select(fluid_j, w, zero));
                let wj = xsph::xsph_weight(mi, rho_mean, w);
                for k in 0..D {
                    xs[k] += l.dv[k] * wi;
                    unsafe { add_lanes(out.xsph[k], j, n, -(l.dv[k] * wj)) };
                }
            }
            if VAR {
                let volj = l.get(&pd.vol);
                csum += volj * w_var;
                unsafe { add_lanes(out.csum, j, n, voli * w_var) };
                let (fi, fj) = (volj * l.fac, voli * l.fac);
                for k in 0..D {
                    gc[k] += l.dx[k] * fi;
                    unsafe { add_lanes(out.grad_c[k], j, n, -(l.dx[k] * fj)) };
                }
                let differs = (l.get(&pd.h) - hi).abs() + (l.get(&pd.level) - leveli).abs();
                let dm = V::select(l.m, differs, zero);
                mixed = mixed.max(dm);
                unsafe { max_lanes(out.mixed, j, n, dm) };
            }
        },
    );
    // SAFETY: particle i is in this slab, which only this thread touches in this colour.
    unsafe {
        for k in 0..D {
            add_own(out.acc[k], i, acc[k].sum());
        }
        add_own(out.drho, i, drho.sum());
        if ENERGY {
            add_own(out.du, i, du.sum());
        }
        if XSPH && FLUID {
            for k in 0..D {
                add_own(out.xsph[k], i, xs[k].sum());
            }
        }
        if VAR {
            add_own(out.csum, i, csum.sum());
            for k in 0..D {
                add_own(out.grad_c[k], i, gc[k].sum());
            }
            *out.mixed.add(i) = (*out.mixed.add(i)).max(mixed.hmax() as f32);
        }
    }
    vmax.hmax()
}

#[inline(always)]
fn dot<const D: usize, V: Lanes>(a: &[V; D], b: &[V; D]) -> V {
    let mut s = a[0] * b[0];
    for k in 1..D {
        s = a[k].mul_add(b[k], s);
    }
    s
}
