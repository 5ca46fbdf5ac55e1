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
//! of one add per sample (on the development machine 62 ns instead of 85 for H_p = 150).
//! The two functions give the same bits for the same samples.

/// Σ_i gain_i·window_i per axis over a whole window (`gain[i] = [g_i; 3]`).
#[inline]
pub fn window_sum<const P: usize>(gain: &[[f64; 3]; P], window: &[[f64; 3]; P]) -> [f64; 3] {
    let mut acc = [[0.0; 2]; 3];
    // One counter over the sample pairs, its bound a constant (the `get`s cannot fail).
    for k in 0..P / 2 {
        let pair = |a: &[[f64; 3]; P]| match (a.get(2 * k), a.get(2 * k + 1)) {
            (Some(x), Some(y)) => [x[0], x[1], x[2], y[0], y[1], y[2]],
            _ => [0.0; 6],
        };
        accumulate(&mut acc, &pair(gain), &pair(window));
    }
    match (P % 2, gain.last(), window.last()) {
        (1, Some(g), Some(p)) => finish(acc, g, p),
        _ => finish(acc, &[], &[]),
    }
}

/// [`window_sum`] over `samples` continued by `held` where they end (a preview shorter than
/// the horizon holds its last point).
#[inline]
pub fn held_window_sum<const P: usize>(
    gain: &[[f64; 3]; P],
    samples: &[[f64; 3]],
    held: [f64; 3],
) -> [f64; 3] {
    let mut acc = [[0.0; 2]; 3];
    let mut next = samples.iter().copied().chain(core::iter::repeat(held));
    let mut gains = gain.as_flattened().chunks_exact(6);
    for g in &mut gains {
        let (a, b) = (next.next().unwrap_or(held), next.next().unwrap_or(held));
        accumulate(&mut acc, g, &[a[0], a[1], a[2], b[0], b[1], b[2]]);
    }
    let last = next.next().unwrap_or(held);
    let rest: &[f64] = if gains.remainder().is_empty() {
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
pub fn preview_window_sum<const P: usize>(
    gain: &[[f64; 3]; P],
    samples: &[[f64; 3]],
    first: usize,
    z: [f64; 3],
) -> [f64; 3] {
    let rest = samples.get(first..).unwrap_or(&[]);
    match rest.get(..P).map(<&[[f64; 3]; P]>::try_from) {
        Some(Ok(window)) => window_sum(gain, window),
        _ => held_window_sum(gain, rest, samples.last().copied().unwrap_or(z)),
    }
}

/// One sample pair into the three lane pairs.
#[inline(always)]
fn accumulate(acc: &mut [[f64; 2]; 3], g: &[f64], p: &[f64]) {
    for (v, pair) in acc.iter_mut().enumerate() {
        for (l, sum) in pair.iter_mut().enumerate() {
            let j = 2 * v + l;
            if let (Some(g), Some(p)) = (g.get(j), p.get(j)) {
                *sum += g * p;
            }
        }
    }
}

/// The axis sums from the lane pairs, plus an odd last sample (`g`, `p`: 3 values or none).
#[inline(always)]
fn finish(acc: [[f64; 2]; 3], g: &[f64], p: &[f64]) -> [f64; 3] {
    // Without this barrier LLVM re-pairs the lanes by axis to suit the final sums, which
    // turns the loop's three plain vector loads into scalar gathers (73 ns instead of 62).
    let acc = core::hint::black_box(acc);
    let mut out = [
        acc[0][0] + acc[1][1],
        acc[0][1] + acc[2][0],
        acc[1][0] + acc[2][1],
    ];
    if let ([g0, g1, g2], [p0, p1, p2]) = (g, p) {
        out[0] += g0 * p0;
        out[1] += g1 * p1;
        out[2] += g2 * p2;
    }
    out
}
