//! Batch timing with `std::time::Instant`: per-call nanoseconds from batches of calls.
//!
//! A batch is `calls` back-to-back calls between two `Instant::now()`; its per-call time is
//! elapsed / calls, so the clock's own cost (≈ 20 ns) is spread over the batch. The number
//! of calls per batch is calibrated so that one batch lasts about `batch_time`. Median and
//! p99 are over the batches' per-call times: the p99 is the 99th percentile of batch means,
//! which smooths single-call outliers inside a batch (a batch of one call, as for the
//! reference, is exact).

use std::time::{Duration, Instant};

/// Something timed call by call over a sequence of inputs.
///
/// `pass_len()` calls can be made after a `rewind()`, with `i` = 0, 1, … in order; the runner
/// rewinds (untimed) before the sequence runs out, and makes call 0 untimed after every
/// rewind, so a cold start (a solver rebuilt after a reset) is never timed.
pub trait Case {
    /// Back to the first input (untimed): reset or re-prime the controller.
    fn rewind(&mut self);
    /// How many calls one pass holds (≥ 1).
    fn pass_len(&self) -> usize;
    /// The `i`-th call; its result must go through `std::hint::black_box`.
    fn call(&mut self, i: usize);
}

/// Timing plan of one case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plan {
    /// Timed batches.
    pub batches: usize,
    /// Target duration of one batch (the calls per batch are calibrated to it).
    pub batch_time: Duration,
    /// Stop taking batches once this much time was spent timing (at least 3 batches).
    pub budget: Duration,
}

/// Per-call times of one case.
#[derive(Debug, Clone, PartialEq)]
pub struct Timing {
    /// Median of the batches' per-call times, ns.
    pub median_ns: f64,
    /// 99th percentile (nearest rank) of the batches' per-call times, ns.
    pub p99_ns: f64,
    /// Mean per-call time over all timed calls, ns (above the median when a few calls are
    /// much slower, as active-set solves with many active bounds are).
    pub mean_ns: f64,
    /// Fastest batch's per-call time, ns.
    pub min_ns: f64,
    /// Calls per batch.
    pub calls_per_batch: usize,
    /// Batches timed.
    pub batches: usize,
}

/// Time `case` by `plan`.
pub fn time_case<C: Case>(case: &mut C, plan: &Plan) -> Timing {
    let len = case.pass_len().max(1);
    // Calls 1..len are timed; call 0 after each rewind is the untimed warm-up.
    let available = (len - 1).max(1);
    let calls = calibrate(case, plan.batch_time, available);
    let mut pos = rewind(case, len);
    let mut per_call = Vec::with_capacity(plan.batches.max(1));
    let started = Instant::now();
    for b in 0..plan.batches.max(1) {
        if b >= 3 && started.elapsed() > plan.budget {
            break;
        }
        let dt = batch(case, len, calls, &mut pos);
        per_call.push(dt.as_nanos() as f64 / calls as f64);
    }
    summarize(per_call, calls)
}

/// Time several cases side by side: each case's batches are spread over `rounds` rounds, and
/// every round visits every case in turn, so a period in which the shared machine runs slow
/// (seen here: a case at 1.5× its usual time for seconds, then back) falls on all the cases
/// alike instead of on whichever one was being timed, and ratios between cases stay fair.
/// Each visit starts with one untimed batch, so the caches hold the case's own data again.
pub fn time_interleaved(cases: &mut [(&mut dyn Case, Plan)], rounds: usize) -> Vec<Timing> {
    let rounds = rounds.max(1);
    struct State {
        len: usize,
        calls: usize,
        pos: usize,
        per_call: Vec<f64>,
        spent: Duration,
    }
    let mut states: Vec<State> = cases
        .iter_mut()
        .map(|(case, plan)| {
            let len = case.pass_len().max(1);
            let available = (len - 1).max(1);
            let calls = calibrate(&mut **case, plan.batch_time, available);
            State {
                len,
                calls,
                pos: len,
                per_call: Vec::with_capacity(plan.batches.max(1)),
                spent: Duration::ZERO,
            }
        })
        .collect();
    for r in 1..=rounds {
        for ((case, plan), st) in cases.iter_mut().zip(states.iter_mut()) {
            let batches = plan.batches.max(1);
            // Where this case should be after round r: its share of the batches, or of the
            // budget (at least 3 batches over the whole run, as `time_case`).
            let target = (batches * r).div_ceil(rounds);
            let floor = (3.min(batches) * r).div_ceil(rounds);
            let budget = plan.budget.mul_f64(r as f64 / rounds as f64);
            let mut warm = true;
            while st.per_call.len() < target && (st.per_call.len() < floor || st.spent < budget) {
                let dt = batch(&mut **case, st.len, st.calls, &mut st.pos);
                if warm {
                    warm = false;
                    continue;
                }
                st.spent += dt;
                st.per_call.push(dt.as_nanos() as f64 / st.calls as f64);
            }
        }
    }
    states
        .into_iter()
        .map(|st| summarize(st.per_call, st.calls))
        .collect()
}

/// A case timed in batches beside another measurement, in its gaps: each [`Beside::visit`]
/// takes one untimed batch (the caches hold the case's data again), then its share of the
/// plan's batches, so a slow phase of the machine falls on both measurements alike.
pub struct Beside<'a> {
    case: &'a mut dyn Case,
    len: usize,
    calls: usize,
    pos: usize,
    per_visit: usize,
    per_call: Vec<f64>,
}

impl<'a> Beside<'a> {
    /// `case` by `plan`, its batches spread over `visits` visits.
    pub fn new(case: &'a mut dyn Case, plan: &Plan, visits: usize) -> Self {
        let len = case.pass_len().max(1);
        let calls = calibrate(&mut *case, plan.batch_time, (len - 1).max(1));
        Beside {
            case,
            len,
            calls,
            pos: len,
            per_visit: plan.batches.max(1).div_ceil(visits.max(1)),
            per_call: Vec::with_capacity(plan.batches.max(1)),
        }
    }

    /// One visit: an untimed batch, then this visit's timed ones.
    pub fn visit(&mut self) {
        for b in 0..=self.per_visit {
            let dt = batch(&mut *self.case, self.len, self.calls, &mut self.pos);
            if b > 0 {
                self.per_call.push(dt.as_nanos() as f64 / self.calls as f64);
            }
        }
    }

    /// The timing over every visit.
    pub fn timing(self) -> Timing {
        summarize(self.per_call, self.calls)
    }
}

/// One timed batch of `calls` calls from `*pos` (rewinding first when the pass of `len` calls
/// would run out); `*pos` moves past them.
fn batch<C: Case + ?Sized>(case: &mut C, len: usize, calls: usize, pos: &mut usize) -> Duration {
    if *pos + calls > len {
        *pos = rewind(case, len);
    }
    let t0 = Instant::now();
    for i in *pos..*pos + calls {
        case.call(i);
    }
    let dt = t0.elapsed();
    *pos += calls;
    dt
}

/// Rewind and make the untimed call 0; the next call to time (0 when a pass holds one call).
fn rewind<C: Case + ?Sized>(case: &mut C, len: usize) -> usize {
    case.rewind();
    if len > 1 {
        case.call(0);
        1
    } else {
        0
    }
}

/// Calls per batch so that a batch takes about `target` (doubling from 1; warms caches up).
fn calibrate<C: Case + ?Sized>(case: &mut C, target: Duration, available: usize) -> usize {
    let len = case.pass_len().max(1);
    let mut calls = 1usize;
    loop {
        let first = rewind(case, len);
        let n = calls.min(available);
        let t0 = Instant::now();
        for i in first..first + n {
            case.call(i);
        }
        let dt = t0.elapsed();
        if dt >= target || n == available {
            let per_call = dt.as_secs_f64() / n as f64;
            let wanted = (target.as_secs_f64() / per_call.max(1e-12)).ceil() as usize;
            return wanted.clamp(1, available);
        }
        calls = calls.saturating_mul(2);
    }
}

/// Median, p99 and minimum of per-call samples.
pub fn summarize(mut per_call: Vec<f64>, calls_per_batch: usize) -> Timing {
    per_call.retain(|x| x.is_finite());
    per_call.sort_by(f64::total_cmp);
    let batches = per_call.len();
    // Every batch has the same number of calls, so the mean of batch means is the mean.
    let mean_ns = if batches == 0 {
        f64::NAN
    } else {
        per_call.iter().sum::<f64>() / batches as f64
    };
    Timing {
        mean_ns,
        median_ns: percentile(&per_call, 0.5),
        p99_ns: percentile(&per_call, 0.99),
        min_ns: per_call.first().copied().unwrap_or(f64::NAN),
        calls_per_batch,
        batches,
    }
}

/// Nearest-rank percentile of sorted samples (NaN when empty); the median of an even
/// count is the mean of the middle two.
pub fn percentile(sorted: &[f64], q: f64) -> f64 {
    let n = sorted.len();
    if n == 0 {
        return f64::NAN;
    }
    if (q - 0.5).abs() < f64::EPSILON && n % 2 == 0 {
        return 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
    }
    let rank = (q * n as f64).ceil() as usize;
    sorted[rank.clamp(1, n) - 1]
}

/// Time one call of `f` per batch, `runs` times (for calls of a second or so).
pub fn time_runs(runs: usize, mut f: impl FnMut()) -> Timing {
    let per_call = (0..runs.max(1))
        .map(|_| {
            let t0 = Instant::now();
            f();
            t0.elapsed().as_nanos() as f64
        })
        .collect();
    summarize(per_call, 1)
}

/// Total time of `iters` calls of `case`, rewinding (untimed) whenever a pass runs out: the
/// measurement loop of a criterion `iter_custom`.
pub fn timed_calls<C: Case>(case: &mut C, iters: u64) -> Duration {
    let len = case.pass_len().max(1);
    let mut total = Duration::ZERO;
    let mut remaining = iters;
    while remaining > 0 {
        let first = rewind(case, len);
        let n = (len - first).min(usize::try_from(remaining).unwrap_or(usize::MAX));
        let t0 = Instant::now();
        for i in first..first + n {
            case.call(i);
        }
        total += t0.elapsed();
        remaining -= n as u64;
    }
    total
}
