//! Guards: checks after every step that stop a run which has gone wrong, naming the step, the
//! time, the particle and the quantity.

use super::math::{to3, Real, Vect};
use super::particles::Kind;
use super::rigid::{BodyDynamics, BodyState};
use crate::error::{Error, GuardKind};
use rayon::prelude::*;

/// What the guards allow.
#[derive(Debug, Clone)]
pub struct GuardLimits<const D: usize> {
    /// Particles outside [lo, hi] are lost (m).
    pub domain: (Vect<D>, Vect<D>),
    /// Allowed fluid density (kg/m³).
    pub density_band: [Real; 2],
    /// The run stops when dt falls below this (s).
    pub dt_floor: Real,
}

/// Where the run stands, for the message.
#[derive(Debug, Clone, Copy)]
pub struct StepInfo {
    pub step: u64,
    pub time: Real,
    /// The next time step (s).
    pub dt: Real,
}

/// The first violation, in particle order: a non-finite field, a fluid particle out of the
/// domain or out of the density band; then a time step below its floor.
#[allow(clippy::too_many_arguments)]
pub fn check<const D: usize>(
    limits: &GuardLimits<D>,
    at: StepInfo,
    id: &[u32],
    kind: &[Kind],
    pos: &[Vect<D>],
    vel: &[Vect<D>],
    rho: &[Real],
    press: &[Real],
) -> Result<(), Error> {
    // A cheap test of every particle first; the fault is described only where one is found.
    let found = (0..kind.len())
        .into_par_iter()
        .with_min_len(4096)
        .find_first(|&i| !particle_ok(limits, kind[i], &pos[i], &vel[i], rho[i], press[i]))
        .map(|i| {
            let fault = particle_fault(limits, kind[i], &pos[i], &vel[i], rho[i], press[i]);
            (
                i,
                fault.expect("a particle that fails the test has a fault"),
            )
        });
    let found = found.or_else(|| {
        (at.dt < limits.dt_floor || !at.dt.is_finite()).then_some((
            usize::MAX,
            GuardKind::TimeStepCollapse {
                dt: at.dt,
                floor: limits.dt_floor,
            },
        ))
    });
    match found {
        None => Ok(()),
        Some((i, what)) => {
            let (particle, kind) = if i == usize::MAX {
                (u32::MAX, "all".to_string())
            } else {
                (id[i], format!("{:?}", kind[i]).to_lowercase())
            };
            Err(Error::Guard {
                step: at.step,
                time: at.time,
                particle,
                kind,
                what,
            })
        }
    }
}

/// Whether one particle passes every check ([`particle_fault`] says which it fails).
#[inline(always)]
fn particle_ok<const D: usize>(
    limits: &GuardLimits<D>,
    kind: Kind,
    x: &Vect<D>,
    v: &Vect<D>,
    rho: Real,
    press: Real,
) -> bool {
    if !kind.is_fluid() {
        return press.is_finite() && rho.is_finite();
    }
    let (lo, hi) = &limits.domain;
    let [rlo, rhi] = limits.density_band;
    // Written so that NaN fails every comparison.
    let inside = (0..D).all(|k| x[k] >= lo[k] && x[k] <= hi[k]);
    inside && v.iter().all(|c| c.is_finite()) && rho >= rlo && rho <= rhi
}

/// What is wrong with one particle, if anything. Boundary particles are only checked for a
/// finite pressure and density (their positions come from the walls and bodies).
fn particle_fault<const D: usize>(
    limits: &GuardLimits<D>,
    kind: Kind,
    x: &Vect<D>,
    v: &Vect<D>,
    rho: Real,
    press: Real,
) -> Option<GuardKind> {
    let not_finite = |quantity| Some(GuardKind::NotFinite { quantity });
    if !kind.is_fluid() {
        return (!press.is_finite() || !rho.is_finite()).then_some(GuardKind::NotFinite {
            quantity: "boundary pressure",
        });
    }
    let (lo, hi) = &limits.domain;
    let [rlo, rhi] = limits.density_band;
    if !x.iter().all(|c| c.is_finite()) {
        not_finite("position")
    } else if !v.iter().all(|c| c.is_finite()) {
        not_finite("velocity")
    } else if !rho.is_finite() {
        not_finite("density")
    } else if (0..D).any(|k| x[k] < lo[k] || x[k] > hi[k]) {
        Some(GuardKind::LeftDomain {
            position: to3(x),
            lo: to3(lo),
            hi: to3(hi),
        })
    } else if rho < rlo || rho > rhi {
        Some(GuardKind::DensityBand {
            rho,
            lo: rlo,
            hi: rhi,
        })
    } else {
        None
    }
}

/// The first fluid particle (in particle order) inside a thin body (one with
/// [`BodyState::thin`]): the body's depth query is asked only for particles inside its bounds
/// in its own frame, so the check costs one transform and box test per fluid particle and thin
/// body. Allocates nothing.
#[allow(clippy::too_many_arguments)]
pub fn inside_thin_body<const D: usize>(
    at: StepInfo,
    bodies: &[BodyState],
    dynamics: &dyn BodyDynamics,
    id: &[u32],
    kind: &[Kind],
    pos: &[Vect<D>],
) -> Result<(), Error> {
    for (k, b) in bodies.iter().enumerate() {
        let Some(thickness) = b.thin else { continue };
        let (lo, hi) = b.surface.bounds;
        let inv = b.pose.rotation.inverse();
        let local = |i: usize| inv * (nalgebra::Vector3::from(to3(&pos[i])) - b.pose.origin);
        let found = (0..kind.len())
            .into_par_iter()
            .with_min_len(4096)
            .find_map_first(|i| {
                if !kind[i].is_fluid() {
                    return None;
                }
                let x = local(i);
                if !(0..D).all(|a| x[a] > lo[a] && x[a] < hi[a]) {
                    return None;
                }
                dynamics.depth(k, &x).map(|depth| (i, depth))
            });
        if let Some((i, depth)) = found {
            return Err(Error::Guard {
                step: at.step,
                time: at.time,
                particle: id[i],
                kind: format!("{:?}", kind[i]).to_lowercase(),
                what: GuardKind::InsideThinBody {
                    body: b.name.clone(),
                    position: to3(&pos[i]),
                    depth,
                    thickness,
                },
            });
        }
    }
    Ok(())
}
