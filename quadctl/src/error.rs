//! One error type for every command: a message of one line, an optional block printed
//! before it (rustc-style spec diagnostics), and the exit code it maps to.

use std::fmt;
use std::process::ExitCode;

/// Exit code of a usage error (bad arguments, unreadable input file): the same as clap's.
pub const EXIT_USAGE: u8 = 2;
/// Exit code of an invalid spec or scenario, or of a command that failed at run time.
pub const EXIT_FAILURE: u8 = 1;
/// Exit code of a command that finished and wrote its outputs, but with at least one run
/// `degraded`: more than 1 % of its controller samples failed or were invalid
/// (`quadctl_sim::counts`), so its numbers are not the controller's.
pub const EXIT_DEGRADED: u8 = 3;

/// What went wrong, ready to print.
#[derive(Debug)]
pub struct CliError {
    /// Exit code.
    pub code: u8,
    /// One line: what, where, what to do.
    pub message: String,
    /// Printed before the message (e.g. every spec error, rustc-style); may be empty.
    pub detail: String,
}

impl CliError {
    /// A usage error (exit 2).
    pub fn usage(message: impl Into<String>) -> Self {
        CliError {
            code: EXIT_USAGE,
            message: message.into(),
            detail: String::new(),
        }
    }
    /// A failure (exit 1).
    pub fn failure(message: impl Into<String>) -> Self {
        CliError {
            code: EXIT_FAILURE,
            message: message.into(),
            detail: String::new(),
        }
    }
    /// A finished run whose results are degraded (exit 3; printed as a warning).
    pub fn degraded(message: impl Into<String>) -> Self {
        CliError {
            code: EXIT_DEGRADED,
            message: message.into(),
            detail: String::new(),
        }
    }
    /// Attach a block printed before the message.
    pub fn with_detail(mut self, detail: impl Into<String>) -> Self {
        self.detail = detail.into();
        self
    }
    /// Print to stderr and turn into the exit code.
    pub fn report(&self) -> ExitCode {
        if !self.detail.is_empty() {
            // The block, then a blank line before the summary, as rustc does.
            diag!("{}", self.detail.trim_end());
            diag!();
        }
        let word = if self.code == EXIT_DEGRADED {
            "warning"
        } else {
            "error"
        };
        diag!("{word}: {}", self.message);
        ExitCode::from(self.code)
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

/// Every command returns this.
pub type CliResult<T = ()> = Result<T, CliError>;

/// "cannot read X `path`: reason; what to do".
pub fn read_error(what: &str, path: &std::path::Path, err: &dyn std::fmt::Display) -> CliError {
    CliError::usage(format!(
        "cannot read {what} `{}`: {err}; check the path",
        path.display()
    ))
}

/// "cannot write `path`: reason; what to do".
pub fn write_error(path: &std::path::Path, err: &std::io::Error) -> CliError {
    CliError::failure(format!(
        "cannot write `{}`: {err}; check that the directory exists and is writable",
        path.display()
    ))
}
