//! The build-time bound on |Δu_f32 − Δu_f64| holds: 10⁵ inputs drawn in the spec's
//! `[error_bound]` box per subsystem, the f32 law (constants and inputs rounded to f32) against
//! the f64 law, never farther apart than the bound of their axis; and for the paper spec the
//! bound is within 1e-3 of the move's scale (the largest |Δu| over the box).

use quadctl_codegen::design::error_bound::move_error_bound;
use quadctl_codegen::design::law::DesignLaw;
use quadctl_runtime::{MpcLaw, Preview};
use quadctl_spec::Spec;

const SAMPLES: usize = 100_000;

/// xorshift64*: deterministic random numbers in [−1, 1).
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
}

/// The largest |Δu_f32 − Δu_f64| per axis over `SAMPLES` inputs in the box, and the bound.
fn measure(spec: &Spec) -> Vec<(String, [f64; 3], [f64; 3], f64)> {
    let design = quadctl_codegen::design(spec).expect("designs");
    let b = &spec.error_box;
    let mut out = Vec::new();
    for (sub, (rs, rv, ru)) in [
        (
            &design.translation,
            (b.position, b.velocity, b.translation_input),
        ),
        (&design.rotation, (b.angle, b.angle_rate, b.rotation_input)),
    ] {
        let bound = move_error_bound(sub, b);
        let mut l64 = DesignLaw::<f64>::new(sub);
        let mut l32 = DesignLaw::<f32>::new(sub);
        let hp = sub.problem.mpc.hp;
        let mut rng = Rng(0x5DEE_CE66_D1CE_4E5B ^ hp as u64);
        let mut worst = [0.0f64; 3];
        let mut preview = vec![[0.0; 3]; hp + 1];
        let mut preview32 = vec![[0.0f32; 3]; hp + 1];
        for k in 0..SAMPLES {
            let (z, v) = (rng.vec3(rs), rng.vec3(rv));
            let x = [z[0], z[1], z[2], v[0], v[1], v[2]];
            let u = rng.vec3(ru);
            for (p, q) in preview.iter_mut().zip(preview32.iter_mut()) {
                *p = rng.vec3(rs);
                *q = p.map(|c| c as f32);
            }
            // Every fourth input a constant set-point (how the rotational law is driven).
            let constant = rng.vec3(rs);
            let (p64, p32) = if k % 4 == 0 {
                (
                    Preview::Constant(constant),
                    Preview::Constant(constant.map(|c| c as f32)),
                )
            } else {
                (
                    Preview::Samples(&preview[..]),
                    Preview::Samples(&preview32[..]),
                )
            };
            let (d64, _) = l64.solve(&x, &u, p64);
            let (d32, _) = l32.solve(&x.map(|c| c as f32), &u.map(|c| c as f32), p32);
            for a in 0..3 {
                worst[a] = worst[a].max((f64::from(d32[a]) - d64[a]).abs());
            }
        }
        out.push((
            sub.name().to_string(),
            worst,
            bound.per_axis,
            bound.relative(),
        ));
    }
    out
}

fn check(spec: &Spec) -> Vec<(String, [f64; 3], [f64; 3], f64)> {
    let figures = measure(spec);
    for (name, worst, bound, relative) in &figures {
        eprintln!(
            "{} {name}: measured max |du32 - du64| {:.3e} {:.3e} {:.3e}, bound {:.3e} {:.3e} {:.3e}, bound/scale {relative:.3e}",
            spec.name, worst[0], worst[1], worst[2], bound[0], bound[1], bound[2]
        );
        for a in 0..3 {
            assert!(
                worst[a] <= bound[a],
                "{} {name} axis {a}: deviation {} above the bound {}",
                spec.name,
                worst[a],
                bound[a]
            );
            // The bound is a worst case, not a vacuous one: the sample comes within a few
            // orders of magnitude of it.
            assert!(
                worst[a] > 0.0 && worst[a] >= bound[a] * 1e-4,
                "{name} axis {a}"
            );
        }
    }
    figures
}

#[test]
fn the_paper_bound_holds_and_is_within_1e3_of_the_scale() {
    for (name, _, _, relative) in check(&Spec::paper()) {
        assert!(relative <= 1e-3, "{name}: {relative}");
    }
}

#[test]
fn the_robust_bound_holds() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../specs/robust.toml");
    let spec = quadctl_spec::load_spec(std::path::Path::new(path)).expect("loads");
    check(&spec);
}
