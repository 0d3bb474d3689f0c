//! Scalar and dimension-generic vector types used by the SPH core.
//!
//! The core is written once for `D = 2` and `D = 3` through nalgebra's const generics.
//! Axis convention in both: `x` is index 0, the vertical (up) axis is `y`, index 1; in 3D `z`
//! (index 2) is the span-wise/horizontal axis. Gravity defaults to `-9.81 m/s²` along `y`.

use nalgebra::SVector;

/// Floating-point type of the whole simulation (SI units).
pub type Real = f64;

/// A position, velocity or acceleration in `D` dimensions.
pub type Vect<const D: usize> = SVector<Real, D>;

/// Index of the vertical axis (y up in 2D and 3D).
pub const UP: usize = 1;

/// Pads a `D`-vector to three components (z = 0 in 2D), for records and rapier.
pub fn to3<const D: usize>(v: &Vect<D>) -> [Real; 3] {
    let mut out = [0.0; 3];
    for (k, o) in out.iter_mut().enumerate().take(D) {
        *o = v[k];
    }
    out
}
