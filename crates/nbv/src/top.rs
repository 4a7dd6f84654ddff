//! The best few views of a ranking without ranking the rest.
//!
//! A pipeline that asks "which view next?" needs the first view of the ranking, or the
//! first few, not all of them in order. [`ViewProblem::rank_top`] scores every candidate
//! exactly as [`ViewProblem::rank`] does but keeps only the views that can still be
//! among the best `n`: the rest are never built into [`RankedView`]s (no id copied, no
//! pose stored), sorted or moved into rank order. The result is bit for bit
//! `rank(options)?.top(n)`, with the same errors.
//!
//! Each worker keeps its candidates in a small buffer of at most `max(2n, 32)`; when it
//! fills, a selection (`select_nth_unstable`) keeps the best `n`, and the `n`-th of them
//! becomes a bar that later views must beat to be kept at all. The workers' buffers are
//! merged the same way. Because the ranking order (score descending, then id ascending,
//! ids being distinct) is a strict total order, the best `n` and their order do not
//! depend on how the views were split among threads.

use std::cmp::Ordering;

use rayon::prelude::*;

use crate::NbvError;
use crate::problem::ViewProblem;
use crate::progress::{Progress, ProgressCounter};
use crate::rank::{RankOptions, RankedView, Ranking, descending_key, ranked_view};
use crate::scorer::ViewEvaluation;

/// The smallest buffer a worker keeps before it first selects (so that `n = 1` does not
/// select after every view).
const MIN_BUFFER: usize = 32;

impl ViewProblem {
    /// The best `n` views of [`ViewProblem::rank`]'s ranking (all of them when there are
    /// fewer), without building, sorting or moving the others: bit for bit
    /// `self.rank(options)?.top(n)`, with the same errors (the lowest-index view that
    /// cannot be scored, then the lowest-index score that overflows). Every candidate
    /// is still scored; what is saved is the per-view work of the full ranking's output.
    ///
    /// Errors: as [`ViewProblem::rank`].
    ///
    /// ```
    /// use nbv_scene::generate::{generate_scene, GenerateOptions};
    /// use nbv::rank::RankOptions;
    /// let problem = generate_scene(&GenerateOptions { points: 20, views: 200, ..Default::default() })?.to_problem()?;
    /// let options = RankOptions::default();
    /// let best = problem.rank_top(3, &options)?;
    /// assert_eq!(best.views.len(), 3);
    /// assert_eq!(best, problem.rank(&options)?.top(3));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn rank_top(&self, n: usize, options: &RankOptions) -> Result<Ranking, NbvError> {
        self.rank_top_reporting(n, options, None)
    }

    /// [`ViewProblem::rank_top`], calling `progress` as views are scored, with the
    /// guarantees of [`ViewProblem::rank_with_progress`]; the result is bit-identical to
    /// the one without a callback.
    ///
    /// ```
    /// use std::sync::atomic::{AtomicUsize, Ordering};
    /// use nbv_scene::generate::{generate_scene, GenerateOptions};
    /// use nbv::progress::Progress;
    /// use nbv::rank::RankOptions;
    /// let problem = generate_scene(&GenerateOptions { points: 20, views: 100, ..Default::default() })?.to_problem()?;
    /// let last = AtomicUsize::new(0);
    /// let record = |p: Progress| last.store(p.done, Ordering::Relaxed);
    /// let options = RankOptions::with_threads(Some(2));
    /// let best = problem.rank_top_with_progress(1, &options, &record)?;
    /// assert_eq!(last.load(Ordering::Relaxed), 100);
    /// assert_eq!(best, problem.rank_top(1, &options)?);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn rank_top_with_progress(
        &self,
        n: usize,
        options: &RankOptions,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<Ranking, NbvError> {
        let counter = ProgressCounter::new(progress, self.candidates().len());
        self.rank_top_reporting(n, options, Some(&counter))
    }

    fn rank_top_reporting(
        &self,
        n: usize,
        options: &RankOptions,
        progress: Option<&ProgressCounter<'_>>,
    ) -> Result<Ranking, NbvError> {
        let candidates = self.candidates();
        if n >= candidates.len() {
            // Every view is kept: the full ranking is that, and sorts only keys.
            return self.rank_reporting(options, progress);
        }
        let pool = options.parallelism.local_pool()?;
        let ids: Vec<&str> = candidates.iter().map(|c| c.id.as_str()).collect();
        let lambda = self.lambda();
        let eval = self.view_evaluator();
        let fresh = || Best::new(n, &ids, lambda);
        let best = if options.parallelism.is_serial() {
            let mut best = fresh();
            let mut tally = progress.map(ProgressCounter::tally);
            for index in 0..candidates.len() {
                let result = eval(index);
                if let (Ok(_), Some(tally)) = (&result, tally.as_mut()) {
                    tally.tick();
                }
                best.push(index, result);
            }
            drop(tally);
            best
        } else {
            pool.install(|| {
                (0..candidates.len())
                    .into_par_iter()
                    .map_init(
                        || progress.map(ProgressCounter::tally),
                        |tally, index| {
                            let result = eval(index);
                            if let (Ok(_), Some(tally)) = (&result, tally.as_mut()) {
                                tally.tick();
                            }
                            (index, result)
                        },
                    )
                    .fold(fresh, |mut best, (index, result)| {
                        best.push(index, result);
                        best
                    })
                    .reduce(fresh, Best::merge)
            })
        };
        let views = best.into_views(|index| candidates[index].t_world_camera)?;
        // As `rank`: the final count is reported on success only.
        if let Some(counter) = progress {
            counter.finish();
        }
        self.ranking_of(views)
    }
}

/// The ranking order of `(key, index)` pairs: key ascending (score descending), then id
/// ascending (the ids are distinct, so the order is strict).
fn ranking_order(ids: &[&str], a: (i64, usize), b: (i64, usize)) -> Ordering {
    a.0.cmp(&b.0).then_with(|| ids[a.1].cmp(ids[b.1]))
}

/// A view that may be among the best: its ranking key, index and evaluation.
struct Kept {
    key: i64,
    index: usize,
    evaluation: ViewEvaluation,
}

/// One worker's best views so far, and the first errors it met.
struct Best<'a> {
    n: usize,
    ids: &'a [&'a str],
    lambda: f64,
    /// Unordered, at most `capacity()` long.
    kept: Vec<Kept>,
    /// `(key, index)` of the `n`-th best view seen so far, once known: a view that does
    /// not rank before it cannot be among the best `n`.
    bar: Option<(i64, usize)>,
    /// The lowest-index view that could not be scored.
    error: Option<(usize, NbvError)>,
    /// The lowest-index view whose score is not finite, and its cost.
    overflow: Option<(usize, f64)>,
}

impl<'a> Best<'a> {
    fn new(n: usize, ids: &'a [&'a str], lambda: f64) -> Self {
        Self {
            n,
            ids,
            lambda,
            kept: Vec::new(),
            bar: None,
            error: None,
            overflow: None,
        }
    }

    fn capacity(&self) -> usize {
        (2 * self.n).max(MIN_BUFFER)
    }

    fn order(&self, a: (i64, usize), b: (i64, usize)) -> Ordering {
        ranking_order(self.ids, a, b)
    }

    fn push(&mut self, index: usize, result: Result<ViewEvaluation, NbvError>) {
        let evaluation = match result {
            Ok(evaluation) => evaluation,
            Err(error) => {
                if self.error.as_ref().is_none_or(|(at, _)| index < *at) {
                    self.error = Some((index, error));
                }
                return;
            }
        };
        let score = evaluation.score(self.lambda);
        if !score.is_finite() {
            if self.overflow.is_none_or(|(at, _)| index < at) {
                self.overflow = Some((index, evaluation.cost));
            }
            return;
        }
        let key = descending_key(score);
        if self.n == 0
            || self
                .bar
                .is_some_and(|bar| self.order((key, index), bar) != Ordering::Less)
        {
            return;
        }
        if self.kept.capacity() == 0 {
            // Allocated at the first view kept: the reduction's empty identities never are.
            self.kept.reserve_exact(self.capacity());
        }
        self.kept.push(Kept {
            key,
            index,
            evaluation,
        });
        if self.kept.len() >= self.capacity() {
            self.trim();
        }
    }

    /// Keeps the best `n` of `kept` (unordered) and makes the `n`-th the bar.
    fn trim(&mut self) {
        let n = self.n;
        if n == 0 || self.kept.len() <= n {
            return;
        }
        let mut kept = std::mem::take(&mut self.kept);
        kept.select_nth_unstable_by(n - 1, |a, b| self.order((a.key, a.index), (b.key, b.index)));
        kept.truncate(n);
        let nth = &kept[n - 1];
        self.bar = Some((nth.key, nth.index));
        self.kept = kept;
    }

    /// Both workers' best views and first errors.
    fn merge(mut self, other: Self) -> Self {
        if let Some((at, error)) = other.error
            && self.error.as_ref().is_none_or(|(mine, _)| at < *mine)
        {
            self.error = Some((at, error));
        }
        if let Some((at, cost)) = other.overflow
            && self.overflow.is_none_or(|(mine, _)| at < mine)
        {
            self.overflow = Some((at, cost));
        }
        // Either bar has n views of its own side before it, so the better one is a bar
        // for both sides together.
        self.bar = match (self.bar, other.bar) {
            (Some(a), Some(b)) => Some(if self.order(a, b) == Ordering::Less {
                a
            } else {
                b
            }),
            (a, b) => a.or(b),
        };
        self.kept.extend(other.kept);
        if let Some(bar) = self.bar {
            let ids = self.ids;
            self.kept
                .retain(|k| ranking_order(ids, (k.key, k.index), bar) != Ordering::Greater);
        }
        self.trim();
        self
    }

    /// The best `n` views in rank order, or the errors `rank` would return.
    fn into_views(
        mut self,
        pose_of: impl Fn(usize) -> pose_belief::Se3,
    ) -> Result<Vec<RankedView>, NbvError> {
        if let Some((_, error)) = self.error {
            return Err(error);
        }
        if let Some((index, cost)) = self.overflow {
            return Err(NbvError::ScoreOverflow {
                id: self.ids[index].to_string(),
                lambda: self.lambda,
                cost,
            });
        }
        self.trim();
        let mut kept = std::mem::take(&mut self.kept);
        kept.sort_unstable_by(|a, b| self.order((a.key, a.index), (b.key, b.index)));
        Ok(kept
            .into_iter()
            .enumerate()
            .map(|(position, k)| RankedView {
                rank: position + 1,
                ..ranked_view(
                    self.ids[k.index].to_string(),
                    k.index,
                    self.lambda,
                    pose_of(k.index),
                    k.evaluation,
                )
            })
            .collect())
    }
}
