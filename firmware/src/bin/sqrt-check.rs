//! The FPU's square root against libm's, bit for bit, on the CPU itself: with quadctl-runtime's
//! features `fpu-sqrt-f32` / `fpu-sqrt-f64` (this crate's of the same names) the run-time's
//! square root is the FPU's `vsqrt`, and [`firmware::sqrt_check`] compares it with libm's.
//!
//! Lines (`cargo xtask embedded` parses them): `SQRT <precision> <inputs> <differing>` for
//! each precision whose square root is the FPU's, then `END` and a semihosting exit.
#![no_std]
#![no_main]

use cortex_m_rt::entry;
use cortex_m_semihosting::hio;
use firmware::line::Line;

#[entry]
fn main() -> ! {
    firmware::target::exit(run())
}

fn run() -> Result<(), ()> {
    let mut out = hio::hstdout()?;
    #[cfg(feature = "fpu-sqrt-f64")]
    line(&mut out, "f64", firmware::sqrt_check::differing_f64())?;
    #[cfg(feature = "fpu-sqrt-f32")]
    line(&mut out, "f32", firmware::sqrt_check::differing_f32())?;
    out.write_all(b"END\n")
}

/// The `SQRT` line of one precision's check.
#[cfg(any(feature = "fpu-sqrt-f32", feature = "fpu-sqrt-f64"))]
fn line(
    out: &mut hio::HostStream,
    precision: &str,
    (inputs, differing): (u32, u32),
) -> Result<(), ()> {
    let mut l = Line::new();
    l.text(b"SQRT ")
        .text(precision.as_bytes())
        .text(b" ")
        .dec(inputs)
        .text(b" ")
        .dec(differing);
    out.write_all(l.end())
}
