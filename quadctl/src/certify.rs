//! `analysis.require` in every verb that flies (`quadctl_host::certify`, shared with Python).

use crate::commands::inputs::{self, LoadedSpec};
use crate::error::CliResult;

/// Refuse `loaded` (exit 1, at its `analysis.require` key) when it requires a certification
/// its closed loop fails; any other spec passes.
pub fn required(loaded: &LoadedSpec) -> CliResult {
    quadctl_host::certify::required(loaded).map_err(inputs::cli_error)
}
