//! The data that crosses the controller boundary: measurements in, commands out.

/// What the controller measures at a sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measurement {
    /// Position in the inertial frame E (z up), m.
    pub p: [f64; 3],
    /// Inertial velocity, m/s.
    pub v: [f64; 3],
    /// Euler angles (φ, θ, ψ), ZYX, rad.
    pub eta: [f64; 3],
    /// Body rates (p, q, r), rad/s.
    pub omega: [f64; 3],
}

/// The set-point an MPC sees over its horizon.
#[derive(Debug, Clone, Copy)]
pub enum Preview<'a> {
    /// `s[0]` = s_p(k), `s[i]` = s_p(k+i); a short slice holds its last point; an empty one
    /// means "hold the current output" (zero tracking error). [`crate::Controller::step`]
    /// flags a preview that is not H_p + 1 points long ([`Command::preview_mismatch`]).
    Samples(&'a [[f64; 3]]),
    /// s_p held constant over the horizon (the rotational loop's η_c).
    Constant([f64; 3]),
}

impl Preview<'_> {
    /// s_p(k+i), holding the last available point; `fallback` when there is none.
    #[inline]
    pub fn at(&self, i: usize, fallback: [f64; 3]) -> [f64; 3] {
        match self {
            Preview::Samples(s) => match s.get(i) {
                Some(p) => *p,
                None => match s.last() {
                    Some(p) => *p,
                    None => fallback,
                },
            },
            Preview::Constant(c) => *c,
        }
    }
}

/// Outcome of one MPC solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SolveStatus {
    /// Unconstrained optimum (no bounds, or the unconstrained move met every bound).
    #[default]
    Unconstrained,
    /// Constrained optimum found; the number of active constraints at the optimum.
    Optimal {
        /// Active constraints at the optimum.
        active: u16,
        /// Solver iterations used.
        iterations: u16,
    },
    /// The iteration cap was hit; the documented fallback (clipped unconstrained move) was used.
    IterationLimit,
    /// The QP was infeasible (bounds contradict u(k−1)); the fallback was used.
    Infeasible,
    /// A general-purpose solver failed (reference only); Δu = 0 was applied.
    SolverFailed,
    /// The inputs were not finite; Δu = 0 was applied and the state was not updated.
    InvalidInput,
}

/// Diagnostics of one subsystem (translation or rotation) at one sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SubsystemDiagnostics {
    /// First move Δu(k|k).
    pub du: [f64; 3],
    /// MPC output u_mpc(k) = u_mpc(k−1) + Δu(k|k).
    pub u_mpc: [f64; 3],
    /// Disturbance estimate d̂ (pseudo-acceleration units).
    pub d_hat: [f64; 3],
    /// Observer gain α1 per axis (SMDO: α; ASTSMDO: the adapted gain).
    pub alpha1: [f64; 3],
    /// Observer gain α2 per axis.
    pub alpha2: [f64; 3],
    /// Sliding variable σ per axis.
    pub sigma: [f64; 3],
    /// The MPC's solve status.
    pub status: SolveStatus,
}

/// Overall status of a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CommandStatus {
    /// Normal operation.
    #[default]
    Ok,
    /// The measurement was not finite or absurd: the safe command was returned and the
    /// controller state was left untouched.
    InvalidMeasurement,
}

/// What the controller commands at a sample (held by the plant until the next one).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Command {
    /// Rotor speed commands ω_i,cmd, rad/s, after the speed limit.
    pub w_cmd: [f64; 4],
    /// Thrust magnitude T, N.
    pub thrust: f64,
    /// Body moment M, N·m.
    pub moment: [f64; 3],
    /// Attitude command η_c (ψ_c = 0), rad.
    pub eta_c: [f64; 3],
    /// Desired force T_E in the inertial frame, N.
    pub force: [f64; 3],
    /// Rotors whose command was clipped (to 0 or ω_max), bit i for rotor i+1.
    pub saturated: u8,
    /// Translational diagnostics.
    pub translation: SubsystemDiagnostics,
    /// Rotational diagnostics.
    pub rotation: SubsystemDiagnostics,
    /// Overall status.
    pub status: CommandStatus,
    /// The preview did not hold H_p + 1 points s_p(k) … s_p(k+H_p): the command was computed
    /// with a shorter one held at its last point (an empty one holding the current position)
    /// or a longer one cut, and should not be trusted.
    pub preview_mismatch: bool,
}
