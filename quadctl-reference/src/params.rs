//! Spec → runtime parameters of the shared nonlinear core: [`Spec::core_params`], the one
//! mapping, named here for the reference's users.

use quadctl_runtime as rt;
use quadctl_spec::Spec;

/// The runtime core's parameters from a validated spec (see [`Spec::core_params`]).
pub fn core_params(spec: &Spec) -> rt::CoreParams {
    spec.core_params()
}
