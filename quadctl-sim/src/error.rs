//! Setup errors of a simulation. A flight that diverges is not an error: it is reported in
//! [`crate::RunResult`].

use core::fmt;

/// Why a simulation could not be set up.
#[derive(Debug, Clone, PartialEq)]
pub enum SimError {
    /// The controller's sample time is not an integer multiple of the plant step.
    StepMismatch {
        /// Controller sample time Ts, s.
        sample_time: f64,
        /// Plant integration step dt, s.
        dt: f64,
    },
    /// A parameter is out of its valid range (non-finite, non-positive, ...).
    InvalidParameter {
        /// Which parameter (a scenario key path where there is one).
        name: &'static str,
        /// The offending value.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// The plant's rotors have no allocation (G is singular).
    Geometry {
        /// Why.
        reason: &'static str,
    },
    /// The scenario's plant has another number of rotors than the plant (or the controller
    /// flying it) is built for.
    RotorCount {
        /// Rotors of the scenario's plant.
        plant: usize,
        /// Rotors expected.
        expected: usize,
    },
    /// `faults.rotor.index` names a rotor the vehicle does not have.
    RotorIndex {
        /// The index given (1-based).
        index: usize,
        /// Rotors of the vehicle.
        rotors: usize,
    },
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::StepMismatch { sample_time, dt } => write!(
                f,
                "controller sample time {sample_time} s is not an integer multiple of the plant step {dt} s \
                 (Ts/dt = {}; it must be an integer within 1e-9)",
                sample_time / dt
            ),
            SimError::InvalidParameter {
                name,
                value,
                expected,
            } => write!(f, "{name} = {value}: expected {expected}"),
            SimError::Geometry { reason } => write!(
                f,
                "plant rotors: expected rotors that make thrust, roll, pitch and yaw moments \
                 independently, found that {reason}"
            ),
            SimError::RotorCount { plant, expected } => write!(
                f,
                "plant rotors: expected {expected} (the controller's count), found {plant}: \
                 fly a {plant}-rotor plant with a {plant}-rotor controller"
            ),
            SimError::RotorIndex { index, rotors } => write!(
                f,
                "faults.rotor.index = {index}: expected a rotor index 1..={rotors} (the vehicle \
                 has {rotors} rotors)"
            ),
        }
    }
}

impl std::error::Error for SimError {}

/// `Ok(value)` if it is finite and strictly positive.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64, SimError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(SimError::InvalidParameter {
            name,
            value,
            expected: "a finite number > 0",
        })
    }
}

/// `Ok(value)` if it is finite and not negative.
pub(crate) fn non_negative(name: &'static str, value: f64) -> Result<f64, SimError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(SimError::InvalidParameter {
            name,
            value,
            expected: "a finite number >= 0",
        })
    }
}

/// `Ok(value)` if it is finite.
pub(crate) fn finite(name: &'static str, value: f64) -> Result<f64, SimError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(SimError::InvalidParameter {
            name,
            value,
            expected: "a finite number",
        })
    }
}
