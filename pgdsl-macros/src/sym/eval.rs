//! Numerical evaluation: the expansion folds constant expressions with it
//! (`synth::Constant`), tests check identities with it (the product evaluates the
//! emitted Rust).

use std::collections::HashMap;
use std::f64::consts::PI;

use super::{Arena, Callee, Cmp, Func, Id, Node, Sym};

/// Values of the symbols and opaque functions.
pub trait Env {
    fn sym(&self, s: Sym) -> f64;
    fn call(&self, callee: Callee, x: f64) -> f64 {
        let _ = (callee, x);
        f64::NAN
    }
}

impl<F: Fn(Sym) -> f64> Env for F {
    fn sym(&self, s: Sym) -> f64 {
        self(s)
    }
}

impl Arena {
    pub fn eval(&self, id: Id, env: &dyn Env) -> f64 {
        let mut memo = HashMap::new();
        self.eval_memo(id, env, &mut memo)
    }

    fn eval_memo(&self, id: Id, env: &dyn Env, memo: &mut HashMap<Id, f64>) -> f64 {
        if let Some(&v) = memo.get(&id) {
            return v;
        }
        let v = match self.node(id) {
            Node::Num(r) => r.to_f64(),
            Node::Pi => PI,
            Node::Sym(s) => env.sym(*s),
            Node::Add(ts) => ts.iter().map(|&t| self.eval_memo(t, env, memo)).sum(),
            Node::Mul(fs) => fs.iter().map(|&f| self.eval_memo(f, env, memo)).product(),
            Node::Pow(b, e) => {
                let b = self.eval_memo(*b, env, memo);
                if e.is_integer() {
                    b.powi(e.num() as i32)
                } else if *e == super::Rational::HALF {
                    b.sqrt()
                } else {
                    b.powf(e.to_f64())
                }
            }
            Node::Func(f, a) => {
                let a = self.eval_memo(*a, env, memo);
                match f {
                    Func::Sin => a.sin(),
                    Func::Cos => a.cos(),
                    Func::Exp => a.exp(),
                    Func::Ln => a.ln(),
                    Func::Abs => a.abs(),
                    Func::Sign => {
                        if a > 0.0 {
                            1.0
                        } else if a < 0.0 {
                            -1.0
                        } else {
                            0.0
                        }
                    }
                }
            }
            Node::Select {
                cmp,
                lhs,
                rhs,
                then,
                otherwise,
            } => {
                let l = self.eval_memo(*lhs, env, memo);
                let r = self.eval_memo(*rhs, env, memo);
                let holds = match cmp {
                    Cmp::Lt => l < r,
                    Cmp::Le => l <= r,
                };
                self.eval_memo(if holds { *then } else { *otherwise }, env, memo)
            }
            Node::Poly(x, cs) => {
                let x = self.eval_memo(*x, env, memo);
                cs.iter().rev().fold(0.0, |acc, c| acc * x + c.to_f64())
            }
            Node::Call(c, a) => {
                let a = self.eval_memo(*a, env, memo);
                env.call(*c, a)
            }
        };
        memo.insert(id, v);
        v
    }
}
