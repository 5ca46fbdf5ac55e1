//! Stack painting: fill the free stack with a pattern, later find the deepest word overwritten.

use core::ptr::{addr_of, read_volatile, write_volatile};

/// The pattern painted into unused stack words.
const PAINT: u32 = 0x5a5a_c3c3;

extern "C" {
    /// The lowest address of the stack region (cortex-m-rt's `link.x`: the end of .bss).
    static _stack_end: u32;
}

fn bottom() -> usize {
    addr_of!(_stack_end) as usize
}

/// Paint every word from the bottom of the stack to the caller's stack pointer; returns that
/// stack pointer, from which [`peak`] measures. Inlined, so the stack pointer is the caller's
/// (whose frame is all above it).
#[inline(always)]
pub fn paint() -> usize {
    let sp = cortex_m::register::msp::read() as usize;
    let mut p = bottom();
    while p + 4 <= sp {
        // SAFETY: the words between the end of .bss and the current stack pointer belong to
        // no object (they are the stack's free part) and are word aligned.
        unsafe { write_volatile(p as *mut u32, PAINT) };
        p += 4;
    }
    sp
}

/// Bytes of stack used below `sp` (from [`paint`]) since it was painted.
pub fn peak(sp: usize) -> usize {
    let mut p = bottom();
    // SAFETY: as in `paint`: free stack words, word aligned.
    while p < sp && unsafe { read_volatile(p as *const u32) } == PAINT {
        p += 4;
    }
    sp - p
}
