//! Sine and cosine in single precision, computed in f32 only.
//!
//! libm's `sincosf` and `cosf` evaluate their polynomials in f64, which on a single-precision
//! FPU (Cortex-M4F) is soft-float: a few hundred instructions each. These evaluate in f32:
//! Cody–Waite reduction by π/2 in three parts (exact products for |x| ≤ 8192), then minimax
//! polynomials on [−π/4, π/4] (S. L. Moshier's Cephes `sinf`/`cosf` coefficients). Within
//! 2 ulp (of the value, or of 1/2 near a zero) of the exact value for |x| ≤ 8192 rad, which
//! holds every angle the core takes the sine of (roll and pitch within `core::MAX_ANGLE`, the yaw
//! reduced to a turn first); the unit tests check it
//! against f64. Beyond, the result is still within [−1, 1].

/// π/2 in three parts: the first two with few enough bits that k·part is exact.
const PIO2_1: f32 = 1.570_312_5; // 201/2⁷
const PIO2_2: f32 = 2029.0 / 4_194_304.0; // 2029/2²², exactly
const PIO2_3: f32 = 7.549_79e-8; // π/2 − PIO2_1 − PIO2_2, rounded to f32
/// Inputs above this are reduced inexactly (k·PIO2_2 would round for k > 2¹³).
const EXACT_LIMIT: f32 = 8192.0;

/// sin r and cos r for |r| ≤ π/4 (plus rounding).
#[inline(always)]
fn kernel(r: f32) -> (f32, f32) {
    let z = r * r;
    let s = ((-1.951_529_6e-4 * z + 8.332_161e-3) * z - 1.666_665_5e-1) * z * r + r;
    let c = ((2.443_315_7e-5 * z - 1.388_731_6e-3) * z + 4.166_664_6e-2) * z * z - 0.5 * z + 1.0;
    (s, c)
}

/// (sin x, cos x); NaN for NaN and ±∞.
#[inline(always)]
pub(crate) fn sin_cos(x: f32) -> (f32, f32) {
    if !x.is_finite() {
        return (f32::NAN, f32::NAN);
    }
    // Past the exact range: an exact remainder by the f32 nearest 2π keeps the result
    // finite and within [−1, 1] (an angle this large carries no phase in f32 anyway).
    let x = if x.abs() > EXACT_LIMIT {
        x % (2.0 * core::f32::consts::PI)
    } else {
        x
    };
    // k = round(x·2/π), the quadrant; `as` saturates, and the magnitude test keeps it exact.
    let scaled = x * core::f32::consts::FRAC_2_PI;
    let k = if scaled >= 0.0 {
        (scaled + 0.5) as i32
    } else {
        (scaled - 0.5) as i32
    };
    let kf = k as f32;
    let r = ((x - kf * PIO2_1) - kf * PIO2_2) - kf * PIO2_3;
    let (s, c) = kernel(r);
    let (s, c) = match k & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    };
    (s, c)
}

/// cos x; NaN for NaN and ±∞.
#[inline(always)]
pub(crate) fn cos(x: f32) -> f32 {
    sin_cos(x).1
}

#[cfg(test)]
mod tests {
    use super::sin_cos;
    /// Errors are counted in ulps of at least 1/2: near a zero of sin or cos the reduction's
    /// absolute error (≈ 1e-11·|x|) is many ulps of the tiny exact value.
    const MIN_SCALE: f64 = 0.5;

    /// |got − exact| in units of the f32 spacing at the exact value (or at `MIN_SCALE`).
    fn ulps(got: f32, exact: f64) -> f64 {
        let e = (exact.abs().max(MIN_SCALE)) as f32;
        let spacing = f64::from(f32::from_bits(e.abs().to_bits() + 1)) - f64::from(e.abs());
        (f64::from(got) - exact).abs() / spacing.max(f64::from(f32::MIN_POSITIVE))
    }

    #[test]
    fn within_two_ulp_of_f64_over_the_angles_a_controller_sees() {
        let mut worst: f64 = 0.0;
        let mut check = |x: f32| {
            let (s, c) = sin_cos(x);
            let xd = f64::from(x);
            worst = worst
                .max(ulps(s, libm::sin(xd)))
                .max(ulps(c, libm::cos(xd)));
        };
        // Every 1e-3 rad within ±10 rad, every 0.37 rad out to ±8192.
        let mut x = -8192.0f32;
        while x <= 8192.0 {
            check(x);
            x += if x.abs() < 10.0 { 1.0e-3 } else { 0.37 };
        }
        // Each multiple of π/4 out to ±1e3 and its neighbour (zeros of sin or cos there).
        for k in -1300..=1300 {
            let q = (f64::from(k) * core::f64::consts::FRAC_PI_4) as f32;
            check(q);
            check(f32::from_bits(q.to_bits() + 1));
        }
        assert!(worst <= 2.0, "worst {worst} ulp");
    }

    #[test]
    fn non_finite_is_nan_and_huge_is_bounded() {
        for x in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
            let (s, c) = sin_cos(x);
            assert!(s.is_nan() && c.is_nan());
        }
        for x in [8193.0f32, 1.0e6, -3.3e9, f32::MAX, f32::MIN] {
            let (s, c) = sin_cos(x);
            assert!(
                (-1.0..=1.0).contains(&s) && (-1.0..=1.0).contains(&c),
                "{x}: {s} {c}"
            );
        }
        assert_eq!(sin_cos(0.0), (0.0, 1.0));
    }
}
