//! Zero heap allocations in the generated controller's step (and in its laws' solve) after
//! construction, counted by a global allocator over a flight of many samples.
//!
//! The counter is per thread, so the test harness's own allocations on other threads do not
//! count; only the span of each `step` (or `solve`) call on the flying thread is counted.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use quadctl_runtime::{Command, Controller, Measurement, MpcLaw, ObserverKind, Preview};
use quadctl_sim::{run, RunOptions};
use quadctl_tests::generated::{paper, paper_constrained};
use quadctl_tests::scenario;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

/// Counts allocations and reallocations of the current thread, then defers to `System`.
struct Counting;

// SAFETY: every call is forwarded unchanged to the system allocator.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

/// A controller whose `step` is counted: the allocations inside the inner step add up.
struct Counted<C> {
    inner: C,
    allocations: u64,
    steps: u64,
}

impl<C: Controller> Controller for Counted<C> {
    fn sample_time(&self) -> f64 {
        self.inner.sample_time()
    }
    fn preview_len(&self) -> usize {
        self.inner.preview_len()
    }
    fn step_with_yaw(&mut self, m: &Measurement, preview: &[[f64; 3]], yaw: &[f64]) -> Command {
        let before = allocations();
        let cmd = self.inner.step_with_yaw(m, preview, yaw);
        self.allocations += allocations() - before;
        self.steps += 1;
        cmd
    }
    fn reset(&mut self) {
        let before = allocations();
        self.inner.reset();
        self.allocations += allocations() - before;
    }
}

/// The counter counts: a `Vec` allocation is seen (so a zero below is not vacuous).
#[test]
fn the_counter_sees_allocations() {
    let before = allocations();
    let v: Vec<u64> = std::hint::black_box(Vec::with_capacity(16));
    assert!(allocations() > before, "{}", v.capacity());
}

fn fly_counted<C: Controller>(inner: C, scenario_file: &str, seconds: f64) -> (u64, u64) {
    let mut c = Counted {
        inner,
        allocations: 0,
        steps: 0,
    };
    let options = RunOptions {
        duration: Some(seconds),
        ..RunOptions::default()
    };
    let result = run(&mut c, &scenario(scenario_file), &options);
    assert!(result.is_ok_and(|r| !r.diverged), "flight failed");
    (c.allocations, c.steps)
}

/// 10 s of the orbit (1000 samples) per observer kind, and 10 s of the bounded take-off.
#[test]
fn generated_step_does_not_allocate() {
    for kind in [
        ObserverKind::None,
        ObserverKind::Smdo,
        ObserverKind::Stsmdo,
        ObserverKind::Astsmdo,
    ] {
        let mut c = paper::controller();
        c.set_observer(kind);
        let (n, steps) = fly_counted(c, "paper.toml", 10.0);
        assert!(steps >= 1000, "{steps} steps");
        assert_eq!(n, 0, "paper {kind:?}: {n} allocations in {steps} steps");
    }
    let (n, steps) = fly_counted(paper_constrained::controller(), "takeoff.toml", 10.0);
    assert!(steps >= 1000, "{steps} steps");
    assert_eq!(
        n, 0,
        "paper-constrained take-off: {n} allocations in {steps} steps"
    );
    eprintln!("0 allocations in the generated step over 5 flights of {steps} samples");
}

/// The laws alone, on a bound-active case, a short preview, an empty one and a constant one.
#[test]
fn generated_solve_does_not_allocate() {
    let preview: Vec<[f64; 3]> = (0..151)
        .map(|i| [10.0 + 0.01 * i as f64, -3.0, 2.0])
        .collect();
    let short = &preview[..7];
    let x = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0];
    let mut t = paper_constrained::TranslationMpc::new();
    let mut r = paper_constrained::RotationMpc::new();
    let mut tu = paper::TranslationMpc::new();
    let before = allocations();
    for p in [
        Preview::Samples(&preview),
        Preview::Samples(short),
        Preview::Samples(&[]),
        Preview::Constant([1.0, 2.0, 3.0]),
    ] {
        let (du, _) = t.solve(&x, &[3.9, -4.0, 0.0], p);
        let (dr, _) = r.solve(&x, &[0.0; 3], p);
        let (dv, _) = tu.solve(&x, &[0.0; 3], p);
        std::hint::black_box((du, dr, dv));
    }
    assert_eq!(allocations() - before, 0);
}
