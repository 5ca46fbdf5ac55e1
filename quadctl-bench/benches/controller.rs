//! Criterion benches of the controller cases of `quadctl bench`, on the same recorded
//! flights (`quadctl_bench::Fixtures`): `cargo bench -p quadctl-bench --bench controller`.
//!
//! The plant's RK4 step has its own bench in quadctl-sim (`cargo bench -p quadctl-sim`);
//! `quadctl bench` times it in the same run as these.

use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use quadctl_bench::qp_replay::QpReplay;
use quadctl_bench::timing::{timed_calls, Case};
use quadctl_bench::Fixtures;

fn fixtures() -> Fixtures {
    match Fixtures::record(10.0, 3.0, quadctl_bench::DEFAULT_WINDOW) {
        Ok(f) => f,
        Err(e) => panic!("recording the bench flights failed: {e}"),
    }
}

fn bench<C: Case>(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    mut case: C,
) {
    group.bench_function(name, |b| {
        b.iter_custom(|iters| timed_calls(&mut case, iters))
    });
}

fn generated(c: &mut Criterion) {
    let f = fixtures();
    let mut group = c.benchmark_group("generated");
    group
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    bench(&mut group, "generated_step", f.generated_step());
    bench(&mut group, "generated_translation_mpc", f.translation_law());
    bench(&mut group, "generated_rotation_mpc", f.rotation_law());
    bench(
        &mut group,
        "generated_step_constrained_inactive",
        f.constrained_inactive(),
    );
    bench(
        &mut group,
        "generated_step_constrained_active",
        f.constrained_active(),
    );
    bench(&mut group, "bare_kernel", f.bare_kernel());
    group.finish();
}

/// The take-off's QPs alone (the whole 30 s), warm and cold.
fn qp(c: &mut Criterion) {
    let flight = match quadctl_bench::qp_replay::record_takeoff(None) {
        Ok(f) => f,
        Err(e) => panic!("recording the take-off failed: {e}"),
    };
    let mut group = c.benchmark_group("qp");
    group
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    bench(
        &mut group,
        "qp_take_off_warm",
        QpReplay::new(&flight, false),
    );
    bench(&mut group, "qp_take_off_cold", QpReplay::new(&flight, true));
    group.finish();
}

fn reference(c: &mut Criterion) {
    let f = fixtures();
    let mut group = c.benchmark_group("reference");
    // Milliseconds a call: few samples, flat sampling.
    group
        .sample_size(10)
        .sampling_mode(criterion::SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(200))
        .measurement_time(Duration::from_secs(3));
    match (f.reference_step(), f.reference_constrained()) {
        (Ok(step), Ok(constrained)) => {
            bench(&mut group, "reference_step", step);
            bench(&mut group, "reference_step_constrained", constrained);
        }
        (Err(e), _) | (_, Err(e)) => panic!("the reference controller: {e}"),
    }
    group.finish();
}

criterion_group!(benches, generated, qp, reference);
criterion_main!(benches);
