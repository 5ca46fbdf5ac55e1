//! `quadctl check FILE`: validate a spec, design it and analyse its whole loop; a summary (or
//! one JSON object) or every error. The check itself and both reports are
//! `quadctl_host::check`'s, shared with the Python package's `quadctl.check`.

use quadctl_host::check::{invalid_json, Check, CheckOptions};
use quadctl_host::LoadErrorKind;

use crate::cli::CheckArgs;
use crate::commands::inputs;
use crate::error::{CliError, CliResult};
use crate::output;

/// Run `quadctl check`: exit 0 valid, 1 invalid (spec errors or a design that cannot be made).
/// An unstable or uncertified closed loop is reported, not an error, unless the spec's
/// `analysis.require` is set.
pub fn run(args: CheckArgs) -> CliResult {
    let options = CheckOptions {
        truth_mass: args.truth_mass,
        observer: args.observer.map(|o| o.kind()),
        delay: args.delay,
        circle: args.circle,
    };
    options.validate_truth_mass().map_err(inputs::cli_error)?;
    let loaded = match inputs::load_spec_reporting(&args.file) {
        Ok(l) => l,
        Err(e) => return Err(json_invalid(args.json, e)),
    };
    let check = match Check::run(&loaded, &options) {
        Ok(c) => c,
        // A usage error (the delay) prints no object; a design that cannot be made does.
        Err(e) if e.kind == LoadErrorKind::Usage => return Err(inputs::cli_error(e)),
        Err(e) => return Err(json_invalid(args.json, e)),
    };
    if args.json {
        output::stdout(&format!("{}\n", check.json()))?;
    } else {
        output::stdout(&check.text())?;
    }
    match check.failure() {
        Some(message) => Err(CliError::failure(message)),
        None => Ok(()),
    }
}

/// In JSON mode an invalid spec still prints one object (`"valid": false`) on stdout.
fn json_invalid(json: bool, e: quadctl_host::LoadError) -> CliError {
    if json {
        // A closed stdout is the caller's business; the error below still reports.
        let _ = output::stdout(&format!("{}\n", invalid_json(&e)));
    }
    inputs::cli_error(e)
}
