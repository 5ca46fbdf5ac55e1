//! [`run_report`]: every benchmark case, in-process and side by side in one run, on the
//! recorded flights of [`Fixtures`].
//!
//! The active-constraint counts of every replayed case come from the `SolveStatus` of an
//! untimed replay of exactly the timed samples, and are part of the report.

use std::time::Duration;

use crate::fixtures::{fly_four, Fixtures};
use crate::qp_replay::{QpPass, QpReplay};
use crate::replay::ConstraintCount;
use crate::report::{BenchReport, Bytes, CaseResult, Constraints, QpPasses};
use crate::timing::{summarize, time_case, time_interleaved, time_runs, Beside, Plan};
use crate::{BenchError, Machine};

/// The case names of a [`BenchReport`], in report order.
pub const CASES: [&str; 12] = [
    "generated_step",
    "generated_translation_mpc",
    "generated_rotation_mpc",
    "generated_step_constrained_inactive",
    "generated_step_constrained_active",
    "reference_step",
    "reference_step_constrained",
    "bare_kernel",
    "qp_take_off_warm",
    "qp_take_off_cold",
    "plant_rk4_step",
    "paper_scenario",
];

/// How much to measure.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchOptions {
    /// Timed batches of each fast case (generated, bare kernel, plant).
    pub batches: usize,
    /// Target duration of one batch; the calls per batch are calibrated to it.
    pub batch_time: Duration,
    /// Most time spent timing one case (at least 3 batches are always timed).
    pub case_budget: Duration,
    /// Timed calls of each reference case (one call per batch).
    pub reference_calls: usize,
    /// Seconds of the paper scenario recorded for the replayed cases.
    pub record_seconds: f64,
    /// Samples per replayed window (see [`crate::fixtures`]; default 100, cache-resident).
    pub window: usize,
    /// Seconds of the take-off scenario recorded for the constrained-active cases.
    pub takeoff_seconds: f64,
    /// Timed runs of `paper_scenario` (each: four controllers × the scenario's duration).
    pub scenario_runs: usize,
    /// Duration of each `paper_scenario` flight, s (`None`: the scenario's 100 s).
    pub scenario_duration: Option<f64>,
    /// Rounds the controller cases' batches are spread over, side by side
    /// ([`crate::timing::time_interleaved`]).
    pub rounds: usize,
    /// Seconds of the take-off recorded for the QP cases (`None`: the scenario's 30 s).
    pub qp_seconds: Option<f64>,
    /// Passes over the take-off's QPs of each QP case (each sample's time is its median over
    /// the passes).
    pub qp_passes: usize,
}

impl Default for BenchOptions {
    /// The full measurement: about 20 s on the development machine.
    fn default() -> Self {
        BenchOptions {
            batches: 2000,
            batch_time: Duration::from_micros(20),
            case_budget: Duration::from_secs(2),
            reference_calls: 60,
            record_seconds: 10.0,
            window: crate::DEFAULT_WINDOW,
            takeoff_seconds: 3.0,
            scenario_runs: 3,
            scenario_duration: None,
            rounds: 10,
            qp_seconds: None,
            qp_passes: 5,
        }
    }
}

impl BenchOptions {
    /// A smoke run: every case, tiny counts, a fraction of a second of flight (numbers are
    /// only indicative).
    pub fn quick() -> Self {
        BenchOptions {
            batches: 5,
            batch_time: Duration::from_micros(2),
            case_budget: Duration::from_millis(50),
            reference_calls: 3,
            record_seconds: 0.2,
            window: crate::DEFAULT_WINDOW,
            takeoff_seconds: 0.2,
            scenario_runs: 1,
            scenario_duration: Some(0.05),
            rounds: 2,
            qp_seconds: Some(0.3),
            qp_passes: 1,
        }
    }

    fn fast_plan(&self) -> Plan {
        Plan {
            batches: self.batches,
            batch_time: self.batch_time,
            budget: self.case_budget,
        }
    }

    fn reference_plan(&self) -> Plan {
        // A reference call takes milliseconds: one call per batch.
        Plan {
            batches: self.reference_calls,
            batch_time: Duration::ZERO,
            budget: self.case_budget.max(Duration::from_secs(1)),
        }
    }
}

/// Run every case of [`CASES`] and assemble the report.
///
/// Errors only when a controller cannot be built or a flight cannot start; a recorded flight
/// that diverges is kept up to the divergence (the report gives each recording's length and
/// each `paper_scenario` flight's end).
pub fn run_report(options: &BenchOptions) -> Result<BenchReport, BenchError> {
    let f = Fixtures::record(
        options.record_seconds,
        options.takeoff_seconds,
        options.window,
    )?;
    let fast = options.fast_plan();
    let slow = options.reference_plan();
    let mut cases = Vec::with_capacity(CASES.len());
    let window = |(a, b): (usize, usize)| format!("samples {a}..{b}");

    let mut step = f.generated_step();
    let paper_count = step.count_constraints();
    let mut translation = f.translation_law();
    let mut rotation = f.rotation_law();
    let mut inactive_case = f.constrained_inactive();
    let inactive = inactive_case.count_constraints();
    let mut active_case = f.constrained_active();
    let active = active_case.count_constraints();
    let mut reference_case = f.reference_step()?;
    let reference = reference_case.count_constraints();
    let mut reference_active_case = f.reference_constrained()?;
    let reference_active = reference_active_case.count_constraints();
    let mut bare = f.bare_kernel();

    // Side by side: every case's batches spread over the same rounds (timing::time_interleaved).
    let mut timed: Vec<(&mut dyn crate::timing::Case, Plan)> = vec![
        (&mut step, fast),
        (&mut translation, fast),
        (&mut rotation, fast),
        (&mut inactive_case, fast),
        (&mut active_case, fast),
        (&mut reference_case, slow),
        (&mut reference_active_case, slow),
        (&mut bare, fast),
    ];
    let mut timings = time_interleaved(&mut timed, options.rounds).into_iter();
    let mut next = || timings.next().unwrap_or_else(|| summarize(Vec::new(), 0));
    cases.push(CaseResult::new(
        "generated_step",
        next(),
        format!("paper spec, paper flight {}", window(f.steady)),
    ));
    cases.push(CaseResult::new(
        "generated_translation_mpc",
        next(),
        format!(
            "H_p {}, H_u {}, same inputs",
            crate::generated::paper::TRANSLATION_HP,
            crate::generated::paper::TRANSLATION_HU
        ),
    ));
    cases.push(CaseResult::new(
        "generated_rotation_mpc",
        next(),
        format!(
            "H_p {}, H_u {}, same inputs",
            crate::generated::paper::ROTATION_HP,
            crate::generated::paper::ROTATION_HU
        ),
    ));
    cases.push(CaseResult::new(
        "generated_step_constrained_inactive",
        next(),
        format!(
            "paper flight {}: {}",
            window(f.inactive),
            describe(&inactive)
        ),
    ));
    cases.push(CaseResult::new(
        "generated_step_constrained_active",
        next(),
        format!("take-off {}: {}", window(f.active), describe(&active)),
    ));
    cases.push(CaseResult::new(
        "reference_step",
        next(),
        format!("Clarabel, same samples: {}", describe(&reference)),
    ));
    cases.push(CaseResult::new(
        "reference_step_constrained",
        next(),
        format!("Clarabel, same samples: {}", describe(&reference_active)),
    ));
    cases.push(CaseResult::new(
        "bare_kernel",
        next(),
        format!(
            "3×{} + 3×{} preview MACs + state/input terms",
            crate::bare::HP_T,
            crate::bare::HP_R
        ),
    ));
    let qp_flight = crate::qp_replay::record_takeoff(options.qp_seconds)?;
    let mut qp_warm = QpReplay::new(&qp_flight, false);
    let mut qp_cold = QpReplay::new(&qp_flight, true);
    let (warm_pass, cold_pass) = (qp_warm.pass(), qp_cold.pass());
    // The bare kernel again, in the gaps between each replay's passes: the QP ratios' divisor.
    let visits = options.qp_passes.max(1) + 1;
    let mut beside = Beside::new(&mut bare, &fast, visits);
    let warm_timing = qp_warm.time_samples(options.qp_passes, || beside.visit());
    let warm_bare = beside.timing();
    let mut beside = Beside::new(&mut bare, &fast, visits);
    let cold_timing = qp_cold.time_samples(options.qp_passes, || beside.visit());
    let cold_bare = beside.timing();
    cases.push(CaseResult::new(
        "qp_take_off_warm",
        warm_timing,
        format!(
            "translation QPs, 3 axes a sample, warm: {}",
            describe_qp(&warm_pass)
        ),
    ));
    cases.push(CaseResult::new(
        "qp_take_off_cold",
        cold_timing,
        format!(
            "the same, reset before each sample: {}",
            describe_qp(&cold_pass)
        ),
    ));
    cases.push(CaseResult::new(
        "plant_rk4_step",
        time_case(&mut f.plant()?, &fast),
        "truth plant, RK4, dt = 1 ms, recorded rotor commands".to_string(),
    ));

    let mut flights = Vec::new();
    let mut failure = None;
    let timing = time_runs(options.scenario_runs, || {
        match fly_four(options.scenario_duration) {
            Ok(flown) => flights = flown,
            Err(e) => failure = Some(e),
        }
    });
    if let Some(e) = failure {
        return Err(e);
    }
    let seconds = options
        .scenario_duration
        .unwrap_or(quadctl_spec::Scenario::paper().duration);
    cases.push(CaseResult::new(
        "paper_scenario",
        timing,
        format!("4 controllers × {seconds} s, wall time per run"),
    ));

    Ok(BenchReport::new(
        cases,
        Bytes::measure_on(&f),
        QpPasses {
            warm: warm_pass,
            cold: cold_pass,
            warm_bare_ns: warm_bare.median_ns,
            cold_bare_ns: cold_bare.median_ns,
        },
        Constraints {
            paper: paper_count,
            inactive,
            active,
            reference,
            reference_active,
        },
        flights,
        vec![
            ("paper/paper".to_string(), f.paper.len()),
            (
                "paper/paper-constrained".to_string(),
                f.paper_constrained.len(),
            ),
            ("takeoff/paper-constrained".to_string(), f.takeoff.len()),
            (
                "takeoff/paper-constrained (QP cases)".to_string(),
                qp_flight.len(),
            ),
        ],
        Machine::current(),
    ))
}

fn describe_qp(p: &QpPass) -> String {
    format!(
        "{} samples, {} solved, {:.1} active/sample (max {}), {:.1} iterations/sample (p99 {}, max {}), {} fallbacks, max |Δu − flown| {:.1e}",
        p.samples,
        p.solved,
        p.active_total as f64 / p.samples.max(1) as f64,
        p.active_max,
        p.iterations_total as f64 / p.samples.max(1) as f64,
        p.iterations_p99,
        p.iterations_max,
        p.fallbacks,
        p.max_deviation
    )
}

fn describe(c: &ConstraintCount) -> String {
    format!(
        "{}/{} steps with active bounds, {:.1} active/step (max {}), {} fallbacks",
        c.active_steps,
        c.steps,
        c.mean_active(),
        c.active_max,
        c.fallback_steps
    )
}
