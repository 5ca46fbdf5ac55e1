//! The quadrotor plant of docs/model.md, "Plant" ("the truth"), integrated with fixed-step RK4.
//!
//! State: position p and inertial velocity v, ZYX Euler angles η, body rates ω, rotor speeds
//! w₁..w₄ (rad/s). With M = m + Δm the true mass:
//! - ṗ = v;  M·v̇ = R·(T·e3 + F_d + F_w) − M·g·e3,  F_d = −k_d·Rᵀv  (body frame)
//! - η̇ = Φ(η)·ω;  J·ω̇ = −ω×(Jω) + M_b + M_w
//! - ẇᵢ = (wᵢ,cmd − wᵢ)/T_c with wᵢ,cmd clamped to [0, ω_max] (a NaN command counts as 0)
//! - sᵢ = eᵢ·wᵢ² with eᵢ the rotor's efficiency (1 when healthy; a fault lowers the rotor's
//!   thrust and its drag torque alike, as a lower effective speed would);
//!   [T, M_b] = G·s with G the scenario's rotor geometry (`plant.layout` or `[[plant.rotor]]`,
//!   docs/model.md, "Rotor allocation"; for "plus" G = [[b, b, b, b], [0, −Lb, 0, Lb],
//!   [Lb, 0, −Lb, 0], [−d, d, −d, d]]), evaluated as the controller's allocation evaluates it;
//!   the rotor forces are fᵢ = bᵢ·sᵢ.
//!
//! Wind (inertial velocity v_w, held constant over a step): F_w = k_w·Rᵀ·v_w in body axes,
//! which with F_d is drag on the air-relative velocity when k_w = k_d. With
//! `drag_with_moment` the force acts at a centre of pressure `moment_arm` above the centre of
//! mass along body z, so M_w = moment_arm·(e3 × F_w); with `drag`, M_w = 0.

use quadctl_runtime::Mixer;
use quadctl_spec::{Scenario, WindCoupling};

use crate::error::{non_negative, positive, SimError};
use crate::kinematics::{cross, mul, mul_t, EulerTrig};

/// The plant state, of a vehicle of `N` rotors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantState<const N: usize = 4> {
    /// Position, inertial, m.
    pub p: [f64; 3],
    /// Velocity, inertial, m/s.
    pub v: [f64; 3],
    /// Euler angles (φ, θ, ψ), rad.
    pub eta: [f64; 3],
    /// Body rates (p, q, r), rad/s.
    pub omega: [f64; 3],
    /// Rotor speeds, rad/s.
    pub w: [f64; N],
}

impl<const N: usize> Default for PlantState<N> {
    fn default() -> Self {
        PlantState {
            p: [0.0; 3],
            v: [0.0; 3],
            eta: [0.0; 3],
            omega: [0.0; 3],
            w: [0.0; N],
        }
    }
}

impl<const N: usize> PlantState<N> {
    /// x + h·k, component-wise (the RK4 stages).
    #[inline]
    fn add_scaled(&self, k: &PlantState<N>, h: f64) -> PlantState<N> {
        let mut w = self.w;
        for (wi, ki) in w.iter_mut().zip(&k.w) {
            *wi += h * ki;
        }
        let a3 = |a: &[f64; 3], b: &[f64; 3]| [a[0] + h * b[0], a[1] + h * b[1], a[2] + h * b[2]];
        PlantState {
            p: a3(&self.p, &k.p),
            v: a3(&self.v, &k.v),
            eta: a3(&self.eta, &k.eta),
            omega: a3(&self.omega, &k.omega),
            w,
        }
    }

    /// Every component finite.
    pub fn is_finite(&self) -> bool {
        self.p
            .iter()
            .chain(&self.v)
            .chain(&self.eta)
            .chain(&self.omega)
            .chain(&self.w)
            .all(|x| x.is_finite())
    }
}

/// What drives the plant over one step (held constant over it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantInput<const N: usize = 4> {
    /// Rotor speed commands, rad/s (clamped by the plant).
    pub w_cmd: [f64; N],
    /// Wind velocity, inertial, m/s.
    pub wind: [f64; 3],
    /// Thrust efficiency of each rotor in (0, 1].
    pub efficiency: [f64; N],
}

impl<const N: usize> PlantInput<N> {
    /// Commands only: no wind, healthy rotors.
    pub fn commands(w_cmd: [f64; N]) -> Self {
        PlantInput {
            w_cmd,
            wind: [0.0; 3],
            efficiency: [1.0; N],
        }
    }
}

/// The true accelerations at a state: what the matched disturbances are measured against.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Accelerations {
    /// v̇, inertial, m/s².
    pub v_dot: [f64; 3],
    /// η̈ = Φ̇·ω + Φ·ω̇, rad/s².
    pub eta_ddot: [f64; 3],
}

/// Plant parameters (truth) of `N` rotors, ready to integrate.
#[derive(Debug, Clone, PartialEq)]
pub struct Plant<const N: usize = 4> {
    mass: f64,
    gravity: f64,
    inertia: [f64; 3],
    drag: f64,
    b: f64,
    /// Each rotor's lift coefficient bᵢ.
    lift: [f64; N],
    /// G and its inverse.
    mixer: Mixer<f64, N>,
    tc: f64,
    w_max: f64,
    coupling: WindCoupling,
    wind_drag: f64,
    moment_arm: f64,
}

impl<const N: usize> Plant<N> {
    /// The plant of a scenario (its `plant` truth and its wind coupling).
    pub fn from_scenario(s: &Scenario) -> Result<Self, SimError> {
        Self::new(&s.plant, s.wind.coupling, s.wind.drag, s.wind.moment_arm)
    }

    /// From the truth parameters and the wind coupling (k_w = `wind_drag`).
    pub fn new(
        p: &quadctl_spec::Plant,
        coupling: WindCoupling,
        wind_drag: f64,
        moment_arm: f64,
    ) -> Result<Self, SimError> {
        let mass = positive("plant.mass", p.mass)?;
        positive("plant.arm_length", p.arm_length)?;
        positive("plant.torque_coefficient", p.torque_coefficient)?;
        for r in &p.rotors {
            positive("plant.rotor.lift_coefficient", r.lift_coefficient)?;
            positive("plant.rotor.torque_coefficient", r.torque_coefficient)?;
        }
        let rotors: &[quadctl_spec::Rotor; N] =
            p.rotors
                .as_slice()
                .try_into()
                .map_err(|_| SimError::RotorCount {
                    plant: p.rotors.len(),
                    expected: N,
                })?;
        let mixer = Mixer::from_rotors(rotors).map_err(|why| SimError::Geometry {
            reason: why.reason(),
        })?;
        // Δm may be negative (a lighter truth) but the true mass must stay positive.
        let total = positive("plant.mass + plant.delta_mass", mass + p.delta_mass)?;
        Ok(Plant {
            mass: total,
            gravity: positive("plant.gravity", p.gravity)?,
            inertia: [
                positive("plant.inertia[0]", p.inertia[0])?,
                positive("plant.inertia[1]", p.inertia[1])?,
                positive("plant.inertia[2]", p.inertia[2])?,
            ],
            drag: non_negative("plant.drag", p.drag)?,
            b: positive("plant.lift_coefficient", p.lift_coefficient)?,
            lift: rotors.map(|r| r.lift_coefficient),
            mixer,
            tc: positive("plant.rotor_time_constant", p.rotor_time_constant)?,
            w_max: positive("plant.rotor_speed_max", p.rotor_speed_max)?,
            coupling,
            wind_drag: non_negative("wind.drag", wind_drag)?,
            moment_arm: non_negative("wind.moment_arm", moment_arm)?,
        })
    }

    /// True mass m + Δm, kg.
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// Gravity, m/s².
    pub fn gravity(&self) -> f64 {
        self.gravity
    }

    /// Rotor speed limit ω_max, rad/s.
    pub fn rotor_speed_max(&self) -> f64 {
        self.w_max
    }

    /// Rotor lift coefficient b.
    pub fn lift_coefficient(&self) -> f64 {
        self.b
    }

    /// Diagonal inertia, kg·m².
    pub fn inertia(&self) -> [f64; 3] {
        self.inertia
    }

    /// Rotor speed that holds the TRUE mass in hover when the N rotors of lift b share it
    /// equally ("plus", "x", "hex-x", "octo-x"): √((m+Δm)·g/(N·b)). See
    /// [`Plant::hover_speeds`] for any geometry.
    pub fn hover_speed(&self) -> f64 {
        libm::sqrt(self.mass * self.gravity / (N as f64 * self.b))
    }

    /// Rotor speeds that hold the TRUE mass in level hover with no moment: ωᵢ = √(fᵢ/bᵢ) with
    /// f = G⁻¹·((m+Δm)·g, 0, 0, 0) (for "plus" and "x", [`Plant::hover_speed`] on every rotor).
    pub fn hover_speeds(&self) -> [f64; N] {
        let weight = self.mass * self.gravity;
        let mut w = self.mixer.forces(weight, &[0.0; 3]);
        for (wi, b) in w.iter_mut().zip(&self.lift) {
            *wi = libm::sqrt(wi.max(0.0) / b);
        }
        w
    }

    /// The geometry's G and G⁻¹ (or G⁺).
    pub fn geometry(&self) -> &Mixer<f64, N> {
        &self.mixer
    }

    /// The command after the plant's limits: [0, ω_max], NaN → 0.
    #[inline]
    pub fn clamp_commands(&self, w_cmd: &[f64; N]) -> [f64; N] {
        w_cmd.map(|c| if c > 0.0 { c.min(self.w_max) } else { 0.0 })
    }

    /// Rotor forces fᵢ = eᵢ·bᵢ·wᵢ², N.
    #[inline]
    pub fn rotor_forces(&self, w: &[f64; N], efficiency: &[f64; N]) -> [f64; N] {
        let mut f = *w;
        for ((fi, e), b) in f.iter_mut().zip(efficiency).zip(&self.lift) {
            *fi = e * b * *fi * *fi;
        }
        f
    }

    /// [T, Mx, My, Mz] = G·(e∘w²).
    #[inline]
    pub fn mixer(&self, w: &[f64; N], efficiency: &[f64; N]) -> (f64, [f64; 3]) {
        let mut s = *w;
        for (si, e) in s.iter_mut().zip(efficiency) {
            *si = e * *si * *si;
        }
        self.mixer.wrench(&s)
    }

    /// The inverse of G as rotor forces fᵢ = bᵢ·wᵢ² (docs/model.md, "Rotor allocation"; for
    /// "plus", eq. 9: f1 = T/4 + My/(2L) − b·Mz/(4d), f2 = T/4 − Mx/(2L) + b·Mz/(4d),
    /// f3 = T/4 − My/(2L) − b·Mz/(4d), f4 = T/4 + Mx/(2L) + b·Mz/(4d)).
    pub fn allocate(&self, thrust: f64, moment: &[f64; 3]) -> [f64; N] {
        self.mixer.forces(thrust, moment)
    }

    /// Rotor speed commands for (T, M): √(max(fᵢ, 0)/bᵢ), clamped to ω_max.
    pub fn rotor_commands(&self, thrust: f64, moment: &[f64; 3]) -> [f64; N] {
        let mut w = self.allocate(thrust, moment);
        for (wi, b) in w.iter_mut().zip(&self.lift) {
            *wi = libm::sqrt(wi.max(0.0) / b);
        }
        self.clamp_commands(&w)
    }

    /// The state derivative ẋ = f(x, input).
    #[inline]
    pub fn derivative(&self, x: &PlantState<N>, input: &PlantInput<N>) -> PlantState<N> {
        self.evaluate(x, input).0
    }

    /// The true accelerations v̇ and η̈ at (x, input).
    pub fn accelerations(&self, x: &PlantState<N>, input: &PlantInput<N>) -> Accelerations {
        let (dx, trig) = self.evaluate(x, input);
        let phi = trig.euler_rate_matrix();
        let phi_dot = trig.euler_rate_matrix_dot(&dx.eta);
        let a = mul(&phi_dot, &x.omega);
        let b = mul(&phi, &dx.omega);
        Accelerations {
            v_dot: dx.v,
            eta_ddot: [a[0] + b[0], a[1] + b[1], a[2] + b[2]],
        }
    }

    #[inline]
    fn evaluate(&self, x: &PlantState<N>, input: &PlantInput<N>) -> (PlantState<N>, EulerTrig) {
        let trig = EulerTrig::new(&x.eta);
        let r = trig.rotation();
        let (thrust, m_rotor) = self.mixer(&x.w, &input.efficiency);

        // Body-frame forces: thrust, body drag −k_d·Rᵀv, wind k_w·Rᵀv_w.
        let vb = mul_t(&r, &x.v);
        let wb = mul_t(&r, &input.wind);
        let fw = [
            self.wind_drag * wb[0],
            self.wind_drag * wb[1],
            self.wind_drag * wb[2],
        ];
        let fb = [
            -self.drag * vb[0] + fw[0],
            -self.drag * vb[1] + fw[1],
            thrust - self.drag * vb[2] + fw[2],
        ];
        let fe = mul(&r, &fb);
        let v_dot = [
            fe[0] / self.mass,
            fe[1] / self.mass,
            fe[2] / self.mass - self.gravity,
        ];

        let mw = match self.coupling {
            WindCoupling::Drag => [0.0; 3],
            // arm·(e3 × F_w) = arm·(−F_w,y, F_w,x, 0)
            WindCoupling::DragWithMoment => {
                [-self.moment_arm * fw[1], self.moment_arm * fw[0], 0.0]
            }
        };
        let w = &x.omega;
        let jw = [
            self.inertia[0] * w[0],
            self.inertia[1] * w[1],
            self.inertia[2] * w[2],
        ];
        let gyro = cross(w, &jw);
        let omega_dot = [0, 1, 2].map(|i| (-gyro[i] + m_rotor[i] + mw[i]) / self.inertia[i]);

        let eta_dot = mul(&trig.euler_rate_matrix(), w);
        let cmd = self.clamp_commands(&input.w_cmd);
        let mut w_dot = cmd;
        for (d, w) in w_dot.iter_mut().zip(&x.w) {
            *d = (*d - w) / self.tc;
        }
        (
            PlantState {
                p: x.v,
                v: v_dot,
                eta: eta_dot,
                omega: omega_dot,
                w: w_dot,
            },
            trig,
        )
    }

    /// One classical RK4 step of length `dt` with the input held constant.
    #[inline]
    pub fn step(&self, x: &mut PlantState<N>, input: &PlantInput<N>, dt: f64) {
        let k1 = self.derivative(x, input);
        let k2 = self.derivative(&x.add_scaled(&k1, dt / 2.0), input);
        let k3 = self.derivative(&x.add_scaled(&k2, dt / 2.0), input);
        let k4 = self.derivative(&x.add_scaled(&k3, dt), input);
        let mut sum = k1.add_scaled(&k2, 2.0);
        sum = sum.add_scaled(&k3, 2.0);
        sum = sum.add_scaled(&k4, 1.0);
        *x = x.add_scaled(&sum, dt / 6.0);
    }
}
