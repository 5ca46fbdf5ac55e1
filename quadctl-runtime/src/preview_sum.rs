//! The preview sum of a per-axis MPC law, Σ_i g_i·s_p(k+i) for the three axes at once: the
//! longest loop of the unconstrained step (3 × 150 multiply-adds for the paper spec). The
//! generated laws and the benchmark's bare kernel both call these, so the floor the step is
//! compared against runs the very same loop.
//!
//! # Layout and order
//! The gain comes once per axis, `[g_i; 3]` per sample, so that it lines up with the preview's
//! (x, y, z): flattened, both are plain arrays, and two samples are three pairs of lanes
//! (x y | z x' | y' z') with no shuffle. Each pair accumulates in its own running sum over the
//! sample pairs (even samples in one lane, odd in the other), and an axis' two partial sums are
//! added at the end (x = lane 0 of the first pair + lane 1 of the second, …); an odd last
//! sample is added after that. Three independent chains of 2-lane adds instead of one per axis
//! of 1-lane adds: the loop runs at the rate the machine loads its operands, not at the latency
//! of one add per sample.
//! The two functions give the same bits for the same samples.
//!
//! The gains are slices, so that a law held in memory (quadctl-codegen's `DesignLaw`) runs the
//! very code the generated modules run on their constant arrays.

use crate::real::Real;

/// Σ_i gain_i·window_i per axis over a whole window (`gain[i] = [g_i; 3]`; the longer of the
/// two is cut to the shorter).
#[inline]
pub fn window_sum<F: Real>(gain: &[[F; 3]], window: &[[F; 3]]) -> [F; 3] {
    let n = gain.len().min(window.len());
    let (gain, window) = match (gain.get(..n), window.get(..n)) {
        (Some(g), Some(w)) => (g, w),
        _ => (&[][..], &[][..]),
    };
    let mut acc = [[F::ZERO; 2]; 3];
    let mut gains = gain.as_flattened().chunks_exact(6);
    let mut samples = window.as_flattened().chunks_exact(6);
    for (g, p) in (&mut gains).zip(&mut samples) {
        accumulate(&mut acc, g, p);
    }
    finish(acc, gains.remainder(), samples.remainder())
}

/// [`window_sum`] over `samples` continued by `held` where they end (a preview shorter than
/// the horizon holds its last point).
#[inline]
pub fn held_window_sum<F: Real>(gain: &[[F; 3]], samples: &[[F; 3]], held: [F; 3]) -> [F; 3] {
    let mut acc = [[F::ZERO; 2]; 3];
    let mut next = samples.iter().copied().chain(core::iter::repeat(held));
    let mut gains = gain.as_flattened().chunks_exact(6);
    for g in &mut gains {
        let (a, b) = (next.next().unwrap_or(held), next.next().unwrap_or(held));
        accumulate(&mut acc, g, &[a[0], a[1], a[2], b[0], b[1], b[2]]);
    }
    let last = next.next().unwrap_or(held);
    let rest: &[F] = if gains.remainder().is_empty() {
        &[]
    } else {
        &last
    };
    finish(acc, gains.remainder(), rest)
}

/// The preview sum of a law whose window starts at sample `first` of `samples`: the whole
/// window when the preview covers it, else what it has held at its last point (z(k) when it is
/// empty).
#[inline]
pub fn preview_window_sum<F: Real>(
    gain: &[[F; 3]],
    samples: &[[F; 3]],
    first: usize,
    z: [F; 3],
) -> [F; 3] {
    let rest = samples.get(first..).unwrap_or(&[]);
    match rest.get(..gain.len()) {
        Some(window) => window_sum(gain, window),
        None => held_window_sum(gain, rest, samples.last().copied().unwrap_or(z)),
    }
}

/// One sample pair into the three lane pairs.
#[inline(always)]
fn accumulate<F: Real>(acc: &mut [[F; 2]; 3], g: &[F], p: &[F]) {
    for (v, pair) in acc.iter_mut().enumerate() {
        for (l, sum) in pair.iter_mut().enumerate() {
            let j = 2 * v + l;
            if let (Some(g), Some(p)) = (g.get(j), p.get(j)) {
                *sum += *g * *p;
            }
        }
    }
}

/// The axis sums from the lane pairs, plus an odd last sample (`g`, `p`: 3 values or none).
///
/// Not inlined: inlined, LLVM re-pairs the loop's lanes by axis to suit these sums, which
/// turns its three plain vector loads into scalar gathers; a call keeps the loop's layout.
#[inline(never)]
fn finish<F: Real>(acc: [[F; 2]; 3], g: &[F], p: &[F]) -> [F; 3] {
    let mut out = [
        acc[0][0] + acc[1][1],
        acc[0][1] + acc[2][0],
        acc[1][0] + acc[2][1],
    ];
    if let ([g0, g1, g2], [p0, p1, p2]) = (g, p) {
        out[0] += *g0 * *p0;
        out[1] += *g1 * *p1;
        out[2] += *g2 * *p2;
    }
    out
}
