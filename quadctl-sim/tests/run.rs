//! The closed-loop runner: metrics on analytic cases, clean ends, divergence, faults, logs.
// Axis-indexed loops over several arrays read better than zipped iterators here.
#![allow(clippy::needless_range_loop)]

mod common;

use std::cell::RefCell;

use quadctl_runtime::{Command, Controller, Measurement};
use quadctl_sim::{run, write_csv, LogRow, Plant, RunOptions, SimError};
use quadctl_spec::{InitialState, RotorFault, Scenario, Trajectory};

/// Commands fixed rotor speeds; records what it was given.
struct FixedController<const N: usize = 4> {
    w_cmd: [f64; N],
    ts: f64,
    hp: usize,
    measurements: Vec<Measurement>,
    preview_lens: Vec<usize>,
    first_preview: Vec<[f64; 3]>,
}

impl<const N: usize> FixedController<N> {
    fn new(w_cmd: [f64; N]) -> Self {
        FixedController {
            w_cmd,
            ts: 0.01,
            hp: 150,
            measurements: Vec::new(),
            preview_lens: Vec::new(),
            first_preview: Vec::new(),
        }
    }
    /// Exact hover for the scenario's true mass.
    fn hover(s: &Scenario) -> Self {
        Self::new(Plant::<N>::from_scenario(s).unwrap().hover_speeds())
    }
}

impl<const N: usize> Controller<f64, N> for FixedController<N> {
    fn sample_time(&self) -> f64 {
        self.ts
    }
    fn preview_len(&self) -> usize {
        self.hp
    }
    fn step_with_yaw(
        &mut self,
        m: &Measurement,
        preview: &[[f64; 3]],
        _: &[f64],
    ) -> Command<f64, N> {
        self.measurements.push(*m);
        self.preview_lens.push(preview.len());
        if self.first_preview.is_empty() {
            self.first_preview = preview.to_vec();
        }
        Command {
            w_cmd: self.w_cmd,
            ..Command::default()
        }
    }
    fn reset(&mut self) {}
}

fn logged() -> RunOptions<'static> {
    RunOptions {
        log: true,
        ..RunOptions::default()
    }
}

#[test]
fn constant_radial_offset_gives_ise_001t_and_iae_01t() {
    // Hover still at ρ = 5.1 m, z = 2 m next to the paper's orbit (r = 5, h = 2): the error
    // is 0.1 m at all times whatever the orbit's phase, so ISE = 0.01·T and IAE = 0.1·T.
    let mut s = common::calm_hover(20.0);
    s.trajectory = common::paper_scenario().trajectory;
    s.initial = InitialState::Explicit {
        p: [0.0, 5.1, 2.0],
        v: [0.0; 3],
        eta: [0.0; 3],
        omega: [0.0; 3],
    };
    let mut c = FixedController::<4>::hover(&s);
    let r = run(&mut c, &s, &RunOptions::default()).unwrap();
    let t = 20.0;
    assert!(!r.diverged, "{:?}", r.reason);
    assert!((r.metrics.t_end - t).abs() < 1e-12);
    // The hover drifts < 1e-9 m; the rectangle sum of 20 000 equal terms rounds at ~1e-12.
    assert!(
        (r.metrics.ise - 0.01 * t).abs() < 1e-9,
        "ISE {}",
        r.metrics.ise
    );
    assert!(
        (r.metrics.iae - 0.1 * t).abs() < 1e-8,
        "IAE {}",
        r.metrics.iae
    );
    assert!((r.metrics.max_error - 0.1).abs() < 1e-9);
    // Rotor effort: hover thrust m·g shared by four rotors.
    let mg = 5.0 * 9.81;
    assert!(
        (r.metrics.er - mg * t).abs() < 1e-6 * mg * t,
        "E_r {}",
        r.metrics.er
    );
    for f in r.metrics.rotor {
        assert!((f - mg * t / 4.0).abs() < 1e-6 * mg * t);
    }
}

/// A vehicle that holds s_p(0) while the orbit's set-point moves on is on the path all the
/// time but falls ever further behind along it: the paper's circle error (distance to the
/// orbit) stays 0, the time-indexed tracking error is the chord 2r·|sin(ωt/2)|.
#[test]
fn along_track_lag_is_seen_by_the_tracking_metric_and_not_by_the_circle_error() {
    let mut s = common::calm_hover(20.0);
    let (radius, rate) = (5.0, 0.1);
    s.trajectory = Trajectory::Circle {
        radius,
        height: 2.0,
        rate,
    };
    s.metrics.tracking_from = 2.0;
    let mut c = FixedController::<4>::hover(&s);
    // At rest at s_p(0) (on_trajectory would give it the orbit's velocity).
    s.initial = InitialState::Explicit {
        p: [0.0, radius, 2.0],
        v: [0.0; 3],
        eta: [0.0; 3],
        omega: [0.0; 3],
    };
    let r = run(&mut c, &s, &RunOptions::default()).unwrap();
    assert!(!r.diverged, "{:?}", r.reason);
    let m = &r.metrics;
    assert!(
        m.ise < 1e-12 && m.max_error < 1e-6,
        "ISE {} max {}",
        m.ise,
        m.max_error
    );
    // d(t) = 2r·sin(a·t), a = ω/2: mean of d² over [t0, T] in closed form.
    let (a, t0, t1) = (rate / 2.0, 2.0, 20.0);
    let mean_sin2 = 0.5 - ((2.0 * a * t1).sin() - (2.0 * a * t0).sin()) / (4.0 * a * (t1 - t0));
    let rms = 2.0 * radius * mean_sin2.sqrt();
    let (got_rms, got_max) = m.tracking_measured().expect("measured from 2 s");
    assert!((got_rms - rms).abs() < 1e-3 * rms, "RMS {got_rms} vs {rms}");
    // The largest chord is the last step's, at T − dt.
    let max = 2.0 * radius * (a * (t1 - s.dt)).sin();
    assert!((got_max - max).abs() < 1e-6, "max {got_max} vs {max}");
    assert_eq!(m.tracking_samples, 18_000);
    // The same flight scored from past its end is not measured.
    s.metrics.tracking_from = 25.0;
    let r = run(&mut c, &s, &RunOptions::default()).unwrap();
    assert_eq!(r.metrics.tracking_measured(), None);
}

#[test]
fn a_hover_controller_ends_cleanly_with_one_row_per_sample() {
    let s = common::calm_hover(2.0);
    let mut c = FixedController::<4>::hover(&s);
    let r = run(&mut c, &s, &logged()).unwrap();
    assert!(!r.diverged && r.reason.is_none());
    assert_eq!(r.log.len(), 200);
    assert_eq!(c.measurements.len(), 200);
    assert!((r.log[199].t - 1.99).abs() < 1e-12);
    assert!((r.metrics.t_end - 2.0).abs() < 1e-12);
    assert!(
        r.metrics.max_error < 1e-9,
        "max error {}",
        r.metrics.max_error
    );
    // The preview has H_p + 1 points.
    assert!(c.preview_lens.iter().all(|&n| n == 151));
    let mut csv = Vec::new();
    write_csv(&r.log, &mut csv).unwrap();
    let text = String::from_utf8(csv).unwrap();
    assert_eq!(text.lines().count(), 201);
    assert!(text.starts_with(&LogRow::header(4)));
}

#[test]
fn nonsense_commands_are_reported_diverged_without_panic() {
    let s = common::calm_hover(10.0);
    let mut c = FixedController::<4>::new([4000.0, 0.0, 0.0, 0.0]);
    let r = run(&mut c, &s, &logged()).unwrap();
    assert!(r.diverged);
    let reason = r.reason.expect("a reason");
    assert!(
        reason.contains("rad beyond") || reason.contains("error"),
        "{reason}"
    );
    assert!(r.metrics.t_end < 10.0);
    assert!(r.metrics.ise.is_finite() && r.metrics.er.is_finite());
    assert!(r
        .log
        .iter()
        .all(|row| row.values().iter().all(|v| v.is_finite())));
}

#[test]
fn a_nan_command_is_a_divergence_not_a_nan_downstream() {
    let s = common::calm_hover(1.0);
    let mut c = FixedController::<4>::new([f64::NAN; 4]);
    let r = run(&mut c, &s, &RunOptions::default()).unwrap();
    assert!(r.diverged);
    assert!(r.reason.unwrap().contains("non-finite rotor command"));
    assert!(r.metrics.ise.is_finite());
}

#[test]
fn sample_time_must_be_a_multiple_of_dt() {
    let s = common::calm_hover(1.0);
    let mut c = FixedController::<4>::hover(&s);
    c.ts = 0.0105;
    match run(&mut c, &s, &RunOptions::default()) {
        Err(SimError::StepMismatch { .. }) => {}
        other => panic!("expected StepMismatch, got {other:?}"),
    }
    c.ts = 0.03; // 0.03/0.001 = 29.999999999999996: an integer within 1e-9
    assert!(run(&mut c, &s, &RunOptions::default()).is_ok());
    let mut bad = s.clone();
    bad.dt = -1.0;
    assert!(run(&mut c, &bad, &RunOptions::default()).is_err());
}

#[test]
fn measurements_are_delayed_by_n_samples() {
    let mut s = common::paper_scenario();
    s.duration = 0.5;
    s.faults.delay_samples = 3;
    let mut c = FixedController::<4>::hover(&s);
    let r = run(&mut c, &s, &logged()).unwrap();
    // Before the first three samples: the first measurement; then the truth of k − 3.
    for k in 0..3 {
        assert_eq!(c.measurements[k].p, r.log[0].p);
    }
    for k in 3..r.log.len() {
        assert_eq!(c.measurements[k].p, r.log[k - 3].p, "sample {k}");
        assert_eq!(c.measurements[k].omega, r.log[k - 3].omega);
    }
}

#[test]
fn measurement_noise_has_its_standard_deviation() {
    // 1000 samples × 3 axes: the standard error of the estimated σ is 1.3 %; tolerance 8 %.
    let mut s = common::calm_hover(10.0);
    s.faults.noise = [0.05, 0.0, 0.0, 0.01];
    let mut c = FixedController::<4>::hover(&s);
    let r = run(&mut c, &s, &logged()).unwrap();
    let mut sp = 0.0;
    let mut sw = 0.0;
    for (m, row) in c.measurements.iter().zip(&r.log) {
        for i in 0..3 {
            sp += (m.p[i] - row.p[i]).powi(2);
            sw += (m.omega[i] - row.omega[i]).powi(2);
            assert_eq!(m.v[i], row.v[i]);
        }
    }
    let n = 3.0 * r.log.len() as f64;
    assert!(((sp / n).sqrt() / 0.05 - 1.0).abs() < 0.08);
    assert!(((sw / n).sqrt() / 0.01 - 1.0).abs() < 0.08);
}

#[test]
fn runs_are_reproducible_and_seeded() {
    let mut s = common::paper_scenario();
    s.duration = 1.0;
    let fly = |s: &Scenario| {
        let mut c = FixedController::<4>::hover(s);
        run(&mut c, s, &logged()).unwrap()
    };
    let (a, b) = (fly(&s), fly(&s));
    assert_eq!(a, b);
    s.seed = 2;
    let c = fly(&s);
    assert_ne!(a.log[50].wind, c.log[50].wind);
}

#[test]
fn the_log_holds_the_true_matched_disturbance() {
    // Nominal-mass (5 kg) hover commands on the 7 kg truth with u_t = 0: once the rotors
    // have settled (10 T_c), d_t,z = v̇_z = −Δm/(m+Δm)·g up to drag (|k_d·v/M| < 1e-3 here).
    let mut s = common::calm_hover(0.2);
    s.plant.delta_mass = 2.0;
    let w_nominal = (5.0 * 9.81 / (4.0 * 3.0e-6f64)).sqrt();
    let mut c = FixedController::<4>::new([w_nominal; 4]);
    let r = run(&mut c, &s, &logged()).unwrap();
    let row = &r.log[10];
    assert!(
        (row.d_t[2] + 2.0 / 7.0 * 9.81).abs() < 1e-2,
        "d_t {:?}",
        row.d_t
    );
    assert!(row.d_r.iter().all(|d| d.abs() < 1e-12), "d_r {:?}", row.d_r);
    // At t = 0 the rotors still spin at the true hover speed: no disturbance yet.
    assert!(r.log[0].d_t[2].abs() < 1e-9);
}

#[test]
fn a_rotor_fault_cuts_its_thrust_from_its_time() {
    let mut s = common::calm_hover(1.0);
    s.faults.rotor = Some(RotorFault {
        rotor: 2,
        efficiency: 0.7,
        time: 0.5,
    });
    let mut c = FixedController::<4>::hover(&s);
    let r = run(&mut c, &s, &logged()).unwrap();
    let b = 3.0e-6;
    let before = &r.log[49];
    let after = &r.log[50];
    assert!((before.f[1] - b * before.w[1] * before.w[1]).abs() < 1e-12);
    assert!((after.f[1] - 0.7 * b * after.w[1] * after.w[1]).abs() < 1e-12);
    assert!((after.f[0] - b * after.w[0] * after.w[0]).abs() < 1e-12);
    // The lost thrust shows: the vehicle sinks and rolls after the fault.
    assert!(r.log.last().unwrap().v[2] < -1e-3);
}

#[test]
fn preview_and_initial_state_follow_the_trajectory() {
    let mut s = common::paper_scenario();
    s.duration = 0.05;
    let mut c = FixedController::<4>::hover(&s);
    let r = run(&mut c, &s, &logged()).unwrap();
    let Trajectory::Circle {
        radius,
        height,
        rate,
    } = s.trajectory
    else {
        unreachable!()
    };
    // On the orbit at its top, moving along +x at r·ω, level.
    assert_eq!(r.log[0].p, [0.0, radius, height]);
    assert!((r.log[0].v[0] - radius * rate).abs() < 1e-15);
    assert!(r.log[0].err < 1e-12);
    // preview[i] = s_p(i·Ts).
    let p = &c.first_preview;
    let t = 150.0 * 0.01;
    assert!((p[150][0] - radius * (rate * t).sin()).abs() < 1e-12);
    assert!((p[150][1] - radius * (rate * t).cos()).abs() < 1e-12);
}

#[test]
fn every_shipped_scenario_sets_up_and_flies() {
    // The scenario files of specs/scenarios, 0.5 s each under exact true-mass hover commands.
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/scenarios");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).expect("specs/scenarios exists") {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("toml") {
            continue;
        }
        let s = quadctl_spec::load_scenario(&path)
            .unwrap_or_else(|e| panic!("{}: {e:?}", path.display()));
        let options = RunOptions {
            log: true,
            duration: Some(0.5),
            ..RunOptions::default()
        };
        let r = match s.plant.rotors.len() {
            6 => run(&mut FixedController::<6>::hover(&s), &s, &options),
            8 => run(&mut FixedController::<8>::hover(&s), &s, &options),
            _ => run(&mut FixedController::<4>::hover(&s), &s, &options),
        }
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(r.log.len(), 50, "{}", path.display());
        assert!(r
            .log
            .iter()
            .all(|row| row.values().iter().all(|v| v.is_finite())));
        count += 1;
    }
    assert!(count >= 2, "found {count} scenarios in {}", dir.display());
}

#[test]
fn progress_is_reported_up_to_one_and_duration_can_be_overridden() {
    let s = common::calm_hover(100.0);
    let seen = RefCell::new(Vec::new());
    let record = |f: f64| seen.borrow_mut().push(f);
    let options = RunOptions {
        log: false,
        progress: Some(&record),
        duration: Some(1.0),
    };
    let mut c = FixedController::<4>::hover(&s);
    let r = run(&mut c, &s, &options).unwrap();
    assert!((r.metrics.t_end - 1.0).abs() < 1e-12);
    assert!(r.log.is_empty());
    let seen = seen.into_inner();
    assert!(
        seen.len() >= 10 && seen.len() <= 102,
        "{} calls",
        seen.len()
    );
    assert!(seen.windows(2).all(|w| w[0] <= w[1]));
    assert_eq!(*seen.last().unwrap(), 1.0);
}

/// Alternates its rotor command between hover·(1 ± `depth`) every sample, all rotors alike.
struct ChatterController {
    hover: f64,
    depth: f64,
    k: u64,
}

impl Controller for ChatterController {
    fn sample_time(&self) -> f64 {
        0.01
    }
    fn preview_len(&self) -> usize {
        0
    }
    fn step_with_yaw(&mut self, _: &Measurement, _: &[[f64; 3]], _: &[f64]) -> Command {
        let sign = if self.k % 2 == 0 { 1.0 } else { -1.0 };
        self.k += 1;
        Command {
            w_cmd: [self.hover * (1.0 + sign * self.depth); 4],
            ..Command::default()
        }
    }
    fn reset(&mut self) {
        self.k = 0;
    }
}

#[test]
fn ripple_is_scored_from_20_s_and_sees_chattering_but_not_a_steady_hover() {
    let s = common::calm_hover(22.0);
    let mut c = FixedController::<4>::hover(&s);
    let m = run(&mut c, &s, &RunOptions::default()).unwrap().metrics;
    // Steps at 20.000 ..= 21.499 s have their whole 1 s window inside the 22 s flight.
    assert_eq!(m.ripple_samples, 1500);
    assert!(m.ripple < 1e-9, "{m:?}");

    let hover = Plant::<4>::from_scenario(&s).unwrap().hover_speed();
    let mut c = ChatterController {
        hover,
        depth: 0.02,
        k: 0,
    };
    let r = run(&mut c, &s, &RunOptions::default()).unwrap();
    assert!(!r.diverged, "{:?}", r.reason);
    let m = r.metrics;
    // A 50 Hz square wave of ±4 % thrust (17 N hover) through the rotor lag: well above zero,
    // below the unfiltered 0.04·17 N.
    assert!(m.ripple > 0.01 && m.ripple < 0.7, "{m:?}");
    assert_eq!(m.ripple, m.ripple_rotor.into_iter().fold(0.0, f64::max));
    for f in m.ripple_rotor {
        assert!((f - m.ripple).abs() < 1e-9 * m.ripple, "{m:?}");
    }
    assert_eq!(m.ripple_measured(), Some(m.ripple));

    // Too short to score a step: not measured, and 0 rather than NaN.
    let s = common::calm_hover(2.0);
    let mut c = FixedController::<4>::hover(&s);
    let m = run(&mut c, &s, &RunOptions::default()).unwrap().metrics;
    assert_eq!(
        (m.ripple, m.ripple_samples, m.ripple_measured()),
        (0.0, 0, None)
    );
}
