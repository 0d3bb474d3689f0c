//! Shepard density filter (seed eqs. 6-16, 6-17).

use crate::sph::kernel::{KernelFn, KernelShape};
use crate::sph::math::Real;
use crate::sph::neighbours::CellList;
use crate::sph::particles::View;
use rayon::prelude::*;

/// Shepard filter: ρ_i ← Σ_j m_j W̃_ij, W̃_ij = W_ij / Σ_j (m_j/ρ_j) W_ij, sums over all
/// neighbours including j = i, W_ij at the pair's h_ij [Colagrossi & Landrini 2003; seed
/// eqs. 6-16, 6-17].
/// Applied to fluid particles; `out` receives the filtered densities (boundary entries are
/// copied unchanged) and the caller swaps it in.
pub fn shepard_filter<const D: usize, K: KernelShape>(
    kernel: &KernelFn<K>,
    cells: &CellList<D>,
    p: View<'_, D>,
    out: &mut [Real],
) {
    out.par_iter_mut().enumerate().for_each(|(i, out_i)| {
        if !p.kind[i].is_fluid() {
            *out_i = p.rho[i];
            return;
        }
        let pi = p.pos[i];
        let mut num = 0.0;
        let mut den = 0.0;
        for j in cells.ranges(i).candidates() {
            let r2 = (pi - p.pos[j]).norm_squared();
            let w = kernel.w_pair(r2, p.h[i], p.h[j]);
            if w != 0.0 {
                num += p.mass[j] * w;
                den += p.mass[j] / p.rho[j] * w;
            }
        }
        *out_i = if den > 0.0 { num / den } else { p.rho[i] };
    });
}
