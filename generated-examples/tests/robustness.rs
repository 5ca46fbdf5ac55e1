//! Robustness of the generated controllers: bad measurements mid-flight, bounded
//! internal state under random extreme inputs, and flights under the simulator's faults.
//!
//! # The fault envelope
//! Measured with `cargo run --release -p generated-examples --example faults` (100 s, 5 seeds,
//! faults on top of the paper's flight: 7 kg truth against the 5 kg model, Dryden gusts). A
//! controller is inside the envelope of a fault when none of the 5 seeds diverged:
//!
//! | fault | MPC | MPC+SMDO | MPC+STSMDO | MPC+ASTSMDO |
//! |---|---|---|---|---|
//! | rotor 1 at 70 % (and 50 %) | yes | no (70 %: 4/5 diverge) | yes | yes |
//! | noise on p, η, ω (σ 0.02 m, 0.005 rad, 0.02 rad/s) | yes | yes | yes | yes |
//! | noise on v (σ 0.05 m/s) | yes | no (4/5) | yes | yes |
//! | delay 1 sample | yes | yes | yes | yes |
//! | delay 2 samples | yes | no (5/5) | yes | no (5/5) |
//! | gusts ×3 | yes | yes | yes | yes |
//! | mass 6 kg | yes | yes | no (3/5) | yes |
//! | mass 7, 8, 9 kg | yes | yes | yes | yes |
//!
//! Outside it for every controller: rotor 1 at 10 % (roll passes 1.4 rad within 1.3 s of the
//! fault, with or without an observer), 3 samples of delay (diverges in 1–8 s), and the nominal mass itself, 5 kg (MPC alone diverges in about 9 s, ASTSMDO in
//! 35 s): the paper's translational MPC (R = 1e-3·I) has a nominal closed-loop mode at about
//! 21 rad/s, as fast as the attitude loop it commands through, and the cascade only holds when
//! the unknown extra mass lowers the outer loop's gain (×5/7 at 7 kg). The nominal linear loop
//! alone is stable (quadctl-codegen's `design::stability`: ρ = 0.9932).
//! The lightest truth that holds for 100 s (seeds 1..=3, 0.25 kg steps): 5.5 kg for MPC and
//! MPC+ASTSMDO, 6 kg for MPC+SMDO, 6.25 kg for MPC+STSMDO.
//!
//! The default tests fly 30 s, seeds 1 and 2, with the rotor fault at 5 s; the ignored
//! `envelope_over_five_seeds_and_100_s` repeats the envelope as the table measured it:
//! `cargo test -p generated-examples --test robustness -- --ignored`.

use generated_examples::{paper, paper_constrained};
use quadctl_runtime::pipeline::{measurement_is_valid, U_MPC_MAX};
use quadctl_runtime::{
    Command, CommandStatus, Controller, Core, CoreParams, Measurement, MpcLaw, ObserverKind,
    SolveStatus,
};
use quadctl_sim::rng::Rng;
use quadctl_sim::{run, AnyTrajectory, RunOptions, RunResult, Trajectory};
use quadctl_spec::{RotorFault, Scenario};

const KINDS: [ObserverKind; 4] = [
    ObserverKind::None,
    ObserverKind::Smdo,
    ObserverKind::Stsmdo,
    ObserverKind::Astsmdo,
];

// ------------------------------------------------------------------ recorded flight

/// Measurements and previews of the first `samples` controller samples of the paper's flight
/// flown by ASTSMDO (noise-free, so the logged state is what the controller measured).
fn recorded(samples: usize) -> (Vec<Measurement>, Vec<Vec<[f64; 3]>>) {
    let scenario = Scenario::paper();
    let mut c = paper::controller();
    let ts = c.sample_time();
    let options = RunOptions {
        log: true,
        duration: Some(samples as f64 * ts),
        ..RunOptions::default()
    };
    let r = run(&mut c, &scenario, &options).expect("the paper scenario runs");
    assert!(!r.diverged, "{:?}", r.reason);
    let trajectory = AnyTrajectory::from_spec(&scenario.trajectory);
    let hp = c.preview_len();
    let measurements: Vec<Measurement> = r
        .log
        .iter()
        .map(|row| Measurement {
            p: row.p,
            v: row.v,
            eta: row.eta,
            omega: row.omega,
        })
        .collect();
    let previews = r
        .log
        .iter()
        .map(|row| {
            let mut p = Vec::new();
            trajectory.preview(row.t, ts, hp, &mut p);
            p
        })
        .collect();
    (measurements, previews)
}

// ------------------------------------------------------------------ bad measurements

/// A measurement field's accessor.
type Field = fn(&mut Measurement) -> &mut [f64; 3];

/// Every field and component set to NaN, ±∞, a value past the plausibility bound, and
/// f64::MAX; plus θ = π/2, where the Euler kinematics are singular.
fn bad_measurements(good: &Measurement) -> Vec<(String, Measurement)> {
    let fields: [(&str, Field, f64); 4] = [
        ("p", |m| &mut m.p, 2.0e5),
        ("v", |m| &mut m.v, 2.0e3),
        ("eta", |m| &mut m.eta, 2.0e3),
        ("omega", |m| &mut m.omega, 2.0e3),
    ];
    let mut out = Vec::new();
    for (name, field, absurd) in fields {
        for i in 0..3 {
            // The yaw may be unwrapped: its bound is MAX_YAW, not MAX_ANGLE.
            let absurd = if name == "eta" && i == 2 {
                2.0e6
            } else {
                absurd
            };
            for value in [
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
                absurd,
                -f64::MAX,
            ] {
                let mut m = *good;
                field(&mut m)[i] = value;
                out.push((format!("{name}[{i}] = {value:e}"), m));
            }
        }
    }
    let mut m = *good;
    m.eta[1] = std::f64::consts::FRAC_PI_2;
    out.push(("eta[1] = π/2".into(), m));
    out
}

/// The documented safe command: level hover at the nominal mass (T = m·g, M = 0, η_c = 0,
/// equal rotor speeds), flagged `InvalidMeasurement`, both solves `InvalidInput`, Δu = 0.
fn assert_safe(cmd: &Command, params: &CoreParams, what: &str) {
    let v = params.vehicle;
    let thrust = v.mass * v.gravity;
    assert_eq!(cmd.status, CommandStatus::InvalidMeasurement, "{what}");
    assert_eq!(cmd.translation.status, SolveStatus::InvalidInput, "{what}");
    assert_eq!(cmd.rotation.status, SolveStatus::InvalidInput, "{what}");
    assert!((cmd.thrust - thrust).abs() <= 1e-12 * thrust, "{what}");
    assert_eq!(cmd.moment, [0.0; 3], "{what}");
    assert_eq!(cmd.eta_c, [0.0; 3], "{what}");
    assert_eq!(cmd.translation.du, [0.0; 3], "{what}");
    assert_eq!(cmd.rotation.du, [0.0; 3], "{what}");
    let hover = (thrust / (4.0 * v.lift_coefficient)).sqrt();
    for w in cmd.w_cmd {
        assert!((w - hover).abs() <= 1e-9 * hover, "{what}: {:?}", cmd.w_cmd);
    }
}

/// Both controllers hold the same state: held u_mpc and both observers, bit for bit.
fn assert_same_state<T: MpcLaw, R: MpcLaw>(a: &Core<T, R>, b: &Core<T, R>, what: &str) {
    assert_eq!(a.u_mpc(), b.u_mpc(), "{what}: u_mpc");
    assert_eq!(
        a.translation_observer(),
        b.translation_observer(),
        "{what}: translational observer"
    );
    assert_eq!(
        a.rotation_observer(),
        b.rotation_observer(),
        "{what}: rotational observer"
    );
}

/// After `warmup` samples of the recorded flight, `burst` bad samples, then `after` valid
/// samples: the bad ones get the safe command and leave the state untouched; the valid ones
/// give exactly the commands of a clone that never saw the bad ones.
fn bad_sample_checks<T: MpcLaw + Clone, R: MpcLaw + Clone>(
    mut base: Core<T, R>,
    kind: ObserverKind,
    (meas, prev): (&[Measurement], &[Vec<[f64; 3]>]),
    warmup: usize,
    burst: usize,
    after: usize,
) {
    base.set_observer(kind);
    for k in 0..warmup {
        base.step(&meas[k], &prev[k]);
    }
    for (what, bad) in bad_measurements(&meas[warmup]) {
        let what = format!("{kind:?}, {what}");
        assert!(!measurement_is_valid(&bad), "{what} counts as valid");
        let mut seen = base.clone();
        let mut never = base.clone();
        for _ in 0..burst {
            let cmd = seen.step(&bad, &prev[warmup]);
            assert_safe(&cmd, base.params(), &what);
            assert_eq!(cmd, base.safe_command(), "{what}");
            assert_same_state(&seen, &never, &what);
        }
        for k in warmup..warmup + after {
            let a = seen.step(&meas[k], &prev[k]);
            let b = never.step(&meas[k], &prev[k]);
            assert_eq!(a.status, CommandStatus::Ok, "{what}: not recovered at {k}");
            assert_eq!(a, b, "{what}: sample {k} differs from the clean clone");
        }
        assert_same_state(&seen, &never, &what);
    }
}

#[test]
fn a_bad_measurement_gets_the_safe_command_and_leaves_no_trace() {
    let (meas, prev) = recorded(230);
    for kind in KINDS {
        bad_sample_checks(paper::controller(), kind, (&meas, &prev), 200, 1, 20);
        bad_sample_checks(
            paper_constrained::controller(),
            kind,
            (&meas, &prev),
            200,
            1,
            20,
        );
    }
}

#[test]
fn a_burst_of_bad_measurements_leaves_no_trace_either() {
    // Half a second of dropout: the controller hovers level, then carries on.
    let (meas, prev) = recorded(130);
    for kind in [ObserverKind::Smdo, ObserverKind::Astsmdo] {
        bad_sample_checks(paper::controller(), kind, (&meas, &prev), 100, 50, 20);
        bad_sample_checks(
            paper_constrained::controller(),
            kind,
            (&meas, &prev),
            100,
            50,
            20,
        );
    }
}

// ------------------------------------------------------------------ bounded state

/// A number of random magnitude 10^[-3, log10(limit)] and sign.
fn magnitude(rng: &mut Rng, limit: f64) -> f64 {
    let e = -3.0 + rng.uniform_open0() * (limit.log10() + 3.0);
    let sign = if rng.next_u64() & 1 == 0 { 1.0 } else { -1.0 };
    sign * 10f64.powf(e)
}

fn pick(rng: &mut Rng, n: u64) -> u64 {
    rng.next_u64() % n
}

/// A random measurement: a third near hover, a third plausible but extreme (up to the
/// plausibility bounds, and past them), a third with a non-finite or absurd component.
fn random_measurement(rng: &mut Rng) -> Measurement {
    let mut m = Measurement::default();
    let limits = [1.0e5, 1.0e3, 1.0e3, 1.0e3];
    let kind = pick(rng, 3);
    for (g, (field, limit)) in [&mut m.p, &mut m.v, &mut m.eta, &mut m.omega]
        .into_iter()
        .zip(limits)
        .enumerate()
    {
        for x in field.iter_mut() {
            *x = match kind {
                0 => 0.1 * rng.normal() + if g == 0 { 2.0 } else { 0.0 },
                1 => magnitude(rng, 2.0 * limit),
                _ => match pick(rng, 6) {
                    0 => f64::NAN,
                    1 => f64::INFINITY,
                    2 => f64::NEG_INFINITY,
                    3 => magnitude(rng, f64::MAX.sqrt()),
                    _ => magnitude(rng, limit),
                },
            };
        }
    }
    m
}

/// A random preview: empty, short or full; near the vehicle, or extreme, or with non-finite
/// points.
fn random_preview(rng: &mut Rng, hp: usize) -> Vec<[f64; 3]> {
    let len = match pick(rng, 4) {
        0 => 0,
        1 => 1 + pick(rng, 5) as usize,
        _ => hp + 1,
    };
    let kind = pick(rng, 4);
    (0..len)
        .map(|_| {
            [0; 3].map(|_| match kind {
                0 | 1 => 5.0 * rng.normal(),
                2 => magnitude(rng, 1.0e6),
                _ => {
                    if pick(rng, 10) == 0 {
                        f64::NAN
                    } else {
                        rng.normal()
                    }
                }
            })
        })
        .collect()
}

fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// The documented bounds after every step: |u_mpc| ≤ U_MPC_MAX, |d̂| ≤ d_hat_max,
/// 0 ≤ α1 ≤ alpha1_max (ASTSMDO), finite observer state, a finite command with rotor speeds in
/// [0, ω_max], and `InvalidMeasurement` exactly for the measurements that fail validation.
fn bounded_state_checks<T: MpcLaw + Clone, R: MpcLaw + Clone>(
    make: fn() -> Core<T, R>,
    seed: u64,
    sequences: usize,
    steps: usize,
) {
    let mut rng = Rng::new(seed, 8);
    for kind in KINDS {
        let mut c = make();
        c.set_observer(kind);
        let params = *c.params();
        let o = params.observer;
        let hp = c.preview_len();
        for s in 0..sequences {
            c.reset();
            for k in 0..steps {
                let m = random_measurement(&mut rng);
                let preview = random_preview(&mut rng, hp);
                let cmd = c.step(&m, &preview);
                let at = format!("{kind:?}, sequence {s}, step {k}, {m:?}");
                let (ut, ur) = c.u_mpc();
                assert!(
                    ut.iter().chain(ur.iter()).all(|u| u.abs() <= U_MPC_MAX),
                    "{at}: u_mpc {ut:?} {ur:?}"
                );
                for obs in [c.translation_observer(), c.rotation_observer()] {
                    let d = obs.d_hat();
                    assert!(d.iter().all(|d| d.abs() <= o.d_hat_max), "{at}: d̂ {d:?}");
                    let a1 = obs.alpha1();
                    assert!(
                        all_finite(&a1) && a1.iter().all(|a| *a >= 0.0),
                        "{at}: α1 {a1:?}"
                    );
                    if kind == ObserverKind::Astsmdo {
                        assert!(a1.iter().all(|a| *a <= o.alpha1_max), "{at}: α1 {a1:?}");
                    }
                    assert!(all_finite(&obs.state()), "{at}: x̂ {:?}", obs.state());
                    assert!(all_finite(&obs.sigma()), "{at}: σ {:?}", obs.sigma());
                }
                let w_max = params.vehicle.rotor_speed_max;
                assert!(
                    cmd.w_cmd.iter().all(|w| (0.0..=w_max).contains(w)),
                    "{at}: w_cmd {:?}",
                    cmd.w_cmd
                );
                assert!(cmd.thrust.is_finite() && all_finite(&cmd.moment), "{at}");
                assert!(all_finite(&cmd.eta_c) && all_finite(&cmd.force), "{at}");
                let valid = measurement_is_valid(&m);
                assert_eq!(
                    cmd.status == CommandStatus::InvalidMeasurement,
                    !valid,
                    "{at}: status {:?}",
                    cmd.status
                );
            }
        }
    }
}

#[test]
fn internal_state_stays_bounded_under_random_extreme_inputs() {
    // Seeded and reproducible; a failure names the sequence and step.
    bounded_state_checks(paper::controller, 1, 48, 60);
    bounded_state_checks(paper_constrained::controller, 2, 24, 60);
}

#[test]
fn a_saturating_disturbance_pins_the_bounds_not_beyond() {
    // The vehicle "measured" falling away from the set-point at 30 m/s² for 30 s (v reaches
    // 900 m/s, inside the plausibility bound): the observers see an unexplained acceleration
    // past what d̂ may hold all along and wind up. Every bound holds and binds: d̂ reaches
    // d_hat_max (STSMDO's d̂ grows at α2 = 2 m/s³), α1 reaches alpha1_max, |u_mpc| ≤ U_MPC_MAX.
    for kind in [ObserverKind::Stsmdo, ObserverKind::Astsmdo] {
        let mut c = paper::controller();
        c.set_observer(kind);
        let o = c.params().observer;
        let mut d_peak = 0.0f64;
        let mut a_peak = 0.0f64;
        let mut u_peak = 0.0f64;
        for k in 0..3000 {
            let t = k as f64 * 0.01;
            let m = Measurement {
                p: [0.0, 0.0, 2.0 - 0.5 * 30.0 * t * t],
                v: [0.0, 0.0, -30.0 * t],
                ..Measurement::default()
            };
            c.step(&m, &[[0.0, 0.0, 2.0]]);
            let d = c.translation_observer().d_hat()[2];
            assert!(d.abs() <= o.d_hat_max, "{kind:?} step {k}: d̂ {d}");
            d_peak = d_peak.max(d.abs());
            a_peak = a_peak.max(c.translation_observer().alpha1()[2]);
            let (ut, _) = c.u_mpc();
            assert!(ut.iter().all(|u| u.abs() <= U_MPC_MAX), "{ut:?}");
            u_peak = u_peak.max(ut[2].abs());
        }
        // Kilometres off the set-point: the held MPC output is pinned at its bound.
        assert!(u_peak == U_MPC_MAX, "{kind:?}: u_mpc peaked at {u_peak}");
        assert!(
            d_peak >= 0.99 * o.d_hat_max,
            "{kind:?}: d̂ peaked at {d_peak}"
        );
        if kind == ObserverKind::Astsmdo {
            assert!(a_peak == o.alpha1_max, "α1 peaked at {a_peak}");
        }
    }
}

// ------------------------------------------------------------------ faults in flight

/// Fly `kind` for `seconds` on the paper scenario with wind seed `seed`, changed by `fault`.
fn fly(kind: ObserverKind, seconds: f64, seed: u64, fault: &dyn Fn(&mut Scenario)) -> RunResult {
    let mut scenario = Scenario::paper();
    scenario.seed = seed;
    fault(&mut scenario);
    let mut c = paper::controller();
    c.set_observer(kind);
    let options = RunOptions {
        duration: Some(seconds),
        ..RunOptions::default()
    };
    match run(&mut c, &scenario, &options) {
        Ok(r) => r,
        Err(e) => panic!("{kind:?}: the run could not start: {e}"),
    }
}

fn rotor(efficiency: f64, time: f64) -> impl Fn(&mut Scenario) {
    move |s: &mut Scenario| {
        s.faults.rotor = Some(RotorFault {
            rotor: 1,
            efficiency,
            time,
        })
    }
}

/// A change to the paper scenario.
type Fault = Box<dyn Fn(&mut Scenario)>;

/// A fault, and the controllers that must survive it (the module table).
struct Envelope {
    name: &'static str,
    fault: Fault,
    survivors: &'static [ObserverKind],
}

const ALL: &[ObserverKind] = &KINDS;
const NOT_SMDO: &[ObserverKind] = &[
    ObserverKind::None,
    ObserverKind::Stsmdo,
    ObserverKind::Astsmdo,
];

/// The envelope, with the rotor fault at `onset` s.
fn envelope(onset: f64) -> Vec<Envelope> {
    vec![
        Envelope {
            name: "rotor 1 at 70 %",
            fault: Box::new(rotor(0.7, onset)),
            survivors: NOT_SMDO,
        },
        Envelope {
            name: "rotor 1 at 50 %",
            fault: Box::new(rotor(0.5, onset)),
            survivors: NOT_SMDO,
        },
        Envelope {
            name: "noise on p, η, ω",
            fault: Box::new(|s| s.faults.noise = [0.02, 0.0, 0.005, 0.02]),
            survivors: ALL,
        },
        Envelope {
            name: "noise on p, v, η, ω",
            fault: Box::new(|s| s.faults.noise = [0.02, 0.05, 0.005, 0.02]),
            survivors: NOT_SMDO,
        },
        Envelope {
            name: "delay 1 sample",
            fault: Box::new(|s| s.faults.delay_samples = 1),
            survivors: ALL,
        },
        Envelope {
            name: "delay 2 samples",
            fault: Box::new(|s| s.faults.delay_samples = 2),
            survivors: &[ObserverKind::None, ObserverKind::Stsmdo],
        },
        Envelope {
            name: "gusts ×3",
            fault: Box::new(|s| s.faults.gust_scale = 3.0),
            survivors: ALL,
        },
        Envelope {
            name: "mass 6 kg",
            fault: Box::new(|s| s.plant.delta_mass = 1.0),
            survivors: &[
                ObserverKind::None,
                ObserverKind::Smdo,
                ObserverKind::Astsmdo,
            ],
        },
        Envelope {
            name: "mass 8 kg",
            fault: Box::new(|s| s.plant.delta_mass = 3.0),
            survivors: ALL,
        },
        Envelope {
            name: "mass 9 kg",
            fault: Box::new(|s| s.plant.delta_mass = 4.0),
            survivors: ALL,
        },
    ]
}

/// Fly the envelope; the failures as lines.
fn envelope_failures(
    seconds: f64,
    onset: f64,
    seeds: std::ops::RangeInclusive<u64>,
) -> Vec<String> {
    let mut failures = Vec::new();
    for e in envelope(onset) {
        for &kind in e.survivors {
            for seed in seeds.clone() {
                let r = fly(kind, seconds, seed, &*e.fault);
                let m = &r.metrics;
                let finite = m.ise.is_finite() && m.iae.is_finite() && m.er.is_finite();
                if r.diverged || !finite || (m.t_end - seconds).abs() > 0.02 {
                    failures.push(format!("{}, {kind:?}, seed {seed}: {:?}", e.name, r.reason));
                }
            }
        }
    }
    failures
}

#[test]
fn inside_the_envelope_no_controller_diverges() {
    let failures = envelope_failures(30.0, 5.0, 1..=2);
    assert!(failures.is_empty(), "diverged:\n{}", failures.join("\n"));
}

/// The envelope as the table measured it: 100 s, rotor fault at 50 s, seeds 1..=5.
#[test]
#[ignore = "the long form of the envelope (about 10 s in debug)"]
fn envelope_over_five_seeds_and_100_s() {
    let failures = envelope_failures(100.0, 50.0, 1..=5);
    assert!(failures.is_empty(), "diverged:\n{}", failures.join("\n"));
}

#[test]
fn every_fault_option_reaches_the_flight() {
    // Each scenario option changes the flight it is set on (an option silently ignored would
    // pass the envelope trivially), and the mass does what physics says: E_r is the rotor
    // thrust integral, ≈ (m + Δm)·g·T on the orbit, so it scales with the true mass.
    let seconds = 20.0;
    let kind = ObserverKind::Astsmdo;
    let base = fly(kind, seconds, 1, &|_: &mut Scenario| {});
    let faults: [(&str, Fault); 8] = [
        ("rotor 1 at 70 %", Box::new(rotor(0.7, 5.0))),
        ("noise on p", Box::new(|s| s.faults.noise[0] = 0.02)),
        ("noise on v", Box::new(|s| s.faults.noise[1] = 0.05)),
        ("noise on η", Box::new(|s| s.faults.noise[2] = 0.005)),
        ("noise on ω", Box::new(|s| s.faults.noise[3] = 0.02)),
        ("delay 1 sample", Box::new(|s| s.faults.delay_samples = 1)),
        ("gusts ×3", Box::new(|s| s.faults.gust_scale = 3.0)),
        ("mass 9 kg", Box::new(|s| s.plant.delta_mass = 4.0)),
    ];
    for (name, fault) in &faults {
        let r = fly(kind, seconds, 1, &**fault);
        assert!(!r.diverged, "{name}: {:?}", r.reason);
        assert_ne!(r.metrics, base.metrics, "{name} did not change the flight");
    }
    for (dm, mass) in [(0.0, 5.0), (1.0, 6.0), (3.0, 8.0), (4.0, 9.0)] {
        let r = fly(ObserverKind::None, 6.0, 1, &|s: &mut Scenario| {
            s.plant.delta_mass = dm
        });
        let b = fly(ObserverKind::None, 6.0, 1, &|_: &mut Scenario| {});
        let ratio = r.metrics.er / b.metrics.er;
        assert!(
            (ratio / (mass / 7.0) - 1.0).abs() < 0.01,
            "{mass} kg: E_r ratio {ratio} against the 7 kg flight"
        );
    }
}

/// A diverged run ends early, says why, and its metrics are finite (the time flown).
fn assert_clean_end(r: &RunResult, seconds: f64, what: &str) {
    assert!(r.diverged, "{what}: did not diverge");
    let reason = r.reason.as_deref().unwrap_or("");
    assert!(
        reason.contains("beyond") || reason.contains("exceeds") || reason.contains("non-finite"),
        "{what}: reason {reason:?}"
    );
    let m = &r.metrics;
    assert!(m.t_end < seconds, "{what}: flew {} s", m.t_end);
    assert!(
        m.ise.is_finite() && m.iae.is_finite() && m.er.is_finite() && m.max_error.is_finite(),
        "{what}: {m:?}"
    );
}

#[test]
fn outside_the_envelope_the_flight_ends_cleanly_and_says_why() {
    let seconds = 12.0;
    for kind in KINDS {
        // A rotor at 10 % from t = 2 s.
        let r = fly(kind, seconds, 1, &rotor(0.1, 2.0));
        assert_clean_end(&r, seconds, &format!("{kind:?}, rotor at 10 %"));
        assert!(r.metrics.t_end > 2.0, "{kind:?}: ended before the fault");
        // Three samples of measurement delay.
        let r = fly(kind, seconds, 1, &|s: &mut Scenario| {
            s.faults.delay_samples = 3
        });
        assert_clean_end(&r, seconds, &format!("{kind:?}, 3 samples of delay"));
    }
    // The nominal mass: the outer loop's gain is 7/5 of the paper flight's (module docs).
    let r = fly(ObserverKind::None, seconds, 1, &|s: &mut Scenario| {
        s.plant.delta_mass = 0.0
    });
    assert_clean_end(&r, seconds, "MPC at the nominal 5 kg");
}
