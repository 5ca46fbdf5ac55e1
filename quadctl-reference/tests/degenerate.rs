//! Degenerate optima: u(k−1) exactly on a bound, Δu bounds whose sum lands exactly on the u
//! bound, rows that coincide. The active rows are then linearly dependent (and some have zero
//! multipliers); the polish must still succeed with the DEFAULT settings, and its ΔU must equal
//! an independent solution: the condensed QP (explicit matrix powers, `common::condensed`)
//! solved by quadctl-runtime's dense dual active-set kernel (its test oracle).

#![allow(clippy::needless_range_loop)] // index loops read like the matrix formulas they check

mod common;

use common::*;
use quadctl_reference::{BoundKind, ClarabelMpc, FullSolution, ReferenceSettings};
use quadctl_runtime::qp::dense::{self, QpData, QpWorkspace};
use quadctl_runtime::qp::QpStatus;
use quadctl_runtime::{MpcLaw, Preview, SolveStatus};
use quadctl_spec::{Constraints, MpcSpec};

/// Moves per axis (H_u) of the small test problem.
const HU: usize = 6;
/// Its condensed variables: moves × axes.
const N: usize = 3 * HU;
/// Its condensed rows: the Δu rows, then the u rows.
const M: usize = 2 * N;
/// Its sample time (s).
const TS: f64 = 0.05;
/// Agreement demanded of the polished ΔU with the independent solution.
const TOL: f64 = 1e-9;

/// Bounds on multiples of 1/4 (exact in binary), so coincidences are exact. Axis 0:
/// Δu_max = 0, so from u(k−1) = u_max the rows u_j ≤ u_max and Δu_j ≤ 0 coincide. Axis 1:
/// three moves of Δu_max from u(k−1) = 0.25 end exactly on u_max = 1, so u_2 ≤ u_max is the
/// sum of the three Δu rows. Axis 2: four moves of Δu_min from u_max = 0.5 end exactly on
/// u_min = −0.5 (the same staircase downwards).
fn spec() -> MpcSpec {
    let mut spec = mpc(0.3, 12, HU, 1, [1.0, 2.0, 0.5], [1e-2, 1e-3, 5e-2]);
    spec.constraints = Some(Constraints {
        u_min: Some([-1.0, -1.0, -0.5]),
        u_max: Some([1.0, 1.0, 0.5]),
        du_min: Some([-0.5, -0.25, -0.25]),
        du_max: Some([0.0, 0.25, 0.25]),
        max_iterations: 100,
    });
    spec
}

/// Cholesky factor L (H = L Lᵀ) of a symmetric positive definite matrix.
fn cholesky<const N: usize>(h: &[Vec<f64>]) -> [[f64; N]; N] {
    let mut l = [[0.0; N]; N];
    for i in 0..N {
        for j in 0..=i {
            let s: f64 = (0..j).map(|k| l[i][k] * l[j][k]).sum();
            if i == j {
                let d = h[i][i] - s;
                assert!(d > 0.0, "H is not positive definite");
                l[i][i] = d.sqrt();
            } else {
                l[i][j] = (h[i][j] - s) / l[j][j];
            }
        }
    }
    l
}

/// J = L⁻ᵀ (so J Jᵀ = H⁻¹), the factor the runtime kernel takes.
fn inverse_factor<const N: usize>(h: &[Vec<f64>]) -> [[f64; N]; N] {
    let l = cholesky::<N>(h);
    // Solve L Y = I column by column (forward substitution): Y = L⁻¹, then J = Yᵀ.
    let mut y = [[0.0; N]; N];
    for c in 0..N {
        for i in 0..N {
            let rhs = if i == c { 1.0 } else { 0.0 };
            let s: f64 = (0..i).map(|k| l[i][k] * y[k][c]).sum();
            y[i][c] = (rhs - s) / l[i][i];
        }
    }
    core::array::from_fn(|i| core::array::from_fn(|j| y[j][i]))
}

/// The condensed rows in ΔU (variables ordered by move, then axis): Δu_{j,a}, then
/// u_{j,a} − u_prev_a = Σ_{c ≤ j} Δu_{c,a}.
fn rows<const N: usize, const M: usize>() -> [[f64; N]; M] {
    let mut a = [[0.0; N]; M];
    for v in 0..N {
        a[v][v] = 1.0;
        let (j, axis) = (v / 3, v % 3);
        for c in 0..=j {
            a[N + v][3 * c + axis] = 1.0;
        }
    }
    a
}

/// The independent optimum: ΔU of min ΔUᵀHΔU − 2fᵀΔU under the bounds, by the runtime kernel.
fn independent<const N: usize, const M: usize>(
    spec: &MpcSpec,
    ts: f64,
    x: &[f64; 6],
    u_prev: &[f64; 3],
    sp: &[[f64; 3]],
) -> Vec<f64> {
    assert_eq!(
        (N, M),
        (3 * spec.hu, 6 * spec.hu),
        "sizes of the condensed QP"
    );
    let c = spec.constraints.as_ref().unwrap();
    let (du_min, du_max) = (c.du_min.unwrap(), c.du_max.unwrap());
    let (u_min, u_max) = (c.u_min.unwrap(), c.u_max.unwrap());
    let cf = condensed(spec, ts, x, u_prev, sp);
    let j = Box::new(inverse_factor::<N>(&cf.h));
    let a = Box::new(rows::<N, M>());
    let g: [f64; N] = core::array::from_fn(|i| -cf.f[i]);
    let mut lower = [0.0; M];
    let mut upper = [0.0; M];
    for v in 0..N {
        let axis = v % 3;
        (lower[v], upper[v]) = (du_min[axis], du_max[axis]);
        (lower[N + v], upper[N + v]) = (u_min[axis] - u_prev[axis], u_max[axis] - u_prev[axis]);
    }
    let mut ws = Box::new(QpWorkspace::<N, M>::new());
    let mut du = [0.0; N];
    let data = QpData { j: &j, a: &a };
    let out = dense::solve(&data, &g, &lower, &upper, 10_000, &mut ws, &mut du);
    assert_eq!(out.status, QpStatus::Optimal, "independent solve: {out:?}");
    du.to_vec()
}

/// Rows of the polished solution that hold with equality (|slack| ≤ 1e-12).
fn binding(sol: &FullSolution) -> usize {
    sol.rows.iter().filter(|r| r.slack.abs() <= 1e-12).count()
}

/// Checks one case of the small problem; returns the binding row count and the error.
fn check(mpc: &mut ClarabelMpc, x: &[f64; 6], u_prev: &[f64; 3], sp: &[[f64; 3]]) -> (usize, f64) {
    let want = independent::<N, M>(&spec(), TS, x, u_prev, sp);
    check_against(mpc, x, u_prev, sp, &want)
}

/// Checks the reference's solution against `want`, the independent ΔU; returns the binding
/// row count and ‖ΔU − want‖∞.
fn check_against(
    mpc: &mut ClarabelMpc,
    x: &[f64; 6],
    u_prev: &[f64; 3],
    sp: &[[f64; 3]],
    want: &[f64],
) -> (usize, f64) {
    let sol = mpc
        .solve_full(x, u_prev, Preview::Samples(sp))
        .expect("feasible QP solved");
    let err = max_diff(&sol.du, want);
    assert!(
        sol.polished,
        "polish failed: active {:?}, ΔU off the independent optimum by {err:e}",
        sol.active
    );
    assert!(
        err <= TOL,
        "polished ΔU {:?} vs independent {want:?}: {err:e}",
        sol.du
    );
    assert!(max_diff(&sol.first_move(), &want[..3]) <= TOL);
    for row in &sol.rows {
        assert!(
            row.slack >= -1e-12,
            "{:?} violated: {:e}",
            row.bound,
            row.slack
        );
        assert!(
            row.dual >= -1e-9,
            "{:?}: multiplier {:e}",
            row.bound,
            row.dual
        );
    }
    let (first, status) = mpc.solve(x, u_prev, Preview::Samples(sp));
    assert!(max_diff(&first, &want[..3]) <= TOL);
    assert!(matches!(status, SolveStatus::Optimal { .. }), "{status:?}");
    (binding(&sol), err)
}

/// ‖ΔU − want‖∞ of the interior point alone (polish off): what the reference answered when
/// its polish failed.
fn unpolished_error(
    spec: &MpcSpec,
    ts: f64,
    x: &[f64; 6],
    u_prev: &[f64; 3],
    sp: &[[f64; 3]],
    want: &[f64],
) -> f64 {
    let settings = ReferenceSettings {
        polish: false,
        ..ReferenceSettings::default()
    };
    let mut ipm = ClarabelMpc::new(spec, ts, &settings).unwrap();
    let sol = ipm.solve_full(x, u_prev, Preview::Samples(sp)).unwrap();
    max_diff(&sol.du, want)
}

/// The constructed case: u(k−1) on u_max on axis 0 and 2, at the foot of the staircase on
/// axis 1; the target far above on axes 0 and 1 (pushing further out), far below on axis 2.
#[test]
fn dependent_active_rows_polish_to_the_exact_optimum() {
    let spec = spec();
    let x = [0.0; 6];
    let u_prev = [1.0, 0.25, 0.5];
    let sp = vec![[5.0, 5.0, -5.0]; spec.hp + 1];
    let mut mpc = ClarabelMpc::new(&spec, TS, &ReferenceSettings::default()).unwrap();
    let (binding, _) = check(&mut mpc, &x, &u_prev, &sp);
    let sol = mpc.solve_full(&x, &u_prev, Preview::Samples(&sp)).unwrap();
    // Axis 0 holds; axis 1 climbs three steps of 0.25; axis 2 falls four steps of 0.25.
    let exact: Vec<f64> = (0..HU)
        .flat_map(|j| {
            [
                0.0,
                if j < 3 { 0.25 } else { 0.0 },
                if j < 4 { -0.25 } else { 0.0 },
            ]
        })
        .collect();
    assert!(max_diff(&sol.du, &exact) <= TOL, "{:?}", sol.du);
    // Axis 0: every u and Δu_max row (2·H_u); axis 1: three Δu rows, u_2 … u_5 (H_u + 1);
    // axis 2: four Δu rows, u_3 … u_5 (H_u + 1). 26 rows bind in an 18-dimensional ΔU.
    assert_eq!(binding, 4 * HU + 2, "binding rows {:?}", sol.rows);
    for axis in [0, 1, 2] {
        assert!(
            sol.active
                .iter()
                .any(|b| b.axis == axis && b.kind == BoundKind::UMax)
                || sol
                    .active
                    .iter()
                    .any(|b| b.axis == axis && b.kind == BoundKind::UMin),
            "axis {axis}: a u row is reported active: {:?}",
            sol.active
        );
    }
}

/// Random states and previews around the constructed case: u(k−1) on a bound (or on the foot
/// of a staircase) on every axis, the target pushing outwards or inwards, warm and cold solver.
#[test]
fn random_degenerate_cases_polish_to_the_exact_optimum() {
    let spec = spec();
    let mut rng = Rng(2024);
    let (mut worst, mut worst_unpolished) = (0.0f64, 0.0f64);
    for data_updating in [true, false] {
        let settings = ReferenceSettings {
            data_updating,
            ..ReferenceSettings::default()
        };
        let mut mpc = ClarabelMpc::new(&spec, TS, &settings).unwrap();
        let (mut cases, mut degenerate) = (0, 0);
        for k in 0..40 {
            // Points where rows coincide or a staircase starts.
            let on = [[1.0, -1.0, 0.5], [0.25, -0.25, 1.0], [0.5, -0.5, 0.0]];
            let u_prev = [0, 1, 2].map(|a| on[a][(k + a) % 3]);
            let x = rng.vec6(0.5);
            let push = rng.vec3(6.0);
            let sp: Vec<[f64; 3]> = preview(&mut rng, spec.hp, 0.5)
                .iter()
                .map(|p| [0, 1, 2].map(|a| p[a] + push[a]))
                .collect();
            let want = independent::<N, M>(&spec, TS, &x, &u_prev, &sp);
            let (binding, err) = check_against(&mut mpc, &x, &u_prev, &sp, &want);
            worst = worst.max(err);
            worst_unpolished =
                worst_unpolished.max(unpolished_error(&spec, TS, &x, &u_prev, &sp, &want));
            cases += 1;
            // More binding rows than variables: the active normals are dependent.
            degenerate += usize::from(binding > N);
        }
        assert!(
            degenerate >= 10,
            "only {degenerate} of {cases} cases were degenerate: the test would not test the fix"
        );
    }
    println!(
        "small degenerate cases: polished ΔU within {worst:.1e} of the independent optimum \
         (interior point alone: {worst_unpolished:.1e})"
    );
}

/// The paper's translational sizes (H_p 150, H_u 30) with the bounds that made degenerate
/// optima common: |u| ≤ 4, |Δu| ≤ 0.5, so from rest eight Δu steps end exactly on the u bound.
#[test]
fn paper_sizes_with_staircase_bounds_polish_to_the_exact_optimum() {
    const HU30: usize = 30;
    let mut spec = mpc(1.5, 150, HU30, 1, [1.0; 3], [1e-3; 3]);
    spec.constraints = Some(bounds(Some(4.0), Some(0.5)));
    let ts = 0.01;
    let mut mpc = ClarabelMpc::new(&spec, ts, &ReferenceSettings::default()).unwrap();
    let mut rng = Rng(77);
    let (mut worst, mut worst_unpolished, mut degenerate) = (0.0f64, 0.0f64, 0);
    let cases = 12;
    for k in 0..cases {
        // From rest, and with u(k−1) on a bound (or inside) per axis; targets metres away.
        let x = if k % 3 == 0 { [0.0; 6] } else { rng.vec6(2.0) };
        let u_prev = [0, 1, 2].map(|a| [0.0, 4.0, -4.0, 1.5][(k + a) % 4]);
        let push = rng.vec3(10.0);
        let sp: Vec<[f64; 3]> = preview(&mut rng, spec.hp, 1.0)
            .iter()
            .map(|p| [0, 1, 2].map(|a| p[a] + push[a]))
            .collect();
        let want = independent::<{ 3 * HU30 }, { 6 * HU30 }>(&spec, ts, &x, &u_prev, &sp);
        let (binding, err) = check_against(&mut mpc, &x, &u_prev, &sp, &want);
        worst = worst.max(err);
        worst_unpolished =
            worst_unpolished.max(unpolished_error(&spec, ts, &x, &u_prev, &sp, &want));
        degenerate += usize::from(binding > 3 * HU30);
    }
    assert!(
        degenerate >= cases / 3,
        "only {degenerate} of {cases} cases were degenerate"
    );
    println!(
        "paper sizes: {degenerate} of {cases} degenerate; polished ΔU within {worst:.1e} \
         (interior point alone: {worst_unpolished:.1e})"
    );
}
