//! Error metrics of a recorded run against a shipped reference ([`crate::post::reference`]).
//!
//! | reference | run | metrics |
//! |---|---|---|
//! | `zhao1996_wedge30_drop` | a 2D wedge drop (free fall or imposed velocity) | peak section force (1 ms moving average) and its time against the nonlinear 2D prediction and the measurement, relative L2 of the force over the first 20 ms, velocity at 10 and 20 ms, force onset |
//! | `boom2024_cone_drop` | a 3D free drop of a cone-nosed body (`cone` with `cylinder_length`) | peak force (0.25 ms mean, the accelerometer's sampling) and its coefficient against the mean of the measured repeats' peaks for the cone's half-angle and the drop height of the run's contact speed, the time of the peak, relative L2 of the force against the measured ensemble mean, the speed lost by the peak |
//! | `wedge_constant_speed` | a 2D wedge at constant speed | force coefficient C = F/(ρV³t) fitted over the self-similar phase against the similarity solution (and Wagner, von Kármán), apparent contact offset t₀, Cp_max of body-attached probes |
//!
//! Time is counted from geometric keel contact, found in the recorded body state: the moment
//! the body's lowest point (its origin plus the bottom of its shape; the keel of a wedge or a
//! cone is the origin) falls to the still-water level.

use crate::config::body::ShapeSpec;
use crate::config::Case;
use crate::io::replay::Recording;
use crate::post::analysis::{
    first_fall_to, first_rise_above, interp, linear_fit, peak, plateau_centre, relative_l2,
    resample, smooth,
};
use crate::post::reference::{self, ZHAO1996_SECTION};
use serde::Serialize;

/// The references `compare` knows, with a line on each.
pub const REFERENCES: &[(&str, &str)] = &[
    (
        "zhao1996_wedge30_drop",
        "Zhao, Faltinsen & Aarsnes (1996) 30° wedge drop: force on the 0.2 m section (measured and nonlinear 2D) and velocity",
    ),
    (
        "wedge_constant_speed",
        "constant-speed wedge: similarity solution (Zhao & Faltinsen 1993), Wagner and von Kármán force coefficients, Cp_max",
    ),
    (
        "boom2024_cone_drop",
        "Boom, Truscott, Fish & Habtour (2024) free drops of a cone-nosed cylinder (R = 26 mm): measured peak force and force history",
    ),
];

/// One figure of merit.
#[derive(Debug, Clone, Serialize)]
pub struct Metric {
    pub name: String,
    pub unit: String,
    /// The run's value.
    pub value: f64,
    /// The reference's value, where there is one.
    pub reference: Option<f64>,
    /// 100·(value/reference − 1), or for metrics that are already errors, None.
    pub error_percent: Option<f64>,
}

impl Metric {
    fn against(name: &str, unit: &str, value: f64, reference: f64) -> Self {
        Self {
            name: name.into(),
            unit: unit.into(),
            value,
            reference: Some(reference),
            error_percent: Some(100.0 * (value / reference - 1.0)),
        }
    }
    fn plain(name: &str, unit: &str, value: f64) -> Self {
        Self {
            name: name.into(),
            unit: unit.into(),
            value,
            reference: None,
            error_percent: None,
        }
    }
}

/// Curves for a figure: label, (t, value) points, unit of the values.
#[derive(Debug, Clone, Serialize)]
pub struct Curve {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

/// Pressure profiles at several instants and the reference's peak (z_max/(Vt), Cp_max).
pub type Profiles = (Vec<Curve>, Option<(f64, f64)>);

/// The label of a run's window-mean pressure profile among its [`Profiles`].
const WINDOW_MEAN: &str = "window mean";

/// A run compared with a reference.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    pub reference: String,
    pub recording: String,
    pub case: String,
    pub body: String,
    /// Keel contact time in the run's clock (s); the metrics' times are counted from it.
    pub contact_time: f64,
    pub metrics: Vec<Metric>,
    /// How close the run is, in one line of the reference's headline metrics
    /// ([`HEADLINES`]); printed first.
    pub headline: Option<String>,
    /// The reference file's provenance lines.
    pub provenance: Vec<String>,
    /// Force curves after contact (run and reference), for plotting.
    #[serde(skip)]
    pub force: (String, Vec<Curve>),
    /// Velocity curves after contact, where the reference has one.
    #[serde(skip)]
    pub velocity: Option<(String, Vec<Curve>)>,
    /// Pressure profiles along the body, p/(½ρV²) against z/(Vt), at several times, where the
    /// reference has a similarity profile, with the reference's (z_max/(Vt), Cp_max).
    #[serde(skip)]
    pub profiles: Option<Profiles>,
    /// How many other runs' curves [`Comparison::overlay`] has added to the panels.
    #[serde(skip)]
    pub overlays: usize,
}

impl Comparison {
    /// Adds the run curve of `other` (a comparison of another recording with the same
    /// reference) to this one's force and velocity panels, after the runs already there and
    /// before the reference curves, each run's curve labelled with its recording's file name
    /// (without extension; the case name when there is none).
    pub fn overlay(&mut self, other: &Comparison) {
        let name = |c: &Comparison| {
            std::path::Path::new(&c.recording)
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| c.case.clone())
        };
        let (mine_name, their_name) = (name(self), name(other));
        let named = |run: &str, c: &Curve| Curve {
            label: if c.label.starts_with(&format!("{run}: ")) {
                c.label.clone()
            } else {
                format!("{run}: {}", c.label)
            },
            points: c.points.clone(),
        };
        let runs = 1 + self.overlays;
        let mut panels = vec![(&mut self.force.1, &other.force.1)];
        if let (Some((_, mine)), Some((_, theirs))) = (&mut self.velocity, &other.velocity) {
            panels.push((mine, theirs));
        }
        for (mine, theirs) in panels {
            if let Some(first) = mine.first_mut() {
                *first = named(&mine_name, first);
            }
            if let Some(run) = theirs.first() {
                mine.insert(runs.min(mine.len()), named(&their_name, run));
            }
        }
        // The profile panel compares the runs' window-mean profiles: at the first overlay it
        // drops this run's instants, then takes each other run's mean.
        let mean_of = |p: &Profiles| p.0.iter().find(|c| c.label == WINDOW_MEAN).cloned();
        if let (Some(mine), Some(theirs)) = (&mut self.profiles, &other.profiles) {
            if self.overlays == 0 {
                mine.0 = mean_of(mine)
                    .map(|c| named(&mine_name, &c))
                    .into_iter()
                    .collect();
            }
            if let Some(c) = mean_of(theirs) {
                mine.0.push(named(&their_name, &c));
            }
        }
        self.overlays += 1;
    }
}

impl std::fmt::Display for Comparison {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "{} (body {}) against {}; t from keel contact at {:.3} ms",
            self.case,
            self.body,
            self.reference,
            1e3 * self.contact_time
        )?;
        if let Some(h) = &self.headline {
            writeln!(f, "  {h}")?;
        }
        for m in &self.metrics {
            write!(f, "  {:<58} {:>11.4} {:<4}", m.name, m.value, m.unit)?;
            if let Some(r) = m.reference {
                write!(f, "  reference {r:>10.4}")?;
            }
            if let Some(e) = m.error_percent {
                write!(f, "  ({e:+.1} %)")?;
            }
            writeln!(f)?;
        }
        Ok(())
    }
}

/// What went wrong comparing.
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    #[error("unknown reference '{name}'; known: {}", REFERENCES.iter().map(|r| r.0).collect::<Vec<_>>().join(", "))]
    UnknownReference { name: String },
    #[error("{0}")]
    Run(String),
    /// Boxed: the library error is large, and it is the rare case here.
    #[error(transparent)]
    Read(Box<crate::error::Error>),
}

impl From<crate::error::Error> for CompareError {
    fn from(e: crate::error::Error) -> Self {
        CompareError::Read(Box::new(e))
    }
}

/// Compares the recording with the named reference, on body `body` (default the first).
pub fn compare(
    rec: &Recording,
    name: &str,
    body: Option<&str>,
) -> Result<Comparison, CompareError> {
    if !REFERENCES.iter().any(|r| r.0 == name) {
        return Err(CompareError::UnknownReference { name: name.into() });
    }
    let case = rec.case()?;
    let run = RunData::new(rec, &case, body)?;
    let mut c = match name {
        "zhao1996_wedge30_drop" => zhao1996(&run, rec, zhao1996_section_force(&run)?),
        "boom2024_cone_drop" => boom2024_cone_drop(&run, &case)?,
        _ => wedge_constant_speed(&run, &case, rec)?,
    };
    c.headline = headline(name, &c.metrics);
    c.reference = name.into();
    c.recording = rec.path.display().to_string();
    c.case = case.name.clone();
    Ok(c)
}

/// Each reference's headline: what its errors are measured against, and the metrics a user
/// reads first (the peak section force and its time for the Zhao drop, C for a wedge).
pub const HEADLINES: &[(&str, &str, &[&str])] = &[
    (
        "zhao1996_wedge30_drop",
        "the nonlinear 2D prediction",
        &[
            "peak section force vs nonlinear 2D (1 ms mean)",
            "time of peak plateau vs nonlinear 2D",
        ],
    ),
    (
        "wedge_constant_speed",
        "the similarity solution",
        &["force coefficient C vs similarity solution"],
    ),
    (
        "boom2024_cone_drop",
        "the measured drops",
        &["peak force vs measured (0.25 ms mean)"],
    ),
];

/// "how close: within E % of <what> (<metric> ±e %, ...)", E the largest |error| of the
/// reference's headline metrics that the run has; None when it has none of them.
fn headline(reference: &str, metrics: &[Metric]) -> Option<String> {
    let (_, what, names) = HEADLINES.iter().find(|h| h.0 == reference)?;
    let found: Vec<(&str, f64)> = names
        .iter()
        .filter_map(|n| {
            let m = metrics.iter().find(|m| m.name == *n)?;
            Some((*n, m.error_percent?))
        })
        .collect();
    let worst = found.iter().map(|(_, e)| e.abs()).reduce(f64::max)?;
    let parts: Vec<String> = found
        .iter()
        .map(|(n, e)| {
            let short = n.split(" vs ").next().unwrap_or(n);
            format!("{short} {e:+.1} %")
        })
        .collect();
    Some(format!(
        "how close: within {worst:.1} % of {what} ({})",
        parts.join(", ")
    ))
}

/// The histories of one body, with time counted from keel contact.
struct RunData {
    body: String,
    contact: f64,
    /// Vertical hydrodynamic force (N, or N/m in 2D).
    force: Vec<(f64, f64)>,
    /// The vertical force on the body's section named `measuring`, when it has one (N, or
    /// N/m in 2D).
    measuring: Option<Vec<(f64, f64)>>,
    /// Downward speed (m/s).
    speed: Vec<(f64, f64)>,
    /// The viscous part of `force` (`force_viscous.y`), when the recording has it.
    viscous: Option<Vec<(f64, f64)>>,
    dim: usize,
}

impl RunData {
    /// The viscous share of the vertical force over `t1..t2` (from contact): the time integral
    /// of `force_viscous.y` over that of `force.y`, as a metric (None for a recording without
    /// the split, or a window without force).
    fn viscous_share(&self, t1: f64, t2: f64, window: &str) -> Option<Metric> {
        let viscous = self.viscous.as_ref()?;
        let integral = |s: &[(f64, f64)]| {
            s.windows(2)
                .filter(|w| w[0].0 >= t1 && w[1].0 <= t2)
                .map(|w| 0.5 * (w[0].1 + w[1].1) * (w[1].0 - w[0].0))
                .sum::<f64>()
        };
        let total = integral(&self.force);
        (total != 0.0).then(|| {
            Metric::plain(
                &format!("viscous share of the vertical force, {window}"),
                "%",
                100.0 * integral(viscous) / total,
            )
        })
    }
}

impl RunData {
    fn new(rec: &Recording, case: &Case, body: Option<&str>) -> Result<Self, CompareError> {
        let spec = match body {
            Some(b) => case.bodies.iter().find(|s| s.name == b),
            None => case.bodies.first(),
        }
        .ok_or_else(|| {
            CompareError::Run(match body {
                Some(b) => format!("the run has no body named '{b}'"),
                None => "the run has no body".into(),
            })
        })?;
        let topic = |t: &str| {
            rec.history(&format!("/bodies/{}/{t}", spec.name))
                .ok_or_else(|| CompareError::Run(format!("no /bodies/{}/{t} topic", spec.name)))
        };
        let (wrench, state) = (topic("wrench")?, topic("state")?);
        // The body's lowest point: its origin plus the bottom of its shape's bounds (the keel
        // of a wedge or cone is the origin itself), the body taken as not rotated.
        let bottom = rec
            .metadata
            .get("splashdown.bodies")
            .and_then(|m| m.get(&spec.name))
            .and_then(|j| serde_json::from_str::<serde_json::Value>(j).ok())
            .and_then(|v| v["bounds_min"][1].as_f64())
            .ok_or_else(|| {
                CompareError::Run(format!(
                    "no extent of body '{}' in the recording's splashdown.bodies metadata (recorded by an older splashdown?)",
                    spec.name
                ))
            })?;
        let keel: Vec<(f64, f64)> = state
            .series("position.y")
            .into_iter()
            .map(|(t, y)| (t, y + bottom))
            .collect();
        let contact = first_fall_to(&keel, case.still_water_level()).ok_or_else(|| {
            CompareError::Run(format!(
                "body '{}' never reaches the still-water level {:.4} m in this recording",
                spec.name,
                case.still_water_level()
            ))
        })?;
        let shift =
            |s: Vec<(f64, f64)>, k: f64| s.into_iter().map(|(t, v)| (t - contact, k * v)).collect();
        Ok(Self {
            body: spec.name.clone(),
            contact,
            force: shift(wrench.series("force.y"), 1.0),
            measuring: rec
                .history(&format!("/bodies/{}/sections/measuring/wrench", spec.name))
                .map(|h| shift(h.series("force.y"), 1.0)),
            speed: shift(state.series("linear_velocity.y"), -1.0),
            viscous: wrench
                .has_field("force_viscous")
                .then(|| shift(wrench.series("force_viscous.y"), 1.0)),
            dim: case.dim(),
        })
    }
}

fn base(run: &RunData, file: &str) -> Comparison {
    Comparison {
        reference: String::new(),
        recording: String::new(),
        case: String::new(),
        body: run.body.clone(),
        contact_time: run.contact,
        metrics: Vec::new(),
        headline: None,
        provenance: reference::provenance(file)
            .iter()
            .map(|s| s.to_string())
            .collect(),
        force: (String::new(), Vec::new()),
        velocity: None,
        profiles: None,
        overlays: 0,
    }
}

/// The level, as a fraction of the peak of the 1 ms mean force, above which the force is on its
/// peak plateau ("time of peak plateau": the plateau's time-weighted centre,
/// `analysis::plateau_centre`). Why a plateau and not the maximum: the SPH force's 1 ms mean
/// carries a ripple of ±2–3 % with a period of about 2 ms at dp = 2.5 mm (±6 %, 3.5 ms at
/// 5 mm) on a top that stays within 5 % of its peak from about 12 to 16.5 ms, so the time of
/// its maximum is the time of the highest crest: the uniform dp sweep gave −10.6, −13.1 and
/// −6.1 % at 5, 3.54 and 2.5 mm, and a change of the refined run that moved its force by 0.2 %
/// moved it from +2.6 to −10.1 %. 97 % lies below the ripple's troughs at 2.5 mm; the
/// centres at 95 and 98 % differ from it by less than 0.6 ms on the 2.5 mm runs. On the
/// digitised nonlinear 2D curve the same measure gives 14.84 ms (its maximum: 15.5 ms).
pub const PLATEAU_FRACTION: f64 = 0.97;

/// The force compared with the Zhao 1996 measuring section's: the body's section named
/// `measuring` when it has one (the 0.2 m middle section of a 3D rig; in 2D per metre, scaled
/// to 0.2 m), else a 2D section's per-metre force scaled to 0.2 m. A 3D body without such a
/// section is refused: its whole force is not the section's.
fn zhao1996_section_force(run: &RunData) -> Result<Vec<(f64, f64)>, CompareError> {
    let (force, scale) = match (&run.measuring, run.dim) {
        (Some(m), 2) => (m, ZHAO1996_SECTION),
        (Some(m), _) => (m, 1.0),
        (None, 2) => (&run.force, ZHAO1996_SECTION),
        (None, _) => {
            return Err(CompareError::Run(format!(
                "body '{}' of this 3D run has no section named 'measuring' (bodies[].sections): the drop test measured the force on its 0.2 m middle section, not on the whole model",
                run.body
            )))
        }
    };
    Ok(force.iter().map(|&(t, f)| (t, scale * f)).collect())
}

/// Zhao 1996 drop metrics on the measuring section's force ([`zhao1996_section_force`]).
fn zhao1996(run: &RunData, rec: &Recording, force: Vec<(f64, f64)>) -> Comparison {
    let mut c = base(
        run,
        "zhao_faltinsen_aarsnes_1996_wedge30_drop_digitised.csv",
    );
    let smoothed = smooth(&force, 1e-3);
    let (bem, exp) = (
        reference::zhao1996("force_nonlinBEM_N"),
        reference::zhao1996("force_exp_N"),
    );
    let velocity = reference::zhao1996("velocity_exp_mps");
    let m = &mut c.metrics;
    if let (Some((tp, fp)), Some((tb, fb)), Some((te, fe))) =
        (peak(&smoothed), peak(&bem), peak(&exp))
    {
        m.push(Metric::against(
            "peak section force vs nonlinear 2D (1 ms mean)",
            "N",
            fp,
            fb,
        ));
        m.push(Metric::against(
            "time of peak vs nonlinear 2D",
            "ms",
            1e3 * tp,
            1e3 * tb,
        ));
        // The same measure of the peak's time on both curves (the reference resampled every
        // 10 µs): see `PLATEAU_FRACTION`.
        if let (Some(tc), Some(tcb)) = (
            plateau_centre(&smoothed, PLATEAU_FRACTION),
            plateau_centre(&resample(&bem, 1e-5), PLATEAU_FRACTION),
        ) {
            m.push(Metric::against(
                "time of peak plateau vs nonlinear 2D",
                "ms",
                1e3 * tc,
                1e3 * tcb,
            ));
        }
        m.push(Metric::against(
            "peak section force vs measured",
            "N",
            fp,
            fe,
        ));
        m.push(Metric::against(
            "time of peak vs measured",
            "ms",
            1e3 * tp,
            1e3 * te,
        ));
        // Against a fixed level (1 % of the nonlinear 2D peak, 66.5 N), not the run's own
        // peak, so that a run stopped early or a lower peak does not move the threshold.
        if let Some(onset) = first_rise_above(&force, 0.01 * fb) {
            m.push(Metric::plain(
                "force onset (1 % of nonlinear 2D peak) from contact",
                "ms",
                1e3 * onset,
            ));
        }
    }
    m.extend(run.viscous_share(0.0, 0.020, "0-20 ms"));
    for (label, curve) in [("nonlinear 2D", &bem), ("measured", &exp)] {
        if let Some(l2) = relative_l2(&smoothed, curve, 0.0, 0.020) {
            m.push(Metric::plain(
                &format!("relative L2 of force vs {label}, 0-20 ms"),
                "%",
                100.0 * l2,
            ));
        }
    }
    if let Some(at) = interp(&bem, 0.0025).zip(interp(&smoothed, 0.0025)) {
        m.push(Metric::against(
            "early force at 2.5 ms vs nonlinear 2D",
            "N",
            at.1,
            at.0,
        ));
    }
    for t in [0.010, 0.020] {
        if let (Some(v), Some(r)) = (interp(&run.speed, t), interp(&velocity, t)) {
            m.push(Metric::against(
                &format!("velocity at {:.0} ms vs measured", 1e3 * t),
                "m/s",
                v,
                r,
            ));
        }
    }
    if let Some(l2) = relative_l2(&run.speed, &velocity, 0.0, 0.025) {
        m.push(Metric::plain(
            "relative L2 of velocity vs measured, 0-25 ms",
            "%",
            100.0 * l2,
        ));
    }
    if let Some(h) = rec.history(&format!("/bodies/{}/pressure", run.body)) {
        let peaks = surface_peaks(h, run.contact, "pressure");
        let loads = surface_peaks(h, run.contact, "load");
        let largest = |peaks: &[SurfacePeak], after: f64| {
            peaks
                .iter()
                .filter(|p| p.time >= after)
                .max_by(|a, b| a.pressure.total_cmp(&b.pressure))
                .copied()
        };
        if let Some(p) = largest(&peaks, f64::MIN) {
            m.push(Metric::plain(
                "largest body-surface pressure",
                "kPa",
                1e-3 * p.pressure,
            ));
            m.push(Metric::plain(
                "time of largest surface pressure",
                "ms",
                1e3 * p.time,
            ));
        }
        if let Some(p) = largest(&peaks, ZHAO1996_PRESSURE_SETTLING) {
            m.push(Metric::plain(
                "largest surface pressure after the first 0.5 ms",
                "kPa",
                1e-3 * p.pressure,
            ));
        }
        if let Some(p) = largest(&loads, ZHAO1996_PRESSURE_SETTLING) {
            m.push(Metric::plain(
                "largest surface load after the first 0.5 ms",
                "kPa",
                1e-3 * p.pressure,
            ));
            m.push(Metric::plain(
                "time of largest surface load",
                "ms",
                1e3 * p.time,
            ));
        }
    }
    c.force = (
        "force on the 0.2 m section (N)".into(),
        vec![
            Curve {
                label: "splashdown (1 ms mean)".into(),
                points: smoothed,
            },
            Curve {
                label: "Zhao et al. 1996 nonlinear 2D".into(),
                points: bem,
            },
            Curve {
                label: "Zhao et al. 1996 measured".into(),
                points: exp,
            },
        ],
    );
    c.velocity = Some((
        "downward velocity (m/s)".into(),
        vec![
            Curve {
                label: "splashdown".into(),
                points: run.speed.clone(),
            },
            Curve {
                label: "Zhao et al. 1996 measured".into(),
                points: velocity,
            },
        ],
    ));
    c
}

/// The moving-average window of the force compared with Boom et al. (2024): one sample of
/// their accelerometer (0.248 ms, 4.03 kHz), whose per-repeat maxima are the measured peaks.
pub const BOOM2024_WINDOW: f64 = 2.5e-4;

/// The largest offset (s) between the authors' t = 0 and the contact: the reference file's
/// header sees the force's onset 0.25–0.75 ms after their t = 0. The L2 of the force is also
/// given at the offset in [0, this] that minimises it.
pub const BOOM2024_T0_OFFSET_MAX: f64 = 7.5e-4;

/// The data set of Boom et al. (2024) a run is one of: `c<aa>_H<hhh>`, aa the cone's half-angle
/// (degrees, rounded), hhh the drop height (cm) whose free-fall speed √(2gH) is within 5 % of
/// the run's speed at contact. An error names what does not match.
fn boom2024_data_set(half_angle_deg: f64, contact_speed: f64) -> Result<String, CompareError> {
    let height_cm = 100.0 * contact_speed * contact_speed / (2.0 * reference::BOOM2024_G);
    let nearest = reference::BOOM2024_HEIGHTS_CM
        .iter()
        .copied()
        .min_by(|a, b| {
            (*a as f64 - height_cm)
                .abs()
                .total_cmp(&(*b as f64 - height_cm).abs())
        })
        .expect("heights");
    let speed = (2.0 * reference::BOOM2024_G * nearest as f64 / 100.0).sqrt();
    if (contact_speed / speed - 1.0).abs() > 0.05 {
        return Err(CompareError::Run(format!(
            "the body meets the water at {contact_speed:.3} m/s, a drop from {height_cm:.0} cm; Boom et al. (2024) dropped from {} cm",
            reference::BOOM2024_HEIGHTS_CM.map(|h| h.to_string()).join(", ")
        )));
    }
    let key = format!("c{:.0}_H{nearest:03}", half_angle_deg);
    if reference::boom2024(&format!("peakF_mean_N_{key}")).is_empty() {
        return Err(CompareError::Run(format!(
            "Boom et al. (2024) has no drop of a cone of half-angle {half_angle_deg:.1}° from {nearest} cm (data set {key}); its cones: half-angles 25, 30, 40, 45, 50, 60, 70, 80°"
        )));
    }
    Ok(key)
}

/// Boom et al. (2024) cone drop metrics: the body's vertical force (whole scene; hydrodynamic
/// and buoyant, as the accelerometer's m·a) against the data set of its cone and drop height
/// ([`boom2024_data_set`]). The peak is taken within the authors' window, 0 ≤ t ≤ 3h/U₀ (h the
/// cone's height), of the force averaged over [`BOOM2024_WINDOW`]; Cs = F/(½ρπR²U₀²) with the
/// run's contact speed U₀ and its fluid density. The measured times count from the authors'
/// t = 0, the run's from geometric contact (see [`BOOM2024_T0_OFFSET_MAX`]).
fn boom2024_cone_drop(run: &RunData, case: &Case) -> Result<Comparison, CompareError> {
    let spec = case
        .bodies
        .iter()
        .find(|b| b.name == run.body)
        .expect("the run's body");
    let (radius, beta) = match &spec.shape {
        ShapeSpec::Cone { radius, .. } if run.dim == 3 => (
            *radius,
            spec.shape.cone_deadrise_deg().expect("a cone's deadrise"),
        ),
        _ => {
            return Err(CompareError::Run(format!(
                "body '{}' is not a 3D cone: Boom et al. (2024) dropped cone-nosed cylinders (shape `cone` with `cylinder_length`)",
                run.body
            )))
        }
    };
    let u0 = interp(&run.speed, 0.0)
        .ok_or_else(|| CompareError::Run("no body speed recorded at contact".into()))?;
    let key = boom2024_data_set(90.0 - beta, u0)?;
    let one = |kind: &str| {
        reference::boom2024(&format!("{kind}_{key}"))
            .first()
            .copied()
    };
    let mut c = base(run, reference::BOOM2024);
    let height = radius * beta.to_radians().tan();
    let window_end = 3.0 * height / u0;
    let smoothed = smooth(&run.force, BOOM2024_WINDOW);
    let in_window: Vec<(f64, f64)> = smoothed
        .iter()
        .copied()
        .filter(|s| s.0 >= 0.0 && s.0 <= window_end)
        .collect();
    let dynamic = 0.5 * case.fluid.density * std::f64::consts::PI * radius * radius * u0 * u0;
    let m = &mut c.metrics;
    if let (Some((tp, fp)), Some((tm, fm)), Some((_, cs))) =
        (peak(&in_window), one("peakF_mean_N"), one("peakCs_mean"))
    {
        m.push(Metric::against(
            "peak force vs measured (0.25 ms mean)",
            "N",
            fp,
            fm,
        ));
        if let Some((_, sd)) = one("peakF_sd_N") {
            m.push(Metric::plain(
                "measured peak force: sd over the repeats",
                "%",
                100.0 * sd / fm,
            ));
        }
        m.push(Metric::against(
            "peak force coefficient F/(0.5 rho pi R^2 U0^2) vs measured",
            "",
            fp / dynamic,
            cs,
        ));
        m.push(Metric::against(
            "time of peak from contact vs measured (from their t = 0)",
            "ms",
            1e3 * tp,
            1e3 * tm,
        ));
        if let Some(v) = interp(&run.speed, tp) {
            m.push(Metric::plain(
                "speed lost by the peak",
                "%",
                100.0 * (1.0 - v / u0),
            ));
        }
    }
    let measured = reference::boom2024(&format!("F_mean_N_{key}"));
    if !measured.is_empty() {
        let shifted = |delta: f64| -> Vec<(f64, f64)> {
            smoothed.iter().map(|&(t, f)| (t + delta, f)).collect()
        };
        let l2 = |delta: f64| relative_l2(&shifted(delta), &measured, 0.0, window_end + delta);
        if let Some(e) = l2(0.0) {
            m.push(Metric::plain(
                "relative L2 of force vs measured mean, 0 to 3h/U0",
                "%",
                100.0 * e,
            ));
        }
        let steps = 30;
        if let Some((delta, e)) = (0..=steps)
            .map(|k| BOOM2024_T0_OFFSET_MAX * k as f64 / steps as f64)
            .filter_map(|d| Some((d, l2(d)?)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
        {
            m.push(Metric::plain(
                "contact at their t (offset minimising the L2, 0-0.75 ms)",
                "ms",
                1e3 * delta,
            ));
            m.push(Metric::plain(
                "relative L2 of force vs measured mean at that offset",
                "%",
                100.0 * e,
            ));
        }
        c.force = (
            "force on the body (N)".into(),
            vec![
                Curve {
                    label: "splashdown (0.25 ms mean)".into(),
                    points: smoothed,
                },
                Curve {
                    label: format!("Boom et al. 2024 measured, mean of repeats ({key})"),
                    points: measured,
                },
            ],
        );
    } else {
        c.force = (
            "force on the body (N)".into(),
            vec![Curve {
                label: "splashdown (0.25 ms mean)".into(),
                points: smoothed,
            }],
        );
    }
    Ok(c)
}

/// The first instants of a drop carry the water-hammer spike of the model, ρc₀V at first
/// contact, which no incompressible theory has; the largest surface pressure is also reported
/// from this time after contact on (0.5 ms, issue 12).
pub const ZHAO1996_PRESSURE_SETTLING: f64 = 5e-4;

/// The largest wet pressure on a body's surface at one sample of its pressure topic.
#[derive(Debug, Clone, Copy)]
struct SurfacePeak {
    /// Time after keel contact (s).
    time: f64,
    pressure: f64,
    /// Height of the point (m).
    y: f64,
    /// Its arc length from the keel (m).
    s: f64,
}

/// The peak of `field` ("pressure" or "load") at each sample of a `/bodies/<name>/pressure`
/// history, over its wet points (samples with none are left out); times from `contact`.
fn surface_peaks(h: &crate::io::replay::History, contact: f64, field: &str) -> Vec<SurfacePeak> {
    h.messages
        .iter()
        .filter_map(|(t, msg)| {
            surface_points(msg, field)
                .filter(|p| p.3)
                .max_by(|a, b| a.2.total_cmp(&b.2))
                .map(|(s, y, pressure, _)| SurfacePeak {
                    time: t - contact,
                    pressure,
                    y,
                    s,
                })
        })
        .collect()
}

/// The peak of the window-mean profile: each sample of `h` between `t1` and `t2` after
/// `contact`, its points with s ≥ 0 in order of s (dry ones reading 0), as Cp = p/`q` against
/// the similarity variable ζ = (y − `swl`)/`scale`(t), interpolated linearly onto a grid of ζ
/// over [`PROFILE_RANGE`] in steps of [`PROFILE_STEP`] and averaged over the samples that
/// reach each grid point; returns (Cp_max, ζ_max) of that mean, ζ_max refined by the parabola
/// through the largest value and its two neighbours. Unlike the mean of the per-sample peaks,
/// where noise on a flat top scatters the maxima and lifts them, this is the peak of one
/// profile (which noise flattens instead).
fn mean_profile_peak(
    h: &crate::io::replay::History,
    contact: f64,
    (t1, t2): (f64, f64),
    swl: f64,
    scale: impl Fn(f64) -> f64,
    q: f64,
) -> Option<MeanProfile> {
    let (lo, hi) = PROFILE_RANGE;
    let n = ((hi - lo) / PROFILE_STEP).round() as usize + 1;
    let zeta = |k: usize| lo + k as f64 * PROFILE_STEP;
    let (mut sum, mut count) = (vec![0.0; n], vec![0u32; n]);
    for (t, msg) in &h.messages {
        let tc = t - contact;
        if tc < t1 || tc > t2 || scale(tc) <= 0.0 {
            continue;
        }
        let mut pts: Vec<(f64, f64, f64)> = surface_points(msg, "pressure")
            .filter(|p| p.0 >= 0.0)
            .map(|p| {
                (
                    p.0,
                    (p.1 - swl) / scale(tc),
                    if p.3 { p.2 / q } else { 0.0 },
                )
            })
            .collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        for w in pts.windows(2) {
            let ((_, z0, c0), (_, z1, c1)) = (w[0], w[1]);
            if z1 <= z0 {
                continue;
            }
            let first = ((z0 - lo) / PROFILE_STEP).ceil().max(0.0) as usize;
            for k in first..n {
                let z = zeta(k);
                if z > z1 {
                    break;
                }
                sum[k] += c0 + (c1 - c0) * (z - z0) / (z1 - z0);
                count[k] += 1;
            }
        }
    }
    let mean: Vec<Option<f64>> = (0..n)
        .map(|k| (count[k] > 0).then(|| sum[k] / f64::from(count[k])))
        .collect();
    let (k, cp) = mean
        .iter()
        .enumerate()
        .filter_map(|(k, m)| m.map(|m| (k, m)))
        .max_by(|a, b| a.1.total_cmp(&b.1))?;
    let at = |k: Option<usize>| k.and_then(|k| mean.get(k).copied().flatten());
    let z = match (at(k.checked_sub(1)), at(Some(k + 1))) {
        (Some(a), Some(b)) if a + b - 2.0 * cp < 0.0 => {
            zeta(k) + 0.5 * PROFILE_STEP * (a - b) / (a + b - 2.0 * cp)
        }
        _ => zeta(k),
    };
    Some(MeanProfile {
        mean,
        peak: k,
        cp,
        z,
    })
}

/// The window-mean profile of [`mean_profile_peak`] on its ζ grid, and its peak.
struct MeanProfile {
    /// Mean Cp at each grid point ([`PROFILE_RANGE`], [`PROFILE_STEP`]); None where no
    /// sample reached.
    mean: Vec<Option<f64>>,
    /// Grid index of the largest value.
    peak: usize,
    /// Cp_max, and ζ_max refined by the parabola through the peak and its neighbours.
    cp: f64,
    z: f64,
}

impl MeanProfile {
    fn zeta(k: usize) -> f64 {
        PROFILE_RANGE.0 + k as f64 * PROFILE_STEP
    }

    /// The band of ζ around the peak over which the profile stays within `fraction` of
    /// Cp_max: from the peak's grid point outwards while the mean is at or above
    /// (1 − fraction)·Cp_max, each end interpolated linearly to where it crosses that level
    /// (the grid's end, or a point no sample reached, ends the band there). A flat top has a
    /// wide band, over which its height is uncertain (issue 36).
    fn band(&self, fraction: f64) -> (f64, f64) {
        let level = (1.0 - fraction) * self.cp;
        let end = |step: isize| {
            let mut k = self.peak;
            loop {
                let next = k as isize + step;
                let Some(v) = usize::try_from(next)
                    .ok()
                    .and_then(|n| self.mean.get(n).copied().flatten())
                else {
                    return Self::zeta(k);
                };
                let inside = self.mean[k].expect("the band's points have a mean");
                if v < level {
                    let f = (inside - level) / (inside - v);
                    return Self::zeta(k) + step as f64 * f * PROFILE_STEP;
                }
                k = next as usize;
            }
        };
        (end(-1), end(1))
    }

    /// The mean Cp at ζ, linear between grid points; None off the grid or next to a point
    /// no sample reached.
    fn at(&self, zeta: f64) -> Option<f64> {
        let x = (zeta - PROFILE_RANGE.0) / PROFILE_STEP;
        if x.is_nan() || x < 0.0 {
            return None;
        }
        let k = x.floor() as usize;
        let a = self.mean.get(k).copied().flatten()?;
        let f = x - k as f64;
        if f == 0.0 {
            return Some(a);
        }
        let b = self.mean.get(k + 1).copied().flatten()?;
        Some(a + f * (b - a))
    }
}

/// The fraction of Cp_max within which [`MeanProfile::band`] is reported (issue 36: 2 %).
const PROFILE_BAND: f64 = 0.02;

/// Grid step of [`mean_profile_peak`] in ζ = z/(Vt).
const PROFILE_STEP: f64 = 0.01;
/// Its grid's range of ζ: from the keel (ζ = −1) to past the jet's root.
const PROFILE_RANGE: (f64, f64) = (-1.0, 1.5);

/// (s, y, value, wet) of each point of a surface pressure message, the value its `field`
/// ("pressure" or "load").
fn surface_points<'a>(
    msg: &'a serde_json::Value,
    field: &'a str,
) -> impl Iterator<Item = (f64, f64, f64, bool)> + 'a {
    msg["points"]
        .as_array()
        .into_iter()
        .flatten()
        .map(move |p| {
            (
                p["s"].as_f64().unwrap_or(0.0),
                p["position"]["y"].as_f64().unwrap_or(0.0),
                p[field].as_f64().unwrap_or(0.0),
                p["wet"].as_bool().unwrap_or(false),
            )
        })
}

/// Constant-speed wedge: C fitted over [0.1, 0.85] of the time the jet takes (Wagner) to reach
/// the knuckles, the apparent contact offset, and Cp_max of probes attached to the body.
fn wedge_constant_speed(
    run: &RunData,
    case: &Case,
    rec: &Recording,
) -> Result<Comparison, CompareError> {
    let spec = case
        .bodies
        .iter()
        .find(|b| b.name == run.body)
        .expect("found before");
    // A wedge, or a polygon whose keel is a symmetric vee (the faces up to its knuckles).
    let vee = match &spec.shape {
        ShapeSpec::Wedge {
            deadrise_deg,
            half_breadth,
            ..
        } => Some((*deadrise_deg, *half_breadth)),
        ShapeSpec::Polygon { .. } => spec.polygon().ok().flatten().and_then(|p| p.keel_vee()),
        _ => None,
    };
    let Some((beta, half_breadth)) = vee else {
        return Err(CompareError::Run(format!(
            "body '{}' is not a wedge (nor a polygon with a symmetric vee at its keel)",
            run.body
        )));
    };
    if run.dim != 2 {
        return Err(CompareError::Run(
            "the constant-speed wedge reference is 2D (force per metre)".into(),
        ));
    }
    let mut c = base(run, "zhao_faltinsen_1993_similarity_table.csv");
    let after: Vec<f64> = run
        .speed
        .iter()
        .filter(|s| s.0 >= 0.0)
        .map(|s| s.1)
        .collect();
    let v = after.iter().sum::<f64>() / after.len().max(1) as f64;
    let rho = case.fluid.density;
    let t_knuckle = half_breadth * beta.to_radians().tan() / (std::f64::consts::FRAC_PI_2 * v);
    let (t1, t2) = (0.1 * t_knuckle, 0.85 * t_knuckle);
    let m = &mut c.metrics;
    m.push(Metric::plain("entry speed", "m/s", v));
    let (slope, intercept) = linear_fit(&run.force, t1, t2).ok_or_else(|| {
        CompareError::Run(format!(
            "the recording ends before the self-similar phase ({:.2} to {:.2} ms after contact)",
            1e3 * t1,
            1e3 * t2
        ))
    })?;
    let coefficient = slope / (rho * v.powi(3));
    match reference::similarity_force_coefficient(beta) {
        Some(s) => m.push(Metric::against(
            "force coefficient C vs similarity solution",
            "-",
            coefficient,
            s,
        )),
        None => m.push(Metric::plain(
            "force coefficient C (deadrise outside the table)",
            "-",
            coefficient,
        )),
    }
    m.push(Metric::against(
        "C vs Wagner",
        "-",
        coefficient,
        reference::wagner_force_coefficient(beta),
    ));
    m.push(Metric::against(
        "C vs von Karman",
        "-",
        coefficient,
        reference::von_karman_force_coefficient(beta),
    ));
    let t0 = -intercept / slope;
    m.push(Metric::plain("apparent contact offset t0", "ms", 1e3 * t0));
    m.push(Metric::plain(
        "offset limit 0.5 dp/V",
        "ms",
        1e3 * 0.5 * case.finest_spacing() / v,
    ));
    // Force noise: the rms of the force about the fitted line over the fit window, relative
    // to the window's mean force.
    let window: Vec<(f64, f64)> = run
        .force
        .iter()
        .copied()
        .filter(|s| s.0 >= t1 && s.0 <= t2)
        .collect();
    let mean_force = window.iter().map(|s| s.1).sum::<f64>() / window.len() as f64;
    let rms = (window
        .iter()
        .map(|&(t, f)| (f - (slope * t + intercept)).powi(2))
        .sum::<f64>()
        / window.len() as f64)
        .sqrt();
    m.push(Metric::plain(
        "force noise (rms about the fit / mean force)",
        "%",
        100.0 * rms / mean_force,
    ));
    m.extend(run.viscous_share(t1, t2, "fit window"));
    if let Some(h) = rec.history(&format!("/bodies/{}/pressure", run.body)) {
        let swl = case.still_water_level();
        // Similarity variables from the apparent contact t0: z/(V(t − t0)).
        let scale = |t: f64| v * (t - t0);
        let q = 0.5 * rho * v * v;
        let in_window = |field: &str| -> Vec<SurfacePeak> {
            surface_peaks(h, run.contact, field)
                .into_iter()
                .filter(|p| p.time >= t1 && p.time <= t2)
                .collect()
        };
        // A Cp_max and its z_max/(Vt), against the similarity table's row where it has one.
        let cp_and_z = |(cp_name, cp): (&str, f64), (z_name, z): (&str, f64)| {
            let against = |name: &str, value: f64, r: Option<f64>| match r {
                Some(r) => Metric::against(&format!("{name} vs similarity"), "-", value, r),
                None => Metric::plain(name, "-", value),
            };
            [
                against(cp_name, cp, reference::similarity_cp_max(beta)),
                against(z_name, z, reference::similarity_z_max(beta)),
            ]
        };
        // Cp_max and z_max/(Vt) of a readout's per-sample peaks, each the mean over the window.
        let peak_metrics = |peaks: &[SurfacePeak], cp_name: &str, z_name: &str| {
            let n = peaks.len() as f64;
            let cp = peaks.iter().map(|p| p.pressure / q).sum::<f64>() / n;
            let z = peaks
                .iter()
                .map(|p| (p.y - swl) / scale(p.time))
                .sum::<f64>()
                / n;
            cp_and_z((cp_name, cp), (z_name, z))
        };
        let loads = in_window("load");
        if !loads.is_empty() {
            m.extend(peak_metrics(
                &loads,
                "Cp_max of the surface load (window mean)",
                "z_max/(Vt) of the load peak (window mean)",
            ));
        }
        let peaks = in_window("pressure");
        if !peaks.is_empty() {
            let n = peaks.len() as f64;
            let s_max = peaks.iter().map(|p| p.s.abs()).sum::<f64>() / n;
            m.extend(peak_metrics(
                &peaks,
                "Cp_max along the surface (window mean)",
                "z_max/(Vt) of the surface peak (window mean)",
            ));
            m.push(Metric::plain(
                "arc length of the surface peak from the keel (window mean)",
                "m",
                s_max,
            ));
            let profile = mean_profile_peak(h, run.contact, (t1, t2), swl, scale, q);
            if let Some(profile) = &profile {
                m.extend(cp_and_z(
                    ("Cp_max of the window-mean profile", profile.cp),
                    ("z_max/(Vt) of the window-mean profile", profile.z),
                ));
                // How flat the top is: the band within 2 % of the peak, and the profile
                // where the similarity solution has its peak.
                let (lo, hi) = profile.band(PROFILE_BAND);
                m.push(Metric::plain(
                    "z/(Vt) where the window-mean profile rises to within 2 % of its peak",
                    "-",
                    lo,
                ));
                m.push(Metric::plain(
                    "z/(Vt) where the window-mean profile falls below 2 % of its peak",
                    "-",
                    hi,
                ));
                if let Some((z_ref, cp_ref)) =
                    reference::similarity_z_max(beta).zip(reference::similarity_cp_max(beta))
                {
                    if let Some(cp) = profile.at(z_ref) {
                        m.push(Metric::against(
                            "Cp of the window-mean profile at the similarity z_max vs similarity Cp_max",
                            "-",
                            cp,
                            cp_ref,
                        ));
                    }
                }
            }
            // Profiles on the +x face at four instants across the window.
            let mut curves = Vec::new();
            for f in [0.25, 0.45, 0.65, 0.85] {
                let target = run.contact + f * t_knuckle;
                let Some((t, msg)) = h
                    .messages
                    .iter()
                    .min_by(|a, b| (a.0 - target).abs().total_cmp(&(b.0 - target).abs()))
                else {
                    continue;
                };
                let tc = t - run.contact;
                let points: Vec<(f64, f64)> = surface_points(msg, "pressure")
                    .filter(|p| p.0 >= 0.0 && p.3)
                    .map(|p| ((p.1 - swl) / scale(tc), p.2 / q))
                    .filter(|p| p.0 <= 1.5)
                    .collect();
                curves.push(Curve {
                    label: format!("t = {:.1} ms", 1e3 * tc),
                    points,
                });
            }
            // And the window-mean profile, last ([`Comparison::overlay`] keeps only it).
            if let Some(profile) = &profile {
                curves.push(Curve {
                    label: WINDOW_MEAN.into(),
                    points: profile
                        .mean
                        .iter()
                        .enumerate()
                        .filter_map(|(k, m)| m.map(|m| (MeanProfile::zeta(k), m)))
                        .filter(|p| p.0 <= 1.5)
                        .collect(),
                });
            }
            c.profiles = Some((
                curves,
                reference::similarity_cp_max(beta)
                    .zip(reference::similarity_z_max(beta))
                    .map(|(c, z)| (z, c)),
            ));
        }
    }
    for p in case
        .probes
        .iter()
        .filter(|p| p.body.as_deref() == Some(run.body.as_str()))
    {
        if let Some(h) = rec.history(&format!("/probes/{}", p.name)) {
            // A face probe sees the similarity profile pass over it, so its largest pressure
            // is Cp_max; reported raw and as a 0.5 ms moving average (acoustic noise).
            let series = h.series("pressure");
            for (label, s) in [
                ("", series.clone()),
                (" (0.5 ms mean)", smooth(&series, 5e-4)),
            ] {
                let (_, pmax) = peak(&s).unwrap_or((0.0, 0.0));
                let cp = pmax / (0.5 * rho * v * v);
                let name = format!("Cp_max at probe {}{label}", p.name);
                match reference::similarity_cp_max(beta) {
                    Some(r) => m.push(Metric::against(
                        &format!("{name} vs similarity"),
                        "-",
                        cp,
                        r,
                    )),
                    None => m.push(Metric::plain(&name, "-", cp)),
                }
            }
        }
    }
    let line = |k: f64| -> Vec<(f64, f64)> {
        [0.0, t_knuckle]
            .iter()
            .map(|&t| (t, k * rho * v.powi(3) * t))
            .collect()
    };
    let mut curves = vec![Curve {
        label: "splashdown".into(),
        points: run.force.clone(),
    }];
    if let Some(s) = reference::similarity_force_coefficient(beta) {
        curves.push(Curve {
            label: format!("similarity solution, C = {s:.1}"),
            points: line(s),
        });
    }
    let w = reference::wagner_force_coefficient(beta);
    curves.push(Curve {
        label: format!("Wagner, C = {w:.1}"),
        points: line(w),
    });
    curves.push(Curve {
        label: format!(
            "fit over {:.1}-{:.1} ms, C = {coefficient:.2}",
            1e3 * t1,
            1e3 * t2
        ),
        points: [t1, t2]
            .iter()
            .map(|&t| (t, slope * t + intercept))
            .collect(),
    });
    c.force = ("vertical force (N/m)".into(), curves);
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::replay::History;

    /// `plot --also`: each overlaid run's curve goes after the runs already drawn and before
    /// the reference curves, labelled with its recording's name (its case's without one); the
    /// metrics stay the first run's.
    #[test]
    fn overlay_adds_runs_before_the_references() {
        let curve = |label: &str, v: f64| Curve {
            label: label.into(),
            points: vec![(0.0, v)],
        };
        let comparison = |case: &str, v: f64| Comparison {
            reference: "zhao1996_wedge30_drop".into(),
            recording: if case == "section_2d" {
                String::new()
            } else {
                format!("runs/{case}.mcap")
            },
            case: case.into(),
            body: "wedge".into(),
            contact_time: 0.0,
            metrics: vec![Metric::plain("m", "N", v)],
            headline: None,
            provenance: Vec::new(),
            force: (
                "force".into(),
                vec![curve("splashdown", v), curve("measured", -1.0)],
            ),
            velocity: Some(("velocity".into(), vec![curve("splashdown", v)])),
            profiles: None,
            overlays: 0,
        };
        let mut c = comparison("rig_3d", 1.0);
        c.overlay(&comparison("section_2d", 2.0));
        c.overlay(&comparison("rig_3d_coarse", 3.0));
        let labels: Vec<&str> = c.force.1.iter().map(|c| c.label.as_str()).collect();
        assert_eq!(
            labels,
            [
                "rig_3d: splashdown",
                "section_2d: splashdown",
                "rig_3d_coarse: splashdown",
                "measured"
            ]
        );
        let v = &c.velocity.as_ref().unwrap().1;
        assert_eq!(v.len(), 3);
        assert_eq!(v[2].points, vec![(0.0, 3.0)]);
        assert_eq!(c.metrics[0].value, 1.0);
    }

    /// A cone drop is matched to the Boom et al. (2024) data set of its half-angle and of the
    /// drop height whose √(2gH) is within 5 % of its contact speed; anything else is refused
    /// with what is missing.
    #[test]
    fn cone_drop_finds_its_data_set_or_says_why_not() {
        let u = |h_cm: f64| (2.0 * reference::BOOM2024_G * h_cm / 100.0).sqrt();
        assert_eq!(boom2024_data_set(60.0, u(100.0)).unwrap(), "c60_H100");
        assert_eq!(boom2024_data_set(60.0, 1.04 * u(50.0)).unwrap(), "c60_H050");
        assert_eq!(boom2024_data_set(44.99, u(25.0)).unwrap(), "c45_H025");
        let far = boom2024_data_set(60.0, u(10.0)).unwrap_err().to_string();
        assert!(far.contains("dropped from 25, 50"), "{far}");
        let angle = boom2024_data_set(35.0, u(100.0)).unwrap_err().to_string();
        assert!(
            angle.contains("half-angle 35.0") && angle.contains("c35_H100"),
            "{angle}"
        );
        // Every peak row the comparison reads is in the shipped file for c60_H100.
        for kind in ["peakF_mean_N", "peakF_sd_N", "peakCs_mean", "F_mean_N"] {
            assert!(
                !reference::boom2024(&format!("{kind}_c60_H100")).is_empty(),
                "{kind}"
            );
        }
    }

    /// The headline names the worst of the headline metrics, each with its sign, and is absent
    /// when a run has none of them (a free drop compared without the nonlinear curve).
    #[test]
    fn headline_reports_the_worst_headline_error() {
        let m = vec![
            Metric::against(
                "peak section force vs nonlinear 2D (1 ms mean)",
                "N",
                6543.6,
                6650.0,
            ),
            Metric::plain("relative L2 of force vs nonlinear 2D, 0-20 ms", "%", 7.0),
            Metric::against("time of peak plateau vs nonlinear 2D", "ms", 14.41, 14.84),
        ];
        let h = headline("zhao1996_wedge30_drop", &m).unwrap();
        assert_eq!(
            h,
            "how close: within 2.9 % of the nonlinear 2D prediction (peak section force -1.6 %, time of peak plateau -2.9 %)"
        );
        assert!(headline("zhao1996_wedge30_drop", &m[1..2]).is_none());
        assert!(headline("wedge_constant_speed", &m).is_none());
        for (name, _, _) in HEADLINES {
            assert!(REFERENCES.iter().any(|r| r.0 == *name), "{name}");
        }
    }

    /// A self-similar profile sampled along a 30° face every mm, at points whose ζ differs
    /// from sample to sample: the window-mean peak is the profile's own, to the chords of the
    /// linear interpolation (ζ steps of 0.025 at the window's start: 0.01 in Cp).
    #[test]
    fn mean_profile_peak_finds_a_self_similar_peak() {
        let profile = |z: f64| (6.9 - 60.0 * (z - 0.42) * (z - 0.42)).max(0.0);
        let (v, swl, q, ds) = (5.0, 0.65, 12500.0, 0.001);
        let sin = 30f64.to_radians().sin();
        let mut h = History {
            topic: "/bodies/wedge/pressure".into(),
            schema: String::new(),
            messages: Vec::new(),
        };
        for k in 0..100 {
            let t = 0.002 + 0.0001 * k as f64;
            let (vt, keel) = (v * t, swl - v * t);
            let points: Vec<serde_json::Value> = (0..300)
                .map(|i| {
                    let s = ds * i as f64;
                    let y = keel + s * sin;
                    let z = (y - swl) / vt;
                    let wet = z < 0.9;
                    serde_json::json!({"s": s, "position": {"x": 0.0, "y": y, "z": 0.0},
                        "pressure": if wet { q * profile(z) } else { 0.0 }, "wet": wet})
                })
                .collect();
            h.messages
                .push((t, serde_json::json!({ "time": t, "points": points })));
        }
        let profile =
            mean_profile_peak(&h, 0.0, (0.004, 0.012), swl, |t| v * t, q).expect("a peak");
        let (cp, z) = (profile.cp, profile.z);
        assert!((cp - 6.9).abs() < 0.02, "Cp_max {cp}");
        assert!((z - 0.42).abs() < 0.005, "z_max {z}");
        // Within 2 % of the peak: 60 dz² = 0.02 · 6.9, dz = 0.04796 either side of 0.42 (to
        // the chords, and a Cp_max 0.02 off moves the ends by 0.02/(120 dz) = 0.003).
        let (lo, hi) = profile.band(0.02);
        assert!((lo - (0.42 - 0.04796)).abs() < 0.006, "band from {lo}");
        assert!((hi - (0.42 + 0.04796)).abs() < 0.006, "band to {hi}");
        // At the 30° similarity z_max 0.4243: 6.9 − 60 · 0.0043² = 6.8989.
        let at = profile.at(0.4243).unwrap();
        assert!((at - 6.8989).abs() < 0.02, "Cp at 0.4243: {at}");
        assert!(profile.at(-2.0).is_none() && profile.at(1.6).is_none());
        // No sample in the window: no peak.
        assert!(mean_profile_peak(&h, 0.0, (1.0, 2.0), swl, |t| v * t, q).is_none());
    }
}
