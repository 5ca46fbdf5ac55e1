//! Recorded flights: the measurements, previews and commands a controller saw and gave in a
//! closed-loop run, so a benchmark can replay realistic inputs.
//!
//! Replaying a recording from the same controller state reproduces the flight's commands
//! exactly (the controllers are deterministic), so the timed replay does the same work the
//! controller did in flight: same active sets, same solver iterations.

use quadctl_runtime::{Command, Controller, Measurement, SolveStatus};
use quadctl_sim::{run, RunOptions, SimError};
use quadctl_spec::Scenario;

/// One controller sample of a recorded flight.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// What the controller measured.
    pub measurement: Measurement,
    /// The set-point preview it was given (`preview[0]` = s_p(k)).
    pub preview: Vec<[f64; 3]>,
    /// The yaw set-point preview it was given (empty: none, ψ_c = 0).
    pub yaw: Vec<f64>,
    /// What it commanded.
    pub command: Command,
}

/// The samples of one flight, in order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Recording {
    /// One entry per controller sample.
    pub samples: Vec<Sample>,
}

/// A controller that records every sample of the inner one.
struct Recorder<'a, C: Controller> {
    inner: &'a mut C,
    samples: Vec<Sample>,
}

impl<C: Controller> Controller for Recorder<'_, C> {
    fn sample_time(&self) -> f64 {
        self.inner.sample_time()
    }
    fn preview_len(&self) -> usize {
        self.inner.preview_len()
    }
    fn step_with_yaw(
        &mut self,
        measurement: &Measurement,
        preview: &[[f64; 3]],
        yaw: &[f64],
    ) -> Command {
        let command = self.inner.step_with_yaw(measurement, preview, yaw);
        self.samples.push(Sample {
            measurement: *measurement,
            preview: preview.to_vec(),
            yaw: yaw.to_vec(),
            command,
        });
        command
    }
    fn reset(&mut self) {
        // `run` resets before the flight; what was recorded before that is not this flight.
        self.samples.clear();
        self.inner.reset();
    }
}

/// Fly `scenario` with `controller` for `duration` seconds (`None`: the scenario's) and
/// record every controller sample.
pub fn record<C: Controller>(
    controller: &mut C,
    scenario: &Scenario,
    duration: Option<f64>,
) -> Result<Recording, SimError> {
    let mut recorder = Recorder {
        inner: controller,
        samples: Vec::new(),
    };
    let options = RunOptions {
        duration,
        ..RunOptions::default()
    };
    run(&mut recorder, scenario, &options)?;
    Ok(Recording {
        samples: recorder.samples,
    })
}

/// Active constraints of one command: the sum over both subsystems of
/// `SolveStatus::Optimal { active, .. }` (0 for an unconstrained optimum).
pub fn active_constraints(command: &Command) -> u32 {
    [command.translation.status, command.rotation.status]
        .iter()
        .map(|s| match s {
            SolveStatus::Optimal { active, .. } => u32::from(*active),
            _ => 0,
        })
        .sum()
}

impl Recording {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.samples.len()
    }
    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }
}
