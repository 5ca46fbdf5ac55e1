//! The spec-independent steps of a bounded MPC law: the QP's linear term, one axis's
//! constrained step and the merge of axis statuses (the unconstrained law is
//! [`crate::first_move`]).
//!
//! A generated module holds the gains as constants and calls these with them; a design held
//! in memory calls the same functions with its tables (the step through `qp_step_heap`,
//! feature `alloc`), so the two give the same bits. The tables are slices of rows, of any
//! length (a length mismatch is a caller's bug, caught by `debug_assert!`); all loops run
//! through iterators: no index can fail.

use crate::qp::{self, BoundedMoves, Data, QpScratch, QpStatus, QpWorkspace, StepScratch, Ws};
use crate::{Preview, Real, SolveStatus};

/// The point a short preview holds: its last sample, or `z` (z(k)) when it is empty.
#[inline]
pub fn hold<F: Real>(samples: &[[F; 3]], z: [F; 3]) -> [F; 3] {
    match samples.last() {
        Some(p) => *p,
        None => z,
    }
}

/// The samples s_p(k+first), s_p(k+first+1), … of a preview (empty for a constant one).
#[inline]
pub fn from_sample<'a, F: Real>(
    preview: &Preview<'a, F>,
    first: usize,
) -> impl Iterator<Item = &'a [F; 3]> {
    let samples: &'a [[F; 3]] = match preview {
        Preview::Samples(s) => s,
        Preview::Constant(_) => &[],
    };
    samples.iter().skip(first)
}

/// Σ_i G_i·s_p(k+first+i) for the three axes at once, one row of `out` per axis.
///
/// Column i of `gain` is the column of G for sample i (stored dense, or as one [`Toeplitz`]
/// sequence), `sum` = Σ_i G_i (for a constant preview); every row of `out` has the columns'
/// length.
#[inline]
pub fn axis_linear<F: Real, G: PreviewGain<F> + ?Sized, O: AsMut<[F]>>(
    gain: &G,
    sum: &[F],
    first: usize,
    preview: Preview<'_, F>,
    z: [F; 3],
    out: &mut [O; 3],
) {
    let [ax, ay, az] = out;
    let (ax, ay, az) = (ax.as_mut(), ay.as_mut(), az.as_mut());
    debug_assert!(ax.len() == sum.len() && ay.len() == sum.len() && az.len() == sum.len());
    let held = match preview {
        Preview::Constant(c) => {
            for (((s, x), y), w) in sum
                .iter()
                .zip(ax.iter_mut())
                .zip(ay.iter_mut())
                .zip(az.iter_mut())
            {
                *x = *s * c[0];
                *y = *s * c[1];
                *w = *s * c[2];
            }
            return;
        }
        Preview::Samples(s) => hold(s, z),
    };
    let samples = match preview {
        Preview::Samples(s) => s.get(first..).unwrap_or(&[]),
        Preview::Constant(_) => &[],
    };
    // Rows in blocks of `LINEAR_BLOCK`, each block's three partial sums held in registers
    // through all the columns; the rows past the last whole block one at a time. Every entry
    // is summed over the columns in order from 0, as a column-by-column sweep would.
    let rows = ax.len().min(ay.len()).min(az.len());
    let mut whole = 0;
    while let (Some(bx), Some(by), Some(bz)) = (
        ax.get_mut(whole..whole + LINEAR_BLOCK),
        ay.get_mut(whole..whole + LINEAR_BLOCK),
        az.get_mut(whole..whole + LINEAR_BLOCK),
    ) {
        linear_block::<_, _, LINEAR_BLOCK>(gain, whole, samples, held, [bx, by, bz]);
        whole += LINEAR_BLOCK;
    }
    let tails = ax
        .iter_mut()
        .zip(ay.iter_mut())
        .zip(az.iter_mut())
        .skip(whole)
        .take(rows.saturating_sub(whole));
    for (row, ((x, y), w)) in (whole..).zip(tails) {
        linear_block::<_, _, 1>(
            gain,
            row,
            samples,
            held,
            [
                core::slice::from_mut(x),
                core::slice::from_mut(y),
                core::slice::from_mut(w),
            ],
        );
    }
}

/// The gain [`axis_linear`] applies to the preview: one column per sample.
pub trait PreviewGain<F: Real = f64> {
    /// Rows `lo..lo + B` of every column in column order (zeros past a column's end).
    fn blocks<const B: usize>(&self, lo: usize) -> impl Iterator<Item = [F; B]> + '_;
}

/// Rows `lo..lo + B` of `column` (zeros past its end).
#[inline(always)]
fn block_of<const B: usize, F: Real>(column: &[F], lo: usize) -> [F; B] {
    let column = column.get(lo..).unwrap_or(&[]);
    match column.first_chunk::<B>() {
        Some(c) => *c,
        None => {
            let mut c = [F::ZERO; B];
            for (ci, gi) in c.iter_mut().zip(column) {
                *ci = *gi;
            }
            c
        }
    }
}

impl<F: Real, R: AsRef<[F]>> PreviewGain<F> for [R] {
    #[inline(always)]
    fn blocks<const B: usize>(&self, lo: usize) -> impl Iterator<Item = [F; B]> + '_ {
        self.iter().map(move |c| block_of(c.as_ref(), lo))
    }
}

impl<F: Real, R: AsRef<[F]>, const N: usize> PreviewGain<F> for [R; N] {
    #[inline(always)]
    fn blocks<const B: usize>(&self, lo: usize) -> impl Iterator<Item = [F; B]> + '_ {
        self.as_slice().blocks(lo)
    }
}

/// A gain constant along its diagonals (entry (r, i) depends on r − i only), stored as one
/// sequence: column i is `seq[columns − 1 − i ..]`, so entry (r, i) = `seq[columns − 1 − i + r]`
/// and `seq` holds `columns + rows − 1` values.
#[derive(Debug, Clone, Copy)]
pub struct Toeplitz<'a, F = f64> {
    seq: &'a [F],
    columns: usize,
}

impl<'a, F> Toeplitz<'a, F> {
    /// The gain with `columns` columns whose diagonals are `seq` (see [`Toeplitz`]).
    pub const fn new(seq: &'a [F], columns: usize) -> Self {
        Toeplitz { seq, columns }
    }
}

impl<F: Real> PreviewGain<F> for Toeplitz<'_, F> {
    /// Column i's rows `lo..lo + B` are the window of `seq` at `columns − 1 − i + lo`: the
    /// first `columns` windows from `lo`, last first.
    #[inline(always)]
    fn blocks<const B: usize>(&self, lo: usize) -> impl Iterator<Item = [F; B]> + '_ {
        let tail = self.seq.get(lo..).unwrap_or(&[]);
        // (A sequence too short for its columns, which the generator never emits, gives
        // fewer columns.)
        tail.windows(B.max(1))
            .take(self.columns)
            .rev()
            .map(|w| block_of(w, 0))
    }
}

/// Rows per block of [`axis_linear`]: three axes of six rows are nine SSE2 registers.
const LINEAR_BLOCK: usize = 6;

/// Rows `lo..lo + B` of [`axis_linear`]'s sweep over the preview samples (`held` past the
/// last), into `out` (`B` rows per axis).
#[inline(always)]
fn linear_block<F: Real, G: PreviewGain<F> + ?Sized, const B: usize>(
    gain: &G,
    lo: usize,
    samples: &[[F; 3]],
    held: [F; 3],
    out: [&mut [F]; 3],
) {
    let mut acc = [[F::ZERO; B]; 3];
    let mut columns = gain.blocks::<B>(lo);
    // (Samples first: the zip stops at their end without taking a column.)
    for (p, c) in samples.iter().zip(&mut columns) {
        add_block(&mut acc, &c, *p);
    }
    for c in columns {
        add_block(&mut acc, &c, held);
    }
    for (o, a) in out.into_iter().zip(&acc) {
        for (oi, ai) in o.iter_mut().zip(a) {
            *oi = *ai;
        }
    }
}

/// `acc[axis] += c·p[axis]`.
#[inline(always)]
fn add_block<const B: usize, F: Real>(acc: &mut [[F; B]; 3], c: &[F; B], p: [F; 3]) {
    let [px, py, pz] = p;
    let [sx, sy, sz] = acc;
    for (((x, y), w), g) in sx.iter_mut().zip(sy.iter_mut()).zip(sz.iter_mut()).zip(c) {
        *x += *g * px;
        *y += *g * py;
        *w += *g * pz;
    }
}

/// The QP's linear term g = −f, into `g`.
///
/// f = linear − Σ shaping·s_p(k) − Σ state·x − Σ input·u(k−1), each gain stored as its
/// columns (one per entry of `s0`, `x`, `u_prev`), every column of `g`'s length.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn gradient<F: Real, R: AsRef<[F]>>(
    linear: &[F],
    shaping: &[R],
    state: &[R],
    input: &[R],
    s0: &[F],
    x: &[F],
    u_prev: &[F],
    g: &mut [F],
) {
    debug_assert!(linear.len() == g.len());
    debug_assert!(
        shaping.len() == s0.len() && state.len() == x.len() && input.len() == u_prev.len()
    );
    for (gc, l) in g.iter_mut().zip(linear) {
        *gc = -*l;
    }
    add_columns(g, shaping, s0);
    add_columns(g, state, x);
    add_columns(g, input, u_prev);
}

/// acc += Σ_k columns_k·v_k, column by column.
#[inline]
pub fn add_columns<F: Real, R: AsRef<[F]>>(acc: &mut [F], columns: &[R], v: &[F]) {
    for (column, vk) in columns.iter().zip(v) {
        for (a, c) in acc.iter_mut().zip(column.as_ref()) {
            *a += *c * *vk;
        }
    }
}

/// Whether every value is finite.
#[inline]
pub fn all_finite<F: Real>(values: &[F]) -> bool {
    values.iter().all(|v| v.is_finite())
}

/// One axis's constrained first move (min ½ΔUᵀHΔU + gᵀΔU under the bounds) and its status.
///
/// The QP's `N` variables are the axis's moves, `bounds` = (Δu_min, Δu_max, u_min, u_max),
/// and its rows those of `data` (Δu, then u; see [`BoundedMoves`]). The unconstrained
/// optimum is taken when it meets every bound; otherwise the dual active-set solver runs (at
/// once, when it remembers a nonempty active set it can warm-start from). When it stops
/// without an optimum (iteration cap, infeasible bounds) the first move of its current
/// iterate, which meets the constraints taken so far, is clipped to the first-move bounds and
/// applied (the iterate is the unconstrained minimum when the bounds cannot be solved for or
/// the solver's numbers broke down, reported as [`SolveStatus::SolverFailed`]).
///
/// `data` are the generated constants: being `'static`, the solver knows them by their
/// address and keeps its active set's structure from one sample to the next. `scratch` holds
/// nothing from one step to the next: the axes of a law share one.
#[inline]
pub fn qp_step<const N: usize, const M: usize, const L: usize, F: Real>(
    data: &'static BoundedMoves<'static, N, F>,
    g: &[F; N],
    u_prev: F,
    bounds: &[F; 4],
    max_iterations: usize,
    ws: &mut QpWorkspace<N, M, L, F>,
    scratch: &mut QpScratch<N, M, F>,
) -> (F, SolveStatus) {
    let step = Step {
        u_prev,
        bounds,
        max_iterations,
    };
    let view = data.view();
    let (mut lent, scratch) = ws.lend(view, scratch);
    step.run(view, g, &mut lent, scratch)
}

/// [`qp_step`] for a QP whose sizes are known at run time only (a design held in memory):
/// the same step, the same operations. `g` has the QP's variables.
#[cfg(feature = "alloc")]
#[inline]
pub fn qp_step_heap<F: Real>(
    qp: &mut qp::HeapQp<F>,
    g: &[F],
    u_prev: F,
    bounds: &[F; 4],
    max_iterations: usize,
) -> (F, SolveStatus) {
    let (data, mut ws, scratch) = qp.lend_step();
    if g.len() != scratch.moves.len() {
        return (F::ZERO, SolveStatus::InvalidInput);
    }
    let step = Step {
        u_prev,
        bounds,
        max_iterations,
    };
    step.run(data, g, &mut ws, scratch)
}

/// The axis's side of a bounded step.
struct Step<'a, F> {
    u_prev: F,
    bounds: &'a [F; 4],
    max_iterations: usize,
}

impl<F: Real> Step<'_, F> {
    /// The bounded step behind [`qp_step`] and `qp_step_heap`.
    fn run(
        &self,
        data: Data<'_, F>,
        g: &[F],
        ws: &mut Ws<'_, F>,
        scratch: StepScratch<'_, F>,
    ) -> (F, SolveStatus) {
        let StepScratch {
            moves,
            iterate: x,
            lower,
            upper,
        } = scratch;
        let (up, b) = (self.u_prev, self.bounds);
        let n = moves.len();
        let (key, du_rows) = (qp::key_of(data), data.ch.du);
        // A warm start from a nonempty active set goes to the solver at once: it tests that
        // set under the new gradient and bounds itself, and drops it when the unconstrained
        // minimum is the optimum. Otherwise the unconstrained minimum is tested first.
        let warm = ws.warm_start(key);
        if !warm {
            qp::minimum(ws.inverse, g, moves);
            // u along the horizon: the bounds hold when no move leaves them.
            let mut u = up;
            let mut admissible = true;
            for du in moves.iter() {
                u += *du;
                admissible &= *du >= b[0] && *du <= b[1] && u >= b[2] && u <= b[3];
            }
            if admissible {
                return (
                    moves.first().copied().unwrap_or(F::ZERO),
                    SolveStatus::Unconstrained,
                );
            }
        }
        // The Δu rows (the first n, when there are), then the u rows.
        let du_count = if du_rows { n } else { 0 };
        for (rows, du, u) in [(&mut *lower, b[0], b[2]), (&mut *upper, b[1], b[3])] {
            if let Some((moves, sums)) = rows.split_at_mut_checked(du_count) {
                moves.fill(du);
                sums.fill(u - up);
            }
        }
        // Every row takes one of these two pairs of bounds.
        let bounds_valid = (!du_rows || n == 0 || qp::bounds_usable(b[0], b[1]))
            && qp::bounds_usable(b[2] - up, b[3] - up);
        // The unconstrained minimum, when computed, is in `moves`: the solver starts from it.
        let outcome = qp::solve_keyed(
            data,
            key,
            g,
            (!warm).then_some(&*moves),
            bounds_valid,
            lower,
            upper,
            self.max_iterations,
            ws,
            x,
        );
        let status = match outcome.status {
            // Every bound dropped: the unconstrained minimum, as if tested first.
            QpStatus::Optimal if outcome.active == 0 => {
                return (
                    x.first().copied().unwrap_or(F::ZERO),
                    SolveStatus::Unconstrained,
                );
            }
            QpStatus::Optimal => {
                return (
                    x.first().copied().unwrap_or(F::ZERO),
                    SolveStatus::Optimal {
                        active: outcome.active,
                        iterations: outcome.iterations,
                    },
                );
            }
            QpStatus::IterationLimit => SolveStatus::IterationLimit,
            QpStatus::Infeasible => SolveStatus::Infeasible,
            QpStatus::Breakdown => SolveStatus::SolverFailed,
        };
        // The iterate, not the unconstrained move: the latter can point away from the
        // constrained optimum, the iterate has already moved towards it (the solver returns
        // it finite; a breakdown as 0, i.e. hold u(k−1)).
        let first = x.first().copied().unwrap_or(F::ZERO);
        (
            qp::clip_first_move(first, up, b[0], b[1], b[2], b[3]),
            status,
        )
    }
}

/// The status of a subsystem from two of its kernels' statuses.
///
/// A fallback anywhere wins; active constraints and iterations add up.
#[inline]
pub fn merge(a: SolveStatus, b: SolveStatus) -> SolveStatus {
    use SolveStatus as S;
    match (a, b) {
        (S::InvalidInput, _) | (_, S::InvalidInput) => S::InvalidInput,
        (S::Infeasible, _) | (_, S::Infeasible) => S::Infeasible,
        (S::IterationLimit, _) | (_, S::IterationLimit) => S::IterationLimit,
        (
            S::Optimal {
                active: a1,
                iterations: i1,
            },
            S::Optimal {
                active: a2,
                iterations: i2,
            },
        ) => S::Optimal {
            active: a1.saturating_add(a2),
            iterations: i1.saturating_add(i2),
        },
        (S::Optimal { .. }, _) => a,
        (_, S::Optimal { .. }) => b,
        _ => a,
    }
}

/// Forget every workspace's warm-start data.
#[inline]
pub fn reset_workspaces<const N: usize, const M: usize, const L: usize, const K: usize, F: Real>(
    workspaces: &mut [QpWorkspace<N, M, L, F>; K],
) {
    workspaces.iter_mut().for_each(QpWorkspace::reset);
}

#[cfg(test)]
mod tests {
    use super::*;

    const Z: [f64; 3] = [0.5, -0.25, 2.0];

    #[test]
    fn hold_takes_the_last_sample_or_z() {
        assert_eq!(
            hold(&[[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]], Z),
            [4.0, 5.0, 6.0]
        );
        assert_eq!(hold(&[], Z), Z);
    }

    #[test]
    fn from_sample_skips_and_a_constant_preview_has_none() {
        let s = [[1.0; 3], [2.0; 3], [3.0; 3]];
        let got: [f64; 2] = {
            let mut it = from_sample(&Preview::Samples(&s), 1).map(|p| p[0]);
            [it.next().unwrap_or(0.0), it.next().unwrap_or(0.0)]
        };
        assert_eq!(got, [2.0, 3.0]);
        assert_eq!(from_sample(&Preview::Constant([1.0; 3]), 0).count(), 0);
    }

    #[test]
    fn axis_linear_gives_one_row_per_axis() {
        let gain = [[1.0, 2.0], [3.0, 4.0]];
        let sum = [4.0, 6.0];
        let mut c = [[9.0; 2]; 3];
        axis_linear(
            &gain,
            &sum,
            0,
            Preview::Constant([1.0, 2.0, 3.0]),
            Z,
            &mut c,
        );
        assert_eq!(c, [[4.0, 6.0], [8.0, 12.0], [12.0, 18.0]]);
        let s = [[1.0, 2.0, 3.0], [0.0, 1.0, 0.0]];
        let mut l = [[9.0; 2]; 3];
        axis_linear(&gain, &sum, 0, Preview::Samples(&s), Z, &mut l);
        assert_eq!(l, [[1.0, 2.0], [5.0, 8.0], [3.0, 6.0]]);
        let mut e = [[9.0; 2]; 3];
        axis_linear(&gain, &sum, 5, Preview::Samples(&s), Z, &mut e);
        assert_eq!(e, [[0.0, 0.0], [4.0, 6.0], [0.0, 0.0]]);
    }

    const SWEEP_ROWS: usize = 14;

    /// The column-by-column sweep `axis_linear`'s blocks must reproduce bit for bit.
    fn sweep(gain: &[&[f64]], first: usize, s: &[[f64; 3]]) -> [[f64; SWEEP_ROWS]; 3] {
        let held = hold(s, Z);
        let mut out = [[0.0; SWEEP_ROWS]; 3];
        for (i, column) in gain.iter().enumerate() {
            let p = s.get(first + i).unwrap_or(&held);
            for (r, g) in column.iter().enumerate() {
                for (o, pa) in out.iter_mut().zip(p) {
                    o[r] += g * pa;
                }
            }
        }
        out
    }

    #[test]
    fn axis_linear_blocks_sum_as_the_column_sweep() {
        // 14 rows: two whole blocks and two rows past them; 9 columns, some past the
        // preview's end (held), one short (its missing rows add nothing).
        let mut columns = [[0.0; SWEEP_ROWS]; 9];
        for (i, c) in columns.iter_mut().enumerate() {
            for (r, g) in c.iter_mut().enumerate() {
                *g = ((i * 37 + r * 11) % 17) as f64 / 7.0 - 1.1;
            }
        }
        let mut gain: [&[f64]; 9] = [&[]; 9];
        for (g, c) in gain.iter_mut().zip(&columns) {
            *g = c;
        }
        gain[4] = &columns[4][..9];
        let mut s = [[0.0; 3]; 7];
        for (i, p) in s.iter_mut().enumerate() {
            let t = i as f64;
            *p = [t / 3.0, 1.0 - t * 0.7, 0.1 * t * t];
        }
        for first in [0, 1, 3, 7, 12] {
            let mut out = [[9.0; SWEEP_ROWS]; 3];
            axis_linear(
                &gain,
                &[0.0; SWEEP_ROWS],
                first,
                Preview::Samples(&s),
                Z,
                &mut out,
            );
            let expected = sweep(&gain, first, &s);
            assert_eq!(
                out.map(|o| o.map(f64::to_bits)),
                expected.map(|o| o.map(f64::to_bits)),
                "first {first}"
            );
        }
    }

    #[test]
    fn a_toeplitz_gain_sums_as_its_dense_columns() {
        // 9 columns of 14 rows from one sequence of 9 + 14 − 1 values; the stored form must
        // give the dense table's bits for every start and preview length.
        let mut seq = [0.0; 9 + SWEEP_ROWS - 1];
        for (k, v) in seq.iter_mut().enumerate() {
            *v = ((k * 29) % 13) as f64 / 5.0 - 1.3;
        }
        let mut dense = [[0.0; SWEEP_ROWS]; 9];
        for (i, c) in dense.iter_mut().enumerate() {
            for (r, g) in c.iter_mut().enumerate() {
                *g = seq[9 - 1 - i + r];
            }
        }
        let toeplitz = Toeplitz::new(&seq, 9);
        assert_eq!(toeplitz.blocks::<6>(0).count(), 9);
        assert_eq!(toeplitz.blocks::<1>(SWEEP_ROWS - 1).count(), 9);
        let mut s = [[0.0; 3]; 7];
        for (i, p) in s.iter_mut().enumerate() {
            let t = i as f64;
            *p = [t / 3.0, 1.0 - t * 0.7, 0.1 * t * t];
        }
        for first in [0, 1, 3, 7, 12] {
            for len in [0, 2, 7] {
                let preview = Preview::Samples(&s[..len]);
                let (mut a, mut b) = ([[9.0; SWEEP_ROWS]; 3], [[8.0; SWEEP_ROWS]; 3]);
                axis_linear(&dense, &[0.0; SWEEP_ROWS], first, preview, Z, &mut a);
                axis_linear(&toeplitz, &[0.0; SWEEP_ROWS], first, preview, Z, &mut b);
                assert_eq!(
                    a.map(|o| o.map(f64::to_bits)),
                    b.map(|o| o.map(f64::to_bits)),
                    "first {first}, {len} samples"
                );
            }
        }
    }

    #[test]
    fn gradient_negates_the_linear_term_and_adds_the_columns() {
        let mut g = [9.0; 2];
        gradient(
            &[1.0, 2.0],
            &[[1.0, 0.0]],
            &[[0.0, 1.0], [1.0, 1.0]],
            &[[2.0, 0.0]],
            &[3.0],
            &[1.0, 2.0],
            &[0.5],
            &mut g,
        );
        assert_eq!(g, [-1.0 + 3.0 + 2.0 + 1.0, -2.0 + 1.0 + 2.0]);
        assert!(all_finite(&g));
        assert!(!all_finite(&[0.0, f64::NAN]));
    }

    #[test]
    fn merge_lets_a_fallback_win_and_adds_the_counts() {
        use SolveStatus as S;
        let opt = |active, iterations| S::Optimal { active, iterations };
        assert_eq!(merge(opt(1, 2), opt(3, 4)), opt(4, 6));
        assert_eq!(merge(S::Unconstrained, opt(1, 1)), opt(1, 1));
        assert_eq!(merge(opt(1, 1), S::Unconstrained), opt(1, 1));
        assert_eq!(merge(S::IterationLimit, S::Infeasible), S::Infeasible);
        assert_eq!(merge(S::Infeasible, S::InvalidInput), S::InvalidInput);
        assert_eq!(
            merge(S::Unconstrained, S::IterationLimit),
            S::IterationLimit
        );
        assert_eq!(merge(S::Unconstrained, S::Unconstrained), S::Unconstrained);
    }

    /// One axis, two moves, H = I: ΔU* = −g; Δu rows of both moves, then u rows.
    static H: [[f64; 2]; 2] = [[1.0, 0.0], [0.0, 1.0]];
    /// The reduced Hessian with both moves free, `[[1, −1], [−1, 2]]`, factored.
    static START: [f64; 3] = [1.0, -1.0, 1.0];
    static DATA: BoundedMoves<'static, 2> = BoundedMoves {
        h: &H,
        inverse: &H,
        start: &START,
        inputs: 1,
        du: true,
        u: true,
    };

    /// [`DATA`]'s start factor is the one [`qp::structure`] computes.
    #[test]
    fn the_test_data_are_structured() {
        let start = qp::structure(H.as_flattened(), 2, 1, true, true).unwrap();
        assert_eq!(start, START);
    }

    #[test]
    fn qp_step_takes_an_admissible_unconstrained_move() {
        let mut ws = QpWorkspace::<2, 4, 3>::new();
        let bounds = [-1.0, 1.0, -10.0, 10.0];
        let (du, status) = qp_step(
            &DATA,
            &[-0.5, -0.25],
            0.0,
            &bounds,
            10,
            &mut ws,
            &mut QpScratch::new(),
        );
        assert_eq!(du, 0.5);
        assert_eq!(status, SolveStatus::Unconstrained);
    }

    #[test]
    fn qp_step_solves_when_a_bound_is_hit() {
        let mut ws = QpWorkspace::<2, 4, 3>::new();
        let bounds = [-1.0, 1.0, -10.0, 10.0];
        let (du, status) = qp_step(
            &DATA,
            &[-2.0, 0.0],
            0.0,
            &bounds,
            10,
            &mut ws,
            &mut QpScratch::new(),
        );
        assert!((du - 1.0).abs() < 1e-12, "{du:?}");
        assert!(
            matches!(status, SolveStatus::Optimal { active: 1, .. }),
            "{status:?}"
        );
        let mut all = [ws];
        reset_workspaces(&mut all);
        assert_eq!(all.iter().map(|w| w.active().count()).sum::<usize>(), 0);
    }

    #[test]
    fn qp_step_clips_the_first_move_when_infeasible() {
        let mut ws = QpWorkspace::<2, 4, 3>::new();
        // u_min > u_max: no point meets the u rows.
        let bounds = [-1.0, 1.0, 2.0, 1.0];
        let (du, status) = qp_step(
            &DATA,
            &[-0.5, 0.0],
            0.0,
            &bounds,
            10,
            &mut ws,
            &mut QpScratch::new(),
        );
        assert!(
            matches!(
                status,
                SolveStatus::Infeasible | SolveStatus::IterationLimit
            ),
            "{status:?}"
        );
        assert!(du.is_finite() && (-1.0..=1.0).contains(&du), "{du:?}");
    }

    /// After a solve that leaves bounds active, the next step goes to the solver without the
    /// unconstrained minimum: infeasible bounds still clip the unconstrained move, as a new
    /// workspace does, and a step whose bounds all drop is the unconstrained one.
    #[test]
    fn a_warm_step_falls_back_and_frees_as_a_new_one() {
        let bounds = [-1.0, 1.0, -10.0, 10.0];
        let step = |ws: &mut QpWorkspace<2, 4, 3>, g: &[f64; 2], b: &[f64; 4]| {
            qp_step(&DATA, g, 0.0, b, 10, ws, &mut QpScratch::new())
        };
        let warm = || {
            let mut ws = QpWorkspace::<2, 4, 3>::new();
            let (_, status) = step(&mut ws, &[-2.0, 0.0], &bounds);
            assert!(
                matches!(status, SolveStatus::Optimal { active: 1, .. }),
                "{status:?}"
            );
            ws
        };
        // A NaN bound: no solve, and the clip keeps the unconstrained move inside Δu's bounds.
        let unusable = [-1.0, 1.0, f64::NAN, 10.0];
        let (du, status) = step(&mut warm(), &[-0.5, 0.0], &unusable);
        let (du_new, status_new) =
            step(&mut QpWorkspace::<2, 4, 3>::new(), &[-0.5, 0.0], &unusable);
        assert_eq!(status_new, SolveStatus::Infeasible);
        assert!(du_new != 0.0, "{du_new}");
        assert_eq!((du.to_bits(), status), (du_new.to_bits(), status_new));
        let (du, status) = step(&mut warm(), &[-0.5, 0.2], &bounds);
        let (du_new, status_new) = step(&mut QpWorkspace::<2, 4, 3>::new(), &[-0.5, 0.2], &bounds);
        assert_eq!(
            (status, status_new),
            (SolveStatus::Unconstrained, SolveStatus::Unconstrained)
        );
        assert!(
            (du - du_new).abs() <= 1e-12 * (1.0 + du_new.abs()),
            "{du} {du_new}"
        );
    }

    /// The heap form of the step gives the fixed form's bits, warm start included, on a
    /// sequence of linear terms that makes bounds active, leaves them and makes them
    /// active again.
    #[cfg(feature = "alloc")]
    #[test]
    fn qp_step_heap_is_qp_step_bit_for_bit() {
        use alloc::boxed::Box;
        static H3: [[f64; 3]; 3] = [[2.0, -0.3, 0.2], [-0.3, 1.6, -0.4], [0.2, -0.4, 1.2]];
        let start = qp::structure(H3.as_flattened(), 3, 1, true, true).unwrap();
        let h: &'static [[f64; 3]; 3] = &H3;
        let inverse = qp::chain::tests::inverse_of(&H3);
        let data3: &'static BoundedMoves<'static, 3> = Box::leak(Box::new(BoundedMoves {
            h,
            inverse: Box::leak(Box::new(inverse)),
            start: Box::leak(start.into_boxed_slice()),
            inputs: 1,
            du: true,
            u: true,
        }));
        let mut ws = QpWorkspace::<3, 6, 6>::new();
        let h3 = H3.as_flattened().to_vec();
        let mut heap = qp::HeapQp::new(h3, inverse.as_flattened(), 1, true, true).unwrap();
        let bounds = [-0.4, 0.4, -0.9, 0.8];
        let mut solved = 0;
        for k in 0..200 {
            let t = k as f64 * 0.173;
            let g = [2.0 * t.sin(), -1.5 * (0.7 * t).cos(), 0.8 * (1.3 * t).sin()];
            let u = 0.5 * (0.31 * t).sin();
            let fixed = qp_step(data3, &g, u, &bounds, 20, &mut ws, &mut QpScratch::new());
            let dynamic = qp_step_heap(&mut heap, &g, u, &bounds, 20);
            assert_eq!(fixed.0.to_bits(), dynamic.0.to_bits(), "sample {k}");
            assert_eq!(fixed.1, dynamic.1, "sample {k}");
            assert!(ws.active().eq(heap.workspace().active()), "sample {k}");
            solved += usize::from(matches!(fixed.1, SolveStatus::Optimal { .. }));
        }
        assert!(
            solved > 20,
            "the bounds were active in {solved} samples only"
        );
    }
}
