//! Which functions a model gets: name, documentation, arguments and return
//! type of each, from the [`Shape`] alone, so that the expansion and the
//! fallback share them. [`roots`] gives a function its symbolic expressions.

use proc_macro2::{Ident, Span};
use quote::format_ident;

use super::cite::{Quantity, cite};
use super::shape::Shape;
use crate::lower::Ir;
use crate::sym::Id;
use crate::synth::Synthesis;

/// What an emitted function computes.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Kind {
    AMatrix,
    BVector,
    ChainGains,
    OutputRow,
    /// ξ_m*, m = 1..r.
    XiStar(usize),
    /// ∂ξ_m*/∂x_m.
    GradXiStar(usize),
    Control,
    Storage,
    StorageGradient,
    Dissipation,
    Dynamics,
    /// φ^(k).
    Phi(u8),
    /// The parameter-only coefficients of the laws (`crate::partial`).
    Coefficients,
}

/// Which form of a law a function is.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Variant {
    /// Not a law of the state: the plant's structure, the coefficients.
    Plain,
    /// The law as the recursion derives it (`<name>_readable`).
    Readable,
    /// The law split by `crate::partial`: the state part, reading the
    /// coefficients (the name the runtime calls).
    StatePart,
}

/// How a function receives its data.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Receiver {
    /// `&self, x: &[f64; N]`
    State,
    /// `&self, x, u, interconnections, d` — the model's right-hand side.
    Dynamics,
    /// `&self, x, d, interconnection`
    Dissipation,
    /// `&self, v0: f64`
    Weighting,
    /// `params: &Params` (an associated function)
    Params,
    /// `params: &Params, gains: &Gains, <weighting constants>`: what `new`
    /// has before the controller exists.
    Design,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Ret {
    Scalar,
    /// `[f64; len]`
    Array(usize),
    /// `[[f64; k]; k]`
    Matrix(usize),
    /// The model's coefficient struct.
    Coefficients,
}

pub struct Signature {
    pub kind: Kind,
    pub variant: Variant,
    pub name: Ident,
    pub docs: Vec<String>,
    pub receiver: Receiver,
    pub ret: Ret,
    /// The DSL tokens the function implements: type errors in it point there.
    pub span: Span,
}

/// The functions of a model with this shape, in emission order: the
/// plant's structure, the coefficient evaluation, then each law as the
/// state part (the name the runtime calls) followed by its readable form.
pub fn signatures(shape: &Shape) -> Vec<Signature> {
    let mut v = plant_functions(shape);
    v.push(coefficients(shape));
    for law in laws(shape) {
        let readable = Signature {
            kind: law.kind,
            variant: Variant::Readable,
            name: format_ident!("{}_readable", law.name),
            docs: readable_docs(&law),
            receiver: law.receiver,
            ret: law.ret,
            span: law.span,
        };
        let mut state = law;
        state.variant = Variant::StatePart;
        state.docs.extend(state_part_docs(shape, &state));
        v.push(state);
        v.push(readable);
    }
    v
}

/// `evaluate_coefficients`, called by `new`.
fn coefficients(shape: &Shape) -> Signature {
    Signature {
        kind: Kind::Coefficients,
        variant: Variant::Plain,
        name: format_ident!("evaluate_coefficients"),
        docs: vec![
            format!(
                "The parameter-only coefficients of the laws, [`{}Coefficients`]: every",
                shape.name
            ),
            "subexpression of the readable forms that depends on parameters and design values".into(),
            "only, gathered per monomial; evaluated once, by [`Self::new`].".into(),
        ],
        receiver: Receiver::Design,
        ret: Ret::Coefficients,
        span: shape.name.span(),
    }
}

fn state_part_docs(shape: &Shape, sig: &Signature) -> Vec<String> {
    vec![
        String::new(),
        format!(
            "Evaluated with the coefficients of [`{}Coefficients`], computed once by [`Self::new`];",
            shape.name
        ),
        format!(
            "[`Self::{}_readable`] is the same law as the recursion writes it.",
            sig.name
        ),
    ]
}

fn readable_docs(law: &Signature) -> Vec<String> {
    let mut docs = law.docs.clone();
    docs.extend([
        String::new(),
        format!(
            "The readable form of [`Self::{}`]: every parameter-only subexpression is",
            law.name
        ),
        "recomputed on each call. The reference the partially evaluated form is tested against.".into(),
    ]);
    docs
}

/// The laws of the state, each emitted twice (see [`Variant`]).
fn laws(shape: &Shape) -> Vec<Signature> {
    let (kappa, r, n) = (shape.kappa(), shape.r(), shape.n());
    let mut v = Vec::new();
    for m in 1..=r {
        v.push(Signature {
            variant: Variant::Plain,
            kind: Kind::XiStar(m),
            name: format_ident!("xi_star_{}", m),
            docs: virtual_control_docs(shape, m),
            receiver: Receiver::State,
            ret: Ret::Scalar,
            span: shape.chain[m - 1].span(),
        });
        v.push(Signature {
            variant: Variant::Plain,
            kind: Kind::GradXiStar(m),
            name: format_ident!("grad_xi_star_{}", m),
            docs: gradient_docs(shape, m),
            receiver: Receiver::State,
            ret: Ret::Array(kappa + m - 1),
            span: shape.chain[m - 1].span(),
        });
    }
    v.push(Signature {
        variant: Variant::Plain,
        kind: Kind::Control,
        name: format_ident!("control"),
        docs: control_docs(shape),
        receiver: Receiver::State,
        ret: Ret::Scalar,
        span: shape.input.span(),
    });
    v.extend(certificate_functions(shape, n));
    v.push(Signature {
        variant: Variant::Plain,
        kind: Kind::Dynamics,
        name: format_ident!("dynamics"),
        docs: dynamics_docs(shape),
        receiver: Receiver::Dynamics,
        ret: Ret::Array(n),
        span: shape.name.span(),
    });
    for &k in &shape.phi_orders {
        v.push(phi_helper(shape, k));
    }
    v
}

/// `A`, `B`, the chain gains and `C`: the plant's structure, from its parameters.
fn plant_functions(shape: &Shape) -> Vec<Signature> {
    let (kappa, r) = (shape.kappa(), shape.r());
    let z_block = cite(shape.cite, Quantity::ZBlock);
    let span = shape.name.span();
    vec![
        Signature {
            variant: Variant::Plain,
            kind: Kind::AMatrix,
            name: format_ident!("a_matrix"),
            docs: vec![format!("`A` of the z-block `z' = A z + B [ξ₁ + Δ₀ + k₀ d]` ({z_block}).")],
            receiver: Receiver::Params,
            ret: Ret::Matrix(kappa),
            span,
        },
        Signature {
            variant: Variant::Plain,
            kind: Kind::BVector,
            name: format_ident!("b_vector"),
            docs: vec![format!("`B` of the z-block `z' = A z + B [ξ₁ + Δ₀ + k₀ d]` ({z_block}).")],
            receiver: Receiver::Params,
            ret: Ret::Array(kappa),
            span,
        },
        Signature {
            variant: Variant::Plain,
            kind: Kind::ChainGains,
            name: format_ident!("chain_gains"),
            docs: vec!["The chain gains `b_m` of `ξ_m' = f_m + b_m ξ_{m+1} + Δ_m + h_m d`, m = 1…r; the design needs them nonzero.".into()],
            receiver: Receiver::Params,
            ret: Ret::Array(r),
            span,
        },
        Signature {
            variant: Variant::Plain,
            kind: Kind::OutputRow,
            name: format_ident!("output_row"),
            docs: vec![format!(
                "`C` of the to-be-controlled output `y = C z` ({}).",
                cite(shape.cite, Quantity::Output)
            )],
            receiver: Receiver::Params,
            ret: Ret::Array(kappa),
            span,
        },
    ]
}

fn virtual_control_docs(shape: &Shape, m: usize) -> Vec<String> {
    let target = &shape.chain[m - 1];
    if m == 1 {
        let eq = cite(shape.cite, Quantity::FirstVirtualControl);
        return vec![
            format!("Virtual control ξ₁*, the reference for `{target}`, {eq}:"),
            String::new(),
            "`ξ₁* = −[ε s + φ'(V0) s (k₀²/(2τ) + ½ Σρ Σ_{Δ₀} g²)]`, `s = BᵀPz`, `V0 = zᵀPz`.".into(),
        ];
    }
    let eq = cite(shape.cite, Quantity::VirtualControl);
    vec![
        format!("Virtual control ξ_{m}*, the reference for `{target}`, {eq}:"),
        String::new(),
        format!(
            "`b_{p} ξ_{m}* = −c_{p} ξ̃_{p} − X_{p} − f_{p} + ϑ_{p} − ½ ξ̃_{p} Σρ Σ_ℓ κ²_{{{p},ℓ}} − ξ̃_{p} (κᵈ_{p})²/(2τ)`.",
            p = m - 1
        ),
    ]
}

fn gradient_docs(shape: &Shape, m: usize) -> Vec<String> {
    let wrt: Vec<String> = shape
        .states()
        .take(shape.kappa() + m - 1)
        .map(|s| format!("`{s}`"))
        .collect();
    vec![
        format!(
            "∂ξ_{m}*/∂x_{m}, the partial derivatives with respect to {} —",
            wrt.join(", ")
        ),
        format!(
            "what step {} needs for ϑ_{m} = (∂ξ_{m}*/∂x_{m})·F_{m} and the κ coefficients.",
            m + 1
        ),
    ]
}

fn control_docs(shape: &Shape) -> Vec<String> {
    let r = shape.r();
    vec![
        format!(
            "The control `{}`, {}: the last step of the recursion,",
            shape.input,
            cite(shape.cite, Quantity::Control)
        ),
        format!(
            "`b_{r} u = −c_{r} ξ̃_{r} − X_{r} − f_{r} + ϑ_{r} − ½ ξ̃_{r} Σρ Σ_ℓ κ²_{{{r},ℓ}} − ξ̃_{r} (κᵈ_{r})²/(2τ)`."
        ),
        String::new(),
        "Uses only this subsystem's state: the controller is decentralized.".into(),
    ]
}

/// The storage function, its gradient and the dissipation bound.
fn certificate_functions(shape: &Shape, n: usize) -> Vec<Signature> {
    let span = shape.name.span();
    vec![
        Signature {
            variant: Variant::Plain,
            kind: Kind::Storage,
            name: format_ident!("storage"),
            docs: vec![format!(
                "Storage function `W = φ(V0) + Σ_m ξ̃_m²`, {}.",
                cite(shape.cite, Quantity::Storage)
            )],
            receiver: Receiver::State,
            ret: Ret::Scalar,
            span,
        },
        Signature {
            variant: Variant::Plain,
            kind: Kind::StorageGradient,
            name: format_ident!("storage_gradient"),
            docs: vec!["∂W/∂x of [`Self::storage`].".into()],
            receiver: Receiver::State,
            ret: Ret::Array(n),
            span,
        },
        Signature {
            variant: Variant::Plain,
            kind: Kind::Dissipation,
            name: format_ident!("dissipation_bound"),
            docs: vec![
                format!(
                    "Right-hand side of the dissipation inequality, {}:",
                    cite(shape.cite, Quantity::Dissipation)
                ),
                String::new(),
                "`W' ≤ −φ'(V0) zᵀQz − 2 Σ_m c_m ξ̃_m² + n^d τ d² + I`,".into(),
                String::new(),
                "where `I = Σ_s n_s Σ_j ρ_j⁻¹ β_{s,j}(z_j)²` is the interconnection residue".into(),
                "(`pgdsl::verify` computes it from all subsystems' states).".into(),
            ],
            receiver: Receiver::Dissipation,
            ret: Ret::Scalar,
            span,
        },
    ]
}

fn dynamics_docs(shape: &Shape) -> Vec<String> {
    let mut docs = vec![
        "The declared model `x' = F(x) + b u + G Δ + E d`, with the interconnection terms and the disturbance as inputs:".into(),
        String::new(),
    ];
    for (i, name) in shape.states().enumerate() {
        let doc = shape.equation_docs.get(i).map_or("", String::as_str);
        docs.push(if doc.is_empty() {
            format!("- `{name}'`")
        } else {
            format!("- `{name}'`: {doc}")
        });
    }
    docs
}

fn phi_helper(shape: &Shape, k: u8) -> Signature {
    let slope = cite(shape.cite, Quantity::SinSlope);
    let varpi = cite(shape.cite, Quantity::Varpi);
    let (name, docs) = match k {
        0 => (
            format_ident!("phi"),
            vec![
                "The K∞ weighting `φ(V0) = l V0 + K λmax G(V0/λmax)`, `G(x) = ∫₀ˣ ϖ(√t) dt`:".into(),
                "`Cin(2√x)` by its series up to `x = π²/4`, then `G(π²/4) + ln(4x/π²)`.".into(),
            ],
        ),
        1 => (
            format_ident!("phi_d1"),
            vec![
                if varpi == slope {
                    format!("`φ'(V0) = l + K ϖ(η)`, `η = √(V0/λmax(P))` ({slope}):")
                } else {
                    format!("`φ'(V0) = l + K ϖ(η)`, `η = √(V0/λmax(P))`, {slope}, with ϖ of {varpi}:")
                },
                "`sin²η/η²` (by its series) up to η = π/2, then `1/η²`.".into(),
            ],
        ),
        k => (
            format_ident!("phi_d{}", k),
            vec![format!(
                "φ^({k})(V0), the derivative of φ^({}) the recursion needs (differentiated piecewise).",
                k - 1
            )],
        ),
    };
    Signature {
        variant: Variant::Plain,
        kind: Kind::Phi(k),
        name,
        docs,
        receiver: Receiver::Weighting,
        ret: Ret::Scalar,
        span: shape.name.span(),
    }
}

/// The expressions a function returns.
pub fn roots(kind: Kind, ir: &Ir, syn: &Synthesis) -> Vec<Id> {
    match kind {
        Kind::AMatrix => ir.a.iter().flatten().copied().collect(),
        Kind::BVector => ir.b.clone(),
        Kind::ChainGains => ir.gain.clone(),
        Kind::OutputRow => ir.output.clone(),
        Kind::XiStar(m) => vec![syn.steps[m - 1].xi_star],
        Kind::GradXiStar(m) => syn.steps[m - 1].grad.clone(),
        Kind::Control => vec![syn.control()],
        Kind::Storage => vec![syn.storage],
        Kind::StorageGradient => syn.storage_grad.clone(),
        Kind::Dissipation => vec![syn.dissipation],
        Kind::Dynamics => ir.rhs.clone(),
        Kind::Coefficients => Vec::new(),
        Kind::Phi(k) => {
            let (_, e) = syn
                .phi_helpers
                .iter()
                .find(|(o, _)| *o == k)
                .expect("a helper of the synthesis");
            vec![*e]
        }
    }
}
