//! Discrete beliefs and myopic active perception: the lesson's grid labs,
//! tactile probing and vision + touch, as a library.
//!
//! # What
//!
//! A [`DiscreteBelief`] is a probability vector $b(x)$ over a finite state
//! set (a 1-D angle grid, boundary positions on $[0, 1]$, the cells of a 2-D
//! grid …). A sensing action $a$ has a finite-outcome observation model
//! $p(z \mid x, a)$ ([`ObservationModel`]), evaluated once into a
//! [`LikelihoodTable`]. From the table:
//!
//! - Bayes' update for a static state, [`DiscreteBelief::try_update`];
//! - entropy [`DiscreteBelief::entropy_nats`], expected posterior entropy
//!   [`expected_posterior_entropy_nats`], and the information gain in two
//!   forms, [`entropy_reduction_nats`] ($H(b) - \mathbb{E}[H(b')]$) and
//!   [`mutual_information_nats`] ($\sum p(x, z) \log p(z \mid x, a)/p(z \mid a)$);
//! - myopic selection [`select_myopic`] / [`MyopicPlanner`]: the argmax of
//!   `score = gain_nats − λ·cost`, with a deterministic tie rule
//!   ([`argmax_with_tie_rule`]);
//! - stopping rules ([`StoppingRule`]): the lesson's probability of success
//!   [`SuccessProbability`], and budgets [`StepBudget`], [`CostBudget`],
//!   [`EntropyBelow`], combined with [`FirstOf`].
//!
//! Models from the lesson: [`FeatureVisibleModel`] ($\sigma(\kappa \cos(\theta - a))$),
//! [`TactileStepModel`] ($z = \mathbf{1}\lbrace s < s^\star \rbrace$),
//! [`TactileLogisticModel`] ($\sigma(\alpha (s^\star - s))$), and
//! [`VisionTouchModel`] / [`LikelihoodTable::try_product`] for the factorised
//! vision + touch likelihood with [`JointAction`]s.
//!
//! # Vocabulary
//!
//! The same words as the Gaussian side of the workspace: a *belief*, an
//! *observation model*, an *action* (here a [`Candidate`] with a table and a
//! *cost*), its *gain* in nats (`gain_nats`), its *score*
//! `gain_nats − λ·cost`, and a *stopping rule*. Units: nats for information,
//! radians for angles, metres for tactile positions; costs in any unit, with
//! $\lambda$ in nats per unit cost.
//!
//! # Numerics
//!
//! Entropies skip zero entries ($0 \log 0 = 0$ exactly); outcomes with
//! $p(z \mid a) = 0$ are skipped; the mutual information is a sum of
//! per-state non-negative terms, so it is never negative. Bayes' update never
//! divides by zero and never returns NaN: an observation impossible under the
//! whole belief (every product $p(z \mid x, a) b(x)$ exactly zero) is the
//! error [`DiscreteBeliefError::ZeroEvidence`] and leaves the belief
//! unchanged; products that merely underflow are rescaled exactly by powers
//! of two, and [`DiscreteBelief::try_update_ln_evidence`] returns the log
//! evidence when the evidence itself is below the smallest float. The hot
//! loops are dot products over precomputed tables.
//!
//! Derivations: `docs/derivations/discrete-active-perception.md`.
//!
//! # Example: the lesson's first step
//!
//! ```
//! use approx::assert_relative_eq;
//! use std::f64::consts::PI;
//! use discrete_belief::{Candidate, DiscreteBelief, FeatureVisibleModel, MyopicPlanner,
//!     Observation, periodic_grid};
//!
//! let theta = periodic_grid(-PI, PI, 360)?;      // states
//! let views = periodic_grid(-PI, PI, 12)?;       // candidate actions
//! let model = FeatureVisibleModel::try_new(4.0)?;
//! let candidates = views
//!     .iter()
//!     .map(|&a| Candidate::try_from_model(&model, &theta, a, 0.0))
//!     .collect::<Result<Vec<_>, _>>()?;
//! let planner = MyopicPlanner::try_new(candidates, 0.0)?;
//!
//! let prior = DiscreteBelief::uniform(360)?;
//! let step = planner.step(&prior, None)?;
//! // Every view is equally good on the uniform prior; the tie rule picks view 0.
//! assert_eq!(step.next.index, 0);
//! assert_relative_eq!(step.next.gain_nats, 0.395_881_378_053_8, epsilon = 1e-12);
//!
//! // Feature seen (z = 1): fold it in and ask again.
//! let seen = Observation { action_index: step.next.index, outcome: 1 };
//! let after = planner.step(&step.belief, Some(seen))?;
//! assert_relative_eq!(after.entropy_nats, 5.490_222_653_396, epsilon = 1e-11);
//! # Ok::<(), discrete_belief::DiscreteBeliefError>(())
//! ```

#![deny(missing_docs)]

mod belief;
mod error;
mod grid;
mod info;
pub mod labs;
mod model;
mod scaled;
mod select;
mod stop;
mod table;
mod tactile;

pub use belief::DiscreteBelief;
pub use error::{DiscreteBeliefError, Result};
pub use grid::{cell_centres, interior_edges, periodic_grid, product_grid_2d};
pub use info::{
    binary_entropy_nats, binary_expected_posterior_entropy_nats, entropy_reduction_nats,
    expected_posterior_entropy_nats, mutual_information_nats, predictive_distribution,
};
pub use model::{
    FeatureVisibleModel, JointAction, ObservationModel, Projected, TactileLogisticModel,
    TactileStepModel, VisionTouchModel, logistic,
};
pub use select::{
    Candidate, MyopicPlanner, Observation, PlannerStep, Scored, TIE_ABSOLUTE_TOL_NATS,
    TIE_RELATIVE_TOL, argmax_with_tie_rule, score_candidates, select_myopic,
};
pub use stop::{
    CostBudget, EntropyBelow, FirstOf, Progress, StepBudget, StopDecision, StopReason,
    StoppingRule, SuccessProbability,
};
pub use table::{LIKELIHOOD_SUM_TOL, LikelihoodTable, split_joint_outcome};
pub use tactile::{mass_left_of_probes, median_probe};
