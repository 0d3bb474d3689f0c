//! Pressure probes: pressure interpolated from the fluid at a point.

use crate::sph::eos::Tait;
use crate::sph::kernel::{KernelFn, KernelShape};
use crate::sph::math::{Real, Vect};
use crate::sph::neighbours::CellList;
use crate::sph::particles::View;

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
    pub wet: bool,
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
