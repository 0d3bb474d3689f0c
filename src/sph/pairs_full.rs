//! The full-shell pair loop: every particle gathers the terms of [`crate::sph::physics`] from
//! all its neighbours and writes only its own rates, so a pair is evaluated from both sides
//! with the same floating-point operations on r_ij = −r_ji (action equals reaction to
//! round-off). The 2D runs take it: their rows of candidates are one or two batches of lanes
//! long, so the half shell's fewer rows save less than the partner's stores cost
//! (`super::half_shell` measured 15 % slower on the 2D dam break, 1 thread).

// Per-axis loops index the lane arrays of r_ij, v_ij and the sums together.
#![allow(clippy::needless_range_loop)]

use super::*;

/// One particle's results of the pair loop.
#[derive(Debug, Clone, Copy, Default)]
struct Out<const D: usize> {
    rates: Rates<D>,
    extra: ExtraRates<D>,
    interface: InterfaceSum<D>,
    /// The largest viscous criterion over the particle's pairs (fluid only).
    visc: Real,
}

/// The loop over particles on one SIMD path: every particle's [`particle_rates`] through the
/// path's entry point. With `VAR` the interface sums are written too.
#[allow(clippy::too_many_arguments)]
pub(super) fn run_loop<
    const D: usize,
    K: KernelShape,
    const XSPH: bool,
    const ENERGY: bool,
    const VAR: bool,
>(
    simd: SimdPath,
    kernel: &KernelFn<K>,
    cells: &CellList<D>,
    terms: &PairTerms<D>,
    kind: &[Kind],
    pd: &PairData<D>,
    rates: &mut [Rates<D>],
    extra: &mut [ExtraRates<D>],
    interface: &mut [InterfaceSum<D>],
) -> RateMaxima {
    let one = |i: usize| -> Out<D> {
        match simd {
            SimdPath::Portable => {
                particle_rates::<D, K, P4, XSPH, ENERGY, VAR>(i, kernel, cells, terms, kind, pd)
            }
            // SAFETY: a SimdPath other than Portable exists only where `available()` said the
            // CPU has it (SimdPath::parse / detect).
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx2 => unsafe {
                entry::avx2::<D, K, XSPH, ENERGY, VAR>(i, kernel, cells, terms, kind, pd)
            },
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx512 => unsafe {
                entry::avx512::<D, K, XSPH, ENERGY, VAR>(i, kernel, cells, terms, kind, pd)
            },
            #[cfg(not(target_arch = "x86_64"))]
            _ => unreachable!("only the portable path exists off x86-64"),
        }
    };
    // The time step's maxima over the fluid, |a|² and the viscous criterion, are reduced in
    // the same pass.
    let maxima = |i: usize, r: &Rates<D>, visc: Real| {
        if kind[i].is_fluid() {
            (r.acc.norm_squared(), visc)
        } else {
            (0.0, 0.0)
        }
    };
    let largest = |a: (Real, Real), b: (Real, Real)| (a.0.max(b.0), a.1.max(b.1));
    // The optional arrays are zipped in only when they are written, so that a run without
    // them neither holds nor touches them.
    let (acc2, visc_dt) = match (VAR, XSPH || ENERGY) {
        (false, false) => rates
            .par_iter_mut()
            .with_min_len(128)
            .enumerate()
            .map(|(i, r)| {
                let o = one(i);
                *r = o.rates;
                maxima(i, r, o.visc)
            })
            .reduce(|| (0.0, 0.0), largest),
        (false, true) => rates
            .par_iter_mut()
            .zip(extra.par_iter_mut())
            .with_min_len(128)
            .enumerate()
            .map(|(i, (r, e))| {
                let o = one(i);
                (*r, *e) = (o.rates, o.extra);
                maxima(i, r, o.visc)
            })
            .reduce(|| (0.0, 0.0), largest),
        (true, false) => rates
            .par_iter_mut()
            .zip(interface.par_iter_mut())
            .with_min_len(128)
            .enumerate()
            .map(|(i, (r, c))| {
                let o = one(i);
                (*r, *c) = (o.rates, o.interface);
                maxima(i, r, o.visc)
            })
            .reduce(|| (0.0, 0.0), largest),
        (true, true) => rates
            .par_iter_mut()
            .zip(extra.par_iter_mut())
            .zip(interface.par_iter_mut())
            .with_min_len(128)
            .enumerate()
            .map(|(i, ((r, e), c))| {
                let o = one(i);
                (*r, *e, *c) = (o.rates, o.extra, o.interface);
                maxima(i, r, o.visc)
            })
            .reduce(|| (0.0, 0.0), largest),
    };
    RateMaxima {
        acc: acc2.sqrt(),
        visc_dt,
    }
}

/// The `#[target_feature]` entry points: [`particle_rates`] compiled with each path's
/// instruction set (everything it calls is `#[inline(always)]`).
#[cfg(target_arch = "x86_64")]
mod entry {
    use super::*;
    use crate::sph::lanes::{Avx2x4, Avx512x8};

    #[target_feature(enable = "avx2")]
    pub(super) fn avx2<
        const D: usize,
        K: KernelShape,
        const XSPH: bool,
        const ENERGY: bool,
        const VAR: bool,
    >(
        i: usize,
        kernel: &KernelFn<K>,
        cells: &CellList<D>,
        terms: &PairTerms<D>,
        kind: &[Kind],
        pd: &PairData<D>,
    ) -> Out<D> {
        particle_rates::<D, K, Avx2x4, XSPH, ENERGY, VAR>(i, kernel, cells, terms, kind, pd)
    }

    #[target_feature(enable = "avx512f,avx2,fma")]
    pub(super) fn avx512<
        const D: usize,
        K: KernelShape,
        const XSPH: bool,
        const ENERGY: bool,
        const VAR: bool,
    >(
        i: usize,
        kernel: &KernelFn<K>,
        cells: &CellList<D>,
        terms: &PairTerms<D>,
        kind: &[Kind],
        pd: &PairData<D>,
    ) -> Out<D> {
        particle_rates::<D, K, Avx512x8, XSPH, ENERGY, VAR>(i, kernel, cells, terms, kind, pd)
    }
}

/// One particle's rates (and its interface sum with `VAR`) on lanes `V`.
#[inline(always)]
fn particle_rates<
    const D: usize,
    K: KernelShape,
    V: Lanes,
    const XSPH: bool,
    const ENERGY: bool,
    const VAR: bool,
>(
    i: usize,
    kernel: &KernelFn<K>,
    cells: &CellList<D>,
    terms: &PairTerms<D>,
    kind: &[Kind],
    pd: &PairData<D>,
) -> Out<D> {
    match kind[i] {
        Kind::Fluid => fluid_rates::<D, K, V, XSPH, ENERGY, VAR>(i, kernel, cells, terms, pd),
        Kind::Wall if !terms.boundary_continuity => Default::default(),
        Kind::Wall => Out {
            rates: boundary_rates::<D, K, V, VAR>(i, false, kernel, cells, terms, pd),
            ..Out::default()
        },
        Kind::Body(_) => Out {
            rates: boundary_rates::<D, K, V, VAR>(i, true, kernel, cells, terms, pd),
            ..Out::default()
        },
    }
}

#[inline(always)]
fn fluid_rates<
    const D: usize,
    K: KernelShape,
    V: Lanes,
    const XSPH: bool,
    const ENERGY: bool,
    const VAR: bool,
>(
    i: usize,
    kernel: &KernelFn<K>,
    cells: &CellList<D>,
    t: &PairTerms<D>,
    pd: &PairData<D>,
) -> Out<D> {
    let own = pd.own_lanes::<V>(i);
    let rhoi = own.0;
    let rhohi = V::splat(if t.fourtakas { pd.rho_h[i] } else { 0.0 });
    let grad_i: [V; D] =
        std::array::from_fn(|k| V::splat(if t.antuono { pd.grad_rho[k][i] } else { 0.0 }));
    let alpha = V::splat(t.alpha);
    let boundary_factor = V::splat(t.boundary_viscosity);
    let tdhc_run = V::splat(t.two_delta_h_c0);
    let tdc = V::splat(t.two_delta_c0);
    let zero = V::splat(0.0);
    let one = V::splat(1.0);
    let mut acc = [zero; D];
    let mut xs = [zero; D];
    let (mut drho, mut du, mut vmax) = (zero, zero, zero);
    // Interface sums (VAR only): C_i, ∇C_i, and the largest level or h difference seen.
    let (mut csum, mut gc, mut mixed) = (zero, [zero; D], zero);
    let (hi, leveli) = if VAR {
        (V::splat(pd.h[i]), V::splat(pd.level[i]))
    } else {
        (zero, zero)
    };
    let ranges = cells.ranges(i);
    for_each_neighbour_batch::<D, K, V, VAR, false>(
        i,
        ranges,
        false,
        kernel,
        t,
        pd,
        #[inline(always)]
        |l| {
            let vdg = l.fac * l.vdotr;
            let (mj, rhoj) = (l.mass(pd), l.get(&pd.rho));
            drho += continuity::continuity(mj, vdg);
            // Fluid–boundary pairs use α·(boundary factor).
            let fl = l.get(&pd.fluid);
            let alpha_ij = alpha * (fl + (one - fl) * boundary_factor);
            let (bracket, inv_r2e) = bracket_with_viscosity(l, pd, alpha_ij, own);
            let coef = mj * bracket * l.fac;
            for k in 0..D {
                acc[k] = l.dx[k].neg_mul_add(coef, acc[k]);
            }
            if ENERGY {
                du += energy::thermal_energy(mj, bracket, vdg);
            }
            vmax = vmax.max(V::select(l.m, (l.h * l.vdotr * inv_r2e).abs(), zero));
            if t.two_delta_h_c0 != 0.0 {
                let psi = if t.fourtakas {
                    density_diffusion::fourtakas_psi(rhoi, rhoj, rhohi, l.get(&pd.rho_h))
                } else {
                    rhoj - rhoi
                };
                let vol = l.get(&pd.vol) * fl;
                let tdhc = if VAR { tdc * l.h } else { tdhc_run };
                drho += density_diffusion::molteni_colagrossi(tdhc, psi, l.fac, l.r2, inv_r2e, vol);
                if t.antuono {
                    let mut gr = zero;
                    for k in 0..D {
                        gr += (grad_i[k] + l.get(&pd.grad_rho[k])) * l.dx[k];
                    }
                    drho += density_diffusion::antuono_correction(tdhc, l.fac, gr, vol);
                }
            }
            let w_var = if VAR {
                V::select(l.m, kernel.w_at(l.r, l.inv_h), zero)
            } else {
                zero
            };
            if XSPH {
                let w = if VAR {
                    w_var
                } else {
                    V::select(l.m, kernel.w_unmasked(l.r), zero)
                };
                let wgt = xsph::xsph_weight(mj, V::splat(0.5) * (rhoi + rhoj), w * fl);
                for k in 0..D {
                    xs[k] += l.dv[k] * wgt;
                }
            }
            if VAR {
                let vol = l.get(&pd.vol);
                csum += vol * w_var;
                let vf = vol * l.fac;
                for k in 0..D {
                    gc[k] += l.dx[k] * vf;
                }
                let differs = (l.get(&pd.h) - hi).abs() + (l.get(&pd.level) - leveli).abs();
                mixed = mixed.max(V::select(l.m, differs, zero));
            }
        },
    );
    let rates = Rates {
        acc: Vect::<D>::from_fn(|k, _| acc[k].sum()) + t.gravity,
        drho: drho.sum(),
    };
    let extra = ExtraRates {
        du: du.sum(),
        xsph: Vect::<D>::from_fn(|k, _| xs[k].sum()),
    };
    let interface = if VAR {
        InterfaceSum {
            grad_c: Vect::<D>::from_fn(|k, _| gc[k].sum()),
            kernel_sum: csum.sum() + pd.vol[i] * kernel.w_at(0.0, 1.0 / pd.h[i]),
            mixed: mixed.hmax() > 0.0,
        }
    } else {
        InterfaceSum::default()
    };
    Out {
        rates,
        extra,
        interface,
        visc: vmax.hmax(),
    }
}

/// A boundary particle gathers from fluid neighbours only: continuity when the wall model
/// evolves boundary density, and for a body particle the momentum bracket, which is the exact
/// reaction to the fluid-side force (the same operations on r_ji = −r_ij).
#[inline(always)]
fn boundary_rates<const D: usize, K: KernelShape, V: Lanes, const VAR: bool>(
    i: usize,
    body: bool,
    kernel: &KernelFn<K>,
    cells: &CellList<D>,
    t: &PairTerms<D>,
    pd: &PairData<D>,
) -> Rates<D> {
    let own = pd.own_lanes::<V>(i);
    let alpha_b = V::splat(t.alpha * t.boundary_viscosity);
    let zero = V::splat(0.0);
    let mut acc = [zero; D];
    let mut drho = zero;
    let ranges = cells.fluid_ranges(i);
    for_each_neighbour_batch::<D, K, V, VAR, false>(
        i,
        ranges,
        true,
        kernel,
        t,
        pd,
        #[inline(always)]
        |l| {
            let mj = l.mass(pd);
            if t.boundary_continuity {
                drho += continuity::continuity(mj, l.fac * l.vdotr);
            }
            if body {
                let (bracket, _) = bracket_with_viscosity(l, pd, alpha_b, own);
                let coef = mj * bracket * l.fac;
                for k in 0..D {
                    acc[k] = l.dx[k].neg_mul_add(coef, acc[k]);
                }
            }
        },
    );
    Rates {
        acc: Vect::<D>::from_fn(|k, _| acc[k].sum()),
        drho: drho.sum(),
    }
}
