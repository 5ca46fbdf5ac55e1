//! Test data shared by the runtime's integration tests: Table 1/2 parameters, a tiny RNG, and
//! the nominal rigid body of docs/model.md, "Plant", written out independently of the crate.
#![allow(dead_code)]

use quadctl_runtime::{
    CoreParams, Discretization, Mixer, ObserverKind, ObserverParams, ThrustMode, VehicleParams,
};

/// splitmix64: small, deterministic, good enough for test inputs.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let unit = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * unit
    }
    pub fn vec3(&mut self, lo: f64, hi: f64) -> [f64; 3] {
        [
            self.uniform(lo, hi),
            self.uniform(lo, hi),
            self.uniform(lo, hi),
        ]
    }
}

/// Table 1 (controller nominal), with a rotor limit of 4000 rad/s (48 N per rotor).
pub const fn vehicle() -> VehicleParams {
    VehicleParams {
        mass: 5.0,
        arm_length: 0.5,
        inertia: [0.3125, 0.3125, 0.625],
        drag: 0.25,
        lift_coefficient: 3.0e-6,
        torque_coefficient: 1.0e-7,
        gravity: 9.81,
        rotor_speed_max: 4000.0,
        mixer: plus_mixer(0.5, 3.0e-6, 1.0e-7),
    }
}

/// The "plus" G and G⁻¹ written out (the closed form of docs/model.md, eq. 9, which
/// `Mixer::plus` must give bit for bit), for const contexts.
pub const fn plus_mixer(l: f64, b: f64, d: f64) -> Mixer {
    let h = 0.5 / l;
    let y = b / (4.0 * d);
    Mixer {
        g_scale: [b, l * b, l * b, d],
        g: [
            [1.0, 1.0, 1.0, 1.0],
            [0.0, -1.0, 0.0, 1.0],
            [1.0, 0.0, -1.0, 0.0],
            [-1.0, 1.0, -1.0, 1.0],
        ],
        inverse: [
            [0.25, 0.0, h, -y],
            [0.25, -h, 0.0, y],
            [0.25, 0.0, -h, -y],
            [0.25, h, 0.0, y],
        ],
        inv_lift: [1.0 / b; 4],
        form: quadctl_runtime::MixerForm::Plus,
    }
}

/// Table 2 gains, with the spec defaults for what the paper leaves open.
pub const fn observer(kind: ObserverKind, discretization: Discretization) -> ObserverParams {
    ObserverParams {
        kind,
        substeps: 1,
        discretization,
        smdo_alpha: 5.0,
        stsmdo_alpha1: 2.0,
        stsmdo_alpha2: 2.0,
        kappa1: 5.0,
        kappa2: 5.0,
        alpha_m: 1.0,
        mu: 0.005,
        lambda: 1.0,
        alpha1_init: 1.0,
        alpha1_max: 20.0,
        d_hat_max: 50.0,
        smdo_filter: 0.0,
        input: quadctl_runtime::params::ObserverInput::Commanded,
    }
}

pub const fn core_params(kind: ObserverKind, discretization: Discretization) -> CoreParams {
    CoreParams {
        sample_time: 0.01,
        vehicle: vehicle(),
        observer: observer(kind, discretization),
        thrust: ThrustMode::Projection,
        max_tilt: 0.6,
        feedforward: quadctl_runtime::Feedforward::None,
        feedforward_lead: 0,
    }
}

/// R(η)·e3 as docs/model.md, "Conventions and frames", eq. 5, writes it.
pub fn body_z(eta: &[f64; 3]) -> [f64; 3] {
    let (sf, cf) = eta[0].sin_cos();
    let (st, ct) = eta[1].sin_cos();
    let (sp, cp) = eta[2].sin_cos();
    [cf * st * cp + sf * sp, cf * st * sp - sf * cp, cf * ct]
}

pub fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub fn norm(a: &[f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// Nominal translational dynamics: v̇ = (T·R·e3 − k_d·v)/m − g·e3.
pub fn nominal_accel(v: &VehicleParams, thrust: f64, eta: &[f64; 3], vel: &[f64; 3]) -> [f64; 3] {
    let n = body_z(eta);
    [
        (thrust * n[0] - v.drag * vel[0]) / v.mass,
        (thrust * n[1] - v.drag * vel[1]) / v.mass,
        (thrust * n[2] - v.drag * vel[2]) / v.mass - v.gravity,
    ]
}

/// Nominal body-rate dynamics: ω̇ = J⁻¹·(M − ω×(Jω)).
pub fn nominal_omega_dot(v: &VehicleParams, omega: &[f64; 3], moment: &[f64; 3]) -> [f64; 3] {
    let j = v.inertia;
    let jw = [j[0] * omega[0], j[1] * omega[1], j[2] * omega[2]];
    let g = cross(omega, &jw);
    [
        (moment[0] - g[0]) / j[0],
        (moment[1] - g[1]) / j[1],
        (moment[2] - g[2]) / j[2],
    ]
}

/// A dual number a + ε·b (forward-mode derivative), for exact time derivatives in the tests.
#[derive(Clone, Copy, Debug)]
pub struct Dual(pub f64, pub f64);

impl Dual {
    pub fn sin(self) -> Dual {
        Dual(self.0.sin(), self.1 * self.0.cos())
    }
    pub fn cos(self) -> Dual {
        Dual(self.0.cos(), -self.1 * self.0.sin())
    }
}
impl std::ops::Add for Dual {
    type Output = Dual;
    fn add(self, o: Dual) -> Dual {
        Dual(self.0 + o.0, self.1 + o.1)
    }
}
impl std::ops::Mul for Dual {
    type Output = Dual;
    fn mul(self, o: Dual) -> Dual {
        Dual(self.0 * o.0, self.0 * o.1 + self.1 * o.0)
    }
}
impl std::ops::Div for Dual {
    type Output = Dual;
    fn div(self, o: Dual) -> Dual {
        Dual(self.0 / o.0, (self.1 * o.0 - self.0 * o.1) / (o.0 * o.0))
    }
}
impl std::ops::Neg for Dual {
    type Output = Dual;
    fn neg(self) -> Dual {
        Dual(-self.0, -self.1)
    }
}

/// η̇ = Φ(η)·ω with the Φ of docs/model.md, "Conventions and frames", eq. 6, in dual numbers:
/// the dual part is d/dt(Φ(η)·ω) along (η̇, ω̇).
pub fn euler_rates_dual(eta: [Dual; 3], omega: [Dual; 3]) -> [Dual; 3] {
    let (sf, cf) = (eta[0].sin(), eta[0].cos());
    let (st, ct) = (eta[1].sin(), eta[1].cos());
    let tt = st / ct;
    [
        omega[0] + sf * tt * omega[1] + cf * tt * omega[2],
        cf * omega[1] + -sf * omega[2],
        sf / ct * omega[1] + cf / ct * omega[2],
    ]
}
