//! The JSON shapes of `fly` (stdout with --json, and metrics.json).

use serde::Serialize;

use crate::cli::ControllerArg;
use crate::tables::{self, Metrics};

/// `{"spec", "scenario", "duration", "tracking_from", "runs": [...]}`.
#[derive(Debug, Clone, Serialize)]
pub struct FlyReport {
    /// The spec's name.
    pub spec: String,
    /// The scenario's name.
    pub scenario: String,
    /// The scenario's duration, s.
    pub duration: f64,
    /// Where the time-indexed tracking error starts scoring, s (`metrics.tracking_from`).
    pub tracking_from: f64,
    /// One entry per controller flown.
    pub runs: Vec<RunReport>,
}

/// One run's metrics.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    /// `mpc`, `mpc+smdo`, `mpc+stsmdo` or `mpc+astsmdo`.
    pub controller: &'static str,
    /// `generated` or `reference`: the implementation that actually flew.
    #[serde(rename = "impl")]
    pub implementation: &'static str,
    /// Wind seed.
    pub seed: u64,
    /// ISE, m²·s.
    pub ise: f64,
    /// IAE, m·s.
    pub iae: f64,
    /// E_r, N·s.
    pub er: f64,
    /// [f1, …, fN], N·s, one per rotor.
    pub rotor_integrals: Vec<f64>,
    /// The worst rotor's thrust ripple from 20 s, N; `null` when the run was too short.
    pub ripple: Option<f64>,
    /// RMS of the time-indexed tracking error |p(t) − s_p(t)| from `tracking_from`, m;
    /// `null` when the run ended before it.
    pub tracking_rms: Option<f64>,
    /// Its largest value, m; `null` when the run ended before `tracking_from`.
    pub tracking_max: Option<f64>,
    /// Whether the run stopped early.
    pub diverged: bool,
    /// Whether more than 1 % of the samples failed or were invalid.
    pub degraded: bool,
    /// Controller samples flown.
    pub samples: u64,
    /// Samples with a failed solve (infeasible, solver failed, invalid input).
    pub failed_solves: u64,
    /// Samples with a solve at its iteration cap.
    pub iteration_limits: u64,
    /// Samples whose measurement was refused.
    pub invalid_measurements: u64,
    /// Samples whose preview was not H_p + 1 points.
    pub invalid_previews: u64,
    /// Samples with a clipped rotor command.
    pub clipped: u64,
}

impl RunReport {
    /// The report of one run.
    pub fn new(c: ControllerArg, implementation: &'static str, seed: u64, m: &Metrics) -> Self {
        RunReport {
            controller: tables::label(c),
            implementation,
            seed,
            ise: m.ise,
            iae: m.iae,
            er: m.er,
            rotor_integrals: m.rotor.to_vec(),
            ripple: m.ripple,
            tracking_rms: m.tracking.map(|t| t.0),
            tracking_max: m.tracking.map(|t| t.1),
            diverged: m.diverged,
            degraded: m.degraded(),
            samples: m.counts.samples,
            failed_solves: m.counts.failed_solves,
            iteration_limits: m.counts.iteration_limits,
            invalid_measurements: m.counts.invalid_measurements,
            invalid_previews: m.counts.invalid_previews,
            clipped: m.counts.clipped,
        }
    }
}

impl FlyReport {
    /// Pretty JSON with a final newline.
    pub fn to_json(&self) -> String {
        // Serialising plain numbers and strings cannot fail; non-finite numbers become null.
        let mut s = serde_json::to_string_pretty(self).unwrap_or_else(|_| "{}".into());
        s.push('\n');
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shape_has_the_documented_keys() {
        let m = Metrics {
            ise: 1.0,
            iae: 2.0,
            er: 3.0,
            rotor: quadctl_sim::Rotors::from_array([0.5; 4]),
            ripple: Some(2.5),
            tracking: Some((0.25, 0.5)),
            diverged: false,
            counts: quadctl_sim::SampleCounts {
                samples: 100,
                failed_solves: 2,
                ..Default::default()
            },
        };
        let short = Metrics {
            ripple: None,
            tracking: None,
            ..m
        };
        let r = FlyReport {
            spec: "paper".into(),
            scenario: "paper".into(),
            duration: 100.0,
            tracking_from: 2.0,
            runs: vec![
                RunReport::new(ControllerArg::Stsmdo, "generated", 7, &m),
                RunReport::new(ControllerArg::Mpc, "generated", 7, &short),
            ],
        };
        let v: serde_json::Value = serde_json::from_str(&r.to_json()).unwrap();
        assert_eq!(v["runs"][0]["controller"], "mpc+stsmdo");
        assert_eq!(v["runs"][0]["impl"], "generated");
        assert_eq!(v["runs"][0]["rotor_integrals"].as_array().unwrap().len(), 4);
        assert_eq!(v["runs"][0]["ripple"], 2.5);
        assert!(v["runs"][1]["ripple"].is_null());
        assert_eq!(v["runs"][0]["tracking_rms"], 0.25);
        assert_eq!(v["runs"][0]["tracking_max"], 0.5);
        assert!(v["runs"][1]["tracking_rms"].is_null() && v["runs"][1]["tracking_max"].is_null());
        assert_eq!(v["tracking_from"], 2.0);
        let keys: Vec<&String> = v["runs"][0].as_object().unwrap().keys().collect();
        assert_eq!(keys.len(), 18, "{keys:?}");
        assert_eq!(v["runs"][0]["degraded"], true);
        assert_eq!(v["runs"][0]["failed_solves"], 2);
        assert_eq!(v.as_object().unwrap().len(), 5);
    }
}
