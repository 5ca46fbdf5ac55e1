//! The unconstrained MPC law: the closed-form first move from folded gains.
//!
//! Δu(k|k) = Σ_i P_i·s_p(k+i) − S·s_p(k) − X·x(k) − U·u(k−1), i = H_w ..= H_p, with the
//! preview held at its last point (an empty one holds z(k)); the gains are the first row of
//! K = H⁻¹Θ_zᵀQ folded with the reference shaping (docs/model.md, "MPC").
//!
//! A generated module calls these with its constant arrays, and a law held in memory
//! (quadctl-codegen's `DesignLaw`) with its own: one code path, so the two give the same bits.
//! Every sum runs left to right in a fixed order, and nothing here depends on the storage.

use crate::preview_sum::preview_window_sum;
use crate::real::Real;
use crate::types::{Preview, SolveStatus};

/// The folded gains of one per-axis kernel (the axes it serves share them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisGains<'a, F = f64> {
    /// Gain on s_p(k+i), i = H_w ..= H_p, each value once per axis (`[g_i; 3]`), so that the
    /// table lines up with the preview's (x, y, z) (see [`crate::preview_sum`]).
    pub preview: &'a [[F; 3]],
    /// Σ_i g_i (a constant set-point).
    pub preview_sum: F,
    /// Gain on s_p(k) from the reference shaping, Σ_i K1_i·exp(−i·Ts/T_ref).
    pub shaping: F,
    /// Gain on the axis state (z_a, ż_a): K1·Ψ_z minus the shaping gain on z_a.
    pub state: [F; 2],
    /// Gain on u(k−1), K1·Υ_z.
    pub input: F,
}

/// Σ_i g_i·s_p(k+first+i) per axis, the preview held at its last point.
///
/// `gain[i]` = [g_i; 3] and `sum` = Σ_i g_i (for a constant preview). A sampled preview goes
/// through [`crate::preview_window_sum`], the loop the benchmark's floor runs too.
#[inline]
pub fn axis_preview<F: Real>(
    gain: &[[F; 3]],
    sum: F,
    first: usize,
    preview: Preview<'_, F>,
    z: [F; 3],
) -> [F; 3] {
    match preview {
        Preview::Constant(c) => [sum * c[0], sum * c[1], sum * c[2]],
        Preview::Samples(s) => preview_window_sum(gain, s, first, z),
    }
}

/// The first moves of the axes `axes` (0 = x or roll, 1, 2) of one per-axis kernel, written
/// into `du`: Δu_a = p_a − S·s_p,a(k) − (X₀·z_a + X₁·ż_a) − U·u_a(k−1), with p the preview sum
/// from sample `first` (H_w). An axis outside 0..3 is skipped.
#[inline]
pub fn axis_moves<F: Real>(
    gains: &AxisGains<'_, F>,
    axes: &[usize],
    first: usize,
    x: &[F; 6],
    u_prev: &[F; 3],
    preview: Preview<'_, F>,
    du: &mut [F; 3],
) {
    let z = [x[0], x[1], x[2]];
    let s0 = preview.at(0, z);
    let p = axis_preview(gains.preview, gains.preview_sum, first, preview, z);
    let [x0, x1] = gains.state;
    for &a in axes {
        debug_assert!(a < 3, "axis {a} of 3");
        if let (Some(d), Some(pa), Some(sa), Some(za), Some(va), Some(ua)) = (
            du.get_mut(a),
            p.get(a),
            s0.get(a),
            x.get(a),
            x.get(a + 3),
            u_prev.get(a),
        ) {
            *d = *pa - gains.shaping * *sa - (x0 * *za + x1 * *va) - gains.input * *ua;
        }
    }
}

/// The law's answer for the moves `du`: them with [`SolveStatus::Unconstrained`] when all
/// are finite, else Δu = 0 with [`SolveStatus::InvalidInput`].
#[inline]
pub fn finished<F: Real>(du: [F; 3]) -> ([F; 3], SolveStatus) {
    if du[0].is_finite() && du[1].is_finite() && du[2].is_finite() {
        (du, SolveStatus::Unconstrained)
    } else {
        ([F::ZERO; 3], SolveStatus::InvalidInput)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const Z: [f64; 3] = [0.5, -0.25, 2.0];

    #[test]
    fn axis_preview_scales_a_constant_and_holds_a_short_preview() {
        let gain = [[1.0; 3], [2.0; 3], [3.0; 3]];
        let c = axis_preview(&gain, 6.0, 1, Preview::Constant([1.0, 2.0, 3.0]), Z);
        assert_eq!(c, [6.0, 12.0, 18.0]);
        // Window from sample 1: s(1) = 1, then held at s(1) = 1 (the last point).
        let s = [[9.0; 3], [1.0, 2.0, 3.0]];
        let h = axis_preview(&gain, 6.0, 1, Preview::Samples(&s), Z);
        assert_eq!(h, [6.0, 12.0, 18.0]);
        // An empty preview holds z(k).
        let e = axis_preview(&gain, 6.0, 0, Preview::Samples(&[]), Z);
        assert_eq!(e, [6.0 * Z[0], 6.0 * Z[1], 6.0 * Z[2]]);
    }

    /// The per-axis move is the law written out, for the axes asked and no other.
    #[test]
    fn axis_moves_is_the_folded_law() {
        let table = [[0.5; 3], [0.25; 3]];
        let gains = AxisGains {
            preview: &table,
            preview_sum: 0.75,
            shaping: 2.0,
            state: [3.0, 4.0],
            input: 5.0,
        };
        let x = [1.0, 2.0, 3.0, 0.1, 0.2, 0.3];
        let u = [0.5, -0.5, 1.0];
        let s = [[1.0, 1.0, 1.0], [2.0, 4.0, 6.0]];
        let mut du = [9.0; 3];
        axis_moves(&gains, &[0, 2], 1, &x, &u, Preview::Samples(&s), &mut du);
        // p = 0.5·s(1) + 0.25·s(1) (held) = 0.75·s(1).
        let want =
            |a: usize| 0.75 * s[1][a] - 2.0 * s[0][a] - (3.0 * x[a] + 4.0 * x[a + 3]) - 5.0 * u[a];
        assert_eq!(du, [want(0), 9.0, want(2)]);
        assert_eq!(finished(du).1, SolveStatus::Unconstrained);
        du[1] = f64::NAN;
        assert_eq!(finished(du), ([0.0; 3], SolveStatus::InvalidInput));
    }

    /// f32 runs the same code: with values exact in both types the results agree exactly.
    #[test]
    fn single_precision_is_the_same_law() {
        let table64 = [[0.5; 3], [0.25; 3]];
        let table32 = [[0.5f32; 3], [0.25; 3]];
        let g64 = AxisGains {
            preview: &table64,
            preview_sum: 0.75,
            shaping: 2.0,
            state: [3.0, 4.0],
            input: 5.0,
        };
        let g32 = AxisGains {
            preview: &table32,
            preview_sum: 0.75f32,
            shaping: 2.0,
            state: [3.0, 4.0],
            input: 5.0,
        };
        let (mut d64, mut d32) = ([0.0; 3], [0.0f32; 3]);
        let s64 = [[1.0, 2.0, 3.0]];
        let s32 = [[1.0f32, 2.0, 3.0]];
        let x64 = [1.0, 2.0, 3.0, 0.5, 0.25, 0.125];
        let x32 = x64.map(|v| v as f32);
        axis_moves(
            &g64,
            &[0, 1, 2],
            0,
            &x64,
            &[1.0; 3],
            Preview::Samples(&s64),
            &mut d64,
        );
        axis_moves(
            &g32,
            &[0, 1, 2],
            0,
            &x32,
            &[1.0; 3],
            Preview::Samples(&s32),
            &mut d32,
        );
        assert_eq!(d64, d32.map(f64::from));
    }
}
