//! Pressure probes: pressure interpolated from the fluid at a point.

use crate::sph::eos::Tait;
use crate::sph::kernel::{KernelFn, KernelShape};
use crate::sph::math::{Real, Vect};
use crate::sph::neighbours::CellList;
use crate::sph::particles::Column;
use crate::sph::particles::{Kind, View};
use crate::sph::rigid::LoadSpread;
use nalgebra::Vector3;

/// A pressure probe, fixed or attached to a body.
#[derive(Debug, Clone)]
pub struct Probe<const D: usize> {
    pub name: String,
    /// Current position (m).
    pub position: Vect<D>,
    /// The body it rides with and its position in the body frame.
    pub attached: Option<(usize, Vect<D>)>,
    /// A transducer's face: the probe reads the mean over it ([`face_points`]).
    pub face: Option<Face<D>>,
    /// With a sampling rate: its period (s); each sample is the mean over one
    /// ([`BoxAverage`]).
    pub sample_period: Option<Real>,
}

/// The face of a transducer: a segment (2D) or disc (3D) of `diameter` (m) across `normal`
/// (unit; in the body frame for a probe on a body). `normal` is None until it is found from the
/// body's surface (the nearest readout sample's normal) at the first reading.
#[derive(Debug, Clone, Copy)]
pub struct Face<const D: usize> {
    pub diameter: Real,
    pub normal: Option<Vect<D>>,
}

/// Points of a face of `diameter` centred on `centre` across the unit `normal`, into `out`: the
/// centres of equal cells of at most `spacing` (m), so that their plain mean is the midpoint
/// rule for the mean over the face. 2D: N = ⌈diameter/spacing⌉ equal pieces of the segment; 3D:
/// the cells of a square grid of N × N over the disc's bounding square whose centres lie in
/// the disc. At least the centre itself.
pub fn face_points<const D: usize>(
    centre: &Vect<D>,
    normal: &Vect<D>,
    diameter: Real,
    spacing: Real,
    out: &mut Vec<Vect<D>>,
) {
    out.clear();
    let n = ((diameter / spacing).ceil() as usize).max(1);
    let step = diameter / n as Real;
    let at = |k: usize| (k as Real + 0.5) * step - 0.5 * diameter;
    let (t1, t2) = tangents(normal);
    if D == 2 {
        out.extend((0..n).map(|a| centre + t1 * at(a)));
    } else {
        let r2 = 0.25 * diameter * diameter;
        for a in 0..n {
            for b in 0..n {
                let (u, v) = (at(a), at(b));
                if u * u + v * v <= r2 {
                    out.push(centre + t1 * u + t2 * v);
                }
            }
        }
        if out.is_empty() {
            out.push(*centre);
        }
    }
}

/// Two unit vectors across the unit `n` (in 2D the second is zero): t1 ⟂ n, t2 = n × t1.
fn tangents<const D: usize>(n: &Vect<D>) -> (Vect<D>, Vect<D>) {
    let mut t1 = Vect::<D>::zeros();
    let mut t2 = Vect::<D>::zeros();
    if D == 2 {
        t1[0] = -n[1];
        t1[1] = n[0];
    } else {
        let n3 = Vector3::new(n[0], n[1], n[2]);
        // The axis least along n, so the cross product is well conditioned.
        let axis = if n3.x.abs() <= n3.y.abs() && n3.x.abs() <= n3.z.abs() {
            Vector3::x()
        } else if n3.y.abs() <= n3.z.abs() {
            Vector3::y()
        } else {
            Vector3::z()
        };
        let a = n3.cross(&axis).normalize();
        let b = n3.cross(&a);
        for k in 0..3 {
            t1[k] = a[k];
            t2[k] = b[k];
        }
    }
    (t1, t2)
}

/// A transducer's acquisition: the mean of a reading over each sample period T, the periods
/// [kT, (k+1)T) from t = 0, each sample stamped at its period's end. Fed once a time step with
/// the reading at the step's end, which stands for the whole step (the rectangle rule; a step
/// that a period boundary cuts gives each side its share). A period wholly inside one step
/// reads that step's value. A dry reading (None) counts as 0 Pa; the sample is dry only if
/// every reading of its period was.
#[derive(Debug, Clone)]
pub struct BoxAverage {
    period: Real,
    /// The end of the period being summed (s).
    end: Real,
    /// The last time fed (s).
    last: Real,
    /// ∫ p dt over the period so far (Pa·s) and the time it covers (s).
    sum: Real,
    covered: Real,
    wet: bool,
}

impl BoxAverage {
    /// Periods of `period` (s) from time `start` (s), which is also when the first starts.
    pub fn new(period: Real, start: Real) -> Self {
        Self {
            period,
            end: ((start / period).floor() + 1.0) * period,
            last: start,
            sum: 0.0,
            covered: 0.0,
            wet: false,
        }
    }

    /// The reading `value` at time `t` for the time since the last one; `emit(time, mean)` for
    /// every period that ends by `t`.
    pub fn add(&mut self, t: Real, value: Option<Real>, mut emit: impl FnMut(Real, Option<Real>)) {
        let p = value.unwrap_or(0.0);
        let mut from = self.last;
        // A boundary within a rounding of t counts as reached (steps that land on it).
        let slack = 1e-9 * self.period;
        while self.end <= t + slack {
            let dt = (self.end - from).max(0.0);
            self.sum += p * dt;
            self.covered += dt;
            self.wet |= value.is_some();
            let mean = if self.covered > 0.0 {
                self.sum / self.covered
            } else {
                p
            };
            emit(self.end, self.wet.then_some(mean));
            from = self.end;
            self.end += self.period;
            (self.sum, self.covered, self.wet) = (0.0, 0.0, false);
        }
        let dt = (t - from).max(0.0);
        if dt > 0.0 {
            self.sum += p * dt;
            self.covered += dt;
            self.wet |= value.is_some();
        }
        self.last = t;
    }
}

/// Shepard-normalised kernel interpolation over fluid neighbours [Shepard 1968; seed eq. 6-17]:
/// P(x) = Σ_f P_f V_f W(x − r_f, h_f) / Σ_f V_f W(x − r_f, h_f), V_f = m_f/ρ_f, P_f = P(ρ_f) from
/// the EOS, each particle's kernel at its own h (a point has none).
/// Returns `None` where no fluid particle is within the kernel support (a dry probe).
pub fn interpolate_pressure<const D: usize, K: KernelShape>(
    kernel: &KernelFn<K>,
    cells: &CellList<D>,
    eos: &Tait,
    x: &Vect<D>,
    p: View<'_, D>,
) -> Option<Real> {
    let (num, den) = shepard_sums(kernel, cells, x, p, |f| eos.pressure(p.rho[f]));
    (den > 0.0).then(|| num / den)
}

/// The two sums of a Shepard interpolation at x over fluid neighbours,
/// (Σ_f φ_f V_f W(x − r_f, h_f), Σ_f V_f W(x − r_f, h_f)), φ_f = `value(f)`.
fn shepard_sums<const D: usize, K: KernelShape>(
    kernel: &KernelFn<K>,
    cells: &CellList<D>,
    x: &Vect<D>,
    p: View<'_, D>,
    value: impl Fn(usize) -> Real,
) -> (Real, Real) {
    let (mut num, mut den) = (0.0, 0.0);
    for f in cells.ranges_at(x).candidates() {
        if !p.kind[f].is_fluid() {
            continue;
        }
        let w = kernel.w_pair((x - p.pos[f]).norm_squared(), p.h[f], p.h[f]);
        if w != 0.0 {
            let vw = p.mass[f] / p.rho[f] * w;
            num += value(f) * vw;
            den += vw;
        }
    }
    (num, den)
}

/// How far outside the surface the readout point is, in the body's particle spacing.
pub const READOUT_OFFSET: Real = 1.0;

/// The pressure at one point of a body's surface (world frame).
#[derive(Debug, Clone, Copy)]
pub struct SurfacePoint {
    /// Arc length from the keel (2D) or distance from the body origin (3D), m.
    pub s: Real,
    /// Position (m).
    pub position: nalgebra::Vector3<Real>,
    /// Outward unit normal.
    pub normal: nalgebra::Vector3<Real>,
    /// Pressure (Pa); 0 where dry.
    pub pressure: Real,
    /// Load (Pa): the normal traction the fluid exerts on the body here ([`surface_loads`]).
    pub load: Real,
    pub wet: bool,
}

/// Surface load: the normal traction the fluid exerts on a body, from the pair loop's forces on
/// its boundary particles (F_b = m_b a_b, the negated fluid-side pair terms), as a kernel
/// estimate along the surface:
/// q_s = Σ_b f(t_bs/h) max(0, −F_b·n_s) / Σ_k f(t_ks/h) a_k max(0, n_k·n_s),
/// t the distance from sample s along the surface (across its normal n_s), f the spreading
/// profile, b over the particles of the body's layers under s and k over small pieces a_k of
/// its surface mesh ([`crate::sph::rigid::LoadSpread`]). A column's particles all count, the
/// deeper layers' share of the wall force included; a particle counts where its force presses
/// along n_s, so at a corner its force shares itself between the faces by their normals. The
/// loads integrate back to the body's normal force (the flat box's bottom: within 0.7 %),
/// compressive only (the wall pressure is floored at 0). This is what the body feels. The
/// fluid's pressure next to it ([`surface_pressure`]) can differ: after an impact the first
/// fluid rows keep the compression of the kernel-scale approach and stand further off the
/// wall, where the wall term passes on less of it.
///
/// Reads the kinds, body-frame coordinates, masses and pair-loop accelerations of the
/// particles, the samples' outward `normals` (body frame) and `to_body`, which turns a
/// world-frame vector into the body frame. Writes one load per sample into `out`, using
/// `pressing` as scratch. Sums run in particle order (reproducible).
#[allow(clippy::too_many_arguments)]
pub fn surface_loads<const D: usize>(
    spread: &LoadSpread,
    normals: &[Vector3<Real>],
    body: usize,
    kind: &[Kind],
    local: impl Fn(usize) -> Vect<D>,
    mass: &Column,
    acc: impl Fn(usize) -> Vect<D>,
    to_body: impl Fn(&Vector3<Real>) -> Vector3<Real>,
    pressing: &mut Vec<Real>,
    out: &mut Vec<Real>,
) {
    let n = spread.area.len();
    pressing.clear();
    pressing.resize(n, 0.0);
    let pad = |v: &Vect<D>| Vector3::from_fn(|k, _| if k < D { v[k] } else { 0.0 });
    for i in 0..kind.len() {
        if kind[i] != Kind::Body(body as u16) {
            continue;
        }
        let f = to_body(&(pad(&acc(i)) * mass[i]));
        for &(s, w) in spread.weights(&pad(&local(i))) {
            pressing[s as usize] += w * (-f.dot(&normals[s as usize])).max(0.0);
        }
    }
    out.clear();
    out.extend((0..n).map(|s| {
        let a = spread.area[s];
        if a > 0.0 {
            pressing[s] / a
        } else {
            0.0
        }
    }));
}

/// A point of a body surface counts as wet when the fluid fills at least this fraction of the
/// kernel at its readout point, Σ_f V_f W ≥ 0.4. One spacing outside a submerged flat face the
/// sum is about 0.8 (the wall fills the rest of the support); a jet thinner than the kernel,
/// or spray, stays below and reads dry.
pub const WET_FRACTION: Real = 0.4;

/// Body-surface pressure at a surface point x_s with outward normal n, from the fluid around the
/// readout point x_r = x_s + n·δ one particle spacing δ outside:
/// P(x_s) = Σ_f [P_f + ρ_f (g − a)·(x_s − x_f)] V_f W(x_r − x_f, h_f) / Σ_f V_f W(x_r − x_f, h_f),
/// P_f = P(ρ_f) from the EOS, a the body's acceleration. Each fluid pressure is carried to the
/// surface along the pressure gradient of a fluid moving with the body, ∇P = ρ(g − a), the
/// correction of Adami, Hu & Adams (2012, eq. 27), so a submerged body at rest reads the
/// hydrostatic pressure exactly whatever part of the kernel the wall cuts off. Reading one
/// spacing out, rather than at the boundary particles (whose own pressures are extrapolated
/// from the few fluid particles near each), sums over a nearly full kernel of fluid.
///
/// Returns the pressure and the fluid's kernel fraction Σ_f V_f W (0 where no fluid is near;
/// see [`WET_FRACTION`]).
pub fn surface_pressure<const D: usize, K: KernelShape>(
    kernel: &KernelFn<K>,
    cells: &CellList<D>,
    eos: &Tait,
    p: View<'_, D>,
    x_s: &Vect<D>,
    x_r: &Vect<D>,
    g_minus_a: &Vect<D>,
) -> (Real, Real) {
    let (num, den) = shepard_sums(kernel, cells, x_r, p, |f| {
        eos.pressure(p.rho[f]) + p.rho[f] * g_minus_a.dot(&(x_s - p.pos[f]))
    });
    if den > 0.0 {
        (num / den, den)
    } else {
        (0.0, 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The mean over a face's points of fields whose face means are known: a linear field
    /// reads its centre value (to round-off), a quadratic one its mean over the segment or
    /// disc to the midpoint rule's error (a segment of diameter d: x² has mean d²/12, less
    /// (d/N)²/12 on N pieces, exactly; a disc of radius a: r² has mean a²/2, the grid's cells
    /// cut by the rim err by about a cell, within 4 % at N = 16).
    #[test]
    fn face_means_match_known_fields() {
        let mut pts = Vec::new();
        // 2D: a vertical wall (normal along x), a 12 mm face every 1 mm: N = 12.
        let (c, n) = (Vect::<2>::new(0.3, 0.1), Vect::<2>::new(-1.0, 0.0));
        face_points(&c, &n, 0.012, 0.001, &mut pts);
        assert_eq!(pts.len(), 12);
        let mean = |f: &dyn Fn(&Vect<2>) -> Real, p: &[Vect<2>]| {
            p.iter().map(f).sum::<Real>() / p.len() as Real
        };
        // Along the face only: x is the same everywhere.
        assert!(pts.iter().all(|p| (p[0] - 0.3).abs() < 1e-15));
        let linear = mean(&|p| 1e4 - 9810.0 * p[1], &pts);
        assert!((linear - (1e4 - 981.0)).abs() < 1e-9, "{linear}");
        let quad = mean(&|p| (p[1] - 0.1).powi(2), &pts);
        let want = 0.012f64.powi(2) / 12.0 - 0.001f64.powi(2) / 12.0;
        assert!((quad - want).abs() < 1e-15, "{quad} against {want}");
        // A face smaller than the spacing is its centre.
        face_points(&c, &n, 0.0005, 0.001, &mut pts);
        assert_eq!(pts, vec![c]);
        // 3D: a disc of radius 8 mm across a tilted normal, 16 × 16 cells.
        let n3 = Vect::<3>::new(1.0, 2.0, -0.5).normalize();
        let c3 = Vect::<3>::new(0.1, 0.2, 0.3);
        let mut p3 = Vec::new();
        face_points(&c3, &n3, 0.016, 0.001, &mut p3);
        assert!(
            p3.iter().all(|p| (p - c3).dot(&n3).abs() < 1e-15),
            "in the plane"
        );
        assert!(
            p3.iter().all(|p| (p - c3).norm() <= 0.008 + 1e-15),
            "in the disc"
        );
        let m3 = p3.iter().map(|p| (p - c3).norm_squared()).sum::<Real>() / p3.len() as Real;
        let want3 = 0.008f64.powi(2) / 2.0;
        assert!((m3 / want3 - 1.0).abs() < 0.04, "{m3} against {want3}");
        let lin3 = p3
            .iter()
            .map(|p| 3.0 + p.dot(&Vect::<3>::new(5.0, -7.0, 2.0)))
            .sum::<Real>()
            / p3.len() as Real;
        let at_c = 3.0 + c3.dot(&Vect::<3>::new(5.0, -7.0, 2.0));
        assert!(
            (lin3 - at_c).abs() < 1e-12,
            "the grid is symmetric about the centre"
        );
    }

    /// Box averages of p(t) = sin(ωt) fed at uneven steps: each sample is the period's mean
    /// (cos ωa − cos ωb)/(ω(b − a)) to the rectangle rule's error (O(ω dt), dt ≤ T/50 here:
    /// within 3 % of the amplitude), stamped at the period's end; a period inside one step
    /// reads that step's value; dry readings count 0 and a sample is dry only if all were.
    #[test]
    fn box_average_is_the_mean_over_each_period() {
        let (period, w) = (1e-3, 2.0 * std::f64::consts::PI * 150.0);
        let mut avg = BoxAverage::new(period, 0.0);
        let mut out = Vec::new();
        let mut t = 0.0;
        let mut k = 0u32;
        while t < 0.0101 {
            // Steps of 9 to 20 µs, cutting the period boundaries anywhere.
            let dt = 1e-6 * (9.0 + (k * 7 % 12) as Real);
            t += dt;
            k += 1;
            avg.add(t, Some((w * t).sin()), |time, m| out.push((time, m)));
        }
        assert_eq!(out.len(), 10);
        for (i, &(time, m)) in out.iter().enumerate() {
            let (a, b) = (i as Real * period, (i + 1) as Real * period);
            assert!((time - b).abs() < 1e-15, "stamped at the period's end");
            let exact = ((w * a).cos() - (w * b).cos()) / (w * period);
            assert!(
                (m.unwrap() - exact).abs() < 0.03,
                "{i}: {m:?} against {exact}"
            );
        }
        // A step longer than several periods: each reads the step's value.
        let mut avg = BoxAverage::new(1e-3, 0.0);
        let mut out = Vec::new();
        avg.add(2.5e-3, Some(7.0), |time, m| out.push((time, m)));
        assert_eq!(out, vec![(1e-3, Some(7.0)), (2e-3, Some(7.0))]);
        // Dry for half a period counts 0: the mean halves; all dry is dry.
        let mut avg = BoxAverage::new(1e-3, 0.0);
        let mut out = Vec::new();
        avg.add(0.5e-3, None, |time, m| out.push((time, m)));
        avg.add(1e-3, Some(4.0), |time, m| out.push((time, m)));
        avg.add(2e-3, None, |time, m| out.push((time, m)));
        assert_eq!(out.len(), 2);
        assert!((out[0].1.unwrap() - 2.0).abs() < 1e-12);
        assert_eq!(out[1].1, None);
    }
}
