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
