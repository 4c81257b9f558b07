//! Declaring a new subsystem model and getting its verified controller.
//!
//! The excitation loop (33) assumes the field voltage follows the command at once. A real
//! exciter lags: `T_A v' = −v + K_A u`. Declaring that lag adds one step to the chain
//! (r = 2) — and nothing else has to be written by hand: the macro derives the virtual
//! controls, their partial derivatives, the weighting and the storage function.
//!
//! ```sh
//! cargo run --release --example declare_a_model
//! ```

use pgdsl::{Design, Subsystem, backstepping, interconnect, verify};

backstepping! {
    /// A generator with a first-order exciter: the excitation loop (33) with the field-side
    /// input `v` (in the coordinates of (14)–(17)) driven through the exciter lag `T_A`.
    pub system ExciterLag {
        params {
            /// Inertia constant H (s).
            h,
            /// Damping D (p.u.).
            damping,
            /// Synchronous speed ω0 (rad/s).
            omega0,
            /// Transient open-circuit time constant T'd0 (s).
            t_d0,
            /// Exciter time constant T_A (s).
            t_a,
            /// Exciter gain K_A.
            k_a,
        }
        z = [delta, omega];
        chain = [p_e, v];
        input u;
        disturbance d;
        interconnection gamma;

        d/dt delta = omega;
        d/dt omega = -damping / (2 * h) * omega - omega0 / (2 * h) * p_e + d;
        d/dt p_e = -p_e / t_d0 + v / t_d0 + gamma;
        /// The exciter lag.
        d/dt v = -v / t_a + k_a / t_a * u;

        |gamma| <= sum_j(gamma1[j] * |sin(delta[j])| + gamma2[j] * |omega[j]|);

        output y = omega / (2 * pi);
    }
}

fn main() -> Result<(), pgdsl::DesignError> {
    // Two machines of Table 1 with a fast static exciter (T_A = 0.05 s, K_A = 50), the
    // bound constants (93) and the design constants of Section 5.1 (one more c for the lag).
    let design = Design {
        q: Design::scaled_identity(2, 0.8),
        epsilon: 14.0,
        rho: 0.1,
        tau: 0.5,
        l: 2.0,
        c: vec![0.1, 0.1],
    };
    let machine = |h, damping, t_d0| ExciterLagParams {
        h,
        damping,
        omega0: 314.159,
        t_d0,
        t_a: 0.05,
        k_a: 50.0,
    };
    let designed = interconnect::<ExciterLag>(&[
        (
            machine(4.0, 5.0, 6.9),
            design.clone(),
            ExciterLagBounds {
                gamma1: vec![0.7817; 2],
                gamma2: vec![1.4; 2],
            },
        ),
        (
            machine(5.1, 3.0, 7.96),
            design,
            ExciterLagBounds {
                gamma1: vec![0.9662; 2],
                gamma2: vec![1.5; 2],
            },
        ),
    ])?;

    println!(
        "{} operations in the generated code; its control law:\n",
        ExciterLag::OPS
    );
    let source = ExciterLag::SOURCE;
    let start = source
        .find("    pub fn control(")
        .expect("the control law is emitted");
    let end = start + source[start..].find("\n    }\n").expect("it ends") + 6;
    println!("{}", &source[start..end]);

    // Check the promises at random states: the emitted gradients are the derivatives of the
    // virtual controls, and the dissipation inequalities hold against the worst admissible
    // interconnections and disturbances.
    let subs: Vec<&dyn Subsystem> = designed.controllers.iter().map(|c| c as &dyn Subsystem).collect();
    let mut seed = 0x2545_f491_4f6c_dd1d_u64;
    let mut random = move |scale: f64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        scale * ((seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0)
    };
    let (mut worst_gradient, mut worst_slack) = (0.0_f64, f64::INFINITY);
    for _ in 0..1000 {
        let x: Vec<Vec<f64>> = (0..2).map(|_| (0..4).map(|_| random(2.0)).collect()).collect();
        for (c, xi) in designed.controllers.iter().zip(&x) {
            for g in verify::gradient_errors(c, xi, 1e-4) {
                worst_gradient = worst_gradient.max(g.error);
            }
        }
        let ex = verify::worst_case(&subs, &designed.plans, &x);
        let r = verify::dissipation(&subs, &designed.plans, &designed.solution, &x, &ex);
        assert!(r.holds(1e-10), "dissipation fails at {x:?}");
        worst_slack = worst_slack.min(r.total_slack / r.scale);
    }
    println!(
        "1000 random states: worst gradient error {worst_gradient:.1e}, smallest relative slack {worst_slack:.1e}"
    );
    println!(
        "μ = {:.4} (L2), {:.4}/(2π) in the paper's convention",
        designed.solution.mu.l2,
        designed.solution.mu.paper * 2.0 * std::f64::consts::PI
    );
    Ok(())
}
