//! Six and eight rotors: `layout = "hex-x" | "octo-x"` and six or eight `[[vehicle.rotor]]`
//! tables read into the rotors the allocation is built from.

use quadctl_spec::{hover_forces, parse_spec, Layout};

/// A spec of the 0.5 kg hummingbird's figures with `geometry` appended to `[vehicle]`.
fn spec(geometry: &str) -> String {
    format!(
        "name = \"multi\"\n\
         [vehicle]\nmass = 0.5\narm_length = 0.17\ninertia = [3.65e-3, 3.68e-3, 7.03e-3]\n\
         drag = 0.2\nlift_coefficient = 5.57e-6\ntorque_coefficient = 1.36e-7\n\
         rotor_speed_max = 1500.0\n{geometry}\n\
         [translation]\ntref = 1.5\nhp = 150\nhu = 30\nq = 1.0\nr = 1.0e-3\n\
         [rotation]\ntref = 0.1\nhp = 10\nhu = 3\nq = 1.0e4\nr = 1.0\n"
    )
}

#[test]
fn named_hex_and_octo_layouts_place_six_and_eight_rotors_on_the_arm_circle() {
    for (name, layout, n) in [("hex-x", Layout::HexX, 6), ("octo-x", Layout::OctoX, 8)] {
        let s = parse_spec(&spec(&format!("layout = \"{name}\"")), "multi.toml")
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(s.vehicle.layout, layout);
        assert_eq!(s.vehicle.rotors.len(), n);
        for r in &s.vehicle.rotors {
            let radius = r.position[0].hypot(r.position[1]);
            assert!((radius - 0.17).abs() < 1e-12, "{name}: {r:?}");
        }
        // Hover shares the weight equally.
        let f = hover_forces(&s.vehicle.rotors, 0.5 * 9.81).expect("regular");
        for fi in &f {
            assert!((fi - 0.5 * 9.81 / n as f64).abs() < 1e-12, "{name}: {f:?}");
        }
        assert!(s.core_params_for::<4>().is_none());
        match n {
            6 => assert!(s.core_params_for::<6>().is_some()),
            _ => assert!(s.core_params_for::<8>().is_some()),
        }
    }
}

#[test]
fn six_rotor_tables_are_read_in_order_with_their_spins() {
    let mut tables = String::new();
    for k in 0..6 {
        let a = (30.0f64 - 60.0 * k as f64).to_radians();
        let spin = if k % 2 == 0 { "cw" } else { "ccw" };
        tables += &format!(
            "[[vehicle.rotor]]\nposition = [{:?}, {:?}]\nspin = \"{spin}\"\n",
            0.17 * a.cos(),
            0.17 * a.sin()
        );
    }
    // The tables follow [rotation] in the file, as arrays of tables must.
    let text = spec("") + &tables;
    let s = parse_spec(&text, "multi.toml").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.vehicle.layout, Layout::Rotors);
    assert_eq!(s.vehicle.rotors.len(), 6);
    let named = quadctl_spec::layout_rotors(Layout::HexX, 0.17, 5.57e-6, 1.36e-7).unwrap();
    for (r, n) in s.vehicle.rotors.iter().zip(&named) {
        assert_eq!(r.spin, n.spin);
        assert!((r.position[0] - n.position[0]).abs() < 1e-12);
        assert!((r.position[1] - n.position[1]).abs() < 1e-12);
    }
}
