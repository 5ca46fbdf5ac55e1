//! Control allocation: (T, M) to rotor speed commands, through the inverse of G (docs/model.md,
//! "Rotor allocation", eqs. 9, 12), or for more than four rotors its least-norm right inverse
//! G⁺ = Gᵀ(GGᵀ)⁻¹ with the yaw shed first at saturation ([`Allocator::allocate`]).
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
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Allocation<F = f64, const N: usize = 4> {
    /// Rotor speed commands ω_i,cmd = √(max(f_i, 0)/b), limited to `rotor_speed_max`, rad/s.
    pub w_cmd: [F; N],
    /// The rotor forces f_i the inverse of G (or G⁺) asks for, before any shedding or
    /// clipping, N.
    pub forces: [F; N],
    /// Bit i set when rotor i+1's requested force was outside what it can give: f_i < 0 (to
    /// 0), the speed above the limit (to the limit), or a force that was not a number (to 0).
    pub saturated: u8,
}

/// The allocation of one vehicle: its [`Mixer`] (G and G⁻¹, computed at design time) and the
/// rotor speed limit. Building one borrows the mixer; it derives nothing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Allocator<'a, F = f64, const N: usize = 4> {
    /// G and its inverse.
    mixer: &'a Mixer<F, N>,
    /// The rotor speed limit.
    w_max: F,
}

impl<F: Real, const N: usize> Default for Allocation<F, N> {
    fn default() -> Self {
        Allocation {
            w_cmd: [F::ZERO; N],
            forces: [F::ZERO; N],
            saturated: 0,
        }
    }
}

impl<'a, F: Real, const N: usize> Allocator<'a, F, N> {
    /// The allocation of `vehicle` (non-finite entries stay non-finite and are caught where
    /// used).
    pub fn new(vehicle: &'a VehicleParams<F, N>) -> Self {
        Allocator {
            mixer: &vehicle.mixer,
            w_max: vehicle.rotor_speed_max,
        }
    }

    /// The rotor forces f1..fN that produce thrust `thrust` and body moment `moment` (unclipped).
    #[inline]
    pub fn rotor_forces(&self, thrust: F, moment: &[F; 3]) -> [F; N] {
        self.mixer.forces(thrust, moment)
    }

    /// Rotor speed commands for (T, M), with the speed limit applied and clipping reported.
    ///
    /// Four rotors: each force clipped to [0, b_i·ω_max²] (the paper's). More: the yaw moment
    /// first scaled down by the largest s in [0, 1] that keeps every rotor within its range
    /// (thrust, roll and pitch kept as asked; docs/model.md, "Rotor allocation"), then the
    /// same clip.
    #[inline]
    pub fn allocate(&self, thrust: F, moment: &[F; 3]) -> Allocation<F, N> {
        let requested = self.rotor_forces(thrust, moment);
        let forces = if N > 4 {
            self.shed_yaw(&requested, moment[2])
        } else {
            requested
        };
        let w_max = self.w_max;
        let limit = w_max.max(F::ZERO);
        // f/b as f·(1/b) (b = 0 still gives ∞ or NaN). The rotors lane by lane and with
        // selects, not branches, so that the compiler can take two square roots at once.
        let mut speed = [F::ZERO; N];
        for ((s, &f), &inv_b) in speed
            .iter_mut()
            .zip(forces.iter())
            .zip(self.mixer.inv_lift.iter())
        {
            *s = (f.max(F::ZERO) * inv_b).sqrt();
        }
        let mut w_cmd = [F::ZERO; N];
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
            // i < 8: `Mixer::from_rotors` builds no mixer of more rotors.
            let bit = u8::from(bad | over | (f < F::ZERO));
            saturated |= bit
                .checked_shl(u32::try_from(i).unwrap_or(u32::MAX))
                .unwrap_or(0);
        }
        if N > 4 {
            saturated |= self.outside(&requested);
        }
        Allocation {
            w_cmd,
            forces: requested,
            saturated,
        }
    }

    /// The rotor forces of more than four rotors with the yaw moment shed first: f = a + s·c
    /// with c = G⁺·(0, 0, 0, Mz) the yaw's share, a = f_req − c the rest (thrust, roll, pitch)
    /// and s the largest in [0, 1] for which no rotor with c_i > 0 rises above b_i·ω_max² and
    /// none with c_i < 0 falls below 0. `requested` itself when it is within the limits.
    fn shed_yaw(&self, requested: &[F; N], mz: F) -> [F; N] {
        let zero = F::ZERO;
        let yaw = self.mixer.forces(zero, &[zero, zero, mz]);
        let limit = self.w_max.max(zero);
        let top2 = limit * limit;
        let mut scale = F::ONE;
        for ((&f, &c), &inv_b) in requested.iter().zip(&yaw).zip(&self.mixer.inv_lift) {
            let a = f - c;
            let top = top2 / inv_b;
            // The largest s with a + s·c on the limited side of the range; 1 when c = 0. A
            // NaN bound is ignored by min (NaN forces are clipped to 0 below).
            let bound = if c > zero {
                (top - a) / c
            } else if c < zero {
                a / (zero - c)
            } else {
                F::ONE
            };
            scale = scale.min(bound.max(zero));
        }
        if scale >= F::ONE {
            return *requested;
        }
        let mut out = *requested;
        for ((o, &f), &c) in out.iter_mut().zip(requested).zip(&yaw) {
            *o = (f - c) + scale * c;
        }
        out
    }

    /// Bit i set when rotor i's requested force is outside [0, b_i·ω_max²] or not a number.
    fn outside(&self, requested: &[F; N]) -> u8 {
        let zero = F::ZERO;
        let w_max = self.w_max;
        let mut bits = 0u8;
        for (i, (&f, &inv_b)) in requested.iter().zip(&self.mixer.inv_lift).enumerate() {
            let s = (f.max(zero) * inv_b).sqrt();
            let out = f.is_nan() | s.is_nan() | (s > w_max) | (f < zero);
            let bit = u8::from(out);
            bits |= bit
                .checked_shl(u32::try_from(i).unwrap_or(u32::MAX))
                .unwrap_or(0);
        }
        bits
    }

    /// The forward map G: rotor speeds to (T, M), as the plant applies it.
    #[inline]
    pub fn wrench(&self, w: &[F; N]) -> (F, [F; 3]) {
        self.mixer.wrench(&w.map(|wi| wi * wi))
    }
}

/// The rotor forces f1..fN that produce thrust `thrust` and body moment `moment` (unclipped).
pub fn rotor_forces<F: Real, const N: usize>(
    vehicle: &VehicleParams<F, N>,
    thrust: F,
    moment: &[F; 3],
) -> [F; N] {
    Allocator::new(vehicle).rotor_forces(thrust, moment)
}

/// Rotor speed commands for (T, M), with the speed limit applied and clipping reported.
pub fn allocate<F: Real, const N: usize>(
    vehicle: &VehicleParams<F, N>,
    thrust: F,
    moment: &[F; 3],
) -> Allocation<F, N> {
    Allocator::new(vehicle).allocate(thrust, moment)
}

/// The forward map G: rotor speeds to (T, M), as the plant applies it.
pub fn wrench<F: Real, const N: usize>(vehicle: &VehicleParams<F, N>, w: &[F; N]) -> (F, [F; 3]) {
    Allocator::new(vehicle).wrench(w)
}
