//! Ranking every candidate view by `gain − lambda · cost`.
//!
//! For each candidate $v$ the ranking reports
//!
//! $$
//! g(v) = \tfrac12 \log\det(I + \Sigma J_v), \quad J_v = \textstyle\sum_{i \text{ seen}} H_i^\top H_i / \sigma^2, \quad s(v) = g(v) - \lambda c(v),
//! $$
//!
//! in nats, together with the cost $c(v)$, the number of points seen and the
//! posterior standard deviation per tangent axis, $\sqrt{\mathrm{diag}\ \Sigma'_v}$
//! with $\Sigma'_v = (\Sigma^{-1} + J_v)^{-1}$. Views that see no point stay in the
//! ranking with gain 0 and the reason ([`NotSeen`]).
//!
//! Results are sorted by score descending, ties broken by id ascending
//! (`f64::total_cmp`, so the order is total and reproducible). Each view is
//! scored independently, the scores are collected in input order and only
//! then sorted, so a parallel run is bit-identical to a serial one.
//! Derivation: `docs/derivations/view-selection.md`.

use pose_belief::Se3;
use serde::Serialize;

use crate::NbvError;
use crate::parallel::{LocalPool, Parallelism, evaluate_all};
use crate::problem::ViewProblem;
pub use crate::progress::Progress;
use crate::progress::ProgressCounter;
pub use crate::scorer::NotSeen;
use crate::scorer::{HypothesisMi, ViewEvaluation};

/// Tangent dimension of SE(3).
const DIM: usize = 6;

/// Options for [`ViewProblem::rank`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RankOptions {
    /// How many threads to use; results do not depend on this.
    pub parallelism: Parallelism,
}

impl RankOptions {
    /// Options with an optional thread count ([`Parallelism::from_count`]: `None`
    /// every core, `Some(1)` serial, `Some(n)` a pool of `n`).
    ///
    /// ```
    /// use nbv::parallel::Parallelism;
    /// use nbv::rank::RankOptions;
    /// assert_eq!(RankOptions::with_threads(Some(2)).parallelism, Parallelism::threads(2));
    /// assert_eq!(RankOptions::default().parallelism, Parallelism::Available);
    /// ```
    pub fn with_threads(threads: Option<usize>) -> Self {
        Self::new(Parallelism::from_count(threads))
    }

    /// Options with the given parallelism.
    ///
    /// ```
    /// use nbv::parallel::Parallelism;
    /// use nbv::rank::RankOptions;
    /// assert!(RankOptions::new(Parallelism::Serial).parallelism.is_serial());
    /// ```
    pub fn new(parallelism: Parallelism) -> Self {
        Self { parallelism }
    }
}

/// One ranked candidate.
///
/// Serialised (serde) in the `nbv rank --format json` shape: `id`, `rank`, `gain`, `cost`,
/// `score`, `seen`, `hidden`, `posterior_std`, `pose`, in SI units and nats.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RankedView {
    /// Candidate id.
    pub id: String,
    /// Position in the ranking, from 1.
    pub rank: usize,
    /// Expected information gain $\tfrac12 \log\det(I + \Sigma J_v)$, nats.
    #[serde(rename = "gain")]
    pub gain_nats: f64,
    /// Motion cost $c(v)$ (before multiplication by lambda).
    pub cost: f64,
    /// `gain_nats − lambda · cost`.
    pub score: f64,
    /// Number of object points seen from this view.
    pub seen: usize,
    /// Number of object points that pass every visibility test except occlusion
    /// (0 without occlusion).
    pub hidden: usize,
    /// Posterior standard deviation per tangent axis after this view,
    /// $[\rho_x, \rho_y, \rho_z, \phi_x, \phi_y, \phi_z]$ (metres, radians).
    pub posterior_std: [f64; DIM],
    /// The candidate's camera pose, where to drive to take this view (serialised as
    /// `pose`, in the scene format's shape: translation and quaternion).
    #[serde(rename = "pose")]
    pub t_world_camera: Se3,
    /// Position of the candidate in the input order.
    #[serde(skip)]
    pub index: usize,
    /// Why the view sees nothing (`None` when it sees at least one point).
    #[serde(skip)]
    pub not_seen: Option<NotSeen>,
    /// With competing pose hypotheses: bounds on the information about which is true
    /// (serialised as `hypothesis_mi: {lower, upper}`, and only then); `gain` includes the
    /// lower bound.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hypothesis_mi: Option<HypothesisMi>,
}

/// The full ranking of a problem's candidates.
///
/// Serialised (serde) in the `nbv rank --format json` shape: `prior_entropy`, `prior_std`,
/// `std_axes`, `lambda` and `views`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Ranking {
    /// Differential entropy of the prior belief,
    /// $\tfrac12 \log((2\pi e)^6 \det \Sigma)$, nats; with a continuous symmetry the
    /// quotient's, $\tfrac12 \log\det(2\pi e\, P\Sigma P^\top)$, and with hypotheses the
    /// joint entropy $H(w) + \sum_h w_h H_h$ ([`ViewProblem::prior_entropy_nats`]).
    #[serde(rename = "prior_entropy")]
    pub prior_entropy_nats: f64,
    /// Prior standard deviation per tangent axis (metres, radians), or per coordinate of
    /// the pose modulo a continuous symmetry, zero-padded (as each view's
    /// `posterior_std`); `std_axes` names the entries.
    pub prior_std: [f64; DIM],
    /// The name of each `prior_std` and `posterior_std` entry: `rho_x` … `phi_z`, or the
    /// symmetry quotient's coordinates and `None` for the padding.
    pub std_axes: [Option<&'static str>; DIM],
    /// The trade-off the scores use, `score = gain − lambda · cost` (nats per unit cost).
    pub lambda: f64,
    /// Every candidate, best score first (ties: smaller id first).
    pub views: Vec<RankedView>,
}

impl Ranking {
    /// The best view: the highest score, ties to the smaller id (the first in the
    /// ranking). `None` only for a ranking built by hand with no views; a problem
    /// always has candidates.
    ///
    /// ```
    /// use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// use nalgebra::Point3;
    /// use nbv::problem::{Candidate, ViewProblem};
    /// use nbv::rank::RankOptions;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)), Matrix6::identity() * 1e-4)?;
    /// let points = ObjectPoints::try_new(&[Point3::new(0.1, 0.0, 0.0), Point3::new(-0.1, 0.05, 0.0)], None)?;
    /// // Listed worst first: the farther views see the object smaller.
    /// let candidates = [-3.0, -1.0, 1.0]
    ///     .iter()
    ///     .enumerate()
    ///     .map(|(i, &z)| Candidate::new(format!("c{i}"), Se3::from_translation(Vector3::new(0.0, 0.0, z))))
    ///     .collect();
    /// let problem = ViewProblem::try_new(candidates, camera, PixelNoise::try_new(1.0)?, belief, points)?;
    /// let ranking = problem.rank(&RankOptions::default())?;
    /// let best = ranking.best().ok_or("no views")?;
    /// assert_eq!((best.id.as_str(), best.index), ("c2", 2));
    /// assert!(ranking.views.iter().all(|v| v.score < best.score || v.id == best.id));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn best(&self) -> Option<&RankedView> {
        self.views.first()
    }

    /// The same ranking with only its best `n` views (all of them when there are fewer).
    ///
    /// ```
    /// use nbv::rank::{Ranking, RankedView};
    /// use pose_belief::Se3;
    /// let view = |id: &str, rank: usize| RankedView {
    ///     id: id.into(), rank, index: rank - 1, gain_nats: 1.0, cost: 0.0, score: 1.0, seen: 1,
    ///     hidden: 0, posterior_std: [0.0; 6], t_world_camera: Se3::identity(), not_seen: None,
    ///     hypothesis_mi: None,
    /// };
    /// let ranking = Ranking {
    ///     prior_entropy_nats: 0.0, prior_std: [1.0; 6], std_axes: nbv::TANGENT_AXES.map(Some),
    ///     lambda: 0.0, views: vec![view("a", 1), view("b", 2)],
    /// };
    /// assert_eq!(ranking.top(1).views.len(), 1);
    /// assert_eq!(ranking.top(5), ranking);
    /// ```
    pub fn top(&self, n: usize) -> Self {
        Self {
            prior_entropy_nats: self.prior_entropy_nats,
            prior_std: self.prior_std,
            std_axes: self.std_axes,
            lambda: self.lambda,
            views: self.views.iter().take(n).cloned().collect(),
        }
    }
}

impl ViewProblem {
    /// Scores every candidate and sorts them (score descending, then id
    /// ascending). Views that see nothing are kept with gain 0 and
    /// [`RankedView::not_seen`] set. The result does not depend on
    /// `options.parallelism`.
    ///
    /// Errors: a cost model returning NaN or infinity; a thread pool that
    /// cannot be built.
    ///
    /// ```
    /// use nbv::problem::{Candidate, ViewProblem};
    /// use nbv::rank::RankOptions;
    /// use camera::{Camera, ObjectPoints, PinholeIntrinsics};
    /// use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// use nalgebra::Point3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)), Matrix6::identity() * 1e-4)?;
    /// let points = ObjectPoints::try_new(&[Point3::origin()], None)?;
    /// // A camera 2 m in front of the point, and one 2 m behind it looking away.
    /// let behind = Se3::from_translation(Vector3::new(0.0, 0.0, 4.0));
    /// let candidates = vec![Candidate::new("behind", behind), Candidate::new("front", Se3::identity())];
    /// let problem = ViewProblem::try_new(candidates, camera, camera::PixelNoise::try_new(1.0)?, belief, points)?;
    /// let ranking = problem.rank(&RankOptions::default())?;
    /// assert_eq!(ranking.views[0].id, "front");
    /// // One point at the optical centre: J has rank 2 with J[0][0] = J[1][1] = 250²,
    /// // so the gain is ½·2·ln(1 + 1e-4 · 250²) nats.
    /// approx::assert_relative_eq!(ranking.views[0].gain_nats, (1.0 + 6.25f64).ln(), max_relative = 1e-12);
    /// assert_eq!(ranking.views[1].gain_nats, 0.0);
    /// assert_eq!(ranking.views[1].not_seen.map(|r| r.behind_near), Some(1));
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn rank(&self, options: &RankOptions) -> Result<Ranking, NbvError> {
        self.rank_reporting(options, None)
    }

    /// [`ViewProblem::rank`], calling `progress` as views are scored (see
    /// [`Progress`] for the guarantees). The ranking is bit-identical to the
    /// one without a callback.
    ///
    /// ```
    /// use std::sync::Mutex;
    /// use nbv_scene::generate::{generate_scene, GenerateOptions};
    /// use nbv::progress::Progress;
    /// use nbv::rank::RankOptions;
    /// let problem = generate_scene(&GenerateOptions { points: 20, views: 100, ..Default::default() })?.to_problem()?;
    /// let seen = Mutex::new(Vec::new());
    /// let record = |p: Progress| seen.lock().unwrap().push(p.done);
    /// let ranking = problem.rank_with_progress(&RankOptions::with_threads(Some(1)), &record)?;
    /// assert_eq!(ranking, problem.rank(&RankOptions::default())?);
    /// // Serially: one call per 32 views, then the remainder.
    /// assert_eq!(*seen.lock().unwrap(), [32, 64, 96, 100]);
    /// approx::assert_relative_eq!(Progress { done: 96, total: 100 }.fraction(), 0.96);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn rank_with_progress(
        &self,
        options: &RankOptions,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<Ranking, NbvError> {
        let counter = ProgressCounter::new(progress, self.candidates().len());
        self.rank_reporting(options, Some(&counter))
    }

    /// [`ViewProblem::rank`] for a problem that is not needed afterwards (built for one
    /// ranking, as `nbv.rank` from arrays builds one per call): the same ranking, bit for
    /// bit, but each view's id is moved into its [`RankedView`] instead of copied, so a
    /// 10 000-view ranking allocates (and the problem's drop frees) 10 000 strings fewer.
    ///
    /// Errors: as [`ViewProblem::rank`].
    ///
    /// ```
    /// use nbv_scene::generate::{generate_scene, GenerateOptions};
    /// use nbv::rank::RankOptions;
    /// let problem = generate_scene(&GenerateOptions { points: 20, views: 50, ..Default::default() })?.to_problem()?;
    /// let ranking = problem.rank(&RankOptions::default())?;
    /// assert_eq!(problem.into_ranking(&RankOptions::with_threads(Some(1)))?, ranking);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn into_ranking(mut self, options: &RankOptions) -> Result<Ranking, NbvError> {
        // The ids leave the problem here, each into its view; the problem is dropped at
        // the end.
        let ids = self.take_candidate_ids();
        self.rank_with_ids(options, None, RankedIds::<&str>::Moved(ids))
    }

    pub(crate) fn rank_reporting(
        &self,
        options: &RankOptions,
        progress: Option<&ProgressCounter<'_>>,
    ) -> Result<Ranking, NbvError> {
        // Borrowed, not cloned: each id is copied once, into its `RankedView`.
        let ids: Vec<&str> = self.candidates().iter().map(|c| c.id.as_str()).collect();
        self.rank_with_ids(options, progress, RankedIds::Copied(&ids))
    }

    /// The ranking, each view's id taken from `ids`: the header (prior entropy and
    /// spread, axes, trade-off) and the views ([`rank_views`]).
    fn rank_with_ids<S: AsRef<str> + Sync>(
        &self,
        options: &RankOptions,
        progress: Option<&ProgressCounter<'_>>,
        ids: RankedIds<'_, S>,
    ) -> Result<Ranking, NbvError> {
        // Only the parallel steps run in the pool (see `evaluate_all`).
        let pool = options.parallelism.local_pool()?;
        let pool = (!options.parallelism.is_serial()).then_some(&pool);
        let candidates = self.candidates();
        let views = rank_views(
            ids,
            self.lambda(),
            pool,
            progress,
            |index| candidates[index].t_world_camera,
            self.view_evaluator(),
        )?;
        self.ranking_of(views)
    }

    /// The one per-view evaluation of a ranking: the scorer's, or the hypotheses' when
    /// there are competing pose hypotheses.
    pub(crate) fn view_evaluator(
        &self,
    ) -> impl Fn(usize) -> Result<ViewEvaluation, NbvError> + Sync + '_ {
        let scorer = self.scorer();
        let belief = self.prepared_belief();
        let current = self.current_view();
        let hypotheses = self.prepared_hypotheses();
        move |index| match hypotheses {
            None => scorer.evaluate(belief, index, current),
            Some(h) => h.evaluate(scorer, index, current),
        }
    }

    /// The ranking of `views` (in rank order) under its header.
    pub(crate) fn ranking_of(&self, views: Vec<RankedView>) -> Result<Ranking, NbvError> {
        let belief = self.prepared_belief();
        Ok(Ranking {
            // What the gains reduce: the quotient's with a continuous symmetry, the joint
            // (hypothesis, pose) entropy with hypotheses.
            prior_entropy_nats: self.prior_entropy_nats()?,
            prior_std: belief.prior_std(),
            std_axes: belief.std_axes(),
            lambda: self.lambda(),
            views,
        })
    }
}

/// Where the ranked views' ids come from: copied from the candidates' (input order), or
/// moved out of them (input order).
pub(crate) enum RankedIds<'a, S> {
    Copied(&'a [S]),
    Moved(Vec<String>),
}

impl<S> RankedIds<'_, S> {
    fn len(&self) -> usize {
        match self {
            Self::Copied(ids) => ids.len(),
            Self::Moved(ids) => ids.len(),
        }
    }
}

/// Evaluates views `0..ids.len()` with `eval` (serially, or in `pool`) straight into
/// their [`RankedView`]s, in input order, then puts them in rank order: score
/// descending, ties to the smaller id. `pose_of(i)` is view `i`'s camera pose. With
/// `progress`, each worker counts its views and reports once per chunk; without it the
/// loops are exactly the plain ones.
///
/// Each view is built once, where it is evaluated, and the ranking's only large buffer is
/// the one it returns: collecting the evaluations first and copying them into the
/// views in rank order needed a second buffer of 1.5 MB for 10 000 views, and freeing it
/// at the end of every call pushed the heap over glibc's trim threshold (the next call
/// faulted the memory in again, ~1300 page faults; `docs/python.md`). Only `(key,
/// index)` pairs are sorted, and the views are then moved into that order in place, one
/// cycle of the permutation at a time, so each view moves at most once.
pub(crate) fn rank_views<S, F>(
    ids: RankedIds<'_, S>,
    lambda: f64,
    pool: Option<&LocalPool>,
    progress: Option<&ProgressCounter<'_>>,
    pose_of: impl Fn(usize) -> Se3 + Sync,
    eval: F,
) -> Result<Vec<RankedView>, NbvError>
where
    S: AsRef<str> + Sync,
    F: Fn(usize) -> Result<ViewEvaluation, NbvError> + Sync,
{
    let copied = match &ids {
        RankedIds::Copied(ids) => Some(*ids),
        RankedIds::Moved(_) => None,
    };
    let view = |index: usize| {
        // Moved ids are put in below, serially (`String::new` does not allocate).
        let id = copied.map_or_else(String::new, |ids| ids[index].as_ref().to_string());
        Ok(ranked_view(id, index, lambda, pose_of(index), eval(index)?))
    };
    let mut views = evaluate_all(ids.len(), pool, progress, view, unranked_view)?;
    if let RankedIds::Moved(moved) = ids {
        for (view, id) in views.iter_mut().zip(moved) {
            view.id = id;
        }
    }
    // The key is the score's `f64::total_cmp` order as an integer, negated so that the
    // best score sorts first: comparing two keys is one integer compare, where
    // `total_cmp` transforms both bit patterns on every comparison (~100 instructions a
    // view over the sort). The order is exactly `ranking_order`'s.
    let mut order: Vec<(i64, usize)> = Vec::with_capacity(views.len());
    for (index, view) in views.iter().enumerate() {
        if !view.score.is_finite() {
            return Err(NbvError::ScoreOverflow {
                id: view.id.clone(),
                lambda,
                cost: view.cost,
            });
        }
        order.push((descending_key(view.score), index));
    }
    // Sort (key, index) pairs, not the ~250-byte views: moving those dominated the sort.
    // One serial sort for both paths (10 000 keys take well under a millisecond), so the
    // order cannot depend on the thread count. Unstable is exact here: the ids are
    // distinct (checked when the problem is built), so (score, id) is a strict total
    // order and every sort gives the same order; pdqsort needs no scratch buffer.
    order.sort_unstable_by(|&(ka, a), &(kb, b)| {
        ka.cmp(&kb).then_with(|| views[a].id.cmp(&views[b].id))
    });
    let mut source: Vec<usize> = order.into_iter().map(|(_, index)| index).collect();
    permute_in_place(&mut views, &mut source);
    for (position, view) in views.iter_mut().enumerate() {
        view.rank = position + 1;
    }
    Ok(views)
}

/// View `index`'s entry in a ranking from its evaluation, with rank 0 (set once the
/// order is known): the one place a [`RankedView`] is made from a [`ViewEvaluation`],
/// for the full ranking and for `rank_top`.
pub(crate) fn ranked_view(
    id: String,
    index: usize,
    lambda: f64,
    t_world_camera: Se3,
    e: ViewEvaluation,
) -> RankedView {
    RankedView {
        id,
        rank: 0,
        index,
        gain_nats: e.gain_nats,
        cost: e.cost,
        score: e.score(lambda),
        seen: e.seen,
        hidden: e.hidden,
        posterior_std: e.posterior_std,
        t_world_camera,
        not_seen: e.not_seen,
        hypothesis_mi: e.hypothesis_mi,
    }
}

/// What a failed view's slot holds until `evaluate_all` returns the error.
fn unranked_view() -> RankedView {
    RankedView {
        id: String::new(),
        rank: 0,
        index: 0,
        gain_nats: 0.0,
        cost: 0.0,
        score: 0.0,
        seen: 0,
        hidden: 0,
        posterior_std: [0.0; DIM],
        t_world_camera: Se3::identity(),
        not_seen: None,
        hypothesis_mi: None,
    }
}

/// Reorders `items` so that position `p` holds what was at `source[p]` (`source` a
/// permutation of `0..items.len()`), in place: each cycle of the permutation is followed
/// once, with one swap per element moved. `source` is left as the identity.
fn permute_in_place<T>(items: &mut [T], source: &mut [usize]) {
    debug_assert_eq!(items.len(), source.len());
    for start in 0..items.len() {
        // Invariant: every position already filled has `source[p] == p`, so a cycle met
        // again ends at once.
        let mut at = start;
        while source[at] != start {
            let from = source[at];
            swap_distinct(items, at, from);
            source[at] = at;
            at = from;
        }
        source[at] = at;
    }
}

/// Swaps `items[a]` and `items[b]`, `a != b`, through `swap_with_slice` (the
/// non-overlapping swap, chunk by chunk in registers): `slice::swap` must allow `a == b`
/// and went through a temporary, three `memcpy` calls per swap of 256-byte views.
fn swap_distinct<T>(items: &mut [T], a: usize, b: usize) {
    let (low, high) = (a.min(b), a.max(b));
    let (head, tail) = items.split_at_mut(high);
    head[low..=low].swap_with_slice(&mut tail[..1]);
}

/// [`rank_views`] with copied ids: the whole ranking of `eval`'s views; `poses[i]` is
/// view `i`'s camera pose.
#[cfg(test)]
fn rank_evaluations<S, F>(
    ids: &[S],
    poses: &[Se3],
    lambda: f64,
    pool: Option<&LocalPool>,
    progress: Option<&ProgressCounter<'_>>,
    eval: F,
) -> Result<Vec<RankedView>, NbvError>
where
    S: AsRef<str> + Sync,
    F: Fn(usize) -> Result<ViewEvaluation, NbvError> + Sync,
{
    rank_views(
        RankedIds::Copied(ids),
        lambda,
        pool,
        progress,
        |index| poses[index],
        eval,
    )
}

/// An integer whose ascending order is `score`'s descending [`f64::total_cmp`] order:
/// `total_cmp`'s own transform of the bits, then a bitwise not (which reverses the order
/// of every `i64`).
pub(crate) fn descending_key(score: f64) -> i64 {
    let bits = score.to_bits() as i64;
    // As in `f64::total_cmp`: flip the magnitude bits of negative numbers, so that the
    // signed integers order like the floats (-0 just below +0).
    let total = bits ^ (((bits >> 63) as u64) >> 1) as i64;
    !total
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scorer::{ViewEvaluation, ranking_order};

    /// The integer keys order scores exactly as `ranking_order` does (ties aside).
    #[test]
    fn descending_key_is_ranking_order() {
        let scores = [
            -f64::MAX,
            -1e300,
            -2.5,
            -1.0,
            -f64::MIN_POSITIVE,
            -5e-324,
            -0.0,
            0.0,
            5e-324,
            f64::MIN_POSITIVE,
            1e-300,
            0.5,
            1.0,
            1.0 + f64::EPSILON,
            3e8,
            f64::MAX,
        ];
        for a in scores {
            for b in scores {
                assert_eq!(
                    descending_key(a).cmp(&descending_key(b)),
                    ranking_order((a, "x"), (b, "x")),
                    "{a} vs {b}"
                );
            }
        }
    }

    const DIM: usize = 6;

    fn eval(gain: f64, cost: f64) -> ViewEvaluation {
        ViewEvaluation {
            gain_nats: gain,
            cost,
            seen: 1,
            hidden: 0,
            posterior_std: [0.0; DIM],
            not_seen: None,
            hypothesis_mi: None,
        }
    }

    #[test]
    fn sorted_by_score_then_id() {
        let ids: Vec<String> = ["d", "b", "a", "c"].iter().map(|s| s.to_string()).collect();
        let values = [
            eval(1.0, 0.0),
            eval(3.0, 2.0),
            eval(2.0, 0.0),
            eval(5.0, 0.0),
        ];
        let views = rank_evaluations(&ids, &[Se3::identity(); 4], 0.5, None, None, |i| {
            Ok(values[i])
        })
        .unwrap();
        let order: Vec<&str> = views.iter().map(|v| v.id.as_str()).collect();
        // scores: d 1, b 2, a 2, c 5 → c, then the tie a < b, then d.
        assert_eq!(order, ["c", "a", "b", "d"]);
        assert_eq!(views[1].index, 2);
        assert_eq!(views[2].score, 2.0);
    }

    #[test]
    fn parallel_equals_serial() {
        let ids: Vec<String> = (0..500).map(|i| format!("v{i:03}")).collect();
        let f = |i: usize| Ok(eval(((i * 7919) % 101) as f64 / 7.0, (i % 13) as f64 / 3.0));
        let poses = [Se3::identity(); 500];
        let serial = rank_evaluations(&ids, &poses, 0.3, None, None, f).unwrap();
        let pool = Parallelism::threads(2).local_pool().unwrap();
        let parallel = rank_evaluations(&ids, &poses, 0.3, Some(&pool), None, f).unwrap();
        assert_eq!(serial, parallel);
    }

    /// The in-place permutation equals building the reordered vector, on every
    /// permutation of 5 elements and on a long pseudo-random one.
    #[test]
    fn permute_in_place_equals_the_copying_reorder() {
        fn check(source: &[usize]) {
            let items: Vec<String> = (0..source.len()).map(|i| format!("x{i}")).collect();
            let want: Vec<String> = source.iter().map(|&i| items[i].clone()).collect();
            let mut got = items;
            let mut scratch = source.to_vec();
            permute_in_place(&mut got, &mut scratch);
            assert_eq!(got, want, "{source:?}");
            assert!(scratch.iter().enumerate().all(|(p, &s)| p == s));
        }
        let mut all = vec![Vec::new()];
        for n in 1..=5 {
            all = all
                .iter()
                .flat_map(|p: &Vec<usize>| {
                    (0..n).map(move |at| {
                        let mut q = p.clone();
                        q.insert(at, n - 1);
                        q
                    })
                })
                .collect();
        }
        assert_eq!(all.len(), 120);
        for p in &all {
            check(p);
        }
        // A multiplicative scramble of 0..1000 (7 is coprime with 1000).
        check(&(0..1000).map(|i| (i * 7 + 3) % 1000).collect::<Vec<_>>());
    }

    /// Moved ids give the same views as copied ones, serially and in a pool.
    #[test]
    fn moved_ids_rank_as_copied_ids() {
        let ids: Vec<String> = (0..300)
            .map(|i| format!("v{:03}", (i * 17) % 300))
            .collect();
        let f = |i: usize| Ok(eval(((i * 31) % 7) as f64, (i % 5) as f64));
        let poses: Vec<Se3> = (0..300)
            .map(|i| Se3::from_translation(pose_belief::Vector3::new(i as f64, 0.0, 0.0)))
            .collect();
        let pool = Parallelism::threads(2).local_pool().unwrap();
        let copied = rank_evaluations(&ids, &poses, 0.5, None, None, f).unwrap();
        for pool in [None, Some(&pool)] {
            let moved = rank_views(
                RankedIds::<&str>::Moved(ids.clone()),
                0.5,
                pool,
                None,
                |i| poses[i],
                f,
            )
            .unwrap();
            assert_eq!(moved, copied);
        }
        assert!(copied.iter().enumerate().all(|(p, v)| v.rank == p + 1));
        assert!(copied.iter().all(|v| v.t_world_camera == poses[v.index]));
        assert!(copied.iter().all(|v| v.id == ids[v.index]));
    }

    #[test]
    fn a_score_that_overflows_is_an_error_naming_the_view() {
        let ids: Vec<String> = vec!["a".into(), "b".into()];
        let values = [eval(1.0, 0.5), eval(1.0, 2.0)];
        let err = rank_evaluations(&ids, &[Se3::identity(); 2], 1e308, None, None, |i| {
            Ok(values[i])
        })
        .unwrap_err();
        assert_eq!(
            err.to_string(),
            "the score of candidate \"b\" is not finite: lambda 1e308 times its cost 2 overflows"
        );
        // Half of it still fits in an f64.
        let views = rank_evaluations(&ids, &[Se3::identity(); 2], 0.5e308, None, None, |i| {
            Ok(values[i])
        })
        .unwrap();
        assert_eq!(views[1].score, -1e308 + 1.0);
    }

    #[test]
    fn errors_propagate() {
        let ids: Vec<String> = vec!["a".into(), "b".into()];
        let r = rank_evaluations(
            &ids,
            &[Se3::identity(); 2],
            0.0,
            Some(&Parallelism::Available.local_pool().unwrap()),
            None,
            |i| {
                if i == 1 {
                    Err(NbvError::EmptyObjectPoints)
                } else {
                    Ok(eval(0.0, 0.0))
                }
            },
        );
        assert!(matches!(r, Err(NbvError::EmptyObjectPoints)));
    }
}
