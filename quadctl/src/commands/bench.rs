//! `quadctl bench [--json] [--quick]`: the side-by-side benchmark report of quadctl-bench.

use crate::cli::BenchArgs;
use crate::error::{CliError, CliResult};
use crate::output;

/// Run `quadctl bench`: every case in one process, one after the other, so the ratios compare
/// like with like on this machine.
pub fn run(args: BenchArgs) -> CliResult {
    let options = if args.quick {
        quadctl_bench::BenchOptions::quick()
    } else {
        quadctl_bench::BenchOptions::default()
    };
    if cfg!(debug_assertions) {
        diag!("note: this quadctl is a debug build; time it with `cargo run --release -p quadctl -- bench`");
    }
    let report = quadctl_bench::run_report(&options)
        .map_err(|e| CliError::failure(format!("the benchmark could not run: {e}")))?;
    if args.json {
        let text = serde_json::to_string_pretty(&report.to_json())
            .map_err(|e| CliError::failure(format!("cannot write JSON: {e}")))?;
        output::stdout(&format!("{text}\n"))
    } else {
        output::stdout(&report.to_table())
    }
}
