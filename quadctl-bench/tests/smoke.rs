//! `run_report` with tiny counts: every case is there, with finite positive times, and the
//! JSON has exactly the documented keys (extra top-level keys allowed).

use quadctl_bench::{run_report, BenchOptions, CASES};

#[test]
fn a_quick_report_has_every_case_with_positive_times_and_the_agreed_json() {
    let report = match run_report(&BenchOptions::quick()) {
        Ok(r) => r,
        Err(e) => panic!("run_report failed: {e}"),
    };
    let names: Vec<&str> = report.cases.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, CASES);
    for c in &report.cases {
        for (what, x) in [("median", c.timing.median_ns), ("p99", c.timing.p99_ns)] {
            assert!(x.is_finite() && x > 0.0, "{}: {what} = {x}", c.name);
        }
        assert!(
            c.timing.p99_ns >= c.timing.median_ns,
            "{}: p99 < median",
            c.name
        );
    }
    let r = &report.ratios;
    for x in [
        r.reference_over_generated,
        r.reference_over_generated_constrained,
        r.generated_over_bare,
    ] {
        assert!(x.is_finite() && x > 0.0, "ratio {x}");
    }

    let json = report.to_json();
    let cases = json["cases"].as_array().expect("cases is an array");
    assert_eq!(cases.len(), CASES.len());
    for (case, name) in cases.iter().zip(CASES) {
        let object = case.as_object().expect("a case is an object");
        let mut keys: Vec<&str> = object.keys().map(String::as_str).collect();
        keys.sort_unstable();
        assert_eq!(keys, ["median_ns", "name", "p99_ns"]);
        assert_eq!(case["name"], name);
        assert!(case["median_ns"].as_f64().is_some_and(|x| x > 0.0));
        assert!(case["p99_ns"].as_f64().is_some_and(|x| x > 0.0));
    }
    let ratios = json["ratios"].as_object().expect("ratios is an object");
    let mut keys: Vec<&str> = ratios.keys().map(String::as_str).collect();
    keys.sort_unstable();
    assert_eq!(
        keys,
        [
            "generated_over_bare",
            "reference_over_generated",
            "reference_over_generated_constrained"
        ]
    );
    assert!(ratios.values().all(|v| v.as_f64().is_some_and(|x| x > 0.0)));

    // The measured step stacks: a plausible depth (above the painting guard, below the
    // constrained controller's own state, which is held in the controller, not on the stack).
    let bytes = json["bytes"].as_object().expect("bytes is an object");
    let ceiling = report.bytes.constrained_state as u64;
    for key in ["paper_step_stack", "constrained_step_stack"] {
        let depth = bytes.get(key).and_then(|v| v.as_u64());
        assert!(
            depth.is_some_and(|d| d > quadctl_bench::stack::GUARD_BYTES as u64 && d < ceiling),
            "bytes.{key} = {depth:?} (ceiling {ceiling})"
        );
    }
    for key in [
        "paper_const",
        "paper_translation_const",
        "paper_rotation_const",
        "constrained_const",
        "constrained_translation_const",
        "constrained_rotation_const",
        "paper_state",
        "constrained_state",
        "command",
    ] {
        assert!(
            bytes.get(key).is_some_and(|v| v.as_u64().is_some()),
            "bytes.{key}"
        );
    }

    let table = report.to_table();
    for name in CASES {
        assert!(table.contains(name), "the table lists {name}");
    }
    assert!(
        table.contains("stack per step (measured, painting): paper "),
        "the table gives the step stacks"
    );
}

#[test]
fn cpuinfo_gives_the_model_and_the_processor_count() {
    let text = "processor\t: 0\nmodel name\t: Example CPU @ 2.0GHz\n\nprocessor\t: 1\nmodel name\t: Example CPU @ 2.0GHz\n";
    assert_eq!(
        quadctl_bench::parse_cpuinfo(text),
        ("Example CPU @ 2.0GHz".to_string(), 2)
    );
    assert_eq!(quadctl_bench::parse_cpuinfo(""), ("unknown".to_string(), 0));
}

#[test]
fn the_qp_replay_reproduces_the_flown_moves_and_solves_on_active_bounds() {
    // One second of the take-off: the bounds are active from the first samples on.
    let flight = match quadctl_bench::qp_replay::record_takeoff(Some(1.0)) {
        Ok(f) => f,
        Err(e) => panic!("recording the take-off failed: {e}"),
    };
    let mut warm = quadctl_bench::qp_replay::QpReplay::new(&flight, false);
    let pass = warm.pass();
    assert_eq!(pass.samples, flight.len());
    // Same inputs, same law state as in flight: the same first moves, bit for bit.
    assert_eq!(pass.max_deviation, 0.0, "{pass:?}");
    assert!(2 * pass.solved > pass.samples, "{pass:?}");
    assert_eq!(pass.fallbacks, 0, "{pass:?}");
    // The first sample, from rest with every axis saturated (the take-off's costliest QPs),
    // is optimal with its three solves together well under one solve's iteration cap: the
    // cap guards, it does not bound the flight.
    quadctl_runtime::MpcLaw::reset(warm.law_mut());
    match warm.solve_at(0) {
        Some((_, quadctl_runtime::SolveStatus::Optimal { iterations, .. })) => assert!(
            usize::from(iterations)
                < quadctl_bench::generated::paper_constrained::TRANSLATION_MAX_ITERATIONS / 2,
            "{iterations} iterations"
        ),
        other => panic!("the first sample: {other:?}"),
    }
    // Cold solves reach the same optimum (unique: H is positive definite), to rounding.
    let mut cold = quadctl_bench::qp_replay::QpReplay::new(&flight, true);
    let cold_pass = cold.pass();
    assert!(cold_pass.max_deviation < 1e-9, "{cold_pass:?}");
    assert!(
        cold_pass.iterations_total > pass.iterations_total,
        "{cold_pass:?} {pass:?}"
    );
}
