//! Six and eight rotors: the hummingbird's spec with `layout = "hex-x"` or `"octo-x"` designs,
//! its controller (`Core<_, _, f64, N>`, allocation through the least-norm G⁺) hovers and flies
//! a circle on the simulator's plant of the same rotors, the generated module of that spec
//! (build.rs) commands the same bits, and a rotor count that differs between controller and
//! plant is refused.

use quadctl_codegen::design::law::DesignLaw;
use quadctl_runtime::{Controller, Core, Measurement, ObserverKind};
use quadctl_sim::run::initial_state;
use quadctl_sim::{AnyTrajectory, Plant, PlantInput, SimError, Trajectory};
use quadctl_spec::{Layout, Scenario, Spec};

// Only `PARAMS` and `controller` of each module are used.
#[allow(dead_code)]
mod generated {
    include!(concat!(env!("OUT_DIR"), "/hex_x_fixture.rs"));
    include!(concat!(env!("OUT_DIR"), "/octo_x_fixture.rs"));
}

fn specs_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs")
}

/// The hummingbird's spec text with `layout = "x"` replaced by `layout`.
fn spec_text(layout: &str) -> String {
    let path = specs_dir().join("hummingbird.toml");
    let text = std::fs::read_to_string(&path).expect("hummingbird.toml");
    assert!(text.contains("layout = \"x\""));
    text.replacen("layout = \"x\"", &format!("layout = \"{layout}\""), 1)
}

/// The spec of `layout`, written where a scenario's `from_spec` can find it (a directory of
/// this test's own, under the target's temporary directory).
fn spec_file(layout: &str) -> (Spec, std::path::PathBuf) {
    let dir = std::env::temp_dir().join(format!("quadctl-multirotor-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temporary directory");
    let text = spec_text(layout);
    std::fs::write(dir.join(format!("{layout}.toml")), &text).expect("written");
    let spec = quadctl_spec::parse_spec(&text, &format!("{layout}.toml"))
        .unwrap_or_else(|e| panic!("{layout}: {e}"));
    (spec, dir)
}

/// A calm scenario of `seconds` on `trajectory`, on a plant copied from the spec `layout`.
fn scenario(layout: &str, dir: &std::path::Path, trajectory: &str, seconds: f64) -> Scenario {
    let text = format!(
        "name = \"multirotor\"\nduration = {seconds:?}\ndt = 0.001\nseed = 1\n\
         [plant]\nfrom_spec = \"{layout}.toml\"\n\
         [initial]\nkind = \"on_trajectory\"\n\
         [trajectory]\n{trajectory}\n\
         [wind]\nmodel = \"none\"\n"
    );
    quadctl_spec::parse_scenario_in(&text, "multirotor.toml", dir).unwrap_or_else(|e| panic!("{e}"))
}

/// What a flight of `N` rotors gives: the largest |p − s_p(t)| after `settle` s, the largest
/// deviation of a rotor's speed from their mean at the end, relative to the mean, and whether every command stayed within
/// [0, ω_max] and finite.
struct Flight {
    error_after: f64,
    spread: f64,
    commands_in_range: bool,
}

/// Fly `spec`'s controller (ASTSMDO) on `scenario`'s plant: the simulator's plant and RK4,
/// the controller sampled every T_s with the trajectory's preview, no noise or wind.
fn fly<const N: usize>(spec: &Spec, scenario: &Scenario, settle: f64) -> Flight {
    let design = quadctl_codegen::design(spec).expect("the spec designs");
    let params = spec.core_params_for::<N>().expect("the spec's rotor count");
    let mut core: Core<_, _, f64, N> = Core::new(
        params,
        DesignLaw::<f64>::new(&design.translation),
        DesignLaw::<f64>::new(&design.rotation),
    );
    core.set_observer(ObserverKind::Astsmdo);
    let plant = Plant::<N>::from_scenario(scenario).expect("the plant");
    let trajectory = AnyTrajectory::from_spec(&scenario.trajectory);
    let mut x = initial_state(scenario, &plant, &trajectory).expect("initial state");
    let (dt, ts) = (scenario.dt, spec.sample_time);
    let hold = (ts / dt).round() as usize;
    let steps = (scenario.duration / dt).round() as usize;
    let hp = core.preview_len();
    let mut preview = Vec::new();
    let mut w_cmd = [0.0; N];
    let mut flight = Flight {
        error_after: 0.0,
        spread: 0.0,
        commands_in_range: true,
    };
    for j in 0..steps {
        let t = j as f64 * dt;
        if j % hold == 0 {
            let m = Measurement {
                p: x.p,
                v: x.v,
                eta: x.eta,
                omega: x.omega,
            };
            trajectory.preview(t, ts, hp, &mut preview);
            let cmd = core.step(&m, &preview);
            let w_max = plant.rotor_speed_max();
            flight.commands_in_range &= cmd.w_cmd.iter().all(|w| (0.0..=w_max).contains(w));
            w_cmd = plant.clamp_commands(&cmd.w_cmd);
        }
        plant.step(&mut x, &PlantInput::commands(w_cmd), dt);
        let t = t + dt;
        if t >= settle {
            flight.error_after = flight.error_after.max(trajectory.error(t, &x.p));
        }
        if !x.is_finite() {
            flight.error_after = f64::INFINITY;
            break;
        }
    }
    let mean = x.w.iter().sum::<f64>() / N as f64;
    flight.spread = x.w.iter().fold(0.0f64, |m, w| m.max((w - mean).abs())) / mean;
    flight
}

fn hovers_and_circles<const N: usize>(layout: &str, expected: Layout) {
    let (spec, dir) = spec_file(layout);
    assert_eq!(spec.vehicle.layout, expected);
    assert_eq!(spec.vehicle.rotors.len(), N);

    let hover = scenario(
        layout,
        &dir,
        "kind = \"hover\"\npoint = [0.0, 0.0, 1.0]",
        10.0,
    );
    assert_eq!(hover.plant.rotors.len(), N, "from_spec copies the rotors");
    let f = fly::<N>(&spec, &hover, 0.0);
    assert!(f.commands_in_range, "{layout}: commands left [0, ω_max]");
    // Started on the point at the nominal mass: within 5 mm of it throughout, as the X
    // hummingbird (generated-examples/tests/x_layout.rs).
    assert!(
        f.error_after < 5e-3,
        "{layout}: hover error {} m",
        f.error_after
    );
    // A symmetric ring in level hover: equal rotor speeds (G⁺ shares the weight equally),
    // within 1 % (the observers' residual moments; 0.6 % hex, 0.5 % octo measured).
    assert!(
        f.spread < 0.01,
        "{layout}: rotor speeds {} off their mean",
        f.spread
    );

    // The X hummingbird's circle: 1.5 m at 0.05 Hz at 1 m, within 2 cm after 5 s (2.5 mm and
    // 2.6 mm measured; 1.7 mm in the hover).
    let circle = scenario(
        layout,
        &dir,
        "kind = \"circle\"\nradius = 1.5\nheight = 1.0\nrate = 0.3141592653589793",
        20.0,
    );
    let f = fly::<N>(&spec, &circle, 5.0);
    assert!(f.commands_in_range, "{layout}: commands left [0, ω_max]");
    assert!(
        f.error_after < 0.02,
        "{layout}: circle error after 5 s {} m",
        f.error_after
    );
}

#[test]
fn a_hexarotor_hovers_and_flies_a_circle() {
    hovers_and_circles::<6>("hex-x", Layout::HexX);
}

#[test]
fn an_octorotor_hovers_and_flies_a_circle() {
    hovers_and_circles::<8>("octo-x", Layout::OctoX);
}

#[test]
fn a_plant_of_another_rotor_count_is_refused() {
    let (_, dir) = spec_file("hex-x");
    let s = scenario(
        "hex-x",
        &dir,
        "kind = \"hover\"\npoint = [0.0, 0.0, 1.0]",
        1.0,
    );
    match Plant::<4>::from_scenario(&s) {
        Err(e @ SimError::RotorCount { .. }) => {
            let text = e.to_string();
            assert!(
                text.contains("expected 4") && text.contains("found 6"),
                "{text}"
            );
        }
        other => panic!("a four-rotor plant of six rotors: {other:?}"),
    }
}

/// The generated six- and eight-rotor modules: `PARAMS` is the spec's `core_params_for::<N>()`,
/// and their `Controller` (`Core<_, _, f64, N>`) commands, bit for bit, what the in-memory
/// design's core commands over a circle's samples.
#[test]
fn generated_six_and_eight_rotor_modules_command_the_in_memory_bits() {
    fn same<const N: usize, C: Controller<f64, N>>(
        layout: &str,
        params: quadctl_runtime::CoreParams<f64, N>,
        mut generated: C,
    ) {
        let (spec, dir) = spec_file(layout);
        assert_eq!(
            spec.core_params_for::<N>(),
            Some(params),
            "{layout}: PARAMS"
        );
        let design = quadctl_codegen::design(&spec).expect("designs");
        let mut memory: Core<_, _, f64, N> = Core::new(
            params,
            DesignLaw::<f64>::new(&design.translation),
            DesignLaw::<f64>::new(&design.rotation),
        );
        let s = scenario(
            layout,
            &dir,
            "kind = \"circle\"\nradius = 1.5\nheight = 1.0\nrate = 0.3141592653589793",
            1.0,
        );
        let trajectory = AnyTrajectory::from_spec(&s.trajectory);
        let hp = generated.preview_len();
        assert_eq!(hp, memory.preview_len());
        let mut preview = Vec::new();
        for k in 0..300 {
            let t = k as f64 * spec.sample_time;
            // Off the path by a few centimetres and tilted, so that every term acts.
            let p = trajectory.position(t);
            let m = Measurement {
                p: [p[0] + 0.03, p[1] - 0.02, p[2] + 0.01],
                v: trajectory.velocity(t),
                eta: [0.02, -0.01, 0.05],
                omega: [0.1, -0.05, 0.02],
            };
            trajectory.preview(t, spec.sample_time, hp, &mut preview);
            let (a, b) = (generated.step(&m, &preview), memory.step(&m, &preview));
            assert_eq!(
                a.w_cmd.map(f64::to_bits),
                b.w_cmd.map(f64::to_bits),
                "{layout}: sample {k}"
            );
            assert_eq!(a.saturated, b.saturated);
        }
    }
    same::<6, _>(
        "hex-x",
        generated::hex_x::PARAMS,
        generated::hex_x::controller(),
    );
    same::<8, _>(
        "octo-x",
        generated::octo_x::PARAMS,
        generated::octo_x::controller(),
    );
}
