//! Control allocation: (T, M) to rotor speed commands, through the inverse of G (docs/model.md,
//! "Rotor allocation", eqs. 9, 12).
//!
//! G maps squared rotor speeds to the wrench (T, Mx, My, Mz); the vehicle's [`Mixer`] holds it
//! and its inverse as rotor forces, both computed when the spec was designed. For the paper's
//! "plus" vehicle G = [[b, b, b, b], [0, −Lb, 0, Lb], [Lb, 0, −Lb, 0], [−d, d, −d, d]] and the
//! inverse per rotor (f_i = b·ω_i²) is f1 = T/4 + My/(2L) − b·Mz/(4d),
//! f2 = T/4 − Mx/(2L) + b·Mz/(4d), f3 = T/4 − My/(2L) − b·Mz/(4d), f4 = T/4 + Mx/(2L) + b·Mz/(4d).

use crate::mixer::Mixer;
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

/// The allocation of one vehicle: its [`Mixer`] (G and G⁻¹, computed at design time) and the
/// rotor speed limit. Building one borrows the mixer; it derives nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Allocator<'a, F = f64> {
    /// G and its inverse.
    mixer: &'a Mixer<F>,
    /// The rotor speed limit.
    w_max: F,
}

impl<'a, F: Real> Allocator<'a, F> {
    /// The allocation of `vehicle` (non-finite entries stay non-finite and are caught where
    /// used).
    pub fn new(vehicle: &'a VehicleParams<F>) -> Self {
        Allocator {
            mixer: &vehicle.mixer,
            w_max: vehicle.rotor_speed_max,
        }
    }

    /// The rotor forces f1..f4 that produce thrust `thrust` and body moment `moment` (unclipped).
    #[inline]
    pub fn rotor_forces(&self, thrust: F, moment: &[F; 3]) -> [F; 4] {
        self.mixer.forces(thrust, moment)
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
        for ((s, &f), &inv_b) in speed
            .iter_mut()
            .zip(forces.iter())
            .zip(self.mixer.inv_lift.iter())
        {
            *s = (f.max(F::ZERO) * inv_b).sqrt();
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
        self.mixer.wrench(&w.map(|wi| wi * wi))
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
