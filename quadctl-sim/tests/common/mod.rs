//! Test scenarios: the spec's embedded paper scenario, and variants built from it in code.
#![allow(dead_code)]

use quadctl_spec::{Faults, Plant, Scenario, Trajectory, Wind, WindCoupling, WindModel};

/// Table 1 truth: m = 5 kg, Δm = 2 kg.
pub fn paper_plant() -> Plant {
    Plant {
        mass: 5.0,
        delta_mass: 2.0,
        arm_length: 0.5,
        inertia: [0.3125, 0.3125, 0.625],
        drag: 0.25,
        lift_coefficient: 3.0e-6,
        torque_coefficient: 1.0e-7,
        layout: quadctl_spec::Layout::Plus,
        rotors: quadctl_spec::layout_rotors(quadctl_spec::Layout::Plus, 0.5, 3.0e-6, 1.0e-7)
            .expect("plus has positions"),
        rotor_time_constant: 0.01,
        rotor_speed_max: 4000.0,
        gravity: 9.81,
    }
}

/// A test wind: Dryden 8785C at 2 m, W20 = 7.7 m/s (15 kt), V = 5 m/s, no mean.
pub fn test_wind() -> Wind {
    Wind {
        model: WindModel::Dryden8785c,
        altitude: 2.0,
        w20: 7.7,
        airspeed: 5.0,
        mean: [0.0; 3],
        coupling: WindCoupling::Drag,
        drag: 0.25,
        moment_arm: 0.05,
    }
}

/// No faults (gust_scale 1; `Faults::default()` would give 0).
pub fn no_faults() -> Faults {
    Faults {
        rotor: None,
        noise: [0.0; 4],
        delay_samples: 0,
        gust_scale: 1.0,
    }
}

/// The paper's scenario as shipped (`specs/scenarios/paper.toml`, embedded in quadctl-spec).
pub fn paper_scenario() -> Scenario {
    Scenario::paper()
}

/// A calm hover at (0, 0, 2) for `duration` s: no wind, Δm = 0.
pub fn calm_hover(duration: f64) -> Scenario {
    let mut s = paper_scenario();
    s.name = "calm-hover".into();
    s.duration = duration;
    s.plant.delta_mass = 0.0;
    s.wind.model = WindModel::None;
    s.trajectory = Trajectory::Hover {
        point: [0.0, 0.0, 2.0],
    };
    s
}
