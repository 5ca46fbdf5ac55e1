//! Sliding-mode disturbance observers (SMDO, STSMDO, ASTSMDO; docs/model.md,
//! "Disturbance observers"), three independent axes of a double integrator z̈ = u + d per
//! subsystem.
//!
//! Per axis the observer state is x̂ = (ẑ, ẑ̇), the integral term d̂ (super-twisting kinds) and the
//! adaptive gain α1 (ASTSMDO). With e_o = x − x̂ the sliding variable is σ = e_pos + e_vel and
//! x̂̇ = A_c·x̂ + B_c·(u + w), where the injection w is
//! - SMDO: w = α·sgn σ, and d̂ = w;
//! - STSMDO: w = d̂ + α1·|σ|^½·sgn σ, d̂̇ = α2·sgn σ;
//! - ASTSMDO: STSMDO with α̇1 = κ1·sgn(|σ| − μ) if α1 > α_m, else κ2; α2 = λ·α1.
//!
//! # Timing: one sample interval per call pair
//! The Core calls [`Observer::estimate`] with the measurement x_k, compensates with the d̂_k it
//! returns, then calls [`Observer::propagate`] with the input u_k it applied. `propagate` only
//! records u_k (held over [t_k, t_k+1), zero-order hold). The integration of the interval
//! [t_k, t_k+1] runs at the start of the next `estimate(x_k+1)`, when both of its end
//! measurements are known. That is what lets the semi-implicit scheme evaluate the injection at
//! the implicit (end-of-step) σ from a real measurement, and lets substeps see a measurement
//! between samples. For explicit Euler with one substep it is exactly the usual recursion
//! x̂_k+1 = x̂_k + Ts·f(x̂_k, σ_k, u_k), only computed one call later.
//!
//! # Substeps and the measurement between samples
//! With n = `substeps` the interval is integrated in n steps of h = Ts/n. The measurement at
//! t_k + j·h is the cubic Hermite interpolant of (z_k, ż_k) and (z_k+1, ż_k+1) (position from the
//! cubic, velocity from its derivative): exact at both samples, and exact in between whenever the
//! true acceleration is constant over the interval (a zero-order-held input plus a constant
//! disturbance). n is clamped to 1..=[`MAX_SUBSTEPS`].
//!
//! # Discretisations
//! - [`Discretization::Euler`]: per substep, σ_j from the measurement at the substep's start;
//!   ẑ += h·ẑ̇, ẑ̇ += h·(u + w(σ_j)), d̂ += h·α2·sgn σ_j, α1 += h·α̇1(σ_j).
//! - [`Discretization::SemiImplicit`]: per substep, the model part is advanced exactly
//!   (ẑ_f = ẑ + h·ẑ̇ + h²/2·(u + d̂), ẑ̇_f = ẑ̇ + h·(u + d̂)) and σ_f is its error against the
//!   measurement at the substep's end. An injection w held over the substep lowers σ by c·w,
//!   c = h + h²/2, so the implicit σ⁺ = σ_f − c·w. The injection is evaluated at σ⁺ itself,
//!   with the integral increment h·α2·s⁺ inside the same step (Brogliato, Polyakov, Efimov, IEEE
//!   TAC 2020), s⁺ ∈ Sgn(σ⁺) set-valued:
//!   σ⁺ = σ_f − a·|σ⁺|^½·s⁺ − b·s⁺, a = c·α1, b = c·h·α2.
//!   If |σ_f| ≤ b: σ⁺ = 0 and s⁺ = σ_f/b ∈ [−1, 1] (σ lands on 0 instead of crossing it).
//!   Otherwise s⁺ = sgn σ_f and r = |σ⁺|^½ solves r² + a·r + b − |σ_f| = 0,
//!   r = 2q/(a + √(a² + 4q)), q = |σ_f| − b (the cancellation-free root).
//!   Then w = α1·r·s⁺ + h·α2·s⁺, d̂ += h·α2·s⁺, x̂ = x̂_f + (h²/2, h)·w, α1 adapts on σ⁺.
//!   SMDO the same way with a = 0, b = c·α (implicit first-order sliding mode, Acary–Brogliato):
//!   w = α·s⁺, which is continuous once σ⁺ = 0 is reached.
//!
//! # What `estimate` returns
//! - STSMDO/ASTSMDO: d̂_k = the integral term after the interval.
//! - SMDO: d̂_k = the mean of α·s over the n substep ends of the interval (Euler: s = sgn σ there,
//!   the last one being σ_k; semi-implicit: the implicit s⁺). With one substep this is the
//!   paper's α·sgn σ_k; with several it does not alias the substep-rate switching (sampling
//!   α·sgn σ only at t_k biased the mean by up to 4 m/s² in a test with 10 substeps).
//!
//! # Bounds and guards
//! - |d̂| ≤ `d_hat_max` per axis, for the integral state and for the returned estimate.
//! - ASTSMDO: the decreasing branch (α1 > α_m) stops at α_m (the discrete version of the
//!   continuous law, which cannot take α1 below α_m), so α1 ≥ α_m once it has exceeded α_m
//!   (at once from the default α1(0) = α_m); α1 ≤ `alpha1_max` always, α1(0) = `alpha1_init`.
//! - The first `estimate` after construction or [`Observer::reset`] starts x̂ at the measurement
//!   (σ = 0, d̂ = 0). A measurement that is not finite changes nothing and returns the last d̂;
//!   a non-finite input is recorded as 0. An axis whose state stops being finite (only possible
//!   with non-finite parameters) restarts at the measurement.
//! - Kind `None`: nothing runs, d̂ = 0, all diagnostics 0.
//!
//! # Error form
//! The state kept per axis is the output error e_o = x_k − x̂_k against the last measurement,
//! not x̂ itself, and an interval is integrated on ε = x_k − x̂ with the measurement's own
//! displacement over the interval (Δz, Δż, from the interpolant's offset form) added at the end:
//! σ = (Δz + ε_z) + (Δż + ε_ż), ε_z −= h·ẑ̇ with ẑ̇ = ż_k − ε_ż, ε_ż −= h·(u + w), and
//! e_o = (z_k+1 − z_k, ż_k+1 − ż_k) + ε. Each rounding is then relative to |e_o| or to a
//! step's increment, not to |x̂|: with x̂ itself, an f32 estimate of a position of 5 m rounds at
//! 2.4e-7 m each sample, larger than the super-twisting observers' |σ| in a smooth flight.
//! In f32 the ASTSMDO gain is a compensated sum for the same reason (see `adapt` and
//! [`Real::COMPENSATED_SUMS`]).

use crate::linalg::{all_finite, clamp_abs, finite_or_zero, finite_zero, sgn};
use crate::params::{Discretization, ObserverKind, ObserverParams};
use crate::real::Real;

/// `$body` once per axis with `$i` the constant 0, 1, then 2: the lanes unrolled, so every
/// index is a constant the compiler checks against the arrays' length (none can fail).
macro_rules! per_axis {
    ($i:ident => $body:block) => {{
        {
            #[allow(non_upper_case_globals)]
            const $i: usize = 0;
            $body
        }
        {
            #[allow(non_upper_case_globals)]
            const $i: usize = 1;
            $body
        }
        {
            #[allow(non_upper_case_globals)]
            const $i: usize = 2;
            $body
        }
    }};
}

/// Upper limit on the integration substeps per sample (bounds the work of one step).
pub const MAX_SUBSTEPS: u32 = 1000;

/// One axis' state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Axis<F = f64> {
    /// z − ẑ at the last measurement.
    e_pos: F,
    /// ż − ẑ̇ at the last measurement.
    e_vel: F,
    /// The super-twisting integral term.
    d_int: F,
    /// The adaptive gain α1 (ASTSMDO).
    alpha1: F,
    /// What rounding dropped from α1's running sum: α1 is the unevaluated `alpha1 + alpha1_c`.
    alpha1_c: F,
    /// σ at the last sample.
    sigma: F,
    /// d̂ returned at the last sample.
    d_hat: F,
}

/// The three axes' states, lane-wise (one array per field), so that the per-sample kernel
/// loads two axes with one vector load; the general loop works on one [`Axis`] at a time.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Lanes<F = f64> {
    e_pos: [F; 3],
    e_vel: [F; 3],
    d_int: [F; 3],
    alpha1: [F; 3],
    alpha1_c: [F; 3],
    sigma: [F; 3],
    d_hat: [F; 3],
}

impl<F: Real> Lanes<F> {
    /// Every axis in the same state.
    const fn splat(a: Axis<F>) -> Self {
        Lanes {
            e_pos: [a.e_pos; 3],
            e_vel: [a.e_vel; 3],
            d_int: [a.d_int; 3],
            alpha1: [a.alpha1; 3],
            alpha1_c: [a.alpha1_c; 3],
            sigma: [a.sigma; 3],
            d_hat: [a.d_hat; 3],
        }
    }

    /// Axis `i` (0..3).
    fn get(&self, i: usize) -> Axis<F> {
        debug_assert!(i < 3, "axis {i} of 3");
        // Callers pass a constant axis: the `get`s fold away; NaN stands for "no such axis".
        let at = |lane: &[F; 3]| lane.get(i).copied().unwrap_or(F::NAN);
        Axis {
            e_pos: at(&self.e_pos),
            e_vel: at(&self.e_vel),
            d_int: at(&self.d_int),
            alpha1: at(&self.alpha1),
            alpha1_c: at(&self.alpha1_c),
            sigma: at(&self.sigma),
            d_hat: at(&self.d_hat),
        }
    }

    /// Set axis `i` (0..3).
    fn set(&mut self, i: usize, a: Axis<F>) {
        debug_assert!(i < 3, "axis {i} of 3");
        let put = |lane: &mut [F; 3], v: F| {
            if let Some(slot) = lane.get_mut(i) {
                *slot = v;
            }
        };
        put(&mut self.e_pos, a.e_pos);
        put(&mut self.e_vel, a.e_vel);
        put(&mut self.d_int, a.d_int);
        put(&mut self.alpha1, a.alpha1);
        put(&mut self.alpha1_c, a.alpha1_c);
        put(&mut self.sigma, a.sigma);
        put(&mut self.d_hat, a.d_hat);
    }
}

/// The gains one substep uses.
#[derive(Clone, Copy)]
struct Gains<F = f64> {
    /// SMDO α, or the super-twisting α1.
    alpha1: F,
    /// The super-twisting α2 (0 for SMDO).
    alpha2: F,
}

/// A three-axis disturbance observer for one subsystem (translation or rotation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Observer<F = f64> {
    params: ObserverParams<F>,
    sample_time: F,
    axes: Lanes<F>,
    /// The input held over the current interval.
    u: [F; 3],
    /// The measurement (z, ż) at the last `estimate`.
    x_prev: [F; 6],
    /// Whether x̂ has been started at a measurement.
    started: bool,
}

impl<F: Real> Observer<F> {
    /// An observer at rest (started at the first measurement it sees).
    pub const fn new(params: &ObserverParams<F>, sample_time: F) -> Self {
        Observer {
            params: *params,
            sample_time,
            axes: Lanes::splat(Axis::REST),
            u: [F::ZERO; 3],
            x_prev: [F::ZERO; 6],
            started: false,
        }
    }

    /// Back to rest: the next `estimate` restarts x̂ at the measurement, d̂ = 0, α1 = α1(0).
    pub fn reset(&mut self) {
        *self = Observer::new(&self.params, self.sample_time);
    }

    /// Switch the kind and reset.
    pub fn set_kind(&mut self, kind: ObserverKind) {
        self.params.kind = kind;
        self.reset();
    }

    /// The kind that runs.
    pub fn kind(&self) -> ObserverKind {
        self.params.kind
    }

    /// The settings it runs with.
    pub fn params(&self) -> &ObserverParams<F> {
        &self.params
    }

    /// Take the measurement x_k = (z, ż): integrate the interval since the previous one (see the
    /// module docs), compute σ_k, adapt the gains, and return d̂_k for compensation.
    pub fn estimate(&mut self, x_meas: &[F; 6]) -> [F; 3] {
        if !all_finite(x_meas) {
            return self.d_hat();
        }
        self.estimate_finite(x_meas)
    }

    /// [`Observer::estimate`] for a measurement the caller has checked to be finite (the Core
    /// has, with its bounds on every measured quantity): the same, without checking again.
    pub(crate) fn estimate_finite(&mut self, x_meas: &[F; 6]) -> [F; 3] {
        if self.params.kind == ObserverKind::None {
            return [F::ZERO; 3];
        }
        if !self.started {
            self.start(x_meas);
            return self.d_hat();
        }
        let n = self.params.substeps.clamp(1, MAX_SUBSTEPS);
        // The paper's setting (explicit Euler, one substep) gets one loop per kind, with the
        // kind a constant inside it; everything else takes the general substep loop.
        let single = n == 1 && self.params.discretization == Discretization::Euler;
        match (single, self.params.kind) {
            (true, ObserverKind::Smdo) => self.euler_lanes(ObserverKind::Smdo, x_meas),
            (true, ObserverKind::Stsmdo) => self.euler_lanes(ObserverKind::Stsmdo, x_meas),
            (true, ObserverKind::Astsmdo) => self.euler_lanes(ObserverKind::Astsmdo, x_meas),
            _ => self.each_axis(x_meas, |a, p, e, u| a.substeps(p, e, u, n)),
        }
        self.x_prev = *x_meas;
        self.d_hat()
    }

    /// Run `interval` on each axis over the interval since the last measurement; an axis whose
    /// state stops being finite restarts at the measurement.
    #[inline(always)]
    fn each_axis(
        &mut self,
        x_meas: &[F; 6],
        interval: impl Fn(&mut Axis<F>, &ObserverParams<F>, &Ends<F>, F),
    ) {
        let params = &self.params;
        let ts = self.sample_time;
        let (z0, v0) = split(&self.x_prev);
        let (z1, v1) = split(x_meas);
        per_axis!(i => {
            let (z0, v0, z1, v1) = (z0[i], v0[i], z1[i], v1[i]);
            let ends = Ends { z0, v0, z1, v1, ts };
            let mut axis = self.axes.get(i);
            interval(&mut axis, params, &ends, self.u[i]);
            if !all_finite(&[axis.e_pos, axis.e_vel, axis.d_int, axis.alpha1]) {
                axis = Axis::started(params);
            }
            self.axes.set(i, axis);
        });
    }

    /// Explicit Euler with one substep (the paper's setting, every sample) on the three axes at
    /// once: the general loop's arithmetic for n = 1 (at τ = 0 the interpolant's offset is 0,
    /// so σ = e_pos + e_vel up to the sign of a zero; h = Ts; the SMDO sum over the earlier
    /// substep ends is empty), per axis the same operations in the same order, so the same
    /// bits (a unit test holds it to
    /// [`Axis::substeps`]). It is laid out phase by phase over the lanes, with the kind a
    /// constant and no branch per axis, so that the compiler runs two axes per SSE2
    /// instruction (the square roots too, with the `std` feature).
    #[inline(always)]
    fn euler_lanes(&mut self, kind: ObserverKind, x_meas: &[F; 6]) {
        let p = &self.params;
        let h = self.sample_time;
        let (z0, v0) = split(&self.x_prev);
        let (z1, v1) = split(x_meas);
        let Lanes {
            mut e_pos,
            mut e_vel,
            mut d_int,
            mut alpha1,
            mut alpha1_c,
            sigma: _,
            d_hat: d_prev,
        } = self.axes;

        let mut sigma = [F::ZERO; 3];
        let mut s = [F::ZERO; 3];
        let mut root = [F::ZERO; 3];
        per_axis!(i => {
            sigma[i] = e_pos[i] + e_vel[i];
            s[i] = sgn(sigma[i]);
            root[i] = sigma[i].fabs().sqrt();
        });
        per_axis!(i => {
            let g = p.gains_of(kind, alpha1[i]);
            let w = match kind {
                ObserverKind::Smdo => g.alpha1 * s[i],
                _ => d_int[i] + g.alpha1 * root[i] * s[i],
            };
            let eps_z = e_pos[i] - h * (v0[i] - e_vel[i]);
            let eps_v = e_vel[i] - h * (self.u[i] + w);
            e_pos[i] = (z1[i] - z0[i]) + eps_z;
            e_vel[i] = (v1[i] - v0[i]) + eps_v;
            d_int[i] = clamp_abs(d_int[i] + h * g.alpha2 * s[i], p.d_hat_max);
            if kind == ObserverKind::Astsmdo {
                (alpha1[i], alpha1_c[i]) = adapt(p, (alpha1[i], alpha1_c[i]), sigma[i], h);
            }
        });
        let mut sigma_k = [F::ZERO; 3];
        let mut d_hat = [F::ZERO; 3];
        per_axis!(i => {
            sigma_k[i] = e_pos[i] + e_vel[i];
            d_hat[i] = match kind {
                // `finish` with one substep: (0 + α·sgn σ_k)/1, filtered, clamped.
                ObserverKind::Smdo => smdo_output(
                    p,
                    h,
                    d_prev[i],
                    (F::ZERO + p.smdo_alpha * sgn(sigma_k[i])) / F::ONE,
                ),
                _ => d_int[i],
            };
        });
        self.axes = Lanes {
            e_pos,
            e_vel,
            d_int,
            alpha1,
            alpha1_c,
            sigma: sigma_k,
            d_hat,
        };
        // x − x is +0 for a finite x and NaN otherwise, so one sum per axis and one test for
        // all three tell whether any axis must restart (a branch per value costs more).
        let mut bad = [F::ZERO; 3];
        per_axis!(i => {
            bad[i] = (finite_zero(e_pos[i]) + finite_zero(e_vel[i]))
                + (finite_zero(d_int[i]) + finite_zero(alpha1[i]));
        });
        if (bad[0] + bad[1]) + bad[2] != F::ZERO {
            per_axis!(i => {
                if bad[i] != F::ZERO {
                    self.axes.set(i, Axis::started(p));
                }
            });
        }
    }

    /// Record the input u_k actually applied (u_mpc − d̂) for the interval that follows.
    pub fn propagate(&mut self, u_applied: &[F; 3]) {
        self.u = finite_or_zero(*u_applied);
    }

    /// d̂ at the last sample, per axis.
    pub fn d_hat(&self) -> [F; 3] {
        self.axes.d_hat
    }

    /// σ at the last sample, per axis (semi-implicit: the implicit, end-of-step σ).
    pub fn sigma(&self) -> [F; 3] {
        self.axes.sigma
    }

    /// The gain α1 per axis: SMDO α, STSMDO α1, ASTSMDO the adapted α1; 0 for `None`.
    pub fn alpha1(&self) -> [F; 3] {
        // The kind once, not per axis: this runs in every step's diagnostics.
        match self.params.kind {
            ObserverKind::Astsmdo => self.axes.alpha1,
            kind => [self.params.gains_of(kind, F::ZERO).alpha1; 3],
        }
    }

    /// The gain α2 per axis: STSMDO α2, ASTSMDO λ·α1; 0 for SMDO and `None`.
    pub fn alpha2(&self) -> [F; 3] {
        match self.params.kind {
            ObserverKind::Astsmdo => self.axes.alpha1.map(|a| self.params.lambda * a),
            kind => [self.params.gains_of(kind, F::ZERO).alpha2; 3],
        }
    }

    /// Follow whole turns of position `axis` (an angle): when `z` is a whole number of turns
    /// 2π·k away from the last measurement (it was reduced to a turn), the last measurement is
    /// moved by the same 2π·k, so the interval to `z` sees the motion, not the turns.
    pub(crate) fn follow_turns(&mut self, axis: usize, z: F) {
        let (pi, tau) = (
            F::from_f64(core::f64::consts::PI),
            F::from_f64(core::f64::consts::TAU),
        );
        if let Some(last) = self.x_prev.get_mut(axis) {
            let step = z - *last;
            if self.started && step.fabs() > pi {
                *last += tau * (step / tau).round();
            }
        }
    }

    /// The estimated state x̂ = (ẑ, ẑ̇) at the last sample (the last measurement less e_o).
    pub fn state(&self) -> [F; 6] {
        let Lanes { e_pos, e_vel, .. } = self.axes;
        let x = &self.x_prev;
        [
            x[0] - e_pos[0],
            x[1] - e_pos[1],
            x[2] - e_pos[2],
            x[3] - e_vel[0],
            x[4] - e_vel[1],
            x[5] - e_vel[2],
        ]
    }

    fn start(&mut self, x: &[F; 6]) {
        self.axes = Lanes::splat(Axis::started(&self.params));
        self.x_prev = *x;
        self.started = true;
    }
}

/// (z, ż) of a stacked state.
fn split<F: Real>(x: &[F; 6]) -> ([F; 3], [F; 3]) {
    ([x[0], x[1], x[2]], [x[3], x[4], x[5]])
}

impl<F: Real> ObserverParams<F> {
    /// The gains in force for a given adaptive α1.
    fn gains(&self, alpha1: F) -> Gains<F> {
        self.gains_of(self.kind, alpha1)
    }

    /// The gains of observer `kind` (inlined, so a constant `kind` leaves no branch).
    #[inline(always)]
    fn gains_of(&self, kind: ObserverKind, alpha1: F) -> Gains<F> {
        match kind {
            ObserverKind::None => Gains {
                alpha1: F::ZERO,
                alpha2: F::ZERO,
            },
            ObserverKind::Smdo => Gains {
                alpha1: self.smdo_alpha,
                alpha2: F::ZERO,
            },
            ObserverKind::Stsmdo => Gains {
                alpha1: self.stsmdo_alpha1,
                alpha2: self.stsmdo_alpha2,
            },
            ObserverKind::Astsmdo => Gains {
                alpha1,
                alpha2: self.lambda * alpha1,
            },
        }
    }
}

/// The two measurements that bound one sample interval.
struct Ends<F = f64> {
    z0: F,
    v0: F,
    z1: F,
    v1: F,
    ts: F,
}

impl<F: Real> Ends<F> {
    /// The cubic Hermite interpolant (position, velocity) at t_k + τ·Ts, τ ∈ [0, 1], less
    /// (z_k, ż_k): the measurement's displacement since the interval's start, in the form
    /// that subtracts no large positions (h00 − 1 = −h01, d00 = −d01, d10 − 1 = 3τ² − 4τ).
    fn offset_at(&self, tau: F) -> (F, F) {
        let c = F::from_f64;
        let (two, three, four, six) = (c(2.0), c(3.0), c(4.0), c(6.0));
        let t2 = tau * tau;
        let t3 = t2 * tau;
        let (h10, h01, h11) = (t3 - two * t2 + tau, three * t2 - two * t3, t3 - t2);
        let (d10_less_one, d01, d11) = (
            three * t2 - four * tau,
            six * tau - six * t2,
            three * t2 - two * tau,
        );
        let dz = self.z1 - self.z0;
        let z = h01 * dz + (h10 * self.ts * self.v0 + h11 * self.ts * self.v1);
        // d/dt = (1/Ts)·d/dτ; the position term carries 1/Ts, the velocity terms not.
        let dz_dt = if self.ts > F::ZERO {
            d01 * dz / self.ts
        } else {
            F::ZERO
        };
        let v = dz_dt + (d10_less_one * self.v0 + d11 * self.v1);
        (z, v)
    }
}

impl<F: Real> Axis<F> {
    /// Before the first measurement.
    const REST: Axis<F> = Axis {
        e_pos: F::ZERO,
        e_vel: F::ZERO,
        d_int: F::ZERO,
        alpha1: F::ZERO,
        alpha1_c: F::ZERO,
        sigma: F::ZERO,
        d_hat: F::ZERO,
    };

    /// An axis started at the measurement (e_o = 0, σ = 0, d̂ = 0, α1 = α1(0) ≤ α1_max).
    fn started(params: &ObserverParams<F>) -> Self {
        Axis {
            e_pos: F::ZERO,
            e_vel: F::ZERO,
            d_int: F::ZERO,
            alpha1: params.alpha1_init.min(params.alpha1_max),
            alpha1_c: F::ZERO,
            sigma: F::ZERO,
            d_hat: F::ZERO,
        }
    }

    /// The general loop: `n` substeps of either discretisation.
    fn substeps(&mut self, params: &ObserverParams<F>, ends: &Ends<F>, u: F, n: u32) {
        let h = ends.ts / F::from_u32(n);
        let half = F::from_f64(0.5);
        // SMDO: the sum of α·s over the substep ends (see `d_hat` below).
        let mut smdo_sum = F::ZERO;
        // ε = x_k − x̂ over the interval (the module docs, "Error form").
        let (mut eps_z, mut eps_v) = (self.e_pos, self.e_vel);
        for j in 0..n {
            let g = params.gains(self.alpha1);
            let sigma_for_adaptation = match params.discretization {
                Discretization::Euler => {
                    let (dzm, dvm) = ends.offset_at(F::from_u32(j) / F::from_u32(n));
                    let sigma = (dzm + eps_z) + (dvm + eps_v);
                    if j > 0 {
                        smdo_sum += g.alpha1 * sgn(sigma);
                    }
                    let w = match params.kind {
                        ObserverKind::Smdo => g.alpha1 * sgn(sigma),
                        _ => self.d_int + g.alpha1 * sigma.fabs().sqrt() * sgn(sigma),
                    };
                    eps_z -= h * (ends.v0 - eps_v);
                    eps_v -= h * (u + w);
                    self.d_int =
                        clamp_abs(self.d_int + h * g.alpha2 * sgn(sigma), params.d_hat_max);
                    sigma
                }
                Discretization::SemiImplicit => {
                    let (dzm, dvm) = ends.offset_at(F::from_u32(j + 1) / F::from_u32(n));
                    let base = match params.kind {
                        ObserverKind::Smdo => F::ZERO,
                        _ => self.d_int,
                    };
                    let eps_zf = eps_z - h * (ends.v0 - eps_v) - half * h * h * (u + base);
                    let eps_vf = eps_v - h * (u + base);
                    let sigma_f = (dzm + eps_zf) + (dvm + eps_vf);
                    let c = h + half * h * h;
                    // SMDO: only the set-valued term, of size α (a = 0, b = c·α).
                    let (a, b, rate) = match params.kind {
                        ObserverKind::Smdo => (F::ZERO, c * g.alpha1, g.alpha1),
                        _ => (c * g.alpha1, c * h * g.alpha2, h * g.alpha2),
                    };
                    let (r, s) = implicit_sign(sigma_f, a, b);
                    let w = match params.kind {
                        ObserverKind::Smdo => g.alpha1 * s,
                        _ => g.alpha1 * r * s + rate * s,
                    };
                    smdo_sum += g.alpha1 * s;
                    eps_z = eps_zf - half * h * h * w;
                    eps_v = eps_vf - h * w;
                    if params.kind != ObserverKind::Smdo {
                        self.d_int = clamp_abs(self.d_int + rate * s, params.d_hat_max);
                    }
                    s * r * r
                }
            };
            if params.kind == ObserverKind::Astsmdo {
                (self.alpha1, self.alpha1_c) = adapt(
                    params,
                    (self.alpha1, self.alpha1_c),
                    sigma_for_adaptation,
                    h,
                );
            }
        }
        self.e_pos = (ends.z1 - ends.z0) + eps_z;
        self.e_vel = (ends.v1 - ends.v0) + eps_v;
        self.finish(params.kind, params, ends, smdo_sum, n);
    }

    /// σ_k at the interval's end and the returned d̂_k, from the SMDO sum over the substep ends.
    #[inline(always)]
    fn finish(
        &mut self,
        kind: ObserverKind,
        params: &ObserverParams<F>,
        ends: &Ends<F>,
        smdo_sum: F,
        n: u32,
    ) {
        self.sigma = self.e_pos + self.e_vel;
        // SMDO's d̂ = α·sgn σ is the mean of α·s over the n substep ends of the interval
        // (Euler: s = sgn σ there, the last one being σ_k; semi-implicit: the implicit s⁺), so
        // one substep gives the paper's α·sgn σ_k and several do not alias the substep chatter.
        let d = match (kind, params.discretization) {
            (ObserverKind::None, _) => F::ZERO,
            (ObserverKind::Smdo, Discretization::Euler) => {
                (smdo_sum + params.smdo_alpha * sgn(self.sigma)) / F::from_u32(n)
            }
            (ObserverKind::Smdo, Discretization::SemiImplicit) => smdo_sum / F::from_u32(n),
            // Already within ±d_hat_max: every update of d_int clamps it.
            _ => {
                self.d_hat = self.d_int;
                return;
            }
        };
        self.d_hat = smdo_output(params, ends.ts, self.d_hat, d);
    }
}

/// SMDO's returned d̂ from its raw α·sgn σ mean `d`: the equivalent output injection, low-passed
/// over `smdo_filter` seconds (backward Euler, so any filter constant is stable; 0 keeps the
/// paper's raw output), then limited to ±`d_hat_max`. `d_prev` is the last sample's d̂.
#[inline(always)]
fn smdo_output<F: Real>(params: &ObserverParams<F>, ts: F, d_prev: F, d: F) -> F {
    let d = if params.smdo_filter > F::ZERO {
        let k = ts / (params.smdo_filter + ts);
        d_prev + k * (d - d_prev)
    } else {
        d
    };
    clamp_abs(d, params.d_hat_max)
}

/// Solve σ⁺ = σ_f − a·|σ⁺|^½·s − b·s, s ∈ Sgn(σ⁺), a, b ≥ 0, for (r, s) = (|σ⁺|^½, s).
/// σ⁺ = 0 with s = σ_f/b when |σ_f| ≤ b (b > 0); otherwise s = sgn σ_f and r the positive root
/// of r² + a·r + b − |σ_f| = 0, in the form without cancellation.
fn implicit_sign<F: Real>(sigma_f: F, a: F, b: F) -> (F, F) {
    let mag = sigma_f.fabs();
    if b > F::ZERO && mag <= b {
        return (F::ZERO, sigma_f / b);
    }
    let q = mag - b.max(F::ZERO);
    let r = if q > F::ZERO {
        F::from_f64(2.0) * q / (a + (a * a + F::from_f64(4.0) * q).sqrt())
    } else {
        F::ZERO
    };
    (r, sgn(sigma_f))
}

/// One step h of the ASTSMDO gain law, with the floor at α_m and the bound α1_max, on α1 held
/// as the compensated sum (α1, c): the increment is selected, not branched on, so that the
/// lane-wise kernel runs the axes side by side.
///
/// Compensated because the floor test α1 > α_m is exact: with a plain running sum, steps of
/// ±h·κ that cancel leave α1 an ulp or two above α_m (in f32, 1 + 2⁻²² after going up and back
/// down), which takes the decreasing branch once more where the law takes the increasing one.
/// (α1, c) carries the sum of the rounded increments exactly, so it returns to α_m, and the
/// tests against α_m and α1_max are on α1 + c. With c = 0 a step gives the law as written
/// bit for bit (a test holds it to that form). Only where [`Real::COMPENSATED_SUMS`] says so
/// (f32); in f64, c stays 0 and the step is the law as written.
#[inline(always)]
fn adapt<F: Real>(params: &ObserverParams<F>, (alpha1, c): (F, F), sigma: F, h: F) -> (F, F) {
    let above = if F::COMPENSATED_SUMS {
        (alpha1 - params.alpha_m) + c > F::ZERO
    } else {
        alpha1 > params.alpha_m
    };
    let rate = if above {
        params.kappa1 * sgn(sigma.fabs() - params.mu)
    } else {
        params.kappa2
    };
    let (sum, err) = if F::COMPENSATED_SUMS {
        two_sum(alpha1, h * rate + c)
    } else {
        (alpha1 + h * rate, F::ZERO)
    };
    // The decreasing branch stops at α_m.
    let floored = above && (sum - params.alpha_m) + err <= F::ZERO;
    let next = if floored {
        (params.alpha_m, F::ZERO)
    } else {
        (sum, err)
    };
    if (next.0 - params.alpha1_max) + next.1 < F::ZERO {
        next
    } else {
        (params.alpha1_max, F::ZERO)
    }
}

/// a + b as (s, e), s = fl(a + b), e its rounding error: s + e = a + b exactly (Knuth's
/// TwoSum, for any magnitudes, with no overflow).
#[inline(always)]
fn two_sum<F: Real>(a: F, b: F) -> (F, F) {
    let s = a + b;
    let b_virtual = s - a;
    let a_virtual = s - b_virtual;
    (s, (a - a_virtual) + (b - b_virtual))
}

/// [`adapt`] as the law is written, with a branch: the oracle of its test.
#[cfg(test)]
fn adapt_as_written(params: &ObserverParams, alpha1: f64, sigma: f64, h: f64) -> f64 {
    let next = if alpha1 > params.alpha_m {
        (alpha1 + h * params.kappa1 * sgn(libm::fabs(sigma) - params.mu)).max(params.alpha_m)
    } else {
        alpha1 + h * params.kappa2
    };
    next.min(params.alpha1_max)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Table 2's gains for `kind`, explicit Euler with one substep; μ small enough that both
    /// ASTSMDO branches run and α1_max low enough that the cap binds.
    fn table2(kind: ObserverKind) -> ObserverParams {
        ObserverParams {
            kind,
            substeps: 1,
            discretization: Discretization::Euler,
            smdo_alpha: 5.0,
            stsmdo_alpha1: 2.0,
            stsmdo_alpha2: 2.0,
            kappa1: 5.0,
            kappa2: 5.0,
            alpha_m: 1.0,
            mu: 0.5,
            lambda: 1.0,
            alpha1_init: 1.0,
            alpha1_max: 3.0,
            d_hat_max: 50.0,
            smdo_filter: 0.0,
            input: crate::params::ObserverInput::Commanded,
        }
    }

    /// The lane-wise fast path that `estimate` takes for explicit Euler with one substep gives
    /// the general loop's numbers bit for bit, for every kind, with and without SMDO's filter,
    /// with μ small enough that both ASTSMDO branches run and a range of σ that makes α1 hit
    /// its bounds; and an axis driven non-finite restarts at the measurement as in the loop.
    #[test]
    fn lane_wise_fast_path_is_the_general_loop() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut rnd = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for kind in [
            ObserverKind::Smdo,
            ObserverKind::Stsmdo,
            ObserverKind::Astsmdo,
        ] {
            let mut params = table2(kind);
            for filter in [0.0, 0.05] {
                params.smdo_filter = filter;
                let ts = 0.01;
                let mut obs = Observer::new(&params, ts);
                let mut x: [f64; 6] = core::array::from_fn(|_| rnd());
                obs.estimate(&x);
                let mut axes: [Axis; 3] = core::array::from_fn(|i| obs.axes.get(i));
                for step in 0..600 {
                    let scale = if step % 100 < 50 { 0.05 } else { 3.0 };
                    let mut next: [f64; 6] = core::array::from_fn(|_| scale * rnd());
                    if step == 300 {
                        // σ of the y axis overflows on the next interval: that axis alone
                        // restarts (at step 301's measurement).
                        next[1] = f64::MAX;
                        next[4] = f64::MAX;
                    }
                    let u: [f64; 3] = core::array::from_fn(|_| 5.0 * rnd());
                    obs.propagate(&u);
                    let d = obs.estimate(&next);
                    for (i, axis) in axes.iter_mut().enumerate() {
                        let ends = Ends {
                            z0: x[i],
                            v0: x[i + 3],
                            z1: next[i],
                            v1: next[i + 3],
                            ts,
                        };
                        axis.substeps(&params, &ends, u[i], 1);
                        if !all_finite(&[axis.e_pos, axis.e_vel, axis.d_int, axis.alpha1]) {
                            *axis = Axis::started(&params);
                        }
                        let fast = obs.axes.get(i);
                        assert_eq!(
                            (
                                fast.e_pos.to_bits(),
                                fast.e_vel.to_bits(),
                                fast.d_int.to_bits()
                            ),
                            (
                                axis.e_pos.to_bits(),
                                axis.e_vel.to_bits(),
                                axis.d_int.to_bits()
                            ),
                            "{kind:?} filter {filter} step {step} axis {i}"
                        );
                        assert_eq!(
                            (
                                (fast.alpha1.to_bits(), fast.alpha1_c.to_bits()),
                                fast.sigma.to_bits(),
                                fast.d_hat.to_bits()
                            ),
                            (
                                (axis.alpha1.to_bits(), axis.alpha1_c.to_bits()),
                                axis.sigma.to_bits(),
                                axis.d_hat.to_bits()
                            ),
                            "{kind:?} filter {filter} step {step} axis {i}"
                        );
                        assert_eq!(d[i].to_bits(), axis.d_hat.to_bits());
                    }
                    if step == 301 && kind != ObserverKind::Smdo {
                        // √|σ| = ∞ there (SMDO's α·sgn σ stays finite and needs no restart).
                        let (y, x_hat) = (obs.axes.get(1), obs.state());
                        assert_eq!((x_hat[1], x_hat[4], y.d_int), (next[1], next[4], 0.0));
                        assert!(obs.axes.get(0).d_int != 0.0);
                    }
                    x = next;
                }
                if kind == ObserverKind::Astsmdo {
                    let a = obs.alpha1();
                    assert!(a.iter().all(|&a| (1.0..=3.0).contains(&a)), "{a:?}");
                }
            }
        }
    }

    /// [`adapt`] is the law as written: both branches, the floor, the cap, and NaN σ.
    #[test]
    fn branch_free_adaptation_is_the_law() {
        let params = table2(ObserverKind::Astsmdo);
        for alpha1 in [0.5, 1.0, 1.01, 2.0, 2.99, 3.0, 4.0] {
            for sigma in [-2.0, -0.5, -0.1, 0.0, 0.1, 0.5, 2.0, f64::NAN] {
                for h in [0.01, 1.0] {
                    let a = adapt_as_written(&params, alpha1, sigma, h);
                    let b = adapt(&params, (alpha1, 0.0), sigma, h).0;
                    assert_eq!(a.to_bits(), b.to_bits(), "α1 {alpha1} σ {sigma} h {h}");
                }
            }
        }
    }

    /// In f32, α1 taken n steps up from α_m and n steps back down lands on α_m exactly and
    /// takes the increasing branch next, for every n up to the cap; the plain running sum of
    /// the same increments misses α_m for some n (so the check is not vacuous).
    #[test]
    fn compensated_gain_returns_to_the_floor() {
        let mut params = table2(ObserverKind::Astsmdo);
        params.alpha1_max = 20.0;
        let p: ObserverParams<f32> = params.cast();
        let (h, up, down) = (0.01_f32, 1.0_f32, 0.0_f32);
        let step = h * p.kappa1;
        let mut plain_missed = false;
        for n in 1..=(19.0 / 0.05) as usize {
            let mut a = (p.alpha_m, 0.0);
            let mut plain = p.alpha_m;
            for _ in 0..n {
                a = adapt(&p, a, up, h);
                plain += step;
            }
            for _ in 0..n {
                a = adapt(&p, a, down, h);
                plain -= step;
            }
            assert_eq!(a, (p.alpha_m, 0.0), "n {n}");
            assert_eq!(adapt(&p, a, down, h).0, p.alpha_m + h * p.kappa2, "n {n}");
            plain_missed |= plain > p.alpha_m;
        }
        assert!(plain_missed);
    }
}
