//! `quadctl wind`: the Dryden gusts alone, as CSV `t,u,v,w` in m/s along the model's axes.
//! Defaults are the built-in paper scenario's wind; the scale lengths and intensities in use go
//! to stderr.

use quadctl_sim::dryden::WindField;
use quadctl_spec::{Scenario, WindModel};

use crate::cli::{WindArgs, WindModelArg};
use crate::error::{CliError, CliResult};
use crate::output::Sink;

/// The most samples one `wind` call writes (1e8 rows ≈ 4 GB of CSV).
const MAX_SAMPLES: f64 = 1e8;

/// Run `quadctl wind`.
pub fn run(args: WindArgs) -> CliResult {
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
    if !(duration.is_finite() && duration >= 0.0) {
        return Err(CliError::usage(format!(
            "--duration {duration}: give a number of seconds ≥ 0"
        )));
    }
    if !(dt.is_finite() && dt > 0.0) {
        return Err(CliError::usage(format!(
            "--dt {dt}: give a step in seconds > 0, e.g. 0.01"
        )));
    }
    let samples = (duration / dt).floor() + 1.0;
    if samples > MAX_SAMPLES {
        return Err(CliError::usage(format!(
            "--duration {duration} --dt {dt} makes {samples:.0} rows, more than {MAX_SAMPLES:.0}; use a larger --dt"
        )));
    }
    let mut field = WindField::new(&wind, 1.0, dt, seed)
        .map_err(|e| CliError::usage(format!("wind: {e}; check the options")))?;
    let tb = *field.turbulence();
    eprintln!(
        "Dryden {}: altitude {} m, W20 {} m/s, airspeed {} m/s, seed {seed}",
        wind.model.as_str(),
        wind.altitude,
        wind.w20,
        wind.airspeed
    );
    eprintln!(
        "  scale lengths L_u, L_v, L_w = {:.3}, {:.3}, {:.3} m",
        tb.length[0], tb.length[1], tb.length[2]
    );
    eprintln!(
        "  intensities sigma_u, sigma_v, sigma_w = {:.4}, {:.4}, {:.4} m/s",
        tb.sigma[0], tb.sigma[1], tb.sigma[2]
    );

    // The rows go to a temporary file renamed onto `-o` at the end (a killed run leaves the
    // old file whole).
    let mut sink = Sink::open(args.output.as_deref())?;
    sink.write("t,u,v,w\n")?;
    let mut line = String::with_capacity(96);
    for k in 0..samples as u64 {
        let g = field.gust();
        if !g.iter().all(|x| x.is_finite()) {
            // Never NaN in the output: the temporary file is dropped, an earlier `-o` file stays.
            return Err(CliError::usage(format!(
                "wind: the gusts are not finite at t = {} s with these options (altitude {} m, \
                 W20 {} m/s, airspeed {} m/s); use values of the Dryden model's range",
                k as f64 * dt,
                wind.altitude,
                wind.w20,
                wind.airspeed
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
