//! The controllers build.rs compiled in from `specs/paper.toml`,
//! `specs/paper-constrained.toml` and `specs/robust.toml`.

use quadctl_runtime::{Core, CoreParams};
use quadctl_sim::AnyController;
use quadctl_spec::Spec;

use crate::controllers::{Boxed, Compiled};

/// The generated modules (`pub mod paper`, `pub mod paper_constrained`).
#[allow(dead_code)]
mod compiled_in {
    include!(concat!(env!("OUT_DIR"), "/paper.rs"));
    include!(concat!(env!("OUT_DIR"), "/paper_constrained.rs"));
    include!(concat!(env!("OUT_DIR"), "/robust.rs"));
}

fn paper(params: CoreParams) -> Boxed {
    use compiled_in::paper as m;
    AnyController::Four(Box::new(Core::new(
        params,
        m::TranslationMpc::new(),
        m::RotationMpc::new(),
    )))
}

fn paper_constrained(params: CoreParams) -> Boxed {
    use compiled_in::paper_constrained as m;
    AnyController::Four(Box::new(Core::new(
        params,
        m::TranslationMpc::new(),
        m::RotationMpc::new(),
    )))
}

fn robust(params: CoreParams) -> Boxed {
    use compiled_in::robust as m;
    AnyController::Four(Box::new(Core::new(
        params,
        m::TranslationMpc::new(),
        m::RotationMpc::new(),
    )))
}

/// Every compiled-in controller, with the built-in spec it was generated from.
pub static COMPILED: &[Compiled] = &[
    Compiled {
        spec: Spec::paper,
        make: paper,
    },
    Compiled {
        spec: Spec::paper_constrained,
        make: paper_constrained,
    },
    Compiled {
        spec: Spec::robust,
        make: robust,
    },
];

#[cfg(test)]
mod tests {
    use super::*;

    /// The built-in specs are the files build.rs compiled (an edit of one without the other
    /// would fly a controller that is not the spec it claims).
    #[test]
    fn compiled_controllers_match_their_specs() {
        assert_eq!(compiled_in::paper::NAME, Spec::paper().name);
        assert_eq!(
            compiled_in::paper_constrained::NAME,
            Spec::paper_constrained().name
        );
        assert_eq!(compiled_in::paper::TS, Spec::paper().sample_time);
        assert_eq!(
            compiled_in::paper::TRANSLATION_HP,
            Spec::paper().translation.hp
        );
        assert_eq!(
            compiled_in::paper_constrained::TRANSLATION_CONSTRAINED,
            Spec::paper_constrained().translation.constraints.is_some()
        );
    }
}
