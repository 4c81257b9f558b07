//! Progress of a sweep or a screening on standard error: before the first cell (or
//! contingency), how many it will run and how many simulations; once the first are done, the
//! estimated total time from their timing; then a bar on a terminal, or a line per
//! [`LINE_EVERY_PERCENT`] % when standard error is a file or a pipe (CI logs, `2> log`), so a
//! run of hours is never silent.

use std::io::IsTerminal;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Spacing of the progress lines written when standard error is not a terminal.
const LINE_EVERY_PERCENT: usize = 5;

/// What a sweep will run, for the first line.
pub struct Plan<'a> {
    /// `sweep`, `screen`: the first word of every line.
    pub task: &'a str,
    pub name: &'a str,
    /// What is counted: singular, plural, either: `("cell", "cells", "cell(s)")`.
    pub unit: (&'a str, &'a str, &'a str),
    pub cells: usize,
    /// Simulations per cell, at most (1 for a stability sweep; a CCT's scan and bisection).
    pub runs_per_cell: usize,
    pub threads: usize,
}

/// The progress of one sweep; [`Progress::cell_done`] may be called from any thread.
pub struct Progress {
    /// `sweep <name>` / `screen <name>`.
    name: String,
    /// The unit counted: plural, and either.
    units: String,
    units_either: String,
    total: usize,
    started: Instant,
    done: AtomicUsize,
    /// Cells after which the estimate is printed: the first batch, one per thread.
    estimate_at: usize,
    /// The bar on a terminal; `None` writes lines.
    bar: Option<ProgressBar>,
    /// The next percentage at which a line is written (no bar).
    next_line: Mutex<usize>,
}

impl Progress {
    /// Prints the plan and starts the clock.
    pub fn start(plan: &Plan<'_>) -> Self {
        let runs = plan.cells.saturating_mul(plan.runs_per_cell);
        let runs = if plan.runs_per_cell == 1 {
            format!("{runs} simulation(s)")
        } else {
            format!(
                "at most {runs} simulations ({} per {})",
                plan.runs_per_cell, plan.unit.0
            )
        };
        let name = format!("{} {}", plan.task, plan.name);
        eprintln!(
            "{name}: {} {}, {runs}, on {} thread(s)",
            plan.cells, plan.unit.1, plan.threads
        );
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::with_draw_target(Some(plan.cells as u64), ProgressDrawTarget::stderr());
            bar.set_style(
                ProgressStyle::with_template(&format!(
                    "{{prefix}} [{{bar:40}}] {{pos}}/{{len}} {}, {{elapsed}} elapsed, ~{{eta}} left",
                    plan.unit.1
                ))
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
            );
            bar.set_prefix(plan.name.to_string());
            bar
        });
        Progress {
            name,
            units: plan.unit.1.to_string(),
            units_either: plan.unit.2.to_string(),
            total: plan.cells,
            started: Instant::now(),
            done: AtomicUsize::new(0),
            estimate_at: plan.threads.clamp(1, plan.cells.max(1)),
            bar,
            next_line: Mutex::new(LINE_EVERY_PERCENT),
        }
    }

    /// One more cell is done.
    pub fn cell_done(&self) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        let elapsed = self.started.elapsed();
        if done == self.estimate_at && done < self.total {
            let total = elapsed.mul_f64(self.total as f64 / done as f64);
            self.say(format!(
                "{}: estimated {} in all (from the first {done} {} in {})",
                self.name,
                human(total),
                self.units_either,
                human(elapsed)
            ));
        }
        match &self.bar {
            Some(bar) => bar.inc(1),
            None => self.line(done, elapsed),
        }
    }

    /// A line at every [`LINE_EVERY_PERCENT`] % crossed (one line for several crossed at once).
    fn line(&self, done: usize, elapsed: Duration) {
        let percent = done * 100 / self.total.max(1);
        let Ok(mut next) = self.next_line.lock() else {
            return;
        };
        if percent < *next {
            return;
        }
        *next = (percent / LINE_EVERY_PERCENT + 1) * LINE_EVERY_PERCENT;
        let left = elapsed.mul_f64((self.total - done.min(self.total)) as f64 / done as f64);
        eprintln!(
            "{}: {done}/{} {} ({percent} %), {} elapsed, ~{} left",
            self.name,
            self.total,
            self.units,
            human(elapsed),
            human(left)
        );
    }

    fn say(&self, text: String) {
        match &self.bar {
            Some(bar) => bar.println(text),
            None => eprintln!("{text}"),
        }
    }

    /// Clears the bar (the lines stay).
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

/// `12.3 s`, `4.2 min`, `2.1 h`.
fn human(d: Duration) -> String {
    let s = d.as_secs_f64();
    if s < 60.0 {
        format!("{s:.1} s")
    } else if s < 3600.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}
