//! The "x" rotor layout: its G is RotorPy's for the same numbers, G⁻¹ inverts it, and the
//! hummingbird spec (layout "x") hovers and flies a circle on an "x" plant copied from it,
//! while the same controller thinking its rotors are "plus" cannot hold the hover.
// RotorPy's own 11-digit 1/√2, on purpose; index loops read like the matrices they check.
#![allow(clippy::approx_constant, clippy::needless_range_loop)]

use quadctl_codegen::design::law::DesignLaw;
use quadctl_runtime::{Core, CoreParams, Mixer, ObserverKind};
use quadctl_sim::{run, RunOptions, RunResult};
use quadctl_spec::{Layout, Scenario, Spec};

fn specs_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs")
}

fn hummingbird() -> Spec {
    let path = specs_dir().join("hummingbird.toml");
    quadctl_spec::load_spec(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// RotorPy's `f_to_TM·diag(k_eta)` for the hummingbird (vehicles/multirotor.py builds f_to_TM
/// from rotor_pos and rotor_directions in hummingbird_params.py): rows T, Mx, My, Mz, columns
/// ω_i². Written out from its source: rotor_pos = d·(±0.70710678118, ±0.70710678118, 0) in
/// the order (+,+), (+,−), (−,−), (−,+); rotor_directions = [1, −1, 1, −1]; the Mx and My rows
/// are the first two components of r_i × e3 = (y_i, −x_i, 0); the Mz row is (k_m/k_eta)·dir.
fn rotorpy_g(d: f64, k_eta: f64, k_m: f64) -> [[f64; 4]; 4] {
    let a = d * 0.70710678118;
    let pos = [[a, a], [a, -a], [-a, -a], [-a, a]];
    let dir = [1.0, -1.0, 1.0, -1.0];
    let k = k_m / k_eta;
    let mut g = [[0.0; 4]; 4];
    for i in 0..4 {
        let f_to_tm = [1.0, pos[i][1], -pos[i][0], k * dir[i]];
        for r in 0..4 {
            g[r][i] = f_to_tm[r] * k_eta;
        }
    }
    g
}

#[test]
fn x_forward_map_is_rotorpys_and_its_inverse_inverts_it() {
    let spec = hummingbird();
    assert_eq!(spec.vehicle.layout, Layout::X);
    let m: Mixer = spec.core_params().vehicle.mixer;
    let g = m.forward_matrix();
    let rp = rotorpy_g(0.17, 5.57e-6, 1.36e-7);
    for r in 0..4 {
        let scale = rp[r].iter().fold(0.0f64, |s, x| s.max(x.abs()));
        for i in 0..4 {
            // RotorPy writes 1/√2 to 11 digits: 1e-10 relative to the row.
            assert!(
                (g[r][i] - rp[r][i]).abs() <= 1e-10 * scale,
                "G[{r}][{i}] = {} vs RotorPy's {}",
                g[r][i],
                rp[r][i]
            );
        }
    }
    // G·G⁻¹ = I to round-off, with G⁻¹ = diag(1/b)·inverse (squared speeds of a wrench).
    for r in 0..4 {
        for c in 0..4 {
            let sum: f64 = (0..4)
                .map(|i| g[r][i] * m.inverse[i][c] * m.inv_lift[i])
                .sum();
            let expect = if r == c { 1.0 } else { 0.0 };
            assert!((sum - expect).abs() < 1e-12, "(G·G⁻¹)[{r}][{c}] = {sum}");
        }
    }
}

/// The hummingbird in calm air on a plant copied from its spec (`from_spec`), for `seconds`.
fn scenario(trajectory: &str, seconds: f64) -> Scenario {
    scenario_from(trajectory, "kind = \"on_trajectory\"", seconds)
}

/// [`scenario`] with the `[initial]` table `initial`.
fn scenario_from(trajectory: &str, initial: &str, seconds: f64) -> Scenario {
    let text = format!(
        "name = \"x-layout\"\nduration = {seconds:?}\ndt = 0.001\nseed = 1\n\
         [plant]\nfrom_spec = \"hummingbird.toml\"\n\
         [initial]\n{initial}\n\
         [trajectory]\n{trajectory}\n\
         [wind]\nmodel = \"none\"\n"
    );
    quadctl_spec::parse_scenario_in(&text, "x-layout.toml", &specs_dir())
        .unwrap_or_else(|e| panic!("{e}"))
}

fn fly(spec: &Spec, params: CoreParams, scenario: &Scenario) -> RunResult {
    let design = quadctl_codegen::design(spec).expect("the hummingbird designs");
    let mut core = Core::new(
        params,
        DesignLaw::<f64>::new(&design.translation),
        DesignLaw::<f64>::new(&design.rotation),
    );
    core.set_observer(ObserverKind::Astsmdo);
    let options = RunOptions {
        log: true,
        ..RunOptions::default()
    };
    run(&mut core, scenario, &options).expect("the run starts")
}

/// Largest error after `settle` s.
fn error_after(result: &RunResult, settle: f64) -> f64 {
    result
        .log
        .iter()
        .filter(|row| row.t >= settle)
        .map(|row| row.err)
        .fold(0.0, f64::max)
}

#[test]
fn hummingbird_hovers_and_circles_on_x_rotors() {
    let spec = hummingbird();
    let params = spec.core_params();

    let hover = scenario("kind = \"hover\"\npoint = [0.0, 0.0, 1.0]", 10.0);
    assert_eq!(hover.plant.layout, Layout::X, "from_spec copies the layout");
    let r = fly(&spec, params, &hover);
    assert!(!r.diverged, "hover diverged: {:?}", r.reason);
    // Started on the point with the nominal mass: it stays within 5 mm of it (1.5 mm measured,
    // the observers' start-up).
    let e = error_after(&r, 0.0);
    assert!(e < 5e-3, "hover error {e} m");
    // The rotors share the weight as the X geometry asks: equal speeds in level hover.
    let last = r.log.last().expect("logged");
    let spread = last
        .w
        .iter()
        .fold(0.0f64, |m, w| m.max((w - last.w[0]).abs()));
    assert!(spread < 1.0, "rotor speeds {:?}", last.w);

    // A circle of radius 1.5 m at 0.05 Hz (0.47 m/s) at 1 m: within 2 cm once the first 5 s
    // are flown (5.5 mm measured).
    let circle = scenario(
        "kind = \"circle\"\nradius = 1.5\nheight = 1.0\nrate = 0.3141592653589793",
        20.0,
    );
    let r = fly(&spec, params, &circle);
    assert!(!r.diverged, "circle diverged: {:?}", r.reason);
    let e = error_after(&r, 5.0);
    assert!(e < 0.02, "circle error after 5 s: {e} m");
}

#[test]
fn a_plus_allocation_cannot_fly_the_x_plant() {
    // The same controller with the paper's "plus" mixer on the X plant: its roll and pitch
    // moments come out rotated by 45° and its yaw reversed. From a tilted, turning start the
    // X mixer recovers the hover (3.9 mm off after 5 s measured) and the plus one diverges.
    let spec = hummingbird();
    let mut params = spec.core_params();
    let v = &spec.vehicle;
    params.vehicle.mixer =
        Mixer::plus(v.arm_length, v.lift_coefficient, v.torque_coefficient).expect("regular");
    let hover = scenario_from(
        "kind = \"hover\"\npoint = [0.0, 0.0, 1.0]",
        "kind = \"explicit\"\np = [0.0, 0.0, 1.0]\neta = [0.1, -0.1, 0.2]\nomega = [0.0, 0.0, 1.0]",
        10.0,
    );
    let right = fly(&spec, spec.core_params(), &hover);
    let wrong = fly(&spec, params, &hover);
    assert!(!right.diverged);
    let (e_right, e_wrong) = (error_after(&right, 5.0), error_after(&wrong, 5.0));
    assert!(e_right < 0.01, "x mixer: {e_right} m after 5 s");
    assert!(
        wrong.diverged || e_wrong > 10.0 * e_right.max(1e-3),
        "plus mixer on x rotors: {e_wrong} m (x mixer {e_right} m)"
    );
}
