//! The shipped kernel and the dense oracle against the KKT conditions, a brute force over
//! active sets (N = 3) and Clarabel (N = 10, 30), and against each other on the MPC layout;
//! warm start, iteration cap, fallback and infeasibility.

// Matrix code in these tests reads more plainly with index loops.
#![allow(clippy::needless_range_loop)]

extern crate std;

use super::{
    clip_first_move, dense, solve, structure, unconstrained, BoundedMoves, QpOutcome, QpStatus,
    QpWorkspace, Side,
};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::{DMatrix, DVector};
use std::boxed::Box;
use std::format;
use std::println;
use std::vec::Vec;

/// KKT tolerance, relative to the problem's scale (see `check_kkt`).
const KKT_TOL: f64 = 1e-9;

/// SplitMix64: a small deterministic generator, so every run sees the same problems.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    fn normal(&mut self) -> f64 {
        let u1 = self.unit().max(1e-300);
        let u2 = self.unit();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
    fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
}

/// One QP with its Hessian kept for the checks; in the MPC layout, also as the shipped
/// kernel's data.
#[derive(Clone)]
struct Problem<const N: usize, const M: usize> {
    h: [[f64; N]; N],
    j: [[f64; N]; N],
    a: [[f64; N]; M],
    g: [f64; N],
    lower: [f64; M],
    upper: [f64; M],
    moves: Option<&'static BoundedMoves<'static, N>>,
}

/// The shipped kernel's `'static` data for the symmetric `h`: both row blocks, one input.
fn moves_of<const N: usize>(h: &[[f64; N]; N]) -> &'static BoundedMoves<'static, N> {
    let start = structure(h.as_flattened(), N, 1, true, true).expect("positive definite");
    Box::leak(Box::new(BoundedMoves {
        h: Box::leak(Box::new(*h)),
        inverse: Box::leak(Box::new(super::chain::tests::inverse_of(h))),
        start: Box::leak(start.into_boxed_slice()),
        inputs: 1,
        du: true,
        u: true,
    }))
}

/// Which kernel solves.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kernel {
    /// The shipped structured kernel (MPC layout only).
    Shipped,
    /// The dense oracle.
    Oracle,
}

/// A workspace of either kernel.
enum Work<const N: usize, const M: usize, const L: usize> {
    Shipped(Box<QpWorkspace<N, M, L>>),
    Oracle(Box<dense::QpWorkspace<N, M>>),
}

impl<const N: usize, const M: usize, const L: usize> Work<N, M, L> {
    fn new(kernel: Kernel) -> Self {
        match kernel {
            Kernel::Shipped => Work::Shipped(Box::default()),
            Kernel::Oracle => Work::Oracle(Box::default()),
        }
    }
    fn solve(&mut self, p: &Problem<N, M>, cap: usize, x: &mut [f64; N]) -> QpOutcome {
        match self {
            Work::Shipped(ws) => {
                let data = p.moves.expect("the shipped kernel takes the MPC layout");
                solve(data, &p.g, &p.lower, &p.upper, cap, ws, x)
            }
            Work::Oracle(ws) => {
                let data = dense::QpData { j: &p.j, a: &p.a };
                dense::solve(&data, &p.g, &p.lower, &p.upper, cap, ws, x)
            }
        }
    }
    fn active(&self) -> Vec<(usize, Side)> {
        match self {
            Work::Shipped(ws) => ws.active().collect(),
            Work::Oracle(ws) => ws.active().collect(),
        }
    }
    fn multipliers(&self) -> Vec<f64> {
        match self {
            Work::Shipped(ws) => ws.multipliers().collect(),
            Work::Oracle(ws) => ws.multipliers().collect(),
        }
    }
    fn reset(&mut self) {
        match self {
            Work::Shipped(ws) => ws.reset(),
            Work::Oracle(ws) => ws.reset(),
        }
    }
}

/// The kernels that take `p`: both in the MPC layout, the oracle otherwise.
fn kernels<const N: usize, const M: usize>(p: &Problem<N, M>) -> &'static [Kernel] {
    if p.moves.is_some() {
        &[Kernel::Shipped, Kernel::Oracle]
    } else {
        &[Kernel::Oracle]
    }
}

impl<const N: usize, const M: usize> Problem<N, M> {
    fn hmat(&self) -> DMatrix<f64> {
        DMatrix::from_fn(N, N, |r, c| self.h[r][c])
    }
    fn objective(&self, x: &[f64; N]) -> f64 {
        let mut f = 0.0;
        for r in 0..N {
            f += self.g[r] * x[r];
            for c in 0..N {
                f += 0.5 * x[r] * self.h[r][c] * x[c];
            }
        }
        f
    }
}

/// A random positive definite Hessian: either MPC-like (ΘᵀΘ/P + ρI with Θ a random step
/// response of an integrator chain) or a random spectrum with condition number up to 1e4.
fn random_hessian(rng: &mut Rng, n: usize) -> DMatrix<f64> {
    if rng.chance(0.5) {
        let p = 2 * n;
        let gain: Vec<f64> = (0..p).map(|_| rng.range(0.2, 2.0)).collect();
        let theta = DMatrix::from_fn(p, n, |r, c| {
            if c <= r {
                // Response at step r to a unit move at step c of a double integrator.
                let k = (r - c + 1) as f64;
                gain[r] * (0.05 * k + 0.002 * k * k)
            } else {
                0.0
            }
        });
        let rho = 10f64.powf(rng.range(-3.0, 0.0));
        theta.transpose() * &theta / p as f64 + DMatrix::identity(n, n) * rho
    } else {
        let q = DMatrix::from_fn(n, n, |_, _| rng.normal()).qr().q();
        let cond = 10f64.powf(rng.range(0.0, 4.0));
        let eig = DVector::from_fn(n, |i, _| {
            let t = if n > 1 {
                i as f64 / (n - 1) as f64
            } else {
                0.0
            };
            cond.powf(t) / cond.sqrt()
        });
        let h = &q * DMatrix::from_diagonal(&eig) * q.transpose();
        (&h + h.transpose()) * 0.5
    }
}

/// J = L⁻ᵀ for H = L Lᵀ, as the code generator computes it.
fn inverse_factor<const N: usize>(h: &DMatrix<f64>) -> [[f64; N]; N] {
    let l = h.clone().cholesky().expect("positive definite").l();
    let linv = l
        .solve_lower_triangular(&DMatrix::identity(N, N))
        .expect("invertible");
    let j = linv.transpose();
    let mut out = [[0.0; N]; N];
    for (r, row) in out.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = j[(r, c)];
        }
    }
    out
}

/// How `random_problem` draws a problem.
#[derive(Clone, Copy)]
struct Family {
    /// Probability that the rows are random dense vectors instead of the MPC layout.
    dense: f64,
    /// Range of the per-problem factor on the bounds (log-uniform).
    loose: (f64, f64),
    /// Probability that a row is an equality at 0.
    equal: f64,
}

const MIXED: Family = Family {
    dense: 0.25,
    loose: (0.5, 5.0),
    equal: 0.03,
};

const MPC_ONLY: Family = Family {
    dense: 0.0,
    loose: (1.0, 1.0),
    equal: 0.0,
};

/// A random condensed-MPC-like QP: rows 0..N bound Δu_j (a = e_j), rows N..2N bound
/// u_j = u_prev + Σ_{c≤j} Δu_c (a = ones on 0..=j; row N duplicates row 0, and u_j, u_{j−1},
/// Δu_j are dependent); or random dense rows. Bounds always contain x = 0 (feasible) and are
/// scaled to the unconstrained minimum so that a good share is active; some sides are ±∞,
/// some rows are equalities at 0.
fn random_problem<const N: usize, const M: usize>(rng: &mut Rng, family: Family) -> Problem<N, M> {
    let Family {
        dense,
        loose,
        equal,
    } = family;
    assert_eq!(M, 2 * N);
    let hm = random_hessian(rng, N);
    let mut h = [[0.0; N]; N];
    for (r, row) in h.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = hm[(r, c)];
        }
    }
    let j = inverse_factor::<N>(&hm);
    let mut g = [0.0; N];
    for v in g.iter_mut() {
        *v = rng.normal() * 10f64.powf(rng.range(-1.0, 1.0));
    }
    let mut a = [[0.0; N]; M];
    let layout = !rng.chance(dense);
    if !layout {
        for row in a.iter_mut() {
            for v in row.iter_mut() {
                *v = rng.normal();
            }
        }
    } else {
        for (i, row) in a.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                *v = if i < N {
                    f64::from(u8::from(c == i))
                } else {
                    f64::from(u8::from(c <= i - N))
                };
            }
        }
    }
    let mut xu = [0.0; N];
    dense::unconstrained(&j, &g, &mut xu);
    let factor = 10f64.powf(rng.range(loose.0.log10(), loose.1.log10()));
    let mut lower = [0.0; M];
    let mut upper = [0.0; M];
    for i in 0..M {
        let ax: f64 = a[i].iter().zip(&xu).map(|(p, q)| p * q).sum();
        let scale = factor * ax.abs().max(1e-3);
        // Bounds between 0.1 and 1.5 times factor × the unconstrained value.
        let (mut lo, mut up) = (-scale * rng.range(0.1, 1.5), scale * rng.range(0.1, 1.5));
        if rng.chance(0.1) {
            lo = f64::NEG_INFINITY;
        }
        if rng.chance(0.1) {
            up = f64::INFINITY;
        }
        if rng.chance(equal) {
            (lo, up) = (0.0, 0.0);
        }
        lower[i] = lo;
        upper[i] = up;
    }
    Problem {
        h,
        moves: layout.then(|| moves_of(&h)),
        j,
        a,
        g,
        lower,
        upper,
    }
}

fn dotn<const N: usize>(a: &[f64; N], b: &[f64; N]) -> f64 {
    a.iter().zip(b).map(|(p, q)| p * q).sum()
}

/// Σ_j |a_j x_j|: the size of the terms in aᵀx.
fn abs_terms<const N: usize>(a: &[f64; N], x: &[f64; N]) -> f64 {
    a.iter().zip(x).map(|(p, q)| (p * q).abs()).sum()
}

/// Stationarity H x + g + Σ μ_i a_i = 0 with μ_i = −λ ≤ 0 on lower sides and μ_i = +λ ≥ 0 on
/// upper sides (the kernel reports λ ≥ 0), primal feasibility, and complementary slackness
/// (every side with λ ≠ 0 holds with equality; every other side has λ = 0 by construction).
/// Tolerance: KKT_TOL × (1 + the sum of the magnitudes of the terms in each quantity).
fn check_kkt<const N: usize, const M: usize, const L: usize>(
    p: &Problem<N, M>,
    ws: &Work<N, M, L>,
    x: &[f64; N],
    what: &str,
) {
    let active = ws.active();
    let lambda = ws.multipliers();
    assert_eq!(active.len(), lambda.len(), "{what}");
    let mut rows_seen = std::collections::HashSet::new();
    // Per component: the residual and the size of the terms summed into it.
    let mut resid = [0.0; N];
    let mut size = [1.0; N];
    for r in 0..N {
        resid[r] = dotn(&p.h[r], x) + p.g[r];
        size[r] += abs_terms(&p.h[r], x) + p.g[r].abs();
    }
    for (&(row, side), &l) in active.iter().zip(&lambda) {
        assert!(rows_seen.insert(row), "{what}: row {row} active twice");
        assert!(l >= 0.0 && l.is_finite(), "{what}: λ = {l} on row {row}");
        let mu = match side {
            Side::Lower => -l,
            Side::Upper => l,
        };
        for c in 0..N {
            resid[c] += mu * p.a[row][c];
            size[c] += (mu * p.a[row][c]).abs();
        }
        // Complementary slackness: an active side holds with equality.
        let b = match side {
            Side::Lower => p.lower[row],
            Side::Upper => p.upper[row],
        };
        let ax = dotn(&p.a[row], x);
        assert!(
            (ax - b).abs() <= KKT_TOL * (1.0 + b.abs() + abs_terms(&p.a[row], x)),
            "{what}: active row {row} {side:?}: aᵀx = {ax}, bound {b}"
        );
    }
    for c in 0..N {
        assert!(
            resid[c].abs() <= KKT_TOL * size[c],
            "{what}: stationarity residual {} at {c} (scale {})",
            resid[c],
            size[c]
        );
    }
    for i in 0..M {
        let ax = dotn(&p.a[i], x);
        let terms = abs_terms(&p.a[i], x);
        assert!(
            ax >= p.lower[i] - KKT_TOL * (1.0 + p.lower[i].abs() + terms),
            "{what}: row {i} below lower: {ax} < {}",
            p.lower[i]
        );
        assert!(
            ax <= p.upper[i] + KKT_TOL * (1.0 + p.upper[i].abs() + terms),
            "{what}: row {i} above upper: {ax} > {}",
            p.upper[i]
        );
    }
}

/// The optimum by brute force over every assignment of {inactive, lower, upper} to the rows:
/// solve the equality-constrained KKT system, keep the assignment whose point is feasible with
/// sign-correct multipliers (by convexity, that point is the optimum).
fn brute_force<const N: usize, const M: usize>(p: &Problem<N, M>) -> [f64; N] {
    let h = p.hmat();
    let mut best: Option<([f64; N], f64)> = None;
    let total = 3usize.pow(M as u32);
    for code in 0..total {
        let mut sides = Vec::new();
        let mut c = code;
        let mut usable = true;
        for i in 0..M {
            match c % 3 {
                1 if p.lower[i].is_finite() => sides.push((i, Side::Lower)),
                2 if p.upper[i].is_finite() => sides.push((i, Side::Upper)),
                0 => {}
                _ => usable = false,
            }
            c /= 3;
        }
        if !usable || sides.len() > N {
            continue;
        }
        let k = sides.len();
        let mut kkt = DMatrix::zeros(N + k, N + k);
        let mut rhs = DVector::zeros(N + k);
        kkt.view_mut((0, 0), (N, N)).copy_from(&h);
        for r in 0..N {
            rhs[r] = -p.g[r];
        }
        for (m, &(row, side)) in sides.iter().enumerate() {
            for c in 0..N {
                kkt[(N + m, c)] = p.a[row][c];
                kkt[(c, N + m)] = p.a[row][c];
            }
            rhs[N + m] = match side {
                Side::Lower => p.lower[row],
                Side::Upper => p.upper[row],
            };
        }
        let sv = kkt.singular_values();
        if sv.min() <= 1e-10 * sv.max() {
            continue; // dependent rows: another assignment covers this point
        }
        let Some(sol) = kkt.full_piv_lu().solve(&rhs) else {
            continue;
        };
        let mut x = [0.0; N];
        for (r, v) in x.iter_mut().enumerate() {
            *v = sol[r];
        }
        // H x + g + Σ ν a = 0 ⇒ ν ≤ 0 on lower sides, ≥ 0 on upper sides.
        let signs_ok = sides.iter().enumerate().all(|(m, &(_, side))| match side {
            Side::Lower => sol[N + m] <= 1e-11,
            Side::Upper => sol[N + m] >= -1e-11,
        });
        let feasible = (0..M).all(|i| {
            let ax = dotn(&p.a[i], &x);
            ax >= p.lower[i] - 1e-11 * (1.0 + p.lower[i].abs())
                && ax <= p.upper[i] + 1e-11 * (1.0 + p.upper[i].abs())
        });
        if signs_ok && feasible {
            let f = p.objective(&x);
            if best.is_none_or(|(_, bf)| f < bf) {
                best = Some((x, f));
            }
        }
    }
    best.expect("the brute force finds a KKT point (x = 0 is feasible)")
        .0
}

/// The optimum by Clarabel with tight tolerances.
fn clarabel<const N: usize, const M: usize>(p: &Problem<N, M>) -> [f64; N] {
    let h = p.hmat();
    let prows: Vec<Vec<f64>> = (0..N)
        .map(|r| {
            (0..N)
                .map(|c| if c >= r { h[(r, c)] } else { 0.0 })
                .collect()
        })
        .collect();
    let pm = CscMatrix::from(&prows);
    let mut eq_rows = Vec::new();
    let mut eq_b = Vec::new();
    let mut in_rows = Vec::new();
    let mut in_b = Vec::new();
    for i in 0..M {
        let a = p.a[i].to_vec();
        if p.lower[i] == p.upper[i] {
            eq_rows.push(a);
            eq_b.push(p.upper[i]);
            continue;
        }
        if p.upper[i].is_finite() {
            in_rows.push(a.clone());
            in_b.push(p.upper[i]);
        }
        if p.lower[i].is_finite() {
            in_rows.push(a.iter().map(|v| -v).collect());
            in_b.push(-p.lower[i]);
        }
    }
    let mut cones = Vec::new();
    if !eq_rows.is_empty() {
        cones.push(SupportedConeT::ZeroConeT(eq_rows.len()));
    }
    cones.push(SupportedConeT::NonnegativeConeT(in_rows.len()));
    let rows: Vec<Vec<f64>> = eq_rows.into_iter().chain(in_rows).collect();
    let b: Vec<f64> = eq_b.into_iter().chain(in_b).collect();
    let am = CscMatrix::from(&rows);
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(400)
        .tol_gap_abs(1e-12)
        .tol_gap_rel(1e-12)
        .tol_feas(1e-12)
        .tol_ktratio(1e-10)
        .build()
        .expect("settings");
    let mut solver = DefaultSolver::new(&pm, &p.g, &am, &b, &cones, settings).expect("setup");
    solver.solve();
    assert!(
        matches!(
            solver.solution.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        ),
        "Clarabel: {:?}",
        solver.solution.status
    );
    let mut x = [0.0; N];
    x.copy_from_slice(&solver.solution.x);
    x
}

fn max_abs<const N: usize>(x: &[f64; N]) -> f64 {
    x.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

fn max_diff<const N: usize>(x: &[f64; N], y: &[f64; N]) -> f64 {
    x.iter()
        .zip(y)
        .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()))
}

#[derive(Default)]
struct Tally {
    problems: usize,
    with_active: usize,
    active_rows: usize,
    rows: usize,
    iterations: usize,
}

/// Solve `count` random problems of size (N, M) with each kernel that takes them: KKT, the
/// cross-check, and a warm start from the previous (unrelated) problem's active set that must
/// land on the same optimum; in the MPC layout the two kernels agree to 1e-9.
fn random_suite<const N: usize, const M: usize, const L: usize>(
    seed: u64,
    count: usize,
    family: Family,
    reference: fn(&Problem<N, M>) -> [f64; N],
    ref_tol: f64,
) -> Tally {
    let mut rng = Rng(seed);
    let mut warm = [
        Work::<N, M, L>::new(Kernel::Shipped),
        Work::new(Kernel::Oracle),
    ];
    let mut tally = Tally::default();
    for k in 0..count {
        let p = random_problem::<N, M>(&mut rng, family);
        let mut optima: Vec<[f64; N]> = Vec::new();
        for &kernel in kernels(&p) {
            let warm_ws = &mut warm[usize::from(kernel == Kernel::Oracle)];
            let what = format!("N={N} problem {k} ({kernel:?})");
            let x = suite_case(&p, kernel, warm_ws, reference, ref_tol, &what, &mut tally);
            if let Some(first) = optima.first() {
                let d = max_diff(first, &x);
                assert!(
                    d <= 1e-9 * (1.0 + max_abs(first)),
                    "{what}: shipped vs oracle {d:e}"
                );
            }
            optima.push(x);
        }
    }
    println!(
        "N={N} M={M}: {} solves, {:.0}% with an active constraint, {:.1}% of rows active on \
         average, {:.1} iterations on average",
        tally.problems,
        100.0 * tally.with_active as f64 / tally.problems as f64,
        100.0 * tally.active_rows as f64 / tally.rows as f64,
        tally.iterations as f64 / tally.problems as f64
    );
    tally
}

/// One problem of [`random_suite`] on one kernel, cold then warm; the cold optimum.
fn suite_case<const N: usize, const M: usize, const L: usize>(
    p: &Problem<N, M>,
    kernel: Kernel,
    warm_ws: &mut Work<N, M, L>,
    reference: fn(&Problem<N, M>) -> [f64; N],
    ref_tol: f64,
    what: &str,
    tally: &mut Tally,
) -> [f64; N] {
    {
        let mut cold_ws = Work::<N, M, L>::new(kernel);
        let mut x = [0.0; N];
        let out = cold_ws.solve(p, 10 * M, &mut x);
        assert_eq!(out.status, QpStatus::Optimal, "{what}: {out:?}");
        assert_eq!(usize::from(out.active), cold_ws.active().len(), "{what}");
        check_kkt(p, &cold_ws, &x, what);

        // The same optimum: objective to 1e-9 relative, x to `ref_tol` relative (Clarabel's
        // interior point stops at ~1e-6 relative in x on the worst-conditioned cases).
        let xr = reference(p);
        let (f, fr) = (p.objective(&x), p.objective(&xr));
        assert!(
            (f - fr).abs() <= 1e-9 * (1.0 + fr.abs()),
            "{what}: objective {f:e} vs reference {fr:e}"
        );
        let d = max_diff(&x, &xr);
        assert!(
            d <= ref_tol * (1.0 + max_abs(&xr)),
            "{what}: |x − x_ref|∞ = {d:e}\n x = {x:?}\n ref = {xr:?}"
        );

        let mut xw = [0.0; N];
        let outw = warm_ws.solve(p, 10 * M, &mut xw);
        assert_eq!(outw.status, QpStatus::Optimal, "{what} (warm): {outw:?}");
        check_kkt(p, warm_ws, &xw, &format!("{what} (warm)"));
        let dw = max_diff(&x, &xw);
        assert!(
            dw <= 1e-9 * (1.0 + max_abs(&x)),
            "{what}: warm vs cold {dw:e}"
        );

        tally.problems += 1;
        tally.with_active += usize::from(out.active > 0);
        tally.active_rows += usize::from(out.active);
        tally.rows += M;
        tally.iterations += usize::from(out.iterations);
        x
    }
}

#[test]
fn random_problems_satisfy_kkt_and_match_cross_checks() {
    let tallies = [
        random_suite::<3, 6, 6>(1, 600, MIXED, brute_force::<3, 6>, 1e-9),
        random_suite::<10, 20, 55>(2, 300, MIXED, clarabel::<10, 20>, 1e-5),
        random_suite::<30, 60, 465>(3, 150, MIXED, clarabel::<30, 60>, 1e-5),
    ];
    let total: usize = tallies.iter().map(|t| t.problems).sum();
    let with_active: usize = tallies.iter().map(|t| t.with_active).sum();
    assert!(total >= 1500);
    // The suite must exercise the constrained path: most problems have active constraints.
    assert!(
        with_active * 10 >= total * 8,
        "only {with_active} of {total} problems had an active constraint"
    );
}

#[test]
fn iteration_cap_returns_the_current_iterate() {
    iteration_cap_on(Kernel::Shipped);
    iteration_cap_on(Kernel::Oracle);
}

fn iteration_cap_on(kernel: Kernel) {
    let mut rng = Rng(11);
    // A problem whose optimum needs several steps.
    let (p, needed) = loop {
        let p = random_problem::<10, 20>(&mut rng, MPC_ONLY);
        let mut ws = Work::<10, 20, 55>::new(kernel);
        let mut x = [0.0; 10];
        let out = ws.solve(&p, 1000, &mut x);
        if out.status == QpStatus::Optimal && out.iterations >= 4 {
            break (p, out.iterations);
        }
    };
    for cap in 0..usize::from(needed) {
        let mut ws = Work::<10, 20, 55>::new(kernel);
        let mut x = [f64::NAN; 10];
        let out = ws.solve(&p, cap, &mut x);
        assert_eq!(out.status, QpStatus::IterationLimit, "cap {cap}");
        assert_eq!(usize::from(out.iterations), cap);
        assert!(x.iter().all(|v| v.is_finite()), "cap {cap}: {x:?}");
        // The iterate still satisfies the constraints added so far.
        for (row, side) in ws.active() {
            let ax = dotn(&p.a[row], &x);
            let b = if side == Side::Lower {
                p.lower[row]
            } else {
                p.upper[row]
            };
            assert!(
                (ax - b).abs() <= 1e-9 * (1.0 + b.abs()),
                "cap {cap} row {row}"
            );
        }
    }
    let mut ws = Work::<10, 20, 55>::new(kernel);
    let mut x = [0.0; 10];
    let out = ws.solve(&p, usize::from(needed), &mut x);
    assert_eq!(out.status, QpStatus::Optimal);
}

#[test]
fn clip_first_move_satisfies_the_bounds() {
    let mut rng = Rng(5);
    for k in 0..10_000 {
        let u_prev = rng.normal();
        let (u_min, u_max) = {
            let (p, q) = (rng.normal() * 2.0, rng.normal() * 2.0);
            (p.min(q), p.max(q))
        };
        let du_max = rng.range(0.0, 1.0);
        let du_min = -rng.range(0.0, 1.0);
        let x0 = match k % 10 {
            0 => f64::NAN,
            1 => f64::INFINITY,
            _ => rng.normal() * 2.0,
        };
        let du = clip_first_move(x0, u_prev, du_min, du_max, u_min, u_max);
        let what =
            format!("x0 {x0} u_prev {u_prev} du [{du_min}, {du_max}] u [{u_min}, {u_max}] → {du}");
        assert!(du.is_finite(), "{what}");
        let u = u_prev + du;
        // The u bound always holds.
        assert!(u >= u_min - 1e-12 && u <= u_max + 1e-12, "{what}");
        // The rate bound holds whenever it is compatible with the u bound.
        if u_prev + du_max >= u_min && u_prev + du_min <= u_max {
            assert!(du >= du_min - 1e-12 && du <= du_max + 1e-12, "{what}");
        }
        // A move that satisfies both bounds is left alone.
        if x0.is_finite()
            && x0 >= du_min
            && x0 <= du_max
            && u_prev + x0 >= u_min
            && u_prev + x0 <= u_max
        {
            assert!((du - x0).abs() <= 1e-15 * (1.0 + u_prev.abs()), "{what}");
        }
    }
}

/// N = 3, M = 6 in the MPC layout, unbounded: rows 0..3 bound Δu_j, rows 3..6 bound u_j.
fn mpc3(g: [f64; 3]) -> Problem<3, 6> {
    let hm = DMatrix::from_row_slice(3, 3, &[4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0]);
    let mut p = mpc_layout::<3, 6>(&hm);
    p.g = g;
    p
}

/// Both kernels report `p` infeasible with a finite `x`; the shipped kernel's outcome.
fn expect_infeasible(p: &Problem<3, 6>, what: &str) -> QpOutcome {
    let mut outs = [Kernel::Oracle, Kernel::Shipped].map(|kernel| {
        let mut ws = Work::<3, 6, 6>::new(kernel);
        let mut x = [f64::NAN; 3];
        let out = ws.solve(p, 100, &mut x);
        assert_eq!(
            out.status,
            QpStatus::Infeasible,
            "{what} ({kernel:?}): {out:?}"
        );
        assert!(
            x.iter().all(|v| v.is_finite()),
            "{what} ({kernel:?}): {x:?}"
        );
        out
    });
    outs[1].status = outs[0].status;
    outs[1]
}

#[test]
fn infeasible_problems_are_reported_without_nan() {
    // lower > upper on one row.
    let mut p = mpc3([1.0, -2.0, 0.5]);
    p.lower[1] = 1.0;
    p.upper[1] = 0.5;
    expect_infeasible(&p, "crossed bounds");

    // Contradictory rows: Δu_0 ≥ 1, Δu_1 ≥ 1, u_1 = Δu_0 + Δu_1 ≤ 1 (found by the iteration).
    let mut p = mpc3([1.0, 1.0, 0.5]);
    p.lower[0] = 1.0;
    p.lower[1] = 1.0;
    p.upper[4] = 1.0;
    let out = expect_infeasible(&p, "contradictory rows");
    assert!(out.iterations > 0);

    // The same row bounded twice, inconsistently: Δu_0 ≥ 1 and u_0 = Δu_0 ≤ 0.5.
    let mut p = mpc3([1.0, 1.0, 0.5]);
    p.lower[0] = 1.0;
    p.upper[3] = 0.5;
    expect_infeasible(&p, "parallel rows");

    // Unusable inputs.
    let mut p = mpc3([f64::NAN, 1.0, 0.5]);
    expect_infeasible(&p, "NaN in g");
    p.g = [f64::INFINITY, 1.0, 0.5];
    expect_infeasible(&p, "∞ in g");
    let mut p = mpc3([1.0, 1.0, 0.5]);
    p.upper[2] = f64::NAN;
    expect_infeasible(&p, "NaN bound");
    let mut p = mpc3([1.0, 1.0, 0.5]);
    p.lower[5] = f64::INFINITY;
    expect_infeasible(&p, "lower = +∞");
}

#[test]
fn duplicated_equalities_are_not_infeasible() {
    // Δu_0 = 0.3 twice (row 0 and row 3 are the same vector), plus u_2 ≤ 0.5.
    let mut p = mpc3([-1.0, -2.0, -3.0]);
    p.lower[0] = 0.3;
    p.upper[0] = 0.3;
    p.lower[3] = 0.3;
    p.upper[3] = 0.3;
    p.upper[5] = 0.5;
    for &kernel in kernels(&p) {
        let mut ws = Work::<3, 6, 6>::new(kernel);
        let mut x = [0.0; 3];
        let out = ws.solve(&p, 100, &mut x);
        assert_eq!(out.status, QpStatus::Optimal, "{kernel:?}: {out:?}");
        check_kkt(&p, &ws, &x, "duplicated equalities");
        let xr = brute_force(&p);
        assert!(max_diff(&x, &xr) <= 1e-9, "{kernel:?}: {x:?} vs {xr:?}");
    }
}

#[test]
fn unconstrained_minimum_when_nothing_is_violated() {
    let p = mpc3([1.0, -2.0, 0.5]);
    for &kernel in kernels(&p) {
        let mut ws = Work::<3, 6, 6>::new(kernel);
        let mut x = [0.0; 3];
        let out = ws.solve(&p, 0, &mut x);
        assert_eq!(
            out,
            QpOutcome {
                status: QpStatus::Optimal,
                iterations: 0,
                active: 0
            },
            "{kernel:?}"
        );
        // H x = −g.
        for r in 0..3 {
            let hx = dotn(&p.h[r], &x);
            assert!((hx + p.g[r]).abs() <= 1e-12, "row {r}: {hx} vs {}", -p.g[r]);
        }
        let mut y = [0.0; 3];
        match kernel {
            Kernel::Shipped => unconstrained(p.moves.expect("MPC layout"), &p.g, &mut y),
            Kernel::Oracle => dense::unconstrained(&p.j, &p.g, &mut y),
        }
        assert_eq!(x, y, "{kernel:?}");
    }
}

/// The same checks on 30× more problems, with other seeds:
/// `cargo test -p quadctl-runtime --lib qp::tests -- --ignored --nocapture`.
#[test]
#[ignore = "long: ~30 000 problems"]
fn random_problems_stress() {
    random_suite::<3, 6, 6>(101, 18_000, MIXED, brute_force::<3, 6>, 1e-9);
    random_suite::<10, 20, 55>(102, 9_000, MIXED, clarabel::<10, 20>, 1e-5);
    random_suite::<30, 60, 465>(103, 4_500, MIXED, clarabel::<30, 60>, 1e-5);
}

/// Many equality rows on the MPC layout (with its duplicated and dependent rows): one side
/// active must not make the other look violated by rounding, and dependent candidates must
/// not turn rounding noise into dual steps (both once gave false `Infeasible` here).
#[test]
fn equality_and_dependent_rows_reach_the_optimum() {
    let family = Family {
        dense: 0.0,
        loose: (0.5, 5.0),
        equal: 0.3,
    };
    random_suite::<3, 6, 6>(21, 300, family, brute_force::<3, 6>, 1e-9);
    random_suite::<10, 20, 55>(22, 1000, family, clarabel::<10, 20>, 1e-5);
    random_suite::<30, 60, 465>(23, 100, family, clarabel::<30, 60>, 1e-5);
}

/// Closed-loop MPC of a double integrator (Hu = 30 moves, Hp = 60, Ts = 0.1 s) tracking
/// steps, with |u| ≤ 0.5 and |Δu| ≤ 0.1: the QP sequence the controller really sees.
struct DoubleIntegratorMpc {
    theta: Vec<Vec<f64>>,
    problem: Problem<30, 60>,
    q: f64,
}

impl DoubleIntegratorMpc {
    const HP: usize = 60;
    const TS: f64 = 0.1;

    fn new() -> Self {
        let (hp, ts, q, rho) = (Self::HP, Self::TS, 1.0, 0.05);
        // p_i depends on u_k (k < i) by ts²(i − k − ½); u_k = u_prev + Σ_{c ≤ min(k, 29)} Δu_c.
        let theta: Vec<Vec<f64>> = (1..=hp)
            .map(|i| {
                (0..30)
                    .map(|c| (c..i).map(|k| ts * ts * ((i - k) as f64 - 0.5)).sum())
                    .collect()
            })
            .collect();
        let mut hm = DMatrix::<f64>::identity(30, 30) * rho;
        for row in &theta {
            for r in 0..30 {
                for c in 0..30 {
                    hm[(r, c)] += q * row[r] * row[c];
                }
            }
        }
        let mut problem = mpc_layout::<30, 60>(&hm);
        for j in 0..30 {
            problem.lower[j] = -0.1;
            problem.upper[j] = 0.1;
        }
        Self { theta, problem, q }
    }

    /// The QP at state (p, v), previous input u_prev and set-point r.
    fn at(&mut self, p: f64, v: f64, u_prev: f64, r: f64) -> &Problem<30, 60> {
        let ts = Self::TS;
        let mut g = [0.0; 30];
        for (i, row) in self.theta.iter().enumerate() {
            let t = (i + 1) as f64 * ts;
            let free = p + t * v + 0.5 * t * t * u_prev;
            for (gc, th) in g.iter_mut().zip(row) {
                *gc += self.q * th * (free - r);
            }
        }
        self.problem.g = g;
        for j in 0..30 {
            self.problem.lower[30 + j] = -0.5 - u_prev;
            self.problem.upper[30 + j] = 0.5 - u_prev;
        }
        &self.problem
    }
}

/// Rows 0..N bound Δu_j (a = e_j), rows N..2N bound u_j (a = ones on 0..=j); no bounds yet.
fn mpc_layout<const N: usize, const M: usize>(hm: &DMatrix<f64>) -> Problem<N, M> {
    let mut h = [[0.0; N]; N];
    for (r, row) in h.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = hm[(r, c)];
        }
    }
    let mut a = [[0.0; N]; M];
    for j in 0..N {
        a[j][j] = 1.0;
        for c in 0..=j {
            a[N + j][c] = 1.0;
        }
    }
    let j = inverse_factor::<N>(hm);
    Problem {
        h,
        moves: Some(moves_of(&h)),
        j,
        a,
        g: [0.0; N],
        lower: [f64::NEG_INFINITY; M],
        upper: [f64::INFINITY; M],
    }
}

/// Fly the closed loop for `steps` samples, solving each QP warm (one workspace kept) and
/// cold (reset first): both must reach the same optimum. Returns (warm, cold) iteration totals,
/// constrained samples and the mean active count.
fn closed_loop(steps: usize) -> (usize, usize, usize, f64) {
    let mut mpc = DoubleIntegratorMpc::new();
    let mut warm = Work::<30, 60, 465>::new(Kernel::Shipped);
    let mut cold = Work::<30, 60, 465>::new(Kernel::Shipped);
    let (mut p, mut v, mut u) = (0.0, 0.0, 0.0);
    let (mut it_warm, mut it_cold, mut active, mut constrained) = (0, 0, 0, 0);
    for k in 0..steps {
        // Set-point steps between 3 m and −2 m every 10 s.
        let r = if (k / 100) % 2 == 0 { 3.0 } else { -2.0 };
        let prob = mpc.at(p, v, u, r).clone();
        let (mut xw, mut xc) = ([0.0; 30], [0.0; 30]);
        let ow = warm.solve(&prob, 600, &mut xw);
        cold.reset();
        let oc = cold.solve(&prob, 600, &mut xc);
        assert_eq!(ow.status, QpStatus::Optimal, "step {k}");
        assert_eq!(oc.status, QpStatus::Optimal, "step {k}");
        check_kkt(&prob, &warm, &xw, &format!("closed loop step {k}"));
        let d = max_diff(&xw, &xc);
        assert!(
            d <= 1e-9 * (1.0 + max_abs(&xc)),
            "step {k}: warm vs cold {d:e}"
        );
        it_warm += usize::from(ow.iterations);
        it_cold += usize::from(oc.iterations);
        active += usize::from(oc.active);
        constrained += usize::from(oc.active > 0);
        u += xw[0];
        let ts = DoubleIntegratorMpc::TS;
        p += ts * v + 0.5 * ts * ts * u;
        v += ts * u;
    }
    (it_warm, it_cold, constrained, active as f64 / steps as f64)
}

#[test]
fn warm_start_gives_the_cold_optimum_in_fewer_iterations() {
    let (it_warm, it_cold, constrained, mean_active) = closed_loop(300);
    println!(
        "closed loop N=30 M=60: {constrained}/300 samples constrained, {mean_active:.1} active on \
         average; iterations warm {it_warm}, cold {it_cold}"
    );
    assert!(constrained >= 100, "the run must be constrained");
    assert!(it_warm < it_cold, "warm {it_warm} vs cold {it_cold}");
}

#[test]
fn reset_forgets_the_warm_start() {
    let mut mpc = DoubleIntegratorMpc::new();
    let first = mpc.at(0.0, 0.0, 0.0, 3.0).clone();
    let second = mpc.at(0.1, 0.3, 0.2, 3.0).clone();
    let mut ws = Work::<30, 60, 465>::new(Kernel::Shipped);
    let mut x = [0.0; 30];
    let out = ws.solve(&first, 600, &mut x);
    assert!(out.active > 0);
    ws.reset();
    assert_eq!(ws.active().len(), 0);
    let mut fresh = Work::<30, 60, 465>::new(Kernel::Shipped);
    let mut y = [0.0; 30];
    let a = ws.solve(&second, 600, &mut x);
    let b = fresh.solve(&second, 600, &mut y);
    // The same path as a fresh workspace: same counts, bit-identical result.
    assert_eq!(a, b);
    assert_eq!(x, y);
}

/// Solve `p` on `warm` and on a fresh workspace: the same status and optimum (to 1e-9
/// relative), KKT on the warm result. Returns the warm outcome.
fn warm_matches_cold<const N: usize, const M: usize, const L: usize>(
    p: &Problem<N, M>,
    warm: &mut Work<N, M, L>,
    what: &str,
) -> QpOutcome {
    let (mut xw, mut xc) = ([0.0; N], [0.0; N]);
    let ow = warm.solve(p, 10 * M, &mut xw);
    let mut cold = Work::<N, M, L>::new(Kernel::Shipped);
    let oc = cold.solve(p, 10 * M, &mut xc);
    assert_eq!(ow.status, QpStatus::Optimal, "{what} (warm): {ow:?}");
    assert_eq!(oc.status, QpStatus::Optimal, "{what} (cold): {oc:?}");
    check_kkt(p, warm, &xw, &format!("{what} (warm)"));
    let d = max_diff(&xw, &xc);
    assert!(
        d <= 1e-9 * (1.0 + max_abs(&xc)),
        "{what}: warm vs cold {d:e}"
    );
    ow
}

#[test]
fn repeated_solve_takes_no_step() {
    // The steady receding-horizon case: the same QP again takes no step at all.
    let mut mpc = DoubleIntegratorMpc::new();
    let p = mpc.at(0.0, 0.0, 0.0, 3.0).clone();
    let mut ws = Work::<30, 60, 465>::new(Kernel::Shipped);
    let first = warm_matches_cold(&p, &mut ws, "first");
    assert!(first.active > 0 && first.iterations > 0, "{first:?}");
    let again = warm_matches_cold(&p, &mut ws, "again");
    assert_eq!(again.iterations, 0, "{again:?}");
    assert_eq!(again.active, first.active);
}

#[test]
fn warm_start_drops_bounds_that_vanished_or_went_slack() {
    let mut mpc = DoubleIntegratorMpc::new();
    let mut p = mpc.at(0.0, 0.0, 0.0, 3.0).clone();
    let mut ws = Work::<30, 60, 465>::new(Kernel::Shipped);
    warm_matches_cold(&p, &mut ws, "start");
    let active: Vec<(usize, Side)> = ws.active();
    assert!(active.len() >= 2, "{active:?}");
    // Remove the bound of the first active row: it cannot stay active.
    let (row, side) = active[0];
    match side {
        Side::Lower => p.lower[row] = f64::NEG_INFINITY,
        Side::Upper => p.upper[row] = f64::INFINITY,
    }
    warm_matches_cold(&p, &mut ws, "bound removed");
    assert!(ws.active().iter().all(|&(r, s)| (r, s) != (row, side)));
    // Reverse the set-point: the remembered multipliers turn negative and must be dropped.
    let mut flipped = mpc.at(0.0, 0.0, 0.0, -3.0).clone();
    flipped.lower = p.lower;
    flipped.upper = p.upper;
    warm_matches_cold(&flipped, &mut ws, "set-point reversed");
}

/// `J Q` for a random orthogonal `Q`: the same `H⁻¹ = J Jᵀ`, but a dense `J`.
fn rotated<const N: usize>(rng: &mut Rng, j: &[[f64; N]; N]) -> [[f64; N]; N] {
    let q = DMatrix::from_fn(N, N, |_, _| rng.normal()).qr().q();
    let jm = DMatrix::from_fn(N, N, |r, c| j[r][c]);
    let jq = jm * q;
    let mut out = [[0.0; N]; N];
    for (r, row) in out.iter_mut().enumerate() {
        for (c, v) in row.iter_mut().enumerate() {
            *v = jq[(r, c)];
        }
    }
    out
}

const MPC_MIXED: Family = Family {
    dense: 0.0,
    loose: (0.5, 5.0),
    equal: 0.03,
};

/// The shipped kernel on MPC rows and the oracle on the same rows with a rotated (dense) `J`
/// of the same `H` reach the same optimum, cold and warm.
fn kernels_agree<const N: usize, const M: usize, const L: usize>(seed: u64, count: usize) {
    let mut rng = Rng(seed);
    let mut warm_s = Work::<N, M, L>::new(Kernel::Shipped);
    let mut warm_g = Work::<N, M, L>::new(Kernel::Oracle);
    let mut active = 0;
    for k in 0..count {
        let p = random_problem::<N, M>(&mut rng, MPC_MIXED);
        let mut dense = p.clone();
        dense.j = rotated(&mut rng, &p.j);
        let what = format!("N={N} problem {k}");
        for (ws_s, ws_g, how) in [
            (
                &mut Work::<N, M, L>::new(Kernel::Shipped),
                &mut Work::<N, M, L>::new(Kernel::Oracle),
                "cold",
            ),
            (&mut warm_s, &mut warm_g, "warm"),
        ] {
            let (mut xs, mut xg) = ([0.0; N], [0.0; N]);
            let os = ws_s.solve(&p, 10 * M, &mut xs);
            let og = ws_g.solve(&dense, 10 * M, &mut xg);
            assert_eq!(os.status, QpStatus::Optimal, "{what} {how}: {os:?}");
            assert_eq!(og.status, QpStatus::Optimal, "{what} {how}: {og:?}");
            check_kkt(&p, ws_s, &xs, &format!("{what} {how} (structured)"));
            let d = max_diff(&xs, &xg);
            assert!(
                d <= 1e-9 * (1.0 + max_abs(&xg)),
                "{what} {how}: structured vs general {d:e}"
            );
            active += usize::from(os.active > 0);
        }
    }
    assert!(
        active >= count,
        "only {active} of {} solves constrained",
        2 * count
    );
}

#[test]
fn shipped_kernel_and_rotated_oracle_agree() {
    kernels_agree::<3, 6, 6>(41, 400);
    kernels_agree::<10, 20, 55>(42, 300);
    kernels_agree::<30, 60, 465>(43, 150);
}

/// The unconstrained minimum from the emitted `H⁻¹` solves `H x = −g` to rounding: a
/// backward error `‖H x + g‖∞ ≤ 1e-13 (‖H‖∞ ‖x‖∞ + ‖g‖∞)`, as a Cholesky solve gives, and it
/// agrees with the dense `−J Jᵀ g` within `cond(H)` times that.
fn upper_unconstrained_is_dense<const N: usize>() {
    let hm = DMatrix::from_fn(N, N, |i, k| {
        1.0 / (1.0 + i.abs_diff(k) as f64) + 0.03 * (i + k) as f64 + if i == k { 0.5 } else { 0.0 }
    });
    let h: [[f64; N]; N] = core::array::from_fn(|r| core::array::from_fn(|c| hm[(r, c)]));
    let j = inverse_factor::<N>(&hm);
    let mut g = [0.0; N];
    for (i, v) in g.iter_mut().enumerate() {
        *v = (i as f64 * 0.7).sin() - 0.2;
    }
    let data = moves_of(&h);
    let (mut x, mut full) = ([0.0; N], [0.0; N]);
    unconstrained(data, &g, &mut x);
    dense::unconstrained(&j, &g, &mut full);
    let norm = |v: &[f64]| v.iter().fold(0.0f64, |m, e| m.max(e.abs()));
    let h_norm = data
        .h
        .iter()
        .map(|r| r.iter().map(|e| e.abs()).sum::<f64>());
    let h_norm = h_norm.fold(0.0f64, f64::max);
    let residual: [f64; N] =
        core::array::from_fn(|i| data.h[i].iter().zip(&x).map(|(a, b)| a * b).sum::<f64>() + g[i]);
    let backward = 1e-13 * (h_norm * norm(&x) + norm(&g));
    assert!(
        norm(&residual) <= backward,
        "N {N}: ‖Hx + g‖ {:e}",
        norm(&residual)
    );
    let scale = norm(&full).max(1.0);
    for (i, (u, d)) in x.iter().zip(&full).enumerate() {
        assert!(
            (u - d).abs() <= 1e-13 * cond_inf(data.h) * scale,
            "N {N}, x[{i}]: {u} vs {d}"
        );
    }
}

/// `‖H‖∞ ‖H⁻¹‖∞` of a symmetric positive definite `H`, `H⁻¹` by Gauss–Jordan.
#[allow(clippy::needless_range_loop)] // matrix indices, as in the formulas
fn cond_inf<const N: usize>(h: &[[f64; N]; N]) -> f64 {
    let mut a = *h;
    let mut inv: [[f64; N]; N] =
        core::array::from_fn(|r| core::array::from_fn(|c| f64::from(u8::from(r == c))));
    for c in 0..N {
        let p = a[c][c];
        for k in 0..N {
            a[c][k] /= p;
            inv[c][k] /= p;
        }
        for r in (0..N).filter(|&r| r != c) {
            let f = a[r][c];
            for k in 0..N {
                a[r][k] -= f * a[c][k];
                inv[r][k] -= f * inv[c][k];
            }
        }
    }
    let norm = |m: &[[f64; N]; N]| {
        m.iter()
            .map(|r| r.iter().map(|e| e.abs()).sum::<f64>())
            .fold(0.0, f64::max)
    };
    norm(h) * norm(&inv)
}

#[test]
fn upper_unconstrained_matches_the_dense_product() {
    upper_unconstrained_is_dense::<1>();
    upper_unconstrained_is_dense::<3>();
    upper_unconstrained_is_dense::<4>();
    upper_unconstrained_is_dense::<7>();
    upper_unconstrained_is_dense::<30>();
}

/// The kernel in f32 on the MPC layout (data rounded from f64, as the generator emits them):
/// every solve optimal, on a warm-started sequence as a law runs it, and its optimum within
/// 1e-4 (relative to the moves' scale) of the f64 kernel's on the same rounded data
/// (measured: 3.2e-5, about twice the f32 violation tolerance of 1.7e-5).
#[test]
fn f32_kernel_agrees_with_f64_on_mpc_qps() {
    const N: usize = 12;
    const M: usize = 24;
    const L: usize = 78;
    let d64 = super::chain::tests::mpc_qp::<N>(1);
    let h32: [[f32; N]; N] = d64.h.map(|row| row.map(|v| v as f32));
    let start32: Vec<f32> = d64.start.iter().map(|&v| v as f32).collect();
    let inv32: [[f32; N]; N] = d64.inverse.map(|row| row.map(|v| v as f32));
    let d32: &'static BoundedMoves<'static, N, f32> = Box::leak(Box::new(BoundedMoves {
        h: Box::leak(Box::new(h32)),
        inverse: Box::leak(Box::new(inv32)),
        start: Box::leak(start32.into_boxed_slice()),
        inputs: 1,
        du: true,
        u: true,
    }));
    // The f64 reference on exactly the f32 data (the rounding of H is not the kernel's).
    let exact = super::chain::tests::leak(h32.map(|row| row.map(f64::from)), 1);
    let (mut w32, mut w64) = (
        QpWorkspace::<N, M, L, f32>::new(),
        QpWorkspace::<N, M, L>::new(),
    );
    let mut rng = Rng(7);
    let (mut constrained, mut worst) = (0, 0.0f64);
    for s in 0..400 {
        let t = f64::from(s) * 0.37;
        let g: [f64; N] =
            core::array::from_fn(|i| 3.0 * (t + i as f64).sin() + rng.range(-0.5, 0.5));
        let lower: [f64; M] = core::array::from_fn(|i| if i < N { -0.4 } else { -1.0 });
        let upper: [f64; M] = core::array::from_fn(|i| if i < N { 0.3 } else { 0.8 });
        let (g32, lo32, up32) = (
            g.map(|v| v as f32),
            lower.map(|v| v as f32),
            upper.map(|v| v as f32),
        );
        let (mut x32, mut x64) = ([0.0f32; N], [0.0; N]);
        let a = solve(d32, &g32, &lo32, &up32, 10 * M, &mut w32, &mut x32);
        let b = solve(
            exact,
            &g32.map(f64::from),
            &lo32.map(f64::from),
            &up32.map(f64::from),
            10 * M,
            &mut w64,
            &mut x64,
        );
        assert_eq!(a.status, QpStatus::Optimal, "{s}: {a:?}");
        assert_eq!(b.status, QpStatus::Optimal, "{s}: {b:?}");
        constrained += usize::from(a.active > 0);
        let scale = x64.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        let err = x32
            .iter()
            .zip(&x64)
            .fold(0.0f64, |m, (a, b)| m.max((f64::from(*a) - b).abs()));
        worst = worst.max(err / scale);
    }
    println!(
        "f32 against f64: largest deviation {worst:.3e} of the scale; {constrained} constrained"
    );
    assert!(constrained > 200, "{constrained}");
    assert!(worst <= 1e-4, "{worst:e}");
}

/// The in-memory QP takes `H⁻¹` from its caller and refuses one that is not: an entry off by
/// 1e-4, a NaN, a wrong length; it takes the true one.
#[cfg(feature = "alloc")]
#[test]
fn heap_qp_refuses_an_inverse_that_is_not() {
    let data = super::chain::tests::mpc_qp::<6>(1);
    let h = data.h.as_flattened().to_vec();
    let inverse = data.inverse.as_flattened().to_vec();
    let qp = |inverse: &[f64]| super::HeapQp::<f64>::new(h.clone(), inverse, 1, true, true);
    assert!(qp(&inverse).is_some());
    let mut off = inverse.clone();
    off[7] += 1e-4;
    assert!(qp(&off).is_none());
    off[7] = f64::NAN;
    assert!(qp(&off).is_none());
    assert!(qp(&inverse[1..]).is_none());
}
