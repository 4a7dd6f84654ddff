//! Visiting a set of views along one path, and greedy selection that charges the path.
//!
//! A robot that takes views $v_1, \dots, v_k$ drives from its current pose $s$ to
//! $v_1$, then to $v_2$, and so on. The cost of the set is the cost of that path,
//!
//! $$
//! c_{\text{path}}(v_1, \dots, v_k) = \ell(s, v_1) + \textstyle\sum_{i=2}^{k} \ell(v_{i-1}, v_i),
//! $$
//!
//! with the leg cost $\ell(a, b)$ the scorer's cost of view $b$ from the camera at $a$
//! ([`crate::scorer::ViewScorer::cost`]: $b$'s fixed cost plus the motion cost). The
//! cheapest order is an open travelling-salesman path, NP-hard in general; this module
//! orders views by **cheapest insertion**: a path is grown one view at a time, each view
//! going into the gap (or onto the end) where it adds the least cost,
//!
//! $$
//! \delta(v \mid P) = \min_{\text{gaps } (a, b) \text{ of } P} \ell(a, v) + \ell(v, b) - \ell(a, b)
//! \quad\text{(or } \ell(z, v) \text{ after the last view } z\text{)}.
//! $$
//!
//! The path it returns is a feasible order, so its cost is never below the optimal order's;
//! it is optimal for one and two views (both orders are compared) and whenever the views
//! lie along a ray from the start with a motion cost that adds up along it. Selection
//! along a path ([`InformationProblem::select_along_path`]) is greedy on
//! $\Delta(v \mid S) - \lambda\,\delta(v \mid P_S)$: each pick is the view whose marginal
//! gain minus its insertion cost is largest, inserted where it costs least. Derivation and
//! the approximation: `docs/derivations/view-selection.md`, section 8.

use super::{InformationProblem, Run, SelectOptions, Selection, SelectionAlgorithm};
use crate::NbvError;
use crate::parallel::with_threads;

/// The views of a set in visiting order, with the cost of the leg into each.
///
/// `leg_costs[i]` is the cost of the leg into `order[i]`: from `order[i − 1]`, or from the
/// camera's current pose for `i = 0`. A leg cost is any function
/// `FnMut(from: Option<usize>, to: usize) -> Result<f64, NbvError>` of view indices, `None`
/// meaning the current pose; [`crate::problem::ViewProblem::leg_cost`] is the scorer's.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct VisitingOrder {
    /// View indices in visiting order.
    pub order: Vec<usize>,
    /// The cost of the leg into each view of `order`.
    pub leg_costs: Vec<f64>,
}

impl VisitingOrder {
    /// The cost of the whole path, the sum of its legs.
    ///
    /// ```
    /// use nbv::select::path::VisitingOrder;
    /// let path = VisitingOrder { order: vec![2, 0], leg_costs: vec![1.5, 0.25] };
    /// approx::assert_relative_eq!(path.total_cost(), 1.75);
    /// ```
    pub fn total_cost(&self) -> f64 {
        self.leg_costs.iter().sum()
    }

    /// The cheapest place to insert view `v`: `(position, added cost)`, position `i` meaning
    /// before `order[i]` and `order.len()` meaning after the last view. Ties go to the later
    /// position, so a leg cost that ignores where it starts from appends views in order.
    ///
    /// Errors: whatever `leg` returns.
    ///
    /// ```
    /// use nbv::select::path::VisitingOrder;
    /// // Views on a line at x = 0, 1, 2 (indices 0, 1, 2), the camera at x = 0.
    /// let x = [0.0_f64, 1.0, 2.0];
    /// let leg = |from: Option<usize>, to: usize| Ok((x[to] - from.map_or(0.0, |f| x[f])).abs());
    /// let path = VisitingOrder { order: vec![0, 2], leg_costs: vec![0.0, 2.0] };
    /// // View 1 between views 0 and 2 adds nothing; after view 2 it would add 1.
    /// let (position, added) = path.cheapest_insertion(1, leg)?;
    /// assert_eq!(position, 1);
    /// approx::assert_relative_eq!(added, 0.0);
    /// # Ok::<(), nbv::NbvError>(())
    /// ```
    pub fn cheapest_insertion<F>(&self, v: usize, mut leg: F) -> Result<(usize, f64), NbvError>
    where
        F: FnMut(Option<usize>, usize) -> Result<f64, NbvError>,
    {
        let mut best: Option<(usize, f64)> = None;
        for position in 0..=self.order.len() {
            let added = self.insertion_cost(v, position, &mut leg)?;
            // `<=`: a tie goes to the later position.
            if best.is_none_or(|(_, b)| added.total_cmp(&b).is_le()) {
                best = Some((position, added));
            }
        }
        Ok(best.unwrap_or((0, 0.0)))
    }

    /// The cost added by inserting `v` at `position` (see [`Self::cheapest_insertion`]).
    fn insertion_cost<F>(&self, v: usize, position: usize, leg: &mut F) -> Result<f64, NbvError>
    where
        F: FnMut(Option<usize>, usize) -> Result<f64, NbvError>,
    {
        let from = position.checked_sub(1).map(|p| self.order[p]);
        let into = leg(from, v)?;
        match self.order.get(position) {
            Some(&next) => Ok(into + leg(Some(v), next)? - self.leg_costs[position]),
            None => Ok(into),
        }
    }

    /// Inserts view `v` at `position` (`0..=len`), recomputing the two legs it touches.
    ///
    /// Errors: whatever `leg` returns; [`NbvError::IndexOutOfRange`] for a position past
    /// the end.
    ///
    /// ```
    /// use nbv::select::path::VisitingOrder;
    /// let x = [0.0_f64, 1.0, 2.0];
    /// let leg = |from: Option<usize>, to: usize| Ok((x[to] - from.map_or(0.0, |f| x[f])).abs());
    /// let mut path = VisitingOrder::default();
    /// path.insert(2, 0, leg)?;
    /// path.insert(1, 0, leg)?;
    /// assert_eq!(path.order, [1, 2]);
    /// assert_eq!(path.leg_costs, [1.0, 1.0]);
    /// # Ok::<(), nbv::NbvError>(())
    /// ```
    pub fn insert<F>(&mut self, v: usize, position: usize, mut leg: F) -> Result<(), NbvError>
    where
        F: FnMut(Option<usize>, usize) -> Result<f64, NbvError>,
    {
        if position > self.order.len() {
            return Err(NbvError::IndexOutOfRange {
                index: position,
                len: self.order.len() + 1,
            });
        }
        let from = position.checked_sub(1).map(|p| self.order[p]);
        let into = leg(from, v)?;
        if let Some(&next) = self.order.get(position) {
            self.leg_costs[position] = leg(Some(v), next)?;
        }
        self.order.insert(position, v);
        self.leg_costs.insert(position, into);
        Ok(())
    }
}

/// The cost of visiting `order` from the current pose: $\ell(s, v_1) + \sum \ell(v_{i-1}, v_i)$.
///
/// Errors: whatever `leg` returns.
///
/// ```
/// use nbv::select::path::path_cost;
/// let x = [0.0_f64, 1.0, 2.0];
/// let leg = |from: Option<usize>, to: usize| Ok((x[to] - from.map_or(0.0, |f| x[f])).abs());
/// approx::assert_relative_eq!(path_cost(&[2, 1, 0], leg)?, 4.0);
/// approx::assert_relative_eq!(path_cost(&[0, 1, 2], leg)?, 2.0);
/// # Ok::<(), nbv::NbvError>(())
/// ```
pub fn path_cost<F>(order: &[usize], mut leg: F) -> Result<f64, NbvError>
where
    F: FnMut(Option<usize>, usize) -> Result<f64, NbvError>,
{
    let mut total = 0.0;
    let mut from = None;
    for &v in order {
        total += leg(from, v)?;
        from = Some(v);
    }
    Ok(total)
}

/// Orders a fixed set of views by cheapest insertion: starting from the empty path, the
/// view with the smallest insertion cost (ties: the earlier in `views`) goes in at its
/// cheapest position, until all are placed. The result's cost is at least the optimal
/// order's; see the module documentation for when it is exact.
///
/// Repeated indices in `views` are visited once.
///
/// Errors: whatever `leg` returns.
///
/// ```
/// use nbv::select::path::cheapest_insertion_order;
/// // Views at x = 3, 1, 2 (indices 0, 1, 2), the camera at x = 0: visit 1, 2, 3.
/// let x = [3.0_f64, 1.0, 2.0];
/// let leg = |from: Option<usize>, to: usize| Ok((x[to] - from.map_or(0.0, |f| x[f])).abs());
/// let path = cheapest_insertion_order(&[0, 1, 2], leg)?;
/// assert_eq!(path.order, [1, 2, 0]);
/// approx::assert_relative_eq!(path.total_cost(), 3.0);
/// # Ok::<(), nbv::NbvError>(())
/// ```
pub fn cheapest_insertion_order<F>(views: &[usize], mut leg: F) -> Result<VisitingOrder, NbvError>
where
    F: FnMut(Option<usize>, usize) -> Result<f64, NbvError>,
{
    let mut remaining: Vec<usize> = Vec::with_capacity(views.len());
    for &v in views {
        if !remaining.contains(&v) {
            remaining.push(v);
        }
    }
    let mut path = VisitingOrder::default();
    while !remaining.is_empty() {
        let mut best: Option<(usize, usize, f64)> = None;
        for (i, &v) in remaining.iter().enumerate() {
            let (position, added) = path.cheapest_insertion(v, &mut leg)?;
            // `<`: a tie keeps the earlier view.
            if best.is_none_or(|(_, _, b)| added.total_cmp(&b).is_lt()) {
                best = Some((i, position, added));
            }
        }
        let Some((i, position, _)) = best else { break };
        let v = remaining.remove(i);
        path.insert(v, position, &mut leg)?;
    }
    Ok(path)
}

impl InformationProblem {
    /// Greedy selection of up to `options.k` views that charges the path visiting them:
    /// each pick maximises $\Delta(v \mid S) - \lambda\,\delta(v \mid P_S)$, the marginal
    /// gain minus the cost of inserting $v$ where it adds least into the path $P_S$ of the
    /// views already picked (ties: smaller id), and goes there. `leg(from, to)` is the cost
    /// of view `to` from view `from` (`None`: from the current pose); it must not depend on
    /// anything else.
    ///
    /// The result's [`Selection::visits`] is the path in visiting order, each with its leg
    /// cost; each pick's `cost` is the insertion cost it paid, and `total_cost` the path's
    /// cost. The gain bound is that of [`InformationProblem::select`], and it is also the
    /// score bound (a path's cost is not a sum of per-view costs, so the modular bound does
    /// not hold; but path costs are ≥ 0 and λ ≥ 0, so a score never exceeds its gain). Greedy and lazy greedy both run plain greedy here (an insertion cost can grow
    /// as the path changes, so lazy evaluation's stale bounds are not valid).
    ///
    /// Errors: [`NbvError::PathNeedsGreedy`] for distorted greedy; as
    /// [`InformationProblem::select`]; whatever `leg` returns.
    ///
    /// ```
    /// use nbv::select::{InformationProblem, InformationTerm, SelectOptions};
    /// use nalgebra::Matrix6;
    /// // Three equally informative views on a line at x = 1, 2, 3 (axes 0, 1, 2 of ξ),
    /// // the camera at x = 0, 1 per metre.
    /// let x = [1.0, 2.0, 3.0];
    /// let terms: Vec<InformationTerm> = (0..3)
    ///     .map(|i| {
    ///         let mut j = Matrix6::zeros();
    ///         j[(i, i)] = 3.0;
    ///         InformationTerm { id: format!("x{}", x[i]), information: j, cost: x[i] }
    ///     })
    ///     .collect();
    /// let problem = InformationProblem::new(Matrix6::identity(), terms, 0.1)?;
    /// let leg = |from: Option<usize>, to: usize| Ok((x[to] - from.map_or(0.0, |f| x[f])).abs());
    /// let selection = problem.select_along_path(&SelectOptions::new(3), &leg)?;
    /// // The path from x = 0 through all three costs 3 m, not 1 + 2 + 3 m.
    /// approx::assert_relative_eq!(selection.total_cost, 3.0);
    /// let order: Vec<&str> = selection.visits.iter().map(|v| v.id.as_str()).collect();
    /// assert_eq!(order, ["x1", "x2", "x3"]);
    /// # Ok::<(), nbv::NbvError>(())
    /// ```
    pub fn select_along_path<F>(
        &self,
        options: &SelectOptions,
        leg: &F,
    ) -> Result<Selection, NbvError>
    where
        F: Fn(Option<usize>, usize) -> Result<f64, NbvError> + Sync,
    {
        if options.algorithm == SelectionAlgorithm::DistortedGreedy {
            return Err(NbvError::PathNeedsGreedy);
        }
        with_threads(options.parallelism, || {
            let parallel = !options.parallelism.is_serial();
            let k = options.k.min(self.len());
            let singleton_gains =
                self.marginal_gains(&self.prior, &vec![false; self.len()], parallel)?;
            let (run, path) = self.greedy_along_path(k, parallel, leg)?;
            self.finish_path(run, path, k, &singleton_gains, parallel)
        })?
    }

    fn greedy_along_path<F>(
        &self,
        k: usize,
        parallel: bool,
        leg: &F,
    ) -> Result<(Run, VisitingOrder), NbvError>
    where
        F: Fn(Option<usize>, usize) -> Result<f64, NbvError>,
    {
        let mut run = Run::new(self.prior, self.len());
        let mut path = VisitingOrder::default();
        for _ in 0..k {
            let gains = self.marginal_gains(&run.belief, &run.selected, parallel)?;
            run.evaluations += self.len() - run.picks.len();
            // (view, position, insertion cost, score)
            let mut best: Option<(usize, usize, f64, f64)> = None;
            for (v, &gain) in gains.iter().enumerate() {
                if run.selected[v] {
                    continue;
                }
                let (position, added) = path.cheapest_insertion(v, leg)?;
                let score = gain - self.lambda * added;
                if best.is_none_or(|(b, _, _, bs)| self.beats(v, score, b, bs)) {
                    best = Some((v, position, added, score));
                }
            }
            let Some((v, position, added, _)) = best else {
                break;
            };
            run.pick(self, v, gains[v], added)?;
            path.insert(v, position, leg)?;
        }
        Ok((run, path))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(x: &[f64]) -> impl Fn(Option<usize>, usize) -> Result<f64, NbvError> + '_ {
        |from, to| Ok((x[to] - from.map_or(0.0, |f| x[f])).abs())
    }

    #[test]
    fn empty_and_single_views() {
        let x = [2.0];
        let path = cheapest_insertion_order(&[], line(&x)).unwrap();
        assert!(path.order.is_empty());
        assert_eq!(path.total_cost(), 0.0);
        let path = cheapest_insertion_order(&[0, 0], line(&x)).unwrap();
        assert_eq!(path.order, [0]);
        assert_eq!(path.leg_costs, [2.0]);
    }

    #[test]
    fn insert_past_the_end_is_an_error() {
        let x = [1.0];
        let mut path = VisitingOrder::default();
        assert!(matches!(
            path.insert(0, 1, line(&x)),
            Err(NbvError::IndexOutOfRange { index: 1, len: 1 })
        ));
    }

    #[test]
    fn leg_errors_propagate() {
        let leg = |_: Option<usize>, to: usize| {
            if to == 1 {
                Err(NbvError::EmptyObjectPoints)
            } else {
                Ok(1.0)
            }
        };
        assert!(cheapest_insertion_order(&[0, 1], leg).is_err());
        assert!(path_cost(&[0, 1], leg).is_err());
    }
}
