//! The old name of the rotor torque coefficient, `drag_coefficient`, is still read, with a
//! warning at its file and line that names the new key; the value is the same as under the
//! new name.

use quadctl_spec::{parse_scenario_in_with_warnings, parse_spec_with_warnings, PAPER_SPEC};

#[test]
fn the_old_torque_key_is_read_with_a_warning_naming_the_new_one() {
    let old = PAPER_SPEC.replace("torque_coefficient", "drag_coefficient");
    assert_ne!(
        old, PAPER_SPEC,
        "the paper spec states the torque coefficient"
    );
    let (spec, warnings) = parse_spec_with_warnings(&old, "old.toml").expect("still valid");
    let (new, none) = parse_spec_with_warnings(PAPER_SPEC, "paper.toml").expect("valid");
    assert!(none.is_empty(), "{none:?}");
    assert_eq!(
        spec.vehicle, new.vehicle,
        "the same vehicle under either name"
    );
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    let w = &warnings[0];
    let line = old
        .lines()
        .position(|l| l.starts_with("drag_coefficient"))
        .expect("the line")
        + 1;
    assert_eq!((w.file.as_str(), w.line), ("old.toml", line));
    assert_eq!(w.key, "vehicle.drag_coefficient");
    let text = w.to_string();
    assert!(
        text.starts_with(&format!("old.toml:{line}:")) && text.contains("warning"),
        "{text}"
    );
    assert!(text.contains("`vehicle.torque_coefficient`"), "{text}");
    assert!(
        w.render(&old).contains("drag_coefficient = "),
        "{}",
        w.render(&old)
    );
}

#[test]
fn the_old_torque_key_of_a_plant_is_read_with_a_warning() {
    let text = "name = \"s\"\n[plant]\nmass = 1.0\narm_length = 0.2\ninertia = [0.01, 0.01, 0.02]\n\
                drag = 0.1\nlift_coefficient = 1e-5\ndrag_coefficient = 2e-7\n\
                rotor_time_constant = 0.01\n[trajectory]\nkind = \"hover\"\npoint = [0.0, 0.0, 1.0]\n";
    let (s, warnings) =
        parse_scenario_in_with_warnings(text, "s.toml", std::path::Path::new("")).expect("valid");
    assert_eq!(s.plant.torque_coefficient, 2e-7);
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert_eq!(
        (warnings[0].key.as_str(), warnings[0].line),
        ("plant.drag_coefficient", 8)
    );
    assert!(warnings[0].message.contains("`plant.torque_coefficient`"));
}

#[test]
fn both_names_at_once_are_an_error() {
    let both = PAPER_SPEC.replace(
        "torque_coefficient",
        "drag_coefficient = 1.0e-7\ntorque_coefficient",
    );
    let e = quadctl_spec::parse_spec(&both, "both.toml").expect_err("two names of one value");
    assert_eq!(e.errors.len(), 1, "{e}");
    assert_eq!(e.errors[0].key, "vehicle.drag_coefficient");
}
