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
    let (mut num, mut den) = (0.0, 0.0);
    for f in cells.ranges_at(x).candidates() {
        if !p.kind[f].is_fluid() {
            continue;
        }
        let r2 = (x - p.pos[f]).norm_squared();
        let w = kernel.w_pair(r2, p.h[f], p.h[f]);
        if w != 0.0 {
            let vw = p.mass[f] / p.rho[f] * w;
            num += eos.pressure(p.rho[f]) * vw;
            den += vw;
        }
    }
    (den > 0.0).then(|| num / den)
}
