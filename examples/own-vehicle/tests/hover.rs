//! The vehicle flies its own scenario: no divergence, and it holds the hover point.

use std::path::Path;

use quadctl_sim::{run, RunOptions};

#[test]
fn my_quad_holds_its_hover_point() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/hover.toml");
    let scenario = quadctl_spec::load_scenario(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scenario.plant.mass, 1.2, "the plant is the spec's vehicle");

    let mut controller = own_vehicle::my_quad::controller();
    let result =
        run(&mut controller, &scenario, &RunOptions::default()).unwrap_or_else(|e| panic!("{e}"));
    assert!(!result.diverged, "{:?}", result.reason);
    let m = &result.metrics;
    assert!(
        (m.t_end - scenario.duration).abs() < 1e-6,
        "flew {} s",
        m.t_end
    );
    // Measured: 1.2 cm on average, 2.6 cm at worst (the payload sag, before the observer
    // takes it out, and the gusts).
    let mean_error = m.iae / m.t_end;
    assert!(
        mean_error < 0.03 && m.max_error < 0.06,
        "mean error {mean_error:.4} m, max {:.4} m",
        m.max_error
    );
}
