//! The sparse Clarabel QP against the closed-form condensed solution, no bounds.

mod common;

use common::*;
use quadctl_reference::{ClarabelMpc, ReferenceSettings};
use quadctl_runtime::{MpcLaw, Preview, SolveStatus};

/// Relative agreement reached: ‖ΔU − ΔU*‖∞ ≤ tol · max(‖ΔU*‖∞, 1e-3).
fn check(
    spec: &quadctl_spec::MpcSpec,
    ts: f64,
    seed: u64,
    cases: usize,
    tol: f64,
    settings: &ReferenceSettings,
) {
    let mut rng = Rng(seed);
    let mut mpc = ClarabelMpc::new(spec, ts, settings).expect("valid spec");
    let mut worst: f64 = 0.0;
    for _ in 0..cases {
        let x = rng.vec6(2.0);
        let u_prev = rng.vec3(1.0);
        let sp = preview(&mut rng, spec.hp, 3.0);
        let cf = condensed(spec, ts, &x, &u_prev, &sp);
        let exact = dense_solve(&cf.h, &cf.f);
        let sol = mpc
            .solve_full(&x, &u_prev, Preview::Samples(&sp))
            .expect("solved");
        assert_eq!(sol.du.len(), 3 * spec.hu);
        let rel = max_diff(&sol.du, &exact) / max_abs(&exact).max(1e-3);
        worst = worst.max(rel);
        let (first, status) = mpc.solve(&x, &u_prev, Preview::Samples(&sp));
        assert_eq!(status, SolveStatus::Unconstrained);
        assert!(max_diff(&first, &exact[..3]) <= tol * max_abs(&exact).max(1e-3));
    }
    eprintln!(
        "hp {} hu {} hw {}: worst relative error {worst:.2e}",
        spec.hp, spec.hu, spec.hw
    );
    assert!(worst <= tol, "worst relative error {worst:e} > {tol:e}");
}

#[test]
fn small_problem_matches_closed_form_hw1() {
    let spec = mpc(0.3, 8, 3, 1, [1.0, 4.0, 0.5], [1e-2, 3e-2, 1e-3]);
    check(&spec, 0.05, 1, 20, 1e-7, &ReferenceSettings::default());
}

#[test]
fn small_problem_matches_closed_form_hw2() {
    let spec = mpc(0.2, 8, 3, 2, [2.0, 1.0, 1.0], [1e-1, 1e-2, 5e-2]);
    check(&spec, 0.05, 2, 20, 1e-7, &ReferenceSettings::default());
}

#[test]
fn small_problem_matches_closed_form_without_data_updating() {
    let spec = mpc(0.3, 8, 3, 1, [1.0, 4.0, 0.5], [1e-2, 3e-2, 1e-3]);
    let settings = ReferenceSettings {
        data_updating: false,
        ..ReferenceSettings::default()
    };
    check(&spec, 0.05, 3, 10, 1e-7, &settings);
}

#[test]
fn paper_rotation_matches_closed_form() {
    let spec = mpc(0.1, 10, 3, 1, [1e4; 3], [1.0; 3]);
    check(&spec, 0.01, 4, 10, 1e-7, &ReferenceSettings::default());
}

/// The paper's translational MPC: 90 moves, condition number of H ≈ 7e5.
#[test]
fn paper_translation_matches_closed_form() {
    let spec = mpc(1.5, 150, 30, 1, [1.0; 3], [1e-3; 3]);
    check(&spec, 0.01, 5, 4, 1e-7, &ReferenceSettings::default());
}

/// A short preview holds its last point; an empty one holds z(k).
#[test]
fn preview_holds_last_point() {
    let spec = mpc(0.3, 8, 3, 1, [1.0; 3], [1e-2; 3]);
    let mut mpc = ClarabelMpc::new(&spec, 0.05, &ReferenceSettings::default()).unwrap();
    let x = [0.1, -0.2, 0.3, 0.0, 0.1, -0.1];
    let u = [0.2, 0.0, -0.1];
    let short = [[1.0, 2.0, 3.0], [1.5, 2.5, 3.5]];
    let full: Vec<[f64; 3]> = (0..=8).map(|i| short[i.min(1)]).collect();
    let a = mpc.solve_full(&x, &u, Preview::Samples(&short)).unwrap();
    let b = mpc.solve_full(&x, &u, Preview::Samples(&full)).unwrap();
    assert!(max_diff(&a.du, &b.du) < 1e-12);
    let z = [x[0], x[1], x[2]];
    let empty = mpc.solve_full(&x, &u, Preview::Samples(&[])).unwrap();
    let held = mpc.solve_full(&x, &u, Preview::Constant(z)).unwrap();
    assert!(max_diff(&empty.du, &held.du) < 1e-12);
}
