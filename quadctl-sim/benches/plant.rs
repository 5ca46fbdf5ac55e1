//! RK4 step of the plant (target ≥ 1 M steps/s on one core):
//! `cargo bench -p quadctl-sim -- --quick`.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use quadctl_sim::{Plant, PlantInput, PlantState, WindField};
use quadctl_spec::WindCoupling;

fn paper_plant() -> quadctl_spec::Plant {
    quadctl_spec::Plant {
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

fn bench_step(c: &mut Criterion) {
    let plant = Plant::<4>::new(&paper_plant(), WindCoupling::DragWithMoment, 0.25, 0.05)
        .expect("valid plant");
    let w0 = plant.hover_speed();
    let input = PlantInput {
        w_cmd: [w0 + 10.0, w0 - 5.0, w0 + 3.0, w0 - 8.0],
        wind: [1.0, -0.5, 0.2],
        efficiency: [1.0; 4],
    };
    let start = PlantState {
        p: [0.0, 5.0, 2.0],
        v: [0.35, 0.0, 0.0],
        eta: [0.02, -0.01, 0.1],
        omega: [0.01, 0.02, -0.01],
        w: [w0; 4],
    };
    c.bench_function("plant_rk4_step", |b| {
        let mut x = start;
        b.iter(|| {
            plant.step(black_box(&mut x), black_box(&input), black_box(1e-3));
            // Keep the state bounded over millions of iterations.
            if x.omega[0].abs() > 10.0 {
                x = start;
            }
        })
    });
}

/// What the runner pays per plant step: the RK4 step plus one Dryden update.
fn bench_step_with_wind(c: &mut Criterion) {
    let plant =
        Plant::<4>::new(&paper_plant(), WindCoupling::Drag, 0.25, 0.05).expect("valid plant");
    let w0 = plant.hover_speed();
    let wind = quadctl_spec::Wind {
        model: quadctl_spec::WindModel::Dryden8785c,
        altitude: 2.0,
        w20: 7.7,
        airspeed: 5.0,
        mean: [0.0; 3],
        coupling: WindCoupling::Drag,
        drag: 0.25,
        moment_arm: 0.05,
    };
    let mut field = WindField::new(&wind, 1.0, 1e-3, 1).expect("valid wind");
    let start = PlantState {
        p: [0.0, 5.0, 2.0],
        w: [w0; 4],
        ..PlantState::default()
    };
    c.bench_function("plant_rk4_step_with_dryden", |b| {
        let mut x = start;
        b.iter(|| {
            let input = PlantInput {
                w_cmd: [w0; 4],
                wind: field.velocity(),
                efficiency: [1.0; 4],
            };
            plant.step(black_box(&mut x), black_box(&input), black_box(1e-3));
            field.advance();
            if x.v[0].abs() > 10.0 {
                x = start;
            }
        })
    });
}

criterion_group!(benches, bench_step, bench_step_with_wind);
criterion_main!(benches);
