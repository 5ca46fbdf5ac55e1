//! [`Fixtures`]: the recorded flights and the cases built on them, shared by
//! [`run_report`](crate::run_report) and the criterion benches.
//!
//! - `paper`: the paper scenario (on the orbit, 7 kg truth against the 5 kg model, Dryden
//!   wind) flown by the generated paper controller; its last `window` samples (the steady
//!   state) are `generated_step`, both laws alone, `reference_step` and `bare_kernel`; all
//!   its rotor commands drive `plant_rk4_step`;
//! - `paper_constrained`: the same scenario flown by the generated constrained controller;
//!   its longest stretch with no active bound is `generated_step_constrained_inactive`;
//! - `takeoff`: the take-off scenario (from rest at the origin, 5.4 m off the orbit) flown by
//!   the generated constrained controller; its longest stretch with active bounds is
//!   `generated_step_constrained_active` and `reference_step_constrained`.
//!
//! No window holds sample 0, the set-up step of a flight ([`FIRST_SAMPLE`]). Every replayed
//! window holds at most `window` samples ([`DEFAULT_WINDOW`]: 100 samples of
//! ≈ 4 KB of preview and command each stay in a 2 MB L2 cache). A controller computes its
//! preview just before the step, so it is in cache; a replay of thousands of samples would
//! time memory bandwidth instead (measured: the bare kernel 99 ns with 100 samples, 167 ns
//! with 1000).

use std::hint::black_box;

use quadctl_reference::ReferenceController;
use quadctl_runtime::{ObserverKind, SolveStatus};
use quadctl_sim::{run, Plant, PlantInput, PlantState, RunOptions};
use quadctl_spec::{Scenario, Spec};

use crate::bare::{bare_inputs, BareKernel};
use crate::flight::{active_constraints, record, Recording};
use crate::generated::{paper, paper_constrained};
use crate::replay::{law_inputs, law_previews, longest_run, LawInput, LawReplay, StepReplay};
use crate::report::Flight;
use crate::timing::Case;
use crate::BenchError;

/// The recorded flights and the sample windows of the constrained cases.
#[derive(Debug, Clone, PartialEq)]
pub struct Fixtures {
    /// The paper scenario flown by the generated paper controller.
    pub paper: Recording,
    /// The paper scenario flown by the generated constrained controller.
    pub paper_constrained: Recording,
    /// The take-off scenario flown by the generated constrained controller.
    pub takeoff: Recording,
    /// Samples `start..end` of `paper`: its last `window` samples (none before
    /// [`FIRST_SAMPLE`]).
    pub steady: (usize, usize),
    /// Samples `start..end` of `paper_constrained` with no active bound (the first `window`
    /// of the longest such run from [`FIRST_SAMPLE`] on).
    pub inactive: (usize, usize),
    /// Samples `start..end` of `takeoff` with active bounds at every step (the first
    /// `window` of the longest such run from [`FIRST_SAMPLE`] on).
    pub active: (usize, usize),
}

/// Samples per replayed window (see the module docs).
pub const DEFAULT_WINDOW: usize = 100;

/// The first sample a window may hold. Sample 0 is a flight's set-up step, not steady
/// flight: on its first QP step each workspace classifies the constant data it is handed
/// (the Hessian formed from `J`, its constraint rows), once per flight. A window holding
/// sample 0 is replayed from a fresh controller at every rewind (a snapshot before sample 0
/// is the reset controller), so it would time that set-up once per pass.
pub const FIRST_SAMPLE: usize = 1;

impl Fixtures {
    /// Fly and record: `paper_seconds` of the paper scenario (twice), `takeoff_seconds` of
    /// the take-off; replay windows of at most `window` samples. A flight that diverges is
    /// kept up to the divergence; one that records no sample is an error.
    pub fn record(
        paper_seconds: f64,
        takeoff_seconds: f64,
        window: usize,
    ) -> Result<Self, BenchError> {
        let window = window.max(2);
        let orbit = Scenario::paper();
        let paper = non_empty(
            "paper scenario / paper",
            record(&mut paper::controller(), &orbit, Some(paper_seconds))?,
        )?;
        let paper_constrained = non_empty(
            "paper scenario / paper-constrained",
            record(
                &mut paper_constrained::controller(),
                &orbit,
                Some(paper_seconds),
            )?,
        )?;
        let takeoff = non_empty(
            "take-off scenario / paper-constrained",
            record(
                &mut paper_constrained::controller(),
                &Scenario::takeoff(),
                Some(takeoff_seconds),
            )?,
        )?;
        let unconstrained = |i: usize| {
            let c = &paper_constrained.samples[i].command;
            c.translation.status == SolveStatus::Unconstrained
                && c.rotation.status == SolveStatus::Unconstrained
        };
        let first = |(a, b): (usize, usize)| (a, b.min(a + window));
        // No window holds sample 0, the set-up step (see `FIRST_SAMPLE`).
        let inactive = first(
            longest_run(&paper_constrained, |i| {
                i >= FIRST_SAMPLE && unconstrained(i)
            })
            .unwrap_or((
                FIRST_SAMPLE.min(paper_constrained.len()),
                paper_constrained.len(),
            )),
        );
        let active = first(
            longest_run(&takeoff, |i| {
                i >= FIRST_SAMPLE && active_constraints(&takeoff.samples[i].command) > 0
            })
            .unwrap_or((FIRST_SAMPLE.min(takeoff.len()), takeoff.len())),
        );
        let steady = (
            paper
                .len()
                .saturating_sub(window)
                .max(FIRST_SAMPLE)
                .min(paper.len()),
            paper.len(),
        );
        Ok(Fixtures {
            steady,
            paper,
            paper_constrained,
            takeoff,
            inactive,
            active,
        })
    }

    /// The MPC inputs of the steady window of the paper flight.
    fn steady_law_inputs(&self) -> (Vec<LawInput>, Vec<LawInput>) {
        let (a, b) = self.steady;
        let (mut t, mut r) = law_inputs(&self.paper);
        t.truncate(b);
        r.truncate(b);
        (t.split_off(a.min(t.len())), r.split_off(a.min(r.len())))
    }

    /// `generated_step`: the paper controller over the steady window of the paper flight.
    pub fn generated_step(&self) -> StepReplay<'_, paper::Controller> {
        let (a, b) = self.steady;
        StepReplay::with_snapshot(paper::controller(), &self.paper, a, b)
    }

    /// `generated_translation_mpc`: the paper's translational law alone.
    pub fn translation_law(&self) -> LawReplay<'_, paper::TranslationMpc> {
        let (t, _) = self.steady_law_inputs();
        LawReplay::new(paper::TranslationMpc::new(), &self.paper, t)
    }

    /// `generated_rotation_mpc`: the paper's rotational law alone.
    pub fn rotation_law(&self) -> LawReplay<'_, paper::RotationMpc> {
        let (_, r) = self.steady_law_inputs();
        LawReplay::new(paper::RotationMpc::new(), &self.paper, r)
    }

    /// `generated_step_constrained_inactive`.
    pub fn constrained_inactive(&self) -> StepReplay<'_, paper_constrained::Controller> {
        let (a, b) = self.inactive;
        StepReplay::with_snapshot(
            paper_constrained::controller(),
            &self.paper_constrained,
            a,
            b,
        )
    }

    /// `generated_step_constrained_active`.
    pub fn constrained_active(&self) -> StepReplay<'_, paper_constrained::Controller> {
        let (a, b) = self.active;
        StepReplay::with_snapshot(paper_constrained::controller(), &self.takeoff, a, b)
    }

    /// `reference_step`: the Clarabel reference of the paper spec over the paper flight.
    pub fn reference_step(&self) -> Result<StepReplay<'_, ReferenceController>, BenchError> {
        let reference = quadctl_reference::reference_controller(&Spec::paper())?;
        let (a, b) = self.steady;
        Ok(StepReplay::new(reference, &self.paper, a, b))
    }

    /// `reference_step_constrained`: the reference of the constrained spec over the samples
    /// of `generated_step_constrained_active`.
    pub fn reference_constrained(&self) -> Result<StepReplay<'_, ReferenceController>, BenchError> {
        let reference = quadctl_reference::reference_controller(&Spec::paper_constrained())?;
        let (a, b) = self.active;
        Ok(StepReplay::new(reference, &self.takeoff, a, b))
    }

    /// `bare_kernel`, on the paper flight's inputs.
    pub fn bare_kernel(&self) -> BareKernel {
        let (t, r) = self.steady_law_inputs();
        BareKernel::new(
            bare_inputs(&self.paper, &t, &r),
            law_previews(&self.paper, &t),
        )
    }

    /// `plant_rk4_step`: the paper scenario's truth plant with the paper flight's commands.
    pub fn plant(&self) -> Result<PlantCase, BenchError> {
        PlantCase::new(&Scenario::paper(), &self.paper)
    }
}

/// An empty recording cannot be replayed (the flight diverged at its first sample).
fn non_empty(what: &str, r: Recording) -> Result<Recording, BenchError> {
    if r.is_empty() {
        Err(BenchError::Recording(format!(
            "the {what} flight recorded no sample"
        )))
    } else {
        Ok(r)
    }
}

/// `paper_scenario`: the paper scenario flown by the generated paper controller with each of
/// the four observers (MPC, SMDO, STSMDO, ASTSMDO), `duration` seconds each (`None`: 100 s).
pub fn fly_four(duration: Option<f64>) -> Result<Vec<Flight>, BenchError> {
    let scenario = Scenario::paper();
    let options = RunOptions {
        duration,
        ..RunOptions::default()
    };
    let mut flights = Vec::with_capacity(4);
    for kind in [
        ObserverKind::None,
        ObserverKind::Smdo,
        ObserverKind::Stsmdo,
        ObserverKind::Astsmdo,
    ] {
        let mut controller = paper::controller();
        controller.set_observer(kind);
        let result = run(&mut controller, &scenario, &options)?;
        flights.push(Flight {
            observer: format!("{kind:?}"),
            diverged: result.diverged,
            t_end: result.metrics.t_end,
        });
    }
    Ok(flights)
}

/// RK4 steps of the truth plant, one per recorded rotor command (held by the plant's
/// clamp), with a light steady wind so the drag terms are exercised. Rewinding restarts
/// from the recording's first measured state.
pub struct PlantCase {
    plant: Plant,
    start: PlantState,
    x: PlantState,
    inputs: Vec<PlantInput>,
    dt: f64,
}

impl PlantCase {
    /// The plant of `scenario` driven by the commands of `recording`.
    pub fn new(scenario: &Scenario, recording: &Recording) -> Result<Self, BenchError> {
        let plant = Plant::<4>::from_scenario(scenario)?;
        let m = recording
            .samples
            .first()
            .map(|s| s.measurement)
            .unwrap_or_default();
        let start = PlantState {
            p: m.p,
            v: m.v,
            eta: m.eta,
            omega: m.omega,
            w: [plant.hover_speed(); 4],
        };
        let inputs = recording
            .samples
            .iter()
            .map(|s| PlantInput {
                w_cmd: plant.clamp_commands(&s.command.w_cmd),
                wind: [1.0, -0.5, 0.2],
                efficiency: [1.0; 4],
            })
            .collect();
        Ok(PlantCase {
            plant,
            start,
            x: start,
            inputs,
            dt: scenario.dt,
        })
    }
}

impl Case for PlantCase {
    fn rewind(&mut self) {
        self.x = self.start;
    }
    fn pass_len(&self) -> usize {
        self.inputs.len().max(1)
    }
    fn call(&mut self, i: usize) {
        if let Some(input) = self.inputs.get(i) {
            self.plant
                .step(black_box(&mut self.x), black_box(input), black_box(self.dt));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_window_holds_the_set_up_step() {
        // Short flights: the paper window reaches back to the start of its flight and the
        // take-off is constrained from its first sample.
        let f = Fixtures::record(0.5, 0.5, DEFAULT_WINDOW).unwrap();
        for (name, (a, b), len) in [
            ("steady", f.steady, f.paper.len()),
            ("inactive", f.inactive, f.paper_constrained.len()),
            ("active", f.active, f.takeoff.len()),
        ] {
            assert!(
                a >= FIRST_SAMPLE && a < b && b <= len,
                "{name}: {a}..{b} of {len}"
            );
        }
        assert!(f.paper.len() <= DEFAULT_WINDOW && f.steady.0 == FIRST_SAMPLE);
        assert!(active_constraints(&f.takeoff.samples[0].command) > 0);
        assert_eq!(f.active.0, FIRST_SAMPLE);
    }
}
