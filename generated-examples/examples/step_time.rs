//! Time the generated laws and the whole controller step (the budget: ≤ 1 µs for the
//! paper's unconstrained step).
//!
//! `cargo run -p generated-examples --example step_time --release`

use std::hint::black_box;
use std::time::Instant;

use generated_examples::{paper, paper_constrained};
use quadctl_runtime::{Controller, Measurement, MpcLaw, Preview};

fn preview(k: usize) -> Vec<[f64; 3]> {
    (0..=150)
        .map(|i| {
            let t = (k + i) as f64 * 0.01 * 2.22e-2 * std::f64::consts::PI;
            [5.0 * t.sin(), 5.0 * t.cos(), 2.0]
        })
        .collect()
}

/// Median over 7 rounds of the mean time per call, in ns.
fn time(mut f: impl FnMut(usize)) -> f64 {
    let n = 20_000;
    let mut rounds: Vec<f64> = (0..7)
        .map(|_| {
            let start = Instant::now();
            for k in 0..n {
                f(k);
            }
            start.elapsed().as_secs_f64() * 1e9 / n as f64
        })
        .collect();
    rounds.sort_by(f64::total_cmp);
    rounds[3]
}

fn main() {
    let pv = preview(0);
    let x = [5.0, 0.1, 2.0, 0.3, -0.2, 0.0];
    let u = [0.05, -0.02, 0.01];
    let mut t = paper::TranslationMpc::new();
    let mut r = paper::RotationMpc::new();
    let law_t = time(|k| {
        let xk = [x[0] + k as f64 * 1e-9, x[1], x[2], x[3], x[4], x[5]];
        black_box(t.solve(black_box(&xk), &u, Preview::Samples(black_box(&pv))));
    });
    let law_r = time(|_| {
        black_box(r.solve(
            black_box(&x),
            &u,
            Preview::Constant(black_box([0.01, -0.02, 0.0])),
        ));
    });
    let mut c = paper::controller();
    let m = Measurement {
        p: [0.0, 5.0, 2.0],
        v: [0.35, 0.0, 0.0],
        ..Measurement::default()
    };
    let step = time(|_| {
        black_box(c.step(black_box(&m), black_box(&pv)));
    });
    let mut cc = paper_constrained::controller();
    let step_c = time(|_| {
        black_box(cc.step(black_box(&m), black_box(&pv)));
    });
    // Far from the set-point (at the origin, the orbit 5.4 m away): the bounds are active and
    // the dual active-set solver runs on every axis.
    let mut law_c = paper_constrained::TranslationMpc::new();
    let far = [0.0; 6];
    let (_, status) = law_c.solve(&far, &[0.0; 3], Preview::Samples(&pv));
    let law_qp = time(|_| {
        black_box(law_c.solve(black_box(&far), &[0.0; 3], Preview::Samples(black_box(&pv))));
    });
    println!("paper translation law: {law_t:.0} ns, rotation law: {law_r:.0} ns");
    println!("paper-constrained translation law with active bounds ({status:?}): {law_qp:.0} ns");
    println!(
        "paper full step: {step:.0} ns; paper-constrained full step (near hover): {step_c:.0} ns"
    );
    println!(
        "constants: paper {} B, paper-constrained {} B",
        paper::CONST_BYTES,
        paper_constrained::CONST_BYTES
    );
}
