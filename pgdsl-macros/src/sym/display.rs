//! A plain infix rendering, for tests and diagnostics.

use super::{Arena, Callee, Cmp, Func, Id, Node};

impl Arena {
    pub fn show(&self, id: Id) -> String {
        match self.node(id) {
            Node::Num(r) => r.to_string(),
            Node::Pi => "pi".into(),
            Node::Sym(s) => self.sym_name(*s).to_owned(),
            Node::Add(ts) => {
                let parts: Vec<String> = ts.iter().map(|&t| self.show(t)).collect();
                format!("({})", parts.join(" + "))
            }
            Node::Mul(fs) => {
                let parts: Vec<String> = fs.iter().map(|&f| self.show(f)).collect();
                parts.join("*")
            }
            Node::Pow(b, e) => format!("{}^({})", self.show_atom(*b), e),
            Node::Func(f, a) => {
                let name = match f {
                    Func::Sin => "sin",
                    Func::Cos => "cos",
                    Func::Exp => "exp",
                    Func::Ln => "ln",
                    Func::Abs => "abs",
                    Func::Sign => "sign",
                };
                format!("{name}({})", self.show(*a))
            }
            Node::Select {
                cmp,
                lhs,
                rhs,
                then,
                otherwise,
            } => {
                let op = match cmp {
                    Cmp::Lt => "<",
                    Cmp::Le => "<=",
                };
                format!(
                    "if({} {op} {}, {}, {})",
                    self.show(*lhs),
                    self.show(*rhs),
                    self.show(*then),
                    self.show(*otherwise)
                )
            }
            Node::Poly(x, cs) => {
                let cs: Vec<String> = cs.iter().map(|c| c.to_string()).collect();
                format!("poly({}; {})", self.show(*x), cs.join(", "))
            }
            Node::Call(Callee::Phi(k), a) => format!("phi{k}({})", self.show(*a)),
        }
    }

    fn show_atom(&self, id: Id) -> String {
        match self.node(id) {
            Node::Mul(_) => format!("({})", self.show(id)),
            _ => self.show(id),
        }
    }
}
