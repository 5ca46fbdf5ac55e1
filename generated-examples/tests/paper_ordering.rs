//! The paper's claim on its own scenario: over five wind seeds of the full 100 s
//! flight, tracking improves MPC → STSMDO → ASTSMDO, no controller diverges, and the
//! super-twisting observers cost no extra rotor effort (E_r within 1 % of MPC's).
//!
//! The paper also ranks SMDO between MPC and STSMDO. That part does not reproduce: with the
//! raw α·sgn σ at Ts = 0.01 s SMDO diverges, and with the shipped equivalent-injection filter
//! (`observer.smdo.filter`) it tracks better than both super-twisting observers. The test
//! asserts what we measured (SMDO below MPC and not diverging) and says so, rather than hide it;
//! README "Paper reproduction" has the numbers.
//!
//! About 3 s in the test profile; `cargo test -p generated-examples --test paper_ordering`.

use generated_examples::paper;
use quadctl_runtime::ObserverKind;
use quadctl_sim::{run, RunOptions};
use quadctl_spec::Scenario;

const SEEDS: [u64; 5] = [1, 2, 3, 4, 5];

/// Mean ISE, IAE and E_r over the seeds, and how many runs diverged.
fn fly(kind: ObserverKind) -> ([f64; 3], usize) {
    let mut sum = [0.0; 3];
    let mut diverged = 0;
    for seed in SEEDS {
        let mut scenario = Scenario::paper();
        scenario.seed = seed;
        let mut controller = paper::controller();
        controller.set_observer(kind);
        let result = match run(&mut controller, &scenario, &RunOptions::default()) {
            Ok(r) => r,
            Err(e) => panic!("the run could not start: {e}"),
        };
        if result.diverged {
            diverged += 1;
        }
        let m = &result.metrics;
        for (s, v) in sum.iter_mut().zip([m.ise, m.iae, m.er]) {
            *s += v / SEEDS.len() as f64;
        }
    }
    (sum, diverged)
}

#[test]
fn tracking_improves_mpc_stsmdo_astsmdo_at_no_extra_effort() {
    let (mpc, d_mpc) = fly(ObserverKind::None);
    let (smdo, d_smdo) = fly(ObserverKind::Smdo);
    let (st, d_st) = fly(ObserverKind::Stsmdo);
    let (ast, d_ast) = fly(ObserverKind::Astsmdo);
    assert_eq!(
        (d_mpc, d_smdo, d_st, d_ast),
        (0, 0, 0, 0),
        "diverged runs (MPC, SMDO, STSMDO, ASTSMDO)"
    );
    for (i, name) in ["ISE", "IAE"].iter().enumerate() {
        assert!(
            ast[i] < st[i] && st[i] < mpc[i],
            "{name}: ASTSMDO {} < STSMDO {} < MPC {} does not hold",
            ast[i],
            st[i],
            mpc[i]
        );
        assert!(
            smdo[i] < mpc[i],
            "{name}: SMDO {} ≥ MPC {}",
            smdo[i],
            mpc[i]
        );
    }
    for (name, er) in [("STSMDO", st[2]), ("ASTSMDO", ast[2])] {
        let rel = (er - mpc[2]).abs() / mpc[2];
        assert!(
            rel < 0.01,
            "{name}: E_r {er} is {rel:.4} off MPC's {}",
            mpc[2]
        );
    }
}
