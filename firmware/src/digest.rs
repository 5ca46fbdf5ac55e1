//! What the firmware and the host compare: the bits of every value of a command.
//!
//! The rotor commands are printed as they are; the rest of the command (thrust, moment,
//! attitude command, force, both subsystems' diagnostics and statuses) goes into a 64-bit
//! FNV-1a digest of the bit patterns, so a difference in any bit of any value shows.

use quadctl_runtime::{Command, CommandStatus, SolveStatus, SubsystemDiagnostics};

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

    fn floats(self, values: &[f64]) -> Self {
        values.iter().fold(self, |h, v| h.word(v.to_bits()))
    }

    fn subsystem(self, d: &SubsystemDiagnostics) -> Self {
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

/// The rotor speed commands' bits.
pub fn rotor_bits(cmd: &Command) -> [u64; 4] {
    cmd.w_cmd.map(f64::to_bits)
}

/// The digest of everything in `cmd` (rotor commands included).
pub fn digest(cmd: &Command) -> u64 {
    let status = match cmd.status {
        CommandStatus::Ok => 0,
        CommandStatus::InvalidMeasurement => 1,
    };
    Fnv(Fnv::OFFSET)
        .floats(&cmd.w_cmd)
        .word(cmd.thrust.to_bits())
        .floats(&cmd.moment)
        .floats(&cmd.eta_c)
        .floats(&cmd.force)
        .word(u64::from(cmd.saturated))
        .subsystem(&cmd.translation)
        .subsystem(&cmd.rotation)
        .word(status)
        .0
}
