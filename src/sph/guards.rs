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
    press: impl Fn(usize) -> Real + Sync,
    ghost: &[bool],
) -> Result<(), Error> {
    // A cheap test of every particle first, a chunk at a time and without branches (a
    // per-particle `find_first` cost 8 % of a 2D step); the fault is described only where
    // one is found: the failing particle with the smallest id, so that the diagnosis does
    // not depend on the particles' order (threads, ranks, sorts). A NaN reaches more than
    // the particle's neighbours within a step: the pair loop's masked lanes multiply it by 0.
    const CHUNK: usize = 4096;
    // Other ranks' particles (a decomposed run) are checked by their owners.
    let ok = |i: usize| {
        ghost.get(i) == Some(&true)
            || particle_ok(limits, kind[i], &pos[i], &vel[i], rho[i], press(i))
    };
    let found = (0..kind.len().div_ceil(CHUNK))
        .into_par_iter()
        .find_first(|&c| {
            let chunk = c * CHUNK..((c + 1) * CHUNK).min(kind.len());
            !chunk.fold(true, |all, i| all & ok(i))
        })
        .and_then(|c| {
            (c * CHUNK..kind.len())
                .filter(|&i| !ok(i))
                .min_by_key(|&i| id[i])
        })
        .map(|i| {
            let fault = particle_fault(limits, kind[i], &pos[i], &vel[i], rho[i], press(i));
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
    let (lo, hi) = &limits.domain;
    let [rlo, rhi] = limits.density_band;
    // Written so that NaN fails every comparison, and with `&` rather than `&&`, so that
    // the test has no branch.
    let mut fluid_ok = (rho >= rlo) & (rho <= rhi);
    for k in 0..D {
        fluid_ok &= (x[k] >= lo[k]) & (x[k] <= hi[k]) & v[k].is_finite();
    }
    let boundary_ok = press.is_finite() & rho.is_finite();
    if kind.is_fluid() {
        fluid_ok
    } else {
        boundary_ok
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit box, water's density band ±10 %.
    fn limits() -> GuardLimits<2> {
        GuardLimits {
            domain: (Vect::<2>::new(0.0, 0.0), Vect::<2>::new(1.0, 1.0)),
            density_band: [900.0, 1100.0],
            dt_floor: 1e-9,
        }
    }

    /// Step 3 at t = 0.1 s, with the next time step `dt`.
    fn at(dt: Real) -> StepInfo {
        StepInfo {
            step: 3,
            time: 0.1,
            dt,
        }
    }

    /// 10,000 particles (three chunks of the scan), all valid except what `spoil` breaks.
    fn run(
        spoil: impl Fn(&mut [Kind], &mut [Vect<2>], &mut [Vect<2>], &mut [Real], &mut [Real]),
    ) -> Result<(), Error> {
        let n = 10_000;
        let limits = limits();
        let mut kind: Vec<Kind> = (0..n)
            .map(|i| if i % 7 == 0 { Kind::Wall } else { Kind::Fluid })
            .collect();
        let mut pos = vec![Vect::<2>::new(0.5, 0.5); n];
        let mut vel = vec![Vect::<2>::new(1.0, -1.0); n];
        let mut rho = vec![1000.0; n];
        let mut press = vec![0.0; n];
        spoil(&mut kind, &mut pos, &mut vel, &mut rho, &mut press);
        let id: Vec<u32> = (0..n as u32).map(|i| i + 100).collect();
        check(
            &limits,
            at(1e-5),
            &id,
            &kind,
            &pos,
            &vel,
            &rho,
            |i| press[i],
            &[],
        )
    }

    /// With ids against the order (as after a sort, or on another rank), the smallest
    /// failing id is named, not the first failing particle in the arrays.
    #[test]
    fn the_smallest_id_is_named_whatever_the_order() {
        let limits = limits();
        let n = 10_000;
        let kind = vec![Kind::Fluid; n];
        let pos = vec![Vect::<2>::new(0.5, 0.5); n];
        let mut vel = vec![Vect::<2>::new(1.0, -1.0); n];
        let rho = vec![1000.0; n];
        let id: Vec<u32> = (0..n as u32).rev().collect();
        vel[100].x = Real::NAN;
        vel[9_000].y = Real::NAN;
        vel[5_000].x = Real::NAN;
        let r = check(
            &limits,
            at(1e-5),
            &id,
            &kind,
            &pos,
            &vel,
            &rho,
            |_| 0.0,
            &[],
        );
        assert_eq!(fault(r).0, id[9_000]);
    }

    fn fault(r: Result<(), Error>) -> (u32, GuardKind) {
        match r {
            Err(Error::Guard { particle, what, .. }) => (particle, what),
            other => panic!("expected a guard error, got {other:?}"),
        }
    }

    #[test]
    fn valid_particles_pass() {
        assert!(run(|_, _, _, _, _| {}).is_ok());
        // A boundary particle may sit outside the domain and carry any finite density.
        assert!(run(|_, x, _, r, _| {
            x[7] = Vect::<2>::new(-5.0, 2.0);
            r[14] = 10.0;
        })
        .is_ok());
    }

    /// The failing particle with the smallest id is named (here ids follow the order, so the
    /// first failing one), wherever the chunks of the scan fall, with its fault.
    #[test]
    fn the_fault_of_the_smallest_id_is_reported() {
        let (p, what) = fault(run(|_, _, v, r, _| {
            v[9_000].x = Real::NAN;
            r[4_097] = 2000.0;
            r[8_192] = 800.0;
        }));
        assert_eq!(p, 4_197);
        assert!(matches!(what, GuardKind::DensityBand { rho, .. } if rho == 2000.0));
        let (p, what) = fault(run(|_, x, _, _, _| x[9_999].y = 1.5));
        assert_eq!(p, 10_099);
        assert!(matches!(what, GuardKind::LeftDomain { .. }));
        let (p, what) = fault(run(|_, _, v, _, _| v[1].y = Real::INFINITY));
        assert_eq!(p, 101);
        assert!(matches!(
            what,
            GuardKind::NotFinite {
                quantity: "velocity"
            }
        ));
        let (p, what) = fault(run(|_, x, _, _, _| x[5].x = Real::NAN));
        assert_eq!(p, 105);
        assert!(matches!(
            what,
            GuardKind::NotFinite {
                quantity: "position"
            }
        ));
        let (p, what) = fault(run(|_, _, _, r, _| r[4_094] = Real::NAN));
        assert_eq!(p, 4_194);
        assert!(matches!(
            what,
            GuardKind::NotFinite {
                quantity: "density"
            }
        ));
        // Particle 7 is a wall particle: only its pressure and density are checked.
        let (p, what) = fault(run(|_, _, _, _, pr| {
            pr[7] = Real::NAN;
            pr[8] = Real::NAN;
        }));
        assert_eq!(p, 107);
        assert!(matches!(
            what,
            GuardKind::NotFinite {
                quantity: "boundary pressure"
            }
        ));
    }

    #[test]
    fn a_collapsed_time_step_is_reported_after_the_particles() {
        let limits = limits();
        let x = [Vect::<2>::new(0.5, 0.5)];
        let r = check(
            &limits,
            at(1e-12),
            &[0],
            &[Kind::Fluid],
            &x,
            &x,
            &[1000.0],
            |_| 0.0,
            &[],
        );
        assert!(matches!(
            fault(r),
            (u32::MAX, GuardKind::TimeStepCollapse { .. })
        ));
    }
}
