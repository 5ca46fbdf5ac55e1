//! The loop model, its margins and the observer predictions on the paper's design.

use quadctl_spec::{ObserverKind, Spec};

use super::model::radius;
use super::*;

fn paper() -> (Design, HoverLoop) {
    let d = crate::design(&Spec::paper()).unwrap();
    let h = HoverLoop::new(&d, 0.01);
    (d, h)
}

/// The describing-function constant of |σ|^½·sgn σ, by quadrature.
#[test]
fn df_sqrt_is_the_integral() {
    let n = 200_000;
    let h = std::f64::consts::PI / n as f64;
    let integral: f64 = (0..n)
        .map(|i| ((i as f64 + 0.5) * h).sin().powf(1.5) * h)
        .sum();
    assert!((2.0 / std::f64::consts::PI * integral - DF_SQRT).abs() < 1e-8);
}

/// At hover the per-axis design splits the loop: every group's states only feed
/// themselves, and the whole matrix has the groups' spectral radius.
#[test]
fn the_loop_splits_into_the_four_groups() {
    let (_, h) = paper();
    let channels = [Channel::SuperTwisting { k1: 3.0, k2: 40.0 }; 6];
    for delay in [0, 2] {
        let m = h.matrix(7.0, delay, &channels).unwrap();
        let mut covered = vec![false; m.nrows()];
        for g in &GROUPS {
            let idx = HoverLoop::group_states(g, delay);
            for &i in &idx {
                covered[i] = true;
                for j in 0..m.ncols() {
                    if !idx.contains(&j) {
                        assert_eq!(m[(i, j)], 0.0, "{} state {i} reads {j}", g.name);
                    }
                }
            }
        }
        // States outside every group (the unused observer slots) are never read.
        for (j, c) in covered.iter().enumerate() {
            if !c {
                assert!(m.column(j).iter().all(|&v| v == 0.0), "state {j}");
            }
        }
        let whole = radius(&m);
        let split = h.spectral_radius(7.0, delay, &channels);
        assert!((whole - split).abs() < 1e-9, "{whole} vs {split}");
    }
}

/// With a perfect rotor (τ → 0), no delay and the model mass, the translational loop is
/// the MPC on its own model closed through an attitude loop; a heavier truth only lowers
/// the outer gain. The mass interval is monotone in the way the cascade argument says.
#[test]
fn heavier_truth_slows_the_outer_loop_and_stabilises_the_paper_cascade() {
    let (_, h) = paper();
    assert!(h.mpc_radius(5.0, 0) > 1.0);
    assert!(h.mpc_radius(7.0, 0) < 1.0);
    let [lo, hi] = h.stable_mass(0, [1.25, 20.0]).unwrap();
    let lo = lo.unwrap();
    assert!(lo > 5.0 && lo < 7.0, "{lo}");
    assert!(hi.is_none(), "{hi:?}");
    assert!(h.mpc_radius(lo - 2.0 * MASS_RESOLUTION, 0) > 1.0 + RHO_TOLERANCE);
    assert!(h.mpc_radius(lo, 0) <= 1.0 + RHO_TOLERANCE);
}

/// A delay only removes phase: the margin at 7 kg is finite, and every delay beyond it
/// up to a few samples more is unstable too.
#[test]
fn delay_margin_is_the_last_stable_delay() {
    let (_, h) = paper();
    let d = h.delay_margin(7.0);
    assert!((0..MAX_DELAY as i64).contains(&d), "{d}");
    for extra in 1..=3 {
        assert!(h.mpc_radius(7.0, d as usize + extra) > 1.0 + RHO_TOLERANCE);
    }
    assert_eq!(h.delay_margin(5.0), -1);
}

/// The bandwidths are the feedback's: the paper's outer and inner poles are close (≈ 21
/// and 24 rad/s), and the −3 dB figures keep that order and closeness.
#[test]
fn paper_bandwidths_are_close_together() {
    let (_, h) = paper();
    let t = h.bandwidth(false).unwrap();
    let r = h.bandwidth(true).unwrap();
    assert!(t > 10.0 && t < 40.0, "{t}");
    assert!(r > t && r < 3.0 * t, "{t} {r}");
}

/// No observer channel: the prediction says so instead of guessing.
#[test]
fn observer_predictions_cover_every_case() {
    let (d, h) = paper();
    assert!(matches!(
        h.predict(&d.spec, ObserverKind::None, 7.0, 0),
        ObserverPrediction::NotModelled(_)
    ));
    // Unstable MPC at 5 kg: the quasi-linear loop is unstable at large amplitudes too.
    assert_eq!(
        h.predict(&d.spec, ObserverKind::Stsmdo, 5.0, 0),
        ObserverPrediction::Diverges
    );
    match h.predict(&d.spec, ObserverKind::Stsmdo, 7.0, 0) {
        ObserverPrediction::Cycle(c) => {
            assert!(
                c.frequency > 0.0 && c.ripple > 0.0 && c.ripple.is_finite(),
                "{c:?}"
            );
        }
        other => panic!("{other:?}"),
    }
    let mut semi = d.spec.clone();
    semi.observer.discretization = quadctl_spec::Discretization::SemiImplicit;
    assert!(matches!(
        h.predict(&semi, ObserverKind::Stsmdo, 7.0, 0),
        ObserverPrediction::NotModelled(_)
    ));
}

/// Each group's loop is the group's block of the whole matrix.
#[test]
fn a_group_loop_is_its_block_of_the_whole_loop() {
    let (_, h) = paper();
    let channels = [Channel::Smdo { k: 2.0, kf: 0.5 }; 6];
    for delay in [0, 3] {
        let m = h.matrix(7.0, delay, &channels).unwrap();
        let loops = h.group_loops(7.0, delay, &channels).unwrap();
        assert_eq!(loops.len(), GROUPS.len());
        for (a, g) in loops.iter().zip(&GROUPS) {
            let states = HoverLoop::group_states(g, delay);
            for (i, &si) in states.iter().enumerate() {
                for (j, &sj) in states.iter().enumerate() {
                    assert_eq!(a[(i, j)], m[(si, sj)], "{}", g.name);
                }
            }
        }
        // The whole loop's radius, not the groups' one by one.
        let whole = radius(&m);
        let split = h.spectral_radius(7.0, delay, &channels);
        assert!((whole - split).abs() < 1e-9, "{whole} vs {split}");
    }
    assert!(h.group_loops(-1.0, 0, &channels).is_none());
}

/// Every warning reads as the sentence the build and `quadctl check` print.
#[test]
fn warnings_read_as_their_sentences() {
    let cases = [
        (
            Warning::Unstable {
                truth_mass: 5.0,
                spectral_radius: 1.0123456789,
                stable_mass: Some([Some(5.5), None]),
            },
            "the closed loop around hover is unstable at the 5 kg truth mass with no delay \
             (spectral radius 1.012346; stable truth masses: 5.500 kg and up): the vehicle \
             would diverge; slow the translational loop (raise `translation.r`) or see \
             `quadctl check`",
        ),
        (
            Warning::SlowDecay {
                radius: 0.9999,
                mass: 7.0,
                delay: 2,
                time_constant: f64::INFINITY,
                limit: 5.0,
            },
            "the closed loop decays too slowly to hold a set-point over the certified masses: \
             spectral radius 0.999900 at 7.000 kg and 2 samples of delay, no decay at all, \
             more than `analysis.decay_time` = 5 s; check the translational weights \
             (`translation.q` holds the position)",
        ),
        (
            Warning::Authority {
                thrust_max: 100.0,
                formula: "4*b*w_max^2",
                mass: 9.5,
                max_tilt: 0.5,
                thrust_needed: 106.25,
            },
            "the rotors cannot carry the certified envelope: 4*b*w_max^2 = 100.00 N, while \
             9.5 kg (`analysis.mass[1]`) at the 0.5 rad tilt limit (`inversion.max_tilt`) \
             needs 106.25 N; raise `vehicle.rotor_speed_max`, lower the mass or the tilt limit",
        ),
        (
            Warning::Ripple {
                kind: ObserverKind::Stsmdo,
                delay: 1,
                ripple: None,
                budget: 0.25,
            },
            "the stsmdo observer's rotor thrust ripple at 1 samples of delay is predicted to \
             diverge, over the 0.250 N budget (`analysis.ripple_max`); lower the observer \
             gains, certify a shorter `analysis.delay`, or raise the budget",
        ),
        (
            Warning::NotCertified {
                mass_range: [6.0, 8.0],
                delay: 0,
                stable_mass: None,
            },
            "the closed loop is not certified stable for truth masses 6 .. 8 kg at 0 samples \
             of delay (`analysis.mass`, `analysis.delay`; stable there: none in the range \
             searched)",
        ),
    ];
    for (w, text) in &cases {
        assert_eq!(w.to_string(), *text);
    }
    let (a, b) = (&cases[0].0, &cases[4].0);
    assert_eq!(join(&[*a, *b]), format!("{a}; {b}"));
}
