//! `quadctl sweep`: a Monte Carlo over wind seeds × cargo masses × controllers, on every core
//! (rayon), with a progress bar, a summary table (mean, p95, worst per controller and metric)
//! on stdout and a CSV of every run. The CSV's `ripple` (N) is empty for a run too short to
//! measure it, and so are `tracking_rms` and `tracking_max` (m, the time-indexed tracking error
//! from the scenario's `metrics.tracking_from`, the last two columns).
//!
//! Runs are numbered in a fixed order (seed, then mass, then controller); `--shard i/n` keeps
//! the runs k with k mod n = i − 1, so n machines running shards 1/n … n/n together fly each
//! run exactly once. Each shard writes `sweep.csv` (or `sweep-i-of-n.csv` when sharded);
//! `quadctl merge` joins the shards' CSVs back into the unsharded `sweep.csv` and summary.
//!
//! Every file starts with the sweep's line ([`Identity`]): what the runs depend on (quadctl
//! version, spec and scenario, seeds, Δm values, controllers, implementation) and, in a shard's
//! file only, the shard. The CSV header follows. `merge` checks the shards against that line.

use std::fmt::Write as _;
use std::path::Path;

use clap::ValueEnum;

use quadctl_sim::RunOptions;
use quadctl_spec::Scenario;
use rayon::prelude::*;

use crate::cli::{ControllerArg, SweepArgs};
use crate::commands::fly::{dedup, metrics_of};
use crate::commands::inputs;
use crate::controllers::{controller_observer, Factory};
use crate::error::{CliError, CliResult};
use crate::output;
use crate::ranges::{SeedRange, Shard};
use crate::tables::{self, sig4, Metrics};

/// The most runs one sweep (before sharding) takes.
const MAX_RUNS: u64 = 10_000_000;

/// The header of `sweep.csv`; newer columns go last so the older ones keep their positions:
/// `ripple`, then the sample counts and `degraded` ([`quadctl_sim::counts`]), then
/// `tracking_rms` and `tracking_max`.
pub const CSV_HEADER: &str = "run,seed,delta_mass,mass,controller,impl,ise,iae,er,f1,f2,f3,f4,\
max_error,t_end,diverged,ripple,samples,failed_solves,iteration_limits,invalid_measurements,\
invalid_previews,clipped,degraded,tracking_rms,tracking_max";

/// The header of `sweep.csv` for a vehicle of `rotors` rotors: [`CSV_HEADER`] (a
/// quadrotor's), then `f5`, `f6`, … for the rotors past the fourth (newer columns go last).
pub fn csv_header(rotors: usize) -> String {
    let mut h = CSV_HEADER.to_string();
    for i in 5..=rotors {
        h.push_str(&format!(",f{i}"));
    }
    h
}

/// The rotor count of a sweep's header (4, 6 or 8), or `None` when it is none of theirs.
pub fn header_rotors(header: &str) -> Option<usize> {
    [4, 6, 8].into_iter().find(|&n| csv_header(n) == header)
}

/// The header that began a sweep's CSV before the sweep's line was written first (those
/// files had no tracking columns): such a file is a sweep's, and replaced without `--force`.
const HEADER_BEFORE_LINE: &str = "run,seed,delta_mass,mass,controller,impl,ise,iae,er,f1,f2,\
f3,f4,max_error,t_end,diverged,ripple,samples,failed_solves,iteration_limits,\
invalid_measurements,invalid_previews,clipped,degraded";

/// How the sweep's line (the first of every file a sweep or merge writes) starts; an existing
/// file that starts otherwise was not written by a sweep and is not replaced without `--force`.
pub const LINE_PREFIX: &str = "# quadctl sweep:";

/// What a sweep's runs depend on, as its files' first line states it:
/// `# quadctl sweep: quadctl=V spec=fnv1a64:H scenario=fnv1a64:H mass=M seeds=A..B
/// delta_mass=D;D controllers=C;C impl=I runs=N` and, in a shard's file, ` shard=i/n`.
#[derive(Debug, Clone, PartialEq)]
pub struct Identity {
    /// The quadctl version that flew the runs.
    pub version: String,
    /// Hash of the parsed spec ([`content_hash`]).
    pub spec: u64,
    /// Hash of the parsed scenario, seed and Δm left out (the sweep sets them per run).
    pub scenario: u64,
    /// The scenario's nominal mass m, kg: a run's `mass` column is m + Δm.
    pub mass: f64,
    /// Wind seeds.
    pub seeds: SeedRange,
    /// The Δm values, kg, in the sweep's order.
    pub masses: Vec<f64>,
    /// Controllers, in the sweep's order.
    pub controllers: Vec<ControllerArg>,
    /// `generated` or `reference`.
    pub implementation: String,
    /// seeds × masses × controllers.
    pub runs: usize,
    /// The shard this file holds; `None` for the whole sweep.
    pub shard: Option<Shard>,
}

/// FNV-1a (64 bits) of `value`'s `Debug` text: the same parsed spec or scenario gives the same
/// hash in every process of one quadctl build, whatever file or path it was read from.
pub fn content_hash(value: &impl std::fmt::Debug) -> u64 {
    crate::fnv::fnv1a(crate::fnv::OFFSET, format!("{value:?}").as_bytes())
}

impl Identity {
    /// The first line of a file holding these runs (shard included when there is one).
    pub fn line(&self) -> String {
        let list = |v: Vec<String>| v.join(";");
        let mut s = format!(
            "{LINE_PREFIX} quadctl={} spec=fnv1a64:{:016x} scenario=fnv1a64:{:016x} mass={} \
             seeds={}..{} delta_mass={} controllers={} impl={} runs={}",
            self.version,
            self.spec,
            self.scenario,
            self.mass,
            self.seeds.start,
            self.seeds.end,
            list(self.masses.iter().map(f64::to_string).collect()),
            list(
                self.controllers
                    .iter()
                    .map(|c| tables::label(*c).to_string())
                    .collect()
            ),
            self.implementation,
            self.runs
        );
        if let Some(sh) = self.shard {
            let _ = write!(s, " shard={}/{}", sh.index, sh.count);
        }
        s
    }

    /// The same sweep, whole: the line the unsharded sweep (and `merge`) writes.
    pub fn whole(&self) -> Identity {
        Identity {
            shard: None,
            ..self.clone()
        }
    }

    /// Run `k`'s seed, Δm and controller in the fixed order (seed, then mass, then
    /// controller); `None` past the last run.
    pub fn job(&self, k: usize) -> Option<Job> {
        if k >= self.runs {
            return None;
        }
        let (c, m) = (self.controllers.len(), self.masses.len());
        Some(Job {
            index: k,
            seed: self.seeds.start + (k / (c * m)) as u64,
            delta_mass: self.masses[k / c % m],
            controller: self.controllers[k % c],
        })
    }

    /// Parse a sweep's line; the error says which field is wrong and what was expected.
    pub fn parse(line: &str) -> Result<Identity, String> {
        let shown = |s: &str| crate::commands::merge::shown(s);
        let rest = line.strip_prefix(LINE_PREFIX).ok_or_else(|| {
            format!(
                "`{}` is not a sweep's line: a file of `quadctl sweep` starts with `{LINE_PREFIX}` \
                 (one written by an older quadctl does not; fly it again)",
                shown(line)
            )
        })?;
        let mut fields = rest.strip_prefix(' ').unwrap_or(rest).split(' ');
        let mut field = |key: &str| -> Result<&str, String> {
            let f = fields.next().unwrap_or("");
            f.strip_prefix(key)
                .and_then(|v| v.strip_prefix('='))
                .ok_or_else(|| format!("`{}` where the sweep's line has `{key}=`", shown(f)))
        };
        let version = field("quadctl")?.to_string();
        let hash = |key: &str, v: &str| -> Result<u64, String> {
            v.strip_prefix("fnv1a64:")
                .filter(|h| h.len() == 16)
                .and_then(|h| u64::from_str_radix(h, 16).ok())
                .ok_or_else(|| format!("{key}=`{}` is not fnv1a64: and 16 hex digits", shown(v)))
        };
        let spec = hash("spec", field("spec")?)?;
        let scenario = hash("scenario", field("scenario")?)?;
        let number = |key: &str, v: &str| -> Result<f64, String> {
            v.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| format!("{key}=`{}` is not a finite number", shown(v)))
        };
        let mass = number("mass", field("mass")?)?;
        let seeds_text = field("seeds")?;
        let seeds = match seeds_text.split_once("..") {
            Some((_, b)) if !b.starts_with('=') => crate::ranges::parse_seeds(seeds_text),
            _ => Err(String::new()),
        }
        .map_err(|_| format!("seeds=`{}` is not a seed range A..B", shown(seeds_text)))?;
        let masses = field("delta_mass")?
            .split(';')
            .map(|v| number("delta_mass", v))
            .collect::<Result<Vec<f64>, String>>()?;
        let controllers = field("controllers")?
            .split(';')
            .map(|v| {
                ControllerArg::value_variants()
                    .iter()
                    .copied()
                    .find(|c| tables::label(*c) == v)
                    .ok_or_else(|| format!("controllers: `{}` is not a controller", shown(v)))
            })
            .collect::<Result<Vec<ControllerArg>, String>>()?;
        let implementation = field("impl")?.to_string();
        let runs_text = field("runs")?;
        let runs = runs_text
            .parse::<usize>()
            .map_err(|_| format!("runs=`{}` is not a whole number", shown(runs_text)))?;
        let shard = match fields.next() {
            None => None,
            Some(f) => {
                let v = f
                    .strip_prefix("shard=")
                    .ok_or_else(|| format!("`{}` where the line ends or has `shard=`", shown(f)))?;
                Some(
                    crate::ranges::parse_shard(v)
                        .map_err(|_| format!("shard=`{}` is not i/n with 1 ≤ i ≤ n", shown(v)))?,
                )
            }
        };
        if let Some(f) = fields.next() {
            return Err(format!("`{}` after the last field", shown(f)));
        }
        let id = Identity {
            version,
            spec,
            scenario,
            mass,
            seeds,
            masses,
            controllers,
            implementation,
            runs,
            shard,
        };
        let expected = (id.seeds.count() as usize)
            .saturating_mul(id.masses.len())
            .saturating_mul(id.controllers.len());
        if id.runs != expected || id.runs as u64 > MAX_RUNS {
            return Err(format!(
                "runs={} but its {} seeds × {} masses × {} controllers make {expected} (at most \
                 {MAX_RUNS})",
                id.runs,
                id.seeds.count(),
                id.masses.len(),
                id.controllers.len()
            ));
        }
        // Written by `line` and nothing else: one spelling per sweep, so lines compare as text.
        if id.line() != line {
            return Err(format!(
                "the line is not in the form quadctl sweep writes: `{}`",
                shown(&id.line())
            ));
        }
        Ok(id)
    }
}

/// Whether the file at `path` was written by `quadctl sweep` or `merge`: it begins with
/// [`LINE_PREFIX`], or with [`HEADER_BEFORE_LINE`] and a newline (a sweep of an older
/// quadctl). Only those bytes are read.
pub fn written_by_sweep(path: &Path) -> bool {
    use std::io::Read;
    let Ok(file) = std::fs::File::open(path) else {
        return false;
    };
    let mut head = Vec::new();
    if file
        .take(HEADER_BEFORE_LINE.len() as u64 + 1)
        .read_to_end(&mut head)
        .is_err()
    {
        return false;
    }
    head.starts_with(LINE_PREFIX.as_bytes()) || head == format!("{HEADER_BEFORE_LINE}\n").as_bytes()
}

/// Refuse to write the sweep's `path` when something other than a sweep's file is there
/// (unless `force`), when it is a directory or special file, or when it is an input.
fn may_write(path: &Path, inputs: &[&Path], force: bool) -> CliResult {
    output::refuse_special(path)?;
    output::not_an_input(path, inputs)?;
    if !force && std::fs::symlink_metadata(path).is_ok() && !written_by_sweep(path) {
        return Err(CliError::usage(format!(
            "`{}` exists and is not a sweep's CSV (it does not begin with `{LINE_PREFIX}`): \
             quadctl sweep replaces only its own files; give another --out, or --force to \
             replace it",
            path.display()
        )));
    }
    Ok(())
}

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
    inputs::same_rotors(&spec, &sc)?;
    crate::windows::warn_short(
        &sc.label,
        &sc.scenario,
        sc.scenario.duration,
        crate::windows::Consequence::same("its summary cells show - and its CSV cells are empty"),
    );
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
    // The same bound as `check --truth-mass`: further off, it is another vehicle.
    let factor = quadctl_host::check::TRUTH_MASS_FACTOR;
    if let Some(dm) = masses
        .iter()
        .find(|dm| dm.is_nan() || mass_nominal + **dm > factor * mass_nominal)
    {
        return Err(CliError::usage(format!(
            "--mass-variation: Δm = {} kg makes a vehicle more than {factor}x its {mass_nominal} kg; \
             keep Δm ≤ {} kg",
            tables::num(*dm),
            tables::num((factor - 1.0) * mass_nominal)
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
    let mut scenario_key = sc.scenario.clone();
    scenario_key.seed = 0;
    scenario_key.plant.delta_mass = 0.0;
    let identity = Identity {
        version: env!("CARGO_PKG_VERSION").to_string(),
        spec: content_hash(&spec.spec),
        scenario: content_hash(&scenario_key),
        mass: mass_nominal,
        seeds: args.seeds,
        masses: masses.clone(),
        controllers: controllers.clone(),
        implementation: factory.implementation.as_str().to_string(),
        runs: total,
        shard: args.shard,
    };
    output::create_dir(&args.out)?;
    let name = match args.shard {
        Some(s) => format!("sweep-{}-of-{}.csv", s.index, s.count),
        None => "sweep.csv".to_string(),
    };
    let path = args.out.join(name);
    // Before flying: a refusal after hours of flights would lose them.
    may_write(&path, &as_paths(&sweep_inputs(&args)), args.force)?;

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

    // Again: a file may have appeared there during the flights.
    may_write(&path, &as_paths(&sweep_inputs(&args)), args.force)?;
    output::emit(
        &csv(
            &identity,
            &outcomes,
            mass_nominal,
            factory.implementation.as_str(),
        ),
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
/// What the sweep reads and must not write over: the spec, the scenario and the spec the
/// scenario's `plant.from_spec` names.
fn sweep_inputs(args: &SweepArgs) -> Vec<std::path::PathBuf> {
    let mut v: Vec<std::path::PathBuf> = args.spec.iter().cloned().collect();
    v.extend(inputs::scenario_files(&args.scenario));
    v
}

fn as_paths(v: &[std::path::PathBuf]) -> Vec<&Path> {
    v.iter().map(|p| p.as_path()).collect()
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
    let r = controller.fly(&scenario, &options).map_err(|e| {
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

fn csv(
    identity: &Identity,
    outcomes: &[Outcome],
    mass_nominal: f64,
    implementation: &str,
) -> String {
    let rotors = outcomes.first().map_or(4, |o| o.metrics.rotor.len());
    let mut s = format!("{}\n{}\n", identity.line(), csv_header(rotors));
    for o in outcomes {
        let m = &o.metrics;
        let _ = write!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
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
            m.degraded(),
            m.tracking.map_or_else(String::new, |t| t.0.to_string()),
            m.tracking.map_or_else(String::new, |t| t.1.to_string()),
        );
        // The rotors past the fourth, last.
        for f in m.rotor.iter().skip(4) {
            let _ = write!(s, ",{f}");
        }
        s.push('\n');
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
        "{:<13} {:>7} {:>9} {:>9}  {:>26}  {:>26}  {:>26}  {:>29}  {:>33}",
        "controller",
        "Δm kg",
        "diverged",
        "degraded",
        "ISE mean / p95 / worst",
        "IAE mean / p95 / worst",
        "E_r mean / p95 / worst",
        "ripple N mean / p95 / worst",
        "tracking RMS cm mean / p95 / worst"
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
                "{:<13} {:>7} {:>9} {:>9}  {:>26}  {:>26}  {:>26}  {:>29}  {:>33}",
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
                cell(&|m| m.ripple),
                cell(&|m| m.tracking.map(|t| 100.0 * t.0))
            );
        }
    }
    let _ = writeln!(
        s,
        "(statistics over the runs that did not diverge, degraded ones included; p95 is the nearest-rank 95th percentile; \
         ripple - when no run flew past {} s; tracking: RMS of |p(t) - s_p(t)| from metrics.tracking_from, - when no run reached it)",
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
