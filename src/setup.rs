//! Building a [`Simulation`] from a case: the fluid blocks at rest with hydrostatic density,
//! the tank's wall layers, the bodies (shapes loaded once, seeded, and put in a rapier world),
//! the probes and the parameters derived from the case.

use crate::bodies::coupling;
use crate::config::size::available_memory;
use crate::config::Case;
use crate::error::{CaseError, Error};
use crate::sph::eos::Tait;
use crate::sph::guards::GuardLimits;
use crate::sph::math::{Real, Vect, UP};
use crate::sph::particles::{Kind, Particles};
use crate::sph::physics::riemann::NO_LIMITER;
use crate::sph::probes::{Face, Probe};
use crate::sph::refinement::{self, LevelBox, Place, Refinement, Region, WallDepth};
use crate::sph::rigid::BodyDynamics;
use crate::sph::simulation::{cell_skin, Params, Simulation};

/// How [`Simulation::from_case_with`] builds a case.
#[derive(Debug, Clone, Default)]
pub struct SetupOptions {
    /// Memory the initial state may need (bytes); default the machine's available memory
    /// ([`available_memory`]). A case estimated beyond it is refused before anything is built.
    pub max_memory: Option<u64>,
}

impl SetupOptions {
    /// The limit in force: `max_memory`, or the machine's available memory.
    pub fn memory_limit(&self) -> u64 {
        self.max_memory.unwrap_or_else(available_memory)
    }
}

impl<const D: usize> Simulation<D> {
    /// Builds the initial state of a validated case: fluid blocks at rest with hydrostatic
    /// density, tank walls of `layers` particle layers, probes. A case larger than the
    /// machine's available memory is refused (see [`Simulation::from_case_with`]).
    pub fn from_case(case: &Case) -> Result<Self, Error> {
        Self::from_case_with(case, &SetupOptions::default())
    }

    /// [`Simulation::from_case`] with options: the case is sized from its geometry first
    /// ([`Case::check_size`]) and refused, naming the field that makes it large, when its
    /// estimate exceeds the memory limit.
    ///
    /// Compiled once, in the library, for 2D and 3D (`sph::instances` says why).
    pub fn from_case_with(case: &Case, opts: &SetupOptions) -> Result<Self, Error> {
        build(case, opts)
    }

    /// [`Simulation::from_case_with`] itself, instantiated by the hand-over only.
    pub(crate) fn build_generic(case: &Case, opts: &SetupOptions) -> Result<Self, Error> {
        assert_eq!(
            case.dim(),
            D,
            "Simulation::<{D}> built from a {}D case",
            case.dim()
        );
        case.validate()?;
        let limit = opts.memory_limit();
        case.check_size(limit)?;
        let dp = case.particle_spacing;
        let h = case.smoothing_length();
        let sound_speed = case.sound_speed();
        let rho0 = case.fluid.density;
        let eos = Tait::new(rho0, sound_speed.c0, case.sph.gamma);
        let gravity = case.gravity::<D>();
        let g = gravity.norm();
        let mass = rho0 * dp.powi(D as i32);
        let refinement = refinement_of::<D>(case);
        let h_min = refinement
            .as_ref()
            .map_or(h, |r| h / (1u32 << r.max_level) as Real);

        let mut particles = Particles::<D>::default();
        for (b, blk) in case.fluid.blocks.iter().enumerate() {
            let lo = Vect::<D>::from_fn(|k, _| blk.min[k]);
            let counts = lattice_counts::<D>(&format!("fluid.blocks[{b}]"), |k| {
                ((blk.max[k] - blk.min[k]) / dp + 1e-6).floor()
            })?;
            let top = blk.max[UP];
            for_each_lattice_point(counts, |idx| {
                let p = Vect::<D>::from_fn(|k, _| lo[k] + (idx[k] as Real + 0.5) * dp);
                let (rho, _) = eos.hydrostatic(g, top - p[UP]);
                particles.push(Kind::Fluid, p, rho, mass, h, 0);
            });
        }
        // Tank walls: lattice points of the box grown by `layers` spacings that lie outside the
        // inner box (above it only when the top is closed).
        let layers = case.tank.layers as i64;
        let tmin = Vect::<D>::from_fn(|k, _| case.tank.min[k]);
        let n_in = lattice_counts::<D>("tank.max", |k| {
            ((case.tank.max[k] - case.tank.min[k]) / dp).round()
        })?
        .map(|n| n as i64);
        let counts = lattice_counts::<D>("tank.layers", |k| {
            let top_layers = if k == UP && case.tank.open_top {
                0
            } else {
                layers
            };
            (n_in[k] + layers + top_layers) as Real
        })?;
        for_each_lattice_point(counts, |idx| {
            let ijk: [i64; D] = std::array::from_fn(|k| idx[k] as i64 - layers);
            let inside = (0..D).all(|k| ijk[k] >= 0 && ijk[k] < n_in[k]);
            if inside {
                return;
            }
            let p = Vect::<D>::from_fn(|k, _| tmin[k] + (ijk[k] as Real + 0.5) * dp);
            // Hydrostatic start for dynamic boundary particles under a fluid block.
            let rho = case
                .fluid
                .blocks
                .iter()
                .find(|b| {
                    (0..D)
                        .filter(|&k| k != UP)
                        .all(|k| p[k] >= b.min[k] - 2.0 * h && p[k] <= b.max[k] + 2.0 * h)
                })
                .map(|b| eos.hydrostatic(g, b.max[UP] - p[UP]).0)
                .unwrap_or(rho0)
                .max(rho0);
            particles.push(Kind::Wall, p, rho, mass, h, 0);
        });
        // Bodies are loaded first (a region around a body needs its shape), the fluid and the
        // walls refined, then the bodies seeded at their regions' spacing into the fine fluid.
        let prepared = coupling::prepare_bodies::<D>(case)?;
        let mut body_levels = vec![0u8; case.bodies.len()];
        if let Some(r) = &refinement {
            let mut boxes = Vec::new();
            let states = prepared.as_ref().map(|p| p.states()).unwrap_or(&[]);
            r.boxes(states, &mut boxes);
            for (k, b) in states.iter().enumerate() {
                let (lo, hi) =
                    refinement::body_box(&b.surface.bounds, &b.pose.origin, &b.pose.rotation);
                body_levels[k] = finest_touching(&boxes, &lo, &hi);
            }
            // Still water: a daughter takes the hydrostatic pressure at her own depth.
            r.split(
                &boxes,
                &mut particles,
                |_, _| true,
                |p, m, offset| {
                    if p.kind[m].is_fluid() {
                        let pm = eos.pressure(p.rho[m]);
                        eos.density((pm - rho0 * g * offset[UP]).max(0.0))
                    } else {
                        p.rho[m]
                    }
                },
                |_, _| {},
            );
            // A wall mother none of whose daughters the fluid reaches became the shallowest of
            // them; before the run she can go.
            let keep: Vec<bool> = (0..particles.len())
                .map(|i| r.wall_reached(&particles, i))
                .collect();
            particles.retain(|i| keep[i]);
        }
        // Beyond the symmetry planes the walls are the ghosts of the particles in front of
        // them, placed at the first sort (sph::mirror::Images): the lattice seeded there
        // would only hold slots, most of them idle, that the pair loop still visits.
        let mirrors = case.mirrors();
        if mirrors.images {
            let gone: Vec<bool> = (0..particles.len())
                .map(|i| particles.kind[i] == Kind::Wall && mirrors.is_beyond(&particles.pos[i]))
                .collect();
            particles.retain(|i| !gone[i]);
        }
        let (dynamics, bodies) = match prepared {
            Some(prep) => {
                let (d, b) = coupling::seed_bodies::<D>(
                    case,
                    &eos,
                    prep,
                    &body_levels,
                    &mut particles,
                    limit,
                )?;
                (Some(d), b)
            }
            None => (None, Vec::new()),
        };
        if case.sph.thermal_energy {
            particles.energy = vec![0.0; particles.len()];
        }

        let (lo, hi) = case.domain::<D>();
        let search = case.sph.kernel.kappa() * h * cell_skin(D);
        // The grid covers the tank with its walls and a margin of two supports; particles
        // beyond it (spray above an open top) are clamped into the edge cells, which keeps the
        // search exact (clamping never separates two neighbours) at some cost in candidates.
        let margin = case.tank.layers as Real * dp + 2.0 * search;
        let grid_lo = Vect::<D>::from_fn(|k, _| case.tank.min[k] - margin);
        let grid_hi = Vect::<D>::from_fn(|k, _| case.tank.max[k] + margin);
        let probes = case
            .probes
            .iter()
            .map(|p| {
                let local = Vect::<D>::from_fn(|k, _| p.position[k]);
                let attached = p.body.as_ref().map(|b| {
                    (
                        case.bodies
                            .iter()
                            .position(|x| &x.name == b)
                            .expect("validated"),
                        local,
                    )
                });
                // The face's normal as given, or for a fixed probe the nearest tank wall's;
                // a probe on a body finds its surface's at the first reading.
                let normal = match (&p.normal, &attached) {
                    (Some(n), _) => Some(Vect::<D>::from_fn(|k, _| n[k]).normalize()),
                    (None, None) => Some(nearest_wall_normal(case, &local)),
                    (None, Some(_)) => None,
                };
                Probe {
                    name: p.name.clone(),
                    position: local,
                    attached,
                    face: p.diameter.map(|diameter| Face { diameter, normal }),
                    sample_period: p.sample_rate.map(|f| 1.0 / f),
                }
            })
            .collect();
        let cfl = case.time_step.cfl;
        let dt0 = case
            .time_step
            .fixed
            .unwrap_or_else(|| cfl * (h_min / g.max(1e-9)).sqrt().min(h_min / eos.c0));
        let params = Params {
            dp,
            h,
            h_min,
            refinement,
            kernel: case.sph.kernel,
            gradient_scale: case
                .sph
                .gradient_correction
                .scale(case.sph.kernel, D, h / dp),
            eos,
            sound_speed,
            viscosity_alpha: case.sph.viscosity_alpha,
            viscosity_beta: case.sph.viscosity_beta,
            riemann: case.sph.riemann.map(|r| r.limiter.unwrap_or(NO_LIMITER)),
            shifting: case
                .sph
                .shifting
                .map(|s| (s.anti_clustering, s.exponent, s.surface_lambda)),
            boundary_viscosity: case.sph.boundary_viscosity_factor,
            density_diffusion: case.sph.density_diffusion,
            xsph_epsilon: case.sph.xsph_epsilon,
            shepard_every: case.sph.shepard_every,
            thermal_energy: case.sph.thermal_energy,
            wall_model: case.sph.wall_model,
            integrator: case.time_step.integrator,
            cfl,
            fixed_dt: case.time_step.fixed,
            per_level: case.time_step.per_level,
            gravity,
            still_water_level: case.still_water_level(),
            guards: GuardLimits {
                domain: (lo, hi),
                density_band: [
                    case.guards.density_band[0] * rho0,
                    case.guards.density_band[1] * rho0,
                ],
                dt_floor: case.time_step.min.unwrap_or(1e-3 * dt0),
            },
            grid: (grid_lo, grid_hi),
            mirrors: case.mirrors(),
            damping: case.damping(),
            // The kernels whose pair loop has portable lanes only run there, and say so.
            simd: if case.sph.kernel.vector_paths() {
                crate::sph::lanes::SimdPath::from_env()?
            } else {
                crate::sph::lanes::SimdPath::Portable
            },
        };
        Ok(Self::new(
            params,
            particles,
            probes,
            bodies,
            dynamics.map(|d| Box::new(d) as Box<dyn BodyDynamics>),
            dt0,
        ))
    }
}

/// The case's refinement regions for the fluid core, None when it has none.
fn refinement_of<const D: usize>(case: &Case) -> Option<Refinement<D>> {
    if case.refinement.is_empty() {
        return None;
    }
    let regions: Vec<Region<D>> = case
        .refinement
        .iter()
        .map(|r| Region {
            place: match (&r.around_body, &r.region) {
                (Some(name), _) => Place::AroundBody {
                    body: case
                        .bodies
                        .iter()
                        .position(|b| &b.name == name)
                        .expect("validated"),
                    margin: r.margin,
                },
                (None, Some(b)) => Place::Fixed {
                    min: Vect::<D>::from_fn(|k, _| b.min[k]),
                    max: Vect::<D>::from_fn(|k, _| b.max[k]),
                },
                (None, None) => unreachable!("validated"),
            },
            levels: r.levels,
        })
        .collect();
    let max_level = regions.iter().map(|r| r.levels).max().unwrap_or(0);
    Some(Refinement {
        regions,
        dp0: case.particle_spacing,
        h0: case.smoothing_length(),
        max_level,
        walls: Some(WallDepth {
            min: Vect::<D>::from_fn(|k, _| case.tank.min[k]),
            max: Vect::<D>::from_fn(|k, _| {
                if k == UP && case.tank.open_top {
                    Real::INFINITY
                } else {
                    case.tank.max[k]
                }
            }),
            kappa: case.sph.kernel.kappa(),
        }),
    })
}

/// The finest level of the boxes that a body's bounding box [lo, hi] touches.
fn finest_touching<const D: usize>(
    boxes: &[LevelBox<D>],
    lo: &nalgebra::Vector3<Real>,
    hi: &nalgebra::Vector3<Real>,
) -> u8 {
    boxes
        .iter()
        .filter(|b| (0..D).all(|k| lo[k] <= b.max[k] && b.min[k] <= hi[k]))
        .map(|b| b.level)
        .max()
        .unwrap_or(0)
}

/// Lattice counts per axis from `n(k)`, refused (naming `path`) unless each is a finite count
/// whose product fits in memory indices: [`Case::check_size`] has sized the case already, so
/// this only keeps an absurd count from wrapping around in the casts below.
fn lattice_counts<const D: usize>(
    path: &str,
    n: impl Fn(usize) -> Real,
) -> Result<[usize; D], CaseError> {
    let mut out = [0usize; D];
    let mut total: Real = 1.0;
    for (k, c) in out.iter_mut().enumerate() {
        let x = n(k);
        total *= x;
        if !(x >= 0.0 && total < (1u64 << 40) as Real) {
            return Err(CaseError::new(
                path,
                format!("a lattice of {total:.3e} points is beyond any memory"),
            ));
        }
        *c = x as usize;
    }
    Ok(out)
}

/// Calls `f` for every multi-index in `[0, counts)`, x varying fastest.
fn for_each_lattice_point<const D: usize>(counts: [usize; D], mut f: impl FnMut([usize; D])) {
    if counts.contains(&0) {
        return;
    }
    let mut idx = [0usize; D];
    loop {
        f(idx);
        let mut k = 0;
        loop {
            idx[k] += 1;
            if idx[k] < counts[k] {
                break;
            }
            idx[k] = 0;
            k += 1;
            if k == D {
                return;
            }
        }
    }
}

/// [`Simulation::from_case_with`], compiled here for 2D and 3D (as the step is, for the
/// reason `sph::instances` gives).
fn build<const D: usize>(case: &Case, opts: &SetupOptions) -> Result<Simulation<D>, Error> {
    let built: Box<dyn std::any::Any> = match D {
        2 => Box::new(build_2d(case, opts)?),
        3 => Box::new(build_3d(case, opts)?),
        _ => unreachable!("Simulation<{D}>: only 2D and 3D simulations exist"),
    };
    Ok(*built
        .downcast::<Simulation<D>>()
        .expect("built for the dimension asked"))
}

#[inline(never)]
fn build_2d(case: &Case, opts: &SetupOptions) -> Result<Simulation<2>, Error> {
    Simulation::<2>::build_generic(case, opts)
}

#[inline(never)]
fn build_3d(case: &Case, opts: &SetupOptions) -> Result<Simulation<3>, Error> {
    Simulation::<3>::build_generic(case, opts)
}

/// The normal of the tank wall nearest a point inside the tank (its sides, its bottom and, for
/// a closed tank, its top): the unit axis of the nearest inner face.
fn nearest_wall_normal<const D: usize>(case: &Case, x: &Vect<D>) -> Vect<D> {
    let (lo, hi) = (&case.tank.min, &case.tank.max);
    let mut best = (Real::INFINITY, 0);
    for k in 0..D {
        let top = k == UP && case.tank.open_top;
        let d = (x[k] - lo[k]).min(if top { Real::INFINITY } else { hi[k] - x[k] });
        if d < best.0 {
            best = (d, k);
        }
    }
    let mut n = Vect::<D>::zeros();
    n[best.1] = 1.0;
    n
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The hand-overs build and step the simulation of the dimension asked, for both.
    #[test]
    fn build_and_step_hand_over_in_both_dimensions() {
        let two = r#"{"name": "hand_over", "dimension": 2, "particle_spacing": 0.05, "end_time": 0.01,
            "fluid": {"blocks": [{"min": [0, 0], "max": [0.5, 0.3]}]},
            "tank": {"min": [0, 0], "max": [0.5, 0.5]}}"#;
        let three = r#"{"name": "hand_over", "dimension": 3, "particle_spacing": 0.05, "end_time": 0.01,
            "fluid": {"blocks": [{"min": [0, 0, 0], "max": [0.3, 0.2, 0.3]}]},
            "tank": {"min": [0, 0, 0], "max": [0.3, 0.4, 0.3]}}"#;
        let opts = SetupOptions::default();
        let mut s2 =
            Simulation::<2>::from_case_with(&Case::from_json(two).unwrap(), &opts).unwrap();
        let mut s3 =
            Simulation::<3>::from_case_with(&Case::from_json(three).unwrap(), &opts).unwrap();
        assert_eq!(s2.particles.fluid_count(), 10 * 6);
        assert_eq!(s3.particles.fluid_count(), 6 * 4 * 6);
        assert!(s2.step().unwrap() > 0.0);
        assert!(s3.step().unwrap() > 0.0);
        assert_eq!((s2.step_count, s3.step_count), (1, 1));
    }

    /// The kernels compiled for the portable lanes only run there, and the run says so
    /// (`KernelShape::VECTOR_PATHS`); the others take the CPU's widest path.
    #[test]
    fn seed_kernels_run_on_the_portable_lanes() {
        use crate::sph::kernel::KernelKind;
        use crate::sph::lanes::SimdPath;
        let text = r#"{"name": "hand_over", "dimension": 2, "particle_spacing": 0.05, "end_time": 0.01,
            "fluid": {"blocks": [{"min": [0, 0], "max": [0.5, 0.3]}]},
            "tank": {"min": [0, 0], "max": [0.5, 0.5]}}"#;
        for (kernel, vector) in [
            (KernelKind::Wendland, true),
            (KernelKind::CubicSpline, true),
            (KernelKind::Quadratic, false),
            (KernelKind::Gaussian, false),
        ] {
            let mut case = Case::from_json(text).unwrap();
            case.sph.kernel = kernel;
            let sim = Simulation::<2>::from_case(&case).unwrap();
            assert_eq!(kernel.vector_paths(), vector);
            if !vector {
                assert_eq!(sim.params.simd, SimdPath::Portable, "{kernel:?}");
            } else if std::env::var(crate::sph::lanes::SIMD_ENV).is_err() {
                assert_eq!(sim.params.simd, SimdPath::detect(), "{kernel:?}");
            }
        }
    }
}
