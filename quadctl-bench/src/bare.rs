//! The "bare kernel": the least arithmetic the paper's unconstrained step needs, as plain
//! loops over arrays of the generated controller's sizes. It is the floor the generated step
//! is compared against (target: within 3×).
//!
//! Per sample, for each of the three axes:
//! - translation: H_p preview multiply-adds (gain_i · s_p(k+i), i = 1..=H_p), plus the
//!   shaping term on s_p(k), the two state terms (z, ż) and the u(k−1) term;
//! - rotation: the same with the rotation's H_p and the set-point η_c held over it.
//!
//! The preview sums are [`quadctl_runtime::window_sum`], the very loop the generated laws run,
//! on previews read from the same kind of buffer as the step cases' ([`Slab`]).
//! Everything else a real step does is left out on purpose: the observers, the dynamic
//! inversion (atan2, sin, cos), the allocation (sqrt), input validation. The gains are
//! arbitrary (timing does not depend on their values); the inputs come from a recorded
//! flight and every input and output passes through `black_box`.

use std::hint::black_box;

use crate::flight::Recording;
use crate::generated::paper;
use crate::replay::LawInput;
use crate::slab::Slab;
use crate::timing::Case;

/// Translation preview length of the paper controller (H_p).
pub const HP_T: usize = paper::TRANSLATION_HP;
/// Rotation preview length of the paper controller (H_p).
pub const HP_R: usize = paper::ROTATION_HP;

/// Gains of one subsystem's first move, per axis (shared by the three axes, as in the
/// generated code of the paper spec).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BareGains<const P: usize> {
    /// Gain on s_p(k+i), i = 1..=P, once per axis (the generated laws' layout).
    pub preview: [[f64; 3]; P],
    /// Gain on s_p(k).
    pub shaping: f64,
    /// Gains on (z, ż).
    pub state: [f64; 2],
    /// Gain on u(k−1).
    pub input: f64,
}

impl<const P: usize> BareGains<P> {
    /// Arbitrary, finite, non-trivial gains.
    pub fn new() -> Self {
        BareGains {
            preview: core::array::from_fn(|i| [1.0 / (i as f64 + 1.0); 3]),
            shaping: 0.5,
            state: [2.0, 3.0],
            input: 0.25,
        }
    }
}

impl<const P: usize> Default for BareGains<P> {
    fn default() -> Self {
        Self::new()
    }
}

/// The first move of one subsystem: Σ_i g_i·s(i+1) − shaping·s(0) − state·x − input·u, the
/// preview sum by [`quadctl_runtime::window_sum`] (`preview`: s(0..=P); a shorter one gives 0
/// for the sum, which the recorded inputs never are).
#[inline]
pub fn first_move<const P: usize>(
    g: &BareGains<P>,
    preview: &[[f64; 3]],
    x: &[f64; 6],
    u: &[f64; 3],
) -> [f64; 3] {
    let window = preview.get(1..).and_then(|w| w.get(..P));
    let acc = match window.map(<&[[f64; 3]; P]>::try_from) {
        Some(Ok(w)) => quadctl_runtime::window_sum(&g.preview, w),
        _ => [0.0; 3],
    };
    let s0 = preview.first().copied().unwrap_or([0.0; 3]);
    core::array::from_fn(|a| {
        acc[a] - g.shaping * s0[a] - g.state[0] * x[a] - g.state[1] * x[a + 3] - g.input * u[a]
    })
}

/// One sample's inputs but the translational preview (that one is in the kernel's [`Slab`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BareInput {
    /// η_c repeated over the rotational horizon.
    pub preview_r: [[f64; 3]; HP_R + 1],
    /// Translational state and previous input.
    pub x_t: [f64; 6],
    /// u_t(k−1).
    pub u_t: [f64; 3],
    /// Rotational state.
    pub x_r: [f64; 6],
    /// u_r(k−1).
    pub u_r: [f64; 3],
}

/// The bare-kernel inputs of recorded samples.
pub fn bare_inputs(
    recording: &Recording,
    translation: &[LawInput],
    rotation: &[LawInput],
) -> Vec<BareInput> {
    translation
        .iter()
        .zip(rotation)
        .map(|(t, r)| BareInput {
            preview_r: core::array::from_fn(|i| {
                r.preview(recording).at(i, [r.x[0], r.x[1], r.x[2]])
            }),
            x_t: t.x,
            u_t: t.u_prev,
            x_r: r.x,
            u_r: r.u_prev,
        })
        .collect()
}

/// The bare kernel as a timed case.
pub struct BareKernel {
    gains_t: BareGains<HP_T>,
    gains_r: BareGains<HP_R>,
    inputs: Vec<BareInput>,
    previews: Slab,
}

impl BareKernel {
    /// Over the given inputs, `previews` window `i` the translational preview of input `i`.
    pub fn new(inputs: Vec<BareInput>, previews: Slab) -> Self {
        BareKernel {
            gains_t: BareGains::new(),
            gains_r: BareGains::new(),
            inputs,
            previews,
        }
    }
}

impl Case for BareKernel {
    fn rewind(&mut self) {}
    fn pass_len(&self) -> usize {
        self.inputs.len().max(1)
    }
    fn call(&mut self, i: usize) {
        if let (Some(input), Some(preview_t)) = (self.inputs.get(i), self.previews.get(i)) {
            let input = black_box(input);
            let gt = black_box(&self.gains_t);
            let gr = black_box(&self.gains_r);
            black_box(first_move(gt, black_box(preview_t), &input.x_t, &input.u_t));
            black_box(first_move(gr, &input.preview_r, &input.x_r, &input.u_r));
        }
    }
}
