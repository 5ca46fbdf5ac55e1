//! Stack high-water mark of a closure, measured by painting: [`measure_stack`] and, for a
//! controller stepped through recorded flights, [`step_stack`].
//!
//! In a dedicated thread of [`THREAD_STACK`] bytes, a non-inlined `paint` takes the address
//! of one of its locals as the top, skips [`GUARD_BYTES`] below it (its own frame) and fills
//! the next [`PAINT_BYTES`] with a 64-bit pattern. Back in the caller, the closure runs in a
//! non-inlined wrapper, from the same stack pointer `paint` started at; then the region is
//! scanned from its bottom upward for the first word that differs from the pattern. The
//! depth is top − that word's address.
//!
//! Resolution:
//! - one word (8 bytes): a changed byte counts its whole word;
//! - the figure omits the few tens of bytes between the caller's stack pointer and `paint`'s
//!   local (the return address and `paint`'s frame), and counts the wrapper's frame;
//! - a depth of at most [`GUARD_BYTES`] is reported as [`GUARD_BYTES`] (the guard is not
//!   painted): a small use reads as "at most the guard";
//! - only stack that was written counts: a reserved but untouched slot is invisible, and a
//!   written word that happens to equal the pattern is missed (a signal handler running on
//!   this thread meanwhile would add its frames).
//!
//! The figure depends on the profile (debug frames are larger): the deployed one is the
//! release build's. This is a measurement for the benchmark report, never part of a
//! controller.

use std::hint::black_box;

use quadctl_runtime::Controller;

use crate::flight::Recording;

/// Stack of the measuring thread: room for the painted region, the guard and the thread's
/// own start-up frames.
pub const THREAD_STACK: usize = 2 << 20;
/// Bytes painted below the guard; a closure that overwrites all of them is not measured.
pub const PAINT_BYTES: usize = 256 << 10;
/// Bytes below `paint`'s local left unpainted, so that `paint` never writes into its own
/// live frame (with the red zone of a leaf function, ≤ 128 bytes on x86_64).
pub const GUARD_BYTES: usize = 256;
/// Granularity of the scan, bytes.
pub const WORD: usize = 8;
/// The paint: not a plausible stack value (not a small integer, an address or a common
/// float).
const PATTERN: u64 = 0xA5C3_5A3C_A5C3_5A3C;

/// Bytes of stack `f` used, at most: the painted high-water mark of one call of `f`,
/// measured in a fresh thread of [`THREAD_STACK`] bytes (see the module docs for the
/// resolution).
///
/// `None` when the platform is not supported (only Linux on x86_64 or aarch64: a stack
/// that grows down, in one mapping), when the thread could not start or `f` panicked, or when
/// `f` overwrote the whole painted region (the depth is then unknown, above
/// [`GUARD_BYTES`] + [`PAINT_BYTES`]).
///
/// Keep large values out of `f`'s captures and locals unless they are what is measured: a
/// controller held by value in the closure is moved into the measured frames; hold it in a
/// `Box` or borrow it.
pub fn measure_stack<F: FnMut() + Send>(f: F) -> Option<usize> {
    let mut f = f;
    std::thread::scope(|scope| {
        let handle = std::thread::Builder::new()
            .stack_size(THREAD_STACK)
            .spawn_scoped(scope, move || painted(&mut f))
            .ok()?;
        handle.join().ok().flatten()
    })
}

/// The stack high-water mark of `controller` stepped through every sample of each of
/// `flights` in turn, each flight from a reset (the flights are replayed exactly as
/// recorded: same active sets, same solver iterations). The mark covers `reset` too, a
/// fraction of a step.
///
/// Pass a controller held in a `Box` (or otherwise off the stack): its size is not step
/// stack.
pub fn step_stack<C: Controller + Send>(
    controller: &mut C,
    flights: &[&Recording],
) -> Option<usize> {
    measure_stack(|| {
        for flight in flights {
            controller.reset();
            for s in &flight.samples {
                black_box(controller.step(black_box(&s.measurement), black_box(&s.preview)));
            }
        }
    })
}

/// Paint, run `f`, scan: runs in the measuring thread.
#[cfg(all(
    target_os = "linux",
    any(target_arch = "x86_64", target_arch = "aarch64")
))]
fn painted<F: FnMut()>(f: &mut F) -> Option<usize> {
    let (top, bottom) = paint();
    run(f);
    let deepest = scan(bottom, top - GUARD_BYTES)?;
    Some((top - deepest).max(GUARD_BYTES))
}

/// Unsupported platform: no measurement.
#[cfg(not(all(
    target_os = "linux",
    any(target_arch = "x86_64", target_arch = "aarch64")
)))]
fn painted<F: FnMut()>(_f: &mut F) -> Option<usize> {
    None
}

/// Fills `PAINT_BYTES` below (this frame's local − `GUARD_BYTES`) with the pattern;
/// returns (the local's address, the lowest painted address).
#[cfg(all(
    target_os = "linux",
    any(target_arch = "x86_64", target_arch = "aarch64")
))]
#[inline(never)]
fn paint() -> (usize, usize) {
    let marker = 0u64;
    let top = black_box(&marker) as *const u64 as usize & !(WORD - 1);
    let end = top - GUARD_BYTES;
    let bottom = end - PAINT_BYTES;
    let mut addr = bottom;
    while addr < end {
        // SAFETY: outside Rust's abstract machine, but sound in practice on Linux
        // x86_64/aarch64: the stack grows down and `bottom..end` lies inside this thread's
        // own stack mapping (THREAD_STACK = 2 MiB, far more than GUARD_BYTES + PAINT_BYTES
        // below this frame), below every live frame (this one ends above `end`, the guard
        // covering its locals and red zone; the loop makes no call). The address is
        // word-aligned. Volatile, so the stores are neither elided nor moved.
        unsafe { core::ptr::write_volatile(addr as *mut u64, PATTERN) };
        addr += WORD;
    }
    black_box(&marker);
    (top, bottom)
}

/// Runs `f` in a frame of its own, below the measuring frame, where `paint`'s was: an
/// inlined `f` would put its locals in the measuring frame, above the painted region.
#[inline(never)]
fn run<F: FnMut()>(f: &mut F) {
    black_box(f)();
    black_box(());
}

/// The lowest word of `bottom..end` that no longer holds the pattern (`None`: the lowest
/// one, so the whole region was used); `end` when none changed.
#[cfg(all(
    target_os = "linux",
    any(target_arch = "x86_64", target_arch = "aarch64")
))]
#[inline(never)]
fn scan(bottom: usize, end: usize) -> Option<usize> {
    let mut addr = bottom;
    while addr < end {
        // SAFETY: as in `paint`: `bottom..end` is word-aligned memory of this thread's
        // stack mapping, below this frame (which starts above `end`: the caller's stack
        // pointer is where `paint`'s frame began, GUARD_BYTES above `end`, and this frame is
        // smaller). Reading it only observes what the closure left there.
        let word = unsafe { core::ptr::read_volatile(addr as *const u64) };
        if word != PATTERN {
            return (addr > bottom).then_some(addr);
        }
        addr += WORD;
    }
    Some(end)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A closure whose only stack use is a `N`-byte array, filled at run time.
    fn array_user<const N: usize>() -> impl FnMut() + Send {
        || {
            let mut a = [0u8; N];
            for (i, x) in a.iter_mut().enumerate() {
                *x = black_box(i as u8);
            }
            black_box(&mut a);
        }
    }

    #[test]
    fn a_known_array_is_measured_to_within_a_page() {
        let Some(used) = measure_stack(array_user::<16384>()) else {
            panic!("no measurement");
        };
        eprintln!("{used} B");
        assert!((16384..16384 + 4096).contains(&used), "{used} B");
    }

    #[test]
    fn the_measurement_grows_with_the_array_by_its_size() {
        let small = measure_stack(array_user::<4096>());
        let large = measure_stack(array_user::<65536>());
        let (Some(small), Some(large)) = (small, large) else {
            panic!("no measurement: {small:?}, {large:?}");
        };
        // The same code around a larger array: the difference is the arrays' (± alignment).
        let grown = large as i64 - small as i64;
        eprintln!("{small} B → {large} B");
        assert!((grown - 61440).abs() <= 64, "{small} B → {large} B");
    }

    #[test]
    fn nested_frames_add_up() {
        // Four nested non-inlined frames of 4 KiB each: at least 16 KiB.
        #[inline(never)]
        fn nest(level: u32) -> u8 {
            let mut a = [0u8; 4096];
            for (i, x) in a.iter_mut().enumerate() {
                *x = black_box(i as u8 ^ level as u8);
            }
            let below = if level > 1 {
                nest(black_box(level - 1))
            } else {
                0
            };
            black_box(&mut a)[black_box(7)] ^ below
        }
        let used = measure_stack(|| {
            black_box(nest(black_box(4)));
        });
        let used = used.unwrap_or(0);
        eprintln!("{used} B");
        assert!((4 * 4096..4 * 4096 + 4096).contains(&used), "{used} B");
    }

    #[test]
    fn an_empty_closure_uses_almost_nothing() {
        let used = measure_stack(|| {}).unwrap_or(usize::MAX);
        eprintln!("{used} B");
        assert!(used < 1024, "{used} B");
    }

    #[test]
    fn a_use_beyond_the_painted_region_is_not_measured() {
        let used = measure_stack(array_user::<{ PAINT_BYTES + 4096 }>());
        assert_eq!(used, None);
    }

    /// Generous ceiling on one step: the QP workspaces live in the controller, not on the
    /// stack (the constrained controller's state alone is ≈ 53 KB).
    const STEP_CEILING: usize = 64 << 10;

    #[test]
    fn a_paper_step_has_a_plausible_depth() {
        use crate::generated::paper;
        let scenario = quadctl_spec::Scenario::paper();
        let flight = match crate::flight::record(&mut paper::controller(), &scenario, Some(0.1)) {
            Ok(r) => r,
            Err(e) => panic!("recording failed: {e}"),
        };
        assert!(!flight.is_empty());
        let mut controller = Box::new(paper::controller());
        let used = step_stack(&mut *controller, &[&flight]).unwrap_or(0);
        eprintln!("paper step: {used} B");
        assert!((GUARD_BYTES + 1..STEP_CEILING).contains(&used), "{used} B");
    }

    #[test]
    fn a_constrained_step_with_active_bounds_has_a_plausible_depth() {
        use crate::generated::paper_constrained;
        let scenario = quadctl_spec::Scenario::takeoff();
        let mut ctl = paper_constrained::controller();
        let flight = match crate::flight::record(&mut ctl, &scenario, Some(0.1)) {
            Ok(r) => r,
            Err(e) => panic!("recording failed: {e}"),
        };
        let active = flight
            .samples
            .iter()
            .filter(|s| crate::flight::active_constraints(&s.command) > 0)
            .count();
        assert!(active > 0, "the take-off activates bounds");
        let mut controller = Box::new(paper_constrained::controller());
        let used = step_stack(&mut *controller, &[&flight]).unwrap_or(0);
        eprintln!("constrained step, {active} active samples: {used} B");
        assert!((GUARD_BYTES + 1..STEP_CEILING).contains(&used), "{used} B");
    }

    #[test]
    fn a_panicking_closure_is_not_measured() {
        let used = measure_stack(|| {
            if black_box(true) {
                panic!("deliberate");
            }
        });
        assert_eq!(used, None);
    }
}
