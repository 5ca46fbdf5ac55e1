//! `plant.from_spec`: a scenario's plant from a controller spec's vehicle.

use std::fs;
use std::path::{Path, PathBuf};

use quadctl_spec::*;

fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs/scenarios")
}

/// A hover scenario whose `[plant]` holds `plant` (one key per line).
fn scenario(plant: &str) -> String {
    format!(
        "name = \"mine\"\nduration = 5.0\n\n[plant]\n{plant}\n\n\
         [trajectory]\nkind = \"hover\"\npoint = [0.0, 0.0, 1.0]\n"
    )
}

/// A fresh directory for one test.
fn temp_dir(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("quadctl-from-spec-{}-{test}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).expect("temp dir");
    dir
}

#[test]
fn the_spec_vehicle_is_the_plant_and_the_paper_plant_comes_back() {
    // The paper's spec plus its scenario's Δm and T_c is exactly the paper's plant.
    let text =
        scenario("from_spec = \"../paper.toml\"\ndelta_mass = 2.0\nrotor_time_constant = 0.01");
    let s = parse_scenario_in(&text, "mine.toml", &scenarios_dir()).expect("parses");
    assert_eq!(s.plant, Scenario::paper().plant);
    // The wind's drag default follows the plant's.
    assert_eq!(s.wind.drag, Spec::paper().vehicle.drag);
}

#[test]
fn keys_written_in_plant_override_the_spec() {
    let text = scenario(
        "from_spec = \"../paper.toml\"\nmass = 6.0\ninertia = [0.4, 0.4, 0.7]\ngravity = 9.8",
    );
    let s = parse_scenario_in(&text, "mine.toml", &scenarios_dir()).expect("parses");
    let v = Spec::paper().vehicle;
    assert_eq!(
        (s.plant.mass, s.plant.inertia, s.plant.gravity),
        (6.0, [0.4, 0.4, 0.7], 9.8)
    );
    assert_eq!((s.plant.arm_length, s.plant.drag), (v.arm_length, v.drag));
    // Unset: Δm = 0 and T_c is the spec's analysis value.
    assert_eq!(s.plant.delta_mass, 0.0);
    assert_eq!(
        s.plant.rotor_time_constant,
        Spec::paper().analysis.rotor_time_constant
    );
    // An override obeys the usual rules.
    let text = scenario("from_spec = \"../paper.toml\"\ndrag = -1.0");
    let e = parse_scenario_in(&text, "mine.toml", &scenarios_dir()).unwrap_err();
    assert_eq!(e.errors.len(), 1, "{e}");
    assert_eq!(e.errors[0].key, "plant.drag");
}

#[test]
fn load_scenario_reads_the_path_from_the_scenario_file_directory() {
    let dir = temp_dir("relative");
    fs::create_dir_all(dir.join("vehicles")).expect("dir");
    fs::create_dir_all(dir.join("flights")).expect("dir");
    let spec = PAPER_SPEC
        .replace("mass = 5.0 ", "mass = 1.2 ")
        .replace("name = \"paper\"", "name = \"mine\"")
        + "\n[analysis]\nrotor_time_constant = 0.03\n";
    fs::write(dir.join("vehicles/mine.toml"), spec).expect("write");
    let path = dir.join("flights/hover.toml");
    fs::write(&path, scenario("from_spec = \"../vehicles/mine.toml\"")).expect("write");
    let s = load_scenario(&path);
    let _ = fs::remove_dir_all(&dir);
    let s = s.expect("parses");
    assert_eq!((s.plant.mass, s.plant.rotor_time_constant), (1.2, 0.03));
}

#[test]
fn a_missing_file_is_one_error_at_the_key_naming_the_resolved_path() {
    let text = scenario("from_spec = \"nowhere.toml\"\ndelta_mass = 1.0");
    let e = parse_scenario_in(&text, "mine.toml", Path::new("/nonexistent/quadctl")).unwrap_err();
    assert_eq!(e.errors.len(), 1, "{e}");
    let err = &e.errors[0];
    assert_eq!(
        (err.key.as_str(), err.file.as_str(), err.line, err.column),
        ("plant.from_spec", "mine.toml", 5, 13)
    );
    assert!(
        err.found.contains("/nonexistent/quadctl/nowhere.toml"),
        "{err}"
    );
    assert!(err.expected.contains("readable controller spec"), "{err}");
    // Rendered with the scenario's text, the caret is under the path.
    assert!(
        e.render(&text)
            .contains("5 | from_spec = \"nowhere.toml\"\n  |             ^^^^^^^^^^^^^^"),
        "{}",
        e.render(&text)
    );
}

#[test]
fn a_bad_spec_is_one_error_at_the_key_listing_its_errors_with_their_positions() {
    let dir = temp_dir("bad");
    let spec = PAPER_SPEC
        .replacen("mass = 5.0 ", "mass = -5.0", 1)
        .replacen("hu = 30 ", "hu = 300", 1);
    fs::write(dir.join("bad.toml"), spec).expect("write");
    let text = scenario("from_spec = \"bad.toml\"");
    let e = parse_scenario_in(&text, "mine.toml", &dir).unwrap_err();
    let _ = fs::remove_dir_all(&dir);
    assert_eq!(e.errors.len(), 1, "{e}");
    let err = &e.errors[0];
    assert_eq!((err.key.as_str(), err.line), ("plant.from_spec", 5));
    let bad = dir.join("bad.toml").display().to_string();
    assert!(err.found.contains("2 errors"), "{err}");
    assert_eq!(err.notes.len(), 2, "{err}");
    assert!(
        err.notes[0].starts_with(&format!("{bad}:12:8: vehicle.mass"))
            && err.notes[1].starts_with(&format!("{bad}:26:6: translation.hu")),
        "{err}"
    );
    assert!(err.to_string().contains(&err.notes[1]), "{err}");
}

/// Every error of the spec is listed whole, each with its own file, line and column: in the
/// rendered block (one `= note:` line each) and in the one-line form. None is cut short, however
/// many there are and however long each is.
#[test]
fn every_error_of_a_bad_spec_is_listed_whole() {
    let dir = temp_dir("bad6");
    let spec = PAPER_SPEC
        .replacen("mass = 5.0 ", "mass = -5.0", 1)
        .replacen("drag = 0.25 ", "drag = -1.0 ", 1)
        .replacen("gravity = 9.81 ", "gravity = 1e9 ", 1)
        .replacen("hu = 30 ", "hu = 300", 1)
        .replacen("kind = \"astsmdo\" ", "kind = \"astmdo\" ", 1)
        .replacen("thrust = \"projection\"", "thrust = \"projektion\"", 1);
    fs::write(dir.join("bad6.toml"), &spec).expect("write");
    let own = parse_spec(&spec, &dir.join("bad6.toml").display().to_string()).unwrap_err();
    assert_eq!(own.errors.len(), 6, "{own}");
    let text = scenario("from_spec = \"bad6.toml\"");
    let e = parse_scenario_in(&text, "mine.toml", &dir).unwrap_err();
    let _ = fs::remove_dir_all(&dir);
    assert_eq!(e.errors.len(), 1, "{e}");
    let err = &e.errors[0];
    assert!(err.found.contains("6 errors"), "{err}");
    let rendered = e.render(&text);
    for own in &own.errors {
        let line = own.to_string();
        assert!(err.notes.contains(&line), "{line} not in {:?}", err.notes);
        assert!(
            rendered.contains(&format!("= note: {line}\n")),
            "{rendered}"
        );
        assert!(err.to_string().contains(&line), "{err}");
    }
    assert!(!err.to_string().contains('…'), "{err}");
}

#[test]
fn a_from_spec_that_is_not_a_string_is_a_type_error() {
    let text = scenario("from_spec = 3");
    let e = parse_scenario(&text, "mine.toml").unwrap_err();
    assert_eq!(e.errors.len(), 1, "{e}");
    assert_eq!(e.errors[0].key, "plant.from_spec");
}

#[test]
fn without_from_spec_the_physical_keys_stay_required() {
    let e = parse_scenario(&scenario("delta_mass = 1.0"), "mine.toml").unwrap_err();
    let keys: Vec<&str> = e.errors.iter().map(|e| e.key.as_str()).collect();
    assert!(
        keys.contains(&"plant.mass") && keys.contains(&"plant.rotor_time_constant"),
        "{keys:?}"
    );
}

#[test]
fn a_coefficient_over_a_spec_of_rotor_tables_is_refused_not_ignored() {
    // The rotor tables of the spec fix each rotor's position and coefficients: a vehicle-wide
    // override would fly the spec's own rotors, so it is an error at its key; the plant's own
    // tables are the way to change them. Over a named layout the override applies.
    let dir = temp_dir("rotor-tables");
    let rotors = "\n[[vehicle.rotor]]\nposition = [0.12, 0.12]\nspin = \"cw\"\n\
        [[vehicle.rotor]]\nposition = [0.12, -0.12]\nspin = \"ccw\"\n\
        [[vehicle.rotor]]\nposition = [-0.12, -0.12]\nspin = \"cw\"\n\
        [[vehicle.rotor]]\nposition = [-0.12, 0.12]\nspin = \"ccw\"\n";
    fs::write(dir.join("tables.toml"), format!("{PAPER_SPEC}{rotors}")).expect("write");
    for key in [
        "lift_coefficient = 6e-6",
        "torque_coefficient = 2e-7",
        "arm_length = 0.3",
    ] {
        let text = scenario(&format!("from_spec = \"tables.toml\"\n{key}"));
        let e = parse_scenario_in(&text, "mine.toml", &dir).unwrap_err();
        let name = key.split(' ').next().unwrap();
        assert_eq!(e.errors.len(), 1, "{key}: {e}");
        assert_eq!(e.errors[0].key, format!("plant.{name}"), "{e}");
        assert!(e.errors[0].expected.contains("[[plant.rotor]]"), "{e}");
    }
    let text = scenario("from_spec = \"../hummingbird.toml\"\nlift_coefficient = 6e-6");
    let s = parse_scenario_in(&text, "mine.toml", &scenarios_dir()).expect("parses");
    assert!(s.plant.rotors.iter().all(|r| r.lift_coefficient == 6e-6));
    let _ = fs::remove_dir_all(&dir);
}
