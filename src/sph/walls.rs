//! Wall models: how boundary particles (tank walls and bodies) get their density and pressure.

use crate::sph::eos::Tait;
use crate::sph::kernel::{KernelFn, KernelShape};
use crate::sph::math::{Real, Vect};
use crate::sph::neighbours::CellList;
use crate::sph::particles::Kind;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The boundary model a case selects.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default,
)]
#[serde(rename_all = "snake_case")]
pub enum WallModel {
    /// Dynamic boundary particles (Crespo, Gómez-Gesteira & Dalrymple 2007, the seed's DBC):
    /// wall particles evolve ρ by continuity with the fluid and take P from the EOS.
    Dynamic,
    /// Extrapolated wall pressure (Adami, Hu & Adams 2012, J. Comput. Phys. 231:7057).
    #[default]
    Extrapolated,
}

/// Adami, Hu & Adams (2012), eq. 27:
/// P_w = [Σ_f P_f W_wf + (g − a_w) · Σ_f ρ_f r_wf W_wf] / Σ_f W_wf, r_wf = r_w − r_f,
/// ρ_w from the inverse Tait EOS. A wall particle with no fluid neighbour gets (ρ₀, 0), and the
/// extrapolated pressure is floored at 0 so that walls never pull on the fluid (no adhesion).
///
/// Reads fluid `pos`, `rho`, `press`; writes (ρ_w, P_w) of every boundary particle into `out`
/// (entries of fluid particles are left untouched). `wall_acc[k]` is the acceleration of body k;
/// tank walls are at rest.
#[allow(clippy::too_many_arguments)]
pub fn extrapolate_wall_pressure<const D: usize, K: KernelShape>(
    kernel: &KernelFn<K>,
    cells: &CellList<D>,
    eos: &Tait,
    gravity: &Vect<D>,
    wall_acc: &[Vect<D>],
    pos: &[Vect<D>],
    rho: &[Real],
    press: &[Real],
    kind: &[Kind],
    out: &mut [(Real, Real)],
) {
    out.par_iter_mut()
        .with_min_len(128)
        .enumerate()
        .for_each(|(w, o)| {
            let a_w = match kind[w] {
                Kind::Fluid => return,
                Kind::Wall => Vect::<D>::zeros(),
                Kind::Body(k) => wall_acc[k as usize],
            };
            let pw = pos[w];
            let (mut sw, mut spw) = (0.0, 0.0);
            let mut srw = Vect::<D>::zeros();
            cells.for_each_fluid_range(cells.cell_of(w), |s, e| {
                for f in s..e {
                    if !kind[f].is_fluid() {
                        continue;
                    }
                    let rwf = pw - pos[f];
                    let r2 = rwf.norm_squared();
                    if r2 < kernel.support2 {
                        let wgt = kernel.w(r2.sqrt());
                        sw += wgt;
                        spw += press[f] * wgt;
                        srw += rwf * (rho[f] * wgt);
                    }
                }
            });
            *o = if sw > 0.0 {
                let p = ((spw + (gravity - a_w).dot(&srw)) / sw).max(0.0);
                (eos.density(p), p)
            } else {
                (eos.rho0, 0.0)
            };
        });
}
