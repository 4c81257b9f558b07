// After a rejected declaration, the generated items still exist with their
// signatures: using them (the trait impls included) adds no second error.
use pgdsl::{Design, Subsystem, interconnect};

pgdsl::backstepping! {
    pub system Excitation {
        params { h, damping, omega0, t_d0 }
        z = [delta, omega];
        chain = [p_e];
        input v_f;
        disturbance d;
        interconnection gamma;
        d/dt delta = omega;
        d/dt omega = -damping / (2 * h) * omega - omega0 / (2 * h) * p_e + d;
        d/dt p_e = -p_e / t_d0 + v_f / t_d0 + gamma + undeclared;
        |gamma| <= sum_j(gamma1[j] * |sin(delta[j])| + gamma2[j] * |omega[j]|);
        output y = omega;
    }
}

fn main() {
    let p = ExcitationParams { h: 4.0, damping: 5.0, omega0: 314.159, t_d0: 6.9 };
    let b = ExcitationBounds { gamma1: vec![0.78], gamma2: vec![1.4] };
    let design = Design { q: Design::scaled_identity(2, 0.8), epsilon: 14.0, rho: 0.1, tau: 0.5, l: 2.0, c: vec![0.1] };
    let d = interconnect::<Excitation>(&[(p, design, b)]).unwrap();
    let c = &d.controllers[0];
    let _ = (c.control(&[0.0; 3]), Subsystem::storage(c, &[0.0; 3]), Excitation::SOURCE, Excitation::INFO.name);
}
