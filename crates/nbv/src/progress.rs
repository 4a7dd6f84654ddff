//! Progress reporting for long rankings and selections.
//!
//! Workers count the views they finish locally and add to one shared atomic
//! counter once per [`PROGRESS_CHUNK_VIEWS`] views, so reporting costs no lock
//! per view and the results do not depend on whether a callback is given.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Views a worker scores between two updates of the shared progress counter
/// (one atomic add and one non-blocking lock attempt per chunk, never per
/// view). 32 views of 1000 points are about 0.3 ms of work on one core, so a
/// bar fed from this moves smoothly while the bookkeeping stays far below
/// the cost of the views themselves.
pub const PROGRESS_CHUNK_VIEWS: usize = 32;

/// How far a ranking or selection has got: `done` of `total` views scored.
///
/// A progress callback (`&(dyn Fn(Progress) + Sync)`, see
/// [`ViewProblem::rank_with_progress`](crate::problem::ViewProblem::rank_with_progress)) is called from whichever thread
/// finishes a chunk of [`PROGRESS_CHUNK_VIEWS`] views, never by two threads
/// at once, with `done` strictly increasing from call to call; the last call
/// has `done == total` (unless the run fails).
///
/// ```
/// use nbv::progress::Progress;
/// let p = Progress { done: 250, total: 1000 };
/// approx::assert_relative_eq!(p.fraction(), 0.25);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Progress {
    /// Views scored so far.
    pub done: usize,
    /// Views to score in all.
    pub total: usize,
}

impl Progress {
    /// `done / total` in `[0, 1]` (1 when `total` is 0).
    ///
    /// ```
    /// use nbv::progress::Progress;
    /// approx::assert_relative_eq!(Progress { done: 3, total: 4 }.fraction(), 0.75);
    /// approx::assert_relative_eq!(Progress { done: 0, total: 0 }.fraction(), 1.0);
    /// ```
    pub fn fraction(&self) -> f64 {
        if self.total == 0 {
            1.0
        } else {
            self.done as f64 / self.total as f64
        }
    }
}

/// The shared side of progress reporting: a lock-free counter of finished
/// views and the callback, guarded so that it sees strictly increasing
/// counts and is never entered by two threads at once.
pub(crate) struct ProgressCounter<'a> {
    callback: &'a (dyn Fn(Progress) + Sync),
    total: usize,
    done: AtomicUsize,
    /// The last `done` handed to the callback.
    reported: Mutex<usize>,
}

impl<'a> ProgressCounter<'a> {
    pub(crate) fn new(callback: &'a (dyn Fn(Progress) + Sync), total: usize) -> Self {
        Self {
            callback,
            total,
            done: AtomicUsize::new(0),
            reported: Mutex::new(0),
        }
    }

    /// A per-worker tally that adds to this counter once per chunk.
    pub(crate) fn tally(&self) -> ProgressTally<'_, 'a> {
        ProgressTally {
            counter: self,
            pending: 0,
        }
    }

    /// Adds `views` finished views and reports, unless another thread is
    /// reporting right now (its successor, or [`ProgressCounter::finish`],
    /// will report this count).
    fn add(&self, views: usize) {
        self.done.fetch_add(views, Ordering::Relaxed);
        if let Ok(mut reported) = self.reported.try_lock() {
            self.report(&mut reported);
        }
    }

    /// Reports the final count; call after every worker has finished.
    pub(crate) fn finish(&self) {
        let mut reported = match self.reported.lock() {
            Ok(guard) => guard,
            Err(poisoned) => poisoned.into_inner(),
        };
        self.report(&mut reported);
    }

    fn report(&self, reported: &mut usize) {
        // Loads made under the lock see the counter's values in order, so
        // the callback sees strictly increasing counts.
        let done = self.done.load(Ordering::Relaxed).min(self.total);
        if done > *reported {
            *reported = done;
            (self.callback)(Progress {
                done,
                total: self.total,
            });
        }
    }
}

/// One worker's finished views not yet added to the shared counter; the
/// remainder is added when the tally is dropped (end of a rayon split).
pub(crate) struct ProgressTally<'c, 'a> {
    counter: &'c ProgressCounter<'a>,
    pending: usize,
}

impl ProgressTally<'_, '_> {
    /// Counts one finished view.
    #[inline]
    pub(crate) fn tick(&mut self) {
        self.pending += 1;
        if self.pending == PROGRESS_CHUNK_VIEWS {
            self.counter.add(self.pending);
            self.pending = 0;
        }
    }
}

impl Drop for ProgressTally<'_, '_> {
    fn drop(&mut self) {
        // Never call back into user code while unwinding from a panic.
        if self.pending > 0 && !std::thread::panicking() {
            self.counter.add(self.pending);
        }
    }
}
