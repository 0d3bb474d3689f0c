//! The energy budget of a run (issue 14): what the `/energy` topic records.
//!
//! With fixed walls and free bodies the total may only fall (artificial viscosity dissipates);
//! energy created is the signature of an instability. Density diffusion and the Shepard filter
//! change densities without work, so the elastic part is not exactly conserved by them either.

use crate::sph::eos::Tait;
use crate::sph::math::{Real, Vect};
use crate::sph::particles::Column;
use crate::sph::particles::Kind;
use crate::sph::rigid::{BodyState, Drive};
use rayon::prelude::*;

/// Particles per chunk of the sums: fixed, so that the sums do not depend on the thread count.
const CHUNK: usize = 4096;

/// The fluid's energy (J; J/m in 2D), of the whole scene (a half scene's doubled).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct FluidEnergy {
    /// Σ ½ m |v|².
    pub kinetic: Real,
    /// Σ −m g·x (zero at the origin).
    pub potential: Real,
    /// Σ m e(ρ), e the Tait compression energy ([`Tait::elastic_energy`]); never negative.
    pub elastic: Real,
}

/// One body's energy (J; J/m in 2D).
#[derive(Debug, Clone, PartialEq)]
pub struct BodyEnergy {
    pub name: String,
    pub drive: Drive,
    /// ½ m |v|² + ½ ω·Iω.
    pub kinetic: Real,
    /// −m g·x_com.
    pub potential: Real,
    /// Work the body has done on the fluid (prescribed and external bodies; else 0).
    pub work_on_fluid: Real,
}

/// The energy budget at one time.
#[derive(Debug, Clone, PartialEq)]
pub struct EnergyBudget {
    pub fluid: FluidEnergy,
    pub bodies: Vec<BodyEnergy>,
}

impl EnergyBudget {
    /// The fluid's energy plus the free bodies' kinetic and potential energy, less the work that
    /// prescribed and external bodies have done on the fluid. Fixed bodies do no work.
    pub fn total(&self) -> Real {
        let f = &self.fluid;
        f.kinetic
            + f.potential
            + f.elastic
            + self
                .bodies
                .iter()
                .map(|b| match b.drive {
                    Drive::Free => b.kinetic + b.potential,
                    Drive::Prescribed | Drive::External => -b.work_on_fluid,
                    Drive::Fixed => 0.0,
                })
                .sum::<Real>()
    }
}

/// Kinetic, potential and elastic energy of the fluid particles: sums in fixed chunks of
/// [`CHUNK`] particles, added in order (the same on any thread count); `copies` (1, 2 or 4,
/// [`super::mirror::Mirrors::copies`]) scales them to the whole of a half or quarter scene. `partial` is scratch (one entry per chunk).
#[allow(clippy::too_many_arguments)]
pub fn fluid_energy<const D: usize>(
    eos: &Tait,
    gravity: &Vect<D>,
    copies: Real,
    kind: &[Kind],
    mass: &Column,
    pos: &[Vect<D>],
    vel: &[Vect<D>],
    rho: &[Real],
    ghost: &[bool],
    partial: &mut Vec<FluidEnergy>,
) -> FluidEnergy {
    let n = kind.len();
    (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let mut e = FluidEnergy::default();
            for i in c * CHUNK..((c + 1) * CHUNK).min(n) {
                if !kind[i].is_fluid() || ghost.get(i) == Some(&true) {
                    continue;
                }
                let m = mass[i];
                e.kinetic += 0.5 * m * vel[i].norm_squared();
                e.potential -= m * gravity.dot(&pos[i]);
                e.elastic += m * eos.elastic_energy(rho[i]);
            }
            e
        })
        .collect_into_vec(partial);
    let k = copies;
    let mut sum = FluidEnergy::default();
    for e in partial.iter() {
        sum.kinetic += e.kinetic;
        sum.potential += e.potential;
        sum.elastic += e.elastic;
    }
    FluidEnergy {
        kinetic: k * sum.kinetic,
        potential: k * sum.potential,
        elastic: k * sum.elastic,
    }
}

/// Each body's energy and work; `gravity` padded to three components.
pub fn body_energy(bodies: &[BodyState], gravity: &nalgebra::Vector3<Real>) -> Vec<BodyEnergy> {
    bodies
        .iter()
        .map(|b| BodyEnergy {
            name: b.name.clone(),
            drive: b.drive,
            kinetic: b.kinetic_energy(),
            potential: b.potential_energy(gravity),
            work_on_fluid: b.work_on_fluid,
        })
        .collect()
}
