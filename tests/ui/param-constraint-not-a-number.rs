// A parameter constraint compares a parameter with a number: `h > damping` is refused at
// `damping`.
use pgdsl::backstepping;

backstepping! {
    pub system Excitation {
        params { h > damping, damping >= 0, omega0 > 0, t_d0 > 0 }
        z = [delta, omega];
        chain = [p_e];
        input v_f;
        disturbance d;
        interconnection gamma;
        d/dt delta = omega;
        d/dt omega = -damping / (2 * h) * omega - omega0 / (2 * h) * p_e + d;
        d/dt p_e = -p_e / t_d0 + v_f / t_d0 + gamma;
        |gamma| <= sum_j(gamma1[j] * |sin(delta[j])| + gamma2[j] * |omega[j]|);
        output y = omega / (2 * pi);
    }
}

fn main() {}
