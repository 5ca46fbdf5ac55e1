//! quadctl-reference: the general-purpose reference controller.
//!
//! Each MPC (translation, rotation) is a [`ClarabelMpc`]: the sparse, uncondensed QP over the
//! predicted states and inputs, solved by Clarabel at every sample. It never uses the
//! condensed Ψ/Υ/Θ design of quadctl-codegen, so it is an independent check of it. The
//! nonlinear parts (observers, inversion, allocation) are quadctl-runtime's
//! [`Core`](quadctl_runtime::Core).
//!
//! # The QP at sample k
//! - Variables z = (x_1 … x_Hp, u_0 … u_{Hu−1}); beyond the control horizon u_j = u_{Hu−1}
//!   (Δu = 0), written straight into the dynamics rows, so there are no extra variables.
//! - Dynamics x_{i+1} = A x_i + B u_i as equality rows, with the closed-form double-integrator
//!   ZOH A = [[I, Ts I], [0, I]], B = [[Ts²/2 I], [Ts I]]; x_0 = x(k) enters b only. Positions
//!   are taken relative to z(k) (the MPC is translation invariant), so the QP's data scale with
//!   the tracking error, not with the offset (an offset of 50 m made Clarabel's relative gap
//!   tolerance loose enough to misguess the active set); the results are shifted back.
//! - Cost J = Σ_{i=max(Hw,1)}^{Hp} ‖C x_i − r_i‖²_Q + Σ_{j<Hu} ‖u_j − u_{j−1}‖²_R, u_{−1} = u(k−1),
//!   r_i = s_p(k+i) − exp(−i·Ts/T_ref)·(s_p(k) − z(k)).
//! - Bounds u_min ≤ u_j ≤ u_max and du_min ≤ u_j − u_{j−1} ≤ du_max (j < Hu) as nonnegative-cone
//!   rows; an infinite bound gets no row. P and A are fixed: with data updating only q and b
//!   are rewritten between samples.
//!
//! # Accuracy
//! The interior point runs to 1e-10 ([`ReferenceSettings`]); on the paper's sizes the
//! unconstrained ΔU agrees with the dense closed form to ≈ 1e-11 relative. With bounds, the
//! interior point's rows with small multipliers keep slacks of μ/λ (1e-6 measured), so the
//! QP is re-solved with the active rows as equalities ("polish") and that point is kept when
//! it passes the KKT check: the constrained optimum then meets stationarity to ≈ 1e-12.
//! Degenerate optima (u(k−1) on a bound, Δu steps ending exactly on a u bound: more rows bind
//! than are independent) are polished too: only an independent basis of the active rows is
//! held, and the check accepts any nonnegative split of the multipliers over the binding rows
//! (measured at H_u = 30 with |u| ≤ 4, |Δu| ≤ 0.5: ΔU within 1.8e-10 of an independent
//! solution, where the interior point alone was off by 3e-3).
//!
//! # Statuses
//! Non-finite inputs give `InvalidInput`, any Clarabel failure (infeasible bounds, an error,
//! an iteration cap or stall whose point the polish cannot certify) `SolverFailed`, both with
//! Δu = 0; an optimum with no active bound is
//! `Unconstrained` (as the generated solver reports it), otherwise `Optimal { active, iterations }`.
//!
//! ```
//! use quadctl_runtime::{CommandStatus, Controller, Measurement};
//! let spec = quadctl_spec::Spec::paper();
//! let mut ctl = quadctl_reference::reference_controller(&spec)?;
//! // At rest on the ground, asked to climb to 2 m: more thrust than the 5 kg weight.
//! let cmd = ctl.step(&Measurement::default(), &[[0.0, 0.0, 2.0]]);
//! assert_eq!(cmd.status, CommandStatus::Ok);
//! assert!(cmd.thrust > spec.vehicle.mass * spec.vehicle.gravity);
//! # Ok::<(), quadctl_reference::ReferenceError>(())
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

mod degenerate;
mod error;
mod mpc;
mod params;
mod polish;
mod qp;
mod settings;

pub use error::ReferenceError;
pub use mpc::{ClarabelMpc, FullSolution, RowSolution};
pub use params::core_params;
pub use qp::{BoundKind, BoundRow};
pub use settings::ReferenceSettings;

use quadctl_spec::Spec;

/// The reference controller of `N` rotors: the runtime's core around two Clarabel MPCs.
pub type ReferenceController<const N: usize = 4> =
    quadctl_runtime::Core<ClarabelMpc, ClarabelMpc, f64, N>;

/// The reference controller of `spec` with the default [`ReferenceSettings`].
pub fn reference_controller(spec: &Spec) -> Result<ReferenceController, ReferenceError> {
    reference_controller_with(spec, &ReferenceSettings::default())
}

/// The reference controller of `spec` with explicit solver settings.
pub fn reference_controller_with(
    spec: &Spec,
    settings: &ReferenceSettings,
) -> Result<ReferenceController, ReferenceError> {
    reference_controller_of::<4>(spec, settings)
}

/// The reference controller of `spec`, a vehicle of `N` rotors (4, 6 or 8), with explicit
/// solver settings; a spec of another rotor count is [`ReferenceError::InvalidSpec`] at
/// `vehicle.rotor`.
pub fn reference_controller_of<const N: usize>(
    spec: &Spec,
    settings: &ReferenceSettings,
) -> Result<ReferenceController<N>, ReferenceError> {
    let params = spec
        .core_params_for::<N>()
        .ok_or_else(|| ReferenceError::InvalidSpec {
            field: "vehicle.rotor",
            reason: format!(
                "the spec has {} rotors, the controller asked for {N}",
                spec.vehicle.rotors.len()
            ),
        })?;
    let translation = ClarabelMpc::new(&spec.translation, spec.sample_time, settings)?;
    let rotation = ClarabelMpc::new(&spec.rotation, spec.sample_time, settings)?;
    Ok(quadctl_runtime::Core::new(params, translation, rotation))
}
