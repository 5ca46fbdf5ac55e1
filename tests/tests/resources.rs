//! Constant data and stack use of the generated code, per spec.
//!
//! - Constant bytes: the module's `CONST_BYTES`, cross-checked against quadctl-codegen's
//!   design report (the same count, from the design rather than the emitted text).
//! - State: `size_of` the generated `Controller` (everything it holds, by value: laws with
//!   their QP workspaces, observers, held inputs).
//! - Stack: painted-stack measurement (`quadctl_bench::measure_stack`, the one `quadctl bench`
//!   reports; its own tests check it on known frames) of one `step` of an already-built,
//!   boxed controller (so that its state is not counted as stack). The figure depends on the profile: run with `--release` for the deployed one.
//!   Print: `cargo test -p quadctl-tests --test resources -- --nocapture`.

use quadctl_bench::measure_stack;
use quadctl_runtime::Measurement;
use quadctl_tests::{spec, GENERATED};

/// Generous ceiling on the stack of one step (the paper's QP workspaces live in the
/// controller, not on the stack; the largest local arrays are 30×30 f64 = 7.2 kB).
const STACK_CEILING: usize = 128 * 1024;

#[test]
fn const_bytes_match_the_design() {
    for g in GENERATED {
        let design =
            quadctl_codegen::design(&spec(g.file)).unwrap_or_else(|e| panic!("{}: {e}", g.file));
        assert_eq!(g.const_bytes, design.const_bytes(), "{}", g.file);
        assert!(g.const_bytes > 0);
    }
}

#[test]
fn stack_and_state_per_spec() {
    let profile = if cfg!(debug_assertions) {
        "debug"
    } else {
        "release"
    };
    for g in GENERATED {
        let mut ctl = (g.controller)();
        let preview: Vec<[f64; 3]> = (0..=ctl.preview_len())
            .map(|i| [8.0 + 0.01 * i as f64, -3.0, 2.0])
            .collect();
        let m = Measurement {
            v: [1.0, 0.0, 0.0],
            ..Measurement::default()
        };
        // Warm the controller up first, so the measured step is a typical (bounded) one.
        for _ in 0..3 {
            let _ = ctl.step(&m, &preview);
        }
        let used = measure_stack(|| {
            let cmd = ctl.step(&m, &preview);
            std::hint::black_box(cmd);
        });
        let Some(used) = used else {
            panic!("{}: stack measurement failed", g.file);
        };
        eprintln!(
            "{}: {} B constants, controller state {} B, stack of one step ≈ {} B ({profile})",
            g.file, g.const_bytes, g.controller_size, used
        );
        assert!(used > 0 && used < STACK_CEILING, "{}: {used} B", g.file);
    }
}
