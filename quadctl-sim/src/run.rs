//! The closed-loop runner: any [`Controller`] flies a [`Scenario`] on the plant.
//!
//! Timing: the plant advances by RK4 steps of `scenario.dt`; the controller runs every
//! n = Ts/dt steps (n must be an integer within 1e-9) and its rotor command is held in
//! between (zero-order hold). The wind is sampled once per plant step and held over it.
//!
//! At each controller sample k (t = k·Ts): the measurement is the true state plus white
//! noise (its own seeded stream) and, with `delay_samples` = N, the one taken N samples ago
//! (before the first N samples, the first measurement); the preview holds
//! s_p(t + i·Ts), i = 0..=`preview_len()`, and the yaw set-point ψ_d(t) when the scenario has
//! one (`trajectory.yaw`; the start on the trajectory then faces it). The controller is [`Controller::reset`] before the
//! flight.
//!
//! Divergence (the run stops, `diverged = true`, metrics over what was flown): a non-finite
//! state or rotor command, tracking error above `scenario.divergence_error`, or |φ| or |θ|
//! above [`MAX_TILT`] (the Euler kinematics are singular at |θ| = π/2).
//!
//! The thrust ripple ([`crate::metrics`]) is measured at the plant step with the defaults
//! [`crate::metrics::RIPPLE_START`] and [`crate::metrics::RIPPLE_WINDOW`]; the time-indexed
//! tracking error ([`crate::metrics::TrackingMeter`]) from the scenario's
//! `metrics.tracking_from`.

use std::collections::VecDeque;

use quadctl_runtime::{Command, Controller, Measurement};
use quadctl_spec::{InitialState, Scenario};

use crate::dryden::WindField;
use crate::error::{finite, non_negative, positive, SimError};
use crate::log::LogRow;
use crate::metrics::{Metrics, RippleMeter, TrackingMeter};
use crate::plant::{Plant, PlantInput, PlantState};
use crate::rng::Rng;
use crate::rotors::Rotors;
use crate::trajectory::YawTrack;
use crate::trajectory::{AnyTrajectory, Trajectory};

/// Roll or pitch beyond which a flight is declared diverged, rad.
pub const MAX_TILT: f64 = 1.4;
/// RNG stream of the measurement noise.
const NOISE_STREAM: u64 = 0x4E4F495345; // "NOISE"

/// Options of one run.
#[derive(Clone, Copy, Default)]
pub struct RunOptions<'a> {
    /// Record one [`LogRow`] per controller sample.
    pub log: bool,
    /// Called with the fraction done (0..=1), at most about 100 times a run, and with 1.0 at
    /// the end.
    pub progress: Option<&'a dyn Fn(f64)>,
    /// Flight duration override, s (`None`: the scenario's).
    pub duration: Option<f64>,
}

impl core::fmt::Debug for RunOptions<'_> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("RunOptions")
            .field("log", &self.log)
            .field("progress", &self.progress.map(|_| "Fn(f64)"))
            .field("duration", &self.duration)
            .finish()
    }
}

/// The outcome of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// Metrics over the time flown.
    pub metrics: Metrics,
    /// The flight was stopped early.
    pub diverged: bool,
    /// Why it was stopped.
    pub reason: Option<String>,
    /// One row per controller sample (empty unless `options.log`).
    pub log: Vec<LogRow>,
}

/// The plant's initial state for a scenario (rotors at the plant's hover speeds).
pub fn initial_state<const N: usize>(
    scenario: &Scenario,
    plant: &Plant<N>,
    trajectory: &AnyTrajectory,
) -> Result<PlantState<N>, SimError> {
    let w = plant.hover_speeds();
    let x = match &scenario.initial {
        InitialState::OnTrajectory => PlantState {
            p: trajectory.position(0.0),
            v: trajectory.velocity(0.0),
            // Facing the set-point's heading when the scenario gives one.
            eta: [
                0.0,
                0.0,
                YawTrack::new(scenario.yaw, trajectory)
                    .at(trajectory, 0.0)
                    .unwrap_or(0.0),
            ],
            omega: [0.0; 3],
            w,
        },
        InitialState::Explicit { p, v, eta, omega } => PlantState {
            p: *p,
            v: *v,
            eta: *eta,
            omega: *omega,
            w,
        },
    };
    if x.is_finite() {
        Ok(x)
    } else {
        Err(SimError::InvalidParameter {
            name: "initial",
            value: f64::NAN,
            expected: "a finite initial state",
        })
    }
}

/// Plant steps per controller sample: Ts/dt, which must be an integer within 1e-9.
fn hold_steps(ts: f64, dt: f64) -> Result<u64, SimError> {
    let ratio = ts / dt;
    let n = ratio.round();
    if (ratio - n).abs() > 1e-9 || !(1.0..=1e12).contains(&n) {
        return Err(SimError::StepMismatch {
            sample_time: ts,
            dt,
        });
    }
    Ok(n as u64)
}

/// Measurement noise and delay.
struct Sensor {
    sigma: [f64; 4],
    rng: Rng,
    delay: usize,
    ring: VecDeque<Measurement>,
}

impl Sensor {
    fn measure<const N: usize>(&mut self, x: &PlantState<N>) -> Measurement {
        let mut m = Measurement {
            p: x.p,
            v: x.v,
            eta: x.eta,
            omega: x.omega,
        };
        for (group, s) in [&mut m.p, &mut m.v, &mut m.eta, &mut m.omega]
            .into_iter()
            .zip(self.sigma)
        {
            if s > 0.0 {
                for c in group.iter_mut() {
                    *c += s * self.rng.normal();
                }
            }
        }
        if self.delay == 0 {
            return m;
        }
        self.ring.push_back(m);
        if self.ring.len() == 1 {
            for _ in 0..self.delay {
                self.ring.push_front(m);
            }
        }
        self.ring.pop_front().unwrap_or(m)
    }
}

/// |a − b|, m.
fn distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    let d = sub3(a, b);
    libm::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
}

fn sub3(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// Fly `scenario` with `controller`, a controller of `N` rotors (4 by default) on the
/// scenario's plant, which must have as many. Errors only for a bad setup; a diverging flight
/// is an `Ok` result with `diverged = true`.
pub fn run<C: Controller<f64, N> + ?Sized, const N: usize>(
    controller: &mut C,
    scenario: &Scenario,
    options: &RunOptions,
) -> Result<RunResult, SimError> {
    let dt = positive("dt", scenario.dt)?;
    let ts = positive("controller sample_time", controller.sample_time())?;
    let hold = hold_steps(ts, dt)?;
    let duration = non_negative("duration", options.duration.unwrap_or(scenario.duration))?;
    let total_f = (duration / dt).round();
    if total_f > 1e13 {
        return Err(SimError::InvalidParameter {
            name: "duration",
            value: duration,
            expected: "at most 1e13 plant steps",
        });
    }
    let total = total_f as u64;
    let divergence_error = positive("divergence_error", scenario.divergence_error)?;

    let plant = Plant::<N>::from_scenario(scenario)?;
    let mut wind = WindField::new(
        &scenario.wind,
        scenario.faults.gust_scale,
        dt,
        scenario.seed,
    )?;
    let trajectory = AnyTrajectory::from_spec(&scenario.trajectory);
    let mut x = initial_state(scenario, &plant, &trajectory)?;
    let mut yaw_track = YawTrack::new(scenario.yaw, &trajectory);
    let mut yaw: Vec<f64> = Vec::new();

    let faults = &scenario.faults;
    let mut sigma = [0.0; 4];
    for (i, (s, name)) in faults
        .noise
        .iter()
        .zip([
            "faults.noise[p]",
            "faults.noise[v]",
            "faults.noise[eta]",
            "faults.noise[omega]",
        ])
        .enumerate()
    {
        sigma[i] = non_negative(name, *s)?;
    }
    let mut sensor = Sensor {
        sigma,
        rng: Rng::new(scenario.seed, NOISE_STREAM),
        delay: faults.delay_samples,
        ring: VecDeque::with_capacity(faults.delay_samples.saturating_add(1).min(1 << 16)),
    };
    let rotor_fault = match &faults.rotor {
        Some(f) => {
            if !(1..=N).contains(&f.rotor) {
                return Err(SimError::RotorIndex {
                    index: f.rotor,
                    rotors: N,
                });
            }
            let e = non_negative("faults.rotor.efficiency", f.efficiency)?;
            Some((f.rotor - 1, e, finite("faults.rotor.time", f.time)?))
        }
        None => None,
    };
    let efficiency_at = |t: f64| {
        let mut e = [1.0; N];
        if let Some((i, eff, t0)) = rotor_fault {
            if t >= t0 {
                e[i] = eff;
            }
        }
        e
    };

    controller.reset();
    let hp = controller.preview_len();
    let mut preview: Vec<[f64; 3]> = Vec::with_capacity(hp.saturating_add(1).min(1 << 20));
    let mut log = Vec::new();
    if options.log {
        log.reserve((total / hold + 1).min(1 << 24) as usize);
    }
    let mut metrics = Metrics::new(N);
    let mut ripple = RippleMeter::with_defaults(N, dt)?;
    let mut tracking = TrackingMeter::new(dt, scenario.metrics.tracking_from)?;
    let mut held = [0.0; N];
    let mut reason: Option<String> = None;
    let mut t_end = total as f64 * dt;
    let mut last_percent = 0u64;
    // The error at the start of the current step (the divergence check's value carried over).
    let mut err = trajectory.error(0.0, &x.p);

    for j in 0..total {
        let t = j as f64 * dt;
        let efficiency = efficiency_at(t);
        let wind_v = wind.velocity();
        if j % hold == 0 {
            let m = sensor.measure(&x);
            trajectory.preview(t, ts, hp, &mut preview);
            yaw_track.preview(&trajectory, t, ts, hp, &mut yaw);
            let cmd: Command<f64, N> = controller.step_with_yaw(&m, &preview, &yaw);
            metrics.counts.record(&cmd);
            if !cmd.w_cmd.iter().all(|w| w.is_finite()) {
                reason = Some(format!(
                    "controller returned a non-finite rotor command at t = {t:.3} s"
                ));
                t_end = t;
                break;
            }
            held = plant.clamp_commands(&cmd.w_cmd);
            let input = PlantInput {
                w_cmd: held,
                wind: wind_v,
                efficiency,
            };
            if options.log {
                log.push(log_row(&plant, &trajectory, t, &x, &input, &cmd));
            }
            if let Some(progress) = options.progress {
                let percent = 100 * j / total.max(1);
                if percent > last_percent {
                    last_percent = percent;
                    progress(j as f64 / total as f64);
                }
            }
        }
        let input = PlantInput {
            w_cmd: held,
            wind: wind_v,
            efficiency,
        };
        let forces = plant.rotor_forces(&x.w, &efficiency);
        metrics.accumulate(err, &forces, dt);
        ripple.push(&forces);
        tracking.push(distance(&x.p, &trajectory.position(t)));
        plant.step(&mut x, &input, dt);
        wind.advance();

        let t1 = (j + 1) as f64 * dt;
        err = trajectory.error(t1, &x.p);
        if let Some(why) = divergence(&x, err, divergence_error) {
            reason = Some(format!("{why} at t = {t1:.3} s"));
            t_end = t1;
            break;
        }
    }
    metrics.t_end = t_end;
    metrics.record_ripple(&ripple);
    metrics.record_tracking(&tracking);
    if let Some(progress) = options.progress {
        progress(1.0);
    }
    Ok(RunResult {
        metrics,
        diverged: reason.is_some(),
        reason,
        log,
    })
}

/// Why the state counts as diverged, if it does.
fn divergence<const N: usize>(x: &PlantState<N>, err: f64, limit: f64) -> Option<String> {
    if !x.is_finite() {
        return Some("non-finite plant state".to_string());
    }
    // A NaN error counts as beyond the limit.
    if err.is_nan() || err > limit {
        return Some(format!(
            "tracking error {} m exceeds divergence_error {} m",
            quadctl_spec::shown::fixed(err, 3),
            quadctl_spec::shown::number(limit)
        ));
    }
    for (name, a) in [("roll", x.eta[0]), ("pitch", x.eta[1])] {
        if a.abs() > MAX_TILT {
            return Some(format!("{name} {a:.3} rad beyond ±{MAX_TILT} rad"));
        }
    }
    None
}

fn log_row<const N: usize>(
    plant: &Plant<N>,
    trajectory: &AnyTrajectory,
    t: f64,
    x: &PlantState<N>,
    input: &PlantInput<N>,
    cmd: &Command<f64, N>,
) -> LogRow {
    let acc = plant.accelerations(x, input);
    let (tr, ro) = (&cmd.translation, &cmd.rotation);
    let u_t = sub3(&tr.u_mpc, &tr.d_hat);
    let u_r = sub3(&ro.u_mpc, &ro.d_hat);
    LogRow {
        t,
        p: x.p,
        v: x.v,
        eta: x.eta,
        omega: x.omega,
        w: Rotors::from_array(x.w),
        w_cmd: Rotors::from_array(input.w_cmd),
        f: Rotors::from_array(plant.rotor_forces(&x.w, &input.efficiency)),
        wind: input.wind,
        err: trajectory.error(t, &x.p),
        setpoint: trajectory.position(t),
        eta_c: cmd.eta_c,
        thrust: cmd.thrust,
        moment: cmd.moment,
        u_t,
        u_r,
        d_t: sub3(&acc.v_dot, &u_t),
        d_r: sub3(&acc.eta_ddot, &u_r),
        d_hat_t: tr.d_hat,
        d_hat_r: ro.d_hat,
        alpha1_t: tr.alpha1,
        alpha1_r: ro.alpha1,
        sigma_t: tr.sigma,
        sigma_r: ro.sigma,
        command_status: cmd.status,
        status_t: tr.status,
        status_r: ro.status,
        saturated: cmd.saturated,
        preview_mismatch: cmd.preview_mismatch,
    }
}
