//! Agile tracking on the hummingbird (specs/hummingbird.toml): the acceleration feed-forward
//! flies the fast circle within its target, `check`'s prediction is confirmed by the flight,
//! the paper's law keeps its over-shoot (and the prediction sees it), and a yaw set-point is
//! tracked the short way round.
//!
//! Errors are time-indexed, |p − s_p(t)|, over t ≥ 2 s, as docs/fly-your-own-vehicle.md reports
//! them.

use std::path::PathBuf;

use quadctl_codegen::design::tracking::{self, Circle, TrackingPrediction};
use quadctl_host::InMemoryLaw;
use quadctl_runtime::ObserverKind;
use quadctl_sim::{run, LogRow, RunOptions};
use quadctl_spec::{Feedforward, Scenario, Spec};

/// The error is read from this time on, s (the start-up from level attitude is not tracking).
const FROM: f64 = 2.0;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn spec() -> Spec {
    quadctl_spec::load_spec(&root().join("specs/hummingbird.toml")).expect("hummingbird spec")
}

fn scenario(name: &str) -> Scenario {
    let path = root().join("specs/scenarios").join(name);
    quadctl_spec::load_scenario(&path).expect("scenario")
}

fn fly(spec: &Spec, scenario: &Scenario, observer: ObserverKind) -> Vec<LogRow> {
    let law = InMemoryLaw::new(spec).expect("design");
    let mut controller = law.build::<4>(observer).unwrap();
    let options = RunOptions {
        log: true,
        ..Default::default()
    };
    let flight = run(&mut controller, scenario, &options).expect("flight");
    assert!(!flight.diverged, "{}: diverged", scenario.name);
    flight.log
}

/// RMS and max of the time-indexed error over t ≥ FROM, m.
fn tracking(log: &[LogRow]) -> (f64, f64) {
    let errors: Vec<f64> = log
        .iter()
        .filter(|r| r.t >= FROM)
        .map(|r| {
            let d = [0, 1, 2].map(|i| r.p[i] - r.setpoint[i]);
            (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
        })
        .collect();
    let rms = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt();
    (rms, errors.iter().copied().fold(0.0, f64::max))
}

fn circle() -> Circle {
    Circle {
        radius: 1.5,
        rate: core::f64::consts::FRAC_PI_2,
    }
}

fn predict(spec: &Spec) -> TrackingPrediction {
    let design = quadctl_codegen::design(spec).expect("design");
    tracking::predict_circle(
        &design,
        circle(),
        spec.analysis.rotor_time_constant,
        spec.analysis.delay,
    )
    .expect("a circle the prediction takes")
    .expect("the loop settles on the circle")
}

/// Within 20 % of the flight.
fn confirmed(predicted: f64, flown: f64) -> bool {
    (predicted - flown).abs() <= 0.2 * flown
}

#[test]
fn the_fast_circle_is_tracked_within_4_cm_and_check_predicts_it() {
    let spec = spec();
    assert_eq!(spec.inversion.feedforward, Feedforward::Acceleration);
    let circle = scenario("hummingbird-circle.toml");
    for observer in [ObserverKind::None, ObserverKind::Astsmdo] {
        let (rms, max) = tracking(&fly(&spec, &circle, observer));
        assert!(rms <= 0.04, "{observer:?}: {rms} m RMS (max {max} m)");
    }
    let (flown, _) = tracking(&fly(&spec, &circle, ObserverKind::None));
    let predicted = predict(&spec);
    assert!(
        confirmed(predicted.rms, flown),
        "predicted {} m RMS, flown {flown} m",
        predicted.rms
    );
}

#[test]
fn the_papers_law_overshoots_the_circle_as_predicted() {
    let mut spec = spec();
    spec.inversion.feedforward = Feedforward::None;
    spec.inversion.feedforward_lead = 0.0;
    let (flown, _) = tracking(&fly(
        &spec,
        &scenario("hummingbird-circle.toml"),
        ObserverKind::None,
    ));
    let p = predict(&spec);
    assert!(
        confirmed(p.rms, flown),
        "predicted {} m, flown {flown} m",
        p.rms
    );
    // Wide and ahead, as flown: the preview is tracked through a lag the model does not have.
    assert!(p.amplitude_ratio > 1.05 && p.lead > 0.0, "{p:?}");
    // And the feed-forward is what closes the gap: several times better on the same vehicle.
    let (with_feedforward, _) = tracking(&fly(
        &self::spec(),
        &scenario("hummingbird-circle.toml"),
        ObserverKind::None,
    ));
    assert!(
        with_feedforward * 4.0 < flown,
        "{with_feedforward} vs {flown}"
    );
}

#[test]
fn the_attitude_lag_check_prints_is_the_lead_that_tracks_best() {
    let spec = spec();
    let design = quadctl_codegen::design(&spec).expect("design");
    let lag = tracking::attitude_lag(&design, spec.analysis.rotor_time_constant).expect("lag");
    // The lead nearest the lag beats leads half and twice as long, on the prediction.
    let rms_at = |lead: f64| {
        let mut s = spec.clone();
        s.inversion.feedforward_lead = lead;
        predict(&s).rms
    };
    let best = rms_at(lag);
    assert!(
        best < rms_at(lag / 2.0) && best < rms_at(lag * 2.0),
        "lag {lag} s"
    );
}

#[test]
fn wind_and_payload_are_rejected_within_3_cm_with_the_observer() {
    let spec = spec();
    for name in ["hummingbird-wind.toml", "hummingbird-payload.toml"] {
        let scenario = scenario(name);
        let (rms, _) = tracking(&fly(&spec, &scenario, ObserverKind::Astsmdo));
        assert!(rms <= 0.03, "{name}: {rms} m");
        // The MPC alone has no integral action: the observer is what holds the point.
        let (alone, _) = tracking(&fly(&spec, &scenario, ObserverKind::None));
        assert!(alone > 5.0 * rms, "{name}: {alone} m alone vs {rms} m");
    }
}

/// The wrapped difference a − b, in (−π, π].
fn wrapped(a: f64, b: f64) -> f64 {
    let e = a - b;
    e.sin().atan2(e.cos())
}

#[test]
fn a_yaw_facing_the_velocity_is_tracked_on_the_circle() {
    let spec = spec();
    let scenario = scenario("hummingbird-circle-yaw.toml");
    let log = fly(&spec, &scenario, ObserverKind::None);
    let (rms, _) = tracking(&log);
    assert!(rms <= 0.05, "{rms} m");
    // The heading turns with the velocity (−t·ω here: x = r·sin ωt, y = r·cos ωt), unwrapped
    // through several turns, and the vehicle follows it within a tenth of a radian.
    let last = log.last().expect("rows");
    assert!(
        last.eta[2] < -3.0 * core::f64::consts::PI,
        "{}",
        last.eta[2]
    );
    for r in log.iter().filter(|r| r.t >= FROM) {
        let psi_d = -circle().rate * r.t;
        let e = wrapped(r.eta[2], psi_d);
        assert!(e.abs() < 0.1, "t {}: yaw error {e} rad", r.t);
    }
}

#[test]
fn a_heading_across_pi_is_reached_the_short_way() {
    let spec = spec();
    let mut scenario = scenario("hummingbird-wind.toml");
    scenario.wind.mean = [0.0; 3];
    scenario.duration = 5.0;
    // Start at ψ = −3 rad and ask for +3 rad: 0.28 rad the short way across ±π, not 6 rad back.
    scenario.initial = quadctl_spec::InitialState::Explicit {
        p: [0.0, 0.0, 1.0],
        v: [0.0; 3],
        eta: [0.0, 0.0, -3.0],
        omega: [0.0; 3],
    };
    scenario.yaw = quadctl_spec::YawSetpoint::Constant(3.0);
    let log = fly(&spec, &scenario, ObserverKind::None);
    let last = log.last().expect("rows");
    // Unwrapped, the measured yaw went down past −π: to 3 − 2π.
    let target = 3.0 - 2.0 * core::f64::consts::PI;
    assert!((last.eta[2] - target).abs() < 0.01, "{}", last.eta[2]);
    assert!(
        log.iter().all(|r| r.eta[2] <= -3.0 + 1e-9),
        "it turned the long way"
    );
}

#[test]
fn a_yaw_set_point_no_heading_could_be_holds_the_measured_heading_and_says_so() {
    use quadctl_runtime::{Controller as _, Measurement};
    let spec = spec();
    let mut controller = InMemoryLaw::new(&spec)
        .expect("design")
        .build::<4>(ObserverKind::None)
        .unwrap();
    let m = Measurement {
        p: [0.0, 0.0, 1.0],
        v: [0.0; 3],
        eta: [0.0, 0.0, 0.4],
        omega: [0.0; 3],
    };
    let preview = vec![[0.0, 0.0, 1.0]; controller.preview_len() + 1];
    let yaw = |psi: f64| vec![psi; preview.len()];
    let good = controller.step_with_yaw(&m, &preview, &yaw(0.7));
    assert!(!good.preview_mismatch);
    assert!((good.eta_c[2] - 0.7).abs() < 1e-12, "{:?}", good.eta_c);
    for psi in [f64::NAN, f64::INFINITY, -1e300, 1e7] {
        controller.reset();
        let cmd = controller.step_with_yaw(&m, &preview, &yaw(psi));
        assert!(cmd.preview_mismatch, "ψ_d = {psi}: not flagged");
        assert_eq!(
            cmd.eta_c[2], m.eta[2],
            "ψ_d = {psi}: the measured heading is held"
        );
        assert!(
            cmd.w_cmd.iter().all(|w| w.is_finite()),
            "ψ_d = {psi}: {cmd:?}"
        );
    }
}

#[test]
fn an_unstable_loop_predicts_no_circle_at_any_rate() {
    // The paper's vehicle is unstable at its 5 kg model mass with no delay (check says so): its
    // error on any circle grows, so no steady figure may be reported for it.
    let spec = quadctl_spec::load_spec(&root().join("specs/paper.toml")).expect("paper spec");
    let design = quadctl_codegen::design(&spec).expect("design");
    for rate in [0.0697, 1.0, 3.0, 100.0] {
        let p = tracking::predict_circle(&design, Circle { radius: 5.0, rate }, 0.0, 0)
            .expect("a circle the prediction takes");
        assert_eq!(p, None, "rate {rate}: {p:?}");
    }
}

#[test]
fn a_preview_point_the_feed_forward_cannot_use_holds_the_translation_and_keeps_the_rotors_on() {
    use quadctl_runtime::{Controller as _, Measurement, SolveStatus};
    let spec = spec();
    let lead = spec.feedforward_lead_samples() as usize;
    let law = InMemoryLaw::new(&spec).expect("design");
    let m = Measurement {
        p: [0.0, 0.0, 1.0],
        ..Measurement::default()
    };
    let hover = spec.vehicle.mass * spec.vehicle.gravity;
    let mut base = law.build::<4>(ObserverKind::None).unwrap();
    let good = base.step(&m, &vec![[0.0, 0.0, 1.0]; base.preview_len() + 1]);
    assert_eq!(good.translation.status, SolveStatus::Unconstrained);
    // Every point the feed-forward reads (s0, s1, s2 and the lead's three), non-finite or
    // absurdly far: the translational move is 0 and flagged, the thrust is the hover's.
    for row in [0, 1, 2, lead - 1, lead, lead + 1] {
        for bad in [f64::NAN, f64::INFINITY, 1e200] {
            let mut c = law.build::<4>(ObserverKind::None).unwrap();
            let mut preview = vec![[0.0, 0.0, 1.0]; c.preview_len() + 1];
            preview[row][0] = bad;
            let cmd = c.step(&m, &preview);
            let at = format!("row {row} = {bad}");
            assert_eq!(cmd.translation.status, SolveStatus::InvalidInput, "{at}");
            assert_eq!(cmd.translation.du, [0.0; 3], "{at}");
            assert!(
                (cmd.thrust - hover).abs() < 1e-9 * hover,
                "{at}: {}",
                cmd.thrust
            );
            assert!(cmd.w_cmd.iter().all(|w| *w > 0.0), "{at}: {:?}", cmd.w_cmd);
            assert_eq!(cmd.eta_c, [0.0; 3], "{at}");
        }
    }
}

/// A controller that sees the measured yaw as an estimator reports it: wrapped to (−π, π], or
/// unwrapped and `turns` whole turns on.
struct Heading<C> {
    inner: C,
    wrap: bool,
    turns: f64,
}

impl<C: quadctl_runtime::Controller> quadctl_runtime::Controller for Heading<C> {
    fn sample_time(&self) -> f64 {
        self.inner.sample_time()
    }
    fn preview_len(&self) -> usize {
        self.inner.preview_len()
    }
    fn step_with_yaw(
        &mut self,
        m: &quadctl_runtime::Measurement,
        preview: &[[f64; 3]],
        yaw: &[f64],
    ) -> quadctl_runtime::Command {
        let (pi, tau) = (core::f64::consts::PI, core::f64::consts::TAU);
        let mut m = *m;
        let offset = self.turns * tau;
        m.eta[2] = if self.wrap {
            (m.eta[2] + pi).rem_euclid(tau) - pi
        } else {
            m.eta[2] + offset
        };
        let yaw: Vec<f64> = yaw.iter().map(|y| y + offset).collect();
        self.inner.step_with_yaw(&m, preview, &yaw)
    }
    fn reset(&mut self) {
        self.inner.reset();
    }
}

#[test]
fn a_wrapped_and_an_unwrapped_yaw_fly_alike_for_ever() {
    // The circle facing its velocity turns through ±π four times in 15 s. Measured wrapped to
    // (−π, π], as an estimator reports it, or unwrapped 10⁵ turns on (past a week of turning),
    // it flies as the simulator's own unwrapped heading does: the observer sees no turn as
    // motion.
    let spec = spec();
    let scenario = scenario("hummingbird-circle-yaw.toml");
    let law = InMemoryLaw::new(&spec).expect("design");
    let fly = |wrap: bool, turns: f64| {
        let mut c = Heading {
            inner: law.build::<4>(ObserverKind::Astsmdo).unwrap(),
            wrap,
            turns,
        };
        let options = RunOptions {
            log: true,
            ..Default::default()
        };
        let flight = run(&mut c, &scenario, &options).expect("flight");
        assert!(!flight.diverged, "wrap {wrap}, turns {turns}: diverged");
        flight.log
    };
    let plain = fly(false, 0.0);
    let (rms, _) = tracking(&plain);
    // The samples just after the heading passes ±π (where the reduced heading jumps a turn).
    let turn = |psi: f64| ((psi + core::f64::consts::PI) / core::f64::consts::TAU).floor();
    let crossings: Vec<usize> = (1..plain.len())
        .filter(|&k| turn(plain[k - 1].eta[2]) != turn(plain[k].eta[2]))
        .collect();
    assert!(
        crossings.len() >= 3,
        "the heading passes ±π {} times",
        crossings.len()
    );
    // |d̂_r,ψ| before the heading first passes ±π (after the start) and from then on.
    let first = crossings[0];
    assert!(first > 150, "the first crossing at sample {first}");
    let peaks = |log: &[LogRow]| {
        let peak = |rows: &[LogRow]| rows.iter().map(|r| r.d_hat_r[2].abs()).fold(0.0, f64::max);
        (peak(&log[100..first]), peak(&log[first..]))
    };
    for (wrap, turns, log) in [
        (false, 0.0, plain.clone()),
        (true, 0.0, fly(true, 0.0)),
        (false, 1e5, fly(false, 1e5)),
    ] {
        let (other, _) = tracking(&log);
        assert!(
            (other - rms).abs() <= 0.02 * rms,
            "wrap {wrap}, turns {turns}: {other} vs {rms} m"
        );
        let (before, after) = peaks(&log);
        assert!(
            after <= 2.0 * before,
            "wrap {wrap}, turns {turns}: the yaw estimate grows to {after} once the heading \
             passes ±π (at most {before} before)"
        );
    }
}
