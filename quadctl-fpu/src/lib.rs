//! quadctl-fpu: square roots by the Arm FPU's `vsqrt.f32` and `vsqrt.f64`.
//!
//! Stable `no_std` Rust has no way to the FPU's square root: `core` has no `sqrt`, and libm's
//! is integer code on Arm. This crate is that one instruction each, in inline assembly, the
//! only `unsafe` of the quadctl run-time. Both instructions are IEEE-754 correctly rounded:
//! the results are bit for bit those of libm and of `std`'s `sqrt`.
//!
//! - feature `f32`: `sqrt_f32`, for every Cortex-M FPU (FPv4-SP on the M4F, FPv5 on the M7);
//! - feature `f64`: `sqrt_f64`, for double-precision FPUs only (FPv5-D16: the M7 built with
//!   `-C target-cpu=cortex-m7`). On a single-precision FPU the build fails at the
//!   instruction's operands, never silently.
//!
//! On other targets the crate is empty. Requires the hard-float ABI
//! (`thumbv7em-none-eabihf`).
#![no_std]
#![deny(unsafe_code)]
#![warn(missing_docs)]

/// √x by `vsqrt.f32`, correctly rounded (NaN for x < 0, as IEEE-754 asks).
#[cfg(all(target_arch = "arm", feature = "f32"))]
#[inline(always)]
#[allow(unsafe_code)]
pub fn sqrt_f32(x: f32) -> f32 {
    let bits: u32;
    // SAFETY: one FPU instruction on a register the block declares it clobbers; no memory,
    // no stack, no flags. The value goes through a core register because rustc's `sreg`
    // operands ask for a double-precision FPU, which the M4F does not have.
    unsafe {
        core::arch::asm!(
            "vmov s15, {x}",
            "vsqrt.f32 s15, s15",
            "vmov {r}, s15",
            x = in(reg) x.to_bits(),
            r = lateout(reg) bits,
            out("s15") _,
            options(pure, nomem, nostack, preserves_flags),
        );
    }
    f32::from_bits(bits)
}

/// √x by `vsqrt.f64`, correctly rounded (NaN for x < 0, as IEEE-754 asks).
#[cfg(all(target_arch = "arm", feature = "f64"))]
#[inline(always)]
#[allow(unsafe_code)]
pub fn sqrt_f64(x: f64) -> f64 {
    let r: f64;
    // SAFETY: one FPU instruction between registers; no memory, no stack, no flags.
    unsafe {
        core::arch::asm!(
            "vsqrt.f64 {r}, {x}",
            x = in(dreg_low16) x,
            r = lateout(dreg_low16) r,
            options(pure, nomem, nostack, preserves_flags),
        );
    }
    r
}
