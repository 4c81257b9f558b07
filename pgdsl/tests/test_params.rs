//! Parameter constraints declared in the DSL (issue 12, item 8):
//! `params { h > 0, damping >= 0 }` is checked by the generated `plan`, with
//! a typed error that names the parameter and its value.

use pgdsl::{Design, DesignError, backstepping};

backstepping! {
    pub system Constrained {
        params {
            /// Inertia constant H (s).
            h > 0,
            damping >= 0,
            omega0 > 0,
            t_d0 > 0,
            k != 1,
            s <= -0.5,
        }
        z = [delta, omega];
        chain = [p_e];
        input v_f;
        interconnection gamma;
        d/dt delta = omega;
        d/dt omega = -damping / (2 * h) * omega - omega0 / (2 * h) * p_e;
        d/dt p_e = -p_e / t_d0 + (k + s) * omega + v_f / t_d0 + gamma;
        |gamma| <= sum_j(gamma1[j] * |sin(delta[j])| + gamma2[j] * |omega[j]|);
        output y = omega;
    }
}

fn good() -> ConstrainedParams {
    ConstrainedParams {
        h: 4.0,
        damping: 0.0,
        omega0: 314.159,
        t_d0: 6.9,
        k: 2.0,
        s: -0.5,
    }
}

fn plan(params: &ConstrainedParams) -> Result<pgdsl::Plan, DesignError> {
    let design = Design {
        q: Design::scaled_identity(2, 0.8),
        epsilon: 14.0,
        rho: 0.1,
        tau: 0.5,
        l: 2.0,
        c: vec![0.1],
    };
    let bounds = ConstrainedBounds {
        gamma1: vec![0.1],
        gamma2: vec![0.1],
    };
    Constrained::plan(params, &design, &bounds)
}

#[test]
fn parameters_within_their_constraints_plan() {
    assert!(plan(&good()).is_ok());
}

#[test]
fn a_violated_constraint_names_the_parameter_and_its_value() {
    type Spoil = fn(&mut ConstrainedParams);
    let cases: [(Spoil, &str, &str); 7] = [
        (|p| p.h = -4.0, "h", "parameter `h` = -4 must satisfy `h > 0`"),
        (|p| p.h = 0.0, "h", "parameter `h` = 0 must satisfy `h > 0`"),
        (
            |p| p.h = f64::NAN,
            "h",
            "parameter `h` = NaN must satisfy `h > 0`",
        ),
        (
            |p| p.damping = -1e-300,
            "damping",
            "`damping` = -1e-300 must satisfy `damping >= 0`",
        ),
        (
            |p| p.t_d0 = -1e300,
            "t_d0",
            "`t_d0` = -1e300 must satisfy `t_d0 > 0`",
        ),
        (|p| p.k = 1.0, "k", "`k` = 1 must satisfy `k != 1`"),
        (|p| p.s = 0.25, "s", "`s` = 0.25 must satisfy `s <= -0.5`"),
    ];
    for (spoil, name, message) in cases {
        let mut params = good();
        spoil(&mut params);
        match plan(&params) {
            Err(e @ DesignError::ParamConstraint { param, .. }) => {
                assert_eq!(param, name);
                let text = e.to_string();
                assert!(text.contains(message), "{text}");
                assert!(text.starts_with("Constrained: "), "{text}");
            }
            other => panic!("{name}: expected ParamConstraint, got {other:?}"),
        }
    }
}
