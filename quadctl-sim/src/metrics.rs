//! Flight metrics of Section 4 of the paper: ISE, IAE, E_r and the per-rotor integrals, plus
//! the rotor thrust ripple and the time-indexed tracking error.
//!
//! Integrals use the left rectangle rule at the plant step dt: each step contributes
//! (value at the step's start)·dt, so a run of N steps sums the states x₀ … x_{N−1}.
//!
//! Ripple: for each rotor i, ripple_i is the RMS over the plant steps t ≥ [`RIPPLE_START`] of
//! fᵢ(t) − f̄ᵢ(t), where f̄ᵢ(t) is the mean of fᵢ over the centred window
//! [t − W/2, t + W/2], W = [`RIPPLE_WINDOW`] (trapezoidal mean of the plant-step samples, so a
//! force linear in t has f̄ = f and a sinusoid with whole periods per window has f̄ = its mean).
//! It sees the high-frequency part of the force (chattering), not the slow manoeuvre. The
//! samples are the integrals' (the forces at each step's start, at the plant rate, from the
//! truth), and [`RippleMeter`] computes it streaming, keeping one window of forces.
//! A step is scored only when its whole window lies inside the flight, so the last W/2 of a
//! flight (or of a diverged one, up to its divergence) is not scored; a flight too short to
//! score any step has ripple 0 with [`Metrics::ripple_samples`] = 0 ("not measured",
//! [`Metrics::ripple_measured`] is `None`).
//!
//! Time-indexed tracking: the RMS and the largest of |p(t) − s_p(t)|, the 3-D distance to the
//! set-point of the same instant, over the plant steps t ≥ `tracking_from` (the scenario's
//! `metrics.tracking_from`), sampled as the integrals are (each step's start). Unlike the
//! paper's circle error (the distance to the orbit whatever the time), it sees a vehicle that
//! lags or leads along the path. [`TrackingMeter`] computes it; a flight that ends before
//! `tracking_from` has [`Metrics::tracking_samples`] = 0 and
//! [`Metrics::tracking_measured`] `None`.

use crate::counts::SampleCounts;
use crate::error::{non_negative, positive, SimError};
use crate::rotors::Rotors;

/// Time from which the ripple is scored, s (the paper's transients are over by then).
pub const RIPPLE_START: f64 = 20.0;
/// Width of the ripple's centred averaging window, s.
pub const RIPPLE_WINDOW: f64 = 1.0;

/// The metrics of one run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Metrics {
    /// ISE = ∫ err² dt, m²·s.
    pub ise: f64,
    /// IAE = ∫ |err| dt, m·s.
    pub iae: f64,
    /// E_r = ∫ Σᵢ |fᵢ| dt, N·s.
    pub er: f64,
    /// f1..fN = ∫ |fᵢ| dt, N·s, one per rotor.
    pub rotor: Rotors,
    /// Largest error seen, m.
    pub max_error: f64,
    /// Time flown, s (the duration, or the time of divergence).
    pub t_end: f64,
    /// Thrust ripple of the worst rotor, N: the largest of [`Metrics::ripple_rotor`]
    /// (0 when not measured, see [`Metrics::ripple_samples`]).
    pub ripple: f64,
    /// Thrust ripple per rotor, N: RMS of fᵢ minus its centred-window mean (module docs).
    pub ripple_rotor: Rotors,
    /// Plant steps the ripple was scored over; 0 means the flight was too short to measure it.
    pub ripple_samples: u64,
    /// RMS of the time-indexed tracking error |p(t) − s_p(t)| from `tracking_from`, m (module
    /// docs; 0 when not measured, see [`Metrics::tracking_samples`]).
    pub tracking_rms: f64,
    /// Largest time-indexed tracking error from `tracking_from`, m (0 when not measured).
    pub tracking_max: f64,
    /// Plant steps the tracking error was scored over; 0 means the flight ended before
    /// `tracking_from`.
    pub tracking_samples: u64,
    /// Failed solves, iteration-limit hits, invalid measurements and clipped commands over the
    /// controller samples ([`crate::counts`]).
    pub counts: SampleCounts,
}

impl Metrics {
    /// Zero metrics of a vehicle of `rotors` rotors.
    pub fn new(rotors: usize) -> Self {
        Metrics {
            rotor: Rotors::zeros(rotors),
            ripple_rotor: Rotors::zeros(rotors),
            ..Metrics::default()
        }
    }

    /// Add one plant step of length `dt` with tracking error `err` (m) and rotor forces
    /// `forces` (N) taken at the step's start.
    #[inline]
    pub fn accumulate(&mut self, err: f64, forces: &[f64], dt: f64) {
        let e = err.abs();
        self.ise += e * e * dt;
        self.iae += e * dt;
        for (acc, f) in self.rotor.iter_mut().zip(forces) {
            let a = f.abs() * dt;
            *acc += a;
            self.er += a;
        }
        if e > self.max_error {
            self.max_error = e;
        }
    }

    /// Copy a meter's ripple into `ripple`, `ripple_rotor` and `ripple_samples`.
    pub fn record_ripple(&mut self, meter: &RippleMeter) {
        self.ripple_rotor = meter.ripple_rotor();
        self.ripple = meter.ripple();
        self.ripple_samples = meter.samples();
    }

    /// The worst rotor's ripple, N, or `None` when no step was scored (a short flight).
    pub fn ripple_measured(&self) -> Option<f64> {
        (self.ripple_samples > 0).then_some(self.ripple)
    }

    /// Copy a meter's figures into `tracking_rms`, `tracking_max` and `tracking_samples`.
    pub fn record_tracking(&mut self, meter: &TrackingMeter) {
        self.tracking_rms = meter.rms();
        self.tracking_max = meter.max();
        self.tracking_samples = meter.samples();
    }

    /// The time-indexed tracking error's (RMS, max), m, or `None` when no step was scored
    /// (the flight ended before `tracking_from`).
    pub fn tracking_measured(&self) -> Option<(f64, f64)> {
        (self.tracking_samples > 0).then_some((self.tracking_rms, self.tracking_max))
    }
}

/// Streaming time-indexed tracking error (module docs): feed it |p − s_p(t)| of every plant
/// step, in order from step 0, with [`TrackingMeter::push`]; step j (t = j·dt) is scored when
/// t ≥ `from` − 1e-9·dt.
#[derive(Debug, Clone)]
pub struct TrackingMeter {
    /// First step index scored.
    first: u64,
    /// Steps pushed so far.
    pushed: u64,
    /// Σ d² over the scored steps.
    squares: f64,
    /// Largest d scored.
    max: f64,
    /// Steps scored.
    scored: u64,
}

impl TrackingMeter {
    /// A meter for plant step `dt` (s, > 0) scoring from `from` (s, ≥ 0).
    pub fn new(dt: f64, from: f64) -> Result<Self, SimError> {
        let dt = positive("dt", dt)?;
        let from = non_negative("metrics.tracking_from", from)?;
        let first = (from / dt - 1e-9).ceil().max(0.0);
        // Beyond u64 no flight reaches it; saturate rather than wrap.
        let first = if first >= u64::MAX as f64 {
            u64::MAX
        } else {
            first as u64
        };
        Ok(TrackingMeter {
            first,
            pushed: 0,
            squares: 0.0,
            max: 0.0,
            scored: 0,
        })
    }

    /// Add the next plant step's distance to the set-point, m (a NaN counts as the largest).
    #[inline]
    pub fn push(&mut self, distance: f64) {
        let j = self.pushed;
        self.pushed += 1;
        if j < self.first {
            return;
        }
        self.squares += distance * distance;
        if distance.is_nan() || distance > self.max {
            self.max = distance;
        }
        self.scored += 1;
    }

    /// RMS of the scored distances, m (0 while nothing is scored).
    pub fn rms(&self) -> f64 {
        if self.scored == 0 {
            return 0.0;
        }
        libm::sqrt(self.squares / self.scored as f64)
    }

    /// Largest scored distance, m (0 while nothing is scored).
    pub fn max(&self) -> f64 {
        self.max
    }

    /// Steps scored so far.
    pub fn samples(&self) -> u64 {
        self.scored
    }

    /// The fewest plant steps a flight needs for one step to be scored.
    pub fn steps_to_score(&self) -> u64 {
        self.first.saturating_add(1)
    }
}

/// Longest ripple window accepted, in plant steps (its ring holds this many force samples).
const MAX_WINDOW_STEPS: f64 = 1e7;

/// Streaming rotor thrust ripple (module docs): feed it the rotor forces of every plant step
/// with [`RippleMeter::push`]; memory is one window of forces, whatever the flight's length.
///
/// Step j (t = j·dt) is scored once step j + h has been pushed, h = round(W/(2·dt)) ≥ 1, with
/// f̄ = trapezoidal mean of steps j − h ..= j + h; it is scored if t ≥ start − 1e-9·dt and
/// j ≥ h.
#[derive(Debug, Clone)]
pub struct RippleMeter {
    /// Half-window, plant steps.
    half: u64,
    /// First step index that may be scored.
    first: u64,
    /// The last 2h + 1 force samples; step j sits at j mod (2h + 1).
    ring: Vec<Rotors>,
    /// Sum of the ring's samples per rotor.
    sum: Rotors,
    /// Steps pushed so far.
    pushed: u64,
    /// Σ (f − f̄)² over the scored steps, per rotor.
    squares: Rotors,
    /// Steps scored.
    scored: u64,
}

impl RippleMeter {
    /// A meter of `rotors` rotors for plant step `dt` (s), scoring from `start` (s, ≥ 0) with a
    /// centred window of `window` (s, > 0). The window is rounded to an even number of steps,
    /// at least 2.
    pub fn new(rotors: usize, dt: f64, start: f64, window: f64) -> Result<Self, SimError> {
        let dt = positive("dt", dt)?;
        let start = non_negative("ripple start", start)?;
        let window = positive("ripple window", window)?;
        let half = (window / (2.0 * dt)).round().max(1.0);
        if half > MAX_WINDOW_STEPS / 2.0 {
            return Err(SimError::InvalidParameter {
                name: "ripple window",
                value: window,
                expected: "at most 1e7 plant steps",
            });
        }
        let first = (start / dt - 1e-9).ceil().max(0.0);
        // Beyond u64 no flight reaches it; saturate rather than wrap.
        let first = if first >= u64::MAX as f64 {
            u64::MAX
        } else {
            first as u64
        };
        let half = half as u64;
        Ok(RippleMeter {
            half,
            first,
            ring: vec![Rotors::zeros(rotors); (2 * half + 1) as usize],
            sum: Rotors::zeros(rotors),
            pushed: 0,
            squares: Rotors::zeros(rotors),
            scored: 0,
        })
    }

    /// A meter of `rotors` rotors with the defaults [`RIPPLE_START`] and [`RIPPLE_WINDOW`].
    pub fn with_defaults(rotors: usize, dt: f64) -> Result<Self, SimError> {
        Self::new(rotors, dt, RIPPLE_START, RIPPLE_WINDOW)
    }

    /// Add the rotor forces (N) of the next plant step, one per rotor of the meter (extra
    /// values are ignored, missing ones read as 0); scores the step h steps back when its
    /// window is complete.
    #[inline]
    pub fn push(&mut self, forces: &[f64]) {
        let len = self.ring.len();
        let j = self.pushed;
        let slot = (j % len as u64) as usize;
        let mut new = Rotors::zeros(self.sum.len());
        for (n, f) in new.iter_mut().zip(forces) {
            *n = *f;
        }
        let old = core::mem::replace(&mut self.ring[slot], new);
        for ((s, f), o) in self.sum.iter_mut().zip(new.iter()).zip(old.iter()) {
            *s += f - o;
        }
        self.pushed += 1;
        if slot == len - 1 {
            // Once per window, an exact sum so rounding cannot build up over a long flight.
            self.sum = self.ring.iter().fold(Rotors::zeros(new.len()), |mut s, f| {
                for (a, b) in s.iter_mut().zip(f.iter()) {
                    *a += b;
                }
                s
            });
        }
        if j < 2 * self.half {
            return;
        }
        let centre = j - self.half;
        if centre < self.first {
            return;
        }
        let oldest = self.ring[(slot + 1) % len];
        let c = self.ring[(centre % len as u64) as usize];
        let span = (2 * self.half) as f64;
        for i in 0..new.len() {
            let mean = (self.sum[i] - 0.5 * (oldest[i] + new[i])) / span;
            let d = c[i] - mean;
            self.squares[i] += d * d;
        }
        self.scored += 1;
    }

    /// Ripple per rotor, N (0 while nothing is scored).
    pub fn ripple_rotor(&self) -> Rotors {
        let mut r = Rotors::zeros(self.squares.len());
        if self.scored == 0 {
            return r;
        }
        let n = self.scored as f64;
        for (r, s) in r.iter_mut().zip(self.squares.iter()) {
            *r = libm::sqrt(s / n);
        }
        r
    }

    /// The worst rotor's ripple, N (0 while nothing is scored).
    pub fn ripple(&self) -> f64 {
        self.ripple_rotor().iter().copied().fold(0.0, f64::max)
    }

    /// Steps scored so far.
    pub fn samples(&self) -> u64 {
        self.scored
    }

    /// The fewest plant steps a flight needs for one step to be scored.
    pub fn steps_to_score(&self) -> u64 {
        self.first.max(self.half).saturating_add(self.half + 1)
    }
}

/// A metric a flight is too short to score.
#[derive(Debug, Clone, PartialEq)]
pub struct Unscored {
    /// Its name as the tables print it (`thrust ripple`, `tracking RMS / max`).
    pub metric: &'static str,
    /// Its window (`from t = 20 s, with a centred 1 s mean`).
    pub window: String,
    /// The shortest flight that scores it, s.
    pub needs: f64,
}

/// The metrics with a window that a flight of `duration` s at plant step `dt` does not reach,
/// the time-indexed tracking error scored from `tracking_from` s: the ripple (from
/// [`RIPPLE_START`], a step scored once its [`RIPPLE_WINDOW`] is flown) and the tracking error.
/// Invalid steps or times give the meters' errors.
pub fn unscored(duration: f64, dt: f64, tracking_from: f64) -> Result<Vec<Unscored>, SimError> {
    let steps = (non_negative("duration", duration)? / positive("dt", dt)?).round();
    let ripple = RippleMeter::with_defaults(4, dt)?;
    TrackingMeter::new(dt, tracking_from)?;
    // In f64: the meter's step count saturates for a start no flight reaches (1e308 s), and
    // past f64 (1e308 / 1e-3) the start itself is the flight it needs.
    let tracking_steps = (tracking_from / dt - 1e-9).ceil().max(0.0) + 1.0;
    let tracking_needs = if tracking_steps.is_finite() {
        tracking_steps * dt
    } else {
        tracking_from
    };
    let ripple_steps = ripple.steps_to_score() as f64;
    let mut out = Vec::new();
    for (metric, window, needed, needs) in [
        (
            "thrust ripple",
            format!("from t = {RIPPLE_START} s, with a centred {RIPPLE_WINDOW} s mean"),
            ripple_steps,
            ripple_steps * dt,
        ),
        (
            "tracking RMS / max",
            format!(
                "from t = {} s (metrics.tracking_from)",
                quadctl_spec::shown::number(tracking_from)
            ),
            tracking_steps,
            tracking_needs,
        ),
    ] {
        if steps < needed {
            out.push(Unscored {
                metric,
                window,
                needs,
            });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 1e-3;

    /// Feed `steps` plant steps of `f(t)` and return the meter.
    fn meter(steps: u64, f: impl Fn(f64) -> [f64; 4]) -> RippleMeter {
        let mut m = RippleMeter::with_defaults(4, DT).unwrap();
        for j in 0..steps {
            m.push(&f(j as f64 * DT));
        }
        m
    }

    fn sine(a: f64, hz: f64, t: f64) -> f64 {
        a * libm::sin(2.0 * core::f64::consts::PI * hz * t + 0.3)
    }

    #[test]
    fn constant_force_has_no_ripple() {
        let m = meter(40_000, |_| [17.0, 16.5, 0.0, 30.25]);
        assert!(m.samples() > 0);
        assert_eq!(*m.ripple_rotor(), [0.0; 4]);
        assert_eq!(m.ripple(), 0.0);
    }

    #[test]
    fn sinusoid_with_whole_periods_per_window_gives_amplitude_over_root_two() {
        for (a, hz) in [(2.0, 2.0), (0.5, 5.0), (1.0, 13.0)] {
            let m = meter(40_000, |t| [17.0 + sine(a, hz, t); 4]);
            let want = a / core::f64::consts::SQRT_2;
            for r in m.ripple_rotor().iter() {
                assert!((r - want).abs() < 0.01 * want, "{hz} Hz: {r} vs {want}");
            }
        }
    }

    #[test]
    fn slow_ramp_is_removed_by_the_centred_mean() {
        // 17 N rising 0.5 N/s, and a slow 0.05 Hz swing of 3 N (nearly linear over 1 s).
        let m = meter(60_000, |t| {
            [
                17.0 + 0.5 * t,
                17.0 - 0.2 * t,
                17.0,
                17.0 + sine(3.0, 0.05, t),
            ]
        });
        let r = m.ripple_rotor();
        assert!(r[0] < 1e-9 && r[1] < 1e-9 && r[2] == 0.0, "{r:?}");
        // The swing's curvature leaves (2π·0.05)²·3/24 ≈ 0.012 N at most.
        assert!(r[3] < 0.015, "{r:?}");
    }

    #[test]
    fn ripple_is_the_worst_rotors() {
        let m = meter(30_000, |t| {
            [
                17.0 + sine(0.1, 5.0, t),
                17.0 + sine(1.0, 5.0, t),
                17.0 + sine(0.4, 2.0, t),
                17.0,
            ]
        });
        let r = m.ripple_rotor();
        assert_eq!(m.ripple(), r[1]);
        assert!((r[1] - 1.0 / core::f64::consts::SQRT_2).abs() < 0.01);
        assert!(r[0] < r[2] && r[2] < r[1] && r[3] == 0.0, "{r:?}");
        let mut metrics = Metrics::default();
        metrics.record_ripple(&m);
        assert_eq!(metrics.ripple, r[1]);
        assert_eq!(metrics.ripple_rotor, r);
        assert_eq!(metrics.ripple_measured(), Some(r[1]));
    }

    #[test]
    fn only_steps_from_the_start_with_a_whole_window_are_scored() {
        // Steps 20 000 ..= 29 499 have their window [t − 0.5, t + 0.5] inside 0 ..= 29 999.
        let m = meter(30_000, |_| [1.0; 4]);
        assert_eq!(m.samples(), 9_500);
        // A burst before 20 s (and outside every scored window) does not count.
        let m = meter(30_000, |t| {
            [if t < 19.0 {
                1.0 + sine(5.0, 5.0, t)
            } else {
                1.0
            }; 4]
        });
        assert_eq!(m.ripple(), 0.0);
    }

    #[test]
    fn a_short_flight_is_not_measured() {
        for steps in [0, 2_000, 20_000, 20_500] {
            let m = meter(steps, |t| [sine(1.0, 5.0, t); 4]);
            assert_eq!(m.samples(), 0, "{steps}");
            assert_eq!(m.ripple(), 0.0);
            let mut metrics = Metrics::default();
            metrics.record_ripple(&m);
            assert_eq!(metrics.ripple_measured(), None);
        }
        assert_eq!(meter(20_501, |_| [0.0; 4]).samples(), 1);
        assert_eq!(meter(0, |_| [0.0; 4]).steps_to_score(), 20_501);
    }

    #[test]
    fn unscored_names_the_metrics_a_short_flight_does_not_reach() {
        let names = |d: f64, from: f64| -> Vec<&'static str> {
            unscored(d, DT, from)
                .unwrap()
                .into_iter()
                .map(|u| u.metric)
                .collect()
        };
        assert_eq!(names(15.0, 2.0), ["thrust ripple"]);
        assert_eq!(names(1.0, 2.0), ["thrust ripple", "tracking RMS / max"]);
        assert!(names(20.501, 2.0).is_empty());
        assert_eq!(names(20.5, 2.0), ["thrust ripple"]);
        assert_eq!(names(100.0, 100.0), ["tracking RMS / max"]);
        let u = &unscored(15.0, DT, 2.0).unwrap()[0];
        assert!(
            (u.needs - 20.501).abs() < 1e-9 && u.window.contains("20 s"),
            "{u:?}"
        );
        // Exactly as the meters score: a flight of the needed steps scores one.
        let mut t = TrackingMeter::new(DT, 2.0).unwrap();
        for _ in 0..t.steps_to_score() {
            t.push(1.0);
        }
        assert_eq!(t.samples(), 1);
        assert!(unscored(1.0, 0.0, 2.0).is_err());
        // A start no flight reaches: the flight it needs is that start, not a saturated count.
        let u = &unscored(1.0, DT, 1e308).unwrap()[1];
        assert!(
            (u.needs / 1e308 - 1.0).abs() < 1e-12 && u.window.contains("t = 1e308 s"),
            "{u:?}"
        );
    }

    #[test]
    fn a_constant_offset_has_that_rms_and_max_from_the_start_time() {
        // 0.3 m off for the first 2 s (not scored), then 0.1 m: RMS = max = 0.1 m.
        let mut m = TrackingMeter::new(DT, 2.0).unwrap();
        for j in 0..5_000 {
            m.push(if j < 2_000 { 0.3 } else { 0.1 });
        }
        assert_eq!(m.samples(), 3_000);
        assert!((m.rms() - 0.1).abs() < 1e-12, "{}", m.rms());
        assert_eq!(m.max(), 0.1);
        // A sinusoidal distance a·|sin| over whole periods: RMS a/√2, max a.
        let mut m = TrackingMeter::new(DT, 0.0).unwrap();
        for j in 0..4_000 {
            let t = j as f64 * DT;
            m.push(0.4 * libm::sin(2.0 * core::f64::consts::PI * t).abs());
        }
        let want = 0.4 / core::f64::consts::SQRT_2;
        assert!((m.rms() - want).abs() < 1e-9, "{} vs {want}", m.rms());
        assert!((m.max() - 0.4).abs() < 1e-6);
        let mut metrics = Metrics::default();
        metrics.record_tracking(&m);
        assert_eq!(metrics.tracking_measured(), Some((m.rms(), m.max())));
    }

    #[test]
    fn a_flight_that_ends_before_the_start_time_is_not_measured() {
        let mut m = TrackingMeter::new(DT, 2.0).unwrap();
        for _ in 0..2_000 {
            m.push(1.0);
        }
        assert_eq!((m.samples(), m.rms(), m.max()), (0, 0.0, 0.0));
        let mut metrics = Metrics::default();
        metrics.record_tracking(&m);
        assert_eq!(metrics.tracking_measured(), None);
        // The step at exactly 2 s is the first scored.
        m.push(0.5);
        assert_eq!((m.samples(), m.max()), (1, 0.5));
        assert!(TrackingMeter::new(DT, -1.0).is_err());
        assert!(TrackingMeter::new(0.0, 1.0).is_err());
        assert!(TrackingMeter::new(DT, f64::NAN).is_err());
    }

    #[test]
    fn options_are_checked_and_the_window_is_rounded_to_whole_steps() {
        assert!(RippleMeter::new(4, DT, -1.0, 1.0).is_err());
        assert!(RippleMeter::new(4, DT, 20.0, 0.0).is_err());
        assert!(RippleMeter::new(4, 0.0, 20.0, 1.0).is_err());
        assert!(RippleMeter::new(4, 1e-9, 20.0, 1e3).is_err());
        // Start 0, window 0.2 s: the first scored step is the one at 0.1 s.
        let mut m = RippleMeter::new(4, DT, 0.0, 0.2).unwrap();
        for _ in 0..=200 {
            m.push(&[1.0; 4]);
        }
        assert_eq!(m.samples(), 1);
        assert_eq!(m.ring.len(), 201);
        // A window narrower than two steps is two steps.
        assert_eq!(RippleMeter::new(4, DT, 0.0, 1e-4).unwrap().ring.len(), 3);
    }
}
