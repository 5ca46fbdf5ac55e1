//! The data that crosses the controller boundary: measurements in, commands out, in the
//! controller's float type `F` (`f64` unless the spec asks for `f32`).

use crate::real::Real;

/// What the controller measures at a sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measurement<F = f64> {
    /// Position in the inertial frame E (z up), m.
    pub p: [F; 3],
    /// Inertial velocity, m/s.
    pub v: [F; 3],
    /// Euler angles (φ, θ, ψ), ZYX, rad.
    pub eta: [F; 3],
    /// Body rates (p, q, r), rad/s.
    pub omega: [F; 3],
}

impl Measurement<f64> {
    /// The same measurement in `G`, each value rounded to nearest.
    pub fn cast<G: Real>(&self) -> Measurement<G> {
        let c = |a: &[f64; 3]| a.map(G::from_f64);
        Measurement {
            p: c(&self.p),
            v: c(&self.v),
            eta: c(&self.eta),
            omega: c(&self.omega),
        }
    }
}

/// The set-point an MPC sees over its horizon.
#[derive(Debug, Clone, Copy)]
pub enum Preview<'a, F = f64> {
    /// `s[0]` = s_p(k), `s[i]` = s_p(k+i); a short slice holds its last point; an empty one
    /// means "hold the current output" (zero tracking error).
    Samples(&'a [[F; 3]]),
    /// s_p held constant over the horizon (the rotational loop's η_c).
    Constant([F; 3]),
}

impl<F: Copy> Preview<'_, F> {
    /// s_p(k+i), holding the last available point; `fallback` when there is none.
    #[inline]
    pub fn at(&self, i: usize, fallback: [F; 3]) -> [F; 3] {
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
    /// A solver failed numerically: the reference's general-purpose solver (Δu = 0 applied), or
    /// a breakdown of the runtime's QP kernel (the clipped unconstrained move applied).
    SolverFailed,
    /// The inputs were not finite; Δu = 0 was applied and the state was not updated.
    InvalidInput,
}

/// Diagnostics of one subsystem (translation or rotation) at one sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SubsystemDiagnostics<F = f64> {
    /// First move Δu(k|k).
    pub du: [F; 3],
    /// MPC output u_mpc(k) = u_mpc(k−1) + Δu(k|k).
    pub u_mpc: [F; 3],
    /// Disturbance estimate d̂ (pseudo-acceleration units).
    pub d_hat: [F; 3],
    /// Observer gain α1 per axis (SMDO: α; ASTSMDO: the adapted gain).
    pub alpha1: [F; 3],
    /// Observer gain α2 per axis.
    pub alpha2: [F; 3],
    /// Sliding variable σ per axis.
    pub sigma: [F; 3],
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

/// What the controller commands at a sample (held by the plant until the next one), for a
/// vehicle of `N` rotors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command<F = f64, const N: usize = 4> {
    /// Rotor speed commands ω_i,cmd, rad/s, after the speed limit.
    pub w_cmd: [F; N],
    /// Thrust magnitude T, N.
    pub thrust: F,
    /// Body moment M, N·m.
    pub moment: [F; 3],
    /// Attitude command η_c (ψ_c = 0), rad.
    pub eta_c: [F; 3],
    /// Desired force T_E in the inertial frame, N.
    pub force: [F; 3],
    /// Rotors whose command was clipped (to 0 or ω_max), bit i for rotor i+1.
    pub saturated: u8,
    /// Translational diagnostics.
    pub translation: SubsystemDiagnostics<F>,
    /// Rotational diagnostics.
    pub rotation: SubsystemDiagnostics<F>,
    /// Overall status.
    pub status: CommandStatus,
    /// The preview did not hold H_p + 1 points s_p(k) … s_p(k+H_p): the command was computed
    /// with a shorter one held at its last point (an empty one holding the current position)
    /// or a longer one cut, and should not be trusted. Also set when the yaw set-point used is
    /// not finite or past ±[`MAX_YAW`](crate::pipeline::MAX_YAW) rad: the measured heading is
    /// then held.
    pub preview_mismatch: bool,
}

impl<F: Real> SubsystemDiagnostics<F> {
    /// The same diagnostics as `f64` (exact).
    pub fn widen(&self) -> SubsystemDiagnostics<f64> {
        let w = |a: &[F; 3]| a.map(F::to_f64);
        SubsystemDiagnostics {
            du: w(&self.du),
            u_mpc: w(&self.u_mpc),
            d_hat: w(&self.d_hat),
            alpha1: w(&self.alpha1),
            alpha2: w(&self.alpha2),
            sigma: w(&self.sigma),
            status: self.status,
        }
    }
}

impl<F: Real, const N: usize> Default for Command<F, N> {
    fn default() -> Self {
        let zero = [F::ZERO; 3];
        Command {
            w_cmd: [F::ZERO; N],
            thrust: F::ZERO,
            moment: zero,
            eta_c: zero,
            force: zero,
            saturated: 0,
            translation: SubsystemDiagnostics::default(),
            rotation: SubsystemDiagnostics::default(),
            status: CommandStatus::Ok,
            preview_mismatch: false,
        }
    }
}

impl<F: Real, const N: usize> Command<F, N> {
    /// The same command as `f64` (exact): what a simulator in `f64` applies.
    pub fn widen(&self) -> Command<f64, N> {
        let w = |a: &[F; 3]| a.map(F::to_f64);
        Command {
            w_cmd: self.w_cmd.map(F::to_f64),
            thrust: self.thrust.to_f64(),
            moment: w(&self.moment),
            eta_c: w(&self.eta_c),
            force: w(&self.force),
            saturated: self.saturated,
            translation: self.translation.widen(),
            rotation: self.rotation.widen(),
            status: self.status,
            preview_mismatch: self.preview_mismatch,
        }
    }
}
