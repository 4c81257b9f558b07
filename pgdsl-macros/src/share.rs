//! Stage 6: sharing inside n-ary sums and products.
//!
//! Canonical sums are flat: `a + b + c` and `a + b + d` are two nodes with no
//! common child, so use-count CSE cannot share `a + b`. This stage finds
//! such pairs greedily (the classic pairwise extraction for n-ary operators):
//! repeatedly take the pair of operands that occurs in the most sums (or
//! products), make it a node of its own, and substitute it everywhere.
//! Pairs in sums are matched up to a scale, so `a + b` is also found inside
//! `−2a − 2b + c`. Each extraction saves one operation per occurrence after
//! the first, the loop ends when no pair occurs twice, and ties break by id:
//! bounded and deterministic (no saturation).
//!
//! It runs after all algebra: the nodes it builds are deliberately not
//! canonical (nested sums), so nothing differentiates or simplifies them.

use std::cmp::Reverse;
use std::collections::{BTreeMap, BTreeSet, HashMap, HashSet};

use crate::sym::{Arena, Id, Node, Rational};

/// Operand of a list: an arena node or an extracted pair.
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Debug)]
enum Item {
    Node(Id),
    Pair(usize),
}

/// A pair key: two operands and, for sums, the ratio of their coefficients.
type Key = (Item, Item, Rational);

/// A list entry: the coefficient (1 in products) and the operand.
type Operand = (Rational, Item);

#[derive(Clone, Copy, PartialEq, Eq)]
enum Op {
    Sum,
    Product,
}

struct Pair {
    op: Op,
    a: Item,
    b: Item,
    /// For sums: `a + ratio·b`.
    ratio: Rational,
}

/// One n-ary node's operand list: `(coefficient, operand)` for sums,
/// `(1, factor)` for products; `constant` is the numeric term or factor.
struct List {
    op: Op,
    constant: Option<Id>,
    items: Vec<Operand>,
}

/// The roots rewritten with shared pairs, and the map from old to new nodes
/// (so that names given to old nodes carry over).
pub fn share(arena: &mut Arena, roots: &[Id]) -> (Vec<Id>, HashMap<Id, Id>) {
    let (mut lists, cheap) = operand_lists(arena, roots);
    let pairs = extract_pairs(&mut lists, &cheap);
    // Rebuild, bottom-up, with the extracted pairs as nodes of their own.
    let mut memo: HashMap<Id, Id> = HashMap::new();
    let mut pair_ids: Vec<Option<Id>> = vec![None; pairs.len()];
    let new_roots = roots
        .iter()
        .map(|&r| rebuild(arena, r, &lists, &pairs, &mut memo, &mut pair_ids))
        .collect();
    (new_roots, memo)
}

/// The operand list of every sum and product reachable from `roots`, and
/// the cheap operands (symbols, powers of symbols) that products do not pair.
fn operand_lists(arena: &mut Arena, roots: &[Id]) -> (BTreeMap<Id, List>, HashSet<Id>) {
    let mut seen = HashSet::new();
    let mut stack = roots.to_vec();
    let mut nary = BTreeSet::new();
    while let Some(id) = stack.pop() {
        if !seen.insert(id) {
            continue;
        }
        let node = arena.node(id);
        if matches!(node, Node::Add(_) | Node::Mul(_)) {
            nary.insert(id);
        }
        stack.extend(node.children());
    }
    let mut lists: BTreeMap<Id, List> = BTreeMap::new();
    for &id in &nary {
        lists.insert(id, list_of(arena, id));
    }
    let cheap: HashSet<Id> = seen
        .iter()
        .copied()
        .filter(|&id| match arena.node(id) {
            Node::Sym(_) | Node::Pi => true,
            Node::Pow(b, _) => matches!(arena.node(*b), Node::Sym(_) | Node::Pi),
            _ => false,
        })
        .collect();
    (lists, cheap)
}

/// Lists longer than this take no part in the extraction: a list of n
/// operands has n(n − 1)/2 pairs, so a flat sum of 5,000 terms would cost
/// 12.5 million keys for a saving of a few operations. Sums and products
/// that the recursion builds stay well below it (the longest in the shipped
/// models and the pinned growth tables is far shorter, and their op counts
/// are unchanged by the bound).
const MAX_PAIRED_OPERANDS: usize = 256;

/// The greedy extraction: while some pair occurs in two lists or more, the
/// most frequent (ties by key) becomes an operand of its own in every list
/// that has it.
fn extract_pairs(lists: &mut BTreeMap<Id, List>, cheap: &HashSet<Id>) -> Vec<Pair> {
    // Pair occurrences: key → lists containing it.
    let mut occurs: HashMap<Key, BTreeSet<Id>> = HashMap::new();
    for (&lid, list) in lists.iter() {
        if list.items.len() > MAX_PAIRED_OPERANDS {
            continue;
        }
        for key in pairs_of(list, cheap) {
            occurs.entry(key).or_default().insert(lid);
        }
    }
    let mut queue: BTreeSet<(Reverse<usize>, Key)> = occurs
        .iter()
        .filter(|(_, ls)| ls.len() >= 2)
        .map(|(k, ls)| (Reverse(ls.len()), *k))
        .collect();
    let mut pairs: Vec<Pair> = Vec::new();
    while let Some((Reverse(count), key)) = queue.pop_first() {
        let current = occurs.get(&key).map_or(0, BTreeSet::len);
        if current != count {
            // Stale entry: requeue with the true count.
            if current >= 2 {
                queue.insert((Reverse(current), key));
            }
            continue;
        }
        let (a, b, ratio) = key;
        let op = lists[occurs[&key].first().expect("count ≥ 2")].op;
        let p = Item::Pair(pairs.len());
        pairs.push(Pair { op, a, b, ratio });
        let affected: Vec<Id> = occurs[&key].iter().copied().collect();
        for lid in affected {
            let list = lists.get_mut(&lid).expect("listed");
            substitute_pair(list, lid, (a, b), p, cheap, &mut occurs, &mut queue);
        }
        occurs.remove(&key);
    }
    pairs
}

/// Replaces the operands `a`, `b` of one list by the pair `p`, updating the
/// occurrence counts: only the pairs that involve `a` or `b` change — they
/// go, the pairs with `p` come.
fn substitute_pair(
    list: &mut List,
    lid: Id,
    (a, b): (Item, Item),
    p: Item,
    cheap: &HashSet<Id>,
    occurs: &mut HashMap<Key, BTreeSet<Id>>,
    queue: &mut BTreeSet<(Reverse<usize>, Key)>,
) {
    let Some(&(ca, _)) = list.items.iter().find(|(_, it)| *it == a) else {
        return;
    };
    let (gone, others): (Vec<Operand>, Vec<Operand>) =
        list.items.iter().partition(|(_, it)| *it == a || *it == b);
    let mut removed: Vec<Key> = Vec::new();
    for &x in &gone {
        for &y in others.iter().chain(gone.iter().filter(|g| g.1 > x.1)) {
            if let Some(k) = key_of(list.op, x, y, cheap) {
                removed.push(k);
            }
        }
    }
    let merged = (ca, p);
    let added: Vec<Key> = others
        .iter()
        .filter_map(|&y| key_of(list.op, merged, y, cheap))
        .collect();
    let mut items = others;
    items.push(merged);
    list.items = items;
    for k in removed {
        if let Some(set) = occurs.get_mut(&k) {
            set.remove(&lid);
            let n = set.len();
            if n >= 2 {
                queue.insert((Reverse(n), k));
            }
        }
    }
    for k in added {
        let set = occurs.entry(k).or_default();
        set.insert(lid);
        let n = set.len();
        if n >= 2 {
            queue.insert((Reverse(n), k));
        }
    }
}

/// A sum's terms as `(coefficient, rest)`; a product's factors.
fn list_of(arena: &mut Arena, id: Id) -> List {
    match arena.node(id).clone() {
        Node::Add(ts) => {
            let mut constant = None;
            let mut items = Vec::new();
            for t in ts.iter() {
                match arena.split_coefficient(*t) {
                    (_, None) => constant = Some(*t),
                    (c, Some(rest)) => items.push((c, Item::Node(rest))),
                }
            }
            List {
                op: Op::Sum,
                constant,
                items,
            }
        }
        Node::Mul(fs) => {
            let mut constant = None;
            let mut items = Vec::new();
            for f in fs.iter() {
                match arena.node(*f) {
                    Node::Num(_) => constant = Some(*f),
                    _ => items.push((Rational::ONE, Item::Node(*f))),
                }
            }
            List {
                op: Op::Product,
                constant,
                items,
            }
        }
        _ => unreachable!("only sums and products are listed"),
    }
}

fn pairs_of(list: &List, cheap: &HashSet<Id>) -> BTreeSet<Key> {
    let items = &list.items;
    let mut out = BTreeSet::new();
    for i in 0..items.len() {
        for j in i + 1..items.len() {
            if let Some(k) = key_of(list.op, items[i], items[j], cheap) {
                out.insert(k);
            }
        }
    }
    out
}

/// The key of a pair of operands, ordered; `None` for a product of two cheap
/// operands (`omega0 / h` reads better than a temporary for it).
fn key_of(op: Op, x: Operand, y: Operand, cheap: &HashSet<Id>) -> Option<Key> {
    let is_cheap = |it: Item| matches!(it, Item::Node(id) if cheap.contains(&id));
    if op == Op::Product && is_cheap(x.1) && is_cheap(y.1) {
        return None;
    }
    let (x, y) = if x.1 <= y.1 { (x, y) } else { (y, x) };
    let ratio = match op {
        Op::Sum => y.0.div(x.0).unwrap_or(Rational::ONE),
        Op::Product => Rational::ONE,
    };
    Some((x.1, y.1, ratio))
}

fn rebuild(
    arena: &mut Arena,
    id: Id,
    lists: &BTreeMap<Id, List>,
    pairs: &[Pair],
    memo: &mut HashMap<Id, Id>,
    pair_ids: &mut Vec<Option<Id>>,
) -> Id {
    if let Some(&n) = memo.get(&id) {
        return n;
    }
    let new = if let Some(list) = lists.get(&id) {
        let mut children = Vec::new();
        for &(c, item) in &list.items {
            let x = item_id(arena, item, lists, pairs, memo, pair_ids);
            children.push(match list.op {
                Op::Sum => scaled(arena, c, x),
                Op::Product => x,
            });
        }
        match (list.op, list.constant) {
            (Op::Product, Some(k)) => {
                let k = arena.as_num(k).expect("a product's constant is a number");
                fold_scaled_factors(arena, k, children)
            }
            (op, constant) => {
                children.splice(0..0, constant);
                nary(arena, op, children)
            }
        }
    } else {
        match arena.node(id).clone() {
            Node::Num(_) | Node::Pi | Node::Sym(_) => id,
            // The rest of a scaled term (`a·b` of `c·a·b`), created by the
            // listing itself: rebuilt child by child.
            Node::Add(xs) => {
                let xs: Vec<Id> = xs
                    .iter()
                    .map(|&x| rebuild(arena, x, lists, pairs, memo, pair_ids))
                    .collect();
                arena.raw(Node::Add(xs.into_boxed_slice()))
            }
            Node::Mul(xs) => {
                let xs: Vec<Id> = xs
                    .iter()
                    .map(|&x| rebuild(arena, x, lists, pairs, memo, pair_ids))
                    .collect();
                arena.raw(Node::Mul(xs.into_boxed_slice()))
            }
            Node::Pow(b, e) => {
                let b = rebuild(arena, b, lists, pairs, memo, pair_ids);
                arena.raw(Node::Pow(b, e))
            }
            Node::Func(f, a) => {
                let a = rebuild(arena, a, lists, pairs, memo, pair_ids);
                arena.raw(Node::Func(f, a))
            }
            Node::Call(c, a) => {
                let a = rebuild(arena, a, lists, pairs, memo, pair_ids);
                arena.raw(Node::Call(c, a))
            }
            Node::Poly(x, cs) => {
                let x = rebuild(arena, x, lists, pairs, memo, pair_ids);
                arena.raw(Node::Poly(x, cs))
            }
            Node::Select {
                cmp,
                lhs,
                rhs,
                then,
                otherwise,
            } => {
                let lhs = rebuild(arena, lhs, lists, pairs, memo, pair_ids);
                let rhs = rebuild(arena, rhs, lists, pairs, memo, pair_ids);
                let then = rebuild(arena, then, lists, pairs, memo, pair_ids);
                let otherwise = rebuild(arena, otherwise, lists, pairs, memo, pair_ids);
                arena.raw(Node::Select {
                    cmp,
                    lhs,
                    rhs,
                    then,
                    otherwise,
                })
            }
        }
    };
    memo.insert(id, new);
    new
}

fn item_id(
    arena: &mut Arena,
    item: Item,
    lists: &BTreeMap<Id, List>,
    pairs: &[Pair],
    memo: &mut HashMap<Id, Id>,
    pair_ids: &mut Vec<Option<Id>>,
) -> Id {
    match item {
        Item::Node(id) => rebuild(arena, id, lists, pairs, memo, pair_ids),
        Item::Pair(k) => {
            if let Some(id) = pair_ids[k] {
                return id;
            }
            let p = &pairs[k];
            let (op, a, b, ratio) = (p.op, p.a, p.b, p.ratio);
            let x = item_id(arena, a, lists, pairs, memo, pair_ids);
            let y = item_id(arena, b, lists, pairs, memo, pair_ids);
            let id = match op {
                Op::Sum => {
                    let y = scaled(arena, ratio, y);
                    nary(arena, op, vec![x, y])
                }
                Op::Product => nary(arena, op, vec![x, y]),
            };
            pair_ids[k] = Some(id);
            id
        }
    }
}

/// `c · Π factors`, where a factor that became `c'·t` (a sum whose terms
/// all shared one pair, `2a + 2b = 2·(a + b)`) gives its `c'` to the
/// coefficient: `½ · h · (2·t) = h · t`. Only where there is a coefficient
/// (a product's constant, a sum term's scale): there the fold is exact and
/// saves a multiplication; elsewhere `c'·t` may be shared, and stays one node.
fn fold_scaled_factors(arena: &mut Arena, c: Rational, factors: Vec<Id>) -> Id {
    let mut coef = c;
    let mut out = Vec::new();
    for f in factors {
        if let Node::Mul(fs) = arena.node(f).clone()
            && let Some(c) = arena.as_num(fs[0])
            && let Ok(folded) = coef.mul(c)
        {
            coef = folded;
            out.extend(fs[1..].iter().copied());
        } else {
            out.push(f);
        }
    }
    let mut out = merge_repeated(arena, out);
    if !coef.is_one() {
        let k = arena.num(coef);
        out.insert(0, k);
    }
    nary(arena, Op::Product, out)
}

/// `a · b · a = a² · b`: a factor spliced in by the fold may repeat one
/// already there.
fn merge_repeated(arena: &mut Arena, factors: Vec<Id>) -> Vec<Id> {
    let mut counts: Vec<(Id, i128)> = Vec::new();
    for f in factors {
        match counts.iter_mut().find(|(g, _)| *g == f) {
            Some((_, n)) => *n += 1,
            None => counts.push((f, 1)),
        }
    }
    counts
        .into_iter()
        .map(|(f, n)| {
            if n == 1 {
                f
            } else {
                arena.raw(Node::Pow(f, Rational::int(n)))
            }
        })
        .collect()
}

/// `c·x` as a raw product (`x` itself when `c = 1`), products kept flat:
/// `c·(a·b)` is the product `c·a·b`.
fn scaled(arena: &mut Arena, c: Rational, x: Id) -> Id {
    if c.is_one() {
        return x;
    }
    let factors = match arena.node(x).clone() {
        Node::Mul(fs) if !matches!(arena.node(fs[0]), Node::Num(_)) => fs.to_vec(),
        _ => vec![x],
    };
    fold_scaled_factors(arena, c, factors)
}

fn nary(arena: &mut Arena, op: Op, children: Vec<Id>) -> Id {
    match children.len() {
        0 => match op {
            Op::Sum => arena.zero(),
            Op::Product => arena.one(),
        },
        1 => children[0],
        _ => arena.raw(match op {
            Op::Sum => Node::Add(children.into_boxed_slice()),
            Op::Product => Node::Mul(children.into_boxed_slice()),
        }),
    }
}
