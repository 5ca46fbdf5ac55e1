//! Probe crates: one generated controller per size, compiled by cargo in release mode as a
//! downstream crate would compile it, timed by its own `main`.
//!
//! Each probe is `<work>/probe_<module>/` with `Cargo.toml` (a path dependency on this
//! workspace's quadctl-runtime with its `std` feature, as `quadctl bench` measures it, the
//! workspace's `Cargo.lock`, its own empty `[workspace]`),
//! `src/controller.rs` (the output of `quadctl_codegen::generate`) and `src/main.rs`, which
//! replays the embedded measurements with previews of the paper's circle and prints
//! `median_ns p99_ns mean_active fallback_fraction state_bytes`. All probes share `<work>/target`, so the
//! runtime is compiled once (by a warm-up probe, not timed) and a probe's build time is the
//! wall time of `cargo build --release` of that crate alone: rustc on the generated module
//! plus link and cargo's own overhead (≈ 0.1 s).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use quadctl_runtime::Measurement;

use crate::BenchError;

/// The circle the probes' previews follow (the paper scenario's trajectory).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle {
    /// Radius, m.
    pub radius: f64,
    /// Height, m.
    pub height: f64,
    /// Angular rate, rad/s.
    pub rate: f64,
}

/// What a probe measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProbeResult {
    /// Median per-call step time, ns.
    pub median_ns: f64,
    /// 99th percentile of the batches' per-call times, ns.
    pub p99_ns: f64,
    /// Mean active constraints per step (both MPCs).
    pub mean_active: f64,
    /// Fraction of steps where a law fell back (iteration cap, infeasible).
    pub fallback_fraction: f64,
    /// `size_of` the controller.
    pub state_bytes: usize,
    /// Wall time of `cargo build --release` of the probe, ms.
    pub build_ms: f64,
    /// Bytes of generated source.
    pub source_bytes: usize,
    /// Stack used by the steps, to one sink frame (the probe bisects a recursion of fixed
    /// frames under the steps; see the module docs); `None` when the
    /// search failed.
    pub stack_bytes: Option<usize>,
}

/// What one probe compiles and replays.
#[derive(Debug, Clone, Copy)]
pub struct ProbeInput<'a> {
    /// The generated module's name (`pub mod <module>` in `source`).
    pub module: &'a str,
    /// The output of `quadctl_codegen::generate`.
    pub source: &'a str,
    /// The measurements replayed.
    pub measurements: &'a [Measurement],
    /// Translational H_p (the previews hold H_p + 1 points).
    pub hp: usize,
    /// The circle the previews follow.
    pub circle: Circle,
    /// Sample time, s.
    pub ts: f64,
    /// Most time spent timing, ms.
    pub budget_ms: u64,
}

/// Where probes are written and built.
#[derive(Debug, Clone)]
pub struct ProbeBuilder {
    work: PathBuf,
    runtime: PathBuf,
    lock: PathBuf,
    cargo: String,
}

impl ProbeBuilder {
    /// Probes under `work`, against this workspace's runtime; builds the warm-up probe
    /// (compiles the runtime into the shared target directory).
    pub fn new(work: &Path) -> Result<Self, BenchError> {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"))
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default();
        let builder = ProbeBuilder {
            work: work.to_path_buf(),
            runtime: root.join("quadctl-runtime"),
            lock: root.join("Cargo.lock"),
            cargo: std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string()),
        };
        let dir = builder.write_crate(
            "probe_warmup",
            "",
            "fn main() { println!(\"{}\", ::quadctl_runtime::pipeline::MAX_RATE); }\n",
        )?;
        builder.build(&dir, "probe_warmup")?;
        Ok(builder)
    }

    fn write_crate(&self, name: &str, controller: &str, main: &str) -> Result<PathBuf, BenchError> {
        let dir = self.work.join(name);
        std::fs::create_dir_all(dir.join("src"))?;
        let manifest = format!(
            "[package]\nname = \"{name}\"\nversion = \"0.0.0\"\nedition = \"2021\"\npublish = false\n\n\
             [dependencies]\nquadctl-runtime = {{ path = {:?}, features = [\"std\"] }}\n\n[workspace]\n",
            self.runtime.display().to_string()
        );
        write_if_changed(&dir.join("Cargo.toml"), &manifest)?;
        if let Ok(lock) = std::fs::read_to_string(&self.lock) {
            // Same dependency versions as the workspace, no resolution needed.
            write_if_changed(&dir.join("Cargo.lock"), &lock)?;
        }
        write_if_changed(&dir.join("src/controller.rs"), controller)?;
        write_if_changed(&dir.join("src/main.rs"), main)?;
        Ok(dir)
    }

    /// `cargo build --release` of the crate in `dir`; the path of its binary and the wall time.
    fn build(&self, dir: &Path, name: &str) -> Result<(PathBuf, f64), BenchError> {
        let target = self.work.join("target");
        let t0 = Instant::now();
        let output = Command::new(&self.cargo)
            .arg("build")
            .arg("--release")
            .arg("--quiet")
            .arg("--manifest-path")
            .arg(dir.join("Cargo.toml"))
            .arg("--target-dir")
            .arg(&target)
            .env("CARGO_TERM_COLOR", "never")
            .output()?;
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        if !output.status.success() {
            return Err(BenchError::Probe(format!(
                "cargo build of {} failed:\n{}",
                dir.display(),
                String::from_utf8_lossy(&output.stderr)
            )));
        }
        Ok((target.join("release").join(name), ms))
    }

    /// Write, build (timed) and run the probe of one generated module.
    pub fn probe(&self, input: &ProbeInput<'_>) -> Result<ProbeResult, BenchError> {
        let ProbeInput {
            module,
            source,
            measurements,
            hp,
            circle,
            ts,
            budget_ms,
        } = *input;
        let name = format!("probe_{module}");
        let dir = self.write_crate(
            &name,
            source,
            &main_source(module, measurements, hp, circle, ts, budget_ms),
        )?;
        // Touch nothing else: a stale binary of the same content is rebuilt only if changed,
        // so remove it to time a real build.
        let _ = std::fs::remove_file(self.work.join("target/release").join(&name));
        let fingerprint = self.work.join("target/release/.fingerprint");
        if let Ok(entries) = std::fs::read_dir(&fingerprint) {
            for entry in entries.flatten() {
                if entry
                    .file_name()
                    .to_string_lossy()
                    .starts_with(&format!("{name}-"))
                {
                    let _ = std::fs::remove_dir_all(entry.path());
                }
            }
        }
        let (binary, build_ms) = self.build(&dir, &name)?;
        let output = Command::new(&binary).output()?;
        if !output.status.success() {
            return Err(BenchError::Probe(format!(
                "{} failed: {}",
                binary.display(),
                String::from_utf8_lossy(&output.stderr)
            )));
        }
        let stack_bytes = stack_use(&binary);
        let text = String::from_utf8_lossy(&output.stdout);
        let fields: Vec<f64> = text
            .split_whitespace()
            .filter_map(|f| f.parse().ok())
            .collect();
        match fields[..] {
            [median_ns, p99_ns, mean_active, fallback_fraction, state] => Ok(ProbeResult {
                median_ns,
                p99_ns,
                mean_active,
                fallback_fraction,
                state_bytes: state as usize,
                build_ms,
                source_bytes: source.len(),
                stack_bytes,
            }),
            _ => Err(BenchError::Probe(format!(
                "{} printed `{}`, not five numbers",
                binary.display(),
                text.trim()
            ))),
        }
    }
}

/// Stack of the probe's measuring thread; deep enough for any step the generator accepts.
const PROBE_STACK: usize = 1 << 20;

/// Stack used by the probe's steps, in bytes, to one frame of its sink (a few hundred bytes).
///
/// The probe's measuring thread (a [`PROBE_STACK`] stack) first recurses `depth` frames of a
/// fixed size, then runs either every step (`step`) or nothing (`base`). The deepest `depth`
/// that does not overflow is found for both by bisection (an overflow hits the guard page and
/// aborts the probe process, so each candidate is one run of the binary); the difference
/// times the frame size (which the probe prints, measured from the addresses of two frames'
/// locals) is the steps' stack. Everything is safe code: no stack is read, only overflowed.
fn stack_use(binary: &Path) -> Option<usize> {
    let frame = Command::new(binary)
        .env("QUADCTL_PROBE_STACK", "frame:0")
        .output()
        .ok()
        .filter(|o| o.status.success())
        .and_then(|o| {
            String::from_utf8_lossy(&o.stdout)
                .trim()
                .parse::<usize>()
                .ok()
        })
        .filter(|f| *f > 0)?;
    let deepest = |mode: &str| -> Option<usize> {
        let runs = |depth: usize| {
            Command::new(binary)
                .env("QUADCTL_PROBE_STACK", format!("{mode}:{depth}"))
                .output()
                .is_ok_and(|o| o.status.success())
        };
        // Invariant: `lo` runs, `hi` overflows.
        let (mut lo, mut hi) = (0, PROBE_STACK / frame + 1);
        if !runs(lo) || runs(hi) {
            return None;
        }
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            if runs(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(lo)
    };
    let (base, step) = (deepest("base")?, deepest("step")?);
    Some(base.saturating_sub(step) * frame)
}

fn write_if_changed(path: &Path, text: &str) -> Result<(), BenchError> {
    if std::fs::read(path).is_ok_and(|old| old == text.as_bytes()) {
        return Ok(());
    }
    std::fs::write(path, text)?;
    Ok(())
}

/// The probe's `main.rs`: the measurements as a constant, previews of the circle, batch
/// timing as in [`crate::timing`] (a batch is one pass over the measurements after an
/// untimed reset and first call).
fn main_source(
    module: &str,
    measurements: &[Measurement],
    hp: usize,
    circle: Circle,
    ts: f64,
    budget_ms: u64,
) -> String {
    let mut rows = String::new();
    for m in measurements {
        let values: Vec<String> =
            m.p.iter()
                .chain(&m.v)
                .chain(&m.eta)
                .chain(&m.omega)
                .map(|x| format!("{x:?}"))
                .collect();
        let _ = writeln!(rows, "    [{}],", values.join(", "));
    }
    format!(
        r#"//! Scaling probe: time the generated controller `{module}` (written by quadctl-bench).
#![allow(clippy::all)]
include!("controller.rs");

use quadctl_runtime::{{Controller, Measurement, SolveStatus}};
use std::hint::black_box;
use std::time::{{Duration, Instant}};

const MEASUREMENTS: [[f64; 12]; {n}] = [
{rows}];

fn active(s: SolveStatus) -> u64 {{
    match s {{
        SolveStatus::Optimal {{ active, .. }} => u64::from(active),
        _ => 0,
    }}
}}

/// Runs `f` below `depth` frames of the same size; records the addresses of the locals of
/// the top two frames (their distance is the frame size).
#[inline(never)]
fn sink(depth: usize, addresses: &mut [usize; 2], f: &mut dyn FnMut()) {{
    let local = black_box([depth as u8; 200]);
    let level = black_box(depth);
    if let Some(slot) = addresses.get_mut(level) {{
        *slot = &local as *const _ as usize;
    }}
    if depth == 0 {{
        f();
    }} else {{
        sink(depth - 1, addresses, f);
    }}
    black_box(&local);
}}

fn main() {{
    let ms: Vec<Measurement> = MEASUREMENTS
        .iter()
        .map(|a| Measurement {{
            p: [a[0], a[1], a[2]],
            v: [a[3], a[4], a[5]],
            eta: [a[6], a[7], a[8]],
            omega: [a[9], a[10], a[11]],
        }})
        .collect();
    let previews: Vec<Vec<[f64; 3]>> = (0..ms.len())
        .map(|k| {{
            (0..={hp})
                .map(|i| {{
                    let t = (k + i) as f64 * {ts:?};
                    let (s, c) = ({rate:?} * t).sin_cos();
                    [{radius:?} * s, {radius:?} * c, {height:?}]
                }})
                .collect()
        }})
        .collect();
    let mut ctl = {module}::controller();
    if let Some((mode, depth)) = std::env::var("QUADCTL_PROBE_STACK")
        .ok()
        .and_then(|v| v.split_once(':').map(|(m, d)| (m.to_string(), d.parse::<usize>().unwrap_or(0))))
    {{
        // Stack search (see quadctl-bench's probe.rs): the controller lives on the heap, so
        // the thread's stack holds the sink frames and what the steps themselves need.
        if mode == "frame" {{
            let mut addresses = [0usize; 2];
            sink(1, &mut addresses, &mut || {{}});
            println!("{{}}", addresses[1].abs_diff(addresses[0]));
            return;
        }}
        let mut boxed = Box::new(ctl);
        let worker = std::thread::Builder::new()
            .stack_size({stack})
            .spawn(move || {{
                let mut addresses = [0usize; 2];
                sink(depth, &mut addresses, &mut || {{
                    if mode == "step" {{
                        for (m, p) in ms.iter().zip(&previews) {{
                            black_box(boxed.step(black_box(m), black_box(p)));
                        }}
                    }}
                    black_box(&mut boxed);
                }})
            }});
        let ok = worker.map(|h| h.join().is_ok()).unwrap_or(false);
        std::process::exit(if ok {{ 0 }} else {{ 1 }});
    }}
    let mut total_active = 0u64;
    let mut fallbacks = 0u64;
    ctl.reset();
    for (m, p) in ms.iter().zip(&previews) {{
        let c = ctl.step(m, p);
        total_active += active(c.translation.status) + active(c.rotation.status);
        let fell_back = |s: SolveStatus| matches!(s, SolveStatus::IterationLimit | SolveStatus::Infeasible);
        fallbacks += u64::from(fell_back(c.translation.status) || fell_back(c.rotation.status));
    }}
    let mut per_call = Vec::new();
    let budget = Duration::from_millis({budget_ms});
    let started = Instant::now();
    while per_call.len() < 3 || (started.elapsed() < budget && per_call.len() < 2000) {{
        ctl.reset();
        black_box(ctl.step(&ms[0], &previews[0]));
        let t0 = Instant::now();
        for (m, p) in ms.iter().zip(&previews).skip(1) {{
            black_box(ctl.step(black_box(m), black_box(p)));
        }}
        per_call.push(t0.elapsed().as_nanos() as f64 / (ms.len() - 1).max(1) as f64);
    }}
    per_call.sort_by(f64::total_cmp);
    let n = per_call.len();
    let median = if n % 2 == 0 {{ 0.5 * (per_call[n / 2 - 1] + per_call[n / 2]) }} else {{ per_call[n / 2] }};
    let p99 = per_call[((0.99 * n as f64).ceil() as usize).clamp(1, n) - 1];
    println!(
        "{{median}} {{p99}} {{}} {{}} {{}}",
        total_active as f64 / ms.len() as f64,
        fallbacks as f64 / ms.len() as f64,
        core::mem::size_of_val(&ctl)
    );
}}
"#,
        n = measurements.len(),
        stack = PROBE_STACK,
        rate = circle.rate,
        radius = circle.radius,
        height = circle.height,
    )
}
