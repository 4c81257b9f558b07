// A three-level chain (turbine, valve, servo): `d/dt p_m` may use `x_e`,
// the next state, but not `x_s`, the one after it.
use pgdsl::backstepping;

backstepping! {
    pub system SteamServo {
        params { h, damping, omega0, t_m, k_m, t_e, t_s, k_s }
        z = [delta, omega];
        chain = [p_m, x_e, x_s];
        input p_c;
        d/dt delta = omega;
        d/dt omega = -damping / (2 * h) * omega + omega0 / (2 * h) * p_m;
        d/dt p_m = -p_m / t_m + k_m / t_m * x_e - k_s * x_s;
        d/dt x_e = -x_e / t_e + x_s / t_e;
        d/dt x_s = -x_s / t_s + p_c / t_s;
        output y = omega / (2 * pi);
    }
}

fn main() {}
