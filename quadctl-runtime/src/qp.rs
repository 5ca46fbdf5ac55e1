//! Dual active-set QP kernel (Goldfarb–Idnani), for the condensed MPC problem.
//!
//! Solves
//!
//! ```text
//! min ½ xᵀ H x + gᵀ x   s.t.   lower_i ≤ a_iᵀ x ≤ upper_i,   i = 0..M
//! ```
//!
//! with H positive definite, given through a factor `J` with `J Jᵀ = H⁻¹` (the code generator
//! emits `J = L⁻ᵀ` for `H = L Lᵀ`, which is upper triangular; the kernel does not rely on the
//! triangular shape). An infinite bound means "no bound on that side".
//!
//! # Method
//!
//! Goldfarb & Idnani (1983), as in quadprog's `qpgen2`, MATLAB's KWIK and DAQP's dual view:
//! start from the unconstrained minimum `x = −J Jᵀ g`, repeatedly pick a violated constraint,
//! step in the primal and dual spaces until it holds with equality, and drop active constraints
//! whose multipliers would turn negative on the way. Each side of a row is the one-sided
//! constraint `nᵀx ≥ b` with `n = a, b = lower` (lower side) or `n = −a, b = −upper` (upper
//! side). The active normals `N` are kept as `L⁻¹ N = Q R`; the workspace holds `J Q` (so
//! `J₂ J₂ᵀ n` is the primal step direction and `R⁻¹ J₁ᵀ n` the dual one), updated by Givens
//! rotations when a constraint is added or dropped. Active normals stay linearly independent,
//! so at most `N` constraints are active.
//!
//! The method is exact: at [`QpStatus::Optimal`] the KKT conditions hold up to rounding. Three
//! tolerances guard against rounding; none of them makes the answer approximate:
//! - [`VIOLATION_TOL`]: a side counts as violated when `b − nᵀx > VIOLATION_TOL · (1 + |b| +
//!   Σ_j |a_ij x_j| + ‖a_i‖₁ · Σ_k t_k ‖z_k‖∞)`, i.e. beyond the rounding error of evaluating
//!   `a_iᵀx` and the drift the primal steps `t_k z_k` of this solve left in it. Without it,
//!   rounding could make a duplicated constraint look violated and cycle. A row with one side
//!   active is never tested on its other side (with `lower ≤ upper` that side holds).
//! - [`NOISE_TOL`]: an entry of the dual step direction `r` counts as positive only above
//!   `NOISE_TOL · ‖r‖∞`; rounding noise in `r` would otherwise give absurd dual steps when the
//!   candidate normal is (exactly) dependent on the active ones.
//! - [`DEPENDENCE_TOL`]: a candidate normal counts as linearly dependent on the active ones
//!   when the part of `Jᵀn` outside the active span is smaller than `DEPENDENCE_TOL · |Jᵀn|`.
//!
//! # Warm start
//!
//! The workspace remembers the active set (rows, sides and order) at the end of each solve,
//! and, when that solve was optimal, its factorization (`J Q`, `R`) together with the identity
//! of the data: for `'static` data (the generated constants, through the laws' step) their
//! addresses, which no other data can take and whose contents cannot change; for borrowed data
//! ([`solve`], [`solve_from`]) the addresses and a checksum of `J` and the rows. The next
//! solve with the same data reuses the factorization: from the unconstrained minimum it moves
//! straight to the minimum on the remembered active set and computes its multipliers (`O(qN)`,
//! no rotations); constraints whose bound is now infinite or whose multiplier comes out negative are dropped
//! (with the usual down-dating) until every multiplier is nonnegative. That point is a valid
//! Goldfarb–Idnani start (active constraints at equality, `x` their constrained minimum,
//! multipliers ≥ 0), and the solve continues with the most violated constraint. Without a
//! reusable factorization (other data, or the last solve was not optimal) the solve starts from
//! the unconstrained minimum, walks the remembered list once in its order and adds each
//! remembered constraint that is violated at the current iterate, then continues with the most
//! violated constraint as in a cold start. Either way every later step is a regular
//! Goldfarb–Idnani step, so the optimum (unique, since H is positive definite) is the same as
//! a cold start's; the warm start only saves work (in a steady receding-horizon loop the active
//! set repeats and the solve takes no step at all). [`QpWorkspace::reset`] forgets both.
//!
//! # Structured rows
//!
//! The rows are classified once per data: a unit row `e_c` (an MPC's Δu bound) is read as
//! `x_c`, a row of ones spaced evenly from the first block (an MPC's u bound, the running sum
//! of one axis's moves) as a running sum of `x`, and any other row as a dense product. The
//! search for the most violated row then costs `O(N + M)` instead of `O(N M)`; a row's value
//! differs from its dense product by rounding only (the running sums add its nonzero terms
//! in column order).
//!
//! When every row is a unit or running-sum row and `J` is upper triangular (the generated
//! MPC laws), the same method runs on the structure of those rows instead of on a
//! factorization of `J Q` (the private module `qp::chain`): the linear algebra of an active
//! set of bounds on moves and on their running sums reduces to one small system per step, with
//! one unknown per group of moves the active bounds leave free. The steps, tolerances and
//! statuses are the same; the optimum agrees with the general kernel's to rounding. A cold
//! start there begins from a guessed active set (the moves that follow the unconstrained
//! minimum's running sums within the bounds), made a valid start as a warm start's set is. Its
//! warm start does not need the unconstrained minimum, so the generated laws go to the solver at
//! once when a nonempty active set is remembered, and test the unconstrained minimum against
//! the bounds first otherwise.
//!
//! # Iterations
//!
//! One iteration is one step of the method: a constraint added, or one dropped (with or without
//! a primal move). Moving to the minimum on a reused active set (see above) is not counted.
//! When `max_iterations` steps have been taken and a constraint is still
//! violated, [`solve`] returns [`QpStatus::IterationLimit`] with `x` at the current iterate,
//! which satisfies the constraints active at that point but not necessarily the others. The
//! generated controller then applies [`clip_first_move`] to the first move.
//!
//! # Safety of the kernel
//!
//! No allocation, no `unsafe`, no panic (every data-dependent index goes through `get`), and
//! `x` is always finite on return: a non-finite `g`, a NaN bound, a lower bound of `+∞`, an
//! upper bound of `−∞` or `lower > upper` are reported as [`QpStatus::Infeasible`] up front,
//! and a numerical breakdown that would make `x` non-finite is reported as `Infeasible` with
//! `x = 0`. `data` (the build-time constants) is assumed finite.
//!
//! # Sizes
//!
//! One implementation serves two callers: the generated laws, whose data and workspaces are
//! sized at compile time ([`QpData`], [`QpWorkspace`]), and the host-side laws run from a
//! design held in memory, whose sizes are known at run time only (`HeapQp`, with the
//! `alloc` feature). Both lend the same kernel flat row-major views of their storage, so
//! both run the same operations in the same order and give the same bits.

mod chain;

use crate::real::sqrt_f64 as sqrt;
#[cfg(feature = "alloc")]
use alloc::{boxed::Box, vec, vec::Vec};
use chain::{Col, Dir, Run, COL, DIR, RUN};
use libm::{fabs, hypot};

/// Relative tolerance of the violation test (see the module documentation).
pub const VIOLATION_TOL: f64 = 1e-12;

/// Relative threshold for positive entries of the dual step direction (see the module
/// documentation).
pub const NOISE_TOL: f64 = 1e-12;

/// Relative tolerance of the linear-dependence test (see the module documentation).
pub const DEPENDENCE_TOL: f64 = 1e-9;

/// The build-time data of a QP: the factor of the inverse Hessian and the constraint rows.
#[derive(Debug, Clone, Copy)]
pub struct QpData<'a, const N: usize, const M: usize> {
    /// `J` with `J Jᵀ = H⁻¹`, row-major (`j[row][col]`); `J = L⁻ᵀ` for `H = L Lᵀ`.
    pub j: &'a [[f64; N]; N],
    /// Constraint rows `a_i`, row-major: row `i` bounds `a[i] · x`.
    pub a: &'a [[f64; N]; M],
}

impl<const N: usize, const M: usize> QpData<'_, N, M> {
    /// The flat view the kernel works on.
    pub(crate) fn view(&self) -> Data<'_> {
        Data {
            n: N,
            j: self.j.as_flattened(),
            a: self.a.as_flattened(),
        }
    }
}

/// A QP's data as flat row-major slices: `J` (`n × n`) and the rows (`m × n`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Data<'a> {
    /// Variables.
    n: usize,
    j: &'a [f64],
    a: &'a [f64],
}

/// The rows of a flat row-major matrix with `n` columns (none when `n` is 0).
#[inline]
fn rows_of(m: &[f64], n: usize) -> core::slice::ChunksExact<'_, f64> {
    // A zero-width matrix has no rows; `max(1)` keeps `chunks_exact` from its panic path.
    m.get(..if n == 0 { 0 } else { m.len() })
        .unwrap_or(&[])
        .chunks_exact(n.max(1))
}

/// [`rows_of`], mutably.
#[inline]
fn rows_of_mut(m: &mut [f64], n: usize) -> core::slice::ChunksExactMut<'_, f64> {
    let len = if n == 0 { 0 } else { m.len() };
    m.get_mut(..len)
        .unwrap_or(&mut [])
        .chunks_exact_mut(n.max(1))
}

/// Row `i` of a flat row-major matrix with `n` columns.
#[inline]
fn row_of(m: &[f64], n: usize, i: usize) -> Option<&[f64]> {
    m.get(i.checked_mul(n)?..i.checked_add(1)?.checked_mul(n)?)
}

/// Entry `(i, j)` of a flat row-major matrix with `n` columns (`None` outside it).
#[inline]
fn entry(m: &[f64], n: usize, i: usize, j: usize) -> Option<f64> {
    if j >= n {
        return None;
    }
    m.get(i.checked_mul(n)?.checked_add(j)?).copied()
}

/// Which bound of a two-sided row is active.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// `a_iᵀ x = lower_i`.
    Lower,
    /// `a_iᵀ x = upper_i`.
    Upper,
}

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum QpStatus {
    /// Every constraint holds and every multiplier is nonnegative: `x` is the optimum.
    Optimal,
    /// `max_iterations` steps were taken and a constraint is still violated; `x` is the
    /// current iterate.
    IterationLimit,
    /// The constraints contradict each other (or the inputs are not usable); `x` is the last
    /// iterate, or zero after a numerical breakdown.
    Infeasible,
}

/// The result of [`solve`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct QpOutcome {
    /// How the solve ended.
    pub status: QpStatus,
    /// Steps taken (constraints added plus constraints dropped).
    pub iterations: u16,
    /// Number of active constraints at exit.
    pub active: u16,
}

/// One active constraint: a row and the side of it that holds with equality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Entry {
    row: usize,
    side: Side,
}

const NO_ENTRY: Entry = Entry {
    row: 0,
    side: Side::Lower,
};

/// The scalars of a workspace (its arrays are in [`QpWorkspace`] or [`HeapQp`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Meta {
    /// Σ t ‖z‖∞ over the primal steps of this solve (scales the violation tolerance).
    path: f64,
    /// Number of active constraints (`q ≤ N`).
    q: usize,
    /// Length of the warm list.
    warm_len: usize,
    /// Whether `jqt`, `r` and `act[..q]` are the factorization of an optimal active set of the
    /// data identified by `key`, reusable by the next solve.
    factored: bool,
    /// The data the factorization belongs to.
    key: DataKey,
    /// The stride of the running-sum rows of `kinds` (0: none).
    stride: usize,
    /// Whether the `J` of the data identified by `kinds_key` is upper triangular.
    upper: bool,
    /// Whether those data take the structured kernel (the module `chain`); `jqt` then holds `H`.
    chain: bool,
    /// The data `kinds` and `upper` belong to.
    kinds_key: DataKey,
    /// The structured kernel's reduced factor: its number of columns (`dirs[..reduced]`,
    /// the factor in `r`).
    reduced: usize,
    /// Updates of `product` since it was last formed in full (`None`: not formed for the
    /// data identified by `kinds_key`).
    product_age: Option<u32>,
    /// What `cols`, `runs` and the structured kernel's reduced factor hold of `act[..q]`,
    /// kept from one solve to the next.
    built: chain::Built,
    /// The first column the last change of the reduced factor appended.
    fresh: usize,
    /// The runs updated in place since the factor last followed them that may be free with
    /// no column (by first move, the first `freed_len`; more than fit: all runs are looked at).
    freed: [usize; chain::FREED],
    /// See `freed`.
    freed_len: usize,
}

const META: Meta = Meta {
    path: 0.0,
    q: 0,
    warm_len: 0,
    factored: false,
    key: DataKey::None,
    stride: 0,
    upper: false,
    chain: false,
    kinds_key: DataKey::None,
    reduced: 0,
    product_age: None,
    built: chain::Built::Unknown,
    fresh: 0,
    freed: [0; chain::FREED],
    freed_len: 0,
};

/// All scratch of [`solve`], sized at compile time; it lives inside the controller, not on the
/// stack, and carries the warm-start active set from one solve to the next.
#[derive(Debug, Clone)]
pub struct QpWorkspace<const N: usize, const M: usize> {
    /// `(J Q)ᵀ`: row `k` is column `k` of `J Q`, so that the rotations and the products with
    /// one column run over contiguous memory. Columns `0..q` span the active normals (in H⁻¹
    /// metric).
    jqt: [[f64; N]; N],
    /// `R` (upper triangular, `q × q` used), row-major.
    r: [[f64; N]; N],
    /// Multipliers of the active constraints (nonnegative), in active-list order.
    u: [f64; N],
    /// Scratch: normal `n` of the candidate constraint (`nᵀx ≥ b`).
    n: [f64; N],
    /// Scratch: indices of the nonzero entries of `n` (the first `nnz`).
    nz: [usize; N],
    /// Scratch: `(JQ)ᵀ n` of the candidate constraint (and `Jᵀg` at the start).
    d: [f64; N],
    /// Scratch: primal step direction.
    z: [f64; N],
    /// Scratch: dual step direction `R⁻¹ d₁`.
    rv: [f64; N],
    /// Scratch: running sums of `x` and of `|x|` along the rows' stride.
    sums: [f64; N],
    /// Scratch: the running sums of `|x|`.
    sums_abs: [f64; N],
    /// Active list, in the order the constraints were added.
    act: [Entry; N],
    /// Which side of each row is active, if any.
    state: [Option<Side>; M],
    /// The active list kept for the next solve's warm start.
    warm: [Entry; N],
    /// The row kinds of the data identified by `meta.kinds_key`.
    kinds: [RowKind; M],
    /// Scratch of the structured kernel: each move's place in the active set's runs.
    cols: [Col; N],
    /// Scratch of the structured kernel: the runs.
    runs: [Run; N],
    /// Scratch of the structured kernel: the directions of the free runs.
    dirs: [Dir; N],
    /// The structured kernel's factor with every move free, for a cold start: its diagonal
    /// (the rest is in the upper triangle of `r`).
    start_diag: [f64; N],
    /// The structured kernel's last point on an active set, kept from solve to solve.
    point: [f64; N],
    /// `H` times `point`.
    product: [f64; N],
    /// Counts, flags and the identity of the data.
    meta: Meta,
}

/// A workspace lent to the kernel as slices (`n` variables, `m` rows).
pub(crate) struct Ws<'a> {
    n: usize,
    jqt: &'a mut [f64],
    r: &'a mut [f64],
    u: &'a mut [f64],
    nv: &'a mut [f64],
    nz: &'a mut [usize],
    d: &'a mut [f64],
    z: &'a mut [f64],
    rv: &'a mut [f64],
    sums: &'a mut [f64],
    sums_abs: &'a mut [f64],
    act: &'a mut [Entry],
    state: &'a mut [Option<Side>],
    warm: &'a mut [Entry],
    kinds: &'a mut [RowKind],
    cols: &'a mut [Col],
    runs: &'a mut [Run],
    dirs: &'a mut [Dir],
    start_diag: &'a mut [f64],
    point: &'a mut [f64],
    product: &'a mut [f64],
    meta: &'a mut Meta,
}

/// Identifies the data a factorization (and a row layout) was computed for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum DataKey {
    /// Nothing computed yet.
    None,
    /// `'static` data (the generated constants): its addresses identify it, since its contents
    /// can never change and its memory is never reused.
    Static { j: usize, a: usize },
    /// Borrowed data: its addresses and a checksum of its contents (the checksum catches new
    /// contents at a reused address, e.g. data on the stack).
    Hashed {
        j: usize,
        a: usize,
        sum: f64,
        weighted: f64,
    },
    /// The data a [`HeapQp`] owns: they never change while it lives and no other data
    /// reach its workspace.
    #[cfg(feature = "alloc")]
    Owned,
}

impl DataKey {
    fn addresses(data: Data<'_>) -> (usize, usize) {
        (data.j.as_ptr() as usize, data.a.as_ptr() as usize)
    }

    pub(crate) fn of_static<const N: usize, const M: usize>(
        data: &'static QpData<'static, N, M>,
    ) -> Self {
        let (j, a) = Self::addresses(data.view());
        Self::Static { j, a }
    }

    fn hashed(data: Data<'_>) -> Self {
        // Row checksums weighted by position, so that moved entries change the key too.
        let (mut sum, mut weighted) = (0.0, 0.0);
        let mut w = 1.0;
        for row in rows_of(data.j, data.n).chain(rows_of(data.a, data.n)) {
            let (mut s, mut t) = (0.0, 0.0);
            let mut c = 1.0;
            for v in row {
                s += v;
                t += c * v;
                c += 0.618_033_988_749_894_9;
            }
            sum += s;
            weighted += w * t;
            w += 0.414_213_562_373_095_1;
        }
        let (j, a) = Self::addresses(data);
        Self::Hashed {
            j,
            a,
            sum,
            weighted,
        }
    }
}

/// The shape of one constraint row, found once per data: the MPC's rows are unit vectors
/// (Δu rows) and running sums of one axis's moves (u rows), whose values are read off `x`
/// or its running sums instead of a dense product.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum RowKind {
    /// Any row.
    Dense,
    /// `e_col`.
    Unit(usize),
    /// Ones at `last`, `last − stride`, … down to the first block (`stride` is the
    /// workspace's), `count` of them.
    Sum { last: usize, count: usize },
}

/// The row kinds of `data`, and the stride of its running-sum rows (0 when it has none).
fn classify(data: Data<'_>, kinds: &mut [RowKind]) -> usize {
    let mut stride = 0;
    for (kind, row) in kinds.iter_mut().zip(rows_of(data.a, data.n)) {
        *kind = RowKind::Dense;
        // Every entry 0 or 1, the ones evenly spaced from the first block.
        if !row.iter().all(|&v| v == 0.0 || v == 1.0) {
            continue;
        }
        let mut ones = row
            .iter()
            .enumerate()
            .filter(|(_, &v)| v == 1.0)
            .map(|(c, _)| c);
        let Some(first) = ones.next() else {
            continue;
        };
        let Some(second) = ones.next() else {
            *kind = RowKind::Unit(first);
            continue;
        };
        let step = second - first;
        if first >= step || (stride != 0 && step != stride) {
            continue;
        }
        let (mut last, mut count, mut even) = (second, 2, true);
        for c in ones {
            even &= c == last + step;
            last = c;
            count += 1;
        }
        if even {
            stride = step;
            *kind = RowKind::Sum { last, count };
        }
    }
    stride
}

impl<const N: usize, const M: usize> Default for QpWorkspace<N, M> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize, const M: usize> QpWorkspace<N, M> {
    /// An empty workspace (no warm-start data).
    pub const fn new() -> Self {
        Self {
            jqt: [[0.0; N]; N],
            r: [[0.0; N]; N],
            u: [0.0; N],
            n: [0.0; N],
            nz: [0; N],
            d: [0.0; N],
            z: [0.0; N],
            rv: [0.0; N],
            sums: [0.0; N],
            sums_abs: [0.0; N],
            act: [NO_ENTRY; N],
            state: [None; M],
            warm: [NO_ENTRY; N],
            kinds: [RowKind::Dense; M],
            cols: [COL; N],
            runs: [RUN; N],
            dirs: [DIR; N],
            start_diag: [0.0; N],
            point: [0.0; N],
            product: [0.0; N],
            meta: META,
        }
    }

    /// The workspace as the kernel's slices.
    pub(crate) fn lend(&mut self) -> Ws<'_> {
        Ws {
            n: N,
            jqt: self.jqt.as_flattened_mut(),
            r: self.r.as_flattened_mut(),
            u: &mut self.u,
            nv: &mut self.n,
            nz: &mut self.nz,
            d: &mut self.d,
            z: &mut self.z,
            rv: &mut self.rv,
            sums: &mut self.sums,
            sums_abs: &mut self.sums_abs,
            act: &mut self.act,
            state: &mut self.state,
            warm: &mut self.warm,
            kinds: &mut self.kinds,
            cols: &mut self.cols,
            runs: &mut self.runs,
            dirs: &mut self.dirs,
            start_diag: &mut self.start_diag,
            point: &mut self.point,
            product: &mut self.product,
            meta: &mut self.meta,
        }
    }

    /// Forget the warm-start active set (the next solve is a cold start).
    pub fn reset(&mut self) {
        self.lend().reset();
    }

    /// The active set at the end of the last solve, in the order the constraints were added:
    /// `(row, side)`.
    pub fn active(&self) -> impl Iterator<Item = (usize, Side)> + '_ {
        self.act.iter().take(self.meta.q).map(|e| (e.row, e.side))
    }

    /// The multipliers λ ≥ 0 of [`active`](Self::active), in the same order. At the optimum
    /// `H x + g = Σ_lower λ a_i − Σ_upper λ a_i`.
    pub fn multipliers(&self) -> impl Iterator<Item = f64> + '_ {
        self.u.iter().take(self.meta.q).copied()
    }
}

impl Ws<'_> {
    /// Whether the warm-list entry `e` is inactive and its side violated at `x` (rows read
    /// along `stride`): the warm start adds such entries in list order, before any search.
    #[inline(always)]
    fn warm_violated(
        &self,
        data: Data<'_>,
        stride: usize,
        lower: &[f64],
        upper: &[f64],
        x: &[f64],
        e: Entry,
    ) -> bool {
        if self.state.get(e.row).copied().flatten().is_some() {
            return false;
        }
        let (Some(row), Some(&lo), Some(&up)) = (
            row_of(data.a, self.n, e.row),
            lower.get(e.row),
            upper.get(e.row),
        ) else {
            return false;
        };
        let kind = self.kinds.get(e.row).copied().unwrap_or(RowKind::Dense);
        let (ax, scale) = row_eval(kind, stride, row, x, self.meta.path);
        side_violation(ax, scale, lo, up, e.side).is_some()
    }

    /// Whether the next solve of the data identified by `key` is a warm start of the
    /// structured kernel from a nonempty active set, which does not start from the
    /// unconstrained minimum.
    pub(crate) fn warm_structured(&self, key: DataKey) -> bool {
        self.meta.chain
            && self.meta.factored
            && self.meta.q > 0
            && self.meta.key == key
            && self.meta.kinds_key == key
    }

    /// Classify the rows of `data` (identified by `key`) unless already done.
    fn know(&mut self, data: Data<'_>, key: DataKey) {
        if self.meta.kinds_key != key {
            self.meta.stride = classify(data, self.kinds);
            self.meta.upper = rows_of(data.j, data.n)
                .enumerate()
                .all(|(i, row)| row.iter().take(i).all(|&v| v == 0.0));
            let structured = chain::applies(self.kinds, self.meta.upper);
            self.meta.chain = structured
                && chain::hessian(data.j, data.n, self.jqt, self.r)
                && chain::prepare(self);
            if structured {
                // `jqt` and `r` were written (H, the factors with every move free): no
                // factorization is left to reuse, whichever kernel runs next.
                self.meta.factored = false;
            }
            self.meta.reduced = 0;
            self.meta.product_age = None;
            self.meta.built = chain::Built::Unknown;
            self.meta.kinds_key = key;
        }
    }

    /// Nothing active, no steps taken (the structured kernel's start; `jqt` keeps `H`).
    fn clear(&mut self) {
        self.meta.q = 0;
        self.meta.built = chain::Built::Unknown;
        self.meta.path = 0.0;
        self.state.fill(None);
    }

    /// Forget the warm-start active set.
    fn reset(&mut self) {
        // A reset workspace solves as a new one does: no kept product either.
        self.meta.product_age = None;
        self.meta.q = 0;
        self.meta.built = chain::Built::Unknown;
        self.meta.warm_len = 0;
        self.state.fill(None);
        self.meta.factored = false;
    }

    /// Start a solve: `J Q = J`, nothing active (the warm list is kept).
    fn begin(&mut self, j: &[f64]) {
        let n = self.n;
        for (i, row) in rows_of(j, n).enumerate() {
            for (col, &v) in rows_of_mut(self.jqt, n).zip(row) {
                if let Some(c) = col.get_mut(i) {
                    *c = v;
                }
            }
        }
        self.meta.q = 0;
        self.meta.built = chain::Built::Unknown;
        self.meta.path = 0.0;
        self.state.fill(None);
    }

    /// Remember the active list for the next warm start.
    fn remember(&mut self) {
        for (w, a) in self.warm.iter_mut().zip(self.act.iter()) {
            *w = *a;
        }
        self.meta.warm_len = self.meta.q;
    }

    /// Running sums of `x` into `sums`, `sums_abs` (see [`running_sums`]).
    fn sum_up(&mut self, x: &[f64]) {
        running_sums(x, self.meta.stride, self.sums, self.sums_abs);
    }
}

/// A QP whose sizes are known at run time only, with its data and workspace on the heap:
/// the bounded law of a design held in memory. It runs the kernel the generated laws run
/// (with `'static` data of the same values it gives the same bits, warm start included).
#[cfg(feature = "alloc")]
#[derive(Debug, Clone)]
pub struct HeapQp {
    n: usize,
    m: usize,
    j: Box<[f64]>,
    a: Box<[f64]>,
    jqt: Box<[f64]>,
    r: Box<[f64]>,
    u: Box<[f64]>,
    nv: Box<[f64]>,
    nz: Box<[usize]>,
    d: Box<[f64]>,
    z: Box<[f64]>,
    rv: Box<[f64]>,
    sums: Box<[f64]>,
    sums_abs: Box<[f64]>,
    act: Box<[Entry]>,
    state: Box<[Option<Side>]>,
    warm: Box<[Entry]>,
    kinds: Box<[RowKind]>,
    cols: Box<[Col]>,
    runs: Box<[Run]>,
    dirs: Box<[Dir]>,
    start_diag: Box<[f64]>,
    point: Box<[f64]>,
    product: Box<[f64]>,
    meta: Meta,
    /// The bounded step's scratch: the unconstrained moves and the iterate (`n` each), the
    /// row bounds (`m` each).
    moves: Box<[f64]>,
    iterate: Box<[f64]>,
    lower: Box<[f64]>,
    upper: Box<[f64]>,
}

/// The scratch of one bounded step (see [`crate::law`]).
#[cfg(feature = "alloc")]
pub(crate) struct StepScratch<'a> {
    pub(crate) moves: &'a mut [f64],
    pub(crate) iterate: &'a mut [f64],
    pub(crate) lower: &'a mut [f64],
    pub(crate) upper: &'a mut [f64],
}

#[cfg(feature = "alloc")]
impl HeapQp {
    /// The QP with `J` (`n × n`, row-major) and `rows` (`m × n`, row-major) for `n` = `j`'s
    /// row count; `None` when the lengths do not fit together.
    pub fn new(j: Vec<f64>, rows: Vec<f64>, n: usize) -> Option<Self> {
        if j.len() != n.checked_mul(n)? || n == 0 || rows.len() % n != 0 {
            return None;
        }
        let m = rows.len() / n;
        Some(HeapQp {
            n,
            m,
            j: j.into_boxed_slice(),
            a: rows.into_boxed_slice(),
            jqt: vec![0.0; n * n].into_boxed_slice(),
            r: vec![0.0; n * n].into_boxed_slice(),
            u: vec![0.0; n].into_boxed_slice(),
            nv: vec![0.0; n].into_boxed_slice(),
            nz: vec![0; n].into_boxed_slice(),
            d: vec![0.0; n].into_boxed_slice(),
            z: vec![0.0; n].into_boxed_slice(),
            rv: vec![0.0; n].into_boxed_slice(),
            sums: vec![0.0; n].into_boxed_slice(),
            sums_abs: vec![0.0; n].into_boxed_slice(),
            act: vec![NO_ENTRY; n].into_boxed_slice(),
            state: vec![None; m].into_boxed_slice(),
            warm: vec![NO_ENTRY; n].into_boxed_slice(),
            kinds: vec![RowKind::Dense; m].into_boxed_slice(),
            cols: vec![COL; n].into_boxed_slice(),
            runs: vec![RUN; n].into_boxed_slice(),
            dirs: vec![DIR; n].into_boxed_slice(),
            start_diag: vec![0.0; n].into_boxed_slice(),
            point: vec![0.0; n].into_boxed_slice(),
            product: vec![0.0; n].into_boxed_slice(),
            meta: META,
            moves: vec![0.0; n].into_boxed_slice(),
            iterate: vec![0.0; n].into_boxed_slice(),
            lower: vec![0.0; m].into_boxed_slice(),
            upper: vec![0.0; m].into_boxed_slice(),
        })
    }

    /// Variables.
    pub fn variables(&self) -> usize {
        self.n
    }

    /// Constraint rows.
    pub fn rows(&self) -> usize {
        self.m
    }

    /// Forget the warm-start active set (the next solve is a cold start).
    pub fn reset(&mut self) {
        self.lend().1.reset();
    }

    /// [`Self::lend`] with the bounded step's scratch.
    pub(crate) fn lend_step(&mut self) -> (Data<'_>, Ws<'_>, StepScratch<'_>) {
        let scratch = StepScratch {
            moves: &mut self.moves,
            iterate: &mut self.iterate,
            lower: &mut self.lower,
            upper: &mut self.upper,
        };
        let data = Data {
            n: self.n,
            j: &self.j,
            a: &self.a,
        };
        let ws = Ws {
            n: self.n,
            jqt: &mut self.jqt,
            r: &mut self.r,
            u: &mut self.u,
            nv: &mut self.nv,
            nz: &mut self.nz,
            d: &mut self.d,
            z: &mut self.z,
            rv: &mut self.rv,
            sums: &mut self.sums,
            sums_abs: &mut self.sums_abs,
            act: &mut self.act,
            state: &mut self.state,
            warm: &mut self.warm,
            kinds: &mut self.kinds,
            cols: &mut self.cols,
            runs: &mut self.runs,
            dirs: &mut self.dirs,
            start_diag: &mut self.start_diag,
            point: &mut self.point,
            product: &mut self.product,
            meta: &mut self.meta,
        };
        (data, ws, scratch)
    }

    /// The active set at the end of the last solve, as [`QpWorkspace::active`].
    pub fn active(&self) -> impl Iterator<Item = (usize, Side)> + '_ {
        self.act.iter().take(self.meta.q).map(|e| (e.row, e.side))
    }

    /// The data and the workspace, as the kernel's views.
    fn lend(&mut self) -> (Data<'_>, Ws<'_>) {
        let (data, ws, _) = self.lend_step();
        (data, ws)
    }
}

/// `x = −J Jᵀ g`: the unconstrained minimum of ½ xᵀHx + gᵀx for `H⁻¹ = J Jᵀ`.
pub fn unconstrained<const N: usize>(j: &[[f64; N]; N], g: &[f64; N], x: &mut [f64; N]) {
    unconstrained_with(j.as_flattened(), N, g, x, &mut [0.0; N]);
}

/// [`unconstrained`] for `'static` data, with the workspace's knowledge of the data: when
/// `J` is upper triangular (as the generated `J = L⁻ᵀ` is) only its upper triangle is read.
pub fn unconstrained_static<const N: usize, const M: usize>(
    data: &'static QpData<'static, N, M>,
    g: &[f64; N],
    ws: &mut QpWorkspace<N, M>,
    x: &mut [f64; N],
) {
    unconstrained_known(data.view(), DataKey::of_static(data), g, &mut ws.lend(), x);
}

/// [`unconstrained_static`] on the kernel's views.
pub(crate) fn unconstrained_known(
    data: Data<'_>,
    key: DataKey,
    g: &[f64],
    ws: &mut Ws<'_>,
    x: &mut [f64],
) {
    ws.know(data, key);
    if ws.meta.upper {
        unconstrained_upper(data.j, data.n, g, x, ws.d);
    } else {
        unconstrained_with(data.j, data.n, g, x, ws.d);
    }
}

/// [`unconstrained_with`] for an upper-triangular `J`: the same sums without the zeros.
///
/// `w = Jᵀg` takes four rows of `J` at a time: each `w_k` still adds `J_ik·g_i` in the order
/// of `i`, so the sums are those of a row-by-row sweep, with `w` read and written once per
/// four rows.
fn unconstrained_upper(j: &[f64], n: usize, g: &[f64], x: &mut [f64], w: &mut [f64]) {
    w.fill(0.0);
    let width = n.max(1);
    let square = j.get(..if n == 0 { 0 } else { j.len() }).unwrap_or(&[]);
    let quads = square
        .chunks_exact(width.saturating_mul(4))
        .zip(g.chunks_exact(4));
    let mut i = 0;
    for (quad, gq) in quads {
        let mut r = quad.chunks_exact(width);
        let (Some(r0), Some(r1), Some(r2), Some(r3), Some(&[g0, g1, g2, g3])) = (
            r.next(),
            r.next(),
            r.next(),
            r.next(),
            gq.first_chunk::<4>(),
        ) else {
            break;
        };
        // Row i + d from column i + d on: the triangle w_i..w_{i+2}, which the later rows
        // only partly reach, first, then w_{i+3}.. with all four rows.
        let head = (
            r0.get(i..).and_then(|r| r.first_chunk::<3>()),
            r1.get(i + 1..).and_then(|r| r.first_chunk::<2>()),
            r2.get(i + 2),
            w.get_mut(i..).and_then(|w| w.split_first_chunk_mut::<3>()),
        );
        if let (Some([j00, j01, j02]), Some([j11, j12]), Some(j22), Some(([w0, w1, w2], body))) =
            head
        {
            *w0 += j00 * g0;
            *w1 = (*w1 + j01 * g0) + j11 * g1;
            *w2 = ((*w2 + j02 * g0) + j12 * g1) + j22 * g2;
            let [b0, b1, b2, b3] = [r0, r1, r2, r3].map(|r| r.get(i + 3..).unwrap_or(&[]));
            let rows = b0.iter().zip(b1).zip(b2).zip(b3);
            for (wk, (((a0, a1), a2), a3)) in body.iter_mut().zip(rows) {
                *wk = (((*wk + a0 * g0) + a1 * g1) + a2 * g2) + a3 * g3;
            }
        } else {
            for (d, (row, gi)) in [(r0, g0), (r1, g1), (r2, g2), (r3, g3)]
                .into_iter()
                .enumerate()
            {
                add_row_from(w, row, i + d, gi);
            }
        }
        i += 4;
    }
    for (row, gi) in rows_of(j, n).zip(g).skip(i) {
        add_row_from(w, row, i, *gi);
        i += 1;
    }
    for (i, (xi, row)) in x.iter_mut().zip(rows_of(j, n)).enumerate() {
        *xi = match (row.get(i..), w.get(i..)) {
            (Some(rt), Some(wt)) => -dot_slice(rt, wt),
            _ => 0.0,
        };
    }
}

/// `w[i..] += row[i..]·gi` (nothing when row `i` has no column `i`).
#[inline(always)]
fn add_row_from(w: &mut [f64], row: &[f64], i: usize, gi: f64) {
    if let (Some(wt), Some(rt)) = (w.get_mut(i..), row.get(i..)) {
        for (wk, jik) in wt.iter_mut().zip(rt) {
            *wk += jik * gi;
        }
    }
}

/// [`unconstrained`] with caller-provided scratch `w` (receives `Jᵀg`).
fn unconstrained_with(j: &[f64], n: usize, g: &[f64], x: &mut [f64], w: &mut [f64]) {
    // w = Jᵀ g, accumulated row by row so that J is read in storage order.
    w.fill(0.0);
    for (row, gi) in rows_of(j, n).zip(g) {
        for (wk, jik) in w.iter_mut().zip(row) {
            *wk += jik * gi;
        }
    }
    for (xi, row) in x.iter_mut().zip(rows_of(j, n)) {
        *xi = -dot_slice(row, w);
    }
}

/// The fallback for the first move when the QP is not solved to optimality: clip
/// `Δu = x0` to `[du_min, du_max]`, then clip `u_prev + Δu` to `[u_min, u_max]`, and return the
/// resulting `Δu`. When the two conflict (the rate bound cannot reach the u range), the u bound
/// wins: absolute limits protect the actuator, the rate bound is a comfort limit. A non-finite
/// `x0` is treated as 0 (hold the input). With finite `u_prev` and `u_min ≤ u_max` the result
/// always puts `u_prev + Δu` in `[u_min, u_max]`.
pub fn clip_first_move(
    x0: f64,
    u_prev: f64,
    du_min: f64,
    du_max: f64,
    u_min: f64,
    u_max: f64,
) -> f64 {
    let x0 = if x0.is_finite() { x0 } else { 0.0 };
    // max/min (not clamp): they ignore NaN bounds and never panic on crossed bounds.
    let du = x0.max(du_min).min(du_max);
    let u = (u_prev + du).max(u_min).min(u_max);
    let du = u - u_prev;
    if du.is_finite() {
        du
    } else {
        0.0
    }
}

/// Solve the QP (see the module documentation), warm-started from `ws`'s remembered active
/// set. `x` receives the optimum, or the current iterate when the solve stops early.
pub fn solve<const N: usize, const M: usize>(
    data: &QpData<N, M>,
    g: &[f64; N],
    lower: &[f64; M],
    upper: &[f64; M],
    max_iterations: usize,
    ws: &mut QpWorkspace<N, M>,
    x: &mut [f64; N],
) -> QpOutcome {
    let mut x0 = [0.0; N];
    unconstrained_with(data.j.as_flattened(), N, g, &mut x0, &mut ws.d);
    solve_from(data, g, &x0, lower, upper, max_iterations, ws, x)
}

/// [`solve`] for a caller that already has the unconstrained minimum `x0` = −H⁻¹g (from
/// [`unconstrained`] with the same `j` and `g`), so it is not computed twice: the generated
/// laws test `x0` against the bounds first and call this only when it violates one.
#[allow(clippy::too_many_arguments)]
pub fn solve_from<const N: usize, const M: usize>(
    data: &QpData<N, M>,
    g: &[f64; N],
    x0: &[f64; N],
    lower: &[f64; M],
    upper: &[f64; M],
    max_iterations: usize,
    ws: &mut QpWorkspace<N, M>,
    x: &mut [f64; N],
) -> QpOutcome {
    let view = data.view();
    let key = DataKey::hashed(view);
    solve_keyed(
        view,
        key,
        g,
        Some(x0),
        false,
        lower,
        upper,
        max_iterations,
        &mut ws.lend(),
        x,
    )
}

/// The solve behind every entry point, on the kernel's views (`g`, `x0`, `x` of `n`
/// entries, `lower`, `upper` of `m`). `x0` is the unconstrained minimum, or `None` when the
/// caller has not computed it: it is then computed here if the solve needs it (the
/// structured kernel's warm start does not). `bounds_valid`: the caller has checked the bounds
/// as [`bounds_usable`] does (the law, whose rows take two pairs of bounds), so they are not
/// checked row by row again.
#[allow(clippy::too_many_arguments)]
pub(crate) fn solve_keyed(
    data: Data<'_>,
    key: DataKey,
    g: &[f64],
    x0: Option<&[f64]>,
    bounds_valid: bool,
    lower: &[f64],
    upper: &[f64],
    max_iterations: usize,
    ws: &mut Ws<'_>,
    x: &mut [f64],
) -> QpOutcome {
    debug_assert!(g.len() == data.n && x.len() == data.n);
    debug_assert!(x0.is_none_or(|x0| x0.len() == data.n));
    debug_assert!(lower.len() == ws.state.len() && upper.len() == ws.state.len());
    ws.know(data, key);
    let reuse = ws.meta.factored && ws.meta.key == key;
    ws.meta.factored = false;
    ws.meta.key = key;
    let structured = ws.meta.chain;
    if !reuse && !structured {
        ws.begin(data.j);
    }
    let usable = g.iter().all(|v| v.is_finite())
        && (bounds_valid
            || lower
                .iter()
                .zip(upper)
                .all(|(&lo, &up)| bounds_usable(lo, up)));
    // x = x₀ (the structured warm start places its point itself: x = 0 stands in).
    let start = |ws: &mut Ws<'_>, x: &mut [f64]| match x0 {
        Some(x0) => copy(x, x0),
        None => unconstrained_known(data, key, g, ws, x),
    };
    if usable && structured && reuse && x0.is_none() {
        x.fill(0.0);
    } else {
        start(ws, x);
    }
    let mut iterations = 0usize;
    let status = if usable && structured {
        match chain::run(
            data,
            g,
            lower,
            upper,
            max_iterations,
            reuse,
            ws,
            x,
            &mut iterations,
        ) {
            Some(status) => status,
            None => {
                // The structured kernel broke down: the general one solves afresh (and `H`,
                // which its factorization overwrites, is formed again next time). x₀ first,
                // while the data are still known: knowing them again would form `H` over
                // the general kernel's start.
                start(ws, x);
                ws.meta.chain = false;
                ws.meta.kinds_key = DataKey::None;
                ws.begin(data.j);
                run(data, lower, upper, max_iterations, ws, x, &mut iterations)
            }
        }
    } else if usable {
        if reuse && !restart(data, lower, upper, ws, x) {
            // Numerical trouble in the reused factorization: start afresh.
            ws.begin(data.j);
            start(ws, x);
        }
        run(data, lower, upper, max_iterations, ws, x, &mut iterations)
    } else {
        if structured {
            ws.clear();
        } else {
            ws.begin(data.j);
        }
        QpStatus::Infeasible
    };
    let status = if x.iter().all(|v| v.is_finite()) {
        status
    } else {
        x.fill(0.0);
        QpStatus::Infeasible
    };
    ws.meta.factored = status == QpStatus::Optimal;
    ws.remember();
    QpOutcome {
        status,
        iterations: u16::try_from(iterations).unwrap_or(u16::MAX),
        active: u16::try_from(ws.meta.q).unwrap_or(u16::MAX),
    }
}

/// Whether a row's bounds can be solved for: neither NaN, no lower bound of `+∞` or upper
/// bound of `−∞`, and `lower ≤ upper` up to rounding (equal-within-rounding rows pass).
#[inline]
pub(crate) fn bounds_usable(lo: f64, up: f64) -> bool {
    !lo.is_nan()
        && !up.is_nan()
        && lo != f64::INFINITY
        && up != f64::NEG_INFINITY
        && lo - up <= VIOLATION_TOL * (1.0 + fabs(lo) + fabs(up))
}

/// `to = from`, entry by entry (the two have the same length).
#[inline]
fn copy(to: &mut [f64], from: &[f64]) {
    for (t, f) in to.iter_mut().zip(from) {
        *t = *f;
    }
}

/// Warm start from the factorization of the last optimal active set (same data): with
/// `x = x₀` (the unconstrained minimum) on entry, move `x` to the minimum on the active set
/// and compute its multipliers; drop the constraints whose multiplier comes out negative (or
/// whose bound is gone) until every multiplier is nonnegative. The result is a valid
/// Goldfarb–Idnani start (active constraints at equality, `x` their constrained minimum,
/// multipliers ≥ 0). `false` when the numbers are unusable (the caller starts afresh).
///
/// With `JᵀN_A = Q₁R` (the factorization): `N_Aᵀ H⁻¹ N_A = RᵀR`, so for `w = b_A − N_Aᵀx₀`
/// the multipliers are `u = R⁻¹R⁻ᵀw` and the point is `x = x₀ + J Q₁ R⁻ᵀw`.
fn restart(data: Data<'_>, lower: &[f64], upper: &[f64], ws: &mut Ws<'_>, x: &mut [f64]) -> bool {
    let n = ws.n;
    ws.state.fill(None);
    // x = x₀ until the end: the running-sum rows read their values off once.
    ws.sum_up(x);
    loop {
        let q = ws.meta.q.min(n);
        // w (in ws.nv) = b_A − N_Aᵀx₀, with the one-sided normals n = ±a.
        let mut gone = None;
        for (k, (e, wk)) in ws.act.iter().zip(ws.nv.iter_mut()).take(q).enumerate() {
            let (Some(a), Some(&lo), Some(&up)) =
                (row_of(data.a, n, e.row), lower.get(e.row), upper.get(e.row))
            else {
                return false;
            };
            let (sign, b) = match e.side {
                Side::Lower => (1.0, lo),
                Side::Upper => (-1.0, -up),
            };
            if !b.is_finite() {
                gone = Some(k);
                break;
            }
            let kind = ws.kinds.get(e.row).copied().unwrap_or(RowKind::Dense);
            *wk = b - sign * summed_row(ws.sums, ws.sums_abs, kind, ws.meta.stride, a, x, 0.0).0;
        }
        if let Some(k) = gone {
            remove(ws, k);
            continue;
        }
        // y (in ws.z) = R⁻ᵀ w by forward substitution, row by row of R (each solved entry
        // is taken out of the later ones at once, over contiguous memory); u = R⁻¹ y.
        ws.z.fill(0.0);
        for i in 0..q {
            let (Some(row), Some(&s)) = (row_of(ws.r, n, i), ws.nv.get(i)) else {
                return false;
            };
            let diag = row.get(i).copied().unwrap_or(0.0);
            if diag == 0.0 {
                return false;
            }
            let yi = s / diag;
            if let Some(zi) = ws.z.get_mut(i) {
                *zi = yi;
            }
            let later = (i + 1).min(q)..q;
            if let (Some(rest), Some(r_rest)) = (ws.nv.get_mut(later.clone()), row.get(later)) {
                for (w, r) in rest.iter_mut().zip(r_rest) {
                    *w -= r * yi;
                }
            }
        }
        back_substitute(ws.r, n, ws.z, q, ws.u);
        if !ws.u.iter().take(q).all(|v| v.is_finite()) {
            return false;
        }
        // Drop the negative multipliers (from the back, so positions stay valid) and redo.
        let mut dropped = false;
        for k in (0..q).rev() {
            if ws.u.get(k).is_some_and(|&v| v < 0.0) {
                remove(ws, k);
                dropped = true;
            }
        }
        if dropped {
            continue;
        }
        // x = x₀ + J Q₁ y (the step accumulated in ws.d, column by column).
        ws.d.fill(0.0);
        for (col, &yk) in rows_of(ws.jqt, n).zip(ws.z.iter()).take(q) {
            for (di, ci) in ws.d.iter_mut().zip(col) {
                *di += ci * yk;
            }
        }
        let mut step: f64 = 0.0;
        for (xi, di) in x.iter_mut().zip(ws.d.iter()) {
            *xi += di;
            step = step.max(fabs(*di));
        }
        // The drift scale of the violation test, as after one primal step of that size.
        ws.meta.path = step;
        for e in ws.act.iter().take(q) {
            if let Some(st) = ws.state.get_mut(e.row) {
                *st = Some(e.side);
            }
        }
        return x.iter().all(|v| v.is_finite());
    }
}

/// What stopped the addition of one constraint before it became active.
enum Stop {
    IterationLimit,
    Infeasible,
}

/// The main loop after validation: warm list first, then most violated first.
fn run(
    data: Data<'_>,
    lower: &[f64],
    upper: &[f64],
    max_iterations: usize,
    ws: &mut Ws<'_>,
    x: &mut [f64],
    iterations: &mut usize,
) -> QpStatus {
    let n = ws.n;
    for w in 0..ws.meta.warm_len.min(n) {
        let Some(&e) = ws.warm.get(w) else {
            continue;
        };
        if !ws.warm_violated(data, ws.meta.stride, lower, upper, x, e) {
            continue;
        }
        if let Err(stop) = add(data, e, lower, upper, max_iterations, ws, x, iterations) {
            return stop.into();
        }
    }
    loop {
        let Some(e) = most_violated(data, lower, upper, ws, x) else {
            return QpStatus::Optimal;
        };
        if let Err(stop) = add(data, e, lower, upper, max_iterations, ws, x, iterations) {
            return stop.into();
        }
    }
}

impl From<Stop> for QpStatus {
    fn from(stop: Stop) -> Self {
        match stop {
            Stop::IterationLimit => QpStatus::IterationLimit,
            Stop::Infeasible => QpStatus::Infeasible,
        }
    }
}

/// `(aᵀx, Σ_j |a_j x_j| + ‖a‖₁ · path)`: the row's value and the scale of its rounding error
/// (`path` = Σ t ‖z‖∞ of the steps so far).
fn row_value(a: &[f64], x: &[f64], path: f64) -> (f64, f64) {
    // Four partial sums each, so that the sums are not one chain of dependent additions.
    let (mut ax, mut ax_abs, mut a_abs) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
    let (mut ca, mut cx) = (a.chunks_exact(LANES), x.chunks_exact(LANES));
    for (ac, xc) in (&mut ca).zip(&mut cx) {
        for (((s, t), u), (aj, xj)) in ax
            .iter_mut()
            .zip(ax_abs.iter_mut())
            .zip(a_abs.iter_mut())
            .zip(ac.iter().zip(xc))
        {
            let v = aj * xj;
            *s += v;
            *t += fabs(v);
            *u += fabs(*aj);
        }
    }
    let (mut tail, mut tail_abs, mut tail_a) = (0.0, 0.0, 0.0);
    for (aj, xj) in ca.remainder().iter().zip(cx.remainder()) {
        let v = aj * xj;
        tail += v;
        tail_abs += fabs(v);
        tail_a += fabs(*aj);
    }
    (
        lane_sum(ax) + tail,
        lane_sum(ax_abs) + tail_abs + (lane_sum(a_abs) + tail_a) * path,
    )
}

/// [`row_value`] by the row's kind: a unit row reads one entry, a running-sum row adds its
/// entries of `x` in column order (the same sums, in the same order, as
/// [`running_sums`]).
fn row_eval(kind: RowKind, stride: usize, a: &[f64], x: &[f64], path: f64) -> (f64, f64) {
    match kind {
        RowKind::Unit(c) => {
            let v = x.get(c).copied().unwrap_or(0.0);
            (v, fabs(v) + path)
        }
        RowKind::Sum { last, count } if stride > 0 => {
            let (mut ax, mut ax_abs) = (0.0, 0.0);
            for v in x.iter().skip(last % stride).step_by(stride).take(count) {
                ax += v;
                ax_abs += fabs(*v);
            }
            (ax, ax_abs + count as f64 * path)
        }
        _ => row_value(a, x, path),
    }
}

/// Running sums of `x` and `|x|` along a stride into `value`, `abs`: entry `c` sums the
/// entries `c`, `c − stride`, … of the first block, i.e. the value of the running-sum row
/// that ends at `c` (left as they were when `stride` is 0: no row reads them then).
fn running_sums(x: &[f64], stride: usize, value: &mut [f64], abs: &mut [f64]) {
    if stride == 0 {
        return;
    }
    if stride == 1 {
        // One chain: prefix sums, with the same additions in the same order.
        let (mut sum, mut sum_abs) = (0.0, 0.0);
        for ((v, a), &xc) in value.iter_mut().zip(abs.iter_mut()).zip(x) {
            sum += xc;
            sum_abs += fabs(xc);
            *v = sum;
            *a = sum_abs;
        }
        return;
    }
    for (c, &xc) in x.iter().enumerate() {
        let back = c.checked_sub(stride);
        let prev = back.and_then(|b| value.get(b)).copied().unwrap_or(0.0);
        let prev_abs = back.and_then(|b| abs.get(b)).copied().unwrap_or(0.0);
        if let (Some(v), Some(a)) = (value.get_mut(c), abs.get_mut(c)) {
            *v = prev + xc;
            *a = prev_abs + fabs(xc);
        }
    }
}

/// [`row_eval`] with the running-sum rows read off `sums`, `sums_abs` (the
/// [`running_sums`] of the same `x`).
#[inline]
fn summed_row(
    sums: &[f64],
    sums_abs: &[f64],
    kind: RowKind,
    stride: usize,
    a: &[f64],
    x: &[f64],
    path: f64,
) -> (f64, f64) {
    match kind {
        RowKind::Unit(c) => {
            let v = x.get(c).copied().unwrap_or(0.0);
            (v, fabs(v) + path)
        }
        RowKind::Sum { last, count } if stride > 0 => (
            sums.get(last).copied().unwrap_or(0.0),
            sums_abs.get(last).copied().unwrap_or(0.0) + count as f64 * path,
        ),
        _ => row_value(a, x, path),
    }
}

/// The violation `b − nᵀx` of side `side` of a row whose value is `(ax, scale)`, when it
/// exceeds the violation tolerance; `None` when the side holds (or has no bound).
fn side_violation(ax: f64, scale: f64, lower: f64, upper: f64, side: Side) -> Option<f64> {
    let (b, v) = match side {
        Side::Lower => (lower, lower - ax),
        Side::Upper => (upper, ax - upper),
    };
    // ±∞ on its own side means "no bound" (the wrong-signed infinities were rejected).
    let violated = b.is_finite() && v > VIOLATION_TOL * (1.0 + fabs(b) + scale);
    violated.then_some(v)
}

/// The most violated side among the rows with no active side, if any.
fn most_violated(
    data: Data<'_>,
    lower: &[f64],
    upper: &[f64],
    ws: &mut Ws<'_>,
    x: &[f64],
) -> Option<Entry> {
    let mut best: Option<(Entry, f64)> = None;
    ws.sum_up(x);
    let stride = ws.meta.stride;
    let rows = rows_of(data.a, data.n)
        .zip(lower)
        .zip(upper)
        .zip(ws.state.iter())
        .zip(ws.kinds.iter());
    for (i, ((((a, &lo), &up), st), kind)) in rows.enumerate() {
        if st.is_some() || (lo.is_infinite() && up.is_infinite()) {
            continue;
        }
        let (ax, scale) = summed_row(ws.sums, ws.sums_abs, *kind, stride, a, x, ws.meta.path);
        for side in [Side::Lower, Side::Upper] {
            if let Some(v) = side_violation(ax, scale, lo, up, side) {
                if best.is_none_or(|(_, bv)| v > bv) {
                    best = Some((Entry { row: i, side }, v));
                }
            }
        }
    }
    best.map(|(e, _)| e)
}

/// Goldfarb–Idnani steps for one violated constraint `p` until it is active (`Ok`), or the
/// problem proves infeasible, or the iteration budget runs out.
#[allow(clippy::too_many_arguments)]
fn add(
    data: Data<'_>,
    p: Entry,
    lower: &[f64],
    upper: &[f64],
    max_iterations: usize,
    ws: &mut Ws<'_>,
    x: &mut [f64],
    iterations: &mut usize,
) -> Result<(), Stop> {
    let n = ws.n;
    let (Some(a), Some(&lo), Some(&up)) =
        (row_of(data.a, n, p.row), lower.get(p.row), upper.get(p.row))
    else {
        return Err(Stop::Infeasible);
    };
    // The one-sided form nᵀx ≥ b.
    let (sign, b) = match p.side {
        Side::Lower => (1.0, lo),
        Side::Upper => (-1.0, -up),
    };
    let mut nnz = 0;
    for (i, (nj, aj)) in ws.nv.iter_mut().zip(a).enumerate() {
        *nj = sign * aj;
        if *aj != 0.0 {
            if let Some(slot) = ws.nz.get_mut(nnz) {
                *slot = i;
                nnz += 1;
            }
        }
    }
    // Rate rows (±e_i) and short prefix sums: gather the few entries instead of a dense dot.
    let sparse = 4 * nnz <= n;
    let kind = ws.kinds.get(p.row).copied().unwrap_or(RowKind::Dense);
    // Multiplier of p, built up over the dual steps.
    let mut u_p = 0.0;
    loop {
        if *iterations >= max_iterations {
            return Err(Stop::IterationLimit);
        }
        let q = ws.meta.q;
        let stride = ws.meta.stride;
        // d = (JQ)ᵀ n.
        let nz = ws.nz.get(..nnz).unwrap_or(&[]);
        for (dk, col) in ws.d.iter_mut().zip(rows_of(ws.jqt, n)) {
            *dk = if let (RowKind::Sum { last, .. }, 1) = (kind, stride) {
                // A running sum of consecutive moves: ± the sum of the column's head.
                sign * col.get(..=last).map_or(0.0, sum_slice)
            } else if sparse {
                nz.iter()
                    .map(|&i| {
                        col.get(i).copied().unwrap_or(0.0) * ws.nv.get(i).copied().unwrap_or(0.0)
                    })
                    .sum()
            } else {
                dot_slice(col, ws.nv)
            };
        }
        // z = J₂ d₂: the primal direction, orthogonal (in H) to the active normals.
        ws.z.fill(0.0);
        for (col, &dk) in rows_of(ws.jqt, n).zip(ws.d.iter()).skip(q) {
            for (zi, cj) in ws.z.iter_mut().zip(col) {
                *zi += cj * dk;
            }
        }
        let (d1, d2) = ws.d.split_at(q.min(ws.d.len()));
        let dz = dot_slice(d2, d2); // = zᵀn
        let dd = dot_slice(d1, d1) + dz;
        // r = R⁻¹ d₁: how the active multipliers change per unit of u_p.
        back_substitute(ws.r, n, ws.d, q, ws.rv);
        // Dual (partial) step: the first active multiplier to reach zero.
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
        // Full step: p holds with equality.
        let dependent = dz <= DEPENDENCE_TOL * DEPENDENCE_TOL * dd;
        let t2 = if dependent {
            f64::INFINITY
        } else {
            // After partial steps p may already hold; a zero step still adds it, keeping the
            // multiplier it has gathered.
            (b - sign * row_eval(kind, stride, a, x, 0.0).0).max(0.0) / dz
        };
        if t1 == f64::INFINITY && t2 == f64::INFINITY {
            // n = N r with r ≤ 0 (or n = 0) and nothing to drop: every x with the active
            // constraints has nᵀx ≤ rᵀb_A < b, Goldfarb–Idnani's certificate of infeasibility.
            return Err(Stop::Infeasible);
        }
        *iterations += 1;
        let t = t1.min(t2);
        take_step(ws, x, t, q, dependent);
        u_p += t;
        if t2 <= t1 {
            append(ws, p, u_p);
            return Ok(());
        }
        match drop_at {
            Some(k) => remove(ws, k),
            None => return Err(Stop::Infeasible),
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
            // diag ≠ 0 by the dependence test; guard anyway so no NaN can appear.
            *o = if diag != 0.0 { (di - s) / diag } else { 0.0 };
        }
    }
}

/// Make `p` active: rotate `d₂` onto its first entry (updating `JQ`), append `d[0..=q]` as
/// the new column of `R`.
/// The step of length `t`: x along z (unless the new constraint is dependent, a step in the
/// dual space only, which leaves x), the active multipliers along −r, kept ≥ 0; the path
/// length grows by t·‖z‖∞.
fn take_step(ws: &mut Ws<'_>, x: &mut [f64], t: f64, q: usize, dependent: bool) {
    if !dependent {
        let mut z_max: f64 = 0.0;
        for (xi, zi) in x.iter_mut().zip(ws.z.iter()) {
            *xi += t * zi;
            // (`max` without its NaN test: a NaN is not taken, as `max` would not take it.)
            let a = fabs(*zi);
            if a > z_max {
                z_max = a;
            }
        }
        ws.meta.path += t * z_max;
    }
    for (uk, rk) in ws.u.iter_mut().zip(ws.rv.iter()).take(q) {
        *uk = (*uk - t * rk).max(0.0);
    }
}

fn append(ws: &mut Ws<'_>, p: Entry, u_p: f64) {
    let n = ws.n;
    let q = ws.meta.q;
    if q >= n {
        return; // unreachable: a dependent constraint is never appended
    }
    for k in (q + 1..n).rev() {
        let (Some(&a), Some(&b)) = (ws.d.get(k - 1), ws.d.get(k)) else {
            continue;
        };
        let Some((c, s, h)) = givens(a, b) else {
            continue;
        };
        if let Some([dk1, dk]) =
            ws.d.get_mut(k - 1..=k)
                .and_then(|p| <&mut [f64; 2]>::try_from(p).ok())
        {
            *dk1 = h;
            *dk = 0.0;
        }
        rotate_rows(ws.jqt, n, k - 1, 0, n, c, s);
    }
    for (i, row) in rows_of_mut(ws.r, n).enumerate().take(q + 1) {
        if let (Some(rq), Some(&di)) = (row.get_mut(q), ws.d.get(i)) {
            *rq = di;
        }
    }
    if let (Some(uq), Some(aq)) = (ws.u.get_mut(q), ws.act.get_mut(q)) {
        *uq = u_p;
        *aq = p;
    }
    if let Some(st) = ws.state.get_mut(p.row) {
        *st = Some(p.side);
    }
    ws.meta.q = q + 1;
}

/// Drop the active constraint at list position `k`: delete column `k` of `R`, restore the
/// triangle with Givens rotations on rows (applied to the columns of `JQ`), shift the list.
fn remove(ws: &mut Ws<'_>, k: usize) {
    let n = ws.n;
    let q = ws.meta.q;
    if k >= q {
        return;
    }
    if let Some(e) = ws.act.get(k) {
        if let Some(st) = ws.state.get_mut(e.row) {
            *st = None;
        }
    }
    // Shift columns k+1..q of R one place left (row i holds columns i.. only, so it shifts
    // from column max(k + 1, i)), and the list with them; column q − 1 is left stale.
    for (i, row) in rows_of_mut(ws.r, n).enumerate().take(q) {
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
    // R is now upper Hessenberg in columns k..q−1: zero the subdiagonal.
    for j in k..q - 1 {
        let a = entry(ws.r, n, j, j).unwrap_or(0.0);
        let b = entry(ws.r, n, j + 1, j).unwrap_or(0.0);
        let Some((c, s, _)) = givens(a, b) else {
            continue;
        };
        rotate_rows(ws.r, n, j, j, q - 1, c, s);
        rotate_rows(ws.jqt, n, j, 0, n, c, s);
    }
    ws.meta.q = q - 1;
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

/// Every element one place left, the last left as it was (an empty slice stays empty).
fn shift_left<T: Copy>(seg: &mut [T]) {
    if seg.len() > 1 {
        seg.copy_within(1.., 0);
    }
}

/// Rows `(j, j+1)` of the flat `n`-column matrix `m`, columns `from..to` ←
/// `(c m_j + s m_{j+1}, −s m_j + c m_{j+1})`. On `(J Q)ᵀ` (all columns) it rotates columns
/// `(j, j+1)` of `J Q`.
fn rotate_rows(m: &mut [f64], n: usize, j: usize, from: usize, to: usize, c: f64, s: f64) {
    let Some(pair) = j
        .checked_mul(n)
        .and_then(|start| m.get_mut(start..start.checked_add(2 * n)?))
    else {
        return;
    };
    let Some((top, bottom)) = pair.split_at_mut_checked(n) else {
        return;
    };
    for (a, b) in top.iter_mut().zip(bottom.iter_mut()).take(to).skip(from) {
        let (x, y) = (*a, *b);
        *a = c * x + s * y;
        *b = -s * x + c * y;
    }
}

/// The largest magnitude of `v` (0 when empty; NaN entries are not taken, as `f64::max`
/// would not take them, without its NaN test).
#[inline]
fn max_abs<'a>(v: impl Iterator<Item = &'a f64>) -> f64 {
    let mut m = 0.0;
    for x in v {
        let a = fabs(*x);
        if a > m {
            m = a;
        }
    }
    m
}

/// Partial sums of the dot products (independent chains of additions; the compiler keeps
/// them in vector registers).
const LANES: usize = 4;

#[inline]
fn lane_sum([a, b, c, d]: [f64; LANES]) -> f64 {
    (a + b) + (c + d)
}

/// `Σ a_i`, in [`LANES`] partial sums.
#[inline]
fn sum_slice(a: &[f64]) -> f64 {
    let mut acc = [0.0; LANES];
    let mut chunks = a.chunks_exact(LANES);
    for c in &mut chunks {
        for (s, v) in acc.iter_mut().zip(c) {
            *s += v;
        }
    }
    lane_sum(acc) + chunks.remainder().iter().sum::<f64>()
}

/// `Σ a_i b_i` for slices of the same length, in [`LANES`] partial sums.
#[inline]
fn dot_slice(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; LANES];
    let (mut ca, mut cb) = (a.chunks_exact(LANES), b.chunks_exact(LANES));
    for (x, y) in (&mut ca).zip(&mut cb) {
        for (s, (xi, yi)) in acc.iter_mut().zip(x.iter().zip(y)) {
            *s += xi * yi;
        }
    }
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    lane_sum(acc) + tail
}
