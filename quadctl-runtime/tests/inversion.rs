//! The dynamic inversion is exact on the nominal model, and the attitude command points the
//! thrust along T_E.
// Index loops over axes read like the maths they check.
#![allow(clippy::needless_range_loop)]

mod common;

use common::{
    body_z, cross, euler_rates_dual, nominal_accel, nominal_omega_dot, norm, vehicle, Dual, Rng,
};
use quadctl_runtime::inversion::{
    attitude_command, phi, phi_inv, rotation, rotational_moment, thrust_magnitude,
    translational_force,
};
use quadctl_runtime::ThrustMode;

const MAX_TILT: f64 = 0.6;

/// ẍ = u_t to 1e-9 on ≥ 1000 random states, when the attitude is the commanded one (the
/// translational inversion assumes the inner loop has reached η_c at the current yaw).
#[test]
fn translation_inversion_is_exact() {
    let veh = vehicle();
    let mut rng = Rng(1);
    let mut checked = 0;
    for _ in 0..3000 {
        let u_t = [
            rng.uniform(-5.0, 5.0),
            rng.uniform(-5.0, 5.0),
            rng.uniform(-8.0, 20.0),
        ];
        let vel = rng.vec3(-20.0, 20.0);
        let psi = rng.uniform(-3.0, 3.0);
        let force = translational_force(&veh, &u_t, &vel);
        let c = attitude_command(&force, psi, MAX_TILT);
        if c[0].abs() >= MAX_TILT || c[1].abs() >= MAX_TILT || force[2] <= 0.0 {
            continue; // the tilt limit is active: not an exact case by design
        }
        let eta = [c[0], c[1], psi];
        for mode in [ThrustMode::Projection, ThrustMode::Norm] {
            let t = thrust_magnitude(mode, &force, &eta);
            let a = nominal_accel(&veh, t, &eta, &vel);
            for k in 0..3 {
                assert!(
                    (a[k] - u_t[k]).abs() < 1e-9,
                    "axis {k}: {} vs {}",
                    a[k],
                    u_t[k]
                );
            }
        }
        checked += 1;
    }
    assert!(
        checked >= 1000,
        "only {checked} states inside the tilt limit"
    );
}

/// η̈ = u_r to 1e-9 on random states; η̈ is taken as the exact time derivative of Φ(η)·ω along
/// the nominal rigid body (dual numbers), independent of the crate's Φ̇.
#[test]
fn rotation_inversion_is_exact() {
    let veh = vehicle();
    let mut rng = Rng(2);
    for _ in 0..2000 {
        let eta = [
            rng.uniform(-1.2, 1.2),
            rng.uniform(-1.3, 1.3),
            rng.uniform(-3.0, 3.0),
        ];
        let omega = rng.vec3(-5.0, 5.0);
        let u_r = rng.vec3(-50.0, 50.0);
        let m = rotational_moment(&veh, &eta, &omega, &u_r);
        let omega_dot = nominal_omega_dot(&veh, &omega, &m);
        let eta_dot =
            euler_rates_dual(eta.map(|x| Dual(x, 0.0)), omega.map(|x| Dual(x, 0.0))).map(|d| d.0);
        let eta_d: [Dual; 3] = std::array::from_fn(|i| Dual(eta[i], eta_dot[i]));
        let omega_d: [Dual; 3] = std::array::from_fn(|i| Dual(omega[i], omega_dot[i]));
        let eta_ddot = euler_rates_dual(eta_d, omega_d).map(|d| d.1);
        for k in 0..3 {
            let tol = 1e-9 * (1.0 + u_r[k].abs());
            assert!(
                (eta_ddot[k] - u_r[k]).abs() < tol,
                "axis {k}: {} vs {} at η = {eta:?}",
                eta_ddot[k],
                u_r[k]
            );
        }
    }
}

/// The φ_c of docs/model.md, "Attitude command", eq. 26: R(φ_c, θ_c, ψ)·e3 ∥ T_E to 1e-12
/// (no mirror image), at any yaw, and for ψ = 0 that is R(η_c)·e3 itself.
#[test]
fn attitude_command_points_along_force() {
    let mut rng = Rng(3);
    let mut checked = 0;
    for n in 0..4000 {
        let force = [
            rng.uniform(-20.0, 20.0),
            rng.uniform(-20.0, 20.0),
            rng.uniform(1.0, 80.0),
        ];
        let psi = if n % 2 == 0 {
            0.0
        } else {
            rng.uniform(-3.1, 3.1)
        };
        let c = attitude_command(&force, psi, MAX_TILT);
        assert_eq!(c[2], 0.0, "ψ_c = 0");
        if c[0].abs() >= MAX_TILT || c[1].abs() >= MAX_TILT {
            continue;
        }
        let axis = body_z(&[c[0], c[1], psi]);
        let unit = force.map(|x| x / norm(&force));
        assert!(
            norm(&cross(&axis, &unit)) < 1e-12,
            "not parallel: {axis:?} vs {unit:?}"
        );
        assert!(
            axis[0] * unit[0] + axis[1] * unit[1] + axis[2] * unit[2] > 0.0,
            "antiparallel"
        );
        // The mirror image (φ_c with the opposite sign) is not parallel once φ_c is not 0.
        if c[0].abs() > 0.05 {
            let mirrored = body_z(&[-c[0], c[1], psi]);
            assert!(norm(&cross(&mirrored, &unit)) > 1e-3);
        }
        checked += 1;
    }
    assert!(checked > 1000);
}

/// The command equals docs/model.md, "Attitude command", eq. 26:
/// θ_c = atan2(T_X cψ + T_Y sψ, T_Z),
/// φ_c = atan2((T_X sψ − T_Y cψ)·cos θ_c, T_Z), clamped, to 1e-15 rad: thrust up (where the
/// kernel takes atan(y/x) and φ_c's y/x as across/r) and thrust down or sideways (atan2).
#[test]
fn attitude_command_matches_the_atan2_formula() {
    let mut rng = Rng(5);
    for n in 0..4000 {
        let tz = if n % 4 == 0 {
            rng.uniform(-80.0, 0.0)
        } else {
            rng.uniform(1e-3, 80.0)
        };
        let force = [rng.uniform(-40.0, 40.0), rng.uniform(-40.0, 40.0), tz];
        let psi = rng.uniform(-3.1, 3.1);
        let (sp, cp) = psi.sin_cos();
        let along = force[0] * cp + force[1] * sp;
        let across = force[0] * sp - force[1] * cp;
        let theta = along.atan2(tz);
        // cos θ_c as tz/√(along² + tz²): equal to cos(θ_c), without its loss of digits where
        // θ_c is near ±π/2.
        let phi = (across * (tz / along.hypot(tz))).atan2(tz);
        // Wide limit, so that the comparison is on the angles themselves.
        let c = attitude_command(&force, psi, 3.0);
        let want = [phi.clamp(-3.0, 3.0), theta.clamp(-3.0, 3.0)];
        for k in 0..2 {
            assert!(
                (c[k] - want[k]).abs() <= 1e-15 * (1.0 + want[k].abs()),
                "axis {k}: {} vs {} for {force:?}, ψ {psi}",
                c[k],
                want[k]
            );
        }
    }
}

#[test]
fn attitude_command_respects_tilt_limit() {
    let mut rng = Rng(4);
    for _ in 0..2000 {
        let force = rng.vec3(-100.0, 100.0);
        let c = attitude_command(&force, rng.uniform(-3.0, 3.0), MAX_TILT);
        assert!(c[0].abs() <= MAX_TILT && c[1].abs() <= MAX_TILT, "{c:?}");
    }
}

#[test]
fn thrust_is_never_negative() {
    let mut rng = Rng(5);
    for _ in 0..2000 {
        let force = rng.vec3(-100.0, 100.0);
        let eta = rng.vec3(-1.0, 1.0);
        for mode in [ThrustMode::Projection, ThrustMode::Norm] {
            let t = thrust_magnitude(mode, &force, &eta);
            assert!(t >= 0.0 && t.is_finite());
        }
        // Projection: the component along the body axis when positive.
        let n = body_z(&eta);
        let p = n[0] * force[0] + n[1] * force[1] + n[2] * force[2];
        assert!(
            (thrust_magnitude(ThrustMode::Projection, &force, &eta) - p.max(0.0)).abs() < 1e-12
        );
        assert!((thrust_magnitude(ThrustMode::Norm, &force, &eta) - norm(&force)).abs() < 1e-12);
    }
}

/// R is orthonormal with R·e3 the body axis of docs/model.md, "Conventions and frames", eq. 5;
/// Φ·Φ⁻¹ = I.
#[test]
fn kinematics_are_consistent() {
    let mut rng = Rng(6);
    for _ in 0..1000 {
        let eta = [
            rng.uniform(-3.0, 3.0),
            rng.uniform(-1.4, 1.4),
            rng.uniform(-3.0, 3.0),
        ];
        let r = rotation(&eta);
        let n = body_z(&eta);
        for i in 0..3 {
            assert!((r[i][2] - n[i]).abs() < 1e-14);
            for j in 0..3 {
                let rrt: f64 = (0..3).map(|k| r[i][k] * r[j][k]).sum();
                assert!((rrt - if i == j { 1.0 } else { 0.0 }).abs() < 1e-13);
            }
        }
        let (p, pi) = (phi(&eta), phi_inv(&eta));
        for (i, row) in p.iter().enumerate() {
            for j in 0..3 {
                let v: f64 = row.iter().zip(pi.iter()).map(|(a, col)| a * col[j]).sum();
                assert!(
                    (v - if i == j { 1.0 } else { 0.0 }).abs() < 1e-10,
                    "{v} at {eta:?}"
                );
            }
        }
    }
}
