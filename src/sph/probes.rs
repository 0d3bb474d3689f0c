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
