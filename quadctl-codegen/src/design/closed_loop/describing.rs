//! Describing functions: the gain each observer's nonlinearity shows a sinusoidal σ of
//! amplitude A (sgn σ: 4/(πA); |σ|^½·sgn σ: [`DF_SQRT`]/√A), as a quasi-linear [`Channel`].

use quadctl_spec::{ObserverKind, Spec};

use super::Channel;

/// (2/π)·∫₀^π sin^{3/2}(t) dt: the describing function of |σ|^½·sgn σ is this over √A.
pub const DF_SQRT: f64 = 1.112_835_788_898_764_3;

/// The observer gains of a spec, for the describing functions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct ObserverGains {
    /// SMDO gain α.
    pub(super) smdo_alpha: f64,
    /// SMDO output filter's factor per sample (1 without filter).
    pub(super) smdo_kf: f64,
    /// STSMDO α1.
    pub(super) st_alpha1: f64,
    /// STSMDO α2.
    pub(super) st_alpha2: f64,
    /// ASTSMDO α_m, the least α1.
    pub(super) alpha_m: f64,
    /// ASTSMDO α1_max, the largest α1.
    pub(super) alpha1_max: f64,
    /// ASTSMDO μ: its α1 grows while |σ| > μ.
    pub(super) mu: f64,
    /// ASTSMDO λ: α2 = λ·α1.
    pub(super) lambda: f64,
}

impl ObserverGains {
    /// The gains of `spec`.
    pub(super) fn of(spec: &Spec) -> Self {
        let o = &spec.observer;
        let ts = spec.sample_time;
        ObserverGains {
            smdo_alpha: o.smdo_alpha,
            smdo_kf: if o.smdo_filter > 0.0 {
                ts / (o.smdo_filter + ts)
            } else {
                1.0
            },
            st_alpha1: o.stsmdo_alpha1,
            st_alpha2: o.stsmdo_alpha2,
            alpha_m: o.astsmdo_alpha_m,
            alpha1_max: o.astsmdo_alpha1_max,
            mu: o.astsmdo_mu,
            lambda: o.astsmdo_lambda,
        }
    }

    /// The channel of `kind` at σ amplitude `a` (ASTSMDO at gain `alpha1`).
    pub(super) fn channel(&self, kind: ObserverKind, a: f64, alpha1: f64) -> Channel {
        let sgn = 4.0 / (std::f64::consts::PI * a);
        let sqrt = DF_SQRT / a.sqrt();
        match kind {
            ObserverKind::None => Channel::Off,
            ObserverKind::Smdo => Channel::Smdo {
                k: self.smdo_alpha * sgn,
                kf: self.smdo_kf,
            },
            ObserverKind::Stsmdo => Channel::SuperTwisting {
                k1: self.st_alpha1 * sqrt,
                k2: self.st_alpha2 * sgn,
            },
            ObserverKind::Astsmdo => Channel::SuperTwisting {
                k1: alpha1 * sqrt,
                k2: self.lambda * alpha1 * sgn,
            },
        }
    }
}
