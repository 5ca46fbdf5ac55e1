//! `analysis.require` wherever a spec flies: a spec that requires its certification flies only
//! when it is certified, judged as the build and `quadctl check` judge it (the MPC loop over
//! the certified masses and delay, thrust authority, the observer's ripple).

use quadctl_codegen::design::closed_loop::{self, LoopInputs, ObserverDepth};

use crate::load::{design_error, LoadError, LoadedSpec};

/// Refuse `loaded` (an invalid spec, at its `analysis.require` key) when it requires a
/// certification its closed loop fails; any other spec passes.
pub fn required(loaded: &LoadedSpec) -> Result<(), LoadError> {
    let spec = &loaded.spec;
    if !spec.analysis.require {
        return Ok(());
    }
    let design = quadctl_codegen::design(spec).map_err(|e| design_error(loaded, &e))?;
    let analysis = closed_loop::analyse_to(
        &design,
        &LoopInputs::from_spec(spec),
        spec.vehicle.mass,
        ObserverDepth::Ripple,
    );
    let problems = analysis.problems();
    if problems.is_empty() {
        return Ok(());
    }
    let at = quadctl_spec::key_position(&loaded.source, "analysis.require")
        .map(|(line, col)| format!("{}:{line}:{col}: ", loaded.label))
        .unwrap_or_default();
    Err(LoadError::invalid(format!(
        "{at}`{}` requires its closed loop certified (`analysis.require`), and it is not: {}; \
         see `quadctl check {}`",
        loaded.label,
        closed_loop::join(&problems),
        loaded.label
    )))
}
