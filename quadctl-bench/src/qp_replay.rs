//! `qp_take_off_warm` and `qp_take_off_cold`: the generated constrained translational law's
//! QPs alone, on the linear terms it built in a recorded take-off.
//!
//! Each sample holds the three axes' linear terms g (from the law's own `qp_gradients` on the
//! recorded inputs, untimed) and u(k−1); one timed call is the law's `solve_qp` on them: per
//! axis the unconstrained minimum, the bound check and, when a bound is violated, the dual
//! active-set solve, i.e. the three axes' QPs of one sample summed. Warm: one law through the
//! samples in flight order, so each solve starts from the previous sample's active set, as in
//! flight. Cold: the law reset before every sample (the reset is not timed).
//!
//! [`QpReplay::time_samples`] times every sample on its own (a sample takes microseconds, so
//! the clock's ≈ 20 ns does not matter) and reports the median and p99 over samples; sample 0
//! (a cold start in either case) is never timed. The bench times the bare kernel between its
//! passes, so the replay's ratio to it is measured side by side.

use std::hint::black_box;
use std::time::Instant;

use quadctl_runtime::SolveStatus;

use quadctl_spec::Scenario;

use crate::flight::{record, Recording};
use crate::generated::paper_constrained::{self, TranslationMpc, TRANSLATION_HU};
use crate::replay::law_inputs;
use crate::timing::{summarize, Case, Timing};
use crate::BenchError;

/// The take-off scenario flown by the generated constrained controller for `seconds`
/// (`None`: the scenario's 30 s), every sample recorded.
pub fn record_takeoff(seconds: Option<f64>) -> Result<Recording, BenchError> {
    let flight = record(
        &mut paper_constrained::controller(),
        &Scenario::takeoff(),
        seconds,
    )?;
    if flight.is_empty() {
        return Err(BenchError::Recording(
            "the take-off / paper-constrained flight recorded no sample".to_string(),
        ));
    }
    Ok(flight)
}

/// The three axes' linear terms of one sample.
pub type Gradients = [[f64; TRANSLATION_HU]; 3];

/// The recorded QPs of the constrained translational law, replayed warm or cold.
pub struct QpReplay {
    law: TranslationMpc,
    gradients: Vec<Gradients>,
    u_prev: Vec<[f64; 3]>,
    /// The first moves the controller applied in flight (to check the replay against).
    flown: Vec<[f64; 3]>,
    cold: bool,
}

/// What one untimed pass of a [`QpReplay`] found.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct QpPass {
    /// Samples replayed.
    pub samples: usize,
    /// Of samples 1.. (the timed ones; so for every count below): samples in which some axis
    /// ran the solver (its unconstrained minimum broke a bound).
    pub solved: usize,
    /// Active bounds, summed over axes and samples.
    pub active_total: u64,
    /// Most active bounds in one sample (3 axes).
    pub active_max: u32,
    /// Solver iterations, summed over axes and samples.
    pub iterations_total: u64,
    /// Most solver iterations in one sample (3 axes).
    pub iterations_max: u32,
    /// The 99th percentile of the solver iterations of a sample (3 axes).
    pub iterations_p99: u32,
    /// Samples that ended on a fallback (iteration limit, infeasible).
    pub fallbacks: usize,
    /// Largest |Δu_replay − Δu_flown| over all samples and axes.
    pub max_deviation: f64,
}

impl QpReplay {
    /// The QPs of every sample of `recording` (flown by the generated constrained controller),
    /// replayed warm (`cold = false`) or cold.
    pub fn new(recording: &Recording, cold: bool) -> Self {
        let (translation, _) = law_inputs(recording);
        let mut gradients = Vec::with_capacity(translation.len());
        let mut u_prev = Vec::with_capacity(translation.len());
        let mut flown = Vec::with_capacity(translation.len());
        for input in &translation {
            let preview = input.preview(recording);
            gradients.push(TranslationMpc::qp_gradients(
                &input.x,
                &input.u_prev,
                preview,
            ));
            u_prev.push(input.u_prev);
            flown.push(
                recording
                    .samples
                    .get(input.sample)
                    .map_or([0.0; 3], |s| s.command.translation.du),
            );
        }
        QpReplay {
            law: TranslationMpc::new(),
            gradients,
            u_prev,
            flown,
            cold,
        }
    }

    /// Samples in the sequence.
    pub fn len(&self) -> usize {
        self.gradients.len()
    }

    /// Whether the sequence is empty.
    pub fn is_empty(&self) -> bool {
        self.gradients.is_empty()
    }

    /// The law the samples are solved by (to reset it between calls of [`Self::solve_at`]).
    pub fn law_mut(&mut self) -> &mut TranslationMpc {
        &mut self.law
    }

    /// Solve sample `i` (after a reset when the replay is cold): the first moves and status.
    pub fn solve_at(&mut self, i: usize) -> Option<([f64; 3], SolveStatus)> {
        self.solve(i)
    }

    fn solve(&mut self, i: usize) -> Option<([f64; 3], SolveStatus)> {
        if self.cold {
            quadctl_runtime::MpcLaw::reset(&mut self.law);
        }
        let (g, u) = (self.gradients.get(i)?, self.u_prev.get(i)?);
        Some(self.law.solve_qp(black_box(g), black_box(u)))
    }

    /// One untimed pass from a reset law: what the solves did, and how far their first moves
    /// are from the flown ones (0 for a warm replay of the flight: same inputs, same state).
    pub fn pass(&mut self) -> QpPass {
        quadctl_runtime::MpcLaw::reset(&mut self.law);
        let mut pass = QpPass::default();
        let mut sample_iterations = Vec::with_capacity(self.len());
        for i in 0..self.len() {
            let Some((du, status)) = self.solve(i) else {
                continue;
            };
            pass.samples += 1;
            if let Some(f) = self.flown.get(i) {
                for (a, b) in du.iter().zip(f) {
                    pass.max_deviation = pass.max_deviation.max((a - b).abs());
                }
            }
            // Sample 0 is a cold start in either replay, and untimed: not counted.
            if i == 0 {
                continue;
            }
            match status {
                SolveStatus::Optimal { active, iterations } => {
                    pass.solved += 1;
                    pass.active_total += u64::from(active);
                    pass.active_max = pass.active_max.max(u32::from(active));
                    pass.iterations_total += u64::from(iterations);
                    pass.iterations_max = pass.iterations_max.max(u32::from(iterations));
                    sample_iterations.push(u32::from(iterations));
                }
                SolveStatus::Unconstrained => sample_iterations.push(0),
                _ => pass.fallbacks += 1,
            }
        }
        sample_iterations.sort_unstable();
        let rank = (0.99 * sample_iterations.len() as f64).ceil() as usize;
        pass.iterations_p99 = sample_iterations
            .get(rank.clamp(1, sample_iterations.len().max(1)) - 1)
            .copied()
            .unwrap_or(0);
        pass
    }

    /// Time every sample but the first, `passes` times over; each sample's time is its median
    /// over the passes, and the timing's median and p99 are over the samples. `beside` runs
    /// before each pass and after the last (a case timed in the gaps, see
    /// [`crate::timing::Beside`]; the ratios to it compare like with like).
    pub fn time_samples(&mut self, passes: usize, mut beside: impl FnMut()) -> Timing {
        let n = self.len();
        let passes = passes.max(1);
        let mut times = vec![Vec::with_capacity(passes); n];
        for _ in 0..passes {
            beside();
            quadctl_runtime::MpcLaw::reset(&mut self.law);
            black_box(self.solve(0));
            for (i, t) in times.iter_mut().enumerate().skip(1) {
                if self.cold {
                    quadctl_runtime::MpcLaw::reset(&mut self.law);
                }
                let (Some(g), Some(u)) = (self.gradients.get(i), self.u_prev.get(i)) else {
                    continue;
                };
                let t0 = Instant::now();
                black_box(self.law.solve_qp(black_box(g), black_box(u)));
                t.push(t0.elapsed().as_nanos() as f64);
            }
        }
        beside();
        let per_sample = times
            .into_iter()
            .skip(1)
            .map(|mut t| {
                t.sort_by(f64::total_cmp);
                crate::timing::percentile(&t, 0.5)
            })
            .collect();
        summarize(per_sample, 1)
    }
}

/// For criterion: call `i` solves sample `i` (a cold replay's reset is inside the timed call
/// there; it clears a few words).
impl Case for QpReplay {
    fn rewind(&mut self) {
        quadctl_runtime::MpcLaw::reset(&mut self.law);
    }
    fn pass_len(&self) -> usize {
        self.len().max(1)
    }
    fn call(&mut self, i: usize) {
        black_box(self.solve(i));
    }
}
