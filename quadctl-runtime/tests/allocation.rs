//! Allocation inverts G exactly when no rotor clips, and reports every clipped rotor; for six
//! and eight rotors, the least-norm G⁺ and the rule that sheds yaw first.
// Index loops over axes read like the maths they check.
#![allow(clippy::needless_range_loop)]

mod common;

use common::{vehicle, Rng};
use quadctl_runtime::allocation::{allocate, rotor_forces, wrench};
use quadctl_runtime::mixer::{hex_x_rotors, octo_x_rotors};
use quadctl_runtime::{Degenerate, Mixer, MixerForm, Rotor, VehicleParams};

/// G(allocation(T, M)) = (T, M) to 1e-9 relative, with no saturation bit, on random wrenches
/// whose rotor forces all lie strictly inside (0, b·ω_max²).
#[test]
fn allocation_inverts_g_when_unsaturated() {
    let veh = vehicle();
    let f_max = veh.lift_coefficient * veh.rotor_speed_max * veh.rotor_speed_max;
    let mut rng = Rng(11);
    let mut checked = 0;
    for _ in 0..5000 {
        let thrust = rng.uniform(0.0, 4.0 * f_max);
        let moment = [
            rng.uniform(-20.0, 20.0),
            rng.uniform(-20.0, 20.0),
            rng.uniform(-1.0, 1.0),
        ];
        let f = rotor_forces(&veh, thrust, &moment);
        if !f.iter().all(|&fi| fi > 0.0 && fi < f_max) {
            continue;
        }
        let a = allocate(&veh, thrust, &moment);
        assert_eq!(a.saturated, 0, "no rotor clipped for {f:?}");
        let (t, m) = wrench(&veh, &a.w_cmd);
        assert!(
            (t - thrust).abs() <= 1e-9 * thrust.max(1.0),
            "T {t} vs {thrust}"
        );
        for k in 0..3 {
            assert!(
                (m[k] - moment[k]).abs() <= 1e-9 * (1.0 + thrust),
                "M{k} {} vs {}",
                m[k],
                moment[k]
            );
        }
        checked += 1;
    }
    assert!(checked > 1000, "{checked}");
}

/// Bit i is set exactly for the rotors whose force is negative (commanded 0) or above the limit
/// (commanded ω_max); the others are unchanged.
#[test]
fn saturation_bits_match_clipped_rotors() {
    let veh = vehicle();
    let w_max = veh.rotor_speed_max;
    let f_max = veh.lift_coefficient * w_max * w_max;
    let mut rng = Rng(12);
    let mut seen = 0u8;
    for _ in 0..5000 {
        let thrust = rng.uniform(-50.0, 6.0 * f_max);
        let moment = [
            rng.uniform(-200.0, 200.0),
            rng.uniform(-200.0, 200.0),
            rng.uniform(-10.0, 10.0),
        ];
        let f = rotor_forces(&veh, thrust, &moment);
        let a = allocate(&veh, thrust, &moment);
        for i in 0..4 {
            let low = f[i] < 0.0;
            let high = f[i] > f_max;
            assert_eq!(
                a.saturated >> i & 1 == 1,
                low || high,
                "rotor {i}: f = {}",
                f[i]
            );
            if low {
                assert_eq!(a.w_cmd[i], 0.0);
            } else if high {
                assert_eq!(a.w_cmd[i], w_max);
            } else {
                assert!(
                    (veh.lift_coefficient * a.w_cmd[i] * a.w_cmd[i] - f[i]).abs() < 1e-9 * f_max
                );
            }
            assert!(a.w_cmd[i] >= 0.0 && a.w_cmd[i] <= w_max);
        }
        seen |= a.saturated;
    }
    assert_eq!(seen, 0b1111, "every rotor clipped at least once");
}

/// Non-finite requests give finite commands, reported clipped.
#[test]
fn non_finite_requests_are_contained() {
    let veh = vehicle();
    for t in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let a = allocate(&veh, t, &[0.0; 3]);
        assert!(a.w_cmd.iter().all(|w| w.is_finite() && *w >= 0.0));
        assert_eq!(a.saturated, 0b1111);
    }
}

/// The written-out plus mixer of the tests is what `Mixer::plus` computes, bit for bit.
#[test]
fn plus_mixer_matches_the_closed_form() {
    let m = quadctl_runtime::Mixer::plus(0.5, 3.0e-6, 1.0e-7).unwrap();
    let c = common::plus_mixer(0.5, 3.0e-6, 1.0e-7);
    let bits = |m: &quadctl_runtime::Mixer| {
        let mut v = Vec::new();
        for r in m.g.iter().chain(&m.inverse) {
            v.extend(r.iter().map(|x| if *x == 0.0 { 0 } else { x.to_bits() }));
        }
        v.extend(m.g_scale.iter().chain(&m.inv_lift).map(|x| x.to_bits()));
        v
    };
    assert_eq!(bits(&m), bits(&c));
}

/// A vehicle of `N` rotors on the common test vehicle's coefficients.
fn multirotor<const N: usize>(rotors: [Rotor; N]) -> VehicleParams<f64, N> {
    let v = vehicle();
    VehicleParams {
        mass: v.mass,
        arm_length: v.arm_length,
        inertia: v.inertia,
        drag: v.drag,
        lift_coefficient: v.lift_coefficient,
        torque_coefficient: v.torque_coefficient,
        gravity: v.gravity,
        rotor_speed_max: v.rotor_speed_max,
        mixer: Mixer::from_rotors(&rotors).expect("a regular ring"),
    }
}

/// G·G⁺ = I to 1e-12 (row-scaled) for the hex and the octo, also with rotors of their own
/// coefficients, and G⁺ is the least-norm right inverse: its columns lie in the row space of
/// G (G⁺ = Gᵀ·Y), checked as G⁺·(G·G⁺) = G⁺ and (G⁺G) symmetric.
#[test]
fn pseudo_inverse_round_trips_for_six_and_eight_rotors() {
    fn check<const N: usize>(rotors: [Rotor; N]) {
        let m = Mixer::from_rotors(&rotors).expect("regular");
        assert_eq!(m.form, MixerForm::Dense);
        let g = m.forward_matrix();
        // inverse = diag(b)·G⁺: undo diag(b) for G⁺.
        let pinv: Vec<[f64; 4]> = m
            .inverse
            .iter()
            .zip(&rotors)
            .map(|(row, r)| row.map(|x| x / r.lift_coefficient))
            .collect();
        for r in 0..4 {
            let scale = g[r].iter().fold(0.0f64, |a, x| a.max(x.abs()));
            for c in 0..4 {
                let gg: f64 = (0..N).map(|i| g[r][i] * pinv[i][c]).sum();
                let want = if r == c { 1.0 } else { 0.0 };
                // Row r of G times column c of G⁺, relative to |G_r|·|G⁺_c|.
                let col = pinv.iter().fold(0.0f64, |a, p| a.max(p[c].abs()));
                assert!(
                    (gg - want).abs() <= 1e-12 * (scale * col * N as f64).max(1.0),
                    "N = {N}: (G·G⁺)[{r}][{c}] = {gg}"
                );
            }
        }
        // G⁺G symmetric (a Moore–Penrose condition the least-norm inverse meets).
        for i in 0..N {
            for j in 0..N {
                let a: f64 = (0..4).map(|r| pinv[i][r] * g[r][j]).sum();
                let b: f64 = (0..4).map(|r| pinv[j][r] * g[r][i]).sum();
                assert!((a - b).abs() <= 1e-12, "N = {N}: G⁺G [{i}][{j}] {a} vs {b}");
            }
        }
    }
    let (l, b, d) = (0.5, 3.0e-6, 1.0e-7);
    check(hex_x_rotors(l, b, d));
    check(octo_x_rotors(l, b, d));
    let mut uneven = hex_x_rotors(l, b, d);
    uneven[2].lift_coefficient *= 1.2;
    uneven[5].torque_coefficient *= 0.8;
    check(uneven);
    // Hover asks every rotor of a symmetric ring for the same share.
    let hex = Mixer::from_rotors(&hex_x_rotors(l, b, d)).unwrap();
    let f = hex.forces(6.0, &[0.0; 3]);
    assert!(f.iter().all(|fi| (fi - 1.0).abs() < 1e-12), "{f:?}");
}

/// Unsaturated, a hex's and an octo's commands give back the wrench asked for (to 1e-9) with
/// no bit set.
#[test]
fn six_and_eight_rotor_allocation_inverts_g_when_unsaturated() {
    fn check<const N: usize>(veh: VehicleParams<f64, N>, seed: u64) {
        let f_max = veh.lift_coefficient * veh.rotor_speed_max * veh.rotor_speed_max;
        let mut rng = Rng(seed);
        let mut checked = 0;
        for _ in 0..3000 {
            let thrust = rng.uniform(0.0, N as f64 * f_max);
            let moment = [
                rng.uniform(-20.0, 20.0),
                rng.uniform(-20.0, 20.0),
                rng.uniform(-1.0, 1.0),
            ];
            let f = rotor_forces(&veh, thrust, &moment);
            if !f.iter().all(|&fi| fi > 0.0 && fi < f_max) {
                continue;
            }
            let a = allocate(&veh, thrust, &moment);
            assert_eq!(a.saturated, 0);
            let (t, m) = wrench(&veh, &a.w_cmd);
            assert!((t - thrust).abs() <= 1e-9 * thrust.max(1.0));
            for k in 0..3 {
                assert!((m[k] - moment[k]).abs() <= 1e-9 * (1.0 + thrust), "M{k}");
            }
            checked += 1;
        }
        assert!(checked > 500, "N = {N}: {checked}");
    }
    let v = vehicle();
    let (l, b, d) = (v.arm_length, v.lift_coefficient, v.torque_coefficient);
    check(multirotor(hex_x_rotors(l, b, d)), 21);
    check(multirotor(octo_x_rotors(l, b, d)), 22);
}

/// The saturation rule of more than four rotors: a yaw request the rotors cannot give is
/// scaled down, thrust, roll and pitch kept as asked, every command within [0, ω_max]; the
/// per-rotor clip alone would have lost thrust. A thrust beyond the rotors is clipped.
#[test]
fn six_and_eight_rotors_shed_yaw_before_thrust_and_tilt() {
    fn check<const N: usize>(veh: VehicleParams<f64, N>) {
        let w_max = veh.rotor_speed_max;
        let f_max = veh.lift_coefficient * w_max * w_max;
        let thrust = 0.6 * N as f64 * f_max;
        let roll = [
            0.05 * thrust * veh.arm_length,
            -0.03 * thrust * veh.arm_length,
        ];
        let mut shed = 0;
        for mz in [-40.0, -5.0, -0.5, 0.5, 5.0, 40.0] {
            let moment = [roll[0], roll[1], mz];
            let a = allocate(&veh, thrust, &moment);
            assert!(a.w_cmd.iter().all(|&w| (0.0..=w_max).contains(&w)));
            let (t, m) = wrench(&veh, &a.w_cmd);
            let requested = a.forces;
            let fits = requested.iter().all(|&f| (0.0..=f_max).contains(&f));
            if fits {
                assert_eq!(a.saturated, 0, "N = {N}, Mz = {mz}");
                assert!((m[2] - mz).abs() <= 1e-9 * mz.abs().max(1.0));
                continue;
            }
            shed += 1;
            assert_ne!(
                a.saturated, 0,
                "N = {N}, Mz = {mz}: request outside, reported"
            );
            // Thrust and roll/pitch as asked; yaw of the same sign, smaller.
            assert!(
                (t - thrust).abs() <= 1e-9 * thrust,
                "N = {N}: T {t} vs {thrust}"
            );
            for k in 0..2 {
                assert!((m[k] - moment[k]).abs() <= 1e-9 * thrust, "N = {N}: M{k}");
            }
            assert!(
                m[2] * mz >= 0.0 && m[2].abs() < mz.abs(),
                "N = {N}: Mz {}",
                m[2]
            );
            // At least one rotor at a limit: the yaw kept is the most there is room for.
            let at_limit = a
                .w_cmd
                .iter()
                .any(|&w| w >= w_max * (1.0 - 1e-9) || w == 0.0);
            assert!(at_limit, "N = {N}: {:?}", a.w_cmd);
            // The per-rotor clip of the request alone would lose thrust here.
            let clipped: f64 = requested.iter().map(|f| f.clamp(0.0, f_max)).sum();
            assert!((clipped - thrust).abs() > 1e-6 * thrust, "N = {N}");
        }
        assert!(shed >= 2, "N = {N}: the large yaw requests saturate");
        // More thrust than every rotor at ω_max: clipped, every rotor at the limit.
        let a = allocate(&veh, 1.5 * N as f64 * f_max, &[0.0; 3]);
        assert!(a.w_cmd.iter().all(|&w| w == w_max));
        assert_eq!(u32::from(a.saturated).count_ones() as usize, N);
    }
    let v = vehicle();
    let (l, b, d) = (v.arm_length, v.lift_coefficient, v.torque_coefficient);
    check(multirotor(hex_x_rotors(l, b, d)));
    check(multirotor(octo_x_rotors(l, b, d)));
}

/// Rotor counts the runtime cannot command are refused, with a reason.
#[test]
fn rotor_counts_outside_four_to_eight_are_refused() {
    let r = hex_x_rotors(0.5, 3.0e-6, 1.0e-7)[0];
    assert_eq!(Mixer::from_rotors(&[r; 3]), Err(Degenerate::RotorCount));
    assert_eq!(Mixer::from_rotors(&[r; 9]), Err(Degenerate::RotorCount));
    assert!(!Degenerate::RotorCount.reason().is_empty());
}
