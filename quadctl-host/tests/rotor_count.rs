//! The in-memory controllers (behind `quadctl fly`, replay and the Python package) command four
//! rotors: a six- or eight-rotor spec is refused with its count, not flown with a NaN mixer.

use quadctl_host::{InMemoryError, InMemoryLaw};
use quadctl_spec::{layout_rotors, Layout, Spec};

#[test]
fn six_and_eight_rotor_specs_are_refused_with_their_count() {
    for (layout, n) in [(Layout::HexX, 6), (Layout::OctoX, 8)] {
        let mut spec = Spec::paper();
        spec.vehicle.layout = layout;
        spec.vehicle.rotors = layout_rotors(layout, 0.5, 3.0e-6, 1.0e-7).expect("named");
        match InMemoryLaw::new(&spec) {
            Err(InMemoryError::RotorCount(got)) => assert_eq!(got, n),
            other => panic!("{n} rotors: {:?}", other.map(|l| l.precision())),
        }
    }
    assert!(InMemoryLaw::new(&Spec::paper()).is_ok());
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
