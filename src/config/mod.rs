//! The case file: JSON in SI units mapped onto documented parameter structs.
//!
//! Every struct denies unknown fields, so a typo is an error naming its JSON path rather than a
//! silently ignored value. [`Case::from_json`] parses and validates; [`Case::derive`] turns the
//! case into the numbers a run uses (h, c₀ and the rule that gave it, dt, domain).

pub mod body;

use crate::error::{CaseError, Error};
use crate::sph::integrator::Integrator;
use crate::sph::kernel::KernelKind;
use crate::sph::math::{Real, Vect, UP};
use crate::sph::physics::density_diffusion::DensityDiffusion;
pub use crate::sph::simulation::SoundSpeedChoice;
use crate::sph::walls::WallModel;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A simulation case (all quantities SI).
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Case name, stored in the recording.
    pub name: String,
    /// Free text for the reader of the case.
    #[serde(default)]
    pub description: String,
    /// 2 (a section in the x–y plane, per metre of span) or 3.
    pub dimension: u8,
    /// Initial particle spacing dp (m).
    pub particle_spacing: Real,
    /// Simulated time at which the run ends (s).
    pub end_time: Real,
    /// Gravity vector (m/s²), one component per dimension; default −9.81 along y (up).
    #[serde(default)]
    pub gravity: Option<Vec<Real>>,
    pub fluid: FluidSpec,
    pub tank: TankSpec,
    #[serde(default)]
    pub sph: SphSpec,
    #[serde(default)]
    pub time_step: TimeStepSpec,
    /// Fixed pressure probes.
    #[serde(default)]
    pub probes: Vec<ProbeSpec>,
    #[serde(default)]
    pub output: OutputSpec,
    #[serde(default)]
    pub guards: GuardSpec,
    /// Rigid bodies.
    #[serde(default)]
    pub bodies: Vec<crate::config::body::BodySpec>,
    /// Run half of a scene that is symmetric about a plane x = const (see [`SymmetrySpec`]).
    #[serde(default)]
    pub symmetry: Option<SymmetrySpec>,
    /// Directory that relative file names in the case (mesh files) are taken from: the case
    /// file's directory for [`Case::load`], the current directory for [`Case::from_json`].
    #[serde(skip)]
    #[schemars(skip)]
    pub base_dir: std::path::PathBuf,
}

/// Half a symmetric scene: the tank's wall at x = `plane_x` (its `min[0]`) stands for the
/// mirror image. Its wall particles take the extrapolated (or dynamic) pressure of the fluid
/// beside them, so the fluid does not cross the plane and slides along it, as in the full
/// scene. Each body must straddle the plane (origin on it, not rotated) and move along it; only
/// its half at x ≥ `plane_x` is seeded, and its recorded force and torque are the whole body's:
/// the half's force with F_x = 0 and the plane-parallel components doubled, and its torque's
/// x component doubled (the others cancel). A free body keeps its whole mass and inertia.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SymmetrySpec {
    /// Position of the symmetry plane on x (m); must equal `tank.min[0]`.
    pub plane_x: Real,
}

/// The water.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FluidSpec {
    /// Reference density ρ₀ (kg/m³).
    #[serde(default = "default_density")]
    pub density: Real,
    /// Boxes filled with fluid particles at rest, each hydrostatic below its own top face.
    pub blocks: Vec<BlockSpec>,
}

fn default_density() -> Real {
    1000.0
}

/// An axis-aligned box of fluid; particles sit at min + (i + ½)dp.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BlockSpec {
    /// Lower corner (m).
    pub min: Vec<Real>,
    /// Upper corner (m); the top face is the block's still-water surface.
    pub max: Vec<Real>,
}

/// A rectangular tank lined with layers of boundary particles outside the box [min, max].
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TankSpec {
    /// Inner lower corner (m).
    pub min: Vec<Real>,
    /// Inner upper corner (m); each extent must be a whole number of particle spacings.
    pub max: Vec<Real>,
    /// Layers of boundary particles (at least 3, so the kernel support is always full).
    #[serde(default = "default_layers")]
    pub layers: usize,
    /// No wall on the top face.
    #[serde(default = "default_true")]
    pub open_top: bool,
}

fn default_layers() -> usize {
    3
}
impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            probe_interval: None,
            body_interval: None,
            snapshots: true,
            snapshot_interval: None,
            snapshot_decimation: None,
        }
    }
}

/// How c₀ is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "rule", rename_all = "snake_case", deny_unknown_fields)]
pub enum SoundSpeed {
    /// c₀ given directly (m/s).
    Explicit { value: Real },
    /// The seed's rule (Table 6.1): c₀ = coef·sqrt(g·h_swl), h_swl the still-water depth.
    StillWater { coef: Real },
    /// c₀ = 10·v_ref, v_ref given or, by default, the free-fall speed sqrt(2 g h_swl) of the
    /// deepest fluid column, so that the density varies by about 1 % (seed eq. 6-24).
    Auto {
        #[serde(default)]
        reference_velocity: Option<Real>,
    },
}

impl Default for SoundSpeed {
    fn default() -> Self {
        SoundSpeed::Auto {
            reference_velocity: None,
        }
    }
}

/// The SPH scheme and its options.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SphSpec {
    #[serde(default)]
    pub kernel: KernelKind,
    /// h/dp; default per kernel: Wendland √D (DualSPHysics' coefh = 1), cubic spline and
    /// quadratic 1.2, Gaussian 1.0.
    #[serde(default)]
    pub h_over_dp: Option<Real>,
    #[serde(default)]
    pub sound_speed: SoundSpeed,
    /// Tait polytropic index γ.
    #[serde(default = "default_gamma")]
    pub gamma: Real,
    /// Monaghan artificial viscosity α (seed eq. 6-21).
    #[serde(default = "default_alpha")]
    pub viscosity_alpha: Real,
    /// Factor on α between fluid and boundary particles (walls and bodies); DualSPHysics'
    /// ViscoBoundFactor.
    #[serde(default = "default_boundary_viscosity")]
    pub boundary_viscosity_factor: Real,
    #[serde(default)]
    pub density_diffusion: DensityDiffusion,
    /// XSPH ε (seed eq. 6-22); off when absent.
    #[serde(default)]
    pub xsph_epsilon: Option<Real>,
    /// Shepard filter every N steps (seed eqs. 6-16, 6-17); off when absent.
    #[serde(default)]
    pub shepard_every: Option<u32>,
    /// Integrate the thermal energy equation (seed eq. 6-25).
    #[serde(default)]
    pub thermal_energy: bool,
    #[serde(default)]
    pub wall_model: WallModel,
}

fn default_gamma() -> Real {
    7.0
}
fn default_alpha() -> Real {
    0.01
}
fn default_boundary_viscosity() -> Real {
    1.0
}

impl Default for SphSpec {
    fn default() -> Self {
        Self {
            kernel: KernelKind::default(),
            h_over_dp: None,
            sound_speed: SoundSpeed::default(),
            gamma: default_gamma(),
            viscosity_alpha: default_alpha(),
            boundary_viscosity_factor: default_boundary_viscosity(),
            density_diffusion: DensityDiffusion::default(),
            xsph_epsilon: None,
            shepard_every: None,
            thermal_energy: false,
            wall_model: WallModel::default(),
        }
    }
}

/// Time step control (Monaghan & Kos 1999) and the integrator.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TimeStepSpec {
    /// `symplectic` (predictor–corrector, two pair-loop evaluations a step) or `leapfrog`
    /// (kick–drift–kick, one evaluation a step).
    #[serde(default)]
    pub integrator: Integrator,
    /// Courant number of the variable time step.
    #[serde(default = "default_cfl")]
    pub cfl: Real,
    /// A fixed dt (s) instead of the variable one.
    #[serde(default)]
    pub fixed: Option<Real>,
    /// Floor below which the run stops as collapsed (s); default 1e-3 × the initial estimate.
    #[serde(default)]
    pub min: Option<Real>,
}

fn default_cfl() -> Real {
    0.2
}

impl Default for TimeStepSpec {
    fn default() -> Self {
        Self {
            integrator: Integrator::default(),
            cfl: default_cfl(),
            fixed: None,
            min: None,
        }
    }
}

/// A fixed pressure probe.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ProbeSpec {
    /// Topic name: `/probes/<name>`.
    pub name: String,
    /// Position (m), one component per dimension; in the body's frame when `body` is given.
    pub position: Vec<Real>,
    /// Name of a body the probe is attached to (it moves with the body).
    #[serde(default)]
    pub body: Option<String>,
}

/// What is recorded and how often.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Probe sampling interval (s); default end_time/500.
    #[serde(default)]
    pub probe_interval: Option<Real>,
    /// Body wrench and state sampling interval (s); default every step, which resolves a
    /// slamming peak.
    #[serde(default)]
    pub body_interval: Option<Real>,
    /// Whether to record particle snapshots and body frames for a viewer (`/scene/...`,
    /// `/bodies/<name>/frame|shape`); default true.
    #[serde(default = "default_true")]
    pub snapshots: bool,
    /// Particle snapshot interval (s); default end_time/200 (about 200 frames a run).
    #[serde(default)]
    pub snapshot_interval: Option<Real>,
    /// Keep every n-th particle (by creation index) in snapshots; default 1 (all).
    #[serde(default)]
    pub snapshot_decimation: Option<u32>,
}

fn default_true() -> bool {
    true
}

/// Checks that stop a run that has gone wrong.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GuardSpec {
    /// Allowed fluid density as fractions of ρ₀, [low, high].
    #[serde(default = "default_band")]
    pub density_band: [Real; 2],
    /// How far above an open tank's top a particle may fly before it counts as lost (m);
    /// default the tank's height.
    #[serde(default)]
    pub headroom: Option<Real>,
}

fn default_band() -> [Real; 2] {
    [0.7, 1.3]
}

impl Default for GuardSpec {
    fn default() -> Self {
        Self {
            density_band: default_band(),
            headroom: None,
        }
    }
}

impl Case {
    /// Reads and validates a case file; errors name the file and the JSON path.
    pub fn load(path: &Path) -> Result<Case, Error> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
            context: format!("reading case file {}", path.display()),
            io: e,
        })?;
        let dir = path.parent().unwrap_or(Path::new(""));
        Case::from_json_in(&text, dir).map_err(|source| Error::Case {
            file: path.to_path_buf(),
            source,
        })
    }

    /// Parses and validates case JSON; relative file names are taken from the current
    /// directory.
    pub fn from_json(text: &str) -> Result<Case, CaseError> {
        Case::from_json_in(text, Path::new(""))
    }

    /// Parses and validates case JSON whose relative file names are relative to `base_dir`.
    pub fn from_json_in(text: &str, base_dir: &Path) -> Result<Case, CaseError> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let mut case: Case = serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            let inner = e.into_inner();
            // serde_json's message ends with "at line L column C", which helps find the spot.
            let msg = inner.to_string();
            CaseError::new(
                if path.is_empty() {
                    ".".to_string()
                } else {
                    path
                },
                msg,
            )
        })?;
        case.base_dir = base_dir.to_path_buf();
        case.validate()?;
        Ok(case)
    }

    pub fn dim(&self) -> usize {
        self.dimension as usize
    }

    /// Checks values that the types alone do not.
    /// A half scene must be symmetric: the plane on the tank's low-x wall, bodies on the plane
    /// moving along it.
    fn validate_symmetry(&self, sym: &SymmetrySpec, d: usize) -> Result<(), CaseError> {
        let tol = 1e-9 * self.particle_spacing.max(1e-300);
        if (self.tank.min[0] - sym.plane_x).abs() > tol {
            return Err(CaseError::new(
                "symmetry.plane_x",
                format!(
                    "must equal tank.min[0] = {} (the tank's low-x wall is the plane), got {}",
                    self.tank.min[0], sym.plane_x
                ),
            ));
        }
        for (i, b) in self.bodies.iter().enumerate() {
            let p = format!("bodies[{i}]");
            if (b.position[0] - sym.plane_x).abs() > tol {
                return Err(CaseError::new(
                    format!("{p}.position"),
                    format!(
                        "a body of a half scene must sit on the symmetry plane x = {}",
                        sym.plane_x
                    ),
                ));
            }
            if b.rotation_deg.iter().any(|r| *r != 0.0) {
                return Err(CaseError::new(
                    format!("{p}.rotation_deg"),
                    "a body of a half scene cannot be rotated (it must stay symmetric)",
                ));
            }
            // Along the plane x = const: no x component (y, and z in 3D, are free).
            let along = |v: &[Real]| v.first().is_none_or(|x| *x == 0.0);
            let moves_across = match &b.motion {
                crate::config::body::MotionSpec::Prescribed { velocity, history } => {
                    velocity.as_ref().is_some_and(|v| !along(v))
                        || history
                            .as_ref()
                            .is_some_and(|h| h.iter().any(|r| r.len() > 1 && !along(&r[1..])))
                }
                crate::config::body::MotionSpec::Free {
                    velocity,
                    angular_velocity,
                } => {
                    b.dof(d) != crate::config::body::Dof::Heave
                        || velocity.as_ref().is_some_and(|v| !along(v))
                        || angular_velocity
                            .as_ref()
                            .is_some_and(|w| w.iter().any(|x| *x != 0.0))
                }
                _ => false,
            };
            if moves_across {
                return Err(CaseError::new(
                    format!("{p}.motion"),
                    "a body of a half scene must move along the symmetry plane: no x velocity, \
                     no rotation, and `dof: heave` for a free body",
                ));
            }
        }
        Ok(())
    }

    pub fn validate(&self) -> Result<(), CaseError> {
        if self.dimension != 2 && self.dimension != 3 {
            return Err(CaseError::new(
                "dimension",
                format!("must be 2 or 3, got {}", self.dimension),
            ));
        }
        let d = self.dim();
        positive("particle_spacing", self.particle_spacing)?;
        positive("end_time", self.end_time)?;
        if let Some(g) = &self.gravity {
            check_len("gravity", g, d)?;
        }
        positive("fluid.density", self.fluid.density)?;
        check_len("tank.min", &self.tank.min, d)?;
        check_len("tank.max", &self.tank.max, d)?;
        let dp = self.particle_spacing;
        for k in 0..d {
            let ext = self.tank.max[k] - self.tank.min[k];
            if ext <= 0.0 {
                return Err(CaseError::new(
                    "tank.max",
                    format!(
                        "must exceed tank.min along {} ({} ≤ {})",
                        axis(k),
                        self.tank.max[k],
                        self.tank.min[k]
                    ),
                ));
            }
            let n = ext / dp;
            if (n - n.round()).abs() > 1e-6 * n.max(1.0) {
                return Err(CaseError::new(
                    "tank.max",
                    format!(
                        "the tank's extent {ext} m along {} is not a whole number of particle spacings ({dp} m): {n:.4}",
                        axis(k)
                    ),
                ));
            }
        }
        if self.tank.layers < 3 {
            return Err(CaseError::new(
                "tank.layers",
                format!("at least 3 layers of boundary particles are needed to fill the kernel support, got {}", self.tank.layers),
            ));
        }
        if self.fluid.blocks.is_empty() {
            return Err(CaseError::new(
                "fluid.blocks",
                "no fluid: give at least one block",
            ));
        }
        let tol = 1e-9 * (1.0 + dp);
        for (b, blk) in self.fluid.blocks.iter().enumerate() {
            let p = format!("fluid.blocks[{b}]");
            check_len(&format!("{p}.min"), &blk.min, d)?;
            check_len(&format!("{p}.max"), &blk.max, d)?;
            for k in 0..d {
                let n = ((blk.max[k] - blk.min[k]) / dp + 1e-6).floor();
                if n < 1.0 {
                    return Err(CaseError::new(
                        p.clone(),
                        format!(
                            "empty block: its extent along {} ({} m) holds no particle at spacing {dp} m",
                            axis(k),
                            blk.max[k] - blk.min[k]
                        ),
                    ));
                }
                if blk.min[k] < self.tank.min[k] - tol || blk.max[k] > self.tank.max[k] + tol {
                    return Err(CaseError::new(
                        p.clone(),
                        format!(
                            "fluid outside the tank along {}: block [{}, {}] m, tank [{}, {}] m",
                            axis(k),
                            blk.min[k],
                            blk.max[k],
                            self.tank.min[k],
                            self.tank.max[k]
                        ),
                    ));
                }
            }
            for (o, other) in self.fluid.blocks.iter().enumerate().take(b) {
                let overlap = (0..d)
                    .all(|k| blk.min[k] < other.max[k] - tol && other.min[k] < blk.max[k] - tol);
                if overlap {
                    return Err(CaseError::new(
                        p.clone(),
                        format!("overlaps fluid.blocks[{o}]"),
                    ));
                }
            }
        }
        let sph = &self.sph;
        if let Some(r) = sph.h_over_dp {
            if !(0.9..=3.0).contains(&r) {
                return Err(CaseError::new(
                    "sph.h_over_dp",
                    format!("must be between 0.9 and 3, got {r}"),
                ));
            }
        }
        match sph.sound_speed {
            SoundSpeed::Explicit { value } => positive("sph.sound_speed.value", value)?,
            SoundSpeed::StillWater { coef } => positive("sph.sound_speed.coef", coef)?,
            SoundSpeed::Auto {
                reference_velocity: Some(v),
            } => positive("sph.sound_speed.reference_velocity", v)?,
            SoundSpeed::Auto {
                reference_velocity: None,
            } => {}
        }
        if sph.gamma < 1.0 {
            return Err(CaseError::new(
                "sph.gamma",
                format!("must be at least 1, got {}", sph.gamma),
            ));
        }
        if sph.boundary_viscosity_factor < 0.0 {
            return Err(CaseError::new(
                "sph.boundary_viscosity_factor",
                "must not be negative",
            ));
        }
        if sph.viscosity_alpha < 0.0 {
            return Err(CaseError::new(
                "sph.viscosity_alpha",
                format!("must not be negative, got {}", sph.viscosity_alpha),
            ));
        }
        if let Some(delta) = sph.density_diffusion.delta() {
            if !(0.0..=1.0).contains(&delta) {
                return Err(CaseError::new(
                    "sph.density_diffusion.delta",
                    format!("must be in [0, 1], got {delta}"),
                ));
            }
        }
        if let Some(eps) = sph.xsph_epsilon {
            if !(0.0..=1.0).contains(&eps) {
                return Err(CaseError::new(
                    "sph.xsph_epsilon",
                    format!("must be in [0, 1], got {eps}"),
                ));
            }
        }
        if sph.shepard_every == Some(0) {
            return Err(CaseError::new("sph.shepard_every", "must be at least 1"));
        }
        let ts = &self.time_step;
        if !(ts.cfl > 0.0 && ts.cfl <= 1.0) {
            return Err(CaseError::new(
                "time_step.cfl",
                format!("must be in (0, 1], got {}", ts.cfl),
            ));
        }
        if let Some(dt) = ts.fixed {
            positive("time_step.fixed", dt)?;
        }
        if let Some(dt) = ts.min {
            positive("time_step.min", dt)?;
        }
        let mut names = std::collections::HashSet::new();
        for (i, pr) in self.probes.iter().enumerate() {
            let p = format!("probes[{i}]");
            check_topic_name(&format!("{p}.name"), &pr.name)?;
            if !names.insert(pr.name.clone()) {
                return Err(CaseError::new(
                    format!("{p}.name"),
                    format!("duplicate probe name {:?}", pr.name),
                ));
            }
            check_len(&format!("{p}.position"), &pr.position, d)?;
            if let Some(b) = &pr.body {
                if !self.bodies.iter().any(|body| &body.name == b) {
                    return Err(CaseError::new(
                        format!("{p}.body"),
                        format!("no body named {b:?}"),
                    ));
                }
                continue;
            }
            for k in 0..d {
                if pr.position[k] < self.tank.min[k] || pr.position[k] > self.tank.max[k] {
                    return Err(CaseError::new(
                        format!("{p}.position"),
                        format!("outside the tank along {}", axis(k)),
                    ));
                }
            }
        }
        if let Some(dt) = self.output.probe_interval {
            positive("output.probe_interval", dt)?;
        }
        if let Some(dt) = self.output.snapshot_interval {
            positive("output.snapshot_interval", dt)?;
        }
        if self.output.snapshot_decimation == Some(0) {
            return Err(CaseError::new(
                "output.snapshot_decimation",
                "must be at least 1 (1 keeps every particle)".to_string(),
            ));
        }
        if let Some(dt) = self.output.body_interval {
            positive("output.body_interval", dt)?;
        }
        let mut body_names = std::collections::HashSet::new();
        if let Some(sym) = &self.symmetry {
            self.validate_symmetry(sym, d)?;
        }
        for (i, b) in self.bodies.iter().enumerate() {
            let p = format!("bodies[{i}]");
            // The shape itself (a degenerate hull, a mesh file that cannot be read) is checked
            // when the scene is built, where it is loaded once (crate::setup).
            b.validate(&p, d)?;
            if !body_names.insert(b.name.clone()) {
                return Err(CaseError::new(
                    format!("{p}.name"),
                    format!("duplicate body name {:?}", b.name),
                ));
            }
            // A body may start above the tank (a drop from a height up to the tank's own height
            // above its top), not beside it.
            for k in 0..d {
                let above = if k == UP {
                    self.tank.max[UP] - self.tank.min[UP]
                } else {
                    0.0
                };
                if b.position[k] < self.tank.min[k] || b.position[k] > self.tank.max[k] + above {
                    return Err(CaseError::new(
                        format!("{p}.position"),
                        format!("outside the tank along {}", axis(k)),
                    ));
                }
            }
        }
        let [lo, hi] = self.guards.density_band;
        if !(lo > 0.0 && lo < 1.0 && hi > 1.0) {
            return Err(CaseError::new(
                "guards.density_band",
                format!("must satisfy 0 < low < 1 < high, got [{lo}, {hi}]"),
            ));
        }
        if let Some(hr) = self.guards.headroom {
            if hr < 0.0 {
                return Err(CaseError::new(
                    "guards.headroom",
                    format!("must not be negative, got {hr}"),
                ));
            }
        }
        Ok(())
    }

    /// Gravity as a D-vector (default −9.81 m/s² along y).
    pub fn gravity<const D: usize>(&self) -> Vect<D> {
        match &self.gravity {
            Some(g) => Vect::<D>::from_fn(|k, _| g[k]),
            None => {
                let mut g = Vect::<D>::zeros();
                g[UP] = -9.81;
                g
            }
        }
    }

    /// Smoothing length h = (h/dp)·dp, h/dp by default the kernel's own
    /// ([`KernelKind::default_h_over_dp`]).
    pub fn smoothing_length(&self) -> Real {
        self.sph
            .h_over_dp
            .unwrap_or(self.sph.kernel.default_h_over_dp(self.dim()))
            * self.particle_spacing
    }

    /// Depth of the deepest fluid column: highest block top minus lowest block bottom (m).
    pub fn still_water_depth(&self) -> Real {
        let top = self
            .fluid
            .blocks
            .iter()
            .map(|b| b.max[UP])
            .fold(Real::MIN, Real::max);
        let bottom = self
            .fluid
            .blocks
            .iter()
            .map(|b| b.min[UP])
            .fold(Real::MAX, Real::min);
        top - bottom
    }

    /// Level of the highest still-water surface (m), the reference of hydrostatic densities.
    pub fn still_water_level(&self) -> Real {
        self.fluid
            .blocks
            .iter()
            .map(|b| b.max[UP])
            .fold(Real::MIN, Real::max)
    }

    /// |g| (m/s²).
    pub fn gravity_magnitude(&self) -> Real {
        match &self.gravity {
            Some(g) => g.iter().map(|x| x * x).sum::<Real>().sqrt(),
            None => 9.81,
        }
    }

    /// c₀ from the case's rule, with the rule in words and the reference speed.
    pub fn sound_speed(&self) -> SoundSpeedChoice {
        let g = self.gravity_magnitude();
        let depth = self.still_water_depth();
        let free_fall = (2.0 * g * depth).sqrt();
        match self.sph.sound_speed {
            SoundSpeed::Explicit { value } => SoundSpeedChoice {
                c0: value,
                rule: format!("explicit: c0 = {value} m/s"),
                v_ref: free_fall,
            },
            SoundSpeed::StillWater { coef } => SoundSpeedChoice {
                c0: coef * (g * depth).sqrt(),
                rule: format!("still water (seed Table 6.1): c0 = {coef}·sqrt(g·{depth:.4} m)"),
                v_ref: free_fall,
            },
            SoundSpeed::Auto { reference_velocity } => {
                let (mut v, mut why) = match reference_velocity {
                    Some(v) => (v, format!("reference velocity {v} m/s")),
                    None => (
                        free_fall,
                        format!("free-fall speed sqrt(2g·{depth:.4} m) = {free_fall:.3} m/s"),
                    ),
                };
                if reference_velocity.is_none() {
                    let surface = self.still_water_level();
                    for b in &self.bodies {
                        let (speed, what) = b.reference_speed(self.dim(), g, surface);
                        if speed > v {
                            v = speed;
                            why = format!("{what} of body {} = {speed:.3} m/s", b.name);
                        }
                    }
                }
                let v = v.max(1e-3);
                SoundSpeedChoice {
                    c0: 10.0 * v,
                    rule: format!("auto: c0 = 10 × {why}"),
                    v_ref: v,
                }
            }
        }
    }

    /// Warnings for tank walls so close to a body that pressure waves from its impact reflect
    /// back within the impact: a wall nearer than c₀T/2, T the impact's duration (for a wedge,
    /// the time for Wagner's wetted half-width to reach the knuckles, b·tanβ/((π/2)V); for
    /// other shapes, the time to immerse their half-width at the entry speed).
    pub fn acoustic_clearance_warnings(&self) -> Vec<String> {
        let c0 = self.sound_speed().c0;
        let g = self.gravity_magnitude();
        let surface = self.still_water_level();
        let d = self.dim();
        let mut out = Vec::new();
        let free_fall = (2.0 * g * self.still_water_depth()).sqrt();
        for b in &self.bodies {
            let (v, _) = b.reference_speed(d, g, surface);
            // Only impacts: a body slower than the fluid's own free-fall speed (a floating or
            // slowly lowered body) makes no acoustic pulse worth the warning.
            if v <= free_fall {
                continue;
            }
            // The impact lasts while the body enters at its entry speed (not the contact-point
            // speed that `reference_speed` may return).
            let entry = b.impact_duration(d, b.entry_speed(g, surface));
            let Some(t) = entry else { continue };
            let need = 0.5 * c0 * t;
            let mut nearest = Real::INFINITY;
            for k in 0..d {
                if k == UP {
                    nearest = nearest.min(surface - self.tank.min[k]);
                } else {
                    // The symmetry plane is no wall: the mirror half lies beyond it.
                    if !(k == 0 && self.symmetry.is_some()) {
                        nearest = nearest.min(b.position[k] - self.tank.min[k]);
                    }
                    nearest = nearest.min(self.tank.max[k] - b.position[k]);
                }
            }
            if nearest < need {
                out.push(format!(
                    "body {}: a tank wall is {nearest:.3} m away, closer than c0·T/2 = {need:.3} m (c0 = {c0:.1} m/s, impact T ≈ {:.2} ms): pressure waves reflect back into the impact; make the tank reach at least {need:.3} m from the body (water depth and each side)",
                    b.name,
                    1e3 * t
                ));
            }
        }
        out
    }

    /// The box outside which a particle counts as lost: the tank with its wall layers, plus
    /// headroom above an open top.
    pub fn domain<const D: usize>(&self) -> (Vect<D>, Vect<D>) {
        let wall = (self.tank.layers as Real + 1.0) * self.particle_spacing;
        let mut lo = Vect::<D>::from_fn(|k, _| self.tank.min[k] - wall);
        let mut hi = Vect::<D>::from_fn(|k, _| self.tank.max[k] + wall);
        if self.tank.open_top {
            let height = self.tank.max[UP] - self.tank.min[UP];
            hi[UP] += self.guards.headroom.unwrap_or(height);
        }
        lo[UP] = lo[UP].min(self.tank.min[UP] - wall);
        (lo, hi)
    }
}

fn axis(k: usize) -> &'static str {
    ["x", "y", "z"][k]
}

fn positive(path: &str, v: Real) -> Result<(), CaseError> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(CaseError::new(
            path,
            format!("must be positive and finite, got {v}"),
        ))
    }
}

/// A name that becomes part of an MCAP topic: non-empty ASCII letters, digits, `_` and `-`.
pub(crate) fn check_topic_name(path: &str, name: &str) -> Result<(), CaseError> {
    if name.is_empty()
        || !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        return Err(CaseError::new(
            path,
            format!("must be non-empty letters, digits, '_' or '-', got {name:?}"),
        ));
    }
    Ok(())
}

fn check_len(path: &str, v: &[Real], d: usize) -> Result<(), CaseError> {
    if v.len() != d {
        return Err(CaseError::new(
            path,
            format!("expected {d} components for a {d}D case, got {}", v.len()),
        ));
    }
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(CaseError::new(
            path,
            format!("components must be finite, got {x}"),
        ));
    }
    Ok(())
}

/// JSON Schema of the case format.
pub fn schema() -> serde_json::Value {
    serde_json::to_value(schemars::schema_for!(Case)).expect("schema serialises")
}
