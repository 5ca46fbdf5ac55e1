//! Small fixed-size vector helpers (3-vectors and 3×3 matrices) shared by the kernels.
//!
//! Everything is by value on arrays with const sizes, so nothing can index out of bounds.

use crate::real::Real;

/// A 3×3 matrix, row-major.
pub type Mat3<F = f64> = [[F; 3]; 3];

/// `m · x`.
#[inline]
pub fn mat_vec<F: Real>(m: &Mat3<F>, x: &[F; 3]) -> [F; 3] {
    m.map(|row| dot(&row, x))
}

/// `a · b`.
#[inline]
pub fn dot<F: Real>(a: &[F; 3], b: &[F; 3]) -> F {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a × b`.
#[inline]
pub fn cross<F: Real>(a: &[F; 3], b: &[F; 3]) -> [F; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Euclidean norm `|a|`.
#[inline]
pub fn norm<F: Real>(a: &[F; 3]) -> F {
    dot(a, a).sqrt()
}

/// Element-wise `a − b`.
#[inline]
pub fn sub<F: Real>(a: &[F; 3], b: &[F; 3]) -> [F; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Element-wise product (a diagonal matrix times a vector).
#[inline]
pub fn hadamard<F: Real>(a: &[F; 3], b: &[F; 3]) -> [F; 3] {
    [a[0] * b[0], a[1] * b[1], a[2] * b[2]]
}

/// +0 when `x` is finite, NaN when it is ±∞ or NaN (∞ − ∞ and NaN − NaN are NaN). Summed over
/// values it tests them all at once, without a branch per value, and lane-wise it vectorises.
#[inline(always)]
#[allow(clippy::eq_op)]
pub fn finite_zero<F: Real>(x: F) -> F {
    x - x
}

/// True when every entry is finite.
#[inline]
pub fn all_finite<F: Real, const N: usize>(a: &[F; N]) -> bool {
    a.iter().all(|x| x.is_finite())
}

/// `x` where it is finite, 0 where it is not (a compare and a select per entry).
#[inline]
pub fn finite_or_zero<F: Real, const N: usize>(a: [F; N]) -> [F; N] {
    a.map(|x| {
        if finite_zero(x) == F::ZERO {
            x
        } else {
            F::ZERO
        }
    })
}

/// `x` limited to `[-limit, limit]` (`limit` ≥ 0). Unlike `f64::clamp` it never panics: a NaN
/// `limit` leaves `x` as is and a NaN `x` stays NaN (callers check finiteness).
///
/// Two compare-and-selects rather than `max`/`min`, whose NaN rules cost a few instructions
/// each; the observers clamp twice per axis and sample.
#[inline]
pub fn clamp_abs<F: Real>(x: F, limit: F) -> F {
    let x = if x > limit { limit } else { x };
    if x < -limit {
        -limit
    } else {
        x
    }
}

/// sgn with sgn(0) = 0 (the single-valued selection used by the explicit schemes).
#[inline]
pub fn sgn<F: Real>(x: F) -> F {
    if x > F::ZERO {
        F::ONE
    } else if x < F::ZERO {
        -F::ONE
    } else {
        F::ZERO
    }
}
