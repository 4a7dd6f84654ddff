//! Finite-outcome observation models $p(z \mid x, a)$ and the lesson's models.
//!
//! The trait mirrors the lesson's Java lab (`MeasurementModel.likelihood(z,
//! theta, a)`): one number per (outcome, state, action). It is evaluated only
//! when a [`LikelihoodTable`](crate::LikelihoodTable) is built, never in the
//! hot loops.

use std::marker::PhantomData;

use crate::error::{DiscreteBeliefError, Result};

/// The logistic function $\sigma(u) = 1 / (1 + e^{-u})$.
///
/// Safe for all finite and infinite `u`: it returns 0 for very negative
/// arguments (where $e^{-u}$ overflows to infinity) instead of NaN.
///
/// ```
/// use approx::assert_relative_eq;
/// use discrete_belief::logistic;
/// assert_relative_eq!(logistic(0.0), 0.5);
/// assert_relative_eq!(logistic(2.0) + logistic(-2.0), 1.0, epsilon = 1e-15);
/// assert_eq!(logistic(-1e4), 0.0);
/// ```
pub fn logistic(u: f64) -> f64 {
    1.0 / (1.0 + (-u).exp())
}

/// A sensor with finitely many outcomes $z \in \lbrace 0, \dots, K-1 \rbrace$:
/// the likelihood $p(z \mid x, a)$ of each outcome for a state and an action.
///
/// Implementations must return, for every state and action, numbers in
/// $[0, 1]$ that sum to one over the outcomes (tables built from them are
/// checked). Outcomes at or beyond [`ObservationModel::num_outcomes`] have
/// probability zero.
///
/// ```
/// use approx::assert_relative_eq;
/// use discrete_belief::ObservationModel;
///
/// /// A coin whose bias is the state.
/// struct Coin;
/// impl ObservationModel for Coin {
///     type State = f64;
///     type Action = ();
///     fn num_outcomes(&self, _: &()) -> usize { 2 }
///     fn likelihood(&self, z: usize, bias: &f64, _: &()) -> f64 {
///         match z { 0 => 1.0 - bias, 1 => *bias, _ => 0.0 }
///     }
/// }
/// assert_relative_eq!(Coin.likelihood(1, &0.3, &()), 0.3);
/// ```
pub trait ObservationModel {
    /// The state type (a grid value: an angle, a boundary position, a pair …).
    type State;
    /// The action type (a view angle, a probe position, a joint action …).
    type Action;

    /// Number of outcomes $K$ of `action`.
    fn num_outcomes(&self, action: &Self::Action) -> usize;

    /// $p(z \mid x, a)$.
    fn likelihood(&self, outcome: usize, state: &Self::State, action: &Self::Action) -> f64;

    /// Write $p(z \mid x, a)$ for $z = 0, \dots$ into `out` (one entry per
    /// outcome). The default calls [`ObservationModel::likelihood`] per
    /// outcome; models override it when the outcomes share work.
    ///
    /// ```
    /// use approx::assert_relative_eq;
    /// use discrete_belief::{FeatureVisibleModel, ObservationModel};
    /// let m = FeatureVisibleModel::try_new(4.0)?;
    /// let mut out = [0.0; 2];
    /// m.fill_likelihoods(&0.0, &0.0, &mut out);
    /// assert_relative_eq!(out[0] + out[1], 1.0, epsilon = 1e-15);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    fn fill_likelihoods(&self, state: &Self::State, action: &Self::Action, out: &mut [f64]) {
        for (z, o) in out.iter_mut().enumerate() {
            *o = self.likelihood(z, state, action);
        }
    }

    /// Draw an outcome for a (true) state by inverting the outcome CDF at
    /// `u` in $[0, 1)$: the smallest $z$ with $\sum_{z' \le z} p(z' \mid x, a) > u$.
    ///
    /// Errors with [`DiscreteBeliefError::InvalidParameter`] when `u` is not
    /// in $[0, 1)$, and [`DiscreteBeliefError::NoOutcomes`].
    ///
    /// ```
    /// use discrete_belief::{ObservationModel, TactileStepModel};
    /// let m = TactileStepModel;
    /// // Probe at 0.3, boundary at 0.6: contact (z = 1) with certainty.
    /// assert_eq!(m.sample_outcome(&0.6, &0.3, 0.99)?, 1);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    fn sample_outcome(&self, state: &Self::State, action: &Self::Action, u: f64) -> Result<usize> {
        if !(0.0..1.0).contains(&u) {
            return Err(DiscreteBeliefError::InvalidParameter {
                name: "u",
                value: u,
                requirement: "must lie in [0, 1)",
            });
        }
        let k = self.num_outcomes(action);
        if k == 0 {
            return Err(DiscreteBeliefError::NoOutcomes);
        }
        let mut cum = 0.0;
        let mut last_possible = 0;
        for z in 0..k {
            let p = self.likelihood(z, state, action);
            if p > 0.0 {
                last_possible = z;
            }
            cum += p;
            if cum > u {
                return Ok(z);
            }
        }
        // Rounding left the CDF just below u: return the last outcome that
        // can occur.
        Ok(last_possible)
    }
}

fn check_finite(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(DiscreteBeliefError::InvalidParameter {
            name,
            value,
            requirement: "must be finite",
        })
    }
}

/// The lesson's 1-D view model: a feature is visible ($z = 1$) from view
/// angle $a$ with probability
///
/// $$
/// p(z = 1 \mid \theta, a) = \sigma(\kappa \cos(\theta - a)).
/// $$
///
/// State: the object angle $\theta$ (rad). Action: the view angle $a$ (rad).
/// $p(z = 0 \mid \theta, a)$ is computed as $\sigma(-\kappa \cos(\theta - a))$,
/// which keeps relative accuracy in the tail.
///
/// ```
/// use approx::assert_relative_eq;
/// use discrete_belief::{FeatureVisibleModel, ObservationModel, logistic};
/// let m = FeatureVisibleModel::try_new(4.0)?;
/// assert_relative_eq!(m.likelihood(1, &0.7, &0.7), logistic(4.0), epsilon = 1e-15);
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeatureVisibleModel {
    kappa: f64,
}

impl FeatureVisibleModel {
    /// The model with sharpness $\kappa$ (the lesson uses 4). Errors with
    /// [`DiscreteBeliefError::InvalidParameter`] for a non-finite $\kappa$.
    ///
    /// ```
    /// use discrete_belief::FeatureVisibleModel;
    /// assert!(FeatureVisibleModel::try_new(f64::NAN).is_err());
    /// assert_eq!(FeatureVisibleModel::try_new(4.0)?.kappa(), 4.0);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn try_new(kappa: f64) -> Result<Self> {
        Ok(Self {
            kappa: check_finite("kappa", kappa)?,
        })
    }

    /// The sharpness $\kappa$.
    ///
    /// ```
    /// use discrete_belief::FeatureVisibleModel;
    /// assert_eq!(FeatureVisibleModel::try_new(2.5)?.kappa(), 2.5);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn kappa(&self) -> f64 {
        self.kappa
    }
}

impl ObservationModel for FeatureVisibleModel {
    type State = f64;
    type Action = f64;

    fn num_outcomes(&self, _action: &f64) -> usize {
        2
    }

    fn likelihood(&self, outcome: usize, theta: &f64, view: &f64) -> f64 {
        let u = self.kappa * (theta - view).cos();
        match outcome {
            0 => logistic(-u),
            1 => logistic(u),
            _ => 0.0,
        }
    }

    fn fill_likelihoods(&self, theta: &f64, view: &f64, out: &mut [f64]) {
        let u = self.kappa * (theta - view).cos();
        if let [p0, p1, rest @ ..] = out {
            *p0 = logistic(-u);
            *p1 = logistic(u);
            rest.iter_mut().for_each(|o| *o = 0.0);
        }
    }
}

/// The lesson's noiseless tactile probe: probing at position $s$ against a
/// boundary at $s^\star$ gives contact $z = \mathbf{1}\lbrace s < s^\star \rbrace$.
///
/// State: the boundary position $s^\star$ (m, on $[0, 1]$ in the lesson).
/// Action: the probe position $s$ (m).
///
/// ```
/// use discrete_belief::{ObservationModel, TactileStepModel};
/// assert_eq!(TactileStepModel.likelihood(1, &0.6, &0.5), 1.0);
/// assert_eq!(TactileStepModel.likelihood(1, &0.4, &0.5), 0.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TactileStepModel;

impl ObservationModel for TactileStepModel {
    type State = f64;
    type Action = f64;

    fn num_outcomes(&self, _action: &f64) -> usize {
        2
    }

    fn likelihood(&self, outcome: usize, boundary: &f64, probe: &f64) -> f64 {
        let contact = probe < boundary;
        match (outcome, contact) {
            (0, false) | (1, true) => 1.0,
            _ => 0.0,
        }
    }
}

/// The lesson's noisy tactile probe:
///
/// $$
/// p(z = 1 \mid s^\star, s) = \sigma(\alpha (s^\star - s)).
/// $$
///
/// $\alpha$ (1/m) sets the width of the uncertain zone around the boundary;
/// as $\alpha \to \infty$ it becomes [`TactileStepModel`].
///
/// ```
/// use approx::assert_relative_eq;
/// use discrete_belief::{ObservationModel, TactileLogisticModel};
/// let m = TactileLogisticModel::try_new(50.0)?;
/// assert_relative_eq!(m.likelihood(1, &0.5, &0.5), 0.5);
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TactileLogisticModel {
    alpha: f64,
}

impl TactileLogisticModel {
    /// The model with slope $\alpha$. Errors with
    /// [`DiscreteBeliefError::InvalidParameter`] for a non-finite $\alpha$.
    ///
    /// ```
    /// use discrete_belief::TactileLogisticModel;
    /// assert!(TactileLogisticModel::try_new(f64::INFINITY).is_err());
    /// assert_eq!(TactileLogisticModel::try_new(30.0)?.alpha(), 30.0);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn try_new(alpha: f64) -> Result<Self> {
        Ok(Self {
            alpha: check_finite("alpha", alpha)?,
        })
    }

    /// The slope $\alpha$.
    ///
    /// ```
    /// use discrete_belief::TactileLogisticModel;
    /// assert_eq!(TactileLogisticModel::try_new(8.0)?.alpha(), 8.0);
    /// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
    /// ```
    pub fn alpha(&self) -> f64 {
        self.alpha
    }
}

impl ObservationModel for TactileLogisticModel {
    type State = f64;
    type Action = f64;

    fn num_outcomes(&self, _action: &f64) -> usize {
        2
    }

    fn likelihood(&self, outcome: usize, boundary: &f64, probe: &f64) -> f64 {
        let u = self.alpha * (boundary - probe);
        match outcome {
            0 => logistic(-u),
            1 => logistic(u),
            _ => 0.0,
        }
    }
}

/// A model that observes only a function of a richer state: for a 2-D grid
/// state $(\theta, s^\star)$, the camera sees $\theta$ and the finger
/// $s^\star$.
///
/// ```
/// use approx::assert_relative_eq;
/// use discrete_belief::{FeatureVisibleModel, ObservationModel, Projected};
/// let cam = Projected::new(FeatureVisibleModel::try_new(4.0)?, |x: &[f64; 2]| x[0]);
/// let direct = FeatureVisibleModel::try_new(4.0)?.likelihood(1, &0.3, &0.0);
/// assert_relative_eq!(cam.likelihood(1, &[0.3, 0.9], &0.0), direct);
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
pub struct Projected<M, F, S> {
    model: M,
    project: F,
    _state: PhantomData<fn(&S)>,
}

impl<M, F, S> Projected<M, F, S>
where
    M: ObservationModel,
    F: Fn(&S) -> M::State,
{
    /// Wrap `model` so that it sees `project(state)`.
    ///
    /// ```
    /// use discrete_belief::{ObservationModel, Projected, TactileStepModel};
    /// let finger = Projected::new(TactileStepModel, |x: &(f64, f64)| x.1);
    /// assert_eq!(finger.likelihood(1, &(0.0, 0.8), &0.5), 1.0);
    /// ```
    pub fn new(model: M, project: F) -> Self {
        Self {
            model,
            project,
            _state: PhantomData,
        }
    }
}

impl<M, F, S> std::fmt::Debug for Projected<M, F, S>
where
    M: std::fmt::Debug,
{
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Projected")
            .field("model", &self.model)
            .finish_non_exhaustive()
    }
}

impl<M, F, S> ObservationModel for Projected<M, F, S>
where
    M: ObservationModel,
    F: Fn(&S) -> M::State,
{
    type State = S;
    type Action = M::Action;

    fn num_outcomes(&self, action: &M::Action) -> usize {
        self.model.num_outcomes(action)
    }

    fn likelihood(&self, outcome: usize, state: &S, action: &M::Action) -> f64 {
        self.model
            .likelihood(outcome, &(self.project)(state), action)
    }

    fn fill_likelihoods(&self, state: &S, action: &M::Action, out: &mut [f64]) {
        self.model
            .fill_likelihoods(&(self.project)(state), action, out);
    }
}

/// A joint sensing action with a visual and a tactile part: move the camera,
/// touch, or both.
///
/// ```
/// use discrete_belief::JointAction;
/// let a: JointAction<f64, f64> = JointAction::LookAndTouch(0.5, 0.25);
/// assert_eq!(a.vision(), Some(&0.5));
/// assert_eq!(a.touch(), Some(&0.25));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointAction<V, T> {
    /// Only move the camera to the visual action `V`.
    Look(V),
    /// Only execute the exploratory touch `T`.
    Touch(T),
    /// Both, with a factorised joint outcome.
    LookAndTouch(V, T),
}

impl<V, T> JointAction<V, T> {
    /// The visual part, if any.
    ///
    /// ```
    /// use discrete_belief::JointAction;
    /// assert_eq!(JointAction::<f64, f64>::Touch(0.1).vision(), None);
    /// ```
    pub fn vision(&self) -> Option<&V> {
        match self {
            Self::Look(v) | Self::LookAndTouch(v, _) => Some(v),
            Self::Touch(_) => None,
        }
    }

    /// The tactile part, if any.
    ///
    /// ```
    /// use discrete_belief::JointAction;
    /// assert_eq!(JointAction::<f64, f64>::Touch(0.1).touch(), Some(&0.1));
    /// ```
    pub fn touch(&self) -> Option<&T> {
        match self {
            Self::Touch(t) | Self::LookAndTouch(_, t) => Some(t),
            Self::Look(_) => None,
        }
    }
}

/// Vision + touch with the factorised likelihood
///
/// $$
/// p(z^{\mathrm{vis}}, z^{\mathrm{tac}} \mid x, a) = p(z^{\mathrm{vis}} \mid x, a^{\mathrm{vis}}) p(z^{\mathrm{tac}} \mid x, a^{\mathrm{tac}}).
/// $$
///
/// Outcomes: `Look` has the camera's outcomes, `Touch` the finger's, and
/// `LookAndTouch` the joint outcome $z = z^{\mathrm{vis}} K^{\mathrm{tac}} + z^{\mathrm{tac}}$
/// (same encoding as [`LikelihoodTable::try_product`](crate::LikelihoodTable::try_product)).
/// Derivation: `docs/derivations/discrete-active-perception.md`, section 6.
///
/// A table built from this model holds only the rounded products, so a
/// joint likelihood below the smallest float is lost to underflow in it.
/// Where that can happen (very sharp sensors), build the joint table as
/// `LikelihoodTable::try_product` of the two sensors' tables instead, as
/// [`labs::VisionTouchLab`](crate::labs::VisionTouchLab) does: it keeps the
/// factors for Bayes' update.
///
/// ```
/// use approx::assert_relative_eq;
/// use discrete_belief::{JointAction, ObservationModel, Projected, TactileStepModel,
///     FeatureVisibleModel, VisionTouchModel};
/// let cam = Projected::new(FeatureVisibleModel::try_new(4.0)?, |x: &[f64; 2]| x[0]);
/// let finger = Projected::new(TactileStepModel, |x: &[f64; 2]| x[1]);
/// let both = VisionTouchModel::new(cam, finger);
/// let a = JointAction::LookAndTouch(0.0, 0.5);
/// assert_eq!(both.num_outcomes(&a), 4);
/// // Feature visible (z_vis = 1) and contact (z_tac = 1): z = 3.
/// let p_vis = FeatureVisibleModel::try_new(4.0)?.likelihood(1, &0.2, &0.0);
/// assert_relative_eq!(both.likelihood(3, &[0.2, 0.8], &a), p_vis);
/// # Ok::<(), discrete_belief::DiscreteBeliefError>(())
/// ```
#[derive(Debug, Clone)]
pub struct VisionTouchModel<V, T> {
    vision: V,
    touch: T,
}

impl<V, T> VisionTouchModel<V, T> {
    /// Combine a camera model and a tactile model over the same state.
    ///
    /// ```
    /// use discrete_belief::{JointAction, ObservationModel, TactileStepModel, VisionTouchModel};
    /// let m = VisionTouchModel::new(TactileStepModel, TactileStepModel);
    /// assert_eq!(m.num_outcomes(&JointAction::Look(0.5)), 2);
    /// ```
    pub fn new(vision: V, touch: T) -> Self {
        Self { vision, touch }
    }
}

impl<V, T> ObservationModel for VisionTouchModel<V, T>
where
    V: ObservationModel,
    T: ObservationModel<State = V::State>,
{
    type State = V::State;
    type Action = JointAction<V::Action, T::Action>;

    fn num_outcomes(&self, action: &Self::Action) -> usize {
        match action {
            JointAction::Look(v) => self.vision.num_outcomes(v),
            JointAction::Touch(t) => self.touch.num_outcomes(t),
            JointAction::LookAndTouch(v, t) => {
                self.vision.num_outcomes(v) * self.touch.num_outcomes(t)
            }
        }
    }

    fn likelihood(&self, outcome: usize, state: &V::State, action: &Self::Action) -> f64 {
        match action {
            JointAction::Look(v) => self.vision.likelihood(outcome, state, v),
            JointAction::Touch(t) => self.touch.likelihood(outcome, state, t),
            JointAction::LookAndTouch(v, t) => {
                let k_tac = self.touch.num_outcomes(t);
                if k_tac == 0 {
                    return 0.0;
                }
                self.vision.likelihood(outcome / k_tac, state, v)
                    * self.touch.likelihood(outcome % k_tac, state, t)
            }
        }
    }
}
