//! Validation of a parsed case: the values the types alone do not constrain, each error naming
//! its JSON path.

use super::body::{Dof, MotionSpec};
use super::{Case, DampingSpec, SoundSpeed, SymmetrySpec};
use crate::error::CaseError;
use crate::sph::math::{Real, UP};

impl Case {
    /// A half (or quarter) scene must be symmetric: each plane on the tank's low wall along its
    /// axis (x; z of a quarter scene, 3D only), bodies on the planes, unrotated, moving along them.
    fn validate_symmetry(&self, sym: &SymmetrySpec, d: usize) -> Result<(), CaseError> {
        let tol = 1e-9 * self.particle_spacing.max(1e-300);
        let mut planes = vec![(0, "x", "symmetry.plane_x", sym.plane_x)];
        if let Some(z) = sym.plane_z {
            if d != 3 {
                return Err(CaseError::new(
                    "symmetry.plane_z",
                    "a second symmetry plane z = const needs a 3D scene (dimension 3)",
                ));
            }
            planes.push((2, "z", "symmetry.plane_z", z));
        }
        for &(k, name, path, at) in &planes {
            if !at.is_finite() || (self.tank.min[k] - at).abs() > tol {
                return Err(CaseError::new(
                    path,
                    format!(
                        "must equal tank.min[{k}] = {} (the tank's low-{name} wall is the plane), got {at}",
                        self.tank.min[k]
                    ),
                ));
            }
        }
        let scene = if planes.len() == 2 { "quarter" } else { "half" };
        for (i, b) in self.bodies.iter().enumerate() {
            let p = format!("bodies[{i}]");
            for &(k, name, _, at) in &planes {
                if (b.position[k] - at).abs() > tol {
                    return Err(CaseError::new(
                        format!("{p}.position"),
                        format!("a body of a {scene} scene must sit on the symmetry plane {name} = {at}"),
                    ));
                }
            }
            if b.rotation_deg.iter().any(|r| *r != 0.0) {
                return Err(CaseError::new(
                    format!("{p}.rotation_deg"),
                    format!("a body of a {scene} scene cannot be rotated (it must stay symmetric)"),
                ));
            }
            // Along the planes: no component across any of them.
            let along = |v: &[Real]| {
                planes
                    .iter()
                    .all(|&(k, ..)| v.get(k).is_none_or(|x| *x == 0.0))
            };
            let moves_across = match &b.motion {
                MotionSpec::Prescribed { velocity, history } => {
                    velocity.as_ref().is_some_and(|v| !along(v))
                        || history
                            .as_ref()
                            .is_some_and(|h| h.iter().any(|r| r.len() > 1 && !along(&r[1..])))
                }
                MotionSpec::Free {
                    velocity,
                    angular_velocity,
                } => {
                    b.dof(d) != Dof::Heave
                        || velocity.as_ref().is_some_and(|v| !along(v))
                        || angular_velocity
                            .as_ref()
                            .is_some_and(|w| w.iter().any(|x| *x != 0.0))
                }
                _ => false,
            };
            if moves_across {
                let across = if planes.len() == 2 {
                    "no x or z velocity"
                } else {
                    "no x velocity"
                };
                return Err(CaseError::new(
                    format!("{p}.motion"),
                    format!(
                        "a body of a {scene} scene must move along its symmetry planes: {across}, \
                         no rotation, and `dof: heave` for a free body"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Refinement regions: one place each, 1 to 3 levels, fixed boxes inside the tank, bodies
    /// that exist, and no two overlapping regions that ask for different levels.
    fn validate_refinement(&self, d: usize) -> Result<(), CaseError> {
        use crate::sph::refinement::MAX_LEVELS;
        let mut boxes: Vec<(usize, Vec<Real>, Vec<Real>, u8)> = Vec::new();
        for (i, r) in self.refinement.iter().enumerate() {
            let p = format!("refinement[{i}]");
            if r.levels == 0 || r.levels > MAX_LEVELS {
                return Err(CaseError::new(
                    format!("{p}.levels"),
                    format!(
                        "must be 1 to {MAX_LEVELS} (each level halves the spacing), got {}",
                        r.levels
                    ),
                ));
            }
            if !(r.margin >= 0.0 && r.margin.is_finite()) {
                return Err(CaseError::new(
                    format!("{p}.margin"),
                    format!("must be zero or positive and finite, got {}", r.margin),
                ));
            }
            let (lo, hi) = match (&r.around_body, &r.region) {
                (Some(_), Some(_)) | (None, None) => {
                    return Err(CaseError::new(
                        &p,
                        "give exactly one of `around_body` (a body's name) and `region` (a box)",
                    ))
                }
                (Some(name), None) => {
                    let Some(b) = self.bodies.iter().find(|b| &b.name == name) else {
                        return Err(CaseError::new(
                            format!("{p}.around_body"),
                            format!("no body is named {name:?}"),
                        ));
                    };
                    // The body's reach from its origin is not known before its shape is
                    // loaded; its origin grown by the margin stands for it in the overlap test.
                    let lo: Vec<Real> = (0..d).map(|k| b.position[k] - r.margin).collect();
                    let hi: Vec<Real> = (0..d).map(|k| b.position[k] + r.margin).collect();
                    (lo, hi)
                }
                (None, Some(region)) => {
                    if r.margin != 0.0 {
                        return Err(CaseError::new(
                            format!("{p}.margin"),
                            "only a region `around_body` has a margin",
                        ));
                    }
                    check_len(&format!("{p}.region.min"), &region.min, d)?;
                    check_len(&format!("{p}.region.max"), &region.max, d)?;
                    for k in 0..d {
                        if region.min[k] >= region.max[k] {
                            return Err(CaseError::new(
                                format!("{p}.region"),
                                format!("min must be below max along {}", axis(k)),
                            ));
                        }
                        let tol = 1e-9 * self.particle_spacing;
                        if region.min[k] < self.tank.min[k] - tol
                            || region.max[k] > self.tank.max[k] + tol
                        {
                            return Err(CaseError::new(
                                format!("{p}.region"),
                                format!(
                                    "reaches outside the tank along {} (tank {} to {}, region {} to {})",
                                    axis(k),
                                    self.tank.min[k],
                                    self.tank.max[k],
                                    region.min[k],
                                    region.max[k]
                                ),
                            ));
                        }
                    }
                    (region.min.clone(), region.max.clone())
                }
            };
            for (j, blo, bhi, levels) in &boxes {
                let overlap = (0..d).all(|k| lo[k] < bhi[k] && blo[k] < hi[k]);
                if overlap && *levels != r.levels {
                    return Err(CaseError::new(
                        &p,
                        format!(
                            "overlaps refinement[{j}] but asks for {} levels where it asks for {levels}",
                            r.levels
                        ),
                    ));
                }
            }
            boxes.push((i, lo, hi, r.levels));
        }
        Ok(())
    }

    /// The absorbing layers: real walls of the tank (not z in 2D, not an open top, not the
    /// symmetry plane), each once, no wider than half the tank along their axis.
    fn validate_damping(&self, damping: &DampingSpec, d: usize) -> Result<(), CaseError> {
        positive("tank.damping.width", damping.width)?;
        if !(damping.strength >= 0.0 && damping.strength.is_finite()) {
            return Err(CaseError::new(
                "tank.damping.strength",
                format!("must be finite and not negative, got {}", damping.strength),
            ));
        }
        if damping.strength > 0.0 {
            // The layers relax towards hydrostatic below the still-water level, which is the
            // fluid's state at rest only if still water fills the tank up to that level (not a
            // dam break, whose column would be pulled towards a head it does not have).
            // Blocks lie inside the tank, below the level and apart, so equal volumes mean the
            // blocks fill it.
            let level = self.still_water_level();
            let base: Real = (0..d)
                .filter(|&k| k != UP)
                .map(|k| self.tank.max[k] - self.tank.min[k])
                .product();
            let still = base * (level - self.tank.min[UP]);
            let water: Real = self
                .fluid
                .blocks
                .iter()
                .map(|b| (0..d).map(|k| b.max[k] - b.min[k]).product::<Real>())
                .sum();
            if (water - still).abs() > 1e-6 * still {
                return Err(CaseError::new(
                    "tank.damping.strength",
                    format!(
                        "the layers relax the density towards hydrostatic below the still-water \
                         level y = {level} m, which needs the fluid blocks to fill the tank up to \
                         it (they hold {water:.4} of {still:.4} m{}); set strength to 0 to damp \
                         the velocity only",
                        if d == 2 { "²" } else { "³" }
                    ),
                ));
            }
        }
        if let Some(r) = damping.velocity_rate {
            if !(r >= 0.0 && r.is_finite()) {
                return Err(CaseError::new(
                    "tank.damping.velocity_rate",
                    format!("must be finite and not negative, got {r}"),
                ));
            }
        }
        if damping.width < self.particle_spacing {
            return Err(CaseError::new(
                "tank.damping.width",
                format!(
                    "{} m is less than one particle spacing ({} m): no particle would be damped",
                    damping.width, self.particle_spacing
                ),
            ));
        }
        if damping.walls.is_empty() {
            return Err(CaseError::new(
                "tank.damping.walls",
                "no walls: name at least one (x_min, x_max, y_min, ...)",
            ));
        }
        for (i, wall) in damping.walls.iter().enumerate() {
            let p = format!("tank.damping.walls[{i}]");
            let (k, high) = wall.axis_and_side();
            if k >= d {
                return Err(CaseError::new(
                    p,
                    format!("a {d}D tank has no {} wall", wall.name()),
                ));
            }
            if let Some(j) = damping.walls[..i].iter().position(|w| w == wall) {
                return Err(CaseError::new(
                    p,
                    format!(
                        "{} is damped twice (also tank.damping.walls[{j}])",
                        wall.name()
                    ),
                ));
            }
            if k == UP && high && self.tank.open_top {
                return Err(CaseError::new(
                    p,
                    "y_max is the open top (tank.open_top): there is no wall to damp",
                ));
            }
            if !high && self.low_wall_is_plane(k) {
                return Err(CaseError::new(
                    p,
                    format!(
                        "{} is a symmetry plane of this scene: it stands for the mirror image, \
                         which no layer may damp",
                        wall.name()
                    ),
                ));
            }
            let ext = self.tank.max[k] - self.tank.min[k];
            if damping.width > 0.5 * ext {
                return Err(CaseError::new(
                    "tank.damping.width",
                    format!(
                        "{} m is more than half the tank's extent along {} ({ext} m): the layer \
                         of {} would reach past the middle of the tank",
                        damping.width,
                        axis(k),
                        wall.name()
                    ),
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
            if !ext.is_finite() {
                return Err(CaseError::new(
                    "tank.max",
                    format!("the tank's extent along {} is not finite", axis(k)),
                ));
            }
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
            if !super::lattice::is_whole(ext, dp) {
                return Err(CaseError::new(
                    "tank.max",
                    format!(
                        "the tank's extent {ext} m along {} is not a whole number of particle spacings ({dp} m): {n:.4} (Case::lay_on_lattice moves it to the nearest; Case::load and Case::from_json call it)",
                        axis(k)
                    ),
                ));
            }
        }
        if !(3..=MAX_LAYERS).contains(&self.tank.layers) {
            return Err(CaseError::new(
                "tank.layers",
                format!("at least 3 layers of boundary particles are needed to fill the kernel support, and more than {MAX_LAYERS} fill none (the support is at most 9 dp), got {}", self.tank.layers),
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
        // After the blocks: density relaxation reads them.
        if let Some(damping) = &self.tank.damping {
            self.validate_damping(damping, d)?;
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
        if !(sph.viscosity_beta >= 0.0 && sph.viscosity_beta.is_finite()) {
            return Err(CaseError::new(
                "sph.viscosity_beta",
                format!(
                    "must be finite and not negative, got {}",
                    sph.viscosity_beta
                ),
            ));
        }
        if let Some(r) = &sph.riemann {
            if let Some(eta) = r.limiter {
                positive("sph.riemann.limiter", eta)?;
            }
            // The Riemann solver's own dissipation and smoothing replace these terms.
            let why = "must be off with sph.riemann, whose star pressure and velocity carry \
                       the pair's dissipation and density smoothing";
            if sph.viscosity_alpha != 0.0 {
                return Err(CaseError::new(
                    "sph.viscosity_alpha",
                    format!("{why} (set 0)"),
                ));
            }
            if sph.viscosity_beta != 0.0 {
                return Err(CaseError::new(
                    "sph.viscosity_beta",
                    format!("{why} (set 0)"),
                ));
            }
            if sph.density_diffusion.delta().is_some() {
                return Err(CaseError::new(
                    "sph.density_diffusion",
                    format!("{why} (leave it out)"),
                ));
            }
            if sph.thermal_energy {
                return Err(CaseError::new(
                    "sph.thermal_energy",
                    "is not written for sph.riemann's momentum bracket",
                ));
            }
        }
        if let Some(sh) = &sph.shifting {
            if !(sh.anti_clustering >= 0.0 && sh.anti_clustering.is_finite()) {
                return Err(CaseError::new(
                    "sph.shifting.anti_clustering",
                    format!(
                        "must be finite and not negative, got {}",
                        sh.anti_clustering
                    ),
                ));
            }
            if sh.exponent == 0 || sh.exponent > 16 {
                return Err(CaseError::new(
                    "sph.shifting.exponent",
                    format!("must be 1 to 16, got {}", sh.exponent),
                ));
            }
            if !(0.0..=1.0).contains(&sh.surface_lambda) {
                return Err(CaseError::new(
                    "sph.shifting.surface_lambda",
                    format!("must be in [0, 1], got {}", sh.surface_lambda),
                ));
            }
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
            let steps = self.end_time / dt;
            if steps > MAX_STEPS {
                return Err(CaseError::new(
                    "time_step.fixed",
                    format!("end_time / fixed = {steps:.3e} steps, more than {MAX_STEPS:.0e}: the run would never finish"),
                ));
            }
        }
        if let Some(dt) = ts.min {
            positive("time_step.min", dt)?;
        }
        if ts.per_level && ts.integrator != crate::sph::integrator::Integrator::Leapfrog {
            return Err(CaseError::new(
                "time_step.per_level",
                "needs time_step.integrator \"leapfrog\" (the symplectic scheme takes one time step for every particle)",
            ));
        }
        if ts.per_level && sph.thermal_energy {
            return Err(CaseError::new(
                "time_step.per_level",
                "is not available with sph.thermal_energy (the energy is integrated at one time step)",
            ));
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
            if let Some(x) = pr.diameter {
                positive(&format!("{p}.diameter"), x)?;
            }
            if let Some(x) = pr.sample_rate {
                positive(&format!("{p}.sample_rate"), x)?;
            }
            if let Some(n) = &pr.normal {
                check_len(&format!("{p}.normal"), n, d)?;
                if n.iter().all(|&x| x == 0.0) {
                    return Err(CaseError::new(format!("{p}.normal"), "must not be zero"));
                }
                if pr.diameter.is_none() {
                    return Err(CaseError::new(
                        format!("{p}.normal"),
                        "is the orientation of the face of `diameter`, which this probe does not set",
                    ));
                }
            }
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
        if let Some(dt) = self.output.pressure_interval {
            positive("output.pressure_interval", dt)?;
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
            let mut section_names = std::collections::HashSet::new();
            for (j, sec) in b.sections.iter().enumerate() {
                let q = format!("{p}.sections[{j}]");
                check_topic_name(&format!("{q}.name"), &sec.name)?;
                if !section_names.insert(sec.name.clone()) {
                    return Err(CaseError::new(
                        format!("{q}.name"),
                        format!("duplicate section name {:?} in body {:?}", sec.name, b.name),
                    ));
                }
                check_len(&format!("{q}.min"), &sec.min, d)?;
                check_len(&format!("{q}.max"), &sec.max, d)?;
                for k in 0..d {
                    if !(sec.min[k].is_finite() && sec.max[k].is_finite()) {
                        return Err(CaseError::new(
                            format!("{q}.max"),
                            format!("the section's bounds along {} are not finite", axis(k)),
                        ));
                    }
                    if sec.max[k] <= sec.min[k] {
                        return Err(CaseError::new(
                            format!("{q}.max"),
                            format!(
                                "must exceed min along {} ({} ≤ {})",
                                axis(k),
                                sec.max[k],
                                sec.min[k]
                            ),
                        ));
                    }
                }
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
        // After the bodies: it reads their positions, which must have been checked first.
        if let Some(sym) = &self.symmetry {
            self.validate_symmetry(sym, d)?;
        }
        self.validate_refinement(d)?;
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
}

/// Most boundary-particle layers a tank or body may have: the kernel support is at most
/// κ·(h/dp) = 3 × 3 = 9 spacings, so more layers only cost memory (and seeding time).
pub(crate) const MAX_LAYERS: usize = 32;

/// Most steps a fixed time step may take to `end_time` (at a microsecond a step, 11 days).
const MAX_STEPS: Real = 1e12;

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
