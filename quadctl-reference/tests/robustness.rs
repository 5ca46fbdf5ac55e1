//! Bad measurements mid-flight in the reference controller: NaN, ±∞ and absurd values
//! in every measurement field get the documented safe command, flagged in its status; the
//! controller's state is untouched (held inputs and observers equal a clone's that never saw the
//! bad sample), and the next valid sample carries on exactly as the clone does. The same checks for
//! the generated controllers are in `generated-examples/tests/robustness.rs`.

use quadctl_reference::{reference_controller, ReferenceController};
use quadctl_runtime::pipeline::measurement_is_valid;
use quadctl_runtime::{CommandStatus, Controller, Measurement, ObserverKind, SolveStatus};
use quadctl_spec::Spec;

/// The paper's orbit (radius 5 m at 2 m, one lap in 90 s).
fn orbit(t: f64) -> ([f64; 3], [f64; 3]) {
    let w = 2.22e-2 * std::f64::consts::PI;
    let (s, c) = (w * t).sin_cos();
    ([5.0 * s, 5.0 * c, 2.0], [5.0 * w * c, -5.0 * w * s, 0.0])
}

/// A synthetic flight near the orbit: a slow wobble in every state, so the observers and the
/// held u_mpc are busy when the bad sample comes.
fn sample(k: usize, ts: f64, hp: usize) -> (Measurement, Vec<[f64; 3]>) {
    let t = k as f64 * ts;
    let (p, v) = orbit(t);
    let wob = |a: f64, f: f64| a * (f * t).sin();
    let m = Measurement {
        p: [
            p[0] + wob(0.05, 1.3),
            p[1] + wob(0.04, 0.7),
            p[2] - 0.1 + wob(0.02, 2.1),
        ],
        v: [v[0] + wob(0.05, 1.1), v[1], v[2] + wob(0.02, 0.9)],
        eta: [wob(0.01, 3.0), wob(0.01, 2.5), wob(0.002, 0.5)],
        omega: [wob(0.03, 3.0), wob(0.03, 2.5), 0.0],
    };
    let preview = (0..=hp).map(|i| orbit(t + i as f64 * ts).0).collect();
    (m, preview)
}

/// A measurement field's accessor.
type Field = fn(&mut Measurement) -> &mut [f64; 3];

/// NaN, +∞ and a value past the plausibility bound in every component, and θ = π/2.
fn bad_measurements(good: &Measurement) -> Vec<(String, Measurement)> {
    let fields: [(&str, Field, f64); 4] = [
        ("p", |m| &mut m.p, 2.0e5),
        ("v", |m| &mut m.v, -2.0e3),
        ("eta", |m| &mut m.eta, 2.0e3),
        ("omega", |m| &mut m.omega, -2.0e3),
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
            for value in [f64::NAN, f64::INFINITY, absurd] {
                let mut m = *good;
                field(&mut m)[i] = value;
                out.push((format!("{name}[{i}] = {value:e}"), m));
            }
        }
    }
    let mut m = *good;
    m.eta[1] = -std::f64::consts::FRAC_PI_2;
    out.push(("eta[1] = -π/2".into(), m));
    out
}

fn check(spec: &Spec, kind: ObserverKind) {
    let mut base: ReferenceController = match reference_controller(spec) {
        Ok(c) => c,
        Err(e) => panic!("{}: {e}", spec.name),
    };
    base.set_observer(kind);
    let (ts, hp) = (base.sample_time(), base.preview_len());
    let warmup = 30;
    for k in 0..warmup {
        let (m, p) = sample(k, ts, hp);
        assert_eq!(base.step(&m, &p).status, CommandStatus::Ok);
    }
    let v = base.params().vehicle;
    let thrust = v.mass * v.gravity;
    let hover = (thrust / (4.0 * v.lift_coefficient)).sqrt();
    let (good, preview) = sample(warmup, ts, hp);
    for (what, bad) in bad_measurements(&good) {
        let what = format!("{} {kind:?}, {what}", spec.name);
        assert!(!measurement_is_valid(&bad), "{what} counts as valid");
        let mut seen = base.clone();
        let never = base.clone();
        let cmd = seen.step(&bad, &preview);
        // The documented safe command: level hover at the nominal mass.
        assert_eq!(cmd.status, CommandStatus::InvalidMeasurement, "{what}");
        assert_eq!(cmd.translation.status, SolveStatus::InvalidInput, "{what}");
        assert_eq!(cmd.rotation.status, SolveStatus::InvalidInput, "{what}");
        assert!((cmd.thrust - thrust).abs() <= 1e-12 * thrust, "{what}");
        assert_eq!((cmd.moment, cmd.eta_c), ([0.0; 3], [0.0; 3]), "{what}");
        assert!(
            cmd.w_cmd.iter().all(|w| (w - hover).abs() <= 1e-9 * hover),
            "{what}: {:?}",
            cmd.w_cmd
        );
        assert_eq!(cmd, base.safe_command(), "{what}");
        // Unpoisoned: held inputs and both observers are the clone's, bit for bit (the laws
        // never saw the sample: the recovery below checks them through their moves).
        assert_eq!(seen.u_mpc(), never.u_mpc(), "{what}: u_mpc");
        assert_eq!(
            seen.translation_observer(),
            never.translation_observer(),
            "{what}"
        );
        assert_eq!(
            seen.rotation_observer(),
            never.rotation_observer(),
            "{what}"
        );
        // Recovery: the next valid samples give exactly the clone's commands.
        let mut never = never;
        for k in warmup..warmup + 3 {
            let (m, p) = sample(k, ts, hp);
            let a = seen.step(&m, &p);
            let b = never.step(&m, &p);
            assert_eq!(a.status, CommandStatus::Ok, "{what}: not recovered at {k}");
            assert_eq!(a, b, "{what}: sample {k} differs from the clean clone");
        }
    }
}

#[test]
fn the_reference_takes_bad_measurements_like_the_generated_controller() {
    for kind in [ObserverKind::None, ObserverKind::Astsmdo] {
        check(&Spec::paper(), kind);
    }
    check(&Spec::paper_constrained(), ObserverKind::Stsmdo);
}
