//! The bus admittance matrix, stored by rows.

use num_complex::Complex64;

use crate::error::{GridError, Result};
use crate::model::Network;

/// `Y_bus` by rows: `rows[i]` lists `(k, Y_ik)` for the non-zero entries, the diagonal always
/// present.
#[derive(Debug, Clone)]
pub(crate) struct YBus {
    pub rows: Vec<Vec<(usize, Complex64)>>,
}

impl YBus {
    fn add(&mut self, i: usize, k: usize, y: Complex64) {
        let row = &mut self.rows[i];
        match row.iter_mut().find(|(c, _)| *c == k) {
            Some((_, v)) => *v += y,
            None => row.push((k, y)),
        }
    }

    /// The current injections `I = Y V`.
    pub fn times(&self, v: &[Complex64]) -> Vec<Complex64> {
        self.rows
            .iter()
            .map(|row| row.iter().map(|&(k, y)| y * v[k]).sum())
            .collect()
    }
}

/// Build `Y_bus` of `network`; `index` maps a bus id to its position.
pub(crate) fn build(network: &Network, index: &dyn Fn(usize) -> Option<usize>) -> Result<YBus> {
    let n = network.buses.len();
    let mut y = YBus {
        rows: (0..n).map(|i| vec![(i, Complex64::new(0.0, 0.0))]).collect(),
    };
    let bus = |id: usize, what: &str| {
        index(id).ok_or_else(|| GridError::UnknownBus {
            element: what.to_string(),
            bus: id,
        })
    };
    let series = |r: f64, x: f64, what: &str| {
        let z = Complex64::new(r, x);
        if z.norm() == 0.0 {
            return Err(GridError::Unsupported(format!(
                "{what}: zero impedance (r = x = 0)"
            )));
        }
        Ok(z.inv())
    };
    for l in &network.lines {
        let what = format!("line {}–{}", l.from, l.to);
        let (f, t) = (bus(l.from, &what)?, bus(l.to, &what)?);
        let ys = series(l.r, l.x, &what)?;
        let half = Complex64::new(0.0, l.b / 2.0);
        y.add(f, f, ys + half + Complex64::new(l.shunt_from.0, l.shunt_from.1));
        y.add(t, t, ys + half + Complex64::new(l.shunt_to.0, l.shunt_to.1));
        y.add(f, t, -ys);
        y.add(t, f, -ys);
    }
    for tr in &network.transformers {
        let what = format!("transformer {}–{}", tr.from, tr.to);
        let (f, t) = (bus(tr.from, &what)?, bus(tr.to, &what)?);
        let ys = series(tr.r, tr.x, &what)?;
        let half = Complex64::new(0.0, tr.b / 2.0);
        let tap = Complex64::from_polar(tr.tap, tr.shift_deg.to_radians());
        let (sf, st) = (tr.shunt_from, tr.shunt_to);
        y.add(f, f, (ys + half + Complex64::new(sf.0, sf.1)) / (tr.tap * tr.tap));
        y.add(t, t, ys + half + Complex64::new(st.0, st.1));
        y.add(f, t, -ys / tap.conj());
        y.add(t, f, -ys / tap);
    }
    for s in &network.shunts {
        let i = bus(s.bus, &format!("shunt at bus {}", s.bus))?;
        y.add(i, i, Complex64::new(s.g, s.b));
    }
    Ok(y)
}
