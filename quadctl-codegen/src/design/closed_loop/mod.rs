//! The whole sampled loop around hover: both MPC laws, the inversion, the attitude command,
//! allocation, the rotor lag and the rigid body, against a truth mass the model does not know
//! and a measurement delay.
//!
//! # The model
//! Linearised at level hover (η = 0, ω = 0, v = 0, total thrust T₀ = m_t·g for a truth mass
//! m_t) the vehicle is, with the model's k_d, J and the rotor time constant τ:
//!
//! ```text
//! ṗ = v      v̇ = g·(θ, −φ, 0) + (0, 0, δT/m_t) − (k_d/m_t)·v
//! η̇ = ω      ω̇ = J⁻¹·δM        Ẇ = (W_c − W)/τ,  W = (δT, δM)
//! ```
//!
//! (rotor speeds lag with one τ each and W = G·(b·w²) is linear in them, so the wrench lags
//! with that τ too). It is discretised exactly (ZOH) at T_s. The controller, per sample, from
//! the measurement y = (p, v, η, ω) taken `delay` samples ago:
//!
//! ```text
//! Δu_t = −X_t·(p, v) − U_t·u_t(k−1)             u_t = u_mpc,t − d̂_t
//! F = m·u_t + k_d·v   η_c = (−F_y, F_x, 0)/T₀   T_c = F_z
//! Δu_r = −X_r·(η, ω) − U_r·u_r(k−1) + G_r·η_c   u_r = u_mpc,r − d̂_r    M_c = J·u_r
//! ```
//!
//! with X, U, G the design's unconstrained first-move gains (a bounded MPC is this law away
//! from its bounds) and m the model mass. This is the Core's pipeline (attitude command,
//! projection thrust, moment, allocation) to first order: at hover every product of two
//! deviations drops, so the translational loop gain is m/m_t of nominal.
//!
//! # What is exact and what is approximate
//! - **MPC alone** (no observer): the sampled loop above is linear; its spectral radius, the
//!   interval of stable truth masses and the delay margin are exact for the linearisation (up
//!   to the plant's integration: the simulator's RK4 at 1 ms against the exact ZOH here).
//! - **Observers**: σ enters through sgn σ and |σ|^½·sgn σ. Each is replaced by its describing
//!   function at an amplitude A of σ (sgn: 4/(πA); |·|^½·sgn: c/√A, c = (2/π)∫₀^π sin^{3/2}),
//!   the quasi-linear loop is built with those gains, and a limit cycle is predicted where it
//!   has an eigenvalue on the unit circle (harmonic balance), stable when larger amplitudes
//!   decay (ρ falls below 1 as A grows). The ASTSMDO gain settles where the adaptation's mean
//!   rate is zero: for a sinusoidal σ that is at A = √2·μ (|σ| > μ for half the period), so
//!   α1 is sought that puts the limit cycle there, within [α_m, α1_max]. The amplitude, the
//!   frequency and the rotor ripple they imply are approximate: the describing function
//!   assumes σ nearly sinusoidal, which sampling at T_s and the super-twisting integral only
//!   roughly give. Only explicit Euler at one substep is modelled.
//! - At hover the design's per-axis laws make the loop split exactly into four independent
//!   groups: x with pitch, y with roll, z (thrust) and yaw. The spectral radius and the
//!   harmonic balance run per group.
//!
//! # Files
//! - `layout`: where each state sits in the loop's state vector.
//! - `first_move`: the unconstrained first-move gains of one MPC law.
//! - `model`: [`HoverLoop`], the sampled loop's matrix and its spectral radius.
//! - `margins`: the stable interval of truth masses and the delay margin.
//! - `bandwidth`: the laws' −3 dB bandwidths on their nominal models.
//! - `observer_sim`: the loop simulated with the runtime's own observers.
//! - `describing`: the observers' describing functions.
//! - `harmonic`: the harmonic balance, [`ObserverPrediction`].
//! - `analysis`: [`Analysis`], the figures of one design, and its parts.
//! - `report`: the text `quadctl check` prints.
//! - `warning`: [`Warning`], what a build warns about.

use quadctl_spec::{ObserverKind, Spec};

use super::authority::Authority;
use super::Design;

mod analysis;
mod bandwidth;
mod describing;
mod first_move;
pub(crate) use first_move::LawGains;
mod harmonic;
mod layout;
mod margins;
mod model;
mod observer_sim;
mod report;
mod warning;

#[cfg(test)]
mod tests;

pub use analysis::{Analysis, Decay, ObserverAnalysis, RippleCheck};
pub use describing::DF_SQRT;
pub use harmonic::{LimitCycle, ObserverPrediction};
pub use margins::{MASS_RESOLUTION, MASS_SEARCH_FACTOR, MAX_DELAY};
pub use model::HoverLoop;
pub use observer_sim::{ObserverSimulation, SIMULATION_SCORED_FROM, SIMULATION_TIME};
pub use warning::{join, Warning};

/// Slack on the spectral radius: ρ ≤ 1 + this counts as stable (an eigenvalue exactly 1 is
/// an integrator the loop holds, e.g. an observer's at zero gain).
pub const RHO_TOLERANCE: f64 = 1e-9;

/// The analysis' inputs a controller spec cannot know.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopInputs {
    /// Rotor time constant τ, s.
    pub rotor_time_constant: f64,
    /// The truth masses to certify, kg.
    pub mass_range: [f64; 2],
    /// The measurement delay to certify at, samples.
    pub delay: usize,
}

impl LoopInputs {
    /// The spec's `[analysis]` inputs.
    pub fn from_spec(spec: &Spec) -> Self {
        LoopInputs {
            rotor_time_constant: spec.analysis.rotor_time_constant,
            mass_range: spec.analysis.mass,
            delay: spec.analysis.delay,
        }
    }
}

/// How one observer channel enters the quasi-linear loop: its describing-function gains.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Channel {
    /// No observer: d̂ = 0.
    Off,
    /// SMDO: injection k·σ, and d̂ the injection low-passed with factor `kf` per sample.
    Smdo {
        /// Gain of the injection on σ (α·4/(πA)).
        k: f64,
        /// The output filter's factor T_s/(τ_f + T_s) (1 without filter).
        kf: f64,
    },
    /// Super-twisting: injection d̂ + k1·σ, d̂ += T_s·k2·σ.
    SuperTwisting {
        /// Gain of α1·|σ|^½·sgn σ on σ.
        k1: f64,
        /// Gain of α2·sgn σ on σ.
        k2: f64,
    },
}

/// One of the four groups the hover loop splits into.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Group {
    /// Its name (`x`, `y`, `z`, `yaw`).
    pub name: &'static str,
    /// The translational axis in it, if any.
    pub translation: Option<usize>,
    /// The rotational axis in it, if any.
    pub rotation: Option<usize>,
}

/// The four groups: x with pitch, y with roll, z, yaw.
pub const GROUPS: [Group; 4] = [
    Group {
        name: "x",
        translation: Some(0),
        rotation: Some(1),
    },
    Group {
        name: "y",
        translation: Some(1),
        rotation: Some(0),
    },
    Group {
        name: "z",
        translation: Some(2),
        rotation: None,
    },
    Group {
        name: "yaw",
        translation: None,
        rotation: Some(2),
    },
];

/// Analyse the whole loop of `design` at truth mass `truth_mass` (kg) with `inputs`; with
/// `observer`, also predict the spec's observer's limit cycle (the slow part: a harmonic
/// balance per group).
pub fn analyse(design: &Design, inputs: &LoopInputs, truth_mass: f64, observer: bool) -> Analysis {
    let depth = if observer {
        ObserverDepth::Full
    } else {
        ObserverDepth::None
    };
    analyse_to(design, inputs, truth_mass, depth)
}

/// How much of the observer [`analyse_to`] looks at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObserverDepth {
    /// None: the MPC loop alone is judged.
    None,
    /// The simulated ripple only, what certification needs ([`Analysis::ripple`]).
    Ripple,
    /// Both predictions ([`Analysis::observer`]; the describing functions are the slow part).
    Full,
}

/// [`analyse`] with the observer analysed to `depth`.
pub fn analyse_to(
    design: &Design,
    inputs: &LoopInputs,
    truth_mass: f64,
    depth: ObserverDepth,
) -> Analysis {
    let hover = HoverLoop::new(design, inputs.rotor_time_constant);
    let m = design.spec.vehicle.mass;
    let [lo, hi] = inputs.mass_range;
    let range = [
        (m / MASS_SEARCH_FACTOR).min(lo * 0.9),
        (m * MASS_SEARCH_FACTOR).max(hi * 1.1),
    ];
    let rho = hover.mpc_radius(truth_mass, 0);
    let stable_mass = hover.stable_mass(inputs.delay, range);
    let covers =
        stable_mass.is_some_and(|[a, b]| a.is_none_or(|a| a <= lo) && b.is_none_or(|b| b >= hi));
    // The interval's ends are found on a grid: confirm the certified range's own ends too.
    let decay = Decay::new(
        &hover,
        inputs.mass_range,
        inputs.delay,
        design.spec.sample_time,
        design.spec.analysis.decay_time,
    );
    let authority = Authority::new(&design.spec, inputs.mass_range);
    let kind = design.spec.observer.kind;
    let observer = (depth == ObserverDepth::Full)
        .then(|| hover.observer(&design.spec, kind, truth_mass, inputs.delay));
    let simulated = match (&observer, depth) {
        (Some(o), _) => o.simulated.clone(),
        (None, ObserverDepth::Ripple) if kind != ObserverKind::None => {
            hover.simulate(&design.spec, kind, truth_mass, inputs.delay)
        }
        _ => None,
    };
    let ripple = (depth != ObserverDepth::None).then(|| {
        RippleCheck::new(
            kind,
            simulated.as_ref(),
            design.spec.analysis.ripple_max,
            inputs.delay,
        )
    });
    let certified = covers
        && [lo, hi, 0.5 * (lo + hi)]
            .iter()
            .all(|&mt| hover.mpc_radius(mt, inputs.delay) <= 1.0 + RHO_TOLERANCE)
        && decay.sufficient()
        && authority.sufficient()
        && ripple.is_none_or(|r| r.within());
    Analysis {
        truth_mass,
        inputs: *inputs,
        spectral_radius: rho,
        stable: rho <= 1.0 + RHO_TOLERANCE,
        stable_mass,
        delay_margin: hover.delay_margin(truth_mass),
        bandwidth_translation: hover.bandwidth(false),
        bandwidth_rotation: hover.bandwidth(true),
        decay,
        sample_time: design.spec.sample_time,
        authority,
        ripple,
        certified,
        observer,
    }
}

/// The build-time warnings of `design` at its model mass with its `[analysis]` inputs. With
/// `required` (the spec's `analysis.require`, or a build's override) the whole certification
/// is judged, the observer's ripple included, as `quadctl check` judges it; otherwise the
/// observer's part (the slow one) is left to `check`.
pub fn warnings(design: &Design, required: bool) -> Vec<Warning> {
    let inputs = LoopInputs::from_spec(&design.spec);
    let depth = if required {
        ObserverDepth::Ripple
    } else {
        ObserverDepth::None
    };
    analyse_to(design, &inputs, design.spec.vehicle.mass, depth).problems()
}
