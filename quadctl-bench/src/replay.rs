//! Timed cases that replay a recorded flight: a whole controller step, or one MPC law.

use std::hint::black_box;

use quadctl_runtime::{Controller, MpcLaw, Preview};

use crate::flight::{active_constraints, Recording};
use crate::slab::Slab;
use crate::timing::Case;

/// A controller stepped through samples `start..end` of a recording.
///
/// The timed samples see the controller state of the flight: rewinding either restores a
/// snapshot taken at `start` ([`StepReplay::with_snapshot`]) or resets the controller and
/// steps it (untimed) through samples `0..start` ([`StepReplay::new`]).
///
/// The snapshot is what the fast cases use: replaying `0..start` streams the previews of
/// those samples (3.6 KB each for the paper spec) through the caches, so every timed batch
/// began with its own previews evicted to L3, about 40 ns a step that a controller whose
/// preview was just written by the trajectory generator does not pay (and that the bare
/// kernel, whose inputs stay in cache, did not pay either).
///
/// The timed samples read their previews from a [`Slab`] (a sliding window over one buffer,
/// as a trajectory buffer holds them), not from the recorder's copies.
pub struct StepReplay<'a, C: Controller> {
    controller: C,
    recording: &'a Recording,
    start: usize,
    end: usize,
    restore: Option<Restore<C>>,
    /// The previews of samples `start..end`.
    previews: Slab,
}

/// Puts a controller back into the state of a snapshot.
type Restore<C> = Box<dyn Fn(&mut C)>;

/// What the constraints did over one pass of a replay (an untimed pass).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ConstraintCount {
    /// Steps replayed.
    pub steps: usize,
    /// Steps with at least one active constraint (`SolveStatus::Optimal` in either MPC).
    pub active_steps: usize,
    /// Active constraints summed over the steps (both MPCs).
    pub active_total: u64,
    /// Largest number of active constraints in one step.
    pub active_max: u32,
    /// Steps where a subsystem fell back (iteration limit, infeasible, solver failure).
    pub fallback_steps: usize,
}

impl ConstraintCount {
    /// Mean active constraints per step.
    pub fn mean_active(&self) -> f64 {
        if self.steps == 0 {
            0.0
        } else {
            self.active_total as f64 / self.steps as f64
        }
    }
}

impl<'a, C: Controller> StepReplay<'a, C> {
    /// Replay `recording[start..end]` (clamped to the recording) through `controller`.
    pub fn new(controller: C, recording: &'a Recording, start: usize, end: usize) -> Self {
        let end = end.min(recording.len());
        let start = start.min(end);
        let previews = Slab::new(recording.samples[start..end].iter().map(|s| &s.preview[..]));
        StepReplay {
            controller,
            recording,
            start,
            end,
            restore: None,
            previews,
        }
    }

    /// As [`StepReplay::new`], with rewinds that restore the state at `start` (stepped there
    /// once, here) instead of replaying `0..start`.
    pub fn with_snapshot(controller: C, recording: &'a Recording, start: usize, end: usize) -> Self
    where
        C: Clone + 'static,
    {
        let mut replay = StepReplay::new(controller, recording, start, end);
        replay.replay_to_start();
        let snapshot = replay.controller.clone();
        replay.restore = Some(Box::new(move |c: &mut C| c.clone_from(&snapshot)));
        replay
    }

    /// Reset and step through samples `0..start`, untimed.
    fn replay_to_start(&mut self) {
        self.controller.reset();
        for s in &self.recording.samples[..self.start] {
            black_box(self.controller.step(&s.measurement, &s.preview));
        }
    }

    /// One untimed pass over the window, counting active constraints and fallbacks.
    pub fn count_constraints(&mut self) -> ConstraintCount {
        use quadctl_runtime::SolveStatus as S;
        self.rewind();
        let mut count = ConstraintCount::default();
        for s in &self.recording.samples[self.start..self.end] {
            let command = self.controller.step(&s.measurement, &s.preview);
            let active = active_constraints(&command);
            count.steps += 1;
            count.active_total += u64::from(active);
            count.active_max = count.active_max.max(active);
            count.active_steps += usize::from(active > 0);
            let fell_back = [command.translation.status, command.rotation.status]
                .iter()
                .any(|s| matches!(s, S::IterationLimit | S::Infeasible | S::SolverFailed));
            count.fallback_steps += usize::from(fell_back);
        }
        count
    }
}

impl<C: Controller> Case for StepReplay<'_, C> {
    fn rewind(&mut self) {
        match &self.restore {
            Some(restore) => restore(&mut self.controller),
            None => self.replay_to_start(),
        }
    }
    fn pass_len(&self) -> usize {
        (self.end - self.start).max(1)
    }
    fn call(&mut self, i: usize) {
        let sample = self.recording.samples.get(self.start + i);
        let preview = self.previews.get(i);
        if let (Some(s), Some(preview)) = (sample, preview) {
            black_box(
                self.controller
                    .step(black_box(&s.measurement), black_box(preview)),
            );
        }
    }
}

/// The inputs of one MPC solve at a recorded sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LawInput {
    /// The sample of the recording (its preview is the translational set-point).
    pub sample: usize,
    /// x = (z, ż).
    pub x: [f64; 6],
    /// u_mpc(k−1).
    pub u_prev: [f64; 3],
    /// `Some(η_c)`: the set-point held over the horizon (rotation); `None`: the sample's
    /// preview (translation).
    pub constant: Option<[f64; 3]>,
}

impl LawInput {
    /// The set-point this input gives the law.
    pub fn preview<'a>(&self, recording: &'a Recording) -> Preview<'a> {
        match (self.constant, recording.samples.get(self.sample)) {
            (Some(c), _) => Preview::Constant(c),
            (None, Some(s)) => Preview::Samples(&s.preview),
            (None, None) => Preview::Samples(&[]),
        }
    }
}

/// The translational and rotational MPC inputs of every sample of a recording, as the core
/// computed them: x_t = (p, v), x_r = (η, Φ(η)·ω), u(k−1) = the previous sample's u_mpc,
/// the translational preview, and η_c held over the rotational horizon.
pub fn law_inputs(recording: &Recording) -> (Vec<LawInput>, Vec<LawInput>) {
    let mut translation = Vec::with_capacity(recording.len());
    let mut rotation = Vec::with_capacity(recording.len());
    let (mut u_t, mut u_r) = ([0.0; 3], [0.0; 3]);
    for (k, s) in recording.samples.iter().enumerate() {
        let m = &s.measurement;
        let phi = quadctl_runtime::inversion::phi(&m.eta);
        let eta_dot: [f64; 3] =
            core::array::from_fn(|i| (0..3).map(|j| phi[i][j] * m.omega[j]).sum());
        translation.push(LawInput {
            sample: k,
            x: [m.p[0], m.p[1], m.p[2], m.v[0], m.v[1], m.v[2]],
            u_prev: u_t,
            constant: None,
        });
        rotation.push(LawInput {
            sample: k,
            x: [
                m.eta[0], m.eta[1], m.eta[2], eta_dot[0], eta_dot[1], eta_dot[2],
            ],
            u_prev: u_r,
            constant: Some(s.command.eta_c),
        });
        u_t = s.command.translation.u_mpc;
        u_r = s.command.rotation.u_mpc;
    }
    (translation, rotation)
}

/// The sample previews of law inputs in a [`Slab`], in order (a set-point held over the
/// horizon has none).
pub fn law_previews(recording: &Recording, inputs: &[LawInput]) -> Slab {
    Slab::new(inputs.iter().map(|input| match input.preview(recording) {
        Preview::Samples(s) => s,
        Preview::Constant(_) => &[],
    }))
}

/// One MPC law solved on recorded inputs (their previews from a [`Slab`], as in
/// [`StepReplay`]).
pub struct LawReplay<'a, L: MpcLaw> {
    law: L,
    recording: &'a Recording,
    inputs: Vec<LawInput>,
    previews: Slab,
}

impl<'a, L: MpcLaw> LawReplay<'a, L> {
    /// Solve `law` on `inputs` (from `recording`), in order.
    pub fn new(law: L, recording: &'a Recording, inputs: Vec<LawInput>) -> Self {
        let previews = law_previews(recording, &inputs);
        LawReplay {
            law,
            recording,
            inputs,
            previews,
        }
    }
}

impl<L: MpcLaw> Case for LawReplay<'_, L> {
    fn rewind(&mut self) {
        self.law.reset();
    }
    fn pass_len(&self) -> usize {
        self.inputs.len().max(1)
    }
    fn call(&mut self, i: usize) {
        if let (Some(input), Some(samples)) = (self.inputs.get(i), self.previews.get(i)) {
            let preview = match input.preview(self.recording) {
                Preview::Constant(c) => Preview::Constant(c),
                Preview::Samples(_) => Preview::Samples(samples),
            };
            black_box(self.law.solve(
                black_box(&input.x),
                black_box(&input.u_prev),
                black_box(preview),
            ));
        }
    }
}

/// The longest run of consecutive samples `start..end` for which `keep` holds.
pub fn longest_run(recording: &Recording, keep: impl Fn(usize) -> bool) -> Option<(usize, usize)> {
    let mut best: Option<(usize, usize)> = None;
    let mut start = None;
    for i in 0..=recording.len() {
        let inside = i < recording.len() && keep(i);
        match (inside, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                if best.is_none_or(|(a, b)| i - s > b - a) {
                    best = Some((s, i));
                }
                start = None;
            }
            _ => {}
        }
    }
    best
}
