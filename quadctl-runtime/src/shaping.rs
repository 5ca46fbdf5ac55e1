//! Reference-trajectory shaping (docs/model.md, "Reference trajectory", eq. 27): the MPC tracks
//! r(k+i|k) = s_p(k+i) − exp(−i·Ts/T_ref)·(s_p(k) − z(k)),
//! a first-order approach from the current output z(k) to the set-point preview.

use crate::real::Real;
use crate::types::Preview;

/// The factor exp(−i·Ts/T_ref) by which the current error still counts i samples ahead.
///
/// 1 at i = 0; for T_ref ≤ 0 (or not a number) the error is forgotten at once (0 for i > 0),
/// so no 0/0 can appear.
#[inline]
pub fn decay<F: Real>(i: usize, sample_time: F, t_ref: F) -> F {
    if i == 0 {
        F::ONE
    } else if t_ref > F::ZERO {
        (-F::from_f64(i as f64) * sample_time / t_ref).exp()
    } else {
        F::ZERO
    }
}

/// r(k+i|k) for one i. `z` = z(k); a preview without points holds z (zero tracking error).
pub fn reference_point<F: Real>(
    preview: &Preview<'_, F>,
    i: usize,
    z: &[F; 3],
    sample_time: F,
    t_ref: F,
) -> [F; 3] {
    let s0 = preview.at(0, *z);
    let si = preview.at(i, *z);
    let l = decay(i, sample_time, t_ref);
    [
        si[0] - l * (s0[0] - z[0]),
        si[1] - l * (s0[1] - z[1]),
        si[2] - l * (s0[2] - z[2]),
    ]
}

/// Fill `out[j]` = r(k + first + j | k) for every j of `out` (the MPC's rows H_w … H_p are
/// `first = H_w`, `out.len() = H_p − H_w + 1`).
pub fn reference_trajectory<F: Real>(
    preview: &Preview<'_, F>,
    first: usize,
    z: &[F; 3],
    sample_time: F,
    t_ref: F,
    out: &mut [[F; 3]],
) {
    for (j, r) in out.iter_mut().enumerate() {
        *r = reference_point(preview, first.saturating_add(j), z, sample_time, t_ref);
    }
}
