//! The build's square root against libm's, bit for bit: with the `fpu-sqrt-*` features the
//! run-time's [`Real::sqrt`] is the FPU's `vsqrt`, and it must give libm's correctly rounded
//! bits on every kind of input. The inputs: special values, bit patterns drawn at random
//! (every sign, NaN, infinity, subnormal and normal value) and the neighbours of exact squares,
//! the inputs hardest to round.

use core::hint::black_box;

use quadctl_runtime::Real;

/// Random draws; each gives four inputs (the pattern, a square and its two neighbours).
pub const DRAWS: u32 = 4096;

/// (inputs checked, inputs whose f64 square root differs from libm's); NaN matches NaN.
pub fn differing_f64() -> (u32, u32) {
    let specials = [
        0.0,
        -0.0,
        1.0,
        4.0,
        f64::INFINITY,
        -1.0,
        f64::MIN_POSITIVE,
        5e-324,
        f64::MAX,
    ];
    check(&specials, libm::sqrt, |r| {
        // A significand in [1, 2) and a random exponent: the roots of a square's neighbours
        // lie next to a rounding boundary.
        let m = f64::from_bits((r >> 12) | 0x3ff0_0000_0000_0000);
        let scale = f64::from_bits(((r & 0x3ff) + 0x200) << 52);
        let square = (m * m) * scale;
        let bits = square.to_bits();
        [
            f64::from_bits(r),
            square,
            f64::from_bits(bits.wrapping_add(1)),
            f64::from_bits(bits.wrapping_sub(1)),
        ]
    })
}

/// (inputs checked, inputs whose f32 square root differs from libm's); NaN matches NaN.
pub fn differing_f32() -> (u32, u32) {
    let specials = [
        0.0,
        -0.0,
        1.0,
        4.0,
        f32::INFINITY,
        -1.0,
        f32::MIN_POSITIVE,
        1e-45,
        f32::MAX,
    ];
    check(&specials, libm::sqrtf, |r| {
        let m = f32::from_bits(((r >> 41) as u32) | 0x3f80_0000);
        let scale = f32::from_bits((((r & 0x7f) + 0x40) as u32) << 23);
        let square = (m * m) * scale;
        let bits = square.to_bits();
        [
            f32::from_bits((r >> 32) as u32),
            square,
            f32::from_bits(bits.wrapping_add(1)),
            f32::from_bits(bits.wrapping_sub(1)),
        ]
    })
}

/// [`Real::sqrt`] against `libm` on `specials` and on the inputs `draw` makes of each of
/// [`DRAWS`] random patterns: (inputs, differing).
fn check<F: Real>(specials: &[F], libm: fn(F) -> F, draw: impl Fn(u64) -> [F; 4]) -> (u32, u32) {
    let mut inputs = 0;
    let mut differing = 0;
    let mut state = SEED;
    let drawn = (0..DRAWS).flat_map(|_| draw(next(&mut state)));
    for x in specials.iter().copied().chain(drawn) {
        let (ours, theirs) = (Real::sqrt(black_box(x)), libm(x));
        inputs += 1;
        let same = ours.to_f64().to_bits() == theirs.to_f64().to_bits();
        if !(same || (ours.is_nan() && theirs.is_nan())) {
            differing += 1;
        }
    }
    (inputs, differing)
}

const SEED: u64 = 0x9e37_79b9_7f4a_7c15;

/// xorshift64*: a fixed sequence of well-mixed 64-bit patterns.
fn next(state: &mut u64) -> u64 {
    *state ^= *state >> 12;
    *state ^= *state << 25;
    *state ^= *state >> 27;
    state.wrapping_mul(0x2545_f491_4f6c_dd1d)
}
