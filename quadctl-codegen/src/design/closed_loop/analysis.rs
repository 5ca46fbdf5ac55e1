//! The figures of one design's closed loop, as `quadctl check` reports them, and the parts
//! they are made of.

use quadctl_spec::{ObserverKind, Spec};

use super::{HoverLoop, LoopInputs, ObserverPrediction, ObserverSimulation};
use crate::design::authority::Authority;

/// What the analysis says of one observer kind.
#[derive(Debug, Clone, PartialEq)]
pub struct ObserverAnalysis {
    /// The kind.
    pub kind: ObserverKind,
    /// The linearised loop simulated with the runtime's observer ([`HoverLoop::simulate`]);
    /// `None` for no observer.
    pub simulated: Option<ObserverSimulation>,
    /// The describing-function harmonic balance ([`HoverLoop::predict`]).
    pub describing_function: ObserverPrediction,
}

impl HoverLoop {
    /// Both predictions for observer `kind`.
    pub fn observer(
        &self,
        spec: &Spec,
        kind: ObserverKind,
        mt: f64,
        delay: usize,
    ) -> ObserverAnalysis {
        ObserverAnalysis {
            kind,
            simulated: (kind != ObserverKind::None)
                .then(|| self.simulate(spec, kind, mt, delay))
                .flatten(),
            describing_function: self.predict(spec, kind, mt, delay),
        }
    }
}

/// The closed-loop figures of a design, as `quadctl check` reports them.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// The truth mass the point figures are for, kg.
    pub truth_mass: f64,
    /// The inputs (rotor lag, certified masses and delay).
    pub inputs: LoopInputs,
    /// Spectral radius with no observer at the truth mass, no delay.
    pub spectral_radius: f64,
    /// Whether that loop is stable (ρ ≤ 1 + [`RHO_TOLERANCE`](super::RHO_TOLERANCE)).
    pub stable: bool,
    /// The stable interval of truth masses at the certified delay (`None` ends: not found in
    /// the range searched); `None` when no mass searched is stable.
    pub stable_mass: Option<[Option<f64>; 2]>,
    /// The largest delay (samples) that keeps the loop stable at the truth mass; −1 when it is
    /// unstable without delay.
    pub delay_margin: i64,
    /// −3 dB bandwidth of the translational law on its nominal model, rad/s.
    pub bandwidth_translation: Option<f64>,
    /// −3 dB bandwidth of the rotational law on its nominal model, rad/s.
    pub bandwidth_rotation: Option<f64>,
    /// The slowest decay over the certified mass range at the certified delay.
    pub decay: Decay,
    /// The controller's sample time T_s, s.
    pub sample_time: f64,
    /// Thrust against the certified envelope.
    pub authority: Authority,
    /// The observer's predicted ripple against `analysis.ripple_max` (`None` when the observer
    /// was not analysed).
    pub ripple: Option<RippleCheck>,
    /// Whether the loop is certified: stable over the whole certified mass range at the
    /// certified delay, decaying no slower than `analysis.decay_time` there, with the thrust
    /// the envelope needs, and (when the observer was analysed) its ripple within budget.
    pub certified: bool,
    /// The spec's observer at the truth mass and the certified delay (`None` when not asked
    /// for).
    pub observer: Option<ObserverAnalysis>,
}

/// The slowest mode over the certified masses and delay against `analysis.decay_time`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decay {
    /// The largest spectral radius over the certified masses at the certified delay.
    pub radius: f64,
    /// The truth mass it is at, kg.
    pub mass: f64,
    /// Its time constant −T_s / ln ρ, s (∞ when ρ ≥ 1).
    pub time_constant: f64,
    /// The slowest time constant certified, s (`analysis.decay_time`).
    pub limit: f64,
}

/// The observer's rotor thrust ripple at the certified delay against the budget.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RippleCheck {
    /// The observer kind.
    pub kind: ObserverKind,
    /// The predicted ripple, N RMS (the linearised loop simulated with the runtime's
    /// observer); `None` when that simulation diverged or could not be made.
    pub ripple: Option<f64>,
    /// `analysis.ripple_max`, N RMS.
    pub budget: f64,
    /// The delay it was predicted at, samples.
    pub delay: usize,
}

impl RippleCheck {
    /// The check of `simulated` (`None`: no prediction) for `kind` against `budget`.
    pub(super) fn new(
        kind: ObserverKind,
        simulated: Option<&ObserverSimulation>,
        budget: f64,
        delay: usize,
    ) -> Self {
        let ripple = match (kind, simulated) {
            (ObserverKind::None, _) => Some(0.0),
            (_, Some(s)) if !s.diverged && s.ripple.is_finite() => Some(s.ripple),
            _ => None,
        };
        RippleCheck {
            kind,
            ripple,
            budget,
            delay,
        }
    }

    /// Whether the ripple is predicted and within budget.
    pub fn within(&self) -> bool {
        self.ripple.is_some_and(|r| r <= self.budget)
    }

    /// One line for `quadctl check`.
    pub fn describe(&self) -> String {
        format!(
            "{} at {} sample{} of delay: {} against {:.3} N (`analysis.ripple_max`), {}",
            self.kind.as_str(),
            self.delay,
            if self.delay == 1 { "" } else { "s" },
            self.ripple
                .map_or_else(|| "diverges".to_string(), |r| format!("{r:.3} N RMS")),
            self.budget,
            if self.within() { "ok" } else { "OVER" }
        )
    }
}

/// Masses sampled over the certified range for the slowest decay.
const DECAY_SAMPLES: usize = 24;

impl Decay {
    /// The slowest mode of `hover` over `range` at `delay`, against `limit` (s).
    pub(super) fn new(
        hover: &HoverLoop,
        range: [f64; 2],
        delay: usize,
        ts: f64,
        limit: f64,
    ) -> Self {
        let [lo, hi] = range;
        let (mut radius, mut mass) = (f64::NEG_INFINITY, lo);
        for i in 0..=DECAY_SAMPLES {
            let m = lo + (hi - lo) * i as f64 / DECAY_SAMPLES as f64;
            let r = hover.mpc_radius(m, delay);
            // A NaN radius is the worst there is.
            if r.is_nan() || r > radius {
                (radius, mass) = (r, m);
            }
        }
        let time_constant = if radius < 1.0 {
            -ts / radius.ln()
        } else {
            f64::INFINITY
        };
        Decay {
            radius,
            mass,
            time_constant,
            limit,
        }
    }

    /// Whether every mode decays at least as fast as the limit asks.
    pub fn sufficient(&self) -> bool {
        self.time_constant <= self.limit
    }
}

impl Analysis {
    /// Whether the loop at the truth mass, no delay, does not grow but does not decay within
    /// `analysis.decay_time` either (ρ = 1: no position feedback, say): not unstable, not fit.
    pub fn marginal(&self) -> bool {
        let limit = (-self.sample_time / self.decay.limit).exp();
        let rho = self.spectral_radius;
        self.stable && (rho.is_nan() || rho > limit)
    }

    /// Rotational over translational bandwidth (how much faster the inner loop is).
    pub fn separation(&self) -> Option<f64> {
        Some(self.bandwidth_rotation? / self.bandwidth_translation?)
    }
}
