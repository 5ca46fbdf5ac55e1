//! Tracking predicted from the linearised loop: the error on a circle and the attitude loop's
//! lag, before anything flies.
//!
//! # The model
//! At hover the loop splits per horizontal axis into the translational axis and the tilt that
//! drives it (x with pitch, y with roll; docs/model.md, "Closed-loop analysis"). Each is
//! simulated here, sampled at T_s, with the design's own first-move gains:
//!
//! ```text
//! plant (exact ZOH):  ṗ = v,  v̇ = g·θ − (k_d/m)·v,  θ̇ = q,  q̇ = M/J,  Ṁ = (M_c − M)/τ
//! translation:        Δu_t = −X·(p, v) − U·u_t(k−1) + Σ_i G_i·s_p(k+i)        (paper's law)
//!                     Δu_t = −X·(p − s, v − ṡ) − U·u_t(k−1),  u_t = u_mpc + s̈_p(k+ℓ)  (feed-forward)
//! inversion:          θ_c = (m·u_t + k_d·v)/(m·g)
//! rotation:           Δu_r = −X_r·(θ, q) − U_r·u_r(k−1) + G_r·θ_c,  M_c = J·u_r
//! ```
//!
//! with the measurement `analysis.delay` samples old, the nominal mass and no observer (MPC
//! alone: at the nominal mass and in calm air an observer's estimate stays near zero). The circle
//! x = r·sin ωt, y = r·cos ωt is one sinusoid per axis; after the start-up has died out the
//! error is read over whole periods: its RMS (√(e_x² + e_y²)), and the lead of the flown path on
//! the set-point from the phase of the x axis' fundamental.
//!
//! What it leaves out: the products of deviations (tilt² terms, the Euler-rate coupling), the
//! tilt limit, the observers' switching, and yaw. `quadctl-host/tests/agile.rs` compares it
//! with flights.

use nalgebra::DMatrix;

use crate::design::closed_loop::LawGains;
use crate::design::{c2d, Design, SubsystemDesign};
use quadctl_spec::Feedforward;

/// How long the prediction's start-up is let die out before the error is read, in periods of
/// the circle (and at least this many seconds).
const SETTLE_PERIODS: f64 = 3.0;
/// The least settling time, s.
const SETTLE_MIN: f64 = 10.0;
/// Periods the error is read over.
const READ_PERIODS: f64 = 2.0;
/// How much the error's RMS may differ between the read's two halves for it to count as
/// steady (relative).
const STEADY_TOLERANCE: f64 = 1e-3;
/// The ramp the attitude lag is measured on is read after this long, s.
const LAG_SETTLE: f64 = 5.0;

/// The largest radius a prediction takes, m: the loop is linear, so the error scales with
/// the radius, and past this a circle is a route, not a manoeuvre.
pub const MAX_RADIUS: f64 = 1e4;
/// The most samples one prediction simulates per axis (which bounds the slowest rate).
pub const MAX_SAMPLES: usize = 1_000_000;

/// A circle to predict: x = r·sin ωt, y = r·cos ωt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    /// Radius r, m.
    pub radius: f64,
    /// Angular rate ω, rad/s.
    pub rate: f64,
}

/// Why a circle cannot be predicted for a design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CircleError {
    /// The radius is not in (0, [`MAX_RADIUS`]].
    Radius(f64),
    /// |ω| is at or above the Nyquist rate π/T_s (the sampled loop would see an alias), or so
    /// slow that settling takes more than [`MAX_SAMPLES`] samples.
    Rate {
        /// The rate given, rad/s.
        rate: f64,
        /// The slowest |ω| predicted, rad/s.
        slowest: f64,
        /// π/T_s, rad/s.
        nyquist: f64,
    },
}

impl std::fmt::Display for CircleError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            CircleError::Radius(r) => write!(f, "radius {r} m: give a radius in (0, {MAX_RADIUS}] m"),
            CircleError::Rate {
                rate,
                slowest,
                nyquist,
            } => write!(
                f,
                "rate {rate} rad/s: give |rate| in [{slowest:.3e}, {nyquist:.3}) rad/s (below the \
                 Nyquist rate pi/T_s; slower circles take more than {MAX_SAMPLES} samples to settle)"
            ),
        }
    }
}

impl std::error::Error for CircleError {}

impl Circle {
    /// The circle if it can be predicted at sample time `ts`: a radius in (0, [`MAX_RADIUS`]]
    /// and |ω| below the Nyquist rate, with its settling and reading within [`MAX_SAMPLES`].
    pub fn checked(self, ts: f64) -> Result<Circle, CircleError> {
        if !(self.radius > 0.0 && self.radius <= MAX_RADIUS) {
            return Err(CircleError::Radius(self.radius));
        }
        let nyquist = core::f64::consts::PI / ts;
        // Settling and reading take (SETTLE_PERIODS + READ_PERIODS) periods of 2π/|ω|.
        let slowest = (SETTLE_PERIODS + READ_PERIODS) * 2.0 * core::f64::consts::PI
            / (MAX_SAMPLES as f64 * ts);
        let w = self.rate.abs();
        if !(w >= slowest && w < nyquist) {
            return Err(CircleError::Rate {
                rate: self.rate,
                slowest,
                nyquist,
            });
        }
        Ok(self)
    }
}

/// The predicted tracking of a circle by the MPC alone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingPrediction {
    /// The circle.
    pub circle: Circle,
    /// RMS of |p − s_p(t)| in steady state, m.
    pub rms: f64,
    /// Largest |p − s_p(t)| in steady state, m.
    pub max: f64,
    /// The flown radius over the set radius (x axis' fundamental).
    pub amplitude_ratio: f64,
    /// How far the flown path runs ahead of the set-point, s (negative: behind).
    pub lead: f64,
}

/// The pitch loop's ramp-following lag: the time by which θ trails a ramp in θ_c, s.
///
/// This is the lag the acceleration feed-forward's lead (`inversion.feedforward_lead`) makes
/// up for. `None` when the rotational loop does not settle on a ramp (unstable, or the lag is
/// still changing after the settling time).
pub fn attitude_lag(design: &Design, rotor_time_constant: f64) -> Option<f64> {
    let axis = Axis::new(design, 1, rotor_time_constant)?;
    let ts = design.spec.sample_time;
    let n = (LAG_SETTLE / ts).ceil() as usize;
    let mut plant = [0.0; 4];
    let mut u_r = 0.0;
    let mut lags = [0.0; 2];
    for k in 0..=n {
        let t = k as f64 * ts;
        let theta_c = t;
        let du = -axis.rot_x[0] * plant[0] - axis.rot_x[1] * plant[1] - axis.rot_u * u_r
            + axis.rot_g * theta_c;
        u_r += du;
        if k + 1 >= n {
            lags[k + 1 - n] = t - plant[0];
        }
        axis.rotation_step(&mut plant, u_r);
    }
    let settled = (lags[1] - lags[0]).abs() <= 1e-6 * lags[1].abs().max(ts);
    (lags[1].is_finite() && settled).then_some(lags[1])
}

/// The MPC alone's steady-state tracking of `circle`, with the measurement `delay` samples old
/// and rotor time constant `rotor_time_constant`. `Ok(None)` when the loop does not settle (it
/// diverges, or a discretisation fails); an error when the circle cannot be predicted at the
/// design's sample time ([`Circle::checked`]).
pub fn predict_circle(
    design: &Design,
    circle: Circle,
    rotor_time_constant: f64,
    delay: usize,
) -> Result<Option<TrackingPrediction>, CircleError> {
    let ts = design.spec.sample_time;
    let circle = circle.checked(ts)?;
    Ok(settled_circle(design, circle, rotor_time_constant, delay))
}

/// [`predict_circle`] for a checked circle.
fn settled_circle(
    design: &Design,
    circle: Circle,
    rotor_time_constant: f64,
    delay: usize,
) -> Option<TrackingPrediction> {
    let (r, w) = (circle.radius, circle.rate);
    let ts = design.spec.sample_time;
    let period = 2.0 * core::f64::consts::PI / w.abs();
    let settle = (SETTLE_PERIODS * period).max(SETTLE_MIN);
    let read = READ_PERIODS * period;
    let (n0, n1) = (
        (settle / ts).ceil() as usize,
        ((settle + read) / ts).ceil() as usize,
    );
    // x follows r·sin ωt on the pitch loop, y follows r·cos ωt on the roll loop.
    let ex = axis_error(design, 1, rotor_time_constant, delay, n1, |t| {
        r * (w * t).sin()
    })?;
    let ey = axis_error(design, 0, rotor_time_constant, delay, n1, |t| {
        r * (w * t).cos()
    })?;
    let (mut sum, mut max) = (0.0, 0.0_f64);
    let (mut c_sin, mut c_cos) = (0.0, 0.0);
    for k in n0..n1 {
        let t = k as f64 * ts;
        let (x, y) = (ex[k].0, ey[k].0);
        let e = (x * x + y * y).sqrt();
        sum += e * e;
        max = max.max(e);
        // The flown x = set x + error; its fundamental against sin and cos.
        let flown = r * (w * t).sin() + ex[k].0;
        c_sin += flown * (w * t).sin();
        c_cos += flown * (w * t).cos();
    }
    let count = (n1 - n0) as f64;
    let (a, b) = (2.0 * c_sin / count, 2.0 * c_cos / count);
    // flown ≈ A·sin(ωt + φ): a = A·cos φ, b = A·sin φ; a lead φ/ω.
    let amplitude_ratio = a.hypot(b) / r;
    let lead = b.atan2(a) / w;
    let prediction = TrackingPrediction {
        circle,
        rms: (sum / count).sqrt(),
        max,
        amplitude_ratio,
        lead,
    };
    let finite = prediction.rms.is_finite() && prediction.lead.is_finite();
    (finite && steady(&ex, &ey, n0, n1, r)).then_some(prediction)
}

/// Whether the error is periodic over the read: the RMS of its first and second halves (one
/// period or more each) agree within [`STEADY_TOLERANCE`]. A loop that is unstable, or still
/// settling, grows or shrinks from one to the other.
fn steady(ex: &[(f64, f64)], ey: &[(f64, f64)], n0: usize, n1: usize, r: f64) -> bool {
    let mid = n0 + (n1 - n0) / 2;
    let rms = |from: usize, to: usize| {
        let sum: f64 = (from..to)
            .map(|k| ex[k].0 * ex[k].0 + ey[k].0 * ey[k].0)
            .sum();
        (sum / (to - from).max(1) as f64).sqrt()
    };
    let (a, b) = (rms(n0, mid), rms(mid, n1));
    (a - b).abs() <= STEADY_TOLERANCE * a.max(b) + 1e-12 * r
}

/// One horizontal axis' error p − s_p at each sample 0..n (and its velocity error).
fn axis_error(
    design: &Design,
    rot_axis: usize,
    tau: f64,
    delay: usize,
    n: usize,
    s: impl Fn(f64) -> f64,
) -> Option<Vec<(f64, f64)>> {
    let axis = Axis::new(design, rot_axis, tau)?;
    let spec = &design.spec;
    let ts = spec.sample_time;
    let hp = design.translation.problem.mpc.hp;
    let feedforward = spec.inversion.feedforward == Feedforward::Acceleration;
    let lead = spec.feedforward_lead_samples() as usize;
    let (m, kd, g) = (spec.vehicle.mass, spec.vehicle.drag, spec.vehicle.gravity);
    // Started on the path with its velocity, level, as the scenarios' `on_trajectory`.
    let mut trans = [s(0.0), (s(ts) - s(-ts)) / (2.0 * ts)];
    let mut rot = [0.0; 4];
    let mut u_t = 0.0;
    let mut u_r = 0.0;
    let mut history: Vec<[f64; 4]> = Vec::with_capacity(delay + 1);
    let mut out = Vec::with_capacity(n);
    let mut preview: Vec<f64> = Vec::with_capacity(hp + 1);
    for k in 0..n {
        let t = k as f64 * ts;
        out.push((trans[0] - s(t), trans[1]));
        history.push([trans[0], trans[1], rot[0], rot[1]]);
        if history.len() > delay + 1 {
            history.remove(0);
        }
        let [p, v, theta, q] = history[0];
        preview.clear();
        preview.extend((0..=hp).map(|i| s(t + i as f64 * ts)));
        let at = |i: usize| preview.get(i).or(preview.last()).copied().unwrap_or(p);
        let (du, a_ff) = if feedforward {
            let vel = (4.0 * at(1) - 3.0 * at(0) - at(2)) / (2.0 * ts);
            let j = lead.max(1);
            let acc = (at(j + 1) - 2.0 * at(j) + at(j - 1)) / (ts * ts);
            let e = [p - at(0), v - vel];
            (-axis.x[0] * e[0] - axis.x[1] * e[1] - axis.u * u_t, acc)
        } else {
            let linear: f64 = axis.g.iter().zip(&preview).map(|(g, s)| g * s).sum();
            (-axis.x[0] * p - axis.x[1] * v - axis.u * u_t + linear, 0.0)
        };
        u_t += du;
        let theta_c = (m * (u_t + a_ff) + kd * v) / (m * g);
        let du_r =
            -axis.rot_x[0] * theta - axis.rot_x[1] * q - axis.rot_u * u_r + axis.rot_g * theta_c;
        u_r += du_r;
        axis.step(&mut trans, &mut rot, u_r);
        if !(trans[0].is_finite() && trans[0].abs() < 1e6) {
            return None;
        }
    }
    Some(out)
}

/// One horizontal axis of the linearised loop: its laws' gains and its plant.
struct Axis {
    /// Translational first-move gains on (p, v), on u_t(k−1), and on each preview sample.
    x: [f64; 2],
    u: f64,
    g: Vec<f64>,
    /// Rotational gains on (θ, q), on u_r(k−1), and on the held θ_c.
    rot_x: [f64; 2],
    rot_u: f64,
    rot_g: f64,
    /// The plant (p, v, θ, q, M) discretised at T_s, input M_c.
    a: DMatrix<f64>,
    b: DMatrix<f64>,
    inertia: f64,
}

impl Axis {
    /// The axis driven by rotational axis `rot_axis` (1: pitch drives x, 0: roll drives y).
    fn new(design: &Design, rot_axis: usize, tau: f64) -> Option<Self> {
        let spec = &design.spec;
        let t_axis = 1 - rot_axis;
        let hp = design.translation.problem.mpc.hp;
        let (x, u) = state_gains(&LawGains::of(&design.translation), t_axis);
        let g = preview_gains(&design.translation, t_axis, hp + 1);
        let rotation = LawGains::of(&design.rotation);
        let (rot_x, rot_u) = state_gains(&rotation, rot_axis);
        let rot_g = rotation.g[(rot_axis, rot_axis)];
        let v = &spec.vehicle;
        let inertia = v.inertia[rot_axis];
        if !(tau.is_finite() && tau > 0.0) {
            return None;
        }
        let mut a = DMatrix::zeros(5, 5);
        let mut b = DMatrix::zeros(5, 1);
        a[(0, 1)] = 1.0;
        a[(1, 1)] = -v.drag / v.mass;
        a[(1, 2)] = v.gravity;
        a[(2, 3)] = 1.0;
        a[(3, 4)] = 1.0 / inertia;
        a[(4, 4)] = -1.0 / tau;
        b[(4, 0)] = 1.0 / tau;
        let (a, b) = c2d::zoh(&a, &b, spec.sample_time)?;
        Some(Axis {
            x,
            u,
            g,
            rot_x,
            rot_u,
            rot_g,
            a,
            b,
            inertia,
        })
    }

    /// One sample of the whole plant with the rotational input u_r (M_c = J·u_r).
    fn step(&self, trans: &mut [f64; 2], rot: &mut [f64; 4], u_r: f64) {
        let s = [trans[0], trans[1], rot[0], rot[1], rot[2]];
        let m_c = self.inertia * u_r;
        let mut next = [0.0; 5];
        for (i, n) in next.iter_mut().enumerate() {
            *n = (0..5).map(|j| self.a[(i, j)] * s[j]).sum::<f64>() + self.b[(i, 0)] * m_c;
        }
        *trans = [next[0], next[1]];
        *rot = [next[2], next[3], next[4], 0.0];
    }

    /// One sample of the rotation alone (θ, q, M) with input u_r.
    fn rotation_step(&self, rot: &mut [f64; 4], u_r: f64) {
        let mut trans = [0.0; 2];
        self.step(&mut trans, rot, u_r);
    }
}

/// Axis `axis`'s gains on (z, ż) and on u(k−1) (the laws are per axis at hover).
fn state_gains(law: &LawGains, axis: usize) -> ([f64; 2], f64) {
    (
        [law.x[(axis, axis)], law.x[(axis, axis + 3)]],
        law.u[(axis, axis)],
    )
}

/// Axis `axis`'s first-move gain on each of `points` preview samples.
fn preview_gains(sub: &SubsystemDesign, axis: usize, points: usize) -> Vec<f64> {
    (0..points)
        .map(|i| {
            let mut preview = vec![[0.0; 3]; points];
            preview[i][axis] = 1.0;
            sub.first_move(&[0.0; 6], &[0.0; 3], &preview)[axis]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_circle_is_predicted_only_within_the_radius_and_rate_it_can_be() {
        let ts = 0.01;
        let ok = Circle {
            radius: 1.5,
            rate: -1.5,
        };
        assert_eq!(ok.checked(ts), Ok(ok));
        for radius in [0.0, -1.0, f64::NAN, f64::INFINITY, 2.0 * MAX_RADIUS] {
            assert_eq!(
                Circle { radius, rate: 1.0 }
                    .checked(ts)
                    .map_err(|e| matches!(e, CircleError::Radius(_))),
                Err(true),
                "radius {radius}"
            );
        }
        // At and past Nyquist (π/T_s ≈ 314 rad/s), and so slow that settling would take more
        // than MAX_SAMPLES samples.
        for rate in [0.0, 1e-9, 320.0, core::f64::consts::PI / ts, f64::NAN] {
            let e = Circle { radius: 1.0, rate }.checked(ts).unwrap_err();
            assert!(matches!(e, CircleError::Rate { .. }), "rate {rate}: {e}");
            assert!(e.to_string().contains("Nyquist"), "{e}");
        }
        let CircleError::Rate { slowest, .. } = Circle {
            radius: 1.0,
            rate: 0.0,
        }
        .checked(ts)
        .unwrap_err() else {
            unreachable!()
        };
        let periods = SETTLE_PERIODS + READ_PERIODS;
        let samples = periods * 2.0 * core::f64::consts::PI / slowest / ts;
        assert!((samples - MAX_SAMPLES as f64).abs() < 1.0, "{samples}");
    }
}
