//! The static pool of controllers and the handles that name them.
//!
//! Each slot has one atomic state word: bit 0 "open", bit 1 "busy" (a call holds the slot),
//! bits 8..32 the slot's generation less one, which closing advances (stored less one so that
//! the pool starts as zeros, in `.bss`). A handle is the generation shifted left by 8, or'ed
//! with the slot index: never 0 (generations run from 1 to 2^24 − 1), and a closed
//! controller's handle stays invalid after the slot is opened again (until the generation
//! wraps, 16,777,215 closes of the slot later).
//!
//! Every transition is a compare-and-swap from a state that is not busy, so at most one call at
//! a time holds a slot; the controller is touched only by that call, between the acquiring
//! swap and the releasing store. A second call meanwhile gets [`Status::Busy`] and waits for
//! nothing, so an interrupt that calls in while the main loop steps cannot deadlock.

use core::cell::UnsafeCell;
use core::mem::MaybeUninit;
use core::sync::atomic::{AtomicU32, Ordering};

use crate::abi::Status;
use crate::spec::Controller;
use crate::POOL_SIZE;

const OPEN: u32 = 1;
const BUSY: u32 = 2;
const GENERATION_SHIFT: u32 = 8;
const INDEX_MASK: u32 = (1 << GENERATION_SHIFT) - 1;
/// The largest generation less one that a state word holds (the generation fits 24 bits).
const STORED_MAX: u32 = (u32::MAX >> GENERATION_SHIFT) - 1;

// Handles keep the index in their low 8 bits (the build script allows 1 ..= 255 slots).
const _: () = assert!(POOL_SIZE >= 1 && POOL_SIZE <= INDEX_MASK as usize);

/// A controller's storage and its state word.
struct Slot {
    state: AtomicU32,
    controller: UnsafeCell<MaybeUninit<Controller>>,
}

// SAFETY: `controller` is read or written only by the holder of the slot: the one call whose
// compare-and-swap set BUSY (with Acquire) and that has not yet cleared it (with Release), so
// accesses from different threads never overlap and each sees the previous holder's writes.
// A `Controller` is plain data (numbers and `'static` references to constants), so handing it
// from one thread to another is sound.
unsafe impl Sync for Slot {}

const _: fn() = || {
    fn send<T: Send>() {}
    send::<Controller>();
};

impl Slot {
    const fn new() -> Self {
        Slot {
            state: AtomicU32::new(0),
            controller: UnsafeCell::new(MaybeUninit::uninit()),
        }
    }
}

static POOL: [Slot; POOL_SIZE] = [const { Slot::new() }; POOL_SIZE];

/// The generation of a state word, 1 ..= 2^24 − 1.
fn generation(state: u32) -> u32 {
    (state >> GENERATION_SHIFT) + 1
}

/// The state word of a closed slot after one in `state`: the next generation, wrapping.
fn closed_after(state: u32) -> u32 {
    let stored = state >> GENERATION_SHIFT;
    let next = if stored >= STORED_MAX { 0 } else { stored + 1 };
    next << GENERATION_SHIFT
}

/// A slot held by the current call; the slot is released (not busy) when this is dropped.
pub(crate) struct Held {
    slot: &'static Slot,
    /// The state to restore: open, not busy, the same generation.
    state: u32,
}

impl Held {
    /// The held controller.
    pub(crate) fn controller(&mut self) -> &mut Controller {
        // SAFETY: this call holds the slot (BUSY set by its own compare-and-swap), so no
        // other reference to the controller exists for as long as `self` is borrowed; the slot
        // is open, and opening wrote an initialised controller before releasing it.
        unsafe { (*self.slot.controller.get()).assume_init_mut() }
    }
}

impl Drop for Held {
    fn drop(&mut self) {
        // Release: the next holder sees this call's writes to the controller.
        self.slot.state.store(self.state, Ordering::Release);
    }
}

/// Claim a free slot, put a fresh controller in it, and return its handle.
pub(crate) fn open() -> Result<u32, Status> {
    for (index, slot) in (0u32..).zip(POOL.iter()) {
        let mut state = slot.state.load(Ordering::Relaxed);
        while state & OPEN == 0 {
            match slot.state.compare_exchange_weak(
                state,
                state | OPEN | BUSY,
                Ordering::Acquire,
                Ordering::Relaxed,
            ) {
                Ok(_) => {
                    // Released (open, not busy) when this goes out of scope, after the write.
                    let _held = Held {
                        slot,
                        state: state | OPEN,
                    };
                    // SAFETY: this call holds the slot (BUSY set above), so nothing else
                    // reads or writes the storage; writing through the `MaybeUninit`
                    // initialises it without reading what was there.
                    unsafe { (*slot.controller.get()).write(crate::spec::controller()) };
                    return Ok(generation(state) << GENERATION_SHIFT | index);
                }
                Err(now) => state = now,
            }
        }
    }
    Err(Status::PoolExhausted)
}

/// The slot of `handle`, if it is open, and its current state.
fn lookup(handle: u32) -> Result<(&'static Slot, u32), Status> {
    let wanted = handle >> GENERATION_SHIFT;
    let slot = usize::try_from(handle & INDEX_MASK)
        .ok()
        .and_then(|i| POOL.get(i))
        .ok_or(Status::BadHandle)?;
    let state = slot.state.load(Ordering::Relaxed);
    if wanted == 0 || state & OPEN == 0 || generation(state) != wanted {
        return Err(Status::BadHandle);
    }
    Ok((slot, state))
}

/// Hold the open controller of `handle` for the current call.
pub(crate) fn hold(handle: u32) -> Result<Held, Status> {
    loop {
        let (slot, state) = lookup(handle)?;
        if state & BUSY != 0 {
            return Err(Status::Busy);
        }
        // A spurious failure or a change since the load: look again (the slot may have been
        // closed, taken, or released meanwhile).
        if slot
            .state
            .compare_exchange_weak(state, state | BUSY, Ordering::Acquire, Ordering::Relaxed)
            .is_ok()
        {
            return Ok(Held { slot, state });
        }
    }
}

/// Close the open controller of `handle`: the slot is free, the handle invalid.
pub(crate) fn close(handle: u32) -> Result<(), Status> {
    loop {
        let (slot, state) = lookup(handle)?;
        if state & BUSY != 0 {
            return Err(Status::Busy);
        }
        let closed = closed_after(state);
        if slot
            .state
            .compare_exchange_weak(state, closed, Ordering::AcqRel, Ordering::Relaxed)
            .is_ok()
        {
            return Ok(());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generations_stay_nonzero_and_fit_a_handle_when_they_wrap() {
        let first = 0;
        assert_eq!(generation(first), 1);
        let last = STORED_MAX << GENERATION_SHIFT;
        assert_eq!(generation(last), (1 << 24) - 1);
        // The handle of the last generation keeps its bits; the one after it starts over.
        assert_eq!(
            (generation(last) << GENERATION_SHIFT) >> GENERATION_SHIFT,
            (1 << 24) - 1
        );
        assert_eq!(closed_after(last | OPEN), first);
        assert_eq!(generation(closed_after(first | OPEN)), 2);
    }
}
