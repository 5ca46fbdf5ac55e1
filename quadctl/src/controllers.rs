//! Which controller flies: one compiled in by build.rs, the design's law held in memory (both
//! the generated implementation: the in-memory law, `quadctl_host::InMemoryLaw`, runs the
//! emitted module's runtime kernels, its QP included, and is its law bit for bit, at either
//! precision, bounded or not), or the Clarabel reference built at run time (`--impl
//! reference`, the independent check). All are a runtime `Core` behind the `Controller` trait
//! (an f32 one behind `quadctl_sim::Narrow`), of the spec's rotor count
//! ([`quadctl_sim::AnyController`]); the observer kind is set when one is built.

use quadctl_host::InMemoryLaw;
use quadctl_runtime as rt;
use quadctl_sim::AnyController;
use quadctl_spec::{Precision, Spec};

use crate::cli::{ControllerArg, ImplArg};
use crate::commands::inputs::{self, LoadedSpec};
use crate::error::{CliError, CliResult};

/// A controller ready to fly.
pub type Boxed = AnyController;

/// A controller compiled into this binary by build.rs.
pub struct Compiled {
    /// That spec, parsed (what a user's spec is compared with).
    pub spec: fn() -> Spec,
    /// A controller at rest: the generated MPC laws around the given runtime parameters
    /// (vehicle, observer, inversion: everything the MPC design does not depend on), for a
    /// vehicle of four rotors.
    pub make: fn(rt::CoreParams) -> Boxed,
}

/// The controllers build.rs compiled in.
pub fn compiled() -> &'static [Compiled] {
    crate::generated::COMPILED
}

/// The observer kind of a controller name.
pub fn controller_observer(c: ControllerArg) -> rt::ObserverKind {
    match c {
        ControllerArg::Mpc => rt::ObserverKind::None,
        ControllerArg::Smdo => rt::ObserverKind::Smdo,
        ControllerArg::Stsmdo => rt::ObserverKind::Stsmdo,
        ControllerArg::Astsmdo => rt::ObserverKind::Astsmdo,
    }
}

/// Whether two specs have the same generated MPC laws: the same sample time and the same
/// `[translation]` and `[rotation]` sections. The rest of a spec (vehicle, observer,
/// inversion) is the runtime core's parameters, passed to the compiled laws at run time.
pub fn same_controller(a: &Spec, b: &Spec) -> bool {
    a.sample_time == b.sample_time && a.translation == b.translation && a.rotation == b.rotation
}

/// Makes controllers of one spec with one implementation, any observer kind.
pub struct Factory {
    source: Source,
    /// The implementation that flies: the one asked for.
    pub implementation: ImplArg,
}

enum Source {
    Compiled(fn(rt::CoreParams) -> Boxed, Box<rt::CoreParams>),
    /// The design's law run from memory at the spec's precision, bounded or not (a spec not
    /// compiled in, or any f32 spec).
    InMemory(InMemoryLaw),
    Reference(Box<Spec>),
}

impl Factory {
    /// The factory for `loaded` in its spec's precision. A spec whose design fails (what
    /// `quadctl check` refuses) is refused here too, at the line and column of the key
    /// responsible, before anything flies.
    pub fn new(loaded: &LoadedSpec, requested: ImplArg) -> CliResult<Factory> {
        let spec = &loaded.spec;
        if spec.precision == Precision::F32 && requested == ImplArg::Reference {
            return Err(CliError::usage(format!(
                "`{}`: precision f32 flies the generated law; the reference (Clarabel) runs in f64",
                loaded.label
            )));
        }
        if requested == ImplArg::Generated {
            if let Some(c) = compiled()
                .iter()
                .filter(|_| spec.precision == Precision::F64 && spec.vehicle.rotors.len() == 4)
                .find(|c| same_controller(spec, &(c.spec)()))
            {
                return Ok(Factory {
                    source: Source::Compiled(
                        c.make,
                        Box::new(quadctl_reference::core_params(spec)),
                    ),
                    implementation: ImplArg::Generated,
                });
            }
            // The same law the generated module computes, from the design held in memory
            // (`quadctl_host`, shared with the Python package).
            return Ok(Factory {
                source: Source::InMemory(InMemoryLaw::load(loaded).map_err(inputs::cli_error)?),
                implementation: ImplArg::Generated,
            });
        }
        // The design `check` makes; the reference flies the same problem, so a design that
        // cannot be made (an ill-conditioned Hessian, a value it cannot design for) is no
        // controller either.
        quadctl_codegen::design(spec).map_err(|e| inputs::codegen_error(loaded, &e))?;
        // Fail now, not in the middle of a batch of runs.
        reference(spec, rt::ObserverKind::None).map_err(|e| reference_error(loaded, &e))?;
        Ok(Factory {
            source: Source::Reference(Box::new(spec.clone())),
            implementation: ImplArg::Reference,
        })
    }

    /// A controller at rest with observer `kind`.
    pub fn build(&self, kind: rt::ObserverKind) -> CliResult<Boxed> {
        match &self.source {
            Source::Compiled(make, params) => {
                let mut params = **params;
                params.observer.kind = kind;
                Ok(make(params))
            }
            Source::InMemory(law) => law.build_any(kind).map_err(|e| {
                CliError::failure(format!("cannot build the in-memory controller: {e:?}"))
            }),
            Source::Reference(spec) => reference(spec, kind).map_err(|e| {
                CliError::failure(format!("cannot build the reference controller: {e}"))
            }),
        }
    }
}

/// The reference controller of `spec`'s rotor count with observer `kind`.
fn reference(
    spec: &Spec,
    kind: rt::ObserverKind,
) -> Result<AnyController, quadctl_reference::ReferenceError> {
    use quadctl_reference::reference_controller_of as of;
    let settings = quadctl_reference::ReferenceSettings::default();
    Ok(match spec.vehicle.rotors.len() {
        6 => {
            let mut c = of::<6>(spec, &settings)?;
            c.set_observer(kind);
            AnyController::Six(Box::new(c))
        }
        8 => {
            let mut c = of::<8>(spec, &settings)?;
            c.set_observer(kind);
            AnyController::Eight(Box::new(c))
        }
        _ => {
            let mut c = of::<4>(spec, &settings)?;
            c.set_observer(kind);
            AnyController::Four(Box::new(c))
        }
    })
}

/// A reference controller that cannot be built, at the line and column of the spec value it
/// names when it names one.
fn reference_error(loaded: &LoadedSpec, e: &quadctl_reference::ReferenceError) -> CliError {
    let at = match e {
        quadctl_reference::ReferenceError::InvalidSpec { field, .. } => {
            quadctl_spec::key_position(&loaded.source, field)
        }
        _ => None,
    }
    .map(|(line, col)| format!("{}:{line}:{col}: ", loaded.label))
    .unwrap_or_default();
    CliError::failure(format!(
        "{at}cannot build the reference controller of `{}`: {e}",
        loaded.label
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use quadctl_runtime::Controller;
    use quadctl_spec as spec;

    /// The four-rotor controller a paper-spec factory builds.
    fn four(c: AnyController) -> Box<dyn Controller + Send> {
        match c {
            AnyController::Four(c) => c,
            other => panic!("{other:?}"),
        }
    }

    /// `spec` as if read from a file called `label` (no source text: no positions).
    fn loaded(spec: Spec, label: &str) -> LoadedSpec {
        LoadedSpec {
            spec,
            label: label.into(),
            source: String::new(),
            warnings: Vec::new(),
        }
    }

    #[test]
    fn same_controller_compares_only_what_the_mpc_laws_are_generated_from() {
        let paper = Spec::paper();
        let mut renamed = paper.clone();
        renamed.name = "mine".into();
        renamed.observer.kind = spec::ObserverKind::Smdo;
        renamed.observer.smdo_filter = 0.0;
        renamed.inversion.max_tilt = 1.0;
        assert!(same_controller(&paper, &renamed));
        let mut other_ts = paper.clone();
        other_ts.sample_time = 0.02;
        assert!(!same_controller(&paper, &other_ts));
        let mut other = paper.clone();
        other.translation.hu = 20;
        assert!(!same_controller(&paper, &other));
        assert!(!same_controller(&paper, &Spec::paper_constrained()));
    }

    #[test]
    fn factory_flies_the_implementation_asked_for() {
        for spec in [Spec::paper(), Spec::paper_constrained()] {
            let f = Factory::new(&loaded(spec.clone(), "x"), ImplArg::Generated).unwrap();
            assert_eq!(f.implementation, ImplArg::Generated, "{}", spec.name);
            assert!(matches!(f.source, Source::Compiled(..)), "{}", spec.name);
        }
        // Specs not compiled in, unconstrained or bounded, fly their own law from memory.
        let mut other = Spec::paper();
        other.rotation.hp = 12;
        let mut bounded = Spec::paper_constrained();
        bounded.rotation.hp = 12;
        for spec in [other, bounded] {
            let f = Factory::new(&loaded(spec, "other.toml"), ImplArg::Generated).unwrap();
            assert_eq!(f.implementation, ImplArg::Generated);
            assert!(matches!(f.source, Source::InMemory(..)));
        }
        let f = Factory::new(&loaded(Spec::paper(), "x"), ImplArg::Reference).unwrap();
        assert_eq!(f.implementation, ImplArg::Reference);
    }

    /// A generated controller and the reference of the same spec agree on one step: the
    /// factory wires the right spec to the right implementation, with the observer switched.
    #[test]
    fn generated_and_reference_agree_on_a_step() {
        let spec = Spec::paper();
        let generated = Factory::new(&loaded(spec.clone(), "x"), ImplArg::Generated).unwrap();
        let reference = Factory::new(&loaded(spec.clone(), "x"), ImplArg::Reference).unwrap();
        let m = rt::Measurement {
            p: [0.2, 4.9, 1.9],
            v: [0.3, 0.0, 0.1],
            eta: [0.01, -0.02, 0.0],
            omega: [0.0; 3],
        };
        let preview: Vec<[f64; 3]> = (0..=150)
            .map(|i| [0.35 * i as f64 * 0.01, 5.0, 2.0])
            .collect();
        for kind in [rt::ObserverKind::None, rt::ObserverKind::Astsmdo] {
            let mut g = four(generated.build(kind).unwrap());
            let mut r = four(reference.build(kind).unwrap());
            let (cg, cr) = (g.step(&m, &preview), r.step(&m, &preview));
            for i in 0..4 {
                let tol = 1e-4 * cr.w_cmd[i].abs().max(1.0);
                assert!(
                    (cg.w_cmd[i] - cr.w_cmd[i]).abs() <= tol,
                    "{kind:?} rotor {i}: {} vs {}",
                    cg.w_cmd[i],
                    cr.w_cmd[i]
                );
            }
        }
    }

    /// `Controller::step` flags a preview that is not H_p + 1 points long, for the generated
    /// and the reference implementation alike; the right length is not flagged.
    #[test]
    fn step_flags_a_preview_of_the_wrong_length() {
        let spec = Spec::paper();
        let m = rt::Measurement {
            p: [0.0, 5.0, 2.0],
            ..rt::Measurement::default()
        };
        for imp in [ImplArg::Generated, ImplArg::Reference] {
            let f = Factory::new(&loaded(spec.clone(), "x"), imp).unwrap();
            let mut c = four(f.build(rt::ObserverKind::None).unwrap());
            let hp = c.preview_len();
            assert_eq!(hp, 150);
            for (n, flagged) in [
                (0, true),
                (1, true),
                (hp, true),
                (hp + 1, false),
                (hp + 2, true),
            ] {
                c.reset();
                let preview = vec![[0.0, 5.0, 2.0]; n];
                let cmd = c.step(&m, &preview);
                assert_eq!(cmd.preview_mismatch, flagged, "{imp:?}, {n} points");
                assert_eq!(cmd.status, rt::CommandStatus::Ok, "{imp:?}, {n} points");
            }
        }
    }
}
