// The same name twice in the chain (a copy-paste slip for `x_e`).
use pgdsl::backstepping;

backstepping! {
    pub system SteamValve {
        params { h, damping, omega0, t_m, k_m, t_e, r, k_e }
        z = [delta, omega];
        chain = [p_m, p_m];
        input p_c;
        d/dt delta = omega;
        d/dt omega = -damping / (2 * h) * omega + omega0 / (2 * h) * p_m;
        d/dt p_m = -p_m / t_m + k_m / t_m * x_e;
        d/dt x_e = -k_e / (t_e * r * omega0) * omega - x_e / t_e + p_c / t_e;
        output y = omega / (2 * pi);
    }
}

fn main() {}
