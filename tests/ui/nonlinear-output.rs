// The output is y = C z: the electrical power `e * sin(delta)` is not linear
// in the z states.
use pgdsl::backstepping;

backstepping! {
    pub system SteamValve {
        params { h, damping, omega0, e, t_m, k_m, t_e, r, k_e }
        z = [delta, omega];
        chain = [p_m, x_e];
        input p_c;
        disturbance d;
        d/dt delta = omega;
        d/dt omega = -damping / (2 * h) * omega + omega0 / (2 * h) * p_m + d;
        d/dt p_m = -p_m / t_m + k_m / t_m * x_e;
        d/dt x_e = -k_e / (t_e * r * omega0) * omega - x_e / t_e + p_c / t_e;
        output p = e * sin(delta);
    }
}

fn main() {}
