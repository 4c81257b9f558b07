// A rejected steam-valve declaration (r = 2, sin-type bound): the fallback
// emits every item of a successful expansion from the same templates, with
// `unreachable!()` bodies, so that using each of them adds no second error.
use pgdsl::{Design, Model, Subsystem};

pgdsl::backstepping! {
    pub system SteamValve {
        params { h, damping, omega0, t_m, k_m, t_e, r, k_e }
        z = [delta, omega];
        chain = [p_m, x_e];
        input p_c;
        disturbance d;
        interconnection g;
        d/dt delta = omega;
        d/dt omega = -damping / (2 * h) * omega + omega0 / (2 * h) * (p_m - g) + d;
        d/dt p_m = -p_m / t_m + k_m / t_m * x_e;
        d/dt x_e = -k_e / (t_e * r * omega0) * omega - x_e / t_e + p_c * p_c / t_e;
        |g| <= sum_j(g_sin[j] * |sin(delta[j])|);
        output y = omega / (2 * pi);
    }
}

fn main() {
    let p = SteamValveParams { h: 4.0, damping: 5.0, omega0: 314.159, t_m: 0.35, k_m: 1.0, t_e: 0.1, r: 0.05, k_e: 1.0 };
    let b = SteamValveBounds { g_sin: vec![0.5] };
    let design = Design { q: Design::scaled_identity(2, 0.8), epsilon: 20.0, rho: 0.005, tau: 0.5, l: 2.0, c: vec![0.01; 2] };
    let plan = SteamValve::plan(&p, &design, &b);
    let _: [[f64; 2]; 2] = SteamValve::a_matrix(&p);
    let _: [f64; 2] = SteamValve::b_vector(&p);
    let _: [f64; 2] = SteamValve::chain_gains(&p);
    let _: [f64; 2] = SteamValve::output_row(&p);
    let _: (&str, usize, [usize; 1], &str) = (SteamValve::INFO.name, SteamValve::OPS, SteamValve::SPLITS, SteamValve::SOURCE);
    let d = pgdsl::interconnect::<SteamValve>(&[(p, design.clone(), b.clone())]).unwrap();
    let c: &SteamValve = &d.controllers[0];
    let x = [0.0; 4];
    let _: (f64, f64, f64) = (c.params.h, c.gains.p[0][0], c.gains.c[1]);
    let _: (f64, f64, f64) = (c.phi_l, c.phi_k, c.lambda_max);
    let _: (f64, f64, f64) = (c.xi_star_1(&x), c.xi_star_2(&x), c.control(&x));
    let _: ([f64; 2], [f64; 3]) = (c.grad_xi_star_1(&x), c.grad_xi_star_2(&x));
    let _: (f64, [f64; 4], f64) = (c.storage(&x), c.storage_gradient(&x), c.dissipation_bound(&x, 0.0, 0.0));
    let _: [f64; 4] = c.dynamics(&x, 0.0, &[0.0], 0.0);
    let _: (f64, f64, f64, f64) = (c.phi(1.0), c.phi_d1(1.0), c.phi_d2(1.0), c.phi_d3(1.0));
    let _: (f64, pgdsl::Weighting) = (c.output(&x), c.weighting());
    let _ = (plan, <SteamValve as Model>::INFO, <SteamValve as Model>::plan(&p, &design, &b));
    let solution = &d.solution.subsystems[0];
    let _ = SteamValve::new(p, &design, solution, 0.005);
    let _ = <SteamValve as Model>::from_solution(p, &design, solution, 0.005);
    let s: &dyn Subsystem = c;
    let _ = (s.info(), s.control(&x), s.virtual_control(1, &x), s.virtual_control_gradient(1, &x));
    let _ = (s.storage(&x), s.storage_gradient(&x), s.dissipation_bound(&x, 0.0, 0.0));
    let _ = (s.dynamics(&x, 0.0, &[0.0], 0.0), s.weighting());
}
