//! `quadctl wind`: the Dryden gusts alone, as CSV `t,u,v,w` in m/s along the model's axes.
//! Defaults are the built-in paper scenario's wind; the scale lengths and intensities in use go
//! to stderr.

use quadctl_sim::dryden::WindField;
use quadctl_spec::{Scenario, WindModel};

use crate::cli::{WindArgs, WindModelArg};
use crate::error::{CliError, CliResult};
use crate::output::{self, Sink};

/// The most samples one `wind` call writes (1e8 rows ≈ 4 GB of CSV).
const MAX_SAMPLES: f64 = 1e8;
/// `--altitude`, m: above 0, at most 100 km (the Dryden forms' high-altitude tables end far
/// below).
const ALTITUDE: (f64, f64) = (0.0, 1e5);
/// `--w20`, m/s: at most 200 (well past any recorded surface wind).
const W20: (f64, f64) = (0.0, 200.0);
/// `--airspeed`, m/s: the scenario's `wind.airspeed` range (below 0.1 the filters' time
/// constants overflow).
const AIRSPEED: (f64, f64) = (0.1, 1000.0);

/// A number of the command line in its range, or a usage error naming the option and range.
fn bounded(option: &str, x: Option<f64>, (lo, hi): (f64, f64), open_low: bool) -> CliResult {
    let Some(x) = x else { return Ok(()) };
    let ok = x.is_finite() && (x > lo || (!open_low && x == lo)) && x <= hi;
    if ok {
        return Ok(());
    }
    let low = if open_low { "(" } else { "[" };
    Err(CliError::usage(format!(
        "{option} {}: give a value in {low}{lo}, {hi}]",
        crate::tables::num(x)
    )))
}

/// How the output begins: what tells an earlier `wind` output from anyone else's file.
const HEADER: &str = "t,u,v,w\n";

/// Run `quadctl wind`.
pub fn run(args: WindArgs) -> CliResult {
    bounded("--altitude", args.altitude, ALTITUDE, true)?;
    bounded("--w20", args.w20, W20, false)?;
    bounded("--airspeed", args.airspeed, AIRSPEED, false)?;
    let paper = Scenario::paper();
    let mut wind = paper.wind.clone();
    if let Some(h) = args.altitude {
        wind.altitude = h;
    }
    if let Some(w) = args.w20 {
        wind.w20 = w;
    }
    if let Some(v) = args.airspeed {
        wind.airspeed = v;
    }
    wind.model = match args.model {
        Some(WindModelArg::Mil8785c) => WindModel::Dryden8785c,
        Some(WindModelArg::Mil1797) => WindModel::Dryden1797,
        // The paper scenario's form, or 8785C if it has none: this command is about the gusts.
        None if wind.model == WindModel::None => WindModel::Dryden8785c,
        None => wind.model,
    };
    let duration = args.duration.unwrap_or(paper.duration);
    let dt = args.dt.unwrap_or(paper.dt);
    let seed = args.seed.unwrap_or(paper.seed);
    let num = crate::tables::num;
    if !(duration.is_finite() && duration >= 0.0) {
        return Err(CliError::usage(format!(
            "--duration {}: give a number of seconds ≥ 0",
            num(duration)
        )));
    }
    if !(dt.is_finite() && dt > 0.0) {
        return Err(CliError::usage(format!(
            "--dt {}: give a step in seconds > 0, e.g. 0.01",
            num(dt)
        )));
    }
    let samples = (duration / dt).floor() + 1.0;
    if samples.is_nan() || samples > MAX_SAMPLES {
        return Err(CliError::usage(format!(
            "--duration {} --dt {} makes {} rows, more than {MAX_SAMPLES:e}; use a larger --dt or a shorter --duration",
            num(duration),
            num(dt),
            num(samples)
        )));
    }
    let mut field = WindField::new(&wind, 1.0, dt, seed)
        .map_err(|e| CliError::usage(format!("wind: {e}; check the options")))?;
    // The output is checked (a device, FIFO or directory refused, anyone else's file too)
    // before anything is said.
    if let Some(out) = args.output.as_deref() {
        output::refuse_foreign(out, HEADER, args.force, "an earlier `quadctl wind` output")?;
    }
    let mut sink = Sink::open(args.output.as_deref())?;
    let tb = *field.turbulence();
    diag!(
        "Dryden {}: altitude {} m, W20 {} m/s, airspeed {} m/s, seed {seed}",
        wind.model.as_str(),
        num(wind.altitude),
        num(wind.w20),
        num(wind.airspeed)
    );
    diag!(
        "  scale lengths L_u, L_v, L_w = {:.3}, {:.3}, {:.3} m",
        tb.length[0],
        tb.length[1],
        tb.length[2]
    );
    diag!(
        "  intensities sigma_u, sigma_v, sigma_w = {:.4}, {:.4}, {:.4} m/s",
        tb.sigma[0],
        tb.sigma[1],
        tb.sigma[2]
    );

    // The rows go to a temporary file renamed onto `-o` at the end (an interrupted or killed
    // run leaves the old file whole).
    sink.write(HEADER)?;
    let mut line = String::with_capacity(96);
    for k in 0..samples as u64 {
        let g = field.gust();
        if !g.iter().all(|x| x.is_finite()) {
            // Never NaN in the output: the temporary file is dropped, an earlier `-o` file stays.
            return Err(CliError::usage(format!(
                "wind: the gusts are not finite at t = {} s with these options (altitude {} m, \
                 W20 {} m/s, airspeed {} m/s); use values of the Dryden model's range",
                num(k as f64 * dt),
                num(wind.altitude),
                num(wind.w20),
                num(wind.airspeed)
            )));
        }
        line.clear();
        use std::fmt::Write as _;
        let _ = writeln!(line, "{},{},{},{}", k as f64 * dt, g[0], g[1], g[2]);
        sink.write(&line)?;
        if sink.closed() {
            break;
        }
        field.advance();
    }
    sink.finish()
}
