//! Control allocation: (T, M) to rotor speed commands, through the inverse of G (docs/model.md,
//! "Rotor allocation", eqs. 9, 12).
//!
//! G maps squared rotor speeds to the wrench: T = b·Σω_i², Mx = L·b·(ω4² − ω2²),
//! My = L·b·(ω1² − ω3²), Mz = d·(−ω1² + ω2² − ω3² + ω4²). Its inverse per rotor (f_i = b·ω_i²):
//! f1 = T/4 + My/(2L) − b·Mz/(4d), f2 = T/4 − Mx/(2L) + b·Mz/(4d),
//! f3 = T/4 − My/(2L) − b·Mz/(4d), f4 = T/4 + Mx/(2L) + b·Mz/(4d).

use crate::params::VehicleParams;
use crate::real::Real;

/// The outcome of one allocation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Allocation<F = f64> {
    /// Rotor speed commands ω_i,cmd = √(max(f_i, 0)/b), limited to `rotor_speed_max`, rad/s.
    pub w_cmd: [F; 4],
    /// The rotor forces f_i the inverse of G asks for, before any clipping, N.
    pub forces: [F; 4],
    /// Bit i set when rotor i+1 was clipped: f_i < 0 (to 0), the speed above the limit
    /// (to the limit), or a force that was not a number (to 0).
    pub saturated: u8,
}

/// The allocation with the divisions done once: the constants of G⁻¹ and G for one vehicle.
///
/// A [`crate::Core`] builds one before its first step, so the step does no division here
/// (divisions are the slowest arithmetic the step has).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Allocator<F = f64> {
    /// 1/(2L).
    half_arm_inv: F,
    /// b/(4d).
    yaw: F,
    /// 1/b.
    inv_b: F,
    /// b.
    lift: F,
    /// L·b.
    arm_lift: F,
    /// d.
    drag: F,
    /// The rotor speed limit.
    w_max: F,
}

impl<F: Real> Allocator<F> {
    /// The constants of `vehicle` (non-finite ones stay non-finite and are caught where used).
    pub fn new(vehicle: &VehicleParams<F>) -> Self {
        Allocator {
            half_arm_inv: F::from_f64(0.5) / vehicle.arm_length,
            yaw: vehicle.lift_coefficient / (F::from_f64(4.0) * vehicle.drag_coefficient),
            inv_b: F::ONE / vehicle.lift_coefficient,
            lift: vehicle.lift_coefficient,
            arm_lift: vehicle.arm_length * vehicle.lift_coefficient,
            drag: vehicle.drag_coefficient,
            w_max: vehicle.rotor_speed_max,
        }
    }

    /// The rotor forces f1..f4 that produce thrust `thrust` and body moment `moment` (unclipped).
    #[inline]
    pub fn rotor_forces(&self, thrust: F, moment: &[F; 3]) -> [F; 4] {
        let quarter = thrust * F::from_f64(0.25);
        let mx = moment[0] * self.half_arm_inv;
        let my = moment[1] * self.half_arm_inv;
        let mz = moment[2] * self.yaw;
        [
            quarter + my - mz,
            quarter - mx + mz,
            quarter - my - mz,
            quarter + mx + mz,
        ]
    }

    /// Rotor speed commands for (T, M), with the speed limit applied and clipping reported.
    #[inline]
    pub fn allocate(&self, thrust: F, moment: &[F; 3]) -> Allocation<F> {
        let forces = self.rotor_forces(thrust, moment);
        let w_max = self.w_max;
        let limit = w_max.max(F::ZERO);
        // f/b as f·(1/b) (b = 0 still gives ∞ or NaN). The four rotors lane by lane and with
        // selects, not branches, so that the compiler can take two square roots at once.
        let mut speed = [F::ZERO; 4];
        for (s, &f) in speed.iter_mut().zip(forces.iter()) {
            *s = (f.max(F::ZERO) * self.inv_b).sqrt();
        }
        let mut w_cmd = [F::ZERO; 4];
        let mut saturated = 0u8;
        for (i, ((w, &s), &f)) in w_cmd.iter_mut().zip(&speed).zip(&forces).enumerate() {
            // A force or speed that is not a number (bad f or b) is commanded as 0; an infinite
            // one goes to the limit. Both are reported clipped, as is a negative force.
            let bad = f.is_nan() | s.is_nan();
            let over = s > w_max;
            *w = if bad {
                F::ZERO
            } else if over {
                limit
            } else {
                s
            };
            saturated |= u8::from(bad | over | (f < F::ZERO)) << i;
        }
        Allocation {
            w_cmd,
            forces,
            saturated,
        }
    }

    /// The forward map G: rotor speeds to (T, M), as the plant applies it.
    #[inline]
    pub fn wrench(&self, w: &[F; 4]) -> (F, [F; 3]) {
        let s = w.map(|wi| wi * wi);
        let thrust = self.lift * (s[0] + s[1] + s[2] + s[3]);
        let moment = [
            self.arm_lift * (s[3] - s[1]),
            self.arm_lift * (s[0] - s[2]),
            self.drag * (-s[0] + s[1] - s[2] + s[3]),
        ];
        (thrust, moment)
    }
}

/// The rotor forces f1..f4 that produce thrust `thrust` and body moment `moment` (unclipped).
pub fn rotor_forces<F: Real>(vehicle: &VehicleParams<F>, thrust: F, moment: &[F; 3]) -> [F; 4] {
    Allocator::new(vehicle).rotor_forces(thrust, moment)
}

/// Rotor speed commands for (T, M), with the speed limit applied and clipping reported.
pub fn allocate<F: Real>(vehicle: &VehicleParams<F>, thrust: F, moment: &[F; 3]) -> Allocation<F> {
    Allocator::new(vehicle).allocate(thrust, moment)
}

/// The forward map G: rotor speeds to (T, M), as the plant applies it.
pub fn wrench<F: Real>(vehicle: &VehicleParams<F>, w: &[F; 4]) -> (F, [F; 3]) {
    Allocator::new(vehicle).wrench(w)
}
