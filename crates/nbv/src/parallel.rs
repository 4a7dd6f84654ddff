//! How many threads ranking and selection use ([`Parallelism`]), and the
//! helpers they share: a local thread pool of the requested size, and an
//! evaluation of every view collected in input order, so a parallel run is
//! bit-identical to a serial one.

use std::num::NonZeroUsize;

use rayon::prelude::*;

use crate::NbvError;
use crate::progress::{ProgressCounter, ProgressTally};

/// How many threads a ranking or selection runs on. Results never depend on it.
///
/// ```
/// use std::num::NonZeroUsize;
/// use nbv::parallel::Parallelism;
/// assert_eq!(Parallelism::default(), Parallelism::Available);
/// assert!(Parallelism::Serial.is_serial());
/// // One thread is the serial path.
/// assert!(Parallelism::threads(1).is_serial());
/// assert_eq!(Parallelism::threads(4), Parallelism::Threads(NonZeroUsize::new(4).unwrap()));
/// assert_eq!(Parallelism::threads(0), Parallelism::Available);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Parallelism {
    /// rayon's global pool: every core (or `RAYON_NUM_THREADS`).
    #[default]
    Available,
    /// On the calling thread, without rayon.
    Serial,
    /// A local pool of exactly this many threads; one thread is [`Parallelism::Serial`].
    Threads(NonZeroUsize),
}

impl Parallelism {
    /// `n` threads: [`Parallelism::Threads`], with 0 meaning every core
    /// ([`Parallelism::Available`], as rayon's `num_threads(0)`).
    pub fn threads(n: usize) -> Self {
        NonZeroUsize::new(n).map_or(Self::Available, Self::Threads)
    }

    /// From an optional thread count, as the command line's `--threads` gives it:
    /// `None` is [`Parallelism::Available`], `Some(n)` is [`Parallelism::threads`].
    ///
    /// ```
    /// use nbv::parallel::Parallelism;
    /// assert_eq!(Parallelism::from_count(None), Parallelism::Available);
    /// assert!(Parallelism::from_count(Some(1)).is_serial());
    /// ```
    pub fn from_count(threads: Option<usize>) -> Self {
        threads.map_or(Self::Available, Self::threads)
    }

    /// Whether the work runs on the calling thread only.
    pub fn is_serial(&self) -> bool {
        match self {
            Self::Serial => true,
            Self::Threads(n) => n.get() == 1,
            Self::Available => false,
        }
    }

    /// How many threads a run with this parallelism uses: 1 serially, `n` for a pool of
    /// `n`, and the size of rayon's global pool (every core, or `RAYON_NUM_THREADS`) for
    /// [`Parallelism::Available`].
    ///
    /// ```
    /// use nbv::parallel::Parallelism;
    /// assert_eq!(Parallelism::Serial.thread_count(), 1);
    /// assert_eq!(Parallelism::threads(3).thread_count(), 3);
    /// assert_eq!(Parallelism::Available.thread_count(), rayon::current_num_threads());
    /// ```
    pub fn thread_count(&self) -> usize {
        match self {
            Self::Serial => 1,
            Self::Threads(n) => n.get(),
            Self::Available => rayon::current_num_threads(),
        }
    }

    /// The thread count of a local pool, if this asks for one (two or more threads).
    ///
    /// ```
    /// use nbv::parallel::Parallelism;
    /// assert_eq!(Parallelism::threads(3).pool_size(), Some(3));
    /// assert_eq!(Parallelism::Available.pool_size(), None);
    /// assert_eq!(Parallelism::threads(1).pool_size(), None);
    /// ```
    pub fn pool_size(&self) -> Option<usize> {
        match self {
            Self::Threads(n) if n.get() >= 2 => Some(n.get()),
            _ => None,
        }
    }
}

/// Runs `f` with the requested parallelism: in a local pool of `n ≥ 2`
/// threads, otherwise directly (rayon's global pool, or the serial code
/// paths).
pub(crate) fn with_threads<R: Send>(
    parallelism: Parallelism,
    f: impl FnOnce() -> R + Send,
) -> Result<R, NbvError> {
    parallelism.install(f)
}

impl Parallelism {
    /// Runs `f` in a local rayon pool of this many threads when this asks for two or
    /// more ([`Parallelism::pool_size`]), otherwise directly on the caller's thread (so
    /// rayon work inside `f` uses the current pool). Inside `f`, rank or select with
    /// [`Parallelism::Available`] to use the pool built here instead of a second one:
    /// that is how a caller runs its own parallel preparation and the ranking in one
    /// pool.
    ///
    /// Errors: [`NbvError::ThreadPool`] when the pool cannot be built.
    ///
    /// ```
    /// use nbv::parallel::Parallelism;
    /// let threads = Parallelism::threads(2).install(rayon::current_num_threads)?;
    /// assert_eq!(threads, 2);
    /// assert_eq!(Parallelism::Serial.install(|| 7)?, 7);
    /// # Ok::<(), nbv::NbvError>(())
    /// ```
    pub fn install<R: Send>(self, f: impl FnOnce() -> R + Send) -> Result<R, NbvError> {
        Ok(self.local_pool()?.install(f))
    }

    /// The local pool this asks for ([`Parallelism::pool_size`]), built once so that a
    /// caller can run several steps in it: each [`LocalPool::install`] runs in the same
    /// threads, without building a pool per step. With no local pool (serial, or rayon's
    /// global pool) `install` runs on the caller's thread.
    ///
    /// Between the steps the caller's own thread can do the serial work, so that what it
    /// allocates and frees stays in its own allocator arena: a 10 000-view problem built and
    /// dropped on a pool worker made that worker's arena return its memory to the system on
    /// every call, and the next call's results paid about 1200 page faults (2.4 ms) to get
    /// it back (`docs/python.md`).
    ///
    /// Errors: [`NbvError::ThreadPool`] when the pool cannot be built.
    ///
    /// ```
    /// use nbv::parallel::Parallelism;
    /// let pool = Parallelism::threads(2).local_pool()?;
    /// assert_eq!(pool.install(rayon::current_num_threads), 2);
    /// // A second step in the same two threads.
    /// assert!(pool.install(|| rayon::current_thread_index().is_some()));
    /// assert_eq!(Parallelism::Serial.local_pool()?.install(|| 7), 7);
    /// # Ok::<(), nbv::NbvError>(())
    /// ```
    pub fn local_pool(self) -> Result<LocalPool, NbvError> {
        let pool = match self.pool_size() {
            Some(n) => Some(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .map_err(|source| NbvError::ThreadPool { threads: n, source })?,
            ),
            None => None,
        };
        Ok(LocalPool { pool })
    }
}

/// A local rayon pool of the size a [`Parallelism`] asks for, or none (serial, or rayon's
/// global pool): see [`Parallelism::local_pool`].
#[derive(Debug)]
pub struct LocalPool {
    pool: Option<rayon::ThreadPool>,
}

impl LocalPool {
    /// Runs `f` in the pool (rayon work inside `f` uses it), or on the caller's thread
    /// when there is no local pool.
    pub fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        match &self.pool {
            Some(pool) => pool.install(f),
            None => f(),
        }
    }
}

/// `eval(0..n)` collected in input order, serially or on the current rayon
/// pool, with optional progress reporting: only views evaluated without an
/// error count as done, and the final count is reported on success.
pub(crate) fn evaluate_all<T, F>(
    n: usize,
    parallel: bool,
    progress: Option<&ProgressCounter<'_>>,
    eval: F,
) -> Result<Vec<T>, NbvError>
where
    T: Send,
    F: Fn(usize) -> Result<T, NbvError> + Sync,
{
    // Collected into vectors sized once: collecting `Result`s grows a vector by
    // doubling (its size hint is 0), and each regrowth of a megabyte-sized buffer
    // writes, and on a fresh heap faults in, new pages.
    let values = match (parallel, progress) {
        (true, None) => {
            let all: Vec<Result<T, NbvError>> = (0..n).into_par_iter().map(&eval).collect();
            let mut values = Vec::with_capacity(n);
            for value in all {
                values.push(value?);
            }
            values
        }
        (false, None) => {
            let mut values = Vec::with_capacity(n);
            for index in 0..n {
                values.push(eval(index)?);
            }
            values
        }
        (parallel, Some(counter)) => {
            // Only views evaluated without an error count as done.
            let counted = |tally: &mut ProgressTally<'_, '_>, index: usize| {
                let value = eval(index);
                if value.is_ok() {
                    tally.tick();
                }
                value
            };
            if parallel {
                (0..n)
                    .into_par_iter()
                    .map_init(|| counter.tally(), counted)
                    .collect::<Result<_, _>>()?
            } else {
                let mut tally = counter.tally();
                let values = (0..n)
                    .map(|index| counted(&mut tally, index))
                    .collect::<Result<_, _>>()?;
                drop(tally);
                values
            }
        }
    };
    if let Some(counter) = progress {
        counter.finish();
    }
    Ok(values)
}
