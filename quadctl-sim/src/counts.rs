//! What went wrong at the controller samples of a run, counted from the statuses the
//! controller returns, and whether that many makes the run `degraded`.
//!
//! A sample counts as *failed* when the controller did not compute a command from a valid
//! measurement and a well-formed preview: an invalid measurement (the safe command flew), a
//! preview of the wrong length, or a solve that failed in either loop (infeasible, solver
//! failed, invalid input). An iteration-limit hit (the documented clipped fallback flew) and a
//! clipped rotor command are counted on their own and do not make a run degraded.

use quadctl_runtime::{Command, CommandStatus, SolveStatus};

/// A run whose failed samples exceed this fraction of its samples is `degraded`.
pub const DEGRADED_FRACTION: f64 = 0.01;

/// Per-run counts over the controller samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SampleCounts {
    /// Controller samples flown.
    pub samples: u64,
    /// Samples whose measurement the controller refused as non-finite or implausible.
    pub invalid_measurements: u64,
    /// Samples whose preview did not have H_p + 1 points.
    pub invalid_previews: u64,
    /// Samples (with a valid measurement) where a solve of either loop failed: infeasible,
    /// solver failed or invalid input.
    pub failed_solves: u64,
    /// Samples where a solve of either loop hit its iteration cap.
    pub iteration_limits: u64,
    /// Samples where at least one rotor command was clipped to 0 or ω_max.
    pub clipped: u64,
}

fn failed(s: SolveStatus) -> bool {
    matches!(
        s,
        SolveStatus::Infeasible | SolveStatus::SolverFailed | SolveStatus::InvalidInput
    )
}

impl SampleCounts {
    /// Count one controller sample's command.
    pub fn record<const N: usize>(&mut self, cmd: &Command<f64, N>) {
        self.samples += 1;
        if cmd.status == CommandStatus::InvalidMeasurement {
            self.invalid_measurements += 1;
        }
        if cmd.preview_mismatch {
            self.invalid_previews += 1;
        }
        if cmd.status != CommandStatus::InvalidMeasurement
            && (failed(cmd.translation.status) || failed(cmd.rotation.status))
        {
            self.failed_solves += 1;
        }
        if cmd.translation.status == SolveStatus::IterationLimit
            || cmd.rotation.status == SolveStatus::IterationLimit
        {
            self.iteration_limits += 1;
        }
        if cmd.saturated != 0 {
            self.clipped += 1;
        }
    }

    /// Samples that failed: invalid measurements, invalid previews and failed solves (a sample
    /// with both a bad preview and a failed solve is counted once per kind, so this may
    /// overcount; it never undercounts).
    pub fn failed(&self) -> u64 {
        // Saturating: counts read back from a file may be anything.
        self.invalid_measurements
            .saturating_add(self.invalid_previews)
            .saturating_add(self.failed_solves)
    }

    /// More than [`DEGRADED_FRACTION`] of the samples failed.
    pub fn degraded(&self) -> bool {
        self.samples > 0 && self.failed() as f64 > DEGRADED_FRACTION * self.samples as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cmd(status: CommandStatus, t: SolveStatus, saturated: u8) -> Command {
        let mut c = Command {
            status,
            saturated,
            ..Command::default()
        };
        c.preview_mismatch = false;
        c.translation.status = t;
        c
    }

    #[test]
    fn one_percent_is_not_degraded_and_just_over_is() {
        let mut c = SampleCounts::default();
        for _ in 0..99 {
            c.record(&cmd(CommandStatus::Ok, SolveStatus::Unconstrained, 0));
        }
        c.record(&cmd(CommandStatus::Ok, SolveStatus::Infeasible, 0));
        assert_eq!((c.samples, c.failed_solves), (100, 1));
        assert!(!c.degraded(), "exactly 1 % is not more than 1 %");
        c.record(&cmd(
            CommandStatus::InvalidMeasurement,
            SolveStatus::InvalidInput,
            0,
        ));
        assert_eq!((c.invalid_measurements, c.failed_solves), (1, 1));
        assert!(c.degraded());
    }

    #[test]
    fn failed_saturates_instead_of_overflowing() {
        let c = SampleCounts {
            samples: u64::MAX,
            invalid_measurements: u64::MAX,
            invalid_previews: u64::MAX,
            failed_solves: 1,
            ..SampleCounts::default()
        };
        assert_eq!(c.failed(), u64::MAX);
        assert!(c.degraded());
    }

    #[test]
    fn iteration_limits_and_clipping_are_counted_but_do_not_degrade() {
        let mut c = SampleCounts::default();
        for _ in 0..10 {
            c.record(&cmd(CommandStatus::Ok, SolveStatus::IterationLimit, 0b1010));
        }
        assert_eq!((c.iteration_limits, c.clipped, c.failed()), (10, 10, 0));
        assert!(!c.degraded());
        let mut short = cmd(CommandStatus::Ok, SolveStatus::Unconstrained, 0);
        short.preview_mismatch = true;
        c.record(&short);
        assert_eq!(c.invalid_previews, 1);
        assert!(c.degraded());
    }
}
