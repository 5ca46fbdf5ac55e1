//! The pool and its handles from Rust, through the same `extern "C"` functions C calls:
//! exhaustion, stale handles, and a second call on a controller while one is in progress.
//! The tests of this file share the process's one pool, so each holds `LOCK`.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Barrier, Mutex};
use std::time::{Duration, Instant};

use quadctl_ffi::abi::{Command, Measurement, Status};
use quadctl_ffi::{
    quadctl_close, quadctl_open, quadctl_reset, quadctl_set_observer, quadctl_step, spec, Real,
    INVALID_HANDLE, POOL_SIZE, PREVIEW_POINTS,
};
use quadctl_runtime::Controller;

static LOCK: Mutex<()> = Mutex::new(());

fn lock() -> std::sync::MutexGuard<'static, ()> {
    LOCK.lock().unwrap_or_else(|e| e.into_inner())
}

fn open() -> Result<u32, Status> {
    let mut h = INVALID_HANDLE;
    // SAFETY: a valid, aligned place for the handle.
    match Status::from_code(unsafe { quadctl_open(&mut h) }) {
        Some(Status::Ok) => Ok(h),
        Some(e) => Err(e),
        None => panic!("a code the API does not have"),
    }
}

fn hover() -> (Measurement, [[Real; 3]; PREVIEW_POINTS]) {
    let p: [Real; 3] = [0.0, 5.0, 2.0];
    (
        Measurement {
            p,
            ..Measurement::default()
        },
        [p; PREVIEW_POINTS],
    )
}

fn step(h: u32, m: &Measurement, preview: &[[Real; 3]], out: &mut Command) -> Status {
    // SAFETY: every pointer is valid and aligned, the length is the slice's.
    let code = unsafe { quadctl_step(h, m, preview.as_flattened().as_ptr(), preview.len(), out) };
    Status::from_code(code).expect("a code the API has")
}

#[test]
fn pool_hands_out_its_controllers_and_refuses_more() {
    let _g = lock();
    let handles: Vec<u32> = (0..POOL_SIZE).map(|_| open().unwrap()).collect();
    assert!(handles.iter().all(|h| *h != INVALID_HANDLE));
    let distinct: std::collections::HashSet<_> = handles.iter().collect();
    assert_eq!(distinct.len(), POOL_SIZE);
    assert_eq!(open(), Err(Status::PoolExhausted));
    for h in &handles {
        assert_eq!(quadctl_close(*h), Status::Ok as i32);
    }
    // Closed handles stay invalid, also once their slots are open again.
    let again: Vec<u32> = (0..POOL_SIZE).map(|_| open().unwrap()).collect();
    for h in &handles {
        assert!(!again.contains(h));
        assert_eq!(quadctl_reset(*h), Status::BadHandle as i32);
        assert_eq!(quadctl_close(*h), Status::BadHandle as i32);
    }
    for h in again {
        assert_eq!(quadctl_close(h), Status::Ok as i32);
    }
}

#[test]
fn opening_gives_a_fresh_controller() {
    let _g = lock();
    let (m, preview) = hover();
    let h = open().unwrap();
    // Leave the controller stepped, with another observer.
    assert_eq!(quadctl_set_observer(h, 0), Status::Ok as i32);
    let mut first = Command::default();
    for _ in 0..5 {
        assert_eq!(step(h, &m, &preview, &mut first), Status::Ok);
    }
    assert_eq!(quadctl_close(h), Status::Ok as i32);
    // Reopened: the first step is that of a controller fresh from `spec::controller()`.
    let h = open().unwrap();
    let mut got = Command::default();
    assert_eq!(step(h, &m, &preview, &mut got), Status::Ok);
    let want = spec::controller().step(&(&m).into(), &preview);
    assert_eq!(got, Command::from(&want));
    assert_eq!(quadctl_close(h), Status::Ok as i32);
}

#[test]
fn a_concurrent_call_is_refused_not_raced() {
    let _g = lock();
    let h = open().unwrap();
    let (m, preview) = hover();
    let busy = Arc::new(AtomicUsize::new(0));
    let ok = Arc::new(AtomicUsize::new(0));
    let closed = Arc::new(AtomicBool::new(false));
    let start = Arc::new(Barrier::new(2));
    // The worker steps until the handle is closed under it; before that every step goes
    // through or is refused as busy, never anything else.
    let worker = {
        let (busy, ok, closed, start) = (busy.clone(), ok.clone(), closed.clone(), start.clone());
        std::thread::spawn(move || {
            let mut out = Command::default();
            start.wait();
            loop {
                match step(h, &m, &preview, &mut out) {
                    Status::Ok => ok.fetch_add(1, Ordering::Relaxed),
                    Status::Busy => busy.fetch_add(1, Ordering::Relaxed),
                    Status::BadHandle if closed.load(Ordering::Acquire) => return,
                    other => panic!("step gave {other:?}"),
                };
            }
        })
    };
    start.wait();
    // Reset and step from here while the worker steps, until each side has been refused once.
    let deadline = Instant::now() + Duration::from_secs(30);
    let mut out = Command::default();
    let (mut reset_busy, mut step_busy) = (0usize, 0usize);
    while (reset_busy == 0 || step_busy == 0 || busy.load(Ordering::Relaxed) == 0)
        && Instant::now() < deadline
    {
        match Status::from_code(quadctl_reset(h)) {
            Some(Status::Ok) => {}
            Some(Status::Busy) => reset_busy += 1,
            other => panic!("reset gave {other:?}"),
        }
        match step(h, &m, &preview, &mut out) {
            Status::Ok => {}
            Status::Busy => step_busy += 1,
            other => panic!("step gave {other:?}"),
        }
    }
    // Close under the worker: refused while it steps, through between two of its steps.
    closed.store(true, Ordering::Release);
    loop {
        match Status::from_code(quadctl_close(h)) {
            Some(Status::Ok) => break,
            Some(Status::Busy) => {}
            other => panic!("close gave {other:?}"),
        }
    }
    worker.join().expect("the worker");
    assert!(
        reset_busy > 0,
        "a reset during the worker's step was never refused"
    );
    assert!(
        step_busy > 0,
        "a step during the worker's step was never refused"
    );
    assert!(
        busy.load(Ordering::Relaxed) > 0,
        "the worker was never refused"
    );
    assert!(ok.load(Ordering::Relaxed) > 0, "the worker never stepped");
    assert_eq!(quadctl_close(h), Status::BadHandle as i32);
}
