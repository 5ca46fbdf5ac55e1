//! A controller whose rotor count is known at run time only (a spec read by the CLI), flown
//! by the same [`run()`](crate::run()) as a typed one.

use quadctl_runtime::Controller;
use quadctl_spec::Scenario;

use crate::error::SimError;
use crate::run::{run, RunOptions, RunResult};

/// A boxed controller of 4, 6 or 8 rotors.
///
/// ```
/// use quadctl_runtime::{Command, Controller, Measurement};
/// use quadctl_sim::AnyController;
///
/// struct Idle;
/// impl Controller<f64, 6> for Idle {
///     fn sample_time(&self) -> f64 { 0.01 }
///     fn preview_len(&self) -> usize { 0 }
///     fn step_with_yaw(&mut self, _: &Measurement, _: &[[f64; 3]], _: &[f64]) -> Command<f64, 6> {
///         Command { w_cmd: [0.0; 6], ..Command::default() }
///     }
///     fn reset(&mut self) {}
/// }
/// let c = AnyController::Six(Box::new(Idle));
/// assert_eq!(c.rotors(), 6);
/// // The paper's scenario flies a quadrotor: a hexarotor's controller is refused, not flown.
/// let mut c = c;
/// let e = c.fly(&quadctl_spec::Scenario::paper(), &Default::default()).unwrap_err();
/// assert!(e.to_string().contains("expected 6"), "{e}");
/// ```
pub enum AnyController {
    /// Four rotors.
    Four(Box<dyn Controller<f64, 4> + Send>),
    /// Six rotors.
    Six(Box<dyn Controller<f64, 6> + Send>),
    /// Eight rotors.
    Eight(Box<dyn Controller<f64, 8> + Send>),
}

impl core::fmt::Debug for AnyController {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "AnyController({} rotors)", self.rotors())
    }
}

impl AnyController {
    /// The rotor count.
    pub fn rotors(&self) -> usize {
        match self {
            AnyController::Four(_) => 4,
            AnyController::Six(_) => 6,
            AnyController::Eight(_) => 8,
        }
    }

    /// [`Controller::sample_time`].
    pub fn sample_time(&self) -> f64 {
        match self {
            AnyController::Four(c) => c.sample_time(),
            AnyController::Six(c) => c.sample_time(),
            AnyController::Eight(c) => c.sample_time(),
        }
    }

    /// [`Controller::preview_len`].
    pub fn preview_len(&self) -> usize {
        match self {
            AnyController::Four(c) => c.preview_len(),
            AnyController::Six(c) => c.preview_len(),
            AnyController::Eight(c) => c.preview_len(),
        }
    }

    /// [`Controller::reset`].
    pub fn reset(&mut self) {
        match self {
            AnyController::Four(c) => c.reset(),
            AnyController::Six(c) => c.reset(),
            AnyController::Eight(c) => c.reset(),
        }
    }

    /// Fly `scenario` ([`run()`]); a plant of another rotor count is
    /// [`SimError::RotorCount`].
    pub fn fly(
        &mut self,
        scenario: &Scenario,
        options: &RunOptions,
    ) -> Result<RunResult, SimError> {
        match self {
            AnyController::Four(c) => run(c.as_mut(), scenario, options),
            AnyController::Six(c) => run(c.as_mut(), scenario, options),
            AnyController::Eight(c) => run(c.as_mut(), scenario, options),
        }
    }
}
