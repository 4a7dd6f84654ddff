//! View-selection policies of the active loop.
//!
//! A policy sees every available view scored by the one view scorer of the ranking
//! core ([`nbv::scorer::ViewScorer`]) and picks one. The greedy policies order views
//! with the ranking core's rule (score descending, then id ascending), so
//! [`GainMinusCost`] with the scene's `lambda` takes the view `nbv rank` puts first.

use nbv::scorer::ViewScorer;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::ActiveError;

/// What a policy sees about one available view.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ViewScore {
    /// Index into the loop's candidate list.
    pub candidate: usize,
    /// Predicted information gain at the current belief, nats.
    pub gain_nats: f64,
    /// The view's cost from where the camera is now: its fixed cost plus the motion cost.
    pub cost: f64,
    /// Points the view is predicted to see at the current mean.
    pub points_seen: usize,
}

/// A rule that picks the next view from the available ones.
pub trait SelectionPolicy {
    /// A short name for logs.
    fn name(&self) -> String;
    /// Picks one of `scores` (all available views, in candidate order, scored by
    /// `scorer`); returns its position in `scores`, or `None` to stop because nothing
    /// is worth taking.
    fn choose(&mut self, scorer: &ViewScorer, scores: &[ViewScore]) -> Option<usize>;
    /// The number this policy maximises for a view, when it maximises one (`None`, the
    /// default, for policies that do not). The loop refuses a pick whose objective is not
    /// finite ([`ActiveError::ScoreOverflow`]): the comparison that chose it was meaningless.
    ///
    /// ```
    /// use nbv_active::policy::{GainMinusCost, SelectionPolicy, ViewScore};
    /// let view = ViewScore { candidate: 0, gain_nats: 1.5, cost: 2.0, points_seen: 10 };
    /// assert_eq!(GainMinusCost { lambda: 0.5 }.objective(&view), Some(0.5));
    /// assert_eq!(GainMinusCost { lambda: 1e308 }.objective(&view), Some(f64::NEG_INFINITY));
    /// ```
    fn objective(&self, view: &ViewScore) -> Option<f64> {
        let _ = view;
        None
    }
}

/// Position of the best view by `key` under the one ranking rule of the ranking core
/// ([`ViewScorer::compare`]: larger key first, then smaller id), so a greedy policy picks
/// exactly the view `nbv rank` puts first.
fn best_by(
    scorer: &ViewScorer,
    scores: &[ViewScore],
    key: impl Fn(&ViewScore) -> f64,
) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (i, s) in scores.iter().enumerate() {
        let k = key(s);
        match best {
            Some((b, bk))
                if !scorer
                    .compare(s.candidate, k, scores[b].candidate, bk)
                    .is_lt() => {}
            _ => best = Some((i, k)),
        }
    }
    best.map(|(i, _)| i)
}

/// Information-greedy: the view with the largest predicted gain.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct InformationGreedy;

impl SelectionPolicy for InformationGreedy {
    fn name(&self) -> String {
        "information_greedy".into()
    }
    fn choose(&mut self, scorer: &ViewScorer, scores: &[ViewScore]) -> Option<usize> {
        best_by(scorer, scores, |s| s.gain_nats)
    }
    fn objective(&self, view: &ViewScore) -> Option<f64> {
        Some(view.gain_nats)
    }
}

/// Gain minus cost: the view maximising $\Delta H - \lambda c$.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainMinusCost {
    /// Nats per unit cost.
    pub lambda: f64,
}

impl SelectionPolicy for GainMinusCost {
    fn name(&self) -> String {
        format!("gain_minus_cost(lambda={})", self.lambda)
    }
    fn choose(&mut self, scorer: &ViewScorer, scores: &[ViewScore]) -> Option<usize> {
        best_by(scorer, scores, |s| s.gain_nats - self.lambda * s.cost)
    }
    fn objective(&self, view: &ViewScore) -> Option<f64> {
        Some(view.gain_nats - self.lambda * view.cost)
    }
}

/// Uniformly random among the available views (seeded).
#[derive(Debug)]
pub struct RandomViews {
    rng: StdRng,
}

impl RandomViews {
    /// A seeded random policy.
    ///
    /// ```
    /// use nbv_active::policy::{RandomViews, SelectionPolicy, ViewScore};
    /// let scene = nbv_active::simulate::LoopScene::standard()?;
    /// let scorer = scene.scorer()?;
    /// let scores: Vec<ViewScore> = (0..5)
    ///     .map(|i| ViewScore { candidate: i, gain_nats: 0.0, cost: 0.0, points_seen: 1 })
    ///     .collect();
    /// let a = RandomViews::new(9).choose(&scorer, &scores);
    /// let b = RandomViews::new(9).choose(&scorer, &scores);
    /// assert_eq!(a, b);
    /// assert!(a.is_some_and(|i| i < 5));
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn new(seed: u64) -> Self {
        Self {
            rng: StdRng::seed_from_u64(seed),
        }
    }
}

impl SelectionPolicy for RandomViews {
    fn name(&self) -> String {
        "random".into()
    }
    fn choose(&mut self, _: &ViewScorer, scores: &[ViewScore]) -> Option<usize> {
        if scores.is_empty() {
            return None;
        }
        // Rejection-free: the top bits of a u64 times n, shifted (Lemire's multiply-shift,
        // bias below 2^-32 for any n this loop sees).
        let n = scores.len() as u64;
        Some(((u128::from(self.rng.next_u64()) * u128::from(n)) >> 64) as usize)
    }
}

/// A fixed sequence of view ids, taken in order (ids already used or missing are skipped).
#[derive(Debug, Clone, PartialEq)]
pub struct FixedSequence {
    ids: Vec<String>,
    next: usize,
}

impl FixedSequence {
    /// A policy that walks `ids` in order.
    ///
    /// ```
    /// use nbv_active::policy::FixedSequence;
    /// let p = FixedSequence::new(vec!["a".into(), "b".into()]);
    /// assert_eq!(p.ids().len(), 2);
    /// ```
    pub fn new(ids: Vec<String>) -> Self {
        Self { ids, next: 0 }
    }

    /// The sequence.
    ///
    /// ```
    /// let p = nbv_active::policy::FixedSequence::new(vec!["ring-0".into()]);
    /// assert_eq!(p.ids()[0], "ring-0");
    /// ```
    pub fn ids(&self) -> &[String] {
        &self.ids
    }
}

impl SelectionPolicy for FixedSequence {
    fn name(&self) -> String {
        "fixed_sequence".into()
    }
    fn choose(&mut self, scorer: &ViewScorer, scores: &[ViewScore]) -> Option<usize> {
        let candidates = scorer.candidates();
        while self.next < self.ids.len() {
            let id = &self.ids[self.next];
            self.next += 1;
            if let Some(pos) = scores
                .iter()
                .position(|s| candidates.get(s.candidate).is_some_and(|c| &c.id == id))
            {
                return Some(pos);
            }
        }
        None
    }
}

/// A serialisable choice of policy (for files and the command line).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum PolicySpec {
    /// [`InformationGreedy`].
    InformationGreedy,
    /// [`GainMinusCost`].
    GainMinusCost {
        /// Nats per unit cost.
        lambda: f64,
    },
    /// [`RandomViews`] seeded with the trial seed.
    Random,
    /// [`FixedSequence`].
    FixedSequence {
        /// View ids in order.
        ids: Vec<String>,
    },
}

/// How many candidate ids an [`ActiveError::UnknownViewId`] message lists.
const KNOWN_IDS_SHOWN: usize = 5;

impl PolicySpec {
    /// Checks the spec against the loop's candidates: every id of a fixed sequence must be
    /// one of theirs, and the `lambda` of gain − cost finite and non-negative
    /// ([`nbv::cost::validate_lambda`], as a scene's).
    ///
    /// ```
    /// use nbv_active::policy::PolicySpec;
    /// let scene = nbv_active::simulate::LoopScene::standard()?;
    /// let fixed = |ids: &[&str]| PolicySpec::FixedSequence { ids: ids.iter().map(|s| s.to_string()).collect() };
    /// assert!(fixed(&["ring-0", "ring-3"]).check(&scene.candidates).is_ok());
    /// let err = fixed(&["ring-0", "nope"]).check(&scene.candidates).unwrap_err();
    /// assert!(err.to_string().starts_with("unknown view id \"nope\" (the candidates are ring-0, ring-1,"), "{err}");
    /// assert!(PolicySpec::GainMinusCost { lambda: -1.0 }.check(&scene.candidates).is_err());
    /// # Ok::<(), nbv_active::ActiveError>(())
    /// ```
    pub fn check(&self, candidates: &[nbv::problem::Candidate]) -> Result<(), ActiveError> {
        match self {
            Self::GainMinusCost { lambda } => Ok(nbv::cost::validate_lambda(*lambda)?),
            Self::FixedSequence { ids } => {
                for id in ids {
                    if !candidates.iter().any(|c| &c.id == id) {
                        let mut known: Vec<&str> = candidates
                            .iter()
                            .take(KNOWN_IDS_SHOWN)
                            .map(|c| c.id.as_str())
                            .collect();
                        if candidates.len() > KNOWN_IDS_SHOWN {
                            known.push("...");
                        }
                        return Err(ActiveError::UnknownViewId {
                            id: id.clone(),
                            known: known.join(", "),
                        });
                    }
                }
                if ids.is_empty() {
                    return Err(ActiveError::InvalidParameter {
                        parameter: "fixed sequence",
                        reason: "needs at least one view id".into(),
                    });
                }
                Ok(())
            }
            Self::InformationGreedy | Self::Random => Ok(()),
        }
    }

    /// Builds the policy; `seed` seeds the random policy.
    ///
    /// ```
    /// use nbv_active::policy::PolicySpec;
    /// assert_eq!(PolicySpec::InformationGreedy.build(0).name(), "information_greedy");
    /// assert_eq!(PolicySpec::Random.build(3).name(), "random");
    /// ```
    pub fn build(&self, seed: u64) -> Box<dyn SelectionPolicy> {
        match self {
            Self::InformationGreedy => Box::new(InformationGreedy),
            Self::GainMinusCost { lambda } => Box::new(GainMinusCost { lambda: *lambda }),
            Self::Random => Box::new(RandomViews::new(seed)),
            Self::FixedSequence { ids } => Box::new(FixedSequence::new(ids.clone())),
        }
    }
}
