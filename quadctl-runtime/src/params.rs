//! Parameters of the nonlinear parts, in a form generated code can write as a `const`.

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

    /// Every value with its spec spelling, in the order the spec's docs list them.
    pub const SPELLINGS: [(&'static str, ObserverKind); 4] = [
        ("none", ObserverKind::None),
        ("smdo", ObserverKind::Smdo),
        ("stsmdo", ObserverKind::Stsmdo),
        ("astsmdo", ObserverKind::Astsmdo),
    ];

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

/// Discretisation of the observer ODEs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Discretization {
    /// Explicit Euler.
    Euler,
    /// Semi-implicit super-twisting (implicit |σ|^½ term, sign at the implicit σ).
    SemiImplicit,
}

impl Discretization {
    /// Every value with its spec spelling, in the order the spec's docs list them.
    pub const SPELLINGS: [(&'static str, Discretization); 2] = [
        ("euler", Discretization::Euler),
        ("semi_implicit", Discretization::SemiImplicit),
    ];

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

/// Thrust magnitude choice of the dynamic inversion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ThrustMode {
    /// T = (R·e3)·T_E.
    Projection,
    /// T = |T_E|.
    Norm,
}

impl ThrustMode {
    /// Every value with its spec spelling, in the order the spec's docs list them.
    pub const SPELLINGS: [(&'static str, ThrustMode); 2] = [
        ("projection", ThrustMode::Projection),
        ("norm", ThrustMode::Norm),
    ];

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

/// Nominal vehicle model used by the dynamic inversion and the allocation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VehicleParams {
    /// Nominal mass m, kg.
    pub mass: f64,
    /// Arm length L, m.
    pub arm_length: f64,
    /// Diagonal inertia J, kg·m².
    pub inertia: [f64; 3],
    /// Body drag k_d.
    pub drag: f64,
    /// Rotor lift coefficient b.
    pub lift_coefficient: f64,
    /// Rotor yaw-drag coefficient d.
    pub drag_coefficient: f64,
    /// Gravity g, m/s².
    pub gravity: f64,
    /// Rotor speed limit, rad/s.
    pub rotor_speed_max: f64,
}

/// Observer gains and settings (all kinds; `kind` picks the one that runs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObserverParams {
    /// The observer that runs.
    pub kind: ObserverKind,
    /// Integration substeps per controller sample (≥ 1).
    pub substeps: u32,
    /// Discretisation.
    pub discretization: Discretization,
    /// SMDO α.
    pub smdo_alpha: f64,
    /// STSMDO α1.
    pub stsmdo_alpha1: f64,
    /// STSMDO α2.
    pub stsmdo_alpha2: f64,
    /// ASTSMDO κ1.
    pub kappa1: f64,
    /// ASTSMDO κ2.
    pub kappa2: f64,
    /// ASTSMDO α_m.
    pub alpha_m: f64,
    /// ASTSMDO μ.
    pub mu: f64,
    /// ASTSMDO λ.
    pub lambda: f64,
    /// ASTSMDO initial α1.
    pub alpha1_init: f64,
    /// ASTSMDO upper bound on α1.
    pub alpha1_max: f64,
    /// Bound on |d̂| per axis.
    pub d_hat_max: f64,
    /// Time constant of the low-pass filter on SMDO's α·sgn σ, s (0 = the paper's unfiltered
    /// output). The filtered switching term is the equivalent output injection (Utkin).
    pub smdo_filter: f64,
    /// Which input the observers integrate.
    pub input: ObserverInput,
}

/// Everything the shared controller core needs besides the two MPC laws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoreParams {
    /// Controller sample time Ts, s.
    pub sample_time: f64,
    /// Nominal vehicle.
    pub vehicle: VehicleParams,
    /// Observer (the same settings for both subsystems).
    pub observer: ObserverParams,
    /// Thrust magnitude choice.
    pub thrust: ThrustMode,
    /// Largest commanded tilt, rad.
    pub max_tilt: f64,
}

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

impl ObserverInput {
    /// Every value with its spec spelling, in the order the spec's docs list them.
    pub const SPELLINGS: [(&'static str, ObserverInput); 2] = [
        ("commanded", ObserverInput::Commanded),
        ("realized", ObserverInput::Realized),
    ];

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
