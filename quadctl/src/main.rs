//! The quadctl command: fly, check, generate, export, wind, replay, sweep, merge, bench, tune.
//!
//! Every error is one line on stderr (what, where, what to do) and an exit code: 2 for usage
//! (as clap's own), 1 for an invalid spec or a failed run, 3 for a run that finished and wrote
//! its outputs but is `degraded` (more than 1 % of its samples failed or were invalid; `fly`,
//! `sweep`). A panic would be a bug: it is caught, reported in one line, and exits 70.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

// First, so that its macros are in scope in every module after it.
#[macro_use]
mod diag;
mod certify;
mod cli;
mod commands;
mod controllers;
mod error;
mod fnv;
#[cfg(test)]
mod fuzz;
mod generated;
mod outdir;
mod output;
mod plots;
mod ranges;
mod report;
mod tables;
mod windows;

use std::process::ExitCode;

use clap::Parser;

/// Exit code of an internal error (a caught panic), as sysexits' EX_SOFTWARE.
const EXIT_INTERNAL: u8 = 70;

fn main() -> ExitCode {
    // One line instead of a backtrace, should a bug panic anywhere (rayon workers included).
    std::panic::set_hook(Box::new(|info| {
        let msg = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".into());
        let at = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        diag!("error: internal error: {msg}{at}; this is a bug in quadctl, please report it with the command line");
    }));
    let cli = match cli::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            // Help and version print to stdout and exit 0; usage errors to stderr, exit 2.
            let _ = e.print();
            return ExitCode::from(e.exit_code().clamp(0, 255) as u8);
        }
    };
    match std::panic::catch_unwind(move || commands::run(cli.command)) {
        Ok(Ok(())) => ExitCode::SUCCESS,
        Ok(Err(e)) => e.report(),
        Err(_) => ExitCode::from(EXIT_INTERNAL),
    }
}
