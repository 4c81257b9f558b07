// One interconnection term per level: `g` enters both the swing equation and
// the turbine.
use pgdsl::backstepping;

backstepping! {
    pub system SteamValve {
        params { h, damping, omega0, t_m, k_m, t_e, r, k_e }
        z = [delta, omega];
        chain = [p_m, x_e];
        input p_c;
        interconnection g;
        d/dt delta = omega;
        d/dt omega = -damping / (2 * h) * omega + omega0 / (2 * h) * (p_m - g);
        d/dt p_m = -p_m / t_m + k_m / t_m * x_e + g;
        d/dt x_e = -k_e / (t_e * r * omega0) * omega - x_e / t_e + p_c / t_e;
        |g| <= sum_j(g_sin[j] * |sin(delta[j])|);
        output y = omega / (2 * pi);
    }
}

fn main() {}
