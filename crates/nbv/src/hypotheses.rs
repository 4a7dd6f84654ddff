//! Competing pose hypotheses: a belief that is a weighted set of Gaussians, and what a
//! view tells about which of them is true.
//!
//! Pose estimators (FoundationPose, MegaPose) return several scored poses rather than one
//! Gaussian. The belief is then the mixture
//!
//! $$
//! p(T) = \sum_h w_h \, \mathcal N_h(T), \qquad T = \bar T_h \cdot \mathrm{Exp}(\xi), \ \xi \sim \mathcal N(0, \Sigma_h)
//! $$
//!
//! (right perturbation, $\xi = [\rho; \varphi]$, as everywhere). A view $v$ measures the
//! stacked pixels $z$ of the object points with pixel noise $\sigma$. Under hypothesis
//! $h$, linearised at $\bar T_h$, $z \mid h \sim \mathcal N(m_h, S_h)$ with
//! $S_h = \sigma^2 I + H_h \Sigma_h H_h^\top$. The view is worth its information about the
//! pose, split by the chain rule into the part about *which* hypothesis and the part about
//! the pose *within* it:
//!
//! $$
//! I(z; h, \xi) = I(z; h) + \sum_h w_h \, I(z; \xi \mid h), \qquad
//! I(z; \xi \mid h) = \tfrac12 \log\det(I + \Sigma_h J_{v,h}),
//! $$
//!
//! the second term being each hypothesis's ordinary (or symmetry-aware) gain.
//! $I(z; h)$, the mutual information between the hypothesis index and a Gaussian mixture,
//! has no closed form; it is bracketed by the pairwise bounds of Kolchinsky and Tracey
//! (Entropy 19, 361, 2017), with $D_B$ the Bhattacharyya distance and $D_{KL}$ the
//! Kullback–Leibler divergence between the components:
//!
//! $$
//! -\sum_a w_a \ln \sum_b w_b e^{-D_B(a, b)} \;\le\; I(z; h) \;\le\;
//! -\sum_a w_a \ln \sum_b w_b e^{-D_{KL}(a \| b)} \;\le\; H(w).
//! $$
//!
//! Rankings use the lower bound (a conservative score); both are reported
//! ([`HypothesisMi`]). Points seen under one hypothesis and not under another are
//! evidence too: each such point's detection is modelled as a coin that shows the
//! hypothesis's visibility except with probability $\varepsilon$
//! ([`HypothesisOptions::visibility_flip`]); its pixel, seen under one hypothesis only, is
//! ignored. Hypotheses related by a symmetry of the object are one hypothesis
//! ([`PoseHypotheses::merge_equivalent`]). Derivation, with the Woodbury forms that keep
//! every determinant at $6 \times 6$ and $12 \times 12$: `docs/derivations/hypotheses.md`.

use std::f64::consts::SQRT_2;

use nalgebra::{Matrix2x6, SMatrix, SVector, Vector2, Vector6};
use pose_belief::{Matrix6, PoseGaussian, Se3};

use crate::NbvError;
pub use crate::scorer::HypothesisMi;
use crate::scorer::{PreparedBelief, ViewEvaluation, ViewScorer};
use crate::symmetric::quotient_entropy;
use crate::symmetry::{ObjectSymmetries, SymmetryQuotient};
use camera::ViewProjector;
use nalgebra::Point3;

/// One pose hypothesis: a weight and a Gaussian belief over the pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseHypothesis {
    /// The hypothesis's weight (normalised to sum 1 by [`PoseHypotheses::try_new`]).
    pub weight: f64,
    /// Mean `T_world_object` and covariance over ξ = [ρ; φ], right perturbation.
    pub belief: PoseGaussian,
}

/// A validated weighted set of pose hypotheses, weights normalised to sum 1.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseHypotheses {
    hypotheses: Vec<PoseHypothesis>,
}

/// Hypotheses are compared this many at a time at most: the pairwise bounds cost
/// $O(n^2)$ per point and view.
pub const MAX_HYPOTHESES: usize = 64;

impl PoseHypotheses {
    /// Validates and normalises: at least one and at most [`MAX_HYPOTHESES`] hypotheses;
    /// every weight finite and non-negative, their sum positive. The weights are divided
    /// by their sum. (Each covariance was already checked by [`PoseGaussian::try_new`].)
    ///
    /// ```
    /// use nbv::hypotheses::{PoseHypotheses, PoseHypothesis};
    /// use pose_belief::{Matrix6, PoseGaussian, Se3};
    /// let belief = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 1e-4)?;
    /// let set = PoseHypotheses::try_new(vec![
    ///     PoseHypothesis { weight: 3.0, belief },
    ///     PoseHypothesis { weight: 1.0, belief },
    /// ])?;
    /// assert_eq!(set.hypotheses()[0].weight, 0.75);
    /// assert!(PoseHypotheses::try_new(vec![PoseHypothesis { weight: -1.0, belief }]).is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn try_new(hypotheses: Vec<PoseHypothesis>) -> Result<Self, NbvError> {
        let bad = |reason: String| NbvError::InvalidParameter {
            parameter: "hypotheses",
            reason,
        };
        if hypotheses.is_empty() {
            return Err(bad("need at least one hypothesis".into()));
        }
        if hypotheses.len() > MAX_HYPOTHESES {
            return Err(bad(format!(
                "{} hypotheses, more than the {MAX_HYPOTHESES} compared at most",
                hypotheses.len()
            )));
        }
        if let Some((i, h)) = hypotheses
            .iter()
            .enumerate()
            .find(|(_, h)| !(h.weight.is_finite() && h.weight >= 0.0))
        {
            return Err(bad(format!(
                "hypotheses[{i}].weight must be finite and non-negative, got {}",
                h.weight
            )));
        }
        let total: f64 = hypotheses.iter().map(|h| h.weight).sum();
        if !(total > 0.0 && total.is_finite()) {
            return Err(bad(format!(
                "the weights must sum to a positive finite number, got {total}"
            )));
        }
        Ok(Self {
            hypotheses: hypotheses
                .into_iter()
                .map(|h| PoseHypothesis {
                    weight: h.weight / total,
                    belief: h.belief,
                })
                .collect(),
        })
    }

    /// One hypothesis of weight 1: the ordinary Gaussian belief.
    ///
    /// ```
    /// use nbv::hypotheses::PoseHypotheses;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3};
    /// let belief = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 1e-4)?;
    /// assert_eq!(PoseHypotheses::single(belief).hypotheses().len(), 1);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn single(belief: PoseGaussian) -> Self {
        Self {
            hypotheses: vec![PoseHypothesis {
                weight: 1.0,
                belief,
            }],
        }
    }

    /// The hypotheses, weights summing to 1.
    ///
    /// ```
    /// use nbv::hypotheses::PoseHypotheses;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3};
    /// let belief = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 1e-4)?;
    /// assert_eq!(PoseHypotheses::single(belief).hypotheses()[0].weight, 1.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn hypotheses(&self) -> &[PoseHypothesis] {
        &self.hypotheses
    }

    /// The index of the heaviest hypothesis (the first of equal weights).
    ///
    /// ```
    /// use nbv::hypotheses::{PoseHypotheses, PoseHypothesis};
    /// use pose_belief::{Matrix6, PoseGaussian, Se3};
    /// let belief = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 1e-4)?;
    /// let w = |weight| PoseHypothesis { weight, belief };
    /// assert_eq!(PoseHypotheses::try_new(vec![w(1.0), w(2.0), w(2.0)])?.dominant(), 1);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn dominant(&self) -> usize {
        let mut best = 0;
        for (i, h) in self.hypotheses.iter().enumerate() {
            if h.weight > self.hypotheses[best].weight {
                best = i;
            }
        }
        best
    }

    /// The entropy of the weights, $H(w) = -\sum_h w_h \ln w_h$ nats: the most any view can
    /// tell about which hypothesis is true.
    ///
    /// ```
    /// use nbv::hypotheses::{PoseHypotheses, PoseHypothesis};
    /// use pose_belief::{Matrix6, PoseGaussian, Se3};
    /// let belief = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 1e-4)?;
    /// let two = PoseHypotheses::try_new(vec![PoseHypothesis { weight: 1.0, belief }; 2])?;
    /// approx::assert_relative_eq!(two.weight_entropy_nats(), std::f64::consts::LN_2);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn weight_entropy_nats(&self) -> f64 {
        self.hypotheses
            .iter()
            .filter(|h| h.weight > 0.0)
            .map(|h| -h.weight * h.weight.ln())
            .sum()
    }

    /// The differential entropy of the joint belief over (hypothesis, pose),
    /// $H(w) + \sum_h w_h H(\mathcal N_h)$ nats: the prior entropy that the ranking's gain
    /// ($I(z; h) + \sum_h w_h I(z; \xi \mid h)$) reduces.
    ///
    /// ```
    /// use nbv::hypotheses::{PoseHypotheses, PoseHypothesis};
    /// use pose_belief::{Matrix6, PoseGaussian, Se3};
    /// let belief = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 1e-4)?;
    /// let two = PoseHypotheses::try_new(vec![PoseHypothesis { weight: 1.0, belief }; 2])?;
    /// approx::assert_relative_eq!(two.entropy_nats(), std::f64::consts::LN_2 + belief.entropy_nats());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn entropy_nats(&self) -> f64 {
        self.weight_entropy_nats()
            + self
                .hypotheses
                .iter()
                .map(|h| h.weight * h.belief.entropy_nats())
                .sum::<f64>()
    }

    /// [`PoseHypotheses::entropy_nats`] over the quotient by the object's continuous
    /// symmetries: each hypothesis's entropy is its quotient's,
    /// [`SymmetryQuotient::entropy_nats`] (`None`: the full tangent, `entropy_nats` itself).
    /// What the ranking's and the loop's `prior_entropy` report with a continuous symmetry.
    ///
    /// Errors: [`NbvError::InvalidCovariance`] when a hypothesis's $P\Sigma P^\top$ cannot
    /// be factored (it can for every valid covariance, up to overflow).
    ///
    /// ```
    /// use fisher::symmetry::{ContinuousSymmetry, ObjectSymmetries};
    /// use nbv::hypotheses::{PoseHypotheses, PoseHypothesis};
    /// use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// let belief = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 1e-4)?;
    /// let two = PoseHypotheses::try_new(vec![PoseHypothesis { weight: 1.0, belief }; 2])?;
    /// assert_eq!(two.entropy_nats_in(None)?, two.entropy_nats());
    /// let axis = ContinuousSymmetry::try_new(Vector3::z(), Vector3::zeros())?;
    /// let q = ObjectSymmetries::try_new(vec![axis], vec![])?.quotient()?.ok_or("quotient")?;
    /// // Five coordinates of variance 1e-4 each, and the weights' ln 2.
    /// let per_axis = 0.5 * ((2.0 * std::f64::consts::PI * std::f64::consts::E).ln() + 1e-4f64.ln());
    /// approx::assert_relative_eq!(
    ///     two.entropy_nats_in(Some(&q))?,
    ///     std::f64::consts::LN_2 + 5.0 * per_axis,
    ///     max_relative = 1e-14
    /// );
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn entropy_nats_in(&self, quotient: Option<&SymmetryQuotient>) -> Result<f64, NbvError> {
        let Some(q) = quotient else {
            return Ok(self.entropy_nats());
        };
        let mut within = 0.0;
        for h in &self.hypotheses {
            within += h.weight * quotient_entropy(q, &h.belief)?;
        }
        Ok(self.weight_entropy_nats() + within)
    }

    /// Merges hypotheses that are one pose under the object's symmetries: $b$ joins $a$
    /// when, for some symmetry transform $S = C D$ (a discrete symmetry $D$ or the
    /// identity, then any rotation $C$ about the continuous axes), the residual
    /// $y = P \,\mathrm{Log}(\bar T_a^{-1} \bar T_b D^{-1})$ has Mahalanobis length at most
    /// `max_distance` under $P \tfrac12(\Sigma_a + \Sigma_b) P^\top$ ($P$ the quotient map
    /// of [`ObjectSymmetries::quotient`], the identity without a continuous symmetry: a
    /// rotation about the axis has no quotient component, whatever its angle). With no
    /// symmetry at all, this merges hypotheses within `max_distance` standard deviations
    /// of each other.
    ///
    /// Hypotheses are visited heaviest first (ties in input order); each joins the
    /// first kept hypothesis it matches, whose weight grows by its own and whose mean and
    /// covariance stay. Returns the merged set and, for each input hypothesis, the index
    /// of the merged hypothesis it went into.
    ///
    /// Errors: `max_distance` negative or not finite.
    ///
    /// ```
    /// use nbv::hypotheses::{PoseHypotheses, PoseHypothesis};
    /// use nbv::symmetry::{ContinuousSymmetry, ObjectSymmetries};
    /// use pose_belief::{Matrix6, PoseGaussian, Se3, So3, Vector3};
    /// let at = Se3::from_translation(Vector3::new(0.0, 0.0, 1.0));
    /// let turned = at.compose(&Se3::from_rotation(So3::exp(&Vector3::new(0.0, 0.0, 2.0))));
    /// let h = |t| PoseHypothesis { weight: 1.0, belief: PoseGaussian::try_new(t, Matrix6::identity() * 1e-6).unwrap() };
    /// let set = PoseHypotheses::try_new(vec![h(at), h(turned)])?;
    /// // A can (symmetric about its z axis): a turn about z is the same pose.
    /// let can = ObjectSymmetries::try_new(vec![ContinuousSymmetry::try_new(Vector3::z(), Vector3::zeros())?], vec![])?;
    /// let (merged, into) = set.merge_equivalent(&can, 1.0)?;
    /// assert_eq!((merged.hypotheses().len(), into), (1, vec![0, 0]));
    /// // Without the symmetry they are two poses 2 rad apart.
    /// assert_eq!(set.merge_equivalent(&ObjectSymmetries::none(), 1.0)?.0.hypotheses().len(), 2);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn merge_equivalent(
        &self,
        symmetries: &ObjectSymmetries,
        max_distance: f64,
    ) -> Result<(Self, Vec<usize>), NbvError> {
        if !(max_distance.is_finite() && max_distance >= 0.0) {
            return Err(NbvError::InvalidParameter {
                parameter: "merge_distance",
                reason: format!("must be finite and non-negative, got {max_distance}"),
            });
        }
        let quotient = symmetries
            .quotient()
            .map_err(|source| NbvError::InvalidSymmetries { source })?;
        let mut transforms = vec![Se3::identity()];
        transforms.extend(symmetries.discrete().iter().copied());
        let inverses: Vec<Se3> = transforms.iter().map(Se3::inverse).collect();
        let equivalent = |a: &PoseHypothesis, b: &PoseHypothesis| {
            let mean_cov = (a.belief.covariance() + b.belief.covariance()) * 0.5;
            let (p, cov) = match &quotient {
                Some(q) => (q.coordinates_from_tangent(), q.covariance(&mean_cov)),
                None => (Matrix6::identity(), mean_cov),
            };
            let dim = quotient.as_ref().map_or(6, |q| q.dim());
            let Some(chol) = cov.cholesky() else {
                return false;
            };
            let delta = a.belief.mean().inverse().compose(b.belief.mean());
            inverses.iter().any(|d_inv| {
                let mut y = p * delta.compose(d_inv).log();
                for k in dim..6 {
                    y[k] = 0.0;
                }
                let whitened = chol.l().solve_lower_triangular(&y);
                whitened.is_some_and(|w| w.norm() <= max_distance)
            })
        };
        let mut order: Vec<usize> = (0..self.hypotheses.len()).collect();
        order.sort_by(|&i, &j| {
            self.hypotheses[j]
                .weight
                .total_cmp(&self.hypotheses[i].weight)
                .then(i.cmp(&j))
        });
        let mut kept: Vec<PoseHypothesis> = Vec::new();
        let mut into = vec![0; self.hypotheses.len()];
        for i in order {
            let h = &self.hypotheses[i];
            match kept.iter().position(|k| equivalent(k, h)) {
                Some(k) => {
                    kept[k].weight += h.weight;
                    into[i] = k;
                }
                None => {
                    into[i] = kept.len();
                    kept.push(*h);
                }
            }
        }
        Ok((Self { hypotheses: kept }, into))
    }

    /// Bayes' rule on the weights: $w_h \propto w_h \, p(z \mid h)$ from each hypothesis's
    /// log-likelihood of a measurement, then hypotheses whose new weight is below
    /// `prune_below` are dropped and the rest renormalised. Returns the updated set and,
    /// for each hypothesis kept, its index in `self`.
    ///
    /// Errors: one log-likelihood per hypothesis is required, none NaN or $+\infty$;
    /// `prune_below` must lie in $[0, 1)$; every hypothesis having likelihood 0
    /// ($-\infty$) is an error too.
    ///
    /// ```
    /// use nbv::hypotheses::{PoseHypotheses, PoseHypothesis};
    /// use pose_belief::{Matrix6, PoseGaussian, Se3};
    /// let belief = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 1e-4)?;
    /// let two = PoseHypotheses::try_new(vec![PoseHypothesis { weight: 1.0, belief }; 2])?;
    /// // The measurement is e² times likelier under hypothesis 1.
    /// let (after, kept) = two.bayes_update(&[-5.0, -3.0], 0.0)?;
    /// let e2 = 2f64.exp();
    /// approx::assert_relative_eq!(after.hypotheses()[1].weight, e2 / (1.0 + e2), max_relative = 1e-15);
    /// assert_eq!(kept, [0, 1]);
    /// assert_eq!(two.bayes_update(&[-50.0, -3.0], 0.01)?.1, [1]);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn bayes_update(
        &self,
        log_likelihoods: &[f64],
        prune_below: f64,
    ) -> Result<(Self, Vec<usize>), NbvError> {
        let bad = |reason: String| NbvError::InvalidParameter {
            parameter: "log_likelihoods",
            reason,
        };
        if log_likelihoods.len() != self.hypotheses.len() {
            return Err(bad(format!(
                "expected {} (one per hypothesis), got {}",
                self.hypotheses.len(),
                log_likelihoods.len()
            )));
        }
        if let Some((i, l)) = log_likelihoods
            .iter()
            .enumerate()
            .find(|(_, l)| l.is_nan() || **l == f64::INFINITY)
        {
            return Err(bad(format!("entry {i} is {l}")));
        }
        if !(0.0..1.0).contains(&prune_below) {
            return Err(NbvError::InvalidParameter {
                parameter: "prune_below",
                reason: format!("must lie in [0, 1), got {prune_below}"),
            });
        }
        // log w_h + log p(z | h), shifted by the largest so that exp cannot overflow.
        let logs: Vec<f64> = self
            .hypotheses
            .iter()
            .zip(log_likelihoods)
            .map(|(h, l)| h.weight.ln() + l)
            .collect();
        let top = logs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if top == f64::NEG_INFINITY {
            return Err(bad(
                "every hypothesis has likelihood 0 (or weight 0) for this measurement".into(),
            ));
        }
        let raw: Vec<f64> = logs.iter().map(|l| (l - top).exp()).collect();
        let total: f64 = raw.iter().sum();
        let kept: Vec<usize> = (0..raw.len())
            .filter(|&i| raw[i] / total >= prune_below && raw[i] > 0.0)
            .collect();
        let kept_total: f64 = kept.iter().map(|&i| raw[i]).sum();
        let hypotheses = kept
            .iter()
            .map(|&i| PoseHypothesis {
                weight: raw[i] / kept_total,
                belief: self.hypotheses[i].belief,
            })
            .collect();
        Ok((Self { hypotheses }, kept))
    }
}

/// How hypotheses are compared and merged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HypothesisOptions {
    /// $\varepsilon$: the probability that a point seen under a hypothesis goes
    /// undetected, or one hidden under it is reported, in $(0, \tfrac12]$. A point seen
    /// under one of two hypotheses only then adds
    /// $(1 - 2\varepsilon)\ln\frac{1-\varepsilon}{\varepsilon}$ to their KL divergence and
    /// $-\tfrac12\ln(4\varepsilon(1-\varepsilon))$ to their Bhattacharyya distance;
    /// $\tfrac12$ ignores visibility as evidence. Default 0.1.
    pub visibility_flip: f64,
    /// Hypotheses within this many standard deviations of each other, modulo the
    /// object's symmetries, are merged ([`PoseHypotheses::merge_equivalent`]). Default 1.
    pub merge_distance: f64,
}

impl Default for HypothesisOptions {
    fn default() -> Self {
        Self {
            visibility_flip: 0.1,
            merge_distance: 1.0,
        }
    }
}

impl HypothesisOptions {
    /// Checks both fields.
    ///
    /// ```
    /// use nbv::hypotheses::HypothesisOptions;
    /// assert!(HypothesisOptions::default().validate().is_ok());
    /// assert!(HypothesisOptions { visibility_flip: 0.0, ..Default::default() }.validate().is_err());
    /// ```
    pub fn validate(&self) -> Result<(), NbvError> {
        if !(self.visibility_flip > 0.0 && self.visibility_flip <= 0.5) {
            return Err(NbvError::InvalidParameter {
                parameter: "visibility_flip",
                reason: format!("must lie in (0, 0.5], got {}", self.visibility_flip),
            });
        }
        if !(self.merge_distance.is_finite() && self.merge_distance >= 0.0) {
            return Err(NbvError::InvalidParameter {
                parameter: "merge_distance",
                reason: format!(
                    "must be finite and non-negative, got {}",
                    self.merge_distance
                ),
            });
        }
        Ok(())
    }

    /// The two per-point divergences of a point seen under one hypothesis only:
    /// (KL, Bhattacharyya).
    fn flip_divergences(&self) -> (f64, f64) {
        let e = self.visibility_flip;
        (
            (1.0 - 2.0 * e) * ((1.0 - e) / e).ln(),
            -0.5 * (4.0 * e * (1.0 - e)).ln(),
        )
    }
}

/// Sums over the points two hypotheses both see, for one pair $(a, b)$:
/// $G_{ab} = \sum H_{a,i}^\top H_{b,i}$ and the like, $g_a = \sum H_{a,i}^\top \Delta_i$
/// with $\Delta_i = u_{a,i} - u_{b,i}$; `differ` counts the points seen under exactly one.
#[derive(Debug, Clone, Copy)]
struct PairSums {
    g_aa: Matrix6<f64>,
    g_bb: Matrix6<f64>,
    g_ab: Matrix6<f64>,
    h_a: Vector6<f64>,
    h_b: Vector6<f64>,
    delta2: f64,
    differ: usize,
}

impl PairSums {
    fn zero() -> Self {
        Self {
            g_aa: Matrix6::zeros(),
            g_bb: Matrix6::zeros(),
            g_ab: Matrix6::zeros(),
            h_a: Vector6::zeros(),
            h_b: Vector6::zeros(),
            delta2: 0.0,
            differ: 0,
        }
    }
}

/// $(D_{KL}(a \| b), D_{KL}(b \| a), D_B(a, b))$ of the two linear-Gaussian measurement
/// models from the pair's sums (`docs/derivations/hypotheses.md` §3), plus the visibility
/// evidence.
fn pair_divergences(
    sums: &PairSums,
    l_a: &Matrix6<f64>,
    l_b: &Matrix6<f64>,
    sigma_px: f64,
    flip: (f64, f64),
) -> Option<(f64, f64, f64)> {
    let s2 = sigma_px * sigma_px;
    // Whitened: K = Ãᵀ Ã with Ã = H L / σ, k = Ãᵀ Δ̃ with Δ̃ = Δ / σ.
    let k_aa = l_a.transpose() * sums.g_aa * l_a / s2;
    let k_bb = l_b.transpose() * sums.g_bb * l_b / s2;
    let k_ab = l_a.transpose() * sums.g_ab * l_b / s2;
    let k_a = l_a.transpose() * sums.h_a / s2;
    let k_b = l_b.transpose() * sums.h_b / s2;
    let d2 = sums.delta2 / s2;
    let m_a = (Matrix6::identity() + k_aa).cholesky()?;
    let m_b = (Matrix6::identity() + k_bb).cholesky()?;
    let logdet = |c: &nalgebra::Cholesky<f64, nalgebra::Const<6>>| {
        2.0 * (0..6).map(|i| c.l_dirty()[(i, i)].ln()).sum::<f64>()
    };
    let (ld_a, ld_b) = (logdet(&m_a), logdet(&m_b));
    let inv_a = m_a.inverse();
    let inv_b = m_b.inverse();
    let kl = |inv_other: &Matrix6<f64>,
              k_self: &Matrix6<f64>,
              cross: &Matrix6<f64>,
              k_other_vec: &Vector6<f64>,
              ld_other: f64,
              ld_self: f64| {
        // ½[tr(M_b⁻¹) − 6 + tr(K_aa) − tr(M_b⁻¹ K_abᵀ K_ab) + δ̃² − k_bᵀ M_b⁻¹ k_b + ln det M_b − ln det M_a]
        let v = inv_other.trace() - 6.0 + k_self.trace()
            - (inv_other * cross.transpose() * cross).trace()
            + d2
            - k_other_vec.dot(&(inv_other * k_other_vec))
            + ld_other
            - ld_self;
        (0.5 * v).max(0.0)
    };
    let kl_ab = kl(&inv_b, &k_aa, &k_ab, &k_b, ld_b, ld_a);
    let kl_ba = kl(&inv_a, &k_bb, &k_ab.transpose(), &k_a, ld_a, ld_b);
    // M̄ = I + ½ [[K_aa, K_ab], [K_abᵀ, K_bb]], ũ = [k_a; k_b] / √2.
    let mut m_bar = SMatrix::<f64, 12, 12>::zeros();
    m_bar
        .fixed_view_mut::<6, 6>(0, 0)
        .copy_from(&(Matrix6::identity() + k_aa * 0.5));
    m_bar
        .fixed_view_mut::<6, 6>(6, 6)
        .copy_from(&(Matrix6::identity() + k_bb * 0.5));
    m_bar.fixed_view_mut::<6, 6>(0, 6).copy_from(&(k_ab * 0.5));
    m_bar
        .fixed_view_mut::<6, 6>(6, 0)
        .copy_from(&(k_ab.transpose() * 0.5));
    let mut u = SVector::<f64, 12>::zeros();
    u.fixed_rows_mut::<6>(0).copy_from(&(k_a / SQRT_2));
    u.fixed_rows_mut::<6>(6).copy_from(&(k_b / SQRT_2));
    let m_bar = m_bar.cholesky()?;
    let ld_bar = 2.0 * (0..12).map(|i| m_bar.l_dirty()[(i, i)].ln()).sum::<f64>();
    let quad = d2 - u.dot(&m_bar.solve(&u));
    let bhattacharyya = (0.125 * quad + 0.5 * ld_bar - 0.25 * ld_a - 0.25 * ld_b).max(0.0);
    let differ = sums.differ as f64;
    let out = (
        kl_ab + differ * flip.0,
        kl_ba + differ * flip.0,
        bhattacharyya + differ * flip.1,
    );
    (out.0.is_finite() && out.1.is_finite() && out.2.is_finite()).then_some(out)
}

/// $-\sum_a w_a \ln \sum_b w_b e^{-D_{ab}}$, each inner sum shifted by its largest term.
fn pairwise_bound(weights: &[f64], distance: impl Fn(usize, usize) -> f64) -> f64 {
    let mut total = 0.0;
    for (a, &wa) in weights.iter().enumerate() {
        if wa == 0.0 {
            continue;
        }
        // The b = a term is w_a e⁰; every other exponent is ≤ 0, so ln w_a is a safe shift.
        let inner: f64 = weights
            .iter()
            .enumerate()
            .map(|(b, &wb)| {
                if b == a {
                    1.0
                } else {
                    (wb / wa) * (-distance(a, b)).exp()
                }
            })
            .sum();
        total -= wa * (wa.ln() + inner.ln());
    }
    total.max(0.0)
}

impl ViewScorer {
    /// Bounds on $I(z; h)$ for candidate `index`: the information its measurement carries
    /// about which of `hypotheses` is true (module docs; the visibility tests, occlusion
    /// included, at each hypothesis's mean).
    ///
    /// Streams over the points once, projecting each under every hypothesis; the work is
    /// $O(n^2)$ in the number of hypotheses $n$ per point.
    ///
    /// Errors: an index out of range, a pose the camera cannot use, invalid options, a
    /// divergence that cannot be computed.
    ///
    /// ```
    /// use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// use nalgebra::Point3;
    /// use nbv::hypotheses::{HypothesisOptions, PoseHypotheses, PoseHypothesis};
    /// use nbv::problem::Candidate;
    /// use nbv::scorer::ViewScorer;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let points = ObjectPoints::try_new(&[Point3::new(0.05, 0.0, 0.0), Point3::new(0.0, 0.05, 0.0)], None)?;
    /// let scorer = ViewScorer::try_new(vec![Candidate::new("c", Se3::identity())], camera, PixelNoise::try_new(1.0)?, points)?;
    /// // Two equally likely places 10 cm apart, each known to 1 mm: any view that sees
    /// // the object tells them apart, ln 2 nats.
    /// let at = |x| PoseHypothesis { weight: 1.0, belief: PoseGaussian::try_new(Se3::from_translation(Vector3::new(x, 0.0, 1.0)), Matrix6::identity() * 1e-6).unwrap() };
    /// let two = PoseHypotheses::try_new(vec![at(0.0), at(0.1)])?;
    /// let mi = scorer.hypothesis_mi(0, &two, &HypothesisOptions::default())?;
    /// approx::assert_relative_eq!(mi.lower, std::f64::consts::LN_2, max_relative = 1e-9);
    /// assert!(mi.lower <= mi.upper);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn hypothesis_mi(
        &self,
        index: usize,
        hypotheses: &PoseHypotheses,
        options: &HypothesisOptions,
    ) -> Result<HypothesisMi, NbvError> {
        options.validate()?;
        let hyps = hypotheses.hypotheses();
        let n = hyps.len();
        if n < 2 {
            return Ok(HypothesisMi {
                lower: 0.0,
                upper: 0.0,
            });
        }
        let candidate = self
            .candidates()
            .get(index)
            .ok_or_else(|| NbvError::IndexOutOfRange {
                index,
                len: self.candidates().len(),
            })?;
        let t_world_camera = candidate.t_world_camera;
        let c_world = Point3::from(*t_world_camera.translation());
        let projectors = hyps
            .iter()
            .map(|h| ViewProjector::try_new(self.camera(), &t_world_camera, h.belief.mean()))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| NbvError::NonFinitePose {
                what: format!("candidates[{index}].t_world_camera: {e}"),
            })?;
        let occluded: Option<Vec<_>> = self.occlusion().map(|o| {
            hyps.iter()
                .map(|h| o.view(h.belief.mean(), &c_world))
                .collect()
        });
        // Per view, not per point: the hypotheses' pixels and Jacobians at the current
        // point, and the pair sums.
        let mut seen: Vec<Option<(Vector2<f64>, Matrix2x6<f64>)>> = vec![None; n];
        let mut pairs = vec![PairSums::zero(); n * (n - 1) / 2];
        let points = self.points();
        for i in 0..points.len() {
            let (Some(p), normal) = (points.point(i), points.normal(i)) else {
                continue;
            };
            for (h, projector) in projectors.iter().enumerate() {
                seen[h] = None;
                let projection = projector.project(&p, normal.as_ref());
                if !projection.visibility.is_seen() {
                    continue;
                }
                if occluded.as_ref().is_some_and(|o| o[h].is_blocked(&p)) {
                    continue;
                }
                if let (Some(uv), Some(jac)) = (projection.uv, projector.d_uv_d_xi_object(&p)) {
                    seen[h] = Some((uv, jac));
                }
            }
            let mut pair = 0;
            for a in 0..n {
                for b in a + 1..n {
                    let sums = &mut pairs[pair];
                    pair += 1;
                    match (&seen[a], &seen[b]) {
                        (Some((ua, ha)), Some((ub, hb))) => {
                            let delta = ua - ub;
                            sums.g_aa += ha.transpose() * ha;
                            sums.g_bb += hb.transpose() * hb;
                            sums.g_ab += ha.transpose() * hb;
                            sums.h_a += ha.transpose() * delta;
                            sums.h_b += hb.transpose() * delta;
                            sums.delta2 += delta.norm_squared();
                        }
                        (None, None) => {}
                        _ => sums.differ += 1,
                    }
                }
            }
        }
        let flip = options.flip_divergences();
        let sigma = self.noise().sigma_px();
        let mut kl = vec![0.0; n * n];
        let mut bhattacharyya = vec![0.0; n * n];
        let mut pair = 0;
        for a in 0..n {
            for b in a + 1..n {
                let (ab, ba, bh) = pair_divergences(
                    &pairs[pair],
                    hyps[a].belief.cholesky_lower(),
                    hyps[b].belief.cholesky_lower(),
                    sigma,
                    flip,
                )
                .ok_or_else(|| NbvError::InvalidParameter {
                    parameter: "hypotheses",
                    reason: format!(
                        "the divergence between hypotheses {a} and {b} for candidate {:?} \
                         (index {index}) is not finite",
                        candidate.id
                    ),
                })?;
                pair += 1;
                kl[a * n + b] = ab;
                kl[b * n + a] = ba;
                bhattacharyya[a * n + b] = bh;
                bhattacharyya[b * n + a] = bh;
            }
        }
        let weights: Vec<f64> = hyps.iter().map(|h| h.weight).collect();
        let lower = pairwise_bound(&weights, |a, b| bhattacharyya[a * n + b]);
        let upper = pairwise_bound(&weights, |a, b| kl[a * n + b]).max(lower);
        Ok(HypothesisMi { lower, upper })
    }

    /// Merges `hypotheses` under the scorer's symmetries
    /// ([`PoseHypotheses::merge_equivalent`], `options.merge_distance`) and prepares each
    /// for scoring with [`ViewScorer::evaluate_hypotheses`].
    ///
    /// Errors: invalid options; a hypothesis whose covariance the scorer cannot prepare.
    ///
    /// ```
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::Point3;
    /// # use nbv::problem::Candidate;
    /// # use nbv::scorer::ViewScorer;
    /// use nbv::hypotheses::{HypothesisOptions, PoseHypotheses};
    /// use pose_belief::{Matrix6, PoseGaussian, Se3};
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.0, 0.0, 1.0)], None)?;
    /// # let scorer = ViewScorer::try_new(vec![Candidate::new("c", Se3::identity())], camera, PixelNoise::try_new(1.0)?, points)?;
    /// let belief = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 1e-4)?;
    /// let bad = HypothesisOptions { visibility_flip: 0.7, ..Default::default() };
    /// assert!(scorer.prepare_hypotheses(PoseHypotheses::single(belief), bad).is_err());
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn prepare_hypotheses(
        &self,
        hypotheses: PoseHypotheses,
        options: HypothesisOptions,
    ) -> Result<PreparedHypotheses, NbvError> {
        PreparedHypotheses::new(self, hypotheses, options)
    }

    /// Candidate `index` under competing hypotheses, as ranking scores it: gain
    /// $I_{\text{lower}}(z; h) + \sum_h w_h g_h$ (module docs), with
    /// [`ViewEvaluation::hypothesis_mi`] set; counts, cost and posterior are the
    /// heaviest hypothesis's.
    ///
    /// Errors: those of [`ViewScorer::hypothesis_mi`] and [`ViewScorer::evaluate`].
    ///
    /// ```
    /// use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// use nalgebra::Point3;
    /// use nbv::hypotheses::{HypothesisOptions, PoseHypotheses, PoseHypothesis};
    /// use nbv::problem::Candidate;
    /// use nbv::scorer::ViewScorer;
    /// use pose_belief::{Matrix6, PoseGaussian, Se3, Vector3};
    /// let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// let points = ObjectPoints::try_new(&[Point3::new(0.05, 0.0, 0.0), Point3::new(0.0, 0.05, 0.0)], None)?;
    /// let scorer = ViewScorer::try_new(vec![Candidate::new("c", Se3::identity())], camera, PixelNoise::try_new(1.0)?, points)?;
    /// let at = |x| PoseHypothesis { weight: 1.0, belief: PoseGaussian::try_new(Se3::from_translation(Vector3::new(x, 0.0, 1.0)), Matrix6::identity() * 1e-6).unwrap() };
    /// let prepared = scorer.prepare_hypotheses(PoseHypotheses::try_new(vec![at(0.0), at(0.1)])?, HypothesisOptions::default())?;
    /// let e = scorer.evaluate_hypotheses(&prepared, 0, None)?;
    /// let mi = e.hypothesis_mi.ok_or("no bounds")?;
    /// // ln 2 for which hypothesis, plus half of each hypothesis's own gain.
    /// let own: f64 = prepared.merged().hypotheses().iter()
    ///     .map(|h| Ok::<_, nbv::NbvError>(0.5 * scorer.evaluate(&scorer.prepare(&h.belief)?, 0, None)?.gain_nats))
    ///     .sum::<Result<f64, _>>()?;
    /// approx::assert_relative_eq!(e.gain_nats, mi.lower + own, max_relative = 1e-12);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn evaluate_hypotheses(
        &self,
        prepared: &PreparedHypotheses,
        index: usize,
        current: Option<&Se3>,
    ) -> Result<ViewEvaluation, NbvError> {
        prepared.evaluate(self, index, current)
    }
}

/// Hypotheses ready for scoring ([`ViewScorer::prepare_hypotheses`]): merged under the
/// scorer's symmetries, each belief prepared, with the options they were compared with.
#[derive(Debug, Clone)]
pub struct PreparedHypotheses {
    /// As given, before merging (kept so that new symmetries can merge afresh).
    pub(crate) given: PoseHypotheses,
    pub(crate) merged: PoseHypotheses,
    pub(crate) prepared: Vec<PreparedBelief>,
    pub(crate) options: HypothesisOptions,
}

impl PreparedHypotheses {
    pub(crate) fn new(
        scorer: &ViewScorer,
        given: PoseHypotheses,
        options: HypothesisOptions,
    ) -> Result<Self, NbvError> {
        options.validate()?;
        let (merged, _) = given.merge_equivalent(scorer.symmetries(), options.merge_distance)?;
        let prepared = merged
            .hypotheses()
            .iter()
            .map(|h| scorer.prepare(&h.belief))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            given,
            merged,
            prepared,
            options,
        })
    }

    /// The hypotheses after merging, in the order they are scored (heaviest first).
    ///
    /// ```
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::Point3;
    /// # use nbv::problem::Candidate;
    /// # use nbv::scorer::ViewScorer;
    /// use nbv::hypotheses::{HypothesisOptions, PoseHypotheses, PoseHypothesis};
    /// use pose_belief::{Matrix6, PoseGaussian, Se3};
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.0, 0.0, 1.0)], None)?;
    /// # let scorer = ViewScorer::try_new(vec![Candidate::new("c", Se3::identity())], camera, PixelNoise::try_new(1.0)?, points)?;
    /// let belief = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 1e-4)?;
    /// // The same pose twice is one hypothesis.
    /// let twice = PoseHypotheses::try_new(vec![PoseHypothesis { weight: 1.0, belief }; 2])?;
    /// let prepared = scorer.prepare_hypotheses(twice, HypothesisOptions::default())?;
    /// assert_eq!(prepared.merged().hypotheses().len(), 1);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn merged(&self) -> &PoseHypotheses {
        &self.merged
    }

    /// The options the hypotheses are compared and merged with.
    ///
    /// ```
    /// # use camera::{Camera, ObjectPoints, PinholeIntrinsics, PixelNoise};
    /// # use nalgebra::Point3;
    /// # use nbv::problem::Candidate;
    /// # use nbv::scorer::ViewScorer;
    /// use nbv::hypotheses::{HypothesisOptions, PoseHypotheses};
    /// use pose_belief::{Matrix6, PoseGaussian, Se3};
    /// # let camera = Camera::pinhole(PinholeIntrinsics::try_new(500.0, 500.0, 320.0, 240.0, 640, 480)?, 0.1)?;
    /// # let points = ObjectPoints::try_new(&[Point3::new(0.0, 0.0, 1.0)], None)?;
    /// # let scorer = ViewScorer::try_new(vec![Candidate::new("c", Se3::identity())], camera, PixelNoise::try_new(1.0)?, points)?;
    /// let belief = PoseGaussian::try_new(Se3::identity(), Matrix6::identity() * 1e-4)?;
    /// let prepared = scorer.prepare_hypotheses(PoseHypotheses::single(belief), HypothesisOptions::default())?;
    /// assert_eq!(prepared.options().visibility_flip, 0.1);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn options(&self) -> &HypothesisOptions {
        &self.options
    }

    /// Candidate `index` under every hypothesis: the dominant hypothesis's counts, cost
    /// and posterior, with gain $I_{\text{lower}}(z; h) + \sum_h w_h g_h$.
    pub(crate) fn evaluate(
        &self,
        scorer: &ViewScorer,
        index: usize,
        current: Option<&Se3>,
    ) -> Result<ViewEvaluation, NbvError> {
        let mi = scorer.hypothesis_mi(index, &self.merged, &self.options)?;
        let dominant = self.merged.dominant();
        let mut gain = mi.lower;
        let mut base = None;
        for (h, (hyp, prepared)) in self
            .merged
            .hypotheses()
            .iter()
            .zip(&self.prepared)
            .enumerate()
        {
            let e = scorer.evaluate(prepared, index, current)?;
            gain += hyp.weight * e.gain_nats;
            if h == dominant {
                base = Some(e);
            }
        }
        // A match, not `ok_or`: that builds (and drops) the error on every view.
        let Some(base) = base else {
            return Err(NbvError::IndexOutOfRange {
                index: dominant,
                len: self.prepared.len(),
            });
        };
        Ok(ViewEvaluation {
            gain_nats: gain,
            hypothesis_mi: Some(mi),
            ..base
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairwise_bound_of_separated_components_is_the_weight_entropy() {
        let w: [f64; 3] = [0.2, 0.3, 0.5];
        let h: f64 = w.iter().map(|x| -x * x.ln()).sum();
        let b = pairwise_bound(&w, |a, b| if a == b { 0.0 } else { 1e3 });
        approx::assert_relative_eq!(b, h, max_relative = 1e-14);
        assert_eq!(pairwise_bound(&w, |_, _| 0.0), 0.0);
    }

    /// The closed forms against the textbook ones on the dense 2n × 2n covariances.
    #[test]
    fn divergences_equal_the_dense_formulas() {
        use nalgebra::{DMatrix, DVector};
        use rand::{RngExt, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let n = 5;
        let sigma = 1.5;
        let mut h_a = DMatrix::<f64>::zeros(2 * n, 6);
        let mut h_b = DMatrix::<f64>::zeros(2 * n, 6);
        let mut delta = DVector::<f64>::zeros(2 * n);
        let mut sums = PairSums::zero();
        for i in 0..n {
            let mut ha = Matrix2x6::zeros();
            let mut hb = Matrix2x6::zeros();
            for v in ha.iter_mut().chain(hb.iter_mut()) {
                *v = rng.random_range(-40.0..40.0);
            }
            let d = Vector2::new(rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0));
            h_a.fixed_view_mut::<2, 6>(2 * i, 0).copy_from(&ha);
            h_b.fixed_view_mut::<2, 6>(2 * i, 0).copy_from(&hb);
            delta.fixed_rows_mut::<2>(2 * i).copy_from(&d);
            sums.g_aa += ha.transpose() * ha;
            sums.g_bb += hb.transpose() * hb;
            sums.g_ab += ha.transpose() * hb;
            sums.h_a += ha.transpose() * d;
            sums.h_b += hb.transpose() * d;
            sums.delta2 += d.norm_squared();
        }
        let spd = |rng: &mut rand::rngs::StdRng| {
            let mut a = Matrix6::<f64>::zeros();
            for v in a.iter_mut() {
                *v = rng.random_range(-0.1..0.1);
            }
            a * a.transpose() + Matrix6::identity() * 1e-3
        };
        let (sigma_a, sigma_b) = (spd(&mut rng), spd(&mut rng));
        let l_a = sigma_a.cholesky().unwrap().l();
        let l_b = sigma_b.cholesky().unwrap().l();
        let to_dense = |m: &Matrix6<f64>| DMatrix::from_fn(6, 6, |r, c| m[(r, c)]);
        let s = |h: &DMatrix<f64>, cov: &Matrix6<f64>| {
            DMatrix::<f64>::identity(2 * n, 2 * n) * sigma * sigma
                + h * to_dense(cov) * h.transpose()
        };
        let (s_a, s_b) = (s(&h_a, &sigma_a), s(&h_b, &sigma_b));
        let logdet = |m: &DMatrix<f64>| {
            m.clone()
                .cholesky()
                .unwrap()
                .l()
                .diagonal()
                .map(f64::ln)
                .sum()
                * 2.0
        };
        let d = 2.0 * n as f64;
        let kl = |s0: &DMatrix<f64>, s1: &DMatrix<f64>| {
            let inv1 = s1.clone().try_inverse().unwrap();
            0.5 * ((&inv1 * s0).trace() + (delta.transpose() * &inv1 * &delta)[(0, 0)] - d
                + logdet(s1)
                - logdet(s0))
        };
        let mean = (&s_a + &s_b) * 0.5;
        let bh = 0.125 * (delta.transpose() * mean.clone().try_inverse().unwrap() * &delta)[(0, 0)]
            + 0.5 * logdet(&mean)
            - 0.25 * logdet(&s_a)
            - 0.25 * logdet(&s_b);
        let (ab, ba, b) = pair_divergences(&sums, &l_a, &l_b, sigma, (0.0, 0.0)).unwrap();
        approx::assert_relative_eq!(ab, kl(&s_a, &s_b), max_relative = 1e-9);
        approx::assert_relative_eq!(ba, kl(&s_b, &s_a), max_relative = 1e-9);
        approx::assert_relative_eq!(b, bh, max_relative = 1e-9);
        assert!(ab > 0.1 && b > 0.01, "a test of nothing: {ab} {b}");
        // The visibility evidence adds per differing point.
        sums.differ = 3;
        let (ab3, _, b3) = pair_divergences(&sums, &l_a, &l_b, sigma, (0.5, 0.25)).unwrap();
        approx::assert_relative_eq!(ab3 - ab, 1.5, max_relative = 1e-9);
        approx::assert_relative_eq!(b3 - b, 0.75, max_relative = 1e-9);
    }

    #[test]
    fn flip_divergences_match_the_bernoulli_formulas() {
        let options = HypothesisOptions {
            visibility_flip: 0.1,
            ..Default::default()
        };
        let (kl, bh) = options.flip_divergences();
        // KL(Bern(0.9) || Bern(0.1)) and -ln(2 sqrt(0.09)).
        approx::assert_relative_eq!(
            kl,
            0.9 * 9f64.ln() + 0.1 * (1.0f64 / 9.0).ln(),
            max_relative = 1e-14
        );
        approx::assert_relative_eq!(bh, -(2.0 * 0.3f64).ln(), max_relative = 1e-14);
        let half = HypothesisOptions {
            visibility_flip: 0.5,
            ..Default::default()
        };
        assert_eq!(half.flip_divergences(), (0.0, 0.0));
    }

    #[test]
    fn divergences_of_identical_models_are_zero() {
        let h = Matrix2x6::from_row_slice(&[
            250.0, 0.0, -30.0, 1.0, 2.0, 3.0, 0.0, 250.0, 10.0, -2.0, 0.5, 1.0,
        ]);
        let mut sums = PairSums::zero();
        sums.g_aa = h.transpose() * h;
        sums.g_bb = sums.g_aa;
        sums.g_ab = sums.g_aa;
        let l = Matrix6::identity() * 1e-2;
        let (ab, ba, bh) = pair_divergences(&sums, &l, &l, 1.0, (0.0, 0.0)).unwrap();
        assert!(
            ab.abs() < 1e-12 && ba.abs() < 1e-12 && bh.abs() < 1e-12,
            "{ab} {ba} {bh}"
        );
    }
}
