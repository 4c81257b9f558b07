// An expression nested 300 levels deep: refused at the parenthesis that opens level 257.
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
        d/dt omega = -damping / (2 * h) * omega - omega0 / (2 * h) * p_e + d;
        d/dt p_e = -p_e / t_d0 + v_f / t_d0 + gamma + ((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((((p_e))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))))));
        |gamma| <= sum_j(gamma1[j] * |sin(delta[j])| + gamma2[j] * |omega[j]|);
        output y = omega / (2 * pi);
    }
}

fn main() {}
