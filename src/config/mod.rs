//! The case file: JSON in SI units mapped onto documented parameter structs.
//!
//! Every struct denies unknown fields, so a typo is an error naming its JSON path rather than a
//! silently ignored value. [`Case::from_json`] parses and validates; [`Case::derive`] turns the
//! case into the numbers a run uses (h, c₀ and the rule that gave it, dt, domain).

pub mod body;
mod derive;
mod lattice;
pub use derive::{RefinementProposal, PROPOSED_COARSE_FRACTION, PROPOSED_MARGIN_HALF_WIDTHS};
pub use lattice::{LatticeMove, MoveKind};
pub mod size;
mod validate;

pub(crate) use validate::check_topic_name;

use crate::error::{CaseError, Error};
use crate::sph::integrator::Integrator;
use crate::sph::kernel::{GradientCorrection, KernelKind};
use crate::sph::math::Real;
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
    /// Run half of a scene that is symmetric about a plane x = const, or in 3D a quarter of one
    /// symmetric also about z = const (see [`SymmetrySpec`]).
    #[serde(default)]
    pub symmetry: Option<SymmetrySpec>,
    /// Regions of finer particles (see [`RefinementSpec`]); none: uniform spacing.
    #[serde(default)]
    pub refinement: Vec<RefinementSpec>,
    /// Directory that relative file names in the case (mesh files) are taken from: the case
    /// file's directory for [`Case::load`], the current directory for [`Case::from_json`].
    #[serde(skip)]
    #[schemars(skip)]
    pub base_dir: std::path::PathBuf,
    /// The faces that [`Case::lay_on_lattice`] moved when the case was read (none when every
    /// extent was a whole number of spacings); `splashdown check` prints them.
    #[serde(skip)]
    #[schemars(skip)]
    pub lattice_moves: Vec<LatticeMove>,
}

/// Half a symmetric scene: the tank's wall at x = `plane_x` (its `min[0]`) stands for the
/// mirror image. Its wall particles take the extrapolated (or dynamic) pressure of the fluid
/// beside them, so the fluid does not cross the plane and slides along it, as in the full
/// scene. Each body must straddle the plane (origin on it, not rotated) and move along it; only
/// its half at x ≥ `plane_x` is seeded, and its recorded force and torque are the whole body's:
/// the half's force with F_x = 0 and the plane-parallel components doubled, and its torque's
/// x component doubled (the others cancel). A free body keeps its whole mass and inertia.
///
/// With `plane_z` as well (3D), a quarter scene: the tank's wall at z = `plane_z` (its
/// `min[2]`) is a second such plane, bodies straddle both (only their part at x ≥ `plane_x`,
/// z ≥ `plane_z` is seeded) and move along both (heave only), and recorded forces, torques and
/// energies are again the whole scene's ([`crate::sph::mirror::Mirrors::whole`]; the walls beyond the planes are the images of
/// the particles in front of them, [`crate::sph::mirror::Images`]).
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SymmetrySpec {
    /// Position of the symmetry plane on x (m); must equal `tank.min[0]`.
    pub plane_x: Real,
    /// Position of a second symmetry plane on z (m; 3D only); must equal `tank.min[2]`.
    /// None: the scene is cut by the x plane only (a half scene).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plane_z: Option<Real>,
    /// What the walls on the planes are (see [`SymmetryModel`]); default `mirror` in 3D,
    /// `wall` in 2D.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<SymmetryModel>,
}

/// How a symmetry plane stands for the mirror half. Measured, mean impact force of the cut
/// scene against the whole one (`tests/symmetry.rs`, `tests/symmetry_3d.rs`):
///
/// | scene | `wall` | `mirror` |
/// |---|---|---|
/// | 3D cone, dp = R/10, half / quarter | −5.4 % / −11.7 % | +0.21 % / +0.39 % |
/// | 2D 30° wedge, dp = 10 mm, half | −2.8 % | −0.63 % |
///
/// and the force coefficient C of the damped 30° wedge (`cases/wedge30_constant_speed_damped_2d.json`)
/// at dp = 10, 7.07 and 5 mm: whole scene −17.6, −9.0, −0.4 % of the similarity solution;
/// half with `wall` −11.2, −4.6, +0.8 %; half with `mirror` −12.7, −9.0, +3.4 % (the fit of C
/// carries the force's 10–18 % acoustic noise, so these differ within it). In 3D the wall's
/// loss is beyond doubt and `mirror` is the default; in 2D neither is closer on every
/// measure, and `wall`, with which the 2D validation was made, stays the default.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum SymmetryModel {
    /// The tank's wall particles on the plane, at rest, with the wall model's pressure; a body
    /// is seeded in the simulated part only.
    Wall,
    /// The wall particles beyond the plane are the mirror image of the water
    /// (`sph::mirror::Images`), and a body is seeded as far beyond the plane as the fluid
    /// reaches, so the part's water meets the body's image.
    Mirror,
}

/// A region where particles are finer than `particle_spacing`: each level halves the spacing
/// (and h, and the particle mass by 2^D). Fluid and tank-wall particles that enter the region
/// split into 2^D daughters (`sph::refinement`, which gives the method and its sources); the
/// region is surrounded by a band of each coarser level, so the spacing never jumps by more
/// than a factor 2. A body inside a region is seeded at the spacing of the finest region that
/// holds it. Exactly one of `around_body` and `region`.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RefinementSpec {
    /// Name of the body whose bounding box, grown by `margin`, is the region; the region
    /// follows the body as it moves and turns.
    #[serde(default)]
    pub around_body: Option<String>,
    /// A fixed box instead (m).
    #[serde(default)]
    pub region: Option<BlockSpec>,
    /// Margin around the body's bounding box (m); `around_body` only.
    #[serde(default)]
    pub margin: Real,
    /// Levels of refinement in the region, 1 to 3: its spacing is particle_spacing / 2^levels.
    pub levels: u8,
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
    /// Inner upper corner (m). An extent that is not a whole number of particle spacings is laid
    /// out on the nearest whole number when the case is read ([`Case::lay_on_lattice`]).
    pub max: Vec<Real>,
    /// Layers of boundary particles (at least 3, so the kernel support is always full).
    #[serde(default = "default_layers")]
    pub layers: usize,
    /// No wall on the top face.
    #[serde(default = "default_true")]
    pub open_top: bool,
    /// Absorbing layers along chosen walls (see [`DampingSpec`]); none when absent.
    #[serde(default)]
    pub damping: Option<DampingSpec>,
}

/// An absorbing far field: layers of width `width` along `walls` in which the fluid relaxes
/// towards hydrostatic density and rest at the rates σ = β s², s ∈ [0, 1] the depth into the
/// layer (`sph::physics::damping`, whose doc gives the formulation and why the density carries
/// the acoustic absorption). The density rate absorbs the impact's pressure waves, the velocity
/// rate free-surface waves.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DampingSpec {
    /// Width of each layer, measured from the tank's inner face into the fluid (m); at least
    /// one particle spacing, at most half the tank's extent along the wall's axis.
    pub width: Real,
    /// The damped walls, each once: `x_min`, `x_max`, `y_min`, `y_max` (a closed top only),
    /// `z_min`, `z_max` (3D). Not the symmetry plane of a half scene (`x_min` there).
    pub walls: Vec<TankWall>,
    /// Dimensionless strength k of the density relaxation, β_ρ = k·c₀/width (1/s). Default 4,
    /// the best of 1, 2, 3, 4, 6, 12 and 30 on the 30° wedge at 5 m/s in a half-size tank
    /// (the scene of tests/validate_damping.rs at dp = 10 mm, width 0.2 m; relative L2 of the
    /// force 8.5, 4.6, 2.7, 1.7, 2.6, 5.4 and 8.1 %; at width 0.3 m and at dp = 5 mm 4 was
    /// best too): weaker lets the wall behind reflect, stronger makes the layer a
    /// pressure-release surface at its inner edge. The best k grows with c₀: with c₀ doubled
    /// (272 m/s) it was 6 to 8 (1.9 %; 4 gave 4.0 %). 0 turns the density relaxation off (for
    /// a scene not filled with still water to one level, a dam break, which validation
    /// requires).
    #[serde(default = "default_damping_strength")]
    pub strength: Real,
    /// Velocity damping rate β_v at the wall (1/s); default 2.25·sqrt(g/(π·width)), which takes
    /// a deep-water wave of length 2·width (group speed ½·sqrt(g·width/π)) across the layer and
    /// back to e⁻³ ≈ 5 % of its amplitude (about 9 /s for a 0.2 m layer, DualSPHysics' 10 /s).
    /// 0 turns it off.
    #[serde(default)]
    pub velocity_rate: Option<Real>,
}

fn default_damping_strength() -> Real {
    4.0
}

impl DampingSpec {
    /// β_v (1/s): `velocity_rate`, or its default for gravity `g` (m/s²).
    pub fn velocity_rate(&self, g: Real) -> Real {
        self.velocity_rate
            .unwrap_or_else(|| 2.25 * (g / (std::f64::consts::PI * self.width)).sqrt())
    }
}

/// A face of the tank's inner box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum TankWall {
    XMin,
    XMax,
    YMin,
    YMax,
    ZMin,
    ZMax,
}

impl TankWall {
    /// The wall's axis (0 = x, 1 = y, 2 = z) and whether it is the high face.
    pub fn axis_and_side(self) -> (usize, bool) {
        match self {
            TankWall::XMin => (0, false),
            TankWall::XMax => (0, true),
            TankWall::YMin => (1, false),
            TankWall::YMax => (1, true),
            TankWall::ZMin => (2, false),
            TankWall::ZMax => (2, true),
        }
    }

    /// The low and high walls of axis `k` (0 = x, 1 = y, 2 = z).
    pub fn of_axis(k: usize) -> (TankWall, TankWall) {
        match k {
            0 => (TankWall::XMin, TankWall::XMax),
            1 => (TankWall::YMin, TankWall::YMax),
            _ => (TankWall::ZMin, TankWall::ZMax),
        }
    }

    /// The name used in case files (`x_min`, ...).
    pub fn name(self) -> &'static str {
        match self {
            TankWall::XMin => "x_min",
            TankWall::XMax => "x_max",
            TankWall::YMin => "y_min",
            TankWall::YMax => "y_max",
            TankWall::ZMin => "z_min",
            TankWall::ZMax => "z_max",
        }
    }
}

fn default_layers() -> usize {
    3
}
impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            probe_interval: None,
            body_interval: None,
            pressure_interval: None,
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
    /// Monaghan's quadratic viscosity β (Π_ij's β μ_ij² term, Monaghan 1992); 0, the default,
    /// leaves it out. It acts on pairs closing fast (μ_ij is about their closing speed), such as
    /// particles colliding at an under-resolved jet root, and little on the bulk flow.
    #[serde(default)]
    pub viscosity_beta: Real,
    /// Factor on α (and β) between fluid and boundary particles (walls and bodies); DualSPHysics'
    /// ViscoBoundFactor.
    #[serde(default = "default_boundary_viscosity")]
    pub boundary_viscosity_factor: Real,
    #[serde(default)]
    pub density_diffusion: DensityDiffusion,
    /// Riemann-solver SPH (`sph::physics::riemann`): each pair's pressure and velocity from a
    /// linearised Riemann problem between its particles with a low-dissipation limiter
    /// [Zhang, Hu & Adams 2017], in place of the pressure bracket, the artificial viscosity
    /// and density diffusion, which must then be off (`viscosity_alpha` and
    /// `viscosity_beta` 0, no `density_diffusion`). Off when absent.
    #[serde(default)]
    pub riemann: Option<RiemannSpec>,
    /// Particle shifting of every fluid particle with δ⁺-SPH's law (Sun et al. 2017;
    /// `sph::physics::shifting::delta_plus_shift`), tangential near the free surface; it then
    /// also does the refinement interfaces' shifting. Off when absent (shifting at level
    /// interfaces only).
    #[serde(default)]
    pub shifting: Option<ShiftingSpec>,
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
    /// Correction of the kernel gradient: `none` (default) or `lattice`, ∇W divided by the
    /// kernel's second moment on the initial lattice so that still water stands on ρ₀g
    /// ([`GradientCorrection::Lattice`]).
    #[serde(default)]
    pub gradient_correction: GradientCorrection,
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
            viscosity_beta: 0.0,
            boundary_viscosity_factor: default_boundary_viscosity(),
            density_diffusion: DensityDiffusion::default(),
            riemann: None,
            shifting: None,
            xsph_epsilon: None,
            shepard_every: None,
            thermal_energy: false,
            gradient_correction: GradientCorrection::default(),
            wall_model: WallModel::default(),
        }
    }
}

/// The Riemann solver's settings (`sph.riemann`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RiemannSpec {
    /// η of the limiter β = min(η max(U_L − U_R, 0)/c̄, 1) on the star pressure's dissipation;
    /// default 3 (Zhang, Hu & Adams 2017). Larger dissipates more at a given closing speed;
    /// `null` takes none (β = 1: the full acoustic dissipation ½Z(U_L − U_R) on every closing
    /// pair, the "dissipative" solver), which is what keeps still water still (the
    /// hydrostatic tank after 10 s: 0.00030 m/s with it, 0.014 m/s at η = 3, 0.007 at 300).
    #[serde(default = "default_riemann_limiter")]
    pub limiter: Option<Real>,
}

fn default_riemann_limiter() -> Option<Real> {
    Some(3.0)
}

/// δ⁺-SPH's particle shifting (`sph.shifting`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ShiftingSpec {
    /// R of the anti-clustering term 1 + R (W_ij/W(Δx))^n; default 0.2 (Sun et al. 2017).
    #[serde(default = "default_shift_r")]
    pub anti_clustering: Real,
    /// n of that term; default 4.
    #[serde(default = "default_shift_n")]
    pub exponent: u32,
    /// Particles whose renormalisation matrix's smallest eigenvalue is below this are near the
    /// free surface and shift along it only; default 0.75 (about ½ on the surface, 1 inside).
    #[serde(default = "default_shift_lambda")]
    pub surface_lambda: Real,
}

fn default_shift_r() -> Real {
    0.2
}

fn default_shift_n() -> u32 {
    4
}

fn default_shift_lambda() -> Real {
    0.75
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
    /// With refinement: each level advances with its own time step, 2^(L−ℓ) times the
    /// finest level's dt for a particle of level ℓ of L (hierarchical time bins), instead of
    /// the whole scene at the finest particles' dt; boundary particles and bodies take the
    /// finest dt. Leapfrog only; not with thermal energy. Default false.
    #[serde(default)]
    pub per_level: bool,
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
            per_level: false,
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
    /// Diameter of the transducer's face (m): the probe reads the mean pressure over a patch
    /// of the wall of this size centred on it, a segment in 2D and a disc in 3D, across
    /// `normal` (sampled every half particle spacing; a dry part of the face reads 0). Default:
    /// a point.
    #[serde(default)]
    pub diameter: Option<Real>,
    /// The wall's normal at the probe, one component per dimension (in the body's frame when
    /// `body` is given; its length does not matter), which the face of `diameter` lies across.
    /// Default: the normal of the nearest point of the body's surface for a probe on a body,
    /// of the nearest tank wall for the others.
    #[serde(default)]
    pub normal: Option<Vec<Real>>,
    /// Sampling rate (Hz): the probe is read every time step and each sample is the mean over
    /// the sample period ending at its time, as a transducer's acquisition integrates (a box
    /// filter: it lags half a period behind a point sample). Default: point samples every
    /// `output.probe_interval`.
    #[serde(default)]
    pub sample_rate: Option<Real>,
}

/// What is recorded and how often.
#[derive(Debug, Clone, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Probe sampling interval (s); default 1/500 of the run (`end_time`, or `--end-time`).
    #[serde(default)]
    pub probe_interval: Option<Real>,
    /// Body wrench and state sampling interval (s); default every step, which resolves a
    /// slamming peak.
    #[serde(default)]
    pub body_interval: Option<Real>,
    /// Body-surface pressure sampling interval (s, the `/bodies/<name>/pressure` topics);
    /// default the probe interval in 2D and the snapshot interval in 3D (a 3D surface holds
    /// thousands of points).
    #[serde(default)]
    pub pressure_interval: Option<Real>,
    /// Whether to record particle snapshots and body frames for a viewer (`/scene/...`,
    /// `/bodies/<name>/frame|shape`); default true.
    #[serde(default = "default_true")]
    pub snapshots: bool,
    /// Particle snapshot interval (s); default 1/200 of the run (`end_time`, or `--end-time`):
    /// about 200 frames a run.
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
        case.lattice_moves = case.lay_on_lattice();
        case.validate()?;
        Ok(case)
    }

    /// The symmetry planes that cut this scene (none, x, or x and z).
    pub fn mirrors(&self) -> crate::sph::mirror::Mirrors {
        let model = self.symmetry.as_ref().map(|s| {
            s.model.unwrap_or(if self.dim() == 3 {
                SymmetryModel::Mirror
            } else {
                SymmetryModel::Wall
            })
        });
        crate::sph::mirror::Mirrors {
            x: self.symmetry.as_ref().map(|s| s.plane_x),
            z: self.symmetry.as_ref().and_then(|s| s.plane_z),
            images: model == Some(SymmetryModel::Mirror),
        }
    }

    /// Whether the tank's low wall along axis `k` is a symmetry plane (x, or z of a quarter
    /// scene), which stands for the mirror image and is no wall to reflect or damp.
    pub fn low_wall_is_plane(&self, k: usize) -> bool {
        let m = self.mirrors();
        (k == 0 && m.x.is_some()) || (k == 2 && m.z.is_some())
    }

    pub fn dim(&self) -> usize {
        self.dimension as usize
    }
}

/// JSON Schema of the case format.
pub fn schema() -> serde_json::Value {
    serde_json::to_value(schemars::schema_for!(Case)).expect("schema serialises")
}
