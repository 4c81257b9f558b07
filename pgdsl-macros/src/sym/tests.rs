//! Table-driven tests of the canonical forms and of differentiation: one line
//! per identity.

use super::*;

struct Vars {
    x: Id,
    y: Id,
    z: Id,
    sx: Sym,
    sy: Sym,
}

fn setup() -> (Arena, Vars) {
    let mut a = Arena::new();
    let sx = a.symbol("x");
    let sy = a.symbol("y");
    let sz = a.symbol("z");
    let (x, y, z) = (a.var(sx), a.var(sy), a.var(sz));
    (a, Vars { x, y, z, sx, sy })
}

fn q(n: i128, d: i128) -> Rational {
    Rational::new(n, d).unwrap()
}

#[test]
fn canonical_forms() {
    type Case = (&'static str, fn(&mut Arena, &Vars) -> (Id, Id));
    let cases: &[Case] = &[
        ("0 + a = a", |a, v| {
            let z = a.zero();
            (a.add(vec![v.x, z]), v.x)
        }),
        ("a + a = 2a", |a, v| (a.add2(v.x, v.x), a.scale(q(2, 1), v.x))),
        ("2a − 2a = 0", |a, v| {
            let t = a.scale(q(2, 1), v.x);
            (a.sub(t, t), a.zero())
        }),
        ("a + b = b + a", |a, v| (a.add2(v.x, v.y), a.add2(v.y, v.x))),
        ("(a + b) + c = a + (b + c)", |a, v| {
            let l = a.add2(v.x, v.y);
            let r = a.add2(v.y, v.z);
            (a.add2(l, v.z), a.add2(v.x, r))
        }),
        ("½a + ½a = a", |a, v| {
            let h = a.scale(Rational::HALF, v.x);
            (a.add2(h, h), v.x)
        }),
        ("1 · a = a", |a, v| {
            let one = a.one();
            (a.mul2(one, v.x), v.x)
        }),
        ("0 · a = 0", |a, v| {
            let z = a.zero();
            (a.mul2(z, v.x), z)
        }),
        ("a · b = b · a", |a, v| (a.mul2(v.x, v.y), a.mul2(v.y, v.x))),
        ("a · a = a²", |a, v| (a.mul2(v.x, v.x), a.powi(v.x, 2))),
        ("a² / a = a", |a, v| {
            let sq = a.powi(v.x, 2);
            (a.div(sq, v.x), v.x)
        }),
        ("a / a = 1", |a, v| (a.div(v.x, v.x), a.one())),
        ("(a²)³ = a⁶", |a, v| {
            let sq = a.powi(v.x, 2);
            (a.powi(sq, 3), a.powi(v.x, 6))
        }),
        ("(2a)² = 4a²", |a, v| {
            let t = a.scale(q(2, 1), v.x);
            let sq = a.powi(v.x, 2);
            (a.powi(t, 2), a.scale(q(4, 1), sq))
        }),
        ("1/(2a) = ½ a⁻¹", |a, v| {
            let t = a.scale(q(2, 1), v.x);
            let one = a.one();
            let inv = a.powi(v.x, -1);
            (a.div(one, t), a.scale(Rational::HALF, inv))
        }),
        ("√4 = 2", |a, _| {
            let four = a.int(4);
            (a.sqrt(four), a.int(2))
        }),
        ("√a · √a = a", |a, v| {
            let r = a.sqrt(v.x);
            (a.mul2(r, r), v.x)
        }),
        ("√(ab) · √(ab) · a = a² b", |a, v| {
            let ab = a.mul2(v.x, v.y);
            let r = a.sqrt(ab);
            let sq = a.powi(v.x, 2);
            (a.mul(vec![r, r, v.x]), a.mul2(sq, v.y))
        }),
        ("a · (b/a) = b", |a, v| {
            let b_a = a.div(v.y, v.x);
            (a.mul2(v.x, b_a), v.y)
        }),
        ("a · (b/a + c) = b + a c", |a, v| {
            let b_a = a.div(v.y, v.x);
            let s = a.add2(b_a, v.z);
            let ac = a.mul2(v.x, v.z);
            (a.mul2(v.x, s), a.add2(v.y, ac))
        }),
        ("(a/b) · (b/a + c) = 1 + a c / b", |a, v| {
            let a_b = a.div(v.x, v.y);
            let b_a = a.div(v.y, v.x);
            let s = a.add2(b_a, v.z);
            let one = a.one();
            let acb = a.mul2(a_b, v.z);
            (a.mul2(a_b, s), a.add2(one, acb))
        }),
        ("a⁻¹ · (2a + c) = 2 + c/a", |a, v| {
            let inv = a.powi(v.x, -1);
            let two_a = a.scale(q(2, 1), v.x);
            let s = a.add2(two_a, v.z);
            let two = a.int(2);
            let ca = a.mul2(v.z, inv);
            (a.mul2(inv, s), a.add2(two, ca))
        }),
        ("sin 0 = 0", |a, _| {
            let z = a.zero();
            (a.sin(z), a.zero())
        }),
        ("cos 0 = 1", |a, _| {
            let z = a.zero();
            (a.cos(z), a.one())
        }),
        ("sin(−a) = −sin a", |a, v| {
            let n = a.neg(v.x);
            let s = a.sin(v.x);
            (a.sin(n), a.neg(s))
        }),
        ("cos(−a) = cos a", |a, v| {
            let n = a.neg(v.x);
            (a.cos(n), a.cos(v.x))
        }),
        ("sin(−2) = −sin 2 (a number; found by the fuzzer)", |a, _| {
            let (m2, p2) = (a.int(-2), a.int(2));
            let s = a.sin(p2);
            (a.sin(m2), a.neg(s))
        }),
        ("cos(−2) = cos 2", |a, _| {
            let (m2, p2) = (a.int(-2), a.int(2));
            (a.cos(m2), a.cos(p2))
        }),
        ("|−2a| = 2|a|", |a, v| {
            let t = a.scale(q(-2, 1), v.x);
            let ab = a.func(Func::Abs, v.x);
            (a.func(Func::Abs, t), a.scale(q(2, 1), ab))
        }),
        ("||a|| = |a|", |a, v| {
            let ab = a.func(Func::Abs, v.x);
            (a.func(Func::Abs, ab), ab)
        }),
        ("exp(ln a) = a", |a, v| {
            let l = a.func(Func::Ln, v.x);
            (a.func(Func::Exp, l), v.x)
        }),
        ("if c {a} else {a} = a", |a, v| {
            (a.select(Cmp::Lt, v.y, v.z, v.x, v.x), v.x)
        }),
        ("if 1 < 2 {a} else {b} = a", |a, v| {
            let (one, two) = (a.int(1), a.int(2));
            (a.select(Cmp::Lt, one, two, v.x, v.y), v.x)
        }),
        ("poly(a; 3) = 3", |a, v| {
            (a.poly(v.x, &[q(3, 1), q(0, 1)]), a.int(3))
        }),
        ("poly(2; 1, 1, 1) = 7", |a, _| {
            let two = a.int(2);
            (a.poly(two, &[q(1, 1), q(1, 1), q(1, 1)]), a.int(7))
        }),
    ];
    for (name, case) in cases {
        let (mut a, v) = setup();
        let (l, r) = case(&mut a, &v);
        assert_eq!(l, r, "{name}: {} vs {}", a.show(l), a.show(r));
    }
}

#[test]
fn derivative_rules() {
    type Case = (&'static str, fn(&mut Arena, &Vars) -> (Id, Id));
    let cases: &[Case] = &[
        ("d x = 1", |a, v| (v.x, a.one())),
        ("d y = 0", |a, v| (v.y, a.zero())),
        ("d(x + y) = 1", |a, v| (a.add2(v.x, v.y), a.one())),
        ("d(x y) = y", |a, v| (a.mul2(v.x, v.y), v.y)),
        ("d x² = 2x", |a, v| (a.powi(v.x, 2), a.scale(q(2, 1), v.x))),
        ("d(1/x) = −x⁻²", |a, v| {
            let inv = a.powi(v.x, -1);
            let r = a.powi(v.x, -2);
            (inv, a.neg(r))
        }),
        ("d √x = ½ x^(−½)", |a, v| {
            let s = a.sqrt(v.x);
            let r = a.pow(v.x, q(-1, 2));
            (s, a.scale(Rational::HALF, r))
        }),
        ("d sin x = cos x", |a, v| (a.sin(v.x), a.cos(v.x))),
        ("d cos x = −sin x", |a, v| {
            let s = a.sin(v.x);
            (a.cos(v.x), a.neg(s))
        }),
        ("d exp x = exp x", |a, v| {
            let e = a.func(Func::Exp, v.x);
            (e, e)
        }),
        ("d ln x = 1/x", |a, v| (a.func(Func::Ln, v.x), a.powi(v.x, -1))),
        ("d |x| = sign x", |a, v| {
            (a.func(Func::Abs, v.x), a.func(Func::Sign, v.x))
        }),
        ("d sign x = 0", |a, v| (a.func(Func::Sign, v.x), a.zero())),
        ("d sin(x y) = y cos(x y)", |a, v| {
            let xy = a.mul2(v.x, v.y);
            let c = a.cos(xy);
            (a.sin(xy), a.mul2(v.y, c))
        }),
        ("d if(y<z, x², x) = if(y<z, 2x, 1)", |a, v| {
            let sq = a.powi(v.x, 2);
            let sel = a.select(Cmp::Lt, v.y, v.z, sq, v.x);
            let two_x = a.scale(q(2, 1), v.x);
            let one = a.one();
            (sel, a.select(Cmp::Lt, v.y, v.z, two_x, one))
        }),
        ("d poly(x; 1, 2, 3) = poly(x; 2, 6)", |a, v| {
            let p = a.poly(v.x, &[q(1, 1), q(2, 1), q(3, 1)]);
            (p, a.poly(v.x, &[q(2, 1), q(6, 1)]))
        }),
        ("d φ'(x²) = 2x φ''(x²)", |a, v| {
            let sq = a.powi(v.x, 2);
            let f = a.call(Callee::Phi(1), sq);
            let g = a.call(Callee::Phi(2), sq);
            let two_x = a.scale(q(2, 1), v.x);
            (f, a.mul2(two_x, g))
        }),
    ];
    for (name, case) in cases {
        let (mut a, v) = setup();
        let (f, expected) = case(&mut a, &v);
        let d = a.diff(f, v.sx);
        assert_eq!(
            d,
            expected,
            "{name}: got {}, expected {}",
            a.show(d),
            a.show(expected)
        );
    }
}

#[test]
fn derivatives_of_composites_agree_with_finite_differences() {
    let (mut a, v) = setup();
    // f = sin(x y)² / √(1 + x²) + |x − y| exp(−x/3) + ln(2 + cos x)
    let xy = a.mul2(v.x, v.y);
    let s = a.sin(xy);
    let s2 = a.powi(s, 2);
    let x2 = a.powi(v.x, 2);
    let one = a.one();
    let den = a.add2(one, x2);
    let den = a.sqrt(den);
    let t1 = a.div(s2, den);
    let d = a.sub(v.x, v.y);
    let ab = a.func(Func::Abs, d);
    let mx = a.scale(q(-1, 3), v.x);
    let e = a.func(Func::Exp, mx);
    let t2 = a.mul2(ab, e);
    let c = a.cos(v.x);
    let two = a.int(2);
    let l = a.add2(two, c);
    let t3 = a.func(Func::Ln, l);
    let f = a.add(vec![t1, t2, t3]);
    let dfx = a.diff(f, v.sx);
    let dfy = a.diff(f, v.sy);
    let (sx, sy) = (v.sx, v.sy);
    for &(px, py) in &[(0.3, 1.7), (-1.2, 0.4), (2.5, -0.9)] {
        let env = |x: f64, y: f64| {
            move |s: Sym| {
                if s == sx {
                    x
                } else if s == sy {
                    y
                } else {
                    0.0
                }
            }
        };
        let h = 1e-6;
        let fd_x = (a.eval(f, &env(px + h, py)) - a.eval(f, &env(px - h, py))) / (2.0 * h);
        let fd_y = (a.eval(f, &env(px, py + h)) - a.eval(f, &env(px, py - h))) / (2.0 * h);
        let gx = a.eval(dfx, &env(px, py));
        let gy = a.eval(dfy, &env(px, py));
        assert!(
            (gx - fd_x).abs() <= 1e-7 * (1.0 + gx.abs()),
            "∂x at ({px},{py}): {gx} vs {fd_x}"
        );
        assert!(
            (gy - fd_y).abs() <= 1e-7 * (1.0 + gy.abs()),
            "∂y at ({px},{py}): {gy} vs {fd_y}"
        );
    }
}

#[test]
fn hash_consing_shares_and_memoises() {
    let (mut a, v) = setup();
    let s1 = a.sin(v.x);
    let n = a.len();
    let s2 = a.sin(v.x);
    assert_eq!(s1, s2);
    assert_eq!(a.len(), n, "an existing node is not created again");
    let d1 = a.diff(s1, v.sx);
    let n = a.len();
    let d2 = a.diff(s1, v.sx);
    assert_eq!(d1, d2);
    assert_eq!(a.len(), n, "a derivative is memoised");
}

#[test]
fn substitution_rebuilds_canonically() {
    let (mut a, v) = setup();
    let xy = a.mul2(v.x, v.y);
    let f = a.add2(xy, v.z);
    let zero = a.zero();
    let map = [(v.sx, zero)].into_iter().collect();
    assert_eq!(a.subst(f, &map), v.z);
}

#[test]
fn children_precede_parents() {
    let (mut a, v) = setup();
    let xy = a.mul2(v.x, v.y);
    let s = a.sin(xy);
    let f = a.add2(s, v.z);
    let _ = a.diff(f, v.sx);
    for i in 0..a.len() {
        let id = Id(i as u32);
        for c in a.node(id).children() {
            assert!(c < id, "child {c:?} of {id:?}");
        }
    }
}

/// The cancellation rule distributes only where a term cancels:
/// `a · (b + c)` stays one product.
#[test]
fn products_with_sums_stay_factored_without_cancellation() {
    let (mut a, v) = setup();
    let s = a.add2(v.y, v.z);
    let p = a.mul2(v.x, s);
    assert!(matches!(a.node(p), Node::Mul(_)));
}
