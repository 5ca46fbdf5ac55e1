//! [`BenchReport`]: the measured cases, the ratios the targets are stated in, constant
//! bytes, constraint counts and the machine; as a table or as JSON.

use serde_json::{json, Value};

use crate::generated::{paper, paper_constrained};
use crate::qp_replay::QpPass;
use crate::replay::ConstraintCount;
use crate::stack::step_stack;
use crate::timing::Timing;
use crate::{Fixtures, Machine};

/// One measured case.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseResult {
    /// Case name (one of [`crate::CASES`]).
    pub name: String,
    /// Per-call times.
    pub timing: Timing,
    /// What was measured, in words (inputs, sizes, constraint counts).
    pub note: String,
}

impl CaseResult {
    /// A named result.
    pub fn new(name: &str, timing: Timing, note: String) -> Self {
        CaseResult {
            name: name.to_string(),
            timing,
            note,
        }
    }
}

/// The ratios of medians the performance targets are stated in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ratios {
    /// `reference_step` / `generated_step`.
    pub reference_over_generated: f64,
    /// `reference_step_constrained` / `generated_step_constrained_active`.
    pub reference_over_generated_constrained: f64,
    /// `generated_step` / `bare_kernel`.
    pub generated_over_bare: f64,
}

/// Sizes of the generated controllers.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Bytes {
    /// Constant data of the paper controller (`paper::CONST_BYTES`).
    pub paper_const: usize,
    /// … of its translational MPC.
    pub paper_translation_const: usize,
    /// … of its rotational MPC.
    pub paper_rotation_const: usize,
    /// Constant data of the constrained paper controller.
    pub constrained_const: usize,
    /// … of its translational MPC.
    pub constrained_translation_const: usize,
    /// … of its rotational MPC.
    pub constrained_rotation_const: usize,
    /// `size_of` the paper controller's state (`paper::Controller`, held by value).
    pub paper_state: usize,
    /// `size_of` the constrained controller's state (with the QP workspaces).
    pub constrained_state: usize,
    /// `size_of` one `Command` (returned by value from every step).
    pub command: usize,
    /// Stack high-water mark of one step of the paper controller, measured by painting
    /// ([`crate::stack`]) over the recorded paper flight; `None`: not measured.
    pub paper_step_stack: Option<usize>,
    /// … of the constrained controller, over its recorded paper flight and the take-off
    /// (where bounds are active, so the QP path runs).
    pub constrained_step_stack: Option<usize>,
}

impl Bytes {
    /// The sizes of the controllers compiled into this crate, without the step stacks
    /// (they need recorded flights: [`Bytes::measure_on`]).
    pub fn measure() -> Self {
        Bytes {
            paper_const: paper::CONST_BYTES,
            paper_translation_const: paper::TRANSLATION_CONST_BYTES,
            paper_rotation_const: paper::ROTATION_CONST_BYTES,
            constrained_const: paper_constrained::CONST_BYTES,
            constrained_translation_const: paper_constrained::TRANSLATION_CONST_BYTES,
            constrained_rotation_const: paper_constrained::ROTATION_CONST_BYTES,
            paper_state: std::mem::size_of::<paper::Controller>(),
            constrained_state: std::mem::size_of::<paper_constrained::Controller>(),
            command: std::mem::size_of::<quadctl_runtime::Command>(),
            paper_step_stack: None,
            constrained_step_stack: None,
        }
    }

    /// The sizes and the step stacks, measured by painting over every sample of the
    /// recorded flights of `fixtures` (a superset of the timed windows): the paper
    /// controller over `paper`; the constrained one over `paper_constrained` and `takeoff`.
    /// The controllers are boxed, so their state is not counted as stack.
    pub fn measure_on(fixtures: &Fixtures) -> Self {
        let mut paper = Box::new(paper::controller());
        let mut constrained = Box::new(paper_constrained::controller());
        Bytes {
            paper_step_stack: step_stack(&mut *paper, &[&fixtures.paper]),
            constrained_step_stack: step_stack(
                &mut *constrained,
                &[&fixtures.paper_constrained, &fixtures.takeoff],
            ),
            ..Bytes::measure()
        }
    }
}

/// Active-constraint counts of the constrained cases (from the `SolveStatus` of an untimed
/// replay of exactly the timed samples).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Constraints {
    /// `generated_step` (unconstrained: fallbacks only).
    pub paper: ConstraintCount,
    /// `generated_step_constrained_inactive`.
    pub inactive: ConstraintCount,
    /// `generated_step_constrained_active`.
    pub active: ConstraintCount,
    /// `reference_step` (unconstrained: solver failures show as fallbacks).
    pub reference: ConstraintCount,
    /// `reference_step_constrained`.
    pub reference_active: ConstraintCount,
}

/// What the untimed passes of the QP cases found.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct QpPasses {
    /// `qp_take_off_warm`.
    pub warm: QpPass,
    /// `qp_take_off_cold`.
    pub cold: QpPass,
    /// The bare kernel's median, ns, timed between the warm replay's passes (the warm ratio's
    /// divisor: the two measured side by side).
    pub warm_bare_ns: f64,
    /// The same between the cold replay's passes.
    pub cold_bare_ns: f64,
}

/// One flight of `paper_scenario`.
#[derive(Debug, Clone, PartialEq)]
pub struct Flight {
    /// Observer kind of the paper controller.
    pub observer: String,
    /// The flight stopped early.
    pub diverged: bool,
    /// Simulated time flown, s.
    pub t_end: f64,
}

/// One of the performance targets, checked against the report.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// What is claimed.
    pub claim: &'static str,
    /// The measured value.
    pub value: f64,
    /// The bound.
    pub bound: f64,
    /// `true` for "value ≤ bound", `false` for "value ≥ bound".
    pub at_most: bool,
}

impl Target {
    /// Whether the measurement meets the target (a NaN never does).
    pub fn met(&self) -> bool {
        if self.at_most {
            self.value <= self.bound
        } else {
            self.value >= self.bound
        }
    }
}

/// Everything one `run_report` measured.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchReport {
    /// The cases, in [`crate::CASES`] order.
    pub cases: Vec<CaseResult>,
    /// Ratios of medians.
    pub ratios: Ratios,
    /// Sizes of the generated controllers.
    pub bytes: Bytes,
    /// Active constraints of the constrained cases.
    pub constraints: Constraints,
    /// What the QP cases' solves did.
    pub qp: QpPasses,
    /// The flights of the last `paper_scenario` run.
    pub flights: Vec<Flight>,
    /// Samples of each recorded flight (scenario/controller, samples).
    pub recordings: Vec<(String, usize)>,
    /// Where it ran.
    pub machine: Machine,
}

impl BenchReport {
    /// Assemble a report; the ratios are computed from the cases' medians.
    pub fn new(
        cases: Vec<CaseResult>,
        bytes: Bytes,
        qp: QpPasses,
        constraints: Constraints,
        flights: Vec<Flight>,
        recordings: Vec<(String, usize)>,
        machine: Machine,
    ) -> Self {
        let median = |name: &str| {
            cases
                .iter()
                .find(|c| c.name == name)
                .map_or(f64::NAN, |c| c.timing.median_ns)
        };
        let ratios = Ratios {
            reference_over_generated: median("reference_step") / median("generated_step"),
            reference_over_generated_constrained: median("reference_step_constrained")
                / median("generated_step_constrained_active"),
            generated_over_bare: median("generated_step") / median("bare_kernel"),
        };
        BenchReport {
            cases,
            ratios,
            bytes,
            constraints,
            qp,
            flights,
            recordings,
            machine,
        }
    }

    /// The case named `name`.
    pub fn case(&self, name: &str) -> Option<&CaseResult> {
        self.cases.iter().find(|c| c.name == name)
    }

    fn median(&self, name: &str) -> f64 {
        self.case(name).map_or(f64::NAN, |c| c.timing.median_ns)
    }

    fn p99(&self, name: &str) -> f64 {
        self.case(name).map_or(f64::NAN, |c| c.timing.p99_ns)
    }

    /// `qp_take_off_warm`'s median over the bare kernel's, timed between its passes.
    pub fn qp_warm_over_bare(&self) -> f64 {
        self.median("qp_take_off_warm") / self.qp.warm_bare_ns
    }

    /// `qp_take_off_cold`'s median over the bare kernel's, timed between its passes.
    pub fn qp_cold_over_bare(&self) -> f64 {
        self.median("qp_take_off_cold") / self.qp.cold_bare_ns
    }

    /// `qp_take_off_warm`'s p99 over its median.
    pub fn qp_warm_p99_over_median(&self) -> f64 {
        self.p99("qp_take_off_warm") / self.median("qp_take_off_warm")
    }

    /// The performance targets against this report (medians unless the claim says otherwise).
    pub fn targets(&self) -> Vec<Target> {
        vec![
            Target {
                claim: "generated full step ≤ 1 µs (ns)",
                value: self.median("generated_step"),
                bound: 1000.0,
                at_most: true,
            },
            Target {
                claim: "reference / generated ≥ 1000",
                value: self.ratios.reference_over_generated,
                bound: 1000.0,
                at_most: false,
            },
            Target {
                claim: "generated / bare kernel ≤ 3",
                value: self.ratios.generated_over_bare,
                bound: 3.0,
                at_most: true,
            },
            Target {
                claim: "constrained step, active ≤ 20 µs (ns)",
                value: self.median("generated_step_constrained_active"),
                bound: 20_000.0,
                at_most: true,
            },
            Target {
                claim: "constrained step, active ≤ 8 µs (ns)",
                value: self.median("generated_step_constrained_active"),
                bound: 8_000.0,
                at_most: true,
            },
            Target {
                claim: "QP take-off warm / bare kernel ≤ 30",
                value: self.qp_warm_over_bare(),
                bound: 30.0,
                at_most: true,
            },
            Target {
                claim: "QP take-off warm, p99 / median ≤ 2.0",
                value: self.qp_warm_p99_over_median(),
                bound: 2.0,
                at_most: true,
            },
            Target {
                claim: "QP take-off cold / bare kernel ≤ 400",
                value: self.qp_cold_over_bare(),
                bound: 400.0,
                at_most: true,
            },
            Target {
                claim: "QP take-off cold ≤ 75 µs (ns)",
                value: self.median("qp_take_off_cold"),
                bound: 75_000.0,
                at_most: true,
            },
            Target {
                claim: "reference / generated, constrained ≥ 100",
                value: self.ratios.reference_over_generated_constrained,
                bound: 100.0,
                at_most: false,
            },
            Target {
                claim: "constant data, paper ≤ 16 KB (bytes)",
                value: self.bytes.paper_const as f64,
                bound: 16_384.0,
                at_most: true,
            },
            Target {
                claim: "plant ≥ 1 M RK4 steps/s (steps/s)",
                value: 1e9 / self.median("plant_rk4_step"),
                bound: 1e6,
                at_most: false,
            },
            Target {
                claim: "paper scenario, 4 controllers ≤ 1 s (s)",
                value: self.median("paper_scenario") * 1e-9,
                bound: 1.0,
                at_most: true,
            },
        ]
    }

    /// A plain-text table: cases, ratios, targets, bytes, constraints, machine.
    pub fn to_table(&self) -> String {
        use std::fmt::Write as _;
        let mut out = String::new();
        let _ = writeln!(out, "machine: {}", self.machine);
        let _ = writeln!(
            out,
            "\n{:<38} {:>12} {:>12} {:>12} {:>7}  what",
            "case", "median ns", "p99 ns", "mean ns", "calls/b"
        );
        for c in &self.cases {
            let _ = writeln!(
                out,
                "{:<38} {:>12} {:>12} {:>12} {:>7}  {}",
                c.name,
                format_ns(c.timing.median_ns),
                format_ns(c.timing.p99_ns),
                format_ns(c.timing.mean_ns),
                c.timing.calls_per_batch,
                c.note
            );
        }
        let r = &self.ratios;
        let _ = writeln!(out, "\nratios of medians");
        let _ = writeln!(
            out,
            "  reference / generated                 {:>10.1}",
            r.reference_over_generated
        );
        let _ = writeln!(
            out,
            "  reference / generated (constrained)   {:>10.1}",
            r.reference_over_generated_constrained
        );
        let _ = writeln!(
            out,
            "  generated / bare kernel               {:>10.2}",
            r.generated_over_bare
        );
        let _ = writeln!(
            out,
            "  QP take-off warm / bare kernel        {:>10.2}",
            self.qp_warm_over_bare()
        );
        let _ = writeln!(
            out,
            "  QP take-off warm, p99 / median        {:>10.2}",
            self.qp_warm_p99_over_median()
        );
        let _ = writeln!(out, "\nperformance targets");
        for t in self.targets() {
            let _ = writeln!(
                out,
                "  {:<44} {:>12} {} {:<10} {}",
                t.claim,
                format_value(t.value),
                if t.at_most { "≤" } else { "≥" },
                format_value(t.bound),
                if t.met() { "met" } else { "MISSED" }
            );
        }
        let b = &self.bytes;
        let _ = writeln!(out, "\nbytes");
        let _ = writeln!(
            out,
            "  constants, paper: {} (translation {}, rotation {})",
            b.paper_const, b.paper_translation_const, b.paper_rotation_const
        );
        let _ = writeln!(
            out,
            "  constants, paper-constrained: {} (translation {}, rotation {})",
            b.constrained_const, b.constrained_translation_const, b.constrained_rotation_const
        );
        let _ = writeln!(
            out,
            "  controller state (size_of): paper {}, paper-constrained {}; Command {}",
            b.paper_state, b.constrained_state, b.command
        );
        let stack = |x: Option<usize>| x.map_or("n/a".to_string(), |n| format!("{n} B"));
        let _ = writeln!(
            out,
            "  stack per step (measured, painting): paper {}, paper-constrained {}",
            stack(b.paper_step_stack),
            stack(b.constrained_step_stack)
        );
        let _ = write!(out, "\nflights of paper_scenario:");
        for f in &self.flights {
            let _ = write!(
                out,
                " {} {:.2} s{};",
                f.observer,
                f.t_end,
                if f.diverged { " DIVERGED" } else { "" }
            );
        }
        let _ = write!(out, "\nrecordings:");
        for (name, n) in &self.recordings {
            let _ = write!(out, " {name} {n} samples;");
        }
        out.push('\n');
        out
    }

    /// `{"cases": [{"name", "median_ns", "p99_ns"}], "ratios": {..}}` plus the extra keys
    /// `machine`, `bytes`, `constraints`, `flights`, `targets`.
    pub fn to_json(&self) -> Value {
        let cases: Vec<Value> = self
            .cases
            .iter()
            .map(|c| {
                json!({
                    "name": c.name,
                    "median_ns": number(c.timing.median_ns),
                    "p99_ns": number(c.timing.p99_ns),
                })
            })
            .collect();
        let r = &self.ratios;
        let b = &self.bytes;
        let count = |c: &ConstraintCount| {
            json!({
                "steps": c.steps,
                "active_steps": c.active_steps,
                "mean_active": number(c.mean_active()),
                "max_active": c.active_max,
                "fallback_steps": c.fallback_steps,
            })
        };
        json!({
            "cases": cases,
            "ratios": {
                "reference_over_generated": number(r.reference_over_generated),
                "reference_over_generated_constrained": number(r.reference_over_generated_constrained),
                "generated_over_bare": number(r.generated_over_bare),
            },
            "machine": {
                "cpu": self.machine.cpu,
                "logical_cpus": self.machine.logical_cpus,
                "available_parallelism": self.machine.available_parallelism,
                "target": self.machine.target,
                "profile": self.machine.profile,
                "sqrt": self.machine.sqrt,
            },
            "bytes": {
                "paper_const": b.paper_const,
                "paper_translation_const": b.paper_translation_const,
                "paper_rotation_const": b.paper_rotation_const,
                "constrained_const": b.constrained_const,
                "constrained_translation_const": b.constrained_translation_const,
                "constrained_rotation_const": b.constrained_rotation_const,
                "paper_state": b.paper_state,
                "constrained_state": b.constrained_state,
                "command": b.command,
                "paper_step_stack": b.paper_step_stack,
                "constrained_step_stack": b.constrained_step_stack,
            },
            "constraints": {
                "generated_step": count(&self.constraints.paper),
                "reference_step": count(&self.constraints.reference),
                "generated_step_constrained_inactive": count(&self.constraints.inactive),
                "generated_step_constrained_active": count(&self.constraints.active),
                "reference_step_constrained": count(&self.constraints.reference_active),
            },
            "qp": {
                "warm_over_bare": number(self.qp_warm_over_bare()),
                "cold_over_bare": number(self.qp_cold_over_bare()),
                "warm_bare_ns": number(self.qp.warm_bare_ns),
                "cold_bare_ns": number(self.qp.cold_bare_ns),
                "warm_p99_over_median": number(self.qp_warm_p99_over_median()),
                "warm": qp_pass(&self.qp.warm),
                "cold": qp_pass(&self.qp.cold),
            },
            "flights": self.flights.iter().map(|f| json!({
                "observer": f.observer, "diverged": f.diverged, "t_end": number(f.t_end),
            })).collect::<Vec<_>>(),
            "targets": self.targets().iter().map(|t| json!({
                "claim": t.claim, "value": number(t.value), "bound": t.bound, "met": t.met(),
            })).collect::<Vec<_>>(),
        })
    }
}

fn qp_pass(p: &QpPass) -> Value {
    json!({
        "samples": p.samples,
        "solved": p.solved,
        "active_total": p.active_total,
        "active_max": p.active_max,
        "iterations_total": p.iterations_total,
        "iterations_max": p.iterations_max,
        "iterations_p99": p.iterations_p99,
        "fallbacks": p.fallbacks,
        "max_deviation": number(p.max_deviation),
    })
}

/// A JSON number, or `null` for NaN and infinities (JSON has neither).
fn number(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

fn format_ns(ns: f64) -> String {
    if !ns.is_finite() {
        "n/a".to_string()
    } else if ns >= 1e6 {
        format!("{:.0}", ns)
    } else {
        format!("{:.1}", ns)
    }
}

fn format_value(x: f64) -> String {
    if !x.is_finite() {
        "n/a".to_string()
    } else if x.abs() >= 1e5 {
        format!("{x:.3e}")
    } else {
        format!("{x:.2}")
    }
}
