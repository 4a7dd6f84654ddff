//! Stopping rules: when to stop sensing and commit to manipulation.
//!
//! The lesson's task-level rule stops once a manipulation plan is likely
//! enough to succeed under the belief,
//! $P_{\mathrm{succ}}(b, \pi) = \sum_x b(x) \mathbf{1}\lbrace \pi \text{ succeeds in } x \rbrace \ge \rho$;
//! budget rules cap the number of steps or the cost spent.
//!
//! Derivation: `docs/derivations/discrete-active-perception.md`, section
//! "Stopping: probability of success".

use crate::belief::DiscreteBelief;
use crate::error::{DiscreteBeliefError, Result};

/// How far the sensing loop has come.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Progress {
    /// Sensing steps executed so far.
    pub steps: usize,
    /// Total cost $\sum_t c(a_t)$ spent so far.
    pub cost_spent: f64,
}

/// Why a rule says stop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StopReason {
    /// A plan reached the success threshold.
    Confident {
        /// Index of the plan (the first one reaching the best probability).
        plan: usize,
        /// Its success probability under the belief.
        success_probability: f64,
    },
    /// The step budget is used up.
    StepBudget,
    /// The cost budget is used up.
    CostBudget,
    /// The belief entropy fell below the threshold.
    EntropyBelow,
}

/// The verdict of a stopping rule.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StopDecision {
    /// Keep sensing.
    Continue,
    /// Stop, for this reason.
    Stop(StopReason),
}

impl StopDecision {
    /// Whether this is [`StopDecision::Stop`].
    ///
    /// ```
    /// use discrete_belief::{StopDecision, StopReason};
    /// assert!(StopDecision::Stop(StopReason::StepBudget).is_stop());
    /// assert!(!StopDecision::Continue.is_stop());
    /// ```
    pub fn is_stop(&self) -> bool {
        matches!(self, Self::Stop(_))
    }
}

/// A rule that decides, from the belief and the progress, whether to stop.
pub trait StoppingRule {
    /// The verdict for `belief` after `progress`. Errors when the rule does
    /// not fit the belief (for example a success mask of the wrong length).
    ///
    /// ```
    /// use discrete_belief::{DiscreteBelief, Progress, StepBudget, StoppingRule};
    /// let rule = StepBudget::new(3);
    /// let b = DiscreteBelief::uniform(2)?;
    /// assert!(!rule.check(&b, &Progress { steps: 2, cost_spent: 0.0 })?.is_stop());
    /// assert!(rule.check(&b, &Progress { steps: 3, cost_spent: 0.0 })?.is_stop());
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    fn check(&self, belief: &DiscreteBelief, progress: &Progress) -> Result<StopDecision>;
}

/// The lesson's probability-of-success rule, for a finite set of candidate
/// manipulation plans: stop when some plan $\pi$ has
/// $P_{\mathrm{succ}}(b, \pi) \ge \rho$. Each plan is given by its success
/// mask over the states. With one plan this is exactly the lesson's
/// constraint $P_{\mathrm{succ}}(b_T, \pi^{\mathrm{man}}) \ge \rho$.
///
/// ```
/// use approx::assert_relative_eq;
/// use discrete_belief::{DiscreteBelief, SuccessProbability};
/// // One grasp that works if the state is 0 or 1.
/// let rule = SuccessProbability::try_new(vec![vec![true, true, false]], 0.9)?;
/// let b = DiscreteBelief::try_from_weights(vec![0.5, 0.45, 0.05])?;
/// let (plan, p) = rule.try_best_plan(&b)?;
/// assert_eq!(plan, 0);
/// assert_relative_eq!(p, 0.95, epsilon = 1e-15);
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SuccessProbability {
    plans: Vec<Vec<bool>>,
    rho: f64,
}

impl SuccessProbability {
    /// A rule over `plans` (one success mask each, all the same length) with
    /// threshold $\rho \in (0, 1]$.
    ///
    /// Errors: [`DiscreteBeliefError::EmptyCandidates`] for no plans,
    /// [`DiscreteBeliefError::InvalidParameter`] for $\rho$ outside $(0, 1]$,
    /// [`DiscreteBeliefError::StateCountMismatch`] for masks of different lengths.
    ///
    /// ```
    /// use discrete_belief::SuccessProbability;
    /// assert!(SuccessProbability::try_new(vec![vec![true]], 1.5).is_err());
    /// assert!(SuccessProbability::try_new(vec![], 0.9).is_err());
    /// assert_eq!(SuccessProbability::try_new(vec![vec![true]], 0.9)?.rho(), 0.9);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn try_new(plans: Vec<Vec<bool>>, rho: f64) -> Result<Self> {
        if !(rho > 0.0 && rho <= 1.0) {
            return Err(DiscreteBeliefError::InvalidParameter {
                name: "rho",
                value: rho,
                requirement: "must lie in (0, 1]",
            });
        }
        let Some(first) = plans.first() else {
            return Err(DiscreteBeliefError::EmptyCandidates);
        };
        let n = first.len();
        if let Some(bad) = plans.iter().find(|p| p.len() != n) {
            return Err(DiscreteBeliefError::StateCountMismatch {
                what: "success mask",
                expected: n,
                found: bad.len(),
            });
        }
        Ok(Self { plans, rho })
    }

    /// The threshold $\rho$.
    ///
    /// ```
    /// use discrete_belief::SuccessProbability;
    /// assert_eq!(SuccessProbability::try_new(vec![vec![false]], 0.5)?.rho(), 0.5);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn rho(&self) -> f64 {
        self.rho
    }

    /// The plan with the highest success probability under `belief` and
    /// that probability (lowest plan index among exact ties).
    ///
    /// Errors with [`DiscreteBeliefError::StateCountMismatch`] when the masks
    /// do not match the belief.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use discrete_belief::{DiscreteBelief, SuccessProbability};
    /// let rule = SuccessProbability::try_new(vec![vec![true, false], vec![false, true]], 0.8)?;
    /// let (plan, p) = rule.try_best_plan(&DiscreteBelief::try_from_weights(vec![1.0, 3.0])?)?;
    /// assert_eq!(plan, 1);
    /// assert_relative_eq!(p, 0.75);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn try_best_plan(&self, belief: &DiscreteBelief) -> Result<(usize, f64)> {
        let mut best = (0, f64::NEG_INFINITY);
        for (i, mask) in self.plans.iter().enumerate() {
            let p = belief.try_mass_where(mask)?;
            if p > best.1 {
                best = (i, p);
            }
        }
        Ok(best)
    }
}

impl StoppingRule for SuccessProbability {
    fn check(&self, belief: &DiscreteBelief, _progress: &Progress) -> Result<StopDecision> {
        let (plan, success_probability) = self.try_best_plan(belief)?;
        Ok(if success_probability >= self.rho {
            StopDecision::Stop(StopReason::Confident {
                plan,
                success_probability,
            })
        } else {
            StopDecision::Continue
        })
    }
}

/// Stop after a fixed number of sensing steps.
///
/// ```
/// use discrete_belief::StepBudget;
/// assert_eq!(StepBudget::new(6).max_steps(), 6);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StepBudget {
    max_steps: usize,
}

impl StepBudget {
    /// Stop once `progress.steps >= max_steps`.
    ///
    /// ```
    /// use discrete_belief::{DiscreteBelief, Progress, StepBudget, StoppingRule};
    /// let r = StepBudget::new(0);
    /// assert!(r.check(&DiscreteBelief::uniform(1)?, &Progress::default())?.is_stop());
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn new(max_steps: usize) -> Self {
        Self { max_steps }
    }

    /// The budget.
    ///
    /// ```
    /// use discrete_belief::StepBudget;
    /// assert_eq!(StepBudget::new(2).max_steps(), 2);
    /// ```
    pub fn max_steps(&self) -> usize {
        self.max_steps
    }
}

impl StoppingRule for StepBudget {
    fn check(&self, _belief: &DiscreteBelief, progress: &Progress) -> Result<StopDecision> {
        Ok(if progress.steps >= self.max_steps {
            StopDecision::Stop(StopReason::StepBudget)
        } else {
            StopDecision::Continue
        })
    }
}

/// Stop once the cost spent reaches a budget.
///
/// ```
/// use discrete_belief::CostBudget;
/// assert_eq!(CostBudget::try_new(3.0)?.max_cost(), 3.0);
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostBudget {
    max_cost: f64,
}

impl CostBudget {
    /// Stop once `progress.cost_spent >= max_cost`. Errors with
    /// [`DiscreteBeliefError::InvalidParameter`] for a negative or
    /// non-finite budget.
    ///
    /// ```
    /// use discrete_belief::{CostBudget, DiscreteBelief, Progress, StoppingRule};
    /// let r = CostBudget::try_new(2.0)?;
    /// let b = DiscreteBelief::uniform(1)?;
    /// assert!(!r.check(&b, &Progress { steps: 9, cost_spent: 1.5 })?.is_stop());
    /// assert!(r.check(&b, &Progress { steps: 9, cost_spent: 2.0 })?.is_stop());
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn try_new(max_cost: f64) -> Result<Self> {
        if !max_cost.is_finite() || max_cost < 0.0 {
            return Err(DiscreteBeliefError::InvalidParameter {
                name: "max_cost",
                value: max_cost,
                requirement: "must be finite and non-negative",
            });
        }
        Ok(Self { max_cost })
    }

    /// The budget.
    ///
    /// ```
    /// use discrete_belief::CostBudget;
    /// assert_eq!(CostBudget::try_new(0.5)?.max_cost(), 0.5);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn max_cost(&self) -> f64 {
        self.max_cost
    }
}

impl StoppingRule for CostBudget {
    fn check(&self, _belief: &DiscreteBelief, progress: &Progress) -> Result<StopDecision> {
        Ok(if progress.cost_spent >= self.max_cost {
            StopDecision::Stop(StopReason::CostBudget)
        } else {
            StopDecision::Continue
        })
    }
}

/// Stop once the belief entropy is at most a threshold (nats).
///
/// ```
/// use discrete_belief::{DiscreteBelief, EntropyBelow, Progress, StoppingRule};
/// let r = EntropyBelow::try_new(0.1)?;
/// let sure = DiscreteBelief::try_from_weights(vec![1.0, 0.0])?;
/// assert!(r.check(&sure, &Progress::default())?.is_stop());
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EntropyBelow {
    threshold_nats: f64,
}

impl EntropyBelow {
    /// Errors with [`DiscreteBeliefError::InvalidParameter`] for a negative
    /// or non-finite threshold.
    ///
    /// ```
    /// use discrete_belief::EntropyBelow;
    /// assert!(EntropyBelow::try_new(-1.0).is_err());
    /// assert_eq!(EntropyBelow::try_new(1.0)?.threshold_nats(), 1.0);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn try_new(threshold_nats: f64) -> Result<Self> {
        if !threshold_nats.is_finite() || threshold_nats < 0.0 {
            return Err(DiscreteBeliefError::InvalidParameter {
                name: "threshold_nats",
                value: threshold_nats,
                requirement: "must be finite and non-negative",
            });
        }
        Ok(Self { threshold_nats })
    }

    /// The threshold, nats.
    ///
    /// ```
    /// use discrete_belief::EntropyBelow;
    /// assert_eq!(EntropyBelow::try_new(0.25)?.threshold_nats(), 0.25);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn threshold_nats(&self) -> f64 {
        self.threshold_nats
    }
}

impl StoppingRule for EntropyBelow {
    fn check(&self, belief: &DiscreteBelief, _progress: &Progress) -> Result<StopDecision> {
        Ok(if belief.entropy_nats() <= self.threshold_nats {
            StopDecision::Stop(StopReason::EntropyBelow)
        } else {
            StopDecision::Continue
        })
    }
}

/// Several rules; stops with the first rule (in order) that says stop.
///
/// ```
/// use discrete_belief::{CostBudget, DiscreteBelief, FirstOf, Progress, StepBudget, StopDecision,
///     StopReason, StoppingRule};
/// let rule = FirstOf::new(vec![Box::new(StepBudget::new(10)), Box::new(CostBudget::try_new(1.0)?)]);
/// let d = rule.check(&DiscreteBelief::uniform(2)?, &Progress { steps: 3, cost_spent: 1.0 })?;
/// assert_eq!(d, StopDecision::Stop(StopReason::CostBudget));
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
pub struct FirstOf {
    rules: Vec<Box<dyn StoppingRule>>,
}

impl std::fmt::Debug for FirstOf {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FirstOf")
            .field("rules", &self.rules.len())
            .finish()
    }
}

impl FirstOf {
    /// Combine `rules`; with no rules it never stops.
    ///
    /// ```
    /// use discrete_belief::{DiscreteBelief, FirstOf, Progress, StoppingRule};
    /// let never = FirstOf::new(Vec::new());
    /// assert!(!never.check(&DiscreteBelief::uniform(1)?, &Progress::default())?.is_stop());
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn new(rules: Vec<Box<dyn StoppingRule>>) -> Self {
        Self { rules }
    }
}

impl StoppingRule for FirstOf {
    fn check(&self, belief: &DiscreteBelief, progress: &Progress) -> Result<StopDecision> {
        for rule in &self.rules {
            let d = rule.check(belief, progress)?;
            if d.is_stop() {
                return Ok(d);
            }
        }
        Ok(StopDecision::Continue)
    }
}
