//! The private helper functions a generated module carries: the loops over the preview and
//! the per-kernel QP step. Generic over const sizes, indexing only through iterators, so no
//! bounds check can fail. Only the helpers a module uses are emitted (no dead code downstream).

use proc_macro2::TokenStream;
use quote::quote;

/// Which helpers a module needs.
#[derive(Debug, Default, Clone, Copy)]
pub struct Needed {
    /// Per-axis unconstrained preview sum.
    pub axis_preview: bool,
    /// Per-axis QP linear-term preview sum and the QP step.
    pub axis_qp: bool,
    /// Coupled unconstrained preview sum.
    pub coupled_preview: bool,
    /// Coupled QP linear-term preview sum and the QP step.
    pub coupled_qp: bool,
}

/// The helper items.
pub fn helpers(needed: Needed, rt: &TokenStream) -> TokenStream {
    let mut out = TokenStream::new();
    let any_qp = needed.axis_qp || needed.coupled_qp;
    if needed.axis_qp || needed.coupled_preview || needed.coupled_qp {
        out.extend(hold());
    }
    if needed.axis_qp || needed.coupled_preview || needed.coupled_qp {
        out.extend(from_sample(rt));
    }
    if needed.axis_preview {
        out.extend(axis_preview(rt));
    }
    if needed.coupled_preview {
        out.extend(coupled_preview(rt));
    }
    if needed.axis_qp {
        out.extend(axis_linear(rt));
    }
    if needed.coupled_qp {
        out.extend(coupled_linear(rt));
    }
    if any_qp {
        out.extend(gradient());
        out.extend(qp_step(rt));
        out.extend(merge(rt));
    }
    out
}

fn hold() -> TokenStream {
    quote! {
        /// The point a short preview holds: its last sample, or z(k) when it is empty.
        fn hold(samples: &[[f64; 3]], z: [f64; 3]) -> [f64; 3] {
            match samples.last() {
                Some(p) => *p,
                None => z,
            }
        }
    }
}

fn from_sample(rt: &TokenStream) -> TokenStream {
    quote! {
        /// The samples s_p(k+first), s_p(k+first+1), … of a preview (empty for a constant one).
        fn from_sample<'a>(preview: &#rt::Preview<'a>, first: usize) -> impl Iterator<Item = &'a [f64; 3]> {
            let samples: &'a [[f64; 3]] = match preview {
                #rt::Preview::Samples(s) => s,
                #rt::Preview::Constant(_) => &[],
            };
            samples.iter().skip(first)
        }
    }
}

fn axis_preview(rt: &TokenStream) -> TokenStream {
    quote! {
        /// Σ_i gain_i·s_p(k+first+i) per axis (`gain[i]` = [g_i; 3]), the preview held at its
        /// last point; the sums are the runtime's, the same loop as the benchmark's floor.
        fn axis_preview<const P: usize>(
            gain: &[[f64; 3]; P],
            sum: f64,
            first: usize,
            preview: #rt::Preview<'_>,
            z: [f64; 3],
        ) -> [f64; 3] {
            match preview {
                #rt::Preview::Constant(c) => [sum * c[0], sum * c[1], sum * c[2]],
                #rt::Preview::Samples(s) => #rt::preview_window_sum(gain, s, first, z),
            }
        }
    }
}

fn coupled_preview(rt: &TokenStream) -> TokenStream {
    quote! {
        /// Σ_i gain_i·s_p(k+first+i) with a 3 × 3 gain per sample (row-major blocks).
        fn coupled_preview<const P: usize>(
            gain: &[[[f64; 3]; 3]; P],
            sum: &[[f64; 3]; 3],
            first: usize,
            preview: #rt::Preview<'_>,
            z: [f64; 3],
        ) -> [f64; 3] {
            let mut acc = [0.0; 3];
            let held = match preview {
                #rt::Preview::Constant(c) => {
                    for (a, row) in acc.iter_mut().zip(sum) {
                        *a = row[0] * c[0] + row[1] * c[1] + row[2] * c[2];
                    }
                    return acc;
                }
                #rt::Preview::Samples(s) => hold(s, z),
            };
            let mut samples = from_sample(&preview, first);
            for block in gain {
                let p = match samples.next() {
                    Some(p) => p,
                    None => &held,
                };
                for (a, row) in acc.iter_mut().zip(block) {
                    *a += row[0] * p[0] + row[1] * p[1] + row[2] * p[2];
                }
            }
            acc
        }
    }
}

fn axis_linear(rt: &TokenStream) -> TokenStream {
    quote! {
        /// Σ_i G_i·s_p(k+first+i) for the three axes at once: `gain[i]` is the column of G
        /// for sample i, `sum` = Σ_i G_i for a constant preview.
        fn axis_linear<const N: usize, const P: usize>(
            gain: &[[f64; N]; P],
            sum: &[f64; N],
            first: usize,
            preview: #rt::Preview<'_>,
            z: [f64; 3],
        ) -> [[f64; N]; 3] {
            let mut acc = [[0.0; N]; 3];
            let [ax, ay, az] = &mut acc;
            let held = match preview {
                #rt::Preview::Constant(c) => {
                    for (((s, x), y), w) in sum.iter().zip(ax.iter_mut()).zip(ay.iter_mut()).zip(az.iter_mut()) {
                        *x = s * c[0];
                        *y = s * c[1];
                        *w = s * c[2];
                    }
                    return acc;
                }
                #rt::Preview::Samples(s) => hold(s, z),
            };
            let mut samples = from_sample(&preview, first);
            for column in gain {
                let p = match samples.next() {
                    Some(p) => p,
                    None => &held,
                };
                for (((g, x), y), w) in column.iter().zip(ax.iter_mut()).zip(ay.iter_mut()).zip(az.iter_mut()) {
                    *x += g * p[0];
                    *y += g * p[1];
                    *w += g * p[2];
                }
            }
            acc
        }
    }
}

fn coupled_linear(rt: &TokenStream) -> TokenStream {
    quote! {
        /// Σ_i G_i·s_p(k+first+i) with G_i = `gain[i]` (three columns of G per sample).
        fn coupled_linear<const N: usize, const P: usize>(
            gain: &[[[f64; N]; 3]; P],
            sum: &[[f64; N]; 3],
            first: usize,
            preview: #rt::Preview<'_>,
            z: [f64; 3],
        ) -> [f64; N] {
            let mut acc = [0.0; N];
            let (columns, p): (&[[f64; N]; 3], [f64; 3]) = match preview {
                #rt::Preview::Constant(c) => (sum, c),
                #rt::Preview::Samples(s) => {
                    let held = hold(s, z);
                    let mut samples = from_sample(&preview, first);
                    for block in gain {
                        let p = match samples.next() {
                            Some(p) => p,
                            None => &held,
                        };
                        for (column, pc) in block.iter().zip(p) {
                            for (a, g) in acc.iter_mut().zip(column) {
                                *a += g * pc;
                            }
                        }
                    }
                    return acc;
                }
            };
            for (column, pc) in columns.iter().zip(&p) {
                for (a, g) in acc.iter_mut().zip(column) {
                    *a += g * pc;
                }
            }
            acc
        }
    }
}

fn gradient() -> TokenStream {
    quote! {
        /// The QP's linear term g = −f, f = linear − Σ shaping·s_p(k) − Σ state·x − Σ input·u(k−1),
        /// each gain stored as its columns.
        fn gradient<const N: usize, const P: usize, const S: usize, const I: usize>(
            linear: &[f64; N],
            shaping: &[[f64; N]; P],
            state: &[[f64; N]; S],
            input: &[[f64; N]; I],
            s0: &[f64; P],
            x: &[f64; S],
            u_prev: &[f64; I],
        ) -> [f64; N] {
            let mut g = [0.0; N];
            for (gc, l) in g.iter_mut().zip(linear) {
                *gc = -l;
            }
            add_columns(&mut g, shaping, s0);
            add_columns(&mut g, state, x);
            add_columns(&mut g, input, u_prev);
            g
        }

        /// acc += Σ_k columns_k·v_k.
        fn add_columns<const N: usize, const K: usize>(acc: &mut [f64; N], columns: &[[f64; N]; K], v: &[f64; K]) {
            for (column, vk) in columns.iter().zip(v) {
                for (a, c) in acc.iter_mut().zip(column) {
                    *a += c * vk;
                }
            }
        }
    }
}

fn qp_step(rt: &TokenStream) -> TokenStream {
    quote! {
        /// One kernel's constrained step. `g` is the QP's linear term (min ½ΔUᵀHΔU + gᵀΔU),
        /// `axes` the inputs of the kernel (variables are ordered by move, then axis),
        /// `bounds[a]` = (Δu_min, Δu_max, u_min, u_max) of axis `a` of the kernel, and the
        /// first `N` rows bound Δu when `du_rows`, the rest bound u. The unconstrained optimum
        /// is taken when it meets every bound; otherwise the dual active-set solver runs. When
        /// it stops without an optimum (iteration cap, infeasible bounds) the first move of its
        /// current iterate, which meets the constraints taken so far, is clipped to the
        /// first-move bounds and applied (the unconstrained first move only if that iterate
        /// were not finite; the solver reports a breakdown as 0, i.e. hold u(k−1)).
        fn qp_step<const N: usize, const M: usize, const A: usize>(
            data: &#rt::qp::QpData<'_, N, M>,
            g: &[f64; N],
            u_prev: &[f64; A],
            bounds: &[[f64; 4]; A],
            du_rows: bool,
            max_iterations: usize,
            ws: &mut #rt::qp::QpWorkspace<N, M>,
        ) -> ([f64; A], #rt::SolveStatus) {
            let mut moves = [0.0; N];
            #rt::qp::unconstrained(data.j, g, &mut moves);
            let mut first = [0.0; A];
            for (f, m) in first.iter_mut().zip(&moves) {
                *f = *m;
            }
            // u along the horizon, axis by axis: the bounds hold when no move leaves them.
            // (`get` with a wrapping axis counter: no index can fail, even for odd sizes.)
            let mut u = *u_prev;
            let mut admissible = true;
            let mut axis = 0;
            for du in &moves {
                if let (Some(ua), Some(b)) = (u.get_mut(axis), bounds.get(axis)) {
                    *ua += du;
                    admissible &= *du >= b[0] && *du <= b[1] && *ua >= b[2] && *ua <= b[3];
                }
                axis = if axis + 1 >= A { 0 } else { axis + 1 };
            }
            if admissible {
                return (first, #rt::SolveStatus::Unconstrained);
            }
            let mut lower = [0.0; M];
            let mut upper = [0.0; M];
            let mut axis = 0;
            for (i, (lo, hi)) in lower.iter_mut().zip(upper.iter_mut()).enumerate() {
                if let (Some(b), Some(up)) = (bounds.get(axis), u_prev.get(axis)) {
                    if du_rows && i < N {
                        *lo = b[0];
                        *hi = b[1];
                    } else {
                        *lo = b[2] - up;
                        *hi = b[3] - up;
                    }
                }
                axis = if axis + 1 >= A { 0 } else { axis + 1 };
            }
            let mut x = [0.0; N];
            // The unconstrained minimum is already in `moves`: the solver starts from it.
            let outcome = #rt::qp::solve_from(data, g, &moves, &lower, &upper, max_iterations, ws, &mut x);
            let status = match outcome.status {
                #rt::qp::QpStatus::Optimal => {
                    for (f, m) in first.iter_mut().zip(&x) {
                        *f = *m;
                    }
                    return (
                        first,
                        #rt::SolveStatus::Optimal { active: outcome.active, iterations: outcome.iterations },
                    );
                }
                #rt::qp::QpStatus::IterationLimit => #rt::SolveStatus::IterationLimit,
                #rt::qp::QpStatus::Infeasible => #rt::SolveStatus::Infeasible,
            };
            // The iterate, not the unconstrained move: the latter can point away from the
            // constrained optimum, the iterate has already moved towards it.
            if x.iter().all(|v| v.is_finite()) {
                for (f, m) in first.iter_mut().zip(&x) {
                    *f = *m;
                }
            }
            for ((f, up), b) in first.iter_mut().zip(u_prev).zip(bounds) {
                *f = #rt::qp::clip_first_move(*f, *up, b[0], b[1], b[2], b[3]);
            }
            (first, status)
        }
    }
}

fn merge(rt: &TokenStream) -> TokenStream {
    quote! {
        /// The status of a subsystem from its kernels' statuses: a fallback anywhere wins,
        /// active constraints and iterations add up.
        fn merge(a: #rt::SolveStatus, b: #rt::SolveStatus) -> #rt::SolveStatus {
            use #rt::SolveStatus as S;
            match (a, b) {
                (S::InvalidInput, _) | (_, S::InvalidInput) => S::InvalidInput,
                (S::Infeasible, _) | (_, S::Infeasible) => S::Infeasible,
                (S::IterationLimit, _) | (_, S::IterationLimit) => S::IterationLimit,
                (S::Optimal { active: a1, iterations: i1 }, S::Optimal { active: a2, iterations: i2 }) => S::Optimal {
                    active: a1.saturating_add(a2),
                    iterations: i1.saturating_add(i2),
                },
                (S::Optimal { .. }, _) => a,
                (_, S::Optimal { .. }) => b,
                _ => a,
            }
        }
    }
}
