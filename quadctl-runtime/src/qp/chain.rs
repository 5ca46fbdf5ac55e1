//! The dual active-set method for rows that bound the moves and their running sums (the
//! MPC's Δu and u bounds), with the active set's linear algebra read off its structure.
//!
//! # Structure
//!
//! The moves of one input form a *chain*: `x_c, x_{c+s}, x_{c+2s}, …` for the stride `s` of
//! the running-sum rows (`s = N` when there are none: every move its own chain). Write `σ_k`
//! for the running sum of the chain up to move `k`; before the first move the sum is 0, the
//! *origin*. A unit row bounds a move `x_k = σ_k − σ_{k−s}`: an *edge* between two
//! consecutive sums. A running-sum row bounds a sum `σ_k`: a *node*. An active set is a set of
//! fixed edges and fixed nodes. Sums joined by fixed edges form *runs*, which move together;
//! a run is *anchored* when a fixed edge ties it to the origin or it holds a fixed node, and
//! *free* otherwise. Then:
//! - the active normals are linearly independent exactly when no run holds two anchors: a
//!   structural test, exact, with no tolerance;
//! - the directions that keep every active constraint are spanned by one vector per free run
//!   `[first, last]`, `e_first − e_{last+s}` in the moves (the whole run shifted by one);
//! - the multipliers of the active rows for a given gradient follow from differences of it
//!   along each run (the forces on a run's sums add up along a path and telescope): `O(q)`.
//!
//! Each Goldfarb–Idnani step then solves the `p × p` system `K = Zᵀ H Z` of the `p` free
//! runs (few when many bounds are active, as in a saturated take-off) instead of updating an
//! `N × N` factorization by rotations; `H` comes with the data. The Cholesky
//! factor of `K` is kept from step to step and from solve to solve, one column per free run:
//! when the active set changes its runs are formed again (`O(N)`), a column whose run is no
//! longer free with the same direction is deleted by rotations of the rows after it
//! (`O((p − c)²)` for column `c`; forming those rows again would cost `O(p³ − c³)`, and when
//! the runs of a dual step merge in the middle of the factor that is most of the step), and a
//! new free run gets a column appended in `O(p²)`. A fresh start (every move free) takes the
//! factor the data carry ([`super::structure`]).
//!
//! A warm start from the last optimal active set computes the minimum on that set and its
//! multipliers directly (a point on the set, its gradient, one reduced solve, the differences)
//! and drops the most negative multiplier's row, then takes the minimum again, until no
//! multiplier is negative. Before its first drop, once, a bound that a chain's first move
//! breaks at that minimum joins the set instead: as the saturated moves' switch reaches the
//! present, the rows the drops would free otherwise come back as steps once that bound is
//! added. Any such start is a valid one. It needs no
//! unconstrained minimum. Three things carry over from the last solve: the
//! runs and the reduced factor while the active set is unchanged; the free runs' place, so the
//! new point differs from the last one only where bounds moved; and `H` times that last
//! point, so the gradient costs one column of `H` per move that changed (a full product every
//! [`PRODUCT_REFRESH`] updates, and whenever more than a quarter of the moves changed).

use super::{
    row_of, running_sums, shift_left, side_violation, Entry, QpStatus, Side, Ws, NOISE_TOL,
};
use crate::real::{tol, Real};
use core::num::NonZeroUsize;

/// An index into the workspace (a move, a run, a row, a free run's column), in 16 bits: a
/// workspace serves at most [`MAX_MOVES`] moves and twice as many rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct Ix(u16);

/// The most moves a workspace serves (its rows, `2 · MAX_MOVES`, fit an [`Ix`]).
pub(crate) const MAX_MOVES: usize = (u16::MAX as usize) / 2;

impl Ix {
    /// Index 0.
    pub(crate) const ZERO: Ix = Ix(0);

    /// Index `i` (saturated at the largest: the sizes are checked up front, see
    /// [`MAX_MOVES`]).
    #[inline]
    pub(crate) fn of(i: usize) -> Ix {
        Ix(u16::try_from(i).unwrap_or(u16::MAX))
    }

    /// The index.
    #[inline]
    pub(crate) fn get(self) -> usize {
        usize::from(self.0)
    }
}

/// One move's place in the structure of the active set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Col {
    /// The bound on the move (its edge) is active.
    edge: bool,
    /// The bound on the running sum that ends at the move (its node) is active.
    node: bool,
    /// The run its sum belongs to.
    run: Ix,
}

/// A column with nothing active.
pub(crate) const COL: Col = Col {
    edge: false,
    node: false,
    run: Ix::ZERO,
};

/// What fixes a run's sums.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Anchor {
    /// Nothing: the run can shift.
    Free,
    /// A fixed edge from the origin to its first sum.
    Origin,
    /// The fixed node at this column.
    Node(Ix),
}

/// Consecutive sums of one chain joined by fixed edges.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Run {
    first: Ix,
    last: Ix,
    anchor: Anchor,
    /// Its column among the free runs (`None` when anchored, or not yet given one).
    free: Option<Ix>,
}

/// An empty run.
pub(crate) const RUN: Run = Run {
    first: Ix::ZERO,
    last: Ix::ZERO,
    anchor: Anchor::Free,
    free: None,
};

/// The direction of a free run in the moves: `+1` at `plus`, `−1` at `minus` (`None`: the
/// run ends the chain).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Dir {
    plus: Ix,
    minus: Option<Ix>,
}

/// A direction not yet given to a column.
pub(crate) const DIR: Dir = Dir {
    plus: Ix::ZERO,
    minus: None,
};

/// The chains of `n` moves with stride `s`, and which rows bound them.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Chains {
    /// Moves.
    pub(crate) n: usize,
    /// The stride of the chains (`n` when no running sum is bounded: every move its own).
    s: NonZeroUsize,
    /// Rows `0..n` bound the moves.
    pub(crate) du: bool,
    /// The next `n` rows bound the running sums.
    u: bool,
}

impl Chains {
    /// The chains of `n` moves of `inputs` inputs, with the rows `du`, `u` (see
    /// [`super::BoundedMoves`]).
    pub(crate) fn new(n: usize, inputs: usize, du: bool, u: bool) -> Self {
        let s = if u && inputs > 0 && inputs < n {
            inputs
        } else {
            n
        };
        let s = NonZeroUsize::new(s).unwrap_or(NonZeroUsize::MIN);
        Chains { n, s, du, u }
    }

    /// Constraint rows.
    #[inline]
    pub(crate) fn rows(self) -> usize {
        self.n * (usize::from(self.du) + usize::from(self.u))
    }

    /// What row `row` bounds: a move, or a running sum (a chain's first running sum is its
    /// first move, an edge); `None` past the rows.
    #[inline]
    pub(crate) fn role(self, row: usize) -> Option<Role> {
        let k = match (self.du, row.checked_sub(self.n)) {
            (true, None) => return Some(Role::Edge(row)),
            (true, Some(k)) => k,
            (false, _) => row,
        };
        if !self.u || k >= self.n {
            None
        } else if k < self.s.get() {
            Some(Role::Edge(k))
        } else {
            Some(Role::Node(k))
        }
    }

    /// The value of the row of role `role` at `x`, summed along its chain in column order
    /// (as [`running_sums`]).
    fn value<F: Real>(self, role: Role, x: &[F]) -> F {
        match role {
            Role::Edge(c) => at(x, c),
            Role::Node(c) => {
                let mut ax = F::ZERO;
                let mut j = Some(c % self.s);
                while let Some(k) = j.filter(|&k| k <= c) {
                    ax += at(x, k);
                    j = self.next(k);
                }
                ax
            }
        }
    }

    /// The move before `j` on its chain (`None`: `j` follows the origin).
    #[inline]
    fn prev(self, j: usize) -> Option<usize> {
        j.checked_sub(self.s.get())
    }

    /// The move after `j` on its chain.
    #[inline]
    fn next(self, j: usize) -> Option<usize> {
        j.checked_add(self.s.get()).filter(|&k| k < self.n)
    }
}

/// What a row bounds.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Role {
    /// The move at this column.
    Edge(usize),
    /// The running sum ending at this column.
    Node(usize),
}

#[inline]
fn at<F: Real>(v: &[F], i: usize) -> F {
    v.get(i).copied().unwrap_or(F::ZERO)
}

#[inline]
fn put<F: Real>(v: &mut [F], i: usize, value: F) {
    if let Some(slot) = v.get_mut(i) {
        *slot = value;
    }
}

/// Where row `i` of a lower triangle packed by rows starts (`tri(n)` entries hold `n` rows).
#[inline]
pub(super) const fn tri(i: usize) -> usize {
    i * (i + 1) / 2
}

/// The directions with every move free, the latest move first (as [`sync`] appends them).
pub(super) fn start_dirs(dirs: &mut [Dir], ch: Chains) {
    for (k, d) in dirs.iter_mut().enumerate().take(ch.n) {
        let j = Ix::of(ch.n - 1 - k);
        *d = dir_of(ch, j, j);
    }
}

/// The runs of the active set `act[..q]` into `ws.cols`, `ws.runs` (a run is stored at the
/// index of its first move; every run's `free` unset: [`sync`] sets it); `None` when the set
/// is not independent.
fn rebuild<F: Real>(ws: &mut Ws<'_, F>, ch: Chains) -> Option<()> {
    ws.cols.fill(COL);
    for e in ws.act.iter().take(ws.meta.q) {
        let col = match ch.role(e.row.get())? {
            Role::Edge(c) => &mut ws.cols.get_mut(c)?.edge,
            Role::Node(c) => &mut ws.cols.get_mut(c)?.node,
        };
        if *col {
            return None;
        }
        *col = true;
    }
    for j in 0..ch.n {
        let col = *ws.cols.get(j)?;
        let run = match (col.edge, ch.prev(j)) {
            (true, Some(p)) => {
                let r = ws.cols.get(p)?.run;
                ws.runs.get_mut(r.get())?.last = Ix::of(j);
                r
            }
            (linked, _) => {
                *ws.runs.get_mut(j)? = Run {
                    first: Ix::of(j),
                    last: Ix::of(j),
                    anchor: if linked { Anchor::Origin } else { Anchor::Free },
                    free: None,
                };
                Ix::of(j)
            }
        };
        ws.cols.get_mut(j)?.run = run;
        if col.node {
            let r = ws.runs.get_mut(run.get())?;
            if r.anchor != Anchor::Free {
                return None;
            }
            r.anchor = Anchor::Node(Ix::of(j));
        }
    }
    Some(())
}

/// The runs and the reduced factor of the active set: as kept since the set last changed,
/// or formed again ([`rebuild`], [`sync`]). The number of free runs, or `None` as those give
/// it.
fn structure<F: Real>(ws: &mut Ws<'_, F>, ch: Chains) -> Option<usize> {
    if let Some(free) = ws.meta.built {
        return Some(free);
    }
    let free = rebuild(ws, ch).and_then(|()| sync(ws, ch));
    ws.meta.built = free;
    free
}

/// The direction of a free run from `first` to `last`.
#[inline]
fn dir_of(ch: Chains, first: Ix, last: Ix) -> Dir {
    Dir {
        plus: first,
        minus: ch.next(last.get()).map(Ix::of),
    }
}

/// Bring the reduced factor (columns `ws.dirs[..meta.reduced]`, `K = L Lᵀ` in `ws.r`) to
/// the free runs of the last [`rebuild`]: the columns whose run is gone are deleted in column
/// order ([`delete_column`]; a deletion moves the later ones down), the new free runs appended
/// ([`append_fresh`]), and each free run's `free` becomes its column. The number of columns
/// `p`, or `None` when `K` is not numerically positive definite.
fn sync<F: Real>(ws: &mut Ws<'_, F>, ch: Chains) -> Option<usize> {
    let (mut p, mut intact, mut size) = (0, None, ws.meta.reduced.min(ch.n));
    for k in 0..ws.meta.reduced.min(ch.n) {
        let d = *ws.dirs.get(k)?;
        let run = ws.cols.get(d.plus.get()).and_then(|c| {
            let r = ws.runs.get_mut(c.run.get())?;
            let same = r.anchor == Anchor::Free
                && r.first == d.plus
                && r.free.is_none()
                && dir_of(ch, r.first, r.last).minus == d.minus;
            same.then_some(r)
        });
        if let Some(r) = run {
            r.free = Some(Ix::of(p));
            *ws.dirs.get_mut(p)? = d;
            p += 1;
        } else if intact.is_none() {
            // Deleted by rotations; when they fail, the rows from it on are formed again.
            match delete_column(ws.r, p, size) {
                Some(()) => size -= 1,
                None => intact = Some(p),
            }
        }
    }
    append_fresh(ws, p, intact.unwrap_or(p))
}

/// Delete column `c` of the reduced factor of `size` columns: row `c` of `L` goes, and the
/// rows after it (each one entry past its diagonal) are made triangular again by rotations of
/// neighbouring columns, `O((size − c)²)` where forming them again costs `O(size³ − c³)`.
/// `None` when a rotated pivot is not positive.
fn delete_column<F: Real>(r: &mut [F], c: usize, size: usize) -> Option<()> {
    let r = r.get_mut(..tri(size))?;
    for j in c..size.saturating_sub(1) {
        // The rotation of columns j, j + 1 that zeroes row j + 1's pivot `1/β` (stored as β),
        // to ρ = √(a² + 1/β²) in column j: sin = 1/(βρ), cos = a·sin·β, 1/ρ = β·sin.
        let (a, beta) = (at(r, tri(j + 1) + j), at(r, tri(j + 1) + j + 1));
        let sn = F::ONE / Real::sqrt(F::ONE + a * beta * (a * beta));
        let (cs, inv_rho) = (a * beta * sn, beta * sn);
        if !(inv_rho > F::ZERO && inv_rho.is_finite() && cs.is_finite()) {
            return None;
        }
        put(r, tri(j + 1) + j, inv_rho);
        for k in j + 2..size {
            if let Some([x, y]) = r.get_mut(tri(k) + j..tri(k) + j + 2) {
                (*x, *y) = (cs * *x + sn * *y, cs * *y - sn * *x);
            }
        }
    }
    // Row k moves to row k − 1, without its last entry (now zero).
    for k in c + 1..size {
        let (to, from) = r.split_at_mut_checked(tri(k))?;
        super::copy(to.get_mut(tri(k - 1)..)?, from);
    }
    Some(())
}

/// Append the free runs with no column after the kept columns `dirs[..start]`, in reverse
/// chain order (the early moves, which the bounds tend to fix first, end up in the last
/// columns, whose deletion leaves the fewest rows to rotate), and form the factor's rows
/// from `rows` on (the kept columns before `rows` have the rows they had). The number of
/// columns, or `None` when `K` is not numerically positive definite.
fn append_fresh<F: Real>(ws: &mut Ws<'_, F>, start: usize, rows: usize) -> Option<usize> {
    let ch = ws.ch;
    let mut p = start;
    for j in (0..ch.n).rev() {
        if ws.cols.get(j).is_none_or(|c| c.run.get() != j) {
            continue;
        }
        let r = ws.runs.get_mut(j)?;
        if r.anchor == Anchor::Free && r.free.is_none() {
            r.free = Some(Ix::of(p));
            *ws.dirs.get_mut(p)? = dir_of(ch, r.first, r.last);
            p += 1;
        }
    }
    append_columns(ws, rows, p)
}

/// Append the columns `start..p` (their directions in `ws.dirs`) to the reduced factor of
/// `dirs[..start]`, or factor all `p` afresh when rounding in the updates leaves a pivot
/// that is not positive. `p`, or `None` when `K` is not numerically positive definite.
fn append_columns<F: Real>(ws: &mut Ws<'_, F>, start: usize, p: usize) -> Option<usize> {
    let n = ws.ch.n;
    ws.meta.reduced = p;
    ws.meta.fresh = start;
    for k in start..p {
        if append_column(ws.h, ws.r, ws.dirs, n, k).is_none() {
            ws.meta.reduced = 0;
            if !factor(ws.h, ws.dirs, ws.r, n, p) {
                return None;
            }
            ws.meta.reduced = p;
            return Some(p);
        }
    }
    Some(p)
}

/// `zᵀ H z_v` for the direction `z = e_plus − e_minus` (`H`'s rows `plus`, `minus` given
/// as `hp`, `hm`) and the direction `dv`.
#[inline]
fn k_entry<F: Real>(hp: &[F], hm: &[F], dv: Dir) -> F {
    let at_both = |c: Option<Ix>| {
        c.map_or(F::ZERO, |c| {
            hp.get(c.get()).copied().unwrap_or(F::ZERO)
                - hm.get(c.get()).copied().unwrap_or(F::ZERO)
        })
    };
    at_both(Some(dv.plus)) - at_both(dv.minus)
}

/// Append column `k` (direction `dirs[k]`) to the factor of `K` over `dirs[..k]` (`L` in
/// the lower triangle of `r`, `n` columns, as [`factor`] leaves it): row `k` of `L` from
/// `L l = Zᵀ H z_k`; `None` when the new pivot is not positive.
fn append_column<F: Real>(h: &[F], r: &mut [F], dirs: &[Dir], n: usize, k: usize) -> Option<()> {
    let dk = *dirs.get(k)?;
    // H's rows at the ends of the direction (empty where it has none).
    let row = |c: Option<Ix>| c.and_then(|c| row_of(h, n, c.get())).unwrap_or(&[]);
    let (hp, hm) = (row(Some(dk.plus)), row(dk.minus));
    let (mut above, below) = r.split_at_mut_checked(tri(k))?;
    let (diag, head) = below.get_mut(..=k)?.split_last_mut()?;
    for (j, &dv) in dirs.iter().enumerate().take(k) {
        // Row j of L (j + 1 entries), then the rows after it.
        let (lj, rest) = core::mem::take(&mut above).split_at_mut_checked(j + 1)?;
        above = rest;
        let ((&inv_jj, lt), (solved, tail)) = (lj.split_last()?, head.split_at_mut_checked(j)?);
        *tail.first_mut()? = (k_entry(hp, hm, dv) - super::dot_slice(lt, solved)) * inv_jj;
    }
    let pivot = k_entry(hp, hm, dk) - super::dot_slice(head, head);
    *diag = F::ONE / Real::sqrt(pivot);
    (pivot > F::ZERO && pivot.is_finite()).then_some(())
}

/// The run of column `c`.
#[inline]
fn run_of(cols: &[Col], runs: &[Run], c: usize) -> Run {
    cols.get(c)
        .and_then(|col| runs.get(col.run.get()))
        .copied()
        .unwrap_or(RUN)
}

/// `K = Zᵀ H Z` over the directions `dirs[..p]` for `H` = `h` (`n × n`), Cholesky-factored
/// column by column (`K = L Lᵀ`, `L` packed by rows into `r` with `1/L_ii` on its diagonal);
/// `false` when `K` is not numerically positive definite.
pub(super) fn factor<F: Real>(h: &[F], dirs: &[Dir], r: &mut [F], n: usize, p: usize) -> bool {
    (0..p).all(|k| append_column(h, r, dirs, n, k).is_some())
}

/// `b ← K⁻¹ b` for `K = L Lᵀ`, `L` packed by rows in `r` as [`factor`] leaves it (`b = d[..p]`,
/// zero before entry `from`; `None` when `r` or `d` is shorter than `p` needs).
fn solve_packed<F: Real>(r: &[F], d: &mut [F], p: usize, from: usize) -> Option<()> {
    let (d, mut rows) = (d.get_mut(..p)?, r.get(tri(from)..tri(p))?);
    // L y = b: entries before `from` stay 0.
    for i in from..p {
        let (row, after) = rows.split_at_checked(i + 1)?;
        let (solved, rest) = d.split_at_mut_checked(i)?;
        rows = after;
        let ((&inv_ii, li), di) = (row.split_last()?, rest.first_mut()?);
        let (li, solved) = (li.get(from..)?, solved.get(from..)?);
        *di = (*di - super::dot_slice(li, solved)) * inv_ii;
    }
    // Lᵀ x = y, by columns of Lᵀ (rows of L, contiguous).
    let mut rows = r.get(..tri(p))?;
    for i in (0..p).rev() {
        let (before, row) = rows.split_at_checked(tri(i))?;
        let (head, rest) = d.split_at_mut_checked(i)?;
        rows = before;
        let ((&inv_ii, li), di) = (row.split_last()?, rest.first_mut()?);
        *di *= inv_ii;
        let xi = *di;
        for (h, l) in head.iter_mut().zip(li) {
            *h -= *l * xi;
        }
    }
    Some(())
}

/// `v −= H z` over the nonzero entries of `z` (`H` symmetric, `n × n`: its rows for its
/// columns).
fn sub_product<F: Real>(v: &mut [F], h: &[F], n: usize, z: &[F]) {
    for (&zc, hc) in z
        .iter()
        .zip(super::rows_of(h, n))
        .filter(|(&zc, _)| zc != F::ZERO)
    {
        for (vi, c) in v.iter_mut().zip(hc) {
            *vi -= zc * *c;
        }
    }
}

/// `z += Z w` for the directions `dirs[..p]` and the weights `w[..p]`.
fn direction_sum<F: Real>(dirs: &[Dir], p: usize, w: &[F], z: &mut [F]) {
    for (d, &wk) in dirs.iter().zip(w).take(p) {
        if let Some(slot) = z.get_mut(d.plus.get()) {
            *slot += wk;
        }
        if let Some(slot) = d.minus.and_then(|m| z.get_mut(m.get())) {
            *slot -= wk;
        }
    }
}

/// The one-sided normal's sign and bound (`nᵀx ≥ b`) of side `side` of a row.
fn one_sided<F: Real>(side: Side, lower: F, upper: F) -> (F, F) {
    match side {
        Side::Lower => (F::ONE, lower),
        Side::Upper => (-F::ONE, -upper),
    }
}

/// `v += sign · a` for the row of role `role` (a unit vector or a running sum's ones).
fn add_normal<F: Real>(v: &mut [F], ch: Chains, role: Role, sign: F) {
    match role {
        Role::Edge(c) => {
            if let Some(slot) = v.get_mut(c) {
                *slot += sign;
            }
        }
        Role::Node(c) => {
            let mut j = Some(c);
            while let Some(k) = j {
                if let Some(slot) = v.get_mut(k) {
                    *slot += sign;
                }
                j = ch.prev(k);
            }
        }
    }
}

/// The coefficients `r` (into `ws.rv[..q]`, active-list order) with `Σ r_i n_i = v` over the
/// active one-sided normals, for `v` in `ws.nv`. `v` must lie in their span, as the gradient
/// at a minimum on the active set does.
///
/// Written over the running-sum rows, `v = Σ_j f_j c_j` with the forces `f_j = v_j − v_{j+s}`
/// (`v` is 0 past the chain's end); a fixed edge carries the forces on the sums after it in
/// its run, and the anchor of a run all of them. Those sums of forces telescope: over a run's
/// sums from `j` to its last they are `v_j − v_e`, `e` the move after the run.
fn flows<F: Real>(ws: &mut Ws<'_, F>, ch: Chains) {
    let q = ws.meta.q;
    let v = &*ws.nv;
    let end = |run: &Run| ch.next(run.last.get()).map_or(F::ZERO, |e| at(v, e));
    for (e, r) in ws.act.iter().zip(ws.rv.iter_mut()).take(q) {
        let value = match ch.role(e.row.get()) {
            Some(Role::Edge(c)) => {
                let run = run_of(ws.cols, ws.runs, c);
                match run.anchor {
                    // Before its node, an edge carries what the node does not.
                    Anchor::Node(m) if c <= m.get() => at(v, c) - at(v, run.first.get()),
                    _ => at(v, c) - end(&run),
                }
            }
            Some(Role::Node(c)) => {
                let run = run_of(ws.cols, ws.runs, c);
                at(v, run.first.get()) - end(&run)
            }
            None => F::ZERO,
        };
        *r = if e.side == Side::Lower { value } else { -value };
    }
}

/// Append `p` to the active list with multiplier `u_p` (`None`: no room, or no such row; the
/// sizes checked up front rule both out).
fn push<F: Real>(ws: &mut Ws<'_, F>, p: Entry, u_p: F) -> Option<()> {
    let q = ws.meta.q;
    (*ws.u.get_mut(q)?, *ws.act.get_mut(q)?) = (u_p, p);
    *ws.state.get_mut(p.row.get())? = Some(p.side);
    (ws.meta.q, ws.meta.built) = (q + 1, None);
    Some(())
}

/// Drop the active constraint at list position `k` (`None`: no such position).
fn pop<F: Real>(ws: &mut Ws<'_, F>, k: usize) -> Option<()> {
    let q = ws.meta.q;
    let e = *ws.act.get(k).filter(|_| k < q)?;
    *ws.state.get_mut(e.row.get())? = None;
    shift_left(ws.act.get_mut(k..q)?);
    shift_left(ws.u.get_mut(k..q)?);
    (ws.meta.q, ws.meta.built) = (q - 1, None);
    Some(())
}

/// Goldfarb–Idnani steps for one violated constraint `p` until it is active; else the status
/// that stopped them (the iteration cap, infeasible constraints, or a breakdown).
#[allow(clippy::too_many_arguments)]
fn add<F: Real>(
    ch: Chains,
    p: Entry,
    lower: &[F],
    upper: &[F],
    max_iterations: usize,
    ws: &mut Ws<'_, F>,
    x: &mut [F],
    iterations: &mut usize,
) -> Result<(), QpStatus> {
    let n = ch.n;
    let (Some(&lo), Some(&up), Some(role)) = (
        lower.get(p.row.get()),
        upper.get(p.row.get()),
        ch.role(p.row.get()),
    ) else {
        return Err(QpStatus::Breakdown);
    };
    let (sign, b) = one_sided(p.side, lo, up);
    let mut u_p = F::ZERO;
    loop {
        if *iterations >= max_iterations {
            return Err(QpStatus::IterationLimit);
        }
        let Some(free) = structure(ws, ch) else {
            return Err(QpStatus::Breakdown);
        };
        // Zᵀn: at most two entries (the free runs the row's edge or node touches).
        let mut zn: [(Option<Ix>, F); 2] = [(None, F::ZERO); 2];
        match role {
            Role::Edge(c) => {
                let here = run_of(ws.cols, ws.runs, c);
                if here.first.get() == c {
                    zn[0] = (here.free, sign);
                }
                if let Some(pc) = ch.prev(c) {
                    let before = run_of(ws.cols, ws.runs, pc);
                    if ch.next(before.last.get()) == Some(c) {
                        zn[1] = (before.free, -sign);
                    }
                }
            }
            Role::Node(c) => {
                let here = run_of(ws.cols, ws.runs, c);
                zn[0] = (here.free, sign);
            }
        }
        let dependent = zn.iter().all(|&(k, _)| k.is_none());
        ws.z.fill(F::ZERO);
        ws.nv.fill(F::ZERO);
        let mut zeta = F::ZERO;
        if !dependent {
            ws.d.fill(F::ZERO);
            for &(k, v) in &zn {
                if let Some(slot) = k.and_then(|k| ws.d.get_mut(k.get())) {
                    *slot += v;
                }
            }
            let from = zn.iter().filter_map(|&(k, _)| k).min().map_or(0, Ix::get);
            solve_packed(ws.r, ws.d, free, from);
            zeta = zn
                .iter()
                .filter_map(|&(k, v)| Some(v * at(ws.d, k?.get())))
                .fold(-F::ZERO, |a, b| a + b);
            if zeta <= F::ZERO || !zeta.is_finite() {
                return Err(QpStatus::Breakdown);
            }
            // z = Z w; nv = −H z, over the nonzero entries of z (H symmetric: rows for
            // columns).
            direction_sum(ws.dirs, free, ws.d, ws.z);
            sub_product(ws.nv, ws.h, n, ws.z);
        }
        // nv = n − H z: what the active normals must make up, Σ r_i n_i.
        add_normal(ws.nv, ch, role, sign);
        flows(ws, ch);
        let q = ws.meta.q;
        let r_noise = tol::<F>(NOISE_TOL) * super::max_abs(ws.rv.iter().take(q));
        // The smallest u_k / r_k over r_k > 0, compared as products (one division).
        let mut drop_at: Option<(usize, F, F)> = None;
        for (k, (&uk, &rk)) in ws.u.iter().zip(ws.rv.iter()).take(q).enumerate() {
            if rk > r_noise && drop_at.is_none_or(|(_, ub, rb)| uk * rb < ub * rk) {
                drop_at = Some((k, uk, rk));
            }
        }
        let t1 = drop_at.map_or(F::INFINITY, |(_, u, r)| u / r);
        let t2 = if dependent {
            F::INFINITY
        } else {
            (b - sign * ch.value(role, x)).max(F::ZERO) / zeta
        };
        if t1 == F::INFINITY && t2 == F::INFINITY {
            return Err(QpStatus::Infeasible);
        }
        *iterations += 1;
        let t = t1.min(t2);
        super::take_step(ws, x, t, q, dependent);
        u_p += t;
        if t2 <= t1 {
            push(ws, p, u_p);
            return Ok(());
        }
        let (k, _, _) = drop_at.ok_or(QpStatus::Infeasible)?;
        pop(ws, k);
    }
}

/// Warm start from the remembered optimal active set, `x = x₀` on entry: `x` becomes the
/// minimum on the set and `ws.u` its multipliers, after dropping the constraints whose bound
/// is gone and then, until none is negative, the most negative multiplier's row
/// ([`drop_most_negative`]); when `warm` (the set is the last solve's, not a cold start's
/// guess), a first move's broken bound is added before the first drop ([`first_past`]).
/// `false` when that fails. On entry `ws.state` holds the set's sides (as `push` and `pop`
/// keep it).
fn restart<F: Real>(
    ch: Chains,
    g: &[F],
    lower: &[F],
    upper: &[F],
    ws: &mut Ws<'_, F>,
    x: &mut [F],
    mut warm: bool,
) -> bool {
    let n = ch.n;
    // The running sums of the last point place the free runs where they were (any place
    // would do; this one leaves the kept product unchanged there), or x₀'s.
    let from: &[F] = if ws.meta.product_age.is_some() {
        ws.point
    } else {
        x
    };
    running_sums(from, ch.s.get(), ws.sums, ws.sums_abs);
    // The rows whose bound is gone leave the set.
    while let Some(k) = ws.act.iter().take(ws.meta.q).position(|e| {
        let (lo, up) = (at(lower, e.row.get()), at(upper, e.row.get()));
        !one_sided(e.side, lo, up).1.is_finite()
    }) {
        pop(ws, k);
    }
    let mut placed = false;
    loop {
        let q = ws.meta.q;
        let Some(free) = structure(ws, ch) else {
            return false;
        };
        // The point and its gradient once; after a drop the point still meets the rows left
        // (the dropped ones only free more runs) and the minimum is taken again from it,
        // along the runs the drop freed: it is already the minimum along the columns kept.
        let from = if placed {
            ws.meta.fresh
        } else {
            if place(ch, lower, upper, ws).is_none() {
                return false;
            }
            gradient_at(ws, n, g);
            placed = true;
            0
        };
        minimize_free(ws, n, free, from);
        flows(ws, ch);
        // A negative multiplier: the most negative one leaves the set.
        let (mut finite, mut negative) = (true, false);
        for (u, r) in ws.u.iter_mut().zip(ws.rv.iter()).take(q) {
            *u = *r;
            finite &= r.is_finite();
            negative |= *r < F::ZERO;
        }
        if !finite {
            return false;
        }
        if negative {
            // A first move past its bound joins the set before any row leaves it (once).
            if let Some(e) = first_past(lower, upper, ws, warm) {
                push(ws, e, F::ZERO);
                (warm, placed) = (false, false);
            } else {
                drop_most_negative(ws);
            }
            continue;
        }
        // (A NaN difference is not taken: the finiteness of x is checked below.)
        let mut step: F = F::ZERO;
        for (xi, vi) in x.iter_mut().zip(ws.sums_abs.iter()) {
            let d = Real::fabs(*vi - *xi);
            if d > step {
                step = d;
            }
            *xi = *vi;
        }
        ws.meta.path = step;
        return x.iter().all(|v| v.is_finite());
    }
}

/// The most violated side of a bound on a chain's first move at the point in `ws.sums_abs`
/// (none unless `warm` and the running sums are bounded: without them every move is a chain
/// of its own), among the moves whose run has no anchor (so their edge is free and adding it
/// keeps the set independent).
fn first_past<F: Real>(lower: &[F], upper: &[F], ws: &Ws<'_, F>, warm: bool) -> Option<Entry> {
    let (ch, mut best) = (ws.ch, None);
    // Move c's bounds: row c and, with both blocks, row n + c (its running sum's; past the
    // rows otherwise, so not scanned).
    let moves = (0..ch.s.get()).filter(|_| warm && ch.u);
    for (row, c) in moves.flat_map(|c| [(c, c), (c + ch.n, c)]) {
        let free = run_of(ws.cols, ws.runs, c).anchor == Anchor::Free;
        let rows = lower.iter().zip(upper).zip(ws.state.iter());
        let value = [(row, at(ws.sums_abs, c), F::ZERO, 0)].into_iter();
        let rows = rows.skip(row).take(usize::from(free));
        scan(rows, value, ch.s.get(), F::ZERO, &mut best);
    }
    best.map(|(e, _)| e)
}

/// Drop the active row of the most negative multiplier (in `ws.u`).
fn drop_most_negative<F: Real>(ws: &mut Ws<'_, F>) {
    let mut least: Option<(usize, F)> = None;
    for (k, &u) in ws.u.iter().enumerate().take(ws.meta.q) {
        if u < least.map_or(F::ZERO, |(_, v)| v) {
            least = Some((k, u));
        }
    }
    if let Some((k, _)) = least {
        pop(ws, k);
    }
}

/// A point on the active set of the last [`rebuild`] (every active row at its bound), into
/// `ws.sums_abs` as moves (`ws.nv` holds its running sums, `ws.z` and `ws.rv` scratch); free
/// runs keep the running sums in `ws.sums`. `None` when a row is not structured.
fn place<F: Real>(ch: Chains, lower: &[F], upper: &[F], ws: &mut Ws<'_, F>) -> Option<()> {
    let n = ch.n;
    let q = ws.meta.q;
    // The bounds of the fixed edges (in z) and nodes (in rv), by column (the loop below reads
    // only those columns).
    for e in ws.act.iter().take(q) {
        let value = at(
            if e.side == Side::Lower { lower } else { upper },
            e.row.get(),
        );
        match ch.role(e.row.get()) {
            Some(Role::Edge(c)) => put(ws.z, c, value),
            Some(Role::Node(c)) => put(ws.rv, c, value),
            None => return None,
        }
    }
    // The point, move by move along each chain: a fixed edge's move is its bound; the first
    // move of a run not tied to the origin sets the run's first sum, so that a node-anchored
    // run meets its node's bound and a free run starts at the sum in `sums` there. The
    // running sums of the point go into nv.
    for j in 0..n {
        let before = ch.prev(j).map_or(F::ZERO, |pj| at(ws.nv, pj));
        // A move whose edge is free starts its run (stored at its index).
        let x = if ws.cols.get(j)?.edge {
            at(ws.z, j)
        } else {
            let first_sum = match ws.runs.get(j)?.anchor {
                // The node's bound less the fixed moves after the first one, up to the node.
                Anchor::Node(m) => {
                    let m = m.get();
                    let mut sum = at(ws.rv, m);
                    let mut next = ch.next(j);
                    while let Some(c) = next.filter(|&c| c <= m) {
                        sum -= at(ws.z, c);
                        next = ch.next(c);
                    }
                    sum
                }
                _ => at(ws.sums, j),
            };
            first_sum - before
        };
        put(ws.sums_abs, j, x);
        put(ws.nv, j, before + x);
    }
    Some(())
}

/// Updates of the kept product between two full ones, so that their rounding does not
/// build up.
const PRODUCT_REFRESH: u32 = 16;

/// The gradient `H x + g` at the moves `x` in `ws.sums_abs`, into `ws.nv`.
///
/// `H x` comes from the product kept at the last point (`ws.point`, `ws.product`), updated
/// by the columns of `H` where `x` differs from it, when few do: a warm start places its
/// point where the last one was, but for the runs whose bounds moved. Otherwise, and every
/// [`PRODUCT_REFRESH`] updates, it is formed in full.
fn gradient_at<F: Real>(ws: &mut Ws<'_, F>, n: usize, g: &[F]) {
    let changed = ws
        .sums_abs
        .iter()
        .zip(ws.point.iter())
        .filter(|(x, p)| x != p)
        .count();
    match ws.meta.product_age {
        Some(age) if age < PRODUCT_REFRESH && 4 * changed <= n => {
            for ((x, p), row) in ws
                .sums_abs
                .iter()
                .zip(ws.point.iter_mut())
                .zip(super::rows_of(ws.h, n))
            {
                if *x != *p {
                    // H symmetric: row k for column k.
                    let step = *x - *p;
                    *p = *x;
                    for (h, hk) in ws.product.iter_mut().zip(row) {
                        *h += step * *hk;
                    }
                }
            }
            ws.meta.product_age = Some(age + 1);
        }
        _ => {
            for (h, row) in ws.product.iter_mut().zip(super::rows_of(ws.h, n)) {
                *h = super::dot_slice(row, ws.sums_abs);
            }
            super::copy(ws.point, ws.sums_abs);
            ws.meta.product_age = Some(0);
        }
    }
    for ((v, h), gc) in ws.nv.iter_mut().zip(ws.product.iter()).zip(g) {
        *v = *h + *gc;
    }
}

/// Move `x` (in `ws.sums_abs`, its gradient in `ws.nv`) to the minimum along the `free` free
/// runs, `K w = −Zᵀ(H x + g)`, and update the gradient. `x` is already the minimum along the
/// first `from` (their `Zᵀ(H x + g)` is taken as 0).
fn minimize_free<F: Real>(ws: &mut Ws<'_, F>, n: usize, free: usize, from: usize) {
    // The minimum along the free runs: K w = −Zᵀ(H x + g).
    if free > from {
        if let Some(kept) = ws.d.get_mut(..from) {
            kept.fill(F::ZERO);
        }
        for k in from..free {
            let d = ws.dirs.get(k).copied().unwrap_or(DIR);
            let zg = at(ws.nv, d.plus.get()) - d.minus.map_or(F::ZERO, |c| at(ws.nv, c.get()));
            put(ws.d, k, -zg);
        }
        solve_packed(ws.r, ws.d, free, from);
        // x += Z w, H x + g += H Z w (over the nonzero entries of Z w).
        // (−Z w in z: the product below subtracts.)
        for w in ws.d.iter_mut().take(free) {
            *w = -*w;
        }
        ws.z.fill(F::ZERO);
        direction_sum(ws.dirs, free, ws.d, ws.z);
        for (xc, zc) in ws.sums_abs.iter_mut().zip(ws.z.iter()) {
            *xc -= *zc;
        }
        sub_product(ws.nv, ws.h, n, ws.z);
    }
}

/// The solve after validation, `x = x₀` on entry (unless `reuse`): a warm start from the
/// last optimal active set when `reuse`, else from a guessed one; then the
/// most violated constraint first. [`QpStatus::Breakdown`] when the numbers fail.
#[allow(clippy::too_many_arguments)]
pub(super) fn run<F: Real>(
    lower: &[F],
    upper: &[F],
    g: &[F],
    max_iterations: usize,
    reuse: bool,
    ws: &mut Ws<'_, F>,
    x: &mut [F],
    iterations: &mut usize,
) -> QpStatus {
    let ch = ws.ch;
    ws.meta.path = F::ZERO;
    if !reuse {
        ws.meta.built = None;
        ws.state.fill(None);
        ws.meta.q = seed(ch, lower, upper, ws, x);
        for e in ws.act.iter().take(ws.meta.q) {
            if let Some(st) = ws.state.get_mut(e.row.get()) {
                *st = Some(e.side);
            }
        }
        // The seeded set's factor is formed from its free runs alone; with nothing seeded, a
        // fresh start takes the factor with every move free (no rounding carried over).
        ws.meta.reduced = 0;
        if ws.meta.q == 0 {
            start_dirs(ws.dirs, ch);
            super::copy(ws.r, ws.start);
            ws.meta.reduced = ch.n;
        }
    }
    if (reuse || ws.meta.q > 0) && !restart(ch, g, lower, upper, ws, x, reuse) {
        return QpStatus::Breakdown;
    }
    // Then the most violated constraint first, until none is violated.
    loop {
        let Some(e) = most_violated(lower, upper, ws, x) else {
            return QpStatus::Optimal;
        };
        if let Err(stop) = add(ch, e, lower, upper, max_iterations, ws, x, iterations) {
            return stop;
        }
    }
}

/// A cold start's guess of the active set, from the unconstrained minimum `x`: along each
/// chain, the moves that follow the unconstrained running sums as closely as the bounds let
/// them (each move the one that reaches the unconstrained sum, clipped to its own bound, then
/// its running sum clipped to its bound, as the fallback clips a first move); the bound that
/// clipped a move (its node's when both did) goes into `act`, in row order. The number of rows
/// guessed.
///
/// A move fixes its edge or its node, never both, so no run holds two anchors: the guess is
/// an independent set, and [`restart`] makes it a valid Goldfarb–Idnani start (the minimum on
/// it, rows of negative multiplier dropped). The optimum, unique, is the one a start from
/// nothing finds; a saturated start (a take-off) then needs a few steps where a start from
/// nothing takes one step per active bound and the drops on the way.
fn seed<F: Real>(ch: Chains, lower: &[F], upper: &[F], ws: &mut Ws<'_, F>, x: &[F]) -> usize {
    // Bounds by column: edges' in z (lower) and rv (upper), nodes' in nv and sums.
    ws.z.fill(-F::INFINITY);
    ws.rv.fill(F::INFINITY);
    ws.nv.fill(-F::INFINITY);
    ws.sums.fill(F::INFINITY);
    for (row, (&lo, &up)) in lower.iter().zip(upper).enumerate() {
        let (l, u, c) = match ch.role(row) {
            Some(Role::Edge(c)) => (&mut *ws.z, &mut *ws.rv, c),
            Some(Role::Node(c)) => (&mut *ws.nv, &mut *ws.sums, c),
            None => return 0,
        };
        // Two rows on one edge or node (the running sum of a chain's first move is that
        // move): their bounds intersect.
        put(l, c, at(l, c).max(lo));
        put(u, c, at(u, c).min(up));
    }
    // The unconstrained sums in u, the clipped ones in d, each move's clipping bound in
    // sums_abs: 1, 2 its edge's lower, upper; 3, 4 its node's (0: none). (`u` is scratch
    // until `restart` computes the multipliers.)
    for j in 0..ch.n {
        let before = ch.prev(j).map_or(F::ZERO, |p| at(ws.d, p));
        let mut code = F::ZERO;
        // Every move of the chain pushed as far as its bounds let it, the way the chain's
        // first unconstrained move goes.
        let target = ch.prev(j).map_or(F::ZERO, |p| at(ws.u, p)) + at(x, j);
        put(ws.u, j, target);
        let mut dx = target - before;
        if dx < at(ws.z, j) {
            (dx, code) = (at(ws.z, j), F::from_u32(1));
        } else if dx > at(ws.rv, j) {
            (dx, code) = (at(ws.rv, j), F::from_u32(2));
        }
        let mut sum = before + dx;
        if sum < at(ws.nv, j) {
            (sum, code) = (at(ws.nv, j), F::from_u32(3));
        } else if sum > at(ws.sums, j) {
            (sum, code) = (at(ws.sums, j), F::from_u32(4));
        }
        put(ws.d, j, sum);
        put(ws.sums_abs, j, code);
    }
    let mut q = 0;
    for row in 0..lower.len() {
        let (c, sides) = match ch.role(row) {
            Some(Role::Edge(c)) => (c, [F::from_u32(1), F::from_u32(2)]),
            Some(Role::Node(c)) => (c, [F::from_u32(3), F::from_u32(4)]),
            None => return 0,
        };
        let (code, lo, up) = (at(ws.sums_abs, c), at(lower, row), at(upper, row));
        let bound = if code <= F::from_u32(2) {
            (at(ws.z, c), at(ws.rv, c))
        } else {
            (at(ws.nv, c), at(ws.sums, c))
        };
        // The row whose bound clipped, the first one of its column when two did.
        let side = if code == sides[0] && lo == bound.0 {
            Side::Lower
        } else if code == sides[1] && up == bound.1 {
            Side::Upper
        } else {
            continue;
        };
        let Some(slot) = ws.act.get_mut(q) else {
            return 0;
        };
        let row = Ix::of(row);
        *slot = Entry { row, side };
        put(ws.sums_abs, c, F::ZERO);
        q += 1;
    }
    q
}

/// [`most_violated`] over some rows (`((lower, upper), state)`) and their values (`(row, value,
/// sum of its terms' magnitudes, its move's place on its chain)`) for the stride `s`.
fn scan<'a, F: Real>(
    rows: impl Iterator<Item = ((&'a F, &'a F), &'a Option<Side>)>,
    values: impl Iterator<Item = (usize, F, F, usize)>,
    s: usize,
    path: F,
    best: &mut Option<(Entry, F)>,
) {
    for (((&lo, &up), st), (i, ax, ax_abs, c)) in rows.zip(values) {
        // A violation beyond the tolerance is positive: a row whose sides hold is out at once.
        if st.is_some() || !(lo - ax > F::ZERO || ax - up > F::ZERO) {
            continue;
        }
        let scale = ax_abs + F::from_u32((c / s + 1) as u32) * path;
        for side in [Side::Lower, Side::Upper] {
            let v = side_violation(ax, scale, lo, up, side);
            if let Some(v) = v.filter(|&v| best.is_none_or(|(_, bv)| v > bv)) {
                let row = Ix::of(i);
                *best = Some((Entry { row, side }, v));
            }
        }
    }
}

/// The most violated side (the largest violation beyond its tolerance) among the rows with
/// no active side, if any.
fn most_violated<F: Real>(lower: &[F], upper: &[F], ws: &mut Ws<'_, F>, x: &[F]) -> Option<Entry> {
    let (ch, path) = (ws.ch, ws.meta.path);
    running_sums(x, ch.s.get(), ws.sums, ws.sums_abs);
    let mut best = None;
    // Each row's value, the sum of its terms' magnitudes and its move's place on its chain
    // (its terms are that plus one): the moves' rows, then the running sums' (a chain's first
    // running sum is its first move; without those rows the second scan has none). Two scans,
    // not one over the chained rows: the chain's test on every row costs more than the scan.
    let du = if ch.du { ch.n } else { 0 };
    let rows = lower.iter().zip(upper).zip(ws.state.iter());
    let moves = x.iter().take(du).enumerate();
    let moves = moves.map(|(i, &v)| (i, v, v.fabs(), 0));
    scan(rows.clone(), moves, ch.s.get(), path, &mut best);
    let sums = ws.sums.iter().zip(ws.sums_abs.iter()).enumerate();
    let sums = sums.map(|(c, (&v, &a))| (du + c, v, a, c));
    scan(rows.skip(du), sums, ch.s.get(), path, &mut best);
    best.map(|(e, _)| e)
}

#[cfg(test)]
pub(crate) mod tests {
    extern crate std;
    use super::super::{solve, structure, BoundedMoves, QpStatus, QpWorkspace};
    use std::boxed::Box;

    /// An MPC-shaped QP of `N` moves of `inputs` inputs, for a dense `H`: bounds on the
    /// moves and on their running sums (`M = 2N` rows), as the code generator emits it.
    pub(in crate::qp) fn mpc_qp<const N: usize>(
        inputs: usize,
    ) -> &'static BoundedMoves<'static, N> {
        let mut h = [[0.0; N]; N];
        for (i, row) in h.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = 1.0 / (1.0 + i.abs_diff(j) as f64) + if i == j { 0.5 } else { 0.0 };
            }
        }
        leak(h, inputs)
    }

    /// The `'static` bounded-moves data of `H` (both row blocks), with the start factor from
    /// [`structure`].
    pub(in crate::qp) fn leak<const N: usize>(
        h: [[f64; N]; N],
        inputs: usize,
    ) -> &'static BoundedMoves<'static, N> {
        let start = structure(h.as_flattened(), N, inputs, true, true).expect("positive definite");
        Box::leak(Box::new(BoundedMoves {
            h: Box::leak(Box::new(h)),
            inverse: Box::leak(Box::new(inverse_of(&h))),
            start: Box::leak(start.into_boxed_slice()),
            inputs,
            du: true,
            u: true,
        }))
    }

    /// `H⁻¹` of a symmetric positive definite `H` (Cholesky, then symmetrised), as the code
    /// generator emits it.
    pub(crate) fn inverse_of<const N: usize>(h: &[[f64; N]; N]) -> [[f64; N]; N] {
        let m = nalgebra::DMatrix::from_fn(N, N, |r, c| h[r][c]);
        let inv = m.cholesky().expect("positive definite").inverse();
        core::array::from_fn(|r| core::array::from_fn(|c| 0.5 * (inv[(r, c)] + inv[(c, r)])))
    }

    /// A reset workspace solves a sequence of MPC QPs bit for bit as a new one does: nothing
    /// kept from before the reset (active set, runs, the product with `H`) reaches the bits.
    #[test]
    fn a_reset_workspace_solves_as_a_new_one() {
        const N: usize = 12;
        const M: usize = 24;
        const L: usize = 78;
        let data = mpc_qp::<N>(1);
        let run = |ws: &mut QpWorkspace<N, M, L>, from: u32| -> [u64; N * 40] {
            let mut bits = [0; N * 40];
            for s in 0..40 {
                let t = f64::from(from + s) * 0.37;
                let g: [f64; N] = core::array::from_fn(|i| 3.0 * (t + i as f64).sin());
                let lower: [f64; M] = core::array::from_fn(|i| if i < N { -0.4 } else { -1.0 });
                let upper: [f64; M] = core::array::from_fn(|i| if i < N { 0.3 } else { 0.8 });
                let mut x = [0.0; N];
                let out = solve(data, &g, &lower, &upper, 10 * M, ws, &mut x);
                assert_eq!(out.status, QpStatus::Optimal, "{s}: {out:?}");
                for (b, v) in bits[N * s as usize..].iter_mut().zip(x) {
                    *b = v.to_bits();
                }
            }
            bits
        };
        let mut used = QpWorkspace::<N, M, L>::new();
        run(&mut used, 100);
        used.reset();
        let mut new = QpWorkspace::<N, M, L>::new();
        assert_eq!(run(&mut used, 0), run(&mut new, 0));
    }

    /// Deleting a column by rotations gives the factor that forming it afresh without that
    /// column gives (the Cholesky factor with a positive diagonal is unique), for every column,
    /// on single moves and on runs of several.
    #[test]
    fn a_column_deleted_by_rotations_is_the_factor_formed_without_it() {
        const N: usize = 12;
        let data = mpc_qp::<N>(1);
        let h = data.h.as_flattened();
        let ch = super::Chains::new(N, 1, true, true);
        // Every move free, then runs of two and three moves.
        let mut singles = [super::DIR; N];
        super::start_dirs(&mut singles, ch);
        let runs: std::vec::Vec<super::Dir> = [(0, 1), (2, 4), (5, 5), (6, 8), (9, 11)]
            .iter()
            .map(|&(a, b)| super::dir_of(ch, super::Ix::of(a), super::Ix::of(b)))
            .collect();
        for dirs in [&singles[..], &runs[..]] {
            let p = dirs.len();
            for c in 0..p {
                let mut r = [0.0; N * (N + 1) / 2];
                assert!(super::factor(h, dirs, &mut r, N, p));
                assert_eq!(super::delete_column(&mut r, c, p), Some(()));
                let kept: std::vec::Vec<super::Dir> =
                    (0..p).filter(|&k| k != c).map(|k| dirs[k]).collect();
                let mut fresh = [0.0; N * (N + 1) / 2];
                assert!(super::factor(h, &kept, &mut fresh, N, p - 1));
                let m = super::tri(p - 1);
                for (k, (a, b)) in r[..m].iter().zip(&fresh[..m]).enumerate() {
                    assert!(
                        (a - b).abs() <= 1e-12 * (1.0 + b.abs()),
                        "c {c}, entry {k}: {a} {b}"
                    );
                }
            }
        }
    }

    #[test]
    fn warm_started_mpc_solves_never_break_down() {
        never_breaks_down::<6, 12, 21>();
        never_breaks_down::<30, 60, 465>();
    }

    /// Warm-started MPC solves (the reduced factor carried from one to the next) end optimal,
    /// never in a breakdown.
    fn never_breaks_down<const N: usize, const M: usize, const L: usize>() {
        let data = mpc_qp::<N>(1);
        let mut ws = QpWorkspace::<N, M, L>::new();
        let mut constrained = 0;
        for s in 0..200 {
            let t = f64::from(s) * 0.37;
            let g: [f64; N] = core::array::from_fn(|i| 3.0 * (t + i as f64).sin());
            let lower: [f64; M] = core::array::from_fn(|i| if i < N { -0.4 } else { -1.0 });
            let upper: [f64; M] = core::array::from_fn(|i| if i < N { 0.3 } else { 0.8 });
            let mut x = [0.0; N];
            let out = solve(data, &g, &lower, &upper, 10 * M, &mut ws, &mut x);
            assert_eq!(out.status, QpStatus::Optimal, "{s}: {out:?}");
            constrained += usize::from(out.active > 0);
        }
        assert!(constrained > 100, "{constrained}");
    }
}
