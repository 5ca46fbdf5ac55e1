//! The scaling study: how step time, constant bytes and build time grow with the horizons.
//!
//! For every H_p ∈ `prediction` and H_u ∈ `control` with H_u ≤ H_p, the paper spec (and,
//! with `constrained`, the constrained paper spec) gets those translational horizons (the
//! rotational MPC stays the paper's). Per size:
//! - generated step: with `probes`, the generated module is compiled by cargo in release
//!   mode as its own crate and times its full step itself ([`probe`]); without, an in-process
//!   stand-in of the same size times the translational kernel only ([`kernel`]), a lower
//!   bound;
//! - reference step: the Clarabel reference of the same spec, full step;
//! - constant bytes: the design's (`quadctl_codegen::design(..).const_bytes()`);
//! - build time: `quadctl_codegen::generate` (always) and, with probes, the wall time of
//!   `cargo build --release` of the probe crate (rustc on the generated code, link, cargo).
//!
//! The inputs are the first `samples` measurements of the recorded flights of
//! [`Fixtures`] (the paper flight; the take-off flight for the constrained
//! variant), with previews of the paper's circle of H_p + 1 points.

pub mod kernel;
mod plot;
pub mod probe;

use std::fmt::Write as _;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use quadctl_runtime::{Controller, Measurement};
use quadctl_spec::{Scenario, Spec, Trajectory};

use crate::flight::active_constraints;
use crate::timing::{time_case, Case, Plan};
use crate::{BenchError, Fixtures};

pub use plot::render_svg;
use probe::{Circle, ProbeBuilder};

/// What to sweep and how to measure it.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalingOptions {
    /// Prediction horizons H_p.
    pub prediction: Vec<usize>,
    /// Control horizons H_u (sizes with H_u > H_p are skipped).
    pub control: Vec<usize>,
    /// Also sweep the constrained paper spec.
    pub constrained: bool,
    /// `Some(dir)`: compile a probe crate per size under `dir` (real generated code, real
    /// build time); `None`: time an in-process kernel of the same size.
    pub probes: Option<PathBuf>,
    /// Measurements replayed per size.
    pub samples: usize,
    /// Reference calls timed per size (one per batch).
    pub reference_calls: usize,
    /// Most time spent timing one size's generated step.
    pub budget: Duration,
}

impl Default for ScalingOptions {
    /// The sweep of `docs/scaling.md`, both specs, in-process kernels.
    fn default() -> Self {
        ScalingOptions {
            prediction: vec![10, 50, 150, 500],
            control: vec![3, 10, 30, 100],
            constrained: true,
            probes: None,
            samples: 100,
            reference_calls: 12,
            budget: Duration::from_secs(1),
        }
    }
}

/// One size of one spec.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalingRow {
    /// `unconstrained` or `constrained`.
    pub variant: &'static str,
    /// Translational H_p.
    pub hp: usize,
    /// Translational H_u.
    pub hu: usize,
    /// `probe` (compiled generated code, full step), `kernel` (in-process stand-in) or
    /// `rejected` (the code generator refused the size).
    pub method: &'static str,
    /// Generated step, median ns.
    pub generated_ns: f64,
    /// Generated step, p99 ns.
    pub generated_p99_ns: f64,
    /// Reference step, median ns.
    pub reference_ns: f64,
    /// Reference step, p99 ns.
    pub reference_p99_ns: f64,
    /// Mean active constraints per reference step (both MPCs).
    pub reference_active: f64,
    /// Mean active constraints per generated step (probes only; NaN otherwise).
    pub generated_active: f64,
    /// Fraction of generated steps that fell back (iteration cap or infeasible; probes
    /// only, NaN otherwise). Their active constraints are not counted.
    pub generated_fallbacks: f64,
    /// Constant bytes of the design (both MPCs).
    pub const_bytes: usize,
    /// Bytes of generated source.
    pub source_bytes: usize,
    /// `quadctl_codegen::generate` wall time, ms.
    pub codegen_ms: f64,
    /// `cargo build --release` of the probe, ms (NaN without probes).
    pub build_ms: f64,
    /// `size_of` the generated controller (probes only; 0 otherwise).
    pub state_bytes: usize,
    /// Stack used by a step, to 4 KiB (probes only; `None` otherwise or when not found).
    pub stack_bytes: Option<usize>,
    /// Why quadctl-codegen refused this size (its constant-data limit), if it did; the
    /// row then has the reference's figures only (`method` = `rejected`).
    pub rejected: Option<String>,
}

impl ScalingRow {
    /// reference / generated (medians).
    pub fn speedup(&self) -> f64 {
        self.reference_ns / self.generated_ns
    }
}

/// The rows of a sweep.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ScalingReport {
    /// One row per spec and size, in sweep order.
    pub rows: Vec<ScalingRow>,
}

/// The CSV header of [`ScalingReport::to_csv`].
pub const CSV_HEADER: &str = "variant,hp,hu,method,generated_ns,generated_p99_ns,reference_ns,reference_p99_ns,speedup,reference_active,generated_active,generated_fallbacks,const_bytes,source_bytes,codegen_ms,build_ms,state_bytes,stack_bytes,rejected";

impl ScalingReport {
    /// One line per row under [`CSV_HEADER`]; NaN is written as an empty field.
    pub fn to_csv(&self) -> String {
        let f = |x: f64| {
            if x.is_finite() {
                format!("{x:.1}")
            } else {
                String::new()
            }
        };
        let mut out = String::new();
        let _ = writeln!(out, "{CSV_HEADER}");
        for r in &self.rows {
            let _ = writeln!(
                out,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                r.variant,
                r.hp,
                r.hu,
                r.method,
                f(r.generated_ns),
                f(r.generated_p99_ns),
                f(r.reference_ns),
                f(r.reference_p99_ns),
                f(r.speedup()),
                f(r.reference_active),
                f(r.generated_active),
                fraction(r.generated_fallbacks),
                r.const_bytes,
                r.source_bytes,
                f(r.codegen_ms),
                f(r.build_ms),
                r.state_bytes,
                r.stack_bytes.map_or(String::new(), |b| b.to_string()),
                r.rejected.as_deref().map_or(String::new(), csv_text)
            );
        }
        out
    }

    /// Read back [`to_csv`](Self::to_csv)'s output (to re-plot a sweep without re-running
    /// it); `None` when the header or a line does not match.
    pub fn from_csv(text: &str) -> Option<Self> {
        let mut lines = text.lines();
        if lines.next()? != CSV_HEADER {
            return None;
        }
        let columns = CSV_HEADER.split(',').count();
        let mut rows = Vec::new();
        for line in lines.filter(|l| !l.trim().is_empty()) {
            let f: Vec<&str> = line.splitn(columns, ',').collect();
            if f.len() != columns {
                return None;
            }
            let num = |s: &str| -> Option<f64> {
                if s.is_empty() {
                    Some(f64::NAN)
                } else {
                    s.parse().ok()
                }
            };
            let variant = ["unconstrained", "constrained"]
                .into_iter()
                .find(|v| *v == f[0])?;
            let method = ["probe", "kernel", "rejected"]
                .into_iter()
                .find(|m| *m == f[3])?;
            let rejected = f[18].trim_matches('"').replace("\"\"", "\"");
            rows.push(ScalingRow {
                variant,
                hp: f[1].parse().ok()?,
                hu: f[2].parse().ok()?,
                method,
                generated_ns: num(f[4])?,
                generated_p99_ns: num(f[5])?,
                reference_ns: num(f[6])?,
                reference_p99_ns: num(f[7])?,
                reference_active: num(f[9])?,
                generated_active: num(f[10])?,
                generated_fallbacks: num(f[11])?,
                const_bytes: f[12].parse().ok()?,
                source_bytes: f[13].parse().ok()?,
                codegen_ms: num(f[14])?,
                build_ms: num(f[15])?,
                state_bytes: f[16].parse().ok()?,
                stack_bytes: f[17].parse().ok(),
                rejected: (!rejected.is_empty()).then_some(rejected),
            });
        }
        Some(ScalingReport { rows })
    }

    /// The plot: step time, constant bytes and build time against H_p, one line per spec
    /// and H_u.
    pub fn to_svg(&self) -> Result<String, BenchError> {
        render_svg(self)
    }

    /// Write `scaling.csv` and `scaling.svg` into `dir`.
    pub fn write(&self, dir: &Path) -> Result<(), BenchError> {
        std::fs::create_dir_all(dir)?;
        std::fs::write(dir.join("scaling.csv"), self.to_csv())?;
        std::fs::write(dir.join("scaling.svg"), self.to_svg()?)?;
        Ok(())
    }
}

/// A fraction with three decimals (empty for NaN).
fn fraction(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.3}")
    } else {
        String::new()
    }
}

/// A CSV field: quoted, inner quotes doubled, line breaks flattened.
fn csv_text(text: &str) -> String {
    format!("\"{}\"", text.replace('"', "\"\"").replace('\n', " "))
}

/// The paper spec's previews over the circle (H_p + 1 points from t = k·Ts).
fn previews(circle: Circle, ts: f64, hp: usize, samples: usize) -> Vec<Vec<[f64; 3]>> {
    (0..samples)
        .map(|k| {
            (0..=hp)
                .map(|i| {
                    let t = (k + i) as f64 * ts;
                    let (s, c) = (circle.rate * t).sin_cos();
                    [circle.radius * s, circle.radius * c, circle.height]
                })
                .collect()
        })
        .collect()
}

/// A controller stepped through measurements with their previews.
struct PreviewReplay<'a, C: Controller> {
    controller: C,
    measurements: &'a [Measurement],
    previews: &'a [Vec<[f64; 3]>],
}

impl<C: Controller> PreviewReplay<'_, C> {
    fn mean_active(&mut self) -> f64 {
        self.controller.reset();
        let mut total = 0u64;
        for (m, p) in self.measurements.iter().zip(self.previews) {
            total += u64::from(active_constraints(&self.controller.step(m, p)));
        }
        total as f64 / self.measurements.len().max(1) as f64
    }
}

impl<C: Controller> Case for PreviewReplay<'_, C> {
    fn rewind(&mut self) {
        self.controller.reset();
    }
    fn pass_len(&self) -> usize {
        self.measurements.len().max(1)
    }
    fn call(&mut self, i: usize) {
        if let (Some(m), Some(p)) = (self.measurements.get(i), self.previews.get(i)) {
            black_box(self.controller.step(black_box(m), black_box(p)));
        }
    }
}

/// Run the sweep.
pub fn scaling(options: &ScalingOptions) -> Result<ScalingReport, BenchError> {
    let scenario = Scenario::paper();
    let circle = match scenario.trajectory {
        Trajectory::Circle {
            radius,
            height,
            rate,
        } => Circle {
            radius,
            height,
            rate,
        },
        _ => {
            return Err(BenchError::Recording(
                "the paper scenario's trajectory is not a circle".into(),
            ))
        }
    };
    let samples = options.samples.max(2);
    let seconds = samples as f64 * Spec::paper().sample_time + 0.005;
    let fixtures = Fixtures::record(seconds, seconds, samples)?;
    let take = |r: &crate::flight::Recording| -> Vec<Measurement> {
        r.samples
            .iter()
            .take(samples)
            .map(|s| s.measurement)
            .collect()
    };
    let builder = match &options.probes {
        Some(dir) => Some(ProbeBuilder::new(dir)?),
        None => None,
    };
    let mut variants = vec![("unconstrained", Spec::paper(), take(&fixtures.paper))];
    if options.constrained {
        variants.push((
            "constrained",
            Spec::paper_constrained(),
            take(&fixtures.takeoff),
        ));
    }
    let mut rows = Vec::new();
    for (variant, base, measurements) in &variants {
        for &hp in &options.prediction {
            for &hu in options.control.iter().filter(|&&hu| hu <= hp) {
                let mut spec = base.clone();
                spec.translation.hp = hp;
                spec.translation.hu = hu;
                spec.name = format!("scale-{}-{hp}-{hu}", &variant[..1]);
                let module = quadctl_codegen::module_name(&spec.name);
                let t0 = Instant::now();
                let generated = quadctl_codegen::generate(&spec);
                let codegen_ms = t0.elapsed().as_secs_f64() * 1e3;
                let (source, const_bytes, rejected) = match generated {
                    Ok(source) => {
                        let bytes = quadctl_codegen::design(&spec)?.const_bytes();
                        (source, bytes, None)
                    }
                    // The code generator's own size limit: a row without generated figures.
                    Err(e) => (String::new(), 0, Some(e.to_string())),
                };
                let pv = previews(circle, spec.sample_time, hp, measurements.len());

                let mut row = ScalingRow {
                    variant,
                    hp,
                    hu,
                    method: "kernel",
                    generated_ns: f64::NAN,
                    generated_p99_ns: f64::NAN,
                    reference_ns: f64::NAN,
                    reference_p99_ns: f64::NAN,
                    reference_active: f64::NAN,
                    generated_active: f64::NAN,
                    generated_fallbacks: f64::NAN,
                    const_bytes,
                    source_bytes: source.len(),
                    codegen_ms,
                    build_ms: f64::NAN,
                    state_bytes: 0,
                    stack_bytes: None,
                    rejected: rejected.clone(),
                };
                match &builder {
                    _ if rejected.is_some() => row.method = "rejected",
                    Some(b) => {
                        let budget_ms = u64::try_from(options.budget.as_millis()).unwrap_or(1000);
                        let r = b.probe(&probe::ProbeInput {
                            module: &module,
                            source: &source,
                            measurements,
                            hp,
                            circle,
                            ts: spec.sample_time,
                            budget_ms,
                        })?;
                        row.method = "probe";
                        row.generated_ns = r.median_ns;
                        row.generated_p99_ns = r.p99_ns;
                        row.generated_active = r.mean_active;
                        row.generated_fallbacks = r.fallback_fraction;
                        row.build_ms = r.build_ms;
                        row.state_bytes = r.state_bytes;
                        row.stack_bytes = r.stack_bytes;
                    }
                    None => {
                        let mut case = kernel::KernelCase::new(
                            hp,
                            hu,
                            base.translation.constraints.is_some(),
                            pv.clone(),
                        );
                        let t = time_case(
                            &mut case,
                            &Plan {
                                batches: 500,
                                batch_time: Duration::from_micros(20),
                                budget: options.budget,
                            },
                        );
                        row.generated_ns = t.median_ns;
                        row.generated_p99_ns = t.p99_ns;
                    }
                }

                let reference = quadctl_reference::reference_controller(&spec)?;
                let mut case = PreviewReplay {
                    controller: reference,
                    measurements,
                    previews: &pv,
                };
                row.reference_active = case.mean_active();
                let t = time_case(
                    &mut case,
                    &Plan {
                        batches: options.reference_calls.max(1),
                        batch_time: Duration::ZERO,
                        budget: options.budget.max(Duration::from_secs(1)),
                    },
                );
                row.reference_ns = t.median_ns;
                row.reference_p99_ns = t.p99_ns;
                rows.push(row);
            }
        }
    }
    Ok(ScalingReport { rows })
}
