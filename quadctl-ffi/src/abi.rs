//! The types that cross the C boundary, `#[repr(C)]`, laid out as `quadctl.h` declares them,
//! and their conversions from the runtime's types.

use quadctl_runtime::{CommandStatus, SolveStatus, SubsystemDiagnostics};

use crate::{Real, ROTORS};

/// A status code (`quadctl_status` in C, an `int32_t`): the functions return `Status as i32`.
#[repr(i32)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// `QUADCTL_OK`: done; the output was written.
    Ok = 0,
    /// `QUADCTL_ERR_NULL`: a required pointer is null.
    Null = -1,
    /// `QUADCTL_ERR_MISALIGNED`: a pointer is not aligned for its type.
    Misaligned = -2,
    /// `QUADCTL_ERR_PREVIEW_LENGTH`: the preview (or the yaw preview) does not hold exactly
    /// H_p + 1 points.
    PreviewLength = -3,
    /// `QUADCTL_ERR_BAD_HANDLE`: not the handle of an open controller.
    BadHandle = -4,
    /// `QUADCTL_ERR_BUSY`: another call on the same controller is in progress.
    Busy = -5,
    /// `QUADCTL_ERR_POOL_EXHAUSTED`: every controller of the pool is open.
    PoolExhausted = -6,
    /// `QUADCTL_ERR_INVALID_ARGUMENT`: an argument is out of its range.
    InvalidArgument = -7,
}

impl Status {
    /// Every status, in the header's order.
    pub const ALL: [Status; 8] = [
        Status::Ok,
        Status::Null,
        Status::Misaligned,
        Status::PreviewLength,
        Status::BadHandle,
        Status::Busy,
        Status::PoolExhausted,
        Status::InvalidArgument,
    ];

    /// The status a code stands for (`None` for a code the API never returns).
    pub fn from_code(code: i32) -> Option<Status> {
        Status::ALL.iter().copied().find(|s| *s as i32 == code)
    }

    /// The name of its C constant, `QUADCTL_OK`, ....
    pub fn name(self) -> &'static core::ffi::CStr {
        match self {
            Status::Ok => c"QUADCTL_OK",
            Status::Null => c"QUADCTL_ERR_NULL",
            Status::Misaligned => c"QUADCTL_ERR_MISALIGNED",
            Status::PreviewLength => c"QUADCTL_ERR_PREVIEW_LENGTH",
            Status::BadHandle => c"QUADCTL_ERR_BAD_HANDLE",
            Status::Busy => c"QUADCTL_ERR_BUSY",
            Status::PoolExhausted => c"QUADCTL_ERR_POOL_EXHAUSTED",
            Status::InvalidArgument => c"QUADCTL_ERR_INVALID_ARGUMENT",
        }
    }
}

/// `quadctl_measurement`: the runtime's [`quadctl_runtime::Measurement`], in C layout.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measurement {
    /// Position in the inertial frame (z up), m.
    pub p: [Real; 3],
    /// Inertial velocity, m/s.
    pub v: [Real; 3],
    /// Euler angles (φ, θ, ψ), ZYX, rad.
    pub eta: [Real; 3],
    /// Body rates (p, q, r), rad/s.
    pub omega: [Real; 3],
}

impl From<&Measurement> for quadctl_runtime::Measurement<Real> {
    fn from(m: &Measurement) -> Self {
        quadctl_runtime::Measurement {
            p: m.p,
            v: m.v,
            eta: m.eta,
            omega: m.omega,
        }
    }
}

impl From<&quadctl_runtime::Measurement<Real>> for Measurement {
    fn from(m: &quadctl_runtime::Measurement<Real>) -> Self {
        Measurement {
            p: m.p,
            v: m.v,
            eta: m.eta,
            omega: m.omega,
        }
    }
}

/// `QUADCTL_SOLVE_*`: the solve status's variant.
pub mod solve {
    /// Unconstrained optimum.
    pub const UNCONSTRAINED: u32 = 0;
    /// Constrained optimum.
    pub const OPTIMAL: u32 = 1;
    /// Iteration cap hit.
    pub const ITERATION_LIMIT: u32 = 2;
    /// Infeasible.
    pub const INFEASIBLE: u32 = 3;
    /// A general-purpose solver failed.
    pub const SOLVER_FAILED: u32 = 4;
    /// Inputs not finite.
    pub const INVALID_INPUT: u32 = 5;
}

/// `QUADCTL_COMMAND_OK`.
pub const COMMAND_OK: u32 = 0;
/// `QUADCTL_COMMAND_INVALID_MEASUREMENT`.
pub const COMMAND_INVALID_MEASUREMENT: u32 = 1;
/// `QUADCTL_COMMAND_INVALID_PREVIEW`: the yaw set-point was no heading (not finite, or past
/// ±1e6 rad), so the measured heading was held: a command to fly, not to trust (the Rust
/// `Command::preview_mismatch`; a preview of another length is refused instead).
pub const COMMAND_INVALID_PREVIEW: u32 = 2;

/// `quadctl_subsystem`: [`SubsystemDiagnostics`] in C layout.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Subsystem {
    /// First move Δu(k|k).
    pub du: [Real; 3],
    /// MPC output u_mpc(k).
    pub u_mpc: [Real; 3],
    /// Disturbance estimate d̂.
    pub d_hat: [Real; 3],
    /// Observer gain α1 per axis.
    pub alpha1: [Real; 3],
    /// Observer gain α2 per axis.
    pub alpha2: [Real; 3],
    /// Sliding variable σ per axis.
    pub sigma: [Real; 3],
    /// [`solve`]`::*`.
    pub solve_status: u32,
    /// Active constraints at a constrained optimum, else 0.
    pub active: u16,
    /// Solver iterations at a constrained optimum, else 0.
    pub iterations: u16,
}

impl From<&SubsystemDiagnostics<Real>> for Subsystem {
    fn from(d: &SubsystemDiagnostics<Real>) -> Self {
        let (solve_status, active, iterations) = match d.status {
            SolveStatus::Unconstrained => (solve::UNCONSTRAINED, 0, 0),
            SolveStatus::Optimal { active, iterations } => (solve::OPTIMAL, active, iterations),
            SolveStatus::IterationLimit => (solve::ITERATION_LIMIT, 0, 0),
            SolveStatus::Infeasible => (solve::INFEASIBLE, 0, 0),
            SolveStatus::SolverFailed => (solve::SOLVER_FAILED, 0, 0),
            SolveStatus::InvalidInput => (solve::INVALID_INPUT, 0, 0),
        };
        Subsystem {
            du: d.du,
            u_mpc: d.u_mpc,
            d_hat: d.d_hat,
            alpha1: d.alpha1,
            alpha2: d.alpha2,
            sigma: d.sigma,
            solve_status,
            active,
            iterations,
        }
    }
}

/// `quadctl_command` of this build: [`CommandOf`] of its [`ROTORS`] rotors.
pub type Command = CommandOf<ROTORS>;

/// `quadctl_command` of an `N`-rotor build (`w_cmd[QUADCTL_ROTORS]`):
/// [`quadctl_runtime::Command`] in C layout. Its `preview_mismatch` has no field: the C API
/// refuses a preview of the wrong length instead. The library takes and gives [`Command`]
/// only; the other counts are here so that tests can hold headers of 4, 6 and 8 rotors
/// against Rust's layout in one build.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CommandOf<const N: usize> {
    /// Rotor speed commands, rad/s; `w_cmd[i]` is rotor i+1 of the spec.
    pub w_cmd: [Real; N],
    /// Thrust magnitude T, N.
    pub thrust: Real,
    /// Body moment M, N·m.
    pub moment: [Real; 3],
    /// Attitude command η_c, rad (its yaw 0 without a yaw set-point).
    pub eta_c: [Real; 3],
    /// Desired force in the inertial frame, N.
    pub force: [Real; 3],
    /// Translational diagnostics.
    pub translation: Subsystem,
    /// Rotational diagnostics.
    pub rotation: Subsystem,
    /// [`COMMAND_OK`], [`COMMAND_INVALID_MEASUREMENT`] or [`COMMAND_INVALID_PREVIEW`].
    pub status: u32,
    /// Rotors whose requested force was out of range (the runtime's `Command::saturated`:
    /// clipped, with 6 or 8 rotors after the yaw was shed), bit i for rotor i+1; the bits from
    /// `N` up are 0.
    pub saturated: u32,
}

impl<const N: usize> Default for CommandOf<N> {
    fn default() -> Self {
        CommandOf {
            w_cmd: [0.0; N],
            thrust: 0.0,
            moment: [0.0; 3],
            eta_c: [0.0; 3],
            force: [0.0; 3],
            translation: Subsystem::default(),
            rotation: Subsystem::default(),
            status: COMMAND_OK,
            saturated: 0,
        }
    }
}

impl<const N: usize> From<&quadctl_runtime::Command<Real, N>> for CommandOf<N> {
    fn from(c: &quadctl_runtime::Command<Real, N>) -> Self {
        CommandOf {
            w_cmd: c.w_cmd,
            thrust: c.thrust,
            moment: c.moment,
            eta_c: c.eta_c,
            force: c.force,
            translation: Subsystem::from(&c.translation),
            rotation: Subsystem::from(&c.rotation),
            status: match c.status {
                CommandStatus::InvalidMeasurement => COMMAND_INVALID_MEASUREMENT,
                CommandStatus::Ok if c.preview_mismatch => COMMAND_INVALID_PREVIEW,
                CommandStatus::Ok => COMMAND_OK,
            },
            saturated: u32::from(c.saturated),
        }
    }
}
