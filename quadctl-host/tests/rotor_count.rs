//! The in-memory controllers (behind `quadctl fly`, replay and the Python package) command the
//! spec's rotors, 4, 6 or 8, and fly on a plant of as many.

use std::path::Path;

use quadctl_host::{InMemoryError, InMemoryLaw};
use quadctl_runtime::{Controller, ObserverKind};
use quadctl_sim::{AnyController, RunOptions};
use quadctl_spec::{layout_rotors, Layout, Precision, Spec};

fn specs() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../specs"))
}

#[test]
fn a_law_builds_controllers_of_its_own_rotor_count_only() {
    for (layout, n) in [(Layout::HexX, 6), (Layout::OctoX, 8)] {
        let mut spec = Spec::paper();
        spec.vehicle.layout = layout;
        spec.vehicle.rotors = layout_rotors(layout, 0.5, 3.0e-6, 1.0e-7).expect("named");
        let law = InMemoryLaw::new(&spec).expect("designs");
        assert_eq!(law.rotors(), n);
        match law.build::<4>(ObserverKind::None) {
            Err(InMemoryError::RotorCount(got)) => assert_eq!(got, n),
            other => panic!("{n} rotors as 4: {:?}", other.map(|c| c.precision())),
        }
        let any = law.build_any(ObserverKind::Astsmdo).expect("its own count");
        assert_eq!(any.rotors(), n);
        assert_eq!(any.preview_len(), 150);
    }
    let paper = InMemoryLaw::new(&Spec::paper()).expect("designs");
    assert!(matches!(
        paper.build::<6>(ObserverKind::None),
        Err(InMemoryError::RotorCount(4))
    ));
    assert!(matches!(
        paper.build_any(ObserverKind::None),
        Ok(AnyController::Four(_))
    ));
}

/// The hexarotor (`specs/hexarotor.toml`) flies its circle in f64 and f32, keeps tracking it
/// to a few centimetres through the loss of 30 % of one rotor's thrust at 8 s, and that rotor
/// is then asked for more than the others.
#[test]
fn a_hexarotor_flies_its_circle_through_a_rotor_fault() {
    let spec = quadctl_spec::load_spec(&specs().join("hexarotor.toml")).expect("the spec");
    let scenario = quadctl_spec::load_scenario(&specs().join("scenarios/hexarotor-circle.toml"))
        .expect("the scenario");
    assert_eq!(scenario.plant.rotors.len(), 6);
    let options = RunOptions {
        log: true,
        ..RunOptions::default()
    };
    let mut rms = Vec::new();
    for precision in [Precision::F64, Precision::F32] {
        let mut spec = spec.clone();
        spec.precision = precision;
        let law = InMemoryLaw::new(&spec).expect("designs");
        let mut c = law.build::<6>(ObserverKind::Astsmdo).expect("six rotors");
        let flight = quadctl_sim::run(&mut c, &scenario, &options).expect("flies");
        assert!(!flight.diverged, "{precision:?}: {:?}", flight.reason);
        let m = &flight.metrics;
        assert_eq!(m.rotor.len(), 6);
        assert!(
            m.tracking_rms < 0.05 && m.tracking_max < 0.15,
            "{precision:?}: {} / {} m",
            m.tracking_rms,
            m.tracking_max
        );
        // After the fault, the weakened rotor 2 is commanded the fastest of the six to make up
        // its thrust (the observers see the lost moment; the allocation spreads the rest).
        let late: Vec<_> = flight.log.iter().filter(|r| r.t > 12.0).collect();
        let mean = |i: usize| late.iter().map(|r| r.w_cmd[i]).sum::<f64>() / late.len() as f64;
        let others = [0, 2, 3, 4, 5].map(mean).into_iter().fold(0.0, f64::max);
        assert!(
            mean(1) > 1.05 * others,
            "{precision:?}: {:?}",
            late[0].w_cmd
        );
        assert_eq!(late[0].w_cmd.len(), 6);
        rms.push(m.tracking_rms);
    }
    // f32 flies the f64 controller's flight to within a millimetre of RMS.
    assert!((rms[0] - rms[1]).abs() < 1e-3, "{rms:?}");

    // The same flight through the run-time rotor count is the typed one, bit for bit.
    let law = InMemoryLaw::new(&spec).expect("designs");
    let mut typed = law.build::<6>(ObserverKind::Astsmdo).expect("six rotors");
    let mut any = law.build_any(ObserverKind::Astsmdo).expect("six rotors");
    let short = RunOptions {
        duration: Some(2.0),
        ..RunOptions::default()
    };
    let a = quadctl_sim::run(&mut typed, &scenario, &short).expect("flies");
    let b = any.fly(&scenario, &short).expect("flies");
    assert_eq!(a, b);
    assert_eq!(typed.preview_len(), any.preview_len());
}

/// `quadctl check` designs and analyses a six-rotor spec: its thrust authority counts six rotors.
#[test]
fn check_counts_every_rotor_of_a_hexarotor() {
    let text = quadctl_spec::PAPER_SPEC.replacen("[vehicle]", "[vehicle]\nlayout = \"hex-x\"", 1);
    let loaded = quadctl_host::LoadedSpec::from_text(&text, "hex.toml").expect("a valid spec");
    assert_eq!(loaded.spec.vehicle.rotors.len(), 6);
    let check =
        quadctl_host::Check::run(&loaded, &quadctl_host::CheckOptions::default()).expect("checks");
    let v = check.json();
    let thrust_max = v["closed_loop"]["authority"]["thrust_max"]
        .as_f64()
        .expect("a figure");
    // 6 · 3e-6 · 4000² = 288 N (the paper's four rotors give 192 N).
    assert!((thrust_max - 288.0).abs() < 1e-9, "{thrust_max}");
    assert!(check.text().contains("6*b*w_max^2"), "{}", check.text());
}
