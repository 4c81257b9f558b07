// A copied equation whose state was not renamed: two for `omega`, none for
// `p_e`. One error: not also "no equation for `p_e`", nor "`gamma` does not
// appear in any equation".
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
        d/dt omega = -p_e / t_d0 + v_f / t_d0 + gamma;
        |gamma| <= sum_j(gamma1[j] * |sin(delta[j])| + gamma2[j] * |omega[j]|);
        output y = omega / (2 * pi);
    }
}

fn main() {}
