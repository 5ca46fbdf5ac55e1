//! Diagnostics on stderr that never fail the command: a closed or full stderr (`2>/dev/full`,
//! `2>&1 | head -1`) loses the text, but the command runs on and ends with its documented exit
//! code. `eprintln!` would panic there, and a panic while reporting one aborts the process.

use std::io::Write;

/// Write `args` to stderr, ignoring a write error.
pub fn write(args: std::fmt::Arguments<'_>) {
    let mut err = std::io::stderr().lock();
    let _ = err.write_fmt(args);
    let _ = err.flush();
}

/// `eprintln!` whose write error is ignored (see the module).
macro_rules! diag {
    () => {
        $crate::diag::write(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::diag::write(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `eprint!` whose write error is ignored (see the module).
macro_rules! diag_raw {
    ($($arg:tt)*) => {
        $crate::diag::write(format_args!($($arg)*))
    };
}
