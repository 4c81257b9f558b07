//! The Newton–Raphson iteration.

use faer::Mat;
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Lu, SymbolicLu};
use faer::sparse::{SparseColMat, Triplet};
use num_complex::Complex64;

use super::Options;
use super::ybus::YBus;
use crate::error::{GridError, Result};
use crate::model::BusKind;

/// The end of one Newton run.
pub(crate) struct Outcome {
    pub iterations: usize,
    /// Largest absolute mismatch (p.u.).
    pub mismatch: f64,
    /// Its bus (id).
    pub bus: usize,
}

/// Iterate from `(vm, va)` (radians) until the largest mismatch is below the tolerance.
pub(crate) fn run(
    ybus: &YBus,
    kinds: &[BusKind],
    spec: &[Complex64],
    vm: &mut [f64],
    va: &mut [f64],
    options: &Options,
    ids: &[usize],
) -> Result<Outcome> {
    let n = kinds.len();
    // Positions of the unknowns: angle of each non-slack bus, then magnitude of each PQ bus.
    let mut angle = vec![usize::MAX; n];
    let mut magnitude = vec![usize::MAX; n];
    let mut m = 0;
    for i in 0..n {
        if kinds[i] != BusKind::Slack {
            angle[i] = m;
            m += 1;
        }
    }
    for i in 0..n {
        if kinds[i] == BusKind::Pq {
            magnitude[i] = m;
            m += 1;
        }
    }
    let mut iterations = 0;
    // The Jacobian's pattern is the same at every iterate: one ordering and symbolic analysis.
    let mut symbolic: Option<SymbolicLu<usize>> = None;
    loop {
        let v: Vec<Complex64> = (0..n).map(|i| Complex64::from_polar(vm[i], va[i])).collect();
        let current = ybus.times(&v);
        let mut f = vec![0.0; m];
        let (mut worst, mut worst_bus) = (0.0_f64, ids.first().copied().unwrap_or(0));
        for i in 0..n {
            let mis = v[i] * current[i].conj() - spec[i];
            for (row, value) in [(angle[i], mis.re), (magnitude[i], mis.im)] {
                if row != usize::MAX {
                    f[row] = value;
                    if !value.is_finite() || value.abs() > worst {
                        worst = if value.is_finite() {
                            value.abs()
                        } else {
                            f64::INFINITY
                        };
                        worst_bus = ids[i];
                    }
                }
            }
        }
        if worst < options.tolerance {
            return Ok(Outcome {
                iterations,
                mismatch: worst,
                bus: worst_bus,
            });
        }
        if iterations >= options.max_iterations || !worst.is_finite() {
            return Err(GridError::Diverged {
                iterations,
                mismatch: worst,
                bus: worst_bus,
            });
        }
        iterations += 1;
        if m == 0 {
            continue;
        }

        // Jacobian: dS_i/dθ_k = j V_i (δ_ik conj(I_i) − conj(Y_ik V_k)),
        // dS_i/d|V_k| = V_i conj(Y_ik V_k/|V_k|) + δ_ik conj(I_i) V_i/|V_i|.
        let mut triplets = Vec::with_capacity(4 * ybus.rows.iter().map(Vec::len).sum::<usize>());
        for i in 0..n {
            let (pr, qr) = (angle[i], magnitude[i]);
            if pr == usize::MAX {
                continue;
            }
            let vi = v[i];
            for &(k, y) in &ybus.rows[i] {
                let yv = (y * v[k]).conj();
                if angle[k] != usize::MAX {
                    let mut ds = Complex64::i() * vi * (-yv);
                    if k == i {
                        ds += Complex64::i() * vi * current[i].conj();
                    }
                    triplets.push(Triplet::new(pr, angle[k], ds.re));
                    if qr != usize::MAX {
                        triplets.push(Triplet::new(qr, angle[k], ds.im));
                    }
                }
                if magnitude[k] != usize::MAX {
                    let mut ds = vi * yv / vm[k];
                    if k == i {
                        ds += current[i].conj() * vi / vm[i];
                    }
                    triplets.push(Triplet::new(pr, magnitude[k], ds.re));
                    if qr != usize::MAX {
                        triplets.push(Triplet::new(qr, magnitude[k], ds.im));
                    }
                }
            }
        }
        let singular = || GridError::SingularJacobian {
            iteration: iterations,
        };
        let jac =
            SparseColMat::<usize, f64>::try_new_from_triplets(m, m, &triplets).map_err(|_| singular())?;
        let symbolic = match &symbolic {
            Some(s) => s.clone(),
            None => symbolic
                .insert(SymbolicLu::try_new(jac.symbolic()).map_err(|_| singular())?)
                .clone(),
        };
        let lu = Lu::try_new_with_symbolic(symbolic, jac.as_ref()).map_err(|_| singular())?;
        let mut dx = Mat::<f64>::from_fn(m, 1, |r, _| -f[r]);
        lu.solve_in_place(dx.as_mut());
        if (0..m).any(|r| !dx[(r, 0)].is_finite()) {
            return Err(singular());
        }
        for i in 0..n {
            if angle[i] != usize::MAX {
                va[i] += dx[(angle[i], 0)];
            }
            if magnitude[i] != usize::MAX {
                vm[i] += dx[(magnitude[i], 0)];
            }
        }
    }
}
