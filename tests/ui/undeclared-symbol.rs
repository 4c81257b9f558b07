// A typo in a parameter name; the message suggests the declared one.
use pgdsl::backstepping;

backstepping! {
    pub system Excitation {
        params { h, damping, omega0, t_d0 }
        z = [delta, omega];
        chain = [p_e];
        input v_f;
        disturbance d;
        interconnection gamma;
        d/dt delta = omega;
        d/dt omega = -dampnig / (2 * h) * omega - omega0 / (2 * h) * p_e + d;
        d/dt p_e = -p_e / t_d0 + v_f / t_d0 + gamma;
        |gamma| <= sum_j(gamma1[j] * |sin(delta[j])| + gamma2[j] * |omega[j]|);
        output y = omega / (2 * pi);
    }
}

fn main() {
    let params = ExcitationParams {
        h: 4.0,
        damping: 5.0,
        omega0: 314.159,
        t_d0: 6.9,
    };
    let bounds = ExcitationBounds {
        gamma1: vec![0.1, 0.2],
        gamma2: vec![0.0, 0.0],
    };
    let _ = (params, bounds);
}
