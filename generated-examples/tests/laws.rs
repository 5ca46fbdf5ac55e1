//! The compiled generated MPC laws against the design's definitions: the unconstrained first
//! move against the dense H⁻¹Θ_zᵀQ(T − Ψx − Υu), the bounded rotational QP (and its reported
//! active set) against an exhaustive active-set search, and the fallback when the iteration
//! cap is hit (the solver's iterate, clipped) against the runtime's solver run on the design.

use generated_examples::{paper, paper_constrained};
use nalgebra::{DMatrix, DVector};
use quadctl_runtime::qp::{self, HeapQp, QpStatus, Side};
use quadctl_runtime::{MpcLaw, Preview, SolveStatus};
use quadctl_spec::Spec;

// Test fixtures: only some of their laws are used here.
#[allow(dead_code)]
mod fixture {
    include!(concat!(env!("OUT_DIR"), "/capped_fixture.rs"));
    include!(concat!(env!("OUT_DIR"), "/window_fixture.rs"));
}

/// xorshift64*: deterministic random numbers without a dependency.
struct Rng(u64);

impl Rng {
    fn unit(&mut self) -> f64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        (x.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    fn vec3(&mut self, s: f64) -> [f64; 3] {
        [self.unit() * s, self.unit() * s, self.unit() * s]
    }
    fn state(&mut self, s: f64) -> [f64; 6] {
        let (a, b) = (self.vec3(s), self.vec3(s));
        [a[0], a[1], a[2], b[0], b[1], b[2]]
    }
    fn preview(&mut self, len: usize, s: f64) -> Vec<[f64; 3]> {
        let base = self.vec3(s);
        (0..len)
            .map(|i| {
                let t = i as f64 * 0.01;
                [base[0] + t.sin(), base[1] + t.cos(), base[2] + 0.3 * t]
            })
            .collect()
    }
}

/// A random point strictly inside [lo, hi] per axis.
fn inside(rng: &mut Rng, lo: &[f64; 3], hi: &[f64; 3]) -> [f64; 3] {
    core::array::from_fn(|a| 0.5 * (lo[a] + hi[a]) + 0.45 * (hi[a] - lo[a]) * rng.unit())
}

fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs() / y.abs().max(1.0))
        .fold(0.0, f64::max)
}

#[test]
fn unconstrained_moves_equal_the_dense_definition() {
    let design = quadctl_codegen::design(&Spec::paper()).expect("designs");
    let mut rng = Rng(17);
    let mut translation = paper::TranslationMpc::new();
    let mut rotation = paper::RotationMpc::new();
    let mut worst: f64 = 0.0;
    for trial in 0..100 {
        let (x, u_prev) = (rng.state(3.0), rng.vec3(2.0));
        let len = [151, 400, 60, 1, 0][trial % 5];
        let pv = rng.preview(len, 5.0);
        let (du, status) = translation.solve(&x, &u_prev, Preview::Samples(&pv));
        assert_eq!(status, SolveStatus::Unconstrained);
        let dense = design
            .translation
            .dense_first_move(&x, &u_prev, &pv)
            .expect("dense");
        worst = worst.max(rel_err(&du, &dense));
        // The rotational loop holds η_c: a constant preview is a one-point preview.
        let c = rng.vec3(0.3);
        let (du, _) = rotation.solve(&x, &u_prev, Preview::Constant(c));
        let dense = design
            .rotation
            .dense_first_move(&x, &u_prev, &[c])
            .expect("dense");
        worst = worst.max(rel_err(&du, &dense));
    }
    assert!(
        worst <= 1e-9,
        "generated vs dense: relative error {worst:e}"
    );
    let (du, status) = translation.solve(
        &[f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0],
        &[0.0; 3],
        Preview::Samples(&[]),
    );
    assert_eq!((du, status), ([0.0; 3], SolveStatus::InvalidInput));
}

#[test]
fn a_later_penalty_window_is_honoured() {
    // H_w = 5 and 2: the gains start at s_p(k+H_w); previews shorter than H_w hold their last point.
    let spec = match quadctl_spec::load_spec(std::path::Path::new("../specs/window.toml")) {
        Ok(spec) => spec,
        Err(e) => panic!("{e}"),
    };
    assert!(spec.translation.hw > 1 && spec.rotation.hw > 1);
    let design = quadctl_codegen::design(&spec).expect("designs");
    let mut translation = fixture::window::TranslationMpc::new();
    let mut rotation = fixture::window::RotationMpc::new();
    let mut rng = Rng(53);
    let mut worst: f64 = 0.0;
    for trial in 0..40 {
        let (x, u_prev) = (rng.state(3.0), rng.vec3(2.0));
        let len = [spec.translation.hp + 1, 3, 1, 0][trial % 4];
        let pv = rng.preview(len, 5.0);
        let (du, _) = translation.solve(&x, &u_prev, Preview::Samples(&pv));
        let dense = design
            .translation
            .dense_first_move(&x, &u_prev, &pv)
            .expect("dense");
        worst = worst.max(rel_err(&du, &dense));
        let c = rng.vec3(0.3);
        let (du, _) = rotation.solve(&x, &u_prev, Preview::Constant(c));
        let dense = design
            .rotation
            .dense_first_move(&x, &u_prev, &[c])
            .expect("dense");
        worst = worst.max(rel_err(&du, &dense));
    }
    assert!(worst <= 1e-9, "generated vs dense with H_w > 1: {worst:e}");
}

/// One axis of a condensed QP: min ½ΔUᵀHΔU + gᵀΔU s.t. lower ≤ AΔU ≤ upper.
struct AxisQp {
    h: DMatrix<f64>,
    g: DVector<f64>,
    a: DMatrix<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl AxisQp {
    /// The exact optimum by trying every active set (each row inactive, at its lower or at its
    /// upper bound): the minimiser over the feasible face minimisers is the optimum, since
    /// the problem is strictly convex. Exponential, so only for the small rotational QP.
    fn exhaustive(&self) -> DVector<f64> {
        let (n, m) = (self.h.nrows(), self.a.nrows());
        let mut best: Option<(f64, DVector<f64>)> = None;
        for code in 0..3usize.pow(m as u32) {
            let mut active = Vec::new();
            let mut c = code;
            for row in 0..m {
                match c % 3 {
                    1 => active.push((row, self.lower[row])),
                    2 => active.push((row, self.upper[row])),
                    _ => {}
                }
                c /= 3;
            }
            if active.len() > n || active.iter().any(|(_, b)| !b.is_finite()) {
                continue;
            }
            let k = active.len();
            let mut kkt = DMatrix::<f64>::zeros(n + k, n + k);
            let mut rhs = DVector::<f64>::zeros(n + k);
            kkt.view_mut((0, 0), (n, n)).copy_from(&self.h);
            rhs.rows_mut(0, n).copy_from(&(-&self.g));
            for (i, (row, b)) in active.iter().enumerate() {
                for j in 0..n {
                    kkt[(n + i, j)] = self.a[(*row, j)];
                    kkt[(j, n + i)] = self.a[(*row, j)];
                }
                rhs[n + i] = *b;
            }
            let Some(sol) = kkt.lu().solve(&rhs) else {
                continue;
            };
            let x = sol.rows(0, n).into_owned();
            let ax = &self.a * &x;
            let feasible =
                (0..m).all(|r| ax[r] >= self.lower[r] - 1e-9 && ax[r] <= self.upper[r] + 1e-9);
            if feasible {
                let cost = 0.5 * x.dot(&(&self.h * &x)) + self.g.dot(&x);
                if best.as_ref().is_none_or(|(b, _)| cost < *b) {
                    best = Some((cost, x));
                }
            }
        }
        best.map(|(_, x)| x)
            .unwrap_or_else(|| DVector::from_element(n, f64::NAN))
    }
}

#[test]
fn bounded_rotation_moves_equal_the_exhaustive_optimum() {
    let design = quadctl_codegen::design(&Spec::paper_constrained()).expect("designs");
    let sub = &design.rotation;
    let bounds = sub.bounds.expect("bounded");
    let kernel = &sub.kernels[0];
    let (cd, qp) = (&kernel.condensed, kernel.qp.as_ref().expect("qp"));
    let hu = cd.problem.hu;
    let mut law = paper_constrained::RotationMpc::new();
    let mut rng = Rng(23);
    let (mut active_cases, mut worst, mut listed) = (0, 0.0f64, 0);
    for _ in 0..60 {
        // u(k−1) inside its bounds (outside them the QP can be infeasible: Δu is bounded too).
        let x = rng.state(0.4);
        let u_prev = inside(&mut rng, &bounds.u_min, &bounds.u_max);
        let c = rng.vec3(0.5);
        let (du, status) = law.solve(&x, &u_prev, Preview::Constant(c));
        assert!(du.iter().all(|v| v.is_finite()));
        if matches!(status, SolveStatus::Optimal { .. }) {
            active_cases += 1;
        }
        assert!(
            !matches!(
                status,
                SolveStatus::IterationLimit | SolveStatus::Infeasible
            ),
            "{status:?}"
        );
        let mut faces = Vec::new();
        for axis in 0..3 {
            let xa = DVector::from_vec(vec![x[axis], x[axis + 3]]);
            let ua = DVector::from_element(1, u_prev[axis]);
            let pv = [DVector::from_element(1, c[axis])];
            let f = qp.linear.apply(cd, &xa, &ua, &pv);
            let mut lower = vec![bounds.du_min[axis]; hu];
            let mut upper = vec![bounds.du_max[axis]; hu];
            lower.extend(std::iter::repeat_n(bounds.u_min[axis] - u_prev[axis], hu));
            upper.extend(std::iter::repeat_n(bounds.u_max[axis] - u_prev[axis], hu));
            let exact = AxisQp {
                h: cd.h.clone(),
                g: -f,
                a: qp.rows.clone(),
                lower: lower.clone(),
                upper: upper.clone(),
            }
            .exhaustive();
            worst = worst.max((du[axis] - exact[0]).abs() / exact[0].abs().max(1.0));
            faces.push((exact, lower, upper));
        }
        // The reported active set: as many rows as the status counts, each at its bound at
        // the exact optimum (on the side reported).
        let active: Vec<(usize, usize, Side)> = law.active_set().collect();
        let count = match status {
            SolveStatus::Optimal { active, .. } => usize::from(active),
            _ => 0,
        };
        assert_eq!(active.len(), count, "{active:?} vs {status:?}");
        for &(axis, row, side) in &active {
            let (exact, lower, upper) = &faces[axis];
            let value = qp.rows.row(row).dot(&exact.transpose());
            let bound = match side {
                Side::Lower => lower[row],
                Side::Upper => upper[row],
            };
            assert!(
                (value - bound).abs() <= 1e-9 * bound.abs().max(1.0),
                "axis {axis} row {row} {side:?}: {value} vs bound {bound}"
            );
        }
        listed += active.len();
    }
    assert!(listed >= 10, "only {listed} active rows listed in all");
    assert!(
        worst <= 1e-8,
        "generated QP vs exhaustive optimum: {worst:e}"
    );
    assert!(
        active_cases >= 10,
        "only {active_cases} of 60 cases had active bounds: the test would not test the QP"
    );
}

#[test]
fn bounded_translation_moves_respect_the_bounds() {
    let design = quadctl_codegen::design(&Spec::paper_constrained()).expect("designs");
    let sub = &design.translation;
    let b = sub.bounds.expect("bounded");
    let mut law = paper_constrained::TranslationMpc::new();
    let mut rng = Rng(31);
    let mut solved = 0;
    for trial in 0..40 {
        // u(k−1) inside its bounds, as the closed loop keeps it.
        let x = rng.state(1.5);
        let u_prev = inside(&mut rng, &b.u_min, &b.u_max);
        let pv = rng.preview(151, 2.0);
        let (du, status) = law.solve(&x, &u_prev, Preview::Samples(&pv));
        match status {
            SolveStatus::Unconstrained => {
                let dense = sub.dense_first_move(&x, &u_prev, &pv).expect("dense");
                assert!(rel_err(&du, &dense) <= 1e-9, "trial {trial}");
            }
            SolveStatus::Optimal { .. } => solved += 1,
            // The spec's cap can be too low for a heavily bounded case; the fallback (tested
            // below) still keeps the first move inside the bounds.
            SolveStatus::IterationLimit => {}
            other => panic!("trial {trial}: {other:?}"),
        }
        for a in 0..3 {
            let u = u_prev[a] + du[a];
            assert!(
                du[a] >= b.du_min[a] - 1e-9 && du[a] <= b.du_max[a] + 1e-9,
                "trial {trial}: Δu {du:?}"
            );
            assert!(
                u >= b.u_min[a] - 1e-9 && u <= b.u_max[a] + 1e-9,
                "trial {trial}: u {u}"
            );
        }
    }
    assert!(solved >= 5, "only {solved} QPs were solved to optimality");
}

/// Axis 0's QP of a bounded per-axis subsystem as the generated code holds it, from the
/// design: N = H_u variables, M = 2·H_u rows (Δu, then u).
struct AxisZeroQp<const N: usize, const M: usize> {
    /// The runtime's QP of the design's `J` (its `H` and start factor as the generated
    /// constants hold them).
    qp: HeapQp,
    g: [f64; N],
    lower: [f64; M],
    upper: [f64; M],
}

impl<const N: usize, const M: usize> AxisZeroQp<N, M> {
    /// `preview[i]` = axis 0's s_p(k+i) (held at its last point).
    fn new(
        sub: &quadctl_codegen::design::SubsystemDesign,
        x: &[f64; 6],
        u_prev: &[f64; 3],
        preview: &[f64],
    ) -> Self {
        let b = sub.bounds.expect("bounded");
        let k = sub.structure.axis_kernel[0];
        let kernel = &sub.kernels[k];
        let (cd, gains) = (&kernel.condensed, kernel.qp.as_ref().expect("qp"));
        assert_eq!((gains.j.nrows(), gains.rows.nrows()), (N, M));
        let xa = DVector::from_vec(vec![x[0], x[3]]);
        let ua = DVector::from_element(1, u_prev[0]);
        let pvs: Vec<DVector<f64>> = preview
            .iter()
            .map(|&p| DVector::from_element(1, p))
            .collect();
        let f = gains.linear.apply(cd, &xa, &ua, &pvs);
        let row_major = |m: &DMatrix<f64>| -> Vec<f64> {
            (0..N)
                .flat_map(|r| (0..N).map(move |c| m[(r, c)]))
                .collect()
        };
        let (h, inverse) = (row_major(&gains.h), row_major(&gains.inverse));
        let qp = HeapQp::new(h, &inverse, gains.inputs, gains.kinds.du, gains.kinds.u)
            .expect("structure");
        AxisZeroQp {
            qp,
            g: core::array::from_fn(|i| -f[i]),
            lower: core::array::from_fn(|i| {
                if i < N {
                    b.du_min[0]
                } else {
                    b.u_min[0] - u_prev[0]
                }
            }),
            upper: core::array::from_fn(|i| {
                if i < N {
                    b.du_max[0]
                } else {
                    b.u_max[0] - u_prev[0]
                }
            }),
        }
    }

    /// A cold solve with `cap` iterations: (status, ΔU).
    fn solve(&self, cap: usize) -> (QpStatus, [f64; N]) {
        let mut cold = self.qp.clone();
        cold.reset();
        let mut x = [0.0; N];
        let out = cold.solve(&self.g, &self.lower, &self.upper, cap, &mut x);
        (out.status, x)
    }
}

/// What the capped law's fallbacks did over a sweep.
#[derive(Debug, Default)]
struct Fallbacks {
    /// Cases that hit the cap.
    capped: usize,
    /// Of those, cases where the iterate's clipped first move differs from the former
    /// fallback's (the unconstrained first move, clipped).
    differ: usize,
    /// Of those, cases where the iterate's is the closer to the optimum's first move.
    closer: usize,
    /// Σ |fallback − optimum's first move| over the differing cases: (iterate, former).
    distance: (f64, f64),
    /// Differing cases where the former fallback moved opposite to the optimum, and of
    /// those, how many the iterate's was the closer.
    opposite: (usize, usize),
}

impl Fallbacks {
    /// Checks one capped case: the law's move `du` (axis 0) is the capped cold solver's
    /// iterate, its first move clipped; records how it and the former fallback compare with
    /// the optimum.
    fn see<const N: usize, const M: usize>(
        &mut self,
        qp: &AxisZeroQp<N, M>,
        du: f64,
        unconstrained: f64,
        clip: impl Fn(f64) -> f64,
    ) {
        self.capped += 1;
        let (capped, iterate) = qp.solve(1);
        assert_eq!(capped, QpStatus::IterationLimit);
        let expect = clip(iterate[0]);
        assert!(
            (du - expect).abs() <= 1e-9 * expect.abs().max(1.0),
            "fallback {du} vs clipped iterate {expect}"
        );
        let (optimal, optimum) = qp.solve(100_000);
        assert_eq!(optimal, QpStatus::Optimal);
        let former = clip(unconstrained);
        if (former - expect).abs() > 1e-9 * expect.abs().max(1.0) {
            self.differ += 1;
            let (new, old) = ((expect - optimum[0]).abs(), (former - optimum[0]).abs());
            self.closer += usize::from(new < old);
            self.distance.0 += new;
            self.distance.1 += old;
            if former * optimum[0] < 0.0 {
                self.opposite.0 += 1;
                self.opposite.1 += usize::from(new < old);
            }
        }
    }
}

/// The capped fixture (cap 1) falls back to its solver's iterate, first move clipped; where
/// that differs from the former fallback (the unconstrained first move, clipped), it is the
/// closer to the constrained optimum. Large errors saturate both at the Δu bound; small errors
/// with u(k−1) near a u bound are where they differ (the unconstrained move may even point
/// away from the optimum).
#[test]
fn the_iteration_cap_falls_back_to_the_clipped_iterate() {
    let design = quadctl_codegen::design(&Spec::paper_constrained()).expect("designs");
    let mut rng = Rng(41);
    // Only axis 0 is excited: axes 1 and 2 sit at rest (their move is 0, unconstrained), so
    // the subsystem's status is axis 0's own. A fresh law per case: no warm start, so its one
    // iteration is the cold solver's first step from its seeded active set.
    let on_axis0 = |v: f64| [v, 0.0, 0.0];
    let sub = &design.translation;
    let b = sub.bounds.expect("bounded");
    let mut translation = Fallbacks::default();
    for case in 0..1200 {
        let large = case < 20;
        let scale = if large {
            1.0
        } else {
            10f64.powf(-3.0 + 2.0 * (rng.unit() + 1.0) / 2.0)
        };
        let (x0, v0) = (rng.unit() * 3.0 * scale, rng.unit() * 3.0 * scale);
        let u0 = if large {
            rng.unit() * 0.9 * b.u_max[0]
        } else {
            (0.9 + 0.1 * rng.unit().abs()) * b.u_max[0] * rng.unit().signum()
        };
        let (x, u_prev) = ([x0, 0.0, 0.0, v0, 0.0, 0.0], on_axis0(u0));
        let (base, slope) = (rng.unit() * 6.0 * scale, rng.unit() * 3.0 * scale);
        let pv: Vec<[f64; 3]> = if large {
            rng.preview(151, 6.0)
                .iter()
                .map(|p| on_axis0(p[0]))
                .collect()
        } else {
            (0..151)
                .map(|i| on_axis0(base + slope * i as f64 * 0.01))
                .collect()
        };
        let mut law = fixture::capped::TranslationMpc::new();
        let (du, status) = law.solve(&x, &u_prev, Preview::Samples(&pv));
        if status != SolveStatus::IterationLimit {
            continue;
        }
        assert_eq!([du[1], du[2]], [0.0, 0.0]);
        let axis0: Vec<f64> = pv.iter().map(|p| p[0]).collect();
        let qp = AxisZeroQp::<30, 60>::new(sub, &x, &u_prev, &axis0);
        let free = sub.first_move(&x, &u_prev, &pv)[0];
        translation.see(&qp, du[0], free, |v| {
            qp::clip_first_move(v, u0, b.du_min[0], b.du_max[0], b.u_min[0], b.u_max[0])
        });
    }
    let sub = &design.rotation;
    let b = sub.bounds.expect("bounded");
    let mut rotation = Fallbacks::default();
    for _ in 0..4000 {
        let scale = 10f64.powf(-3.0 + 3.5 * (rng.unit() + 1.0) / 2.0);
        let (x0, v0) = (rng.unit() * 0.4 * scale, rng.unit() * 20.0 * scale);
        let u0 = rng.unit() * b.u_max[0];
        let (x, u_prev) = ([x0, 0.0, 0.0, v0, 0.0, 0.0], on_axis0(u0));
        let c = rng.unit() * 0.5 * scale;
        let mut law = fixture::capped::RotationMpc::new();
        let (du, status) = law.solve(&x, &u_prev, Preview::Constant(on_axis0(c)));
        if status != SolveStatus::IterationLimit {
            continue;
        }
        let qp = AxisZeroQp::<3, 6>::new(sub, &x, &u_prev, &[c]);
        let free = sub.first_move(&x, &u_prev, &[on_axis0(c)])[0];
        rotation.see(&qp, du[0], free, |v| {
            qp::clip_first_move(v, u0, b.du_min[0], b.du_max[0], b.u_min[0], b.u_max[0])
        });
    }
    println!("cap 1, translation: {translation:?}\ncap 1, rotation: {rotation:?}");
    // From the seeded cold start the rotation's 3-move QPs mostly take no more than one step,
    // so its cap of 1 is seldom hit: the capped cases it has are checked one by one in `see`,
    // the statistics below only where there are enough of them.
    assert!(
        translation.capped >= 100,
        "the cap of 1 was hit only {} times on the translation",
        translation.capped,
    );
    for (name, f) in [("translation", &translation), ("rotation", &rotation)]
        .into_iter()
        .filter(|(_, f)| f.capped >= 100)
    {
        assert!(
            f.differ >= 3,
            "{name}: the fallbacks differed in {} cases only",
            f.differ
        );
        assert!(
            f.closer * 10 >= f.differ * 9 && f.distance.0 < f.distance.1,
            "{name}: the iterate was the closer in {} of {} cases; distances {:?}",
            f.closer,
            f.differ,
            f.distance
        );
    }
    assert!(
        translation.opposite.1 >= 1,
        "no case where the former fallback pointed away from the optimum and the iterate's \
         was closer: {translation:?}"
    );
}

/// `active_set` lists the last solve's rows only when a QP ran: not after an admissible
/// unconstrained optimum, rejected inputs or `reset`.
#[test]
fn the_active_set_is_empty_when_no_qp_ran() {
    let mut law = paper_constrained::RotationMpc::new();
    // 0.5 rad away in roll: the first move alone would exceed the Δu bound.
    let far = |law: &mut paper_constrained::RotationMpc| {
        let (_, status) = law.solve(&[0.0; 6], &[0.0; 3], Preview::Constant([0.5, 0.0, 0.0]));
        let SolveStatus::Optimal { active, .. } = status else {
            panic!("expected a bounded optimum, got {status:?}");
        };
        assert!(active > 0);
        assert_eq!(law.active_set().count(), usize::from(active));
        assert!(
            law.active_set().all(|(axis, _, _)| axis == 0),
            "only roll is bounded"
        );
    };
    far(&mut law);
    let (_, status) = law.solve(&[0.0; 6], &[0.0; 3], Preview::Constant([0.0; 3]));
    assert_eq!(status, SolveStatus::Unconstrained);
    assert_eq!(law.active_set().count(), 0);
    far(&mut law);
    let (_, status) = law.solve(&[f64::NAN; 6], &[0.0; 3], Preview::Constant([0.0; 3]));
    assert_eq!(status, SolveStatus::InvalidInput);
    assert_eq!(law.active_set().count(), 0);
    far(&mut law);
    law.reset();
    assert_eq!(law.active_set().count(), 0);
}
