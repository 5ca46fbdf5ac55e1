//! The spec-independent steps of a generated bounded MPC law: the QP's linear term, one
//! kernel's constrained step and the merge of kernel statuses (the unconstrained law is
//! [`crate::first_move`]).
//!
//! A generated module holds the gains as constants and calls these with them; every size is a
//! const generic, so the compiler checks each call against the tables' lengths. All loops run
//! over const-sized arrays through iterators: no index can fail.

use crate::qp::{self, QpData, QpStatus, QpWorkspace};
use crate::{Preview, SolveStatus};

/// The point a short preview holds: its last sample, or `z` (z(k)) when it is empty.
#[inline]
pub fn hold(samples: &[[f64; 3]], z: [f64; 3]) -> [f64; 3] {
    match samples.last() {
        Some(p) => *p,
        None => z,
    }
}

/// The samples s_p(k+first), s_p(k+first+1), … of a preview (empty for a constant one).
#[inline]
pub fn from_sample<'a>(preview: &Preview<'a>, first: usize) -> impl Iterator<Item = &'a [f64; 3]> {
    let samples: &'a [[f64; 3]] = match preview {
        Preview::Samples(s) => s,
        Preview::Constant(_) => &[],
    };
    samples.iter().skip(first)
}

/// Σ_i G_i·s_p(k+first+i) for the three axes at once, one row of the result per axis.
///
/// `gain[i]` is the column of G for sample i, `sum` = Σ_i G_i (for a constant preview).
#[inline]
pub fn axis_linear<const N: usize, const P: usize>(
    gain: &[[f64; N]; P],
    sum: &[f64; N],
    first: usize,
    preview: Preview<'_>,
    z: [f64; 3],
) -> [[f64; N]; 3] {
    let mut acc = [[0.0; N]; 3];
    let [ax, ay, az] = &mut acc;
    let held = match preview {
        Preview::Constant(c) => {
            for (((s, x), y), w) in sum
                .iter()
                .zip(ax.iter_mut())
                .zip(ay.iter_mut())
                .zip(az.iter_mut())
            {
                *x = s * c[0];
                *y = s * c[1];
                *w = s * c[2];
            }
            return acc;
        }
        Preview::Samples(s) => hold(s, z),
    };
    let mut samples = from_sample(&preview, first);
    for column in gain {
        let p = samples.next().unwrap_or(&held);
        for (((g, x), y), w) in column
            .iter()
            .zip(ax.iter_mut())
            .zip(ay.iter_mut())
            .zip(az.iter_mut())
        {
            *x += g * p[0];
            *y += g * p[1];
            *w += g * p[2];
        }
    }
    acc
}

/// Σ_i G_i·s_p(k+first+i) over all three axes, the preview held at its last point.
///
/// `gain[i]` holds the three columns of G_i, `sum` = Σ_i G_i (for a constant preview).
#[inline]
pub fn coupled_linear<const N: usize, const P: usize>(
    gain: &[[[f64; N]; 3]; P],
    sum: &[[f64; N]; 3],
    first: usize,
    preview: Preview<'_>,
    z: [f64; 3],
) -> [f64; N] {
    let mut acc = [0.0; N];
    let (columns, p): (&[[f64; N]; 3], [f64; 3]) = match preview {
        Preview::Constant(c) => (sum, c),
        Preview::Samples(s) => {
            let held = hold(s, z);
            let mut samples = from_sample(&preview, first);
            for block in gain {
                let p = samples.next().unwrap_or(&held);
                for (column, pc) in block.iter().zip(p) {
                    for (a, g) in acc.iter_mut().zip(column) {
                        *a += g * pc;
                    }
                }
            }
            return acc;
        }
    };
    for (column, pc) in columns.iter().zip(&p) {
        for (a, g) in acc.iter_mut().zip(column) {
            *a += g * pc;
        }
    }
    acc
}

/// The QP's linear term g = −f.
///
/// f = linear − Σ shaping·s_p(k) − Σ state·x − Σ input·u(k−1), each gain stored as its
/// columns.
#[inline]
pub fn gradient<const N: usize, const P: usize, const S: usize, const I: usize>(
    linear: &[f64; N],
    shaping: &[[f64; N]; P],
    state: &[[f64; N]; S],
    input: &[[f64; N]; I],
    s0: &[f64; P],
    x: &[f64; S],
    u_prev: &[f64; I],
) -> [f64; N] {
    let mut g = [0.0; N];
    for (gc, l) in g.iter_mut().zip(linear) {
        *gc = -l;
    }
    add_columns(&mut g, shaping, s0);
    add_columns(&mut g, state, x);
    add_columns(&mut g, input, u_prev);
    g
}

/// acc += Σ_k columns_k·v_k, column by column.
#[inline]
pub fn add_columns<const N: usize, const K: usize>(
    acc: &mut [f64; N],
    columns: &[[f64; N]; K],
    v: &[f64; K],
) {
    for (column, vk) in columns.iter().zip(v) {
        for (a, c) in acc.iter_mut().zip(column) {
            *a += c * vk;
        }
    }
}

/// Whether every value is finite.
#[inline]
pub fn all_finite(values: &[f64]) -> bool {
    values.iter().all(|v| v.is_finite())
}

/// One kernel's constrained first move (min ½ΔUᵀHΔU + gᵀΔU under the bounds) and its status.
///
/// The kernel has `A` axes (its `N` variables are ordered by move, then axis),
/// `bounds[a]` = (Δu_min, Δu_max, u_min, u_max) of its axis `a`, and the first `N` rows bound
/// Δu when `du_rows`, the rest bound u. The unconstrained optimum is taken when it meets every
/// bound; otherwise the dual active-set solver runs. When it stops without an optimum
/// (iteration cap, infeasible bounds) the first move of its current iterate, which meets the
/// constraints taken so far, is clipped to the first-move bounds and applied (the
/// unconstrained first move only if that iterate were not finite; the solver reports a
/// breakdown as 0, i.e. hold u(k−1)).
///
/// `data` are the generated constants: being `'static`, the solver knows them by their
/// addresses ([`qp::solve_static_from`]) and keeps its factorization from one sample to the
/// next without checking their contents.
#[inline]
pub fn qp_step<const N: usize, const M: usize, const A: usize>(
    data: &'static QpData<'static, N, M>,
    g: &[f64; N],
    u_prev: &[f64; A],
    bounds: &[[f64; 4]; A],
    du_rows: bool,
    max_iterations: usize,
    ws: &mut QpWorkspace<N, M>,
) -> ([f64; A], SolveStatus) {
    let mut moves = [0.0; N];
    qp::unconstrained_static(data, g, ws, &mut moves);
    let mut first = [0.0; A];
    for (f, m) in first.iter_mut().zip(&moves) {
        *f = *m;
    }
    // u along the horizon, axis by axis: the bounds hold when no move leaves them.
    // (`get` with a wrapping axis counter: no index can fail, even for odd sizes.)
    let mut u = *u_prev;
    let mut admissible = true;
    let mut axis = 0;
    for du in &moves {
        if let (Some(ua), Some(b)) = (u.get_mut(axis), bounds.get(axis)) {
            *ua += du;
            admissible &= *du >= b[0] && *du <= b[1] && *ua >= b[2] && *ua <= b[3];
        }
        axis = if axis + 1 >= A { 0 } else { axis + 1 };
    }
    if admissible {
        return (first, SolveStatus::Unconstrained);
    }
    let mut lower = [0.0; M];
    let mut upper = [0.0; M];
    let mut axis = 0;
    for (i, (lo, hi)) in lower.iter_mut().zip(upper.iter_mut()).enumerate() {
        if let (Some(b), Some(up)) = (bounds.get(axis), u_prev.get(axis)) {
            if du_rows && i < N {
                *lo = b[0];
                *hi = b[1];
            } else {
                *lo = b[2] - up;
                *hi = b[3] - up;
            }
        }
        axis = if axis + 1 >= A { 0 } else { axis + 1 };
    }
    let mut x = [0.0; N];
    // The unconstrained minimum is already in `moves`: the solver starts from it.
    let outcome =
        qp::solve_static_from(data, g, &moves, &lower, &upper, max_iterations, ws, &mut x);
    let status = match outcome.status {
        QpStatus::Optimal => {
            for (f, m) in first.iter_mut().zip(&x) {
                *f = *m;
            }
            return (
                first,
                SolveStatus::Optimal {
                    active: outcome.active,
                    iterations: outcome.iterations,
                },
            );
        }
        QpStatus::IterationLimit => SolveStatus::IterationLimit,
        QpStatus::Infeasible => SolveStatus::Infeasible,
    };
    // The iterate, not the unconstrained move: the latter can point away from the
    // constrained optimum, the iterate has already moved towards it.
    if x.iter().all(|v| v.is_finite()) {
        for (f, m) in first.iter_mut().zip(&x) {
            *f = *m;
        }
    }
    for ((f, up), b) in first.iter_mut().zip(u_prev).zip(bounds) {
        *f = qp::clip_first_move(*f, *up, b[0], b[1], b[2], b[3]);
    }
    (first, status)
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
pub fn reset_workspaces<const N: usize, const M: usize, const K: usize>(
    workspaces: &mut [QpWorkspace<N, M>; K],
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
        let c = axis_linear(&gain, &sum, 0, Preview::Constant([1.0, 2.0, 3.0]), Z);
        assert_eq!(c, [[4.0, 6.0], [8.0, 12.0], [12.0, 18.0]]);
        let s = [[1.0, 2.0, 3.0], [0.0, 1.0, 0.0]];
        let l = axis_linear(&gain, &sum, 0, Preview::Samples(&s), Z);
        assert_eq!(l, [[1.0, 2.0], [5.0, 8.0], [3.0, 6.0]]);
        let e = axis_linear(&gain, &sum, 5, Preview::Samples(&s), Z);
        assert_eq!(e, [[0.0, 0.0], [4.0, 6.0], [0.0, 0.0]]);
    }

    #[test]
    fn coupled_linear_is_g_times_the_samples() {
        let block = [[1.0, 0.0], [0.0, 2.0], [1.0, 1.0]];
        let gain = [block];
        let p = [1.0, 2.0, 3.0];
        let c = coupled_linear(&gain, &block, 0, Preview::Constant(p), Z);
        assert_eq!(c, [4.0, 7.0]);
        let s = coupled_linear(&gain, &block, 0, Preview::Samples(&[p]), Z);
        assert_eq!(s, c);
        let e = coupled_linear(&gain, &block, 0, Preview::Samples(&[]), [0.0, 0.0, 1.0]);
        assert_eq!(e, [1.0, 1.0]);
    }

    #[test]
    fn gradient_negates_the_linear_term_and_adds_the_columns() {
        let g = gradient(
            &[1.0, 2.0],
            &[[1.0, 0.0]],
            &[[0.0, 1.0], [1.0, 1.0]],
            &[[2.0, 0.0]],
            &[3.0],
            &[1.0, 2.0],
            &[0.5],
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

    /// One axis, two moves, H = I (J = I): ΔU* = −g.
    static J: [[f64; 2]; 2] = [[1.0, 0.0], [0.0, 1.0]];
    /// Δu rows of both moves, then u rows.
    static ROWS: [[f64; 2]; 4] = [[1.0, 0.0], [0.0, 1.0], [1.0, 0.0], [1.0, 1.0]];
    static DATA: QpData<'static, 2, 4> = QpData { j: &J, a: &ROWS };

    #[test]
    fn qp_step_takes_an_admissible_unconstrained_move() {
        let mut ws = QpWorkspace::new();
        let bounds = [[-1.0, 1.0, -10.0, 10.0]];
        let (du, status) = qp_step(&DATA, &[-0.5, -0.25], &[0.0], &bounds, true, 10, &mut ws);
        assert_eq!(du, [0.5]);
        assert_eq!(status, SolveStatus::Unconstrained);
    }

    #[test]
    fn qp_step_solves_when_a_bound_is_hit() {
        let mut ws = QpWorkspace::new();
        let bounds = [[-1.0, 1.0, -10.0, 10.0]];
        let (du, status) = qp_step(&DATA, &[-2.0, 0.0], &[0.0], &bounds, true, 10, &mut ws);
        assert!((du[0] - 1.0).abs() < 1e-12, "{du:?}");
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
        let mut ws = QpWorkspace::new();
        // u_min > u_max: no point meets the u rows.
        let bounds = [[-1.0, 1.0, 2.0, 1.0]];
        let (du, status) = qp_step(&DATA, &[-0.5, 0.0], &[0.0], &bounds, true, 10, &mut ws);
        assert!(
            matches!(
                status,
                SolveStatus::Infeasible | SolveStatus::IterationLimit
            ),
            "{status:?}"
        );
        assert!(du[0].is_finite() && (-1.0..=1.0).contains(&du[0]), "{du:?}");
    }
}
