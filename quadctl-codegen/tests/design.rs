//! The design against independent constructions: c2d against closed forms, the condensed
//! matrices against explicit loops on a small case, the folded first move against the dense
//! definition, the structure detection (a problem that links two axes is refused).

// Explicit index loops are the point here: an independent construction of the matrices.
#![allow(clippy::needless_range_loop)]

mod common;

use common::{paper, preview, rel_err, Rng};
use nalgebra::{DMatrix, DVector};
use quadctl_codegen::design::{self, c2d, Structure, SubsystemProblem};
use quadctl_codegen::Error;

#[test]
fn zoh_of_the_double_integrator_is_its_closed_form() {
    for ts in [0.01, 0.1, 0.37, 2.0] {
        let problem = SubsystemProblem::from_spec("translation", ts, &paper().translation);
        let (a, b) = c2d::zoh(&problem.a_c, &problem.b_c, ts).expect("finite");
        let mut a_ref = DMatrix::<f64>::identity(6, 6);
        let mut b_ref = DMatrix::<f64>::zeros(6, 3);
        for i in 0..3 {
            a_ref[(i, i + 3)] = ts;
            b_ref[(i, i)] = ts * ts / 2.0;
            b_ref[(i + 3, i)] = ts;
        }
        assert!(
            (&a - &a_ref).amax() <= 1e-14,
            "ts {ts}: A off by {:e}",
            (&a - &a_ref).amax()
        );
        assert!(
            (&b - &b_ref).amax() <= 1e-14,
            "ts {ts}: B off by {:e}",
            (&b - &b_ref).amax()
        );
    }
}

#[test]
fn expm_matches_a_rotation_with_scaling_and_squaring() {
    // exp([[0, w], [-w, 0]]·t) = [[cos, sin], [-sin, cos]]; w·t = 10 rad needs 5 squarings.
    for wt in [0.1, 1.0, 10.0] {
        let m = DMatrix::from_row_slice(2, 2, &[0.0, wt, -wt, 0.0]);
        let e = c2d::expm(&m).expect("finite");
        let r = DMatrix::from_row_slice(
            2,
            2,
            &[f64::cos(wt), f64::sin(wt), -f64::sin(wt), f64::cos(wt)],
        );
        assert!(
            (&e - &r).amax() <= 1e-13 * wt.max(1.0),
            "wt {wt}: off by {:e}",
            (&e - &r).amax()
        );
    }
    assert!(c2d::expm(&DMatrix::from_element(1, 1, f64::NAN)).is_none());
}

/// 2 × 2 product.
fn mul2(a: [[f64; 2]; 2], b: [[f64; 2]; 2]) -> [[f64; 2]; 2] {
    let mut c = [[0.0; 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            for k in 0..2 {
                c[i][j] += a[i][k] * b[k][j];
            }
        }
    }
    c
}

#[test]
fn condensed_matrices_equal_an_explicit_construction() {
    let (ts, q, r, tref) = (0.1, 2.0, 0.1, 0.25);
    for hw in [1usize, 2] {
        let (hp, hu) = (4usize, 2usize);
        let mut spec = paper();
        spec.sample_time = ts;
        spec.translation.hp = hp;
        spec.translation.hu = hu;
        spec.translation.hw = hw;
        spec.translation.tref = tref;
        spec.translation.q = [q; 3];
        spec.translation.r = [r; 3];
        let d = design::design(&spec).expect("designs");
        let kernel = &d.translation.kernels[0];
        let cd = &kernel.condensed;

        // Independent: A^j by repeated 2 × 2 products, C·A^j·B summed by hand.
        let a = [[1.0, ts], [0.0, 1.0]];
        let b = [ts * ts / 2.0, ts];
        let mut pow = vec![[[1.0, 0.0], [0.0, 1.0]]];
        for j in 1..=hp {
            pow.push(mul2(a, pow[j - 1]));
        }
        let cab = |j: usize| pow[j][0][0] * b[0] + pow[j][0][1] * b[1];
        let s = |n: usize| (0..n).map(cab).sum::<f64>();
        let rows = hp - hw + 1;
        let mut theta = vec![vec![0.0; hu]; rows];
        let mut psi = vec![[0.0; 2]; rows];
        let mut ups = vec![0.0; rows];
        for (row, i) in (hw..=hp).enumerate() {
            psi[row] = pow[i][0];
            ups[row] = s(i);
            for (c, t) in theta[row].iter_mut().enumerate() {
                if i > c {
                    *t = s(i - c);
                }
            }
        }
        let mut h = [[0.0; 2]; 2];
        for (i, hi) in h.iter_mut().enumerate() {
            for (j, hij) in hi.iter_mut().enumerate() {
                *hij = (0..rows)
                    .map(|k| theta[k][i] * q * theta[k][j])
                    .sum::<f64>()
                    + if i == j { r } else { 0.0 };
            }
        }
        for row in 0..rows {
            assert!((cd.psi_z[(row, 0)] - psi[row][0]).abs() <= 1e-12);
            assert!((cd.psi_z[(row, 1)] - psi[row][1]).abs() <= 1e-12);
            assert!((cd.upsilon_z[(row, 0)] - ups[row]).abs() <= 1e-12);
            for c in 0..hu {
                assert!(
                    (cd.theta_z[(row, c)] - theta[row][c]).abs() <= 1e-12,
                    "hw {hw} Θ[{row}][{c}]"
                );
                assert!((cd.g[(c, row)] - theta[row][c] * q).abs() <= 1e-12);
            }
        }
        for i in 0..2 {
            for j in 0..2 {
                assert!(
                    (cd.h[(i, j)] - h[i][j]).abs() <= 1e-12,
                    "hw {hw} H[{i}][{j}]"
                );
            }
        }
        // First move by hand: K1 = first row of H⁻¹·Θ_zᵀQ, the 2 × 2 inverse written out.
        let det = h[0][0] * h[1][1] - h[0][1] * h[1][0];
        let hinv0 = [h[1][1] / det, -h[0][1] / det];
        let mut rng = Rng::new(7 + hw as u64);
        let x = [
            rng.unit(),
            rng.unit(),
            rng.unit(),
            rng.unit(),
            rng.unit(),
            rng.unit(),
        ];
        let u_prev = rng.vec3(1.0);
        let pv = preview(&mut rng, hp + 1);
        let got = d.translation.first_move(&x, &u_prev, &pv);
        for axis in 0..3 {
            let (z, v) = (x[axis], x[axis + 3]);
            let err: Vec<f64> = (hw..=hp)
                .enumerate()
                .map(|(row, i)| {
                    let lam = (-(i as f64) * ts / tref).exp();
                    let target = pv[i][axis] - lam * (pv[0][axis] - z);
                    target - psi[row][0] * z - psi[row][1] * v - ups[row] * u_prev[axis]
                })
                .collect();
            let rhs: Vec<f64> = (0..hu)
                .map(|c| (0..rows).map(|k| theta[k][c] * q * err[k]).sum())
                .collect();
            let du = hinv0[0] * rhs[0] + hinv0[1] * rhs[1];
            assert!(
                (got[axis] - du).abs() <= 1e-12 * du.abs().max(1.0),
                "hw {hw} axis {axis}: {} vs {du}",
                got[axis]
            );
        }
    }
}

#[test]
fn folded_first_move_equals_the_dense_definition() {
    let spec = paper();
    let d = design::design(&spec).expect("designs");
    let mut rng = Rng::new(42);
    let mut worst: f64 = 0.0;
    for (sub, hp) in [(&d.translation, 150usize), (&d.rotation, 10)] {
        for trial in 0..40 {
            let x = [
                rng.unit() * 5.0,
                rng.unit() * 5.0,
                rng.unit() * 2.0,
                rng.unit(),
                rng.unit(),
                rng.unit(),
            ];
            let u_prev = rng.vec3(2.0);
            // Full, short (held at its last point), single and empty previews.
            let len = [hp + 1, hp + 40, hp / 2, 1, 0][trial % 5];
            let pv = preview(&mut rng, len);
            let folded = sub.first_move(&x, &u_prev, &pv);
            let dense = sub
                .dense_first_move(&x, &u_prev, &pv)
                .expect("dense design");
            worst = worst.max(rel_err(&folded, &dense));
        }
    }
    assert!(
        worst <= 1e-9,
        "folded vs dense first move: relative error {worst:e}"
    );
}

#[test]
fn the_paper_decouples_into_one_shared_kernel() {
    let d = design::design(&paper()).expect("designs");
    for sub in [&d.translation, &d.rotation] {
        assert_eq!(
            sub.structure,
            Structure {
                axis_kernel: vec![0, 0, 0]
            },
            "{}",
            sub.name()
        );
        assert_eq!(sub.kernels.len(), 1);
        assert_eq!(sub.kernels[0].axes, vec![0, 1, 2]);
        assert_eq!(sub.kernels[0].condensed.h.nrows(), sub.problem.mpc.hu);
    }
    // The peer solvers' figure for the paper's translational H: ≈ 7.3e5.
    assert!(
        (d.translation.cond_h / 7.3e5 - 1.0).abs() < 0.01,
        "cond(H) = {:e}",
        d.translation.cond_h
    );
}

#[test]
fn different_axis_weights_give_separate_kernels() {
    let mut spec = paper();
    spec.translation.q = [1.0, 1.0, 4.0];
    let d = design::design(&spec).expect("designs");
    assert_eq!(
        d.translation.structure,
        Structure {
            axis_kernel: vec![0, 0, 1]
        }
    );
    assert_eq!(d.translation.kernels[1].axes, vec![2]);
    // The whole-subsystem cond(H) spans both kernels' spectra, so it is at least each one's.
    for k in &d.translation.kernels {
        assert!(d.translation.cond_h >= k.condensed.cond * (1.0 - 1e-9));
    }
    let mut rng = Rng::new(3);
    let (x, u_prev, pv) = (
        [1.0, -2.0, 0.5, 0.1, 0.2, -0.3],
        rng.vec3(1.0),
        preview(&mut rng, 151),
    );
    let folded = d.translation.first_move(&x, &u_prev, &pv);
    let dense = d
        .translation
        .dense_first_move(&x, &u_prev, &pv)
        .expect("dense");
    assert!(rel_err(&folded, &dense) <= 1e-9);
}

#[test]
fn a_problem_that_links_two_axes_is_refused_by_key() {
    let spec = paper();
    let mut problem = SubsystemProblem::from_spec("rotation", spec.sample_time, &spec.rotation);
    // An x–y cross weight in Q: the spec format cannot say it, the design must notice it.
    problem.q[(0, 1)] = 2e3;
    problem.q[(1, 0)] = 2e3;
    let err = design::design_subsystem(&problem).expect_err("a linked problem");
    let text = err.to_string();
    assert!(
        text.contains("rotation.q") && text.contains("links two axes"),
        "{text}"
    );
    // A coupling entry in B also counts (exact zeros decide, not a tolerance).
    let mut problem = SubsystemProblem::from_spec("rotation", spec.sample_time, &spec.rotation);
    problem.b_c[(4, 0)] = 1e-9;
    assert!(design::design_subsystem(&problem).is_err());
}

#[test]
fn a_singular_hessian_is_reported_with_its_condition_number() {
    let mut spec = paper();
    spec.rotation.q = [0.0; 3];
    spec.rotation.r = [0.0; 3];
    match design::design(&spec) {
        Err(Error::NotPositiveDefinite { subsystem, cond }) => {
            assert_eq!(subsystem, "rotation");
            assert!(
                cond.is_infinite() || cond > design::MAX_CONDITION,
                "cond {cond}"
            );
            let text = Error::NotPositiveDefinite { subsystem, cond }.to_string();
            assert!(
                text.contains("cond(H)") && text.contains("rotation.r"),
                "{text}"
            );
        }
        other => panic!("expected NotPositiveDefinite, got {other:?}"),
    }
}

#[test]
fn bad_horizons_and_bounds_name_their_key() {
    let mut spec = paper();
    spec.translation.hu = 200;
    match design::design(&spec) {
        Err(Error::Design { key, .. }) => assert_eq!(key, "translation.hu"),
        other => panic!("expected a design error, got {other:?}"),
    }
    let mut spec = quadctl_spec::Spec::paper_constrained();
    if let Some(c) = spec.translation.constraints.as_mut() {
        c.u_min = Some([5.0, 0.0, 0.0]);
    }
    match design::design(&spec) {
        Err(Error::Design { key, message }) => {
            assert_eq!(key, "translation.constraints.u_min");
            assert!(message.contains("axis 0"), "{message}");
        }
        other => panic!("expected a design error, got {other:?}"),
    }
}

#[test]
fn qp_data_reproduces_the_dense_problem() {
    let d = design::design(&quadctl_spec::Spec::paper_constrained()).expect("designs");
    let mut rng = Rng::new(5);
    for sub in [&d.translation, &d.rotation] {
        let bounds = sub.bounds.expect("constrained");
        assert!(bounds.kinds.du && bounds.kinds.u);
        let kernel = &sub.kernels[0];
        let (cd, qp) = (&kernel.condensed, kernel.qp.as_ref().expect("qp data"));
        let n = cd.problem.hu;
        // J·Jᵀ = H⁻¹.
        let jjt_h = &qp.j * qp.j.transpose() * &cd.h;
        let id_err = (&jjt_h - DMatrix::<f64>::identity(n, n)).amax();
        assert!(id_err <= 1e-8, "{}: J·Jᵀ·H − I = {id_err:e}", sub.name());
        // Rows: first Δu_j, then u_j − u(k−1) = Σ_{c≤j} Δu_c.
        let moves = DVector::from_fn(n, |_, _| rng.unit());
        let rows = &qp.rows * &moves;
        let mut acc = 0.0;
        for j in 0..n {
            acc += moves[j];
            assert!((rows[j] - moves[j]).abs() <= 1e-15);
            assert!((rows[n + j] - acc).abs() <= 1e-12);
        }
        // The folded linear term f and J·Jᵀ·f against the dense ΔU* on one axis.
        for len in [sub.problem.mpc.hp + 1, 3, 0] {
            let x = DVector::from_vec(vec![rng.unit(), rng.unit()]);
            let u = DVector::from_element(1, rng.unit());
            let pv: Vec<DVector<f64>> = preview(&mut rng, len)
                .iter()
                .map(|p| DVector::from_element(1, p[0]))
                .collect();
            let f = qp.linear.apply(cd, &x, &u, &pv);
            let t = cd.reference(&x, &pv);
            let f_dense = &cd.g * (t - &cd.psi_z * &x - &cd.upsilon_z * &u);
            assert!(rel_err(f.as_slice(), f_dense.as_slice()) <= 1e-9);
            let moves = qp.unconstrained(&f);
            let dense = cd.dense_moves(&x, &u, &pv);
            assert!(
                rel_err(moves.as_slice(), dense.as_slice()) <= 1e-8,
                "{}",
                sub.name()
            );
        }
    }
}

#[test]
fn report_states_structure_sizes_and_bytes() {
    let d = design::design(&paper()).expect("designs");
    let report = d.report();
    assert_eq!(report.translation.variables, 30);
    assert_eq!(report.rotation.variables, 3);
    assert!(!report.translation.constrained);
    // Per kernel: 150 preview gains once per axis (450) + sum + shaping + 2 state + 1 input.
    assert_eq!(report.translation.const_bytes, 455 * 8);
    assert_eq!(
        report.const_bytes,
        report.translation.const_bytes + report.rotation.const_bytes
    );
    let text = report.to_string();
    for needle in [
        "paper",
        "decoupled, 3 axes share 1 kernel",
        "cond(H) = 7.251e5",
        "unconstrained",
        "B of constants",
    ] {
        assert!(text.contains(needle), "report lacks {needle:?}:\n{text}");
    }
    let spec = quadctl_spec::Spec::paper_constrained();
    let cap = spec
        .translation
        .constraints
        .as_ref()
        .map(|b| b.max_iterations);
    let c = design::design(&spec).expect("designs").report();
    assert!(
        c.translation.constrained
            && c.translation.constraint_rows == 60
            && Some(c.translation.max_iterations) == cap
    );
    assert!(c.to_string().contains("QP with 60 rows"));
}
