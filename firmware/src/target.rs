//! What the firmware's two images share on the target: the panic handler and the exit.

use core::panic::PanicInfo;

use cortex_m_semihosting::debug;

/// End the run through semihosting: status 0 for `Ok`, 1 for `Err`.
pub fn exit(result: Result<(), ()>) -> ! {
    debug::exit(match result {
        Ok(()) => debug::EXIT_SUCCESS,
        Err(()) => debug::EXIT_FAILURE,
    });
    loop {
        cortex_m::asm::wfi();
    }
}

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
