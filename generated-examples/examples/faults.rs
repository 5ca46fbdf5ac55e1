//! The fault study: the four controllers of `specs/paper.toml` (MPC alone and with
//! SMDO, STSMDO, ASTSMDO, switched by `Core::set_observer`) fly the paper's scenario under one
//! fault at a time, several wind seeds each, and a Markdown table of the means is printed.
//!
//! `cargo run --release -p generated-examples --example faults [-- SECONDS [SEEDS]]`
//! (defaults: the scenario's 100 s, 5 seeds 1..=5). Metrics are the paper's (ISE, IAE, E_r),
//! averaged over the runs that did not diverge; a diverged run counts in its column and its
//! first reason is listed under the table.

use std::sync::Mutex;

use generated_examples::paper;
use quadctl_runtime::ObserverKind;
use quadctl_sim::{run, RunOptions, RunResult};
use quadctl_spec::{RotorFault, Scenario};

/// One fault: a name and what it changes in the paper scenario.
struct Case {
    name: &'static str,
    apply: fn(&mut Scenario),
}

/// Rotor 1 at `efficiency` from t = 50 s (half-way through the paper's 100 s).
fn rotor(efficiency: f64) -> impl Fn(&mut Scenario) {
    move |s| {
        s.faults.rotor = Some(RotorFault {
            rotor: 1,
            efficiency,
            time: 50.0,
        })
    }
}

/// The faults studied, each alone on top of the paper's flight (7 kg truth, Dryden gusts).
fn cases() -> Vec<Case> {
    vec![
        Case {
            name: "none (paper: 7 kg, gusts ×1)",
            apply: |_| {},
        },
        Case {
            name: "rotor 1 at 70 % from 50 s",
            apply: |s| rotor(0.7)(s),
        },
        Case {
            name: "rotor 1 at 50 % from 50 s",
            apply: |s| rotor(0.5)(s),
        },
        Case {
            name: "rotor 1 at 10 % from 50 s",
            apply: |s| rotor(0.1)(s),
        },
        Case {
            name: "noise p σ 0.02 m",
            apply: |s| s.faults.noise[0] = 0.02,
        },
        Case {
            name: "noise v σ 0.05 m/s",
            apply: |s| s.faults.noise[1] = 0.05,
        },
        Case {
            name: "noise η σ 0.005 rad",
            apply: |s| s.faults.noise[2] = 0.005,
        },
        Case {
            name: "noise ω σ 0.02 rad/s",
            apply: |s| s.faults.noise[3] = 0.02,
        },
        Case {
            name: "noise on p, v, η, ω together",
            apply: |s| s.faults.noise = [0.02, 0.05, 0.005, 0.02],
        },
        Case {
            name: "delay 1 sample",
            apply: |s| s.faults.delay_samples = 1,
        },
        Case {
            name: "delay 2 samples",
            apply: |s| s.faults.delay_samples = 2,
        },
        Case {
            name: "delay 3 samples",
            apply: |s| s.faults.delay_samples = 3,
        },
        Case {
            name: "gusts ×3",
            apply: |s| s.faults.gust_scale = 3.0,
        },
        Case {
            name: "mass 5 kg (Δm 0)",
            apply: |s| s.plant.delta_mass = 0.0,
        },
        Case {
            name: "mass 6 kg (Δm 1)",
            apply: |s| s.plant.delta_mass = 1.0,
        },
        Case {
            name: "mass 8 kg (Δm 3)",
            apply: |s| s.plant.delta_mass = 3.0,
        },
        Case {
            name: "mass 9 kg (Δm 4)",
            apply: |s| s.plant.delta_mass = 4.0,
        },
    ]
}

/// The paper's row labels, MPC alone first.
fn label(kind: ObserverKind) -> &'static str {
    match kind {
        ObserverKind::None => "MPC",
        ObserverKind::Smdo => "MPC+SMDO",
        ObserverKind::Stsmdo => "MPC+STSMDO",
        ObserverKind::Astsmdo => "MPC+ASTSMDO",
    }
}

const KINDS: [ObserverKind; 4] = [
    ObserverKind::None,
    ObserverKind::Smdo,
    ObserverKind::Stsmdo,
    ObserverKind::Astsmdo,
];

/// One flight of `case` with observer `kind` and wind seed `seed`.
fn fly(case: &Case, kind: ObserverKind, seed: u64, seconds: Option<f64>) -> RunResult {
    let mut scenario = Scenario::paper();
    scenario.seed = seed;
    (case.apply)(&mut scenario);
    let mut controller = paper::controller();
    controller.set_observer(kind);
    let options = RunOptions {
        duration: seconds,
        ..RunOptions::default()
    };
    match run(&mut controller, &scenario, &options) {
        Ok(r) => r,
        Err(e) => RunResult {
            metrics: Default::default(),
            diverged: true,
            reason: Some(format!("the run could not start: {e}")),
            log: Vec::new(),
        },
    }
}

/// Mean of the values, or `None` when there are none.
fn mean(values: impl Iterator<Item = f64>) -> Option<f64> {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    (n > 0).then(|| sum / n as f64)
}

fn cell(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "—".to_string(), |v| format!("{v:.digits$}"))
}

fn main() {
    let mut args = std::env::args().skip(1);
    let seconds = args.next().and_then(|s| s.parse::<f64>().ok());
    let seeds = args
        .next()
        .and_then(|s| s.parse::<u64>().ok())
        .unwrap_or(5)
        .max(1);
    let cases = cases();
    // Every (case, kind, seed), flown by two workers (the development machine has two cores).
    let jobs: Vec<(usize, usize, u64)> = (0..cases.len())
        .flat_map(|c| (0..KINDS.len()).flat_map(move |k| (1..=seeds).map(move |s| (c, k, s))))
        .collect();
    let next = Mutex::new(0usize);
    let results = Mutex::new(vec![Vec::new(); cases.len() * KINDS.len()]);
    let workers = std::thread::available_parallelism().map_or(1, |n| n.get().min(2));
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| loop {
                let job = {
                    let mut n = next.lock().unwrap_or_else(|e| e.into_inner());
                    let j = jobs.get(*n).copied();
                    *n += 1;
                    j
                };
                let Some((c, k, seed)) = job else { break };
                let r = fly(&cases[c], KINDS[k], seed, seconds);
                let mut all = results.lock().unwrap_or_else(|e| e.into_inner());
                all[c * KINDS.len() + k].push((seed, r));
            });
        }
    });
    let results = results.into_inner().unwrap_or_else(|e| e.into_inner());

    let duration = seconds.unwrap_or(Scenario::paper().duration);
    println!(
        "Paper scenario, {duration} s, seeds 1..={seeds}, controllers of specs/paper.toml \
         (generated). Means over the runs that did not diverge."
    );
    println!();
    println!(
        "| fault | controller | ISE (m²·s) | IAE (m·s) | E_r (N·s) | max error (m) | diverged |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|");
    let mut reasons = Vec::new();
    for (c, case) in cases.iter().enumerate() {
        for (k, &kind) in KINDS.iter().enumerate() {
            let runs = &results[c * KINDS.len() + k];
            let ok = || {
                runs.iter()
                    .filter(|(_, r)| !r.diverged)
                    .map(|(_, r)| &r.metrics)
            };
            let diverged: Vec<_> = runs.iter().filter(|(_, r)| r.diverged).collect();
            let worst = ok()
                .map(|m| m.max_error)
                .fold(None, |a: Option<f64>, v| Some(a.map_or(v, |a| a.max(v))));
            println!(
                "| {} | {} | {} | {} | {} | {} | {}/{} |",
                case.name,
                label(kind),
                cell(mean(ok().map(|m| m.ise)), 3),
                cell(mean(ok().map(|m| m.iae)), 3),
                cell(mean(ok().map(|m| m.er)), 0),
                cell(worst, 3),
                diverged.len(),
                runs.len()
            );
            if let Some((seed, r)) = diverged.iter().min_by_key(|(s, _)| *s) {
                reasons.push(format!(
                    "- {}, {}, seed {seed}: {}",
                    case.name,
                    label(kind),
                    r.reason.as_deref().unwrap_or("no reason given")
                ));
            }
        }
    }
    if !reasons.is_empty() {
        println!();
        println!("Diverged runs (first seed of each row):");
        for r in reasons {
            println!("{r}");
        }
    }
}
