//! A four-lane f64 type for the pair loop, and the [`Num`] trait that lets each physics term be
//! written once for a scalar `f64` and for [`F4`].
//!
//! The pair loop takes neighbour candidates four at a time from contiguous struct-of-arrays
//! data, computes every term branch-free and masks out the lanes that are not neighbours.
//! Each lane is plain IEEE arithmetic in a fixed order (no fused or reassociated operations),
//! so the result is the same on every CPU; where AVX2 is present the loop is compiled for it
//! (see `interactions`), elsewhere the same code runs on SSE2.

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

/// Four f64 lanes: AVX registers where the build targets AVX2 (see `.cargo/config.toml`),
/// plain arrays elsewhere; both do the same IEEE operations lane by lane.
#[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
mod imp {
    use std::arch::x86_64::*;

    #[derive(Debug, Clone, Copy)]
    pub struct F4(pub(super) __m256d);
    /// Four lane flags (all bits set where true).
    #[derive(Debug, Clone, Copy)]
    pub struct M4(pub(super) __m256d);

    // SAFETY (every `unsafe` below): this module is compiled only when the target has AVX2.
    // Named like the operator traits on purpose: the traits below delegate to these.
    #[allow(clippy::should_implement_trait)]
    impl F4 {
        #[inline(always)]
        pub fn new(a: [f64; 4]) -> F4 {
            unsafe { F4(_mm256_loadu_pd(a.as_ptr())) }
        }
        #[inline(always)]
        pub fn to_array(self) -> [f64; 4] {
            let mut a = [0.0; 4];
            unsafe { _mm256_storeu_pd(a.as_mut_ptr(), self.0) };
            a
        }
        #[inline(always)]
        pub fn load(a: &[f64], j: usize) -> F4 {
            let s: &[f64; 4] = a[j..j + 4].try_into().expect("four lanes");
            unsafe { F4(_mm256_loadu_pd(s.as_ptr())) }
        }
        #[inline(always)]
        pub fn splat(x: f64) -> F4 {
            unsafe { F4(_mm256_set1_pd(x)) }
        }
        #[inline(always)]
        pub fn add(self, o: F4) -> F4 {
            unsafe { F4(_mm256_add_pd(self.0, o.0)) }
        }
        #[inline(always)]
        pub fn sub(self, o: F4) -> F4 {
            unsafe { F4(_mm256_sub_pd(self.0, o.0)) }
        }
        #[inline(always)]
        pub fn mul(self, o: F4) -> F4 {
            unsafe { F4(_mm256_mul_pd(self.0, o.0)) }
        }
        #[inline(always)]
        pub fn div(self, o: F4) -> F4 {
            unsafe { F4(_mm256_div_pd(self.0, o.0)) }
        }
        #[inline(always)]
        pub fn neg(self) -> F4 {
            unsafe { F4(_mm256_xor_pd(self.0, _mm256_set1_pd(-0.0))) }
        }
        #[inline(always)]
        pub fn sqrt(self) -> F4 {
            unsafe { F4(_mm256_sqrt_pd(self.0)) }
        }
        /// Lane-wise `if o < self { o } else { self }`, as the scalar `Num::min`.
        #[inline(always)]
        pub fn min(self, o: F4) -> F4 {
            unsafe { F4(_mm256_min_pd(o.0, self.0)) }
        }
        #[inline(always)]
        pub fn max(self, o: F4) -> F4 {
            unsafe { F4(_mm256_max_pd(o.0, self.0)) }
        }
        #[inline(always)]
        pub fn abs(self) -> F4 {
            unsafe { F4(_mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0)) }
        }
        #[inline(always)]
        pub fn lt(self, o: F4) -> M4 {
            unsafe { M4(_mm256_cmp_pd::<_CMP_LT_OQ>(self.0, o.0)) }
        }
        #[inline(always)]
        pub fn gt(self, o: F4) -> M4 {
            unsafe { M4(_mm256_cmp_pd::<_CMP_GT_OQ>(self.0, o.0)) }
        }
        #[inline(always)]
        pub fn select(m: M4, a: F4, b: F4) -> F4 {
            unsafe { F4(_mm256_blendv_pd(b.0, a.0, m.0)) }
        }
    }
    impl M4 {
        #[inline(always)]
        pub fn and(self, o: M4) -> M4 {
            unsafe { M4(_mm256_and_pd(self.0, o.0)) }
        }
        #[inline(always)]
        pub fn any(self) -> bool {
            unsafe { _mm256_movemask_pd(self.0) != 0 }
        }
    }
}

#[cfg(not(all(target_arch = "x86_64", target_feature = "avx2")))]
mod imp {
    #[derive(Debug, Clone, Copy)]
    pub struct F4(pub(super) [f64; 4]);
    /// Four lane flags.
    #[derive(Debug, Clone, Copy)]
    pub struct M4(pub(super) [bool; 4]);

    macro_rules! lanes {
        ($a:expr, $b:expr, |$x:ident, $y:ident| $e:expr) => {{
            let (a, b) = ($a.0, $b.0);
            F4([
                {
                    let ($x, $y) = (a[0], b[0]);
                    $e
                },
                {
                    let ($x, $y) = (a[1], b[1]);
                    $e
                },
                {
                    let ($x, $y) = (a[2], b[2]);
                    $e
                },
                {
                    let ($x, $y) = (a[3], b[3]);
                    $e
                },
            ])
        }};
    }

    // Named like the operator traits on purpose: the traits below delegate to these.
    #[allow(clippy::should_implement_trait)]
    impl F4 {
        #[inline(always)]
        pub fn new(a: [f64; 4]) -> F4 {
            F4(a)
        }
        #[inline(always)]
        pub fn to_array(self) -> [f64; 4] {
            self.0
        }
        #[inline(always)]
        pub fn load(a: &[f64], j: usize) -> F4 {
            let s: &[f64; 4] = a[j..j + 4].try_into().expect("four lanes");
            F4(*s)
        }
        #[inline(always)]
        pub fn splat(x: f64) -> F4 {
            F4([x; 4])
        }
        #[inline(always)]
        pub fn add(self, o: F4) -> F4 {
            lanes!(self, o, |x, y| x + y)
        }
        #[inline(always)]
        pub fn sub(self, o: F4) -> F4 {
            lanes!(self, o, |x, y| x - y)
        }
        #[inline(always)]
        pub fn mul(self, o: F4) -> F4 {
            lanes!(self, o, |x, y| x * y)
        }
        #[inline(always)]
        pub fn div(self, o: F4) -> F4 {
            lanes!(self, o, |x, y| x / y)
        }
        #[inline(always)]
        pub fn neg(self) -> F4 {
            F4(self.0.map(|x| -x))
        }
        #[inline(always)]
        pub fn sqrt(self) -> F4 {
            F4(self.0.map(f64::sqrt))
        }
        #[inline(always)]
        pub fn min(self, o: F4) -> F4 {
            lanes!(self, o, |x, y| if y < x { y } else { x })
        }
        #[inline(always)]
        pub fn max(self, o: F4) -> F4 {
            lanes!(self, o, |x, y| if y > x { y } else { x })
        }
        #[inline(always)]
        pub fn abs(self) -> F4 {
            F4(self.0.map(f64::abs))
        }
        #[inline(always)]
        pub fn lt(self, o: F4) -> M4 {
            M4(std::array::from_fn(|l| self.0[l] < o.0[l]))
        }
        #[inline(always)]
        pub fn gt(self, o: F4) -> M4 {
            M4(std::array::from_fn(|l| self.0[l] > o.0[l]))
        }
        #[inline(always)]
        pub fn select(m: M4, a: F4, b: F4) -> F4 {
            F4(std::array::from_fn(
                |l| if m.0[l] { a.0[l] } else { b.0[l] },
            ))
        }
    }
    impl M4 {
        #[inline(always)]
        pub fn and(self, o: M4) -> M4 {
            M4(std::array::from_fn(|l| self.0[l] & o.0[l]))
        }
        #[inline(always)]
        pub fn any(self) -> bool {
            self.0.iter().any(|&b| b)
        }
    }
}

pub use imp::{F4, M4};

// Named like the operator traits on purpose: the traits delegate to these.
#[allow(clippy::should_implement_trait)]
impl F4 {
    /// Lanes j, j+1, j+2, j+3 as numbers (exact below 2^53).
    #[inline(always)]
    pub fn iota(j: usize) -> F4 {
        let j = j as f64;
        F4::new([j, j + 1.0, j + 2.0, j + 3.0])
    }
    /// Sum of the lanes in a fixed order.
    #[inline(always)]
    pub fn sum(self) -> f64 {
        let a = self.to_array();
        (a[0] + a[1]) + (a[2] + a[3])
    }
    /// Largest lane.
    #[inline(always)]
    pub fn hmax(self) -> f64 {
        let a = self.to_array();
        a[0].max(a[1]).max(a[2].max(a[3]))
    }
}

impl Add for F4 {
    type Output = F4;
    #[inline(always)]
    fn add(self, o: F4) -> F4 {
        F4::add(self, o)
    }
}
impl Sub for F4 {
    type Output = F4;
    #[inline(always)]
    fn sub(self, o: F4) -> F4 {
        F4::sub(self, o)
    }
}
impl Mul for F4 {
    type Output = F4;
    #[inline(always)]
    fn mul(self, o: F4) -> F4 {
        F4::mul(self, o)
    }
}
impl Div for F4 {
    type Output = F4;
    #[inline(always)]
    fn div(self, o: F4) -> F4 {
        F4::div(self, o)
    }
}
impl Neg for F4 {
    type Output = F4;
    #[inline(always)]
    fn neg(self) -> F4 {
        F4::neg(self)
    }
}
impl AddAssign for F4 {
    #[inline(always)]
    fn add_assign(&mut self, o: F4) {
        *self = F4::add(*self, o);
    }
}
impl SubAssign for F4 {
    #[inline(always)]
    fn sub_assign(&mut self, o: F4) {
        *self = F4::sub(*self, o);
    }
}

impl Num for F4 {
    type Mask = M4;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        F4::splat(x)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        F4::sqrt(self)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        F4::new(self.to_array().map(f64::exp))
    }
    #[inline(always)]
    fn min(self, o: Self) -> Self {
        F4::min(self, o)
    }
    #[inline(always)]
    fn max(self, o: Self) -> Self {
        F4::max(self, o)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        F4::abs(self)
    }
    #[inline(always)]
    fn lt(self, o: Self) -> M4 {
        F4::lt(self, o)
    }
    #[inline(always)]
    fn select(m: M4, a: Self, b: Self) -> Self {
        F4::select(m, a, b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_match_scalar_arithmetic() {
        let (x, y) = ([1.0, -2.0, 3.5, 0.25], [0.5, 4.0, -1.0, 2.0]);
        let (a, b) = (F4::new(x), F4::new(y));
        for l in 0..4 {
            assert_eq!((a + b).to_array()[l], x[l] + y[l]);
            assert_eq!((a * b / b - a).to_array()[l], x[l] * y[l] / y[l] - x[l]);
            assert_eq!(Num::min(a, b).to_array()[l], x[l].min(y[l]));
            assert_eq!(Num::max(a, b).to_array()[l], x[l].max(y[l]));
            assert_eq!(F4::select(a.lt(b), a, b).to_array()[l], x[l].min(y[l]));
            assert_eq!(Num::sqrt(a.abs()).to_array()[l], x[l].abs().sqrt());
            assert_eq!((-a).to_array()[l], -x[l]);
        }
        assert!(a.lt(b).any() && !a.lt(F4::splat(-5.0)).any());
        assert_eq!(a.sum(), (1.0 - 2.0) + (3.5 + 0.25));
        assert_eq!(a.hmax(), 3.5);
    }
}
