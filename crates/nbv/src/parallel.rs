//! The parallel helpers shared by ranking and selection: a local thread pool
//! of the requested size, and an evaluation of every view collected in input
//! order (so a parallel run is bit-identical to a serial one).

use rayon::prelude::*;

use crate::NbvError;
use crate::progress::{ProgressCounter, ProgressTally};

/// Runs `f` with the requested parallelism: `Some(n)` for `n ≥ 2` in a local
/// pool of `n` threads, otherwise directly (rayon's global pool, or serial
/// code paths when `Some(1)`).
pub(crate) fn with_threads<R: Send>(
    threads: Option<usize>,
    f: impl FnOnce() -> R + Send,
) -> Result<R, NbvError> {
    match threads {
        Some(n) if n >= 2 => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|source| NbvError::ThreadPool { threads: n, source })?;
            Ok(pool.install(f))
        }
        _ => Ok(f()),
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
    let values = match (parallel, progress) {
        (true, None) => {
            let all: Vec<Result<T, NbvError>> = (0..n).into_par_iter().map(&eval).collect();
            all.into_iter().collect::<Result<_, _>>()?
        }
        (false, None) => (0..n).map(&eval).collect::<Result<_, _>>()?,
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
