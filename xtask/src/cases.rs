//! The firmware's cases: which controller steps which recorded flight, at which precision, and
//! the host run that each one is checked against.

use firmware::{digest, Flight};
use quadctl_runtime::Controller;

/// One controller on one flight.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Case {
    /// `specs/paper.toml`, f64, on the paper's orbit.
    Paper,
    /// `specs/paper-constrained.toml`, f64, on the take-off from rest.
    Takeoff,
}

/// What the firmware prints for a step (and the host computes): the rotor commands' bits and
/// the digest of the whole command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StepBits {
    /// `f64::to_bits` of each rotor speed command.
    pub rotors: [u64; 4],
    /// [`firmware::digest::digest`] of the command.
    pub digest: u64,
}

impl Case {
    /// Every case, in report order.
    pub const ALL: [Case; 2] = [Case::Paper, Case::Takeoff];

    /// The firmware feature that selects it.
    pub fn feature(self) -> &'static str {
        match self {
            Case::Paper => "paper",
            Case::Takeoff => "takeoff",
        }
    }

    /// The spec file it is generated from.
    pub fn spec(self) -> &'static str {
        match self {
            Case::Paper => "paper.toml",
            Case::Takeoff => "paper-constrained.toml",
        }
    }

    /// "f64" or "f32".
    pub fn precision(self) -> &'static str {
        match self {
            Case::Paper | Case::Takeoff => "f64",
        }
    }

    /// The recorded flight it steps through.
    pub fn flight(self) -> &'static Flight {
        match self {
            Case::Paper => &firmware::PAPER,
            Case::Takeoff => &firmware::TAKEOFF,
        }
    }

    /// The same controller built for the host, stepped through the same flight.
    pub fn host(self) -> Vec<StepBits> {
        match self {
            Case::Paper => host_run(&mut firmware::paper::controller(), self.flight()),
            Case::Takeoff => host_run(
                &mut firmware::paper_constrained::controller(),
                self.flight(),
            ),
        }
    }
}

/// Step `controller` through `flight` exactly as the firmware does.
fn host_run<C: Controller>(controller: &mut C, flight: &Flight) -> Vec<StepBits> {
    let hp = controller.preview_len();
    (0..flight.steps())
        .filter_map(|k| {
            let m = flight.measurement(k)?;
            let cmd = controller.step(&m, flight.preview(k, hp));
            Some(StepBits {
                rotors: digest::rotor_bits(&cmd),
                digest: digest::digest(&cmd),
            })
        })
        .collect()
}
