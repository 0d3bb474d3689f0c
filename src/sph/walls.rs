//! Wall models: how boundary particles (tank walls and bodies) get their density and pressure.
//! A new model is one variant of [`WallModel`] and its function here: the step asks the model
//! for the boundary state ([`WallModel::boundary_state`]) and whether boundary particles evolve
//! their density by continuity ([`WallModel::evolves_density`]).

use crate::sph::eos::Tait;
use crate::sph::kernel::{KernelFn, KernelShape};
use crate::sph::math::{Real, Vect};
use crate::sph::mirror::Mirrors;
use crate::sph::neighbours::CellList;
use crate::sph::particles::Column;
use crate::sph::particles::{Kind, View};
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

/// What the wall models read besides the particles.
pub struct WallInputs<'a, const D: usize> {
    pub eos: &'a Tait,
    /// Gravity (m/s²).
    pub gravity: &'a Vect<D>,
    /// Acceleration of each body over the last step (m/s²); tank walls are at rest.
    pub body_acc: &'a [Vect<D>],
    /// Symmetry planes whose walls are the mirror image of the water: the tank walls beyond
    /// them take their whole state from [`crate::sph::mirror::Images`] after this, so the
    /// wall model leaves them out.
    pub images: Option<&'a Mirrors>,
}

impl WallModel {
    /// Whether boundary particles evolve ρ by continuity with the fluid (the integrator advances
    /// their density) and so take their pressure from the EOS of it, like the fluid, in the
    /// step's EOS pass: P_b = B((ρ_b/ρ₀)^γ − 1) [Crespo et al. 2007].
    #[inline]
    pub fn evolves_density(self) -> bool {
        match self {
            WallModel::Dynamic => true,
            WallModel::Extrapolated => false,
        }
    }

    /// Sets the density and pressure of every boundary particle for this evaluation, after the
    /// EOS pass (which has set the fluid's pressures, and the boundary's where
    /// [`WallModel::evolves_density`]). `scratch` holds one (ρ, P) per particle.
    // Eleven: the arrays it reads and writes are named one by one (ρ and P are written while
    // positions, masses and smoothing lengths are read, so they cannot share one view).
    #[allow(clippy::too_many_arguments)]
    pub fn boundary_state<const D: usize, K: KernelShape>(
        self,
        kernel: &KernelFn<K>,
        cells: &CellList<D>,
        inputs: &WallInputs<'_, D>,
        rho: &mut [Real],
        press: &mut [Real],
        kind: &[Kind],
        pos: &[Vect<D>],
        mass: &Column,
        h: &Column,
        scratch: &mut [(Real, Real)],
    ) {
        match self {
            // Density by continuity (the pair loop), pressure from the EOS pass.
            WallModel::Dynamic => {}
            WallModel::Extrapolated => {
                let view = View {
                    pos,
                    rho,
                    mass,
                    h,
                    kind,
                };
                extrapolate_wall_pressure(kernel, cells, inputs, view, press, scratch);
                (&mut press[..], &mut rho[..], kind, &scratch[..])
                    .into_par_iter()
                    .with_min_len(1024)
                    .for_each(|(pr, rho, k, &(rw, pw))| {
                        if !k.is_fluid() {
                            *rho = rw;
                            *pr = pw;
                        }
                    });
            }
        }
    }
}

/// Adami, Hu & Adams (2012), eq. 27:
/// P_w = [Σ_f P_f W_wf + (g − a_w) · Σ_f ρ_f r_wf W_wf] / Σ_f W_wf, r_wf = r_w − r_f,
/// ρ_w from the inverse Tait EOS, W_wf at the pair's h_wf. A wall particle with no fluid neighbour gets (ρ₀, 0), and the
/// extrapolated pressure is floored at 0 so that walls never pull on the fluid (no adhesion).
///
/// Reads fluid positions, densities and `press`; writes (ρ_w, P_w) of every boundary particle
/// into `out` (entries of fluid particles are left untouched; tank walls beyond the planes,
/// when `inputs.images` is set, get (ρ₀, 0) and then their particle's state).
pub fn extrapolate_wall_pressure<const D: usize, K: KernelShape>(
    kernel: &KernelFn<K>,
    cells: &CellList<D>,
    inputs: &WallInputs<'_, D>,
    p: View<'_, D>,
    press: &[Real],
    out: &mut [(Real, Real)],
) {
    let eos = inputs.eos;
    out.par_iter_mut()
        .with_min_len(128)
        .enumerate()
        .for_each(|(w, o)| {
            let pw = p.pos[w];
            let a_w = match p.kind[w] {
                Kind::Fluid => return,
                // An image takes its particle's state after this ([`crate::sph::mirror::Images`]);
                // a slot left over keeps the state of no water.
                Kind::Wall if inputs.images.is_some_and(|m| m.is_beyond(&pw)) => {
                    *o = (eos.rho0, 0.0);
                    return;
                }
                Kind::Wall => Vect::<D>::zeros(),
                Kind::Body(k) => inputs.body_acc[k as usize],
            };
            let (mut sw, mut spw) = (0.0, 0.0);
            let mut srw = Vect::<D>::zeros();
            let hw = p.h[w];
            // A loop over each range rather than `candidates()`: the flattened iterator's
            // bookkeeping per candidate was a third of this pass on the coarse 3D rig.
            for (a, b) in cells.fluid_ranges(w) {
                #[allow(clippy::needless_range_loop)] // f indexes five columns
                for f in a..b {
                    if !p.kind[f].is_fluid() {
                        continue;
                    }
                    let rwf = pw - p.pos[f];
                    let wgt = kernel.w_pair(rwf.norm_squared(), hw, p.h[f]);
                    if wgt != 0.0 {
                        sw += wgt;
                        spw += press[f] * wgt;
                        srw += rwf * (p.rho[f] * wgt);
                    }
                }
            }
            *o = if sw > 0.0 {
                let pr = ((spw + (inputs.gravity - a_w).dot(&srw)) / sw).max(0.0);
                (eos.density(pr), pr)
            } else {
                (eos.rho0, 0.0)
            };
        });
}
