//! The panic handler of the firmware's binaries.

use core::panic::PanicInfo;

/// No panic path may be linked: this handler calls a symbol that exists nowhere, so a build
/// in which any panic is still reachable after optimisation fails to link.
#[panic_handler]
#[allow(unsafe_code)]
fn panic(_: &PanicInfo) -> ! {
    extern "Rust" {
        fn firmware_has_a_panic_path() -> !;
    }
    // SAFETY: never called in a binary that links: the symbol does not exist.
    unsafe { firmware_has_a_panic_path() }
}
