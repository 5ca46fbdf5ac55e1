//! Parameters of the nonlinear parts, in a form generated code can write as a `const`, in the
//! controller's float type `F`.

use crate::mixer::Mixer;
use crate::real::Real;

/// `SPELLINGS`, `as_str` and `parse` of an enum a spec spells: each value with its spelling,
/// in the order the spec's docs list them.
macro_rules! spelled {
    ($ty:ident, $n:literal, [$(($name:literal, $value:expr)),* $(,)?]) => {
        impl $ty {
            /// Every value with its spec spelling, in the order the spec's docs list them.
            pub const SPELLINGS: [(&'static str, $ty); $n] = [$(($name, $value)),*];

            /// The spec spelling.
            pub fn as_str(self) -> &'static str {
                match Self::SPELLINGS.iter().find(|(_, v)| *v == self) {
                    Some((name, _)) => name,
                    None => "",
                }
            }

            /// The value a spec spelling names.
            pub fn parse(spelling: &str) -> Option<Self> {
                Self::SPELLINGS
                    .iter()
                    .find(|(name, _)| *name == spelling)
                    .map(|(_, v)| *v)
            }
        }
    };
}
pub(crate) use spelled;

/// Which disturbance observer runs (see the spec's `[observer]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ObserverKind {
    /// MPC alone.
    None,
    /// First-order sliding-mode observer, d̂ = α·sgn σ.
    Smdo,
    /// Super-twisting observer.
    Stsmdo,
    /// Adaptive super-twisting observer.
    Astsmdo,
}

impl ObserverKind {
    /// All kinds, MPC alone first (the paper's tables list them in the reverse order).
    pub const ALL: [ObserverKind; 4] = [
        ObserverKind::None,
        ObserverKind::Smdo,
        ObserverKind::Stsmdo,
        ObserverKind::Astsmdo,
    ];
}

spelled!(
    ObserverKind,
    4,
    [
        ("none", ObserverKind::None),
        ("smdo", ObserverKind::Smdo),
        ("stsmdo", ObserverKind::Stsmdo),
        ("astsmdo", ObserverKind::Astsmdo),
    ]
);

/// Discretisation of the observer ODEs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Discretization {
    /// Explicit Euler.
    Euler,
    /// Semi-implicit super-twisting (implicit |σ|^½ term, sign at the implicit σ).
    SemiImplicit,
}

spelled!(
    Discretization,
    2,
    [
        ("euler", Discretization::Euler),
        ("semi_implicit", Discretization::SemiImplicit),
    ]
);

/// Thrust magnitude choice of the dynamic inversion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ThrustMode {
    /// T = (R·e3)·T_E.
    Projection,
    /// T = |T_E|.
    Norm,
}

spelled!(
    ThrustMode,
    2,
    [
        ("projection", ThrustMode::Projection),
        ("norm", ThrustMode::Norm),
    ]
);

/// Nominal vehicle model used by the dynamic inversion and the allocation, with `N` rotors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleParams<F = f64, const N: usize = 4> {
    /// Nominal mass m, kg.
    pub mass: F,
    /// Arm length L, m.
    pub arm_length: F,
    /// Diagonal inertia J, kg·m².
    pub inertia: [F; 3],
    /// Body drag k_d.
    pub drag: F,
    /// Rotor lift coefficient b (each rotor's own is in `mixer`).
    pub lift_coefficient: F,
    /// Rotor torque coefficient d: yaw moment per ω², N·m·s² (each rotor's own is in `mixer`).
    pub torque_coefficient: F,
    /// Gravity g, m/s².
    pub gravity: F,
    /// Rotor speed limit, rad/s.
    pub rotor_speed_max: F,
    /// The rotor geometry: G and its inverse, computed at design time.
    pub mixer: Mixer<F, N>,
}

/// Observer gains and settings (all kinds; `kind` picks the one that runs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObserverParams<F = f64> {
    /// The observer that runs.
    pub kind: ObserverKind,
    /// Integration substeps per controller sample (≥ 1).
    pub substeps: u32,
    /// Discretisation.
    pub discretization: Discretization,
    /// SMDO α.
    pub smdo_alpha: F,
    /// STSMDO α1.
    pub stsmdo_alpha1: F,
    /// STSMDO α2.
    pub stsmdo_alpha2: F,
    /// ASTSMDO κ1.
    pub kappa1: F,
    /// ASTSMDO κ2.
    pub kappa2: F,
    /// ASTSMDO α_m.
    pub alpha_m: F,
    /// ASTSMDO μ.
    pub mu: F,
    /// ASTSMDO λ.
    pub lambda: F,
    /// ASTSMDO initial α1.
    pub alpha1_init: F,
    /// ASTSMDO upper bound on α1.
    pub alpha1_max: F,
    /// Bound on |d̂| per axis.
    pub d_hat_max: F,
    /// Time constant of the low-pass filter on SMDO's α·sgn σ, s (0 = the paper's unfiltered
    /// output). The filtered switching term is the equivalent output injection (Utkin).
    pub smdo_filter: F,
    /// Which input the observers integrate.
    pub input: ObserverInput,
}

/// Everything the shared controller core needs besides the two MPC laws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoreParams<F = f64, const N: usize = 4> {
    /// Controller sample time Ts, s.
    pub sample_time: F,
    /// Nominal vehicle.
    pub vehicle: VehicleParams<F, N>,
    /// Observer (the same settings for both subsystems).
    pub observer: ObserverParams<F>,
    /// Thrust magnitude choice.
    pub thrust: ThrustMode,
    /// Largest commanded tilt, rad.
    pub max_tilt: F,
    /// Whether the set-point's acceleration is fed forward through the inversion.
    pub feedforward: Feedforward,
    /// How many samples ahead of s_p(k) the fed-forward acceleration is taken (the inner
    /// loop's lag), ≥ 1 when [`Self::feedforward`] is on.
    pub feedforward_lead: u32,
}

/// The translational law (the spec's `inversion.feedforward`; not in the paper).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Feedforward {
    /// The paper's law: the translational MPC tracks the preview s_p(k..k+H_p) itself.
    None,
    /// Flatness feed-forward: u_t = s̈_p(k + lead) + u_mpc − d̂, with the MPC regulating the
    /// tracking error (p − s_p, v − ṡ_p) to zero (docs/model.md, "Acceleration feed-forward").
    Acceleration,
}

spelled!(
    Feedforward,
    2,
    [
        ("none", Feedforward::None),
        ("acceleration", Feedforward::Acceleration),
    ]
);

/// Which input the observers integrate (the paper's Algorithm 1 does not say; the spec's
/// `observer.input`, also [`crate::Core::set_observer_input`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ObserverInput {
    /// The compensated command u = u_mpc − d̂ (Algorithm 1 read literally). Everything between
    /// the command and the plant (attitude lag, tilt limit, rotor clipping) then counts as
    /// disturbance, and compensating it feeds back through that lag.
    Commanded,
    /// The pseudo-acceleration the clipped rotor commands give the nominal model at the measured
    /// state: translation (T·R(η)·e3 − k_d·v)/m − g·e3 with T = b·Σω_cmd², rotation
    /// Φ̇·ω + Φ·J⁻¹·(M − ω×Jω) with M from the clipped ω_cmd. The observers then see only what the
    /// nominal model misses (mass, wind, rotor lag), not the inner loop's lag or the limits.
    Realized,
}

spelled!(
    ObserverInput,
    2,
    [
        ("commanded", ObserverInput::Commanded),
        ("realized", ObserverInput::Realized),
    ]
);

impl<const N: usize> VehicleParams<f64, N> {
    /// The same vehicle in `G`, each value rounded to nearest.
    pub fn cast<G: Real>(&self) -> VehicleParams<G, N> {
        let c = G::from_f64;
        VehicleParams {
            mass: c(self.mass),
            arm_length: c(self.arm_length),
            inertia: self.inertia.map(c),
            drag: c(self.drag),
            lift_coefficient: c(self.lift_coefficient),
            torque_coefficient: c(self.torque_coefficient),
            gravity: c(self.gravity),
            rotor_speed_max: c(self.rotor_speed_max),
            mixer: self.mixer.cast(),
        }
    }
}

impl ObserverParams<f64> {
    /// The same settings in `G`, each value rounded to nearest.
    pub fn cast<G: Real>(&self) -> ObserverParams<G> {
        let c = G::from_f64;
        ObserverParams {
            kind: self.kind,
            substeps: self.substeps,
            discretization: self.discretization,
            smdo_alpha: c(self.smdo_alpha),
            stsmdo_alpha1: c(self.stsmdo_alpha1),
            stsmdo_alpha2: c(self.stsmdo_alpha2),
            kappa1: c(self.kappa1),
            kappa2: c(self.kappa2),
            alpha_m: c(self.alpha_m),
            mu: c(self.mu),
            lambda: c(self.lambda),
            alpha1_init: c(self.alpha1_init),
            alpha1_max: c(self.alpha1_max),
            d_hat_max: c(self.d_hat_max),
            smdo_filter: c(self.smdo_filter),
            input: self.input,
        }
    }
}

impl<const N: usize> CoreParams<f64, N> {
    /// The same parameters in `G`, each value rounded to nearest: the `f32` controller of a
    /// spec designed in `f64` (what an emitted `f32` module writes as its `PARAMS`).
    pub fn cast<G: Real>(&self) -> CoreParams<G, N> {
        CoreParams {
            sample_time: G::from_f64(self.sample_time),
            vehicle: self.vehicle.cast(),
            observer: self.observer.cast(),
            thrust: self.thrust,
            max_tilt: G::from_f64(self.max_tilt),
            feedforward: self.feedforward,
            feedforward_lead: self.feedforward_lead,
        }
    }
}
