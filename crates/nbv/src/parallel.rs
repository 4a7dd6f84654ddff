//! How many threads ranking and selection use ([`Parallelism`]), and the
//! helpers they share: a local thread pool of the requested size, and an
//! evaluation of every view collected in input order, so a parallel run is
//! bit-identical to a serial one.

use std::num::NonZeroUsize;
use std::sync::{Arc, Mutex, PoisonError};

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

    /// The local pool this asks for ([`Parallelism::pool_size`]), so that a caller can run
    /// several steps in it: each [`LocalPool::install`] runs in the same threads. With no
    /// local pool (serial, or rayon's global pool) `install` runs on the caller's thread.
    ///
    /// A pool of each size is built on first use and kept for the life of the process (at
    /// most [`CACHED_POOLS`] sizes), as rayon keeps its global pool: building one per call
    /// started two threads for every ranking, and each new worker's allocator arena faulted
    /// its pages in again (about 800 page faults per 10 000-view ranking on 2 threads,
    /// `docs/python.md`). In a process forked from one that had pools, the pools are built
    /// anew (a fork copies the pool but not its threads).
    ///
    /// Between the steps the caller's own thread can do the serial work, so that what it
    /// allocates and frees stays in its own allocator arena: a 10 000-view problem built and
    /// dropped on a pool worker made that worker's arena return its memory to the system on
    /// every call, and the next call's results paid about 1200 page faults (2.4 ms) to get
    /// it back.
    ///
    /// Errors: [`NbvError::ThreadPool`] when the pool cannot be built.
    ///
    /// ```
    /// use nbv::parallel::Parallelism;
    /// let pool = Parallelism::threads(2).local_pool()?;
    /// assert_eq!(pool.install(rayon::current_num_threads), 2);
    /// // A second step in the same two threads.
    /// assert!(pool.install(|| rayon::current_thread_index().is_some()));
    /// // A second request for two threads gets the same pool: the same worker threads,
    /// // listed by `broadcast` in their index order.
    /// let workers = || rayon::broadcast(|_| std::thread::current().id());
    /// let again = Parallelism::threads(2).local_pool()?;
    /// assert_eq!(pool.install(workers), again.install(workers));
    /// assert_ne!(pool.install(workers), Parallelism::threads(3).local_pool()?.install(workers));
    /// assert_eq!(Parallelism::Serial.local_pool()?.install(|| 7), 7);
    /// # Ok::<(), nbv::NbvError>(())
    /// ```
    pub fn local_pool(self) -> Result<LocalPool, NbvError> {
        let pool = match self.pool_size() {
            Some(n) => Some(shared_pool(n)?),
            None => None,
        };
        Ok(LocalPool { pool })
    }
}

/// How many pool sizes [`Parallelism::local_pool`] keeps; asking for a further size drops
/// the pool asked for least recently (its threads end once no caller holds it).
pub const CACHED_POOLS: usize = 4;

/// The pools [`Parallelism::local_pool`] keeps, most recently asked for last, and the
/// process they were built in (generic over the pool so that the rule is tested alone).
struct PoolCache<P> {
    process: u32,
    pools: Vec<(usize, P)>,
}

impl<P: Clone> PoolCache<P> {
    const fn new() -> Self {
        Self {
            process: 0,
            pools: Vec::new(),
        }
    }

    /// The kept pool of `n` threads in process `process`, made by `build` if there is none.
    fn get<E>(
        &mut self,
        n: usize,
        process: u32,
        build: impl FnOnce(usize) -> Result<P, E>,
    ) -> Result<P, E> {
        if self.process != process {
            // A forked child (or the first call): the pools listed, if any, are copies
            // whose threads stayed in the parent. Dropping one would signal a registry
            // with no threads behind it, so they are leaked instead (a few hundred bytes).
            for stale in self.pools.drain(..) {
                std::mem::forget(stale);
            }
            self.process = process;
        }
        if let Some(at) = self.pools.iter().position(|(size, _)| *size == n) {
            let entry = self.pools.remove(at);
            let pool = entry.1.clone();
            self.pools.push(entry);
            return Ok(pool);
        }
        let pool = build(n)?;
        if self.pools.len() >= CACHED_POOLS {
            self.pools.remove(0);
        }
        self.pools.push((n, pool.clone()));
        Ok(pool)
    }
}

static POOLS: Mutex<PoolCache<Arc<rayon::ThreadPool>>> = Mutex::new(PoolCache::new());

/// The kept pool of `n` threads, built if there is none.
fn shared_pool(n: usize) -> Result<Arc<rayon::ThreadPool>, NbvError> {
    // A panic while the lock was held left the list whole (every change is one push or
    // remove), so a poisoned lock is safe to use.
    let mut cache = POOLS.lock().unwrap_or_else(PoisonError::into_inner);
    cache.get(n, std::process::id(), |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map(Arc::new)
            .map_err(|source| NbvError::ThreadPool { threads: n, source })
    })
}

/// A local rayon pool of the size a [`Parallelism`] asks for, or none (serial, or rayon's
/// global pool): see [`Parallelism::local_pool`].
#[derive(Debug)]
pub struct LocalPool {
    pool: Option<Arc<rayon::ThreadPool>>,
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

/// `eval(0..n)` collected in input order: serially on this thread (`pool` `None`), or in
/// `pool` (its [`LocalPool::install`]: a kept local pool, or the current rayon pool), with
/// optional progress reporting: only views evaluated without an error count as done, and
/// the final count is reported on success.
///
/// Without progress reporting only the parallel map runs in the pool, and it writes the
/// values straight into one buffer allocated on this thread; a failed view leaves
/// `placeholder()` in its slot and the error of the lowest failed index is returned
/// (the serial path's error). With progress reporting the counted collect runs in the
/// pool.
///
/// Both choices keep a call's transient memory small and on the caller's heap. Run whole
/// inside the pool, the megabyte-sized buffers of a 10 000-view ranking came from a pool
/// worker's allocator arena, and freeing them left that arena more free memory than
/// glibc's trim threshold, which it returned to the system: the next call faulted it in
/// again. Collected as `Result`s and then copied out, the same ranking needed a second
/// buffer of 1.4 MB, enough to push the caller's heap over the threshold at the end of
/// each call (about 1300 page faults, ~1.3 ms, a call: `docs/python.md`).
pub(crate) fn evaluate_all<T, F>(
    n: usize,
    pool: Option<&LocalPool>,
    progress: Option<&ProgressCounter<'_>>,
    eval: F,
    placeholder: fn() -> T,
) -> Result<Vec<T>, NbvError>
where
    T: Send,
    F: Fn(usize) -> Result<T, NbvError> + Sync,
{
    // Collected into vectors sized once: collecting `Result`s grows a vector by
    // doubling (its size hint is 0), and each regrowth of a megabyte-sized buffer
    // writes, and on a fresh heap faults in, new pages.
    let values = match (pool, progress) {
        (Some(pool), None) => {
            let first_error: Mutex<Option<(usize, NbvError)>> = Mutex::new(None);
            let mut values: Vec<T> = Vec::with_capacity(n);
            pool.install(|| {
                (0..n)
                    .into_par_iter()
                    .map(|index| {
                        eval(index).unwrap_or_else(|error| {
                            // A panic elsewhere cannot leave the slot half-written (it is
                            // one assignment), so a poisoned lock is safe to use.
                            let mut slot =
                                first_error.lock().unwrap_or_else(PoisonError::into_inner);
                            if slot.as_ref().is_none_or(|(at, _)| index < *at) {
                                *slot = Some((index, error));
                            }
                            placeholder()
                        })
                    })
                    .collect_into_vec(&mut values)
            });
            let first_error = first_error
                .into_inner()
                .unwrap_or_else(PoisonError::into_inner);
            if let Some((_, error)) = first_error {
                return Err(error);
            }
            values
        }
        (None, None) => {
            let mut values = Vec::with_capacity(n);
            let mut failed = None;
            values.extend(
                (0..n).map_while(|index| eval(index).map_err(|error| failed = Some(error)).ok()),
            );
            if let Some(error) = failed {
                return Err(error);
            }
            values
        }
        (pool, Some(counter)) => {
            // Only views evaluated without an error count as done.
            let counted = |tally: &mut ProgressTally<'_, '_>, index: usize| {
                let value = eval(index);
                if value.is_ok() {
                    tally.tick();
                }
                value
            };
            match pool {
                Some(pool) => pool.install(|| {
                    (0..n)
                        .into_par_iter()
                        .map_init(|| counter.tally(), counted)
                        .collect::<Result<_, _>>()
                })?,
                None => {
                    let mut tally = counter.tally();
                    let values = (0..n)
                        .map(|index| counted(&mut tally, index))
                        .collect::<Result<_, _>>()?;
                    drop(tally);
                    values
                }
            }
        }
    };
    if let Some(counter) = progress {
        counter.finish();
    }
    Ok(values)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cache of numbered fake pools: the same size gets the same pool back; more sizes
    /// than the cache keeps drop the one asked for least recently, which is then built
    /// anew; a new process id (a fork) drops everything.
    #[test]
    fn pools_are_kept_per_size_and_the_least_recent_is_dropped() {
        let mut cache = PoolCache::<u32>::new();
        let mut built = 0;
        let mut get = |cache: &mut PoolCache<u32>, n: usize, process: u32| {
            cache
                .get(n, process, |_| -> Result<u32, ()> {
                    built += 1;
                    Ok(built)
                })
                .expect("the fake build cannot fail")
        };
        assert_eq!(get(&mut cache, 2, 7), 1);
        assert_eq!(get(&mut cache, 2, 7), 1);
        for n in 3..=CACHED_POOLS + 1 {
            get(&mut cache, n, 7);
        }
        assert_eq!(cache.pools.len(), CACHED_POOLS);
        // Size 2 is the least recent; asking for it makes size 3 the least recent.
        assert_eq!(get(&mut cache, 2, 7), 1);
        let size3 = get(&mut cache, 3, 7);
        get(&mut cache, 2, 7);
        for n in 4..=CACHED_POOLS + 1 {
            get(&mut cache, n, 7);
        }
        // Now 3 is the least recent: a new size drops it, and 3 is built again.
        let fresh = get(&mut cache, 99, 7);
        assert_eq!(cache.pools.len(), CACHED_POOLS);
        assert!(get(&mut cache, 3, 7) > fresh);
        assert_ne!(get(&mut cache, 3, 7), size3);
        // In another process every pool is built anew.
        let before = get(&mut cache, 2, 7);
        assert!(get(&mut cache, 2, 8) > before);
        assert_eq!(cache.pools.len(), 1);
    }

    /// With several failing views the parallel path returns the lowest index's error, as
    /// the serial path does, and the values of a run without errors in input order.
    #[test]
    fn the_parallel_path_returns_the_first_error_in_input_order() {
        let eval = |index: usize| {
            if index % 7 == 3 {
                Err(NbvError::ScoreOverflow {
                    id: index.to_string(),
                    lambda: 1.0,
                    cost: 0.0,
                })
            } else {
                Ok(index * index)
            }
        };
        let pool = Parallelism::threads(2).local_pool().expect("two threads");
        for runs in 0..20 {
            let serial = evaluate_all(1000, None, None, eval, || 0).unwrap_err();
            let parallel = evaluate_all(1000, Some(&pool), None, eval, || 0).unwrap_err();
            assert_eq!(serial.to_string(), parallel.to_string(), "run {runs}");
            assert!(matches!(parallel, NbvError::ScoreOverflow { ref id, .. } if id == "3"));
        }
        let squares = evaluate_all(1000, Some(&pool), None, |i| Ok(i * i), || 0).unwrap();
        assert_eq!(squares, (0..1000).map(|i| i * i).collect::<Vec<_>>());
    }

    /// The shared pools run on their own threads and come back the same.
    #[test]
    fn shared_pools_are_reused() {
        let a = shared_pool(3).expect("three threads");
        let b = shared_pool(3).expect("three threads");
        assert_eq!(a.current_num_threads(), 3);
        // Another test may evict size 3 between the two calls only by asking for
        // CACHED_POOLS other sizes; no test does.
        assert!(Arc::ptr_eq(&a, &b));
    }
}
