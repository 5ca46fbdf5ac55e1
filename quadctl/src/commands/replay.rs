//! `quadctl replay`: recorded measurements (JSON lines) through a controller, offline.
//!
//! In: `{"t": s, "p": [3], "v": [3], "eta": [3], "omega": [3]}` with an optional
//! `"preview": [[x, y, z], ...]` (without it, the scenario's trajectory gives s_p(t + i·Ts),
//! i = 0..=H_p). Out: one object per input line (see [`OutLine`]). The controller's state
//! carries over from line to line, as in flight; blank lines are skipped. A line that does not
//! parse stops the replay (the state after it would be meaningless) with exit 1.

use std::io::BufRead;

use quadctl_runtime::{Command, Measurement, SubsystemDiagnostics};
use quadctl_sim::{AnyTrajectory, LogRow, Trajectory};
use serde::{Deserialize, Serialize};

use crate::cli::ReplayArgs;
use crate::commands::inputs;
use crate::controllers::Factory;
use crate::error::{read_error, CliError, CliResult};
use crate::output::Sink;

/// One input line.
#[derive(Debug, Deserialize)]
struct InLine {
    t: f64,
    p: [f64; 3],
    v: [f64; 3],
    eta: [f64; 3],
    omega: [f64; 3],
    #[serde(default)]
    preview: Option<Vec<[f64; 3]>>,
}

/// One output line.
#[derive(Debug, Serialize)]
struct OutLine {
    t: f64,
    translation: OutSubsystem,
    rotation: OutSubsystem,
    eta_c: [f64; 3],
    thrust: f64,
    moment: [f64; 3],
    w_cmd: [f64; 4],
    status: String,
}

/// One subsystem's diagnostics.
#[derive(Debug, Serialize)]
struct OutSubsystem {
    du: [f64; 3],
    u_mpc: [f64; 3],
    d_hat: [f64; 3],
}

impl From<&SubsystemDiagnostics> for OutSubsystem {
    fn from(d: &SubsystemDiagnostics) -> Self {
        OutSubsystem {
            du: d.du,
            u_mpc: d.u_mpc,
            d_hat: d.d_hat,
        }
    }
}

impl OutLine {
    fn new(t: f64, c: &Command) -> Self {
        // The same status token as the simulator's log (`ok`, `invalid_measurement`, `t_…`, `r_…`).
        let status = LogRow {
            command_status: c.status,
            status_t: c.translation.status,
            status_r: c.rotation.status,
            ..LogRow::default()
        }
        .status_token();
        OutLine {
            t,
            translation: (&c.translation).into(),
            rotation: (&c.rotation).into(),
            eta_c: c.eta_c,
            thrust: c.thrust,
            moment: c.moment,
            w_cmd: c.w_cmd,
            status,
        }
    }
}

/// Run `quadctl replay`.
pub fn run(args: ReplayArgs) -> CliResult {
    let spec = inputs::spec_or_paper(args.spec.as_deref())?;
    let scenario = inputs::load_scenario(&args.scenario)?;
    let kind = match args.observer {
        None => quadctl_runtime::ObserverKind::from(spec.spec.observer.kind),
        Some(o) => quadctl_runtime::ObserverKind::from(o.kind()),
    };
    let factory = Factory::new(&spec.spec, &spec.label, args.implementation)?;
    if let Some(note) = &factory.note {
        eprintln!("{note}");
    }
    let mut controller = factory.build(kind)?;
    let trajectory = AnyTrajectory::from_spec(&scenario.scenario.trajectory);
    let (ts, hp) = (controller.sample_time(), controller.preview_len());

    let label = args.input.display().to_string();
    let reader: Box<dyn BufRead> = if args.input.as_os_str() == "-" {
        Box::new(std::io::stdin().lock())
    } else if args.input.is_dir() {
        return Err(CliError::usage(format!(
            "--input `{label}` is a directory; give a JSON-lines file"
        )));
    } else {
        let file =
            std::fs::File::open(&args.input).map_err(|e| read_error("input", &args.input, &e))?;
        Box::new(std::io::BufReader::new(file))
    };
    let mut sink = Sink::open(None)?;
    let mut preview = Vec::with_capacity(hp + 1);
    for (i, line) in reader.lines().enumerate() {
        let line =
            line.map_err(|e| CliError::failure(format!("{label}:{}: cannot read: {e}", i + 1)))?;
        if line.trim().is_empty() {
            continue;
        }
        let input: InLine = serde_json::from_str(&line).map_err(|e| {
            CliError::failure(format!(
                "{label}:{}:{}: {e}; each line is {{\"t\": s, \"p\": [3], \"v\": [3], \"eta\": [3], \"omega\": [3]}} \
                 with an optional \"preview\": [[x, y, z], ...]",
                i + 1,
                e.column()
            ))
        })?;
        let m = Measurement {
            p: input.p,
            v: input.v,
            eta: input.eta,
            omega: input.omega,
        };
        let command = match &input.preview {
            Some(p) => controller.step(&m, p),
            None => {
                trajectory.preview(input.t, ts, hp, &mut preview);
                controller.step(&m, &preview)
            }
        };
        let mut text = serde_json::to_string(&OutLine::new(input.t, &command)).map_err(|e| {
            CliError::failure(format!("cannot encode the output of line {}: {e}", i + 1))
        })?;
        text.push('\n');
        sink.write(&text)?;
        if sink.closed() {
            break;
        }
    }
    sink.finish()
}
