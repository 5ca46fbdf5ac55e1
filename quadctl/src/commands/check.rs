//! `quadctl check FILE`: validate a spec, design it and analyse its whole loop; a summary (or
//! one JSON object) or every error.

use quadctl_codegen::design::closed_loop::{self, Analysis, LoopInputs, ObserverPrediction};
use quadctl_codegen::design::error_bound::{move_error_bound, MoveErrorBound};
use serde_json::{json, Value};

use crate::cli::CheckArgs;
use crate::commands::inputs;
use crate::error::{CliError, CliResult};
use crate::output;

/// Run `quadctl check`: exit 0 valid, 1 invalid (spec errors or a design that cannot be made).
/// An unstable or uncertified closed loop is reported, not an error, unless the spec's
/// `analysis.require` is set.
pub fn run(args: CheckArgs) -> CliResult {
    if let Some(m) = args.truth_mass {
        if !(m.is_finite() && m > 0.0) {
            return Err(CliError::usage(format!(
                "--truth-mass {m}: give a positive mass in kg"
            )));
        }
    }
    let loaded = match inputs::load_spec(&args.file) {
        Ok(l) => l,
        Err(e) => return Err(json_invalid(args.json, e)),
    };
    let mut spec = loaded.spec.clone();
    if let Some(o) = args.observer {
        // The observer does not enter the MPC design, only the closed loop's prediction.
        spec.observer.kind = o.kind();
    }
    if let Some(d) = args.delay {
        if d > quadctl_spec::MAX_ANALYSIS_DELAY {
            return Err(CliError::usage(format!(
                "--delay {d}: at most {} samples",
                quadctl_spec::MAX_ANALYSIS_DELAY
            )));
        }
        spec.analysis.delay = d;
    }
    let spec = &spec;
    let design = match quadctl_codegen::design(spec) {
        Ok(d) => d,
        Err(e) => return Err(json_invalid(args.json, inputs::codegen_error(&loaded, &e))),
    };
    let truth = args.truth_mass.unwrap_or(spec.vehicle.mass);
    let analysis = closed_loop::analyse(&design, &LoopInputs::from_spec(spec), truth, true);
    let required = spec.analysis.require && !analysis.problems().is_empty();
    let bounds = [&design.translation, &design.rotation]
        .map(|s| (s.name().to_string(), move_error_bound(s, &spec.error_box)));
    if args.json {
        let mut v = json!({
            "valid": !required,
            "spec": loaded.label,
            "closed_loop": closed_loop_json(&analysis),
            "precision": spec.precision.as_str(),
            "move_error_bound": bound_json(&bounds),
        });
        if required {
            v["errors"] = json!(analysis.problems());
        }
        output::stdout(&format!("{v}\n"))?;
    } else {
        let o = &spec.observer;
        let dims = |d: &quadctl_codegen::design::SubsystemDesign| {
            let (n, m) = (d.a.nrows(), d.b.ncols());
            format!(
                "{}: x in R^{n}, u in R^{m}, dU in R^{}",
                d.name(),
                d.problem.mpc.hu * m
            )
        };
        let mut text = format!(
            "{}: {}\n{}\n  dimensions: {}; {}\n  observer: {} ({}, {} substep{} per sample); thrust: {}; max tilt {} rad\n",
            loaded.label,
            if required { "invalid (analysis.require)" } else { "valid" },
            design.report(),
            dims(&design.translation),
            dims(&design.rotation),
            o.kind.as_str(),
            o.discretization.as_str(),
            o.substeps,
            if o.substeps == 1 { "" } else { "s" },
            spec.inversion.thrust.as_str(),
            spec.inversion.max_tilt,
        );
        text.push_str(&bound_text(spec.precision, &bounds));
        // A nominal MPC loop that is not stable on its own model is worth knowing but not
        // fatal (short horizons of a sound design can be).
        for w in quadctl_codegen::design::stability::warnings(&design) {
            text.push_str(&format!("  {w}\n"));
        }
        text.push_str(&analysis.report());
        for p in analysis.problems() {
            text.push_str(&format!("  warning: {p}\n"));
        }
        output::stdout(&text)?;
    }
    if required {
        return Err(CliError::failure(format!(
            "`{}`: `analysis.require` is set and the closed loop fails it: {}",
            loaded.label,
            analysis.problems().join("; ")
        )));
    }
    Ok(())
}

/// In JSON mode an invalid spec still prints one object (`"valid": false`) on stdout.
/// `move_error_bound` of `check --json`: per subsystem the bound on |Δu_f32 − Δu_f64| over
/// the spec's `[error_bound]` box (largest over the axes, and per axis), the move's scale and
/// their ratio.
fn bound_json(bounds: &[(String, MoveErrorBound)]) -> Value {
    let mut v = json!({});
    for (name, b) in bounds {
        v[name.as_str()] = json!({
            "bound": b.bound(),
            "per_axis": b.per_axis,
            "scale": b.max_scale(),
            "relative": b.relative(),
            "terms": b.terms,
        });
    }
    v
}

/// The text line of the f32 move error bound.
fn bound_text(precision: quadctl_spec::Precision, bounds: &[(String, MoveErrorBound)]) -> String {
    let parts: Vec<String> = bounds
        .iter()
        .map(|(name, b)| {
            format!(
                "{name} {:.3e} ({:.2e} of the move's scale {:.3e})",
                b.bound(),
                b.relative(),
                b.max_scale()
            )
        })
        .collect();
    format!(
        "  precision {}; f32 move error bound |du_f32 - du_f64| over [error_bound]: {}\n",
        precision.as_str(),
        parts.join(", ")
    )
}

fn json_invalid(json: bool, e: CliError) -> CliError {
    if json {
        let v = json!({"valid": false, "errors": [e.to_string()], "closed_loop": Value::Null});
        // A closed stdout is the caller's business; the error below still reports.
        let _ = output::stdout(&format!("{v}\n"));
    }
    e
}

/// The `closed_loop` object of `check --json` (a figure that is not finite is `null`, as
/// serde_json writes it).
pub fn closed_loop_json(a: &Analysis) -> Value {
    let [lo, hi] = a.stable_mass.unwrap_or([None, None]);
    let observer = a.observer.as_ref().map(|ob| {
        let p = &ob.describing_function;
        let mut df = json!({"prediction": p.describe()});
        match p {
            ObserverPrediction::Cycle(c) => {
                df["limit_cycle"] = json!({
                    "group": c.group,
                    "frequency_hz": c.frequency,
                    "sigma_amplitude": c.sigma,
                    "ripple": c.ripple,
                    "alpha1": c.alpha1,
                });
            }
            ObserverPrediction::Diverges => df["diverges"] = json!(true),
            _ => {}
        }
        let simulated = ob.simulated.as_ref().map(|s| {
            json!({
                "diverged": s.diverged,
                "ripple": s.ripple,
                "frequency_hz": s.frequency,
                "sigma_max": s.sigma,
                "alpha1": s.alpha1,
            })
        });
        json!({
            "kind": ob.kind.as_str(),
            "ripple": ob.simulated.as_ref().map(|s| s.ripple),
            "simulated": simulated,
            "describing_function": df,
        })
    });
    json!({
        "stable": a.stable,
        "spectral_radius": a.spectral_radius,
        "truth_mass": a.truth_mass,
        "stable_mass": if a.stable_mass.is_some() { json!([lo, hi]) } else { Value::Null },
        "delay_margin": a.delay_margin,
        "bandwidth_translation": a.bandwidth_translation,
        "bandwidth_rotation": a.bandwidth_rotation,
        "separation": a.separation(),
        "certified": a.certified,
        "rotor_time_constant": a.inputs.rotor_time_constant,
        "certified_mass": a.inputs.mass_range,
        "certified_delay": a.inputs.delay,
        "observer": observer,
    })
}
