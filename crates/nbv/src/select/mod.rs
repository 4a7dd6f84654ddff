//! Greedy selection of a set of `k` views.
//!
//! The set objective is the information gain of all selected views taken
//! together, minus their motion cost:
//!
//! $$
//! F(S) = f(S) - \lambda c(S), \quad f(S) = \tfrac12 \log\det\left(I + \Sigma \textstyle\sum_{v \in S} J_v\right), \quad c(S) = \textstyle\sum_{v \in S} c(v).
//! $$
//!
//! $f$ is monotone and submodular (see `docs/derivations/view-selection.md`),
//! $c$ is modular. Three algorithms are offered ([`SelectionAlgorithm`]):
//!
//! - **greedy**: each pick maximises the marginal score
//!   $\Delta(v \mid S) - \lambda c(v)$, with the marginal gain computed on the
//!   belief updated by every earlier pick; exactly `k` views are picked unless
//!   candidates run out;
//! - **lazy greedy**: the same picks, computed with a max-heap of stale upper
//!   bounds (valid because marginal gains only shrink as the set grows and the
//!   cost is fixed). In exact arithmetic the picks are plain greedy's; in
//!   floating point a recomputed marginal gain can exceed its stale bound by a
//!   rounding error, so two views whose scores agree to within about one ulp
//!   may be taken in the other order (see `docs/derivations/view-selection.md`);
//! - **distorted greedy** (Harshaw, Feldman, Ward and Karbasi 2019), which
//!   guarantees $f(S) - \lambda c(S) \ge (1 - 1/e) f(\mathrm{OPT}) - \lambda c(\mathrm{OPT})$
//!   for non-negative costs, and may stop with fewer than `k` views when no
//!   view is worth its cost.
//!
//! Every selection reports data-dependent upper bounds on the best possible
//! gain of any set of at most `k` views and on the best score of the sets the
//! method chooses among (exactly `k` views for greedy and lazy greedy, at most
//! `k` for distorted greedy), so the user can see how far from optimal the
//! answer can be.
//!
//! With [`SelectOptions::path`] the set is charged the path that visits it from the
//! current view instead of each view's cost from there; the order is chosen by cheapest
//! insertion and reported ([`Selection::visits`], module [`path`]).
//!
//! The module works at the level of per-view Fisher information matrices
//! ([`InformationProblem`]); [`ViewProblem::information_problem`] builds one from a
//! camera, a belief and object points.

mod bounds;
mod distorted;
mod greedy;
mod lazy;
pub mod path;

use std::cmp::Ordering;

use fisher::Information6;
use nalgebra::Matrix6;
use pose_belief::Se3;
use rayon::prelude::*;

use crate::NbvError;
use crate::cost::validate_lambda;
use crate::parallel::{Parallelism, evaluate_all, with_threads};
use crate::prior::{PreparedCovariance, validated_information};
use crate::problem::ViewProblem;
use crate::progress::{Progress, ProgressCounter};
use crate::scorer::id_ranks;
use crate::symmetric::scoring_covariance;
use bounds::AdmissibleSets;
use fisher::symmetry::SymmetryQuotient;

/// Tangent dimension of SE(3).
const DIM: usize = 6;

/// One candidate view at the information level: its Fisher information
/// matrix (in the belief's tangent space, ξ = [ρ; φ]) and its motion cost.
#[derive(Debug, Clone, PartialEq)]
pub struct InformationTerm {
    /// The candidate's unique id.
    pub id: String,
    /// The view's Fisher information $J_v = \sum_i H_i^\top H_i / \sigma^2$.
    pub information: Matrix6<f64>,
    /// The view's motion cost (not yet multiplied by lambda).
    pub cost: f64,
}

/// A set-selection problem: a prior covariance, per-view information
/// matrices and costs, and the trade-off `lambda`.
#[derive(Debug, Clone)]
pub struct InformationProblem {
    prior: PreparedCovariance,
    ids: Vec<String>,
    information: Vec<Information6>,
    costs: Vec<f64>,
    /// `id_rank[v]` is the position of `ids[v]` in ascending id order; it is
    /// the tie-break (smaller id wins) used by every algorithm.
    id_rank: Vec<usize>,
    lambda: f64,
    /// The symmetry quotient the terms are in, for reporting standard deviations
    /// (`None`: the full tangent).
    quotient: Option<SymmetryQuotient>,
}

impl InformationProblem {
    /// Validates and prepares a problem.
    ///
    /// Errors: empty `terms`, duplicate ids, a prior covariance that is not
    /// finite, symmetric positive definite, an information matrix that is not
    /// finite, a non-finite cost, a `lambda` that is negative or not finite, or a
    /// `lambda · cost` that overflows ([`NbvError::ScoreOverflow`]).
    ///
    /// ```
    /// use nbv::select::{InformationProblem, InformationTerm};
    /// use nalgebra::Matrix6;
    /// let terms = vec![InformationTerm {
    ///     id: "a".into(),
    ///     information: Matrix6::identity(),
    ///     cost: 0.5,
    /// }];
    /// let problem = InformationProblem::new(Matrix6::identity(), terms, 0.1).unwrap();
    /// assert_eq!(problem.len(), 1);
    /// // f({a}) = ½ logdet(2 I) = 3 ln 2.
    /// approx::assert_relative_eq!(problem.set_gain_nats(&[0]).unwrap(), 3.0 * 2f64.ln(), epsilon = 1e-12);
    /// ```
    pub fn new(
        prior_covariance: Matrix6<f64>,
        terms: Vec<InformationTerm>,
        lambda: f64,
    ) -> Result<Self, NbvError> {
        if terms.is_empty() {
            return Err(NbvError::EmptyCandidates);
        }
        validate_lambda(lambda)?;
        let prior = PreparedCovariance::new(&prior_covariance)?;
        let mut ids = Vec::with_capacity(terms.len());
        let mut information = Vec::with_capacity(terms.len());
        let mut costs = Vec::with_capacity(terms.len());
        for (index, term) in terms.into_iter().enumerate() {
            let validated = validated_information(&term.id, index, &term.information)?;
            if !term.cost.is_finite() {
                return Err(NbvError::NonFiniteCost {
                    id: term.id,
                    value: term.cost,
                });
            }
            if !(lambda * term.cost).is_finite() {
                return Err(NbvError::ScoreOverflow {
                    id: term.id,
                    lambda,
                    cost: term.cost,
                });
            }
            ids.push(term.id);
            information.push(validated);
            costs.push(term.cost);
        }
        let id_rank = id_ranks(ids.iter().map(String::as_str))?;
        Ok(Self {
            prior,
            ids,
            information,
            costs,
            id_rank,
            lambda,
            quotient: None,
        })
    }

    /// Number of candidate views.
    ///
    /// ```
    /// # use nbv::select::{InformationProblem, InformationTerm};
    /// # use nalgebra::Matrix6;
    /// let t = |id: &str| InformationTerm { id: id.into(), information: Matrix6::zeros(), cost: 0.0 };
    /// let p = InformationProblem::new(Matrix6::identity(), vec![t("a"), t("b")], 0.0).unwrap();
    /// assert_eq!(p.len(), 2);
    /// ```
    pub fn len(&self) -> usize {
        self.ids.len()
    }

    /// Always `false`: a problem has at least one candidate.
    ///
    /// ```
    /// # use nbv::select::{InformationProblem, InformationTerm};
    /// # use nalgebra::Matrix6;
    /// let t = InformationTerm { id: "a".into(), information: Matrix6::zeros(), cost: 0.0 };
    /// assert!(!InformationProblem::new(Matrix6::identity(), vec![t], 0.0).unwrap().is_empty());
    /// ```
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// The candidate ids, in input order.
    ///
    /// ```
    /// # use nbv::select::{InformationProblem, InformationTerm};
    /// # use nalgebra::Matrix6;
    /// let t = InformationTerm { id: "a".into(), information: Matrix6::zeros(), cost: 0.0 };
    /// let p = InformationProblem::new(Matrix6::identity(), vec![t], 0.0).unwrap();
    /// assert_eq!(p.ids(), ["a".to_string()]);
    /// ```
    pub fn ids(&self) -> &[String] {
        &self.ids
    }

    /// The costs (before multiplication by lambda), in input order.
    ///
    /// ```
    /// # use nbv::select::{InformationProblem, InformationTerm};
    /// # use nalgebra::Matrix6;
    /// let t = InformationTerm { id: "a".into(), information: Matrix6::zeros(), cost: 2.5 };
    /// let p = InformationProblem::new(Matrix6::identity(), vec![t], 0.0).unwrap();
    /// approx::assert_relative_eq!(p.costs()[0], 2.5);
    /// ```
    pub fn costs(&self) -> &[f64] {
        &self.costs
    }

    /// The trade-off between nats of gain and units of cost.
    ///
    /// ```
    /// # use nbv::select::{InformationProblem, InformationTerm};
    /// # use nalgebra::Matrix6;
    /// let t = InformationTerm { id: "a".into(), information: Matrix6::zeros(), cost: 0.0 };
    /// let p = InformationProblem::new(Matrix6::identity(), vec![t], 0.25).unwrap();
    /// approx::assert_relative_eq!(p.lambda(), 0.25);
    /// ```
    pub fn lambda(&self) -> f64 {
        self.lambda
    }

    /// The gain $f(S)$ of a set of views given by index, computed directly as
    /// $\tfrac12 \log\det(I + L^\top (\sum_{v \in S} J_v) L)$ (not through the
    /// greedy chain). Repeated indices count once.
    ///
    /// Errors: an index out of range; [`NbvError::GainNotComputable`] (naming the set) when
    /// extreme values overflow.
    ///
    /// ```
    /// # use nbv::select::{InformationProblem, InformationTerm};
    /// # use nalgebra::Matrix6;
    /// let t = |id: &str| InformationTerm { id: id.into(), information: Matrix6::identity(), cost: 0.0 };
    /// let p = InformationProblem::new(Matrix6::identity(), vec![t("a"), t("b")], 0.0).unwrap();
    /// // ½ logdet(I + 2 I) = 3 ln 3.
    /// approx::assert_relative_eq!(p.set_gain_nats(&[0, 1]).unwrap(), 3.0 * 3f64.ln(), epsilon = 1e-12);
    /// ```
    pub fn set_gain_nats(&self, indices: &[usize]) -> Result<f64, NbvError> {
        let mut total = Matrix6::zeros();
        let seen = self.mark_distinct(indices, |index| {
            total += self.information[index].matrix();
        })?;
        let total = validated_information("set", 0, &total)?;
        self.prior.gain_nats(&total, || {
            let ids: Vec<&str> = (0..self.len())
                .filter(|&v| seen[v])
                .map(|v| self.ids[v].as_str())
                .collect();
            format!("the set of candidates {ids:?}")
        })
    }

    /// The cost $c(S)$ of a set of views given by index (repeats count once).
    ///
    /// Errors: an index out of range.
    ///
    /// ```
    /// # use nbv::select::{InformationProblem, InformationTerm};
    /// # use nalgebra::Matrix6;
    /// let t = |id: &str, c| InformationTerm { id: id.into(), information: Matrix6::zeros(), cost: c };
    /// let p = InformationProblem::new(Matrix6::identity(), vec![t("a", 1.0), t("b", 2.0)], 0.0).unwrap();
    /// approx::assert_relative_eq!(p.set_cost(&[0, 1, 1]).unwrap(), 3.0);
    /// ```
    pub fn set_cost(&self, indices: &[usize]) -> Result<f64, NbvError> {
        let mut total = 0.0;
        self.mark_distinct(indices, |index| total += self.costs[index])?;
        Ok(total)
    }

    /// Which candidates `indices` names, as one flag per candidate, calling `first` with
    /// each index the first time it appears (in the order given); an index out of range
    /// is an error.
    fn mark_distinct(
        &self,
        indices: &[usize],
        mut first: impl FnMut(usize),
    ) -> Result<Vec<bool>, NbvError> {
        let mut seen = vec![false; self.len()];
        for &index in indices {
            let flag = seen
                .get_mut(index)
                .ok_or_else(|| NbvError::IndexOutOfRange {
                    index,
                    len: self.len(),
                })?;
            if !*flag {
                *flag = true;
                first(index);
            }
        }
        Ok(seen)
    }

    /// Selects up to `options.k` views; see [`SelectionAlgorithm`].
    ///
    /// Errors: a thread pool that cannot be built; a marginal gain that
    /// cannot be computed ([`NbvError::GainNotComputable`], naming the first
    /// such candidate in input order, whatever the thread count); a posterior
    /// covariance that stops being positive definite; for distorted greedy, a
    /// negative cost.
    ///
    /// ```
    /// use nbv::select::{InformationProblem, InformationTerm, SelectOptions};
    /// use nalgebra::Matrix6;
    /// let diag = |d: [f64; 6]| Matrix6::from_diagonal(&d.into());
    /// let terms = vec![
    ///     InformationTerm { id: "x".into(), information: diag([4.0, 0.0, 0.0, 0.0, 0.0, 0.0]), cost: 0.0 },
    ///     InformationTerm { id: "x2".into(), information: diag([4.0, 0.0, 0.0, 0.0, 0.0, 0.0]), cost: 0.0 },
    ///     InformationTerm { id: "y".into(), information: diag([0.0, 1.0, 0.0, 0.0, 0.0, 0.0]), cost: 0.0 },
    /// ];
    /// let problem = InformationProblem::new(Matrix6::identity(), terms, 0.0).unwrap();
    /// let selection = problem.select(&SelectOptions::new(2)).unwrap();
    /// // x first (½ ln 5); then y (½ ln 2) beats x2 (½ ln(9/5)).
    /// let ids: Vec<&str> = selection.picks.iter().map(|p| p.id.as_str()).collect();
    /// assert_eq!(ids, ["x", "y"]);
    /// approx::assert_relative_eq!(selection.total_gain_nats, 0.5 * 10f64.ln(), epsilon = 1e-12);
    /// assert!(selection.gain_upper_bound_nats >= selection.total_gain_nats);
    /// ```
    pub fn select(&self, options: &SelectOptions) -> Result<Selection, NbvError> {
        if options.path {
            // An information-level problem knows each view's own cost only: every leg
            // into a view costs that, wherever it starts.
            let leg = |_: Option<usize>, to: usize| {
                self.costs
                    .get(to)
                    .copied()
                    .ok_or_else(|| NbvError::IndexOutOfRange {
                        index: to,
                        len: self.len(),
                    })
            };
            return self.select_along_path(options, &leg);
        }
        with_threads(options.parallelism, || self.select_in_pool(options))?
    }

    fn select_in_pool(&self, options: &SelectOptions) -> Result<Selection, NbvError> {
        let parallel = !options.parallelism.is_serial();
        let k = options.k.min(self.len());
        let singleton_gains =
            self.marginal_gains(&self.prior, &vec![false; self.len()], parallel)?;
        let (run, sets) = match options.algorithm {
            SelectionAlgorithm::Greedy => (self.greedy(k, parallel)?, AdmissibleSets::ExactlyK),
            SelectionAlgorithm::LazyGreedy => (
                self.lazy_greedy(k, &singleton_gains)?,
                AdmissibleSets::ExactlyK,
            ),
            SelectionAlgorithm::DistortedGreedy => {
                (self.distorted_greedy(k, parallel)?, AdmissibleSets::AtMostK)
            }
        };
        self.finish(run, k, &singleton_gains, parallel, sets)
    }

    /// Marginal gains of every view w.r.t. `belief`, 0 for views already in
    /// the set. Collected in input order, so parallel == serial bitwise, and
    /// a failure reports the first failing view in input order, as a serial
    /// run does: rayon's `collect` into a `Result` returns an arbitrary
    /// failure, so on failure the views are re-evaluated serially (the
    /// success path pays nothing for this).
    fn marginal_gains(
        &self,
        belief: &PreparedCovariance,
        selected: &[bool],
        parallel: bool,
    ) -> Result<Vec<f64>, NbvError> {
        let eval = |v: usize| -> Result<f64, NbvError> {
            if selected[v] {
                Ok(0.0)
            } else {
                self.gain_of(belief, v)
            }
        };
        if parallel {
            let gains: Result<Vec<f64>, NbvError> =
                (0..self.len()).into_par_iter().map(eval).collect();
            if gains.is_ok() {
                return gains;
            }
        }
        (0..self.len()).map(eval).collect()
    }

    /// Marginal gain of candidate `v` w.r.t. `belief`; the error names it.
    fn gain_of(&self, belief: &PreparedCovariance, v: usize) -> Result<f64, NbvError> {
        belief.gain_nats(&self.information[v], || {
            format!("candidate {:?} (index {v})", self.ids[v])
        })
    }

    /// `true` when candidate `a` with value `va` beats `b` with value `vb`:
    /// larger value first, then smaller id.
    fn beats(&self, a: usize, va: f64, b: usize, vb: f64) -> bool {
        match va.total_cmp(&vb) {
            Ordering::Greater => true,
            Ordering::Less => false,
            Ordering::Equal => self.id_rank[a] < self.id_rank[b],
        }
    }
}

impl ViewProblem {
    /// The information-level problem: each candidate's $J_v$ (accumulated in
    /// parallel over views, collected in input order) and cost, with the
    /// belief's covariance and this problem's `lambda`.
    ///
    /// Errors: a cost model returning NaN or infinity; a thread pool that
    /// cannot be built.
    ///
    /// ```
    /// use nbv::problem::{Candidate, ViewProblem};
    /// use camera::{Camera, ObjectPoints, PinholeIntrinsics};
    /// use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// use nalgebra::Point3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)), Matrix6::identity() * 1e-4)?;
    /// let points = ObjectPoints::try_new(&[Point3::origin()], None)?;
    /// let problem = ViewProblem::try_new(vec![Candidate::new("c", Se3::identity())], camera, camera::PixelNoise::try_new(1.0)?, belief, points)?;
    /// let info = problem.information_problem(nbv::parallel::Parallelism::Serial)?;
    /// approx::assert_relative_eq!(info.set_gain_nats(&[0])?, (1.0 + 6.25f64).ln(), max_relative = 1e-12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn information_problem(
        &self,
        parallelism: Parallelism,
    ) -> Result<InformationProblem, NbvError> {
        self.information_problem_reporting(parallelism, None)
    }

    fn information_problem_reporting(
        &self,
        parallelism: Parallelism,
        progress: Option<&ProgressCounter<'_>>,
    ) -> Result<InformationProblem, NbvError> {
        if self.hypotheses().is_some() {
            return Err(NbvError::NeedsSingleGaussian {
                operation: "set selection",
            });
        }
        let n = self.candidates().len();
        let term = |index: usize| -> Result<InformationTerm, NbvError> {
            let (information, seen, _) = self.accumulate(index)?;
            // A view that sees nothing carries no information, as ranking scores it (the
            // accumulator of a pose too extreme to project anything may hold NaN).
            let information = match (seen, self.scorer().symmetry_quotient()) {
                (0, _) => Matrix6::zeros(),
                (_, None) => information,
                // The symmetry hook: the efficient information about the quotient.
                (_, Some(q)) => q.efficient_information(&information).map_err(|source| {
                    NbvError::InvalidInformation {
                        id: self.candidates()[index].id.clone(),
                        index,
                        source,
                    }
                })?,
            };
            Ok(InformationTerm {
                id: self.candidates()[index].id.clone(),
                information,
                cost: self.cost(index)?,
            })
        };
        // What a failed view's slot holds until the error is returned.
        let placeholder = || InformationTerm {
            id: String::new(),
            information: Matrix6::zeros(),
            cost: 0.0,
        };
        let terms: Vec<InformationTerm> = if parallelism.is_serial() {
            evaluate_all(n, None, progress, term, placeholder)?
        } else {
            let pool = parallelism.local_pool()?;
            evaluate_all(n, Some(&pool), progress, term, placeholder)?
        };
        let quotient = self.scorer().symmetry_quotient();
        let mut problem = InformationProblem::new(
            scoring_covariance(quotient, self.belief().covariance()),
            terms,
            self.lambda(),
        )?;
        problem.quotient = quotient.copied();
        Ok(problem)
    }

    /// Selects up to `options.k` views (see [`InformationProblem::select`]).
    ///
    /// Errors: as [`ViewProblem::information_problem`] and
    /// [`InformationProblem::select`].
    ///
    /// ```
    /// use nbv::problem::{Candidate, ViewProblem};
    /// use nbv::select::SelectOptions;
    /// use camera::{Camera, ObjectPoints, PinholeIntrinsics};
    /// use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// use nalgebra::Point3;
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)), Matrix6::identity() * 1e-4)?;
    /// let points = ObjectPoints::try_new(&[Point3::origin(), Point3::new(0.2, 0.1, 0.0)], None)?;
    /// let left = Se3::from_translation(Vector3::new(-0.3, 0.0, 0.0));
    /// let candidates = vec![Candidate::new("front", Se3::identity()), Candidate::new("left", left)];
    /// let problem = ViewProblem::try_new(candidates, camera, camera::PixelNoise::try_new(1.0)?, belief, points)?;
    /// let selection = problem.select(&SelectOptions::new(2))?;
    /// assert_eq!(selection.picks.len(), 2);
    /// assert!(selection.gain_upper_bound_nats >= selection.total_gain_nats);
    /// approx::assert_relative_eq!(
    ///     selection.total_gain_nats,
    ///     problem.information_problem(Default::default())?.set_gain_nats(&[0, 1])?,
    ///     max_relative = 1e-10
    /// );
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn select(&self, options: &SelectOptions) -> Result<Selection, NbvError> {
        let information = self.information_problem(options.parallelism)?;
        self.select_on(&information, options)
    }

    /// Selects on `information` (this problem's), along the path when `options.path`, and
    /// sets each visit's pose.
    fn select_on(
        &self,
        information: &InformationProblem,
        options: &SelectOptions,
    ) -> Result<Selection, NbvError> {
        let mut selection = if options.path {
            information.select_along_path(options, &|from, to| self.leg_cost(from, to))?
        } else {
            information.select(options)?
        };
        for visit in &mut selection.visits {
            visit.t_world_camera = self.candidates().get(visit.index).map(|c| c.t_world_camera);
        }
        Ok(selection)
    }

    /// The cost of driving to candidate `to` from candidate `from` (`None`: from the
    /// current view), the leg cost of a path ([`path`]): the scorer's cost
    /// ([`ViewScorer::cost`](crate::scorer::ViewScorer::cost)) of `to` with the camera at
    /// `from`'s pose.
    ///
    /// Errors: an index out of range; a cost that is NaN or infinite.
    ///
    /// ```
    /// # use nbv::problem::{Candidate, ViewProblem};
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics};
    /// # use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// # use nalgebra::Point3;
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let belief = PoseGaussian::try_new(Se3::from_translation(Vector3::new(0.0, 0.0, 2.0)), Matrix6::identity() * 1e-4)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.1, 0.0, 0.0)], None)?;
    /// let at = |x: f64| Se3::from_translation(Vector3::new(x, 0.0, 0.0));
    /// let candidates = vec![Candidate::new("a", at(0.5)), Candidate::new("b", at(0.2))];
    /// let problem = ViewProblem::try_new(candidates, camera, camera::PixelNoise::try_new(1.0)?, belief, points)?
    ///     .with_current_view(Some(at(0.0)))?;
    /// // Default weights, 1 per metre: 0.3 m from a to b, 0.5 m from the current view to a.
    /// approx::assert_relative_eq!(problem.leg_cost(Some(0), 1)?, 0.3, max_relative = 1e-15);
    /// approx::assert_relative_eq!(problem.leg_cost(None, 0)?, 0.5);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn leg_cost(&self, from: Option<usize>, to: usize) -> Result<f64, NbvError> {
        let start = match from {
            Some(index) => Some(
                &self
                    .candidates()
                    .get(index)
                    .ok_or_else(|| NbvError::IndexOutOfRange {
                        index,
                        len: self.candidates().len(),
                    })?
                    .t_world_camera,
            ),
            None => self.current_view(),
        };
        self.scorer().cost(to, start)
    }

    /// [`ViewProblem::select`], calling `progress` as the candidates' Fisher
    /// information is accumulated (the views × points part of the work; the
    /// greedy rounds that follow work on 6 × 6 matrices and are not counted).
    /// Same guarantees as [`ViewProblem::rank_with_progress`]; the selection
    /// is bit-identical to the one without a callback.
    ///
    /// ```
    /// use std::sync::atomic::{AtomicUsize, Ordering};
    /// use nbv_scene::generate::{generate_scene, GenerateOptions};
    /// use nbv::progress::Progress;
    /// use nbv::select::SelectOptions;
    /// let problem = generate_scene(&GenerateOptions { points: 20, views: 50, ..Default::default() })?.to_problem()?;
    /// let last = AtomicUsize::new(0);
    /// let options = SelectOptions::new(3).with_threads(Some(2));
    /// let selection = problem.select_with_progress(&options, &|p: Progress| last.store(p.done, Ordering::Relaxed))?;
    /// assert_eq!(last.load(Ordering::Relaxed), 50);
    /// let plain = problem.select(&options)?;
    /// assert_eq!(selection, plain);
    /// approx::assert_relative_eq!(selection.total_gain_nats, plain.total_gain_nats);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn select_with_progress(
        &self,
        options: &SelectOptions,
        progress: &(dyn Fn(Progress) + Sync),
    ) -> Result<Selection, NbvError> {
        let counter = ProgressCounter::new(progress, self.candidates().len());
        let information =
            self.information_problem_reporting(options.parallelism, Some(&counter))?;
        self.select_on(&information, options)
    }
}

/// State of one selection run.
struct Run {
    belief: PreparedCovariance,
    selected: Vec<bool>,
    picks: Vec<SelectedView>,
    evaluations: usize,
}

impl Run {
    fn new(prior: PreparedCovariance, n: usize) -> Self {
        Self {
            belief: prior,
            selected: vec![false; n],
            picks: Vec::new(),
            evaluations: 0,
        }
    }

    /// Takes view `v` with marginal gain `gain`, charged `cost` (the view's own cost, or
    /// along a path the cost of inserting it).
    fn pick(
        &mut self,
        problem: &InformationProblem,
        v: usize,
        gain: f64,
        cost: f64,
    ) -> Result<(), NbvError> {
        self.belief = self.belief.posterior(&problem.information[v])?;
        self.selected[v] = true;
        let cumulative = self.picks.last().map_or(0.0, |p| p.cumulative_gain_nats) + gain;
        self.picks.push(SelectedView {
            id: problem.ids[v].clone(),
            index: v,
            marginal_gain_nats: gain,
            cost,
            marginal_score: gain - problem.lambda * cost,
            cumulative_gain_nats: cumulative,
        });
        Ok(())
    }
}

/// Which set-selection algorithm to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SelectionAlgorithm {
    /// Plain greedy on the marginal score: `k` full passes over the views.
    Greedy,
    /// Greedy with lazy evaluation: identical picks, far fewer evaluations.
    #[default]
    LazyGreedy,
    /// Distorted greedy (Harshaw et al. 2019) for `gain − lambda·cost`;
    /// needs non-negative costs and may pick fewer than `k` views.
    DistortedGreedy,
}

/// Options for [`InformationProblem::select`] and
/// [`ViewProblem::select`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SelectOptions {
    /// How many views to select (fewer if the candidates run out).
    pub k: usize,
    /// The algorithm.
    pub algorithm: SelectionAlgorithm,
    /// How many threads to use; results do not depend on this.
    pub parallelism: Parallelism,
    /// Charge the path visiting the picks (cheapest insertion, [`path`]) instead of each
    /// view's cost from the current pose.
    pub path: bool,
}

impl SelectOptions {
    /// Lazy greedy for `k` views on rayon's default threads.
    ///
    /// ```
    /// use nbv::select::{SelectOptions, SelectionAlgorithm};
    /// let options = SelectOptions::new(3);
    /// assert_eq!(options.k, 3);
    /// assert_eq!(options.algorithm, SelectionAlgorithm::LazyGreedy);
    /// ```
    pub fn new(k: usize) -> Self {
        Self {
            k,
            algorithm: SelectionAlgorithm::default(),
            parallelism: Parallelism::Available,
            path: false,
        }
    }

    /// The same options, charging the path visiting the picks when `path` is `true`
    /// ([`ViewProblem::select`], [`InformationProblem::select_along_path`]).
    ///
    /// ```
    /// use nbv::select::SelectOptions;
    /// assert!(SelectOptions::new(3).with_path(true).path);
    /// assert!(!SelectOptions::new(3).path);
    /// ```
    pub fn with_path(mut self, path: bool) -> Self {
        self.path = path;
        self
    }

    /// The same options with another algorithm.
    ///
    /// ```
    /// use nbv::select::{SelectOptions, SelectionAlgorithm};
    /// let options = SelectOptions::new(3).with_algorithm(SelectionAlgorithm::Greedy);
    /// assert_eq!(options.algorithm, SelectionAlgorithm::Greedy);
    /// ```
    pub fn with_algorithm(mut self, algorithm: SelectionAlgorithm) -> Self {
        self.algorithm = algorithm;
        self
    }

    /// The same options with an optional thread count ([`Parallelism::from_count`]).
    ///
    /// ```
    /// use nbv::parallel::Parallelism;
    /// use nbv::select::SelectOptions;
    /// assert_eq!(SelectOptions::new(3).with_threads(Some(2)).parallelism, Parallelism::threads(2));
    /// ```
    pub fn with_threads(self, threads: Option<usize>) -> Self {
        self.with_parallelism(Parallelism::from_count(threads))
    }

    /// The same options with the given parallelism.
    ///
    /// ```
    /// use nbv::parallel::Parallelism;
    /// use nbv::select::SelectOptions;
    /// assert!(SelectOptions::new(3).with_parallelism(Parallelism::Serial).parallelism.is_serial());
    /// ```
    pub fn with_parallelism(mut self, parallelism: Parallelism) -> Self {
        self.parallelism = parallelism;
        self
    }
}

/// One selected view, in pick order.
///
/// Serialised (serde) in the `nbv select --format json` shape: `id`, `marginal_gain`,
/// `cost`, `score`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SelectedView {
    /// Candidate id.
    pub id: String,
    /// Position of the candidate in the input order.
    #[serde(skip)]
    pub index: usize,
    /// Marginal gain given all earlier picks, in nats.
    #[serde(rename = "marginal_gain")]
    pub marginal_gain_nats: f64,
    /// The view's cost (before multiplication by lambda).
    pub cost: f64,
    /// `marginal_gain_nats − lambda · cost`.
    #[serde(rename = "score")]
    pub marginal_score: f64,
    /// Gain of this pick and all earlier ones together, in nats.
    #[serde(skip)]
    pub cumulative_gain_nats: f64,
}

/// The result of a set selection.
///
/// Serialised (serde) in the `nbv select --format json` shape: `selected`, `total_gain`,
/// `total_cost`, `total_score`, `upper_bound` (the gain bound), `posterior_std`,
/// `std_axes`, `path`, `visits`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Selection {
    /// The picks in the order they were made.
    #[serde(rename = "selected")]
    pub picks: Vec<SelectedView>,
    /// $f(S)$: gain of the whole set in nats (sum of the marginal gains).
    #[serde(rename = "total_gain")]
    pub total_gain_nats: f64,
    /// $c(S)$: sum of the picks' costs.
    pub total_cost: f64,
    /// $f(S) - \lambda c(S)$.
    pub total_score: f64,
    /// Upper bound on $\max_{|O| \le k} f(O)$: the smaller of
    /// $f(A) + \sum$ (the `k` largest $\Delta(v \mid A)$) over $A = \emptyset$
    /// and $A = S$. The gap to `total_gain_nats` bounds the suboptimality.
    #[serde(rename = "upper_bound")]
    pub gain_upper_bound_nats: f64,
    /// Upper bound on the best score $f(O) - \lambda c(O)$ of the sets the method
    /// chooses among, built the same way: over $|O| = k$ from the `k` largest
    /// $\Delta(v \mid A) - \lambda c(v)$ for greedy and lazy greedy (which always
    /// fill the set), over $|O| \le k$ from the `k` largest
    /// $\max(0, \Delta(v \mid A) - \lambda c(v))$ for distorted greedy (which may
    /// return fewer views, or none).
    #[serde(skip)]
    pub score_upper_bound: f64,
    /// Posterior standard deviation per tangent axis after all picks
    /// ($[\rho_x, \rho_y, \rho_z, \phi_x, \phi_y, \phi_z]$, metres then radians), or
    /// per coordinate of the pose modulo a continuous symmetry, zero-padded: the axes are
    /// named in `std_axes`.
    pub posterior_std: [f64; DIM],
    /// The name of each `posterior_std` entry (and of `prior_std` in a ranking):
    /// `rho_x` … `phi_z`, or the symmetry quotient's coordinates (`axis_point_x` …
    /// `tilt_c`, `centre_x` …) and `None` for the padding.
    pub std_axes: [Option<&'static str>; DIM],
    /// How many marginal gains were evaluated while selecting (excluding the
    /// bound computation); shows what lazy evaluation saves.
    #[serde(skip)]
    pub gain_evaluations: usize,
    /// Whether the costs are charged along the path visiting the picks
    /// ([`InformationProblem::select_along_path`]) rather than each from the current pose.
    pub path: bool,
    /// The picks in visiting order, each with the cost charged for it: along a path, the
    /// leg from the previous visit (the first from the current pose); otherwise the pick
    /// order, each view's cost from the current pose. The costs sum to `total_cost`.
    pub visits: Vec<Visit>,
}

/// One view of a selection in visiting order.
///
/// Serialised (serde) in the `nbv select --format json` shape: `id`, `pose`
/// (`T_world_camera`, when known), `cost`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Visit {
    /// Candidate id.
    pub id: String,
    /// Position of the candidate in the input order.
    #[serde(skip)]
    pub index: usize,
    /// The camera pose to drive to; set by [`ViewProblem::select`], `None` from an
    /// [`InformationProblem`], which has no poses.
    #[serde(rename = "pose", skip_serializing_if = "Option::is_none")]
    pub t_world_camera: Option<Se3>,
    /// The cost charged for this visit (before multiplication by lambda).
    pub cost: f64,
}

impl Selection {
    /// The ids of the picks, in pick order.
    ///
    /// ```
    /// use nbv::select::{InformationProblem, InformationTerm, SelectOptions};
    /// use nalgebra::Matrix6;
    /// let t = InformationTerm { id: "only".into(), information: Matrix6::identity(), cost: 0.0 };
    /// let problem = InformationProblem::new(Matrix6::identity(), vec![t], 0.0).unwrap();
    /// let selection = problem.select(&SelectOptions::new(5)).unwrap();
    /// assert_eq!(selection.ids(), ["only"]);
    /// approx::assert_relative_eq!(selection.total_gain_nats, 3.0 * 2f64.ln(), epsilon = 1e-12);
    /// ```
    pub fn ids(&self) -> Vec<&str> {
        self.picks.iter().map(|p| p.id.as_str()).collect()
    }
}
