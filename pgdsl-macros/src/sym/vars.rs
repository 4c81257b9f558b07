//! Which symbols an expression depends on.

use super::{Arena, Id, Node, Sym};

/// A set of symbols as a bitset.
#[derive(Clone, Default, PartialEq, Eq, Debug)]
pub struct VarSet(Vec<u64>);

impl VarSet {
    fn insert(&mut self, s: Sym) {
        let (w, b) = (s.index() / 64, s.index() % 64);
        if self.0.len() <= w {
            self.0.resize(w + 1, 0);
        }
        self.0[w] |= 1 << b;
    }

    fn union_with(&mut self, o: &VarSet) {
        if self.0.len() < o.0.len() {
            self.0.resize(o.0.len(), 0);
        }
        for (a, b) in self.0.iter_mut().zip(&o.0) {
            *a |= *b;
        }
    }

    pub fn contains(&self, s: Sym) -> bool {
        let (w, b) = (s.index() / 64, s.index() % 64);
        self.0.get(w).is_some_and(|x| x & (1 << b) != 0)
    }

    pub fn iter(&self) -> impl Iterator<Item = Sym> + '_ {
        self.0.iter().enumerate().flat_map(|(w, &bits)| {
            (0..64)
                .filter(move |b| bits & (1u64 << b) != 0)
                .map(move |b| Sym((w * 64 + b) as u32))
        })
    }
}

impl Arena {
    /// The symbols `id` depends on (memoised; children precede parents, so
    /// the memo fills in id order without recursion).
    pub fn vars(&mut self, id: Id) -> &VarSet {
        let start = self.vars_memo.len();
        if start <= id.index() {
            for i in start..=id.index() {
                let mut set = VarSet::default();
                match &self.nodes[i] {
                    Node::Sym(s) => set.insert(*s),
                    node => {
                        for c in node.children() {
                            let child = self.vars_memo[c.index()].as_ref().expect("child before parent");
                            set.union_with(child);
                        }
                    }
                }
                self.vars_memo.push(Some(set));
            }
        }
        self.vars_memo[id.index()].as_ref().expect("filled above")
    }

    pub fn depends_on(&mut self, id: Id, s: Sym) -> bool {
        self.vars(id).contains(s)
    }

    /// The symbols of `id`, in symbol order.
    pub fn free_syms(&mut self, id: Id) -> Vec<Sym> {
        self.vars(id).iter().collect()
    }
}
