//! Dynamic inversion: the pseudo-accelerations u_t, u_r become a force T_E, an attitude
//! command η_c, a thrust magnitude T and a body moment M (docs/model.md, "Dynamic inversion").
//!
//! Conventions: inertial frame z up, Euler angles η = (φ, θ, ψ) ZYX, R = Rz(ψ)·Ry(θ)·Rx(φ),
//! η̇ = Φ(η)·ω. Every function is total: it returns finite numbers for finite inputs
//! away from the Euler singularity cos θ = 0 (the Core rejects |cos θ| < 1e-3 before calling).

use crate::linalg::{clamp_abs, cross, dot, hadamard, mat_vec, norm, sub, Mat3};
use crate::params::{ThrustMode, VehicleParams};
use crate::real::Real;

/// sin and cos of the three Euler angles, computed once per sample and shared by every kernel
/// below, so that no kernel takes `sincos` of the same angles again.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trig<F = f64> {
    /// sin φ.
    pub sf: F,
    /// cos φ.
    pub cf: F,
    /// sin θ.
    pub st: F,
    /// cos θ.
    pub ct: F,
    /// sin ψ.
    pub sp: F,
    /// cos ψ.
    pub cp: F,
}

impl<F: Real> Trig<F> {
    /// The sines and cosines of η = (φ, θ, ψ).
    #[inline]
    pub fn new(eta: &[F; 3]) -> Self {
        let (sf, cf) = eta[0].sin_cos();
        let (st, ct) = eta[1].sin_cos();
        let (sp, cp) = eta[2].sin_cos();
        Trig {
            sf,
            cf,
            st,
            ct,
            sp,
            cp,
        }
    }

    /// R(η) = Rz(ψ)·Ry(θ)·Rx(φ), see [`rotation`].
    #[inline]
    pub fn rotation(&self) -> Mat3<F> {
        let Trig {
            sf,
            cf,
            st,
            ct,
            sp,
            cp,
        } = *self;
        [
            [cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf],
            [sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf],
            [-st, ct * sf, ct * cf],
        ]
    }

    /// R(η)·e3, see [`body_z`].
    #[inline]
    pub fn body_z(&self) -> [F; 3] {
        let Trig {
            sf,
            cf,
            st,
            ct,
            sp,
            cp,
        } = *self;
        [cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct]
    }

    /// Φ(η), see [`phi`].
    #[inline]
    pub fn phi(&self) -> Mat3<F> {
        let Trig { sf, cf, st, ct, .. } = *self;
        let (zero, one) = (F::ZERO, F::ONE);
        // One division (sec θ) instead of three: divisions bound the step's throughput.
        let sec = one / ct;
        let tt = st * sec;
        [
            [one, sf * tt, cf * tt],
            [zero, cf, -sf],
            [zero, sf * sec, cf * sec],
        ]
    }

    /// Φ(η)⁻¹, see [`phi_inv`].
    #[inline]
    pub fn phi_inv(&self) -> Mat3<F> {
        let Trig { sf, cf, st, ct, .. } = *self;
        let (zero, one) = (F::ZERO, F::ONE);
        [[one, zero, -st], [zero, cf, sf * ct], [zero, -sf, cf * ct]]
    }

    /// Φ̇(η, η̇), see [`phi_dot`].
    #[inline]
    pub fn phi_dot(&self, eta_dot: &[F; 3]) -> Mat3<F> {
        let Trig { sf, cf, st, ct, .. } = *self;
        let zero = F::ZERO;
        let (df, dt) = (eta_dot[0], eta_dot[1]);
        let sec = F::ONE / ct;
        let tt = st * sec;
        let sec2 = sec * sec;
        [
            [
                zero,
                cf * tt * df + sf * sec2 * dt,
                -sf * tt * df + cf * sec2 * dt,
            ],
            [zero, -sf * df, -cf * df],
            [
                zero,
                cf * sec * df + sf * tt * sec * dt,
                -sf * sec * df + cf * tt * sec * dt,
            ],
        ]
    }
}

/// The rotational kinematics at one measured (η, ω), shared by the inverse ([`Self::moment`]) and
/// forward ([`Self::accel`]) models so that one sample evaluates Φ, Φ̇·ω and ω×(Jω) once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotKinematics<F = f64> {
    /// Φ(η).
    pub phi: Mat3<F>,
    /// η̇ = Φ(η)·ω.
    pub eta_dot: [F; 3],
    /// Φ̇(η, η̇)·ω.
    pub coriolis: [F; 3],
    /// ω×(Jω).
    pub gyro: [F; 3],
    /// Φ(η)⁻¹.
    pub phi_inv: Mat3<F>,
}

impl<F: Real> RotKinematics<F> {
    /// The kinematics at attitude `trig` = Trig(η) and body rate ω.
    #[inline]
    pub fn new<const N: usize>(
        vehicle: &VehicleParams<F, N>,
        trig: &Trig<F>,
        omega: &[F; 3],
    ) -> Self {
        let phi = trig.phi();
        let eta_dot = mat_vec(&phi, omega);
        let coriolis = mat_vec(&trig.phi_dot(&eta_dot), omega);
        let gyro = cross(omega, &hadamard(&vehicle.inertia, omega));
        RotKinematics {
            phi,
            eta_dot,
            coriolis,
            gyro,
            phi_inv: trig.phi_inv(),
        }
    }

    /// M = J·Φ⁻¹·(u_r − Φ̇·ω) + ω×(Jω), see [`rotational_moment`].
    #[inline]
    pub fn moment<const N: usize>(&self, vehicle: &VehicleParams<F, N>, u_r: &[F; 3]) -> [F; 3] {
        let omega_dot = mat_vec(&self.phi_inv, &sub(u_r, &self.coriolis));
        let m = hadamard(&vehicle.inertia, &omega_dot);
        let gyro = self.gyro;
        [m[0] + gyro[0], m[1] + gyro[1], m[2] + gyro[2]]
    }

    /// η̈ = Φ̇·ω + Φ·J⁻¹·(M − ω×(Jω)), see [`rotational_accel`].
    #[inline]
    pub fn accel<const N: usize>(&self, vehicle: &VehicleParams<F, N>, moment: &[F; 3]) -> [F; 3] {
        let j = vehicle.inertia;
        let one = F::ONE;
        self.accel_inv(&[one / j[0], one / j[1], one / j[2]], moment)
    }

    /// [`Self::accel`] with J⁻¹ = `inv_inertia` already known (the Core holds it).
    #[inline]
    pub fn accel_inv(&self, inv_inertia: &[F; 3], moment: &[F; 3]) -> [F; 3] {
        let gyro = self.gyro;
        let omega_dot = [
            (moment[0] - gyro[0]) * inv_inertia[0],
            (moment[1] - gyro[1]) * inv_inertia[1],
            (moment[2] - gyro[2]) * inv_inertia[2],
        ];
        let a = self.coriolis;
        let b = mat_vec(&self.phi, &omega_dot);
        [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
    }
}

/// The rotation matrix R(η) = R_{E/B} = Rz(ψ)·Ry(θ)·Rx(φ) (body to inertial).
pub fn rotation<F: Real>(eta: &[F; 3]) -> Mat3<F> {
    Trig::new(eta).rotation()
}

/// The body z axis in the inertial frame, R(η)·e3.
pub fn body_z<F: Real>(eta: &[F; 3]) -> [F; 3] {
    Trig::new(eta).body_z()
}

/// Φ(η): body rates to Euler-angle rates, η̇ = Φ(η)·ω.
pub fn phi<F: Real>(eta: &[F; 3]) -> Mat3<F> {
    Trig::new(eta).phi()
}

/// Φ(η)⁻¹: Euler-angle rates to body rates, ω = Φ⁻¹(η)·η̇ (defined for every η).
pub fn phi_inv<F: Real>(eta: &[F; 3]) -> Mat3<F> {
    Trig::new(eta).phi_inv()
}

/// Φ̇(η, η̇) = dΦ/dt along η̇ (only φ̇ and θ̇ enter).
pub fn phi_dot<F: Real>(eta: &[F; 3], eta_dot: &[F; 3]) -> Mat3<F> {
    Trig::new(eta).phi_dot(eta_dot)
}

/// The desired inertial force T_E = m·(u_t + g·e3) + k_d·v (nominal mass and drag).
#[inline]
pub fn translational_force<F: Real, const N: usize>(
    vehicle: &VehicleParams<F, N>,
    u_t: &[F; 3],
    v: &[F; 3],
) -> [F; 3] {
    let m = vehicle.mass;
    [
        m * u_t[0] + vehicle.drag * v[0],
        m * u_t[1] + vehicle.drag * v[1],
        m * (u_t[2] + vehicle.gravity) + vehicle.drag * v[2],
    ]
}

/// The attitude command η_c = (φ_c, θ_c, 0) that points the body z axis along `force` at yaw `psi`:
/// θ_c = atan2(T_X cψ + T_Y sψ, T_Z), φ_c = atan2((T_X sψ − T_Y cψ)·cos θ_c, T_Z).
///
/// docs/model.md, "Attitude command", eq. 26, as written: R(φ_c, θ_c, ψ)·e3 ∥ T_E holds exactly
/// (no mirror image; `tests/inversion.rs` checks it). `psi` is the measured yaw, so the tilt is
/// right for the heading the vehicle has now. |φ_c| and |θ_c| are then limited to `max_tilt`
/// (which breaks the parallelism on purpose when T_E asks for more tilt, or points down).
pub fn attitude_command<F: Real>(force: &[F; 3], psi: F, max_tilt: F) -> [F; 3] {
    let (sp, cp) = psi.sin_cos();
    attitude_command_sincos(force, sp, cp, max_tilt)
}

/// [`attitude_command`] with (sin ψ, cos ψ) already known (the Core has them in its [`Trig`]).
pub(crate) fn attitude_command_sincos<F: Real>(
    force: &[F; 3],
    sp: F,
    cp: F,
    max_tilt: F,
) -> [F; 3] {
    let [tx, ty, tz] = *force;
    let along = tx * cp + ty * sp;
    let across = tx * sp - ty * cp;
    // cos(atan2(y, x)) = x/√(x² + y²) in every quadrant: one sqrt instead of a libm cos
    // (equal to round-off).
    let r = (along * along + tz * tz).sqrt();
    let (tiny, huge) = (F::TINY, F::HUGE);
    let (phi, theta) = if tz > F::ZERO && r > tiny && r < huge {
        // The usual case, thrust up: atan2(y, x) = atan(y/x) for x > 0 (libm's atan2 computes
        // exactly that, after its special cases), and φ_c's y/x = across·(tz/r)/tz = across/r.
        ((across / r).atan(), (along / tz).atan())
    } else {
        // Thrust down or sideways, or squares that could under- or overflow: the general form.
        let theta = along.atan2(tz);
        let cos_theta = if r > tiny && r < huge {
            tz / r
        } else {
            theta.cos()
        };
        ((across * cos_theta).atan2(tz), theta)
    };
    [
        clamp_abs(phi, max_tilt),
        clamp_abs(theta, max_tilt),
        F::ZERO,
    ]
}

/// The thrust magnitude from T_E, never negative: `Projection` takes T = (R(η)·e3)·T_E with the
/// measured attitude (the part of T_E the rotors can give now), `Norm` takes |T_E|.
pub fn thrust_magnitude<F: Real>(mode: ThrustMode, force: &[F; 3], eta: &[F; 3]) -> F {
    thrust_magnitude_trig(mode, force, &Trig::new(eta))
}

/// [`thrust_magnitude`] at the attitude whose sines and cosines are `trig`.
#[inline]
pub(crate) fn thrust_magnitude_trig<F: Real>(
    mode: ThrustMode,
    force: &[F; 3],
    trig: &Trig<F>,
) -> F {
    let t = match mode {
        ThrustMode::Projection => dot(&trig.body_z(), force),
        ThrustMode::Norm => norm(force),
    };
    // `max` maps NaN to 0 as well, so no NaN leaves here.
    t.max(F::ZERO)
}

/// The body moment M = J·Φ⁻¹(η)·(u_r − Φ̇(η, η̇)·ω) + ω×(Jω), η̇ = Φ(η)·ω, so that the nominal
/// rigid body gets η̈ = u_r.
pub fn rotational_moment<F: Real, const N: usize>(
    vehicle: &VehicleParams<F, N>,
    eta: &[F; 3],
    omega: &[F; 3],
    u_r: &[F; 3],
) -> [F; 3] {
    RotKinematics::new(vehicle, &Trig::new(eta), omega).moment(vehicle, u_r)
}

/// The forward model of the translation: the acceleration v̇ = (T·R(η)·e3 − k_d·v)/m − g·e3 that
/// thrust `thrust` gives the nominal vehicle at attitude η and velocity v.
pub fn translational_accel<F: Real, const N: usize>(
    vehicle: &VehicleParams<F, N>,
    thrust: F,
    eta: &[F; 3],
    v: &[F; 3],
) -> [F; 3] {
    translational_accel_inv(vehicle, F::ONE / vehicle.mass, thrust, &Trig::new(eta), v)
}

/// [`translational_accel`] at the attitude whose sines and cosines are `trig`, with
/// 1/m = `inv_m` already known (the Core holds both).
#[inline]
pub(crate) fn translational_accel_inv<F: Real, const N: usize>(
    vehicle: &VehicleParams<F, N>,
    inv_m: F,
    thrust: F,
    trig: &Trig<F>,
    v: &[F; 3],
) -> [F; 3] {
    let n = trig.body_z();
    [
        (thrust * n[0] - vehicle.drag * v[0]) * inv_m,
        (thrust * n[1] - vehicle.drag * v[1]) * inv_m,
        (thrust * n[2] - vehicle.drag * v[2]) * inv_m - vehicle.gravity,
    ]
}

/// The forward model of the rotation: η̈ = Φ̇(η, η̇)·ω + Φ(η)·J⁻¹·(M − ω×(Jω)) that moment `moment`
/// gives the nominal rigid body (the inverse of [`rotational_moment`]).
pub fn rotational_accel<F: Real, const N: usize>(
    vehicle: &VehicleParams<F, N>,
    eta: &[F; 3],
    omega: &[F; 3],
    moment: &[F; 3],
) -> [F; 3] {
    RotKinematics::new(vehicle, &Trig::new(eta), omega).accel(vehicle, moment)
}
