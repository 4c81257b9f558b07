//! Coefficients: the fixed expressions the state part reads, each evaluated
//! once (by the generated `new`) and named after what it is.

use std::collections::HashMap;

use crate::sym::{Arena, Id, Node, Rational, Sym};

/// A hoisted coefficient: its symbol in the state part, its fixed value,
/// its field name and what it is.
pub struct Coefficient {
    pub sym: Sym,
    pub value: Id,
    pub name: String,
    pub doc: String,
}

/// A coefficient as the state part uses it: `sign · symbol`, or a number.
pub enum Use {
    Number(Rational),
    /// `r · x`, `x` a free symbol (a parameter, a design value) or π, `r = ±1`,
    /// or a hoisted coefficient.
    Scaled(Rational, Id),
}

/// Where a coefficient is used, for its name and documentation.
pub struct Site<'a> {
    pub function: &'a str,
    /// The value whose term it multiplies (`xi_tilde_1`, `v_f`, …).
    pub owner: &'a str,
    pub kind: SiteKind,
}

pub enum SiteKind {
    /// The coefficient of a monomial (its factors: `delta`, `omega_sq`; none
    /// for the constant term).
    Term(Vec<String>),
    /// The whole value (a root that depends on fixed values only).
    Whole,
    /// A fixed operand of a function or a piecewise `if`.
    Operand,
}

#[derive(Default)]
pub struct Hoister {
    by_value: HashMap<Id, usize>,
    coefficients: Vec<Coefficient>,
    taken: HashMap<String, usize>,
}

impl Hoister {
    /// How the state part reads the fixed expression `c`: numbers, and a
    /// parameter or design value with sign ±1, stay as they are (they cost no
    /// operation); anything else is hoisted, its sign kept outside so that the
    /// state part subtracts instead of negating.
    pub fn use_of(&mut self, arena: &mut Arena, c: Id, site: &Site) -> Use {
        let (r, rest) = arena.split_coefficient(c);
        let Some(rest) = rest else {
            return Use::Number(r);
        };
        let free = matches!(arena.node(rest), Node::Sym(_) | Node::Pi);
        if free && (r.is_one() || r == Rational::MINUS_ONE) {
            return Use::Scaled(r, rest);
        }
        let (sign, value) = if r.is_negative() {
            (Rational::MINUS_ONE, arena.neg(c))
        } else {
            (Rational::ONE, c)
        };
        let sym = self.coefficient(arena, value, site);
        Use::Scaled(sign, arena.var(sym))
    }

    fn coefficient(&mut self, arena: &mut Arena, value: Id, site: &Site) -> Sym {
        // Canonical sums are unique, scaled sums are not (`2·(a + b)` is a
        // product, `2a + 2b` a sum): the sum constructor expands both alike.
        let key = arena.add(vec![value]);
        if let Some(&k) = self.by_value.get(&key) {
            return self.coefficients[k].sym;
        }
        let (base, doc) = describe(arena, value, site);
        let name = self.unique(base);
        let sym = arena.symbol(&name);
        self.by_value.insert(key, self.coefficients.len());
        self.coefficients.push(Coefficient {
            sym,
            value,
            name,
            doc,
        });
        sym
    }

    /// `name`, or `name_2`, `name_3`, … when taken.
    fn unique(&mut self, name: String) -> String {
        let n = self.taken.entry(name.clone()).or_insert(0);
        *n += 1;
        if *n == 1 {
            name
        } else {
            let candidate = format!("{name}_{n}");
            self.unique(candidate)
        }
    }

    pub fn into_coefficients(self) -> Vec<Coefficient> {
        self.coefficients
    }
}

/// A field name and a doc line for the coefficient `value` first used at `site`.
fn describe(arena: &Arena, value: Id, site: &Site) -> (String, String) {
    if let Node::Pow(b, e) = arena.node(value)
        && *e == Rational::MINUS_ONE
        && let Node::Sym(s) = arena.node(*b)
    {
        let s = arena.sym_name(*s);
        return (
            format!("inv_{s}"),
            format!("`1 / {s}`, stored so that the laws multiply instead of dividing."),
        );
    }
    let (owner, function) = (site.owner, site.function);
    let of = if owner == function {
        format!("`{owner}`")
    } else {
        format!("`{owner}` (`{function}`)")
    };
    match &site.kind {
        SiteKind::Whole => (
            owner.to_owned(),
            format!("{of}, which depends on parameters and design values only."),
        ),
        SiteKind::Operand => (
            format!("{owner}_operand"),
            format!("A parameter-only operand in {of}."),
        ),
        SiteKind::Term(m) if m.is_empty() => (format!("{owner}_0"), format!("The constant term of {of}.")),
        SiteKind::Term(m) => (
            format!("{owner}_{}", m.join("_")),
            format!("The coefficient of `{}` in {of}.", m.join("·")),
        ),
    }
}
