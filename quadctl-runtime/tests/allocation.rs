//! Allocation inverts G exactly when no rotor clips, and reports every clipped rotor.
// Index loops over axes read like the maths they check.
#![allow(clippy::needless_range_loop)]

mod common;

use common::{vehicle, Rng};
use quadctl_runtime::allocation::{allocate, rotor_forces, wrench};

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
