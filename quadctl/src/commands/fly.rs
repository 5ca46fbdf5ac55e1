//! `quadctl fly`: the paper's experiment. Each controller flies the scenario (in parallel);
//! Tables 3 and 4 go to stdout beside the paper's, and `--out` gets one CSV log per run,
//! `metrics.json` (the `--json` object), the SVG Figures 4–9 and `manifest.json`, under a lock
//! ([`crate::outdir`]). A run with degraded samples exits 3 after writing everything.

use std::cell::Cell;
use std::path::Path;

use indicatif::ProgressBar;
use quadctl_sim::{LogRow, RunOptions, RunResult};
use quadctl_spec::{Scenario, Spec};
use rayon::prelude::*;

use crate::cli::{ControllerArg, FlyArgs};
use crate::commands::inputs;
use crate::controllers::{controller_observer, Factory};
use crate::error::{write_error, CliError, CliResult};
use crate::outdir::OutDir;
use crate::output;
use crate::plots::{self, RunSeries};
use crate::report::{FlyReport, RunReport};
use crate::tables::{self, Metrics};

/// Progress units per run.
const UNITS: u64 = 1000;

/// The most memory a `fly` may need for its logs, CSVs and figures, bytes; a longer run is
/// refused up front with the estimate.
pub const MAX_FLY_BYTES: f64 = 2.0 * 1024.0 * 1024.0 * 1024.0;

/// Bytes per logged controller sample and controller: the log row, its CSV text (≈ 70 numbers
/// of up to 24 characters) and the figures' copy of it.
fn bytes_per_sample() -> f64 {
    (std::mem::size_of::<LogRow>() + 70 * 24 + 40 * 8) as f64
}

/// Run `quadctl fly`.
pub fn run(args: FlyArgs) -> CliResult {
    let mut spec = inputs::spec_or_paper(args.spec.as_deref())?;
    if let Some(p) = args.precision {
        spec.spec.precision = p.precision();
    }
    let mut sc = inputs::load_scenario(&args.scenario)?;
    inputs::same_rotors(&spec, &sc)?;
    if let Some(seed) = args.seed {
        sc.scenario.seed = seed;
    }
    let scenario_path = std::path::PathBuf::from(&args.scenario);
    let scenario_source = scenario_source(&args.scenario, &scenario_path);
    if let Some(source) = &scenario_source {
        let dt = sc.scenario.dt;
        if let Some(errors) =
            quadctl_spec::step_error(source, &sc.label, dt, spec.spec.sample_time, &spec.label)
        {
            return Err(inputs::invalid("scenario", &sc.label, &errors, source));
        }
    }
    crate::windows::warn_short(
        &sc.label,
        &sc.scenario,
        sc.scenario.duration,
        crate::windows::Consequence::same("its cells show -, and null in the JSON"),
    );
    let controllers = dedup(&args.controllers);
    let samples = (sc.scenario.duration / spec.spec.sample_time).ceil() + 1.0;
    let estimate = samples * controllers.len() as f64 * bytes_per_sample();
    // NaN (an absurd duration) is refused too.
    if estimate.is_nan() || estimate > MAX_FLY_BYTES {
        // The scenario asks for it: an invalid input (exit 1), not a usage error.
        return Err(CliError::failure(format!(
            "`{}` flies {} s: {samples:.0} samples × {} controllers need about {:.1} GB for the logs, CSVs and figures, more than the {:.0} GB limit; shorten `duration` or use `quadctl sweep` (no logs)",
            sc.label,
            tables::num(sc.scenario.duration),
            controllers.len(),
            estimate / 1e9,
            MAX_FLY_BYTES / 1e9
        )));
    }
    crate::certify::required(&spec)?;
    let factory = Factory::new(&spec, args.implementation)?;
    let mut inputs_list: Vec<&Path> = Vec::new();
    if let Some(p) = args.spec.as_deref() {
        inputs_list.push(p);
    }
    // The scenario file and the spec its `plant.from_spec` names are inputs too.
    let from_spec = scenario_source.as_deref().and_then(|source| {
        quadctl_spec::from_spec_path(source, scenario_path.parent().unwrap_or(Path::new("")))
    });
    if scenario_path.exists() {
        inputs_list.push(&scenario_path);
    }
    if let Some(p) = from_spec.as_deref() {
        inputs_list.push(p);
    }
    let mut out = OutDir::lock(&args.out, &inputs_list)?;
    out.prepare(&file_names(&controllers), args.force)?;

    let bar = output::progress(controllers.len() as u64 * UNITS, args.json, "flying");
    let flights: Vec<CliResult<RunResult>> = controllers
        .par_iter()
        .map(|&c| fly_one(&factory, c, &sc.scenario, &bar))
        .collect();
    bar.finish_and_clear();
    let flights: Vec<(ControllerArg, RunResult)> = controllers
        .iter()
        .copied()
        .zip(flights)
        .map(|(c, r)| r.map(|r| (c, r)))
        .collect::<CliResult<_>>()?;

    let implementation = factory.implementation.as_str();
    let metrics: Vec<(ControllerArg, Metrics)> =
        flights.iter().map(|(c, r)| (*c, metrics_of(r))).collect();
    let report = FlyReport {
        spec: spec.spec.name.clone(),
        scenario: sc.scenario.name.clone(),
        duration: sc.scenario.duration,
        tracking_from: sc.scenario.metrics.tracking_from,
        runs: metrics
            .iter()
            .map(|(c, m)| RunReport::new(*c, implementation, sc.scenario.seed, m))
            .collect(),
    };
    let reasons: Vec<Option<(f64, &str)>> = flights
        .iter()
        .map(|(_, r)| {
            r.diverged.then(|| {
                let why = r.reason.as_deref().unwrap_or("unknown reason");
                (r.metrics.t_end, why)
            })
        })
        .collect();
    let degraded = degraded_warnings(&metrics, &reasons);

    let series: Vec<RunSeries> = flights
        .iter()
        .map(|(c, r)| series(*c, r, &spec.spec, &sc.scenario))
        .collect();
    let figures = plots::render_all(&series).map_err(CliError::failure)?;
    let mut names: Vec<String> = flights.iter().map(|(c, _)| log_name(*c)).collect();
    names.push("metrics.json".into());
    names.extend(figures.iter().map(|(n, _)| n.to_string()));
    debug_assert_eq!(names, file_names(&controllers));
    out.begin(&names, args.force)?;
    for (c, r) in &flights {
        let mut csv = Vec::new();
        let name = log_name(*c);
        quadctl_sim::write_csv(&r.log, &mut csv).map_err(|e| write_error(&out.path(&name), &e))?;
        out.write(&name, &csv)?;
    }
    out.write("metrics.json", report.to_json().as_bytes())?;
    for (name, svg) in &figures {
        out.write(name, svg.as_bytes())?;
    }
    let removed = out.finish(vec![
        ("spec".into(), spec.label.clone()),
        ("scenario".into(), sc.label.clone()),
        ("seed".into(), sc.scenario.seed.to_string()),
        ("implementation".into(), implementation.into()),
        (
            "controllers".into(),
            controllers
                .iter()
                .map(|c| tables::label(*c))
                .collect::<Vec<_>>()
                .join(","),
        ),
    ])?;
    for gone in removed {
        diag!(
            "note: removed `{gone}` of the previous run in {}",
            args.out.display()
        );
    }

    if args.json {
        output::stdout(&report.to_json())?;
        return degraded.map_or(Ok(()), Err);
    }
    let mut text = format!(
        "quadctl fly: spec `{}`, scenario `{}` ({} s, seed {}), {} implementation\n\n",
        spec.label,
        sc.label,
        tables::num(sc.scenario.duration),
        sc.scenario.seed,
        implementation
    );
    text.push_str(&tables::render(
        &metrics,
        sc.is_paper,
        sc.scenario.metrics.tracking_from,
    ));
    if !sc.is_paper {
        text.push_str(&format!(
            "(the paper's numbers are for its own scenario; not shown for `{}`)\n",
            sc.label
        ));
    }
    text.push('\n');
    text.push_str(&tables::render_samples(&metrics));
    text.push_str(&format!(
        "\nwrote {}, metrics.json, {} and manifest.json to {}\n",
        plural(flights.len(), "CSV log"),
        plural(figures.len(), "SVG figure"),
        args.out.display()
    ));
    output::stdout(&text)?;
    degraded.map_or(Ok(()), Err)
}

/// The text of a scenario file (`None` for a built-in scenario), read again as it was loaded.
fn scenario_source(arg: &str, path: &Path) -> Option<String> {
    if matches!(arg, "paper" | "takeoff") {
        return None;
    }
    inputs::read_text("scenario", path).ok()
}

/// The files a run of `controllers` writes, manifest aside (the figures as
/// [`plots::render_all`] draws them: 4–8 always, 9 with an adaptive run).
fn file_names(controllers: &[ControllerArg]) -> Vec<String> {
    let mut names: Vec<String> = controllers.iter().map(|c| log_name(*c)).collect();
    names.push("metrics.json".into());
    for f in [
        "fig4_trajectory.svg",
        "fig5_position.svg",
        "fig6_euler.svg",
        "fig7_thrust.svg",
        "fig8_disturbances.svg",
    ] {
        names.push(f.into());
    }
    if controllers.contains(&ControllerArg::Astsmdo) {
        names.push("fig9_adaptive_gains.svg".into());
    }
    names
}

/// `1 CSV log`, `4 CSV logs`.
pub fn plural(n: usize, what: &str) -> String {
    format!("{n} {what}{}", if n == 1 { "" } else { "s" })
}

/// One warning line per degraded or diverged run on stderr, and the exit-3 error if any run
/// was either. `diverged[i]` is when and why run i diverged, if it did: a flight that left
/// the envelope is no measurement of the controller, whatever its samples say.
pub fn degraded_warnings(
    runs: &[(ControllerArg, Metrics)],
    diverged: &[Option<(f64, &str)>],
) -> Option<CliError> {
    debug_assert_eq!(runs.len(), diverged.len());
    let mut n = 0;
    for ((c, m), reason) in runs.iter().zip(diverged) {
        if let Some((t, why)) = reason {
            diag!(
                "warning: {} DIVERGED at t = {t:.2} s: {why}; its metrics are not the controller's",
                tables::title(*c),
            );
        }
        if m.degraded() {
            let k = &m.counts;
            diag!(
                "warning: {} is DEGRADED: of {} samples, {} failed solves, {} invalid measurements, \
                 {} bad previews ({} iteration-limit hits, {} clipped commands); its metrics are not \
                 the controller's",
                tables::title(*c),
                k.samples,
                k.failed_solves,
                k.invalid_measurements,
                k.invalid_previews,
                k.iteration_limits,
                k.clipped
            );
        }
        if m.degraded() || reason.is_some() {
            n += 1;
        }
    }
    (n > 0).then(|| {
        CliError::degraded(format!(
            "{} of {} diverged or degraded (more than {} % of the samples failed or invalid); exit {}",
            n,
            plural(runs.len(), "run"),
            quadctl_sim::DEGRADED_FRACTION * 100.0,
            crate::error::EXIT_DEGRADED
        ))
    })
}

/// The controllers in the order given, each once.
pub fn dedup(list: &[ControllerArg]) -> Vec<ControllerArg> {
    let mut out = Vec::with_capacity(list.len());
    for c in list {
        if !out.contains(c) {
            out.push(*c);
        }
    }
    out
}

/// Fly one controller with its log and a share of the progress bar.
fn fly_one(
    factory: &Factory,
    c: ControllerArg,
    scenario: &Scenario,
    bar: &ProgressBar,
) -> CliResult<RunResult> {
    let mut controller = factory.build(controller_observer(c))?;
    let done = Cell::new(0u64);
    let progress = |fraction: f64| {
        let now = (fraction.clamp(0.0, 1.0) * UNITS as f64) as u64;
        if now > done.get() {
            bar.inc(now - done.get());
            done.set(now);
        }
    };
    let options = RunOptions {
        log: true,
        progress: Some(&progress),
        duration: None,
    };
    let result = controller.fly(scenario, &options).map_err(|e| {
        CliError::failure(format!(
            "cannot fly `{}` with {}: {e}",
            scenario.name,
            tables::title(c)
        ))
    })?;
    bar.inc(UNITS.saturating_sub(done.get()));
    Ok(result)
}

/// The tables' metrics of a run.
pub fn metrics_of(r: &RunResult) -> Metrics {
    let m = &r.metrics;
    Metrics {
        ise: m.ise,
        iae: m.iae,
        er: m.er,
        rotor: m.rotor,
        ripple: m.ripple_measured(),
        tracking: m.tracking_measured(),
        diverged: r.diverged,
        counts: m.counts,
    }
}

/// `mpc.csv`, `mpc_smdo.csv`, ...
fn log_name(c: ControllerArg) -> String {
    format!("{}.csv", tables::label(c).replace('+', "_"))
}

/// What the figures need of a run. D_t = (m+Δm)·d_t against D̂_t = m·d̂_t (true mass against the
/// controller's), D_r = J·d_r against D̂_r = J·d̂_r (the plant's J against the spec's).
fn series(c: ControllerArg, r: &RunResult, spec: &Spec, scenario: &Scenario) -> RunSeries {
    let m_true = scenario.plant.mass + scenario.plant.delta_mass;
    let m_nom = spec.vehicle.mass;
    let (j_true, j_nom) = (scenario.plant.inertia, spec.vehicle.inertia);
    let scale = |k: [f64; 3], v: [f64; 3]| [k[0] * v[0], k[1] * v[1], k[2] * v[2]];
    let log = &r.log;
    RunSeries {
        label: tables::title(c),
        t: log.iter().map(|row| row.t).collect(),
        position: log.iter().map(|row| row.p).collect(),
        setpoint: log.iter().map(|row| row.setpoint).collect(),
        euler: log.iter().map(|row| row.eta).collect(),
        thrust: log.iter().map(|row| row.f).collect(),
        dist_t: log.iter().map(|row| scale([m_true; 3], row.d_t)).collect(),
        dist_t_hat: log
            .iter()
            .map(|row| scale([m_nom; 3], row.d_hat_t))
            .collect(),
        dist_r: log.iter().map(|row| scale(j_true, row.d_r)).collect(),
        dist_r_hat: log.iter().map(|row| scale(j_nom, row.d_hat_r)).collect(),
        gain_t: log.iter().map(|row| row.alpha1_t).collect(),
        gain_r: log.iter().map(|row| row.alpha1_r).collect(),
        adaptive: c == ControllerArg::Astsmdo,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The figures' disturbances are forces and moments: D_t = (m+Δm)·d_t with the plant's
    /// mass, D̂_t = m·d̂_t with the spec's, D_r = J·d_r and D̂_r = J·d̂_r per axis.
    #[test]
    fn series_scales_disturbances_by_the_right_masses_and_inertias() {
        let spec = Spec::paper();
        let mut scenario = Scenario::paper();
        scenario.plant.delta_mass = 2.0;
        scenario.plant.inertia = [0.5, 0.25, 2.0];
        let row = LogRow {
            t: 0.5,
            d_t: [1.0, -1.0, 2.0],
            d_hat_t: [1.0, 1.0, 1.0],
            d_r: [1.0; 3],
            d_hat_r: [1.0; 3],
            ..LogRow::default()
        };
        let r = RunResult {
            metrics: Default::default(),
            diverged: false,
            reason: None,
            log: vec![row],
        };
        let s = series(ControllerArg::Astsmdo, &r, &spec, &scenario);
        let m = spec.vehicle.mass;
        assert_eq!(s.dist_t[0], [m + 2.0, -(m + 2.0), 2.0 * (m + 2.0)]);
        assert_eq!(s.dist_t_hat[0], [m; 3]);
        assert_eq!(s.dist_r[0], [0.5, 0.25, 2.0]);
        assert_eq!(s.dist_r_hat[0], spec.vehicle.inertia);
        assert!(s.adaptive && s.label == "MPC+ASTSMDO");
    }

    #[test]
    fn dedup_keeps_the_first_of_each() {
        use ControllerArg::*;
        assert_eq!(
            dedup(&[Smdo, Mpc, Smdo, Astsmdo, Mpc]),
            vec![Smdo, Mpc, Astsmdo]
        );
    }
}
