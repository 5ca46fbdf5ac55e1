//! The general dense Goldfarb–Idnani kernel, the tests' oracle: any rows, any factor `J` with
//! `J Jᵀ = H⁻¹` (not only the upper-triangular one), the active normals kept as `L⁻¹ N = Q R`
//! with `J Q` and `R` updated by Givens rotations, as in quadprog's `qpgen2`. The steps, the
//! violation and noise tolerances and the statuses are the shipped kernel's (see [`super`]);
//! a candidate normal counts as linearly dependent on the active ones when the part of `Jᵀn`
//! outside their span is smaller than [`DEPENDENCE_TOL`] `· |Jᵀn|`. Each solve starts from
//! the unconstrained minimum and adds the remembered active list's violated rows first, so
//! its optimum is the shipped kernel's up to rounding. With the `oracle` feature (off in the
//! shipped runtime) or in this crate's tests.

use super::chain::Ix;
use super::{
    dot_slice, max_abs, row_of, shift_left, side_violation, Entry, QpOutcome, QpStatus, Side,
    NOISE_TOL, NO_ENTRY,
};
use crate::real::sqrt_f64 as sqrt;
use libm::{fabs, hypot};

/// Relative tolerance of the linear-dependence test (see the module documentation).
pub const DEPENDENCE_TOL: f64 = 1e-9;

/// A dense QP: the factor of the inverse Hessian and the constraint rows.
#[derive(Debug, Clone, Copy)]
pub struct QpData<'a, const N: usize, const M: usize> {
    /// `J` with `J Jᵀ = H⁻¹`, row-major (`j[row][col]`).
    pub j: &'a [[f64; N]; N],
    /// Constraint rows `a_i`, row-major: row `i` bounds `a[i] · x`.
    pub a: &'a [[f64; N]; M],
}

/// The dense kernel's workspace: its factorization, scratch and warm list.
#[derive(Debug, Clone)]
pub struct QpWorkspace<const N: usize, const M: usize> {
    /// `(J Q)ᵀ`: row `k` is column `k` of `J Q`.
    jqt: [[f64; N]; N],
    /// `R` (upper triangular, `q × q` used), row-major.
    r: [[f64; N]; N],
    /// Multipliers of the active constraints, in active-list order.
    u: [f64; N],
    /// Scratch: the candidate normal.
    nv: [f64; N],
    /// Scratch: `(JQ)ᵀ n` (and `Jᵀg` at the start).
    d: [f64; N],
    /// Scratch: primal step direction.
    z: [f64; N],
    /// Scratch: dual step direction `R⁻¹ d₁`.
    rv: [f64; N],
    /// Active list, in the order the constraints were added.
    act: [Entry; N],
    /// Which side of each row is active, if any.
    state: [Option<Side>; M],
    /// The active list kept for the next solve.
    warm: [Entry; N],
    /// Number of active constraints.
    q: usize,
    /// Length of the warm list.
    warm_len: usize,
    /// Σ t ‖z‖∞ over the primal steps of this solve.
    path: f64,
}

impl<const N: usize, const M: usize> Default for QpWorkspace<N, M> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize, const M: usize> QpWorkspace<N, M> {
    /// An empty workspace.
    pub const fn new() -> Self {
        Self {
            jqt: [[0.0; N]; N],
            r: [[0.0; N]; N],
            u: [0.0; N],
            nv: [0.0; N],
            d: [0.0; N],
            z: [0.0; N],
            rv: [0.0; N],
            act: [NO_ENTRY; N],
            state: [None; M],
            warm: [NO_ENTRY; N],
            q: 0,
            warm_len: 0,
            path: 0.0,
        }
    }

    /// Forget the warm list.
    pub fn reset(&mut self) {
        self.q = 0;
        self.warm_len = 0;
        self.state.fill(None);
    }

    /// The active set at the end of the last solve, in the order the constraints were added.
    pub fn active(&self) -> impl Iterator<Item = (usize, Side)> + '_ {
        self.act.iter().take(self.q).map(|e| (e.row.get(), e.side))
    }

    /// The multipliers λ ≥ 0 of [`active`](Self::active), in the same order.
    pub fn multipliers(&self) -> impl Iterator<Item = f64> + '_ {
        self.u.iter().take(self.q).copied()
    }
}

/// `x = −J Jᵀ g` for any square `J`.
pub fn unconstrained<const N: usize>(j: &[[f64; N]; N], g: &[f64; N], x: &mut [f64; N]) {
    let mut w = [0.0; N];
    for (row, gi) in j.iter().zip(g) {
        for (wk, jik) in w.iter_mut().zip(row) {
            *wk += jik * gi;
        }
    }
    for (xi, row) in x.iter_mut().zip(j) {
        *xi = -dot_slice(row, &w);
    }
}

/// Solve the QP, the remembered active list's violated rows first. `x` receives the optimum,
/// or the current iterate when the solve stops early.
pub fn solve<const N: usize, const M: usize>(
    data: &QpData<'_, N, M>,
    g: &[f64; N],
    lower: &[f64; M],
    upper: &[f64; M],
    max_iterations: usize,
    ws: &mut QpWorkspace<N, M>,
    x: &mut [f64; N],
) -> QpOutcome {
    unconstrained(data.j, g, x);
    for (i, row) in data.j.iter().enumerate() {
        for (col, &v) in ws.jqt.iter_mut().zip(row) {
            if let Some(c) = col.get_mut(i) {
                *c = v;
            }
        }
    }
    ws.q = 0;
    ws.path = 0.0;
    ws.state.fill(None);
    let usable = g.iter().all(|v| v.is_finite())
        && lower
            .iter()
            .zip(upper)
            .all(|(&lo, &up)| super::bounds_usable(lo, up));
    let mut iterations = 0usize;
    let status = if usable {
        run(data, lower, upper, max_iterations, ws, x, &mut iterations)
    } else {
        QpStatus::Infeasible
    };
    let status = if x.iter().all(|v| v.is_finite()) {
        status
    } else {
        x.fill(0.0);
        QpStatus::Infeasible
    };
    ws.warm = ws.act;
    ws.warm_len = ws.q;
    QpOutcome {
        status,
        iterations: u16::try_from(iterations).unwrap_or(u16::MAX),
        active: u16::try_from(ws.q).unwrap_or(u16::MAX),
    }
}

/// The main loop after validation: warm list first, then most violated first.
fn run<const N: usize, const M: usize>(
    data: &QpData<'_, N, M>,
    lower: &[f64; M],
    upper: &[f64; M],
    max_iterations: usize,
    ws: &mut QpWorkspace<N, M>,
    x: &mut [f64; N],
    iterations: &mut usize,
) -> QpStatus {
    for w in 0..ws.warm_len.min(N) {
        let Some(&e) = ws.warm.get(w) else {
            continue;
        };
        let (Some(a), Some(&lo), Some(&up)) = (
            data.a.get(e.row.get()),
            lower.get(e.row.get()),
            upper.get(e.row.get()),
        ) else {
            continue;
        };
        if ws.state.get(e.row.get()).copied().flatten().is_some() {
            continue;
        }
        let (ax, scale) = row_value(a, x, ws.path);
        if side_violation(ax, scale, lo, up, e.side).is_none() {
            continue;
        }
        if let Err(stop) = add(data, e, lower, upper, max_iterations, ws, x, iterations) {
            return stop;
        }
    }
    loop {
        let Some(e) = most_violated(data, lower, upper, ws, x) else {
            return QpStatus::Optimal;
        };
        if let Err(stop) = add(data, e, lower, upper, max_iterations, ws, x, iterations) {
            return stop;
        }
    }
}

/// `(aᵀx, Σ_j |a_j x_j| + ‖a‖₁ · path)`: the row's value and the scale of its rounding error.
fn row_value(a: &[f64], x: &[f64], path: f64) -> (f64, f64) {
    let (mut ax, mut ax_abs, mut a_abs) = (0.0, 0.0, 0.0);
    for (aj, xj) in a.iter().zip(x) {
        let v = aj * xj;
        ax += v;
        ax_abs += fabs(v);
        a_abs += fabs(*aj);
    }
    (ax, ax_abs + a_abs * path)
}

/// The most violated side among the rows with no active side, if any.
fn most_violated<const N: usize, const M: usize>(
    data: &QpData<'_, N, M>,
    lower: &[f64; M],
    upper: &[f64; M],
    ws: &QpWorkspace<N, M>,
    x: &[f64; N],
) -> Option<Entry> {
    let mut best: Option<(Entry, f64)> = None;
    let rows = data.a.iter().zip(lower).zip(upper).zip(ws.state.iter());
    for (i, (((a, &lo), &up), st)) in rows.enumerate() {
        if st.is_some() || (lo.is_infinite() && up.is_infinite()) {
            continue;
        }
        let (ax, scale) = row_value(a, x, ws.path);
        for side in [Side::Lower, Side::Upper] {
            if let Some(v) = side_violation(ax, scale, lo, up, side) {
                if best.is_none_or(|(_, bv)| v > bv) {
                    best = Some((
                        Entry {
                            row: Ix::of(i),
                            side,
                        },
                        v,
                    ));
                }
            }
        }
    }
    best.map(|(e, _)| e)
}

/// Goldfarb–Idnani steps for one violated constraint `p` until it is active (`Ok`), or the
/// problem proves infeasible, or the iteration budget runs out.
#[allow(clippy::too_many_arguments)]
fn add<const N: usize, const M: usize>(
    data: &QpData<'_, N, M>,
    p: Entry,
    lower: &[f64; M],
    upper: &[f64; M],
    max_iterations: usize,
    ws: &mut QpWorkspace<N, M>,
    x: &mut [f64; N],
    iterations: &mut usize,
) -> Result<(), QpStatus> {
    let (Some(a), Some(&lo), Some(&up)) = (
        data.a.get(p.row.get()),
        lower.get(p.row.get()),
        upper.get(p.row.get()),
    ) else {
        return Err(QpStatus::Infeasible);
    };
    let (sign, b) = match p.side {
        Side::Lower => (1.0, lo),
        Side::Upper => (-1.0, -up),
    };
    for (nj, aj) in ws.nv.iter_mut().zip(a) {
        *nj = sign * aj;
    }
    let mut u_p = 0.0;
    loop {
        if *iterations >= max_iterations {
            return Err(QpStatus::IterationLimit);
        }
        let q = ws.q;
        // d = (JQ)ᵀ n; z = J₂ d₂, the primal direction.
        for (dk, col) in ws.d.iter_mut().zip(ws.jqt.iter()) {
            *dk = dot_slice(col, &ws.nv);
        }
        ws.z.fill(0.0);
        for (col, &dk) in ws.jqt.iter().zip(ws.d.iter()).skip(q) {
            for (zi, cj) in ws.z.iter_mut().zip(col) {
                *zi += cj * dk;
            }
        }
        let (d1, d2) = ws.d.split_at(q.min(N));
        let dz = dot_slice(d2, d2);
        let dd = dot_slice(d1, d1) + dz;
        back_substitute(ws.r.as_flattened(), N, &ws.d, q, &mut ws.rv);
        let r_noise = NOISE_TOL * max_abs(ws.rv.iter().take(q));
        let mut t1 = f64::INFINITY;
        let mut drop_at = None;
        for (k, (uk, rk)) in ws.u.iter().zip(ws.rv.iter()).take(q).enumerate() {
            if *rk > r_noise {
                let t = uk / rk;
                if t < t1 {
                    t1 = t;
                    drop_at = Some(k);
                }
            }
        }
        let dependent = dz <= DEPENDENCE_TOL * DEPENDENCE_TOL * dd;
        let t2 = if dependent {
            f64::INFINITY
        } else {
            (b - sign * row_value(a, x, 0.0).0).max(0.0) / dz
        };
        if t1 == f64::INFINITY && t2 == f64::INFINITY {
            return Err(QpStatus::Infeasible);
        }
        *iterations += 1;
        let t = t1.min(t2);
        if !dependent {
            let mut z_max: f64 = 0.0;
            for (xi, zi) in x.iter_mut().zip(ws.z.iter()) {
                *xi += t * zi;
                z_max = z_max.max(fabs(*zi));
            }
            ws.path += t * z_max;
        }
        for (uk, rk) in ws.u.iter_mut().zip(ws.rv.iter()).take(q) {
            *uk = (*uk - t * rk).max(0.0);
        }
        u_p += t;
        if t2 <= t1 {
            append(ws, p, u_p);
            return Ok(());
        }
        match drop_at {
            Some(k) => remove(ws, k),
            None => return Err(QpStatus::Infeasible),
        }
    }
}

/// Solve `R r = d[0..q]` for the upper-triangular `q × q` block of `R` (`n × n`, flat).
fn back_substitute(r: &[f64], n: usize, d: &[f64], q: usize, out: &mut [f64]) {
    out.fill(0.0);
    for i in (0..q.min(n)).rev() {
        let (Some(row), Some(&di)) = (row_of(r, n, i), d.get(i)) else {
            continue;
        };
        let later = (i + 1).min(q)..q;
        let s = match (row.get(later.clone()), out.get(later)) {
            (Some(r), Some(o)) => dot_slice(r, o),
            _ => 0.0,
        };
        let diag = row.get(i).copied().unwrap_or(0.0);
        if let Some(o) = out.get_mut(i) {
            *o = if diag != 0.0 { (di - s) / diag } else { 0.0 };
        }
    }
}

/// Make `p` active: rotate `d₂` onto its first entry (updating `JQ`), append `d[0..=q]` as
/// the new column of `R`.
fn append<const N: usize, const M: usize>(ws: &mut QpWorkspace<N, M>, p: Entry, u_p: f64) {
    let q = ws.q;
    if q >= N {
        return; // unreachable: a dependent constraint is never appended
    }
    for k in (q + 1..N).rev() {
        let (Some(&a), Some(&b)) = (ws.d.get(k - 1), ws.d.get(k)) else {
            continue;
        };
        let Some((c, s, h)) = givens(a, b) else {
            continue;
        };
        if let Some(v) = ws.d.get_mut(k - 1) {
            *v = h;
        }
        if let Some(v) = ws.d.get_mut(k) {
            *v = 0.0;
        }
        rotate_rows(ws.jqt.as_flattened_mut(), N, k - 1, 0, N, c, s);
    }
    for (row, &di) in ws.r.iter_mut().zip(ws.d.iter()).take(q + 1) {
        if let Some(rq) = row.get_mut(q) {
            *rq = di;
        }
    }
    if let (Some(uq), Some(aq)) = (ws.u.get_mut(q), ws.act.get_mut(q)) {
        *uq = u_p;
        *aq = p;
    }
    if let Some(st) = ws.state.get_mut(p.row.get()) {
        *st = Some(p.side);
    }
    ws.q = q + 1;
}

/// Drop the active constraint at list position `k`: delete column `k` of `R`, restore the
/// triangle with Givens rotations on rows (applied to the columns of `JQ`), shift the list.
fn remove<const N: usize, const M: usize>(ws: &mut QpWorkspace<N, M>, k: usize) {
    let q = ws.q;
    if k >= q {
        return;
    }
    if let Some(st) = ws.act.get(k).and_then(|e| ws.state.get_mut(e.row.get())) {
        *st = None;
    }
    for (i, row) in ws.r.iter_mut().enumerate().take(q) {
        let from = (k + 1).max(i);
        if let Some(seg) = row.get_mut(from - 1..q) {
            shift_left(seg);
        }
    }
    if let Some(seg) = ws.act.get_mut(k..q) {
        shift_left(seg);
    }
    if let Some(seg) = ws.u.get_mut(k..q) {
        shift_left(seg);
    }
    let r = ws.r.as_flattened_mut();
    for j in k..q - 1 {
        let a = r.get(j * N + j).copied().unwrap_or(0.0);
        let b = r.get((j + 1) * N + j).copied().unwrap_or(0.0);
        let Some((c, s, _)) = givens(a, b) else {
            continue;
        };
        rotate_rows(r, N, j, j, q - 1, c, s);
        rotate_rows(ws.jqt.as_flattened_mut(), N, j, 0, N, c, s);
    }
    ws.q = q - 1;
}

/// Rows `(j, j+1)` of the flat `n`-column matrix `m`, columns `from..to` ←
/// `(c m_j + s m_{j+1}, −s m_j + c m_{j+1})`.
fn rotate_rows(m: &mut [f64], n: usize, j: usize, from: usize, to: usize, c: f64, s: f64) {
    let mut pair = rows_of_mut(m, n).skip(j);
    let (Some(top), Some(bottom)) = (pair.next(), pair.next()) else {
        return;
    };
    for (a, b) in top.iter_mut().zip(bottom.iter_mut()).take(to).skip(from) {
        let (x, y) = (*a, *b);
        *a = c * x + s * y;
        *b = -s * x + c * y;
    }
}

/// The rows of a flat row-major matrix with `n` columns, mutably.
fn rows_of_mut(m: &mut [f64], n: usize) -> core::slice::ChunksExactMut<'_, f64> {
    m.chunks_exact_mut(n.max(1))
}

/// The rotation `(c, s)` with `c a + s b = h = hypot(a, b)`, `−s a + c b = 0`; `None` when `b`
/// is already zero.
fn givens(a: f64, b: f64) -> Option<(f64, f64, f64)> {
    if b == 0.0 {
        return None;
    }
    // The plain formula is exact enough and several times cheaper than `hypot`; only when
    // a² + b² leaves the normal range (over- or underflow) does the scaled `hypot` take over.
    let h2 = a * a + b * b;
    let h = if h2.is_normal() {
        sqrt(h2)
    } else {
        hypot(a, b)
    };
    Some((a / h, b / h, h))
}
