#![doc = include_str!("../FORMAT.md")]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod error;
mod fields;
mod geometry;
mod limits;
mod load;
mod locate;
pub mod model;
mod reader;
mod runtime;
mod scenario;
pub mod shown;
mod spec;

pub use error::{SpecError, SpecErrors, SpecWarning};
pub use fields::{valid_name, NAME_RULE};
pub use geometry::{hover_forces, layout_rotors, mixer_of, LAYOUTS, ROTORS};
pub use limits::*;
pub use load::{
    load_scenario, load_scenario_with_warnings, load_spec, load_spec_with_warnings, read_regular,
    Refusal,
};
pub use locate::key_position;
pub use model::*;
pub use reader::printable;
pub use scenario::{
    from_spec_path, parse_scenario, parse_scenario_in, parse_scenario_in_with_warnings,
    step_divides, step_error, DEFAULT_AIRSPEED, DEFAULT_DIVERGENCE_ERROR, DEFAULT_DT,
    DEFAULT_DURATION, DEFAULT_MOMENT_ARM, DEFAULT_SEED, DEFAULT_TRACKING_FROM, DEFAULT_W20,
    DEFAULT_WIND_ALTITUDE,
};
pub use spec::{
    parse_spec, parse_spec_with_warnings, DEFAULT_DECAY_TIME, DEFAULT_GRAVITY,
    DEFAULT_RIPPLE_FRACTION, DEFAULT_ROTOR_SPEED_MAX, DEFAULT_ROTOR_TIME_CONSTANT,
    DEFAULT_SAMPLE_TIME,
};

/// The paper's controller spec (`specs/paper.toml`), embedded.
pub const PAPER_SPEC: &str = include_str!("../specs/paper.toml");
/// The paper's spec with bounds on u and Δu (`specs/paper-constrained.toml`), embedded.
pub const PAPER_CONSTRAINED_SPEC: &str = include_str!("../specs/paper-constrained.toml");
/// A tuning of the paper's vehicle that flies cleanly (`specs/robust.toml`, found by
/// `quadctl tune`), embedded.
pub const ROBUST_SPEC: &str = include_str!("../specs/robust.toml");
/// The paper's flight (`specs/scenarios/paper.toml`), embedded.
pub const PAPER_SCENARIO: &str = include_str!("../specs/scenarios/paper.toml");
/// Take-off from rest at the origin (`specs/scenarios/takeoff.toml`), embedded.
pub const TAKEOFF_SCENARIO: &str = include_str!("../specs/scenarios/takeoff.toml");

impl Spec {
    /// The paper's controller (Tables 1 and 2), from [`PAPER_SPEC`].
    pub fn paper() -> Spec {
        parse_spec(PAPER_SPEC, "specs/paper.toml")
            .expect("the embedded specs/paper.toml parses (checked by the tests)")
    }

    /// The paper's controller with bounds, from [`PAPER_CONSTRAINED_SPEC`].
    pub fn paper_constrained() -> Spec {
        parse_spec(PAPER_CONSTRAINED_SPEC, "specs/paper-constrained.toml")
            .expect("the embedded specs/paper-constrained.toml parses (checked by the tests)")
    }

    /// The robust tuning, from [`ROBUST_SPEC`].
    pub fn robust() -> Spec {
        parse_spec(ROBUST_SPEC, "specs/robust.toml")
            .expect("the embedded specs/robust.toml parses (checked by the tests)")
    }
}

impl Scenario {
    /// The paper's flight, from [`PAPER_SCENARIO`].
    pub fn paper() -> Scenario {
        parse_scenario(PAPER_SCENARIO, "specs/scenarios/paper.toml")
            .expect("the embedded specs/scenarios/paper.toml parses (checked by the tests)")
    }

    /// Take-off from rest at the origin, from [`TAKEOFF_SCENARIO`].
    pub fn takeoff() -> Scenario {
        parse_scenario(TAKEOFF_SCENARIO, "specs/scenarios/takeoff.toml")
            .expect("the embedded specs/scenarios/takeoff.toml parses (checked by the tests)")
    }
}
