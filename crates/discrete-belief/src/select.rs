//! Myopic (one-step) action selection: argmax of $I(X; Z \mid a) - \lambda c(a)$.
//!
//! Derivation: `docs/derivations/discrete-active-perception.md`, section
//! "The myopic POMDP view".

use crate::belief::DiscreteBelief;
use crate::error::{DiscreteBeliefError, Result};
use crate::info::mutual_information_unchecked;
use crate::model::ObservationModel;
use crate::table::LikelihoodTable;

/// Relative tolerance of the tie rule: a candidate whose score is within
/// `TIE_RELATIVE_TOL · |best|` of the best score counts as tied with it.
/// Symmetric candidates (mirror views, antipodal views) have scores that
/// agree mathematically but differ in the last few bits; `1e-9` absorbs
/// that rounding and is far below any real difference between actions.
pub const TIE_RELATIVE_TOL: f64 = 1e-9;

/// Absolute floor of the tie tolerance (nats), so that scores near zero
/// (for example every candidate useless) also tie instead of being ordered
/// by rounding noise.
pub const TIE_ABSOLUTE_TOL_NATS: f64 = 1e-12;

/// The deterministic tie rule used by every selection in this crate: the
/// **lowest index** whose score is at least
/// $s_{\max} - \max(\tau_r \vert s_{\max} \vert, \tau_a)$, with
/// $\tau_r$ = [`TIE_RELATIVE_TOL`] and $\tau_a$ = [`TIE_ABSOLUTE_TOL_NATS`].
///
/// Errors: [`DiscreteBeliefError::EmptyCandidates`] for no scores,
/// [`DiscreteBeliefError::InvalidParameter`] for a NaN score.
///
/// ```
/// use discrete_belief::argmax_with_tie_rule;
/// // 0.5 and 0.5 + 1e-16 are tied; the lower index wins.
/// assert_eq!(argmax_with_tie_rule(&[0.1, 0.5, 0.5 + 1e-16])?, 1);
/// assert_eq!(argmax_with_tie_rule(&[0.1, 0.5, 0.6])?, 2);
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
pub fn argmax_with_tie_rule(scores: &[f64]) -> Result<usize> {
    if scores.is_empty() {
        return Err(DiscreteBeliefError::EmptyCandidates);
    }
    let mut best = f64::NEG_INFINITY;
    for &s in scores {
        if s.is_nan() {
            return Err(DiscreteBeliefError::InvalidParameter {
                name: "score",
                value: s,
                requirement: "must not be NaN",
            });
        }
        best = best.max(s);
    }
    let tol = (TIE_RELATIVE_TOL * best.abs()).max(TIE_ABSOLUTE_TOL_NATS);
    // `best` is attained, so the search always succeeds.
    Ok(scores.iter().position(|&s| s >= best - tol).unwrap_or(0))
}

/// One candidate sensing action: a label, its precomputed likelihood table
/// and its cost $c(a) \ge 0$ (seconds of motion, joules, any unit; $\lambda$
/// converts it to nats).
///
/// ```
/// use discrete_belief::{Candidate, FeatureVisibleModel};
/// let m = FeatureVisibleModel::try_new(4.0)?;
/// let c = Candidate::try_from_model(&m, &[0.0, 1.0, 2.0], 0.5, 1.0)?;
/// assert_eq!(*c.action(), 0.5);
/// assert_eq!(c.table().num_states(), 3);
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate<A> {
    action: A,
    table: LikelihoodTable,
    cost: f64,
}

impl<A> Candidate<A> {
    /// A candidate from a ready table. Errors with
    /// [`DiscreteBeliefError::InvalidParameter`] when `cost` is negative or
    /// not finite.
    ///
    /// ```
    /// use discrete_belief::{Candidate, LikelihoodTable};
    /// let t = LikelihoodTable::try_new(1, 2, vec![1.0, 1.0])?;
    /// assert!(Candidate::try_new("noop", t.clone(), -1.0).is_err());
    /// assert_eq!(Candidate::try_new("noop", t, 0.0)?.cost(), 0.0);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn try_new(action: A, table: LikelihoodTable, cost: f64) -> Result<Self> {
        if !cost.is_finite() || cost < 0.0 {
            return Err(DiscreteBeliefError::InvalidParameter {
                name: "cost",
                value: cost,
                requirement: "must be finite and non-negative",
            });
        }
        Ok(Self {
            action,
            table,
            cost,
        })
    }

    /// A candidate whose table is built from `model` over `states`.
    ///
    /// ```
    /// use discrete_belief::{Candidate, TactileStepModel};
    /// let c = Candidate::try_from_model(&TactileStepModel, &[0.25, 0.75], 0.5, 2.0)?;
    /// assert_eq!(c.table().likelihood(1, 1), Some(1.0));
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn try_from_model<M>(model: &M, states: &[M::State], action: A, cost: f64) -> Result<Self>
    where
        M: ObservationModel<Action = A>,
    {
        let table = LikelihoodTable::try_from_model(model, states, &action)?;
        Self::try_new(action, table, cost)
    }

    /// The action label.
    ///
    /// ```
    /// use discrete_belief::{Candidate, LikelihoodTable};
    /// let c = Candidate::try_new(7u8, LikelihoodTable::try_new(1, 1, vec![1.0])?, 0.0)?;
    /// assert_eq!(*c.action(), 7);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn action(&self) -> &A {
        &self.action
    }

    /// The likelihood table $p(z \mid x, a)$.
    ///
    /// ```
    /// use discrete_belief::{Candidate, LikelihoodTable};
    /// let c = Candidate::try_new((), LikelihoodTable::try_new(1, 3, vec![1.0; 3])?, 0.0)?;
    /// assert_eq!(c.table().num_states(), 3);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn table(&self) -> &LikelihoodTable {
        &self.table
    }

    /// The cost $c(a)$.
    ///
    /// ```
    /// use discrete_belief::{Candidate, LikelihoodTable};
    /// let c = Candidate::try_new((), LikelihoodTable::try_new(1, 1, vec![1.0])?, 2.5)?;
    /// assert_eq!(c.cost(), 2.5);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn cost(&self) -> f64 {
        self.cost
    }
}

/// The score of one candidate: `score = gain_nats − λ·cost`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scored {
    /// Index of the candidate in the candidate slice.
    pub index: usize,
    /// Expected information gain $I(X; Z \mid a)$, nats.
    pub gain_nats: f64,
    /// The candidate's cost $c(a)$.
    pub cost: f64,
    /// `gain_nats − lambda · cost`, nats.
    pub score: f64,
}

fn check_lambda(lambda: f64) -> Result<f64> {
    if !lambda.is_finite() || lambda < 0.0 {
        return Err(DiscreteBeliefError::InvalidParameter {
            name: "lambda",
            value: lambda,
            requirement: "must be finite and non-negative (nats per unit cost)",
        });
    }
    Ok(lambda)
}

/// Score every candidate, in candidate order: gain by
/// [`mutual_information_nats`](crate::mutual_information_nats), score
/// $I - \lambda c$.
///
/// Errors: [`DiscreteBeliefError::EmptyCandidates`],
/// [`DiscreteBeliefError::InvalidParameter`] (`lambda` negative or not
/// finite), [`DiscreteBeliefError::StateCountMismatch`].
///
/// ```
/// use approx::assert_relative_eq;
/// use discrete_belief::{Candidate, DiscreteBelief, LikelihoodTable, score_candidates};
/// let perfect = LikelihoodTable::try_new(2, 2, vec![1.0, 0.0, 0.0, 1.0])?;
/// let cands = vec![Candidate::try_new("look", perfect, 1.0)?];
/// let s = score_candidates(&DiscreteBelief::uniform(2)?, &cands, 0.1)?;
/// assert_relative_eq!(s[0].score, 2f64.ln() - 0.1, epsilon = 1e-15);
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
pub fn score_candidates<A>(
    belief: &DiscreteBelief,
    candidates: &[Candidate<A>],
    lambda: f64,
) -> Result<Vec<Scored>> {
    check_lambda(lambda)?;
    if candidates.is_empty() {
        return Err(DiscreteBeliefError::EmptyCandidates);
    }
    for c in candidates {
        belief.check_table(&c.table)?;
    }
    let b = belief.probabilities();
    Ok(candidates
        .iter()
        .enumerate()
        .map(|(index, c)| {
            let gain_nats = mutual_information_unchecked(b, &c.table);
            Scored {
                index,
                gain_nats,
                cost: c.cost,
                score: gain_nats - lambda * c.cost,
            }
        })
        .collect())
}

/// Myopic selection: the candidate maximising $I(X; Z \mid a) - \lambda c(a)$,
/// ties broken by [`argmax_with_tie_rule`] (lowest index within a relative
/// tolerance of the best).
///
/// Errors as [`score_candidates`].
///
/// ```
/// use discrete_belief::{Candidate, DiscreteBelief, LikelihoodTable, select_myopic};
/// let useless = LikelihoodTable::try_new(2, 2, vec![0.5, 0.5, 0.5, 0.5])?;
/// let perfect = LikelihoodTable::try_new(2, 2, vec![1.0, 0.0, 0.0, 1.0])?;
/// let cands = vec![Candidate::try_new("a", useless, 0.0)?, Candidate::try_new("b", perfect, 1.0)?];
/// let b = DiscreteBelief::uniform(2)?;
/// assert_eq!(select_myopic(&b, &cands, 0.1)?.index, 1);
/// // Expensive enough, the perfect sensor loses to doing nothing useful.
/// assert_eq!(select_myopic(&b, &cands, 1.0)?.index, 0);
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
pub fn select_myopic<A>(
    belief: &DiscreteBelief,
    candidates: &[Candidate<A>],
    lambda: f64,
) -> Result<Scored> {
    let scored = score_candidates(belief, candidates, lambda)?;
    let scores: Vec<f64> = scored.iter().map(|s| s.score).collect();
    let best = argmax_with_tie_rule(&scores)?;
    Ok(scored[best])
}

/// An executed action and what it returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Observation {
    /// Index of the executed candidate.
    pub action_index: usize,
    /// The observed outcome $z$.
    pub outcome: usize,
}

/// What one planner step returns.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerStep {
    /// The belief after folding in the observation (the input belief when
    /// there was none).
    pub belief: DiscreteBelief,
    /// $p(z \mid a)$ of the observation under the input belief, if any.
    pub evidence: Option<f64>,
    /// Entropy of the updated belief, nats.
    pub entropy_nats: f64,
    /// The recommended next action.
    pub next: Scored,
}

/// A candidate set with a cost weight $\lambda$: the object a block diagram
/// or a middleware node holds, calling [`MyopicPlanner::step`] once per
/// sensing cycle.
///
/// ```
/// use approx::assert_relative_eq;
/// use discrete_belief::{Candidate, DiscreteBelief, FeatureVisibleModel, MyopicPlanner,
///     Observation, periodic_grid};
/// let grid = periodic_grid(-std::f64::consts::PI, std::f64::consts::PI, 36)?;
/// let views = periodic_grid(-std::f64::consts::PI, std::f64::consts::PI, 4)?;
/// let model = FeatureVisibleModel::try_new(4.0)?;
/// let cands = views
///     .iter()
///     .map(|&a| Candidate::try_from_model(&model, &grid, a, 0.0))
///     .collect::<Result<Vec<_>, _>>()?;
/// let planner = MyopicPlanner::try_new(cands, 0.0)?;
/// let first = planner.step(&DiscreteBelief::uniform(36)?, None)?;
/// assert_eq!(first.next.index, 0); // all views tie on a uniform belief
/// let second = planner.step(&first.belief, Some(Observation { action_index: 0, outcome: 1 }))?;
/// assert!(second.entropy_nats < first.entropy_nats);
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct MyopicPlanner<A> {
    candidates: Vec<Candidate<A>>,
    lambda: f64,
}

impl<A> MyopicPlanner<A> {
    /// A planner over `candidates` with cost weight `lambda` (nats per unit
    /// cost). All tables must cover the same number of states.
    ///
    /// Errors: [`DiscreteBeliefError::EmptyCandidates`],
    /// [`DiscreteBeliefError::InvalidParameter`] for `lambda`,
    /// [`DiscreteBeliefError::StateCountMismatch`].
    ///
    /// ```
    /// use discrete_belief::{MyopicPlanner, Candidate};
    /// assert!(MyopicPlanner::<()>::try_new(Vec::new(), 0.0).is_err());
    /// ```
    pub fn try_new(candidates: Vec<Candidate<A>>, lambda: f64) -> Result<Self> {
        check_lambda(lambda)?;
        let Some(first) = candidates.first() else {
            return Err(DiscreteBeliefError::EmptyCandidates);
        };
        let n = first.table.num_states();
        for c in &candidates {
            if c.table.num_states() != n {
                return Err(DiscreteBeliefError::StateCountMismatch {
                    what: "candidate likelihood table",
                    expected: n,
                    found: c.table.num_states(),
                });
            }
        }
        Ok(Self { candidates, lambda })
    }

    /// The candidates, in index order.
    ///
    /// ```
    /// use discrete_belief::{Candidate, LikelihoodTable, MyopicPlanner};
    /// let c = Candidate::try_new('x', LikelihoodTable::try_new(1, 1, vec![1.0])?, 0.0)?;
    /// assert_eq!(*MyopicPlanner::try_new(vec![c], 0.0)?.candidates()[0].action(), 'x');
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn candidates(&self) -> &[Candidate<A>] {
        &self.candidates
    }

    /// The cost weight $\lambda$.
    ///
    /// ```
    /// use discrete_belief::{Candidate, LikelihoodTable, MyopicPlanner};
    /// let c = Candidate::try_new((), LikelihoodTable::try_new(1, 1, vec![1.0])?, 0.0)?;
    /// assert_eq!(MyopicPlanner::try_new(vec![c], 0.25)?.lambda(), 0.25);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn lambda(&self) -> f64 {
        self.lambda
    }

    /// Scores of all candidates for `belief` (see [`score_candidates`]).
    ///
    /// ```
    /// use discrete_belief::{Candidate, DiscreteBelief, LikelihoodTable, MyopicPlanner};
    /// let c = Candidate::try_new((), LikelihoodTable::try_new(1, 2, vec![1.0; 2])?, 1.0)?;
    /// let p = MyopicPlanner::try_new(vec![c], 0.5)?;
    /// assert_eq!(p.score_all(&DiscreteBelief::uniform(2)?)?[0].score, -0.5);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn score_all(&self, belief: &DiscreteBelief) -> Result<Vec<Scored>> {
        score_candidates(belief, &self.candidates, self.lambda)
    }

    /// The best next action for `belief` (see [`select_myopic`]).
    ///
    /// ```
    /// use discrete_belief::{Candidate, DiscreteBelief, LikelihoodTable, MyopicPlanner};
    /// let c = Candidate::try_new((), LikelihoodTable::try_new(1, 2, vec![1.0; 2])?, 0.0)?;
    /// let p = MyopicPlanner::try_new(vec![c], 0.0)?;
    /// assert_eq!(p.select(&DiscreteBelief::uniform(2)?)?.index, 0);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn select(&self, belief: &DiscreteBelief) -> Result<Scored> {
        select_myopic(belief, &self.candidates, self.lambda)
    }

    /// Bayes' update of `belief` with an observation of one of the
    /// candidates. Errors: [`DiscreteBeliefError::ActionOutOfRange`], and
    /// those of [`DiscreteBelief::try_update`] (including
    /// [`DiscreteBeliefError::ZeroEvidence`]).
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use discrete_belief::{Candidate, DiscreteBelief, LikelihoodTable, MyopicPlanner, Observation};
    /// let t = LikelihoodTable::try_new(2, 2, vec![1.0, 0.0, 0.0, 1.0])?;
    /// let p = MyopicPlanner::try_new(vec![Candidate::try_new((), t, 0.0)?], 0.0)?;
    /// let (b, ev) = p.update(&DiscreteBelief::uniform(2)?, Observation { action_index: 0, outcome: 1 })?;
    /// assert_eq!(b.probabilities(), &[0.0, 1.0]);
    /// assert_relative_eq!(ev, 0.5);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn update(
        &self,
        belief: &DiscreteBelief,
        observation: Observation,
    ) -> Result<(DiscreteBelief, f64)> {
        let cand = self.candidates.get(observation.action_index).ok_or(
            DiscreteBeliefError::ActionOutOfRange {
                index: observation.action_index,
                len: self.candidates.len(),
            },
        )?;
        let mut post = belief.clone();
        let evidence = post.try_update(&cand.table, observation.outcome)?;
        Ok((post, evidence))
    }

    /// One sensing cycle, as a block diagram or middleware node calls it:
    /// belief and (optionally) the last executed action with its outcome
    /// in; updated belief and the recommended next action out.
    ///
    /// Errors as [`MyopicPlanner::update`] and [`MyopicPlanner::select`].
    ///
    /// ```
    /// use discrete_belief::{Candidate, DiscreteBelief, LikelihoodTable, MyopicPlanner, Observation};
    /// let t = LikelihoodTable::try_new(2, 2, vec![1.0, 0.0, 0.0, 1.0])?;
    /// let p = MyopicPlanner::try_new(vec![Candidate::try_new((), t, 0.0)?], 0.0)?;
    /// let s = p.step(&DiscreteBelief::uniform(2)?, Some(Observation { action_index: 0, outcome: 0 }))?;
    /// assert_eq!(s.entropy_nats, 0.0);
    /// assert_eq!(s.next.gain_nats, 0.0); // nothing left to learn
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn step(&self, belief: &DiscreteBelief, last: Option<Observation>) -> Result<PlannerStep> {
        let (belief, evidence) = match last {
            Some(obs) => {
                let (b, ev) = self.update(belief, obs)?;
                (b, Some(ev))
            }
            None => (belief.clone(), None),
        };
        let next = self.select(&belief)?;
        let entropy_nats = belief.entropy_nats();
        Ok(PlannerStep {
            belief,
            evidence,
            entropy_nats,
            next,
        })
    }
}
