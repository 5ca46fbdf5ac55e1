//! The scaling study: writes `docs/scaling.csv` and `docs/scaling.svg`.
//!
//! `cargo run --release -p quadctl-bench --example scaling [-- --kernel] [--unconstrained-only]`
//! (`-- --replot` redraws the SVG from the committed CSV).
//!
//! By default every size's generated controller is compiled as its own crate (probes under
//! `target/quadctl-bench-scaling/`), so the step time is the real generated step and the
//! build time is real; `--kernel` times an in-process stand-in of the same size instead (a
//! lower bound, no build time). Takes a few minutes with probes.

use std::path::Path;

use quadctl_bench::{scaling, ScalingOptions};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .unwrap_or(Path::new("."))
        .to_path_buf();
    let docs = root.join("docs");
    if args.iter().any(|a| a == "--replot") {
        // Redraw docs/scaling.svg from docs/scaling.csv.
        let csv = std::fs::read_to_string(docs.join("scaling.csv")).unwrap_or_default();
        let written = quadctl_bench::ScalingReport::from_csv(&csv)
            .ok_or_else(|| "docs/scaling.csv does not parse".to_string())
            .and_then(|r| r.to_svg().map_err(|e| e.to_string()))
            .and_then(|svg| {
                std::fs::write(docs.join("scaling.svg"), svg).map_err(|e| e.to_string())
            });
        if let Err(e) = written {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
        return;
    }
    let options = ScalingOptions {
        probes: (!args.iter().any(|a| a == "--kernel"))
            .then(|| root.join("target").join("quadctl-bench-scaling")),
        constrained: !args.iter().any(|a| a == "--unconstrained-only"),
        ..ScalingOptions::default()
    };
    let report = match scaling(&options) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    println!(
        "{:<14} {:>4} {:>4} {:>8} {:>10} {:>11} {:>8} {:>7} {:>6} {:>7} {:>8} {:>8} {:>8} {:>7}",
        "spec",
        "hp",
        "hu",
        "method",
        "gen ns",
        "ref ns",
        "ref/gen",
        "act gen",
        "fallbk",
        "act ref",
        "const B",
        "gen ms",
        "build ms",
        "stack"
    );
    for r in &report.rows {
        println!(
            "{:<14} {:>4} {:>4} {:>8} {:>10.0} {:>11.0} {:>8.1} {:>7.1} {:>6.2} {:>7.1} {:>8} {:>8.1} {:>8.0} {:>7}",
            r.variant,
            r.hp,
            r.hu,
            r.method,
            r.generated_ns,
            r.reference_ns,
            r.speedup(),
            r.generated_active,
            r.generated_fallbacks,
            r.reference_active,
            r.const_bytes,
            r.codegen_ms,
            r.build_ms,
            r.stack_bytes.map_or("-".to_string(), |b| b.to_string())
        );
    }
    for r in report.rows.iter().filter(|r| r.rejected.is_some()) {
        println!(
            "{} H_p {} H_u {}: rejected by quadctl-codegen: {}",
            r.variant,
            r.hp,
            r.hu,
            r.rejected.as_deref().unwrap_or_default()
        );
    }
    match report.write(&docs) {
        Ok(()) => println!("wrote {}/scaling.csv and scaling.svg", docs.display()),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
