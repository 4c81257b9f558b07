// The speed in absolute per-unit: the output must vanish at the origin
// (y = C z).
use pgdsl::backstepping;

backstepping! {
    pub system Excitation {
        params { h, damping, omega0, t_d0 }
        z = [delta, omega];
        chain = [p_e];
        input v_f;
        d/dt delta = omega;
        d/dt omega = -damping / (2 * h) * omega - omega0 / (2 * h) * p_e;
        d/dt p_e = -p_e / t_d0 + v_f / t_d0;
        output y = 1 + omega / omega0;
    }
}

fn main() {}
