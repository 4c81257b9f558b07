//! Long computations from Python: the work runs on a thread of its own with the GIL released,
//! while the calling thread reports progress (a Python callable, called on the caller's own
//! thread) and watches for Ctrl-C. On an interrupt (or an exception raised by the callback)
//! the work is asked to stop ([`Interrupt`]): what is under way finishes, nothing more starts,
//! and the call raises.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Duration;

use pyo3::prelude::*;
use systems::analysis::Interrupt;

use crate::errors::PgdslError;

/// How often the caller looks at the signals and the progress.
const POLL: Duration = Duration::from_millis(50);

/// Runs `job` (given the interrupt to obey and the progress to call once per unit done) on a
/// worker thread; `progress(done, total)` is called whenever the count moved.
pub fn interruptible<T: Send>(
    py: Python<'_>,
    total: usize,
    progress: Option<&Bound<'_, PyAny>>,
    job: impl FnOnce(&Interrupt, &(dyn Fn() + Sync)) -> T + Send,
) -> PyResult<T> {
    let interrupt = Interrupt::new();
    let done = AtomicUsize::new(0);
    let finished = AtomicBool::new(false);
    let caller = std::thread::current();
    std::thread::scope(|s| {
        let worker = s.spawn(|| {
            let out = job(&interrupt, &|| {
                done.fetch_add(1, Ordering::Relaxed);
            });
            finished.store(true, Ordering::Release);
            // Wakes the caller at once: a run of a few milliseconds costs no poll interval.
            caller.unpark();
            out
        });
        let mut reported = 0;
        let mut failure: Option<PyErr> = None;
        loop {
            let over = py.detach(|| {
                if !finished.load(Ordering::Acquire) {
                    std::thread::park_timeout(POLL);
                }
                finished.load(Ordering::Acquire)
            });
            if failure.is_none() {
                let now = done.load(Ordering::Relaxed);
                if now != reported {
                    reported = now;
                    if let Some(cb) = progress
                        && let Err(e) = cb.call1((now, total))
                    {
                        failure = Some(e);
                    }
                }
                if failure.is_none()
                    && let Err(e) = py.check_signals()
                {
                    failure = Some(e);
                }
                if failure.is_some() {
                    interrupt.request();
                }
            }
            if over {
                break;
            }
        }
        let out = py
            .detach(|| worker.join())
            .map_err(|_| PgdslError::new_err("internal error: the worker thread panicked"))?;
        match failure {
            Some(e) => Err(e),
            None => Ok(out),
        }
    })
}
