//! One module per subcommand.

pub mod bench;
pub mod check;
pub mod export;
pub mod fly;
pub mod generate;
pub mod inputs;
pub mod merge;
pub mod replay;
pub mod sweep;
pub mod tune;
pub mod wind;

use crate::cli::Command;
use crate::error::CliResult;

/// Run one subcommand.
pub fn run(command: Command) -> CliResult {
    match command {
        Command::Fly(a) => fly::run(a),
        Command::Check(a) => check::run(a),
        Command::Generate(a) => generate::run(a),
        Command::Export(a) => export::run(a),
        Command::Wind(a) => wind::run(a),
        Command::Replay(a) => replay::run(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Merge(a) => merge::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Tune(a) => tune::run(a),
    }
}
