// `d` names both the damping parameter and the disturbance.
use pgdsl::backstepping;

backstepping! {
    pub system Excitation {
        params { h, d, omega0, t_d0 }
        z = [delta, omega];
        chain = [p_e];
        input v_f;
        disturbance d;
        d/dt delta = omega;
        d/dt omega = -d / (2 * h) * omega - omega0 / (2 * h) * p_e + d;
        d/dt p_e = -p_e / t_d0 + v_f / t_d0;
        output y = omega / (2 * pi);
    }
}

fn main() {}
