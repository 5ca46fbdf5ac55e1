//! The plant against closed-form physics.
// Axis-indexed loops over several arrays read better than zipped iterators here.
#![allow(clippy::needless_range_loop)]

mod common;

use quadctl_sim::kinematics::{mul, EulerTrig};
use quadctl_sim::{Plant, PlantInput, PlantState};
use quadctl_spec::WindCoupling;

fn plant_with(f: impl FnOnce(&mut quadctl_spec::Plant)) -> Plant {
    let mut p = common::paper_plant();
    f(&mut p);
    Plant::<4>::new(&p, WindCoupling::Drag, p.drag, 0.05).expect("valid plant")
}

fn norm(a: &[f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

#[test]
fn exact_hover_commands_keep_the_vehicle_still() {
    let plant = plant_with(|p| p.delta_mass = 0.0);
    let w0 = plant.hover_speed();
    let p0 = [1.0, -2.0, 2.0];
    let mut x = PlantState {
        p: p0,
        w: [w0; 4],
        ..PlantState::default()
    };
    let input = PlantInput::commands([w0; 4]);
    for _ in 0..10_000 {
        plant.step(&mut x, &input, 1e-3);
    }
    let drift = norm(&[x.p[0] - p0[0], x.p[1] - p0[1], x.p[2] - p0[2]]);
    assert!(drift <= 1e-9, "drift {drift:e} m over 10 s");
    assert!(norm(&x.eta) <= 1e-12 && norm(&x.omega) <= 1e-12);
}

#[test]
fn free_fall_gives_minus_g() {
    let plant = plant_with(|p| p.drag = 0.0);
    let g = plant.gravity();
    let mut x = PlantState {
        p: [0.0, 0.0, 100.0],
        ..PlantState::default()
    };
    let input = PlantInput::commands([0.0; 4]);
    let d = plant.derivative(&x, &input);
    assert_eq!(d.v, [0.0, 0.0, -g]);
    for _ in 0..2000 {
        plant.step(&mut x, &input, 1e-3);
    }
    // RK4 integrates the quadratic exactly; only rounding remains.
    assert!((x.v[2] + 2.0 * g).abs() < 1e-10, "vz {}", x.v[2]);
    assert!(
        (x.p[2] - (100.0 - 0.5 * g * 4.0)).abs() < 1e-9,
        "z {}",
        x.p[2]
    );
    assert!(x.p[0].abs() < 1e-15 && x.p[1].abs() < 1e-15);
}

#[test]
fn torque_free_rotation_conserves_momentum_and_energy() {
    // Asymmetric inertia, spin about the major axis (stable, θ stays small), rotors off.
    let mut p = common::paper_plant();
    p.inertia = [0.3125, 0.4, 0.625];
    let plant = Plant::<4>::new(&p, WindCoupling::Drag, 0.25, 0.05).unwrap();
    let j = plant.inertia();
    let mut x = PlantState {
        eta: [0.1, 0.05, 0.0],
        omega: [0.3, -0.2, 2.0],
        ..PlantState::default()
    };
    let momentum = |x: &PlantState| {
        let r = EulerTrig::new(&x.eta).rotation();
        mul(
            &r,
            &[j[0] * x.omega[0], j[1] * x.omega[1], j[2] * x.omega[2]],
        )
    };
    let energy = |x: &PlantState| 0.5 * (0..3).map(|i| j[i] * x.omega[i] * x.omega[i]).sum::<f64>();
    let (l0, e0) = (momentum(&x), energy(&x));
    let input = PlantInput::commands([0.0; 4]);
    let mut max_theta: f64 = 0.0;
    for _ in 0..10_000 {
        plant.step(&mut x, &input, 1e-3);
        max_theta = max_theta.max(x.eta[1].abs());
    }
    let l1 = momentum(&x);
    let dl = norm(&[l1[0] - l0[0], l1[1] - l0[1], l1[2] - l0[2]]) / norm(&l0);
    let de = (energy(&x) - e0).abs() / e0;
    assert!(
        max_theta < 1.0,
        "Euler singularity approached: θ {max_theta}"
    );
    // RK4 at 1 ms on rates of ~2 rad/s: local error ~(ωh)⁵ ≈ 3e-14 a step.
    assert!(dl < 1e-9, "relative angular momentum change {dl:e}");
    assert!(de < 1e-9, "relative energy change {de:e}");
    // The rotation really happened (ψ turned several times).
    assert!(x.eta[2].abs() > 10.0);
}

#[test]
fn vertical_terminal_velocity_matches_kd() {
    // Rotors off, level, drag only: m·v̇ = −k_d·v − m·g, v(t) = −(mg/k_d)(1 − e^{−k_d t/m}).
    let plant = plant_with(|p| p.delta_mass = 0.0);
    let (m, g, kd) = (5.0, 9.81, 0.25);
    let v_term = -m * g / kd;
    let mut x = PlantState {
        p: [0.0, 0.0, 1e5],
        ..PlantState::default()
    };
    let input = PlantInput::commands([0.0; 4]);
    let dt = 0.01;
    for k in 1..=30_000 {
        plant.step(&mut x, &input, dt);
        if k % 1000 == 0 {
            let t = k as f64 * dt;
            let exact = v_term * (1.0 - (-kd * t / m).exp());
            assert!(
                (x.v[2] - exact).abs() < 1e-9 * v_term.abs(),
                "t {t}: {} vs {exact}",
                x.v[2]
            );
        }
    }
    // 300 s = 15 time constants: within 1e-6 of the terminal velocity.
    assert!(
        (x.v[2] / v_term - 1.0).abs() < 1e-6,
        "vz {} vs {v_term}",
        x.v[2]
    );
}

#[test]
fn mean_wind_drags_the_vehicle_to_the_wind_speed() {
    // Level hover thrust, k_w = k_d: m·v̇ = k_d·(w − v) horizontally, so v → w.
    let plant = plant_with(|p| p.delta_mass = 0.0);
    let w0 = plant.hover_speed();
    let wind = [3.0, -1.0, 0.0];
    let input = PlantInput {
        w_cmd: [w0; 4],
        wind,
        efficiency: [1.0; 4],
    };
    let mut x = PlantState {
        p: [0.0, 0.0, 2.0],
        w: [w0; 4],
        ..PlantState::default()
    };
    let dt = 0.01;
    for _ in 0..20_000 {
        plant.step(&mut x, &input, dt);
    }
    let decay = (-0.25 * 200.0 / 5.0f64).exp();
    for i in 0..2 {
        let exact = wind[i] * (1.0 - decay);
        assert!(
            (x.v[i] - exact).abs() < 1e-9,
            "axis {i}: {} vs {exact}",
            x.v[i]
        );
    }
    assert!(x.v[2].abs() < 1e-9 && norm(&x.eta) < 1e-12);
}

#[test]
fn wind_moment_is_arm_times_e3_cross_force() {
    let p = common::paper_plant();
    let plant = Plant::<4>::new(&p, WindCoupling::DragWithMoment, 0.25, 0.05).unwrap();
    let x = PlantState::default();
    let input = PlantInput {
        w_cmd: [0.0; 4],
        wind: [2.0, 1.0, 0.0],
        efficiency: [1.0; 4],
    };
    let d = plant.derivative(&x, &input);
    // Level: F_w = k_w·(2, 1, 0); e3 × F_w = (−F_y, F_x, 0).
    let expect = [-0.05 * 0.25 * 1.0 / 0.3125, 0.05 * 0.25 * 2.0 / 0.3125, 0.0];
    for i in 0..3 {
        assert!(
            (d.omega[i] - expect[i]).abs() < 1e-15,
            "{:?} vs {expect:?}",
            d.omega
        );
    }
}

#[test]
fn rotor_lag_reaches_63_percent_at_tc() {
    let plant = plant_with(|_| {});
    let mut x = PlantState::default();
    let input = PlantInput::commands([1000.0; 4]);
    for _ in 0..10 {
        plant.step(&mut x, &input, 1e-3); // 10 × 1 ms = T_c
    }
    let frac = x.w[0] / 1000.0;
    // RK4 on ẇ = −w/T_c at h = T_c/10: relative error below 1e-6.
    assert!((frac - (1.0 - (-1.0f64).exp())).abs() < 1e-6, "{frac}");
    assert!((0.632..0.633).contains(&frac));
}

#[test]
fn commands_are_clamped_to_the_speed_limit() {
    let plant = plant_with(|_| {});
    assert_eq!(
        plant.clamp_commands(&[5000.0, -3.0, f64::NAN, 100.0]),
        [4000.0, 0.0, 0.0, 100.0]
    );
}

#[test]
fn allocation_inverts_g() {
    let plant = plant_with(|_| {});
    let b = plant.lift_coefficient();
    for w in [
        [2000.0, 2100.0, 1900.0, 2050.0],
        [10.0, 3000.0, 0.0, 1500.0],
        [2392.0; 4],
    ] {
        let (t, m) = plant.mixer(&w, &[1.0; 4]);
        let f = plant.allocate(t, &m);
        for i in 0..4 {
            let exact = b * w[i] * w[i];
            assert!(
                (f[i] - exact).abs() <= 1e-12 * t,
                "rotor {i}: {} vs {exact}",
                f[i]
            );
        }
        let w_back = plant.rotor_commands(t, &m);
        for i in 0..4 {
            // Compare forces: √ amplifies rounding near w = 0.
            let (fb, fe) = (b * w_back[i] * w_back[i], b * w[i] * w[i]);
            assert!(
                (fb - fe).abs() <= 1e-12 * t,
                "rotor {i}: {} vs {}",
                w_back[i],
                w[i]
            );
        }
    }
}

#[test]
fn accelerations_match_the_time_derivative_of_the_rates() {
    // η̈ must equal d/dt(η̇) along the flow; v̇ is the derivative itself.
    let plant = plant_with(|_| {});
    let w0 = plant.hover_speed();
    let x = PlantState {
        p: [1.0, 2.0, 3.0],
        v: [0.5, -0.2, 0.1],
        eta: [0.2, -0.3, 0.7],
        omega: [0.4, -0.6, 0.3],
        w: [w0 + 50.0, w0 - 20.0, w0, w0 + 10.0],
    };
    let input = PlantInput {
        w_cmd: [w0; 4],
        wind: [1.0, 0.5, -0.2],
        efficiency: [1.0, 0.7, 1.0, 1.0],
    };
    let acc = plant.accelerations(&x, &input);
    let dx = plant.derivative(&x, &input);
    let h = 1e-6;
    let shifted = |s: f64| {
        let mut y = x;
        for i in 0..3 {
            y.p[i] += s * dx.p[i];
            y.v[i] += s * dx.v[i];
            y.eta[i] += s * dx.eta[i];
            y.omega[i] += s * dx.omega[i];
        }
        for i in 0..4 {
            y.w[i] += s * dx.w[i];
        }
        plant.derivative(&y, &input).eta
    };
    let (a, b) = (shifted(h), shifted(-h));
    for i in 0..3 {
        let fd = (a[i] - b[i]) / (2.0 * h);
        assert!(
            (fd - acc.eta_ddot[i]).abs() < 1e-6,
            "axis {i}: {fd} vs {}",
            acc.eta_ddot[i]
        );
    }
    assert_eq!(acc.v_dot, dx.v);
}

#[test]
fn hover_thrust_of_the_nominal_mass_leaves_the_matched_mass_disturbance() {
    // Thrust for 5 kg on a 7 kg truth: v̇_z = −Δm/(m+Δm)·g, the d_t of docs/model.md,
    // "Dynamic inversion", eq. 18, with u_t = 0.
    let plant = plant_with(|_| {});
    let w_nominal = (5.0 * 9.81 / (4.0 * 3.0e-6f64)).sqrt();
    let x = PlantState {
        w: [w_nominal; 4],
        ..PlantState::default()
    };
    let acc = plant.accelerations(&x, &PlantInput::commands([w_nominal; 4]));
    assert!(
        (acc.v_dot[2] + 2.0 / 7.0 * 9.81).abs() < 1e-12,
        "{:?}",
        acc.v_dot
    );
}

#[test]
fn invalid_plant_parameters_are_errors() {
    let mut p = common::paper_plant();
    p.rotor_time_constant = 0.0;
    assert!(Plant::<4>::new(&p, WindCoupling::Drag, 0.25, 0.05).is_err());
    let mut p = common::paper_plant();
    p.inertia[1] = f64::NAN;
    assert!(Plant::<4>::new(&p, WindCoupling::Drag, 0.25, 0.05).is_err());
}
