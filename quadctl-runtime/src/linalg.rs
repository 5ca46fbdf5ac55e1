//! Small fixed-size vector helpers (3-vectors and 3×3 matrices) shared by the kernels.
//!
//! Everything is by value on arrays with const sizes, so nothing can index out of bounds.

/// A 3×3 matrix, row-major.
pub type Mat3 = [[f64; 3]; 3];

/// `m · x`.
#[inline]
pub fn mat_vec(m: &Mat3, x: &[f64; 3]) -> [f64; 3] {
    m.map(|row| dot(&row, x))
}

/// `a · b`.
#[inline]
pub fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a × b`.
#[inline]
pub fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Euclidean norm `|a|`.
#[inline]
pub fn norm(a: &[f64; 3]) -> f64 {
    sqrt(dot(a, a))
}

/// √x, correctly rounded (IEEE 754) either way. With `std`, the intrinsic the compiler can
/// vectorise; without, libm's (on x86_64 a `sqrtsd` in inline assembly, which it cannot).
#[inline(always)]
pub fn sqrt(x: f64) -> f64 {
    #[cfg(feature = "std")]
    {
        std::primitive::f64::sqrt(x)
    }
    #[cfg(not(feature = "std"))]
    {
        libm::sqrt(x)
    }
}

/// Element-wise `a − b`.
#[inline]
pub fn sub(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Element-wise product (a diagonal matrix times a vector).
#[inline]
pub fn hadamard(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] * b[0], a[1] * b[1], a[2] * b[2]]
}

/// +0 when `x` is finite, NaN when it is ±∞ or NaN (∞ − ∞ and NaN − NaN are NaN). Summed over
/// values it tests them all at once, without a branch per value, and lane-wise it vectorises.
#[inline(always)]
#[allow(clippy::eq_op)]
pub fn finite_zero(x: f64) -> f64 {
    x - x
}

/// True when every entry is finite.
#[inline]
pub fn all_finite<const N: usize>(a: &[f64; N]) -> bool {
    a.iter().all(|x| x.is_finite())
}

/// `x` where it is finite, 0 where it is not (a compare and a select per entry).
#[inline]
pub fn finite_or_zero<const N: usize>(a: [f64; N]) -> [f64; N] {
    a.map(|x| if finite_zero(x) == 0.0 { x } else { 0.0 })
}

/// `x` limited to `[-limit, limit]` (`limit` ≥ 0). Unlike `f64::clamp` it never panics: a NaN
/// `limit` leaves `x` as is and a NaN `x` stays NaN (callers check finiteness).
///
/// Two compare-and-selects rather than `f64::max`/`min`, whose NaN rules cost a few
/// instructions each; the observers clamp twice per axis and sample.
#[inline]
pub fn clamp_abs(x: f64, limit: f64) -> f64 {
    let x = if x > limit { limit } else { x };
    if x < -limit {
        -limit
    } else {
        x
    }
}

/// sgn with sgn(0) = 0 (the single-valued selection used by the explicit schemes).
#[inline]
pub fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}
