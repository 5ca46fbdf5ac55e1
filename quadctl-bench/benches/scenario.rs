//! Criterion bench of the whole paper scenario: the generated paper controller with each of
//! the four observers × 100 s of flight (target: ≤ 1 s wall), and the plant's RK4 step on
//! the recorded rotor commands (quadctl-sim's own bench, `cargo bench -p quadctl-sim`, times
//! it on a fixed input). `cargo bench -p quadctl-bench --bench scenario`.

use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use quadctl_bench::timing::timed_calls;
use quadctl_bench::{fly_four, Fixtures};

fn scenario(c: &mut Criterion) {
    let mut group = c.benchmark_group("scenario");
    group
        .sample_size(10)
        .sampling_mode(criterion::SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(100))
        .measurement_time(Duration::from_secs(4));
    group.bench_function("paper_scenario", |b| {
        b.iter(|| match fly_four(None) {
            Ok(flights) => flights,
            Err(e) => panic!("the paper scenario: {e}"),
        })
    });
    group.finish();
}

fn plant(c: &mut Criterion) {
    let f = match Fixtures::record(10.0, 0.1, quadctl_bench::DEFAULT_WINDOW) {
        Ok(f) => f,
        Err(e) => panic!("recording the bench flight failed: {e}"),
    };
    let mut case = match f.plant() {
        Ok(p) => p,
        Err(e) => panic!("the plant: {e}"),
    };
    let mut group = c.benchmark_group("plant");
    group.measurement_time(Duration::from_secs(2));
    group.bench_function("plant_rk4_step", |b| {
        b.iter_custom(|iters| timed_calls(&mut case, iters))
    });
    group.finish();
}

criterion_group!(benches, scenario, plant);
criterion_main!(benches);
