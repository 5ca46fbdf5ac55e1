//! `quadctl sweep`: a Monte Carlo over wind seeds × cargo masses × controllers, on every core
//! (rayon), with a progress bar, a summary table (mean, p95, worst per controller and metric)
//! on stdout and a CSV of every run. The CSV's `ripple` (N, the last column) is empty for a run
//! too short to measure it.
//!
//! Runs are numbered in a fixed order (seed, then mass, then controller); `--shard i/n` keeps
//! the runs k with k mod n = i − 1, so n machines running shards 1/n … n/n together fly each
//! run exactly once. Each shard writes `sweep.csv` (or `sweep-i-of-n.csv` when sharded);
//! `quadctl merge` joins the shards' CSVs back into the unsharded `sweep.csv` and summary.

use std::fmt::Write as _;

use quadctl_sim::RunOptions;
use quadctl_spec::Scenario;
use rayon::prelude::*;

use crate::cli::{ControllerArg, SweepArgs};
use crate::commands::fly::{dedup, metrics_of};
use crate::commands::inputs;
use crate::controllers::{controller_observer, Factory};
use crate::error::{CliError, CliResult};
use crate::output;
use crate::tables::{self, sig4, Metrics};

/// The most runs one sweep (before sharding) takes.
const MAX_RUNS: u64 = 10_000_000;

/// The header of `sweep.csv`; newer columns go last so the older ones keep their positions:
/// `ripple`, then the sample counts and `degraded` ([`quadctl_sim::counts`]).
pub const CSV_HEADER: &str = "run,seed,delta_mass,mass,controller,impl,ise,iae,er,f1,f2,f3,f4,\
max_error,t_end,diverged,ripple,samples,failed_solves,iteration_limits,invalid_measurements,\
invalid_previews,clipped,degraded";

/// One run of the sweep.
#[derive(Debug, Clone, Copy)]
pub struct Job {
    /// Run number in the fixed order (seed, mass, controller), from 0.
    pub index: usize,
    /// Wind seed.
    pub seed: u64,
    /// Cargo mass Δm, kg.
    pub delta_mass: f64,
    /// Controller flown.
    pub controller: ControllerArg,
}

/// Its outcome.
#[derive(Debug, Clone, Copy)]
pub struct Outcome {
    /// The run.
    pub job: Job,
    /// Its metrics.
    pub metrics: Metrics,
    /// Largest tracking error over the run, m.
    pub max_error: f64,
    /// When the run stopped, s.
    pub t_end: f64,
}

/// Run `quadctl sweep`.
pub fn run(args: SweepArgs) -> CliResult {
    let spec = inputs::spec_or_paper(args.spec.as_deref())?;
    let sc = inputs::load_scenario(&args.scenario)?;
    let masses = match args.mass_variation {
        Some(r) => r.values(args.mass_steps as usize),
        None => vec![sc.scenario.plant.delta_mass],
    };
    let mass_nominal = sc.scenario.plant.mass;
    if let Some(dm) = masses.iter().find(|dm| mass_nominal + **dm <= 0.0) {
        return Err(CliError::usage(format!(
            "--mass-variation: Δm = {} kg leaves the vehicle with no mass (m = {mass_nominal} kg); keep Δm > −m",
            tables::num(*dm)
        )));
    }
    let controllers = dedup(&args.controllers);
    let total = args
        .seeds
        .count()
        .saturating_mul(masses.len() as u64)
        .saturating_mul(controllers.len() as u64);
    if total > MAX_RUNS {
        return Err(CliError::usage(format!(
            "the sweep has {total} runs (seeds × masses × controllers), more than {MAX_RUNS}; \
             split it with fewer --seeds or --mass-steps"
        )));
    }
    let mut jobs = Vec::new();
    for seed in args.seeds.iter() {
        for &delta_mass in &masses {
            for &controller in &controllers {
                jobs.push(Job {
                    index: jobs.len(),
                    seed,
                    delta_mass,
                    controller,
                });
            }
        }
    }
    let total = jobs.len();
    if let Some(shard) = args.shard {
        jobs.retain(|j| shard.owns(j.index));
    }
    crate::certify::required(&spec)?;
    let factory = Factory::new(&spec, args.implementation)?;
    output::create_dir(&args.out)?;

    let bar = output::progress(jobs.len() as u64, false, "sweep");
    let outcomes: Vec<CliResult<Outcome>> = jobs
        .par_iter()
        .map(|job| {
            let r = fly(&factory, &sc.scenario, job);
            bar.inc(1);
            r
        })
        .collect();
    bar.finish_and_clear();
    let outcomes: Vec<Outcome> = outcomes.into_iter().collect::<CliResult<_>>()?;

    let name = match args.shard {
        Some(s) => format!("sweep-{}-of-{}.csv", s.index, s.count),
        None => "sweep.csv".to_string(),
    };
    let path = args.out.join(name);
    output::not_an_input(&path, &sweep_inputs(&args))?;
    output::emit(
        &csv(&outcomes, mass_nominal, factory.implementation.as_str()),
        Some(&path),
    )?;

    let mut text = format!(
        "quadctl sweep: spec `{}`, scenario `{}`, seeds {}..{}, Δm {:?} kg, {} implementation: {} of {} runs{}\n\n",
        spec.label,
        sc.label,
        args.seeds.start,
        args.seeds.end,
        masses,
        factory.implementation.as_str(),
        outcomes.len(),
        total,
        match args.shard {
            Some(s) => format!(" (shard {}/{})", s.index, s.count),
            None => String::new(),
        }
    );
    text.push_str(&summary(&outcomes, &controllers, &masses));
    let _ = writeln!(text, "\nwrote {}", path.display());
    output::stdout(&text)?;
    degraded_error(&outcomes).map_or(Ok(()), Err)
}

/// The exit-3 error (and a warning line) when some runs are degraded.
pub fn degraded_error(outcomes: &[Outcome]) -> Option<CliError> {
    let bad: Vec<&Outcome> = outcomes.iter().filter(|o| o.metrics.degraded()).collect();
    let first = bad.first()?;
    Some(CliError::degraded(format!(
        "{} of {} runs degraded (more than {} % of the samples failed or invalid; the `degraded` \
         column of sweep.csv), first run {} ({} seed {}, Δm {} kg); exit {}",
        bad.len(),
        outcomes.len(),
        quadctl_sim::DEGRADED_FRACTION * 100.0,
        first.job.index,
        tables::title(first.job.controller),
        first.job.seed,
        tables::num(first.job.delta_mass),
        crate::error::EXIT_DEGRADED
    )))
}

/// The files a sweep reads.
fn sweep_inputs(args: &SweepArgs) -> Vec<&std::path::Path> {
    let mut v: Vec<&std::path::Path> = args.spec.iter().map(|p| p.as_path()).collect();
    v.push(std::path::Path::new(&args.scenario));
    v
}

fn fly(factory: &Factory, base: &Scenario, job: &Job) -> CliResult<Outcome> {
    let mut scenario = base.clone();
    scenario.seed = job.seed;
    scenario.plant.delta_mass = job.delta_mass;
    let mut controller = factory.build(controller_observer(job.controller))?;
    let options = RunOptions {
        log: false,
        progress: None,
        duration: None,
    };
    let r = quadctl_sim::run(controller.as_mut(), &scenario, &options).map_err(|e| {
        CliError::failure(format!(
            "cannot fly `{}` (seed {}, Δm {} kg) with {}: {e}",
            scenario.name,
            job.seed,
            tables::num(job.delta_mass),
            tables::title(job.controller)
        ))
    })?;
    Ok(Outcome {
        job: *job,
        metrics: metrics_of(&r),
        max_error: r.metrics.max_error,
        t_end: r.metrics.t_end,
    })
}

fn csv(outcomes: &[Outcome], mass_nominal: f64, implementation: &str) -> String {
    let mut s = format!("{CSV_HEADER}\n");
    for o in outcomes {
        let m = &o.metrics;
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            o.job.index,
            o.job.seed,
            o.job.delta_mass,
            mass_nominal + o.job.delta_mass,
            tables::label(o.job.controller),
            implementation,
            m.ise,
            m.iae,
            m.er,
            m.rotor[0],
            m.rotor[1],
            m.rotor[2],
            m.rotor[3],
            o.max_error,
            o.t_end,
            m.diverged,
            m.ripple.map_or_else(String::new, |r| r.to_string()),
            m.counts.samples,
            m.counts.failed_solves,
            m.counts.iteration_limits,
            m.counts.invalid_measurements,
            m.counts.invalid_previews,
            m.counts.clipped,
            m.degraded()
        );
    }
    s
}

/// Mean, p95 (nearest rank) and worst (largest) of `values`; `None` when empty.
pub fn stats(values: &mut [f64]) -> Option<(f64, f64, f64)> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f64::total_cmp);
    let n = values.len();
    let mean = values.iter().sum::<f64>() / n as f64;
    let rank = ((0.95 * n as f64).ceil() as usize).clamp(1, n);
    Some((mean, values[rank - 1], values[n - 1]))
}

/// The summary: per controller (and per Δm when there are several), ISE / IAE / E_r / ripple
/// over the runs that did not diverge (the ripple over those long enough to measure it), and how
/// many diverged. `controllers` and `masses` give the rows' order; `quadctl merge` prints the
/// same table from the merged CSV.
pub fn summary(outcomes: &[Outcome], controllers: &[ControllerArg], masses: &[f64]) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<13} {:>7} {:>9} {:>9}  {:>26}  {:>26}  {:>26}  {:>29}",
        "controller",
        "Δm kg",
        "diverged",
        "degraded",
        "ISE mean / p95 / worst",
        "IAE mean / p95 / worst",
        "E_r mean / p95 / worst",
        "ripple N mean / p95 / worst"
    );
    let groups: Vec<Option<f64>> = if masses.len() > 1 {
        masses.iter().map(|m| Some(*m)).collect()
    } else {
        vec![None]
    };
    for &c in controllers {
        for &mass in &groups {
            let runs: Vec<&Outcome> = outcomes
                .iter()
                .filter(|o| o.job.controller == c && mass.is_none_or(|m| o.job.delta_mass == m))
                .collect();
            if runs.is_empty() {
                continue;
            }
            let ok: Vec<&&Outcome> = runs.iter().filter(|o| !o.metrics.diverged).collect();
            let cell = |f: &dyn Fn(&Metrics) -> Option<f64>| {
                let mut v: Vec<f64> = ok.iter().filter_map(|o| f(&o.metrics)).collect();
                match stats(&mut v) {
                    Some((mean, p95, worst)) => {
                        format!("{} / {} / {}", sig4(mean), sig4(p95), sig4(worst))
                    }
                    None => "-".to_string(),
                }
            };
            let _ = writeln!(
                s,
                "{:<13} {:>7} {:>9} {:>9}  {:>26}  {:>26}  {:>26}  {:>29}",
                tables::title(c),
                mass.map_or_else(|| "-".to_string(), tables::num),
                format!("{}/{}", runs.len() - ok.len(), runs.len()),
                format!(
                    "{}/{}",
                    runs.iter().filter(|o| o.metrics.degraded()).count(),
                    runs.len()
                ),
                cell(&|m| Some(m.ise)),
                cell(&|m| Some(m.iae)),
                cell(&|m| Some(m.er)),
                cell(&|m| m.ripple)
            );
        }
    }
    let _ = writeln!(
        s,
        "(statistics over the runs that did not diverge, degraded ones included; p95 is the nearest-rank 95th percentile; \
         ripple - when no run flew past {} s)",
        quadctl_sim::RIPPLE_START + quadctl_sim::RIPPLE_WINDOW / 2.0
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stats_nearest_rank() {
        let mut v: Vec<f64> = (1..=20).map(f64::from).collect();
        assert_eq!(stats(&mut v), Some((10.5, 19.0, 20.0)));
        let mut one = vec![3.0];
        assert_eq!(stats(&mut one), Some((3.0, 3.0, 3.0)));
        assert_eq!(stats(&mut []), None);
    }
}
