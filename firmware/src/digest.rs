//! What the firmware and the host compare: the bits of every value of a command.
//!
//! The rotor commands are printed as they are; the rest of the command (thrust, moment,
//! attitude command, force, both subsystems' diagnostics and statuses) goes into a 64-bit
//! FNV-1a digest of the bit patterns, so a difference in any bit of any value shows. An f32
//! value enters as its exact widening to f64, so its bits are kept whole.

use quadctl_runtime::{Command, CommandStatus, Real, SolveStatus, SubsystemDiagnostics};

/// FNV-1a, 64 bits, over little-endian words.
#[derive(Debug, Clone, Copy)]
struct Fnv(u64);

impl Fnv {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;

    fn word(self, w: u64) -> Self {
        Fnv(w
            .to_le_bytes()
            .iter()
            .fold(self.0, |h, b| (h ^ u64::from(*b)).wrapping_mul(Self::PRIME)))
    }

    fn floats<F: Real>(self, values: &[F]) -> Self {
        values.iter().fold(self, |h, v| h.word(bits(*v)))
    }

    fn subsystem<F: Real>(self, d: &SubsystemDiagnostics<F>) -> Self {
        self.floats(&d.du)
            .floats(&d.u_mpc)
            .floats(&d.d_hat)
            .floats(&d.alpha1)
            .floats(&d.alpha2)
            .floats(&d.sigma)
            .word(solve_status_word(d.status))
    }
}

/// A solve status as one word: the variant, and for an optimum its counts.
pub fn solve_status_word(s: SolveStatus) -> u64 {
    match s {
        SolveStatus::Unconstrained => 0,
        SolveStatus::Optimal { active, iterations } => {
            1 | u64::from(active) << 8 | u64::from(iterations) << 24
        }
        SolveStatus::IterationLimit => 2,
        SolveStatus::Infeasible => 3,
        SolveStatus::SolverFailed => 4,
        SolveStatus::InvalidInput => 5,
    }
}

/// The bits of `v` widened to f64 (exact for f32).
fn bits<F: Real>(v: F) -> u64 {
    v.to_f64().to_bits()
}

/// The rotor speed commands' bits (of their f64 widening).
pub fn rotor_bits<F: Real>(cmd: &Command<F>) -> [u64; 4] {
    cmd.w_cmd.map(bits)
}

/// The digest of everything in `cmd` (rotor commands included).
pub fn digest<F: Real>(cmd: &Command<F>) -> u64 {
    let status = match cmd.status {
        CommandStatus::Ok => 0,
        CommandStatus::InvalidMeasurement => 1,
    };
    Fnv(Fnv::OFFSET)
        .floats(&cmd.w_cmd)
        .word(bits(cmd.thrust))
        .floats(&cmd.moment)
        .floats(&cmd.eta_c)
        .floats(&cmd.force)
        .word(u64::from(cmd.saturated))
        .subsystem(&cmd.translation)
        .subsystem(&cmd.rotation)
        .word(status)
        .0
}
