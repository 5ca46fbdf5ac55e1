//! `quadctl generate FILE [-o OUT.rs]`: the Rust that quadctl-codegen emits for a spec.

use crate::cli::GenerateArgs;
use crate::commands::inputs;
use crate::error::CliResult;
use crate::output;

/// Run `quadctl generate`.
pub fn run(args: GenerateArgs) -> CliResult {
    let loaded = inputs::load_spec(&args.file)?;
    let code =
        quadctl_codegen::generate(&loaded.spec).map_err(|e| inputs::codegen_error(&loaded, &e))?;
    if let Some(out) = args.output.as_deref() {
        output::not_an_input(out, &[&args.file])?;
    }
    output::emit(&code, args.output.as_deref())
}
