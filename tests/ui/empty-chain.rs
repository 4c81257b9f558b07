// A z-block driven directly by the input: backstepping needs at least one
// chain state between them.
use pgdsl::backstepping;

backstepping! {
    pub system Swing {
        params { h, damping, omega0 }
        z = [delta, omega];
        chain = [];
        input p_m;
        d/dt delta = omega;
        d/dt omega = -damping / (2 * h) * omega + omega0 / (2 * h) * p_m;
        output y = omega / (2 * pi);
    }
}

fn main() {
    let _ = SwingParams {
        h: 4.0,
        damping: 5.0,
        omega0: 314.159,
    };
}
