//! Synthetic subsystems that exercise the synthesis where the power-system
//! models do not: chain lengths r = 1…4, z-blocks of κ = 1…4, bounds at the
//! z-level and at chain levels (linear and sin-type), disturbances entering
//! at different levels, nonlinear drifts. Each comes with a reference
//! interconnection of any size `n` (deterministic data), so that every check
//! runs on every model.

use pgdsl::{Design, backstepping};

backstepping! {
    /// r = 1, κ = 1: a scalar z-block with a matched interconnection and
    /// disturbance, sin-type bound (nonlinear φ).
    pub system ChainR1 {
        params { a, b, k }
        z = [x1];
        chain = [x2];
        input u;
        disturbance d;
        interconnection w;
        d/dt x1 = a * x1 + b * (x2 + w) + b * k * d;
        d/dt x2 = x1 * x2 - sin(x1) + (1 + a^2) * u;
        |w| <= sum_j(cw[j] * |sin(x1[j])|);
        output y = x1;
    }
}

backstepping! {
    /// r = 2, κ = 2: bounds at levels 1 (linear and sin) and 2 (sin), the
    /// disturbance only at the last level (k₀ = 0), linear φ.
    pub system ChainR2 {
        params { a1, a2, b, g }
        z = [x1, x2];
        chain = [x3, x4];
        input u;
        disturbance d;
        interconnection w1, w2;
        d/dt x1 = x2;
        d/dt x2 = -a1 * x1 - a2 * x2 + b * x3;
        d/dt x3 = sin(x1) * x3 + cos(x2) - 1 + g * x4 + w1;
        d/dt x4 = x3^2 - x4 * exp(-x1^2) + u + w2 + d;
        |w1| <= sum_j(c1[j] * |x1[j]| + c2[j] * |sin(x2[j])|);
        |w2| <= sum_j(c3[j] * |sin(x1[j])|);
        output y = x1;
    }
}

backstepping! {
    /// r = 3, κ = 3: a z-level bound (sin-type, entering as −Δ₀) and a
    /// linear bound at level 3; the disturbance at the z-level and level 2.
    pub system ChainR3 {
        params { a, b, h2, k0 }
        z = [x1, x2, x3];
        chain = [x4, x5, x6];
        input u;
        disturbance d;
        interconnection w0, w3;
        d/dt x1 = x2;
        d/dt x2 = x3;
        d/dt x3 = -a * x1 - a * x2 - x3 + b * (x4 - w0 + k0 * d);
        d/dt x4 = -x4 + sqrt(1 + x1^2) - 1 + x5;
        d/dt x5 = ln(2 + cos(x4)) - ln(3) + x1 * x5 + 2 * x6 + h2 * d;
        d/dt x6 = -x6 + x5 * x4 + u / b + w3;
        |w0| <= sum_j(c0[j] * |sin(x1[j])|);
        |w3| <= sum_j(c3[j] * |x2[j]|);
        output y = x1 + x2;
    }
}

backstepping! {
    /// r = 4, κ = 4: sin-type bounds at levels 0, 2 and 4 (nonlinear φ),
    /// the disturbance at levels 1 and 3.
    pub system ChainR4 {
        params { a, b }
        z = [x1, x2, x3, x4];
        chain = [x5, x6, x7, x8];
        input u;
        disturbance d;
        interconnection w0, w2, w4;
        d/dt x1 = x2;
        d/dt x2 = x3 - a * x1;
        d/dt x3 = x4;
        d/dt x4 = -x4 - a * x3 + b * (x5 + w0);
        d/dt x5 = sin(x1) * x5 + x6 + d;
        d/dt x6 = -x6 + x7 + w2 + x1 * x2 / 2;
        d/dt x7 = x5 * x6 - x7 + x8 - d / 2;
        d/dt x8 = -x8 + x5^2 / 2 + u + w4;
        |w0| <= sum_j(c0[j] * |sin(x1[j])| + c1[j] * |sin(x3[j])|);
        |w2| <= sum_j(c2[j] * |sin(x2[j])|);
        |w4| <= sum_j(c4[j] * |sin(x1[j])|);
        output y = x2;
    }
}

/// A deterministic value in `[lo, hi)` from a subsystem index and a salt:
/// reference data that differs between subsystems without a random generator.
fn spread(i: usize, salt: usize, lo: f64, hi: f64) -> f64 {
    let h = ((i * 7919 + salt * 104_729) % 997) as f64 / 997.0;
    lo + (hi - lo) * h
}

fn coefficients(n: usize, salt: usize, scale: f64) -> Vec<f64> {
    (0..n).map(|j| scale * spread(j, salt, 0.2, 1.0)).collect()
}

fn design(kappa: usize, i: usize, r: usize) -> Design {
    Design {
        q: Design::scaled_identity(kappa, spread(i, 1, 0.5, 1.5)),
        epsilon: spread(i, 2, 1.0, 5.0),
        rho: spread(i, 3, 0.2, 1.0),
        tau: spread(i, 4, 0.3, 1.0),
        l: spread(i, 5, 0.5, 2.0),
        c: (0..r).map(|m| spread(i, 6 + m, 0.1, 1.0)).collect(),
    }
}

/// Reference interconnection of `n` [`ChainR1`] subsystems.
pub fn chain_r1(n: usize) -> Vec<(ChainR1Params, Design, ChainR1Bounds)> {
    (0..n)
        .map(|i| {
            let p = ChainR1Params {
                a: spread(i, 10, -0.5, 0.5),
                b: spread(i, 11, 0.5, 2.0),
                k: spread(i, 12, 0.2, 1.0),
            };
            let b = ChainR1Bounds {
                cw: coefficients(n, 13 + i, 0.3),
            };
            (p, design(1, i, 1), b)
        })
        .collect()
}

/// Reference interconnection of `n` [`ChainR2`] subsystems.
pub fn chain_r2(n: usize) -> Vec<(ChainR2Params, Design, ChainR2Bounds)> {
    (0..n)
        .map(|i| {
            let p = ChainR2Params {
                a1: spread(i, 20, 0.5, 2.0),
                a2: spread(i, 21, 0.1, 1.0),
                b: spread(i, 22, 0.5, 2.0),
                g: spread(i, 23, 0.5, 1.5),
            };
            let b = ChainR2Bounds {
                c1: coefficients(n, 24 + i, 0.3),
                c2: coefficients(n, 34 + i, 0.2),
                c3: coefficients(n, 44 + i, 0.2),
            };
            (p, design(2, i, 2), b)
        })
        .collect()
}

/// Reference interconnection of `n` [`ChainR3`] subsystems.
pub fn chain_r3(n: usize) -> Vec<(ChainR3Params, Design, ChainR3Bounds)> {
    (0..n)
        .map(|i| {
            let p = ChainR3Params {
                a: spread(i, 30, 0.5, 1.5),
                b: spread(i, 31, 0.5, 2.0),
                h2: spread(i, 32, 0.2, 1.0),
                k0: spread(i, 33, 0.2, 1.0),
            };
            let b = ChainR3Bounds {
                c0: coefficients(n, 35 + i, 0.2),
                c3: coefficients(n, 45 + i, 0.2),
            };
            (p, design(3, i, 3), b)
        })
        .collect()
}

/// Reference interconnection of `n` [`ChainR4`] subsystems.
pub fn chain_r4(n: usize) -> Vec<(ChainR4Params, Design, ChainR4Bounds)> {
    (0..n)
        .map(|i| {
            let p = ChainR4Params {
                a: spread(i, 40, 0.5, 1.5),
                b: spread(i, 41, 0.5, 2.0),
            };
            let b = ChainR4Bounds {
                c0: coefficients(n, 50 + i, 0.2),
                c1: coefficients(n, 60 + i, 0.1),
                c2: coefficients(n, 70 + i, 0.2),
                c4: coefficients(n, 80 + i, 0.2),
            };
            (p, design(4, i, 4), b)
        })
        .collect()
}
