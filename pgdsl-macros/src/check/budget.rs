//! The expansion budget: how many arithmetic operations the generated code
//! may have before the macro refuses to emit it.
//!
//! Backstepping differentiates each virtual control once more per level,
//! so a chain whose nonlinearity survives the recursion grows by a roughly
//! constant factor per level (README, "Growth"): a sin-type bound at r = 5
//! emits 46,192 operations (both forms of every law and the coefficient
//! evaluation, `crate::partial`), at r = 8 several hundred thousand after
//! minutes of expansion. The default admits every shipped model (the
//! largest, `ChainR4`, emits 46,200) and the pinned growth tables with room
//! to spare, and refuses the runaway cases while they are still cheap to stop.
//! A declaration that means it raises the budget with `budget = N;`.

use proc_macro2::Span;
use syn::Ident;

/// Operations admitted when the declaration says nothing: a little over
/// twice the largest pinned expansion (sin-type bound, r = 5).
pub const DEFAULT_OPS: usize = 100_000;

/// The budget is checked twice: on the operations of each function's
/// distinct nodes before sharing and printing (`emit::cse::distinct_ops`),
/// which costs one pass over the DAG, and on the emitted count at the end.
/// The first count exceeds the second, sharing saves operations, but by
/// less than this factor on every shipped model and pinned family (the test
/// `the_estimate_bounds_the_emitted_count`): an estimate above this many
/// times the budget means the emitted code would be over it too.
pub const ESTIMATE_SLACK: usize = 2;

#[derive(Clone, Copy, Debug)]
pub struct Budget {
    pub ops: usize,
    /// The `budget = N;` literal, when declared; the span errors point at.
    pub span: Span,
    pub declared: bool,
}

impl Budget {
    pub fn new(name: &Ident, declared: Option<(Span, usize)>) -> Self {
        match declared {
            Some((span, ops)) => Budget {
                ops,
                span,
                declared: true,
            },
            None => Budget {
                ops: DEFAULT_OPS,
                span: name.span(),
                declared: false,
            },
        }
    }

    /// Refuses an expansion whose estimate is so far over the budget that
    /// the emitted code would be too, before sharing and printing it.
    pub fn check_estimate(&self, estimate: usize) -> syn::Result<()> {
        if estimate <= self.ops.saturating_mul(ESTIMATE_SLACK) {
            return Ok(());
        }
        Err(self.error(format!(
            "the expansion would emit about {estimate} operations (counted before sharing, which saves \
             less than half), more than {} of {} operations",
            self.origin(),
            self.ops
        )))
    }

    /// The emitted code has `ops` operations, more than the budget.
    pub fn over(&self, ops: usize) -> syn::Error {
        self.error(format!(
            "the expansion emits {ops} operations, more than {} of {} operations",
            self.origin(),
            self.ops
        ))
    }

    fn origin(&self) -> &'static str {
        if self.declared {
            "the declared budget"
        } else {
            "the default budget"
        }
    }

    fn error(&self, what: String) -> syn::Error {
        syn::Error::new(
            self.span,
            format!(
                "{what}; a chain whose nonlinearity survives the recursion grows about threefold \
                 per level: if this size is intended, raise the budget with `budget = N;` in the system"
            ),
        )
    }
}
