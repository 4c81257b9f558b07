//! The designed controller at the equilibrium: every function the macro
//! emitted is finite at the origin of the states, for the parameters and
//! design at hand.
//!
//! The macro refuses the drifts that are undefined at the origin whatever
//! the parameters (`omega / delta`, `ln(omega)`, …); what it cannot see is a
//! law that is undefined for particular parameter values (`p_e / (k − 1)`
//! at `k = 1`), or a drift declared `#[origin_safe(…)]` that is not. This
//! check evaluates each function once at `x = 0` (input, disturbance and
//! interconnections 0) and names the first that is not finite.
//! [`crate::interconnect`] runs it on every controller it builds.

use crate::design::DesignError;
use crate::model::Subsystem;

/// `Ok` if every function of `sub` is finite at the origin; otherwise the
/// first that is not, as [`DesignError::NotFiniteAtOrigin`].
pub fn check_at_origin(subsystem: usize, sub: &dyn Subsystem) -> Result<(), DesignError> {
    let info = sub.info();
    let n = info.kappa + info.r;
    let x = vec![0.0; n];
    let mut values: Vec<(String, f64)> = Vec::new();
    for m in 1..=info.r {
        values.push((format!("xi_star_{m}"), sub.virtual_control(m, &x)));
        let grad = sub.virtual_control_gradient(m, &x);
        values.extend(indexed(&format!("grad_xi_star_{m}"), &grad));
    }
    values.push(("control".to_owned(), sub.control(&x)));
    values.push(("storage".to_owned(), sub.storage(&x)));
    values.extend(indexed("storage_gradient", &sub.storage_gradient(&x)));
    values.push((
        "dissipation_bound".to_owned(),
        sub.dissipation_bound(&x, 0.0, 0.0),
    ));
    let dynamics = sub.dynamics(&x, 0.0, &vec![0.0; info.interconnections.len()], 0.0);
    for (k, v) in dynamics.iter().enumerate() {
        values.push((format!("dynamics (d/dt {})", info.states[k]), *v));
    }
    match values.into_iter().find(|(_, v)| !v.is_finite()) {
        Some((function, value)) => Err(DesignError::NotFiniteAtOrigin {
            subsystem,
            model: info.name,
            function,
            value,
        }),
        None => Ok(()),
    }
}

fn indexed(name: &str, values: &[f64]) -> Vec<(String, f64)> {
    values
        .iter()
        .enumerate()
        .map(|(i, &v)| (format!("{name}[{i}]"), v))
        .collect()
}

#[cfg(test)]
mod tests {
    use crate::{Design, DesignError, backstepping, interconnect};

    backstepping! {
        /// The excitation loop with a drift that is undefined at the origin
        /// where `k = 1`, and one declared safe that is not.
        pub system Fragile {
            params { h, damping, omega0, t_d0, k }
            z = [delta, omega];
            chain = [p_e];
            input v_f;
            interconnection gamma;
            d/dt delta = omega;
            d/dt omega = -damping / (2 * h) * omega - omega0 / (2 * h) * p_e;
            #[origin_safe("only for the test: delta is never 0 here")]
            d/dt p_e = -p_e / t_d0 + omega / (k - 1) + k * omega / (delta + k - 2) + v_f / t_d0 + gamma;
            |gamma| <= sum_j(gamma1[j] * |sin(delta[j])| + gamma2[j] * |omega[j]|);
            output y = omega;
        }
    }

    fn design(k: f64) -> Result<(), DesignError> {
        let params = FragileParams {
            h: 4.0,
            damping: 5.0,
            omega0: 314.159,
            t_d0: 6.9,
            k,
        };
        let bounds = FragileBounds {
            gamma1: vec![0.1],
            gamma2: vec![0.1],
        };
        let design = Design {
            q: Design::scaled_identity(2, 0.8),
            epsilon: 14.0,
            rho: 0.1,
            tau: 0.5,
            l: 2.0,
            c: vec![0.1],
        };
        interconnect::<Fragile>(&[(params, design, bounds)]).map(|_| ())
    }

    #[test]
    fn a_law_undefined_at_the_origin_for_these_parameters_is_a_typed_error() {
        assert!(
            design(3.0).is_ok(),
            "finite at the origin for k = 3: {:?}",
            design(3.0)
        );
        for k in [1.0, 2.0] {
            match design(k) {
                Err(DesignError::NotFiniteAtOrigin { function, value, .. }) => {
                    assert!(!value.is_finite(), "k = {k}: {function} = {value}");
                }
                other => panic!("k = {k}: expected NotFiniteAtOrigin, got {other:?}"),
            }
        }
    }
}
