//! The build-time checks of a design (`design::stability`): cond(H) past its limit is
//! refused and reported, an unstable nominal closed loop is warned about (and refusable), and a
//! subsystem whose constants would be absurd is refused before it is designed.

use std::path::Path;

use nalgebra::DVector;
use quadctl_codegen::design::stability::{self, MAX_SUBSYSTEM_CONST_BYTES, STABILITY_TOLERANCE};
use quadctl_codegen::design::{design_subsystem, SubsystemDesign, SubsystemProblem, MAX_CONDITION};
use quadctl_codegen::{design, Error};
use quadctl_spec::{Constraints, Spec};

fn shipped() -> Vec<(String, Spec)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../specs");
    let mut specs: Vec<(String, Spec)> = std::fs::read_dir(&dir)
        .expect("specs/ exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| {
            let spec = quadctl_spec::load_spec(&p).expect("shipped specs validate");
            (p.display().to_string(), spec)
        })
        .collect();
    specs.sort_by(|a, b| a.0.cmp(&b.0));
    assert!(specs.len() >= 2);
    specs
}

/// The paper's spec with the translation's horizons (and bounds) changed.
fn translation(hp: usize, hu: usize, bounded: bool) -> SubsystemProblem {
    let base = if bounded {
        Spec::paper_constrained()
    } else {
        Spec::paper()
    };
    let mut mpc = base.translation.clone();
    mpc.hp = hp;
    mpc.hu = hu;
    SubsystemProblem::from_spec("translation", base.sample_time, &mpc)
}

/// ‖(x, u)‖ of one kernel's axis after iterating its nominal plant closed with the *dense*
/// first move (the definition H⁻¹Θ_zᵀQ(T − Ψ_z·x − Υ_z·u(k−1)) from Ψ_z, Θ_z, Υ_z, not the
/// folded gains the check uses), regulating to 0.
fn iterate(d: &SubsystemDesign, steps: usize) -> Vec<f64> {
    let cd = &d.kernels[0].condensed;
    let (a, b) = (&cd.problem.a, &cd.problem.b);
    let m = cd.inputs();
    let preview = vec![DVector::zeros(cd.outputs()); d.problem.mpc.hp + 1];
    let mut x = DVector::from_fn(cd.states(), |i, _| 1.0 - 0.3 * i as f64);
    let mut u = DVector::from_element(m, 0.1);
    let mut norms = Vec::with_capacity(steps);
    for _ in 0..steps {
        let moves = cd.dense_moves(&x, &u, &preview);
        u += moves.rows(0, m);
        x = a * &x + b * &u;
        norms.push((x.norm_squared() + u.norm_squared()).sqrt());
    }
    norms
}

/// The growth rate of the iterated loop over its second half, from the envelope (the largest
/// norm in a window of 100 samples, so an oscillating complex pair does not bias it).
fn growth(norms: &[f64]) -> f64 {
    let peak = |end: usize| norms[end - 100..end].iter().cloned().fold(0.0, f64::max);
    let (m, n) = (norms.len() / 2, norms.len());
    (peak(n) / peak(m)).powf(1.0 / (n - m) as f64)
}

#[test]
fn every_shipped_spec_has_a_stable_nominal_loop() {
    for (name, spec) in shipped() {
        let d = design(&spec).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(stability::warnings(&d).is_empty(), "{name}");
        assert!(stability::check_stable(&d).is_ok(), "{name}");
        for sub in [&d.translation, &d.rotation] {
            for l in stability::closed_loops(sub) {
                assert!(l.spectral_radius < 1.0, "{name} {}: {l:?}", sub.name());
                // Augmented (x, u(k−1)) per kernel: n + m eigenvalues.
                let size = sub.kernels[0].condensed.states() + sub.kernels[0].condensed.inputs();
                assert_eq!(l.eigenvalues.len(), size, "{name}");
            }
        }
    }
}

#[test]
fn the_closed_loop_matrix_is_the_designed_loop_and_its_eigenvalues_are_right() {
    // Stable (the paper's two loops) and unstable (short horizons) kernels.
    let paper = design(&Spec::paper()).expect("designs");
    let mut short = Spec::paper();
    short.translation.hp = 2;
    short.translation.hu = 1;
    short.translation.tref = 0.1;
    short.rotation.hp = 5;
    short.rotation.hu = 2;
    let short = design(&short).expect("designs (warned only)");
    let cases = [
        ("paper translation", &paper.translation, 3000),
        ("paper rotation", &paper.rotation, 1000),
        ("translation hp 2 / hu 1", &short.translation, 3000),
        ("rotation hp 5 / hu 2", &short.rotation, 1000),
    ];
    for (name, d, steps) in cases {
        let kernel = &d.kernels[0];
        let cd = &kernel.condensed;
        let (a, b) = (&cd.problem.a, &cd.problem.b);
        let f = &kernel.first_move;
        let cl = stability::closed_loop_matrix(a, b, &f.state, &f.input).expect("shapes agree");
        let (n, m) = (cd.states(), cd.inputs());

        // One step of the matrix is one step of the plant under the dense first move.
        let preview = vec![DVector::zeros(cd.outputs()); d.problem.mpc.hp + 1];
        for seed in 0..5 {
            let z = DVector::from_fn(n + m, |i, _| ((seed * 7 + i * 3) % 5) as f64 - 2.0);
            let (x, u) = (z.rows(0, n).into_owned(), z.rows(n, m).into_owned());
            let u1 = &u + cd.dense_moves(&x, &u, &preview).rows(0, m);
            let x1 = a * &x + b * &u1;
            let next = &cl * &z;
            let err = (next.rows(0, n) - x1).norm() + (next.rows(n, m) - u1).norm();
            assert!(
                err < 1e-9 * (1.0 + z.norm()),
                "{name}: one step off by {err}"
            );
        }

        // The eigenvalues are those of the matrix: Σ λ^p = tr(CLᵖ) for p = 1 … n + m (the
        // power sums fix the characteristic polynomial).
        let l = &stability::closed_loops(d)[0];
        let mut power = cl.clone();
        for p in 1..=n + m {
            let sum: f64 = l
                .eigenvalues
                .iter()
                .map(|&(re, im)| {
                    let (r, t) = (re.hypot(im), im.atan2(re));
                    r.powi(p as i32) * (t * p as f64).cos()
                })
                .sum();
            let tr = power.trace();
            assert!(
                (sum - tr).abs() < 1e-9 * (1.0 + tr.abs()),
                "{name}: Σλ^{p} = {sum}, tr = {tr}"
            );
            power = &power * &cl;
        }

        // And the radius is how fast the loop grows or decays.
        let rho = stability::spectral_radius(d);
        let rate = growth(&iterate(d, steps));
        assert!(
            (rate - rho).abs() < 1e-3,
            "{name}: eigenvalues say {rho}, the loop grows at {rate}"
        );
        assert_eq!(rho > 1.0, rate > 1.0, "{name}: {rho} vs {rate}");
    }
}

#[test]
fn an_unstable_nominal_loop_is_warned_about_and_can_be_refused() {
    // A short translational horizon: ρ ≈ 1.02 on every axis. The design still compiles (short
    // horizons are legitimate fixtures), with a warning that names the subsystem and ρ.
    let mut spec = Spec::paper();
    spec.translation.hp = 4;
    spec.translation.hu = 2;
    let d = design(&spec).expect("an unstable loop is a warning, not an error");
    let rho = stability::spectral_radius(&d.translation);
    assert!(rho > 1.0 + 1e-3, "ρ = {rho}");
    let warnings = stability::warnings(&d);
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].starts_with("warning: `translation`: the nominal closed loop is unstable"),
        "{}",
        warnings[0]
    );
    assert!(
        warnings[0].contains(&format!("{rho:.9}")),
        "{}",
        warnings[0]
    );
    assert!(warnings[0].contains("x, y, z"), "{}", warnings[0]);
    match stability::check_stable(&d) {
        Err(Error::Design { key, message }) => {
            assert_eq!(key, "translation");
            assert!(message.contains("lengthen `hp`"), "{message}");
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
    assert!(quadctl_codegen::generate(&spec).is_ok());

    // The rotation's loop with axis names of its own.
    let mut spec = Spec::paper();
    spec.rotation.hp = 5;
    spec.rotation.hu = 2;
    let d = design(&spec).expect("designs");
    let warnings = stability::warnings(&d);
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].contains("`rotation`") && warnings[0].contains("roll, pitch, yaw"),
        "{}",
        warnings[0]
    );
}

#[test]
fn a_loop_that_is_marginal_within_the_tolerance_passes() {
    // T_ref = 10⁶ s: the reference keeps the position offset, so position errors decay at
    // 1 − O(Ts/T_ref): ρ is 1 to about 1e-8, slow but not divergent.
    let mut spec = Spec::paper();
    spec.translation.tref = 1.0e6;
    let d = design(&spec).expect("designs");
    let rho = stability::spectral_radius(&d.translation);
    assert!(
        rho > 1.0 - 1e-6 && rho <= 1.0 + STABILITY_TOLERANCE,
        "ρ = {rho}"
    );
    assert!(stability::check_stable(&d).is_ok());
}

#[test]
fn a_near_singular_hessian_is_refused_with_its_condition_number() {
    // One penalised sample (H_w = H_p) and three moves: Θ_zᵀQΘ_z has rank 1, so H's smallest
    // eigenvalue is r. With r = 1e-15 cond(H) ≈ 5e14, far past MAX_CONDITION.
    let mut spec = Spec::paper();
    spec.rotation.hw = spec.rotation.hp;
    spec.rotation.r = [1e-15; 3];
    match design(&spec) {
        Err(e @ Error::NotPositiveDefinite { .. }) => {
            let Error::NotPositiveDefinite { subsystem, cond } = &e else {
                unreachable!()
            };
            assert_eq!(subsystem, "rotation");
            assert!(*cond > MAX_CONDITION, "cond {cond}");
            let text = e.to_string();
            assert!(
                text.contains("cond(H) = ") && text.contains("limit 1e12"),
                "{text}"
            );
        }
        other => panic!("expected NotPositiveDefinite, got {:?}", other.map(|_| ())),
    }
    // An accepted design reports its cond(H): the paper's translation, ≈ 7.3e5 as peer solvers
    // measured it on the same QP, within 1 %.
    let d = design(&Spec::paper()).expect("designs");
    let report = d.report();
    assert!(
        (report.translation.cond_h / 7.3e5 - 1.0).abs() < 0.01,
        "{}",
        report.translation.cond_h
    );
    assert!(report.to_string().contains("cond(H) = 7.25"), "{report}");
}

#[test]
fn absurd_code_is_refused_before_the_design_is_attempted() {
    // A bounded H_u = 2000 MPC: J alone is 2000² doubles (32 MB). Designing it would take
    // tens of seconds and then fail on cond(H); the size floor refuses it first.
    match design_subsystem(&translation(2000, 2000, true)) {
        Err(Error::Design { key, message }) => {
            assert_eq!(key, "translation.hu");
            assert!(
                message.contains(&MAX_SUBSYSTEM_CONST_BYTES.to_string()),
                "{message}"
            );
            assert!(message.contains("shorten `hu` or `hp`"), "{message}");
        }
        other => panic!("expected a size refusal, got {:?}", other.map(|_| ())),
    }
    // The unconstrained law of the same horizons only holds its first block row: its floor
    // is small, so it is not refused for size.
    assert!(stability::check_size(&translation(2000, 2000, false)).is_ok());
}

#[test]
fn the_exact_size_is_checked_once_the_floor_passes() {
    // Three per-axis kernels (different weights per axis) of a bounded H_p 300 / H_u 250 MPC:
    // one kernel (the floor) is ≈ 765 kB, within the limit; the three together ≈ 2.3 MB.
    let mut spec = Spec::paper_constrained();
    spec.translation.hp = 300;
    spec.translation.hu = 250;
    spec.translation.r = [1e-3, 2e-3, 3e-3];
    let problem = SubsystemProblem::from_spec("translation", spec.sample_time, &spec.translation);
    let floor = stability::size_floor(&problem);
    assert!(floor <= MAX_SUBSYSTEM_CONST_BYTES, "floor {floor}");
    match design_subsystem(&problem) {
        Err(Error::Design { key, message }) => {
            assert_eq!(key, "translation.hu");
            assert!(message.contains("B of constants"), "{message}");
        }
        other => panic!("expected a size refusal, got {:?}", other.map(|_| ())),
    }
    // With one shared kernel the same horizons fit.
    spec.translation.r = [1e-3; 3];
    let d = design(&spec).expect("one kernel fits");
    assert_eq!(d.translation.kernels.len(), 1);
    assert!(d.translation.const_bytes() <= MAX_SUBSYSTEM_CONST_BYTES);
}

#[test]
fn the_size_floor_never_exceeds_the_design() {
    // A lower bound, exact when every axis shares one kernel.
    let mut specs: Vec<(String, Spec)> = shipped();
    for (name, du, u) in [("du only", true, false), ("u only", false, true)] {
        let mut s = Spec::paper_constrained();
        let c = s
            .translation
            .constraints
            .get_or_insert_with(Constraints::default);
        if !du {
            c.du_min = None;
            c.du_max = None;
        }
        if !u {
            c.u_min = None;
            c.u_max = None;
        }
        specs.push((name.to_string(), s));
    }
    for (name, spec) in specs {
        let d = design(&spec).unwrap_or_else(|e| panic!("{name}: {e}"));
        for sub in [&d.translation, &d.rotation] {
            let floor = stability::size_floor(&sub.problem);
            let exact = sub.const_bytes();
            assert!(
                floor <= exact,
                "{name} {}: floor {floor} > {exact}",
                sub.name()
            );
            if sub.kernels.len() == 1 {
                assert_eq!(floor, exact, "{name} {}", sub.name());
            }
        }
    }
}

#[test]
fn an_overflowing_sample_time_is_blamed_on_the_top_level_key() {
    // The reader bounds sample_time; a Spec built in code is not. The model's matrix
    // exponential overflows at T_s = 1e300, and the error names `sample_time`, the spec's
    // top-level key, not `translation.sample_time`.
    let mut spec = Spec::paper();
    spec.sample_time = 1e300;
    match design(&spec) {
        Err(Error::Design { key, message }) => {
            assert_eq!(key, "sample_time", "{message}");
            assert!(message.contains("overflowed"), "{message}");
        }
        other => panic!("expected a Design error, got {:?}", other.map(|_| ())),
    }
}
