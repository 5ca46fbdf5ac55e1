//! Project automation, in the cargo xtask convention (`cargo xtask <command>`):
//!
//! - `embedded [--json] [--trace-steps N]`: build the firmware for the Cortex-M4F and the
//!   Cortex-M7, run every build in QEMU, check its commands bit for bit against the host build
//!   of the same controller on the same recorded flight, and report instructions per step,
//!   flash, RAM and stack ([`embedded`]);
//! - `record`: fly the simulator and write the firmware's recorded flights,
//!   `firmware/src/sequence.rs` ([`record`]);
//! - `docs [--from-json BENCH.json EMBEDDED.json] [--bench-json F] [--embedded-json F]
//!   [--save-json DIR]`: run (or read) `quadctl bench --json` and `embedded --json` and rewrite
//!   the generated tables of the docs pages ([`docs`]).

mod cases;
mod docs;
mod elf;
mod embedded;
mod kernel_lines;
mod qemu;
mod record;
mod report;

use std::path::PathBuf;
use std::process::ExitCode;

const USAGE: &str = "usage: cargo xtask embedded [--json] [--trace-steps N]
       cargo xtask record
       cargo xtask docs [--from-json BENCH.json EMBEDDED.json] [--bench-json FILE] [--embedded-json FILE] [--save-json DIR]";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("embedded") => {
            embedded::Options::parse(&args[1..]).and_then(|o| embedded::run(&root(), &o))
        }
        Some("record") if args.len() == 1 => record::run(&root()),
        Some("docs") => docs::Options::parse(&args[1..]).and_then(|o| docs::run(&root(), &o)),
        _ => Err(USAGE.to_string()),
    };
    match result {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The workspace root (this crate's parent directory).
fn root() -> PathBuf {
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    manifest
        .parent()
        .map_or(manifest.clone(), |p| p.to_path_buf())
}
