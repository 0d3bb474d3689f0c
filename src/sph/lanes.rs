//! Lane types for the pair loop, the [`Num`] trait that lets each physics term be written once
//! for a scalar `f64` and for lanes, and the choice of instruction set at run time.
//!
//! The pair loop takes neighbour candidates [`Lanes::W`] at a time from contiguous
//! struct-of-arrays data, computes every term branch-free and masks out the lanes that are not
//! neighbours. Three lane types implement [`Lanes`]:
//! - [`P4`]: four plain f64 (any CPU; SSE2 on x86-64);
//! - [`Avx2x4`]: four f64 in an AVX register, the same IEEE operations as [`P4`] lane by lane
//!   (no fused or reassociated operations), so its results are bit-identical to [`P4`];
//! - [`Avx512x8`]: eight f64 in an AVX-512 register. Division and square root go through the
//!   hardware estimates (`vrcp14pd`, `vrsqrt14pd`, 14 bits) and two Newton steps with fused
//!   multiply-adds, which keeps them within a few ulp of the IEEE result at a fraction of the
//!   divider's cost; with eight lanes the per-lane sums also group the neighbours differently.
//!   Its results therefore differ from [`P4`] by round-off (`tests/simd_paths.rs` bounds how
//!   much); on every path they do not depend on the thread count.
//!
//! [`SimdPath`] picks the widest path the CPU has when a simulation is built
//! (`is_x86_feature_detected!`), or the one `SPLASHDOWN_SIMD` names. The pair loop enters the
//! generic code through `#[target_feature]` functions, so one binary built for plain x86-64 runs
//! every path; everything below them is `#[inline(always)]` so that it is compiled with the
//! entry's instruction set.

use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

/// Arithmetic the physics terms need, for `f64` and [`F4`].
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

/// Lanes of f64 as the pair loop uses them, on top of the arithmetic of [`Num`].
pub trait Lanes: Num + AddAssign + SubAssign {
    /// Number of lanes.
    const W: usize;
    /// `a[j..j + W]`, without a bounds check (the pair loop's loads are a tenth of its
    /// instructions with one: 12 % of the 2D dam break's under callgrind).
    ///
    /// # Safety
    /// `j + W <= a.len()`: the pair loop's arrays keep [`crate::sph::pairs::PAD`] ≥ W padding
    /// entries after the particles, and candidates j are particles.
    unsafe fn load(a: &[f64], j: usize) -> Self;
    /// The W values at `p`, without a bounds check.
    ///
    /// # Safety
    /// `p..p + W` is readable (the half-shell pair loop's accumulators, n + PAD long).
    unsafe fn load_ptr(p: *const f64) -> Self;
    /// Stores the W lanes at `p..p + W`.
    ///
    /// # Safety
    /// `p..p + W` is writable and no other thread accesses it meanwhile (the half-shell
    /// pair loop's colouring, [`crate::sph::pairs`]).
    unsafe fn store_ptr(self, p: *mut f64);
    /// Stores the first `n` lanes (n < W) at `p..p + n` and touches nothing after.
    ///
    /// # Safety
    /// As [`Lanes::store_ptr`] for `p..p + n`.
    unsafe fn store_first_ptr(self, p: *mut f64, n: usize);
    /// Lanes j, j+1, …, j+W−1 as numbers (exact below 2^53).
    fn iota(j: usize) -> Self;
    /// The lanes k whose index j + k lies in `lo..end` (the same lanes on every path: the
    /// comparisons are exact).
    #[inline(always)]
    fn index_mask(j: usize, lo: usize, end: usize) -> Self::Mask {
        let k = Self::iota(j);
        Self::mask_and(
            k.gt(Self::splat(lo as f64 - 1.0)),
            k.lt(Self::splat(end as f64)),
        )
    }
    fn gt(self, o: Self) -> Self::Mask;
    fn mask_and(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    fn mask_any(m: Self::Mask) -> bool;
    /// Sum of the lanes in a fixed order.
    fn sum(self) -> f64;
    /// Largest lane.
    fn hmax(self) -> f64;
}

/// Which lane type the pair loop runs on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SimdPath {
    /// [`P4`]: any CPU.
    Portable,
    /// [`Avx2x4`]: x86-64 with AVX2.
    Avx2,
    /// [`Avx512x8`]: x86-64 with AVX-512F (and FMA).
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

    /// f64 lanes per pair-loop batch.
    pub fn lanes(self) -> usize {
        match self {
            SimdPath::Portable | SimdPath::Avx2 => 4,
            SimdPath::Avx512 => 8,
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

/// Four plain f64 lanes: the portable path.
#[derive(Debug, Clone, Copy)]
pub struct P4(pub [f64; 4]);

macro_rules! p4_lanes {
    ($a:expr, $b:expr, |$x:ident, $y:ident| $e:expr) => {{
        let (a, b) = ($a.0, $b.0);
        P4(std::array::from_fn(|l| {
            let ($x, $y) = (a[l], b[l]);
            $e
        }))
    }};
}

impl Add for P4 {
    type Output = P4;
    #[inline(always)]
    fn add(self, o: P4) -> P4 {
        p4_lanes!(self, o, |x, y| x + y)
    }
}
impl Sub for P4 {
    type Output = P4;
    #[inline(always)]
    fn sub(self, o: P4) -> P4 {
        p4_lanes!(self, o, |x, y| x - y)
    }
}
impl Mul for P4 {
    type Output = P4;
    #[inline(always)]
    fn mul(self, o: P4) -> P4 {
        p4_lanes!(self, o, |x, y| x * y)
    }
}
impl Div for P4 {
    type Output = P4;
    #[inline(always)]
    fn div(self, o: P4) -> P4 {
        p4_lanes!(self, o, |x, y| x / y)
    }
}
impl Neg for P4 {
    type Output = P4;
    #[inline(always)]
    fn neg(self) -> P4 {
        P4(self.0.map(|x| -x))
    }
}
impl AddAssign for P4 {
    #[inline(always)]
    fn add_assign(&mut self, o: P4) {
        *self = *self + o;
    }
}
impl SubAssign for P4 {
    #[inline(always)]
    fn sub_assign(&mut self, o: P4) {
        *self = *self - o;
    }
}

impl Num for P4 {
    type Mask = [bool; 4];
    #[inline(always)]
    fn splat(x: f64) -> Self {
        P4([x; 4])
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        P4(self.0.map(f64::sqrt))
    }
    #[inline(always)]
    fn exp(self) -> Self {
        P4(self.0.map(f64::exp))
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        p4_lanes!(self, o, |x, y| if y < x { y } else { x })
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        p4_lanes!(self, o, |x, y| if y > x { y } else { x })
    }
    #[inline(always)]
    fn abs(self) -> Self {
        P4(self.0.map(f64::abs))
    }
    #[inline(always)]
    fn lt(self, o: Self) -> [bool; 4] {
        std::array::from_fn(|l| self.0[l] < o.0[l])
    }
    #[inline(always)]
    fn select(m: [bool; 4], a: Self, b: Self) -> Self {
        P4(std::array::from_fn(|l| if m[l] { a.0[l] } else { b.0[l] }))
    }
}

impl Lanes for P4 {
    const W: usize = 4;
    #[inline(always)]
    unsafe fn load(a: &[f64], j: usize) -> Self {
        debug_assert!(j + 4 <= a.len());
        // SAFETY: see the trait method: j + 4 ≤ a.len().
        unsafe { P4(*(a.as_ptr().add(j) as *const [f64; 4])) }
    }
    #[inline(always)]
    unsafe fn load_ptr(p: *const f64) -> Self {
        // SAFETY: see the trait method.
        unsafe { P4(std::ptr::read_unaligned(p as *const [f64; 4])) }
    }
    #[inline(always)]
    unsafe fn store_ptr(self, p: *mut f64) {
        // SAFETY: see the trait method.
        unsafe { std::ptr::write_unaligned(p as *mut [f64; 4], self.0) }
    }
    #[inline(always)]
    unsafe fn store_first_ptr(self, p: *mut f64, n: usize) {
        for l in 0..n.min(4) {
            // SAFETY: see the trait method.
            unsafe { *p.add(l) = self.0[l] };
        }
    }
    #[inline(always)]
    fn iota(j: usize) -> Self {
        let j = j as f64;
        P4([j, j + 1.0, j + 2.0, j + 3.0])
    }
    #[inline(always)]
    fn gt(self, o: Self) -> [bool; 4] {
        std::array::from_fn(|l| self.0[l] > o.0[l])
    }
    #[inline(always)]
    fn mask_and(a: [bool; 4], b: [bool; 4]) -> [bool; 4] {
        std::array::from_fn(|l| a[l] & b[l])
    }
    #[inline(always)]
    fn mask_any(m: [bool; 4]) -> bool {
        m.iter().any(|&b| b)
    }
    #[inline(always)]
    fn sum(self) -> f64 {
        let a = self.0;
        (a[0] + a[1]) + (a[2] + a[3])
    }
    #[inline(always)]
    fn hmax(self) -> f64 {
        let a = self.0;
        a[0].max(a[1]).max(a[2].max(a[3]))
    }
}

#[cfg(target_arch = "x86_64")]
pub use x86::{Avx2x4, Avx512x8};

/// The x86-64 lane types. SAFETY (every `unsafe` in this module): these types are only made
/// and used inside the pair loop's `#[target_feature]` entry points of their path, which the
/// loop calls only after [`SimdPath::available`] said yes; every method is `#[inline(always)]`
/// so that it is compiled into those entry points with their instruction set.
#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::{Lanes, Num};
    use std::arch::x86_64::*;
    use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

    /// Four f64 lanes in an AVX register; the same IEEE operations as [`super::P4`].
    #[derive(Debug, Clone, Copy)]
    pub struct Avx2x4(__m256d);

    /// Eight f64 lanes in an AVX-512 register; division and square root by refined estimates.
    #[derive(Debug, Clone, Copy)]
    pub struct Avx512x8(__m512d);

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
    ops!([] Avx2x4, _mm256_add_pd, _mm256_sub_pd, _mm256_mul_pd);
    ops!([] Avx512x8, _mm512_add_pd, _mm512_sub_pd, _mm512_mul_pd);

    impl Avx2x4 {
        /// The lanes as an array.
        #[inline(always)]
        pub fn to_array(self) -> [f64; 4] {
            let mut a = [0.0; 4];
            unsafe { _mm256_storeu_pd(a.as_mut_ptr(), self.0) };
            a
        }
    }
    impl Div for Avx2x4 {
        type Output = Self;
        #[inline(always)]
        fn div(self, o: Self) -> Self {
            unsafe { Avx2x4(_mm256_div_pd(self.0, o.0)) }
        }
    }
    impl Neg for Avx2x4 {
        type Output = Self;
        #[inline(always)]
        fn neg(self) -> Self {
            unsafe { Avx2x4(_mm256_xor_pd(self.0, _mm256_set1_pd(-0.0))) }
        }
    }
    impl Num for Avx2x4 {
        type Mask = __m256d;
        #[inline(always)]
        fn splat(x: f64) -> Self {
            unsafe { Avx2x4(_mm256_set1_pd(x)) }
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            unsafe { Avx2x4(_mm256_sqrt_pd(self.0)) }
        }
        #[inline(always)]
        fn exp(self) -> Self {
            let a = self.to_array().map(f64::exp);
            unsafe { Avx2x4(_mm256_loadu_pd(a.as_ptr())) }
        }
        /// Lane-wise `if o < self { o } else { self }`, as `P4`.
        #[inline(always)]
        fn min(self, o: Self) -> Self {
            unsafe { Avx2x4(_mm256_min_pd(o.0, self.0)) }
        }
        #[inline(always)]
        fn max(self, o: Self) -> Self {
            unsafe { Avx2x4(_mm256_max_pd(o.0, self.0)) }
        }
        #[inline(always)]
        fn abs(self) -> Self {
            unsafe { Avx2x4(_mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0)) }
        }
        #[inline(always)]
        fn lt(self, o: Self) -> __m256d {
            unsafe { _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn select(m: __m256d, a: Self, b: Self) -> Self {
            unsafe { Avx2x4(_mm256_blendv_pd(b.0, a.0, m)) }
        }
    }
    impl Lanes for Avx2x4 {
        const W: usize = 4;
        #[inline(always)]
        unsafe fn load(a: &[f64], j: usize) -> Self {
            debug_assert!(j + 4 <= a.len());
            // SAFETY: see the trait method: j + 4 ≤ a.len().
            unsafe { Avx2x4(_mm256_loadu_pd(a.as_ptr().add(j))) }
        }
        #[inline(always)]
        unsafe fn load_ptr(p: *const f64) -> Self {
            // SAFETY: see the trait method.
            unsafe { Avx2x4(_mm256_loadu_pd(p)) }
        }
        #[inline(always)]
        unsafe fn store_ptr(self, p: *mut f64) {
            // SAFETY: see the trait method.
            unsafe { _mm256_storeu_pd(p, self.0) }
        }
        #[inline(always)]
        unsafe fn store_first_ptr(self, p: *mut f64, n: usize) {
            // SAFETY: see the trait method; the mask's sign bits select lanes 0..n.
            unsafe {
                let idx = _mm256_setr_epi64x(0, 1, 2, 3);
                let m = _mm256_cmpgt_epi64(_mm256_set1_epi64x(n as i64), idx);
                _mm256_maskstore_pd(p, m, self.0)
            }
        }
        #[inline(always)]
        fn iota(j: usize) -> Self {
            let j = j as f64;
            unsafe { Avx2x4(_mm256_setr_pd(j, j + 1.0, j + 2.0, j + 3.0)) }
        }
        #[inline(always)]
        fn gt(self, o: Self) -> __m256d {
            unsafe { _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn mask_and(a: __m256d, b: __m256d) -> __m256d {
            unsafe { _mm256_and_pd(a, b) }
        }
        #[inline(always)]
        fn mask_any(m: __m256d) -> bool {
            unsafe { _mm256_movemask_pd(m) != 0 }
        }
        #[inline(always)]
        fn sum(self) -> f64 {
            let a = self.to_array();
            (a[0] + a[1]) + (a[2] + a[3])
        }
        #[inline(always)]
        fn hmax(self) -> f64 {
            let a = self.to_array();
            a[0].max(a[1]).max(a[2].max(a[3]))
        }
    }

    impl Avx512x8 {
        /// The lanes as an array.
        #[inline(always)]
        pub fn to_array(self) -> [f64; 8] {
            let mut a = [0.0; 8];
            unsafe { _mm512_storeu_pd(a.as_mut_ptr(), self.0) };
            a
        }
        /// 1/x: the 14-bit estimate and two Newton steps y ← y + y(1 − xy), each of which
        /// squares the relative error (2⁻¹⁴ → 2⁻²⁸ → below 2⁻⁵³).
        #[inline(always)]
        fn recip(self) -> Self {
            unsafe {
                let one = _mm512_set1_pd(1.0);
                let mut y = _mm512_rcp14_pd(self.0);
                for _ in 0..2 {
                    let e = _mm512_fnmadd_pd(self.0, y, one);
                    y = _mm512_fmadd_pd(y, e, y);
                }
                Avx512x8(y)
            }
        }
    }
    impl Div for Avx512x8 {
        type Output = Avx512x8;
        /// a/b = a · (1/b) (see `recip`); within a few ulp of the IEEE quotient.
        #[inline(always)]
        #[allow(clippy::suspicious_arithmetic_impl)]
        fn div(self, o: Avx512x8) -> Avx512x8 {
            self * o.recip()
        }
    }
    impl Neg for Avx512x8 {
        type Output = Avx512x8;
        #[inline(always)]
        fn neg(self) -> Avx512x8 {
            unsafe {
                Avx512x8(_mm512_castsi512_pd(_mm512_xor_si512(
                    _mm512_castpd_si512(self.0),
                    _mm512_set1_epi64(i64::MIN),
                )))
            }
        }
    }
    impl Num for Avx512x8 {
        type Mask = __mmask8;
        #[inline(always)]
        fn splat(x: f64) -> Self {
            unsafe { Avx512x8(_mm512_set1_pd(x)) }
        }
        /// √x = x · x^(−1/2): the 14-bit estimate of x^(−1/2) and two Newton steps
        /// y ← y + y(1 − xy²)/2; x is floored at the smallest normal number so that √0 = 0.
        #[inline(always)]
        fn sqrt(self) -> Self {
            unsafe {
                let x = _mm512_max_pd(self.0, _mm512_set1_pd(f64::MIN_POSITIVE));
                let (one, half) = (_mm512_set1_pd(1.0), _mm512_set1_pd(0.5));
                let mut y = _mm512_rsqrt14_pd(x);
                for _ in 0..2 {
                    let xy = _mm512_mul_pd(x, y);
                    let e = _mm512_fnmadd_pd(xy, y, one);
                    y = _mm512_fmadd_pd(_mm512_mul_pd(y, half), e, y);
                }
                Avx512x8(_mm512_mul_pd(self.0, y))
            }
        }
        #[inline(always)]
        fn exp(self) -> Self {
            let a = self.to_array().map(f64::exp);
            unsafe { Avx512x8(_mm512_loadu_pd(a.as_ptr())) }
        }
        #[inline(always)]
        fn min(self, o: Self) -> Self {
            unsafe { Avx512x8(_mm512_min_pd(o.0, self.0)) }
        }
        #[inline(always)]
        fn max(self, o: Self) -> Self {
            unsafe { Avx512x8(_mm512_max_pd(o.0, self.0)) }
        }
        #[inline(always)]
        fn abs(self) -> Self {
            unsafe { Avx512x8(_mm512_abs_pd(self.0)) }
        }
        #[inline(always)]
        fn lt(self, o: Self) -> __mmask8 {
            unsafe { _mm512_cmp_pd_mask::<_CMP_LT_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn select(m: __mmask8, a: Self, b: Self) -> Self {
            unsafe { Avx512x8(_mm512_mask_blend_pd(m, b.0, a.0)) }
        }
        #[inline(always)]
        fn mul_add(self, b: Self, c: Self) -> Self {
            unsafe { Avx512x8(_mm512_fmadd_pd(self.0, b.0, c.0)) }
        }
        #[inline(always)]
        fn neg_mul_add(self, b: Self, c: Self) -> Self {
            unsafe { Avx512x8(_mm512_fnmadd_pd(self.0, b.0, c.0)) }
        }
    }
    impl Lanes for Avx512x8 {
        const W: usize = 8;
        #[inline(always)]
        unsafe fn load(a: &[f64], j: usize) -> Self {
            debug_assert!(j + 8 <= a.len());
            // SAFETY: see the trait method: j + 8 ≤ a.len().
            unsafe { Avx512x8(_mm512_loadu_pd(a.as_ptr().add(j))) }
        }
        #[inline(always)]
        unsafe fn load_ptr(p: *const f64) -> Self {
            // SAFETY: see the trait method.
            unsafe { Avx512x8(_mm512_loadu_pd(p)) }
        }
        #[inline(always)]
        unsafe fn store_ptr(self, p: *mut f64) {
            // SAFETY: see the trait method.
            unsafe { _mm512_storeu_pd(p, self.0) }
        }
        #[inline(always)]
        unsafe fn store_first_ptr(self, p: *mut f64, n: usize) {
            // SAFETY: see the trait method; mask bits 0..n.
            unsafe { _mm512_mask_storeu_pd(p, ((1u32 << n.min(8)) - 1) as __mmask8, self.0) }
        }
        #[inline(always)]
        fn iota(j: usize) -> Self {
            let j = j as f64;
            unsafe {
                Avx512x8(_mm512_add_pd(
                    _mm512_set1_pd(j),
                    _mm512_setr_pd(0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0),
                ))
            }
        }
        /// On the integers: the bits below end − j, less those below lo − j (the lanes'
        /// float compare and the conversion of j before it were a tenth of the 3D pair
        /// loop's candidate test).
        #[inline(always)]
        fn index_mask(j: usize, lo: usize, end: usize) -> __mmask8 {
            let below = |n: usize| ((1u32 << n.min(8)) - 1) as __mmask8;
            below(end.saturating_sub(j)) & !below(lo.saturating_sub(j))
        }
        #[inline(always)]
        fn gt(self, o: Self) -> __mmask8 {
            unsafe { _mm512_cmp_pd_mask::<_CMP_GT_OQ>(self.0, o.0) }
        }
        #[inline(always)]
        fn mask_and(a: __mmask8, b: __mmask8) -> __mmask8 {
            a & b
        }
        #[inline(always)]
        fn mask_any(m: __mmask8) -> bool {
            m != 0
        }
        #[inline(always)]
        fn sum(self) -> f64 {
            let a = self.to_array();
            ((a[0] + a[1]) + (a[2] + a[3])) + ((a[4] + a[5]) + (a[6] + a[7]))
        }
        #[inline(always)]
        fn hmax(self) -> f64 {
            let a = self.to_array();
            let m4: [f64; 4] = std::array::from_fn(|l| a[l].max(a[l + 4]));
            m4[0].max(m4[1]).max(m4[2].max(m4[3]))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const X: [f64; 8] = [1.0, -2.0, 3.5, 0.25, 1e-300, 7.0e5, -0.0, 2.0];
    const Y: [f64; 8] = [0.5, 4.0, -1.0, 2.0, 3.0, 1e-3, 5.0, 2.0];

    /// Applies `f` to lanes of type `V` built from `X` and `Y`, four or eight at a time.
    fn lanes_of<V: Lanes>(f: impl Fn(V, V) -> V, to: impl Fn(V) -> Vec<f64>) -> Vec<f64> {
        let mut out = Vec::new();
        let (mut x, mut y) = (X.to_vec(), Y.to_vec());
        x.extend([0.0; 8]);
        y.extend([0.0; 8]);
        let mut j = 0;
        while j < 8 {
            out.extend(
                // SAFETY: x and y hold 8 entries beyond j < 8.
                to(f(unsafe { V::load(&x, j) }, unsafe { V::load(&y, j) }))
                    .into_iter()
                    .take(8 - j),
            );
            j += V::W;
        }
        out
    }

    /// a + b² − a/b, min, √|a| and `select(a < b, −a, b)` on lanes `V`.
    fn four_results<V: Lanes>(to: impl Fn(V) -> Vec<f64> + Copy) -> [Vec<f64>; 4] {
        [
            lanes_of::<V>(|a, b| a + b * b - a / b, to),
            lanes_of::<V>(Num::min, to),
            lanes_of::<V>(|a, _| Num::sqrt(a.abs()), to),
            lanes_of::<V>(|a, b| V::select(a.lt(b), -a, b), to),
        ]
    }

    #[test]
    fn portable_lanes_match_scalar_arithmetic() {
        let [sums, mins, sq, sel] = four_results::<P4>(|v| v.0.to_vec());
        for l in 0..8 {
            assert_eq!(sums[l], X[l] + Y[l] * Y[l] - X[l] / Y[l]);
            assert_eq!(mins[l], if Y[l] < X[l] { Y[l] } else { X[l] });
            assert_eq!(sq[l], X[l].abs().sqrt());
            assert_eq!(sel[l], if X[l] < Y[l] { -X[l] } else { Y[l] });
        }
        // SAFETY: X and Y hold four entries.
        let (a, b) = unsafe { (P4::load(&X, 0), P4::load(&Y, 0)) };
        assert!(P4::mask_any(a.lt(b)) && !P4::mask_any(a.lt(P4::splat(-5.0))));
        assert_eq!(a.sum(), (1.0 - 2.0) + (3.5 + 0.25));
        assert_eq!(a.hmax(), 3.5);
        assert_eq!(P4::iota(5).0, [5.0, 6.0, 7.0, 8.0]);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn avx2_results() -> [Vec<f64>; 4] {
        four_results::<Avx2x4>(|v| v.to_array().to_vec())
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_lanes_are_bit_identical_to_portable() {
        if !SimdPath::Avx2.available() {
            eprintln!("no AVX2 on this CPU: nothing to compare");
            return;
        }
        let want = four_results::<P4>(|v| v.0.to_vec());
        // SAFETY: AVX2 is present (checked above).
        let got = unsafe { avx2_results() };
        for (g, w) in got.iter().zip(&want) {
            let (g, w): (Vec<u64>, Vec<u64>) = (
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
            for lo in [0usize, 3, 5, 9, 16, 17, 30] {
                for end in [0usize, 5, 7, 12, 16, 24, 40] {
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
                for lo in [0usize, 3, 5, 9, 16, 17, 30] {
                    for end in [0usize, 5, 7, 12, 16, 24, 40] {
                        out.push((0..8).map(|k| (lo..end).contains(&(j + k))).collect());
                    }
                }
            }
            out
        };
        let first4 =
            |w: &Vec<Vec<bool>>| -> Vec<Vec<bool>> { w.iter().map(|m| m[..4].to_vec()).collect() };
        assert_eq!(index_masks::<P4>(|m| m.to_vec()), first4(&want));
        #[cfg(target_arch = "x86_64")]
        if SimdPath::Avx512.available() {
            // SAFETY: AVX-512F is present (checked).
            let got = unsafe { avx512_index_masks() };
            assert_eq!(got, want);
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    fn avx512_index_masks() -> Vec<Vec<bool>> {
        index_masks::<Avx512x8>(|m| (0..8).map(|k| m >> k & 1 == 1).collect())
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,fma")]
    fn avx512_results() -> [Vec<f64>; 3] {
        let to = |v: Avx512x8| v.to_array().to_vec();
        [
            lanes_of::<Avx512x8>(|a, b| a / b, to),
            lanes_of::<Avx512x8>(|a, _| Num::sqrt(a.abs()), to),
            lanes_of::<Avx512x8>(|a, b| Avx512x8::select(a.lt(b), -a, b + a), to),
        ]
    }

    /// The refined estimates are within 4 ulp of IEEE division and square root, √0 = 0, and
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
        for l in 0..8 {
            let (q, r) = (X[l] / Y[l], X[l].abs().sqrt());
            assert!(
                (div[l] - q).abs() <= 4.0 * f64::EPSILON * q.abs(),
                "{l}: {} vs {q}",
                div[l]
            );
            assert!(
                (sqrt[l] - r).abs() <= 4.0 * f64::EPSILON * r,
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
    fn avx512_fused() -> [Vec<f64>; 4] {
        fused_results::<Avx512x8>(|v| v.to_array().to_vec())
    }

    /// a = 1 + 2⁻³⁰, b = 1 − 2⁻³⁰: a·b = 1 − 2⁻⁶⁰ is not a double, so a·b − 1 and 1 − a·b
    /// are ∓2⁻⁶⁰ with one rounding and 0 with two (the X, Y lanes' products are mostly exact,
    /// where fusing changes nothing).
    const A: f64 = 1.0 + 1.0 / (1u64 << 30) as f64;
    const B: f64 = 1.0 - 1.0 / (1u64 << 30) as f64;

    fn fused_results<V: Lanes>(to: impl Fn(V) -> Vec<f64> + Copy) -> [Vec<f64>; 4] {
        let (a, b) = (V::splat(A), V::splat(B));
        [
            lanes_of::<V>(|x, y| x.mul_add(y, y), to),
            lanes_of::<V>(|x, y| x.neg_mul_add(y, y), to),
            lanes_of::<V>(|_, _| a.mul_add(b, V::splat(-1.0)), to),
            lanes_of::<V>(|_, _| a.neg_mul_add(b, V::splat(1.0)), to),
        ]
    }

    /// `mul_add` and `neg_mul_add` round once on AVX-512 (as `f64::mul_add`) and twice on
    /// the portable lanes (as the separate operations, so that AVX2 stays bit-identical).
    #[test]
    fn fused_multiply_add_rounds_as_documented() {
        let tiny = 1.0 / (1u64 << 60) as f64;
        let [fma, fnma, below, above] = fused_results::<P4>(|v| v.0.to_vec());
        for l in 0..8 {
            assert_eq!(fma[l].to_bits(), (X[l] * Y[l] + Y[l]).to_bits());
            assert_eq!(fnma[l].to_bits(), (Y[l] - X[l] * Y[l]).to_bits());
            assert_eq!((below[l], above[l]), (0.0, 0.0), "two roundings");
        }
        #[cfg(target_arch = "x86_64")]
        if SimdPath::Avx512.available() {
            // SAFETY: AVX-512F and FMA are present.
            let [fma, fnma, below, above] = unsafe { avx512_fused() };
            for l in 0..8 {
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
