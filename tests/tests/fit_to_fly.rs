//! The whole-loop analysis against flight: what `quadctl check` predicts for the MPC alone
//! (the stable interval of truth masses, the delay margin) is what the simulator shows.
//!
//! Each flight is a hover with a 5 cm lateral offset and no wind, flown by the MPC alone
//! (the design's unconstrained law) on the full nonlinear plant (RK4 at 1 ms, rotor lag
//! 0.01 s). The loop is stable when the tilt oscillation the offset starts decays: the largest
//! |φ|, |θ| over the last 5 s is below the one over 5–10 s; unstable when it grows (or the
//! flight is stopped as diverged). Masses are flown [`MASS_MARGIN`] kg either side of the
//! predicted boundary, delays one sample either side of the margin.

use quadctl_codegen::design::closed_loop::{self, HoverLoop, LoopInputs};
use quadctl_codegen::design::law::DesignLaw;
use quadctl_runtime::{Core, ObserverKind};
use quadctl_spec::{InitialState, Scenario, Spec, Trajectory, WindModel};

/// How far from the predicted mass boundary the flights are, kg (the tolerance of the claim).
const MASS_MARGIN: f64 = 0.15;
/// Flight length, s.
const DURATION: f64 = 60.0;

fn hover_kick(truth_mass: f64, delay: usize) -> Scenario {
    let mut s = Scenario::paper();
    s.name = "hover-kick".into();
    s.duration = DURATION;
    s.plant.delta_mass = truth_mass - s.plant.mass;
    s.faults.delay_samples = delay;
    s.trajectory = Trajectory::Hover {
        point: [0.0, 0.0, 2.0],
    };
    s.wind.model = WindModel::None;
    s.initial = InitialState::Explicit {
        p: [0.05, -0.05, 2.0],
        v: [0.0; 3],
        eta: [0.0; 3],
        omega: [0.0; 3],
    };
    s
}

/// Fly the MPC alone; `true` when the tilt oscillation decays.
fn decays(spec: &Spec, truth_mass: f64, delay: usize) -> bool {
    let design = quadctl_codegen::design(spec).unwrap();
    let mut params = quadctl_reference::core_params(spec);
    params.observer.kind = ObserverKind::None;
    let mut c = Core::new(
        params,
        DesignLaw::new(&design.translation),
        DesignLaw::new(&design.rotation),
    );
    let options = quadctl_sim::RunOptions {
        log: true,
        ..Default::default()
    };
    let r = quadctl_sim::run(&mut c, &hover_kick(truth_mass, delay), &options).unwrap();
    if r.diverged {
        return false;
    }
    let tilt = |from: f64, to: f64| {
        r.log
            .iter()
            .filter(|row| row.t >= from && row.t < to)
            .map(|row| row.eta[0].abs().max(row.eta[1].abs()))
            .fold(0.0, f64::max)
    };
    tilt(DURATION - 5.0, DURATION + 1.0) < tilt(5.0, 10.0)
}

/// The specs checked: the paper's, the shipped robust tuning, and the paper's with a slower
/// translational weight (another boundary and margin).
fn specs() -> Vec<(&'static str, Spec)> {
    let robust =
        quadctl_spec::parse_spec(include_str!("../../specs/robust.toml"), "specs/robust.toml")
            .unwrap();
    let mut slower = Spec::paper();
    slower.name = "paper-r0.01".into();
    slower.translation.r = [0.01; 3];
    vec![
        ("paper", Spec::paper()),
        ("robust", robust),
        ("paper, r = 0.01", slower),
    ]
}

#[test]
fn the_stable_mass_boundary_is_where_flight_finds_it() {
    for (name, spec) in specs() {
        let design = quadctl_codegen::design(&spec).unwrap();
        let inputs = LoopInputs {
            rotor_time_constant: 0.01,
            mass_range: [spec.vehicle.mass; 2],
            delay: 0,
        };
        let a = closed_loop::analyse(&design, &inputs, 7.0, false);
        let lo = a
            .stable_mass
            .and_then(|[lo, _]| lo)
            .unwrap_or_else(|| panic!("{name}: no lower end of the stable masses"));
        assert!(
            decays(&spec, lo + MASS_MARGIN, 0),
            "{name}: predicted stable from {lo:.3} kg, but {:.3} kg does not settle",
            lo + MASS_MARGIN
        );
        assert!(
            !decays(&spec, lo - MASS_MARGIN, 0),
            "{name}: predicted unstable below {lo:.3} kg, but {:.3} kg settles",
            lo - MASS_MARGIN
        );
    }
}

#[test]
fn the_delay_margin_is_where_flight_finds_it() {
    for (name, spec) in specs() {
        let design = quadctl_codegen::design(&spec).unwrap();
        let margin = HoverLoop::new(&design, 0.01).delay_margin(7.0);
        assert!(margin >= 0, "{name}: unstable at 7 kg without delay");
        let d = margin as usize;
        assert!(
            decays(&spec, 7.0, d),
            "{name}: predicted stable with {d} samples of delay, flight is not"
        );
        assert!(
            !decays(&spec, 7.0, d + 1),
            "{name}: predicted unstable with {} samples of delay, flight settles",
            d + 1
        );
    }
}

/// The paper's tuning, as the analysis reports it: unstable at its own 5 kg, stable from a
/// little under 5.6 kg, two samples of delay margin at the paper's 7 kg.
#[test]
fn the_paper_spec_is_reported_unstable_at_its_nominal_mass() {
    let spec = Spec::paper();
    let design = quadctl_codegen::design(&spec).unwrap();
    let a = closed_loop::analyse(&design, &LoopInputs::from_spec(&spec), 5.0, false);
    assert!(!a.stable && a.spectral_radius > 1.0);
    assert!(!a.certified);
    assert!(!a.problems().is_empty());
    let lo = a.stable_mass.and_then(|[lo, _]| lo).unwrap();
    assert!((5.25..5.75).contains(&lo), "{lo}");
    assert_eq!(HoverLoop::new(&design, 0.01).delay_margin(7.0), 2);
}

/// Between the predicted boundary (5.594 kg) and the mass below which a 100 s flight of the
/// paper's orbit is stopped as diverged (≈ 5.45 kg), the loop is unstable but slow: at 5.5 kg
/// (ρ ≈ 1.0006 a sample) the orbit flight is not stopped, yet its 0.3 Hz roll swing more
/// than doubles from the first 20 s to the last; at 6 kg it does not grow. (Just inside the
/// boundary the gusts keep a lightly damped mode ringing, so the orbit with wind cannot
/// place the boundary itself: the windless hovers above do.)
#[test]
fn the_paper_orbit_at_5_5_kg_is_a_slow_divergence() {
    let spec = Spec::paper();
    let design = quadctl_codegen::design(&spec).unwrap();
    let tilt_growth = |mass: f64| {
        let mut params = quadctl_reference::core_params(&spec);
        params.observer.kind = ObserverKind::None;
        let mut c = Core::new(
            params,
            DesignLaw::new(&design.translation),
            DesignLaw::new(&design.rotation),
        );
        let mut s = Scenario::paper();
        s.plant.delta_mass = mass - s.plant.mass;
        let options = quadctl_sim::RunOptions {
            log: true,
            ..Default::default()
        };
        let r = quadctl_sim::run(&mut c, &s, &options).unwrap();
        assert!(!r.diverged, "{mass} kg: stopped at {} s", r.metrics.t_end);
        // The orbit tilts the vehicle once a lap (90 s); the instability is a 0.3 Hz swing
        // around that, measured against the centred 3 s mean.
        let roll: Vec<(f64, f64)> = r.log.iter().map(|x| (x.t, x.eta[0])).collect();
        let half = 150; // samples of 0.01 s
        let swing = |from: f64, to: f64| {
            (half..roll.len() - half)
                .filter(|&k| roll[k].0 >= from && roll[k].0 < to)
                .map(|k| {
                    let w = &roll[k - half..=k + half];
                    let mean = w.iter().map(|p| p.1).sum::<f64>() / w.len() as f64;
                    (roll[k].1 - mean).abs()
                })
                .fold(0.0, f64::max)
        };
        swing(80.0, 98.0) / swing(10.0, 30.0)
    };
    let unstable = tilt_growth(5.5);
    let stable = tilt_growth(6.0);
    assert!(unstable > 2.0, "5.5 kg: roll swing grew {unstable}x");
    assert!(stable < 1.0, "6 kg: roll swing grew {stable}x");
}
