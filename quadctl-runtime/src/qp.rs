//! Dual active-set QP kernel (Goldfarb–Idnani) for the condensed MPC's bounded moves.
//!
//! Solves
//!
//! ```text
//! min ½ xᵀ H x + gᵀ x   s.t.   lower_i ≤ a_iᵀ x ≤ upper_i,   i = 0..M
//! ```
//!
//! for the one problem class the code generator emits ([`BoundedMoves`]): the variables are
//! the moves of the inputs over the control horizon, ordered by move (`x_c` is input
//! `c mod s`'s move `c div s`, `s` the number of inputs), and the rows are, in this order, a
//! block of `N` bounds on the moves (`a_i = e_i`, when [`BoundedMoves::du`]) and a block of
//! `N` bounds on their running sums (`a_i` sums the moves of row `i`'s input up to row `i`'s
//! move, when [`BoundedMoves::u`]). The rows are never stored: a row's kind follows from its
//! index. An infinite bound means "no bound on that side".
//!
//! # Method
//!
//! Goldfarb & Idnani (1983), as in quadprog's `qpgen2` and DAQP's dual view: from a start on
//! an active set (its constrained minimum, multipliers ≥ 0) repeatedly pick the most violated
//! constraint, step in the primal and dual spaces until it holds with equality, and drop
//! active constraints whose multipliers would turn negative on the way. Each side of a row is
//! the one-sided constraint `nᵀx ≥ b` with `n = a, b = lower` (lower side) or `n = −a,
//! b = −upper` (upper side). The linear algebra of an active set of bounds on moves and on
//! their running sums is read off its structure (the private module `qp::chain`): one small
//! system per step, with one unknown per group of moves the active bounds leave free, whose
//! Cholesky factor is kept and updated from step to step.
//!
//! The method is exact: at [`QpStatus::Optimal`] the KKT conditions hold up to rounding. Two
//! tolerances guard against rounding; neither makes the answer approximate:
//! - [`VIOLATION_TOL`]: a side counts as violated when `b − nᵀx > VIOLATION_TOL · (1 + |b| +
//!   Σ_j |a_ij x_j| + ‖a_i‖₁ · Σ_k t_k ‖z_k‖∞)`, i.e. beyond the rounding error of evaluating
//!   `a_iᵀx` and the drift the primal steps `t_k z_k` of this solve left in it. A row with one
//!   side active is never tested on its other side (with `lower ≤ upper` that side holds).
//! - [`NOISE_TOL`]: an entry of the dual step direction `r` counts as positive only above
//!   `NOISE_TOL · ‖r‖∞`; rounding noise in `r` would otherwise give absurd dual steps.
//!
//! In f32 both tolerances are 1.7e-5 (scaled by [`crate::Real::TOL_SCALE`]).
//!
//! Whether a candidate row is linearly dependent on the active ones is structural (no
//! tolerance): see the module `chain`.
//!
//! # Starts
//!
//! A cold start begins from a guessed active set (the moves that follow the unconstrained
//! minimum's running sums within the bounds), made a valid start by taking the minimum on it
//! and dropping rows of negative multiplier. The workspace remembers the active set (rows,
//! sides, order) at the end of each solve and, when that solve was optimal, its structure,
//! for the same data (known by their address: `'static` data cannot change); the next solve
//! starts from the minimum on that set the same way, without the unconstrained minimum, so
//! the generated laws go to the solver at once when a nonempty set is remembered, and test
//! the unconstrained minimum against the bounds first otherwise; a solve that was not optimal
//! leaves nothing to start from. Every later step is a regular Goldfarb–Idnani step,
//! so the optimum (unique, H being positive definite) is the same from any start.
//! [`QpWorkspace::reset`] forgets the set.
//!
//! # Iterations and fallbacks
//!
//! One iteration is one step of the method: a constraint added, or one dropped (with or without
//! a primal move). Moving to the minimum on a start's active set is not counted. When
//! `max_iterations` steps have been taken and a constraint is still violated, [`solve`]
//! returns [`QpStatus::IterationLimit`] with `x` at the current iterate, which satisfies the
//! constraints active at that point but not necessarily the others; a numerical breakdown
//! (a reduced system that is not numerically positive definite) returns
//! [`QpStatus::Breakdown`] with `x` the unconstrained minimum and the workspace reset. The
//! generated controller then applies [`clip_first_move`] to the first move.
//!
//! # Safety of the kernel
//!
//! No allocation, no `unsafe`, no panic (every data-dependent index goes through `get`), and
//! `x` is always finite on return: a non-finite `g`, a NaN bound, a lower bound of `+∞`, an
//! upper bound of `−∞`, `lower > upper` or data of the wrong sizes are reported as
//! [`QpStatus::Infeasible`] up front, and a non-finite `x` is reported as `Infeasible` with
//! `x = 0`. `data` (the build-time constants) is assumed finite.
//!
//! # Sizes
//!
//! One implementation serves two callers: the generated laws, whose data and workspaces are
//! sized at compile time ([`BoundedMoves`], [`QpWorkspace`]), and the host-side laws run from
//! a design held in memory, whose sizes are known at run time only (`HeapQp`, with the
//! `alloc` feature, which also computes the data from `J` as the code generator does). Both
//! lend the same kernel flat row-major views of their storage, so both run the same
//! operations in the same order and give the same bits.
//!
//! The kernel is generic over its float type ([`crate::Real`]): f64, or f32 for a
//! single-precision build (`precision = "f32"`), whose data the generator rounds from the
//! f64 design.
//!
//! The general dense Goldfarb–Idnani kernel (any rows, any `J`) is the tests' oracle: the
//! module `dense`, with the `oracle` feature or in this crate's tests.

pub(crate) mod chain;
#[cfg(any(test, feature = "oracle"))]
pub mod dense;
#[cfg(test)]
mod tests;

use crate::real::{tol, Real};
#[cfg(feature = "alloc")]
use alloc::boxed::Box;
#[cfg(any(test, feature = "alloc"))]
use alloc::{vec, vec::Vec};
use chain::{Chains, Col, Dir, Ix, Run, COL, DIR, RUN};
use core::fmt;

/// Relative tolerance of the violation test (see the module documentation), in f64; scaled by
/// [`crate::Real::TOL_SCALE`] in f32.
pub const VIOLATION_TOL: f64 = 1e-12;

/// The largest entry of `H · H⁻¹ − I` that `HeapQp::new` (feature `alloc`) accepts,
/// relative to `n · max|H| · max|H⁻¹|` (which bounds that product's rounding; a design's
/// `J·Jᵀ` is off by 5e-17 of it at the take-off's `cond(H) = 7e5`).
pub const INVERSE_TOL: f64 = 1e-12;

/// Relative threshold for positive entries of the dual step direction (see the module
/// documentation), in f64; scaled by [`crate::Real::TOL_SCALE`] in f32.
pub const NOISE_TOL: f64 = 1e-12;

/// The build-time data of a bounded-moves QP (see the module documentation), as the code
/// generator emits it: everything the kernel needs, nothing it must derive.
#[derive(Debug, Clone, Copy)]
pub struct BoundedMoves<'a, const N: usize, F = f64> {
    /// `H`, row-major (symmetric).
    pub h: &'a [[F; N]; N],
    /// `H⁻¹`, row-major: the unconstrained minimum is `−H⁻¹g` ([`unconstrained`]).
    pub inverse: &'a [[F; N]; N],
    /// The Cholesky factor `L` of the reduced Hessian with every move free (see the module
    /// `chain`), its lower triangle packed by rows: row `i` is `start[i(i+1)/2..][..=i]`,
    /// `N(N+1)/2` entries, each diagonal entry stored as its reciprocal `1/L_ii` (the solves
    /// multiply instead of dividing). `structure` (feature `alloc`) computes it.
    pub start: &'a [F],
    /// Inputs per move: the stride of the running sums (`x_c, x_{c+s}, …` are one input's
    /// moves).
    pub inputs: usize,
    /// Whether rows `0..N` bound the moves.
    pub du: bool,
    /// Whether the next `N` rows bound the running sums of the moves.
    pub u: bool,
}

impl<const N: usize, F: Real> BoundedMoves<'_, N, F> {
    /// The flat view the kernel works on.
    pub(crate) fn view(&self) -> Data<'_, F> {
        Data {
            h: self.h.as_flattened(),
            inverse: self.inverse.as_flattened(),
            start: self.start,
            ch: Chains::new(N, self.inputs, self.du, self.u),
        }
    }
}

/// A QP's data as flat row-major slices (`H` and `H⁻¹`, `n × n`, and the packed start
/// factor) and its rows' structure.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Data<'a, F = f64> {
    h: &'a [F],
    inverse: &'a [F],
    start: &'a [F],
    pub(crate) ch: Chains,
}

impl<F> Data<'_, F> {
    /// Whether the slices have the sizes of `ch` and `m` rows.
    fn fits(&self, m: usize) -> bool {
        let n = self.ch.n;
        n <= chain::MAX_MOVES
            && n.checked_mul(n) == Some(self.h.len())
            && self.inverse.len() == self.h.len()
            && chain::tri(n) == self.start.len()
            && self.ch.rows() == m
    }
}

/// The address that identifies `'static` data (or the data a [`HeapQp`] owns): their
/// contents can never change and their memory is never reused.
#[inline]
pub(crate) fn key_of<F: Real>(data: Data<'_, F>) -> usize {
    data.h.as_ptr() as usize
}

/// The rows of a flat row-major matrix with `n` columns (none when `n` is 0).
#[inline]
fn rows_of<F: Real>(m: &[F], n: usize) -> core::slice::ChunksExact<'_, F> {
    // A zero-width matrix has no rows; `max(1)` keeps `chunks_exact` from its panic path.
    m.get(..if n == 0 { 0 } else { m.len() })
        .unwrap_or(&[])
        .chunks_exact(n.max(1))
}

/// Row `i` of a flat row-major matrix with `n` columns.
#[inline]
fn row_of<F: Real>(m: &[F], n: usize, i: usize) -> Option<&[F]> {
    m.get(i.checked_mul(n)?..i.checked_add(1)?.checked_mul(n)?)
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
    /// iterate (the unconstrained minimum for unusable inputs), or zero when it is not finite.
    Infeasible,
    /// The kernel's numbers broke down (a reduced Hessian not numerically positive definite);
    /// `x` is the unconstrained minimum and the workspace is reset.
    Breakdown,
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
    row: Ix,
    side: Side,
}

const NO_ENTRY: Entry = Entry {
    row: Ix::ZERO,
    side: Side::Lower,
};

/// The scalars of a workspace (its arrays are in [`Workspace`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Meta<F> {
    /// Σ t ‖z‖∞ over the primal steps of this solve (scales the violation tolerance).
    path: F,
    /// Number of active constraints (`q ≤ N`).
    q: usize,
    /// Whether `act[..q]` is an optimal active set of the data identified by `key`, a start
    /// for the next solve.
    factored: bool,
    /// The data the workspace last solved (see [`key_of`]).
    key: Option<usize>,
    /// The reduced factor's number of columns (`dirs[..reduced]`, the factor in `r`).
    reduced: usize,
    /// Updates of `product` since it was last formed in full (`None`: not formed for the
    /// data identified by `key`).
    product_age: Option<u32>,
    /// The number of free runs when `cols`, `runs` and the reduced factor are those of
    /// `act[..q]` (kept from one solve to the next); `None` when they must be formed again.
    built: Option<usize>,
    /// The first column of the reduced factor the last change appended or formed again (the
    /// columns before it have the directions they had).
    fresh: usize,
}

impl<F: Real> Meta<F> {
    /// Nothing solved yet.
    const NEW: Self = Meta {
        path: F::ZERO,
        q: 0,
        factored: false,
        key: None,
        reduced: 0,
        product_age: None,
        built: None,
        fresh: 0,
    };

    /// Forget the active set, its structure and the kept product.
    fn reset(&mut self, state: &mut [Option<Side>]) {
        self.product_age = None;
        self.q = 0;
        self.built = None;
        self.factored = false;
        state.fill(None);
    }
}

/// Where a workspace and a scratch keep their arrays: sized at compile time ([`Fixed`]) or
/// on the heap (`Heap`, with the `alloc` feature). One definition of each serves both.
pub trait Storage {
    /// One value per move.
    type Moves<T: Copy + fmt::Debug>: AsMut<[T]> + AsRef<[T]> + Clone + fmt::Debug;
    /// One value per constraint row.
    type Rows<T: Copy + fmt::Debug>: AsMut<[T]> + AsRef<[T]> + Clone + fmt::Debug;
    /// The packed reduced factor.
    type Packed<T: Copy + fmt::Debug>: AsMut<[T]> + Clone + fmt::Debug;
}

/// Arrays of `N` moves, `M` rows and `L = N(N+1)/2` packed entries (a solve with another `L`
/// reports [`QpStatus::Infeasible`]).
#[derive(Debug, Clone, Copy)]
pub struct Fixed<const N: usize, const M: usize, const L: usize>;

impl<const N: usize, const M: usize, const L: usize> Storage for Fixed<N, M, L> {
    type Moves<T: Copy + fmt::Debug> = [T; N];
    type Rows<T: Copy + fmt::Debug> = [T; M];
    type Packed<T: Copy + fmt::Debug> = [T; L];
}

/// Boxed slices sized when the QP is built.
#[cfg(feature = "alloc")]
#[derive(Debug, Clone, Copy)]
pub struct Heap;

#[cfg(feature = "alloc")]
impl Storage for Heap {
    type Moves<T: Copy + fmt::Debug> = Box<[T]>;
    type Rows<T: Copy + fmt::Debug> = Box<[T]>;
    type Packed<T: Copy + fmt::Debug> = Box<[T]>;
}

/// What [`solve`] keeps of one QP from one solve to the next: the warm-start active set, its
/// structure and factor. It lives inside the controller, not on the stack; the per-solve
/// scratch is a [`Scratch`].
#[derive(Debug, Clone)]
pub struct Workspace<S: Storage, F: Real = f64> {
    /// The reduced factor (lower triangle packed by rows, diagonal inverted, `p` rows used).
    r: S::Packed<F>,
    /// Multipliers of the active constraints (nonnegative), in active-list order.
    u: S::Moves<F>,
    /// Active list, in the order the constraints were added.
    act: S::Moves<Entry>,
    /// Which side of each row is active, if any.
    state: S::Rows<Option<Side>>,
    /// Each move's place in the active set's runs.
    cols: S::Moves<Col>,
    /// The runs.
    runs: S::Moves<Run>,
    /// The directions of the reduced factor's columns.
    dirs: S::Moves<Dir>,
    /// The last point on an active set, kept from solve to solve.
    point: S::Moves<F>,
    /// `H` times `point`.
    product: S::Moves<F>,
    /// Counts, flags and the identity of the data.
    meta: Meta<F>,
}

/// The workspace of the generated laws: `N` variables, `M` rows, `L = N(N+1)/2`.
pub type QpWorkspace<const N: usize, const M: usize, const L: usize, F = f64> =
    Workspace<Fixed<N, M, L>, F>;

/// The scratch of a solve and of a bounded step (nothing in it outlives one): one serves
/// every QP of a law, solved one after the other, beside their [`Workspace`]s.
#[derive(Debug, Clone)]
pub struct Scratch<S: Storage, F: Real = f64> {
    /// A vector over the moves (a gradient, a normal, bounds by column).
    nv: S::Moves<F>,
    /// The reduced system's right-hand side and solution.
    d: S::Moves<F>,
    /// Primal step direction.
    z: S::Moves<F>,
    /// Dual step direction.
    rv: S::Moves<F>,
    /// Running sums of `x` along the stride.
    sums: S::Moves<F>,
    /// The running sums of `|x|`, or a point on the active set.
    sums_abs: S::Moves<F>,
    /// The bounded step's unconstrained moves.
    moves: S::Moves<F>,
    /// The bounded step's iterate.
    iterate: S::Moves<F>,
    /// The bounded step's row bounds.
    lower: S::Rows<F>,
    /// See `lower`.
    upper: S::Rows<F>,
}

/// The scratch of the generated laws: `N` variables, `M` rows.
pub type QpScratch<const N: usize, const M: usize, F = f64> = Scratch<Fixed<N, M, 0>, F>;

impl<const N: usize, const M: usize, const L: usize, F: Real> Default
    for Scratch<Fixed<N, M, L>, F>
{
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize, const M: usize, const L: usize, F: Real> Scratch<Fixed<N, M, L>, F> {
    /// Scratch for QPs of `N` variables and `M` rows.
    pub const fn new() -> Self {
        Scratch {
            nv: [F::ZERO; N],
            d: [F::ZERO; N],
            z: [F::ZERO; N],
            rv: [F::ZERO; N],
            sums: [F::ZERO; N],
            sums_abs: [F::ZERO; N],
            moves: [F::ZERO; N],
            iterate: [F::ZERO; N],
            lower: [F::ZERO; M],
            upper: [F::ZERO; M],
        }
    }
}

/// A workspace lent to the kernel as slices, with the data's `H`, start factor and rows.
pub(crate) struct Ws<'a, F = f64> {
    ch: Chains,
    h: &'a [F],
    pub(crate) inverse: &'a [F],
    start: &'a [F],
    r: &'a mut [F],
    u: &'a mut [F],
    nv: &'a mut [F],
    d: &'a mut [F],
    z: &'a mut [F],
    rv: &'a mut [F],
    sums: &'a mut [F],
    sums_abs: &'a mut [F],
    act: &'a mut [Entry],
    state: &'a mut [Option<Side>],
    cols: &'a mut [Col],
    runs: &'a mut [Run],
    dirs: &'a mut [Dir],
    point: &'a mut [F],
    product: &'a mut [F],
    meta: &'a mut Meta<F>,
}

impl<const N: usize, const M: usize, const L: usize, F: Real> Default
    for Workspace<Fixed<N, M, L>, F>
{
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize, const M: usize, const L: usize, F: Real> Workspace<Fixed<N, M, L>, F> {
    /// An empty workspace (no warm-start data).
    pub const fn new() -> Self {
        Workspace {
            r: [F::ZERO; L],
            u: [F::ZERO; N],
            act: [NO_ENTRY; N],
            state: [None; M],
            cols: [COL; N],
            runs: [RUN; N],
            dirs: [DIR; N],
            point: [F::ZERO; N],
            product: [F::ZERO; N],
            meta: Meta::NEW,
        }
    }
}

impl<S: Storage, F: Real> Workspace<S, F> {
    /// The workspace and `scratch` as the kernel's slices, with `data`.
    pub(crate) fn lend<'a, T: Storage>(
        &'a mut self,
        data: Data<'a, F>,
        t: &'a mut Scratch<T, F>,
    ) -> (Ws<'a, F>, StepScratch<'a, F>) {
        let ws = Ws {
            ch: data.ch,
            h: data.h,
            inverse: data.inverse,
            start: data.start,
            r: self.r.as_mut(),
            u: self.u.as_mut(),
            nv: t.nv.as_mut(),
            d: t.d.as_mut(),
            z: t.z.as_mut(),
            rv: t.rv.as_mut(),
            sums: t.sums.as_mut(),
            sums_abs: t.sums_abs.as_mut(),
            act: self.act.as_mut(),
            state: self.state.as_mut(),
            cols: self.cols.as_mut(),
            runs: self.runs.as_mut(),
            dirs: self.dirs.as_mut(),
            point: self.point.as_mut(),
            product: self.product.as_mut(),
            meta: &mut self.meta,
        };
        let step = StepScratch {
            moves: t.moves.as_mut(),
            iterate: t.iterate.as_mut(),
            lower: t.lower.as_mut(),
            upper: t.upper.as_mut(),
        };
        (ws, step)
    }

    /// Forget the warm-start active set (the next solve is a cold start).
    pub fn reset(&mut self) {
        self.meta.reset(self.state.as_mut());
    }

    /// The active set at the end of the last solve, in the order the constraints were added:
    /// `(row, side)`.
    pub fn active(&self) -> impl Iterator<Item = (usize, Side)> + '_ {
        self.act
            .as_ref()
            .iter()
            .take(self.meta.q)
            .map(|e| (e.row.get(), e.side))
    }

    /// The multipliers λ ≥ 0 of [`active`](Self::active), in the same order. At the optimum
    /// `H x + g = Σ_lower λ a_i − Σ_upper λ a_i`.
    pub fn multipliers(&self) -> impl Iterator<Item = F> + '_ {
        self.u.as_ref().iter().take(self.meta.q).copied()
    }
}

impl<F: Real> Ws<'_, F> {
    /// Whether the next solve of the data identified by `key` starts from a remembered
    /// nonempty optimal active set, which does not need the unconstrained minimum.
    pub(crate) fn warm_start(&self, key: usize) -> bool {
        self.meta.factored && self.meta.q > 0 && self.meta.key == Some(key)
    }
}

/// A QP whose sizes are known at run time only, with its data and workspace on the heap:
/// the bounded law of a design held in memory, in `F`. It runs the kernel the generated laws
/// run (with `'static` data of the same values it gives the same bits, warm start included).
#[cfg(feature = "alloc")]
#[derive(Debug, Clone)]
pub struct HeapQp<F: Real = f64> {
    ch: Chains,
    h: Box<[F]>,
    inverse: Box<[F]>,
    start: Box<[F]>,
    ws: Workspace<Heap, F>,
    scratch: Scratch<Heap, F>,
}

/// The scratch of one bounded step (see [`crate::law`]): the unconstrained moves and the
/// iterate (the QP's variables), the row bounds (its rows).
pub(crate) struct StepScratch<'a, F = f64> {
    pub(crate) moves: &'a mut [F],
    pub(crate) iterate: &'a mut [F],
    pub(crate) lower: &'a mut [F],
    pub(crate) upper: &'a mut [F],
}

/// The packed start factor of a bounded-moves QP with the Hessian `h` (`n × n`, row-major,
/// symmetric), `inputs` inputs per move and the rows `du`, `u` (see [`BoundedMoves`]): what
/// the code generator emits besides `H`. `None` when `h` is not square, finite and symmetric,
/// or the reduced Hessian is not numerically positive definite.
#[cfg(any(test, feature = "alloc"))]
pub fn structure(h: &[f64], n: usize, inputs: usize, du: bool, u: bool) -> Option<Vec<f64>> {
    let square = n > 0 && n <= chain::MAX_MOVES && h.len() == n.checked_mul(n)?;
    let symmetric = (0..h.len()).all(|k| h.get(k) == h.get(k % n * n + k / n));
    if !square || !symmetric || !h.iter().all(|v| v.is_finite()) {
        return None;
    }
    let ch = Chains::new(n, inputs, du, u);
    let mut dirs = vec![DIR; n];
    chain::start_dirs(&mut dirs, ch);
    let mut start = vec![0.0; chain::tri(n)];
    chain::factor(h, &dirs, &mut start, n, n).then_some(start)
}

#[cfg(feature = "alloc")]
impl<F: Real> HeapQp<F> {
    /// The QP with the Hessian `h` and its inverse (`n × n` for some `n`, row-major,
    /// symmetric), `inputs` inputs per move and the rows `du`, `u` (see [`BoundedMoves`]), its
    /// start factor computed by [`structure`] in f64, all rounded to `F` as the code generator
    /// emits them; `None` when that fails or `inverse` is not `H⁻¹` (`H · inverse` off the
    /// identity by more than [`INVERSE_TOL`] of its scale in an entry).
    pub fn new(h: Vec<f64>, inverse: &[f64], inputs: usize, du: bool, u: bool) -> Option<Self> {
        let n = (h.len() as f64).sqrt() as usize;
        // Entry k of H · inverse less the identity's (row k / n of H, column k % n).
        let off = |k: usize| {
            let (row, column) = (h.iter().skip(k / n * n).take(n), inverse.iter().skip(k % n));
            let dot: f64 = row.zip(column.step_by(n.max(1))).map(|(a, b)| a * b).sum();
            (dot - f64::from(u8::from(k / n == k % n))).abs()
        };
        let tolerance = INVERSE_TOL * n as f64 * max_abs(h.iter()) * max_abs(inverse.iter());
        let fits = inverse.len() == h.len() && (0..h.len()).all(|k| off(k) <= tolerance);
        let start = structure(&h, n, inputs, du, u)
            .filter(|_| fits)?
            .into_iter()
            .map(F::from_f64);
        let ch = Chains::new(n, inputs, du, u);
        let (m, zero) = (ch.rows(), vec![F::ZERO; n].into_boxed_slice());
        let ws = Workspace {
            r: vec![F::ZERO; chain::tri(n)].into_boxed_slice(),
            u: zero.clone(),
            act: vec![NO_ENTRY; n].into_boxed_slice(),
            state: vec![None; m].into_boxed_slice(),
            cols: vec![COL; n].into_boxed_slice(),
            runs: vec![RUN; n].into_boxed_slice(),
            dirs: vec![DIR; n].into_boxed_slice(),
            point: zero.clone(),
            product: zero.clone(),
            meta: Meta::NEW,
        };
        let scratch = Scratch {
            nv: zero.clone(),
            d: zero.clone(),
            z: zero.clone(),
            rv: zero.clone(),
            sums: zero.clone(),
            sums_abs: zero.clone(),
            moves: zero.clone(),
            iterate: zero,
            lower: vec![F::ZERO; m].into_boxed_slice(),
            upper: vec![F::ZERO; m].into_boxed_slice(),
        };
        Some(HeapQp {
            ch,
            h: h.into_iter().map(F::from_f64).collect(),
            inverse: inverse.iter().map(|&v| F::from_f64(v)).collect(),
            start: start.collect(),
            ws,
            scratch,
        })
    }

    /// The workspace: its active set and multipliers.
    pub fn workspace(&self) -> &Workspace<Heap, F> {
        &self.ws
    }

    /// Forget the warm-start active set (the next solve is a cold start).
    pub fn reset(&mut self) {
        self.ws.reset();
    }

    /// The data and the workspace as the kernel's views, with the bounded step's scratch.
    pub(crate) fn lend_step(&mut self) -> (Data<'_, F>, Ws<'_, F>, StepScratch<'_, F>) {
        let data = Data {
            h: &self.h,
            inverse: &self.inverse,
            start: &self.start,
            ch: self.ch,
        };
        let (ws, scratch) = self.ws.lend(data, &mut self.scratch);
        (data, ws, scratch)
    }

    /// The unconstrained minimum `x = −H⁻¹g` (`g`, `x` of `n` entries).
    pub fn unconstrained(&self, g: &[F], x: &mut [F]) {
        minimum(&self.inverse, g, x);
    }

    /// [`solve`] on this QP (`g`, `x` of `n` entries, `lower`, `upper` of one per row: `n`
    /// for each of `du`, `u`; other lengths are reported as [`QpStatus::Infeasible`]).
    pub fn solve(
        &mut self,
        g: &[F],
        lower: &[F],
        upper: &[F],
        max_iterations: usize,
        x: &mut [F],
    ) -> QpOutcome {
        let (data, mut ws, _) = self.lend_step();
        solve_keyed(
            data,
            key_of(data),
            g,
            None,
            false,
            lower,
            upper,
            max_iterations,
            &mut ws,
            x,
        )
    }
}

/// `x = −H⁻¹ g`: the unconstrained minimum of ½ xᵀHx + gᵀx.
pub fn unconstrained<const N: usize, F: Real>(
    data: &BoundedMoves<'_, N, F>,
    g: &[F; N],
    x: &mut [F; N],
) {
    minimum(data.inverse.as_flattened(), g, x);
}

/// `x = −H⁻¹ g` for `H⁻¹` = `inverse` (row-major, `g.len()` columns).
pub(crate) fn minimum<F: Real>(inverse: &[F], g: &[F], x: &mut [F]) {
    for (xi, row) in x.iter_mut().zip(rows_of(inverse, g.len())) {
        *xi = -dot_slice(row, g);
    }
}

/// The fallback for the first move when the QP is not solved to optimality: clip
/// `Δu = x0` to `[du_min, du_max]`, then clip `u_prev + Δu` to `[u_min, u_max]`, and return the
/// resulting `Δu`. When the two conflict (the rate bound cannot reach the u range), the u bound
/// wins: absolute limits protect the actuator, the rate bound is a comfort limit. A non-finite
/// `x0` is treated as 0 (hold the input). With finite `u_prev` and `u_min ≤ u_max` the result
/// always puts `u_prev + Δu` in `[u_min, u_max]`.
pub fn clip_first_move<F: Real>(x0: F, u_prev: F, du_min: F, du_max: F, u_min: F, u_max: F) -> F {
    let x0 = if x0.is_finite() { x0 } else { F::ZERO };
    // max/min (not clamp): they ignore NaN bounds and never panic on crossed bounds.
    let du = x0.max(du_min).min(du_max);
    let u = (u_prev + du).max(u_min).min(u_max);
    let du = u - u_prev;
    if du.is_finite() {
        du
    } else {
        F::ZERO
    }
}

/// Solve the QP (see the module documentation), warm-started from `ws`'s remembered active
/// set. `x` receives the optimum, or the current iterate when the solve stops early. `data`
/// is `'static` (the generated constants): the workspace knows it by its address.
pub fn solve<const N: usize, const M: usize, const L: usize, F: Real>(
    data: &'static BoundedMoves<'static, N, F>,
    g: &[F; N],
    lower: &[F; M],
    upper: &[F; M],
    max_iterations: usize,
    ws: &mut QpWorkspace<N, M, L, F>,
    x: &mut [F; N],
) -> QpOutcome {
    let view = data.view();
    // (Scratch on the stack: the generated laws share one beside their workspaces.)
    let mut scratch = QpScratch::<N, M, F>::new();
    let (mut lent, _) = ws.lend(view, &mut scratch);
    solve_keyed(
        view,
        key_of(view),
        g,
        None,
        false,
        lower,
        upper,
        max_iterations,
        &mut lent,
        x,
    )
}

/// The solve behind every entry point, on the kernel's views (`g`, `x0`, `x` of `n`
/// entries, `lower`, `upper` of `m`). `x0` is the unconstrained minimum, or `None` when the
/// caller has not computed it: it is then computed here if the solve needs it (a warm start
/// does not). `bounds_valid`: the caller has checked the bounds as [`bounds_usable`] does
/// (the law, whose rows take two pairs of bounds), so they are not checked row by row again.
#[allow(clippy::too_many_arguments)]
pub(crate) fn solve_keyed<F: Real>(
    data: Data<'_, F>,
    key: usize,
    g: &[F],
    x0: Option<&[F]>,
    bounds_valid: bool,
    lower: &[F],
    upper: &[F],
    max_iterations: usize,
    ws: &mut Ws<'_, F>,
    x: &mut [F],
) -> QpOutcome {
    let n = data.ch.n;
    let reuse = ws.meta.factored && ws.meta.key == Some(key);
    if ws.meta.key != Some(key) {
        // Other data: the structure and the kept product are not theirs.
        ws.meta.product_age = None;
        ws.meta.built = None;
    }
    ws.meta.factored = false;
    ws.meta.key = Some(key);
    let usable = data.fits(ws.state.len())
        && ws.r.len() == chain::tri(n)
        && g.len() == n
        && x.len() == n
        && x0.is_none_or(|x0| x0.len() == n)
        && lower.len() == ws.state.len()
        && upper.len() == ws.state.len()
        && g.iter().all(|v| v.is_finite())
        && (bounds_valid
            || lower
                .iter()
                .zip(upper)
                .all(|(&lo, &up)| bounds_usable(lo, up)));
    // x = x₀ (a warm start places its point itself: x = 0 stands in).
    let start = |x: &mut [F]| match x0 {
        Some(x0) => copy(x, x0),
        None => minimum(data.inverse, g, x),
    };
    if usable && reuse && x0.is_none() {
        x.fill(F::ZERO);
    } else {
        start(x);
    }
    let mut iterations = 0usize;
    let status = if usable {
        let status = chain::run(
            lower,
            upper,
            g,
            max_iterations,
            reuse,
            ws,
            x,
            &mut iterations,
        );
        if status == QpStatus::Breakdown {
            start(x);
            ws.meta.reset(ws.state);
        }
        status
    } else {
        ws.meta.reset(ws.state);
        QpStatus::Infeasible
    };
    let status = if x.iter().all(|v| v.is_finite()) {
        status
    } else {
        x.fill(F::ZERO);
        QpStatus::Infeasible
    };
    ws.meta.factored = status == QpStatus::Optimal;
    QpOutcome {
        status,
        iterations: u16::try_from(iterations).unwrap_or(u16::MAX),
        active: u16::try_from(ws.meta.q).unwrap_or(u16::MAX),
    }
}

/// Whether a row's bounds can be solved for: neither NaN, no lower bound of `+∞` or upper
/// bound of `−∞`, and `lower ≤ upper` up to rounding (equal-within-rounding rows pass).
#[inline]
pub(crate) fn bounds_usable<F: Real>(lo: F, up: F) -> bool {
    !lo.is_nan()
        && !up.is_nan()
        && lo != F::INFINITY
        && up != -F::INFINITY
        && lo - up <= tol::<F>(VIOLATION_TOL) * (F::ONE + Real::fabs(lo) + Real::fabs(up))
}

/// `to = from`, entry by entry (the two have the same length).
#[inline]
fn copy<F: Real>(to: &mut [F], from: &[F]) {
    for (t, f) in to.iter_mut().zip(from) {
        *t = *f;
    }
}

/// Running sums of `x` and `|x|` along a stride into `value`, `abs`: entry `c` sums the
/// entries `c`, `c − stride`, … of the first block, i.e. the value of the running-sum row
/// that ends at `c` (left as they were when `stride` is 0: no row reads them then).
fn running_sums<F: Real>(x: &[F], stride: usize, value: &mut [F], abs: &mut [F]) {
    if stride == 0 {
        return;
    }
    if stride == 1 {
        // One chain: prefix sums, with the same additions in the same order.
        let (mut sum, mut sum_abs) = (F::ZERO, F::ZERO);
        for ((v, a), &xc) in value.iter_mut().zip(abs.iter_mut()).zip(x) {
            sum += xc;
            sum_abs += Real::fabs(xc);
            *v = sum;
            *a = sum_abs;
        }
        return;
    }
    for (c, &xc) in x.iter().enumerate() {
        let back = c.checked_sub(stride);
        let prev = back.and_then(|b| value.get(b)).copied().unwrap_or(F::ZERO);
        let prev_abs = back.and_then(|b| abs.get(b)).copied().unwrap_or(F::ZERO);
        if let (Some(v), Some(a)) = (value.get_mut(c), abs.get_mut(c)) {
            *v = prev + xc;
            *a = prev_abs + Real::fabs(xc);
        }
    }
}

/// The violation `b − nᵀx` of side `side` of a row whose value is `(ax, scale)`, when it
/// exceeds the violation tolerance; `None` when the side holds (or has no bound).
fn side_violation<F: Real>(ax: F, scale: F, lower: F, upper: F, side: Side) -> Option<F> {
    let (b, v) = match side {
        Side::Lower => (lower, lower - ax),
        Side::Upper => (upper, ax - upper),
    };
    // ±∞ on its own side means "no bound" (the wrong-signed infinities were rejected).
    let violated = b.is_finite() && v > tol::<F>(VIOLATION_TOL) * (F::ONE + Real::fabs(b) + scale);
    violated.then_some(v)
}

/// The step of length `t`: x along z (unless the new constraint is dependent, a step in the
/// dual space only, which leaves x), the active multipliers along −r, kept ≥ 0; the path
/// length grows by t·‖z‖∞.
fn take_step<F: Real>(ws: &mut Ws<'_, F>, x: &mut [F], t: F, q: usize, dependent: bool) {
    if !dependent {
        for (xi, zi) in x.iter_mut().zip(ws.z.iter()) {
            *xi += t * *zi;
        }
        ws.meta.path += t * max_abs(ws.z.iter());
    }
    for (uk, rk) in ws.u.iter_mut().zip(ws.rv.iter()).take(q) {
        *uk = (*uk - t * *rk).max(F::ZERO);
    }
}

/// Every element one place left, the last left as it was (an empty slice stays empty).
fn shift_left<T: Copy>(seg: &mut [T]) {
    if seg.len() > 1 {
        seg.copy_within(1.., 0);
    }
}

/// The largest magnitude of `v` (0 when empty; NaN entries are not taken, as `F::max`
/// would not take them, without its NaN test).
#[inline]
fn max_abs<'a, F: Real>(v: impl Iterator<Item = &'a F>) -> F {
    let mut m = F::ZERO;
    for x in v {
        let a = Real::fabs(*x);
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
fn lane_sum<F: Real>([a, b, c, d]: [F; LANES]) -> F {
    (a + c) + (b + d)
}

/// `Σ a_i b_i` for slices of the same length, in [`LANES`] partial sums.
#[inline]
fn dot_slice<F: Real>(a: &[F], b: &[F]) -> F {
    let mut acc = [F::ZERO; LANES];
    let (mut ca, mut cb) = (a.chunks_exact(LANES), b.chunks_exact(LANES));
    for (x, y) in (&mut ca).zip(&mut cb) {
        for (s, (xi, yi)) in acc.iter_mut().zip(x.iter().zip(y)) {
            *s += *xi * *yi;
        }
    }
    let tail: F = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .fold(-F::ZERO, |s, (x, y)| s + *x * *y);
    lane_sum(acc) + tail
}
