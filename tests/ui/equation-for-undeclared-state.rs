// A typo in the state of an equation: `delt` for `delta`.
use pgdsl::backstepping;

backstepping! {
    pub system Excitation {
        params { h, damping, omega0, t_d0 }
        z = [delta, omega];
        chain = [p_e];
        input v_f;
        d/dt delt = omega;
        d/dt omega = -damping / (2 * h) * omega - omega0 / (2 * h) * p_e;
        d/dt p_e = -p_e / t_d0 + v_f / t_d0;
        output y = omega / (2 * pi);
    }
}

fn main() {}
