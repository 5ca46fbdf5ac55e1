//! Reference-trajectory shaping (docs/model.md, "Reference trajectory", eq. 27): the MPC tracks
//! r(k+i|k) = s_p(k+i) − exp(−i·Ts/T_ref)·(s_p(k) − z(k)),
//! a first-order approach from the current output z(k) to the set-point preview.

use crate::types::Preview;

/// The factor exp(−i·Ts/T_ref) by which the current error still counts i samples ahead.
///
/// 1 at i = 0; for T_ref ≤ 0 (or not a number) the error is forgotten at once (0 for i > 0),
/// so no 0/0 can appear.
#[inline]
pub fn decay(i: usize, sample_time: f64, t_ref: f64) -> f64 {
    if i == 0 {
        1.0
    } else if t_ref > 0.0 {
        libm::exp(-(i as f64) * sample_time / t_ref)
    } else {
        0.0
    }
}

/// r(k+i|k) for one i. `z` = z(k); a preview without points holds z (zero tracking error).
pub fn reference_point(
    preview: &Preview<'_>,
    i: usize,
    z: &[f64; 3],
    sample_time: f64,
    t_ref: f64,
) -> [f64; 3] {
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
pub fn reference_trajectory(
    preview: &Preview<'_>,
    first: usize,
    z: &[f64; 3],
    sample_time: f64,
    t_ref: f64,
    out: &mut [[f64; 3]],
) {
    for (j, r) in out.iter_mut().enumerate() {
        *r = reference_point(preview, first.saturating_add(j), z, sample_time, t_ref);
    }
}
