//! One subsystem's `MpcLaw`: its constants, its struct and its `solve`.
//!
//! Two shapes ([`LawShape`]): unconstrained (a closed-form first move per axis,
//! [`quadctl_runtime::first_move`]) or constrained (per axis the QP's linear term, then the
//! runtime's dual active-set step, [`quadctl_runtime::law`]), either in the spec's precision.

use nalgebra::DMatrix;
use proc_macro2::{Ident, Literal, TokenStream};
use quote::{format_ident, quote};

use quadctl_spec::Precision;

use super::literal::{columns_in, f64_tokens, float_tokens, float_type, rows_in, vector_in};
use crate::design::{structure::axis_states, Kernel, LawShape, QpGains, SubsystemDesign};

/// Axis names of the translational and the rotational subsystem.
const AXES: [[&str; 3]; 2] = [["x", "y", "z"], ["roll", "pitch", "yaw"]];

fn usize_lit(n: usize) -> Literal {
    Literal::usize_unsuffixed(n)
}

/// Names shared by a subsystem's items.
struct Names {
    /// `TRANSLATION`.
    upper: String,
    /// `T`, the prefix of private constants.
    prefix: String,
    /// `TranslationMpc`.
    ty: Ident,
    /// `Translation`.
    title: String,
}

impl Names {
    fn new(name: &str) -> Self {
        let mut title: String = name.chars().take(1).flat_map(char::to_uppercase).collect();
        title.extend(name.chars().skip(1));
        Names {
            upper: name.to_uppercase(),
            prefix: name.chars().take(1).flat_map(char::to_uppercase).collect(),
            ty: format_ident!("{}Mpc", title),
            title,
        }
    }
    fn public(&self, what: &str) -> Ident {
        format_ident!("{}_{}", self.upper, what)
    }
    fn kernel(&self, k: usize, what: &str) -> Ident {
        format_ident!("{}{}_{}", self.prefix, k, what)
    }
    fn shared(&self, what: &str) -> Ident {
        format_ident!("{}_{}", self.prefix, what)
    }
}

/// `axis x` or `axes x, y, z` (`roll`, `pitch`, `yaw` for the rotation).
fn axes_text(subsystem: &str, axes: &[usize]) -> String {
    let names = if subsystem == "rotation" {
        AXES[1]
    } else {
        AXES[0]
    };
    let list: Vec<&str> = axes
        .iter()
        .map(|&a| names.get(a).copied().unwrap_or("?"))
        .collect();
    let noun = if list.len() == 1 { "axis" } else { "axes" };
    format!("{noun} {}", list.join(", "))
}

/// The subsystem's items; its `solve` calls the runtime's [`quadctl_runtime::first_move`] or
/// [`quadctl_runtime::law`] steps, in the spec's precision.
pub fn law(s: &SubsystemDesign, rt: &TokenStream, precision: Precision) -> TokenStream {
    let names = Names::new(s.name());
    let mut items = public_consts(s, &names, precision);
    let shape = s.shape();
    let fty = float_type(precision);
    let body = match shape {
        LawShape::Unconstrained => {
            for (k, kernel) in s.kernels.iter().enumerate() {
                items.extend(axis_kernel_consts(s, &names, k, kernel, rt, precision));
            }
            items.extend(law_struct(s, &names, rt, shape, &fty));
            axis_solve(s, &names, rt)
        }
        LawShape::Constrained => {
            items.extend(qp_shared(s, &names, precision));
            for (k, kernel) in s.kernels.iter().enumerate() {
                if let Some(qp) = &kernel.qp {
                    items.extend(qp_kernel_consts(s, &names, k, kernel, qp, rt, precision));
                }
            }
            items.extend(law_struct(s, &names, rt, shape, &fty));
            let (gradients, step) = axis_qp_solve(s, &names, rt);
            items.extend(qp_methods(s, &names, rt, gradients, step, &fty));
            quote! {
                let g = Self::qp_gradients(x, u_prev, preview);
                self.solve_qp(&g, u_prev)
            }
        }
    };
    let ty = &names.ty;
    let hp = names.public("HP");
    let reset = match shape {
        LawShape::Constrained => quote! {
            #rt::law::reset_workspaces(&mut self.workspaces);
            self.qp_ran = [false; 3];
        },
        LawShape::Unconstrained => quote! {},
    };
    items.extend(quote! {
        impl #rt::MpcLaw<#fty> for #ty {
            fn horizon(&self) -> usize {
                #hp
            }
            fn solve(&mut self, x: &[#fty; 6], u_prev: &[#fty; 3], preview: #rt::Preview<'_, #fty>) -> ([#fty; 3], #rt::SolveStatus) {
                #body
            }
            fn reset(&mut self) {
                #reset
            }
        }
    });
    items
}

fn public_consts(s: &SubsystemDesign, n: &Names, precision: Precision) -> TokenStream {
    let mpc = &s.problem.mpc;
    let (hp, hu, hw) = (usize_lit(mpc.hp), usize_lit(mpc.hu), usize_lit(mpc.hw));
    let (hp_i, hu_i, hw_i) = (n.public("HP"), n.public("HU"), n.public("HW"));
    let (cond_i, bytes_i, constrained_i) = (
        n.public("COND_H"),
        n.public("CONST_BYTES"),
        n.public("CONSTRAINED"),
    );
    let cond = f64_tokens(s.cond_h);
    let bytes = usize_lit(s.const_bytes_in(precision));
    let constrained = s.shape() == LawShape::Constrained;
    let title = &n.title;
    let doc_hp = format!(" {title} MPC prediction horizon H_p (samples).");
    let doc_hu = format!(" {title} MPC control horizon H_u (moves).");
    let doc_hw = format!(" {title} MPC window start H_w (first penalised sample).");
    let doc_cond = format!(
        " cond₂ of the {} MPC Hessian H = Θ_zᵀQΘ_z + R ({}).",
        s.name(),
        s.structure.describe()
    );
    let doc_bytes = format!(" Bytes of constant data of the {} MPC.", s.name());
    let doc_con = format!(
        " Whether the {} MPC solves a bounded QP at run time.",
        s.name()
    );
    quote! {
        #[doc = #doc_hp]
        pub const #hp_i: usize = #hp;
        #[doc = #doc_hu]
        pub const #hu_i: usize = #hu;
        #[doc = #doc_hw]
        pub const #hw_i: usize = #hw;
        #[doc = #doc_cond]
        pub const #cond_i: f64 = #cond;
        #[doc = #doc_bytes]
        pub const #bytes_i: usize = #bytes;
        #[doc = #doc_con]
        pub const #constrained_i: bool = #constrained;
    }
}

/// `[[v; 3], …]`: each value once per axis.
fn tripled(values: &[f64], precision: Precision) -> TokenStream {
    let items = values.iter().map(|v| vector_in(&[*v; 3], precision));
    quote!([#(#items),*])
}

/// Row `i` of a matrix as a vector of values.
fn row(m: &DMatrix<f64>, i: usize) -> Vec<f64> {
    (0..m.ncols()).map(|j| m[(i, j)]).collect()
}

fn axis_kernel_consts(
    s: &SubsystemDesign,
    n: &Names,
    k: usize,
    kernel: &Kernel,
    rt: &TokenStream,
    precision: Precision,
) -> TokenStream {
    let f = &kernel.first_move;
    let fty = float_type(precision);
    let np = usize_lit(f.preview.ncols());
    let (pv, sum, sh, st, inp) = (
        // Each gain once per axis, so that the table lines up with the preview's (x, y, z)
        // (see `quadctl_runtime::preview_sum`).
        tripled(&row(&f.preview, 0), precision),
        float_tokens(f.preview_sum[(0, 0)], precision),
        float_tokens(f.shaping[(0, 0)], precision),
        vector_in(&row(&f.state, 0), precision),
        float_tokens(f.input[(0, 0)], precision),
    );
    let (pv_i, gains_i) = (n.kernel(k, "PREVIEW"), n.kernel(k, "GAINS"));
    let who = format!(
        "{} kernel {k} ({})",
        s.name(),
        axes_text(s.name(), &kernel.axes)
    );
    let d0 = format!(
        " {who}: gain on s_p(k+i), i = H_w ..= H_p (first row of K = H⁻¹Θ_zᵀQ), once per axis."
    );
    let d1 =
        format!(" {who}: the folded first-move gains (preview, Σ preview, shaping, state, input).");
    quote! {
        #[doc = #d0]
        static #pv_i: [[#fty; 3]; #np] = #pv;
        #[doc = #d1]
        static #gains_i: #rt::first_move::AxisGains<'static, #fty> = #rt::first_move::AxisGains {
            preview: &#pv_i,
            preview_sum: #sum,
            shaping: #sh,
            state: #st,
            input: #inp,
        };
    }
}

/// QP constants shared by a subsystem's kernels: bounds, iteration cap.
fn qp_shared(s: &SubsystemDesign, n: &Names, precision: Precision) -> TokenStream {
    let (Some(b), Some(_)) = (&s.bounds, s.kernels.first().and_then(|k| k.qp.as_ref())) else {
        return quote! {};
    };
    let per_axis = (0..3).map(|a| {
        vector_in(
            &[b.du_min[a], b.du_max[a], b.u_min[a], b.u_max[a]],
            precision,
        )
    });
    let fty = float_type(precision);
    let (bounds_i, iter_i) = (n.shared("BOUNDS"), n.public("MAX_ITERATIONS"));
    let iters = usize_lit(b.max_iterations);
    let doc_bounds = format!(
        " {} bounds per axis: (Δu_min, Δu_max, u_min, u_max); ±∞ = none.",
        s.name()
    );
    let bound = crate::design::SOLVES * b.max_iterations.saturating_add(s.qp_variables());
    let doc_iter = format!(
        " Iteration cap of the {} MPC's active-set solver, a solve. A solve that reaches it \
         applies its iterate's first move clipped to the bounds and reports the iteration \
         limit in its status. With the restart's drop rounds (at most one per \
         variable) the {} solves of a step take at most {bound} active-set steps.",
        s.name(),
        crate::design::SOLVES,
    );
    quote! {
        #[doc = #doc_bounds]
        static #bounds_i: [[#fty; 4]; 3] = [#(#per_axis),*];
        #[doc = #doc_iter]
        pub const #iter_i: usize = #iters;
    }
}

fn qp_kernel_consts(
    s: &SubsystemDesign,
    n: &Names,
    k: usize,
    kernel: &Kernel,
    qp: &QpGains,
    rt: &TokenStream,
    precision: Precision,
) -> TokenStream {
    let l = &qp.linear;
    let fty = float_type(precision);
    let vars = usize_lit(qp.h.nrows());
    let np = usize_lit(l.preview.ncols());
    let (sl, stl, il) = (
        usize_lit(l.shaping.ncols()),
        usize_lit(l.state.ncols()),
        usize_lit(l.input.ncols()),
    );
    let (h_i, inv_i, start_i, pv_i, sum_i, sh_i, st_i, in_i, qp_i) = (
        n.kernel(k, "H"),
        n.kernel(k, "H_INV"),
        n.kernel(k, "START"),
        n.kernel(k, "LIN_PREVIEW"),
        n.kernel(k, "LIN_PREVIEW_SUM"),
        n.kernel(k, "LIN_SHAPING"),
        n.kernel(k, "LIN_STATE"),
        n.kernel(k, "LIN_INPUT"),
        n.kernel(k, "QP"),
    );
    let who = format!(
        "{} kernel {k} ({})",
        s.name(),
        axes_text(s.name(), &kernel.axes)
    );
    let (pv_ty, pv, pv_doc) = match &qp.preview_toeplitz {
        None => (
            quote!([[#fty; #vars]; #np]),
            columns_in(&l.preview, precision),
            format!(" {who}: columns of G = Θ_zᵀQ per sample s_p(k+i), i = H_w ..= H_p (the QP's linear term)."),
        ),
        Some(seq) => {
            let len = usize_lit(seq.len());
            (
                quote!([#fty; #len]),
                vector_in(seq, precision),
                format!(" {who}: G = Θ_zᵀQ per sample s_p(k+i), i = H_w ..= H_p (the QP's linear term), constant along its diagonals: the `::quadctl_runtime::law::Toeplitz` sequence: the entry of move j on s_p(k+H_w+c) is at index {} − c + j.", l.preview.ncols() - 1),
            )
        }
    };
    let (sum_ty, sum) = (
        quote!([#fty; #vars]),
        vector_in(l.preview_sum.column(0).iter(), precision),
    );
    let (h, inv, start, sl_start, sh, st, inp) = (
        rows_in(&qp.h, precision),
        rows_in(&qp.inverse, precision),
        vector_in(&qp.start, precision),
        usize_lit(qp.start.len()),
        columns_in(&l.shaping, precision),
        columns_in(&l.state, precision),
        columns_in(&l.input, precision),
    );
    let (inputs, du, u) = (usize_lit(qp.inputs), qp.kinds.du, qp.kinds.u);
    let order = match (du, u) {
        (true, true) => "Δu rows of every move, then u rows",
        (true, false) => "Δu rows of every move",
        _ => "u rows (u(k−1) + running sum of the moves)",
    };
    let docs = [
        format!(" {who}: H, row-major."),
        format!(" {who}: H⁻¹, row-major (the unconstrained minimum is −H⁻¹ times the linear term)."),
        format!(" {who}: the solver's start factor (the reduced Hessian with every move free, its Cholesky factor packed by rows, diagonal inverted)."),
        pv_doc,
        format!(" {who}: Σ_i of the G columns (a constant set-point)."),
        format!(" {who}: columns of the gain on s_p(k) from the reference shaping, Σ_i G_i·exp(−i·Ts/T_ref)."),
        format!(" {who}: columns of the gain on the state, G·Ψ_z minus the shaping gain on z."),
        format!(" {who}: columns of the gain on u(k−1), G·Υ_z."),
        format!(" {who}: the bounded-moves QP of the runtime's dual active-set solver ({order})."),
    ];
    let [dh, di, ds, d1, d2, d3, d4, d5, d6] = &docs;
    quote! {
        #[doc = #dh]
        static #h_i: [[#fty; #vars]; #vars] = #h;
        #[doc = #di]
        static #inv_i: [[#fty; #vars]; #vars] = #inv;
        #[doc = #ds]
        static #start_i: [#fty; #sl_start] = #start;
        #[doc = #d1]
        static #pv_i: #pv_ty = #pv;
        #[doc = #d2]
        static #sum_i: #sum_ty = #sum;
        #[doc = #d3]
        static #sh_i: [[#fty; #vars]; #sl] = #sh;
        #[doc = #d4]
        static #st_i: [[#fty; #vars]; #stl] = #st;
        #[doc = #d5]
        static #in_i: [[#fty; #vars]; #il] = #inp;
        #[doc = #d6]
        static #qp_i: #rt::qp::BoundedMoves<'static, #vars, #fty> = #rt::qp::BoundedMoves {
            h: &#h_i,
            inverse: &#inv_i,
            start: &#start_i,
            inputs: #inputs,
            du: #du,
            u: #u,
        };
    }
}

fn law_struct(
    s: &SubsystemDesign,
    n: &Names,
    rt: &TokenStream,
    shape: LawShape,
    fty: &TokenStream,
) -> TokenStream {
    let ty = &n.ty;
    let doc = format!(
        " The {} MPC law (H_p {}, H_u {}; {}; {}).",
        s.name(),
        s.problem.mpc.hp,
        s.problem.mpc.hu,
        s.structure.describe(),
        match shape {
            LawShape::Constrained => "bounded: dual active-set QP",
            LawShape::Unconstrained => "unconstrained: closed-form first move",
        }
    );
    let (fields, init, active_set) = match shape {
        LawShape::Constrained => {
            let vars_n = s.qp_variables();
            let vars = usize_lit(vars_n);
            let m = usize_lit(s.qp_rows());
            // The packed reduced factor's length.
            let packed = usize_lit(vars_n * (vars_n + 1) / 2);
            let count_n = crate::design::SOLVES;
            let count = usize_lit(count_n);
            (
                quote! {
                    /// Solver workspace (and warm-start active set) per QP.
                    workspaces: [#rt::qp::QpWorkspace<#vars, #m, #packed, #fty>; #count],
                    /// Per QP: the last solve ran the solver (its workspace holds that active set).
                    qp_ran: [bool; #count],
                    /// The scratch of a solve, shared by the QPs (solved one after the other).
                    scratch: #rt::qp::QpScratch<#vars, #m, #fty>,
                },
                {
                    let each = (0..count_n).map(|_| quote!(#rt::qp::QpWorkspace::new()));
                    quote! { workspaces: [#(#each),*], qp_ran: [false; #count], scratch: #rt::qp::QpScratch::new() }
                },
                active_set(s, n, rt),
            )
        }
        LawShape::Unconstrained => (
            quote! {
                /// The unconstrained law keeps no state.
                _stateless: (),
            },
            quote! { _stateless: () },
            quote! {},
        ),
    };
    quote! {
        #[doc = #doc]
        #[derive(Debug, Clone)]
        pub struct #ty {
            #fields
        }

        impl #ty {
            /// The law at rest (no warm-start data).
            pub const fn new() -> Self {
                #ty { #init }
            }
        }

        impl Default for #ty {
            fn default() -> Self {
                Self::new()
            }
        }

        #active_set
    }
}

/// The bounded law's `active_set` view (nothing for an unconstrained law).
fn active_set(s: &SubsystemDesign, n: &Names, rt: &TokenStream) -> TokenStream {
    let (Some(_), Some(qp)) = (&s.bounds, s.kernels.first().and_then(|k| k.qp.as_ref())) else {
        return quote! {};
    };
    let ty = &n.ty;
    let hu = s.problem.mpc.hu;
    // Rows of one QP: a block of Δu rows, then a block of u rows (either may be absent), each
    // block one row per move.
    let per_block = hu;
    let blocks: Vec<&str> = [(qp.kinds.du, "Δu"), (qp.kinds.u, "u")]
        .iter()
        .filter(|(held, _)| *held)
        .map(|(_, what)| *what)
        .collect();
    let layout = blocks.iter().enumerate().map(|(b, what)| {
        let (lo, hi) = (b * per_block, (b + 1) * per_block);
        let offset = if b == 0 {
            "row".to_string()
        } else {
            format!("row − {lo}")
        };
        let last = if b + 1 == blocks.len() { "." } else { ";" };
        format!(" - rows {lo}..{hi}: {what}(k+j|k) of the axis, j = {offset}{last}")
    });
    let whose = "the axis's QP";
    let doc: Vec<String> = [
        " The constraints the last `solve` held with equality, as `(axis, row, side)`: `axis`"
            .to_string(),
        " 0, 1, 2; `side` `Lower` for the min bound (Δu_min or u_min), `Upper` for the"
            .to_string(),
        format!(" max bound; `row` indexes the rows of {whose}:"),
    ]
    .into_iter()
    .chain(layout)
    .chain(
        [
            "",
            " Each axis has its own QP: by axis, then in the order the solver added the rows.",
            " Empty when the last solve took the unconstrained optimum (it met every bound) or",
            " rejected its inputs (`InvalidInput`), and after `reset`. After `IterationLimit` or",
            " `Infeasible` it is the solver's last iterate's set, not an optimal one. No allocation.",
        ]
        .into_iter()
        .map(String::from),
    )
    .collect();
    let body = quote! {
        self.workspaces
            .iter()
            .zip(self.qp_ran)
            .enumerate()
            .filter(|(_, (_, ran))| *ran)
            .flat_map(|(axis, (ws, _))| ws.active().map(move |(row, side)| (axis, row, side)))
    };
    quote! {
        impl #ty {
            #(#[doc = #doc])*
            pub fn active_set(&self) -> impl Iterator<Item = (usize, usize, #rt::qp::Side)> + '_ {
                #body
            }
        }
    }
}

fn lit_index(i: usize) -> Literal {
    usize_lit(i)
}

fn axis_solve(s: &SubsystemDesign, n: &Names, rt: &TokenStream) -> TokenStream {
    let hw = n.public("HW");
    let axis_kernel = &s.structure.axis_kernel;
    let calls = (0..s.kernels.len()).map(|k| {
        let gains = n.kernel(k, "GAINS");
        let axes = axis_kernel
            .iter()
            .enumerate()
            .filter(|(_, &kk)| kk == k)
            .map(|(a, _)| lit_index(a));
        quote! {
            #rt::first_move::axis_moves(&#gains, &[#(#axes),*], #hw, x, u_prev, preview, &mut du);
        }
    });
    quote! {
        let mut du = [0.0; 3];
        #(#calls)*
        #rt::first_move::finished(du)
    }
}

/// The per-axis bounded law: its QPs' linear terms, and the steps on them.
fn axis_qp_solve(s: &SubsystemDesign, n: &Names, rt: &TokenStream) -> (TokenStream, TokenStream) {
    let hw = n.public("HW");
    let axis_kernel = &s.structure.axis_kernel;
    let (bounds, iters) = (n.shared("BOUNDS"), n.public("MAX_ITERATIONS"));
    let vars = usize_lit(s.qp_variables());
    let mut out = TokenStream::new();
    for (k, kernel) in s.kernels.iter().enumerate() {
        let (pv, sum) = (n.kernel(k, "LIN_PREVIEW"), n.kernel(k, "LIN_PREVIEW_SUM"));
        let l = format_ident!("l{}", k);
        let gain = match kernel
            .qp
            .as_ref()
            .filter(|qp| qp.preview_toeplitz.is_some())
        {
            Some(qp) => {
                let columns = usize_lit(qp.linear.preview.ncols());
                quote!(&#rt::law::Toeplitz::new(&#pv, #columns))
            }
            None => quote!(&#pv),
        };
        out.extend(quote! {
            let mut #l = [[0.0; #vars]; 3];
            #rt::law::axis_linear(#gain, &#sum, #hw, preview, z, &mut #l);
        });
    }
    let mut grads = Vec::new();
    let mut steps = Vec::new();
    for (a, &k) in axis_kernel.iter().enumerate() {
        let (sh, st, inp, qp) = (
            n.kernel(k, "LIN_SHAPING"),
            n.kernel(k, "LIN_STATE"),
            n.kernel(k, "LIN_INPUT"),
            n.kernel(k, "QP"),
        );
        let (l, g, d, st_a) = (
            format_ident!("l{}", k),
            format_ident!("g{}", a),
            format_ident!("d{}", a),
            format_ident!("status{}", a),
        );
        let ai = lit_index(a);
        let xs = axis_states(6, 3, a).into_iter().map(lit_index);
        grads.push(quote! {
            #rt::law::gradient(&#l[#ai], &#sh, &#st, &#inp, &[s0[#ai]], &[#(x[#xs]),*], &[u_prev[#ai]], &mut g[#ai]);
        });
        steps.push(quote! {
            let (#d, #st_a) = #rt::law::qp_step(&#qp, #g, u_prev[#ai], &#bounds[#ai], #iters, &mut self.workspaces[#ai], &mut self.scratch);
            self.qp_ran[#ai] = !matches!(#st_a, #rt::SolveStatus::Unconstrained);
        });
    }
    let gs: Vec<Ident> = (0..3usize).map(|a| format_ident!("g{}", a)).collect();
    out.extend(quote! {
        let mut g = [[0.0; #vars]; 3];
        #(#grads)*
        g
    });
    let step = quote! {
        let [g0, g1, g2] = g;
        // Nothing is solved (and no warm start is touched) unless every input was finite.
        if !(#(#rt::law::all_finite(#gs))&&*) {
            self.qp_ran = [false; 3];
            return ([0.0; 3], #rt::SolveStatus::InvalidInput);
        }
        #(#steps)*
        ([d0, d1, d2], #rt::law::merge(#rt::law::merge(status0, status1), status2))
    };
    (out, step)
}

/// The bounded law's `qp_gradients` and `solve_qp`, which its `solve` runs in turn (public so
/// that the QP alone can be timed and checked on recorded linear terms).
fn qp_methods(
    s: &SubsystemDesign,
    n: &Names,
    rt: &TokenStream,
    gradients: TokenStream,
    step: TokenStream,
    fty: &TokenStream,
) -> TokenStream {
    let ty = &n.ty;
    let vars = usize_lit(s.qp_variables());
    quote! {
        impl #ty {
            /// The linear term g of each axis's QP `solve` hands the solver, for the same
            /// inputs as `solve`.
            #[inline]
            pub fn qp_gradients(x: &[#fty; 6], u_prev: &[#fty; 3], preview: #rt::Preview<'_, #fty>) -> [[#fty; #vars]; 3] {
                let z = [x[0], x[1], x[2]];
                let s0 = preview.at(0, z);
                #gradients
            }

            /// The bounded step on given linear terms (from [`Self::qp_gradients`]): the second
            /// half of `solve`, warm-started from the last solve.
            #[inline]
            pub fn solve_qp(&mut self, g: &[[#fty; #vars]; 3], u_prev: &[#fty; 3]) -> ([#fty; 3], #rt::SolveStatus) {
                #step
            }
        }
    }
}
