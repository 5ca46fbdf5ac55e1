//! The two traits every controller meets: [`Controller`] (the whole step) and [`MpcLaw`]
//! (one subsystem's MPC, generated or solved at run time), both in the controller's float type
//! `F` (`f64` by default).

use crate::real::Real;
use crate::types::{Command, Measurement, Preview, SolveStatus};

/// A complete multirotor controller: measurement and set-point preview in, commands for `N`
/// rotors out.
///
/// Implemented by generated controllers and by the Clarabel reference alike, so the
/// simulator and the comparison tests treat them the same.
pub trait Controller<F: Real = f64, const N: usize = 4> {
    /// Controller sample time Ts, s, as the design has it (in `f64` whatever `F` is).
    fn sample_time(&self) -> f64;
    /// Number of preview points after s_p(k) that the translational MPC uses (H_p).
    fn preview_len(&self) -> usize;
    /// One controller step at sample k. `preview` holds H_p + 1 points: `preview[0]` = s_p(k),
    /// `preview[i]` = s_p(k+i), i = 1..=H_p. Another length sets
    /// [`Command::preview_mismatch`](crate::Command::preview_mismatch) (a shorter slice is held
    /// at its last point, a longer one cut: the command is defined but not to be trusted).
    fn step(&mut self, measurement: &Measurement<F>, preview: &[[F; 3]]) -> Command<F, N> {
        self.step_with_yaw(measurement, preview, &[])
    }
    /// [`Self::step`] with a yaw set-point: `yaw[i]` = ψ_d(k+i), unwrapped (it may run past
    /// ±π). The attitude command takes ψ_c = ψ + wrap(ψ_d(k) − ψ), the yaw error wrapped to
    /// (−π, π], and the rotational MPC holds it over its horizon. An empty `yaw` is the paper's
    /// ψ_c = 0, bit for bit what [`Self::step`] gives.
    fn step_with_yaw(
        &mut self,
        measurement: &Measurement<F>,
        preview: &[[F; 3]],
        yaw: &[F],
    ) -> Command<F, N>;
    /// Back to the state after construction (u(k−1) = 0, observers at rest).
    fn reset(&mut self);
}

/// One subsystem's MPC: given x(k) = (z, ż), u(k−1) and the set-point, the first move Δu(k|k).
pub trait MpcLaw<F: Real = f64> {
    /// Prediction horizon H_p.
    fn horizon(&self) -> usize;
    /// Solve for Δu(k|k). `x` = (z, ż) ∈ R⁶, `u_prev` = u_mpc(k−1).
    fn solve(
        &mut self,
        x: &[F; 6],
        u_prev: &[F; 3],
        preview: Preview<'_, F>,
    ) -> ([F; 3], SolveStatus);
    /// Forget warm-start data.
    fn reset(&mut self);
}
