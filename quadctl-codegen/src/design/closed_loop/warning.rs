//! What a build warns about: one [`Warning`] per failed condition, with its figures; its
//! `Display` is the sentence `quadctl check` and the build print.

use std::fmt;

use quadctl_spec::ObserverKind;

use super::report::interval;
use super::{Analysis, RHO_TOLERANCE};

/// One condition of the closed loop a build warns about (or, with `analysis.require`,
/// refuses), with the figures its message quotes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Warning {
    /// The loop with no observer grows at the truth mass without delay.
    Unstable {
        /// The truth mass, kg.
        truth_mass: f64,
        /// The loop's spectral radius there.
        spectral_radius: f64,
        /// The stable interval of truth masses ([`Analysis::stable_mass`]).
        stable_mass: Option<[Option<f64>; 2]>,
    },
    /// The loop does not grow over the certified masses but decays slower than
    /// `analysis.decay_time` somewhere.
    SlowDecay {
        /// The largest spectral radius over the certified masses.
        radius: f64,
        /// The truth mass it is at, kg.
        mass: f64,
        /// The certified delay, samples.
        delay: usize,
        /// Its time constant, s (∞: no decay).
        time_constant: f64,
        /// `analysis.decay_time`, s.
        limit: f64,
    },
    /// The rotors' thrust does not cover the certified envelope.
    Authority {
        /// Σ_i b_i·w_max², N.
        thrust_max: f64,
        /// How it is formed (`Authority::formula`).
        formula: &'static str,
        /// The heaviest certified mass, kg.
        mass: f64,
        /// The tilt limit, rad.
        max_tilt: f64,
        /// The thrust that mass needs at that tilt, N.
        thrust_needed: f64,
    },
    /// The observer's predicted rotor thrust ripple is over budget (or diverges).
    Ripple {
        /// The observer kind.
        kind: ObserverKind,
        /// The delay it was predicted at, samples.
        delay: usize,
        /// The predicted ripple, N RMS; `None`: the simulation diverged.
        ripple: Option<f64>,
        /// `analysis.ripple_max`, N RMS.
        budget: f64,
    },
    /// The loop is not certified over the certified masses at the certified delay.
    NotCertified {
        /// `analysis.mass`, kg.
        mass_range: [f64; 2],
        /// `analysis.delay`, samples.
        delay: usize,
        /// The stable interval of truth masses ([`Analysis::stable_mass`]).
        stable_mass: Option<[Option<f64>; 2]>,
    },
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Warning::Unstable {
                truth_mass,
                spectral_radius,
                stable_mass,
            } => write!(
                f,
                "the closed loop around hover is unstable at the {} kg truth mass with no delay \
                 (spectral radius {:.6}; stable truth masses: {}): the vehicle would diverge; \
                 slow the translational loop (raise `translation.r`) or see `quadctl check`",
                truth_mass,
                spectral_radius,
                interval(stable_mass),
            ),
            Warning::SlowDecay {
                radius,
                mass,
                delay,
                time_constant,
                limit,
            } => write!(
                f,
                "the closed loop decays too slowly to hold a set-point over the certified masses: \
                 spectral radius {:.6} at {:.3} kg and {} samples of delay, {}, more than \
                 `analysis.decay_time` = {} s; check the translational weights (`translation.q` \
                 holds the position)",
                radius,
                mass,
                delay,
                if time_constant.is_finite() {
                    format!("a time constant of {time_constant:.2} s")
                } else {
                    "no decay at all".to_string()
                },
                limit
            ),
            Warning::Authority {
                thrust_max,
                formula,
                mass,
                max_tilt,
                thrust_needed,
            } => write!(
                f,
                "the rotors cannot carry the certified envelope: {formula} = {thrust_max:.2} N, \
                 while {mass} kg (`analysis.mass[1]`) at the {max_tilt} rad tilt limit \
                 (`inversion.max_tilt`) needs {thrust_needed:.2} N; raise \
                 `vehicle.rotor_speed_max`, lower the mass or the tilt limit",
            ),
            Warning::Ripple {
                kind,
                delay,
                ripple,
                budget,
            } => write!(
                f,
                "the {} observer's rotor thrust ripple at {} samples of delay is predicted {}, \
                 over the {:.3} N budget (`analysis.ripple_max`); lower the observer gains, \
                 certify a shorter `analysis.delay`, or raise the budget",
                kind.as_str(),
                delay,
                ripple.map_or_else(|| "to diverge".to_string(), |x| format!("{x:.3} N RMS")),
                budget
            ),
            Warning::NotCertified {
                mass_range,
                delay,
                stable_mass,
            } => write!(
                f,
                "the closed loop is not certified stable for truth masses {} .. {} kg at {} \
                 samples of delay (`analysis.mass`, `analysis.delay`; stable there: {})",
                mass_range[0],
                mass_range[1],
                delay,
                interval(stable_mass),
            ),
        }
    }
}

/// `warnings` as one line, `; ` between them, as the errors of `analysis.require` quote them.
pub fn join(warnings: &[Warning]) -> String {
    warnings
        .iter()
        .map(Warning::to_string)
        .collect::<Vec<_>>()
        .join("; ")
}

impl Analysis {
    /// What a build should warn about: an unstable loop at the truth mass, a failed
    /// certification. Empty when neither.
    pub fn problems(&self) -> Vec<Warning> {
        let mut p = Vec::new();
        if !self.stable {
            p.push(Warning::Unstable {
                truth_mass: self.truth_mass,
                spectral_radius: self.spectral_radius,
                stable_mass: self.stable_mass,
            });
        }
        let i = &self.inputs;
        // Certifying only this mass without delay says nothing the line above does not.
        let same = !self.stable && i.delay == 0 && i.mass_range == [self.truth_mass; 2];
        let d = &self.decay;
        // A loop that grows somewhere is reported below; this is the one that does not grow
        // but does not come back either.
        if !d.sufficient() && d.radius <= 1.0 + RHO_TOLERANCE {
            p.push(Warning::SlowDecay {
                radius: d.radius,
                mass: d.mass,
                delay: i.delay,
                time_constant: d.time_constant,
                limit: d.limit,
            });
        }
        if !self.authority.sufficient() {
            let a = &self.authority;
            p.push(Warning::Authority {
                thrust_max: a.thrust_max,
                formula: a.formula,
                mass: a.mass,
                max_tilt: a.max_tilt,
                thrust_needed: a.thrust_needed,
            });
        }
        if let Some(r) = self.ripple.filter(|r| !r.within()) {
            p.push(Warning::Ripple {
                kind: r.kind,
                delay: r.delay,
                ripple: r.ripple,
                budget: r.budget,
            });
        }
        if !self.certified && !same {
            p.push(Warning::NotCertified {
                mass_range: i.mass_range,
                delay: i.delay,
                stable_mass: self.stable_mass,
            });
        }
        p
    }
}
