//! The spec → controller mapping: core parameters, both laws, data updating, clone and reset.

mod common;

use common::*;
use quadctl_reference::{
    core_params, reference_controller, reference_controller_with, ClarabelMpc, ReferenceSettings,
};
use quadctl_runtime::{self as rt, Controller, MpcLaw, Preview};
use quadctl_spec::*;

/// The paper's spec (Table 1, Table 2, quadctl-spec/FORMAT.md defaults), built in code with
/// distinct values where the mapping could swap fields.
fn spec() -> Spec {
    Spec {
        name: "paper".into(),
        sample_time: 0.01,
        vehicle: Vehicle {
            mass: 5.0,
            arm_length: 0.5,
            inertia: [0.3125, 0.3126, 0.625],
            drag: 0.25,
            lift_coefficient: 3.0e-6,
            torque_coefficient: 1.0e-7,
            gravity: 9.81,
            rotor_speed_max: 4000.0,
            layout: Layout::Plus,
            rotors: layout_rotors(Layout::Plus, 0.5, 3.0e-6, 1.0e-7).expect("plus has positions"),
        },
        translation: mpc(1.5, 150, 30, 1, [1.0; 3], [1e-3; 3]),
        rotation: mpc(0.1, 10, 3, 1, [1e4; 3], [1.0; 3]),
        observer: ObserverSpec {
            kind: ObserverKind::Astsmdo,
            substeps: 3,
            discretization: Discretization::SemiImplicit,
            smdo_alpha: 5.0,
            stsmdo_alpha1: 2.0,
            stsmdo_alpha2: 2.1,
            astsmdo_kappa1: 5.0,
            astsmdo_kappa2: 5.5,
            astsmdo_alpha_m: 1.0,
            astsmdo_mu: 0.005,
            astsmdo_lambda: 1.2,
            astsmdo_alpha1_init: 1.1,
            astsmdo_alpha1_max: 40.0,
            d_hat_max: 50.0,
            smdo_filter: 0.02,
            input: quadctl_spec::ObserverInput::Realized,
        },
        inversion: InversionSpec {
            thrust: ThrustMode::Norm,
            max_tilt: 0.6,
            feedforward: quadctl_spec::Feedforward::None,
            feedforward_lead: 0.0,
        },
        analysis: AnalysisSpec::default_for(5.0),
        precision: quadctl_spec::Precision::F64,
        error_box: quadctl_spec::ErrorBox::default(),
    }
}

#[test]
fn core_params_map_every_field() {
    let s = spec();
    let p = core_params(&s);
    assert_eq!(p.sample_time, 0.01);
    let v = &p.vehicle;
    assert_eq!(
        (v.mass, v.arm_length, v.inertia, v.drag),
        (5.0, 0.5, [0.3125, 0.3126, 0.625], 0.25)
    );
    assert_eq!(
        (
            v.lift_coefficient,
            v.torque_coefficient,
            v.gravity,
            v.rotor_speed_max
        ),
        (3.0e-6, 1.0e-7, 9.81, 4000.0)
    );
    let o = &p.observer;
    assert_eq!(
        (o.kind, o.substeps, o.discretization),
        (
            rt::ObserverKind::Astsmdo,
            3,
            rt::Discretization::SemiImplicit
        )
    );
    assert_eq!(
        (o.smdo_alpha, o.stsmdo_alpha1, o.stsmdo_alpha2),
        (5.0, 2.0, 2.1)
    );
    assert_eq!(
        (o.kappa1, o.kappa2, o.alpha_m, o.mu, o.lambda),
        (5.0, 5.5, 1.0, 0.005, 1.2)
    );
    assert_eq!(
        (o.alpha1_init, o.alpha1_max, o.d_hat_max),
        (1.1, 40.0, 50.0)
    );
    assert_eq!((p.thrust, p.max_tilt), (rt::ThrustMode::Norm, 0.6));
    let kinds = [
        (ObserverKind::None, rt::ObserverKind::None),
        (ObserverKind::Smdo, rt::ObserverKind::Smdo),
        (ObserverKind::Stsmdo, rt::ObserverKind::Stsmdo),
        (ObserverKind::Astsmdo, rt::ObserverKind::Astsmdo),
    ];
    for (sk, rk) in kinds {
        let mut s = spec();
        s.observer.kind = sk;
        s.observer.discretization = Discretization::Euler;
        s.inversion.thrust = ThrustMode::Projection;
        let p = core_params(&s);
        assert_eq!(
            (p.observer.kind, p.observer.discretization, p.thrust),
            (rk, rt::Discretization::Euler, rt::ThrustMode::Projection)
        );
    }
}

#[test]
fn reference_controller_has_both_laws() {
    let ctl = reference_controller(&spec()).expect("paper spec builds");
    assert_eq!(ctl.sample_time(), 0.01);
    assert_eq!(ctl.preview_len(), 150);
    assert_eq!(
        (
            ctl.translation().horizon(),
            ctl.translation().control_horizon()
        ),
        (150, 30)
    );
    assert_eq!(
        (ctl.rotation().horizon(), ctl.rotation().control_horizon()),
        (10, 3)
    );
    let mut bad = spec();
    bad.rotation.hu = 11;
    assert!(reference_controller(&bad).is_err());
    let settings = ReferenceSettings {
        data_updating: false,
        ..ReferenceSettings::default()
    };
    let ctl = reference_controller_with(&spec(), &settings).unwrap();
    assert!(!ctl.translation().settings().data_updating);
}

/// Data updating, a fresh solver per sample, a clone and a reset law give the same moves
/// over a sequence of samples (bounded, so the polish and its cache are exercised too).
#[test]
fn data_updating_clone_and_reset_agree_with_fresh_solves() {
    let mut s = mpc(1.5, 150, 30, 1, [1.0; 3], [1e-3; 3]);
    s.constraints = Some(bounds(Some(4.0), Some(0.5)));
    let fresh_settings = ReferenceSettings {
        data_updating: false,
        ..ReferenceSettings::default()
    };
    let mut updating = ClarabelMpc::new(&s, 0.01, &ReferenceSettings::default()).unwrap();
    let mut fresh = ClarabelMpc::new(&s, 0.01, &fresh_settings).unwrap();
    let mut rng = Rng(21);
    let mut x = rng.vec6(5.0);
    let mut u = [0.0; 3];
    let sp: Vec<[f64; 3]> = (0..400)
        .map(|i| {
            [
                5.0 * (0.007 * i as f64).sin(),
                5.0 * (0.007 * i as f64).cos(),
                2.0,
            ]
        })
        .collect();
    let mut worst: f64 = 0.0;
    for k in 0..12 {
        let window = Preview::Samples(&sp[k..]);
        let a = updating.solve_full(&x, &u, window).unwrap();
        let b = fresh.solve_full(&x, &u, window).unwrap();
        let scale = max_abs(&b.du).max(1.0);
        worst = worst.max(max_diff(&a.du, &b.du) / scale);
        if k == 5 {
            let mut copy = updating.clone();
            let c = copy.solve_full(&x, &u, window).unwrap();
            assert!(max_diff(&c.du, &b.du) <= 1e-9 * scale);
            updating.reset();
        }
        // Advance the double integrator with the first move: a closed-loop-like sequence.
        let du = a.first_move();
        for ax in 0..3 {
            u[ax] += du[ax];
            x[ax] += 0.01 * x[3 + ax] + 0.5e-4 * u[ax];
            x[3 + ax] += 0.01 * u[ax];
        }
    }
    assert!(worst <= 1e-9, "data updating vs fresh: {worst:e}");
}

#[test]
fn debug_is_informative() {
    let m = ClarabelMpc::new(
        &mpc(0.1, 10, 3, 1, [1e4; 3], [1.0; 3]),
        0.01,
        &ReferenceSettings::default(),
    )
    .unwrap();
    let d = format!("{m:?}");
    assert!(d.contains("hp: 10") && d.contains("variables: 69"), "{d}");
}

#[test]
fn controllers_and_laws_can_move_across_threads() {
    fn assert_send<T: Send>() {}
    assert_send::<ClarabelMpc>();
    assert_send::<quadctl_reference::ReferenceController>();
    let _ = Preview::Constant([0.0; 3]);
}
