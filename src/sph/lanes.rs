//! Lane types for the pair loop, the [`Num`] trait that lets each physics term be written once
//! for a scalar `f64` and for lanes, and the choice of instruction set at run time.
//!
//! The pair loop runs in single precision: it reads the f32 copy of the state that
//! [`crate::sph::pairs::PairData`] packs (positions about an origin inside the domain, density
//! as ρ − ρ₀, so that neither loses its small differences to a large offset) and adds into f32
//! sums; the state itself and its integration stay in f64. It takes neighbour candidates
//! [`Lanes::W`] at a time from contiguous struct-of-arrays data, computes every term
//! branch-free and masks out the lanes that are not neighbours. Three lane types implement
//! [`Lanes`]:
//! - [`P8`]: eight plain f32 (any CPU; SSE2 on x86-64);
//! - [`Avx2x8`]: eight f32 in an AVX register, the same IEEE operations as [`P8`] lane by lane
//!   (no fused or reassociated operations), so its results are bit-identical to [`P8`];
//! - [`Avx512x16`]: sixteen f32 in an AVX-512 register. Division and square root go through
//!   the hardware estimates (`vrcp14ps`, `vrsqrt14ps`, 14 bits) and one Newton step with fused
//!   multiply-adds, which keeps them within an ulp or two of the IEEE result at a fraction of
//!   the divider's cost; with sixteen lanes the per-lane sums also group the neighbours
//!   differently. Its results therefore differ from [`P8`] by round-off (`tests/simd_paths.rs`
//!   bounds how much); on every path they do not depend on the thread count.
//!
//! [`SimdPath`] picks the widest path the CPU has when a simulation is built
//! (`is_x86_feature_detected!`), or the one `SPLASHDOWN_SIMD` names. The pair loop enters the
//! generic code through `#[target_feature]` functions, so one binary built for plain x86-64 runs
//! every path; everything below them is `#[inline(always)]` so that it is compiled with the
//! entry's instruction set.

use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

pub trait Num:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    type Mask: Copy;
    fn splat(x: f64) -> Self;
    fn sqrt(self) -> Self;
    fn exp(self) -> Self;
    fn min(self, o: Self) -> Self;
    fn max(self, o: Self) -> Self;
    fn abs(self) -> Self;
    fn lt(self, o: Self) -> Self::Mask;
    /// Lane-wise `if m { a } else { b }`.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// self·b + c: one rounding where the lanes fuse it (AVX-512), two elsewhere, so that
    /// the portable and AVX2 paths stay bit-identical.
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        self * b + c
    }
    /// c − self·b, fused like [`Num::mul_add`].
    #[inline(always)]
    fn neg_mul_add(self, b: Self, c: Self) -> Self {
        c - self * b
    }
}

impl Num for f64 {
    type Mask = bool;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        f64::exp(self)
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        if o < self {
            o
        } else {
            self
        }
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        if o > self {
            o
        } else {
            self
        }
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> bool {
        self < o
    }
    #[inline(always)]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m {
            a
        } else {
            b
        }
    }
}

/// Lanes of f32 as the pair loop uses them, on top of the arithmetic of [`Num`].
pub trait Lanes: Num + AddAssign + SubAssign {
    /// Number of lanes.
    const W: usize;
    /// `a[j..j + W]`, without a bounds check (the pair loop's loads are a tenth of its
    /// instructions with one: 12 % of the 2D dam break's under callgrind).
    ///
    /// # Safety
    /// `j + W <= a.len()`: the pair loop's arrays keep [`crate::sph::pairs::PAD`] ≥ W padding
    /// entries after the particles, and candidates j are particles.
    unsafe fn load(a: &[f32], j: usize) -> Self;
    /// The W values at `p`, without a bounds check.
    ///
    /// # Safety
    /// `p..p + W` is readable (the half-shell pair loop's accumulators, n + PAD long).
    unsafe fn load_ptr(p: *const f32) -> Self;
    /// Stores the W lanes at `p..p + W`.
    ///
    /// # Safety
    /// `p..p + W` is writable and no other thread accesses it meanwhile (the half-shell
    /// pair loop's colouring, [`crate::sph::pairs`]).
    unsafe fn store_ptr(self, p: *mut f32);
    /// Stores the first `n` lanes (n < W) at `p..p + n` and touches nothing after.
    ///
    /// # Safety
    /// As [`Lanes::store_ptr`] for `p..p + n`.
    unsafe fn store_first_ptr(self, p: *mut f32, n: usize);
    /// The lanes k whose index j + k lies in `lo..end`, found on the integers (the same
    /// lanes on every path, for any number of particles).
    fn index_mask(j: usize, lo: usize, end: usize) -> Self::Mask;
    fn gt(self, o: Self) -> Self::Mask;
    fn mask_and(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    fn mask_any(m: Self::Mask) -> bool;
    /// Sum of the lanes, each taken to f64 and added in a fixed order (pairwise).
    fn sum(self) -> f64;
    /// Largest lane.
    fn hmax(self) -> f64;
}

/// Sum of eight f32 in f64, pairwise: the order [`Lanes::sum`] fixes for eight lanes.
#[inline(always)]
fn sum8(a: &[f32]) -> f64 {
    let d = |k: usize| f64::from(a[k]);
    ((d(0) + d(1)) + (d(2) + d(3))) + ((d(4) + d(5)) + (d(6) + d(7)))
}

/// Largest of eight f32, as f64.
#[inline(always)]
fn max8(a: &[f32]) -> f64 {
    let m = |x: f32, y: f32| if y > x { y } else { x };
    f64::from(m(
        m(m(a[0], a[1]), m(a[2], a[3])),
        m(m(a[4], a[5]), m(a[6], a[7])),
    ))
}

/// Lane k of `index_mask` for k in 0..W: set exactly when j + k lies in lo..end.
#[inline(always)]
fn in_range(j: usize, k: usize, lo: usize, end: usize) -> bool {
    let i = j + k;
    lo <= i && i < end
}

/// Eight plain f32 lanes: the portable path.
#[derive(Debug, Clone, Copy)]
pub struct P8(pub [f32; 8]);

macro_rules! p8_lanes {
    ($a:expr, $b:expr, |$x:ident, $y:ident| $e:expr) => {{
        let (a, b) = ($a.0, $b.0);
        P8(std::array::from_fn(|l| {
            let ($x, $y) = (a[l], b[l]);
            $e
        }))
    }};
}

impl Add for P8 {
    type Output = P8;
    #[inline(always)]
    fn add(self, o: P8) -> P8 {
        p8_lanes!(self, o, |x, y| x + y)
    }
}
impl Sub for P8 {
    type Output = P8;
    #[inline(always)]
    fn sub(self, o: P8) -> P8 {
        p8_lanes!(self, o, |x, y| x - y)
    }
}
impl Mul for P8 {
    type Output = P8;
    #[inline(always)]
    fn mul(self, o: P8) -> P8 {
        p8_lanes!(self, o, |x, y| x * y)
    }
}
impl Div for P8 {
    type Output = P8;
    #[inline(always)]
    fn div(self, o: P8) -> P8 {
        p8_lanes!(self, o, |x, y| x / y)
    }
}
impl Neg for P8 {
    type Output = P8;
    #[inline(always)]
    fn neg(self) -> P8 {
        P8(self.0.map(|x| -x))
    }
}
impl AddAssign for P8 {
    #[inline(always)]
    fn add_assign(&mut self, o: P8) {
        *self = *self + o;
    }
}
impl SubAssign for P8 {
    #[inline(always)]
    fn sub_assign(&mut self, o: P8) {
        *self = *self - o;
    }
}

impl Num for P8 {
    type Mask = [bool; 8];
    #[inline(always)]
    fn splat(x: f64) -> Self {
        P8([x as f32; 8])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        P8(self.0.map(f32::sqrt))
    }
    #[inline(always)]
    fn exp(self) -> Self {
        P8(self.0.map(f32::exp))
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        p8_lanes!(self, o, |x, y| if y < x { y } else { x })
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        p8_lanes!(self, o, |x, y| if y > x { y } else { x })
    }
    #[inline(always)]
    fn abs(self) -> Self {
        P8(self.0.map(f32::abs))
    }
    #[inline(always)]
    fn lt(self, o: Self) -> [bool; 8] {
        std::array::from_fn(|l| self.0[l] < o.0[l])
    }
    #[inline(always)]
    fn select(m: [bool; 8], a: Self, b: Self) -> Self {
        P8(std::array::from_fn(|l| if m[l] { a.0[l] } else { b.0[l] }))
    }
}

impl Lanes for P8 {
    const W: usize = 8;
    #[inline(always)]
    unsafe fn load(a: &[f32], j: usize) -> Self {
        debug_assert!(j + 8 <= a.len());
        // SAFETY: see the trait method: j + 8 ≤ a.len().
        unsafe {
            P8(std::ptr::read_unaligned(
                a.as_ptr().add(j) as *const [f32; 8]
            ))
        }
    }
    #[inline(always)]
    unsafe fn load_ptr(p: *const f32) -> Self {
        // SAFETY: see the trait method.
        unsafe { P8(std::ptr::read_unaligned(p as *const [f32; 8])) }
    }
    #[inline(always)]
    unsafe fn store_ptr(self, p: *mut f32) {
        // SAFETY: see the trait method.
        unsafe { std::ptr::write_unaligned(p as *mut [f32; 8], self.0) }
    }
    #[inline(always)]
    unsafe fn store_first_ptr(self, p: *mut f32, n: usize) {
        for l in 0..n.min(8) {
            // SAFETY: see the trait method.
            unsafe { *p.add(l) = self.0[l] };
        }
    }
    #[inline(always)]
    fn index_mask(j: usize, lo: usize, end: usize) -> [bool; 8] {
        std::array::from_fn(|k| in_range(j, k, lo, end))
    }
    #[inline(always)]
    fn gt(self, o: Self) -> [bool; 8] {
        std::array::from_fn(|l| self.0[l] > o.0[l])
    }
    #[inline(always)]
    fn mask_and(a: [bool; 8], b: [bool; 8]) -> [bool; 8] {
        std::array::from_fn(|l| a[l] & b[l])
    }
    #[inline(always)]
    fn mask_any(m: [bool; 8]) -> bool {
        m.iter().any(|&b| b)
    }
    #[inline(always)]
    fn sum(self) -> f64 {
        sum8(&self.0)
    }
    #[inline(always)]
    fn hmax(self) -> f64 {
        max8(&self.0)
    }
}

/// Which lane type the pair loop runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SimdPath {
    /// [`P8`]: any CPU.
    Portable,
    /// [`Avx2x8`]: x86-64 with AVX2.
    Avx2,
    /// [`Avx512x16`]: x86-64 with AVX-512F (and FMA).
    Avx512,
}

/// The environment variable that forces a path: `portable`, `avx2` or `avx512`.
pub const SIMD_ENV: &str = "SPLASHDOWN_SIMD";

impl SimdPath {
    /// Every path, narrowest first.
    pub const ALL: [SimdPath; 3] = [SimdPath::Portable, SimdPath::Avx2, SimdPath::Avx512];

    /// The name `check`, the progress line and the recording use.
    pub fn name(self) -> &'static str {
        match self {
            SimdPath::Portable => "portable",
            SimdPath::Avx2 => "avx2",
            SimdPath::Avx512 => "avx512",
        }
    }

    /// f32 lanes per pair-loop batch.
    pub fn lanes(self) -> usize {
        match self {
            SimdPath::Portable | SimdPath::Avx2 => 8,
            SimdPath::Avx512 => 16,
        }
    }

    /// Whether this CPU can run the path.
    pub fn available(self) -> bool {
        match self {
            SimdPath::Portable => true,
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx512 => {
                std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("fma")
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The widest path this CPU has.
    pub fn detect() -> SimdPath {
        *Self::ALL
            .iter()
            .rev()
            .find(|p| p.available())
            .expect("the portable path is always available")
    }

    /// The path `SPLASHDOWN_SIMD` names, or [`SimdPath::detect`] when it is unset or empty.
    /// A name that is not a path, or a path this CPU lacks, is an error naming the variable.
    pub fn from_env() -> Result<SimdPath, crate::error::Error> {
        match std::env::var(SIMD_ENV) {
            Ok(v) if !v.trim().is_empty() => Self::parse(v.trim()),
            _ => Ok(Self::detect()),
        }
    }

    /// A path by name, if this CPU has it.
    pub fn parse(name: &str) -> Result<SimdPath, crate::error::Error> {
        let path = Self::ALL
            .into_iter()
            .find(|p| p.name() == name)
            .ok_or_else(|| crate::error::Error::Simd {
                message: format!(
                    "{SIMD_ENV}={name}: not a SIMD path (one of portable, avx2, avx512)"
                ),
            })?;
        if path.available() {
            Ok(path)
        } else {
            Err(crate::error::Error::Simd {
                message: format!(
                    "{SIMD_ENV}={name}: this CPU does not have it (the widest it has is {})",
                    Self::detect().name()
                ),
            })
        }
    }
}

impl std::fmt::Display for SimdPath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(target_arch = "x86_64")]
pub use x86::{Avx2x8, Avx512x16};

/// The x86-64 lane types. SAFETY (every `unsafe` in this module): these types are only made
/// and used inside the pair loop's `#[target_feature]` entry points of their path, which the
/// loop calls only after [`SimdPath::available`] said yes; every method is `#[inline(always)]`
/// so that it is compiled into those entry points with their instruction set.
#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::{max8, Lanes, Num};
    use std::arch::x86_64::*;
    use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

    /// Eight f32 lanes in an AVX register; the same IEEE operations as [`super::P8`].
    #[derive(Debug, Clone, Copy)]
    pub struct Avx2x8(__m256);

    /// Sixteen f32 lanes in an AVX-512 register; division and square root by refined estimates.
    #[derive(Debug, Clone, Copy)]
    pub struct Avx512x16(__m512);

    macro_rules! ops {
        ([$($g:tt)*] $t:ty, $add:ident, $sub:ident, $mul:ident) => {
            impl<$($g)*> Add for $t {
                type Output = Self;
                #[inline(always)]
                fn add(self, o: Self) -> Self {
                    unsafe { Self($add(self.0, o.0)) }
                }
            }
            impl<$($g)*> Sub for $t {
                type Output = Self;
                #[inline(always)]
                fn sub(self, o: Self) -> Self {
                    unsafe { Self($sub(self.0, o.0)) }
                }
            }
            impl<$($g)*> Mul for $t {
                type Output = Self;
                #[inline(always)]
                fn mul(self, o: Self) -> Self {
                    unsafe { Self($mul(self.0, o.0)) }
                }
            }
            impl<$($g)*> AddAssign for $t {
                #[inline(always)]
                fn add_assign(&mut self, o: Self) {
                    *self = *self + o;
                }
            }
            impl<$($g)*> SubAssign for $t {
                #[inline(always)]
                fn sub_assign(&mut self, o: Self) {
                    *self = *self - o;
                }
            }
        };
    }
    ops!([] Avx2x8, _mm256_add_ps, _mm256_sub_ps, _mm256_mul_ps);
    ops!([] Avx512x16, _mm512_add_ps, _mm512_sub_ps, _mm512_mul_ps);

    impl Avx2x8 {
        /// The lanes as an array.
        #[inline(always)]
        pub fn to_array(self) -> [f32; 8] {
            let mut a = [0.0; 8];
            unsafe { _mm256_storeu_ps(a.as_mut_ptr(), self.0) };
            a
        }
    }
    impl Div for Avx2x8 {
        type Output = Self;
        #[inline(always)]
        fn div(self, o: Self) -> Self {
            unsafe { Avx2x8(_mm256_div_ps(self.0, o.0)) }
        }
    }
    impl Neg for Avx2x8 {
        type Output = Self;
        #[inline(always)]
        fn neg(self) -> Self {
            unsafe { Avx2x8(_mm256_xor_ps(self.0, _mm256_set1_ps(-0.0))) }
        }
    }
    impl Num for Avx2x8 {
        type Mask = __m256;
        #[inline(always)]
        fn splat(x: f64) -> Self {
            unsafe { Avx2x8(_mm256_set1_ps(x as f32)) }
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            unsafe { Avx2x8(_mm256_sqrt_ps(self.0)) }
        }
        #[inline(always)]
        fn exp(self) -> Self {
            let a = self.to_array().map(f32::exp);
            unsafe { Avx2x8(_mm256_loadu_ps(a.as_ptr())) }
        }
        /// Lane-wise `if o < self { o } else { self }`, as `P8`.
        #[inline(always)]
        fn min(self, o: Self) -> Self {
            unsafe { Avx2x8(_mm256_min_ps(o.0, self.0)) }
        }
        #[inline(always)]
        fn max(self, o: Self) -> Self {
            unsafe { Avx2x8(_mm256_max_ps(o.0, self.0)) }
        }
        #[inline(always)]
        fn abs(self) -> Self {
            unsafe { Avx2x8(_mm256_andnot_ps(_mm256_set1_ps(-0.0), self.0)) }
        }
        #[inline(always)]
        fn lt(self, o: Self) -> __m256 {
            unsafe { _mm256_cmp_ps::<_CMP_LT_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn select(m: __m256, a: Self, b: Self) -> Self {
            unsafe { Avx2x8(_mm256_blendv_ps(b.0, a.0, m)) }
        }
    }
    impl Lanes for Avx2x8 {
        const W: usize = 8;
        #[inline(always)]
        unsafe fn load(a: &[f32], j: usize) -> Self {
            debug_assert!(j + 8 <= a.len());
            // SAFETY: see the trait method: j + 8 ≤ a.len().
            unsafe { Avx2x8(_mm256_loadu_ps(a.as_ptr().add(j))) }
        }
        #[inline(always)]
        unsafe fn load_ptr(p: *const f32) -> Self {
            // SAFETY: see the trait method.
            unsafe { Avx2x8(_mm256_loadu_ps(p)) }
        }
        #[inline(always)]
        unsafe fn store_ptr(self, p: *mut f32) {
            // SAFETY: see the trait method.
            unsafe { _mm256_storeu_ps(p, self.0) }
        }
        #[inline(always)]
        unsafe fn store_first_ptr(self, p: *mut f32, n: usize) {
            // SAFETY: see the trait method; the mask's sign bits select lanes 0..n.
            unsafe {
                let idx = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
                let m = _mm256_cmpgt_epi32(_mm256_set1_epi32(n.min(8) as i32), idx);
                _mm256_maskstore_ps(p, m, self.0)
            }
        }
        /// On the integers: j + k > lo − 1 and end > j + k (indices below 2³¹).
        #[inline(always)]
        fn index_mask(j: usize, lo: usize, end: usize) -> __m256 {
            unsafe {
                let idx = _mm256_add_epi32(
                    _mm256_set1_epi32(j as i32),
                    _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7),
                );
                let from_lo = _mm256_cmpgt_epi32(idx, _mm256_set1_epi32(lo as i32 - 1));
                let before_end = _mm256_cmpgt_epi32(_mm256_set1_epi32(end as i32), idx);
                _mm256_castsi256_ps(_mm256_and_si256(from_lo, before_end))
            }
        }
        #[inline(always)]
        fn gt(self, o: Self) -> __m256 {
            unsafe { _mm256_cmp_ps::<_CMP_GT_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn mask_and(a: __m256, b: __m256) -> __m256 {
            unsafe { _mm256_and_ps(a, b) }
        }
        #[inline(always)]
        fn mask_any(m: __m256) -> bool {
            unsafe { _mm256_movemask_ps(m) != 0 }
        }
        /// [`sum8`]'s pairwise order in registers: the two halves widened to f64, then
        /// [d0+d1, d4+d5, d2+d3, d6+d7] by a horizontal add, the 128-bit halves of that added,
        /// and the two lanes (a store and eight scalar conversions were a fifth of the 2D pair
        /// loop's time once it ran in f32).
        #[inline(always)]
        fn sum(self) -> f64 {
            unsafe {
                let lo = _mm256_cvtps_pd(_mm256_castps256_ps128(self.0));
                let hi = _mm256_cvtps_pd(_mm256_extractf128_ps::<1>(self.0));
                let pairs = _mm256_hadd_pd(lo, hi);
                let quads = _mm_add_pd(
                    _mm256_castpd256_pd128(pairs),
                    _mm256_extractf128_pd::<1>(pairs),
                );
                _mm_cvtsd_f64(_mm_add_sd(quads, _mm_unpackhi_pd(quads, quads)))
            }
        }
        #[inline(always)]
        fn hmax(self) -> f64 {
            max8(&self.to_array())
        }
    }

    impl Avx512x16 {
        /// The lanes as an array.
        #[inline(always)]
        pub fn to_array(self) -> [f32; 16] {
            let mut a = [0.0; 16];
            unsafe { _mm512_storeu_ps(a.as_mut_ptr(), self.0) };
            a
        }
        /// 1/x: the 14-bit estimate and one Newton step y ← y + y(1 − xy), which squares the
        /// relative error (2⁻¹⁴ → 2⁻²⁸, below f32's 2⁻²⁴).
        #[inline(always)]
        fn recip(self) -> Self {
            unsafe {
                let one = _mm512_set1_ps(1.0);
                let y = _mm512_rcp14_ps(self.0);
                let e = _mm512_fnmadd_ps(self.0, y, one);
                Avx512x16(_mm512_fmadd_ps(y, e, y))
            }
        }
    }
    impl Div for Avx512x16 {
        type Output = Avx512x16;
        /// a/b = a · (1/b) (see `recip`); within an ulp or two of the IEEE quotient.
        #[inline(always)]
        #[allow(clippy::suspicious_arithmetic_impl)]
        fn div(self, o: Avx512x16) -> Avx512x16 {
            self * o.recip()
        }
    }
    impl Neg for Avx512x16 {
        type Output = Avx512x16;
        #[inline(always)]
        fn neg(self) -> Avx512x16 {
            unsafe {
                Avx512x16(_mm512_castsi512_ps(_mm512_xor_si512(
                    _mm512_castps_si512(self.0),
                    _mm512_set1_epi32(i32::MIN),
                )))
            }
        }
    }
    impl Num for Avx512x16 {
        type Mask = __mmask16;
        #[inline(always)]
        fn splat(x: f64) -> Self {
            unsafe { Avx512x16(_mm512_set1_ps(x as f32)) }
        }
        /// √x = x · x^(−1/2): the 14-bit estimate of x^(−1/2) and one Newton step
        /// y ← y + y(1 − xy²)/2; x is floored at the smallest normal number so that √0 = 0.
        #[inline(always)]
        fn sqrt(self) -> Self {
            unsafe {
                let x = _mm512_max_ps(self.0, _mm512_set1_ps(f32::MIN_POSITIVE));
                let (one, half) = (_mm512_set1_ps(1.0), _mm512_set1_ps(0.5));
                let y = _mm512_rsqrt14_ps(x);
                let xy = _mm512_mul_ps(x, y);
                let e = _mm512_fnmadd_ps(xy, y, one);
                let y = _mm512_fmadd_ps(_mm512_mul_ps(y, half), e, y);
                Avx512x16(_mm512_mul_ps(self.0, y))
            }
        }
        #[inline(always)]
        fn exp(self) -> Self {
            let a = self.to_array().map(f32::exp);
            unsafe { Avx512x16(_mm512_loadu_ps(a.as_ptr())) }
        }
        #[inline(always)]
        fn min(self, o: Self) -> Self {
            unsafe { Avx512x16(_mm512_min_ps(o.0, self.0)) }
        }
        #[inline(always)]
        fn max(self, o: Self) -> Self {
            unsafe { Avx512x16(_mm512_max_ps(o.0, self.0)) }
        }
        #[inline(always)]
        fn abs(self) -> Self {
            unsafe { Avx512x16(_mm512_abs_ps(self.0)) }
        }
        #[inline(always)]
        fn lt(self, o: Self) -> __mmask16 {
            unsafe { _mm512_cmp_ps_mask::<_CMP_LT_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn select(m: __mmask16, a: Self, b: Self) -> Self {
            unsafe { Avx512x16(_mm512_mask_blend_ps(m, b.0, a.0)) }
        }
        #[inline(always)]
        fn mul_add(self, b: Self, c: Self) -> Self {
            unsafe { Avx512x16(_mm512_fmadd_ps(self.0, b.0, c.0)) }
        }
        #[inline(always)]
        fn neg_mul_add(self, b: Self, c: Self) -> Self {
            unsafe { Avx512x16(_mm512_fnmadd_ps(self.0, b.0, c.0)) }
        }
    }
    impl Lanes for Avx512x16 {
        const W: usize = 16;
        #[inline(always)]
        unsafe fn load(a: &[f32], j: usize) -> Self {
            debug_assert!(j + 16 <= a.len());
            // SAFETY: see the trait method: j + 16 ≤ a.len().
            unsafe { Avx512x16(_mm512_loadu_ps(a.as_ptr().add(j))) }
        }
        #[inline(always)]
        unsafe fn load_ptr(p: *const f32) -> Self {
            // SAFETY: see the trait method.
            unsafe { Avx512x16(_mm512_loadu_ps(p)) }
        }
        #[inline(always)]
        unsafe fn store_ptr(self, p: *mut f32) {
            // SAFETY: see the trait method.
            unsafe { _mm512_storeu_ps(p, self.0) }
        }
        #[inline(always)]
        unsafe fn store_first_ptr(self, p: *mut f32, n: usize) {
            // SAFETY: see the trait method; mask bits 0..n.
            unsafe { _mm512_mask_storeu_ps(p, ((1u32 << n.min(16)) - 1) as __mmask16, self.0) }
        }
        /// The bits below end − j, less those below lo − j.
        #[inline(always)]
        fn index_mask(j: usize, lo: usize, end: usize) -> __mmask16 {
            let below = |n: usize| ((1u32 << n.min(16)) - 1) as __mmask16;
            below(end.saturating_sub(j)) & !below(lo.saturating_sub(j))
        }
        #[inline(always)]
        fn gt(self, o: Self) -> __mmask16 {
            unsafe { _mm512_cmp_ps_mask::<_CMP_GT_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn mask_and(a: __mmask16, b: __mmask16) -> __mmask16 {
            a & b
        }
        #[inline(always)]
        fn mask_any(m: __mmask16) -> bool {
            m != 0
        }
        /// In registers, in a fixed order: the two halves widened to f64 and added lane by
        /// lane (d_k + d_{k+8}), then the eight sums halved three times the same way (no
        /// store and sixteen scalar conversions).
        #[inline(always)]
        fn sum(self) -> f64 {
            unsafe {
                let lo = _mm512_cvtps_pd(_mm512_castps512_ps256(self.0));
                let hi = _mm512_cvtps_pd(_mm256_castpd_ps(_mm512_extractf64x4_pd::<1>(
                    _mm512_castps_pd(self.0),
                )));
                let s8 = _mm512_add_pd(lo, hi);
                let s4 = _mm256_add_pd(_mm512_castpd512_pd256(s8), _mm512_extractf64x4_pd::<1>(s8));
                let s2 = _mm_add_pd(_mm256_castpd256_pd128(s4), _mm256_extractf128_pd::<1>(s4));
                _mm_cvtsd_f64(_mm_add_sd(s2, _mm_unpackhi_pd(s2, s2)))
            }
        }
        #[inline(always)]
        fn hmax(self) -> f64 {
            f64::from(unsafe { _mm512_reduce_max_ps(self.0) })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const X: [f32; 16] = [
        1.0, -2.0, 3.5, 0.25, 1e-30, 7.0e5, -0.0, 2.0, 9.0, -0.125, 1e-3, 4.0, 3.0, -7.5, 0.1, 6.0,
    ];
    const Y: [f32; 16] = [
        0.5, 4.0, -1.0, 2.0, 3.0, 1e-3, 5.0, 2.0, 3.0, 0.5, -2.0, 4.0, 0.3, 1.5, -0.1, 7.0,
    ];

    /// Applies `f` to lanes of type `V` built from `X` and `Y`, W at a time.
    fn lanes_of<V: Lanes>(f: impl Fn(V, V) -> V, to: impl Fn(V) -> Vec<f32>) -> Vec<f32> {
        let mut out = Vec::new();
        let (mut x, mut y) = (X.to_vec(), Y.to_vec());
        x.extend([0.0; 16]);
        y.extend([0.0; 16]);
        let mut j = 0;
        while j < 16 {
            out.extend(
                // SAFETY: x and y hold 16 entries beyond j < 16.
                to(f(unsafe { V::load(&x, j) }, unsafe { V::load(&y, j) }))
                    .into_iter()
                    .take(16 - j),
            );
            j += V::W;
        }
        out
    }

    /// a + b² − a/b, min, √|a| and `select(a < b, −a, b)` on lanes `V`.
    fn four_results<V: Lanes>(to: impl Fn(V) -> Vec<f32> + Copy) -> [Vec<f32>; 4] {
        [
            lanes_of::<V>(|a, b| a + b * b - a / b, to),
            lanes_of::<V>(Num::min, to),
            lanes_of::<V>(|a, _| Num::sqrt(a.abs()), to),
            lanes_of::<V>(|a, b| V::select(a.lt(b), -a, b), to),
        ]
    }

    #[test]
    fn portable_lanes_match_scalar_arithmetic() {
        let [sums, mins, sq, sel] = four_results::<P8>(|v| v.0.to_vec());
        for l in 0..16 {
            assert_eq!(sums[l], X[l] + Y[l] * Y[l] - X[l] / Y[l]);
            assert_eq!(mins[l], if Y[l] < X[l] { Y[l] } else { X[l] });
            assert_eq!(sq[l], X[l].abs().sqrt());
            assert_eq!(sel[l], if X[l] < Y[l] { -X[l] } else { Y[l] });
        }
        // SAFETY: X and Y hold eight entries.
        let (a, b) = unsafe { (P8::load(&X, 0), P8::load(&Y, 0)) };
        assert!(P8::mask_any(a.lt(b)) && !P8::mask_any(a.lt(P8::splat(-1e6))));
        let d = |k: usize| f64::from(X[k]);
        assert_eq!(
            a.sum(),
            ((d(0) + d(1)) + (d(2) + d(3))) + ((d(4) + d(5)) + (d(6) + d(7)))
        );
        assert_eq!(a.hmax(), 7.0e5);
        assert_eq!(P8::splat(0.1).0[0], 0.1f32, "splat rounds to nearest");
    }

    /// `sum` and `hmax` of the lanes at 0 and 8 of X and Y, and of Y·(1 + 2⁻²⁰), whose lanes'
    /// sum rounds differently in different orders.
    fn lane_sums<V: Lanes>() -> ([f64; 6], [f64; 6]) {
        let y: Vec<f32> = Y
            .iter()
            .map(|v| v * (1.0 + 1.0 / (1 << 20) as f32))
            .collect();
        let mut out = ([0.0; 6], [0.0; 6]);
        for (k, (a, j)) in [
            (&X[..], 0),
            (&X[..], 8),
            (&Y[..], 0),
            (&Y[..], 8),
            (&y[..], 0),
            (&y[..], 8),
        ]
        .into_iter()
        .enumerate()
        {
            // SAFETY: each array holds 16 entries, so 8 from j ≤ 8.
            let v = unsafe { V::load(a, j) };
            out.0[k] = v.sum();
            out.1[k] = v.hmax();
        }
        out
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn avx2_sums() -> ([f64; 6], [f64; 6]) {
        lane_sums::<Avx2x8>()
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    fn avx512_sums() -> ([f64; 2], [f64; 2]) {
        let mut out = ([0.0; 2], [0.0; 2]);
        for (k, a) in [&X, &Y].into_iter().enumerate() {
            // SAFETY: 16 entries.
            let v = unsafe { Avx512x16::load(a, 0) };
            out.0[k] = v.sum();
            out.1[k] = v.hmax();
        }
        out
    }

    /// The sixteen lanes' sum is within round-off of the exact sum in f64 and their maximum
    /// is the largest.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx512_sums_and_maxima_of_the_lanes() {
        if !SimdPath::Avx512.available() {
            return;
        }
        // SAFETY: AVX-512F is present.
        let (sums, maxima) = unsafe { avx512_sums() };
        for (k, a) in [X, Y].into_iter().enumerate() {
            let exact: f64 = a.iter().map(|&v| f64::from(v)).sum();
            let size: f64 = a.iter().map(|&v| f64::from(v).abs()).sum();
            assert!((sums[k] - exact).abs() <= 16.0 * f64::EPSILON * size);
            let largest = a.iter().copied().fold(f32::MIN, f32::max);
            assert_eq!(maxima[k], f64::from(largest));
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn avx2_results() -> [Vec<f32>; 4] {
        four_results::<Avx2x8>(|v| v.to_array().to_vec())
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_lanes_are_bit_identical_to_portable() {
        if !SimdPath::Avx2.available() {
            eprintln!("no AVX2 on this CPU: nothing to compare");
            return;
        }
        let want = four_results::<P8>(|v| v.0.to_vec());
        // SAFETY: AVX2 is present (checked above).
        let got = unsafe { avx2_results() };
        // SAFETY: as above.
        let (sums, maxima) = unsafe { avx2_sums() };
        let (want_sums, want_maxima) = lane_sums::<P8>();
        assert_eq!(
            sums.map(f64::to_bits),
            want_sums.map(f64::to_bits),
            "the sum of the lanes in the same order"
        );
        assert_eq!(maxima, want_maxima);
        for (g, w) in got.iter().zip(&want) {
            let (g, w): (Vec<u32>, Vec<u32>) = (
                g.iter().map(|x| x.to_bits()).collect(),
                w.iter().map(|x| x.to_bits()).collect(),
            );
            assert_eq!(g, w);
        }
    }

    /// The lanes of `index_mask` on one path, as booleans, for j, lo and end around a batch.
    fn index_masks<V: Lanes>(bits: impl Fn(V::Mask) -> Vec<bool>) -> Vec<Vec<bool>> {
        let mut out = Vec::new();
        for j in [0usize, 5, 16] {
            for lo in [0usize, 3, 5, 9, 16, 17, 30, 33] {
                for end in [0usize, 5, 7, 12, 16, 24, 31, 40] {
                    out.push(bits(V::index_mask(j, lo, end)));
                }
            }
        }
        out
    }

    /// The index mask: lane k set exactly when j + k lies in lo..end, on every path.
    #[test]
    fn index_masks_select_the_lanes_in_range_on_every_path() {
        let want: Vec<Vec<bool>> = {
            let mut out = Vec::new();
            for j in [0usize, 5, 16] {
                for lo in [0usize, 3, 5, 9, 16, 17, 30, 33] {
                    for end in [0usize, 5, 7, 12, 16, 24, 31, 40] {
                        out.push((0..16).map(|k| (lo..end).contains(&(j + k))).collect());
                    }
                }
            }
            out
        };
        let first8 =
            |w: &Vec<Vec<bool>>| -> Vec<Vec<bool>> { w.iter().map(|m| m[..8].to_vec()).collect() };
        assert_eq!(index_masks::<P8>(|m| m.to_vec()), first8(&want));
        #[cfg(target_arch = "x86_64")]
        if SimdPath::Avx2.available() {
            // SAFETY: AVX2 is present (checked).
            let got = unsafe { avx2_index_masks() };
            assert_eq!(got, first8(&want));
        }
        #[cfg(target_arch = "x86_64")]
        if SimdPath::Avx512.available() {
            // SAFETY: AVX-512F is present (checked).
            let got = unsafe { avx512_index_masks() };
            assert_eq!(got, want);
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn avx2_index_masks() -> Vec<Vec<bool>> {
        use std::arch::x86_64::_mm256_movemask_ps;
        index_masks::<Avx2x8>(|m| {
            let bits = _mm256_movemask_ps(m);
            (0..8).map(|k| bits >> k & 1 == 1).collect()
        })
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    fn avx512_index_masks() -> Vec<Vec<bool>> {
        index_masks::<Avx512x16>(|m| (0..16).map(|k| m >> k & 1 == 1).collect())
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,fma")]
    fn avx512_results() -> [Vec<f32>; 3] {
        let to = |v: Avx512x16| v.to_array().to_vec();
        [
            lanes_of::<Avx512x16>(|a, b| a / b, to),
            lanes_of::<Avx512x16>(|a, _| Num::sqrt(a.abs()), to),
            lanes_of::<Avx512x16>(|a, b| Avx512x16::select(a.lt(b), -a, b + a), to),
        ]
    }

    /// The refined estimates are within 2 ulp of IEEE division and square root, √0 = 0, and
    /// the rest is exact.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx512_division_and_root_are_within_a_few_ulp() {
        if !SimdPath::Avx512.available() {
            eprintln!("no AVX-512 on this CPU: nothing to compare");
            return;
        }
        // SAFETY: AVX-512F and FMA are present (checked above).
        let [div, sqrt, sel] = unsafe { avx512_results() };
        for l in 0..16 {
            let (q, r) = (X[l] / Y[l], X[l].abs().sqrt());
            assert!(
                (div[l] - q).abs() <= 2.0 * f32::EPSILON * q.abs(),
                "{l}: {} vs {q}",
                div[l]
            );
            assert!(
                (sqrt[l] - r).abs() <= 2.0 * f32::EPSILON * r,
                "{l}: {} vs {r}",
                sqrt[l]
            );
            let s = if X[l] < Y[l] { -X[l] } else { Y[l] + X[l] };
            assert_eq!(sel[l].to_bits(), s.to_bits());
        }
        assert_eq!(sqrt[6], 0.0);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,fma")]
    fn avx512_fused() -> [Vec<f32>; 4] {
        fused_results::<Avx512x16>(|v| v.to_array().to_vec())
    }

    /// a = 1 + 2⁻¹⁵, b = 1 − 2⁻¹⁵: a·b = 1 − 2⁻³⁰ is not an f32, so a·b − 1 and 1 − a·b
    /// are ∓2⁻³⁰ with one rounding and 0 with two (the X, Y lanes' products are mostly exact,
    /// where fusing changes nothing).
    const A: f64 = 1.0 + 1.0 / (1u64 << 15) as f64;
    const B: f64 = 1.0 - 1.0 / (1u64 << 15) as f64;

    fn fused_results<V: Lanes>(to: impl Fn(V) -> Vec<f32> + Copy) -> [Vec<f32>; 4] {
        let (a, b) = (V::splat(A), V::splat(B));
        [
            lanes_of::<V>(|x, y| x.mul_add(y, y), to),
            lanes_of::<V>(|x, y| x.neg_mul_add(y, y), to),
            lanes_of::<V>(|_, _| a.mul_add(b, V::splat(-1.0)), to),
            lanes_of::<V>(|_, _| a.neg_mul_add(b, V::splat(1.0)), to),
        ]
    }

    /// `mul_add` and `neg_mul_add` round once on AVX-512 (as `f32::mul_add`) and twice on
    /// the portable lanes (as the separate operations, so that AVX2 stays bit-identical).
    #[test]
    fn fused_multiply_add_rounds_as_documented() {
        let tiny = 1.0 / (1u64 << 30) as f32;
        let [fma, fnma, below, above] = fused_results::<P8>(|v| v.0.to_vec());
        for l in 0..16 {
            assert_eq!(fma[l].to_bits(), (X[l] * Y[l] + Y[l]).to_bits());
            assert_eq!(fnma[l].to_bits(), (Y[l] - X[l] * Y[l]).to_bits());
            assert_eq!((below[l], above[l]), (0.0, 0.0), "two roundings");
        }
        #[cfg(target_arch = "x86_64")]
        if SimdPath::Avx512.available() {
            // SAFETY: AVX-512F and FMA are present.
            let [fma, fnma, below, above] = unsafe { avx512_fused() };
            for l in 0..16 {
                assert_eq!(fma[l].to_bits(), X[l].mul_add(Y[l], Y[l]).to_bits());
                assert_eq!(fnma[l].to_bits(), (-X[l]).mul_add(Y[l], Y[l]).to_bits());
                assert_eq!((below[l], above[l]), (-tiny, tiny), "one rounding");
            }
        }
    }

    #[test]
    fn forced_paths_are_checked() {
        assert_eq!(SimdPath::parse("portable").unwrap(), SimdPath::Portable);
        let e = SimdPath::parse("sse9").unwrap_err().to_string();
        assert!(
            e.contains("SPLASHDOWN_SIMD=sse9") && e.contains("not a SIMD path"),
            "{e}"
        );
        for p in SimdPath::ALL {
            assert_eq!(SimdPath::parse(p.name()).is_ok(), p.available());
        }
        assert!(SimdPath::detect().available());
    }
}
