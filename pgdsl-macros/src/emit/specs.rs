//! Which functions a model gets, with their documentation and symbolic roots.

use super::*;

impl Ctx<'_> {
    pub(super) fn specs(&self) -> Vec<FnSpec> {
        let ir = &*self.ir;
        let syn = self.syn;
        let (kappa, r) = (ir.kappa, ir.r);
        let states: Vec<String> = self
            .model
            .z
            .iter()
            .chain(&self.model.chain)
            .map(|s| s.to_string())
            .collect();
        let mut v = vec![
            FnSpec {
                name: format_ident!("a_matrix"),
                docs: vec!["`A` of the z-block `z' = A z + B [ξ₁ + Δ₀ + k₀ d]` (docs/theory.md §1).".into()],
                receiver: Receiver::Params,
                ret: Ret::Matrix(kappa),
                roots: ir.a.iter().flatten().copied().collect(),
            },
            FnSpec {
                name: format_ident!("b_vector"),
                docs: vec!["`B` of the z-block `z' = A z + B [ξ₁ + Δ₀ + k₀ d]` (docs/theory.md §1).".into()],
                receiver: Receiver::Params,
                ret: Ret::Array,
                roots: ir.b.clone(),
            },
            FnSpec {
                name: format_ident!("chain_gains"),
                docs: vec!["The chain gains `b_m` of `ξ_m' = f_m + b_m ξ_{m+1} + Δ_m + h_m d`, m = 1…r; the design needs them nonzero.".into()],
                receiver: Receiver::Params,
                ret: Ret::Array,
                roots: ir.gain.clone(),
            },
            FnSpec {
                name: format_ident!("output_row"),
                docs: vec!["`C` of the to-be-controlled output `y = C z` (eq. (35)/(65)).".into()],
                receiver: Receiver::Params,
                ret: Ret::Array,
                roots: ir.output.clone(),
            },
        ];
        for m in 1..=r {
            let st = &syn.steps[m - 1];
            let target = &states[kappa + m - 1];
            let docs = if m == 1 {
                vec![
                    format!("Virtual control ξ₁*, the reference for `{target}`, eq. (42)/(72):"),
                    String::new(),
                    "`ξ₁* = −[ε s + φ'(V0) s (k₀²/(2τ) + ½ Σρ Σ_{Δ₀} g²)]`, `s = BᵀPz`, `V0 = zᵀPz`.".into(),
                ]
            } else {
                vec![
                    format!("Virtual control ξ_{m}*, the reference for `{target}`, eq. (49)/(79):"),
                    String::new(),
                    format!(
                        "`b_{p} ξ_{m}* = −c_{p} ξ̃_{p} − X_{p} − f_{p} + ϑ_{p} − ½ ξ̃_{p} Σρ Σ_ℓ κ²_{{{p},ℓ}} − ξ̃_{p} (κᵈ_{p})²/(2τ)`.",
                        p = m - 1
                    ),
                ]
            };
            v.push(FnSpec {
                name: format_ident!("xi_star_{}", m),
                docs,
                receiver: Receiver::State,
                ret: Ret::Scalar,
                roots: vec![st.xi_star],
            });
            let wrt: Vec<String> = states[..kappa + m - 1].iter().map(|s| format!("`{s}`")).collect();
            v.push(FnSpec {
                name: format_ident!("grad_xi_star_{}", m),
                docs: vec![
                    format!(
                        "∂ξ_{m}*/∂x_{m}, the partial derivatives with respect to {} —",
                        wrt.join(", ")
                    ),
                    format!(
                        "what step {} needs for ϑ_{m} = (∂ξ_{m}*/∂x_{m})·F_{m} and the κ coefficients.",
                        m + 1
                    ),
                ],
                receiver: Receiver::State,
                ret: Ret::Array,
                roots: st.grad.clone(),
            });
        }
        v.push(FnSpec {
            name: format_ident!("control"),
            docs: vec![
                format!("The control `{}`, eq. (49)/(84): the last step of the recursion,", self.model.input),
                format!("`b_{r} u = −c_{r} ξ̃_{r} − X_{r} − f_{r} + ϑ_{r} − ½ ξ̃_{r} Σρ Σ_ℓ κ²_{{{r},ℓ}} − ξ̃_{r} (κᵈ_{r})²/(2τ)`."),
                String::new(),
                "Uses only this subsystem's state: the controller is decentralized.".into(),
            ],
            receiver: Receiver::State,
            ret: Ret::Scalar,
            roots: vec![syn.control()],
        });
        v.push(FnSpec {
            name: format_ident!("storage"),
            docs: vec!["Storage function `W = φ(V0) + Σ_m ξ̃_m²`, eqs. (44), (51), (85).".into()],
            receiver: Receiver::State,
            ret: Ret::Scalar,
            roots: vec![syn.storage],
        });
        v.push(FnSpec {
            name: format_ident!("storage_gradient"),
            docs: vec!["∂W/∂x of [`Self::storage`].".into()],
            receiver: Receiver::State,
            ret: Ret::Array,
            roots: syn.storage_grad.clone(),
        });
        v.push(FnSpec {
            name: format_ident!("dissipation_bound"),
            docs: vec![
                "Right-hand side of the dissipation inequality (50)/(83):".into(),
                String::new(),
                "`W' ≤ −φ'(V0) zᵀQz − 2 Σ_m c_m ξ̃_m² + n^d τ d² + I`,".into(),
                String::new(),
                "where `I = Σ_s n_s Σ_j ρ_j⁻¹ β_{s,j}(z_j)²` is the interconnection residue".into(),
                "(`pgdsl::verify` computes it from all subsystems' states).".into(),
            ],
            receiver: Receiver::Dissipation,
            ret: Ret::Scalar,
            roots: vec![syn.dissipation],
        });
        let mut dyn_docs = vec![
            "The declared model `x' = F(x) + b u + G Δ + E d`, with the interconnection terms and the disturbance as inputs:".into(),
            String::new(),
        ];
        for (eq, name) in self.model.equations.iter().zip(&states) {
            let doc = doc_text(&eq.attrs);
            dyn_docs.push(if doc.is_empty() {
                format!("- `{name}'`")
            } else {
                format!("- `{name}'`: {doc}")
            });
        }
        v.push(FnSpec {
            name: format_ident!("dynamics"),
            docs: dyn_docs,
            receiver: Receiver::Dynamics,
            ret: Ret::Array,
            roots: ir.rhs.clone(),
        });
        for &(ord, e) in &syn.phi_helpers {
            let (name, docs) = match ord {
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
                        "`φ'(V0) = l + K ϖ(η)`, `η = √(V0/λmax(P))`, eq. (90), with ϖ of (87):".into(),
                        "`sin²η/η²` (by its series below η = 1), then `1/η²` beyond π/2.".into(),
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
            v.push(FnSpec {
                name,
                docs,
                receiver: Receiver::Weighting,
                ret: Ret::Scalar,
                roots: vec![e],
            });
        }
        v
    }
}
