//! The shared controller pipeline (the paper's Algorithm 1, docs/model.md), around two MPC
//! laws, in the controller's float type `F`.
//!
//! Per sample:
//! 1. Validate the measurement ([`measurement_is_valid`]). If it is not finite or absurd, return
//!    [`Core::safe_command`] with [`CommandStatus::InvalidMeasurement`] and touch no state, so
//!    the next valid sample carries on from where the last one left off.
//! 2. Translation: x_t = (p, v); d̂_t = observer(x_t); Δu_t from the translational law with the
//!    preview; u_mpc,t += Δu_t (limited to ±[`U_MPC_MAX`]); u_t = u_mpc,t − d̂_t.
//! 3. T_E = m·(u_t + g·e3) + k_d·v, η_c = (φ_c, θ_c, 0) at the measured yaw, T by the thrust mode.
//! 4. Rotation: x_r = (η, Φ(η)·ω); the same with the rotational law and the set-point η_c held
//!    over its horizon; u_r = u_mpc,r − d̂_r.
//! 5. M = J·Φ⁻¹·(u_r − Φ̇·ω) + ω×(Jω); allocation to rotor speeds, clipping reported.
//! 6. Both observers record the input of the coming interval: u_t and u_r
//!    ([`ObserverInput::Commanded`], the default), or what the clipped rotor commands give the
//!    nominal model at the measured state ([`ObserverInput::Realized`]).
//!
//! A law that returns a move that is not finite gets Δu = 0 and status
//! [`SolveStatus::InvalidInput`] (the held u_mpc stays).
//! The measured yaw may be wrapped (as an estimator reports it) or unwrapped: it is reduced to
//! within a half turn of 0 (as it is when |ψ| ≤ π), and the rotational observer follows the
//! whole turns it then jumps by, so that it sees η continuous either way.

use crate::allocation::Allocator;
use crate::controller::{Controller, MpcLaw};
use crate::inversion::{
    attitude_command_sincos, thrust_magnitude_trig, translational_accel_inv, translational_force,
    RotKinematics, Trig,
};
use crate::linalg::{all_finite, clamp_abs, finite_or_zero};
use crate::observer::Observer;
use crate::params::{CoreParams, Feedforward, ObserverInput, ObserverKind};
use crate::real::Real;
use crate::types::{
    Command, CommandStatus, Measurement, Preview, SolveStatus, SubsystemDiagnostics,
};

/// Largest plausible |p_i|, m; beyond it a measurement is absurd.
pub const MAX_POSITION: f64 = 1e5;
/// Largest plausible |v_i|, m/s.
pub const MAX_VELOCITY: f64 = 1e3;
/// Largest plausible |φ|, |θ|, rad.
pub const MAX_ANGLE: f64 = 1e3;
/// Largest plausible |ψ|, rad: the measured yaw may be wrapped or unwrapped (about 160,000
/// turns, a week of turning at π/2 rad/s); it is reduced to a turn before use.
pub const MAX_YAW: f64 = 1e6;
/// Largest plausible |ω_i|, rad/s.
pub const MAX_RATE: f64 = 1e3;
/// Smallest |cos θ| accepted: closer to θ = ±90° the Euler kinematics Φ(η) are singular.
pub const MIN_COS_THETA: f64 = 1e-3;
/// Bound on each component of u_mpc (m/s² or rad/s²): keeps a misbehaving law from driving the
/// held input, and so every later product, to overflow.
pub const U_MPC_MAX: f64 = 1e3;

/// Whether a measurement is finite and within the plausibility bounds above (per component).
pub fn measurement_is_valid<F: Real>(m: &Measurement<F>) -> bool {
    within_bounds(m) && m.eta[1].cos().fabs() >= F::from_f64(MIN_COS_THETA)
}

/// The per-component part of [`measurement_is_valid`] (the step checks cos θ on its own [`Trig`]).
fn within_bounds<F: Real>(m: &Measurement<F>) -> bool {
    // |x| ≤ limit is false for NaN and ±∞ (the limits are finite), so it is the finiteness
    // check too; `&` instead of `&&` keeps the twelve comparisons branch-free.
    let within = |a: &[F; 3], limit: f64| {
        let limit = F::from_f64(limit);
        (a[0].fabs() <= limit) & (a[1].fabs() <= limit) & (a[2].fabs() <= limit)
    };
    within(&m.p, MAX_POSITION)
        & within(&m.v, MAX_VELOCITY)
        & (m.eta[0].fabs() <= F::from_f64(MAX_ANGLE))
        & (m.eta[1].fabs() <= F::from_f64(MAX_ANGLE))
        & (m.eta[2].fabs() <= F::from_f64(MAX_YAW))
        & within(&m.omega, MAX_RATE)
}

/// The shared pipeline around two MPC laws: observers, dynamic inversion, attitude command,
/// allocation. Generated and reference controllers are both a `Core<T, R>` (`F` = f64); an
/// `f32` build is a `Core<T, R, f32>`, the same code in single precision.
///
/// Everything is held by value (no references, no heap), so a `Core` can live in a `static`.
#[derive(Debug, Clone, PartialEq)]
pub struct Core<T: MpcLaw<F>, R: MpcLaw<F>, F: Real = f64, const N: usize = 4> {
    params: CoreParams<F, N>,
    translation: T,
    rotation: R,
    observer_t: Observer<F>,
    observer_r: Observer<F>,
    u_mpc_t: [F; 3],
    u_mpc_r: [F; 3],
    /// The vehicle's divisions (see [`Derived`]), done at the first step: `new` is a `const
    /// fn`, and a generic `const fn` cannot divide.
    derived: Option<Derived<F>>,
}

/// What the step would otherwise divide by on every sample: divisions are the slowest
/// arithmetic it has, and these depend on the vehicle only.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Derived<F> {
    /// 1/m.
    inv_mass: F,
    /// J⁻¹ (diagonal).
    inv_inertia: [F; 3],
    /// 1/(2·Ts), the feed-forward's velocity difference.
    half_inv_ts: F,
    /// 1/Ts², its acceleration difference.
    inv_ts2: F,
}

impl<F: Real> Derived<F> {
    fn new<const N: usize>(params: &CoreParams<F, N>) -> Self {
        let v = &params.vehicle;
        let one = F::ONE;
        Derived {
            inv_mass: one / v.mass,
            inv_inertia: [one / v.inertia[0], one / v.inertia[1], one / v.inertia[2]],
            half_inv_ts: one / (F::from_f64(2.0) * params.sample_time),
            inv_ts2: one / (params.sample_time * params.sample_time),
        }
    }
}

impl<T: MpcLaw<F>, R: MpcLaw<F>, F: Real, const N: usize> Core<T, R, F, N> {
    /// A controller at rest (u(k−1) = 0, observers reset). `const`, so a `Core` can be built
    /// in a `static` or `const` initialiser.
    pub const fn new(params: CoreParams<F, N>, translation: T, rotation: R) -> Self {
        let observer = Observer::new(&params.observer, params.sample_time);
        Core {
            params,
            translation,
            rotation,
            observer_t: observer,
            observer_r: observer,
            u_mpc_t: [F::ZERO; 3],
            u_mpc_r: [F::ZERO; 3],
            derived: None,
        }
    }
    /// The vehicle's divisions, from the first step on.
    fn derived(&mut self) -> Derived<F> {
        match self.derived {
            Some(d) => d,
            None => {
                let d = Derived::new(&self.params);
                self.derived = Some(d);
                d
            }
        }
    }
    /// The same Core with the observers fed by `input` (see [`ObserverInput`]).
    pub fn with_observer_input(mut self, input: ObserverInput) -> Self {
        self.set_observer_input(input);
        self
    }
    /// Choose the input the observers integrate (resets the observers; kept by `reset`).
    pub fn set_observer_input(&mut self, input: ObserverInput) {
        self.params.observer.input = input;
        self.observer_t.reset();
        self.observer_r.reset();
    }
    /// The input the observers integrate.
    pub fn observer_input(&self) -> ObserverInput {
        self.params.observer.input
    }
    /// The parameters it was built with.
    pub fn params(&self) -> &CoreParams<F, N> {
        &self.params
    }
    /// Switch the observer kind (resets the observers).
    pub fn set_observer(&mut self, kind: ObserverKind) {
        self.params.observer.kind = kind;
        self.observer_t.set_kind(kind);
        self.observer_r.set_kind(kind);
    }
    /// The translational MPC law.
    pub fn translation(&self) -> &T {
        &self.translation
    }
    /// The rotational MPC law.
    pub fn rotation(&self) -> &R {
        &self.rotation
    }
    /// The translational MPC law, mutably.
    pub fn translation_mut(&mut self) -> &mut T {
        &mut self.translation
    }
    /// The rotational MPC law, mutably.
    pub fn rotation_mut(&mut self) -> &mut R {
        &mut self.rotation
    }
    /// The translational observer.
    pub fn translation_observer(&self) -> &Observer<F> {
        &self.observer_t
    }
    /// The rotational observer.
    pub fn rotation_observer(&self) -> &Observer<F> {
        &self.observer_r
    }
    /// The held MPC outputs (u_mpc,t, u_mpc,r) = u_mpc(k−1) for the next sample.
    pub fn u_mpc(&self) -> ([F; 3], [F; 3]) {
        (self.u_mpc_t, self.u_mpc_r)
    }

    /// The safe command: level hover at the nominal mass (T = m·g, M = 0, equal rotor speeds,
    /// η_c = 0), with status [`CommandStatus::InvalidMeasurement`], Δu = 0, both solve statuses
    /// [`SolveStatus::InvalidInput`], and the held u_mpc and observer values as diagnostics.
    pub fn safe_command(&self) -> Command<F, N> {
        let v = &self.params.vehicle;
        let zero = F::ZERO;
        let thrust = v.mass * v.gravity;
        let thrust = if thrust.is_finite() {
            thrust.max(zero)
        } else {
            zero
        };
        let moment = [zero; 3];
        let alloc = Allocator::new(v).allocate(thrust, &moment);
        Command {
            w_cmd: alloc.w_cmd,
            thrust,
            moment,
            eta_c: [zero; 3],
            force: [zero, zero, thrust],
            saturated: alloc.saturated,
            translation: diagnostics(
                &self.observer_t,
                [zero; 3],
                self.u_mpc_t,
                SolveStatus::InvalidInput,
            ),
            rotation: diagnostics(
                &self.observer_r,
                [zero; 3],
                self.u_mpc_r,
                SolveStatus::InvalidInput,
            ),
            status: CommandStatus::InvalidMeasurement,
            preview_mismatch: false,
        }
    }
}

impl<T: MpcLaw<F>, R: MpcLaw<F>, F: Real, const N: usize> Controller<F, N> for Core<T, R, F, N> {
    fn sample_time(&self) -> f64 {
        self.params.sample_time.to_f64()
    }
    fn preview_len(&self) -> usize {
        self.translation.horizon()
    }
    fn step_with_yaw(
        &mut self,
        m: &Measurement<F>,
        preview: &[[F; 3]],
        yaw: &[F],
    ) -> Command<F, N> {
        if !within_bounds(m) {
            return self.safe_command();
        }
        // sin/cos of η once per sample: every kernel below takes them from here.
        // The heading within a half turn: a wrapped and an unwrapped yaw fly alike, for ever.
        let psi = reduced_heading(m.eta[2]);
        let eta = [m.eta[0], m.eta[1], psi];
        let trig = Trig::new(&eta);
        if trig.ct.fabs() < F::from_f64(MIN_COS_THETA) {
            return self.safe_command();
        }
        let d = self.derived();
        // Borrowed, not copied: the vehicle holds G and G⁻¹.
        let vehicle = &self.params.vehicle;
        let allocator = Allocator::new(vehicle);

        // Translation. The observer sees the absolute state whatever the law.
        let x_t = stack(&m.p, &m.v);
        // Finite: within_bounds checked every measured value.
        let d_t = self.observer_t.estimate_finite(&x_t);
        let (du_t, status_t, a_ff) = match self.params.feedforward {
            Feedforward::None => {
                let (du, status) = checked(self.translation.solve(
                    &x_t,
                    &self.u_mpc_t,
                    Preview::Samples(preview),
                ));
                (du, status, None)
            }
            Feedforward::Acceleration => {
                if let Some(ff) = feedforward(preview, &m.p, self.params.feedforward_lead, &d) {
                    // The MPC regulates the tracking error to zero: its preview is the origin.
                    let e = stack(&minus(&m.p, &ff.position), &minus(&m.v, &ff.velocity));
                    let (du, status) = checked(self.translation.solve(
                        &e,
                        &self.u_mpc_t,
                        Preview::Constant([F::ZERO; 3]),
                    ));
                    // Limited as u_mpc is: a set-point that jumps (a step) would otherwise ask
                    // for Δs/Ts² for a sample. The feed-forward wants a smooth path.
                    let limit = F::from_f64(U_MPC_MAX);
                    (
                        du,
                        status,
                        Some(ff.acceleration.map(|a| clamp_abs(a, limit))),
                    )
                } else {
                    // As the paper's law does with a non-finite preview: hold u_mpc, say so.
                    ([F::ZERO; 3], SolveStatus::InvalidInput, None)
                }
            }
        };
        self.u_mpc_t = advance(&self.u_mpc_t, &du_t);
        let u_fb = minus(&self.u_mpc_t, &d_t);
        let u_t = match a_ff {
            None => u_fb,
            Some(a) => [u_fb[0] + a[0], u_fb[1] + a[1], u_fb[2] + a[2]],
        };

        // Inversion of the translation: force, attitude command, thrust.
        let force = translational_force(vehicle, &u_t, &m.v);
        // Without a yaw set-point, the paper's ψ_c = 0 with the tilt for the measured heading;
        // with one, the tilt for the commanded heading, so that R(η_c)·e3 ∥ T_E holds at the
        // attitude the rotational loop is sent to.
        // A yaw set-point that no measured heading could be (non-finite, past MAX_YAW) holds
        // the measured heading and marks the preview untrusted.
        let psi_d = yaw_setpoint(yaw, &self.params);
        // |ψ| ≤ limit is false for NaN and ±∞.
        let heading = |psi: F| psi.fabs() <= F::from_f64(MAX_YAW);
        let bad_yaw = psi_d.is_some_and(|psi| !heading(psi));
        let eta_c = match psi_d {
            None => attitude_command_sincos(&force, trig.sp, trig.cp, self.params.max_tilt),
            Some(psi_d) => {
                let psi_c = if bad_yaw {
                    psi
                } else {
                    yaw_command(psi, psi_d)
                };
                let (sp, cp) = psi_c.sin_cos();
                let [phi, theta, _] = attitude_command_sincos(&force, sp, cp, self.params.max_tilt);
                [phi, theta, psi_c]
            }
        };
        let thrust = thrust_magnitude_trig(self.params.thrust, &force, &trig);

        // Rotation: Φ, Φ̇·ω and ω×(Jω) serve the state, the moment and the realized input.
        let kin = RotKinematics::new(vehicle, &trig, &m.omega);
        let x_r = stack(&eta, &kin.eta_dot);
        self.observer_r.follow_turns(2, psi);
        // Finite too: η̇ = Φ(η)·ω with bounded ω and |cos θ| ≥ MIN_COS_THETA; and should it
        // not be, the observer restarts the axes whose state it made non-finite.
        let d_r = self.observer_r.estimate_finite(&x_r);
        let (du_r, status_r) = checked(self.rotation.solve(
            &x_r,
            &self.u_mpc_r,
            Preview::Constant(eta_c),
        ));
        self.u_mpc_r = advance(&self.u_mpc_r, &du_r);
        let u_r = minus(&self.u_mpc_r, &d_r);

        // Last guard before the command leaves (only non-finite vehicle parameters could trip
        // it), here and on η_c and the force below.
        let moment = finite_or_zero(kin.moment(vehicle, &u_r));
        let alloc = allocator.allocate(thrust, &moment);

        let (obs_t, obs_r) = match self.params.observer.input {
            ObserverInput::Commanded => (u_t, u_r),
            ObserverInput::Realized => {
                let (t, mo) = allocator.wrench(&alloc.w_cmd);
                (
                    translational_accel_inv(vehicle, d.inv_mass, t, &trig, &m.v),
                    kin.accel_inv(&d.inv_inertia, &mo),
                )
            }
        };
        self.observer_t.propagate(&obs_t);
        self.observer_r.propagate(&obs_r);
        Command {
            w_cmd: alloc.w_cmd,
            thrust,
            moment,
            eta_c: finite_or_zero(eta_c),
            force: finite_or_zero(force),
            saturated: alloc.saturated,
            translation: diagnostics(&self.observer_t, du_t, self.u_mpc_t, status_t),
            rotation: diagnostics(&self.observer_r, du_r, self.u_mpc_r, status_r),
            status: CommandStatus::Ok,
            preview_mismatch: preview.len() != self.translation.horizon() + 1 || bad_yaw,
        }
    }
    fn reset(&mut self) {
        self.translation.reset();
        self.rotation.reset();
        self.observer_t.reset();
        self.observer_r.reset();
        self.u_mpc_t = [F::ZERO; 3];
        self.u_mpc_r = [F::ZERO; 3];
        self.derived = None;
    }
}

/// The set-point's state that the acceleration feed-forward needs, from the preview.
struct Reference<F> {
    /// s_p(k).
    position: [F; 3],
    /// ṡ_p(k), by the second-order one-sided difference (−3·s0 + 4·s1 − s2)/(2·Ts).
    velocity: [F; 3],
    /// s̈_p(k + lead), by the central difference (s_{j+1} − 2·s_j + s_{j−1})/Ts², j = max(lead, 1).
    acceleration: [F; 3],
}

/// s_p(k), ṡ_p(k) and s̈_p(k + lead) from the preview (a short one held at its last point, an
/// empty one at the measured position `p`, so the feed-forward is then zero). `None` when a
/// point it reads is not finite or past [`MAX_POSITION`]: no reference to feed forward, and
/// nothing that may reach the thrust.
fn feedforward<F: Real>(
    preview: &[[F; 3]],
    p: &[F; 3],
    lead: u32,
    d: &Derived<F>,
) -> Option<Reference<F>> {
    let at = |i: usize| match preview.get(i).or(preview.last()) {
        Some(s) => *s,
        None => *p,
    };
    let (s0, s1, s2) = (at(0), at(1), at(2));
    let j = usize::try_from(lead).unwrap_or(usize::MAX).max(1);
    let (a, b, c) = (at(j - 1), at(j), at(j.saturating_add(1)));
    // |x| ≤ limit is false for NaN and ±∞.
    let limit = F::from_f64(MAX_POSITION);
    let plausible = [s0, s1, s2, a, b, c]
        .iter()
        .all(|s| s.iter().all(|x| x.fabs() <= limit));
    if !plausible {
        return None;
    }
    let (three, four, two) = (F::from_f64(3.0), F::from_f64(4.0), F::from_f64(2.0));
    let velocity = lanes(s0, s1, s2, |x0, x1, x2| {
        (four * x1 - three * x0 - x2) * d.half_inv_ts
    });
    let acceleration = lanes(a, b, c, |xa, xb, xc| (xc - two * xb + xa) * d.inv_ts2);
    Some(Reference {
        position: s0,
        velocity,
        acceleration,
    })
}

/// The yaw set-point the attitude command takes: ψ_d(k), or ψ_d(k + lead) with the
/// acceleration feed-forward (the same inner-loop lag); a short preview holds its last point.
fn yaw_setpoint<F: Real, const N: usize>(yaw: &[F], params: &CoreParams<F, N>) -> Option<F> {
    let lead = match params.feedforward {
        Feedforward::None => 0,
        Feedforward::Acceleration => usize::try_from(params.feedforward_lead).unwrap_or(usize::MAX),
    };
    yaw.get(lead).or(yaw.last()).copied()
}

/// `f` of three points, axis by axis.
#[inline]
fn lanes<F: Copy>(a: [F; 3], b: [F; 3], c: [F; 3], f: impl Fn(F, F, F) -> F) -> [F; 3] {
    let ([a0, a1, a2], [b0, b1, b2], [c0, c1, c2]) = (a, b, c);
    [f(a0, b0, c0), f(a1, b1, c1), f(a2, b2, c2)]
}

/// ψ reduced to within a half turn of 0: as it is (bit for bit) when |ψ| ≤ π, else
/// ψ − 2π·round(ψ/2π).
fn reduced_heading<F: Real>(psi: F) -> F {
    if psi.fabs() <= F::from_f64(core::f64::consts::PI) {
        psi
    } else {
        let tau = F::from_f64(core::f64::consts::TAU);
        psi - tau * (psi / tau).round()
    }
}

/// ψ_c = ψ + wrap(ψ_d − ψ): the yaw set-point nearest the measured yaw, so the rotational MPC
/// turns the short way (the error wrapped to (−π, π] by atan2).
fn yaw_command<F: Real>(psi: F, psi_d: F) -> F {
    let (s, c) = (psi_d - psi).sin_cos();
    psi + s.atan2(c)
}

/// A law's move, or Δu = 0 with [`SolveStatus::InvalidInput`] when it is not finite.
fn checked<F: Real>((du, status): ([F; 3], SolveStatus)) -> ([F; 3], SolveStatus) {
    if all_finite(&du) {
        (du, status)
    } else {
        ([F::ZERO; 3], SolveStatus::InvalidInput)
    }
}

/// u_mpc(k) = u_mpc(k−1) + Δu, each component limited to ±U_MPC_MAX.
fn advance<F: Real>(u: &[F; 3], du: &[F; 3]) -> [F; 3] {
    let limit = F::from_f64(U_MPC_MAX);
    [
        clamp_abs(u[0] + du[0], limit),
        clamp_abs(u[1] + du[1], limit),
        clamp_abs(u[2] + du[2], limit),
    ]
}

fn minus<F: Real>(a: &[F; 3], b: &[F; 3]) -> [F; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn stack<F: Real>(a: &[F; 3], b: &[F; 3]) -> [F; 6] {
    [a[0], a[1], a[2], b[0], b[1], b[2]]
}

fn diagnostics<F: Real>(
    observer: &Observer<F>,
    du: [F; 3],
    u_mpc: [F; 3],
    status: SolveStatus,
) -> SubsystemDiagnostics<F> {
    SubsystemDiagnostics {
        du,
        u_mpc,
        d_hat: observer.d_hat(),
        alpha1: observer.alpha1(),
        alpha2: observer.alpha2(),
        sigma: observer.sigma(),
        status,
    }
}
