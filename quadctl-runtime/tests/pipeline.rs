//! The Core pipeline: measurement validation, state hygiene, and the wiring of
//! observer → law → inversion → allocation on a closed loop.
// Index loops over axes read like the maths they check.
#![allow(clippy::needless_range_loop)]

mod common;

use common::{body_z, core_params, cross, Rng};
use quadctl_runtime::allocation::wrench;
use quadctl_runtime::inversion::phi;
use quadctl_runtime::pipeline::{measurement_is_valid, MAX_POSITION};
use quadctl_runtime::{
    Command, CommandStatus, Controller, Core, Discretization, Measurement, MpcLaw, ObserverInput,
    ObserverKind, Preview, SolveStatus,
};

/// The trivial law: Δu = 0 always (counts its calls, so a skipped call shows in the state).
#[derive(Debug, Clone, PartialEq, Default)]
struct Hold {
    calls: u64,
}

impl MpcLaw for Hold {
    fn horizon(&self) -> usize {
        10
    }
    fn solve(&mut self, _x: &[f64; 6], _u: &[f64; 3], _p: Preview<'_>) -> ([f64; 3], SolveStatus) {
        self.calls += 1;
        ([0.0; 3], SolveStatus::Unconstrained)
    }
    fn reset(&mut self) {
        self.calls = 0;
    }
}

/// A PD "MPC": u = kp·(s_p(k) − z) − kd·ż, returned as the move from u_prev.
#[derive(Debug, Clone, PartialEq)]
struct Pd {
    kp: f64,
    kd: f64,
}

impl MpcLaw for Pd {
    fn horizon(&self) -> usize {
        1
    }
    fn solve(&mut self, x: &[f64; 6], u: &[f64; 3], p: Preview<'_>) -> ([f64; 3], SolveStatus) {
        let s = p.at(0, [x[0], x[1], x[2]]);
        let du = std::array::from_fn(|i| self.kp * (s[i] - x[i]) - self.kd * x[i + 3] - u[i]);
        (du, SolveStatus::Unconstrained)
    }
    fn reset(&mut self) {}
}

/// A law that returns garbage: huge, infinite or NaN moves.
#[derive(Debug, Clone, PartialEq)]
struct Wild(u64);

impl MpcLaw for Wild {
    fn horizon(&self) -> usize {
        5
    }
    fn solve(&mut self, _x: &[f64; 6], _u: &[f64; 3], _p: Preview<'_>) -> ([f64; 3], SolveStatus) {
        let mut rng = Rng(self.0);
        self.0 = rng.next_u64();
        (
            std::array::from_fn(|_| extreme(&mut rng, 10.0)),
            SolveStatus::Unconstrained,
        )
    }
    fn reset(&mut self) {}
}

/// A value that is often ordinary (|x| < scale) and often not.
fn extreme(rng: &mut Rng, scale: f64) -> f64 {
    match rng.next_u64() % 8 {
        0 => f64::NAN,
        1 => f64::INFINITY,
        2 => -1e300,
        3 => rng.uniform(-1e6, 1e6),
        _ => rng.uniform(-scale, scale),
    }
}

fn hover(z: f64) -> Measurement {
    Measurement {
        p: [0.1, -0.2, z],
        v: [0.3, 0.0, -0.1],
        eta: [0.02, -0.01, 0.05],
        omega: [0.1, -0.1, 0.0],
    }
}

fn core(kind: ObserverKind, disc: Discretization) -> Core<Hold, Hold> {
    Core::new(core_params(kind, disc), Hold::default(), Hold::default())
}

fn assert_safe(c: &Command, core: &Core<Hold, Hold>) {
    let v = core.params().vehicle;
    assert_eq!(c.status, CommandStatus::InvalidMeasurement);
    assert_eq!(c.thrust, v.mass * v.gravity);
    assert_eq!(c.moment, [0.0; 3]);
    assert_eq!(c.eta_c, [0.0; 3]);
    assert!(
        c.w_cmd.iter().all(|&w| w == c.w_cmd[0] && w > 0.0),
        "{:?}",
        c.w_cmd
    );
    let (t, m) = wrench(&v, &c.w_cmd);
    assert!((t - v.mass * v.gravity).abs() < 1e-9 && m.iter().all(|x| x.abs() < 1e-12));
    assert_eq!(c.translation.status, SolveStatus::InvalidInput);
    assert_eq!(c.rotation.status, SolveStatus::InvalidInput);
}

/// NaN, infinite and absurd measurements give the safe command and leave the Core exactly as it
/// was (laws not called, observers and u_mpc untouched); the next valid sample carries on as if
/// the bad ones had never come.
#[test]
fn invalid_measurement_returns_safe_command_and_keeps_state() {
    let bad = [
        Measurement {
            p: [f64::NAN, 0.0, 0.0],
            ..hover(1.0)
        },
        Measurement {
            v: [0.0, f64::INFINITY, 0.0],
            ..hover(1.0)
        },
        Measurement {
            omega: [0.0, 0.0, f64::NEG_INFINITY],
            ..hover(1.0)
        },
        Measurement {
            eta: [0.0, f64::NAN, 0.0],
            ..hover(1.0)
        },
        Measurement {
            p: [0.0, 0.0, 1.01 * MAX_POSITION],
            ..hover(1.0)
        },
        Measurement {
            v: [2e3, 0.0, 0.0],
            ..hover(1.0)
        },
        Measurement {
            omega: [0.0, -2e3, 0.0],
            ..hover(1.0)
        },
        Measurement {
            eta: [0.0, std::f64::consts::FRAC_PI_2, 0.0],
            ..hover(1.0)
        },
        Measurement {
            eta: [5e3, 0.0, 0.0],
            ..hover(1.0)
        },
        // The yaw may be unwrapped, up to MAX_YAW.
        Measurement {
            eta: [0.0, 0.0, 5e6],
            ..hover(1.0)
        },
    ];
    let preview = [[0.0, 0.0, 2.0]; 11];
    for kind in [
        ObserverKind::None,
        ObserverKind::Smdo,
        ObserverKind::Stsmdo,
        ObserverKind::Astsmdo,
    ] {
        let mut c = core(kind, Discretization::SemiImplicit);
        for k in 0..20 {
            c.step(&hover(1.0 + 0.01 * k as f64), &preview);
        }
        let before = c.clone();
        for m in &bad {
            assert!(!measurement_is_valid(m), "{m:?}");
            let cmd = c.step(m, &preview);
            assert_safe(&cmd, &c);
            assert_eq!(cmd.translation.u_mpc, before.u_mpc().0);
            assert_eq!(c, before, "{kind:?}: state changed by {m:?}");
        }
        let mut reference = before.clone();
        let next = hover(1.2);
        let got = c.step(&next, &preview);
        assert_eq!(got.status, CommandStatus::Ok);
        assert_eq!(
            got,
            reference.step(&next, &preview),
            "recovers where it left off"
        );
        assert_eq!(c, reference);
    }
}

/// A Core can be built at compile time and live in a `static`.
static IN_STATIC: Core<Hold, Hold> = Core::new(
    core_params(ObserverKind::Astsmdo, Discretization::SemiImplicit),
    Hold { calls: 0 },
    Hold { calls: 0 },
);

#[test]
fn core_lives_in_a_static() {
    let mut c = IN_STATIC.clone();
    assert_eq!(c, core(ObserverKind::Astsmdo, Discretization::SemiImplicit));
    assert_eq!(c.step(&hover(1.0), &[]).status, CommandStatus::Ok);
}

/// At rest, level, on a fresh Core with Δu = 0: hover at the nominal mass, equal rotors.
#[test]
fn rest_gives_nominal_hover() {
    let mut c = core(ObserverKind::Astsmdo, Discretization::Euler);
    let m = Measurement::default();
    let cmd = c.step(&m, &[]);
    let v = c.params().vehicle;
    assert_eq!(cmd.status, CommandStatus::Ok);
    assert!((cmd.thrust - v.mass * v.gravity).abs() < 1e-12);
    assert_eq!(cmd.force, [0.0, 0.0, v.mass * v.gravity]);
    assert!(cmd.w_cmd.iter().all(|&w| (w - cmd.w_cmd[0]).abs() < 1e-9));
    assert_eq!(cmd.saturated, 0);
    assert_eq!(c.translation().calls, 1);
    assert_eq!(c.rotation().calls, 1);
}

/// A law returning a non-finite move is overridden: Δu = 0, status InvalidInput, u_mpc held;
/// an enormous finite one is limited to ±U_MPC_MAX. No NaN ever leaves.
#[test]
fn random_extreme_inputs_never_panic_or_leak_nan() {
    let mut rng = Rng(99);
    for kind in [
        ObserverKind::None,
        ObserverKind::Smdo,
        ObserverKind::Stsmdo,
        ObserverKind::Astsmdo,
    ] {
        for disc in [Discretization::Euler, Discretization::SemiImplicit] {
            let mut params = core_params(kind, disc);
            params.observer.substeps = 3;
            let mut c = Core::new(params, Wild(rng.next_u64()), Wild(rng.next_u64()));
            let w_max = params.vehicle.rotor_speed_max;
            for _ in 0..3000 {
                let m = Measurement {
                    p: std::array::from_fn(|_| extreme(&mut rng, 1e5)),
                    v: std::array::from_fn(|_| extreme(&mut rng, 1e3)),
                    eta: std::array::from_fn(|_| extreme(&mut rng, 1.6)),
                    omega: std::array::from_fn(|_| extreme(&mut rng, 1e3)),
                };
                let m = if rng.next_u64() % 3 == 0 {
                    hover(rng.uniform(0.0, 5.0))
                } else {
                    m
                };
                let n = (rng.next_u64() % 12) as usize;
                let preview: Vec<[f64; 3]> = (0..n)
                    .map(|_| std::array::from_fn(|_| extreme(&mut rng, 10.0)))
                    .collect();
                let (u_t, u_r) = c.u_mpc();
                let cmd = c.step(&m, &preview);
                let thrust = [cmd.thrust];
                let all = cmd
                    .w_cmd
                    .iter()
                    .chain(thrust.iter())
                    .chain(cmd.moment.iter())
                    .chain(cmd.eta_c.iter())
                    .chain(cmd.force.iter());
                for x in all {
                    assert!(x.is_finite(), "{cmd:?} from {m:?}");
                }
                for d in [&cmd.translation, &cmd.rotation] {
                    let diag =
                        d.du.iter()
                            .chain(d.u_mpc.iter())
                            .chain(d.d_hat.iter())
                            .chain(d.alpha1.iter())
                            .chain(d.alpha2.iter())
                            .chain(d.sigma.iter());
                    for x in diag {
                        assert!(x.is_finite(), "{d:?}");
                    }
                    assert!(d
                        .u_mpc
                        .iter()
                        .all(|u| u.abs() <= quadctl_runtime::pipeline::U_MPC_MAX));
                }
                assert!(cmd.w_cmd.iter().all(|&w| (0.0..=w_max).contains(&w)));
                assert!(cmd.thrust >= 0.0);
                assert_eq!(cmd.status == CommandStatus::Ok, measurement_is_valid(&m));
                if cmd.status == CommandStatus::Ok
                    && cmd.translation.status == SolveStatus::InvalidInput
                {
                    assert_eq!(cmd.translation.du, [0.0; 3]);
                    assert_eq!(cmd.translation.u_mpc, u_t, "u_mpc held");
                }
                if cmd.status == CommandStatus::Ok
                    && cmd.rotation.status == SolveStatus::InvalidInput
                {
                    assert_eq!(cmd.rotation.u_mpc, u_r, "u_mpc held");
                }
            }
        }
    }
}

/// `reset` and `set_observer` bring the Core back to its constructed state.
#[test]
fn reset_and_set_observer_restart() {
    let fresh = core(ObserverKind::Astsmdo, Discretization::Euler);
    let mut c = Core::new(
        *fresh.params(),
        Pd { kp: 1.0, kd: 1.0 },
        Pd { kp: 1.0, kd: 1.0 },
    );
    let pristine = c.clone();
    for k in 0..50 {
        c.step(&hover(0.02 * k as f64), &[[0.0, 0.0, 2.0]]);
    }
    assert_ne!(c, pristine);
    c.reset();
    assert_eq!(c, pristine);
    for k in 0..50 {
        c.step(&hover(0.02 * k as f64), &[[0.0, 0.0, 2.0]]);
    }
    c.set_observer(ObserverKind::Stsmdo);
    assert_eq!(c.params().observer.kind, ObserverKind::Stsmdo);
    assert_eq!(c.translation_observer().kind(), ObserverKind::Stsmdo);
    assert_eq!(c.translation_observer().d_hat(), [0.0; 3]);
    assert_eq!(c.rotation_observer().d_hat(), [0.0; 3]);
}

/// The plant of docs/model.md, "Plant" (7 kg truth against the 5 kg model, no wind,
/// instantaneous rotors), under a Core with PD laws. Returns the final position error and the
/// largest one over the last 2 s.
fn fly(kind: ObserverKind, disc: Discretization, substeps: u32, input: ObserverInput) -> f64 {
    let mut params = core_params(kind, disc);
    params.observer.substeps = substeps;
    let veh = params.vehicle;
    let mut c = Core::new(
        params,
        Pd { kp: 4.0, kd: 4.0 },
        Pd {
            kp: 400.0,
            kd: 40.0,
        },
    )
    .with_observer_input(input);
    let target = [[0.3, 0.2, 2.0]];
    let mass = 7.0;
    let (mut p, mut v, mut eta, mut omega) = ([0.0, 0.0, 2.0], [0.0; 3], [0.0; 3], [0.0; 3]);
    let dt = 5e-4;
    let per_sample = (params.sample_time / dt).round() as usize;
    let mut worst_late = 0.0f64;
    let samples = 1500;
    for k in 0..samples {
        let cmd = c.step(&Measurement { p, v, eta, omega }, &target);
        if cmd.status != CommandStatus::Ok {
            return f64::INFINITY; // diverged to an absurd state
        }
        let (thrust, moment) = wrench(&veh, &cmd.w_cmd);
        for _ in 0..per_sample {
            let n = body_z(&eta);
            let a: [f64; 3] = std::array::from_fn(|i| {
                (thrust * n[i] - veh.drag * v[i]) / mass - if i == 2 { veh.gravity } else { 0.0 }
            });
            let j = veh.inertia;
            let jw = [j[0] * omega[0], j[1] * omega[1], j[2] * omega[2]];
            let g = cross(&omega, &jw);
            let wd: [f64; 3] = std::array::from_fn(|i| (moment[i] - g[i]) / j[i]);
            let f = phi(&eta);
            let ed: [f64; 3] = std::array::from_fn(|i| {
                f[i][0] * omega[0] + f[i][1] * omega[1] + f[i][2] * omega[2]
            });
            for i in 0..3 {
                p[i] += dt * v[i];
                v[i] += dt * a[i];
                eta[i] += dt * ed[i];
                omega[i] += dt * wd[i];
            }
        }
        if k >= samples - 200 {
            let e: f64 = (0..3)
                .map(|i| (p[i] - target[0][i]).powi(2))
                .sum::<f64>()
                .sqrt();
            worst_late = worst_late.max(e);
        }
    }
    worst_late
}

/// Sign and wiring check of u = u_mpc − d̂ through the inversion: with a 40 % mass error the PD
/// laws alone settle 0.98 m below the target; the super-twisting observers remove the offset
/// (to within 5 % of it) with either observer input, and with the realized input so does SMDO
/// (Euler needs substeps there: at one substep its ±α switching at 100 Hz shakes the tilt
/// command by ±0.47 rad).
#[test]
fn observers_remove_the_mass_offset_in_closed_loop() {
    let without = fly(
        ObserverKind::None,
        Discretization::Euler,
        1,
        ObserverInput::Commanded,
    );
    assert!(
        without > 0.5,
        "the mass error shows without an observer ({without} m)"
    );
    let cases = [
        (ObserverKind::Stsmdo, ObserverInput::Commanded, 1),
        (ObserverKind::Astsmdo, ObserverInput::Commanded, 1),
        (ObserverKind::Smdo, ObserverInput::Realized, 10),
        (ObserverKind::Stsmdo, ObserverInput::Realized, 1),
        (ObserverKind::Astsmdo, ObserverInput::Realized, 1),
    ];
    for (kind, input, substeps) in cases {
        for disc in [Discretization::Euler, Discretization::SemiImplicit] {
            let with = fly(kind, disc, substeps, input);
            assert!(
                with < 0.05 * without,
                "{kind:?} {disc:?} {input:?}: {with} m vs {without} m without"
            );
        }
    }
}

/// Every combination, for the report:
/// `cargo test -p quadctl-runtime --test core closed_loop_table -- --ignored --nocapture`.
#[test]
#[ignore]
fn closed_loop_table() {
    for input in [ObserverInput::Commanded, ObserverInput::Realized] {
        for kind in [
            ObserverKind::None,
            ObserverKind::Smdo,
            ObserverKind::Stsmdo,
            ObserverKind::Astsmdo,
        ] {
            for disc in [Discretization::Euler, Discretization::SemiImplicit] {
                for substeps in [1, 10] {
                    let e = fly(kind, disc, substeps, input);
                    println!("{input:?} {kind:?} {disc:?} substeps {substeps}: worst error over the last 2 s {e:.4} m");
                }
            }
        }
    }
}
