//! The split on small laws: one property per test, and the split law
//! evaluated against the original.

use std::collections::{BTreeSet, HashMap};

use super::{Law, Split, evaluate};
use crate::sym::{Arena, Id, Node, Rational, Sym};

/// Parameters `h`, `t`, `k` and states `x`, `y`.
struct Model {
    arena: Arena,
    syms: Vec<Sym>,
    h: Id,
    t: Id,
    k: Id,
    x: Id,
    y: Id,
}

fn model() -> Model {
    let mut arena = Arena::new();
    let syms: Vec<Sym> = ["h", "t", "k", "x", "y"]
        .iter()
        .map(|n| arena.symbol(n))
        .collect();
    let ids: Vec<Id> = syms.iter().map(|&s| arena.var(s)).collect();
    Model {
        arena,
        h: ids[0],
        t: ids[1],
        k: ids[2],
        x: ids[3],
        y: ids[4],
        syms,
    }
}

impl Model {
    fn split(&mut self, roots: &[Id]) -> Split {
        let varying: BTreeSet<Sym> = self.syms[3..].iter().copied().collect();
        let named = HashMap::new();
        let law = Law {
            function: "control",
            roots,
            root_names: vec!["u".to_owned(); roots.len()],
            named: &named,
        };
        evaluate(&mut self.arena, &varying, &[law])
    }

    /// Values of the symbols: parameters and states from `values`, the
    /// coefficients from their fixed expressions.
    fn env(&self, split: &Split, values: [f64; 5]) -> HashMap<Sym, f64> {
        let mut env: HashMap<Sym, f64> = self.syms.iter().copied().zip(values).collect();
        let base = env.clone();
        for c in &split.coefficients {
            env.insert(c.sym, self.arena.eval(c.value, &|s: Sym| base[&s]));
        }
        env
    }

    /// The split root evaluates to the original at a few points.
    fn assert_equal(&self, original: Id, split: &Split, root: Id) {
        for values in [[2.0, 0.5, 3.0, 0.7, -1.3], [5.0, 1.5, -0.2, -2.0, 0.4]] {
            let env = self.env(split, values);
            let a = self.arena.eval(original, &|s: Sym| env[&s]);
            let b = self.arena.eval(root, &|s: Sym| env[&s]);
            assert!((a - b).abs() <= 1e-14 * a.abs().max(1.0), "{a} vs {b}");
        }
    }
}

/// The terms of a sum, or the node itself.
fn terms(arena: &Arena, id: Id) -> Vec<Id> {
    match arena.node(id) {
        Node::Add(ts) => ts.to_vec(),
        _ => vec![id],
    }
}

/// `t · (x/h + 2k(x + y)/h)`: a linear law is a dot product, `a·x + b·y`,
/// two multiplications and one addition.
#[test]
fn a_linear_law_is_a_dot_product() {
    let mut m = model();
    let a = &mut m.arena;
    let xh = a.div(m.x, m.h);
    let xy = a.add2(m.x, m.y);
    let two = a.int(2);
    let inner = a.mul(vec![two, m.k, xy]);
    let inner = a.div(inner, m.h);
    let sum = a.add2(xh, inner);
    let law = a.mul2(m.t, sum);
    let split = m.split(&[law]);
    let root = split.laws[0].roots[0];
    let ts = terms(&m.arena, root);
    assert_eq!(ts.len(), 2, "one term per state");
    for t in &ts {
        let Node::Mul(fs) = m.arena.node(*t) else {
            panic!("coefficient · state")
        };
        assert_eq!(fs.len(), 2);
    }
    assert_eq!(split.coefficients.len(), 2);
    m.assert_equal(law, &split, root);
}

/// `x / h` reads a stored reciprocal `inv_h`: no division is left.
#[test]
fn a_fixed_divisor_is_a_stored_reciprocal() {
    let mut m = model();
    let law = m.arena.div(m.x, m.h);
    let split = m.split(&[law]);
    let c = &split.coefficients[0];
    assert_eq!(c.name, "inv_h");
    assert_eq!(m.arena.node(c.value), &Node::Pow(m.h, Rational::MINUS_ONE));
    let coef = m.arena.var(c.sym);
    let root = split.laws[0].roots[0];
    let mut product = vec![coef, m.x];
    product.sort();
    assert_eq!(m.arena.node(root), &Node::Mul(product.into_boxed_slice()));
}

/// A law of the parameters alone is one coefficient, named after the root.
#[test]
fn a_fixed_root_is_one_coefficient() {
    let mut m = model();
    let law = m.arena.mul2(m.h, m.t);
    let split = m.split(&[law]);
    assert_eq!(split.coefficients.len(), 1);
    assert_eq!(split.coefficients[0].name, "u");
    assert_eq!(split.coefficients[0].value, law);
    let coef = m.arena.var(split.coefficients[0].sym);
    assert_eq!(split.laws[0].roots[0], coef);
}

/// Numbers, and a parameter with coefficient ±1, cost nothing and are not hoisted.
#[test]
fn free_coefficients_stay_inline() {
    let mut m = model();
    let a = &mut m.arena;
    let two_y = a.scale(Rational::int(2), m.y);
    let kx = a.mul2(m.k, m.x);
    let minus_kx = a.neg(kx);
    let law = a.add(vec![minus_kx, two_y]);
    let split = m.split(&[law]);
    assert!(split.coefficients.is_empty(), "{:?}", split.coefficients.len());
    m.assert_equal(law, &split, split.laws[0].roots[0]);
}

/// `x·(h + k) − h·x − k·x`: the coefficients cancel, so does the term.
#[test]
fn cancelled_terms_are_dropped() {
    let mut m = model();
    let a = &mut m.arena;
    let hk = a.add2(m.h, m.k);
    let first = a.mul2(m.x, hk);
    let hx = a.mul2(m.h, m.x);
    let kx = a.mul2(m.k, m.x);
    let law = a.add(vec![first, hx, kx]);
    let law = {
        let minus = a.scale(Rational::int(-2), hx);
        let minus_k = a.scale(Rational::int(-2), kx);
        let twice = a.scale(Rational::int(2), first);
        let _ = law;
        a.add(vec![twice, minus, minus_k])
    };
    let split = m.split(&[law]);
    assert_eq!(m.arena.as_num(split.laws[0].roots[0]), Some(Rational::ZERO));
    assert!(split.coefficients.is_empty());
}

/// A sum that a power needs as a value stays one: `(x + h·y)² · t`.
#[test]
fn a_sum_used_nonlinearly_stays_a_value() {
    let mut m = model();
    let a = &mut m.arena;
    let hy = a.mul2(m.h, m.y);
    let s = a.add2(m.x, hy);
    let sq = a.powi(s, 2);
    let law = a.mul2(sq, m.t);
    let split = m.split(&[law]);
    let root = split.laws[0].roots[0];
    let Node::Mul(fs) = m.arena.node(root).clone() else {
        panic!("t · (…)²")
    };
    assert!(
        fs.iter().any(|&f| matches!(m.arena.node(f), Node::Pow(b, e)
            if *e == Rational::int(2) && matches!(m.arena.node(*b), Node::Add(_)))),
        "the square of the rebuilt sum"
    );
    m.assert_equal(law, &split, root);
}

/// `t·(x + y)` is not distributed when that costs multiplications:
/// `t·x + t·y` would take two where one does.
#[test]
fn distributing_only_where_it_pays() {
    let mut m = model();
    let a = &mut m.arena;
    let xy = a.add2(m.x, m.y);
    let law = a.mul2(m.t, xy);
    let split = m.split(&[law]);
    let root = split.laws[0].roots[0];
    assert!(matches!(m.arena.node(root), Node::Mul(fs) if fs.len() == 2));
    m.assert_equal(law, &split, root);
}

/// Equal coefficients of two laws are one field.
#[test]
fn equal_coefficients_are_one_field() {
    let mut m = model();
    let a = &mut m.arena;
    let hk = a.mul2(m.h, m.k);
    let first = a.mul2(hk, m.x);
    let second = a.mul2(hk, m.y);
    let split = m.split(&[first, second]);
    assert_eq!(split.coefficients.len(), 1);
}
