//! Per-sample solver iterations and times of the take-off's QPs, warm and cold, worst first:
//!
//! `cargo run --release -p quadctl-bench --example qp_worst [-- SECONDS [TOP]]`

use std::time::Instant;

use quadctl_bench::qp_replay::{record_takeoff, QpReplay};
use quadctl_runtime::{MpcLaw, SolveStatus};

fn iterations(s: SolveStatus) -> String {
    match s {
        SolveStatus::Optimal { active, iterations } => format!("{iterations} it, {active} active"),
        other => format!("{other:?}"),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seconds = args.get(1).and_then(|s| s.parse().ok());
    let top: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(12);
    let flight = match record_takeoff(seconds) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    for cold in [false, true] {
        let mut replay = QpReplay::new(&flight, cold);
        let mut rows = Vec::new();
        for pass in 0..5 {
            MpcLaw::reset(replay.law_mut());
            for i in 0..replay.len() {
                if cold {
                    MpcLaw::reset(replay.law_mut());
                }
                let t0 = Instant::now();
                let r = replay.solve_at(i);
                let ns = t0.elapsed().as_nanos() as f64;
                if pass == 0 {
                    rows.push((i, ns, r.map(|(_, s)| s)));
                } else if let Some(row) = rows.get_mut(i) {
                    row.1 = row.1.min(ns);
                }
            }
        }
        let mut sorted = rows.clone();
        sorted.sort_by(|a, b| b.1.total_cmp(&a.1));
        println!(
            "{} ({} samples):",
            if cold { "cold" } else { "warm" },
            rows.len()
        );
        for (i, ns, s) in sorted.iter().take(top) {
            println!(
                "  sample {i:5}: {:9.0} ns  {}",
                ns,
                s.map_or("-".into(), iterations)
            );
        }
        let first: Vec<_> = rows
            .iter()
            .take(20)
            .map(|(_, ns, s)| format!("{ns:.0}ns/{}", s.map_or("-".into(), iterations)))
            .collect();
        println!("  first 20: {first:?}");
    }
}
